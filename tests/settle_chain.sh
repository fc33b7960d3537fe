#!/usr/bin/env bash
# settle_chain.sh — the solver's settle loop on an event that needs many
# passes, and its errors (issue 19: SETTLE_MAX 64 -> 3 passed every test).
#   1. tests/settle/diode_chain.cir: one event (S1 closing at 0.5 ms) whose
#      settling hands the current down a chain of 40 diodes, one per pass.
#      It must run (exit 0), report 1 event and at least 41 settle passes,
#      and settle at the analytic state: v(n40) = 10 (100 - 40 x 0.7) /
#      (10.01 + 40 x 0.01) = 69.1643 V within 1e-4 (the 1 Mohm shunts take
#      1e-4 of it), 0 V before the event.
#   2. the errors that must still fire: a switch on its own terminal voltage
#      without hysteresis (tests/bad/selfswitch.cir: "no consistent switching
#      state", exit 2) and the chattering stop (tests/bad/chatter.cir:
#      "chattering: 10000 switching events", exit 2).
#
# Usage: settle_chain.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs settle_chain.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir settle

run_raw chain "$src/tests/settle/diode_chain.cir" && ok
ev=$(stats_count chain events)
sp=$(grep -o "[0-9]* settle passes" "$tmp/chain.stats" | awk '{ print $1 }')
check "events '$ev', want 1" 'e == 1' -v e="$ev"
check "settle passes '$sp', want >= 41 (one per diode, and the switch)" 's + 0 >= 41' -v s="$sp"
v=$(val "$tmp/chain.raw" 0.9m 1m "v(n40)")
v0=$(val "$tmp/chain.raw" 0.1m 0.4m "v(n40)")
check "v(n40) '$v' after the event, want 69.1643 within 1e-4" \
  'v - 69.1643 < 1e-4 * 69.1643 && 69.1643 - v < 1e-4 * 69.1643' -v v="$v"
check "v(n40) '$v0' before the event, want 0" 'v < 1e-3 && -v < 1e-3' -v v="$v0"
echo "diode chain: $ev event, $sp settle passes, v(n40) = $v V (analytic 69.1643)"

for d in "selfswitch.cir:no consistent switching state" "chatter.cir:chattering: 10000 switching events"; do
  deck=${d%%:*} frag=${d#*:}
  timeout 60 "$ipsim" -q -o "$tmp/bad.raw" "$src/tests/bad/$deck" >/dev/null 2>"$tmp/bad.err"
  rc=$?
  [ "$rc" -eq 2 ] && ok || bad "$deck: exit $rc, want 2: $(head -2 "$tmp/bad.err")"
  grep -qF "$frag" "$tmp/bad.err" && ok || bad "$deck: no '$frag': $(head -2 "$tmp/bad.err")"
done
lib_summary
