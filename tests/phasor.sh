#!/usr/bin/env bash
# phasor.sh — the dynamic-phasor ac network (.options phasor=F / --phasor F,
# src/analysis/phasor.c) against the instantaneous network on the same decks.
#
# 1. tests/phasor/rl_switch_on.cir: R, L, C and SIN sources only, a source switched on
#    at 50 ms (a dc-offset transient).  The envelope equations are exact, so the
#    phasor run's instantaneous waveforms must match a tight (reltol 1e-6)
#    instantaneous run within 2e-5 RMS relative, transient window included.
# 2. tests/phasor/gen_filter.cir: the ship's generator + exciter + harmonic filter + a
#    resistive load, +5 % voltage-reference step: terminal voltage, field current,
#    reactive power within 1e-4, active power and torque within 1e-3 RMS relative,
#    the bus voltage v(sa) (instantaneous, reconstructed) within 1e-4; and the phasor
#    run takes at least 4x fewer steps (the point of it).
# 3. Errors: a diode on the phasor network is refused with the element's name.
# 4. The main job's ship (phasor network, rotor-frame motors) against the instantaneous
#    network with stationary-frame motors (below).
# 5. The rail with averaged H-bridge cells on the phasor network (below).
#
# Usage: phasor.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs phasor.sh "$@"
lib_tmpdir ph

d=$src/tests/phasor
sed 's/^\.tran/.options reltol=1e-6\n.tran/' "$d/rl_switch_on.cir" >"$d/.rl_tight.cir"
run_raw rl_abc "$d/.rl_tight.cir"
rm -f "$d/.rl_tight.cir"
run_raw rl_ph "$d/rl_switch_on.cir" --phasor 60
echo "rl_switch_on: instantaneous (reltol 1e-6) $(steps rl_abc) steps, phasor $(steps rl_ph) steps"
rms_close rl_abc rl_ph 2e-5 'v(b)' 'i(l1)' 'v(c)'

run_raw gf_abc "$d/gen_filter.cir"
run_raw gf_ph "$d/gen_filter.cir" --phasor 60
sa=$(steps gf_abc)
sp=$(steps gf_ph)
echo "gen_filter: instantaneous $sa steps, phasor $sp steps"
rms_close gf_abc gf_ph 1e-4 '@ngen[vt]' '@ngen[ifd]' '@ngen[q]' 'v(sa)' 'i(xf.l5a)'
rms_close gf_abc gf_ph 1e-3 '@ngen[p]' '@ngen[te]'
awk -v a="$sa" -v p="$sp" 'BEGIN { exit !(p > 0 && a >= 4 * p) }' || bad "gen_filter: phasor $sp steps, not 4x fewer than $sa"

