/* cg-gen - surfaces and curves from their parametric definitions, to a chord
 * tolerance or a resolution (lib/gen/cg_gen.h does the work), measured by
 * the defect report against the analytic area, volume, closedness,
 * orientability and Euler characteristic. */
#include "cli.h"
#include "cg_gen.h"
#include "cg_report.h"

#include <errno.h>
#include <math.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-gen SHAPE [FILE] [parameters] [--tolerance T | --resolution N] [-o OUT]\n"
    "A surface (PLY to stdout by default) or a curve (PLY edges, or OBJ l lines)\n"
    "from its parametric definition, centred on the origin, axis z.\n"
    "Shapes and their parameters (defaults in brackets):\n"
    "  sphere, icosphere   --radius R [1]\n"
    "  ellipsoid           --radii A,B,C [2,1.5,1]  (a sin u cos v, b sin u sin v, c cos u)\n"
    "  torus               --major R --minor r [1, 0.25]\n"
    "  cylinder, cone      --radius R --height H [1, 2]  (capped)\n"
    "  capsule             --radius R --height H [0.5, 1]  (H: the cylinder between the caps)\n"
    "  klein               --major R --minor r [3, 1]  (figure-8 immersion: closed,\n"
    "                      non-orientable, crosses itself along a circle)\n"
    "  mobius              --major R --width W [1, 0.5]  (bounded, non-orientable)\n"
    "  hyperboloid         --radii A,C --height H [1,1, 2]  (x^2/a^2 + y^2/a^2 - z^2/c^2 = 1)\n"
    "  helicoid            --radius R --turns N --pitch P [1, 1, 1]\n"
    "  hypar               --radii A,B --size S [1,1, 1]  (z = x^2/a^2 - y^2/b^2, |x|,|y| <= S)\n"
    "  revolve             --profile FILE|'r,z r,z ...'  (revolved about z; ends at r = 0 are poles)\n"
    "  bezier, bspline, nurbs FILE  (control points: see cg-gen(1))\n"
    "  nurbs-sphere        --radius R  (the exact rational sphere, 5 x 9 points)\n"
    "  helix               --radius R --turns N --pitch P [1, 2, 1]  (a polyline)\n"
    "  nurbs-circle        --radius R  (the exact rational circle, a closed polyline)\n"
    "  --tolerance T       max distance between a flat triangle (chord) and the surface [1e-3]\n"
    "  --resolution N      N segments around instead (3..65536)\n"
    "Reports vertices, faces, closed, orientable, Euler characteristic, exact and\n"
    "measured area and volume on stderr (--json: one JSON object; on stdout when\n"
    "-o names a file).  Exit 1 when the mesh is not what the surface is.\n";

typedef struct args {
    cg_gen_params p;
    int have_tol, have_res;
    const char *profile_arg;
    int set_radius, set_height, set_radii, set_major, set_minor, set_turns, set_pitch, set_size, set_width;
    double radius, height, radii[3], major, minor, turns, pitch, size;
    int nradii;
} args;

