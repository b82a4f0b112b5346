/* cli.c - the option parsing and I/O conventions every cg-* command shares. */
#include "cli.h"
#include "cg_geom.h"
#include "cg_obj_lines.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifdef CG_HAVE_DRACO
#include "cg_draco.h"
#endif
#ifdef CG_HAVE_OPENVDB
#include "cg_openvdb.h"
#endif
#ifdef CG_HAVE_CGAL_BRIDGE
#include "cg_cgal.h"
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

static void install_signal_handlers(void);
static void cli_check_output_early(const cli *c);

static const char *basename_of(const char *p) {
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* "-j2" and "--ratio=0.5": the value attached to an option that takes one,
 * as getopt accepts them.  Returns what fn returned for the split pair (1
 * when it took the value), 0 when the option is unknown either way. */
static int attached_value(cli *c, const char *a, cli_option_fn fn, void *user) {
    char name[128];
    const char *val;
    const char *eq = strchr(a, '=');
    if (a[1] == '-' && eq && (size_t)(eq - a) < sizeof name) {
        memcpy(name, a, (size_t)(eq - a));
        name[eq - a] = 0;
        val = eq + 1;
    } else if (a[1] != '-' && a[2]) {
        name[0] = '-', name[1] = a[1], name[2] = 0;
        val = a + 2;
    } else {
        return 0;
    }
    char *pair[3] = {name, (char *)val, NULL};
    int used = fn(c, 2, pair, 0, user);
    return used == 2 ? 1 : used < 0 ? -1 : 0;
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
                  "  -f NAME        output format (ply, ply-ascii, ply-be, obj, stl, stl-ascii, off, off-ext, glb, gltf, drc,\n"
                  "                 xyz)\n"
                  "  -i NAME        input format, when the bytes cannot tell\n"
                  "  --json         machine-readable output on stdout\n"
                  "  -q, --quiet    no progress or notes on stderr\n"
                  "  --force        allow -o to replace one of the input files\n"
                  "  --grid-name NAME  the grid of a .vdb file to read (default: the first float grid)\n"
                  "  -h, --help     this help\n"
                  "  --version      print the version\n"
                  "Exit codes: 0 ok, 1 defects found / target not met, 2 usage, 3 bad input, 4 output error\n"
                  "(also: -o names an input), 128+N killed by signal N (temporary files removed).\n"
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
        if (!strcmp(a, "--grid-name")) {
            if (i + 1 >= argc) cli_usage_error(c, "option --grid-name needs a value");
            c->grid = argv[++i];
            continue;
        }
        if (!strncmp(a, "--grid-name=", 12)) { c->grid = a + 12; continue; }
        if (!strncmp(a, "--output=", 9)) { c->output = a + 9; continue; }
        if (a[1] != '-' && a[2] && strchr("ofi", a[1])) { /* -oFILE, -fply */
            if (a[1] == 'o') c->output = a + 2;
            else if (a[1] == 'f') c->format = a + 2;
            else c->in_format = a + 2;
            continue;
        }
        if (!strncmp(a, "--format=", 9)) { c->format = a + 9; continue; }
        int used = fn ? fn(c, argc, argv, i, user) : 0;
        if (used == 0 && fn) used = attached_value(c, a, fn, user);
        if (used < 0) exit(CG_EXIT_USAGE);
        if (used == 0) cli_usage_error(c, "unknown option '%s'", a);
        i += used - 1;
    }
    if (c->format && !cg_format_by_name(c->format) && !cg_volume_format_by_name(c->format))
        cli_usage_error(c, "unknown format '%s' (cg-convert --formats lists them)", c->format);
    if (c->in_format && !cg_format_by_name(c->in_format))
        cli_usage_error(c, "unknown input format '%s'", c->in_format);
    c->progress = !c->quiet && isatty(2);
    install_signal_handlers();
    cli_check_output_early(c);
}

static void print_note(void *ctx, const char *msg) {
    const cli *c = ctx;
    if (!c->quiet) fprintf(stderr, "%s: note: %s\n", c->prog, msg);
}

cg_read_options cli_read_options(const cli *c) {
    cg_read_options o = {0};
#ifdef CG_HAVE_DRACO
    o.draco_decode = cg_draco_decode;
#endif
    o.note = print_note;
    o.note_ctx = (void *)c;
    return o;
}

