#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill sweep over MPI ranks (docs/mpi.md): the finished file is byte for byte the file of a
# single-process sweep for any number of ranks and threads per rank; a job killed mid-sweep (all
# of it, or one rank) leaves a file that a rerun resumes to the same bytes; more ranks than gaits;
# bad input and --help under mpirun end every rank.
# usage: test_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec
L=${1:?usage: test_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
MPIEXEC=${2:?usage: test_mpi.sh PATH/TO/lighthill PATH/TO/mpiexec}
. "$(dirname "$0")/harness.sh"
# (the ranks are oversubscribed on a small machine; root is allowed, as in CI containers)
MPIRUN="$MPIEXEC --allow-run-as-root --oversubscribe"
# (containers often forbid the cross-process reads of Open MPI's shared-memory single copy)
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# every data line of a sweep CSV has as many fields as its header
complete() { awk -F, 'NR == 1 { n = NF; next } NF != n { exit 1 }' "$1"; }
# the pid of rank $1 of the job started with LH_TEST_JOB=$2 in its environment
rank_pid() {
  for e in /proc/[0-9]*/environ; do
    { tr '\0' '\n' <"$e"; } 2>"$T/scan.err" >"$T/env" || continue
    if grep -qx "LH_TEST_JOB=$2" "$T/env" && grep -qx "OMPI_COMM_WORLD_RANK=$1" "$T/env"; then
      p=${e#/proc/}
      echo "${p%/environ}"
      return
    fi
  done
}
# wait (at most 60 s) until the CSV $1 has at least $2 rows
wait_rows() {
  k=0
  while [ $k -lt 1200 ]; do
    [ -f "$1" ] && [ $(($(wc -l <"$1") - 1)) -ge "$2" ] && return 0
    sleep 0.05
    k=$((k + 1))
  done
  return 1
}

# ---- the same bytes on 1, 2 and 3 ranks, and with 1 or 2 threads a rank ----
# (law and turning gaits, so that rows with and without a radius are both compared)
GRID="--freq 0.6,1.0 --amp 25,35 --waves 0.5,1,1.5 --turn 0,0.2 --duration 2 --quiet"
"$L" sweep $GRID --out "$T/ref.csv"
check "single-process reference" test "$(wc -l <"$T/ref.csv")" -eq 25
for np in 1 2 3; do
  expect 0 "" $MPIRUN -np $np "$L" sweep $GRID --out "$T/np$np.csv"
  check "-np $np: the same CSV as one process" cmp -s "$T/ref.csv" "$T/np$np.csv"
  check "-np $np: the same metadata" cmp -s "$T/ref.csv.json" "$T/np$np.csv.json"
done
expect 0 "" env OMP_NUM_THREADS=2 $MPIRUN --bind-to none -np 2 "$L" sweep $GRID --out "$T/omp2.csv"
check "-np 2, OMP_NUM_THREADS=2: the same CSV" cmp -s "$T/ref.csv" "$T/omp2.csv"
expect 0 "" $MPIRUN -np 3 "$L" sweep $GRID --threads 2 --out "$T/th2.csv"
check "-np 3 --threads 2: the same CSV" cmp -s "$T/ref.csv" "$T/th2.csv"
# the summary says how many ranks ran it
$MPIRUN -np 2 "$L" sweep --freq 1 --amp 30 --waves 1 --duration 1 --out "$T/sum.csv" >"$T/o" 2>"$T/e"
check "summary names the ranks ($(cat "$T/o"))" grep -q "on 2 MPI ranks" "$T/o"
# the CPG (the batched kernel runs it too)
CPG="--freq 0.8,1.0 --amp 30 --waves 0.5,1 --cpg --duration 2 --quiet"
"$L" sweep $CPG --out "$T/cpg_ref.csv"
expect 0 "" $MPIRUN -np 3 "$L" sweep $CPG --out "$T/cpg3.csv"
check "CPG sweep, -np 3: the same CSV" cmp -s "$T/cpg_ref.csv" "$T/cpg3.csv"
# a 3-D model (the planar one through the 3-D path, --3d): the rows with vz_mps, pitch_mean_rad
D3="--3d --freq 1 --amp 25,35 --waves 0.5,1 --duration 2 --quiet"
"$L" sweep $D3 --out "$T/d3_ref.csv"
check "3-D sweep: the 3-D columns" grep -q ",vz_mps,pitch_mean_rad,status$" "$T/d3_ref.csv"
expect 0 "" $MPIRUN -np 3 "$L" sweep $D3 --out "$T/d3_3.csv"
check "3-D sweep, -np 3: the same CSV" cmp -s "$T/d3_ref.csv" "$T/d3_3.csv"

# ---- more ranks than gaits: 1 gait on 3 ranks, 2 gaits on 3 ranks ----
"$L" sweep --freq 1 --amp 30 --waves 1 --duration 2 --quiet --out "$T/one_ref.csv"
expect 0 "" $MPIRUN -np 3 "$L" sweep --freq 1 --amp 30 --waves 1 --duration 2 --quiet --out "$T/one.csv"
check "1 gait on 3 ranks: the same CSV" cmp -s "$T/one_ref.csv" "$T/one.csv"
"$L" sweep --freq 1 --amp 30 --waves 1,1.5 --duration 2 --quiet --out "$T/two_ref.csv"
expect 0 "" $MPIRUN -np 3 "$L" sweep --freq 1 --amp 30 --waves 1,1.5 --duration 2 --quiet --out "$T/two.csv"
check "2 gaits on 3 ranks: the same CSV" cmp -s "$T/two_ref.csv" "$T/two.csv"
# nothing left to run (a finished file resumed on 3 ranks): unchanged
expect 0 "" $MPIRUN -np 3 "$L" sweep $GRID --out "$T/np3.csv"
check "resuming a finished file on 3 ranks: unchanged" cmp -s "$T/ref.csv" "$T/np3.csv"

# ---- bad input, --help, a locked output under mpirun: rank 0 says it, every rank ends ----
expect 2 "--freq: 'nan' is not a finite number" $MPIRUN -np 3 "$L" sweep --freq nan --out "$T/bad.csv"
check "no file from a refused MPI sweep" test ! -e "$T/bad.csv"
expect 2 "unknown option" $MPIRUN -np 2 "$L" sweep --bogus --out "$T/bad.csv"
expect 0 "" $MPIRUN -np 2 "$L" sweep --help
check "--help on 2 ranks prints it once" test "$(grep -c '^usage: lighthill sweep' "$T/out")" -eq 1
# an output another sweep holds locked: exit 1 on rank 0, and the workers end
LONG="--freq 0.6 --amp 25 --waves 0.5 --duration 2000 --stop-distance 0 --threads 1 --quiet"
"$L" sweep $LONG --out "$T/long.csv" &
plong=$!
k=0
while [ ! -s "$T/long.csv" ] && [ $k -lt 200 ]; do sleep 0.05; k=$((k + 1)); done
expect 1 "is locked" $MPIRUN -np 3 "$L" sweep $LONG --out "$T/long.csv"
kill -TERM $plong
wait $plong
# a resume whose metadata does not match
expect 2 "does not match this run" $MPIRUN -np 2 "$L" sweep $GRID --dt 0.001 --out "$T/np2.csv"

# ---- ranks started with different commands or options (MPMD): every rank says so, exit 2, no
# hang (each case at most 30 s; a rank that waits forever fails it with 124) ----
SW="--freq 1 --amp 30 --waves 1 --duration 1 --quiet"
mismatch() { # DESCRIPTION PATTERN MPIRUN-ARGS...: exit 2, PATTERN on stderr once per rank
  d=$1 p=$2
  shift 2
  timeout 30 $MPIRUN "$@" >"$T/mo" 2>"$T/me"
  rc=$?
  check "$d: exit 2 (got $rc: $(head -c 300 "$T/me"))" test $rc -eq 2
  check "$d: both ranks say it: $(head -c 300 "$T/me")" test "$(grep -c -- "$p" "$T/me")" -eq 2
}
mismatch "sweep : swim" "rank 0 runs 'sweep', rank 1 runs 'swim'" \
  -np 1 "$L" sweep $SW --out "$T/mm.csv" : -np 1 "$L" swim --duration 1 --quiet
mismatch "swim : sweep" "rank 0 runs 'swim', rank 1 runs 'sweep'" \
  -np 1 "$L" swim --duration 1 --quiet : -np 1 "$L" sweep $SW --out "$T/mm.csv"
mismatch "sweep : optimize" "rank 0 runs 'sweep', rank 1 runs 'optimize'" \
  -np 1 "$L" sweep $SW --out "$T/mm.csv" : -np 1 "$L" optimize --evals 4 --duration 1 --quiet
mismatch "sweep : sweep with another option" "rank 1 runs it with other options (or the same in another order)" \
  -np 1 "$L" sweep $SW --out "$T/mm.csv" : -np 1 "$L" sweep $SW --out "$T/mm2.csv"
check "no output of a refused job" test ! -e "$T/mm.csv"
# the same non-MPI command on every rank still runs on each (and ends)
timeout 30 $MPIRUN -np 2 "$L" swim --duration 1 --json --quiet >"$T/so" 2>"$T/se"
check "swim on 2 ranks: exit 0 ($(head -c 300 "$T/se"))" test $? -eq 0
check "swim on 2 ranks: one JSON line each" test "$(grep -c '"status": "ok"' "$T/so")" -eq 2

# ---- the whole job killed mid-sweep (SIGTERM to mpiexec), then resumed: the same bytes ----
# (long enough runs that a kill lands mid-sweep: the whole grid takes several seconds even on
# idle cores with the batched kernel)
KGRID0="--freq 0.4:1.0:0.2 --amp 25:45:5 --waves 0.5:1.5:0.25 --duration 40 --stop-distance 0 --quiet"
KGRID="$KGRID0 --threads 1"
"$L" sweep $KGRID0 --out "$T/kref.csv" # (on every core)
$MPIRUN -np 3 "$L" sweep $KGRID --out "$T/kill.csv" >"$T/ko" 2>"$T/ke" &
mp=$!
wait_rows "$T/kill.csv" 8
kill -TERM $mp
wait $mp
rc=$?
n=$(($(wc -l <"$T/kill.csv") - 1))
check "killed job: exit status $rc is not 0" test $rc -ne 0
check "killed mid-sweep ($n of 100 rows kept)" sh -c "test $n -ge 8 && test $n -lt 100"
check "killed job: every row complete" complete "$T/kill.csv"
check "killed job: no temporary file left ($(ls -a "$T" | grep '\.tmp\.' | tr '\n' ' '))" \
  sh -c "! ls -a '$T' | grep -q '\.tmp\.'"
expect 0 "" $MPIRUN -np 2 "$L" sweep $KGRID --out "$T/kill.csv"
check "killed job resumed on 2 ranks = the undisturbed file" cmp -s "$T/kref.csv" "$T/kill.csv"

# ---- one rank dies (SIGKILL to rank 1): the job ends, saying which rank; resume: same bytes ----
LH_TEST_JOB=$T $MPIRUN -np 3 "$L" sweep $KGRID --out "$T/dead.csv" >"$T/do" 2>"$T/de" &
mp=$!
wait_rows "$T/dead.csv" 8
r1=$(rank_pid 1 "$T")
check "found rank 1 ($r1)" test -n "$r1"
[ -n "$r1" ] && kill -KILL "$r1"
wait $mp
rc=$?
n=$(($(wc -l <"$T/dead.csv") - 1))
check "a dead rank ends the job (exit $rc)" test $rc -ne 0
check "the job says which rank died: $(head -c 300 "$T/de")" grep -q "rank 1" "$T/de"
check "dead rank: $n rows kept, every one complete" sh -c "test $n -ge 8 && test $n -lt 100"
check "dead rank: every row complete" complete "$T/dead.csv"
check "dead rank: no temporary file left" sh -c "! ls -a '$T' | grep -q '\.tmp\.'"
expect 0 "" $MPIRUN -np 3 "$L" sweep $KGRID --out "$T/dead.csv"
check "resumed after a dead rank = the undisturbed file" cmp -s "$T/kref.csv" "$T/dead.csv"
finish test_mpi
