#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of lumx trace on the reference room ($SHARED/reference/room1):
# samples -> seconds -> error against a converged lumx run (>= 100x the
# largest sample count), for D, sensor V and image V, next-event estimation
# against blind sampling (--no-nee) at equal wall time, and rays per second
# per core.
#
#   bench/bench_trace.sh [LUMX]        full run (about 15 minutes on 2 cores)
#   QUICK=1 bench/bench_trace.sh       a short run (smaller counts, 64x64 image)
#
# Errors against the converged run (bench/trace_err.c, compiled on the fly):
#   global  sqrt(sum (a-b)^2 / sum b^2) over all values (bright elements weigh most)
#   row     RMS over rows of the relative error of each row vector (every sensor
#           or pixel counts the same, as one sees noise in an image)
# "est." is the tracer's own estimate (meta.trace.rms_error, absolute); abs.rms
# the measured absolute RMS.  Times are wall times: compare ratios within a run.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-${LUMX:-$here/../build/lumx}}
L=$(cd "$(dirname "$L")" && pwd)/$(basename "$L")
SHARED=${SHARED:-$here/../../shared}
S=$SHARED/reference/room1
if [ ! -d "$S/scene" ]; then
    echo "bench_trace: $S not found (set SHARED)" >&2
    exit 77
fi
THREADS=${THREADS:-2}
QUICK=${QUICK:-0}
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-bench-trace.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$S/scene"
D_SCENE="ground.mat ground.rad sky_glow.rad window.rad"
V_SCENE="room.mat room.rad southwall.rad windowglow.rad"
if [ "$QUICK" = 1 ]; then
    D_N="64 256 1024"; D_CONV=102400
    V_N="256 1024 4096"; V_CONV=409600
    I_RES=64x64; I_N="4 16 64"; I_CONV=6400
else
    D_N="64 128 256 512 1024"; D_CONV=102400
    V_N="256 1024 4096 16384"; V_CONV=1638400
    I_RES=256x256; I_N="4 8 16"; I_CONV=1600
fi

# run NAME ARGS...: trace, leave NAME.lmx; prints "seconds rays Mrays/s"
run() {
    name=$1
    shift
    "$L" trace --threads "$THREADS" "$@" -o "$work/$name.lmx" 2> "$work/$name.err" ||
        { cat "$work/$name.err" >&2; exit 1; }
    sed -n 's/.*, \([0-9.]*\) s, \([0-9.e+]*\) rays (\([0-9.e+]*\) Mrays\/s).*/\1 \2 \3/p' \
        "$work/$name.err" | head -1
}
${CC:-cc} -O2 -o "$work/trace_err" "$here/trace_err.c" -lm
# errs A B: "global row rowsum" relative errors of A against B
errs() {
    "$L" convert --to float "$1" "$work/ea.mtx" && "$L" convert --to float "$2" "$work/eb.mtx" &&
        "$work/trace_err" "$work/ea.mtx" "$work/eb.mtx"
}
relrms() { errs "$1" "$2" | awk '{print $1}'; }
rowrel() { errs "$1" "$2" | awk '{print $2}'; }
absrms() { # measured absolute RMS over all values of A - B
    "$L" convert --to ascii "$1" - | awk 'h{for(i=1;i<=NF;i++) print $i} /^$/{h=1}' > "$work/a.txt"
    "$L" convert --to ascii "$2" - | awk 'h{for(i=1;i<=NF;i++) print $i} /^$/{h=1}' |
        paste -d' ' - "$work/a.txt" | awk '{d=$1-$2; s+=d*d; n++} END{printf "%.3g", sqrt(s/n)}'
}
est() { "$L" info "$1" | awk '/meta.trace.rms_error/{print $2}'; }

echo "lumx trace benchmark: reference room ($S), $THREADS threads, $(date -u +%Y-%m-%d)"
echo
echo "== D (window -> sky MF:4), 145 x 2306; converged: $D_CONV samples per bin"
run dconv --daylight --window window_glazing --mf 4 --samples $D_CONV -q $D_SCENE > /dev/null
printf '%8s %9s %9s %10s %10s %10s\n' samples seconds Mrays/s global abs.rms est.
for n in $D_N; do
    set -- $(run d$n --daylight --window window_glazing --mf 4 --samples $n $D_SCENE)
    printf '%8s %9s %9s %10s %10s %10s\n' "$n" "$1" "$3" "$(relrms "$work/d$n.lmx" "$work/dconv.lmx")" \
        "$(absrms "$work/d$n.lmx" "$work/dconv.lmx")" "$(est "$work/d$n.lmx")"
