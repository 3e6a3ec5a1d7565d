#!/bin/sh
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
expect 2 "\-\-integrator dp54: a 3-D model runs with \-\-integrator rk4 only" "$LH" swim --model "$EEL" --integrator dp54 --duration 1
expect 2 "\-\-servo ideal: a 3-D model runs with \-\-servo pd only" "$LH" swim --model "$EEL" --servo ideal --duration 1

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
Z14='[0,0,0,0,0,0,0,0,0,0,0,0,0,0]'
printf '{"r":%s,"rdot":%s,"tau":%s,"eta0":[0,0,0,0,0,0],"quat0":[1,0,0,0]}' "$Z14" "$Z14" "$Z14" >"$T/a4.json"
expect 2 "for 3-D models" sh -c "'$LH' accel <'$T/a4.json'"

# a 3-D run that diverges: exit 1, when and where, no partial output
sed 's/"cd": 1.75/"cd": 1000/' "$EEL" >"$T/cdx.json"
expect 1 "diverged at t = .* in joint" "$LH" swim --model "$T/cdx.json" --dt 0.005 --out "$T/div.csv"
[ ! -e "$T/div.csv" ] && ok || bad "a diverged 3-D run left $T/div.csv"
finish test_cli3d
