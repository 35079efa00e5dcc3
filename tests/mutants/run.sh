#!/bin/bash
# SPDX-License-Identifier: MIT
# Mutation testing: each tests/mutants/NAME.mut is one hand-chosen change to
# the source that gives a wrong answer; applied alone to a copy of the tree,
# it must make the test suite fail.  (Format, how to add one: README.md.)
#
#   tests/mutants/run.sh [-b BUILDDIR] [-m MPIBUILD] [-j JOBS] [-t SECONDS]
#                        [--all-tests] [--fast] [--list] [--stale] [--keep] [NAME...]
#
#   -b BUILDDIR   an already built build directory (default: the current one)
#   -m MPIBUILD   a build configured --with-mpi, for the mutants marked
#                 "mpi: yes" (default: SRCDIR/build-mpi when it is one);
#                 without one those are SKIPPED, and counted
#   -j JOBS       make -j (default: the number of cores)
#   -t SECONDS    a mutant's test run is stopped after this (default 900;
#                 a mutant that hangs the suite is KILLED, by "timeout")
#   --all-tests   run the whole suite for every mutant, not only the tests
#                 its file names (slow: about 2 minutes a mutant)
#   --fast        only the mutants marked "fast: yes" (the CI set)
#   --list        list the mutants and what they break, run nothing
#   --stale       only check that every mutant still applies to the tree (a
#                 second, no build): after moving code, before a full run
#   --keep        keep the temporary directory (debugging)
#   NAME...       only these mutants (file names without .mut)
#
# The tree is never touched: the source (less .git and any build directory)
# and the build directories are copied under a temporary directory, their
# Makefiles pointed at the copy, and brought up to date once; each mutant
# then gets a fresh copy of that, so only what depends on the mutated file
# is recompiled.  First the tests the mutants name run on the unmutated copy
# (they must pass, else nothing proves anything); then for each mutant:
#   KILLED        a test failed (which: the test, and its first failing line)
#   SURVIVED      every test passed: a missing test
#   STALE         the mutant no longer applies (the file is gone, the text
#                 is not found exactly once, a test it names is not in the
#                 suite): update it after the code moved
#   BUILD-FAILED  the mutated tree does not compile: fix the mutant
#   SKIPPED       it needs the MPI build and there is none
# and the kill rate.  Exit 0 only when every mutant that ran was killed.
# ^C stops the run and removes the copies.
set -u
top=$(cd "$(dirname "$0")/../.." && pwd)
mdir=$top/tests/mutants
B=. MPIB= jobs=$(nproc 2> /dev/null || echo 2) tmo=900
all_tests=0 fast=0 list=0 stale=0 keep=0
usage() {
    sed -n '6,8p' "$0" | sed 's/^# *//' >&2
    exit 2
}
names=()
while [ $# -gt 0 ]; do
    case $1 in
    -b) B=${2:?}; shift ;;
    -m) MPIB=${2:?}; shift ;;
    -j) jobs=${2:?}; shift ;;
    -t) tmo=${2:?}; shift ;;
    --all-tests) all_tests=1 ;;
    --fast) fast=1 ;;
    --list) list=1 ;;
    --stale) stale=1 ;;
    --keep) keep=1 ;;
    -h | --help) usage ;;
    -*) echo "run.sh: unknown option $1" >&2; usage ;;
    *) names+=("$1") ;;
    esac
    shift
done

# ---- the mutant files -------------------------------------------------------------
# hdr FILE KEY: the value of "KEY: value" in the header (before the first block)
hdr() { sed -n "/^@@@ /q; s/^$2: *//p" "$1" | head -1; }
summary() { sed -n '/^@@@ /q; /^# SPDX/d; s/^# *//p' "$1" | head -1; }