static int num(cli *c, const char *opt, const char *v, double *out) {
    if (cli_parse_double(v, out) || !isfinite(*out))
        return cli_error(c, "%s: expected a number, got '%s'", opt, v), -1;
    return 2;
}

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    static const char *const valued[] = {"--tolerance", "--resolution", "--radius", "--radii", "--major", "--minor",
                                         "--width", "--height", "--turns", "--pitch", "--size", "--profile", NULL};
    int known = 0;
    for (int k = 0; valued[k]; k++) known |= !strcmp(s, valued[k]);
    if (!known) return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    const char *v = argv[i + 1];
    if (!strcmp(s, "--tolerance")) return a->have_tol = 1, num(c, s, v, &a->p.tolerance);
    if (!strcmp(s, "--resolution")) {
        unsigned long n;
        if (cli_parse_uint(v, &n) || n < 3 || n > 65536)
            return cli_error(c, "--resolution %s: expected an integer 3..65536", v), -1;
        a->p.resolution = (uint32_t)n, a->have_res = 1;
        return 2;
    }
    if (!strcmp(s, "--radius")) return a->set_radius = 1, num(c, s, v, &a->radius);
    if (!strcmp(s, "--height")) return a->set_height = 1, num(c, s, v, &a->height);
    if (!strcmp(s, "--major")) return a->set_major = 1, num(c, s, v, &a->major);
    if (!strcmp(s, "--minor")) return a->set_minor = 1, num(c, s, v, &a->minor);
    if (!strcmp(s, "--width")) return a->set_width = 1, num(c, s, v, &a->minor);
    if (!strcmp(s, "--turns")) return a->set_turns = 1, num(c, s, v, &a->turns);
    if (!strcmp(s, "--pitch")) return a->set_pitch = 1, num(c, s, v, &a->pitch);
    if (!strcmp(s, "--size")) return a->set_size = 1, num(c, s, v, &a->size);
    if (!strcmp(s, "--profile")) return a->profile_arg = v, 2;
    /* --radii A,B[,C] */
    char buf[256], *e;
    snprintf(buf, sizeof buf, "%s", v);
    a->nradii = 0;
    for (char *t = strtok_r(buf, ",", &e); t; t = strtok_r(NULL, ",", &e)) {
        if (a->nradii == 3 || cli_parse_double(t, &a->radii[a->nradii]) || !isfinite(a->radii[a->nradii]))
            return cli_error(c, "--radii %s: expected 2 or 3 numbers A,B[,C]", v), -1;
        a->nradii++;
    }
    if (a->nradii < 2) return cli_error(c, "--radii %s: expected 2 or 3 numbers A,B[,C]", v), -1;
    a->set_radii = 1;
    return 2;
}

/* The whole of path ("-": stdin), NUL-terminated, or exit 3. */
static char *slurp(const cli *c, const char *path, size_t *len) {
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!f) {
        cli_error(c, "%s: cannot open: %s", path, strerror(errno));
        exit(CG_EXIT_INPUT);
    }
    size_t cap = 1 << 16, n = 0;
    char *b = malloc(cap + 1);
    for (size_t got; b && (got = fread(b + n, 1, cap - n, f)) > 0;) {
        n += got;
        if (n == cap) b = realloc(b, (cap *= 2) + 1);
    }
    int bad = ferror(f);
    if (f != stdin) fclose(f);
    if (!b || bad) {
        cli_error(c, "%s: %s", path, b ? "read error" : "out of memory");
        exit(b ? CG_EXIT_INPUT : CG_EXIT_OUTPUT);
    }
    b[n] = 0, *len = n;
    return b;
}

/* --profile: a file of r,z pairs (one a line, # comments) or the pairs inline */
static double *profile(const cli *c, const char *arg, uint32_t *n) {
    FILE *probe = fopen(arg, "rb");
    size_t len;
    char *text;
    const char *name = arg;
    if (probe || !strcmp(arg, "-")) {
        if (probe) fclose(probe);
        text = slurp(c, arg, &len);
    } else {
        text = strdup(arg), name = "--profile";
    }
    double *v = malloc((strlen(text) / 2 + 2) * sizeof *v);
    size_t k = 0;
    unsigned long line = 1;
    for (char *s = text; v && *s;) {
        if (*s == '#') { while (*s && *s != '\n') s++; continue; }
        if (*s == '\n') { line++, s++; continue; }
        if (strchr(" \t\r,;", *s)) { s++; continue; }
        char *e;
        v[k] = strtod(s, &e);
        if (e == s || !isfinite(v[k])) {
            if (name == arg) cli_error(c, "%s:%lu: expected r,z numbers, got '%.20s'", name, line, s);
            else cli_usage_error(c, "--profile: expected r,z numbers, got '%.20s'", s);
            exit(CG_EXIT_INPUT);
        }
        k++, s = e;
    }
    if (!v) exit((cli_error(c, "out of memory"), CG_EXIT_OUTPUT));
    if (k % 2) {
        if (name == arg) cli_error(c, "%s: an odd count of numbers (%zu): expected r,z pairs", name, k), exit(CG_EXIT_INPUT);
        cli_usage_error(c, "--profile: an odd count of numbers (%zu): expected r,z pairs", k);
    }
    free(text);
    *n = (uint32_t)(k / 2);
    return v;
}

