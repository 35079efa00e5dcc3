#!/bin/sh
# SPDX-License-Identifier: MIT
# Print the path of a python3 that imports numpy, for the tests of
# python/lumx.py and of .npy interop: configure's $PYTHON, then Debian's
# /usr/bin/python3, then python3 on PATH (which may be a pyenv or venv one
# without numpy).  Exit 1 when there is none (the callers then SKIP).
for p in ${PYTHON:+"$PYTHON"} /usr/bin/python3 python3; do
    case $p in : | '') continue ;; esac
    command -v "$p" > /dev/null 2>&1 || continue
    "$p" -c 'import numpy' > /dev/null 2>&1 || continue
    command -v "$p"
    exit 0
done
exit 1
