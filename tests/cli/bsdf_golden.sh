#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx bsdf against the T matrices rmtxop loads from the same XML (in
# ../shared/reference/room1): within 2 float32 ulps, 2.4e-7 relative (on the
# reference machine the match is exact: 0 difference; the slack is for libm
# and FMA differences between machines, which move a float32 result by an
# ulp when they move it at all).  blinds30.xml has only "Transmission
# Back" (the reciprocity path); 2011-SA1.xml has "Transmission Front" with a
# Lambertian part above 0.01/pi that Radiance takes out and adds back.  The
# real-file quirks pass on the way: trailing commas, a newline inside an
# attribute, nPhis before and after ThetaBounds, Solar and Visible blocks.
set -u
: "${LUMX:?}"
if [ ! -f "${SHARED:-}/reference/room1/blinds30.T.mtx" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); the rmtxop agreement tests did not run" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-bsdfg.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
D=$SHARED/data
R=$SHARED/reference/room1

"$LUMX" bsdf "$D/frads/blinds30.xml" b.mtx || fail "blinds30.xml"
"$LUMX" cmp --rtol 2.4e-7 --atol 1e-30 b.mtx "$R/blinds30.T.mtx" || fail "blinds30 T"
"$LUMX" bsdf "$D/frads/2011-SA1.xml" s.lmx || fail "2011-SA1.xml"
"$LUMX" cmp --rtol 2.4e-7 --atol 1e-30 s.lmx "$R/matrices/2011-SA1.T.mtx" || fail "2011-SA1 T"
"$LUMX" info s.lmx | grep -q 'klems full (145 bins) normal=0,1,0 up=0,0,1' || fail "2011-SA1 axes"
# the other real files read, both bands
for f in "$D/pyradiance/matrices/tmtx/clear.xml" "$D/frads/2011-SA1.xml"; do
    "$LUMX" bsdf --solar "$f" x.lmx || fail "$f --solar"
    "$LUMX" bsdf --reflection outside "$f" x.lmx || fail "$f --reflection outside"
done
# clear glazing: diagonal T, normal transmittance 0.897 (WINDOW's Tvis)
"$LUMX" bsdf --list "$D/pyradiance/matrices/tmtx/clear.xml" | grep -q 'Visible  Transmission Front 145 x 145.*normal-incidence total 0.8974' ||
    fail "clear.xml summary"
[ $fails = 0 ] || { echo "$fails failures"; exit 1; }
echo "lumx bsdf agrees with rmtxop"
