/* test_octree.c - the adaptive octree on an analytic sphere: refinement,
 * per-level counts, balance, point / ray / neighbour queries, conversions,
 * and the adaptive dual contour (closed, manifold, area and volume). */
#include "test.h"

#include "cg_contour.h"
#include "cg_octree.h"
#include "cg_report.h"
#include "cg_sdf.h"
#include "cg_sdf_volume.h"
#include "test_sphere.h"

static const double C[3] = {0.1, -0.05, 0.03}, R = 1.0;

static double sphere(void *user, const double p[3]) {
    (void)user;
    double d[3] = {p[0] - C[0], p[1] - C[1], p[2] - C[2]};
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - R;
}

static cg_result build(cg_octree *o, uint32_t depth, double error, int balance) {
    cg_octree_options opt = {.depth = depth, .error = error, .balance = balance};
    double lo[3], hi[3];
    for (int c = 0; c < 3; c++) lo[c] = C[c] - R, hi[c] = C[c] + R;
    cg_error err = {0};
    cg_octree_init(o);
    cg_result r = cg_octree_from_fn(sphere, NULL, 1.0, lo, hi, &opt, o, &err);
    if (r) fprintf(stderr, "   build: %s\n", err.msg);
    return r;
}

static double cell_centre_dist(const cg_octree *o, const cg_oct_cell *c, double *half_diag) {
    double s = cg_octree_cell(o) * (double)(1u << (o->depth - c->level)), p[3];
    for (int k = 0; k < 3; k++) p[k] = o->origin[k] + s * (c->xyz[k] + 0.5);
    *half_diag = 0.5 * sqrt(3.0) * s;
    return sphere(NULL, p);
}

static void test_refinement(void) {
    cg_octree o;
    REQUIRE(build(&o, 7, -1, 0) == CG_OK);
    cg_octree_stats st;
    cg_octree_stats_compute(&o, &st);
    double h = st.finest_cell;
    /* node count of a full 8-ary tree: 1 + 8 * inner nodes */
    CHECK_EQ(st.nodes, 1 + 8 * (st.nodes - st.leaves));
    CHECK_EQ(st.nodes, o.nnodes);
    uint64_t sum = 0;
    for (uint32_t l = 0; l <= 7; l++) sum += st.level[l].leaves;
    CHECK_EQ(sum, st.leaves);
    CHECK_EQ(st.level[0].nodes, 1);
    CHECK_EQ(st.level[1].nodes, 8);
    CHECK_EQ(st.level[2].nodes, 64);
    /* the finest leaves the sphere crosses: about 3/2 * area / h^2 (the mean
     * projected width of a cube over a surface) */
    double expect = 1.5 * 4 * M_PI * R * R / (h * h);
    fprintf(stderr, "   depth 7: %llu nodes, %llu leaves, %llu surface leaves at the finest level (expected ~%.0f)\n",
            (unsigned long long)st.nodes, (unsigned long long)st.leaves,
            (unsigned long long)st.level[7].surface_leaves, expect);
    CHECK(st.level[7].surface_leaves > 0.8 * expect && st.level[7].surface_leaves < 1.25 * expect);
    for (uint32_t l = 0; l < 7; l++) CHECK_EQ(st.level[l].surface_leaves, 0);
    /* every coarser leaf is one the sphere cannot reach */
    cg_oct_cell *cells;
    uint32_t n;
    cg_error err = {0};
    REQUIRE(cg_octree_leaves(&o, &cells, &n, &err) == CG_OK);
    CHECK_EQ(n, st.leaves);
    int bad = 0;
    for (uint32_t i = 0; i < n; i++) {
        double hd, d = cell_centre_dist(&o, &cells[i], &hd);
        if (cells[i].level < 7 && fabs(d) <= hd) bad++;
    }
    CHECK_EQ(bad, 0);
    /* face neighbours: the neighbour holds the point just across the face */
    int nbad = 0;
    for (uint32_t i = 0; i < n; i += 7)
        for (int d = 0; d < 6; d++) {
            cg_oct_cell nb;
            double s = h * (double)(1u << (7 - cells[i].level)), p[3];
            for (int k = 0; k < 3; k++) p[k] = o.origin[k] + s * (cells[i].xyz[k] + 0.5);
            p[d >> 1] += (d & 1 ? 1 : -1) * (0.5 * s + 0.25 * h);
            int has = cg_octree_neighbor(&o, &cells[i], d, &nb);
            cg_oct_cell at;
            int in = cg_octree_locate(&o, p, &at);
            if (has != in) { nbad++; continue; }
            if (!has) continue;
            if (nb.level > cells[i].level || at.level < nb.level) { nbad++; continue; }
            for (int k = 0; k < 3; k++)
                if (at.xyz[k] >> (at.level - nb.level) != nb.xyz[k]) nbad++;
        }
    CHECK_EQ(nbad, 0);
    free(cells);
    CHECK(!st.balanced); /* surface-refined: coarse leaves far out meet fine ones */
    cg_octree_free(&o);
}

