#!/bin/sh
# SPDX-License-Identifier: MIT
# Tutorial example 1: one south window, three fenestrations.
#
# The example room (examples/room) with its 3 m x 1 m south window; sensors:
# five on the workplane, 1 to 5 m from the window (sensors.pts), and one on
# the roof (roof.pts), which sees the sky directly: its daylight coefficients
# come from `lumx sky --sensors` (two-phase: DC . S), the workplane's from
# V . T . D . S.  Three fenestrations: clear glazing
# that lumx makes, and two shading BSDFs: Radiance's venetian blind and a
# fabric from ../shared/data/frads when that directory is there, otherwise
# two darker panes lumx makes (honestly not shades: a stand-in).  For each:
# the illuminance for one sky (Dec 21 15:00, CIE clear, as gensky makes it)
# and for a full year (Oakland's WEA when present, else a clear-sky year),
# the annual metrics, a rendering of the moment, and an annual image
# sequence (the 21st of each month at 12:30) with a contact sheet.  ASE from
# the direct sun at sun resolution (C_ds . S_sun through the bare pane), and
# for the clear pane the five-phase result against the three-phase one.
#
#   examples/one-window/run.sh path/to/lumx [OUTDIR]
#   environment: SHARED (../shared), SAMPLES (pixel samples, 64), RES (160x120),
#                QUICK=1 (fewer rays: for the tests)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=$1
out=${2:-one-window-out}
R=$here/../room
SHARED=${SHARED:-$here/../../../shared}
mkdir -p "$out"
cd "$out"
. "$here/../lib.sh"
SAMPLES=${SAMPLES:-64} RES=${RES:-160x120}
if [ "${QUICK:-0}" = 1 ]; then DS=256 VS=4096; else DS=1024 VS=16384; fi
DS=${DSAMPLES:-$DS} VS=${VSAMPLES:-$VS}

step "D: window -> sky, MF:4" \
    "$L" trace -q --daylight --window window --mf 4 --samples $DS -o D.lmx \
    "$R/outside.rad" "$R/window.rad"
step "DC: the rooftop sensor -> sky, MF:4 (unobstructed)" \
    "$L" sky -q --sensors "$here/roof.pts" -m 4 DC_roof.lmx
step "V: window -> 5 workplane sensors" \
    "$L" trace -q --sensors "$here/sensors.pts" --window window --samples $VS -o V.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad"
step "V: window -> the pixels of room.vf ($RES)" \
    "$L" trace -q --view "$R/room.vf" --res "$RES" --samples "$SAMPLES" --window window \
    -o Vimg.lmx "$R/room.mat" "$R/room.rad" "$R/window.rad"

# the three fenestrations
step "clear glazing (TVIS 0.7)" "$L" bsdf --glazing 0.7 T_clear.lmx
if [ -f "$SHARED/data/frads/blinds30.xml" ] && [ -f "$SHARED/data/frads/2011-SA1.xml" ]; then
    step "venetian blind (blinds30.xml)" "$L" bsdf "$SHARED/data/frads/blinds30.xml" T_blinds.lmx
    step "shading fabric (2011-SA1.xml)" "$L" bsdf "$SHARED/data/frads/2011-SA1.xml" T_fabric.lmx
else
    echo "note: $SHARED/data/frads is absent: darker panes stand in for the two shades"
    step "stand-in for the blind (a pane, TVIS 0.25)" "$L" bsdf --glazing 0.25 T_blinds.lmx
    step "stand-in for the fabric (a pane, TVIS 0.08)" "$L" bsdf --glazing 0.08 T_fabric.lmx
fi

if [ -f "$SHARED/data/frads/oak.wea" ]; then
    WEA=$SHARED/data/frads/oak.wea
else
    step "weather: a clear-sky year (Oakland's site)" "$L" weather --clear weather.wea
    WEA=weather.wea
fi
step "one sky: Dec 21 15:00, CIE clear with sun, MF:4" \
    "$L" sky -q --at "12 21 15:00" -m 4 dec21.lmx
step "a year of skies: $(basename "$WEA"), MF:4" "$L" sky -q -m 4 "$WEA" year.lmx
# ASE (LM-83) counts the direct sun alone, at sun resolution and without
# operable shades: through the clear pane as Radiance glass, whichever T
step "the year's suns: one row per lit hour, 0.533 deg discs" "$L" sky -q --suns "$WEA" suns.lmx
glass_rad 0.7 > glass.rad
step "C_ds: the direct sun at the 5 workplane sensors through the clear pane" \
    "$L" trace -q --sensors "$here/sensors.pts" --suns suns.lmx -o Cds.lmx \
    "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad"
step "the direct sun alone: C_ds.S_sun in lux (5 sensors x 8760 h), for ASE" \
    sh -c "'$L' timestep Cds.lmx suns.lmx | '$L' lux - -o direct.lmx"
# the five-phase method (clear pane): the direct sun that V.T.D.S smears over
# sky patches and Klems bins, V_d.T.D_d.S_d, replaced by C_ds.S_sun
step "V_d, D_d: direct light only (black room, black ground), MF:4" \
    sh -c "'$L' trace -q --direct --sensors '$here/sensors.pts' --window window --samples $VS \
               -o Vd.lmx '$R/room.mat' '$R/room.rad' '$R/window.rad' &&
           '$L' trace -q --direct --daylight --window window --mf 4 --samples $DS -o Dd.lmx \
               '$R/outside.rad' '$R/window.rad'"
