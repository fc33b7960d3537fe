#!/usr/bin/env bash
# compare.sh — `ipsim --compare` (src/analysis/compare.c).
#
# On netlists/rectifier6_cell.cir (one bridge6 cell):
#   - exit 0, the three files written (--keep-raw), the window is the bridge's pulse period
#     1/(6*60) s, and the table has a row per saved vector;
#   - the table's events: the switching run's equal a plain --fidelity switching run's
#     (144 here), the averaged run's are 0;
#   - PREFIX_compare.raw against the two run files, independently with rawstat: sw.v(vdc)
#     at four times t equals rawstat's mean of the switching run's v(vdc) over
#     [t - T/2, t + T/2] (1e-6), avm.v(vdc) the averaged run's v(vdc) at t (1e-9), and the
#     mean of diff.v(vdc) over [0.1, 0.19] s the difference of the means;
#   - the window removes the six-pulse ripple: the peak-to-peak of sw.v(vdc) in steady
#     state is below 10 % of the raw switching v(vdc)'s;
#   - the table's fundamentals of the phase current @nbr[ia]: magnitudes within 1 % of
#     each other, angles within 0.75 deg (as tests/bridge6.sh measures them from CSV);
# Negative control: netlists/hbridge_pwm.cir has no cell with two fidelities (discrete
# switches), so both runs are the same circuit: every diff is exactly 0.
# Misuse: a deck without cells and no --compare-period, --compare with --fidelity, and a
# bad --compare-period exit 1 with a message.
#
# Usage: compare.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs compare.sh "$@"
lib_tmpdir cmp

deck=$src/netlists/rectifier6_cell.cir
if timeout 120 "$ipsim" --compare --keep-raw -o "$tmp/r6" "$deck" >"$tmp/table.txt" 2>"$tmp/err.txt"; then ok; else
  bad "--compare failed: $(head -3 "$tmp/err.txt")"
fi
cat "$tmp/table.txt"
for f in r6_switching.raw r6_average.raw r6_compare.raw; do
  [ -s "$tmp/$f" ] && ok || bad "$f not written"
done
T=$(awk '/window T =/ { for (i = 1; i <= NF; i++) if ($i == "=") { print $(i + 1); exit } }' "$tmp/table.txt")
check "window $T, want 1/360 s" "(t * 360 - 1) ^ 2 < 1e-10" -v t="$T"
for v in 'v(vdc)' 'i(ldc)' '@nbr[ia]' '@nbr[idc]'; do
  grep -qF "$v " "$tmp/table.txt" && ok || bad "no table row for $v"
done
ev_sw=$(awk '$1 == "switching" { print $3 }' "$tmp/table.txt")
ev_av=$(awk '$1 == "average" { print $3 }' "$tmp/table.txt")
"$ipsim" -q --stats --fidelity switching -o "$tmp/plain.raw" "$deck" 2>"$tmp/plain.txt"
ev_plain=$(grep -o "[0-9]* events" "$tmp/plain.txt" | awk '{ print $1 }')
[ -n "$ev_sw" ] && [ "$ev_sw" = "$ev_plain" ] && ok || bad "switching events $ev_sw, plain run $ev_plain"
[ "$ev_av" = 0 ] && ok || bad "average events $ev_av, want 0"

