/* cg-contour - the iso-surface of a volume as a triangle mesh (marching
 * cubes or manifold dual contouring), or its occupied voxels as merged
 * cube faces.  The algorithms are lib/volume/cg_contour.c, contour_mc.c,
 * contour_dc.c and cg_cubes.c. */
#include "cli.h"
#include "cg_contour.h"
#include "cg_cubes.h"
#include "cg_report.h"

#include <math.h>
#include <string.h>
#include <time.h>

static const char usage[] =
    "Usage: cg-contour [options] [VOLUME]\n"
    "The iso-surface of a volume (.cgv, .vdb, NRRD, MetaImage) as a closed, oriented triangle mesh.\n"
    "  --iso V           the iso value (default 0: a level set's surface)\n"
    "  --method mc|dc|cubes  marching cubes (default), manifold dual contouring\n"
    "                    (sharp edges and corners, one vertex per cell sheet), or\n"
    "                    the occupied voxels as cubes, coplanar faces merged into\n"
    "                    rectangles (occupied: fog > iso, level set < iso)\n"
    "  --no-merge        cubes: one quad per voxel face\n"
    "  --polygons        cubes: the rectangles as polygons, not triangles\n"
    "  --adaptivity A    simplify afterwards within A voxels (Hausdorff); kept only\n"
    "                    when still a closed manifold\n"
    "  --threads N       worker threads (default 2)\n"
    "Prints triangles, vertices, closed and seconds on stderr (--json: on stdout).\n"
    "Exit 1 when the result is not a closed, oriented 2-manifold, or empty.\n";

typedef struct args {
    cg_contour_options o;
    int cubes, no_merge, polygons;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--no-merge")) return a->no_merge = 1, 1;
    if (!strcmp(s, "--polygons")) return a->polygons = 1, 1;
    if (strcmp(s, "--iso") && strcmp(s, "--method") && strcmp(s, "--adaptivity") && strcmp(s, "--threads"))
        return 0;
    if (i + 1 >= argc) { cli_error(c, "option %s needs a value", s); return -1; }
    const char *v = argv[i + 1];
    double d;
    unsigned long u;
    if (!strcmp(s, "--method")) {
        if (!strcmp(v, "mc")) a->o.method = CG_CONTOUR_MC;
        else if (!strcmp(v, "dc")) a->o.method = CG_CONTOUR_DC;
        else if (!strcmp(v, "cubes")) a->cubes = 1;
        else { cli_error(c, "--method: expected mc, dc or cubes, got '%s'", v); return -1; }
        return 2;
    }
    if (!strcmp(s, "--threads")) {
        if (cli_parse_uint(v, &u) || u == 0 || u > 64) {
            cli_error(c, "--threads: expected an integer from 1 to 64, got '%s'", v);
            return -1;
        }
        a->o.threads = (int)u;
        return 2;
    }
    if (cli_parse_double(v, &d) || !isfinite(d)) {
        cli_error(c, "%s: expected a number, got '%s'", s, v);
        return -1;
    }
    if (!strcmp(s, "--iso")) {
        a->o.iso = d;
    } else {
        if (d < 0) { cli_error(c, "--adaptivity: expected a non-negative number, got '%s'", v); return -1; }
        a->o.adaptivity = d;
    }
    return 2;
}

static void progress(void *user, const char *step, double done) { cli_progress(user, step, done); }


