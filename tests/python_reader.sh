#!/usr/bin/env bash
# python_reader.sh — src/python/ipsim/raw.py (the Python rawfile reader) and
# the CSV header, through numpy (and pandas when installed): on rawfiles that
# ngspice writes in this test (transient real, AC complex; binary and ASCII)
# and that ipsim writes (binary, ASCII, cut short), against the analytic AC
# response, against the C reader (rawstat) and against each other.  The
# checks are in tests/python/test_reader.py.  Needs a python3 with numpy:
# /usr/bin/python3 first (Debian's python3-numpy), then python3 on PATH;
# with none, the test is skipped (exit 77) saying so.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs python_reader.sh "$@"
lib_need "$ipsim" "$rawstat"
lib_tmpdir pyreader
py=""
for c in /usr/bin/python3 python3; do
  if command -v "$c" >/dev/null && "$c" -c 'import numpy' 2>/dev/null; then py=$c; break; fi
done
if [ -z "$py" ]; then
  echo "SKIP: no python3 with numpy (Debian: apt-get install python3-numpy)"
  exit 77
fi
command -v ngspice >/dev/null || { echo "FAIL: ngspice not found"; exit 1; }
PYTHONPATH="$src/src/python" exec "$py" "$src/tests/python/test_reader.py" "$ipsim" "$rawstat" "$src" "$tmp"
