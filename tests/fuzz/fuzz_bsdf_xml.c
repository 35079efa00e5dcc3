/* SPDX-License-Identifier: MIT */
/* libFuzzer target: the BSDF XML reader, and the T/R matrices built from what
 * it accepts (every value must be finite and >= 0).
 * Build: ./configure --enable-fuzzing CC=clang; run: tests/fuzz/run.sh */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_matrix(const lumx_bsdf *b, lumx_bsdf_kind kind, lumx_bsdf_band band)
{
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    mo.kind = kind;
    mo.band = band;
    lumx_source *s;
    if (lumx_bsdf_matrix_new(&s, b, &mo, NULL) < 0)
        return;
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 64u << 20;
    float *m;
    if (lumx_source_slurp(s, LUMX_F32, &o, (void **)&m) == 0) {
        size_t n = (size_t)(lumx_source_header(s)->nrows * lumx_source_header(s)->ncols * 3);
        for (size_t i = 0; i < n; i++)
            if (!(m[i] >= 0) || !isfinite(m[i]))
                abort(); /* a BSDF the reader accepted made a bad matrix */
        free(m);
    }
    lumx_source_free(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 64u << 20;
    lumx_bsdf *b;
    if (lumx_bsdf_read_mem(&b, data, size, "fuzz.xml", 0, &o) < 0)
        return 0;
    for (int band = 0; band < 2; band++)
        for (int k = 0; k < 3; k++)
            check_matrix(b, (lumx_bsdf_kind)k, (lumx_bsdf_band)band);
    lumx_bsdf_free(b);
    return 0;
}
