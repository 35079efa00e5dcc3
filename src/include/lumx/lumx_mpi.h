/* SPDX-License-Identifier: MIT */
/*
 * lumx on MPI ranks (installed only when lumx is built with MPI).
 *
 * The same program runs as one process or under `mpirun -np N`: lumx_mpi_init
 * starts MPI only when the environment shows a launcher (OpenMPI's mpirun,
 * PMI/PMIx: srun, hydra), so a single process behaves exactly as a build
 * without MPI.  This header does not include <mpi.h>.
 *
 * Distributed work keeps what it has finished in a work directory beside the
 * output (".NAME.lumx-work/": one part file per rank and attempt, every record
 * with an XXH64 checksum) until the single output file is complete; a job
 * that fails leaves no output file and keeps that directory, and rerunning
 * the same command with resume set computes only what is missing.  The
 * parts are merged by rank 0 into the output, which appears under its final
 * name only when complete (formats: LMX, Radiance float and double).
 *
 * Every call documented as collective must be made by all ranks, with the
 * same arguments where stated.  Errors are agreed between ranks: a failure on
 * one rank makes the call fail on all of them (the failing rank's message is
 * its own; the others get "rank R failed").  Nothing prints or exits; only
 * MPI_Abort (lumx_mpi_abort) ends every rank at once.
 *
 * Ownership: inputs are borrowed for the call.  Not thread safe: call from
 * the thread that called lumx_mpi_init.
 */
#ifndef LUMX_MPI_H
#define LUMX_MPI_H

#include <stdint.h>

#include "lumx_formats.h"
#include "lumx_source.h"
#include "lumx_trace.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if the environment says this process was started by an MPI launcher
 * (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE set). */
LUMX_API
int lumx_mpi_detect(void);
/* Initialise MPI when lumx_mpi_detect() says so (MPI_THREAD_FUNNELED); else
 * do nothing.  Returns 0 or LUMX_EIO. */
LUMX_API
LUMX_NODISCARD int lumx_mpi_init(int *argc, char ***argv);
/* Finalise MPI if it was initialised (NULL-safe to call twice). */
LUMX_API
void lumx_mpi_finalize(void);
/* 1 when MPI runs with more than one rank. */
LUMX_API
int lumx_mpi_active(void);
/* This rank (0 when not under MPI) and the number of ranks (1). */
LUMX_API
int lumx_mpi_rank(void);
LUMX_API
int lumx_mpi_size(void);
/* The MPI library lumx was built with, e.g. "Open MPI v4.1.4" (its first
 * words).  Callable before lumx_mpi_init; borrowed, static. */
LUMX_API
const char *lumx_mpi_library_version(void);
/* End every rank of the job with this exit code. */
LUMX_API
void lumx_mpi_abort(int code);
/* Collective: wait for every rank. */
LUMX_API
void lumx_mpi_barrier(void);
/* Collective: the lowest (most severe) of every rank's rc, so all ranks
 * return the same outcome; a rank whose rc is 0 gets "rank R failed" as its
 * message when another rank failed.  Without MPI returns rc. */
LUMX_API
int lumx_mpi_agree(int rc);

/* Options of distributed work. */
typedef struct lumx_mpi_opts {
    int resume;               /* reuse the completed parts of an earlier attempt */
    const char *const *inputs; /* input file names (their size and time go into the job's
                                  signature, so a changed input is not resumed) */
    size_t ninputs;
    const char *signature;    /* extra text identifying the job (options), or NULL */
    /* test hook: rank die_rank aborts (SIGABRT) after finishing die_after units
     * (0 = never); the CLI sets it from LUMX_MPI_DIE_AFTER / LUMX_MPI_DIE_RANK */
    uint64_t die_after;
    int die_rank;
} lumx_mpi_opts;

/* What a distributed run did (on the calling rank, and job totals). */
typedef struct lumx_mpi_stats {
    int ranks;
    uint64_t units, units_mine, units_resumed; /* work units: all, this rank's, reused */
    uint64_t read_bytes;    /* this rank: bytes of its first-operand rows read */
    uint64_t part_bytes;    /* this rank: bytes written to its part file */
    uint64_t merge_bytes;   /* rank 0: bytes copied from the parts into the output */
    double cost_share;      /* this rank's share of the planned work (1/ranks = balanced) */
    double seconds_plan, seconds_work, seconds_wait, seconds_merge;
    char workdir[4096];
} lumx_mpi_stats;

/* Collective.  Compute a product (a lumx_matmul_new source, any selection
 * already pushed into it) on all ranks and write it to `path` (a file, not
 * "-") in format f (LMX, Radiance float or double) with header oh.  Output
 * row blocks (and, when there are few, column groups of each) are dealt to
 * ranks in contiguous ranges balanced by their work (non-zero rows of the
 * first operand times non-zero columns of the product); every rank reads
 * only its rows of the first operand.  The bytes are those lumx_write gives
 * in one process.  Returns 1 when done, 0 when this product cannot be dealt
 * out (it is held whole, or its first operand has no random access): then
 * nothing was written and the caller runs it in one process; <0 on error
 * (on every rank). */
LUMX_API
LUMX_NODISCARD int lumx_mpi_product_write(lumx_source *prod, const char *path,
                                          const lumx_header *oh, lumx_format f,
                                          const lumx_mpi_opts *mo, const lumx_opts *o,
                                          lumx_mpi_stats *st);

/* Collective.  Set up distributed tracing: rows of the matrices (sensors,
 * pixels, or the Klems bins of all window groups) are dealt to ranks in
 * contiguous chunks; each rank traces its rows with their own random streams
 * and the rows are exchanged exactly (copies, no arithmetic), so every rank
 * ends with the bytes one process computes.  With resume, rows finished by an
 * earlier attempt (fixed sample counts only) are read from the work directory
 * of `path` (the first output).  *dist is filled for lumx_trace_*; free the
 * state with lumx_mpi_trace_end (which, when ok is 1, removes the work
 * directory).  Returns 0 or <0. */
typedef struct lumx_mpi_trace lumx_mpi_trace;
LUMX_API
LUMX_NODISCARD int lumx_mpi_trace_begin(lumx_mpi_trace **out, const char *path,
                                        const lumx_mpi_opts *mo, const lumx_trace_opts *to,
                                        lumx_trace_dist *dist);
LUMX_API
void lumx_mpi_trace_end(lumx_mpi_trace *t, int ok, lumx_mpi_stats *st);

#ifdef __cplusplus
}
#endif
#endif
