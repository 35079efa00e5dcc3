# lumx view and lumx image: rays, pictures <-> matrices, previews, bad input.
# view numbers in their shortest exact form (%.15g lost the last digit of 1/3)
0 | VIEW= -vtv -vp 0.3333333333333333 0.2 0.3 -vd 0 1 0 -vu 0 0 1 -vh 45 | $LUMX view show -vp 0.3333333333333333 0.2 0.3
# view rays: Radiance's pixel order and aspect rule; -d prints the size as vwrays -d
0 | -x 20 -y 15 | $LUMX view rays -vts -vh 160 -vv 130 -vd .358 -.8851 1.152 -vu 0 -1 0 -x 20 -y 20 -d
0 | -x 512 -y 256 | $LUMX view rays -vtl -vh 4 -vv 2 -d
0 | pixel 8x4 view -vtv | $LUMX view rays -vh 60 -vv 30 -x 8 -y 8 r.lmx && $LUMX info r.lmx
0 | 32 x 2 x 3 | $LUMX view rays -vh 60 -vv 30 -x 8 -y 8 r.lmx && $LUMX info r.lmx
# headerless float records, 6 per pixel: 8*4*24 bytes
0 | 768 | $LUMX view rays -vh 60 -vv 30 -x 8 -y 8 -ff r.flt && wc -c < r.flt
0 | 0.00000e+00 0.00000e+00 0.00000e+00 0.00000e+00 0.00000e+00 0.00000e+00 | $LUMX view rays -vta -vh 360 -vv 360 -x 4 -y 4 -fa - | head -1
0 | VIEW= -vth | $LUMX view show -vth -vh 180 -vv 180
# a view file, and options after it override it
0 | -vh 40 | printf 'rvu -vtv -vp 1 2 3 -vd 0 1 0 -vh 70 -vv 70\n' > v.vf && $LUMX view show v.vf -vh 40
# impossible views: exit 1, named, nothing written
1 | illegal horizontal view size | $LUMX view rays -vtv -vh 180 -x 4 -y 4 x.lmx
1 | illegal horizontal view size -vh 200 for -vth | $LUMX view rays -vth -vh 200 -x 4 -y 4 x.lmx
1 | view up | $LUMX view rays -vd 0 0 1 -vu 0 0 1 x.lmx
1 | no view in file | printf 'nothing here\n' > e.vf && $LUMX view rays -vf e.vf x.lmx
2 | unknown view type | $LUMX view rays -vtq x.lmx
2 | expected 3 numbers | $LUMX view rays -vp 1 2 x.lmx
# matrix -> pictures -> matrix, bit for bit through EXR float
0 | same | $LUMX gen --shape 60x4 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --float g.lmx 'f_%02d.exr' && $LUMX image join j.lmx 'f_%02d.exr' && $LUMX cmp --rtol 0 g.lmx j.lmx
0 | 4 files written | $LUMX gen --shape 60x4 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split g.lmx 'f_%02d.hdr'
# RGBE keeps 8 bits of mantissa: within 1/128 (relative to each pixel's largest component, here values in [0.5,1))
0 | same | $LUMX gen --shape 60x4 --range 0.5:1 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split g.lmx 'f_%02d.hdr' && $LUMX image join j.lmx f_00.hdr f_01.hdr f_02.hdr f_03.hdr && $LUMX cmp --rtol 0.008 g.lmx j.lmx
0 | pixel 10x6 | $LUMX gen --shape 60x3 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split g.lmx 'f_%02d.hdr' && $LUMX image join j.lmx 'f_%02d.hdr' && $LUMX info j.lmx
# selections, multipart, sheets, previews
0 | 2 files written | $LUMX gen --shape 60x9 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --cols 3,7 g.lmx 'f_%d.exr' && test -e f_3.exr && test -e f_7.exr && test ! -e f_0.exr
0 | 1 file written | $LUMX gen --shape 60x5 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --multipart --float g.lmx all.exr
0 | same | $LUMX gen --shape 60x5 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --multipart --float g.lmx all.exr && $LUMX image convert --float --part 3 all.exr p.exr && $LUMX image convert --col 3 --float g.lmx q.exr && $LUMX image join a.lmx p.exr && $LUMX image join b.lmx q.exr && $LUMX cmp --rtol 0 a.lmx b.lmx
0 | PNG | $LUMX gen --shape 60x5 --rows 'pixel width=10 height=6' g.lmx && $LUMX image sheet g.lmx s.png && head -c 4 s.png
0 | PNG | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' --units illuminance g.lmx && $LUMX image convert --falsecolor --decades 2 g.lmx fc.png && head -c 4 fc.png
0 | same | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --size 6x10 --float g.lmx 'x_%d.exr' && $LUMX image join j.lmx x_0.exr && $LUMX convert --rows 'pixel width=10 height=6' j.lmx k.lmx && $LUMX cmp --rtol 0 g.lmx k.lmx
# bad input: a pattern matching nothing, sizes that differ, truncated pictures, DWA on OpenEXR 3.1
1 | matches no file | $LUMX image join x.lmx 'none_%03d.hdr'
1 | is 11 x 6, but | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' a.lmx && $LUMX gen --shape 66x1 --rows 'pixel width=11 height=6' b.lmx && $LUMX image split a.lmx 'a_%d.hdr' && $LUMX image split b.lmx 'b_%d.hdr' && $LUMX image join x.lmx a_0.hdr b_0.hdr
1 | truncated | $LUMX gen --shape 600x1 --rows 'pixel width=30 height=20' a.lmx && $LUMX image split a.lmx 'a_%d.hdr' && head -c 1500 a_0.hdr > t.hdr && $LUMX image join x.lmx t.hdr
1 | t.exr | $LUMX gen --shape 600x1 --rows 'pixel width=30 height=20' a.lmx && $LUMX image split a.lmx 'a_%d.exr' && head -c 500 a_0.exr > t.exr && $LUMX image convert t.exr x.hdr
1 | the rows are not pixels | $LUMX gen --shape 60x2 g.lmx && $LUMX image split g.lmx 'f_%d.hdr'
1 | 60 rows are not a 7 x 7 picture | $LUMX gen --shape 60x2 g.lmx && $LUMX image split --size 7x7 g.lmx 'f_%d.hdr'
2 | only one %d | $LUMX gen --shape 60x2 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split g.lmx 'f_%s.hdr'
2 | expected a subcommand | $LUMX image frobnicate a b

