#!/bin/sh
# SPDX-License-Identifier: MIT
# Hostile input to the command line (the findings of the hostile-input issue): every case must
# end with exit 0/1/2 as documented, a message naming the option, file or key, and no crash,
# hang, partial or clobbered file.  usage: test_hostile.sh PATH/TO/lighthill
L=${1:?usage: test_hostile.sh PATH/TO/lighthill}
. "$(dirname "$0")/harness.sh"
notmp() { # no temporary file left in directory $1
  if ls -a "$1" | grep -q '\.tmp\.'; then bad "temporary file left in $1: $(ls -a "$1" | tr '\n' ' ')"; else ok; fi
}
Z14='[0,0,0,0,0,0,0,0,0,0,0,0,0,0]'
STATE="{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [-0.5, 0.05, 0, 0, 0, 0], \"tau\": $Z14}"
SMALL="--freq 0.6,1.0 --amp 25,35 --waves 0.5 --duration 3 --threads 1 --quiet"

# ---- 1. resuming a sweep CSV with rows that are not sweep rows ----
"$L" sweep $SMALL --out "$T/ref.csv" 2>/dev/null
check "reference sweep: 4 rows" test "$(wc -l <"$T/ref.csv")" -eq 5
resume_bad() { # resume_bad DESCRIPTION LINE2: the resumed file's line 2 replaced by LINE2
  cp "$T/ref.csv.json" "$T/r.csv.json"
  { head -1 "$T/ref.csv"; printf '%b\n' "$2"; tail -n +3 "$T/ref.csv"; } >"$T/r.csv"
  cp "$T/r.csv" "$T/r.before"
  expect 2 "r.csv' line 2 is not a row" "$L" sweep $SMALL --out "$T/r.csv"
  cmp -s "$T/r.csv" "$T/r.before" && ok || bad "$1: the refused file was changed"
}
row=$(sed -n 2p "$T/ref.csv")
resume_bad "NUL byte" "$(echo "$row" | cut -c1-20)\\0000$(echo "$row" | cut -c21-)"
resume_bad "words" "0.6,25,0.5,0,hello,world,x,y,z,w,v,u,a,b,c,d,e,f,g,h,i,ok"
resume_bad "12 fields" "$(echo "$row" | cut -d, -f1-12)"
resume_bad "14 fields" "$row,ok"
resume_bad "torque_limited 2" "$(echo "$row" | cut -d, -f1-10),2,$(echo "$row" | cut -d, -f12-)"
resume_bad "unknown status" "$(echo "$row" | cut -d, -f1-21),kept"
resume_bad "control byte" "$(echo "$row" | cut -d, -f1-21),o\\001k"
resume_bad "21 fields" "$(echo "$row" | cut -d, -f1-20),ok"
resume_bad "a word for a power" "$(echo "$row" | cut -d, -f1-12),watts,$(echo "$row" | cut -d, -f14-)"
resume_bad "an ok row without its motor power" "$(echo "$row" | cut -d, -f1-12),,$(echo "$row" | cut -d, -f14-)"
resume_bad "CR" "$row\\r"
resume_bad "gait not in the grid" "0.7,25,0.5,0,$(echo "$row" | cut -d, -f5-)"
grep -q "status is not ok" "$T/err" || grep -q "grid" "$T/err" && ok || bad "the message says why"
resume_bad "inf for a speed" "$(echo "$row" | cut -d, -f1-4),inf,$(echo "$row" | cut -d, -f6-)"
resume_bad "-inf for a thrust" "$(echo "$row" | cut -d, -f1-5),-inf,$(echo "$row" | cut -d, -f7-)"
resume_bad "1e999 (overflows) for a power" "$(echo "$row" | cut -d, -f1-12),1e999,$(echo "$row" | cut -d, -f14-)"
resume_bad "-1e999 for an efficiency" "$(echo "$row" | cut -d, -f1-19),-1e999,$(echo "$row" | cut -d, -f21-)"
resume_bad "nan for a torque" "$(echo "$row" | cut -d, -f1-9),nan,$(echo "$row" | cut -d, -f11-)"
grep -q "efficiency is neither empty nor a finite number" "$T/err" || grep -q "max_motor_torque_nm is neither empty nor a finite number" "$T/err" && ok || bad "a non-finite number: the message names the column"
# radius_m alone may be inf (a straight path, docs/reproduction.md): such a row is kept
TURN="--freq 0.6 --amp 25 --waves 0.5 --turn 0.2 --duration 3 --threads 1 --quiet"
"$L" sweep $TURN --out "$T/tr.csv" 2>/dev/null
sed -i '2s/^\(\([^,]*,\)\{11\}\)[^,]*,/\1inf,/' "$T/tr.csv"
check "a turning row with radius inf" test "$(sed -n 2p "$T/tr.csv" | cut -d, -f12)" = inf
expect 0 "" "$L" sweep $TURN --out "$T/tr.csv"
check "... is kept on resume" test "$(sed -n 2p "$T/tr.csv" | cut -d, -f12)" = inf
sed -i '2s/^\(\([^,]*,\)\{11\}\)[^,]*,/\1-inf,/' "$T/tr.csv"
expect 2 "radius_m is neither empty nor a finite number (or inf: a straight path)" "$L" sweep $TURN --out "$T/tr.csv"

