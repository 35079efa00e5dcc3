#!/bin/sh
# SPDX-License-Identifier: MIT
# Klems BSDF surfaces in the tracer (Radiance's "BSDF" material, thickness 0,
# a WINDOW6 XML), the window of a two-phase DC (trace --sky) and of the
# direct sun (trace --suns).  The XMLs are made here from lumx bsdf --glazing
# 0.7 --xml (a specular pane: diagonal blocks): its transmission alone, and a
# Lambertian transmitter (every T value 0.5 / pi, no reflection) written
# into the same layout.
#  - Analytic, Lambertian window (2 m x 1 m) in the south wall of a black box,
#    a sensor 2 m in front of its centre facing it, sky and sun only:
#    the window's radiance is tau/pi x its irradiance, so
#      DC row sum (uniform sky of radiance 1, upper half: E = pi/2)
#        = tau/2 x PSA,
#      C_ds of a sun s (per unit radiance of the 0.533 deg disc)
#        = omega x tau/pi x max(0, -s_y) x PSA,
#    PSA = the projected solid angle of the window from the sensor
#    (4 corner rectangles, the parallel-plane form factor).  DC within 4 of
#    its standard errors (header; measured |z| 0.9); C_ds for the suns of a
#    June day within 1e-4 (the points on the window are a fixed (0,2) net,
#    1024 for 64 disc directions, integrating a smooth geometric factor:
#    measured 6e-6; 2e-4 with 256 points, 2e-2 with 16), and 0 for suns
#    behind the window's plane.
#  - The pane's transmission as a BSDF portal in the bundled room, sky only:
#    DC's row sums against V.T.D with the same XML's T, within 4 combined
#    standard errors (the three-phase split is exact here: nothing outside
#    makes the window's light vary over its area; measured |z| <= 2).  (With
#    the ground outside, the building's shadow on it is seen differently
#    from each part of the window, which V.T.D averages: DC is then 0.1 to
#    0.6 % off, as is the DC through Radiance glass in dc.sh.)
#  - Scene errors: thickness, function file, transform, added diffuse, a
#    file that is missing or not a BSDF; a relative file found beside the
#    scene file.
set -u
: "${LUMX:?}" "${SRCDIR:?}" "${FIXTURES:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-bsdft.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
L=$LUMX
R=$SRCDIR/examples/room
. "$SRCDIR/tests/cli/trace_lib.sh"

"$L" bsdf -q --glazing 0.7 --xml pane.xml t.lmx || { echo "FAIL: lumx bsdf --glazing"; exit 1; }
# set_blocks T R: every transmission value T, every reflection value R ("keep": as is)
set_blocks() {
    awk -v T="$1" -v R="$2" '/WavelengthDataDirection/ { refl = /Reflection/ }
        /<\/ScatteringData>/ { inside = 0 }
        inside { v = refl ? R : T; if (v == "keep") { print; next }
                 n = split($0, a, " "); line = ""
                 for (i = 1; i <= n; i++) line = line (i > 1 ? " " : "") v; print line; next }
        /<ScatteringData>/ { inside = 1 }
        { print }' pane.xml
}
set_blocks "$(awk 'BEGIN { printf "%.9g", 0.5 / atan2(0, -1) }')" 0 > lamb.xml
# the pane's transmission alone: its reflection blocks dropped
transmission_only pane.xml > panet.xml
"$L" bsdf --list lamb.xml | grep -q 'Transmission Front.*normal-incidence total 0.5000' &&
    [ "$("$L" bsdf --list panet.xml | grep -c Reflection)" = 0 ] &&
    [ "$("$L" bsdf --list panet.xml | grep -c Transmission)" = 2 ] ||
    { echo "FAIL: making the test's XMLs"; exit 1; }

