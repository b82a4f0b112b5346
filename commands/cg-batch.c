/* cg-batch - a pipeline of cg commands over every mesh of a folder tree, one
 * process group per input, faults isolated, resumable.  The scheduling is
 * lib/batch/cg_pipeline; this page names the outputs, keeps the resume
 * state and writes the log. */
#include "cli.h"
#include "cg_batch.h"
#include "cg_pipeline.h"
#include "cg_report.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char usage[] =
    "Usage: cg-batch 'cg-CMD [ARGS] | cg-CMD [ARGS]...' IN... -o OUTDIR/ [options]\n"
    "Runs the pipeline on every mesh of the inputs (files; folders walked\n"
    "recursively, mesh extensions only), one output per input under OUTDIR,\n"
    "the folder tree mirrored, named after the input with the output format's\n"
    "extension.  Each input runs as its own process group: a crash, a timeout,\n"
    "a memory limit or bad input stops that input only.  Outputs appear whole\n"
    "or not at all.  Exit 0 when every input succeeded, 1 when any failed.\n"
    "  -j N            inputs at a time (default: all cores)\n"
    "  --list FILE     also the inputs named in FILE, one per line\n"
    "  --timeout S     kill an input's pipeline after S seconds\n"
    "  --mem-limit SIZE  address space per stage (RLIMIT_AS), e.g. 2G\n"
    "  --resume        skip inputs whose output is there and was made from the\n"
    "                  same input bytes by the same pipeline (OUTDIR/.cg-batch/state.jsonl)\n"
    "  --log FILE      JSON lines, one per input\n"
    "  --defects       the log gets each ok input's defect counts before and after\n"
    "                  (the library's cg-check report, in worker processes)\n"
    "  -f FMT          output format (default ply)\n";

typedef struct args {
    unsigned long jobs;
    double timeout;
    uint64_t mem_limit;
    int resume, defects;
    const char *log, *list;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(s, "--resume")) return a->resume = 1, 1;
    if (!strcmp(s, "--defects")) return a->defects = 1, 1;
    int val = !strcmp(s, "-j") || !strcmp(s, "--jobs") || !strcmp(s, "--timeout") || !strcmp(s, "--mem-limit") ||
              !strcmp(s, "--log") || !strcmp(s, "--list");
    if (!val) return 0;
    if (!v) return cli_error(c, "option %s needs a value", s), -1;
    if (s[1] == 'j' || s[2] == 'j') {
        if (cli_parse_uint(v, &a->jobs) || !a->jobs || a->jobs > 64)
            return cli_error(c, "-j: expected 1..64, got '%s'", v), -1;
    } else if (!strcmp(s, "--timeout")) {
        if (cli_parse_double(v, &a->timeout) || !(a->timeout > 0))
            return cli_error(c, "--timeout: expected seconds, got '%s'", v), -1;
    } else if (!strcmp(s, "--mem-limit")) {
        if (cli_parse_size(v, &a->mem_limit)) return cli_error(c, "--mem-limit: expected a size like 2G, got '%s'", v), -1;
    } else if (!strcmp(s, "--log")) a->log = v;
    else a->list = v;
    return 2;
}

/* ---- the run's state ----------------------------------------------------- */

typedef struct state_entry { char *rel; uint64_t key, size; } state_entry;

typedef struct run {
    cli *c;
    args *a;
    const char *outdir;
    cg_batch_list in;     /* the inputs */
    char **rel;           /* each output's path under outdir */
    size_t rel_cap;
    char **out;           /* outdir/rel */
    uint64_t *key;        /* hash of the pipeline and the input's bytes */
    char **line;          /* the log line of each input */
    cg_out *slots;        /* the outputs in flight, one per worker */
    size_t *slot_of;
    int nslots;
    state_entry *st;      /* what earlier runs recorded, sorted by rel */
    size_t nst;
    FILE *state;          /* appended to as outputs land */
    uint64_t pipe_hash;
    size_t ndone, counts[6];
} run;

static volatile sig_atomic_t stop_sig;
static void on_stop(int sig) { stop_sig = sig; }

