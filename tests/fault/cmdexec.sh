#!/bin/sh
# SPDX-License-Identifier: MIT
# "!command" inputs run only where the user wrote them on the command line.
# Nothing read from a file — a Radiance header line, an LMX metadata value,
# a history entry, a preserved header line — is ever executed, through any
# command and any round trip.  Each would-be command below tries to create
# a marker file; none may appear.
set -u
: "${LUMX:?}" "${FIXTURES:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-cmdexec.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fails=0 checks=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pwned() {
    checks=$((checks + 1))
    set -- pwned*
    [ ! -e "$1" ] || { fail "$what: executed: $*"; rm -f pwned*; }
}

# Radiance headers whose lines look like commands
{
    printf '#?RADIANCE\n!touch pwned1\n'
    printf 'lumx.meta.x=!touch pwned2\n'
    printf 'lumx.rows=!touch pwned3\n' # not a valid axis: refused, not run
    printf 'NROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 5 6\n'
} > bad-axis.mtx
{
    printf '#?RADIANCE\n!touch pwned4\nlumx.meta.x=!touch pwned5\n'
    printf '   !touch pwned6\n'
    printf 'NROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 5 6\n'
} > cmd-lines.mtx
what="info of a header with a bad axis"
"$LUMX" info bad-axis.mtx > /dev/null 2> err
[ $? = 1 ] || fail "$what: accepted lumx.rows=!touch"
pwned
for cmd in "info --stats cmd-lines.mtx" "convert cmd-lines.mtx a.lmx" "convert a.lmx b.mtx" \
    "convert b.mtx c.lmx" "convert --to ascii c.lmx d.txt" "info d.txt" "cmp a.lmx d.txt"; do
    what="lumx $cmd"
    # shellcheck disable=SC2086
    "$LUMX" $cmd > out 2> err || fail "$what: exit $?: $(cat err)"
    pwned
done
# the lines were kept as data, not lost
checks=$((checks + 1))
"$LUMX" info c.lmx > out
grep -q '!touch pwned4' out && grep -q 'meta.x.*!touch pwned5' out ||
    fail "the command-like header lines were not kept as text: $(cat out)"

# LMX metadata and history that look like commands, through every format
what="convert --meta"
"$LUMX" convert --meta 'cmd=!touch pwned7' --meta 'sh=$(touch pwned8)' --meta 'bt=`touch pwned9`' \
    "$FIXTURES/ok-small.lmx" m.lmx || fail "$what: exit $?"
pwned
for cmd in "info m.lmx" "convert m.lmx m.mtx" "convert --to ascii m.lmx m.txt" "info m.mtx" \
    "convert m.mtx m2.lmx" "info --stats m2.lmx"; do
    what="lumx $cmd"
    # shellcheck disable=SC2086
    "$LUMX" $cmd > out 2> err || fail "$what: exit $?: $(cat err)"
    pwned
done
checks=$((checks + 1))
"$LUMX" info m2.lmx | grep -q 'meta.cmd *!touch pwned7' || fail "meta.cmd was not kept"

# an argument that only names a file, whatever its name, is not run
what="a file named like a command"
cp "$FIXTURES/ok-small.lmx" './!touch pwned10'
"$LUMX" info './!touch pwned10' > out 2> err || fail "$what: exit $?: $(cat err)"
pwned
# an output name is never a command either: it is a file name
what="an output named like a command"
"$LUMX" convert "$FIXTURES/ok-small.lmx" '!touch pwned11' 2> err || fail "$what: exit $?: $(cat err)"
pwned
checks=$((checks + 1))
[ -f '!touch pwned11' ] || fail "$what: no file named '!touch pwned11' was written"

# ... while a command the user typed does run (the convention works)
checks=$((checks + 1))
"$LUMX" info "!cat \"$FIXTURES/ok-small.lmx\"" > out 2> err && grep -q 'dimensions:  5 x 7 x 3' out ||
    fail "a command on the command line did not run: $(cat err)"

echo "command execution audit: $checks checks, $fails failed"
[ $fails = 0 ]
