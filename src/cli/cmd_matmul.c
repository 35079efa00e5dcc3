/* SPDX-License-Identifier: MIT */
/* lumx matmul and lumx timestep: chains of products in the cheapest order. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "lumx/lumx_image.h"

typedef struct product_args {
    cli_out out;
    lumx_matmul_opts mo;
    lumx_bsdf_band band; /* of BSDF XML operands */
    int verbose, resume;
    cli_sel sel;
} product_args;

static const cli_opt product_opts[] = {
    CLI_COL(14),
    CLI_USE(product_args, out, cli_out_ext_opts),
    {"exact", 0, CLI_SET, CLI_AT(product_args, mo.precision), NULL,
     "accumulate in float64 throughout", .ival = LUMX_PREC_EXACT},
    {"float", 0, CLI_SET, CLI_AT(product_args, mo.precision), NULL,
     "float32 GEMM everywhere (fastest, least accurate)\n"
     "[default: float32 GEMM for calls whose factors are both\n"
     "non-negative, in pieces of at most 256 terms summed in float64;\n"
     "float64 for calls with a negative factor]",
     .ival = LUMX_PREC_FLOAT},
    {"force-chain", 0, CLI_FLAG, CLI_AT(product_args, mo.force), NULL,
     "multiply even when the axis descriptors do not chain"},
    {"solar", 0, CLI_SET, CLI_AT(product_args, band), NULL,
     "a BSDF XML operand gives its solar band [visible]", .ival = LUMX_BSDF_SOLAR},
    {"verbose", 'v', CLI_FLAG, CLI_AT(product_args, verbose), NULL,
     "report the order, the work done and skipped, and the time", .label = "-v"},
    {"resume", 0, CLI_FLAG, CLI_AT(product_args, resume), NULL,
     "(MPI) reuse the parts an interrupted run left beside the output,\n"
     "compute only what is missing (see lumx-mpi(7))"},
    CLI_USE(product_args, sel, cli_sel_opts),
    {0}};

void usage_matmul(FILE *f)
{
    fputs("Usage: lumx matmul [options] A B [C ...]\n\n"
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
          "Options:\n",
          f);
    cli_help(f, product_opts);
}

void usage_timestep(FILE *f)
{
    fputs("Usage: lumx timestep [options] V T D S\n"
          "       lumx timestep [options] DC S\n"
          "       lumx timestep [options] V T D S V_d D_d S_d C_ds S_sun\n\n"
          "The three-phase product V.T.D.S (what Radiance's dctimestep does): V maps\n"
          "window bins to sensors or pixels, T is the window's BSDF (Klems x Klems),\n"
          "D maps sky patches to window bins, S is a sky vector or an annual sky\n"
          "matrix (patches x time steps); or the two-phase DC.S.  The bases must chain.\n"
          "T may be a WINDOW6 BSDF XML file: its T matrix is built as Radiance does\n"
          "(Transmission Front, or Transmission Back by reciprocity), in V's window\n"
          "frame.\n"
          "The result has V's rows and S's columns; with a sensor V its units are\n"
          "irradiance (lux after `lumx lux`), with an image V radiance.\n"
          "With -o NAME containing %d (e.g. step_%04d.mtx) one file per time step is\n"
          "written, named by the step's index in S (operands must then be files); with\n"
          "an image V and a name ending .hdr, .exr or .png, one picture per step\n"
          "(EXR: half, PIZ; PNG: a tone-mapped preview).\n"
          "With nine operands, the five-phase product in one pass,\n"
          "  V.T.D.S - V_d.T.D_d.S_d + C_ds.S_sun:\n"
          "the three-phase result less its direct sun (smeared over sky patches and\n"
          "Klems bins), plus the direct sun at sun resolution: V_d, D_d from lumx\n"
          "trace --direct, S_d = lumx sky -d, C_ds = lumx trace --suns, S_sun = lumx\n"
          "sky --suns (-m 6 or not).  Each input is read once.\n\n"
          "Options:\n",
          f);
    cli_help(f, product_opts);
}

