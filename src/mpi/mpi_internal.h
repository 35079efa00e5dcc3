/* SPDX-License-Identifier: MIT */
/*
 * Internals of the MPI glue: communication helpers, the work directory and
 * its part files, the partition of work units.  Not installed.
 *
 * Part file (one per rank and attempt, "part-<attempt>-<rank>" in the work
 * directory): a sequence of records, each a 48-byte header
 *     0  4  tag "LXPR"
 *     4  4  reserved, 0
 *     8  8  unit number
 *    16  8  payload length L
 *    24  8  aux (what the payload is; per kind of job)
 *    32  8  XXH64 of the payload
 *    40  8  XXH64 of bytes 0..39
 * followed by the L payload bytes.  A record that is cut short or whose
 * checksums do not match ends the file's valid part (a rank killed while
 * writing); later records of that file are ignored.
 */
#ifndef LUMX_MPI_INTERNAL_H
#define LUMX_MPI_INTERNAL_H

#include <mpi.h>
#include <stdint.h>

#include "../common/lumx_internal.h"
#include "lumx/lumx_mpi.h"

#define MPART_HDR 48u

/* ---- communication -------------------------------------------------------------- */
int lmpi_bcast(void *buf, size_t n, int root);
int lmpi_allgather_u64(const uint64_t *mine, size_t n, uint64_t *all); /* n per rank */
/* Variable-size gather of u64 arrays to root: *all (malloc'd on root) and *nall. */
int lmpi_gatherv_u64(const uint64_t *mine, size_t n, int root, uint64_t **all, size_t *nall);
double lmpi_max(double v);
uint64_t lmpi_sum_u64(uint64_t v);

/* ---- the work directory ----------------------------------------------------------- */
typedef struct mwork {
    char dir[4096];
    char job[4200];      /* its "job" file */
    uint64_t signature;  /* of this job */
    uint32_t attempt;    /* this attempt's number */
    int fd;              /* this rank's part file, or -1 */
    char part[4200];
    uint64_t part_off;   /* bytes written to it */
    int fsync;
} mwork;

/* Where a finished unit's payload is. */
typedef struct mloc {
    uint64_t unit, off, len, aux;
    uint32_t file; /* index into mscan.files */
} mloc;

typedef struct mscan {
    char **files;
    size_t nfiles;
    mloc *loc; /* sorted by unit, one per unit (the first valid record wins) */
    size_t nloc;
} mscan;

/* Collective.  Name the work directory of `path`, compute the job's
 * signature (sig_text, the inputs' sizes and times), and on rank 0: create
 * it, or with resume check that it belongs to this job (or start it afresh
 * without resume).  attempt numbers grow across attempts. */
int mwork_open(mwork *w, const char *path, const char *sig_text, const lumx_mpi_opts *mo,
               unsigned stream_flags);
/* Rank 0, with resume: find the valid records of earlier attempts. */
int mwork_scan(mwork *w, mscan *sc);
void mscan_free(mscan *sc);
/* This rank: append one record to its part file (opened on first use). */
int mwork_put(mwork *w, uint64_t unit, uint64_t aux, const void *p, size_t n, uint64_t *off);
/* Close this rank's part (fsync with --fsync). */
int mwork_close(mwork *w);
/* Rank 0: remove the work directory and everything in it. */
void mwork_remove(mwork *w);
/* Read a record's payload (verifying its checksum again). */
int mwork_read(const char *file, const mloc *l, void *buf);

/* ---- partition ------------------------------------------------------------------ */
/* Deal the units not yet done (done[u] != 0) to `ranks` ranks: contiguous
 * runs in unit order with about equal sums of cost.  If `group` > 1, cuts
 * fall only on multiples of `group` (whole row blocks) when that keeps the
 * balance.  owner[u] gets the rank, or -1 for done units. */
void mpart_deal(const uint64_t *cost, const uint8_t *done, uint64_t n, uint64_t group, int ranks,
                int *owner);

/* Drop from a command line (in place) the options that change how a job
 * runs but not what it computes: -v, --threads N, --mem N, --progress,
 * --resume, ...  What remains identifies the job. */
void mjob_filter_cmdline(char *line);

/* Test hook: abort this process (SIGABRT) when it has finished `n` units. */
void mhook_unit_done(const lumx_mpi_opts *mo, uint64_t *count);

#endif
