/* SPDX-License-Identifier: MIT */
/* libFuzzer target: the Radiance scene parser (with genbox/xform lines) and
 * the sensor-file parser.  Build: ./configure --enable-fuzzing CC=clang; run:
 * tests/fuzz/fuzz_scene CORPUS */
#include <stdint.h>
#include <stdlib.h>

#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 64u << 20;
    lumx_scene *s;
    if (lumx_scene_new(&s) < 0)
        return 0;
    if (lumx_scene_load_mem(s, (const char *)data, size, "fuzz.rad", &o) == 0) {
        lumx_scene_info in;
        lumx_scene_get_info(s, &in);
        lumx_scene_object ob;
        for (size_t i = 0; i < in.nsurfaces + in.nsources; i++)
            if (lumx_scene_object_get(s, i, &ob) < 0)
                abort();
    }
    lumx_scene_free(s);
    double *pts;
    uint64_t n;
    if (lumx_points_parse((const char *)data, size, "fuzz.pts", &pts, &n, &o) == 0)
        free(pts);
    return 0;
}
