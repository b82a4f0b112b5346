/* test_cgal.c - the CGAL bridge (bridge/cgal/cg_cgal.h; the reference pipeline:
 * tests/oracle/cgal/cg_cgal_repair_pipeline.h) on corpus meshes.
 *
 * Self-intersection counts are checked against MANIFEST.md ("self-intersecting
 * face pairs").  The manifest's checker only looked for an edge of one
 * triangle crossing the interior of another triangle that shares no vertex
 * with it; CGAL (exact predicates) also counts coplanar overlaps, touching
 * contacts and pairs that share a vertex, so it may count more: the table
 * says where the two must agree and where CGAL may only find more. */
#include "cg_bvh.h"
#include "cg_cgal.h"
#include "cg_cgal_repair_pipeline.h"
#include "cg_distance.h"
#include "cg_geom.h"
#include "cg_io.h"
#include "cg_repair.h"
#include "cg_report.h"
#include "test.h"

#include <stdint.h>
#include <time.h>

#ifndef CG_HAVE_CGAL_BRIDGE
static void test_bridge(void) { NEED_BRIDGE("CGAL", 0); }
int main(void) {
    RUN(test_bridge);
    return TEST_RESULT();
}
#else

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* the corpus file rel: 1 read; 0 absent (skip recorded) or unreadable (failure recorded) */
static int load(const char *rel, cg_mesh *m) { return T_LOAD(rel, m); }

static int64_t count_si(const cg_mesh *m) {
    uint64_t n = 0;
    cg_error err = {0};
    if (cg_cgal_self_intersections(m, 0, &n, NULL, &err) != CG_OK) {
        fprintf(stderr, "   self_intersections: %s\n", err.msg);
        return -1;
    }
    return (int64_t)n;
}

/* exact: CGAL must agree with the manifest; otherwise it may find more
 * (coplanar overlaps, touching pairs, pairs sharing a vertex). */
static const struct { const char *file; int64_t manifest; int exact; } si_table[] = {
    {"scans/cgal_camel.off", 20, 1},
    {"formats/ply/camel_be.ply", 20, 1},
    {"scans/dragon_vrip_res4.ply", 2, 0},
    {"broken/trimesh_soup.stl", 1248, 0},
    {"broken/assimp_Spider_binary.stl", 317, 0},
    {"csg/ballA.off", 0, 1},
    {"csg/ballB.off", 0, 1},
    {"scans/cgal_elephant.off", 0, 1},
    {"scans/bunny_npm_lowres.obj", 0, 1},
    {"scans/spot_triangulated.obj", 0, 1},
    {"scans/spot_quadrangulated.obj", 0, 1},
    {"scans/cgal_fandisk.off", 0, 1},
    {"scans/homer.obj", 0, 1},
    {"broken/beetle.obj", 31, 0},
    {"broken/dragon_vrip_res3.ply", 11, 0},
    {"broken/igl_truck.obj", 411, 0},
};

static void test_counts(void) {
    for (size_t i = 0; i < sizeof si_table / sizeof si_table[0]; i++) {
        cg_mesh m;
        if (!load(si_table[i].file, &m)) continue;
        double t0 = now();
        int64_t n = count_si(&m);
        fprintf(stderr, "   %-36s %7u faces: %6lld pairs (manifest %lld) %.3f s\n", si_table[i].file, m.nf,
                (long long)n, (long long)si_table[i].manifest, now() - t0);
        if (si_table[i].exact) CHECK_EQ(n, si_table[i].manifest);
        else CHECK(n >= si_table[i].manifest);
        cg_mesh_free(&m);
    }
}

