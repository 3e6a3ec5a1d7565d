#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill fit on the command line (docs/fit.md): a bad CSV (missing column, non-number, NaN,
# unknown measured name, empty, wrong field count) and bad options are refused with exit 2 naming
# the line and column or the option; data made by lighthill sweep at the model's C_d are fitted
# back from another start (exit 0, JSON and the residuals CSV); two values that enter only
# through their product are flagged (exit 1, both named). Short runs (2 s, 4 gaits); a 3-D model's
# pitch law columns; the fit of docs/reproduction.md to the paper's Fig. 7 (two 10 s runs a point).
LH="$1"
[ -x "$LH" ] || { echo "usage: test_fit.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3

expect 0 "" "$LH" fit --help
grep -q "m/s" "$T/out" && grep -q "N m" "$T/out" && grep -q "degrees" "$T/out" && ok ||
  bad "--help lacks units"

G="freq_hz,amp_deg,waves,turn"
printf '%s,speed_mps\n1,25,0.5,0,0.3\n' "$G" >"$T/good.csv"
if "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2 --duration 2 2>&1 | grep -q "without cminpack"; then
  # a build without cminpack: says so, exit 1
  expect 1 "built without cminpack" "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2 --duration 2
else
  # ---- bad CSVs: exit 2, the line and the column named
  printf 'freq_hz,amp_deg,turn,speed_mps\n1,25,0,0.3\n' >"$T/missing.csv"
  expect 2 "line 1: the column waves is missing" "$LH" fit --data "$T/missing.csv" --param fluid.cd=1:2
  printf '%s,speed_mps\n1,25,0.5,0,0.3\n1,abc,0.5,0,0.3\n' "$G" >"$T/word.csv"
  expect 2 "line 3: column 2 (amp_deg): 'abc' is not a finite number" "$LH" fit --data "$T/word.csv" --param fluid.cd=1:2
  printf '%s,speed_mps\n1,25,0.5,0,nan\n' "$G" >"$T/nan.csv"
  expect 2 "line 2: column 5 (speed_mps): 'nan'" "$LH" fit --data "$T/nan.csv" --param fluid.cd=1:2
  printf '%s,speed_mps,sigma_speed_mps\n1,25,0.5,0,0.3,inf\n' "$G" >"$T/inf.csv"
  expect 2 "line 2: column 6 (sigma_speed_mps)" "$LH" fit --data "$T/inf.csv" --param fluid.cd=1:2
  printf '%s,thrust_caudal_n\n1,25,0.5,0,0.3\n' "$G" >"$T/unknown.csv"
  expect 2 "line 1: column 5 'thrust_caudal_n': unknown column" "$LH" fit --data "$T/unknown.csv" --param fluid.cd=1:2
  printf '%s,speed_mps,speed\n1,25,0.5,0,0.3,1\n' "$G" >"$T/unknown2.csv"
  expect 2 "line 1: column 6 'speed': unknown column" "$LH" fit --data "$T/unknown2.csv" --param fluid.cd=1:2
  : >"$T/empty.csv"
  expect 2 "empty" "$LH" fit --data "$T/empty.csv" --param fluid.cd=1:2
  printf '%s,speed_mps\n' "$G" >"$T/header.csv"
  expect 2 "no measured rows" "$LH" fit --data "$T/header.csv" --param fluid.cd=1:2
  printf '%s\n1,25,0.5,0\n' "$G" >"$T/nomeas.csv"
  expect 2 "line 1: no measured column" "$LH" fit --data "$T/nomeas.csv" --param fluid.cd=1:2
  printf '%s,speed_mps\n1,25,0.5,0,0.3\n1,25,0.5,0\n' "$G" >"$T/short.csv"
  expect 2 "line 3: too few fields" "$LH" fit --data "$T/short.csv" --param fluid.cd=1:2
  printf '%s,speed_mps\n1,25,0.5,0,0.3,7\n' "$G" >"$T/long.csv"
  expect 2 "line 2: too many fields" "$LH" fit --data "$T/long.csv" --param fluid.cd=1:2
  printf '%s,speed_mps,speed_mps\n1,25,0.5,0,0.3,0.3\n' "$G" >"$T/twice.csv"
  expect 2 "line 1: column 6 'speed_mps' is given twice" "$LH" fit --data "$T/twice.csv" --param fluid.cd=1:2
  printf '%s,speed_mps,sigma_speed_mps\n1,25,0.5,0,0.3,0\n' "$G" >"$T/sig0.csv"
  expect 2 "line 2: column 6 (sigma_speed_mps)" "$LH" fit --data "$T/sig0.csv" --param fluid.cd=1:2
  printf '%s,radius_m\n1,25,0.5,0,0.3\n' "$G" >"$T/radius.csv"
  expect 2 "line 2: radius_m is measured for a straight gait" "$LH" fit --data "$T/radius.csv" --param fluid.cd=1:2
  printf '# a comment\n\n%s,speed_mps\n1,200,0.5,0,0.3\n' "$G" >"$T/amp.csv"
  expect 2 "line 4: " "$LH" fit --data "$T/amp.csv" --param fluid.cd=1:2
  expect 2 "\-\-data" "$LH" fit --data "$T/nonexistent.csv" --param fluid.cd=1:2
  # ---- bad options
  expect 2 "\-\-data FILE.csv is required" "$LH" fit --param fluid.cd=1:2
  expect 2 "nothing to fit" "$LH" fit --data "$T/good.csv"
  expect 2 "\-\-param fluid.cd" "$LH" fit --data "$T/good.csv" --param fluid.cd=2:1
  expect 2 "\-\-param fluid.cd" "$LH" fit --data "$T/good.csv" --param fluid.cd=1
  expect 2 "\-\-param fluid.cd" "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2@3
  expect 2 "given twice" "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2 --param fluid.cd=1:3
  MANY=""
  for i in 0 1 2 3 4 5 6 7; do MANY="$MANY --param segment.length[$i]=0.01:0.3 --param segment.mass[$i]=0.1:0.3"; done
  expect 2 "\-\-param: at most 16 values" "$LH" fit --data "$T/good.csv" $MANY --param fluid.cd=1:2
  expect 2 "\-\-param: '=1:2' is not KEY=LO:HI (a model-file key, e.g. fluid.cd=0.5:4)" "$LH" fit --data "$T/good.csv" --param =1:2
  expect 2 "fluid.nothing" "$LH" fit --data "$T/good.csv" --param fluid.nothing=1:2
  expect 2 "\-\-freq" "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2 --freq 1
  expect 2 "\-\-max-sims" "$LH" fit --data "$T/good.csv" --param fluid.cd=1:2 --max-sims 0
  # (fit under mpirun: tests/test_fit_mpi.sh)

  # ---- a fit: 4 gaits of 2 s measured by sweep at the model's C_d = 1.75, fitted from 3
  "$LH" sweep --freq 0.8,1.2 --amp 25,40 --waves 0.5 --duration 2 --quiet --out "$T/sw.csv" ||
    bad "sweep for the data"
  $PY - "$T/sw.csv" "$T/data.csv" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
with open(sys.argv[2], "w") as f:
    f.write("freq_hz,amp_deg,waves,turn,duration_s,speed_mps,max_motor_torque_nm\n")
    for r in rows:
        f.write(",".join([r["freq_hz"], r["amp_deg"], r["waves"], r["turn"], "2",
                          r["speed_mps"], r["max_motor_torque_nm"]]) + "\n")
EOF
  expect 0 "" "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 --json --out "$T/res.csv" --threads 2
  $PY - "$T/out" "$T/res.csv" <<'EOF' && ok || bad "fit JSON/CSV"
import csv, json, sys
j = json.load(open(sys.argv[1]))
v = j["values"][0]
assert v["key"] == "fluid.cd" and abs(v["value"] - 1.75) < 1e-6 * 1.75, v
assert v["start"] == 3 and v["lo"] == 0.5 and v["hi"] == 5, v
assert j["converged"] and j["identifiable"] and j["identifiability"] is None, j
assert j["rows"] == 4 and j["measurements"] == 8 and j["dof"] == 7 and not j["weighted"], j
assert j["simulations"] == 4 * (j["evaluations"] + j["jacobians"]), j
assert j["chi2"] < 1e-20 and j["chi2_start"] > 0 and j["correlation"] == [[1]], j
assert len(j["residuals"]) == 4 and j["residuals"][0]["line"] == 2, j["residuals"]
r0 = j["residuals"][0]["speed_mps"]
assert abs(r0["fitted"] - r0["measured"]) < 1e-9 and abs(r0["residual"]) < 1e-9, r0
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 4 and float(rows[0]["fitted_speed_mps"]) == r0["fitted"], rows[0]
assert set(["line", "residual_max_motor_torque_nm", "sigma_speed_mps"]) <= set(rows[0]), rows[0]
EOF
  # the summary names the value and its standard error
  expect 0 "" "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3
  grep -q "fluid.cd *= 1.75 " "$T/out" && grep -q "+-" "$T/out" && ok || bad "summary: $(cat "$T/out")"

  # --plot: a PNG of 480 x 600 pixels per measured quantity (two here), through
  # python3 -m lighthill.fitplot as animate runs its renderer; the sigmas reach the JSON.
  # LH_NO_RENDER=1 (the sanitizer build): the renderer imports the package, which cannot load
  # that build's library
  if [ "${LH_NO_RENDER:-}" = 1 ]; then
    echo "  (skipped --plot's render: LH_NO_RENDER=1, a sanitizer build)"
  elif $PY -c "import matplotlib, PIL, numpy" 2>/dev/null; then
    expect 0 "" "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 --plot "$T/fit.png" --quiet
    $PY -c "
import sys
from PIL import Image
im = Image.open(sys.argv[1]); im.load()
assert im.format == 'PNG' and im.size == (960, 600), (im.format, im.size)" "$T/fit.png" && ok ||
      bad "--plot: not a 960x600 PNG"
  else
    echo "  (skipped --plot: $PY lacks matplotlib, Pillow or numpy)"
  fi
  expect 0 "" "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 --json --quiet
  $PY -c "
import json, sys
e = json.load(open(sys.argv[1]))['residuals'][0]['speed_mps']
assert e['sigma'] == 1, e" "$T/out" && ok || bad "the JSON residuals' sigma"
  LIGHTHILL_PYTHON=false expect 1 "the renderer (false -m lighthill.fitplot) failed" \
    "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 --plot "$T/never.png" --quiet
  [ -e "$T/never.png" ] && bad "--plot wrote a file when the renderer failed" || ok
  expect 2 "\-\-plot -: a PNG goes to a file" "$LH" fit --data "$T/data.csv" --param fluid.cd=1:2 --plot -

  # the simulation budget: not converged, exit 1, the runs within the budget
  expect 1 "budget ran out" "$LH" fit --data "$T/data.csv" --param fluid.cd=0.5:5@3 --max-sims 8
  grep -q "; 8 simulations (1 evaluations, 1 Jacobians)" "$T/out" && ok || bad "budget: $(head -2 "$T/out")"

  # ---- a 3-D model (models/eel3d.json, yaw and pitch motors): each row its own pitch law,
  # measured by sweep at C_d = 1.75 (3 rows of 2 s), fitted back from 3; the law columns in --out
  M3="$(dirname "$0")/../models/eel3d.json"
  H3="freq_hz,amp_deg,waves,turn,duration_s,pitch_amp_deg,pitch_waves,pitch_phase_deg,pitch_offset_deg,speed_mps"
  echo "$H3" >"$T/data3.csv"
  for spec in "1 20 1 10 1 90 0" "1.5 20 1 15 0.5 0 0" "1.2 25 0.5 0 0 0 5"; do
    set -- $spec
    rm -f "$T/sw3.csv" "$T/sw3.csv.json" # (a sweep resumes its file)
    "$LH" sweep --model "$M3" --freq $1 --amp $2 --waves $3 --pitch-amp $4 --pitch-waves $5 \
      --pitch-phase $6 --pitch-offset $7 --duration 2 --stop-distance 0 --quiet --out "$T/sw3.csv" ||
      bad "3-D sweep for the data"
    awk -F, -v s="$1,$2,$3,0,2,$4,$5,$6,$7" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
      { print s "," $c["speed_mps"] }' "$T/sw3.csv" >>"$T/data3.csv"
  done
  expect 0 "" "$LH" fit --model "$M3" --data "$T/data3.csv" --param fluid.cd=0.5:5@3 --json \
    --out "$T/res3.csv"
  $PY - "$T/out" "$T/res3.csv" <<'EOF' && ok || bad "3-D fit JSON/CSV"
import csv, json, sys
j = json.load(open(sys.argv[1]))
v = j["values"][0]
assert abs(v["value"] - 1.75) < 1e-6 * 1.75 and j["converged"] and j["chi2"] < 1e-20, j
rows = list(csv.DictReader(open(sys.argv[2])))
assert [float(r["pitch_amp_deg"]) for r in rows] == [10, 15, 0], rows
assert [float(r["pitch_offset_deg"]) for r in rows] == [0, 0, 5], rows
assert "roll_amp_deg" not in rows[0], rows[0]
EOF
  # the same rows without their pitch laws do not fit C_d = 1.75 (the laws reach the runs)
  cut -d, -f1-5,10 "$T/data3.csv" >"$T/data3p.csv"
  expect 0 "" "$LH" fit --model "$M3" --data "$T/data3p.csv" --param fluid.cd=0.5:5@3 --json
  $PY -c "
import json, sys
v = json.load(open(sys.argv[1]))['values'][0]['value']
assert abs(v - 1.75) > 1e-3, v" "$T/out" && ok || bad "3-D fit without the pitch columns"
  # a planar model (no pitch motor), a model without roll motors: exit 2 naming the column
  expect 2 "line 1: column 6 'pitch_amp_deg': a pitch law, but the model amphibot3 has no pitch motor" \
    "$LH" fit --data "$T/data3.csv" --param fluid.cd=0.5:5
  printf 'freq_hz,amp_deg,waves,turn,roll_waves,speed_mps\n1,20,1,0,0,0.3\n' >"$T/roll.csv"
  expect 2 "line 1: column 5 'roll_waves': a roll law, but the model eel3d has no roll motor" \
    "$LH" fit --model "$M3" --data "$T/roll.csv" --param fluid.cd=0.5:5
  printf 'freq_hz,amp_deg,waves,turn,pitch_amp_deg,speed_mps\n1,20,1,0,200,0.3\n' >"$T/pbig.csv"
  expect 2 "line 2: .*pitch" "$LH" fit --model "$M3" --data "$T/pbig.csv" --param fluid.cd=0.5:5

  # ---- docs/reproduction.md, "Fitting the fluid coefficients to the paper's speed map": the two
  # speeds printed for Fig. 7; the three coefficients refused, C_d and C_m to the printed digits
  F7="$(dirname "$0")/../docs/data/fig7_speeds.csv"
  expect 2 "2 measurements for 3 values: the data cannot determine more values" "$LH" fit \
    --data "$F7" --param fluid.cf=0.001:0.03 --param fluid.cd=0.3:5 --param fluid.cm=0.01:2 \
    --stop-distance 5
  expect 0 "" "$LH" fit --data "$F7" --param fluid.cd=0.3:5 --param fluid.cm=0.01:2 \
    --stop-distance 5 --json --quiet
  $PY - "$T/out" <<'EOF' && ok || bad "the Fig. 7 fit differs from docs/reproduction.md"
import json, sys
j = json.load(open(sys.argv[1]))
(cd, cm) = j["values"]
assert cd["key"] == "fluid.cd" and abs(cd["value"] - 0.7025) < 5e-5, cd
assert cm["key"] == "fluid.cm" and abs(cm["value"] - 0.0979) < 5e-5, cm
assert abs(cd["se"] - 0.066) < 5e-4 and abs(cm["se"] - 0.025) < 5e-4, (cd, cm)
assert abs(j["correlation"][0][1] + 0.89) < 5e-3, j["correlation"]
assert j["converged"] and j["identifiable"] and j["chi2"] < 1e-20 and j["dof"] == 0, j
assert j["chi2_start"] > 600 and j["chi2_start"] < 700, j["chi2_start"]
r = [e["speed_mps"] for e in j["residuals"]]
assert [e["measured"] for e in r] == [0.55, 0.07] and all(abs(e["residual"]) < 1e-9 for e in r), r
EOF

  # ---- C_f and the perimeter enter only through C_1 = C_f rho_f P: flagged, exit 1
  expect 1 "not identifiable.*fluid.cf.*segment.perimeter" "$LH" fit --data "$T/data.csv" \
    --param fluid.cf=0.001:0.03@0.008 --param segment.perimeter=0.05:0.5
fi
finish fit_cli
