/* test_bvh.c - the AABB tree against brute force: closest point, ray cast,
 * overlap pairs, culling, tree invariants; build time on the dragon. */
#include "test.h"
#include "cg_bvh.h"
#include "cg_geom.h"
#include "cg_io.h"

#include "test_geom_util.h"

#include <stdint.h>

static uint64_t rng_state = 12345;
static double rnd(void) { /* xorshift64*, deterministic */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

/* UV sphere of radius r: (rings-1)*segs + 2 vertices, closed, outward. */
static void make_sphere(cg_mesh *m, float r, uint32_t rings, uint32_t segs) {
    uint32_t nv = (rings - 1) * segs + 2, nt = 2 * segs * (rings - 1);
    cg_error err;
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, nv, 0, nt, 3 * nt, 0, &err) != CG_OK) return;
    uint32_t v = 0;
    m->pos[0] = 0; m->pos[1] = 0; m->pos[2] = r; v = 1;
    for (uint32_t i = 1; i < rings; i++) {
        double th = M_PI * i / rings;
        for (uint32_t j = 0; j < segs; j++, v++) {
            double ph = 2 * M_PI * j / segs;
            m->pos[3 * v] = (float)(r * sin(th) * cos(ph));
            m->pos[3 * v + 1] = (float)(r * sin(th) * sin(ph));
            m->pos[3 * v + 2] = (float)(r * cos(th));
        }
    }
    m->pos[3 * v] = 0; m->pos[3 * v + 1] = 0; m->pos[3 * v + 2] = -r;
    uint32_t south = v, *c = m->corners;
    for (uint32_t j = 0; j < segs; j++) {
        *c++ = 0; *c++ = 1 + j; *c++ = 1 + (j + 1) % segs;
    }
    for (uint32_t i = 0; i + 2 < rings; i++)
        for (uint32_t j = 0; j < segs; j++) {
            uint32_t a = 1 + i * segs + j, b = 1 + i * segs + (j + 1) % segs;
            uint32_t a2 = a + segs, b2 = b + segs;
            *c++ = a; *c++ = a2; *c++ = b2;
            *c++ = a; *c++ = b2; *c++ = b;
        }
    for (uint32_t j = 0; j < segs; j++) {
        uint32_t a = 1 + (rings - 2) * segs + j, b = 1 + (rings - 2) * segs + (j + 1) % segs;
        *c++ = a; *c++ = south; *c++ = b;
    }
}

static double brute_closest(const cg_mesh *m, const float pf[3], uint32_t *tri) {
    double best = INFINITY, p[3] = {pf[0], pf[1], pf[2]};
    for (uint32_t t = 0; t < m->nf; t++) {
        const uint32_t *v = m->corners + 3 * t;
        double a[3], b[3], c[3], q[3], w[3];
        for (int k = 0; k < 3; k++) {
            a[k] = m->pos[3 * v[0] + k]; b[k] = m->pos[3 * v[1] + k]; c[k] = m->pos[3 * v[2] + k];
        }
        double d = cg_closest_point_triangle(p, a, b, c, q, w);
        if (d < best) { best = d; *tri = t; }
    }
    return best;
}

static void test_triangle(void) {
    double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0}, q[3], w[3];
    double p1[3] = {0.25, 0.25, 2};
    CHECK_NEAR(cg_closest_point_triangle(p1, a, b, c, q, w), 4.0, 1e-12);
    CHECK_NEAR(w[0], 0.5, 1e-12); CHECK_NEAR(w[1], 0.25, 1e-12); CHECK_NEAR(w[2], 0.25, 1e-12);
    double p2[3] = {-1, -1, 0};                   /* vertex region a */
    CHECK_NEAR(cg_closest_point_triangle(p2, a, b, c, q, w), 2.0, 1e-12);
    CHECK_NEAR(w[0], 1.0, 1e-12);
    double p3[3] = {0.5, -1, 0};                  /* edge ab */
    CHECK_NEAR(cg_closest_point_triangle(p3, a, b, c, q, w), 1.0, 1e-12);
    CHECK_NEAR(q[0], 0.5, 1e-12); CHECK_NEAR(w[1], 0.5, 1e-12);
    double p4[3] = {1, 1, 0};                     /* edge bc */
    CHECK_NEAR(cg_closest_point_triangle(p4, a, b, c, q, w), 0.5, 1e-12);
    CHECK_NEAR(w[1], 0.5, 1e-12); CHECK_NEAR(w[2], 0.5, 1e-12);
    /* degenerate: all corners on a line, and all equal */
    double d1[3] = {2, 0, 0}, p5[3] = {1.5, 1, 0};
    CHECK_NEAR(cg_closest_point_triangle(p5, a, b, d1, q, w), 1.0, 1e-12);
    CHECK_NEAR(q[0], 1.5, 1e-12);
    CHECK_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
    double p6[3] = {0, 0, 3};
    CHECK_NEAR(cg_closest_point_triangle(p6, a, a, a, q, w), 9.0, 1e-12);
}

