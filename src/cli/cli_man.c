/* SPDX-License-Identifier: MIT */
/*
 * `lumx help CMD`: the manual page man/lumx-CMD.1, built into the binary
 * (man/man2c.sh makes man_pages.c from the pages) and rendered here as plain
 * text, so that the page and the help are one text.
 *
 * The renderer knows the subset of man(7) the pages are written in:
 * .TH .SH .SS .PP/.LP/.P .TP .IP .RS .RE .B .I and the six alternating font
 * requests, .br .sp .nf .fi .EX .EE, comments; inline \f fonts (dropped:
 * plain text), \- \. \e \& \~ "\ " \| \c and the \(xx characters of the table
 * below.  Filled text is wrapped at WIDTH columns; section bodies are
 * indented by 7 as man(1) does.  Anything outside the subset is an error
 * (tests/doc/examples.sh renders every page, so a page cannot use it).
 */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define WIDTH 78
#define NBSP '\001' /* a space that does not break a line */

typedef struct {
    const char *name, *text;
} special;

static const special specials[] = {
    {"em", "\xe2\x80\x94"}, {"en", "\xe2\x80\x93"}, {"mu", "\xc3\x97"},  {"md", "\xc2\xb7"},
    {"mi", "\xe2\x88\x92"}, {"S2", "\xc2\xb2"},     {"S3", "\xc2\xb3"},  {"lq", "\xe2\x80\x9c"},
    {"rq", "\xe2\x80\x9d"}, {"dq", "\""},           {"aq", "'"},         {"de", "\xc2\xb0"},
    {"+-", "\xc2\xb1"},     {"<=", "\xe2\x89\xa4"}, {">=", "\xe2\x89\xa5"}, {"ap", "~"},
    {"bu", "\xe2\x80\xa2"}, {"->", "\xe2\x86\x92"}, {"*a", "\xce\xb1"},  {"*b", "\xce\xb2"},
    {"*g", "\xce\xb3"},     {"*D", "\xce\x94"},     {"*h", "\xce\xb8"},  {"*l", "\xce\xbb"},
    {"*m", "\xce\xbc"},     {"*p", "\xcf\x80"},     {"*r", "\xcf\x81"},  {"*s", "\xcf\x83"},
    {"*t", "\xcf\x84"},     {"*W", "\xce\xa9"},     {"*w", "\xcf\x89"},  {"*L", "\xce\x9b"},
    {"*e", "\xce\xb5"},     {"*z", "\xce\xb6"},     {"sc", "\xc2\xa7"},  {"*S", "\xce\xa3"},
};

typedef struct {
    FILE *out;
    const char *page; /* for errors */
    int line;
    char word[1024];
    size_t wlen;
    int col;      /* columns used on the current output line */
    int indent;   /* of filled text */
    int base;     /* section body indent (7, plus .RS) */
    int rs[8], nrs;
    int nofill;
    int tag;      /* .TP: the next text line is the tag */
    int tp_in;    /* .TP: the body indent after the tag */
    int pending;  /* a blank line is due before the next text */
    int err;
    int started; /* anything written yet */
} rnd;

static int fail(rnd *r, const char *what, const char *at)
{
    if (!r->err)
        fprintf(stderr, "lumx help: %s line %d: %s: \"%.8s\"\n", r->page, r->line, what, at);
    r->err = 1;
    return -1;
}

/* UTF-8 characters of a string (for the columns it takes). */
static int cols_of(const char *s, size_t n)
{
    int c = 0;
    for (size_t i = 0; i < n; i++)
        c += ((unsigned char)s[i] & 0xc0) != 0x80;
    return c;
}

static void put_text(rnd *r, const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++)
        fputc(s[i] == NBSP ? ' ' : s[i], r->out);
    r->col += cols_of(s, n);
}

static void newline(rnd *r)
{
    if (r->col > 0)
        fputc('\n', r->out);
    r->col = 0;
}

static void blank(rnd *r)
{
    newline(r);
    r->pending = 1;
}

static void start_line(rnd *r, int indent)
{
    if (r->pending && r->started)
        fputc('\n', r->out);
    r->pending = 0;
    r->started = 1;
    for (int i = 0; i < indent; i++)
        fputc(' ', r->out);
    r->col = indent;
}

