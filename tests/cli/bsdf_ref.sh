#!/bin/sh
# SPDX-License-Identifier: MIT
# Two-phase DC through real shading BSDFs, ../shared/data/frads's venetian
# blind (blinds30.xml: "Transmission Back" only, so its room-side
# transmission comes by reciprocity) and fabric (2011-SA1.xml, all four
# blocks), as BSDF portals in the bundled room's opening, sky only outside:
#  - with their transmission alone (reflection blocks dropped), the
#    sensors' row sums against V.T.D with each file's own T, within 4
#    combined standard errors (the three-phase split is exact here: nothing
#    outside makes the window's light vary over its area; measured |z| <= 2);
#  - with the whole file, DC is brighter than V.T.D on average by 0.5 to 5 %:
#    the shade reflects the room's light back in, which V's window (a
#    receiver) drops (measured +1.0 % blind, +2.7 % fabric, the fabric's
#    room-side reflectance 0.56 against the blind's 0.24; with the
#    reflection dropped the mean is +0.1 .. +0.2 %, and its noise over the
#    15 sensors about 0.15 %, so 0.5 % tells the reflection from none).
set -u
: "${LUMX:?}" "${SRCDIR:?}"
X=${SHARED:-}/data/frads
if [ ! -f "$X/blinds30.xml" ] || [ ! -f "$X/2011-SA1.xml" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); DC through real shading BSDFs not checked" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-bsdfref.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
L=$LUMX
R=$SRCDIR/examples/room
. "$SRCDIR/tests/cli/trace_lib.sh"
sed -n '/sky_glow/,$p' "$R/outside.rad" > sky.rad
"$L" trace -q --sensors "$R/grid.pts" --window window -o v.lmx "$R/room.mat" "$R/room.rad" \
    "$R/window.rad" &&
    "$L" trace -q --daylight --window window -o d.lmx sky.rad "$R/window.rad" ||
    { echo "FAIL: V and D"; exit 1; }
rel v.lmx > v.e
for F in blinds30 2011-SA1; do
    transmission_only "$X/$F.xml" > t.xml
    [ "$("$L" bsdf --list t.xml | grep -c Reflection)" = 0 ] || fail "$F: dropping its reflection"
    for W in t whole; do
        x=t.xml
        [ $W = whole ] && x=$X/$F.xml
        printf 'void BSDF sh 6 0 %s 0 0 1 . 0 0\nsh polygon pane 0 0 12  0.5 0 1   0.5 0 2   3.5 0 2   3.5 0 1\n' "$x" > sh.rad
        n=$((n + 1))
        if "$L" bsdf -q "$x" T.lmx && "$L" matmul v.lmx T.lmx d.lmx -o vtd.lmx &&
            "$L" trace -q --sensors "$R/grid.pts" --window pane --sky 1 -o dc.lmx "$R/room.mat" \
                "$R/room.rad" sh.rad sky.rad; then
            rowsums dc.lmx > dc.v
            rowsums vtd.lmx > vtd.v
            rel dc.lmx > dc.e
            paste dc.v vtd.v dc.e v.e | awk -v w=$W -v f=$F '{ d = $1 / $2 - 1; z = d / sqrt($3 * $3 + $4 * $4); m += d
                    if (w == "t" && !(z > -4 && z < 4)) bad = 1; if (z > zmax) zmax = z; if (z < zmin) zmin = z }
                END { m /= NR; printf "%s, %s: DC against V.T.D %+.2f %% on average, z %+.1f .. %+.1f\n",
                          f, (w == "t" ? "transmission alone" : "the whole file"), 100 * m, zmin, zmax
                      if (w == "whole" && !(m > 0.005 && m < 0.05)) bad = 1
                      exit bad || NR != 15 }' || fail "$F ($W): DC against V.T.D"
        else
            fail "$F ($W): the matrices"
        fi
    done
done
echo "$n checks of DC through shading BSDFs, $fails failed"
[ $fails = 0 ]
