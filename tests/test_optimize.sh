#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill optimize on the command line: bad options are refused (exit 2, naming them), a small
# search gives valid JSON and a CSV of one row per evaluation, identical on 1 and 2 threads, and
# the default search beats the best gait of the default 100-gait sweep that keeps the servo limit,
# within its 200 evaluations.
LH="$1"
[ -x "$LH" ] || { echo "usage: test_optimize.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"
PY=python3
[ -x /usr/bin/python3 ] && PY=/usr/bin/python3

expect 0 "" "$LH" optimize --help
grep -q "Hz" "$T/out" && grep -q "degrees" "$T/out" && ok || bad "--help lacks units"

# bad options: exit 2 naming the option, nothing written
expect 2 "\-\-freq" "$LH" optimize --freq 1:0
expect 2 "\-\-freq" "$LH" optimize --freq a:b
expect 2 "\-\-freq" "$LH" optimize --freq 1:2:3
expect 2 "\-\-freq" "$LH" optimize --freq :2
expect 2 "\-\-amp" "$LH" optimize --amp nan:50
expect 2 "\-\-amp" "$LH" optimize --amp 10:inf
expect 2 "\-\-freq" "$LH" optimize --freq 0.4:1 --freq 0.5:1
expect 2 "\-\-evals" "$LH" optimize --evals 1
expect 2 "\-\-evals" "$LH" optimize --evals 1e308
expect 2 "\-\-evals" "$LH" optimize --evals -5
expect 2 "\-\-design" "$LH" optimize --evals 20 --design 30
expect 2 "\-\-starts" "$LH" optimize --starts 65
expect 2 "\-\-xtol" "$LH" optimize --xtol 0
expect 2 "\-\-seed" "$LH" optimize --seed x
expect 2 "\-\-objective" "$LH" optimize --objective fast
expect 2 "\-\-param" "$LH" optimize --param segment.length
expect 2 "\-\-param" "$LH" optimize --param =0:1
expect 2 "segment.length\[7\]" "$LH" optimize --param "segment.length[7]=0.2"
expect 2 "segment.mass" "$LH" optimize --param "segment.mass[0]=-1:1"
expect 2 "nope.x" "$LH" optimize --param "nope.x=0:1"
expect 2 "segment.length\[9\]" "$LH" optimize --param "segment.length[9]=0.1:0.2"
expect 2 "gait" "$LH" optimize --param "gait.freq=0.5:1"
expect 2 "twice" "$LH" optimize --param "fluid.cd=1:2" --param "fluid.cd=1:3"
MANY=""
for i in 0 1 2 3 4 5 6 7; do MANY="$MANY --param segment.length[$i]=0.01:0.3 --param segment.mass[$i]=0.1:0.3"; done
expect 2 "\-\-param: at most 16 variables" "$LH" optimize $MANY --param fluid.cd=1:2
# a key of the file that the model leaves at its default (eel3d's fluid.gravity, 9.81) is a
# variable as the others; a key that is not numbers says so
EEL="$(dirname "$0")/../models/eel3d.json"
expect 0 "" "$LH" optimize --model "$EEL" --param "fluid.gravity=1:10" --freq 1 --amp 20 \
  --waves 1 --duration 1 --stop-distance 0 --evals 2 --design 2 --no-constraint
grep -q "fluid.gravity = " "$T/out" && ok || bad "fluid.gravity: $(head -c 300 "$T/out")"
expect 2 "joint.axis is not a" "$LH" optimize --model "$EEL" \
  --param "joint.axis=0:1"
# a segment's length as a variable moves the joints behind it (their offsets are derived, not
# given, in eel12.json; docs/api.md, Spec and compiled model): each evaluation swims as the model
# file edited by hand, bit for bit
SRCM="$(dirname "$0")/../models"
expect 0 "" "$LH" optimize --model "$SRCM/eel12.json" --param "segment.length[1]=0.15:0.25" \
  --freq 1 --amp 15 --waves 1 --duration 3 --stop-distance 0 --evals 2 --design 2 \
  --no-constraint --threads 1 --out "$T/len.csv"
$PY - "$T/len.csv" "$SRCM/eel12.json" "$LH" "$T" <<'PYEOF' && ok || bad "optimize --param segment.length[1]"
import csv, json, subprocess, sys
rows = list(csv.DictReader(open(sys.argv[1])))
text = open(sys.argv[2]).read()
for r in rows:
    v = r["segment.length[1]"]
    edited = text.replace("[0.097, 0.097,", "[0.097, %s," % v, 1)
    path = sys.argv[4] + "/len_edited.json"
    open(path, "w").write(edited)
    out = subprocess.run([sys.argv[3], "swim", "--model", path, "--freq", "1", "--amp", "15",
                          "--waves", "1", "--duration", "3", "--stop-distance", "0", "--json"],
                         capture_output=True, text=True, check=True).stdout
    swim = json.loads(out)
    assert float(r["speed_mps"]) == swim["speed"], (v, r["speed_mps"], swim["speed"])
    length = json.loads(subprocess.run([sys.argv[3], "model", "show", "--model", path],
                                       capture_output=True, text=True).stdout)
    assert "joint" not in length, "derived offsets written"
PYEOF
expect 2 "bounds" "$LH" optimize --freq 0.4:1e4
expect 2 "unknown option" "$LH" optimize --frobnicate
mkdir "$T/dir"
expect 2 "\-\-out" "$LH" optimize --out "$T/dir"
# a model without a servo limit: the search runs unconstrained, and says so
"$LH" model show | sed 's/"torque_limit": 0.57/"torque_limit": 0/' >"$T/nolim.json"
expect 0 "" "$LH" optimize --model "$T/nolim.json" --evals 4 --design 3 --amp 10:20 --freq 1 \
  --waves 0.5 --duration 2 --stop-distance 0 --json
grep -q '"constraint": null' "$T/out" && ok || bad "no limit: $(head -c 300 "$T/out")"

# a small search: the amplitude at 1 Hz, 0.5 waves
SMALL="--freq 1 --waves 0.5 --amp 10:40 --duration 4 --stop-distance 0 --evals 20 --design 8 --starts 2"
expect 0 "" "$LH" optimize $SMALL --threads 1 --json --out "$T/o1.csv"
cp "$T/out" "$T/o1.json"
expect 0 "" "$LH" optimize $SMALL --threads 2 --json --out "$T/o2.csv"
cp "$T/out" "$T/o2.json"
cmp -s "$T/o1.csv" "$T/o2.csv" && ok || bad "1 and 2 threads give different CSVs"
$PY - "$T/o1.json" "$T/o2.json" "$T/o1.csv" <<'PYEOF' && ok || bad "the small search's JSON/CSV"
import csv, json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
a.pop("wall_s"); b.pop("wall_s")
assert a == b, "1 and 2 threads differ"
best = a["best"]
assert a["found"] and best["feasible"] and best["status"] == "ok", best
assert best["max_motor_torque_nm"] <= a["torque_limit_nm"], best
assert abs(best["max_motor_torque_nm"] / a["torque_limit_nm"] - 1) < 5e-3, "constraint not active"
assert best["freq_hz"] == 1 and best["waves"] == 0.5 and 10 <= best["amp_deg"] <= 40
rows = list(csv.DictReader(open(sys.argv[3])))
assert len(rows) == a["evaluations"] <= 20, (len(rows), a["evaluations"])
assert [int(r["evaluation"]) for r in rows] == list(range(len(rows)))
assert sum(r["start"] == "0" for r in rows) == 8
r = rows[best["evaluation"]]
assert float(r["speed_mps"]) == best["speed_mps"] and r["feasible"] == "1"
for r in rows:
    feas = r["status"] == "ok" and float(r["max_motor_torque_nm"]) <= 0.57
    assert (r["feasible"] == "1") == feas, r
PYEOF
# the summary without --json
expect 0 "" "$LH" optimize $SMALL
grep -q "best: nu = 1 Hz" "$T/out" && grep -q "limit 0.57 N m" "$T/out" && ok || bad "summary: $(cat "$T/out")"
# the cost of transport: the objective column is the cost_of_transport column
expect 0 "" "$LH" optimize $SMALL --objective cot --json --out "$T/cot.csv"
$PY - "$T/out" "$T/cot.csv" <<'PYEOF' && ok || bad "--objective cot"
import csv, json, sys
res = json.load(open(sys.argv[1]))
b = res["best"]
assert res["objective"] == "cot" and b["objective"] == b["cost_of_transport"] > 0, b
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["feasible"] == "1"]
assert all(float(r["objective"]) == float(r["cost_of_transport"]) for r in rows)
assert min(float(r["objective"]) for r in rows) == b["objective"]
PYEOF
# nothing feasible: exit 1, said so, the CSV still written
expect 1 "no evaluated gait kept the torque limit" "$LH" optimize --freq 1.2 --amp 45:50 \
  --waves 0.5 --duration 3 --stop-distance 0 --evals 6 --design 4 --starts 1 --out "$T/inf.csv"
