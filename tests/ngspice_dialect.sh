#!/usr/bin/env bash
# ngspice_dialect.sh -- the ngspice dialect a deck is written in, run in ipsim and in
# ngspice 39 (in this test) and compared: every .meas tran kind (tests/dialect/
# meas_kinds.cir), .four THD of a pure sine and of a six-pulse line current (an ideal
# 120-degree block wave and netlists/rectifier6.cir's phase current), a deck whose
# analysis is only in .control (tran, let, meas, print, write), and .step (one ngspice
# run per value).  Values agree within 0.2 % (+1e-4 absolute for values near zero);
# analytic values are checked too.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs ngspice_dialect.sh "$@"
lib_need "$ipsim" "$rawstat"
if ! command -v ngspice >/dev/null 2>&1; then echo "SKIP: ngspice not found"; exit 0; fi
lib_tmpdir dialect
cp "$src"/tests/dialect/*.cir "$tmp"/
cd "$tmp" || exit 1

# ngspice -b runs .meas only from a .control block: a copy with one
with_run() { sed '/^\.end$/i .control\nrun\n.endc' "$1" >"$2"; }
# "name = value" lines -> "name value"
# ngspice prints the deck's .meas twice (its run and the batch run): the first counts
meas_lines() { awk '$2 == "=" && $1 ~ /^[a-z_][a-z0-9_]*$/ && $3 ~ /^[-+0-9.]/ && !seen[$1]++ { print $1, $3 }' "$1"; }
close_to() { # a b: relative 2e-3 or 1e-4 absolute
  awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a); n = (b < 0 ? -b : b);
    if (n > m) m = n; exit !(d <= 2e-3 * m + 1e-4 * (m < 1 ? 1 : 0) + 1e-12) }'
}
compare_meas() { # label ngspice_out ipsim_out expected_count
  local n=0 name a b
  while read -r name a; do
    case " ${SKIP_NG:-} " in *" $name "*) continue ;; esac
    b=$(meas_lines "$3" | awk -v n="$name" '$1 == n { print $2; exit }')
    n=$((n + 1))
    if [ -n "$b" ] && close_to "$a" "$b"; then ok; echo "  $1 $name: ngspice $a ipsim $b"
    else bad "$1 $name: ngspice $a ipsim '${b:-missing}'"; fi
  done < <(meas_lines "$2")
  check "$1: $n of $4 measurements compared" "$n == $4"
}

# 1. every .meas kind
with_run meas_kinds.cir meas_kinds_ng.cir
ngspice -b meas_kinds_ng.cir >mk.ng 2>&1
"$ipsim" -q -o mk.raw meas_kinds.cir >mk.ip 2>mk.err || bad "meas_kinds: ipsim failed: $(head -3 mk.err)"
# ngspice 39's AVG integrates to the first time point past TO (it prints to=4.0028e-3 on
# its own example): over whole periods of a sine that is its error, so m_avg is checked
# against the exact 0 instead
SKIP_NG=m_avg compare_meas meas_kinds mk.ng mk.ip 14
# ngspice 39 has no DERIV ("currently not supported"): against the RC's steady state,
# dv/dt = |H| w cos(w t + arg H), H = 1/(1 + j w RC)
der=$(meas_lines mk.ip | awk '$1 == "m_deriv" { print $2 }')
exact=$(awk 'BEGIN { w = 2 * 3.14159265358979 * 1000; x = w * 1e-4
  printf "%.9g", w / sqrt(1 + x * x) * cos(w * 2.1e-3 - atan2(x, 1)) }')
check "m_deriv: the RC output's slope at 2.1 ms $der within 1e-3 of $exact" \
  "(d - e) < 1e-3 * e && (e - d) < 1e-3 * e" -v d="$der" -v e="$exact"
avg=$(meas_lines mk.ip | awk '$1 == "m_avg" { print $2 }')
check "m_avg over three whole periods is 0 (got $avg)" "a < 1e-5 && a > -1e-5" -v a="$avg"
rms=$(meas_lines mk.ip | awk '$1 == "m_rms" { print $2 }')
check "m_rms of a 1 V sine is 1/sqrt(2) (got $rms)" "r - 0.70710678 < 1e-5 && 0.70710678 - r < 1e-5" -v r="$rms"

# 1b. every SIN/PULSE/PWL form: PULSE's 8th argument (number of pulses), PWL r= and td=,
# SIN's ignored extra arguments, keyword forms without parentheses
with_run sources.cir sources_ng.cir
ngspice -b sources_ng.cir >src.ng 2>&1
"$ipsim" -q -o src.raw sources.cir >src.ip 2>src.err || bad "sources: ipsim failed: $(head -3 src.err)"
compare_meas sources src.ng src.ip 12
m2=$(meas_lines src.ip | awk '$1 == "m2" { print $2 }')
check "PULSE np=3: three pulses of 11 us (tr + pw) in 100 us, average 0.33 (got $m2)" "a > 0.3299 && a < 0.3301" -v a="$m2"

# 1c. a deck with what ipsim does not use (.option probe post, .probe tran, .savecurrents,
# .nodeset, .op, .ac, a ':' line) and .func, a bare .param, .model SW( RON 0.001 ... ):
# accepted with warnings, and the same waveform as ngspice
sed '/^\.end$/i .control\nrun\nwrite acc_ng.raw\n.endc' accepted.cir >accepted_ng.cir
ngspice -b accepted_ng.cir >acc.ng 2>&1
if "$ipsim" -o acc_ip.raw accepted.cir >acc.ip 2>acc.err; then
  ok
  nw=$(grep -c warning acc.err)
  check "accepted.cir: the inert cards warned ($nw warnings)" "n >= 5" -v n="$nw"
  if [ -s acc_ng.raw ] && "$rawstat" --compare acc_ng.raw acc_ip.raw --tol 0.01 "v(out)" >acc.cmp; then ok
  else bad "accepted.cir: v(out) differs from ngspice: $(cat acc.cmp 2>/dev/null)"; fi
else
  bad "accepted.cir refused: $(grep error acc.err | head -3)"
fi

# 2. .four: THD of a pure sine (0) and of the 120-degree block wave (harmonics 2..9)
ngspice -b four_sine.cir >four.ng 2>&1
"$ipsim" -q -o four.raw four_sine.cir >four.ip 2>four.err || bad "four_sine: ipsim failed"
thd() { awk -v v="$2" '/^Fourier analysis for/ { cur = $4 } /THD:/ && cur == v ":" { sub(",", "", $5); print $5 }' "$1"; }
amax=$(meas_lines four.ip | awk '$1 == "amax" { print $2 }')
check "a .meas and a .four on the same vector: max v(a) = 1 (got $amax)" "a > 0.9999 && a < 1.0001" -v a="$amax"
a=$(thd four.ng "v(a)") b=$(thd four.ip "v(a)")
check "THD of a pure sine: ngspice $a %, ipsim $b % (< 1e-6 %)" "a < 1e-6 && b < 1e-6" -v a="$a" -v b="$b"
a=$(thd four.ng "v(l)") b=$(thd four.ip "v(l)")
echo "  six-pulse block wave THD: ngspice $a %, ipsim $b %, ideal blocks (h 5 7) 24.57 %"
check "block-wave THD ngspice $a vs ipsim $b within 0.2 %" "a > 20 && (a - b) < 2e-3 * a && (b - a) < 2e-3 * a" -v a="$a" -v b="$b"
check "block-wave THD $b near the ideal 24.57 % (1 % ramps)" "b > 24.0 && b < 24.8" -v b="$b"
# the rectifier's phase current (diodes, commutation overlap), last 60 Hz period
sed 's/^\.tran.*/&\n.four 60 i(va)/' "$src/netlists/rectifier6.cir" >rect.cir
ngspice -b rect.cir >rect.ng 2>&1
"$ipsim" -q -o rect.raw rect.cir >rect.ip 2>rect.err || bad "rectifier6 .four: ipsim failed"
a=$(thd rect.ng "i(va)") b=$(thd rect.ip "i(va)")
echo "  rectifier6 line-current THD: ngspice $a %, ipsim $b %"
check "rectifier6 line-current THD ngspice $a vs ipsim $b within 1 %" "a > 5 && (a - b) < 1e-2 * a && (b - a) < 1e-2 * a" -v a="$a" -v b="$b"

