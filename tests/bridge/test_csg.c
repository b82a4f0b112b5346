/* test_csg.c - exact booleans (lib/csg with the CGAL cut hook).
 *
 * 1. csg_triangles_meet against an independent exact oracle (GMP
 *    rationals: the intersection of the two closed triangles clipped out
 *    exactly, then asked for a point that is not a shared corner), on
 *    random triangles over a 5 x 5 x 5 grid of points, where coplanar,
 *    collinear, touching and shared-corner cases are the rule.
 * 2. Booleans of real meshes (the corpus balls) and of cubes placed to
 *    share faces, edges, corners and whole surfaces: volumes against the
 *    inclusion-exclusion identities and analytic values, every result
 *    closed, oriented, manifold and free of crossings on an exact test. */
#include "test.h"

#include <gmp.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_cgal.h"
#include "cg_csg.h"
#include "cg_io.h"
#include "cg_report.h"
#include "csg_internal.h"
#include "test_csg_shapes.h"

/* ---- the oracle ----------------------------------------------------------- */

typedef struct qp { mpq_t x[3]; } qp;

static void qp_init(qp *p) { for (int k = 0; k < 3; k++) mpq_init(p->x[k]); }
static void qp_clear(qp *p) { for (int k = 0; k < 3; k++) mpq_clear(p->x[k]); }
static void qp_set_i(qp *p, const int64_t *v) { for (int k = 0; k < 3; k++) mpq_set_si(p->x[k], (long)v[k], 1); }
static void qp_copy(qp *d, const qp *s) { for (int k = 0; k < 3; k++) mpq_set(d->x[k], s->x[k]); }
static int qp_eq(const qp *a, const qp *b) {
    for (int k = 0; k < 3; k++)
        if (!mpq_equal(a->x[k], b->x[k])) return 0;
    return 1;
}

/* plane n . x = d of an integer triangle, n and d as rationals */
typedef struct qplane { mpq_t n[3], d; } qplane;

static void plane_of(qplane *pl, const int64_t *a, const int64_t *b, const int64_t *c) {
    long u[3], v[3];
    for (int k = 0; k < 3; k++) u[k] = (long)(b[k] - a[k]), v[k] = (long)(c[k] - a[k]);
    long n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; k++) mpq_init(pl->n[k]), mpq_set_si(pl->n[k], n[k], 1);
    mpq_init(pl->d);
    mpq_set_si(pl->d, n[0] * (long)a[0] + n[1] * (long)a[1] + n[2] * (long)a[2], 1);
}
static void plane_clear(qplane *pl) { for (int k = 0; k < 3; k++) mpq_clear(pl->n[k]); mpq_clear(pl->d); }

/* n . p - d */
static void plane_eval(mpq_t r, const qplane *pl, const qp *p) {
    mpq_t t;
    mpq_init(t);
    mpq_set_si(r, 0, 1);
    for (int k = 0; k < 3; k++) mpq_mul(t, pl->n[k], p->x[k]), mpq_add(r, r, t);
    mpq_sub(r, r, pl->d);
    mpq_clear(t);
}

/* Clip the convex polygon poly (n points) by the half-space n.x - d <= 0
 * (keep_on: keep only the points on the plane, for a plane section). */
static int clip(qp *poly, int n, const qplane *pl, int section, qp *out) {
    mpq_t fa, fb, t, den;
    mpq_init(fa), mpq_init(fb), mpq_init(t), mpq_init(den);
    int m = 0;
    for (int i = 0; i < n; i++) {
        const qp *a = &poly[i], *b = &poly[(i + 1) % n];
        plane_eval(fa, pl, a);
        plane_eval(fb, pl, b);
        int sa = mpq_sgn(fa), sb = mpq_sgn(fb);
        if (section ? sa == 0 : sa <= 0) qp_copy(&out[m++], a);
        if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
            /* a + (b - a) fa / (fa - fb) */
            mpq_sub(den, fa, fb);
            mpq_div(den, fa, den);
            for (int k = 0; k < 3; k++) {
                mpq_sub(t, b->x[k], a->x[k]);
                mpq_mul(t, t, den);
                mpq_add(out[m].x[k], a->x[k], t);
            }
            m++;
        }
    }
    mpq_clear(fa), mpq_clear(fb), mpq_clear(t), mpq_clear(den);
    /* drop repeats */
    int k = 0;
    for (int i = 0; i < m; i++) {
        int dup = 0;
        for (int j = 0; j < k && !dup; j++) dup = qp_eq(&out[j], &out[i]);
        if (!dup) qp_copy(&out[k++], &out[i]);
    }
    return k;
}

