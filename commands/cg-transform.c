/* cg-transform - a mesh moved, turned, scaled, sheared, mirrored or fitted
 * by a chain of operations in command-line order.  The library's cg_xform
 * composes the chain into one matrix (in double) and applies it once. */
#include "cli.h"
#include "cg_xform.h"

#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-transform [options] [IN|-] OPS... [-o OUT]\n"
    "The mesh mapped by the operations, applied in the order given (each to the\n"
    "result of those before it), composed in double into one 4x4 matrix:\n"
    "  --translate X,Y,Z\n"
    "  --rotate DEG,AX,AY,AZ     DEG degrees counter-clockwise about the axis\n"
    "  --euler RX,RY,RZ          degrees about the fixed x, then y, then z axis (Rz Ry Rx)\n"
    "  --quat W,X,Y,Z            a quaternion, scalar first (normalised)\n"
    "  --scale S | SX,SY,SZ\n"
    "  --shear XY,XZ,YX,YZ,ZX,ZY x += XY y + XZ z, y += YX x + YZ z, z += ZX x + ZY y\n"
    "  --mirror x|y|z            negate that coordinate\n"
    "  --pivot X,Y,Z | center    the point the later rotations, scalings, shears and\n"
    "                            mirrors keep fixed (default the origin; center: the\n"
    "                            bounding-box centre at that point of the chain)\n"
    "  --matrix 'M00,M01,...,M33' 16 numbers, row-major (commas or spaces); a last\n"
    "                            row other than 0,0,0,1 divides points by w\n"
    "  --units FROM:TO           um, mm, cm, dm, m, km, in, ft, yd, mi (mm:m scales by 0.001)\n"
    "  --center                  bounding-box centre to the origin\n"
    "  --unit                    scaled and moved into the unit cube [0,1]^3, centred\n"
    "  --floor                   resting on z = 0 (--up y: on y = 0)\n"
    "  --align                   area centroid to the origin, principal axes onto x, y, z\n"
    "Other options:\n"
    "  --up x|y|z                the axis --floor rests along (default z)\n"
    "  --allow-singular          apply a matrix that flattens the mesh (determinant 0)\n"
    "  --print                   print the composed matrix (row-major, %.17g; --json: a\n"
    "                            JSON object) on stdout; no mesh is written unless -o\n"
    "  --threads N               threads for the vertex loops (default: every core)\n"
    "Normals follow the inverse transpose; a negative determinant reverses every\n"
    "face's winding, so a mirrored solid stays outward.\n";

typedef struct args {
    cg_xform x;
    int print, allow_singular;
    unsigned long threads;
} args;

static const char *const ops_with_value[] = {"translate", "rotate", "euler", "quat", "pivot", "scale",
                                             "shear", "mirror", "matrix", "units", NULL};
static const char *const ops_alone[] = {"center", "centre", "unit", "floor", "align", NULL};

static int in_list(const char *const *l, const char *s) {
    for (; *l; l++)
        if (!strcmp(*l, s)) return 1;
    return 0;
}

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    cg_error err = {0};
    if (strncmp(s, "--", 2)) return 0;
    const char *name = s + 2;
    if (!strcmp(s, "--print")) return a->print = 1, 1;
    if (!strcmp(s, "--allow-singular")) return a->allow_singular = 1, 1;
    if (in_list(ops_alone, name)) {
        if (cg_xform_add(&a->x, name, NULL, &err)) return cli_error(c, "%s", err.msg), -1;
        return 1;
    }
    if (!in_list(ops_with_value, name) && strcmp(name, "up") && strcmp(name, "threads")) return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    const char *v = argv[i + 1];
    if (!strcmp(name, "up")) {
        if (strcmp(v, "x") && strcmp(v, "y") && strcmp(v, "z"))
            return cli_error(c, "--up: '%s': want x, y or z", v), -1;
        a->x.up = v[0];
    } else if (!strcmp(name, "threads")) {
        if (cli_parse_uint(v, &a->threads) || a->threads > 64)
            return cli_error(c, "--threads: '%s' is not a count from 0 to 64", v), -1;
    } else if (cg_xform_add(&a->x, name, v, &err)) {
        return cli_error(c, "%s", err.msg), -1;
    }
    return 2;
}

