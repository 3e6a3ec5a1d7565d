#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill animate: the options (exit 2 naming the input), the output path checks, a failing
# renderer (exit 1, nothing written, nothing clobbered), and the MP4 and GIF it writes: the frame
# count and the frame size that ffprobe reads.
#   test_animate.sh path/to/lighthill
# Environment (tests/CMakeLists.txt): LH_FFPROBE; LH_ANIMATE_GIF=1 / LH_ANIMATE_MP4=1 when the
# renderer's python3 has matplotlib and Pillow / matplotlib finds ffmpeg. Without them those
# checks are skipped, unless LH_REQUIRE_VIEW=1 (then a missing tool is a failure).
LH="$1"
[ -x "$LH" ] || { echo "usage: test_animate.sh path/to/lighthill"; exit 2; }
. "$(dirname "$0")/harness.sh"
FFPROBE=${LH_FFPROBE:-}
missing() {
  if [ "${LH_REQUIRE_VIEW:-0}" = 1 ]; then bad "$1 is missing (LH_REQUIRE_VIEW)"; else
    echo "test_animate: $1 is missing: skipped $2"; fi
}

expect 0 "" "$LH" animate --help
grep -q "usage: lighthill animate" "$T/out" && grep -q "\-\-size WxH" "$T/out" && ok || bad "animate --help"

for v in nan inf 1e308 -1 0 "" abc; do
  expect 2 "\-\-fps" "$LH" animate --out "$T/bad.gif" --fps "$v"
  expect 2 "\-\-length" "$LH" animate --out "$T/bad.gif" --length "$v"
done
expect 2 "\-\-fps" "$LH" animate --out "$T/bad.gif" --fps 241
for v in 640 x360 640x 0x0 15x100 100x15 4097x100 abcxdef 1e3x100 -640x360 640x-360 640x360x2 " 640x360" 64.5x100 ""; do
  expect 2 "\-\-size" "$LH" animate --out "$T/bad.gif" --size "$v"
done
expect 2 "even" "$LH" animate --out "$T/bad.mp4" --size 641x360
expect 2 "must end in .mp4 or .gif" "$LH" animate --out "$T/bad.avi"
expect 2 "must end in .mp4 or .gif" "$LH" animate --out "$T/gif"
expect 2 "\-\-out FILE is required" "$LH" animate
expect 2 "\-\-bogus" "$LH" animate --out "$T/bad.gif" --bogus
expect 2 "\-\-thrust" "$LH" view --out "$T/bad.html" --thrust
expect 2 "\-\-fps" "$LH" animate --out "$T/bad.gif" --fps 100 --length 10 --duration 1 --dt 0.005
expect 2 "frames" "$LH" animate --out "$T/bad.gif" --fps 200 --length 1e5
expect 2 "\-\-amp" "$LH" animate --out "$T/bad.gif" --amp inf
mkdir "$T/dir.gif"
expect 2 "directory" "$LH" animate --out "$T/dir.gif"
mkfifo "$T/fifo.gif"
expect 2 "FIFO" "$LH" animate --out "$T/fifo.gif"
ln -s "$T/nowhere/x.gif" "$T/dangling.gif"
expect 2 "" "$LH" animate --out "$T/dangling.gif"
expect 2 "" "$LH" animate --out "$T/nodir/x.gif"

# a renderer that fails, or is not there: exit 1, an existing file untouched, no temporary left
echo keep >"$T/keep.gif"
LIGHTHILL_PYTHON=false expect 1 "renderer" "$LH" animate --out "$T/keep.gif" --duration 1 --quiet
LIGHTHILL_PYTHON="$T/no-such-python" expect 1 "renderer\|cannot run" "$LH" animate --out "$T/keep.gif" --duration 1 --quiet
LIGHTHILL_PYTHON=true expect 1 "wrote nothing\|before reading the whole recording" "$LH" animate --out "$T/keep.gif" --duration 1 --quiet
[ "$(cat "$T/keep.gif")" = keep ] && ok || bad "a failed renderer clobbered keep.gif"
ls "$T" | grep -q tmp && bad "a failed renderer left a temporary file: $(ls "$T")" || ok

probe() { # probe FILE: "frames width height"
  "$FFPROBE" -v error -count_frames -select_streams v:0 \
    -show_entries stream=nb_read_frames,width,height -of default=nw=1 "$1" |
    awk -F= '{v[$1]=$2} END {print v["nb_read_frames"], v["width"], v["height"]}'
}
if [ "${LH_ANIMATE_GIF:-0}" != 1 ]; then
  missing "matplotlib or Pillow" "the GIF"
elif [ -z "$FFPROBE" ]; then
  missing ffprobe "the GIF's frames"
