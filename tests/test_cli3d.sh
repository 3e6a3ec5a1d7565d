#!/bin/sh
# SPDX-License-Identifier: MIT
# The 3-D command line (docs/3d.md): the pitch-wave options, the 3-D model keys and their errors,
# swim --json / --out on a 3-D model, --3d on a planar one.
LH="$1"
SRC="$2"
[ -x "$LH" ] && [ -d "$SRC/models" ] || { echo "usage: test_cli3d.sh lighthill SOURCE_DIR"; exit 2; }
. "$(dirname "$0")/harness.sh"
EEL="$SRC/models/eel3d.json"

for v in abc nan inf 1e308 -1e308 ""; do
  expect 2 "\-\-pitch-amp" "$LH" swim --model "$EEL" --pitch-amp "$v" --duration 1
done
expect 2 "\-\-pitch-offset" "$LH" swim --model "$EEL" --pitch-offset 200 --duration 1
expect 2 "\-\-pitch-offset" "$LH" swim --model "$EEL" --pitch-amp 100 --pitch-offset 90 --duration 1
expect 2 "\-\-pitch-waves" "$LH" swim --model "$EEL" --pitch-waves 1e9 --duration 1
expect 2 "\-\-pitch-phase" "$LH" swim --model "$EEL" --pitch-phase 1000 --duration 1
expect 2 "given twice" "$LH" swim --model "$EEL" --pitch-amp 1 --pitch-amp 2
expect 2 "no pitch motor" "$LH" swim --pitch-amp 10 --duration 1
# a model file's pitch law on a planar model: refused at load, naming the key and its line
"$LH" model show | sed 's/"amplitude_deg": *25/"amplitude_deg": 25, "pitch_amplitude_deg": 5/' >"$T/pitch2d.json"
expect 0 "" grep -q pitch_amplitude_deg "$T/pitch2d.json"
expect 2 "pitch2d.json:[0-9]*: gait.pitch_amplitude_deg: the model has no pitch motor" "$LH" swim --model "$T/pitch2d.json" --duration 1
expect 2 "no pitch motor" "$LH" lateral --model "$T/pitch2d.json" --out "$T/lat2d.csv"
# DP54 on a 3-D model (docs/3d.md, State and integrator): the RK4 swim to its tolerance
"$LH" swim --model "$EEL" --pitch-offset 1 --duration 4 --json >"$T/rk.json" &&
  "$LH" swim --model "$EEL" --pitch-offset 1 --duration 4 --integrator dp54 --rtol 1e-6 --atol 1e-8 --json >"$T/dp.json" &&
/usr/bin/python3 - "$T/rk.json" "$T/dp.json" <<'PY' && ok || bad "swim --integrator dp54 on a 3-D model"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert b["rhs_evals"] < a["rhs_evals"] and b["z"] < -0.05, (a["rhs_evals"], b["rhs_evals"])
for k in ("x", "y", "z", "yaw", "pitch", "roll", "speed"):
    assert abs(a[k] - b[k]) < 1e-7, (k, a[k], b[k])
PY
for v in 0 1 nan abc; do
  expect 2 "\-\-rtol" "$LH" swim --model "$EEL" --integrator dp54 --rtol "$v" --duration 1
  expect 2 "\-\-atol" "$LH" swim --model "$EEL" --integrator dp54 --atol "$v$v" --duration 1
done
# the ideal servo on a 3-D model: the motors follow the yaw and pitch laws exactly; the torques
# they take reported as in the plane (peak torque, powers)
expect 0 "" "$LH" swim --model "$EEL" --servo ideal --pitch-offset 1 --duration 3 --json
/usr/bin/python3 - "$T/out" <<'PY' && ok || bad "swim --servo ideal on a 3-D model"
import json, math, sys
o = json.load(open(sys.argv[1]))
assert o["status"] == "ok" and o["z"] < -0.05, o
assert math.isfinite(o["max_motor_torque"]) and o["max_motor_torque"] > 0.1, o
assert o["power"]["motor_positive"] > 0, o["power"]
PY
expect 2 "\-\-servo" "$LH" swim --model "$EEL" --servo ideall --duration 1
# the planar AmphiBot III with the ideal servo through the 3-D path (--3d): the planar run's speed,
# peak torque and powers
"$LH" swim --servo ideal --duration 4 --json >"$T/ip.json" && "$LH" swim --servo ideal --3d --duration 4 --json >"$T/i3.json" &&
/usr/bin/python3 - "$T/ip.json" "$T/i3.json" <<'PY' && ok || bad "swim --servo ideal --3d = the planar ideal servo"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
pairs = [(a["speed"], b["speed"]), (a["max_motor_torque"], b["max_motor_torque"])]
pairs += [(a["power"][k], b["power"][k]) for k in ("motor", "motor_positive", "drag", "caudal")]
assert all(abs(x - y) <= 1e-9 * abs(x) for x, y in pairs), pairs
PY

# the CPG for every motor (docs/3d.md): --cpg-pitch-* and --cpg-roll-*, degrees; bad values exit 2
# naming the option; they need --cpg and motors of their axis
for o in amp lag offset; do
  for v in abc nan inf 1e308 -1e308 ""; do
    expect 2 "\-\-cpg-pitch-$o" "$LH" swim --model "$EEL" --cpg --cpg-pitch-$o "$v" --duration 1
  done
  expect 2 "\-\-cpg-pitch-$o.*given twice\|given twice.*\-\-cpg-pitch-$o" "$LH" swim --model "$EEL" --cpg --cpg-pitch-$o 1 --cpg-pitch-$o 2
  expect 2 "\-\-cpg-pitch-$o: .*add \-\-cpg" "$LH" swim --model "$EEL" --cpg-pitch-$o 1 --duration 1
  expect 2 "\-\-cpg-pitch-$o: the model amphibot3 has no pitch motor" "$LH" swim --cpg --cpg-pitch-$o 1 --duration 1
  expect 2 "\-\-cpg-roll-$o: the model eel3d has no roll motor" "$LH" swim --model "$EEL" --cpg --cpg-roll-$o 1 --duration 1
