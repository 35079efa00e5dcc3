#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of the matrix algebra (issue: filters and V.T.D.S).
#   bench/bench_matmul.sh [path/to/lumx]     (BENCH_STAGES="product dark error ooc transpose")
# Everything is measured side by side in one run, best of 3 where cheap:
#  product   V 10000x145 . T 145x145 . D 145x2306 . S 2306x8760 (3 components, float,
#            random data): end to end to a Radiance float file and to LMX, peak RSS,
#            GFLOP/s against a bare cblas_sgemm of the same shapes in the same run
#  dark      V 3000x145 . T . D . S with every second hour of S dark, to a Radiance
#            float file and /dev/null, beside reading the inputs, writing the output
#            and a bare cblas_sgemm of the lit hours
#  error     max relative and RMS error against a float64 reference, with seconds,
#            for --float, the default (auto) and --exact
#  ooc       the same product with 65536 rows of V (an image), 6.9 GB of float output,
#            under --mem 512M and ulimit -v 1 GiB: peak RSS and throughput against the
#            in-memory rate
#  transpose a 1 GB matrix under --mem 256M, MB/s next to a dd copy of the same file
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
STAGES=${BENCH_STAGES:-product dark error ooc transpose}
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-matmul}
mkdir -p "$W"
cc -O2 -o "$W/peakrss" "$here/peakrss.c"
BLAS_CF=$(pkg-config --cflags openblas 2>/dev/null || true)
BLAS_LF=$(pkg-config --libs openblas 2>/dev/null || echo -lopenblas)
# shellcheck disable=SC2086
cc -O2 $BLAS_CF -o "$W/gemm_bare" "$here/gemm_bare.c" $BLAS_LF
P=$W/peakrss
cd "$W"

run() { "$P" "$@" 2>&1 >/dev/null | sed -n 's/^peakrss: //p'; }  # "<s> s <MiB> MiB"
secs() { echo "$1" | awk '{print $1}'; }
mib() { echo "$1" | awk '{print $3}'; }
best() { # best of 3: prints "<s> s <MiB> MiB" of the fastest run
    b= bl=
    for _ in 1 2 3; do
        r=$(run "$@"); t=$(secs "$r")
        if [ -z "$b" ] || awk -v a="$t" -v c="$b" 'BEGIN{exit !(a < c)}'; then b=$t; bl=$r; fi
    done
    echo "$bl"
}

echo "lumx: $("$L" --version | head -1); $(nproc) cores; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-unset}"
gen() { [ -f "$2" ] || "$L" gen --no-history --shape "$1" --seed "$3" --range "${4:-0:1}" --to float "$2"; }
gen 10000x145 V.mtx 1
gen 145x145 T.mtx 2 0:0.01
gen 145x2306 D.mtx 3
gen 2306x8760 S.mtx 4

# the work of the product in its best order, V.((T.D).S), per component, x3 components
FLOP=$(awk 'BEGIN { printf "%.0f", 2 * 3 * (145*145*2306 + 145*2306*8760 + 10000*145*8760) }')

