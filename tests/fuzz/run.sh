#!/usr/bin/env bash
# run.sh — a bounded libFuzzer run of tests/fuzz/fuzz_netlist.
#
# Usage: tests/fuzz/run.sh FUZZ_BUILD_DIR SOURCE_DIR SECONDS [ARTIFACT_DIR] [libFuzzer args...]
# Seeds a temporary corpus with every deck of the repository (netlists/*.cir,
# tests/decks/*.cir, tests/bad/*.cir, tests/netlist/**/*.cir, and the
# hand-made seeds tests/fuzz/seeds/*.cir: BOM-led includes), runs the
# fuzzer for SECONDS in SOURCE_DIR/tests (so that the seeds' relative
# .include paths resolve), and exits non-zero if it found a crash, a leak,
# a timeout (5 s) or an out-of-memory (2 GB); the input is left in
# ARTIFACT_DIR (default: a temporary directory, printed).  FUZZ_CORPUS=DIR
# keeps the corpus in DIR (seeded as well) for a later, longer campaign.
set -u
build=${1:?usage: run.sh FUZZ_BUILD_DIR SOURCE_DIR SECONDS [ARTIFACT_DIR] [ARGS...]}
src=${2:?usage}
secs=${3:?usage}
art=${4:-}
shift $(($# < 4 ? $# : 4))
fuzz=$(cd "$build" && pwd)/tests/fuzz/fuzz_netlist
[ -x "$fuzz" ] || { echo "FAIL: $fuzz not built (cmake -DIPSIM_FUZZ=ON -DCMAKE_C_COMPILER=clang)"; exit 1; }
src=$(cd "$src" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ipsim_fuzz.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
corpus=${FUZZ_CORPUS:-$tmp/corpus}
mkdir -p "$corpus"
corpus=$(cd "$corpus" && pwd)
[ -n "$art" ] || art=$(mktemp -d "${TMPDIR:-/tmp}/ipsim_fuzz_art.XXXXXX")
mkdir -p "$art"
art=$(cd "$art" && pwd)
n=0
shopt -s globstar nullglob
for f in "$src"/netlists/*.cir "$src"/tests/decks/*.cir "$src"/tests/bad/*.cir "$src"/tests/ac/*.cir \
         "$src"/tests/netlist/**/*.cir "$src"/tests/fuzz/seeds/*.cir; do
  n=$((n + 1))
  cp "$f" "$corpus/seed$n.cir"
done
echo "fuzz_netlist: $n seeds, $secs s, artifacts in $art"
cd "$src/tests"
"$fuzz" -max_total_time="$secs" -timeout=5 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 -dict="$src/tests/fuzz/netlist.dict" -artifact_prefix="$art/" "$@" "$corpus" 2>&1 |
  sed '/Recommended dictionary/,/End of recommended dictionary/d' | tail -40
rc=${PIPESTATUS[0]}
if [ "$rc" -ne 0 ]; then
  echo "FAIL: fuzz_netlist exit $rc; reproduce with: (cd $src/tests && $fuzz $art/<crash-file>)"
  ls -l "$art"
  exit 1
fi
echo "fuzz_netlist: no crash in $secs s"