else
  # 2 s at 8 frames/s: 17 frames, with the thrust arrows, through a symlink to an existing file
  echo old >"$T/target.gif"
  ln -s "$T/target.gif" "$T/link.gif"
  expect 0 "" "$LH" animate --out "$T/link.gif" --duration 2 --fps 8 --size 200x120 --thrust --quiet
  got=$(probe "$T/target.gif")
  [ "$got" = "17 200 120" ] && ok || bad "the GIF has frames/width/height '$got', want '17 200 120'"
  [ -L "$T/link.gif" ] && ok || bad "the symlink was replaced"
  # SIGTERM to the CLI while the renderer works: no output, no temporary file, no renderer left
  "$LH" animate --out "$T/killed.gif" --duration 30 --fps 25 --size 320x180 --quiet 2>/dev/null &
  pid=$!
  sleep 2
  kill -TERM "$pid"
  wait "$pid"
  sleep 1
  [ ! -e "$T/killed.gif" ] && ok || bad "a killed animate left killed.gif"
  ls "$T" | grep -q "killed.gif.tmp" && bad "a killed animate left $(ls "$T" | grep tmp)" || ok
  ps -eo args | grep -q "[l]ighthill.animate --out $T/killed" && bad "the renderer outlived a killed animate" || ok
  # slow motion: 1 s swum, 2 s of video at 5 frames/s: 11 frames
  expect 0 "" "$LH" animate --out "$T/slow.GIF" --duration 1 --length 2 --fps 5 --size 96x64 --quiet
  got=$(probe "$T/slow.GIF")
  [ "$got" = "11 96 64" ] && ok || bad "the slow GIF has '$got', want '11 96 64'"
  # a 3-D model: the top view above, the side view below, and the frames as asked
  EEL3D="$(dirname "$0")/../models/eel3d.json"
  expect 0 "" "$LH" animate --model "$EEL3D" --pitch-offset -1 --out "$T/eel3d.gif" --duration 3 \
    --fps 4 --size 160x120 --quiet
  got=$(probe "$T/eel3d.gif")
  [ "$got" = "13 160 120" ] && ok || bad "the 3-D GIF has '$got', want '13 160 120'"
  if [ -n "${LH_PYTHON:-}" ]; then
    "$LH_PYTHON" - "$T/eel3d.gif" <<'PY' && ok || bad "the 3-D GIF's side view does not change"
import sys
from PIL import Image, ImageChops
im = Image.open(sys.argv[1])
im.seek(0); a = im.convert("RGB")
im.seek(im.n_frames - 1); b = im.convert("RGB")
w, h = a.size
side = (0, int(0.65 * h), w, h)  # the lower part: the side view
assert ImageChops.difference(a.crop(side), b.crop(side)).getbbox() is not None
PY
  fi
  # the frames differ (the body moves)
  if [ -n "${LH_PYTHON:-}" ]; then
    "$LH_PYTHON" - "$T/target.gif" <<'PY' && ok || bad "the GIF's first and last frames are the same"
import sys
from PIL import Image, ImageChops
im = Image.open(sys.argv[1])
im.seek(0); a = im.convert("RGB")
im.seek(im.n_frames - 1); b = im.convert("RGB")
assert ImageChops.difference(a, b).getbbox() is not None
PY
  fi
fi
if [ "${LH_ANIMATE_GIF:-0}" = 1 ]; then
  # no ffmpeg on PATH: the renderer says so, exit 1, nothing written
  # (the harness's own tools stay reachable)
  mkdir "$T/emptybin"
  for c in timeout grep head; do ln -s "$(command -v $c)" "$T/emptybin/$c"; done
  PATH="$T/emptybin" expect 1 "ffmpeg\|cannot run" "$LH" animate --out "$T/noff.mp4" --duration 0.5 --fps 4 --size 64x48 --quiet
  [ ! -e "$T/noff.mp4" ] && ok || bad "an MP4 without ffmpeg was written"
fi
if [ "${LH_ANIMATE_MP4:-0}" != 1 ]; then
  missing "matplotlib or ffmpeg" "the MP4"
elif [ -z "$FFPROBE" ]; then
  missing ffprobe "the MP4's frames"
else
  expect 0 "" "$LH" animate --out "$T/swim.mp4" --duration 1.5 --fps 10 --size 160x96 --quiet
  got=$(probe "$T/swim.mp4")
  [ "$got" = "16 160 96" ] && ok || bad "the MP4 has frames/width/height '$got', want '16 160 96'"
  "$FFPROBE" -v error -select_streams v:0 -show_entries stream=codec_name -of csv=p=0 "$T/swim.mp4" | grep -q h264 && ok || bad "the MP4 is not H.264"
fi
ls "$T" | grep -q tmp && bad "a temporary file was left: $(ls "$T")" || ok
finish test_animate
