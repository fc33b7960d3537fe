#!/usr/bin/env bash
# bridge6.sh — the six-pulse diode-bridge cell (src/elements/bridge6.c) at both fidelities.
#
# 1. Switching fidelity against the discrete bridge: netlists/rectifier6.cir (six D cards
#    whose model is given INOM=100: the single-line law the cell uses,
#    three L and three R cards) and netlists/rectifier6_cell.cir (one bridge6 cell with
#    ls=0.5m rp=1k and the same diode law) must give the same averages and RMS of v(vdc),
#    i(ldc) and the phase-a current to 1e-6 relative, with the same number of steps and
#    events (they solve the same equations; only the unknowns' order differs).  The same
#    with ls=0: the cell's diodes on the discrete deck's pa, pb, pc nodes.
# 2. Average fidelity (the classical AVM with commutation overlap) on a stiff 4160 V source:
#    - zero events; avg v(vdc) within 1 % of the switching run's and of the textbook
#        Vdc = 1.35 V_LL - (3/pi) w Ls Id - 2 (Vf + Ron Id)
#      (Vf, Ron: the tangent of the exponential at INOM, computed here independently);
#    - the source current's fundamental (Fourier over the 6 whole periods of the window,
#      trapezoidal on the 10 us grid, against va = sin(wt)): magnitude within 1 % of the
#      switching run's; phasor difference |I1avm - I1sw| / |I1sw| within 1.5 % with the
#      3 mH dc inductor (12 % p-p ripple on Id, which the AVM's flat-Id formulas do not
#      see) and within 0.5 % with 30 mH (tests/analytic/rectifier_stiff_cell.cir);
#      displacement angle within 0.75 deg resp. 0.2 deg;
#    - negative control: the displacement angle is more than 10 deg (a model without the
#      overlap's reactive current would have ~0) and the switching current's RMS exceeds
#      its fundamental's by > 2 % (harmonics), the AVM's by < 0.1 %.
# 3. Blocking: the dc link precharged to 6500 V (above the 5616 V rectified emf) with a
#    100 Ohm bleeder: the average model blocks and conducts again (exactly 2 events) and
#    ends within 0.5 % of the switching run's dc voltage.
#
# Usage: bridge6.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs bridge6.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir b6
avg() { "$rawstat" "$tmp/$1.raw" --from "$3" --to "$4" "$2" | awk '{ print $2 }'; }
rms() { "$rawstat" "$tmp/$1.raw" --from "$3" --to "$4" "$2" | awk '{ print $3 }'; }
# fund NAME COLUMN FROM TO: "magnitude angle_deg a b" of the 60 Hz fundamental
fund() {
  awk -F, -v from="$3" -v to="$4" -v name="$2" 'BEGIN { pi = atan2(0, -1); w = 2 * pi * 60 }
    NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) col = i; next }
    $1 >= from - 1e-9 && $1 <= to + 1e-9 {
      t = $1; x = $col
      if (n++) { dt = t - tp; a += 0.5 * dt * (x * sin(w * t) + xp * sin(w * tp))
                 b += 0.5 * dt * (x * cos(w * t) + xp * cos(w * tp)) }
      tp = t; xp = x }
    END { a *= 2 / (to - from); b *= 2 / (to - from)
          printf "%.6f %.6f %.6f %.6f\n", sqrt(a * a + b * b), atan2(b, a) * 180 / pi, a, b }' "$tmp/$1.csv"
}

# --- 1. switching cell == discrete bridge --------------------------------------------
# the cell's diodes are diode.c's single line (the tangent at INOM, el_diode_line); a D
# card takes that law when its model names INOM (without it, the multi-segment curve)
sed -e 's/^\.model dpwr D(IS=1e-12 N=1 RS=1m)/.model dpwr D(IS=1e-12 N=1 RS=1m INOM=100)/' \
  "$src/netlists/rectifier6.cir" >"$tmp/disc.cir"
