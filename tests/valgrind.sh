#!/bin/sh
# SPDX-License-Identifier: MIT
# valgrind (memcheck) over the test suite: every data-driven CLI test
# (tests/cli/*.tst, each lumx invocation under valgrind), the cmocka unit
# tests, and every fuzz target replaying fixtures/.  Run it after any change
# to a reader:
#
#   tests/valgrind.sh [BUILDDIR]        (default: build; `make check` first)
#   make check-valgrind                 (from a build directory)
#
# VALGRIND_TST="a.tst b.tst" / VALGRIND_UNIT="test_x ..." narrow the set.
# An invalid read or write, a use of uninitialised memory, an invalid free or
# a definite leak makes valgrind exit 99, which the test sees as a failure;
# the summary counts the processes checked and the errors in their logs
# (kept in BUILDDIR/valgrind-logs/).
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
B=$(cd "${1:-$top/build}" && pwd) || exit 2
command -v valgrind > /dev/null || { echo "valgrind: not installed (apt-get install valgrind)" >&2; exit 77; }
[ -x "$B/lumx" ] || { echo "valgrind: no $B/lumx; build first" >&2; exit 2; }
if grep -q '^SAN_CFLAGS = .*fsanitize' "$B/Makefile" 2> /dev/null; then
    echo "valgrind: $B is a sanitizer build; use a plain one" >&2
    exit 2
fi
logs=$B/valgrind-logs
rm -rf "$logs"
mkdir -p "$logs/bin"
VG="valgrind --tool=memcheck -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite --num-callers=30"
# a lumx that runs under valgrind, one log per process (the program, not
# libtool's wrapper script around it when lumx is linked with the shared
# liblumx, as the test suite runs it: Makefile.am)
prog=$B/lumx
if [ -f "$B/.libs/lumx" ]; then
    prog=$B/.libs/lumx
    LD_LIBRARY_PATH=$B/.libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
    export LD_LIBRARY_PATH
fi
cat > "$logs/bin/lumx" << EOF
#!/bin/sh
exec $VG --log-file="$logs/lumx.%p.log" "$prog" "\$@"
EOF
chmod +x "$logs/bin/lumx"

fails=0 ran=0
export SRCDIR=$top BUILDDIR=$B FIXTURES=$top/fixtures SHARED=$top/../shared

echo "valgrind: CLI tests"
for t in ${VALGRIND_TST:-$(cd "$top" && ls tests/cli/*.tst)}; do
    t=${t#tests/cli/}
    if LUMX=$logs/bin/lumx sh "$top/tests/cli/run_tst.sh" "$top/tests/cli/$t" > "$logs/$t.out" 2>&1; then
        echo "  ok    $t: $(tail -1 "$logs/$t.out")"
    else
        echo "  FAIL  $t"
        grep -A12 '^not ok' "$logs/$t.out" | head -40
        fails=$((fails + 1))
    fi
done

echo "valgrind: unit tests"
for u in ${VALGRIND_UNIT:-$(cd "$B/tests/unit" && ls test_* | grep -v '\.')}; do
    [ -x "$B/tests/unit/$u" ] || continue
    if (cd "$B" && $VG --log-file="$logs/$u.%p.log" "tests/unit/$u") > "$logs/$u.out" 2>&1; then
        echo "  ok    $u"
    else
        echo "  FAIL  $u (exit $?)"
        tail -20 "$logs/$u.out"
        fails=$((fails + 1))
    fi
done

echo "valgrind: fuzz targets replaying fixtures/"
for bin in "$B"/tests/fuzz/fuzz_*_replay; do
    [ -x "$bin" ] || continue
    n=$(basename "$bin")
    seeds=$top/tests/fuzz/seeds/${n%_replay}
    [ -d "$seeds" ] || seeds=
    if $VG --log-file="$logs/$n.%p.log" "$bin" "$top/fixtures" $seeds > "$logs/$n.out" 2>&1; then
        echo "  ok    $n: $(tail -1 "$logs/$n.out" | sed 's/.*: //')"
    else
        echo "  FAIL  $n"
        tail -20 "$logs/$n.out"
        fails=$((fails + 1))
    fi
done

# every process's log: valgrind writes nothing with -q unless it found something
ran=$(find "$logs" -name '*.log' | wc -l)
bad=$(find "$logs" -name '*.log' -size +0 | wc -l)
if [ "$bad" -gt 0 ]; then
    echo "valgrind: errors in $bad of $ran process logs:"
    find "$logs" -name '*.log' -size +0 | head -5 | while read -r f; do echo "==== $f"; head -40 "$f"; done
    fails=$((fails + bad))
fi
echo "valgrind: $ran processes checked, $bad with errors, $fails failed"
[ $fails = 0 ]
