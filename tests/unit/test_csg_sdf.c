/* test_csg_sdf.c - cg_csg_sdf: booleans of two overlapping spheres through
 * distance fields against the analytic lens volumes (union, intersection,
 * difference, xor at voxel 0.2; intersection and xor at 0.1), closed oriented manifold outputs,
 * inclusion-exclusion on the corpus balls, an empty intersection, shared
 * externals, determinism across thread counts, and the refusals: bad voxel
 * sizes, counts, unbounded expressions, meshes that define no volume. */
#include "test.h"
#include "test_sphere.h"
#include "cg_csg_sdf.h"
#include "cg_report.h"

#include <math.h>
#include <stdint.h>

static const double R = 6.9, D = 8; /* two spheres of radius R, centres D apart on x */

/* The lens two balls of radius r at distance d share. */
static double lens(double r, double d) { return d >= 2 * r ? 0 : M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12; }
static double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

static void translate_mesh(cg_mesh *m, double dx, double dy, double dz) {
    for (uint32_t i = 0; i < m->nv; i++)
        m->pos[3 * i] += (float)dx, m->pos[3 * i + 1] += (float)dy, m->pos[3 * i + 2] += (float)dz;
}

static int parse(const char *text, cg_sdf *s) {
    cg_error e;
    memset(&e, 0, sizeof e);
    if (cg_sdf_parse(text, s, &e) == CG_OK) return 1;
    fprintf(stderr, "parse of '%s' failed: %s\n", text, e.msg);
    return 0;
}

/* cg_csg_sdf of text over the n meshes; the report of the result in *r
 * (when r), the code returned, the message in err. */
static cg_result run(const char *text, const cg_mesh *const *m, uint32_t n, double voxel, int threads, cg_mesh *out,
                     cg_csg_sdf_info *info, cg_error *err) {
    cg_sdf s;
    memset(err, 0, sizeof *err);
    if (!parse(text, &s)) return CG_ERR_PARSE;
    cg_csg_sdf_options o;
    memset(&o, 0, sizeof o);
    o.voxel = voxel, o.threads = threads;
    cg_result rc = cg_csg_sdf(&s, m, n, &o, out, info, err);
    cg_sdf_free(&s);
    return rc;
}

/* closed, manifold, oriented, outward: the report of m; returns its volume */
static double check_solid(const char *what, const cg_mesh *m) {
    cg_report r;
    cg_error e;
    memset(&e, 0, sizeof e);
    if (cg_report_compute(m, NULL, &r, &e) != CG_OK) {
        CHECK(!"cg_report_compute");
        return NAN;
    }
    if (!(r.closed && r.manifold && r.oriented && r.volume > 0 && !r.degenerate_faces && !r.duplicate_vertices))
        fprintf(stderr, "%s: closed %d manifold %d oriented %d volume %g degenerate %u duplicate vertices %u\n", what,
                r.closed, r.manifold, r.oriented, r.volume, r.degenerate_faces, r.duplicate_vertices);
    CHECK(r.closed);
    CHECK(r.manifold);
    CHECK(r.oriented);
    CHECK(r.volume > 0);             /* outward */
    CHECK_EQ(r.duplicate_vertices, 0); /* welded */
    CHECK_EQ(r.boundary_edges, 0);
    double v = r.volume;
    cg_report_free(&r);
    return v;
}

static void make_pair(cg_mesh *a, cg_mesh *b, double dx) {
    make_sphere(a, 64, 32, (float)R);
    make_sphere(b, 64, 32, (float)R);
    translate_mesh(b, dx, 0, 0);
}