/* The pair list: sorted, i < j, within range; max_pairs caps it. */
static void test_pairs_list(void) {
    cg_mesh m;
    if (!load("scans/cgal_camel.off", &m)) return;
    cg_error err = {0};
    uint64_t n = 0;
    cg_index_list l = {0, NULL};
    REQUIRE(cg_cgal_self_intersections(&m, 0, &n, &l, &err) == CG_OK);
    CHECK_EQ(l.n, n);
    CHECK(l.idx != NULL);
    for (uint32_t k = 0; k < l.n; k++) {
        CHECK(l.idx[2 * k] < l.idx[2 * k + 1]);
        CHECK(l.idx[2 * k + 1] < m.nf);
        if (k) CHECK(l.idx[2 * k - 2] < l.idx[2 * k] ||
                     (l.idx[2 * k - 2] == l.idx[2 * k] && l.idx[2 * k - 1] < l.idx[2 * k + 1]));
    }
    cg_index_list l5 = {0, NULL};
    uint64_t n5 = 0;
    CHECK(cg_cgal_self_intersections(&m, 5, &n5, &l5, &err) == CG_OK);
    CHECK_EQ(n5, 5);
    CHECK_EQ(l5.n, 5);
    free(l5.idx);

    /* A duplicated face makes the mesh non-manifold: the count then comes
     * from the soup test instead of PMP::self_intersections; both must find
     * the same pairs (the duplicate copies a face that intersects nothing). */
    uint32_t f0 = 0;
    for (;; f0++) {
        int used = 0;
        for (uint32_t k = 0; k < 2 * l.n; k++) used |= l.idx[k] == f0;
        if (!used) break;
    }
    cg_mesh d;
    cg_mesh_init(&d);
    REQUIRE(cg_mesh_alloc(&d, m.nv, 0, m.nf + 1, 3 * (m.nf + 1), 0, &err) == CG_OK);
    memcpy(d.pos, m.pos, sizeof(float) * 3 * m.nv);
    memcpy(d.corners, m.corners, sizeof(uint32_t) * 3 * m.nf);
    memcpy(d.corners + 3 * m.nf, m.corners + 3 * f0, 3 * sizeof(uint32_t));
    cg_index_list ld = {0, NULL};
    uint64_t nd = 0;
    CHECK(cg_cgal_self_intersections(&d, 0, &nd, &ld, &err) == CG_OK);
    CHECK_EQ(nd, n);
    if (nd == n) CHECK(memcmp(ld.idx, l.idx, sizeof(uint32_t) * 2 * n) == 0);
    free(ld.idx);
    cg_mesh_free(&d);
    free(l.idx);
    cg_mesh_free(&m);
}

/* Two triangles crossing, one shared vertex that pierces, a touching pair. */
static void test_small(void) {
    static const float pos[] = {0, 0, 0, 2, 0, 0, 0, 2, 0,          /* t0 in z=0 */
                                0.5f, 0.5f, -1, 0.5f, 0.5f, 1, 1.5f, 1.5f, 1, /* t1 crosses t0 */
                                10, 0, 0, 12, 0, 0, 10, 2, 0};      /* t2 far away */
    static const uint32_t tri[] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 9, 0, 3, 9, 0, &err) == CG_OK);
    memcpy(m.pos, pos, sizeof pos);
    memcpy(m.corners, tri, sizeof tri);
    cg_index_list l = {0, NULL};
    uint64_t n = 0;
    CHECK(cg_cgal_self_intersections(&m, 0, &n, &l, &err) == CG_OK);
    CHECK_EQ(n, 1);
    if (n == 1) { CHECK_EQ(l.idx[0], 0); CHECK_EQ(l.idx[1], 1); }
    free(l.idx);
    CHECK(cg_cgal_self_intersections(NULL, 0, &n, NULL, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "cgal") != NULL);
    cg_mesh_free(&m);
}

static void check_solid(const cg_mesh *m, double volume_before, const char *what) {
    cg_report r;
    cg_error err = {0};
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, &r, &err) != CG_OK) { t_fail++; return; }
    fprintf(stderr, "   %s: closed %d manifold %d oriented %d, volume %.6g (before %.6g), %u triangles\n", what,
            r.closed, r.manifold, r.oriented, r.volume, volume_before, r.triangles);
    CHECK(r.closed);
    CHECK(r.manifold);
    CHECK(r.oriented);
    CHECK(fabs(r.volume - volume_before) <= 0.01 * fabs(volume_before));
    cg_report_free(&r);
}

static double volume_of(const cg_mesh *m) {
    cg_report r;
    cg_error err = {0};
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, &r, &err) != CG_OK) return NAN;
    double v = r.volume;
    cg_report_free(&r);
    return v;
}

static void test_resolve_camel(void) {
    cg_mesh m;
    if (!load("scans/cgal_camel.off", &m)) return;
    double v0 = volume_of(&m);
    cg_error err = {0};
    uint64_t after = 99;
    double t0 = now();
    cg_result rc = cg_cgal_resolve_self_intersections(&m, &after, &err);
    fprintf(stderr, "   camel resolve: %s, %llu pairs left, %.2f s\n", rc == CG_OK ? "ok" : err.msg,
            (unsigned long long)after, now() - t0);
    CHECK(rc == CG_OK);
    CHECK_EQ(after, 0);
    CHECK_EQ(count_si(&m), 0);
    check_solid(&m, v0, "camel after resolve");
    cg_mesh_free(&m);

    /* the rabbit's 16-gon caps intersect and CGAL's removal would lose
     * more than 10% of the area: no try is kept, the mesh stays as it was */
    if (load("formats/obj/rabbit.obj", &m)) {
        uint32_t nf0 = m.nf;
        int64_t n0 = count_si(&m);
        CHECK(cg_cgal_resolve_self_intersections(&m, &after, &err) == CG_OK);
        CHECK_EQ(m.nf, nf0);
        CHECK_EQ(after, n0);
        cg_mesh_free(&m);
    }

    /* a clean mesh is left untouched */
    if (!load("scans/cgal_elephant.off", &m)) return;
    uint32_t nf = m.nf;
    CHECK(cg_cgal_resolve_self_intersections(&m, &after, &err) == CG_OK);
    CHECK_EQ(after, 0);
    CHECK_EQ(m.nf, nf);
    cg_mesh_free(&m);
}

