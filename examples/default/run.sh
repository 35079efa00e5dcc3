#!/bin/sh
# SPDX-License-Identifier: MIT
# The default job: the three-phase method on the bundled room, with nothing
# from outside.  A room with a south window (examples/room/), a clear-sky
# weather year lumx makes itself (or WEATHER=file.epw|file.wea), a clear
# glazing lumx makes itself (TVIS, 0.7).  It traces D and V, computes the
# annual illuminance at 15 workplane sensors and the annual metrics (with a
# heat map and a plan of DA), renders one moment as HDR, EXR and a
# false-colour PNG, and says where everything went and how long each step
# took.  sDA comes from V.T.D.S; ASE from the direct sun alone at sun
# resolution, C_ds.S_sun (lumx sky --suns, lumx trace --suns through the
# same pane as Radiance glass).
#
#   examples/default/run.sh path/to/lumx [OUTDIR]
#   environment: WEATHER, LAT, LON, TZ, TVIS, MOMENT ("MM DD HH:MM"), SAMPLES
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=$1
out=${2:-default-out}
R=$here/../room
mkdir -p "$out"
cd "$out"
. "$here/../lib.sh"
LAT=${LAT:-37.72} LON=${LON:--122.22} TZ=${TZ:--8} TVIS=${TVIS:-0.7}
MOMENT=${MOMENT:-12 21 15:00}
SAMPLES=${SAMPLES:-64}

if [ -n "${WEATHER:-}" ]; then
    step "weather: $WEATHER" cp "$WEATHER" weather.in
else
    step "weather: a clear-sky year at $LAT N $LON E (tz $TZ)" \
        "$L" weather --clear --lat "$LAT" --lon "$LON" --tz "$TZ" weather.in
fi
step "sky: the annual Perez sky matrix, Reinhart MF:4 (2306 patches x 8760 h)" \
    "$L" sky -q -m 4 weather.in sky.lmx
step "glazing: the Klems T of a clear pane, TVIS $TVIS (and its WINDOW6 XML)" \
    "$L" bsdf --glazing "$TVIS" --xml glazing.xml T.lmx
step "D: window -> sky (1024 rays a Klems bin, ground, 1 bounce)" \
    "$L" trace -q --daylight --window window --mf 4 -o D.lmx "$R/outside.rad" "$R/window.rad"
step "V: window -> 15 workplane sensors (12 bounces, window sampling)" \
    "$L" trace -q --sensors "$R/grid.pts" --window window -o V.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad"
step "V: window -> the pixels of room.vf, 160x120" \
    "$L" trace -q --view "$R/room.vf" --res 160x120 --samples "$SAMPLES" --window window \
    -o Vimg.lmx "$R/room.mat" "$R/room.rad" "$R/window.rad"
step "annual illuminance: V.T.D.S, then lux (15 sensors x 8760 h)" \
    sh -c "'$L' timestep V.lmx T.lmx D.lmx sky.lmx | '$L' lux - -o illuminance.lmx"
step "sun: the sun alone, one row per lit hour, 0.533 deg discs" \
    "$L" sky -q --suns weather.in suns.lmx
glass_rad "$TVIS" > glass.rad
step "C_ds: the direct sun at the 15 sensors through the glass (64 rays a disc)" \
    "$L" trace -q --sensors "$R/grid.pts" --suns suns.lmx -o Cds.lmx \
    "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad"
step "annual metrics: DA300, cDA, UDI, sDA300/50% over 08-18 h; ASE1000,250 from C_ds.S_sun; heat map, plan of DA" \
    "$L" metrics illuminance.lmx --suns Cds.lmx,suns.lmx -o metrics.txt --heatmap heatmap.png --plan plan.png
step "one moment ($MOMENT): a CIE clear sky at the site, MF:4" \
    "$L" sky -q --at "$MOMENT" -m 4 --lat "$LAT" --lon "$LON" --tz "$TZ" moment_sky.lmx
step "rendering of the moment: Vimg.T.D.s as HDR, EXR and a false-colour PNG" \
    sh -c "'$L' timestep Vimg.lmx T.lmx D.lmx moment_sky.lmx -o moment.lmx &&
           '$L' image convert moment.lmx moment.hdr &&
           '$L' image convert moment.lmx moment.exr &&
           '$L' image convert --falsecolor --label cd/m2 moment.lmx moment.png"

echo
cat metrics.txt | sed -n '1p;$p'
summary weather.in sky.lmx T.lmx glazing.xml D.lmx V.lmx Vimg.lmx illuminance.lmx suns.lmx Cds.lmx metrics.txt \
    heatmap.png plan.png moment_sky.lmx moment.lmx moment.hdr moment.exr moment.png
