/* test_tetgen.c - bridge/tetgen: the unit cube's surface gives positive tets
 * of volume 1 (in process and isolated), quality switches refine, and the
 * inputs TetGen cannot take (self-intersecting, open) are one-line errors,
 * never a crash or an empty success. */
#include "test.h"
#include "cg_tet.h"
#include "cg_tetgen.h"

static const double P[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
/* outward triangles */
static const uint32_t T[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                  {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

static void cube(int isolate) {
    cg_tetgen_options o = {.quiet = 1, .isolate = isolate};
    cg_tetmesh t;
    cg_error err = {0};
    cg_result r = cg_tetgen_tetrahedralize(&P[0][0], 8, &T[0][0], 12, &o, &t, &err);
    if (r) fprintf(stderr, "%s\n", err.msg);
    REQUIRE(r == CG_OK);
    cg_tet_quality q;
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK(q.tets >= 5);
    CHECK_EQ(q.negative, 0);
    CHECK_EQ(q.zero, 0);
    CHECK_NEAR(q.volume, 1, 1e-12);
    CHECK_EQ(q.boundary_faces, 12);
    cg_tetmesh_free(&t);
    /* refined: smaller tets, same volume */
    o.quality = 1.414, o.max_volume = 0.01;
    REQUIRE(cg_tetgen_tetrahedralize(&P[0][0], 8, &T[0][0], 12, &o, &t, &err) == CG_OK);
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK(q.tets >= 100);
    CHECK(q.max_volume <= 0.01 + 1e-12);
    CHECK_NEAR(q.volume, 1, 1e-9);
    CHECK_EQ(q.negative, 0);
    cg_tetmesh_free(&t);
}

static void test_cube(void) {
    cube(0);
    cube(1);
    char sw[128];
    cg_tetgen_options o = {.quality = 1.414, .min_dihedral = 10, .max_volume = 0.5, .keep_boundary = 1};
    cg_tetgen_switches(&o, sw, sizeof sw);
    CHECK(!strcmp(sw, "pzQYq1.414/10a0.5"));
}

static void test_bad(void) {
    cg_tetmesh t;
    cg_error err = {0};
    cg_tetgen_options o = {.quiet = 1, .isolate = 1};
    /* open: the cube without its top */
    uint32_t open_t[10][3];
    memcpy(open_t, T, sizeof open_t - 0);
    memcpy(open_t[2], T[4], sizeof(uint32_t) * 3 * 8);
    cg_result r = cg_tetgen_tetrahedralize(&P[0][0], 8, &open_t[0][0], 10, &o, &t, &err);
    CHECK(r != CG_OK);
    CHECK(t.nt == 0 && t.tets == NULL);
    CHECK(strchr(err.msg, '\n') == NULL);
    fprintf(stderr, "open: %s\n", err.msg);
    /* two cubes crossing each other: in process TetGen 1.5 segfaults on
     * this (so cg-tetra checks first and isolates); isolated it is an error */
    double P2[16][3];
    uint32_t T2[24][3];
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++) P2[i][k] = P[i][k], P2[8 + i][k] = P[i][k] + 0.5;
    for (int i = 0; i < 12; i++)
        for (int k = 0; k < 3; k++) T2[i][k] = T[i][k], T2[12 + i][k] = T[i][k] + 8;
    for (int iso = 1; iso < 2; iso++) {
        o.isolate = iso;
        r = cg_tetgen_tetrahedralize(&P2[0][0], 16, &T2[0][0], 24, &o, &t, &err);
        CHECK(r != CG_OK);
        CHECK(t.nt == 0);
        CHECK(strstr(err.msg, "TetGen") != NULL);
        fprintf(stderr, "crossing (isolate %d): %s\n", iso, err.msg);
    }
    /* an index out of range never reaches TetGen */
    uint32_t T3[12][3];
    memcpy(T3, T, sizeof T3);
    T3[5][1] = 99;
    CHECK(cg_tetgen_tetrahedralize(&P[0][0], 8, &T3[0][0], 12, &o, &t, &err) == CG_ERR_INVALID);
}

int main(void) {
    RUN(test_cube);
    RUN(test_bad);
    return TEST_RESULT();
}
