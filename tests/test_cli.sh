#!/bin/sh
# SPDX-License-Identifier: MIT
# The command line: --help everywhere, clear errors with exit status 2 naming the option,
# divergence with exit status 1 and no partial output, the JSON and CSV outputs.
LH="$1"
[ -x "$LH" ] || { echo "usage: test_cli.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"

expect 0 "" "$LH" --help
for c in swim accel bench model sweep midlines lateral thrust transient; do
  expect 0 "" "$LH" $c --help
  grep -q "usage" "$T/out" || bad "$c --help prints no usage"
done
expect 2 "unknown command" "$LH" swimm
expect 2 "\-\-freq" "$LH" swim --freq abc
expect 2 "\-\-freq" "$LH" swim --freq nan
expect 2 "\-\-freq" "$LH" swim --freq 0
expect 2 "\-\-amp" "$LH" swim --amp 1e999
expect 2 "\-\-duration" "$LH" swim --duration -1
expect 2 "\-\-duration" "$LH" swim --duration 0
expect 2 "\-\-dt" "$LH" swim --dt 0
expect 2 "\-\-dt" "$LH" swim --dt -1e-3
expect 2 "longer than the run" "$LH" swim --dt 2 --duration 1
# the library's limits (lh_run_limits_check, lh_cycle_check, lh_sweep_size_check), named by option
expect 2 "\-\-duration: 2e+06 s is too long (at most 1e+06 s)" "$LH" swim --duration 2e6
expect 2 "\-\-duration/\-\-dt: .* steps is too many (at most 1000000000)" "$LH" swim --duration 1e5 --dt 1e-5
expect 2 "\-\-dt: 1e-08 s gives 100000000 steps a cycle" "$LH" thrust --dt 1e-8 --out "$T/th8.csv"
expect 2 "\-\-dt: 1e-08 s gives 100000000 steps a cycle" "$LH" lateral --dt 1e-8 --out "$T/la8.csv"
expect 2 "2.0001e+09 steps (at most 1e9)" "$LH" thrust --dt 1e-5 --cycle 20000 --out "$T/th9.csv"
expect 2 "\-\-ramp" "$LH" swim --ramp -1
expect 2 "\-\-bogus" "$LH" swim --bogus
expect 2 "needs a value" "$LH" swim --freq
expect 2 "\-\-every" "$LH" swim --every 0

# divergence: non-zero exit, when and where, and no partial output file
"$LH" model show | sed 's/"cd": 1.75/"cd": 100/' >"$T/cd100.json" # stiff drag: 5 ms steps blow up
expect 1 "diverged at t =" "$LH" swim --model "$T/cd100.json" --dt 0.005 --out "$T/div.csv"
[ ! -e "$T/div.csv" ] && ok || bad "a diverged run left $T/div.csv"
ls "$T" | grep -q tmp && bad "a diverged run left a temporary file" || ok
# a divergence at a dt well inside the stiffest joint's step: the start is violent (the set
# points jump at t = 0 against K_p = 1e6), a ramp is suggested, not a smaller dt
"$LH" model show | sed 's/"kp": 50/"kp": 1e6/' >"$T/kp1e6.json"
expect 1 "well inside .* the start is violent.*--ramp" "$LH" swim --model "$T/kp1e6.json" \
  --dt 1e-5 --amp 60 --duration 0.01

# JSON summary
expect 0 "" "$LH" swim --json --duration 3 --out "$T/ts.csv" --every 20
python3 - "$T/out" "$T/ts.csv" <<'PY' && ok || bad "swim --json / --out content"
import json, sys, csv
o = json.load(open(sys.argv[1]))
for k in ("speed", "x", "y", "yaw", "thrust", "max_motor_torque"):
    assert k in o, k
for k in ("reactive", "caudal", "lateral", "axial"):
    assert isinstance(o["thrust"][k], float), k
assert o["x"] < -0.5 and 0.1 < o["speed"] < 1.5, o
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 3 / 0.0005 / 20 + 1, len(rows)
for c in ("t", "x", "y", "yaw", "r_1", "r_14", "energy", "impulse_x", "p_motor", "p_drag",
          "p_caudal", "thrust_caudal_x", "thrust_axial_y", "max_motor_torque"):
    assert c in rows[0], c
assert abs(float(rows[-1]["t"]) - 3.0) < 1e-9
assert abs(float(rows[-1]["x"]) - o["x"]) < 1e-8
PY
# switches change the physics
"$LH" swim --json --duration 3 --no-caudal >"$T/nc" 2>/dev/null
python3 - "$T/out" "$T/nc" <<'PY' && ok || bad "--no-caudal"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert b["thrust"]["caudal"] == 0 and a["thrust"]["caudal"] > 0.1, (a, b)
assert abs(b["speed"] - a["speed"]) > 0.1 * a["speed"], (a["speed"], b["speed"])
PY

# accel
Z14='[0,0,0,0,0,0,0,0,0,0,0,0,0,0]'
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [-0.5, 0.05, 0, 0, 0, 0], \"tau\": $Z14}" >"$T/s.json"
expect 0 "" sh -c "\"$LH\" accel < \"$T/s.json\""
python3 - "$T/out" <<'PY' && ok || bad "accel output"
import json, sys
o = json.load(open(sys.argv[1]))
assert len(o["eta0_dot"]) == 6 and len(o["rddot"]) == 14
# straight, translating, no torque: the Munk couple turns the head, no axial added mass
assert o["eta0_dot"][5] != 0 and o["eta0_dot"][2] == 0
PY
echo "{\"r\": [0], \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": $Z14}" >"$T/b1.json"
expect 2 '"r"' sh -c "\"$LH\" accel < \"$T/b1.json\""
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": $Z14, \"x\": 1}" >"$T/b2.json"
expect 2 '"x"' sh -c "\"$LH\" accel < \"$T/b2.json\""
echo "{\"r\": $Z14," >"$T/b3.json"
expect 2 "JSON" sh -c "\"$LH\" accel < \"$T/b3.json\""
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": $Z14, \"hydro\": {\"caudal\": 1}}" >"$T/b4.json"
expect 2 "caudal" sh -c "\"$LH\" accel < \"$T/b4.json\""
# an escaped NUL in a key: cJSON alone reads "reactive\u0000x" as "reactive"
printf '%s' "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": $Z14, \"hydro\": {\"reactive\\u0000x\": false}}" >"$T/b5.json"
expect 2 'hydro.reactive\\u0000x: an escaped NUL' sh -c "\"$LH\" accel < \"$T/b5.json\""

