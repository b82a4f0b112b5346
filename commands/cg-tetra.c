/* cg-tetra - a closed surface's inside as tetrahedra (TetGen through
 * bridge/tetgen), checked before (cg_tet_surface.h) and after (cg_tet.h),
 * written as .vtu, .msh or TetGen's .node/.ele/.face, or its boundary as a
 * mesh (--surface). */
#include "cli.h"
#include "cg_tet.h"
#include "cg_tet_surface.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(CG_HAVE_TETGEN) && defined(__has_include)
#if __has_include("cg_tetgen.h")
#include "cg_tetgen.h"
#define HAVE_TETGEN 1
#endif
#endif
#ifndef HAVE_TETGEN
#define HAVE_TETGEN 0
#endif

static const char usage[] =
    "Usage: cg-tetra MESH [options] -o OUT\n"
    "Fill a closed surface with tetrahedra (TetGen's constrained Delaunay\n"
    "tetrahedrization, refined for quality on request).  The surface is checked\n"
    "first (closed, manifold, oriented outward, no degenerate face, no\n"
    "self-intersection) and refused unless --repair.\n"
    "  --quality Q        refine until every radius-edge ratio is <= Q (> 1; 1.414 is usual)\n"
    "  --min-dihedral D   and every dihedral angle >= D degrees (with or without --quality)\n"
    "  --max-volume V     no tet larger than V\n"
    "  --keep-boundary    no Steiner point on the surface: the boundary is the input's triangles\n"
    "  --repair           repair a surface that is no solid (cg-repair's steps, then a\n"
    "                     distance-field remesh when those cannot close it)\n"
    "  --surface          write the boundary of the tet mesh as a surface mesh instead\n"
    "  --time-limit S     stop TetGen after S seconds (default: none)\n"
    "  --json             the quality report as JSON on stdout\n"
    "OUT: .vtu (VTK XML, ParaView), .msh (Gmsh 4.1 ASCII), .node or .ele (TetGen:\n"
    "X.node + X.ele + X.face); with --surface any mesh format (or - for PLY).\n";

typedef struct args {
    double quality, min_dihedral, max_volume, time_limit;
    int keep_boundary, repair, surface;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--repair")) return a->repair = 1, 1;
    if (!strcmp(s, "--surface")) return a->surface = 1, 1;
    if (!strcmp(s, "--keep-boundary")) return a->keep_boundary = 1, 1;
    double *dst = !strcmp(s, "--quality") ? &a->quality
                  : !strcmp(s, "--min-dihedral") ? &a->min_dihedral
                  : !strcmp(s, "--max-volume") ? &a->max_volume
                  : !strcmp(s, "--time-limit") ? &a->time_limit
                                               : NULL;
    if (!dst) return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    double d;
    if (cli_parse_double(argv[i + 1], &d) || !(d > 0) || !isfinite(d))
        return cli_error(c, "%s: expected a positive number, got '%s'", s, argv[i + 1]), -1;
    /* TetGen's refinement does not end for ratios <= 1 or angles near 70.5 */
    if (dst == &a->quality && d <= 1) return cli_error(c, "--quality: the radius-edge bound must be > 1, got %g", d), -1;
    if (dst == &a->min_dihedral && d >= 70) return cli_error(c, "--min-dihedral: %g degrees cannot be met", d), -1;
    *dst = d;
    return 2;
}

/* the CGAL bridge's exact self-intersection count and repair hooks (NULL
 * without it) */
#define SELFINT_HOOKS cli_selfint_hooks()
#define SELFINT_COUNT (cli_selfint_hooks() ? cli_selfint_hooks()->count : NULL)

/* Write t (faces set to its boundary) to path: one file, or TetGen's set
 * closed together before any is renamed. */
