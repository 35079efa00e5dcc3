# The matrix algebra filters: each against a hand computation on tiny inputs.
# The inputs are Radiance ascii matrices written inline with printf.
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4\n' > a.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n10 20 30 40\n' > b.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n11 22 33 44\n' > e.txt && $LUMX add a.txt b.txt -o s.lmx && $LUMX cmp --exact s.lmx e.txt
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4\n' > a.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n-9 -18 -27 -36\n' > e.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n10 20 30 40\n' > b.txt && $LUMX sub a.txt b.txt | $LUMX cmp --exact - e.txt
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4\n' > a.txt && $LUMX add a.txt a.txt a.txt | $LUMX scale -s 0.5 - | $LUMX sub - a.txt | $LUMX sub - a.txt | $LUMX scale -s -2 - | $LUMX cmp --exact - a.txt
# mul with a 1-component second operand broadcast over RGB; div by zero gives 0 and a warning
0 | same | printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 5 6\n' > c.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n2 10\n' > w.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n2 4 6 40 50 60\n' > e.txt && $LUMX mul c.txt w.txt | $LUMX cmp --exact - e.txt
0 | 1 division by zero gave 0 | printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n6 5\n' > a.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n3 0\n' > b.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n2 0\n' > e.txt && $LUMX div a.txt b.txt -o q.lmx && $LUMX cmp --exact q.lmx e.txt
0 | same | printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 5 6\n' > c.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 20 300 4 50 600\n' > e.txt && $LUMX scale -s 1,10,100 c.txt | $LUMX cmp --exact - e.txt
1 | a.txt is 2 x 2 x 1, b.txt is 1 x 2 x 1 | printf '#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4\n' > a.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n' > b.txt && $LUMX add a.txt b.txt -o x.lmx
# lux: 179 x (0.265105820, 0.670105820, 0.064788360); the weights sum to 1; exact: the
# float64 sum rounds to the same float32 as the printed value
0 | same | printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 1 1 1 0 0\n' > c.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n179 47.453941780\n' > e.txt && $LUMX lux c.txt | $LUMX cmp --exact - e.txt
0 | units:       luminance | $LUMX gen --shape 2x3 --units radiance g.lmx && $LUMX lux g.lmx | $LUMX info -
0 | units:       illuminance | $LUMX gen --shape 2x3 --units irradiance g.lmx && $LUMX lux g.lmx | $LUMX info -
0 | same | printf '#?RADIANCE\nNROWS=1\nNCOLS=1\nNCOMP=3\nFORMAT=ascii\n\n1 2 3\n' > c.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=1\nNCOMP=2\nFORMAT=ascii\n\n6 -1\n' > e.txt && $LUMX comp -m '1 1 1; 1,-1,0' c.txt | $LUMX cmp --exact - e.txt
# RGB -> XYZ -> RGB: float32 XYZ values, their rounding amplified by the matrices (measured
# 3.6e-7 relative, 6e-8 absolute near 0)
0 | same | $LUMX gen --shape 4x5 --seed 3 g.lmx && $LUMX comp --to-comps XYZ g.lmx | $LUMX comp --to-comps RGB - | $LUMX cmp --rtol 1e-6 --atol 1e-7 - g.lmx
2 | each row needs 3 | $LUMX gen --shape 1x1 g.lmx && $LUMX comp -m '1 2' g.lmx
# reductions
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4 5 6\n' > a.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n5 7 9\n' > e.txt && $LUMX sum --over rows a.txt | $LUMX cmp --exact - e.txt
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n1 2 3 4 5 6\n' > a.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=1\nNCOMP=1\nFORMAT=ascii\n\n2 5\n' > e.txt && $LUMX mean --over cols a.txt | $LUMX cmp --exact - e.txt
0 | same | printf '#?RADIANCE\nNROWS=2\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n1 9 3 4 5 6\n' > a.txt && printf '#?RADIANCE\nNROWS=1\nNCOLS=3\nNCOMP=1\nFORMAT=ascii\n\n4 9 6\n' > e.txt && printf '#?RADIANCE\nNROWS=2\nNCOLS=1\nNCOMP=1\nFORMAT=ascii\n\n1 4\n' > f.txt && $LUMX max --over rows a.txt | $LUMX cmp --exact - e.txt && $LUMX min --over cols a.txt | $LUMX cmp --exact - f.txt
# sums over 8760 hours in float64: mean of a constant column is that constant, exactly
# (the float64 error, 1e-13, is far below half a float32 ulp)
0 | same | $LUMX gen --shape 3x8760 --range 0.1:0.1 g.lmx && $LUMX gen --shape 3x1 --range 0.1:0.1 e.lmx && $LUMX mean --over cols g.lmx | $LUMX cmp --exact - e.lmx
# slices by index, and their round trip through concat
0 | same | $LUMX gen --shape 30x40 --seed 2 g.lmx && $LUMX slice --rows 0-9 g.lmx -o a.lmx && $LUMX slice --rows 10-29 g.lmx -o b.lmx && $LUMX concat a.lmx b.lmx | $LUMX cmp --exact - g.lmx
0 | same | $LUMX gen --shape 30x40 --seed 2 g.lmx && $LUMX slice --cols 0-4,10 g.lmx -o a.lmx && $LUMX slice --cols 5-9,11-39 g.lmx -o b.lmx && $LUMX concat --cols a.lmx b.lmx -o ab.lmx && $LUMX slice --cols 0-4 ab.lmx -o q1.lmx && $LUMX slice --cols 6-10 ab.lmx -o q2.lmx && $LUMX slice --cols 5 ab.lmx -o q3.lmx && $LUMX slice --cols 11-39 ab.lmx -o q4.lmx && $LUMX concat --cols q1.lmx q2.lmx q3.lmx q4.lmx | $LUMX cmp --exact - g.lmx
# tiles narrower than the matrix (each operator cuts its tiles from a band of whole rows):
# a Radiance reader asked for 2x16 tiles, slices of 8x16 tiles, a concat wider than 1024
# columns, a transpose into 1100 columns; the values against the LMX (exact: copies only)
0 | same | $LUMX gen --shape 5x40 --seed 3 g.lmx && $LUMX convert --to ascii g.lmx g.txt && $LUMX convert --tile 2x16 g.txt t.lmx && $LUMX cmp --exact t.lmx g.lmx
0 | same | $LUMX gen --shape 30x40 --seed 2 --tile 8x16 g.lmx && $LUMX slice --rows 0-9 g.lmx -o a.lmx && $LUMX slice --rows 10-29 g.lmx -o b.lmx && $LUMX convert --to ascii a.lmx a.txt && $LUMX convert --to ascii b.lmx b.txt && $LUMX concat a.txt b.txt | $LUMX cmp --exact - g.lmx
0 | same | $LUMX gen --shape 3x600 --seed 2 a.lmx && $LUMX gen --shape 3x700 --seed 3 b.lmx && $LUMX concat --cols a.lmx b.lmx -o ab.lmx && $LUMX slice --cols 600-1299 ab.lmx --to ascii -o b2.txt && $LUMX cmp --exact b2.txt b.lmx
0 | same | $LUMX gen --shape 1100x5 --seed 2 g.lmx && $LUMX transpose g.lmx -o t.lmx && $LUMX transpose t.lmx --to ascii -o g2.txt && $LUMX cmp --exact g2.txt g.lmx
2 | --cols: expected ascending ranges | $LUMX gen --shape 30x40 --seed 2 g.lmx && $LUMX slice --cols 0-4,6-10,5,11-39 g.lmx
0 | same | $LUMX gen --shape 30x40 --seed 2 g.lmx && cat g.lmx | $LUMX slice --rows 3-5,20 --cols 7 - -o p.lmx && $LUMX slice --rows 3-5,20 --cols 7 g.lmx | $LUMX cmp --exact - p.lmx
2 | --rows: expected ascending | $LUMX gen --shape 3x4 g.lmx && $LUMX slice --rows 2-1 g.lmx
2 | outside | $LUMX gen --shape 3x4 g.lmx && $LUMX slice --cols 2-9 g.lmx
# time filters on an hourly year (stamps at half past): 8760 -> June-August 2208, 8-18 h 4015
0 | dimensions:  2 x 2208 x 3 | $LUMX gen --shape 2x8760 --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && $LUMX slice --months 6-8 g.lmx | $LUMX info -
0 | dimensions:  2 x 3650 x 3 | $LUMX gen --shape 2x8760 --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && $LUMX slice --hours 8-18 g.lmx | $LUMX info -
0 | dimensions:  2 x 48 x 3 | $LUMX gen --shape 2x8760 --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && $LUMX slice --dates 12-31..01-01 g.lmx | $LUMX info -
2 | --dates: no such date 02-30: February has 29 days | $LUMX gen --shape 2x24 g.lmx && $LUMX slice --dates 02-30 g.lmx
2 | --dates: no such date 04-31: April has 30 days | $LUMX gen --shape 2x24 g.lmx && $LUMX slice --dates 01-01..04-31 g.lmx
0 | 01-01T08:30 | $LUMX gen --shape 2x8760 --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && $LUMX slice --hours 8-9 g.lmx | $LUMX info -
0 | dimensions:  2 x 4380 x 3 | $LUMX gen --shape 2x8760 --night --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && $LUMX slice --daylight g.lmx | $LUMX info -
0 | dimensions:  2 x 4380 x 3 | $LUMX gen --shape 2x8760 --night --cols 'time n=8760 start=01-01T00:30 step=60' g.lmx && cat g.lmx | $LUMX slice --daylight - | $LUMX info -
2 | no time steps | $LUMX gen --shape 2x10 g.lmx && $LUMX slice --hours 8-18 g.lmx
# transpose: twice is the identity; from a pipe it spills; in a small --mem
0 | same | $LUMX gen --shape 300x200 --seed 5 g.lmx && $LUMX transpose g.lmx | $LUMX transpose - | $LUMX cmp --exact - g.lmx
0 | same | $LUMX gen --shape 300x200 --seed 5 --to float g.mtx && cat g.mtx | $LUMX transpose --mem 3M --tmpdir . - -o t.mtx && $LUMX transpose t.mtx | $LUMX cmp --exact - g.mtx && [ -z "$(ls lumx-spill* 2>/dev/null)" ]
0 | dimensions:  200 x 300 x 3 | $LUMX gen --shape 300x200 g.lmx && $LUMX transpose g.lmx | $LUMX info -
# products: bases must chain; the order is chosen by cost; selections are pushed down
1 | bases do not chain | $LUMX gen --shape 3x146 --cols 'sky mf=1 ground=first' a.lmx && $LUMX gen --shape 146x4 --rows 'klems basis=146' b.lmx && $LUMX matmul a.lmx b.lmx
0 | . | $LUMX gen --shape 3x146 --cols 'sky mf=1 ground=first' a.lmx && $LUMX gen --shape 146x4 --rows 'klems basis=146' b.lmx && $LUMX matmul --force-chain a.lmx b.lmx -o c.lmx
1 | 4 columns but operand 2 | $LUMX gen --shape 3x4 a.lmx && $LUMX gen --shape 5x4 b.lmx && $LUMX matmul a.lmx b.lmx -o c.lmx
0 | order (A.(B.(C.D))) | $LUMX gen --shape 1000x145 v.lmx && $LUMX gen --shape 145x145 t.lmx && $LUMX gen --shape 145x2306 d.lmx && $LUMX gen --shape 2306x876 s.lmx && $LUMX matmul -v v.lmx t.lmx d.lmx s.lmx -o out.lmx
# (a pushed-down selection: the same float32 dot products of 20 terms, exact under some
# OpenBLAS kernels, 2.3e-7 apart under others; (k + 2) 2^-24 = 1.3e-6 at worst)
0 | same | $LUMX gen --shape 100x20 --seed 1 a.lmx && $LUMX gen --shape 20x300 --seed 2 b.lmx && $LUMX matmul --rows 10-19 --cols 5-9,200 a.lmx b.lmx -o p.lmx && $LUMX matmul a.lmx b.lmx | $LUMX slice --rows 10-19 --cols 5-9,200 - | $LUMX cmp --rtol 1e-6 - p.lmx
0 | 3.6e+03 issued | $LUMX gen --shape 100x20 --seed 1 a.lmx && $LUMX gen --shape 20x300 --seed 2 b.lmx && $LUMX matmul -v --rows 10-19 --cols 5-9,200 a.lmx b.lmx -o p.lmx
# identical bytes for any --threads: tests/cli/threads.sh, for every command with threads
# timestep: V (sensors x Klems) . T . D (Klems x sky) . S (sky x time); float32 GEMMs
# against --exact: 2e-6 (measured 5.8e-7 under every OpenBLAS kernel tried)
0 | same | $LUMX gen --shape 6x145 --rows sensor --cols 'klems basis=full normal=0,1,0 up=0,0,1' v.lmx && $LUMX gen --shape 145x145 --range 0:0.01 --rows 'klems basis=full normal=0,1,0 up=0,0,1' --cols 'klems basis=full normal=0,1,0 up=0,0,1' t.lmx && $LUMX gen --shape 145x146 --rows 'klems basis=full normal=0,1,0 up=0,0,1' --cols 'sky mf=1 ground=first' d.lmx && $LUMX gen --shape 146x48 --night --units radiance --rows 'sky mf=1 ground=first' --cols 'time n=48 start=01-01T00:30 step=60' s.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx -o r.lmx && $LUMX matmul --exact v.lmx t.lmx d.lmx s.lmx | $LUMX cmp --rtol 2e-6 - r.lmx
0 | units:       irradiance | $LUMX gen --shape 6x145 --rows sensor v.lmx && $LUMX gen --shape 145x145 t.lmx && $LUMX gen --shape 145x146 d.lmx && $LUMX gen --shape 146x4 --units radiance s.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx | $LUMX info -
1 | bases do not chain | $LUMX gen --shape 6x145 --cols 'klems basis=full normal=0,1,0 up=0,0,1' v.lmx && $LUMX gen --shape 145x145 --rows 'klems basis=full normal=0,-1,0 up=0,0,1' t.lmx && $LUMX gen --shape 145x146 d.lmx && $LUMX gen --shape 146x4 s.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx
# a BSDF XML operand is its T in the window frame of its Klems neighbour (the left one,
# else the right one): the product chains (in the default frame it would not) and equals
# the one with the T that lumx bsdf makes in that frame
0 | same | K='klems basis=9 normal=-1,0,0 up=0,0,1'; $LUMX gen --shape 4x9 --cols "$K" v.lmx && $LUMX gen --shape 9x5 --seed 2 --rows "$K" d.lmx && $LUMX gen --shape 5x3 --seed 3 s.lmx && $LUMX bsdf --normal -1,0,0 $FIX/ok-nine-front.xml t.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx -o a.lmx && $LUMX timestep v.lmx $FIX/ok-nine-front.xml d.lmx s.lmx | $LUMX cmp - a.lmx && $LUMX matmul t.lmx d.lmx -o b.lmx && $LUMX matmul $FIX/ok-nine-front.xml d.lmx | $LUMX cmp - b.lmx && $LUMX matmul v.lmx t.lmx -o c.lmx && $LUMX matmul v.lmx $FIX/ok-nine-front.xml | $LUMX cmp - c.lmx
# one file per time step, named by the step, with FRAME=
0 | FRAME=13 | $LUMX gen --shape 6x145 v.lmx && $LUMX gen --shape 145x146 d.lmx && $LUMX gen --shape 146x48 --night --cols 'time n=48 start=01-01T00:30 step=60' s.lmx && $LUMX matmul v.lmx d.lmx -o dc.lmx && $LUMX timestep --daylight dc.lmx s.lmx -o step_%02d.mtx && [ $(ls step_*.mtx | wc -l) = 24 ] && [ -e step_13.mtx ] && [ ! -e step_05.mtx ] && head -c 400 step_13.mtx
# (one column and all 40 run other GEMM shapes: float32 sums of 145 terms, up to 4.7e-7
# apart under the OpenBLAS kernels tried: 2e-6)
0 | same | $LUMX gen --shape 6x145 v.lmx && $LUMX gen --shape 145x40 --seed 9 s.lmx && $LUMX timestep v.lmx s.lmx -o st_%d.txt && $LUMX timestep v.lmx s.lmx --cols 17 | $LUMX cmp --rtol 2e-6 - st_17.txt
2 | one %d-style | $LUMX gen --shape 2x2 a.lmx && $LUMX timestep a.lmx a.lmx -o 'x%s%d'

