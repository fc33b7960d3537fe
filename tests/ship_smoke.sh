#!/usr/bin/env bash
# ship_smoke.sh -- the main job's deck (netlists/ddg51.cir) runs and its parts talk to
# each other: 4 s of the ship with averaged cells at the nominal rotor resistance (no
# collocation), and the rail-out variant.  Checks against independent answers:
#  - momentum: (M + Ma) (U(2) - U(0)) = integral over 0..2 s of
#    2 (1 - t) Tp - R - R_AR, from the elements' own saved forces (within 0.5 %);
#  - the drives are down until 2 s (motor torque 0), then produce torque;
#  - the generator's regulator holds the bus at 4160 V (within 1 %);
#  - rail out: the out rail carries no current and the two others 1.5x the current of
#    a rail of the healthy IPS (within 2 %), as the paralleling control splits it.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs ship_smoke.sh "$@"
lib_tmpdir ship
shorten() { # the deck without collocation, 4 s, includes resolved from the source tree
  sed -e 's/^\.sampling/*.sampling/' -e 's/^\.options samples/*.options samples/' \
      -e 's/^\.tran 10m 110 uic/.tran 5m 4 uic/' -e "s#\.\./machines/#$src/machines/#" \
      -e 's/^+ v(s2) @np2\[thrust\]/+ v(s2) @np2[thrust] @x1.nctl[iqs3] @x2.nctl[iqs3]/' "$1" > "$2"
}

shorten "$src/netlists/ddg51.cir" "$tmp/ship.cir"
"$ipsim" -q "$tmp/ship.cir" -o "$tmp/ship.raw" || { echo "FAIL: ddg51.cir (4 s) exits $?"; exit 1; }
u0=$(val "$tmp/ship.raw" 0 0.005 'v(hull)'); u2=$(val "$tmp/ship.raw" 1.995 2 'v(hull)')
t1=$(val "$tmp/ship.raw" 0 2 '@np1[thrust]'); t2=$(val "$tmp/ship.raw" 0 2 '@np2[thrust]')
r=$(val "$tmp/ship.raw" 0 2 '@nh[resistance]'); f=$(val "$tmp/ship.raw" 0 2 '@nsea[force]')
m=$(awk 'BEGIN { print 8.3e6 + 0.415e6 }') # machines/ddg51_hull.lib ddg51_mass
lhs=$(awk -v m="$m" -v a="$u0" -v b="$u2" 'BEGIN { print m * (b - a) }')
rhs=$(awk -v t1="$t1" -v t2="$t2" -v r="$r" -v f="$f" 'BEGIN { print 2 * ((1 - 0.09) * (t1 + t2) - r - f) }')
check_say "momentum over 0-2 s: M dU = $lhs, integral of the forces = $rhs N s" \
  "(($lhs) - ($rhs)) ^ 2 < (0.005 * ($rhs)) ^ 2" "differ by more than 0.5 %"
te0=$(val "$tmp/ship.raw" 1 1.99 '@x1.nm[te]'); te4=$(val "$tmp/ship.raw" 3.9 4 '@x1.nm[te]')
check_say "motor down until 2 s (Te = $te0 N m), then on (Te = $te4 N m at 4 s)" \
  "$te0 == 0 && $te4 > 5e4" "expected 0 before 2 s and > 50 kN m at 4 s"
vt=$(val "$tmp/ship.raw" 3 4 '@x1.ngen[vt]')
check_say "bus held at 4160 V: $vt V" "$vt > 4118 && $vt < 4202" "off by more than 1 %"

shorten "$src/netlists/ddg51_rail_out.cir" "$tmp/out.cir"
"$ipsim" -q "$tmp/out.cir" -o "$tmp/out.raw" || { echo "FAIL: ddg51_rail_out.cir (4 s) exits $?"; exit 1; }
i13=$(val "$tmp/out.raw" 3.5 4 '@x1.nctl[iqs3]'); i11=$(val "$tmp/out.raw" 3.5 4 '@x1.nctl[iqs1]')
i21=$(val "$tmp/out.raw" 3.5 4 '@x2.nctl[iqs1]')
check_say "rail out: rail 3 iqs = $i13 A, rail 1 $i11 A = 1.5 x the healthy IPS's $i21 A" \
  "($i13) ^ 2 < 1 && (($i11) - 1.5 * ($i21)) ^ 2 < (0.02 * ($i11)) ^ 2" \
  "the paralleling control did not move the out rail's share"
[ "$fail" -eq 0 ] && echo "ship_smoke: all passed"
exit $((fail > 0))
