/* test_sdf_mesh.c - cg_sdf_from_mesh and cg_winding: distances against
 * brute force, the band complete, signs against exact winding numbers on
 * closed, open, overlapping and corpus meshes, dense mode, threads, limits. */
#include "test.h"
#include "test_sphere.h"
#include "cg_bvh.h"
#include "cg_contour.h"
#include "cg_sdf_mesh.h"
#include "cg_winding.h"

/* Brute-force distance from world point p to the mesh's triangles. */
static double brute_distance(const cg_mesh *m, const double p[3]) {
    double best = INFINITY;
    for (uint32_t f = 0; f < m->nf; f++) {
        const uint32_t *c = cg_mesh_face(m, f);
        double a[3], b[3], d[3], q[3], bary[3];
        for (int k = 0; k < 3; k++) a[k] = m->pos[3 * c[0] + k], b[k] = m->pos[3 * c[1] + k], d[k] = m->pos[3 * c[2] + k];
        double d2 = cg_closest_point_triangle(p, a, b, d, q, bary);
        if (d2 < best) best = d2;
    }
    return sqrt(best);
}

static cg_result sdf(const cg_mesh *m, double voxel, int dense, unsigned threads, cg_volume *v, cg_sdf_mesh_info *info) {
    cg_sdf_mesh_options o = {0};
    o.voxel = voxel;
    o.dense = dense;
    o.threads = threads;
    cg_error err = {0};
    cg_volume_init(v, 1, 1, CG_VOL_UNKNOWN);
    cg_result r = cg_sdf_from_mesh(m, &o, v, info, &err);
    if (r) fprintf(stderr, "cg_sdf_from_mesh: %s\n", err.msg);
    return r;
}

static void voxel_world(const cg_volume *v, const cg_vol_leaf *l, unsigned o, double p[3]) {
    p[0] = (l->origin[0] + (int)(o >> 6)) * v->voxel;
    p[1] = (l->origin[1] + (int)((o >> 3) & 7)) * v->voxel;
    p[2] = (l->origin[2] + (int)(o & 7)) * v->voxel;
}

/* Closed sphere: every active value is the exact distance with the exact
 * winding number's sign; every voxel within the band is active. */
