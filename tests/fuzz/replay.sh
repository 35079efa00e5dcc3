#!/bin/sh
# SPDX-License-Identifier: MIT
# Every fuzz target (tests/fuzz/fuzz_*.c, linked with replay.c instead of
# libFuzzer by `make check`) runs once on every file in fixtures/ and on its
# seeds in tests/fuzz/seeds/<name>/.  The fixtures hold the reproducers of
# the crashes fuzzing found, so this is their regression test, in the normal
# suite (and under the sanitizers and valgrind).
set -u
: "${BUILDDIR:?}" "${SRCDIR:?}" "${FIXTURES:?}"
fails=0 n=0
for src in "$SRCDIR"/tests/fuzz/fuzz_*.c; do
    name=$(basename "$src" .c)
    bin=$BUILDDIR/tests/fuzz/${name}_replay
    if [ ! -x "$bin" ]; then
        echo "FAIL: $name: no replay binary ($bin); make check builds them"
        fails=$((fails + 1))
        continue
    fi
    set -- "$FIXTURES"
    [ -d "$SRCDIR/tests/fuzz/seeds/$name" ] && set -- "$@" "$SRCDIR/tests/fuzz/seeds/$name"
    out=$(${REPLAY_WRAPPER:-} "$bin" "$@" 2>&1)
    st=$?
    n=$((n + 1))
    if [ $st != 0 ]; then
        echo "FAIL: $name (exit $st):"
        printf '%s\n' "$out" | tail -20
        fails=$((fails + 1))
    else
        printf '%s\n' "$out" | tail -1
    fi
done
echo "fuzz replay: $n targets, $fails failed"
[ $fails = 0 ]
