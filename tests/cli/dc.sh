#!/bin/sh
# SPDX-License-Identifier: MIT
# Two-phase daylight coefficients through the glazing as modelled, lumx trace
# --sensors --sky MF (the window polygons are portals: here a Radiance glass
# pane of normal transmittance 0.7 in the bundled room's opening):
#  - against the three-phase V.T.D of the same room with the pane's Klems T
#    (lumx bsdf --glazing 0.7): the sensors' row sums, the irradiance under a
#    uniform sky, within 4 standard errors of the two Monte Carlo estimates
#    (each trace's own, from its header: 0.2-0.9 % a row at 16384 samples a
#    sensor; measured |z| <= 2.7) and within 3 % (what the three-phase split
#    leaves out here: D is traced without the building, whose shadow on the
#    ground DC sees, and V's window does not reflect the room back as the
#    pane does: DC comes out 0.5 % lower on average; measured -2.1 .. +1.2 %.
#    The Klems bins' average of the pane's angular transmission is a small
#    part: DC through the glass and through the pane's own BSDF differ by
#    0.1 % on average at 262144 samples, tests/cli/bsdf_trace.sh);
#  - a sensor above the roof sees the open sky: its row sums to pi (the
#    irradiance of a unit sky) within 1e-6, and it is 0 in V (no window);
#  - its columns are the sky patches of the MF asked for, ground first;
#  - an open opening (a void portal) lets more light in than the pane;
#  - the errors: --sky with --daylight (usage), a glow portal (exit 1).
# Against Radiance's rcontrib: tests/cli/dc_ref.sh (needs ../shared).
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-dc.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room
L=$LUMX
. "$SRCDIR/examples/lib.sh"
. "$SRCDIR/tests/cli/trace_lib.sh"
glass_rad 0.7 > glass.rad
sed 's/^pane_glass polygon pane$/void polygon pane/' glass.rad > open.rad
grep -q '^void polygon pane$' open.rad || { echo "FAIL: making the open portal"; exit 1; }
{ cat "$R/grid.pts"; echo "2 3 3 0 0 1"; } > pts.txt

"$L" trace -q --sensors pts.txt --window pane --sky 1 -o dc.lmx \
    "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" &&
    "$L" trace -q --sensors pts.txt --window pane --sky 1 -o dc_open.lmx \
        "$R/room.mat" "$R/room.rad" open.rad "$R/outside.rad" &&
    "$L" trace -q --sensors pts.txt --window window -o v.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" trace -q --daylight --window window -o d.lmx "$R/outside.rad" "$R/window.rad" &&
    "$L" bsdf -q --glazing 0.7 t.lmx && "$L" matmul v.lmx t.lmx d.lmx -o vtd.lmx ||
    { echo "FAIL: making the matrices"; exit 1; }

n=$((n + 1))
"$L" info dc.lmx > info.txt
grep -q '^dimensions: *16 x 146 x 3' info.txt && grep -q '^columns: *sky.*mf=1.*ground' info.txt ||
    fail "DC: not 16 sensors x the 146 MF:1 patches, ground first: $(head -6 info.txt)"

rowsums dc.lmx > dc.v
rowsums vtd.lmx > vtd.v
rowsums dc_open.lmx > open.v
# the relative standard errors of the row sums, from the headers (D's, over
# 145 bins x 146 patches averaged into each V.T.D row, is far smaller)
rel dc.lmx > dc.e
rel v.lmx > v.e
n=$((n + 1))
paste dc.v vtd.v dc.e v.e | awk 'NR <= 15 { d = $1 / $2 - 1; s = sqrt($3 * $3 + $4 * $4); z = d / s
        printf "%+.1f%% (z %+.1f) ", 100 * d, z; if (!(z > -4 && z < 4) || !(d > -0.03 && d < 0.03)) bad = 1 }
    END { print "(DC against V.T.D, sensors 0-14)"; exit bad || NR != 16 }' ||
    fail "DC and V.T.D differ by more than 4 standard errors or 3 %"
n=$((n + 1))
paste dc.v vtd.v | awk 'NR == 16 { d = $1 / atan2(0, -1) - 1; if (!(d < 1e-6 && d > -1e-6) || $2 != 0) bad = 1; print "roof: " $1, $2 }
    END { exit bad }' || fail "the roof sensor: not pi in DC and 0 in V"
n=$((n + 1))
paste dc.v open.v | awk 'NR <= 15 && !($2 > $1 * 1.1) { bad = 1 } END { exit bad }' ||
    fail "the open opening does not let in more than the pane"

# pixels (--view --sky): the window pixels see sky and ground through the
# pane sharply, where V.T.D smears them over Klems bins (a pixel just above
# the horizon: 0.70 against 0.42, half sky and half ground); the image's
# total within 15 % of V.T.D's (measured +7.5 %, all of it in the window
# pixels; the room's pixels -1.6 %)
n=$((n + 1))
"$L" trace -q --view "$R/room.vf" --res 40x30 --samples 256 --window pane --sky 1 -o pdc.lmx \
    "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" &&
    "$L" trace -q --view "$R/room.vf" --res 40x30 --samples 256 --window window -o pv.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" matmul pv.lmx t.lmx d.lmx -o pvtd.lmx || fail "pixels: exit $?"
tot() { "$L" sum --over cols "$1" -o - | "$L" sum --over rows - --to ascii -o - | sed '1,/^$/d' | awk 'NF { print $2 }'; }
a=$(tot pdc.lmx) b=$(tot pvtd.lmx)
awk -v a="$a" -v b="$b" 'BEGIN { d = a / b - 1; printf "pixels: DC total %+.1f%% of V.T.D\n", 100 * d; exit !(d > -0.15 && d < 0.15) }' ||
    fail "pixels: DC's total is not within 15 % of V.T.D's"

# usage errors
n=$((n + 1))
"$L" trace -q --daylight --sky 1 --window window -o x.lmx "$R/outside.rad" "$R/window.rad" 2> e1.txt
[ $? = 2 ] || fail "--sky with --daylight: not a usage error: $(cat e1.txt)"
n=$((n + 1))
"$L" trace -q --sensors pts.txt --window window --sky 1 -o x.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad" "$R/outside.rad" 2> e2.txt
[ $? = 1 ] && grep -q 'is a light source' e2.txt || fail "a glow portal: $(cat e2.txt)"
[ ! -e x.lmx ] || fail "x.lmx written"

echo "$n DC checks, $fails failed"
[ $fails = 0 ]