/* ---- inputs ------------------------------------------------------------------ */

/* Stdin, read whole on first use and kept: it can be read only once, and a
 * command may look at it before it knows whether it holds a mesh or a
 * volume. */
static uint8_t *stdin_data;
static size_t stdin_size;
static int stdin_mapped, stdin_read;

static int is_stdin(const char *path) { return !path || !strcmp(path, "-"); }

/* The bytes of path: stdin's kept copy (*owned = 0) or the file's. */
static cg_result load_bytes(const cli *c, const char *path, uint8_t **data, size_t *size, int *mapped, int *owned,
                            cg_error *err) {
    if (!is_stdin(path)) {
        *owned = 1;
        return cg_file_load(path, data, size, mapped, err);
    }
    if (!stdin_read) {
        if (isatty(0)) cli_usage_error(c, "no input file given and stdin is a terminal");
        cg_result r = cg_file_load("-", &stdin_data, &stdin_size, &stdin_mapped, err);
        if (r != CG_OK) return r;
        stdin_read = 1;
    }
    *data = stdin_data, *size = stdin_size, *mapped = stdin_mapped, *owned = 0;
    return CG_OK;
}

static void release_bytes(uint8_t *data, size_t size, int mapped, int owned) {
    if (owned) cg_file_release(data, size, mapped);
}

static const char *source_name(const char *path) { return is_stdin(path) ? "<stdin>" : path; }

cg_result cli_load(const cli *c, const char *path, const cg_read_options *ro, cg_mesh *m, cg_error *err) {
    cg_read_options d = cli_read_options(c);
    if (!ro) ro = &d;
    if (!is_stdin(path)) return cg_read_file_opts(path, c->in_format, ro, m, err);
    uint8_t *data;
    size_t size;
    int mapped, owned;
    cg_mesh_init(m);
    cg_result r = load_bytes(c, path, &data, &size, &mapped, &owned, err);
    if (r != CG_OK) return r;
    r = cg_read_memory_opts(data, size, "<stdin>", c->in_format, ro, m, err);
    release_bytes(data, size, mapped, owned);
    return r;
}

int cli_read(const cli *c, const char *path, cg_mesh *m) {
    cg_error err = {0};
    if (cli_load(c, path, NULL, m, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_INPUT);
    }
    return 0;
}

cg_result cli_load_scene(const cli *c, const char *path, cg_sg *s, int *is_gltf, cg_error *err) {
    uint8_t *data;
    size_t size;
    int mapped, owned, g = 0;
    cg_sg_init(s);
    cg_result r = load_bytes(c, path, &data, &size, &mapped, &owned, err);
    if (r != CG_OK) return r;
    const char *name = source_name(path);
    cg_read_options ro = cli_read_options(c);
    if (c->in_format) g = !strcmp(c->in_format, "gltf") || !strcmp(c->in_format, "glb");
    else {
        const cg_format *pf = cg_format_probe(data, size);
        g = pf && (!strcmp(pf->name, "glb") || !strcmp(pf->name, "gltf"));
    }
    if (g) {
        r = cg_sg_read_gltf(data, size, name, &ro, s, err);
    } else {
        cg_mesh m;
        r = cg_read_memory_opts(data, size, name, c->in_format, &ro, &m, err);
        if (r == CG_OK) {
            char *label = cli_file_label(path);
            r = cg_sg_from_mesh(s, &m, label, err);
            free(label);
        }
        cg_mesh_free(&m);
    }
    release_bytes(data, size, mapped, owned);
    if (is_gltf) *is_gltf = g;
    return r;
}

int cli_read_scene(const cli *c, const char *path, cg_sg *s, int *is_gltf) {
    cg_error err = {0};
    if (cli_load_scene(c, path, s, is_gltf, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_INPUT);
    }
    return 0;
}

int cli_output_is_gltf(const cli *c) {
    const cg_format *f = c->format ? cg_format_by_name(c->format)
                                   : c->output && strcmp(c->output, "-") ? cg_format_by_path(c->output) : NULL;
    return f && (!strcmp(f->name, "glb") || !strcmp(f->name, "gltf"));
}

