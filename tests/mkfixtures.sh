#!/bin/sh
# SPDX-License-Identifier: MIT
# Regenerate the small files in fixtures/ (they are committed; run this only
# when the formats change).  Usage: tests/mkfixtures.sh path/to/lumx
set -eu
L=$(cd "$(dirname "${1:?path to lumx}")" && pwd)/$(basename "$1")
cd "$(dirname "$0")/../fixtures"
printf '#?RADIANCE\nNROWS=2\nNCOLS=3\nNCOMP=3\nFORMAT=ascii\n\n' > ok-ascii-2x3.mtx
printf '%s\n' '1 2 3	4 5 6	7 8 9' '10 11 12	13 14 15	16 17 18' >> ok-ascii-2x3.mtx
# the same values as big-endian floats without NROWS
{ printf '#?RADIANCE\nNCOLS=3\nNCOMP=3\nBigEndian=1\nFORMAT=float\n\n'
  perl -e 'print pack("f>*", 1 .. 18)'; } > ok-float-bigendian-norows.mtx
"$L" gen --no-history --shape 5x7x3 --seed 4 --tile 2x3 ok-small.lmx
"$L" gen --no-history --shape 5x48x3 --seed 4 --tile 2x6 --night ok-night.lmx
# bad LMX files
cp ok-small.lmx bad-magic.lmx
printf 'X' | dd of=bad-magic.lmx bs=1 seek=1 conv=notrunc 2>/dev/null
size=$(wc -c < ok-small.lmx)
head -c $((size - 20)) ok-small.lmx > truncated-no-end.lmx
cp ok-small.lmx bad-checksum.lmx
# flip one byte inside the first tile's payload (the header is 64 + M bytes)
M=$(od -An -tu4 -j48 -N4 ok-small.lmx | tr -d ' ')
printf '\377' | dd of=bad-checksum.lmx bs=1 seek=$((64 + M + 45)) conv=notrunc 2>/dev/null
cp ok-small.lmx tile-claims-1tb.lmx
printf '\000\000\000\000\000\001\000\000' |
    dd of=tile-claims-1tb.lmx bs=1 seek=$((64 + M + 24)) conv=notrunc 2>/dev/null
# bad Radiance files
printf '#?RADIANCE\nNROWS=2\nNCOLS=3\nNCOMP=1\nFORMAT=float\n\n0123456789' > truncated.mtx
printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 nan 6\n' > nan.mtx
printf '#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n' > no-blank-line.mtx
printf '#?RADIANCE\nNROWS=1\nNCOMP=1\nFORMAT=float\n\n1234' > ncols-missing.mtx
printf '#?RADIANCE\nNROWS=1099511627777\nNCOLS=1099511627777\nFORMAT=float\n\n' > dims-overflow.mtx
printf 'this is not a matrix\n' > not-a-matrix.txt
# NumPy .npy files, header as numpy writes it ({...} padded with blanks to a
# multiple of 64 bytes, then '\n'); npyhdr VERSION DICT
npyhdr() {
    perl -e '($v, $d) = @ARGV; $f = $v == 1 ? 10 : 12; $n = length($d) + 1 + $f;
        $n = int(($n + 63) / 64) * 64; $h = $d . (" " x ($n - $f - length($d) - 1)) . "\n";
        print "\x93NUMPY", chr($v), "\0", ($v == 1 ? pack("v", length $h) : pack("V", length $h)), $h' "$@"
}
{ npyhdr 1 "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"
  perl -e 'print pack("d<*", 1 .. 6)'; } > ok-2x3-f8.npy
{ npyhdr 2 "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 3), }"
  perl -e 'print pack("f<*", map { $_ / 8 } 1 .. 12)'; } > ok-2x2x3-v2.npy
{ npyhdr 1 "{'descr': '>f4', 'fortran_order': False, 'shape': (2, 3), }"
  perl -e 'print pack("f>*", 1 .. 6)'; } > npy-bigendian.npy
{ npyhdr 1 "{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }"
  perl -e 'print pack("f<*", 1 .. 6)'; } > npy-fortran.npy
{ npyhdr 1 "{'descr': '<i4', 'fortran_order': False, 'shape': (2, 3), }"
  perl -e 'print pack("l<*", 1 .. 6)'; } > npy-int32.npy
{ npyhdr 1 "{'descr': '<f4', 'fortran_order': False, 'shape': (6,), }"
  perl -e 'print pack("f<*", 1 .. 6)'; } > npy-1d.npy
{ npyhdr 1 "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"
  perl -e 'print pack("d<*", 1 .. 5)'; } > npy-truncated.npy
{ npyhdr 1 "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"
  perl -e 'print pack("d<*", 1 .. 7)'; } > npy-trailing.npy
{ npyhdr 1 "{'descr': '<f4', 'fortran_order': False, 'shape': (2 3), }"
  perl -e 'print pack("f<*", 1 .. 6)'; } > npy-bad-header.npy
printf '\223NUMPY\011\000\106\000' > npy-version-9.npy
printf '\223NUMPY\002\000\377\377\377\377{' > npy-header-huge.npy