case $STAGES in *product*)
    # bare GEMM of the same shapes, OpenBLAS threads on both cores
    g1=$("$W/gemm_bare" 10000 8760 145 3 | awk '{print $2}')
    g2=$("$W/gemm_bare" 145 8760 2306 3 | awk '{print $2}')
    bare=$(awk -v a="$g1" -v b="$g2" 'BEGIN { printf "%.3f", 3 * (a + b) }')
    r_f=$(best "$L" timestep V.mtx T.mtx D.mtx S.mtx -o out.mtx)
    r_l=$(best "$L" timestep V.mtx T.mtx D.mtx S.mtx -o out.lmx)
    # dd, not cat: coreutils' cat may copy file to file without moving the
    # bytes through user space (copy_file_range); a writer cannot
    t_cat=$(best sh -c "dd if=out.mtx of=copy.mtx bs=4M 2>/dev/null"); rm -f copy.mtx
    echo
    echo "V.T.D.S, 10000 x 8760 x 3 output ($(wc -c < out.mtx) bytes as Radiance float, $(wc -c < out.lmx) as LMX)"
    echo "  bare cblas_sgemm, same shapes (3 x (10000x8760x145 + 145x8760x2306)): $bare s, $(awk -v f=$FLOP -v t=$bare 'BEGIN{printf "%.1f", f/t/1e9}') GFLOP/s"
    echo "  copying the output alone (dd bs=4M out.mtx to a file):             $(secs "$t_cat") s"
    for x in "Radiance float:$r_f" "LMX:$r_l"; do
        n=${x%%:*}; r=${x#*:}; t=$(secs "$r")
        printf '  lumx timestep -> %-15s %6.3f s  peak RSS %6.1f MiB  %5.1f GFLOP/s = %3.0f%% of the bare GEMM\n' \
            "$n" "$t" "$(mib "$r")" "$(awk -v f=$FLOP -v t=$t 'BEGIN{print f/t/1e9}')" \
            "$(awk -v b=$bare -v t=$t 'BEGIN{print 100*b/t}')"
    done
    "$L" matmul -v V.mtx T.mtx D.mtx S.mtx -o /dev/null --to float 2>&1 | sed 's/^/  /'
    # the history line names --threads: compare without it
    "$L" timestep --no-history V.mtx T.mtx D.mtx S.mtx -o out2.mtx
    r1=$(run "$L" timestep --no-history --threads 1 V.mtx T.mtx D.mtx S.mtx -o out1.mtx)
    if cmp -s out1.mtx out2.mtx; then same=identical; else same=DIFFERENT; fi
    rm -f out2.mtx
    echo "  1 thread: $(secs "$r1") s; output bytes $same to 2 threads"
    rm -f out1.mtx
;; esac

case $STAGES in *dark*)
    # the issue's second case: V 3000x145, every second hour of S dark, to a
    # Radiance float file of 315 MB; with the floor beside it
    cc -O2 -o "$W/dark_cols" "$here/dark_cols.c"
    gen 3000x145 V3.mtx 8
    [ -f Sdark.mtx ] || "$W/dark_cols" S.mtx Sdark.mtx
    g1=$("$W/gemm_bare" 3000 4380 145 3 | awk '{print $2}')
    g2=$("$W/gemm_bare" 145 4380 2306 3 | awk '{print $2}')
    bare=$(awk -v a="$g1" -v b="$g2" 'BEGIN { printf "%.3f", 3 * (a + b) }')
    r_f=$(best "$L" timestep V3.mtx T.mtx D.mtx Sdark.mtx -o out3.mtx)
    r_n=$(best "$L" timestep V3.mtx T.mtx D.mtx Sdark.mtx --to float -o /dev/null)
    t_in=$(best sh -c "cat V3.mtx T.mtx D.mtx Sdark.mtx > /dev/null")
    t_out=$(best sh -c "dd if=out3.mtx of=copy.mtx bs=4M 2>/dev/null"); rm -f copy.mtx
    echo
    echo "V 3000x145 . T . D . S with every second hour dark ($(wc -c < out3.mtx) bytes as Radiance float)"
    echo "  floor: reading the inputs (cat) $(secs "$t_in") s, writing the output (dd) $(secs "$t_out") s, bare cblas_sgemm of the lit hours $bare s"
    printf '  lumx timestep -> Radiance float %6.3f s, -> /dev/null %6.3f s (peak RSS %.1f MiB)\n' \
        "$(secs "$r_f")" "$(secs "$r_n")" "$(mib "$r_f")"
    rm -f out3.mtx
;; esac