# accel, hybrid: motors' accelerations imposed (rddot, tau null there), springs' torques given;
# the returned torques, given back as torques, return the imposed accelerations
echo "{\"r\": [0.1,0.02,-0.2,0.01,0.3,0,-0.1,0.05,0.2,-0.03,0,0.01,-0.2,0], \"rdot\": [1,0,-2,0.5,0,0,1,0,-1,0,2,0,0,0.3], \"eta0\": [-0.4, 0.05, 0, 0, 0, 0.2], \"tau\": [null,0.01,null,-0.02,null,0,null,0.03,null,0,null,0.01,null,0], \"rddot\": [3,null,-5,null,1,null,0.5,null,-2,null,4,null,7,null]}" >"$T/h.json"
expect 0 "" sh -c "\"$LH\" accel < \"$T/h.json\""
cp "$T/out" "$T/h.out"
/usr/bin/python3 - "$T/h.json" "$T/h.out" "$T/h2.json" <<'PY' && ok || bad "accel hybrid output"
import json, sys
i, o = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert len(o["tau"]) == 14 and len(o["rddot"]) == 14
for j in range(14):
    if i["rddot"][j] is not None:
        assert o["rddot"][j] == i["rddot"][j]
    else:
        assert o["tau"][j] == i["tau"][j]
json.dump({"r": i["r"], "rdot": i["rdot"], "eta0": i["eta0"], "tau": o["tau"]},
          open(sys.argv[3], "w"))
