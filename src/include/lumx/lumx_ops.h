/* SPDX-License-Identifier: MIT */
/*
 * Operators over sources: comparison, statistics, chain products,
 * element-wise arithmetic, component transforms, reductions, slices,
 * concatenation, transposition, scheduled shades, annual metrics and
 * deterministic random matrices.
 *
 * Ownership: a constructor that returns a source (lumx_*_new) takes
 * ownership of its input sources, even when it fails: they are freed with
 * the result (or before it returns an error).  A function that computes a
 * value from sources (lumx_cmp, lumx_stats_compute, lumx_nonzero_cols,
 * lumx_metrics_compute) borrows them and leaves them read (lumx_nonzero_cols
 * may replace its input by a spilled copy, which it then owns in its place).
 */
#ifndef LUMX_OPS_H
#define LUMX_OPS_H

#include "lumx_source.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- comparison (the role of Radiance's radcompare) ----------------------- */

typedef struct lumx_cmp_opts {
    double rtol; /* per value: |a-b| <= atol + rtol * max(|a|,|b|) */
    double atol;
    double rms;  /* whole matrix: sqrt(sum (a-b)^2 / sum (a^2+b^2)/2) <= rms; <0 = off */
    int exact;   /* values must be bit-identical (as float64): -0 != +0, NaN == NaN only
                    with the same payload */
} lumx_cmp_opts;

typedef struct lumx_cmp_result {
    uint64_t nvalues;  /* values compared */
    uint64_t nbad;     /* values outside the per-value tolerance */
    double max_abs;    /* largest |a-b| */
    double max_rel;    /* largest |a-b| / max(|a|,|b|) over values not both zero */
    double worst_excess; /* largest |a-b| / (atol + rtol*max(|a|,|b|)) */
    uint64_t worst_row, worst_col;
    uint32_t worst_comp;
    double worst_a, worst_b;
    double rel_rms;    /* as defined for rms above */
    int dims_differ;   /* shapes differ: nothing else is meaningful */
    int pass;
} lumx_cmp_result;

/* Compare two sources value by value.  Returns 0 when the comparison ran
 * (whatever its outcome, see res->pass), <0 on a read error. */
LUMX_API
LUMX_NODISCARD int lumx_cmp(lumx_source *a, lumx_source *b, const lumx_cmp_opts *co,
                            const lumx_opts *o, lumx_cmp_result *res);

/* ---- statistics ------------------------------------------------------------- */

typedef struct lumx_stats {
    double min, max;  /* over finite values */
    double sum;       /* over finite values, accumulated in double */
    uint64_t n;       /* all values */
    uint64_t zeros, nans, pinfs, ninfs;
} lumx_stats;

/* Per-component statistics; `out` has hdr.ncomp entries. */
LUMX_API
LUMX_NODISCARD int lumx_stats_compute(lumx_source *s, const lumx_opts *o, lumx_stats *out);

/* ---- matrix chain products -------------------------------------------------- */

typedef enum lumx_precision {
    LUMX_PREC_AUTO = 0, /* float32 GEMM where no factor is negative, float64 otherwise;
                           sums across calls in float64 */
    LUMX_PREC_FLOAT,    /* float32 GEMM everywhere */
    LUMX_PREC_EXACT     /* float64 throughout */
} lumx_precision;

typedef struct lumx_matmul_opts {
    lumx_precision precision;
    int force; /* multiply even when the axis descriptors do not chain */
} lumx_matmul_opts;

typedef struct lumx_matmul_info {
    char order[256];           /* the association chosen, e.g. "(A.((B.C).D))" */
    double macs_planned;       /* multiply-adds per component of that order */
    double macs_left_to_right; /* ... and of plain left-to-right evaluation */
    double macs_done;          /* multiply-adds actually issued (all components) */
    uint64_t calls_f64;        /* GEMM calls done in float64 */
    uint64_t cols_skipped;     /* output columns known zero (night) */
    uint64_t rows_skipped;     /* streamed rows that were all zero */
    uint64_t blocks_skipped;   /* all-zero row blocks of accumulated operands */
} lumx_matmul_info;

/* A1 · A2 · ... · An (n >= 2) as a source.  Takes ownership of the n sources
 * (even on failure).  Checks shapes, components (n x n per channel, 1
 * broadcasts) and that the axis descriptors chain (unless mo->force). Only
 * the first operand may have an unknown row count (it is streamed). */
