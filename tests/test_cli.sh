#!/bin/sh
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
expect 2 "\-\-mujoco-model" "$LH" bench --mujoco-model /dev/zero --duration 0.1 --no-sweep
echo '<mujoco><broken' >"$T/bad.xml"
if "$LH" bench --duration 0.1 --repeat 1 --no-sweep --json | grep -q '"mujoco_realtime_factor": null'; then
  ok # MuJoCo is not there: a bad model file cannot be told from a missing library
else
  expect 2 "\-\-mujoco-model" "$LH" bench --mujoco-model "$T/bad.xml" --duration 0.1 --repeat 1 --no-sweep
fi

finish test_cli
