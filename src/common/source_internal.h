/* SPDX-License-Identifier: MIT */
/*
 * The inside of a source, for the library's implementations (readers,
 * operators, the tracer): each embeds struct lumx_source as its first member
 * and gives a table of its operations.  Not installed: library users see an
 * opaque lumx_source and implement one through lumx_source_new().
 */
#ifndef LUMX_SOURCE_INTERNAL_H
#define LUMX_SOURCE_INTERNAL_H

#include "lumx/lumx_source.h"

typedef struct lumx_source_ops {
    const char *kind;
    int (*next)(lumx_source *s, const lumx_chunk **out);
    /* NULL when the source has no random access */
    int (*read)(lumx_source *s, uint64_t r0, uint64_t c0, uint64_t nr, uint64_t nc, void *dst,
                int *zero);
    void (*destroy)(lumx_source *s);
} lumx_source_ops;

struct lumx_source {
    const lumx_source_ops *ops;
    lumx_header hdr;
    char *name;  /* file name or operator description, for messages */
    int err;     /* sticky error */
    int started; /* a chunk or a region was asked for: the header is fixed */
};

/* Initialise the base (copies name; NULL = ops->kind), free it. */
LUMX_NODISCARD int lumx_source_base_init(lumx_source *s, const lumx_source_ops *ops,
                                         const char *name);
void lumx_source_base_free(lumx_source *s);

#endif
