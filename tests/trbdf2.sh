#!/usr/bin/env bash
# tests/trbdf2.sh — the TR-BDF2 switching integrator (src/solver/sol_trbdf2.c) and its
# factorization cache (sol_lucache.c), on netlists/rail.cir (0.2 s: 4,144 events):
#
#  1. the integrator ipsim picks for a piecewise-linear switched deck is TR-BDF2, and
#     .options method=ida / --method ida select IDA;
#  2. the cache changes nothing but speed: with a zero budget (every miss refactors the
#     least recently used entry in its old pivot order, the rcond check re-pivoting when
#     that is poor) every vector equals the default run's to 1e-6 (other pivots: roundoff);
#  3. the resolved solution (reltol 1e-5, maxstep 0.2 us: every transient an event kicks
#     followed, not damped) by both engines: within 2e-5 RMS of each other (an independent
#     reference: different integrators, event handling and restarts); TR-BDF2 at the
#     default tolerance within 2e-4 RMS of it (0.1 .. 0.2 s: dc link, dc inductor current,
#     load and line currents), and the same events as IDA (within 1 %);
#  4. --output events writes two points at each event instant (before and after), so the
#     file has the grid plus twice the events; --output steps every accepted step too;
#     the before/after pair differs where the event switches (an H-bridge output).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs trbdf2.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir trbdf2

deck=$src/netlists/rail.cir
sed -e 's/^\.tran .*/.options reltol=1e-5 maxstep=0.2u\n&/' -e "s#\.\./machines/#$src/machines/#" "$deck" >"$tmp/rail_tight.cir"
sed -e "s#^\.tran .*#.options method=ida\n&#" "$deck" >"$tmp/rail_ida_opt.cir"

run_raw auto "$deck" || exit 1
export IPSIM_LUCACHE_MB=0
run_raw nocache "$deck" || exit 1
unset IPSIM_LUCACHE_MB
run_raw ida "$deck" --method ida || exit 1
run_raw ida_opt "$tmp/rail_ida_opt.cir" || exit 1
run_raw ref "$tmp/rail_tight.cir" --method trbdf2 || exit 1
run_raw ref_ida "$tmp/rail_tight.cir" --method ida || exit 1

# 1. which integrator ran
grep -q "TR-BDF2:" "$tmp/auto.stats" && ok || bad "auto: not TR-BDF2 on a switched PWL deck"
grep -q "TR-BDF2:" "$tmp/ida.stats" && bad "--method ida ran TR-BDF2" || ok
grep -q "TR-BDF2:" "$tmp/ida_opt.stats" && bad ".options method=ida ran TR-BDF2" || ok

# 2. the cache is transparent
hits=$(grep -o "cache [0-9]* hits" "$tmp/auto.stats" | awk '{ print $2 }')
check "cache hits $hits, want most lookups" "h > 5000" -v h="${hits:-0}"
vecs=$("$rawstat" "$tmp/auto.raw" nosuch 2>&1 | sed 's/.*the file has: time //')
# shellcheck disable=SC2086
"$rawstat" --compare "$tmp/auto.raw" "$tmp/nocache.raw" --tol 1e-6 $vecs >"$tmp/cmp.txt" && ok ||
  bad "zero cache budget changed the waveforms: $(grep -v ' ok$' "$tmp/cmp.txt" | head -3)"

# 3. accuracy against the resolved solution
RMS_FROM=0.1 rms_close ref ref_ida 2e-5 'v(vdc)' 'i(ldc)' 'i(vs1)' 'i(vs3)' 'i(la)'
RMS_FROM=0.1 rms_close auto ref 2e-4 'v(vdc)' 'i(ldc)' 'i(vs1)' 'i(vs3)' 'i(la)'
ea=$(stats_count auto events)
er=$(stats_count ida events)
check "events $ea (TR-BDF2) vs $er (IDA)" "e > 0 && (e - r) ^ 2 <= (0.01 * r) ^ 2" -v e="$ea" -v r="$er"
sa=$(stats_count auto steps)
si=$(stats_count ida steps)
echo "rail 0.2 s: TR-BDF2 $sa steps, IDA $si steps, $ea events"
check "TR-BDF2 $sa steps, not 3x fewer than IDA's $si" "a > 0 && 3 * a <= i" -v a="$sa" -v i="$si"

# 4. output instants
run_raw grid "$deck" --output grid || exit 1
run_raw evts "$deck" --output events || exit 1
run_raw stps "$deck" --output steps || exit 1
pg=$(stats_count grid points)
pe=$(stats_count evts points)
ps=$(stats_count stps points)
ee=$(stats_count evts events)
sp=$(stats_count evts "spurious roots")
echo "points: grid $pg, events $pe ($ee events, $sp spurious roots), steps $ps"
check "events output: $pe points, want $pg + 2 x ($ee + $sp)" "e == g + 2 * (v + s)" -v e="$pe" -v g="$pg" -v v="$ee" -v s="${sp:-0}"
check "steps output: $ps points, want more than events' $pe" "s > e" -v s="$ps" -v e="$pe"
# the pair at an event: same time, different bridge output voltage
"$ipsim" -q --output events -o "$tmp/evts.csv" "$deck" 2>/dev/null
col=$(head -1 "$tmp/evts.csv" | tr ',' '\n' | grep -n '^v(a1)$' | cut -d: -f1)
pairs=$(awk -F, -v c="$col" 'NR > 2 && $1 == t && $c != v { n++ } { t = $1; v = $c } END { print n + 0 }' "$tmp/evts.csv")
check "event pairs where v(a1) jumps: $pairs, want hundreds" "p > 300" -v p="$pairs"

# 5. a source that only a diode sees (tests/trbdf2/peak_detector.cir): the step is held to
#    a sixteenth of the SIN's period, so its peaks are sampled; against ngspice with every
#    step resolved (tmax 1 us): average and peak of v(out) within 1e-3
if command -v ngspice >/dev/null; then
  pk=$src/tests/trbdf2/peak_detector.cir
  sed 's/^\.tran 1m 20m$/.tran 1m 20m 0 1u/' "$pk" >"$tmp/peak_ng.cir"
  (cd "$tmp" && ngspice -b peak_ng.cir -r peak_ng.raw >/dev/null 2>&1)
  run_raw peak "$pk" --output steps || exit 1
  for stat in 2 5; do # rawstat columns: name avg rms min max
    a=$("$rawstat" "$tmp/peak.raw" --from 0.01 --to 0.02 'v(out)' | awk -v c="$stat" '{ print $c }')
    b=$("$rawstat" "$tmp/peak_ng.raw" --from 0.01 --to 0.02 'v(out)' | awk -v c="$stat" '{ print $c }')
    check "peak detector column $stat: ipsim $a, ngspice (tmax 1u) $b" "b > 1 && (a - b) ^ 2 <= (1e-3 * b) ^ 2" -v a="$a" -v b="$b"
  done
else
  bad "ngspice not found"
fi

lib_summary
