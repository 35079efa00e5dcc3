# SPDX-License-Identifier: MIT
# Shared by the fault-injection tests (sourced, not run).  Sets up a work
# directory, finds the LD_PRELOAD shims, and provides the checks every test
# makes: exit status, message, no temporary left, previous output untouched.
: "${LUMX:?}" "${BUILDDIR:?}"
FI_SO=$BUILDDIR/tests/fault/.libs/faultinj.so
FM_SO=$BUILDDIR/tests/fault/.libs/faultmem.so
if [ ! -f "$FI_SO" ] || [ ! -f "$FM_SO" ]; then
    echo "SKIPPED: the fault-injection shims are not built ($FI_SO); run make check" >&2
    exit 77
fi
# A sanitizer build: ASan replaces the allocator (the malloc shim cannot be
# preloaded; the library's LUMX_FAIL_ALLOC hook is used instead), and gcc's
# dynamic ASan runtime wants to be first in the library list.
SANITIZED=0
grep -q '^SAN_CFLAGS = .*fsanitize' "$BUILDDIR/Makefile" 2>/dev/null && SANITIZED=1
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"
export ASAN_OPTIONS

work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-fault.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fails=0 checks=0 injected=0 cut=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# run_fi ENV... -- CMD...: run CMD with the I/O shim preloaded and the given
# FI_* settings; stderr goes to ./err, the exit status to $st.  FI_LOG is
# ./fi.log (emptied first).
run_fi() {
    rm -f fi.log
    env_args=
    while [ "$1" != "--" ]; do env_args="$env_args $1"; shift; done
    shift
    # shellcheck disable=SC2086
    env FI_LOG="$work/fi.log" LD_PRELOAD="$FI_SO" $env_args "$@" 2> err
    st=$?
}

# Lines of fi.log: how many faults were really injected; of them, how many
# were transfers cut short.
nfaults() { if [ -f fi.log ]; then wc -l < fi.log | tr -d ' '; else echo 0; fi; }
ncut() { if [ -f fi.log ]; then grep -c ' short=' fi.log; else echo 0; fi; }

# leftovers KEEP...: files in the work directory other than the named ones
# (and the test's own err/fi.log/count files).
leftovers() {
    for f in $(ls -A); do
        keep=0
        for k in err fi.log fi.count fm.count "$@"; do [ "$f" = "$k" ] && keep=1; done
        [ $keep = 1 ] || printf '%s ' "$f"
    done
}

# expect_fail WHAT STATUS PATTERN NAMED OUT KEEP...: the run failed with
# STATUS, its message matches PATTERN (grep -E) and contains NAMED (the file
# it is about), a fault was injected, OUT (the output, "-" for none) still
# holds "previous", and nothing but KEEP... is in the directory.
expect_fail() {
    what=$1 want=$2 pat=$3 named=$4 out=$5
    shift 5
    checks=$((checks + 1))
    [ "$st" = "$want" ] || fail "$what: exit $st, expected $want ($(head -c 300 err))"
    grep -Eq -- "$pat" err || fail "$what: message \"$(head -c 300 err)\" does not match /$pat/"
    grep -Fq -- "$named" err || fail "$what: message does not name $named: $(head -c 300 err)"
    n=$(nfaults)
    [ "$n" -gt 0 ] || fail "$what: no fault was injected (the test proves nothing)"
    injected=$((injected + n))
    if [ "$out" != - ]; then
        [ "$(cat "$out" 2>/dev/null)" = previous ] || fail "$what: the previous $out was replaced or removed"
    fi
    left=$(leftovers "$@")
    [ -z "$left" ] || fail "$what: left behind: $left"
    [ "$out" = - ] || rm -f "$out"
}

# expect_same WHAT OUT REF: the run succeeded, a fault was injected (an
# interrupted, would-block or cut transfer), and OUT has the bytes of REF
# (the writers are deterministic, so a retried or short transfer must not
# change a single byte).
expect_same() {
    checks=$((checks + 1))
    [ "$st" = 0 ] || fail "$1: exit $st: $(head -c 300 err)"
    n=$(nfaults)
    [ "$n" -gt 0 ] || fail "$1: no fault was injected (the test proves nothing)"
    injected=$((injected + n)) cut=$((cut + $(ncut)))
    cmp -s "$2" "$3" || fail "$1: $2 differs from $3"
    echo "checked: $1: $n faults injected ($(ncut) cut short), same bytes"
}

finish() {
    c=
    [ $cut = 0 ] || c=" ($cut of them transfers cut short)"
    echo "$1: $checks checks, $injected faults injected$c, $fails failed"
    [ $fails = 0 ]
}
