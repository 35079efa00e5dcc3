/* SPDX-License-Identifier: MIT */
/*
 * The front end on MPI ranks (issue 9).  Built in every configuration: without
 * MPI these are stubs, so the commands need no #ifdef.
 *
 * Under mpirun, matmul, timestep and trace run on every rank and deal their
 * work out (lumx_mpi.h); every other command runs on rank 0 alone while the
 * other ranks exit at once with status 0, so that N copies never write the
 * same output.
 */
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "cli.h"
#ifdef LUMX_HAVE_MPI
#include "lumx/lumx_mpi.h"
#endif

void cli_strip_resume(cli_state *st)
{
    /* --resume says how the job runs, not what it computes: a resumed
     * output must be the bytes of one that never stopped */
    char *c = st->cmdline;
    for (char *p = c ? strstr(c, " --resume") : NULL; p; p = strstr(p, " --resume")) {
        if (p[9] == ' ' || p[9] == 0)
            memmove(p, p + 9, strlen(p + 9) + 1);
        else
            p++;
    }
}

#ifdef LUMX_HAVE_MPI

int cli_mpi_start(int *argc, char ***argv)
{
    if (lumx_mpi_init(argc, argv) < 0) {
        fprintf(stderr, "lumx: %s\n", lumx_errmsg());
        return EXIT_DATA;
    }
    return 0;
}

void cli_mpi_end(void) { lumx_mpi_finalize(); }

const char *cli_mpi_about(void)
{
    static char buf[160];
    snprintf(buf, sizeof buf, "built in (%s; under mpirun: matmul, timestep, trace)",
             lumx_mpi_library_version());
    return buf;
}

int cli_mpi_skip(const char *cmd)
{
    if (!lumx_mpi_active() || lumx_mpi_rank() == 0)
        return 0;
    return !cmd || (strcmp(cmd, "matmul") && strcmp(cmd, "timestep") && strcmp(cmd, "trace"));
}

int cli_mpi_rank0(void) { return lumx_mpi_rank() == 0; }

int cli_mpi_wanted(int resume) { return resume || lumx_mpi_active(); }

static void fill_hook(lumx_mpi_opts *mo)
{
    const char *a = getenv("LUMX_MPI_DIE_AFTER"), *r = getenv("LUMX_MPI_DIE_RANK");
    if (a && *a)
        mo->die_after = strtoull(a, NULL, 10);
    mo->die_rank = r && *r ? atoi(r) : 1;
}

static void report(const cli_state *st, const lumx_mpi_stats *s)
{
    fprintf(stderr,
            "lumx %s: rank %d of %d: %llu of %llu units (%llu resumed), %.1f%% of the work; read "
            "%.1f MB of the first operand, %.1f MB of parts; plan %.2f s, work %.2f s, wait "
            "%.2f s, merge %.2f s",
            st->cmd, lumx_mpi_rank(), s->ranks, (unsigned long long)s->units_mine,
            (unsigned long long)s->units, (unsigned long long)s->units_resumed,
            100 * s->cost_share, (double)s->read_bytes / 1e6, (double)s->part_bytes / 1e6,
            s->seconds_plan, s->seconds_work, s->seconds_wait, s->seconds_merge);
    if (lumx_mpi_rank() == 0)
        fprintf(stderr, "; merged %.1f MB", (double)s->merge_bytes / 1e6);
    fputc('\n', stderr);
}

/* Tell the user what is left behind after a failure. */
static void failed(const cli_state *st, int rc, const lumx_mpi_stats *s)
{
    const char *m = lumx_errmsg();
    if (lumx_mpi_size() > 1)
        cli_error(st, "rank %d: %s", lumx_mpi_rank(), *m ? m : lumx_strerror(rc));
    else
        cli_error(st, "%s", *m ? m : lumx_strerror(rc));
    if (lumx_mpi_rank() == 0 && s->workdir[0])
        cli_error(st, "no output written; finished parts are kept in %s: run the same command "
                      "with --resume to compute only what is missing",
                  s->workdir);
}

