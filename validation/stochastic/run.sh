#!/usr/bin/env bash
# run.sh -- collocation against Monte Carlo on a switching deck (not in CI:
# about 2 x 1000 runs of the rectifier, a few minutes on two cores).
#   rect_pcm.cir: netlists/rectifier6.cir with Rload uniform on 5.4 Ohm +-20%
#   1. collocation with 5 and 17 Gauss-Legendre points (order 4, 16)
#   2. Monte Carlo and Latin hypercube, 1000 samples each (seed 1)
#   3. compare.awk: PCM mean/std inside the sampling runs' 95% intervals
#   4. the figures: mean +- std of v(vdc), i(ldc), i(la) (PCM order 4), and MC
#   5. -j 1 against -j 2 on 200 MC samples: wall and CPU time
# Usage: validation/stochastic/run.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../../build}" && pwd)
out=${2:-/tmp/ipsim_stoch_validation}
mkdir -p "$out"
ipsim=$build/ipsim
deck=$here/rect_pcm.cir
sed 's/order=4/order=16/' "$deck" > "$out/pcm16.cir"
sed 's/sample_type=pcm order=4/sample_type=mc numsamples=1000 seed=1/' "$deck" > "$out/mc.cir"
sed 's/sample_type=pcm order=4/sample_type=lhs numsamples=1000 seed=1/' "$deck" > "$out/lhs.cir"
"$ipsim" -q -j 2 -o "$out/pcm4.csv" "$deck"
"$ipsim" -q -j 2 -o "$out/pcm4.raw" "$deck"
"$ipsim" -q -j 2 -o "$out/pcm16.csv" "$out/pcm16.cir"
"$ipsim" -q -j 2 -o "$out/mc.csv" "$out/mc.cir"
"$ipsim" -q -j 2 -o "$out/mc.raw" "$out/mc.cir"
"$ipsim" -q -j 2 -o "$out/lhs.csv" "$out/lhs.cir"
for ref in mc lhs; do
  for p in pcm4 pcm16; do
    echo "== $p against $ref (1000 samples), t >= 0.02 s"
    for s in 'v(vdc)' 'i(ldc)' 'i(la)'; do
      awk -F, -v from=0.02 -v sig="$s" -f "$here/compare.awk" "$out/$p.csv" "$out/$ref.csv"
    done
  done
done
"$ipsim" --plot "$out/rect_pcm.png" --signals 'v(vdc),i(ldc),i(la)' "$out/pcm4.raw"
"$ipsim" --plot "$out/rect_pcm_mc.png" --signals 'v(vdc),i(ldc)' "$out/pcm4.raw" "$out/mc.raw"
echo "figures: $out/rect_pcm.png $out/rect_pcm_mc.png"
# speed-up of -j 2 (the machine may be shared: compare CPU time too)
sed 's/numsamples=1000/numsamples=200/' "$out/mc.cir" > "$out/mc200.cir"
for j in 1 2; do
  /usr/bin/time -f "-j $j: %e s wall, %U s user + %S s sys (children included)" \
    "$ipsim" -q -j $j -o "$out/mc200_j$j.raw" "$out/mc200.cir"
done
cmp <(grep -av '^Date:' "$out/mc200_j1.raw") <(grep -av '^Date:' "$out/mc200_j2.raw") &&
  echo "-j 1 and -j 2 statistics: bitwise identical"
