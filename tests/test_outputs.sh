#!/bin/sh
# SPDX-License-Identifier: MIT
# What the CLI writes and reads: '-' as standard output (and where it is refused), no output over
# an input, shipped models by name (lighthill model list), view --recording, sweep --json, JSON
# numbers in their shortest exact text.
#   test_outputs.sh path/to/lighthill
L=${1:?usage: test_outputs.sh path/to/lighthill}
L=$(cd "$(dirname "$L")" && pwd)/$(basename "$L") # (the tests run in other directories)
. "$(dirname "$0")/harness.sh"
SRC=$(cd "$(dirname "$0")/.." && pwd)
cd "$T" || exit 1

# ---- JSON numbers: the shortest text that reads back as the same double ----
"$L" swim --duration 0.3 --json >s.json
check "swim --json: dt 5e-4 prints as 0.0005" grep -q '"dt": 0.0005,' s.json
grep -q '0000000000\|9999999999' s.json && bad "swim --json has a 17-digit tail: $(cat s.json)" || ok
# the gait's degrees as given (the model holds radians: 30 deg -> rad -> deg is 29.999999999999996)
"$L" swim --amp 30 --duration 0.3 --json >s30.json
check "swim --amp 30 --json: amp_deg 30" grep -q '"amp_deg": 30,' s30.json
# random doubles given as --dt and --duration come back exactly, in no more digits than Python's
# repr (the shortest round trip)
python3 - "$L" <<'PY' && ok || bad "random --dt/--duration do not round-trip in the shortest text"
import json, random, subprocess, sys
random.seed(7)
for i in range(40):
    dt = random.uniform(2e-4, 6e-4) if i % 2 else float("%.4g" % random.uniform(2e-4, 6e-4))
    dur = random.uniform(0.05, 0.2)
    p = subprocess.run([sys.argv[1], "swim", "--dt", repr(dt), "--duration", repr(dur), "--json"],
                       capture_output=True, text=True, check=True)
    o = json.loads(p.stdout)
    assert o["dt"] == dt and o["duration"] == dur, (dt, dur, p.stdout[:200])
    for key, v in (("dt", dt), ("duration", dur)):
        txt = p.stdout.split('"%s": ' % key)[1].split(",")[0]
        digits = lambda s: len(s.split("e")[0].replace("-", "").replace(".", "").lstrip("0"))
        assert float(txt) == v and digits(txt) <= digits(repr(v)), (txt, repr(v))
PY
# shortest FILE...: every number of these JSON files in no more digits than the shortest text
# that reads back as the same double (Python's repr)
shortest() {
  python3 - "$@" <<'PY'
import json, sys
digits = lambda s: len(s.split("e")[0].split("E")[0].replace("-", "").replace(".", "").strip("0"))
for p in sys.argv[1:]:
    nums = []
    json.loads(open(p).read(), parse_float=lambda s: nums.append(s) or float(s))
    assert nums, p
    for s in nums:
        assert digits(s) <= digits(repr(float(s))), (p, s)
PY
}
"$L" view --duration 1 --quiet --recording rec.json
check "swim --json, view --recording: the shortest exact numbers" shortest s.json rec.json

# ---- '-': the CSV on standard output, the same bytes as the file ----
"$L" swim --duration 0.5 --every 50 --quiet --out swim.csv >/dev/null
"$L" swim --duration 0.5 --every 50 --quiet --out - >swim_out.csv 2>swim.err
check "swim --out -: the CSV on stdout, the same as --out FILE" cmp swim.csv swim_out.csv
check "swim --out -: the summary goes to stderr" grep -q "time series" swim.err
"$L" swim --duration 0.5 --every 50 --quiet --out /dev/stdout >swim_dev.csv 2>/dev/null
check "swim --out /dev/stdout: the same" cmp swim.csv swim_dev.csv
"$L" swim --duration 0.5 --every 50 --quiet --out - 2>/dev/null | head -1 >head.txt
check "swim --out - | head: the header" grep -q "^t,x,y,yaw" head.txt
expect 2 "both would go to standard output" "$L" swim --out - --json
for c in midlines lateral thrust; do
  "$L" $c --cycle 1 --out $c.csv >/dev/null 2>&1
  "$L" $c --cycle 1 --out - >$c.out 2>$c.err
  check "$c --out -: the CSV on stdout, the same as --out FILE" cmp $c.csv $c.out
