# NumPy .npy in and out, CSV out (formats/fmt_npy.c, fmt_csv.c; lumx-convert(1)).
# Lines that need numpy find a python3 that imports it (tests/python/findpy.sh)
# and SKIP without one.
#
# reading: detected by content, versions 1.0 and 2.0, float32 and float64, 2 and 3 dimensions
0 | format:      NumPy .npy | $LUMX info $FIX/ok-2x3-f8.npy
0 | dimensions:  2 x 3 x 1 | $LUMX info $FIX/ok-2x3-f8.npy
0 | element:     float64 | $LUMX info $FIX/ok-2x3-f8.npy
0 | dimensions:  2 x 2 x 3 | $LUMX info $FIX/ok-2x2x3-v2.npy
# the values (multiples of 1/8: exact in every format)
0 | 1.25000000e-01 2.50000000e-01 3.75000000e-01	 5.00000000e-01 6.25000000e-01 7.50000000e-01	 | $LUMX convert --to ascii $FIX/ok-2x2x3-v2.npy -
0 |  4.0000000000000000e+00	 5.0000000000000000e+00	 6.0000000000000000e+00	 | $LUMX convert --to ascii $FIX/ok-2x3-f8.npy -
# from a pipe and from !command (no seeking), whatever the name says
0 | same: 12 values | cat $FIX/ok-2x2x3-v2.npy | $LUMX cmp --exact - $FIX/ok-2x2x3-v2.npy
0 | same: 6 values | $LUMX cmp --exact '!cat '$FIX/ok-2x3-f8.npy $FIX/ok-2x3-f8.npy
0 | same: 6 values | cp $FIX/ok-2x3-f8.npy m.mtx && $LUMX cmp --exact m.mtx $FIX/ok-2x3-f8.npy
# refused with the file, the reason and what lumx reads (nothing is left under the output name)
1 | npy-bigendian.npy: big-endian data ('>f4'): lumx reads little-endian float32 ('<f4') or float64 ('<f8') | $LUMX convert $FIX/npy-bigendian.npy x.lmx
1 | npy-fortran.npy: the array is in Fortran order (fortran_order: True): lumx reads C order | $LUMX convert $FIX/npy-fortran.npy x.lmx
1 | npy-int32.npy: dtype '<i4': lumx reads float32 ('<f4') or float64 ('<f8') arrays | $LUMX convert $FIX/npy-int32.npy x.lmx
1 | npy-1d.npy: an array of 1 dimension: lumx reads (rows, columns) or (rows, columns, components) | $LUMX convert $FIX/npy-1d.npy x.lmx
1 | npy-truncated.npy: truncated: a 2 x 3 x 1 float64 array needs 48 bytes after the 128-byte header, the file has 40 (1 whole rows) | $LUMX convert $FIX/npy-truncated.npy x.lmx
1 | stdin: truncated inside row 1 of 2 (byte 168) | cat $FIX/npy-truncated.npy | $LUMX convert - x.lmx
1 | npy-trailing.npy: 8 bytes follow the 2 x 3 x 1 array the header announces | $LUMX convert $FIX/npy-trailing.npy x.lmx
1 | stdin: data continue after the 2 x 3 x 1 array the header announces (byte 176) | cat $FIX/npy-trailing.npy | $LUMX convert - x.lmx
1 | npy-bad-header.npy: .npy header, byte 63: expected ',' or ')' in the shape | $LUMX convert $FIX/npy-bad-header.npy x.lmx
1 | npy-version-9.npy: .npy format version 9.0 (lumx reads 1.0, 2.0 and 3.0) | $LUMX convert $FIX/npy-version-9.npy x.lmx
1 | npy-header-huge.npy: .npy header of 4294967295 bytes (lumx reads at most 65000) | $LUMX info $FIX/npy-header-huge.npy
1 | stdin: truncated .npy header (100 of 128 bytes) | head -c 100 $FIX/ok-2x3-f8.npy | $LUMX convert - x.lmx
# a previous file under the output name stays as it was
1 | dtype '<i4' | echo keep > x.lmx && $LUMX convert $FIX/npy-int32.npy x.lmx
#
# writing: chosen by --to npy or by the .npy name; C order, the element type, (R, C) for one component
0 | {'descr': '<f4', 'fortran_order': False, 'shape': (4, 5), } | $LUMX gen --shape 4x5x1 g.lmx && $LUMX convert g.lmx g.npy && head -c 128 g.npy
0 | {'descr': '<f8', 'fortran_order': False, 'shape': (4, 5, 3), } | $LUMX gen --shape 4x5 g.lmx && $LUMX convert --dtype float64 --to npy g.lmx g.out && head -c 128 g.out
# the header is 128 bytes (a multiple of 64, as numpy writes it), then exactly the data
0 | 368 | $LUMX gen --shape 4x5x3 g.lmx && $LUMX convert g.lmx g.npy && wc -c < g.npy
# LMX -> npy -> LMX is exact: float32 and float64, primes and several tiles, raw, zero and zstd tiles
0 | same: 5883 values | $LUMX gen --shape 37x53x3 --tile 8x16 g.lmx && $LUMX convert g.lmx g.npy && $LUMX convert g.npy g2.lmx && $LUMX cmp --exact g.lmx g2.lmx
0 | same: 1961 values | $LUMX gen --shape 37x53x1 --dtype float64 --night --level 0 --tile 5x7 g.lmx && $LUMX convert g.lmx g.npy && $LUMX convert g.npy g2.lmx && $LUMX cmp --exact g.lmx g2.lmx
0 | same: 600000 values | $LUMX gen --shape 200x1000x3 --zero-rows 0.3 g.lmx && $LUMX convert g.lmx g.npy && $LUMX convert g.npy g2.lmx && $LUMX cmp --exact g.lmx g2.lmx
# npy -> LMX -> npy gives the same bytes
0 | . | $LUMX convert $FIX/ok-2x2x3-v2.npy a.lmx && $LUMX convert a.lmx b.npy && $LUMX convert b.npy c.lmx && $LUMX convert c.lmx d.npy && cmp b.npy d.npy
# through pipes both ways
0 | same: 5883 values | $LUMX gen --shape 37x53x3 --tile 8x16 g.lmx && $LUMX convert --to npy g.lmx - | $LUMX convert - - | $LUMX cmp --exact - g.lmx
# a stream whose row count is unknown (no NROWS= on a pipe) is spooled, then written with its count
0 | dimensions:  3 x 2 x 1 | printf '#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n5 6\n' | $LUMX convert --to npy - - | $LUMX info -
0 | {'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), } | printf '#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n5 6\n' | $LUMX convert - u.npy && head -c 128 u.npy && $LUMX cmp --exact u.npy '!printf "#?RADIANCE\nNROWS=3\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4 5 6\n"'
1 | cannot create a spill file in ./nowhere | printf '#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n' | $LUMX convert --tmpdir ./nowhere - u.npy
# a value that is not finite is refused with its position (unless --allow-nonfinite)
1 | nan.mtx: non-finite value at row 0 column 1 component 1 (use --allow-nonfinite to keep it) | $LUMX convert $FIX/nan.mtx x.npy
0 | NaN | $LUMX convert --allow-nonfinite $FIX/nan.mtx x.npy && $LUMX info --stats x.npy
# any command writes them: gen, slice
0 | dimensions:  3 x 4 x 1 | $LUMX gen --shape 3x4x1 g.npy && $LUMX info g.npy
0 | dimensions:  2 x 24 x 1 | $LUMX gen --shape 2x48x1 --cols 'time n=48 start=01-01T00:30 step=60' g.lmx && $LUMX slice --dates 01-01..01-01 g.lmx -o s.npy && $LUMX info s.npy
# binary: shown as text on a terminal (script gives one; without a pseudo-terminal: SKIP)
0 | FORMAT=ascii | need_pty && script -qec "$LUMX convert --to npy $FIX/ok-small.lmx -" /dev/null
#
# numpy reads what lumx writes (the shape and dtype the header says) with the values lumx prints
0 | numpy (37, 53, 3) float32 same | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $LUMX gen --shape 37x53x3 --tile 8x16 g.lmx && $LUMX convert g.lmx g.npy && $LUMX convert --to ascii g.lmx g.txt && $py -c 'import numpy as np; a = np.load("g.npy"); t = open("g.txt").read().split("\n\n", 1)[1]; b = np.array(t.split(), dtype=np.float64).astype(np.float32).reshape(a.shape); print("numpy", a.shape, a.dtype, "same" if np.array_equal(a, b) else "DIFFER")'
0 | numpy (6, 7) float64 same | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $LUMX gen --shape 6x7x1 --dtype float64 g.lmx && $LUMX convert g.lmx g.npy && $LUMX convert --to ascii g.lmx g.txt && $py -c 'import numpy as np; a = np.load("g.npy"); t = open("g.txt").read().split("\n\n", 1)[1]; b = np.array(t.split(), dtype=np.float64).reshape(a.shape); print("numpy", a.shape, a.dtype, "same" if np.array_equal(a, b) else "DIFFER")'
# lumx reads what numpy writes: versions 1.0, 2.0, 3.0, float32 and float64, 2 and 3 dimensions, empty
0 | same: 60 values | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $py -c 'import numpy as np; np.lib.format.write_array(open("v2.npy", "wb"), np.arange(60, dtype="<f4").reshape(3, 4, 5) / 7, version=(2, 0))' && printf '#?RADIANCE\nNROWS=3\nNCOLS=4\nNCOMP=5\nFORMAT=ascii\n\n' > v2.txt && $py -c 'import numpy as np; print(" ".join(repr(float(x)) for x in (np.arange(60, dtype="<f4") / 7)))' >> v2.txt && $LUMX cmp --exact v2.npy v2.txt
0 | same: 12 values | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $py -c 'import numpy as np; np.lib.format.write_array(open("v3.npy", "wb"), np.linspace(-1, 1, 12).reshape(4, 3), version=(3, 0))' && printf '#?RADIANCE\nNROWS=4\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n' > v3.txt && $py -c 'import numpy as np; print(" ".join(repr(float(x)) for x in np.linspace(-1, 1, 12)))' >> v3.txt && $LUMX cmp --exact --dtype float64 v3.npy v3.txt
0 | dimensions:  0 x 5 x 1 | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $py -c 'import numpy as np; np.save("e.npy", np.zeros((0, 5), "<f4"))' && $LUMX info e.npy
# numpy saves a transposed array in Fortran order: refused, with the fix
1 | t.npy: the array is in Fortran order (fortran_order: True): lumx reads C order (numpy: np.ascontiguousarray(a)) | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $py -c 'import numpy as np; np.save("t.npy", np.zeros((3, 4), "<f4").T)' && $LUMX convert t.npy t.lmx
#
# CSV: a header row naming the columns (time stamps, components), one line per row with its label
0 | row,01-01T00:30 R,01-01T00:30 G,01-01T00:30 B,01-01T01:30 R, | $LUMX gen --shape 2x3 --cols 'time n=3 start=01-01T00:30 step=60' --components rgb g.lmx && $LUMX convert g.lmx g.csv && head -1 g.csv
0 | time,0,1,2 | $LUMX gen --shape 3x3x1 --rows 'time n=3 start=06-21T12:00 step=30' g.lmx && $LUMX convert g.lmx g.csv && head -1 g.csv && sed -n 4p g.csv | cut -d, -f1 | grep -x '06-21T13:00'
0 | patch,sensor 0,sensor 1 | $LUMX gen --shape 146x2x1 --rows 'sky mf=1 ground=first' --cols sensor g.lmx && $LUMX convert g.lmx g.csv && head -1 g.csv && sed -n 2p g.csv | grep '^ground,' > /dev/null && sed -n 3p g.csv | grep '^patch 1,' > /dev/null
0 | bin,x0 y0,x1 y0,x0 y1,x1 y1 | $LUMX gen --shape 41x4x1 --rows 'klems basis=quarter' --cols 'pixel width=2 height=2' g.lmx && $LUMX convert g.lmx g.csv && head -1 g.csv && tail -1 g.csv | grep '^bin 40,' > /dev/null
0 | row,0 X,0 Y,0 Z | $LUMX gen --shape 1x1x3 --components xyz g.lmx && $LUMX convert --to csv g.lmx - | head -1
0 | row,0 c0,0 c1,0 c2,0 c3,0 c4 | $LUMX gen --shape 1x1x5 g.lmx && $LUMX convert --to csv g.lmx - | head -1
# a time selection (slice) labels the steps present
0 | row,01-02T00:30,01-02T01:30 | $LUMX gen --shape 1x48x1 --cols 'time n=48 start=01-01T00:30 step=60' g.lmx && $LUMX slice --dates 01-02..01-02 g.lmx -o s.lmx && $LUMX convert s.lmx s.csv && cut -d, -f1-3 s.csv | head -1
# numbers: the fewest digits that read back (float32 0.1 is "0.1", 100 is "100", 1e-7 is "1e-07")
0 | row,0 c0,0 c1,0 c2 | printf '#?RADIANCE\nNROWS=2\nNCOLS=1\nNCOMP=3\nFORMAT=ascii\n\n0.1 100 1e-7\n0.333333343 16777216 -2.5e+10\n' > n.txt && $LUMX convert n.txt n.csv && cat n.csv && sed -n 2p n.csv | grep -x '0,0.1,100,1e-07' > /dev/null && sed -n 3p n.csv | grep -x '1,0.33333334,16777216,-2.5e+10' > /dev/null
# CSV reads back as the same float32 and float64 values (checked with numpy where present: fewest digits too)
0 | csv same shortest | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $LUMX gen --shape 50x40x3 --range -1e5:1e5 g.lmx && $LUMX convert g.lmx g.csv && $LUMX convert g.lmx g.npy && $py -c 'import numpy as np, csv; a = np.load("g.npy").reshape(50, -1); r = list(csv.reader(open("g.csv"))); v = [row[1:] for row in r[1:]]; b = np.array(v, dtype=np.float64).astype(np.float32); ok = np.array_equal(a, b); dig = lambda s: len(s.split("e")[0].replace("-", "").replace(".", "").lstrip("0").rstrip("0" if "." not in s else "")); short = all(dig(s) == dig(np.format_float_scientific(x, unique=True, trim="-")) for s, x in zip(sum(v, []), a.ravel())); print("csv", "same" if ok else "DIFFER", "shortest" if short else "LONGER")'
0 | csv64 same | py=$(sh $SRCDIR/tests/python/findpy.sh) || skip "no python3 with numpy"; $LUMX gen --shape 20x30x1 --dtype float64 g.lmx && $LUMX convert g.lmx g.csv && $LUMX convert g.lmx g.npy && $py -c 'import numpy as np, csv; a = np.load("g.npy"); r = list(csv.reader(open("g.csv"))); b = np.array([row[1:] for row in r[1:]], dtype=np.float64); print("csv64", "same" if np.array_equal(a, b) else "DIFFER")'
# text: allowed on a terminal
0 | row,0 c0,0 c1,0 c2 | need_pty && script -qec "$LUMX convert --to csv $FIX/ok-small.lmx -" /dev/null
1 | nan.mtx: non-finite value at row 0 column 1 component 1 | $LUMX convert $FIX/nan.mtx x.csv
0 | 0,1,2,3,4,nan,6 | $LUMX convert --allow-nonfinite $FIX/nan.mtx x.csv && cat x.csv
# a stream of unknown length is written as it comes
0 | row,0,1 | printf '#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n' | $LUMX convert --to csv - - && printf '#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n' | $LUMX convert --to csv - - | tail -1 | grep -x '1,3,4' > /dev/null
# CSV is output only
1 | unknown format | printf 'row,0\n0,1\n' > t.csv && $LUMX info t.csv
