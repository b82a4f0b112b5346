/* test_sdf.c - cg_sdf: primitives against closed forms and brute force,
 * unit gradients and closest-point projection for the exact ones, bounds,
 * operations, transforms, externals, the parser and its errors, a fuzz
 * loop, and two threads evaluating at once. */
#include "test.h"
#include "cg_sdf.h"

#include <pthread.h>
#include <stdint.h>

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double urand(void) { /* [0,1) */
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}
static double srand1(double a) { return (2 * urand() - 1) * a; }

static int parse_ok(const char *text, cg_sdf *s) {
    cg_error e;
    memset(&e, 0, sizeof e);
    cg_result r = cg_sdf_parse(text, s, &e);
    if (r != CG_OK) fprintf(stderr, "parse of '%s' failed: %s\n", text, e.msg);
    return r == CG_OK;
}

static double ev(const cg_sdf *s, double x, double y, double z) {
    double p[3] = {x, y, z};
    return cg_sdf_eval(s, p);
}

/* one-shot: the value of an expression at a point */
static double ev1(const char *text, double x, double y, double z) {
    cg_sdf s;
    double d = NAN;
    if (parse_ok(text, &s)) d = ev(&s, x, y, z);
    cg_sdf_free(&s);
    return d;
}

/* ---- independent references ------------------------------------------------ */

static double ref_box(const double p[3], const double h[3]) {
    double out = 0, in = -INFINITY;
    int inside = 1;
    for (int i = 0; i < 3; i++) {
        double a = fabs(p[i]), e = a - h[i];
        if (e > 0) out += e * e, inside = 0;
        in = fmax(in, e); /* inside: minus the distance to the nearest face */
    }
    return inside ? in : sqrt(out);
}

/* 2D distance from (x,y) to the segment (ax,ay)-(bx,by), sampled densely */
static double seg_sampled(double x, double y, double ax, double ay, double bx, double by) {
    double best = INFINITY;
    for (int i = 0; i <= 4000; i++) {
        double t = i / 4000.0, px = ax + t * (bx - ax), py = ay + t * (by - ay);
        best = fmin(best, hypot(x - px, y - py));
    }
    return best;
}

/* ---- primitives at chosen points ----------------------------------------------- */

static void test_closed_forms(void) {
    const double tol = 1e-12;
    /* sphere */
    CHECK_NEAR(ev1("sphere(0.5)", 0, 0, 0), -0.5, tol);
    CHECK_NEAR(ev1("sphere(0.5)", 1, 0, 0), 0.5, tol);
    CHECK_NEAR(ev1("sphere(0.5)", 1, 2, 2), 2.5, tol);
    /* box(2,4,6): half sizes 1 2 3; faces, edges, corners, inside */
    CHECK_NEAR(ev1("box(2,4,6)", 3, 0, 0), 2, tol);
    CHECK_NEAR(ev1("box(2,4,6)", 0, -5, 0), 3, tol);
    CHECK_NEAR(ev1("box(2,4,6)", 2, 3, 0), sqrt(2), tol);
    CHECK_NEAR(ev1("box(2,4,6)", 2, 3, 4), sqrt(3), tol);
    CHECK_NEAR(ev1("box(2,4,6)", -2, -3, -5), sqrt(1 + 1 + 4), tol);
    CHECK_NEAR(ev1("box(2,4,6)", 0, 0, 0), -1, tol);
    CHECK_NEAR(ev1("box(2,4,6)", 0.5, 1.8, 0), -0.2, tol);
    CHECK_NEAR(ev1("box(2,4,6)", 1, 2, 3), 0, tol);
    /* box(1,1,1) is the unit cube */
    CHECK_NEAR(ev1("box(1,1,1)", 0.5, 0, 0), 0, tol);
    CHECK_NEAR(ev1("box(1,1,1)", 1, 0, 0), 0.5, tol);
    CHECK_NEAR(ev1("box(1,1,1)", 0, 0, 0), -0.5, tol);
    /* roundbox(2,2,2,0.5): inner half size 0.5, dilated by 0.5 */
    CHECK_NEAR(ev1("roundbox(2,2,2,0.5)", 1, 0, 0), 0, tol);
    CHECK_NEAR(ev1("roundbox(2,2,2,0.5)", 0, 0, 0), -1, tol);
    CHECK_NEAR(ev1("roundbox(2,2,2,0.5)", 2, 2, 2), 1.5 * sqrt(3) - 0.5, tol);
    CHECK_NEAR(ev1("roundbox(2,2,2,0.5)", 2, 2, 0), 1.5 * sqrt(2) - 0.5, tol);
    /* torus(1, 0.25), ring in the xy plane */
    CHECK_NEAR(ev1("torus(1,0.25)", 1, 0, 0), -0.25, tol);
    CHECK_NEAR(ev1("torus(1,0.25)", 0, 0, 0), 0.75, tol);
    CHECK_NEAR(ev1("torus(1,0.25)", 0, -2, 0), 0.75, tol);
    CHECK_NEAR(ev1("torus(1,0.25)", 0, 0, 1), sqrt(2) - 0.25, tol);
    CHECK_NEAR(ev1("torus(1,0.25)", 0, 1, 0.25), 0, tol);
    CHECK_NEAR(ev1("torus(1,0.25)", 0.6, 0.8, 0.1), -0.15, tol);
    /* capsule from the origin to (0,0,1), radius 0.5 */
    CHECK_NEAR(ev1("capsule(0,0,0, 0,0,1, 0.5)", 0, 0, 2), 0.5, tol);
    CHECK_NEAR(ev1("capsule(0,0,0, 0,0,1, 0.5)", 1, 0, 0.5), 0.5, tol);
    CHECK_NEAR(ev1("capsule(0,0,0, 0,0,1, 0.5)", 0, 0, -1), 0.5, tol);
    CHECK_NEAR(ev1("capsule(0,0,0, 0,0,1, 0.5)", 0, 0, 0.5), -0.5, tol);
    CHECK_NEAR(ev1("capsule(1,1,1, 1,1,1, 0.5)", 1, 1, 3), 1.5, tol); /* a == b: a sphere */
    /* cylinder(1, 2): z in [-1, 1] */
    CHECK_NEAR(ev1("cylinder(1,2)", 0, 0, 0), -1, tol);
    CHECK_NEAR(ev1("cylinder(1,2)", 2, 0, 0), 1, tol);
    CHECK_NEAR(ev1("cylinder(1,2)", 0, 0, 2), 1, tol);
    CHECK_NEAR(ev1("cylinder(1,2)", 2, 0, 2), sqrt(2), tol);
    CHECK_NEAR(ev1("cylinder(1,2)", 0.5, 0, 0.9), -0.1, tol);
    CHECK_NEAR(ev1("cylinder(1,2)", 0.6, 0.8, 0), 0, tol);
    /* cone(1, 2): base radius 1 at z=-1, apex at z=1 */
    CHECK_NEAR(ev1("cone(1,2)", 0, 0, 0), -1 / sqrt(5), tol);
    CHECK_NEAR(ev1("cone(1,2)", 0, 0, -2), 1, tol);
    CHECK_NEAR(ev1("cone(1,2)", 0, 0, 2), 1, tol);
    CHECK_NEAR(ev1("cone(1,2)", 1, 0, -1), 0, tol);
    CHECK_NEAR(ev1("cone(1,2)", 2, 0, -1), 1, tol);
    CHECK_NEAR(ev1("cone(1,2)", 0.5, 0, 0), 0, tol);
    CHECK_NEAR(ev1("cone(1,2)", 0, 3, 1), 6 / sqrt(5), tol);
    CHECK_NEAR(ev1("cone(1,2)", 0, 0, -0.9), -0.1, tol);
    /* plane: the normal is normalised; below is inside */
    CHECK_NEAR(ev1("plane(0,0,2,1)", 0, 0, 3), 2, tol);
    CHECK_NEAR(ev1("plane(0,0,2,1)", 5, 5, 0), -1, tol);
    CHECK_NEAR(ev1("plane(1,1,0,0)", 1, 1, 7), sqrt(2), tol);
    /* ellipsoid: zero on the surface, exact along the axes, a sphere when round */
    CHECK_NEAR(ev1("ellipsoid(1,2,3)", 1, 0, 0), 0, tol);
    CHECK_NEAR(ev1("ellipsoid(1,2,3)", 0, -2, 0), 0, tol);
    CHECK_NEAR(ev1("ellipsoid(1,2,3)", 0, 0, 3), 0, tol);
    CHECK_NEAR(ev1("ellipsoid(1,2,3)", 2, 0, 0), 1, tol);
    CHECK_NEAR(ev1("ellipsoid(1,2,3)", 0, 0, 0), -1, tol);
    CHECK_NEAR(ev1("ellipsoid(0.5,0.5,0.5)", 1, 2, 2), 2.5, tol);
}

