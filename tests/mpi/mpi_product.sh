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
g --shape 146x2000 --seed 4 --night --rows 'sky mf=1 ground=first' --units radiance S.lmx
g --shape 40x146 --seed 5 DC.lmx
g --shape 146x8760 --seed 6 --night --to float S.mtx
g --shape 1300x145 --seed 7 --range -1:1 --to float Vs.mtx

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
# and --threads does not change the values (the header records the command)
if "$LUMX" cmp -q --exact one/t.lmx one/out.lmx; then ok "threads 2 in 3 ranks = 1 process"
else bad "values with --threads 2 differ"; fi

# a product held whole (few rows of V, four operands) is computed by rank 0
g --shape 30x145 --seed 8 Vf.lmx
same 3 held.lmx timestep ../Vf.lmx ../T.lmx ../D.lmx ../S.lmx -o held.lmx
# commands that are not MPI-aware run once, on rank 0
(cd np3 && $MPIRUN 3 "$LUMX" convert ../one/out.lmx conv.mtx) && cmp -s np3/conv.mtx np3/conv.mtx &&
    "$LUMX" cmp -q --exact np3/conv.mtx one/out.lmx && ok "convert under mpirun: rank 0 alone" ||
    bad "convert under mpirun"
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
