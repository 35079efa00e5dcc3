#!/bin/sh
# SPDX-License-Identifier: MIT
# Signals mid-write and "!command" children.
#  - SIGINT, SIGTERM and SIGHUP while an output is being written (LMX,
#    Radiance float and ascii; from a generator and from an input that stalls
#    half-way): lumx dies of the signal, the temporary is gone, the previous
#    file under the output name is untouched.
#  - The same while a stream is spilled to --tmpdir (transpose of a fifo):
#    no spill file is left there.
#  - A "!command" input dies with lumx, and lumx does not wait on a command
#    whose output it stopped reading (a parse error, or info reading only the
#    header); such a command gets SIGPIPE back (lumx itself ignores it).
#  - A command that fails after writing a well-formed prefix is an error, not
#    a shorter matrix.
set -u
: "${LUMX:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-signals.XXXXXX")
cleanup() {
    [ -n "${wpid:-}" ] && kill "$wpid" 2> /dev/null
    rm -rf "$work"
}
trap cleanup EXIT
cd "$work" || exit 1
fails=0 checks=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# wait_for GLOB SECONDS: until a file matching GLOB exists
wait_for() {
    pat=$1 tries=$(($2 * 20))
    while [ $tries -gt 0 ]; do
        for f in $pat; do [ -e "$f" ] && return 0; done
        sleep 0.05
        tries=$((tries - 1))
    done
    return 1
}

# alive PID: the process exists and is not a zombie
alive() { kill -0 "$1" 2> /dev/null && ! grep -q '^State:.*Z' "/proc/$1/status" 2> /dev/null; }

signum() { case $1 in INT) echo 2 ;; TERM) echo 15 ;; HUP) echo 1 ;; esac; }

"$LUMX" gen --no-history --shape 100x1000 --seed 9 part.lmx || exit 1
"$LUMX" convert --no-history --to float part.lmx part.mtx || exit 1

# check_killed WHAT OUT PID SIG: the run PID was killed by SIG mid-write
check_killed() {
    what=$1 out=$2 pid=$3 sig=$4
    checks=$((checks + 1))
    wait "$pid"
    st=$?
    [ "$st" = $((128 + $(signum "$sig"))) ] || fail "$what: exit status $st, expected death by SIG$sig"
    [ "$(cat "$out")" = previous ] || fail "$what: the previous $out was replaced"
    left=$(ls -A | grep -v -x -e "$out" -e part.lmx -e part.mtx -e fifo || true)
    [ -z "$left" ] || fail "$what: left behind: $left"
}

for sig in INT TERM HUP; do
    # a slow generator (zstd level 19 on one thread), LMX out
    echo previous > out.lmx
    "$LUMX" gen --shape 2000x8760 --level 19 --threads 1 out.lmx &
    pid=$!
    wait_for '.out.lmx.*' 10 || fail "gen SIG$sig: no temporary appeared"
    sleep 0.2
    kill -$sig $pid
    check_killed "gen SIG$sig" out.lmx $pid $sig
    rm -f out.lmx

    # an input that stalls half-way (a fifo whose writer sleeps), every format
    for o in out.lmx out.mtx out.txt; do
        rm -f fifo
        mkfifo fifo
        # the writer execs sleep, so that killing $wpid leaves nothing behind
        (head -c 500000 part.mtx && exec sleep 30) > fifo &
        wpid=$!
        echo previous > $o
        "$LUMX" convert fifo $o &
        pid=$!
        wait_for ".$o.*" 10 || fail "stalled input -> $o SIG$sig: no temporary appeared"
        sleep 0.2
        kill -$sig $pid
        check_killed "stalled input -> $o SIG$sig" $o $pid $sig
        kill $wpid 2> /dev/null
        wait $wpid 2> /dev/null
        wpid=
        rm -f $o fifo
    done
done

