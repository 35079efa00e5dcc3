/* SPDX-License-Identifier: MIT */
/* lumx matmul and lumx timestep: chains of products in the cheapest order. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "../common/lumx_internal.h"
#include "cli.h"
#include "lumx/lumx_image.h"

#define PRODUCT_OPTS_HELP                                                                      \
    "  -o FILE     output [- = stdout]; format from the extension or --to\n"                   \
    "  --to FMT    lmx, ascii, float, double [lmx for stdout]\n"                               \
    "  --exact     accumulate in float64 throughout\n"                                         \
    "  --float     float32 GEMM everywhere (fastest, least accurate)\n"                        \
    "              [default: float32 GEMM for calls whose factors are both\n"                  \
    "              non-negative, in pieces of at most 256 terms summed in float64;\n"          \
    "              float64 for calls with a negative factor]\n"                                \
    "  --force-chain  multiply even when the axis descriptors do not chain\n"                  \
    "  --solar     a BSDF XML operand gives its solar band [visible]\n"                       \
    "  -v          report the order, the work done and skipped, and the time\n"                  \
    "  --resume    (MPI) reuse the parts an interrupted run left beside the output,\n"          \
    "              compute only what is missing (see lumx-mpi(7))\n"

void usage_matmul(FILE *f)
{
    fprintf(f,
            "Usage: lumx matmul [options] A B [C ...]\n\n"
            "Multiply a chain of matrices (any formats lumx reads).  Components multiply\n"
            "per channel (3 x 3 -> 3); a 1-component operand broadcasts.  The columns of\n"
            "each operand must chain with the rows of the next: counts equal, and axis\n"
            "descriptors compatible (Klems with Klems of the same basis and orientation,\n"
            "sky with sky of the same subdivision); a mismatch prints both descriptors.\n"
            "The association order is chosen from the dimensions by cost; the first\n"
            "operand is streamed when that order allows it (its rows are read once),\n"
            "the rest is held in memory within --mem.  Selections (--rows, --cols and\n"
            "the time filters) are pushed into the operands: only what is kept is\n"
            "computed.\n\n"
            "Options:\n" PRODUCT_OPTS_HELP CLI_SEL_HELP "\n" CLI_GLOBAL_HELP);
}

void usage_timestep(FILE *f)
{
    fprintf(f,
            "Usage: lumx timestep [options] V T D S\n"
            "       lumx timestep [options] DC S\n\n"
            "The three-phase product V.T.D.S (what Radiance's dctimestep does): V maps\n"
            "window bins to sensors or pixels, T is the window's BSDF (Klems x Klems),\n"
            "D maps sky patches to window bins, S is a sky vector or an annual sky\n"
            "matrix (patches x time steps); or the two-phase DC.S.  The bases must chain.\n"
            "T may be a WINDOW6 BSDF XML file: its T matrix is built as Radiance does\n"
            "(Transmission Front, or Transmission Back by reciprocity), in V's window\n"
            "frame.\n"
            "The result has V's rows and S's columns; with a sensor V its units are\n"
            "irradiance (lux after `lumx lux`), with an image V radiance.\n"
            "With -o NAME containing %%d (e.g. step_%%04d.mtx) one file per time step is\n"
            "written, named by the step's index in S (operands must then be files); with\n"
            "an image V and a name ending .hdr, .exr or .png, one picture per step\n"
            "(EXR: half, PIZ; PNG: a tone-mapped preview).\n\n"
            "Options:\n" PRODUCT_OPTS_HELP CLI_SEL_HELP "\n" CLI_GLOBAL_HELP);
}

enum { OPT_TO = 1, OPT_EXACT, OPT_FLOAT, OPT_FORCE_CHAIN, OPT_SOLAR, OPT_RESUME };

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* A name with one integer conversion (%d, %04d, ...) and otherwise only
 * %%: the index of its '%'; -1 if there is none, -2 if the pattern is not of
 * that form (it goes to snprintf, so nothing else may pass). */
static int pattern_pos(const char *s)
{
    int pos = -1;
    for (int i = 0; s[i]; i++) {
        if (s[i] != '%')
            continue;
        if (s[i + 1] == '%') {
            i++;
            continue;
        }
        int j = i + 1;
        while (s[j] == '0' || s[j] == '-')
            j++;
        while (s[j] >= '0' && s[j] <= '9')
            j++;
        if ((s[j] != 'd' && s[j] != 'i' && s[j] != 'u') || pos >= 0)
            return -2;
        pos = i;
        i = j;
    }
    return pos;
}

