#!/usr/bin/env bash
# validation/stability/run.sh -- the dc-link stability study of validation/stability/
# README.md: the runs, the tables and the figures (about 30 s on this machine).
#
#   bash validation/stability/run.sh [BUILD_DIR]
#
# 1. drive_zin.cir: the IFOC drive's dc-link input impedance linearized at 2 s, against
#    -V^2/P and an injection sweep (tests/ac/zin_check.py) -> out/drive_zin.txt
# 2. ship_rails.cir: the ship at 30 s, IPS 1's rails' source and load impedances
# 3. ship_rails_unstable.cir: IPS 1 without the stabilizer, 1 mF links: the transient
#    after the kick, and (with IPSIM_AC_DUMP) the linearization's eigenvalues
# 4. plots.py (Debian's /usr/bin/python3 with numpy and matplotlib; scipy for the
#    eigenvalues): fig_*.png and out/margins.txt
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
ipsim=$build/ipsim
out=$here/out
mkdir -p "$out"
cd "$here"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

"$py" "$root/tests/ac/zin_check.py" "$ipsim" drive_zin.cir "$out" --table "$out/drive_zin.tab" |
  tee "$out/drive_zin.txt"
"$ipsim" -q --stats -o "$out/ship_rails.raw" ship_rails.cir
IPSIM_AC_DUMP=$out/ship_rails_unstable.jac "$ipsim" -q --stats -o "$out/ship_rails_unstable.raw" \
  ship_rails_unstable.cir
"$py" plots.py "$out" | tee "$out/margins.txt"
