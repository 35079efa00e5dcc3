#!/bin/sh
# SPDX-License-Identifier: MIT
# Citations of the format documents name sections that exist.
#
# Every section sign followed by a number (N, N.M, a range N-M, or an
# appendix letter) in the sources, tests, manual pages, examples, benchmarks
# and the two documents themselves that refers to formats/radiance.md or
# formats/lmx.md must be a heading of that document, and nothing may cite
# the research notes outside the project (the name "radiance" "-formats",
# joined, anywhere in the tree).  Which document a section sign refers to:
#   * "DOC <sign>N", "DOC, section N", and the ", <sign>M" / "-M" /
#     " and <sign>M" that continue such a citation (DOC = [formats/]radiance.md
#     or [formats/]lmx.md);
#   * in the two documents, a bare <sign>N is a section of the document itself;
#   * elsewhere, a bare <sign>N refers to the document last named in the same
#     file (so a file must name the document before citing its sections), and
#     after "RFC n" to that RFC (not checked).
# A checker that accepts everything would pass too, so it is first run on
# planted citations, good and bad, and must judge each of them right.  (This
# file writes the sign as an escape, so that its own text is not a citation.)
set -u
: "${SRCDIR:?}"
LC_ALL=C
export LC_ALL
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-cite.XXXXXX")
trap 'rm -rf "$work"' EXIT
bad_name="radiance""-formats"
S=$(printf '\302\247')