/* Random points against independent forms (box, roundbox), brute force (the
 * cone's and cylinder's cross-sections sampled) and the ellipsoid's sign. */
static void test_random_references(void) {
    cg_sdf b, rb, cone, cyl, ell;
    REQUIRE(parse_ok("box(2,4,6)", &b));
    REQUIRE(parse_ok("roundbox(2,3,4,0.4)", &rb));
    REQUIRE(parse_ok("cone(0.7,1.6)", &cone));
    REQUIRE(parse_ok("cylinder(0.6,1.2)", &cyl));
    REQUIRE(parse_ok("ellipsoid(1,2,0.5)", &ell));
    int box_ok = 1, rb_ok = 1, cone_ok = 1, cyl_ok = 1, ell_ok = 1;
    const double hb[3] = {1, 2, 3}, hrb[3] = {0.6, 1.1, 1.6};
    for (int i = 0; i < 300; i++) {
        double p[3] = {srand1(3), srand1(4), srand1(5)};
        box_ok &= fabs(cg_sdf_eval(&b, p) - ref_box(p, hb)) < 1e-12;
        rb_ok &= fabs(cg_sdf_eval(&rb, p) - (ref_box(p, hrb) - 0.4)) < 1e-12;
        double e = p[0] * p[0] + p[1] * p[1] / 4 + p[2] * p[2] / 0.25 - 1, d = cg_sdf_eval(&ell, p);
        ell_ok &= fabs(e) < 1e-9 || (e < 0) == (d < 0);
        if (i < 100) {
            double q[3] = {srand1(1.2), srand1(1.2), srand1(1.4)};
            double rho = hypot(q[0], q[1]), z = q[2];
            /* cone: base and slant, inside by the triangle test */
            double un = fmin(seg_sampled(rho, z, 0, -0.8, 0.7, -0.8), seg_sampled(rho, z, 0.7, -0.8, 0, 0.8));
            int in = z > -0.8 && rho < 0.7 * (0.8 - z) / 1.6;
            double dc = cg_sdf_eval(&cone, q);
            cone_ok &= fabs(fabs(dc) - un) < 2e-4 && (dc < 0) == in;
            /* cylinder: side, top, bottom */
            un = fmin(seg_sampled(rho, z, 0.6, -0.6, 0.6, 0.6),
                      fmin(seg_sampled(rho, z, 0, 0.6, 0.6, 0.6), seg_sampled(rho, z, 0, -0.6, 0.6, -0.6)));
            in = fabs(z) < 0.6 && rho < 0.6;
            dc = cg_sdf_eval(&cyl, q);
            cyl_ok &= fabs(fabs(dc) - un) < 2e-4 && (dc < 0) == in;
        }
    }
    CHECK(box_ok);
    CHECK(rb_ok);
    CHECK(cone_ok);
    CHECK(cyl_ok);
    CHECK(ell_ok);
    cg_sdf_free(&b);
    cg_sdf_free(&rb);
    cg_sdf_free(&cone);
    cg_sdf_free(&cyl);
    cg_sdf_free(&ell);
}

/* |grad f| = 1 by central differences and f(p - f grad f) = 0 (the step
 * lands on the surface) for exact SDFs, at random points where f is smooth
 * (difference quotients at h and 2h agree: not near the medial axis). */
static void test_exact_gradients(void) {
    static const char *exact[] = {
        "sphere(0.7)", "box(1,1.5,0.8)", "roundbox(1,1.2,1.4,0.3)", "torus(0.8,0.3)",
        "capsule(-0.3,0.2,0.1, 0.5,-0.4,0.3, 0.35)", "cylinder(0.6,1.1)", "cone(0.8,1.3)",
        "plane(1,2,3,0.2)", "ellipsoid(0.6,0.6,0.6)",
        "translate(0.1,-0.2,0.3, rotate(1,1,0, 33, scale(1.7, box(0.5,0.6,0.7))))",
        "rotate(0,1,1,-71, cone(0.5,0.9))", "complement(torus(0.7,0.2))",
        "scale(0.5, translate(1,0,0, cylinder(0.8,0.6)))",
    };
    for (size_t k = 0; k < sizeof exact / sizeof exact[0]; k++) {
        cg_sdf s;
        REQUIRE(parse_ok(exact[k], &s));
        CHECK_EQ(cg_sdf_node_exactness(&s, -1), CG_SDF_EXACT);
        int used = 0, grad_ok = 1, proj_ok = 1;
        const double h = 1e-5;
        for (int i = 0; i < 400; i++) {
            double p[3] = {srand1(1.6), srand1(1.6), srand1(1.6)}, g[3], g2[3];
            for (int j = 0; j < 3; j++) {
                double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
                a[j] += h, b[j] -= h;
                g[j] = (cg_sdf_eval(&s, a) - cg_sdf_eval(&s, b)) / (2 * h);
                a[j] += h, b[j] -= h;
                g2[j] = (cg_sdf_eval(&s, a) - cg_sdf_eval(&s, b)) / (4 * h);
            }
            if (fabs(g[0] - g2[0]) + fabs(g[1] - g2[1]) + fabs(g[2] - g2[2]) > 1e-6) continue; /* a kink */
            used++;
            double n = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), d = cg_sdf_eval(&s, p);
            if (fabs(n - 1) > 1e-5) {
                grad_ok = 0;
                fprintf(stderr, "%s: |grad| %.9g at (%g %g %g)\n", exact[k], n, p[0], p[1], p[2]);
            }
            double q[3] = {p[0] - d * g[0] / n, p[1] - d * g[1] / n, p[2] - d * g[2] / n};
            if (fabs(cg_sdf_eval(&s, q)) > 1e-6) {
                proj_ok = 0;
                fprintf(stderr, "%s: f(projection) %.3g from (%g %g %g)\n", exact[k], cg_sdf_eval(&s, q), p[0], p[1], p[2]);
            }
        }
        CHECK(used > 300);
        CHECK(grad_ok);
        CHECK(proj_ok);
        cg_sdf_free(&s);
    }
}

/* ---- bounds ------------------------------------------------------------------------ */

