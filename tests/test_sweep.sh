#!/bin/sh
# SPDX-License-Identifier: MIT
# Tests of lighthill sweep, midlines, lateral, thrust and transient (paper section 5).
# usage: test_sweep.sh PATH/TO/lighthill
# Prints "N passed, N failed"; exits 1 on a failure.
L=${1:?usage: test_sweep.sh PATH/TO/lighthill}
. "$(dirname "$0")/harness.sh"
# a field of a swim --json object, as printed (the shortest text of the double)
jfield() { sed -n "s/.*\"$1\": \([^,}]*\).*/\1/p"; }
# numeq A B: the comma lists A and B hold the same doubles, exactly (the CSV prints %.17g, the
# JSON the shortest text that reads back the same; empty fields must match empty fields)
numeq() {
  python3 -c 'import sys
a, b = (x.split(",") for x in sys.argv[1:3])
f = lambda v: v if v == "" else float(v)
sys.exit(not (len(a) == len(b) and all(f(x) == f(y) for x, y in zip(a, b))))' "$1" "$2"
}
# column NAME of a CSV on stdin
col() { awk -F, -v n="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == n) c = i; next } { print $c }'; }

HEADER='freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,power_motor_w,power_motor_positive_w,power_drag_w,power_caudal_w,power_spring_w,cost_of_transport,energy_per_m_j,efficiency,saturated_fraction,status'
# key NAME of swim --json's object OBJ (thrust, power) on stdin
jsub() { sed -n "s/.*\"$1\": {\([^}]*\)}.*/\1/p" | jfield "$2"; }
SMALL="--freq 0.6,1.0 --amp 25,35 --waves 0.5,1 --duration 5 --quiet"

# ---- usage errors: exit 2 and a message naming the problem ----
usage_err() { # usage_err PATTERN ARGS...: exit 2, PATTERN in stderr
  p=$1
  shift
  "$L" sweep "$@" >"$T/o" 2>"$T/e"
  rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$p" "$T/e"; then ok; else bad "sweep $*: rc $rc, stderr: $(cat "$T/e")"; fi
}
usage_err "--out FILE.csv is required"
usage_err "start <= stop" --freq 1.0:0.4:0.2 --out "$T/x.csv"
usage_err "not a finite number" --amp 25,abc --out "$T/x.csv"
usage_err "empty item" --waves 0.5,,1 --out "$T/x.csv"
usage_err "appears twice" --waves 0.5,0.5 --out "$T/x.csv"
usage_err "out of range" --threads 0 --out "$T/x.csv"
usage_err "not a preset" --preset sideways --out "$T/x.csv"
usage_err "not a metric" --speed-metric body --out "$T/x.csv"
usage_err "must be > 0" --freq 0,1 --out "$T/x.csv"
usage_err "unknown option" --bogus --out "$T/x.csv"
check "no file left by a refused sweep" test ! -e "$T/x.csv"
check "sweep --help" sh -c "'$L' sweep --help | grep -q 'start:stop:step'"

# ---- ranges: inclusive, robust to rounding; lists in the order given ----
"$L" sweep --freq 0.4:1.0:0.2 --amp 25 --waves 0.5 --turn 0.1:0.4:0.1 --duration 1 --quiet --out "$T/r.csv"
check "range values exact" test "$(cut -d, -f1,4 "$T/r.csv" | tail -n +2 | tr '\n' ' ')" = \
  "0.4,0.1 0.4,0.2 0.4,0.3 0.4,0.4 0.6,0.1 0.6,0.2 0.6,0.3 0.6,0.4 0.8,0.1 0.8,0.2 0.8,0.3 0.8,0.4 1,0.1 1,0.2 1,0.3 1,0.4 "
check "header exactly" test "$(head -1 "$T/r.csv")" = "$HEADER"
check "metadata beside the CSV" grep -q '"integrator": "RK4"' "$T/r.csv.json"
check "metadata grid" grep -q '"freq_hz": \[0.4, 0.6, 0.8, 1\]' "$T/r.csv.json"
check "metadata version" grep -q "\"lighthill_version\": \"$("$L" --version | cut -d' ' -f2)\"" "$T/r.csv.json"
check "a 1 s run at 0.4 Hz has no full period: status short" \
  sh -c "grep '^0.4,' '$T/r.csv' | grep -q ',,,,,,,,,short$'"
# a step longer than the span gives the start alone (never the stop in its place)
grid1() { # grid1 FREQ-RANGE: the freq_hz values of a one-gait-per-freq sweep
  rm -f "$T/r1.csv" "$T/r1.csv.json"
  "$L" sweep --freq "$1" --amp 25 --waves 0.5 --duration 0.1 --dt 0.001 --quiet --out "$T/r1.csv" &&
    cut -d, -f1 "$T/r1.csv" | tail -n +2 | tr '\n' ' '
}
check "--freq 1:2:1e308 is 1 Hz alone" test "$(grid1 1:2:1e308)" = "1 "
check "--freq 1:2:1.5 is 1 Hz alone" test "$(grid1 1:2:1.5)" = "1 "
check "--freq 1:2:0.7 is 1 and 1.7 Hz" test "$(grid1 1:2:0.7)" = "1 1.7 "
check "--freq 2:2:1 is 2 Hz" test "$(grid1 2:2:1)" = "2 "
check "--freq 1:2:1 is 1 and 2 Hz" test "$(grid1 1:2:1)" = "1 2 "
usage_err "the step 1e-16 is lost in the values' 15 significant digits" --freq 1:1.000000000000001:1e-16 --out "$T/x.csv"
# the base gait (the model's, 1 Hz) is not run: a --dt too long for it but not for the grid's
# gaits is taken (DP54: no stiffness limit); too long for a gait of the grid, refused naming it
"$L" sweep --integrator dp54 --freq 0.1 --amp 25 --waves 0.5 --dt 0.06 --duration 11 --quiet --out "$T/b1.csv" 2>"$T/e"
check "sweep of 0.1 Hz at dt 0.06 s: not refused for the model's 1 Hz ($(cat "$T/e"))" test "$(tail -n +2 "$T/b1.csv" | cut -d, -f1)" = 0.1
usage_err "gait nu = 1 Hz, A = 25 deg, k = 0.5, alpha = 0: gait freq: the period" --integrator dp54 --freq 0.1,1 --amp 25 --waves 0.5 --dt 0.06 --out "$T/x.csv"
usage_err "^lighthill sweep: \-\-dt: 0.01 s does not resolve the fastest mode" --freq 0.1 --dt 0.01 --out "$T/x.csv"

# ---- a sweep cell is exactly the single swim run with the same parameters ----
"$L" sweep $SMALL --threads 2 --out "$T/a.csv"
check "small sweep: 8 rows" test "$(wc -l <"$T/a.csv")" -eq 9
row=$(grep '^1,35,1,0,' "$T/a.csv")
"$L" swim --freq 1.0 --amp 35 --waves 1 --duration 5 --stop-distance 5 --json >"$T/s.json"
want="$(jfield speed <"$T/s.json"),$(jsub thrust reactive <"$T/s.json"),$(jsub thrust caudal <"$T/s.json"),$(jsub thrust lateral <"$T/s.json"),$(jsub thrust axial <"$T/s.json"),$(jfield max_motor_torque <"$T/s.json")"
got=$(echo "$row" | cut -d, -f5-10)
check "sweep cell = swim --json ($got vs $want)" numeq "$got" "$want"
want="$(jsub power motor <"$T/s.json"),$(jsub power motor_positive <"$T/s.json"),$(jsub power drag <"$T/s.json"),$(jsub power caudal <"$T/s.json"),$(jsub power spring <"$T/s.json"),$(jfield cost_of_transport <"$T/s.json"),$(jfield energy_per_m_j <"$T/s.json"),$(jfield efficiency <"$T/s.json"),$(jfield saturated_fraction <"$T/s.json")"
got=$(echo "$row" | cut -d, -f13-21)
check "sweep cell energy columns = swim --json ($got vs $want)" numeq "$got" "$want"
check "sweep cell status ok" test "$(echo "$row" | cut -d, -f22)" = ok
lim=$(jfield torque_limited <"$T/s.json")
tl=$(echo "$row" | cut -d, -f11)
check "torque_limited = swim's ($tl, $lim)" test "$tl" = "$([ "$lim" = true ] && echo 1 || echo 0)"
check "radius empty for turn = 0" test -z "$(echo "$row" | cut -d, -f12)"

# ---- --saturate: the torque never passes the servo's limit, the file says how long it was cut ----
"$L" sweep $SMALL --saturate --out "$T/sat.csv"
check "saturated sweep: peak torque <= 0.57 N m in every ok row" awk -F, 'NR > 1 && $22 == "ok" && $10 > 0.57 { bad = 1 } END { exit bad }' "$T/sat.csv"
check "saturated sweep: some gait saturated part of its last period" awk -F, 'NR > 1 && $21 > 0 && $21 <= 1 { ok = 1 } END { exit !ok }' "$T/sat.csv"
check "saturated sweep: the metadata's model says so" grep -q '"saturate": true' "$T/sat.csv.json"
check "unsaturated sweep: saturated_fraction 0" awk -F, 'NR > 1 && $22 == "ok" && $21 != 0 { bad = 1 } END { exit bad }' "$T/a.csv"
"$L" sweep $SMALL --saturate --out "$T/a.csv" 2>"$T/e"
check "resuming an unsaturated file with --saturate: exit 2" test $? -eq 2
check "... the metadata differs" grep -q "does not match" "$T/e"
"$L" swim --saturate --model "$(dirname "$0")/bad_models/saturate_no_limit.json" 2>"$T/e" >"$T/o"
check "a model with saturate and no torque limit: exit 2" test $? -eq 2

# ---- --servo ideal: the scalar path, a cell = swim --servo ideal; recorded in the metadata ----
"$L" sweep --freq 1 --amp 25,35 --waves 0.5 --duration 3 --quiet --servo ideal --out "$T/ideal.csv"
"$L" swim --freq 1 --amp 35 --waves 0.5 --duration 3 --stop-distance 5 --servo ideal --json >"$T/si.json"
got=$(grep '^1,35,0.5,0,' "$T/ideal.csv" | cut -d, -f5,10,13)
want="$(jfield speed <"$T/si.json"),$(jfield max_motor_torque <"$T/si.json"),$(jsub power motor <"$T/si.json")"
check "ideal-servo sweep cell = swim --servo ideal ($got vs $want)" numeq "$got" "$want"
check "ideal servo: the metadata says so" grep -q '"servo": "ideal"' "$T/ideal.csv.json"
check "PD servo: no servo key in the metadata" sh -c "! grep -q '\"servo\"' '$T/a.csv.json'"
"$L" lateral --servo ideal --out "$T/lat_ideal.csv" 2>"$T/e"
check "lateral --servo ideal: exit 2" test $? -eq 2
check "... saying which commands take it" grep -q "swim, sweep" "$T/e"
"$L" swim --servo ideal --saturate 2>"$T/e" >"$T/o"
check "--servo ideal --saturate: exit 2" sh -c "test $? -eq 2 && grep -q 'no limit' '$T/e'"
"$L" swim --servo pid 2>"$T/e" >"$T/o"
check "--servo pid: exit 2 naming the choices" sh -c "test $? -eq 2 && grep -q 'pd, ideal' '$T/e'"

# ---- identical results whatever the thread count ----
"$L" sweep $SMALL --threads 1 --out "$T/b.csv"
check "--threads 1 and --threads 2 give identical files" cmp -s "$T/a.csv" "$T/b.csv"
check "... and identical metadata" cmp -s "$T/a.csv.json" "$T/b.csv.json"

# ---- resume: a truncated file with a partial last line ----
cp "$T/a.csv.json" "$T/c.csv.json"
{ head -4 "$T/a.csv"; sed -n 5p "$T/a.csv" | head -c 25; } >"$T/c.csv"
# tamper with a kept row (a valid row, another speed): resuming must keep it (not rerun it),
# rerunning only the rest
orig2=$(sed -n 2p "$T/c.csv")
sed -i '2s/^\([^,]*,[^,]*,[^,]*,[^,]*\),[^,]*,/\1,0.125,/' "$T/c.csv"
"$L" sweep $SMALL --threads 2 --out "$T/c.csv" 2>"$T/e" >/dev/null
check "resume reports the dropped partial line" grep -q "dropped a partial last row" "$T/e"
check "resume keeps the rows already there" test "$(sed -n 2p "$T/c.csv" | cut -d, -f5)" = 0.125
sed -i "2s/.*/$orig2/" "$T/c.csv"
check "resumed file = uninterrupted file" cmp -s "$T/a.csv" "$T/c.csv"
# a file of the 13-column format (before the energy columns) is refused by name, untouched
cp "$T/a.csv.json" "$T/old.csv.json"
{ echo 'freq_hz,amp_deg,waves,turn,speed_mps,thrust_reactive_n,thrust_caudal_n,thrust_lateral_n,thrust_axial_n,max_motor_torque_nm,torque_limited,radius_m,status'
  sed -n 2p "$T/a.csv" | cut -d, -f1-12,22; } >"$T/old.csv"
cp "$T/old.csv" "$T/old.before"
"$L" sweep $SMALL --out "$T/old.csv" 2>"$T/e" >/dev/null
check "an old 13-column file: exit 2" test $? -eq 2
check "... saying it lacks the energy columns" grep -q "older lighthill, without the energy columns" "$T/e"
check "... and left untouched" cmp -s "$T/old.csv" "$T/old.before"
out=$("$L" sweep $SMALL --out "$T/c.csv" 2>&1 | tr '\n' ' ')
check "a complete file: nothing rerun" cmp -s "$T/a.csv" "$T/c.csv"

# ---- resume refuses a different setup, and leaves the files alone ----
cp "$T/a.csv" "$T/keep.csv"
"$L" sweep $SMALL --dt 0.001 --out "$T/c.csv" 2>"$T/e"
rc=$?
check "mismatched metadata: exit 2 ($rc)" test $rc -eq 2
check "mismatched metadata: message names the key" grep -q '"dt_s" is 0.0005 there, 0.001' "$T/e"
check "mismatched metadata: file untouched" cmp -s "$T/keep.csv" "$T/c.csv"
"$L" sweep $SMALL --no-caudal --out "$T/c.csv" 2>"$T/e"
check "hydro switch is part of the metadata" grep -q '"hydro"' "$T/e"
rm "$T/c.csv.json"
"$L" sweep $SMALL --out "$T/c.csv" 2>"$T/e"
check "no metadata: refused" grep -q "metadata.*does not" "$T/e"
printf 'speed,x\n1,2\n' >"$T/n.csv"
cp "$T/a.csv.json" "$T/n.csv.json"
"$L" sweep $SMALL --out "$T/n.csv" 2>"$T/e"
check "not a sweep CSV: refused" grep -q "not a lighthill sweep CSV" "$T/e"

# ---- kill -9 mid-run, then resume: the same file ----
"$L" sweep --quiet --threads 2 --out "$T/full.csv" &
pid=$!
# kill it once it has written a row (polling, not a fixed delay: a loaded or sanitizer build is
# slower; the whole grid takes about 2 s on 2 idle cores)
k=0
while [ $k -lt 1200 ]; do
  [ -f "$T/full.csv" ] && [ "$(wc -l <"$T/full.csv")" -ge 2 ] && break
  sleep 0.05
  k=$((k + 1))
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
n=$(($(wc -l <"$T/full.csv") - 1))
check "killed sweep kept finished rows ($n)" test "$n" -ge 1
check "killed sweep: every line complete" sh -c "tail -n +2 '$T/full.csv' | awk -F, 'NF != 22 { exit 1 }'"
"$L" sweep --threads 2 --out "$T/full.csv" >"$T/o" 2>&1
check "resumed after kill -9 ($(cat "$T/o"))" grep -q "already in the file" "$T/o"

# ---- the full forward grid of 5.3.1: what the model gives and the paper claims ----
"$L" sweep --threads 1 --quiet --out "$T/full1.csv"
check "killed+resumed full grid = uninterrupted (1 thread)" cmp -s "$T/full.csv" "$T/full1.csv"
check "100 gaits" test "$(tail -n +2 "$T/full.csv" | grep -c ',ok$')" -eq 100
# fastest cell of every frequency at A = 25 deg, k = 0.5 (paper 5.3.1)
fastest=$(awk -F, 'NR > 1 { if (!($1 in best) || $5 > best[$1]) { best[$1] = $5; at[$1] = $2 "/" $3 } }
  END { for (f in at) print f ":" at[f] }' "$T/full.csv" | sort | tr '\n' ' ')
check "fastest at A = 25, k = 0.5 for every nu ($fastest)" test "$fastest" = "0.4:25/0.5 0.6:25/0.5 0.8:25/0.5 1:25/0.5 "
# speed rises with nu for k = 0.5 and 0.75 at every amplitude (paper, after Tytell)
rise=$(awk -F, 'NR > 1 && ($3 == 0.5 || $3 == 0.75) { k = $2 "/" $3; if ((k in last) && $5 <= last[k]) bad = bad " " k "@" $1; last[k] = $5 }
  END { print bad }' "$T/full.csv")
check "speed rises with nu for k <= 0.75 (falls at:$rise)" test -z "$rise"
# speeds of the order of the paper's 0.07-0.55 m/s (lighthill: 0.11-0.67, docs/reproduction.md)
range=$(col speed_mps <"$T/full.csv" | sort -g | sed -n '1p;$p' | tr '\n' ' ')
check "speed range $range within 0.05..0.8 m/s" awk -v r="$range" 'BEGIN { split(r, a, " "); exit !(a[1] > 0.05 && a[2] < 0.8) }'
# the period-mean thrusts: reactive body ~ 0 and caudal > 0 everywhere; where the swimming is
# steady by the end (k = 0.5) the four sum to ~0 (thrust = drag); elsewhere the residual is the
# robot still accelerating (docs/reproduction.md)
thr=$(awk -F, 'NR > 1 { r = $6 / $7; if (r < 0) r = -r; if (r > mr) mr = r; if ($7 <= 0) neg++
    if ($3 == 0.5) { s = ($6 + $7 + $8 + $9) / $9; if (s < 0) s = -s; if (s > ms) ms = s } }
  END { printf "%.4f %.4f %d", mr, ms, neg }' "$T/full.csv")
check "|reactive| < 5% of caudal, caudal > 0, k = 0.5: |sum| < 1% of axial drag ($thr)" \
  awk -v t="$thr" 'BEGIN { split(t, a, " "); exit !(a[1] < 0.05 && a[2] < 0.01 && a[3] == 0) }'
# torque-limited cells are large amplitude, long waves (paper: A > 40 deg, k < 0.75)
tl=$(awk -F, 'NR > 1 && $11 == 1 { print $3 }' "$T/full.csv" | sort -u | tr '\n' ' ')
check "torque-limited cells only at k <= 0.75 (k of limited cells: $tl)" \
  awk -F, 'NR > 1 && $11 == 1 && $3 > 0.75 { exit 1 }' "$T/full.csv"

# ---- turning preset (Table 2): the radius falls as alpha grows ----
"$L" sweep --preset turning --quiet --out "$T/turn.csv"
check "turning: 16 gaits" test "$(tail -n +2 "$T/turn.csv" | grep -c ',ok$')" -eq 16
check "turning metadata: no stop distance" grep -q '"stop_distance_m": 0,' "$T/turn.csv.json"
notfall=$(awk -F, 'NR > 1 { k = $2 "/" $3; if ((k in last) && !($12 < last[k])) bad = bad " " k "@" $4; last[k] = $12 }
  END { print bad }' "$T/turn.csv")
check "radius falls with alpha for each waveform (not at:$notfall)" test -z "$notfall"
row=$(grep '^0.6,35,1,0.2,' "$T/turn.csv" | cut -d, -f5,12)
"$L" swim --freq 0.6 --amp 35 --waves 1 --turn 0.2 --json >"$T/s.json"
check "turning cell = swim --json (speed, radius)" numeq "$row" "$(jfield speed <"$T/s.json"),$(jfield radius <"$T/s.json")"
"$L" sweep --preset turning --speed-metric head --quiet --out "$T/turnh.csv"
check "head-frame metric recorded" grep -q '"speed_metric": "head"' "$T/turnh.csv.json"
check "head-frame metric changes only speed_mps" test "$(cut -d, -f1-4,6-22 "$T/turn.csv")" = "$(cut -d, -f1-4,6-22 "$T/turnh.csv")"

# ---- midlines ----
"$L" midlines --freq 0.6 --amp 30 --waves 1 --out "$T/m.csv"
check "midlines header" test "$(head -1 "$T/m.csv")" = "freq_hz,amp_deg,waves,turn,controller,snapshot,t,point,arc_m,x,y"
check "midlines: 10 snapshots x 9 vertices" test "$(wc -l <"$T/m.csv")" -eq 91
check "midlines: snapshots in [3T, 4T)" awk -F, 'NR > 1 && ($7 < 5 - 1e-3 || $7 >= 6.6667) { exit 1 }' "$T/m.csv"
check "midlines: rigid segments" awk -F, 'NR > 1 { if ($8 > 0) { d = sqrt(($10 - x) ^ 2 + ($11 - y) ^ 2) - ($9 - a); if (d > 1e-9 || d < -1e-9) exit 1 } x = $10; y = $11; a = $9 }' "$T/m.csv"
"$L" midlines --duration 3 --out "$T/m2.csv" 2>/dev/null
check "midlines --duration refused (exit 2)" test $? -eq 2
"$L" midlines 2>/dev/null
check "midlines without --out: exit 2" test $? -eq 2
"$L" midlines --snapshots 0 --out "$T/m2.csv" 2>/dev/null
check "midlines --snapshots 0: exit 2" test $? -eq 2
check "midlines: no partial output" test ! -e "$T/m2.csv"

# ---- lateral ----
"$L" lateral --freq 0.6 --amp 30 --waves 1 --out "$T/l.csv"
check "lateral: 9 vertices" test "$(wc -l <"$T/l.csv")" -eq 10
check "lateral: tail tip moves most, at 100% of the body" awk -F, 'NR > 1 { if ($11 > m) { m = $11; at = $9 } } END { exit !(at == 100) }' "$T/l.csv"
check "lateral: pct = 100 m / L_r" awk -F, 'NR > 1 { d = $11 - 100 * $10 / 0.879; if (d > 1e-9 || d < -1e-9) exit 1 }' "$T/l.csv"

# ---- thrust: the cycle means are those of swim over the same last period ----
"$L" thrust --freq 1 --amp 30 --waves 0.75 --out "$T/th.csv" --quiet
check "thrust: one row per step of the cycle (2000)" test "$(wc -l <"$T/th.csv")" -eq 2001
"$L" swim --freq 1 --amp 30 --waves 0.75 --duration 4 --json >"$T/s.json"
for c in reactive caudal lateral axial; do
  m=$(col "${c}_n" <"$T/th.csv" | awk '{ s += $1 * 0.0005 } END { printf "%.17g", s }')
  w=$(jsub thrust "$c" <"$T/s.json")
  check "thrust $c cycle mean $m = swim's $w" awk -v a="$m" -v b="$w" 'BEGIN { d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; exit !(d <= 1e-12 + 1e-9 * s) }'
done
"$L" thrust --freq 1 --cycle 2 --every 10 --out "$T/th2.csv" --quiet
check "thrust --cycle 2 --every 10" awk -F, 'NR == 2 && $6 == 2 && $7 > 2.004 && $7 < 2.006 { ok = 1 } END { exit !ok }' "$T/th2.csv"

# ---- transient: CPG forced, one snapshot a period ----
"$L" transient --freq 0.6 --turn 0.2 --out "$T/tr.csv" --speeds "$T/trs.csv"
check "transient: 4 snapshots (0, T, 2T, 3T)" test "$(col snapshot <"$T/tr.csv" | sort -u | wc -l)" -eq 4
check "transient: CPG" test "$(col controller <"$T/tr.csv" | sort -u)" = cpg
check "transient: starts straight at rest" awk -F, 'NR > 1 && $6 == 0 { d = $10 - $9; if (d > 1e-12 || d < -1e-12 || $11 != 0) exit 1 }' "$T/tr.csv"
check "transient speeds: 3 periods" test "$(wc -l <"$T/trs.csv")" -eq 4
"$L" transient --freq 0.6 --law --speeds "$T/trl.csv"
check "transient --law" test "$(col controller <"$T/trl.csv" | sort -u)" = law

# a gait that does not swim (A = 0): an ok row without thrusts (no direction), and it resumes
"$L" sweep --freq 1 --amp 0,30 --waves 1 --duration 2 --quiet --out "$T/amp0.csv"
check "amp 0: an ok row with no thrusts" grep -q '^1,0,1,0,0,,,,,0,0,' "$T/amp0.csv"
cp "$T/amp0.csv" "$T/amp0_ref.csv"
expect 0 "" "$L" sweep --freq 1 --amp 0,30 --waves 1 --duration 2 --quiet --out "$T/amp0.csv"
check "amp 0: the file resumes unchanged" cmp -s "$T/amp0.csv" "$T/amp0_ref.csv"

finish test_sweep