static void test_fill_shark(void) {
    cg_mesh m;
    if (!load("broken/cgal_mech-holes-shark.off", &m)) return;
    cg_error err = {0};
    cg_fill_stats st;
    double t0 = now();
    cg_result rc = cg_cgal_fill_holes(&m, 0, &st, &err);
    fprintf(stderr, "   shark fill: %s, holes %u filled %u skipped %u, +%u faces +%u vertices, %.2f s\n",
            rc == CG_OK ? "ok" : err.msg, st.holes, st.filled, st.skipped, st.faces_added,
            st.vertices_added, now() - t0);
    CHECK(rc == CG_OK);
    CHECK_EQ(st.holes, 4);
    CHECK_EQ(st.filled, 4);
    cg_report r;
    cg_report_options ro = {0};
    REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
    CHECK(r.closed);
    CHECK(r.manifold);
    CHECK(r.oriented);
    CHECK_EQ(r.boundary_edges, 0);
    CHECK(r.volume > 0);
    cg_report_free(&r);
    cg_mesh_free(&m);

    /* max_hole_edges leaves the big ones alone */
    if (!load("broken/cgal_mech-holes-shark.off", &m)) return;
    CHECK(cg_cgal_fill_holes(&m, 10, &st, &err) == CG_OK);
    CHECK_EQ(st.holes, 4);
    CHECK_EQ(st.filled + st.skipped, 4);
    CHECK(st.skipped >= 1);
    cg_mesh_free(&m);
}

/* Attributes survive where the surface is untouched (spot: uvs, seams). */
static void test_attributes(void) {
    cg_mesh m;
    if (!load("scans/spot_triangulated.obj", &m)) return;
    REQUIRE(m.uv != NULL);
    cg_mesh c;
    cg_error err = {0};
    REQUIRE(cg_mesh_copy(&c, &m, &err) == CG_OK);
    /* open one hole: drop face 0, fill it back */
    memmove(c.corners, c.corners + 3, sizeof(uint32_t) * 3 * (c.nf - 1));
    c.nf--;
    c.ncorners -= 3;
    cg_fill_stats st;
    CHECK(cg_cgal_fill_holes(&c, 0, &st, &err) == CG_OK);
    CHECK_EQ(st.filled, 1);
    CHECK(c.uv != NULL);
    CHECK_EQ(c.nf, m.nf);
    /* every original face except the refilled one is there with its uvs */
    uint32_t same = 0;
    for (uint32_t f = 0; f + 1 < c.nf && f + 1 < m.nf; f++) {
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            const uint32_t a = c.corners[3 * f + k], b = m.corners[3 * (f + 1) + k];
            ok &= memcmp(c.pos + 3 * a, m.pos + 3 * b, 12) == 0 && memcmp(c.uv + 2 * a, m.uv + 2 * b, 8) == 0;
        }
        same += ok;
    }
    CHECK_EQ(same, m.nf - 1);
    cg_mesh_free(&c);
    cg_mesh_free(&m);
}

