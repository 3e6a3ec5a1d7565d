#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill optimize over MPI ranks (docs/optimize.md, docs/mpi.md): the CSV of every evaluation
# and the JSON result are those of a single process, for 1, 2 and 3 ranks and more ranks than
# local runs; bad input and --help under mpirun end every rank.
# usage: test_optimize_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec
L=${1:?usage: test_optimize_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
MPIEXEC=${2:?usage: test_optimize_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
. "$(dirname "$0")/harness.sh"
MPIRUN="$MPIEXEC --allow-run-as-root --oversubscribe"
export OMPI_MCA_btl_vader_single_copy_mechanism=none
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3
SMALL="--freq 0.8:1.2 --waves 0.5 --amp 10:40 --duration 3 --stop-distance 0 --evals 24 --design 7 --starts 3 --quiet --json"

expect 0 "" "$L" optimize $SMALL --out "$T/o1.csv"
cp "$T/out" "$T/o1.json"
for n in 1 2 3 5; do
  expect 0 "" $MPIRUN -np $n "$L" optimize $SMALL --threads 1 --out "$T/m$n.csv"
  cp "$T/out" "$T/m$n.json"
  cmp -s "$T/o1.csv" "$T/m$n.csv" && ok || bad "$n ranks: the CSV differs from one process's"
  $PY - "$T/o1.json" "$T/m$n.json" <<'PYEOF' && ok || bad "$n ranks: the JSON differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
a.pop("wall_s"); b.pop("wall_s")
assert a == b, (a, b)
assert a["found"] and a["evaluations"] <= 24
PYEOF
done
# a 3-D objective over a pitch law (docs/3d.md, Optimisation in 3-D): the ranks give one process's CSV
EEL="$(dirname "$0")/../models/eel3d.json"
OPT3="--model $EEL --pitch-offset -3:3 --objective depth_rate --duration 3 --dt 2e-3 --stop-distance 0 --evals 10 --design 4 --starts 2 --quiet"
expect 0 "" "$L" optimize $OPT3 --out "$T/d1.csv"
expect 0 "" $MPIRUN -np 2 "$L" optimize $OPT3 --threads 1 --out "$T/d2.csv"
cmp -s "$T/d1.csv" "$T/d2.csv" && ok || bad "2 ranks, depth_rate: the CSV differs from one process's"
# the summary says how many ranks
expect 0 "" $MPIRUN -np 2 "$L" optimize --freq 1 --waves 0.5 --amp 10:20 --duration 3 \
  --stop-distance 0 --evals 6 --design 3 --starts 1
grep -q "on 2 MPI ranks" "$T/out" && ok || bad "summary: $(cat "$T/out")"
# bad input and --help end every rank (no hang: expect's timeout is 60 s)
expect 2 "\-\-amp" $MPIRUN -np 3 "$L" optimize --amp 40:10
expect 2 "segment.mass" $MPIRUN -np 2 "$L" optimize --param "segment.mass[0]=-1:1"
expect 0 "" $MPIRUN -np 2 "$L" optimize --help
grep -q "usage: lighthill optimize" "$T/out" && ok || bad "--help under mpirun"
finish optimize_mpi