PY
expect 0 "" sh -c "\"$LH\" accel < \"$T/h2.json\""
/usr/bin/python3 - "$T/h.out" "$T/out" <<'PY' && ok || bad "accel: the hybrid torques give back the imposed accelerations"
import json, sys
h, f = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
S = 1 + sum(abs(x) for x in h["rddot"])
assert all(abs(a - b) <= 1e-12 * S for a, b in zip(h["rddot"], f["rddot"])), (h, f)
assert all(abs(a - b) <= 1e-12 * S for a, b in zip(h["eta0_dot"], f["eta0_dot"])), (h, f)
PY
N13='null,null,null,null,null,null,null,null,null,null,null,null,null'
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": [1,$N13], \"rddot\": [1,$N13]}" >"$T/b5.json"
expect 2 "exactly one" sh -c "\"$LH\" accel < \"$T/b5.json\""
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"rddot\": [\"x\",0,0,0,0,0,0,0,0,0,0,0,0,0]}" >"$T/b6.json"
expect 2 '"rddot"\[0\]' sh -c "\"$LH\" accel < \"$T/b6.json\""
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"tau\": [null,0,0,0,0,0,0,0,0,0,0,0,0,0]}" >"$T/b7.json"
expect 2 '"tau"\[0\]' sh -c "\"$LH\" accel < \"$T/b7.json\""
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0,0,0,0,0,0], \"rddot\": [1e308,0,0,0,0,0,0,0,0,0,0,0,0,0]}" >"$T/b8.json"
expect 1 "not finite" sh -c "\"$LH\" accel < \"$T/b8.json\""

# --quadrature: the exact lateral drag integrals agree with Gauss-6 to 1e-4 on the cruising speed
expect 2 "\-\-quadrature" "$LH" swim --quadrature trapez
expect 2 "\-\-quadrature" "$LH" swim --quadrature exact --quadrature gauss
expect 0 "" "$LH" swim --quadrature exact --json --duration 4
cp "$T/out" "$T/exact.json"
expect 0 "" "$LH" swim --quadrature gauss --json --duration 4
python3 - "$T/exact.json" "$T/out" <<'PY' && ok || bad "--quadrature exact vs gauss"
import json, sys
e, g = (json.load(open(p)) for p in sys.argv[1:])
assert e["speed"] != g["speed"], "the option changed nothing"
assert abs(e["speed"] - g["speed"]) < 1e-4 * g["speed"], (e["speed"], g["speed"])
PY
"$LH" bench --quadrature exact --duration 0.2 | grep -q "exact drag integrals" && ok || bad "bench --quadrature exact"

# bench --json: every measurement present and positive (a benchmark, so no speed is asserted)
expect 0 "" "$LH" bench --duration 0.5 --repeat 1 --no-sweep --json
python3 - "$T/out" <<'PY' && ok || bad "bench --json keys"
import json, sys
o = json.load(open(sys.argv[1]))
for k in ("evals_per_s", "realtime_factor_step", "realtime_factor_run",
          "realtime_factor_batch_per_robot", "dp54_over_rk4_evals", "dp54_loose_over_rk4_evals"):
    assert o[k] > 0, (k, o[k])
assert o["rk4_rhs_evals"] == 1 + 4 * 1000 and o["sweep_wall_s"] is None, o
assert o["mujoco_realtime_factor"] is None or o["step_over_mujoco"] > 0, o
PY
expect 2 "\-\-threads" "$LH" bench --threads 0
# bench --scaling: chains of 1 to 200 modules (no cap), planar and 3-D, every cost positive
expect 0 "" "$LH" bench --scaling --repeat 1 --json
python3 - "$T/out" <<'PY' && ok || bad "bench --scaling --json"
import json, sys
o = json.load(open(sys.argv[1]))
rows = o["scaling"]
assert [r["modules"] for r in rows] == [1, 2, 5, 10, 20, 50, 100, 200], rows
assert rows[-1]["bodies"] == 401, rows[-1]
for r in rows:
    for k in ("planar", "3d"):
        assert r[k + "_us_per_step"] > 0, (k, r)
        assert abs(r[k + "_us_per_module_step"] * r["modules"] - r[k + "_us_per_step"]) < 1e-9 * r[k + "_us_per_step"], r
