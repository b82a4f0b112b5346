/* test_contour_cgal.c - cg_volume_contour's surfaces checked for
 * self-intersections with CGAL's exact predicates (bridge/cgal/cg_cgal.h):
 * marching cubes of random fields (every ambiguous face and tube case) and
 * of a sphere must have none; dual contouring's count is printed (vertices
 * clamped to cells may fold, cg_contour.h). */
#include "cg_cgal.h"
#include "cg_contour.h"
#include "cg_report.h"
#include "test.h"

#include <stdint.h>

#ifndef CG_HAVE_CGAL_BRIDGE
static void test_bridge(void) { NEED_BRIDGE("CGAL", 0); }
int main(void) {
    RUN(test_bridge);
    return TEST_RESULT();
}
#else

static uint64_t rng_state;
static double rnd(void) {
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / (double)(1ull << 52) - 1.0;
}

static int64_t self_intersections(const cg_volume *v, cg_contour_method m, double iso, uint32_t *ntri) {
    cg_contour_options o;
    memset(&o, 0, sizeof o);
    o.method = m;
    o.iso = iso;
    cg_mesh out;
    cg_mesh_init(&out);
    cg_error err = {0};
    if (cg_volume_contour(v, &o, &out, NULL, &err) != CG_OK) {
        fprintf(stderr, "   contour: %s\n", err.msg);
        return -1;
    }
    uint64_t n = 0;
    cg_result r = cg_cgal_self_intersections(&out, 0, &n, NULL, &err);
    *ntri = out.nf;
    cg_mesh_free(&out);
    if (r != CG_OK) {
        fprintf(stderr, "   self_intersections: %s\n", err.msg);
        return -1;
    }
    return (int64_t)n;
}

static void test_noise(void) {
    int64_t dc_total = 0;
    for (int s = 0; s < 4; s++) {
        cg_volume v;
        cg_volume_init(&v, 1, 1.0f, CG_VOL_UNKNOWN);
        rng_state = 1234567 + 977 * (uint64_t)s;
        int set = 1;
        for (int i = 0; i < 20; i++)
            for (int j = 0; j < 20; j++)
                for (int k = 0; k < 20; k++) set &= cg_volume_set(&v, i - 3, j, k + 5, (float)rnd(), 1) == CG_OK;
        REQUIRE(set);
        uint32_t nt = 0;
        double iso = s & 1 ? 0.25 : 0;
        int64_t mc = self_intersections(&v, CG_CONTOUR_MC, iso, &nt);
        fprintf(stderr, "   noise %d MC: %u triangles, %lld intersecting pairs\n", s, nt, (long long)mc);
        CHECK_EQ(mc, 0);
        int64_t dc = self_intersections(&v, CG_CONTOUR_DC, iso, &nt);
        fprintf(stderr, "   noise %d DC: %u triangles, %lld intersecting pairs\n", s, nt, (long long)dc);
        CHECK(dc >= 0);
        dc_total += dc;
        cg_volume_free(&v);
    }
    fprintf(stderr, "   DC over 4 random fields: %lld intersecting pairs (measured, not promised)\n", (long long)dc_total);
}

static void test_sphere(void) {
    cg_volume v;
    cg_volume_init(&v, 1, 3.0f, CG_VOL_LEVEL_SET);
    int set = 1;
    for (int i = -24; i <= 24; i++)
        for (int j = -24; j <= 24; j++)
            for (int k = -24; k <= 24; k++) {
                double d = sqrt((i - 0.3) * (i - 0.3) + (j + 0.2) * (j + 0.2) + (k - 0.1) * (k - 0.1)) - 20;
                if (fabs(d) < 3) set &= cg_volume_set(&v, i, j, k, (float)d, 1) == CG_OK;
            }
    REQUIRE(set);
    cg_volume_signed_flood_fill(&v);
    uint32_t nt = 0;
    int64_t mc = self_intersections(&v, CG_CONTOUR_MC, 0, &nt);
    fprintf(stderr, "   sphere MC: %u triangles, %lld intersecting pairs\n", nt, (long long)mc);
    CHECK_EQ(mc, 0);
    int64_t dc = self_intersections(&v, CG_CONTOUR_DC, 0, &nt);
    fprintf(stderr, "   sphere DC: %u triangles, %lld intersecting pairs\n", nt, (long long)dc);
    CHECK_EQ(dc, 0);
    cg_volume_free(&v);
}

int main(void) {
    RUN(test_noise);
    RUN(test_sphere);
    return TEST_RESULT();
}
#endif