# ---- 2. two sweeps started at once on the same --out: exactly one runs, the files agree ----
# (runs long enough, about half a second, that the two always overlap)
RACE="--freq 0.6,1.0 --amp 25,35 --waves 0.5 --duration 40 --threads 1 --quiet"
"$L" sweep $RACE --out "$T/raceref.csv" 2>/dev/null
i=0
while [ $i -lt 8 ]; do
  rm -f "$T/race.csv" "$T/race.csv.json"
  "$L" sweep $RACE --out "$T/race.csv" >/dev/null 2>"$T/e1" &
  p1=$!
  "$L" sweep $RACE --out "$T/race.csv" >/dev/null 2>"$T/e2" &
  p2=$!
  wait $p1
  r1=$?
  wait $p2
  r2=$?
  if [ "$((r1 + r2))" -ne 1 ] || ! grep -q "locked" "$T/e1" "$T/e2"; then
    bad "race $i: exit statuses $r1 and $r2 ($(cat "$T/e1" "$T/e2"))"
  elif ! cmp -s "$T/race.csv" "$T/raceref.csv" || ! cmp -s "$T/race.csv.json" "$T/raceref.csv.json"; then
    bad "race $i: the files differ from an undisturbed run"
  else
    ok
  fi
  i=$((i + 1))
done
check "the lock file is left beside the CSV" test -f "$T/race.csv.lock"
check "a finished sweep can be rerun (lock released)" "$L" sweep $RACE --out "$T/race.csv"
# a sweep holding the lock: a second is refused with exit 1 and a message
"$L" sweep --freq 0.6 --amp 25 --waves 0.5 --duration 2000 --stop-distance 0 --threads 1 --quiet --out "$T/long.csv" &
plong=$!
sleep 0.5
expect 1 "locked" "$L" sweep --freq 0.6 --amp 25 --waves 0.5 --duration 2000 --stop-distance 0 --threads 1 --quiet --out "$T/long.csv"
kill -TERM $plong 2>/dev/null
wait $plong 2>/dev/null
notmp "$T"

# ---- 3. --out naming a device, FIFO, symlink or directory ----
# (a device node of the test's own, never the machine's /dev/null: a regression that renamed
# over the target would replace the device it was given)
if mknod "$T/null" c 1 3 2>/dev/null; then
  for c in "swim --duration 0.1" "sweep $SMALL" "midlines" "transient"; do
    expect 2 "is a character device" "$L" $c --out "$T/null"
  done
  check "the device is still a character device" test -c "$T/null"
else
  echo "test_hostile: not root: the character-device case is left out"
fi
mkfifo "$T/fifo"
expect 2 "is a FIFO" "$L" swim --duration 0.1 --out "$T/fifo"
check "the FIFO is still a FIFO" test -p "$T/fifo"
expect 2 "is a directory" "$L" swim --duration 0.1 --out "$T"
expect 2 "is a directory" "$L" sweep $SMALL --out "$T"
mkdir "$T/real"
echo old >"$T/real/target.csv"
ln -s real/target.csv "$T/link.csv"
expect 0 "" "$L" swim --duration 0.1 --quiet --out "$T/link.csv"
check "a symlink --out is followed: the link stays" test -L "$T/link.csv"
check "... and its target gets the CSV" grep -q "^t,x,y" "$T/real/target.csv"
notmp "$T/real"
ln -s nowhere/x.csv "$T/dangling.csv"
expect 2 "does not exist" "$L" swim --duration 0.1 --out "$T/dangling.csv"
ln -s /dev/null "$T/devlink.csv" # (a regression could only replace the link in $T)
expect 2 "character device" "$L" swim --duration 0.1 --out "$T/devlink.csv"

