#!/usr/bin/env bash
# shellcheck disable=SC2154,SC2317  # W_*, C_* are set by eval in timed(); *_in run through it
# bench_rails.sh -- wall time and agreement of ipsim against ngspice on the rail decks of
# validation/bench/ (issue 15): rail5_4160.cir (one 4160 V rail, five H-bridges),
# rail3_690.cir (690 V, three H-bridges), rails3_15.cir (three rails, 15 H-bridges, one
# source).  Plain ngspice decks: SW switches and D diodes in subcircuits.
#
#   bash validation/bench_rails.sh [BUILD_DIR [SOURCE_DIR]]
#
# BUILD_DIR defaults to ./build, SOURCE_DIR to the directory above this script.  For each
# deck, one run after the other (never two at once, so the timings do not share cores):
# ngspice, ipsim as the deck stands, and -- when BENCH_IPSIM_ARGS, BENCH_IPSIM_LINE or
# BENCH_IPSIM_BIN is set -- ipsim a second time with those, so an old and a new engine (or
# two methods) are compared in one run on the same machine.
#
# Environment:
#   BENCH_DECKS="a.cir b.cir"  decks to run (default the three above); each needs a line
#                     "* bench: from T0 to T1 avg VEC... rms VEC..." naming the window and
#                     the vectors whose average resp. RMS are compared (or an "* xcheck:"
#                     line, as netlists/rail.cir's: "dc" vectors as avg, "ac" as rms)
#   BENCH_IPSIM_ARGS  extra ipsim options for the variant run (word-split), e.g. "--fidelity
#                     switching"; --stats is always given
#   BENCH_IPSIM_LINE  a deck line for the variant run, e.g. ".options method=gear": written
#                     into a copy of the deck just before its .tran card (a deck of this
#                     directory: the copy lives in a temporary directory, so relative
#                     .include paths would not resolve)
#   BENCH_IPSIM_BIN   another ipsim executable for the variant run (e.g. main's build, to
#                     compare an old engine with the new one)
#   BENCH_NGSPICE_LINE  the same for the ngspice run (e.g. ".options maxstep=..." to tune it)
#   BENCH_NGSPICE=0   skip ngspice (no ratios, no reference averages)
#   BENCH_REPEAT=N    run each simulator N times, report the least wall and CPU time
#   BENCH_KEEP=1      keep the rawfiles and logs
#
# Prints per deck: wall and CPU (user + sys) time of each run, the ngspice/ipsim ratios, ipsim's --stats line,
# ngspice's number of time points, and over the window the average / RMS of each vector
# with the relative difference |a-b|/max(|a|,|b|) against ngspice; then a summary table.
# Exit 1 if a run fails, 0 otherwise (a measurement: the checks are in tests/).

set -u
HERE=$(cd "$(dirname "$0")" && pwd)
BUILD=$(cd "${1:-build}" && pwd) || { echo "no build dir ${1:-build}"; exit 1; }
SRC=$(cd "${2:-$HERE/..}" && pwd) || exit 1
DECKS=${BENCH_DECKS:-"$SRC/validation/bench/rail5_4160.cir $SRC/validation/bench/rail3_690.cir $SRC/validation/bench/rails3_15.cir"}
VARIANT=0
[ -n "${BENCH_IPSIM_ARGS:-}" ] || [ -n "${BENCH_IPSIM_LINE:-}" ] || [ -n "${BENCH_IPSIM_BIN:-}" ] && VARIANT=1
NG=${BENCH_NGSPICE:-1}

find_tool() {
  local d
  for d in "$BUILD" "$BUILD/src" "$BUILD/bin" "$BUILD/tools" "$BUILD/src/tools"; do
    if [ -x "$d/$1" ]; then echo "$d/$1"; return 0; fi
  done
  return 1
}
IPSIM=$(find_tool ipsim) || { echo "ipsim not found in $BUILD"; exit 1; }
RAWSTAT=$(find_tool rawstat) || { echo "rawstat not found in $BUILD"; exit 1; }
if [ "$NG" = 1 ] && ! command -v ngspice >/dev/null 2>&1; then echo "ngspice not installed (BENCH_NGSPICE=0 skips it)"; exit 1; fi