/* A word of filled text: on this line if it fits, else on the next. */
static void flush_word(rnd *r)
{
    if (!r->wlen)
        return;
    int w = cols_of(r->word, r->wlen);
    if (r->col == 0)
        start_line(r, r->indent);
    else if (r->col + 1 + w > WIDTH) {
        newline(r);
        start_line(r, r->indent);
    } else {
        fputc(' ', r->out);
        r->col++;
    }
    put_text(r, r->word, r->wlen);
    r->wlen = 0;
}

static void add_char(rnd *r, const char *s, size_t n)
{
    if (r->wlen + n < sizeof r->word) {
        memcpy(r->word + r->wlen, s, n);
        r->wlen += n;
    }
}

/* Inline escapes of s into the renderer: words for filled text, the whole
 * line (spaces kept) for no-fill text. */
static void text(rnd *r, const char *s, char *line, size_t *llen, size_t cap)
{
    for (const char *p = s; *p && !r->err; p++) {
        char buf[8];
        const char *t = buf;
        size_t n = 1;
        buf[0] = *p;
        if (*p == '\\') {
            p++;
            switch (*p) {
            case '-': buf[0] = '-'; break;
            case '.': buf[0] = '.'; break;
            case 'e': buf[0] = '\\'; break;
            case '&':
            case '|':
            case 'c': n = 0; break;
            case '~':
            case ' ': buf[0] = NBSP; break;
            case '"': return; /* a comment to the end of the line */
            case 'f':
                if (p[1] != 'B' && p[1] != 'I' && p[1] != 'R' && p[1] != 'P') {
                    fail(r, "a font escape outside the subset", p - 1);
                    return;
                }
                p++;
                n = 0;
                break;
            case '(': {
                if (!p[1] || !p[2]) {
                    fail(r, "a \\( escape cut short", p - 1);
                    return;
                }
                size_t k;
                for (k = 0; k < sizeof specials / sizeof *specials; k++)
                    if (p[1] == specials[k].name[0] && p[2] == specials[k].name[1])
                        break;
                if (k == sizeof specials / sizeof *specials) {
                    fail(r, "a \\( character outside the subset", p - 1);
                    return;
                }
                t = specials[k].text;
                n = strlen(t);
                p += 2;
                break;
            }
            default: fail(r, "an escape outside the subset", p - 1); return;
            }
        }
        if (line) {
            if (*llen + n < cap) {
                memcpy(line + *llen, t, n);
                *llen += n;
            }
        } else if (n == 1 && (t[0] == ' ' || t[0] == '\t')) {
            flush_word(r);
        } else {
            add_char(r, t, n);
        }
    }
}

static void fill_text(rnd *r, const char *s)
{
    if (r->tag) {
        /* the tag of .TP: at the paragraph's indent; the body after it on the
         * same line when the tag is short, else on the next */
        char line[1024];
        size_t n = 0;
        text(r, s, line, &n, sizeof line);
        newline(r);
        start_line(r, r->base);
        put_text(r, line, n);
        r->indent = r->base + r->tp_in;
        if (r->col + 1 < r->indent) {
            while (r->col < r->indent - 1) {
                fputc(' ', r->out);
                r->col++;
            }
        } else {
            newline(r);
        }
        r->tag = 0;
        return;
    }
    if (r->nofill) {
        char line[2048];
        size_t n = 0;
        text(r, s, line, &n, sizeof line);
        newline(r);
        start_line(r, r->indent);
        put_text(r, line, n);
        newline(r);
        return;
    }
    text(r, s, NULL, NULL, 0);
    flush_word(r);
}

/* The arguments of a request: words, "quoted words" kept whole. */
static int split_args(char *s, char **av, int max)
{
    int n = 0;
    while (*s && n < max) {
        while (*s == ' ' || *s == '\t')
            s++;
        if (!*s)
            break;
        if (*s == '"') {
            av[n++] = ++s;
            while (*s && !(*s == '"' && s[1] != '"'))
                s++;
        } else {
            av[n++] = s;
            while (*s && *s != ' ' && *s != '\t') {
                if (*s == '\\' && s[1]) /* an escape (\  included) stays in the word */
                    s++;
                s++;
            }
        }
        if (*s)
            *s++ = 0;
    }
    return n;
}

static void section(rnd *r, const char *title, int sub)
{
    flush_word(r);
    newline(r);
    r->pending = 1;
    r->nrs = 0;
    r->base = 7;
    r->indent = sub ? 3 : 0;
    text(r, title, NULL, NULL, 0);
    flush_word(r);
    newline(r);
    r->indent = r->base;
    r->pending = 0;
}

