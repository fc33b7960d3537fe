#!/usr/bin/env bash
# hbridge_ngspice.sh -- the hbridge cell (one N card) against ngspice running the same
# bridge built from four SW switches, diodes and a PULSE carrier compared with the duty:
#
#   ngspice netlists/hbridge_pwm.cir      vs ipsim netlists/hbridge_cell.cir  (vt = 0)
#   ngspice tests/hbridge/discrete_vt.cir vs ipsim tests/hbridge/cell_vt.cir  (eq. 9 drop)
#
# over [0.05, 0.1] s: the RMS of the load current i(ll) and the average of the dc-bus
# current i(vbus) within 0.5 %; the averaged cell (--fidelity average) within 1 % (it
# lacks the ripple's share: R * rms(ripple)^2 is 0.45 % of the power on hbridge_pwm).
# ipsim's output grid is refined to 0.5 us here: the mean of the dc-bus current, a
# pulse train, taken from samples at 10 us is off by 0.4 % (edges at the same grid
# phase every carrier period); ngspice writes its own time points, edges included.
#
# Usage: hbridge_ngspice.sh BUILD_DIR SOURCE_DIR.  SKIP (exit 0) without ngspice.
set -u
BUILD=${1:?usage: hbridge_ngspice.sh BUILD_DIR SOURCE_DIR}
SRC=${2:?usage: hbridge_ngspice.sh BUILD_DIR SOURCE_DIR}
BUILD=$(cd "$BUILD" && pwd) || exit 1
SRC=$(cd "$SRC" && pwd) || exit 1
IPSIM=$BUILD/ipsim
RAWSTAT=$BUILD/rawstat
command -v ngspice >/dev/null 2>&1 || { echo "SKIP: ngspice not found"; exit 0; }
[ -x "$IPSIM" ] && [ -x "$RAWSTAT" ] || { echo "FAIL: ipsim/rawstat not built in $BUILD"; exit 1; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/ipsim-hbng.XXXXXX") || exit 1
trap 'rm -rf "$WORK"' EXIT
fails=0

# rms and avg of VEC over the window: "avg rms"
stat() { "$RAWSTAT" "$1" --from 0.05 --to 0.1 "$2" | awk 'NR==1 && /^#/ {next} {print $2, $3; exit}'; }
rel() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; m = a < 0 ? -a : a;
  if ((b < 0 ? -b : b) > m) m = (b < 0 ? -b : b); printf "%.3g", d / m }'; }
within() { awk -v r="$1" -v t="$2" 'BEGIN { exit !(r <= t) }'; }

pair() { # NAME NGSPICE_DECK IPSIM_DECK TOL [ipsim options]
  local name=$1 ng=$2 ip=$3 tol=$4
  shift 4
  sed -E 's/^\.tran +[^ ]+/.tran 0.5u/' "$ip" >"$WORK/$name.cir"
  (cd "$(dirname "$ng")" && ngspice -b "$ng" -r "$WORK/$name.ng.raw" >"$WORK/$name.ng.log" 2>&1) ||
    { echo "FAIL $name: ngspice failed"; tail -3 "$WORK/$name.ng.log"; fails=$((fails + 1)); return; }
  "$IPSIM" -q "$@" -o "$WORK/$name.ip.raw" "$WORK/$name.cir" ||
    { echo "FAIL $name: ipsim failed"; fails=$((fails + 1)); return; }
  local a b r
  read -r _ a <<<"$(stat "$WORK/$name.ng.raw" 'i(ll)')"
  read -r _ b <<<"$(stat "$WORK/$name.ip.raw" 'i(ll)')"
  r=$(rel "$a" "$b")
  if within "$r" "$tol"; then echo "ok   $name rms i(ll): ngspice $a ipsim $b rel $r"
  else echo "FAIL $name rms i(ll): ngspice $a ipsim $b rel $r > $tol"; fails=$((fails + 1)); fi
  read -r a _ <<<"$(stat "$WORK/$name.ng.raw" 'i(vbus)')"
  read -r b _ <<<"$(stat "$WORK/$name.ip.raw" 'i(vbus)')"
  r=$(rel "$a" "$b")
  if within "$r" "$tol"; then echo "ok   $name avg i(vbus): ngspice $a ipsim $b rel $r"
  else echo "FAIL $name avg i(vbus): ngspice $a ipsim $b rel $r > $tol"; fails=$((fails + 1)); fi
}

pair pwm "$SRC/netlists/hbridge_pwm.cir" "$SRC/netlists/hbridge_cell.cir" 0.005
pair pwm_avg "$SRC/netlists/hbridge_pwm.cir" "$SRC/netlists/hbridge_cell.cir" 0.01 --fidelity average
pair vt "$SRC/tests/hbridge/discrete_vt.cir" "$SRC/tests/hbridge/cell_vt.cir" 0.005
# averaged with the drop: 2 %.  The 24 V deck's ripple is 3 A peak-to-peak on 11 A rms:
# the switching cell's drop loss is 2 vt mean|i| over the ripple, the averaged one's
# 2 vt |mean i| (and no ripple loss), 1.3 % less dc current
pair vt_avg "$SRC/tests/hbridge/discrete_vt.cir" "$SRC/tests/hbridge/cell_vt.cir" 0.02 --fidelity average
# the drop matters on the 24 V deck: without it the cell is far off (the check can fail)
sed 's/vt=0.7486/vt=0/' "$SRC/tests/hbridge/cell_vt.cir" >"$WORK/novt.cir"
"$IPSIM" -q -o "$WORK/novt.raw" "$WORK/novt.cir" || fails=$((fails + 1))
read -r _ a <<<"$(stat "$WORK/novt.raw" 'i(ll)')"
read -r _ b <<<"$(stat "$WORK/vt.ng.raw" 'i(ll)')"
r=$(rel "$a" "$b")
if [ -n "$a" ] && [ -n "$b" ] && within 0.05 "$r"; then echo "ok   without vt the cell is $r off ngspice (the drop is seen)"
else echo "FAIL without vt only $r off: the vt check does not discriminate"; fails=$((fails + 1)); fi

[ $fails = 0 ] && { echo "PASS"; exit 0; }
echo "FAIL: $fails"; exit 1
