/* cg-lod - write a level-of-detail chain and a JSON manifest.  Each level
 * is simplified both from the original and from the previous level; the
 * one closer to the original (sampled Hausdorff distance) is kept. */
#include "cli.h"
#include "cg_distance.h"
#include "cg_report.h"
#include "cg_simplify.h"
#include "cg_simplify_within.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static const char usage[] =
    "Usage: cg-lod [options] FILE -o DIR\n"
    "Write a level-of-detail chain DIR/lod0.ply, lod1.ply, ... and DIR/manifest.json.\n"
    "  --levels R,R,...       face ratios, e.g. 1,0.5,0.25,0.1,0.03 (default)\n"
    "  --error-steps E,E,...  error limits (fractions of the diagonal) instead\n"
    "  --sloppy-below R       use grid clustering for levels under ratio R (default 0)\n"
    "  --lock-boundary        never move boundary vertices\n"
    "  --samples N            distance samples per side when comparing (default 100000)\n"
    "  --preview              render the chain side by side into DIR/preview.png\n"
    "                         (runs cg-render --grid on the levels)\n"
    "Each level is made from the original and from the previous level; the one\n"
    "with the lower Hausdorff distance to the original is kept.  The manifest\n"
    "lists file, faces, error and the screen size (bounding-box diagonal in\n"
    "pixels) below which the level may be switched in at one pixel of error.\n";

typedef struct args {
    double v[64];
    int n, errors, lock, preview;
    double sloppy_below;
    unsigned long samples;
} args;

static int parse_list(const char *s, args *a) {
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", s);
    a->n = 0;
    for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
        double d;
        if (a->n == 64 || cli_parse_double(t, &d) || !(d >= 0)) return -1;
        a->v[a->n++] = d;
    }
    return a->n ? 0 : -1;
}

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--lock-boundary")) { a->lock = 1; return 1; }
    if (!strcmp(s, "--preview")) { a->preview = 1; return 1; }
    if (strcmp(s, "--levels") && strcmp(s, "--error-steps") && strcmp(s, "--sloppy-below") && strcmp(s, "--samples"))
        return 0;
    if (i + 1 >= argc) { cli_error(c, "option %s needs a value", s); return -1; }
    const char *v = argv[i + 1];
    if (!strcmp(s, "--sloppy-below")) {
        if (cli_parse_double(v, &a->sloppy_below) || !(a->sloppy_below >= 0 && a->sloppy_below <= 1)) {
            cli_error(c, "--sloppy-below: expected a ratio in [0,1], got '%s'", v);
            return -1;
        }
        return 2;
    }
    if (!strcmp(s, "--samples")) {
        if (cli_parse_uint(v, &a->samples) || a->samples > 100000000ul) {
            cli_error(c, "--samples: expected a count, got '%s'", v);
            return -1;
        }
        return 2;
    }
    a->errors = !strcmp(s, "--error-steps");
    if (parse_list(v, a)) { cli_error(c, "%s: expected comma-separated numbers, got '%s'", s, v); return -1; }
    for (int k = 0; k < a->n; k++)
        if (!a->errors && !(a->v[k] > 0 && a->v[k] <= 1)) {
            cli_error(c, "--levels: ratios must be in (0,1], got '%s'", v);
            return -1;
        }
    return 2;
}

/* The contact sheet is cg-render's job: run the one installed beside us
 * (or on PATH) over the level files. */