# ---- the black box with a Lambertian window ----------------------------------
{
    echo 'void plastic black 0 0 5 0 0 0 0 0'
    for p in '0 0 0  0 4 0  4 4 0  4 0 0' '0 0 3  4 0 3  4 4 3  0 4 3' '0 4 0  0 4 3  4 4 3  4 4 0' \
        '0 0 0  0 0 3  0 4 3  0 4 0' '4 0 0  4 4 0  4 4 3  4 0 3' '0 0 0  4 0 0  4 0 1  0 0 1' \
        '0 0 2  4 0 2  4 0 3  0 0 3' '0 0 1  1 0 1  1 0 2  0 0 2' '3 0 1  4 0 1  4 0 2  3 0 2'; do
        echo "black polygon wall 0 0 12 $p"
    done
    echo 'void BSDF lamb 6 0 lamb.xml 0 0 1 . 0 0'
    echo 'lamb polygon win 0 0 12  1 0 1   1 0 2   3 0 2   3 0 1'
    echo 'void glow sky_glow 0 0 4 1 1 1 0'
    echo 'sky_glow source sky 0 0 4 0 0 1 180'
} > box.rad
echo "2 2 1.5 0 -1 0" > s.pts
psa=$(awk 'BEGIN { pi = atan2(0, -1); A = 1 / 2; B = 0.5 / 2
    F = (A / sqrt(1 + A * A) * atan2(B, sqrt(1 + A * A)) + B / sqrt(1 + B * B) * atan2(A, sqrt(1 + B * B))) / (2 * pi)
    printf "%.12g", pi * 4 * F }')

n=$((n + 1))
if "$L" trace -q --sensors s.pts --window win --sky 1 --samples 65536 -o dcl.lmx box.rad; then
    got=$("$L" sum --over cols dcl.lmx --to ascii -o - | sed '1,/^$/d' | awk 'NF { print $2 }')
    se=$("$L" info dcl.lmx | awk '$1 == "meta.trace.row_rel" { print $2 }')
    awk -v g="$got" -v p="$psa" -v se="$se" 'BEGIN { w = 0.5 / 2 * p; d = g / w - 1; z = d / se
        printf "DC through a Lambertian BSDF: %.7g, analytic %.7g (%+.3f%%, z %+.1f)\n", g, w, 100 * d, z
        exit !(z > -4 && z < 4 && se > 0 && se < 0.01) }' || fail "DC through the Lambertian window"
else
    fail "trace --sky through a BSDF window"
fi

n=$((n + 1))
"$L" sky -q --suns "$FIXTURES/ok-day.epw" suns.lmx &&
    "$L" trace -q --sensors s.pts --suns suns.lmx --to ascii -o cds.txt box.rad ||
    fail "trace --suns through a BSDF window"
# the suns' directions are in the header (lumx.cols.suns), the values one row
grep '^lumx.cols.suns=' cds.txt | sed 's/^[^=]*=//' | tr ' ' '\n' | paste - - - > dirs.txt
sed '1,/^$/d' cds.txt | awk 'NF' | tr -s ' \t' '\n\n' | sed '/^$/d' | awk 'NR % 3 == 2' > g.txt
paste dirs.txt g.txt | awk -v p="$psa" 'BEGIN { pi = atan2(0, -1); r = 0.2665 * pi / 180; om = pi * r * r }
    { want = $2 < 0 ? om * 0.5 / pi * -$2 * p : 0; got = $4; m++
      if (want > 0) { d = got / want - 1; if (d < 0) d = -d; if (d > worst) worst = d; lit++ }
      else if (got != 0) bad++ }
    END { printf "C_ds through a Lambertian BSDF: %d suns, %d in front of the window, worst relative error %.2e\n", m, lit, worst
          exit !(m > 8 && lit > 4 && !bad && worst < 1e-4) }' ||
    fail "C_ds through the Lambertian window against the analytic"