static void test_bounds_contain_interior(void) {
    static const char *shapes[] = {
        "sphere(0.3)", "box(1,0.5,0.25)", "roundbox(1,1,1,0.2)", "torus(0.5,0.1)",
        "capsule(0.1,0.2,0.3, -0.4,0.5,-0.6, 0.2)", "cylinder(0.3,0.8)", "cone(0.5,0.7)",
        "ellipsoid(0.2,0.4,0.8)", "sphere(0.5) | box(0.3,0.3,1.5)", "sphere(0.6) & box(1,1,0.2)",
        "sphere(0.6) - sphere(0.3)", "sphere(0.3) |~0.2 translate(0.5,0,0, sphere(0.2))",
        "box(1,1,1) &~0.1 sphere(0.6)", "sphere(0.3) |~0.4 sphere(0.3)", "box(1,1,1) -~0.2 sphere(0.4)", "offset(0.1, box(1,1,1))",
        "shell(0.05, sphere(0.5))", "rotate(1,2,3,40, translate(0.3,0,0, box(0.8,0.2,0.4)))",
        "scale(2, torus(0.3,0.1))", "box(1,1,1) & plane(0,0,1,0.1)",
        "box(1,1,1) & rotate(1,0,0,90, plane(0,0,1,0))", "smooth_union(cone(0.3,0.5), cylinder(0.1,1.5), 0.15)",
        "sphere(0.6) ^ translate(0.4,0,0, sphere(0.5))", "xor(box(1,1,1), translate(0,0,0.7, sphere(0.4)))",
    };
    for (size_t k = 0; k < sizeof shapes / sizeof shapes[0]; k++) {
        cg_sdf s;
        REQUIRE(parse_ok(shapes[k], &s));
        double lo[3], hi[3];
        CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
        int inside = 0, ok = 1;
        for (int i = 0; i < 3000; i++) {
            double p[3] = {srand1(2), srand1(2), srand1(2)};
            if (cg_sdf_eval(&s, p) >= 0) continue;
            inside++;
            for (int j = 0; j < 3; j++) ok &= p[j] >= lo[j] && p[j] <= hi[j];
        }
        CHECK(inside > 0);
        if (!ok) fprintf(stderr, "%s: a point inside lies outside its bounds\n", shapes[k]);
        CHECK(ok);
        cg_sdf_free(&s);
    }
    /* tight for primitives */
    cg_sdf s;
    double lo[3], hi[3];
    REQUIRE(parse_ok("translate(1,2,3, torus(0.5,0.1))", &s));
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK_NEAR(lo[0], 0.4, 1e-12);
    CHECK_NEAR(hi[1], 2.6, 1e-12);
    CHECK_NEAR(lo[2], 2.9, 1e-12);
    cg_sdf_free(&s);
    /* unbounded: planes, complements, a rotated half-space */
    static const char *unbounded[] = {"plane(0,0,1,0)", "complement(sphere(1))", "sphere(1) | plane(1,0,0,0)",
                                      "rotate(1,1,0,30, plane(0,0,1,0))", "plane(0,1,0,0) - sphere(1)"};
    for (size_t k = 0; k < sizeof unbounded / sizeof unbounded[0]; k++) {
        REQUIRE(parse_ok(unbounded[k], &s));
        CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 0);
        cg_sdf_free(&s);
    }
    /* a translated half-space is unbounded on its own axis only */
    REQUIRE(parse_ok("translate(0,0,1, plane(0,0,1,0)) & box(1,1,4)", &s));
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK_NEAR(hi[2], 2, 1e-12);
    cg_sdf_free(&s);
    /* a half turn flips the box's sides */
    REQUIRE(parse_ok("rotate(0,0,1,180, translate(1,0,0, sphere(0.5)))", &s));
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK_NEAR(lo[0], -1.5, 1e-12);
    CHECK_NEAR(hi[0], -0.5, 1e-12);
    CHECK_NEAR(ev(&s, -1, 0, 0), -0.5, 1e-12);
    cg_sdf_free(&s);
    /* disjoint intersection: empty */
    REQUIRE(parse_ok("sphere(0.1) & translate(5,0,0, sphere(0.1))", &s));
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK(lo[0] > hi[0]);
    cg_sdf_free(&s);
}

/* ---- operations ------------------------------------------------------------------- */

static void test_operations(void) {
    cg_sdf a, b, u, in, df, su, si, sd, off, sh, cp;
    REQUIRE(parse_ok("sphere(0.6)", &a));
    REQUIRE(parse_ok("translate(0.5,0.1,0, box(0.8,0.7,0.9))", &b));
    REQUIRE(parse_ok("sphere(0.6) | translate(0.5,0.1,0, box(0.8,0.7,0.9))", &u));
    REQUIRE(parse_ok("intersection(sphere(0.6), translate(0.5,0.1,0, box(0.8,0.7,0.9)))", &in));
    REQUIRE(parse_ok("sphere(0.6) - translate(0.5,0.1,0, box(0.8,0.7,0.9))", &df));
    REQUIRE(parse_ok("sphere(0.6) |~0.3 translate(0.5,0.1,0, box(0.8,0.7,0.9))", &su));
    REQUIRE(parse_ok("smooth_intersection(sphere(0.6), translate(0.5,0.1,0, box(0.8,0.7,0.9)), 0.3)", &si));
    REQUIRE(parse_ok("sphere(0.6) -~0.3 translate(0.5,0.1,0, box(0.8,0.7,0.9))", &sd));
    REQUIRE(parse_ok("offset(-0.1, sphere(0.6))", &off));
    REQUIRE(parse_ok("shell(0.05, sphere(0.6))", &sh));
    REQUIRE(parse_ok("complement(sphere(0.6))", &cp));
    int ok_u = 1, ok_i = 1, ok_d = 1, ok_su = 1, ok_si = 1, ok_sd = 1, ok_o = 1, ok_sh = 1, ok_c = 1, blended = 0;
    const double k = 0.3, e = 1e-12;
    for (int i = 0; i < 2000; i++) {
        double p[3] = {srand1(1.5), srand1(1.5), srand1(1.5)};
        double da = cg_sdf_eval(&a, p), db = cg_sdf_eval(&b, p);
        ok_u &= cg_sdf_eval(&u, p) == fmin(da, db);
        ok_i &= cg_sdf_eval(&in, p) == fmax(da, db);
        ok_d &= cg_sdf_eval(&df, p) == fmax(da, -db);
        double m = fmin(da, db), x = fmax(da, db), y = fmax(da, -db);
        double vsu = cg_sdf_eval(&su, p), vsi = cg_sdf_eval(&si, p), vsd = cg_sdf_eval(&sd, p);
        ok_su &= vsu <= m + e && vsu >= m - k / 4 - e;
        ok_si &= vsi >= x - e && vsi <= x + k / 4 + e;
        ok_sd &= vsd >= y - e && vsd <= y + k / 4 + e;
        /* away from the blend (|a-b| >= k) the smooth ops are the sharp ones */
        if (fabs(da - db) >= k) ok_su &= vsu == m;
        else blended += vsu < m - 1e-9;
        ok_o &= fabs(cg_sdf_eval(&off, p) - (da + 0.1)) < e;
        ok_sh &= fabs(cg_sdf_eval(&sh, p) - (fabs(da) - 0.05)) < e;
        ok_c &= cg_sdf_eval(&cp, p) == -da;
    }
    CHECK(ok_u);
    CHECK(ok_i);
    CHECK(ok_d);
    CHECK(ok_su);
    CHECK(ok_si);
    CHECK(ok_sd);
    CHECK(blended > 10);
    CHECK(ok_o);
    CHECK(ok_sh);
    CHECK(ok_c);
    /* the blend's depth exactly where a == b: min - k/4 */
    CHECK_NEAR(ev1("smooth_union(sphere(1), sphere(1), 0.4)", 2, 0, 0), 1 - 0.1, 1e-12);
    CHECK_NEAR(ev1("smooth_intersection(sphere(1), sphere(1), 0.4)", 2, 0, 0), 1 + 0.1, 1e-12);
    /* inside the blend: h = (k - |a-b|)/k = 0.75, min - h^2 k/4 */
    CHECK_NEAR(ev1("sphere(1) |~0.4 sphere(0.9)", 2, 0, 0), 1 - 0.75 * 0.75 * 0.1, 1e-12);
    CHECK_NEAR(ev1("sphere(1) &~0.4 sphere(0.9)", 2, 0, 0), 1.1 + 0.75 * 0.75 * 0.1, 1e-12);
    CHECK_NEAR(ev1("sphere(1) -~0.4 complement(sphere(0.9))", 2, 0, 0), 1.1 + 0.75 * 0.75 * 0.1, 1e-12);
    cg_sdf *all[] = {&a, &b, &u, &in, &df, &su, &si, &sd, &off, &sh, &cp};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) cg_sdf_free(all[i]);
}

