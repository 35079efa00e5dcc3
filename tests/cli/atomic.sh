#!/bin/sh
# SPDX-License-Identifier: MIT
# Outputs appear under their name only when complete: an interrupted or
# failed write leaves neither a partial file nor a temporary, and the file
# that was there before is untouched.
set -u
: "${LUMX:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-atomic.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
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

# an unwritable directory: message, exit 1, nothing created
mkdir ro && chmod 555 ro
if [ "$(id -u)" != 0 ]; then
    "$LUMX" gen --shape 2x2 ro/x.lmx 2> err
    [ $? = 1 ] || fail "read-only dir: exit"
    [ -z "$(ls -A ro)" ] || fail "read-only dir: something was created"
fi

[ $fails = 0 ] || exit 1
echo "atomic outputs: ok"
