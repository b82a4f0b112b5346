/* test_holefill.c - Liepa hole filling: closed manifold output, orientation,
 * Euler, volume, fairing bulge, corpus meshes, distance of the patch to the
 * faces it replaces. */
#include "cg_geom.h"
#include "cg_he.h"
#include "cg_holefill.h"
#include "cg_io.h"
#include "cg_report.h"
#include "test.h"

#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Keep only the faces with keep[f] != 0 (vertices untouched). */
static void keep_faces(cg_mesh *m, const unsigned char *keep) {
    uint32_t nf = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        if (!keep[f]) continue;
        memmove(m->corners + 3 * nf, m->corners + 3 * f, 3 * sizeof(uint32_t));
        if (m->group) m->group[nf] = m->group[f];
        if (m->material) m->material[nf] = m->material[f];
        nf++;
    }
    m->nf = nf;
    m->ncorners = 3 * nf;
}

/* UV sphere of radius 1: nseg around, nring latitude bands. */
static void uv_sphere(cg_mesh *m, uint32_t nseg, uint32_t nring) {
    cg_error err;
    uint32_t nv = 2 + nseg * (nring - 1), nf = 2 * nseg * (nring - 1);
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, nv, CG_ATTR_UV, nf, 3 * nf, 0, &err) != CG_OK) abort();
    float *p = m->pos;
    p[0] = 0, p[1] = 0, p[2] = 1;
    p[3] = 0, p[4] = 0, p[5] = -1;
    for (uint32_t r = 1; r < nring; r++)
        for (uint32_t s = 0; s < nseg; s++) {
            double th = M_PI * r / nring, ph = 2 * M_PI * s / nseg;
            uint32_t v = 2 + (r - 1) * nseg + s;
            p[3 * v] = (float)(sin(th) * cos(ph));
            p[3 * v + 1] = (float)(sin(th) * sin(ph));
            p[3 * v + 2] = (float)cos(th);
        }
    for (uint32_t v = 0; v < nv; v++) m->uv[2 * v] = p[3 * v], m->uv[2 * v + 1] = p[3 * v + 1];
    uint32_t *c = m->corners, f = 0;
#define RV(r, s) (2 + ((r)-1) * nseg + ((s) % nseg))
    for (uint32_t s = 0; s < nseg; s++) {
        c[3 * f] = 0, c[3 * f + 1] = RV(1, s), c[3 * f + 2] = RV(1, s + 1), f++;
        c[3 * f] = 1, c[3 * f + 1] = RV(nring - 1, s + 1), c[3 * f + 2] = RV(nring - 1, s), f++;
    }
    for (uint32_t r = 1; r + 1 < nring; r++)
        for (uint32_t s = 0; s < nseg; s++) {
            c[3 * f] = RV(r, s), c[3 * f + 1] = RV(r + 1, s), c[3 * f + 2] = RV(r + 1, s + 1), f++;
            c[3 * f] = RV(r, s), c[3 * f + 1] = RV(r + 1, s + 1), c[3 * f + 2] = RV(r, s + 1), f++;
        }
#undef RV
}

/* Closed, manifold, oriented, outward; euler as expected (if >= -1000). */
static void check_closed(const cg_mesh *m, int64_t euler, const char *what) {
    cg_report r;
    cg_error err;
    memset(&r, 0, sizeof r);
    REQUIRE(cg_report_compute(m, NULL, &r, &err) == CG_OK);
    fprintf(stderr, "   %s: %u tris, boundary %llu, nm edges %llu, nm verts %llu, conflicts %llu, "
                    "euler %lld, volume %.6g, dup faces %u\n",
            what, r.triangles, (unsigned long long)r.boundary_edges,
            (unsigned long long)r.nonmanifold_edges, (unsigned long long)r.nonmanifold_vertices,
            (unsigned long long)r.orientation_conflicts, (long long)r.euler, r.volume, r.duplicate_faces);
    CHECK_EQ(r.boundary_edges, 0);
    CHECK_EQ(r.nonmanifold_edges, 0);
    CHECK_EQ(r.nonmanifold_vertices, 0);
    CHECK_EQ(r.orientation_conflicts, 0);
    CHECK_EQ(r.duplicate_faces, 0);
    CHECK(r.closed);
    CHECK(r.volume > 0);
    if (euler > -1000) CHECK_EQ(r.euler, euler);
    cg_report_free(&r);
}

