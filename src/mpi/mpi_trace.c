/* SPDX-License-Identifier: MIT */
/*
 * Distributed tracing: the rows of the matrices dealt to ranks.
 *
 * Units are runs of CH consecutive rows, CH = ceil(rows / 1024) (at most
 * 64 MiB of accumulators a unit), independent of the number of ranks so that
 * a job can be resumed on another number.  Units are dealt in contiguous
 * runs of about equal row counts.  Each rank traces its rows (each row has
 * its own random streams: the accumulators are those of one process); when a
 * unit's rows are all final (fixed-sample runs) its accumulators are appended
 * to the rank's part file.  After the last round every unit is broadcast by
 * its owner, or read from an earlier attempt's part by every rank, and copied
 * into place, in unit order: copies only, so the matrices and their error
 * estimates are the bytes of one process.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mpi_internal.h"

struct lumx_mpi_trace {
    mwork w;
    int have_work;
    lumx_mpi_opts mo;
    char *path, *sig;
    uint64_t nrows, CH, U;
    size_t n; /* doubles a row */
    int single, save;
    int *owner;    /* per unit; -1 = resumed */
    uint8_t *done; /* per unit: resumed */
    mscan sc;      /* every rank's view of the earlier parts */
    size_t *scan_of; /* unit -> index into sc.loc, or SIZE_MAX */
    pthread_mutex_t mu;
    double **ubuf;
    uint64_t *ucount;
    uint64_t hook_count;
    int failed;
    lumx_mpi_stats st;
};

static uint64_t unit_rows(const lumx_mpi_trace *t, uint64_t u)
{
    return LUMX_MIN(t->CH, t->nrows - u * t->CH);
}

static int t_begin(void *ud, uint64_t nrows, size_t n, int single_round)
{
    lumx_mpi_trace *t = ud;
    const int P = lumx_mpi_size(), me = lumx_mpi_rank();
    t->nrows = nrows;
    t->n = n;
    t->single = single_round;
    t->save = single_round;
    uint64_t cap = (UINT64_C(64) << 20) / (n * 8);
    t->CH = LUMX_MAX(1, LUMX_MIN((nrows + 1023) / 1024, cap ? cap : 1));
    t->U = (nrows + t->CH - 1) / t->CH;
    t->owner = lumx_malloc_array(t->U + 1, sizeof *t->owner);
    t->done = lumx_calloc(t->U + 1, 1);
    t->scan_of = lumx_malloc_array(t->U + 1, sizeof *t->scan_of);
    t->ubuf = lumx_calloc(t->U + 1, sizeof *t->ubuf);
    t->ucount = lumx_calloc(t->U + 1, sizeof *t->ucount);
    uint64_t *cost = lumx_malloc_array(t->U + 1, sizeof *cost);
    int rc = t->owner && t->done && t->scan_of && t->ubuf && t->ucount && cost ? 0 : LUMX_ENOMEM;
    /* the job: the command (less how it runs), the inputs, the shape */
    if (rc == 0) {
        lumx_sbuf b;
        lumx_sbuf_init(&b);
        lumx_sbuf_printf(&b, "trace %llu rows x %zu, ch %llu, %s\n", (unsigned long long)nrows, n,
                         (unsigned long long)t->CH, t->sig ? t->sig : "");
        char *s = lumx_sbuf_take(&b, NULL);
        rc = s ? mwork_open(&t->w, t->path, s, &t->mo, 0) : LUMX_ENOMEM;
        free(s);
        rc = lumx_mpi_agree(rc);
        if (rc == 0)
            t->have_work = 1;
        snprintf(t->st.workdir, sizeof t->st.workdir, "%s", t->w.dir);
    }
    for (uint64_t u = 0; rc == 0 && u < t->U; u++)
        t->scan_of[u] = SIZE_MAX;
    /* every rank reads the earlier parts (small: accumulators of rows) */
    if (rc == 0 && t->mo.resume && t->single) {
        rc = mwork_scan(&t->w, &t->sc);
        for (size_t i = 0; rc == 0 && i < t->sc.nloc; i++) {
            const mloc *l = &t->sc.loc[i];
            if (l->unit < t->U && l->len == unit_rows(t, l->unit) * n * 8) {
                t->done[l->unit] = 1;
                t->scan_of[l->unit] = i;
            }
        }
    }
    rc = lumx_mpi_agree(rc);
    /* all ranks must see the same finished units */
    if (rc == 0)
        rc = lmpi_bcast(t->done, (size_t)t->U, 0);
    for (uint64_t u = 0; rc == 0 && u < t->U; u++) {
        cost[u] = unit_rows(t, u);
        if (t->done[u] && t->scan_of[u] == SIZE_MAX)
            rc = lumx_fail(LUMX_EIO, "%s: rank %d cannot read a part rank 0 found", t->w.dir, me);
        t->st.units_resumed += t->done[u];
    }
    rc = lumx_mpi_agree(rc);
    if (rc == 0) {
        mpart_deal(cost, t->done, t->U, 1, P, t->owner);
        double tot = 0, my = 0;
        for (uint64_t u = 0; u < t->U; u++) {
            if (t->done[u])
                continue;
            tot += (double)cost[u];
            if (t->owner[u] == me) {
                my += (double)cost[u];
                t->st.units_mine++;
            }
        }
        t->st.cost_share = tot > 0 ? my / tot : 0;
        t->st.units = t->U;
        t->st.ranks = P;
    }
    free(cost);
    if (rc < 0)
        t->failed = 1;
    return rc;
}

static int t_mine(void *ud, uint64_t row)
{
    const lumx_mpi_trace *t = ud;
    uint64_t u = row / t->CH;
    return u < t->U && t->owner[u] == lumx_mpi_rank();
}