[ "$(wc -l <"$T/inf.csv")" -ge 5 ] && ok || bad "the infeasible search's CSV"
# without the constraint the same search is feasible, above the limit
expect 0 "" "$LH" optimize --freq 1.2 --amp 45:50 --waves 0.5 --duration 3 --stop-distance 0 \
  --evals 6 --design 4 --starts 1 --no-constraint --json
$PY -c "import json,sys; b=json.load(open(sys.argv[1]))['best']; assert b['max_motor_torque_nm'] > 0.57" \
  "$T/out" && ok || bad "--no-constraint"

# the target: the default search (200 evaluations) against the default sweep's best cell within
# the servo limit
expect 0 "" "$LH" sweep --out "$T/sweep.csv" --quiet
expect 0 "" "$LH" optimize --json --out "$T/opt.csv"
$PY - "$T/sweep.csv" "$T/out" <<'PYEOF' && ok || bad "the optimum does not beat the sweep"
import csv, json, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["status"] == "ok" and r["torque_limited"] == "0"]
cell = max(float(r["speed_mps"]) for r in rows)
res = json.load(open(sys.argv[2]))
assert res["evaluations"] <= 200 and res["found"], res
print("sweep best within the limit %.6f m/s; optimum %.6f m/s (%d evaluations)"
      % (cell, res["best"]["speed_mps"], res["evaluations"]))
