/* SPDX-License-Identifier: MIT */
/* The command-line front end: shared helpers for the cmd_*.c files.  Only
 * this layer prints, exits, reads argv or looks at terminals. */
#ifndef LUMX_CLI_H
#define LUMX_CLI_H

#include <getopt.h>
#include <stddef.h>
#include <stdio.h>

#include "lumx/lumx.h"

enum { EXIT_OK = 0, EXIT_DATA = 1, EXIT_USAGE = 2 };

#define CLI_MIN(a, b) ((a) < (b) ? (a) : (b))
#define CLI_MAX(a, b) ((a) > (b) ? (a) : (b))

/* calloc (n or size 0: one byte) and strdup that, failing, leave "out of
 * memory" as the thread's message, for cli_fail(st, LUMX_ENOMEM). */
void *cli_calloc(size_t n, size_t size);
char *cli_strdup(const char *s);

/* Text built with stdio (open_memstream): write to t.f, then take the
 * string.  cli_text_take returns NULL (message set) when memory ran out at
 * any point; either way the stream is closed. */
typedef struct cli_text {
    FILE *f;
    char *s;
    size_t len;
} cli_text;
int cli_text_open(cli_text *t);
char *cli_text_take(cli_text *t, size_t *len);

typedef struct cli_cmd {
    const char *name;
    int (*main)(int argc, char **argv);
    void (*usage)(FILE *f);
    const char *summary;
} cli_cmd;

extern const cli_cmd cli_commands[];

/* The manual pages, built in (man_pages.c, made by man/man2c.sh): name is
 * the command ("" for lumx(1), "mpi" for lumx-mpi(7)), roff the page. */
typedef struct cli_man_page {
    const char *name, *roff;
} cli_man_page;
extern const cli_man_page cli_man_pages[];
extern const size_t cli_nman_pages;
/* The page of a command, or NULL. */
const char *cli_man_find(const char *name);
/* Render a page as plain text (cli_man.c): -1 on roff outside the subset
 * the pages are written in (reported on stderr, naming PAGE). */
int cli_man_render(const char *page, const char *roff, FILE *out);
extern const size_t cli_ncommands;

typedef struct cli_state {
    const char *cmd; /* command name for messages */
    lumx_opts opts;
    int force, no_history, progress;
    int quiet; /* -q: 1, no reports; -qq: 2, no warnings about the data either */
    char *cmdline; /* history line: "lumx <cmd> args...", without --threads */
    /* for the history line: the arguments in their order before getopt_long
     * permuted argv, and those to leave out */
    char **args, *drop[8];
    int nargs, ndrop;
    /* after cli_parse: the operands (the arguments that are not options) */
    char **ops;
    int nops;
    int done;      /* --help was printed */
    char prog[64]; /* "lumx CMD", argv[0] for getopt's own messages */
    struct cli_parse_mem *pm;
} cli_state;

/* Initialise from argv (records the command line). */
void cli_init(cli_state *st, const char *cmd, int argc, char **argv);
/* Seconds on the monotonic clock. */
double cli_now(void);

/* ---- progress ------------------------------------------------------------------------
 * "lumx CMD: 45%, 12 s left" on stderr for a pass that takes more than a
 * second: on a terminal one line updated in place (unless -q), cleared when
 * the pass ends; with --progress and stderr not a terminal, plain lines at
 * most once a second (LUMX_PROGRESS_INTERVAL seconds, for the first line
 * too), and "100%" when the pass ends.  cli_progress is a lumx_progress_fn
 * (ud: the cli_state) for lumx_source_watch, opts.progress and the tracer;
 * cli_progress_end ends a pass (ok: it completed), also before an error is
 * printed. */
void cli_progress(void *ud, uint64_t done, uint64_t total);
void cli_progress_end(int ok);
/* on: a loop reports its own progress (files written of a series), so the
 * writes inside it are not watched; off again after it. */