int cli_write_scene(const cli *c, const cg_sg *s, const cg_write_options *opt) {
    cg_error err = {0};
    if (!cli_output_is_gltf(c)) {
        cg_sg_instance *w;
        uint32_t n;
        cg_mesh m;
        if (cg_sg_walk(s, CG_SG_NONE, NULL, &w, &n, &err) != CG_OK ||
            cg_sg_flatten(s, w, n, 0, &m, &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            exit(err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT);
        }
        free(w);
        cli_write(c, &m, opt);
        cg_mesh_free(&m);
        return 0;
    }
    const cg_format *f = c->format ? cg_format_by_name(c->format) : cg_format_by_path(c->output);
    const char *out = c->output ? c->output : "-";
    cg_out o;
    cli_out_open(c, out, &o);
    cg_result r = cg_sg_write_gltf(s, o.f, opt, !strcmp(f->name, "glb"), &err);
    if (r != CG_OK) {
        cli_out_abort(&o);
        if (r == CG_ERR_IO) cli_error(c, "%s: %s", out, err.msg);
        else cli_error(c, "%s", err.msg);
        exit(CG_EXIT_OUTPUT);
    }
    if (cli_out_commit(c, &o) != CG_EXIT_OK) exit(CG_EXIT_OUTPUT);
    return 0;
}

cg_volume_read_options cli_volume_read_options(const cli *c) {
    cg_volume_read_options o = {0};
    o.grid = c->grid;
#ifdef CG_HAVE_OPENVDB
    o.vdb_read = cg_openvdb_read;
#endif
    return o;
}

cg_volume_write_options cli_volume_write_options(const cli *c) {
    (void)c;
    cg_volume_write_options o = {0};
#ifdef CG_HAVE_OPENVDB
    o.vdb_write = cg_openvdb_write;
#endif
    return o;
}

int cli_is_volume(const cli *c, const char *path) {
    uint8_t head[CG_VOLUME_SNIFF_LEN];
    if (is_stdin(path)) {
        uint8_t *data;
        size_t size;
        int mapped, owned;
        cg_error err = {0};
        if (load_bytes(c, path, &data, &size, &mapped, &owned, &err) != CG_OK) return 0;
        return cg_volume_sniff(data, size);
    }
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t n = fread(head, 1, sizeof head, f);
    fclose(f);
    return cg_volume_sniff(head, n);
}

cg_result cli_load_volume(const cli *c, const char *path, cg_volume *v, cg_error *err) {
    uint8_t *data;
    size_t size;
    int mapped, owned;
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
    cg_result r = load_bytes(c, path, &data, &size, &mapped, &owned, err);
    if (r != CG_OK) return r;
    cg_volume_read_options o = cli_volume_read_options(c);
    if (!is_stdin(path)) o.path = path; /* a header's data file lies beside it */
    r = cg_volume_read_any(data, size, source_name(path), &o, v, err);
    release_bytes(data, size, mapped, owned);
    return r;
}

int cli_read_volume(const cli *c, const char *path, cg_volume *v) {
    cg_error err = {0};
    if (cli_load_volume(c, path, v, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_INPUT);
    }
    return 0;
}

cg_result cli_load_any(const cli *c, const char *path, const cg_read_options *ro, cli_input *in, cg_error *err) {
    uint8_t *data;
    size_t size;
    int mapped, owned;
    memset(in, 0, sizeof *in);
    cg_mesh_init(&in->mesh);
    cg_volume_init(&in->vol, 1.0, 0.0f, CG_VOL_UNKNOWN);
    cg_result r = load_bytes(c, path, &data, &size, &mapped, &owned, err);
    if (r != CG_OK) return r;
    const char *name = source_name(path);
    if (!c->in_format && cg_volume_sniff(data, size)) {
        cg_volume_read_options o = cli_volume_read_options(c);
        if (!is_stdin(path)) o.path = path;
        in->is_volume = 1;
        r = cg_volume_read_any(data, size, name, &o, &in->vol, err);
    } else {
        cg_read_options d = cli_read_options(c);
        r = cg_read_memory_opts(data, size, name, c->in_format, ro ? ro : &d, &in->mesh, err);
    }
    release_bytes(data, size, mapped, owned);
    return r;
}

uint64_t cli_line_segments(const cli *c, const char *path) {
    uint8_t *data;
    size_t size;
    int mapped, owned;
    cg_error err = {0};
    if (load_bytes(c, path, &data, &size, &mapped, &owned, &err) != CG_OK) return 0;
    uint64_t n = cg_line_segments_count(data, size);
    release_bytes(data, size, mapped, owned);
    return n;
}

void cli_input_free(cli_input *in) {
    if (in->is_volume) cg_volume_free(&in->vol);
    else cg_mesh_free(&in->mesh);
}

/* ---- progress --------------------------------------------------------------- */

static double progress_last; /* when the line was last drawn */
static int progress_shown;

double cli_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void cli_progress(const cli *c, const char *what, double fraction) {
    if (!c->progress) return;
    double t = cli_now();
    /* at most ten redraws a second; a new step is drawn at once */
    if (progress_shown && t - progress_last < 0.1 && fraction > 0) return;
    progress_last = t;
    progress_shown = 1;
    if (fraction >= 0) fprintf(stderr, "\r%s: %s %3.0f%%\033[K", c->prog, what, 100 * (fraction > 1 ? 1 : fraction));
    else fprintf(stderr, "\r%s: %s\033[K", c->prog, what);
    fflush(stderr);
}

void cli_progress_end(const cli *c) {
    if (!c->progress || !progress_shown) return;
    fputs("\r\033[K", stderr);
    fflush(stderr);
    progress_shown = 0;
}

/* ---- outputs: refused over an input, removed on a signal ---------------- */

/* The outputs in flight, for the signal handler: it unlinks their temporary
 * files (fixed arrays inside cg_out, so reading them there is safe). */
enum { MAX_INFLIGHT = 80 };
static cg_out *volatile inflight[MAX_INFLIGHT];
static char made_dir[CG_OUT_PATH_MAX]; /* an output folder this run created */

static void on_fatal_signal(int sig) {
    for (int i = 0; i < MAX_INFLIGHT; i++) {
        cg_out *o = inflight[i];
        if (o && o->tmp[0]) unlink(o->tmp);
    }
    if (made_dir[0]) rmdir(made_dir); /* only when still empty */
    /* die of the signal itself, so the caller sees what happened (the shell
     * reports 128+sig: 130 for SIGINT, 141 for a broken pipe, 143 for SIGTERM) */
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_signal_handlers(void) {
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction old, sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_fatal_signal;
        sigemptyset(&sa.sa_mask);
        /* a signal ignored by our parent (nohup, a background job) stays ignored */
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sigs[i], &sa, NULL);
    }
}

