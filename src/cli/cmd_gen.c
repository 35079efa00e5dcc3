/* SPDX-License-Identifier: MIT */
/* lumx gen: deterministic random matrices for tests and benchmarks. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

typedef struct gen_args {
    uint64_t shape[3];
    lumx_random_opts ro;
    const char *to;
    cli_keys keys;
} gen_args;

/* RxC or RxCxK, K = 3 when not given. */
static int parse_shape(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    uint64_t *v = m;
    int n = cli_dims_parse(s, 2, 3, UINT64_MAX, v);
    if (n == 2)
        v[2] = 3;
    return n < 0 || v[2] > LUMX_MAX_NCOMP ? LUMX_EARG : 0;
}

/* LO:HI */
static int parse_range(const cli_opt *o, void *m, const char *s)
{
    (void)o;
    lumx_random_opts *ro = m;
    int n = 0;
    return sscanf(s, "%lf:%lf%n", &ro->lo, &ro->hi, &n) != 2 || s[n] ? LUMX_EARG : 0;
}

#define KEY(name, arg, line)                                                                  \
    {name, 0, CLI_CALL, CLI_AT(gen_args, keys), arg, line ? "as for convert" : NULL,           \
     .label = line, .parse = cli_keys_opt}

static const cli_opt gen_opts[] = {
    CLI_COL(21),
    {"shape", 0, CLI_CALL, CLI_AT(gen_args, shape), "RxC[xK]", "rows, columns, components [K = 3]",
     .parse = parse_shape, .expect = "RxC or RxCxK"},
    {"seed", 0, CLI_UINT, CLI_AT(gen_args, ro.seed), "N", "[1]", .expect = "an integer"},
    {"range", 0, CLI_CALL, CLI_AT(gen_args, ro), "LO:HI", "value range [0:1]",
     .parse = parse_range, .expect = "LO:HI"},
    {"night", 0, CLI_FLAG, CLI_AT(gen_args, ro.night), NULL,
     "zero every column c with c mod 24 outside 6..17"},
    {"zero-rows", 0, CLI_DOUBLE, CLI_AT(gen_args, ro.zero_rows), "F",
     "make a fraction F of the rows all zero [0]", .lo = 0, .hi = 1, .expect = "0..1"},
    {"to", 0, CLI_STR, CLI_AT(gen_args, to), "FMT",
     "lmx, ascii, float, double [from OUT's extension; - = lmx]"},
    KEY("rows", "AXIS", "--rows AXIS, --cols AXIS, --units U, --components C"),
    KEY("cols", "AXIS", NULL),
    KEY("units", "U", NULL),
    KEY("components", "C", NULL),
    {0}};

void usage_gen(FILE *f)
{
    fputs("Usage: lumx gen --shape RxC[xK] [options] OUT\n\n"
          "Write a matrix of uniform random values that depend only on the seed and\n"
          "the position, so the same options always give the same matrix.\n\n"
          "Options:\n",
          f);
    cli_help(f, gen_opts);
}

int cmd_gen(int argc, char **argv)
{
    cli_state st;
    gen_args a = {.ro = {.seed = 1, .lo = 0, .hi = 1}};
    int ret = cli_start(&st, "gen", gen_opts, &a, usage_gen, argc, argv);
    if (ret || st.done)
        goto out;
    uint64_t R = a.shape[0], C = a.shape[1], K = a.shape[2];
    const char *to = a.to;
    if (!R || st.nops != 1) {
        ret = cli_usage_error(&st, usage_gen, "expected --shape and OUT");
        goto out;
    }
    const char *outp = st.ops[0];
    lumx_format f = lumx_format_from_name(outp);
    if (to && lumx_format_parse(to, &f) < 0) {
        ret = cli_usage_error(&st, usage_gen, "%s", lumx_errmsg());
        goto out;
    }
    if (f == LUMX_FMT_AUTO)
        f = LUMX_FMT_LMX;
    lumx_header h;
    lumx_header_init(&h);
    h.nrows = R;
    h.ncols = C;
    h.ncomp = (uint32_t)K;
    h.dtype = st.opts.dtype ? st.opts.dtype : LUMX_F32;
    h.tile_rows = st.opts.tile_rows;
    h.tile_cols = st.opts.tile_cols;
    if (!h.tile_rows) {
        lumx_header_default_tiles(&h, 0);
        lumx_header_fit_tiles(&h, st.opts.mem);
    }
    else if (h.tile_cols > h.ncols)
        h.tile_cols = (uint32_t)h.ncols;
    int rc = cli_keys_apply(&a.keys, &h);
    lumx_source *src = NULL;
    if (rc == 0)
        rc = lumx_random_new(&src, &h, &a.ro);
    if (rc < 0) {
        /* a bad --rows/--cols/--units is the user's; running out of memory is not */
        ret = rc == LUMX_ENOMEM ? cli_fail(&st, rc)
                                : cli_usage_error(&st, NULL, "%s", lumx_errmsg());
        lumx_header_free(&h);
        goto out;
    }
    ret = cli_emit(&st, src, outp, f);
    lumx_header_free(&h);
out:
    cli_done(&st);
    return ret;
}
