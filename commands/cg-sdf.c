/* cg-sdf - a mesh's signed distance field (lib/volume/cg_sdf_mesh.c), or an
 * expression of meshes, volumes and primitives (cg_sdf.h) sampled into a
 * narrow band (cg_sdf_volume.c). */
#include "cli.h"
#include "cg_sdf.h"
#include "cg_sdf_mesh.h"
#include "cg_sdf_volume.h"
#include "cg_volume_ops.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char usage[] =
    "Usage: cg-sdf MESH|EXPRESSION (--resolution N | --voxel S) [options] -o OUT\n"
    "A signed distance field as a narrow band (or a dense grid) of voxels,\n"
    "negative inside; the sign is the generalized winding number's, so open,\n"
    "broken and self-intersecting meshes get a sign too.\n"
    "  --resolution N     voxel = the longest side of the bounding box / N\n"
    "  --voxel S          the voxel size in world units\n"
    "  --band W           half-width of the band in voxels (default 3)\n"
    "  --dense            every voxel of the box (grown by the band)\n"
    "  --unsigned         unsigned distance (sheets, soups): no inside\n"
    "  --bounds X0,Y0,Z0,X1,Y1,Z1  the box of an unbounded expression\n"
    "  --max-memory SIZE  refuse work above SIZE bytes (K, M, G suffixes; default 4G)\n"
    "  --threads N        worker threads (default 2)\n"
    "  --offset R         dilate (R > 0) or erode (R < 0) the result by R, exactly\n"
    "  --open R | --close R  morphological opening / closing by R\n"
    "  --redistance       exact distances again after an expression's blends\n"
    "                     (these edits apply in the order given)\n"
    "An EXPRESSION combines files and primitives: a | b (union), a & b\n"
    "(intersection), a - b (difference), a ^ b (symmetric difference),\n"
    "|~k &~k -~k (smooth, radius k),\n"
    "sphere(r) box(x,y,z) roundbox(x,y,z,r) torus(R,r) capsule(x0,y0,z0,x1,y1,z1,r)\n"
    "cylinder(r,h) cone(r,h) plane(nx,ny,nz,d) ellipsoid(a,b,c), translate(x,y,z,e)\n"
    "scale(s,e) rotate(ax,ay,az,deg,e) offset(r,e) shell(t,e); see cg-sdf(1).\n"
    "OUT: .vdb (OpenVDB), .cgv or - (the cg volume stream).\n";

typedef struct args {
    unsigned long resolution;
    double voxel, band;
    int dense, unsigned_distance, have_bounds;
    double bounds[6];
    uint64_t max_memory;
    unsigned threads;
    int nops;             /* edits of the result, in order */
    char op[8];           /* 'o' offset, 'O' open, 'C' close, 'r' redistance */
    double op_r[8];
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--dense")) return a->dense = 1, 1;
    if (!strcmp(s, "--unsigned")) return a->unsigned_distance = 1, 1;
    int is_op = !strcmp(s, "--offset") || !strcmp(s, "--open") || !strcmp(s, "--close") || !strcmp(s, "--redistance");
    if (is_op && a->nops == 8) return cli_error(c, "at most 8 edits"), -1;
    if (!strcmp(s, "--redistance")) return a->op[a->nops++] = 'r', 1;
    if (is_op) {
        double r;
        if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
        if (cli_parse_double(argv[i + 1], &r) || !isfinite(r) || (s[3] != 'f' && !(r > 0)))
            return cli_error(c, "%s: expected a %s number, got '%s'", s, s[3] == 'f' ? "finite" : "positive", argv[i + 1]), -1;
        a->op[a->nops] = s[3] == 'f' ? 'o' : s[3] == 'p' ? 'O' : 'C';
        a->op_r[a->nops++] = r;
        return 2;
    }
    if (strcmp(s, "--resolution") && strcmp(s, "--voxel") && strcmp(s, "--band") && strcmp(s, "--bounds") &&
        strcmp(s, "--max-memory") && strcmp(s, "--threads"))
        return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    const char *v = argv[i + 1];
    cli_grid_args g = {a->resolution, a->threads, a->max_memory};
    int took = cli_grid_option(c, s, v, &g);
    if (took) {
        a->resolution = g.resolution, a->threads = g.threads, a->max_memory = g.max_memory;
        return took;
    }
    if (!strcmp(s, "--bounds")) {
        char *end;
        const char *p = v;
        for (int k = 0; k < 6; k++) {
            a->bounds[k] = strtod(p, &end);
            if (end == p || !isfinite(a->bounds[k]) || (k < 5 && *end != ',') || (k == 5 && *end))
                return cli_error(c, "--bounds: expected six numbers X0,Y0,Z0,X1,Y1,Z1, got '%s'", v), -1;
            p = end + 1;
        }
        for (int k = 0; k < 3; k++)
            if (!(a->bounds[k] < a->bounds[k + 3])) return cli_error(c, "--bounds: the box is empty"), -1;
        a->have_bounds = 1;
        return 2;
    }
    double d;
    if (cli_parse_double(v, &d) || !(d > 0) || !isfinite(d))
        return cli_error(c, "%s: expected a positive number, got '%s'", s, v), -1;
    if (!strcmp(s, "--voxel")) a->voxel = d;
    else if (d < 1.5) return cli_error(c, "--band: at least 1.5 voxels, got '%s'", v), -1;
    else a->band = d;
    return 2;
}