/* The product of the named operands, with units as timestep defines them. */
static int make_product(cli_state *st, const product_args *a, char **names, size_t n,
                        int timestep, lumx_source **out)
{
    lumx_source *ops[64];
    lumx_opts io = cli_input_opts(st);
    int rc = lumx_open_operands(ops, (const char *const *)names, n, a->band,
                                LUMX_STREAM_ALLOW_CMD, &io);
    if (rc < 0)
        return cli_fail(st, rc);
    lumx_units units = lumx_timestep_units(lumx_source_header(ops[0]),
                                           lumx_source_header(ops[n - 1])->units);
    if (timestep && n == 9) {
        rc = lumx_fivephase_new(out, ops, &a->mo, &st->opts);
        return rc < 0 ? cli_fail(st, rc) : 0;
    }
    /* a sun matrix (one sun a column) times its coefficients: kept sparse */
    if (timestep && n == 2 && !a->mo.force &&
        lumx_source_header(ops[1])->rows.kind == LUMX_AXIS_SUN) {
        rc = lumx_sun_product_new(out, ops[0], ops[1], &st->opts);
        return rc < 0 ? cli_fail(st, rc) : 0;
    }
    rc = lumx_matmul_new(out, ops, n, &a->mo, &st->opts);
    if (rc < 0)
        return cli_fail(st, rc);
    if (timestep && units)
        rc = lumx_source_set_units(*out, units);
    if (rc < 0) {
        lumx_source_free(*out);
        *out = NULL;
        return cli_fail(st, rc);
    }
    return 0;
}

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
static int per_step(cli_state *st, const product_args *a, char **names, size_t n, int timestep)
{
    const char *pattern = a->out.path, *to = a->out.to;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(names[i], "-") || names[i][0] == '!')
            return cli_usage_error(st, NULL, "one file per time step reads the operands once per "
                                             "group of steps: %s must be a file",
                                   names[i]);
    lumx_source *p;
    int ret = make_product(st, a, names, n, timestep, &p);
    if (ret)
        return ret;
    lumx_range *rows = NULL, *cols = NULL;
    size_t nr = 0, nc = 0;
    if ((ret = cli_sel_resolve(st, &a->sel, &p, &rows, &nr, &cols, &nc)) != 0) {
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
    keep = cli_calloc(total + 1, sizeof *keep);
    if (!keep) {
        ret = cli_fail(st, LUMX_ENOMEM);
        goto done;
    }
    for (uint64_t q = 0, i = 0; i < (cols ? nc : 1); i++) {
        uint64_t c0 = cols ? cols[i].first : 0, cnt = cols ? cols[i].count : N;
        for (uint64_t k = 0; k < cnt; k++)
            keep[q++] = c0 + k;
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
    /* progress in steps written (the files' own writes are not watched) */
    cli_progress_outer(1);
    cli_progress(st, 0, total);
    for (uint64_t g0 = 0; g0 < total && !ret; g0 += G) {
        uint64_t gn = CLI_MIN(G, total - g0);
        lumx_range *gc = cli_calloc(gn + 1, sizeof *gc);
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
        ret = make_product(st, a, names, n, timestep, &q);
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
            if ((rc = lumx_pattern_format(pattern, step, name, sizeof name)) < 0) {
                ret = cli_fail(st, rc);
                break;
            }
            lumx_header ch;
            lumx_header_init(&ch);
            ch.nrows = sh->nrows;
            ch.ncols = 1;
            ch.ncomp = sh->ncomp;
            ch.units = sh->units;
            ch.comps = sh->comps;
            lumx_header_default_tiles(&ch, 0);
            lumx_header_fit_tiles(&ch, st->opts.mem);
            rc = lumx_axis_copy(&ch.rows, &sh->rows);
            lumx_range one = {k, 1};
            if (rc == 0)
                rc = lumx_axis_slice(&ch.cols, &sh->cols, &one, 1);
            char frame[64];
            snprintf(frame, sizeof frame, "FRAME=%llu", (unsigned long long)step);
            if (rc == 0)
                rc = lumx_meta_add(&ch.meta, LUMX_KEY_RADIANCE, frame);
            float *col = cli_calloc((size_t)sh->nrows * sh->ncomp + 1, 4);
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
            if (!ret)
                cli_progress(st, g0 + k + 1, total);
        }
        free(data);
        lumx_source_free(s);
    }
    cli_progress_outer(0);
    cli_progress_end(!ret);
done:
    free(keep);
    free(rows);
    free(cols);
    lumx_source_free(p);
    return ret;
}