grep -q 'INOM=100' "$tmp/disc.cir" || bad "rectifier6.cir: its .model dpwr line changed; fix the sed above"
run_raw_csv disc "$tmp/disc.cir" || exit 1
run_raw_csv cell "$src/netlists/rectifier6_cell.cir" || exit 1
if "$rawstat" --compare "$tmp/disc.raw" "$tmp/cell.raw" --from 0.1 --to 0.2 --tol 1e-6 \
  'v(vdc)' 'i(ldc)' >"$tmp/cmp.txt"; then ok; else bad "cell vs discrete: $(cat "$tmp/cmp.txt")"; fi
for q in avg rms; do
  d=$($q disc 'i(la)' 0.1 0.2) c=$($q cell '@nbr[ia]' 0.1 0.2)
  check "cell vs discrete: $q phase-a current $c vs $d" "((c - d) < 0 ? d - c : c - d) <= 1e-6 * 800" -v c="$c" -v d="$d"
done
for s in steps events; do
  d=$(stats_count disc $s) c=$(stats_count cell $s)
  if [ -n "$d" ] && [ "$d" = "$c" ]; then ok; else bad "cell vs discrete: $s $c vs $d"; fi
done
echo "switching cell vs discrete six-diode bridge: $(stats_count cell steps) steps, $(stats_count cell events) events each; $(tr '\n' ' ' <"$tmp/cmp.txt")"
# ls = 0: the cell on the discrete deck's diode nodes, La/Rpa left in the netlist
sed -e '/^D[1-6] /d' -e 's/^Ldc /Nbr pa pb pc p 0 brx\nLdc /' \
  -e 's/^\.model dpwr.*/&\n.model brx bridge6 (is=1e-12 n=1 rs=1m)/' \
  "$tmp/disc.cir" >"$tmp/cell0.cir"
run_raw_csv cell0 "$tmp/cell0.cir" || exit 1
if "$rawstat" --compare "$tmp/disc.raw" "$tmp/cell0.raw" --from 0.1 --to 0.2 --tol 1e-6 \
  'v(vdc)' 'i(ldc)' 'i(la)' >"$tmp/cmp0.txt"; then ok; else bad "ls=0 cell vs discrete: $(cat "$tmp/cmp0.txt")"; fi
if [ "$(stats_count disc events)" = "$(stats_count cell0 events)" ]; then ok; else bad "ls=0 cell: $(stats_count cell0 events) events vs $(stats_count disc events)"; fi