static void test_transforms(void) {
    /* rotating box(2,1,1) a quarter turn about z is box(1,2,1) */
    cg_sdf r, q, t, sc, nest;
    REQUIRE(parse_ok("rotate(0,0,1,90, box(2,1,1))", &r));
    REQUIRE(parse_ok("box(1,2,1)", &q));
    REQUIRE(parse_ok("translate(0.5,-1,2, torus(1,0.3))", &t));
    REQUIRE(parse_ok("scale(2.5, cone(0.4,0.6))", &sc));
    REQUIRE(parse_ok("translate(1,0,0, rotate(0,0,1,90, scale(2, translate(0,0.5,0, box(0.5,0.2,0.1)))))", &nest));
    int ok_r = 1, ok_t = 1, ok_s = 1, ok_n = 1;
    for (int i = 0; i < 1000; i++) {
        double x = srand1(3), y = srand1(3), z = srand1(3);
        ok_r &= fabs(ev(&r, x, y, z) - ev(&q, x, y, z)) < 1e-12;
        double R = 1, rr = 0.3, tx = x - 0.5, ty = y + 1, tz = z - 2;
        ok_t &= fabs(ev(&t, x, y, z) - (hypot(hypot(tx, ty) - R, tz) - rr)) < 1e-12;
        /* nested: undo translate (1,0,0), rotate -90 about z, scale 1/2, translate (0,-0.5,0) */
        double ax = x - 1, ay = y;
        double bx = ay, by = -ax; /* R^T for +90 about z */
        double lx = bx / 2, ly = by / 2 - 0.5, lz = z / 2;
        double hb[3] = {0.25, 0.1, 0.05}, lp[3] = {lx, ly, lz};
        ok_n &= fabs(ev(&nest, x, y, z) - 2 * ref_box(lp, hb)) < 1e-12;
    }
    cg_sdf c;
    REQUIRE(parse_ok("cone(0.4,0.6)", &c));
    for (int i = 0; i < 200; i++) {
        double x = srand1(2), y = srand1(2), z = srand1(2);
        ok_s &= fabs(ev(&sc, x, y, z) - 2.5 * ev(&c, x / 2.5, y / 2.5, z / 2.5)) < 1e-12;
    }
    CHECK(ok_r);
    CHECK(ok_t);
    CHECK(ok_s);
    CHECK(ok_n);
    /* nested transforms compose into one begin/end pair */
    CHECK(nest.nprog < 5);
    cg_sdf *all[] = {&r, &q, &t, &sc, &nest, &c};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++) cg_sdf_free(all[i]);
}

static void test_exactness(void) {
    static const struct { const char *text; cg_sdf_exactness e; } cases[] = {
        {"sphere(1)", CG_SDF_EXACT}, {"translate(1,2,3, box(1,1,1))", CG_SDF_EXACT},
        {"sphere(1) | box(1,1,1)", CG_SDF_BOUND}, {"sphere(1) |~0.1 box(1,1,1)", CG_SDF_BOUND},
        {"sphere(1) - box(1,1,1)", CG_SDF_BOUND}, {"ellipsoid(1,2,3)", CG_SDF_APPROX},
        {"ellipsoid(1,2,3) | sphere(1)", CG_SDF_APPROX}, {"offset(0.1, sphere(1))", CG_SDF_BOUND},
        {"offset(0, sphere(1))", CG_SDF_EXACT}, {"shell(0.1, box(1,1,1))", CG_SDF_BOUND},
        {"complement(cone(1,1))", CG_SDF_EXACT}, {"torus(0.5, 0.7)", CG_SDF_BOUND},
        {"a.ply", CG_SDF_APPROX}, {"sphere(1) ^ box(1,1,1)", CG_SDF_BOUND},
        {"sphere(1) ^ ellipsoid(1,2,3)", CG_SDF_APPROX},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        cg_sdf s;
        REQUIRE(parse_ok(cases[k].text, &s));
        CHECK_EQ(cg_sdf_node_exactness(&s, -1), cases[k].e);
        CHECK_EQ(cg_sdf_is_exact(&s), cases[k].e == CG_SDF_EXACT);
        cg_sdf_free(&s);
    }
}

/* ---- externals ------------------------------------------------------------------- */

static double field_sphere(void *user, const double p[3]) {
    const double *c = user; /* centre x y z, radius */
    return sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2])) - c[3];
}

static void test_externals(void) {
    cg_sdf s;
    cg_error e;
    memset(&e, 0, sizeof e);
    REQUIRE(parse_ok("(a.ply | \"with space.ply\") - ../x/b.vdb & a.ply", &s));
    CHECK_EQ(cg_sdf_external_count(&s), 3);
    CHECK(!strcmp(cg_sdf_external_name(&s, 0), "a.ply"));
    CHECK(!strcmp(cg_sdf_external_name(&s, 1), "with space.ply"));
    CHECK(!strcmp(cg_sdf_external_name(&s, 2), "../x/b.vdb"));
    CHECK_EQ(cg_sdf_external_find(&s, "../x/b.vdb"), 2);
    CHECK_EQ(cg_sdf_external_find(&s, "nope.ply"), -1);
    CHECK_EQ(cg_sdf_check(&s, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "'a.ply' is not bound") != NULL);
    CHECK(isnan(ev(&s, 0, 0, 0)));
    double lo[3], hi[3];
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 0);
    double ca[4] = {0, 0, 0, 1}, cb[4] = {3, 0, 0, 1}, cc[4] = {0.5, 0, 0, 0.5};
    cg_sdf_field fa = {field_sphere, ca, {-1, -1, -1}, {1, 1, 1}, CG_SDF_EXACT};
    cg_sdf_field fb = {field_sphere, cb, {2, -1, -1}, {4, 1, 1}, CG_SDF_EXACT};
    cg_sdf_field fc = {field_sphere, cc, {0, -0.5, -0.5}, {1, 0.5, 0.5}, CG_SDF_EXACT};
    CHECK_EQ(cg_sdf_bind(&s, 0, &fa, &e), CG_OK);
    CHECK_EQ(cg_sdf_check(&s, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "'with space.ply'") != NULL);
    CHECK_EQ(cg_sdf_bind(&s, 1, &fb, &e), CG_OK);
    CHECK_EQ(cg_sdf_bind(&s, 2, &fc, &e), CG_OK);
    CHECK_EQ(cg_sdf_bind(&s, 3, &fc, &e), CG_ERR_INVALID);
    CHECK_EQ(cg_sdf_check(&s, &e), CG_OK);
    /* (A | B) - (C & A) */
    int ok = 1;
    for (int i = 0; i < 500; i++) {
        double p[3] = {srand1(4), srand1(2), srand1(2)};
        double A = field_sphere(ca, p), B = field_sphere(cb, p), C = field_sphere(cc, p);
        ok &= cg_sdf_eval(&s, p) == fmax(fmin(A, B), -fmax(C, A));
    }
    CHECK(ok);
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK_NEAR(lo[0], -1, 0);
    CHECK_NEAR(hi[0], 4, 0);
    CHECK_EQ(cg_sdf_node_exactness(&s, -1), CG_SDF_BOUND);
    /* unbinding makes it unready again */
    CHECK_EQ(cg_sdf_bind(&s, 1, NULL, &e), CG_OK);
    CHECK_EQ(cg_sdf_check(&s, &e), CG_ERR_INVALID);
    CHECK(isnan(ev(&s, 0, 0, 0)));
    cg_sdf_free(&s);
}

/* ---- the parser ---------------------------------------------------------------------- */

/* text and a builder-made equivalent agree at random points */
static void same_as(const char *text, const cg_sdf *ref) {
    cg_sdf s;
    REQUIRE(parse_ok(text, &s));
    int ok = 1;
    for (int i = 0; i < 300; i++) {
        double p[3] = {srand1(2), srand1(2), srand1(2)};
        ok &= cg_sdf_eval(&s, p) == cg_sdf_eval(ref, p);
    }
    if (!ok) fprintf(stderr, "'%s' differs from its built equivalent\n", text);
    CHECK(ok);
    cg_sdf_free(&s);
}