/* Format a validated pattern (pattern_pos >= 0) with a step number. */
static void name_step(char *buf, size_t n, const char *pattern, uint64_t step)
{
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    snprintf(buf, n, pattern, (int)step);
#pragma GCC diagnostic pop
}

static int is_xml(const char *name)
{
    size_t n = strlen(name);
    return n > 4 && !strcasecmp(name + n - 4, ".xml") && name[0] != '!';
}

/* A BSDF XML operand becomes its T matrix (what rmtxop and dctimestep do),
 * in the window frame of its Klems neighbour, or Radiance's kbinS frame. */
static int open_xml(cli_state *st, const char *name, const lumx_axis *frame, int solar,
                    lumx_source **out)
{
    lumx_bsdf *b;
    int rc = lumx_bsdf_read(&b, name, 0, &st->opts);
    if (rc < 0)
        return rc;
    lumx_bsdf_mopts mo;
    lumx_bsdf_mopts_init(&mo);
    mo.band = solar ? LUMX_BSDF_SOLAR : LUMX_BSDF_VISIBLE;
    if (frame && frame->kind == LUMX_AXIS_KLEMS && frame->has_frame) {
        memcpy(mo.normal, frame->normal, sizeof mo.normal);
        memcpy(mo.up, frame->up, sizeof mo.up);
    }
    rc = lumx_bsdf_matrix_new(out, b, &mo, NULL);
    lumx_bsdf_free(b);
    return rc;
}

/* One operand: a matrix, or a BSDF XML file as its T in `frame` (the
 * Klems axis of its neighbour; NULL = Radiance's kbinS).  Exit code. */
int cli_open_operand(cli_state *st, const char *name, const lumx_axis *frame, lumx_source **out);
int cli_open_operand(cli_state *st, const char *name, const lumx_axis *frame, lumx_source **out)
{
    int rc;
    if (is_xml(name)) {
        rc = open_xml(st, name, frame, 0, out);
    } else {
        lumx_opts io = st->opts;
        io.tile_rows = io.tile_cols = 0;
        rc = lumx_open(out, name, LUMX_STREAM_ALLOW_CMD, &io);
    }
    return rc < 0 ? cli_fail(st, rc) : 0;
}

static int open_operands(cli_state *st, char **names, size_t n, int solar, lumx_source **ops)
{
    for (size_t i = 0; i < n; i++)
        ops[i] = NULL;
    int rc = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        if (is_xml(names[i]))
            continue; /* once its neighbours are open */
        lumx_opts io = st->opts;
        io.tile_rows = io.tile_cols = 0;
        rc = lumx_open(&ops[i], names[i], LUMX_STREAM_ALLOW_CMD, &io);
    }
    for (size_t i = 0; i < n && rc == 0; i++) {
        if (!is_xml(names[i]))
            continue;
        const lumx_axis *fr = i > 0 && ops[i - 1] ? &lumx_source_header(ops[i - 1])->cols
                              : i + 1 < n && ops[i + 1] ? &lumx_source_header(ops[i + 1])->rows
                                                        : NULL;
        rc = open_xml(st, names[i], fr, solar, &ops[i]);
    }
    if (rc < 0) {
        for (size_t j = 0; j < n; j++)
            lumx_source_free(ops[j]);
        return cli_fail(st, rc);
    }
    return 0;
}

/* The product of the named operands, with units as timestep defines them. */
static int solar_band;

static int make_product(cli_state *st, char **names, size_t n, const lumx_matmul_opts *mo,
                        int timestep, lumx_source **out)
{
    lumx_source *ops[64];
    int ret = open_operands(st, names, n, solar_band, ops);
    if (ret)
        return ret;
    int sensor_rows = lumx_source_header(ops[0])->rows.kind == LUMX_AXIS_SENSOR;
    int pixel_rows = lumx_source_header(ops[0])->rows.kind == LUMX_AXIS_PIXEL;
    lumx_units sky = lumx_source_header(ops[n - 1])->units;
    int rc = lumx_matmul_new(out, ops, n, mo, &st->opts);
    if (rc < 0)
        return cli_fail(st, rc);
    if (timestep && sky == LUMX_UNITS_RADIANCE && (sensor_rows || pixel_rows))
        rc = lumx_source_set_units(*out, sensor_rows ? LUMX_UNITS_IRRADIANCE
                                                     : LUMX_UNITS_RADIANCE);
    if (rc < 0) {
        lumx_source_free(*out);
        *out = NULL;
        return cli_fail(st, rc);
    }
    return 0;
}