static void test_balance(void) {
    cg_octree o;
    REQUIRE(build(&o, 7, 0, 1) == CG_OK);
    CHECK(cg_octree_is_balanced(&o));
    /* the property itself: no face neighbour leaf two levels apart */
    cg_oct_cell *cells;
    uint32_t n;
    cg_error err = {0};
    REQUIRE(cg_octree_leaves(&o, &cells, &n, &err) == CG_OK);
    int bad = 0;
    for (uint32_t i = 0; i < n; i++)
        for (int d = 0; d < 6; d++) {
            cg_oct_cell nb;
            if (!cg_octree_neighbor(&o, &cells[i], d, &nb)) continue;
            if (!o.child[nb.node] && nb.level + 1 < cells[i].level) bad++;
        }
    CHECK_EQ(bad, 0);
    free(cells);
    /* balancing an unbalanced tree afterwards */
    cg_octree u;
    REQUIRE(build(&u, 6, -1, 0) == CG_OK);
    CHECK(!cg_octree_is_balanced(&u));
    uint32_t before = u.nnodes;
    CHECK(cg_octree_balance(&u, &err) == CG_OK);
    CHECK(cg_octree_is_balanced(&u));
    CHECK(u.nnodes > before);
    cg_octree_free(&u);
    cg_octree_free(&o);
}