LUMX_API
LUMX_NODISCARD int lumx_matmul_new(lumx_source **out, lumx_source **ops, size_t n,
                                   const lumx_matmul_opts *mo, const lumx_opts *o);
/* C_ds . S_sun for a sun matrix (lumx sky --suns): at most one nonzero row
 * in each column of `sun`, so column c of the product is column r(c) of
 * `cds` times the sun's value, one float64 product rounded once (the bytes
 * matmul gives, without holding S_sun dense: a year of hourly suns is
 * ~4400 x 8760).  Memory: cds and the output, as float64 and float32.
 * Takes ownership of both (even on failure).  The axes must chain; a column
 * with two suns is an error (use matmul).  Units as timestep gives them:
 * sensor rows times radiance are irradiance. */
LUMX_API
LUMX_NODISCARD int lumx_sun_product_new(lumx_source **out, lumx_source *cds, lumx_source *sun,
                                        const lumx_opts *o);

/* The five-phase product I = V.T.D.S - V_d.T.D_d.S_d + C_ds.S_sun from
 * in[] = {V, T, D, S, V_d, D_d, S_d, C_ds, S_sun} (V_d, D_d: lumx_trace
 * direct; S_d: the sun alone at patch resolution, lumx sky -d; C_ds and
 * S_sun: lumx_trace_suns and lumx sky --suns), in one pass: each input read
 * once (T held in memory for both products), the products streamed as
 * lumx_matmul_new's (C_ds.S_sun as lumx_sun_product_new's when S_sun is a
 * sun matrix), summed in float64 with one rounding.  V, V_d and C_ds must
 * have the same rows, S, S_d and S_sun the same time steps.  Units as
 * timestep gives them.  Takes ownership of the nine sources (even on
 * failure). */
/* The units of a time-step product whose first factor has rows `rows` and
 * whose last factor (the sky) has units `sky`: coefficients of sensors
 * (pixels) times a sky of radiance are irradiance (radiance); 0 when the
 * product keeps the units it has. */
LUMX_API
lumx_units lumx_timestep_units(const lumx_header *rows, lumx_units sky);

LUMX_API
LUMX_NODISCARD int lumx_fivephase_new(lumx_source **out, lumx_source **in,
                                      const lumx_matmul_opts *mo, const lumx_opts *o);

/* What the product did (complete after the source has ended). */
LUMX_API
LUMX_NODISCARD int lumx_matmul_info_get(const lumx_source *s, lumx_matmul_info *info);

/* ---- element-wise arithmetic -------------------------------------------------
 * Class: chunk-local; memory: one row of tiles of every input.  Inputs must
 * have the same dimensions; for mul and div the second may have 1 component
 * (it applies to all).  Arithmetic in float64, one rounding to the output
 * type (float64 if any input is).  Borrowed inputs become owned: the result
 * takes ownership of them (even on failure). */
typedef enum lumx_arith {
    LUMX_ADD, /* in[0] + in[1] + ... */
    LUMX_SUB, /* in[0] - in[1] - ... */
    LUMX_MUL, /* in[0] * in[1] (element-wise) */
    LUMX_DIV, /* in[0] / in[1]; x/0 gives 0 and is counted */
    LUMX_SCALE /* in[0] * factor (one per component, or one for all) */
} lumx_arith;

LUMX_API
LUMX_NODISCARD int lumx_arith_new(lumx_source **out, lumx_arith op, lumx_source **in, size_t n,
                                  const double *factors, size_t nfactors, const lumx_opts *o);
/* Divisions by zero seen so far (LUMX_DIV). */
LUMX_API
uint64_t lumx_arith_zero_divides(const lumx_source *s);

/* ---- component transforms --------------------------------------------------------
 * out[k] = sum_j m[k * nin + j] * in[j] for each element.  Class: chunk-local
 * (same tile grid as the input).  Takes ownership of `in`. */
LUMX_API
LUMX_NODISCARD int lumx_comp_new(lumx_source **out, lumx_source *in, const double *m,
                                 uint32_t nout, lumx_comps comps, lumx_units units);
/* RGB -> Y weights (Radiance's exact CIE_rf, CIE_gf, CIE_bf) and efficacy. */
#define LUMX_CIE_RF 0.265105820
#define LUMX_CIE_GF 0.670105820
#define LUMX_CIE_BF 0.064788360
#define LUMX_WHTEFFICACY 179.0
/* The RGB -> XYZ matrix of Radiance's primaries (no white balance). */
LUMX_API
extern const double lumx_rgb2xyz[9];

