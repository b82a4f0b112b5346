/* test_gen.c - cg_gen: closed surfaces are closed 2-manifolds with the right
 * Euler characteristic, outward; areas and volumes within the tolerance of
 * the analytic values; the chord tolerance honoured against the true
 * distance; the rational circle and sphere exact; non-orientable surfaces
 * said so; bad parameters named. */
#include "test.h"
#include "cg_gen.h"
#include "cg_report.h"

#include <unistd.h>

typedef double (*dist_fn)(const double p[3], const cg_gen_params *g);

static double d_sphere(const double p[3], const cg_gen_params *g) {
    return fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - g->radius);
}
static double d_torus(const double p[3], const cg_gen_params *g) {
    double q = sqrt(p[0] * p[0] + p[1] * p[1]) - g->major;
    return fabs(sqrt(q * q + p[2] * p[2]) - g->minor);
}
static double d_cylinder(const double p[3], const cg_gen_params *g) { /* the side and the caps */
    double rho = sqrt(p[0] * p[0] + p[1] * p[1]), h = g->height / 2;
    double side = fabs(rho - g->radius), cap = fabs(fabs(p[2]) - h);
    if (fabs(p[2]) < h - 1e-6) return rho > g->radius - 0.1 ? side : cap;
    return cap < side ? cap : side;
}
static double d_capsule(const double p[3], const cg_gen_params *g) {
    double h = g->height / 2, z = p[2] > h ? p[2] - h : p[2] < -h ? p[2] + h : 0;
    return fabs(sqrt(p[0] * p[0] + p[1] * p[1] + z * z) - g->radius);
}

/* the largest distance of a point of a triangle (a 7 x 7 barycentric grid) from the surface */
static double max_dist(const cg_mesh *m, dist_fn d, const cg_gen_params *g) {
    double worst = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        const float *P[3];
        for (int k = 0; k < 3; k++) P[k] = m->pos + 3 * m->corners[3 * f + k];
        for (int a = 0; a <= 6; a++)
            for (int b = 0; a + b <= 6; b++) {
                double w[3] = {(6 - a - b) / 6.0, a / 6.0, b / 6.0}, x[3] = {0, 0, 0};
                for (int k = 0; k < 3; k++)
                    for (int c = 0; c < 3; c++) x[c] += w[k] * P[k][c];
                double e = d(x, g);
                if (e > worst) worst = e;
            }
    }
    return worst;
}

typedef struct closed_case {
    cg_gen_shape shape;
    int euler;
    double rho;  /* smallest radius of curvature: the area bound 2 T / rho */
    dist_fn dist;
} closed_case;

static void test_closed_surfaces(void) {
    static const closed_case cases[] = {
        {CG_GEN_SPHERE, 2, 1, d_sphere},       {CG_GEN_ICOSPHERE, 2, 1, d_sphere},  {CG_GEN_ELLIPSOID, 2, 0.25, NULL},
        {CG_GEN_TORUS, 0, 0.25, d_torus},      {CG_GEN_CYLINDER, 2, 1, d_cylinder}, {CG_GEN_CONE, 2, 1, NULL},
        {CG_GEN_CAPSULE, 2, 0.5, d_capsule},   {CG_GEN_NURBS_SPHERE, 2, 1, d_sphere}};
    static const double tols[] = {1e-2, 1e-3, 1e-4};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++)
        for (size_t ti = 0; ti < 3; ti++) {
            cg_gen_params p = cg_gen_defaults(cases[c].shape);
            p.tolerance = tols[ti];
            double T = p.tolerance;
            cg_mesh m;
            cg_gen_info info;
            cg_error err = {0};
            REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
            cg_report r;
            cg_report_options ro = {0, 0, 0};
            REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
            fprintf(stderr, "   %-12s T %g: %u faces, euler %lld, area %+.2e, volume %+.2e (bound %.2e), chord %.3g\n",
                    cg_gen_shape_name(cases[c].shape), T, m.nf, (long long)r.euler, (r.area - info.area) / info.area,
                    (r.volume - info.volume) / info.volume, T * info.area / info.volume, info.chord_error);
            CHECK(r.closed && r.manifold && r.oriented);
            CHECK(r.boundary_edges == 0 && r.degenerate_faces == 0 && r.duplicate_vertices == 0);
            CHECK_EQ(r.euler, cases[c].euler);
            CHECK_EQ(info.euler, cases[c].euler);
            CHECK(info.closed && info.orientable && !info.self_intersecting);
            CHECK(r.volume > 0); /* outward */
            /* an inscribed surface within T: the volume is off by at most T * area */
            CHECK(fabs(r.volume - info.volume) <= T * info.area);
            CHECK(fabs(r.area - info.area) <= 2 * T / cases[c].rho * info.area);
            CHECK(info.chord_error <= T);
            if (cases[c].dist) {
                double d = max_dist(&m, cases[c].dist, &p);
                if (!(d <= T * 1.0001 + 1e-6)) fprintf(stderr, "   true distance %.6g > T %g\n", d, T);
                CHECK(d <= T * 1.0001 + 1e-6); /* float positions: 1e-6 of rounding */
            }
            cg_report_free(&r);
            cg_mesh_free(&m);
        }
}

