#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of annual renderings (issue: images): a 256 x 256 image view
# matrix (145 Klems bins), a blind's T, a daylight matrix of MF:4 and a year of
# skies with the nights zero (8760 steps, 4380 lit), the product
#     Vimg 65536x145 . T 145x145 . D 145x2306 . S 2306x8760    (3 components)
# written (a) as one pixels x time steps LMX matrix, zstd level 1 and raw
# tiles (--level 0), (b) as 8760
# EXR frames (half, zip; dark frames written too, as pictures of zeros), and
# (c) what Radiance's dctimestep writes, 8760 HDR frames.  For each: wall
# time, peak RSS and bytes written; next to them, in the same run, the
# bound: a bare cblas_sgemm doing the multiply-adds of the lit steps
# (3 x 65536 x 4380 x 145, OpenBLAS on all cores), and writing the same
# bytes with dd.  Goal of the issue: LMX within 2x of the GEMM bound, peak
# RSS under 512 MB.
#   bench/bench_image.sh [path/to/lumx]    (BENCH_DIR: where; about 12 GB free)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-image}
mkdir -p "$W"
cc -O2 -o "$W/peakrss" "$here/peakrss.c"
BLAS_CF=$(pkg-config --cflags openblas 2>/dev/null || true)
BLAS_LF=$(pkg-config --libs openblas 2>/dev/null || echo -lopenblas)
# shellcheck disable=SC2086
cc -O2 $BLAS_CF -o "$W/gemm_bare" "$here/gemm_bare.c" $BLAS_LF
cd "$W"
run() { "$W/peakrss" "$@" 2>&1 >/dev/null | sed -n 's/^peakrss: //p'; } # "<s> s <MiB> MiB"
secs() { echo "$1" | awk '{print $1}'; }
mib() { echo "$1" | awk '{print $3}'; }
bytes() { du -cb "$@" | tail -1 | cut -f1; }

echo "lumx: $("$L" --version | head -1); $(nproc) cores; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
K='klems basis=full normal=0,1,0 up=0,0,1'
[ -f V.lmx ] || "$L" gen --no-history --shape 65536x145 --seed 6 --range 0:0.001 \
    --rows "pixel width=256 height=256" --cols "$K" V.lmx
[ -f T.lmx ] || "$L" gen --no-history --shape 145x145 --seed 2 --range 0:0.01 \
    --rows "$K" --cols "$K" T.lmx
[ -f D.lmx ] || "$L" gen --no-history --shape 145x2306 --seed 3 --rows "$K" \
    --cols "sky mf=4 ground=first" D.lmx
[ -f S.lmx ] || "$L" gen --no-history --shape 2306x8760 --seed 4 --night \
    --rows "sky mf=4 ground=first" --units radiance S.lmx

lit=$("$L" slice --daylight S.lmx | "$L" info - | awk '/^dimensions/ { print $4 }')
FLOP=$(awk -v n="$lit" 'BEGIN { printf "%.0f", 2 * 3 * 65536 * n * 145 }')
gb=$("$W/gemm_bare" 65536 "$lit" 145 2 | awk '{print $2}')
bound=$(awk -v a="$gb" 'BEGIN { printf "%.2f", 3 * a }')

rm -rf lmx exr hdr && mkdir lmx exr hdr
r_n=$(run "$L" timestep V.lmx T.lmx D.lmx S.lmx -o /dev/null --to float)
r_z=$(run "$L" timestep V.lmx T.lmx D.lmx S.lmx -o /dev/null --to lmx)
r_0=$(run "$L" timestep --level 0 V.lmx T.lmx D.lmx S.lmx -o lmx/year.lmx)
b_0=$(bytes lmx)
r_l=$(run "$L" timestep V.lmx T.lmx D.lmx S.lmx -o lmx/year.lmx)
b_l=$(bytes lmx)
r_e=$(run "$L" timestep V.lmx T.lmx D.lmx S.lmx -o 'exr/frame_%04d.exr')
b_e=$(bytes exr)
n_e=$(find exr -name '*.exr' | wc -l)
rm -rf exr
r_h=$(run "$L" timestep V.lmx T.lmx D.lmx S.lmx -o 'hdr/frame_%04d.hdr')
b_h=$(bytes hdr)
n_h=$(find hdr -name '*.hdr' | wc -l)
rm -rf hdr
t_cat=$(run sh -c "dd if=lmx/year.lmx of=lmx/copy bs=4M 2>/dev/null && rm lmx/copy")
raw=$(awk 'BEGIN { printf "%.0f", 65536 * 8760 * 3 * 4 }')

echo
echo "Vimg.T.D.S: 65536 pixels x 8760 steps x 3 ($raw raw bytes of float; $lit steps lit)"
printf '  bare cblas_sgemm, 3 x 65536 x %s x 145 (the lit steps): %7.2f s  %5.1f GFLOP/s\n' \
    "$lit" "$bound" "$(awk -v f="$FLOP" -v t="$bound" 'BEGIN { print f / t / 1e9 }')"
printf '  dd copy of the LMX result to a file:                  %7.2f s\n' "$(secs "$t_cat")"
printf '  the product alone (Radiance float to /dev/null):      %7.2f s = %4.2fx the GEMM bound\n' \
    "$(secs "$r_n")" "$(awk -v a="$(secs "$r_n")" -v b="$bound" 'BEGIN { print a / b }')"
printf '  the product as LMX (zstd 1) to /dev/null:              %7.2f s = %4.2fx the GEMM bound\n' \
    "$(secs "$r_z")" "$(awk -v a="$(secs "$r_z")" -v b="$bound" 'BEGIN { print a / b }')"
for x in "one LMX matrix (zstd 1):$r_l:$b_l:1" "one LMX matrix (raw tiles):$r_0:$b_0:1" "EXR frames (half, PIZ):$r_e:$b_e:$n_e" \
    "HDR frames (as dctimestep):$r_h:$b_h:$n_h"; do
    n=$(echo "$x" | cut -d: -f1) r=$(echo "$x" | cut -d: -f2) b=$(echo "$x" | cut -d: -f3)
    f=$(echo "$x" | cut -d: -f4)
    t=$(secs "$r")
    printf '  -> %-27s %7.2f s = %4.2fx the GEMM bound  peak RSS %6.1f MiB  %6.0f MB in %s file(s)\n' \
        "$n" "$t" "$(awk -v a="$t" -v b="$bound" 'BEGIN { print a / b }')" "$(mib "$r")" \
        "$(awk -v b="$b" 'BEGIN { print b / 1e6 }')" "$f"
done
rm -rf lmx