# ---- 4. a model name with a quote and a backslash: every JSON output stays JSON ----
"$L" model show | sed 's/"name": "amphibot3"/"name": "a\\"b\\\\c"/' >"$T/q.json"
check "the quoted name loads" sh -c "'$L' model check '$T/q.json' >/dev/null"
"$L" swim --model "$T/q.json" --duration 1.2 --json >"$T/q.out" 2>/dev/null
check "swim --json with a quoted name is JSON" python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['model'] == 'a\"b\\\\c'" "$T/q.out"
"$L" bench --model "$T/q.json" --duration 0.05 --repeat 1 --json >"$T/q.out" 2>/dev/null
check "bench --json with a quoted name is JSON" python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['model'] == 'a\"b\\\\c'" "$T/q.out"
"$L" sweep --model "$T/q.json" $SMALL --out "$T/q.csv" 2>/dev/null
check "sweep metadata with a quoted name is JSON" python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['model'] == 'a\"b\\\\c'" "$T/q.csv.json"
check "... and the sweep resumes against it" "$L" sweep --model "$T/q.json" $SMALL --out "$T/q.csv"
"$L" swim --duration 1.5 --json >"$T/s.out"
check "swim --json numbers round-trip (%.17g)" python3 -c "
import json, sys, re
t = open(sys.argv[1]).read(); o = json.loads(t)
for m in re.finditer(r'\"(speed|x|y|yaw)\": ([^,}]*)', t):
    assert repr(float(m.group(2))) == repr(o[m.group(1)]), m.group(0)
" "$T/s.out"

# ---- 5. two outputs naming the same file ----
expect 2 "name the same file" "$L" transient --out "$T/same.csv" --speeds "$T/same.csv"
check "... nothing written" test ! -e "$T/same.csv"
mkdir -p "$T/d"
expect 2 "name the same file" "$L" transient --out "$T/d/../same.csv" --speeds "$T/same.csv"
echo x >"$T/h1.csv"
ln "$T/h1.csv" "$T/h2.csv"
expect 2 "name the same file" "$L" transient --out "$T/h1.csv" --speeds "$T/h2.csv"

# ---- 6. results lost on a full device or a closed stdout: exit 1 ----
echo "$STATE" >"$T/state.json"
expect 1 "stdout" sh -c "'$L' swim --duration 0.1 --json >/dev/full"
expect 1 "stdout" sh -c "'$L' swim --duration 0.1 >/dev/full"
expect 1 "stdout" sh -c "'$L' accel <'$T/state.json' >/dev/full"
expect 1 "stdout" sh -c "'$L' bench --duration 0.05 --repeat 1 --json >/dev/full"
expect 1 "stdout" sh -c "'$L' model show >/dev/full"
check "model show >/dev/full: one error line" test "$(wc -l <"$T/err")" -eq 1
"$L" model show >"$T/m.json"
expect 1 "stdout: No space left on device" sh -c "'$L' model check '$T/m.json' >/dev/full"
check "model check >/dev/full: one error line ($(cat "$T/err"))" test "$(wc -l <"$T/err")" -eq 1
expect 2 "stdin is a directory" sh -c "'$L' accel <'$T'"
for c in swim midlines thrust; do # a CSV on stdout: one line saying so, and why
  expect 1 "error writing the output to stdout: No space left on device" sh -c "'$L' $c --out - >/dev/full"
  check "$c --out - >/dev/full: one error line ($(cat "$T/err"))" test "$(wc -l <"$T/err")" -eq 1
done
expect 1 "stdout" sh -c "'$L' swim --duration 0.1 --json >&-"
expect 1 "stdout" sh -c "'$L' thrust --out '$T/th.csv' >/dev/full"
expect 0 "" sh -c "'$L' swim --duration 0.1 --json >/dev/null"