# An accumulated right operand (V.T.D first, then S tile by tile): tall tiles of a sky
# matrix under a small --mem take narrow panels (one band over whole tiles, several per
# band), all-zero tiles (night) are skipped; wide tiles take whole-row panels.  Every tile
# grid and budget gives the --exact result within float32 accumulation error: measured
# 7.5e-7 under every OpenBLAS kernel tried; 3e-6 leaves room for other BLAS summation
# orders (the chain's worst case, the sum of (k + 2) 2^-24 over 3 products, is 2.6e-5).
0 | same | K='klems basis=full normal=0,1,0 up=0,0,1'; $LUMX gen --shape 6x145 --seed 1 --cols "$K" v.lmx && $LUMX gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --seed 4 --rows "$K" d.lmx && $LUMX gen --shape 146x3000 --seed 5 --night s.lmx && $LUMX timestep --exact v.lmx t.lmx d.lmx s.lmx -o e.lmx && for tile in 146x4 146x16 20x3000 7x100; do for mem in 8M 256M; do $LUMX convert --to lmx --tile $tile s.lmx - | $LUMX timestep --mem $mem v.lmx t.lmx d.lmx - | $LUMX cmp --rtol 3e-6 - e.lmx || exit 1; done; done
0 | 250 zero blocks skipped | K='klems basis=full normal=0,1,0 up=0,0,1'; $LUMX gen --shape 6x145 --seed 1 --cols "$K" v.lmx && $LUMX gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --seed 4 --rows "$K" d.lmx && $LUMX gen --shape 146x3000 --seed 5 --night --tile 146x4 s.lmx && $LUMX timestep -v --mem 8M v.lmx t.lmx d.lmx s.lmx -o r.lmx
# -q keeps a warning about the data (1 x 3 x 3 divisions by zero), -qq hides it
0 | warning: 9 divisions by zero gave 0 | $LUMX gen --shape 1x3 g.lmx && $LUMX scale -s 0 -o z.lmx g.lmx && $LUMX div -q -o d.lmx g.lmx z.lmx
0 | silent | $LUMX gen --shape 1x3 g.lmx && $LUMX scale -s 0 -o z.lmx g.lmx && $LUMX div -qq -o d.lmx g.lmx z.lmx 2> e && [ ! -s e ] && echo silent
