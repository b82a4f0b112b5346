/* cg-octree - an adaptive octree of a mesh, a volume or an SDF expression:
 * its statistics, its crack-free dual contour (a mesh) or a volume
 * resampled from it, and its leaves as wireframe boxes.  The algorithms
 * are lib/volume/cg_octree.c and octree_contour.c. */
#include "cli.h"
#include "cg_octree.h"
#include "cg_report.h"
#include "cg_sdf.h"

#include <math.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static const char usage[] =
    "Usage: cg-octree [options] --depth D MESH|VOLUME|EXPRESSION\n"
    "An adaptive octree refined where the surface is, simplified where it is flat;\n"
    "-o OUT is its dual contour (a mesh format) or a resampled volume (.cgv, .vdb).\n"
    "  --depth D          deepest level, 3..16: the finest cell is the box / (2^D - 4)\n"
    "  --error E          merge 8 leaves while the field stays within E finest cells\n"
    "                     (default 0.25; 0 = default; -1 = no merging: uniform at the surface)\n"
    "  --balance          make the tree 2:1 (face neighbours at most one level apart)\n"
    "  --iso V            the iso value of a volume (default 0)\n"
    "  --cells FILE.obj   the leaves as boxes of OBJ lines (cg-render --lines FILE.obj)\n"
    "  --cells-surface    only the leaves the surface crosses\n"
    "  --threads N        worker threads (default 2)\n"
    "Prints nodes per level, leaves, bytes, occupancy and times on stderr (--json: on stdout).\n"
    "Exit 1 when the contour is not a closed, oriented 2-manifold, or empty.\n";

typedef struct args {
    cg_octree_options o;
    const char *cells;
    int cells_surface, depth_set;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--balance")) return a->o.balance = 1, 1;
    if (!strcmp(s, "--cells-surface")) return a->cells_surface = 1, 1;
    if (strcmp(s, "--depth") && strcmp(s, "--error") && strcmp(s, "--iso") && strcmp(s, "--threads") &&
        strcmp(s, "--cells"))
        return 0;
    if (i + 1 >= argc) { cli_error(c, "option %s needs a value", s); return -1; }
    const char *v = argv[i + 1];
    unsigned long u;
    double d;
    if (!strcmp(s, "--cells")) return a->cells = v, 2;
    if (!strcmp(s, "--depth") || !strcmp(s, "--threads")) {
        unsigned long hi = strcmp(s, "--depth") ? 64 : CG_OCT_MAX_DEPTH, lo = strcmp(s, "--depth") ? 1 : 3;
        if (cli_parse_uint(v, &u) || u < lo || u > hi) {
            cli_error(c, "%s: expected an integer from %lu to %lu, got '%s'", s, lo, hi, v);
            return -1;
        }
        if (!strcmp(s, "--depth")) a->o.depth = (uint32_t)u, a->depth_set = 1;
        else a->o.threads = (unsigned)u;
        return 2;
    }
    if (cli_parse_double(v, &d) || !isfinite(d)) {
        cli_error(c, "%s: expected a number, got '%s'", s, v);
        return -1;
    }
    if (!strcmp(s, "--iso")) a->o.iso = (float)d;
    else a->o.error = d;
    return 2;
}

/* Looks like a file rather than an expression (as cg-sdf decides). */
static int is_file(const char *s) {
    struct stat sb;
    if (!strcmp(s, "-") || stat(s, &sb) == 0) return 1;
    return !strpbrk(s, "()|&~ ");
}

static int volume_output(const cli *c) {
    if (c->format) return !strcmp(c->format, "cgv") || !strcmp(c->format, "vdb");
    const char *o = c->output, *dot = o ? strrchr(o, '.') : NULL;
    return dot && (!strcasecmp(dot, ".cgv") || !strcasecmp(dot, ".vdb"));
}

