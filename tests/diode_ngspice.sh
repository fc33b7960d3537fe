#!/usr/bin/env bash
# diode_ngspice.sh — the diode (src/elements/diode.c, the multi-segment curve) against
# ngspice 39 at every decade of current from 1 uA to 10 kA, for three standard models with
# no ipsim parameter: a power diode (IS=1e-12 N=1 RS=1m, the rails'), the 1N4007
# rectifier and the 1N4148 small-signal diode (their usual vendor models).  One deck: a
# current source into each of 33 diodes; both simulators' DC operating point (a short
# .tran from it).  Every drop must be within 1 % of ngspice's or 10 mV.
# Negative control: the same deck with INOM=100 (the single line of earlier ipsim) must
# miss that bound (at 1 mA the 1N4007's line is ~0.4 V high).
#
# Usage: diode_ngspice.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs diode_ngspice.sh "$@"
lib_need "$ipsim" "$rawstat"
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not found"
  exit 0
fi
lib_tmpdir diode

models=(
  "dpwr D(IS=1e-12 N=1 RS=1m)"
  "d1n4007 D(IS=7.02767n RS=0.0341512 N=1.80803 EG=1.05743 XTI=5 BV=1000 IBV=5e-08 CJO=1e-11 VJ=0.7 M=0.5 FC=0.5 TT=1e-07)"
  "d1n4148 D(IS=2.52n RS=0.568 N=1.752 BV=100 IBV=100u CJO=4p M=0.333 VJ=0.75 TT=11.54n)"
)
currents=(1u 10u 100u 1m 10m 100m 1 10 100 1k 10k)
write_deck() { # write_deck FILE EXTRA_MODEL_PARAMS
  {
    echo "diodes from 1 uA to 10 kA"
    local m i
    for m in "${models[@]}"; do
      local name=${m%% *} body=${m#* }
      echo ".model $name ${body%)} $2)"
      for i in "${currents[@]}"; do
        echo "I${name}_$i 0 ${name}_$i $i"
        echo "D${name}_$i ${name}_$i 0 $name"
      done
    done
    echo ".tran 1u 10u"
    echo ".end"
  } >"$1"
}
write_deck "$tmp/curve.cir" ""
write_deck "$tmp/line.cir" "INOM=100"
(cd "$tmp" && timeout 120 ngspice -b curve.cir -r ng.raw >ng.log 2>&1) || { bad "ngspice failed: $(tail -3 "$tmp/ng.log")"; exit 1; }
run_raw curve "$tmp/curve.cir" || exit 1
run_raw line "$tmp/line.cir" || exit 1

vecs=()
for m in "${models[@]}"; do
  for i in "${currents[@]}"; do vecs+=("v(${m%% *}_$i)"); done
done
"$rawstat" "$tmp/ng.raw" --from 5u --to 10u "${vecs[@]}" >"$tmp/ng.stat" || { bad "rawstat ngspice"; exit 1; }
for r in curve line; do
  "$rawstat" "$tmp/$r.raw" --from 5u --to 10u "${vecs[@]}" >"$tmp/$r.stat" || { bad "rawstat $r"; exit 1; }
done
# name avg rms min max, same order; worst |dv| / max(1 % of v, 10 mV)
cmp_stats() {
  paste -d' ' "$tmp/ng.stat" "$tmp/$1.stat" | awk -v show="$2" '
    { a = $2; b = $7; d = a - b; if (d < 0) d = -d; lim = 0.01 * (a < 0 ? -a : a); if (lim < 0.01) lim = 0.01
      if (show) printf "  %-18s ngspice %12.6f V  ipsim %12.6f V  diff %8.2f mV\n", $1, a, b, 1000 * (b - a) >"/dev/stderr"
      if (d / lim > worst) { worst = d / lim; wn = $1 } }
    END { printf "%.4f %s\n", worst, wn }'
}
read -r worst wname < <(cmp_stats curve 1)
check_say "curve: every drop within 1 % or 10 mV of ngspice (worst $wname at $worst of the bound)" "$worst <= 1" "worst $wname"
read -r lworst lname < <(cmp_stats line 0)
check_say "negative control: the single line (INOM=100) misses the bound ($lname at $lworst of it)" "$lworst > 1" "the line passes: the test cannot fail"
lib_summary