void cli_progress_outer(int on);
/* lumx_write of src to s, watched: cli_progress for its chunks. */
int cli_write_watched(cli_state *st, lumx_source *src, lumx_stream *s, const lumx_header *h,
                      lumx_format f);
void cli_done(cli_state *st);
/* Leave the option whose argument is arg (a pointer into argv) out of the
 * history line. */
void cli_history_drop(cli_state *st, const char *arg);
/* The same for any word of argv: has_value as above; 0: the word itself is
 * left out (a flag, "--progress"). */
void cli_history_drop_word(cli_state *st, const char *arg, int has_value);

/* ---- option tables ----------------------------------------------------------------
 * Each command describes its options in one table, an array of cli_opt ending
 * in {0}; cli_parse makes getopt_long's arrays from it (and from
 * cli_common_opts, which every command takes), parses each value by its kind
 * into the member the entry names, and prints the uniform messages
 *     lumx CMD: --opt: expected WHAT, got "ARG"          (exit 2)
 * cli_help prints the option lines of --help from the same table.
 *
 * An option entry: {name, letter, kind, CLI_AT(type, member), arg, help, ...}
 *   name    long name without "--" (NULL: none); letter: short option (0: none)
 *   CLI_AT  where the value goes: a member of the struct passed to cli_parse
 *           (of a struct included with CLI_USE); its size is checked against
 *           the kind.  CLI_WHOLE(type): the struct itself, for a callback
 *   arg     the value's name in --help ("FILE"); help: the text of its line,
 *           a '\n' continues at the help column; NULL: the option is
 *           documented on another entry's line (an alias)
 *   label   the line's left part when it is not "-l, --name ARG"
 *   expect  WHAT of the message, when not made from the kind and bounds
 *   lo, hi  bounds of a number, inclusive unless flags has CLI_GT / CLI_LT;
 *           both 0: none (a double must be finite all the same)
 *   seen    CLI_SEEN(type, member): an int member set to 1 when the option is
 *           given, for rules between options
 * Other entries: CLI_LINE(text) a line of the help, CLI_COL(n) the help column
 * of the lines after it (CLI_COL_INDENT: long-only options under the long
 * names of "-l, --name"), CLI_USE(type, member, table) the options of another
 * table whose members are those of `member`, CLI_DOC a help line for an
 * option the command parses itself (view's -pa).  An option's line is
 * "  LABEL", its text at the column (one space after a label that ends
 * there, two after one that runs past it). */
typedef struct cli_ranges {
    lumx_range *v;
    size_t n;
} cli_ranges;

typedef struct cli_name {
    const char *name;
    int value;
} cli_name;

typedef enum cli_kind {
    CLI_END = 0,
    CLI_FLAG,     /* no value: the int member becomes 1 */
    CLI_COUNT,    /* no value: the int member goes up by 1 (-qq) */
    CLI_SET,      /* no value: the integer member becomes ival */
    CLI_OR,       /* no value: ival is or-ed into the unsigned member */
    CLI_STR,      /* const char *: the value itself (borrowed from argv) */
    CLI_INT,      /* an integer member (1, 2, 4 or 8 bytes): lumx_parse_int, bounds */
    CLI_UINT,     /* an unsigned member: lumx_parse_u64, bounds, the member's range */
    CLI_DOUBLE,   /* double: lumx_parse_double, finite, bounds */
    CLI_SIZE,     /* size_t: lumx_parse_size, bounds */
    CLI_ENUM,     /* an integer member: the value of the name given, from names */
    CLI_RANGES,   /* cli_ranges: lumx_ranges_parse (a list given before is freed) */
    CLI_CALL,     /* parse(entry, member, value): 0, LUMX_EARG (the message: expect,
                     else "--opt: " and the callback's message), another error (exit 1) */
    CLI_HELP_OPT, /* --help: the usage on stdout, exit 0 */
    CLI_DOC,      /* only a line of the help: an option the command parses itself */
    CLI_TEXT,
    CLI_COLUMN,
    CLI_INCLUDE
} cli_kind;