# timestep with an image V writes one picture per step: the same pixels as the product's
# column through lumx image convert (HDR: the same RGBE encoding; EXR: the same halves)
0 | same | K='klems basis=full normal=0,1,0 up=0,0,1'; $LUMX gen --shape 48x145 --seed 1 --rows "pixel width=8 height=6" --cols "$K" v.lmx && $LUMX gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --seed 3 --rows "$K" d.lmx && $LUMX gen --shape 146x30 --seed 4 --night s.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx --cols 10-12 -o 'f_%02d.hdr' && test -f f_10.hdr && test -f f_12.hdr && ! test -f f_13.hdr && $LUMX timestep v.lmx t.lmx d.lmx s.lmx -o all.lmx && $LUMX image convert --col 12 all.lmx c12.hdr && $LUMX cmp --rtol 0 f_12.hdr c12.hdr > /dev/null && $LUMX timestep v.lmx t.lmx d.lmx s.lmx --cols 12 -o 'e_%02d.exr' && $LUMX image convert --col 12 all.lmx c12.exr && $LUMX image join e.lmx e_12.exr && $LUMX image join c.lmx c12.exr && $LUMX cmp --rtol 0 e.lmx c.lmx
2 | pictures need an image view matrix | K='klems basis=full normal=0,1,0 up=0,0,1'; $LUMX gen --shape 5x145 --seed 1 --cols "$K" v.lmx && $LUMX gen --shape 145x145 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --rows "$K" d.lmx && $LUMX gen --shape 146x3 s.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx -o 'f_%02d.exr'

