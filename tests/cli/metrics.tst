# Annual metrics on hand-made illuminance: two days hourly (stamps at half past),
# sensor 0 at 500 lux, sensor 1 at 150 lux; occupied 8-18 h: 10 steps a day.
0 | 20 of 48 steps occupied | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" --units illuminance a.lmx && $LUMX gen --shape 1x48x1 --range 150:150 --cols "$T" --units illuminance b.lmx && $LUMX concat a.lmx b.lmx -o e.lmx && $LUMX metrics e.lmx
0 | 0 1.0000 1.0000 0.0000 0.0000 1.0000 0.0000 500 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" --units illuminance a.lmx && $LUMX gen --shape 1x48x1 --range 150:150 --cols "$T" --units illuminance b.lmx && $LUMX concat a.lmx b.lmx -o e.lmx && $LUMX metrics e.lmx
0 | 1 0.0000 0.5000 0.0000 1.0000 0.0000 0.0000 150 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" --units illuminance a.lmx && $LUMX gen --shape 1x48x1 --range 150:150 --cols "$T" --units illuminance b.lmx && $LUMX concat a.lmx b.lmx -o e.lmx && $LUMX metrics e.lmx
0 | sDA300/50% 50.0 % of the area | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" --units illuminance a.lmx && $LUMX gen --shape 1x48x1 --range 150:150 --cols "$T" --units illuminance b.lmx && $LUMX concat a.lmx b.lmx -o e.lmx && $LUMX metrics e.lmx
# the threshold itself counts (>=), unless --strict
0 | 0 1.0000 1.0000 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 300:300 --cols "$T" --units illuminance a.lmx && $LUMX metrics a.lmx
0 | 0 0.0000 1.0000 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 300:300 --cols "$T" --units illuminance a.lmx && $LUMX metrics --strict a.lmx
# other occupancy, thresholds and a 0/1 schedule that keeps the first day only
0 | 24 of 48 steps occupied | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" a.lmx && $LUMX metrics --occupied 0-12 a.lmx
0 | 0 0.0000 0.8333 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" a.lmx && $LUMX metrics --threshold 600 a.lmx
0 | 10 of 48 steps occupied | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 500:500 --cols "$T" a.lmx && printf '#?RADIANCE\nNROWS=1\nNCOLS=48\nNCOMP=1\nFORMAT=ascii\n\n' > occ.txt && for i in $(seq 48); do echo $((i <= 24)); done >> occ.txt && $LUMX metrics --occupancy occ.txt a.lmx
# ASE from the direct-sun illuminance: 20 occupied hours over 1000 lux
0 | ASE1000,10 50.0 % of the area | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 1200:1200 --cols "$T" a.lmx && $LUMX gen --shape 1x48x1 --range 0:0 --cols "$T" b.lmx && $LUMX concat a.lmx b.lmx -o d.lmx && $LUMX metrics --direct d.lmx --ase 1000,10 d.lmx
0 | ASE1000,250 0.0 % of the area | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48x1 --range 1200:1200 --cols "$T" a.lmx && $LUMX metrics --direct a.lmx a.lmx
# RGB irradiance is turned into lux: 1 W/m2 grey = 179 lux
0 | 0 0.0000 0.5967 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 1x48 --range 1:1 --cols "$T" --units irradiance a.lmx && $LUMX metrics a.lmx
0 | sensor,DA,cDA | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 2x48x1 --cols "$T" a.lmx && $LUMX metrics --csv a.lmx
0 | . | $LUMX gen --shape 3x8760x1 --night --range 0:2000 a.lmx && $LUMX metrics --heatmap map.png a.lmx > /dev/null && [ "$(head -c 8 map.png | od -An -c | tr -d ' ')" = "211PNG\r\n032\n" ]
1 | no time axis | $LUMX gen --shape 2x10x1 a.lmx && $LUMX metrics a.lmx
1 | not illuminance or irradiance | $LUMX gen --shape 2x8760x1 --units radiance a.lmx && $LUMX metrics a.lmx

# a daylight-only sky (lumx sky -u) holds no dark steps: their occupied hours count as 0 lux,
# so the metrics equal the full year's; --absent skip leaves them out (DA rises)
0 | . | K='klems basis=full normal=0,1,0 up=0,0,1'; $LUMX weather --clear w.wea && $LUMX sky -q -m 1 w.wea s.lmx && $LUMX sky -q -u -m 1 w.wea su.lmx && $LUMX gen --shape 3x145 --seed 1 --range 0:0.02 --cols "$K" --rows sensor v.lmx && $LUMX gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --seed 3 --range 0:0.05 --rows "$K" --cols "sky mf=1 ground=first" d.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx | $LUMX lux - | $LUMX metrics - | sed 1d > full.txt && $LUMX timestep v.lmx t.lmx d.lmx su.lmx | $LUMX lux - | $LUMX metrics - > day.txt && grep -q "absent from the input" day.txt && sed 1d day.txt | cmp - full.txt && $LUMX timestep v.lmx t.lmx d.lmx su.lmx | $LUMX lux - | $LUMX metrics --absent skip - | sed 1d > skip.txt && ! cmp -s skip.txt full.txt
# bad weights are data errors; an image (radiance) is not an illuminance matrix
1 | weight 1 is -1 | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 2x48x1 --range 500:500 --cols "$T" a.lmx && printf '#?RADIANCE\nNROWS=2\nNCOLS=1\nNCOMP=1\nFORMAT=ascii\n\n1\n-1\n' > w.txt && $LUMX metrics --weights w.txt a.lmx
1 | not illuminance or irradiance | T='time n=48 start=01-01T00:30 step=60'; $LUMX gen --shape 2x48 --units radiance --cols "$T" a.lmx && $LUMX metrics a.lmx

