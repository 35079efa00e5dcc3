#!/bin/sh
# SPDX-License-Identifier: MIT
# Out of memory at every allocation: each command below is run once to
# count its allocations, then once per allocation with that one failing —
# through the LD_PRELOAD shim faultmem.c (every malloc of the process:
# lumx's, zstd's, libc's) and through the library's LUMX_FAIL_ALLOC hook
# (lumx_malloc and friends; the only one usable under AddressSanitizer).
# Every run must either succeed with exactly the reference output (an
# allocation whose failure lumx works around), or fail with exit 1 (2 for
# cmp, whose 1 means "differ", as cmp(1)'s) and a message about memory, leaving no output or temporary and the previous
# output file untouched.  Never a crash, never a wrong result.
#
# Every allocation is failed, not only those before the first run that
# survives one: each mode first counts the allocations of the command
# (the shim's FI_MALLOC_COUNT, the hook's LUMX_FAIL_ALLOC_LOG), then each
# run must report that its allocation was really failed (FI_LOG, the
# hook's log), else the run proved nothing and is a failure.
#
# OpenBLAS's allocations are spared (FI_MALLOC_SPARE): its small-matrix
# kernels (sgemm_small_kernel_*, chosen by the CPU) malloc a scratch buffer
# on each call and use it unchecked, so failing one crashes in OpenBLAS
# whatever lumx does.  How many were spared is printed.
#
# Every allocation of every command, in every build: 1164 runs, 48 s of CPU
# on a 2-core machine (under ASan the hook's 535 only, each about 2.5 times
# slower), so no sampling is needed.
set -u
. "$SRCDIR/tests/fault/fi_lib.sh"

"$LUMX" gen --no-history --shape 40x300 --seed 3 --night in.lmx || exit 1
"$LUMX" convert --no-history in.lmx in.mtx || exit 1
"$LUMX" convert --no-history --to ascii in.lmx in.txt || exit 1
"$LUMX" gen --no-history --shape 40x300 --seed 4 in2.lmx || exit 1
# the three-phase product's operands (small: the allocations do not depend
# on the size beyond the number of tiles and row blocks)
"$LUMX" gen --no-history --shape 100x145 --seed 1 --zero-rows 0.3 V.lmx || exit 1
"$LUMX" gen --no-history --shape 145x145 --seed 2 --range 0:0.01 T.lmx || exit 1
"$LUMX" gen --no-history --shape 145x146 --seed 3 D.lmx || exit 1
"$LUMX" gen --no-history --shape 146x200 --seed 4 --night S.lmx || exit 1
"$LUMX" gen --no-history --shape 40x146 --seed 5 DC.lmx || exit 1
"$LUMX" gen --no-history --shape 100x146 --seed 6 CDS.lmx || exit 1
KEEP="in.lmx in.mtx in.txt in2.lmx V.lmx T.lmx D.lmx S.lmx DC.lmx CDS.lmx"
MEMPAT='out of memory|[Mm]emory|[Aa]llocat|worker thread|Resource temporarily'
runs=0 survived=0 tolerated=0 ncmd=0

