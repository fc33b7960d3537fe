#!/usr/bin/env bash
# validation/paper/run.sh -- the paper's figures (Prempraneerach et al. 2008, Figs. 4-7)
# redrawn from ipsim's runs of the ship, and the numbers of validation/paper/README.md.
#
#   bash validation/paper/run.sh [BUILD_DIR] [switching]
#
# 1. netlists/ddg51.cir: both IPSs with averaged cells, 110 s, the rotor resistance
#    uniform +-20 % by collocation (5 Gauss-Legendre points, -j 2): Figs. 4-7 as
#    mean +- std bands (about a minute a run on this machine: see the README).
# 2. with "switching": netlists/ddg51_switching.cir, 30 s in full switching detail at
#    the nominal rotor resistance (about half an hour), overlaid on the averaged mean.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
ipsim=$build/ipsim
out=$here/out
mkdir -p "$out"
cd "$root/netlists"

if [ ! -s "$out/ddg51_avg.raw" ] || [ ddg51.cir -nt "$out/ddg51_avg.raw" ]; then
  time "$ipsim" -j 2 --stats ddg51.cir -o "$out/ddg51_avg.raw"
fi
raw=$out/ddg51_avg.raw
# each figure as PNG (for the READMEs) and PDF (for a paper): axes carry the quantity and
# unit from the elements' signal tables; the mechanical nodes' voltages are speeds, so
# their labels are given (--plot-ylabels; an empty item keeps the automatic label)
plot() {
  for ext in png pdf; do
    "$ipsim" --plot "$here/${1%.png}.$ext" --signals "$2" --plot-window "$3" --plot-title "$4" "${@:5}"
  done
}
band="mean ± std over the rotor resistance ±20 %"
plot fig4_ship.png "@nsea[force],v(hull),v(s1),@np1[thrust]" 0,110 \
  "Fig. 4: the ship in a head sea, motor 1 (${band})" \
  --plot-ylabels ",ship speed (m/s),shaft speed (rad/s)," "$raw"
plot fig5_generator.png "@x1.ngen[psiqs],@x1.ngen[psids],@x1.ngen[psikd],@x1.ngen[te],@x1.ngen[ifd]" 0,30 \
  "Fig. 5: generator of IPS 1 (${band})" "$raw"
plot fig6_motor.png "@x1.nm[psir],@x1.nctl[iqs1],@x1.nctl[ids1],@x1.nm[te],@x1.nm[wrm]" 0,30 \
  "Fig. 6: propulsion motor of IPS 1 and its controller, rail 1 (${band})" "$raw"
plot fig7_bus.png "@x1.ngen[vt],v(x1.p1),i(x1.ldc1),@x1.ngen[q]" 0,30 \
  "Fig. 7: bus of IPS 1, rail-1 dc link and rectifier (${band})" \
  --plot-ylabels "bus voltage rms line-to-line (V),rail-1 dc link (V),rectifier current (A)," "$raw"

if [ "${2:-}" = switching ]; then
  if [ ! -s "$out/ddg51_sw.raw" ] || [ ddg51_switching.cir -nt "$out/ddg51_sw.raw" ]; then
    time "$ipsim" --stats ddg51_switching.cir -o "$out/ddg51_sw.raw"
  fi
  # the averaged deck at the same (nominal) rotor resistance, 30 s, for the comparison
  if [ ! -s "$out/ddg51_avg_nominal.raw" ] || [ ddg51.cir -nt "$out/ddg51_avg_nominal.raw" ]; then
    sed -e 's/^\.sampling/*.sampling/' -e 's/^\.options samples/*.options samples/' \
      -e 's/^\.tran 10m 110 uic/.tran 2m 30 uic/' -e "s#\.\./machines/#$root/machines/#" \
      ddg51.cir > "$out/zz_nominal.cir"
    "$ipsim" -q --stats "$out/zz_nominal.cir" -o "$out/ddg51_avg_nominal.raw"
    rm -f "$out/zz_nominal.cir"
  fi
  plot fig6_motor_switching.png "@x1.nm[te],@x1.nm[psir],@x1.nm[wrm],v(x1.p1),i(x1.ldc1)" 0,30 \
    "Motor of IPS 1: switching (2 kHz PWM) against averaged cells, nominal rotor resistance" \
    --plot-ylabels ",,,rail-1 dc link (V),rectifier current (A)" \
    --plot-labels "switching,averaged" "$out/ddg51_sw.raw" "$out/ddg51_avg_nominal.raw"
fi
