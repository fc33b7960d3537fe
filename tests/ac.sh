#!/usr/bin/env bash
# ac.sh — .ac against ngspice 39, run here on the same decks (tests/ac/):
#   filter.cir   the ship's shunt harmonic filter (5th, 7th, high-pass) on a bus with
#                source inductance: the driving-point impedance v(a) of a 1 A injection
#                through its series and parallel resonances, 10 Hz .. 20 kHz, dec 200;
#   coupled.cir  two K couplings on three inductors with E, F, G, H, an AC phase and a
#                second AC current source, 1 Hz .. 1 MHz;
#   dclink.cir   an LC dc link with a constant-power load's negative conductance, lin.
# Each: the frequency grids identical bit for bit (both rawfiles binary), every common
# vector within 1e-6 relative in magnitude and 0.01 degrees in phase (tests/ac/rawcmp.py).
# Then: ngspice `load`s ipsim's AC rawfiles (binary and ASCII) and writes them back,
# which must give the same numbers; the sweep grids of dec (within and over decades),
# oct and lin cards equal ngspice's; a deck with .tran and .ac writes the AC plot to
# NAME.ac.raw, equal to the .ac-only run's; bad cards are refused at their place.
# SKIP (exit 0) when ngspice is not installed.
#
# Usage: ac.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs ac.sh "$@"
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not installed"
  exit 0
fi
lib_need "$ipsim"
lib_tmpdir ac
py=${PYTHON:-python3}
cmp=$src/tests/ac/rawcmp.py
acdir=$src/tests/ac

compare() { # compare NAME [rawcmp options]: $tmp/NAME.ip.raw against $tmp/NAME.ng.raw
  local name=$1
  shift
  if "$py" "$cmp" "$tmp/$name.ip.raw" "$tmp/$name.ng.raw" "$@" >"$tmp/$name.cmp" 2>&1; then
    ok
  else
    bad "$name: ipsim vs ngspice: $(grep -v ' ok$' "$tmp/$name.cmp" | head -5)"
  fi
  sed "s/^/  $name: /" "$tmp/$name.cmp"
}

for d in filter coupled dclink; do
  (cd "$acdir" && ngspice -b -r "$tmp/$d.ng.raw" "$d.cir" >"$tmp/$d.ng.log" 2>&1) ||
    { bad "$d: ngspice failed: $(tail -3 "$tmp/$d.ng.log")"; continue; }
  (cd "$acdir" && "$ipsim" -q -o "$tmp/$d.ip.raw" "$d.cir" 2>"$tmp/$d.ip.err") ||
    { bad "$d: ipsim failed: $(head -3 "$tmp/$d.ip.err")"; continue; }
  compare "$d" --mag 1e-6 --phase 0.01
done
# the filter's sweep must pass through its resonances: |v(a)| spans decades
if "$py" - "$tmp/filter.ip.raw" "$acdir" <<'PYEOF'; then ok; else bad "filter: |Z| does not show the resonances"; fi
import sys
sys.path.insert(0, sys.argv[2])
import rawcmp
names, cols = rawcmp.read(sys.argv[1])
z = [abs(v) for v in cols[names.index("v(a)")]]
mins = sum(1 for i in range(1, len(z) - 1) if z[i] < z[i - 1] and z[i] < z[i + 1])
print("  filter: |Z| from %.3g to %.3g ohm, %d minima" % (min(z), max(z), mins))
sys.exit(0 if mins >= 3 and max(z) / min(z) > 100 else 1)
PYEOF

# ngspice loads ipsim's AC rawfiles and writes them back unchanged
(cd "$acdir" && "$ipsim" -q --ascii -o "$tmp/asc.ip.raw" coupled.cir) || bad "ipsim --ascii coupled.cir failed"
{
  echo "load ipsim AC rawfiles"
  echo ".control"
  echo "load $tmp/coupled.ip.raw"
  echo "echo \"CHK plot \$curplotname\""
  echo "write $tmp/back_bin.raw"
  echo "load $tmp/asc.ip.raw"
  echo "write $tmp/back_asc.raw"
  echo ".endc"
  echo ".end"
} >"$tmp/load.cir"
ngspice -b "$tmp/load.cir" >"$tmp/load.log" 2>&1
grep -q "CHK plot AC Analysis" "$tmp/load.log" && ok || bad "ngspice did not load an AC plot: $(grep CHK "$tmp/load.log")"
for f in bin asc; do
  if [ -f "$tmp/back_$f.raw" ] &&
    "$py" "$cmp" "$tmp/back_$f.raw" "$tmp/coupled.ip.raw" --mag 1e-15 --phase 1e-12 >"$tmp/back_$f.cmp" 2>&1; then
    ok
    echo "  ngspice load/write of the $f AC rawfile: $(tail -1 "$tmp/back_$f.cmp")"
  else
    bad "ngspice load/write of the $f AC rawfile: $(head -3 "$tmp/back_$f.cmp" 2>/dev/null)"
  fi
