#!/bin/sh
# SPDX-License-Identifier: MIT
# The test harness's own tests: run_tst.sh's lint rejects each form of line
# that cannot fail as it claims (and accepts the forms the .tst files use);
# run_tst.sh itself fails a line whose lumx (a stand-in here, made to
# misbehave on request) leaves or changes files on failure, exits otherwise
# than EXIT, or leaves temporaries, and skips only what it must; tap.sh makes
# a cmocka skip a TAP skip.  Without these a harness bug would pass lines.
set -u
: "${SRCDIR:?}"
R=$SRCDIR/tests/cli/run_tst.sh
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-harness.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0 n=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# ---- the lint: each line alone in a file, rejected with its reason ----------
rejects() { # REASON-FRAGMENT LINE: the lint rejects LINE, saying REASON-FRAGMENT
    n=$((n + 1))
    printf '%s\n' "$2" > l.tst
    out=$(sh "$R" --lint l.tst) && { fail "lint accepts: $2"; return; }
    case $out in *"$1"*) ;; *) fail "lint rejects for another reason: $2 -> $out" ;; esac
}
accepts() { # LINE: the lint accepts LINE
    n=$((n + 1))
    printf '%s\n' "$1" > l.tst
    out=$(sh "$R" --lint l.tst) || fail "lint rejects: $1 -> $out"
}
rejects '$? taken by hand' '1 | bad | $LUMX convert a x.mtx; r=$?; [ ! -e x.mtx ] || echo LEFT; exit $r'
rejects '$? taken by hand' '1 | bad | $LUMX view rays x.lmx; r=$?; test ! -e x.lmx && exit $r'
rejects '$? taken by hand' '0 | . | $LUMX sky w.wea gone.lmx; test $? = 1 && test ! -e gone.lmx'
rejects '`|| echo` hides' '1 | bad | $LUMX convert a x.mtx || echo LEFT'
rejects '`exit` sets the status by hand' '1 | broken pipe | $LUMX gen --shape 9x9 - | head -c 1 > /dev/null; exit 1'
rejects '`exit` sets the status by hand' '1 | bad | $LUMX convert a x.mtx && exit 1'
rejects '`exit` sets the status by hand' '0 | . | exit 0 && $LUMX info a'
rejects '`|| exit 0`' '0 | . | command -v script > /dev/null || exit 0 && $LUMX info a'
rejects '`|| exit $r`' '0 | . | $LUMX info a || exit $r'
rejects '`;` discards the status of "$LUMX gen' '1 | x | $LUMX gen g.lmx && $LUMX info g.lmx; test ! -e dc.lmx'
rejects '`;` discards the status of "printf Q > a.txt"' '0 | same | printf "1" > a.txt; $LUMX cmp a.txt a.txt'
rejects '`;` discards the status of "echo Q"' '0 | . | $LUMX info a || { echo "it failed"; exit 1; }'
rejects 'a loop keeps only' '0 | . | for f in a b; do $LUMX info $f; done'
rejects '`;` discards' '0 | . | ( printf x; cat a ) > b && $LUMX info b'
rejects '`;` discards' '0 | . | c=$(cat a); $LUMX info $c'
rejects '`|| true` hides' '0 | . | $LUMX info a || true'
rejects '`|| :` hides' '0 | . | $LUMX info a || :'
rejects '`! $LUMX` passes on any failure' '0 | . | ! $LUMX info a'
rejects 'runs in the background' '0 | . | $LUMX info a & wait'
rejects '`if` can skip' '0 | . | if $LUMX --help | grep matmul > /dev/null; then $LUMX matmul a b; fi'
rejects 'needs an END rule' "0 | . | \$LUMX info --to ascii a | tail -1 | awk '{ exit !(\$1 >= 0) }'"
rejects 'grep -q` stops reading' '0 | . | $LUMX help convert | grep -q lumx-convert'
rejects 'runs no $LUMX' '0 | . | cmp a b'
rejects 'other than as $LUMX' '0 | . | $LUMX info a && $BUILDDIR/lumx info b'
rejects 'other than as $LUMX' '0 | . | $LUMX info a && ../../build/lumx info b'
rejects 'outside a SHARED block' '0 | same | $LUMX info $SHARED/reference/x.mtx'
rejects 'must name the message' '1 | . | $LUMX convert a x.mtx'
rejects 'EXIT must be a number' 'x | . | $LUMX info a'
rejects 'expected EXIT | PATTERN | COMMAND' '0 | $LUMX info a'
rejects 'unbalanced quotes' "0 | . | \$LUMX info 'a"
accepts "1 | bad | printf '1 2\\n' > a.txt && \$LUMX convert a.txt x.lmx"
accepts "0 | same | K='klems basis=full'; T=1; \$LUMX gen --cols \"\$K\" a.lmx && \$LUMX cmp a.lmx a.lmx"
accepts '0 | . | for t in a b; do $LUMX info $t | $LUMX cmp - e || exit 1; done'
accepts '0 | . | for c in a b; do $LUMX help $c | grep x > /dev/null || fail "no page: $c"; want 2 $LUMX $c; done'
accepts '0 | . | for i in $(seq 3); do echo $((i <= 2)); done > s.txt && $LUMX info s.txt'
accepts "0 | . | { printf 'x' && cat a; } > b && \$LUMX info b 2>&1 | grep . > /dev/null"
accepts "0 | . | \$LUMX info a | awk 'NR == 1 { v = \$1 } END { exit !(NR == 1 && v > 0) }'"
accepts '1 | refusing | need_pty && script -qec "$LUMX convert a -" /dev/null'
accepts '0 | . | test -e a && ! cmp -s a b && $LUMX info a'
n=$((n + 1))
printf 'SHARED\n0 | same | $LUMX info x\n' > l.tst
out=$(sh "$R" --lint l.tst) && fail "lint accepts a line without \$SHARED in a SHARED block"
case $out in *"does not use \$SHARED"*) ;; *) fail "lint: a line without \$SHARED in a SHARED block: $out" ;; esac
printf 'SHARED\n0 | same | $LUMX info $SHARED/reference/x\n' > l.tst
n=$((n + 1))
out=$(sh "$R" --lint l.tst) || fail "lint rejects \$SHARED inside a SHARED block: $out"

