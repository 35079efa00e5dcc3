#!/bin/sh
# SPDX-License-Identifier: MIT
# A rank that dies fails the job: no output, the finished parts kept beside
# it; --resume (with any number of ranks) computes only what is missing and
# gives the bytes of an uninterrupted run.  A damaged part is recomputed; a
# changed input is not resumed.
. "$SRCDIR/tests/mpi/mpi_lib.sh"

g() { "$LUMX" gen --no-history "$@"; }
g --shape 3000x145 --seed 1 --zero-rows 0.2 V.lmx
g --shape 145x145 --seed 2 --range 0:0.01 T.lmx
g --shape 145x146 --seed 3 D.lmx
g --shape 146x1000 --seed 4 --night S.lmx
mkdir one run
(cd one && "$LUMX" timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx &&
    "$LUMX" timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.mtx) || bad "one process"

# die: rank 1 aborts (SIGABRT) after finishing 2 units
kill_run() { # NP NAME [args]
    np=$1 name=$2
    shift 2
    (cd run && rm -f "$name" && LUMX_MPI_DIE_AFTER=2 $MPIRUN "$np" "$LUMX" "$@" >../err.txt 2>&1)
    rc=$?
    if [ $rc != 0 ] && [ ! -e "run/$name" ] && [ -d "run/.$name.lumx-work" ] &&
        grep -q 'signal 6' err.txt; then
        ok "rank 1 died: exit $rc, no $name, parts kept, mpirun names the rank"
    else bad "killed run: exit $rc"; cat err.txt; fi
    ls run/.$name.lumx-work/ | grep -q 'part-1-0' || bad "no part of rank 0"
}
resume_run() { # NP NAME [args]
    np=$1 name=$2
    shift 2
    (cd run && $MPIRUN "$np" "$LUMX" "$@") || { bad "resume -np $np: $*"; return; }
    if cmp -s "one/$name" "run/$name" && [ ! -d "run/.$name.lumx-work" ]; then
        ok "resumed on $np ranks: bytes identical, work directory removed"
    else bad "resumed on $np ranks: $name differs or work directory left"; fi
}

kill_run 3 out.lmx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
resume_run 2 out.lmx timestep --resume ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
kill_run 2 out.mtx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.mtx
resume_run 3 out.mtx timestep --resume ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.mtx

# resuming reuses the finished units (rank report with -v)
kill_run 2 out.lmx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
(cd run && $MPIRUN 2 "$LUMX" timestep -v --resume ../V.lmx ../T.lmx ../D.lmx ../S.lmx \
    -o out.lmx) >log.txt 2>&1 || bad "resume -v"
resumed=$(sed -n 's/.*units (\([0-9]*\) resumed).*/\1/p' log.txt | head -1)
if [ "${resumed:-0}" -ge 2 ]; then ok "$resumed units were not recomputed"
else bad "resumed units: ${resumed:-none}"; cat log.txt; fi

# a damaged part record is found by its checksum and recomputed
kill_run 2 out.lmx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
p=run/.out.lmx.lumx-work/part-1-0
printf 'X' | dd of="$p" bs=1 seek=100 conv=notrunc 2>/dev/null
resume_run 2 out.lmx timestep --resume ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx

# a changed input is another job: refused, the parts untouched
kill_run 2 out.lmx timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx
sleep 1
g --shape 146x1000 --seed 9 --night S.lmx
(cd run && $MPIRUN 2 "$LUMX" timestep --resume ../V.lmx ../T.lmx ../D.lmx ../S.lmx \
    -o out.lmx) >err.txt 2>&1
if [ $? != 0 ] && grep -q 'belongs to another job' err.txt && [ ! -e run/out.lmx ]; then
    ok "a changed input is not resumed"
else bad "changed input was resumed"; cat err.txt; fi
# without --resume the old parts are discarded and the job starts afresh
(cd run && $MPIRUN 2 "$LUMX" timestep ../V.lmx ../T.lmx ../D.lmx ../S.lmx -o out.lmx) &&
    [ ! -d run/.out.lmx.lumx-work ] && ok "a fresh run replaces stale parts" ||
    bad "fresh run after stale parts"
finish
