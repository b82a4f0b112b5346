/* cg-subdivide - uniform subdivision (Loop, Catmull-Clark, sqrt3, butterfly,
 * midpoint).  The schemes are in lib/surface/cg_subdiv.c. */
#include "cli.h"
#include "cg_subdiv.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char usage[] =
    "Usage: cg-subdivide [options] [IN] [-o OUT]\n"
    "Subdivide a mesh uniformly.\n"
    "  --scheme S       loop (default), catmull-clark, sqrt3, butterfly, midpoint\n"
    "  --levels N       refinement levels (default 1)\n"
    "  --crease DEG     edges whose faces meet at more than DEG degrees stay sharp\n"
    "  --crease-edges FILE  extra sharp edges: pairs of vertex indices, whitespace separated\n"
    "  --json           print counts and timing as JSON on stdout (with -o)\n"
    "Boundaries refine as cubic B-splines (Loop, Catmull-Clark); uvs and colours\n"
    "are interpolated linearly with seams kept; normals are recomputed.\n";

typedef struct opts {
    cg_subdiv_options so;
    const char *crease_file;
} opts;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    opts *o = user;
    const char *a = argv[i];
    if (!strcmp(a, "--scheme") || !strcmp(a, "--levels") || !strcmp(a, "--crease") || !strcmp(a, "--crease-edges")) {
        if (i + 1 >= argc) { cli_usage_error(c, "%s needs a value", a); return -1; }
        const char *v = argv[i + 1];
        if (!strcmp(a, "--scheme")) {
            int s = cg_subdiv_scheme_from_name(v);
            if (s < 0) { cli_usage_error(c, "unknown scheme '%s' (loop, catmull-clark, sqrt3, butterfly, midpoint)", v); return -1; }
            o->so.scheme = (cg_subdiv_scheme)s;
        } else if (!strcmp(a, "--levels")) {
            unsigned long n;
            if (cli_parse_uint(v, &n) || n > 16) { cli_usage_error(c, "--levels wants 0..16, got '%s'", v); return -1; }
            o->so.levels = (unsigned)n;
        } else if (!strcmp(a, "--crease")) {
            double d;
            if (cli_parse_double(v, &d) || d < 0 || d > 180) { cli_usage_error(c, "--crease wants degrees in [0, 180], got '%s'", v); return -1; }
            o->so.crease_angle = d;
        } else o->crease_file = v;
        return 2;
    }
    return 0;
}

/* Pairs of unsigned integers from a text file. */
static int read_pairs(const cli *c, const char *path, uint32_t **out, uint32_t *n) {
    FILE *f = fopen(path, "r");
    if (!f) { cli_error(c, "%s: %s", path, strerror(errno)); return -1; }
    size_t cap = 64, k = 0;
    uint32_t *a = malloc(cap * sizeof *a);
    unsigned long x;
    int r;
    while (a && (r = fscanf(f, "%lu", &x)) == 1) {
        if (x > UINT32_MAX) { cli_error(c, "%s: value %lu out of range", path, x); free(a); fclose(f); return -1; }
        if (k == cap) {
            uint32_t *b = realloc(a, 2 * cap * sizeof *a);
            if (!b) { free(a); a = NULL; break; }
            a = b;
            cap *= 2;
        }
        a[k++] = (uint32_t)x;
    }
    int bad = !a || !feof(f) || (k & 1);
    fclose(f);
    if (bad) {
        cli_error(c, "%s: expected pairs of vertex indices (read %zu numbers)", path, k);
        free(a);
        return -1;
    }
    *out = a;
    *n = (uint32_t)(k / 2);
    return 0;
}

typedef struct progress_ctx {
    const cli *c;
    unsigned levels;
} progress_ctx;

static void progress(void *user, unsigned level, uint32_t faces) {
    const progress_ctx *p = user;
    char what[64];
    snprintf(what, sizeof what, "level %u of %u (%u faces)", level + 1, p->levels, faces);
    cli_progress(p->c, what, -1);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    opts o = {.so = {.scheme = CG_SUBDIV_LOOP, .levels = 1}};
    cli_parse(&c, argc, argv, options, &o);
    if (c.ninputs > 1) cli_usage_error(&c, "one input at a time (got %d)", c.ninputs);
    uint32_t *pairs = NULL;
    if (o.crease_file) {
        if (read_pairs(&c, o.crease_file, &pairs, &o.so.ncrease_edges)) return CG_EXIT_INPUT;
        o.so.crease_edges = pairs;
    }
    cg_mesh m, out;
    cli_read(&c, c.ninputs ? c.inputs[0] : "-", &m);
    cg_error err = {0};
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    progress_ctx pc = {&c, o.so.levels};
    if (c.progress) {
        o.so.progress = progress;
        o.so.progress_user = &pc;
    }
    cg_result rc = cg_subdivide(&m, &o.so, &out, &err);
    cli_progress_end(&c);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    free(pairs);
    if (rc != CG_OK) {
        cli_error(&c, "%s: %s", c.ninputs ? c.inputs[0] : "<stdin>", err.msg);
        cg_mesh_free(&m);
        return rc == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) * 1e-6;
    if (c.json)
        printf("{\"scheme\": \"%s\", \"levels\": %u, \"vertices_in\": %u, \"faces_in\": %u, "
               "\"vertices\": %u, \"faces\": %u, \"ms\": %.3f}\n",
               cg_subdiv_scheme_name(o.so.scheme), o.so.levels, m.nv, m.nf, out.nv, out.nf, ms);
    else if (c.verbose)
        fprintf(stderr, "%s: %s x%u: %u -> %u faces, %u vertices, %.1f ms\n", c.prog ? c.prog : "cg-subdivide",
                cg_subdiv_scheme_name(o.so.scheme), o.so.levels, m.nf, out.nf, out.nv, ms);
    cg_mesh_free(&m);
    if (c.json && !c.output) { cg_mesh_free(&out); return CG_EXIT_OK; }
    cli_write(&c, &out, NULL);
    cg_mesh_free(&out);
    return CG_EXIT_OK;
}