done
expect 2 "\-\-cpg-pitch-offset: the set points reach" "$LH" swim --model "$EEL" --cpg --cpg-pitch-amp 100 --cpg-pitch-offset 90 --duration 1
expect 2 "\-\-cpg-pitch-lag: .*bound" "$LH" swim --model "$EEL" --cpg --cpg-pitch-lag 400 --duration 1
# a CPG pitch offset dives as the law's does, the mirror image climbs; offset 0 stays level; the
# model file's key gives the same run bit for bit
for c in "1 dive" "-1 climb" "0 level"; do
  set -- $c
  expect 0 "" "$LH" swim --model "$EEL" --cpg --cpg-pitch-offset "$1" --duration 6 --json
  cp "$T/out" "$T/cpg_$2.json"
done
"$LH" model show --model "$EEL" | sed 's/"gait": {/"gait": {"cpg_pitch_offset_deg": 1, "controller": "cpg", /' | sed 's/"controller": "law",//' >"$T/cpgdive.json"
expect 0 "" "$LH" swim --model "$T/cpgdive.json" --duration 6 --json
/usr/bin/python3 - "$T/cpg_dive.json" "$T/cpg_climb.json" "$T/cpg_level.json" "$T/out" <<'PY' && ok || bad "per-axis CPG: dive, climb, level, file key"
import json, sys
d, c, l, f = (json.load(open(p)) for p in sys.argv[1:5])
assert d["z"] < -0.2 and abs(c["z"] + d["z"]) < 1e-9 and abs(l["z"]) < 1e-9, (d["z"], c["z"], l["z"])
assert d["gait"]["cpg_pitch_offset_deg"] == 1 and "cpg_roll_amp_deg" not in d["gait"], d["gait"]
assert {k: v for k, v in f.items() if k != "wall_s"} == {k: v for k, v in d.items() if k != "wall_s"}
PY

# the roll wave's options (docs/3d.md, Gaits): eel3d with its pitch joints turned into roll joints
sed 's/"pitch"/"roll"/g' "$EEL" >"$T/roll.json"
for o in amp waves offset phase; do
  for v in abc nan inf 1e308 -1e308 ""; do
    expect 2 "\-\-roll-$o" "$LH" swim --model "$T/roll.json" --roll-$o "$v" --duration 1
  done
  expect 2 "\-\-roll-$o: the model eel3d has no roll motor" "$LH" swim --model "$EEL" --roll-$o 1 --duration 1
done
expect 2 "\-\-roll-offset" "$LH" swim --model "$T/roll.json" --roll-offset 200 --duration 1
expect 2 "\-\-roll-phase" "$LH" swim --model "$T/roll.json" --roll-phase 1000 --duration 1
expect 2 "given twice" "$LH" swim --model "$T/roll.json" --roll-amp 1 --roll-amp 2
# the options set the model file's gait.roll_* (the same run, bitwise), and the law drives the
# roll motors: an offset rolls the head; the mirror image of (A, offset) is (-A, -offset)
sed 's/"ramp": 1}/"ramp": 1, "roll_amplitude_deg": 8, "roll_waves": 0.5, "roll_offset_deg": 5, "roll_phase_deg": 30}/' "$T/roll.json" >"$T/rollg.json"
RS="--duration 3 --dt 2.5e-4 --json"
expect 0 "" "$LH" swim --model "$T/rollg.json" $RS
cp "$T/out" "$T/rk.json"
expect 0 "" "$LH" swim --model "$T/roll.json" --roll-amp 8 --roll-waves 0.5 --roll-offset 5 --roll-phase 30 $RS
cp "$T/out" "$T/ro.json"
expect 0 "" "$LH" swim --model "$T/roll.json" --amp -20 --roll-amp -8 --roll-waves 0.5 --roll-offset -5 --roll-phase 30 $RS
cp "$T/out" "$T/rm.json"
expect 0 "" "$LH" swim --model "$T/roll.json" $RS
/usr/bin/python3 - "$T/rk.json" "$T/ro.json" "$T/rm.json" "$T/out" <<'PY' && ok || bad "--roll-* options"
import json, sys
k, o, m, z = (json.load(open(f)) for f in sys.argv[1:])
assert k["x"] == o["x"] and k["roll"] == o["roll"] and k["quat"] == o["quat"], (k["x"], o["x"])
assert o["gait"]["roll_offset_deg"] == 5 and o["gait"]["roll_amp_deg"] == 8, o["gait"]
assert abs(z["roll"]) < 1e-9 and abs(o["roll"] - z["roll"]) > 1e-3, (z["roll"], o["roll"])
for key, sign in (("x", 1), ("z", 1), ("pitch", 1), ("y", -1), ("yaw", -1), ("roll", -1)):
    assert abs(o[key] - sign * m[key]) <= 1e-9 * (1 + abs(o[key])), (key, o[key], m[key])
PY
expect 0 "" "$LH" swim --model "$EEL" --duration 1 --json
check "no roll law in the JSON of a model without roll motors" sh -c "! grep -q roll_amp_deg '$T/out'"

# a 3-D swim: JSON with depth and attitude, CSV with z
expect 0 "" "$LH" swim --model "$EEL" --pitch-offset 2 --duration 4 --json --out "$T/e.csv" --every 100
/usr/bin/python3 - "$T/out" "$T/e.csv" <<'PY' && ok || bad "3-D swim --json / --out"
import json, sys, csv, math
o = json.load(open(sys.argv[1]))
for k in ("z", "pitch", "roll", "quat"):
    assert k in o, k
assert len(o["quat"]) == 4 and abs(sum(q * q for q in o["quat"]) - 1) < 1e-12, o["quat"]
assert o["z"] < -0.05, o["z"]
assert abs(o["gait"]["pitch_offset_deg"] - 2) < 1e-12, o["gait"]
rows = list(csv.DictReader(open(sys.argv[2])))
for c in ("t", "x", "y", "z", "yaw", "pitch", "roll", "q_w", "v_z", "omega_x", "r_1", "r_12",
          "rdot_12", "rd_12", "tau_12", "energy"):
    assert c in rows[0], c
assert abs(float(rows[-1]["z"]) - o["z"]) < 1e-8
PY
# the planar model forced through the 3-D path: the planar swim
expect 0 "" "$LH" swim --duration 2 --json
cp "$T/out" "$T/planar.json"
expect 0 "" "$LH" swim --duration 2 --json --3d
/usr/bin/python3 - "$T/planar.json" "$T/out" <<'PY' && ok || bad "--3d = planar"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert "z" not in a and b["z"] == 0, (a.keys(), b["z"])
for k in ("x", "y", "yaw", "speed"):
    assert abs(a[k] - b[k]) <= 1e-10 * (1 + abs(a[k])), (k, a[k], b[k])