static void track(cg_out *o, int on) {
    for (int i = 0; i < MAX_INFLIGHT; i++)
        if (on ? !inflight[i] : inflight[i] == o) {
            inflight[i] = on ? o : NULL;
            return;
        }
}

/* The input path names, or NULL when none is. */
static const char *input_named(const cli *c, const char *path) {
    if (c->force || !path || !strcmp(path, "-")) return NULL;
    struct stat so, si;
    if (stat(path, &so) != 0) return NULL;
    /* no input named: stdin is the input */
    int n = c->ninputs ? c->ninputs : 1;
    for (int i = 0; i < n; i++) {
        const char *in = c->ninputs ? c->inputs[i] : "-";
        int same = strcmp(in, "-") ? cg_same_file(path, in)
                                   : fstat(0, &si) == 0 && S_ISREG(si.st_mode) && si.st_dev == so.st_dev &&
                                         si.st_ino == so.st_ino;
        if (same) return strcmp(in, "-") ? in : "on stdin";
    }
    return NULL;
}

void cli_check_output(const cli *c, const char *path) {
    const char *in = input_named(c, path);
    if (in) {
        cli_error(c, "%s: refusing to overwrite the input %s (use --force)", path, in);
        exit(CG_EXIT_OUTPUT);
    }
}

/* Refuse before any work is done (cli_out_open checks again). */
static void cli_check_output_early(const cli *c) { cli_check_output(c, c->output); }

cg_result cli_out_begin(const cli *c, const char *path, cg_out *o, cg_error *err) {
    const char *in = input_named(c, path);
    if (in) return cg_error_set(err, CG_ERR_IO, "%s: refusing to overwrite the input %s (use --force)", path, in);
    /* registered first, so no signal falls between creating the file and
     * knowing its name (the name is complete before the file exists) */
    memset(o, 0, sizeof *o);
    track(o, 1);
    cg_result r = cg_out_open(o, path, err);
    if (r != CG_OK) track(o, 0);
    return r;
}