mutants=()
if [ ${#names[@]} -gt 0 ]; then
    for n in "${names[@]}"; do
        n=${n%.mut}
        [ -f "$mdir/$n.mut" ] || { echo "run.sh: no mutant $n ($mdir/$n.mut)" >&2; exit 2; }
        mutants+=("$n")
    done
else
    for f in "$mdir"/*.mut; do
        [ -f "$f" ] || continue
        n=$(basename "$f" .mut)
        [ $fast = 1 ] && [ "$(hdr "$f" fast)" != yes ] && continue
        mutants+=("$n")
    done
fi
[ ${#mutants[@]} -gt 0 ] || { echo "run.sh: no mutants in $mdir" >&2; exit 2; }
if [ $list = 1 ]; then
    for n in "${mutants[@]}"; do
        f=$mdir/$n.mut
        flags=
        [ "$(hdr "$f" fast)" = yes ] && flags="$flags fast"
        [ "$(hdr "$f" mpi)" = yes ] && flags="$flags mpi"
        printf '%-26s %s%s\n' "$n" "$(summary "$f")" "${flags:+ [${flags# }]}"
    done
    exit 0
fi

# apply.pl MUT TREE [--check]: apply the mutant's blocks to TREE, each search
# text replaced where it occurs exactly once; exit 3 with the reason when it
# does not apply (and apply nothing), 2 for a malformed mutant.
apply_pl='
use strict; use warnings;
my ($mut, $tree, $check) = @ARGV;
open(my $fh, "<", $mut) or die "$mut: $!\n";
my @lines = <$fh>; close $fh;
my (@edits, $file, $mode, $search, $replace);
my $ln = 0;
for my $l (@lines) {
    $ln++;
    if ($l =~ /^\@\@\@ search\s*$/) {
        defined $file or do { print "line $ln: a search block before any file: line\n"; exit 2 };
        $mode = "s"; $search = ""; next;
    }
    if ($l =~ /^\@\@\@ replace\s*$/) {
        ($mode // "") eq "s" or do { print "line $ln: replace without search\n"; exit 2 };
        $mode = "r"; $replace = ""; next;
    }
    if ($l =~ /^\@\@\@ end\s*$/) {
        ($mode // "") eq "r" or do { print "line $ln: end without replace\n"; exit 2 };
        push @edits, [$file, $search, $replace, $ln]; undef $mode; next;
    }
    if (defined $mode) { if ($mode eq "s") { $search .= $l } else { $replace .= $l } next }
    if ($l =~ /^\@\@\@/) { print "line $ln: unknown marker $l"; exit 2 }
    if ($l =~ /^file:\s*(\S+)\s*$/) { $file = $1; next }
}
defined $mode and do { print "unterminated block\n"; exit 2 };
@edits or do { print "no search/replace block\n"; exit 2 };
my %text;
for my $e (@edits) {
    my ($f, $s, $r, $at) = @$e;
    $s ne "" or do { print "block ending at line $at: empty search text\n"; exit 2 };
    $s ne $r or do { print "block ending at line $at: the replacement is the search text\n"; exit 2 };
    if (!exists $text{$f}) {
        open(my $in, "<", "$tree/$f") or do {
            my ($first) = grep { /\S/ } split /\n/, $s;
            $first =~ s/^\s+//;
            print "$f: no such file\n$first\n";
            exit 3;
        };
        local $/; $text{$f} = <$in>; close $in;
    }
    my ($n, $p) = (0, 0);
    while (($p = index($text{$f}, $s, $p)) >= 0) { $n++; $p += length $s }
    if ($n != 1) {
        my ($first) = grep { /\S/ } split /\n/, $s;
        $first =~ s/^\s+//;
        printf "%s: the search text of the block ending at line %d is found %d times (its first line: \"%s\")\n%s\n",
            $f, $at, $n, $first, $first;
        exit 3;
    }
    my $i = index($text{$f}, $s);
    substr($text{$f}, $i, length $s) = $r;
}
exit 0 if defined $check;
for my $f (keys %text) {
    open(my $out, ">", "$tree/$f.mut-new") or die "$f: $!\n";
    print $out $text{$f}; close $out or die "$f: $!\n";
    rename("$tree/$f.mut-new", "$tree/$f") or die "$f: $!\n";
}
exit 0;
'

# stale_why TREE OUTPUT: the reason (first line of OUTPUT), and where the
# first line of the search text is now (its second line), if anywhere
stale_why() {
    local why first at
    why=$(printf '%s\n' "$2" | sed -n 1p)
    first=$(printf '%s\n' "$2" | sed -n 2p)
    if [ -n "$first" ]; then
        at=$(cd "$1" && grep -rnF -- "$first" src formats 2> /dev/null | cut -d: -f1,2 | head -3 |
            paste -sd' ')
        if [ -n "$at" ]; then why="$why; that line is now at $at"
        else why="$why; that line is nowhere in src/ or formats/"; fi
    fi
    echo "$why"
}

if [ $stale = 1 ]; then
    nst=0
    for n in "${mutants[@]}"; do
        why=$(perl -e "$apply_pl" "$mdir/$n.mut" "$top" --check) ||
            { printf '%-26s STALE         %s\n' "$n" "$(stale_why "$top" "$why")"; nst=$((nst + 1)); }
    done
    echo "mutants: ${#mutants[@]}, $nst stale"
    [ $nst = 0 ]
    exit
fi

# ---- the builds -------------------------------------------------------------------
B=$(cd "$B" 2> /dev/null && pwd) || { echo "run.sh: no build directory $B" >&2; exit 2; }
[ -f "$B/Makefile" ] && [ -f "$B/config.status" ] ||
    { echo "run.sh: $B is not a configured build directory (run from the build, or -b)" >&2; exit 2; }
srcdir_of() { sed -n 's/^abs_top_srcdir = //p' "$1/Makefile"; }
S=$(srcdir_of "$B")
[ "$(cd "$S" && pwd)" = "$top" ] ||
    { echo "run.sh: $B builds $S, not this tree ($top)" >&2; exit 2; }
suite_of() { # the tests of a build (TESTS)
    printf 'print-tests:\n\t@echo $(TESTS)\n' | make -s -C "$1" -f Makefile -f - print-tests
}
# a build configured --with-mpi has the MPI tests in its suite
is_mpi_build() { [ -f "$1/Makefile" ] && suite_of "$1" | grep -q 'tests/mpi/'; }
need_mpi=0
for n in "${mutants[@]}"; do [ "$(hdr "$mdir/$n.mut" mpi)" = yes ] && need_mpi=1; done
mpi_why=
if [ $need_mpi = 1 ]; then
    [ -z "$MPIB" ] && [ -d "$top/build-mpi" ] && MPIB=$top/build-mpi
    if [ -z "$MPIB" ]; then
        mpi_why="no MPI build (.ci/setup mpi makes build-mpi/; or -m DIR)"
    elif ! MPIB=$(cd "$MPIB" 2> /dev/null && pwd) || ! is_mpi_build "$MPIB"; then
        mpi_why="$MPIB is not a build configured --with-mpi"
    elif [ "$(cd "$(srcdir_of "$MPIB")" && pwd)" != "$top" ]; then
        mpi_why="$MPIB builds another tree"
    elif ! command -v mpirun > /dev/null 2>&1; then
        mpi_why="mpirun not found (.ci/setup mpi installs OpenMPI)"
    fi
    [ -n "$mpi_why" ] && MPIB=
else
    MPIB=
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lumx-mutants.XXXXXX") || exit 2
child=
cleanup() {
    [ -n "$child" ] && kill -TERM "$child" 2> /dev/null && wait "$child" 2> /dev/null
    child=
    if [ $keep = 1 ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
trap 'echo; echo "run.sh: interrupted" >&2; exit 130' INT TERM HUP

# run LOG CMD...: in the background (so that ^C is seen at once), under the
# timeout; returns its status (124: timed out)
run() {
    local log=$1
    shift
    timeout -k 10 "$tmo" "$@" > "$log" 2>&1 < /dev/null &
    child=$!
    wait "$child"
    local rc=$?
    child=
    return $rc
}

# The copy: W/tree is the source, each build at the same place relative to
# it (or W/build-N when outside the tree), W/shared the tree's ../shared.
W=$tmp/w P=$tmp/pristine
builds=("$B")
[ -n "$MPIB" ] && builds+=("$MPIB")
declare -A place
k=0
for b in "${builds[@]}"; do
    case $b/ in
    "$top"/*) place[$b]=$W/tree/${b#"$top"/} ;;
    *) k=$((k + 1)); place[$b]=$W/build-$k ;;
    esac
done
echo "mutants: copying $top and its builds to $tmp"
mkdir -p "$W/tree"
[ -e "$top/../shared" ] && ln -s "$(cd "$top/../shared" && pwd)" "$W/shared"
for e in "$top"/* "$top"/.[!.]*; do
    [ -e "$e" ] || continue
    case ${e##*/} in .git | autom4te.cache) continue ;; esac
    [ -d "$e" ] && [ -f "$e/config.status" ] && continue # a build
    cp -a "$e" "$W/tree/" || exit 2
