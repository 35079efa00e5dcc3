/* SPDX-License-Identifier: MIT */
/*
 * MPI glue: start-up, agreement on errors, the work directory with its
 * checksummed part files, and the partition of work units over ranks.
 *
 * Only the thread that called lumx_mpi_init calls MPI (MPI_THREAD_FUNNELED);
 * worker threads only append to this rank's part file, under a mutex.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mpi_internal.h"

static int g_inited, g_rank, g_size = 1;

int lumx_mpi_detect(void)
{
    const char *v[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"};
    for (size_t i = 0; i < sizeof v / sizeof *v; i++) {
        const char *e = getenv(v[i]);
        if (e && *e)
            return 1;
    }
    return 0;
}

int lumx_mpi_init(int *argc, char ***argv)
{
    if (g_inited || !lumx_mpi_detect())
        return 0;
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        return lumx_fail(LUMX_EIO, "MPI_Init_thread failed");
    g_inited = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
    /* errors come back as codes, so that they can be reported with context */
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    return 0;
}

void lumx_mpi_finalize(void)
{
    int fin = 0;
    if (g_inited && MPI_Finalized(&fin) == MPI_SUCCESS && !fin)
        MPI_Finalize();
    g_inited = 0;
}

int lumx_mpi_active(void) { return g_inited && g_size > 1; }
int lumx_mpi_rank(void) { return g_inited ? g_rank : 0; }
int lumx_mpi_size(void) { return g_inited ? g_size : 1; }

const char *lumx_mpi_library_version(void)
{
    /* one of the calls MPI allows before MPI_Init: --version starts no job */
    static char v[MPI_MAX_LIBRARY_VERSION_STRING];
    int n = 0;
    if (MPI_Get_library_version(v, &n) != MPI_SUCCESS)
        snprintf(v, sizeof v, "MPI %d.%d", MPI_VERSION, MPI_SUBVERSION);
    v[strcspn(v, ",\n")] = 0; /* Open MPI: "Open MPI v4.1.4, package: ..., ident: ..." */
    return v;
}

void lumx_mpi_abort(int code)
{
    if (g_inited)
        MPI_Abort(MPI_COMM_WORLD, code);
    exit(code);
}

void lumx_mpi_barrier(void)
{
    if (g_inited)
        MPI_Barrier(MPI_COMM_WORLD);
}

int lumx_mpi_agree(int rc)
{
    if (!g_inited || g_size == 1)
        return rc;
    /* the lowest code wins, then the lowest rank with it names itself */
    int in[2] = {rc < 0 ? rc : 0, g_rank}, out[2] = {0, 0};
    int pair[2] = {in[0], in[1]};
    if (MPI_Allreduce(pair, out, 1, MPI_2INT, MPI_MINLOC, MPI_COMM_WORLD) != MPI_SUCCESS)
        return lumx_fail(LUMX_EIO, "MPI_Allreduce failed");
    if (out[0] >= 0)
        return rc < 0 ? rc : 0;
    if (rc < 0)
        return rc;
    return lumx_fail(out[0], "rank %d failed", out[1]);
}

/* ---- communication ---------------------------------------------------------------- */

int lmpi_bcast(void *buf, size_t n, int root)
{
    if (!g_inited || g_size == 1)
        return 0;
    uint8_t *p = buf;
    while (n) {
        int c = n > (1u << 30) ? 1 << 30 : (int)n;
        if (MPI_Bcast(p, c, MPI_BYTE, root, MPI_COMM_WORLD) != MPI_SUCCESS)
            return lumx_fail(LUMX_EIO, "MPI_Bcast failed");
        p += c;
        n -= (size_t)c;
    }
    return 0;
}

int lmpi_allgather_u64(const uint64_t *mine, size_t n, uint64_t *all)
{
    if (!g_inited || g_size == 1) {
        memcpy(all, mine, n * sizeof *all);
        return 0;
    }
    if (MPI_Allgather(mine, (int)n, MPI_UINT64_T, all, (int)n, MPI_UINT64_T, MPI_COMM_WORLD) !=
        MPI_SUCCESS)
        return lumx_fail(LUMX_EIO, "MPI_Allgather failed");
    return 0;
}

