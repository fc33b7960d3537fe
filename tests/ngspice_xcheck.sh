#!/usr/bin/env bash
# ngspice_xcheck.sh -- run the same decks in ngspice and ipsim and compare.
#
#   bash tests/ngspice_xcheck.sh BUILD_DIR SOURCE_DIR
#
# Decks: netlists/{rc_step,rl_step,rlc_step,rectifier6,hbridge_pwm,rail}.cir and
# every tests/decks/*.cir.  Each deck carries one line
#
#   * xcheck: from T0 to T1 dc VEC... [ac VEC...]
#
# naming the comparison window and the vectors: "dc" vectors must agree in
# average and RMS (rawstat --compare, whose exit status decides), "ac"
# vectors in RMS only (their average is ~0 and meaningless; the RMS comes
# from rawstat's statistics mode, the relative difference is computed here
# as |a-b|/max(|a|,|b|)).  Tolerance 1 % (XCHECK_TOL overrides).
#
# Vector names are the ones both simulators write for top-level elements:
# v(node), i(vsource), i(inductor) (ngspice 39 writes inductor currents as
# i(l1) too); rawstat also maps ngspice's older "l1#branch" and subcircuit
# "i(l.x1.l1)" spellings.
#
# Exit: 0 all agree; 1 any disagreement or any simulator/tool failure;
# 0 with "SKIP" when ngspice is not installed (nothing to compare against).
# XCHECK_KEEP=1 keeps the work directory (rawfiles, logs) for inspection.
# XCHECK_ONLY="rail rectifier6" restricts the run to the named decks.

set -u

BUILD=${1:?usage: ngspice_xcheck.sh BUILD_DIR SOURCE_DIR}
SRC=${2:?usage: ngspice_xcheck.sh BUILD_DIR SOURCE_DIR}
TOL=${XCHECK_TOL:-0.01}
BUILD=$(cd "$BUILD" && pwd) || exit 1
SRC=$(cd "$SRC" && pwd) || exit 1

if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not found; nothing to cross-check against"
  exit 0
fi

find_tool() { # name -> path of an executable in the build tree
  local d
  for d in "$BUILD" "$BUILD/src" "$BUILD/bin" "$BUILD/tools" "$BUILD/src/tools"; do
    if [ -x "$d/$1" ]; then echo "$d/$1"; return 0; fi
  done
  return 1
}
IPSIM=$(find_tool ipsim) || { echo "FAIL: ipsim not found in $BUILD"; exit 1; }
RAWSTAT=$(find_tool rawstat) || { echo "FAIL: rawstat not found in $BUILD"; exit 1; }

