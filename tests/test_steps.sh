#!/bin/sh
# SPDX-License-Identifier: MIT
# The step check on the command line: a gait period not resolved by the step, or a step beyond
# what RK4 resolves for the stiffest joint, is bad input (exit 2, naming --freq and --dt, or the
# model's frequency and the default dt where they were not given, and the joint, saying what dt
# would do), refused before any run; steps that resolve both run.
LH="$1"
[ -x "$LH" ] || { echo "usage: test_steps.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"

# the gait period must span at least 20 steps
expect 2 "\-\-freq" "$LH" swim --freq 1e9 --duration 2 --json
expect 2 "not resolved" "$LH" swim --freq 1000 --duration 1
expect 2 "\-\-freq" "$LH" midlines --freq 1000 --out "$T/m.csv"
[ ! -e "$T/m.csv" ] && ok || bad "a refused run left $T/m.csv"
expect 0 "" "$LH" swim --freq 100 --duration 0.1 --quiet
# the step must resolve the stiffest joint: AmphiBot III at 5e-4 s runs, at 0.05 s is refused
expect 0 "" "$LH" swim --duration 1 --quiet
expect 2 "joint 1" "$LH" swim --dt 0.05
expect 2 "use dt <=" "$LH" swim --dt 0.05
expect 2 "\-\-duration" "$LH" swim --dt 1e299 --duration 1e308
expect 2 "\-\-dt" "$LH" swim --dt 1e299 --duration 1e5
expect 2 "the model's gait frequency 1 Hz (no \-\-freq given) with \-\-dt: the period 1/1 Hz" "$LH" swim --dt 0.5 --duration 10
expect 2 "^lighthill swim: \-\-freq with \-\-dt: the period 1/2 Hz" "$LH" swim --freq 2 --dt 0.5 --duration 10
# K_p = 1e4 N m/rad on every motor: refused at 5e-4 s, runs at 5e-5 s
"$LH" model show | sed 's/"kp": 50/"kp": 10000/' >"$T/kp.json"
grep -q '"kp": 10000' "$T/kp.json" && ok || bad "could not write the stiff model"
expect 2 "K_p = 10000" "$LH" swim --model "$T/kp.json" --dt 5e-4
expect 0 "" "$LH" swim --model "$T/kp.json" --dt 5e-5 --duration 0.2 --quiet
# a sweep refuses a grid with a bad cell before running any
expect 2 "not resolved" "$LH" sweep --freq 1,1000 --amp 25 --waves 0.5 --turn 0 --out "$T/s.csv"
[ ! -e "$T/s.csv" ] && ok || bad "a refused sweep left $T/s.csv"
# the adaptive integrator: no fixed-step refusal (the controller handles the stiff motors), its
# tolerances checked, its evaluations counted; the per-step cycle measurements stay RK4
expect 0 "" "$LH" swim --model "$T/kp.json" --integrator dp54 --duration 0.5 --quiet
expect 2 "\-\-rtol" "$LH" swim --integrator dp54 --rtol 5
expect 2 "\-\-atol" "$LH" swim --integrator dp54 --atol -1
expect 2 "\-\-rtol" "$LH" swim --rtol 1e-3
expect 2 "\-\-integrator" "$LH" swim --integrator euler
expect 2 "\-\-integrator" "$LH" lateral --integrator dp54 --out "$T/l.csv"
expect 0 "" "$LH" swim --json --duration 2
python3 - "$T/out" <<'PY' && ok || bad "swim --json rhs_evals (RK4: 1 + 4 a step)"
import json, sys
o = json.load(open(sys.argv[1]))
assert o["integrator"] == "rk4" and o["rhs_evals"] == 1 + 4 * 4000 and o["steps"] == 4000, o
PY
expect 0 "" "$LH" swim --json --duration 2 --integrator dp54
python3 - "$T/out" <<'PY' && ok || bad "swim --json with dp54"
import json, sys
o = json.load(open(sys.argv[1]))
assert o["integrator"] == "dp54" and 0 < o["rhs_evals"] < 1 + 4 * 4000 and o["speed"] > 0.5, o
PY

finish test_steps
