/* cg-csg - mesh booleans: exact by winding numbers (cg_csg.h), or through
 * signed distance fields (cg_csg_sdf.h).  Parse, read, call, verify, report. */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cg_csg.h"
#include "cg_geom.h"
#include "cg_csg_sdf.h"
#include "cg_sdf.h"

static const char usage[] =
    "Usage: cg-csg union|intersection|difference|xor MESH MESH... [-o OUT]\n"
    "       cg-csg 'EXPRESSION' [-o OUT]\n"
    "The boolean of solids, exactly: intersections in exact arithmetic, inside\n"
    "meaning a positive winding number, so overlapping shells, small holes and\n"
    "self-intersections give the answer their winding numbers define.  The\n"
    "result is a closed, oriented, self-intersection-free triangle mesh, else\n"
    "exit 1.  EXPRESSION: mesh files with | (union), & (intersection, binds\n"
    "tighter), - (difference), ^ (symmetric difference) and parentheses, e.g.\n"
    "'a.ply - (b.ply | c.stl) & d.obj'; names with - or spaces in quotes.\n"
    "difference A B C is A - (B | C).\n"
    "  --method exact|sdf  exact (default) or signed distance fields (--voxel S)\n"
    "  --voxel S           voxel size of --method sdf\n"
    "  --no-groups         no group per input (faces keep their input as a group)\n"
    "  --threads N         threads (default: all cores)\n"
    "  --cut auto|hook     auto (default): transversal crossings cut in C, the rest\n"
    "                      in the exact kernel (CGAL); hook: everything in CGAL\n"
    "Prints the counts on stderr (--json: a JSON line).\n";

typedef struct args {
    int sdf, no_groups, threads, cut_in_hook;
    double voxel;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    if (!strcmp(argv[i], "--method") && i + 1 < argc) {
        if (!strcmp(argv[i + 1], "sdf")) a->sdf = 1;
        else if (!strcmp(argv[i + 1], "exact")) a->sdf = 0;
        else cli_usage_error(c, "--method takes exact or sdf, not '%s'", argv[i + 1]);
        return 2;
    }
    if (!strcmp(argv[i], "--voxel") && i + 1 < argc) {
        if (cli_parse_double(argv[i + 1], &a->voxel) || !(a->voxel > 0) || !isfinite(a->voxel))
            cli_usage_error(c, "--voxel takes a size > 0, not '%s'", argv[i + 1]);
        return 2;
    }
    if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
        unsigned long n;
        if (cli_parse_uint(argv[i + 1], &n) || n < 1 || n > 64) cli_usage_error(c, "--threads takes 1..64");
        a->threads = (int)n;
        return 2;
    }
    if (!strcmp(argv[i], "--cut") && i + 1 < argc) {
        if (!strcmp(argv[i + 1], "hook")) a->cut_in_hook = 1;
        else if (!strcmp(argv[i + 1], "auto")) a->cut_in_hook = 0;
        else cli_usage_error(c, "--cut takes auto or hook, not '%s'", argv[i + 1]);
        return 2;
    }
    if (!strcmp(argv[i], "--no-groups")) return a->no_groups = 1, 1;
    return 0;
}

/* The n-ary form as an expression: op folded left (difference: the
 * first minus the union of the rest). */
static int nary(cg_sdf *s, const char *op, const char *const *files, int n, cg_error *err) {
    cg_sdf_kind k = !strcmp(op, "union") ? CG_SDF_UNION
                    : !strcmp(op, "intersection") ? CG_SDF_INTERSECTION
                    : !strcmp(op, "difference") ? CG_SDF_DIFFERENCE
                    : CG_SDF_XOR;
    int32_t acc = cg_sdf_external(s, files[0]), rest = -1;
    for (int i = 1; i < n; i++) {
        int32_t x = cg_sdf_external(s, files[i]);
        if (k == CG_SDF_DIFFERENCE) rest = rest < 0 ? x : cg_sdf_op(s, CG_SDF_UNION, rest, x, 0);
        else acc = cg_sdf_op(s, k, acc, x, 0);
    }
    if (k == CG_SDF_DIFFERENCE) acc = cg_sdf_op(s, k, acc, rest, 0);
    return cg_sdf_finish(s, acc, err) == CG_OK;
}

static void progress(void *user, const char *what, double f) { cli_progress(user, what, f); }

