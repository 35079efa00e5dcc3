/* SPDX-License-Identifier: MIT */
/* lumx image: pictures <-> matrices, contact sheets, previews. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/lumx_internal.h"
#include "cli.h"

void usage_image(FILE *f)
{
    fprintf(f,
            "Usage: lumx image split [options] IN PATTERN\n"
            "       lumx image join [options] OUT PATTERN|PICTURE...\n"
            "       lumx image sheet [options] IN OUT\n"
            "       lumx image convert [options] IN OUT\n\n"
            "split   one picture per column of a pixels x N matrix (rows = pixels of a\n"
            "        pixel axis, or --size), named PATTERN with a %%d (frame_%%04d.exr);\n"
            "        .hdr = Radiance RGBE, .exr = OpenEXR, .png = 8-bit preview.  With\n"
            "        --multipart PATTERN is one EXR holding a part per column.\n"
            "join    pictures of one size (window_%%03d.hdr, or a list) become one matrix:\n"
            "        rows = pixels (a pixel axis with the first picture's view), a column\n"
            "        per picture, 3 components: what rcontrib writes for an image view\n"
            "        matrix, as one V matrix.  OUT: .lmx or \"-\" = LMX, else Radiance float.\n"
            "sheet   a contact sheet of selected columns in one picture.\n"
            "convert a picture (HDR or EXR; --part N of a multi-part EXR) or one column\n"
            "        (--col) of a pixels x N matrix to HDR, EXR or a PNG preview.\n\n"
            "Selection (split, sheet, convert):\n"
            "  --cols LIST        columns, e.g. 0-23,100 [all; convert: 0]\n"
            "  --col N            one column\n"
            "  --time T[..T2]     columns of a time axis between two times (MM-DDTHH:MM),\n"
            "                     or the one nearest a time\n"
            "  --size WxH         picture size when the rows are not a pixel axis\n"
            "  --part N           convert: part N of a multi-part EXR [0]\n"
            "  --number column|time  number split files by column or by the index in the\n"
            "                     full time series [time for a time axis]\n"
            "Pictures:\n"
            "  --to hdr|exr|png   the picture format [from the output name]\n"
            "  --float            EXR 32-bit float channels [half]\n"
            "  --compression C    EXR: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa,\n"
            "                     dwab [zip]\n"
            "  --tile-size N      EXR tiled with N x N tiles [scanlines]\n"
            "  --luminance        EXR: one Y channel\n"
            "  --flat             HDR: flat scanlines [run-length]\n"
            "  --exposure E       HDR: multiply by E and record EXPOSURE=E\n"
            "  --multipart        split: one multi-part EXR\n"
            "  --count N          join: the pattern names exactly N files [up to the first\n"
            "                     missing one]\n"
            "  --across N, --shrink K, --gap G   sheet: pictures per row [about square],\n"
            "                     reduction factor [1], black pixels between [2]\n"
            "PNG previews:\n"
            "  --falsecolor       false colour with a legend [tone-mapped]\n"
            "  --scale V          top of the false colour scale [a round value above the\n"
            "                     99th percentile]\n"
            "  --decades N        log scale over N decades [linear]\n"
            "  --ndiv N           legend divisions [8]\n"
            "  --multiplier M     value to lux or cd/m2 [179 for Radiance watts, else 1]\n"
            "  --label TEXT       legend units [lux or cd/m2 from the units]\n"
            "  --no-legend        no legend\n"
            "  --png-exposure E   tone mapping exposure [automatic]\n\n" CLI_GLOBAL_HELP);
}

enum {
    OPT_COLS = 1,
    OPT_COL,
    OPT_TIME,
    OPT_SIZE,
    OPT_NUMBER,
    OPT_FLOAT,
    OPT_COMPRESSION,
    OPT_TILE_EXR,
    OPT_LUMINANCE,
    OPT_FLAT,
    OPT_EXPOSURE,
    OPT_MULTIPART,
    OPT_COUNT,
    OPT_ACROSS,
    OPT_SHRINK,
    OPT_GAP,
    OPT_FALSECOLOR,
    OPT_SCALE,
    OPT_DECADES,
    OPT_NDIV,
    OPT_MULT,
    OPT_LABEL,
    OPT_NOLEGEND,
    OPT_PNGEXPO,
    OPT_PART,
    OPT_TO
};

typedef struct img_args {
    const char *cols, *time;
    int64_t col;
    uint32_t width, height;
    int number; /* -1 auto, 0 column, 1 time */
    uint64_t count;
    uint32_t across, shrink, gap;
    int part;
    const char *to;
    lumx_frames_opts fo;
} img_args;

