#!/bin/sh
# SPDX-License-Identifier: MIT
# Reproduce the simulations of paper section 5 (Figs. 7-13) and draw their analogues.
#
# usage: scripts/reproduce.sh DIR [LIGHTHILL]
#   DIR        where the CSVs and the PNGs go (created if needed)
#   LIGHTHILL  the lighthill binary (default: build/lighthill next to this script's repo)
# environment: PYTHON (default /usr/bin/python3, which has matplotlib), THREADS (sweep threads,
# default: all cores), JOBS (parallel single-gait runs, default 2).
#
# Every file written is described in docs/reproduction.md. Takes about a minute on 2 cores.
set -eu
DIR=${1:?usage: scripts/reproduce.sh DIR [LIGHTHILL]}
HERE=$(cd "$(dirname "$0")" && pwd)
L=${2:-$HERE/../build/lighthill}
PY=${PYTHON:-/usr/bin/python3}
JOBS=${JOBS:-2}
[ -x "$L" ] || { echo "reproduce.sh: no lighthill binary at '$L' (build it first)" >&2; exit 2; }
mkdir -p "$DIR"
TH=""
[ -n "${THREADS:-}" ] && TH="--threads $THREADS"
say() { echo "reproduce.sh: $*" >&2; }
# a fresh sweep (a previous file in DIR with other settings would be refused: start over)
fresh() { rm -f "$1" "$1.json"; }

# ---- Fig. 7: the forward grid of 5.3.1, both speed metrics ----
say "forward grid (5.3.1), earth-frame speed (docs/conventions.md, Cruising speed)"
fresh "$DIR/sweep_forward.csv"
"$L" sweep $TH --out "$DIR/sweep_forward.csv"
say "forward grid, head-frame speed (the paper's printed formula)"
fresh "$DIR/sweep_forward_head.csv"
"$L" sweep $TH --speed-metric head --out "$DIR/sweep_forward_head.csv"
say "forward grid with the caudal term off (its share of the speed)"
fresh "$DIR/sweep_forward_nocaudal.csv"
"$L" sweep $TH --no-caudal --out "$DIR/sweep_forward_nocaudal.csv"
say "forward grid with the servo's torque limit enforced (--saturate; Fig. 7d)"
fresh "$DIR/sweep_forward_saturated.csv"
"$L" sweep $TH --saturate --out "$DIR/sweep_forward_saturated.csv"

# ---- the best gait within the servo limit (lighthill optimize, docs/optimize.md) ----
if "$L" optimize --help >/dev/null 2>&1; then
  say "optimum within the servo limit: the sweep's box, then the default bounds"
  "$L" optimize $TH --quiet --freq 0.4:1.0 --amp 25:45 --waves 0.5:1.5 --json \
    --out "$DIR/optimize_box.csv" >"$DIR/optimize_box.json"
  "$L" optimize $TH --quiet --json --out "$DIR/optimize.csv" >"$DIR/optimize.json"
fi

# ---- Fig. 11: the turning gaits of Table 2 ----
say "turning gaits (5.3.2, Table 2)"
fresh "$DIR/sweep_turning.csv"
"$L" sweep $TH --preset turning --out "$DIR/sweep_turning.csv"

# ---- Figs. 8, 9, 10: four forward gaits over 3T-4T ----
# The gaits of the paper's panels are not legible in the text; these span the grid.
FORWARD="0.6:25:0.5 0.6:35:1.0 1.0:25:0.5 1.0:40:1.5"
i=0
for g in $FORWARD; do
  i=$((i + 1))
  set -- $(echo "$g" | tr ':' ' ')
  say "forward gait $i: nu = $1 Hz, A = $2 deg, k = $3"
  "$L" midlines --freq "$1" --amp "$2" --waves "$3" --out "$DIR/midlines_forward_$i.csv"
  "$L" lateral --freq "$1" --amp "$2" --waves "$3" --out "$DIR/lateral_$i.csv"
  "$L" thrust --freq "$1" --amp "$2" --waves "$3" --out "$DIR/thrust_$i.csv"
done

# ---- Fig. 12: three turning gaits over 3T-4T ----
TURNING="0.6:25:0.5:0.1 0.6:25:0.5:0.3 0.6:35:1.0:0.2"
i=0
for g in $TURNING; do
  i=$((i + 1))
  set -- $(echo "$g" | tr ':' ' ')
  say "turning gait $i: nu = $1 Hz, A = $2 deg, k = $3, alpha = $4"
  "$L" midlines --freq "$1" --amp "$2" --waves "$3" --turn "$4" --out "$DIR/midlines_turning_$i.csv"
done

# ---- Fig. 13: start from rest with the CPG, straight and turning ----
say "transients from rest with the CPG (5.3.3)"
"$L" transient --freq 0.6 --amp 25 --waves 0.5 --out "$DIR/transient_straight.csv"
"$L" transient --freq 0.6 --amp 25 --waves 0.5 --turn 0.3 --out "$DIR/transient_turning.csv"

# ---- how long the transient lasts: each period's speed, 15 periods, every forward gait ----
say "per-period speeds of the 100 forward gaits (law (21)) and 4 with the CPG"
mkdir -p "$DIR/settle"
rm -f "$DIR/settle/"*.csv
for f in 0.4 0.6 0.8 1.0; do for a in 25 30 35 40 45; do for k in 0.5 0.75 1.0 1.25 1.5; do
  echo "--law --freq $f --amp $a --waves $k --periods 15 --speeds $DIR/settle/law_${f}_${a}_${k}.csv"
done; done; done >"$DIR/settle/jobs"
for f in 0.4 0.6 0.8 1.0; do
  echo "--cpg --freq $f --amp 25 --waves 0.5 --periods 15 --speeds $DIR/settle/cpg_${f}_25_0.5.csv"
done >>"$DIR/settle/jobs"
xargs -P "$JOBS" -L 1 "$L" transient <"$DIR/settle/jobs"
awk 'FNR > 1 || NR == 1' "$DIR/settle/"law_*.csv "$DIR/settle/"cpg_*.csv >"$DIR/transient_speeds.csv"
rm -rf "$DIR/settle"

# ---- the figures ----
say "figures"
"$PY" "$HERE/figures.py" "$DIR" "$DIR"
say "done: $DIR"
