/* SPDX-License-Identifier: MIT */
/* Reading and writing pictures by format (the picture itself:
 * formats/fmt_picture.c). */
#include <stdio.h>
#include <stdlib.h>
#include <strings.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_image.h"

lumx_image_format lumx_image_format_from_name(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return LUMX_IMG_AUTO;
    if (!strcasecmp(dot, ".hdr") || !strcasecmp(dot, ".pic") || !strcasecmp(dot, ".rgbe") ||
        !strcasecmp(dot, ".xyze") || !strcasecmp(dot, ".unf"))
        return LUMX_IMG_HDR;
    if (!strcasecmp(dot, ".exr"))
        return LUMX_IMG_EXR;
    if (!strcasecmp(dot, ".png"))
        return LUMX_IMG_PNG;
    if (!strcasecmp(dot, ".svg"))
        return LUMX_IMG_SVG;
    if (!strcasecmp(dot, ".pdf"))
        return LUMX_IMG_PDF;
    return LUMX_IMG_AUTO;
}

const char *lumx_image_format_name(lumx_image_format f)
{
    switch (f) {
    case LUMX_IMG_HDR: return "hdr";
    case LUMX_IMG_EXR: return "exr";
    case LUMX_IMG_PNG: return "png";
    case LUMX_IMG_SVG: return "svg";
    case LUMX_IMG_PDF: return "pdf";
    default: return "auto";
    }
}

int lumx_image_read(lumx_image **out, const char *path, const lumx_opts *o)
{
    *out = NULL;
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, 0));
    const uint8_t *p;
    size_t n;
    int rc = lumx_stream_peek(s, 4, &p, &n);
    if (rc == 0) {
        if (n == 4 && p[0] == 0x76 && p[1] == 0x2f && p[2] == 0x31 && p[3] == 0x01)
            rc = lumx_exr_read(out, s, o);
        else if (n >= 2 && p[0] == '#' && p[1] == '?')
            rc = lumx_hdr_read(out, s, o);
        else if (n == 0)
            rc = lumx_fail(LUMX_ETRUNC, "%s: empty file", lumx_stream_name(s));
        else
            rc = lumx_fail(LUMX_EFORMAT, "%s: not a picture (neither a Radiance picture starting "
                                         "\"#?\" nor OpenEXR)",
                           lumx_stream_name(s));
    }
    lumx_stream_close(s);
    return rc;
}

int lumx_image_write(lumx_stream *s, const lumx_image *im, lumx_image_format f,
                     const lumx_image_wopts *wo, const lumx_png_opts *po, const lumx_opts *o)
{
    switch (f) {
    case LUMX_IMG_HDR: return lumx_hdr_write(s, im, wo);
    case LUMX_IMG_EXR: return lumx_exr_write(s, im, wo, o);
    case LUMX_IMG_PNG:
    case LUMX_IMG_SVG:
    case LUMX_IMG_PDF: {
        lumx_png_opts p = po ? *po : (lumx_png_opts){0};
        p.format = f;
        return lumx_png_write(s, im, &p, o);
    }
    default:
        return lumx_fail(LUMX_EARG, "%s: no picture format (name it .hdr, .exr, .png, .svg or "
                                    ".pdf)",
                         lumx_stream_name(s));
    }
}
