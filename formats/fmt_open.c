/* SPDX-License-Identifier: MIT */
/* Opening inputs by content and writing outputs by format. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <strings.h>
#include <unistd.h>

#include "../src/common/source_internal.h"
#include "fmt_lmx.h"
#include "fmt_npy.h"
#include "fmt_rad.h"
#include "lumx/lumx_bsdf.h"
#include "lumx/lumx_formats.h"

const char *lumx_format_name(lumx_format f)
{
    switch (f) {
    case LUMX_FMT_LMX: return "lmx";
    case LUMX_FMT_RAD_ASCII: return "ascii";
    case LUMX_FMT_RAD_FLOAT: return "float";
    case LUMX_FMT_RAD_DOUBLE: return "double";
    case LUMX_FMT_RAD_RGBE: return "rgbe";
    case LUMX_FMT_RAD_XYZE: return "xyze";
    case LUMX_FMT_NPY: return "npy";
    case LUMX_FMT_CSV: return "csv";
    default: return "auto";
    }
}

int lumx_format_parse(const char *s, lumx_format *out)
{
    static const struct {
        const char *name;
        lumx_format f;
    } t[] = {{"lmx", LUMX_FMT_LMX},         {"ascii", LUMX_FMT_RAD_ASCII},
             {"a", LUMX_FMT_RAD_ASCII},     {"float", LUMX_FMT_RAD_FLOAT},
             {"f", LUMX_FMT_RAD_FLOAT},     {"double", LUMX_FMT_RAD_DOUBLE},
             {"d", LUMX_FMT_RAD_DOUBLE},    {"text", LUMX_FMT_RAD_ASCII},
             {"npy", LUMX_FMT_NPY},         {"csv", LUMX_FMT_CSV}};
    for (size_t i = 0; i < sizeof t / sizeof *t; i++)
        if (!strcmp(s, t[i].name)) {
            *out = t[i].f;
            return 0;
        }
    return lumx_fail(LUMX_EARG, "unknown format \"%s\" (lmx, ascii, float, double, npy, csv)", s);
}

lumx_format lumx_format_from_name(const char *path)
{
    if (!strcmp(path, "-"))
        return LUMX_FMT_AUTO;
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return LUMX_FMT_RAD_FLOAT;
    if (!strcasecmp(dot, ".lmx"))
        return LUMX_FMT_LMX;
    if (!strcasecmp(dot, ".txt") || !strcasecmp(dot, ".dat") || !strcasecmp(dot, ".vec"))
        return LUMX_FMT_RAD_ASCII;
    if (!strcasecmp(dot, ".npy"))
        return LUMX_FMT_NPY;
    if (!strcasecmp(dot, ".csv"))
        return LUMX_FMT_CSV;
    return LUMX_FMT_RAD_FLOAT;
}

int lumx_format_is_binary(lumx_format f) { return f != LUMX_FMT_RAD_ASCII && f != LUMX_FMT_CSV; }

/* A WINDOW6 BSDF: XML (an optional byte-order mark and white space, then
 * "<?xml" or the root element), what no matrix format starts with. */