static void test_parse_round_trips(void) {
    cg_sdf s;
    cg_error e;
    memset(&e, 0, sizeof e);
    cg_sdf_init(&s);
    /* a | b - c & d  ==  (a | b) - (c & d) */
    int32_t a = cg_sdf_sphere(&s, 0.7), b = cg_sdf_box(&s, 1, 0.4, 0.4), c = cg_sdf_sphere(&s, 0.3);
    double up[3] = {0, 0, 0.5};
    int32_t d = cg_sdf_translate(&s, up, cg_sdf_cylinder(&s, 0.2, 2));
    int32_t ab = cg_sdf_op(&s, CG_SDF_UNION, a, b, 0), cd = cg_sdf_op(&s, CG_SDF_INTERSECTION, c, d, 0);
    REQUIRE(cg_sdf_finish(&s, cg_sdf_op(&s, CG_SDF_DIFFERENCE, ab, cd, 0), &e) == CG_OK);
    same_as("sphere(0.7) | box(1,0.4,0.4) - sphere(0.3) & translate(0,0,0.5, cylinder(0.2,2))", &s);
    same_as("difference(union(sphere(7e-1), box(1, .4, +0.4)), intersection(sphere(0.3),\n"
            "  translate(0, -0, 5E-1, cylinder(0.2, 2)))) # comment", &s);
    same_as("  ((sphere(0.7))|(box(1,0.4,0.4)))-(sphere(0.3)&translate(0,0,0.5,cylinder(0.2,2)))  ", &s);
    cg_sdf_free(&s);
    /* left associativity of '-': a - b - c == (a - b) - c */
    cg_sdf_init(&s);
    a = cg_sdf_sphere(&s, 1), b = cg_sdf_box(&s, 0.5, 3, 0.5), c = cg_sdf_box(&s, 3, 0.5, 0.5);
    REQUIRE(cg_sdf_finish(&s, cg_sdf_op(&s, CG_SDF_DIFFERENCE, cg_sdf_op(&s, CG_SDF_DIFFERENCE, a, b, 0), c, 0), &e) == CG_OK);
    same_as("sphere(1) - box(0.5,3,0.5) - box(3,0.5,0.5)", &s);
    cg_sdf_free(&s);
    /* smooth operator forms == function forms */
    cg_sdf_init(&s);
    a = cg_sdf_sphere(&s, 0.5), b = cg_sdf_torus(&s, 0.6, 0.2), c = cg_sdf_roundbox(&s, 1, 1, 0.2, 0.05);
    int32_t x = cg_sdf_op(&s, CG_SDF_SMOOTH_UNION, a, b, 0.1);
    x = cg_sdf_op(&s, CG_SDF_SMOOTH_DIFFERENCE, x, cg_sdf_op(&s, CG_SDF_SMOOTH_INTERSECTION, c, a, 0.05), 0.2);
    REQUIRE(cg_sdf_finish(&s, x, &e) == CG_OK);
    same_as("sphere(0.5) |~0.1 torus(0.6,0.2) -~0.2 roundbox(1,1,0.2,0.05) &~0.05 sphere(0.5)", &s);
    same_as("smooth_difference(smooth_union(sphere(0.5), torus(0.6,0.2), 0.1),"
            " smooth_intersection(roundbox(1,1,0.2,0.05), sphere(0.5), 5e-2), 0.2)", &s);
    same_as("sphere(0.5) | ~ 0.1 torus(0.6,0.2) - ~0.2 roundbox(1,1,0.2,0.05) & ~0.05 sphere(0.5)", &s);
    cg_sdf_free(&s);
    /* every function once */
    cg_sdf_init(&s);
    double p0[3] = {0, 0, 0}, p1[3] = {1, 0, 0}, ax[3] = {0, 1, 0}, n[3] = {0, 0, 1}, tr[3] = {0.1, 0.2, 0.3};
    x = cg_sdf_capsule(&s, p0, p1, 0.1);
    x = cg_sdf_op(&s, CG_SDF_UNION, x, cg_sdf_cone(&s, 0.3, 0.4), 0);
    x = cg_sdf_op(&s, CG_SDF_UNION, x, cg_sdf_ellipsoid(&s, 0.3, 0.2, 0.1), 0);
    x = cg_sdf_op(&s, CG_SDF_INTERSECTION, x, cg_sdf_plane(&s, n, 0.1), 0);
    x = cg_sdf_shell(&s, 0.02, cg_sdf_offset(&s, 0.05, x));
    x = cg_sdf_rotate(&s, ax, 30, cg_sdf_scale(&s, 1.5, cg_sdf_translate(&s, tr, x)));
    x = cg_sdf_complement(&s, x);
    REQUIRE(cg_sdf_finish(&s, x, &e) == CG_OK);
    same_as("complement(rotate(0,1,0,30, scale(1.5, translate(0.1,0.2,0.3, shell(0.02, offset(0.05,"
            " (capsule(0,0,0,1,0,0,0.1) | cone(0.3,0.4) | ellipsoid(0.3,0.2,0.1)) & plane(0,0,1,0.1)))))))", &s);
    cg_sdf_free(&s);
}

static void expect_error(const char *text, const char *msg) {
    cg_sdf s;
    cg_error e;
    memset(&e, 0, sizeof e);
    cg_result r = cg_sdf_parse(text, &s, &e);
    CHECK_EQ(r, CG_ERR_PARSE);
    if (strcmp(e.msg, msg)) fprintf(stderr, "parsing '%s':\n  got      %s\n  expected %s\n", text, e.msg, msg);
    CHECK(!strcmp(e.msg, msg));
    cg_sdf_free(&s);
}

