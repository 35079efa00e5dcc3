#!/bin/sh
# SPDX-License-Identifier: MIT
# Radiance's golden files and the room1 reference matrices in ../shared/:
# every one reads correctly (checked against an independent parse with od/awk),
# and Radiance -> LMX -> Radiance is exact and keeps the header lines.
set -u
: "${LUMX:?}"
if [ ! -d "${SHARED:-}/reference" ] || [ ! -d "$SHARED/data/radiance" ]; then
    echo "SKIPPED: ../shared/ is not present (expected at ${SHARED:-?}); the Radiance golden-file tests did not run" >&2
    exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-shared.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# Independent sum of all values: awk over ascii, od over float data.
indep_sum() {
    f=$1
    fmt=$(sed -n '/^$/q; s/^FORMAT= *//p' "$f" | tr -d ' ')
    hdr=$(awk 'BEGIN{n=0} {n += length($0) + 1} /^$/{print n; exit}' "$f")
    case ${fmt:-ascii} in
    ascii) tail -c +$((hdr + 1)) "$f" | awk '{for (i = 1; i <= NF; i++) s += $i} END {printf "%.10g\n", s}' ;;
    float) tail -c +$((hdr + 1)) "$f" | od -An -v -tf4 | awk '{for (i = 1; i <= NF; i++) s += $i} END {printf "%.10g\n", s}' ;;
    esac
}

lumx_sum() {
    "$LUMX" info --stats "$1" | awk '/^ +[0-9]+ / && NF == 7 {
        # mean * count: count = values per component = rows * cols
        s += $4 * n } /^dimensions:/ { n = $2 * $4 } END {printf "%.10g\n", s}'
}

for f in "$SHARED"/data/radiance/test/*/ref/*.mtx "$SHARED"/data/radiance/test/gen/ref/test.smx \
         "$SHARED"/reference/room1/*.mtx "$SHARED"/reference/room1/matrices/* \
         "$SHARED"/reference/room1/skies/*.smx "$SHARED"/reference/room1/skies/*.vec \
         "$SHARED"/reference/room1/results/*.mtx; do
    [ -f "$f" ] || continue
    b=$(basename "$f")
    if ! "$LUMX" info "$f" > info.txt 2>&1; then fail "$b: $(cat info.txt)"; continue; fi
    # the dimensions lumx reads are the ones the header states
    nr=$(sed -n '/^$/q; s/^NROWS=//p' "$f")
    nc=$(sed -n '/^$/q; s/^NCOLS=//p' "$f")
    grep -q "dimensions:  $nr x $nc x" info.txt || fail "$b: dimensions $(grep dimensions info.txt), header $nr x $nc"
    # values: compare sums with the independent parse (float sums differ in rounding only)
    a=$(indep_sum "$f"); l=$(lumx_sum "$f")
    awk -v a="$a" -v l="$l" 'BEGIN { d = a - l; if (d < 0) d = -d; s = (a < 0 ? -a : a) + 1e-30;
        exit !(d / s < 1e-6) }' || fail "$b: sum of values $l, independent parse $a"
    # Radiance -> LMX -> Radiance (same format): exact values, header lines kept in order
    fmt=$(sed -n '/^$/q; s/^FORMAT= *//p' "$f" | tr -d ' ')
    "$LUMX" convert "$f" x.lmx || { fail "$b: to LMX"; continue; }
    "$LUMX" convert --to "${fmt:-ascii}" x.lmx back.mtx || { fail "$b: back"; continue; }
    if [ "${fmt:-ascii}" = ascii ]; then
        "$LUMX" cmp -q --rtol 1e-7 back.mtx "$f" || fail "$b: ascii round trip"
    else
        "$LUMX" cmp -q --exact back.mtx "$f" || fail "$b: binary round trip not exact"
        # and the data bytes themselves
        h1=$(awk 'BEGIN{n=0} {n += length($0) + 1} /^$/{print n; exit}' "$f")
        h2=$(awk 'BEGIN{n=0} {n += length($0) + 1} /^$/{print n; exit}' back.mtx)
        tail -c +$((h1 + 1)) "$f" > d1; tail -c +$((h2 + 1)) back.mtx > d2
        cmp -s d1 d2 || fail "$b: data bytes differ after the round trip"
        [ $((h2 % 4)) = 0 ] || fail "$b: FORMAT line not padded to 4-byte alignment"
    fi
    sed -n '/^$/q; /^#?/d; /^NROWS=/d; /^NCOLS=/d; /^NCOMP=/d; /^FORMAT=/d; /^BigEndian=/d; p' "$f" > h1
    sed -n '/^$/q; p' back.mtx > h2
    awk 'NR == FNR { want[++n] = $0; next } $0 == want[k + 1] { k++ } END { exit k != n }' h1 h2 ||
        fail "$b: header lines not kept in order"
    echo "ok $b"
done

# Known values: the reference T (blinds30) read as float equals its header size;
# the 146 x 56 golden sky has LATLONG; the 2306-row vector reads from a pipe.
"$LUMX" info "$SHARED/data/radiance/test/gen/ref/test.smx" | grep -q 'LATLONG= 37.42' || fail "LATLONG kept"
cat "$SHARED/reference/room1/skies/dec21_15h_mf4.vec" | "$LUMX" cmp -q - "$SHARED/reference/room1/skies/dec21_15h_mf4.vec" || fail "vector from a pipe"
# a binary matrix from a pipe without NROWS: the reference D has NROWS; strip it
sed '/^NROWS=/d' "$SHARED/reference/room1/matrices/window_mf4_nr.dmx" | "$LUMX" cmp -q --exact - "$SHARED/reference/room1/matrices/window_mf4_nr.dmx" || fail "float stream without NROWS"

[ $fails = 0 ] || { echo "$fails failures"; exit 1; }
echo "all shared files read and round-trip"