static void test_cube(void) {
    static const float P[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
    static const uint32_t T[] = {0, 2, 1, 0, 3, 2, /* bottom (removed) */
                                 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5,
                                 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    cg_mesh m;
    cg_error err;
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 8, 0, 10, 30, 0, &err) == CG_OK);
    memcpy(m.pos, P, sizeof P);
    memcpy(m.corners, T + 6, 30 * sizeof(uint32_t));
    cg_fill_stats st;
    REQUIRE(cg_fill_holes(&m, NULL, &st, &err) == CG_OK);
    CHECK_EQ(st.holes, 1);
    CHECK_EQ(st.filled, 1);
    CHECK_EQ(st.skipped, 0);
    CHECK(st.faces_added >= 2);
    CHECK_EQ(m.nf, 10 + st.faces_added);
    check_closed(&m, 2, "cube");
    /* the patch of a planar square lies in its plane: the unit cube exactly
     * (volume 1, area 6, up to float rounding), not merely close */
    CHECK_NEAR(cg_mesh_signed_volume(&m), 1.0, 1e-6);
    CHECK_NEAR(cg_mesh_area(&m), 6.0, 1e-6);
    /* The old faces are untouched and first. */
    CHECK(memcmp(m.corners, T + 6, 30 * sizeof(uint32_t)) == 0);
    /* Filling again finds nothing. */
    REQUIRE(cg_fill_holes(&m, NULL, &st, &err) == CG_OK);
    CHECK_EQ(st.holes, 0);
    cg_mesh_free(&m);

    /* max_hole_edges leaves it alone. */
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 8, 0, 10, 30, 0, &err) == CG_OK);
    memcpy(m.pos, P, sizeof P);
    memcpy(m.corners, T + 6, 30 * sizeof(uint32_t));
    cg_fill_options o = {3, 0, 0};
    REQUIRE(cg_fill_holes(&m, &o, &st, &err) == CG_OK);
    CHECK_EQ(st.holes, 1);
    CHECK_EQ(st.skipped, 1);
    CHECK_EQ(m.nf, 10);
    cg_mesh_free(&m);

    /* Polygons: a quad cube without its bottom gets a triangle patch. */
    static const uint32_t Q[] = {4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
    static const uint32_t QO[] = {0, 4, 8, 12, 16, 20};
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 8, 0, 5, 20, 1, &err) == CG_OK);
    memcpy(m.pos, P, sizeof P);
    memcpy(m.corners, Q, sizeof Q);
    memcpy(m.offsets, QO, sizeof QO);
    REQUIRE(cg_fill_holes(&m, NULL, &st, &err) == CG_OK);
    CHECK_EQ(st.filled, 1);
    CHECK_EQ(m.nf, 5 + st.faces_added);
    CHECK(m.offsets != NULL && m.offsets[m.nf] == m.ncorners);
    check_closed(&m, 2, "quad cube");
    CHECK_NEAR(cg_mesh_signed_volume(&m), 1.0, 1e-6);
    CHECK_NEAR(cg_mesh_area(&m), 6.0, 1e-6);
    cg_mesh_free(&m);

    /* Non-manifold input is refused and left alone. */
    static const uint32_t NM[] = {0, 1, 2, 0, 1, 3, 0, 1, 4};
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 8, 0, 3, 9, 0, &err) == CG_OK);
    memcpy(m.pos, P, sizeof P);
    memcpy(m.corners, NM, sizeof NM);
    CHECK(cg_fill_holes(&m, NULL, &st, &err) == CG_ERR_TOPOLOGY);
    CHECK_EQ(m.nf, 3);
    cg_mesh_free(&m);
}

/* Sphere with a cap cut off above z = zc: the faired patch must bulge and
 * bring the volume back near the sphere's; a flat fill must not. */
