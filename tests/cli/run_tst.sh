#!/bin/sh
# SPDX-License-Identifier: MIT
# Data-driven CLI tests.  Each line of a .tst file is
#     EXIT | PATTERN | COMMAND
# COMMAND runs under sh in a fresh temporary directory with $LUMX, $FIX
# (fixtures) and $SHARED set; it must exit with EXIT, and PATTERN (a fixed
# string, "." for none) must appear in its stdout or stderr.  Blank lines and
# lines starting with # are ignored.  A line "SHARED" marks the following
# lines as needing ../shared/ (skipped, loudly, when it is absent).
set -u
tst=$1
: "${LUMX:?}" "${FIXTURES:?}"
FIX=$FIXTURES
SHARED=${SHARED:-}
export LUMX FIX SHARED
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-tst.XXXXXX")
trap 'rm -rf "$work"' EXIT
n=0 fails=0 skipped=0 need_shared=0 line=0
while IFS= read -r l; do
    line=$((line + 1))
    case $l in '' | '#'*) continue ;; SHARED) need_shared=1; continue ;; esac
    if [ $need_shared = 1 ] && [ ! -d "$SHARED/reference" ]; then
        skipped=$((skipped + 1))
        continue
    fi
    want=$(printf '%s' "$l" | cut -d'|' -f1 | tr -d ' ')
    pat=$(printf '%s' "$l" | cut -d'|' -f2 | sed 's/^ *//; s/ *$//')
    cmd=$(printf '%s' "$l" | cut -d'|' -f3-)
    n=$((n + 1))
    out=$(cd "$work" && sh -c "$cmd" 2>&1)
    got=$?
    ok=1
    [ "$got" = "$want" ] || ok=0
    if [ "$pat" != "." ]; then
        case $out in *"$pat"*) ;; *) ok=0 ;; esac
    fi
    if [ $ok = 0 ]; then
        fails=$((fails + 1))
        printf 'FAIL %s:%d: exit %s (want %s), pattern "%s"\n  %s\n%s\n' \
            "$tst" "$line" "$got" "$want" "$pat" "$cmd" "$out" | head -40
    fi
done < "$tst"
[ $skipped -gt 0 ] && echo "SKIPPED $skipped tests of $tst: ../shared/ is not present (expected at $SHARED)"
echo "$tst: $n run, $fails failed, $skipped skipped"
[ $fails = 0 ]