PY
# ... and the same powers and energy figures, with the servo's limits on
expect 0 "" "$LH" swim --duration 3 --json --saturate
cp "$T/out" "$T/planar_sat.json"
expect 0 "" "$LH" swim --duration 3 --json --saturate --3d
/usr/bin/python3 - "$T/planar_sat.json" "$T/out" <<'PY' && ok || bad "--3d = planar: powers"
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
pairs = [(a["power"][k], b["power"][k], k) for k in a["power"]]
pairs += [(a[k], b[k], k) for k in ("cost_of_transport", "energy_per_m_j", "efficiency",
                                     "saturated_fraction", "max_motor_torque")]
for x, y, k in pairs:
    assert abs(x) > 1e-3 and abs(x - y) <= 1e-9 * (1 + abs(x)), (k, x, y)
PY

# model keys: bad values and types name the key
bad_key() { # PATTERN SED-EXPRESSION
  sed "$2" "$EEL" >"$T/bad.json"
  expect 2 "$1" "$LH" model check "$T/bad.json"
}
bad_key "axis.*unknown axis" 's/"axis": \["yaw", "pitch"/"axis": ["yaw", "sideways"/'
bad_key "axis.*array of 3 axes\|axis.*expected 12" 's/"axis": \["yaw", "pitch", "yaw"/"axis": ["yaw", "pitch"/'
bad_key "axis.*expected" 's/"axis": \["yaw", "pitch"/"axis": [true, "pitch"/'
bad_key "width.*must be >= 0" 's/"width": 0.040/"width": -0.0664/'
bad_key "width.*expected a number" 's/"width": 0.040/"width": "wide"/'
bad_key "width.*exceeds" 's/"width": 0.040/"width": 1e308/'
bad_key "centre_of_buoyancy.*3 numbers" 's/\[0.0391129032258065, 0, 0.005\]/[0.0391129032258065, 0]/'
bad_key "centre_of_buoyancy.*expected a number" 's/\[0.0391129032258065, 0, 0.005\]/[0.0391129032258065, 0, "up"]/'
bad_key "centre_of_buoyancy.*exceeds" 's/\[0.0391129032258065, 0, 0.005\]/[0.0391129032258065, 0, 1e300]/'
bad_key "gravity.*must be >= 0" 's/"gravity": 9.81/"gravity": -9.81/'
bad_key "gravity.*expected a number" 's/"gravity": 9.81/"gravity": null/'
bad_key "volume.*must be >= 0" 's/"width": 0.040,/"width": 0.040, "volume": -1,/'
bad_key "pitch_offset_deg.*exceeds" 's/"ramp": 1}/"ramp": 1, "pitch_offset_deg": 1e308}/'
bad_key "axis.*too short" 's/"axis": \["yaw", "pitch"/"axis": [[0, 1e-12, 0], "pitch"/'
bad_key "axis\[0\].*too short" 's/"axis": \["yaw", "pitch"/"axis": [[1e-300, 0, 0], "pitch"/'
bad_key "gait.roll_amplitude_deg.*no roll motor" 's/"ramp": 1}/"ramp": 1, "roll_amplitude_deg": 5}/'
bad_key "not both" 's/"gauss_points": 6,/"gauss_points": 6, "joint": {"axis": "yaw"},/'
# a file round trip keeps the 3-D values bitwise
"$LH" model show --model "$EEL" >"$T/rt.json" && "$LH" model show --model "$T/rt.json" >"$T/rt2.json" &&
  cmp -s "$T/rt.json" "$T/rt2.json" && grep -q '"axis"' "$T/rt.json" && grep -q centre_of_buoyancy "$T/rt.json" &&
  ok || bad "eel3d round trip"
expect 0 "" "$LH" swim --model "$T/rt.json" --duration 1 --json

# accel on a 3-D model: quat0 sets gravity's direction; rolled 10 deg, the restoring moment
Z12='[0,0,0,0,0,0,0,0,0,0,0,0]'
printf '{"r":%s,"rdot":%s,"tau":%s,"eta0":[0.1,0,0.05,0.2,0.1,0],"quat0":[0.9961946980917455,0.08715574274765817,0,0]}' \
  "$Z12" "$Z12" "$Z12" >"$T/a.json"
expect 0 "" sh -c "'$LH' accel --model '$EEL' <'$T/a.json'"
/usr/bin/python3 - "$T/out" <<'PY' && ok || bad "accel quat0"
import json, sys
o = json.load(open(sys.argv[1]))
assert len(o["eta0_dot"]) == 6 and len(o["rddot"]) == 12, o
assert o["eta0_dot"][3] < -1, o["eta0_dot"]
PY
printf '{"r":%s,"rdot":%s,"tau":%s,"eta0":[0,0,0,0,0,0],"quat0":[1,1,0,0]}' "$Z12" "$Z12" "$Z12" >"$T/a2.json"
expect 2 "unit quaternion" sh -c "'$LH' accel --model '$EEL' <'$T/a2.json'"
printf '{"r":%s,"rdot":%s,"tau":%s,"eta0":[0,0,0,0,0,0],"quat0":[1,0,"x",0]}' "$Z12" "$Z12" "$Z12" >"$T/a3.json"
expect 2 "quat0" sh -c "'$LH' accel --model '$EEL' <'$T/a3.json'"
# imposed motions in 3-D: "rddot" with "tau" null where imposed (every other joint, rolled and
# pitched head); forward dynamics with the returned torques gives back the imposed accelerations
printf '{"r":[0.1,-0.2,0.3,0.05,-0.1,0.2,0.15,-0.3,0.1,0.2,-0.1,0.05],"rdot":[1,-0.5,0.3,0.2,-1,0.4,0.1,0.6,-0.2,0.3,0.5,-0.4],"eta0":[0.3,0.05,-0.04,0.2,-0.3,0.5],"quat0":[0.9,0.3,-0.3,0.1],"tau":[null,0.1,null,-0.05,null,0.02,null,0,null,0.03,null,-0.01],"rddot":[5,null,-3,null,2,null,-8,null,4,null,1,null]}' >"$T/h.json"
expect 0 "" sh -c "'$LH' accel --model '$EEL' <'$T/h.json'"
cp "$T/out" "$T/h_out.json"
/usr/bin/python3 - "$T/h.json" "$T/h_out.json" "$T/f.json" <<'PY' && ok || bad "accel rddot 3-D: the input of the round trip"
import json, sys
i, o = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert all(isinstance(v, (int, float)) for v in o["tau"]) and o["rddot"][0] == 5 and o["tau"][1] == 0.1, o
f = dict(i, tau=o["tau"]); del f["rddot"]
json.dump(f, open(sys.argv[3], "w"))
PY
expect 0 "" sh -c "'$LH' accel --model '$EEL' <'$T/f.json'"
/usr/bin/python3 - "$T/h_out.json" "$T/out" <<'PY' && ok || bad "accel rddot 3-D: forward with the returned torques"
import json, sys
h, f = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
sc = sum(abs(v) for v in h["rddot"] + h["eta0_dot"])
err = max(abs(a - b) for a, b in zip(h["rddot"] + h["eta0_dot"], f["rddot"] + f["eta0_dot"]))
assert err <= 1e-12 * sc, (err, sc)
PY
printf '{"r":%s,"rdot":%s,"eta0":[0,0,0,0,0,0],"tau":[1,0,0,0,0,0,0,0,0,0,0,0],"rddot":[1,null,null,null,null,null,null,null,null,null,null,null]}' "$Z12" "$Z12" >"$T/h2.json"
expect 2 "joint 1" sh -c "'$LH' accel --model '$EEL' <'$T/h2.json'"
Z14='[0,0,0,0,0,0,0,0,0,0,0,0,0,0]'
printf '{"r":%s,"rdot":%s,"tau":%s,"eta0":[0,0,0,0,0,0],"quat0":[1,0,0,0]}' "$Z14" "$Z14" "$Z14" >"$T/a4.json"
expect 2 "for 3-D models" sh -c "'$LH' accel <'$T/a4.json'"

