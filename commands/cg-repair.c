/* cg-repair - make meshes consistently oriented closed 2-manifolds, one file
 * or many.  Batch mode runs each file in its own worker process (cg_batch, two
 * at a time by default), so a crash or error in one file never stops the others. */
#include "cli.h"
#include "cg_verdict.h"
#include "cg_batch.h"
#include "cg_repair.h"
#include "cg_repair_json.h"
#include "cg_report.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#if defined(CG_HAVE_CGAL_BRIDGE) && defined(__has_include)
#if __has_include("cg_cgal.h")
#include "cg_cgal.h"
#define HAVE_CGAL 1
#endif
#endif
#ifndef HAVE_CGAL
#define HAVE_CGAL 0
#endif

static const char usage[] =
    "Usage: cg-repair [options] [FILE] [-o OUT]\n"
    "       cg-repair [options] -o OUTDIR/ FILE|DIR...\n"
    "Repair a mesh into a consistently oriented 2-manifold, closed wherever the\n"
    "input describes a solid: weld, remove degenerate and duplicate faces and\n"
    "unreferenced vertices, orient, split non-manifold elements, remove small\n"
    "components, turn closed parts outward, fill holes, resolve\n"
    "self-intersections (CGAL bridge).  Output is triangles; binary PLY on\n"
    "stdout by default.  With several inputs, a directory input, or -o naming\n"
    "a directory (ending in / or existing), repairs every file into OUTDIR,\n"
    "never touching the originals, and prints a summary table.\n"
    "Steps:\n"
    "  --no-weld --no-weld-tol --no-degenerate --no-duplicates --no-unreferenced\n"
    "  --no-orient --no-outward --no-split --no-small --no-fill --no-self-intersections\n"
    "  --weld-tol X             tolerance weld, fraction of the bbox diagonal (default 1e-5)\n"
    "  --max-hole N             leave holes of more than N boundary edges open\n"
    "  --fill-engine ours|cgal  hole filler (default ours)\n"
    "  --min-component-faces N  remove components of fewer faces\n"
    "  --min-component-area F   remove components below F of the total area\n"
    "  --min-component-volume F remove components below F of the total volume\n"
    "  --keep-largest           keep only the largest component\n"
    "Output:\n"
    "  --closed                 exit 1 when a result is not closed, manifold and oriented\n"
    "  --report                 table of defects before/after and of each step on stderr\n"
    "  --json                   the same as JSON on stdout (one line per file in batch mode)\n"
    "  -j N                     batch: N worker processes (default 2)\n";

typedef struct opts {
    cg_repair_options ro;
    int closed, report, jobs, fill_cgal;
} opts;

