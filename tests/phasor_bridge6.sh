#!/usr/bin/env bash
# phasor_bridge6.sh — the bridge6 cell's average-value model in a phasor ac network
# (src/elements/bridge6.c, src/analysis/phasor.c) against the same deck run instantaneous.
#
# 1. tests/analytic/phasor_bridge6.cir (stiff 4160 V bus behind R-L, the cell at
#    fidelity=average, LC dc link, a 500 A load step at 0.15 s) without and with --phasor 60.
#    Over [0.1, 0.3] s (after the abc run's start-up transient; the phasor run starts at the
#    60 Hz steady state), on the 10 us output grid:
#    - rawstat --compare: avg and rms of v(vdc), i(ldc), @nbr[em] within 1e-3, and the rms of
#      the ac currents @nbr[ia] (the cell's, reconstructed Re{Ia e^{j w0 t}}) and i(va) (the
#      source's) within 1e-3;
#    - pointwise: max |abc - phasor| / max |abc| of v(vdc), i(ldc), @nbr[ia], i(va), v(a)
#      within 1e-3 (the load step's transient included);
#    - the phasor run takes fewer than a quarter of the abc run's steps.
# 2. Blocking: the dc link precharged to 6500 V (uic, a 100 Ohm bleeder instead of the load
#    step): the phasor run blocks and conducts again (exactly 2 events) and agrees with the
#    abc run pointwise within 1e-3 over [0.1, 0.2] s.
# 3. Errors: a switching bridge6 cell on the phasor network is refused naming the cell; so
#    is an average cell whose dc terminal sits on an ac node.
#
# Usage: phasor_bridge6.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs phasor_bridge6.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir pb6
# pointwise A B FROM TO: "name maxdiff at peak rel" per column (same output grid)
pointwise() {
  paste -d, "$tmp/$1.csv" "$tmp/$2.csv" | awk -F, -v from="$3" -v to="$4" '
    NR == 1 { n = NF / 2; for (i = 1; i <= n; i++) nm[i] = $i; next }
    $1 >= from - 1e-12 && $1 <= to + 1e-12 {
      if ($1 != $(n + 1)) grid++
      for (i = 2; i <= n; i++) { d = $i - $(n + i); if (d < 0) d = -d; if (d > m[i]) { m[i] = d; tm[i] = $1 }
                                 a = $i < 0 ? -$i : $i; if (a > pk[i]) pk[i] = a } }
    END { if (grid) print "grid", grid, 0, 1, 1
          for (i = 2; i <= n; i++) printf "%s %.4g %.5f %.6g %.3g\n", nm[i], m[i], tm[i], pk[i], m[i] / pk[i] }'
}
# within NAME FILE BOUND VEC...: every VEC's relative pointwise difference <= BOUND
within() {
  local label=$1 file=$2 bound=$3
  shift 3
  if grep -q '^grid' "$file"; then bad "$label: the two runs' output grids differ"; fi
  for v in "$@"; do
    local r
    r=$(awk -v v="$v" '$1 == v { print $5 }' "$file")
    [ -n "$r" ] || { bad "$label: no column $v"; continue; }
    check "$label: $v pointwise $r (max |abc - phasor| / peak) above $bound" "r <= $bound" -v r="$r"
  done
}

# --- 1. load step ----------------------------------------------------------------------
deck=$src/tests/analytic/phasor_bridge6.cir
run_raw_csv abc "$deck" || exit 1
run_raw_csv ph "$deck" --phasor 60 || exit 1
if "$rawstat" --compare "$tmp/abc.raw" "$tmp/ph.raw" --from 0.1 --to 0.3 --tol 1e-3 \
  'v(vdc)' 'i(ldc)' '@nbr[em]' >"$tmp/cmp.txt"; then ok; else bad "abc vs phasor: $(cat "$tmp/cmp.txt")"; fi
# the ac currents: their rms (their average over a window is ~0, no relative measure)
"$rawstat" --compare "$tmp/abc.raw" "$tmp/ph.raw" --from 0.1 --to 0.3 --csv '@nbr[ia]' 'i(va)' >"$tmp/cmpac.txt"
for v in '@nbr[ia]' 'i(va)'; do
  r=$(awk -F, -v v="$v" '$1 == v { print $7 }' "$tmp/cmpac.txt")
  check "abc vs phasor: rms of $v differs by $r" "r != \"\" && r <= 1e-3" -v r="$r"
done
pointwise abc ph 0.1 0.3 >"$tmp/pw.txt"
within "load step" "$tmp/pw.txt" 1e-3 'v(vdc)' 'i(ldc)' '@nbr[ia]' 'i(va)' 'v(a)'
sa=$(stats_count abc steps) sp=$(stats_count ph steps)
check "steps: phasor $sp, abc $sa: not fewer than a quarter" "sp > 0 && 4 * sp < sa" -v sp="$sp" -v sa="$sa"
echo "load step, abc vs --phasor 60 over [0.1, 0.3] s: steps $sa (abc) / $sp (phasor)"
sed 's/^/  /' "$tmp/cmp.txt"
echo "  pointwise: name max|abc-phasor| at_t peak relative"
sed 's/^/  /' "$tmp/pw.txt"

# --- 2. blocking -----------------------------------------------------------------------
sed -e 's/^Cdc vdc 0 2m/& IC=6500/' -e 's/^Ldc p vdc 3m/& IC=0/' -e 's/^Iload.*/Rsn p 0 100/' \
  -e 's/^\.tran 10u 0\.3/.tran 10u 0.2 0 10u uic/' "$deck" >"$tmp/blk.cir"
if run_raw_csv blk_abc "$tmp/blk.cir" && run_raw_csv blk_ph "$tmp/blk.cir" --phasor 60; then
  ev=$(stats_count blk_ph events)
  if [ "$ev" = 2 ]; then ok; else bad "blocking: $ev events in phasor mode, want 2 (block, conduct)"; fi
  pointwise blk_abc blk_ph 0.1 0.2 >"$tmp/pwb.txt"
  within "blocking" "$tmp/pwb.txt" 1e-3 'v(vdc)' 'i(ldc)' '@nbr[ia]' 'i(va)'
  echo "blocking start: events $(stats_count blk_abc events) (abc) / $ev (phasor), steps $(stats_count blk_abc steps) / $(stats_count blk_ph steps)"
  sed 's/^/  /' "$tmp/pwb.txt"
fi

# --- 3. errors -------------------------------------------------------------------------
sed 's/ fidelity=average//' "$deck" >"$tmp/sw.cir"
if "$ipsim" -q --phasor 60 -o "$tmp/sw.raw" "$tmp/sw.cir" 2>"$tmp/sw.err"; then
  bad "a switching bridge6 on the phasor network was accepted"
elif grep -q "sw.cir:[0-9]*:[0-9]*: error: nbr: touches node '[abc]' of the phasor ac network" "$tmp/sw.err"; then ok
else bad "switching cell on the phasor network: unexpected message: $(cat "$tmp/sw.err")"; fi
sed 's/^Nbr a b c p 0/Nbr a b c a 0/' "$deck" >"$tmp/dc.cir"
if "$ipsim" -q --phasor 60 -o "$tmp/dc.raw" "$tmp/dc.cir" 2>"$tmp/dc.err"; then
  bad "a bridge6 with its dc terminal on an ac node was accepted"
elif grep -q "error: nbr: dc terminal p (node 'a') is on the phasor ac network" "$tmp/dc.err"; then ok
else bad "dc terminal on the ac network: unexpected message: $(cat "$tmp/dc.err")"; fi

lib_summary