static void test_pipeline(void) {
    static const char *files[] = {"broken/admesh_block_fill-holes-bad.stl", "broken/cgal_mech-holes-shark.off",
                                  "broken/cgal_blobby-shuffled.off", "broken/trimesh_multibody.stl"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        cg_mesh m;
        if (!load(files[i], &m)) continue;
        cg_error err = {0};
        double t0 = now();
        cg_result rc = cg_cgal_repair_pipeline(&m, &err);
        cg_report r;
        cg_report_options ro = {0};
        CHECK(rc == CG_OK);
        if (rc != CG_OK || cg_report_compute(&m, &ro, &r, &err) != CG_OK) { cg_mesh_free(&m); continue; }
        fprintf(stderr, "   pipeline %-40s closed %d manifold %d oriented %d volume %.4g, %.3f s\n", files[i],
                r.closed, r.manifold, r.oriented, r.volume, now() - t0);
        CHECK(r.closed && r.manifold && r.oriented && r.volume > 0);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
}

/* Timing on the 96k-triangle horse (reported, not asserted). */
static void test_horse_timing(void) {
    cg_mesh m;
    if (!load("scans/horse.ply", &m)) return;
    cg_error err = {0};
    double t0 = now();
    int64_t n = count_si(&m);
    double t1 = now();
    uint64_t after = 0;
    cg_result rr = cg_cgal_resolve_self_intersections(&m, &after, &err);
    double t2 = now();
    cg_fill_stats st;
    cg_result rf = cg_cgal_fill_holes(&m, 0, &st, &err);
    double t3 = now();
    fprintf(stderr, "   horse %u faces: self_intersections %lld pairs %.3f s; resolve %s (%llu left) %.3f s; "
            "fill %s (%u holes) %.3f s\n", m.nf, (long long)n, t1 - t0, rr == CG_OK ? "ok" : err.msg,
            (unsigned long long)after, t2 - t1, rf == CG_OK ? "ok" : err.msg, st.holes, t3 - t2);
    CHECK(n >= 0); /* -1: the detection failed */
    CHECK(rr == CG_OK);
    CHECK_EQ(after, 0);
    CHECK(rf == CG_OK);
    cg_mesh_free(&m);
}

/* The two overlapping corpus balls in one mesh, and their volumes; 0 when
 * the corpus is absent.  apart > 0 moves b's centre onto a's x axis at
 * apart times the sum of the radii (0.98: a shallow overlap). */
static int load_balls(cg_mesh *m, double *va, double *vb, double apart) {
    cg_mesh a, b;
    if (!load("csg/ballA.off", &a)) return 0;
    if (!load("csg/ballB.off", &b)) {
        cg_mesh_free(&a);
        return 0;
    }
    cg_error err = {0};
    if (apart > 0) {
        float la[3], ha[3], lb[3], hb[3];
        cg_mesh_bbox(&a, la, ha);
        cg_mesh_bbox(&b, lb, hb);
        double ra = 0.5 * (ha[0] - la[0]), rb = 0.5 * (hb[0] - lb[0]), shift[3];
        for (int k = 0; k < 3; k++) shift[k] = 0.5 * ((double)la[k] + ha[k]) - 0.5 * ((double)lb[k] + hb[k]);
        shift[0] += apart * (ra + rb);
        for (uint32_t v = 0; v < b.nv; v++)
            for (int k = 0; k < 3; k++) b.pos[3 * (size_t)v + k] = (float)(b.pos[3 * (size_t)v + k] + shift[k]);
    }
    cg_mesh_init(m);
    int ok = cg_mesh_is_triangles(&a) && cg_mesh_is_triangles(&b) &&
             cg_mesh_alloc(m, a.nv + b.nv, 0, a.nf + b.nf, 3 * (a.nf + b.nf), 0, &err) == CG_OK;
    CHECK(ok);
    if (!ok) {
        cg_mesh_free(&a);
        cg_mesh_free(&b);
        return 0;
    }
    memcpy(m->pos, a.pos, 3 * (size_t)a.nv * sizeof(float));
    memcpy(m->pos + 3 * (size_t)a.nv, b.pos, 3 * (size_t)b.nv * sizeof(float));
    memcpy(m->corners, a.corners, 3 * (size_t)a.nf * sizeof(uint32_t));
    for (uint32_t i = 0; i < 3 * b.nf; i++) m->corners[3 * (size_t)a.nf + i] = a.nv + b.corners[i];
    *va = fabs(volume_of(&a));
    *vb = fabs(volume_of(&b));
    cg_mesh_free(&a);
    cg_mesh_free(&b);
    return 1;
}

/* The union of the two balls (apart as in load_balls) by the other exact
 * method: by_winding 0 = CGAL's corefinement (cg_cgal_union_components),
 * 1 = the union by winding numbers.  Its volume and area (measured on the
 * result) are the oracle for the first method's: two independent exact
 * algorithms must agree up to the rounding of the output to floats.
 * Returns 0 when the union fails (a failure recorded). */
static int ball_union_by(int by_winding, double apart, double *vol, double *area) {
    cg_mesh m;
    double va, vb;
    if (!load_balls(&m, &va, &vb, apart)) return 0;
    cg_error err = {0};
    uint32_t n = 0;
    cg_result rc = by_winding ? cg_cgal_winding_union(&m, &n, &err) : cg_cgal_union_components(&m, &n, &err);
    CHECK(rc == CG_OK);
    *vol = cg_mesh_signed_volume(&m);
    *area = cg_mesh_area(&m);
    cg_mesh_free(&m);
    return rc == CG_OK;
}

/* What a correct union of the balls is: one closed shell without
 * self-intersections, its volume between the larger ball's and the sum,
 * and equal (to 1e-6) to the union's volume and area by the other exact
 * method (by_winding: which one that is). */
static void check_ball_union(const cg_mesh *m, double va, double vb, int other_by_winding) {
    cg_error err = {0};
    CHECK_EQ(count_si(m), 0);
    cg_report r;
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, &r, &err) == CG_OK) {
        CHECK(r.closed && r.manifold && r.oriented);
        CHECK_EQ(r.components, 1);
        CHECK(r.volume > (va > vb ? va : vb) && r.volume < va + vb);
        cg_report_free(&r);
    }
    double v = cg_mesh_signed_volume(m), a = cg_mesh_area(m), vo = 0, ao = 0;
    if (ball_union_by(other_by_winding, 0, &vo, &ao)) {
        fprintf(stderr, "   ball union: volume %.9g (other method %.9g), area %.9g (%.9g)\n", v, vo, a, ao);
        CHECK_NEAR(v, vo, 1e-6 * vo);
        CHECK_NEAR(a, ao, 1e-6 * ao);
        /* the overlap is a real share of the balls, not a sliver */
        CHECK(v < 0.95 * (va + vb));
    }
}