/* Parse "0-23,100" into ascending, non-overlapping ranges. */
static int parse_cols(const char *s, uint64_t ncols, lumx_range **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    size_t cap = 8, k = 0;
    lumx_range *v = lumx_malloc_array(cap, sizeof *v);
    if (!v)
        return LUMX_ENOMEM;
    const char *p = s;
    while (*p) {
        char *e;
        unsigned long long a = strtoull(p, &e, 10), b;
        if (e == p)
            goto bad;
        b = a;
        if (*e == '-') {
            p = e + 1;
            b = strtoull(p, &e, 10);
            if (e == p || b < a)
                goto bad;
        }
        if (b >= ncols) {
            free(v);
            return lumx_fail(LUMX_EARG, "--cols %s: column %llu, the matrix has %llu", s, b,
                             (unsigned long long)ncols);
        }
        if (k && a < v[k - 1].first + v[k - 1].count) {
            free(v);
            return lumx_fail(LUMX_EARG, "--cols %s: ranges must ascend without overlap", s);
        }
        if (k == cap) {
            lumx_range *nv = lumx_realloc(v, 2 * cap * sizeof *v);
            if (!nv) {
                free(v);
                return LUMX_ENOMEM;
            }
            v = nv;
            cap *= 2;
        }
        v[k].first = a;
        v[k].count = b - a + 1;
        k++;
        if (*e == ',')
            e++;
        else if (*e)
            goto bad;
        p = e;
    }
    if (!k)
        goto bad;
    *out = v;
    *n = k;
    return 0;
bad:
    free(v);
    return lumx_fail(LUMX_EARG, "--cols: expected a list like 0-23,100, got \"%s\"", s);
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
    lumx_range *v = lumx_malloc_array(h->ncols ? (size_t)h->ncols : 1, sizeof *v);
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
    *out = lumx_malloc(sizeof **out);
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
    uint32_t tr = (uint32_t)LUMX_MAX(1, LUMX_MIN((1u << 20) / per_row, 1u << 16));
    int rc = lumx_spill_tiled(out, *out, tr, tc, &st->opts);
    if (rc < 0)
        return cli_fail(st, rc);
    return 0;
}

/* Write a picture under outp (atomic, with this command line in its history):
 * HDR or EXR with wo, or a PNG preview with po.  Shared with timestep's
 * per-step pictures. */
int cli_write_picture(cli_state *st, const char *outp, const lumx_image *im, lumx_image_format f,
                      const lumx_image_wopts *wo, const lumx_png_opts *po);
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
        rc = f == LUMX_IMG_PNG ? lumx_png_write(os, &tmp, po, &st->opts)
                               : lumx_image_write(os, &tmp, f, wo, &st->opts);
    lumx_meta_free(&m);
    return cli_finish_output(st, os, rc);
}

static int write_picture(cli_state *st, const char *outp, const lumx_image *im,
                         const img_args *a)
{
    lumx_image_format f = lumx_image_format_from_name(outp);
    if (a->to) {
        f = !strcmp(a->to, "hdr") ? LUMX_IMG_HDR : !strcmp(a->to, "exr") ? LUMX_IMG_EXR
            : !strcmp(a->to, "png")                                      ? LUMX_IMG_PNG
                                                                         : LUMX_IMG_AUTO;
        if (f == LUMX_IMG_AUTO)
            return cli_usage_error(st, NULL, "--to: expected hdr, exr or png");
    }
    if (f == LUMX_IMG_AUTO)
        return cli_usage_error(st, NULL, "%s: name the output .hdr, .exr or .png (or --to)", outp);
    return cli_write_picture(st, outp, im, f, &a->fo.w, &a->fo.png);
}