static int write_tets(const cli *c, const cg_tetmesh *t, const char *path) {
    cg_tet_format fmt = cg_tet_format_by_path(path);
    cg_error err = {0};
    char names[3][CG_OUT_PATH_MAX];
    int n = 1;
    if (fmt == CG_TETFMT_TETGEN) {
        if (cg_tet_tetgen_names(path, names[0], names[1], names[2], sizeof names[0], &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            return CG_EXIT_OUTPUT;
        }
        n = 3;
    } else {
        snprintf(names[0], sizeof names[0], "%s", path);
    }
    cg_out o[3];
    memset(o, 0, sizeof o);
    cg_result r = CG_OK;
    for (int i = 0; i < n; i++) cli_out_open(c, names[i], &o[i]);
    for (int i = 0; i < n && r == CG_OK; i++) {
        if (fmt == CG_TETFMT_VTU) r = cg_tet_write_vtu(t, o[i].f, &err);
        else if (fmt == CG_TETFMT_MSH) r = cg_tet_write_msh(t, o[i].f, &err);
        else r = i == 0 ? cg_tet_write_node(t, o[i].f, &err) : i == 1 ? cg_tet_write_ele(t, o[i].f, &err)
                                                                   : cg_tet_write_face(t, o[i].f, &err);
        if (r == CG_OK) r = cg_out_close(&o[i], &err);
        if (r != CG_OK) cli_error(c, "%s: %s", names[i], err.msg);
    }
    if (r != CG_OK) {
        for (int i = 0; i < n; i++) cli_out_abort(&o[i]);
        return CG_EXIT_OUTPUT;
    }
    for (int i = 0; i < n; i++)
        if (cli_out_commit(c, &o[i]) != CG_EXIT_OK) {
            for (int j = i + 1; j < n; j++) cli_out_abort(&o[j]);
            return CG_EXIT_OUTPUT;
        }
    return CG_EXIT_OK;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs != 1) cli_usage_error(&c, "give one mesh");
    const char *out = c.output;
    if (!out && !a.surface) cli_usage_error(&c, "give -o OUT (.vtu, .msh, .node, .ele)");
    if (!out) out = "-";
    if (!a.surface && cg_tet_format_by_path(out) == CG_TETFMT_NONE) {
        cli_error(&c, "%s: unknown tet mesh format (.vtu, .msh, .node, .ele; --surface for a mesh)", out);
        return CG_EXIT_OUTPUT;
    }
    if (a.surface && cg_tet_format_by_path(out) != CG_TETFMT_NONE)
        cli_usage_error(&c, "--surface writes a surface mesh: %s names a tet mesh format", out);
    if (strcmp(out, "-")) cli_check_output(&c, out);
    if (!HAVE_TETGEN) {
        cli_error(&c, "built without the TetGen bridge (apt-get install libtet1.5-dev, then rebuild)");
        return CG_EXIT_USAGE;
    }
#if HAVE_TETGEN
    const char *in = c.inputs[0];
    const char *name = strcmp(in, "-") ? in : "<stdin>";
    double t0 = cli_now();
    cg_mesh m;
    cli_read(&c, in, &m);
    cg_error err = {0};
    cg_verdict v;
    char why[256];
    cli_progress(&c, "checking the surface", -1);
    if (cg_tet_check_surface(&m, SELFINT_COUNT, &v, NULL, NULL, why, sizeof why, &err) != CG_OK) {
        cli_progress_end(&c);
        cli_error(&c, "%s: %s", name, err.msg);
        return CG_EXIT_INPUT;
    }
    int repaired = 0, sdf = 0;
    char first_why[256];
    snprintf(first_why, sizeof first_why, "%s", why);
    if (v != CG_VERDICT_OK && v != CG_VERDICT_UNCHECKED) {
        if (!a.repair) {
            cli_progress_end(&c);
            cli_error(&c, "%s: not a solid's boundary: %s (--repair makes it one)", name, why);
            return CG_EXIT_INPUT;
        }
        cli_progress(&c, "repairing", -1);
        cg_tet_repair_info ri;
        if (cg_tet_repair_surface(&m, SELFINT_HOOKS, SELFINT_COUNT, 0, &ri, &err) != CG_OK ||
            cg_tet_check_surface(&m, SELFINT_COUNT, &v, NULL, NULL, why, sizeof why, &err) != CG_OK) {
            cli_progress_end(&c);
            cli_error(&c, "%s: repair failed: %s", name, err.msg);
            return CG_EXIT_INPUT;
        }
        repaired = 1, sdf = ri.sdf_used;
        if (v != CG_VERDICT_OK && v != CG_VERDICT_UNCHECKED) {
            cli_progress_end(&c);
            cli_error(&c, "%s: still not a solid's boundary after repair: %s", name, why);
            return CG_EXIT_DEFECTS;
        }
    }
    cg_tetgen_options to = {.quality = a.quality, .min_dihedral = a.min_dihedral, .max_volume = a.max_volume,
                            .keep_boundary = a.keep_boundary, .quiet = !c.verbose, .verbose = c.verbose,
                            .isolate = 1, .time_limit = a.time_limit, .regions = 1};
    char sw[128];
    cg_tetgen_switches(&to, sw, sizeof sw);
    cg_tetmesh t;
    cg_result r;
    double surf_volume = 0, t_check = 0, t_tet = 0;
    uint32_t surf_tris = 0, surf_points = 0, cavity = 0;
    for (;;) {
        cg_report rep;
        if (cg_report_compute(&m, NULL, &rep, &err) != CG_OK) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_INPUT;
        }
        surf_volume = rep.volume;
        cg_report_free(&rep);
        t_check = cli_now();
        cg_tet_input ti;
        if (cg_tet_input_from_mesh(&m, &ti, &err) != CG_OK) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_INPUT;
        }
        cli_progress(&c, "tetrahedralizing", -1);
        r = cg_tetgen_tetrahedralize(ti.pts, ti.np, ti.tris, ti.ntri, &to, &t, &err);
        surf_tris = ti.ntri, surf_points = ti.np, cavity = 0;
        t_tet = cli_now();
        if (r == CG_OK) {
            /* TetGen fills the cavities of hollow solids too: keep the regions inside */
            float *fp = malloc(3 * sizeof *fp * ((size_t)ti.np + 1));
            if (!fp) r = cg_error_set(&err, CG_ERR_NOMEM, "out of memory");
            for (size_t i = 0; fp && i < 3 * (size_t)ti.np; i++) fp[i] = (float)ti.pts[i];
            if (fp) r = cg_tet_keep_inside(&t, fp, ti.np, ti.tris, ti.ntri, &cavity, &err);
            free(fp);
            if (r == CG_OK && t.nt == 0) r = cg_error_set(&err, CG_ERR_TOPOLOGY, "no tetrahedron is inside the surface");
        }
        cg_tet_input_free(&ti);
        /* a surface that passed the checks and still fails TetGen (a crash
         * on self-intersections too large to check): with --repair, once
         * more through the distance-field remesh */
        if (r == CG_OK || r == CG_ERR_NOMEM || !a.repair || sdf) break;
        cli_error(&c, "%s: %s; remeshing through the distance field (--repair)", name, err.msg);
        cli_progress(&c, "remeshing", -1);
        if (cg_tet_remesh_surface(&m, 0, &err) != CG_OK) break;
        repaired = 1, sdf = 1;
        memset(&err, 0, sizeof err);
    }
    cg_mesh_free(&m);
    cli_progress_end(&c);
    if (r != CG_OK) {
        cli_error(&c, "%s: %s", name, err.msg);
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    cg_tet_quality q;
    uint32_t nonmanifold = 0;
    if (cg_tet_quality_compute(&t, &q, &err) != CG_OK ||
        cg_tet_boundary_faces(&t, NULL, &t.faces, &t.nb, &nonmanifold, &err) != CG_OK) {
        cli_error(&c, "%s: %s", name, err.msg);
        return CG_EXIT_OUTPUT;
    }
    double vol_err = surf_volume != 0 ? (q.volume - surf_volume) / fabs(surf_volume) : 0;
    /* never a broken mesh with exit 0 */
    const char *bad = q.negative ? "negative-volume tets" : q.zero ? "zero-volume tets"
                    : nonmanifold ? "faces shared by more than two tets"
                    : fabs(vol_err) > 1e-3 ? "a volume that differs from the surface's" : NULL;
    if (bad) {
        cli_error(&c, "%s: TetGen's result has %s (%u negative, %u zero, %u non-manifold faces, volume %.9g vs %.9g): "
                      "nothing written", name, bad, q.negative, q.zero, nonmanifold, q.volume, surf_volume);
        return CG_EXIT_DEFECTS;
    }
    int rc;
    if (a.surface) {
        cg_mesh b;
        if (cg_tet_boundary(&t, NULL, &b, NULL, &err) != CG_OK) {
            cli_error(&c, "%s: %s", name, err.msg);
            return CG_EXIT_OUTPUT;
        }
        cg_write_options wo = {0};
        rc = cli_write(&c, &b, &wo);
        cg_mesh_free(&b);
    } else {
        rc = write_tets(&c, &t, out);
    }
    if (rc != CG_EXIT_OK) return rc;
    double t_end = cli_now();
    if (c.json) {
        FILE *f = strcmp(out, "-") ? stdout : stderr;
        fprintf(f, "{\"input\": ");
        cg_json_string(f, name);
        fprintf(f, ", \"output\": ");
        cg_json_string(f, out);
        fprintf(f, ", \"switches\": \"%s\", \"repaired\": %s, \"sdf_remesh\": %s, \"input_problem\": ", sw,
                repaired ? "true" : "false", sdf ? "true" : "false");
        cg_json_string(f, repaired ? first_why : NULL);
        fprintf(f, ", \"selfint_checked\": %s, \"surface\": {\"points\": %u, \"triangles\": %u, \"volume\": %.17g}, "
                   "\"tets\": ", cli_selfint_hooks() ? "true" : "false", surf_points, surf_tris, surf_volume);
        cg_tet_quality_print_json(&q, f);
        fprintf(f, ", \"cavity_tets_dropped\": %u", cavity);
        fprintf(f, ", \"volume_error\": %.3g, \"tets_per_second\": %.0f, \"seconds\": {\"check\": %.3f, "
                   "\"tetgen\": %.3f, \"write\": %.3f, \"total\": %.3f}}\n",
                vol_err, t_tet > t_check ? q.tets / (t_tet - t_check) : 0, t_check - t0, t_tet - t_check,
                t_end - t_tet, t_end - t0);
    } else if (!c.quiet) {
        if (repaired) fprintf(stderr, "%s: %s: repaired (%s)%s\n", c.prog, name, first_why, sdf ? " by a distance-field remesh" : "");
        fprintf(stderr, "%s: %s: %u triangles -> %u tets on %u points (-%s) in %.3f s, %.0f tets/s\n", c.prog, name,
                surf_tris, q.tets, q.points, sw, t_tet - t_check, t_tet > t_check ? q.tets / (t_tet - t_check) : 0);
        fprintf(stderr, "  %u boundary faces; volume %.9g (surface %.9g, %+.2g)\n", q.boundary_faces, q.volume,
                surf_volume, vol_err);
        if (cavity) fprintf(stderr, "  %u tets of cavities (outside the surface) dropped\n", cavity);
        fprintf(stderr, "  dihedral %.3f .. %.3f deg, radius-edge max %.4f (mean %.4f); %u negative, %u zero tets\n",
                q.min_dihedral, q.max_dihedral, q.max_radius_edge, q.mean_radius_edge, q.negative, q.zero);
        if (!cli_selfint_hooks()) fprintf(stderr, "  (self-intersections were left to TetGen: no CGAL bridge)\n");
    }
    cg_tetmesh_free(&t);
    return CG_EXIT_OK;
#endif
}
