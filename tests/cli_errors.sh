#!/usr/bin/env bash
# cli_errors.sh — malformed and ill-posed decks (tests/bad/) through the
# command line.  For each: ipsim must exit with the given status (1 bad input,
# 2 solver failure) -- never 0, never a signal --, print "file:line:" of the
# offending line where one applies and a fragment of the expected message on
# stderr, and give up in under a second.  Then a few command-line misuses.
#
# Usage: cli_errors.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs cli_errors.sh "$@"
lib_need "$ipsim"
bad_dir=$src/tests/bad
lib_tmpdir cli

# expect DECK STATUS WHERE FRAGMENT
#   WHERE: "FILE:LINE" that must appear as "FILE:LINE:" (FILE relative to
#   tests/bad, as the message names it), or "-" when no line applies.
expect() { # expect DECK WANT_RC FILE:LINE|- FRAGMENT [MAX_MS]
  local deck=$1 want_rc=$2 where=$3 frag=$4 max_ms=${5:-1000}
  local path=$bad_dir/$deck err=$tmp/err.txt
  local t0 t1 rc ms
  t0=$(date +%s%N)
  timeout 5 "$ipsim" -q -o "$tmp/x.raw" "$path" >"$tmp/out.txt" 2>"$err"
  rc=$?
  t1=$(date +%s%N)
  ms=$(((t1 - t0) / 1000000))
  if [ "$rc" -ge 124 ]; then
    bad "$deck: exit $rc (timeout or signal): $(head -3 "$err")"
    return
  fi
  if [ "$rc" -eq "$want_rc" ]; then ok; else bad "$deck: exit $rc, want $want_rc: $(head -3 "$err")"; fi
  if [ "$where" != "-" ]; then
    if grep -qF "$bad_dir/$where:" "$err"; then ok; else
      bad "$deck: stderr does not name $where: $(head -3 "$err")"
    fi
  fi
  if grep -qiF -- "$frag" "$err"; then ok; else bad "$deck: stderr lacks '$frag': $(head -3 "$err")"; fi
  if [ "$ms" -lt "$max_ms" ]; then ok; else bad "$deck: took $ms ms"; fi
  if grep -qE "AddressSanitizer|runtime error|Segmentation" "$err"; then bad "$deck: sanitizer/crash report"; else ok; fi
}

# --- the front end: syntax ---------------------------------------------------
expect letter.cir 1 letter.cir:3 "unknown element type 'q'"
expect suffix.cir 1 suffix.cir:3 "malformed number near '1.2.3k'"
expect nonnum.cir 1 nonnum.cir:3 "near 'abc'"
expect huge.cir 1 huge.cir:3 "out of range near '1e400'"
expect subckt.cir 1 subckt.cir:3 "unterminated subcircuit 'half'"
expect rec_top.cir 1 rec_b.inc:3 "recursive .include"
expect noinc.cir 1 noinc.cir:4 "cannot open include file"
expect dup.cir 1 dup.cir:4 "duplicate element name 'r1'"
expect missnode.cir 1 missnode.cir:3 "needs 2 nodes"