/* every slot in exactly one leaf, children inside parents */
static int check_tree(const cg_bvh *b) {
    int ok = 1;
    uint32_t *seen = calloc(b->nslots + 1, sizeof *seen);
    for (uint32_t i = 0; i < b->nnodes; i++) {
        const cg_bvh_node *n = &b->nodes[i];
        if (n->count) {
            for (uint32_t s = n->first; s < n->first + n->count; s++) {
                if (s >= b->nslots) { ok = 0; break; }
                seen[s]++;
                const float *tp = b->tri_pos + 9 * (size_t)s;
                for (int j = 0; j < 9; j++)
                    if (tp[j] < n->min[j % 3] || tp[j] > n->max[j % 3]) ok = 0;
            }
        } else {
            if (n->first + 1 >= b->nnodes) { ok = 0; continue; }
            for (int c = 0; c < 2; c++) {
                const cg_bvh_node *ch = &b->nodes[n->first + c];
                for (int k = 0; k < 3; k++)
                    if (ch->min[k] < n->min[k] || ch->max[k] > n->max[k]) ok = 0;
            }
        }
    }
    for (uint32_t s = 0; s < b->nslots; s++)
        if (seen[s] != 1) ok = 0;
    free(seen);
    return ok;
}

static void test_sphere_queries(void) {
    cg_mesh m;
    make_sphere(&m, 1.0f, 40, 60);
    REQUIRE(m.nf == 2 * 60 * 39);
    for (int variant = 0; variant < 3; variant++) {
        cg_bvh b;
        cg_error err = {0};
        cg_bvh_options o = {.median_split = variant == 1, .threads = variant == 2 ? 1 : 0,
                            .leaf_size = variant == 2 ? 1 : 0};
        REQUIRE(cg_bvh_build_mesh(&b, &m, &o, &err) == CG_OK);
        CHECK_EQ(b.nslots, m.nf);
        CHECK(check_tree(&b));
        CHECK(b.depth > 5 && b.depth < 40);
        int mism = 0, miss = 0;
        for (int q = 0; q < 300; q++) {
            float pf[3];
            for (int k = 0; k < 3; k++) pf[k] = (float)(rnd() * 4 - 2);
            uint32_t bt;
            double want = brute_closest(&m, pf, &bt);
            cg_bvh_hit h;
            if (!cg_bvh_closest_point(&b, pf, INFINITY, &h)) { miss++; continue; }
            if (fabs(h.dist2 - want) > 1e-12) mism++;
            /* the point is where the barycentrics say */
            const uint32_t *v = m.corners + 3 * h.tri;
            for (int k = 0; k < 3; k++) {
                double x = h.bary[0] * m.pos[3 * v[0] + k] + h.bary[1] * m.pos[3 * v[1] + k] +
                           h.bary[2] * m.pos[3 * v[2] + k];
                if (fabs(x - h.point[k]) > 1e-5) mism++;
            }
            /* the hint changes nothing but speed */
            cg_bvh_hit h2;
            cg_bvh_closest_point_hint(&b, pf, INFINITY, (uint32_t)(q * 37) % m.nf, &h2);
            if (fabs(h2.dist2 - want) > 1e-12) mism++;
        }
        CHECK_EQ(miss, 0);
        CHECK_EQ(mism, 0);
        /* bounded search */
        float far[3] = {5, 0, 0};
        cg_bvh_hit h;
        CHECK(!cg_bvh_closest_point(&b, far, 3.5, &h));
        CHECK(cg_bvh_closest_point(&b, far, 4.1, &h));
        CHECK_NEAR(sqrt(h.dist2), 4.0, 1e-3);
        /* rays from outside towards the centre hit the sphere at r ~ 1 */
        int bad = 0;
        for (int q = 0; q < 200; q++) {
            double th = acos(2 * rnd() - 1), ph = 2 * M_PI * rnd();
            float d[3] = {(float)(sin(th) * cos(ph)), (float)(sin(th) * sin(ph)), (float)cos(th)};
            float org[3] = {3 * d[0], 3 * d[1], 3 * d[2]}, dir[3] = {-d[0], -d[1], -d[2]};
            cg_bvh_hit rh;
            if (!cg_bvh_raycast(&b, org, dir, 0, INFINITY, CG_RAY_FIRST, &rh)) { bad++; continue; }
            if (rh.t < 1.9999 || rh.t > 2.01) bad++; /* faces lie inside the unit sphere */
            if (!cg_bvh_raycast(&b, org, dir, 0, INFINITY, CG_RAY_ANY, &rh)) bad++;
            if (rh.t < 1.99 || rh.t > 4.0001) bad++;
            /* from the centre outwards: the exit point */
            float zero[3] = {0, 0, 0};
            if (!cg_bvh_raycast(&b, zero, d, 0, INFINITY, CG_RAY_FIRST, &rh) || rh.t < 0.99 || rh.t > 1.0001) bad++;
            /* too short a ray misses */
            if (cg_bvh_raycast(&b, org, dir, 0, 1.9, CG_RAY_FIRST, &rh)) bad++;
        }
        CHECK_EQ(bad, 0);
        /* axis-parallel ray through a pole vertex region */
        float org[3] = {0.01f, 0.02f, 5}, dir[3] = {0, 0, -1};
        cg_bvh_hit rh;
        CHECK(cg_bvh_raycast(&b, org, dir, 0, INFINITY, CG_RAY_FIRST, &rh));
        CHECK_NEAR(rh.t, 4.0, 1e-3);
        cg_bvh_free(&b);
    }
    cg_mesh_free(&m);
}