/* Is point p a shared corner, or on the shared edge (when two)? */
static int on_shared(const qp *p, qp *sh, int nsh) {
    for (int i = 0; i < nsh; i++)
        if (qp_eq(p, &sh[i])) return 1;
    if (nsh == 2) { /* on segment sh0-sh1: p = sh0 + t (sh1 - sh0), 0 <= t <= 1 */
        mpq_t t, d, e;
        mpq_init(t), mpq_init(d), mpq_init(e);
        int ok = 1, have = 0;
        for (int k = 0; k < 3 && ok; k++) {
            mpq_sub(d, sh[1].x[k], sh[0].x[k]);
            mpq_sub(e, p->x[k], sh[0].x[k]);
            if (mpq_sgn(d) == 0) { ok = mpq_sgn(e) == 0; continue; }
            mpq_div(e, e, d);
            if (!have) mpq_set(t, e), have = 1;
            else ok = mpq_equal(t, e);
        }
        if (ok && have) ok = mpq_sgn(t) >= 0 && mpq_cmp_si(t, 1, 1) <= 0;
        mpq_clear(t), mpq_clear(d), mpq_clear(e);
        return ok;
    }
    return 0;
}

static int oracle_meet(const int64_t *const A[3], const int64_t *const B[3]) {
    qp poly[16], tmp[16], sh[3];
    for (int i = 0; i < 16; i++) qp_init(&poly[i]), qp_init(&tmp[i]);
    for (int i = 0; i < 3; i++) qp_init(&sh[i]);
    int nsh = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (!memcmp(A[i], B[j], 3 * sizeof(int64_t))) qp_set_i(&sh[nsh++], A[i]);
    for (int i = 0; i < 3; i++) qp_set_i(&poly[i], A[i]);
    int n = 3;
    qplane pb;
    plane_of(&pb, B[0], B[1], B[2]);
    /* A on B's plane: a section, unless A lies in it */
    int coplanar = 1;
    {
        mpq_t r;
        mpq_init(r);
        for (int i = 0; i < 3; i++) plane_eval(r, &pb, &poly[i]), coplanar &= mpq_sgn(r) == 0;
        mpq_clear(r);
    }
    if (!coplanar) {
        n = clip(poly, n, &pb, 1, tmp);
        for (int i = 0; i < n; i++) qp_copy(&poly[i], &tmp[i]);
    }
    for (int e = 0; e < 3 && n > 0; e++) {
        /* B's edge plane: through the edge, containing B's normal, B's
         * interior on the negative side */
        const int64_t *e0 = B[e], *e1 = B[(e + 1) % 3], *r = B[(e + 2) % 3];
        long nb[3] = {mpz_get_si(mpq_numref(pb.n[0])), mpz_get_si(mpq_numref(pb.n[1])), mpz_get_si(mpq_numref(pb.n[2]))};
        long u[3] = {(long)(e1[0] - e0[0]), (long)(e1[1] - e0[1]), (long)(e1[2] - e0[2])};
        long m[3] = {u[1] * nb[2] - u[2] * nb[1], u[2] * nb[0] - u[0] * nb[2], u[0] * nb[1] - u[1] * nb[0]};
        long d = m[0] * (long)e0[0] + m[1] * (long)e0[1] + m[2] * (long)e0[2];
        long side = m[0] * (long)r[0] + m[1] * (long)r[1] + m[2] * (long)r[2] - d;
        if (side > 0) {
            for (int k = 0; k < 3; k++) m[k] = -m[k];
            d = -d;
        }
        qplane ep;
        for (int k = 0; k < 3; k++) mpq_init(ep.n[k]), mpq_set_si(ep.n[k], m[k], 1);
        mpq_init(ep.d), mpq_set_si(ep.d, d, 1);
        n = clip(poly, n, &ep, 0, tmp);
        for (int i = 0; i < n; i++) qp_copy(&poly[i], &tmp[i]);
        plane_clear(&ep);
    }
    /* an area meets; a segment unless it lies in the shared edge; a point
     * unless it is a shared corner */
    int meet = n >= 3 || (n == 2 && !(nsh == 2 && on_shared(&poly[0], sh, nsh) && on_shared(&poly[1], sh, nsh))) ||
               (n == 1 && !on_shared(&poly[0], sh, nsh));
    plane_clear(&pb);
    for (int i = 0; i < 3; i++) qp_clear(&sh[i]);
    for (int i = 0; i < 16; i++) qp_clear(&poly[i]), qp_clear(&tmp[i]);
    return meet;
}