# ---- sweep on a 3-D model: the depth rate vz_mps and the mean pitch pitch_mean_rad ----
# the columns: the planar ones, vz_mps and pitch_mean_rad before status; the metadata lists them
SW="--freq 1 --amp 20 --waves 1 --stop-distance 0 --duration 6 --quiet"
for o in 1 0 -1; do
  expect 0 "" "$LH" sweep --model "$EEL" $SW --pitch-offset $o --out "$T/sw$o.csv"
  # the same run's head path: z over the last full period [5 s, 6 s] (every 2nd step)
  expect 0 "" "$LH" swim --model "$EEL" --freq 1 --amp 20 --waves 1 --duration 6 --pitch-offset $o --out "$T/path$o.csv" --every 2
done
# the steady glide: the last period of 40 s (docs/3d.md: -0.2536 m/s at +1 deg)
expect 0 "" "$LH" sweep --model "$EEL" --freq 1 --amp 20 --waves 1 --stop-distance 0 --duration 40 --pitch-offset 1 --quiet --out "$T/sw40.csv"
/usr/bin/python3 - "$T" <<'PY2' && ok || bad "sweep vz_mps, pitch_mean_rad"
import csv, json, math, sys
T = sys.argv[1]
hdr = open(T + "/sw1.csv").readline().strip().split(",")
assert hdr[-3:] == ["vz_mps", "pitch_mean_rad", "status"] and len(hdr) == 24, hdr
meta = json.load(open(T + "/sw1.csv.json"))
assert meta["columns_3d"] == ["vz_mps", "pitch_mean_rad"], meta.get("columns_3d")
assert "vz_definition" in meta and "pitch_definition" in meta
vz, pm = {}, {}
for o in ("1", "0", "-1"):
    (r,) = list(csv.DictReader(open(T + "/sw%s.csv" % o)))
    assert r["status"] == "ok", r
    vz[o], pm[o] = float(r["vz_mps"]), float(r["pitch_mean_rad"])
    # the depth rate is the head's z displacement over the last full period / T (T = 1 s)
    rows = list(csv.DictReader(open(T + "/path%s.csv" % o)))
    z = {round(float(p["t"]), 6): float(p["z"]) for p in rows}
    ref = (z[6.0] - z[5.0]) / 1.0
    assert abs(vz[o] - ref) <= 1e-9 + 1e-9 * abs(ref), (o, vz[o], ref)
    # the mean pitch: the period mean of swim's pitch column (every 2nd step: trapezoids)
    P = [(float(p["t"]), float(p["pitch"])) for p in rows if float(p["t"]) >= 5 - 1e-9]
    mean = sum(0.5 * (a[1] + b[1]) * (b[0] - a[0]) for a, b in zip(P, P[1:]))
    assert abs(pm[o] - mean) <= 1e-4 * (1e-3 + abs(mean)) + 1e-12, (o, pm[o], mean)