st() { "$rawstat" "$1" --from "${4:-0.1}" --to "${5:-0.19}" "$2" | awk -v k="$3" '{ print $k }'; }
# sw.X at t is the mean of the switching run's X over [t - T/2, t + T/2] (rawstat's own
# trapezoid with interpolated ends); avm.X is the averaged run's X itself
for t in 0.05 0.12 0.1537 0.18; do
  w=$(st "$tmp/r6_compare.raw" 'sw.v(vdc)' 2 "$t" "$(awk -v t=$t 'BEGIN { printf "%.12g", t + 1e-9 }')")
  r=$(st "$tmp/r6_switching.raw" 'v(vdc)' 2 "$(awk -v t=$t 'BEGIN { printf "%.12g", t - 1 / 720 }')" \
    "$(awk -v t=$t 'BEGIN { printf "%.12g", t + 1 / 720 }')")
  check "sw.v(vdc) at $t: $w, mean of the switching run over the window $r" "(w - r) ^ 2 <= (1e-6 * r) ^ 2" -v w="$w" -v r="$r"
  a=$(st "$tmp/r6_compare.raw" 'avm.v(vdc)' 2 "$t" "$(awk -v t=$t 'BEGIN { printf "%.12g", t + 1e-9 }')")
  b=$(st "$tmp/r6_average.raw" 'v(vdc)' 2 "$t" "$(awk -v t=$t 'BEGIN { printf "%.12g", t + 1e-9 }')")
  check "avm.v(vdc) at $t: $a vs the averaged run $b" "(a - b) ^ 2 <= (1e-9 * b) ^ 2" -v a="$a" -v b="$b"
done
m_w=$(st "$tmp/r6_compare.raw" 'sw.v(vdc)' 2) m_a=$(st "$tmp/r6_compare.raw" 'avm.v(vdc)' 2)
m_d=$(st "$tmp/r6_compare.raw" 'diff.v(vdc)' 2)
m_aa=$(st "$tmp/r6_average.raw" 'v(vdc)' 2)
# the averaged run has no ripple: its window average is itself (to the slow transient)
check "mean diff.v(vdc) $m_d vs sw - avm $m_w - $m_a" "(d - (w - a)) ^ 2 <= (2e-3 * (w - a)) ^ 2" \
  -v d="$m_d" -v w="$m_w" -v a="$m_a"
check "avm.v(vdc) mean $m_a vs the averaged run $m_aa" "(a - b) ^ 2 <= (1e-6 * b) ^ 2" -v a="$m_a" -v b="$m_aa"
pp_raw=$(st "$tmp/r6_switching.raw" 'v(vdc)' 5) pp_lo=$(st "$tmp/r6_switching.raw" 'v(vdc)' 4)
pw_hi=$(st "$tmp/r6_compare.raw" 'sw.v(vdc)' 5) pw_lo=$(st "$tmp/r6_compare.raw" 'sw.v(vdc)' 4)
check "window average keeps ripple: p-p $pw_hi - $pw_lo vs raw $pp_raw - $pp_lo" \
  "(wh - wl) < 0.1 * (rh - rl)" -v wh="$pw_hi" -v wl="$pw_lo" -v rh="$pp_raw" -v rl="$pp_lo"
read -r ms ps ma pa < <(awk '$1 == "@nbr[ia]" { print $8, $9, $10, $11 }' "$tmp/table.txt")
check "fundamental |I1| $ma (avm) vs $ms (switching)" "(a - s) ^ 2 <= (0.01 * s) ^ 2" -v a="${ma:-0}" -v s="${ms:-1}"
check "fundamental angle $pa (avm) vs $ps (switching)" "(a - s) ^ 2 <= 0.75 ^ 2 && s < -10" -v a="${pa:-0}" -v s="${ps:-0}"

# negative control: no two-fidelity cell, identical runs
if timeout 60 "$ipsim" --compare-period 500u -o "$tmp/hb" "$src/netlists/hbridge_pwm.cir" >"$tmp/hb.txt" 2>&1; then
  nz=$(awk '$1 ~ /^[vi]\(/ && ($2 != 0 || $3 != 0) { n++ } END { print n + 0 }' "$tmp/hb.txt")
  rows=$(awk '$1 ~ /^[vi]\(/ { n++ } END { print n + 0 }' "$tmp/hb.txt")
  [ "$nz" = 0 ] && [ "$rows" -gt 3 ] && ok || bad "hbridge_pwm: $nz of $rows rows differ (want all 0)"