cg_result cli_out_end(cg_out *o, cg_error *err) {
    cg_result r = cg_out_commit(o, err);
    track(o, 0);
    return r;
}

void cli_out_open(const cli *c, const char *path, cg_out *o) {
    cg_error err = {0};
    if (cli_out_begin(c, path, o, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_OUTPUT);
    }
}

int cli_out_commit(const cli *c, cg_out *o) {
    cg_error err = {0};
    if (cli_out_end(o, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        return CG_EXIT_OUTPUT;
    }
    return CG_EXIT_OK;
}

void cli_out_abort(cg_out *o) {
    cg_out_abort(o);
    track(o, 0);
}

int cli_make_dir(const cli *c, const char *path) {
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) return 0;
        cli_error(c, "%s: exists and is not a folder", path);
        exit(CG_EXIT_OUTPUT);
    }
    if (strlen(path) >= sizeof made_dir || mkdir(path, 0777) != 0) {
        cli_error(c, "%s: cannot create the folder: %s", path, errno ? strerror(errno) : "name too long");
        exit(CG_EXIT_OUTPUT);
    }
    memcpy(made_dir, path, strlen(path) + 1);
    return 1;
}

void cli_unmake_dir(void) {
    if (made_dir[0]) rmdir(made_dir);
    made_dir[0] = 0;
}

void cli_keep_dir(void) { made_dir[0] = 0; }

cg_write_options cli_write_options(const cli *c) {
    (void)c;
    cg_write_options o = {0};
#ifdef CG_HAVE_DRACO
    o.draco_encode = cg_draco_encode;
#endif
    return o;
}

int cli_write(const cli *c, const cg_mesh *m, const cg_write_options *opt) {
    cg_error err = {0};
    if (c->format && !cg_format_by_name(c->format))
        cli_usage_error(c, "'%s' is a volume format; %s writes meshes", c->format, c->prog);
    const char *out = c->output ? c->output : "-";
    cg_write_options wo = cli_write_options(c);
    if (opt) {
        cg_draco_encode_fn enc = wo.draco_encode;
        wo = *opt;
        if (!wo.draco_encode) wo.draco_encode = enc;
    }
    opt = &wo;
    /* Draco output without the bridge is a usage error, said before anything is made */
    const cg_format *f = c->format ? cg_format_by_name(c->format) : strcmp(out, "-") ? cg_format_by_path(out) : NULL;
    if (!opt->draco_encode && ((f && f->write == cg_write_drc) || opt->draco))
        cli_usage_error(c, "%s: Draco output needs the Draco bridge (cg built without it: apt-get install libdraco-dev "
                        "and rebuild)", strcmp(out, "-") ? out : "<stdout>");
    if (!strcmp(out, "-") && !c->format && isatty(1))
        cli_usage_error(c, "refusing to write binary PLY to a terminal; use -o FILE or a pipe");
    cg_out o;
    cli_out_open(c, out, &o);
    if (cg_write_out(m, &o, c->format, opt, &err) != CG_OK) {
        cli_out_abort(&o);
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_OUTPUT);
    }
    if (cli_out_commit(c, &o) != CG_EXIT_OK) exit(CG_EXIT_OUTPUT);
    return 0;
}

int cli_write_volume(const cli *c, const cg_volume *v) {
    cg_error err = {0};
    const char *out = c->output ? c->output : "-";
    if (!strcmp(out, "-") && isatty(1))
        cli_usage_error(c, "refusing to write a binary volume to a terminal; use -o FILE or a pipe");
    /* a bad -f or extension fails before any file is made */
    const char *fmt = c->format && cg_volume_format_by_name(c->format) ? c->format : NULL;
    if (c->format && !fmt) cli_usage_error(c, "'%s' is a mesh format; a volume is written as cgv or vdb", c->format);
    if (!fmt && strcmp(out, "-") && !cg_volume_format_by_path(out)) {
        cli_error(c, "%s: cannot tell the volume format from the extension; use -f cgv or -f vdb", out);
        exit(CG_EXIT_OUTPUT);
    }
    cg_volume_write_options vo = cli_volume_write_options(c);
    cg_out o;
    cli_out_open(c, out, &o);
    if (cg_volume_write_out(v, &o, fmt, &vo, &err) != CG_OK) {
        cli_out_abort(&o);
        cli_error(c, "%s", err.msg);
        exit(CG_EXIT_OUTPUT);
    }
    if (cli_out_commit(c, &o) != CG_EXIT_OK) exit(CG_EXIT_OUTPUT);
    return 0;
}

