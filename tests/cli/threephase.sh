#!/bin/sh
# SPDX-License-Identifier: MIT
# The three-phase product against Radiance's dctimestep on the room1
# reference (../shared/reference/room1): V . T(from the blinds XML) . D . s for
# one sky vector, for the 56-step sky matrix, and for the Oakland year with the
# sky made by `lumx sky` from the same WEA gendaymtx read.
set -u
: "${LUMX:?}"
S=${SHARED:-}/reference/room1
if [ ! -d "$S" ] || [ ! -f "${SHARED:-}/data/frads/blinds30.xml" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); the three-phase agreement tests did not run" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-3ph.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
V=$S/matrices/photocells.vmx D=$S/matrices/window_mf4_nr.dmx X=$SHARED/data/frads/blinds30.xml

# dctimestep printed 7 significant digits (5e-7 relative at most) and
# accumulated in float, in another order than ours: measured 2.9e-7 to 3.9e-7
# under OpenBLAS's kernels Prescott to Zen, allowed 2e-6
"$LUMX" timestep "$V" "$X" "$D" "$S/skies/dec21_15h_mf4.vec" -o dec.lmx || fail "dec21 product"
"$LUMX" cmp --rtol 2e-6 dec.lmx "$S/results/dec21_15h.dat" || fail "dec21 vs dctimestep"
# and the illuminances the room1 README lists (1962 / 1016 / 371 / 219 / 175 lux, rooftop 0)
"$LUMX" lux dec.lmx --to ascii -o lux.txt
# (the README's figures are rounded to 1 lux: within 1)
sed '1,/^$/d' lux.txt | awk 'NR==1 && $1 != 0 { bad = 1 }
    NR>1 { split("1962 1016 371 219 175", w); d = $1 - w[NR-1]; if (d < -1 || d > 1) bad = 1 }
    END { exit bad || NR != 6 }' ||
    fail "dec21 illuminances: $(sed '1,/^$/d' lux.txt | tr '\n' ' ')"
"$LUMX" timestep "$V" "$X" "$D" "$S/skies/test_wea_mf4.smx" -o t56.lmx || fail "56-step product"
# 56 skies: dctimestep's float sums over the 2306 patches drift more (measured
# 1.25e-6 to 1.33e-6 under those kernels, at 1.52: not a small value): 4e-6;
# night and the rooftop are 0 on both sides
"$LUMX" cmp --rtol 4e-6 t56.lmx "$S/results/test_wea_56.dat" || fail "56 steps vs dctimestep"
# the year: our sky differs from gendaymtx's in the last digits only (float
# arithmetic order of the Perez model), which the product carries through
# (measured 2.3e-5 at worst, 2.9e-7 relative RMS)
"$LUMX" sky -q -m 4 "$SHARED/data/frads/oak.wea" oak4.lmx 2>/dev/null || fail "sky from oak.wea"
"$LUMX" timestep "$V" "$X" "$D" oak4.lmx -o annual.lmx || fail "annual product"
"$LUMX" cmp --rtol 1e-4 --atol 1e-6 --rms 1e-6 annual.lmx "$S/results/annual_f.mtx" || fail "annual vs dctimestep"
[ $fails = 0 ] || exit 1
echo "three-phase agreement with Radiance: ok"
