#!/usr/bin/env bash
# doc_elements.sh — the documentation cannot go stale: doc/elements.md must be
# exactly what `ipsim --list-elements` prints from the elements' parameter
# tables, and every option `ipsim --help` lists must be in the man page.
#
# Usage: doc_elements.sh BUILD_DIR SOURCE_DIR
# To regenerate after changing an element: build/ipsim --list-elements > doc/elements.md
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs doc_elements.sh "$@"
lib_need "$ipsim"
lib_tmpdir doc

"$ipsim" --list-elements >"$tmp/elements.md" || { echo "FAIL: ipsim --list-elements exits $?"; fail=1; }
if ! diff -u "$src/doc/elements.md" "$tmp/elements.md"; then
  echo "FAIL: doc/elements.md is stale; regenerate: build/ipsim --list-elements > doc/elements.md"
  fail=1
fi

# every registry kind has a section (a kind missing from the listing loop)
for x in r c l k v i e g f h d s b w; do
  grep -q "^## $(echo $x | tr a-z A-Z) — " "$tmp/elements.md" || { echo "FAIL: no section for $x"; fail=1; }
done

# issue 19: the models' sources, conventions and choices are in the reference,
# not only in the C files: --help-element and doc/elements.md carry the notes
for want in "sea:STAwave-2" "sea:7.5-04-01-01.2, 2014 edition" "sea:falls 20.8 %" \
            "hull:sqrt(Re^2 + 1e10)" "hull:Catmull-Rom" "hull:S + sapp" \
            "syncmachine:fld (optional 6th node)" "syncmachine:delta (signal) = theta - w0 t"; do
  el=${want%%:*} frag=${want#*:}
  "$ipsim" --help-element "$el" 2>&1 | grep -qF -- "$frag" || { echo "FAIL: --help-element $el lacks '$frag'"; fail=1; }
  grep -qF -- "$frag" "$src/doc/elements.md" || { echo "FAIL: doc/elements.md lacks '$frag'"; fail=1; }
done

# every long option of --help is documented in the man page
"$ipsim" --help >"$tmp/help.txt" || { echo "FAIL: ipsim --help exits $?"; fail=1; }
for opt in $(grep -oE -- '--[a-z][a-z-]+' "$tmp/help.txt" | sort -u); do
  grep -qF -- "${opt//-/\\-}" "$src/doc/ipsim.1" || { echo "FAIL: doc/ipsim.1 lacks $opt"; fail=1; }
done
for sec in NAME SYNOPSIS DESCRIPTION OPTIONS "EXIT STATUS" ENVIRONMENT FILES EXAMPLES; do
  grep -q "^\.SH \"\?$sec\"\?\$" "$src/doc/ipsim.1" || { echo "FAIL: doc/ipsim.1 lacks section $sec"; fail=1; }
done
# the man page formats without warnings (when groff is installed)
if command -v groff >/dev/null 2>&1; then
  groff -man -Tutf8 -ww -z "$src/doc/ipsim.1" 2>"$tmp/groff.txt"
  if [ -s "$tmp/groff.txt" ]; then echo "FAIL: groff warnings:"; cat "$tmp/groff.txt"; fail=1; fi
fi

[ "$fail" -eq 0 ] && echo "doc_elements: ok"
[ "$fail" -eq 0 ]