/* --method sdf: the expression on the meshes' distance fields, contoured;
 * the result is closed and manifold by construction (marching cubes). */
static int sdf_method(cli *c, const args *a, cg_sdf *e, const cg_mesh *const *in, uint32_t n, double t0) {
    if (!(a->voxel > 0)) cli_usage_error(c, "--method sdf needs --voxel S");
    cg_csg_sdf_options so = {0};
    so.voxel = a->voxel, so.threads = a->threads;
    if (c->progress) so.progress = progress, so.progress_user = c;
    cg_mesh out;
    cg_mesh_init(&out);
    cg_csg_sdf_info si;
    cg_error err = {0};
    cg_result r = cg_csg_sdf(e, in, n, &so, &out, &si, &err);
    cli_progress_end(c);
    if (r) {
        cli_error(c, "%s", err.msg);
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_DEFECTS;
    }
    int rc = cli_write(c, &out, NULL);
    if (rc) return rc;
    double vol = cg_mesh_signed_volume(&out);
    double secs = cli_now() - t0;
    if (c->json) {
        FILE *f = (!c->output || !strcmp(c->output, "-")) ? stderr : stdout;
        fprintf(f, "{\"method\": \"sdf\", \"inputs\": %u, \"voxel\": %.9g, \"vertices\": %u, \"faces\": %u, "
                   "\"volume\": %.17g, \"closed\": true, \"manifold\": true, \"active_voxels\": %llu, \"seconds\": %.4f}\n",
                n, a->voxel, out.nv, out.nf, vol, (unsigned long long)si.active_voxels, secs);
    } else if (!c->quiet) {
        fprintf(stderr, "%s: sdf at voxel %g: %u faces, volume %.6g, %.3f s\n", c->prog, a->voxel, out.nf, vol, secs);
    }
    cg_mesh_free(&out);
    return CG_EXIT_OK;
}

