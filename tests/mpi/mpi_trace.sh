#!/bin/sh
# SPDX-License-Identifier: MIT
# trace on 2 and 3 MPI ranks gives the bytes of one process: D (Klems bins
# dealt), sensor V (sensors dealt, few rows: one a unit), image V (pixels);
# the error estimates in the header too.  A rank that dies, then --resume.
. "$SRCDIR/tests/mpi/mpi_lib.sh"

printf 'void plastic gm 0 0 5 .2 .2 .2 0 0\ngm polygon ground 0 0 12 -1e3 -1e3 0 1e3 -1e3 0 1e3 1e3 0 -1e3 1e3 0\nvoid glow sg 0 0 4 1 1 1 0\nsg source sky 0 0 4 0 0 1 180\nvoid polygon win 0 0 12 .5 0 1 .5 0 2 3.5 0 2 3.5 0 1\n' > d.rad
printf 'void plastic w 0 0 5 .5 .5 .5 0 0\nvoid glow g 0 0 4 1 1 1 0\n!genbox w room 4 6 2.5 -i\ng polygon win 0 0 12 0.5 .001 1  0.5 .001 2  3.5 .001 2  3.5 .001 1\n' > s.rad
awk 'BEGIN { for (i = 0; i < 37; i++) printf "%.3f %.3f .8 0 0 1\n", 0.3 + (i % 6) * 0.6, 0.5 + int(i / 6) * 0.8 }' > p.pts

for np in 2 3; do
    same $np d.lmx trace -q --daylight --window win --samples 32 -o d.lmx ../d.rad
    same $np v.lmx trace -q --sensors ../p.pts --window g --samples 64 -o v.lmx ../s.rad
    same $np v.mtx trace -q --threads 2 --sensors ../p.pts --window g --samples 64 -o v.mtx ../s.rad
    same $np img.lmx trace -q --view '-vtv -vp 2 3 1.2 -vd 0 -1 0 -vh 60 -vv 45' --res 24x18 --window g --samples 4 -o img.lmx ../s.rad
done
# few sensors: traced per (sensor, batch) item
head -5 p.pts > p5.pts
same 3 v5.lmx trace -q --sensors ../p5.pts --window g --samples 64 -o v5.lmx ../s.rad
# the values do not depend on threads either: 2 threads in each rank give
# those of one thread in one process (the header records the command)
(cd one && "$LUMX" trace -q --threads 1 --sensors ../p.pts --window g --samples 64 -o v1.mtx ../s.rad) ||
    bad "one process, one thread"
for np in 2 3; do
    if "$LUMX" cmp -q --exact "np$np/v.mtx" one/v1.mtx; then ok "2 threads in $np ranks = 1 thread in 1 process"
    else bad "trace values with 2 threads in $np ranks differ from 1 thread in 1 process"; fi
done
# --target-error: rounds until the worst row is good enough; ranks agree
NODEAL="rounds until a target error keep no parts, so LUMX_MPI_DIE_AFTER never fires" \
    same 2 te.lmx trace -q --sensors ../p.pts --window g --samples 32 --target-error 0.2 -o te.lmx ../s.rad

# rank 1 dies after 2 units of sensors; resume on 3 ranks
mkdir -p run
(cd run && LUMX_MPI_DIE_AFTER=2 $MPIRUN 2 "$LUMX" trace -q --sensors ../p.pts --window g \
    --samples 64 -o v.lmx ../s.rad) >err.txt 2>&1
rc=$?
if [ $rc != 0 ] && [ ! -e run/v.lmx ] && [ -d run/.v.lmx.lumx-work ]; then
    ok "a dead rank fails the trace (exit $rc), no output, rows kept"
else bad "killed trace: exit $rc"; cat err.txt; fi
(cd run && $MPIRUN 3 "$LUMX" trace -q --resume --sensors ../p.pts --window g --samples 64 \
    -o v.lmx ../s.rad) || bad "resume"
if cmp -s one/v.lmx run/v.lmx && [ ! -d run/.v.lmx.lumx-work ]; then
    ok "resumed trace: bytes identical"
else bad "resumed trace differs"; fi
ls -a np2 np3 | grep -q 'lumx-work' && bad "a work directory was left" || ok "no work directory left"
finish
