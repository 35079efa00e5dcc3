/* SPDX-License-Identifier: MIT */
/* Shared by fuzz_epw.c and fuzz_wea.c: read the input as a weather file, as
 * it is and behind a valid header (so that mutations reach the records), and
 * compute a Tregenza sky of what was accepted: every value must be finite and
 * >= 0. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lumx/lumx.h"

static void fuzz_sky(const lumx_weather *w)
{
    lumx_sky_opts so;
    lumx_sky_opts_init(&so);
    lumx_opts o;
    lumx_opts_init(&o);
    o.threads = 1;
    o.mem = 64u << 20;
    for (int daylight = 0; daylight < 2; daylight++) {
        so.daylight_only = daylight;
        lumx_source *s;
        if (lumx_sky_matrix_new(&s, w, &so, &o) < 0)
            continue;
        float *m;
        if (lumx_source_slurp(s, LUMX_F32, &o, (void **)&m) == 0) {
            size_t n = (size_t)(lumx_source_header(s)->nrows * lumx_source_header(s)->ncols * 3);
            for (size_t i = 0; i < n; i++)
                if (!(m[i] >= 0) || !isfinite(m[i]))
                    abort(); /* accepted weather made a bad sky */
            free(m);
        }
        lumx_source_free(s);
    }
}

static void fuzz_weather_one(const uint8_t *data, size_t size, int fill, int clamp)
{
    lumx_opts o;
    lumx_opts_init(&o);
    o.mem = 64u << 20;
    lumx_weather_opts wo = {.fill_missing = fill, .clamp = clamp};
    lumx_stream *s;
    if (lumx_stream_open_mem(&s, data, size, "fuzz") < 0)
        return;
    lumx_weather *w;
    if (lumx_weather_read(&w, s, &wo, &o) == 0) {
        if (w->n <= 200)
            fuzz_sky(w);
        lumx_weather_free(w);
    }
    lumx_stream_close(s);
}

static void fuzz_weather(const uint8_t *data, size_t size, const char *header)
{
    fuzz_weather_one(data, size, 0, 0);
    size_t hl = strlen(header);
    uint8_t *buf = malloc(hl + size);
    if (!buf)
        return;
    memcpy(buf, header, hl);
    memcpy(buf + hl, data, size);
    fuzz_weather_one(buf, hl + size, size & 1, size & 2);
    free(buf);
}
