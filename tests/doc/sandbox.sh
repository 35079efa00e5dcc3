#!/bin/sh
# SPDX-License-Identifier: MIT
# The files every documented example may use (README.md, man/*.1): made in
# the current directory by lumx itself, small and quick (about 2 s).
#   sh tests/doc/sandbox.sh          (needs $LUMX and $SRCDIR)
#
#   room.rad room.mat window.rad outside.rad grid.pts room.vf
#                 the example room of examples/room (south window "window")
#   sensors.pts   5 workplane sensors, 1..5 m from the window
#   site.wea      a clear-sky weather year (lumx weather --clear, Oakland)
#   pane.xml      a WINDOW6 XML of clear glazing (Tvis 0.7); T.lmx its T
#   D.lmx         daylight matrix, window -> sky, Klems full x MF:1 (145 x 146)
#   V.lmx         view matrix, window -> sensors.pts (5 x 145)
#   Vimg.lmx      view matrix, window -> the 32 x 24 pixels of room.vf (768 x 145)
#   sky.lmx       annual sky matrix of site.wea, MF:1 (146 x 8760)
#   dec21.lmx     one sky vector, Dec 21 15:00, CIE clear, MF:1 (146 x 1)
#   ill.lmx       annual illuminance at sensors.pts, lux (5 x 8760, 1 component)
#   V.txt D.mtx sky.smx   V, D and sky as Radiance ascii, float and float
#   a.lmx b.lmx   two random 4 x 6 x 3 matrices (index axes)
set -eu
: "${LUMX:?}" "${SRCDIR:?}"
for f in room.rad room.mat window.rad outside.rad grid.pts room.vf; do
    cp "$SRCDIR/examples/room/$f" .
done
cp "$SRCDIR/examples/one-window/sensors.pts" .
chmod u+w ./*
"$LUMX" weather --clear site.wea
"$LUMX" bsdf --glazing 0.7 --xml pane.xml T.lmx
"$LUMX" trace -q --daylight --window window --samples 64 -o D.lmx outside.rad window.rad
"$LUMX" trace -q --sensors sensors.pts --window window --samples 256 -o V.lmx \
    room.mat room.rad window.rad
"$LUMX" trace -q --view room.vf --res 32x24 --samples 4 --window window -o Vimg.lmx \
    room.mat room.rad window.rad
"$LUMX" sky -q -m 1 site.wea sky.lmx
"$LUMX" sky -q --at "12 21 15:00" -m 1 dec21.lmx
"$LUMX" timestep V.lmx T.lmx D.lmx sky.lmx | "$LUMX" lux - -o ill.lmx
"$LUMX" convert V.lmx V.txt
"$LUMX" convert D.lmx D.mtx
"$LUMX" convert sky.lmx sky.smx
"$LUMX" gen --shape 4x6 --seed 1 a.lmx
"$LUMX" gen --shape 4x6 --seed 2 b.lmx
