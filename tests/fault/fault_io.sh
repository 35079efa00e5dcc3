#!/bin/sh
# SPDX-License-Identifier: MIT
# I/O faults injected under lumx with the LD_PRELOAD shim (faultinj.c):
# ENOSPC, EDQUOT, EFBIG and EIO from write, EIO from fsync, close, read and
# pread, EIO/EXDEV/ENOSPC/EACCES from rename, on every output format and on
# stdout.  Each must end in exit 1 with the system's message naming the
# file, no output and no temporary left, and the previous file under the
# output name untouched.  Interrupted (EINTR), would-block (EAGAIN) and short
# transfers must instead be retried and give the same bytes as a clean run.
set -u
. "$SRCDIR/tests/fault/fi_lib.sh"

# Inputs: a few MiB, so that outputs take at least three 1 MiB writes (with
# less, the @2/@3 faults would never be reached).
"$LUMX" gen --no-history --shape 200x1000 --seed 7 big.lmx || exit 1
"$LUMX" convert --no-history big.lmx big.mtx || exit 1
"$LUMX" convert --no-history --to ascii "$FIXTURES/ok-small.lmx" small.txt || exit 1
INPUTS="big.lmx big.mtx small.txt"

# Reference outputs, made by the same command lines without faults (the
# history line names the output, so it must be the same name).
mkref() { # OUT CMD...
    out=$1
    shift
    "$@" || { echo "FAIL: reference run $*"; exit 1; }
    mv "$out" "$out.ref"
}
for o in out.lmx out.mtx out.txt; do mkref $o "$LUMX" convert big.lmx $o; done
REFS="out.lmx.ref out.mtx.ref out.txt.ref"

# --- write: disk full from the start and midway, quota, file size, EIO --------
for o in out.lmx out.mtx out.txt; do
    for spec in ENOSPC ENOSPC@3+ EDQUOT@2+ EFBIG@2 EIO@2; do
        case $spec in
        ENOSPC*) pat='No space left on device' ;;
        EDQUOT*) pat='Disk quota exceeded' ;;
        EFBIG*) pat='File too large' ;;
        EIO*) pat='Input/output error' ;;
        esac
        echo previous > $o
        run_fi FI_WRITE=$spec FI_PATH=/.$o. -- "$LUMX" convert --threads 2 big.lmx $o
        expect_fail "write $spec -> $o" 1 "write failed: $pat" $o $o $INPUTS $REFS $o
    done
done
# the same from a generator and from a Radiance input
echo previous > out.lmx
run_fi FI_WRITE=ENOSPC@2+ FI_PATH=/.out.lmx. -- "$LUMX" gen --shape 600x1000 out.lmx
expect_fail "gen: write ENOSPC" 1 'No space left on device' out.lmx out.lmx $INPUTS $REFS out.lmx
echo previous > out.lmx
run_fi FI_WRITE=EIO@2 FI_PATH=/.out.lmx. -- "$LUMX" convert big.mtx out.lmx
expect_fail "convert float: write EIO" 1 'Input/output error' out.lmx out.lmx $INPUTS $REFS out.lmx

# --- retried transfers give identical bytes -------------------------------------
for o in out.lmx out.mtx out.txt; do
    for spec in EINTR@1 EINTR@3 EAGAIN@2 short:4093; do
        rm -f $o
        run_fi FI_WRITE=$spec FI_PATH=/.$o. -- "$LUMX" convert big.lmx $o
        expect_same "write $spec -> $o" $o $o.ref
        rm -f $o
    done
done

# --- fsync (only with --fsync), close, rename -----------------------------------
echo previous > out.lmx
run_fi FI_FSYNC=EIO FI_PATH=/.out.lmx. -- "$LUMX" convert --fsync big.lmx out.lmx
expect_fail "fsync EIO" 1 'fsync failed: Input/output error' out.lmx out.lmx $INPUTS $REFS out.lmx
run_fi FI_FSYNC=EIO FI_PATH=/.out.lmx. -- "$LUMX" convert big.lmx out.lmx
checks=$((checks + 1))
[ "$st" = 0 ] && [ "$(nfaults)" = 0 ] || fail "fsync without --fsync: exit $st, $(nfaults) fsync calls"
rm -f fi.count
run_fi FI_COUNT="$work/fi.count" -- "$LUMX" convert --fsync big.lmx out.lmx
checks=$((checks + 1))
grep -q '^fsync [1-9]' fi.count || fail "--fsync did not fsync: $(cat fi.count)"
rm -f out.lmx fi.count
for spec in EIO ENOSPC; do
    echo previous > out.mtx
    run_fi FI_CLOSE=$spec FI_PATH=/.out.mtx. -- "$LUMX" convert big.lmx out.mtx
    expect_fail "close $spec" 1 'close failed' out.mtx out.mtx $INPUTS $REFS out.mtx
