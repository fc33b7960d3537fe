#!/usr/bin/env bash
# ipsim_ngspice_load.sh — files written by the ipsim command line (not by the
# library's writer alone, see rawfile_ngspice.sh) load in ngspice: a run of
# netlists/rc_step.cir to a binary rawfile and to an ASCII one (--ascii);
# ngspice -b `load`s each and prints vector values at fixed indices and the
# point count, which must equal what rawstat reads from the same file (and
# the analytic RC value at that time, 10 (1 - e^(-t/1ms))).
# SKIP (exit 0) when ngspice is not installed.
#
# Usage: ipsim_ngspice_load.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs ipsim_ngspice_load.sh "$@"
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not installed"
  exit 0
fi
lib_need "$ipsim" "$rawstat"
lib_tmpdir load
near() { # near GOT WANT RELTOL ABSTOL
  awk -v g="$1" -v w="$2" -v r="$3" -v a="$4" 'BEGIN {
    if (g == "" || w == "") exit 1
    d = g - w; if (d < 0) d = -d; s = w < 0 ? -w : w
    exit !(d <= r * s + a) }'
}

deck=$src/netlists/rc_step.cir
"$ipsim" -q -o "$tmp/bin.raw" "$deck" 2>"$tmp/bin.err" || bad "ipsim binary: $(head -3 "$tmp/bin.err")"
"$ipsim" -q --ascii -o "$tmp/asc.raw" "$deck" 2>"$tmp/asc.err" || bad "ipsim ascii: $(head -3 "$tmp/asc.err")"
grep -aq '^Binary:' "$tmp/bin.raw" && ok || bad "bin.raw is not a binary rawfile"
grep -aq '^Values:' "$tmp/asc.raw" && ok || bad "asc.raw is not an ASCII rawfile"

# rc_step.cir: tstep = 5 us; index k <-> t = k * 5 us.  rawstat prints
# "name avg rms min max" over a window (a zero-width one is refused).
IDX="0 1 200 1000"
cat >"$tmp/load.cir" <<EOF
load ipsim rawfiles
.control
EOF
for f in bin asc; do
  cat >>"$tmp/load.cir" <<EOF
load $tmp/$f.raw
let n = length(time)
echo "CHK ${f}_n \$&n"
EOF
  for k in $IDX; do
    cat >>"$tmp/load.cir" <<EOF
let tt = time[$k]
let vv = v(out)[$k]
let ii = i(v1)[$k]
echo "CHK ${f}_t$k \$&tt"
echo "CHK ${f}_v$k \$&vv"
echo "CHK ${f}_i$k \$&ii"
EOF
  done
done
printf '.endc\n.end\n' >>"$tmp/load.cir"
out=$(ngspice -b "$tmp/load.cir" 2>"$tmp/ng.err")
get() { printf '%s\n' "$out" | awk -v l="$1" '$1 == "CHK" && $2 == l { print $3; exit }'; }

for f in bin asc; do
  # point count: ngspice vs rawstat's reader (via the window end) vs the deck
  n=$(get ${f}_n)
  [ "$n" = 1001 ] && ok || bad "$f: ngspice reads $n points, want 1001 (5 ms / 5 us + 1)"
  for k in $IDX; do
    t=$(awk -v k=$k 'BEGIN { printf "%.9g", k * 5e-6 }')
    # rawstat's value at t: v(out) and i(v1) both rise monotonically here, so
    # over [t, t + 5 ns] the min is the sample at t, over [t - 5 ns, t] the
    # max is (the last point needs the window on its left).
    if [ "$k" -eq 0 ]; then from=$t to=5e-9 fld=4; else
      from=$(awk -v t="$t" 'BEGIN { printf "%.12g", t - 5e-9 }') to=$t fld=5
    fi
    line=$("$rawstat" "$tmp/$f.raw" --from "$from" --to "$to" 'v(out)' 'i(v1)') || {
      bad "$f: rawstat at t=$t failed"
      continue
    }
    rv=$(printf '%s\n' "$line" | awk -v c=$fld '$1 == "v(out)" { print $c }')
    ri=$(printf '%s\n' "$line" | awk -v c=$fld '$1 == "i(v1)" { print $c }')
    nt=$(get ${f}_t$k) nv=$(get ${f}_v$k) ni=$(get ${f}_i$k)
    near "$nt" "$t" 1e-6 1e-15 && ok || bad "$f: ngspice time[$k] = '$nt', want $t"
    # ngspice's echo prints 6 significant digits: compare to 1e-5 relative
    near "$nv" "$rv" 1e-5 1e-9 && ok || bad "$f: ngspice v(out)[$k] = '$nv', rawstat $rv"
    near "$ni" "$ri" 1e-5 1e-12 && ok || bad "$f: ngspice i(v1)[$k] = '$ni', rawstat $ri"
    want=$(awk -v t="$t" 'BEGIN { printf "%.9g", 10 * (1 - exp(-t / 1e-3)) }')
    near "$nv" "$want" 1e-4 1e-3 && ok || bad "$f: v(out)[$k] = '$nv', analytic $want"
  done
done
if grep -qi "error" "$tmp/ng.err"; then bad "ngspice complained: $(head -3 "$tmp/ng.err")"; else ok; fi

lib_summary
