#!/usr/bin/env bash
# fast_transients.sh — issue 15's "failures a user meets first": each a deck in
# tests/fast_transients/, run in ngspice and in ipsim, the quantity that matters compared
# within 1 % (FAST_TOL overrides).
#
# Each deck carries
#   * fast: SPEC [; SPEC ...]      SPEC = "at T VEC" (the value at time T: both simulators'
#                                  own points, interpolated), "avg T0 T1 VEC" (average over
#                                  the window), "max T0 T1 VEC" (the peak in the window)
#   * fast-ref: OTHER.cir          (optional) the deck ngspice runs for the reference, when
#                                  this one has cells that ngspice does not know (bridge6,
#                                  hbridge); default the deck itself
# The decks of NOSOLUTION have no solution: ipsim must refuse them (exit 1 or 2, no crash,
# no hang, no rawfile passed off as a result) with a message naming the element given there.
#
# XFAIL lists the decks today's engine (IDA, restart per event) fails; they are expected to
# pass with the new switching integrator (issue 15).  A deck of XFAIL that fails is reported
# "xfail" and counts as a pass; one that passes is "XPASS" and counts as a failure, so the
# list is kept honest: remove it from XFAIL.  FAST_XFAIL="..." replaces the list (FAST_XFAIL=
# with nothing: every deck must pass); FAST_ONLY="a b" runs only the named decks;
# FAST_IPSIM_ARGS="..." adds ipsim options to every run.  The summary table names every
# deck's result, its quantities (ngspice | ipsim) and ipsim's --stats line.
#
# Usage: fast_transients.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs fast_transients.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir fast

DIR=$src/tests/fast_transients
TOL=${FAST_TOL:-0.01}
DECKS="rect6_tstep2m rect6_nodamp_tstep2m rect6_cell_tstep2m rect6_cell_avg_tstep2m
  rect6_cell_rp0_tstep2m rail_tstep2m rail_cells_tstep2m rail_cells_avg_tstep5m
  cap_share_ron1u cap_share_ron10u src_onto_ron1u src_onto_ron10u halfwave_ls pf_node lcut_spike"
# deck:element the refusal must name
NOSOLUTION="nosolution_selfsw:s1 nosolution_selfsw_op:s1 nosolution_lcut:l1"
# Still failing with the TR-BDF2 engine: a six-pulse bridge whose line inductors have no
# damping resistors (and bridge6 with rp=0) chatters at the end of each commutation -- the
# outgoing diode's inductor current is cut at the located zero crossing, the residue of the
# location (~1e-9 A) into gmin forward-biases its neighbour, and the two flip for ever
# (10,000 events in 0.1 us, stopped by the chattering error).  ngspice's exponential
# diode has no such corner.  Everything else of issue 15's list passes.
# rect6_nodamp_tstep2m passes since the multi-segment diode (issue 16): its low-current
# segments damp what the single line cut
XFAIL_DEFAULT="rect6_cell_rp0_tstep2m"
XFAIL=${FAST_XFAIL-$XFAIL_DEFAULT}

if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not found; the references are ngspice's"
  exit 0
fi
in_list() { printf ' %s ' $2 | grep -q " $1 "; }
selected() { [ -z "${FAST_ONLY:-}" ] || in_list "$1" "$FAST_ONLY"; }

