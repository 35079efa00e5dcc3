# lumx sky: annual matrices from EPW/WEA, sky vectors, bad input.
0 | Usage: lumx sky | $LUMX sky --help
2 | expected WEATHER and OUT | $LUMX sky $FIX/ok-day.epw
2 | -m: expected an integer 1..30 | $LUMX sky -m 0 $FIX/ok-day.epw x.lmx
2 | -g: expected R or R,G,B | $LUMX sky -g .1,.2 $FIX/ok-day.epw x.lmx
2 | --cie, --perez, --lat/--lon/--tz need --at | $LUMX sky --cie overcast $FIX/ok-day.epw x.lmx
2 | --cie: unknown sky | $LUMX sky --at "6 21 12:00" --cie cloudy x.lmx
2 | --perez: expected DIR,DIF | $LUMX sky --at "6 21 12:00" --perez 100 x.lmx
2 | --at: bad time | $LUMX sky --at "13 21 12:00" x.lmx
2 | a CIE sky has one ground reflectance | $LUMX sky --at "6 21 12:00" -g .1,.2,.3 x.lmx
# an EPW read directly: the site and the time axis (hour 1 is stamped 00:30)
0 | time 24 of 24 steps from 06-21T00:30 every 60 min (tz -8 h, lat 37.72, lon -122.22) | $LUMX sky $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
0 | sky tregenza mf=1 (146 patches, ground first) | $LUMX sky $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
0 | dimensions:  2306 x 24 x 3 | $LUMX sky -m 4 $FIX/ok-day.wea s.smx && $LUMX info s.smx
0 | LATLONG= 37.72000000 -122.22000000 | $LUMX sky $FIX/ok-day.wea - | $LUMX convert - s.smx && sed -n "1,/^$/p" s.smx
# EPW and WEA of the same day give the same sky (the EPW with the WEA's dew point)
0 | same | $LUMX sky --dew-point 11 $FIX/ok-day.epw a.lmx && $LUMX sky $FIX/ok-day.wea b.lmx && $LUMX cmp --exact a.lmx b.lmx
# daylight only: the night columns go, the time axis keeps them (unselected)
0 | time 15 of 24 steps from 06-21T05:30 | $LUMX sky -u $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
# the thread count does not change a bit
0 | same | $LUMX sky --threads 1 -m 2 $FIX/ok-day.epw a.lmx && $LUMX sky --threads 2 -m 2 $FIX/ok-day.epw b.lmx && $LUMX cmp --exact a.lmx b.lmx
0 | same | $LUMX sky --tile 100x5 -m 2 $FIX/ok-day.epw a.lmx && $LUMX sky -m 2 $FIX/ok-day.epw b.lmx && $LUMX cmp --exact a.lmx b.lmx
# bad weather files: file, line, exit 1
1 | ok-day-bad.epw: line 20: expected 35 fields (at least 32), got 13 | cp $FIX/epw-wrong-columns.epw ok-day-bad.epw && $LUMX sky ok-day-bad.epw x.lmx
1 | epw-missing-dni.epw: line 18: direct normal irradiance is missing (9999) | $LUMX sky $FIX/epw-missing-dni.epw x.lmx
0 | warning: 1 missing values made 0 (first at line 18 | $LUMX sky --fill-missing $FIX/epw-missing-dni.epw x.lmx
1 | wea-negative.wea: line 19: direct normal value of -5 W/m2 is impossible (negative) | $LUMX sky $FIX/wea-negative.wea x.lmx
0 | warning: 1 impossible values clamped | $LUMX sky --clamp $FIX/wea-negative.wea x.lmx
1 | wea-bad-header.wea: line 4: expected "time_zone <value>" | $LUMX sky $FIX/wea-bad-header.wea x.lmx
1 | line 1: expected "LOCATION," (EPW) or "place " (WEA) | $LUMX sky $FIX/ok-small.lmx x.lmx
1 | no-such.epw | $LUMX sky no-such.epw x.lmx
# nothing is left under the output name after a failure
1 | wea-negative.wea: line 19: direct normal value of -5 W/m2 is impossible | echo keep > gone.lmx && $LUMX sky $FIX/wea-negative.wea gone.lmx
# sky vectors
0 | dimensions:  2306 x 1 x 3 | $LUMX sky --at "12 21 15:00" v.lmx && $LUMX info v.lmx
0 | dimensions:  146 x 1 x 3 | $LUMX sky --at "3 21 10:15" --cie overcast -m 1 v.vec && $LUMX info v.vec
0 | meta.sky     perez | $LUMX sky --at "6 21 12:30" --perez 700,100 --lat 37.72 --lon -122.22 --tz -8 v.lmx && $LUMX info v.lmx
# a byte order mark and CRLF line ends (Windows tools) read the same
0 | same | { printf '\357\273\277' && sed 's/$/\r/' $FIX/ok-day.epw; } > bom.epw && $LUMX sky --dew-point 11 bom.epw a.lmx && $LUMX sky $FIX/ok-day.wea b.lmx && $LUMX cmp --exact a.lmx b.lmx
# Radiance output over the memory budget: bands of rows, two evaluations per value, same bytes
0 | same | $LUMX sky --mem 1M -m 4 --to float $FIX/ok-day.epw band.smx && $LUMX sky -m 4 --to float $FIX/ok-day.epw full.smx && $LUMX cmp --exact band.smx full.smx

# daylight coefficients of unobstructed sensors: an upward sensor under a uniform sky of
# radiance L (ground 0) receives pi L: the row sums to pi (float32: 1e-6)
0 | 3.14159 | printf '1 2 3 0 0 1\n' > up.pts && $LUMX sky --sensors up.pts -m 2 dc.lmx && $LUMX sum --over cols dc.lmx --to ascii | tail -1
0 | sky reinhart mf=4 (2306 patches, ground first) | printf '0 0 0 0 -1 0\n0 0 0 1 0 0\n' > v.pts && $LUMX sky --sensors v.pts dc.lmx && $LUMX info dc.lmx
1 | v.pts: line 2: zero direction | printf '0 0 0 0 -1 0\n0 0 0 0 0 0\n' > v.pts && $LUMX sky --sensors v.pts dc.lmx
2 | with --sensors, expected OUT only | printf '0 0 0 0 -1 0\n' > v.pts && $LUMX sky --sensors v.pts x.wea dc.lmx

# found by fuzzing: a dew point of 80 C (EPW allows -70..70) made the luminous efficacies,
# and a night-time sky, negative; refused, or clamped with --clamp (the sky stays >= 0)
1 | dew point of 80 C is impossible | $LUMX sky -m 1 $FIX/epw-dew-80.epw s.lmx
0 | . | $LUMX sky -q --clamp -m 1 $FIX/epw-dew-80.epw s.lmx && $LUMX min --over cols s.lmx | $LUMX min --over rows - --to ascii | tail -1 | awk 'NR == 1 { ok = $1 >= 0 && $2 >= 0 && $3 >= 0 } END { exit !(NR == 1 && ok) }'
# found by fuzzing (UBSan): a month of 1e300 reached an int conversion
1 | bad date | printf 'place x\nlatitude 37.7\nlongitude 122.2\ntime_zone 120\nsite_elevation 0\nweather_data_file_units 1\n1e300 1 12.5 100 100\n' > w.wea && $LUMX sky -m 1 w.wea s.lmx

# the sun matrix (lumx sky --suns): one row per lit step, or the MF patches that get a sun;
# the values and directions are checked in suns.sh
0 | sun (13 positions) | $LUMX sky --suns $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
0 | sun (13 of the mf=6 patch centres) | $LUMX sky --suns -m 6 $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
0 | time 15 of 24 steps | $LUMX sky --suns -u $FIX/ok-day.epw s.lmx && $LUMX info s.lmx
2 | --suns takes no --at, -g, -c or -s | $LUMX sky --suns -g .3 $FIX/ok-day.epw s.lmx
# sun coefficients chain only with the same suns: a sky matrix or other suns are refused
1 | bases do not chain | $LUMX sky --suns $FIX/ok-day.epw s.lmx && $LUMX sky --suns -m 1 $FIX/ok-day.epw p.lmx && $LUMX transpose s.lmx -o st.lmx && $LUMX matmul st.lmx p.lmx -o x.lmx

# an EPW cut short is said, with how many steps of how many its DATA PERIODS
# promise; -q keeps warnings about the data, -qq hides them
0 | cut.epw: warning: 12 time steps read of the 24 its DATA PERIODS promise (the file ends at line 20 | head -20 $FIX/ok-day.epw > cut.epw && $LUMX sky --mf 1 cut.epw x.lmx
0 | 12 time steps read of the 24 | head -20 $FIX/ok-day.epw > cut.epw && $LUMX sky -q --mf 1 cut.epw x.lmx
0 | silent | head -20 $FIX/ok-day.epw > cut.epw && $LUMX sky -qq --mf 1 cut.epw x.lmx 2> e && [ ! -s e ] && echo silent
0 | silent | $LUMX sky --mf 1 $FIX/ok-day.epw x.lmx 2> e && [ ! -s e ] && echo silent