static int run_product(int argc, char **argv, const char *cmd, void (*usage)(FILE *), int timestep)
{
    cli_state st;
    product_args a = {.out.path = "-"};
    int ret = cli_start(&st, cmd, product_opts, &a, usage, argc, argv);
    if (ret || st.done)
        goto out;
    const char *outp = a.out.path;
    char **ops = st.ops;
    size_t n = (size_t)st.nops;
    if (timestep ? n != 2 && n != 4 && n != 9 : n < 2 || n > 64) {
        ret = cli_usage_error(&st, usage, timestep ? "expected V T D S, DC S, or the five-phase "
                                                     "V T D S V_d D_d S_d C_ds S_sun"
                                                   : "expected 2 to 64 operands");
        goto out;
    }
    int stdin_used = 0;
    for (size_t i = 0; i < n; i++)
        if (!strcmp(ops[i], "-") && stdin_used++) {
            ret = cli_usage_error(&st, usage, "stdin (-) can be only one operand");
            goto out;
        }
    int pp = lumx_pattern_is(outp);
    if (pp && lumx_pattern_check(outp) < 0) {
        ret = cli_usage_error(&st, usage, "-o: %s", lumx_errmsg());
        goto out;
    }
    if (pp && !timestep) {
        ret = cli_usage_error(&st, usage, "one file per step (-o NAME%%d) is for timestep");
        goto out;
    }
    if (timestep && pp) {
        /* under MPI, one file per step is written by rank 0 alone */
        ret = cli_mpi_rank0() ? per_step(&st, &a, ops, n, timestep)
                              : 0;
        goto out;
    }
    lumx_format f;
    if ((ret = cli_output_format(&st, outp, a.out.to, &f)) != 0)
        goto out;
    /* Radiance output is written by whole rows: tiles as wide as the matrix
     * save a copy; LMX keeps its column tiles for random access */
    if (f != LUMX_FMT_LMX && !st.opts.tile_cols)
        st.opts.tile_cols = 1u << 24;
    double t0 = cli_now();
    for (size_t i = 0; i < n && !cli_mpi_rank0(); i++)
        if (!strcmp(ops[i], "-") || ops[i][0] == '!')
            goto out; /* a pipe: rank 0 reads it and computes alone */
    lumx_source *prod;
    if ((ret = make_product(&st, &a, ops, n, timestep, &prod)) != 0)
        goto out;
    if ((ret = cli_sel_apply(&st, &a.sel, &prod)) != 0)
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
        piped |= !strcmp(ops[i], "-") || ops[i][0] == '!';
    ret = -1;
    if (cli_mpi_wanted(a.resume) && !piped)
        ret = cli_mpi_product(&st, prod, outp, f, &oh, ops, n, a.resume, a.verbose);
    if (ret == -1 && !cli_mpi_rank0())
        ret = 0;
    else if (ret == -1 && (ret = cli_open_output(&st, outp, lumx_format_is_binary(f), &os)) == 0)
        ret = cli_finish_output(&st, os, cli_write_watched(&st, prod, os, &oh, f));
    if (a.verbose && ret == 0 && cli_mpi_rank0()) {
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
                    (unsigned long long)mi.calls_f64, cli_now() - t0);
    }
    lumx_header_free(&oh);
    lumx_source_free(prod);
out:
    cli_sel_free(&a.sel);
    cli_done(&st);
    return ret;
}

int cmd_matmul(int argc, char **argv) { return run_product(argc, argv, "matmul", usage_matmul, 0); }

int cmd_timestep(int argc, char **argv)
{
    return run_product(argc, argv, "timestep", usage_timestep, 1);
}