static void test_lens(void) {
    cg_mesh a, b;
    make_pair(&a, &b, D);
    REQUIRE(a.nf > 0 && b.nf > 0);
    const cg_mesh *m[2] = {&a, &b};
    double V = ball(R), L = lens(R, D);
    static const struct { const char *text; double k_ball, k_lens; } ops[] = {
        {"a.ply | b.ply", 2, -1}, {"a.ply & b.ply", 0, 1}, {"a.ply - b.ply", 1, -1}, {"a.ply ^ b.ply", 2, -2},
    };
    static const double voxels[] = {0.2, 0.1};
    for (size_t iv = 0; iv < 2; iv++) {
        for (size_t k = 0; k < 4; k++) {
            if (iv && (k == 0 || k == 2)) continue; /* at 0.1, the lens and xor are enough (time) */
            cg_mesh out;
            cg_mesh_init(&out);
            cg_csg_sdf_info info;
            cg_error e;
            cg_result rc = run(ops[k].text, m, 2, voxels[iv], 0, &out, &info, &e);
            if (rc) fprintf(stderr, "%s: %s\n", ops[k].text, e.msg);
            CHECK_EQ(rc, CG_OK);
            double want = ops[k].k_ball * V + ops[k].k_lens * L;
            double got = check_solid(ops[k].text, &out);
            fprintf(stderr, "   %-14s voxel %.2f: volume %9.3f, analytic %9.3f (%+.2f%%), %u triangles, %llu voxels, %.2f s\n",
                    ops[k].text, voxels[iv], got, want, 100 * (got - want) / want, out.nf,
                    (unsigned long long)info.active_voxels, info.seconds);
            CHECK_NEAR(got / want, 1, 0.02);
            CHECK_EQ(info.triangles_in, a.nf + b.nf);
            CHECK(info.active_voxels > 0);
            CHECK(info.seconds > 0);
            cg_mesh_free(&out);
        }
    }
    cg_mesh_free(&a), cg_mesh_free(&b);
}

/* The corpus balls (irregular spheres, r 6.86..7.03): no closed form, so
 * inclusion-exclusion between the results and the inputs' own volumes,
 * and the lens of the balls' equivalent radius. */
static void test_corpus_balls(void) {
    cg_mesh a, b;
    if (!T_LOAD("csg/ballA.off", &a)) return;
    if (!T_LOAD("csg/ballB.off", &b)) { cg_mesh_free(&a); return; }
    const cg_mesh *m[2] = {&a, &b};
    double va = check_solid("ballA", &a), vb = check_solid("ballB", &b);
    double r = cbrt(3 * 0.5 * (va + vb) / (4 * M_PI));
    static const char *ops[] = {"a.off | b.off", "a.off & b.off", "a.off - b.off", "a.off ^ b.off"};
    double v[4];
    for (int k = 0; k < 4; k++) {
        cg_mesh out;
        cg_mesh_init(&out);
        cg_error e;
        cg_result rc = run(ops[k], m, 2, 0.15, 0, &out, NULL, &e);
        if (rc) fprintf(stderr, "%s: %s\n", ops[k], e.msg);
        CHECK_EQ(rc, CG_OK);
        v[k] = check_solid(ops[k], &out);
        cg_mesh_free(&out);
    }
    double L = lens(r, D);
    fprintf(stderr, "   balls: A %.3f B %.3f (r %.4f); | %.3f & %.3f (lens %.3f) - %.3f ^ %.3f\n", va, vb, r, v[0], v[1], L,
            v[2], v[3]);
    CHECK_NEAR((v[0] + v[1]) / (va + vb), 1, 0.01); /* |A u B| + |A n B| = |A| + |B| */
    CHECK_NEAR((v[2] + v[1]) / va, 1, 0.01);        /* |A - B| + |A n B| = |A| */
    CHECK_NEAR(v[3] / (v[0] - v[1]), 1, 0.01);      /* xor = union - intersection */
    CHECK_NEAR(v[1] / L, 1, 0.05);
    CHECK_NEAR(v[0] / (va + vb - L), 1, 0.03);
    cg_mesh_free(&a), cg_mesh_free(&b);
}

