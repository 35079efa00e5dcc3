#!/bin/sh
# SPDX-License-Identifier: MIT
# The export list of the shared liblumx is the public API: every function
# and object declared in the installed headers (src/include/lumx/*.h as
# Makefile.am installs them) is defined in liblumx.so, and liblumx.so
# defines nothing else.  liblumx is built with -fvisibility=hidden and the
# public declarations say LUMX_API, so a declaration without the mark is
# missing from the library and an internal function given the mark is an
# extra: both fail here.  (The front end links the shared library, so an
# internal it still called would fail its link before this runs.)
#
# The declarations are read from the headers run through the C
# preprocessor with __attribute__ removed: each statement at file scope
# (outside braces) that is not a typedef or static (inline) names a
# function by the identifier before its first parenthesis, or, when it says
# extern, an object by its last identifier.  The checker is first run on a
# planted header, so that one that finds nothing cannot pass.
set -u
: "${SRCDIR:?}" "${BUILDDIR:?}"
LC_ALL=C
export LC_ALL
so=$BUILDDIR/.libs/liblumx.so
command -v nm > /dev/null || { echo "SKIP: nm not installed (binutils)"; exit 77; }
[ -n "${LUMX_CPP:-}" ] || { echo "SKIP: no C preprocessor given (LUMX_CPP; make check sets it)"; exit 77; }
[ -f "$so" ] || { echo "SKIP: $so not built (configured --disable-shared?)"; exit 77; }
[ -n "${LUMX_PUBLIC_HEADERS:-}" ] || { echo "FAIL: LUMX_PUBLIC_HEADERS is empty"; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-exports.XXXXXX")
trap 'rm -rf "$work"' EXIT

# decls DIR FILE.c: the names declared in the headers under DIR that FILE.c includes
decls() {
    # shellcheck disable=SC2086
    $LUMX_CPP -D_GNU_SOURCE -I"$1" '-D__attribute__(x)=' "$2" | awk -v INC="$1/" '
    /^# [0-9]+ "/ { f = $3; gsub(/"/, "", f); ours = (index(f, INC) == 1); next }
    !ours { next }
    { text = text " " $0 }
    function emit(s,    m) {
        if (s ~ /^[ \t]*(typedef|static)[ \t]/) return
        if (s ~ /^[ \t]*extern[ \t]/ && s !~ /\(/) {
            sub(/[ \t]*(\[[^]]*\])*[ \t]*$/, "", s)
            if (match(s, /[A-Za-z_][A-Za-z0-9_]*$/)) print substr(s, RSTART, RLENGTH)
            return
        }
        if (match(s, /[A-Za-z_][A-Za-z0-9_]*[ \t]*\(/) == 0) return
        m = substr(s, RSTART, RLENGTH)
        sub(/[ \t]*\($/, "", m)
        print m
    }
    END {
        n = length(text); depth = 0; stmt = ""
        for (i = 1; i <= n; i++) {
            c = substr(text, i, 1)
            if (c == "{") { depth++; continue }
            if (c == "}") { if (--depth == 0) { emit(stmt); stmt = "" } continue }
            if (depth > 0) continue
            if (c == ";") { emit(stmt); stmt = ""; continue }
            stmt = stmt c
        }
    }' | sort -u
}

# the checker on a planted header: what it must find and what it must not
mkdir -p "$work/plant/p"
cat > "$work/plant/p/p.h" << 'EOF'
#include <stdio.h>
typedef struct p_s { int (*cb)(void *ud); struct { int x; } in; } p_s;
typedef int (*p_fn)(int);
static inline int p_inline(int a) { return a + 1; }
enum p_e { P_A = 1 };
extern const double p_table[9];
__attribute__((visibility("default"))) int p_one(int a);
char *p_two(const char *s,
            size_t n) __attribute__((format(printf, 1, 0)));
void p_three(p_fn f);
EOF
printf '#include "p/p.h"\n' > "$work/plant/p.c"
decls "$work/plant" "$work/plant/p.c" > "$work/plant.txt" || { echo "FAIL: the preprocessor failed on the planted header"; exit 1; }
printf 'p_one\np_table\np_three\np_two\n' > "$work/plant.want"
if ! cmp -s "$work/plant.txt" "$work/plant.want"; then
    echo "FAIL: the checker misreads a planted header (got vs wanted):"
    diff "$work/plant.txt" "$work/plant.want"
    exit 1
fi

: > "$work/all.c"
for h in $LUMX_PUBLIC_HEADERS; do
    printf '#include "lumx/%s"\n' "${h##*/}" >> "$work/all.c"
done
decls "$SRCDIR/src/include" "$work/all.c" > "$work/declared.txt" ||
    { echo "FAIL: the preprocessor failed on the public headers"; exit 1; }
# the symbols the linker itself defines in every shared object (none today
# with GNU ld; named so that another linker's do not count as the API)
nm -D --defined-only "$so" | awk '{ print $NF }' |
    grep -v -x -e _init -e _fini -e _edata -e _end -e __bss_start | sort -u > "$work/exported.txt"
nd=$(wc -l < "$work/declared.txt")
ne=$(wc -l < "$work/exported.txt")
echo "declared in $(echo $LUMX_PUBLIC_HEADERS | wc -w) public headers: $nd; exported by liblumx.so: $ne"
[ "$nd" -gt 100 ] || { echo "FAIL: only $nd declarations found: the reader is broken"; exit 1; }
fails=0
missing=$(comm -23 "$work/declared.txt" "$work/exported.txt")
extra=$(comm -13 "$work/declared.txt" "$work/exported.txt")
if [ -n "$missing" ]; then
    echo "FAIL: declared in a public header but not exported (LUMX_API missing, or not defined):"
    echo "$missing" | sed 's/^/  /'
    fails=1
fi
if [ -n "$extra" ]; then
    echo "FAIL: exported but declared in no public header (internal, yet LUMX_API):"
    echo "$extra" | sed 's/^/  /'
    fails=1
fi
[ $fails -eq 0 ] && echo "ok: the export list is the public headers ($nd names)"
exit $fails