static void test_parse_errors(void) {
    expect_error("sphre(1)", "expression:1:1: unknown primitive 'sphre'");
    expect_error("sphere(1) ^~0.1 sphere(1)", "expression:1:12: '^' (xor) has no smooth form");
    expect_error("sphere(1) ^", "expression:1:12: expected a shape, got the end of the expression");
    expect_error("sphere(1) | sphre(2)", "expression:1:13: unknown primitive 'sphre'");
    expect_error("(sphere(1)", "expression:1:11: expected ')'");
    expect_error("sphere(1", "expression:1:9: expected ',' or ')'");
    expect_error("sphere(1, 2)", "expression:1:1: sphere takes 1 argument, got 2");
    expect_error("box(1,1)", "expression:1:1: box takes 3 arguments, got 2");
    expect_error("torus()", "expression:1:1: torus takes 2 arguments, got 0");
    expect_error("sphere(-1)", "expression:1:8: radius must be positive");
    expect_error("box(1, 0, 1)", "expression:1:8: size must be positive");
    expect_error("torus(0.5, 0)", "expression:1:12: minor radius must be positive");
    expect_error("cylinder(1, -2)", "expression:1:13: height must be positive");
    expect_error("roundbox(1,1,1,0.6)", "expression:1:16: radius must be at most half the smallest size");
    expect_error("plane(0,0,0,1)", "expression:1:7: normal must not be zero");
    expect_error("scale(0, sphere(1))", "expression:1:7: scale must be positive");
    expect_error("rotate(0,0,0,45, sphere(1))", "expression:1:8: rotation axis must not be zero");
    expect_error("shell(0, sphere(1))", "expression:1:7: thickness must be positive");
    expect_error("smooth_union(sphere(1), box(1,1,1), 0)", "expression:1:37: smooth radius must be positive");
    expect_error("sphere(1e999)", "expression:1:8: number is not finite");
    expect_error("", "expression:1:1: expected a shape, got the end of the expression");
    expect_error("sphere(1) |", "expression:1:12: expected a shape, got the end of the expression");
    expect_error("sphere(1) sphere(1)", "expression:1:11: expected an operator or the end, got 's'");
    expect_error("sphere(1))", "expression:1:10: expected an operator or the end, got ')'");
    expect_error("foo", "expression:1:1: unknown name 'foo' (a file name needs a '.' or a '/'; quote others)");
    expect_error("sphere", "expression:1:7: expected '(' after 'sphere'");
    expect_error("1.5", "expression:1:1: expected a shape, got the number '1.5'");
    expect_error("union(1, sphere(1))", "expression:1:7: expected a shape, got the number '1'");
    expect_error("offset(sphere(1), 1)", "expression:1:8: argument 1 of offset must be a number");
    expect_error("sphere(1) |~ sphere(2)", "expression:1:14: expected a number after '~'");
    expect_error("sphere(1) |~-1 sphere(2)", "expression:1:13: smooth radius must be positive");
    expect_error("\"abc", "expression:1:1: unterminated quoted name");
    expect_error("\"\"", "expression:1:1: empty file name");
    expect_error("sphere(1) $ box(1,1,1)", "expression:1:11: expected an operator or the end, got '$'");
    expect_error("sphere(1)\n  | sphre(2)", "expression:2:5: unknown primitive 'sphre'");
    expect_error("# leading comment\nbox(1,1,1) &\n\tcone(1)", "expression:3:2: cone takes 2 arguments, got 1");
    expect_error("bunny-lo.ply", "expression:1:1: unknown name 'bunny' (a file name needs a '.' or a '/'; quote others)");
    char deep[200];
    memset(deep, '(', 60);
    strcpy(deep + 60, "sphere(1)");
    expect_error(deep, "expression:1:41: expression nests deeper than 40 levels");
    /* the deepest nesting the parser allows needs the most stack it can: still evaluable */
    {
        static char worst[4096];
        size_t n = 0;
        for (int i = 0; i < CG_SDF_MAX_NEST - 1; i++) n += (size_t)sprintf(worst + n, "a.ply | b.ply & smooth_union(c.ply, ");
        n += (size_t)sprintf(worst + n, "sphere(1)");
        for (int i = 0; i < CG_SDF_MAX_NEST - 1; i++) n += (size_t)sprintf(worst + n, ", 0.1)");
        cg_sdf w;
        REQUIRE(parse_ok(worst, &w));
        double c[4] = {0, 0, 0, 1};
        cg_sdf_field f = {field_sphere, c, {-1, -1, -1}, {1, 1, 1}, CG_SDF_EXACT};
        for (uint32_t i = 0; i < cg_sdf_external_count(&w); i++) cg_sdf_bind(&w, i, &f, NULL);
        CHECK_EQ(cg_sdf_check(&w, NULL), CG_OK);
        CHECK(isfinite(ev(&w, 0.3, 0, 0)));
        cg_sdf_free(&w);
    }
    /* NULL err is allowed, and the code still comes back */
    cg_sdf s;
    CHECK_EQ(cg_sdf_parse("sphere(", &s, NULL), CG_ERR_PARSE);
    cg_sdf_free(&s);
}

/* ---- builders ------------------------------------------------------------------------ */

/* ---- symmetric difference -------------------------------------------------------- */

static void test_xor(void) {
    /* appended after TRANSFORM: the older kinds keep their numbers */
    CHECK_EQ(CG_SDF_TRANSFORM, 19);
    CHECK_EQ(CG_SDF_XOR, 20);
    /* two unit spheres 1 apart: max(min(a,b), -max(a,b)) */
    cg_sdf s;
    REQUIRE(parse_ok("sphere(1) ^ translate(1,0,0, sphere(1))", &s));
    CHECK_EQ(s.nodes[s.root].kind, CG_SDF_XOR);
    CHECK_NEAR(ev(&s, -0.5, 0, 0), -0.5, 1e-12); /* in a only (a -0.5, b 0.5) */
    CHECK_NEAR(ev(&s, 1.5, 0, 0), -0.5, 1e-12);  /* in b only */
    CHECK_NEAR(ev(&s, -0.9, 0, 0), -0.1, 1e-12); /* a -0.1, b 0.9: near a's far side */
    CHECK_NEAR(ev(&s, 0.5, 0, 0), 0.5, 1e-12);   /* in both: outside, 0.5 from either sphere */
    CHECK_NEAR(ev(&s, 0.5, 0.5, 0), 1 - sqrt(0.5), 1e-12);
    CHECK_NEAR(ev(&s, 3, 0, 0), 1, 1e-12);       /* outside both: the union's distance */
    CHECK_NEAR(ev(&s, 0, 0, 0), 0, 1e-12);       /* on b's surface, inside a */
    CHECK_NEAR(ev(&s, 0.5, 0, 2), sqrt(4.25) - 1, 1e-12);
    double lo[3], hi[3];
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1); /* the union of the boxes */
    CHECK_NEAR(lo[0], -1, 0);
    CHECK_NEAR(hi[0], 2, 0);
    CHECK_NEAR(lo[1], -1, 0);
    CHECK_NEAR(hi[2], 1, 0);
    CHECK_EQ(cg_sdf_node_exactness(&s, -1), CG_SDF_BOUND);
    /* random points: the formula, the sign (inside exactly one), 1-Lipschitz */
    cg_sdf a, b;
    REQUIRE(parse_ok("sphere(1)", &a));
    REQUIRE(parse_ok("translate(1,0,0, sphere(1))", &b));
    int ok = 1, sign = 1, lip = 1;
    for (int i = 0; i < 3000; i++) {
        double p[3] = {srand1(3), srand1(2.5), srand1(2.5)}, q[3] = {p[0] + srand1(0.1), p[1] + srand1(0.1), p[2]};
        double da = cg_sdf_eval(&a, p), db = cg_sdf_eval(&b, p), x = cg_sdf_eval(&s, p);
        ok &= x == fmax(fmin(da, db), -fmax(da, db));
        if ((da < 0) != (db < 0)) sign &= x < 0;
        else sign &= x >= 0;
        lip &= fabs(cg_sdf_eval(&s, q) - x) <= sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1])) + 1e-12;
    }
    CHECK(ok);
    CHECK(sign);
    CHECK(lip);
    cg_sdf_free(&a), cg_sdf_free(&b), cg_sdf_free(&s);
    /* the function form and the builder */
    cg_sdf_init(&s);
    cg_error e;
    memset(&e, 0, sizeof e);
    double t[3] = {1, 0, 0};
    int32_t x = cg_sdf_op(&s, CG_SDF_XOR, cg_sdf_sphere(&s, 1), cg_sdf_translate(&s, t, cg_sdf_sphere(&s, 1)), 0.3);
    REQUIRE(x >= 0);
    CHECK_NEAR(s.nodes[x].prm[0], 0, 0); /* k is the smooth ops' only */
    REQUIRE(cg_sdf_finish(&s, x, &e) == CG_OK);
    same_as("sphere(1) ^ translate(1,0,0, sphere(1))", &s);
    same_as("xor(sphere(1), translate(1,0,0, sphere(1)))", &s);
    CHECK_EQ(cg_sdf_op(&s, CG_SDF_TRANSFORM, 0, 1, 0), -1); /* not a binary op */
    cg_sdf_free(&s);
    /* 'a.ply ^ b.ply': two externals, xor of their fields */
    REQUIRE(parse_ok("a.ply ^ b.ply", &s));
    CHECK_EQ(cg_sdf_external_count(&s), 2);
    CHECK(!strcmp(cg_sdf_external_name(&s, 0), "a.ply"));
    CHECK(!strcmp(cg_sdf_external_name(&s, 1), "b.ply"));
    CHECK_EQ(s.nodes[s.root].kind, CG_SDF_XOR);
    CHECK_EQ(s.nodes[s.nodes[s.root].a].kind, CG_SDF_EXTERNAL);
    CHECK_EQ(s.nodes[s.nodes[s.root].a].ext, 0);
    CHECK_EQ(s.nodes[s.nodes[s.root].b].ext, 1);
    double ca[4] = {0, 0, 0, 1}, cb[4] = {1, 0, 0, 1};
    cg_sdf_field fa = {field_sphere, ca, {-1, -1, -1}, {1, 1, 1}, CG_SDF_EXACT};
    cg_sdf_field fb = {field_sphere, cb, {0, -1, -1}, {2, 1, 1}, CG_SDF_EXACT};
    CHECK_EQ(cg_sdf_bind(&s, 0, &fa, &e), CG_OK);
    CHECK_EQ(cg_sdf_bind(&s, 1, &fb, &e), CG_OK);
    CHECK_NEAR(ev(&s, -0.5, 0, 0), -0.5, 1e-12);
    CHECK_NEAR(ev(&s, 0.5, 0, 0), 0.5, 1e-12);
    CHECK_EQ(cg_sdf_bounds(&s, lo, hi), 1);
    CHECK_NEAR(lo[0], -1, 0);
    CHECK_NEAR(hi[0], 2, 0);
    CHECK_EQ(cg_sdf_node_exactness(&s, -1), CG_SDF_BOUND);
    cg_sdf_free(&s);
    /* a file name right before '^' (no space): '^' is no word character */
    REQUIRE(parse_ok("a.ply^b.ply", &s));
    CHECK_EQ(cg_sdf_external_count(&s), 2);
    cg_sdf_free(&s);
    /* precedence: a | b ^ c & d == (a | b) ^ (c & d); '^' left-associative with '|' and '-' */
    cg_sdf_init(&s);
    int32_t A = cg_sdf_sphere(&s, 0.7), B = cg_sdf_box(&s, 1, 0.4, 0.4), C = cg_sdf_sphere(&s, 0.3);
    double up[3] = {0, 0, 0.5};
    int32_t D = cg_sdf_translate(&s, up, cg_sdf_cylinder(&s, 0.2, 2));
    int32_t ab = cg_sdf_op(&s, CG_SDF_UNION, A, B, 0), cd = cg_sdf_op(&s, CG_SDF_INTERSECTION, C, D, 0);
    REQUIRE(cg_sdf_finish(&s, cg_sdf_op(&s, CG_SDF_XOR, ab, cd, 0), &e) == CG_OK);
    same_as("sphere(0.7) | box(1,0.4,0.4) ^ sphere(0.3) & translate(0,0,0.5, cylinder(0.2,2))", &s);
    same_as("(sphere(0.7) | box(1,0.4,0.4)) ^ (sphere(0.3) & translate(0,0,0.5, cylinder(0.2,2)))", &s);
    cg_sdf_free(&s);
    /* a ^ b - c == (a ^ b) - c and a - b ^ c == (a - b) ^ c */
    cg_sdf_init(&s);
    A = cg_sdf_sphere(&s, 1), B = cg_sdf_box(&s, 0.5, 3, 0.5), C = cg_sdf_box(&s, 3, 0.5, 0.5);
    REQUIRE(cg_sdf_finish(&s, cg_sdf_op(&s, CG_SDF_DIFFERENCE, cg_sdf_op(&s, CG_SDF_XOR, A, B, 0), C, 0), &e) == CG_OK);
    same_as("sphere(1) ^ box(0.5,3,0.5) - box(3,0.5,0.5)", &s);
    cg_sdf_free(&s);
    cg_sdf_init(&s);
    A = cg_sdf_sphere(&s, 1), B = cg_sdf_box(&s, 0.5, 3, 0.5), C = cg_sdf_box(&s, 3, 0.5, 0.5);
    REQUIRE(cg_sdf_finish(&s, cg_sdf_op(&s, CG_SDF_XOR, cg_sdf_op(&s, CG_SDF_DIFFERENCE, A, B, 0), C, 0), &e) == CG_OK);
    same_as("sphere(1) - box(0.5,3,0.5) ^ box(3,0.5,0.5)", &s);
    cg_sdf_free(&s);
    /* a disjoint pair: xor is their union */
    REQUIRE(parse_ok("sphere(0.5) ^ translate(3,0,0, sphere(0.5))", &s));
    cg_sdf u;
    REQUIRE(parse_ok("sphere(0.5) | translate(3,0,0, sphere(0.5))", &u));
    ok = 1;
    for (int i = 0; i < 500; i++) {
        double p[3] = {srand1(4), srand1(1), srand1(1)};
        ok &= cg_sdf_eval(&s, p) == cg_sdf_eval(&u, p);
    }
    CHECK(ok);
    cg_sdf_free(&s), cg_sdf_free(&u);
}