assert vz["1"] < -0.05 and vz["-1"] > 0.05, vz        # +1 deg dives, -1 deg climbs
assert abs(vz["1"] + vz["-1"]) <= 1e-9, vz            # the vertical mirror
assert abs(pm["1"] + pm["-1"]) <= 1e-9 and pm["1"] < -0.05, pm
assert abs(vz["0"]) < 1e-9 and abs(pm["0"]) < 1e-9, (vz["0"], pm["0"])  # level stays level
(r,) = list(csv.DictReader(open(T + "/sw40.csv")))
assert abs(float(r["vz_mps"]) + 0.2536) < 0.02 * 0.2536, r["vz_mps"]
PY2
# transient --speeds on a 3-D model: each period's depth rate, the sweep's for the same run
expect 0 "" "$LH" transient --model "$EEL" --law --freq 1 --amp 20 --waves 1 --pitch-offset 1 --periods 6 --speeds "$T/tsp.csv"
check "transient --speeds: vz_mps of period 5 = the 6 s sweep's" test "$(tail -1 "$T/tsp.csv" | cut -d, -f11)" = "$(tail -1 "$T/sw1.csv" | cut -d, -f22)"
check "transient --speeds: the vz_mps column" test "$(head -1 "$T/tsp.csv" | cut -d, -f11)" = vz_mps
# a resumed 3-D sweep keeps its columns: a cut file resumes to the uninterrupted bytes
expect 0 "" "$LH" sweep --model "$EEL" --freq 1 --amp 15,20 --waves 1 --stop-distance 0 --duration 2 --pitch-offset 1 --quiet --out "$T/r3.csv"
cp "$T/r3.csv.json" "$T/c3.csv.json"
{ head -2 "$T/r3.csv"; sed -n 3p "$T/r3.csv" | head -c 30; } >"$T/c3.csv"
expect 0 "dropped a partial last row" "$LH" sweep --model "$EEL" --freq 1 --amp 15,20 --waves 1 --stop-distance 0 --duration 2 --pitch-offset 1 --quiet --out "$T/c3.csv"
check "resumed 3-D sweep = uninterrupted" cmp -s "$T/r3.csv" "$T/c3.csv"
# a 3-D row without the 3-D columns, and a planar file resumed as 3-D, are refused
{ head -1 "$T/r3.csv"; sed -n 2p "$T/r3.csv" | sed 's/,[^,]*,[^,]*,ok$/,ok/'; } >"$T/c4.csv"
cp "$T/r3.csv.json" "$T/c4.csv.json"
expect 2 "line 2 is not a row of this sweep (22 fields, not 24)" "$LH" sweep --model "$EEL" --freq 1 --amp 15,20 --waves 1 --stop-distance 0 --duration 2 --pitch-offset 1 --quiet --out "$T/c4.csv"
{ sed -n 1p "$T/r3.csv" | sed 's/,vz_mps,pitch_mean_rad//'; } >"$T/c5.csv"
cp "$T/r3.csv.json" "$T/c5.csv.json"
expect 2 "without vz_mps and pitch_mean_rad" "$LH" sweep --model "$EEL" --freq 1 --amp 15,20 --waves 1 --stop-distance 0 --duration 2 --pitch-offset 1 --quiet --out "$T/c5.csv"
# the pitch law is part of the metadata: another --pitch-offset is not resumed into the file
expect 2 '"pitch_offset_rad" is 0.0174532925199433 there, -0.0174532925199433 for this run' "$LH" sweep --model "$EEL" --freq 1 --amp 15,20 --waves 1 --stop-distance 0 --duration 2 --pitch-offset -1 --quiet --out "$T/r3.csv"
check "a refused resume leaves the file alone" cmp -s "$T/r3.csv" "$T/c3.csv"
# the planar model through the 3-D path (--3d) has the columns, and stays in its plane
expect 0 "" "$LH" sweep --3d --freq 1 --amp 30 --waves 1 --duration 3 --quiet --out "$T/p3.csv"
check "--3d sweep: vz_mps and pitch_mean_rad are 0" test "$(tail -1 "$T/p3.csv" | cut -d, -f22,23,24)" = "0,0,ok"
# optimize on a 3-D model keeps the planar columns
expect 0 "" "$LH" optimize --model "$EEL" --freq 0.8:1.2 --amp 20 --waves 1 --duration 3 --evals 4 --design 3 --no-constraint --out "$T/opt3.csv"
check "optimize on a 3-D model: planar columns" sh -c "! head -1 '$T/opt3.csv' | grep -q vz_mps"

# ---- lateral on a 3-D model: the vertical displacements from the 3-D swimming line ----
expect 0 "" "$LH" lateral --model "$EEL" --out "$T/lat0.csv"
expect 0 "" "$LH" lateral --model "$EEL" --pitch-amp 10 --pitch-waves 1 --out "$T/latp.csv"
expect 0 "" "$LH" lateral --model "$EEL" --pitch-offset 1 --out "$T/lat1.csv"
expect 0 "" "$LH" lateral --model "$EEL" --pitch-offset -1 --out "$T/latm.csv"
# AmphiBot III with pitch joints only (a circular section, no weight): its level swim is the
# planar swim turned into the vertical plane, so its vertical envelope is the planar lateral one
"$LH" model show --model "$SRC/models/amphibot3.json" >"$T/ab_planar.json"
/usr/bin/python3 - "$T/ab_planar.json" "$T/abp.json" <<'PY2' && ok || bad "pitch-jointed AmphiBot III model"
import json, sys
m = json.load(open(sys.argv[1]))
m["name"] = "amphibot3_pitch"
m["modules"]["axis"] = "pitch"
g = m["gait"]
g["pitch_amplitude_deg"], g["pitch_waves"] = g["amplitude_deg"], g["waves"]
json.dump(m, open(sys.argv[2], "w"))
PY2
expect 0 "" "$LH" lateral --out "$T/latab.csv"
expect 0 "" "$LH" lateral --model "$T/abp.json" --out "$T/latabp.csv"
/usr/bin/python3 - "$T" <<'PY2' && ok || bad "3-D lateral"
import csv, sys
T = sys.argv[1]
rd = lambda f: list(csv.DictReader(open(T + "/" + f)))
hdr = open(T + "/lat0.csv").readline().strip().split(",")
assert hdr[-6:] == ["vert_max_m", "vert_max_pct", "vert_half_range_m", "dir_x", "dir_y", "dir_z"], hdr
f = lambda r, k: float(r[k])
# a yaw wave alone, level: the body stays in its horizontal plane
for r in rd("lat0.csv"):
    assert f(r, "vert_max_m") < 1e-9 and abs(f(r, "dir_z")) < 1e-9, r
    assert f(r, "lat_max_m") > 0.03, r
# a pitch wave bends the body up and down: the tail more than the head
p = rd("latp.csv")
assert f(p[-1], "vert_max_m") > 0.05 and f(p[-1], "vert_max_m") > f(p[1], "vert_max_m"), p[-1]
# diving and climbing: u points down / up by the same angle, the envelopes are mirror images
a, b = rd("lat1.csv"), rd("latm.csv")
assert f(a[0], "dir_z") < -0.05 and abs(f(a[0], "dir_z") + f(b[0], "dir_z")) < 1e-9, (a[0], b[0])
u = [f(a[0], k) for k in ("dir_x", "dir_y", "dir_z")]
assert abs(sum(x * x for x in u) - 1) < 1e-12, u
for x, y in zip(a, b):
    for k in ("lat_max_m", "vert_max_m", "vert_half_range_m"):
        assert abs(f(x, k) - f(y, k)) <= 1e-9 + 1e-7 * f(x, k), (k, x[k], y[k])
# the pitch-jointed AmphiBot III: vertical envelope = the planar lateral one, no lateral one
pl, pv = rd("latab.csv"), rd("latabp.csv")
assert len(pl) == len(pv)
for x, y in zip(pl, pv):
    for k1, k2 in (("lat_max_m", "vert_max_m"), ("lat_max_pct", "vert_max_pct"),
                   ("lat_half_range_m", "vert_half_range_m")):
        assert abs(f(x, k1) - f(y, k2)) <= 1e-9 * (1 + f(x, k1)), (k1, x[k1], y[k2])
    assert f(y, "lat_max_m") < 1e-9, y
    assert abs(f(x, "dir_x") - f(y, "dir_x")) < 1e-9 and abs(f(x, "dir_y") + f(y, "dir_z")) < 1e-9
