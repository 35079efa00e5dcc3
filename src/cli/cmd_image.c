/* SPDX-License-Identifier: MIT */
/* lumx image: pictures <-> matrices, contact sheets, previews. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct img_args {
    const char *cols, *time;
    int64_t col; /* -1: none */
    uint32_t width, height;
    int number; /* -1 auto, 0 column, 1 time */
    uint64_t count;
    uint32_t across, shrink, gap;
    int part, no_labels;
    const char *to;
    lumx_frames_opts fo;
} img_args;

static int parse_size(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    img_args *a = m;
    return cli_dims2_parse(s, LUMX_IMAGE_MAX_DIM, &a->width, &a->height);
}

static int parse_compression(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    return lumx_exr_compression_parse(s, m);
}

#define POSITIVE(name, member, arg, help)                                                     \
    {name, 0, CLI_DOUBLE, CLI_AT(img_args, member), arg, help, .lo = 0, .hi = HUGE_VAL,        \
     .flags = CLI_GT, .expect = "a positive number"}

static const cli_opt image_opts[] = {
    CLI_COL(21),
    {"cols", 0, CLI_STR, CLI_AT(img_args, cols), "LIST",
     "columns, e.g. 0-23,100 [all; convert: 0]"},
    {"col", 0, CLI_UINT, CLI_AT(img_args, col), "N", "one column", .lo = 0, .hi = LUMX_MAX_DIM,
     .expect = "a column number"},
    {"time", 0, CLI_STR, CLI_AT(img_args, time), "T[..T2]",
     "columns of a time axis between two times (MM-DDTHH:MM),\nor the one nearest a time"},
    {"size", 0, CLI_CALL, CLI_WHOLE(img_args), "WxH",
     "picture size when the rows are not a pixel axis", .parse = parse_size, .expect = "WxH"},
    {"part", 0, CLI_INT, CLI_AT(img_args, part), "N", "convert: part N of a multi-part EXR [0]",
     .lo = 0, .hi = 100000, .expect = "a part number"},
    {"number", 0, CLI_ENUM, CLI_AT(img_args, number), "column|time",
     "number split files by column or by the index in the\nfull time series [time for a time axis]",
     .names = (const cli_name[]){{"column", 0}, {"time", 1}, {NULL, 0}}},
    CLI_LINE("Pictures:"),
    {"to", 0, CLI_STR, CLI_AT(img_args, to), "FMT",
     "hdr, exr, png, svg or pdf [from the output name]"},
    {"float", 0, CLI_FLAG, CLI_AT(img_args, fo.w.exr_float), NULL,
     "EXR 32-bit float channels [half]"},
    {"compression", 0, CLI_CALL, CLI_AT(img_args, fo.w.compression), "C",
     "EXR: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa,\ndwab [zip]",
     .parse = parse_compression},
    {"tile-size", 0, CLI_UINT, CLI_AT(img_args, fo.w.tile), "N",
     "EXR tiled with N x N tiles [scanlines]", .lo = 1, .hi = 65536, .expect = "1..65536"},
    {"luminance", 0, CLI_FLAG, CLI_AT(img_args, fo.w.luminance), NULL, "EXR: one Y channel"},
    {"flat", 0, CLI_FLAG, CLI_AT(img_args, fo.w.flat), NULL, "HDR: flat scanlines [run-length]"},
    POSITIVE("exposure", fo.w.exposure, "E", "HDR: multiply by E and record EXPOSURE=E"),
    {"multipart", 0, CLI_FLAG, CLI_AT(img_args, fo.multipart), NULL, "split: one multi-part EXR"},
    {"count", 0, CLI_UINT, CLI_AT(img_args, count), "N",
     "join: the pattern names exactly N files [up to the first\nmissing one]", .lo = 1,
     .hi = HUGE_VAL, .expect = "a positive count"},
    {"across", 0, CLI_UINT, CLI_AT(img_args, across), "N",
     "sheet: pictures per row [about square],\nreduction factor [1], black pixels between [2]",
     .label = "--across N, --shrink K, --gap G", .lo = 1, .hi = 100000,
     .expect = "a positive count"},
    {"shrink", 0, CLI_UINT, CLI_AT(img_args, shrink), "K", .lo = 1, .hi = 1u << 16,
     .expect = "a positive factor"},
    {"gap", 0, CLI_UINT, CLI_AT(img_args, gap), "G", .lo = 0, .hi = 1u << 16, .expect = "pixels"},
    CLI_LINE("Previews (.png, .svg, .pdf):"),
    {"falsecolor", 0, CLI_FLAG, CLI_AT(img_args, fo.png.falsecolor), NULL,
     "false colour with a legend [tone-mapped]"},
    POSITIVE("scale", fo.png.scale, "V",
             "top of the false colour scale; values above it are\nwhite (the bar's \"over\" cap) [a "
             "round value above\nthe 99th percentile]"),
    {"log", 0, CLI_INT, CLI_AT(img_args, fo.png.decades), "N",
     "log scale over N decades below the top [linear]", .lo = 1, .hi = 20, .expect = "1..20"},
    {"decades", 0, CLI_INT, CLI_AT(img_args, fo.png.decades), "N", "the same as --log", .lo = 1,
     .hi = 20, .expect = "1..20"},
    {"steps", 0, CLI_INT, CLI_AT(img_args, fo.png.ndiv), "N",
     "colour bands [a count giving round edges: 1, 2, 2.5\nor 5 times a power of ten; log: 1-2-5]",
     .lo = 1, .hi = 64, .expect = "1..64"},
    {"ndiv", 0, CLI_INT, CLI_AT(img_args, fo.png.ndiv), "N", "the same as --steps", .lo = 1,
     .hi = 64, .expect = "1..64"},
    {"title", 0, CLI_STR, CLI_AT(img_args, fo.png.title), "TEXT", "a title above the picture"},
    POSITIVE("multiplier", fo.png.multiplier, "M",
             "value to lux or cd/m2 [179 for Radiance watts, else 1]"),
    {"label", 0, CLI_STR, CLI_AT(img_args, fo.png.label), "TEXT",
     "legend units [lux or cd/m2 from the units]"},
    {"no-legend", 0, CLI_SET, CLI_AT(img_args, fo.png.legend), NULL,
     "no legend: the picture alone, pixel for pixel", .ival = -1},
    {"no-labels", 0, CLI_FLAG, CLI_AT(img_args, no_labels), NULL,
     "sheet: no label under each picture"},
    POSITIVE("png-exposure", fo.png.exposure, "E", "tone mapping exposure [automatic]"),
    {0}};

