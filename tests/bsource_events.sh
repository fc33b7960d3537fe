#!/usr/bin/env bash
# bsource_events.sh — a B source's comparison is an event located at the exact crossing.
# A ramp v(r) = t / 1 ms is compared with 0.3137 V, so the crossing is at 0.3137 ms:
#   1. Bi: I = (v(r) > 0.3137) ? 1m : 0 into 1 uF: v(c) at 1 ms = 1 mA (1 - 0.3137) ms / 1 uF
#      = 0.6863 V;
#   2. the comparator (B, V form) opens an S switch (RON 1 mOhm) that shunts a 1 mA source
#      across 1 uF: the same 0.6863 V (+1 uV, the switch's drop before the crossing).
# Both to 1e-5 relative (7 ns of the crossing); the output grid (50 us) does not contain the
# crossing, so an evaluation on the grid or at IDA's step ends would miss it by microseconds.
#
# Usage: bsource_events.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs bsource_events.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir bsev
cat >"$tmp/i.cir" <<'DECK'
B comparator as a current
Vr r 0 PWL(0 0 1m 1)
Bi 0 c I = (v(r) > 0.3137) ? 1m : 0
C1 c 0 1u IC=0
.tran 50u 1m uic
.end
DECK
cat >"$tmp/s.cir" <<'DECK'
B comparator driving a switch
Vr r 0 PWL(0 0 1m 1)
Bcmp g 0 V = v(r) > 0.3137 ? 0 : 1
I1 0 c 1m
S1 c 0 g 0 swm
.model swm SW(RON=1m ROFF=1e12 VT=0.5)
C1 c 0 1u IC=0
.tran 50u 1m uic
.end
DECK
for d in i s; do
  run_raw "$d" "$tmp/$d.cir" || continue
  v=$("$rawstat" "$tmp/$d.raw" --from 0.99e-3 --to 1e-3 'v(c)' | awk '{ print $5 }')
  want=$([ $d = i ] && echo 0.6863 || echo 0.686301)
  check_say "$d: v(c) at 1 ms = $v V, want $want V" "($v - $want) / $want < 1e-5 && ($want - $v) / $want < 1e-5" "$v"
done
lib_summary
