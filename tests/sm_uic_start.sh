#!/usr/bin/env bash
# sm_uic_start.sh — a synchronous machine's steady-state start (init=1) with
# `uic` and an inductive load whose inductors have no IC= (issue 19: it
# failed at t = 0 with IDA_ERR_FAIL).  netlists/gen_rl_load.cir with its
# load inductors' IC= removed must run, say for each inductor that it was
# started at the machine's phase current (the values gen_rl_load.cir gives
# by hand: 4121.74, -4738.02, 616.278 A), and give the same waveforms as the
# deck with IC= (torque and i(la) within 1e-6).  An inductor that is not in
# series with a stator terminal (behind a node with a capacitor to ground)
# is left at 0 A, without a word.
#
# Usage: sm_uic_start.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs sm_uic_start.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir smuic

lib=$src/machines
sed -e "s#\.\./machines#$lib#" "$src/netlists/gen_rl_load.cir" >"$tmp/ic.cir"
sed -e 's/ IC=[-0-9.e+]*//' "$tmp/ic.cir" >"$tmp/noic.cir"
grep -q "IC=" "$tmp/noic.cir" && { bad "could not remove the IC= values"; lib_summary; exit; }
"$ipsim" -q -o "$tmp/ic.raw" "$tmp/ic.cir" 2>"$tmp/ic.err" || bad "the IC= deck fails: $(head -2 "$tmp/ic.err")"
if "$ipsim" -o "$tmp/noic.raw" "$tmp/noic.cir" >/dev/null 2>"$tmp/noic.err"; then ok; else
  bad "the deck without IC= fails: $(grep -v '^t =' "$tmp/noic.err" | head -2)"
fi
for w in "la: no IC=; started at 4121.74 A, the current of ngen phase a" \
         "lb: no IC=; started at -4738.02 A, the current of ngen phase b" \
         "lc: no IC=; started at 616.278 A, the current of ngen phase c"; do
  grep -qF "$w" "$tmp/noic.err" && ok || bad "no warning '$w'"
done
"$rawstat" --compare "$tmp/ic.raw" "$tmp/noic.raw" --tol 1e-6 "@ngen[te]" "i(la)" "i(lc)" >"$tmp/cmp.txt" &&
  ok || bad "without IC= the run differs: $(cat "$tmp/cmp.txt")"
# a capacitor at the node between Ra and La: not a series path, not touched
sed -e 's/^Ra a ma/Cx ma 0 1u\nRa a ma/' "$tmp/noic.cir" >"$tmp/cap.cir"
"$ipsim" -o "$tmp/cap.raw" "$tmp/cap.cir" >/dev/null 2>"$tmp/cap.err"
grep -q "la: no IC=" "$tmp/cap.err" && bad "la started through a node with a capacitor" || ok
grep -q "lb: no IC=" "$tmp/cap.err" && ok || bad "lb (a series path) not started: $(head -2 "$tmp/cap.err")"
lib_summary
