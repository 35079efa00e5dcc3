# lumx trace: usage, scene errors with file and line, outputs with full axes,
# determinism across thread counts, several window groups.
2 | Usage: lumx trace | $LUMX trace
2 | expected a mode | $LUMX trace --window w -o x.lmx s.rad
2 | give one of | $LUMX trace --daylight --sensors p.pts --window w -o x.lmx s.rad
2 | --window: up=Q | $LUMX trace --daylight --window 'w:up=Q' -o x.lmx s.rad
2 | --window: unknown field | $LUMX trace --daylight --window 'w:frob=1' -o x.lmx s.rad
2 | --samples: expected | $LUMX trace --daylight --window w --samples 0 -o x.lmx s.rad
2 | --klems-sampling | $LUMX trace --daylight --window w --klems-sampling sideways -o x.lmx s.rad
2 | several window groups need %s | $LUMX trace --daylight --window a --window b -o x.lmx s.rad
# bad scenes: file and line in the message, exit 1, no output
1 | bad.rad: line 2: unknown or unsupported type "mesh" | printf 'void plastic m 0 0 5 1 1 1 0 0\nm mesh x 0 0 0\n' > bad.rad && $LUMX trace --daylight --window w -o x.lmx bad.rad
1 | supported: polygon ring sphere | printf 'void plastic m 0 0 5 1 1 1 0 0\nm mesh x 0 0 0\n' > bad.rad && $LUMX trace --daylight --window w -o x.lmx bad.rad
1 | bad.rad: line 3: command "rm" is not run | printf '# x\n\n!rm -f keep\n' > bad.rad && touch keep && $LUMX trace --daylight --window w -o x.lmx bad.rad
1 | line 1: polygon "p": undefined modifier "nomat" | printf 'nomat polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n' > bad.rad && $LUMX trace --daylight --window p -o x.lmx bad.rad
1 | expected 0 string and 3n >= 9 real arguments | printf 'void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 6 0 0 0 1 0 0\n' > bad.rad && $LUMX trace --daylight --window p -o x.lmx bad.rad
1 | non-planar polygon | printf 'void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 12 0 0 0 1 0 0 1 1 1 0 1 0\n' > bad.rad && $LUMX trace --daylight --window p -o x.lmx bad.rad
1 | degenerate polygon | printf 'void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 9 0 0 0 1 1 1 2 2 2\n' > bad.rad && $LUMX trace --daylight --window p -o x.lmx bad.rad
1 | no polygon's modifier or name matches "nowin" | printf 'void plastic m 0 0 5 1 1 1 0 0\nm polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n' > s.rad && $LUMX trace --daylight --window nowin -o x.lmx s.rad
1 | p.pts: line 2: expected 6 numbers | printf 'void glow g 0 0 4 1 1 1 0\ng polygon w 0 0 9 0 0 0 1 0 0 0 1 0\n' > s.rad && printf '0 0 1 0 0 1\n1 2 3\n' > p.pts && $LUMX trace --sensors p.pts --window w -o x.lmx s.rad
# a window whose normal points out of the room is reported
1 | sensors are behind window group win | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 3.5 .001 1  3.5 .001 2  0.5 .001 2  0.5 .001 1\n' > s.rad && echo '2 2 .8 0 0 1' > p.pts && $LUMX trace --sensors p.pts --window win -o v.lmx s.rad
# D: axes, units, the error estimate in the header
0 | rows:        klems full (145 bins) normal=0,1,0 up=0,0,1 | printf 'void plastic gm 0 0 5 .2 .2 .2 0 0\ngm polygon ground 0 0 12 -1e3 -1e3 0 1e3 -1e3 0 1e3 1e3 0 -1e3 1e3 0\nvoid glow sg 0 0 4 1 1 1 0\nsg source sky 0 0 4 0 0 1 180\nvoid polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad && $LUMX trace -q --daylight --window win --samples 64 -o d.lmx d.rad && $LUMX info d.lmx
0 | columns:     sky tregenza mf=1 (146 patches, ground first) | printf 'void polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad && $LUMX trace -q --daylight --window win --samples 16 -o d.lmx d.rad && $LUMX info d.lmx
0 | meta.trace.rel_rowsum_max | printf 'void polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad && $LUMX trace -q --daylight --window win --samples 16 --mf 2 -o d.lmx d.rad && $LUMX info d.lmx
0 | units:       coefficient | printf 'void polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad && $LUMX trace -q --daylight --window win --samples 16 -o d.lmx d.rad && $LUMX info d.lmx
0 | rms per element | printf 'void polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad && $LUMX trace --daylight --window win --samples 16 -o d.lmx d.rad
# V from sensors: the sensor axis keeps the points; the rfluxmtx directive sets up and basis
0 | rows:        sensor (2 points) | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n2 3 .8 0 0 1\n' > p.pts && $LUMX trace -q --sensors p.pts --window g --samples 256 -o v.lmx s.rad && $LUMX info v.lmx
0 | columns:     klems quarter (41 bins) normal=0,1,0 up=1,0,0 | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\n#@rfluxmtx h=kq u=+X\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n' > p.pts && $LUMX trace -q --sensors p.pts --window win --samples 64 -o v.lmx s.rad && $LUMX info v.lmx
# same seed: the same bytes for 1 and 2 threads; another seed: other values
0 | same | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n2 3 .8 0 0 1\n1 5 1.2 0 -1 0\n' > p.pts && $LUMX trace -q --threads 1 --sensors p.pts --window g --samples 512 -o a.lmx s.rad && $LUMX trace -q --threads 2 --sensors p.pts --window g --samples 512 -o b.lmx s.rad && $LUMX cmp --exact a.lmx b.lmx
1 | differ | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n' > p.pts && $LUMX trace -q --seed 1 --sensors p.pts --window g --samples 512 -o a.lmx s.rad && $LUMX trace -q --seed 2 --sensors p.pts --window g --samples 512 -o b.lmx s.rad && $LUMX cmp --exact a.lmx b.lmx
0 | same | printf 'void polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\nvoid plastic gm 0 0 5 .2 .2 .2 0 0\ngm polygon ground 0 0 12 -1e3 -1e3 0 1e3 -1e3 0 1e3 1e3 0 -1e3 1e3 0\n' > d.rad && $LUMX trace -q --threads 1 --daylight --window win --samples 32 -o a.lmx d.rad && $LUMX trace -q --threads 2 --daylight --window win --samples 32 -o b.lmx d.rad && $LUMX cmp --exact a.lmx b.lmx
1 | all 1 sensors are behind window group ge | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow ge 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\nge polygon east 0 0 12 3.999 1 1  3.999 5 1  3.999 5 2  3.999 1 2\n' > s.rad && printf '2 3 .8 0 0 1\n' > p.pts && $LUMX trace -q --sensors p.pts --window ge --samples 64 -o v.lmx s.rad
# several groups in one run, each to its own matrix with its own frame
0 | normal=-1,0,0 | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow gs 0 0 4 1 1 1 0\nvoid glow ge 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ngs polygon south 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\nge polygon east 0 0 12 3.999 1 1  3.999 1 2  3.999 5 2  3.999 5 1\n' > s.rad && printf '2 3 .8 0 0 1\n' > p.pts && $LUMX trace -q --sensors p.pts --window gs:name=S --window ge:name=E --samples 256 -o 'v_%s.lmx' s.rad && $LUMX info v_S.lmx | grep normal=0,1,0 > /dev/null && $LUMX info v_E.lmx
# Radiance output for rcontrib pipelines, and the time budget
0 | NCOLS=145 | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n' > p.pts && $LUMX trace -q --sensors p.pts --window g --samples 64 --to ascii -o v.mtx s.rad && grep -a NCOLS v.mtx
0 | samples per row | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n' > p.pts && $LUMX trace --sensors p.pts --window g --samples 64 --time 0.3 -o v.lmx s.rad
0 | samples per row | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf '2 1 .8 0 0 1\n' > p.pts && $LUMX trace --sensors p.pts --window g --samples 64 --target-error 0.01 -o v.lmx s.rad
# V for the pixels of a view: the pixel axis keeps the view; same bytes for 1 and 2 threads
0 | rows:        pixel 8x5 view -vtv -vp 2 5.5 1.2 | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && $LUMX trace -q --view '-vtv -vp 2 5.5 1.2 -vd 0 -1 -0.05 -vu 0 0 1 -vh 70 -vv 50' --res 8x8 --window g --samples 16 -o i.lmx s.rad && $LUMX info i.lmx
0 | same | printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad && printf 'rvu -vtv -vp 2 5.5 1.2 -vd 0 -1 -0.05 -vu 0 0 1 -vh 70 -vv 70\n' > v.vf && $LUMX trace -q --threads 1 --view v.vf --res 16x16 --window g --samples 16 -o a.lmx s.rad && $LUMX trace -q --threads 2 --view v.vf --res 16x16 --window g --samples 16 -o b.lmx s.rad && $LUMX cmp --exact a.lmx b.lmx
2 | --res: expected WxH | $LUMX trace --view v.vf --res 0x5 --window g -o i.lmx s.rad
# D for two windows in one run: each its own matrix and frame; cosine sampling (rfluxmtx) runs too
0 | rows:        klems full (145 bins) normal=-1,0,0 up=0,0,1 | printf 'void polygon ws 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\nvoid polygon we 0 0 12 4 1 1 4 1 2 4 5 2 4 5 1\n' > d.rad && $LUMX trace -q --daylight --window ws --window we --klems-sampling cosine --samples 16 -o 'd_%s.lmx' d.rad && $LUMX info d_ws.lmx | grep normal=0,1,0 > /dev/null && $LUMX info d_we.lmx

