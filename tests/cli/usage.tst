# The front end: help, version, usage on bad arguments (exit 2).
0 | Usage: lumx <command> | $LUMX --help
0 | zstd | $LUMX --version
0 | OpenEXRCore | $LUMX --version
2 | Usage: lumx <command> | $LUMX
2 | unknown command | $LUMX frobnicate
2 | unknown command | $LUMX help frobnicate
# every command in the table prints its manual page for `help CMD`, its usage for
# `CMD --help`, and exits 2 with the usage on missing arguments
0 | . | for c in $($LUMX --help | awk '/^Commands:/{f=1;next} /^$/{f=0} f{print $1}'); do $LUMX help $c | grep -q "^       lumx-$c - " || { echo "no manual page: $c"; exit 1; }; $LUMX $c --help | grep -q "^Usage: lumx $c" || exit 1; $LUMX $c > /dev/null 2>&1; [ $? = 2 ] || { echo "no exit 2: $c"; exit 1; }; done
0 | info | $LUMX --help | grep -c '^  [a-z]' | grep -qv '^0$' && echo info
2 | --threads: expected | $LUMX convert --threads 0 $FIX/ok-small.lmx x.lmx
2 | --mem: expected | $LUMX convert --mem lots $FIX/ok-small.lmx x.lmx
2 | --tile: expected | $LUMX convert --tile 5 $FIX/ok-small.lmx x.lmx
2 | unknown format | $LUMX convert --to png $FIX/ok-small.lmx x.lmx
2 | bad option | $LUMX info --no-such-option $FIX/ok-small.lmx
2 | expected IN and OUT | $LUMX convert $FIX/ok-small.lmx
2 | --shape | $LUMX gen --shape 3 x.lmx
2 | expected a tolerance | $LUMX cmp --rtol -1 a b