done
printf '%8s %9s %9s %10s %10s\n' "Radiance" "~21 (*)" "" \
    "$(relrms "$S/matrices/window_mf4_nr.dmx" "$work/dconv.lmx")" \
    "$(absrms "$S/matrices/window_mf4_nr.dmx" "$work/dconv.lmx")"
echo "(*) genklemsamp -c 1000 | rcontrib -ab 1 -ad 350, as $S/README.md reports; find the"
echo "    lumx row of equal error above and divide."
echo
echo "== V, 6 sensors x 145; converged: $V_CONV samples per sensor; --no-nee at equal time"
run vconv --sensors photocells.pts --window windowglow --samples $V_CONV -q $V_SCENE > /dev/null
printf '%8s %8s %8s %8s %8s %9s | %7s %8s %8s %6s %6s\n' samples seconds Mrays/s global row est. \
    "no-nee" global row ratio ratio
for n in $V_N; do
    set -- $(run v$n --sensors photocells.pts --window windowglow --samples $n $V_SCENE)
    t=$(awk -v t="$1" 'BEGIN { printf "%.3f", t < 0.01 ? 0.01 : t }') # --time needs > 0
    set -- $t $3 $(errs "$work/v$n.lmx" "$work/vconv.lmx")
    run b$n --no-nee --sensors photocells.pts --window windowglow --samples 16 --time "$t" \
        $V_SCENE > /dev/null
    eb=$(errs "$work/b$n.lmx" "$work/vconv.lmx")
    nb=$("$L" info "$work/b$n.lmx" | awk '/meta.trace.samples/{print $2}')
    printf '%8s %8s %8s %8s %8s %9s | %7s %8s %8s %6s %6s\n' "$n" "$1" "$2" "$3" "$4" \
        "$(est "$work/v$n.lmx")" "$nb" $(echo $eb | awk '{print $1, $2}') \
        "$(echo $eb | awk -v a="$3" '{printf "%.1f", $1/a}')" \
        "$(echo $eb | awk -v a="$4" '{printf "%.1f", $2/a}')"
done
echo
echo "== V, image $I_RES of room.vf x 145 (4 batches); converged: $I_CONV samples per pixel;"
echo "   --no-nee at equal time"
run iconv --batches 4 --view room.vf --res $I_RES --window windowglow --samples $I_CONV -q $V_SCENE > /dev/null
printf '%8s %8s %8s %8s %8s %9s | %7s %8s %8s %6s %6s\n' samples seconds Mrays/s global row est. \
    "no-nee" global row ratio ratio
for n in $I_N; do
    set -- $(run i$n --batches 4 --view room.vf --res $I_RES --window windowglow --samples $n $V_SCENE)
    t=$(awk -v t="$1" 'BEGIN { printf "%.3f", t < 0.01 ? 0.01 : t }') # --time needs > 0
    set -- $t $3 $(errs "$work/i$n.lmx" "$work/iconv.lmx")
    run j$n --no-nee --batches 4 --view room.vf --res $I_RES --window windowglow --samples 4 --time "$t" \
        $V_SCENE > /dev/null
    eb=$(errs "$work/j$n.lmx" "$work/iconv.lmx")
    nb=$("$L" info "$work/j$n.lmx" | awk '/meta.trace.samples/{print $2}')
    printf '%8s %8s %8s %8s %8s %9s | %7s %8s %8s %6s %6s\n' "$n" "$1" "$2" "$3" "$4" \
        "$(est "$work/i$n.lmx")" "$nb" $(echo $eb | awk '{print $1, $2}') \
        "$(echo $eb | awk -v a="$3" '{printf "%.1f", $1/a}')" \
        "$(echo $eb | awk -v a="$4" '{printf "%.1f", $2/a}')"
done
echo
echo "== rays per second per core (--threads 1)"
THREADS=1
set -- $(run r1 --daylight --window window_glazing --mf 4 --samples 1024 $D_SCENE)
echo "D 1024 samples: $1 s, $3 Mrays/s"
set -- $(run r2 --sensors photocells.pts --window windowglow --samples 16384 $V_SCENE)
echo "V sensors 16384 samples: $1 s, $3 Mrays/s"