static void test_sphere_cap(void) {
    const double zc = 0.7;
    cg_mesh full, m;
    cg_error err;
    cg_fill_stats st;
    uv_sphere(&full, 64, 32);
    double vfull = cg_mesh_signed_volume(&full);
    double zmax[2] = {0, 0}, vol[2] = {0, 0};
    for (int mode = 0; mode < 2; mode++) {
        cg_mesh_init(&m);
        REQUIRE(cg_mesh_copy(&m, &full, &err) == CG_OK);
        unsigned char *keep = malloc(m.nf);
        for (uint32_t f = 0; f < m.nf; f++) {
            const uint32_t *c = cg_mesh_face(&m, f);
            double z = (m.pos[3 * c[0] + 2] + m.pos[3 * c[1] + 2] + m.pos[3 * c[2] + 2]) / 3;
            keep[f] = z < zc;
        }
        keep_faces(&m, keep);
        free(keep);
        uint32_t nv0 = m.nv;
        cg_fill_options o = {0, mode == 0, mode == 0};
        double t0 = now();
        REQUIRE(cg_fill_holes(&m, &o, &st, &err) == CG_OK);
        fprintf(stderr, "   sphere cap (%s): %u faces, %u vertices added, %.1f ms\n",
                mode ? "refine+fair" : "flat", st.faces_added, st.vertices_added, 1e3 * (now() - t0));
        CHECK_EQ(st.filled, 1);
        check_closed(&m, 2, mode ? "sphere refined" : "sphere flat");
        vol[mode] = cg_mesh_signed_volume(&m);
        zmax[mode] = -1;
        for (uint32_t v = nv0; v < m.nv; v++)
            if (m.pos[3 * v + 2] > zmax[mode]) zmax[mode] = m.pos[3 * v + 2];
        if (mode) {
            CHECK(st.vertices_added > 20);
            CHECK(m.uv != NULL);
            /* uvs interpolated: inside the rim's range */
            for (uint32_t v = nv0; v < m.nv; v++) CHECK(fabsf(m.uv[2 * v]) <= 1.0f);
        }
        cg_mesh_free(&m);
    }
    fprintf(stderr, "   sphere volume %.4f, flat fill %.4f, faired fill %.4f; patch top z %.3f\n", vfull,
            vol[0], vol[1], zmax[1]);
    CHECK_EQ(st.vertices_added > 0, 1);
    CHECK(fabs(vol[1] - vfull) < 0.35 * fabs(vol[0] - vfull)); /* fairing restores the cap */
    CHECK(zmax[1] > zc + 0.6 * (1 - zc));                      /* and bulges */
    cg_mesh_free(&full);
}

/* ---- distances for the punched-hole test -------------------------------- */

static double pt_tri_dist2(const double *p, const double *a, const double *b, const double *c) {
    /* Ericson, Real-Time Collision Detection 5.1.5 */
    double ab[3], ac[3], ap[3], q[3];
    for (int i = 0; i < 3; i++) ab[i] = b[i] - a[i], ac[i] = c[i] - a[i], ap[i] = p[i] - a[i];
#define D3(x, y) ((x)[0] * (y)[0] + (x)[1] * (y)[1] + (x)[2] * (y)[2])
    double d1 = D3(ab, ap), d2 = D3(ac, ap);
    if (d1 <= 0 && d2 <= 0) { memcpy(q, a, sizeof q); goto out; }
    double bp[3];
    for (int i = 0; i < 3; i++) bp[i] = p[i] - b[i];
    double d3 = D3(ab, bp), d4 = D3(ac, bp);
    if (d3 >= 0 && d4 <= d3) { memcpy(q, b, sizeof q); goto out; }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        for (int i = 0; i < 3; i++) q[i] = a[i] + v * ab[i];
        goto out;
    }
    double cp[3];
    for (int i = 0; i < 3; i++) cp[i] = p[i] - c[i];
    double d5 = D3(ab, cp), d6 = D3(ac, cp);
    if (d6 >= 0 && d5 <= d6) { memcpy(q, c, sizeof q); goto out; }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        for (int i = 0; i < 3; i++) q[i] = a[i] + w * ac[i];
        goto out;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int i = 0; i < 3; i++) q[i] = b[i] + w * (c[i] - b[i]);
        goto out;
    }
    {
        double den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
        for (int i = 0; i < 3; i++) q[i] = a[i] + ab[i] * v + ac[i] * w;
    }
out:
    for (int i = 0; i < 3; i++) q[i] -= p[i];
    return D3(q, q);
#undef D3
}

/* Punch a disk (faces with every vertex within radius of a surface point)
 * into a closed mesh, fill it, and return the largest distance of the new
 * vertices to the removed faces, relative to the radius.  -1 on failure. */
