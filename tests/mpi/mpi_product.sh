#!/bin/sh
# SPDX-License-Identifier: MIT
# timestep and matmul on 2 and 3 MPI ranks give the bytes of one process:
# LMX, Radiance float and double; image-like V (row blocks dealt), sensor-like
# DC (few rows: time-step column groups dealt), threads inside the ranks.
. "$SRCDIR/tests/mpi/mpi_lib.sh"

# operands beside the test (../ from one/ and npN/); generated, small
g() { "$LUMX" gen --no-history "$@"; }
g --shape 1500x145 --seed 1 --zero-rows 0.3 --rows 'pixel width=50 height=30' V.lmx
g --shape 145x145 --seed 2 --range 0:0.01 T.lmx
g --shape 145x146 --seed 3 --cols 'sky mf=1 ground=first' D.lmx
# S has fewer columns than V (and Vs) have rows, so that the cheapest order is
# V.(T.D.S) and V is streamed by row blocks, which are dealt; with more
# (2000), the order was ((V.(T.D)).S), held whole and computed by rank 0 alone
g --shape 146x1400 --seed 4 --night --rows 'sky mf=1 ground=first' --units radiance S.lmx
g --shape 40x146 --seed 5 DC.lmx
g --shape 146x8760 --seed 6 --night --to float S.mtx
g --shape 1600x145 --seed 7 --range -1:1 --to float Vs.mtx

for np in 2 3; do
    same $np out.lmx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
    same $np out.mtx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.mtx
    same $np outd.mtx timestep --to double ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o outd.mtx
    # few rows: one row block, its time-step columns dealt (night ones cost nothing)
    same $np dc.lmx timestep ../DC.lmx ../S.mtx -o dc.lmx
    same $np dc.mtx timestep ../DC.lmx ../S.mtx -o dc.mtx
    # matmul, a signed first operand (float64 calls), Radiance float inputs
    same $np mm.lmx matmul ../Vs.mtx ../T.lmx ../D.lmx ../S.lmx -o mm.lmx
    # tiles of another width, threads in each rank
    same $np t.lmx timestep --tile 256x300 --threads 2 ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o t.lmx
done
# and threads in the ranks do not change the values: those of one process on
# one thread (the header records the command, so values are compared)
(cd one && "$LUMX" timestep --threads 1 ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o t1.lmx) ||
    bad "one process, one thread"
for np in 2 3; do
    if "$LUMX" cmp -q --exact "np$np/t.lmx" one/t1.lmx; then ok "2 threads in $np ranks = 1 thread in 1 process"
    else bad "values with 2 threads in $np ranks differ from 1 thread in 1 process"; fi
done

# a product held whole (few rows of V, four operands) is computed by rank 0
g --shape 30x145 --seed 8 Vf.lmx
HELD=1 same 3 held.lmx timestep ../Vf.lmx ../T.lmx ../D.lmx ../S.lmx -o held.lmx
# commands that are not MPI-aware run once, on rank 0: the bytes of one
# process, and what they print is printed once
(cd one && "$LUMX" convert ../one/out.lmx conv.mtx) &&
    (cd np3 && $MPIRUN 3 "$LUMX" convert ../one/out.lmx conv.mtx) && cmp -s one/conv.mtx np3/conv.mtx &&
    ok "convert under mpirun: the bytes of one process" || bad "convert under mpirun"
k=$($MPIRUN 3 "$LUMX" info one/out.lmx 2> err.txt | grep -c '^dimensions:')
if [ "$k" = 1 ]; then ok "info under mpirun: printed once (rank 0 alone)"
else bad "info under mpirun: printed $k times"; cat err.txt; fi
# errors are agreed: every rank fails, exit 1, a message, no output
(cd np2 && $MPIRUN 2 "$LUMX" matmul ../V.lmx ../S.lmx -o bad.lmx) >err.txt 2>&1
rc=$?
if [ $rc != 0 ] && grep -q 'columns but operand' err.txt && [ ! -e np2/bad.lmx ]; then
    ok "a shape error fails the job (exit $rc), no output"
else bad "shape error: exit $rc"; cat err.txt; fi
(cd np2 && $MPIRUN 2 "$LUMX" timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o -) >err.txt 2>&1
if [ $? != 0 ] && grep -q 'must be a file' err.txt; then ok "stdout is refused under MPI"
else bad "stdout under MPI"; cat err.txt; fi
ls -a np2 np3 | grep -q 'lumx-work' && bad "a work directory was left" || ok "no work directory left"
finish