# --- 2. average fidelity -------------------------------------------------------------
VPK=3396.6 F=60 LS=0.5e-3 IS=1e-12 N=1 RS=1e-3 INOM=100
avm_case() { # avm_case LABEL DECK FROM TO PHASOR_TOL ANGLE_TOL
  local label=$1 deck=$2 from=$3 to=$4 ptol=$5 atol=$6
  run_raw_csv "${label}_sw" "$deck" --fidelity switching || return
  run_raw_csv "${label}_av" "$deck" --fidelity average || return
  local ev
  ev=$(stats_count "${label}_av" events)
  if [ "$ev" = 0 ]; then ok; else bad "$label average: $ev events, want 0"; fi
  local vs va id
  vs=$(avg "${label}_sw" 'v(vdc)' "$from" "$to")
  va=$(avg "${label}_av" 'v(vdc)' "$from" "$to")
  id=$(avg "${label}_av" 'i(ldc)' "$from" "$to")
  local pred
  pred=$(awk -v id="$id" -v vpk=$VPK -v f=$F -v ls=$LS -v is=$IS -v n=$N -v rs=$RS -v inom=$INOM 'BEGIN {
      pi = atan2(0, -1); vt = 0.025864186; h = 1e-3
      vp = n * vt * log(1 + (inom + h) / is) + rs * (inom + h)
      vm = n * vt * log(1 + (inom - h) / is) + rs * (inom - h)
      v0 = n * vt * log(1 + inom / is) + rs * inom
      ron = (vp - vm) / (2 * h); vf = v0 - ron * inom
      printf "%.4f", 3 * sqrt(2) / pi * vpk * sqrt(1.5) - 3 / pi * 2 * pi * f * ls * id - 2 * (vf + ron * id) }')
  check "$label: avg Vdc $va (average) vs $vs (switching) not within 1 %" "(va - vs) ^ 2 <= (0.01 * vs) ^ 2" -v va="$va" -v vs="$vs"
  check "$label: avg Vdc $va (average) vs formula $pred not within 1 %" "(va - p) ^ 2 <= (0.01 * p) ^ 2" -v va="$va" -v p="$pred"
  local fs fa
  fs=$(fund "${label}_sw" '@nbr[ia]' "$from" "$to")
  fa=$(fund "${label}_av" '@nbr[ia]' "$from" "$to")
  set -- $fs $fa
  local ms=$1 as=$2 xs=$3 ys=$4 ma=$5 aa=$6 xa=$7 ya=$8
  check "$label: |I1| $ma (average) vs $ms (switching) not within 1 %" "(ma - ms) ^ 2 <= (0.01 * ms) ^ 2" -v ma="$ma" -v ms="$ms"
  check "$label: phasor difference above $ptol" "sqrt((xa - xs) ^ 2 + (ya - ys) ^ 2) <= $ptol * ms" \
    -v xa="$xa" -v xs="$xs" -v ya="$ya" -v ys="$ys" -v ms="$ms"
  check "$label: angle $aa (average) vs $as (switching) deg not within $atol" "(aa - as) ^ 2 <= $atol ^ 2" -v aa="$aa" -v as="$as"
  check "$label: displacement angle $aa deg not lagging by > 10 deg" "aa < -10 && as < -10" -v aa="$aa" -v as="$as"
  local rs_ ra_
  rs_=$(rms "${label}_sw" '@nbr[ia]' "$from" "$to")
  ra_=$(rms "${label}_av" '@nbr[ia]' "$from" "$to")
  check "$label: switching RMS $rs_ vs fundamental $ms: no harmonics?" "r > 1.02 * m / sqrt(2)" -v r="$rs_" -v m="$ms"
  check "$label: average RMS $ra_ vs fundamental $ma: not sinusoidal" "(r - m / sqrt(2)) ^ 2 <= (1e-3 * r) ^ 2" -v r="$ra_" -v m="$ma"
  echo "$label: Vdc avg $va V (AVM) / $vs V (switching) / $pred V (formula); I1 $ma A at $aa deg (AVM)" \
    "/ $ms A at $as deg (switching); events $(stats_count "${label}_av" events) / $(stats_count "${label}_sw" events);" \
    "steps $(stats_count "${label}_av" steps) / $(stats_count "${label}_sw" steps)"
}
avm_case rect6 "$src/netlists/rectifier6_cell.cir" 0.1 0.2 0.015 0.75
avm_case stiff "$src/tests/analytic/rectifier_stiff_cell.cir" 0.15 0.25 0.005 0.2

# --- 3. blocking ---------------------------------------------------------------------
sed -e 's/IC=5400/IC=6500/' -e 's/^Rload.*/&\nRsn p 0 100/' "$src/netlists/rectifier6_cell.cir" >"$tmp/blk.cir"
if run_raw_csv blk_sw "$tmp/blk.cir" --fidelity switching && run_raw_csv blk_av "$tmp/blk.cir" --fidelity average; then
  ev=$(stats_count blk_av events)
  if [ "$ev" = 2 ]; then ok; else bad "blocking: $ev events in average mode, want 2 (block, conduct)"; fi
  vs=$(avg blk_sw 'v(vdc)' 0.15 0.2) va=$(avg blk_av 'v(vdc)' 0.15 0.2)
  check "blocking: final Vdc $va vs $vs" "(va - vs) ^ 2 <= (0.005 * vs) ^ 2" -v va="$va" -v vs="$vs"
  echo "blocking start: $ev events (average), Vdc $va V vs $vs V (switching)"
fi

lib_summary