static void test_sphere_band(void) {
    cg_mesh m;
    make_sphere(&m, 24, 12, 1.0f);
    cg_volume v;
    cg_sdf_mesh_info info;
    double h = 0.07;
    REQUIRE(sdf(&m, h, 0, 2, &v, &info) == CG_OK);
    CHECK_EQ(info.boundary_edges, 0);
    CHECK_EQ(info.loops, 0);
    CHECK(info.regions >= 2);
    CHECK_EQ(info.ambiguous_voxels, 0);
    CHECK(v.grid_class == CG_VOL_LEVEL_SET);
    CHECK_NEAR(v.background, 3 * h, 1e-6);
    cg_winding w;
    cg_error err = {0};
    REQUIRE(cg_winding_build(&w, m.pos, m.nv, m.corners, m.nf, 0, &err) == CG_OK);
    uint64_t n = 0, bad_d = 0, bad_s = 0;
    for (uint32_t li = 0; li < v.nleaves; li += 3)
        for (unsigned o = 0; o < 512; o += 7) {
            const cg_vol_leaf *l = v.leaves[li];
            if (!cg_vol_leaf_is_active(l, o)) continue;
            double p[3];
            voxel_world(&v, l, o, p);
            double d = brute_distance(&m, p), g = l->v[o];
            if (fabs(fabs(g) - d) > 1e-5) bad_d++;
            if (d > 1e-4 && (g < 0) != (cg_winding_number_exact(&w, p) > 0.5)) bad_s++;
            n++;
        }
    CHECK(n > 500);
    CHECK_EQ(bad_d, 0);
    CHECK_EQ(bad_s, 0);
    /* completeness: a box of voxels, brute force */
    uint64_t miss = 0, extra = 0;
    for (int i = -18; i <= 18; i += 2)
        for (int j = -18; j <= 18; j++)
            for (int k = -18; k <= 18; k += 3) {
                double p[3] = {i * h, j * h, k * h};
                double d = brute_distance(&m, p);
                int act = cg_volume_is_active(&v, i, j, k);
                if (d < 3 * h - 1e-5 && !act) miss++;
                if (d > 3 * h + 1e-5 && act) extra++;
                /* outside the band: the sign is still right */
                if (!act && d > 1e-3) {
                    float g = cg_volume_get(&v, i, j, k);
                    if ((g < 0) != (cg_winding_number_exact(&w, p) > 0.5)) bad_s++;
                }
            }
    CHECK_EQ(miss, 0);
    CHECK_EQ(extra, 0);
    CHECK_EQ(bad_s, 0);
    /* deep inside and far outside */
    CHECK(cg_volume_get(&v, 0, 0, 0) < 0);
    CHECK(cg_volume_get(&v, 40, 0, 0) > 0);
    cg_winding_free(&w);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

/* The sphere with a hole: where the closest point is on the common part,
 * the sign is the closed sphere's; the boundary is one loop. */
static void test_open_sphere(void) {
    cg_mesh c, m;
    make_sphere(&c, 32, 16, 1.0f);
    make_sphere(&m, 32, 16, 1.0f);
    /* drop the faces near the north pole (y > 0.85): a hole */
    uint32_t nf = 0;
    for (uint32_t f = 0; f < m.nf; f++) {
        const uint32_t *t = m.corners + 3 * f;
        double y = (m.pos[3 * t[0] + 1] + m.pos[3 * t[1] + 1] + m.pos[3 * t[2] + 1]) / 3;
        if (y > 0.85) continue;
        memmove(m.corners + 3 * nf, t, 3 * sizeof *t);
        nf++;
    }
    m.nf = nf;
    m.ncorners = 3 * nf;
    cg_volume vc, vo;
    cg_sdf_mesh_info ic, io;
    double h = 0.05;
    REQUIRE(sdf(&c, h, 0, 2, &vc, &ic) == CG_OK);
    REQUIRE(sdf(&m, h, 0, 2, &vo, &io) == CG_OK);
    CHECK_EQ(io.loops, 1);
    CHECK_EQ(io.boundary_edges, 32);
    CHECK(io.ambiguous_voxels > 0);   /* near the rim */
    uint64_t same = 0, differ = 0;
    for (uint32_t li = 0; li < vo.nleaves; li++) {
        const cg_vol_leaf *l = vo.leaves[li];
        for (unsigned o = 0; o < 512; o++) {
            if (!cg_vol_leaf_is_active(l, o)) continue;
            int32_t i = l->origin[0] + (int)(o >> 6), j = l->origin[1] + (int)((o >> 3) & 7),
                    k = l->origin[2] + (int)(o & 7);
            float a = l->v[o], b = cg_volume_get(&vc, i, j, k);
            if (fabsf(fabsf(a) - fabsf(b)) > 1e-6f || fabsf(a) < 1e-4f) continue;
            if ((a < 0) == (b < 0)) same++;
            else differ++;
        }
    }
    CHECK(same > 10000);
    CHECK(differ * 1000 <= same); /* within 0.1% */
    /* the surface across the hole is its cap: the contour's vertices over
     * the hole lie on the rim's plane (a flat ring here), within a
     * fraction of a voxel, not on a staircase of voxel faces */
    cg_mesh cm;
    cg_mesh_init(&cm);
    cg_error err = {0};
    REQUIRE(cg_volume_contour(&vo, NULL, &cm, NULL, &err) == CG_OK);
    double rim = cos(3 * M_PI / 16), worst = 0;
    uint32_t over = 0;
    for (uint32_t i = 0; i < cm.nv; i++) {
        const float *p = cm.pos + 3 * i;
        if (p[1] < 0.7 || p[0] * p[0] + p[2] * p[2] > 0.35 * 0.35) continue;
        over++;
        worst = fmax(worst, fabs(p[1] - rim));
    }
    CHECK(over > 50);
    CHECK(worst < 0.05 * h);
    cg_mesh_free(&cm);
    /* the centre is still inside, through the hole */
    CHECK(cg_volume_get(&vo, 0, 0, 0) < 0);
    CHECK(cg_volume_get(&vo, 0, 14, 0) < 0);   /* inside, below the rim's plane */
    CHECK(cg_volume_get(&vo, 0, 26, 0) > 0);   /* outside, above the hole */
    cg_volume_free(&vc);
    cg_volume_free(&vo);
    cg_mesh_free(&c);
    cg_mesh_free(&m);
}

/* Two overlapping closed spheres in one soup: inside either is inside
 * (winding number 1 or 2), including the inner surfaces' neighbourhoods. */
static void test_overlap(void) {
    cg_mesh a, b, m;
    make_sphere(&a, 32, 16, 1.0f);
    make_sphere(&b, 32, 16, 1.0f);
    cg_mesh_init(&m);
    cg_error err = {0};
    REQUIRE(cg_mesh_alloc(&m, a.nv + b.nv, 0, a.nf + b.nf, 3 * (a.nf + b.nf), 0, &err) == CG_OK);
    memcpy(m.pos, a.pos, 3 * a.nv * sizeof(float));
    for (uint32_t i = 0; i < b.nv; i++) {
        m.pos[3 * (a.nv + i)] = b.pos[3 * i] + 0.8f;
        m.pos[3 * (a.nv + i) + 1] = b.pos[3 * i + 1];
        m.pos[3 * (a.nv + i) + 2] = b.pos[3 * i + 2];
    }
    memcpy(m.corners, a.corners, 3 * a.nf * sizeof(uint32_t));
    for (uint32_t i = 0; i < 3 * b.nf; i++) m.corners[3 * a.nf + i] = b.corners[i] + a.nv;
    cg_volume v;
    cg_sdf_mesh_info info;
    double h = 0.05;
    REQUIRE(sdf(&m, h, 0, 2, &v, &info) == CG_OK);
    CHECK_EQ(info.boundary_edges, 0);
    CHECK(info.overlap_voxels > 0);
    uint64_t bad = 0, inner = 0;
    for (uint32_t li = 0; li < v.nleaves; li++) {
        const cg_vol_leaf *l = v.leaves[li];
        for (unsigned o = 0; o < 512; o++) {
            if (!cg_vol_leaf_is_active(l, o)) continue;
            double p[3];
            voxel_world(&v, l, o, p);
            double ra = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            double rb = sqrt((p[0] - 0.8) * (p[0] - 0.8) + p[1] * p[1] + p[2] * p[2]);
            if (fabs(ra - 1) < 0.02 || fabs(rb - 1) < 0.02) continue; /* the facets' own error */
            int in = ra < 1 || rb < 1;
            if (in != (l->v[o] < 0)) bad++;
            inner += ra < 1 && rb < 1;
        }
    }
    CHECK(inner > 1000);
    CHECK_EQ(bad, 0);
    cg_volume_free(&v);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
    cg_mesh_free(&m);
}

/* Dense: every voxel of the grown box, exact values and signs; the same
 * band voxels as the narrow band; threads do not change a bit. */
static void test_dense_threads(void) {
    cg_mesh m;
    make_sphere(&m, 16, 8, 1.0f);
    cg_volume d, b1, b2;
    cg_sdf_mesh_info info;
    double h = 0.1;
    cg_winding w;
    cg_error err = {0};
    REQUIRE(cg_winding_build(&w, m.pos, m.nv, m.corners, m.nf, 0, &err) == CG_OK);
    REQUIRE(sdf(&m, h, 1, 2, &d, &info) == CG_OK);
    cg_volume_stats st;
    cg_volume_stats_compute(&d, &st);
    CHECK(st.active_voxels >= 26u * 26u * 26u);
    uint64_t bad = 0;
    for (int i = -13; i <= 13; i += 2)
        for (int j = -13; j <= 13; j += 3)
            for (int k = -13; k <= 13; k++) {
                double p[3] = {i * h, j * h, k * h};
                double dist = brute_distance(&m, p);
                float g = cg_volume_get(&d, i, j, k);
                if (fabs(fabsf(g) - dist) > 1e-5) bad++;
                if (dist > 1e-3 && (g < 0) != (cg_winding_number_exact(&w, p) > 0.5)) bad++;
            }
    CHECK_EQ(bad, 0);
    REQUIRE(sdf(&m, h, 0, 1, &b1, &info) == CG_OK);
    REQUIRE(sdf(&m, h, 0, 2, &b2, &info) == CG_OK);
    CHECK_EQ(b1.nleaves, b2.nleaves);
    int same = b1.nleaves == b2.nleaves;
    for (uint32_t li = 0; li < b1.nleaves && same; li++)
        same = !memcmp(b1.leaves[li]->v, b2.leaves[li]->v, sizeof b1.leaves[li]->v) &&
               !memcmp(b1.leaves[li]->active, b2.leaves[li]->active, sizeof b1.leaves[li]->active);
    CHECK(same);
    cg_winding_free(&w);
    cg_volume_free(&d);
    cg_volume_free(&b1);
    cg_volume_free(&b2);
    cg_mesh_free(&m);
}

static void test_limits(void) {
    cg_mesh m;
    make_sphere(&m, 16, 8, 1.0f);
    cg_volume v;
    cg_volume_init(&v, 1, 1, CG_VOL_UNKNOWN);
    cg_sdf_mesh_options o = {0};
    cg_error err = {0};
    cg_sdf_mesh_info info;
    o.voxel = 0.001;
    o.max_memory = 1 << 20;
    CHECK_EQ(cg_sdf_from_mesh(&m, &o, &v, &info, &err), CG_ERR_INVALID);
    CHECK(strstr(err.msg, "GiB") != NULL);
    CHECK(info.estimated_bytes > (1u << 20));
    CHECK_EQ(v.nleaves, 0);
    o.voxel = 0;
    CHECK_EQ(cg_sdf_from_mesh(&m, &o, &v, &info, &err), CG_ERR_INVALID);
    o.voxel = 0.1;
    o.band = 1;
    CHECK_EQ(cg_sdf_from_mesh(&m, &o, &v, &info, &err), CG_ERR_INVALID);
    /* a NaN corner: its triangles are skipped, the rest stands */
    o.band = 0;
    o.max_memory = 0;
    m.pos[0] = NAN;
    CHECK_EQ(cg_sdf_from_mesh(&m, &o, &v, &info, &err), CG_OK);
    CHECK_EQ(info.skipped, 16);
    CHECK(v.nleaves > 0);
    int finite = 1;
    for (uint32_t li = 0; li < v.nleaves; li++)
        for (unsigned k = 0; k < 512; k++) finite &= isfinite(v.leaves[li]->v[k]);
    CHECK(finite);
    /* empty mesh: empty volume */
    cg_mesh e;
    cg_mesh_init(&e);
    CHECK_EQ(cg_sdf_from_mesh(&e, &o, &v, &info, &err), CG_OK);
    CHECK_EQ(v.nleaves, 0);
    CHECK_EQ(info.triangles, 0);
    /* unsigned: no negative value */
    m.pos[0] = 0;
    o.unsigned_distance = 1;
    CHECK_EQ(cg_sdf_from_mesh(&m, &o, &v, &info, &err), CG_OK);
    CHECK(v.grid_class == CG_VOL_UNSIGNED);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    CHECK(st.value_min >= 0);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

/* The Stanford bunny scan, 5 holes in its base: the five loops of the
 * manifest, and the sign of sampled voxels is the exact winding number's. */
static void test_open_bunny(void) {
    cg_mesh m;
    if (!T_LOAD("scans/stanford_bunny_bun_zipper.ply", &m)) return;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (uint32_t i = 0; i < m.nv; i++)
        for (int k = 0; k < 3; k++) lo[k] = fminf(lo[k], m.pos[3 * i + k]), hi[k] = fmaxf(hi[k], m.pos[3 * i + k]);
    double L = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
    cg_volume v;
    cg_sdf_mesh_info info;
    REQUIRE(sdf(&m, L / 64, 0, 2, &v, &info) == CG_OK);
    CHECK_EQ(info.loops, 5);
    CHECK_EQ(info.boundary_edges, 223);
    cg_winding w;
    cg_error err = {0};
    uint32_t *tris = NULL, nt = 0;
    REQUIRE(cg_mesh_triangle_list(&m, &tris, NULL, &nt, &err) == CG_OK);
    REQUIRE(cg_winding_build(&w, m.pos, m.nv, tris, nt, 0, &err) == CG_OK);
    uint64_t n = 0, bad = 0;
    for (uint32_t li = 0; li < v.nleaves; li += 5)
        for (unsigned o = 0; o < 512; o += 37) {
            const cg_vol_leaf *l = v.leaves[li];
            if (!cg_vol_leaf_is_active(l, o) || fabsf(l->v[o]) < 0.1f * v.voxel) continue;
            double p[3];
            voxel_world(&v, l, o, p);
            double wn = cg_winding_number_exact(&w, p);
            if (fabs(wn - 0.5) < 0.1) continue;
            n++;
            bad += (l->v[o] < 0) != (wn > 0.5);
        }
    CHECK(n > 200);
    CHECK_EQ(bad, 0);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    CHECK(st.interior_voxels > 30000); /* the body is inside, holes and all */
    free(tris);
    cg_winding_free(&w);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

/* Winding numbers: exact and fast agree; 1 inside, 0 outside. */
static void test_winding(void) {
    cg_mesh m;
    make_sphere(&m, 48, 24, 1.0f);
    cg_winding w;
    cg_error err = {0};
    REQUIRE(cg_winding_build(&w, m.pos, m.nv, m.corners, m.nf, 0, &err) == CG_OK);
    double pts[][3] = {{0, 0, 0}, {0.5, 0.2, -0.3}, {0.9, 0, 0}, {1.1, 0, 0}, {3, 2, 1}, {0, -0.97, 0.1}};
    double want[] = {1, 1, 1, 0, 0, 1};
    for (int i = 0; i < 6; i++) {
        CHECK_NEAR(cg_winding_number_exact(&w, pts[i]), want[i], 1e-9);
        CHECK_NEAR(cg_winding_number(&w, pts[i]), want[i], 0.02);
    }
    /* a single triangle seen from its back: positive; from the front: negative */
    double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0}, below[3] = {0.2, 0.2, -0.1}, above[3] = {0.2, 0.2, 0.1};
    CHECK(cg_solid_angle(below, a, b, c) > 0);
    CHECK(cg_solid_angle(above, a, b, c) < 0);
    cg_winding_free(&w);
    cg_mesh_free(&m);
}

/* A wide band (closest-point queries instead of splats): the same exact
 * values, the band complete, the same signs as a narrow band's. */
static void test_wide_band(void) {
    cg_mesh m;
    make_sphere(&m, 24, 12, 1.0f);
    cg_volume v, n;
    cg_sdf_mesh_options o = {0};
    cg_error err = {0};
    o.voxel = 0.05;
    o.band = 9;
    cg_volume_init(&v, 1, 1, CG_VOL_UNKNOWN);
    cg_volume_init(&n, 1, 1, CG_VOL_UNKNOWN);
    REQUIRE(cg_sdf_from_mesh(&m, &o, &v, NULL, &err) == CG_OK);
    o.band = 3;
    REQUIRE(cg_sdf_from_mesh(&m, &o, &n, NULL, &err) == CG_OK);
    uint64_t miss = 0, extra = 0, bad = 0, cmp = 0;
    for (int i = -32; i <= 32; i += 3)
        for (int j = -32; j <= 32; j++)
            for (int k = -32; k <= 32; k += 2) {
                double p[3] = {i * o.voxel, j * o.voxel, k * o.voxel};
                double d = brute_distance(&m, p);
                int act = cg_volume_is_active(&v, i, j, k);
                if (d < 9 * o.voxel - 1e-5 && !act) miss++;
                if (d > 9 * o.voxel + 1e-5 && act) extra++;
                if (act && fabs(fabsf(cg_volume_get(&v, i, j, k)) - d) > 1e-5) bad++;
                if (cg_volume_is_active(&n, i, j, k) && d > 1e-4) {
                    cmp++;
                    bad += (cg_volume_get(&v, i, j, k) < 0) != (cg_volume_get(&n, i, j, k) < 0);
                }
            }
    CHECK_EQ(miss, 0);
    CHECK_EQ(extra, 0);
    CHECK_EQ(bad, 0);
    CHECK(cmp > 1000);
    cg_volume_free(&v);
    cg_volume_free(&n);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_wide_band);
    RUN(test_winding);
    RUN(test_sphere_band);
    RUN(test_open_sphere);
    RUN(test_overlap);
    RUN(test_dense_threads);
    RUN(test_limits);
    RUN(test_open_bunny);
    return TEST_RESULT();
}
