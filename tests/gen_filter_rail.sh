#!/usr/bin/env bash
# Generator + harmonic filter + one rail (netlists/gen_filter_rail.cir), shortened to
# 0.1 s: the bridge switches, the dc link holds the rectifier's voltage and the
# generator carries the rail's power with the filter cancelling the rectifier's vars.
# Independent answers: Vdc ~ 1.35*V_LL - (3/pi)*w*Ls*Id - 2 Vd = 5427 V at 1040 A
# (rail.cir with ideal sources gives 5420 V), P = Vdc*Id + losses ~ 5.6 MW.
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
lib_dirs gen_filter_rail.sh "$@"
lib_tmpdir gfr
sed 's/^\.tran 20u 1 uic/.tran 20u 0.1 uic/' "$src/netlists/gen_filter_rail.cir" >"$tmp/g.cir"
# the deck includes ../machines/...: run it from a copy of netlists/ beside machines/
mkdir -p "$tmp/netlists" && mv "$tmp/g.cir" "$tmp/netlists/g.cir" && ln -s "$src/machines" "$tmp/machines"
"$ipsim" -q -o "$tmp/g.raw" "$tmp/netlists/g.cir" || { echo "FAIL: run"; exit 1; }
read -r _ vdc _ < <("$rawstat" "$tmp/g.raw" --from 0.05 --to 0.1 'v(vdc)')
read -r _ p _ < <("$rawstat" "$tmp/g.raw" --from 0.05 --to 0.1 '@ngen[p]')
read -r _ vt _ < <("$rawstat" "$tmp/g.raw" --from 0.05 --to 0.1 '@ngen[vt]')
check "dc link $vdc V not within 3% of 5420 V" "($vdc - 5420)^2 < (0.03*5420)^2"
check "generator power $p W not within 5% of 5.6 MW" "($p - 5.6e6)^2 < (0.05*5.6e6)^2"
check "bus voltage $vt V not within 2% of 4160 V" "($vt - 4160)^2 < (0.02*4160)^2"
echo "vdc $vdc V, P $p W, V_LL $vt V"
lib_summary