done
for b in "${builds[@]}"; do
    d=${place[$b]}
    mkdir -p "$(dirname "$d")"
    cp -a "$b" "$d" || exit 2
    rm -f "$d"/tests/*/*.log "$d"/tests/*/*.trs "$d"/test-suite.log
    # the generated files name the tree by absolute path: the copy's instead
    # (config.status first, so that the Makefile stays the newer)
    for g in config.status Makefile; do
        sed -i -e "s|$b|$d|g" -e "s|$top|$W/tree|g" "$d/$g"
    done
done
mbuild() { # the build copy for a mutant
    if [ "$(hdr "$mdir/$1.mut" mpi)" = yes ]; then echo "${place[$MPIB]}"; else echo "${place[$B]}"; fi
}
# the tests a mutant is checked with
tests_of() {
    local t
    t=$(hdr "$mdir/$1.mut" tests)
    if [ $all_tests = 1 ]; then echo ALL; else echo "$t"; fi
}
# build D [TESTS]: everything the tests need; the unit test programs are
# built by their log rules, fuzz-replay only for tests/fuzz/replay.sh
build_for() {
    local d=$1 log=$2
    run "$log" make -C "$d" -j"$jobs" all
}
# check D LOG TESTS: run the tests; no check programs beyond what they need
check() {
    local d=$1 log=$2 t=$3
    if [ "$t" = ALL ]; then
        run "$log" make -C "$d" -j"$jobs" check
    else
        local extra=(check_PROGRAMS=)
        case " $t " in *" tests/fuzz/replay.sh "*) ;; *) extra+=(check_DATA=) ;; esac
        run "$log" make -C "$d" -j"$jobs" check-TESTS TESTS="$t" "${extra[@]}"
    fi
}
# failures D: "test: first failing line" for each test that failed
failures() {
    local d=$1 trs res b
    for trs in "$d"/tests/*/*.trs; do
        [ -f "$trs" ] || continue
        # a TAP test (a .tst file, a cmocka binary) has a result per line
        # or test case; the whole test failed when its global result says so
        res=$(sed -n 's/^:global-test-result: //p' "$trs" | head -1)
        case $res in FAIL | ERROR | XPASS) ;; *) continue ;; esac
        b=${trs%.trs}
        local why where
        if grep -q '^\[ RUN      \] ' "$b.log" 2> /dev/null; then
            # cmocka: the first failing test, its message and where
            # (messages go to stderr: "ERROR: msg" or "[  ERROR   ] --- msg")
            why=$(grep -m1 '^\[  FAILED  \] ' "$b.log" | sed 's/^\[  FAILED  \] //')
            where=$(grep -m1 -oE '\[   LINE   \] --- [^ ]*' "$b.log" | sed 's/.*--- //; s|.*/||; s/:$//')
            local msg
            msg=$(grep -m1 -oE '(ERROR: |\[  ERROR   \] --- ).*' "$b.log" |
                sed 's/^ERROR: //; s/^\[  ERROR   \] --- //; s/ *\[   LINE   \] --- .*//')
            why="$why${where:+ ($where)}${msg:+: $msg}"
        else
            why=$(grep -m1 -E '^FAIL|^not ok|FAIL:|^ERROR|Assertion' "$b.log" 2> /dev/null)
        fi
        echo "${b#"$d"/}${why:+: $(echo "$why" | cut -c1-100)}"
    done
}

