#!/usr/bin/env bash
# interrupt_ngspice.sh — Ctrl-C in the middle of a long run leaves a valid
# rawfile: ipsim runs netlists/rail.cir with the .tran stop time raised to
# 5 s (about 10 s of wall time), gets SIGINT after 1.5 s, and must exit 130;
# the file it leaves must say how many points it holds ("No. Points:", > 0),
# ngspice -b must `load` it and find exactly that many, the last time must be
# past 0 and short of 5 s, and rawstat must read it too (same last time).
# The same once more with SIGTERM and an ASCII rawfile.
# SKIP (exit 0) when ngspice is not installed.
#
# Usage: interrupt_ngspice.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs interrupt_ngspice.sh "$@"
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not installed"
  exit 0
fi
lib_need "$ipsim" "$rawstat"
pid=
lib_tmpdir intr '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null'

# The deck, with .tran 10u 0.2 ... -> .tran 10u 5 ...; relative .include and
# .lib paths made absolute (relative to netlists/, where the deck lives).
deck=$tmp/rail_long.cir
sed -E -e 's/^\.tran[[:space:]]+([^[:space:]]+)[[:space:]]+[^[:space:]]+/.tran \1 5/I' \
  -e "s#^(\.(include|inc|lib)[[:space:]]+['\"]?)([^/'\" ])#\1$src/netlists/\3#I" \
  "$src/netlists/rail.cir" >"$deck"
grep -qiE '^\.tran[[:space:]]+[^[:space:]]+[[:space:]]+5([[:space:]]|$)' "$deck" ||
  { echo "FAIL: could not raise the .tran stop time of rail.cir"; exit 1; }

run() { # run SIGNAL RAWFILE [ipsim options...]
  local sig=$1 raw=$2
  shift 2
  "$ipsim" "$@" -o "$raw" "$deck" >"$tmp/out.txt" 2>"$tmp/err.txt" &
  pid=$!
  sleep 1.5
  kill -"$sig" "$pid" 2>/dev/null || bad "$sig: ipsim ended before the signal: $(tail -3 "$tmp/err.txt")"
  # it must stop promptly (a point is written per step; the flush is immediate)
  local waited=0
  while kill -0 "$pid" 2>/dev/null && [ $waited -lt 100 ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 "$pid" 2>/dev/null; then
    bad "$sig: ipsim still running 10 s after the signal"
    kill -KILL "$pid"
  fi
  wait "$pid"
  local rc=$?
  pid=
  [ "$rc" -eq 130 ] && ok || bad "$sig: exit $rc, want 130: $(tail -3 "$tmp/err.txt")"
  grep -q "interrupted" "$tmp/err.txt" && ok || bad "$sig: no 'interrupted' message: $(tail -3 "$tmp/err.txt")"
  if grep -qE "AddressSanitizer|runtime error|LeakSanitizer" "$tmp/err.txt"; then
    bad "$sig: sanitizer report: $(grep -m3 -E "Sanitizer|runtime error" "$tmp/err.txt")"
  else ok; fi

  # the header's point count
  local hdr
  hdr=$(grep -a -m1 '^No\. Points:' "$raw" | awk '{ print $3 }')
  if [ -n "$hdr" ] && [ "$hdr" -gt 0 ] 2>/dev/null; then ok; else
    bad "$sig: header point count '$hdr', want > 0"
    return
  fi

  # ngspice loads it and counts the points
  cat >"$tmp/load.cir" <<EOS
load an interrupted ipsim rawfile
.control
load $raw
let n = length(time)
let tl = time[length(time) - 1]
let vl = v(vdc)[length(time) - 1]
echo "CHK n \$&n"
echo "CHK tlast \$&tl"
echo "CHK vlast \$&vl"
.endc
.end
EOS
  local out n tl vl
  out=$(ngspice -b "$tmp/load.cir" 2>"$tmp/ng.err")
  n=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "n" { print $3; exit }')
  tl=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "tlast" { print $3; exit }')
  vl=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "vlast" { print $3; exit }')
  [ "$n" = "$hdr" ] && ok || bad "$sig: ngspice reads '$n' points, the header says $hdr: $(head -3 "$tmp/ng.err")"
  if grep -qi "error" "$tmp/ng.err"; then bad "$sig: ngspice complained: $(head -3 "$tmp/ng.err")"; else ok; fi
  awk -v t="$tl" 'BEGIN { exit !(t + 0 > 0 && t + 0 < 5) }' && ok ||
    bad "$sig: last time '$tl', want in (0, 5)"
  # the last point is a real solution (the dc link sits near 5.4 kV), not zeros
  awk -v v="$vl" 'BEGIN { exit !(v + 0 > 4000 && v + 0 < 7000) }' && ok ||
    bad "$sig: last v(vdc) '$vl', want about 5.4 kV"

  # rawstat reads it too: the maximum of time is the last time point
  local line rmax
  if line=$("$rawstat" "$raw" time 2>"$tmp/rs.err"); then
    rmax=$(printf '%s\n' "$line" | awk '$1 == "time" { print $5 }')
    awk -v a="$rmax" -v b="$tl" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && d <= 1e-5 * b) }' &&
      ok || bad "$sig: rawstat's last time '$rmax', ngspice's '$tl'"
  else
    bad "$sig: rawstat cannot read it: $(head -3 "$tmp/rs.err")"
  fi
  echo "$sig: $hdr points to t = $tl s, exit $rc"
}

run INT "$tmp/int.raw"
run TERM "$tmp/term.raw" --ascii

lib_summary