# sweep NAME OUT CMD...: OUT is the output file the command writes ("-" when
# it writes only to stdout, which is then compared).  With $STDIN set, that
# file is piped into the command by cat, which the faults do not touch.
# $FAILST: the status of a failure (1; cmp's is 2).
sweep() {
    name=$1 out=$2
    shift 2
    ncmd=$((ncmd + 1))
    # the reference, from the same command line
    if [ "$out" = - ]; then feed | "$@" > ref.out 2> err; else feed | "$@" 2> err && mv "$out" ref.out; fi ||
        { fail "$name: reference run failed: $(cat err)"; return; }
    for mode in shim hook; do
        if [ $mode = shim ]; then
            if [ $SANITIZED = 1 ]; then
                echo "SKIPPED: $name: malloc shim under a sanitizer build (the hook sweep runs)"
                continue
            fi
            rm -f fm.count
            feed | FI_MALLOC_COUNT="$work/fm.count" FI_MALLOC_SPARE=libopenblas LD_PRELOAD="$FM_SO" \
                "$@" > /dev/null 2> err
            total=$(awk '{print $2}' fm.count 2>/dev/null)
            nspared=$(awk '{print $4}' fm.count 2>/dev/null)
        else
            rm -f fa.log
            feed | LUMX_FAIL_ALLOC=1000000000 LUMX_FAIL_ALLOC_LOG="$work/fa.log" "$@" > /dev/null 2> err
            total=$(awk '$3 == "failed" && $4 == 0 {print $2}' fa.log 2>/dev/null)
            nspared=0
        fi
        [ -n "$total" ] && [ "$total" -gt 0 ] || { fail "$name: the $mode counted no allocation"; continue; }
        nrun=0 ninj=0 ntol=0
        n=0
        while [ $n -lt "$total" ]; do
            n=$((n + 1))
            echo previous > res
            [ "$out" = - ] || echo previous > "$out"
            rm -f fi.log fa.log
            if [ $mode = shim ]; then
                feed | FI_LOG="$work/fi.log" FI_MALLOC=$n FI_MALLOC_SPARE=libopenblas LD_PRELOAD="$FM_SO" \
                    "$@" > res.out 2> err
                st=$?
                hit=$(nfaults)
            else
                feed | LUMX_FAIL_ALLOC=$n LUMX_FAIL_ALLOC_LOG="$work/fa.log" "$@" > res.out 2> err
                st=$?
                hit=$(awk -v n=$n '$3 == "failed" && $4 == n {print 1}' fa.log 2>/dev/null)
            fi
            runs=$((runs + 1)) nrun=$((nrun + 1))
            ok=1
            if [ "${hit:-0}" = 1 ]; then
                ninj=$((ninj + 1))
            else
                ok=0
                fail "$name: $mode alloc $n of $total: no allocation was failed (the run proves nothing)"
            fi
            if [ $st = 0 ]; then
                got=res.out
                [ "$out" = - ] || got=$out
                if cmp -s "$got" ref.out; then
                    ntol=$((ntol + 1))
                else
                    ok=0
                    fail "$name: $mode alloc $n: exit 0 with a wrong result"
                fi
            elif [ $st = "${FAILST:-1}" ]; then
                grep -Eq "$MEMPAT" err || { ok=0; fail "$name: $mode alloc $n: message \"$(head -c 200 err)\""; }
                if [ "$out" != - ] && [ "$(cat "$out")" != previous ]; then
                    ok=0
                    fail "$name: $mode alloc $n: the previous $out was replaced"
                fi
            else
                ok=0
                fail "$name: $mode alloc $n: exit $st ($(head -c 200 err))"
            fi
            left=$(leftovers $KEEP ref.out res res.out fa.log "$out")
            # shellcheck disable=SC2086
            [ -z "$left" ] || { ok=0; fail "$name: $mode alloc $n: left behind: $left"; rm -f $left; }
            [ $ok = 1 ] && survived=$((survived + 1))
        done
        injected=$((injected + ninj)) tolerated=$((tolerated + ntol))
        sp=
        [ "${nspared:-0}" = 0 ] || sp=" (and $nspared of OpenBLAS spared)"
        echo "$name: $mode: $total allocations$sp, $nrun failed one at a time ($ninj really failed, $ntol worked around)"
    done
    rm -f ref.out res res.out fa.log
    [ "$out" = - ] || rm -f "$out"
}

STDIN=
feed() { if [ -n "$STDIN" ]; then cat "$STDIN"; else :; fi; }

sweep "convert lmx->float" out.mtx "$LUMX" convert in.lmx out.mtx
sweep "convert float->lmx, 2 threads" out.lmx "$LUMX" convert --threads 2 in.mtx out.lmx
sweep "convert ascii->lmx, retile" out.lmx "$LUMX" convert --tile 7x33 in.txt out.lmx
STDIN=in.lmx
sweep "convert lmx->ascii from a pipe" out.txt "$LUMX" convert --to ascii - out.txt
STDIN=
sweep "gen" out.lmx "$LUMX" gen --shape 30x200 --seed 5 out.lmx
sweep "info --stats" - "$LUMX" info --stats in.lmx
FAILST=2
sweep "cmp" - "$LUMX" cmp --rtol 1 in.lmx in2.lmx
FAILST=
sweep "timestep V.T.D.S" out.lmx "$LUMX" timestep V.lmx T.lmx D.lmx S.lmx -o out.lmx
sweep "timestep DC.S -> float" out.mtx "$LUMX" timestep DC.lmx S.lmx -o out.mtx
# the five-phase product's error paths (its parts' operands reused)
sweep "timestep five-phase" out.lmx "$LUMX" timestep V.lmx T.lmx D.lmx S.lmx V.lmx D.lmx S.lmx \
    CDS.lmx S.lmx -o out.lmx
sweep "sky from a WEA file" out.lmx "$LUMX" sky "$FIXTURES/ok-day.wea" out.lmx

checks=$runs
echo "out-of-memory sweep: $ncmd commands, $runs runs, $survived survived, $tolerated worked around"
finish "out-of-memory injection"