typedef struct pair_acc { uint64_t n, bad; uint32_t last_a; } pair_acc;
static int count_pair(uint32_t a, uint32_t b, void *user) {
    pair_acc *p = user;
    p->n++;
    if (a >= b) p->bad++;
    return 0;
}
static int stop_pair(uint32_t a, uint32_t b, void *user) {
    (void)a; (void)b;
    return ++((pair_acc *)user)->n >= 10;
}

static void tri_box(const cg_mesh *m, uint32_t t, float mn[3], float mx[3]) {
    const uint32_t *v = m->corners + 3 * t;
    for (int k = 0; k < 3; k++) {
        mn[k] = fminf(m->pos[3 * v[0] + k], fminf(m->pos[3 * v[1] + k], m->pos[3 * v[2] + k]));
        mx[k] = fmaxf(m->pos[3 * v[0] + k], fmaxf(m->pos[3 * v[1] + k], m->pos[3 * v[2] + k]));
    }
}

static void test_overlap(void) {
    cg_mesh m, m2;
    make_sphere(&m, 1.0f, 12, 16);
    make_sphere(&m2, 1.0f, 10, 14);
    for (uint32_t v = 0; v < m2.nv; v++) m2.pos[3 * v] += 1.2f;
    cg_bvh b, b2;
    cg_error err = {0};
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    REQUIRE(cg_bvh_build_mesh(&b2, &m2, NULL, &err) == CG_OK);
    uint64_t want = 0, want2 = 0;
    for (uint32_t i = 0; i < m.nf; i++) {
        float a0[3], a1[3];
        tri_box(&m, i, a0, a1);
        for (uint32_t j = 0; j < m.nf; j++) {
            float b0[3], b1[3];
            tri_box(&m, j, b0, b1);
            int ov = a0[0] <= b1[0] && b0[0] <= a1[0] && a0[1] <= b1[1] && b0[1] <= a1[1] &&
                     a0[2] <= b1[2] && b0[2] <= a1[2];
            if (ov && i < j) want++;
        }
        for (uint32_t j = 0; j < m2.nf; j++) {
            float b0[3], b1[3];
            tri_box(&m2, j, b0, b1);
            want2 += a0[0] <= b1[0] && b0[0] <= a1[0] && a0[1] <= b1[1] && b0[1] <= a1[1] &&
                     a0[2] <= b1[2] && b0[2] <= a1[2];
        }
    }
    pair_acc acc = {0};
    uint64_t n = 0;
    CHECK(cg_bvh_overlap_pairs(&b, NULL, 0, count_pair, &acc, &n, &err) == CG_OK);
    CHECK_EQ(n, want);
    CHECK_EQ(acc.n, want);
    CHECK_EQ(acc.bad, 0);
    CHECK(want > m.nf); /* neighbours share corners, so they overlap */
    CHECK(cg_bvh_overlap_pairs(&b, &b2, 0, NULL, NULL, &n, &err) == CG_OK);
    CHECK_EQ(n, want2);
    CHECK(want2 > 0);
    pair_acc st = {0};
    CHECK(cg_bvh_overlap_pairs(&b, NULL, 0, stop_pair, &st, &n, &err) == CG_OK);
    CHECK_EQ(st.n, 10);
    cg_bvh_free(&b);
    cg_bvh_free(&b2);
    cg_mesh_free(&m);
    cg_mesh_free(&m2);
}