# ---- 7. snapshots finer than the step ----
expect 2 "\-\-per-period.*\-\-dt" "$L" transient --per-period 100000 --out "$T/t.csv"
expect 2 "\-\-snapshots.*\-\-dt" "$L" midlines --snapshots 100000 --out "$T/t.csv"
expect 2 "\-\-snapshots.*\-\-dt" "$L" midlines --snapshots 2001 --out "$T/t.csv"
expect 0 "" "$L" midlines --snapshots 2000 --out "$T/t.csv"

# ---- 9. sweep grid sizes ----
expect 2 "more than 10000 values" "$L" sweep --freq 1:65536:1 --amp 0:65535:1 --waves 0:65535:1 --turn 0:65535:1 --out "$T/g.csv"
expect 2 "too many (at most 10000000)" "$L" sweep --freq 0.1:0.5:0.01 --amp 1:90:1 --waves 0:10:0.1 --turn 0:1:0.01 --out "$T/g.csv"
check "no file left by a refused grid" test ! -e "$T/g.csv"

# ---- 10. accel: overflow, duplicate keys, trailing text, NUL bytes, the 64 MiB limit ----
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0, 0, 0, 0, 0, 0], \"tau\": [1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308,1e308]}" >"$T/of.json"
expect 1 "not finite" sh -c "'$L' accel <'$T/of.json'"
echo "{\"r\": $Z14, \"rdot\": $Z14, \"eta0\": [1e300, 0, 0, 0, 0, 1e300], \"tau\": $Z14}" >"$T/of2.json"
expect 1 "not finite" sh -c "'$L' accel <'$T/of2.json'"
echo "{\"r\": $Z14, \"r\": $Z14, \"rdot\": $Z14, \"eta0\": [0, 0, 0, 0, 0, 0], \"tau\": $Z14}" >"$T/dup.json"
expect 2 "r: key given twice" sh -c "'$L' accel <'$T/dup.json'"
{ echo "$STATE"; echo "garbage"; } >"$T/tr.json"
expect 2 "after the end" sh -c "'$L' accel <'$T/tr.json'"
{ echo "$STATE"; echo "{}"; } >"$T/tr2.json"
expect 2 "after the end" sh -c "'$L' accel <'$T/tr2.json'"
printf '%s\0' "$STATE" >"$T/nul.json"
expect 2 "NUL" sh -c "'$L' accel <'$T/nul.json'"
echo "$STATE" | sed 's/-0.5/05/' >"$T/num.json"
expect 2 "invalid number" sh -c "'$L' accel <'$T/num.json'"
n=$(printf '%s' "$STATE" | wc -c)
pad=$((64 * 1024 * 1024 - n))
expect 0 "" sh -c "{ printf '%s' '$STATE'; head -c $pad /dev/zero | tr '\\0' ' '; } | '$L' accel"
expect 2 "64 MiB" sh -c "{ printf '%s' '$STATE'; head -c $((pad + 1)) /dev/zero | tr '\\0' ' '; } | '$L' accel"

# ---- 11. numbers: subnormal, absurdly large ----
expect 2 "\-\-duration: '1e-320' is subnormal (too small)" "$L" swim --duration 1e-320
expect 2 "\-\-freq: '1e400' is not a finite number" "$L" swim --freq 1e400
expect 2 "\-\-duration" "$L" swim --duration 1e308
expect 2 "\-\-duration" "$L" swim --dt 1e299 --duration 1e300
expect 2 "\-\-dt" "$L" swim --dt 5 --duration 10
expect 2 "\-\-freq" "$L" swim --freq 1e6
expect 2 "\-\-amp" "$L" swim --amp 1e300
expect 2 "\-\-stop-distance" "$L" swim --stop-distance 1e300
expect 2 "\-\-amp" "$L" sweep --amp 1e300 --out "$T/a.csv"
grep -q singular "$T/err" && bad "singular reported for bad input" || ok

# ---- 12. unbounded reads: metadata or CSV that is a device, FIFO or too large ----
cp "$T/ref.csv" "$T/z.csv"
ln -s /dev/zero "$T/z.csv.json"
expect 2 "character device" "$L" sweep $SMALL --out "$T/z.csv"
cp "$T/ref.csv" "$T/f.csv"
mkfifo "$T/f.csv.json"
expect 2 "FIFO" "$L" sweep $SMALL --out "$T/f.csv"
cp "$T/ref.csv" "$T/j.csv"
{ cat "$T/ref.csv.json"; echo "x"; } >"$T/j.csv.json"
expect 2 "not valid JSON" "$L" sweep $SMALL --out "$T/j.csv"
cp "$T/ref.csv" "$T/big.csv"
cp "$T/ref.csv.json" "$T/big.csv.json"
truncate -s 65M "$T/big.csv.json"
expect 2 "64 MiB" "$L" sweep $SMALL --out "$T/big.csv"
expect 2 "rows" "$L" transient --periods 100000 --per-period 1000 --out "$T/t.csv"

