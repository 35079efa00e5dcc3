#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of the container and Radiance interop (issue: foundation).
#   bench/bench_convert.sh [path/to/lumx]
# Measures, side by side in one run (best of 3, page cache warm):
#   - Radiance float -> LMX and LMX -> Radiance float, in MB/s of Radiance
#     bytes, next to `cat` of the same file (to /dev/null and to a file);
#   - peak RSS of streaming conversion at two matrix sizes;
#   - compression ratio of LMX against Radiance float on ../shared/ annual data.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
L=${1:-$here/../build/lumx}
W=${BENCH_DIR:-${TMPDIR:-/tmp}/lumx-bench-convert}
mkdir -p "$W"
cc -O2 -o "$W/peakrss" "$here/peakrss.c"
P=$W/peakrss
cd "$W"

best() { # best wall time of 3 runs of "$@"
    b=
    for _ in 1 2 3; do
        t=$("$P" "$@" 2>&1 >/dev/null | sed -n 's/^peakrss: \([0-9.]*\) s .*/\1/p')
        b=$(awk -v a="${b:-1e9}" -v t="$t" 'BEGIN { print (t < a ? t : a) }')
    done
    echo "$b"
}
rss() { "$P" "$@" 2>&1 >/dev/null | sed -n 's/^peakrss: [0-9.]* s \([0-9.]*\) MiB/\1/p'; }
mbs() { awk -v b="$1" -v t="$2" 'BEGIN { printf "%8.0f MB/s", b / t / 1e6 }'; }
sh_c() { sh -c "$1"; }

echo "lumx: $("$L" --version | head -1); $(nproc) cores; threads = all"
for kind in annual random; do
    if [ $kind = annual ]; then gen="--night"; else gen=""; fi
    # 10000 x 8760 x 3 float = 1.05 GB, the size of an annual result for 10000 sensors
    [ -f $kind.mtx ] || "$L" gen --shape 10000x8760 $gen --seed 3 --to float $kind.mtx
    bytes=$(wc -c < $kind.mtx)
    "$L" convert $kind.mtx $kind.lmx
    lbytes=$(wc -c < $kind.lmx)
    t_cat=$(best sh -c "cat $kind.mtx > /dev/null")
    t_copy=$(best sh -c "cat $kind.mtx > copy.mtx")
    t_enc=$(best "$L" convert $kind.mtx $kind.lmx)
    t_dec=$(best "$L" convert $kind.lmx back.mtx)
    t_decnull=$(best sh -c "$L convert $kind.lmx --to float - > /dev/null")
    t_enc1=$(best "$L" convert --threads 1 $kind.mtx x1.lmx)
    t_dec1=$(best sh -c "$L convert --threads 1 $kind.lmx --to float - > /dev/null")
    "$L" cmp -q --exact back.mtx $kind.mtx || echo "ROUND TRIP NOT EXACT"
    echo
    echo "$kind matrix 10000 x 8760 x 3 float: $bytes bytes as Radiance, $lbytes as LMX ($(awk -v a=$bytes -v b=$lbytes 'BEGIN{printf "%.2fx", a/b}'))"
    echo "  cat file > /dev/null          $(mbs $bytes $t_cat)   ($t_cat s)"
    echo "  cat file > file               $(mbs $bytes $t_copy)   ($t_copy s)"
    echo "  Radiance -> LMX (encode)      $(mbs $bytes $t_enc)   ($t_enc s)   $(awk -v a=$t_copy -v b=$t_enc 'BEGIN{printf "%.2fx of cat>file", a/b}')"
    echo "  LMX -> Radiance file          $(mbs $bytes $t_dec)   ($t_dec s)   $(awk -v a=$t_copy -v b=$t_dec 'BEGIN{printf "%.2fx of cat>file", a/b}')"
    echo "  LMX -> Radiance, /dev/null    $(mbs $bytes $t_decnull)   ($t_decnull s)   $(awk -v a=$t_cat -v b=$t_decnull 'BEGIN{printf "%.2fx of cat>/dev/null", a/b}')"
    echo "  encode, 1 thread              $(mbs $bytes $t_enc1)   ($t_enc1 s)"
    echo "  decode, 1 thread, /dev/null   $(mbs $bytes $t_dec1)   ($t_dec1 s)"
done
rm -f copy.mtx back.mtx x1.lmx

echo
echo "peak RSS of streaming conversion (MiB):"
"$L" gen --shape 2500x8760 --night --to float small.mtx
"$L" convert small.mtx small.lmx
for f in small annual; do
    sz=$(wc -c < $f.mtx)
    echo "  $(awk -v b=$sz 'BEGIN{printf "%6.0f MB", b/1e6}') matrix: Radiance->LMX $(rss "$L" convert $f.mtx o.lmx)  LMX->Radiance $(rss "$L" convert $f.lmx o.mtx)  LMX pipe->Radiance $(rss sh -c "cat $f.lmx | $L convert - o.mtx")"
done
rm -f o.lmx o.mtx

S=$here/../../shared/reference/room1
if [ -d "$S" ]; then
    echo
    echo "compression on ../shared/ annual data (LMX default settings):"
    for f in skies/oak8760_mf1_f.smx results/annual_f.mtx; do
        "$L" convert "$S/$f" c.lmx
        a=$(wc -c < "$S/$f"); b=$(wc -c < c.lmx)
        echo "  $f: Radiance float $a bytes, LMX $b bytes: $(awk -v a=$a -v b=$b 'BEGIN{printf "%.2fx", a/b}')"
        for lv in 3 9; do
            "$L" convert --level $lv "$S/$f" c.lmx
            echo "      --level $lv: $(wc -c < c.lmx) bytes: $(awk -v a=$a -v b=$(wc -c < c.lmx) 'BEGIN{printf "%.2fx", a/b}')"
        done
    done
    rm -f c.lmx
else
    echo "SKIPPED: ../shared/ absent, no compression figures on the reference data"
fi
