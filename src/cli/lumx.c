/* SPDX-License-Identifier: MIT */
/* lumx: one front end, dispatched from one command table. */
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

const cli_cmd cli_commands[] = {
    {"info", cmd_info, usage_info, "describe a matrix: dimensions, axes, units, history, tiles"},
    {"convert", cmd_convert, usage_convert, "convert between LMX and Radiance matrix formats"},
    {"cmp", cmd_cmp, usage_cmp, "compare two matrices within a tolerance"},
    {"gen", cmd_gen, usage_gen, "make a deterministic random matrix (tests, benchmarks)"},
    {"sky", cmd_sky, usage_sky, "annual sky matrix from EPW/WEA (Perez), or a sky vector"},
    {"bsdf", cmd_bsdf, usage_bsdf, "Klems T (or R) matrix from BSDF XML, or of plain glazing"},
    {"matmul", cmd_matmul, usage_matmul, "multiply a chain of matrices in the cheapest order"},
    {"transpose", cmd_transpose, usage_transpose, "swap rows and columns, out of core"},
    {"add", cmd_add, usage_add, "element-wise sum of matrices"},
    {"sub", cmd_sub, usage_sub, "element-wise difference"},
    {"mul", cmd_mul, usage_mul, "element-wise product"},
    {"div", cmd_div, usage_div, "element-wise quotient"},
    {"scale", cmd_scale, usage_scale, "multiply by a factor per component"},
    {"lux", cmd_lux, usage_lux, "RGB to lux or cd/m2 (179 lm/W, exact weights)"},
    {"comp", cmd_comp, usage_comp, "transform components with a matrix (RGB->Y, XYZ, ...)"},
    {"sum", cmd_sum, usage_sum, "sum over rows or columns"},
    {"mean", cmd_mean, usage_mean, "mean over rows or columns"},
    {"max", cmd_max, usage_max, "maximum over rows or columns"},
    {"min", cmd_min, usage_min, "minimum over rows or columns"},
    {"slice", cmd_slice, usage_slice, "keep rows, columns, dates, hours, months, daylight"},
    {"concat", cmd_concat, usage_concat, "stack matrices along rows or columns"},
    {"timestep", cmd_timestep, usage_timestep, "the three-phase product V.T.D.S (or DC.S)"},
    {"metrics", cmd_metrics, usage_metrics, "annual metrics: DA, cDA, UDI, sDA, ASE, heat map"},
    {"shade", cmd_shade, usage_shade, "V.T.D.S with shades scheduled per band and time step"},
    {"weather", cmd_weather, usage_weather, "a clear-sky weather year (WEA) for any site"},
    {"trace", cmd_trace, usage_trace, "trace D and V matrices from a Radiance scene"},
    {"view", cmd_view, usage_view, "Radiance views: show a view, make its rays (as vwrays)"},
    {"image", cmd_image, usage_image, "pictures <-> matrices, contact sheets, PNG previews"},
};
const size_t cli_ncommands = sizeof cli_commands / sizeof *cli_commands;

static void usage(FILE *f)
{
    fprintf(f, "Usage: lumx <command> [options] [arguments]\n\n"
               "Annual daylight matrices: LMX containers, Radiance interop, the\n"
               "three-phase method.\n\nCommands:\n");
    for (size_t i = 0; i < cli_ncommands; i++)
        fprintf(f, "  %-10s %s\n", cli_commands[i].name, cli_commands[i].summary);
    fprintf(f, "\n  lumx help <command>   the manual page of a command (lumx help: lumx(1))\n"
               "  lumx --version        versions of lumx and its libraries\n\n"
               "Exit status: 0 success, 1 data or runtime error, 2 usage error (cmp:\n"
               "0 same, 1 different, 2 trouble).  \"-\" names stdin or stdout.\n");
}

static const cli_cmd *find(const char *name)
{
    for (size_t i = 0; i < cli_ncommands; i++)
        if (!strcmp(cli_commands[i].name, name))
            return &cli_commands[i];
    return NULL;
}

static void on_signal(int sig)
{
    /* async-signal-safe: unlink temporaries, then die of the signal */
    lumx_stream_cleanup_signal();
    signal(sig, SIG_DFL);
    raise(sig);
}

static int lumx_main(int argc, char **argv);

int main(int argc, char **argv)
{
    /* A closed pipe must become an error (EPIPE) that stops the command
     * cleanly (temporaries removed, no half-written output renamed);
     * main then dies of SIGPIPE quietly, the status a shell expects of a
     * filter whose reader went away (141 under pipefail). */
    signal(SIGPIPE, SIG_IGN);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);

    /* MPI starts only under a launcher (mpirun): one process is as without it */
    if (cli_mpi_start(&argc, &argv) != 0)
        return EXIT_DATA;
    int rc = lumx_main(argc, argv);
    cli_mpi_end();
    lumx_plot_shutdown();
    if (cli_broken_pipe) {
        fflush(stderr);
        signal(SIGPIPE, SIG_DFL);
        raise(SIGPIPE);
    }
    return rc;
}

static int lumx_main(int argc, char **argv)
{
    if (cli_mpi_skip(argc > 1 ? argv[1] : NULL))
        return 0; /* rank > 0 of a command that runs on rank 0 alone */
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *c = argv[1];
    if (!strcmp(c, "--help") || !strcmp(c, "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(c, "--version") || !strcmp(c, "-V") || !strcmp(c, "version")) {
        printf("lumx %s\n%s\nMPI: %s\n", lumx_version(), lumx_library_versions(),
               cli_mpi_about());
        return 0;
    }
    if (!strcmp(c, "help")) {
        /* the manual page (the same text as man/lumx-CMD.1); a command's
         * usage when it has none */
        const char *name = argc < 3 ? "" : argv[2];
        const cli_cmd *cmd = argc < 3 ? NULL : find(name);
        const char *page = cli_man_find(name);
        if (!page && !cmd) {
            fprintf(stderr, "lumx: unknown command \"%s\": no manual page (see lumx --help)\n", name);
            return EXIT_USAGE;
        }
        if (!page) {
            cmd->usage(stdout);
            return 0;
        }
        char title[64];
        snprintf(title, sizeof title, "lumx%s%s", *name ? "-" : "", name);
        return cli_man_render(title, page, stdout) < 0 ? EXIT_DATA : 0;
    }
    const cli_cmd *cmd = find(c);
    if (!cmd) {
        fprintf(stderr, "lumx: unknown command \"%s\" (see lumx --help)\n", c);
        return EXIT_USAGE;
    }
    int rc = cmd->main(argc - 1, argv + 1);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (errno == EPIPE) {
            cli_broken_pipe = 1;
            return EXIT_DATA;
        }
        fprintf(stderr, "lumx %s: error writing to stdout\n", cmd->name);
        return EXIT_DATA;
    }
    return rc;
}