static int opt_fn(cli *c, int argc, char **argv, int i, void *user) {
    opts *o = user;
    const char *a = argv[i];
    static const struct { const char *name; size_t off; } flags[] = {
        {"--no-weld", offsetof(cg_repair_options, no_weld)},
        {"--no-weld-tol", offsetof(cg_repair_options, no_weld_tol)},
        {"--no-degenerate", offsetof(cg_repair_options, no_degenerate)},
        {"--no-duplicates", offsetof(cg_repair_options, no_duplicates)},
        {"--no-unreferenced", offsetof(cg_repair_options, no_unreferenced)},
        {"--no-orient", offsetof(cg_repair_options, no_orient)},
        {"--no-outward", offsetof(cg_repair_options, no_outward)},
        {"--no-split", offsetof(cg_repair_options, no_split)},
        {"--no-fill", offsetof(cg_repair_options, no_fill)},
        {"--no-small", offsetof(cg_repair_options, no_small)},
        {"--no-self-intersections", offsetof(cg_repair_options, no_selfint)},
        {"--keep-largest", offsetof(cg_repair_options, keep_largest)},
    };
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++)
        if (!strcmp(a, flags[k].name)) {
            *(int *)((char *)&o->ro + flags[k].off) = 1;
            return 1;
        }
    if (!strcmp(a, "--closed")) { o->closed = 1; return 1; }
    if (!strcmp(a, "--report")) { o->report = 1; return 1; }
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    int needs = !strcmp(a, "--weld-tol") || !strcmp(a, "--max-hole") || !strcmp(a, "--fill-engine") ||
                !strcmp(a, "--min-component-faces") || !strcmp(a, "--min-component-area") ||
                !strcmp(a, "--min-component-volume") || !strcmp(a, "-j");
    if (!needs) return 0;
    if (!v) { cli_usage_error(c, "option %s needs a value", a); return -1; }
    double d;
    unsigned long u;
    if (!strcmp(a, "--weld-tol")) {
        if (cli_parse_double(v, &d) || !(d >= 0) || d > 1) { cli_usage_error(c, "--weld-tol: bad value '%s'", v); return -1; }
        if (d == 0) o->ro.no_weld_tol = 1;
        o->ro.weld_tol = d;
    } else if (!strcmp(a, "--max-hole")) {
        if (cli_parse_uint(v, &u) || u > UINT32_MAX) { cli_usage_error(c, "--max-hole: bad value '%s'", v); return -1; }
        o->ro.max_hole_edges = (uint32_t)u;
    } else if (!strcmp(a, "--min-component-faces")) {
        if (cli_parse_uint(v, &u) || u > UINT32_MAX) { cli_usage_error(c, "%s: bad value '%s'", a, v); return -1; }
        o->ro.min_component_faces = (uint32_t)u;
    } else if (!strcmp(a, "--min-component-area") || !strcmp(a, "--min-component-volume")) {
        if (cli_parse_double(v, &d) || !(d >= 0) || d > 1) { cli_usage_error(c, "%s: bad value '%s' (a fraction)", a, v); return -1; }
        if (a[16] == 'a') o->ro.min_component_area = d; else o->ro.min_component_volume = d;
    } else if (!strcmp(a, "--fill-engine")) {
        if (!strcmp(v, "ours")) o->fill_cgal = 0;
        else if (!strcmp(v, "cgal")) {
            if (!HAVE_CGAL) { cli_usage_error(c, "--fill-engine cgal: built without the CGAL bridge"); return -1; }
            o->fill_cgal = 1;
        } else { cli_usage_error(c, "--fill-engine: 'ours' or 'cgal', not '%s'", v); return -1; }
    } else if (!strcmp(a, "-j")) {
        if (cli_parse_uint(v, &u) || u < 1 || u > 256) { cli_usage_error(c, "-j: bad value '%s'", v); return -1; }
        o->jobs = (int)u;
    }
    return 2;
}


/* ---- reporting ------------------------------------------------------------- */

/* The verdict of cg_verdict.h; the shape (a distance query) is measured
 * only for a result that passes every other rule. */
static const char *result_word(const cg_mesh *input, const cg_mesh *result, const cg_repair_log *lg) {
    cg_verdict_facts f = {.after = &lg->after, .selfint_checked = lg->selfint_checked,
                          .selfint_left = lg->selfint_after, .shape_kept = -1};
    cg_verdict v = cg_verdict_of(&f);
    if (v == CG_VERDICT_OK) {
        f.shape_kept = cg_verdict_shape_kept(input, result);
        v = f.shape_kept < 0 ? CG_VERDICT_SHAPE_LOST : cg_verdict_of(&f);
    }
    return cg_verdict_word(v);
}

/* A batch worker's answer: the outcome as a fixed record (what the parent's
 * table needs), then the cg.repair/1 line the parent passes on for --json. */
static void worker_answer(FILE *f, const char *file, const char *output, const char *result, const char *error,
                          const cg_repair_log *lg, double secs) {
    cg_repair_summary s;
    cg_repair_summary_set(&s, lg, result, error);
    fwrite(&s, sizeof s, 1, f);
    cg_repair_log_print_json(lg, file, output, result, error, secs, f);
}