else
  bad "hbridge_pwm --compare failed: $(head -3 "$tmp/hb.txt")"
fi

# H-bridge cell deck (netlists/hbridge_cell.cir, fc = 2 kHz): the window is the carrier
# period, centred on the carrier's vertices; the averaged cell (paper eqs. 11-12) follows the
# carrier-averaged switching v_ab within 2 % RMS of it, with no events; the load current's
# switching ripple is > 20x its averaged difference (the comparison sees through the ripple)
if timeout 60 "$ipsim" --compare -o "$tmp/hc" "$src/netlists/hbridge_cell.cir" >"$tmp/hc.txt" 2>&1; then
  ok
  cat "$tmp/hc.txt"
  grep -q "window T = 0.0005 s (the H-bridges' carrier period" "$tmp/hc.txt" && grep -q "carrier's peaks and valleys" "$tmp/hc.txt" && ok || bad "hbridge_cell: window line: $(head -1 "$tmp/hc.txt")"
  read -r rel < <(awk '$1 == "@n1[vab]" { print $5 }' "$tmp/hc.txt")
  check "hbridge_cell: vab rms diff / rms $rel" "r < 0.02" -v r="${rel:-1}"
  read -r drms rip < <(awk '$1 == "i(ll)" { print $3, $7 }' "$tmp/hc.txt")
  check "hbridge_cell: i(ll) ripple $rip vs rms diff $drms" "r > 20 * d" -v r="${rip:-0}" -v d="${drms:-1}"
  [ "$(awk '$1 == "average" { print $3 }' "$tmp/hc.txt")" = 0 ] && ok || bad "hbridge_cell: average run has events"
else
  bad "hbridge_cell --compare failed: $(head -3 "$tmp/hc.txt")"
fi

# --compare-from: the statistics start there (the header says so), and past the start-up
# transient the dc-link difference is smaller than over the whole run
if "$ipsim" --compare-from 0.1 -o "$tmp/r6b" "$deck" >"$tmp/from.txt" 2>&1; then
  grep -q "statistics over \[0.1, " "$tmp/from.txt" && ok || bad "--compare-from: $(head -1 "$tmp/from.txt")"
  a=$(awk '$1 == "v(vdc)" { print $3 }' "$tmp/table.txt") b=$(awk '$1 == "v(vdc)" { print $3 }' "$tmp/from.txt")
  check "--compare-from 0.1: v(vdc) rms diff $b not below the whole run's $a" "b < a" -v a="${a:-0}" -v b="${b:-1}"
else
  bad "--compare-from failed: $(head -3 "$tmp/from.txt")"
fi
"$ipsim" --compare-from 5 -o "$tmp/r6c" "$deck" >/dev/null 2>"$tmp/e4.txt"
[ $? -ne 0 ] && grep -q "nothing to compare" "$tmp/e4.txt" && ok || bad "--compare-from past the end: $(cat "$tmp/e4.txt")"

# misuse
printf 't\nV1 a 0 1\nR1 a 0 1\n.tran 1u 1m\n.end\n' >"$tmp/nocell.cir"
"$ipsim" --compare -o "$tmp/nc" "$tmp/nocell.cir" >/dev/null 2>"$tmp/e1.txt"
[ $? -eq 1 ] && grep -q "compare-period" "$tmp/e1.txt" && ok || bad "no cell: $(cat "$tmp/e1.txt")"
"$ipsim" --compare --fidelity average "$deck" >/dev/null 2>"$tmp/e2.txt"
[ $? -eq 1 ] && grep -q "drop --fidelity" "$tmp/e2.txt" && ok || bad "--fidelity: $(cat "$tmp/e2.txt")"
"$ipsim" --compare-period -3 "$deck" >/dev/null 2>"$tmp/e3.txt"
[ $? -eq 1 ] && grep -q "positive time" "$tmp/e3.txt" && ok || bad "bad period: $(cat "$tmp/e3.txt")"

lib_summary