static int render_preview(const cli *c, const char *dir, const char *ext, int nlevels) {
    char self[4096], tool[4096], out[4096];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    const char *slash = NULL;
    if (n > 0) { self[n] = 0; slash = strrchr(self, '/'); }
    if (slash) snprintf(tool, sizeof tool, "%.*s/cg-render", (int)(slash - self), self);
    else snprintf(tool, sizeof tool, "cg-render");
    if (access(tool, X_OK) != 0) snprintf(tool, sizeof tool, "cg-render");
    snprintf(out, sizeof out, "%s/preview.png", dir);
    char *argv[80], files[64][4096];
    int k = 0;
    argv[k++] = tool; argv[k++] = "--grid"; argv[k++] = "-q";
    for (int i = 0; i < nlevels && i < 64; i++) {
        snprintf(files[i], sizeof files[i], "%s/lod%d.%s", dir, i, ext);
        argv[k++] = files[i];
    }
    argv[k++] = "-o"; argv[k++] = out; argv[k] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) { cli_error(c, "--preview: cannot start cg-render: %s", strerror(errno)); return CG_EXIT_OUTPUT; }
    if (pid == 0) {
        execvp(tool, argv);
        fprintf(stderr, "%s: --preview: cannot run %s: %s\n", c->prog, tool, strerror(errno));
        _exit(127);
    }
    int st;
    if (waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        cli_error(c, "--preview: cg-render failed; the levels are written");
        return CG_EXIT_OUTPUT;
    }
    if (!c->quiet) fprintf(stderr, "%s: preview %s\n", c->prog, out);
    return CG_EXIT_OK;
}