static void test_empty_intersection(void) {
    /* far apart (the bands' boxes are disjoint too) and near (they overlap) */
    static const double gaps[] = {20, 14.5};
    for (int k = 0; k < 2; k++) {
        cg_mesh a, b, out;
        make_pair(&a, &b, gaps[k]);
        cg_mesh_init(&out);
        const cg_mesh *m[2] = {&a, &b};
        cg_csg_sdf_info info;
        cg_error e;
        cg_result rc = run("a.ply & b.ply", m, 2, 0.2, 0, &out, &info, &e);
        if (rc) fprintf(stderr, "disjoint: %s\n", e.msg);
        CHECK_EQ(rc, CG_OK);
        CHECK_EQ(out.nf, 0);
        CHECK_EQ(out.nv, 0);
        CHECK_EQ(info.triangles_in, a.nf + b.nf);
        /* and their union is both, whole */
        rc = run("a.ply | b.ply", m, 2, 0.2, 0, &out, NULL, &e);
        CHECK_EQ(rc, CG_OK);
        CHECK_NEAR(check_solid("disjoint union", &out) / (2 * ball(R)), 1, 0.02);
        cg_mesh_free(&out), cg_mesh_free(&a), cg_mesh_free(&b);
    }
}

/* One mesh used twice (equal names share an external) with a transform, and
 * the expression reused: its externals are unbound after each call. */
static void test_shared_external(void) {
    cg_mesh a, out;
    make_sphere(&a, 64, 32, (float)R);
    cg_mesh_init(&out);
    const cg_mesh *m[1] = {&a};
    cg_sdf s;
    REQUIRE(parse("a.ply - translate(8,0,0, a.ply)", &s));
    CHECK_EQ(cg_sdf_external_count(&s), 1);
    cg_csg_sdf_options o;
    memset(&o, 0, sizeof o);
    o.voxel = 0.2;
    cg_error e;
    memset(&e, 0, sizeof e);
    for (int rep = 0; rep < 2; rep++) {
        CHECK_EQ(cg_csg_sdf(&s, m, 1, &o, &out, NULL, &e), CG_OK);
        CHECK_NEAR(check_solid("a - translate(a)", &out) / (ball(R) - lens(R, D)), 1, 0.02);
        CHECK_EQ(cg_sdf_check(&s, &e), CG_ERR_INVALID); /* unbound again */
        CHECK(strstr(e.msg, "not bound") != NULL);
    }
    /* primitives mix in: the ball minus a box through its middle */
    cg_sdf_free(&s);
    REQUIRE(parse("a.ply - box(20,20,2)", &s));
    CHECK_EQ(cg_csg_sdf(&s, m, 1, &o, &out, NULL, &e), CG_OK);
    double cap = M_PI * (2 * R * R * R / 3 - R * R * 1 + 1.0 / 3); /* one cap above z = 1, times 2 */
    CHECK_NEAR(check_solid("a - box", &out) / (2 * cap), 1, 0.02);
    cg_sdf_free(&s);
    cg_mesh_free(&out), cg_mesh_free(&a);
}

static void test_threads_deterministic(void) {
    cg_mesh a, b, o1, o2;
    make_pair(&a, &b, D);
    cg_mesh_init(&o1), cg_mesh_init(&o2);
    const cg_mesh *m[2] = {&a, &b};
    cg_error e;
    CHECK_EQ(run("a.ply ^ b.ply", m, 2, 0.2, 1, &o1, NULL, &e), CG_OK);
    CHECK_EQ(run("a.ply ^ b.ply", m, 2, 0.2, 2, &o2, NULL, &e), CG_OK);
    CHECK_EQ(o1.nv, o2.nv);
    CHECK_EQ(o1.nf, o2.nf);
    CHECK(o1.nv == o2.nv && !memcmp(o1.pos, o2.pos, 3 * (size_t)o1.nv * sizeof *o1.pos));
    CHECK(o1.nf == o2.nf && !memcmp(o1.corners, o2.corners, (size_t)o1.ncorners * sizeof *o1.corners));
    cg_mesh_free(&o1), cg_mesh_free(&o2), cg_mesh_free(&a), cg_mesh_free(&b);
}