enum { CLI_GT = 1, CLI_LT = 2, CLI_NOHIST = 4, CLI_INDENT_LONG = 8 };

typedef struct cli_opt {
    const char *name;
    char letter;
    cli_kind kind;
    size_t off, size;
    const char *arg, *help, *label, *expect;
    double lo, hi;
    unsigned flags; /* CLI_GT, CLI_LT; CLI_NOHIST: left out of the history line */
    int ival;
    const cli_name *names; /* CLI_ENUM: ending in {NULL} */
    int (*parse)(const struct cli_opt *o, void *member, const char *value);
    size_t seen;
    const struct cli_opt *sub;
} cli_opt;

#define CLI_AT(type, member) .off = offsetof(type, member), .size = sizeof(((type *)0)->member)
#define CLI_WHOLE(type) .off = 0, .size = sizeof(type)
#define CLI_SEEN(type, member) .seen = offsetof(type, member) + 1
#define CLI_LINE(text) {.kind = CLI_TEXT, .help = (text)}
#define CLI_COL(n) {.kind = CLI_COLUMN, .ival = (n)}
#define CLI_COL_INDENT(n) {.kind = CLI_COLUMN, .ival = (n), .flags = CLI_INDENT_LONG}
#define CLI_USE(type, member, table) {.kind = CLI_INCLUDE, CLI_AT(type, member), .sub = (table)}

/* The options every command takes (--threads, --mem, ... --help), members of
 * cli_state. */
extern const cli_opt cli_common_opts[];

/* Parse argv[1..argc) by the table opts (members in *args) and the common
 * options (members of *st).  0: go on with the operands st->ops[0 ..
 * st->nops) (valid until cli_done), unless st->done: --help was printed
 * (usage on stdout) and the command is done.  Else the exit status to
 * return at once: EXIT_USAGE after the message (and the usage on stderr for
 * an unknown option or a missing value, which getopt names), EXIT_DATA when
 * memory ran out. */
int cli_parse(cli_state *st, const cli_opt *opts, void *args, void (*usage)(FILE *), int argc,
              char **argv);
/* cli_init and cli_parse of the whole argv: how a command starts. */
int cli_start(cli_state *st, const char *cmd, const cli_opt *opts, void *args,
              void (*usage)(FILE *), int argc, char **argv);
void cli_parse_free(cli_state *st);
/* The option lines of --help: opts', a blank line, the common options'. */
void cli_help(FILE *f, const cli_opt *opts);

/* "AxB" or "AxBxC" (decimal digits, x or X between): n values with nmin <= n
 * <= nmax, each 1..max, into v.  n, or -1. */
int cli_dims_parse(const char *s, int nmin, int nmax, uint64_t max, uint64_t *v);
/* "AxB", each 1..max (<= UINT32_MAX), into *a and *b: 0 or LUMX_EARG. */
int cli_dims2_parse(const char *s, uint64_t max, uint32_t *a, uint32_t *b);

/* -o FILE and --to FMT, as most commands take them: cli_out_opts says
 * "output [- = stdout]" and lists the formats, cli_out_ext_opts adds where
 * the format comes from.  The path defaults to whatever the command set. */
typedef struct cli_out {
    const char *path, *to;
} cli_out;
extern const cli_opt cli_out_opts[], cli_out_ext_opts[];

/* Print "lumx <cmd>: <msg>" to stderr (stdout flushed first). */
void cli_error(const cli_state *st, const char *fmt, ...) LUMX_PRINTF(2, 3);
/* Print the library's message for code rc; returns EXIT_DATA.  A reader
 * that went away (LUMX_EPIPE) is no message: cli_broken_pipe is set and
 * main dies of SIGPIPE once the command has cleaned up, as coreutils and
 * Radiance's filters do. */