done
check "thrust --out -: the cycle means on stderr" grep -q "mean thrust" thrust.err
"$L" transient --periods 1 --out tr.csv --speeds sp.csv
"$L" transient --periods 1 --out - --speeds sp2.csv >tr.out
check "transient --out -" cmp tr.csv tr.out
"$L" transient --periods 1 --speeds - >sp.out
check "transient --speeds -" cmp sp.csv sp.out
expect 2 "name the same file" "$L" transient --periods 1 --out - --speeds /dev/stdout
"$L" view --duration 1 --quiet --out v.html
"$L" view --duration 1 --quiet --out - >v.out
check "view --out -: the page on stdout" cmp v.html v.out
if "$L" optimize --help >/dev/null 2>&1 && "$L" optimize --freq 0.8:1.2 --amp 25 --waves 0.5 --no-constraint \
  --evals 6 --duration 3 --quiet --threads 1 --out opt.csv >/dev/null 2>opt.err; then
  "$L" optimize --freq 0.8:1.2 --amp 25 --waves 0.5 --no-constraint --evals 6 --duration 3 --quiet --threads 1 \
    --out - >opt.out 2>opt.err2
  check "optimize --out -: the CSV on stdout, the same as --out FILE" cmp opt.csv opt.out
  check "optimize --out -: the summary on stderr" grep -q "evaluations" opt.err2
  expect 2 "both would go to standard output" "$L" optimize --freq 0.8:1.2 --out - --json
  "$L" optimize --freq 0.8:1.2 --amp 25 --waves 0.5 --no-constraint --evals 6 --duration 3 --quiet --threads 1 \
    --json >opt.json
  check "optimize --json: the shortest exact numbers" shortest opt.json
elif grep -q "without NLopt" opt.err; then
  ok
else
  bad "optimize failed: $(cat opt.err)"
fi
# refused where it cannot work, with nothing written
expect 2 "resumes from it" "$L" sweep --out - --freq 1 --amp 25 --waves 0.5 --duration 1
expect 2 "standard output" "$L" sweep --out /dev/stdout --freq 1 --amp 25 --waves 0.5 --duration 1
expect 2 "the video is binary" "$L" animate --out - --duration 1
check "no file '-', '-.json' or '-.lock' left" test ! -e ./- -a ! -e ./-.json -a ! -e ./-.lock

# ---- sweep --json: what it ran, the fastest gait ----
"$L" sweep --freq 0.6,1 --amp 25 --waves 0.5,1 --duration 3 --out sw.csv --json >sw1.json
"$L" sweep --freq 0.6,1 --amp 25 --waves 0.5,1 --duration 3 --out sw.csv --json >sw2.json
check "sweep --json: the shortest exact numbers" shortest sw1.json
check "sweep --json: keys, counts, the fastest row" python3 - sw1.json sw2.json sw.csv <<'PY'
import csv, json, os, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
rows = list(csv.DictReader(open(sys.argv[3])))
for d in (a, b):
    assert set(d) == {"out", "metadata", "gaits", "run", "resumed", "duplicates_dropped", "ok",
                      "failed", "wall_s", "threads", "ranks", "fastest"}, sorted(d)
    assert d["gaits"] == 4 and d["ok"] == 4 and d["failed"] == 0 and d["ranks"] == 1
    assert d["out"] == os.path.realpath(sys.argv[3]) and d["metadata"] == d["out"] + ".json"
    best = max(rows, key=lambda r: float(r["speed_mps"]))
    f = d["fastest"]
    assert f["speed_mps"] == float(best["speed_mps"]) and f["freq_hz"] == float(best["freq_hz"])
    assert f["status"] == "ok" and isinstance(f["torque_limited"], bool) and f["radius_m"] is None
assert (a["run"], a["resumed"]) == (4, 0) and (b["run"], b["resumed"]) == (0, 4)
PY

# ---- one name per quantity (docs/file-formats.md, The names of one quantity across outputs):
# swim --json has the sweep's unit-suffixed name beside each older key, the same value (null too)
"$L" swim --duration 3 --turn 0.2 --json >n.json
"$L" swim --duration 0.5 --json >nshort.json
check "swim --json: the unit-suffixed names beside the older keys" python3 - n.json nshort.json <<'PY'
import json, sys
renamed = {"speed": "speed_mps", "speed_head": "speed_head_mps", "radius": "radius_m",
           "max_motor_torque": "max_motor_torque_nm", "torque_limited": "exceeds_torque_limit",
           "torque_limit": "torque_limit_nm", "t_end": "t_end_s", "dt": "dt_s",
           "duration": "duration_s"}
for p in sys.argv[1:]:
    j = json.load(open(p))
    for old, new in renamed.items():
        assert j[new] == j[old], (p, old, new)
    for k in ("reactive", "caudal", "lateral", "axial"):
        assert j["thrust_%s_n" % k] == j["thrust"][k], (p, k)
    for k in ("motor", "motor_positive", "drag", "caudal", "spring"):
        assert j["power_%s_w" % k] == j["power"][k], (p, k)
    assert (j["status"] == "short") == (j["speed_mps"] is None), p