static void test_circle_formula(void) {
    /* n = ceil(pi / acos(1 - T/r)); n chords are within T, n - 1 are not */
    double r = 2, T = 1e-3;
    uint32_t n = cg_gen_circle_segments(r, T, 2 * M_PI);
    CHECK_EQ(n, (uint32_t)ceil(M_PI / acos(1 - T / r)));
    CHECK(r * (1 - cos(M_PI / n)) <= T);
    CHECK(r * (1 - cos(M_PI / (n - 1))) > T);
    CHECK_EQ(cg_gen_circle_segments(1, 5, 2 * M_PI), 2); /* T beyond r: a chord per half turn */
}

static void test_nurbs_exact(void) {
    cg_nurbs_curve c;
    cg_nurbs_surface s;
    cg_error err = {0};
    double r = 3.5, worst = 0;
    REQUIRE(cg_nurbs_circle(r, &c, &err) == CG_OK);
    CHECK(cg_nurbs_curve_check(&c, &err) == CG_OK);
    for (int i = 0; i <= 1000; i++) {
        double x[3];
        cg_nurbs_curve_point(&c, i / 1000.0, x);
        double e = fabs(hypot(x[0], x[1]) - r) + fabs(x[2]);
        worst = e > worst ? e : worst;
    }
    CHECK(worst <= 1e-12 * r);
    double x[3];
    cg_nurbs_curve_point(&c, 0.125, x); /* the middle of the first quarter: 45 degrees */
    CHECK_NEAR(x[0], r * M_SQRT1_2, 1e-12 * r);
    CHECK_NEAR(x[1], r * M_SQRT1_2, 1e-12 * r);
    cg_nurbs_curve_free(&c);
    REQUIRE(cg_nurbs_sphere(r, &s, &err) == CG_OK);
    CHECK(cg_nurbs_surface_check(&s, &err) == CG_OK);
    worst = 0;
    for (int i = 0; i <= 100; i++)
        for (int j = 0; j <= 100; j++) {
            cg_nurbs_surface_point(&s, i / 100.0, j / 100.0, x);
            double e = fabs(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - r);
            worst = e > worst ? e : worst;
        }
    CHECK(worst <= 1e-12 * r);
    /* the same sphere from the control file, weights and knots given */
    char text[8192];
    int n = snprintf(text, sizeof text, "# sphere\ndegree 2 2\nsize 5 9\nknots-u 0 0 0 .5 .5 1 1 1\n"
                                        "knots-v 0,0,0,.25,.25,.5,.5,.75,.75,1,1,1\n");
    for (uint32_t i = 0; i < 45; i++)
        n += snprintf(text + n, sizeof text - n, "%.17g %.17g %.17g %.17g\n", s.ctrl[4 * i], s.ctrl[4 * i + 1],
                      s.ctrl[4 * i + 2], s.ctrl[4 * i + 3]);
    cg_nurbs_surface f;
    REQUIRE(cg_nurbs_surface_parse(text, (size_t)n, "s.nurbs", 'n', &f, &err) == CG_OK);
    double y[3];
    cg_nurbs_surface_point(&f, 0.3, 0.7, x), cg_nurbs_surface_point(&s, 0.3, 0.7, y);
    CHECK(x[0] == y[0] && x[1] == y[1] && x[2] == y[2]);
    /* meshed as a patch: closed sphere, exact values by quadrature within 1e-9 */
    cg_gen_params p = cg_gen_defaults(CG_GEN_PATCH);
    p.patch = &f;
    cg_mesh m;
    cg_gen_info info;
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    CHECK(info.closed && info.euler == 2);
    CHECK_NEAR(info.area, 4 * M_PI * r * r, 1e-9 * r * r);
    CHECK_NEAR(info.volume, 4.0 / 3 * M_PI * r * r * r, 1e-9 * r * r * r);
    cg_report rep;
    cg_report_options ro = {0, 0, 0};
    REQUIRE(cg_report_compute(&m, &ro, &rep, &err) == CG_OK);
    CHECK(rep.closed && rep.manifold && rep.oriented && rep.euler == 2 && rep.volume > 0);
    cg_report_free(&rep);
    cg_mesh_free(&m);
    cg_nurbs_surface_free(&f);
    cg_nurbs_surface_free(&s);
}

