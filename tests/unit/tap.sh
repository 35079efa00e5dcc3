#!/bin/sh
# SPDX-License-Identifier: MIT
# A cmocka test binary as a TAP producer for automake's tap-driver.sh, so
# that every unit test is counted in the summary and a skip() is a SKIP, not
# a silent PASS of the whole binary.  cmocka 1.1 prints a skipped test as
# "not ok N # SKIP name", which TAP (and the driver) count as a failure: it
# is rewritten "ok N # SKIP name".  The binary's own exit status (the number
# of failed tests, or a crash) is passed on for the driver to check.
CMOCKA_MESSAGE_OUTPUT=TAP
export CMOCKA_MESSAGE_OUTPUT
exec 4>&1
s=$( { { "$@"; echo $? >&3; } | sed 's/^not ok \([0-9][0-9]*\) # SKIP/ok \1 # SKIP/' >&4; } 3>&1)
exit "$s"
