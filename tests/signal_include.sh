#!/usr/bin/env bash
# signal_include.sh — parsing is bounded and interruptible (issue 19):
#   1. SIGTERM (and SIGINT) during the flatten of a 2^19-instance deck (a
#      binary tree of subcircuits, 18 levels, one resistor a leaf; about
#      7 s to read, flatten and build): ipsim must exit 130 within 100 ms of the
#      signal, say "interrupted", and leave no output file (none was begun).
#   2. .include of /dev/zero, of a FIFO, of a directory, and `.lib FIFO`:
#      refused at the card (file:line, "not a regular file" / "is a
#      directory"), exit 1, within 5 s (no read until memory runs out, no
#      wait for a FIFO writer).
#   3. an included file that starts with a UTF-8 byte-order mark reads as
#      without one: the divider's v(out) is 0.25 V, as in the BOM-less deck;
#      and so does a main deck led by one (the mark is not in the title).
#
# Usage: signal_include.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs signal_include.sh "$@"
lib_need "$ipsim" "$rawstat"
pid=
lib_tmpdir sigincl '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null'

ms_now() { # milliseconds, from bash's own clock (no fork)
  local t=${EPOCHREALTIME/./}
  echo $((t / 1000))
}

big=$tmp/big.cir
{
  echo "a binary tree of 2^18 resistors"
  printf '.subckt l0 a b\nr1 a b 1\n.ends\n'
  for i in $(seq 1 18); do
    printf '.subckt l%d a b\nx1 a m l%d\nx2 m b l%d\n.ends\n' "$i" $((i - 1)) $((i - 1))
  done
  printf 'v1 in 0 1\nx0 in 0 l18\n.tran 1m 1m\n.end\n'
} >"$big"

for sig in TERM INT; do
  rm -f "$tmp/big.raw"
  "$ipsim" -q -o "$tmp/big.raw" "$big" 2>"$tmp/sig.err" &
  pid=$!
  sleep 0.5
  if ! kill -0 "$pid" 2>/dev/null; then
    bad "$sig: ipsim ended before the signal: $(head -2 "$tmp/sig.err")"
    pid=
    continue
  fi
  # a watchdog, so that an ignored signal fails the check rather than hangs
  (sleep 10; kill -KILL "$pid" 2>/dev/null) &
  dog=$!
  t0=$(ms_now)
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  dt=$(($(ms_now) - t0))
  kill "$dog" 2>/dev/null
  wait "$dog" 2>/dev/null
  pid=
  [ "$rc" -eq 130 ] && ok || bad "$sig: exit $rc, want 130"
  check "$sig: exited $dt ms after the signal, want < 100" 'd < 100' -v d="$dt"
  grep -q interrupted "$tmp/sig.err" && ok || bad "$sig: no 'interrupted': $(head -2 "$tmp/sig.err")"
  [ ! -e "$tmp/big.raw" ] && ok || bad "$sig: an output file was left"
  echo "$sig during the flatten: exit $rc after $dt ms"
done

# non-regular includes
mkfifo "$tmp/fifo" || { bad "mkfifo failed"; lib_summary; exit; }
mkdir "$tmp/dir"
refuse() { # refuse LABEL INCLUDE-LINE WANT
  local what=$1 line=$2 want=$3
  printf 'refuse\nv1 a 0 1\nr1 a 0 1\n%s\n.tran 1m 1m\n.end\n' "$line" >"$tmp/r.cir"
  timeout 5 "$ipsim" -q -o "$tmp/r.raw" "$tmp/r.cir" >/dev/null 2>"$tmp/r.err"
  local rc=$?
  [ "$rc" -eq 1 ] && ok || bad "$what: exit $rc, want 1 (124: it hung)"
  grep -q "r.cir:4:1: error: .*$want" "$tmp/r.err" && ok || bad "$what: $(head -2 "$tmp/r.err")"
}
refuse "/dev/zero" ".include /dev/zero" "is not a regular file"
refuse "FIFO" ".include $tmp/fifo" "is not a regular file"
refuse ".lib FIFO" ".lib $tmp/fifo" "is not a regular file"
refuse "directory" ".include $tmp/dir" "is a directory"

# a byte-order mark at the top of an included file, and of the deck
printf 'r2 out 0 1k\n' >"$tmp/plain.inc"
printf '\357\273\277r2 out 0 1k\n' >"$tmp/bom.inc"
for inc in plain bom; do
  printf 'divider\nv1 in 0 dc 1\nr1 in out 3k\n.include %s.inc\n.tran 1m 2m\n.end\n' "$inc" >"$tmp/$inc.cir"
done
printf '\357\273\277' | cat - "$tmp/bom.cir" >"$tmp/bom2.cir"
for d in plain bom bom2; do
  if (cd "$tmp" && "$ipsim" -q -o "$d.raw" "$d.cir") 2>"$tmp/$d.err"; then
    v=$(val "$tmp/$d.raw" 0 2m "v(out)")
    check "$d: v(out) = '$v', want 0.25" 'v - 0.25 < 1e-9 && 0.25 - v < 1e-9' -v v="$v"
  else
    bad "$d: ipsim failed: $(head -2 "$tmp/$d.err")"
  fi
done
t=$(grep -a -m1 '^Title:' "$tmp/bom2.raw")
[ "$t" = "Title: divider" ] && ok || bad "BOM-led deck: title line '$t'"
lib_summary
