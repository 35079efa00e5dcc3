#!/bin/sh
# SPDX-License-Identifier: MIT
# Outputs appear under their name only when complete: an interrupted or
# failed write leaves neither a partial file nor a temporary, and the file
# that was there before is untouched.
set -u
: "${LUMX:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-atomic.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

for sig in INT TERM; do
    echo previous > out.lmx
    # slow on purpose: high zstd level, one thread
    "$LUMX" gen --shape 3000x8760 --level 19 --threads 1 out.lmx &
    pid=$!
    sleep 1
    kill -$sig $pid
    wait $pid
    st=$?
    [ $st -gt 128 ] || fail "SIG$sig: exit status $st, expected death by the signal"
    [ "$(cat out.lmx)" = previous ] || fail "SIG$sig: previous out.lmx was replaced"
    left=$(ls -A | grep -v '^out.lmx$' || true)
    [ -z "$left" ] || fail "SIG$sig: left behind: $left"
done

# a full disk: message, exit 1
"$LUMX" gen --shape 100x100 --to float /dev/full 2> err
st=$?
[ $st = 1 ] || fail "/dev/full: exit $st"
grep -q 'No space left on device' err || fail "/dev/full: message: $(cat err)"

# An unwritable directory: a message naming the file, exit 1, nothing
# created, and the file already there (which the user could overwrite in
# place) untouched.  Root writes anywhere (CAP_DAC_OVERRIDE), and CI runs as
# root: then lumx runs as nobody (setpriv), or else as root without the
# capabilities that bypass permissions.  When neither is possible the test
# ends in a loud SKIP (after all the other checks have passed).
mkdir ro
echo previous > ro/x.lmx
chmod 666 ro/x.lmx
chmod 555 ro
skip=
if [ "$(id -u)" != 0 ]; then
    unpriv() { "$@"; }
else
    # nobody must reach the work directory (mktemp made it 700)
    chmod 755 "$work"
    if command -v setpriv > /dev/null 2>&1 &&
        setpriv --reuid=65534 --regid=65534 --clear-groups "$LUMX" --version > /dev/null 2>&1; then
        unpriv() { setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; }
        how="as nobody (setpriv)"
    elif command -v setpriv > /dev/null 2>&1 &&
        setpriv --bounding-set=-dac_override,-dac_read_search true 2> /dev/null; then
        unpriv() { setpriv --bounding-set=-dac_override,-dac_read_search "$@"; }
        how="as root without CAP_DAC_OVERRIDE (setpriv)"
    else
        skip="running as root, and neither setpriv --reuid nor --bounding-set works here"
    fi
fi
# the mechanism must really take the permission away, else the check proves nothing
if [ -z "$skip" ] && unpriv sh -c 'echo x > ro/probe' 2> /dev/null; then
    rm -f ro/probe
    skip="ro/ is writable even ${how:-unprivileged}"
fi
if [ -z "$skip" ]; then
    unpriv "$LUMX" gen --shape 2x2 ro/x.lmx 2> err
    st=$?
    [ $st = 1 ] || fail "read-only dir ${how:-}: exit $st, expected 1"
    grep -q 'ro/x.lmx.*Permission denied' err || fail "read-only dir: message: $(cat err)"
    [ "$(cat ro/x.lmx)" = previous ] || fail "read-only dir: the previous ro/x.lmx was replaced"
    left=$(ls -A ro | grep -v -x x.lmx || true)
    [ -z "$left" ] || fail "read-only dir: created $left"
fi
chmod 755 ro

[ $fails = 0 ] || exit 1
if [ -n "$skip" ]; then
    echo "SKIP: the unwritable-directory case: $skip (the other checks passed)"
    exit 77
fi
echo "atomic outputs: ok${how:+ (unwritable directory $how)}"
