#!/bin/sh
# SPDX-License-Identifier: MIT
# lumx sky --suns, the sun matrix, checked without Radiance:
#  * the directions in the header are the sun positions of Radiance's sun.c
#    (computed here in awk, independently of lumx's C) at the lit steps;
#  * each row has one nonzero, in its step's column, and radiance x the disc's
#    solid angle equals the direct part that `lumx sky -d` (gendaymtx's path,
#    checked against its golden outputs in sky_golden.sh) spreads over its 4
#    nearest patches: sum over patches of value x patch solid angle;
#  * with -m 1 the rows are Tregenza patch centres, each step's sun in the
#    nearest one, only the patches that get a sun.
# (Against Radiance itself, measured by hand where it was built: gendaymtx
# -5 0.533 -d -m 6 of the Oakland year, float, is equal value for value, and
# the suns of gendaymtx -D agree to its printed digits; see the note.)
set -u
: "${LUMX:?}"
: "${FIXTURES:?}"
FIX=$FIXTURES
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-suns.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
E=$FIX/ok-day.epw

"$LUMX" sky -q --suns --to ascii "$E" s.txt || fail "sky --suns"
"$LUMX" sky -q -d -m 1 --to ascii "$E" d.txt || fail "sky -d"
"$LUMX" sky -q --suns -m 1 --to ascii "$E" p.txt || fail "sky --suns -m 1"

# Radiance's sun.c (formats/radiance.md 8.2) for 21 June (jd 172) at the
# records' mid-hours, site of the EPW; lit = DNI > 0 with the sun above
# -0.2665 deg.  Directions are compared to 1e-9 (both in double; the
# difference is libm's last bits).
awk -F, -v PI=3.14159265358979323846 'NR > 8 {
        jd = 172; lat = 37.72 * PI / 180; lonw = 122.22 * PI / 180; merw = 8 * 15 * PI / 180
        st = $4 - 0.5 + 0.170 * sin(4 * PI * (jd - 80) / 373) - 0.129 * sin(2 * PI * (jd - 8) / 355) \
             + 12 * (merw - lonw) / PI
        sd = 0.4093 * sin(2 * PI * (jd - 81) / 365)
        sa = sin(lat) * sin(sd) - cos(lat) * cos(sd) * cos(st * PI / 12)
        alt = atan2(sa, sqrt(1 - sa * sa))
        az = -atan2(cos(sd) * sin(st * PI / 12), -cos(lat) * sin(sd) - sin(lat) * cos(sd) * cos(st * PI / 12)) + PI
        if (alt > -0.2665 * PI / 180 && $15 > 0)
            printf "%d %.17g %.17g %.17g\n", NR - 9, cos(alt) * sin(az), cos(alt) * cos(az), sin(alt)
    }' "$E" > want.txt
[ "$(wc -l < want.txt)" -gt 8 ] || fail "the fixture has too few lit hours for the check"
grep '^lumx.rows.suns=' s.txt | sed 's/^[^=]*=//' | tr ' ' '\n' | paste - - - > dirs.txt
[ "$(wc -l < dirs.txt)" = "$(wc -l < want.txt)" ] || fail "suns: $(wc -l < dirs.txt) rows, $(wc -l < want.txt) lit steps"
paste want.txt dirs.txt | awk '{ for (k = 2; k <= 4; k++) { d = $k - $(k + 3); if (d < 0) d = -d; if (d > 1e-9) bad++ } }
    END { exit bad > 0 }' || fail "sun directions differ from sun.c's"

# The matrix: row r nonzero only in its step's column, RGB equal.
sed '1,/^$/d' s.txt | awk 'NF { r++; for (c = 1; c * 3 <= NF; c++) if ($(3 * c - 2) != 0) {
        if ($(3 * c - 2) != $(3 * c - 1) || $(3 * c - 1) != $(3 * c)) bad = 1
        n++; print r, c - 1, $(3 * c - 2) } }
    END { exit bad }' > nz.txt || fail "sun colour is not white"