# value RAW KIND A B VEC: the quantity from a rawfile (empty if rawstat cannot give it)
value() {
  local raw=$1 kind=$2 a=$3 b=$4 vec=$5
  case $kind in
    at) # the average over [T - 1e-9 T, T]: the interpolated value at T to 1e-9 of the time
      "$rawstat" "$raw" --from "$(awk -v t="$a" 'BEGIN { printf "%.15g", t * (1 - 1e-9) }')" --to "$a" "$vec" 2>/dev/null |
        awk '{ print $2 }' ;;
    avg) "$rawstat" "$raw" --from "$a" --to "$b" "$vec" 2>/dev/null | awk '{ print $2 }' ;;
    max) "$rawstat" "$raw" --from "$a" --to "$b" "$vec" 2>/dev/null | awk '{ print $5 }' ;;
  esac
}
# specs DECK: one "KIND A B VEC" per line from its "* fast:" line ("at T VEC" -> "at T - VEC"),
# times with SPICE's scale suffixes (20u, 0.7m) as plain numbers for rawstat
specs() {
  sed -n 's/^\* fast: //p' "$1" | tr ';' '\n' | awk '
    function num(s,   k, f) {
      k = substr(s, length(s)); f = 1
      if (k == "f") f = 1e-15; else if (k == "p") f = 1e-12; else if (k == "n") f = 1e-9
      else if (k == "u") f = 1e-6; else if (k == "m") f = 1e-3; else if (k == "k") f = 1e3
      if (f != 1) s = substr(s, 1, length(s) - 1)
      return s * f }
    NF == 3 { printf "%s %.12g - %s\n", $1, num($2), $3 }
    NF == 4 { printf "%s %.12g %.12g %s\n", $1, num($2), num($3), $4 }'
}
# ref_of DECKNAME: the deck ngspice runs for it
ref_of() {
  local r
  r=$(sed -n 's/^\* fast-ref: *\([^ ]*\)\.cir.*/\1/p' "$DIR/$1.cir")
  echo "${r:-$1}"
}
# run_ngspice REFNAME: $tmp/ng_REFNAME.raw, once per reference deck.  ngspice runs a copy of
# the deck with ".save" of the vectors the decks that use it compare (the rawfile of all of
# rail_tstep2m's vectors is 100 MB, slow to write and to read), in the deck's directory.
run_ngspice() {
  [ -e "$tmp/ng_$1.raw" ] && return 0
  [ -e "$tmp/ng_$1.failed" ] && return 1
  local d vecs=""
  for d in $DECKS; do
    [ "$(ref_of "$d")" = "$1" ] && vecs="$vecs $(specs "$DIR/$d.cir" | awk '{ printf "%s ", $4 }')"
  done
  vecs=$(printf '%s\n' $vecs | sort -u | tr '\n' ' ')
  awk -v l=".save $vecs" '!done && tolower($1) == ".tran" { print l; done = 1 } { print }' \
    "$DIR/$1.cir" >"$tmp/ref_$1.cir"
  if (cd "$DIR" && timeout 300 ngspice -b "$tmp/ref_$1.cir" -r "$tmp/ng_$1.raw") >"$tmp/ng_$1.log" 2>&1 &&
    ! grep -qiE 'aborted|timestep too small' "$tmp/ng_$1.log"; then
    return 0
  fi
  touch "$tmp/ng_$1.failed"
  return 1
}
now() { date +%s.%N; }

