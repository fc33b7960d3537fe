#!/usr/bin/env bash
# rectifier_formula.sh — a six-pulse diode bridge against the textbook average
# output voltage with commutation overlap (e.g. Mohan, Undeland, Robbins,
# "Power Electronics", ch. 5):
#
#   Vdc = (3*sqrt(2)/pi) * V_LL  -  (3/pi) * w * Ls * Id  -  2 * Vdiode
#
#   - (3 sqrt2/pi) V_LL = 1.3505 V_LL: the average of the six-pulse envelope of
#     the line-to-line voltages (V_LL rms);
#   - (3/pi) w Ls Id: the area lost during each of the six commutations per
#     cycle, when the outgoing and incoming phases are shorted through two
#     source inductances and the current Id moves from one to the other
#     (w Ls Id volt-radians per commutation, 6 per 2 pi);
#   - 2 Vdiode: two diodes in the path (one top, one bottom) at all times; with
#     ipsim's piecewise-linear diode, Vdiode = Vf + Ron * Id, where Vf and Ron
#     are the tangent of the exponential v(i) = N Vt ln(1 + i/IS) + RS i at
#     INOM = 100 A (computed below from IS, N, RS, independently of diode.c).
#     During an overlap three diodes conduct and the drop of the commutating
#     pair is a little lower; that and the Id ripple are why the formula is
#     an approximation (~0.1 % here).
#
# Id is the measured average of i(ldc); the predicted Vdc is compared with the
# measured average of v(vdc) over a steady-state window:
#   netlists/rectifier6.cir (Ldc = 3 mH)         within 1 %,
#   tests/analytic/rectifier_stiff.cir (30 mH)   within 0.3 % (smoother Id).
# Negative control: the measured Vdc must be at least 2 % below the no-overlap
# value 1.35 V_LL - 2 Vd (the overlap term is 3.3 % here), so a solver that
# commutated instantly would fail; and avg v(vdc) = Rload * avg i(ldc) (the
# capacitor carries no average current in steady state).
#
# Usage: rectifier_formula.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs rectifier_formula.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir rect

# Source and diode model, as written in both decks.
VPK=3396.6 # phase peak, so V_LL = VPK * sqrt(3/2) = 4160 V rms
F=60
LS=0.5e-3
RLOAD=5.4
IS=1e-12 N=1 RS=1e-3 INOM=100

# check_deck DECK FROM TO RELTOL
check_deck() {
  local deck=$1 from=$2 to=$3 tol=$4 name
  name=$(basename "$deck" .cir)
  if ! timeout 120 "$ipsim" -q -o "$tmp/$name.raw" "$deck" 2>"$tmp/$name.err"; then
    bad "$name: ipsim failed: $(head -3 "$tmp/$name.err")"
    return
  fi
  local out
  out=$("$rawstat" "$tmp/$name.raw" --from "$from" --to "$to" 'v(vdc)' 'i(ldc)') ||
    { bad "$name: rawstat failed"; return; }
  local vdc id
  vdc=$(printf '%s\n' "$out" | awk '$1 == "v(vdc)" { print $2 }')
  id=$(printf '%s\n' "$out" | awk '$1 == "i(ldc)" { print $2 }')
  [ -n "$vdc" ] && [ -n "$id" ] || { bad "$name: no v(vdc)/i(ldc) in: $out"; return; }
  # all the arithmetic in one awk: prints "pred novl vd" and exits with the verdicts
  local res
  res=$(awk -v vdc="$vdc" -v id="$id" -v vpk=$VPK -v f=$F -v ls=$LS -v is=$IS -v n=$N \
    -v rs=$RS -v inom=$INOM -v tol="$tol" -v rl=$RLOAD 'BEGIN {
      pi = atan2(0, -1); vt = 0.025864186           # kT/q at 27 C, as SPICE
      vll = vpk * sqrt(1.5)
      # tangent of v(i) at INOM by a central difference
      h = 1e-3
      vp = n * vt * log(1 + (inom + h) / is) + rs * (inom + h)
      vm = n * vt * log(1 + (inom - h) / is) + rs * (inom - h)
      v0 = n * vt * log(1 + inom / is) + rs * inom
      ron = (vp - vm) / (2 * h); vf = v0 - ron * inom
      vd = vf + ron * id
      w = 2 * pi * f
      pred = 3 * sqrt(2) / pi * vll - 3 / pi * w * ls * id - 2 * vd
      novl = 3 * sqrt(2) / pi * vll - 2 * vd
      e = (vdc - pred) / pred; if (e < 0) e = -e
      ohm = (vdc - rl * id) / vdc; if (ohm < 0) ohm = -ohm
      printf "%.2f %.2f %.4f %.3g %.3g %.4f %.6f\n", pred, novl, vd, e, ohm, vf, ron
      exit (e <= tol ? 0 : 1) + (vdc <= 0.98 * novl ? 0 : 2) + (ohm <= 5e-3 ? 0 : 4)
    }')
  local rc=$?
  set -- $res
  echo "$name: avg v(vdc) = $vdc V, avg i(ldc) = $id A; formula $1 V (rel. diff $4)," \
    "no-overlap $2 V, Vdiode $3 V (Vf $6, Ron $7)"
  if [ $((rc & 1)) -eq 0 ]; then ok; else bad "$name: Vdc $vdc vs formula $1: rel. diff $4 > $tol"; fi
  if [ $((rc & 2)) -eq 0 ]; then ok; else bad "$name: Vdc $vdc not 2 % below the no-overlap $2"; fi
  if [ $((rc & 4)) -eq 0 ]; then ok; else bad "$name: avg v(vdc) != Rload * avg i(ldc) (rel $5)"; fi
}

check_deck "$src/netlists/rectifier6.cir" 0.1 0.2 0.01
check_deck "$src/tests/analytic/rectifier_stiff.cir" 0.15 0.25 0.003

lib_summary
