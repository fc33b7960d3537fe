#!/usr/bin/env bash
# validation/paper/variants.sh -- the topology variants of the ship, nominal rotor
# resistance (their .sampling commented out: the variants are about the topology):
# runs each for 110 s and prints the numbers of validation/paper/README.md.
#   bash validation/paper/variants.sh [BUILD_DIR] [--no-run]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=$here/out
mkdir -p "$out"
cd "$root/netlists"
if [ "${2:-}" != --no-run ]; then
  for v in ips_down ss7 rail_out; do
    sed -e 's/^\.sampling/*.sampling/' -e 's/^\.options samples/*.options samples/' \
      ddg51_$v.cir > "$out/zz_$v.cir"
    sed -i "s#\.\./machines/#$root/machines/#" "$out/zz_$v.cir"
    time "$build/ipsim" -q --stats "$out/zz_$v.cir" \
      -o "$out/ddg51_$v.raw"
    rm -f "$out/zz_$v.cir"
  done
fi
rs() { "$build/rawstat" "$1" --csv --from "$2" --to "$3" "$4" | tail -1 | cut -d, -f2; }
printf '%-10s %12s %12s %12s %12s %12s %12s\n' variant "U(30) m/s" "U(110) m/s" "Te1 N m" "Te2 N m" "w1 rad/s" "w2 rad/s"
for v in ips_down ss7 rail_out; do
  f=$out/ddg51_$v.raw
  printf '%-10s %12.4f %12.4f %12.0f %12.0f %12.3f %12.3f\n' "$v" "$(rs $f 29 30 'v(hull)')" \
    "$(rs $f 109 110 'v(hull)')" "$(rs $f 100 110 '@x1.nm[te]')" "$(rs $f 100 110 '@x2.nm[te]')" \
    "$(rs $f 100 110 'v(s1)')" "$(rs $f 100 110 'v(s2)')"
done
f=$out/ddg51_rail_out.raw
printf 'rail_out, IPS 1 at 100-110 s: rail 1 iqs %.2f A (command %.2f), rail 3 iqs %.4f A; IPS 2 rail 1 iqs %.2f A\n' \
  "$(rs $f 100 110 '@x1.nctl[iqs1]')" "$(rs $f 100 110 '@x1.nctl[iqsref1]')" "$(rs $f 100 110 '@x1.nctl[iqs3]')" \
  "$(rs $f 100 110 '@x2.nctl[iqs1]')"
f=$out/ddg51_ss7.raw
printf 'ss7: mean added resistance at t=0 %.0f N, slowly-varying min/max %.0f / %.0f N\n' \
  "$(rs $f 0 0.02 '@nsea[mean]')" "$("$build/rawstat" "$f" --csv '@nsea[force]' | tail -1 | cut -d, -f4)" \
  "$("$build/rawstat" "$f" --csv '@nsea[force]' | tail -1 | cut -d, -f5)"