static void test_union(void) {
    cg_mesh m;
    double va, vb;
    if (!load_balls(&m, &va, &vb, 0)) return;
    cg_error err = {0};
    int64_t before = count_si(&m);
    fprintf(stderr, "   balls: %lld intersecting pairs, volumes %.6g %.6g\n", (long long)before, va, vb);
    uint32_t merged = 0;
    CHECK(cg_cgal_union_components(&m, &merged, &err) == CG_OK);
    if (before > 0) {
        CHECK_EQ(merged, 1);
        check_ball_union(&m, va, vb, 1);
    }
    CHECK(cg_cgal_union_components(NULL, &merged, &err) == CG_ERR_INVALID);
    cg_mesh_free(&m);
}

/* Fraction of a's vertices within tol of b's surface. */
static double frac_within(const cg_mesh *a, const cg_mesh *b, double tol) {
    double f;
    cg_error e2 = {0};
    return cg_distance_fraction_within(a, b, tol, &f, &e2) == CG_OK ? f : 0;
}

static double diag_of(const cg_mesh *m) {
    float lo[3], hi[3];
    cg_mesh_bbox(m, lo, hi);
    double d = 0;
    for (int k = 0; k < 3; k++) d += ((double)hi[k] - lo[k]) * ((double)hi[k] - lo[k]);
    return sqrt(d);
}

/* The mesh cg_repair makes of a corpus asset before its self-intersection
 * step (everything else on, no hooks). */
static int load_cleaned(const char *rel, cg_mesh *m) {
    if (!load(rel, m)) return 0;
    cg_repair_options ro;
    memset(&ro, 0, sizeof ro);
    ro.no_selfint = 1;
    ro.no_report = 1;
    cg_error err = {0};
    if (cg_repair(m, &ro, NULL, &err) != CG_OK) {
        fprintf(stderr, "   %s: cg_repair: %s\n", rel, err.msg);
        t_fail++;
        cg_mesh_free(m);
        return 0;
    }
    return 1;
}

/* Boxes, as a closed outward triangle mesh each: lo[b], hi[b] for b < n. */
static void make_boxes(cg_mesh *m, const double (*lo)[3], const double (*hi)[3], int n) {
    static const int quad[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    cg_error err = {0};
    cg_mesh_init(m);
    REQUIRE(cg_mesh_alloc(m, 8 * (uint32_t)n, 0, 12 * (uint32_t)n, 36 * (uint32_t)n, 0, &err) == CG_OK);
    for (int b = 0; b < n; b++) {
        for (int v = 0; v < 8; v++) {
            float *p = m->pos + 3 * (size_t)(8 * b + v);
            p[0] = (float)(v & 4 ? hi[b][0] : lo[b][0]);
            p[1] = (float)(v & 2 ? hi[b][1] : lo[b][1]);
            p[2] = (float)(v & 1 ? hi[b][2] : lo[b][2]);
        }
        for (int q = 0; q < 6; q++) {
            uint32_t *c = m->corners + 36 * (size_t)b + 6 * q, o = 8 * (uint32_t)b;
            c[0] = o + quad[q][0]; c[1] = o + quad[q][1]; c[2] = o + quad[q][2];
            c[3] = o + quad[q][0]; c[4] = o + quad[q][2]; c[5] = o + quad[q][3];
        }
    }
}

/* A union by winding numbers that must be exact: closed, manifold,
 * outward, free of pairs, with the given volume and area. */
static void check_exact_union(cg_mesh *m, double volume, double area, const char *what) {
    cg_error err = {0};
    uint32_t united = 0;
    CHECK(cg_cgal_winding_union(m, &united, &err) == CG_OK);
    CHECK_EQ(united, 1);
    CHECK_EQ(count_si(m), 0);
    cg_report r;
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, &r, &err) != CG_OK) { t_fail++; return; }
    CHECK(r.closed && r.manifold && r.oriented);
    CHECK_EQ(r.components, 1);
    if (fabs(r.volume - volume) > 1e-5 || fabs(r.area - area) > 1e-5) {
        fprintf(stderr, "   %s: volume %.6f (want %.6f), area %.6f (want %.6f)\n", what, r.volume, volume, r.area, area);
        t_fail++;
    }
    cg_report_free(&r);
}

