/* SPDX-License-Identifier: MIT */
/*
 * libFuzzer target: the LMX metadata text (formats/lmx.md §4) with its axis
 * descriptors (index, klems, sky, sensor, pixel, time with lists, selections
 * and sites), units, components and free keys.
 *
 * Beyond "no crash", it checks the round trip the writers rely on: whatever
 * parses, formats to a text that parses to a header that formats to the same
 * text again, describes the same number of entries on each axis, and
 * survives a deep copy.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "../../src/common/lumx_internal.h"
#include "lumx/lumx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void probe_axis(const lumx_axis *a)
{
    char d[512];
    lumx_axis_describe(a, d, sizeof d);
    uint64_t n = lumx_axis_count(a);
    /* entry lookups at the ends of the axis (and past them) */
    uint64_t probes[] = {0, 1, n == LUMX_UNKNOWN ? 2 : n - 1, n == LUMX_UNKNOWN ? 3 : n};
    for (size_t i = 0; i < sizeof probes / sizeof *probes; i++) {
        (void)lumx_axis_time(a, probes[i]);
        (void)lumx_axis_full_index(a, probes[i]);
    }
    (void)!lumx_axis_check(a, n, "fuzz");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > (1u << 20))
        return 0;
    lumx_header h;
    lumx_header_init(&h);
    if (lumx_header_meta_parse(&h, (const char *)data, size) < 0) {
        lumx_header_free(&h);
        return 0;
    }
    probe_axis(&h.rows);
    probe_axis(&h.cols);
    char *t1 = NULL, *t2 = NULL;
    size_t n1 = 0, n2 = 0;
    if (lumx_header_meta_format(&h, &t1, &n1) == 0) {
        lumx_header h2;
        lumx_header_init(&h2);
        if (lumx_header_meta_parse(&h2, t1, n1) < 0) {
            fprintf(stderr, "formatted metadata does not parse again: %s\n%.*s\n", lumx_errmsg(),
                    (int)n1, t1);
            abort();
        }
        if (lumx_axis_count(&h2.rows) != lumx_axis_count(&h.rows) ||
            lumx_axis_count(&h2.cols) != lumx_axis_count(&h.cols)) {
            fprintf(stderr, "axis entry counts change in a round trip\n%.*s\n", (int)n1, t1);
            abort();
        }
        if (lumx_header_meta_format(&h2, &t2, &n2) == 0 && (n1 != n2 || memcmp(t1, t2, n1))) {
            fprintf(stderr, "metadata text is not stable:\n%.*s\n---\n%.*s\n", (int)n1, t1,
                    (int)n2, t2);
            abort();
        }
        lumx_header c;
        if (lumx_header_copy(&c, &h2) == 0) {
            probe_axis(&c.rows);
            lumx_header_free(&c);
        }
        lumx_header_free(&h2);
    }
    free(t1);
    free(t2);
    lumx_header_free(&h);
    return 0;
}