# a stream spilled to a temporary (transpose needs random access): a signal
# while the spill is being written leaves no spill file in --tmpdir
mkdir spill
for sig in INT TERM; do
    rm -f fifo
    mkfifo fifo
    (head -c 500000 part.mtx && exec sleep 30) > fifo &
    wpid=$!
    echo previous > out.lmx
    "$LUMX" transpose --tmpdir spill fifo -o out.lmx &
    pid=$!
    wait_for 'spill/lumx-spill-*' 10 || fail "spill SIG$sig: no spill file appeared"
    sleep 0.2
    kill -$sig $pid
    checks=$((checks + 1))
    wait "$pid"
    st=$?
    [ "$st" = $((128 + $(signum "$sig"))) ] || fail "spill SIG$sig: exit status $st"
    [ -z "$(ls -A spill)" ] || fail "spill SIG$sig: left in --tmpdir: $(ls -A spill)"
    [ "$(cat out.lmx)" = previous ] || fail "spill SIG$sig: the previous out.lmx was replaced"
    kill $wpid 2> /dev/null
    wait $wpid 2> /dev/null
    wpid=
    rm -f out.lmx fifo
done
rmdir spill

# a "!command" input dies with lumx
echo previous > out.lmx
"$LUMX" convert '!echo $$ > child.pid; cat part.mtx | head -c 500000; exec sleep 30' out.lmx &
pid=$!
wait_for child.pid 10 && wait_for '.out.lmx.*' 10 || fail "!command: did not start"
sleep 0.2
child=$(cat child.pid)
kill -TERM $pid
wait $pid
rm -f child.pid
sleep 0.5
checks=$((checks + 1))
if alive "$child"; then
    fail "!command: the command (pid $child) outlived lumx"
    kill "$child"
fi
rm -f out.lmx

# lumx stops reading a command early: it must not wait for the command to end
for cmd in 'printf "#?RADIANCE\nNCOLS=x\n"; exec sleep 30' \
    'printf "#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n\n1 1 1\n"; exec sleep 30'; do
    checks=$((checks + 1))
    start=$(date +%s)
    timeout 20 "$LUMX" info "!$cmd" > /dev/null 2> err
    st=$?
    [ $st = 124 ] && fail "info !$cmd: still waiting for the command after 20 s"
    [ $(($(date +%s) - start)) -lt 10 ] || fail "info !$cmd: took $(($(date +%s) - start)) s"
done
# ... and a command that keeps writing gets SIGPIPE, not endless write errors
checks=$((checks + 1))
timeout 20 "$LUMX" info '!printf "#?RADIANCE\nNCOLS=1\nFORMAT=ascii\n\n"; while :; do echo 1 1 1; done' \
    > out 2> err
st=$?
[ $st = 0 ] || fail "info of an endless command: exit $st ($(head -c 200 err))"
grep -q 'dimensions:  ? x 1 x 3' out || fail "info of an endless command: $(cat out)"
! grep -qi 'write error\|broken pipe' err || fail "the command saw EPIPE instead of SIGPIPE: $(head -c 200 err)"

# a command that fails after a well-formed prefix: an error, no output
checks=$((checks + 1))
"$LUMX" convert '!printf "#?RADIANCE\nNCOLS=1\nFORMAT=ascii\n\n1 2 3\n"; exit 3' out.lmx 2> err
st=$?
[ $st = 1 ] || fail "failing command: exit $st, expected 1"
grep -q 'command failed (status 3)' err || fail "failing command: message: $(cat err)"
[ ! -e out.lmx ] || fail "failing command: out.lmx was written"
checks=$((checks + 1))
"$LUMX" convert '!cat part.mtx; kill -KILL $$' out.lmx 2> err
st=$?
[ $st = 1 ] && grep -q 'killed by signal 9' err && [ ! -e out.lmx ] ||
    fail "command killed mid-way: exit $st, $(cat err)"

echo "signals: $checks checks, $fails failed"
[ $fails = 0 ]