assert o["per_module_200_over_20"]["planar"] > 0 and o["per_module_200_over_20"]["3d"] > 0, o
PY
expect 0 "" "$LH" bench --scaling --repeat 1
grep -q "per module per step, 200 modules against 20: planar" "$T/out" && ok || bad "bench --scaling table: $(cat "$T/out")"
expect 2 "\-\-scaling: times its own" "$LH" bench --scaling --model eel12
expect 2 "\-\-mujoco-model" "$LH" bench --mujoco-model /dev/zero --duration 0.1 --no-sweep
echo '<mujoco><broken' >"$T/bad.xml"
if "$LH" bench --duration 0.1 --repeat 1 --no-sweep --json | grep -q '"mujoco_realtime_factor": null'; then
  ok # MuJoCo is not there: a bad model file cannot be told from a missing library
else
  expect 2 "\-\-mujoco-model" "$LH" bench --mujoco-model "$T/bad.xml" --duration 0.1 --repeat 1 --no-sweep
fi

# ---- zero amplitude: no swim, so n/a (null) with the reason, never nan ----
expect 0 "" "$LH" swim --amp 0 --duration 3
grep -qi "nan" "$T/out" && bad "swim --amp 0 prints nan: $(cat "$T/out")" || ok
grep -q "mean thrust         n/a (no swimming direction" "$T/out" && ok || bad "thrust n/a: $(cat "$T/out")"
grep -q "cost of transport   n/a (the head did not move); Froude efficiency n/a" "$T/out" && ok ||
  bad "cost of transport n/a: $(cat "$T/out")"
grep -q "warning             no_motion: the head did not move" "$T/out" && ok || bad "no_motion warning"
expect 0 "" "$LH" swim --amp 0 --duration 3 --json
python3 - "$T/out" <<'PY' && ok || bad "swim --amp 0 --json: nulls and warnings"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["speed"] == 0 and j["warnings"] == ["no_motion", "no_power"], j
for k in ("cost_of_transport", "energy_per_m_j", "efficiency"):
    assert j[k] is None, k
assert all(v is None for v in j["thrust"].values()), j["thrust"]
PY
expect 0 "" "$LH" bench --amp 0 --duration 2 --repeat 1 --no-sweep
grep -qi "nan" "$T/out" && bad "bench --amp 0 prints nan: $(cat "$T/out")" || ok
grep -q "speed difference n/a (RK4's speed is 0" "$T/out" && ok || bad "bench n/a: $(cat "$T/out")"

# ---- speeds that are no cruising speed: a spinning gait, a run of one or two periods ----
expect 0 "" "$LH" swim --amp 30 --turn 4 --json
grep -q '"warnings": \["spinning"\]' "$T/out" && ok || bad "spinning JSON: $(cat "$T/out")"
expect 0 "" "$LH" swim --amp 30 --turn 4
grep -q "warning             spinning: the head turns on a circle of radius 0.08" "$T/out" && ok ||
  bad "spinning summary: $(cat "$T/out")"
grep -q "^  cruising speed" "$T/out" && bad "a chord called a cruising speed" || ok
for d in 1 2; do
  expect 0 "" "$LH" swim --duration $d --json
  grep -q '"warnings": \["startup"\]' "$T/out" && ok || bad "startup ($d s): $(cat "$T/out")"
done
expect 0 "" "$LH" swim --duration 2
grep -q "warning             startup: the last full period (2 of the run) is still the start" \
  "$T/out" && ok || bad "startup summary: $(cat "$T/out")"
expect 0 "" "$LH" swim --duration 3 --json
grep -q '"warnings": \[\]' "$T/out" && ok || bad "3 periods flagged: $(cat "$T/out")"
# (a ramp lengthens the start: 1 s of ramp at 1 Hz wants 4 periods)
expect 0 "" "$LH" swim --duration 3.5 --ramp 1 --json
grep -q '"warnings": \["startup"\]' "$T/out" && ok || bad "startup with a ramp: $(cat "$T/out")"

# ---- the torque limit by its name; saturation reported next to it ----
expect 0 "" "$LH" swim --amp 45 --saturate --duration 3 --json
python3 - "$T/out" <<'PY' && ok || bad "exceeds_torque_limit, torque_limited, saturated_fraction"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["exceeds_torque_limit"] is j["torque_limited"] is False, j
assert j["torque_limit"] == 0.57 and j["saturated_fraction"] > 0.1, j
PY
expect 0 "" "$LH" swim --amp 45 --duration 3 --json
grep -q '"exceeds_torque_limit": true, "torque_limited": true' "$T/out" && ok ||
  bad "exceeds_torque_limit: $(cat "$T/out")"