# --- directives --------------------------------------------------------------
expect notran.cir 1 - "no .tran or .ac analysis"
expect tstep0.cir 1 tstep0.cir:4 "tstep must be positive"
expect tstepneg.cir 1 tstepneg.cir:4 "tstep must be positive"
expect tstop.cir 1 tstop.cir:4 "tstep is larger than tstop"
expect option.cir 1 option.cir:4 "unknown option near 'frobnicate'"
expect directive.cir 1 directive.cir:4 "unsupported directive '.foo'"
expect save.cir 1 save.cir:4 "no such vector 'v(nothere)'"
expect ic_node.cir 1 ic_node.cir:5 "no node named 'nothere'"
# stochastic analysis (.SAMPLING, .options SAMPLES)
expect s_name.cir 1 s_name.cir:5 "no top-level .param named 'nosuch'"
expect s_elparam.cir 1 s_elparam.cir:5 "element r1 has no numeric parameter 'q'"
expect s_type.cir 1 s_type.cir:6 "type must be uniform, normal or lognormal near 'weibull'"
expect s_len.cir 1 s_len.cir:6 "list length differs from the number of param= names"
expect s_opt.cir 1 s_opt.cir:7 "unknown SAMPLES option"
expect s_nosamples.cir 1 s_nosamples.cir:6 "need .options SAMPLES numsamples="
expect s_bounds.cir 1 s_bounds.cir:6 "upper bound must exceed the lower bound"
expect s_huge.cir 1 s_huge.cir:6 "needs more than a million runs (grid=sparse needs far fewer)"
expect s_fail.cir 2 s_fail.cir:4 "sample 0 (c1:c=-0.549193338): bad input (exit 1)"

# --- element cards -----------------------------------------------------------
expect nomodel.cir 1 nomodel.cir:4 "unknown model near 'dnothere'"
expect wrongmodel.cir 1 wrongmodel.cir:5 "of type 'sw', expected 'd'"
# the diode-bridge cell (bridge6.c)
expect b6_nodes.cir 1 b6_nodes.cir:5 "expected 5 nodes (a b c p n)"
expect b6_fidelity.cir 1 b6_fidelity.cir:7 "fidelity must be 'switching' or 'average'"
expect b6_rp.cir 1 b6_rp.cir:7 "rp damps ls: it needs ls > 0"
expect b6_short.cir 1 b6_short.cir:6 "three ac terminals must be different nodes"
expect b6_avg_ind.cir 1 b6_avg_ind.cir:10 "reached only through inductors"
# B sources: the expression's error names what is wrong, at its column (never "unknown
# function 'v'": v() and i() read the solution)
expect bexpr_fn.cir 1 bexpr_fn.cir:4 "b1: in the expression 'v(a) * foo(2)': unknown function 'foo' near 'foo(2)'"
expect bexpr_end.cir 1 bexpr_end.cir:5 "unexpected end of expression"
expect bexpr_name.cir 1 bexpr_name.cir:5 "unknown name 'gain' (not a .param, time, pi, v() or i())"
expect bexpr_ref.cir 1 bexpr_ref.cir:5 "b4: 'r1' has no branch current to sense"
expect dmodel.cir 1 dmodel.cir:5 "IS, N and INOM must be positive"
expect inom.cir 1 inom.cir:4 "unknown diode parameter near 'foo'"
expect k_nonind.cir 1 k_nonind.cir:5 "'r1' is not an inductor"
expect kcoef.cir 1 kcoef.cir:6 "coupling coefficient must be in (-1, 1]"
expect f_missing.cir 1 f_missing.cir:4 "controlling element 'vnone' not found"
expect h_res.cir 1 h_res.cir:4 "'r1' has no branch current"
expect pwl.cir 1 pwl.cir:2 "PWL times must not decrease"
expect sin.cir 1 sin.cir:2 "SIN needs at least vo and va"
expect paren.cir 1 paren.cir:2 "missing ')'"
expect srcspec.cir 1 srcspec.cir:2 "unknown source specification near 'sine'"
expect rzero.cir 1 rzero.cir:3 "zero resistance"
expect cneg.cir 1 cneg.cir:4 "capacitance must be positive"
expect extra.cir 1 extra.cir:4 "unexpected extra token near '7'"
expect empty.cir 1 - "no elements"

# --- ill-posed circuits: caught by the topology checks before any solving ---
# (src/analysis/checks.c; these two failed in the DC solve, exit 2, before)
expect vloop.cir 1 vloop.cir:3 "v2 closes a loop of voltage sources (v2 at line 3, v1 at line 2)"
expect vl_loop.cir 1 vl_loop.cir:3 "l1 closes a loop of voltage sources and inductors"