/* A byte count: a positive number with an optional K, M, G or T (powers
 * of 1024) and an optional B, as --max-memory takes it. */
int cli_parse_size(const char *s, uint64_t *out) {
    char *end;
    double d = strtod(s, &end);
    if (end == s || !(d > 0)) return -1;
    double mul = 1;
    if (*end == 'K' || *end == 'k') mul = 1024.0, end++;
    else if (*end == 'M' || *end == 'm') mul = 1048576.0, end++;
    else if (*end == 'G' || *end == 'g') mul = 1073741824.0, end++;
    else if (*end == 'T' || *end == 't') mul = 1099511627776.0, end++;
    if (*end == 'B' || *end == 'b') end++;
    if (*end || d * mul > 1.8e19) return -1;
    *out = (uint64_t)(d * mul);
    return 0;
}

int cli_grid_option(cli *c, const char *s, const char *v, cli_grid_args *g) {
    unsigned long u;
    if (!strcmp(s, "--resolution") || !strcmp(s, "--threads")) {
        if (cli_parse_uint(v, &u) || u == 0 || u > 1000000)
            return cli_error(c, "%s: expected a positive integer, got '%s'", s, v), -1;
        if (s[2] == 'r') g->resolution = u;
        else g->threads = (unsigned)(u > 64 ? 64 : u);
        return 2;
    }
    if (!strcmp(s, "--max-memory")) {
        if (cli_parse_size(v, &g->max_memory)) return cli_error(c, "--max-memory: expected a size like 8G, got '%s'", v), -1;
        return 2;
    }
    return 0;
}

double cli_mesh_longest_side(const cg_mesh *m, double side[3]) {
    float lo[3], hi[3];
    cg_mesh_bbox(m, lo, hi); /* finite vertices; 0 when none */
    double L = 0;
    for (int k = 0; k < 3; k++) {
        double d = (double)hi[k] - lo[k];
        if (d > L) L = d;
        if (side) side[k] = d;
    }
    return L;
}

#ifdef CG_HAVE_CGAL_BRIDGE
static cg_result si_count(const cg_mesh *m, uint64_t *pairs, cg_error *err) {
    return cg_cgal_self_intersections(m, 0, pairs, NULL, err);
}
static cg_result si_resolve(cg_mesh *m, uint64_t *pairs_after, cg_error *err) {
    return cg_cgal_resolve_self_intersections(m, pairs_after, err);
}
static cg_result si_pairs(const cg_mesh *m, cg_index_list *pairs, cg_error *err) {
    uint64_t n = 0;
    return cg_cgal_self_intersections(m, 0, &n, pairs, err);
}
static const cg_selfint_hooks si_hooks = {si_count, si_resolve, si_pairs, cg_cgal_union_components,
                                          cg_cgal_winding_union};
#endif

const cg_selfint_hooks *cli_selfint_hooks(void) {
#ifdef CG_HAVE_CGAL_BRIDGE
    return &si_hooks;
#else
    return NULL;
#endif
}

char *cli_file_label(const char *path) {
    if (!strcmp(path, "-")) path = "stdin";
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    const char *dot = strrchr(b, '.');
    size_t n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
    char *s = malloc(n + 1);
    if (s) memcpy(s, b, n), s[n] = 0;
    return s;
}

#ifdef CG_HAVE_CGAL_BRIDGE
static const cg_csg_hooks csg_hooks = {cg_cgal_csg_cut, cg_cgal_csg_winding, cg_cgal_csg_free};
#endif

const cg_csg_hooks *cli_csg_hooks(void) {
#ifdef CG_HAVE_CGAL_BRIDGE
    return &csg_hooks;
#else
    return NULL;
#endif
}