static void progress(void *user, const char *step, double f) { cli_progress(user, step, f); }



/* Refusals of the memory estimate are usage errors (exit 2); the rest is
 * about the input (exit 3). */
static int fail(const cli *c, const char *src, const cg_error *err) {
    cli_error(c, "%s: %s", src, err->msg);
    if (err->code == CG_ERR_INVALID && (strstr(err->msg, "GiB") || strstr(err->msg, "unbounded")))
        return CG_EXIT_USAGE;
    return err->code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
}

static void report(const cli *c, const cg_volume *v, const cg_sdf_mesh_info *mi, double seconds) {
    cg_volume_stats st;
    cg_volume_stats_compute(v, &st);
    int to_stdout = c->json && c->output && strcmp(c->output, "-");
    FILE *f = to_stdout ? stdout : stderr;
    if (c->json) {
        fprintf(f, "{\"voxel_size\": %.9g, \"band\": %.6g, \"active_voxels\": %llu, \"interior_voxels\": %llu, "
                   "\"leaves\": %u, \"bytes\": %llu, \"bytes_per_active_voxel\": %.3f",
                v->voxel, v->background / v->voxel, (unsigned long long)st.active_voxels,
                (unsigned long long)st.interior_voxels, st.leaves, (unsigned long long)st.bytes, st.bytes_per_active);
        if (mi)
            fprintf(f, ", \"triangles\": %u, \"skipped_triangles\": %u, \"boundary_edges\": %u, \"boundary_loops\": %u, "
                       "\"sign_regions\": %u, \"ambiguous_voxels\": %llu, \"overlap_voxels\": %llu",
                    mi->triangles, mi->skipped, mi->boundary_edges, mi->loops, mi->regions,
                    (unsigned long long)mi->ambiguous_voxels, (unsigned long long)mi->overlap_voxels);
        fprintf(f, ", \"seconds\": %.3f}\n", seconds);
        return;
    }
    if (c->quiet) return;
    fprintf(stderr, "%s: voxel %.6g, %llu active voxels (%.1f bytes each), %llu inside, %.3f s\n", c->prog, v->voxel,
            (unsigned long long)st.active_voxels, st.bytes_per_active, (unsigned long long)st.interior_voxels, seconds);
    if (mi && mi->skipped)
        fprintf(stderr, "%s: %u triangles skipped (a bad index or a non-finite corner)\n", c->prog, mi->skipped);
    if (mi && mi->loops)
        fprintf(stderr, "%s: open mesh: %u boundary loops (%u edges) closed by winding numbers\n", c->prog, mi->loops,
                mi->boundary_edges);
    if (mi && (mi->ambiguous_voxels || mi->overlap_voxels))
        fprintf(stderr,
                "%s: winding numbers far from 0 or 1 at %llu voxels (%.2f%%: holes' rims) and above 1.5 or below -0.5 at "
                "%llu (%.2f%%: overlapping or inverted shells); the sign there is the winding number's\n",
                c->prog, (unsigned long long)mi->ambiguous_voxels,
                st.active_voxels ? 100.0 * mi->ambiguous_voxels / st.active_voxels : 0.0,
                (unsigned long long)mi->overlap_voxels, st.active_voxels ? 100.0 * mi->overlap_voxels / st.active_voxels : 0.0);
}

