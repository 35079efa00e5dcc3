#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx trace --direct (the five-phase method's V_d and D_d) is the matrix of
# the scene with its opaque materials black: every value bit-identical to
# --bounces 1 (V) or --bounces 0 (D) traced on the scene made black, a pane
# of straight transmission kept (the same seed, so the same rays).  The scenes
# hold what a direct-only mode must not follow: a mirror (a pure specular
# reflection, which the bounce limit alone lets through), grey walls, and a
# pane in the way that it must see through;
# against the unblackened scene the matrices differ.  Pixels: without
# mirrors, --direct equals --bounces 1 (the surface a pixel sees is its
# gathering vertex) except where the pixel sees the window itself (0).  And
# the lighter checks: --direct with --bounces is a usage error; the header
# says direct.
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-direct.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room

# materials: real, and black but for the pane: a trans of pure straight
# transmission 0.8 and no reflection (glass would reflect in the black room,
# where --direct, like trace --suns, lets no reflection through)
mats() { # GREY MIRROR-MATERIAL
    printf 'void plastic wall_mat 0 0 5 %s %s %s 0 0\n' "$1" "$1" "$1"
    printf 'void plastic floor_mat 0 0 5 %s %s %s 0 0\n' "$1" "$1" "$1"
    printf 'void plastic ceiling_mat 0 0 5 %s %s %s 0 0\n' "$1" "$1" "$1"
    printf 'void %s\n' "$2"
    printf 'void trans pane_mat 0 0 7 0.8 0.8 0.8 0 0 1 1\n'
}
# (a black metal still reflects at grazing angles, Radiance's Fresnel
# estimate: the black mirror is a black plastic)
mats 0.5 'metal mirror_mat 0 0 5 0.9 0.9 0.9 1 0' > real.mat
mats 0 'plastic mirror_mat 0 0 5 0 0 0 0 0' > black.mat
# inside: a mirror on the back wall (y = 6) and a glass pane hanging in the
# room; outside: a mirror wall and a glass screen in front of the window
printf 'mirror_mat polygon mirror 0 0 12 0.5 5.99 0.5  3.5 5.99 0.5  3.5 5.99 2.5  0.5 5.99 2.5\n' > inside.rad
printf 'pane_mat polygon hang 0 0 12 0.2 2.5 0.3  3.8 2.5 0.3  3.8 2.5 1.2  0.2 2.5 1.2\n' >> inside.rad
printf 'mirror_mat polygon wall_out 0 0 12 -5 -4 0  5 -4 0  5 -4 1.5  -5 -4 1.5\n' > outside.rad
printf 'pane_mat polygon screen 0 0 12 -5 -1 0  5 -1 0  5 -1 0.8  -5 -1 0.8\n' >> outside.rad
# the ground and sky of the example, the ground black or not
cat "$R/outside.rad" > sky_real.rad
sed 's/^5 0.2 0.2 0.2 0 0$/5 0 0 0 0 0/' "$R/outside.rad" > sky_black.rad
grep -q '^5 0 0 0 0 0$' sky_black.rad || { echo "FAIL: the black ground"; exit 1; }

T() { "$LUMX" trace -q "$@" || fail "trace $*: exit $?"; }
same() { # NAME A B: the same values, bit for bit
    n=$((n + 1))
    "$LUMX" cmp --exact "$2" "$3" > cmp.txt || fail "$1: $(cat cmp.txt)"
}
differ() { # NAME A B
    n=$((n + 1))
    "$LUMX" cmp --rtol 1e-3 "$2" "$3" > /dev/null && fail "$1: the same as with reflection"
}

# V_d at the sensors
T --sensors "$R/grid.pts" --window window --direct --samples 2048 -o vd.lmx \
    real.mat "$R/room.rad" inside.rad "$R/window.rad"
T --sensors "$R/grid.pts" --window window --bounces 1 --samples 2048 -o vb.lmx \
    black.mat "$R/room.rad" inside.rad "$R/window.rad"
T --sensors "$R/grid.pts" --window window --bounces 1 --samples 2048 -o v1.lmx \
    real.mat "$R/room.rad" inside.rad "$R/window.rad"
same "V_d = V of the black room" vd.lmx vb.lmx
differ "V_d (the mirror, the walls)" vd.lmx v1.lmx
# every sensor sees the window: its row has light
n=$((n + 1))
"$LUMX" convert vd.lmx vd.txt --to ascii &&
    awk 'f { s = 0; for (i = 1; i <= NF; i++) s += $i; rows++; if (s > 0) lit++ }
         /^$/ { f = 1 }
         END { if (rows != 15 || lit != 15) { print rows + 0, lit + 0; exit 1 } }' vd.txt ||
    fail "V_d: not 15 sensors all lit"

# D_d from the window
T --daylight --window window --direct --mf 1 --samples 512 -o dd.lmx \
    real.mat outside.rad sky_real.rad "$R/window.rad"
T --daylight --window window --bounces 0 --mf 1 --samples 512 -o db.lmx \
    black.mat outside.rad sky_black.rad "$R/window.rad"
T --daylight --window window --bounces 0 --mf 1 --samples 512 -o d0.lmx \
    real.mat outside.rad sky_real.rad "$R/window.rad"
same "D_d = D of the black outside" dd.lmx db.lmx
differ "D_d (the mirror wall)" dd.lmx d0.lmx

# pixels, no mirror in view: --direct is --bounces 1, but for the pixels of
# the window itself, which are 0 (what is seen through a window stays in
# the three-phase term; C_ds of a picture leaves it too): every pixel's row
# is the same bits, or 0 where --bounces 1 sees the window's own radiance (a
# row sum above 0.05 a component; 96 of the 1080 pixels)
T --view "$R/room.vf" --res 40x30 --samples 16 --window window --direct -o pd.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad"
T --view "$R/room.vf" --res 40x30 --samples 16 --window window --bounces 1 -o p1.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad"
n=$((n + 1))
"$LUMX" convert pd.lmx --to ascii pd.txt && "$LUMX" convert p1.lmx --to ascii p1.txt || fail "convert"
sed '1,/^[[:space:]]*$/d' pd.txt > pd.v
sed '1,/^[[:space:]]*$/d' p1.txt > p1.v
paste pd.v p1.v | awk 'NF { h = NF / 2; same = 1; zero = 1; s = 0
        for (i = 1; i <= h; i++) { if ($i != $(i + h)) same = 0; if ($i != 0) zero = 0; s += $(i + h) }
        if (same) k++; else if (zero && s / 3 > 0.05) w++; else { bad++; if (bad < 3) print "pixel " NR - 1 " differs" } }
    END { printf "pixels: %d the same, %d window pixels 0\n", k, w; exit bad || !(w > 10 && w < 200) || k + w != 1080 }' ||
    fail "pixels: --direct is not --bounces 1 with the window pixels 0"

# the header says so; with --bounces it is a usage error
n=$((n + 1))
"$LUMX" info vd.lmx | grep -q 'meta.trace.direct.*yes' || fail "the header does not say direct"
n=$((n + 1))
"$LUMX" trace -q --sensors "$R/grid.pts" --window window --direct --bounces 2 -o x.lmx \
    "$R/room.mat" "$R/room.rad" "$R/window.rad" 2> err.txt
[ $? = 2 ] && grep -q 'give no --bounces\|takes no --bounces' err.txt ||
    fail "--direct --bounces: $(cat err.txt)"
[ ! -e x.lmx ] || fail "--direct --bounces wrote x.lmx"

echo "$n checks of --direct, $fails failed"
[ $fails = 0 ]
