#!/usr/bin/env bash
# validation/paper/table.sh -- the numbers of validation/paper/README.md from the
# averaged collocation run (out/ddg51_avg.raw): bash table.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../../build}" && pwd)
raw=$here/out/ddg51_avg.raw
rs() { "$build/rawstat" "$raw" --csv "$@" | tail -n +2; }
col() { cut -d, -f"$1"; }  # 2 avg 3 rms 4 min 5 max
printf 'quantity,ipsim\n'
printf 'mean added resistance at 20 kn (t=0) N,%s\n' "$(rs --from 0 --to 0.02 'mean(@nsea[mean])' | col 2)"
printf 'mean added resistance over 0-110 s N,%s\n' "$(rs 'mean(@nsea[force])' | col 2)"
printf 'slowly-varying added resistance min/max N,%s / %s\n' "$(rs 'mean(@nsea[force])' | col 4)" "$(rs 'mean(@nsea[force])' | col 5)"
printf 'ship speed min m/s,%s\n' "$(rs 'mean(v(hull))' | col 4)"
printf 'ship speed 100-110 s m/s,%s\n' "$(rs --from 100 --to 110 'mean(v(hull))' | col 2)"
printf 'ship speed std max m/s,%s\n' "$(rs 'std(v(hull))' | col 5)"
for w in "1.9 2" "4 5" "9 10" "14 15" "19 20" "29 30" "60 61" "109 110"; do
  set -- $w
  printf 'at %s-%s s: speed %s m/s (std %s), Te %s N m (std %s), |psi_r| %s V s (std %s), w_rm %s rad/s\n' "$1" "$2" \
    "$(rs --from $1 --to $2 'mean(v(hull))' | col 2)" "$(rs --from $1 --to $2 'std(v(hull))' | col 2)" \
    "$(rs --from $1 --to $2 'mean(@x1.nm[te])' | col 2)" "$(rs --from $1 --to $2 'std(@x1.nm[te])' | col 2)" \
    "$(rs --from $1 --to $2 'mean(@x1.nm[psir])' | col 2)" "$(rs --from $1 --to $2 'std(@x1.nm[psir])' | col 2)" \
    "$(rs --from $1 --to $2 'mean(@x1.nm[wrm])' | col 2)"
done
printf 'bus voltage (generator vt, L-L rms) 0-30 s min/max V,%s / %s\n' "$(rs --to 30 'mean(@x1.ngen[vt])' | col 4)" "$(rs --to 30 'mean(@x1.ngen[vt])' | col 5)"
printf 'bus voltage 25-30 s V,%s\n' "$(rs --from 25 --to 30 'mean(@x1.ngen[vt])' | col 2)"
printf 'rail-1 dc link 0-30 s min/max V,%s / %s\n' "$(rs --to 30 'mean(v(x1.p1))' | col 4)" "$(rs --to 30 'mean(v(x1.p1))' | col 5)"
printf 'rail-1 dc link 25-30 s V,%s\n' "$(rs --from 25 --to 30 'mean(v(x1.p1))' | col 2)"
printf 'rail-1 rectifier current 25-30 s A,%s\n' "$(rs --from 25 --to 30 'mean(i(x1.ldc1))' | col 2)"
printf 'generator P 25-30 s W,%s\n' "$(rs --from 25 --to 30 'mean(@x1.ngen[p])' | col 2)"
echo
echo "largest std over 0-30 s relative to the signal's rms over 0-30 s (which states vary most with rr):"
for s in '@x1.nm[te]' '@x1.nm[psir]' '@x1.nm[wrm]' '@x1.nctl[iqs1]' '@x1.nctl[ids1]' '@x1.ngen[te]' '@x1.ngen[psiqs]' \
         '@x1.ngen[psids]' '@x1.ngen[psikd]' '@x1.ngen[ifd]' '@x1.ngen[vt]' '@x1.ngen[q]' 'v(x1.p1)' 'i(x1.ldc1)' 'v(hull)' '@np1[thrust]'; do
  sd=$(rs --to 30 "std($s)" | col 5); m=$(rs --to 30 "mean($s)" | col 3)
  awk -v s="$s" -v a="$sd" -v b="$m" 'BEGIN { printf "  %-18s max std %.4g, rms %.4g, ratio %.3g\n", s, a, b, a / (b > 0 ? b : 1) }'
done | sort -t'o' -k1,1 | sort -g -r -k8
