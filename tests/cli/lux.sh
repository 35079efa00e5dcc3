#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx lux turns each primary into lux with its own weight: 179 lm/W x
# (0.265105820 R + 0.670105820 G + 0.064788360 B), Radiance's.  Grey or red
# inputs alone cannot tell the green and blue weights apart (daylight is
# nearly grey), so each primary goes through alone, as radiance (cd/m2) and
# as irradiance (lux), from ascii, float and LMX.
set -u
: "${LUMX:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-lux.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# one row: pure red, pure green, pure blue, grey, and 2 x green + 3 x blue
printf '#?RADIANCE\nNROWS=1\nNCOLS=5\nNCOMP=3\nFORMAT=ascii\n\n1 0 0 0 1 0 0 0 1 1 1 1 0 2 3\n' > rgb.txt
# 179 x each weight (exact decimal products), 179, and 179 (2 G + 3 B)
printf '#?RADIANCE\nNROWS=1\nNCOLS=5\nNCOMP=1\nFORMAT=ascii\n\n47.45394178 119.94894178 11.59711644 179 274.68923288\n' > want.txt
"$LUMX" convert --to float rgb.txt rgb.mtx || fail "convert to float"
"$LUMX" convert rgb.txt rgb.lmx || fail "convert to LMX"
for f in rgb.txt rgb.mtx rgb.lmx; do
    # float32 output: 1e-7 relative is a float's rounding (6e-8) with room
    "$LUMX" lux "$f" | "$LUMX" cmp -q --rtol 1e-7 --atol 0 - want.txt || fail "lux of $f"
done
for u in radiance irradiance; do
    "$LUMX" gen --shape 1x5 --range 0:0 --units $u z.lmx &&
        "$LUMX" add z.lmx rgb.lmx -o u.lmx || { fail "$u input"; continue; }
    "$LUMX" lux u.lmx | "$LUMX" cmp -q --rtol 1e-7 --atol 0 - want.txt || fail "lux of $u"
done
[ $fails = 0 ] || { echo "$fails failures"; exit 1; }
echo "lux: every primary has its weight"