int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs > 1) cli_usage_error(&c, "one volume file expected");
    if (a.cubes && a.o.adaptivity > 0) cli_usage_error(&c, "--adaptivity is for mc and dc, not cubes");
    if ((a.no_merge || a.polygons) && !a.cubes) cli_usage_error(&c, "--no-merge and --polygons are for --method cubes");
    const char *name = c.ninputs ? c.inputs[0] : "-"; /* a pipe: cg-voxelize ... | cg-contour */
    double t0 = cli_now();
    cg_volume v;
    cli_read_volume(&c, name, &v);
    if (c.progress) {
        a.o.progress = progress;
        a.o.progress_user = &c;
    }
    double t1 = cli_now();
    cg_mesh out;
    cg_mesh_init(&out);
    cg_contour_info info;
    memset(&info, 0, sizeof info);
    cg_cubes_info cinfo;
    memset(&cinfo, 0, sizeof cinfo);
    cg_error err = {0};
    cg_result r;
    if (a.cubes) {
        cg_cubes_options co = {a.o.iso, a.no_merge, a.polygons, (unsigned)a.o.threads};
        r = cg_volume_cubes(&v, &co, &out, &cinfo, &err);
    } else {
        r = cg_volume_contour(&v, &a.o, &out, &info, &err);
    }
    cli_progress_end(&c);
    if (r != CG_OK) {
        cli_error(&c, "%s: %s", name, err.msg);
        cg_volume_free(&v);
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    /* a fog volume (density, CT / MRI intensities) is dense inside: its
     * surface faces towards decreasing values, so the mesh is turned
     * outward (the contour faces towards increasing values) */
    if (v.grid_class == CG_VOL_FOG && !a.cubes && !out.offsets) {
        for (uint32_t f = 0; f < out.nf; f++) {
            uint32_t t = out.corners[3 * f + 1];
            out.corners[3 * f + 1] = out.corners[3 * f + 2];
            out.corners[3 * f + 2] = t;
        }
        if (out.nrm)
            for (size_t q = 0; q < 3 * (size_t)out.nv; q++) out.nrm[q] = -out.nrm[q];
    }
    double t2 = cli_now();
    /* the verdict is measured, not assumed: closed, manifold, oriented */
    cg_report rep;
    cg_report_options ro = {0, 0, 0};
    if (cg_report_compute(&out, &ro, &rep, &err) != CG_OK) {
        cli_error(&c, "%s: %s", name, err.msg);
        return CG_EXIT_OUTPUT;
    }
    int empty = out.nf == 0;
    int good = !empty && rep.closed && rep.manifold && rep.oriented;
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    cli_write(&c, &out, NULL);
    double t3 = cli_now();
    const char *method = a.cubes ? "cubes" : a.o.method == CG_CONTOUR_DC ? "dc" : "mc";
    /* cubes are polygons: the triangles they make, and the faces */
    uint64_t ntri = out.nf;
    if (out.offsets) ntri = out.ncorners - 2 * (uint64_t)out.nf;
    if (c.json) {
        FILE *f = (!c.output || !strcmp(c.output, "-")) ? stderr : stdout; /* stdout may carry the mesh */
        fprintf(f, "{\"source\": ");
        cg_json_string(f, name);
        fprintf(f, ", \"method\": \"%s\", \"iso\": %.9g, \"triangles\": %llu, \"faces\": %u, \"vertices\": %u, "
                   "\"extra_vertices\": %u, \"closed\": %s, \"manifold\": %s, \"oriented\": %s, \"euler\": %lld, "
                   "\"components\": %u, \"volume\": %.9g, \"area\": %.9g, \"blocks\": %llu, \"cells\": %llu, "
                   "\"surface_cells\": %llu, \"adaptivity\": %.9g, \"simplified\": %s, \"triangles_before\": %u, "
                   "\"seconds\": %.3f, \"read_seconds\": %.3f, \"contour_seconds\": %.3f, \"write_seconds\": %.3f",
                method, a.o.iso, (unsigned long long)ntri, out.nf, out.nv, info.extra_vertices, rep.closed ? "true" : "false",
                rep.manifold ? "true" : "false", rep.oriented ? "true" : "false", (long long)rep.euler,
                rep.components, rep.volume, rep.area, (unsigned long long)info.blocks,
                (unsigned long long)info.cells, (unsigned long long)info.surface_cells, a.o.adaptivity,
                info.simplified ? "true" : "false", info.triangles_before, t3 - t0, t1 - t0, t2 - t1, t3 - t2);
        if (a.cubes)
            fprintf(f, ", \"occupied_voxels\": %llu, \"unit_faces\": %llu, \"split_vertices\": %u",
                    (unsigned long long)cinfo.voxels, (unsigned long long)cinfo.unit_faces, cinfo.split_vertices);
        fprintf(f, "}\n");
    } else if (!c.quiet) {
        if (empty)
            fprintf(stderr, "%s: %s: no surface at iso %.6g (active values span %.6g .. %.6g): empty mesh, %.3f s\n",
                    c.prog, name, a.o.iso, st.active_voxels ? st.value_min : v.background,
                    st.active_voxels ? st.value_max : v.background, t3 - t0);
        else
            fprintf(stderr, "%s: %s: %u %s, %u vertices, %s%s, %.3f s\n", c.prog, method, out.nf,
                    a.cubes ? "faces" : "triangles", out.nv,
                    good ? "closed manifold" : "NOT a closed oriented manifold",
                    info.simplified ? ", simplified" : (a.o.adaptivity > 0 ? ", not simplified (no smaller mesh kept the bound and the manifold)" : ""),
                    t3 - t0);
    }
    cg_report_free(&rep);
    cg_mesh_free(&out);
    cg_volume_free(&v);
    return good ? CG_EXIT_OK : CG_EXIT_DEFECTS;
}