PY2

# the definition, recomputed from the midlines of the same steps (K T < t <= (K+1) T, K = 3): a
# diving eel with a pitch wave, u tilted down
DIVE="--pitch-offset 1 --pitch-amp 10 --pitch-waves 1"
expect 0 "" "$LH" lateral --model "$EEL" $DIVE --out "$T/latd.csv"
expect 0 "" "$LH" midlines --model "$EEL" $DIVE --snapshots 2000 --out "$T/mid3.csv"
expect 0 "" "$LH" midlines --model "$EEL" $DIVE --cycle 4 --snapshots 1 --out "$T/mid4.csv"
/usr/bin/python3 - "$T" <<'PY2' && ok || bad "3-D lateral = its definition on the midlines"
import csv, math, sys
T = sys.argv[1]
rows = list(csv.DictReader(open(T + "/mid3.csv"))) + list(csv.DictReader(open(T + "/mid4.csv")))
snap = {}
for r in rows:
    snap.setdefault(round(float(r["t"]), 9), []).append([float(r[k]) for k in ("x", "y", "z")])
t0 = min(snap)
head = lambda t: snap[t][0]
d = [a - b for a, b in zip(head(4.0), head(t0))]  # the head displacement over the cycle
L = math.sqrt(sum(x * x for x in d))
u = [x / L for x in d]
del snap[t0]  # the samples: 3 < t <= 4
h = [sum(head(t)[k] for t in snap) / len(snap) for k in range(3)]
lh = math.hypot(u[0], u[1])
n = [-u[1] / lh, u[0] / lh, 0]
w = [u[1] * n[2] - u[2] * n[1], u[2] * n[0] - u[0] * n[2], u[0] * n[1] - u[1] * n[0]]
lat = list(csv.DictReader(open(T + "/latd.csv")))
got_u = [float(lat[0][k]) for k in ("dir_x", "dir_y", "dir_z")]
assert max(abs(a - b) for a, b in zip(u, got_u)) < 1e-12 and u[2] < -0.05, (u, got_u)
for p, r in enumerate(lat):
    ys = [sum((snap[t][p][k] - h[k]) * n[k] for k in range(3)) for t in snap]
    vs = [sum((snap[t][p][k] - h[k]) * w[k] for k in range(3)) for t in snap]
    for key, ref in (("lat_max_m", max(map(abs, ys))), ("lat_half_range_m", (max(ys) - min(ys)) / 2),
                     ("vert_max_m", max(map(abs, vs))), ("vert_half_range_m", (max(vs) - min(vs)) / 2)):
        assert abs(float(r[key]) - ref) < 1e-12, (p, key, r[key], ref)
PY2

# ---- thrust on a 3-D model: along the 3-D u, and the vertical components ----
expect 0 "" "$LH" thrust --model "$EEL" --pitch-offset 1 --out "$T/th1.csv"
cp "$T/out" "$T/th1.txt"
expect 0 "" "$LH" thrust --model "$EEL" --pitch-offset -1 --out "$T/thm.csv"
expect 0 "" "$LH" thrust --out "$T/thab.csv"
expect 0 "" "$LH" thrust --model "$T/abp.json" --out "$T/thabp.csv"
# the steady glide (cycle 30): Newton for a neutrally buoyant body, the period mean of the total
# fluid force is zero, along u and vertically, while its parts are not
expect 0 "" "$LH" thrust --model "$EEL" --pitch-offset 1 --cycle 30 --out "$T/th30.csv"
/usr/bin/python3 - "$T" <<'PY2' && ok || bad "3-D thrust"
import csv, sys
T = sys.argv[1]
rd = lambda f: list(csv.DictReader(open(T + "/" + f)))
Z = ["reactive_z_n", "caudal_z_n", "lateral_z_n", "axial_z_n"]
H = ["reactive_n", "caudal_n", "lateral_n", "axial_n"]
hdr = open(T + "/th1.csv").readline().strip().split(",")
assert hdr[-10:] == H + ["total_n"] + Z + ["total_z_n"], hdr
a, b = rd("th1.csv"), rd("thm.csv")
for x, y in zip(a, b):  # the vertical mirror: the same thrust along u, opposite vertical forces
    assert abs(sum(float(x[k]) for k in Z) - float(x["total_z_n"])) < 1e-12
    for k in H:
        assert abs(float(x[k]) - float(y[k])) < 1e-9, (k, x[k], y[k])
    for k in Z:
        assert abs(float(x[k]) + float(y[k])) < 1e-9, (k, x[k], y[k])
mean = lambda rows, k: sum(float(r[k]) for r in rows) / len(rows)
assert abs(mean(a, "total_z_n")) > 0.01, mean(a, "total_z_n")  # still settling at cycle 3
s = rd("th30.csv")
for ks, tot in ((Z, "total_z_n"), (H, "total_n")):
    big = max(abs(mean(s, k)) for k in ks)
    assert big > 0.1 and abs(mean(s, tot)) < 2e-3 * big, (tot, mean(s, tot), big)
# the pitch-jointed AmphiBot III: the planar thrust along u, bitwise up to rounding
pl, pv = rd("thab.csv"), rd("thabp.csv")
assert len(pl) == len(pv)
for x, y in zip(pl, pv):
    for k in H + ["total_n"]:
        assert abs(float(x[k]) - float(y[k])) < 1e-9, (k, x[k], y[k])
assert max(abs(float(y["lateral_z_n"])) for y in pv) > 0.05
PY2
# along u: the horizontal thrust of the same cycle (swim --json's, along the horizontal
# direction) times the horizontal part of u, plus the vertical force times its vertical part
expect 0 "" "$LH" swim --model "$EEL" --pitch-offset 1 --duration 4 --json
/usr/bin/python3 - "$T" <<'PY2' && ok || bad "3-D thrust along u = horizontal and vertical parts"
import csv, json, math, sys
T = sys.argv[1]
o = json.load(open(T + "/out"))
rows = list(csv.DictReader(open(T + "/th1.csv")))
uz = float(next(csv.DictReader(open(T + "/lat1.csv")))["dir_z"])  # u of the same cycle
assert "%.4f)" % uz in open(T + "/th1.txt").read(), uz
mean = lambda k: sum(float(r[k]) for r in rows) / len(rows)
for c in ("reactive", "caudal", "lateral", "axial"):
    ref = math.sqrt(1 - uz * uz) * o["thrust"][c] + uz * mean(c + "_z_n")
    assert abs(mean(c + "_n") - ref) < 1e-9 * (1e-3 + abs(ref)), (c, mean(c + "_n"), ref)