/* The union by winding numbers (an exact arrangement), with exact volumes
 * and areas: two boxes that overlap, two that share part of a face (the
 * shared part goes), two of the same height (their tops overlap in one
 * plane), a box pierced by two bars that cross each other inside it; the two overlapping balls; then the Spider (legs through the
 * body, 18 shells) and regr01 (coplanar overlaps and triple points, which
 * CGAL 5.5's autorefinement refuses), whose unions come back closed. */
static void test_winding_union(void) {
    cg_mesh m;
    static const double lo1[2][3] = {{0, 0, 0}, {0.5, 0.5, 0.5}}, hi1[2][3] = {{1, 1, 1}, {1.5, 1.5, 1.5}};
    make_boxes(&m, lo1, hi1, 2);
    check_exact_union(&m, 2 - 0.125, 2 * 6 - 6 * 0.25, "overlapping boxes");
    cg_mesh_free(&m);
    static const double lo2[2][3] = {{0, 0, 0}, {1, 0.25, 0}}, hi2[2][3] = {{1, 1, 1}, {2, 1.25, 1}};
    make_boxes(&m, lo2, hi2, 2);
    check_exact_union(&m, 2, 12 - 2 * 0.75, "boxes sharing part of a face");
    cg_mesh_free(&m);
    /* the same height: the top and bottom faces overlap in their plane,
     * facing the same way (covered once in the union) */
    static const double lo4[2][3] = {{0, 0, 0}, {0.5, 0.5, 0}}, hi4[2][3] = {{1, 1, 1}, {1.5, 1.5, 1}};
    make_boxes(&m, lo4, hi4, 2);
    check_exact_union(&m, 2 - 0.25, 2 * 1.75 + 6, "flush boxes");
    cg_mesh_free(&m);
    static const double lo3[3][3] = {{0, 0, 0}, {-0.5, 0.25, 0.25}, {0.25, -0.5, 0.25}},
                        hi3[3][3] = {{1, 1, 1}, {1.5, 0.75, 0.75}, {0.75, 1.5, 0.75}};
    make_boxes(&m, lo3, hi3, 3);
    /* box 2 and 3 stick out by 0.5 on both sides, cross-section 0.5 x 0.5;
     * they cross each other inside box 1 only */
    check_exact_union(&m, 1 + 4 * 0.5 * 0.25, 6 + 4 * (0.5 * 4 * 0.5 + 0.25) - 4 * 0.25, "three boxes");
    cg_mesh_free(&m);

    cg_error err = {0};
    uint32_t united = 7;
    double va, vb;
    if (load_balls(&m, &va, &vb, 0)) {
        CHECK(cg_cgal_winding_union(&m, &united, &err) == CG_OK);
        CHECK_EQ(united, 1);
        check_ball_union(&m, va, vb, 0);
        cg_mesh_free(&m);
    }
    const char *assets[] = {"broken/assimp_Spider_binary.stl", "broken/assimp_regr01.obj"};
    for (int a = 0; a < 2; a++) {
        cg_mesh orig;
        if (!load(assets[a], &orig)) continue;
        if (load_cleaned(assets[a], &m)) {
            double t0 = now();
            int64_t before = count_si(&m);
            CHECK(before > 100);
            CHECK(cg_cgal_winding_union(&m, &united, &err) == CG_OK);
            CHECK_EQ(united, 1);
            int64_t after = count_si(&m);
            cg_report r;
            cg_report_options ro = {0};
            if (cg_report_compute(&m, &ro, &r, &err) == CG_OK) {
                /* no open edge (edges where shells touch carry four faces:
                 * the caller's cleanup splits them) */
                CHECK_EQ(r.boundary_edges, 0);
                CHECK_EQ(r.orientation_conflicts, 0);
                CHECK(r.volume > 0);
                cg_report_free(&r);
            }
            double d = diag_of(&orig);
            /* every result vertex on the input's surface (the rounding of
             * the intersection points aside); every input vertex near the
             * result or inside it */
            double on = frac_within(&m, &orig, 1e-3 * d), kept = 0;
            CHECK(on > 0.99);
            CHECK(cg_distance_fraction_kept(&orig, &m, 0.01 * d, &kept, &err) == CG_OK && kept >= 0.99);
            /* what rounding to floats leaves is for the caller's cleanup */
            CHECK(after < before / 20);
            fprintf(stderr, "   %s: %lld pairs, united in %.2f s, %lld left after rounding; %.4f of its vertices "
                    "on the input, %.4f of the input's near or inside it\n",
                    assets[a], (long long)before, now() - t0, (long long)after, on, kept);
            cg_mesh_free(&m);
        }
        cg_mesh_free(&orig);
    }
    CHECK(cg_cgal_winding_union(NULL, &united, &err) == CG_ERR_INVALID);
}

