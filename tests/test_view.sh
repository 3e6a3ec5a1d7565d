#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill view: the options (exit 2 naming the input), the output path checks, the page (the
# recording embedded as JSON, escaped), and the page in headless Chromium: two screenshots at two
# times differ (the body moved), the script ran to the requested frame, the console is empty.
#   test_view.sh path/to/lighthill
# Environment (tests/CMakeLists.txt): LH_CHROMIUM, LH_PYTHON (a python3 with Pillow); empty or
# unset: those checks are skipped, unless LH_REQUIRE_VIEW=1 (then a missing tool is a failure).
LH="$1"
[ -x "$LH" ] || { echo "usage: test_view.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"
CHROMIUM=${LH_CHROMIUM:-}
PY=${LH_PYTHON:-}
missing() { # a tool is missing: skip (say so), or fail when required
  if [ "${LH_REQUIRE_VIEW:-0}" = 1 ]; then bad "$1 is missing (LH_REQUIRE_VIEW)"; else
    echo "test_view: $1 is missing: skipped $2"; fi
}

expect 0 "" "$LH" view --help
grep -q "usage: lighthill view" "$T/out" && grep -q "frames recorded per simulated second" "$T/out" && ok || bad "view --help"
expect 0 "" "$LH" --help
grep -q "view" "$T/out" && grep -q "animate" "$T/out" && ok || bad "lighthill --help lacks view/animate"

# bad options: exit 2 naming the input
for v in nan inf -inf 1e308 -1 0 "" abc 1x 241; do
  expect 2 "\-\-fps" "$LH" view --out "$T/bad.html" --fps "$v"
done
expect 2 "needs a value" "$LH" view --out "$T/bad.html" --fps
expect 2 "\-\-out FILE is required" "$LH" view
expect 2 "needs a value" "$LH" view --out
expect 2 "\-\-bogus" "$LH" view --out "$T/bad.html" --bogus
expect 2 "\-\-length" "$LH" view --out "$T/bad.html" --length 3
expect 2 "\-\-fps" "$LH" view --out "$T/bad.html" --fps 240 --dt 0.005
# messages state the true bounds; a page needs at least 2 frames
expect 2 "\-\-fps: -1 frames/s must be > 0 and <= 240" "$LH" view --out "$T/bad.html" --fps -1
expect 2 "\-\-length: -1 s must be > 0" "$LH" animate --out "$T/bad.gif" --length -1
expect 2 "\-\-fps: a frame every 1e+09 s over \-\-duration 10 s is 1 frame: at least 2 are needed (\-\-fps >= 0.1 frames/s" "$LH" view --out "$T/bad.html" --fps 1e-9
expect 2 "at least 2 are needed" "$LH" view --out "$T/bad.html" --fps 0.09
expect 0 "" "$LH" view --out "$T/two.html" --fps 0.1 --quiet
grep -q '"frames": 2,' "$T/two.html" && ok || bad "view --fps 0.1 over 10 s: not 2 frames"
rm -f "$T/two.html"
expect 2 "\-\-freq" "$LH" view --out "$T/bad.html" --freq nan
expect 2 "\-\-duration" "$LH" view --out "$T/bad.html" --duration -1
expect 2 "more than once\|already given\|twice" "$LH" view --out "$T/bad.html" --fps 10 --fps 20
expect 2 "frames" "$LH" view --out "$T/bad.html" --duration 1e5 --fps 200 --dt 0.001
# output paths: a directory, a FIFO, a dangling symlink, an empty name, a missing directory
mkdir "$T/dir"
expect 2 "directory" "$LH" view --out "$T/dir"
mkfifo "$T/fifo"
expect 2 "FIFO" "$LH" view --out "$T/fifo"
ln -s "$T/nowhere/x.html" "$T/dangling"
expect 2 "" "$LH" view --out "$T/dangling"
expect 2 "" "$LH" view --out ""
expect 2 "" "$LH" view --out "$T/nodir/x.html"
[ -z "$(ls "$T" | grep -v '^\(dir\|fifo\|dangling\|out\|err\)$')" ] && ok || bad "refused runs left files: $(ls "$T")"

# a diverging run: exit 1, no page, an existing page untouched
"$LH" model show | sed 's/"cd": 1.75/"cd": 100/' >"$T/cd100.json"
echo "keep" >"$T/keep.html"
expect 1 "diverged at t =" "$LH" view --model "$T/cd100.json" --dt 0.005 --out "$T/keep.html" --quiet
[ "$(cat "$T/keep.html")" = keep ] && ok || bad "a failed run clobbered keep.html"
ls "$T" | grep -q tmp && bad "a failed run left a temporary file" || ok

# the page: the template around the recording, the JSON as docs/file-formats.md says
expect 0 "" "$LH" view --out "$T/swim.html" --duration 4 --fps 20 --quiet
[ -s "$T/swim.html" ] && ok || bad "no page written"
grep -q "__LH_RECORDING__" "$T/swim.html" && bad "the marker is still in the page" || ok
grep -q "http://\|https://\|<link\|src=" "$T/swim.html" && bad "the page refers to something outside it" || ok
python3 - "$T/swim.html" <<'PY' && ok || bad "the recording in the page"
import json, re, sys
html = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<script id="lh-data" type="application/json">(.*?)</script>', html, re.S)
d = json.loads(m.group(1))
assert d["format"] == "lighthill recording" and d["version"] == 1, d["format"]
assert d["frames"] == 81 == len(d["t"]) == len(d["x"]) == len(d["y"]) == len(d["thrust"]), d["frames"]
assert all(abs(t - k / 20) <= 2.5e-4 + 1e-9 for k, t in enumerate(d["t"])), "frame times"
assert all(len(r) == d["vertices"] for r in d["x"] + d["y"]), "vertices"
assert len(d["periods"]) == 4 and [p["k"] for p in d["periods"]] == [0, 1, 2, 3], d["periods"]
assert d["status"] == "ok" and 0.5 < d["speed"] < 0.8, d["speed"]
assert abs(d["periods"][-1]["speed"] - d["speed"]) < 1e-5, "the last period is the cruising speed"
assert d["x"][-1][0] < d["x"][0][0] - 1.0, "the head swam along -x"
PY
# the cruising speed in the page is lighthill swim's
"$LH" swim --duration 4 --json >"$T/swim.json"
python3 - "$T/swim.html" "$T/swim.json" <<'PY' && ok || bad "the page's speed is not lighthill swim's"
import json, re, sys
html = open(sys.argv[1], encoding="utf-8").read()
d = json.loads(re.search(r'<script id="lh-data" type="application/json">(.*?)</script>', html, re.S).group(1))
assert d["speed"] == json.load(open(sys.argv[2]))["speed"], d["speed"]
PY
# a model name that closes the script element is escaped
"$LH" model show | sed 's/"name": "amphibot3"/"name": "a<\/script><b>x"/' >"$T/evil.json"
expect 0 "" "$LH" view --model "$T/evil.json" --out "$T/evil.html" --duration 1 --quiet
grep -q '</script><b>' "$T/evil.html" && bad "the model name was not escaped" || ok
grep -q 'a\\u003c/script>\\u003cb>x' "$T/evil.html" && ok || bad "the escaped name is not in the page"
# symlinked output: the existing target is replaced, the link kept
echo old >"$T/target.html"
ln -s "$T/target.html" "$T/link.html"
expect 0 "" "$LH" view --out "$T/link.html" --duration 1 --quiet
[ -L "$T/link.html" ] && grep -q "lighthill recording" "$T/target.html" && ok || bad "a symlinked --out"

# several gaits: --also SPEC (repeatable), each checked as the first gait is
long=$(printf 'freq=1,%.0s' $(seq 1 50))
for v in "" "freq" "freq=" "freq=nan" "freq=inf" "freq=-1" "freq=0" "amp=1e308" "waves=abc" \
  "bogus=1" "freq=1,freq=2" "cpg,law" "," "=1" "amp=200" "ramp=-1" "$long"; do
  expect 2 "\-\-also" "$LH" view --out "$T/bad.html" --also "$v"
done
expect 2 "\-\-also" "$LH" view --out "$T/bad.html" --also freq=300 --dt 0.001
expect 2 "at most 7" "$LH" view --out "$T/bad.html" --also freq=1 --also freq=1 --also freq=1 \
  --also freq=1 --also freq=1 --also freq=1 --also freq=1 --also freq=1
expect 2 "\-\-also" "$LH" animate --out "$T/bad.gif" --also freq=1
expect 0 "" "$LH" view --out "$T/multi.html" --duration 3 --fps 10 --also freq=1.5,amp=30 \
  --also turn=0.3,cpg --quiet
"$LH" swim --duration 3 --freq 1.5 --amp 30 --json >"$T/s2.json"
"$LH" swim --duration 3 --turn 0.3 --cpg --json >"$T/s3.json"
python3 - "$T/multi.html" "$T/s2.json" "$T/s3.json" <<'PY' && ok || bad "the page of three gaits"
import json, re, sys
html = open(sys.argv[1], encoding="utf-8").read()
d = json.loads(re.search(r'<script id="lh-data" type="application/json">(.*?)</script>', html, re.S).group(1))
assert d["format"] == "lighthill recording" and len(d["runs"]) == 3, d.keys()
a, b, c = d["runs"]
assert a["gait"]["freq_hz"] == 1 and b["gait"]["freq_hz"] == 1.5 and abs(b["gait"]["amp_deg"] - 30) < 1e-12
assert c["gait"]["turn"] == 0.3 and c["gait"]["controller"] == "cpg" and c["gait"]["freq_hz"] == 1
assert b["speed"] == json.load(open(sys.argv[2]))["speed"]
assert c["speed"] == json.load(open(sys.argv[3]))["speed"]
assert all(r["frames"] == 31 for r in d["runs"])
PY

# a 3-D model: its recording has the heights z (the side view), a planar one has none
EEL3D="$(dirname "$0")/../models/eel3d.json"
expect 0 "" "$LH" view --model "$EEL3D" --pitch-offset -1 --duration 4 --out "$T/eel3d.html" --quiet
grep -q '"z": \[\[' "$T/eel3d.html" && ok || bad "the 3-D page has no z"
grep -q '"z":' "$T/swim.html" && bad "the planar page has z" || ok

# the page in a browser: the frames at t = 1 s and t = 3 s differ, no console message
if [ -z "$CHROMIUM" ]; then
  missing chromium "the browser checks"
else
  shot() { # shot T NAME: screenshot at t = T, the DOM after the script, the console messages
    timeout 60 "$CHROMIUM" --headless --no-sandbox --disable-gpu --hide-scrollbars \
      --user-data-dir="$T/chrome" --enable-logging=stderr --v=0 --window-size=800,600 \
      --screenshot="$T/$2.png" "file://$T/swim.html#t=$1" >"$T/$2.log" 2>&1
    timeout 60 "$CHROMIUM" --headless --no-sandbox --disable-gpu --user-data-dir="$T/chrome" \
      --enable-logging=stderr --v=0 --dump-dom "file://$T/swim.html#t=$1" >"$T/$2.dom" 2>>"$T/$2.log"
  }
  shot 1 a
  shot 3 b
  for s in a b; do
    [ -s "$T/$s.png" ] && ok || bad "no screenshot $s: $(tail -3 "$T/$s.log")"
    grep "CONSOLE" "$T/$s.log" >"$T/$s.console"
    [ -s "$T/$s.console" ] && bad "the page's console is not empty: $(head -c 400 "$T/$s.console")" || ok
  done
  # opened without a time, it plays (how far it got depends on the browser's frame clock)
  timeout 60 "$CHROMIUM" --headless --no-sandbox --disable-gpu --user-data-dir="$T/chrome" \
    --enable-logging=stderr --v=0 --virtual-time-budget=3000 --dump-dom "file://$T/swim.html" \
    >"$T/p.dom" 2>"$T/p.log"
  grep -q 'data-playing="true"' "$T/p.dom" && ok || bad "the page does not start playing"
  grep -q 'data-playing="false"' "$T/a.dom" && ok || bad "#t=1 does not pause the page"
  grep "CONSOLE" "$T/p.log" >"$T/p.console"
  [ -s "$T/p.console" ] && bad "the playing page's console: $(head -c 400 "$T/p.console")" || ok
  # the page of three gaits: its script runs without a message too
  timeout 60 "$CHROMIUM" --headless --no-sandbox --disable-gpu --user-data-dir="$T/chrome" \
    --enable-logging=stderr --v=0 --dump-dom "file://$T/multi.html#t=2" >"$T/m.dom" 2>"$T/m.log"
  grep "CONSOLE" "$T/m.log" >"$T/m.console"
  [ -s "$T/m.console" ] && bad "the three-gait page's console: $(head -c 400 "$T/m.console")" || ok
  grep -q 'data-frame="20"' "$T/m.dom" && ok || bad "the three-gait page at t = 2 s is not frame 20"
  # the 3-D page (top and side views): no console message, and the side view shows the climb
  for tt in 1 3; do
    timeout 60 "$CHROMIUM" --headless --no-sandbox --disable-gpu --hide-scrollbars \
      --user-data-dir="$T/chrome" --enable-logging=stderr --v=0 --window-size=800,700 \
      --screenshot="$T/e$tt.png" "file://$T/eel3d.html#t=$tt" >"$T/e$tt.log" 2>&1
    grep "CONSOLE" "$T/e$tt.log" >"$T/e$tt.console"
    [ -s "$T/e$tt.console" ] && bad "the 3-D page's console: $(head -c 400 "$T/e$tt.console")" || ok
  done
  grep -q 'data-frame="20"' "$T/a.dom" && ok || bad "t = 1 s is not frame 20: $(grep -o 'data-frame="[0-9]*"' "$T/a.dom")"
  grep -q 'data-frame="60"' "$T/b.dom" && ok || bad "t = 3 s is not frame 60: $(grep -o 'data-frame="[0-9]*"' "$T/b.dom")"
  if [ -z "$PY" ]; then
    missing "python3 with Pillow" "the screenshot comparison"
  else
    "$PY" - "$T/a.png" "$T/b.png" <<'PY' && ok || bad "the screenshots at t = 1 s and 3 s"
import sys
from PIL import Image
a, b = (Image.open(p).convert("RGB") for p in sys.argv[1:3])
assert a.size == b.size == (800, 600), (a.size, b.size)
# the body's pixels (its stroke colour #1b3a5c, nothing else on the page has it) moved: many are
# body in one picture and not in the other, both ways
def body(im):
    return {i for i, p in enumerate(im.getdata())
            if abs(p[0] - 27) < 10 and abs(p[1] - 58) < 10 and abs(p[2] - 92) < 10}
ba, bb = body(a), body(b)
assert len(ba) > 200 and len(bb) > 200, "body pixels: %d, %d" % (len(ba), len(bb))
assert len(ba - bb) > 100 and len(bb - ba) > 100, "the body did not move: %d, %d pixels" % (
    len(ba - bb), len(bb - ba))
PY
    "$PY" - "$T/e1.png" "$T/e3.png" <<'PY' && ok || bad "the 3-D page's side view"
import sys
from PIL import Image
a, b = (Image.open(p).convert("RGB") for p in sys.argv[1:3])
# two views, one above the other: the body's stroke colour appears in two bands of rows, and in
# the lower one (the side view) it moved between t = 1 s and t = 3 s
def rows(im):
    w, h = im.size
    px = im.load()
    return {(x, y) for y in range(h) for x in range(0, w, 2)
            if abs(px[x, y][0] - 27) < 10 and abs(px[x, y][1] - 58) < 10 and abs(px[x, y][2] - 92) < 10}
ra, rb = rows(a), rows(b)
ys = sorted({y for _, y in ra})
gaps = [j for j in range(1, len(ys)) if ys[j] - ys[j - 1] > 30]
assert len(gaps) == 1, "want two bands of body pixels (top and side), got rows %s" % ys[:5]
cut = ys[gaps[0]]
la = {p for p in ra if p[1] >= cut}
lb = {p for p in rb if p[1] >= cut}
assert len(la) > 30 and len(la ^ lb) > 30, (len(la), len(la ^ lb))
PY
  fi
fi
finish test_view