/* the frustum test reads user as a cg_bvh_frustum: make it the first member */
typedef struct cull_acc { cg_bvh_frustum f; uint32_t n; } cull_acc;
static void cull_leaf(const uint32_t *tris, uint32_t n, void *user) {
    (void)tris;
    ((cull_acc *)user)->n += n;
}

static void test_cull(void) {
    cg_mesh m;
    make_sphere(&m, 1.0f, 30, 40);
    cg_bvh b;
    cg_error err = {0};
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    cull_acc all = {0};
    cg_bvh_traverse(&b, NULL, cull_leaf, &all);
    CHECK_EQ(all.n, m.nf);
    /* half space x >= 0.5: at least the triangles entirely there, and
     * well under half of all */
    cull_acc part = {.f = {.planes = {{1, 0, 0, -0.5f}}, .nplanes = 1}};
    cg_bvh_traverse(&b, cg_bvh_frustum_test, cull_leaf, &part);
    uint32_t inside = 0;
    for (uint32_t t = 0; t < m.nf; t++) {
        float mn[3], mx[3];
        tri_box(&m, t, mn, mx);
        inside += mn[0] >= 0.5f;
    }
    CHECK(inside > 0);
    CHECK(part.n >= inside);
    CHECK(part.n < m.nf / 2);
    /* a box frustum around everything takes all; one beside it takes none */
    cull_acc box = {.f = {.planes = {{1, 0, 0, 2}, {-1, 0, 0, 2}, {0, 1, 0, 2}, {0, -1, 0, 2},
                                     {0, 0, 1, 2}, {0, 0, -1, 2}}, .nplanes = 6}};
    cg_bvh_traverse(&b, cg_bvh_frustum_test, cull_leaf, &box);
    CHECK_EQ(box.n, m.nf);
    cull_acc none = {.f = {.planes = {{1, 0, 0, -5}}, .nplanes = 1}};
    cg_bvh_traverse(&b, cg_bvh_frustum_test, cull_leaf, &none);
    CHECK_EQ(none.n, 0);
    cg_bvh_free(&b);
    cg_mesh_free(&m);
}

static void test_polygons_and_bad_input(void) {
    /* a quad and a pentagon; one triangle with a NaN corner; one with an index out of range */
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 10, 0, 4, 4 + 5 + 3 + 3, 1, &err) == CG_OK);
    float p[30] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 3, 0, 0, 4, 0, 0, 4.5f, 1, 0, 3.5f, 2, 0, 2.5f, 1, 0, NAN, 0, 0};
    memcpy(m.pos, p, sizeof p);
    uint32_t c[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 1, 9, 0, 1, 2};
    memcpy(m.corners, c, sizeof c);
    m.offsets[0] = 0; m.offsets[1] = 4; m.offsets[2] = 9; m.offsets[3] = 12; m.offsets[4] = 15;
    cg_bvh b;
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    CHECK_EQ(b.ntris, 2 + 3 + 1 + 1);
    CHECK_EQ(b.nslots, 6); /* the NaN triangle is left out */
    cg_bvh_hit h;
    float q[3] = {3.5f, 1, 1};
    CHECK(cg_bvh_closest_point(&b, q, INFINITY, &h));
    CHECK_EQ(h.face, 1);
    CHECK_NEAR(h.dist2, 1.0, 1e-9);
    float q2[3] = {0.5f, 0.5f, -2};
    CHECK(cg_bvh_closest_point(&b, q2, INFINITY, &h));
    CHECK(h.face == 0 || h.face == 3);
    float o[3] = {0.9f, 0.9f, 1}, d[3] = {0, 0, -1};
    CHECK(cg_bvh_raycast(&b, o, d, 0, INFINITY, CG_RAY_FIRST, &h));
    CHECK(h.face == 0 || h.face == 3);
    CHECK_NEAR(h.t, 1.0, 1e-6);
    cg_bvh_free(&b);
    /* out-of-range index in the plain-array build is skipped, not read */
    uint32_t tris[6] = {0, 1, 2, 0, 1, 99};
    REQUIRE(cg_bvh_build(&b, m.pos, m.nv, tris, 2, NULL, &err) == CG_OK);
    CHECK_EQ(b.nslots, 1);
    cg_bvh_free(&b);
    /* empty */
    REQUIRE(cg_bvh_build(&b, NULL, 0, NULL, 0, NULL, &err) == CG_OK);
    CHECK(!cg_bvh_closest_point(&b, q, INFINITY, &h));
    CHECK(!cg_bvh_raycast(&b, o, d, 0, INFINITY, CG_RAY_FIRST, &h));
    cg_bvh_free(&b);
    cg_mesh_free(&m);
}

