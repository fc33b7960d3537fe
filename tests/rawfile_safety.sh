#!/usr/bin/env bash
# rawfile_safety.sh — the rawfile keeps what was written (issue 19):
#   1. a full disk: ipsim runs netlists/rail.cir (about 3 MB of binary
#      rawfile) under a 1 MiB file size limit (ulimit -f, SIGXFSZ ignored, so
#      writes fail with EFBIG as on a full disk), must exit 3 with "write
#      failed", and leave a file that is at most 1 MiB, whose header counts
#      N > 500 points (all the whole points that fitted: N * row + header
#      > 1 MiB - one row), that ngspice loads with exactly N points, and
#      that rawstat reads; no PATH.part is left over.  The same for --ascii.
#   2. `-o` naming the deck, or a file the deck includes, is refused (exit 1,
#      "refusing to overwrite") and leaves the file byte-for-byte unchanged;
#      so is a deck named x.raw run without -o (its default output is itself).
#   3. a clean run leaves no PATH.part beside PATH.
# ngspice checks SKIP when ngspice is not installed.
#
# Usage: rawfile_safety.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs rawfile_safety.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir rawsafe
have_ng=0
command -v ngspice >/dev/null 2>&1 && have_ng=1

ng_points() { # ng_points RAWFILE -> ngspice's length(time), or "ERR: ..."
  cat >"$tmp/load.cir" <<EOS
load
.control
load $1
let n = length(time)
echo "CHK n \$&n"
.endc
.end
EOS
  local out
  out=$(ngspice -b "$tmp/load.cir" 2>"$tmp/ng.err")
  if grep -qiE "bad rawfile|strange line|load aborted" "$tmp/ng.err"; then
    echo "ERR: $(grep -m1 -iE 'rawfile|aborted' "$tmp/ng.err")"
  else
    printf '%s\n' "$out" | awk '$1 == "CHK" && $2 == "n" { print $3; exit }'
  fi
}

full_disk() { # full_disk LABEL [ipsim options...]
  local what=$1 raw=$tmp/full_$1.raw
  shift
  (
    trap '' XFSZ
    ulimit -f 1024
    cd "$src/netlists" && exec "$ipsim" -q "$@" -o "$raw" rail.cir
  ) >/dev/null 2>"$tmp/full.err"
  local rc=$?
  [ "$rc" -eq 3 ] && ok || bad "$what: exit $rc under a full disk, want 3: $(head -2 "$tmp/full.err")"
  grep -q "write failed" "$tmp/full.err" && ok || bad "$what: no 'write failed': $(head -2 "$tmp/full.err")"
  [ -e "$raw.part" ] && bad "$what: $raw.part left over" || ok
  local size hdr hbytes
  size=$(wc -c <"$raw")
  hdr=$(grep -a -m1 '^No\. Points:' "$raw" | awk '{ print $3 }')
  check "$what: $size bytes, over the 1 MiB limit" 's <= 1048576' -v s="$size"
  check "$what: header counts '$hdr' points, want > 500 (what fitted)" 'h + 0 > 500' -v h="$hdr"
  if [ "$what" = binary ]; then
    # the header is everything up to "Binary:\n"; each point is 8 bytes a variable
    hbytes=$(grep -a -b -m1 '^Binary:' "$raw" | cut -d: -f1)
    local nv
    nv=$(grep -a -m1 '^No\. Variables:' "$raw" | awk '{ print $3 }')
    check "$what: file size $size != header + $hdr points of $nv doubles" \
      's == hb + 8 + h * nv * 8' -v s="$size" -v hb="$hbytes" -v h="$hdr" -v nv="$nv"
    check "$what: $hdr points leave more than a row of the 1 MiB unused" \
      '1048576 - s < nv * 8' -v s="$size" -v nv="$nv"
  fi
  if [ $have_ng -eq 1 ]; then
    local n
    n=$(ng_points "$raw")
    [ "$n" = "$hdr" ] && ok || bad "$what: ngspice reads '$n', the header says $hdr"
  fi
  "$rawstat" "$raw" time >/dev/null 2>"$tmp/rs.err" && ok ||
    bad "$what: rawstat cannot read it: $(head -2 "$tmp/rs.err")"
  echo "$what: full disk kept $hdr points in $size bytes"
}
full_disk binary
full_disk ascii --ascii

# -o naming an input file
mkdir -p "$tmp/in"
cat >"$tmp/in/sub.inc" <<'EOF'
r2 out 0 1k
EOF
cat >"$tmp/in/deck.cir" <<'EOF'
divider
v1 in 0 dc 1
r1 in out 1k
.include sub.inc
.tran 1m 10m
.end
EOF
cp "$tmp/in/deck.cir" "$tmp/in/deck.raw"
refused() { # refused LABEL FILE ipsim-args...
  local what=$1 f=$2 before after
  shift 2
  before=$(cksum <"$f")
  (cd "$tmp/in" && "$ipsim" -q "$@") >/dev/null 2>"$tmp/o.err"
  local rc=$?
  after=$(cksum <"$f")
  [ "$rc" -eq 1 ] && ok || bad "$what: exit $rc, want 1"
  grep -q "refusing to overwrite" "$tmp/o.err" && ok || bad "$what: no refusal: $(head -2 "$tmp/o.err")"
  [ "$before" = "$after" ] && ok || bad "$what: $f was changed"
}
refused "-o deck" "$tmp/in/deck.cir" -o deck.cir deck.cir
refused "-o ./deck via another path" "$tmp/in/deck.cir" -o "$tmp/in/../in/deck.cir" deck.cir
refused "-o included file" "$tmp/in/sub.inc" -o sub.inc deck.cir
refused "deck.raw without -o" "$tmp/in/deck.raw" deck.raw

# a clean run: the output, no twin left beside it
(cd "$tmp/in" && "$ipsim" -q -o ok.raw deck.cir) 2>"$tmp/o.err" && ok || bad "clean run failed: $(head -2 "$tmp/o.err")"
[ -e "$tmp/in/ok.raw" ] && [ ! -e "$tmp/in/ok.raw.part" ] && ok || bad "clean run: ok.raw missing or ok.raw.part left"
lib_summary