static void request(rnd *r, char *s)
{
    char *av[16];
    char name[8] = {0};
    size_t k = 0;
    while (s[k] && s[k] != ' ' && s[k] != '\t' && k < sizeof name - 1) {
        name[k] = s[k];
        k++;
    }
    int ac = split_args(s + k, av, 16);
    if (!strcmp(name, "\\\"") || name[0] == 0)
        return;
    if (!strcmp(name, "TH"))
        return;
    if (!strcmp(name, "SH") || !strcmp(name, "SS")) {
        char t[256] = "";
        for (int i = 0; i < ac; i++) {
            strncat(t, i ? " " : "", sizeof t - strlen(t) - 1);
            strncat(t, av[i], sizeof t - strlen(t) - 1);
        }
        section(r, t, name[1] == 'S');
        return;
    }
    if (!strcmp(name, "PP") || !strcmp(name, "LP") || !strcmp(name, "P")) {
        flush_word(r);
        blank(r);
        r->indent = r->base;
        return;
    }
    if (!strcmp(name, "TP") || !strcmp(name, "IP")) {
        flush_word(r);
        blank(r);
        int in = 7;
        const char *w = name[0] == 'T' ? (ac ? av[0] : NULL) : (ac > 1 ? av[1] : NULL);
        if (w)
            in = atoi(w) > 0 ? atoi(w) : 7;
        r->tp_in = in;
        if (name[0] == 'T') {
            r->tag = 1;
        } else if (ac && av[0][0]) {
            r->tag = 1;
            fill_text(r, av[0]);
        } else {
            r->indent = r->base + in;
        }
        return;
    }
    if (!strcmp(name, "RS")) {
        flush_word(r);
        newline(r);
        if (r->nrs < 8)
            r->rs[r->nrs++] = r->base;
        r->base = r->indent + (ac ? atoi(av[0]) : 7);
        r->indent = r->base;
        return;
    }
    if (!strcmp(name, "RE")) {
        flush_word(r);
        newline(r);
        if (r->nrs)
            r->base = r->rs[--r->nrs];
        r->indent = r->base;
        return;
    }
    if (!strcmp(name, "br")) {
        flush_word(r);
        newline(r);
        return;
    }
    if (!strcmp(name, "sp")) {
        flush_word(r);
        blank(r);
        return;
    }
    if (!strcmp(name, "nf") || !strcmp(name, "EX")) {
        flush_word(r);
        newline(r);
        r->nofill = 1;
        return;
    }
    if (!strcmp(name, "fi") || !strcmp(name, "EE")) {
        r->nofill = 0;
        return;
    }
    /* font requests: .B and .I join their arguments with spaces, the
     * alternating ones (.BR .IR ...) without */
    static const char *fonts[] = {"B", "I", "BR", "RB", "IR", "RI", "BI", "IB", "SM", "SB"};
    for (size_t f = 0; f < sizeof fonts / sizeof *fonts; f++) {
        if (strcmp(name, fonts[f]))
            continue;
        char t[2048] = "";
        int alt = strlen(name) == 2 && strcmp(name, "SM") && strcmp(name, "SB");
        for (int i = 0; i < ac; i++) {
            if (i && !alt)
                strncat(t, " ", sizeof t - strlen(t) - 1);
            strncat(t, av[i], sizeof t - strlen(t) - 1);
        }
        fill_text(r, t);
        return;
    }
    fail(r, "a request outside the subset", s - 1);
}

int cli_man_render(const char *page, const char *roff, FILE *out)
{
    rnd r;
    memset(&r, 0, sizeof r);
    r.out = out;
    r.page = page;
    r.base = r.indent = 7;
    const char *p = roff;
    while (*p && !r.err) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        char line[4096];
        if (n >= sizeof line)
            n = sizeof line - 1;
        memcpy(line, p, n);
        line[n] = 0;
        r.line++;
        if (line[0] == '.' || line[0] == '\'')
            request(&r, line + 1);
        else if (n == 0 && !r.nofill) {
            flush_word(&r);
            blank(&r);
        } else
            fill_text(&r, line);
        p = e ? e + 1 : p + n;
    }
    flush_word(&r);
    newline(&r);
    return r.err ? -1 : 0;
}

const char *cli_man_find(const char *name)
{
    for (size_t i = 0; i < cli_nman_pages; i++)
        if (!strcmp(cli_man_pages[i].name, name))
            return cli_man_pages[i].roff;
    return NULL;
}
