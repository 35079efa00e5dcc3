/* SPDX-License-Identifier: MIT */
/* libFuzzer target: our use of OpenEXRCore for reading (every part). */
#include <stdint.h>
#include <stdlib.h>

#include "../../src/common/lumx_internal.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 64u << 20;
    int nparts = 1;
    for (int part = 0; part < nparts && part < 4; part++) {
        lumx_stream *s;
        if (lumx_stream_open_mem(&s, data, size, "fuzz.exr") < 0)
            return 0;
        lumx_image *im = NULL;
        if (lumx_exr_read_part(&im, s, part, &nparts, &o) < 0)
            nparts = 0;
        lumx_image_free(im);
        lumx_stream_close(s);
    }
    return 0;
}
