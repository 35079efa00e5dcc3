# Conversions, round trips, info and cmp on the shipped fixtures.
0 | dimensions:  2 x 3 x 3 | $LUMX info $FIX/ok-ascii-2x3.mtx
0 | format:      Radiance float | $LUMX info $FIX/ok-float-bigendian-norows.mtx
0 | 24 tiles (12 zero, 12 raw, 0 zstd), indexed | $LUMX info $FIX/ok-night.lmx
0 | 24 tiles (12 zero | cat $FIX/ok-night.lmx | $LUMX info -
# the ascii and the big-endian float fixture hold the same float32 values: exact
0 | same: 18 values | $LUMX cmp --exact $FIX/ok-ascii-2x3.mtx $FIX/ok-float-bigendian-norows.mtx
# Radiance -> LMX -> Radiance float keeps the data bit for bit and the header lines
0 | same | $LUMX convert $FIX/ok-ascii-2x3.mtx a.lmx && $LUMX convert a.lmx b.mtx && $LUMX cmp --rtol 0 b.mtx $FIX/ok-ascii-2x3.mtx
0 | lumx convert a.lmx b.mtx | $LUMX convert $FIX/ok-ascii-2x3.mtx a.lmx && $LUMX convert a.lmx b.mtx && head -c 300 b.mtx
0 | history: | $LUMX gen --shape 4x5 g.lmx && $LUMX convert g.lmx g.mtx && $LUMX convert g.mtx g2.lmx && $LUMX info g2.lmx
# pipes between lumx commands just work, in both directions
0 | same | $LUMX convert $FIX/ok-small.lmx - | $LUMX convert - - | $LUMX cmp --rtol 0 - $FIX/ok-small.lmx
# (ascii keeps 9 digits: float32 values come back exactly)
0 | same | $LUMX convert --to ascii $FIX/ok-small.lmx - | $LUMX cmp --exact - $FIX/ok-small.lmx
0 | same | $LUMX convert --to double $FIX/ok-small.lmx d.mtx && $LUMX cmp --rtol 0 d.mtx $FIX/ok-small.lmx
0 | same | $LUMX convert '!cat '$FIX/ok-small.lmx x.mtx && $LUMX cmp --rtol 0 x.mtx $FIX/ok-small.lmx
# re-tiling and element types
0 | 3 x 2 grid | $LUMX convert --tile 3x2 $FIX/ok-small.lmx t.lmx && $LUMX info t.lmx && $LUMX cmp --rtol 0 t.lmx $FIX/ok-small.lmx
0 | float64 | $LUMX convert --dtype float64 $FIX/ok-small.lmx t.lmx && $LUMX info t.lmx && $LUMX cmp --rtol 0 t.lmx $FIX/ok-small.lmx
# axes, units, metadata set on conversion survive LMX and Radiance round trips
0 | sky tregenza mf=1 (146 patches, ground first) | $LUMX gen --shape 146x3 s.lmx && $LUMX convert --rows 'sky mf=1 ground=first' --units radiance --meta site=oakland s.lmx s2.lmx && $LUMX convert s2.lmx s.mtx && $LUMX convert s.mtx s3.lmx && $LUMX info s3.lmx
0 | meta.site    oakland | $LUMX gen --shape 146x3 s.lmx && $LUMX convert --meta site=oakland s.lmx s.mtx && $LUMX info s.mtx
2 | describes 146 entries, the dimension is 5 | $LUMX convert --rows 'sky mf=1 ground=first' $FIX/ok-small.lmx x.lmx
# cmp reports differences and tolerances
1 | differ | $LUMX gen --shape 4x4 --seed 1 a.lmx && $LUMX gen --shape 4x4 --seed 2 b.lmx && $LUMX cmp a.lmx b.lmx
0 | same | $LUMX gen --shape 4x4 --seed 1 --range 1:2 a.lmx && $LUMX gen --shape 4x4 --seed 2 --range 1:2 b.lmx && $LUMX cmp --rtol 1 a.lmx b.lmx
1 | shapes differ | $LUMX cmp $FIX/ok-small.lmx $FIX/ok-ascii-2x3.mtx
0 | rel rms | $LUMX gen --shape 4x4 --seed 1 a.lmx && $LUMX cmp --rms 0 a.lmx a.lmx
# ... with the exit status of cmp(1) and diff(1): trouble is 2, not 1 (a
# difference), whether an input is missing, damaged, cut short or a command fails
2 | does-not-exist.lmx: open failed | $LUMX cmp $FIX/ok-small.lmx does-not-exist.lmx
2 | checksum mismatch | $LUMX cmp $FIX/bad-checksum.lmx $FIX/bad-checksum.lmx
2 | truncated | $LUMX cmp $FIX/truncated.mtx $FIX/truncated.mtx
2 | command failed | $LUMX cmp $FIX/ok-small.lmx '!exit 3'
2 | out of memory | LUMX_FAIL_ALLOC=1 $LUMX cmp $FIX/ok-small.lmx $FIX/ok-small.lmx
# non-finite values are refused with their position, or passed on request
1 | row 0 column 1 component 1 | $LUMX convert $FIX/nan.mtx x.lmx
0 | NaN | $LUMX convert --allow-nonfinite $FIX/nan.mtx x.lmx && $LUMX info --stats x.lmx
1 | row 0 column 1 component 1 | $LUMX convert $FIX/nan.mtx x.mtx
0 | same | $LUMX convert --allow-nonfinite $FIX/nan.mtx x.lmx && $LUMX cmp x.lmx $FIX/nan.mtx
# stats
0 | zeros | $LUMX info --stats $FIX/ok-night.lmx
# binary for a terminal is shown as Radiance ascii (script gives one; without
# a pseudo-terminal: SKIP), by every writer; redirected it stays binary
0 | FORMAT=ascii | need_pty && script -qec "$LUMX convert $FIX/ok-small.lmx -" /dev/null
0 | FORMAT=ascii | need_pty && script -qec "$LUMX gen --shape 2x3 -" /dev/null
0 | FORMAT=ascii | need_pty && $LUMX gen --shape 2x3 g.lmx && script -qec "$LUMX scale -s 2 -o - g.lmx" /dev/null
0 | FORMAT=ascii | need_pty && $LUMX gen --shape 2x3 g.lmx && $LUMX gen --shape 3x2 h.lmx && script -qec "$LUMX matmul -o - g.lmx h.lmx --to float" /dev/null
0 | FORMAT=float | need_pty && script -qec "$LUMX convert $FIX/ok-small.lmx - > x.mtx" /dev/null && head -c 200 x.mtx
# a spectral matrix with its own wavelength splits reads back (an emptied input line ended the header)
0 | WAVELENGTH_SPLITS= 780 600 500 380 | printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=4\nWAVELENGTH_SPLITS= 780 600 500 380\nFORMAT=ascii\n\n1 2 3 4 5 6 7 8\n' > sp.txt && $LUMX convert sp.txt sp.mtx && $LUMX cmp --exact sp.mtx sp.txt && $LUMX convert --to ascii sp.mtx -
# a picture's units (lumx.units= in its header) are what info shows of it
0 | units:       illuminance | $LUMX gen --shape 48x1 --rows 'pixel width=8 height=6' --units illuminance g.lmx && $LUMX image convert g.lmx m.hdr && $LUMX info m.hdr
# info infers what a Radiance matrix's count makes unambiguous, and says so;
# an LMX file's axes are what it records
0 | rows:        klems full (145 bins), inferred from the count (the file records no axis) | $LUMX gen --shape 145x146 k.lmx && $LUMX convert k.lmx k.mtx && $LUMX info k.mtx
0 | columns:     sky tregenza mf=1 (146 patches, ground first), inferred from the count | $LUMX gen --shape 145x146 k.lmx && $LUMX convert k.lmx k.mtx && $LUMX info k.mtx
0 | columns:     sky reinhart mf=4 (2306 patches, ground first), inferred | $LUMX gen --shape 2x2306 k.lmx && $LUMX convert --to ascii k.lmx k.txt && $LUMX info k.txt
0 | rows:        index | $LUMX gen --shape 145x2 k.lmx && $LUMX info k.lmx
0 | columns:     time 8760 hourly steps of a year, inferred from LATLONG= and the count | $LUMX gen --shape 1x8760 g.lmx && $LUMX convert g.lmx g.mtx && { head -1 g.mtx && echo 'LATLONG= 37.72 -122.22' && tail -c +12 g.mtx; } > s.mtx && $LUMX info s.mtx
0 | columns:     index | $LUMX gen --shape 1x8760 g.lmx && $LUMX convert g.lmx g.mtx && $LUMX info g.mtx
# a small --mem shrinks default tiles (a row of tiles within a quarter of it:
# 1 MiB / 4 / (8760 x 3 x 4 bytes) = 2 rows) instead of failing
0 | 2 x 1024 grid | $LUMX gen --shape 100x8760 --to float --mem 1M - | $LUMX convert --mem 1M - y.lmx && $LUMX info y.lmx
0 | 2 x 1024 grid | $LUMX gen --shape 100x8760 --mem 1M g.lmx && $LUMX convert --mem 1M g.lmx g.mtx && $LUMX info g.lmx
2 | --tile: expected ROWSxCOLS, 1..2^24 each | $LUMX gen --shape 3x3 --tile 0x5 x.lmx