awk 'NR == FNR { col[NR] = $1; next } { if ($2 != col[$1]) bad = 1; seen[$1]++ }
    END { for (r in seen) if (seen[r] != 1) bad = 1; exit bad }' want.txt nz.txt ||
    fail "a sun is not in its own step's column"
[ "$(wc -l < nz.txt)" = "$(wc -l < want.txt)" ] || fail "$(wc -l < nz.txt) nonzero values for $(wc -l < want.txt) suns"

# sum over the Tregenza patches of lumx sky -d's value x solid angle (rows of
# 12 deg, 30 30 24 24 18 12 6 patches and the cap, as Radiance's rh_init) =
# sun radiance x pi (0.2665 deg)^2, per column.  Both sides are float sums of
# 1 or 4 values made with float solid angles: 1e-6 relative (measured 1e-7).
sed '1,/^$/d' d.txt | awk -v PI=3.14159265358979323846 '
    BEGIN { split("30 30 24 24 18 12 6", n); a = PI / 2 / 7.5; p = 1
            for (i = 1; i <= 7; i++) for (j = 0; j < n[i]; j++) dom[p++] = 2 * PI * (sin(a * i) - sin(a * (i - 1))) / n[i]
            dom[p] = 2 * PI * (1 - cos(a * 0.5)) }
    NF { for (c = 1; c * 3 <= NF; c++) e[c - 1] += $(3 * c - 1) * dom[row]; row++ }
    END { for (c in e) if (e[c] > 0) printf "%d %.9g\n", c, e[c] }' | sort -n > dsum.txt
awk -v PI=3.14159265358979323846 '{ printf "%d %.9g\n", $2, $3 * PI * (0.2665 * PI / 180) ^ 2 }' nz.txt | sort -n > ssum.txt
join dsum.txt ssum.txt | awk '{ d = ($2 - $3) / $3; if (d < 0) d = -d; if (d > 1e-6) bad++ } END { exit bad > 0 || NR < 8 }' ||
    fail "sun radiance x disc does not match the direct part of sky -d"
[ "$(wc -l < dsum.txt)" = "$(wc -l < ssum.txt)" ] || fail "sky -d has $(wc -l < dsum.txt) lit columns, --suns $(wc -l < ssum.txt)"

# -m 1: rows are Tregenza patch centres (float angles as rh_init keeps them:
# 1e-6), each lit step's sun lands in the nearest one, rows in patch order.
grep '^lumx.rows=' p.txt | grep -q 'sun n=[0-9]* mf=1' || fail "-m 1: no mf=1 on the sun axis"
grep '^lumx.rows.suns=' p.txt | sed 's/^[^=]*=//' | tr ' ' '\n' | paste - - - > pdirs.txt
awk -v PI=3.14159265358979323846 '
    BEGIN { split("30 30 24 24 18 12 6", n); a = PI / 2 / 7.5; p = 1
            for (i = 1; i <= 7; i++) for (j = 0; j < n[i]; j++) { al = a * (i - 0.5); az = 2 * PI * j / n[i]
                x[p] = cos(al) * sin(az); y[p] = cos(al) * cos(az); z[p] = sin(al); p++ }
            x[p] = 0; y[p] = 0; z[p] = 1; np = p }
    NR == FNR { best = -2; for (q = 1; q <= np; q++) { d = x[q] * $2 + y[q] * $3 + z[q] * $4; if (d > best) { best = d; bq = q } }
                used[bq] = 1; next }
    { rows[FNR] = $0 }
    END { r = 0; for (q = 1; q <= np; q++) if (q in used) { r++; split(rows[r], v, "\t")
            if ((v[1] - x[q]) ^ 2 + (v[2] - y[q]) ^ 2 + (v[3] - z[q]) ^ 2 > 1e-12) bad = 1 }
          exit bad || r != FNR }' want.txt pdirs.txt || fail "-m 1 rows are not the nearest patch centres"

[ "$fails" = 0 ] && echo "suns: all checks passed"
exit $((fails > 0))
