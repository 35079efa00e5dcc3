/* SPDX-License-Identifier: MIT */
/* The in-memory picture (lumx_image.h): the value the picture readers and
 * writers of formats/ make and take, below both them and src/image/. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/common/lumx_internal.h"
#include "lumx/lumx_image.h"

int lumx_image_new(lumx_image **out, uint32_t w, uint32_t h, uint32_t ncomp, const lumx_opts *o)
{
    *out = NULL;
    if (!w || !h || w > LUMX_IMAGE_MAX_DIM || h > LUMX_IMAGE_MAX_DIM)
        return lumx_fail(LUMX_ELIMIT, "picture size %u x %u (each side must be 1 .. %u)", w, h,
                         LUMX_IMAGE_MAX_DIM);
    if (ncomp != 1 && ncomp != 3)
        return lumx_fail(LUMX_EARG, "a picture has 1 or 3 components, not %u", ncomp);
    uint64_t bytes = (uint64_t)w * h * ncomp * sizeof(float);
    char what[64];
    snprintf(what, sizeof what, "a %u x %u picture", w, h);
    LUMX_TRY(lumx_budget_check(bytes, o, "picture", what));
    lumx_image *im = lumx_calloc(1, sizeof *im);
    if (!im)
        return LUMX_ENOMEM;
    im->data = lumx_calloc((size_t)w * h * ncomp, sizeof(float));
    if (!im->data) {
        free(im);
        return LUMX_ENOMEM;
    }
    im->width = w;
    im->height = h;
    im->ncomp = ncomp;
    im->comps = ncomp == 1 ? LUMX_COMPS_Y : LUMX_COMPS_RGB;
    *out = im;
    return 0;
}

void lumx_image_free(lumx_image *im)
{
    if (!im)
        return;
    free(im->data);
    free(im->view);
    lumx_meta_free(&im->meta);
    free(im);
}

int lumx_image_set_view(lumx_image *im, const char *view)
{
    char *v = NULL;
    if (view && !(v = lumx_strdup(view)))
        return LUMX_ENOMEM;
    free(im->view);
    im->view = v;
    return 0;
}

int lumx_image_copy_info(lumx_image *dst, const lumx_image *src)
{
    LUMX_TRY(lumx_image_set_view(dst, src->view));
    lumx_meta m;
    LUMX_TRY(lumx_meta_copy(&m, &src->meta));
    lumx_meta_free(&dst->meta);
    dst->meta = m;
    dst->units = src->units;
    dst->pixaspect = src->pixaspect;
    dst->has_primaries = src->has_primaries;
    memcpy(dst->primaries, src->primaries, sizeof dst->primaries);
    if (dst->ncomp == src->ncomp)
        dst->comps = src->comps;
    return 0;
}