# the heat map drawn as SVG; the plan of the sensors (their positions from lumx trace) as PNG
# and PDF; a matrix whose rows carry no positions has no plan
0 | <?xml | $LUMX gen --shape 3x8760x1 --night --range 0:2000 a.lmx && $LUMX metrics --heatmap map.svg a.lmx > /dev/null && head -c 5 map.svg
0 | PNG %PDF- | K='klems basis=full normal=0,1,0 up=0,0,1'; printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nw polygon floor 0 0 12 0 0 0 4 0 0 4 3 0 0 3 0\nvoid glow window 0 0 4 1 1 1 0\nwindow polygon pane 0 0 12 1 0 2 3 0 2 3 0 1 1 0 1\n' > r.rad && printf '1 1 0.8 0 0 1\n2 1 0.8 0 0 1\n3 1 0.8 0 0 1\n1 2 0.8 0 0 1\n2 2 0.8 0 0 1\n3 2 0.8 0 0 1\n' > g.pts && $LUMX trace -q --sensors g.pts --window window --samples 4 -o v.lmx r.rad && $LUMX weather --clear w.wea && $LUMX sky -q -m 1 w.wea s.lmx && $LUMX gen --shape 145x145 --seed 2 --range 0:0.01 --rows "$K" --cols "$K" t.lmx && $LUMX gen --shape 145x146 --seed 3 --range 0:0.05 --rows "$K" --cols "sky mf=1 ground=first" d.lmx && $LUMX timestep v.lmx t.lmx d.lmx s.lmx | $LUMX lux - -o e.lmx && $LUMX metrics --plan plan.png e.lmx > /dev/null && $LUMX metrics --plan plan.pdf --plan-metric mean e.lmx > /dev/null && printf '%s %s\n' "$(head -c 4 plan.png | tail -c 3)" "$(head -c 5 plan.pdf)"
1 | the rows are not sensors with positions | $LUMX gen --shape 3x8760x1 --night --range 0:2000 a.lmx && $LUMX metrics --plan p.png a.lmx
# the heat map of one sensor: the report names it; a row the matrix does not have is a data
# error (and no picture is left)
0 | alt="Illuminance at sensor 2 by day and hour" | $LUMX gen --shape 3x8760x1 --night --range 0:2000 a.lmx && $LUMX metrics --heatmap-sensor 2 --report r a.lmx > /dev/null && cat r/index.html
1 | a.lmx: no sensor 3: the rows are sensors 0 to 2 | $LUMX gen --shape 3x8760x1 --night --range 0:2000 a.lmx && $LUMX metrics --heatmap-sensor 3 --heatmap map.png a.lmx
# ASE from the sun matrices: --suns C_ds,S_sun forms the direct sun itself, the same table as
# --direct with the product made by timestep; other suns do not chain; one of the two only
0 | same | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon roof 0 0 12 -100 -100 1 100 -100 1 100 100 1 -100 100 1\n' > w.rad && printf '2 1 0.05 0 0 1\n500 0 0.05 0 0 1\n' > f.pts && $LUMX sky -q --suns $FIX/ok-day.epw s.lmx && $LUMX trace -q --sensors f.pts --suns s.lmx -o c.lmx w.rad && $LUMX timestep c.lmx s.lmx -o d.lmx && $LUMX metrics --occupied 0-24 --ase 1000,1 --direct d.lmx d.lmx -o a.txt && $LUMX metrics --occupied 0-24 --ase 1000,1 --suns c.lmx,s.lmx d.lmx -o b.txt && cmp a.txt b.txt && grep -q 'ASE1000,1 50.0 %' b.txt && echo same
1 | bases do not chain | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon wall 0 0 12 0 0 0 4 0 0 4 0 1 0 0 1\n' > w.rad && printf '2 1 0.05 0 0 1\n' > f.pts && $LUMX sky -q --suns $FIX/ok-day.epw s.lmx && $LUMX sky -q --suns -m 1 $FIX/ok-day.epw p.lmx && $LUMX trace -q --sensors f.pts --suns s.lmx -o c.lmx w.rad && $LUMX timestep c.lmx s.lmx -o d.lmx && $LUMX metrics --suns c.lmx,p.lmx d.lmx
2 | give --direct or --suns, not both | $LUMX metrics --suns c.lmx,s.lmx --direct d.lmx d.lmx
2 | --suns: expected CDS,SUNS | $LUMX metrics --suns c.lmx d.lmx
# the direct-sun product keeps the sun matrix sparse (timestep and metrics --suns): the values
# of the general matmul, bit for bit, and a year of hourly suns fits in 64 MiB
0 | same | printf 'void plastic m 0 0 5 .5 .5 .5 0 0\nm polygon roof 0 0 12 -1 -1 1 1 -1 1 1 1 1 -1 1 1\n' > w.rad && printf '0 0 0.05 0 0 1\n0.9 0.9 0.05 0 0 1\n500 0 0.05 0 0 1\n' > f.pts && $LUMX weather --clear y.wea && $LUMX sky -q --suns y.wea s.lmx && $LUMX trace -q --sensors f.pts --suns s.lmx --samples 16 -o c.lmx w.rad && $LUMX timestep --mem 64M c.lmx s.lmx -o a.lmx && $LUMX matmul c.lmx s.lmx -o b.lmx && $LUMX cmp --exact a.lmx b.lmx && $LUMX info a.lmx | grep 'units:       irradiance' > /dev/null && echo same