static uint64_t rng = 88172645463325252ULL;
static uint32_t rnd(uint32_t n) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (uint32_t)(rng % n);
}

static void test_meet_oracle(void) {
    /* a pool of grid points, triangles from it (so corners repeat) */
    enum { NP = 125, NTRI = 40000 };
    int64_t P[3 * NP];
    for (int i = 0; i < NP; i++) P[3 * i] = i % 5 - 2, P[3 * i + 1] = (i / 5) % 5 - 2, P[3 * i + 2] = i / 25 - 2;
    uint32_t T[6];
    csg_soup s = {P, NP, T, 2};
    int agree = 0, disagree = 0, met = 0, tried = 0;
    for (int it = 0; it < NTRI; it++) {
        for (int t = 0; t < 2; t++) {
            for (;;) {
                uint32_t a = rnd(NP), b = rnd(NP), c = rnd(NP);
                /* the second triangle often shares corners with the first */
                if (t == 1 && rnd(3) == 0) a = T[rnd(3)];
                if (t == 1 && rnd(4) == 0) b = T[rnd(3)];
                if (a == b || b == c || a == c) continue;
                int ax = csg_dominant_axis(P + 3 * a, P + 3 * b, P + 3 * c);
                if (!csg_orient2d(P + 3 * a, P + 3 * b, P + 3 * c, (ax + 1) % 3, (ax + 2) % 3)) continue;
                T[3 * t] = a, T[3 * t + 1] = b, T[3 * t + 2] = c;
                break;
            }
        }
        if (T[3] == T[0] && T[4] == T[1] && T[5] == T[2]) continue;
        const int64_t *A[3] = {P + 3 * T[0], P + 3 * T[1], P + 3 * T[2]}, *B[3] = {P + 3 * T[3], P + 3 * T[4], P + 3 * T[5]};
        int want = oracle_meet(A, B), want2 = oracle_meet(B, A), got = csg_triangles_meet(&s, 0, 1),
            got2 = csg_triangles_meet(&s, 1, 0);
        tried++;
        met += want;
        if (want == got && want2 == got2 && want == want2) agree++;
        else {
            if (disagree < 5)
                fprintf(stderr, "  meet: oracle %d/%d, csg %d/%d: (%lld %lld %lld)(%lld %lld %lld)(%lld %lld %lld) vs "
                                "(%lld %lld %lld)(%lld %lld %lld)(%lld %lld %lld)\n",
                        want, want2, got, got2, (long long)A[0][0], (long long)A[0][1], (long long)A[0][2],
                        (long long)A[1][0], (long long)A[1][1], (long long)A[1][2], (long long)A[2][0],
                        (long long)A[2][1], (long long)A[2][2], (long long)B[0][0], (long long)B[0][1],
                        (long long)B[0][2], (long long)B[1][0], (long long)B[1][1], (long long)B[1][2],
                        (long long)B[2][0], (long long)B[2][1], (long long)B[2][2]);
            disagree++;
        }
    }
    fprintf(stderr, "  %d pairs, %d meet, %d disagree\n", tried, met, disagree);
    CHECK(tried > 30000);
    CHECK(met > 1000 && met < tried - 1000);
    CHECK_EQ(disagree, 0);
}

