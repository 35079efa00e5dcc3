# Bad input: a clear message naming the file (and position), exit 1, and no
# output file left behind.
1 | bad-magic.lmx: unknown format | $LUMX convert $FIX/bad-magic.lmx x.mtx
1 | truncated or unfinished | $LUMX convert $FIX/truncated-no-end.lmx x.mtx
1 | tile 0,0 (2 x 3) at byte 119: checksum mismatch | $LUMX convert $FIX/bad-checksum.lmx x.mtx
1 | checksum mismatch | cat $FIX/bad-checksum.lmx | $LUMX convert - x.mtx
1 | payload of 1099511627776 bytes is impossible | $LUMX convert $FIX/tile-claims-1tb.lmx x.mtx
1 | payload of 1099511627776 bytes is impossible | cat $FIX/tile-claims-1tb.lmx | $LUMX convert - x.mtx
1 | truncated | $LUMX convert $FIX/truncated.mtx x.lmx
1 | truncated inside row 0 | cat $FIX/truncated.mtx | $LUMX convert - x.lmx
1 | without the blank line | $LUMX info $FIX/no-blank-line.mtx
1 | no NCOLS= | $LUMX info $FIX/ncols-missing.mtx
1 | header line 2: NROWS= | $LUMX info $FIX/dims-overflow.mtx
1 | not-a-matrix.txt: unknown format | $LUMX info $FIX/not-a-matrix.txt
1 | No such file | $LUMX info does-not-exist.lmx
1 | is a directory | $LUMX info .
1 | command failed | $LUMX convert '!exit 3' x.lmx
# plain info verifies what it reads (header, index, end record); --check
# reads every tile and names the damaged file and where, checking the rest
0 | ok-small.lmx: ok, 9 tiles verified | $LUMX info --check $FIX/ok-small.lmx
1 | bad-checksum.lmx: tile 0,0 (2 x 3) at byte 119: checksum mismatch | $LUMX info --check $FIX/bad-checksum.lmx
1 | ok-small.lmx: ok | $LUMX info --check $FIX/bad-checksum.lmx $FIX/ok-small.lmx
1 | stdin: tile 0,0 (2 x 3) at byte 119: checksum mismatch | $LUMX info --check - < $FIX/bad-checksum.lmx
1 | values read | $LUMX info --check $FIX/ok-ascii-2x3.mtx $FIX/bad-checksum.lmx
1 | no end record | head -c 1000 $FIX/ok-small.lmx > t.lmx && $LUMX info t.lmx
1 | index record: checksum mismatch | $LUMX gen --shape 300x300 --tile 100x100 g.lmx && printf Z | dd of=g.lmx bs=1 seek=$(($(wc -c < g.lmx) - 60)) conv=notrunc 2>/dev/null && $LUMX info g.lmx
# the previous file under the output name is untouched by a failed write
1 | checksum mismatch | echo keep > x.mtx && $LUMX convert $FIX/bad-checksum.lmx x.mtx
# a reader that goes away stops a filter quietly, dying of SIGPIPE as coreutils
# and Radiance's filters do (128 + 13: what a shell shows under pipefail), in
# every writer: Radiance binary and ascii, LMX, .npy, CSV, and text (metrics)
141 | quiet | $LUMX gen --shape 3000x3000 --to float - 2>e | head -c 100 > /dev/null && [ ! -s e ] && echo quiet
141 | quiet | $LUMX gen --shape 3000x300 --to ascii - 2>e | head -c 100 > /dev/null && [ ! -s e ] && echo quiet
141 | quiet | $LUMX gen --shape 3000x3000 - 2>e | head -c 100 > /dev/null && [ ! -s e ] && echo quiet
141 | quiet | $LUMX gen --shape 3000x3000 --to npy - 2>e | head -c 100 > /dev/null && [ ! -s e ] && echo quiet
141 | quiet | $LUMX gen --shape 3000x300 --to csv - 2>e | head -c 100 > /dev/null && [ ! -s e ] && echo quiet
0 | quiet | $LUMX gen --shape 3000x146 g.lmx && $LUMX sky --mf 1 $FIX/ok-day.epw s.lmx && $LUMX timestep -o t.lmx g.lmx s.lmx && $LUMX lux -o l.lmx t.lmx && want 141 $LUMX metrics -o - l.lmx 2>e | head -c 10 > /dev/null && [ ! -s e ] && echo quiet
# out of memory, through the library's hook that LUMX_FAIL_ALLOC=N arms from
# the environment (tests/fault/fault_mem.sh sweeps it): a message, exit 1
1 | lumx gen: out of memory | LUMX_FAIL_ALLOC=1 $LUMX gen --shape 3x3 x.lmx