int cli_mpi_product(cli_state *st, lumx_source *prod, const char *outp, lumx_format f,
                    const lumx_header *oh, char **inputs, size_t n, int resume, int verbose)
{
    if (!strcmp(outp, "-") && lumx_mpi_active()) {
        cli_error(st, "under MPI the output must be a file (-o FILE), not stdout");
        return EXIT_USAGE;
    }
    lumx_mpi_opts mo = {.resume = resume, .inputs = (const char *const *)inputs, .ninputs = n};
    fill_hook(&mo);
    lumx_mpi_stats s;
    int rc = lumx_mpi_product_write(prod, outp, oh, f, &mo, &st->opts, &s);
    if (rc == 0)
        return -1; /* not dealt out: one process (rank 0) does it */
    if (rc < 0) {
        failed(st, rc, &s);
        return EXIT_DATA;
    }
    if (verbose)
        report(st, &s);
    return EXIT_OK;
}

int cli_mpi_trace_begin(cli_state *st, const char *outp, char **inputs, size_t n, int resume,
                        const lumx_trace_opts *to, lumx_trace_dist *dist, void **handle)
{
    *handle = NULL;
    /* the job is the command line (the library drops -v, --threads, ...) */
    lumx_mpi_opts mo = {.resume = resume, .inputs = (const char *const *)inputs, .ninputs = n,
                        .signature = st->cmdline};
    fill_hook(&mo);
    lumx_mpi_trace *t;
    int rc = lumx_mpi_trace_begin(&t, outp, &mo, to, dist);
    if (rc < 0) {
        lumx_mpi_stats s = {0};
        failed(st, rc, &s);
        return EXIT_DATA;
    }
    *handle = t;
    return 0;
}

void cli_mpi_trace_end(cli_state *st, void *handle, int ok, int verbose)
{
    lumx_mpi_stats s = {0};
    lumx_mpi_trace_end(handle, ok, &s);
    if (!ok && lumx_mpi_rank() == 0 && s.workdir[0])
        cli_error(st, "finished rows are kept in %s: run the same command with --resume to "
                      "trace only what is missing",
                  s.workdir);
    if (ok && verbose)
        report(st, &s);
}

#else /* without MPI */

int cli_mpi_start(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    return 0;
}
void cli_mpi_end(void) {}

const char *cli_mpi_about(void) { return "not built in (./configure --with-mpi)"; }
int cli_mpi_skip(const char *cmd)
{
    (void)cmd;
    return 0;
}
int cli_mpi_rank0(void) { return 1; }
int cli_mpi_wanted(int resume) { return resume; }

int cli_mpi_product(cli_state *st, lumx_source *prod, const char *outp, lumx_format f,
                    const lumx_header *oh, char **inputs, size_t n, int resume, int verbose)
{
    (void)prod, (void)outp, (void)f, (void)oh, (void)inputs, (void)n, (void)verbose;
    if (resume) {
        cli_error(st, "--resume: this lumx was built without MPI (configure finds OpenMPI's "
                      "libopenmpi-dev)");
        return EXIT_USAGE;
    }
    return -1;
}

int cli_mpi_trace_begin(cli_state *st, const char *outp, char **inputs, size_t n, int resume,
                        const lumx_trace_opts *to, lumx_trace_dist *dist, void **handle)
{
    (void)outp, (void)inputs, (void)n, (void)to, (void)dist;
    *handle = NULL;
    if (resume) {
        cli_error(st, "--resume: this lumx was built without MPI (configure finds OpenMPI's "
                      "libopenmpi-dev)");
        return EXIT_USAGE;
    }
    return 0;
}

void cli_mpi_trace_end(cli_state *st, void *handle, int ok, int verbose)
{
    (void)st, (void)handle, (void)ok, (void)verbose;
}

#endif