static double punch_and_fill(const char *path, uint32_t seed_vertex, double rel_radius, int no_fair,
                             uint32_t *added, double *ms) {
    cg_mesh m;
    cg_error err;
    cg_mesh_init(&m);
    if (cg_read_file(path, NULL, &m, &err) != CG_OK) {
        fprintf(stderr, "   %s: %s\n", path, err.msg);
        return -1;
    }
    cg_report r0;
    memset(&r0, 0, sizeof r0);
    if (cg_report_compute(&m, NULL, &r0, &err) != CG_OK) return -1;
    int64_t euler0 = r0.euler; /* a disk removed and refilled keeps the topology */
    cg_report_free(&r0);
    float lo[3], hi[3];
    cg_mesh_bbox(&m, lo, hi);
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (hi[2] - lo[2]) * (hi[2] - lo[2]));
    double R = rel_radius * diag, c[3];
    seed_vertex %= m.nv;
    for (int i = 0; i < 3; i++) c[i] = m.pos[3 * seed_vertex + i];
    unsigned char *keep = malloc(m.nf);
    double *rem = malloc(9 * sizeof(double) * m.nf);
    uint32_t nrem = 0;
    for (uint32_t f = 0; f < m.nf; f++) {
        const uint32_t *t = cg_mesh_face(&m, f);
        int in = 1;
        for (int k = 0; k < 3; k++) {
            double d2 = 0;
            for (int i = 0; i < 3; i++) d2 += (m.pos[3 * t[k] + i] - c[i]) * (m.pos[3 * t[k] + i] - c[i]);
            if (d2 > R * R) in = 0;
        }
        keep[f] = !in;
        if (in) {
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < 3; i++) rem[9 * nrem + 3 * k + i] = m.pos[3 * t[k] + i];
            nrem++;
        }
    }
    keep_faces(&m, keep);
    free(keep);
    uint32_t nv0 = m.nv;
    cg_fill_stats st;
    cg_fill_options o = {0, 0, no_fair};
    double t0 = now();
    cg_result rc = cg_fill_holes(&m, &o, &st, &err);
    *ms = 1e3 * (now() - t0);
    *added = st.vertices_added;
    double worst = -1;
    if (st.holes != 1) fprintf(stderr, "   %s: the punch made %u holes\n", path, st.holes);
    if (rc == CG_OK && st.filled == st.holes && st.holes == 1 && nrem) {
        check_closed(&m, euler0, path);
        worst = 0;
        for (uint32_t v = nv0; v < m.nv; v++) {
            double p[3] = {m.pos[3 * v], m.pos[3 * v + 1], m.pos[3 * v + 2]}, best = 1e300;
            for (uint32_t f = 0; f < nrem; f++) {
                double d = pt_tri_dist2(p, rem + 9 * f, rem + 9 * f + 3, rem + 9 * f + 6);
                if (d < best) best = d;
            }
            if (sqrt(best) > worst) worst = sqrt(best);
        }
        worst /= R;
    }
    free(rem);
    cg_mesh_free(&m);
    return worst;
}

static void test_punched(void) {
    static const struct {
        const char *file;
        uint32_t seed;
        double radius, tol;
    } cases[] = {
        {"scans/cgal_bunny00_closed.off", 1000, 0.06, 0.15},
        {"scans/cgal_bunny00_closed.off", 7000, 0.04, 0.25},
        {"scans/cgal_bunny00_closed.off", 20000, 0.12, 0.3},
        {"scans/cgal_elephant.off", 1500, 0.08, 0.25},
        {"scans/cgal_elephant.off", 2000, 0.04, 0.35},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const char *p = t_data(cases[i].file);
        if (!p) { NOTE_SKIP_DATA(cases[i].file); continue; }
        uint32_t added, added_flat;
        double ms, ms_flat;
        double d = punch_and_fill(p, cases[i].seed, cases[i].radius, 0, &added, &ms);
        double dflat = punch_and_fill(p, cases[i].seed, cases[i].radius, 1, &added_flat, &ms_flat);
        fprintf(stderr, "   %s seed %u r %.2f: patch %u vertices, max dist %.3f R (unfaired %.3f R), %.1f ms\n",
                cases[i].file, cases[i].seed, cases[i].radius, added, d, dflat, ms);
        CHECK(d >= 0 && dflat >= 0); /* -1: the file did not read or the fill failed */
        CHECK(d <= cases[i].tol);
        CHECK(d <= dflat + 0.01); /* fairing brings the patch closer, never further */
    }
}

/* ---- corpus meshes with real holes --------------------------------------- */

