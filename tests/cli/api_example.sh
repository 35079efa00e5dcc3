#!/bin/sh
# SPDX-License-Identifier: MIT
# liblumx stands alone: examples/api/matmul.c is compiled against an
# installed tree only (make install of the library, its headers and lumx.pc
# into a temporary DESTDIR; its flags from `pkg-config lumx` with that
# DESTDIR as the sysroot), run on two Radiance matrices, and the LMX it
# writes must hold their product.  The values are small integers, so every
# product and sum is exact in float32: the comparison is exact.
set -u
: "${SRCDIR:?}" "${BUILDDIR:?}" "${LUMX:?}"
LC_ALL=C
export LC_ALL
command -v pkg-config > /dev/null || { echo "SKIP: pkg-config not installed"; exit 77; }
[ -n "${LUMX_CC:-}" ] || { echo "SKIP: no C compiler given (LUMX_CC; make check sets it)"; exit 77; }
[ -f "$BUILDDIR/.libs/liblumx.so" ] ||
    { echo "SKIP: no shared liblumx in $BUILDDIR/.libs (configured --disable-shared?)"; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-api.XXXXXX")
trap 'rm -rf "$work"' EXIT
dest=$work/inst

# the library, its headers and lumx.pc: what a package of liblumx installs
if ! make -s -C "$BUILDDIR" DESTDIR="$dest" install-libLTLIBRARIES install-lumxincludeHEADERS \
    install-pkgconfigDATA > "$work/install.log" 2>&1; then
    echo "FAIL: make install DESTDIR=$dest"
    cat "$work/install.log"
    exit 1
fi
pcdir=$(find "$dest" -name lumx.pc -path '*/pkgconfig/*' | head -n 1)
[ -n "$pcdir" ] || { echo "FAIL: lumx.pc was not installed"; exit 1; }
pcdir=${pcdir%/lumx.pc}
PKG_CONFIG_PATH=$pcdir
PKG_CONFIG_SYSROOT_DIR=$dest
export PKG_CONFIG_PATH PKG_CONFIG_SYSROOT_DIR
cflags=$(pkg-config --cflags lumx) || { echo "FAIL: pkg-config --cflags lumx"; exit 1; }
libs=$(pkg-config --libs lumx) || { echo "FAIL: pkg-config --libs lumx"; exit 1; }
# lumx.pc lives in LIBDIR/pkgconfig
libdir=${pcdir%/pkgconfig}
case " $cflags $libs " in
*" -I$dest"* | *" -L$dest"*) ;;
*) echo "FAIL: pkg-config does not point into the installed tree: $cflags $libs"; exit 1 ;;
esac
echo "cflags: $cflags"
echo "libs: $libs"

# only the installed tree: no -I of the sources, no config.h
# shellcheck disable=SC2086
if ! $LUMX_CC -std=c11 -Wall -Wextra -Werror $cflags -o "$work/matmul" \
    "$SRCDIR/examples/api/matmul.c" $libs > "$work/cc.log" 2>&1; then
    echo "FAIL: examples/api/matmul.c does not build from the installed tree"
    cat "$work/cc.log"
    exit 1
fi

# A (2 x 3) and B (3 x 2), three components, each channel its own values
cat > "$work/a.mtx" << 'EOF'
#?RADIANCE
NROWS=2
NCOLS=3
NCOMP=3
FORMAT=ascii

1 2 3	4 5 6	7 8 9
10 11 12	13 14 15	16 17 18
EOF
cat > "$work/b.mtx" << 'EOF'
#?RADIANCE
NROWS=3
NCOLS=2
NCOMP=3
FORMAT=ascii

1 0 2	0 1 1
2 1 0	1 0 3
0 3 1	2 2 0
EOF
# per channel k: C[i][j] = sum_m A[i][m][k] * B[m][j][k] (worked out apart
# from lumx: e.g. C[0][0] red = 1*1 + 4*2 + 7*0 = 9, blue = 3*2 + 6*0 + 9*1 = 15)
want='9 29 15	18 18 21
36 65 42	45 45 57'
if ! LD_LIBRARY_PATH=$libdir "$work/matmul" "$work/a.mtx" "$work/b.mtx" "$work/c.lmx" > "$work/out" 2> "$work/err"; then
    echo "FAIL: the example failed:"
    cat "$work/err"
    exit 1
fi
cat "$work/out"
# it ran on the installed library, not the build tree's
if command -v ldd > /dev/null; then
    LD_LIBRARY_PATH=$libdir ldd "$work/matmul" | grep -q "$libdir/liblumx" ||
        { echo "FAIL: the example did not load the installed liblumx:"; LD_LIBRARY_PATH=$libdir ldd "$work/matmul"; exit 1; }
fi
grep -q '^.*c.lmx: 2 x 2 x 3, order ' "$work/out" || { echo "FAIL: unexpected summary line"; exit 1; }
"$LUMX" convert --to ascii "$work/c.lmx" "$work/c.txt" || { echo "FAIL: lumx cannot read the example's LMX"; exit 1; }
# the numbers after the header, one a line as %g prints them (exact here)
nums() { awk 'body { for (i = 1; i <= NF; i++) printf "%g\n", $i } /^$/ { body = 1 }'; }
got=$(nums < "$work/c.txt")
want=$(printf '\n%s\n' "$want" | nums)
if [ "$got" != "$want" ]; then
    echo "FAIL: the example's product is wrong; got:"
    echo "$got"
    echo "wanted:"
    echo "$want"
    exit 1
fi
grep -q 'examples/api/matmul' "$work/c.txt" || { echo "FAIL: the history line is missing"; exit 1; }
echo "ok: built from the installed tree with pkg-config, and its product is right"
