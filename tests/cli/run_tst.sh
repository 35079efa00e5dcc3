#!/bin/sh
# SPDX-License-Identifier: MIT
# Data-driven CLI tests: a TAP producer (automake runs it under tap-driver.sh),
# one TAP test per line of a .tst file, so that every line is counted and a
# skipped line is a SKIP in the summary.
#
#     run_tst.sh FILE.tst          run the lines (TAP on stdout; exit 1 if any failed)
#     run_tst.sh --lint FILE...    only lint the lines (exit 1 if any is rejected)
#
# A line is
#     EXIT | PATTERN | COMMAND
# COMMAND runs under sh, its stdin /dev/null, in a directory of its own (created
# for the line, empty, removed after it), with $LUMX, $FIX (fixtures/), $SHARED
# and a TMPDIR of its own.  Blank lines and lines starting with # are ignored.
# A line "SHARED" marks the lines after it as needing ../shared/ (they, and only
# they, may use $SHARED); when it is absent each is reported "ok N # SKIP".
#
# EXIT is lumx's own exit status, not the shell's: $LUMX is a stand-in that runs
# lumx and records each run's status.  The line passes when
#   * EXIT = 0: every lumx run exited 0 and so did COMMAND (the checks chained
#     after lumx with && count);
#   * EXIT = N > 0: exactly one lumx run exited N, every other one 0 (COMMAND's
#     own status is not looked at: in `$LUMX ... | head` it is head's);
#     runs under `want` (below) are not counted here;
#   * PATTERN (a fixed string; "." for none, allowed only with EXIT 0) occurs in
#     COMMAND's stdout or stderr;
#   * a lumx run that exits non-zero changed nothing in the directory it ran in:
#     no file new, removed, rewritten or renamed over (the files its own stdin,
#     stdout and stderr are redirected to excepted), so that "nothing is left
#     under the output name" and "the previous file is untouched" are checked on
#     every failing line without being written;
#   * no lumx temporary (.NAME.XXXXXX, lumx-spill.XXXXXX) is left in the line's
#     directory and its TMPDIR is empty at the end;
#   * no helper below called fail.
# Helpers available to COMMAND:
#   fail MSG...        fail the line whatever the statuses (`... || fail "why"`)
#   want N CMD...      run CMD (a $LUMX ...) expecting exit N, e.g. inside a loop;
#                      a run under `want` is not counted by the EXIT rule above
#   skip REASON...     report the line as SKIP (a facility is missing)
#   need TOOL...       skip unless every TOOL is installed
#   need_pty           skip unless script(1) can create a pseudo-terminal
# A lint (also run alone by --lint, and on every file before its lines run)
# rejects, as a failed line, the forms that cannot fail as they claim:
#   * $? (the harness compares lumx's status and looks for leftovers itself);
#   * `exit` other than `|| exit N` with a constant N > 0 (`exit $r`, a
#     trailing `exit 1`, `|| exit 0` for a missing tool: use need/skip);
#   * a `;` that discards a status that can be a failure: allowed only after
#     plain assignments (K='...';), after a segment that cannot go on failing
#     (its last command is fail, want, skip or need, or it ends in `|| fail MSG`
#     or `|| exit N`), and before `}`, `)`, do or then;
#   * a loop body that can go on failing (a loop keeps its last iteration's
#     status): end it with `|| exit 1` or `|| fail MSG` (bodies of echo and
#     printf only, which make fixture data, are allowed);
#   * `|| true`, `|| :`, `|| echo ...` (`[ ! -e x ] || echo LEFT`), `! $LUMX`,
#     `&`, `if` (a condition can skip its checks silently);
#   * an awk program that exits without an END rule (on empty input it exits 0);
#   * `$LUMX ... | grep -q` (grep stops reading and lumx may die of a broken
#     pipe: grep ... > /dev/null);
#   * a line without $LUMX, or running lumx other than as $LUMX ($BUILDDIR/lumx),
#     EXIT > 0 with ".", $SHARED outside a SHARED block,
#     a line in a SHARED block without $SHARED (skipped for nothing).
set -u