WORK=$(mktemp -d "${TMPDIR:-/tmp}/ipsim-bench.XXXXXX") || exit 1
trap '[ "${BENCH_KEEP:-0}" = 1 ] && echo "rawfiles kept in $WORK" || rm -rf "$WORK"' EXIT

# with_line DECK LINE OUT: DECK with LINE inserted before its first .tran card
with_line() {
  awk -v l="$2" '!done && tolower($1) == ".tran" { print l; done = 1 } { print }' "$1" >"$3"
}
# timed TAG LOG CMD...: runs CMD BENCH_REPEAT times (default 1), its stdout and stderr to
# LOG; sets W_TAG (wall s) and C_TAG (user + sys CPU s, children included: the figure that
# other load on the machine disturbs least), each the least of the runs; returns the last
# run's status
TIMEFORMAT='%R %U %S'
timed() {
  local tag=$1 log=$2 st k w u s bw="" bc="" c
  shift 2
  for ((k = 0; k < ${BENCH_REPEAT:-1}; k++)); do
    { time "$@" >"$log" 2>&1; } 2>"$WORK/$tag.time"
    st=$?
    read -r w u s <"$WORK/$tag.time"
    c=$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')
    bw=$(awk -v a="$bw" -v b="$w" 'BEGIN { print (a == "" || b < a) ? b : a }')
    bc=$(awk -v a="$bc" -v b="$c" 'BEGIN { print (a == "" || b < a) ? b : a }')
    [ $st = 0 ] || break
  done
  eval "W_$tag=$bw C_$tag=$bc"
  return $st
}
# run_ipsim TAG DECK [ARGS...]: wall/CPU in W_TAG/C_TAG; --stats line in $WORK/TAG.stats
ipsim_in() { local deck=$1; shift; (cd "$(dirname "$deck")" && "$BIN" "$@" "$deck"); }
run_ipsim() {
  local tag=$1 deck=$2 BIN=$IPSIM
  [ "$tag" = var ] && BIN=${BENCH_IPSIM_BIN:-$IPSIM}
  shift 2
  timed "$tag" "$WORK/$tag.log" ipsim_in "$deck" --quiet --stats "$@" -o "$WORK/$tag.raw" ||
    { echo "ipsim ($tag) failed:"; tail -5 "$WORK/$tag.log"; return 1; }
  grep -m1 '^ipsim: ' "$WORK/$tag.log" >"$WORK/$tag.stats"
}
# stats_of TAG: rawstat over the window of every vector of the deck, one call per rawfile
# (ngspice's are 100+ MB), into $WORK/TAG.vstat
stats_of() {
  # shellcheck disable=SC2086  # the vector lists are word-split on purpose
  "$RAWSTAT" "$WORK/$1.raw" --from "$FROM" --to "$TO" $AVGV $RMSV >"$WORK/$1.vstat"
}
# stat TAG VEC COL: column COL (2 avg, 3 rms) of VEC's line in $WORK/TAG.vstat
stat() { awk -v v="$2" -v c="$3" '$1 == v { print $c; exit }' "$WORK/$1.vstat"; }
rel() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a)
  if ((b < 0 ? -b : b) > m) m = (b < 0 ? -b : b); printf "%.2e", (m > 0 ? d / m : 0) }'; }
maxd() { if [ "$NG" = 1 ]; then awk -v w="$1" 'BEGIN { printf "%.1e", w }'; else echo -; fi; }
ratio() { awk -v n="$1" -v i="$2" 'BEGIN { if (n == "" || i <= 0) print "-"; else printf "%.2f", n / i }'; }

