#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of the direct sun (issue 16): C_ds for the 15 workplane sensors
# of examples/room with clear glass in its window, one sun per lit hour of a
# year (lumx sky --suns), and the product C_ds . S_sun; then through a Klems
# BSDF window, error against run time.  Weather: Oakland's
# WEA in ../shared/ when present, else a clear-sky year lumx makes.
#   bench/bench_suns.sh [path/to/lumx]
# Where Radiance is on PATH (rcontrib, gendaymtx, oconv; RAYPATH set), also
# its recipe, rcontrib -I+ -ab 0 with one light source per sun (gendaymtx
# -D/-M), timed, and C_ds compared sensor-sun by sensor-sun: how many agree
# within 0.1 %, and whether the rest are the penumbra sensor-suns lumx
# reports (rcontrib -dj 0 shoots at the disc centre, lumx over the disc).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
L=$(cd "$(dirname "$L")" && pwd)/$(basename "$L")
[ -x "$L" ] || { echo "no lumx at $L" >&2; exit 2; }
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-suns}
mkdir -p "$W"
cd "$W"
R=$here/../examples/room
WEA=$here/../../shared/data/frads/oak.wea
[ -f "$WEA" ] || { "$L" weather --clear clear.wea; WEA=$W/clear.wea; }
. "$here/../examples/lib.sh"
glass_rad 0.7 > glass.rad
t() { /usr/bin/time -f "%e s wall, %U s user, %M KiB peak" "$@"; }
echo "sun matrix:"; t "$L" sky -q --suns "$WEA" suns.lmx
echo "C_ds (64 rays a disc):"
t "$L" trace --sensors "$R/grid.pts" --suns suns.lmx -o cds.lmx "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad"
echo "C_ds . S_sun:"; t "$L" timestep cds.lmx suns.lmx -o direct.lmx
# error against run time: C_ds has no noise, only the disc's resolution
# (1/N of it seen or not); against a 1024-direction run, the annual
# direct-sun irradiance per sensor (sum over the suns of C_ds x S_sun)
ann() { "$L" timestep "$1" suns.lmx -o - | "$L" sum --over cols - --to ascii -o - | sed '1,/^$/d' | awk 'NF { print $2 }'; }
# errors WINDOW.rad TAG POINTS: C_ds through WINDOW.rad at 4 .. 256 directions
# against 1024 (POINTS: 16 points a direction on BSDF surfaces, 0 none)
errors() {
    "$L" trace -q --sensors "$R/grid.pts" --suns suns.lmx --samples 1024 -o "cds$2"1024.lmx \
        "$R/room.mat" "$R/room.rad" "$1" "$R/outside.rad"
    ann "cds$2"1024.lmx > "a$2"1024.txt
    for n in 4 16 64 256; do
        t0=$(date +%s.%N)
        "$L" trace -q --sensors "$R/grid.pts" --suns suns.lmx --samples $n -o "cds$2$n".lmx \
            "$R/room.mat" "$R/room.rad" "$1" "$R/outside.rad"
        t1=$(date +%s.%N)
        ann "cds$2$n".lmx > "a$2$n".txt
        paste "a$2$n".txt "a$2"1024.txt | awk -v n=$n -v p=$(($3 * n)) -v t="$(echo "$t0 $t1" | awk '{ print $2 - $1 }')" \
            '$2 > 0 { d = $1 / $2 - 1; if (d < 0) d = -d; if (d > m) m = d; s += d; k++ }
             END { printf "  %4d directions%s: %6.2f s, max rel error %.2e, mean %.2e\n", n,
                       (p ? sprintf(" (%5d points)", p) : ""), t, m, s / k }'
    done
}
echo "C_ds error against directions a disc (annual direct sun per sensor, against 1024):"
errors glass.rad g 0
# through a BSDF window (../shared's venetian blind, else lumx's clear pane
# as a Klems BSDF): the sun spread into the bins over a net of 16 points a
# disc direction on the window, against 1024 directions (16384 points)
X=$here/../../shared/data/frads/blinds30.xml
[ -f "$X" ] || { "$L" bsdf -q --glazing 0.7 --xml pane.xml tpane.lmx; X=$W/pane.xml; }
printf 'void BSDF sh 6 0 %s 0 0 1 . 0 0\nsh polygon pane 0 0 12  0.5 0 1   0.5 0 2   3.5 0 2   3.5 0 1\n' "$X" > bsdfwin.rad
echo "C_ds through the BSDF $(basename "$X") (annual direct sun per sensor, against 1024 directions):"
errors bsdfwin.rad b 16
if command -v rcontrib > /dev/null && command -v gendaymtx > /dev/null && command -v oconv > /dev/null; then
    gendaymtx -n -D sunsD.rad -M sunsD.mod "$WEA" 2> /dev/null
    oconv "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" sunsD.rad > s.oct
    echo "Radiance, rcontrib -I+ -ab 0 -dj 0, one source per sun:"
    t rcontrib -I+ -h -ab 0 -dj 0 -lw 1e-9 -faa -M sunsD.mod s.oct < "$R/grid.pts" > rc.txt
    awk '/^void light/ { getline; getline; getline; print ($2 > 0) }' sunsD.rad > lit.txt
    "$L" convert --to ascii cds.lmx - | sed '1,/^$/d' | awk 'NF' > ours.txt
    awk 'FILENAME == ARGV[1] { lit[NR] = $1; next }
        FILENAME == ARGV[2] { k = 0; for (j = 1; j <= NF / 3; j++) if (lit[j]) { k++; rv[FNR, k] = $(3 * j - 1) }; nk = k; next }
        { for (k = 1; k <= nk; k++) { a = rv[FNR, k]; b = $(3 * k - 1); if (a > 0 || b > 0) { n++
            if ((a > 0) != (b > 0)) one++; else { d = (b - a) / a; if (d < 0) d = -d; if (d < 1e-3) { ok++; if (d > mx) mx = d } else off++ } } } }
        END { printf "C_ds against rcontrib: %d sensor-suns lit, %d on one side only, %d within 0.1 %% (max %.2e), %d beyond\n", n, one, ok, mx, off }' \
        lit.txt rc.txt ours.txt
else
    echo "Radiance is not on PATH: no comparison"
fi
