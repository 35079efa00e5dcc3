#!/bin/sh
# SPDX-License-Identifier: MIT
# The promise of README.md: the same command line with any --threads writes
# the same bytes.  The history line leaves --threads out (it cannot change a
# value), so whole files are compared, headers included.  Every command that
# has worker threads is run with --threads 1, 2 and 3, each in a directory of
# its own under the same output name, on inputs large enough to be cut into
# several tiles, jobs or row blocks (so the threads really share the work).
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-threads.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room

# same NAME OUT CMD...: run CMD (relative paths: inputs are in ..) in t1, t2
# and t3 with --threads 1, 2, 3 appended, then compare the three OUT files.
same() {
    name=$1 out=$2
    shift 2
    n=$((n + 1))
    for t in 1 2 3; do
        rm -rf t$t && mkdir t$t
        (cd t$t && "$@" --threads $t) > t$t.log 2>&1 ||
            { fail "$name: --threads $t: exit $?: $(head -c 300 t$t.log)"; return; }
        [ -s t$t/$out ] || { fail "$name: --threads $t wrote no $out"; return; }
    done
    for t in 2 3; do
        cmp t1/$out t$t/$out > /dev/null ||
            fail "$name: --threads 1 and $t differ: $(cmp t1/$out t$t/$out 2>&1)"
    done
    grep -q -- '--threads' t2/$out && fail "$name: the output records --threads"
}

# inputs: a product chain with night columns, a year of weather, a scene
"$LUMX" gen --shape 700x145 --seed 1 v.lmx &&
    "$LUMX" gen --shape 145x145 --seed 4 --range 0:0.01 t.lmx &&
    "$LUMX" gen --shape 145x300 --seed 2 d.lmx &&
    "$LUMX" gen --shape 300x500 --night --seed 3 s.lmx &&
    "$LUMX" gen --shape 300x500 --night --seed 3 --to float s.mtx &&
    "$LUMX" gen --shape 2000x900 --seed 6 big.lmx &&
    "$LUMX" convert big.lmx big.mtx &&
    "$LUMX" weather -q --clear --lat 37.7 --lon -122.2 --tz -8 year.wea ||
    { echo "FAIL: making the inputs"; exit 1; }
# a schedule of two bands: band 0 shaded from 10 to 16 h, band 1 every third step
{ printf '#?RADIANCE\nNROWS=2\nNCOLS=500\nNCOMP=1\nFORMAT=ascii\n\n'
  awk 'BEGIN { for (b = 0; b < 2; b++) { for (c = 0; c < 500; c++)
      printf "%d ", b ? (c % 3 == 0) : (c % 24 >= 10 && c % 24 < 16); print "" } }'; } > sched.txt

same "matmul to LMX" p.lmx "$LUMX" matmul ../v.lmx ../t.lmx ../d.lmx ../s.lmx -o p.lmx
same "matmul to float" p.mtx "$LUMX" matmul ../v.lmx ../d.lmx ../s.lmx -o p.mtx
same "matmul, float64 switch (--exact)" p.lmx "$LUMX" matmul --exact ../v.lmx ../d.lmx ../s.lmx -o p.lmx
same "timestep V.T.D.S" r.lmx "$LUMX" timestep ../v.lmx ../t.lmx ../d.lmx ../s.mtx -o r.lmx
same "timestep, --mem 40M" r.lmx "$LUMX" timestep --mem 40M ../v.lmx ../t.lmx ../d.lmx ../s.lmx -o r.lmx
same "transpose LMX" tr.lmx "$LUMX" transpose ../big.lmx -o tr.lmx
same "transpose Radiance, spilling" tr.mtx "$LUMX" transpose --mem 8M --tmpdir . ../big.mtx -o tr.mtx
same "convert float -> LMX" c.lmx "$LUMX" convert ../big.mtx c.lmx
same "convert LMX -> float" c.mtx "$LUMX" convert ../big.lmx c.mtx
same "convert LMX -> LMX, retiled" c.lmx "$LUMX" convert --tile 37x101 ../big.lmx c.lmx
same "sky MF:2 year" sky.lmx "$LUMX" sky -q -m 2 ../year.wea sky.lmx
same "trace D" D.lmx "$LUMX" trace -q --daylight --window window --mf 1 --samples 64 \
    -o D.lmx "$R/outside.rad" "$R/window.rad"
same "trace V, sensors" V.lmx "$LUMX" trace -q --sensors "$R/grid.pts" --window window \
    --samples 256 -o V.lmx "$R/room.mat" "$R/room.rad" "$R/window.rad"
same "trace V, view" Vimg.lmx "$LUMX" trace -q --view "$R/room.vf" --res 24x18 --samples 8 \
    --window window -o Vimg.lmx "$R/room.mat" "$R/room.rad" "$R/window.rad"
printf 'void glass pane_glass 0 0 3 0.76 0.76 0.76\npane_glass polygon pane 0 0 12 0.5 0 1 0.5 0 2 3.5 0 2 3.5 0 1\n' > pane.rad
same "trace DC, sensors" DC.lmx "$LUMX" trace -q --sensors "$R/grid.pts" --window pane --sky 1 \
    --samples 256 -o DC.lmx "$R/room.mat" "$R/room.rad" ../pane.rad "$R/outside.rad"

# image and shade take the traced V of a view and a band
if [ -s t1/Vimg.lmx ]; then
    cp t1/Vimg.lmx vimg.lmx
    "$LUMX" gen --shape 145x146 --rows 'klems basis=full' --cols 'sky mf=1 ground=first' --seed 7 dimg.lmx &&
        "$LUMX" gen --shape 146x200 --night --units radiance --rows 'sky mf=1 ground=first' \
            --cols 'time n=200 start=06-21T00:30 step=60' --seed 8 simg.lmx ||
        fail "image inputs"
    "$LUMX" timestep --force-chain vimg.lmx t.lmx dimg.lmx simg.lmx -o frames.lmx 2>tl.log ||
        fail "image frames: $(head -c 300 tl.log)"
    same "image split to EXR" f_0012.exr "$LUMX" image split --cols 10-13 ../frames.lmx f_%04d.exr
    same "image sheet" sheet.png "$LUMX" image sheet --cols 10-13 ../frames.lmx sheet.png
    same "image convert to HDR" m.hdr "$LUMX" image convert --col 12 ../frames.lmx m.hdr
    mkdir jn && "$LUMX" image split --cols 10-13 frames.lmx jn/f_%02d.hdr > /dev/null 2>&1 ||
        fail "image join inputs"
    same "image join" j.lmx "$LUMX" image join j.lmx ../jn/f_10.hdr ../jn/f_11.hdr ../jn/f_12.hdr ../jn/f_13.hdr
fi
"$LUMX" gen --shape 6x145 --rows sensor --seed 9 vb.lmx &&
    "$LUMX" gen --shape 145x145 --seed 10 --range 0:0.005 tb.lmx || fail "shade inputs"
same "shade, two bands" sh.lmx "$LUMX" shade ../sched.txt ../s.lmx ../vb.lmx,../d.lmx,../t.lmx,../tb.lmx \
    ../vb.lmx,../d.lmx,../tb.lmx,../t.lmx -o sh.lmx

echo "$n commands compared across --threads 1/2/3, $fails failed"
[ $fails = 0 ]