assert res["best"]["speed_mps"] >= cell and res["best"]["max_motor_torque_nm"] <= 0.57
PYEOF
# ---- nothing feasible: where the rows are (or how to get them); the best's warnings in the text ----
expect 1 "kept the torque limit within the bounds (\-\-out FILE.csv writes every evaluation with its status)" \
  "$LH" optimize --freq 1 --amp 45 --waves 0.5 --param 'segment.length[7]=0.1:0.3' --evals 6 --duration 2 --quiet
grep -q "^  warning: startup: the last full period (2 of the run)" "$T/out" && ok || bad "optimize summary lacks the startup warning: $(cat "$T/out")"
expect 1 "(see the rows' status in standard output)" \
  "$LH" optimize --freq 1 --amp 45 --waves 0.5 --param 'segment.length[7]=0.1:0.3' --evals 6 --duration 2 --quiet --out -
grep -q "\[evaluation [0-9]* in standard output\]" "$T/err" && ok || bad "optimize --out -: $(cat "$T/err")"
# ---- the constraint cannot relax itself; undefined objectives are refused ----
for k in motor.torque_limit motor.saturate 'motor.torque_limit[0]'; do
  expect 2 "cannot be a variable: the torque limit is the constraint" \
    "$LH" optimize --param "$k=0:1" --evals 4 --quiet
  grep -qF "optimize: $k cannot be" "$T/err" && ok || bad "$k: $(cat "$T/err")"
  grep -q "optimize: optimize:" "$T/err" && bad "the command named twice: $(cat "$T/err")" || ok
