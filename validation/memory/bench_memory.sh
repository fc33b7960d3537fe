#!/usr/bin/env bash
# bench_memory.sh — peak memory does not grow with simulated time.
#
# Runs the same deck for T and 10 T of simulated time (the .tran stop time
# rewritten in a temporary copy, relative .include/.lib paths made absolute)
# under /usr/bin/time -v, and prints both peak resident set sizes, their
# ratio, the wall times and the rawfile sizes.  Output is streamed to the
# rawfile (and decimated to the .tran step), so the ratio should be ~1
# (issue 9: within 10 %); exit 1 if it is above 1.10.
# A benchmark, not a test (a 10x run takes a few seconds): not in ctest.
#
# Usage: validation/memory/bench_memory.sh [BUILD_DIR] [DECK] [T]
#   defaults: build, netlists/rail.cir, 0.2 (so 0.2 s and 2 s)
# Needs GNU time (Debian package `time`).
set -u
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=${1:-$src/build}
deck=${2:-$src/netlists/rail.cir}
T=${3:-0.2}
ipsim=$build/ipsim
[ -x "$ipsim" ] || { echo "bench_memory: $ipsim not built"; exit 2; }
[ -x /usr/bin/time ] || { echo "bench_memory: /usr/bin/time missing (apt-get install time)"; exit 2; }
deckdir=$(cd "$(dirname "$deck")" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ipsim_mem.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT

mkdeck() { # mkdeck TSTOP OUT
  sed -E -e "s/^\.tran[[:space:]]+([^[:space:]]+)[[:space:]]+[^[:space:]]+/.tran \1 $1/I" \
    -e "s#^(\.(include|inc|lib)[[:space:]]+['\"]?)([^/'\" ])#\1$deckdir/\3#I" "$deck" >"$2"
  grep -qiE "^\.tran[[:space:]]+[^[:space:]]+[[:space:]]+$1([[:space:]]|\$)" "$2" ||
    { echo "bench_memory: could not set the .tran stop time of $deck"; exit 2; }
}

measure() { # measure TSTOP -> "rss_kb wall_s points bytes"
  mkdeck "$1" "$tmp/d.cir"
  /usr/bin/time -v "$ipsim" -q --stats -o "$tmp/d.raw" "$tmp/d.cir" >"$tmp/out.txt" 2>"$tmp/err.txt" ||
    { echo "bench_memory: ipsim failed on tstop=$1: $(tail -5 "$tmp/err.txt")" >&2; exit 2; }
  local rss wall pts bytes
  rss=$(awk -F: '/Maximum resident set size/ { gsub(/ /, "", $2); print $2 }' "$tmp/err.txt")
  wall=$(sed -nE 's/.*, ([0-9.]+) s wall.*/\1/p' "$tmp/err.txt")
  pts=$(grep -a -m1 '^No\. Points:' "$tmp/d.raw" | awk '{ print $3 }')
  bytes=$(stat -c %s "$tmp/d.raw")
  echo "$rss $wall $pts $bytes"
}

T10=$(awk -v t="$T" 'BEGIN { printf "%.10g", 10 * t }')
read -r rss1 wall1 pts1 bytes1 < <(measure "$T")
read -r rss10 wall10 pts10 bytes10 < <(measure "$T10")
[ -n "${rss1:-}" ] && [ -n "${rss10:-}" ] || exit 2
echo "deck: ${deck#$src/}"
printf '%-10s %14s %10s %10s %14s\n' "tstop (s)" "peak RSS (kB)" "wall (s)" "points" "rawfile (B)"
printf '%-10s %14s %10s %10s %14s\n' "$T" "$rss1" "$wall1" "$pts1" "$bytes1"
printf '%-10s %14s %10s %10s %14s\n' "$T10" "$rss10" "$wall10" "$pts10" "$bytes10"
ratio=$(awk -v a="$rss10" -v b="$rss1" 'BEGIN { printf "%.3f", a / b }')
echo "peak RSS ratio (10 T / T): $ratio"
awk -v r="$ratio" 'BEGIN { exit !(r <= 1.10) }' && { echo "OK: within 10 %"; exit 0; }
echo "FAIL: peak memory grows with simulated time"
exit 1
