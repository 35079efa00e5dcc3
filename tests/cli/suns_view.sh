#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx trace --view --suns (C_ds of a picture, for the five-phase method's
# images): a pixel's coefficients are those of a sensor at the point its
# centre ray meets, facing the side seen, times the surface's diffuse
# reflectance / pi.  Checked on the bundled room under a clear year's suns:
#  - a view straight down onto the floor (grey 0.2), 9 x 9 pixels, so that
#    the centre pixel's ray goes exactly along the view direction and meets
#    the floor at (2, 3, 0): that pixel's row = 0.2 / pi x the row of a
#    sensor "2 3 1e-9 0 0 1" (a hair above the floor, which the pixel's own
#    shadow rays skip), sun by sun, within 1e-6 (two float32 roundings);
#    the sun reaches that point on some hours (the row is not all 0);
#  - a view straight at the window, through its glass pane, or a trans pane
#    that also reflects diffusely: the centre pixel counts nothing (what is
#    beyond the glazing stays three-phase; the pane's room side, the side
#    seen, gets no sun);
#  - the same with the pane a Klems BSDF (its XML from lumx bsdf --glazing),
#    which spreads the sun into its bins;
#  - the rows are the view's pixels, the columns the suns;
#  - the five-phase product runs on such a picture (V, V_d of the view).
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-sunv.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room
L=$LUMX
. "$SRCDIR/examples/lib.sh"
glass_rad 0.7 > glass.rad
S="$R/room.mat $R/room.rad glass.rad $R/outside.rad"
"$L" weather -q --clear --lat 37.72 --lon -122.22 --tz -8 w.wea && "$L" sky -q --suns w.wea s.lmx &&
    echo "2 3 1e-9 0 0 1" > p.pts &&
    "$L" trace -q --sensors p.pts --suns s.lmx --samples 16 -o sensor.lmx $S &&
    "$L" trace -q --view '-vtv -vp 2 3 2.4 -vd 0 0 -1 -vu 0 1 0 -vh 60 -vv 60' --res 9x9 \
        --suns s.lmx --samples 16 -o down.lmx $S &&
    "$L" trace -q --view '-vtv -vp 2 3 1.5 -vd 0 -1 0 -vu 0 0 1 -vh 20 -vv 20' --res 9x9 \
        --suns s.lmx --samples 16 -o win.lmx $S ||
    { echo "FAIL: making the matrices"; exit 1; }

n=$((n + 1))
"$L" info down.lmx > info.txt
grep -q '^dimensions: *81 x ' info.txt && grep -q '^rows: *pixel 9x9 view' info.txt &&
    grep -q '^columns: *sun' info.txt || fail "not 81 pixels x the suns: $(head -6 info.txt)"

n=$((n + 1))
"$L" slice --rows 40 down.lmx --to ascii -o px.txt && "$L" convert sensor.lmx --to ascii px0.txt ||
    fail "slicing"
sed '1,/^[[:space:]]*$/d' px.txt > a.v
sed '1,/^[[:space:]]*$/d' px0.txt > b.v
paste a.v b.v | awk 'NF {
        h = NF / 2; for (i = 1; i <= h; i++) { a = $i; b = $(i + h) * 0.2 / atan2(0, -1)
            if (b > 0) lit++
            if (a - b > 1e-6 * (a + b) + 1e-30 || b - a > 1e-6 * (a + b) + 1e-30) { bad++; if (bad < 4) print "sun " i ": " a " vs " b } } }
    END { printf "centre pixel against 0.2/pi x the sensor: %d values lit, %d off\n", lit, bad; exit bad || lit < 100 }' ||
    fail "the centre pixel is not 0.2/pi x the sensor at the point it sees"

# the same through the pane as a Klems BSDF (the sun spread into its bins)
n=$((n + 1))
"$L" bsdf -q --glazing 0.7 --xml pane.xml tp.lmx &&
    { echo 'void BSDF pane_glass 6 0 pane.xml 0 0 1 . 0 0'; sed -n '/^pane_glass polygon/,$p' glass.rad; } > bsdf.rad &&
    grep -q '^pane_glass polygon pane$' bsdf.rad || fail "making the BSDF pane"