TIMEOUT=""
command -v timeout >/dev/null 2>&1 && TIMEOUT="timeout 900"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/ipsim-xcheck.XXXXXX") || exit 1
# shellcheck disable=SC2317  # invoked by the trap
cleanup() {
  if [ "${XCHECK_KEEP:-0}" = 1 ]; then echo "work files kept in $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

DECKS=()
for n in rc_step rl_step rlc_step rectifier6 hbridge_pwm rail; do
  DECKS+=("$SRC/netlists/$n.cir")
done
for f in "$SRC"/tests/decks/*.cir; do
  [ -e "$f" ] && DECKS+=("$f")
done

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

FAILS=0
ROWS="$WORK/rows.txt"
: >"$ROWS"
row() { printf '%-12s %-14s %-3s %15s %15s %9s  %s\n' "$@" >>"$ROWS"; }

for deck in "${DECKS[@]}"; do
  name=$(basename "$deck" .cir)
  if [ -n "${XCHECK_ONLY:-}" ] && ! printf ' %s ' "$XCHECK_ONLY" | grep -q " $name "; then
    continue
  fi
  if [ ! -f "$deck" ]; then
    echo "FAIL $name: deck $deck missing"; FAILS=$((FAILS + 1)); continue
  fi
  spec=$(grep -i -m1 '^\*[[:space:]]*xcheck:' "$deck" | sed 's/^\*[[:space:]]*[xX][cC][hH][eE][cC][kK]:[[:space:]]*//')
  if [ -z "$spec" ]; then
    echo "FAIL $name: no '* xcheck:' line in $deck"; FAILS=$((FAILS + 1)); continue
  fi
  # parse: from T0 to T1 dc VEC... ac VEC...
  from="" to="" dcv="" acv="" mode=""
  for w in $spec; do
    case "$w" in
      from|to|dc|ac) mode=$w ;;
      *) case "$mode" in
           from) from=$w ;;
           to) to=$w ;;
           dc) dcv="$dcv $w" ;;
           ac) acv="$acv $w" ;;
           *) echo "FAIL $name: bad xcheck line: $spec"; FAILS=$((FAILS + 1)); continue 2 ;;
         esac ;;
    esac
  done
  if [ -z "$from" ] || [ -z "$to" ] || [ -z "$dcv$acv" ]; then
    echo "FAIL $name: incomplete xcheck line: $spec"; FAILS=$((FAILS + 1)); continue
  fi

  ng_raw="$WORK/$name.ngspice.raw"
  ip_raw="$WORK/$name.ipsim.raw"
  # ngspice in the background (it resolves .include relative to the deck),
  # ipsim in the foreground: the two use the two cores.
  t0=$(now)
  ( cd "$(dirname "$deck")" &&
    $TIMEOUT ngspice -b "$deck" -r "$ng_raw" >"$WORK/$name.ngspice.log" 2>&1
    echo $? >"$WORK/$name.ngspice.rc"; now >"$WORK/$name.ngspice.end" ) &
  ngpid=$!
  ( cd "$(dirname "$deck")" &&
    $TIMEOUT "$IPSIM" --quiet -o "$ip_raw" "$deck" >"$WORK/$name.ipsim.log" 2>&1 )
  iprc=$?
  t1=$(now)
  wait "$ngpid"
  ngrc=$(cat "$WORK/$name.ngspice.rc" 2>/dev/null || echo 99)
  ngtime=$(elapsed "$t0" "$(cat "$WORK/$name.ngspice.end" 2>/dev/null || now)")
  iptime=$(elapsed "$t0" "$t1")
  echo "== $name: window [$from, $to]  ngspice ${ngtime}s (rc $ngrc)  ipsim ${iptime}s (rc $iprc)"

  bad=0
  if [ "$ngrc" != 0 ] || grep -qiE 'aborted|timestep too small' "$WORK/$name.ngspice.log" ||
     [ ! -s "$ng_raw" ]; then
    echo "FAIL $name: ngspice failed:"; grep -iE 'error|abort|too small' "$WORK/$name.ngspice.log" | head -5
    bad=1
  fi
  if [ "$iprc" != 0 ] || [ ! -s "$ip_raw" ]; then
    echo "FAIL $name: ipsim failed (exit $iprc):"; tail -5 "$WORK/$name.ipsim.log"
    bad=1
  fi
  if [ $bad = 1 ]; then FAILS=$((FAILS + 1)); row "$name" "-" "-" "-" "-" "-" "FAIL (run)"; continue; fi

  # dc vectors: rawstat --compare (A = ngspice, B = ipsim), avg and rms
  if [ -n "$dcv" ]; then
    # shellcheck disable=SC2086
    "$RAWSTAT" --compare "$ng_raw" "$ip_raw" --from "$from" --to "$to" --tol "$TOL" $dcv \
      >"$WORK/$name.cmp" 2>"$WORK/$name.cmp.err"
    crc=$?
    if [ $crc != 0 ] && [ $crc != 4 ]; then
      echo "FAIL $name: rawstat --compare error:"; cat "$WORK/$name.cmp.err"
      FAILS=$((FAILS + 1)); row "$name" "-" "dc" "-" "-" "-" "FAIL (rawstat)"
    else
      [ $crc = 4 ] && FAILS=$((FAILS + 1))
      # name avg_a avg_b rel_avg rms_a rms_b rel_rms result
      while read -r v aa ab ra rma rmb rr res; do
        case "$v" in \#*|"") continue ;; esac
        row "$name" "$v" "avg" "$aa" "$ab" "$ra" "$res"
        row "$name" "$v" "rms" "$rma" "$rmb" "$rr" "$res"
      done <"$WORK/$name.cmp"
    fi
  fi

  # ac vectors: RMS only
  if [ -n "$acv" ]; then
    # shellcheck disable=SC2086
    if ! "$RAWSTAT" "$ng_raw" --from "$from" --to "$to" $acv >"$WORK/$name.ng.stat" 2>"$WORK/$name.stat.err" ||
       ! "$RAWSTAT" "$ip_raw" --from "$from" --to "$to" $acv >"$WORK/$name.ip.stat" 2>>"$WORK/$name.stat.err"; then
      echo "FAIL $name: rawstat error:"; cat "$WORK/$name.stat.err"
      FAILS=$((FAILS + 1)); row "$name" "-" "ac" "-" "-" "-" "FAIL (rawstat)"
    else
      # name avg rms min max, same order in both files
      out=$(paste -d' ' "$WORK/$name.ng.stat" "$WORK/$name.ip.stat" | awk -v tol="$TOL" '
        { a = $3; b = $8; d = a - b; if (d < 0) d = -d
          m = (a < 0 ? -a : a); mb = (b < 0 ? -b : b); if (mb > m) m = mb; if (m < 1e-12) m = 1e-12
          r = d / m; ok = (r <= tol) ? "ok" : "FAIL"
          printf "%s %.10g %.10g %.3g %s\n", $1, a, b, r, ok }')
      while read -r v a b r res; do
        [ -z "$v" ] && continue
        row "$name" "$v" "rms" "$a" "$b" "$r" "$res"
        [ "$res" = ok ] || FAILS=$((FAILS + 1))
      done <<<"$out"
    fi
  fi
done

echo
echo "ngspice vs ipsim, tolerance $TOL (relative)"
printf '%-12s %-14s %-3s %15s %15s %9s  %s\n' deck vector "" ngspice ipsim rel result
cat "$ROWS"
echo
if [ "$FAILS" -ne 0 ]; then
  echo "FAIL: $FAILS comparison(s) or run(s) failed"
  exit 1
fi
echo "PASS: ipsim agrees with ngspice on every deck"
exit 0