/* cmd_image.c */
int cli_write_picture(cli_state *st, const char *outp, const lumx_image *im, lumx_image_format f,
                      const lumx_image_wopts *wo, const lumx_png_opts *po);

/* One step as a picture: EXR half with PIZ (on noisy renderings faster than
 * zip and as small: 100 frames of 256 x 256 in 0.89 s and 11.4 MB, zip 1.47 s
 * and 12.3 MB), HDR run-length, or a tone-mapped PNG preview.  Takes ownership of cs. */
static int emit_picture(cli_state *st, lumx_source *cs, const char *name, lumx_image_format f)
{
    lumx_image *im = NULL;
    int rc = lumx_image_from_column(&im, cs, 0, 0, 0, &st->opts);
    lumx_source_free(cs);
    if (rc < 0)
        return cli_fail(st, rc);
    lumx_image_wopts wo = {.compression = LUMX_EXR_PIZ};
    lumx_png_opts po = {0};
    int ret = cli_write_picture(st, name, im, f, &wo, &po);
    lumx_image_free(im);
    return ret;
}

/* One file per kept column of the product: in groups that fit in --mem,
 * each group a fresh product restricted to its columns. */
static int per_step(cli_state *st, char **names, size_t n, const lumx_matmul_opts *mo,
                    int timestep, const cli_sel *sel, const char *pattern, const char *to)
{
    for (size_t i = 0; i < n; i++)
        if (!strcmp(names[i], "-") || names[i][0] == '!')
            return cli_usage_error(st, NULL, "one file per time step reads the operands once per "
                                             "group of steps: %s must be a file",
                                   names[i]);
    lumx_source *p;
    int ret = make_product(st, names, n, mo, timestep, &p);
    if (ret)
        return ret;
    lumx_range *rows = NULL, *cols = NULL;
    size_t nr = 0, nc = 0;
    if ((ret = cli_sel_resolve(st, sel, &p, &rows, &nr, &cols, &nc)) != 0) {
        lumx_source_free(p);
        return ret;
    }
    /* the kept columns, one by one */
    uint64_t total = 0, N = lumx_source_header(p)->ncols;
    uint64_t R = rows ? 0 : lumx_source_header(p)->nrows;
    for (size_t i = 0; rows && i < nr; i++)
        R += rows[i].count;
    uint64_t *keep = NULL;
    if (cols) {
        for (size_t i = 0; i < nc; i++)
            total += cols[i].count;
    } else {
        total = N;
    }
    keep = lumx_malloc_array(total + 1, sizeof *keep);
    if (!keep) {
        ret = cli_fail(st, LUMX_ENOMEM);
        goto done;
    }
    for (uint64_t q = 0, i = 0; i < (cols ? nc : 1); i++) {
        uint64_t a = cols ? cols[i].first : 0, cnt = cols ? cols[i].count : N;
        for (uint64_t k = 0; k < cnt; k++)
            keep[q++] = a + k;
    }
    lumx_axis_kind p_rows_kind = lumx_source_header(p)->rows.kind;
    lumx_source_free(p);
    p = NULL;
    uint64_t per_col = (R ? R : 1) * 3 * 8;
    uint64_t G = lumx_opts_mem(&st->opts) / 4 / per_col;
    if (G < 1)
        G = 1;
    if (G > 1024)
        G = 1024;
    /* pictures (.hdr .exr .png) for an image view matrix, else matrices */
    lumx_format f = LUMX_FMT_AUTO;
    lumx_image_format pic = to ? LUMX_IMG_AUTO : lumx_image_format_from_name(pattern);
    if (pic != LUMX_IMG_AUTO && p_rows_kind != LUMX_AXIS_PIXEL) {
        ret = cli_usage_error(st, NULL, "-o %s: pictures need an image view matrix (rows = "
                                        "pixels); name the steps .mtx, .txt or .lmx",
                              pattern);
        goto done;
    }
    if (pic == LUMX_IMG_AUTO && (ret = cli_output_format(st, pattern, to, &f)) != 0)
        goto done;
    for (uint64_t g0 = 0; g0 < total && !ret; g0 += G) {
        uint64_t gn = LUMX_MIN(G, total - g0);
        lumx_range *gc = lumx_malloc_array(gn + 1, sizeof *gc);
        if (!gc) {
            ret = cli_fail(st, LUMX_ENOMEM);
            break;
        }
        size_t ngc = 0;
        for (uint64_t k = 0; k < gn; k++) {
            uint64_t c = keep[g0 + k];
            if (ngc && gc[ngc - 1].first + gc[ngc - 1].count == c)
                gc[ngc - 1].count++;
            else
                gc[ngc++] = (lumx_range){c, 1};
        }
        lumx_source *q = NULL, *s = NULL;
        ret = make_product(st, names, n, mo, timestep, &q);
        int rc = 0;
        if (!ret && (rc = lumx_slice_new(&s, q, rows, nr, gc, ngc, &st->opts)) < 0)
            ret = cli_fail(st, rc);
        free(gc);
        if (ret)
            break;
        float *data;
        lumx_opts so = st->opts;
        if ((rc = lumx_source_slurp(s, LUMX_F32, &so, (void **)&data)) < 0) {
            ret = cli_fail(st, rc);
            lumx_source_free(s);
            break;
        }
        const lumx_header *sh = lumx_source_header(s);
        for (uint64_t k = 0; k < gn && !ret; k++) {
            uint64_t step = keep[g0 + k];
            char name[4096];
            name_step(name, sizeof name, pattern, step);
            lumx_header ch;
            lumx_header_init(&ch);
            ch.nrows = sh->nrows;
            ch.ncols = 1;
            ch.ncomp = sh->ncomp;
            ch.units = sh->units;
            ch.comps = sh->comps;
            lumx_header_default_tiles(&ch, 0);
            rc = lumx_axis_copy(&ch.rows, &sh->rows);
            lumx_range one = {k, 1};
            if (rc == 0)
                rc = lumx_axis_slice(&ch.cols, &sh->cols, &one, 1);
            char frame[64];
            snprintf(frame, sizeof frame, "FRAME=%llu", (unsigned long long)step);
            if (rc == 0)
                rc = lumx_meta_add(&ch.meta, LUMX_KEY_RADIANCE, frame);
            float *col = lumx_malloc_array((size_t)sh->nrows * sh->ncomp + 1, 4);
            if (rc == 0 && !col)
                rc = LUMX_ENOMEM;
            for (uint64_t r = 0; rc == 0 && r < sh->nrows; r++)
                for (uint32_t c = 0; c < sh->ncomp; c++)
                    col[r * sh->ncomp + c] = data[(r * sh->ncols + k) * sh->ncomp + c];
            lumx_source *cs = NULL;
            if (rc == 0)
                rc = lumx_mem_source_new(&cs, &ch, col, 1, name);
            else
                free(col);
            lumx_header_free(&ch);
            if (rc < 0)
                ret = cli_fail(st, rc);
            else if (pic != LUMX_IMG_AUTO)
                ret = emit_picture(st, cs, name, pic);
            else
                ret = cli_emit(st, cs, name, f);
        }
        free(data);
        lumx_source_free(s);
    }
done:
    free(keep);
    free(rows);
    free(cols);
    lumx_source_free(p);
    return ret;
}