# check ROOT FILE...: print one line per bad citation; exit 1 if any.
check() {
    root=$1
    shift
    for d in radiance lmx; do
        [ -f "$root/formats/$d.md" ] || { echo "formats/$d.md is missing"; return 1; }
    done
    awk -v bad_name="$bad_name" -v root="$root/" -v SEC="$S" '
    function sections(doc, path,    l, w) {
        while ((getline l < path) > 0) {
            if (l !~ /^#+ /)
                continue
            w = l
            sub(/^#+ +/, "", w)
            sub(/[ \t].*/, "", w)
            sub(/\.$/, "", w)
            if (w ~ /^([0-9]+|[A-Z])(\.[0-9]+)*$/)
                have[doc SUBSEP w] = 1
        }
        close(path)
    }
    function cite(doc, n, where) {
        if (doc == "") {
            printf "%s: \"%s%s\" names no document (write formats/radiance.md %s%s or formats/lmx.md %s%s)\n", where, SEC, n, SEC, n, SEC, n
            nbad++
        } else if (doc != "ext" && !((doc SUBSEP n) in have)) {
            printf "%s: formats/%s.md has no section %s\n", where, doc, n
            nbad++
        }
    }
    BEGIN {
        sections("radiance", root "formats/radiance.md")
        sections("lmx", root "formats/lmx.md")
        TOKEN = "(formats/)?(radiance|lmx)\\.md|RFC [0-9]+|" SEC " ?([0-9]+|[A-Z])(\\.[0-9]+)*(-([0-9]+|[A-Z])(\\.[0-9]+)*)?|section [0-9]+(\\.[0-9]+)*"
    }
    FNR == 1 {
        rel = FILENAME
        if (index(rel, root) == 1)
            rel = substr(rel, length(root) + 1)
        self = rel == "formats/radiance.md" ? "radiance" : rel == "formats/lmx.md" ? "lmx" : ""
        cur = self
    }
    {
        where = rel ":" FNR
        if (index($0, bad_name)) {
            printf "%s: cites the research notes outside the project (%s); cite formats/radiance.md\n", where, bad_name
            nbad++
        }
        line = $0
        prev = ""      # the document a following citation may continue
        while (match(line, TOKEN)) {
            gap = substr(line, 1, RSTART - 1)
            tok = substr(line, RSTART, RLENGTH)
            line = substr(line, RSTART + RLENGTH)
            cont = prev != "" && gap ~ /^[ ,;]*((and|or|to) +)?$/
            if (tok ~ /\.md$/) {
                prev = tok ~ /radiance/ ? "radiance" : "lmx"
                if (self == "")
                    cur = prev
                continue
            }
            if (tok ~ /^RFC/) {
                prev = "ext"
                if (self == "")
                    cur = "ext"
                continue
            }
            if (tok ~ /^section/) {
                if (cont) {
                    n = tok
                    sub(/^section +/, "", n)
                    cite(prev, n, where)
                } else
                    prev = ""
                continue
            }
            doc = cont ? prev : self != "" ? self : cur
            n = substr(tok, length(SEC) + 1)
            sub(/^ /, "", n)
            m = split(n, part, "-")
            for (i = 1; i <= m; i++)
                cite(doc, part[i], where)
            prev = cont ? prev : (self != "" ? "" : doc)
        }
    }
    END { exit nbad > 0 }' "$@"
}

# ---- the checker on planted citations ------------------------------------------------
mkdir -p "$work/t/formats" "$work/t/src"
plant() { sed "s/@S/$S/g" > "$work/t/$1"; }
plant formats/radiance.md <<'END'
# R

## 1. One

### 1.2 Sub

## 2. Two

## A. App

See @S1.2 and formats/lmx.md @S3.
END
plant formats/lmx.md <<'END'
# L

## 3. Three

### 4.1 Sub

See @S3, @S4.1.
END
plant src/good.c <<'END'
/* formats/radiance.md @S1.2, @S2 and @SA; formats/lmx.md @S3-4.1 (@S4.1). */
/* later, bare: @S4.1 and @S3 (of the document named last) */
/* RFC 8878 @S3.1.1 is not ours */
/* (formats/lmx.md, section 3) */
END
plant src/bad.c <<'END'
/* @S1 before any document is named */
/* formats/radiance.md @S1.3 */
/* radiance.md @S3, @S9 */
/* lmx.md @S3-5 */
/* formats/lmx.md, section 7 */
END
printf '/* see %s %s3 */\n' "$bad_name" "$S" > "$work/t/src/old.c"
fails=0
if ! out=$(check "$work/t" "$work/t/formats/radiance.md" "$work/t/formats/lmx.md" \
    "$work/t/src/good.c"); then
    echo "FAIL: the checker refuses good citations:"
    echo "$out"
    fails=$((fails + 1))
fi
out=$(check "$work/t" "$work/t/src/bad.c" "$work/t/src/old.c")
n=$(printf '%s\n' "$out" | grep -c .)
# bad.c: line 1, 1.3, 3, 9, 5 and section 7 (6); old.c: the name, and its
# section sign, which then names no document (2)
for want in "bad.c:1: \"${S}1\" names no document" 'bad.c:2: formats/radiance.md has no section 1.3' \
    'bad.c:3: formats/radiance.md has no section 3' 'bad.c:3: formats/radiance.md has no section 9' \
    'bad.c:4: formats/lmx.md has no section 5' 'bad.c:5: formats/lmx.md has no section 7' \
    'old.c:1: cites the research notes' "old.c:1: \"${S}3\" names no document"; do
    printf '%s\n' "$out" | grep -qF "$want" || { echo "FAIL: the checker missed: $want"; fails=$((fails + 1)); }
done
[ "$n" = 8 ] || {
    echo "FAIL: the checker reported $n problems on the planted files, expected 8:"
    printf '%s\n' "$out"
    fails=$((fails + 1))
}

# ---- the tree ----------------------------------------------------------------------------
cd "$SRCDIR" || exit 1
files=$(find src formats tests man examples bench .ci README.md Makefile.am configure.ac \
    -type f ! -name '*.log' ! -name '*.trs' ! -name '*.o' ! -path '*/.libs/*' \
    ! -path '*/.deps/*' 2>/dev/null | sort | while read -r f; do grep -Il . "$f"; done)
nfiles=$(printf '%s\n' "$files" | grep -c .)
# a wrong SRCDIR must not pass for a clean tree
[ "$nfiles" -gt 100 ] || { echo "FAIL: only $nfiles text files found under $SRCDIR"; exit 1; }
# shellcheck disable=SC2086
if ! out=$(check "$SRCDIR" $files); then
    printf '%s\n' "$out"
    fails=$((fails + 1))
fi
# shellcheck disable=SC2086
nsigns=$(cat $files | grep -o "$S" | wc -l)
echo "$nfiles files, $nsigns section signs"
[ $fails = 0 ] || exit 1
echo "every citation of formats/radiance.md and formats/lmx.md names a section that exists"