static double distance_to(const cg_mesh *orig, const cg_mesh *m, const args *a) {
    cg_distance_options o = {0};
    o.samples = a->samples ? (uint32_t)a->samples : 100000;
    cg_distance_result r;
    cg_error err;
    if (cg_distance_meshes(orig, m, &o, &r, &err) != CG_OK || !(r.diagonal > 0)) return INFINITY;
    return r.hausdorff / r.diagonal;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    const double defaults[] = {1, 0.5, 0.25, 0.1, 0.03};
    cli_parse(&c, argc, argv, options, &a);
    if (!a.n) { memcpy(a.v, defaults, sizeof defaults); a.n = 5; }
    if (c.ninputs != 1) cli_usage_error(&c, "expected one input file");
    if (!c.output || !strcmp(c.output, "-")) cli_usage_error(&c, "-o DIR is required");
    const char *fmt = c.format ? c.format : "ply";
    const char *ext = !strncmp(fmt, "ply", 3) ? "ply" : !strncmp(fmt, "stl", 3) ? "stl" : fmt;
    cg_mesh orig, prev;
    cli_read(&c, c.inputs[0], &orig);
    cli_make_dir(&c, c.output);
    cg_mesh_init(&prev);
    /* Every level and the manifest are written under temporary names and
     * renamed only when all are complete: a failure, a full disk or a
     * signal leaves no part of a chain (and no folder this run made). */
    static cg_out lv[64];
    cg_out mo;
    char path[4096];
    snprintf(path, sizeof path, "%s/manifest.json", c.output);
    cli_out_open(&c, path, &mo);
    FILE *mf = mo.f;
    fputs("{\n  \"schema\": \"cg.lod/1\",\n  \"source\": ", mf);
    cg_json_string(mf, c.inputs[0]);
    fputs(",\n  \"levels\": [\n", mf);
    int status = CG_EXIT_OK, nopen = 0;
    uint32_t tri = 0;
    for (uint32_t f = 0; f < orig.nf; f++) tri += cg_mesh_face_size(&orig, f) >= 3 ? cg_mesh_face_size(&orig, f) - 2 : 0;
    for (int i = 0; i < a.n && status == CG_EXIT_OK; i++) {
        cg_simplify_options o = {0};
        if (!a.errors) o.target_faces = (uint32_t)fmax(1, floor(a.v[i] * tri + 0.5));
        if (a.lock) o.flags |= CG_SIMPLIFY_LOCK_BOUNDARY;
        if (!a.errors && a.v[i] < a.sloppy_below) o.flags |= CG_SIMPLIFY_SLOPPY;
        cg_mesh from_orig, from_prev;
        cg_mesh_init(&from_orig);
        cg_mesh_init(&from_prev);
        cg_simplify_stats s1, s2;
        cg_error err = {0};
        char what[64];
        snprintf(what, sizeof what, "level %d of %d", i + 1, a.n);
        cli_progress(&c, what, (double)i / a.n);
        /* an error step is a bound on the measured distance to the original
         * (cg_simplify_within), so each level is made from the original */
        cg_simplify_within_stats ws;
        cg_result sr = a.errors ? cg_simplify_within(&orig, &from_orig, &o, a.v[i], &s1, &ws, &err)
                                : cg_simplify(&orig, &from_orig, &o, &s1, &err);
        if (sr != CG_OK) {
            cli_error(&c, "%s: level %d: %s", c.inputs[0], i, err.msg);
            status = CG_EXIT_INPUT;
            break;
        }
        double e1 = a.errors ? ws.distance : a.v[i] < 1 ? distance_to(&orig, &from_orig, &a) : 0, e2 = INFINITY;
        if (i > 0 && prev.nf > 0 && !a.errors && a.v[i] < 1) {
            if (cg_simplify(&prev, &from_prev, &o, &s2, &err) == CG_OK) e2 = distance_to(&orig, &from_prev, &a);
        }
        int use_prev = e2 < e1;
        cg_mesh *lvl = use_prev ? &from_prev : &from_orig;
        double e = use_prev ? e2 : e1;
        snprintf(path, sizeof path, "%s/lod%d.%s", c.output, i, ext);
        cg_result r = cli_out_begin(&c, path, &lv[i], &err);
        if (r == CG_OK) {
            nopen++;
            cg_write_options wo = cli_write_options(&c);
            if ((r = cg_write_out(lvl, &lv[i], c.format, &wo, &err)) == CG_OK) r = cg_out_close(&lv[i], &err);
        }
        if (r != CG_OK) {
            cli_error(&c, "%s", err.msg);
            status = CG_EXIT_OUTPUT;
        }
        const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
        fprintf(mf, "    {\"level\": %d, \"file\": \"%s\", \"faces\": %u, \"vertices\": %u, ", i, base, lvl->nf, lvl->nv);
        if (a.errors) fprintf(mf, "\"max_error\": %.6g, ", a.v[i]);
        else fprintf(mf, "\"ratio\": %.6g, \"target_faces\": %u, ", a.v[i], o.target_faces);
        fprintf(mf, "\"error\": %.6g, \"made_from\": \"%s\", \"mode\": \"%s\", ", e, use_prev ? "previous" : "original",
                o.flags & CG_SIMPLIFY_SLOPPY ? "sloppy" : "collapse");
        /* One pixel of error: usable while the diagonal spans < 1/e pixels. */
        if (e > 0 && isfinite(e)) fprintf(mf, "\"switch_below_px\": %.1f}", 1.0 / e);
        else fprintf(mf, "\"switch_below_px\": null}");
        fprintf(mf, "%s\n", i + 1 < a.n ? "," : "");
        cli_progress_end(&c);
        if (!c.quiet && status == CG_EXIT_OK)
            fprintf(stderr, "%s: level %d: %u faces, error %.3g (from %s)\n", c.prog, i, lvl->nf, e,
                    use_prev ? "previous" : "original");
        cg_mesh_move(&prev, lvl);
        cg_mesh_free(&from_orig);
        cg_mesh_free(&from_prev);
    }
    fprintf(mf, "  ]\n}\n");
    cg_error err = {0};
    if (status == CG_EXIT_OK && cg_out_close(&mo, &err) != CG_OK) {
        cli_error(&c, "%s", err.msg);
        status = CG_EXIT_OUTPUT;
    }
    /* all complete: rename the levels, then the manifest that lists them */
    int ndone = 0;
    while (ndone < nopen && status == CG_EXIT_OK)
        if ((status = cli_out_commit(&c, &lv[ndone])) == CG_EXIT_OK) ndone++;
    if (status == CG_EXIT_OK) status = cli_out_commit(&c, &mo);
    if (status != CG_EXIT_OK) {
        for (int i = 0; i < nopen; i++) {
            if (i < ndone) unlink(lv[i].path); /* renamed before a later one failed */
            cli_out_abort(&lv[i]);
        }
        cli_out_abort(&mo);
        cli_unmake_dir();
    } else {
        cli_keep_dir();
    }
    cg_mesh_free(&prev);
    cg_mesh_free(&orig);
    if (status == CG_EXIT_OK && a.preview) status = render_preview(&c, c.output, ext, a.n);
    return status;
}
