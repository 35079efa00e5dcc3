#!/bin/sh
# SPDX-License-Identifier: MIT
# Appendix example: a window in bands under an overhang, and a shade that
# comes down from the top on a schedule.
#
# The south window of the example room in three horizontal bands (bands.rad),
# each its own window group with its own D (the overhang, overhang.rad,
# shades the top band most) and V.  Each band has two states: clear glazing,
# or shaded (the venetian blind of ../shared/data/frads when present, else a
# dark pane lumx makes).  A schedule says, per band and hour, which state it
# is in: a roller shade lowered from the top, all the way down from October to
# March between 10:00 and 15:00 (low sun), over the top band only from April
# to September between 11:00 and 14:00.  `lumx shade` picks each band's T per
# time step in one pass (Radiance's dctimestep takes one T for the year).
#
#   examples/bands/run.sh path/to/lumx [OUTDIR]
#   environment: SHARED (../shared), QUICK=1 (fewer rays: for the tests)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=$1
out=${2:-bands-out}
R=$here/../room
SHARED=${SHARED:-$here/../../../shared}
mkdir -p "$out"
cd "$out"
. "$here/../lib.sh"
if [ "${QUICK:-0}" = 1 ]; then DS=256 VS=4096; else DS=1024 VS=16384; fi
DS=${DSAMPLES:-$DS} VS=${VSAMPLES:-$VS}
G="--window top_glow:name=top --window mid_glow:name=mid --window bot_glow:name=bot"

# shellcheck disable=SC2086
step "D per band: window band -> sky past the overhang, MF:4" \
    "$L" trace -q --daylight $G --mf 4 --samples $DS -o D_%s.lmx \
    "$R/outside.rad" "$here/overhang.rad" "$here/bands.rad"
# shellcheck disable=SC2086
step "V per band: band -> 5 workplane sensors" \
    "$L" trace -q --sensors "$here/../one-window/sensors.pts" $G --samples $VS -o V_%s.lmx \
    "$R/room.mat" "$R/room.rad" "$here/bands.rad"
step "state 0: clear glazing" "$L" bsdf --glazing 0.7 T_clear.lmx
if [ -f "$SHARED/data/frads/blinds30.xml" ]; then
    step "state 1: venetian blind" "$L" bsdf "$SHARED/data/frads/blinds30.xml" T_shade.lmx
else
    echo "note: $SHARED/data/frads is absent: a dark pane stands in for the shade"
    step "state 1: stand-in shade (a pane, TVIS 0.1)" "$L" bsdf --glazing 0.1 T_shade.lmx
fi
if [ -f "$SHARED/data/frads/oak.wea" ]; then WEA=$SHARED/data/frads/oak.wea; else
    step "weather: a clear-sky year" "$L" weather --clear weather.wea
    WEA=weather.wea
fi
step "a year of skies, MF:4" "$L" sky -q -m 4 "$WEA" year.lmx

# the schedule: 3 bands (top, mid, bot) x 8760 hours, 1 = shaded
step "the shade schedule (3 bands x 8760 h)" sh -c '
{ printf "#?RADIANCE\nNROWS=3\nNCOLS=8760\nNCOMP=1\nFORMAT=ascii\n\n"
  for b in 0 1 2; do
    awk -v b=$b "BEGIN { split(\"31 28 31 30 31 30 31 31 30 31 30 31\", md); m = 1; d = 0;
        for (t = 0; t < 8760; t++) {
            day = int(t / 24); h = t % 24;
            while (day >= d + md[m]) { d += md[m]; m++ }
            winter = m <= 3 || m >= 10;
            s = winter ? (h >= 10 && h < 15) : (b == 0 && h >= 11 && h < 14);
            print s
        } }"
  done; } > schedule.txt'

B="V_top.lmx,D_top.lmx,T_clear.lmx,T_shade.lmx V_mid.lmx,D_mid.lmx,T_clear.lmx,T_shade.lmx"
B="$B V_bot.lmx,D_bot.lmx,T_clear.lmx,T_shade.lmx"
# shellcheck disable=SC2086
step "the year with the scheduled shade, in one pass" \
    sh -c "'$L' shade schedule.txt year.lmx $B | '$L' lux - -o year_scheduled.lmx"
for s in clear shade; do
    step "the year with every band $s (for comparison)" sh -c "
        for b in top mid bot; do '$L' timestep V_\$b.lmx T_$s.lmx D_\$b.lmx year.lmx -o part_\$b.lmx || exit 1; done &&
        '$L' add part_top.lmx part_mid.lmx part_bot.lmx | '$L' lux - -o year_$s.lmx"
done
for y in clear scheduled shade; do
    "$L" metrics year_$y.lmx -o metrics_$y.txt
done

echo
echo "Workplane, 1..5 m from the window: annual mean occupied illuminance (lux) and DA300"
for y in clear scheduled shade; do
    printf '  %-10s' "$y"
    # columns: sensor x y z DA cDA UDI... mean_lux; sensor 0 is the rooftop one
    awk '!/^#/ { printf " %6.0f/%3.0f%%", $11, 100 * $5 }' metrics_$y.txt
    echo
done
summary D_top.lmx D_mid.lmx D_bot.lmx V_top.lmx schedule.txt year_scheduled.lmx metrics_scheduled.txt
