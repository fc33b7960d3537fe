#!/usr/bin/env bash
# cli_output.sh — what the command line prints, from a new user's first runs:
#   - -q hides the progress line, not the warnings; --no-warnings hides them; the
#     statistics line only with --stats;
#   - --plot FILE.svg --signals 'v(a,b),@nim[te]' of a rawfile: the SVG's axes carry
#     quantity and unit (its <desc>: "voltage (V)", "torque (N·m)", "time (ms)"), and the
#     v(a,b) panel is the difference the rawfile holds; a PDF and a PNG too;
#   - --plot x.png file.raw without --signals: a small file is drawn whole, a large one is
#     an error that lists its vectors (exit 1, one message, no usage text);
#   - --signals without --plot, and an unbalanced --signals, exit 1 with a message;
#   - --help-element hbridge prints no "nan" defaults and the signals' units;
#   - hbridge mode/sampling/fidelity as words in .model run as the numbers do;
#   - rawstat: a header with --header, bare lines otherwise; exit 1 on a usage error and
#     a missing vector, 4 outside --tol.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs cli_output.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir cliout
rail=$src/netlists/rail.cir

"$ipsim" -q -o "$tmp/r.raw" "$rail" 2>"$tmp/q.err" >/dev/null
grep -q "warning: .tran tmax" "$tmp/q.err" && ok || bad "-q hid the warning: $(head -2 "$tmp/q.err")"
grep -q "steps" "$tmp/q.err" && bad "-q without --stats printed statistics: $(cat "$tmp/q.err")" || ok
"$ipsim" -q --no-warnings -o "$tmp/r.raw" "$rail" 2>"$tmp/nw.err" >/dev/null
[ ! -s "$tmp/nw.err" ] && ok || bad "--no-warnings printed: $(head -2 "$tmp/nw.err")"
"$ipsim" -q --stats --no-warnings -o "$tmp/r.raw" "$rail" 2>"$tmp/st.err" >/dev/null
grep -q "steps, [0-9]* events" "$tmp/st.err" && ok || bad "--stats: no statistics line: $(cat "$tmp/st.err")"

# a machine deck with a difference voltage saved
sed -e "s|\.\./machines/|$src/machines/|" -e 's/^\.save .*/.save v(a1,n) v(a1) v(n) @nim[te]/' \
  -e 's/1\.0 uic/0.05 uic/' "$src/netlists/im3hp_freeaccel.cir" >"$tmp/im.cir"
"$ipsim" -q -o "$tmp/im.raw" "$tmp/im.cir" || bad "im.cir did not run"
if "$ipsim" --plot "$tmp/im.svg" --signals 'v(a1,n), @nim[te]' --plot-title "3-hp machine" "$tmp/im.raw" 2>"$tmp/p.err"; then
  ok
  grep -q "panel 1: v(a1,n); y axis: voltage (V); x axis: time (ms)" "$tmp/im.svg" && ok ||
    bad "SVG panel 1 axes: $(grep -o 'panel 1[^<]*' "$tmp/im.svg")"
  grep -q "panel 2: @nim\[te\]; y axis: torque (N·m)" "$tmp/im.svg" && ok ||
    bad "SVG panel 2 axes: $(grep -o 'panel 2[^<]*' "$tmp/im.svg")"
  grep -q "<title>3-hp machine</title>" "$tmp/im.svg" && ok || bad "SVG title"
  # the panel drew v(a1) - v(n): the phase voltage, peak sqrt(2/3) 220 V = 179.63 V
  read -r lo hi < <(grep -o 'panel 1: [^<]*' "$tmp/im.svg" | sed 's/.*data \([^ ]*\) to \([^ ;]*\).*/\1 \2/')
  check "v(a1,n) panel spans $lo .. $hi V, the phase voltage's +-179.63 V" \
    "(lo + 179.63) ^ 2 < 1 && (hi - 179.63) ^ 2 < 1" -v lo="${lo:-0}" -v hi="${hi:-0}"
else
  bad "--plot svg --signals 'v(a1,n),@nim[te]' failed: $(cat "$tmp/p.err")"
