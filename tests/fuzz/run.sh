#!/bin/bash
# SPDX-License-Identifier: MIT
# Fuzz every libFuzzer target there is: each tests/fuzz/fuzz_<name>.c, found
# by globbing (no list to keep up to date).
#
#   tests/fuzz/run.sh [-t SECONDS] [-j JOBS] [-T TOTAL] BUILDDIR
#
# BUILDDIR is configured with --enable-fuzzing CC=clang.  For each target the
# script
#   1. makes sure the binary exists: `make` builds the targets listed in
#      Makefile.am; a fuzz_<name>.c without an entry there is an error
#      naming it (make check's replay builds every one, listed or not);
#   2. assembles a seed corpus: every file in fixtures/, small files generated
#      here with lumx (LMX of every codec and flag, Radiance ascii/float/
#      double, pictures flat and run-length), and tests/fuzz/seeds/<name>/;
#      a dictionary tests/fuzz/<name>.dict is used when present;
#   3. replays the seeds (a regression check: every fixture, including the
#      reproducers of fixed crashes, through every target);
#   4. fuzzes for SECONDS (default 60; at most TOTAL/number of targets when
#      -T is given), JOBS targets at a time (default: the number of cores);
#   5. prints executions, executions per second, corpus growth and peak RSS.
# The corpus grows in BUILDDIR/fuzz-corpus/<name> (kept between runs); a
# crash, leak, timeout (-timeout=10 s) or out-of-memory (-rss_limit_mb=2048)
# leaves its input in BUILDDIR/fuzz-artifacts/ and makes the script fail,
# printing the reproduction command.  A fixed crash's input belongs in
# fixtures/, named by its outcome, where step 3 and `make check` replay it.
set -u
secs=60 jobs=$(nproc 2> /dev/null || echo 2) total=0
while getopts t:j:T: o; do
    case $o in
    t) secs=$OPTARG ;;
    j) jobs=$OPTARG ;;
    T) total=$OPTARG ;;
    *) echo "usage: $0 [-t SECONDS] [-j JOBS] [-T TOTAL] BUILDDIR" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ $# = 1 ] || { echo "usage: $0 [-t SECONDS] [-j JOBS] [-T TOTAL] BUILDDIR" >&2; exit 2; }
B=$(cd "$1" && pwd) || exit 2
top=$(cd "$(dirname "$0")/../.." && pwd)
grep -q '^SAN_CFLAGS = .*fuzzer-no-link' "$B/Makefile" 2> /dev/null || {
    echo "fuzz: $B is not configured with --enable-fuzzing (CC=clang)" >&2
    exit 2
}

names=()
for src in "$top"/tests/fuzz/fuzz_*.c; do
    names+=("$(basename "$src" .c)")