static int cmp_entry(const void *x, const void *y) {
    return strcmp(((const state_entry *)x)->rel, ((const state_entry *)y)->rel);
}

/* A JSON string, escaped, appended to buf. */
static void json_str(char *buf, size_t n, const char *s) {
    size_t L = strlen(buf);
    if (L + 2 >= n) return;
    buf[L++] = '"';
    for (; *s && L + 8 < n; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') buf[L++] = '\\', buf[L++] = (char)ch;
        else if (ch < 0x20) L += (size_t)snprintf(buf + L, n - L, "\\u%04x", ch);
        else buf[L++] = (char)ch;
    }
    buf[L++] = '"';
    buf[L] = 0;
}

/* The relative path in a state line: {"key": "..", "size": N, "output": "REL"}. */
static void load_state(run *R, const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return;
    char line[8192];
    size_t cap = 0;
    while (fgets(line, sizeof line, f)) {
        unsigned long long key, size;
        char *o = strstr(line, "\"output\": \"");
        if (sscanf(line, "{\"key\": \"%16llx\", \"size\": %llu", &key, &size) != 2 || !o) continue;
        o += 11;
        char *rel = malloc(strlen(o) + 1), *w = rel;
        if (!rel) break;
        for (; *o && *o != '"'; o++) *w++ = (*o == '\\' && o[1]) ? *++o : *o;
        *w = 0;
        if (*o != '"') { free(rel); continue; } /* a torn line */
        if (R->nst == cap) {
            cap = cap ? 2 * cap : 256;
            state_entry *e = realloc(R->st, cap * sizeof *e);
            if (!e) { free(rel); break; }
            R->st = e;
        }
        R->st[R->nst++] = (state_entry){rel, key, size};
    }
    fclose(f);
    qsort(R->st, R->nst, sizeof *R->st, cmp_entry);
}