static void test_builder(void) {
    cg_sdf s;
    cg_error e;
    memset(&e, 0, sizeof e);
    cg_sdf_init(&s);
    int32_t a = cg_sdf_sphere(&s, 1);
    CHECK_EQ(cg_sdf_sphere(&s, -1), -1);
    CHECK_EQ(cg_sdf_op(&s, CG_SDF_UNION, a, -1, 0), -1);
    CHECK_EQ(cg_sdf_finish(&s, a, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "radius must be positive") != NULL); /* the first failure */
    cg_sdf_free(&s);
    /* a left-deep chain of 2000 unions needs a stack of 2 */
    cg_sdf_init(&s);
    int32_t x = cg_sdf_sphere(&s, 0.01);
    for (int i = 1; i < 2000; i++) {
        double t[3] = {i * 0.001, 0, 0};
        x = cg_sdf_op(&s, CG_SDF_UNION, x, cg_sdf_translate(&s, t, cg_sdf_sphere(&s, 0.01)), 0);
    }
    CHECK_EQ(cg_sdf_finish(&s, x, &e), CG_OK);
    CHECK_NEAR(ev(&s, 1.0, 0.5, 0), 0.5 - 0.01, 1e-12);
    CHECK_NEAR(ev(&s, 0.7, 0, 0), -0.01, 1e-12);
    cg_sdf_free(&s);
    /* 1000 nested transforms compose into one */
    cg_sdf_init(&s);
    x = cg_sdf_sphere(&s, 0.5);
    for (int i = 0; i < 1000; i++) {
        double t[3] = {0.001, 0, 0};
        x = cg_sdf_translate(&s, t, x);
    }
    CHECK_EQ(cg_sdf_finish(&s, x, &e), CG_OK);
    CHECK_NEAR(ev(&s, 1, 0, 0), -0.5, 1e-9);
    cg_sdf_free(&s);
    /* a right-deep chain deeper than the stack is refused, not overflowed */
    cg_sdf_init(&s);
    x = cg_sdf_sphere(&s, 1);
    for (int i = 0; i < 300; i++) x = cg_sdf_op(&s, CG_SDF_UNION, cg_sdf_sphere(&s, 1), x, 0);
    CHECK_EQ(cg_sdf_finish(&s, x, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "too deep") != NULL);
    CHECK(isnan(ev(&s, 0, 0, 0)));
    cg_sdf_free(&s);
    /* unfinished: NaN and a check failure */
    cg_sdf_init(&s);
    cg_sdf_sphere(&s, 1);
    CHECK(isnan(ev(&s, 0, 0, 0)));
    CHECK_EQ(cg_sdf_check(&s, &e), CG_ERR_INVALID);
    cg_sdf_free(&s);
}

/* ---- batch and threads ----------------------------------------------------------------- */

typedef struct job { const cg_sdf *s; const double *pts; size_t n; double *out; } job;
static void *job_run(void *arg) {
    job *j = arg;
    for (int rep = 0; rep < 5; rep++) cg_sdf_eval_many(j->s, j->pts, j->n, j->out);
    return NULL;
}

static void test_eval_many_threads(void) {
    cg_sdf s;
    REQUIRE(parse_ok("rotate(1,2,3,20, box(1,0.8,0.6) -~0.1 sphere(0.5)) | translate(0.5,0.5,0, torus(0.4,0.1))"
                     " &~0.05 plane(0,0,1,0.05) | shell(0.02, capsule(0,0,0, 1,1,1, 0.1))",
                     &s));
    enum { N = 20011 }; /* not a multiple of the block */
    double *pts = malloc(3 * N * sizeof *pts), *o1 = malloc(N * sizeof *o1), *o2 = malloc(N * sizeof *o2),
           *o3 = malloc(N * sizeof *o3);
    REQUIRE(pts && o1 && o2 && o3);
    for (size_t i = 0; i < 3 * N; i++) pts[i] = srand1(1.5);
    int ok = 1;
    for (size_t i = 0; i < N; i++) o3[i] = cg_sdf_eval(&s, pts + 3 * i);
    job j1 = {&s, pts, N, o1}, j2 = {&s, pts, N, o2};
    pthread_t t1, t2;
    REQUIRE(pthread_create(&t1, NULL, job_run, &j1) == 0);
    REQUIRE(pthread_create(&t2, NULL, job_run, &j2) == 0);
    pthread_join(t1, NULL);
    pthread_join(t2, NULL);
    for (size_t i = 0; i < N; i++) ok &= o1[i] == o3[i] && o2[i] == o3[i];
    CHECK(ok);
    cg_sdf_eval_many(&s, pts, 0, o1); /* n = 0 is fine */
    cg_sdf_eval_many(&s, pts, 3, o1);
    CHECK(o1[2] == o3[2]);
    free(pts), free(o1), free(o2), free(o3);
    cg_sdf_free(&s);
}


