#!/bin/sh
# SPDX-License-Identifier: MIT
# Docs cannot rot: every example of the manual pages and of README.md is run.
#
# For each page (lumx(1) and one per command of `lumx --help`, as `lumx help
# CMD` renders it, which is what users read): the page must exist and render
# in the roff subset; every long option that `lumx CMD --help` prints must be
# on the page (the common options on lumx(1)); and the "$ " lines of its
# EXAMPLES section are run in order, in a fresh directory holding the files of
# tests/doc/sandbox.sh, with this lumx first on PATH: each must exit 0.
# README.md: the "$ " lines of its ```sh blocks, in order, the same way.
#   tests/doc/examples.sh [CMD...]     (CMD "readme" for README.md; default all)
set -u
: "${LUMX:?}" "${SRCDIR:?}"
work=$(mktemp -d "${TMPDIR:-/tmp}/lumx-doc.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir "$work/bin" "$work/sandbox"
ln -s "$LUMX" "$work/bin/lumx"
PATH=$work/bin:$PATH
export PATH
(cd "$work/sandbox" && sh "$SRCDIR/tests/doc/sandbox.sh" > log 2>&1) || {
    echo "FAIL: the sandbox: $(tail -5 "$work/sandbox/log")"
    exit 1
}
rm -f "$work/sandbox/log"
fails=0 n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fails=$((fails + 1)); echo "FAIL $n - $1"; }

# run FILE-OF-COMMANDS NAME: each line in a shell, in one fresh sandbox copy
run_cmds() {
    d=$work/run-$2
    rm -rf "$d"
    cp -r "$work/sandbox" "$d"
    k=0
    while IFS= read -r cmd; do
        k=$((k + 1))
        if out=$(cd "$d" && sh -c "$cmd" 2>&1 < /dev/null); then
            ok "$2 example $k: $cmd"
        else
            bad "$2 example $k: $cmd"
            printf '%s\n' "$out" | tail -8 | sed 's/^/    /'
        fi
    done < "$1"
    [ "$k" -gt 0 ] || bad "$2: no examples"
    rm -rf "$d"
}

if [ $# -gt 0 ]; then
    pages="$*"
else
    pages="lumx $(lumx --help | awk '/^Commands:/ { on = 1; next } on && /^  [a-z]/ { print $1 } on && /^$/ { exit }') readme"
fi
lumx help > "$work/lumx.txt" 2> "$work/err" || bad "lumx(1) does not render: $(cat "$work/err")"
# the common options (described once, on lumx(1)): what every usage lists after "Common options:"
common=$(lumx info --help | sed -n '/^Common options:/,$p' | grep -o -- '--[a-z][a-z0-9-]*' | sort -u)
for p in $pages; do
    if [ "$p" = readme ]; then
        awk '/^```sh/ { on = 1; next } /^```/ { on = 0 } on && /^\$ / { sub(/^\$ /, ""); print }' \
            "$SRCDIR/README.md" > "$work/cmds"
        run_cmds "$work/cmds" README.md
        continue
    fi
    if [ "$p" = lumx ]; then txt=$work/lumx.txt; else
        txt=$work/$p.txt
        if ! lumx help "$p" > "$txt" 2> "$work/err"; then
            bad "lumx help $p: $(cat "$work/err")"
            continue
        fi
        if ! grep -q "^NAME" "$txt"; then
            bad "$p: no manual page (lumx help $p printed the usage)"
            continue
        fi
        ok "lumx help $p renders man/lumx-$p.1"
        # every option of the usage on the page; only the common ones may be
        # left to lumx(1)
        missing=
        for o in $(lumx "$p" --help | grep -o -- '--[a-z][a-z0-9-]*' | sort -u); do
            grep -qE -- "$o([^a-z0-9-]|$)" "$txt" && continue
            if printf '%s\n' $common | grep -qx -- "$o"; then
                grep -qE -- "$o([^a-z0-9-]|$)" "$work/lumx.txt" && continue
            fi
            missing="$missing $o"
        done
        if [ -z "$missing" ]; then ok "$p: every option of --help is documented"
        else bad "$p: options of --help missing from the page:$missing"; fi
    fi
    awk '/^[A-Z]/ { on = ($0 == "EXAMPLES") } on && /^ +\$ / { sub(/^ +\$ /, ""); print }' \
        "$txt" > "$work/cmds"
    run_cmds "$work/cmds" "$p"
done
echo "$n checks, $fails failed"
[ "$fails" = 0 ]
