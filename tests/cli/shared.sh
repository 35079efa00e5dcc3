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

# Independent parse of the values, one a line in file order: awk over ascii,
# od over float data (od prints 7 or more significant digits of a float32).
indep_vals() {
    f=$1
    fmt=$(sed -n '/^$/q; s/^FORMAT= *//p' "$f" | tr -d ' ')
    hdr=$(awk 'BEGIN{n=0} {n += length($0) + 1} /^$/{print n; exit}' "$f")
    case ${fmt:-ascii} in
    ascii) tail -c +$((hdr + 1)) "$f" | awk '{for (i = 1; i <= NF; i++) print $i}' ;;
    float) tail -c +$((hdr + 1)) "$f" | od -An -v -tf4 | awk '{for (i = 1; i <= NF; i++) print $i}' ;;
    esac
}
# What lumx reads, in the same order (its ascii output: 9 digits, exact for float32).
lumx_vals() {
    "$LUMX" convert --to ascii "$1" - | sed '1,/^$/d' | awk '{for (i = 1; i <= NF; i++) print $i}'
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
    # values, one by one against the independent parse, and their number:
    # ascii: the float32 rounding of the printed decimal (2^-24) plus lumx's 9
    # digits (5e-9), 7e-8 (measured 6.1e-8); float: od prints the shortest
    # exact digits (measured 6.2e-8), older od 7 digits (5e-7): 6e-7; an atol
    # of 1e-30 for the zeros
    ncomp=$(sed -n '/^$/q; s/^NCOMP=//p' "$f")
    indep_vals "$f" > v1
    lumx_vals "$f" > v2
    case $(sed -n '/^$/q; s/^FORMAT= *//p' "$f" | tr -d ' ') in ascii | '') tol=7e-8 ;; *) tol=6e-7 ;; esac
    paste v1 v2 | awk -v n="$((nr * nc * ${ncomp:-3}))" -v b="$b" -v tol="$tol" '
        { d = $1 - $2; if (d < 0) d = -d; a = $1 < 0 ? -$1 : $1
          if (NF != 2 || d > tol * a + 1e-30) { printf "%s: value %d: %s read as %s\n", b, NR - 1, $1, $2; bad = 1; exit } }
        END { if (!bad && NR != n) { printf "%s: %d values, expected %d\n", b, NR, n; bad = 1 } exit bad }' ||
        fail "$b: values differ from an independent parse"
    # Radiance -> LMX -> Radiance (same format): exact values, header lines kept in order
    fmt=$(sed -n '/^$/q; s/^FORMAT= *//p' "$f" | tr -d ' ')
    "$LUMX" convert "$f" x.lmx || { fail "$b: to LMX"; continue; }
    "$LUMX" convert --to "${fmt:-ascii}" x.lmx back.mtx || { fail "$b: back"; continue; }
    if [ "${fmt:-ascii}" = ascii ]; then
        # exact: both read as the same float32 values (lumx writes 9 digits)
        "$LUMX" cmp -q --exact back.mtx "$f" || fail "$b: ascii round trip"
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
cat "$SHARED/reference/room1/skies/dec21_15h_mf4.vec" | "$LUMX" cmp -q --exact - "$SHARED/reference/room1/skies/dec21_15h_mf4.vec" || fail "vector from a pipe"
# a binary matrix from a pipe without NROWS: the reference D has NROWS; strip it
sed '/^NROWS=/d' "$SHARED/reference/room1/matrices/window_mf4_nr.dmx" | "$LUMX" cmp -q --exact - "$SHARED/reference/room1/matrices/window_mf4_nr.dmx" || fail "float stream without NROWS"

[ $fails = 0 ] || { echo "$fails failures"; exit 1; }
echo "all shared files read and round-trip"
