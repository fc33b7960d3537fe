#!/usr/bin/env bash
# tests/corpus/run.sh -- third-party ngspice decks (MANIFEST) run unchanged in ipsim and in
# ngspice 39, compared, and tallied.
#
#   bash tests/corpus/run.sh BUILD_DIR [SOURCE_DIR]
#
# Each deck is taken at its pinned commit from IPSIM_CORPUS_MIRROR/OWNER+NAME/repo (a git
# directory; default /work/.mirror) or cloned from https://github.com/OWNER/NAME into
# IPSIM_CORPUS_CACHE (default ~/.cache/ipsim-corpus).  For ngspice, a copy of the deck gets
# `.control / run (when the deck has no .control) / write ng.raw / .endc` added before .end
# (and `quit` removed); ngspice "runs" a deck when that writes a transient plot.  ipsim runs
# the file as published.  Agreement: every node voltage both write (but the nodes grounded V
# sources drive) agrees within 1 % in RMS over the whole run, and in average within 1 % or
# within 0.1 % of the RMS (an ac signal's average is ~0; rawstat --compare's numbers).  Prints one line per deck and the tally:
#   accepted unchanged  N of M ngspice runs,  agree within 1 %  K of M  (+ expected misses)
# Exit 1 when a deck that is not marked "expect" in MANIFEST is not accepted or differs.
# IPSIM_CORPUS_OPTS adds ipsim options (the deck itself is never changed).
set -u
BUILD=$(cd "${1:?usage: run.sh BUILD_DIR [SOURCE_DIR]}" && pwd) || exit 1
SRC=$(cd "${2:-$(dirname "$0")/../..}" && pwd) || exit 1
IPSIM=$BUILD/ipsim RAWSTAT=$BUILD/rawstat
MIRROR=${IPSIM_CORPUS_MIRROR:-/work/.mirror}
CACHE=${IPSIM_CORPUS_CACHE:-$HOME/.cache/ipsim-corpus}
command -v ngspice >/dev/null || { echo "SKIP: no ngspice"; exit 0; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/ipsim-corpus.XXXXXX") || exit 1
trap '[ "${CORPUS_KEEP:-0}" = 1 ] && echo "kept $WORK" || rm -rf "$WORK"' EXIT

gitdir() { # owner/name -> a git directory holding it, or nothing
  local r=$1 m="$MIRROR/${1/\//+}/repo"
  if [ -d "$m" ]; then echo "$m"; return; fi
  if [ ! -d "$CACHE/${r/\//+}" ]; then
    mkdir -p "$CACHE" && git clone -q --bare "https://github.com/$r" "$CACHE/${r/\//+}" 2>/dev/null || return 1
  fi
  echo "$CACHE/${r/\//+}"
}

n=0 ngok=0 acc=0 agree=0 xmiss=0 fails=0
while read -r repo commit path license expect; do
  case "$repo" in ''|\#*) continue ;; esac
  n=$((n + 1))
  name=$(echo "$repo/$path" | tr '/ ' '__')
  d="$WORK/$name"
  mkdir -p "$d"
  g=$(gitdir "$repo") || { echo "SKIP $repo/$path: not available offline"; continue; }
  if [ "$repo" = ngspice/ngspice ]; then
    mkdir -p "$d/$(dirname "$path")" && git -C "$g" show "$commit:$path" >"$d/$path"
  else # the text files of the tree (decks .include models by relative paths)
    git -C "$g" ls-tree -r --name-only "$commit" | grep -viE '\.(png|jpe?g|gif|pdf|zip|ps|svg|raw|kicad_[a-z]+)$' |
      while read -r f; do
        mkdir -p "$d/$(dirname "$f")"
        git -C "$g" show "$commit:$f" >"$d/$f" 2>/dev/null || rm -f "$d/$f"
      done
  fi
  deck="$d/$path" dir=$(dirname "$deck") base=$(basename "$deck")
  # ngspice's copy: write its transient plot
  if grep -qi '^\.control' "$deck"; then add='.control\nwrite ng.raw\n.endc'; else add='.control\nrun\nwrite ng.raw\n.endc'; fi
  awk -v add="$add" 'BEGIN { gsub(/\\n/, "\n", add) } tolower($0) ~ /^[ \t]*(quit|exit)[ \t]*$/ { next }
       !done && tolower($1) == ".end" { print add; done = 1 } { print } END { if (!done) print add }' "$deck" >"$dir/ng_$base"
  (cd "$dir" && timeout 300 ngspice -b "ng_$base" >ng.log 2>&1)
  if [ ! -s "$dir/ng.raw" ] || ! grep -aq "^Plotname: Transient" "$dir/ng.raw"; then
    echo "--   $repo/$path: ngspice writes no transient run (not counted)"; n=$((n - 1)); continue
  fi
  ngok=$((ngok + 1))
  # shellcheck disable=SC2086  # IPSIM_CORPUS_OPTS: extra options, e.g. a finer output
  if ! (cd "$dir" && timeout 300 "$IPSIM" -q ${IPSIM_CORPUS_OPTS:-} -o ip.raw "$base" >ip.out 2>ip.err); then
    msg=$(grep -m1 -i error "$dir/ip.err" | cut -c1-150)
    if [ -n "$expect" ]; then xmiss=$((xmiss + 1)); echo "XREJ $repo/$path: $msg ($expect)"
    else fails=$((fails + 1)); echo "REJ  $repo/$path: $msg"; fi
    continue
  fi
  acc=$((acc + 1))
  vecs=$(strings "$dir/ip.raw" | sed -n '/^Variables:/,/^Binary:\|^Values:/p' | awk '$2 ~ /^v\(/ { print $2 }')
  # a node a grounded V source drives is known exactly to both: comparing it would only
  # compare how each file samples the source (ipsim writes the tstep grid, ngspice its
  # own time points), so it is left out
  driven=$(awk 'tolower($1) ~ /^v/ { a = tolower($2); b = tolower($3)
                 if (b == "0" || b == "gnd") print "v(" a ")"; else if (a == "0" || a == "gnd") print "v(" b ")" }' "$deck")
  common=""
  for v in $vecs; do
    echo "$driven" | grep -qxF "$v" && continue
    strings "$dir/ng.raw" | sed -n '/^Variables:/,/^Binary:\|^Values:/p' | awk '{ print tolower($2) }' |
      grep -qxF "$v" && common="$common $v"
  done
  [ -z "$common" ] && common=$(echo $vecs) # only driven nodes: compare those
  # shellcheck disable=SC2086
  [ -n "$common" ] && "$RAWSTAT" --compare "$dir/ng.raw" "$dir/ip.raw" --tol 1 $common >"$dir/cmp" 2>&1
  # per vector: RMS within 1 %, and the average within 1 % of itself or within 0.1 % of
  # the RMS (the average of an ac signal is ~0: its relative difference means nothing)
  worst=$(awk '!/^#/ && NF >= 7 { da = $2 - $3; if (da < 0) da = -da; a = ($2 < 0 ? -$2 : $2); b = ($3 < 0 ? -$3 : $3)
                 m = (a > b ? a : b); r = ($5 > $6 ? $5 : $6)
                 if ($7 > 0.01 || (da > 0.01 * m && da > 1e-3 * r)) { print $1 " avg " $2 "/" $3 " rms " $5 "/" $6; exit } }' "$dir/cmp")
  if [ -n "$common" ] && [ -s "$dir/cmp" ] && [ -z "$worst" ]; then
    agree=$((agree + 1)); echo "OK   $repo/$path ($(echo $common | wc -w) vectors within 1 %)"
  else
    if [ -n "$expect" ]; then xmiss=$((xmiss + 1)); echo "XDIF $repo/$path: ${worst:-no common vectors} ($expect)"
    else fails=$((fails + 1)); echo "DIFF $repo/$path: ${worst:-no common vectors}"; fi
  fi
done <"$SRC/tests/corpus/MANIFEST"
echo "corpus: $n decks ngspice runs; accepted unchanged by ipsim $acc of $n; agree within 1 % $agree of $n; expected to differ (marked in MANIFEST: diode, output grid) $xmiss"
[ "$fails" -eq 0 ]