# direct sun coefficients (--suns; the values are checked against the analytic sun in suns_trace.sh)
0 | sun (13 positions) | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon wall 0 0 12 0 0 0 4 0 0 4 0 1 0 0 1\n' > w.rad && printf '2 1 0.05 0 0 1\n' > f.pts && $LUMX sky -q --suns $FIX/ok-day.epw s.lmx && $LUMX trace -q --sensors f.pts --suns s.lmx -o c.lmx w.rad && $LUMX info c.lmx
2 | --suns takes --sensors, -o OUT and scene files, no --window | printf '2 1 0.05 0 0 1\n' > f.pts && $LUMX trace --sensors f.pts --suns s.lmx --window w -o c.lmx x.rad
1 | not a sun axis with directions | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon wall 0 0 12 0 0 0 4 0 0 4 0 1 0 0 1\n' > w.rad && printf '2 1 0.05 0 0 1\n' > f.pts && $LUMX sky -q -m 1 $FIX/ok-day.epw s.lmx && $LUMX trace --sensors f.pts --suns s.lmx -o c.lmx w.rad
# same bytes for any thread count (no random numbers)
0 | same | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon wall 0 0 12 0 0 0 4 0 0 4 0 1 0 0 1\n' > w.rad && printf '2 1 0.05 0 0 1\n1 2 0.05 0 0 1\n' > f.pts && $LUMX sky -q --suns $FIX/ok-day.epw s.lmx && $LUMX trace -q --threads 1 --sensors f.pts --suns s.lmx -o a.lmx w.rad && $LUMX trace -q --threads 2 --sensors f.pts --suns s.lmx -o b.lmx w.rad && $LUMX cmp --exact a.lmx b.lmx