# 3. analysis only in .control: tran, let, meas, print, write
mkdir ng ip
(cd ng && ngspice -b ../control_only.cir >../co.ng 2>&1)
(cd ip && "$ipsim" -o deck.raw ../control_only.cir >../co.ip 2>../co.err) || bad "control_only: ipsim failed: $(head -3 co.err)"
compare_meas control_only co.ng co.ip 3
check "control_only: 'plot' and 'option rmax' warned, the block went on" \
  "p == 1 && o == 1" -v p="$(grep -c "'plot' is not available" co.err)" -v o="$(grep -c 'option rmax is not an ipsim option' co.err)"
tau=$(meas_lines co.ip | awk '$1 == "tau" { print $2 }')
check "control_only: v(out) reaches 5(1-1/e) one RC after the edge (1.1 ms; got $tau)" \
  "t > 1.0995e-3 && t < 1.1015e-3" -v t="$tau"
if [ -s ng/control_only_out.raw ] && [ -s ip/control_only_out.raw ]; then
  "$rawstat" --compare ng/control_only_out.raw ip/control_only_out.raw --tol 0.002 "v(out)" vdiff >co.cmp &&
    ok || bad "control_only: written vectors differ: $(cat co.cmp)"
  cat co.cmp
else
  bad "control_only: 'write control_only_out.raw' wrote no file"