static int do_split(cli_state *st, img_args *a, const char *in, const char *pattern)
{
    if (!a->fo.multipart && lumx_pattern_check(pattern) < 0)
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    lumx_source *src;
    int ret = open_random(st, in, &src);
    if (ret)
        return ret;
    lumx_range *sel = NULL;
    size_t nsel = 0;
    int rc = 0;
    if (a->cols || a->time || a->col >= 0)
        rc = selection(a, lumx_source_header(src), 1, &sel, &nsel);
    if (rc < 0) {
        lumx_source_free(src);
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    }
    a->fo.pattern = pattern;
    a->fo.sel = sel;
    a->fo.nsel = nsel;
    a->fo.width = a->width;
    a->fo.height = a->height;
    a->fo.number_full = a->number != 0 && lumx_source_header(src)->cols.kind == LUMX_AXIS_TIME;
    a->fo.history = st->no_history ? NULL : st->cmdline;
    uint64_t n = 0;
    if (rc == 0)
        rc = lumx_frames_write(src, &a->fo, &st->opts, &n);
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
        paths = lumx_calloc((size_t)nin, sizeof *paths);
        if (!paths)
            rc = LUMX_ENOMEM;
        for (int i = 0; i < nin && rc == 0; i++, n++)
            if (!(paths[i] = lumx_strdup(ins[i])))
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
    lumx_header oh;
    int ret = cli_output_header(st, lumx_source_header(src), &oh);
    if (ret == 0) {
        lumx_stream *os;
        if ((ret = cli_open_output(st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
            ret = cli_finish_output(st, os, lumx_write(src, os, &oh, f, &st->opts));
        lumx_header_free(&oh);
    }
    lumx_source_free(src);
    return ret;
}

static int do_sheet(cli_state *st, img_args *a, const char *in, const char *outp)
{
    lumx_source *src;
    int ret = open_random(st, in, &src);
    if (ret)
        return ret;
    lumx_range *sel = NULL;
    size_t nsel = 0;
    int rc = selection(a, lumx_source_header(src), 1, &sel, &nsel);
    if (rc < 0) {
        lumx_source_free(src);
        return cli_usage_error(st, NULL, "%s", lumx_errmsg());
    }
    uint64_t total = 0;
    for (size_t i = 0; i < nsel; i++)
        total += sel[i].count;
    uint64_t *cols = total <= 100000 ? lumx_malloc_array((size_t)total, sizeof *cols) : NULL;
    lumx_image *im = NULL;
    if (!cols) {
        rc = lumx_fail(LUMX_ELIMIT, "%s: %llu pictures in one contact sheet", in,
                       (unsigned long long)total);
    } else {
        size_t k = 0;
        for (size_t i = 0; i < nsel; i++)
            for (uint64_t c = 0; c < sel[i].count; c++)
                cols[k++] = sel[i].first + c;
        rc = lumx_sheet_make(&im, src, cols, k, a->width, a->height, a->across, a->shrink, a->gap,
                             &st->opts);
    }
    if (rc < 0)
        ret = cli_fail(st, rc);
    else
        ret = write_picture(st, outp, im, a);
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
        int ret = open_random(st, in, &src);
        if (ret)
            return ret;
        lumx_range *sel = NULL;
        size_t nsel = 0;
        rc = selection(a, lumx_source_header(src), 0, &sel, &nsel);
        if (rc == 0 && (nsel != 1 || sel[0].count != 1))
            rc = lumx_fail(LUMX_EARG, "convert takes one column (use split for several)");
        if (rc < 0) {
            free(sel);
            lumx_source_free(src);
            return cli_usage_error(st, NULL, "%s", lumx_errmsg());
        }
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

static int parse_u32(const char *s, uint32_t lo, uint32_t hi, uint32_t *out)
{
    uint64_t u;
    if (lumx_parse_u64(s, &u) < 0 || u < lo || u > hi)
        return -1;
    *out = (uint32_t)u;
    return 0;
}

int cmd_image(int argc, char **argv)
{
    static const struct option lopts[] = {
        {"cols", required_argument, NULL, OPT_COLS},
        {"col", required_argument, NULL, OPT_COL},
        {"time", required_argument, NULL, OPT_TIME},
        {"size", required_argument, NULL, OPT_SIZE},
        {"number", required_argument, NULL, OPT_NUMBER},
        {"float", no_argument, NULL, OPT_FLOAT},
        {"compression", required_argument, NULL, OPT_COMPRESSION},
        {"tile-size", required_argument, NULL, OPT_TILE_EXR},
        {"luminance", no_argument, NULL, OPT_LUMINANCE},
        {"flat", no_argument, NULL, OPT_FLAT},
        {"exposure", required_argument, NULL, OPT_EXPOSURE},
        {"multipart", no_argument, NULL, OPT_MULTIPART},
        {"count", required_argument, NULL, OPT_COUNT},
        {"across", required_argument, NULL, OPT_ACROSS},
        {"shrink", required_argument, NULL, OPT_SHRINK},
        {"gap", required_argument, NULL, OPT_GAP},
        {"falsecolor", no_argument, NULL, OPT_FALSECOLOR},
        {"scale", required_argument, NULL, OPT_SCALE},
        {"decades", required_argument, NULL, OPT_DECADES},
        {"ndiv", required_argument, NULL, OPT_NDIV},
        {"multiplier", required_argument, NULL, OPT_MULT},
        {"label", required_argument, NULL, OPT_LABEL},
        {"no-legend", no_argument, NULL, OPT_NOLEGEND},
        {"png-exposure", required_argument, NULL, OPT_PNGEXPO},
        {"part", required_argument, NULL, OPT_PART},
        {"to", required_argument, NULL, OPT_TO},
        CLI_GLOBAL_LONGOPTS,
        {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, "image", argc, argv);
    int ret = EXIT_OK, c;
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
    argc--;
    argv++;
    optind = 1;
    while ((c = getopt_long(argc, argv, "fq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        const char *bad = NULL;
        double d;
        uint64_t u;
        switch (c) {
        case OPT_COLS: a.cols = optarg; break;
        case OPT_COL:
            if (lumx_parse_u64(optarg, &u) < 0 || u > LUMX_MAX_DIM)
                bad = "--col: expected a column number";
            a.col = (int64_t)u;
            break;
        case OPT_TIME: a.time = optarg; break;
        case OPT_SIZE: {
            unsigned w, h;
            int n = 0;
            if (sscanf(optarg, "%ux%u%n", &w, &h, &n) != 2 || optarg[n] || !w || !h ||
                w > LUMX_IMAGE_MAX_DIM || h > LUMX_IMAGE_MAX_DIM)
                bad = "--size: expected WxH";
            a.width = w;
            a.height = h;
            break;
        }
        case OPT_NUMBER:
            if (!strcmp(optarg, "column"))
                a.number = 0;
            else if (!strcmp(optarg, "time"))
                a.number = 1;
            else
                bad = "--number: expected column or time";
            break;
        case OPT_FLOAT: a.fo.w.exr_float = 1; break;
        case OPT_COMPRESSION:
            if (lumx_exr_compression_parse(optarg, &a.fo.w.compression) < 0)
                bad = lumx_errmsg();
            break;
        case OPT_TILE_EXR:
            if (parse_u32(optarg, 1, 65536, &a.fo.w.tile) < 0)
                bad = "--tile-size: expected 1..65536";
            break;
        case OPT_LUMINANCE: a.fo.w.luminance = 1; break;
        case OPT_FLAT: a.fo.w.flat = 1; break;
        case OPT_EXPOSURE:
            if (lumx_parse_double(optarg, &a.fo.w.exposure) < 0 || !(a.fo.w.exposure > 0))
                bad = "--exposure: expected a positive number";
            break;
        case OPT_MULTIPART: a.fo.multipart = 1; break;
        case OPT_COUNT:
            if (lumx_parse_u64(optarg, &a.count) < 0 || !a.count)
                bad = "--count: expected a positive count";
            break;
        case OPT_ACROSS:
            if (parse_u32(optarg, 1, 100000, &a.across) < 0)
                bad = "--across: expected a positive count";
            break;
        case OPT_SHRINK:
            if (parse_u32(optarg, 1, 1u << 16, &a.shrink) < 0)
                bad = "--shrink: expected a positive factor";
            break;
        case OPT_GAP:
            if (parse_u32(optarg, 0, 1u << 16, &a.gap) < 0)
                bad = "--gap: expected pixels";
            break;
        case OPT_FALSECOLOR: a.fo.png.falsecolor = 1; break;
        case OPT_SCALE:
            if (lumx_parse_double(optarg, &a.fo.png.scale) < 0 || !(a.fo.png.scale > 0))
                bad = "--scale: expected a positive number";
            break;
        case OPT_DECADES:
            if (lumx_parse_double(optarg, &d) < 0 || d < 1 || d > 20 || d != floor(d))
                bad = "--decades: expected 1..20";
            a.fo.png.decades = (int)d;
            break;
        case OPT_NDIV:
            if (lumx_parse_double(optarg, &d) < 0 || d < 1 || d > 64 || d != floor(d))
                bad = "--ndiv: expected 1..64";
            a.fo.png.ndiv = (int)d;
            break;
        case OPT_MULT:
            if (lumx_parse_double(optarg, &a.fo.png.multiplier) < 0 || !(a.fo.png.multiplier > 0))
                bad = "--multiplier: expected a positive number";
            break;
        case OPT_LABEL: a.fo.png.label = optarg; break;
        case OPT_NOLEGEND: a.fo.png.legend = -1; break;
        case OPT_PNGEXPO:
            if (lumx_parse_double(optarg, &a.fo.png.exposure) < 0 || !(a.fo.png.exposure > 0))
                bad = "--png-exposure: expected a positive number";
            break;
        case OPT_PART:
            if (lumx_parse_double(optarg, &d) < 0 || d < 0 || d > 100000 || d != floor(d))
                bad = "--part: expected a part number";
            a.part = (int)d;
            break;
        case OPT_TO: a.to = optarg; break;
        case OPT_HELP: usage_image(stdout); goto out;
        default: ret = cli_usage_error(&st, usage_image, "bad option"); goto out;
        }
        if (bad) {
            ret = cli_usage_error(&st, usage_image, "%s", bad);
            goto out;
        }
    }
    int nargs = argc - optind;
    char **args = argv + optind;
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