static void fill_corpus(const char *rel, uint32_t holes, int64_t euler) {
    NEED_DATA(p, rel);
    cg_mesh m;
    cg_error err;
    cg_fill_stats st;
    cg_mesh_init(&m);
    REQUIRE(cg_read_file(p, NULL, &m, &err) == CG_OK);
    double t0 = now();
    cg_result rc = cg_fill_holes(&m, NULL, &st, &err);
    double ms = 1e3 * (now() - t0);
    if (rc != CG_OK) fprintf(stderr, "   %s: %s\n", rel, err.msg);
    CHECK(rc == CG_OK);
    fprintf(stderr, "   %s: %u holes, %u filled, %u skipped, +%u faces +%u vertices, %.1f ms\n", rel, st.holes,
            st.filled, st.skipped, st.faces_added, st.vertices_added, ms);
    if (holes) CHECK_EQ(st.holes, holes);
    CHECK_EQ(st.filled, st.holes);
    if (rc == CG_OK) check_closed(&m, euler, rel);
    cg_mesh_free(&m);
}

static void test_corpus(void) {
    fill_corpus("scans/stanford_bunny_bun_zipper.ply", 5, 2);
    fill_corpus("broken/cgal_mech-holes-shark.off", 4, 2);
    /* pinched vertices on the holes: resolved by the fill */
    fill_corpus("broken/assimp_sphereWithHole.stl", 0, -1001);
    fill_corpus("broken/cgal_elephant-with-holes.off", 0, -1001);
    fill_corpus("broken/admesh_block_fill-holes-bad.stl", 1, 2);
}

/* Hole of 2000 edges (half a fine sphere): the long-loop path must stay fast. */
static void test_big_hole(void) {
    cg_mesh m;
    cg_error err;
    cg_fill_stats st;
    uv_sphere(&m, 2000, 40);
    double vfull = cg_mesh_signed_volume(&m);
    unsigned char *keep = malloc(m.nf);
    for (uint32_t f = 0; f < m.nf; f++) {
        const uint32_t *c = cg_mesh_face(&m, f);
        keep[f] = m.pos[3 * c[0] + 2] + m.pos[3 * c[1] + 2] + m.pos[3 * c[2] + 2] < -1e-3;
    }
    keep_faces(&m, keep);
    free(keep);
    double t0 = now();
    REQUIRE(cg_fill_holes(&m, NULL, &st, &err) == CG_OK);
    double ms = 1e3 * (now() - t0);
    fprintf(stderr, "   2000-edge hole: +%u faces +%u vertices, %.1f ms, volume %.4f of %.4f\n", st.faces_added,
            st.vertices_added, ms, cg_mesh_signed_volume(&m), vfull);
    CHECK_EQ(st.filled, 1);
    check_closed(&m, 2, "half sphere");
    CHECK(cg_mesh_signed_volume(&m) > 0.5 * vfull);
    cg_mesh_free(&m);
}

/* Refined and faired patches never take more than 3 times the area of the
 * plain triangulation of their loop (else the plain one is kept), and
 * ordinary holes are still refined. */
static void area_bound(const char *rel) {
    NEED_DATA(p, rel);
    cg_mesh a, b;
    cg_error err;
    cg_fill_stats sa, sb;
    cg_mesh_init(&a);
    cg_mesh_init(&b);
    REQUIRE(cg_read_file(p, NULL, &a, &err) == CG_OK);
    REQUIRE(cg_mesh_copy(&b, &a, &err) == CG_OK);
    double area0 = cg_mesh_area(&a);
    cg_fill_options plain = {.no_refine = 1, .no_fair = 1};
    REQUIRE(cg_fill_holes(&a, &plain, &sa, &err) == CG_OK);
    REQUIRE(cg_fill_holes(&b, NULL, &sb, &err) == CG_OK);
    double added_plain = cg_mesh_area(&a) - area0, added = cg_mesh_area(&b) - area0;
    fprintf(stderr, "   %s: patch area %.4g, plain %.4g\n", rel, added, added_plain);
    CHECK_EQ(sa.filled, sb.filled);
    CHECK(added <= 3.0 * added_plain + 1e-9 * area0);
    CHECK(sb.vertices_added > 0);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

static void test_area_bound(void) {
    area_bound("scans/stanford_bunny_bun_zipper.ply");
    area_bound("broken/cgal_mech-holes-shark.off");
    area_bound("broken/cgal_elephant-with-holes.off");
}

int main(void) {
    RUN(test_cube);
    RUN(test_sphere_cap);
    RUN(test_corpus);
    RUN(test_big_hole);
    RUN(test_punched);
    RUN(test_area_bound);
    return TEST_RESULT();
}