done
[ ${#names[@]} -gt 0 ] || { echo "fuzz: no targets in tests/fuzz/" >&2; exit 1; }
if [ "$total" -gt 0 ] && [ $((total / ${#names[@]})) -lt "$secs" ]; then
    secs=$((total / ${#names[@]}))
    [ "$secs" -ge 5 ] || secs=5
fi

echo "fuzz: building ${#names[@]} targets in $B"
make -C "$B" -j"$jobs" > "$B/fuzz-build.log" 2>&1 ||
    { tail -40 "$B/fuzz-build.log"; echo "fuzz: build failed" >&2; exit 1; }
for n in "${names[@]}"; do
    [ -x "$B/tests/fuzz/$n" ] ||
        { echo "fuzz: no binary for $n: list tests/fuzz/$n in Makefile.am's noinst_PROGRAMS" >&2; exit 1; }
done

# ---- seeds generated with lumx ----------------------------------------------------
gen=$B/fuzz-seeds
rm -rf "$gen"
mkdir -p "$gen"
L=$B/lumx
(
    cd "$gen" || exit 1
    $L gen --no-history --shape 3x5 --tile 2x2 a.lmx
    $L gen --no-history --shape 4x48x1 --tile 2x12 --night b.lmx
    $L gen --no-history --shape 2x3x1 --dtype float64 --tile 1x2 c.lmx
    $L gen --no-history --shape 6x4 --range 1:1 --tile 3x4 zstd.lmx
    $L gen --no-history --shape 146x2x1 --rows 'sky mf=1 ground=first' --units radiance sky.lmx
    $L gen --no-history --shape 2x24x1 --cols 'time n=24 start=01-01T00:30 step=60 tz=-8 lat=37.7 lon=-122.2' \
        --rows 'sensor' time.lmx
    $L gen --no-history --shape 41x3x1 --rows 'klems basis=quarter normal=0,-1,0 up=0,0,1' klems.lmx
    $L convert --no-history "$top/fixtures/ok-float-bigendian-norows.mtx" - < /dev/null |
        $L convert --no-history --to lmx - unknown-rows.lmx
    cat "$top/fixtures/ok-float-bigendian-norows.mtx" | $L convert --no-history - unknown-rows2.lmx
    $L convert --no-history a.lmx a.mtx
    $L convert --no-history --to double c.lmx c.mtx
    $L convert --no-history --to ascii a.lmx a.txt
    $L convert --no-history a.lmx a.npy
    $L convert --no-history c.lmx c.npy
    # pictures: flat pixels with an old-style repeat, and run-length scanlines
    printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=2\n\n-Y 2 +X 3\n' > flat.hdr
    printf '\200\100\040\201\001\001\001\002\377\377\377\200\000\000\000\000\010\020\030\177\001\001\001\001' >> flat.hdr
    printf '#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 10\n\002\002\000\012' > rle.hdr
    printf '\212\100\205\040\005\001\002\003\004\005\212\020\212\200' >> rle.hdr
    printf 'NCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n' > noid.mtx
) > "$B/fuzz-seeds.log" 2>&1 || { cat "$B/fuzz-seeds.log"; echo "fuzz: seed generation failed" >&2; exit 1; }

# ---- one target --------------------------------------------------------------------
fuzz_one() {
    n=$1
    bin=$B/tests/fuzz/$n
    corpus=$B/fuzz-corpus/$n
    art=$B/fuzz-artifacts
    log=$B/fuzz-logs/$n.log
    mkdir -p "$corpus" "$art" "$B/fuzz-logs"
    seeds=("$top/fixtures" "$gen")
    [ -d "$top/tests/fuzz/seeds/$n" ] && seeds+=("$top/tests/fuzz/seeds/$n")
    dict=()
    [ -f "$top/tests/fuzz/$n.dict" ] && dict=(-dict="$top/tests/fuzz/$n.dict")
    # replay: every seed once (the fixtures hold the reproducers of fixed crashes)
    if ! "$bin" -runs=0 "${dict[@]}" "${seeds[@]}" > "$log.replay" 2>&1; then
        echo "FAIL $n: a seed crashes it (replay):"
        grep -E 'ERROR|SUMMARY|Running:|Test unit written' "$log.replay" | tail -8
        return 1
    fi
    "$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$art/$n-" "${dict[@]}" \
        "$corpus" "${seeds[@]}" > "$log" 2>&1
    st=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    newu=$(sed -n 's/^stat::new_units_added: *//p' "$log" | tail -1)
    rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
    ncorp=$(find "$corpus" -type f | wc -l)
    printf '%-14s %4ss %12s execs %8s/s %6s new %7s corpus %5s MB RSS\n' "$n" "$secs" \
        "${execs:-?}" "${eps:-?}" "${newu:-?}" "$ncorp" "${rss:-?}"
    if [ $st != 0 ]; then
        crash=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
        echo "FAIL $n: exit $st; input: ${crash:-?}"
        grep -E 'ERROR:|SUMMARY:|==[0-9]+==|#[0-9]+ 0x' "$log" | head -20
        echo "  reproduce: $bin ${crash:-<input>}"
        return 1
    fi
    return 0
}
export -f fuzz_one
export B top gen secs

echo "fuzz: ${#names[@]} targets, ${secs}s each, $jobs at a time"
printf '%s\n' "${names[@]}" | xargs -P "$jobs" -I{} bash -c 'fuzz_one {}' > "$B/fuzz-summary.txt"
rc=$?
cat "$B/fuzz-summary.txt"
# totals over the targets that reported
awk '/ execs / { e += $3; s += $2 + 0; n++ } END {
    if (n) printf "fuzz: %d targets, %d executions in %d target-seconds\n", n, e, s }' "$B/fuzz-summary.txt"
if [ $rc != 0 ] || grep -q '^FAIL' "$B/fuzz-summary.txt"; then
    echo "fuzz: FAILED (logs in $B/fuzz-logs, inputs in $B/fuzz-artifacts)"
    exit 1
fi
echo "fuzz: no crash"
