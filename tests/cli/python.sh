#!/bin/sh
# SPDX-License-Identifier: MIT
# python/lumx.py against the C reader (tests/python/test_lumx.py): every
# fixture, files lumx makes in every tiling, type, codec and axis, streams,
# damage, the pure-Python zstd decoder and XXH64.  SKIP (77) without a
# python3 that imports numpy (.ci/setup installs Debian's python3-numpy).
: "${LUMX:?}" "${SRCDIR:?}" "${FIXTURES:?}"
py=$(sh "$SRCDIR/tests/python/findpy.sh") || {
    echo "SKIP: no python3 that imports numpy (apt-get install python3-numpy)"
    exit 77
}
echo "python: $py ($("$py" -c 'import sys, numpy; print(sys.version.split()[0], "numpy", numpy.__version__)'))"
exec "$py" "$SRCDIR/tests/python/test_lumx.py"
