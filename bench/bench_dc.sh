#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of two-phase daylight coefficients (issue 16): lumx trace
# --sensors --sky 4 through the glazing as modelled, 100 workplane sensors
# (a 10 x 10 grid over examples/room's floor at 0.8 m) behind a clear glass
# pane: error against run time, at 1024 to 65536 samples a sensor (the error
# is lumx's own estimate, the mean and largest relative standard error of a
# row sum over its batches).  Where Radiance is on PATH (rcontrib, oconv;
# RAYPATH set), also room1's recipe, rcontrib -I+ -ab 6 -ad 20000 -lw 1e-5
# -e MF:4 -f reinhart.cal -b rbin -m sky_glow over the same scene, timed
# (its error is not printed by rcontrib: ../shared/reference/room1's DC, made
# so, has 0.93 % a row sum, measured through the room's mirror symmetry by
# tests/cli/dc_ref.sh), and the speed-up at that error.
#   bench/bench_dc.sh [path/to/lumx]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
L=$(cd "$(dirname "$L")" && pwd)/$(basename "$L")
[ -x "$L" ] || { echo "no lumx at $L" >&2; exit 2; }
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-dc}
mkdir -p "$W"
cd "$W"
R=$here/../examples/room
. "$here/../examples/lib.sh"
glass_rad 0.7 > glass.rad
awk 'BEGIN { for (i = 0; i < 10; i++) for (j = 0; j < 10; j++) printf "%.2f %.2f 0.8 0 0 1\n", 0.2 + 0.4 * i, 0.3 + 0.6 * j }' > grid100.pts
now() { date +%s.%N; }
echo "samples   wall s   mean rel SE   max rel SE   (100 sensors x 2306 patches)"
best=
for n in 1024 4096 16384 65536; do
    t0=$(now)
    "$L" trace --sensors grid100.pts --window pane --sky 4 --samples $n -o dc$n.lmx \
        "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" 2> log$n.txt
    t1=$(now)
    awk -v n=$n -v t="$(echo "$t0 $t1" | awk '{ print $2 - $1 }')" '/row sums: relative/ {
            for (i = 1; i <= NF; i++) { if ($i == "relative") m = $(i + 1); if ($i == "max" || $i == "max;") x = $(i - 1) }
            printf "%7d %8.2f   %11s   %10s\n", n, t, m, x }' log$n.txt
    # the first run whose mean error is within Radiance's 0.93 %
    [ -z "$best" ] && awk '/row sums: relative/ { for (i = 1; i <= NF; i++) if ($i == "relative") exit !($(i + 1) < 0.0093) }' log$n.txt &&
        best="$n $(echo "$t0 $t1" | awk '{ print $2 - $1 }')"
done
[ -n "$best" ] && echo "lumx within Radiance's 0.93 % a row sum: $(echo "$best" | awk '{ printf "%d samples, %.2f s", $1, $2 }')"
if command -v rcontrib > /dev/null && command -v oconv > /dev/null; then
    oconv "$R/room.mat" "$R/room.rad" glass.rad "$R/outside.rad" > dc.oct
    t0=$(now)
    rcontrib -I+ -h -ab 6 -ad 20000 -lw 1e-5 -e MF:4 -f reinhart.cal -b rbin -bn Nrbins \
        -m sky_glow -faa dc.oct < grid100.pts > rc.txt
    t1=$(now)
    rt=$(echo "$t0 $t1" | awk '{ print $2 - $1 }')
    echo "rcontrib -ab 6 -ad 20000: $rt s"
    [ -n "$best" ] && echo "$best $rt" | awk '{ printf "speed-up at equal error: %.1fx\n", $3 / $2 }'
else
    echo "Radiance is not on PATH: no rcontrib run (room1's README: 2 s for its 6 sensors, -ab 6 -ad 20000, on 2 cores)"
fi