# ---- 13. signals, bad paths, short runs, repeated flags, help ----
for sig in TERM INT HUP; do
  "$L" swim --duration 1000 --quiet --out "$T/sig.csv" &
  p=$!
  sleep 0.3
  kill -$sig $p
  wait $p 2>/dev/null
  check "SIG$sig: killed by the signal ($?)" test $? -ne 0
  notmp "$T"
done
sh -c "ulimit -f 16; exec '$L' swim --duration 100 --quiet --out '$T/xfsz.csv'" 2>/dev/null
check "SIGXFSZ: the run fails" test $? -ne 0
notmp "$T"
check "... and leaves no CSV" test ! -e "$T/xfsz.csv"
for c in swim midlines lateral thrust transient sweep; do
  expect 2 "\-\-out: the file name is empty" "$L" $c --out ''
done
expect 2 "does not exist" "$L" thrust --out "$T/nodir/x.csv"
expect 2 "\-\-speeds" "$L" transient --speeds ''
expect 2 "too long" "$L" swim --out "$T/$(printf '%5000s' | tr ' ' a)"
# a name of 250 bytes (legal: at most 255) works although FILE.tmp.PID would not fit: the
# temporary file's name is cut short, and removed on a signal as the others
mkdir "$T/long"
N245=$(printf '%245s' | tr ' ' n)
expect 0 "" "$L" view --duration 1 --quiet --out "$T/long/n$N245.htm"
expect 0 "" "$L" midlines --out "$T/long/m$N245.csv"
expect 0 "" "$L" swim --duration 1 --quiet --out "$T/long/s$N245.csv"
expect 0 "" "$L" sweep --freq 1 --amp 25 --waves 0.5 --duration 2 --quiet --out "$T/long/w$N245.csv"
check "four outputs of 250 bytes, the sweep's metadata of 255 ($(ls "$T/long" | awk '{ printf "%d ", length($0) }'))" \
  test "$(ls "$T/long" | awk '{ printf "%d ", length($0) }')" = "250 250 250 250 255 255 "
"$L" swim --duration 1000 --quiet --out "$T/long/k$N245.csv" &
p=$!
sleep 0.3
check "a long name's short temporary file is there while the run goes" sh -c "ls -a '$T/long' | grep -q '~1\.tmp\.'"
kill -TERM $p 2>/dev/null
wait $p 2>/dev/null
notmp "$T/long"
chmod 555 "$T/real"
if [ "$(id -u)" != 0 ]; then expect 2 "not writable" "$L" swim --out "$T/real/x.csv"; fi
chmod 755 "$T/real"
expect 0 "" "$L" swim --duration 0.5
check "no full period: said in words" grep -q "no full period" "$T/out"
grep -q "nan" "$T/out" && bad "no full period: nan printed" || ok
expect 0 "" "$L" swim --duration 0.5 --json
check "no full period: JSON null and periods 0" python3 -c "
import json, sys
o = json.load(open(sys.argv[1]))
assert o['periods'] == 0 and o['speed'] is None and o['status'] == 'short', o
" "$T/out"
expect 2 "\-\-freq is given twice" "$L" swim --freq 1 --freq 2
expect 2 "\-\-out is given twice" "$L" swim --out a.csv --out b.csv
expect 2 "\-\-freq is given twice" "$L" sweep --freq 1 --freq 2 --out "$T/x.csv"
expect 2 "\-\-cycle is given twice" "$L" thrust --cycle 1 --cycle 2 --out "$T/x.csv"
expect 2 "\-\-cpg/\-\-law is given twice" "$L" swim --cpg --law
expect 2 "\-\-model is given twice" "$L" accel --model a --model b
"$L" thrust --help >"$T/h"
check "thrust --help: --quiet before the footer" awk '/--quiet/ { q = NR } /^The run lasts/ { f = NR } END { exit !(q && f && q < f) }' "$T/h"

finish test_hostile