fi
# the v(a1,n) the plot drew is v(a1) - v(n) of the same file (rawstat, an independent reader)
read -r _ a _ < <("$rawstat" "$tmp/im.raw" --from 0.01 --to 0.04 'v(a1,n)')
read -r _ b _ < <("$rawstat" "$tmp/im.raw" --from 0.01 --to 0.04 'v(a1)')
read -r _ c _ < <("$rawstat" "$tmp/im.raw" --from 0.01 --to 0.04 'v(n)')
check "v(a1,n) mean $a = v(a1) $b - v(n) $c" "(a - (b - c)) ^ 2 < 1e-12 * (1 + b * b)" -v a="${a:-1}" -v b="${b:-0}" -v c="${c:-0}"
"$ipsim" --plot "$tmp/im.pdf" --signals '@nim[te]' "$tmp/im.raw" && head -c 5 "$tmp/im.pdf" | grep -q "%PDF" && ok || bad "PDF plot"
"$ipsim" --plot "$tmp/im.png" "$tmp/im.raw" 2>"$tmp/p2.err" && head -c 8 "$tmp/im.png" | grep -q PNG && ok ||
  bad "--plot png without --signals on a 4-vector file: $(cat "$tmp/p2.err")"
"$ipsim" --plot "$tmp/r.png" "$tmp/r.raw" 2>"$tmp/p3.err"
rc=$?
[ $rc = 1 ] && grep -q "choose with --signals" "$tmp/p3.err" && grep -q "v(vdc)" "$tmp/p3.err" &&
  ! grep -q "usage" "$tmp/p3.err" && ok || bad "--plot of a large file without --signals: exit $rc: $(cat "$tmp/p3.err")"
"$ipsim" --signals 'v(a)' "$tmp/r.raw" 2>"$tmp/p4.err"
[ $? = 1 ] && grep -q "give --plot" "$tmp/p4.err" && ok || bad "--signals alone: $(cat "$tmp/p4.err")"
"$ipsim" --plot "$tmp/x.png" --signals 'v(a,b' "$tmp/r.raw" 2>"$tmp/p5.err"
[ $? = 1 ] && grep -q "unbalanced" "$tmp/p5.err" && ok || bad "unbalanced --signals: $(cat "$tmp/p5.err")"

"$ipsim" --help-element hbridge >"$tmp/h.txt"
grep -qi "nan" "$tmp/h.txt" && bad "--help-element hbridge prints nan: $(grep -i nan "$tmp/h.txt")" || ok
grep -q "vdc .*dc-link voltage (V)" "$tmp/h.txt" && ok || bad "--help-element: no signal units"

# words in .model: the same run as the numbers
deck() {
  printf 'hb\n.model hb hbridge (fc=2000 %s)\nVdc p 0 DC 1000\nVd ctl 0 SIN(0 0.8 60)\n' "$1"
  printf 'N1 p 0 a b ctl hb\nRl a m 1\nLl m b 5m\n.tran 10u 20m\n.end\n'
}
deck "mode=unipolar sampling=regular" >"$tmp/w.cir"
deck "mode=1 sampling=1" >"$tmp/n.cir"
"$ipsim" -q -o "$tmp/w.raw" "$tmp/w.cir" 2>"$tmp/w.err" && "$ipsim" -q -o "$tmp/n.raw" "$tmp/n.cir" &&
  cmp -s <(tail -c 100000 "$tmp/w.raw") <(tail -c 100000 "$tmp/n.raw") && ok ||
  bad "mode=unipolar in .model: $(cat "$tmp/w.err")"
deck "mode=unipolr" >"$tmp/b.cir"
"$ipsim" -q -o "$tmp/b.raw" "$tmp/b.cir" 2>"$tmp/b.err"
[ $? = 1 ] && grep -q "b.cir:2:.*mode must be one of 'bipolar' (0), 'unipolar' (1)" "$tmp/b.err" && ok ||
  bad "a bad word in .model: $(cat "$tmp/b.err")"

# rawstat
"$rawstat" "$tmp/im.raw" --header 'v(a1)' >"$tmp/rs.txt"
head -2 "$tmp/rs.txt" | grep -q "^# name avg rms min max" && [ "$(grep -vc '^#' "$tmp/rs.txt")" = 1 ] && ok ||
  bad "rawstat --header: $(cat "$tmp/rs.txt")"
[ "$("$rawstat" "$tmp/im.raw" 'v(a1)' | wc -l)" = 1 ] && ok || bad "rawstat into a pipe: not one bare line"
"$rawstat" 2>/dev/null; [ $? = 1 ] && ok || bad "rawstat usage error: exit not 1"
"$rawstat" "$tmp/im.raw" 'v(nope)' 2>/dev/null; [ $? = 1 ] && ok || bad "rawstat missing vector: exit not 1"
"$rawstat" --compare "$tmp/w.raw" "$tmp/im.raw" --tol 0.01 'v(a1)' >/dev/null 2>&1
rc=$?; [ $rc = 1 ] && ok || bad "rawstat --compare with a vector missing in one file: exit $rc, want 1"
"$rawstat" --compare "$tmp/r.raw" "$tmp/r.raw" --from 0.1 --tol 0 'v(vdc)' >/dev/null; [ $? = 0 ] && ok || bad "rawstat self-compare"
lib_summary