# ---- the pane's transmission, DC against V.T.D ----------------------------------
sed -n '/sky_glow/,$p' "$R/outside.rad" > sky.rad
grep -q '^sky_glow source' sky.rad || { echo "FAIL: the sky of outside.rad"; exit 1; }
printf 'void BSDF pane_t 6 0 panet.xml 0 0 1 . 0 0\npane_t polygon pane 0 0 12  0.5 0 1   0.5 0 2   3.5 0 2   3.5 0 1\n' > panet.rad
"$L" bsdf -q panet.xml tt.lmx || fail "T of the pane's transmission"
n=$((n + 1))
if "$L" trace -q --sensors "$R/grid.pts" --window pane --sky 1 -o dc.lmx "$R/room.mat" \
    "$R/room.rad" panet.rad sky.rad &&
    "$L" trace -q --sensors "$R/grid.pts" --window window -o v.lmx "$R/room.mat" "$R/room.rad" \
        "$R/window.rad" &&
    "$L" trace -q --daylight --window window -o d.lmx sky.rad "$R/window.rad" &&
    "$L" matmul v.lmx tt.lmx d.lmx -o vtd.lmx; then
    rowsums dc.lmx > dc.v
    rowsums vtd.lmx > vtd.v
    rel dc.lmx > dc.e
    rel v.lmx > v.e
    paste dc.v vtd.v dc.e v.e | awk '{ d = $1 / $2 - 1; s = sqrt($3 * $3 + $4 * $4); z = d / s
            printf "%s%+.2f%% (z %+.1f)", (NR > 1 ? " " : "DC through the BSDF pane against V.T.D: "), 100 * d, z
            if (!(z > -4 && z < 4)) bad = 1 }
        END { print ""; exit bad || NR != 15 }' || fail "DC through a BSDF pane differs from V.T.D"
else
    fail "making DC, V, D through the BSDF pane"
fi

# ---- scene errors ------------------------------------------------------------------
# bad "MATERIAL ARGS" PATTERN: lumx trace exits 1 and says PATTERN
bad() {
    n=$((n + 1))
    printf 'void BSDF m %s\nm polygon p 0 0 12  0 0 0  1 0 0  1 0 1  0 0 1\n' "$1" > bad.rad
    "$L" trace -q --sensors s.pts --window p --sky 1 -o bad.lmx bad.rad 2> err.txt
    r=$?
    [ $r = 1 ] && grep -q "$2" err.txt && grep -q 'bad.rad: line 1' err.txt && [ ! -e bad.lmx ] ||
        fail "BSDF \"$1\": exit $r, $(cat err.txt)"
}
bad '6 0.01 lamb.xml 0 0 1 . 0 0' 'thickness 0.01: only 0'
bad '6 0 lamb.xml 0 0 1 win.cal 0 0' 'function file "win.cal": not supported'
bad '7 0 lamb.xml 0 0 1 . -rz 0 0' 'transform arguments'
bad '6 0 lamb.xml 0 0 upz . 0 0' 'up vector "upz": expected a number'
bad '6 0 lamb.xml 0 0 0 . 0 0' 'zero up vector'
bad '6 0 lamb.xml 0 0 1 . 0 3 0.1 0.1 0.1' 'added diffuse'
bad '6 0 nosuch.xml 0 0 1 . 0 0' 'nosuch.xml'
bad '6 0 box.rad 0 0 1 . 0 0' 'box.rad'
bad '6 0 /dev/null 0 0 1 . 0 0' '/dev/null: not a regular file'
bad '4 0 lamb.xml 0 0 0 0' 'expected 6 string'
# a relative name is found beside the scene file
n=$((n + 1))
mkdir sub && cp lamb.xml sub/ && cp box.rad sub/ && mkdir elsewhere && cd elsewhere &&
    "$L" trace -q --sensors ../s.pts --window win --sky 1 --samples 1024 -o dc.lmx ../sub/box.rad ||
    fail "lamb.xml beside the scene file was not found"
cd "$work" || exit 1

echo "$n checks of BSDF surfaces, $fails failed"
[ $fails = 0 ]