void usage_image(FILE *f)
{
    fputs("Usage: lumx image split [options] IN PATTERN\n"
          "       lumx image join [options] OUT PATTERN|PICTURE...\n"
          "       lumx image sheet [options] IN OUT\n"
          "       lumx image convert [options] IN OUT\n\n"
          "split   one picture per column of a pixels x N matrix (rows = pixels of a\n"
          "        pixel axis, or --size), named PATTERN with a %d (frame_%04d.exr);\n"
          "        .hdr = Radiance RGBE, .exr = OpenEXR, .png, .svg, .pdf = a drawn\n"
          "        preview.  With --multipart PATTERN is one EXR holding a part per\n"
          "        column.\n"
          "join    pictures of one size (window_%03d.hdr, or a list) become one matrix:\n"
          "        rows = pixels (a pixel axis with the first picture's view), a column\n"
          "        per picture, 3 components: what rcontrib writes for an image view\n"
          "        matrix, as one V matrix.  OUT: .lmx or \"-\" = LMX, else Radiance float.\n"
          "sheet   a contact sheet of selected columns in one picture.\n"
          "convert a picture (HDR or EXR; --part N of a multi-part EXR) or one column\n"
          "        (--col) of a pixels x N matrix to HDR, EXR or a drawn preview.\n\n"
          "Selection (split, sheet, convert):\n",
          f);
    cli_help(f, image_opts);
}

