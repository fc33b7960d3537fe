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
plot() { "$ipsim" --plot "$here/$1" --signals "$2" --plot-window "$3" --plot-title "$4" "${@:5}"; }

plot fig4_ship.png "@nsea[force],v(hull),v(s1),@np1[thrust]" 0,110 \
  "Fig. 4: added resistance N, ship speed m/s, shaft rad/s, thrust N" "$raw"
plot fig5_generator.png "@x1.ngen[psiqs],@x1.ngen[psids],@x1.ngen[psikd],@x1.ngen[te],@x1.ngen[ifd]" 0,30 \
  "Fig. 5: generator psi_qs psi_ds psi_kd V s, Te N m, i_fd A" "$raw"
plot fig6_motor.png "@x1.nm[psir],@x1.nctl[iqs1],@x1.nctl[ids1],@x1.nm[te],@x1.nm[wrm]" 0,30 \
  "Fig. 6: motor |psi_r| V s, rail-1 iqs ids A (sync. frame), Te N m, w_rm rad/s" "$raw"
plot fig7_bus.png "@x1.ngen[vt],v(x1.p1),i(x1.ldc1),@x1.ngen[q]" 0,30 \
  "Fig. 7: bus V rms L-L, rail-1 link V, rectifier A, generator Q var" "$raw"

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
    "switching (2 kHz PWM) vs averaged cells, nominal rr" \
    --plot-labels "switching,averaged" "$out/ddg51_sw.raw" "$out/ddg51_avg_nominal.raw"
fi

# the plotter writes uncompressed PNGs (no zlib in the product); shrink them for the
# repository when python3 is there
if command -v python3 >/dev/null; then python3 "$here/pngz.py" "$here"/*.png; fi