done
expect 2 "the wave amplitude is 0 at every point.*(speed) is 0 everywhere" \
  "$LH" optimize --amp 0 --evals 4 --quiet
expect 2 "the wave amplitude is 0 at every point.*(cost of transport) is undefined" \
  "$LH" optimize --amp 0 --objective cot --evals 4 --quiet
# the JSON best: booleans, the honest name, the warnings
expect 0 "" "$LH" optimize --freq 1 --waves 0.5 --amp 10:40 --duration 3 --evals 6 --json --quiet
python3 - "$T/out" <<'PY' && ok || bad "optimize --json best: booleans and warnings"
import json, sys
b = json.load(open(sys.argv[1]))["best"]
assert b["torque_limited"] is False and b["exceeds_torque_limit"] is False and b["feasible"] is True, b
assert b["warnings"] == [], b
PY
# ---- 3-D (docs/3d.md, Optimisation in 3-D): the pitch and roll laws as variables, the 3-D objectives ----
for o in depth_rate climb_rate level; do
  expect 2 "\-\-objective $o: the model amphibot3 is planar" "$LH" optimize --objective $o --min-speed 0.1 --evals 4 --quiet
done
expect 2 "\-\-objective: 'dive' is not an objective" "$LH" optimize --model "$EEL" --objective dive
expect 2 "\-\-min-speed" "$LH" optimize --model "$EEL" --objective level --pitch-offset -3:3 --evals 4 --quiet
expect 2 "\-\-min-speed is for \-\-objective level" "$LH" optimize --model "$EEL" --objective depth_rate --min-speed 0.1 --pitch-offset -3:3 --evals 4 --quiet
expect 2 "\-\-pitch-offset" "$LH" optimize --model "$EEL" --pitch-offset 3:-3 --evals 4 --quiet
expect 2 "roll_offset: the model eel3d has no roll motor" "$LH" optimize --model "$EEL" --roll-offset -3:3 --evals 4 --quiet
expect 2 "pitch_amp: the model amphibot3 has no pitch motor" "$LH" optimize --pitch-amp 0:5 --evals 4 --quiet
OPT3="--model $EEL --pitch-offset -3:3 --duration 3 --dt 2e-3 --stop-distance 0 --evals 8 --design 4 --starts 1 --quiet"
expect 0 "" "$LH" optimize $OPT3 --objective depth_rate --json --out "$T/dive.csv"
$PY - "$T/out" "$T/dive.csv" <<'PYEOF' && ok || bad "optimize --objective depth_rate on eel3d"
import csv, json, sys
res = json.load(open(sys.argv[1]))
b = res["best"]
assert res["objective"] == "depth_rate" and res["variables"][0]["name"] == "pitch_offset_deg", res
assert abs(res["variables"][0]["lo"] + 3) < 1e-12 and abs(res["variables"][0]["hi"] - 3) < 1e-12, res["variables"]
assert abs(b["pitch_offset_deg"] - 3) < 1e-12 and b["objective"] == b["vz_mps"] < -0.05, b  # +3 deg dives
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 8 and "roll_mean_rad" in rows[0] and "objective" in rows[0]
for r in rows:
    if r["objective"]:
        assert float(r["objective"]) == float(r["vz_mps"]), r
assert min(float(r["objective"]) for r in rows if r["feasible"] == "1") == b["objective"]
PYEOF
expect 0 "" "$LH" optimize $OPT3 --objective level --min-speed 0.1 --roll-weight 2 --no-constraint --json
$PY - "$T/out" <<'PYEOF' && ok || bad "optimize --objective level on eel3d"
import json, sys
res = json.load(open(sys.argv[1]))
b = res["best"]
assert res["min_speed_mps"] == 0.1 and res["roll_weight_mps_per_rad"] == 2, res
assert b["objective"] == abs(b["vz_mps"]) + 2 * abs(b["roll_mean_rad"]), b
assert b["speed_mps"] >= 0.1 and abs(b["pitch_offset_deg"]) < 3, b
PYEOF
finish optimize_cli