ROWS=$tmp/rows.txt
: >"$ROWS"
xfails=0 xpasses=0
for name in $DECKS; do
  selected "$name" || continue
  deck=$DIR/$name.cir
  [ -e "$deck" ] || { bad "$name: no deck $deck"; continue; }
  ref=$(ref_of "$name")
  expect=pass
  in_list "$name" "$XFAIL" && expect=xfail
  if ! run_ngspice "$ref"; then
    bad "$name: ngspice failed on $ref.cir: $(grep -iE 'error|abort|too small' "$tmp/ng_$ref.log" | head -2 | tr '\n' ' ')"
    continue
  fi
  t0=$(now)
  # shellcheck disable=SC2086  # FAST_IPSIM_ARGS is word-split on purpose
  (cd "$DIR" && timeout 120 "$ipsim" -q --stats ${FAST_IPSIM_ARGS:-} -o "$tmp/$name.raw" "$name.cir") 2>"$tmp/$name.err"
  rc=$?
  t1=$(now)
  wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
  stats=$(grep -m1 '^ipsim: [0-9]* unknowns' "$tmp/$name.err")
  ok_all=1 why="" qs=""
  if [ $rc != 0 ]; then
    ok_all=0
    why="ipsim exit $rc: $(grep -m1 -E 'error' "$tmp/$name.err" | cut -c1-160)"
  fi
  while read -r kind a b vec; do
    n=$(value "$tmp/ng_$ref.raw" "$kind" "$a" "$b" "$vec")
    i=""
    [ $rc = 0 ] && i=$(value "$tmp/$name.raw" "$kind" "$a" "$b" "$vec")
    if [ "$b" = - ]; then q="$kind $a $vec"; else q="$kind $a..$b $vec"; fi
    r=$(awk -v n="$n" -v i="$i" 'BEGIN { if (n == "" || i == "") { print "-"; exit }
      d = n - i; if (d < 0) d = -d; m = n < 0 ? -n : n; if ((i < 0 ? -i : i) > m) m = (i < 0 ? -i : i)
      printf "%.2e", (m > 0 ? d / m : 0) }')
    qs="$qs; $q: $n | ${i:-none} ($r)"
    [ -z "$n" ] && { ok_all=0; why="${why:+$why; }no ngspice value of $q"; }
    if [ $rc = 0 ] && ! awk -v r="$r" -v t="$TOL" 'BEGIN { exit !(r != "-" && r <= t) }'; then
      ok_all=0
      why="${why:+$why; }$q: ipsim ${i:-none} vs ngspice $n"
    fi
  done < <(specs "$deck")
  [ -n "$qs" ] || { ok_all=0; why="no '* fast:' line"; }
  if [ $ok_all = 1 ] && [ $expect = pass ]; then
    result=pass; ok
  elif [ $ok_all = 1 ]; then
    result=XPASS; xpasses=$((xpasses + 1))
    bad "$name passes now: remove it from XFAIL in tests/fast_transients.sh"
  elif [ $expect = xfail ]; then
    result=xfail; xfails=$((xfails + 1)); ok
  else
    result=FAIL
    bad "$name: $why"
  fi
  printf '%-24s %-5s %5ss  %s\n%26s%s\n%26s%s\n' "$name" "$result" "$wall" "${qs#; }" "" \
    "${stats:-no stats}" "" "${why:+why: }$why" >>"$ROWS"
done

# decks without a solution: a refusal naming the element, never a result
for entry in $NOSOLUTION; do
  name=${entry%%:*} el=${entry#*:}
  selected "$name" || continue
  # without IPSIM_CHECK (ctest sets it): the message a user of a release build gets
  (cd "$DIR" && env -u IPSIM_CHECK timeout 120 "$ipsim" -q -o "$tmp/$name.raw" "$name.cir") 2>"$tmp/$name.err"
  rc=$?
  msg=$(grep -m1 'error' "$tmp/$name.err" | cut -c1-220)
  expect=pass
  in_list "$name" "$XFAIL" && expect=xfail
  # a build without NDEBUG (the ASan CI build) always runs the restart check of sol_tran.c,
  # which refuses the chattering state first, by its own message (naming the capacitor)
  if { [ $rc = 1 ] || [ $rc = 2 ]; } && { grep -qiw "$el" "$tmp/$name.err" ||
    grep -q 'inconsistent state after an event' "$tmp/$name.err"; }; then
    if [ $expect = pass ]; then
      result=pass; ok
    else
      result=XPASS; xpasses=$((xpasses + 1))
      bad "$name passes now: remove it from XFAIL in tests/fast_transients.sh"
    fi
  elif [ $expect = xfail ]; then
    result=xfail; xfails=$((xfails + 1)); ok
  else
    result=FAIL; bad "$name: exit $rc (want 1 or 2 and a message naming $el): ${msg:-no message}"
  fi
  printf '%-24s %-5s  exit %s, must name %s: %s\n' "$name" "$result" "$rc" "$el" "${msg:-no message}" >>"$ROWS"
done

echo "deck                     result wall   quantity: ngspice | ipsim (rel. diff), tolerance $TOL"
cat "$ROWS"
echo "today's engine: $xfails expected failures (XFAIL), $xpasses unexpected passes"
lib_summary
