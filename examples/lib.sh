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
# glass_rad TVIS: a Radiance glass pane in the bundled room's opening with
# normal transmittance TVIS (transmissivity by the Radiance reference
# manual's conversion), for the direct sun of `lumx trace --suns`
glass_rad() {
    awk -v T="$1" 'BEGIN { tn = (sqrt(.8402528435 + .0072522239 * T * T) - .9166530661) / .0036261119 / T
        printf "void glass pane_glass\n0\n0\n3 %.6f %.6f %.6f\n\n", tn, tn, tn
        print "pane_glass polygon pane\n0\n0\n12  0.5 0 1   0.5 0 2   3.5 0 2   3.5 0 1" }'
}
