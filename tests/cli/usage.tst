# The front end: help, version, usage on bad arguments (exit 2).
0 | Usage: lumx <command> | $LUMX --help
0 | zstd | $LUMX --version
0 | OpenEXRCore | $LUMX --version
0 | cairo 1. | $LUMX --version
# whether MPI is built in, as configure decided (Makefile.am sets LUMX_MPI_BUILT)
0 | . | $LUMX --version | grep "^MPI: ${LUMX_MPI_BUILT:?} (" > /dev/null
2 | Usage: lumx <command> | $LUMX
2 | unknown command | $LUMX frobnicate
2 | unknown command | $LUMX help frobnicate
# every command in the table prints its manual page for `help CMD`, its usage for
# `CMD --help`, and exits 2 with the usage on missing arguments
# (28 commands today: a --help whose list cannot be read must not pass by running no loop)
0 | . | cs=$($LUMX --help | awk '/^Commands:/{f=1;next} /^$/{f=0} f{print $1}') && test $(echo $cs | wc -w) -ge 28 || fail "--help lists: $cs"; for c in $cs; do $LUMX help $c | grep "^       lumx-$c - " > /dev/null || fail "no manual page: $c"; $LUMX $c --help | grep "^Usage: lumx $c" > /dev/null || fail "no usage: $c"; want 2 $LUMX $c > /dev/null 2>&1; done
0 |   info       describe a matrix | $LUMX --help
2 | --threads: expected | $LUMX convert --threads 0 $FIX/ok-small.lmx x.lmx
2 | --mem: expected | $LUMX convert --mem lots $FIX/ok-small.lmx x.lmx
2 | --tile: expected | $LUMX convert --tile 5 $FIX/ok-small.lmx x.lmx
2 | unknown format | $LUMX convert --to png $FIX/ok-small.lmx x.lmx
# getopt's own messages name the command as users type it; a bad value is
# "lumx CMD: --opt: expected WHAT, got "ARG"" for every option
2 | lumx info: unrecognized option '--no-such-option' | $LUMX info --no-such-option $FIX/ok-small.lmx
2 | lumx image: option '--cols' requires an argument | $LUMX image split x.lmx --cols
2 | lumx cmp: --rtol: expected a tolerance >= 0, got "-1" | $LUMX cmp --rtol -1 a b
2 | expected IN and OUT | $LUMX convert $FIX/ok-small.lmx
2 | --shape | $LUMX gen --shape 3 x.lmx
