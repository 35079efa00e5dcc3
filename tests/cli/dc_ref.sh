#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx trace --sensors --sky 4 against Radiance: room1's two-phase daylight
# coefficients through its clear glass window, photocells_dc_mf4.mtx of
# ../shared/reference/room1 (rcontrib -ab 6 -ad 20000 -lw 1e-5 -e MF:4 over
# the scene the test traces: room, south wall, glass pane, ground, sky).
#
# Radiance's own noise is not in the file; it is measured on Radiance alone:
# the room, the window and the sensors (x = 2) are mirror-symmetric about
# x = 2, so the east and west halves of each row (patches mirrored in
# azimuth about north-south) must agree, and their relative difference is
# the noise of a row sum; over rows 2-5 its RMS is 0.93 % (rows 0-1, the
# open sky and the sky seen straight through the pane, are far more precise,
# so the pooled figure is a bound for them).  lumx's is in its header
# (meta.trace.row_rel: 0.04-0.3 % at 262144 samples a sensor).  Checks, for
# the five sensors in the room (rows 1-5):
#  - the row sums (the irradiance under a uniform sky), within 4 combined
#    standard errors (measured |z| <= 1.7);
#  - the illuminance under a CIE overcast sky (Dec 21 15:00, MF:4), the same
#    (the weights are smooth, so the noise is that of the row sums; measured
#    |z| <= 2.3);
# and for sensor 0, above the ceiling under the open sky: its row sums to pi
# in both within 1e-6, and its overcast illuminance agrees within 0.1 %
# (two estimates of one smooth integral: measured 0.004 %).
set -u
: "${LUMX:?}" "${SRCDIR:?}"
S=${SHARED:-}/reference/room1
if [ ! -f "$S/matrices/photocells_dc_mf4.mtx" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); the DC was not compared with Radiance's" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-dcref.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
L=$LUMX
. "$SRCDIR/tests/cli/trace_lib.sh"
"$L" trace -q --sensors "$S/scene/photocells.pts" --window window_glazing --sky 4 \
    --samples 262144 -o dc.lmx "$S/scene/room.mat" "$S/scene/room.rad" \
    "$S/scene/southwall.rad" "$S/scene/glasswindow.rad" "$S/scene/ground.mat" \
    "$S/scene/ground.rad" "$S/scene/sky_glow.rad" &&
    "$L" convert "$S/matrices/photocells_dc_mf4.mtx" rad.lmx &&
    "$L" sky -q --at "12 21 15:00" --cie overcast -m 4 oc.lmx ||
    { echo "FAIL: making the inputs"; exit 1; }

# Radiance's noise: the east-west asymmetry of its rows 2-5 (green), patches
# j and n - j of each row of n patches (Reinhart MF:4: rows of 4 x the
# Tregenza band's patches, the first centred on north)
"$L" convert rad.lmx --to ascii rad.txt || fail "convert"
sig=$(awk 'BEGIN { split("30 30 24 24 18 12 6", tb, " "); p = 1
        for (b = 1; b <= 7; b++) for (r = 0; r < 4; r++) { n = 4 * tb[b]
            for (j = 0; j < n; j++) side[p + j] = (j == 0 || 2 * j == n) ? 0 : (j < n / 2 ? 1 : -1); p += n } }
    f { row++; e = w = 0; for (k = 1; k <= 2305; k++) { v = $(3 * k + 2); if (side[k] > 0) e += v; else if (side[k] < 0) w += v }
        if (row >= 3 && row <= 6) { a = (e - w) / (e + w); ss += a * a; m++ } }
    /^$/ { f = 1 }
    END { if (m != 4) exit 1; printf "%.6g", sqrt(ss / m) }' rad.txt) || fail "the mirror asymmetry"
echo "Radiance's noise of a row sum, from its mirror asymmetry (rows 2-5): $sig"
n=$((n + 1))
awk -v s="$sig" 'BEGIN { exit !(s > 0.001 && s < 0.03) }' ||
    fail "Radiance's measured noise $sig is not 0.1 .. 3 %: the symmetry reading is wrong"

lux() { "$L" timestep "$1" oc.lmx | "$L" lux - --to ascii -o - | sed '1,/^$/d' | awk 'NF { print $1 }'; }
rel dc.lmx > e.v
rowsums dc.lmx > l.v
rowsums rad.lmx > r.v
lux dc.lmx > lo.v
lux rad.lmx > ro.v
# zcheck NAME FILE-LUMX FILE-RADIANCE: rows 1-5 within 4 combined standard errors
zcheck() {
    n=$((n + 1))
    paste "$2" "$3" e.v | awk -v s="$sig" -v name="$1" 'NR >= 2 && NR <= 6 { d = $1 / $2 - 1; z = d / sqrt(s * s + $3 * $3)
            printf "%s%+.2f%% (z %+.1f)", (NR > 2 ? " " : name ": "), 100 * d, z; if (!(z > -4 && z < 4)) bad = 1 }
        END { print ""; exit bad || NR != 6 }' || fail "$1: more than 4 standard errors from Radiance"
}
zcheck "row sums, sensors 1-5" l.v r.v
zcheck "overcast illuminance, sensors 1-5" lo.v ro.v
n=$((n + 1))
paste l.v r.v lo.v ro.v | awk 'NR == 1 { pi = atan2(0, -1); d1 = $1 / pi - 1; d2 = $2 / pi - 1; d3 = $3 / $4 - 1
        printf "sensor 0 (open sky): row sums %.7g %.7g, overcast %+.3f%%\n", $1, $2, 100 * d3
        exit !(d1 < 1e-6 && d1 > -1e-6 && d2 < 1e-6 && d2 > -1e-6 && d3 < 0.001 && d3 > -0.001) }' ||
    fail "sensor 0 under the open sky"

echo "$n checks against Radiance's DC, $fails failed"
[ $fails = 0 ]
