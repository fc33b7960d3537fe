#!/usr/bin/env bash
# im_decks.sh -- the induction-machine decks of netlists/ run and give the numbers
# their comments promise: im3hp_freeaccel.cir ends at synchronous speed (188.4956
# rad/s, within 1e-4), im15_fixedspeed.cir holds the equivalent circuit's torque
# 110,795 N m and 270.41 A rms per phase (0.5 %).
# Usage: im_decks.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs im_decks.sh "$@"
lib_tmpdir im
cd "$src/netlists" || exit 1
"$ipsim" -q -o "$tmp/fa.csv" im3hp_freeaccel.cir || { echo "FAIL: im3hp_freeaccel.cir did not run"; exit 1; }
"$ipsim" -q -o "$tmp/fs.csv" im15_fixedspeed.cir || { echo "FAIL: im15_fixedspeed.cir did not run"; exit 1; }
# column of a vector in a CSV header
colof() { head -1 "$1" | tr ',' '\n' | grep -nxF "$2" | cut -d: -f1; }
cw=$(colof "$tmp/fa.csv" 'v(w)')
wend=$(tail -1 "$tmp/fa.csv" | cut -d, -f"$cw")
if awk -v w="$wend" 'BEGIN { ws = 2*3.14159265358979*60*2/4; exit !((ws - w)/ws < 1e-4 && (ws - w)/ws > -1e-4) }'; then
  echo "ok: im3hp_freeaccel final speed $wend rad/s"
else echo "FAIL: im3hp_freeaccel final speed $wend rad/s, want 188.4956"; fail=1; fi
ct=$(colof "$tmp/fs.csv" '@nim[te]')
ci=$(colof "$tmp/fs.csv" 'i(v1)')
read -r te irms < <(awk -F, -v ct="$ct" -v ci="$ci" 'NR > 1 && $1 >= 0.15 { s += $ct; q += $ci*$ci; n++ }
  END { printf "%.9g %.9g\n", s/n, sqrt(q/n) }' "$tmp/fs.csv")
if awk -v t="$te" -v i="$irms" 'BEGIN { exit !((t/110795.1 - 1)^2 < 2.5e-5 && (i/270.407 - 1)^2 < 2.5e-5) }'; then
  echo "ok: im15_fixedspeed Te $te N m, I $irms A rms"
else echo "FAIL: im15_fixedspeed Te $te N m (want 110795.1), I $irms A (want 270.407)"; fail=1; fi
exit $fail