/* ---- reductions --------------------------------------------------------------------
 * Over the rows (one value per column: 1 x ncols) or over the columns (one
 * value per row: nrows x 1).  Sums in float64.  Class: reduction; memory:
 * one row of tiles plus one float64 row.  Takes ownership of `in`. */
typedef enum lumx_reduce_op { LUMX_RED_SUM, LUMX_RED_MEAN, LUMX_RED_MAX, LUMX_RED_MIN } lumx_reduce_op;
typedef enum lumx_reduce_axis { LUMX_OVER_ROWS, LUMX_OVER_COLS } lumx_reduce_axis;
LUMX_API
LUMX_NODISCARD int lumx_reduce_new(lumx_source **out, lumx_source *in, lumx_reduce_op op,
                                   lumx_reduce_axis axis, const lumx_opts *o);

/* ---- slicing and concatenation ------------------------------------------------------
 * Keep the rows and columns listed (ascending, non-overlapping ranges; NULL =
 * all).  Reads only what it keeps when the input has random access; on a
 * product (matmul) the selection is pushed into its operands, so only the
 * kept rows and columns are computed.  Time and sensor axes follow the
 * selection.  Takes ownership of `in`. */
LUMX_API
LUMX_NODISCARD int lumx_slice_new(lumx_source **out, lumx_source *in, const lumx_range *rows,
                                  size_t nrows, const lumx_range *cols, size_t ncols,
                                  const lumx_opts *o);
/* The axis describing the entries of `a` kept by ranges r (NULL = all):
 * time axes record the selection, sensor axes keep their points, other
 * bases become plain indices. */
LUMX_API
LUMX_NODISCARD int lumx_axis_slice(lumx_axis *out, const lumx_axis *a, const lumx_range *r,
                                   size_t n);
/* Columns of a source that are non-zero somewhere, as ranges (*out malloc'd,
 * owned by the caller).  A source that knows them without computing (a
 * product knows its sky's night columns) says so; any other is read, and
 * one without random access is first spilled (lumx_spill): *in is then
 * replaced by the spilled copy, so that the data can still be read. */
LUMX_API
LUMX_NODISCARD int lumx_nonzero_cols(lumx_source **in, const lumx_opts *o, lumx_range **out,
                                     size_t *n);
/* Ranges of a time axis whose entries satisfy a predicate on (month, day,
 * decimal hour) of each step. */
typedef int (*lumx_time_pred)(void *ud, int month, int day, double hour);
LUMX_API
LUMX_NODISCARD int lumx_time_select(const lumx_axis *a, uint64_t n, lumx_time_pred pred, void *ud,
                                    lumx_range **out, size_t *nout);
/* Stack sources along rows (same columns) or along columns (same rows).
 * Takes ownership of all inputs. */
LUMX_API
LUMX_NODISCARD int lumx_concat_new(lumx_source **out, lumx_source **in, size_t n, int along_cols,
                                   const lumx_opts *o);

/* ---- transpose ----------------------------------------------------------------------
 * Class: global, blocked: output row blocks are column strips of the input,
 * read by random access (a non-seekable input is spilled to o->tmpdir
 * first).  Memory: one strip (bounded by --mem).  Takes ownership of `in`. */
LUMX_API
LUMX_NODISCARD int lumx_transpose_new(lumx_source **out, lumx_source *in, const lumx_opts *o);

/* ---- shades that change with time --------------------------------------------
 * Windows split into bands b, each with its V_b, D_b and T matrices for its
 * shade states; a schedule says, for each band and time step, which state
 * the band is in:  I[:, t] = sum_b V_b . T_{b, state(b,t)} . D_b . S[:, t].
 * Radiance's dctimestep takes one T for the whole year.  S is read once, tile
 * by tile (any source); each tile's columns are split by state, so a step
 * costs one product whatever the number of states.  With V no taller than
 * the Klems basis (sensors) V.T.D is formed per state; otherwise (image V)
 * each band keeps a Klems x time matrix and V_b multiplies it at the end.
 * Class: global; memory: V rows x N (or Klems x N a band) x 3 float64, one
 * tile of S per thread.
 * Takes ownership of every source (even on failure). */
typedef struct lumx_shade_band {
    lumx_source *v, *d;
    lumx_source **t; /* nstates T matrices */
    size_t nstates;
} lumx_shade_band;

