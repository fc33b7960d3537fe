#!/usr/bin/env bash
# rawfile_ngspice.sh — ipsim's rawfiles against ngspice, both ways:
#   1. files written by out_raw.c (test_output --emit) are loaded by ngspice's
#      `load`, and the values ngspice prints are the ones written; a snapshot
#      taken mid-run (after out_flush) loads with the flushed points;
#   2. ngspice's own rawfiles (-r, binary and ASCII, with .op + .tran plots
#      and subcircuit names) are read by raw_read through rawstat, and the
#      statistics match the analytic RC answer.
# Usage: rawfile_ngspice.sh BUILD_DIR SOURCE_DIR (as tests/CMakeLists.txt runs it).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

build=${1:?usage: rawfile_ngspice.sh BUILD_DIR SOURCE_DIR}
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not installed"
  exit 0
fi

find_prog() { # the program may sit in the build root or in tests/
  for p in "$build/$1" "$build/tests/$1"; do
    [ -x "$p" ] && { echo "$p"; return 0; }
  done
  echo "rawfile_ngspice: $1 not found under $build" >&2
  return 1
}
emit=$(find_prog test_output) || exit 1
rawstat=$(find_prog rawstat) || exit 1

lib_tmpdir ngspice

# Compare two numbers to a relative tolerance.
near() { # near GOT WANT RELTOL
  awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN {
    d = g - w; if (d < 0) d = -d; s = w < 0 ? -w : w; if (s < 1e-30) s = 1e-30
    exit !(g != "" && d <= t * s) }'
}

# ngspice's `echo "$&vec"` prints a value with %g precision; each check line
# is "CHK <label> <value>".
run_ngspice() { # run_ngspice CIRFILE -> stdout of ngspice
  ngspice -b "$1" 2>"$1.err"
}
chk() { # chk OUTPUT LABEL WANT
  local got
  got=$(printf '%s\n' "$1" | awk -v l="$2" '$1 == "CHK" && $2 == l { print $3; exit }')
  if near "$got" "$3" 1e-9; then ok; else bad "ngspice $2 = '$got', want $3"; fi
}

# --- 1. ngspice loads ipsim's files ------------------------------------------
"$emit" --emit "$tmp" || { echo "FAIL: test_output --emit"; exit 1; }

cat >"$tmp/load.cir" <<EOF
load ipsim rawfiles
.control
load $tmp/ipsim_bin.raw
let a = v(n1)[4]
let b = i(v1)[10]
let n = length(time)
let t = time[10]
echo "CHK bin_v \$&a"
echo "CHK bin_i \$&b"
echo "CHK bin_n \$&n"
echo "CHK bin_t \$&t"
write $tmp/ngspice_rewrite.raw
load $tmp/ipsim_ascii.raw
let a = v(n1)[7]
let n = length(time)
echo "CHK asc_v \$&a"
echo "CHK asc_n \$&n"
load $tmp/ipsim_snapshot.raw
let n = length(time)
let a = v(n1)[4]
echo "CHK snap_n \$&n"
echo "CHK snap_v \$&a"
.endc
.end
EOF
out=$(run_ngspice "$tmp/load.cir")
chk "$out" bin_v 2
chk "$out" bin_i -2.5
chk "$out" bin_n 11
chk "$out" bin_t 1e-3
chk "$out" asc_v 3.5
chk "$out" asc_n 11
chk "$out" snap_n 5
chk "$out" snap_v 2
if grep -qi "error" "$tmp/load.cir.err"; then bad "ngspice complained: $(head -3 "$tmp/load.cir.err")"; else ok; fi

# What ngspice wrote back after loading our file reads as the same waveform.
if "$rawstat" --compare "$tmp/ipsim_bin.raw" "$tmp/ngspice_rewrite.raw" --tol 1e-12 'v(n1)' 'i(v1)' \
  >"$tmp/cmp.txt"; then ok; else bad "ipsim -> ngspice write -> rawstat: $(cat "$tmp/cmp.txt")"; fi

