/* SPDX-License-Identifier: MIT */
#include "mpi_internal.h"

struct lumx_mpi_trace {
    int dummy;
};

int lumx_mpi_trace_begin(lumx_mpi_trace **out, const char *path, const lumx_mpi_opts *mo,
                         const lumx_trace_opts *to, lumx_trace_dist *dist)
{
    (void)path, (void)mo, (void)to, (void)dist;
    *out = NULL;
    return 0;
}

void lumx_mpi_trace_end(lumx_mpi_trace *t, int ok, lumx_mpi_stats *st)
{
    (void)t, (void)ok, (void)st;
}
