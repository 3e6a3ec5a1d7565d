#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill fit over MPI ranks (docs/fit.md, docs/mpi.md): every rank runs the same search and its
# share of each evaluation's runs; the --json result (less wall_s) and the --out CSV are those of
# one process, byte for byte, on 1, 2 and 3 ranks (more ranks than some evaluations' tasks), for
# a planar model and a 3-D one (eel3d, its rows' pitch laws); bad
# input and --help under mpirun end every rank; the budget's exit 1 comes through.
# usage: test_fit_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec
L=${1:?usage: test_fit_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
MPIEXEC=${2:?usage: test_fit_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
. "$(dirname "$0")/harness.sh"
MPIRUN="$MPIEXEC --allow-run-as-root --oversubscribe"
export OMPI_MCA_btl_vader_single_copy_mechanism=none

# 8 rows of 2 s and 3 s (two durations: chunks of unequal cost), speed and torque measured at
# C_d = 1.75, C_m = 0.5, the speeds then scaled by 1.03 (a fit that does not end at chi^2 0)
"$L" sweep --freq 0.8,1.2 --amp 25,40 --waves 0.5,1 --duration 2 --quiet --out "$T/sw.csv" ||
  bad "sweep for the data"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
                   print "freq_hz,amp_deg,waves,turn,duration_s,speed_mps,max_motor_torque_nm"; next }
         { printf "%s,%s,%s,%s,%s,%.6g,%s\n", $c["freq_hz"], $c["amp_deg"], $c["waves"], $c["turn"],
           NR % 3 ? 2 : 3, $c["speed_mps"] * 1.03, $c["max_motor_torque_nm"] }' \
  "$T/sw.csv" >"$T/data.csv"
FIT="fit --data $T/data.csv --param fluid.cd=0.5:5@3 --param fluid.cm=0.1:2@0.3 --json --quiet"

expect 0 "" "$L" $FIT --threads 2 --out "$T/s.csv"
grep -v '"wall_s"' "$T/out" >"$T/s.json"
grep -q '"converged": true' "$T/s.json" && ok || bad "the serial fit: $(cat "$T/out")"
for n in 1 2 3; do
  expect 0 "" $MPIRUN -np $n "$L" $FIT --threads 1 --out "$T/m$n.csv"
  grep -v '"wall_s"' "$T/out" >"$T/m$n.json"
  cmp -s "$T/s.json" "$T/m$n.json" && ok || bad "$n ranks: the JSON differs from one process's"
  cmp -s "$T/s.csv" "$T/m$n.csv" && ok || bad "$n ranks: the CSV differs from one process's"
done
# a 3-D model (models/eel3d.json: rows run one at a time, each with its own pitch law)
M3="$(dirname "$0")/../models/eel3d.json"
echo "freq_hz,amp_deg,waves,turn,duration_s,pitch_amp_deg,pitch_waves,speed_mps" >"$T/d3.csv"
printf '1,20,1,0,2,10,1,0.28\n1.5,20,1,0,2,15,0.5,0.6\n1.2,25,0.5,0,3,0,0,0.5\n1,30,1,0,2,5,1,0.3\n1.2,20,1,0,2,10,1,0.4\n' >>"$T/d3.csv"
# (a budget of 45 runs, then exit 1 "not converged": the same search on any number of ranks)
FIT3="fit --model $M3 --data $T/d3.csv --param fluid.cd=0.5:5@3 --param fluid.cm=0.1:2 --json"
FIT3="$FIT3 --quiet --max-sims 45"
expect 1 "budget ran out" "$L" $FIT3 --threads 1 --out "$T/s3.csv"
grep -v '"wall_s"' "$T/out" >"$T/s3.json"
for n in 2 3; do
  expect 1 "budget ran out" $MPIRUN -np $n "$L" $FIT3 --threads 1 --out "$T/m3_$n.csv"
  grep -v '"wall_s"' "$T/out" >"$T/m3_$n.json"
  cmp -s "$T/s3.json" "$T/m3_$n.json" && cmp -s "$T/s3.csv" "$T/m3_$n.csv" && ok ||
    bad "3-D, $n ranks: the JSON or the CSV differs from one process's"
done
# the summary says how many ranks; the budget's exit 1
expect 1 "budget ran out" $MPIRUN -np 2 "$L" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 \
  --max-sims 16 --threads 1
grep -q "16 simulations (1 evaluations, 1 Jacobians) in .* on 2 MPI ranks" "$T/out" && ok ||
  bad "summary: $(cat "$T/out")"
# bad input and --help end every rank (no hang: expect's timeout is 60 s)
expect 2 "\-\-data" $MPIRUN -np 3 "$L" fit --data "$T/nonexistent.csv" --param fluid.cd=1:2
expect 2 "fluid.nothing" $MPIRUN -np 2 "$L" fit --data "$T/data.csv" --param fluid.nothing=1:2
expect 0 "" $MPIRUN -np 2 "$L" fit --help
grep -q "usage: lighthill fit" "$T/out" && ok || bad "--help under mpirun"
finish fit_mpi