static void text_report(FILE *f, const char *name, const char *word, const cg_repair_log *lg) {
    const cg_report *a = &lg->before, *b = &lg->after;
    fprintf(f, "%s: repaired in %.3f s (%s)\n", name, lg->seconds, word);
    fprintf(f, "  %-24s %12s %12s\n", "", "before", "after");
#define ROW(label, x, y) fprintf(f, "  %-24s %12llu %12llu\n", label, (unsigned long long)(x), (unsigned long long)(y))
    ROW("vertices", a->vertices, b->vertices);
    ROW("faces", a->faces, b->faces);
    ROW("triangles", a->triangles, b->triangles);
    ROW("boundary edges", a->boundary_edges, b->boundary_edges);
    ROW("boundary loops", a->boundary_loops, b->boundary_loops);
    ROW("non-manifold edges", a->nonmanifold_edges, b->nonmanifold_edges);
    ROW("non-manifold vertices", a->nonmanifold_vertices, b->nonmanifold_vertices);
    ROW("orientation conflicts", a->orientation_conflicts, b->orientation_conflicts);
    ROW("degenerate faces", a->degenerate_faces, b->degenerate_faces);
    ROW("duplicate faces", a->duplicate_faces, b->duplicate_faces);
    ROW("unreferenced vertices", a->unreferenced_vertices, b->unreferenced_vertices);
    ROW("components", a->components, b->components);
    ROW("closed components", a->closed_components, b->closed_components);
#undef ROW
    fprintf(f, "  %-24s %12.6g %12.6g\n", "area", a->area, b->area);
    fprintf(f, "  %-24s %12.6g %12.6g\n", "volume", a->volume, b->volume);
    fprintf(f, "  steps:\n");
    for (int s = 0; s < CG_REPAIR_NSTEPS; s++) {
        const cg_repair_step *st = &lg->step[s];
        if (!st->ran) fprintf(f, "    %-20s off\n", st->name);
        else fprintf(f, "    %-20s %8llu  %7.3f s  %s\n", st->name, (unsigned long long)st->changed, st->seconds, st->detail);
    }
}

/* ---- one file -------------------------------------------------------------- */

static void setup_options(opts *o) {
    (void)o;
#if HAVE_CGAL
    if (!o->ro.no_selfint) o->ro.selfint = cli_selfint_hooks();
    if (o->fill_cgal) o->ro.fill_hook = cg_cgal_fill_holes;
#endif
}

static void step_progress(void *user, const char *step) { cli_progress(user, step, -1); }