int lmpi_gatherv_u64(const uint64_t *mine, size_t n, int root, uint64_t **all, size_t *nall)
{
    *all = NULL;
    *nall = 0;
    int P = lumx_mpi_size(), me = lumx_mpi_rank();
    uint64_t cnt = n, *cnts = lumx_calloc((size_t)P, sizeof *cnts);
    if (!cnts)
        return LUMX_ENOMEM;
    int rc = lmpi_allgather_u64(&cnt, 1, cnts);
    int *rc_i = lumx_calloc((size_t)P, sizeof(int)), *dsp = lumx_calloc((size_t)P, sizeof(int));
    if (rc == 0 && (!rc_i || !dsp))
        rc = LUMX_ENOMEM;
    uint64_t tot = 0;
    for (int r = 0; rc == 0 && r < P; r++) {
        if (cnts[r] > INT32_MAX || tot > INT32_MAX)
            rc = lumx_fail(LUMX_ELIMIT, "too many entries to gather");
        rc_i[r] = (int)cnts[r];
        dsp[r] = (int)tot;
        tot += cnts[r];
    }
    if (rc == 0 && me == root) {
        *all = lumx_malloc_array(tot + 1, sizeof **all);
        if (!*all)
            rc = LUMX_ENOMEM;
        *nall = tot;
    }
    if (rc == 0 && g_inited && g_size > 1) {
        if (MPI_Gatherv(mine, (int)n, MPI_UINT64_T, *all, rc_i, dsp, MPI_UINT64_T, root,
                        MPI_COMM_WORLD) != MPI_SUCCESS)
            rc = lumx_fail(LUMX_EIO, "MPI_Gatherv failed");
    } else if (rc == 0) {
        memcpy(*all, mine, n * sizeof *mine);
    }
    free(cnts);
    free(rc_i);
    free(dsp);
    if (rc < 0) {
        free(*all);
        *all = NULL;
    }
    return rc;
}

double lmpi_max(double v)
{
    double out = v;
    if (g_inited && g_size > 1)
        MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    return out;
}