/* "0-23,100" into ranges within the columns of the matrix. */
static int parse_cols(const char *s, uint64_t ncols, lumx_range **out, size_t *n)
{
    int rc = lumx_ranges_parse(s, out, n);
    if (rc == LUMX_EARG)
        return lumx_fail_prefix(rc, "--cols");
    for (size_t i = 0; rc == 0 && i < *n; i++) {
        uint64_t last = (*out)[i].first + ((*out)[i].count - 1);
        if (last >= ncols)
            rc = lumx_fail(LUMX_EARG, "--cols %s: column %llu, the matrix has %llu", s,
                           (unsigned long long)last, (unsigned long long)ncols);
    }
    if (rc < 0) {
        free(*out);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

static int parse_time_sel(const char *s, const lumx_header *h, lumx_range **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    if (h->cols.kind != LUMX_AXIS_TIME)
        return lumx_fail(LUMX_EARG, "--time: the columns are not a time axis");
    char a[64], b[64];
    const char *dd = strstr(s, "..");
    double t0, t1;
    if (dd) {
        snprintf(a, sizeof a, "%.*s", (int)(dd - s), s);
        snprintf(b, sizeof b, "%s", dd + 2);
        LUMX_TRY(lumx_time_parse(a, h->cols.year, &t0));
        LUMX_TRY(lumx_time_parse(b, h->cols.year, &t1));
    } else {
        LUMX_TRY(lumx_time_parse(s, h->cols.year, &t0));
        t1 = t0;
    }
    lumx_range *v = cli_calloc(h->ncols ? (size_t)h->ncols : 1, sizeof *v);
    if (!v)
        return LUMX_ENOMEM;
    size_t k = 0;
    if (!dd) {
        uint64_t best = 0;
        double bd = INFINITY;
        for (uint64_t c = 0; c < h->ncols; c++) {
            double d = fabs(lumx_axis_time(&h->cols, c) - t0);
            if (d < bd) {
                bd = d;
                best = c;
            }
        }
        v[k].first = best;
        v[k++].count = 1;
    } else {
        for (uint64_t c = 0; c < h->ncols; c++) {
            double t = lumx_axis_time(&h->cols, c);
            if (t < t0 || t > t1)
                continue;
            if (k && v[k - 1].first + v[k - 1].count == c)
                v[k - 1].count++;
            else {
                v[k].first = c;
                v[k++].count = 1;
            }
        }
    }
    if (!k) {
        free(v);
        return lumx_fail(LUMX_EARG, "--time %s: no column in that interval", s);
    }
    *out = v;
    *n = k;
    return 0;
}

/* The selected columns as ranges (all when nothing is selected and
 * `dflt_all`, else column 0). */
static int selection(const img_args *a, const lumx_header *h, int dflt_all, lumx_range **out,
                     size_t *n)
{
    if (a->time)
        return parse_time_sel(a->time, h, out, n);
    if (a->cols)
        return parse_cols(a->cols, h->ncols, out, n);
    *out = cli_calloc(1, sizeof **out);
    if (!*out)
        return LUMX_ENOMEM;
    uint64_t c = a->col >= 0 ? (uint64_t)a->col : 0;
    if (c >= h->ncols) {
        free(*out);
        *out = NULL;
        return lumx_fail(LUMX_EARG, "--col %llu: the matrix has %llu columns",
                         (unsigned long long)c, (unsigned long long)h->ncols);
    }
    (*out)->first = a->col >= 0 || !dflt_all ? c : 0;
    (*out)->count = a->col >= 0 || !dflt_all ? 1 : h->ncols;
    *n = 1;
    return 0;
}

static int is_picture_name(const char *p)
{
    return lumx_image_format_from_name(p) == LUMX_IMG_HDR ||
           lumx_image_format_from_name(p) == LUMX_IMG_EXR;
}

static int open_random(cli_state *st, const char *path, lumx_source **out)
{
    int ret = cli_open_input(st, path, out);
    if (ret)
        return ret;
    uint32_t tc = 64;
    uint64_t per_row = (uint64_t)tc * lumx_source_header(*out)->ncomp * 4;
    uint32_t tr = (uint32_t)CLI_MAX(1, CLI_MIN((1u << 20) / per_row, 1u << 16));
    int rc = lumx_spill_tiled(out, *out, tr, tc, &st->opts);
    if (rc < 0)
        return cli_fail(st, rc);
    return 0;
}

int cli_write_picture(cli_state *st, const char *outp, const lumx_image *im, lumx_image_format f,
                      const lumx_image_wopts *wo, const lumx_png_opts *po)
{
    lumx_stream *os;
    int ret = cli_open_output(st, outp, 1, &os);
    if (ret)
        return ret;
    lumx_image tmp = *im;
    lumx_meta m;
    int rc = lumx_meta_copy(&m, &im->meta);
    if (rc < 0)
        return cli_finish_output(st, os, rc);
    if (!st->no_history && st->cmdline)
        rc = lumx_meta_add(&m, LUMX_KEY_HISTORY, st->cmdline);
    tmp.meta = m;
    if (rc == 0)
        rc = lumx_image_write(os, &tmp, f, wo, po, &st->opts);
    lumx_meta_free(&m);
    return cli_finish_output(st, os, rc);
}

static int write_picture(cli_state *st, const char *outp, const lumx_image *im,
                         const img_args *a)
{
    lumx_image_format f = lumx_image_format_from_name(outp);
    if (a->to) {
        char dotted[16];
        snprintf(dotted, sizeof dotted, "x.%s", a->to);
        f = lumx_image_format_from_name(dotted);
        if (f == LUMX_IMG_AUTO || strlen(a->to) > 4)
            return cli_usage_error(st, NULL, "--to: expected hdr, exr, png, svg or pdf");
    }
    if (f == LUMX_IMG_AUTO)
        return cli_usage_error(st, NULL,
                               "%s: name the output .hdr, .exr, .png, .svg or .pdf (or --to)", outp);
    return cli_write_picture(st, outp, im, f, &a->fo.w, &a->fo.png);
}

enum { SEL_NONE = -1, SEL_ONE = 0, SEL_ALL = 1 };

/* Open IN for random access with its selected columns (when nothing is
 * selected: SEL_NONE no list, SEL_ALL all of them, SEL_ONE column 0; SEL_ONE
 * also refuses more than one).  An exit code; on success *src and *sel are
 * the caller's. */
static int open_selected(cli_state *st, const img_args *a, const char *in, int dflt,
                         lumx_source **src, lumx_range **sel, size_t *nsel)
{
    *sel = NULL;
    *nsel = 0;
    int ret = open_random(st, in, src);
    if (ret)
        return ret;
    int rc = 0;
    if (dflt != SEL_NONE || a->cols || a->time || a->col >= 0)
        rc = selection(a, lumx_source_header(*src), dflt == SEL_ALL, sel, nsel);
    if (rc == 0 && dflt == SEL_ONE && (*nsel != 1 || (*sel)[0].count != 1))
        rc = lumx_fail(LUMX_EARG, "convert takes one column (use split for several)");
    if (rc < 0) {
        free(*sel);
        *sel = NULL;
        lumx_source_free(*src);
        *src = NULL;
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    }
    return 0;
}

static int do_split(cli_state *st, img_args *a, const char *in, const char *pattern)
{
    if (!a->fo.multipart && lumx_pattern_check(pattern) < 0)
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    lumx_source *src;
    lumx_range *sel;
    size_t nsel;
    int ret = open_selected(st, a, in, SEL_NONE, &src, &sel, &nsel);
    if (ret)
        return ret;
    int rc = 0;
    a->fo.pattern = pattern;
    a->fo.sel = sel;
    a->fo.nsel = nsel;
    a->fo.width = a->width;
    a->fo.height = a->height;
    a->fo.number_full = a->number != 0 && lumx_source_header(src)->cols.kind == LUMX_AXIS_TIME;
    a->fo.history = st->no_history ? NULL : st->cmdline;
    uint64_t n = 0;
    lumx_opts o = st->opts;
    o.progress = cli_progress;
    o.progress_ud = st;
    if (rc == 0)
        rc = lumx_frames_write(src, &a->fo, &o, &n);
    cli_progress_end(rc == 0);
    if (rc < 0)
        ret = cli_fail(st, rc);
    else if (!st->quiet)
        fprintf(stderr, "lumx image: %llu file%s written\n", (unsigned long long)n,
                n == 1 ? "" : "s");
    free(sel);
    lumx_source_free(src);
    return ret;
}

static int do_join(cli_state *st, img_args *a, const char *outp, char **ins, int nin)
{
    char **paths = NULL;
    size_t n = 0;
    int rc = 0;
    if (nin == 1 && strchr(ins[0], '%')) {
        rc = lumx_pattern_expand(ins[0], a->count, &paths, &n);
    } else {
        paths = cli_calloc((size_t)nin, sizeof *paths);
        if (!paths)
            rc = LUMX_ENOMEM;
        for (int i = 0; i < nin && rc == 0; i++, n++)
            if (!(paths[i] = cli_strdup(ins[i])))
                rc = LUMX_ENOMEM;
    }
    if (rc < 0) {
        lumx_paths_free(paths, n);
        return cli_fail(st, rc);
    }
    lumx_source *src;
    rc = lumx_images_source_new(&src, (const char *const *)paths, n, &st->opts);
    lumx_paths_free(paths, n);
    if (rc < 0)
        return cli_fail(st, rc);
    lumx_format f = lumx_format_from_name(outp);
    if (a->to && lumx_format_parse(a->to, &f) < 0) {
        lumx_source_free(src);
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    }
    if (f == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    return cli_emit(st, src, outp, f);
}

/* What a picture of a sheet is: its time ("21 Dec 15:00") or its column. */
static void column_label(const lumx_header *h, uint64_t col, char *buf, size_t size)
{
    static const char *const mon[12] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                        "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
    if (h->cols.kind == LUMX_AXIS_TIME) {
        double t = lumx_axis_time(&h->cols, col);
        if (isfinite(t)) {
            int month, day;
            double hours;
            lumx_time_split(t, h->cols.year, &month, &day, &hours);
            long minutes = lround(hours * 60);
            snprintf(buf, size, "%d %s %02ld:%02ld", day, mon[(month - 1) % 12], minutes / 60,
                     minutes % 60);
            return;
        }
    }
    snprintf(buf, size, "column %llu", (unsigned long long)col);
}

static int do_sheet(cli_state *st, img_args *a, const char *in, const char *outp)
{
    lumx_source *src;
    lumx_range *sel;
    size_t nsel;
    int ret = open_selected(st, a, in, SEL_ALL, &src, &sel, &nsel);
    if (ret)
        return ret;
    int rc;
    uint64_t total = 0;
    for (size_t i = 0; i < nsel; i++)
        total += sel[i].count;
    uint64_t *cols = total <= 100000 ? cli_calloc((size_t)total, sizeof *cols) : NULL;
    lumx_image *im = NULL;
    lumx_png_panels pn;
    if (!cols) {
        rc = lumx_fail(LUMX_ELIMIT, "%s: %llu pictures in one contact sheet", in,
                       (unsigned long long)total);
    } else {
        size_t k = 0;
        for (size_t i = 0; i < nsel; i++)
            for (uint64_t c = 0; c < sel[i].count; c++)
                cols[k++] = sel[i].first + c;
        rc = lumx_sheet_make(&im, &pn, src, cols, k, a->width, a->height, a->across, a->shrink,
                             a->gap, &st->opts);
    }
    char (*names)[32] = NULL;
    const char **labels = NULL;
    if (rc == 0 && !a->no_labels) {
        names = cli_calloc((size_t)total, sizeof *names);
        labels = cli_calloc((size_t)total, sizeof *labels);
        if (!names || !labels)
            rc = LUMX_ENOMEM;
        for (uint64_t i = 0; rc == 0 && i < total; i++) {
            column_label(lumx_source_header(src), cols[i], names[i], sizeof names[i]);
            labels[i] = names[i];
        }
    }
    if (rc < 0) {
        ret = cli_fail(st, rc);
    } else {
        pn.labels = labels; /* under the pictures as lumx_sheet_make laid them out */
        img_args b = *a;
        b.fo.png.panels = &pn;
        ret = write_picture(st, outp, im, &b);
    }
    free(labels);
    free(names);
    lumx_image_free(im);
    free(cols);
    free(sel);
    lumx_source_free(src);
    return ret;
}

static int do_convert(cli_state *st, img_args *a, const char *in, const char *outp)
{
    lumx_image *im = NULL;
    int rc;
    if (a->col < 0 && !a->cols && !a->time && (is_picture_name(in) || a->part > 0)) {
        lumx_stream *s;
        rc = lumx_stream_open_read(&s, in, 0);
        if (rc == 0) {
            const uint8_t *p;
            size_t got;
            rc = lumx_stream_peek(s, 4, &p, &got);
            if (rc == 0 && got == 4 && p[0] == 0x76 && p[1] == 0x2f && p[2] == 0x31 && p[3] == 1)
                rc = lumx_exr_read_part(&im, s, a->part, NULL, &st->opts);
            else if (rc == 0)
                rc = lumx_hdr_read(&im, s, &st->opts);
            lumx_stream_close(s);
        }
        if (rc < 0)
            return cli_fail(st, rc);
    } else {
        lumx_source *src;
        lumx_range *sel;
        size_t nsel;
        int ret = open_selected(st, a, in, SEL_ONE, &src, &sel, &nsel);
        if (ret)
            return ret;
        rc = lumx_image_from_column(&im, src, sel[0].first, a->width, a->height, &st->opts);
        free(sel);
        lumx_source_free(src);
        if (rc < 0)
            return cli_fail(st, rc);
    }
    int ret = write_picture(st, outp, im, a);
    lumx_image_free(im);
    return ret;
}

int cmd_image(int argc, char **argv)
{
    cli_state st;
    cli_init(&st, "image", argc, argv);
    int ret = EXIT_OK;
    img_args a;
    memset(&a, 0, sizeof a);
    a.col = -1;
    a.number = -1;
    a.gap = 2;
    a.fo.w.compression = LUMX_EXR_ZIP;
    const char *sub = argc >= 2 ? argv[1] : "";
    if (!strcmp(sub, "--help")) {
        usage_image(stdout);
        goto out;
    }
    if (strcmp(sub, "split") && strcmp(sub, "join") && strcmp(sub, "sheet") &&
        strcmp(sub, "convert")) {
        ret = cli_usage_error(&st, usage_image, "expected a subcommand: split, join, sheet or "
                                                "convert");
        goto out;
    }
    if ((ret = cli_parse(&st, image_opts, &a, usage_image, argc - 1, argv + 1)) != 0 || st.done)
        goto out;
    int nargs = st.nops;
    char **args = st.ops;
    if (!strcmp(sub, "join")) {
        if (nargs < 2) {
            ret = cli_usage_error(&st, usage_image, "join: expected OUT and pictures");
            goto out;
        }
        ret = do_join(&st, &a, args[0], args + 1, nargs - 1);
        goto out;
    }
    if (nargs != 2) {
        ret = cli_usage_error(&st, usage_image, "%s: expected IN and %s", sub,
                              !strcmp(sub, "split") ? "PATTERN" : "OUT");
        goto out;
    }
    if (!strcmp(sub, "split"))
        ret = do_split(&st, &a, args[0], args[1]);
    else if (!strcmp(sub, "sheet"))
        ret = do_sheet(&st, &a, args[0], args[1]);
    else
        ret = do_convert(&st, &a, args[0], args[1]);
out:
    cli_done(&st);
    return ret;
}