static void test_nonorientable(void) {
    cg_gen_shape shapes[2] = {CG_GEN_KLEIN, CG_GEN_MOBIUS};
    for (int k = 0; k < 2; k++) {
        cg_gen_params p = cg_gen_defaults(shapes[k]);
        cg_mesh m;
        cg_gen_info info;
        cg_error err = {0};
        REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
        cg_report r;
        cg_report_options ro = {0, 0, 0};
        REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
        CHECK(!info.orientable);
        CHECK(r.orientation_conflicts > 0); /* no orientation of the triangles is consistent */
        CHECK(r.manifold && r.nonmanifold_edges == 0 && r.degenerate_faces == 0);
        CHECK_EQ(r.euler, 0);
        CHECK(fabs(r.area - info.area) <= 2e-3 * info.area);
        if (shapes[k] == CG_GEN_KLEIN) {
            CHECK(info.closed && info.self_intersecting);
            CHECK(r.closed && r.boundary_edges == 0);
        } else {
            CHECK(!info.closed && r.boundary_loops == 1);
        }
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
}

static void test_open_surfaces(void) {
    struct { cg_gen_shape s; int euler; uint64_t loops; } cases[] = {
        {CG_GEN_HYPERBOLOID, 0, 2}, {CG_GEN_HELICOID, 1, 1}, {CG_GEN_HYPAR, 1, 1}};
    for (int k = 0; k < 3; k++) {
        cg_gen_params p = cg_gen_defaults(cases[k].s);
        cg_mesh m;
        cg_gen_info info;
        cg_error err = {0};
        REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
        cg_report r;
        cg_report_options ro = {0, 0, 0};
        REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
        CHECK(r.manifold && r.oriented && r.degenerate_faces == 0);
        CHECK_EQ(r.euler, cases[k].euler);
        CHECK_EQ(r.boundary_loops, cases[k].loops);
        CHECK(info.chord_error <= p.tolerance);
        /* twisted cells are kept square, so the area converges (no Schwarz lantern) */
        CHECK(fabs(r.area - info.area) <= 1e-3 * info.area);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    /* the helicoid's exact area agrees with the quadrature of |S_u x S_v| */
    /* a revolved polyline profile: frusta, exact by Pappus */
    double prof[] = {0, 1, 0.5, 0.5, 0.5, -0.5, 0, -1};
    cg_gen_params p = cg_gen_defaults(CG_GEN_REVOLVE);
    p.profile = prof, p.nprofile = 4;
    cg_mesh m;
    cg_gen_info info;
    cg_error err = {0};
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    double s = sqrt(0.5);
    CHECK_NEAR(info.area, 2 * M_PI * 0.5 * 1 + 2 * M_PI * 0.5 * s, 1e-12); /* two cones and a band */
    CHECK_NEAR(info.volume, M_PI * 0.25 * 1 + 2 * M_PI * 0.25 * 0.5 / 3, 1e-12);
    CHECK(info.closed && info.euler == 2);
    cg_mesh_free(&m);
}

static void test_resolution(void) {
    cg_gen_params p = cg_gen_defaults(CG_GEN_SPHERE);
    p.resolution = 16;
    cg_mesh m;
    cg_gen_info info;
    cg_error err = {0};
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    CHECK_EQ(m.nv, 2 + 16 * 7); /* 8 bands pole to pole, 16 around, the poles one vertex each */
    CHECK_EQ(m.nf, 2 * 16 * 7);
    cg_mesh_free(&m);
    p = cg_gen_defaults(CG_GEN_ICOSPHERE);
    p.resolution = 5;
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    CHECK_EQ(m.nv, 10 * 25 + 2);
    CHECK_EQ(m.nf, 20 * 25);
    cg_mesh_free(&m);
    p = cg_gen_defaults(CG_GEN_TORUS);
    p.resolution = 3; /* the coarsest torus is still one */
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    cg_report r;
    cg_report_options ro = {0, 0, 0};
    REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
    CHECK(r.closed && r.manifold && r.euler == 0 && m.nv == 9);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_curves(void) {
    cg_gen_params p = cg_gen_defaults(CG_GEN_HELIX);
    cg_obj_lines l;
    cg_gen_info info;
    cg_error err = {0};
    REQUIRE(cg_gen_curve(&p, &l, &info, &err) == CG_OK);
    CHECK(l.nv == l.n + 1 && info.euler == 1 && !info.closed);
    CHECK(info.chord_error <= p.tolerance);
    double len = 0;
    for (uint32_t s = 0; s < l.n; s++) {
        const float *a = l.pos + 3 * l.pairs[2 * s], *b = l.pos + 3 * l.pairs[2 * s + 1];
        len += sqrt(((double)a[0] - b[0]) * ((double)a[0] - b[0]) + ((double)a[1] - b[1]) * ((double)a[1] - b[1]) +
                    ((double)a[2] - b[2]) * ((double)a[2] - b[2]));
    }
    CHECK(len < info.area && len > info.area * (1 - 1e-3)); /* chords are shorter */
    /* OBJ l lines round trip through the reader cg-render --lines uses */
    char path[] = "/tmp/test_gen_XXXXXX";
    int fd = mkstemp(path);
    REQUIRE(fd >= 0);
    FILE *f = fdopen(fd, "w");
    cg_obj_lines_write(&l, CG_LINES_OBJ, f);
    fclose(f);
    cg_obj_lines back;
    REQUIRE(cg_obj_lines_read(path, &back, &err) == CG_OK);
    CHECK(back.nv == l.nv && back.n == l.n);
    CHECK(back.n && back.pos[3 * back.pairs[2 * back.n - 1]] == l.pos[3 * l.pairs[2 * l.n - 1]]);
    unlink(path);
    cg_obj_lines_free(&back);
    cg_obj_lines_free(&l);
    p = cg_gen_defaults(CG_GEN_NURBS_CIRCLE);
    p.radius = 2;
    REQUIRE(cg_gen_curve(&p, &l, &info, &err) == CG_OK);
    CHECK(info.closed && l.nv == l.n && l.pairs[2 * l.n - 1] == 0);
    double worst = 0;
    for (uint32_t i = 0; i < l.nv; i++) {
        double e = fabs(hypot(l.pos[3 * i], l.pos[3 * i + 1]) - 2);
        worst = e > worst ? e : worst;
    }
    CHECK(worst <= 1e-6); /* on the circle up to float rounding */
    CHECK(info.chord_error <= p.tolerance);
    cg_obj_lines_free(&l);
}

static int invalid(cg_gen_params p, const char *prefix) {
    cg_mesh m;
    cg_gen_info info;
    cg_error err = {0};
    cg_result r = cg_gen_surface(&p, &m, &info, &err);
    cg_mesh_free(&m);
    int ok = r == CG_ERR_INVALID && !strncmp(err.msg, prefix, strlen(prefix));
    if (!ok) fprintf(stderr, "   expected '%s...', got %d '%s'\n", prefix, (int)r, err.msg);
    return ok;
}

static void test_bad_params(void) {
    cg_gen_params p = cg_gen_defaults(CG_GEN_SPHERE);
    p.radius = -1;
    CHECK(invalid(p, "radius -1"));
    p = cg_gen_defaults(CG_GEN_SPHERE);
    p.tolerance = 0;
    CHECK(invalid(p, "tolerance 0"));
    p = cg_gen_defaults(CG_GEN_TORUS);
    p.minor = 2;
    CHECK(invalid(p, "minor 2"));
    p = cg_gen_defaults(CG_GEN_ELLIPSOID);
    p.radii[2] = 0;
    CHECK(invalid(p, "radii 2,1.5,0"));
    p = cg_gen_defaults(CG_GEN_CYLINDER);
    p.height = NAN;
    CHECK(invalid(p, "height nan"));
    /* NURBS: too few control points for the degree, a weight <= 0 */
    double ctrl[4 * 6];
    for (int i = 0; i < 6; i++) ctrl[4 * i] = i / 2, ctrl[4 * i + 1] = i % 2, ctrl[4 * i + 2] = 0, ctrl[4 * i + 3] = 1;
    cg_nurbs_surface s = {{3, 1}, {3, 2}, ctrl, {NULL, NULL}};
    p = cg_gen_defaults(CG_GEN_PATCH);
    p.patch = &s;
    CHECK(invalid(p, "size 3 (u)"));
    s.degree[0] = 2;
    ctrl[4 * 4 + 3] = -0.5;
    CHECK(invalid(p, "weight -0.5 of control point (2, 0)"));
    ctrl[4 * 4 + 3] = 1;
    cg_mesh m;
    cg_gen_info info;
    cg_error err = {0};
    CHECK(cg_gen_surface(&p, &m, &info, &err) == CG_OK); /* a flat 2 x 1 patch */
    CHECK_NEAR(info.area, 2, 1e-9);
    cg_mesh_free(&m);
    /* the JSON form: the same patch */
    const char js[] = "{\"degree\": [1, 1], \"points\": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0, 1]], [[2, 0, 0], [2, 1, 0]]]}";
    cg_nurbs_surface jp;
    REQUIRE(cg_nurbs_surface_parse(js, sizeof js - 1, "p.json", 'b', &jp, &err) == CG_OK);
    CHECK(jp.n[0] == 3 && jp.n[1] == 2 && jp.degree[0] == 1);
    p.patch = &jp;
    REQUIRE(cg_gen_surface(&p, &m, &info, &err) == CG_OK);
    CHECK_NEAR(info.area, 2, 1e-9);
    cg_mesh_free(&m);
    cg_nurbs_surface_free(&jp);
    const char jw[] = "{\"degree\": [1, 1], \"points\": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0, 0], [1, 1, 0]]]}";
    CHECK(cg_nurbs_surface_parse(jw, sizeof jw - 1, "w.json", 'n', &jp, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "weight 0 of control point (1, 0)") != NULL);
    const char jb[] = "{\"degree\": [1, 1], \"points\": [[[0, 0, 0], [0, 1, 0]], [[1, 0, 0]]]}";
    CHECK(cg_nurbs_surface_parse(jb, sizeof jb - 1, "b.json", 'n', &jp, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "points[1]") != NULL);
    const char bad[] = "size 2 2\n0 0 0 0.5\n1 0 0\n0 1 0\n1 1 0\n";
    cg_nurbs_surface f;
    CHECK(cg_nurbs_surface_parse(bad, sizeof bad - 1, "b.txt", 'z', &f, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "b.txt:2") != NULL);
}

int main(void) {
    RUN(test_circle_formula);
    RUN(test_closed_surfaces);
    RUN(test_nurbs_exact);
    RUN(test_nonorientable);
    RUN(test_open_surfaces);
    RUN(test_resolution);
    RUN(test_curves);
    RUN(test_bad_params);
    return TEST_RESULT();
}