static int t_row_done(void *ud, uint64_t row, const double *rec, size_t n)
{
    lumx_mpi_trace *t = ud;
    if (!t->save)
        return 0;
    uint64_t u = row / t->CH, nr = unit_rows(t, u);
    int rc = 0;
    double *full = NULL;
    pthread_mutex_lock(&t->mu);
    if (!t->ubuf[u] && !(t->ubuf[u] = lumx_malloc_array((size_t)(nr * n), sizeof(double))))
        rc = LUMX_ENOMEM;
    if (rc == 0) {
        memcpy(t->ubuf[u] + (row - u * t->CH) * n, rec, n * sizeof *rec);
        if (++t->ucount[u] == nr) {
            full = t->ubuf[u];
            t->ubuf[u] = NULL;
        }
    }
    pthread_mutex_unlock(&t->mu);
    if (full) {
        rc = mwork_put(&t->w, u, 0, full, (size_t)(nr * n * 8), NULL);
        free(full);
        pthread_mutex_lock(&t->mu);
        t->st.part_bytes += MPART_HDR + nr * n * 8;
        if (rc == 0)
            mhook_unit_done(&t->mo, &t->hook_count);
        pthread_mutex_unlock(&t->mu);
    }
    return rc;
}

static int t_exchange(void *ud, uint64_t nrows, size_t n,
                      int (*get)(void *c, uint64_t row, double *rec),
                      int (*put)(void *c, uint64_t row, const double *rec), void *c)
{
    lumx_mpi_trace *t = ud;
    const int me = lumx_mpi_rank();
    if (nrows != t->nrows || n != t->n)
        return lumx_fail(LUMX_EARG, "trace: %llu x %zu rows, planned %llu x %zu",
                         (unsigned long long)nrows, n, (unsigned long long)t->nrows, t->n);
    int rc = mwork_close(&t->w);
    rc = lumx_mpi_agree(rc);
    double *buf = lumx_malloc_array((size_t)(t->CH * n) + 1, sizeof *buf);
    if (rc == 0 && !buf)
        rc = LUMX_ENOMEM;
    rc = lumx_mpi_agree(rc);
    for (uint64_t u = 0; rc == 0 && u < t->U; u++) {
        uint64_t nr = unit_rows(t, u), r0 = u * t->CH;
        if (t->done[u]) {
            const mloc *l = &t->sc.loc[t->scan_of[u]];
            rc = mwork_read(t->sc.files[l->file], l, buf);
            for (uint64_t r = 0; rc == 0 && r < nr; r++)
                rc = put(c, r0 + r, buf + r * n);
            continue;
        }
        int own = t->owner[u];
        if (own == me)
            for (uint64_t r = 0; rc == 0 && r < nr; r++)
                rc = get(c, r0 + r, buf + r * n);
        /* a rank that failed here still takes part, with garbage it discards */
        int brc = lmpi_bcast(buf, (size_t)(nr * n * 8), own);
        if (rc == 0)
            rc = brc;
        if (own != me)
            for (uint64_t r = 0; rc == 0 && r < nr; r++)
                rc = put(c, r0 + r, buf + r * n);
    }
    free(buf);
    rc = lumx_mpi_agree(rc);
    if (rc < 0)
        t->failed = 1;
    return rc;
}

static double t_max(void *ud, double v)
{
    (void)ud;
    return lmpi_max(v);
}

static uint64_t t_sum(void *ud, uint64_t v)
{
    (void)ud;
    return lmpi_sum_u64(v);
}

int lumx_mpi_trace_begin(lumx_mpi_trace **out, const char *path, const lumx_mpi_opts *mo,
                         const lumx_trace_opts *to, lumx_trace_dist *dist)
{
    (void)to;
    *out = NULL;
    lumx_mpi_trace *t = lumx_calloc(1, sizeof *t);
    if (!t)
        return LUMX_ENOMEM;
    t->w.fd = -1;
    if (mo)
        t->mo = *mo;
    t->mo.signature = NULL; /* kept in t->sig */
    t->path = lumx_strdup(path);
    t->sig = mo && mo->signature ? lumx_strdup(mo->signature) : lumx_strdup("");
    if (t->sig)
        mjob_filter_cmdline(t->sig);
    pthread_mutex_init(&t->mu, NULL);
    if (!t->path || !t->sig) {
        lumx_mpi_trace_end(t, 0, NULL);
        return LUMX_ENOMEM;
    }
    *dist = (lumx_trace_dist){.ud = t, .begin = t_begin, .mine = t_mine,
                              .row_done = t_row_done, .exchange = t_exchange, .max = t_max,
                              .sum = t_sum};
    *out = t;
    return 0;
}

void lumx_mpi_trace_end(lumx_mpi_trace *t, int ok, lumx_mpi_stats *st)
{
    if (!t)
        return;
    (void)mwork_close(&t->w);
    if (t->have_work) {
        int rc = lumx_mpi_agree(ok ? 0 : LUMX_EIO);
        if (rc == 0 && lumx_mpi_rank() == 0)
            mwork_remove(&t->w);
        lumx_mpi_barrier();
    }
    if (st) {
        *st = t->st;
        if (!t->have_work)
            st->workdir[0] = 0;
    }
    for (uint64_t u = 0; t->ubuf && u < t->U; u++)
        free(t->ubuf[u]);
    free(t->ubuf);
    free(t->ucount);
    free(t->owner);
    free(t->done);
    free(t->scan_of);
    mscan_free(&t->sc);
    pthread_mutex_destroy(&t->mu);
    free(t->path);
    free(t->sig);
    free(t);
}
