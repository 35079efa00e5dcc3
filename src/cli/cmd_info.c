/* SPDX-License-Identifier: MIT */
/* lumx info: describe a matrix. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct info_args {
    int stats, check;
} info_args;

static const cli_opt info_opts[] = {
    CLI_COL(13),
    {"stats", 0, CLI_FLAG, CLI_AT(info_args, stats), NULL,
     "also min/max/mean and counts of zeros, NaN and Inf per component"},
    {"check", 0, CLI_FLAG, CLI_AT(info_args, check), NULL,
     "read and verify every tile (every value): one line per file, \"ok\" or\n"
     "what is damaged and where; exit 1 if any file is"},
    {0}};

void usage_info(FILE *f)
{
    fputs("Usage: lumx info [options] FILE...\n\n"
          "Print dimensions, element type, axes, units, components, history, the\n"
          "Radiance header lines kept, and for LMX the tile grid and compression.\n"
          "What it reads it verifies: an LMX file's header, index and end record\n"
          "(its tiles only with --check or --stats, or on a pipe).\n\n"
          "Options:\n",
          f);
    cli_help(f, info_opts);
}

static void human(char *buf, size_t n, double bytes)
{
    const char *u[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    int k = 0;
    while (bytes >= 1024 && k < 4) {
        bytes /= 1024;
        k++;
    }
    snprintf(buf, n, k ? "%.2f %s" : "%.0f %s", bytes, u[k]);
}

/* A Radiance matrix records no axes: say what its count makes unambiguous,
 * and that it is inferred (145: Klems full, as rmtxop and dctimestep take
 * it; 144 mf^2 + 2: a Reinhart sky of that MF with its ground patch, as
 * gendaymtx writes it; gendaymtx's LATLONG= and 8760 columns: an hourly
 * year).  A header that records an axis (lumx.rows=) is shown as it is. */
static const char *infer_axis(const lumx_header *h, const lumx_axis *a, uint64_t n, int cols,
                              char *buf, size_t size)
{
    if (a->kind != LUMX_AXIS_INDEX || n == LUMX_UNKNOWN)
        return lumx_axis_describe(a, buf, size);
    lumx_axis t = {0};
    if (n == LUMX_KLEMS_FULL) {
        t.kind = LUMX_AXIS_KLEMS;
        t.klems = LUMX_KLEMS_FULL;
        t.nbins = n;
    }
    for (int mf = 1; mf <= 30 && !t.kind; mf++)
        if (n == (uint64_t)144 * mf * mf + 2) {
            t.kind = LUMX_AXIS_SKY;
            t.mf = mf;
            t.ground = LUMX_GROUND_FIRST;
        }
    if (t.kind) {
        char d[256];
        snprintf(buf, size, "%s, inferred from the count (the file records no axis)",
                 lumx_axis_describe(&t, d, sizeof d));
        return buf;
    }
    int latlong = 0;
    for (size_t i = 0; i < h->meta.n; i++)
        latlong |= !strcmp(h->meta.v[i].key, LUMX_KEY_RADIANCE) &&
                   !strncmp(h->meta.v[i].val, "LATLONG=", 8);
    if (cols && n == 8760 && latlong) {
        snprintf(buf, size, "time 8760 hourly steps of a year, inferred from LATLONG= and the "
                            "count (gendaymtx's; the file records no axis)");
        return buf;
    }
    return lumx_axis_describe(a, buf, size);
}

