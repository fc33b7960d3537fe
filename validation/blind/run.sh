#!/bin/bash
# Blind ngspice-vs-ipsim cross-check. Runs every deck in both simulators, prints
# wall times and avg/rms comparisons over a steady-state window.  Usage: ./run.sh
cd "$(dirname "$0")"
B=../../build; IP=$B/ipsim; RS=$B/rawstat; OUT=${OUT:-/tmp/ipsim-blind}; mkdir -p $OUT
tm() { /usr/bin/time -f %e -o $OUT/t "$@" >$OUT/log 2>&1; rc=$?; T=$(tail -1 $OUT/t); return $rc; }
run() { # deck window_from window_to vectors...
  d=$1 f=$2 t=$3; shift 3
  tm timeout 600 ngspice -b -r $OUT/$d.ng.raw $d.cir; rn=$?; tn=$T
  grep -aq "aborted" $OUT/log && rn=abort
  tm timeout 600 $IP -q -o $OUT/$d.ip.raw $d.cir; ri=$?; ti=$T
  printf "\n== %s  window [%s,%s]  ngspice %ss (rc %s)  ipsim %ss (rc %s)  ratio %s\n" $d $f $t $tn $rn $ti $ri \
    $(awk -v a=$tn -v b=$ti 'BEGIN{if(b>0)printf "%.1f",a/b; else print "inf"}')
  [ "$ri" = 0 ] || { grep -v '^ipsim:.*unknowns' $OUT/log | cut -c1-300 | head -3; }
  $RS --compare $OUT/$d.ng.raw $OUT/$d.ip.raw --from $f --to $t "$@" 2>&1 | grep -v '^# window'
}
run d1_rail3hb 0.1 0.2 'v(vdc)' 'v(rn)' 'i(ldc)' 'i(v.xh1.vam)' 'i(v.xh2.vam)' 'i(v.xh3.vam)' 'i(lsa)'
for s in ng ip; do $RS $OUT/d1_rail3hb.$s.raw --from 0.1 --to 0.2 'v(vdc)' 'v(rn)' | awk -v s=$s '{a[NR]=$2} END{printf "   d1 %s: avg v(vdc)-v(rn) = %.2f V\n", s, a[1]-a[2]}'; done
run d2_buck 8m 10m 'v(vout)' 'i(lf)' 'i(vin)'
echo "   D*Vin = 19.2 V (ideal)"
run d2b_buck_short 0 20u 'v(vout)' 'i(lf)' 'v(sw)'
run d3_bridge1ph 0.8 1 'v(5p)' 'v(6n)' 'i(vam)'
for s in ng ip; do $RS $OUT/d3_bridge1ph.$s.raw --from 0.8 --to 1 'v(5p)' 'v(6n)' | awk -v s=$s '{a[NR]=$2} END{printf "   d3 %s: avg v(5p)-v(6n) = %.3f V\n", s, a[1]-a[2]}'; done
run d4_hbridge_unipolar 60m 100m 'v(2bus)' 'i(lload)' 'i(vload)' 'i(vdc1)' 'v(outa)'
run d5_xfmr_rect 0.2 0.3 'v(out)' 'i(vsec)' 'i(lpri)' 'v(hsense)' 'v(fsense)'
$RS --compare $OUT/d5_xfmr_rect.ng.raw $OUT/d5_xfmr_rect.ip.raw --from 0.4 --to 0.45 'v(out)' 'i(vsec)' | tail -2 | sed 's/^/   [0.4,0.45] /'
echo; echo "== stress decks (60 s limit each)"
for d in d3x_bridge_nosnubber d5x_xfmr_nosnubber d4x_save_subckt_current; do
  tm timeout 60 ngspice -b -r $OUT/$d.ng.raw $d.cir; rn=$?; tn=$T; grep -aq aborted $OUT/log && rn=abort
  tm timeout 60 $IP -q -o $OUT/$d.ip.raw $d.cir; ri=$?; ti=$T
  printf "%-26s ngspice rc %s (%ss)  ipsim rc %s (%ss): %s\n" $d $rn $tn $ri $ti "$(grep -v 'unknowns' $OUT/log | head -1 | cut -c1-160)"
done