case $STAGES in *error*)
    echo
    echo "error against a float64 reference (same product, --exact --dtype float64):"
    "$L" timestep --exact --dtype float64 V.mtx T.mtx D.mtx S.mtx -o ref.lmx
    for mode in --float "" --exact; do
        r=$(run "$L" timestep $mode V.mtx T.mtx D.mtx S.mtx -o m.lmx)
        c=$("$L" cmp --rtol 1 m.lmx ref.lmx || true)
        printf '  %-9s %6.3f s   max rel %-9s  rel rms %s\n' "${mode:-auto}" "$(secs "$r")" \
            "$(echo "$c" | sed -n 's/.*max rel \([^;]*\);.*/\1/p')" "$(echo "$c" | sed -n 's/.*rel rms \(.*\)$/\1/p')"
    done
    # and on signed data, where cancellation bites
    gen 145x2306 Ds.mtx 5 -1:1
    "$L" timestep --exact --dtype float64 V.mtx T.mtx Ds.mtx S.mtx -o ref.lmx
    echo "  with a signed D (values in -1..1):"
    for mode in --float "" --exact; do
        r=$(run "$L" timestep $mode V.mtx T.mtx Ds.mtx S.mtx -o m.lmx)
        c=$("$L" cmp --rtol 1 m.lmx ref.lmx || true)
        printf '  %-9s %6.3f s   max rel %-9s  rel rms %s\n' "${mode:-auto}" "$(secs "$r")" \
            "$(echo "$c" | sed -n 's/.*max rel \([^;]*\);.*/\1/p')" "$(echo "$c" | sed -n 's/.*rel rms \(.*\)$/\1/p')"
    done
    rm -f ref.lmx m.lmx
;; esac

case $STAGES in *ooc*)
    gen 65536x145 Vimg.mtx 6
    r_mem=$(run "$L" timestep V.mtx T.mtx D.mtx S.mtx -o out.mtx)
    rate_mem=$(awk -v t="$(secs "$r_mem")" 'BEGIN{print 10000/t}')
    r_ooc=$(run sh -c "ulimit -v 1048576; MALLOC_ARENA_MAX=2 exec $L timestep --mem 512M Vimg.mtx T.mtx D.mtx S.mtx -o big.mtx")
    rate_ooc=$(awk -v t="$(secs "$r_ooc")" 'BEGIN{print 65536/t}')
    echo
    echo "out of core: 65536 x 8760 x 3 ($(wc -c < big.mtx) bytes) under --mem 512M, ulimit -v 1 GiB:"
    echo "  $(secs "$r_ooc") s, peak RSS $(mib "$r_ooc") MiB; $(awk -v a=$rate_ooc 'BEGIN{printf "%.0f", a}') rows/s against $(awk -v a=$rate_mem 'BEGIN{printf "%.0f", a}') rows/s in memory: $(awk -v a=$rate_ooc -v b=$rate_mem 'BEGIN{printf "%.0f%%", 100*a/b}')"
    rm -f big.mtx
;; esac

case $STAGES in *transpose*)
    [ -f T1g.mtx ] || "$L" gen --no-history --shape 10000x8760 --seed 7 --to float T1g.mtx
    b=$(wc -c < T1g.mtx)
    t_cat=$(best sh -c "dd if=T1g.mtx of=copy.mtx bs=4M 2>/dev/null"); rm -f copy.mtx
    r_t=$(best "$L" transpose --mem 256M T1g.mtx -o Tt.mtx)
    r_tl=$(best "$L" transpose --mem 256M T1g.mtx -o Tt.lmx)
    "$L" convert T1g.mtx T1g.lmx
    r_ll=$(best "$L" transpose --mem 256M T1g.lmx -o Tt2.lmx)
    echo
    echo "transpose of a 10000 x 8760 x 3 float matrix ($b bytes) under --mem 256M:"
    for x in "dd file to file:$t_cat" "Radiance -> Radiance:$r_t" "Radiance -> LMX:$r_tl" "LMX -> LMX:$r_ll"; do
        n=${x%%:*}; r=${x#*:}
        printf '  %-22s %6.3f s  %6.0f MB/s  peak RSS %6.1f MiB\n' "$n" "$(secs "$r")" \
            "$(awk -v b=$b -v t="$(secs "$r")" 'BEGIN{print b/t/1e6}')" "$(mib "$r")"
    done
    "$L" transpose Tt.lmx | "$L" cmp -q --exact - T1g.mtx && echo "  transposing back gives the input exactly"
    rm -f Tt.mtx Tt.lmx Tt2.lmx
;; esac