# --- ill-posed switching: no consistent state, or chattering ------------------
expect selfswitch.cir 2 - "no consistent switching state: s1 keeps flipping"
# (it has to simulate 6 ms before the chattering starts: 0.15 s, more under ASan)
expect chatter.cir 2 - "chattering: 10000 switching events" 10000

# --- topology checks (src/analysis/checks.c) ---------------------------------
expect floating.cir 1 floating.cir:3 "node 'm' has no DC path to ground (only capacitors/current sources reach it: c1 at line 3, c2 at line 4)"
expect icut.cir 1 icut.cir:2 "node 'a' has no DC path to ground"
expect icut.cir 1 icut.cir:2 "a cut-set of current sources and capacitors"
expect iopen.cir 1 iopen.cir:4 "node 'b' has no path to ground (only current sources reach it: i1 at line 4, i2 at line 5)"
expect eloop.cir 1 eloop.cir:5 "e1 closes a loop of voltage sources (e1 at line 5, v1 at line 2)"
expect sense_open.cir 1 sense_open.cir:4 "node 'ctl' has no path to ground (only control inputs reach it: e1"
expect sub_float.cir 1 sub_float.cir:3 "node 'x1.mid' has no DC path to ground"
expect sm_exc_ta.cir 1 sm_exc_ta.cir:3 "exc=1 needs tr > 0, ta > 0"
expect sm_vref_step.cir 1 sm_vref_step.cir:8 "a reference step needs both vref1 and tvref"
expect holtrop_year.cir 1 holtrop_year.cir:3 "holtrop must be 0 (table), 1982 or 1984"
expect holtrop_cp.cir 1 holtrop_cp.cir:3 "CP = vol/(l b t cm) must be in (0.3, 0.95)"
expect im_nodes.cir 1 im_nodes.cir:4 "phases=3 needs 7 nodes (a1 b1 ... a3 b3 shaft) before the model name, found 6"
expect im_phases4.cir 1 im_phases4.cir:5 "phases must be an odd number from 3 to 15 (got 4)"
expect im_frame_word.cir 1 im_frame_word.cir:3 "frame must be one of 'stationary' (0), 'rotor' (1) near 'rotr'"
expect im_frame_num.cir 1 im_frame_num.cir:5 "frame must be stationary (0) or rotor (1), got 2"
expect hb_nodes.cir 1 hb_nodes.cir:4 "expected 5 nodes (p n a b ctl) and a model name"
expect hb_mode.cir 1 hb_mode.cir:5 "mode must be one of 'bipolar' (0), 'unipolar' (1) near 'tripolar'"
expect hb_fc.cir 1 hb_fc.cir:5 "fc must be positive (model hb)"
expect hb_samecode.cir 1 hb_samecode.cir:5 "sampling=3 is not one of 0 = natural, 1 = regular, 2 = symmetric"
expect hb_short.cir 1 hb_short.cir:5 "ac terminals a and b on the same node"
expect hb_param.cir 1 hb_param.cir:5 "unknown parameter near 'vtt'"
expect ifoc_noim.cir 1 ifoc_noim.cir:7 "n1: missing im=: name the sensed machine with im=<element>"
expect ifoc_nodes.cir 1 ifoc_nodes.cir:7 "expected 23 nodes (tcmd wrm vdc1p vdc1n vdc2p vdc2n vdc3p vdc3n d1 ... d15) and a model name"
expect ifoc_imname.cir 1 ifoc_imname.cir:7 "n1: sensed element 'nx' not found"
expect ifoc_imkind.cir 1 ifoc_imkind.cir:7 "n1: 'r1' has no winding current 1 to sense"
expect ifoc_rails.cir 1 ifoc_rails.cir:7 "all three rails are disabled"
# issue 19: misspelled model keys are errors at the model line; values far out
# of range are refused at the card, not left to fail in the solver
expect hb_modelkey.cir 1 hb_modelkey.cir:2 "model hb: unknown hbridge parameter 'fsw' (did you mean 'fc'?)"
expect d_modelkey.cir 1 d_modelkey.cir:2 "unknown d parameter 'bogus' (ngspice does not know it either)"
expect hb_fcbig.cir 1 hb_fcbig.cir:2 "fc=1e+30 Hz is out of range"
expect hb_vtbig.cir 1 hb_vtbig.cir:2 "vt=1e+30 V is out of range"
expect im_lmbig.cir 1 im_lmbig.cir:5 "lm=1e+30 is out of range"
expect im_rsbig.cir 1 im_rsbig.cir:5 "rs=1e+30 is out of range"
expect prop_z.cir 1 prop_z.cir:2 "z=1e+30 blades is out of range"
expect prop_ground.cir 1 prop_ground.cir:4 "the shaft node must not be ground"
expect prop_swap.cir 1 prop_swap.cir:5 "shaft and hull swapped?"
expect reltol.cir 1 reltol.cir:4 "reltol is below what double precision can meet"
# ... and what is only dubious is said (without -q): an ngspice diode key ipsim
# does not model, a maxstep that means 1e12 steps (killed after 3 s)
warns() { # warns DECK FRAGMENT
  printf '%s' "$1" >"$tmp/w.cir"
  timeout 3 "$ipsim" -o "$tmp/w.raw" "$tmp/w.cir" >/dev/null 2>"$tmp/w.err"
  grep -qF -- "$2" "$tmp/w.err" && ok || bad "no warning '$2': $(head -3 "$tmp/w.err")"
}
warns 'ikf
.model dd d (is=1e-14 ikf=1)
v1 a 0 dc 1
r1 a b 1k
d1 b 0 dd
.tran 1u 10u
.end
' "w.cir:2:23: warning: model dd: ikf=1 (an ngspice d model parameter) is not modelled"
warns 'maxstep
v1 a 0 dc 1
r1 a 0 1
.options maxstep=1e-12
.tran 1m 1
.end
' "w.cir:4:10: warning: .options maxstep=1e-12 forces at least 1e+12 steps"
# with uic the same kind of node is well posed (no DC solve): it must run
timeout 5 "$ipsim" -q -o "$tmp/uic.raw" "$bad_dir/uic_capnode_ok.cir" 2>"$tmp/err.txt" && [ -s "$tmp/uic.raw" ] && ok ||
  bad "uic_capnode_ok.cir does not run: $(head -3 "$tmp/err.txt")"