static const state_entry *find_state(const run *R, const char *rel) {
    /* entries with equal rel may repeat; any with the right key will do */
    size_t lo = 0, hi = R->nst;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (strcmp(R->st[mid].rel, rel) < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo < R->nst && !strcmp(R->st[lo].rel, rel) ? &R->st[lo] : NULL;
}

static int mkdirs_for(const char *file) {
    char p[CG_OUT_PATH_MAX];
    snprintf(p, sizeof p, "%s", file);
    for (char *s = p + 1; *s; s++) {
        if (*s != '/') continue;
        *s = 0;
        if (mkdir(p, 0777) != 0 && errno != EEXIST) return -1;
        *s = '/';
    }
    return 0;
}

/* The folders under outdir that file's failure left empty go again (only
 * empty ones: rmdir refuses the others). */
static void unmake_dirs(const run *R, const char *file) {
    char p[CG_OUT_PATH_MAX];
    snprintf(p, sizeof p, "%s", file);
    size_t base = strlen(R->outdir);
    for (char *s = strrchr(p, '/'); s && (size_t)(s - p) > base; s = strrchr(p, '/')) {
        *s = 0;
        if (rmdir(p) != 0) break;
    }
}

static int begin(size_t i, void *ctx, cg_error *err) {
    run *R = ctx;
    if (cg_hash_file(R->in.paths[i], R->pipe_hash, &R->key[i], err) != CG_OK) return -3; /* unreadable */
    if (R->a->resume) {
        struct stat st;
        const state_entry *e = find_state(R, R->rel[i]);
        for (; e && e < R->st + R->nst && !strcmp(e->rel, R->rel[i]); e++)
            if (e->key == R->key[i] && stat(R->out[i], &st) == 0 && (uint64_t)st.st_size == e->size) return -1;
    }
    if (!R->c->force && cg_same_file(R->out[i], R->in.paths[i]))
        return cg_error_set(err, CG_ERR_IO, "%s: refusing to overwrite the input %s (use --force)", R->out[i], R->in.paths[i]), -2;
    if (mkdirs_for(R->out[i]) != 0)
        return cg_error_set(err, CG_ERR_IO, "%s: cannot create its folder: %s", R->out[i], strerror(errno)), -2;
    int k = 0;
    while (k < R->nslots && R->slots[k].path[0]) k++;
    if (k == R->nslots) return cg_error_set(err, CG_ERR_IO, "no free output slot"), -2;
    if (cli_out_begin(R->c, R->out[i], &R->slots[k], err) != CG_OK) {
        R->slots[k].path[0] = 0;
        return -2;
    }
    R->slot_of[i] = (size_t)k + 1;
    return fileno(R->slots[k].f);
}

static void end(size_t i, cg_job_result *r, void *ctx) {
    run *R = ctx;
    if (R->slot_of[i]) { /* its output is open */
        cg_out *o = &R->slots[R->slot_of[i] - 1];
        R->slot_of[i] = 0;
        if (r->status == CG_JOB_OK) {
            cg_error err = {0};
            struct stat st;
            int fd = fileno(o->f);
            uint64_t size = fstat(fd, &st) == 0 ? (uint64_t)st.st_size : 0;
            if (cli_out_end(o, &err) != CG_OK) {
                r->status = CG_JOB_FAILED, r->exit_code = 4;
                snprintf(r->message, sizeof r->message, "%s", err.msg);
            } else if (R->state) {
                char buf[CG_OUT_PATH_MAX + 128];
                snprintf(buf, sizeof buf, "{\"key\": \"%016llx\", \"size\": %llu, \"output\": ", (unsigned long long)R->key[i],
                         (unsigned long long)size);
                json_str(buf, sizeof buf, R->rel[i]);
                fprintf(R->state, "%s}\n", buf);
                fflush(R->state);
            }
        } else {
            cli_out_abort(o);
            unmake_dirs(R, R->out[i]);
        }
        o->path[0] = 0; /* the slot is free */
    }
    R->counts[r->status]++;
    R->ndone++;
    char buf[CG_OUT_PATH_MAX * 2 + 1024] = "{\"input\": ";
    json_str(buf, sizeof buf, R->in.paths[i]);
    strcat(buf, ", \"output\": ");
    json_str(buf, sizeof buf, R->out[i]);
    size_t L = strlen(buf);
    L += (size_t)snprintf(buf + L, sizeof buf - L, ", \"status\": \"%s\", \"exit\": ", cg_job_status_name(r->status));
    if (r->status == CG_JOB_FAILED || r->status == CG_JOB_OK) L += (size_t)snprintf(buf + L, sizeof buf - L, "%d", r->exit_code);
    else L += (size_t)snprintf(buf + L, sizeof buf - L, "null");
    if (r->status == CG_JOB_CRASHED || r->status == CG_JOB_TIMEOUT) L += (size_t)snprintf(buf + L, sizeof buf - L, ", \"signal\": %d", r->term_signal);
    else L += (size_t)snprintf(buf + L, sizeof buf - L, ", \"signal\": null");
    L += (size_t)snprintf(buf + L, sizeof buf - L, ", \"stage\": ");
    if (r->stage >= 0) snprintf(buf + L, sizeof buf - L, "%d", r->stage + 1);
    else snprintf(buf + L, sizeof buf - L, "null");
    strcat(buf, ", \"message\": ");
    json_str(buf, sizeof buf, r->message);
    L = strlen(buf);
    snprintf(buf + L, sizeof buf - L, ", \"seconds\": %.3f}", r->seconds);
    free(R->line[i]);
    R->line[i] = strdup(buf);
    if (r->status != CG_JOB_OK && r->status != CG_JOB_SKIPPED && r->status != CG_JOB_INTERRUPTED && !R->c->quiet) {
        cli_progress_end(R->c);
        fprintf(stderr, "%s: %s: %s: %s\n", R->c->prog, R->in.paths[i], cg_job_status_name(r->status), r->message);
    }
    char what[64];
    snprintf(what, sizeof what, "%zu/%zu", R->ndone, R->in.n);
    cli_progress(R->c, what, (double)R->ndone / (double)(R->in.n ? R->in.n : 1));
}

/* ---- defect counts before and after (--defects) ------------------------- */

enum { NDEF = 9 };
static const char *const def_names[NDEF] = {"boundary_edges", "nonmanifold_edges", "nonmanifold_vertices",
                                            "orientation_conflicts", "degenerate_faces", "duplicate_faces",
                                            "duplicate_vertices", "unreferenced_vertices", "components"};

static int count_defects(const cli *c, const char *path, uint64_t d[NDEF]) {
    cli q = *c;
    q.quiet = 1, q.in_format = NULL;
    cg_read_options ro = cli_read_options(&q);
    cg_mesh m;
    cg_report r = {0};
    cg_error err = {0};
    if (cg_read_file_opts(path, NULL, &ro, &m, &err) != CG_OK) return -1;
    cg_result rc = cg_report_compute(&m, NULL, &r, &err);
    cg_mesh_free(&m);
    if (rc != CG_OK) return -1;
    uint64_t v[NDEF] = {r.boundary_edges, r.nonmanifold_edges, r.nonmanifold_vertices, r.orientation_conflicts,
                        r.degenerate_faces, r.duplicate_faces, r.duplicate_vertices, r.unreferenced_vertices,
                        r.components};
    memcpy(d, v, sizeof v);
    cg_report_free(&r);
    return 0;
}

/* In a worker process (cg_batch): input "IN\nOUT", the two reports as
 * 2 x NDEF numbers. */
static int defects_job(const char *pair, size_t index, FILE *out, void *ctx) {
    (void)index;
    const char *nl = strchr(pair, '\n');
    char in[CG_OUT_PATH_MAX];
    snprintf(in, sizeof in, "%.*s", (int)(nl - pair), pair);
    uint64_t d[2 * NDEF];
    if (count_defects(ctx, in, d) || count_defects(ctx, nl + 1, d + NDEF)) return 3;
    fwrite(d, sizeof d, 1, out);
    return 0;
}

static void add_defects(run *R, const cg_job_result *res, int workers) {
    size_t n = R->in.n, m = 0;
    char **pairs = calloc(n ? n : 1, sizeof *pairs);
    size_t *idx = calloc(n ? n : 1, sizeof *idx);
    if (!pairs || !idx) { free(pairs), free(idx); return; }
    for (size_t i = 0; i < n; i++) {
        if (res[i].status != CG_JOB_OK) continue;
        size_t L = strlen(R->in.paths[i]) + strlen(R->out[i]) + 2;
        if (!(pairs[m] = malloc(L))) break;
        snprintf(pairs[m], L, "%s\n%s", R->in.paths[i], R->out[i]);
        idx[m++] = i;
    }
    cg_batch_result *br = calloc(m ? m : 1, sizeof *br);
    cg_error err = {0};
    cg_batch_options bo = {.workers = workers};
    if (br && m && cg_batch_run((const char *const *)pairs, m, defects_job, (void *)R->c, &bo, br, &err) == CG_OK) {
        for (size_t k = 0; k < m; k++) {
            uint64_t d[2 * NDEF];
            if (!br[k].exited || br[k].exit_code || br[k].output_len != sizeof d) continue;
            memcpy(d, br[k].output, sizeof d);
            char add[1024] = ", \"defects\": {";
            size_t L = strlen(add);
            for (int h = 0; h < 2; h++) {
                L += (size_t)snprintf(add + L, sizeof add - L, "%s\"%s\": {", h ? ", " : "", h ? "after" : "before");
                for (int q = 0; q < NDEF; q++)
                    L += (size_t)snprintf(add + L, sizeof add - L, "%s\"%s\": %llu", q ? ", " : "", def_names[q],
                                          (unsigned long long)d[h * NDEF + q]);
                L += (size_t)snprintf(add + L, sizeof add - L, "}");
            }
            snprintf(add + L, sizeof add - L, "}}");
            char *line = R->line[idx[k]];
            size_t ll = strlen(line);
            char *nl = malloc(ll + strlen(add) + 1);
            if (!nl) continue;
            memcpy(nl, line, ll - 1); /* without its closing brace */
            strcpy(nl + ll - 1, add);
            free(line);
            R->line[idx[k]] = nl;
        }
    } else if (m && !R->c->quiet) {
        cli_error(R->c, "--defects: %s", err.msg[0] ? err.msg : "out of memory");
    }
    if (br) cg_batch_results_free(br, m);
    for (size_t k = 0; k < m; k++) free(pairs[k]);
    free(br), free(pairs), free(idx);
}

/* ---- inputs and their outputs ------------------------------------------- */

/* Add an argument: a folder's meshes keep their path under it, a file its name. */
static void add_input(run *R, const char *arg, int from_list, const char *outreal) {
    cg_error err = {0};
    size_t first = R->in.n;
    struct stat st;
    int dir = stat(arg, &st) == 0 && S_ISDIR(st.st_mode);
    if (cg_batch_list_add(&R->in, arg, &err) != CG_OK) {
        cli_error(R->c, "%s", err.msg);
        exit(err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT);
    }
    if (R->in.n > R->rel_cap) {
        size_t nc = R->in.n * 2;
        char **q = realloc(R->rel, nc * sizeof *q);
        if (!q) cli_error(R->c, "out of memory"), exit(CG_EXIT_OUTPUT);
        R->rel = q, R->rel_cap = nc;
    }
    char *dreal = dir ? realpath(arg, NULL) : NULL;
    size_t dl = dreal ? strlen(dreal) : 0;
    /* an output folder inside this one: its files are not inputs */
    const char *skip = dreal && outreal && !strncmp(outreal, dreal, dl) && outreal[dl] == '/' ? outreal + dl + 1 : NULL;
    if (dreal && outreal && !strcmp(dreal, outreal)) {
        cli_error(R->c, "%s: the output folder is an input folder", R->outdir);
        exit(CG_EXIT_OUTPUT);
    }
    size_t al = strlen(arg);
    size_t w = first;
    for (size_t i = first; i < R->in.n; i++) {
        const char *p = R->in.paths[i], *rel;
        if (dir) {
            rel = p + al;
            while (*rel == '/') rel++;
        } else if (from_list && p[0] != '/' && !strstr(p, "..")) {
            rel = p;
            while (rel[0] == '.' && rel[1] == '/') rel += 2;
        } else {
            rel = strrchr(p, '/') ? strrchr(p, '/') + 1 : p;
        }
        if (skip && !strncmp(rel, skip, strlen(skip)) && rel[strlen(skip)] == '/') { free(R->in.paths[i]); continue; }
        R->in.paths[w] = R->in.paths[i];
        R->rel[w] = strdup(rel);
        w++;
    }
    R->in.n = w;
    free(dreal);
}

static void name_outputs(run *R, const char *ext) {
    for (size_t i = 0; i < R->in.n; i++) {
        const char *rel = R->rel[i];
        const char *b = strrchr(rel, '/');
        b = b ? b + 1 : rel;
        const char *dot = strrchr(b, '.');
        size_t stem = dot && dot != b ? (size_t)(dot - rel) : strlen(rel);
        size_t L = stem + strlen(ext) + 24;
        char *r = malloc(L);
        if (!r) { cli_error(R->c, "out of memory"); exit(CG_EXIT_OUTPUT); }
        snprintf(r, L, "%.*s.%s", (int)stem, rel, ext);
        /* two inputs with one name (a.obj, a.stl): the later gets -1, -2... */
        for (int k = 1;; k++) {
            int clash = 0;
            for (size_t j = 0; j < i && !clash; j++) clash = !strcmp(R->rel[j], r);
            if (!clash) break;
            snprintf(r, L, "%.*s-%d.%s", (int)stem, rel, k, ext);
        }
        free(R->rel[i]);
        R->rel[i] = r;
        size_t O = strlen(R->outdir) + strlen(r) + 2;
        if (!(R->out[i] = malloc(O))) { cli_error(R->c, "out of memory"); exit(CG_EXIT_OUTPUT); }
        snprintf(R->out[i], O, "%s%s%s", R->outdir, R->outdir[strlen(R->outdir) - 1] == '/' ? "" : "/", r);
    }
}

static void *xcalloc(const cli *c, size_t n, size_t s) {
    void *p = calloc(n ? n : 1, s);
    if (!p) cli_error(c, "out of memory"), exit(CG_EXIT_OUTPUT);
    return p;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a = {0};
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs < 1) cli_usage_error(&c, "give the pipeline, e.g. 'cg-repair | cg-simplify --ratio 0.5'");
    if (c.ninputs < 2 && !a.list) cli_usage_error(&c, "give the inputs (files, folders, or --list FILE)");
    if (!c.output || !strcmp(c.output, "-")) cli_usage_error(&c, "give the output folder: -o OUTDIR/");
    if (c.format && !cg_format_by_name(c.format)) cli_usage_error(&c, "-f %s: not a mesh format", c.format);
    double t0 = cli_now();

    /* the pipeline: cg commands beside this one */
    char exe[CG_OUT_PATH_MAX];
    ssize_t el = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (el <= 0) cli_error(&c, "/proc/self/exe: %s", strerror(errno)), exit(CG_EXIT_USAGE);
    exe[el] = 0;
    *strrchr(exe, '/') = 0;
    cg_pipeline p;
    cg_error err = {0};
    if (cg_pipeline_parse(&p, c.inputs[0], exe, &err) != CG_OK) cli_usage_error(&c, "%s", err.msg);
    if (c.format && (cg_pipeline_append(&p, "-f", &err) || cg_pipeline_append(&p, c.format, &err)))
        cli_error(&c, "%s", err.msg), exit(CG_EXIT_OUTPUT);
    if (!c.quiet && c.verbose) fprintf(stderr, "%s: pipeline: %s\n", c.prog, p.text);

    run R = {.c = &c, .a = &a, .outdir = c.output};
    R.pipe_hash = cg_hash_bytes(CG_HASH_INIT, p.text, strlen(p.text) + 1);
    cli_make_dir(&c, R.outdir);
    char *outreal = realpath(R.outdir, NULL);
    R.rel_cap = 256;
    R.rel = xcalloc(&c, R.rel_cap, sizeof *R.rel);
    /* inputs: positional ones, then the list's */
    size_t nlist = 0;
    char **listed = NULL;
    if (a.list) {
        FILE *f = fopen(a.list, "r");
        if (!f) cli_error(&c, "%s: %s", a.list, strerror(errno)), cli_unmake_dir(), exit(CG_EXIT_INPUT);
        char line[CG_OUT_PATH_MAX];
        size_t lc = 0;
        while (fgets(line, sizeof line, f)) {
            line[strcspn(line, "\r\n")] = 0;
            if (!line[0] || line[0] == '#') continue;
            if (nlist == lc) listed = realloc(listed, (lc = lc ? 2 * lc : 64) * sizeof *listed);
            if (!listed || !(listed[nlist++] = strdup(line))) cli_error(&c, "out of memory"), exit(CG_EXIT_OUTPUT);
        }
        fclose(f);
    }
    for (size_t k = 1; k < (size_t)c.ninputs + nlist; k++) {
        int from_list = k >= (size_t)c.ninputs;
        const char *arg = from_list ? listed[k - (size_t)c.ninputs] : c.inputs[k];
        add_input(&R, arg, from_list, outreal);
    }
    free(outreal);
    size_t n = R.in.n;
    R.out = xcalloc(&c, n, sizeof *R.out);
    R.key = xcalloc(&c, n, sizeof *R.key);
    R.line = xcalloc(&c, n, sizeof *R.line);
    R.slot_of = xcalloc(&c, n, sizeof *R.slot_of);
    char ext[16];
    name_outputs(&R, c.format ? cg_batch_output_ext("x", c.format, ext, sizeof ext) : "ply");

    /* the resume state: OUTDIR/.cg-batch/state.jsonl, a line per output made */
    char sp[CG_OUT_PATH_MAX];
    snprintf(sp, sizeof sp, "%s/.cg-batch", R.outdir);
    if (mkdir(sp, 0777) != 0 && errno != EEXIST) cli_error(&c, "%s: %s", sp, strerror(errno)), exit(CG_EXIT_OUTPUT);
    snprintf(sp, sizeof sp, "%s/.cg-batch/state.jsonl", R.outdir);
    if (a.resume) load_state(&R, sp);
    if (!(R.state = fopen(sp, "a"))) cli_error(&c, "%s: %s", sp, strerror(errno)), exit(CG_EXIT_OUTPUT);
    fcntl(fileno(R.state), F_SETFD, FD_CLOEXEC);
    cli_keep_dir();

    /* Ctrl-C, SIGTERM, SIGHUP: stop the jobs, drop their temporaries, log */
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t k = 0; k < 3; k++) {
        struct sigaction old, sa = {0};
        sa.sa_handler = on_stop;
        sigemptyset(&sa.sa_mask);
        if (sigaction(sigs[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN) continue;
        sigaction(sigs[k], &sa, NULL);
    }
    int nw = a.jobs ? (int)a.jobs : cg_batch_default_workers();
    R.nslots = nw;
    R.slots = xcalloc(&c, (size_t)nw, sizeof *R.slots);
    cg_job_result *res = xcalloc(&c, n, sizeof *res);
    cg_pipeline_options po = {.workers = nw, .timeout = a.timeout, .mem_limit = a.mem_limit, .stop = &stop_sig,
                              .begin = begin, .end = end, .ctx = &R};
    cg_result rr = cg_pipeline_run(&p, (const char *const *)R.in.paths, n, &po, res, &err);
    cli_progress_end(&c);
    fclose(R.state);
    if (rr != CG_OK) cli_error(&c, "%s", err.msg);

    if (a.defects && !stop_sig) add_defects(&R, res, nw);
    /* the log, in input order; inputs never started are logged too */
    size_t nint = 0;
    for (size_t i = 0; i < n; i++)
        if (!R.line[i]) {
            res[i] = (cg_job_result){.status = CG_JOB_INTERRUPTED, .stage = -1};
            snprintf(res[i].message, sizeof res[i].message, "not started");
            end(i, &res[i], &R);
        }
    for (size_t i = 0; i < n; i++) nint += res[i].status == CG_JOB_INTERRUPTED;
    int rc = CG_EXIT_OK;
    if (a.log) {
        cg_out lo;
        if (cli_out_begin(&c, a.log, &lo, &err) == CG_OK) {
            for (size_t i = 0; i < n; i++) fprintf(lo.f, "%s\n", R.line[i]);
            if (cli_out_end(&lo, &err) != CG_OK) cli_error(&c, "%s", err.msg), rc = CG_EXIT_OUTPUT;
        } else {
            cli_error(&c, "%s", err.msg), rc = CG_EXIT_OUTPUT;
        }
    }
    size_t nbad = R.counts[CG_JOB_FAILED] + R.counts[CG_JOB_CRASHED] + R.counts[CG_JOB_TIMEOUT] + nint;
    if (!c.quiet)
        fprintf(stderr, "%s: %zu inputs: %zu ok, %zu failed, %zu crashed, %zu timed out, %zu skipped, %zu interrupted, %.2f s\n",
                c.prog, n, R.counts[CG_JOB_OK], R.counts[CG_JOB_FAILED], R.counts[CG_JOB_CRASHED],
                R.counts[CG_JOB_TIMEOUT], R.counts[CG_JOB_SKIPPED], nint, cli_now() - t0);
    for (size_t i = 0; i < n; i++) free(R.line[i]), free(R.out[i]), free(R.rel[i]);
    cg_pipeline_free(&p);
    if (stop_sig) {
        /* die of the signal, as every cg command does (130, 143) */
        signal(stop_sig, SIG_DFL);
        raise(stop_sig);
    }
    if (rc == CG_EXIT_OK && (rr != CG_OK || nbad)) rc = rr != CG_OK ? CG_EXIT_OUTPUT : 1;
    return rc;
}