# 4. the ship as the main job runs it (netlists/ddg51.cir: averaged cells, phasor network,
#    motors in the rotor frame, reltol 1e-5) against the same ship with the instantaneous
#    network and stationary-frame motors, 0-6 s at the nominal rotor resistance (the
#    drives start at 2 s): two formulations that share no integration path for the
#    network or the machines.
mkdir -p "$tmp/machines"
cp "$src"/machines/*.lib "$tmp/machines/"
sed -i 's/^+ a14 b14 a15 b15 shaft im19mw rr={rr}$/& frame=stationary/' "$tmp/machines/ips.lib"
grep -q 'frame=stationary' "$tmp/machines/ips.lib" || bad "ship: could not set frame=stationary in ips.lib"
ship() { # NAME SED-EXPR
  sed -e 's/^\.sampling/*.sampling/' -e 's/^\.options samples/*.options samples/' \
    -e 's/^\.tran 10m 110 uic/.tran 5m 6 uic/' -e "$2" "$src/netlists/ddg51.cir" >"$tmp/$1.cir"
}
ship ship_ph "s#\.\./machines/#$src/machines/#"
ship ship_abc "s#\.\./machines/#$tmp/machines/#; s/ phasor=60 / /"
grep -q ' phasor=60 ' "$tmp/ship_abc.cir" && bad "ship: the instantaneous deck still has phasor=60"
run_raw ship_ph "$tmp/ship_ph.cir"
run_raw ship_abc "$tmp/ship_abc.cir"
echo "ship 0-6 s: instantaneous stationary $(steps ship_abc) steps, phasor rotor-frame $(steps ship_ph) steps"
rms_close ship_abc ship_ph 5e-5 '@x1.nm[te]' '@x1.nm[psir]' 'v(x1.p1)' '@x1.ngen[p]' '@x1.ngen[vt]' 'v(s1)' 'v(hull)'
sa=$(steps ship_abc)
sp=$(steps ship_ph)
awk -v a="$sa" -v p="$sp" 'BEGIN { exit !(p > 0 && a >= 4 * p) }' || bad "ship: phasor rotor-frame $sp steps, not 4x fewer than $sa"

# 5. netlists/rail_cells.cir (the paper's rail as cells: a bridge6 and five H-bridge cells
#    with 60 Hz references on RL loads), 1 s, averaged: with --phasor 60 the H-bridges'
#    ac sides and duties are envelopes too (hbridge.c) and every state is constant in
#    steady state.  Against the instantaneous averaged run, from 0.3 s (the two start
#    differently: the phasor network at its w0 steady state): within 2e-5 RMS, and at
#    least 5x fewer steps.
sed -e 's/^\.tran .*/.tran 1m 1 0 uic/' -e "s#\.\./machines/#$src/machines/#" \
  "$src/netlists/rail_cells.cir" >"$tmp/rail.cir"
run_raw rail_abc "$tmp/rail.cir" --fidelity average
run_raw rail_ph "$tmp/rail.cir" --fidelity average --phasor 60
sa=$(steps rail_abc)
sp=$(steps rail_ph)
echo "rail_cells 1 s averaged: instantaneous $sa steps, phasor $sp steps"
RMS_FROM=0.3 rms_close rail_abc rail_ph 2e-5 'v(vdc)' 'i(ldc)' 'i(vs1)' 'i(vs4)' '@n4[vab]' '@n1[idc]'
awk -v a="$sa" -v p="$sp" 'BEGIN { exit !(p > 0 && a >= 5 * p) }' || bad "rail: phasor $sp steps, not 5x fewer than $sa"
# an averaged H-bridge with the vt drop has no envelope form: a clear error naming it
sed 's/^\.model \(.*\) hbridge (\(.*\))/.model \1 hbridge (\2 vt=1)/' "$tmp/rail.cir" >"$tmp/rail_vt.cir"
if "$ipsim" -q --fidelity average --phasor 60 -o "$tmp/rv.raw" "$tmp/rail_vt.cir" 2>"$tmp/rv.err"; then
  bad "an averaged H-bridge with vt > 0 was accepted on the phasor network"
elif ! grep -q "the device drop vt (set vt=0) has no envelope form" "$tmp/rv.err"; then
  bad "hbridge vt error message: $(cat "$tmp/rv.err")"
fi

# a diode on the ac network has no envelope form: a clear error naming it
cat >"$tmp/diode.cir" <<'DECK'
* diode on a phasor network
V1 a 0 SIN(0 100 60)
R1 a b 1
D1 b 0 dm
.model dm d
.tran 1m 10m
.end
DECK
if "$ipsim" -q --phasor 60 -o "$tmp/d.raw" "$tmp/diode.cir" 2>"$tmp/d.err"; then
  bad "a diode on the phasor network was accepted"
elif ! grep -q "d1: touches node 'b' of the phasor ac network" "$tmp/d.err"; then
  bad "diode error message: $(cat "$tmp/d.err")"
fi
[ "$fail" -eq 0 ] && echo "phasor: all checks passed"
exit $((fail > 0))
