#!/bin/sh
# SPDX-License-Identifier: MIT
# The five-phase product, lumx timestep V T D S V_d D_d S_d C_ds S_sun, on
# the bundled room under a clear year (every matrix made by lumx: trace,
# trace --direct, trace --suns, sky, sky -d, sky --suns, bsdf --glazing):
#  - it is its three parts, each made by its own command, combined: the
#    same bits as (V.T.D.S - V_d.T.D_d.S_d) + C_ds.S_sun summed in float64
#    and rounded once (lumx sub/add), so one pass changes nothing;
#  - against the three-phase result: the grid's annual light within 5 %
#    (measured 2.0 %: the same sun, redistributed and seen through the
#    pane's own angular transmittance instead of a Klems T), and the sun
#    that the patches and bins smear over the room -- direct sun of 1000 lux
#    or more at the sensors 3 m from the window, which no sun reaches -- gone
#    (the hours with sun follow C_ds, whose hours tests/cli/suns_trace.sh
#    checks against the geometry);
#  - bad operands: time steps that differ, rows that differ, exit 1, no output.
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-five.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room
L=$LUMX
. "$SRCDIR/examples/lib.sh"

glass_rad 0.7 > glass.rad
"$L" weather -q --clear --lat 37.72 --lon -122.22 --tz -8 w.wea &&
    "$L" sky -q -m 1 w.wea s.lmx && "$L" sky -q -d -m 1 w.wea sd.lmx &&
    "$L" sky -q --suns w.wea ssun.lmx && "$L" bsdf -q --glazing 0.7 t.lmx &&
    "$L" trace -q --daylight --window window --samples 512 -o d.lmx "$R/outside.rad" "$R/window.rad" &&
    "$L" trace -q --daylight --window window --samples 512 --direct -o dd.lmx \
        "$R/outside.rad" "$R/window.rad" &&
    "$L" trace -q --sensors "$R/grid.pts" --window window --samples 4096 -o v.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" trace -q --sensors "$R/grid.pts" --window window --samples 4096 --direct -o vd.lmx \
        "$R/room.mat" "$R/room.rad" "$R/window.rad" &&
    "$L" trace -q --sensors "$R/grid.pts" --suns ssun.lmx -o cds.lmx \
        "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" ||
    { echo "FAIL: making the inputs"; exit 1; }

# one pass = its parts
n=$((n + 1))
"$L" timestep v.lmx t.lmx d.lmx s.lmx vd.lmx dd.lmx sd.lmx cds.lmx ssun.lmx -o five.lmx &&
    "$L" timestep v.lmx t.lmx d.lmx s.lmx -o three.lmx &&
    "$L" timestep vd.lmx t.lmx dd.lmx sd.lmx -o smeared.lmx &&
    "$L" timestep cds.lmx ssun.lmx -o sun.lmx &&
    "$L" sub --dtype float64 three.lmx smeared.lmx -o q.lmx &&
    "$L" add --dtype float32 q.lmx sun.lmx -o parts.lmx ||
    fail "the products: exit $?"
"$L" cmp --exact five.lmx parts.lmx > cmp.txt || fail "one pass differs from its parts: $(cat cmp.txt)"
"$L" info five.lmx | grep -q '^units: *irradiance' || fail "five-phase: not irradiance"

# against three-phase: annual lux-hours of the grid, per sensor the hours of
# direct sun >= 1000 lux (metrics' ASE hours column)
for f in three five smeared sun; do
    "$L" lux $f.lmx -o ${f}_lux.lmx || fail "lux $f"
done
total() { "$L" sum --over cols "$1" --to ascii -o - | awk 'f { s += $1 } /^$/ { f = 1 } END { print s }'; }
t3=$(total three_lux.lmx) t5=$(total five_lux.lmx)
n=$((n + 1))
awk -v a="$t3" -v b="$t5" 'BEGIN { d = (b - a) / a; printf "grid light: five-phase %+.1f %% of three-phase\n", 100 * d
    exit !(a > 0 && d < 0.05 && d > -0.05) }' || fail "the grid's annual light differs by more than 5 %"
"$L" metrics --direct smeared_lux.lmx three_lux.lmx > m3.txt &&
    "$L" metrics --direct sun_lux.lmx five_lux.lmx > m5.txt || fail "metrics"
# sensors 6-8 (y = 3 m): smeared sun, no real sun; 0-2 (y = 1 m) get sun in both
n=$((n + 1))
awk '!/^#/ && $1 >= 6 && $1 <= 8 && $NF > 0 { k++ } !/^#/ && $1 <= 2 && $NF > 0 { s++ }
     END { exit !(k == 3 && s == 3) }' m3.txt || fail "three-phase: no smeared sun at 3 m ($(cat m3.txt))"
n=$((n + 1))
awk '!/^#/ && $1 >= 6 && $1 <= 8 && $NF > 0 { k++ } !/^#/ && $1 <= 2 && $NF > 0 { s++ }
     END { exit !(k == 0 && s == 3) }' m5.txt || fail "five-phase: sun hours at 3 m or none at 1 m"
echo "direct-sun hours >= 1000 lux, sensors 0..8: three-phase $(awk '!/^#/ && $1 <= 8 { printf "%s ", $NF }' m3.txt)"
echo "                                            five-phase  $(awk '!/^#/ && $1 <= 8 { printf "%s ", $NF }' m5.txt)"

# bad operands
n=$((n + 1))
# S_d an hour late
"$L" gen --shape 146x8760 --seed 3 --rows 'sky mf=1 ground=first' \
    --cols 'time n=8760 start=01-01T01:30 step=60' --units radiance sdx.lmx || fail "gen"
"$L" timestep v.lmx t.lmx d.lmx s.lmx vd.lmx dd.lmx sdx.lmx cds.lmx ssun.lmx -o bad.lmx 2> err1.txt
[ $? = 1 ] && grep -q 'not the same time steps' err1.txt && [ ! -e bad.lmx ] ||
    fail "S_d without S's time axis: $(cat err1.txt)"
n=$((n + 1))
rm -f bad.lmx
"$L" slice --rows 0-13 vd.lmx -o vd14.lmx || fail "slice"
"$L" timestep v.lmx t.lmx d.lmx s.lmx vd14.lmx dd.lmx sd.lmx cds.lmx ssun.lmx -o bad.lmx 2> err2.txt
[ $? = 1 ] && grep -q 'v.lmx has 15 rows, vd14.lmx 14' err2.txt && [ ! -e bad.lmx ] ||
    fail "V_d with other rows: $(cat err2.txt)"

echo "$n five-phase checks, $fails failed"
[ $fails = 0 ]