/* a random valid expression (appended at *len, bounded by cap) */
static void gen(char *b, size_t *len, size_t cap, int depth) {
#define PUT(...) do { if (*len < cap) *len += (size_t)snprintf(b + *len, cap - *len, __VA_ARGS__); if (*len > cap) *len = cap; } while (0)
    double r = 0.1 + urand(), t = 0.05 + 0.2 * urand();
    int c = depth > 5 ? (int)(urand() * 9) : (int)(urand() * 17);
    switch (c) {
    case 0: PUT("sphere(%g)", r); break;
    case 1: PUT("box(%g,%g,%g)", r, 2 * r, 0.5 + r); break;
    case 2: PUT("roundbox(%g,%g,%g,%g)", r, r + 1, r + 0.5, 0.4 * r); break;
    case 3: PUT("torus(%g,%g)", r, t); break;
    case 4: PUT("capsule(%g,%g,%g,%g,%g,%g,%g)", srand1(1), srand1(1), srand1(1), srand1(1), srand1(1), srand1(1), t); break;
    case 5: PUT("cylinder(%g,%g)", r, 2 * r); break;
    case 6: PUT("cone(%g,%g)", r, r + t); break;
    case 7: PUT("plane(%g,%g,%g,%g)", srand1(1) + 1.5, srand1(1), srand1(1), srand1(1)); break;
    case 8: PUT("\"f%d.ply\"", (int)(urand() * 3)); break;
    case 9: case 10: case 11: {
        static const char *ops[] = {"|", "&", "-", "|~0.1", "&~0.05", "-~0.2", "^"};
        PUT("(");
        gen(b, len, cap, depth + 1);
        PUT(" %s ", ops[(int)(urand() * 7)]);
        gen(b, len, cap, depth + 1);
        PUT(")");
        break;
    }
    case 12: PUT("translate(%g,%g,%g, ", srand1(1), srand1(1), srand1(1)); gen(b, len, cap, depth + 1); PUT(")"); break;
    case 13: PUT("rotate(%g,%g,%g,%g, ", srand1(1), 1.5, srand1(1), srand1(400)); gen(b, len, cap, depth + 1); PUT(")"); break;
    case 14: PUT("scale(%g, ", r); gen(b, len, cap, depth + 1); PUT(")"); break;
    case 15: PUT("offset(%g, ", srand1(0.1)); gen(b, len, cap, depth + 1); PUT(")"); break;
    default: PUT("smooth_union(shell(%g, ", t); gen(b, len, cap, depth + 1); PUT("), "); gen(b, len, cap, depth + 1);
             PUT(", %g)", t); break;
    }
#undef PUT
}

static void test_generated(void) {
    char buf[8192];
    int ok = 1, finite = 1;
    for (int it = 0; it < 1500; it++) {
        size_t len = 0;
        gen(buf, &len, sizeof buf - 1, 0);
        buf[len] = 0;
        if (len >= sizeof buf - 2) continue; /* truncated */
        cg_sdf s;
        cg_error e;
        memset(&e, 0, sizeof e);
        if (cg_sdf_parse(buf, &s, &e) != CG_OK) {
            if (ok) fprintf(stderr, "generated '%s': %s\n", buf, e.msg);
            ok = 0;
        } else {
            double c[4] = {0.1, 0, 0, 0.5};
            cg_sdf_field f = {field_sphere, c, {-0.4, -0.5, -0.5}, {0.6, 0.5, 0.5}, CG_SDF_EXACT};
            for (uint32_t i = 0; i < cg_sdf_external_count(&s); i++) cg_sdf_bind(&s, i, &f, &e);
            double pts[3 * 10], out[10];
            for (int i = 0; i < 30; i++) pts[i] = srand1(2);
            cg_sdf_eval_many(&s, pts, 10, out);
            for (int i = 0; i < 10; i++) finite &= isfinite(out[i]) && out[i] == cg_sdf_eval(&s, pts + 3 * i);
        }
        cg_sdf_free(&s);
    }
    CHECK(ok);
    CHECK(finite);
}

/* ---- fuzz ---------------------------------------------------------------------------------- */

static double field_zero(void *user, const double p[3]) { (void)user; return p[0]; }

static void test_fuzz(void) {
    static const char *tok[] = {"sphere(", "box(", "torus(", "cone(", "capsule(", "plane(", "scale(", "rotate(",
                                "translate(", "offset(", "shell(", "smooth_union(", "complement(", "(", ")", ",",
                                "|", "&", "-", "^", "~", "1", "0.5", "-2", "1e3", "1e999", "nan", "inf", ".", "a.ply",
                                "\"q.vdb\"", "\"", " ", "\n", "#", "sphre", "x/y", "0x1p3", "+", ")))"};
    const size_t nt = sizeof tok / sizeof tok[0];
    char buf[512];
    int parsed = 0, failed = 0, bad_fail = 0;
    for (int it = 0; it < 20000; it++) {
        size_t len = 0;
        int mode = it % 3;
        int ntok = 1 + (int)(urand() * 24);
        for (int k = 0; k < ntok && len < sizeof buf - 40; k++) {
            if (mode == 0) { /* raw bytes */
                buf[len++] = (char)(1 + (int)(urand() * 255));
            } else {
                const char *t = tok[(size_t)(urand() * nt)];
                size_t l = strlen(t);
                memcpy(buf + len, t, l);
                len += l;
            }
        }
        buf[len] = 0;
        if (mode == 2 && len) buf[(size_t)(urand() * len)] = (char)(1 + (int)(urand() * 126)); /* mutate */
        cg_sdf s;
        cg_error e;
        memset(&e, 0, sizeof e);
        cg_result r = cg_sdf_parse(buf, &s, &e);
        if (r == CG_OK) {
            parsed++;
            cg_sdf_field f = {field_zero, NULL, {-1, -1, -1}, {1, 1, 1}, CG_SDF_APPROX};
            for (uint32_t i = 0; i < cg_sdf_external_count(&s); i++) cg_sdf_bind(&s, i, &f, &e);
            double p[3] = {0.1, 0.2, 0.3}, lo[3], hi[3];
            (void)cg_sdf_eval(&s, p);
            (void)cg_sdf_bounds(&s, lo, hi);
        } else {
            failed++;
            bad_fail += r != CG_ERR_PARSE || strncmp(e.msg, "expression:", 11) != 0;
        }
        cg_sdf_free(&s);
    }
    fprintf(stderr, "fuzz: %d parsed, %d refused\n", parsed, failed);
    CHECK(parsed > 0);
    CHECK(failed > 0);
    CHECK_EQ(bad_fail, 0);
}

int main(void) {
    RUN(test_closed_forms);
    RUN(test_random_references);
    RUN(test_exact_gradients);
    RUN(test_bounds_contain_interior);
    RUN(test_operations);
    RUN(test_transforms);
    RUN(test_exactness);
    RUN(test_externals);
    RUN(test_xor);
    RUN(test_parse_round_trips);
    RUN(test_parse_errors);
    RUN(test_builder);
    RUN(test_eval_many_threads);
    RUN(test_generated);
    RUN(test_fuzz);
    return TEST_RESULT();
}