static int xml_sniff(const uint8_t *p, size_t n)
{
    size_t i = 0;
    if (n >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF)
        i = 3;
    while (i < n && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n'))
        i++;
    static const char *const starts[] = {"<?xml", "<WindowElement"};
    for (size_t k = 0; k < 2; k++) {
        size_t l = strlen(starts[k]);
        if (n - i >= l && !memcmp(p + i, starts[k], l))
            return 1;
    }
    return 0;
}

/* Peek as much as tells the format apart.  Look at as little as decides: a
 * peek waits until that many bytes came (or the input ended), and a slow
 * "!command" may take long to write 4 KiB.  Only a Radiance header without
 * "#?" (or an XML file) needs the longer look. */
static int peek_format(lumx_stream *s, const uint8_t **p, size_t *n)
{
    int rc = lumx_stream_peek(s, 4, p, n);
    if (rc == 0 && !(*n >= 4 && (!memcmp(*p, LMX_MAGIC, 4) || !memcmp(*p, NPY_MAGIC, 4))) &&
        !(*n >= 2 && (*p)[0] == '#' && (*p)[1] == '?'))
        rc = lumx_stream_peek(s, 4096, p, n);
    return rc;
}

static int open_bsdf(lumx_source **out, lumx_stream *s, const lumx_axis *frame,
                     lumx_bsdf_band band, const lumx_opts *o);

static int open_any(lumx_source **out, lumx_stream *s, const lumx_axis *frame,
                    lumx_bsdf_band band, const lumx_opts *o)
{
    *out = NULL;
    const uint8_t *p;
    size_t n;
    int rc = peek_format(s, &p, &n);
    if (rc < 0) {
        lumx_stream_close(s);
        return rc;
    }
    if (n >= 4 && !memcmp(p, LMX_MAGIC, 4))
        return lumx_lmx_open(out, s, o);
    if (n >= 4 && !memcmp(p, NPY_MAGIC, 4))
        return lumx_npy_open(out, s, o);
    if (n == 0) {
        rc = lumx_fail(LUMX_ETRUNC, "%s: empty input", lumx_stream_name(s));
        lumx_stream_close(s);
        return rc;
    }
    if (xml_sniff(p, n))
        return open_bsdf(out, s, frame, band, o);
    if (rad_sniff(p, n))
        return lumx_rad_open(out, s, o);
    rc = lumx_fail(LUMX_EFORMAT, "%s: unknown format: neither LMX (magic \\x89LMX), NumPy .npy "
                                 "(magic \\x93NUMPY), a Radiance matrix (header starting "
                                 "\"#?\") nor a BSDF XML file",
                   lumx_stream_name(s));
    lumx_stream_close(s);
    return rc;
}

int lumx_open_stream(lumx_source **out, lumx_stream *s, const lumx_opts *o)
{
    return open_any(out, s, NULL, LUMX_BSDF_VISIBLE, o);
}

int lumx_open(lumx_source **out, const char *path, unsigned flags, const lumx_opts *o)
{
    *out = NULL;
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, flags));
    return lumx_open_stream(out, s, o);
}

/* An XML operand is what rmtxop and dctimestep make of it: its T matrix,
 * with the window frame its Klems neighbour records (formats/radiance.md §6). */
static int open_bsdf(lumx_source **out, lumx_stream *s, const lumx_axis *frame,
                     lumx_bsdf_band band, const lumx_opts *o)
{
    lumx_bsdf *b;
    LUMX_TRY(lumx_bsdf_read_stream(&b, s, 0, o));
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    mo.band = band;
    if (frame && frame->kind == LUMX_AXIS_KLEMS && frame->has_frame) {
        memcpy(mo.normal, frame->normal, sizeof mo.normal);
        memcpy(mo.up, frame->up, sizeof mo.up);
    }
    int rc = lumx_bsdf_matrix_new(out, b, &mo, NULL);
    lumx_bsdf_free(b);
    return rc;
}

int lumx_open_operand(lumx_source **out, const char *path, const lumx_axis *frame,
                      lumx_bsdf_band band, unsigned flags, const lumx_opts *o)
{
    *out = NULL;
    lumx_stream *s;
    LUMX_TRY(lumx_stream_open_read(&s, path, flags));
    return open_any(out, s, frame, band, o);
}

int lumx_open_operands(lumx_source **ops, const char *const *paths, size_t n,
                       lumx_bsdf_band band, unsigned flags, const lumx_opts *o)
{
    for (size_t i = 0; i < n; i++)
        ops[i] = NULL;
    lumx_stream **xml = lumx_calloc(n ? n : 1, sizeof *xml);
    if (!xml)
        return LUMX_ENOMEM;
    int rc = 0;
    /* the matrices first: an XML operand (known by its content) takes its
     * frame from a neighbour */
    for (size_t i = 0; i < n && rc == 0; i++) {
        lumx_stream *s;
        const uint8_t *p;
        size_t got;
        if ((rc = lumx_stream_open_read(&s, paths[i], flags)) < 0)
            break;
        if ((rc = peek_format(s, &p, &got)) < 0)
            lumx_stream_close(s);
        else if (xml_sniff(p, got))
            xml[i] = s;
        else
            rc = open_any(&ops[i], s, NULL, band, o);
    }
    for (size_t i = 0; i < n && rc == 0; i++) {
        if (!xml[i])
            continue;
        const lumx_axis *fr = i > 0 && ops[i - 1]       ? &ops[i - 1]->hdr.cols
                              : i + 1 < n && ops[i + 1] ? &ops[i + 1]->hdr.rows
                                                        : NULL;
        rc = open_bsdf(&ops[i], xml[i], fr, band, o);
        xml[i] = NULL;
    }
    for (size_t i = 0; i < n; i++) {
        if (xml[i])
            lumx_stream_close(xml[i]);
        if (rc < 0) {
            lumx_source_free(ops[i]);
            ops[i] = NULL;
        }
    }
    free(xml);
    return rc;
}