static int single(cli *c, opts *o) {
    const char *in = c->ninputs ? c->inputs[0] : "-";
    const char *name = strcmp(in, "-") ? in : "<stdin>";
    const char *out = c->output ? c->output : "-";
    cg_mesh m;
    cg_repair_log lg;
    cg_error err = {0};
    /* as cli_read, but "any mesh": NaN/Inf positions are read, then the
     * pipeline drops the faces that use them */
    cg_read_options ropt = cli_read_options(c);
    ropt.allow_nonfinite = 1;
    if (cli_load(c, in, &ropt, &m, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        return CG_EXIT_INPUT;
    }
    cg_mesh input;
    if (cg_mesh_copy(&input, &m, &err) != CG_OK) {
        cli_error(c, "%s: %s", name, err.msg);
        return CG_EXIT_INPUT;
    }
    cg_repair_options ro = o->ro;
    if (c->progress) {
        ro.progress = step_progress;
        ro.progress_user = c;
    }
    int rr = cg_repair(&m, &ro, &lg, &err);
    cli_progress_end(c);
    if (rr != CG_OK) {
        cli_error(c, "%s: %s", name, err.msg);
        cg_mesh_free(&m);
        cg_mesh_free(&input);
        return CG_EXIT_INPUT;
    }
    cg_write_options wo = {0};
    cli_write(c, &m, &wo);
    const char *word = result_word(&input, &m, &lg);
    if (o->report) text_report(stderr, name, word, &lg);
    if (c->json)
        cg_repair_log_print_json(&lg, name, strcmp(out, "-") ? out : NULL, word, NULL, lg.seconds,
                                 strcmp(out, "-") ? stdout : stderr);
    int ok = !strcmp(word, "ok");
    if (!ok && !c->quiet && !o->report && !c->json)
        fprintf(stderr, "%s: %s: result is %s\n", c->prog, name, word);
    cg_repair_log_free(&lg);
    cg_mesh_free(&m);
    cg_mesh_free(&input);
    return o->closed && !ok ? CG_EXIT_DEFECTS : CG_EXIT_OK;
}

/* ---- batch ----------------------------------------------------------------- */

typedef struct batch_ctx {
    cli *c;
    opts *o;
    char **files, **outs; /* per input */
    size_t nfiles;
    int failed, notok;
} batch_ctx;

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* In the worker: repair one file, write it, answer on f (worker_answer). */
static int repair_job(const char *in, size_t i, FILE *f, void *ctx) {
    const batch_ctx *b = ctx;
    const char *out = b->outs[i];
    double t0 = now_s();
    cg_mesh m;
    cg_error err = {0};
    if (!b->c->force && cg_same_file(in, out)) {
        worker_answer(f, in, out, "failed", "output would overwrite the input", NULL, 0);
        return CG_EXIT_OUTPUT;
    }
    /* "any mesh": NaN/Inf positions are read, then the pipeline drops their faces */
    cg_read_options ropt = cli_read_options(b->c);
    ropt.note = NULL; /* a worker reports through its JSON line only */
    ropt.allow_nonfinite = 1;
    if (cli_load(b->c, in, &ropt, &m, &err) != CG_OK) {
        worker_answer(f, in, NULL, "failed", err.msg, NULL, now_s() - t0);
        return CG_EXIT_INPUT;
    }
    cg_repair_log lg;
    cg_mesh input;
    if (cg_mesh_copy(&input, &m, &err) != CG_OK || cg_repair(&m, &b->o->ro, &lg, &err) != CG_OK) {
        worker_answer(f, in, NULL, "failed", err.msg, NULL, now_s() - t0);
        return CG_EXIT_INPUT;
    }
    cg_write_options wo = cli_write_options(b->c);
    cg_out o;
    cg_result r = cli_out_begin(b->c, out, &o, &err);
    if (r == CG_OK && (r = cg_write_out(&m, &o, b->c->format, &wo, &err)) != CG_OK) cli_out_abort(&o);
    else if (r == CG_OK) r = cli_out_end(&o, &err);
    if (r != CG_OK) {
        worker_answer(f, in, NULL, "failed", err.msg, &lg, now_s() - t0);
        return CG_EXIT_OUTPUT;
    }
    worker_answer(f, in, out, result_word(&input, &m, &lg), NULL, &lg, now_s() - t0);
    return 0;
}

/* In the parent, as each file ends: its table row or JSON line. */
static void report_file(size_t i, const cg_batch_result *r, size_t ndone, void *ctx) {
    batch_ctx *b = ctx;
    const cli *c = b->c;
    const char *in = b->files[i];
    char res[24] = "failed", why[600] = "", fb[32] = "-", fa[32] = "-", holes[32] = "0";
    cg_repair_summary s;
    /* a whole answer: the record and a JSON line to its end (a worker that
     * died while writing it counts as crashed) */
    int whole = cg_repair_summary_get(&s, r->output, r->output_len) && r->output_len > sizeof s + 1 &&
                r->output[r->output_len - 1] == '\n';
    if (whole) {
        snprintf(res, sizeof res, "%s", s.result);
        snprintf(why, sizeof why, "%s", s.error);
        if (s.have_log) {
            snprintf(fb, sizeof fb, "%u", s.faces_before);
            snprintf(fa, sizeof fa, "%u", s.faces_after);
            snprintf(holes, sizeof holes, "%u", s.holes_filled);
        }
        if (c->json) fwrite(r->output + sizeof s, 1, r->output_len - sizeof s, stdout);
    } else {
        if (!r->exited) snprintf(why, sizeof why, "crashed (signal %d)", r->signal);
        else snprintf(why, sizeof why, "worker exited with status %d", r->exit_code);
        if (c->json) cg_repair_log_print_json(NULL, in, NULL, "failed", why, r->seconds, stdout);
    }
    if (!strcmp(res, "failed")) {
        b->failed = 1;
        if (!c->quiet) {
            if (strstr(why, in)) fprintf(stderr, "%s: %s\n", c->prog, why);
            else fprintf(stderr, "%s: %s: %s\n", c->prog, in, why);
        }
    } else if (strcmp(res, "ok")) b->notok = 1;
    cli_progress_end(c);
    if (!c->json)
        printf("%-40s %-17s %10s %10s %6s %8.3f\n", in, res, fb, fa, holes, r->seconds);
    fflush(stdout);
    char what[64];
    snprintf(what, sizeof what, "%zu of %zu files", ndone, b->nfiles);
    cli_progress(c, what, (double)ndone / b->nfiles);
}

static int batch(cli *c, opts *o) {
    cg_batch_list files = {0};
    cg_error err = {0};
    batch_ctx b = {.c = c, .o = o};
    for (int i = 0; i < c->ninputs; i++) {
        if (!strcmp(c->inputs[i], "-")) cli_usage_error(c, "batch mode reads files, not stdin");
        cg_result r = cg_batch_list_add(&files, c->inputs[i], &err);
        if (r == CG_ERR_NOMEM) { cli_error(c, "out of memory"); return CG_EXIT_INPUT; }
        if (r != CG_OK) { cli_error(c, "%s", err.msg); b.failed = 1; }
    }
    const char *dir = c->output;
    cli_make_dir(c, dir);
    b.files = files.paths;
    b.nfiles = files.n;
    b.outs = calloc(files.n ? files.n : 1, sizeof *b.outs);
    cg_batch_result *res = calloc(files.n ? files.n : 1, sizeof *res);
    if (!b.outs || !res) { cli_error(c, "out of memory"); return CG_EXIT_INPUT; }
    char ext[16];
    for (size_t i = 0; i < files.n; i++) {
        cg_batch_output_ext(files.paths[i], c->format, ext, sizeof ext);
        b.outs[i] = cg_batch_output_path(dir, files.paths[i], ext, b.outs, i);
        if (!b.outs[i]) { cli_error(c, "out of memory"); return CG_EXIT_INPUT; }
    }
    fflush(stdout);
    fflush(stderr);
    if (!c->json)
        printf("%-40s %-17s %10s %10s %6s %8s\n", "file", "result", "faces", "after", "holes", "seconds");
    fflush(stdout);
    cg_batch_options bo = {.workers = o->jobs ? o->jobs : 2, .done = report_file, .done_ctx = &b};
    if (cg_batch_run((const char *const *)files.paths, files.n, repair_job, &b, &bo, res, &err) != CG_OK) {
        cli_error(c, "%s", err.msg);
        return err.code == CG_ERR_NOMEM ? CG_EXIT_INPUT : CG_EXIT_OUTPUT;
    }
    cli_progress_end(c);
    cli_unmake_dir(); /* only when nothing was written into it */
    cg_batch_results_free(res, files.n);
    for (size_t i = 0; i < files.n; i++) free(b.outs[i]);
    free(b.outs);
    free(res);
    cg_batch_list_free(&files);
    if (b.failed) return CG_EXIT_INPUT;
    return o->closed && b.notok ? CG_EXIT_DEFECTS : CG_EXIT_OK;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    opts o;
    memset(&o, 0, sizeof o);
    cli_parse(&c, argc, argv, opt_fn, &o);
    setup_options(&o);
    int is_batch = c.ninputs > 1;
    struct stat st;
    if (c.output && strcmp(c.output, "-")) {
        size_t L = strlen(c.output);
        if (c.output[L - 1] == '/' || (stat(c.output, &st) == 0 && S_ISDIR(st.st_mode))) is_batch = 1;
    }
    for (int i = 0; i < c.ninputs; i++)
        if (stat(c.inputs[i], &st) == 0 && S_ISDIR(st.st_mode)) is_batch = 1;
    if (is_batch) {
        if (!c.output || !strcmp(c.output, "-"))
            cli_usage_error(&c, "several inputs need -o OUTDIR/ (outputs are never written over the inputs)");
        signal(SIGPIPE, SIG_IGN);
        return batch(&c, &o);
    }
    return single(&c, &o);
}