/* The edits, in order; each makes a new exact band.  Exit status or 0. */
static int edit(const cli *c, const args *a, cg_volume *v) {
    for (int i = 0; i < a->nops; i++) {
        cg_volume_ops_options o = {0};
        o.threads = a->threads, o.max_memory = a->max_memory;
        /* the wide band until the last edit, then the band asked for */
        o.band = i + 1 < a->nops ? 0 : a->band > 0 ? a->band : 3;
        cg_volume out;
        cg_volume_init(&out, v->voxel, v->background, v->grid_class);
        cg_error err = {0};
        cg_result r = a->op[i] == 'o'   ? cg_volume_offset(v, a->op_r[i], &o, &out, &err)
                      : a->op[i] == 'O' ? cg_volume_open(v, a->op_r[i], &o, &out, &err)
                      : a->op[i] == 'C' ? cg_volume_close(v, a->op_r[i], &o, &out, &err)
                                        : cg_volume_redistance(v, &o, &out, &err);
        if (r) return fail(c, "edit", &err);
        cg_volume_move(v, &out);
    }
    return 0;
}

/* The band the edits need before they start: past the largest radius. */
static double edit_band(const args *a, double voxel) {
    double band = a->band > 0 ? a->band : 3, need = 0;
    for (int i = 0; i < a->nops; i++) need += a->op[i] == 'o' ? fabs(a->op_r[i]) : a->op[i] == 'r' ? 0 : 2 * a->op_r[i];
    return need > 0 ? fmax(band, need / voxel + 3) : band;
}

/* Looks like a file rather than an expression: it exists, or has no
 * operator or parenthesis. */
