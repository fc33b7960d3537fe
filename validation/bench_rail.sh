#!/usr/bin/env bash
# bench_rail.sh -- wall time and agreement of ipsim against ngspice on one rail
# of the paper's drive (netlists/rail.cir: 4160 V source, six-pulse bridge, LC
# link, five H-bridges with bipolar 2 kHz PWM into RL loads, 0.2 s).
# validation/bench_rails.sh runs the three rail decks of issue 15 (with CPU times and an
# optional second ipsim engine or method in the same run).
#
#   bash validation/bench_rail.sh [BUILD_DIR [SOURCE_DIR]]
#
# BUILD_DIR defaults to ./build, SOURCE_DIR to the directory above this script.
# The two simulators run one after the other (never at the same time, so the
# timings do not share cores).  BENCH_DECK=path overrides the deck (it must
# have the same vectors), BENCH_KEEP=1 keeps the rawfiles.
#
# Prints: wall time of each, the ratio ngspice/ipsim, and over the window
# 0.1 .. 0.2 s the relative differences of avg v(vdc), avg i(ldc) and the RMS of
# the five load currents i(vs1..vs5).  Exit 1 if a run fails, 0 otherwise (this
# is a measurement; the pass/fail check is tests/ngspice_xcheck.sh).

set -u
HERE=$(cd "$(dirname "$0")" && pwd)
BUILD=$(cd "${1:-build}" && pwd) || { echo "no build dir ${1:-build}"; exit 1; }
SRC=$(cd "${2:-$HERE/..}" && pwd) || exit 1
DECK=${BENCH_DECK:-$SRC/netlists/rail.cir}
FROM=0.1
TO=0.2

find_tool() {
  local d
  for d in "$BUILD" "$BUILD/src" "$BUILD/bin" "$BUILD/tools" "$BUILD/src/tools"; do
    if [ -x "$d/$1" ]; then echo "$d/$1"; return 0; fi
  done
  return 1
}
IPSIM=$(find_tool ipsim) || { echo "ipsim not found in $BUILD"; exit 1; }
RAWSTAT=$(find_tool rawstat) || { echo "rawstat not found in $BUILD"; exit 1; }
command -v ngspice >/dev/null 2>&1 || { echo "ngspice not installed"; exit 1; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/ipsim-bench.XXXXXX") || exit 1
trap '[ "${BENCH_KEEP:-0}" = 1 ] && echo "rawfiles kept in $WORK" || rm -rf "$WORK"' EXIT

now() { date +%s.%N; }

echo "deck:    $DECK"
echo "host:    $(uname -n), $(nproc 2>/dev/null || echo '?') cores, $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')"
echo "ngspice: $(ngspice -v 2>/dev/null | grep -m1 -i 'ngspice' | sed 's/^[* ]*//')"
echo

cd "$(dirname "$DECK")" || exit 1
t0=$(now)
"$IPSIM" --quiet -o "$WORK/ipsim.raw" "$DECK" >"$WORK/ipsim.log" 2>&1
iprc=$?
t1=$(now)
ngspice -b "$DECK" -r "$WORK/ngspice.raw" >"$WORK/ngspice.log" 2>&1
ngrc=$?
t2=$(now)

if [ $iprc != 0 ]; then echo "ipsim failed (exit $iprc):"; tail -5 "$WORK/ipsim.log"; exit 1; fi
if [ $ngrc != 0 ] || grep -qiE 'aborted|timestep too small' "$WORK/ngspice.log"; then
  echo "ngspice failed (exit $ngrc):"; grep -iE 'error|abort|too small' "$WORK/ngspice.log" | head -5; exit 1
fi

awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN {
  ti = b - a; tn = c - b
  printf "wall time  ipsim   %8.2f s\n", ti
  printf "wall time  ngspice %8.2f s\n", tn
  printf "ratio ngspice/ipsim %7.2f\n\n", (ti > 0 ? tn / ti : 0) }'

VECS="v(vdc) i(ldc) i(vs1) i(vs2) i(vs3) i(vs4) i(vs5)"
# shellcheck disable=SC2086
"$RAWSTAT" "$WORK/ngspice.raw" --from $FROM --to $TO $VECS >"$WORK/ng.stat" || exit 1
# shellcheck disable=SC2086
"$RAWSTAT" "$WORK/ipsim.raw" --from $FROM --to $TO $VECS >"$WORK/ip.stat" || exit 1

echo "window $FROM .. $TO s"
paste -d' ' "$WORK/ng.stat" "$WORK/ip.stat" | awk '
  function rel(a, b,   d, m) { d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a)
    if ((b < 0 ? -b : b) > m) m = (b < 0 ? -b : b); return m > 0 ? d / m : 0 }
  BEGIN { printf "%-8s %-4s %14s %14s %10s\n", "vector", "stat", "ngspice", "ipsim", "rel.diff" }
  { # name avg rms min max | name avg rms min max
    if ($1 ~ /^i\(vs/) { s = "rms"; a = $3; b = $8 } else { s = "avg"; a = $2; b = $7 }
    printf "%-8s %-4s %14.6g %14.6g %10.2e\n", $1, s, a, b, rel(a, b) }'
exit 0