# --- the command line --------------------------------------------------------
cli() { # cli WANT_RC FRAGMENT ARGS...
  local want=$1 frag=$2
  shift 2
  timeout 5 "$ipsim" "$@" >"$tmp/out.txt" 2>"$tmp/err.txt"
  local rc=$?
  if [ "$rc" -eq "$want" ]; then ok; else bad "ipsim $*: exit $rc, want $want"; fi
  if grep -qiF -- "$frag" "$tmp/err.txt"; then ok; else bad "ipsim $*: stderr lacks '$frag': $(head -3 "$tmp/err.txt")"; fi
}
good=$src/netlists/rc_step.cir
cli 1 "no.cir" -q -o "$tmp/x.raw" "$tmp/no.cir"
cli 1 "unknown option '--frob'" --frob "$good"
cli 1 "-o needs a file name" "$good" -o
cli 1 "more than one deck" "$good" "$good"
cli 1 "usage" # no deck at all
cli 3 "$tmp/nodir/x.raw" -q -o "$tmp/nodir/x.raw" "$good"
cli 1 "unknown element 'Q'" --help-element Q
# a good deck still runs after all that (the corpus is not failing for a
# reason shared by every deck)
timeout 5 "$ipsim" -q -o "$tmp/good.raw" "$good" 2>"$tmp/err.txt" && [ -s "$tmp/good.raw" ] && ok ||
  bad "rc_step.cir does not run: $(head -3 "$tmp/err.txt")"

lib_summary
