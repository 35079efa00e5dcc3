#!/bin/sh
# SPDX-License-Identifier: MIT
# python/lumx.py against the C reader on one LMX file of about 100 MB
# (1000 x 8760 x 3 float32 random values: 100 MiB raw, 82 MiB of zstd tiles),
# side by side in one run: the whole matrix, one column, one row, one
# element; and annual sky matrices (which compress, as results do: MF:2, 58
# MiB raw, and MF:1, 15 MiB) with libzstd and with the pure-Python zstd
# decoder.
#
#   sh bench/bench_python.sh [path/to/lumx] [PYTHON]
#
# Times are wall-clock seconds, the best of 3 (the machine may be shared).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
L=${1:-$top/build/lumx}
PY=${2:-$(sh "$top/tests/python/findpy.sh")} || { echo "no python3 with numpy" >&2; exit 1; }
d=$(mktemp -d "${TMPDIR:-/tmp}/lumx-bench-py.XXXXXX")
trap 'rm -rf "$d"' EXIT
cd "$d"
"$L" gen --shape 1000x8760x3 big.lmx
"$L" weather --clear weather.wea
"$L" sky -q -m 2 weather.wea sky2.lmx
"$L" sky -q -m 1 weather.wea sky1.lmx
"$L" convert big.lmx big.npy
ls -l big.lmx big.npy sky2.lmx sky1.lmx | awk '{ printf "%-10s %6.1f MiB\n", $NF, $5 / 1048576 }'
best() { # best of 3 wall-clock times of a command
    b=
    for i in 1 2 3; do
        s=$(date +%s.%N)
        sh -c "$1" > /dev/null
        e=$(date +%s.%N)
        b=$(echo "$s $e ${b:-1e9}" | awk '{ t = $2 - $1; print (t < $3 ? t : $3) }')
    done
    printf '%-58s %7.3f s\n' "$2" "$b"
}
best "'$L' convert --threads 1 --to npy big.lmx - > /dev/null" "C reader, 1 thread: big.lmx -> .npy on /dev/null"
best "'$L' convert --to npy big.lmx - > /dev/null" "C reader, all cores: big.lmx -> .npy on /dev/null"
PYP="import sys; sys.path.insert(0, '$top/python'); import lumx, numpy as np"
best "'$PY' -c \"$PYP; lumx.load('big.lmx')\"" "python lumx.load(big.lmx) (zstd: $("$PY" -c "$PYP; print(lumx.zstd_backend())"))"
best "'$PY' -c \"$PYP; np.load('big.npy')\"" "python np.load(big.npy) (raw bytes, for scale)"
best "'$PY' -c \"$PYP\"" "python: import lumx and numpy only"
best "'$PY' -c \"$PYP; m = lumx.open('big.lmx'); m[:, 4000]\"" "python m[:, 4000] (one column: 12 tiles)"
best "'$PY' -c \"$PYP; m = lumx.open('big.lmx'); m[500]\"" "python m[500] (one row: a row of 9 tiles)"
best "'$PY' -c \"$PYP; m = lumx.open('big.lmx'); m[10, 20]\"" "python m[10, 20] (one tile)"
best "'$L' convert --threads 1 --to npy sky2.lmx - > /dev/null" "C reader, 1 thread: sky2.lmx (MF:2) -> .npy"
best "'$PY' -c \"$PYP; lumx.load('sky2.lmx')\"" "python lumx.load(sky2.lmx) with libzstd"
best "'$PY' -c \"$PYP; lumx.load('sky1.lmx')\"" "python lumx.load(sky1.lmx: MF:1) with libzstd"
best "LUMX_PY_ZSTD=python '$PY' -c \"$PYP; lumx.load('sky1.lmx')\"" "python lumx.load(sky1.lmx: MF:1) with zstd in Python"
