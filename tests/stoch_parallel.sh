#!/usr/bin/env bash
# stoch_parallel.sh — the statistics of a stochastic run do not depend on how
# the runs are spread: -j 1, -j 3 and (when built with MPI) mpirun -np 2 give
# bitwise the same rawfile data; --keep-samples keeps every run.
# Usage: stoch_parallel.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs stoch_parallel.sh "$@"
lib_tmpdir par
deck=$src/tests/stoch/rl_two.cir
data() { grep -av '^Date:' "$1"; } # the header's date is the only difference allowed
"$ipsim" -q -o "$tmp/j1.raw" "$deck" || { echo "FAIL: -j 1 run"; exit 1; }
"$ipsim" -q -j 3 --keep-samples -o "$tmp/j3.raw" "$deck" || { echo "FAIL: -j 3 run"; exit 1; }
if cmp -s <(data "$tmp/j1.raw") <(data "$tmp/j3.raw"); then echo "ok: -j 3 = -j 1 bitwise"; else
  echo "FAIL: -j 3 differs from -j 1"; fail=1; fi
n=$(ls "$tmp"/j3.s*.raw 2>/dev/null | wc -l)
rows=$(($(wc -l <"$tmp/j3.samples.csv") - 1))
if [ "$n" -gt 1 ] && [ "$n" = "$rows" ]; then echo "ok: --keep-samples kept $n runs"; else
  echo "FAIL: --keep-samples: $n rawfiles, $rows table rows"; fail=1; fi
# a run that crashes: named with its parameters, exit status 2, no output
IPSIM_TEST_CRASH_SAMPLE=2 "$ipsim" -q -j 2 -o "$tmp/crash.raw" "$deck" 2>"$tmp/crash.err"
rc=$?
if [ $rc = 2 ] && grep -q "sample 2 (r1:r=.*, vs=.*): crashed (signal 6" "$tmp/crash.err" && [ ! -e "$tmp/crash.raw" ]
then echo "ok: a crashed run is named: $(grep crashed "$tmp/crash.err")"
else echo "FAIL: crash of sample 2: exit $rc, $(cat "$tmp/crash.err")"; fail=1; fi
# MPI: only if this build has it (CI builds build-mpi with -DIPSIM_MPI=ON and runs this test there)
if grep -q '^IPSIM_MPI:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  mpi=(mpirun -np 2)
  # Open MPI refuses root without this, and 2 ranks on fewer cores without --oversubscribe
  [ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
  mpi+=(--oversubscribe)
  if "${mpi[@]}" "$ipsim" -q -o "$tmp/mpi.raw" "$deck" >"$tmp/mpi.log" 2>&1; then
    if cmp -s <(data "$tmp/j1.raw") <(data "$tmp/mpi.raw"); then echo "ok: mpirun -np 2 = one process, bitwise"
    else echo "FAIL: mpirun -np 2 differs from one process"; fail=1; fi
  else
    echo "FAIL: mpirun -np 2: $(tail -5 "$tmp/mpi.log")"; fail=1
  fi
else
  echo "skip: MPI test (this build has no IPSIM_MPI; configure with -DIPSIM_MPI=ON)"
fi
exit $fail