static int info_one(cli_state *st, const char *path, int stats)
{
    lumx_source *s;
    int ret = cli_open_input(st, path, &s);
    if (ret)
        return ret;
    const lumx_header *h = lumx_source_header(s);
    lumx_format f = lumx_source_format(s);
    char d[512];
    int rc = 0;
    lumx_stats *sv = NULL;
    lumx_lmx_info li;
    int have_li = 0;
    if (stats) {
        sv = cli_calloc(h->ncomp, sizeof *sv);
        rc = sv ? lumx_stats_compute(s, &st->opts, sv) : LUMX_ENOMEM;
    } else if (!lumx_source_can_read(s) && (f == LUMX_FMT_LMX || path[0] != '!')) {
        /* a pipe: read it through (an LMX stream's tile statistics and
         * final row count are at its end; and a writer upstream must not
         * see the pipe close under it).  A Radiance !command is not waited
         * for: the header says what info prints, and lumx ends the command
         * it started (it may never end by itself) */
        const lumx_chunk *c;
        while ((rc = lumx_source_next(s, &c)) > 0)
            ;
    }
    if (rc == 0 && f == LUMX_FMT_LMX && (rc = lumx_lmx_info_get(s, &li)) == 0)
        have_li = 1;
    if (rc < 0) {
        free(sv);
        lumx_source_free(s);
        return cli_fail(st, rc);
    }
    printf("file:        %s\n", path);
    if (f == LUMX_FMT_LMX)
        printf("format:      LMX %u.%u\n", li.version_major, li.version_minor);
    else if (f == LUMX_FMT_NPY)
        printf("format:      NumPy .npy\n");
    else if (f == LUMX_FMT_AUTO && lumx_meta_get(&h->meta, "meta.bsdf"))
        printf("format:      BSDF XML (as its Klems matrix)\n");
    else
        printf("format:      Radiance %s\n", lumx_format_name(f));
    if (h->nrows == LUMX_UNKNOWN)
        printf("dimensions:  ? x %llu x %u (rows unknown until read)\n",
               (unsigned long long)h->ncols, h->ncomp);
    else
        printf("dimensions:  %llu x %llu x %u (rows x columns x components)\n",
               (unsigned long long)h->nrows, (unsigned long long)h->ncols, h->ncomp);
    printf("element:     %s\n", lumx_dtype_name(h->dtype));
    int radiance = f != LUMX_FMT_LMX && f != LUMX_FMT_NPY;
    printf("rows:        %s\n", radiance ? infer_axis(h, &h->rows, h->nrows, 0, d, sizeof d)
                                          : lumx_axis_describe(&h->rows, d, sizeof d));
    printf("columns:     %s\n", radiance ? infer_axis(h, &h->cols, h->ncols, 1, d, sizeof d)
                                          : lumx_axis_describe(&h->cols, d, sizeof d));
    printf("units:       %s\n", lumx_units_name(h->units));
    printf("components:  %s\n", lumx_comps_name(h->comps));
    if (have_li) {
        char a[32], b[32], c[32];
        human(a, sizeof a, (double)li.raw_bytes);
        human(b, sizeof b, (double)li.stored_bytes);
        human(c, sizeof c, (double)li.file_bytes);
        printf("tiles:       %u x %u grid, %llu tiles (%llu zero, %llu raw, %llu zstd)%s\n",
               h->tile_rows, h->tile_cols, (unsigned long long)li.ntiles,
               (unsigned long long)li.tiles_zero, (unsigned long long)li.tiles_raw,
               (unsigned long long)li.tiles_zstd, li.indexed ? ", indexed" : "");
        printf("size:        %s of data in %s (file %s), compression %.2fx\n", a, b, c,
               li.file_bytes ? (double)li.raw_bytes / (double)li.file_bytes : 0.0);
    }
    int nh = 0, nr = 0;
    for (size_t i = 0; i < h->meta.n; i++) {
        const lumx_kv *kv = &h->meta.v[i];
        if (!strcmp(kv->key, LUMX_KEY_RADIANCE)) {
            if (!nr++)
                printf("radiance header:\n");
            printf("  %s\n", kv->val);
        }
    }
    for (size_t i = 0; i < h->meta.n; i++) {
        const lumx_kv *kv = &h->meta.v[i];
        if (!strcmp(kv->key, LUMX_KEY_HISTORY)) {
            if (!nh++)
                printf("history:\n");
            printf("  %s\n", kv->val);
        }
    }
    for (size_t i = 0; i < h->meta.n; i++) {
        const lumx_kv *kv = &h->meta.v[i];
        if (strcmp(kv->key, LUMX_KEY_RADIANCE) && strcmp(kv->key, LUMX_KEY_HISTORY))
            printf("%-12s %s\n", kv->key, kv->val);
    }
    if (sv) {
        printf("statistics:  comp %14s %14s %14s %12s %6s %6s\n", "min", "max", "mean", "zeros",
               "NaN", "Inf");
        for (uint32_t k = 0; k < h->ncomp; k++) {
            uint64_t fin = sv[k].n - sv[k].nans - sv[k].pinfs - sv[k].ninfs;
            printf("             %4u %14.7g %14.7g %14.7g %12llu %6llu %6llu\n", k,
                   fin ? sv[k].min : NAN, fin ? sv[k].max : NAN, fin ? sv[k].sum / (double)fin : NAN,
                   (unsigned long long)sv[k].zeros, (unsigned long long)sv[k].nans,
                   (unsigned long long)(sv[k].pinfs + sv[k].ninfs));
        }
    }
    free(sv);
    lumx_source_free(s);
    return 0;
}

/* --check: read everything, as samtools quickcheck (but every tile, not only
 * the ends); a damaged file is named with the position the reader reports. */
static int check_one(cli_state *st, const char *path)
{
    lumx_source *s;
    int ret = cli_open_input(st, path, &s);
    if (ret)
        return ret;
    const lumx_chunk *c;
    int rc;
    while ((rc = lumx_source_next(s, &c)) > 0)
        ;
    const lumx_header *h = lumx_source_header(s);
    lumx_lmx_info li;
    if (rc == 0 && lumx_source_format(s) == LUMX_FMT_LMX && lumx_lmx_info_get(s, &li) == 0)
        printf("%s: ok, %llu tiles verified (%llu x %llu x %u)\n", path,
               (unsigned long long)li.ntiles, (unsigned long long)h->nrows,
               (unsigned long long)h->ncols, h->ncomp);
    else if (rc == 0)
        printf("%s: ok, %llu x %llu x %u values read\n", path, (unsigned long long)h->nrows,
               (unsigned long long)h->ncols, h->ncomp);
    lumx_source_free(s);
    return rc < 0 ? cli_fail(st, rc) : 0;
}

int cmd_info(int argc, char **argv)
{
    cli_state st;
    info_args a = {0};
    int ret = cli_start(&st, "info", info_opts, &a, usage_info, argc, argv);
    if (ret || st.done)
        goto out;
    if (st.nops < 1) {
        ret = cli_usage_error(&st, usage_info, "expected a file");
        goto out;
    }
    if (a.check && a.stats) {
        ret = cli_usage_error(&st, usage_info, "--check and --stats are separate runs");
        goto out;
    }
    for (int i = 0; i < st.nops; i++) {
        if (i > 0 && !a.check)
            printf("\n");
        int r = a.check ? check_one(&st, st.ops[i]) : info_one(&st, st.ops[i], a.stats);
        if (r)
            ret = r;
    }
out:
    cli_done(&st);
    return ret;
}