PY2
check "3-D thrust prints the vertical means" grep -q "vertical (earth z, up)" "$T/th1.txt"

# a 3-D run that diverges: exit 1, when and where, no partial output
sed 's/"cd": 1.75/"cd": 1000/' "$EEL" >"$T/cdx.json"
expect 1 "diverged at t = .* in joint" "$LH" swim --model "$T/cdx.json" --dt 0.005 --out "$T/div.csv"
[ ! -e "$T/div.csv" ] && ok || bad "a diverged 3-D run left $T/div.csv"
# ---- a robot much heavier or lighter than the water: flagged, not reported as a swim ----
# (docs/file-formats.md, Warnings: the net weight does more work than the motors)
sed 's/"width": 0.040,/"width": 0.040, "volume": 1.09e-4,/' "$EEL" >"$T/heavy.json"
sed 's/"width": 0.040,/"width": 0.040, "volume": 4.36e-4,/' "$EEL" >"$T/light.json"
expect 0 "" "$LH" swim --model "$T/heavy.json" --duration 4 --json
/usr/bin/python3 - "$T/out" <<'PY' && ok || bad "a sinking robot: warning drift, status drift"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["warnings"] == ["drift"] and j["status"] == "drift", (j["warnings"], j["status"])
PY
# at a tiny amplitude the weight does all the work: no efficiency of hundreds, no cost per metre
expect 0 "" "$LH" swim --model "$T/heavy.json" --amp 1e-6 --duration 4 --json
/usr/bin/python3 - "$T/out" <<'PY' && ok || bad "a sinking robot's efficiency and costs: null"
import json, sys
j = json.load(open(sys.argv[1]))
assert "drift" in j["warnings"] and j["speed"] > 0, j
assert j["efficiency"] is None and j["cost_of_transport"] is None and j["energy_per_m_j"] is None, j
PY
expect 0 "" "$LH" swim --model "$T/heavy.json" --duration 4
grep -q "warning             drift: .* the robot sinks" "$T/out" && ok || bad "drift summary: $(cat "$T/out")"
grep -q "^  cruising speed" "$T/out" && bad "a sinking speed called a cruising speed" || ok
# the light one with no motor action: it rises; efficiency and cost of transport null, not 1e6
expect 0 "" "$LH" swim --model "$T/light.json" --amp 0 --duration 4 --json
/usr/bin/python3 - "$T/out" <<'PY' && ok || bad "a rising robot without motor power"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["warnings"] == ["drift", "no_power"], j["warnings"]
assert j["efficiency"] is None and j["cost_of_transport"] is None and j["energy_per_m_j"] is None, j
PY
expect 0 "" "$LH" swim --model "$T/light.json" --amp 0 --duration 4
grep -q "Froude efficiency n/a (no motor power)" "$T/out" && ok || bad "n/a efficiency: $(cat "$T/out")"
# the neutral eel is no drift; a dive under its own pitch offset is none either
expect 0 "" "$LH" swim --model "$EEL" --duration 4 --pitch-offset 5 --json
grep -q '"warnings": \[\], "status": "ok"' "$T/out" && ok || bad "pitch dive flagged: $(cat "$T/out")"
# sweep: the row says drift, and resumes
expect 0 "" "$LH" sweep --model "$T/heavy.json" --freq 1 --amp 0,20 --waves 1 --duration 3 \
  --quiet --out "$T/drift.csv"
check "sweep rows of a sinking robot: status drift" test "$(grep -c ',drift$' "$T/drift.csv")" -eq 2
cp "$T/drift.csv" "$T/drift0.csv"
expect 0 "" "$LH" sweep --model "$T/heavy.json" --freq 1 --amp 0,20 --waves 1 --duration 3 \
  --quiet --out "$T/drift.csv"
check "drift rows resume" cmp -s "$T/drift.csv" "$T/drift0.csv"
# optimize does not maximise a sinking speed: no objective, never feasible, exit 1 saying why
expect 1 "runs drift" "$LH" optimize --model "$T/heavy.json" --evals 4 --duration 2 --quiet

# currents (docs/conventions.md, Currents): --current UX,UY[,UZ] m/s, --start-ground
for v in abc 0.1 0.1,0.2,0.3,0.4 0.1,nan 200,0 0,-101,0 0,0,inf ""; do
  expect 2 "\-\-current" "$LH" swim --current "$v" --duration 1
