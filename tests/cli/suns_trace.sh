#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx trace --suns (C_ds) against the analytic direct sun, for every lit hour
# of a clear year at sensors on the floor of the bundled room
# (examples/room: a 3 m x 1 m opening x 0.5-3.5, z 1-2 in the south wall
# y = 0) with clear Radiance glass (transmissivity 0.96) in the opening:
#   E = visibility (the ray to the sun centre crosses the opening)
#       x T_glass(angle) (Radiance's glass formula, written out here)
#       x cos(incidence on the sensor) x DNI,
# DNI taken from the sun matrix itself (value x disc solid angle; sun values
# and directions are checked in suns.sh).  Penumbra edge: an hour is "edge"
# when the sun disc (radius 0.2665 deg, tested at 8 points of a rim 1.05 r
# out) is not all on one side of the opening's border; elsewhere the hours of
# direct sun must match to the hour and the illuminance closely.
set -u
: "${LUMX:?}"
: "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-sunt.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room

cat > glass.rad <<'EOF'
void glass clear_glass
0
0
3 0.96 0.96 0.96

clear_glass polygon pane
0
0
12  0.5 0 1   0.5 0 2   3.5 0 2   3.5 0 1
EOF
# floor sensors from near the window to the back, one near the west jamb
printf '%s\n' '2 0.6 0.05 0 0 1' '2 1.5 0.05 0 0 1' '1 2.5 0.05 0 0 1' '3.2 1 0.05 0 0 1' \
    '0.7 0.8 0.05 0 0 1' '2 4 0.05 0 0 1' > floor.pts

"$LUMX" weather --clear w.wea || fail "weather"
"$LUMX" sky -q --suns w.wea suns.lmx || fail "sky --suns"
"$LUMX" trace -q --sensors floor.pts --suns suns.lmx -o cds.lmx \
    "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" || fail "trace --suns"
"$LUMX" timestep cds.lmx suns.lmx | "$LUMX" lux - --to ascii -o lux.txt || fail "C_ds . S_sun"
# per column the one sun's radiance (rows summed), and the sun directions
"$LUMX" sum --over rows suns.lmx --to ascii -o srad.txt || fail "sun radiances"
# the sun of every record of the WEA by Radiance's sun.c (formats/radiance.md
# 8.2), written out here: suns.sh checks lumx's directions against the same
awk -v PI=3.14159265358979323846 'NR > 6 {
        split("0 31 59 90 120 151 181 212 243 273 304 334", mo, " ")
        jd = mo[$1] + $2; lat = 37.72 * PI / 180; lonw = 122.22 * PI / 180; merw = 8 * 15 * PI / 180
        st = $3 + 0.170 * sin(4 * PI * (jd - 80) / 373) - 0.129 * sin(2 * PI * (jd - 8) / 355) + 12 * (merw - lonw) / PI
        sd = 0.4093 * sin(2 * PI * (jd - 81) / 365)
        sa = sin(lat) * sin(sd) - cos(lat) * cos(sd) * cos(st * PI / 12)
        alt = atan2(sa, sqrt(1 - sa * sa))
        az = -atan2(cos(sd) * sin(st * PI / 12), -cos(lat) * sin(sd) - sin(lat) * cos(sd) * cos(st * PI / 12)) + PI
        printf "%d %.17g %.17g %.17g\n", NR - 7, cos(alt) * sin(az), cos(alt) * cos(az), sin(alt)
    }' w.wea > alldirs.txt

# one line per column with a sun: column, radiance, direction
sed '1,/^$/d' srad.txt | tr -s ' \t' '\n\n' | sed '/^$/d' | awk 'NR % 3 == 2 { print (NR - 2) / 3, $1 }' |
    awk '$2 > 0' > cols.txt
[ "$(wc -l < cols.txt)" -gt 4000 ] || fail "expected over 4000 lit hours, got $(wc -l < cols.txt)"
awk 'NR == FNR { d[$1] = $2 " " $3 " " $4; next } { print $1, $2, d[$1] }' alldirs.txt cols.txt > sunsteps.txt
# lumx's illuminance: one line per sensor, 8760 values
sed '1,/^$/d' lux.txt | awk 'NF' > luxrows.txt

