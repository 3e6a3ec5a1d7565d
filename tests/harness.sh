# SPDX-License-Identifier: MIT
# The shell tests' harness, sourced by tests/test_*.sh: a temporary directory $T (removed at
# exit), pass/fail counters, and
#   ok / bad MESSAGE             count a check (bad prints FAIL: MESSAGE on stderr)
#   check DESCRIPTION CMD...     the command must succeed
#   expect STATUS PATTERN CMD... exit status STATUS and PATTERN (grep) in stderr; the command's
#                                stdout and stderr are left in $T/out and $T/err; 60 s at most
#   finish NAME                  print "NAME: N passed, N failed" and exit 0 only if none failed
T=$(mktemp -d "${TMPDIR:-/tmp}/lh_test.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
check() {
  d=$1
  shift
  if "$@"; then ok; else bad "$d"; fi
}
expect() {
  want=$1
  pat=$2
  shift 2
  timeout 60 "$@" >"$T/out" 2>"$T/err"
  got=$?
  if [ "$got" != "$want" ]; then
    bad "$* -> exit $got, want $want ($(head -c 300 "$T/err"))"
    return
  fi
  if [ -n "$pat" ] && ! grep -q -- "$pat" "$T/err"; then
    bad "$*: stderr lacks '$pat': $(head -c 300 "$T/err")"
    return
  fi
  ok
}
finish() {
  echo "$1: $pass passed, $fail failed"
  [ "$fail" = 0 ]
}