# drawn previews (cairo): a picture shown small is zoomed by a whole factor so that the legend
# beside it reads (160x107 x3, the tour's 32x21 x12: at least 240 pixels high), the legend
# widens the canvas (a bar and its labels: 60 pixels at least); without a legend the PNG is
# the picture, pixel for pixel
0 | zoomed | $LUMX gen --shape 17120x1 --rows 'pixel width=160 height=107' --units illuminance g.lmx && $LUMX image convert --falsecolor g.lmx fc.png && od -An -tu1 -j16 -N8 fc.png | awk '{ w = (($1*256+$2)*256+$3)*256+$4; h = (($5*256+$6)*256+$7)*256+$8; if (w >= 3*160 + 60 && h >= 3*107) print "zoomed" }'
0 | zoomed | $LUMX gen --shape 672x1 --rows 'pixel width=32 height=21' --units luminance g.lmx && $LUMX image convert --falsecolor --log 2 g.lmx fc.png && od -An -tu1 -j16 -N8 fc.png | awk '{ w = (($1*256+$2)*256+$3)*256+$4; h = (($5*256+$6)*256+$7)*256+$8; if (w >= 12*32 + 60 && h >= 240) print "zoomed" }'
0 | 10x6 | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' g.lmx && $LUMX image convert --falsecolor --no-legend g.lmx fc.png && od -An -tu1 -j16 -N8 fc.png | awk '{ printf "%dx%d\n", (($1*256+$2)*256+$3)*256+$4, (($5*256+$6)*256+$7)*256+$8 }'
# SVG and PDF by name or --to; falsecolor's options by their names; sheets and frames too
0 | <?xml | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' --units illuminance g.lmx && $LUMX image convert --falsecolor --scale 2000 --log 2 --steps 4 --title 'noon' g.lmx fc.svg && head -c 5 fc.svg && grep -q '<svg' fc.svg
0 | %PDF- | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' --units illuminance g.lmx && $LUMX image convert --falsecolor --to pdf g.lmx fc.out && head -c 5 fc.out
0 | <?xml | $LUMX gen --shape 60x5 --rows 'pixel width=10 height=6' --cols 'time n=5 start=12-21T10:30 step=60' g.lmx && $LUMX image sheet --falsecolor --across 2 g.lmx s.svg && head -c 5 s.svg
0 | 2 files written | $LUMX gen --shape 60x2 --rows 'pixel width=10 height=6' g.lmx && $LUMX image split --falsecolor g.lmx 'f_%d.pdf' && test -s f_0.pdf && test -s f_1.pdf
2 | --to: expected hdr, exr, png, svg or pdf | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' g.lmx && $LUMX image convert --to jpg g.lmx x.jpg
2 | name the output .hdr, .exr, .png, .svg or .pdf | $LUMX gen --shape 60x1 --rows 'pixel width=10 height=6' g.lmx && $LUMX image convert g.lmx x.jpg

SHARED
# the picture Radiance's dctimestep made reads, converts and comes back the same
0 | same | $LUMX image join a.lmx $SHARED/reference/room1/results/dec21_15h.hdr && $LUMX image convert $SHARED/reference/room1/results/dec21_15h.hdr r.hdr && $LUMX image join b.lmx r.hdr && $LUMX cmp --rtol 0 a.lmx b.lmx
0 | same | $LUMX image convert --float $SHARED/reference/room1/results/dec21_15h.hdr r.exr && $LUMX image join a.lmx r.exr && $LUMX image join b.lmx $SHARED/reference/room1/results/dec21_15h.hdr && $LUMX cmp --rtol 0 a.lmx b.lmx
0 | -x 256 -y 256 | $LUMX view rays -vf $SHARED/reference/room1/scene/room.vf -x 256 -y 256 -d