static cg_result h_count(const cg_mesh *m, uint64_t *pairs, cg_error *err) {
    return cg_cgal_self_intersections(m, 0, pairs, NULL, err);
}
static cg_result h_pairs(const cg_mesh *m, cg_index_list *pairs, cg_error *err) {
    uint64_t n = 0;
    return cg_cgal_self_intersections(m, 0, &n, pairs, err);
}

/* The whole pipeline with the bridge's hooks (as cg-repair fills them) on
 * two balls that overlap by a shallow cap (2% of a radius): the result is
 * one valid solid, free of intersections, that keeps both balls' shape. */
static void test_repair_shallow_overlap(void) {
    cg_mesh m;
    double va, vb;
    if (!load_balls(&m, &va, &vb, 0.98)) return;
    cg_error err = {0};
    cg_mesh orig;
    cg_mesh_init(&orig);
    REQUIRE(cg_mesh_copy(&orig, &m, &err) == CG_OK);
    int64_t before = count_si(&m);
    CHECK(before > 0);
    double uv = 0, ua = 0;
    if (!ball_union_by(0, 0.98, &uv, &ua)) uv = 0;
    fprintf(stderr, "   shallow overlap: balls %.9g + %.9g, exact union %.9g\n", va, vb, uv);
    /* all hooks, as cg-repair has them; then without the union, so the
     * union by winding numbers (or a cut) has to do it */
    for (int run = 0; run < 2; run++) {
        cg_selfint_hooks h = {h_count, cg_cgal_resolve_self_intersections, h_pairs,
                              run == 0 ? cg_cgal_union_components : NULL, cg_cgal_winding_union};
        cg_repair_options ro;
        memset(&ro, 0, sizeof ro);
        ro.selfint = &h;
        cg_repair_log lg;
        cg_mesh_free(&m);
        REQUIRE(cg_mesh_copy(&m, &orig, &err) == CG_OK);
        double t0 = now();
        CHECK(cg_repair(&m, &ro, &lg, &err) == CG_OK);
        fprintf(stderr, "   shallow overlap%s: %lld pairs; %s; %.2f s\n", run ? " (no union hook)" : "",
                (long long)before, lg.step[CG_STEP_SELFINT].detail, now() - t0);
        CHECK_EQ(lg.selfint_after, 0);
        CHECK_EQ(count_si(&m), 0);
        CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented);
        CHECK(lg.after.volume > va && lg.after.volume > vb);
        CHECK(lg.after.area > 0.9 * lg.before.area);
        /* the exact union's volume (CGAL's corefinement of the same input),
         * measured on the result, not taken from the repair's report; the
         * repair's cleanup may move a few rounded points */
        if (uv > 0) CHECK_NEAR(cg_mesh_signed_volume(&m), uv, 1e-4 * uv);
        double d = diag_of(&orig);
        CHECK(frac_within(&orig, &m, 0.01 * d) >= 0.99);
        cg_repair_log_free(&lg);
    }
    cg_mesh_free(&orig);
    cg_mesh_free(&m);
}

/* A corpus asset through the whole pipeline with every hook, as
 * cg-repair has them; orig (may be NULL) gets a copy of the input.
 * Returns 0 (skipped) when the asset is absent. */
static int repair_asset(const char *rel, cg_mesh *m, cg_mesh *orig, cg_repair_log *lg) {
    if (!load(rel, m)) return 0;
    cg_error err = {0};
    if (orig) {
        cg_mesh_init(orig);
        if (cg_mesh_copy(orig, m, &err) != CG_OK) {
            t_fail++;
            cg_mesh_free(m);
            return 0;
        }
    }
    cg_selfint_hooks h = {h_count, cg_cgal_resolve_self_intersections, h_pairs, cg_cgal_union_components,
                          cg_cgal_winding_union};
    cg_repair_options ro;
    memset(&ro, 0, sizeof ro);
    ro.selfint = &h;
    CHECK(cg_repair(m, &ro, lg, &err) == CG_OK);
    fprintf(stderr, "   %s: %s\n", rel, lg->step[CG_STEP_SELFINT].detail);
    return 1;
}