static void report(const cli *c, const char *name, const cg_octree_stats *st, double build_s, const cg_mesh *m,
                   const cg_report *rep, double total_s) {
    if (c->json) {
        FILE *f = (!c->output || !strcmp(c->output, "-")) ? stderr : stdout;
        fprintf(f, "{\"source\": ");
        cg_json_string(f, name);
        fprintf(f, ", \"depth\": %u, \"finest_cell\": %.9g, \"nodes\": %llu, \"leaves\": %llu, \"surface_leaves\": %llu, "
                   "\"bytes\": %llu, \"bytes_per_leaf\": %.4f, \"balanced\": %s, \"build_seconds\": %.4f, \"levels\": [",
                st->depth, st->finest_cell, (unsigned long long)st->nodes, (unsigned long long)st->leaves,
                (unsigned long long)st->surface_leaves, (unsigned long long)st->bytes, st->bytes_per_leaf,
                st->balanced ? "true" : "false", build_s);
        for (uint32_t l = 0; l <= st->depth; l++)
            fprintf(f, "%s{\"level\": %u, \"nodes\": %llu, \"leaves\": %llu, \"surface_leaves\": %llu, \"occupancy\": %.6g}",
                    l ? ", " : "", l, (unsigned long long)st->level[l].nodes, (unsigned long long)st->level[l].leaves,
                    (unsigned long long)st->level[l].surface_leaves, st->level[l].occupancy);
        fprintf(f, "]");
        if (m)
            fprintf(f, ", \"triangles\": %u, \"vertices\": %u, \"closed\": %s, \"manifold\": %s, \"oriented\": %s, "
                       "\"area\": %.9g, \"volume\": %.9g",
                    m->nf, m->nv, rep->closed ? "true" : "false", rep->manifold ? "true" : "false",
                    rep->oriented ? "true" : "false", rep->area, rep->volume);
        fprintf(f, ", \"seconds\": %.4f}\n", total_s);
        return;
    }
    if (c->quiet) return;
    fprintf(stderr, "%s: %s: depth %u, finest cell %.6g: %llu nodes, %llu leaves (%llu on the surface), %llu bytes "
                    "(%.1f per leaf)%s, built in %.3f s\n",
            c->prog, name, st->depth, st->finest_cell, (unsigned long long)st->nodes, (unsigned long long)st->leaves,
            (unsigned long long)st->surface_leaves, (unsigned long long)st->bytes, st->bytes_per_leaf,
            st->balanced ? ", 2:1 balanced" : "", build_s);
    fprintf(stderr, "  level      nodes     leaves    surface  occupancy\n");
    for (uint32_t l = 0; l <= st->depth; l++)
        if (st->level[l].nodes)
            fprintf(stderr, "  %5u %10llu %10llu %10llu  %9.3g\n", l, (unsigned long long)st->level[l].nodes,
                    (unsigned long long)st->level[l].leaves, (unsigned long long)st->level[l].surface_leaves,
                    st->level[l].occupancy);
    if (m)
        fprintf(stderr, "%s: contour: %u triangles, %u vertices, %s\n", c->prog, m->nf, m->nv,
                rep->closed && rep->manifold && rep->oriented ? "closed manifold" : "NOT a closed oriented manifold");
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs != 1) cli_usage_error(&c, "one mesh, volume or expression expected");
    if (!a.depth_set) cli_usage_error(&c, "--depth D is required");
    if (a.cells) cli_check_output(&c, a.cells);
    const char *name = c.inputs[0];
    double t0 = cli_now();
    cg_error err = {0};
    cg_octree o;
    cg_octree_init(&o);
    cg_result r;
    double tb;
    if (!is_file(name)) {
        cg_sdf s;
        if (cg_sdf_parse(name, &s, &err)) {
            cg_sdf_free(&s);
            cli_error(&c, "%s", err.msg);
            return CG_EXIT_INPUT;
        }
        if (cg_sdf_external_count(&s)) {
            cg_sdf_free(&s);
            cli_error(&c, "expression: files in an expression are not read here (make a volume with cg-sdf first)");
            return CG_EXIT_INPUT;
        }
        tb = cli_now();
        r = cg_octree_from_sdf(&s, &a.o, &o, &err);
        cg_sdf_free(&s);
        name = "expression";
    } else {
        cli_input in;
        if (cli_load_any(&c, name, NULL, &in, &err)) {
            cli_error(&c, "%s", err.msg);
            return CG_EXIT_INPUT;
        }
        tb = cli_now();
        r = in.is_volume ? cg_octree_from_volume(&in.vol, &a.o, &o, &err) : cg_octree_from_mesh(&in.mesh, &a.o, &o, &err);
        cli_input_free(&in);
    }
    double build_s = cli_now() - tb;
    if (r != CG_OK) {
        cli_error(&c, "%s: %s", name, err.msg);
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    cg_octree_stats st;
    cg_octree_stats_compute(&o, &st);
    int status = CG_EXIT_OK, have_mesh = 0;
    cg_mesh m;
    cg_mesh_init(&m);
    cg_report rep;
    memset(&rep, 0, sizeof rep);
    if (volume_output(&c)) {
        cg_volume v;
        if (cg_octree_to_volume(&o, 0, &v, &err)) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_OUTPUT;
        }
        status = cli_write_volume(&c, &v);
        cg_volume_free(&v);
    } else {
        if (cg_octree_contour(&o, &m, NULL, &err)) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_OUTPUT;
        }
        /* a fog volume is dense inside: turned outward, as cg-contour does */
        if (o.grid_class == CG_VOL_FOG)
            for (uint32_t f = 0; f < m.nf; f++) {
                uint32_t t = m.corners[3 * f + 1];
                m.corners[3 * f + 1] = m.corners[3 * f + 2], m.corners[3 * f + 2] = t;
            }
        cg_report_options ro = {0, 0, 0};
        if (cg_report_compute(&m, &ro, &rep, &err)) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_OUTPUT;
        }
        have_mesh = 1;
        status = cli_write(&c, &m, NULL);
        if (status == CG_EXIT_OK && !(m.nf && rep.closed && rep.manifold && rep.oriented)) status = CG_EXIT_DEFECTS;
    }
    if (a.cells && (status == CG_EXIT_OK || status == CG_EXIT_DEFECTS)) {
        cg_out co;
        cli_out_open(&c, a.cells, &co);
        if (cg_octree_write_cells(&o, co.f, a.cells_surface, &err)) {
            cli_out_abort(&co);
            cli_error(&c, "%s: %s", a.cells, err.msg);
            status = CG_EXIT_OUTPUT;
        } else if (cli_out_commit(&c, &co) != CG_EXIT_OK) {
            status = CG_EXIT_OUTPUT;
        }
    }
    report(&c, name, &st, build_s, have_mesh ? &m : NULL, &rep, cli_now() - t0);
    if (have_mesh) cg_report_free(&rep);
    cg_mesh_free(&m);
    cg_octree_free(&o);
    return status;
}
