#!/usr/bin/env bash
# compare_verdict.sh — the summary and verdict of `ipsim --compare` on a deck with a known
# averaged-model bias: an H-bridge (bipolar PWM, fc 2 kHz, constant duty d) from a stiff
# 1000 V source into R-L (1 ohm, 5 mH).  The averaged cell (paper eqs. 11-12) draws
# i_dc = d i, the switching cell s(t) i(t), whose mean is larger by the ripple's power:
#   vdc * bias = (R + ron) * var(i),   var = di^2 / 12,   di = vdc (1 - d^2) T / (2 L)
# (triangular ripple, L/R = 10 carrier periods): 0.1906 A on 42 A (0.45 %).  d = 0.21 puts
# both PWM edges halfway between output points (t = (1 + d) T / 4 = 60.5 h, h = T/200), where
# the window average of the rawfile's linear interpolation of a jump is exact.
# Checks: the "dc currents" class names i(vdc) as its worst, with the mean difference within
# 3 % of -bias; PASS at the default 1 %, FAIL with --compare-tol 0.002 and the verdict line
# says which class; the load current's mean is not biased (|diff| < 2e-4 of it); the cell's
# output v(a,b) is its own class; the rawfiles are removed unless --keep-raw.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs compare_verdict.sh "$@"
lib_need "$ipsim"
lib_tmpdir cmpv
cat >"$tmp/bias.cir" <<'DECK'
H-bridge, dc duty 0.21, bipolar PWM into R-L: the averaged model's dc-current bias
.model hb hbridge (fc=2000 vt=0 ron=1m mode=bipolar)
Vdc p 0 DC 1000
Vd ctl 0 DC 0.21
N1 p 0 a b ctl hb
Rl a m 1
Ll m b 5m IC=185.89
.tran 10u 0.08 0 uic
.end
DECK
cd "$tmp" || exit 1
if timeout 120 "$ipsim" --compare --compare-from 0.04 bias.cir >out.txt 2>err.txt; then ok; else
  bad "--compare failed: $(head -3 err.txt)"
fi
cat out.txt
bias=$(awk 'BEGIN { vdc = 1000; d = 0.21; T = 1 / 2000; L = 5e-3; R = 1.001
  di = vdc * (1 - d * d) * T / (2 * L); print R * di * di / 12 / vdc }')
echo "analytic bias of the dc current: $bias A"
read -r worst verdict < <(awk '$1 == "dc" && $2 == "currents" { print $4, $NF }' out.txt)
[ "$worst" = "i(vdc)" ] && ok || bad "dc currents: worst '$worst', want i(vdc)"
[ "$verdict" = PASS ] && ok || bad "dc currents at 1 %: '$verdict', want PASS"
m=$(awk '$1 == "i(vdc)" { print $2 }' out.txt)
check "mean diff of i(vdc) $m vs -$bias (3 %)" "m < 0 && (m + b) ^ 2 <= (0.03 * b) ^ 2" -v m="${m:-0}" -v b="$bias"
grep -q "^verdict: PASS" out.txt && ok || bad "verdict line: $(grep verdict out.txt)"
il=$(awk '$1 == "i(ll)" { print $2 }' out.txt)
check "load current's mean diff $il below 2e-4 of 209.8 A" "(x / 209.8) ^ 2 < 2e-4 ^ 2" -v x="${il:-1}"
grep -q "^cell outputs .* v(a,b) .* PASS" out.txt && ok || bad "no cell outputs row for v(a,b)"
ls ./*.raw >/dev/null 2>&1 && bad "rawfiles left without --keep-raw: $(ls ./*.raw)" || ok
"$ipsim" --compare --compare-from 0.04 --compare-tol 0.002 bias.cir >tight.txt 2>&1
awk '$1 == "dc" && $2 == "currents" { print $NF }' tight.txt | grep -q FAIL && ok || bad "tol 0.2 %: $(grep currents tight.txt)"
grep -q "^verdict: FAIL at 0.2 %: dc currents (i(vdc)" tight.txt && ok || bad "verdict at 0.2 %: $(grep verdict tight.txt)"
"$ipsim" --compare --keep-raw -o kept bias.cir >/dev/null 2>&1
for f in kept_switching.raw kept_average.raw kept_compare.raw; do [ -s "$f" ] && ok || bad "--keep-raw: no $f"; done
lib_summary