static void test_refusals(void) {
    cg_mesh a, b, out;
    make_pair(&a, &b, D);
    cg_mesh_init(&out);
    const cg_mesh *m[2] = {&a, &b};
    cg_error e;
    /* bad voxel sizes */
    static const double bad[] = {0, -0.1, NAN, INFINITY};
    for (int k = 0; k < 4; k++) {
        CHECK_EQ(run("a.ply | b.ply", m, 2, bad[k], 0, &out, NULL, &e), CG_ERR_INVALID);
        CHECK(strstr(e.msg, "voxel size must be a positive number") != NULL);
        CHECK_EQ(out.nf, 0);
    }
    /* no options */
    cg_sdf s;
    REQUIRE(parse("a.ply | b.ply", &s));
    memset(&e, 0, sizeof e);
    CHECK_EQ(cg_csg_sdf(&s, m, 2, NULL, &out, NULL, &e), CG_ERR_INVALID);
    cg_sdf_free(&s);
    /* mesh count */
    CHECK_EQ(run("a.ply | b.ply", m, 1, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    CHECK(!strcmp(e.msg, "the expression names 2 meshes, 1 given"));
    CHECK_EQ(run("a.ply", m, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    const cg_mesh *holes[2] = {&a, NULL};
    CHECK_EQ(run("a.ply | b.ply", holes, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "mesh 1 'b.ply' is missing") != NULL);
    /* unfinished expression */
    cg_sdf_init(&s);
    cg_sdf_external(&s, "a.ply");
    cg_csg_sdf_options o;
    memset(&o, 0, sizeof o);
    o.voxel = 0.2;
    CHECK_EQ(cg_csg_sdf(&s, m, 1, &o, &out, NULL, &e), CG_ERR_INVALID);
    cg_sdf_free(&s);
    /* unbounded */
    CHECK_EQ(run("complement(a.ply) | b.ply", m, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "unbounded") != NULL);
    CHECK_EQ(out.nf, 0);
    /* a memory limit that no band fits */
    REQUIRE(parse("a.ply | b.ply", &s));
    o.max_memory = 1 << 20;
    CHECK_EQ(cg_csg_sdf(&s, m, 2, &o, &out, NULL, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "mesh 0 'a.ply': ") == e.msg);
    CHECK(strstr(e.msg, "GiB") != NULL);
    cg_sdf_free(&s);
    cg_mesh_free(&out), cg_mesh_free(&a), cg_mesh_free(&b);
}

/* A grid of n x n quads over [-h, h]^2, z = c (x^2 + y^2): a flat or bent
 * open sheet. */
static void make_sheet(cg_mesh *m, int n, double h, double c) {
    cg_error e;
    memset(&e, 0, sizeof e);
    cg_mesh_init(m);
    uint32_t nv = (uint32_t)((n + 1) * (n + 1)), nf = (uint32_t)(2 * n * n);
    if (cg_mesh_alloc(m, nv, 0, nf, 3 * nf, 0, &e) != CG_OK) return;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            double x = -h + 2 * h * i / n, y = -h + 2 * h * j / n;
            float *p = m->pos + 3 * (j * (n + 1) + i);
            p[0] = (float)x, p[1] = (float)y, p[2] = (float)(c * (x * x + y * y));
        }
    uint32_t *cr = m->corners;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            uint32_t v = (uint32_t)(j * (n + 1) + i), w = v + 1, x = v + (uint32_t)n + 1, y = x + 1;
            *cr++ = v, *cr++ = w, *cr++ = y;
            *cr++ = v, *cr++ = y, *cr++ = x;
        }
}

static void test_no_volume(void) {
    cg_mesh a, b, out, sheet, bent, empty;
    make_pair(&a, &b, D);
    make_sheet(&sheet, 40, 5, 0);
    make_sheet(&bent, 40, 5, 0.02); /* sagging 1 (5 voxels) at the corners */
    cg_mesh_init(&empty), cg_mesh_init(&out);
    cg_error e;
    const cg_mesh *m1[2] = {&a, &sheet}, *m2[2] = {&bent, &a}, *m3[2] = {&a, &empty};
    CHECK_EQ(run("a.ply | b.ply", m1, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    fprintf(stderr, "   flat sheet: %s\n", e.msg);
    CHECK(strstr(e.msg, "mesh 1 'b.ply' defines no volume: an open sheet") == e.msg);
    CHECK_EQ(out.nf, 0);
    CHECK_EQ(run("sheet.obj - a.ply", m2, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    fprintf(stderr, "   bent sheet: %s\n", e.msg);
    CHECK(strstr(e.msg, "mesh 0 'sheet.obj' defines no volume: an open sheet") == e.msg);
    CHECK(strstr(e.msg, "whose winding number exceeds 1/2 nowhere") != NULL);
    /* turned over, the bent sheet is a shallow bowl: the thin solid between
     * it and the cap across its rim is its inside */
    for (uint32_t f = 0; f < bent.nf; f++) {
        uint32_t t = bent.corners[3 * f + 1];
        bent.corners[3 * f + 1] = bent.corners[3 * f + 2], bent.corners[3 * f + 2] = t;
    }
    CHECK_EQ(run("sheet.obj", m2, 1, 0.2, 0, &out, NULL, &e), CG_OK);
    CHECK(check_solid("shallow bowl", &out) > 0);
    /* a closed ball turned inside out: w = -1 inside */
    cg_mesh inv;
    make_sphere(&inv, 64, 32, (float)R);
    for (uint32_t f = 0; f < inv.nf; f++) {
        uint32_t t = inv.corners[3 * f + 1];
        inv.corners[3 * f + 1] = inv.corners[3 * f + 2], inv.corners[3 * f + 2] = t;
    }
    const cg_mesh *m5[2] = {&a, &inv};
    CHECK_EQ(run("a.ply ^ b.ply", m5, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    fprintf(stderr, "   inside out: %s\n", e.msg);
    CHECK(strstr(e.msg, "mesh 1 'b.ply' defines no volume: a closed surface") == e.msg);
    cg_mesh_free(&inv);
    CHECK_EQ(run("a.ply & b.ply", m3, 2, 0.2, 0, &out, NULL, &e), CG_ERR_INVALID);
    CHECK(strstr(e.msg, "mesh 1 'b.ply' defines no volume: no usable triangle") == e.msg);
    /* a ball with a hole still has its inside (winding numbers close it) */
    cg_mesh holed;
    cg_mesh_init(&holed);
    make_sphere(&holed, 96, 48, (float)R);
    /* drop the north pole's fan (make_sphere's first 96 faces): a hole of radius 0.45 */
    holed.nf -= 96;
    memmove(holed.corners, holed.corners + 3 * 96, 3 * (size_t)holed.nf * sizeof *holed.corners);
    holed.ncorners = 3 * holed.nf;
    const cg_mesh *m4[2] = {&holed, &b};
    cg_result rc = run("a.ply | b.ply", m4, 2, 0.2, 0, &out, NULL, &e);
    if (rc) fprintf(stderr, "holed: %s\n", e.msg);
    CHECK_EQ(rc, CG_OK);
    CHECK(check_solid("holed | b", &out) > 0.9 * (2 * ball(R) - lens(R, D)));
    cg_mesh_free(&holed);
    /* so does a bowl: the half of a ball above y = 0, capped by winding numbers */
    cg_mesh bowl;
    make_sphere(&bowl, 96, 48, (float)R);
    uint32_t k = 0;
    for (uint32_t f = 0; f < bowl.nf; f++) {
        const uint32_t *c = bowl.corners + 3 * f;
        if (bowl.pos[3 * c[0] + 1] + bowl.pos[3 * c[1] + 1] + bowl.pos[3 * c[2] + 1] > 0)
            memmove(bowl.corners + 3 * k++, c, 3 * sizeof *c);
    }
    bowl.nf = k, bowl.ncorners = 3 * k;
    const cg_mesh *m6[1] = {&bowl};
    rc = run("bowl.ply", m6, 1, 0.2, 0, &out, NULL, &e);
    if (rc) fprintf(stderr, "bowl: %s\n", e.msg);
    CHECK_EQ(rc, CG_OK);
    CHECK_NEAR(check_solid("bowl", &out) / (0.5 * ball(R)), 1, 0.03);
    cg_mesh_free(&bowl);
    cg_mesh_free(&out), cg_mesh_free(&a), cg_mesh_free(&b), cg_mesh_free(&sheet), cg_mesh_free(&bent);
}

int main(void) {
    RUN(test_lens);
    RUN(test_corpus_balls);
    RUN(test_empty_intersection);
    RUN(test_shared_external);
    RUN(test_threads_deterministic);
    RUN(test_refusals);
    RUN(test_no_volume);
    return TEST_RESULT();
}