fi

# 4. .step param rl list 500 1k 4k: one ngspice run per value
"$ipsim" -q -o step.raw step_r.cir >step.ip 2>step.err || bad "step: ipsim failed: $(head -3 step.err)"
k=0
for v in 500 1k 4k; do
  k=$((k + 1))
  sed "s/^\.param rl=.*/.param rl=$v/; /^\.step/d" step_r.cir >"s$k.cir"
  with_run "s$k.cir" "s${k}_ng.cir"
  a=$(ngspice -b "s${k}_ng.cir" 2>&1 | awk '$1 == "vavg" { print $3; exit }')
  b=$(awk -v k="$k" '/^\.step/ { s++ } s == k && $1 == "vavg" { print $3 }' step.ip)
  if [ -n "$a" ] && [ -n "$b" ] && close_to "$a" "$b"; then ok; echo "  step rl=$v: ngspice $a ipsim $b"
  else bad "step rl=$v: ngspice '$a' ipsim '$b'"; fi
  [ -s "step.step$k.raw" ] && ok || bad "step: step.step$k.raw not written"
done
# the divider's average: rl/(1k + rl) of the 1 V offset
b=$(awk '/^\.step/ { s++ } s == 3 && $1 == "vavg" { print $3 }' step.ip)
check "step rl=4k: average 0.8 V (got $b)" "b > 0.7995 && b < 0.8005" -v b="$b"
# LTspice's .step of a source's value and of a resistor: a divider, exact averages
printf 'step a source\nV1 in 0 1\nR1 in out 1k\nR2 out 0 1k\n.tran 1u 10u\n.step V1 list 1 3\n.meas tran va avg v(out)\n.end\n' >sv.cir
"$ipsim" -q -o sv.raw sv.cir >sv.ip 2>sv.err || bad "step V1: ipsim failed: $(head -2 sv.err)"
got=$(awk '$1 == "va" { printf "%s ", $3 }' sv.ip)
check "step V1 list 1 3: divider averages 0.5 and 1.5 (got $got)" "a == 0.5 && b == 1.5" -v a="${got%% *}" -v b="$(echo "$got" | cut -d' ' -f2)"
sed -i 's/^\.step V1 list 1 3/.step R2 1k 3k 1k/' sv.cir
"$ipsim" -q -o sv.raw sv.cir >sv.ip 2>sv.err || bad "step R2: ipsim failed: $(head -2 sv.err)"
got=$(awk '$1 == "va" { printf "%.6f ", $3 }' sv.ip)
check "step R2 1k 3k 1k: 1/2, 2/3, 3/4 (got $got)" "g == \"0.500000 0.666667 0.750000 \"" -v g="$got"
lib_summary
