#!/bin/sh
# SPDX-License-Identifier: MIT
# The map of the source tree in README.md ("## The source tree": one table
# row a folder, what lives there and which folders it may use) is what the
# library's objects do: every symbol an object of folder F leaves undefined
# and another folder G defines must have G in F's "may use" column.  Read
# from the objects (nm of the convenience library liblumx_core), not from
# #include lines, so that a call through a public header counts as much as
# one through an internal header.  The front end is not in the table's
# rules: it links the shared liblumx, which exports only the public API
# (tests/cli/exports.sh).  The checker is first run on a planted archive
# with one allowed and one forbidden reference, so that a checker that finds
# nothing cannot pass.  Last, pairs of files that must not know each other
# ($apart below) may share nothing but the public API.
set -u
: "${SRCDIR:?}" "${BUILDDIR:?}"
LC_ALL=C
export LC_ALL
ar=$BUILDDIR/.libs/liblumx_core.a
command -v nm > /dev/null || { echo "SKIP: nm not installed (binutils)"; exit 77; }
[ -f "$ar" ] || { echo "SKIP: $ar not built (configured --disable-static?)"; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-layers.XXXXXX")
trap 'rm -rf "$work"' EXIT

# rules README: "FOLDER DEP..." per table row of the source-tree section
rules() {
    awk '
    /^## / { in_map = ($0 ~ /^## The source tree/); next }
    in_map && /^\| `/ {
        n = split($0, c, "|")
        f = c[2]; gsub(/[` ]/, "", f); sub(/^src\//, "", f); sub(/\/$/, "", f)
        deps = c[4]; gsub(/[^a-z, ]/, "", deps); gsub(/,/, " ", deps)
        print f, deps
    }' "$1"
}

# folder_of NAME.o: the folder of its source (libtool names the members
# liblumx_core_la-NAME.o)
folders() {
    for f in "$SRCDIR"/formats/*.c "$SRCDIR"/src/*/*.c; do
        [ -f "$f" ] || continue
        d=${f%/*}
        d=${d#"$SRCDIR"/}
        d=${d#src/}
        b=${f##*/}
        echo "liblumx_core_la-${b%.c}.o $d"
    done
}

# check ARCHIVE RULES FOLDERS: one line per forbidden reference; exit 1 if any
check() {
    nm -A --defined-only "$1" 2> /dev/null | awk '$(NF-1) ~ /^[TDBRCV]$/ { print $1, $NF }' > "$work/def"
    nm -A -u "$1" 2> /dev/null | awk '{ print $1, $NF }' > "$work/und"
    awk -v RULES="$2" -v FOLDERS="$3" '
    BEGIN {
        while ((getline l < RULES) > 0) {
            n = split(l, w, " ")
            known[w[1]] = 1
            for (i = 2; i <= n; i++) may[w[1], w[i]] = 1
        }
        while ((getline l < FOLDERS) > 0) { split(l, w, " "); dir[w[1]] = w[2] }
    }
    # "ARCHIVE:MEMBER.o:[ADDRESS]" -> MEMBER.o
    function member(s,    n, p, i) {
        n = split(s, p, ":")
        for (i = n; i > 0; i--) if (p[i] ~ /\.o$/) return p[i]
        return ""
    }
    FILENAME ~ /def$/ { m = member($1); if (m in dir) def[$2] = dir[m]; next }
    {
        m = member($1)
        if (!(m in dir) || !($2 in def)) next
        f = dir[m]; g = def[$2]
        if (f == g) next
        if (!(f in known)) { print "folder " f " (" m ") is not in the map"; bad = 1; next }
        if (!((f, g) in may)) { print f " uses " g ": " m " calls " $2; bad = 1 }
    }
    END { exit bad }' "$work/def" "$work/und"
}

# the checker on a planted archive: a may use b, b may use nothing
mkdir -p "$work/plant"
printf 'int pb(void);\nint pa(void) { return pb(); }\n' > "$work/plant/a.c"
printf 'int pa(void);\nint pb(void) { return 1; }\nint pc(void) { return pa(); }\n' > "$work/plant/b.c"
cc=${LUMX_CC:-cc}
# shellcheck disable=SC2086
if ! (cd "$work/plant" && $cc -c a.c -o liblumx_core_la-a.o && $cc -c b.c -o liblumx_core_la-b.o &&
      ar rc p.a liblumx_core_la-a.o liblumx_core_la-b.o) > "$work/plant.log" 2>&1; then
    echo "SKIP: cannot build the planted archive ($cc, ar):"
    cat "$work/plant.log"
    exit 77
fi
printf 'a b\nb\n' > "$work/plant.rules"
printf 'liblumx_core_la-a.o a\nliblumx_core_la-b.o b\n' > "$work/plant.folders"
check "$work/plant/p.a" "$work/plant.rules" "$work/plant.folders" > "$work/plant.out"
if [ "$(cat "$work/plant.out")" != "b uses a: liblumx_core_la-b.o calls pa" ]; then
    echo "FAIL: the checker misjudges a planted archive; it said:"
    cat "$work/plant.out"
    exit 1
fi

rules "$SRCDIR/README.md" > "$work/rules"
nr=$(wc -l < "$work/rules")
[ "$nr" -ge 8 ] || { echo "FAIL: README.md's source-tree map has $nr rows: is the section there?"; exit 1; }
folders > "$work/folders"
# every folder of sources is in the map
fails=0
for d in $(awk '{ print $2 }' "$work/folders" | sort -u); do
    grep -q "^$d\( \|\$\)" "$work/rules" || { echo "FAIL: folder $d is not in README.md's map"; fails=1; }
done
echo "README.md's map: $nr folders; rules:"
sed 's/^/  /' "$work/rules"
if ! check "$ar" "$work/rules" "$work/folders" > "$work/out"; then
    echo "FAIL: references against README.md's map:"
    sed 's/^/  /' "$work/out"
    fails=1
fi
# Files that must not know each other (issue 13): a product and a slice
# meet only through the select and nonzero_cols hooks of the source
# interface; a call through the public API (lumx_slice_new, exported by
# liblumx.so) is a client's call and allowed.
apart="op_slice:op_matmul op_slice:op_shade op_concat:op_matmul"
so=$BUILDDIR/.libs/liblumx.so
: > "$work/public"
[ -f "$so" ] && nm -D --defined-only "$so" | awk '{ print $NF }' > "$work/public"
for pair in $apart; do
    a=liblumx_core_la-${pair%%:*}.o b=liblumx_core_la-${pair#*:}.o
    for dir in "$a $b" "$b $a"; do
        set -- $dir
        grep -q ":$1:" "$work/def" || { echo "FAIL: $1 is not in $ar"; fails=1; continue; }
        awk -v A="$1" -v B="$2" -v PUB="$work/public" '
        BEGIN { while ((getline l < PUB) > 0) pub[l] = 1 }
        FILENAME ~ /def$/ { if (index($1, ":" A ":")) d[$2] = 1; next }
        index($1, ":" B ":") && ($2 in d) && !($2 in pub) { print B " calls " $2 " of " A; bad = 1 }
        END { exit bad }' "$work/def" "$work/und" || fails=1
    done
done
[ $fails -eq 0 ] && echo "ok: every reference between folders is one README.md's map allows," \
    "and $apart know each other only through the public API"
exit $fails
