/* cli.c - the option parsing and I/O conventions every cg-* command shares. */
#include "cli.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifdef CG_HAVE_DRACO
#include "cg_draco.h"
#endif

static void vreport(const cli *c, const char *fmt, va_list ap) {
    fprintf(stderr, "%s: ", c->prog);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

void cli_error(const cli *c, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vreport(c, fmt, ap);
    va_end(ap);
}

int cli_usage_error(const cli *c, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vreport(c, fmt, ap);
    va_end(ap);
    fprintf(stderr, "Try '%s --help'.\n", c->prog);
    exit(CG_EXIT_USAGE);
}

int cli_parse_double(const char *s, double *out) {
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!*s || *end || errno) return -1;
    *out = v;
    return 0;
}

int cli_parse_uint(const char *s, unsigned long *out) {
    char *end;
    errno = 0;
    if (!*s || *s == '-') return -1;
    unsigned long v = strtoul(s, &end, 10);
    if (*end || errno) return -1;
    *out = v;
    return 0;
}

static const char *basename_of(const char *p) {
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

void cli_parse(cli *c, int argc, char **argv, cli_option_fn fn, void *user) {
    const char *usage = c->usage;
    memset(c, 0, sizeof *c);
    c->usage = usage;
    c->prog = basename_of(argv[0]);
    int only_files = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (only_files || a[0] != '-' || !strcmp(a, "-")) {
            if (c->ninputs == (int)(sizeof c->inputs / sizeof c->inputs[0]))
                cli_usage_error(c, "too many input files");
            c->inputs[c->ninputs++] = a;
            continue;
        }
        if (!strcmp(a, "--")) { only_files = 1; continue; }
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(c->usage, stdout);
            fputs("\nCommon options:\n"
                  "  -o FILE        write to FILE ('-' = stdout; default stdout)\n"
                  "  -f NAME        output format (ply, ply-ascii, ply-be, obj, stl, stl-ascii, off, glb, gltf)\n"
                  "  -i NAME        input format, when the bytes cannot tell\n"
                  "  --json         machine-readable output on stdout\n"
                  "  -q, --quiet    no progress or notes on stderr\n"
                  "  --force        allow -o to replace one of the input files\n"
                  "  -h, --help     this help\n"
                  "  --version      print the version\n"
                  "Exit codes: 0 ok, 1 defects found / target not met, 2 usage, 3 bad input, 4 output error.\n"
                  "See the manual page and cg(7).\n", stdout);
            exit(CG_EXIT_OK);
        }
        if (!strcmp(a, "--version")) {
            printf("%s (cg) %s\n", c->prog, CG_VERSION);
            exit(CG_EXIT_OK);
        }
        if (!strcmp(a, "--json")) { c->json = 1; continue; }
        if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) { c->quiet = 1; continue; }
        if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) { c->verbose = 1; continue; }
        if (!strcmp(a, "--force")) { c->force = 1; continue; }
        if (!strcmp(a, "-o") || !strcmp(a, "-f") || !strcmp(a, "-i")) {
            if (i + 1 >= argc) cli_usage_error(c, "option %s needs a value", a);
            const char *v = argv[++i];
            if (a[1] == 'o') c->output = v;
            else if (a[1] == 'f') c->format = v;
            else c->in_format = v;
            continue;
        }
        if (!strncmp(a, "--output=", 9)) { c->output = a + 9; continue; }
        if (!strncmp(a, "--format=", 9)) { c->format = a + 9; continue; }
        int used = fn ? fn(c, argc, argv, i, user) : 0;
        if (used < 0) exit(CG_EXIT_USAGE);
        if (used == 0) cli_usage_error(c, "unknown option '%s'", a);
        i += used - 1;
    }
    if (c->format && !cg_format_by_name(c->format))
        cli_usage_error(c, "unknown format '%s' (cg-convert --formats lists them)", c->format);
    if (c->in_format && !cg_format_by_name(c->in_format))
        cli_usage_error(c, "unknown input format '%s'", c->in_format);
    c->progress = !c->quiet && isatty(2);
}

cg_read_options cli_read_options(void) {
    cg_read_options o = {0};
#ifdef CG_HAVE_DRACO
    o.draco_decode = cg_draco_decode;
#endif
    return o;
}

int cli_read(const cli *c, const char *path, cg_mesh *m) {
    cg_error err = {0};
    cg_read_options ro = cli_read_options();
    if (!path) path = "-";
    if (!strcmp(path, "-") && isatty(0))
        cli_usage_error(c, "no input file given and stdin is a terminal");
    if (cg_read_file_opts(path, c->in_format, &ro, m, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_INPUT);
    }
    return 0;
}

int cli_write(const cli *c, const cg_mesh *m, const cg_write_options *opt) {
    cg_error err = {0};
    const char *out = c->output ? c->output : "-";
    if (!strcmp(out, "-") && !c->format && isatty(1))
        cli_usage_error(c, "refusing to write binary PLY to a terminal; use -o FILE or a pipe");
    struct stat so, si;
    if (strcmp(out, "-") && !c->force && stat(out, &so) == 0)
        for (int i = 0; i < c->ninputs; i++)
            if (strcmp(c->inputs[i], "-") && stat(c->inputs[i], &si) == 0 && si.st_dev == so.st_dev &&
                si.st_ino == so.st_ino) {
                cli_error(c, "%s: refusing to overwrite an input file (use --force)", out);
                exit(CG_EXIT_OUTPUT);
            }
    if (cg_write_file(m, out, c->format, opt, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_OUTPUT);
    }
    return 0;
}
