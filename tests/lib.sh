# shellcheck shell=bash disable=SC2034  # sourced: its variables are the tests'
# tests/lib.sh — the harness the shell tests (tests/*.sh) share.  Sourced, not executed;
# a test starts with
#
#   set -u
#   . "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
#   lib_dirs NAME.sh "$@"          # build, src, ipsim, rawstat
#   lib_need "$ipsim" "$rawstat"   # (optional) FAIL and exit 1 when not built
#   lib_tmpdir TAG                 # tmp, removed on exit
#
# and ends with `lib_summary` (or its own summary line and `exit $((fail > 0))`).
# Every function that reads or writes a NAME.* file uses the directory $tmp.
#
# Set-up
#   lib_dirs TEST BUILD_DIR SOURCE_DIR
#       the test's own arguments, both required (else "usage: TEST BUILD_DIR SOURCE_DIR"
#       and exit): sets build and src, made absolute (cd DIR && pwd), so the test works from
#       any directory with relative or absolute paths and may cd; and ipsim=$build/ipsim,
#       rawstat=$build/rawstat.
#   lib_need PROGRAM...
#       "FAIL: PROGRAM not built" and exit 1 unless every PROGRAM is executable.
#   lib_tmpdir TAG [EXTRA_TRAP]
#       tmp=a fresh directory ${TMPDIR:-/tmp}/ipsim_TAG.XXXXXX (exit 1 if mktemp fails),
#       removed when the shell exits; the shell command EXTRA_TRAP runs first on exit.
#
# Counting
#   pass, fail       counters, both start at 0.
#   ok               one more check passed (prints nothing).
#   bad MESSAGE...   one more check failed: prints "FAIL: MESSAGE".
#   check DESCRIPTION CONDITION [AWK_OPTIONS...]
#       CONDITION is an awk expression, evaluated in a BEGIN block with AWK_OPTIONS (e.g.
#       -v r="$r") before it: true -> ok, false -> bad DESCRIPTION.
#   check_say LABEL CONDITION WHY
#       the verbose form: CONDITION (awk expression, values spliced in) true -> prints
#       "ok   LABEL" and counts a pass; false -> prints "FAIL LABEL: WHY" and counts a fail.
#   lib_summary
#       prints "PASS passed, FAIL failed" and returns 0 iff fail is 0 (the test's last line,
#       so that is its exit status).
#
# Running ipsim (options go before -o; stderr, with --stats's line, to $tmp/NAME.stats)
#   run_raw NAME DECK [IPSIM_OPTIONS...]
#       ipsim -q --stats OPTIONS -o $tmp/NAME.raw, run in DECK's directory (so the deck's
#       relative .include/.lib paths resolve) with a 300 s timeout; on failure bad
#       "NAME: ipsim failed: ..." and returns 1.
#   run_raw_csv NAME DECK [IPSIM_OPTIONS...]
#       two runs from the current directory, 120 s timeout each: ipsim -q --stats OPTIONS
#       -o $tmp/NAME.csv (stats to $tmp/NAME.stats; on failure bad "NAME: ipsim failed:
#       ..." and returns 1, without the second run), then ipsim -q OPTIONS -o $tmp/NAME.raw
#       (its status is the function's).
#
# Reading results
#   steps NAME           the step count in $tmp/NAME.stats (every "N steps" match).
#   stats_count NAME WORD
#       N of the first "N WORD" in $tmp/NAME.stats (WORD: steps, events, ...).
#   rms_close A B TOL VECTOR...
#       for each VECTOR, the relative RMS difference of $tmp/A.raw and $tmp/B.raw
#       (rawstat --compare, column 7) must be <= TOL: prints "  VECTOR: rms difference R
#       (bound TOL)", else bad "A vs B: VECTOR rms difference 'R' > TOL".  With RMS_FROM=T0
#       set, only the window from T0 on is compared.
#   val RAWFILE FROM TO VECTOR
#       the average of VECTOR over [FROM, TO] in RAWFILE (a path), from rawstat --csv.

lib_dirs() {
  local usage="usage: $1 BUILD_DIR SOURCE_DIR"
  [ $# -ge 3 ] && [ -n "$2" ] && [ -n "$3" ] || { echo "$usage" >&2; exit 2; }
  build=$(cd "$2" && pwd) || { echo "FAIL: no build directory '$2'"; exit 1; }
  src=$(cd "$3" && pwd) || { echo "FAIL: no source directory '$3'"; exit 1; }
  ipsim=$build/ipsim
  rawstat=$build/rawstat
}

lib_need() {
  local p
  for p in "$@"; do
    [ -x "$p" ] || { echo "FAIL: $p not built"; exit 1; }
  done
}

lib_tmpdir() {
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/ipsim_$1.XXXXXX") || exit 1
  # shellcheck disable=SC2064  # $2 is expanded now, $tmp when the trap runs
  trap "${2:+$2; }"'rm -rf "$tmp"' EXIT
}

pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
check() {
  local what=$1 cond=$2
  shift 2
  if awk "$@" "BEGIN { exit !($cond) }"; then ok; else bad "$what"; fi
}
check_say() {
  if awk "BEGIN { exit !($2) }"; then
    echo "ok   $1"
    pass=$((pass + 1))
  else
    echo "FAIL $1: $3"
    fail=$((fail + 1))
  fi
}
lib_summary() {
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}

run_raw() {
  local name=$1 deck=$2
  shift 2
  if ! (cd "$(dirname "$deck")" && timeout 300 "$ipsim" -q --stats "$@" -o "$tmp/$name.raw" "$(basename "$deck")") \
    2>"$tmp/$name.stats"; then
    bad "$name: ipsim failed: $(head -3 "$tmp/$name.stats")"
    return 1
  fi
}
run_raw_csv() {
  local name=$1 deck=$2
  shift 2
  if ! timeout 120 "$ipsim" -q --stats "$@" -o "$tmp/$name.csv" "$deck" 2>"$tmp/$name.stats"; then
    bad "$name: ipsim failed: $(head -3 "$tmp/$name.stats")"
    return 1
  fi
  timeout 120 "$ipsim" -q "$@" -o "$tmp/$name.raw" "$deck" 2>/dev/null
}

steps() { grep -o "[0-9]* steps" "$tmp/$1.stats" | awk '{ print $1 }'; }
stats_count() { grep -o "[0-9]* $2" "$tmp/$1.stats" | head -1 | awk '{ print $1 }'; }
rms_close() {
  local a=$1 b=$2 tol=$3 v r
  shift 3
  for v in "$@"; do
    r=$("$rawstat" --compare "$tmp/$a.raw" "$tmp/$b.raw" ${RMS_FROM:+--from "$RMS_FROM"} --tol 1 "$v" |
      awk -v v="$v" '$1 == v { print $7 }')
    if awk -v r="$r" -v t="$tol" 'BEGIN { exit !(r != "" && r <= t) }'; then
      echo "  $v: rms difference $r (bound $tol)"
    else
      bad "$a vs $b: $v rms difference '$r' > $tol"
    fi
  done
}
val() { "$rawstat" "$1" --from "$2" --to "$3" --csv "$4" | tail -1 | cut -d, -f2; }
