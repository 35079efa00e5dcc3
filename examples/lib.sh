# SPDX-License-Identifier: MIT
# Shared by the example scripts: step timing and a summary of what went where.
# Usage: . examples/lib.sh   (needs $L, the lumx binary)

: "${L:?set L to the lumx binary}"
LUMX_STEPS=
now_ms() { date +%s%3N; }
# step NAME COMMAND...: run, time and record one step (stops on failure)
step() {
    name=$1
    shift
    printf '== %s\n' "$name"
    t0=$(now_ms)
    if ! "$@"; then
        echo "FAILED: $name" >&2
        exit 1
    fi
    t1=$(now_ms)
    LUMX_STEPS="$LUMX_STEPS$(printf '%8.2f s  %s' "$(echo "$t0 $t1" | awk '{print ($2-$1)/1000}')" "$name")
"
}
summary() {
    printf '\nSteps:\n%s' "$LUMX_STEPS"
    printf '\nOutputs in %s:\n' "$(pwd)"
    for f in "$@"; do
        [ -e "$f" ] && printf '  %-26s %10s bytes\n' "$f" "$(wc -c < "$f")"
    done
}