done
expect 2 "\-\-current: component 0 (x): 200 m/s exceeds the bound of +-100 m/s" "$LH" swim --current 200,0 --duration 1
expect 2 "given twice" "$LH" swim --current 0.1,0 --current 0.2,0
expect 2 "\-\-start-ground: the model amphibot3 has no current" "$LH" swim --start-ground --duration 1
expect 2 "\-\-current" "$LH" sweep --current 0.1 --duration 1 --out "$T/cs.csv"
# the model file's key, named with its line; the option sets it (the same run, bitwise)
"$LH" model show | sed 's/^}$/, "environment": {"current": [0.12, -0.07, 300]}}/' >"$T/cur_bad.json"
expect 2 "cur_bad.json:[0-9]*: environment.current: component 2 (z): 300 m/s exceeds" "$LH" swim --model "$T/cur_bad.json" --duration 1
"$LH" model show | sed 's/^}$/, "environment": {"current": [0.12, -0.07, 0.03]}}/' >"$T/cur.json"
expect 0 "" "$LH" swim --model "$T/cur.json" --duration 3 --json
cp "$T/out" "$T/cur_file.json"
expect 0 "" "$LH" swim --current 0.12,-0.07,0.03 --duration 3 --json
check "--current = environment.current" cmp -s "$T/out" "$T/cur_file.json"
# a zero current is still water: the planar run, bitwise
expect 0 "" "$LH" swim --current 0,0 --duration 3 --json
cp "$T/out" "$T/cur0.json"
expect 0 "" "$LH" swim --duration 3 --json
check "--current 0,0 = still water" cmp -s "$T/out" "$T/cur0.json"
# Galilean: the speed through the water in a constant current is the still swim's speed (--3d),
# the speed over ground is not; at rest over ground the run differs
expect 0 "" "$LH" swim --3d --duration 3 --json
cp "$T/out" "$T/still3d.json"
expect 0 "" "$LH" swim --current 0.12,-0.07,0.03 --start-ground --duration 3 --json
cp "$T/out" "$T/cur_ground.json"
/usr/bin/python3 - "$T/still3d.json" "$T/cur_file.json" "$T/cur_ground.json" <<'PY' && ok || bad "speed_water_mps"
import json, sys
s, c, g = (json.load(open(p)) for p in sys.argv[1:4])
assert "speed_water_mps" not in s, s
assert abs(c["speed_water_mps"] - s["speed_mps"]) < 1e-12 * s["speed_mps"], (c, s)
assert abs(c["speed_mps"] - s["speed_mps"]) > 1e-3, (c["speed_mps"], s["speed_mps"])
assert abs(c["z"] - 0.03 * 3) < 1e-12, c["z"]  # drifts up with the water's u_z
assert abs(g["speed_water_mps"] - s["speed_mps"]) > 1e-6 and g["z"] != c["z"], g
PY
# the free surface (docs/conventions.md, Free surface): --surface Z m = environment.surface_z
expect 2 "\-\-surface: 20000 m is not a finite height within +-10000 m" "$LH" swim --surface 2e4 --duration 1
expect 2 "\-\-surface" "$LH" swim --surface abc --duration 1
"$LH" model show | sed 's/^}$/, "environment": {"surface_z": 1e5}}/' >"$T/sf_bad.json"
expect 2 "sf_bad.json:[0-9]*: environment.surface_z: 100000 m is not a finite height" "$LH" swim --model "$T/sf_bad.json" --duration 1
"$LH" model show | sed 's/^}$/, "environment": {"surface_z": 0.01}}/' >"$T/sf.json"
expect 0 "" "$LH" swim --model "$T/sf.json" --duration 2 --json
cp "$T/out" "$T/sf_file.json"
expect 0 "" "$LH" swim --surface 0.01 --duration 2 --json
check "--surface = environment.surface_z" cmp -s "$T/out" "$T/sf_file.json"
expect 0 "" "$LH" swim --3d --duration 2 --json
if cmp -s "$T/out" "$T/sf_file.json"; then bad "a surface changes the run"; else ok; fi
# the ground (docs/conventions.md, Ground contact): --ground Z m, --ground-slope DEG[,DIR], --mu F,B,T
for v in abc nan 2e6 ""; do
  expect 2 "\-\-ground" "$LH" swim --ground "$v" --duration 1
done
for v in abc 85 -1 10,abc 1,2,3; do
  expect 2 "\-\-ground-slope" "$LH" swim --ground 0 --ground-slope "$v" --duration 1
done
for v in 0.1 0.1,0.2 -1,0.3,0.3 0.3,0.3,11 0.1,0.2,0.3,0.4; do
  expect 2 "\-\-mu" "$LH" swim --ground 0 --mu "$v" --duration 1
done
expect 2 "\-\-mu: the model amphibot3 has no ground" "$LH" swim --mu 0.1,0.2,0.3 --duration 1
expect 2 "given twice" "$LH" swim --ground 0 --ground 1
# the dt the contact needs: refused naming the largest that does
expect 2 "does not resolve the ground contact.*use dt <= " "$LH" swim --ground 0 --mu 0.3,0.3,5 --duration 1
"$LH" model show | sed 's/^}$/, "environment": {"ground_z": -0.0285, "ground_mu_forward": -0.2}}/' >"$T/gnd_bad.json"
expect 2 "gnd_bad.json:[0-9]*: environment.ground_mu_forward" "$LH" swim --model "$T/gnd_bad.json" --duration 1
"$LH" model show | sed 's/^}$/, "environment": {"ground_z": -0.0285, "ground_slope_deg": 10, "ground_mu_transverse": 1}}/' >"$T/gnd.json"
expect 0 "" "$LH" swim --model "$T/gnd.json" --duration 2 --json
cp "$T/out" "$T/gnd_file.json"
expect 0 "" "$LH" swim --ground -0.0285 --ground-slope 10 --mu 0.3,0.3,1 --duration 2 --json
check "--ground, --ground-slope, --mu = environment.ground_*" cmp -s "$T/out" "$T/gnd_file.json"
# the environment's outputs (docs/file-formats.md), only with a surface or a ground: at rest on
# the ground out of the water (the surface 1 m below) the normal forces carry the weight
expect 0 "" "$LH" swim --surface -1 --ground -0.0285 --amp 0 --duration 3 --json --out "$T/env.csv"
cp "$T/out" "$T/env.json"
expect 0 "" "$LH" swim --3d --duration 1 --json --out "$T/noenv.csv"
cp "$T/out" "$T/noenv.json"
/usr/bin/python3 - "$T/env.json" "$T/env.csv" "$T/noenv.json" "$T/noenv.csv" "$T/sf_file.json" "$T/gnd_file.json" <<'PY' && ok || bad "immersed_fraction, ground_normal_n, ground_friction_n"
import csv, json, sys
e, n, sf, gn = (json.load(open(sys.argv[i])) for i in (1, 3, 5, 6))
W = (7 * 0.218 + 0.248) * 9.81  # AmphiBot III's weight, N
assert abs(e["ground_normal_n"] - W) < 1e-3 * W, (e["ground_normal_n"], W)
assert 0 <= e["ground_friction_n"] < 1e-3 * W and e["immersed_fraction"] == 0, e
keys = ("immersed_fraction", "ground_normal_n", "ground_friction_n")
assert not any(k in n for k in keys), n
assert sf["immersed_fraction"] > 0.99 and sf["ground_normal_n"] == 0, sf  # under the surface
assert gn["immersed_fraction"] == 1 and gn["ground_friction_n"] >= 0, gn  # no surface: all water
rows = list(csv.DictReader(open(sys.argv[2])))
assert abs(float(rows[-1]["ground_normal_n"]) - W) < 1e-3 * W and float(rows[-1]["immersed_fraction"]) == 0
assert not any(k in open(sys.argv[4]).readline() for k in keys)
PY
finish test_cli3d