int cli_fail(const cli_state *st, int rc);
extern int cli_broken_pipe;
/* Print a usage complaint and the usage; returns EXIT_USAGE. */
int cli_usage_error(const cli_state *st, void (*usage)(FILE *), const char *fmt, ...)
    LUMX_PRINTF(3, 4);

/* Open an output path ("-" = stdout).  Refuses binary to a terminal unless
 * --force.  Returns 0 or an exit code (message printed). */
int cli_open_output(cli_state *st, const char *path, int binary, lumx_stream **out);
/* Commit (rename into place) and close; returns 0 or EXIT_DATA. */
int cli_finish_output(cli_state *st, lumx_stream *s, int rc);

/* Open an input ("-" = stdin, "!cmd" allowed: it came from the command line). */
int cli_open_input(cli_state *st, const char *path, lumx_source **out);
/* Open n inputs into out[0..n); on failure those opened are freed. */
int cli_open_inputs(cli_state *st, char **paths, size_t n, lumx_source **out);
/* The options to read the operands of a product with: --tile is the
 * output's grid, not theirs. */
lumx_opts cli_input_opts(const cli_state *st);

/* Write a picture under outp (atomic, with this command line in its history):
 * HDR or EXR with wo, or a PNG preview with po (cmd_image.c; timestep's
 * per-step pictures too).  Returns an exit code. */
int cli_write_picture(cli_state *st, const char *outp, const lumx_image *im, lumx_image_format f,
                      const lumx_image_wopts *wo, const lumx_png_opts *po);

/* Header for an output: copy of h with this command appended to history. */
int cli_output_header(cli_state *st, const lumx_header *h, lumx_header *out);

/* Output format from --to or the name (stdout: LMX); 0 or an exit code. */
int cli_output_format(cli_state *st, const char *outp, const char *to, lumx_format *f);
/* f, or Radiance ascii when f is binary and outp is "-" on a terminal
 * (without -f): binary data are shown as text. */
lumx_format cli_tty_format(const cli_state *st, const char *outp, lumx_format f);
/* Write a source to outp in format f with this command in its history.
 * Returns an exit code; cli_emit frees src, cli_write leaves it to the
 * caller. */
int cli_write(cli_state *st, lumx_source *src, const char *outp, lumx_format f);
int cli_emit(cli_state *st, lumx_source *src, const char *outp, lumx_format f);

/* Row/column/time selection options, shared by slice, matmul and timestep
 * (cmd_slice.c): the table cli_sel_opts, whose members are a cli_sel's. */
typedef struct cli_sel {
    cli_ranges rows, cols;
    int has_hours, has_months, has_dates, daylight;
    double h0, h1;
    int m0, m1, d0, d1;
} cli_sel;
extern const cli_opt cli_sel_opts[];
void cli_sel_free(cli_sel *s);
/* "H0-H1": hours of the day, 0 <= H0 < H1 <= 24 (decimal; metrics --occupied
 * too).  0 or LUMX_EARG. */
int cli_hours_parse(const char *s, double *h0, double *h1);
/* The row and column ranges a selection keeps of *src (NULL = all); *src
 * may be replaced (spilled).  Returns 0 or an exit code. */
int cli_sel_resolve(cli_state *st, const cli_sel *s, lumx_source **src, lumx_range **rows,
                    size_t *nr, lumx_range **cols, size_t *nc);
/* Replace *src by its selection (pushed into a product when it is one).
 * Returns 0 or an exit code (then *src is freed or NULL). */
int cli_sel_apply(cli_state *st, cli_sel *s, lumx_source **src);

/* Header keys given as options (convert, gen), applied in their order:
 * --rows, --cols, --units, --components AXIS (the option's name is the key,
 * the value its LMX metadata text form) and --meta KEY=VALUE (the entry's
 * ival 1: free metadata "meta.KEY"). */