# ---- run_tst.sh on a stand-in lumx ---------------------------------------------
# fake-lumx VERB ARGS: ok | say TEXT | fail N TEXT | leave F | change F | remove F |
# temp F (leaves .F.XXXXXX, exits 0) | spill (leaves one in $TMPDIR, exits 0) |
# cat (copies stdin)
cat > fake-lumx << 'EOF'
#!/bin/sh
v=$1; shift
case $v in
ok) exit 0 ;;
say) echo "$*"; exit 0 ;;
fail) n=$1; shift; echo "lumx: $*" >&2; exit "$n" ;;
leave) echo x > "$1"; echo "lumx: bad input" >&2; exit 1 ;;
change) echo changed >> "$1"; echo "lumx: bad input" >&2; exit 1 ;;
remove) rm -f "$1"; echo "lumx: bad input" >&2; exit 1 ;;
temp) echo x > ".$1.AbC123"; exit 0 ;;
spill) echo x > "${TMPDIR:-/tmp}/lumx-spill.AbC123"; exit 0 ;;
cat) cat; exit 0 ;;
esac
exit 3
EOF
chmod +x fake-lumx
mkdir fix
# expected result (ok / not / skip) of each line, then the line
cat > cases << 'EOF'
ok   0 | hello | $LUMX say hello
not  0 | hello | $LUMX say goodbye
ok   1 | bad thing | $LUMX fail 1 bad thing
not  1 | bad thing | $LUMX fail 2 bad thing
not  1 | bad thing | $LUMX ok && echo bad thing
ok   2 | usage | $LUMX ok && $LUMX fail 2 usage
not  0 | . | $LUMX ok && false
not  0 | . | $LUMX fail 1 x | cat
ok   1 | broken | $LUMX fail 1 broken | cat
not  1 | x | $LUMX fail 1 x | $LUMX fail 1 y
not  1 | bad input | $LUMX leave x.lmx
not  1 | bad input | echo keep > x.mtx && $LUMX change x.mtx
not  1 | bad input | touch keep && $LUMX remove keep
ok   1 | bad input | echo keep > x.mtx && $LUMX fail 1 bad input x.mtx
ok   1 | bad | $LUMX fail 1 bad 2> err || cat err
ok   1 | bad | $LUMX fail 1 bad > out.txt 2>&1 || cat out.txt
not  0 | . | $LUMX temp x.lmx
not  0 | . | $LUMX spill
ok   0 | . | touch stale && $LUMX ok
ok   0 | . | test ! -e stale && $LUMX ok
ok   0 | . | $LUMX cat > in && test ! -s in
ok   0 | . | want 2 $LUMX fail 2 usage
not  0 | . | want 2 $LUMX fail 1 usage
not  0 | . | want 2 $LUMX leave x
not  0 | . | $LUMX ok && fail boom
not  1 | x | $LUMX fail 1 x || fail boom
skip 0 | . | need no-such-tool-lumx && $LUMX ok
not  0 | . | $LUMX ok; exit 0
not  0 | . | printf x
not  0 | . | true || $LUMX ok
skip 0 | . | $LUMX info $SHARED/x
EOF
sed 's/^[a-z]* *//; $i\
SHARED' cases > run.tst
plan=$(wc -l < cases)
mkdir t
LUMX=$work/fake-lumx FIXTURES=$work/fix SHARED=/nonexistent TMPDIR=$work/t sh "$R" run.tst > tap.txt
rc=$?
[ $rc = 1 ] || fail "run_tst.sh exited $rc with failed lines (want 1)"
grep -q "^1\.\.$plan\$" tap.txt || fail "no plan 1..$plan"
i=0
while read -r want rest; do
    i=$((i + 1)) n=$((n + 1))
    got=$(grep "^\(not \)\?ok $i - " tap.txt)
    case $want:$got in
    ok:"ok $i - "*"# SKIP"*) fail "line $i skipped, want ok: $rest" ;;
    ok:"ok $i - "*) ;;
    not:"not ok $i - "*) ;;
    skip:"ok $i - "*"# SKIP"*) ;;
    *) fail "line $i: want $want, got: $got (line: $rest)" ;;
    esac
done < cases
n=$((n + 2))
grep -A12 "^not ok 11 " tap.txt | grep -q 'leave x.lmx (exit 1) left .*/x.lmx' || fail "a leftover is not named"
# (each line in a directory of its own: the "stale" pair above)
[ -z "$(ls -A t)" ] || fail "run_tst.sh left $(ls -A t) in its TMPDIR"

# ---- tap.sh: a cmocka skip is a TAP skip, the exit status is kept --------------
printf '#!/bin/sh\necho 1..3\necho "ok 1 - a"\necho "not ok 2 # SKIP b"\necho "not ok 3 - c"\nexit 1\n' > fake-unit
chmod +x fake-unit
out=$(sh "$SRCDIR/tests/unit/tap.sh" ./fake-unit)
rc=$?
n=$((n + 1))
[ $rc = 1 ] || fail "tap.sh lost the exit status ($rc)"
printf '%s\n' "$out" | grep -qx 'ok 2 # SKIP b' || fail "tap.sh: skip not rewritten: $out"
printf '%s\n' "$out" | grep -qx 'not ok 3 - c' || fail "tap.sh: failure rewritten: $out"

[ $fails = 0 ] || { echo "$fails of $n harness checks failed"; exit 1; }
echo "harness: $n checks"