static int run_product(int argc, char **argv, const char *cmd, void (*usage)(FILE *), int timestep)
{
    static const struct option lopts[] = {{"to", required_argument, NULL, OPT_TO},
                                          {"exact", no_argument, NULL, OPT_EXACT},
                                          {"float", no_argument, NULL, OPT_FLOAT},
                                          {"force-chain", no_argument, NULL, OPT_FORCE_CHAIN},
                                          {"solar", no_argument, NULL, OPT_SOLAR},
                                          {"resume", no_argument, NULL, OPT_RESUME},
                                          {"output", required_argument, NULL, 'o'},
                                          {"verbose", no_argument, NULL, 'v'},
                                          CLI_SEL_LONGOPTS,
                                          CLI_GLOBAL_LONGOPTS,
                                          {NULL, 0, NULL, 0}};
    cli_state st;
    cli_init(&st, cmd, argc, argv);
    cli_sel sel;
    cli_sel_init(&sel);
    const char *to = NULL, *outp = "-";
    lumx_matmul_opts mo = {0};
    int c, ret = EXIT_OK, verbose = 0, resume = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:vfq", lopts, NULL)) != -1) {
        int g = cli_global_opt(&st, c, optarg);
        if (g == 0)
            g = cli_sel_opt(&st, &sel, c, optarg);
        if (g < 0) {
            ret = EXIT_USAGE;
            goto out;
        }
        if (g)
            continue;
        switch (c) {
        case OPT_TO: to = optarg; break;
        case OPT_EXACT: mo.precision = LUMX_PREC_EXACT; break;
        case OPT_FLOAT: mo.precision = LUMX_PREC_FLOAT; break;
        case OPT_FORCE_CHAIN: mo.force = 1; break;
        case OPT_SOLAR: solar_band = 1; break;
        case OPT_RESUME: resume = 1; break;
        case 'o': outp = optarg; break;
        case 'v': verbose = 1; break;
        case OPT_HELP: usage(stdout); goto out;
        default: ret = cli_usage_error(&st, usage, "bad option"); goto out;
        }
    }
    size_t n = (size_t)(argc - optind);
    if (timestep ? n != 2 && n != 4 : n < 2 || n > 64) {
        ret = cli_usage_error(&st, usage, timestep ? "expected V T D S, or DC S"
                                                   : "expected 2 to 64 operands");
        goto out;
    }
    int stdin_used = 0;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(argv[optind + (int)i], "-") && stdin_used++) {
            ret = cli_usage_error(&st, usage, "stdin (-) can be only one operand");
            goto out;
        }
    int pp = pattern_pos(outp);
    if (pp == -2) {
        ret = cli_usage_error(&st, usage, "-o %s: a name may hold one %%d-style conversion and "
                                          "%%%% only",
                              outp);
        goto out;
    }
    if (pp >= 0 && !timestep) {
        ret = cli_usage_error(&st, usage, "one file per step (-o NAME%%d) is for timestep");
        goto out;
    }
    if (timestep && pp >= 0) {
        /* under MPI, one file per step is written by rank 0 alone */
        ret = cli_mpi_rank0() ? per_step(&st, argv + optind, n, &mo, timestep, &sel, outp, to)
                              : 0;
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, to, &f)) != 0)
        goto out;
    /* Radiance output is written by whole rows: tiles as wide as the matrix
     * save a copy; LMX keeps its column tiles for random access */
    if (f != LUMX_FMT_LMX && !st.opts.tile_cols)
        st.opts.tile_cols = 1u << 24;
    double t0 = now();
    for (size_t i = 0; i < n && !cli_mpi_rank0(); i++)
        if (!strcmp(argv[optind + (int)i], "-") || argv[optind + (int)i][0] == '!')
            goto out; /* a pipe: rank 0 reads it and computes alone */
    lumx_source *prod;
    if ((ret = make_product(&st, argv + optind, n, &mo, timestep, &prod)) != 0)
        goto out;
    if ((ret = cli_sel_apply(&st, &sel, &prod)) != 0)
        goto out;
    lumx_header oh;
    cli_strip_resume(&st);
    if ((ret = cli_output_header(&st, lumx_source_header(prod), &oh)) != 0) {
        lumx_source_free(prod);
        goto out;
    }
    lumx_stream *os;
    /* on MPI ranks (or --resume): dealt out when it can be, else rank 0
     * computes it alone; pipes are read by rank 0 only */
    int piped = 0;
    for (size_t i = 0; i < n; i++)
        piped |= !strcmp(argv[optind + (int)i], "-") || argv[optind + (int)i][0] == '!';
    ret = -1;
    if (cli_mpi_wanted(resume) && !piped)
        ret = cli_mpi_product(&st, prod, outp, f, &oh, argv + optind, n, resume, verbose);
    if (ret == -1 && !cli_mpi_rank0())
        ret = 0;
    else if (ret == -1 && (ret = cli_open_output(&st, outp, f != LUMX_FMT_RAD_ASCII, &os)) == 0)
        ret = cli_finish_output(&st, os, lumx_write(prod, os, &oh, f, &st.opts));
    if (verbose && ret == 0 && cli_mpi_rank0()) {
        lumx_matmul_info mi;
        if (lumx_matmul_info_get(prod, &mi) == 0)
            fprintf(stderr,
                    "lumx %s: order %s: %.3g multiply-adds a component (left to right %.3g: "
                    "%.1fx more); %.3g issued in all; %llu zero columns, %llu zero rows, %llu "
                    "zero blocks skipped; %llu float64 calls; %.3f s\n",
                    cmd, mi.order, mi.macs_planned, mi.macs_left_to_right,
                    mi.macs_planned > 0 ? mi.macs_left_to_right / mi.macs_planned : 0,
                    mi.macs_done, (unsigned long long)mi.cols_skipped,
                    (unsigned long long)mi.rows_skipped, (unsigned long long)mi.blocks_skipped,
                    (unsigned long long)mi.calls_f64, now() - t0);
    }
    lumx_header_free(&oh);
    lumx_source_free(prod);
out:
    cli_sel_free(&sel);
    cli_done(&st);
    return ret;
}

int cmd_matmul(int argc, char **argv) { return run_product(argc, argv, "matmul", usage_matmul, 0); }

int cmd_timestep(int argc, char **argv)
{
    return run_product(argc, argv, "timestep", usage_timestep, 1);
}