echo "host:    $(uname -n), $(nproc 2>/dev/null || echo '?') cores, $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')"
[ "$NG" = 1 ] && echo "ngspice: $(ngspice -v 2>/dev/null | grep -m1 -i 'ngspice' | sed 's/^[* ]*//')"
echo "ipsim:   $IPSIM ($("$IPSIM" --version 2>/dev/null | head -1))"
[ "$VARIANT" = 1 ] && echo "variant: ${BENCH_IPSIM_BIN:-ipsim} ${BENCH_IPSIM_ARGS:-} ${BENCH_IPSIM_LINE:+(deck line '$BENCH_IPSIM_LINE')}"
[ -n "${BENCH_NGSPICE_LINE:-}" ] && echo "ngspice deck line: '$BENCH_NGSPICE_LINE'"
SUMMARY="$WORK/summary.txt"
: >"$SUMMARY"
rc=0
for deck in $DECKS; do
  deck=$(cd "$(dirname "$deck")" && pwd)/$(basename "$deck")
  name=$(basename "$deck" .cir)
  # the "* bench:" line, else the "* xcheck:" line of tests/ngspice_xcheck.sh (dc -> avg, ac -> rms)
  bl=$(grep -m1 '^\* bench:' "$deck") ||
    bl=$(grep -m1 '^\* xcheck:' "$deck" | sed -e 's/ dc / avg /' -e 's/ ac / rms /') ||
    { echo "$deck: no '* bench:' or '* xcheck:' line"; rc=1; continue; }
  read -r FROM TO <<<"$(echo "$bl" | awk '{ print $4, $6 }')"
  AVGV=$(echo "$bl" | awk '{ m = ""; for (i = 7; i <= NF; i++) { if ($i == "avg" || $i == "rms") m = $i; else if (m == "avg") printf "%s ", $i } }')
  RMSV=$(echo "$bl" | awk '{ m = ""; for (i = 7; i <= NF; i++) { if ($i == "avg" || $i == "rms") m = $i; else if (m == "rms") printf "%s ", $i } }')
  echo
  echo "=== $name ($deck), window $FROM .. $TO s"
  W_ng="" C_ng=""
  if [ "$NG" = 1 ]; then
    ngdeck=$deck
    if [ -n "${BENCH_NGSPICE_LINE:-}" ]; then ngdeck="$WORK/${name}_ng.cir"; with_line "$deck" "$BENCH_NGSPICE_LINE" "$ngdeck"; fi
    ngspice_in() { (cd "$(dirname "$deck")" && ngspice -b "$1" -r "$WORK/ng.raw"); }
    timed ng "$WORK/ng.log" ngspice_in "$ngdeck"
    ngrc=$?
    if [ $ngrc != 0 ] || grep -qiE 'aborted|timestep too small' "$WORK/ng.log"; then
      echo "ngspice failed (exit $ngrc):"; grep -iE 'error|abort|too small' "$WORK/ng.log" | head -5; rc=1; continue
    fi
    ngpts=$(grep -a -m1 '^No. Points:' "$WORK/ng.raw" | awk '{ print $3 }')
  fi
  run_ipsim ip "$deck" || { rc=1; continue; }
  if [ "$VARIANT" = 1 ]; then
    vdeck=$deck
    if [ -n "${BENCH_IPSIM_LINE:-}" ]; then vdeck="$WORK/${name}_var.cir"; with_line "$deck" "$BENCH_IPSIM_LINE" "$vdeck"; fi
    # shellcheck disable=SC2086  # the options are word-split on purpose
    run_ipsim var "$vdeck" ${BENCH_IPSIM_ARGS:-} || { rc=1; continue; }
  fi
  [ "$NG" = 1 ] && printf 'ngspice  wall %8.3f s  cpu %8.3f s  (%s time points; its own "analysis time" %s s)\n' \
    "$W_ng" "$C_ng" "$ngpts" "$(sed -n 's/.*Total analysis time (seconds) = *//p' "$WORK/ng.log" | head -1)"
  printf 'ipsim    wall %8.3f s  cpu %8.3f s  ratio ngspice/ipsim: wall %s, cpu %s\n' "$W_ip" "$C_ip" \
    "$(ratio "$W_ng" "$W_ip")" "$(ratio "$C_ng" "$C_ip")"
  echo "         $(cat "$WORK/ip.stats")"
  if [ "$VARIANT" = 1 ]; then
    printf 'variant  wall %8.3f s  cpu %8.3f s  ratio ngspice/variant: wall %s, cpu %s; ipsim/variant: wall %s\n' \
      "$W_var" "$C_var" "$(ratio "$W_ng" "$W_var")" "$(ratio "$C_ng" "$C_var")" "$(ratio "$W_ip" "$W_var")"
    echo "         $(cat "$WORK/var.stats")"
  fi
  stats_of ip || { rc=1; continue; }
  if [ "$NG" = 1 ]; then stats_of ng || { rc=1; continue; }; fi
  if [ "$VARIANT" = 1 ]; then stats_of var || { rc=1; continue; }; fi
  hdr=$(printf '%-9s %-4s %14s %14s %10s' vector stat ngspice ipsim rel.diff)
  [ "$VARIANT" = 1 ] && hdr="$hdr $(printf '%14s %10s' variant rel.diff)"
  echo "$hdr"
  worst=0 worstv=0
  for kind in avg rms; do
    if [ $kind = avg ]; then vs=$AVGV col=2; else vs=$RMSV col=3; fi
    for v in $vs; do
      i=$(stat ip "$v" $col)
      n="" r="-"
      if [ "$NG" = 1 ]; then n=$(stat ng "$v" $col); r=$(rel "$n" "$i"); fi
      line=$(printf '%-9s %-4s %14.6g %14.6g %10s' "$v" $kind "${n:-0}" "$i" "$r")
      [ "$NG" = 1 ] || line=$(printf '%-9s %-4s %14s %14.6g %10s' "$v" $kind - "$i" -)
      [ "$r" != "-" ] && worst=$(awk -v a="$worst" -v b="$r" 'BEGIN { print (b > a ? b : a) }')
      if [ "$VARIANT" = 1 ]; then
        x=$(stat var "$v" $col)
        rv="-"
        [ "$NG" = 1 ] && rv=$(rel "$n" "$x") && worstv=$(awk -v a="$worstv" -v b="$rv" 'BEGIN { print (b > a ? b : a) }')
        line="$line $(printf '%14.6g %10s' "$x" "$rv")"
      fi
      echo "$line"
    done
  done
  steps=$(grep -o '[0-9]* steps' "$WORK/ip.stats" | awk '{ print $1 }')
  events=$(grep -o '[0-9]* events' "$WORK/ip.stats" | awk '{ print $1 }')
  srow=$(printf '%-11s %9s %8s %7s %7s %9s %8s %9s' "$name" "${W_ng:--}" "$W_ip" "$(ratio "$W_ng" "$W_ip")" \
    "$(ratio "$C_ng" "$C_ip")" "$steps" "$events" "$(maxd "$worst")")
  if [ "$VARIANT" = 1 ]; then
    vsteps=$(grep -o '[0-9]* steps' "$WORK/var.stats" | awk '{ print $1 }')
    srow="$srow $(printf '%8s %7s %7s %9s %9s' "$W_var" "$(ratio "$W_ng" "$W_var")" "$(ratio "$C_ng" "$C_var")" \
      "$vsteps" "$(maxd "$worstv")")"
  fi
  echo "$srow" >>"$SUMMARY"
  if [ "${BENCH_KEEP:-0}" = 1 ]; then
    for f in "$WORK"/ng.raw "$WORK"/ip.raw "$WORK"/var.raw; do [ -e "$f" ] && mv "$f" "${f%.raw}_$name.raw"; done
  fi
done

echo
echo "summary (wall s; ngspice/ipsim ratios of wall and of CPU time; max rel.diff of the averages/RMS against ngspice)"
h=$(printf '%-11s %9s %8s %7s %7s %9s %8s %9s' deck ngspice ipsim wall/x cpu/x steps events maxdiff)
[ "$VARIANT" = 1 ] && h="$h $(printf '%8s %7s %7s %9s %9s' variant wall/x cpu/x steps maxdiff)"
echo "$h"
cat "$SUMMARY"
exit $rc