# ---- every option each command's parser accepts: in its --help, and refused when repeated ----
# (the candidates are every "--option" literal of app/*.c; an option is accepted by a command when
# the command does not call it unknown; each needs a valid value here, or is a flag)
SRC=$(cd "$(dirname "$0")/.." && pwd)
optval() { # the value given with option $1 ("" for a flag, "?" when this table lacks it)
  case $1 in
  --3d | --cpg | --law | --json | --quiet | --saturate | --scaling | --thrust | --no-* | --start-ground) echo "" ;;
  --current) echo 0.1,0 ;;
  --surface) echo 0.5 ;; --ground) echo 0 ;; --ground-slope) echo 5 ;; --mu) echo 0.3,0.3,0.6 ;;
  --also) echo "freq=1" ;; --amp) echo 25 ;; --atol) echo 1e-6 ;; --rtol) echo 1e-4 ;;
  --cycle) echo 3 ;; --design) echo 10 ;; --dt) echo 0.0005 ;; --duration) echo 10 ;;
  --evals) echo 20 ;; --every) echo 10 ;; --fps) echo 25 ;; --freq) echo 1 ;;
  --integrator) echo rk4 ;; --length) echo 5 ;; --model) echo m.json ;;
  --mujoco-model) echo "$SRC/bench/mujoco_amphibot_planar_rk4.xml" ;;
  --objective) echo speed ;; --out) echo "$T/o.csv" ;; --param) echo "segment.length[7]=0.1:0.3" ;;
  --per-period) echo 1 ;; --periods) echo 3 ;; --pitch-* | --roll-* | --cpg-pitch-* | --cpg-roll-*) echo 5 ;;
  --preset) echo forward ;; --quadrature) echo gauss ;; --ramp) echo 1 ;; --repeat) echo 1 ;;
  --recording) echo "$T/r.json" ;;
  --seed) echo 1 ;; --servo) echo pd ;; --size) echo 640x360 ;; --snapshots) echo 10 ;;
  --speed-metric) echo earth ;; --speeds) echo "$T/s.csv" ;; --starts) echo 2 ;;
  --stop-distance) echo 1 ;; --threads) echo 1 ;; --turn) echo 0 ;; --waves) echo 0.5 ;;
  --xtol) echo 1e-4 ;; --min-speed) echo 0.1 ;; --roll-weight) echo 1 ;; *) echo "?" ;;
  esac
}
opts=$(grep -oh '"--[a-z0-9-]*"' "$SRC"/app/*.c | tr -d '"' | sort -u | grep -v '^--help$')
for c in swim accel bench "model show" "model check" sweep midlines lateral thrust transient \
  view animate optimize; do
  "$LH" $c --help >"$T/help" 2>&1
  nacc=0
  for o in $opts; do
    v=$(optval "$o")
    "$LH" $c $o $v $o $v --zz-unknown </dev/null >/dev/null 2>"$T/e1"
    if grep -q -e "unknown option '$o'" -e "unknown argument '$o'" -e "^lighthill [a-z]*: $o is not used" "$T/e1"; then
      continue # not an option of this command
    fi
    nacc=$((nacc + 1))
    [ "$v" = "?" ] && { bad "$c accepts $o: give it a value in test_cli.sh's optval"; continue; }
    grep -qE -e "(^|[][ ,(])$o([] ,)=]|$)" "$T/help" || bad "$c accepts $o, which its --help does not document"
    case "$c $o" in "view --also" | "optimize --param") continue ;; esac # repeatable, documented
    grep -q "is given twice" "$T/e1" && ok || bad "$c $o $v $o $v: not refused as repeated: $(head -c 200 "$T/e1")"
  done
  [ "$nacc" -gt 0 ] || [ "$c" = "model check" ] && ok || bad "$c: no option accepted (is the probe broken?)"
done
grep -q "\-\-rtol R .*relative tolerance, dimensionless" "$T/help" && ok || bad "optimize --help: --rtol without its unit"

# a refused time step names the options given, or the defaults used as defaults
expect 2 "^lighthill swim: \-\-dt: 0.01 s does not resolve the fastest mode of joint" "$LH" swim --dt 0.01
grep -q "\-\-freq" "$T/err" && bad "swim --dt 0.01 names --freq, which was not given" || ok
expect 2 "^lighthill swim: the model's gait frequency 1 Hz (no \-\-freq given) with \-\-dt: the period" "$LH" swim --dt 0.1
expect 2 "^lighthill swim: \-\-freq with the default \-\-dt 0.0005 s: the period 1/200 Hz" "$LH" swim --freq 200
expect 2 "^lighthill swim: \-\-freq with \-\-dt: the period" "$LH" swim --freq 100 --dt 0.001
"$LH" model show | sed 's/"kd": 0.25/"kd": 25/' >"$T/kd.json" # a stiff motor
expect 2 "^lighthill swim: the default \-\-dt 0.0005 s: 0.0005 s does not resolve" "$LH" swim --model "$T/kd.json"

# swim --out: at most 1e7 rows, refused before the run with the size and the way out
expect 2 "\-\-out: 2e+08 rows .* about 203 GB: at most 1e+07 rows; give \-\-every 21 or more" \
  "$LH" swim --duration 1e5 --every 1 --out "$T/big.csv"
expect 2 "about 20.3 GB" "$LH" swim --duration 1e5 --out "$T/big.csv"
check "a refused time series leaves no file" test ! -e "$T/big.csv"
# below the cap but above about 1 GB: written, after a warning with its size (stopped at once here)
timeout -s TERM 3 "$LH" swim --duration 12000 --out "$T/w.csv" >/dev/null 2>"$T/w.err"
grep -q "^lighthill swim: warning: \-\-out will be about 2.4[0-9]* GB (2.4e+06 rows" "$T/w.err" && ok ||
  bad "no size warning: $(cat "$T/w.err")"
check "a stopped time series leaves no file" test ! -e "$T/w.csv"
ls "$T" | grep -q "w.csv" && bad "a temporary of w.csv is left: $(ls "$T")" || ok

# bench --mujoco-model: only the model's matched chain (bodies, a planar root, hinges, actuators)
if "$LH" bench --duration 0.1 --repeat 1 --no-sweep --json | grep -q '"mujoco_realtime_factor": null'; then
  ok # MuJoCo is not there
else
  expect 2 "\-\-mujoco-model: .*mujoco_amphibot_planar_rk4.xml is not the matched chain of the model eel12 (it has 15 bodies, 17 joints and 7 actuators; the model's chain has 25 bodies, 27 joints" \
    "$LH" bench --model "$SRC/models/eel12.json" --mujoco-model "$SRC/bench/mujoco_amphibot_planar_rk4.xml" --duration 0.1 --repeat 1 --no-sweep
  printf '<junk' >"$T/junk.xml" # not XML: MuJoCo's parse error, on one line
  expect 2 "\-\-mujoco-model: no MuJoCo model (MuJoCo could not load it: XML parse error" \
    "$LH" bench --mujoco-model "$T/junk.xml" --duration 0.1 --repeat 1 --no-sweep
  check "bench's MuJoCo error on one line ($(cat "$T/err"))" test "$(wc -l <"$T/err")" -eq 1
  expect 0 "" "$LH" bench --model "$SRC/models/eel12.json" --duration 0.1 --repeat 1 --no-sweep --json
  python3 - "$T/out" <<'PY' && ok || bad "bench on eel12 with the AmphiBot chain: no ratio"
import json, sys
o = json.load(open(sys.argv[1]))
assert o["step_over_mujoco"] is None and "not the matched chain" in o["mujoco"], o
PY
  expect 0 "" "$LH" bench --mujoco-model "$SRC/bench/mujoco_amphibot_planar_rk4.xml" --duration 0.1 --repeat 1 --no-sweep --json
  python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['step_over_mujoco'] > 0" "$T/out" && ok || bad "bench with the matched chain: no ratio"
fi

finish test_cli