awk -v PI=3.14159265358979323846 '
    function vis(x, y, z, dx, dy, dz,   t, X, Z) {
        if (dy >= 0) return 0
        t = -y / dy; X = x + t * dx; Z = z + t * dz
        return X > 0.5 && X < 3.5 && Z > 1 && Z < 2
    }
    # Radiance glass.c for a thin pane of transmissivity c, index 1.52, at
    # cosine pd: both polarisations, multiple reflections
    function tglass(c, pd,   n, c2, re, rm, t) {
        n = 1.52; c2 = sqrt((1 - 1 / (n * n)) + pd * pd / (n * n))
        re = ((pd - n * c2) / (pd + n * c2)) ^ 2; rm = ((1 / pd - n / c2) / (1 / pd + n / c2)) ^ 2
        t = c ^ (1 / c2)
        return .5 * (1 - re) ^ 2 * t / (1 - re * re * t * t) + .5 * (1 - rm) ^ 2 * t / (1 - rm * rm * t * t)
    }
    FILENAME == ARGV[1] { s = split($0, v, " "); px[NR] = v[1]; py[NR] = v[2]; pz[NR] = v[3]; ns = NR; next }
    FILENAME == ARGV[2] { col[FNR] = $1; rad[FNR] = $2; dx[FNR] = $3; dy[FNR] = $4; dz[FNR] = $5; nsun = FNR; next }
    {
        i = FNR; x = px[i]; y = py[i]; z = pz[i]
        r = 0.2665 * PI / 180; om = PI * r * r
        edge = 0; agree = 0; hours = 0; ahours = 0; worst = 0
        for (j = 1; j <= nsun; j++) {
            c0 = vis(x, y, z, dx[j], dy[j], dz[j]) && dz[j] > 0
            # rim: two unit vectors across the sun direction
            ux = -dy[j]; uy = dx[j]; uz = 0; l = sqrt(ux * ux + uy * uy); ux /= l; uy /= l
            wx = dy[j] * uz - dz[j] * uy; wy = dz[j] * ux - dx[j] * uz; wz = dx[j] * uy - dy[j] * ux
            e = 0
            for (k = 0; k < 8; k++) {
                a = 1.05 * r * cos(k * PI / 4); b = 1.05 * r * sin(k * PI / 4)
                if ((vis(x, y, z, dx[j] + a * ux + b * wx, dy[j] + a * uy + b * wy, dz[j] + a * uz + b * wz) && dz[j] > 0) != c0) e = 1
            }
            got = $(col[j] + 1)
            want = c0 ? 179 * rad[j] * om * tglass(0.96, -dy[j]) * dz[j] : 0
            if (e) { edge++; continue }
            hours += got > 0; ahours += c0
            if ((got > 0) != c0) { bad++; if (bad < 5) printf "sensor %d sun %d col %d: lumx %g analytic %g\n", i, j, col[j], got, want > "/dev/stderr" }
            else if (c0) { d = (got - want) / want; if (d < 0) d = -d; if (d > worst) worst = d }
        }
        printf "sensor %d: %d direct-sun hours (analytic %d), %d edge hours left out, worst relative difference %.2e\n", i, hours, ahours, edge, worst
        # Tolerance: lumx averages T cos over 64 directions of the disc where
        # the analytic value takes its centre; the difference is (r^2/8)
        # (T cos)'' / (T cos), largest towards grazing incidence (measured
        # 1.3e-4 at worst over these sensors), plus float32 storage of C and S
        # (1e-7): 5e-4.
        if (worst > 5e-4) bad++
        tot += hours
    }
    END { if (tot < 500) { print "too few direct-sun hours to mean anything: " tot; bad++ }; exit bad > 0 }
' floor.pts sunsteps.txt luxrows.txt || fail "C_ds . S_sun against the analytic direct sun"
# and the glass formula here gives the documented 0.88 at normal incidence
awk 'BEGIN { n = 1.52; pd = 1; c2 = sqrt((1 - 1 / (n * n)) + pd * pd / (n * n)); re = ((pd - n * c2) / (pd + n * c2)) ^ 2
    t = 0.96 ^ (1 / c2); T = (1 - re) ^ 2 * t / (1 - re * re * t * t); exit !(T > 0.875 && T < 0.885) }' ||
    fail "the test's glass formula does not give 0.88 at normal incidence"

[ "$fails" = 0 ] && echo "suns_trace: all checks passed"
exit $((fails > 0))
