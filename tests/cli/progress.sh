#!/bin/sh
# SPDX-License-Identifier: MIT
# Progress (lumx(1), --progress): with stderr a file, --progress writes plain
# lines "lumx CMD: N%[, T left]" -- no carriage returns or escapes, the
# percentage rising, "100%" last -- for every command with a long pass;
# nothing without --progress, nothing for a pass under a second, values
# counted for a stream of unknown length, and the same output bytes with or
# without it.  LUMX_PROGRESS_INTERVAL=0 shows every step, so the inputs need
# only be cut into a few tiles, jobs or files.  (The line in place on a
# terminal: progress_tty.sh.)
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-progress.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
R=$SRCDIR/examples/room
esc=$(printf '\033') cr=$(printf '\r')

# lines NAME CMD LOG: LOG, the stderr of lumx CMD, has at least two progress
# lines, each of the form, rising, the last "100%"; no \r or escape in it
lines() {
    name=$1 cmd=$2 log=$3
    n=$((n + 1))
    if grep -q "[$cr$esc]" "$log"; then
        fail "$name: a carriage return or escape in the log"
        return
    fi
    awk -v cmd="$cmd" -v name="$name" '
        index($0, "lumx " cmd ": ") != 1 { next }
        { t = substr($0, length("lumx " cmd ": ") + 1) }
        t !~ /^[0-9]+%(, ([0-9]+(\.[0-9])? s|[0-9]+ min [0-9][0-9] s|[0-9]+ h [0-9][0-9] min) left)?$/ {
            if (t ~ /^[0-9]+%/) { print "FAIL: " name ": not a progress line: " $0; bad = 1 }
            next }
        { p = t + 0; k++
          if (p < last) { print "FAIL: " name ": " p "% after " last "%"; bad = 1 }
          last = p; end = t }
        END {
            if (k < 2) { print "FAIL: " name ": " k + 0 " progress lines"; exit 1 }
            if (end != "100%") { print "FAIL: " name ": the last line says " end; exit 1 }
            exit bad }' "$log" || fails=$((fails + 1))
}

# run NAME CMD ARGS...: lumx CMD ARGS --progress with every step shown
run() {
    name=$1 cmd=$2
    shift 2
    LUMX_PROGRESS_INTERVAL=0 "$LUMX" "$cmd" "$@" --progress > /dev/null 2> "$cmd.log" ||
        { fail "$name: exit $?: $(head -c 300 "$cmd.log")"; return; }
    lines "$name" "$cmd" "$cmd.log"
}

"$LUMX" gen --shape 700x145 --seed 1 v.lmx &&
    "$LUMX" gen --shape 145x145 --seed 4 --range 0:0.01 t.lmx &&
    "$LUMX" gen --shape 145x146 --seed 2 d.lmx &&
    "$LUMX" gen --shape 146x600 --night --seed 3 s.lmx &&
    "$LUMX" gen --shape 2000x900 --seed 6 big.lmx &&
    "$LUMX" gen --shape 400x48 --rows 'pixel width=20 height=20' --seed 7 frames.lmx &&
    "$LUMX" gen --shape 200x8760x1 --night --range 0:2000 --seed 8 lux.lmx &&
    "$LUMX" weather -q --clear --lat 37.7 --lon -122.2 --tz -8 year.wea ||
    { echo "FAIL: making the inputs"; exit 1; }

run "timestep to LMX" timestep v.lmx t.lmx d.lmx s.lmx -o p.lmx
run "matmul to Radiance float" matmul v.lmx d.lmx s.lmx -o p.mtx
run "convert" convert big.lmx big.mtx
run "transpose" transpose big.lmx -o tr.lmx
cat big.mtx | run "transpose of a stream (spilled first)" transpose --tmpdir . - -o trs.lmx
run "sky" sky -q -m 1 year.wea sky.lmx
run "metrics" metrics lux.lmx -o m.txt
run "image split" image split frames.lmx f_%02d.hdr
run "trace --daylight" trace -q --daylight --window window --samples 64 -o D.lmx \
    "$R/outside.rad" "$R/window.rad"

# a series of time steps written as files: progress in files
LUMX_PROGRESS_INTERVAL=0 "$LUMX" timestep v.lmx t.lmx d.lmx s.lmx --cols 10-19 -o st_%02d.mtx \
    --progress 2> series.log || fail "timestep to files: exit $?"
lines "timestep to files" timestep series.log
[ "$(grep -c '^lumx timestep: ' series.log)" -le 12 ] ||
    fail "timestep to files: more lines than files (the writes inside were watched)"

# nothing without --progress (stderr not a terminal)
n=$((n + 1))
LUMX_PROGRESS_INTERVAL=0 "$LUMX" convert big.lmx q.mtx 2> quiet.log || fail "convert: exit $?"
grep -q '%' quiet.log && fail "progress without --progress on a file: $(head -3 quiet.log)"

# nothing for a pass under the default second
n=$((n + 1))
"$LUMX" convert --progress v.lmx small.mtx 2> small.log || fail "small convert: exit $?"
grep -q '%' small.log && fail "progress for a pass under a second: $(head -3 small.log)"

# a stream of unknown length: counted in values, no percentage
n=$((n + 1))
{ printf '#?RADIANCE\nNCOLS=4\nNCOMP=1\nFORMAT=ascii\n\n'
  awk 'BEGIN { for (i = 0; i < 20000; i++) print i, i + 1, i + 2, i + 3 }'; } > norows.txt
LUMX_PROGRESS_INTERVAL=0 "$LUMX" convert --progress --tile 1000x4 - nr.lmx < norows.txt \
    2> nr.log || fail "unknown length: exit $?"
grep -q '^lumx convert: [0-9][0-9]* values$' nr.log ||
    fail "unknown length: no count of values: $(head -3 nr.log)"
grep -q '%' nr.log && fail "unknown length: a percentage: $(grep % nr.log | head -1)"

# the end of a pass is "100%" also when its last steps came too soon after
# a line to get one: the data arrive after 0.6 s, all at once, so the first
# step is shown and the other nine are within LUMX_PROGRESS_INTERVAL of it
n=$((n + 1))
{ sleep 0.6; printf '#?RADIANCE\nNROWS=2000\nNCOLS=4\nNCOMP=1\nFORMAT=ascii\n\n'
  awk 'BEGIN { for (i = 0; i < 2000; i++) print i, i + 1, i + 2, i + 3 }'; } |
    LUMX_PROGRESS_INTERVAL=0.5 "$LUMX" convert --progress --tile 200x4 - end.lmx 2> end.log ||
    fail "convert of a late stream: exit $?"
[ "$(grep -c '^lumx convert: ' end.log)" -ge 2 ] && [ "$(tail -1 end.log)" = "lumx convert: 100%" ] ||
    fail "a pass whose last steps were not shown does not end in 100%: $(cat end.log)"

# the same bytes with and without (the history line leaves --progress out)
n=$((n + 1))
mkdir a b
(cd a && LUMX_PROGRESS_INTERVAL=0 "$LUMX" timestep --progress ../v.lmx ../t.lmx ../d.lmx \
    ../s.lmx -o p.lmx 2> /dev/null) &&
    (cd b && "$LUMX" timestep ../v.lmx ../t.lmx ../d.lmx ../s.lmx -o p.lmx) ||
    fail "timestep in a, b: exit $?"
cmp a/p.lmx b/p.lmx > /dev/null || fail "--progress changes the output: $(cmp a/p.lmx b/p.lmx)"

echo "$n progress checks, $fails failed"
[ $fails = 0 ]