step "S_d: the year's sun alone in the MF:4 patches" "$L" sky -q -d -m 4 "$WEA" year_sun.lmx

# columns of the 21st of each month at 12:30 (a typical year, hour 12 = step 12)
frames=$(awk 'BEGIN { split("0 31 59 90 120 151 181 212 243 273 304 334", f);
    for (m = 1; m <= 12; m++) printf "%s%d", (m > 1 ? "," : ""), (f[m] + 20) * 24 + 12 }')

step "rooftop: illuminance on Dec 21 15:00 and over the year" \
    sh -c "'$L' timestep DC_roof.lmx dec21.lmx | '$L' lux - --to ascii -o dec21_roof.txt &&
           '$L' timestep DC_roof.lmx year.lmx | '$L' lux - -o year_roof.lmx"
step "clear: five-phase annual illuminance, and the smeared direct sun it replaces" \
    sh -c "'$L' timestep V.lmx T_clear.lmx D.lmx year.lmx Vd.lmx Dd.lmx year_sun.lmx Cds.lmx suns.lmx |
               '$L' lux - -o year5_clear.lmx &&
           '$L' timestep Vd.lmx T_clear.lmx Dd.lmx year_sun.lmx | '$L' lux - -o smeared.lmx"
for F in clear blinds fabric; do
    step "$F: illuminance on Dec 21 15:00" \
        sh -c "'$L' timestep V.lmx T_$F.lmx D.lmx dec21.lmx | '$L' lux - --to ascii -o dec21_$F.txt"
    step "$F: annual illuminance (5 sensors x 8760 h) and metrics" \
        sh -c "'$L' timestep V.lmx T_$F.lmx D.lmx year.lmx | '$L' lux - -o year_$F.lmx &&
               '$L' metrics year_$F.lmx --direct direct.lmx -o metrics_$F.txt"
    step "$F: rendering of Dec 21 15:00" \
        sh -c "'$L' timestep Vimg.lmx T_$F.lmx D.lmx dec21.lmx -o moment_$F.lmx &&
               '$L' image convert moment_$F.lmx moment_$F.hdr &&
               '$L' image convert --falsecolor --label cd/m2 moment_$F.lmx moment_$F.png"
    step "$F: annual image sequence (12:30 on the 21st of each month) and contact sheet" \
        sh -c "'$L' timestep Vimg.lmx T_$F.lmx D.lmx year.lmx --cols $frames -o seq_$F.lmx &&
               '$L' image split seq_$F.lmx 'seq_${F}_%04d.hdr' &&
               '$L' image sheet --across 4 seq_$F.lmx sheet_$F.png"
done

echo
echo "Illuminance (lux) on Dec 21 15:00: rooftop, then 1..5 m from the window"
sed '1,/^[[:space:]]*$/d' dec21_roof.txt | awk 'NF { printf "rooftop %.0f\n", $1 }'
printf '%-8s' clear blinds fabric
echo
paste dec21_clear.txt dec21_blinds.txt dec21_fabric.txt | sed '1,/^[[:space:]]*$/d' |
    awk '{ printf "%-8.0f%-8.0f%-8.0f\n", $1, $2, $3 }'
"$L" mean --over cols year_roof.lmx --to ascii | sed '1,/^[[:space:]]*$/d' |
    awk 'NF { printf "rooftop, mean over the year (day and night): %.0f lux\n", $1 }'
for F in clear blinds fabric; do
    printf '%-7s %s\n' "$F:" "$(tail -1 metrics_$F.txt | sed 's/^# grid: //')"
done
# five- against three-phase: annual lux-hours per sensor, hours of direct sun
# >= 1000 lux at sun resolution (C_ds.S_sun) and smeared (V_d.T.D_d.S_d)
"$L" metrics year5_clear.lmx --direct direct.lmx -o metrics5_clear.txt
"$L" metrics year_clear.lmx --direct smeared.lmx -o metrics_smeared.txt
"$L" sum --over cols year_clear.lmx --to ascii -o sum3.txt
"$L" sum --over cols year5_clear.lmx --to ascii -o sum5.txt
echo "five-phase against three-phase (clear), 1..5 m from the window:"
paste sum3.txt sum5.txt | sed '1,/^[[:space:]]*$/d' |
    awk 'NF { printf "%s%+.1f%%", (NR > 1 ? " " : "  annual light: "), 100 * ($2 / $1 - 1) } END { print "" }'
printf '  hours of direct sun >= 1000 lux: at sun resolution %s, smeared %s\n' \
    "$(awk '!/^#/ { printf "%s%s", s, $12; s = " " }' metrics5_clear.txt)" \
    "$(awk '!/^#/ { printf "%s%s", s, $12; s = " " }' metrics_smeared.txt)"
printf '  five-phase: %s\n' "$(tail -1 metrics5_clear.txt | sed 's/^# grid: //')"
summary DC_roof.lmx D.lmx V.lmx Cds.lmx suns.lmx direct.lmx Vd.lmx Dd.lmx year_sun.lmx Vimg.lmx \
    T_clear.lmx T_blinds.lmx T_fabric.lmx dec21.lmx year.lmx year_clear.lmx year5_clear.lmx \
    year_blinds.lmx year_fabric.lmx moment_clear.png sheet_clear.png
