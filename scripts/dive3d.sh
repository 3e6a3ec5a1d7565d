#!/bin/sh
# SPDX-License-Identifier: MIT
# The 3-D eel diving, level and climbing (docs/3d.md): three `lighthill swim` runs of
# models/eel3d.json with a constant pitch offset of +1, 0 and -1 deg, their time series as CSV,
# and the figure of the 3-D paths and depth against time (scripts/plot_dive3d.py).
#   sh scripts/dive3d.sh [OUTDIR] [path/to/lighthill]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-out}
lh=${2:-$here/../build/lighthill}
mkdir -p "$out"
for case in "dive 1" "level 0" "climb -1"; do
  set -- $case
  "$lh" swim --model "$here/../models/eel3d.json" --duration 40 --pitch-offset "$2" --every 50 \
    --quiet --json --out "$out/dive3d_$1.csv" >"$out/dive3d_$1.json"
done
/usr/bin/python3 "$here/plot_dive3d.py" "$out"
