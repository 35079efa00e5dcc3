#!/bin/sh
# SPDX-License-Identifier: MIT
# Progress on a terminal (lumx(1), --progress): without any option, one line
# updated in place ("\rlumx CMD: N%...\033[K"), no newline between its
# updates, cleared ("\r\033[K") when the pass ends, before the command's own
# report; -q hides it.  Run under script(1)'s pseudo-terminal: a machine
# without one skips this test (77), loudly.
set -u
: "${LUMX:?}" "${SRCDIR:?}"
command -v script > /dev/null 2>&1 || { echo "SKIP: no script(1) (util-linux)"; exit 77; }
script -qec true /dev/null < /dev/null > /dev/null 2>&1 ||
    { echo "SKIP: no pseudo-terminal (script -qec true fails)"; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-progress-tty.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
n=0 fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
export LUMX_PROGRESS_INTERVAL=0

"$LUMX" gen --shape 2000x900 --seed 6 big.lmx || { echo "FAIL: making the input"; exit 1; }

# the terminal's bytes in tty.raw; in tty.txt with <CR> and <ESC> for \r
# and \033, and <NL> for the end of a line
tty_run() {
    script -qec "$*" /dev/null < /dev/null > tty.raw 2>&1
    st=$?
    sed 's/\r/<CR>/g; s/\x1b/<ESC>/g; s/$/<NL>/' tty.raw | tr -d '\n' > tty.txt
    return $st
}

n=$((n + 1))
tty_run "'$LUMX' convert big.lmx big.mtx" || fail "convert on a terminal: exit $?"
t=$(cat tty.txt)
case $t in
"<CR>lumx convert: "*"%<ESC>[K<CR>lumx convert: "*"%"*"<ESC>[K<CR><ESC>[K<NL>") ;;
*) fail "convert: not a line updated in place, then cleared: $(head -c 300 tty.txt)" ;;
esac
case ${t%<NL>} in *"<NL>"*) fail "convert: a newline on the terminal: $(head -c 300 tty.txt)" ;; esac
[ "$(grep -o 'lumx convert:' tty.txt | wc -l)" -ge 3 ] ||
    fail "convert: fewer than 3 updates: $(head -c 300 tty.txt)"

# cleared before the report that follows the pass
n=$((n + 1))
R=$SRCDIR/examples/room
tty_run "'$LUMX' trace --daylight --window window --samples 64 -o D.lmx '$R/outside.rad' '$R/window.rad'" ||
    fail "trace on a terminal: exit $?"
case $(cat tty.txt) in
"<CR>lumx trace: "*"%<ESC>[K<CR><ESC>[Klumx trace: window: 145 x 146"*) ;;
*) fail "trace: the line is not cleared before the report: $(head -c 300 tty.txt)" ;;
esac

n=$((n + 1))
tty_run "'$LUMX' convert -q big.lmx big2.mtx" || fail "convert -q: exit $?"
[ -s tty.raw ] && fail "convert -q shows something on the terminal: $(head -c 200 tty.txt)"

echo "$n terminal checks, $fails failed"
[ $fails = 0 ]