# ---- the tree brought up to date, and the baseline ------------------------------------
declare -A union
for n in "${mutants[@]}"; do
    [ "$(hdr "$mdir/$n.mut" mpi)" = yes ] && [ -z "$MPIB" ] && continue
    d=$(mbuild "$n")
    union[$d]="${union[$d]:-} $(tests_of "$n")"
done
t0=$(date +%s)
for d in "${!union[@]}"; do
    echo "mutants: building ${d#"$W"/}"
    if ! run "$tmp/build.log" make -C "$d" -j"$jobs" all; then
        tail -30 "$tmp/build.log"
        echo "run.sh: the unmutated copy does not build" >&2
        exit 2
    fi
    t=$(echo "${union[$d]}" | tr ' ' '\n' | sed '/^$/d' | sort -u | tr '\n' ' ')
    case " $t " in *" ALL "*) t=ALL ;; esac
    union[$d]=$t
    echo "mutants: baseline: ${t% }"
    check "$d" "$tmp/base.log" "${t% }"
    bad=$(failures "$d")
    if [ -n "$bad" ] || ! grep -q '^# PASS' "$tmp/base.log"; then
        echo "$bad"
        tail -20 "$tmp/base.log"
        echo "run.sh: the tests fail without any mutant: fix that first" >&2
        exit 2
    fi
    skipped=$(grep -l '^:test-result: SKIP' "$d"/tests/*/*.trs 2> /dev/null | sed "s|^$d/||; s|\.trs$||")
    [ -n "$skipped" ] && echo "mutants: WARNING: skipped without a mutant (what they would kill survives):" $skipped
    rm -f "$d"/tests/*/*.log "$d"/tests/*/*.trs "$d"/test-suite.log
done
declare -A suite
for d in "${!union[@]}"; do suite[$d]=" $(suite_of "$d") "; done
mv "$W" "$P"
echo "mutants: ready in $(($(date +%s) - t0)) s; ${#mutants[@]} mutants"

# ---- the mutants -------------------------------------------------------------------
nk=0 ns=0 nst=0 nbf=0 nsk=0
res_lines=()
for n in "${mutants[@]}"; do
    f=$mdir/$n.mut
    m0=$(date +%s)
    if [ "$(hdr "$f" mpi)" = yes ] && [ -z "$MPIB" ]; then
        nsk=$((nsk + 1))
        line=$(printf '%-26s SKIPPED       %s' "$n" "$mpi_why")
        echo "$line"
        res_lines+=("$line")
        continue
    fi
    rm -rf "$W"
    cp -a "$P" "$W" || exit 2
    d=$(mbuild "$n")
    t=$(tests_of "$n")
    status= detail=
    if [ -z "$t" ]; then
        status=STALE detail="it names no tests (tests: line)"
    elif [ "$t" != ALL ]; then
        for x in $t; do
            case ${suite[$d]} in *" $x "*) ;; *) status=STALE detail="$x is not a test of the suite" ;; esac
        done
    fi
    if [ -z "$status" ]; then
        why=$(perl -e "$apply_pl" "$f" "$W/tree")
        case $? in
        0) ;;
        3) status=STALE detail=$(stale_why "$W/tree" "$why") ;;
        *) status=STALE detail="malformed: $why" ;;
        esac
    fi
    if [ -z "$status" ] && ! build_for "$d" "$tmp/mbuild.log"; then
        status=BUILD-FAILED detail=$(grep -m1 -E 'error' "$tmp/mbuild.log" | cut -c1-110)
    fi
    if [ -z "$status" ]; then
        check "$d" "$tmp/mcheck.log" "$t"
        rc=$?
        killers=$(failures "$d")
        if [ $rc = 124 ] || [ $rc = 137 ]; then
            status=KILLED detail="timeout: the tests ran over $tmo s${killers:+; $killers}"
        elif [ -n "$killers" ]; then
            status=KILLED detail=$(echo "$killers" | head -3 | paste -sd';' | sed 's/;/; /g')
        elif grep -q '^# PASS' "$tmp/mcheck.log"; then
            status=SURVIVED detail="passed: $t"
        else
            status=BUILD-FAILED detail="the tests did not run: $(grep -m1 -iE 'error|no rule' "$tmp/mcheck.log" | cut -c1-100)"
        fi
    fi
    case $status in
    KILLED) nk=$((nk + 1)) ;;
    SURVIVED) ns=$((ns + 1)) ;;
    STALE) nst=$((nst + 1)) ;;
    *) nbf=$((nbf + 1)) ;;
    esac
    line=$(printf '%-26s %-13s %s  (%d s)' "$n" "$status" "$detail" $(($(date +%s) - m0)))
    echo "$line"
    res_lines+=("$line")
done
rm -rf "$W"

ran=$((${#mutants[@]} - nsk))
echo
echo "mutants: ${#mutants[@]}: $nk killed, $ns survived, $nst stale, $nbf build-failed, $nsk skipped" \
    "($(($(date +%s) - t0)) s)"
if [ $ran -gt 0 ]; then
    echo "kill rate: $nk/$ran = $(awk -v k=$nk -v n=$ran 'BEGIN { printf "%.1f", 100 * k / n }') %"
fi
[ $nsk -gt 0 ] && echo "SKIPPED $nsk mutants (MPI): $mpi_why: they prove nothing here"
if [ $((ns + nst + nbf)) -gt 0 ]; then
    echo "not killed:"
    for l in "${res_lines[@]}"; do
        case $l in *" SURVIVED "* | *" STALE "* | *" BUILD-FAILED "*) echo "  $l" ;; esac
    done
    exit 1
fi
exit 0