# The lint, over whole files: prints "FILE:LINE: reason" per rejected line.
lint() {
    awk '
function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t]+$/, "", s); return s }
function bad(msg) { printf "%s:%d: %s\n", FILENAME, FNR, msg; nbad++ }
function isop(t) { return t == "&&" || t == "||" || t == ";" || t == "|" || t == "&" || t == ";;" }
# The command with quoted text replaced by Q, cut into words and operators
# (tok[1..ntok]); awk programs (single-quoted after awk) checked on the way.
function tokenize(s,    n, i, c, u, q, start, w, two, seg) {
    u = ""; q = ""; n = length(s)
    for (i = 1; i <= n; i++) {
        c = substr(s, i, 1)
        if (q == "\047") {
            if (c == "\047") {
                if (awkprog && substr(s, start, i - start) ~ /exit/ && substr(s, start, i - start) !~ /END/)
                    bad("an awk program that exits needs an END rule (on empty input it exits 0)")
                q = ""; u = u "Q"
            }
            continue
        }
        if (q == "\"") {
            if (c == "\\") i++
            else if (c == "\"") { q = ""; u = u "Q" }
            continue
        }
        if (c == "\\") { i++; u = u "E"; continue }
        if (c == "\047") {
            seg = u; sub(/.*(\|\||&&|[;|(])/, "", seg)
            awkprog = seg ~ /(^|[ \t])awk([ \t]|$)/
            q = c; start = i + 1; continue
        }
        if (c == "\"") { q = c; continue }
        u = u c
    }
    if (q != "") bad("unbalanced quotes")
    ntok = 0; n = length(u); i = 1
    while (i <= n) {
        c = substr(u, i, 1); two = substr(u, i, 2)
        if (c == " " || c == "\t") { i++; continue }
        if (two == "&&" || two == "||" || two == ";;" || two == "$(") { tok[++ntok] = two; i += 2; continue }
        if (c == ";" || c == "|" || c == "&" || c == "(" || c == ")") { tok[++ntok] = c; i++; continue }
        w = ""
        while (i <= n) {
            c = substr(u, i, 1)
            if (substr(u, i, 3) == "$((") {
                # arithmetic: one word up to the matching ))
                depth = 0
                for (; i <= n; i++) {
                    c = substr(u, i, 1); w = w c
                    if (c == "(") depth++
                    else if (c == ")" && --depth == 0) { i++; break }
                }
                continue
            }
            if (c == " " || c == "\t" || c == ";" || c == "|" || c == "(" || c == ")") break
            if (c == "$" && substr(u, i + 1, 1) == "(") break
            if (c == "&" && w !~ /[<>]$/) break
            w = w c; i++
        }
        tok[++ntok] = w
    }
}
FNR == 1 { shared = 0 }
# Whether a segment (the items between two `;`) cannot go on after a failure:
# plain assignments; a last command fail, skip, need, need_pty or want; or a
# last `|| fail ...` / `|| exit N` / `|| { ...safe... }`.  A group counts as
# one item, G+ when its own last segment is safe, G- when not.
function segsafe(it, n,    j, last, op, lw, all) {
    if (n == 0) return 1
    all = 1
    for (j = 1; j <= n; j++) if (it[j] !~ /^[A-Za-z_][A-Za-z0-9_]*=([^$`]|\$\(\()*$/) all = 0
    if (all) return 1
    last = 1; op = ""
    for (j = 1; j <= n; j++) if (it[j] == "&&" || it[j] == "||" || it[j] == "|") { last = j + 1; op = it[j] }
    lw = it[last]
    if (lw == "for" || lw == "while" || lw == "until")
        for (j = last; j <= n; j++) if (it[j] ~ /^G[+-]$/) lw = it[j]
    if (op == "&&" || op == "|") return 0
    return lw == "G+" || lw == "fail" || lw == "skip" || lw == "need" || lw == "need_pty" ||
        lw == "want" || (op == "||" && lw == "exit")
}
# a loop body of echo and printf only (the data of a fixture) cannot hide a check
function echoes(it, n,    j, first) {
    first = 1
    for (j = 1; j <= n; j++) {
        if (first && it[j] != "echo" && it[j] != "printf") return 0
        first = it[j] == "&&" || it[j] == "||" || it[j] == "|"
    }
    return 1
}
function show(it, n,    j, r) {
    r = ""
    for (j = 1; j <= n; j++) r = r (r == "" ? "" : " ") (it[j] ~ /^G[+-]$/ ? "{...}" : it[j])
    return r
}
# The tokens from i to the closer of the group they are in (or the end):
# every `;` inside must not discard a status that can be a failure, and a loop
# body must end safely (a loop keeps the status of its last iteration only).
# Returns the index of the closer; gsafe tells whether the group is safe.
function level(i, closer,    it, nit, t, nx, cl) {
    nit = 0
    while (i <= ntok) {
        t = tok[i]
        if (closer != "" && t == closer) break
        if (t == "{" || t == "(" || t == "$(" || t == "do") {
            cl = t == "{" ? "}" : t == "do" ? "done" : ")"
            i = level(i + 1, cl)
            it[++nit] = gsafe ? "G+" : "G-"
            i++
            continue
        }
        if (t == ";" || t == ";;") {
            nx = (i < ntok) ? tok[i + 1] : ""
            if (nx == "do" || nx == "then" || nx == closer) { i++; continue }
            if (!segsafe(it, nit))
                bad("`;` discards the status of \"" show(it, nit) "\" (chain with &&, or end it with || fail MSG)")
            nit = 0; i++
            continue
        }
        it[++nit] = t; i++
    }
    gsafe = segsafe(it, nit)
    if (closer == "done" && !gsafe && !echoes(it, nit))
        bad("a loop keeps only its last iteration\047s status: end its body with || exit 1 (or fail MSG)")
    return i
}
/^[ \t]*$/ || /^#/ { next }
$0 == "SHARED" { shared = 1; next }
{
    line = $0
    if (index(line, "|") == 0) { bad("expected EXIT | PATTERN | COMMAND"); next }
    ex = trim(substr(line, 1, index(line, "|") - 1)); rest = substr(line, index(line, "|") + 1)
    if (index(rest, "|") == 0) { bad("expected EXIT | PATTERN | COMMAND"); next }
    pat = trim(substr(rest, 1, index(rest, "|") - 1)); cmd = substr(rest, index(rest, "|") + 1)
    if (ex !~ /^[0-9]+$/ || ex + 0 > 255) bad("EXIT must be a number 0..255")
    if (pat == "") bad("empty PATTERN (\".\" for none)")
    if (ex + 0 != 0 && pat == ".") bad("a failure must name the message it prints (PATTERN)")
    if (index(cmd, "$LUMX") == 0) bad("runs no $LUMX: the status compared is lumx\047s")
    if (cmd ~ /BUILDDIR|\/lumx([ \t"\047;|&)]|$)/) bad("runs lumx other than as $LUMX: its status and leftovers would not be checked")
    if (!shared && cmd ~ /\$\{?SHARED/) bad("uses $SHARED outside a SHARED block (it would fail, not skip, without ../shared)")
    if (shared && cmd !~ /\$\{?SHARED/) bad("does not use $SHARED: put it before the SHARED line (it would be skipped without ../shared)")
    if (index(cmd, "$?")) bad("$? taken by hand: the harness compares lumx\047s status (EXIT) and checks leftovers itself")
    tokenize(cmd)
    level(1, "")
    for (k = 1; k <= ntok; k++) {
        t = tok[k]; nx = (k < ntok) ? tok[k + 1] : ""
        if (t == "&") bad("`&` runs in the background: its status is lost")
        if (t == "if") bad("`if` can skip its checks silently: chain them with && (or need/skip)")
        if (t == "!" && index(nx, "$LUMX")) bad("`! $LUMX` passes on any failure, a crash too: give its status in EXIT (or want N)")
        if (t == "|" && nx == "grep" && k + 2 <= ntok && tok[k + 2] ~ /^-[A-Za-z]*q/) {
            inlumx = 0
            for (j = k - 1; j >= 1 && tok[j] != "&&" && tok[j] != "||" && tok[j] != ";" && tok[j] != "$(" &&
                 tok[j] != "(" && tok[j] != "{" && tok[j] != "do" && tok[j] != "then"; j--)
                if (index(tok[j], "$LUMX")) inlumx = 1
            if (inlumx)
                bad("`$LUMX ... | grep -q` stops reading at the first match and lumx may die of a broken pipe: grep ... > /dev/null")
        }
        if (t == "||" && (nx == "true" || nx == ":" || nx == "echo" || nx == "printf"))
            bad("`|| " nx "` hides the failure before it")
        if (t == "exit") {
            if (k == 1 || tok[k - 1] != "||")
                bad("`exit` sets the status by hand: only `|| exit N` is allowed (or fail MSG)")
            else if (nx != "" && !isop(nx) && nx != "}" && nx != ")" && nx !~ /^[1-9][0-9]*$/)
                bad("`|| exit " nx "`: only a constant N > 0 (a missing facility is skip/need)")
        }
    }
}
END { exit nbad > 0 }
' "$@"
}

if [ "${1:-}" = --lint ]; then
    shift
    lint "$@"
    exit
fi

tst=$1
: "${LUMX:?}" "${FIXTURES:?}"
FIX=$FIXTURES
SHARED=${SHARED:-}
base=${tst##*/}
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-tst.XXXXXX") || exit 2
trap 'rm -rf "$work"' EXIT

# The $LUMX the lines see: the real one, its status appended to
# $LUMX_TST_DIR/runs ("STATUS WANT ARGS"), and when it fails, what it changed
# in its working directory appended to $LUMX_TST_DIR/left.  Directories are
# listed by name only (their mtime moves when a temporary comes and goes).
# The listing before the run is made only when a failure is expected (a line
# with EXIT > 0, or under want): elsewhere a failing lumx fails the line.
mkdir "$work/bin"
cat > "$work/bin/lumx" << EOF
#!/bin/sh
w=\${LUMX_TST_WANT:--}
unset LUMX_TST_WANT
r=\$LUMX_TST_DIR
cd -P .
snap() { find "\$PWD" -mindepth 1 \\( -type d -printf 'd %p\\n' \\) -o -printf '%y %p %i %s %T@\\n' 2> /dev/null; }
# only where a failure is expected: elsewhere a failing lumx fails the line anyway
t=
[ "\$LUMX_TST_SNAP\$w" != 0- ] && t=\$r/snap.\$\$ && snap > "\$t"
$LUMX "\$@"
s=\$?
if [ \$s != 0 ] && [ -n "\$t" ]; then
    snap > "\$r/snap2.\$\$"
    awk -v io="\$(readlink -f /proc/\$\$/fd/0 /proc/\$\$/fd/1 /proc/\$\$/fd/2 2> /dev/null)" -v s=\$s -v cmd="lumx \$*" '
        BEGIN { n = split(io, f, "\\n"); for (i = 1; i <= n; i++) skip[f[i]] = 1 }
        FILENAME == ARGV[1] { a[\$2] = \$0; next }
        { b[\$2] = \$0 }
        END {
            for (p in b) if (!(p in skip)) {
                if (!(p in a)) print "  " cmd " (exit " s ") left " p
                else if (a[p] != b[p]) print "  " cmd " (exit " s ") changed " p
            }
            for (p in a) if (!(p in b) && !(p in skip)) print "  " cmd " (exit " s ") removed " p
        }' "\$r/snap.\$\$" "\$r/snap2.\$\$" >> "\$r/left"
    rm -f "\$r/snap2.\$\$"
fi
[ -n "\$t" ] && rm -f "\$t"
printf '%s %s %s\n' "\$s" "\$w" "\$*" >> "\$r/runs"
exit \$s
EOF
chmod +x "$work/bin/lumx"

helpers='fail() { printf "fail: %s\n" "$*"; : > "$LUMX_TST_DIR/failed"; exit 1; }
skip() { printf "%s\n" "$*" > "$LUMX_TST_DIR/skip"; exit 77; }
need() { for _t in "$@"; do command -v "$_t" > /dev/null 2>&1 || skip "$_t is not installed"; done; }
need_pty() { need script; script -qec true /dev/null < /dev/null > /dev/null 2>&1 || skip "no pseudo-terminal (script -qec true fails)"; }
want() { _w=$1; shift; LUMX_TST_WANT=$_w "$@"; _s=$?; [ "$_s" = "$_w" ] || fail "exit $_s, want $_w: $*"; }
'

lint "$tst" > "$work/lint"
linted=" $(sed 's/^.*:\([0-9][0-9]*\): .*/\1/' "$work/lint" | tr '\n' ' ') "
have_shared=0
[ -d "$SHARED/reference" ] && have_shared=1
plan=$(grep -c -v -e '^[[:space:]]*$' -e '^#' -e '^SHARED$' "$tst") || plan=0
echo "1..$plan"

# trim VAR: leading and trailing blanks off the value of VAR
trim() {
    eval "_v=\$$1"
    while :; do case $_v in ' '* | '	'*) _v=${_v#?} ;; *' ' | *'	') _v=${_v%?} ;; *) break ;; esac; done
    eval "$1=\$_v"
}

# diag TEXT: TEXT as TAP diagnostics (so that no line of it reads as a result)
diag() { printf '%s\n' "$1" | head -${2:-40} | sed 's/^/#   /'; }

# add REASON: one more reason why the line failed
add() { why="$why${why:+
}$1"; }

n=0 fails=0 skipped=0 need_shared=0 line=0
while IFS= read -r l; do
    line=$((line + 1))
    case $l in '' | '#'*) continue ;; SHARED) need_shared=1; continue ;; esac
    case $l in *[![:space:]]*) ;; *) continue ;; esac
    n=$((n + 1))
    want=${l%%|*} rest=${l#*|}
    pat=${rest%%|*} cmd=${rest#*|}
    trim want
    trim pat
    desc="$base:$line exit $want \"$pat\""
    case $desc in *'#'*) desc=$(printf '%s' "$desc" | sed 's/#/\\#/g') ;; esac
    case $linted in *" $line "*)
        fails=$((fails + 1))
        echo "not ok $n - $desc"
        diag "lint: $(grep "^[^:]*:$line: " "$work/lint" | sed 's/^[^:]*:[0-9]*: //')"
        diag "command: $cmd"
        continue
    esac
    if [ $need_shared = 1 ] && [ $have_shared = 0 ]; then
        skipped=$((skipped + 1))
        echo "ok $n - $desc # SKIP ../shared/ is not present (SHARED=$SHARED)"
        continue
    fi
    d=$work/$n
    mkdir "$d" "$d/w" "$d/tmp"
    : > "$d/runs"
    out=$(cd "$d/w" && PATH=$PATH LUMX=$work/bin/lumx FIX=$FIX SHARED=$SHARED \
        LUMX_TST_DIR=$d LUMX_TST_SNAP=$want TMPDIR=$d/tmp sh -c "$helpers$cmd" 2>&1 < /dev/null)
    got=$?
    if [ -e "$d/skip" ]; then
        skipped=$((skipped + 1))
        echo "ok $n - $desc # SKIP $(head -1 "$d/skip")"
        rm -rf "$d"
        continue
    fi
    why= runs=0 wrong=0 nz=0 st=
    while read -r rs rw _; do
        runs=$((runs + 1))
        if [ "$rw" != - ]; then
            [ "$rs" = "$rw" ] || wrong=$((wrong + 1))
        elif [ "$rs" != 0 ]; then
            nz=$((nz + 1)) st=$rs
        fi
    done < "$d/runs"
    [ $runs = 0 ] && add "lumx never ran"
    [ $wrong = 0 ] || add "$wrong lumx run(s) under want exited otherwise"
    if [ "$want" = 0 ]; then
        [ $nz = 0 ] || add "a lumx run exited $st (want 0)"
        [ $got = 0 ] || add "the command exited $got (want 0)"
    elif [ $nz != 1 ]; then
        add "$nz lumx runs exited non-zero (want exactly one, exit $want)"
    elif [ "$st" != "$want" ]; then
        add "lumx exited $st (want $want)"
    fi
    if [ "$pat" != "." ]; then
        case $out in *"$pat"*) ;; *) add "pattern not found" ;; esac
    fi
    [ -s "$d/left" ] && add "a failing lumx changed its directory:
$(cat "$d/left")"
    [ -e "$d/failed" ] && add "fail was called"
    tmps=$(cd "$d" && find w tmp -mindepth 1 \( -path 'tmp/*' -o -name '.*.??????' -o -name 'lumx-spill.*' \) \
        -print | head -5)
    [ -n "$tmps" ] && add "temporaries left: $(echo $tmps)"
    if [ -z "$why" ]; then
        echo "ok $n - $desc"
    else
        fails=$((fails + 1))
        echo "not ok $n - $desc"
        diag "$why"
        diag "command: $cmd"
        diag "lumx runs (status, want, arguments):
$(cut -c1-200 "$d/runs")" 20
        diag "output (exit $got):
$out"
    fi
    rm -rf "$d"
done < "$tst"
if [ $n != "$plan" ]; then
    echo "Bail out! $base: planned $plan lines, read $n"
    exit 2
fi
echo "# $base: $n lines, $fails failed, $skipped skipped"
[ $fails = 0 ]