done
if grep -qi "error" "$tmp/load.log"; then bad "ngspice complained: $(grep -i error "$tmp/load.log" | head -3)"; else ok; fi

# sweep grids (an RC deck), bit for bit
for sw in "dec 7 3 1234" "dec 3 5 20" "dec 20 0.1 1k" "oct 5 3 1234" "lin 17 3 1234" "lin 2 1 10"; do
  printf 'grid\nV1 in 0 DC 0 AC 1\nR1 in out 1k\nC1 out 0 1u\n.ac %s\n.end\n' "$sw" >"$tmp/grid.cir"
  rm -f "$tmp/grid.ng.raw" "$tmp/grid.ip.raw"
  ngspice -b -r "$tmp/grid.ng.raw" "$tmp/grid.cir" >/dev/null 2>&1
  "$ipsim" -q -o "$tmp/grid.ip.raw" "$tmp/grid.cir" 2>/dev/null
  if "$py" "$cmp" "$tmp/grid.ip.raw" "$tmp/grid.ng.raw" >"$tmp/grid.cmp" 2>&1; then
    ok
    echo "  .ac $sw: $(tail -1 "$tmp/grid.cmp")"
  else
    bad ".ac $sw: $(head -3 "$tmp/grid.cmp")"
  fi
done

# .tran and .ac in one deck: the transient to NAME.raw, the AC plot to NAME.ac.raw
sed 's/^\.end$/.tran 1m 10m\n.end/' "$acdir/dclink.cir" >"$tmp/both.cir"
"$ipsim" -q -o "$tmp/both.raw" "$tmp/both.cir" 2>"$tmp/both.err" || bad "tran+ac deck failed: $(head -3 "$tmp/both.err")"
grep -aq "Transient Analysis" "$tmp/both.raw" && ok || bad "both.raw is not the transient"
if [ -f "$tmp/both.ac.raw" ] &&
  "$py" "$cmp" "$tmp/both.ac.raw" "$tmp/dclink.ip.raw" --mag 1e-15 --phase 1e-12 >/dev/null; then
  ok
else
  bad "both.ac.raw missing or not the .ac-only run's"
fi

# .options ac_at: the sweep is taken at that point with the switches as they were there
# (a switch that opens later in the run must still be closed in the AC plot): an RC
# low-pass through a switch, against the same RC without it (.ac at its DC point)
cat >"$tmp/sw.cir" <<'DECK'
rc through a switch that opens at 5 ms
V1 a 0 DC 0 AC 1
R1 a b 1k
S1 b c ctl 0 swm
C1 c 0 1u
.model swm SW(RON=1u ROFF=1meg VT=0.5 VH=0.1)
Vc ctl 0 PWL(0 1 5m 1 5.1m 0)
.save v(a) v(b) i(v1)
.options ac_at=2m
.tran 1m 10m
.ac dec 5 10 10k
.end
DECK
printf 'rc
V1 a 0 DC 0 AC 1
R1 a b 1k
C1 b 0 1u
.ac dec 5 10 10k
.end
' >"$tmp/rc.cir"
"$ipsim" -q -o "$tmp/sw.raw" "$tmp/sw.cir" 2>"$tmp/sw.err" || bad "switch deck failed: $(head -3 "$tmp/sw.err")"
"$ipsim" -q -o "$tmp/rc.raw" "$tmp/rc.cir" 2>"$tmp/rc.err" || bad "rc deck failed: $(head -3 "$tmp/rc.err")"
if "$py" "$cmp" "$tmp/sw.ac.raw" "$tmp/rc.raw" --mag 1e-6 --phase 1e-3 >"$tmp/sw.cmp" 2>&1; then
  ok
  echo "  ac_at with a switch closed there (opens later): $(tail -1 "$tmp/sw.cmp")"
else
  bad "ac_at took the switch's state at the end of the run: $(head -4 "$tmp/sw.cmp")"
fi

# refused cards name their place
refuse() { # refuse MSG CARD...: a deck with these lines must fail with file:line:col: ...MSG
  local msg=$1
  shift
  { echo "bad"; echo "V1 a 0 DC 1 AC 1"; echo "R1 a 0 1k"; printf '%s\n' "$@"; echo ".end"; } >"$tmp/bad.cir"
  if "$ipsim" -q -o "$tmp/bad.raw" "$tmp/bad.cir" 2>"$tmp/bad.err"; then
    bad "accepted: $*"
  elif grep -q "bad.cir:[0-9]*:[0-9]*: .*$msg" "$tmp/bad.err"; then
    ok
  else
    bad "'$*': want '$msg' at file:line:col, got: $(head -2 "$tmp/bad.err")"
  fi
}
refuse "shorter than one step" ".ac dec 1 5 20"
refuse "sweep must be dec, oct or lin" ".ac log 10 1 1k"
refuse "fstop must not be below fstart" ".ac dec 10 100 10"
refuse "needs a .tran" ".ac dec 10 1 1k" ".options ac_at=1"
refuse "past the .tran's tstop" ".ac dec 10 1 1k" ".tran 1m 10m" ".options ac_at=1"

lib_summary
