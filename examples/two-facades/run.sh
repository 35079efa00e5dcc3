#!/bin/sh
# SPDX-License-Identifier: MIT
# Tutorial example 2: two window groups on two facades.
#
# The example room with two south windows (one group, "south") and one east
# window ("east"), nine workplane sensors.  One D and one V per group, each in
# its own Klems frame (south: normal +y; east: normal -x; up +z); a different
# fenestration per group: the venetian blind (../shared/data/frads/blinds30.xml
# when present, else a darker pane lumx makes) on the south facade only,
# clear glazing on the east.  The results of the groups are summed, for a
# morning (07:00) and an afternoon (13:00) sky of June 21 (CIE clear with sun)
# and for a year; the share of each group is printed.
#
#   examples/two-facades/run.sh path/to/lumx [OUTDIR]
#   environment: SHARED (../shared), QUICK=1 (fewer rays: for the tests)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=$1
out=${2:-two-facades-out}
R=$here/../room
SHARED=${SHARED:-$here/../../../shared}
mkdir -p "$out"
cd "$out"
. "$here/../lib.sh"
if [ "${QUICK:-0}" = 1 ]; then DS=256 VS=4096; else DS=1024 VS=16384; fi
DS=${DSAMPLES:-$DS} VS=${VSAMPLES:-$VS}
G="--window south_glow:name=south --window east_glow:name=east"

# shellcheck disable=SC2086
step "D of both groups: window -> sky, MF:4" \
    "$L" trace -q --daylight $G --mf 4 --samples $DS -o D_%s.lmx "$R/outside.rad" "$here/windows.rad"
# shellcheck disable=SC2086
step "V of both groups: window -> 9 workplane sensors" \
    "$L" trace -q --sensors "$here/sensors.pts" $G --samples $VS -o V_%s.lmx \
    "$R/room.mat" "$here/room2.rad" "$here/windows.rad"
if [ -f "$SHARED/data/frads/blinds30.xml" ]; then
    step "south: venetian blind (blinds30.xml)" "$L" bsdf "$SHARED/data/frads/blinds30.xml" T_south.lmx
else
    echo "note: $SHARED/data/frads is absent: a darker pane stands in for the blind"
    step "south: stand-in for the blind (a pane, TVIS 0.25)" "$L" bsdf --glazing 0.25 T_south.lmx
fi
step "east: clear glazing (TVIS 0.7) in the east window's frame" \
    "$L" bsdf --glazing 0.7 --normal -1,0,0 --up 0,0,1 T_east.lmx
step "south, for comparison: the same clear glazing" "$L" bsdf --glazing 0.7 T_south_clear.lmx

for t in 07:00 13:00; do
    n=$(echo "$t" | tr -d :)
    step "sky: June 21 $t, CIE clear with sun, MF:4" "$L" sky -q --at "06 21 $t" -m 4 sky_$n.lmx
    for g in south east; do
        step "$g at $t: V.T.D.s in lux" \
            sh -c "'$L' timestep V_$g.lmx T_$g.lmx D_$g.lmx sky_$n.lmx | '$L' lux - -o lux_${g}_$n.lmx"
    done
    step "both groups at $t: the sum" "$L" add lux_south_$n.lmx lux_east_$n.lmx -o lux_$n.lmx
    step "south at $t with clear glazing (to compare the facades)" \
        sh -c "'$L' timestep V_south.lmx T_south_clear.lmx D_south.lmx sky_$n.lmx | '$L' lux - -o lux_southclear_$n.lmx"
done

if [ -f "$SHARED/data/frads/oak.wea" ]; then WEA=$SHARED/data/frads/oak.wea; else
    step "weather: a clear-sky year" "$L" weather --clear weather.wea
    WEA=weather.wea
fi
step "a year of skies, MF:4" "$L" sky -q -m 4 "$WEA" year.lmx
for g in south east; do
    step "$g: the year" \
        sh -c "'$L' timestep V_$g.lmx T_$g.lmx D_$g.lmx year.lmx | '$L' lux - -o year_$g.lmx"
done
step "the year, both groups, and its metrics" \
    sh -c "'$L' add year_south.lmx year_east.lmx -o year.lmx.lux && '$L' metrics year.lmx.lux -o metrics.txt"

echo
echo "Illuminance (lux) per sensor: south group, east group, sum"
for n in 0700 1300; do
    echo "  June 21 $n:"
    for f in lux_south_$n lux_east_$n lux_$n; do "$L" convert --to ascii $f.lmx $f.txt; done
    paste lux_south_$n.txt lux_east_$n.txt lux_$n.txt | sed '1,/^[[:space:]]*$/d' |
        awk '{ printf "    %2d  %8.0f %8.0f %8.0f\n", NR - 1, $1, $2, $3 }'
done
echo "Sum over the sensors (lux): south with blinds, south if clear, east (clear)"
for n in 0700 1300; do
    for f in lux_south_$n lux_southclear_$n lux_east_$n; do
        "$L" sum --over rows "$f.lmx" | "$L" sum --over cols - | "$L" convert --to ascii - - | sed '1,/^$/d' | tr -d ' \t' > $f.total
    done
    printf '  %s  %10.0f %10.0f %10.0f\n' "$n" "$(cat lux_south_$n.total)" \
        "$(cat lux_southclear_$n.total)" "$(cat lux_east_$n.total)"
done
tail -1 metrics.txt
summary D_south.lmx D_east.lmx V_south.lmx V_east.lmx T_south.lmx T_east.lmx lux_0700.lmx \
    lux_1300.lmx year.lmx.lux metrics.txt