/* ---- booleans --------------------------------------------------------------- */

static const cg_csg_hooks hooks = {cg_cgal_csg_cut, cg_cgal_csg_winding, cg_cgal_csg_free};

/* run()'s mode and what the library said of its last boolean */
static int g_cut_in_hook;
static cg_csg_info g_info;

typedef struct verdict {
    double volume;
    uint32_t faces;
    int valid;
    uint32_t open_inputs;
} verdict;

static verdict run(const cg_mesh *const *in, uint32_t n, const char *expr, uint32_t **origin) {
    verdict v = {0};
    cg_sdf e;
    cg_error err = {0};
    cg_sdf_init(&e);
    if (cg_sdf_parse(expr, &e, &err)) {
        fprintf(stderr, "  parse %s: %s\n", expr, err.msg);
        CHECK(0);
        return v;
    }
    cg_csg_options o = {0};
    o.hooks = &hooks;
    o.cut_in_hook = g_cut_in_hook;
    cg_mesh out;
    cg_mesh_init(&out);
    cg_csg_info info;
    memset(&info, 0, sizeof info);
    cg_result r = cg_csg_boolean(in, n, &e, &o, &out, origin, &info, &err);
    g_info = info;
    if (r) fprintf(stderr, "  %s: %s\n", expr, err.msg);
    CHECK_EQ(r, CG_OK);
    cg_report rep;
    cg_report_options ro = {0};
    ro.no_weld = 1; /* split where parts touch: copies at one position */
    REQUIRE(cg_report_compute(&out, &ro, &rep, &err) == CG_OK);
    v.volume = rep.volume, v.faces = out.nf, v.open_inputs = info.open_inputs;
    v.valid = info.crossings_left == 0 && (out.nf == 0 || (rep.closed && rep.oriented && rep.manifold));
    /* an independent count of crossings on the float result */
    if (out.nf) {
        uint64_t np = t_crossings(&out);
        if (np) fprintf(stderr, "  %s: %llu crossing pairs in the result\n", expr, (unsigned long long)np);
        v.valid &= np == 0;
        /* and CGAL's exact self-intersection test agrees */
        uint64_t ncgal = 0;
        REQUIRE(cg_cgal_self_intersections(&out, 0, &ncgal, NULL, &err) == CG_OK);
        if (ncgal) fprintf(stderr, "  %s: CGAL finds %llu intersecting pairs\n", expr, (unsigned long long)ncgal);
        v.valid &= ncgal == 0;
    }
    if (!v.valid)
        fprintf(stderr, "  %s: closed %d oriented %d manifold %d crossings %llu\n", expr, rep.closed, rep.oriented,
                rep.manifold, (unsigned long long)info.crossings_left);
    cg_report_free(&rep);
    cg_mesh_free(&out);
    cg_sdf_free(&e);
    return v;
}

static void test_balls(void) {
    const char *pa = t_data("csg/ballA.off"), *pb = t_data("csg/ballB.off");
    cg_mesh a, b;
    cg_error err = {0};
    if (cg_read_file(pa, NULL, &a, &err)) SKIP_DATA("csg/ballA.off");
    REQUIRE(cg_read_file(pb, NULL, &b, &err) == CG_OK);
    const cg_mesh *in[2] = {&a, &b};
    cg_report ra, rb;
    cg_report_options ro = {0};
    REQUIRE(cg_report_compute(&a, &ro, &ra, &err) == CG_OK && cg_report_compute(&b, &ro, &rb, &err) == CG_OK);
    verdict u = run(in, 2, "a.off | b.off", NULL), i = run(in, 2, "a.off & b.off", NULL),
            d = run(in, 2, "a.off - b.off", NULL), e = run(in, 2, "b.off - a.off", NULL),
            x = run(in, 2, "a.off ^ b.off", NULL);
    CHECK(u.valid && i.valid && d.valid && e.valid && x.valid);
    double va = ra.volume, vb = rb.volume, tol = 1e-6 * (va + vb);
    fprintf(stderr, "  A %.6f B %.6f: union %.6f intersection %.6f A-B %.6f B-A %.6f xor %.6f\n", va, vb, u.volume,
            i.volume, d.volume, e.volume, x.volume);
    CHECK_NEAR(u.volume + i.volume, va + vb, tol);
    CHECK_NEAR(d.volume, va - i.volume, tol);
    CHECK_NEAR(e.volume, vb - i.volume, tol);
    CHECK_NEAR(x.volume, u.volume - i.volume, tol);
    CHECK(i.volume > 0.05 * va && i.volume < 0.5 * va);
    cg_report_free(&ra), cg_report_free(&rb);
    cg_mesh_free(&a), cg_mesh_free(&b);
}