B="$R/room.mat $R/room.rad bsdf.rad $R/outside.rad"
if "$L" trace -q --sensors p.pts --suns s.lmx --samples 16 -o sensorb.lmx $B &&
    "$L" trace -q --view '-vtv -vp 2 3 2.4 -vd 0 0 -1 -vu 0 1 0 -vh 60 -vv 60' --res 9x9 \
        --suns s.lmx --samples 16 -o downb.lmx $B &&
    "$L" slice --rows 40 downb.lmx --to ascii -o pxb.txt && "$L" convert sensorb.lmx --to ascii pxb0.txt; then
    sed '1,/^[[:space:]]*$/d' pxb.txt > a.v
    sed '1,/^[[:space:]]*$/d' pxb0.txt > b.v
    paste a.v b.v | awk 'NF {
            h = NF / 2; for (i = 1; i <= h; i++) { a = $i; b = $(i + h) * 0.2 / atan2(0, -1)
                if (b > 0) lit++
                if (a - b > 1e-6 * (a + b) + 1e-30 || b - a > 1e-6 * (a + b) + 1e-30) bad++ } }
        END { printf "through a BSDF pane: %d values lit, %d off\n", lit, bad; exit bad || lit < 100 }' ||
        fail "through a BSDF pane, the centre pixel is not 0.2/pi x the sensor at the point it sees"
else
    fail "C_ds of the sensor and the view through a BSDF pane"
fi

# also a pane of trans that reflects diffusely (0.4) and transmits straight
sed 's/^void glass pane_glass$/void trans pane_glass/; s/^3 \([0-9.]*\) .*$/7 0.8 0.8 0.8 0 0 0.5 1/' glass.rad > trans.rad
grep -q '^7 0.8 0.8 0.8 0 0 0.5 1$' trans.rad || fail "making the trans pane"
"$L" trace -q --view '-vtv -vp 2 3 1.5 -vd 0 -1 0 -vu 0 0 1 -vh 20 -vv 20' --res 9x9 \
    --suns s.lmx --samples 16 -o wint.lmx "$R/room.mat" "$R/room.rad" trans.rad "$R/outside.rad" ||
    fail "the trans pane"
for w in win wint; do
    n=$((n + 1))
    "$L" slice --rows 40 $w.lmx --to ascii -o w.txt || fail "slicing"
    sed '1,/^[[:space:]]*$/d' w.txt | awk 'NF { for (i = 1; i <= NF; i++) if ($i != 0) bad++ } END { exit bad }' ||
        fail "$w: a pixel seeing the window pane counts sun"
done

# the five-phase picture (V, V_d of the same 9 x 9 view)
n=$((n + 1))
V='-vtv -vp 2 3 2.4 -vd 0 0 -1 -vu 0 1 0 -vh 60 -vv 60'
"$L" sky -q -m 1 w.wea sky.lmx && "$L" sky -q -d -m 1 w.wea skyd.lmx && "$L" bsdf -q --glazing 0.7 t.lmx &&
    "$L" trace -q --daylight --window window --samples 64 -o d.lmx "$R/outside.rad" "$R/window.rad" &&
    "$L" trace -q --daylight --window window --samples 64 --direct -o dd.lmx "$R/outside.rad" "$R/window.rad" &&
    "$L" trace -q --view "$V" --res 9x9 --samples 16 --window window -o v.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" trace -q --view "$V" --res 9x9 --samples 16 --window window --direct -o vd.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" timestep v.lmx t.lmx d.lmx sky.lmx vd.lmx dd.lmx skyd.lmx down.lmx s.lmx -o five.lmx &&
    "$L" info five.lmx | grep -q '^units: *radiance' || fail "the five-phase picture"

echo "$n checks of C_ds for pictures, $fails failed"
[ $fails = 0 ]