uint64_t lmpi_sum_u64(uint64_t v)
{
    uint64_t out = v;
    if (g_inited && g_size > 1)
        MPI_Allreduce(&v, &out, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    return out;
}

/* ---- the work directory ------------------------------------------------------------- */

static uint64_t input_signature(const lumx_mpi_opts *mo, const char *sig_text)
{
    lumx_xxh64_state st;
    lumx_xxh64_init(&st, 0);
    lumx_xxh64_update(&st, "lumx-work 1\n", 12);
    if (sig_text)
        lumx_xxh64_update(&st, sig_text, strlen(sig_text));
    if (mo && mo->signature)
        lumx_xxh64_update(&st, mo->signature, strlen(mo->signature));
    for (size_t i = 0; mo && i < mo->ninputs; i++) {
        struct stat sb;
        char line[4200];
        int n;
        if (stat(mo->inputs[i], &sb) == 0)
            n = snprintf(line, sizeof line, "%s %lld %lld.%09ld\n", mo->inputs[i],
                         (long long)sb.st_size, (long long)sb.st_mtim.tv_sec,
                         (long)sb.st_mtim.tv_nsec);
        else
            n = snprintf(line, sizeof line, "%s ?\n", mo->inputs[i]);
        lumx_xxh64_update(&st, line, (size_t)LUMX_MIN((size_t)n, sizeof line - 1));
    }
    return lumx_xxh64_final(&st);
}

static int remove_parts(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    char p[8400];
    while ((e = readdir(d)) != NULL) {
        if (!strncmp(e->d_name, "part-", 5) || !strcmp(e->d_name, "job")) {
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            unlink(p);
        }
    }
    closedir(d);
    return 0;
}

/* Rank 0: prepare the directory; returns the attempt number or <0. */
static int work_prepare(mwork *w, int resume)
{
    if (mkdir(w->dir, 0777) < 0 && errno != EEXIST) {
        int e = errno;
        return lumx_fail(lumx_errno_code(e), "%s: cannot create the work directory: %s", w->dir,
                         strerror(e));
    }
    char want[64];
    snprintf(want, sizeof want, "lumx-work 1 %016llx\n", (unsigned long long)w->signature);
    uint32_t attempt = 1;
    FILE *f = fopen(w->job, "r");
    if (f) {
        char have[64] = "";
        if (!fgets(have, sizeof have, f))
            have[0] = 0;
        fclose(f);
        if (resume && strcmp(have, want) != 0)
            return lumx_fail(LUMX_EARG,
                             "%s: the work directory belongs to another job (other inputs or "
                             "options); remove it, or run without --resume",
                             w->dir);
        if (!resume)
            remove_parts(w->dir);
    }
    if (resume) {
        DIR *d = opendir(w->dir);
        struct dirent *e;
        while (d && (e = readdir(d)) != NULL) {
            unsigned a, r;
            if (sscanf(e->d_name, "part-%u-%u", &a, &r) == 2 && a >= attempt)
                attempt = a + 1;
        }
        if (d)
            closedir(d);
    }
    f = fopen(w->job, "w");
    if (!f || fputs(want, f) == EOF || fclose(f) != 0) {
        int e = errno;
        return lumx_fail(lumx_errno_code(e), "%s: cannot write: %s", w->job, strerror(e));
    }
    return (int)attempt;
}

int mwork_open(mwork *w, const char *path, const char *sig_text, const lumx_mpi_opts *mo,
               unsigned stream_flags)
{
    memset(w, 0, sizeof *w);
    w->fd = -1;
    w->fsync = (stream_flags & LUMX_STREAM_FSYNC) != 0;
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    int dl = slash ? (int)(slash - path) : 0;
    if (!*base)
        return lumx_fail(LUMX_EARG, "%s: not a file name", path);
    if (slash)
        snprintf(w->dir, sizeof w->dir, "%.*s/.%s.lumx-work", dl, path, base);
    else
        snprintf(w->dir, sizeof w->dir, ".%s.lumx-work", base);
    snprintf(w->job, sizeof w->job, "%s/job", w->dir);
    w->signature = input_signature(mo, sig_text);
    /* every rank must have computed the same signature (same command) */
    uint64_t sig0 = w->signature;
    int rc = lmpi_bcast(&sig0, sizeof sig0, 0);
    if (rc == 0 && sig0 != w->signature)
        rc = lumx_fail(LUMX_EARG, "%s: this rank sees other inputs than rank 0", w->dir);
    int32_t att = 0;
    if (lumx_mpi_rank() == 0) {
        int a = rc == 0 ? work_prepare(w, mo && mo->resume) : rc;
        att = a;
    }
    rc = lumx_mpi_agree(rc < 0 ? rc : lumx_mpi_rank() == 0 && att < 0 ? att : 0);
    if (rc < 0)
        return rc;
    LUMX_TRY(lmpi_bcast(&att, sizeof att, 0));
    w->attempt = (uint32_t)att;
    snprintf(w->part, sizeof w->part, "%s/part-%u-%d", w->dir, w->attempt, lumx_mpi_rank());
    return 0;
}

static pthread_mutex_t put_mu = PTHREAD_MUTEX_INITIALIZER;

static int write_all(int fd, const void *p, size_t n, const char *name)
{
    const uint8_t *b = p;
    while (n) {
        ssize_t k = write(fd, b, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            int e = errno;
            return lumx_fail(lumx_errno_code(e), "%s: write failed: %s", name, strerror(e));
        }
        b += k;
        n -= (size_t)k;
    }
    return 0;
}

int mwork_put(mwork *w, uint64_t unit, uint64_t aux, const void *p, size_t n, uint64_t *off)
{
    uint8_t h[MPART_HDR];
    memcpy(h, "LXPR", 4);
    lumx_st32(h + 4, 0);
    lumx_st64(h + 8, unit);
    lumx_st64(h + 16, n);
    lumx_st64(h + 24, aux);
    lumx_st64(h + 32, lumx_xxh64(p, n, 0));
    lumx_st64(h + 40, lumx_xxh64(h, 40, 0));
    pthread_mutex_lock(&put_mu);
    int rc = 0;
    if (w->fd < 0) {
        w->fd = open(w->part, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (w->fd < 0) {
            int e = errno;
            rc = lumx_fail(lumx_errno_code(e), "%s: cannot create: %s", w->part, strerror(e));
        }
    }
    if (rc == 0)
        rc = write_all(w->fd, h, sizeof h, w->part);
    if (rc == 0)
        rc = write_all(w->fd, p, n, w->part);
    if (rc == 0) {
        if (off)
            *off = w->part_off + MPART_HDR;
        w->part_off += MPART_HDR + n;
    }
    pthread_mutex_unlock(&put_mu);
    return rc;
}

int mwork_close(mwork *w)
{
    int rc = 0;
    if (w->fd >= 0) {
        if (w->fsync && fsync(w->fd) < 0)
            rc = lumx_fail(lumx_errno_code(errno), "%s: fsync failed: %s", w->part,
                           strerror(errno));
        if (close(w->fd) < 0 && rc == 0)
            rc = lumx_fail(lumx_errno_code(errno), "%s: close failed: %s", w->part,
                           strerror(errno));
        w->fd = -1;
    }
    return rc;
}

void mwork_remove(mwork *w)
{
    remove_parts(w->dir);
    rmdir(w->dir);
}

static int loc_cmp(const void *a, const void *b)
{
    const mloc *x = a, *y = b;
    if (x->unit != y->unit)
        return x->unit < y->unit ? -1 : 1;
    return x->file < y->file ? -1 : x->file > y->file;
}

int mwork_scan(mwork *w, mscan *sc)
{
    memset(sc, 0, sizeof *sc);
    DIR *d = opendir(w->dir);
    if (!d)
        return 0;
    struct dirent *e;
    size_t cap = 0, lcap = 0;
    int rc = 0;
    while (rc == 0 && (e = readdir(d)) != NULL) {
        unsigned a, r;
        if (sscanf(e->d_name, "part-%u-%u", &a, &r) != 2 || a >= w->attempt)
            continue;
        if (sc->nfiles == cap) {
            cap = cap ? 2 * cap : 16;
            char **nf = lumx_realloc(sc->files, cap * sizeof *nf);
            if (!nf) {
                rc = LUMX_ENOMEM;
                break;
            }
            sc->files = nf;
        }
        char p[8400];
        snprintf(p, sizeof p, "%s/%s", w->dir, e->d_name);
        if (!(sc->files[sc->nfiles] = lumx_strdup(p))) {
            rc = LUMX_ENOMEM;
            break;
        }
        uint32_t fi = (uint32_t)sc->nfiles++;
        FILE *f = fopen(p, "rb");
        if (!f)
            continue;
        uint8_t h[MPART_HDR];
        uint64_t off = 0;
        uint8_t *buf = NULL;
        size_t bcap = 0;
        while (fread(h, 1, sizeof h, f) == sizeof h) {
            if (memcmp(h, "LXPR", 4) || lumx_ld64(h + 40) != lumx_xxh64(h, 40, 0))
                break;
            uint64_t len = lumx_ld64(h + 16);
            if (len > (UINT64_C(1) << 32))
                break;
            if (len > bcap) {
                uint8_t *nb = realloc(buf, (size_t)len);
                if (!nb)
                    break;
                buf = nb;
                bcap = (size_t)len;
            }
            if (len && fread(buf, 1, (size_t)len, f) != len)
                break;
            if (lumx_xxh64(buf, (size_t)len, 0) != lumx_ld64(h + 32))
                break;
            if (sc->nloc == lcap) {
                lcap = lcap ? 2 * lcap : 256;
                mloc *nl = lumx_realloc(sc->loc, lcap * sizeof *nl);
                if (!nl) {
                    rc = LUMX_ENOMEM;
                    break;
                }
                sc->loc = nl;
            }
            sc->loc[sc->nloc++] = (mloc){.unit = lumx_ld64(h + 8), .off = off + MPART_HDR,
                                         .len = len, .aux = lumx_ld64(h + 24), .file = fi};
            off += MPART_HDR + len;
        }
        free(buf);
        fclose(f);
    }
    closedir(d);
    if (rc < 0) {
        mscan_free(sc);
        return rc;
    }
    /* one record per unit: the first by (unit, file) */
    qsort(sc->loc, sc->nloc, sizeof *sc->loc, loc_cmp);
    size_t k = 0;
    for (size_t i = 0; i < sc->nloc; i++)
        if (k == 0 || sc->loc[k - 1].unit != sc->loc[i].unit)
            sc->loc[k++] = sc->loc[i];
    sc->nloc = k;
    return 0;
}

void mscan_free(mscan *sc)
{
    for (size_t i = 0; i < sc->nfiles; i++)
        free(sc->files[i]);
    free(sc->files);
    free(sc->loc);
    memset(sc, 0, sizeof *sc);
}

int mwork_read(const char *file, const mloc *l, void *buf)
{
    int fd = open(file, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        return lumx_fail(lumx_errno_code(e), "%s: cannot open: %s", file, strerror(e));
    }
    uint8_t *b = buf;
    uint64_t n = l->len, off = l->off;
    int rc = 0;
    while (n) {
        ssize_t k = pread(fd, b, (size_t)LUMX_MIN(n, (uint64_t)1 << 30), (off_t)off);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            rc = lumx_fail(k < 0 ? lumx_errno_code(errno) : LUMX_ETRUNC,
                           "%s: byte %llu: part record cut short", file,
                           (unsigned long long)off);
            break;
        }
        b += k;
        n -= (uint64_t)k;
        off += (uint64_t)k;
    }
    close(fd);
    if (rc == 0) {
        uint8_t h[MPART_HDR];
        int fd2 = open(file, O_RDONLY | O_CLOEXEC);
        ssize_t k = fd2 >= 0 ? pread(fd2, h, sizeof h, (off_t)(l->off - MPART_HDR)) : -1;
        if (fd2 >= 0)
            close(fd2);
        if (k != (ssize_t)sizeof h || lumx_xxh64(buf, (size_t)l->len, 0) != lumx_ld64(h + 32))
            rc = lumx_fail(LUMX_ECORRUPT, "%s: byte %llu: part record of unit %llu: checksum "
                                          "mismatch",
                           file, (unsigned long long)l->off, (unsigned long long)l->unit);
    }
    return rc;
}

/* ---- partition -------------------------------------------------------------------------- */

void mpart_deal(const uint64_t *cost, const uint8_t *done, uint64_t n, uint64_t group, int ranks,
                int *owner)
{
    /* +1 a unit: even a unit of no work costs a write */
    double total = 0;
    for (uint64_t u = 0; u < n; u++)
        if (!done[u])
            total += (double)cost[u] + 1;
    uint64_t ngroups = group > 1 ? (n + group - 1) / group : n;
    /* whole groups (row blocks) when there are enough of them to balance */
    int by_group = group > 1 && ngroups >= 4 * (uint64_t)ranks;
    double acc = 0;
    int r = 0;
    for (uint64_t u = 0; u < n; u++) {
        if (done[u]) {
            owner[u] = -1;
            continue;
        }
        /* the unit goes to the rank whose share its middle falls in */
        double c = (double)cost[u] + 1;
        if (by_group && u % group != 0) {
            owner[u] = r; /* inside a group: with its first unit */
        } else {
            double mid = acc + c / 2;
            if (by_group) {
                double gc = 0;
                for (uint64_t v = u; v < n && v < u + group; v++)
                    if (!done[v])
                        gc += (double)cost[v] + 1;
                mid = acc + gc / 2;
            }
            while (r + 1 < ranks && mid >= total * (r + 1) / ranks)
                r++;
            owner[u] = r;
        }
        acc += c;
    }
}

void mhook_unit_done(const lumx_mpi_opts *mo, uint64_t *count)
{
    ++*count;
    if (mo && mo->die_after && lumx_mpi_rank() == mo->die_rank && *count >= mo->die_after) {
        /* a crash, not an error: nothing is cleaned up, as when a node dies */
        signal(SIGABRT, SIG_DFL);
        abort();
    }
}

void mjob_filter_cmdline(char *line)
{
    static const char *const drop1[] = {"-v", "--verbose", "--progress", "-q", "--quiet",
                                        "--fsync", "--resume"};
    static const char *const drop2[] = {"--threads", "--mem", "--tmpdir"};
    char *in = line, *out = line;
    int skip_next = 0;
    char *save = NULL;
    for (char *t = strtok_r(in, " ", &save); t; t = strtok_r(NULL, " ", &save)) {
        int drop = skip_next;
        skip_next = 0;
        for (size_t k = 0; !drop && k < sizeof drop1 / sizeof *drop1; k++)
            drop = !strcmp(t, drop1[k]);
        for (size_t k = 0; !drop && k < sizeof drop2 / sizeof *drop2; k++)
            if (!strcmp(t, drop2[k]))
                drop = skip_next = 1;
            else if (!strncmp(t, drop2[k], strlen(drop2[k])) && t[strlen(drop2[k])] == '=')
                drop = 1;
        if (drop)
            continue;
        size_t n = strlen(t);
        if (out != line)
            *out++ = ' ';
        memmove(out, t, n);
        out += n;
    }
    *out = 0;
}