PY
check "sweep --json: fastest has exceeds_torque_limit, the torque_limited column's value" \
  python3 - sw1.json <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))["fastest"]
assert isinstance(f["exceeds_torque_limit"], bool) and f["exceeds_torque_limit"] == f["torque_limited"]
PY

# ---- no output may overwrite an input (the model), by file identity ----
"$L" model show --model eel12 >m.json
cp m.json m.orig
ln m.json hard.json
ln -s m.json sym.json
cp m.json m.gif
nomodel() { # nomodel DESCRIPTION: m.json (and its links) unchanged
  if cmp -s m.json m.orig; then ok; else bad "$1 overwrote the model"; cp m.orig m.json; fi
}
for out in m.json ./m.json hard.json sym.json "$T/m.json"; do
  for c in swim view optimize sweep; do
    expect 2 "\-\-out and \-\-model name the same file" "$L" $c --model m.json --out "$out" --duration 1
    nomodel "$c --model m.json --out $out"
  done
  for c in midlines lateral thrust; do
    expect 2 "\-\-out and \-\-model name the same file" "$L" $c --model m.json --out "$out"
    nomodel "$c --model m.json --out $out"
  done
  expect 2 "\-\-speeds and \-\-model name the same file" "$L" transient --model m.json --speeds "$out"
  nomodel "transient --speeds $out"
  expect 2 "\-\-out and \-\-model name the same file" "$L" transient --model m.json --out "$out"
  nomodel "transient --out $out"
  expect 2 "\-\-recording and \-\-model name the same file" "$L" view --model m.json --out v2.html --recording "$out"
  nomodel "view --recording $out"
done
expect 2 "\-\-out and \-\-model name the same file" "$L" animate --model m.gif --out m.gif --duration 1
cmp -s m.gif m.orig && ok || bad "animate overwrote its model"
# sweep: its metadata FILE.csv.json is an output too
cp m.json s.csv.json
expect 2 "metadata FILE.csv.json) and \-\-model" "$L" sweep --model s.csv.json --out s.csv --duration 1
cmp -s s.csv.json m.orig && ok || bad "sweep overwrote its model (the metadata)"
# stdout redirected onto the model
"$L" swim --model m.json --duration 0.2 --out - >>m.json 2>err.txt
check "swim --out - >>MODEL: exit 2" test $? -eq 2
check "... says standard output" grep -q "standard output, redirected to it" err.txt
nomodel "swim --out - >>m.json"
# a model given by name is the shipped file: an output of the same name here is another file
"$L" swim --model eel12 --duration 0.2 --out eel12.json >/dev/null && ok || bad "swim --model eel12 --out eel12.json (a new file here)"
head -1 eel12.json | grep -q "^t,x,y" && ok || bad "swim --model eel12 --out eel12.json wrote no CSV"
grep -q '"name": "eel12"' "$SRC/models/eel12.json" && ok || bad "the shipped eel12.json was changed"
rm -f eel12.json

# ---- shipped models by name (from the source tree for a build tree's lighthill) ----
mkdir -p elsewhere && cd elsewhere || exit 1
"$L" swim --model eel12 --duration 1 --json >e.json && ok || bad "swim --model eel12 from another directory"
check "... the eel12 model" grep -q '"model": "eel12"' e.json
"$L" swim --model eel12.json --duration 1 --json >e2.json && ok || bad "swim --model eel12.json"
check "eel12 = eel12.json = the file" cmp e.json e2.json
"$L" swim --model "$SRC/models/eel12.json" --duration 1 --json >e3.json
check "... = the file by its path" cmp e.json e3.json
expect 2 "shipped models: amphibot3, amphibot3_3d, amphibot3_amphibious, eel12, eel3d, tapered" "$L" swim --model eel13
expect 2 "lighthill model list" "$L" swim --model eel13.json
expect 2 "does not exist" "$L" swim --model ./eel12.json
expect 0 "" "$L" model list
for n in amphibot3 amphibot3_3d amphibot3_amphibious eel12 eel3d tapered; do
  grep -q "^  $n  *[A-Z]" "$T/out" && ok || bad "model list lacks $n: $(cat "$T/out")"
done
grep -q "^in $SRC/models:" "$T/out" && ok || bad "model list does not say where: $(cat "$T/out")"
expect 0 "" "$L" model check eel3d
grep -q "eel3d.json: ok" "$T/out" && ok || bad "model check eel3d: $(cat "$T/out")"
expect 0 "" "$L" model show --model tapered
grep -q '"name": "tapered"' "$T/out" && ok || bad "model show --model tapered"
# a file of that name here comes first
"$L" model show >eel12.json
"$L" swim --model eel12.json --duration 1 --json >here.json
check "a file eel12.json here comes before the shipped one" grep -q '"model": "amphibot3"' here.json
cd "$T" || exit 1

finish test_outputs