static int is_op(const char *s) {
    return !strcmp(s, "union") || !strcmp(s, "intersection") || !strcmp(s, "difference") || !strcmp(s, "xor");
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a = {0};
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs < 1) cli_usage_error(&c, "give an operation and meshes, or an expression");
    double t0 = cli_now();
    cg_error err = {0};
    cg_sdf e;
    cg_sdf_init(&e);
    if (is_op(c.inputs[0])) {
        if (c.ninputs < 3) cli_usage_error(&c, "%s needs at least two meshes", c.inputs[0]);
        if (!nary(&e, c.inputs[0], c.inputs + 1, c.ninputs - 1, &err)) cli_usage_error(&c, "%s", err.msg);
    } else {
        if (c.ninputs > 1) cli_usage_error(&c, "one expression, or an operation and meshes ('%s' is not one)", c.inputs[0]);
        if (cg_sdf_parse(c.inputs[0], &e, &err)) cli_usage_error(&c, "%s", err.msg);
    }
    if (!a.sdf && cg_csg_check_expression(&e, &err)) cli_usage_error(&c, "%s", err.msg + strlen("csg: "));
    uint32_t n = cg_sdf_external_count(&e);
    if (!n) cli_usage_error(&c, "the expression names no mesh");
    cg_mesh *m = calloc(n, sizeof *m);
    const cg_mesh **in = calloc(n, sizeof *in);
    if (!m || !in) return cli_error(&c, "out of memory"), CG_EXIT_OUTPUT;
    for (uint32_t i = 0; i < n; i++) {
        cli_read(&c, cg_sdf_external_name(&e, i), &m[i]); /* exits on bad input, naming it */
        in[i] = &m[i];
    }
    cg_mesh out;
    cg_mesh_init(&out);
    if (a.sdf) return sdf_method(&c, &a, &e, in, n, t0);
    uint32_t *origin = NULL;
    cg_csg_info info;
    memset(&info, 0, sizeof info);
    cg_csg_options o = {0};
    o.threads = a.threads, o.hooks = cli_csg_hooks(), o.cut_in_hook = a.cut_in_hook;
    if (c.progress) o.progress = progress, o.progress_user = &c;
    cg_result r = cg_csg_boolean(in, n, &e, &o, &out, &origin, &info, &err);
    cli_progress_end(&c);
    if (r) {
        /* "csg: input N ...": name the file */
        const char *msg = strncmp(err.msg, "csg: ", 5) ? err.msg : err.msg + 5;
        unsigned k = 0;
        int at = 0;
        if (sscanf(msg, "input %u%n", &k, &at) == 1 && k >= 1 && k <= n)
            cli_error(&c, "%s:%s", cg_sdf_external_name(&e, k - 1), msg + at);
        else
            cli_error(&c, "%s", msg);
        /* inputs that make no boolean (no volume) are a verdict, not a read error */
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : r == CG_ERR_UNSUPPORTED ? CG_EXIT_USAGE : CG_EXIT_DEFECTS;
    }
    /* faces keep their input as a group */
    if (!a.no_groups && out.nf) {
        out.group = malloc((size_t)out.nf * sizeof *out.group);
        for (uint32_t i = 0; out.group && i < n; i++) {
            char *lab = cli_file_label(cg_sdf_external_name(&e, i));
            if (!lab || cg_names_intern(&out.group_names, &out.ngroup_names, lab, strlen(lab)) != i) {
                free(lab);
                free(out.group), out.group = NULL;
                break;
            }
            free(lab);
        }
        for (uint32_t f = 0; out.group && f < out.nf; f++) out.group[f] = origin[2 * f];
    }
    if (info.open_inputs && !c.quiet)
        fprintf(stderr, "%s: note: %u input%s not closed: the result is what its winding numbers define\n", c.prog,
                info.open_inputs, info.open_inputs > 1 ? "s are" : " is");
    /* the verdict, measured by the library on the result's indices:
     * closed (every edge once each way, so oriented), manifold (split where
     * parts touch), no crossing left after rounding */
    int valid = info.crossings_left == 0 && (out.nf == 0 || (info.closed && info.manifold && info.volume > 0));
    int rc = cli_write(&c, &out, NULL);
    if (rc) return rc;
    double secs = cli_now() - t0;
    if (c.json) {
        FILE *f = (!c.output || !strcmp(c.output, "-")) ? stderr : stdout;
        fprintf(f,
                "{\"method\": \"exact\", \"inputs\": %u, \"vertices\": %u, \"faces\": %u, \"volume\": %.17g, "
                "\"closed\": %s, \"manifold\": %s, \"oriented\": %s, \"crossings\": %llu, \"open_inputs\": %u, "
                "\"triangles_in\": %u, \"degenerate_dropped\": %u, \"candidates\": %llu, \"pairs\": %llu, "
                "\"cut\": %u, \"cut_fast\": %u, \"hook_pairs\": %llu, \"retries\": %u, \"patches\": %u, \"exact_rays\": %u, \"rounds\": %u, \"seconds_pairs\": %.4f, \"seconds_cut\": %.4f, "
                "\"seconds_classify\": %.4f, \"seconds_boolean\": %.4f, \"seconds\": %.4f}\n",
                n, out.nv, out.nf, info.volume, info.closed ? "true" : "false", info.manifold ? "true" : "false",
                info.closed ? "true" : "false", (unsigned long long)info.crossings_left, info.open_inputs,
                info.triangles_in, info.degenerate, (unsigned long long)info.candidates,
                (unsigned long long)info.pairs, info.cut, info.cut_fast, (unsigned long long)info.hook_pairs, info.retries, info.patches, info.hook_rays, info.rounds, info.seconds_pairs, info.seconds_cut, info.seconds_classify,
                info.seconds_total, secs);
    } else if (!c.quiet) {
        fprintf(stderr, "%s: %u inputs, %u triangles in; %llu pairs meet, %u cut; %u faces, volume %.6g, %.3f s\n",
                c.prog, n, info.triangles_in, (unsigned long long)info.pairs, info.cut, out.nf, info.volume, secs);
    }
    if (!valid) {
        cli_error(&c, "the result is not a valid solid: %llu boundary edges, %llu non-manifold edges, %llu non-manifold "
                      "vertices, %llu crossing pairs left after rounding%s",
                  (unsigned long long)info.boundary_edges, (unsigned long long)info.nonmanifold_edges,
                  (unsigned long long)info.nonmanifold_vertices, (unsigned long long)info.crossings_left,
                  info.volume > 0 ? "" : ", inside out (volume <= 0: open inputs whose winding numbers define no solid)");
        return CG_EXIT_DEFECTS;
    }
    for (uint32_t i = 0; i < n; i++) cg_mesh_free(&m[i]);
    free(m), free(in), free(origin);
    cg_mesh_free(&out);
    cg_sdf_free(&e);
    return CG_EXIT_OK;
}