done
for spec in EIO EXDEV ENOSPC EACCES; do
    echo previous > out.lmx
    run_fi FI_RENAME=$spec FI_PATH=/.out.lmx. -- "$LUMX" convert big.lmx out.lmx
    expect_fail "rename $spec" 1 'rename into place failed' out.lmx out.lmx $INPUTS $REFS out.lmx
done

# --- stdout: ENOSPC is reported, nothing claims success; EPIPE (the reader
# went away) stops lumx quietly, dead of SIGPIPE (141 in sh) as coreutils --
run_fi FI_WRITE=ENOSPC@2+ FI_PATH=/so.mtx -- sh -c "\"$LUMX\" convert big.lmx - > so.mtx"
expect_fail "stdout ENOSPC" 1 'write failed: No space left on device' stdout - $INPUTS $REFS so.mtx
run_fi FI_WRITE=EPIPE@1+ FI_PATH=/so.mtx -- sh -c "\"$LUMX\" convert --to ascii big.lmx - > so.mtx"
checks=$((checks + 1))
[ "$st" = 141 ] || fail "stdout EPIPE: exit $st, expected 141 (SIGPIPE) ($(head -c 300 err))"
[ ! -s err ] || fail "stdout EPIPE: a message where none belongs: $(head -c 300 err)"
n=$(nfaults)
[ "$n" -gt 0 ] || fail "stdout EPIPE: no fault was injected (the test proves nothing)"
injected=$((injected + n))
left=$(leftovers $INPUTS $REFS so.mtx)
[ -z "$left" ] || fail "stdout EPIPE: left behind: $left"
rm -f so.mtx

# --- inputs: read and pread errors, short and interrupted reads -----------------
for spec in "FI_READ=EIO@2 big.lmx" "FI_PREAD=EIO@1 big.lmx" "FI_READ=EIO@3 big.mtx" \
    "FI_READ=EIO@2 small.txt"; do
    set -- $spec
    echo previous > out.lmx
    run_fi $1 FI_PATH=/$2 -- "$LUMX" convert $2 out.lmx
    expect_fail "input $1 on $2" 1 'read failed: Input/output error' $2 out.lmx $INPUTS $REFS out.lmx
done
for f in big.lmx big.mtx small.txt; do
    "$LUMX" convert $f r.lmx && mv r.lmx r.ref || fail "reference convert $f"
    # small.txt is a few hundred bytes: cut its reads finer than that, and
    # across its numbers
    k=4097
    [ $f = small.txt ] && k=13
    specs="FI_READ=short:$k FI_READ=EINTR@2 FI_READ=EAGAIN@2"
    # LMX's end and index records (a few dozen bytes) are read by pread
    [ $f = big.lmx ] && specs="$specs FI_PREAD=short:7"
    for spec in $specs; do
        rm -f r.lmx
        run_fi $spec FI_PATH=/$f -- "$LUMX" convert $f r.lmx
        expect_same "$spec from $f" r.lmx r.ref
    done
    rm -f r.lmx
    # from a pipe, one byte at a time for the small file
    k=4097
    [ $f = small.txt ] && k=1
    rm -f r.lmx
    run_fi FI_READ=short:$k FI_PATH=pipe: -- sh -c "cat $f | \"$LUMX\" convert - r.lmx"
    checks=$((checks + 1))
    [ "$st" = 0 ] && "$LUMX" cmp --rtol 0 --atol 0 r.lmx r.ref > /dev/null ||
        fail "short:$k reads of $f from a pipe: exit $st $(head -c 200 err)"
    n=$(nfaults)
    [ "$n" -gt 0 ] || fail "short:$k reads of $f from a pipe: no read was cut (the test proves nothing)"
    injected=$((injected + n)) cut=$((cut + $(ncut)))
    echo "checked: short:$k reads of $f from a pipe: $n reads cut short, same values"
    rm -f r.lmx r.ref
done

finish "I/O fault injection"
