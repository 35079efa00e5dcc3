#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx sky against Radiance's own outputs in ../shared/:
#  * gendaymtx's golden test.smx (ascii, printed %.3g): every value of ours,
#    printed %.3g, must be the same string;
#  * the Oakland year (gendaymtx -m 1 -of of epw2wea's WEA, float): within 2
#    float ulps (2.4e-7 relative), the slack being for libm differences
#    between machines (on the reference machine the match is exact); the EPW
#    read directly, with the WEA's dew point (11 C), gives the same matrix;
#  * gendaymtx -m 4 of test.wea (ascii %.3g): same strings;
#  * genskyvec -m 4 -c 1 1 1 of gensky 12 21 15 (printed %.9g): 2e-8 relative
#    (half a unit of the 9th digit is 5e-9 relative at most; rtrace's float
#    samples and the rounding of the sun angles add a few 1e-9).
set -u
: "${LUMX:?}"
if [ ! -d "${SHARED:-}/reference/room1/skies" ] || [ ! -f "$SHARED/data/radiance/test/gen/test.wea" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); the gendaymtx/genskyvec agreement tests did not run" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-skyg.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
G=$SHARED/data/radiance/test/gen
R=$SHARED/reference/room1/skies

# Our values printed %.3g against the reference's tokens (data after the header).
same_3g() {
    "$LUMX" convert --to ascii "$1" ours.txt || return 1
    sed '1,/^$/d' ours.txt | tr -s ' \t\n' '\n\n\n' | sed '/^$/d' > a.txt
    sed '1,/^$/d' "$2" | tr -s ' \t\n' '\n\n\n' | sed '/^$/d' > b.txt
    [ "$(wc -l < a.txt)" = "$(wc -l < b.txt)" ] || { echo "value counts differ"; return 1; }
    paste a.txt b.txt | awk '{ s = sprintf("%.3g", $1); if (s + 0 != $2 + 0) { n++; if (n < 5) print "  " NR ": " $1 " -> " s " vs " $2 } }
        END { print NR " values, " n + 0 " differ"; exit n > 0 }'
}

"$LUMX" sky -r 90 -m 1 -g .3,.2,.1 -c .9,.9,1.2 "$G/test.wea" t.smx || fail "test.wea"
same_3g t.smx "$G/ref/test.smx" || fail "test.smx: values do not print as gendaymtx's"

"$LUMX" sky -m 4 "$G/test.wea" t4.smx || fail "test.wea -m 4"
same_3g t4.smx "$R/test_wea_mf4.smx" || fail "test_wea_mf4.smx: values do not print as gendaymtx's"

"$LUMX" sky -q -m 1 "$SHARED/data/frads/oak.wea" oak.smx || fail "oak.wea"
"$LUMX" cmp --rtol 2.4e-7 --atol 1e-30 oak.smx "$R/oak8760_mf1_f.smx" || fail "oak8760 from the WEA"
"$LUMX" sky -q --dew-point 11 "$SHARED/data/frads/USA_CA_Oakland.Intl.AP.724930_TMY3.epw" oake.lmx || fail "EPW"
"$LUMX" cmp --rtol 2.4e-7 --atol 1e-30 oake.lmx "$R/oak8760_mf1_f.smx" || fail "oak8760 from the EPW"
# by default the EPW's own dew point is used: not gendaymtx's sky then
# (README: up to 28 % in single values at MF:1)
"$LUMX" sky -qq "$SHARED/data/frads/USA_CA_Oakland.Intl.AP.724930_TMY3.epw" oakd.lmx || fail "EPW default"
"$LUMX" cmp --rtol 2.4e-7 --atol 1e-30 oakd.lmx "$R/oak8760_mf1_f.smx" > cmp.txt
[ $? = 1 ] || fail "the EPW's dew point is not used by default"
grep -q 'max rel 0.28' cmp.txt || fail "EPW default: not the difference README states: $(cat cmp.txt)"
"$LUMX" info oake.lmx | grep -q 'time 8760 of 8760 steps from 01-01T00:30 every 60 min (tz -8 h, lat 37.72, lon -122.22)' ||
    fail "EPW time axis"

"$LUMX" sky --at "12 21 15:00" -c 1,1,1 v.vec || fail "sky vector"
"$LUMX" cmp --dtype float64 --rtol 2e-8 --atol 1e-30 v.vec "$R/dec21_15h_mf4.vec" || fail "dec21_15h_mf4.vec"

# Radiance's test-dctimestep: gensky 3 21 10:15PST +s -g .3 -g 2.5 -a 36 -o 124 |
# genskyvec -m 1 -c .92 1.03 1.2 | dctimestep '!rmtxop -ff -t test.mtx'.  The 2019
# reference came from an older genskyvec/rtrace: Radiance's current tools differ
# from it by 3.6e-4 relative RMS (formats/radiance.md §9.2); so do we
# (measured 3.63e-4 RMS, 3.67e-4 at worst: fixed inputs, no noise).
U=$SHARED/data/radiance/test/util/ref
"$LUMX" sky --at "3 21 10:15" --lat 36 --lon -124 --tz -8 -g 2.5 -m 1 -c .92,1.03,1.2 dv.vec &&
    "$LUMX" transpose "$U/test.mtx" > tt.lmx && "$LUMX" matmul tt.lmx dv.vec > prod.lmx ||
    fail "dctimestep product"
"$LUMX" cmp --rms 5e-4 --rtol 1e-3 --atol 1e-30 prod.lmx "$U/dctimestep.mtx" || fail "dctimestep.mtx"
# end to end, room1: I = V T D s with our T (from the XML) and our sky
# vector against dctimestep's: its 7 printed digits (5e-7 relative at most)
# and float products summed in another order (measured 2.6e-7 relative; the
# zero row is 0 on both sides)
M=$SHARED/reference/room1/matrices
"$LUMX" bsdf "$SHARED/data/frads/blinds30.xml" T.lmx && "$LUMX" sky --at "12 21 15:00" -c 1,1,1 sv.lmx &&
    "$LUMX" matmul "$M/photocells.vmx" T.lmx "$M/window_mf4_nr.dmx" sv.lmx > i.lmx || fail "room1 product"
"$LUMX" cmp --rtol 2e-6 i.lmx "$SHARED/reference/room1/results/dec21_15h.dat" || fail "dec21_15h.dat"
# the 56 steps of test.wea: dctimestep read gendaymtx's %.3g ascii sky (up to
# 0.5% per value), ours is exact; in the product that averages to 3e-4 RMS
# (measured 3.1e-4 RMS, 9.5e-4 at worst: a fixed difference, no noise)
"$LUMX" sky -m 4 "$G/test.wea" s56.lmx &&
    "$LUMX" matmul "$M/photocells.vmx" T.lmx "$M/window_mf4_nr.dmx" s56.lmx > i56.lmx || fail "56-step product"
"$LUMX" cmp --rms 1e-3 --rtol 2e-3 --atol 1e-6 i56.lmx "$SHARED/reference/room1/results/test_wea_56.dat" ||
    fail "test_wea_56.dat"

[ $fails = 0 ] || { echo "$fails failures"; exit 1; }
echo "lumx sky agrees with gendaymtx and genskyvec"
