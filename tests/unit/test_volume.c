/* test_volume.c - cg_volume, the sparse store: set/get across leaves and
 * nodes (negative indices too), accessors, tiles, pruning, the signed flood
 * fill of a sphere's band, dense round trips and the statistics. */
#include "test.h"
#include "cg_volume.h"

static void test_set_get(void) {
    cg_volume v;
    cg_volume_init(&v, 0.5, 3.0f, CG_VOL_UNKNOWN);
    CHECK(cg_volume_get(&v, 0, 0, 0) == 3.0f);
    CHECK(!cg_volume_is_active(&v, 5, 5, 5));
    int32_t pts[][3] = {{0, 0, 0}, {7, 7, 7}, {8, 0, 0}, {-1, -1, -1}, {-64, 63, 64}, {1000, -2000, 3000},
                        {-65, -129, 1}};
    int np = (int)(sizeof pts / sizeof pts[0]);
    for (int i = 0; i < np; i++) CHECK_EQ(cg_volume_set(&v, pts[i][0], pts[i][1], pts[i][2], (float)i, 1), CG_OK);
    for (int i = 0; i < np; i++) {
        CHECK(cg_volume_get(&v, pts[i][0], pts[i][1], pts[i][2]) == (float)i);
        CHECK(cg_volume_is_active(&v, pts[i][0], pts[i][1], pts[i][2]));
    }
    CHECK(cg_volume_get(&v, 1, 0, 0) == 3.0f); /* same leaf, untouched voxel */
    CHECK(!cg_volume_is_active(&v, 1, 0, 0));
    CHECK_EQ(v.nleaves, 6); /* (0,0,0) and (7,7,7) share a leaf */
    cg_vol_acc a;
    cg_vol_acc_init(&a, &v);
    for (int i = 0; i < np; i++) CHECK(cg_vol_acc_get(&a, pts[i][0], pts[i][1], pts[i][2]) == (float)i);
    CHECK(cg_vol_acc_get(&a, 500, 500, 500) == 3.0f);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    CHECK_EQ(st.active_voxels, (uint64_t)np);
    CHECK_EQ(st.active_min[0], -65);
    CHECK_EQ(st.active_max[2], 3000);
    CHECK(st.bytes > 6 * sizeof(cg_vol_leaf));
    /* out of range indices are refused, not wrapped */
    CHECK(cg_volume_touch_leaf(&v, 2000000000, 0, 0) == NULL);
    CHECK(cg_volume_get(&v, 2000000000, 0, 0) == 3.0f);
    cg_volume_free(&v);
}

static void test_tiles_prune(void) {
    cg_volume v;
    cg_volume_init(&v, 1, 1.0f, CG_VOL_UNKNOWN);
    CHECK_EQ(cg_volume_set_tile(&v, 9, 9, 9, -1.0f), CG_OK);
    CHECK(cg_volume_get(&v, 8, 15, 12) == -1.0f);
    CHECK(cg_volume_get(&v, 16, 15, 12) == 1.0f);
    /* a leaf made in a tile starts with the tile's value */
    cg_vol_leaf *l = cg_volume_touch_leaf(&v, 8, 8, 8);
    REQUIRE(l);
    CHECK(l->v[100] == -1.0f);
    CHECK_EQ(cg_volume_set(&v, 100, 0, 0, 2.0f, 0), CG_OK); /* inactive, uniform? no: one value differs */
    cg_volume_prune(&v);
    CHECK_EQ(v.nleaves, 1);       /* the uniform inactive leaf became a tile again */
    CHECK(cg_volume_get(&v, 8, 8, 8) == -1.0f);
    CHECK(cg_volume_get(&v, 100, 0, 0) == 2.0f);
    CHECK(cg_volume_find_leaf(&v, 100, 0, 0) == v.leaves[0]);
    CHECK_EQ(v.leaves[0]->index, 0);
    cg_volume_free(&v);
}

/* A sphere's band (3 voxels each side) filled by sign: every voxel's sign
 * is the analytic one. */
static void test_flood_fill(void) {
    cg_volume v;
    double r = 20.3, h = 1;
    float bg = 3.0f;
    cg_volume_init(&v, h, bg, CG_VOL_LEVEL_SET);
    for (int i = -30; i <= 30; i++)
        for (int j = -30; j <= 30; j++)
            for (int k = -30; k <= 30; k++) {
                double d = sqrt((double)(i * i + j * j + k * k)) - r;
                if (fabs(d) < bg) CHECK_EQ(cg_volume_set(&v, i, j, k, (float)d, 1), CG_OK);
            }
    cg_volume_signed_flood_fill(&v);
    int bad = 0;
    for (int i = -40; i <= 40; i++)
        for (int j = -40; j <= 40; j++)
            for (int k = -40; k <= 40; k++) {
                double d = sqrt((double)(i * i + j * j + k * k)) - r;
                float g = cg_volume_get(&v, i, j, k);
                if ((d < 0) != (g < 0)) bad++;
            }
    CHECK_EQ(bad, 0);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    /* interior voxels: the lattice points inside a sphere of radius r */
    uint64_t inside = 0;
    for (int i = -30; i <= 30; i++)
        for (int j = -30; j <= 30; j++)
            for (int k = -30; k <= 30; k++) inside += sqrt((double)(i * i + j * j + k * k)) < r;
    CHECK_EQ(st.interior_voxels, inside);
    /* trilinear sampling between voxel centres is close to the distance */
    cg_vol_acc a;
    cg_vol_acc_init(&a, &v);
    double p[3] = {r + 0.25, 0.4, 0.3};
    CHECK_NEAR(cg_vol_acc_sample(&a, p[0], p[1], p[2]), sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - r, 0.05);
    cg_volume_free(&v);
}

static void test_dense(void) {
    cg_volume v, w;
    cg_volume_init(&v, 1, 0.0f, CG_VOL_FOG);
    for (int i = 0; i < 20; i++) cg_volume_set(&v, i, i - 5, 2 * i, (float)i + 1, 1);
    int32_t lo[3] = {-2, -7, -1};
    uint32_t dims[3] = {25, 30, 45};
    cg_dense d;
    cg_error err = {0};
    REQUIRE(cg_volume_to_dense(&v, lo, dims, &d, &err) == CG_OK);
    cg_volume_init(&w, 1, 0.0f, CG_VOL_FOG);
    REQUIRE(cg_volume_from_dense(&w, &d, 0.0f, &err) == CG_OK);
    cg_volume_stats sv, sw;
    cg_volume_stats_compute(&v, &sv);
    cg_volume_stats_compute(&w, &sw);
    CHECK_EQ(sw.active_voxels, 20);
    int same = 1;
    for (int i = 0; i < 20; i++) same &= cg_volume_get(&w, i, i - 5, 2 * i) == (float)i + 1;
    CHECK(same);
    d.v[0] = NAN;
    cg_volume_free(&w);
    cg_volume_init(&w, 1, 0.0f, CG_VOL_FOG);
    CHECK_EQ(cg_volume_from_dense(&w, &d, 0.0f, &err), CG_ERR_INVALID);
    cg_dense_free(&d);
    uint32_t huge[3] = {1u << 20, 1u << 20, 1u << 20};
    CHECK_EQ(cg_volume_to_dense(&v, lo, huge, &d, &err), CG_ERR_INVALID);
    cg_volume_free(&v);
    cg_volume_free(&w);
}

int main(void) {
    RUN(test_set_get);
    RUN(test_tiles_prune);
    RUN(test_flood_fill);
    RUN(test_dense);
    return TEST_RESULT();
}