# --- 2. raw_read reads ngspice's files ---------------------------------------
# RC charged by a step at t = 0: v(out) = 1 - exp(-t/tau), tau = 1 ms; over
# [0, 5 tau]: avg = 1 - (1 - e^-5)/5, and ∫v² = 5 - 2(1-e^-5) + (1-e^-10)/2 (tau units).
# The subcircuit (R+L, named x1.b / l.x1.l5 by ngspice) hangs on the source node.
deck() { # deck FILE EXTRA_CARDS
  cat >"$1" <<EOF
rc step
V1 in 0 PULSE(0 1 0 1n 1n 1 2)
R1 in out 1k
C1 out 0 1u
X1 in mysub
.subckt mysub a
R5 a b 1k
L5 b 0 1m
.ends
$2
.tran 2u 5m 0 2u
.end
EOF
}
deck "$tmp/rc.cir" ""
deck "$tmp/rc_ascii.cir" ".options filetype=ascii
.op"
ngspice -b "$tmp/rc.cir" -r "$tmp/rc.raw" >"$tmp/rc.log" 2>&1 || bad "ngspice rc.cir: $(tail -3 "$tmp/rc.log")"
ngspice -b "$tmp/rc_ascii.cir" -r "$tmp/rc_ascii.raw" >"$tmp/rca.log" 2>&1 ||
  bad "ngspice rc_ascii.cir: $(tail -3 "$tmp/rca.log")"
grep -aq "^Plotname: Operating Point" "$tmp/rc_ascii.raw" && ok || bad "expected an .op plot first"

want_avg=$(awk 'BEGIN { print 1 - (1 - exp(-5)) / 5 }')
want_rms=$(awk 'BEGIN { print sqrt((5 - 2 * (1 - exp(-5)) + (1 - exp(-10)) / 2) / 5) }')
for f in rc.raw rc_ascii.raw; do
  line=$("$rawstat" "$tmp/$f" --to 5m 'v(out)') || { bad "rawstat $f"; continue; }
  set -- $line
  near "$2" "$want_avg" 2e-3 && ok || bad "$f: avg v(out) $2, want $want_avg"
  near "$3" "$want_rms" 2e-3 && ok || bad "$f: rms v(out) $3, want $want_rms"
  near "$5" 0.9932621 2e-3 && ok || bad "$f: max v(out) $5, want 1-e^-5"
done

# Every spelling of ngspice's names is found (ngspice 39 writes v(out),
# i(v1), v(x1.b), i(l.x1.l5)).
if "$rawstat" "$tmp/rc.raw" out 'V(OUT)' 'v1#branch' 'i(v1)' 'x1.b' 'i(x1.l5)' 'i(l.x1.l5)' \
  >"$tmp/names.txt" 2>&1; then ok; else bad "name variants: $(cat "$tmp/names.txt")"; fi

# Binary and ASCII runs of the same deck agree; a changed deck does not.
"$rawstat" --compare "$tmp/rc.raw" "$tmp/rc_ascii.raw" --tol 1e-9 'v(out)' 'i(v1)' 'i(x1.l5)' \
  >"$tmp/cmp2.txt" && ok || bad "binary vs ascii: $(cat "$tmp/cmp2.txt")"
sed 's/^R1 in out 1k/R1 in out 1.2k/' "$tmp/rc.cir" >"$tmp/rc2.cir"
ngspice -b "$tmp/rc2.cir" -r "$tmp/rc2.raw" >/dev/null 2>&1
"$rawstat" --compare "$tmp/rc.raw" "$tmp/rc2.raw" --tol 0.01 'v(out)' >"$tmp/cmp3.txt"
[ $? -eq 4 ] && ok || bad "a 20% change in R should fail the comparison (exit 4): $(cat "$tmp/cmp3.txt")"

# A missing vector is an error with a message, exit 1 (bad input, as ipsim).
"$rawstat" "$tmp/rc.raw" 'v(nope)' >/dev/null 2>"$tmp/miss.txt"
[ $? -eq 1 ] && grep -q "no vector 'v(nope)'" "$tmp/miss.txt" && ok || bad "missing vector: $(cat "$tmp/miss.txt")"

# A binary file cut mid-point still reads, with a warning.
size=$(wc -c <"$tmp/rc.raw")
head -c $((size - 100)) "$tmp/rc.raw" >"$tmp/cut.raw"
"$rawstat" "$tmp/cut.raw" 'v(out)' >/dev/null 2>"$tmp/cut.txt" && grep -q "truncated" "$tmp/cut.txt" &&
  ok || bad "truncated ngspice file: $(cat "$tmp/cut.txt")"

lib_summary