static void print_matrix(FILE *f, const cg_mat4 *t) {
    for (int r = 0; r < 4; r++)
        fprintf(f, "%.17g %.17g %.17g %.17g\n", CG_MAT4_AT(*t, r, 0), CG_MAT4_AT(*t, r, 1), CG_MAT4_AT(*t, r, 2),
                CG_MAT4_AT(*t, r, 3));
}

static void print_json(FILE *f, const cg_mat4 *t, const cg_mesh *m, const cg_xform_stats *st, double secs) {
    fprintf(f, "{\"matrix\": [");
    for (int r = 0; r < 4; r++)
        fprintf(f, "%s[%.17g, %.17g, %.17g, %.17g]", r ? ", " : "", CG_MAT4_AT(*t, r, 0), CG_MAT4_AT(*t, r, 1),
                CG_MAT4_AT(*t, r, 2), CG_MAT4_AT(*t, r, 3));
    fprintf(f, "], \"determinant\": %.17g, \"flipped\": %s, \"projective\": %s", st->det,
            st->flipped ? "true" : "false", st->projective ? "true" : "false");
    if (m) fprintf(f, ", \"vertices\": %u, \"faces\": %u, \"seconds\": %.3f", m->nv, m->nf, secs);
    fprintf(f, "}\n");
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a = {0};
    cg_xform_init(&a.x);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs > 1) cli_usage_error(&c, "one input mesh at a time (cg-merge joins meshes)");
    if (!a.x.n) cli_usage_error(&c, "give at least one operation (--translate, --rotate, --scale, ...)");
    cg_error err = {0};
    if (!a.allow_singular && cg_xform_check(&a.x, &err)) cli_usage_error(&c, "%s", err.msg);
    double t0 = cli_now();
    const char *in = c.ninputs ? c.inputs[0] : "-";
    int write_mesh = !a.print || c.output;
    cg_mesh m;
    cg_mesh_init(&m);
    if (write_mesh || cg_xform_needs_mesh(&a.x)) cli_read(&c, in, &m); /* exits 3 naming the file */
    cg_mat4 t;
    const char *label = strcmp(in, "-") ? in : "<stdin>";
    if (cg_xform_compose(&a.x, cg_xform_needs_mesh(&a.x) ? &m : NULL, (unsigned)a.threads, &t, &err)) {
        cli_error(&c, "%s: %s", label, err.msg);
        cg_mesh_free(&m), cg_xform_free(&a.x);
        return err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    if (!a.allow_singular && cg_xform_singular(&t))
        cli_usage_error(&c, "the composed matrix is singular (determinant %.3g); --allow-singular to apply it",
                        cg_xform_determinant(&t));
    cg_xform_stats st = {cg_xform_determinant(&t), cg_xform_determinant(&t) < 0, cg_xform_is_projective(&t)};
    if (write_mesh) {
        if (cg_xform_apply(&m, &t, (unsigned)a.threads, &st, &err)) {
            cli_error(&c, "%s: %s", label, err.msg);
            cg_mesh_free(&m), cg_xform_free(&a.x);
            return err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_USAGE;
        }
        cli_write(&c, &m, NULL);
    }
    double secs = cli_now() - t0;
    int mesh_on_stdout = write_mesh && (!c.output || !strcmp(c.output, "-"));
    FILE *f = mesh_on_stdout ? stderr : stdout;
    if (a.print && !c.json) print_matrix(f, &t);
    if (c.json) print_json(f, &t, write_mesh ? &m : NULL, &st, secs);
    else if (write_mesh && !c.quiet)
        fprintf(stderr, "%s: %u vertices, %u faces, determinant %.6g%s, %.3f s\n", c.prog, m.nv, m.nf, st.det,
                st.flipped ? ", windings reversed" : "", secs);
    cg_mesh_free(&m);
    cg_xform_free(&a.x);
    return CG_EXIT_OK;
}