static int is_file(const char *s) {
    struct stat sb;
    if (!strcmp(s, "-") || stat(s, &sb) == 0) return 1;
    return !strpbrk(s, "()|&^~ ");
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs != 1) cli_usage_error(&c, "give one mesh or one expression");
    if (!a.resolution == !(a.voxel > 0)) cli_usage_error(&c, "give one of --resolution N or --voxel S");
    const char *in = c.inputs[0];
    double t0 = cli_now();
    cg_error err = {0};
    cg_volume v;
    cg_volume_init(&v, 1, 1, CG_VOL_LEVEL_SET);
    if (is_file(in)) {
        cg_mesh m;
        cli_read(&c, in, &m);
        cg_sdf_mesh_options o = {0};
        o.voxel = a.voxel > 0 ? a.voxel : cli_mesh_longest_side(&m, NULL) / (double)a.resolution;
        o.band = a.nops ? edit_band(&a, o.voxel) : a.band, o.dense = a.dense, o.unsigned_distance = a.unsigned_distance;
        if (a.nops && (a.dense || a.unsigned_distance)) cli_usage_error(&c, "edits need a signed band");
        o.threads = a.threads, o.max_memory = a.max_memory;
        if (c.progress) o.progress = progress, o.progress_user = &c;
        if (!(o.voxel > 0)) {
            cli_error(&c, "%s: the mesh has no extent: an empty volume", in);
            cli_write_volume(&c, &v);
            return CG_EXIT_DEFECTS;
        }
        cg_sdf_mesh_info mi;
        if (cg_sdf_from_mesh(&m, &o, &v, &mi, &err)) return fail(&c, in, &err);
        cli_progress_end(&c);
        cg_mesh_free(&m);
        int rc = edit(&c, &a, &v);
        if (rc) return rc;
        rc = cli_write_volume(&c, &v);
        if (rc) return rc;
        report(&c, &v, &mi, cli_now() - t0);
        if (!mi.triangles) {
            cli_error(&c, "%s: no usable triangle: the volume is empty", in);
            return CG_EXIT_DEFECTS;
        }
        cg_volume_free(&v);
        return CG_EXIT_OK;
    }

    /* an expression: every file in it becomes a field */
    cg_sdf s;
    cg_sdf_init(&s);
    if (cg_sdf_parse(in, &s, &err)) {
        cli_error(&c, "%s", err.msg);
        return CG_EXIT_USAGE;
    }
    uint32_t next = cg_sdf_external_count(&s);
    cg_volume *fields = calloc(next + 1, sizeof *fields);
    if (!fields) return cli_error(&c, "out of memory"), CG_EXIT_OUTPUT;
    double band = a.band > 0 ? a.band : 3;
    for (uint32_t i = 0; i < next; i++) {
        const char *name = cg_sdf_external_name(&s, i);
        cg_volume_init(&fields[i], 1, 1, CG_VOL_LEVEL_SET);
        if (cli_is_volume(&c, name)) {
            cli_read_volume(&c, name, &fields[i]);
        } else {
            if (!(a.voxel > 0)) cli_usage_error(&c, "an expression with meshes needs --voxel S");
            cg_mesh m;
            cli_read(&c, name, &m);
            cg_sdf_mesh_options o = {0};
            /* the band the expression is sampled with; the mesh's is wider (cg_sdf_bind_mesh) */
            o.voxel = a.voxel, o.band = edit_band(&a, a.voxel), o.threads = a.threads, o.max_memory = a.max_memory;
            if (cg_sdf_bind_mesh(&s, i, &m, &o, &fields[i], NULL, &err)) return fail(&c, name, &err);
            cg_mesh_free(&m);
            continue;
        }
        cg_sdf_field f = cg_volume_field(&fields[i]);
        if (cg_sdf_bind(&s, i, &f, &err)) return fail(&c, name, &err);
    }
    cg_sdf_volume_options so = {0};
    so.threads = a.threads, so.max_memory = a.max_memory;
    so.have_bounds = a.have_bounds;
    for (int k = 0; k < 3; k++) so.lo[k] = a.bounds[k], so.hi[k] = a.bounds[k + 3];
    so.voxel = a.voxel;
    if (!(so.voxel > 0)) {
        double lo[3], hi[3];
        if (a.have_bounds) memcpy(lo, so.lo, sizeof lo), memcpy(hi, so.hi, sizeof hi);
        else if (!cg_sdf_bounds(&s, lo, hi)) cli_usage_error(&c, "the expression is unbounded: give --bounds and --voxel");
        double L = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
        if (!(L > 0)) cli_usage_error(&c, "the expression is empty: give --voxel");
        so.voxel = L / (double)a.resolution;
    }
    so.band = a.nops ? edit_band(&a, so.voxel) : band;
    if (cg_volume_from_sdf(&s, &so, &v, &err)) return fail(&c, "expression", &err);
    int rc = edit(&c, &a, &v);
    if (rc) return rc;
    rc = cli_write_volume(&c, &v);
    if (rc) return rc;
    report(&c, &v, NULL, cli_now() - t0);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    for (uint32_t i = 0; i < next; i++) cg_volume_free(&fields[i]);
    free(fields);
    cg_sdf_free(&s);
    cg_volume_free(&v);
    if (!st.active_voxels) {
        cli_error(&c, "the expression's surface is empty: the volume is empty");
        return CG_EXIT_DEFECTS;
    }
    return CG_EXIT_OK;
}