lumx_format lumx_source_format(const lumx_source *s)
{
    if (!strcmp(s->ops->kind, "lmx"))
        return LUMX_FMT_LMX;
    if (lumx_npy_source(s))
        return LUMX_FMT_NPY;
    lumx_format f = lumx_rad_source_format(s);
    if (f != LUMX_FMT_AUTO)
        return f;
    return lumx_pic_source_format(s);
}

int lumx_write(lumx_source *src, lumx_stream *s, const lumx_header *h, lumx_format f,
               const lumx_opts *o)
{
    switch (f) {
    case LUMX_FMT_LMX: return lumx_lmx_write(src, s, h, o);
    case LUMX_FMT_RAD_ASCII:
    case LUMX_FMT_RAD_FLOAT:
    case LUMX_FMT_RAD_DOUBLE: return lumx_rad_write(src, s, h, f, o);
    case LUMX_FMT_NPY: return lumx_npy_write(src, s, h, o);
    case LUMX_FMT_CSV: return lumx_csv_write(src, s, h, o);
    default: return lumx_fail(LUMX_EARG, "cannot write format %s", lumx_format_name(f));
    }
}

int lumx_spill(lumx_source **out, lumx_source *in, const lumx_opts *o)
{
    int rc0;
    *out = NULL;
    if (lumx_source_can_read(in)) {
        *out = in;
        return 0;
    }
    const char *dir = o && o->tmpdir ? o->tmpdir : getenv("TMPDIR");
    if (!dir || !*dir)
        dir = "/tmp";
    char path[4096];
    snprintf(path, sizeof path, "%s/lumx-spill-XXXXXX", dir);
    int fd = mkstemp(path);
    if (fd < 0) {
        int e = errno;
        rc0 = lumx_fail(lumx_errno_code(e), "cannot spill %s to %s: %s", in->name, dir,
                        strerror(e));
        lumx_source_free(in);
        return rc0;
    }
    close(fd);
    int slot = lumx_tmp_register(path); /* an interrupted spill leaves nothing */
    lumx_stream *ws;
    int rc = lumx_stream_open_write(&ws, path, 0);
    if (rc == 0) {
        lumx_opts so = o ? *o : (lumx_opts){0};
        so.allow_nonfinite = 1; /* the consumer checks values, not the spill */
        rc = lumx_lmx_write(in, ws, &in->hdr, &so);
        if (rc == 0)
            rc = lumx_stream_commit(ws);
        lumx_stream_close(ws);
    }
    lumx_source *back = NULL;
    if (rc == 0) {
        lumx_stream *rs;
        rc = lumx_stream_open_read(&rs, path, 0);
        if (rc == 0)
            rc = lumx_lmx_open(&back, rs, o);
    }
    unlink(path); /* the open descriptor keeps the data until the source is freed */
    lumx_tmp_unregister(slot);
    if (rc == 0) {
        free(back->name);
        back->name = lumx_strdup(in->name);
        if (!back->name)
            rc = LUMX_ENOMEM;
    }
    lumx_source_free(in);
    if (rc < 0) {
        lumx_source_free(back);
        return rc;
    }
    *out = back;
    return 0;
}

int lumx_spill_tiled(lumx_source **out, lumx_source *in, uint32_t tile_rows, uint32_t tile_cols,
                     const lumx_opts *o)
{
    *out = NULL;
    if (lumx_source_can_read(in) || (!tile_rows && !tile_cols))
        return lumx_spill(out, in, o);
    uint64_t tr = tile_rows ? tile_rows : in->hdr.tile_rows;
    uint64_t tc = LUMX_MIN(tile_cols ? (uint64_t)tile_cols : in->hdr.tile_cols, in->hdr.ncols);
    lumx_source *rt = NULL;
    LUMX_TRY(lumx_retile_new(&rt, in, (uint32_t)(tr ? tr : 1), (uint32_t)(tc ? tc : 1), o));
    return lumx_spill(out, rt, o);
}