static void test_dragon(void) {
    NEED_DATA(path, "large/stanford_dragon_vrip.ply");
    cg_mesh m;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    REQUIRE(m.nf == 871414);
    cg_bvh b, b1;
    double t0 = now(), c0 = cpu();
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    double t1 = now(), c1 = cpu();
    cg_bvh_options one = {.threads = 1};
    REQUIRE(cg_bvh_build_mesh(&b1, &m, &one, &err) == CG_OK);
    double t2 = now(), c2 = cpu();
    fprintf(stderr, "  dragon: build %.3f s wall / %.3f s cpu (2 threads), %.3f s wall / %.3f s cpu (1 thread); "
            "%u nodes, depth %u\n", t1 - t0, c1 - c0, t2 - t1, c2 - c1, b.nnodes, b.depth);
    CHECK_EQ(b.nslots, 871414);
    CHECK(check_tree(&b));
    CHECK(c1 - c0 < 10.0); /* cpu, not wall: the machine is shared; measured ~1 s cpu */
    /* queries agree with brute force on a few points, and between the trees */
    float mn[3] = {m.pos[0], m.pos[1], m.pos[2]}, mx[3] = {m.pos[0], m.pos[1], m.pos[2]};
    for (uint32_t v = 0; v < m.nv; v++)
        for (int k = 0; k < 3; k++) {
            mn[k] = fminf(mn[k], m.pos[3 * v + k]);
            mx[k] = fmaxf(mx[k], m.pos[3 * v + k]);
        }
    int mism = 0;
    for (int q = 0; q < 4; q++) {
        float p[3];
        for (int k = 0; k < 3; k++) p[k] = (float)(mn[k] + (mx[k] - mn[k]) * (rnd() * 1.4 - 0.2));
        uint32_t bt;
        double want = brute_closest(&m, p, &bt);
        cg_bvh_hit h;
        if (!cg_bvh_closest_point(&b, p, INFINITY, &h) || fabs(h.dist2 - want) > 1e-12 * (1 + want)) mism++;
    }
    CHECK_EQ(mism, 0);
    int n = 20000;
    double t3 = now();
    for (int q = 0; q < n; q++) {
        float p[3];
        for (int k = 0; k < 3; k++) p[k] = (float)(mn[k] + (mx[k] - mn[k]) * rnd());
        cg_bvh_hit h, h1;
        cg_bvh_closest_point(&b, p, INFINITY, &h);
        cg_bvh_closest_point(&b1, p, INFINITY, &h1);
        if (h.dist2 != h1.dist2) mism++;
    }
    double t4 = now();
    CHECK_EQ(mism, 0);
    fprintf(stderr, "  dragon: %d random closest-point queries in each tree: %.3f s\n", n, t4 - t3);
    cg_bvh_free(&b);
    cg_bvh_free(&b1);
    cg_mesh_free(&m);
}

/* Generalised winding number by solid angles (Van Oosterom-Strackee):
 * about 1 inside a closed outward surface, 0 outside. */
static double winding(const cg_mesh *m, const float pf[3]) {
    double w = 0;
    for (uint32_t t = 0; t < m->nf; t++) {
        double a[3], b[3], c[3];
        for (int k = 0; k < 3; k++) {
            a[k] = m->pos[3 * m->corners[3 * t] + k] - pf[k];
            b[k] = m->pos[3 * m->corners[3 * t + 1] + k] - pf[k];
            c[k] = m->pos[3 * m->corners[3 * t + 2] + k] - pf[k];
        }
        double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]),
               lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
        double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2],
               ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
        w += 2 * atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
    }
    return w / (4 * M_PI);
}