static void json_num(FILE *f, double x) {
    if (isfinite(x)) fprintf(f, "%.17g", x);
    else fputs("null", f);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    a.p.tolerance = NAN;
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs < 1) cli_usage_error(&c, "name a shape (cg-gen --help lists them)");
    const char *name = c.inputs[0];
    int kind = 0; /* patch kinds */
    cg_gen_shape shape = CG_GEN_NSHAPES;
    if (!strcmp(name, "bezier")) shape = CG_GEN_PATCH, kind = 'z';
    else if (!strcmp(name, "bspline")) shape = CG_GEN_PATCH, kind = 'b';
    else if (!strcmp(name, "nurbs")) shape = CG_GEN_PATCH, kind = 'n';
    else
        for (int s = 0; s < CG_GEN_NSHAPES; s++)
            if (s != CG_GEN_PATCH && !strcmp(name, cg_gen_shape_name((cg_gen_shape)s))) shape = (cg_gen_shape)s;
    if (shape == CG_GEN_NSHAPES) cli_usage_error(&c, "unknown shape '%s' (cg-gen --help lists them)", name);
    if (c.ninputs > (shape == CG_GEN_PATCH ? 2 : 1)) cli_usage_error(&c, "unexpected argument '%s'", c.inputs[c.ninputs - 1]);
    if (shape == CG_GEN_PATCH && c.ninputs < 2) cli_usage_error(&c, "%s: give the control point file", name);
    if (a.have_tol && a.have_res) cli_usage_error(&c, "--tolerance and --resolution: give one");
    cg_gen_params p = cg_gen_defaults(shape);
    if (a.have_tol) p.tolerance = a.p.tolerance;
    p.resolution = a.p.resolution;
    if (a.set_radius) p.radius = a.radius;
    if (a.set_height) p.height = a.height;
    if (a.set_major) p.major = a.major;
    if (a.set_minor || a.set_width) p.minor = a.minor;
    if (a.set_turns) p.turns = a.turns;
    if (a.set_pitch) p.pitch = a.pitch;
    if (a.set_size) p.size = a.size;
    if (a.set_radii) {
        if (shape == CG_GEN_ELLIPSOID && a.nradii != 3) cli_usage_error(&c, "--radii %g,%g: an ellipsoid takes three radii A,B,C", a.radii[0], a.radii[1]);
        for (int k = 0; k < a.nradii; k++) p.radii[k] = a.radii[k];
    }
    if (shape == CG_GEN_REVOLVE && !a.profile_arg) cli_usage_error(&c, "revolve: give --profile FILE or 'r,z r,z ...'");
    if (a.profile_arg && c.output && !c.force && cg_same_file(c.output, a.profile_arg)) {
        cli_error(&c, "%s: refusing to overwrite the input %s (use --force)", c.output, a.profile_arg);
        return CG_EXIT_OUTPUT;
    }
    if (a.profile_arg) p.profile = profile(&c, a.profile_arg, &p.nprofile);
    cg_nurbs_surface patch;
    memset(&patch, 0, sizeof patch);
    cg_error err = {0};
    if (shape == CG_GEN_PATCH) {
        size_t len;
        char *text = slurp(&c, c.inputs[1], &len);
        const char *label = strcmp(c.inputs[1], "-") ? c.inputs[1] : "<stdin>";
        cg_result r = cg_nurbs_surface_parse(text, len, label, (char)kind, &patch, &err);
        free(text);
        if (r == CG_ERR_INVALID) cli_usage_error(&c, "%s: %s", label, err.msg);
        if (r) return cli_error(&c, "%s", err.msg), r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
        p.patch = &patch;
    }
    if (cg_gen_check(&p, &err)) cli_usage_error(&c, "--%s", err.msg);
    /* the output format: a curve is PLY edges or OBJ lines */
    int curve = cg_gen_shape_is_curve(shape), lines_fmt = CG_LINES_PLY;
    if (curve) {
        const cg_format *fmt = c.format ? cg_format_by_name(c.format)
                                        : c.output && strcmp(c.output, "-") ? cg_format_by_path(c.output) : NULL;
        const char *fn = fmt ? fmt->name : "ply";
        if (c.format && !strcmp(c.format, "ply-ascii")) lines_fmt = CG_LINES_PLY_ASCII;
        else if (!strcmp(fn, "obj")) lines_fmt = CG_LINES_OBJ;
        else if (strncmp(fn, "ply", 3)) cli_usage_error(&c, "%s: a polyline is written as PLY or OBJ, not %s", name, fn);
        if ((!c.output || !strcmp(c.output, "-")) && !c.format && isatty(1))
            cli_usage_error(&c, "refusing to write binary PLY to a terminal; use -o FILE or a pipe");
    }
    double t0 = cli_now();
    cg_gen_info info;
    cg_mesh m;
    cg_obj_lines l;
    cg_mesh_init(&m);
    memset(&l, 0, sizeof l);
    cg_result r = curve ? cg_gen_curve(&p, &l, &info, &err) : cg_gen_surface(&p, &m, &info, &err);
    if (r == CG_ERR_INVALID) cli_usage_error(&c, "--%s", err.msg);
    if (r) return cli_error(&c, "%s", err.msg), CG_EXIT_OUTPUT;
    cg_report rep;
    memset(&rep, 0, sizeof rep);
    double length = 0;
    int status = CG_EXIT_OK;
    const char *why = NULL;
    if (curve) {
        for (uint32_t s = 0; s < l.n; s++) {
            const float *x = l.pos + 3 * l.pairs[2 * s], *y = l.pos + 3 * l.pairs[2 * s + 1];
            length += sqrt(((double)x[0] - y[0]) * ((double)x[0] - y[0]) + ((double)x[1] - y[1]) * ((double)x[1] - y[1]) +
                           ((double)x[2] - y[2]) * ((double)x[2] - y[2]));
        }
        cg_out o;
        cli_out_open(&c, c.output ? c.output : "-", &o);
        cg_obj_lines_write(&l, lines_fmt, o.f);
        if (cli_out_commit(&c, &o) != CG_EXIT_OK) return CG_EXIT_OUTPUT;
    } else {
        cg_report_options ro = {0, 0, 0};
        if (cg_report_compute(&m, &ro, &rep, &err)) return cli_error(&c, "%s", err.msg), CG_EXIT_OUTPUT;
        /* the verdict: the mesh is what the surface is */
        if (info.closed && !(rep.closed && rep.manifold)) why = "not a closed 2-manifold";
        else if (!info.closed && !rep.boundary_edges) why = "closed, but the surface has a boundary";
        else if (rep.euler != info.euler) why = "the Euler characteristic is not the surface's";
        else if (info.orientable && rep.orientation_conflicts) why = "not consistently oriented";
        else if (!info.orientable && !rep.orientation_conflicts) why = "oriented, but the surface is not orientable";
        else if (rep.degenerate_faces) why = "degenerate faces";
        else if (info.closed && info.orientable && !(rep.volume > 0)) why = "inside out";
        if (why) status = CG_EXIT_DEFECTS;
        cli_write(&c, &m, NULL);
    }
    double secs = cli_now() - t0;
    double mesh_area = curve ? length : rep.area, mesh_vol = curve ? NAN : rep.volume;
    if (!curve && !(info.closed && info.orientable)) mesh_vol = NAN;
    const char *q = curve ? "length" : "area";
    if (c.json) {
        FILE *f = (!c.output || !strcmp(c.output, "-")) ? stderr : stdout;
        fprintf(f, "{\"shape\": \"%s\", \"dimension\": %d, \"vertices\": %u, \"%s\": %u, ", name, info.dimension,
                curve ? l.nv : m.nv, curve ? "segments" : "faces", curve ? l.n : m.nf);
        fprintf(f, "\"tolerance\": ");
        json_num(f, p.resolution ? NAN : p.tolerance);
        fprintf(f, ", \"resolution\": ");
        if (p.resolution) fprintf(f, "%u", p.resolution);
        else fputs("null", f);
        fprintf(f, ", \"grid\": [%u, %u], \"chord_error\": %.6g", info.segments[0], info.segments[1], info.chord_error);
        fprintf(f, ", \"closed\": %s, \"orientable\": %s, \"self_intersecting\": %s, \"euler\": %d",
                info.closed ? "true" : "false", info.orientable ? "true" : "false",
                info.self_intersecting ? "true" : "false", info.euler);
        if (!curve)
            fprintf(f, ", \"mesh\": {\"closed\": %s, \"manifold\": %s, \"oriented\": %s, \"euler\": %lld, "
                       "\"boundary_loops\": %llu, \"orientation_conflicts\": %llu, \"degenerate_faces\": %u}",
                    rep.closed ? "true" : "false", rep.manifold ? "true" : "false", rep.oriented ? "true" : "false",
                    (long long)rep.euler, (unsigned long long)rep.boundary_loops,
                    (unsigned long long)rep.orientation_conflicts, rep.degenerate_faces);
        fprintf(f, ", \"%s\": {\"exact\": ", q);
        json_num(f, info.area);
        fputs(", \"mesh\": ", f);
        json_num(f, mesh_area);
        fputs(", \"relative_error\": ", f);
        json_num(f, (mesh_area - info.area) / info.area);
        fputs("}", f);
        if (!curve) {
            fputs(", \"volume\": {\"exact\": ", f);
            json_num(f, info.volume);
            fputs(", \"mesh\": ", f);
            json_num(f, mesh_vol);
            fputs(", \"relative_error\": ", f);
            json_num(f, (mesh_vol - info.volume) / info.volume);
            fputs("}", f);
        }
        fprintf(f, ", \"exact_by\": \"%s\", \"ok\": %s", info.exact_by, why ? "false" : "true");
        if (why) fprintf(f, ", \"why\": \"%s\"", why);
        fprintf(f, ", \"seconds\": %.3f}\n", secs);
    } else if (!c.quiet) {
        fprintf(stderr, "%s: %s: %u vertices, %u %s, %s, %s%s, euler %d, chord %.3g\n", c.prog, name,
                curve ? l.nv : m.nv, curve ? l.n : m.nf, curve ? "segments" : "faces", info.closed ? "closed" : "open",
                info.orientable ? "orientable" : "non-orientable", info.self_intersecting ? " (self-intersecting immersion)" : "",
                info.euler, info.chord_error);
        fprintf(stderr, "%s: %s %.9g (exact %.9g, %+.2e)", c.prog, q, mesh_area, info.area, (mesh_area - info.area) / info.area);
        if (isfinite(info.volume)) fprintf(stderr, ", volume %.9g (exact %.9g, %+.2e)", mesh_vol, info.volume, (mesh_vol - info.volume) / info.volume);
        fputc('\n', stderr);
    }
    if (why) cli_error(&c, "%s: the mesh is %s", name, why);
    if (!curve) cg_report_free(&rep);
    cg_mesh_free(&m);
    cg_obj_lines_free(&l);
    cg_nurbs_surface_free(&patch);
    free((void *)p.profile);
    return status;
}
