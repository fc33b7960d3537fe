#!/usr/bin/env bash
# kill_ngspice.sh — a run killed with SIGKILL at any instant leaves a rawfile
# that ngspice and rawstat load (issue 19).  ipsim runs netlists/rail.cir with
# the stop time raised to 5 s and is killed (-KILL: no handler runs, no
# buffer is flushed) at KILLS random instants between 0 and 2.5 s, binary and
# ASCII alternately, two runs at a time.  For each file left behind:
#   - "No. Points:" is a number N; ngspice -b `load`s the file without "bad
#     rawfile", "strange line" or "load aborted" and finds exactly N points;
#   - when N >= 2: time is increasing to the last point (ngspice's last time =
#     rawstat's maximum), and the last v(vdc) is a real solution (the dc link
#     sits near 5.4 kV), not zeros from a half-written point;
#   - rawstat reads it (for N < 2 it must say so: "need at least 2").
# A kill before ipsim created the file leaves no file, which is fine; a kill
# after it never leaves an empty or half-written one.  The seed is printed so
# that a failure can be repeated: KILL_SEED=... KILLS=...
# SKIP (exit 0) when ngspice is not installed.
#
# Usage: kill_ngspice.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs kill_ngspice.sh "$@"
if ! command -v ngspice >/dev/null 2>&1; then
  echo "SKIP: ngspice not installed"
  exit 0
fi
lib_need "$ipsim" "$rawstat"
lib_tmpdir kill
kills=${KILLS:-24}
seed=${KILL_SEED:-$(date +%s)}
echo "seed $seed, $kills kills"
RANDOM=$seed

deck=$tmp/rail_long.cir
sed -E -e 's/^\.tran[[:space:]]+([^[:space:]]+)[[:space:]]+[^[:space:]]+/.tran \1 5/I' \
  -e "s#^(\.(include|inc|lib)[[:space:]]+['\"]?)([^/'\" ])#\1$src/netlists/\3#I" \
  "$src/netlists/rail.cir" >"$deck"
grep -qiE '^\.tran[[:space:]]+[^[:space:]]+[[:space:]]+5([[:space:]]|$)' "$deck" ||
  { echo "FAIL: could not raise the .tran stop time of rail.cir"; exit 1; }

# one run, killed after $2 ms
kill_run() { # kill_run RAWFILE DELAY_MS [ipsim options...]
  local raw=$1 ms=$2
  shift 2
  "$ipsim" -q "$@" -o "$raw" "$deck" >/dev/null 2>"$raw.err" &
  local pid=$!
  sleep "$(awk -v m="$ms" 'BEGIN { printf "%.3f", m / 1000 }')"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

check_file() { # check_file RAWFILE LABEL
  local raw=$1 what=$2 hdr out n tl vl
  if [ ! -e "$raw" ]; then
    echo "$what: no file (killed before it was created)"
    return
  fi
  hdr=$(grep -a -m1 '^No\. Points:' "$raw" | awk '{ print $3 }')
  if ! [ "$hdr" -ge 0 ] 2>/dev/null; then
    bad "$what: header point count '$hdr' ($(wc -c <"$raw") bytes)"
    return
  fi
  ok
  cat >"$raw.cir" <<EOS
load a killed ipsim rawfile
.control
load $raw
let n = length(time)
let tl = time[length(time) - 1]
let vl = v(vdc)[length(time) - 1]
echo "CHK n \$&n"
echo "CHK tlast \$&tl"
echo "CHK vlast \$&vl"
.endc
.end
EOS
  out=$(ngspice -b "$raw.cir" 2>"$raw.ng")
  if grep -qiE "bad rawfile|strange line|load aborted|unable to read" "$raw.ng"; then
    bad "$what: ngspice refuses it (header $hdr): $(grep -m2 -iE 'rawfile|aborted|unable' "$raw.ng")"
    return
  fi
  ok
  if [ "$hdr" -lt 2 ]; then
    # an empty (or one-point) plot: rawstat reads the file but cannot average
    "$rawstat" "$raw" time >/dev/null 2>"$raw.rs"
    grep -q "need at least 2" "$raw.rs" && ok || bad "$what: rawstat on $hdr points: $(head -2 "$raw.rs")"
    echo "$what: $hdr points"
    return
  fi
  n=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "n" { print $3; exit }')
  tl=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "tlast" { print $3; exit }')
  vl=$(printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "vlast" { print $3; exit }')
  [ "$n" = "$hdr" ] && ok || bad "$what: ngspice reads '$n' points, the header says $hdr"
  check "$what: last time '$tl' not in (0, 5)" 't + 0 > 0 && t + 0 < 5' -v t="$tl"
  check "$what: last v(vdc) '$vl', want about 5.4 kV" 'v + 0 > 4000 && v + 0 < 7000' -v v="$vl"
  local line rmax
  if line=$("$rawstat" "$raw" time 2>"$raw.rs"); then
    rmax=$(printf '%s\n' "$line" | awk '$1 == "time" { print $5 }')
    check "$what: rawstat's last time '$rmax', ngspice's '$tl'" \
      'a != "" && (a - b <= 1e-5 * b && b - a <= 1e-5 * b)' -v a="$rmax" -v b="$tl"
  else
    bad "$what: rawstat cannot read it: $(head -2 "$raw.rs")"
  fi
  echo "$what: $hdr points to t = $tl s"
}

i=0
while [ $i -lt "$kills" ]; do
  # two at a time; delays uniform in [0, 2500) ms, ASCII every other run
  a=$((RANDOM % 2500)) b=$((RANDOM % 2500))
  kill_run "$tmp/k$i.raw" $a &
  kill_run "$tmp/k$((i + 1)).raw" $b --ascii &
  wait
  check_file "$tmp/k$i.raw" "binary, killed at $a ms"
  check_file "$tmp/k$((i + 1)).raw" "ascii, killed at $b ms"
  i=$((i + 2))
done

lib_summary