static uint32_t rnd(uint32_t *s) {
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static void test_queries(void) {
    for (int simplified = 0; simplified < 2; simplified++) {
        cg_octree o;
        REQUIRE(build(&o, 7, simplified ? 0.05 : -1, 0) == CG_OK);
        double h = cg_octree_cell(&o), worst = 0;
        uint32_t seed = 7;
        int n = 0;
        for (int i = 0; i < 4000; i++) {
            double p[3];
            for (int k = 0; k < 3; k++) p[k] = C[k] + 2.4 * ((rnd(&seed) & 0xffff) / 65535.0 - 0.5);
            double d = sphere(NULL, p);
            if (fabs(d) > 2 * h) continue;
            double s = cg_octree_sample(&o, p);
            worst = fmax(worst, fabs(s - d));
            n++;
        }
        fprintf(stderr, "   %s: %d samples near the surface, worst |sample - sdf| = %.3g cells\n",
                simplified ? "simplified" : "full", n, worst / h);
        CHECK(n > 100);
        CHECK(worst < (simplified ? 0.3 : 0.1) * h);
        double far[3] = {100, 0, 0};
        CHECK(isnan(cg_octree_sample(&o, far)));
        /* rays: the first crossing at the analytic distance */
        double rw = 0;
        for (int i = 0; i < 50; i++) {
            double org[3] = {C[0] + 3, C[1] + 0.6 * ((rnd(&seed) & 0xffff) / 65535.0 - 0.5),
                             C[2] + 0.6 * ((rnd(&seed) & 0xffff) / 65535.0 - 0.5)};
            double dir[3] = {-1, 0.05, -0.02};
            /* |org + t dir - C| = R */
            double oc[3] = {org[0] - C[0], org[1] - C[1], org[2] - C[2]};
            double a = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
            double b = 2 * (oc[0] * dir[0] + oc[1] * dir[1] + oc[2] * dir[2]);
            double c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - R * R;
            double t = (-b - sqrt(b * b - 4 * a * c)) / (2 * a);
            cg_oct_hit hit;
            REQUIRE(cg_octree_ray(&o, org, dir, 10, &hit));
            rw = fmax(rw, fabs(hit.t - t) * sqrt(a));
            CHECK(fabs(sphere(NULL, hit.p)) < 0.3 * h);
        }
        fprintf(stderr, "   rays: worst distance error %.3g cells\n", rw / h);
        CHECK(rw < (simplified ? 0.3 : 0.05) * h);
        double org[3] = {C[0] + 3, C[1] + 3, C[2]}, dir[3] = {1, 0, 0};
        cg_oct_hit hit;
        CHECK(!cg_octree_ray(&o, org, dir, 10, &hit));
        cg_octree_free(&o);
    }
}

static void test_conversions(void) {
    cg_octree o;
    REQUIRE(build(&o, 6, 0.05, 0) == CG_OK);
    double h = cg_octree_cell(&o);
    cg_error err = {0};
    cg_volume v;
    REQUIRE(cg_octree_to_volume(&o, 0, &v, &err) == CG_OK);
    CHECK(v.voxel == h);
    CHECK(v.grid_class == CG_VOL_LEVEL_SET);
    cg_octree b;
    cg_octree_init(&b);
    /* one level deeper: the band reaches past the 2^6 cells of the first */
    cg_octree_options opt = {.depth = 7, .error = 0.05};
    REQUIRE(cg_octree_from_volume(&v, &opt, &b, &err) == CG_OK);
    CHECK_NEAR(cg_octree_cell(&b), h, 1e-12);
    /* the centre is inside, far points outside: the flood fill's signs */
    CHECK(cg_volume_get(&v, (int32_t)((C[0] - o.origin[0]) / h), (int32_t)((C[1] - o.origin[1]) / h),
                        (int32_t)((C[2] - o.origin[2]) / h)) < 0);
    cg_dense d;
    REQUIRE(cg_octree_to_dense(&o, &d, &err) == CG_OK);
    CHECK_EQ(d.dims[0], 65);
    cg_octree c;
    cg_octree_init(&c);
    REQUIRE(cg_octree_from_dense(&d, h, o.origin, CG_VOL_LEVEL_SET, (float)(3 * h), &opt, &c, &err) == CG_OK);
    uint32_t seed = 3;
    double wv = 0, wd = 0;
    int n = 0;
    for (int i = 0; i < 3000; i++) {
        double p[3];
        for (int k = 0; k < 3; k++) p[k] = C[k] + 2.4 * ((rnd(&seed) & 0xffff) / 65535.0 - 0.5);
        if (fabs(sphere(NULL, p)) > 1.5 * h) continue;
        double a = cg_octree_sample(&o, p);
        wv = fmax(wv, fabs(cg_octree_sample(&b, p) - a));
        wd = fmax(wd, fabs(cg_octree_sample(&c, p) - a));
        n++;
    }
    fprintf(stderr, "   round trips near the surface (%d points): via volume %.3g cells, via dense %.3g cells\n", n,
            wv / h, wd / h);
    CHECK(n > 50);
    CHECK(wv < 0.2 * h);
    CHECK(wd < 0.2 * h);
    cg_dense_free(&d);
    cg_volume_free(&v);
    cg_octree_free(&b);
    cg_octree_free(&c);
    cg_octree_free(&o);
}

/* closed, manifold, oriented outward: every edge used by exactly two faces */
static int closed_manifold(const cg_mesh *m, cg_report *r) {
    cg_report_options ro = {0, 0, 0};
    cg_error err = {0};
    if (cg_report_compute(m, &ro, r, &err) != CG_OK) return 0;
    int ok = r->closed && r->manifold && r->oriented && r->volume > 0 && r->boundary_edges == 0 &&
             r->nonmanifold_edges == 0 && m->nf > 0;
    if (!ok)
        fprintf(stderr, "   %u triangles: closed %d manifold %d oriented %d volume %g boundary %llu nm edges %llu nm vertices %llu\n",
                m->nf, r->closed, r->manifold, r->oriented, r->volume, (unsigned long long)r->boundary_edges,
                (unsigned long long)r->nonmanifold_edges, (unsigned long long)r->nonmanifold_vertices);
    return ok;
}

static void test_contour(void) {
    /* uniform marching cubes at the same finest cell, for the count */
    cg_octree ref;
    REQUIRE(build(&ref, 7, -1, 0) == CG_OK);
    double h = cg_octree_cell(&ref);
    cg_sdf s;
    cg_error err = {0};
    REQUIRE(cg_sdf_parse("translate(0.1,-0.05,0.03, sphere(1))", &s, &err) == CG_OK);
    cg_sdf_volume_options so = {.voxel = h};
    cg_volume v;
    REQUIRE(cg_volume_from_sdf(&s, &so, &v, &err) == CG_OK);
    cg_mesh mc;
    cg_mesh_init(&mc);
    REQUIRE(cg_volume_contour(&v, NULL, &mc, NULL, &err) == CG_OK);
    cg_volume_free(&v);
    const char *names[] = {"full", "simplified", "simplified, balanced"};
    for (int mode = 0; mode < 3; mode++) {
        cg_octree o;
        REQUIRE(build(&o, 7, mode ? 0.05 : -1, mode == 2) == CG_OK);
        cg_mesh m;
        cg_mesh_init(&m);
        cg_octree_contour_info info;
        REQUIRE(cg_octree_contour(&o, &m, &info, &err) == CG_OK);
        cg_report r;
        int ok = closed_manifold(&m, &r);
        CHECK(ok);
        double A = 4 * M_PI * R * R, V = 4.0 / 3 * M_PI * R * R * R;
        cg_octree_stats st;
        cg_octree_stats_compute(&o, &st);
        fprintf(stderr, "   %s: %llu leaves -> %u triangles (uniform MC %u), area %.5f (%.3f%%), volume %.5f (%.3f%%), %u triangles of 3 leaves\n",
                names[mode], (unsigned long long)st.leaves, m.nf, mc.nf, r.area, 100 * (r.area / A - 1),
                r.volume, 100 * (r.volume / V - 1), info.degenerate);
        CHECK(fabs(r.area / A - 1) < 0.01);
        CHECK(fabs(r.volume / V - 1) < 0.01);
        if (mode) CHECK(m.nf < mc.nf / 2);
        cg_report_free(&r);
        cg_mesh_free(&m);
        cg_octree_free(&o);
    }
    /* an SDF expression through cg_octree_from_sdf: a torus, closed too */
    cg_sdf t;
    REQUIRE(cg_sdf_parse("torus(1, 0.3)", &t, &err) == CG_OK);
    cg_octree o;
    cg_octree_init(&o);
    cg_octree_options opt = {.depth = 7};
    REQUIRE(cg_octree_from_sdf(&t, &opt, &o, &err) == CG_OK);
    cg_mesh m;
    cg_mesh_init(&m);
    REQUIRE(cg_octree_contour(&o, &m, NULL, &err) == CG_OK);
    cg_report r;
    CHECK(closed_manifold(&m, &r));
    CHECK_EQ(r.euler, 0);
    CHECK_NEAR(r.volume, 2 * M_PI * M_PI * 1 * 0.09, 0.02 * 2 * M_PI * M_PI * 0.09);
    cg_report_free(&r);
    cg_mesh_free(&m);
    cg_octree_free(&o);
    cg_sdf_free(&t);
    cg_sdf_free(&s);
    cg_mesh_free(&mc);
    cg_octree_free(&ref);
}

/* A mesh: triangle-box refinement on both cores, the same tree on one. */
static void test_mesh(void) {
    cg_mesh m;
    make_sphere(&m, 64, 32, 1.0f);
    cg_error err = {0};
    cg_octree a, b;
    cg_octree_init(&a), cg_octree_init(&b);
    cg_octree_options o2 = {.depth = 7, .threads = 2}, o1 = {.depth = 7, .threads = 1};
    REQUIRE(cg_octree_from_mesh(&m, &o2, &a, &err) == CG_OK);
    REQUIRE(cg_octree_from_mesh(&m, &o1, &b, &err) == CG_OK);
    CHECK_EQ(a.nnodes, b.nnodes);
    CHECK(a.nnodes == b.nnodes && !memcmp(a.child, b.child, a.nnodes * sizeof *a.child) &&
          !memcmp(a.val, b.val, a.nnodes * 8 * sizeof *a.val));
    cg_octree_stats st;
    cg_octree_stats_compute(&a, &st);
    CHECK(st.level[7].surface_leaves > 0);
    /* a point on the sphere samples to ~0, the centre inside */
    double p[3] = {0, 0, 1}, c[3] = {0, 0, 0};
    CHECK(fabs(cg_octree_sample(&a, p)) < 0.05);
    CHECK(cg_octree_sample(&a, c) < 0);
    cg_mesh out;
    cg_mesh_init(&out);
    REQUIRE(cg_octree_contour(&a, &out, NULL, &err) == CG_OK);
    cg_report r;
    CHECK(closed_manifold(&out, &r));
    CHECK_NEAR(r.volume, 4.0 / 3 * M_PI, 0.03 * 4.0 / 3 * M_PI); /* the polygon sphere is a little smaller */
    cg_report_free(&r);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
    cg_octree_free(&a), cg_octree_free(&b);
}

static void test_errors(void) {
    cg_octree o;
    cg_octree_init(&o);
    cg_error err = {0};
    cg_octree_options bad = {.depth = 2};
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    CHECK(cg_octree_from_fn(sphere, NULL, 1, lo, hi, &bad, &o, &err) == CG_ERR_INVALID);
    cg_octree_options ok = {.depth = 5};
    double inf[3] = {INFINITY, 0, 0};
    CHECK(cg_octree_from_fn(sphere, NULL, 1, lo, inf, &ok, &o, &err) == CG_ERR_INVALID);
    cg_mesh m;
    cg_mesh_init(&m);
    CHECK(cg_octree_from_mesh(&m, &ok, &o, &err) == CG_ERR_INVALID);
    cg_volume v;
    cg_volume_init(&v, 1, 3, CG_VOL_LEVEL_SET);
    CHECK(cg_octree_from_volume(&v, &ok, &o, &err) == CG_ERR_INVALID);
    cg_volume_free(&v);
    CHECK_EQ(o.nnodes, 0);
    cg_octree_free(&o);
}

int main(void) {
    RUN(test_refinement);
    RUN(test_balance);
    RUN(test_queries);
    RUN(test_conversions);
    RUN(test_contour);
    RUN(test_mesh);
    RUN(test_errors);
    return TEST_RESULT();
}
