#!/usr/bin/env bash
# switch_osc.sh — ngspice's switch ring oscillator (tests/switch_osc/switch-oscillators.cir,
# ngspice's examples/p-to-n-examples, 17 inverters of SW switches) and why ipsim was "4-5 %
# off" it.  The oscillation period, from the interpolated rising 1.5 V crossings of
# v(osc_out) over 10..80 ns:
#   - ngspice at the deck's own settings is ~3 % faster than at small steps: its switches
#     change state inside the time step in which the control crosses the threshold, so
#     the new conductance acts from the start of that step -- every transition early by
#     up to a step (a converged ngspice: .tran ... tmax 0.5p);
#   - ipsim locates each crossing (root finding) and must agree with the converged
#     ngspice within 0.5 %; its period must differ from ngspice's default-step one by more
#     than 2 % (else this explanation is wrong);
#   - the deck's tstep (10 ns) is ipsim's output grid: 9 points over a 4.5 ns oscillation,
#     so averages taken from that rawfile are meaningless; the comparison runs ipsim with
#     tstep 10p (the deck otherwise unchanged), and the supply current's average must
#     agree with the converged ngspice's within 1 %.
#
# Usage: switch_osc.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs switch_osc.sh "$@"
lib_need "$ipsim" "$rawstat"
command -v ngspice >/dev/null 2>&1 || { echo "SKIP: ngspice not found"; exit 0; }
lib_tmpdir swosc
deck=$src/tests/switch_osc/switch-oscillators.cir
# ngspice: write the data from its own .control block
ng_deck() { # ng_deck TRAN_LINE OUT
  sed -e "s/^\.tran 10n 80n 50p ;.*/$1/" -e "s|^run\$|run\nwrdata $2 v(osc_out) i(vmeasure)|" \
    -e '/^plot/d' -e '/^rusage/d' "$deck"
}
ng_deck ".tran 10n 80n 50p" "$tmp/ng_def.txt" >"$tmp/ng_def.cir"
ng_deck ".tran 10p 80n 0 0.5p" "$tmp/ng_fine.txt" >"$tmp/ng_fine.cir"
for r in def fine; do # (ngspice -b exits 1 after a .control run: judge by its output)
  (cd "$tmp" && timeout 120 ngspice -b "ng_$r.cir" >"ng_$r.log" 2>&1)
  [ -s "$tmp/ng_$r.txt" ] || { bad "ngspice ($r) failed: $(tail -3 "$tmp/ng_$r.log")"; exit 1; }
done
sed -e 's/^\.tran 10n 80n 50p ;.*/.tran 10p 80n 50p/' "$deck" >"$tmp/ip.cir"
(cd "$tmp" && timeout 120 "$ipsim" -q -o ip.csv ip.cir) || { bad "ipsim failed"; exit 1; }
(cd "$tmp" && timeout 120 "$ipsim" -q -o deck.raw "$deck") || { bad "ipsim failed on the deck unchanged"; exit 1; }
# period: mean spacing of the rising 1.5 V crossings (linear interpolation) in 10..80 ns
period() { # period FILE SEP COLUMN
  awk -F"$2" -v col="$3" 'NR == 1 && $1 !~ /^ *[0-9]/ { next }
    { t = $1 + 0; v = $col + 0
      if (t >= 10e-9 && n && pv < 1.5 && v >= 1.5) { tc = pt + (1.5 - pv) * (t - pt) / (v - pv); if (!c++) t1 = tc; tl = tc }
      pt = t; pv = v; n++ }
    END { if (c < 3) print "nan"; else printf "%.6e\n", (tl - t1) / (c - 1) }' "$1"
}
pcol=$(head -1 "$tmp/ip.csv" | tr ',' '\n' | grep -n '^v(osc_out)$' | cut -d: -f1)
p_fine=$(awk '{ $1 = $1; print }' "$tmp/ng_fine.txt" | period /dev/stdin ' ' 2)
p_ip=$(period "$tmp/ip.csv" , "$pcol")
p_def=$(awk '{ $1 = $1; print }' "$tmp/ng_def.txt" | period /dev/stdin ' ' 2)
echo "period: ngspice default step $p_def s, ngspice tmax 0.5p $p_fine s, ipsim $p_ip s"
check_say "ipsim's period within 0.5 % of the converged ngspice's" \
  "($p_ip - $p_fine) / $p_fine < 0.005 && ($p_fine - $p_ip) / $p_fine < 0.005" "$p_ip vs $p_fine"
check_say "ngspice's default-step period is > 2 % shorter (the timestep effect)" \
  "($p_ip - $p_def) / $p_ip > 0.02" "$p_def vs $p_ip"
# supply current: ipsim (fine grid) against the converged ngspice, average over 10..80 ns
icol=$(head -1 "$tmp/ip.csv" | tr ',' '\n' | grep -n '^i(vmeasure)$' | cut -d: -f1)
avg() { # avg FILE SEP COLUMN: trapezoidal average over 10..80 ns
  awk -F"$2" -v col="$3" '{ $1 = $1 } NR == 1 && $1 !~ /^[0-9]/ { next }
    { t = $1 + 0; v = $col + 0; if (t >= 10e-9 && n && pt >= 10e-9) s += 0.5 * (v + pv) * (t - pt)
      if (t >= 10e-9 && !t0) t0 = t; pt = t; pv = v; n++ }
    END { printf "%.6e\n", s / (pt - t0) }' "$1"
}
i_ip=$(avg "$tmp/ip.csv" , "$icol") i_fine=$(avg "$tmp/ng_fine.txt" ' ' 4)
echo "average supply current 10..80 ns: ngspice tmax 0.5p $i_fine A, ipsim $i_ip A"
check_say "supply current within 1 % of the converged ngspice's" \
  "($i_ip - $i_fine) / $i_fine < 0.01 && ($i_fine - $i_ip) / $i_fine < 0.01" "$i_ip vs $i_fine"
pts=$(awk '/^No. Points:/ { print $3 }' "$tmp/deck.raw" 2>/dev/null | head -1)
echo "the deck unchanged: ipsim writes ${pts:-?} points (tstep 10 ns)"
lib_summary
