#!/usr/bin/env bash
# drive_zin.sh — the IFOC drive's dc-link input impedance (validation/stability/
# drive_zin.cir, averaged, the shaft held, the rails' common mode): .ac linearized at the
# .tran state at 2 s (.options ac_at) must equal the negative incremental resistance
# -V^2/P of that operating point at 1e-3 Hz (within 1e-3, phase 180 +- 0.1 deg) and an
# injection simulation (5 V sinusoids on the 5255 V sources, DFT over whole periods) at
# 0.1, 0.32, 1, ..., 1000 Hz within 2 % (tests/ac/zin_check.py prints the table).
#
# Usage: drive_zin.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs drive_zin.sh "$@"
lib_need "$ipsim"
lib_tmpdir zin
if "${PYTHON:-python3}" "$src/tests/ac/zin_check.py" "$ipsim" "$src/validation/stability/drive_zin.cir" \
  "$tmp" --tol 0.02; then ok; else bad "drive input impedance: linearization vs -V^2/P or injection"; fi
lib_summary
