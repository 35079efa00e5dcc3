#!/bin/sh
# SPDX-License-Identifier: MIT
# Out of memory at every allocation: each command below is run once to
# count its allocations, then once per allocation with that one failing —
# through the LD_PRELOAD shim faultmem.c (every malloc of the process:
# lumx's, zstd's, libc's) and through the library's LUMX_FAIL_ALLOC hook
# (lumx_malloc and friends; the only one usable under AddressSanitizer).
# Every run must either succeed with exactly the reference output, or fail
# with exit 1 and a message about memory, leaving no output or temporary and
# the previous output file untouched.  Never a crash, never a wrong result.
set -u
. "$SRCDIR/tests/fault/fi_lib.sh"

"$LUMX" gen --no-history --shape 40x300 --seed 3 --night in.lmx || exit 1
"$LUMX" convert --no-history in.lmx in.mtx || exit 1
"$LUMX" convert --no-history --to ascii in.lmx in.txt || exit 1
"$LUMX" gen --no-history --shape 40x300 --seed 4 in2.lmx || exit 1
KEEP="in.lmx in.mtx in.txt in2.lmx"
MEMPAT='out of memory|[Mm]emory|[Aa]llocat|worker thread|Resource temporarily'
survived=0 runs=0

# sweep NAME OUT CMD...: OUT is the output file the command writes ("-" when
# it writes only to stdout, which is then compared).  With $STDIN set, that
# file is piped into the command by cat, which the faults do not touch.
sweep() {
    name=$1 out=$2
    shift 2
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
            feed | FI_MALLOC_COUNT="$work/fm.count" LD_PRELOAD="$FM_SO" "$@" > /dev/null 2> err
            total=$(awk '{print $2}' fm.count 2>/dev/null)
            [ -n "$total" ] && [ "$total" -gt 0 ] || { fail "$name: the shim counted no allocation"; continue; }
        else
            # the hook counts lumx's allocations; past the last one the run succeeds
            total=4000
        fi
        n=1
        while [ $n -le "$total" ]; do
            echo previous > res
            [ "$out" = - ] || echo previous > "$out"
            rm -f fi.log
            if [ $mode = shim ]; then
                feed | FI_LOG="$work/fi.log" FI_MALLOC=$n LD_PRELOAD="$FM_SO" "$@" > res.out 2> err
                st=$?
            else
                feed | LUMX_FAIL_ALLOC=$n "$@" > res.out 2> err
                st=$?
            fi
            runs=$((runs + 1))
            ok=1
            if [ $st = 0 ]; then
                got=res.out
                [ "$out" = - ] || got=$out
                cmp -s "$got" ref.out || { ok=0; fail "$name: $mode alloc $n: exit 0 with a wrong result"; }
                # the hook: a success means no allocation was left to fail
                [ $mode = hook ] && n=$total
            elif [ $st = 1 ]; then
                grep -Eq "$MEMPAT" err || { ok=0; fail "$name: $mode alloc $n: message \"$(head -c 200 err)\""; }
                if [ "$out" != - ] && [ "$(cat "$out")" != previous ]; then
                    ok=0
                    fail "$name: $mode alloc $n: the previous $out was replaced"
                fi
            else
                ok=0
                fail "$name: $mode alloc $n: exit $st ($(head -c 200 err))"
            fi
            left=$(leftovers $KEEP ref.out res res.out "$out")
            [ -z "$left" ] || { ok=0; fail "$name: $mode alloc $n: left behind: $left"; }
            [ $ok = 1 ] && survived=$((survived + 1))
            n=$((n + 1))
        done
        [ $mode = hook ] && [ $st != 0 ] && fail "$name: the hook sweep never reached a clean run"
    done
    rm -f ref.out res res.out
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
sweep "cmp" - "$LUMX" cmp --rtol 1 in.lmx in2.lmx

checks=$runs
injected=$runs
echo "out-of-memory sweep: $runs runs, $survived survived"
finish "out-of-memory injection"