/* Inside test against the winding number on a real closed mesh (spot),
 * at random points of its box and at points just off the surface. */
static void test_inside(void) {
    NEED_DATA(path, "scans/spot_triangulated.obj");
    cg_mesh m;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    cg_bvh b;
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    float lo[3], hi[3];
    cg_mesh_bbox(&m, lo, hi);
    int wrong = 0, inside = 0, n = 400;
    for (int q = 0; q < n; q++) {
        float p[3];
        for (int k = 0; k < 3; k++) p[k] = (float)(lo[k] + (hi[k] - lo[k]) * (rnd() * 1.2 - 0.1));
        int want = winding(&m, p) > 0.5;
        inside += want;
        wrong += cg_bvh_inside(&b, p) != want;
    }
    CHECK_EQ(wrong, 0);
    CHECK(inside > 20 && inside < n - 20);
    /* face centroids pushed a little in and out along the face normal */
    wrong = 0;
    for (uint32_t f = 0; f < m.nf; f += 37) {
        const float *a = m.pos + 3 * m.corners[3 * f], *b1 = m.pos + 3 * m.corners[3 * f + 1],
                    *c = m.pos + 3 * m.corners[3 * f + 2];
        double e1[3], e2[3], nr[3];
        for (int k = 0; k < 3; k++) { e1[k] = b1[k] - a[k]; e2[k] = c[k] - a[k]; }
        nr[0] = e1[1] * e2[2] - e1[2] * e2[1]; nr[1] = e1[2] * e2[0] - e1[0] * e2[2]; nr[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double l = sqrt(nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2]);
        if (!(l > 0)) continue;
        for (int s = -1; s <= 1; s += 2) {
            float p[3];
            for (int k = 0; k < 3; k++) p[k] = (float)((a[k] + b1[k] + c[k]) / 3 + s * 1e-3 * nr[k] / l);
            wrong += cg_bvh_inside(&b, p) != (s < 0);
        }
    }
    CHECK_EQ(wrong, 0);
    cg_bvh b0;
    REQUIRE(cg_bvh_build(&b0, NULL, 0, NULL, 0, NULL, &err) == CG_OK);
    CHECK(!cg_bvh_inside(&b0, lo));
    cg_bvh_free(&b0);
    cg_bvh_free(&b);
    cg_mesh_free(&m);
}

/* Box queries against brute force over the triangles' own boxes, on a
 * sphere: random boxes of several sizes, inside, across and outside. */
static void test_box_overlaps(void) {
    cg_mesh m;
    make_sphere(&m, 1.0f, 24, 32);
    cg_error err = {0};
    cg_bvh b;
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    int wrong = 0, hits = 0;
    for (int q = 0; q < 500; q++) {
        float lo[3], hi[3];
        double size = q % 3 == 0 ? 0.01 : q % 3 == 1 ? 0.2 : 1.0;
        for (int k = 0; k < 3; k++) {
            lo[k] = (float)(rnd() * 3 - 1.5);
            hi[k] = (float)(lo[k] + size * rnd());
        }
        int want = 0;
        for (uint32_t t = 0; t < m.nf && !want; t++) {
            int ov = 1;
            for (int k = 0; k < 3 && ov; k++) {
                float a = m.pos[3 * m.corners[3 * t] + k], c = m.pos[3 * m.corners[3 * t + 1] + k],
                      d = m.pos[3 * m.corners[3 * t + 2] + k];
                ov = fminf(a, fminf(c, d)) <= hi[k] && fmaxf(a, fmaxf(c, d)) >= lo[k];
            }
            want = ov;
        }
        hits += want;
        wrong += cg_bvh_box_overlaps(&b, lo, hi) != want;
    }
    CHECK_EQ(wrong, 0);
    CHECK(hits > 20 && hits < 480);
    cg_bvh b0;
    REQUIRE(cg_bvh_build(&b0, NULL, 0, NULL, 0, NULL, &err) == CG_OK);
    float lo[3] = {-9, -9, -9}, hi[3] = {9, 9, 9};
    CHECK(!cg_bvh_box_overlaps(&b0, lo, hi));
    cg_bvh_free(&b0);
    cg_bvh_free(&b);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_triangle);
    RUN(test_box_overlaps);
    RUN(test_inside);
    RUN(test_sphere_queries);
    RUN(test_overlap);
    RUN(test_cull);
    RUN(test_polygons_and_bad_input);
    RUN(test_dragon);
    return TEST_RESULT();
}
