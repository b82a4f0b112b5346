/* cg-simplify - reduce a triangle mesh by quadric edge collapse (or grid
 * clustering with --sloppy).  The algorithm is lib/surface/cg_simplify.c. */
#include "cli.h"
#include "cg_simplify.h"
#include "cg_simplify_within.h"

#include <string.h>
#include <time.h>

static const char usage[] =
    "Usage: cg-simplify [options] [FILE]\n"
    "Simplify a mesh by quadric edge collapse (Garland-Heckbert) with optimal\n"
    "placement; manifold input gives manifold output, seams are kept.\n"
    "  --ratio R             keep R of the faces (0 < R <= 1; default 0.5)\n"
    "  --faces N             keep N faces\n"
    "  --error E             keep the Hausdorff distance to the input (measured\n"
    "                        as cg-distance does) within E, a fraction of the\n"
    "                        bounding-box diagonal; with no face target, go as\n"
    "                        far as E allows\n"
    "  --quadric-error E     the faster, looser limit: stop before the quadric\n"
    "                        error (an RMS distance to merged planes) exceeds E\n"
    "  --lock-boundary       never move or remove boundary vertices\n"
    "  --attribute-weight W  weight of uv/normal/colour changes (default 0.01; 0 = off)\n"
    "  --sloppy              grid vertex clustering: much faster, no manifold guarantee\n"
    "  --threads N           worker threads (default 2)\n"
    "Prints the achieved face count and error on stderr (--json: on stdout).\n"
    "Exit 1 when a face target could not be reached within 1%.\n";

typedef struct args {
    cg_simplify_options o;
    int have_target;
    double max_distance;  /* --error: measured Hausdorff bound, 0 = none */
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--lock-boundary")) { a->o.flags |= CG_SIMPLIFY_LOCK_BOUNDARY; return 1; }
    if (!strcmp(s, "--sloppy")) { a->o.flags |= CG_SIMPLIFY_SLOPPY; return 1; }
    if (strcmp(s, "--ratio") && strcmp(s, "--faces") && strcmp(s, "--error") && strcmp(s, "--quadric-error") &&
        strcmp(s, "--attribute-weight") && strcmp(s, "--threads"))
        return 0;
    if (i + 1 >= argc) { cli_error(c, "option %s needs a value", s); return -1; }
    const char *v = argv[i + 1];
    double d;
    unsigned long u;
    if (!strcmp(s, "--faces") || !strcmp(s, "--threads")) {
        if (cli_parse_uint(v, &u) || u == 0 || u > UINT32_MAX) {
            cli_error(c, "%s: expected a positive integer, got '%s'", s, v);
            return -1;
        }
        if (s[2] == 'f') { a->o.target_faces = (uint32_t)u; a->have_target = 1; }
        else a->o.threads = (int)(u > 64 ? 64 : u);
        return 2;
    }
    if (cli_parse_double(v, &d) || !(d >= 0)) {
        cli_error(c, "%s: expected a non-negative number, got '%s'", s, v);
        return -1;
    }
    if (!strcmp(s, "--ratio")) {
        if (!(d > 0 && d <= 1)) { cli_error(c, "--ratio: expected 0 < R <= 1, got '%s'", v); return -1; }
        a->o.ratio = d;
        a->have_target = 1;
    } else if (!strcmp(s, "--error")) {
        a->max_distance = d;
    } else if (!strcmp(s, "--quadric-error")) {
        a->o.max_error = d;
    } else {
        a->o.attribute_weight = d > 0 ? d : -1;
    }
    return 2;
}

static void progress(void *user, double done) { cli_progress(user, "simplifying", done); }


int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs > 1) cli_usage_error(&c, "one input file at most");
    if (!a.have_target && !(a.o.max_error > 0) && !(a.max_distance > 0)) a.o.ratio = 0.5;
    if (a.max_distance > 0 && (a.o.flags & CG_SIMPLIFY_SLOPPY))
        cli_usage_error(&c, "--error bounds the collapse mode; --sloppy takes a face target");
    cg_mesh m, out;
    cg_mesh_init(&out);
    double t0 = cli_now();
    cli_read(&c, c.ninputs ? c.inputs[0] : "-", &m);
    if (c.progress) {
        a.o.progress = progress;
        a.o.progress_user = &c;
    }
    cg_simplify_stats st;
    cg_error err = {0};
    double t1 = cli_now();
    cg_simplify_within_stats ws = {0, 0, 0};
    cg_result r = a.max_distance > 0 ? cg_simplify_within(&m, &out, &a.o, a.max_distance, &st, &ws, &err)
                                     : cg_simplify(&m, &out, &a.o, &st, &err);
    if (r != CG_OK) {
        cli_error(&c, "%s: %s", c.ninputs ? c.inputs[0] : "<stdin>", err.msg);
        return err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    double t2 = cli_now();
    cli_progress_end(&c);
    cg_mesh_free(&m);
    cli_write(&c, &out, NULL);
    double t3 = cli_now();
    /* A face target counts as met within 1% (or when the error limit stopped us). */
    int met = !a.have_target || out.nf <= st.target_faces + st.target_faces / 100 + 1 ||
              (a.o.max_error > 0 && st.error <= a.o.max_error) || a.max_distance > 0;
    char hd[64] = "null";
    if (a.max_distance > 0) snprintf(hd, sizeof hd, "%.6g", ws.distance);
    FILE *info = c.json ? stdout : stderr;
    if (c.json) {
        if (!c.output || !strcmp(c.output, "-")) info = stderr; /* stdout carries the mesh */
        fprintf(info, "{\"faces_in\": %u, \"faces\": %u, \"vertices\": %u, \"target_faces\": %u, "
                      "\"error\": %.6g, \"hausdorff\": %s, \"diagonal\": %.6g, \"mode\": \"%s\", \"seconds\": %.3f, "
                      "\"read_seconds\": %.3f, \"simplify_seconds\": %.3f, \"write_seconds\": %.3f}\n",
                st.faces_in, out.nf, out.nv, st.target_faces, st.error, hd, st.diagonal,
                a.o.flags & CG_SIMPLIFY_SLOPPY ? "sloppy" : "collapse", t3 - t0, t1 - t0, t2 - t1, t3 - t2);
    } else if (!c.quiet && a.max_distance > 0) {
        fprintf(stderr, "%s: %u -> %u faces, %u vertices, Hausdorff distance %.3g of the diagonal (measured; "
                        "bound %.3g), %u tries, %.3f s\n",
                c.prog, st.faces_in, out.nf, out.nv, ws.distance, a.max_distance, ws.tries, t3 - t0);
    } else if (!c.quiet) {
        fprintf(stderr, "%s: %u -> %u faces (target %u), %u vertices, error %.3g of the diagonal, %.3f s\n",
                c.prog, st.faces_in, out.nf, st.target_faces, out.nv, st.error, t3 - t0);
    }
    if (!met && !c.quiet)
        fprintf(stderr, "%s: face target %u not reached (%u faces): the mesh does not allow it\n", c.prog,
                st.target_faces, out.nf);
    cg_mesh_free(&out);
    return met ? CG_EXIT_OK : CG_EXIT_DEFECTS;
}
