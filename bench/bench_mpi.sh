#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of lumx on MPI ranks (issue 9): the out-of-core image product
#   V 65536x145 . T 145x145 . D 145x2306 . S 2306x8760   (3 components, float)
# with an annual sky whose night columns are zero (--night), output as LMX,
# on this machine: 1 rank x 1 thread, 1 rank x 2 threads, 2 ranks x 1 thread,
# side by side in one run.  Reports wall time, each rank's share of the work
# and the bytes it moved (its rows of V read, parts written, the merge on
# rank 0), and checks that 2 ranks give the bytes of 1 process.
#   bench/bench_mpi.sh [path/to/lumx built with MPI]
# The model these numbers feed is bench/mpi_model.md.
# Needs about 15 GB of disk in $BENCH_DIR (inputs 0.3 GB, outputs and parts).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build-mpi/lumx}
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-mpi}
ROWS=${BENCH_ROWS:-65536}
mkdir -p "$W"
cd "$W"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_hwloc_base_binding_policy=none

gen() { [ -f "$2" ] || "$L" gen --no-history --shape "$1" --seed "$3" --range "${4:-0:1}" $5 --to float "$2"; }
gen "${ROWS}x145" V.mtx 6 0:1 ""
gen 145x145 T.mtx 2 0:0.01 ""
gen 145x2306 D.mtx 3 0:1 ""
gen 2306x8760 S.mtx 4 0:1 --night

secs() { # seconds of a command (wall)
    t0=$(date +%s.%N)
    "$@"
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }'
}
echo "lumx: $("$L" --version | head -1); $(nproc) cores; $ROWS rows of V; $(mpirun --version | head -1)"
rm -rf one two && mkdir one two
# the same command line in both (the header's history is the command)
t11=$(cd one && secs "$L" timestep -v --threads 1 ../V.mtx ../T.mtx ../D.mtx ../S.mtx -o img.lmx 2>../one.log)
t12=$(cd one && secs "$L" timestep --threads 2 ../V.mtx ../T.mtx ../D.mtx ../S.mtx -o img2.lmx)
rm -f one/img2.lmx
t21=$(cd two && secs mpirun -np 2 "$L" timestep -v --threads 1 ../V.mtx ../T.mtx ../D.mtx ../S.mtx -o img.lmx 2>../two.log)
out=$(wc -c < one/img.lmx)
if cmp -s one/img.lmx two/img.lmx; then same="identical"; else same="DIFFERENT"; fi
raw=$(awk -v r="$ROWS" 'BEGIN { printf "%.0f", r * 8760 * 3 * 4 }')
echo
echo "V.T.D.S -> LMX, $ROWS x 8760 x 3 ($raw raw bytes, $out as LMX), night columns zero:"
printf '  1 rank  x 1 thread : %7.2f s\n' "$t11"
printf '  1 rank  x 2 threads: %7.2f s   (%.2fx)\n' "$t12" "$(awk -v a="$t11" -v b="$t12" 'BEGIN{print a/b}')"
printf '  2 ranks x 1 thread : %7.2f s   (%.2fx)   output bytes %s to 1 rank\n' "$t21" \
    "$(awk -v a="$t11" -v b="$t21" 'BEGIN{print a/b}')" "$same"
echo "  per rank (from -v):"
grep 'rank [0-9] of' two.log | sed 's/^lumx timestep: /    /'
grep 'order' one.log | sed 's/^lumx timestep: /  1 process: /'
echo "  the fair comparison on 2 cores is 2 ranks x 1 thread against 1 rank x 2 threads"
rm -rf one two
