/* SPDX-License-Identifier: MIT */
/* libFuzzer target: Radiance pictures read whole (header, VIEW=/PIXASPECT=/
 * PRIMARIES= lines, flat and run-length scanlines), then written again. */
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
    lumx_stream *s;
    if (lumx_stream_open_mem(&s, data, size, "fuzz.hdr") < 0)
        return 0;
    lumx_image *im = NULL;
    if (lumx_hdr_read(&im, s, &o) == 0 && (uint64_t)im->width * im->height < (1u << 16)) {
        lumx_stream *w;
        if (lumx_stream_open_write(&w, "/dev/null", LUMX_STREAM_NO_ATOMIC) == 0) {
            (void)lumx_hdr_write(w, im, NULL);
            lumx_stream_close(w);
        }
    }
    lumx_image_free(im);
    lumx_stream_close(s);
    return 0;
}