static void test_cubes(void) {
    cg_mesh a, b;
    make_box(&a, 0, 0, 0, 1, 1, 1);
    const cg_mesh *in[2] = {&a, &b};
    struct { double b[6]; double uni, inter, diff; const char *what; } cases[] = {
        {{0.5, 0.5, 0.5, 1.5, 1.5, 1.5}, 1.875, 0.125, 0.875, "overlapping corner"},
        {{1, 0, 0, 2, 1, 1}, 2, 0, 1, "a shared face"},
        {{0, 0, 0, 1, 1, 1}, 1, 1, 0, "the same cube"},
        {{0.25, 0.25, 1, 0.75, 0.75, 2}, 1.25, 0, 1, "a face on part of a face"},
        {{0.25, 0.25, 0.5, 0.75, 0.75, 1}, 1, 0.125, 0.875, "inside, sharing part of a face"},
        {{0, 0, 0, 1, 1, 0.5}, 1, 0.5, 0.5, "half of it, three faces shared"},
        {{-0.5, 0.25, 0.25, 1.5, 0.75, 0.75}, 1.25, 0.25, 0.75, "a bar through it"},
        {{1, 1, 0, 2, 2, 1}, 2, 0, 1, "an edge in common"},
        {{1, 1, 1, 2, 2, 2}, 2, 0, 1, "a corner in common"},
        {{3, 3, 3, 4, 4, 4}, 2, 0, 1, "apart"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        const double *c = cases[k].b;
        make_box(&b, c[0], c[1], c[2], c[3], c[4], c[5]);
        fprintf(stderr, "  cubes: %s\n", cases[k].what);
        verdict u = run(in, 2, "a.obj | b.obj", NULL), i = run(in, 2, "a.obj & b.obj", NULL),
                d = run(in, 2, "a.obj - b.obj", NULL);
        CHECK(u.valid && i.valid && d.valid);
        CHECK_NEAR(u.volume, cases[k].uni, 1e-6);
        CHECK_NEAR(i.volume, cases[k].inter, 1e-6);
        CHECK_NEAR(d.volume, cases[k].diff, 1e-6);
        if (cases[k].inter == 0) CHECK_EQ(i.faces, 0);
        cg_mesh_free(&b);
    }
    cg_mesh_free(&a);
}

static void test_provenance(void) {
    cg_mesh a, b;
    make_box(&a, 0, 0, 0, 1, 1, 1);
    make_box(&b, 0.5, 0.5, 0.5, 1.5, 1.5, 1.5);
    const cg_mesh *in[2] = {&a, &b};
    uint32_t *origin = NULL;
    cg_sdf e;
    cg_error err = {0};
    cg_sdf_init(&e);
    REQUIRE(cg_sdf_parse("a.obj - b.obj", &e, &err) == CG_OK);
    cg_csg_options o = {0};
    o.hooks = &hooks;
    cg_mesh out;
    cg_mesh_init(&out);
    REQUIRE(cg_csg_boolean(in, 2, &e, &o, &out, &origin, NULL, &err) == CG_OK);
    /* the faces from b are b's, turned inward; a face's origin face
     * contains it */
    int from[2] = {0, 0}, bad = 0;
    for (uint32_t f = 0; f < out.nf; f++) {
        uint32_t src = origin[2 * f], face = origin[2 * f + 1];
        from[src]++;
        const cg_mesh *m = in[src];
        if (face >= m->nf) { bad++; continue; }
        /* the centroid lies on the source triangle's plane */
        const uint32_t *c = cg_mesh_face(&out, f), *s = cg_mesh_face(m, face);
        double g[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) g[k] += out.pos[3 * c[j] + k] / 3;
        const float *p0 = m->pos + 3 * s[0], *p1 = m->pos + 3 * s[1], *p2 = m->pos + 3 * s[2];
        double u[3], v[3], w[3];
        for (int k = 0; k < 3; k++) u[k] = p1[k] - p0[k], v[k] = p2[k] - p0[k], w[k] = g[k] - p0[k];
        double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        if (fabs(n[0] * w[0] + n[1] * w[1] + n[2] * w[2]) > 1e-6) bad++;
    }
    CHECK(from[0] > 0 && from[1] > 0);
    CHECK_EQ(bad, 0);
    free(origin);
    cg_mesh_free(&out), cg_mesh_free(&a), cg_mesh_free(&b);
    cg_sdf_free(&e);
}

/* The cut in C against the cut in CGAL, on transversal configurations
 * (turned boxes: planar faces, so coplanar neighbours cut along one line;
 * UV spheres, whose quads are planar too; a bar through a sphere: many
 * crossings in one triangle, three-plane points): the same faces, the same
 * volume, both valid, and the C cut takes every triangle. */
static void test_fast_vs_hook(void) {
    uint64_t seed = 12345;
    int all_fast = 1, same = 1;
    for (int trial = 0; trial < 24; trial++) {
        cg_mesh a, b;
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        double r1 = (double)(seed >> 11) / 9007199254740992.0;
        double axis[3] = {0.3 + r1, 1 - r1, 0.7}, axis2[3] = {r1 - 0.5, 0.2, 1}, t0[3] = {0, 0, 0};
        double t[3] = {0.3 + 0.4 * r1, 0.25 * r1, 0.1 + 0.2 * r1};
        int kind = trial % 3;
        if (kind == 0) make_box(&a, -0.5, -0.5, -0.5, 0.5, 0.5, 0.5), make_box(&b, -0.5, -0.5, -0.5, 0.5, 0.5, 0.5);
        else if (kind == 1) make_sphere(&a, 24 + trial, 12 + trial / 2, 1), make_sphere(&b, 30, 15, 0.8f);
        else make_sphere(&a, 40, 20, 1), make_box(&b, -1.5, -0.1, -0.12, 1.5, 0.1, 0.12);
        place(&a, axis, 10 + 50 * r1, t0);
        place(&b, axis2, 20 + 40 * r1, t);
        const cg_mesh *in[2] = {&a, &b};
        const char *ops[3] = {"a.obj | b.obj", "a.obj & b.obj", "a.obj - b.obj"};
        for (int k = 0; k < 3; k++) {
            g_cut_in_hook = 0;
            verdict f = run(in, 2, ops[k], NULL);
            cg_csg_info fi = g_info;
            g_cut_in_hook = 1;
            verdict h = run(in, 2, ops[k], NULL);
            g_cut_in_hook = 0;
            CHECK(f.valid && h.valid);
            if (f.faces != h.faces || fabs(f.volume - h.volume) > 1e-9 * fabs(h.volume)) {
                fprintf(stderr, "  trial %d %s: C %u faces %.12g, CGAL %u faces %.12g\n", trial, ops[k], f.faces,
                        f.volume, h.faces, h.volume);
                same = 0;
            }
            if (fi.cut_fast != fi.cut || fi.retries) {
                fprintf(stderr, "  trial %d %s: %u of %u cut in C, %u retries\n", trial, ops[k], fi.cut_fast, fi.cut,
                        fi.retries);
                all_fast = 0;
            }
        }
        cg_mesh_free(&a), cg_mesh_free(&b);
    }
    CHECK(same);
    CHECK(all_fast);
}

int main(void) {
    RUN(test_meet_oracle);
    RUN(test_balls);
    RUN(test_cubes);
    RUN(test_provenance);
    RUN(test_fast_vs_hook);
    return TEST_RESULT();
}