typedef struct cli_keys {
    size_t n;
    const char *key[64], *val[64]; /* key NULL: --meta */
} cli_keys;
/* The CLI_CALL parse of those options (a cli_keys member). */
int cli_keys_opt(const cli_opt *o, void *member, const char *val);
/* Apply them to h: 0, or the error of the first value the header refuses
 * (the user's, unless it is LUMX_ENOMEM). */
int cli_keys_apply(const cli_keys *k, lumx_header *h);

/* MPI ranks (cli_mpi.c; stubs without MPI).  start/end wrap main; skip: 1
 * when this rank must not run the command (it is not MPI-aware and this is
 * not rank 0); wanted: the distributed path applies (under MPI, or
 * --resume); cli_mpi_product returns an exit code, or -1 when the product
 * cannot be dealt out (then rank 0 runs it alone). */
int cli_mpi_start(int *argc, char ***argv);
void cli_mpi_end(void);
/* For --version: "built in (LIBRARY ...)" or "not built in (...)". */
const char *cli_mpi_about(void);
int cli_mpi_skip(const char *cmd);
int cli_mpi_rank0(void);
int cli_mpi_wanted(int resume);
void cli_strip_resume(cli_state *st);
int cli_mpi_product(cli_state *st, lumx_source *prod, const char *outp, lumx_format f,
                    const lumx_header *oh, char **inputs, size_t n, int resume, int verbose);
int cli_mpi_trace_begin(cli_state *st, const char *outp, char **inputs, size_t n, int resume,
                        const lumx_trace_opts *to, lumx_trace_dist *dist, void **handle);
void cli_mpi_trace_end(cli_state *st, void *handle, int ok, int verbose);

/* Command entry points. */
int cmd_info(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_cmp(int argc, char **argv);
int cmd_gen(int argc, char **argv);
int cmd_matmul(int argc, char **argv);
int cmd_transpose(int argc, char **argv);
void usage_transpose(FILE *f);
int cmd_add(int argc, char **argv);
void usage_add(FILE *f);
int cmd_sub(int argc, char **argv);
void usage_sub(FILE *f);
int cmd_mul(int argc, char **argv);
void usage_mul(FILE *f);
int cmd_div(int argc, char **argv);
void usage_div(FILE *f);
int cmd_scale(int argc, char **argv);
void usage_scale(FILE *f);
int cmd_lux(int argc, char **argv);
void usage_lux(FILE *f);
int cmd_comp(int argc, char **argv);
void usage_comp(FILE *f);
int cmd_sum(int argc, char **argv);
void usage_sum(FILE *f);
int cmd_mean(int argc, char **argv);
void usage_mean(FILE *f);
int cmd_max(int argc, char **argv);
void usage_max(FILE *f);
int cmd_min(int argc, char **argv);
void usage_min(FILE *f);
int cmd_slice(int argc, char **argv);
void usage_slice(FILE *f);
int cmd_concat(int argc, char **argv);
void usage_concat(FILE *f);
int cmd_timestep(int argc, char **argv);
int cmd_metrics(int argc, char **argv);
int cmd_weather(int argc, char **argv);
int cmd_shade(int argc, char **argv);
void usage_shade(FILE *f);
void usage_weather(FILE *f);
void usage_metrics(FILE *f);
void usage_timestep(FILE *f);

void usage_info(FILE *f);
void usage_convert(FILE *f);
void usage_cmp(FILE *f);
void usage_gen(FILE *f);
int cmd_sky(int argc, char **argv);
void usage_sky(FILE *f);
int cmd_bsdf(int argc, char **argv);
void usage_bsdf(FILE *f);
void usage_matmul(FILE *f);
int cmd_trace(int argc, char **argv);
void usage_trace(FILE *f);

int cmd_view(int argc, char **argv);
void usage_view(FILE *f);
int cmd_image(int argc, char **argv);
void usage_image(FILE *f);

#endif