/* sched: nbands x N state indices (row-major), N = the sky's columns. */
LUMX_API
LUMX_NODISCARD int lumx_shade_new(lumx_source **out, lumx_shade_band *bands, size_t nbands,
                                  const uint8_t *sched, lumx_source *sky,
                                  const lumx_matmul_opts *mo, const lumx_opts *o);

/* ---- annual daylight metrics (IES LM-83; DAYSIM; Nabil & Mardaljevic) ---------
 * Over an illuminance matrix (sensors x time steps, lux, one component; or
 * RGB irradiance, turned into lux with 179 lm/W and the exact weights).
 * Occupied steps: hour of day in [occ_h0, occ_h1) (local standard time, of
 * each step's time stamp) and, when given, occ[col] != 0.  Class: reduction;
 * memory: one row block plus per-column sums. */
typedef struct lumx_metrics_opts {
    double da;             /* DA / cDA threshold [300] */
    double udi_lo, udi_hi; /* UDI band [100, 3000] */
    double udi_split;      /* UDI-s below, UDI-a above [300] */
    double sda_frac;       /* sDA: fraction of occupied steps at DA [0.5] */
    double ase_lux, ase_hours; /* ASE [1000 lux, 250 h]; needs direct-sun values */
    int strict;            /* 1: compare with > instead of >= */
    double occ_h0, occ_h1; /* [8, 18) */
    const uint8_t *occ;    /* per column 0/1, or NULL */
    const double *weights; /* per sensor area weights, or NULL (equal) */
    int skip_absent;       /* time steps of the axis absent from the input (a
                              daylight-only sky, a slice): 0 = occupied ones
                              count as 0 lux (they are dark), 1 = left out */
    int64_t keep_row;      /* >= 0: keep this sensor's illuminance at every
                              step in out->kept (a heat map of one sensor);
                              LUMX_EARG when there is no such row [-1: none] */
} lumx_metrics_opts;

LUMX_API
void lumx_metrics_opts_init(lumx_metrics_opts *mo);

typedef struct lumx_metrics_row {
    double da, cda;                       /* fractions of occupied steps */
    double udi_below, udi_s, udi_a, udi_above;
    double ase_steps;                     /* occupied steps over ase_lux (direct) */
    double mean;                          /* mean occupied illuminance */
} lumx_metrics_row;

typedef struct lumx_metrics {
    uint64_t nsensors, occupied, nsteps;
    uint64_t absent;        /* occupied steps of the time axis absent from the input,
                               counted as 0 lux (included in `occupied`) */
    double step_hours;      /* hours a step stands for */
    lumx_metrics_row *row;  /* nsensors entries (malloc'd, lumx_metrics_free) */
    double sda;             /* weighted fraction of sensors with da >= sda_frac */
    double ase;             /* weighted fraction with ase hours > ase_hours; NaN without direct */
    double mean_da;
    double *grid_mean;      /* per time step, the weighted mean over the sensors (nsteps) */
    double *kept;           /* per time step, sensor mo->keep_row's lux (nsteps), or NULL */
} lumx_metrics;

/* Compute the metrics of `ill` (and of `direct`, direct-sun-only
 * illuminance of the same shape, for ASE; may be NULL).  Borrows both. */
LUMX_API
LUMX_NODISCARD int lumx_metrics_compute(lumx_source *ill, lumx_source *direct,
                                        const lumx_metrics_opts *mo, const lumx_opts *o,
                                        lumx_metrics *out);
LUMX_API
void lumx_metrics_free(lumx_metrics *m);

/* ---- deterministic random matrices (tests and benchmarks) ------------------- */

typedef struct lumx_random_opts {
    uint64_t seed;
    double lo, hi;   /* uniform in [lo, hi) */
    int night;       /* zero every column c with c mod 24 outside 6..17 (an hourly sky) */
    double zero_rows; /* fraction of rows that are all zero (chosen by hash) */
} lumx_random_opts;

/* A source whose element (r, c, k) depends only on the seed and (r, c, k), so
 * any grid, any order and any thread count give the same values.  Random
 * access is supported.  h gives dimensions, type, grid and axes (copied). */
LUMX_API
LUMX_NODISCARD int lumx_random_new(lumx_source **out, const lumx_header *h,
                                   const lumx_random_opts *ro);

#ifdef __cplusplus
}
#endif
#endif
