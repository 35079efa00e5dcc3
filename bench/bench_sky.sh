#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of lumx sky (issue 4): the annual sky matrix of 8760 hours at
# MF:4 (2306 x 8760 x 3), from the Oakland EPW in ../shared/ (or, without
# it, a generated TMY-like EPW of the same size).
#   bench/bench_sky.sh [path/to/lumx]
# Reports, side by side in one run (best of 3, page cache warm): wall time
# and peak RSS with all threads and with one, for LMX output, Radiance float
# output to a file and to /dev/null, and the Perez evaluation alone (-u with
# --tile 1x1 would time writing; the sky-only LMX to /dev/null is the
# closest to "compute only").  Timings are ratios against the 1-thread run
# of the same command in the same run; gendaymtx is not needed.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
L=$(cd "$(dirname "$L")" && pwd)/$(basename "$L")
[ -x "$L" ] || { echo "no lumx at $L" >&2; exit 2; }
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-sky}
mkdir -p "$W"
cc -O2 -o "$W/peakrss" "$here/peakrss.c"
P=$W/peakrss
cd "$W"
EPW=$here/../../shared/data/frads/USA_CA_Oakland.Intl.AP.724930_TMY3.epw
if [ ! -f "$EPW" ]; then
    EPW=$W/gen.epw
    awk 'BEGIN {
        print "LOCATION,Gen,ST,XYZ,TMY3,1,37.72,-122.22,-8.0,2.0"
        print "DESIGN CONDITIONS,0"; print "TYPICAL/EXTREME PERIODS,0"; print "GROUND TEMPERATURES,0"
        print "HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0"; print "COMMENTS 1,generated"; print "COMMENTS 2,"
        print "DATA PERIODS,1,1,Data,Sunday, 1/ 1,12/31"
        split("31 28 31 30 31 30 31 31 30 31 30 31", md, " "); srand(4)
        for (m = 1; m <= 12; m++) for (d = 1; d <= md[m]; d++) for (h = 1; h <= 24; h++) {
            x = sin((h - 6.5) * 3.14159 / 13); c = rand()
            dni = x > 0 ? int(850 * x * c) : 0; dhi = x > 0 ? int(60 + 200 * x * (1 - c)) : 0
            printf "1999,%d,%d,%d,0,?9?9?9?9E0?9?9,15.0,%.1f,80,101000,0,0,300,0,%d,%d,0,0,0,0,250,2.0,5,5,20.0,77777,9,999999999,100,0.1,0,88,0.2,0,1\n", m, d, h, 5 + 10 * rand(), dni, dhi
        } }' > "$EPW"
    echo "(../shared/ absent: a generated 8760-hour EPW)"
fi

best() { # best wall time and its peak RSS of 3 runs of "$@"
    b= r=
    for _ in 1 2 3; do
        o=$("$P" "$@" 2>&1 >/dev/null | sed -n 's/^peakrss: \([0-9.]*\) s \([0-9.]*\) MiB/\1 \2/p')
        t=${o% *} m=${o#* }
        if [ -z "$b" ] || awk -v a="$t" -v b="$b" 'BEGIN { exit !(a < b) }'; then b=$t r=$m; fi
    done
    echo "$b $r"
}
N=$(nproc)
echo "lumx: $("$L" --version | head -1); $N cores; MF 4, 8760 hours: 2306 x 8760 x 3"
row() { # label, then the command (with THREADS where --threads goes)
    label=$1; shift
    set -- "$@"
    sh -c "$(echo "$*" | sed "s/THREADS/1/")" || { echo "FAILED: $*" >&2; exit 1; }
    a=$(best sh -c "$(echo "$*" | sed "s/THREADS/$N/")")
    o=$(best sh -c "$(echo "$*" | sed "s/THREADS/1/")")
    awk -v l="$label" -v a="$a" -v o="$o" -v n="$N" 'BEGIN {
        split(a, A, " "); split(o, O, " ")
        printf "  %-34s %d threads %6.3f s %6.0f MiB | 1 thread %6.3f s %6.0f MiB | speed-up %.2fx\n",
            l, n, A[1], A[2], O[1], O[2], O[1] / A[1] }'
}
row "LMX to a file" "$L sky -q --threads THREADS -m 4 $EPW s.lmx"
row "Radiance float to a file" "$L sky -q --threads THREADS -m 4 $EPW s.smx"
row "Radiance float to /dev/null" "$L sky -q --threads THREADS -m 4 --to float $EPW - > /dev/null"
row "LMX, daylight only (-u)" "$L sky -q --threads THREADS -u -m 4 $EPW su.lmx"
row "LMX, banded tiles (2 evaluations)" "$L sky -q --threads THREADS --tile 256x1024 -m 4 $EPW sb.lmx"
"$L" cmp -q --exact s.lmx s.smx && "$L" cmp -q --exact s.lmx sb.lmx && echo "  (LMX, Radiance and banded outputs identical)"
ls -l s.lmx s.smx | awk '{ printf "  %s: %d bytes\n", $NF, $5 }'
rm -f s.lmx s.smx su.lmx sb.lmx
