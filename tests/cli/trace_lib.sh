# SPDX-License-Identifier: MIT
# Helpers of the tracer's CLI tests (dc.sh, dc_ref.sh, bsdf_trace.sh,
# bsdf_ref.sh), sourced after L is set to the lumx binary.

# rowsums M: the green row sums of matrix M, one a line (the irradiance
# under a uniform sky of radiance 1 for a DC or V.T.D)
rowsums() { "$L" sum --over cols "$1" --to ascii -o - | sed '1,/^$/d' | awk 'NF { print $2 }'; }
# rel M: the relative standard error of each row sum, from a trace's header
rel() { "$L" info "$1" | awk '$1 == "meta.trace.row_rel" { for (i = 2; i <= NF; i++) print $i }'; }
# transmission_only IN.xml: the BSDF XML on stdout without its reflection blocks
transmission_only() {
    awk '/<WavelengthData>/ { buf = ""; keep = 1; inblk = 1 }
        inblk { buf = buf $0 "\n"; if (/Reflection/) keep = 0; if (/<\/WavelengthData>/) { if (keep) printf "%s", buf; inblk = 0 }; next }
        { print }' "$1"
}