/* draco's mat_test: two mugs, the liquid inside one, a stream poured
 * into it and bubbles on top, 16 interpenetrating shells.  Some shells
 * overlap two solids already united, so the unions are chained (in exact
 * arithmetic) until no solid overlaps another: one valid solid.  What it
 * drops lies inside it (the mug's inner wall under the liquid). */
static void test_repair_chained_union(void) {
    cg_mesh m, orig;
    cg_repair_log lg;
    cg_error err = {0};
    if (!repair_asset("more/broken/draco_mat_test.obj", &m, &orig, &lg)) return;
    CHECK(lg.selfint_before > 1000);
    CHECK_EQ(lg.selfint_after, 0);
    CHECK_EQ(count_si(&m), 0);
    CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented && lg.after.volume > 0);
    CHECK_EQ(lg.after.components, 1);
    double d = diag_of(&orig), kept = 0;
    CHECK(cg_distance_fraction_kept(&orig, &m, 0.01 * d, &kept, &err) == CG_OK);
    CHECK(kept >= 0.99);
    CHECK(frac_within(&m, &orig, 0.001 * d) >= 0.99); /* invents nothing */
    cg_repair_log_free(&lg);
    cg_mesh_free(&orig);
    cg_mesh_free(&m);
}

/* Assemblies whose shells cross themselves and each other (regr01:
 * coplanar overlaps and triple points, 3094 pairs; the SHREC truck: 59
 * parts, 3828 pairs after its holes are filled): the union by winding
 * numbers, its rounding cleaned up, makes one valid solid.  regr01 keeps
 * its shape outright; of the truck, what the union drops lies inside it. */
static void test_repair_winding_union(void) {
    const char *assets[] = {"broken/assimp_regr01.obj", "broken/igl_truck.obj"};
    for (int a = 0; a < 2; a++) {
        cg_mesh m, orig;
        cg_repair_log lg;
        cg_error err = {0};
        if (!repair_asset(assets[a], &m, &orig, &lg)) continue;
        CHECK(lg.selfint_before > 1000);
        CHECK_EQ(lg.selfint_after, 0);
        CHECK_EQ(count_si(&m), 0);
        CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented && lg.after.volume > 0);
        double d = diag_of(&orig), kept = 0;
        CHECK(cg_distance_fraction_kept(&orig, &m, 0.01 * d, &kept, &err) == CG_OK);
        CHECK(kept >= 0.99);
        if (a == 0) CHECK(frac_within(&orig, &m, 0.01 * d) >= 0.99);
        cg_repair_log_free(&lg);
        cg_mesh_free(&orig);
        cg_mesh_free(&m);
    }
}

/* Cut and refill on the beetle (hundreds of pairs within its shells):
 * after the first round only the faces near the patches are tested
 * again; the result must agree with a full count, and keep the shape. */
static void test_repair_cut_rounds(void) {
    cg_mesh m, orig;
    cg_repair_log lg;
    if (!repair_asset("broken/beetle.obj", &m, &orig, &lg)) return;
    CHECK(lg.selfint_before > 50); /* the run kept: the one with fewer holes filled */
    CHECK_EQ(lg.selfint_after, 0);
    CHECK_EQ(count_si(&m), 0);
    CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented && lg.after.volume > 0);
    CHECK(frac_within(&orig, &m, 0.01 * diag_of(&orig)) >= 0.99);
    cg_repair_log_free(&lg);
    cg_mesh_free(&orig);
    cg_mesh_free(&m);
}

/* A flat strip (CGAL's degtri_sliding): filling its one hole would close
 * it onto itself, two coincident sheets that intersect everywhere and
 * enclose nothing.  It stays an open strip without intersections. */
static void test_repair_flat_strip(void) {
    cg_mesh m;
    cg_repair_log lg;
    if (!repair_asset("broken/cgal_degtri_sliding.off", &m, NULL, &lg)) return;
    CHECK_EQ(count_si(&m), 0);
    CHECK(!lg.after.closed && lg.after.manifold && lg.after.oriented);
    CHECK(lg.after.area > 0.9 * lg.before.area && lg.after.area < 1.1 * lg.before.area);
    cg_repair_log_free(&lg);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_small);
    RUN(test_repair_flat_strip);
    RUN(test_repair_cut_rounds);
    RUN(test_repair_chained_union);
    RUN(test_repair_winding_union);
    RUN(test_counts);
    RUN(test_pairs_list);
    RUN(test_resolve_camel);
    RUN(test_fill_shark);
    RUN(test_attributes);
    RUN(test_pipeline);
    RUN(test_union);
    RUN(test_winding_union);
    RUN(test_repair_shallow_overlap);
    RUN(test_horse_timing);
    return TEST_RESULT();
}
#endif
