#!/bin/sh
# configure did not find cmocka: the unit tests cannot run, which is a failure.
echo "cmocka (libcmocka-dev) is missing: unit tests were not built; run .ci/setup check" >&2
exit 1
