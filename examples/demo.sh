#!/bin/sh
# SPDX-License-Identifier: MIT
# The default job.  Until the sky, BSDF and tracer land this is a tour of the
# container and the Radiance interop on data lumx makes itself.
# Usage: examples/demo.sh path/to/lumx srcdir
set -eu
L=$1
out=${DEMO_OUT:-demo-out}
mkdir -p "$out"
cd "$out"
t0=$(date +%s)
step() { printf '\n== %s\n' "$*"; }

step "an annual-sized sky matrix: 2306 patches x 8760 hours, night hours zero"
"$L" gen --shape 2306x8760 --seed 7 --night --cols "time n=8760 start=01-01T00:30 step=60" \
    --rows "sky mf=4 ground=first" --units radiance --components rgb sky.lmx
"$L" info sky.lmx

step "to Radiance float (what gendaymtx -of writes) and back"
"$L" convert sky.lmx sky.smx
"$L" convert sky.smx sky2.lmx
"$L" cmp --exact sky.lmx sky2.lmx
ls -l sky.smx sky.lmx | awk '{print "  " $5 " bytes  " $NF}'

step "Radiance ascii in, LMX out, through a pipe"
"$L" gen --shape 6x145 --seed 3 --to ascii v.mtx
"$L" convert v.mtx - | "$L" info -

t1=$(date +%s)
printf '\nDone in %d s; outputs in %s/\n' $((t1 - t0)) "$(pwd)"
