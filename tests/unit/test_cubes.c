/* test_cubes.c - cg_volume_cubes: single voxels and blocks against exact
 * counts, edge and corner contacts split, random voxel sets (each a closed,
 * oriented 2-manifold without defects, volume = voxels x h^3, Euler
 * characteristic = 2 x components - 2 x genus checked against the unmerged
 * mesh), tiles, level sets, and merging never changing the surface. */
#include "test.h"
#include "cg_cubes.h"
#include "cg_report.h"

static void put(cg_volume *v, int i, int j, int k) { cg_volume_set(v, i, j, k, 1.0f, 1); }

static cg_result cubes(const cg_volume *v, int no_merge, int polygons, cg_mesh *m, cg_cubes_info *info) {
    cg_cubes_options o = {0};
    o.no_merge = no_merge, o.polygons = polygons;
    cg_error err = {0};
    cg_mesh_init(m);
    cg_result r = cg_volume_cubes(v, &o, m, info, &err);
    if (r) fprintf(stderr, "cubes: %s\n", err.msg);
    return r;
}

/* The report's verdict on m: 1 when closed, manifold, oriented, outward and
 * free of every defect cg-check reports. */
static int sound(const cg_mesh *m, cg_report *rep) {
    cg_report_options ro = {0, 0, 0};
    cg_error err = {0};
    if (cg_report_compute(m, &ro, rep, &err)) return 0;
    return rep->closed && rep->manifold && rep->oriented && !cg_report_has_defects(rep) && rep->volume > 0;
}

static void test_single(void) {
    cg_volume v;
    cg_volume_init(&v, 0.5, 0, CG_VOL_FOG);
    put(&v, 3, -2, 7);
    cg_mesh m;
    cg_cubes_info info;
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK_EQ(m.nf, 12);
    CHECK_EQ(m.nv, 8);
    CHECK_EQ(info.voxels, 1);
    CHECK_EQ(info.unit_faces, 6);
    cg_report rep;
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 0.125, 1e-9);
    CHECK_NEAR(rep.area, 1.5, 1e-9);
    /* the cube of voxel (3, -2, 7): centre at 0.5 * (3, -2, 7) */
    CHECK_NEAR(rep.bbox_min[0], 1.25, 1e-7);
    CHECK_NEAR(rep.bbox_max[2], 3.75, 1e-7);
    cg_report_free(&rep), cg_mesh_free(&m), cg_volume_free(&v);
}

static void test_block(void) {
    /* a 5 x 4 x 3 block across leaf boundaries: six rectangles */
    cg_volume v;
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    for (int i = 5; i < 10; i++)
        for (int j = -2; j < 2; j++)
            for (int k = 6; k < 9; k++) put(&v, i, j, k);
    cg_mesh m;
    cg_cubes_info info;
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK_EQ(info.rectangles, 6);
    CHECK_EQ(m.nf, 12);
    CHECK_EQ(m.nv, 8);
    CHECK_EQ(info.unit_faces, 2 * (5 * 4 + 4 * 3 + 5 * 3));
    cg_report rep;
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 60, 1e-6);
    cg_report_free(&rep), cg_mesh_free(&m);
    REQUIRE(cubes(&v, 1, 0, &m, &info) == CG_OK);
    CHECK_EQ(m.nf, 2 * info.unit_faces);
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 60, 1e-6);
    cg_report_free(&rep), cg_mesh_free(&m);
    /* a step on top: T-junctions where the top's rectangles meet the sides */
    put(&v, 5, -2, 9);
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 61, 1e-6);
    CHECK_EQ(rep.euler, 2);
    cg_report_free(&rep), cg_mesh_free(&m);
    REQUIRE(cubes(&v, 0, 1, &m, &info) == CG_OK);
    CHECK(m.offsets != NULL);
    CHECK_EQ(m.nf, info.rectangles);
    cg_mesh_free(&m), cg_volume_free(&v);
}

static void test_contacts(void) {
    cg_volume v;
    cg_mesh m;
    cg_cubes_info info;
    cg_report rep;
    /* along an edge: two cubes, the edge's ends and middle split */
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    put(&v, 0, 0, 0), put(&v, 1, 1, 0);
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK(sound(&m, &rep));
    CHECK_EQ(rep.components, 2);
    CHECK_EQ(rep.euler, 4);
    CHECK_EQ(m.nv, 18);
    CHECK_EQ(info.split_vertices, 3);
    CHECK_NEAR(rep.volume, 2, 1e-2);
    cg_report_free(&rep), cg_mesh_free(&m), cg_volume_free(&v);
    /* at a corner */
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    put(&v, 0, 0, 0), put(&v, 1, 1, 1);
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK(sound(&m, &rep));
    CHECK_EQ(rep.components, 2);
    CHECK_EQ(m.nv, 16);
    CHECK_EQ(info.split_vertices, 1);
    cg_report_free(&rep), cg_mesh_free(&m), cg_volume_free(&v);
    /* the pinched cavity: a 2 x 2 x 3 block without two diagonal middle
     * voxels, whose cavities touch along an edge with both ends joined */
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++)
            for (int k = 0; k < 3; k++)
                if (!(k == 1 && i == j)) put(&v, i, j, k);
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 10, 1e-2);
    cg_report_free(&rep), cg_mesh_free(&m), cg_volume_free(&v);
}

/* a small linear congruential generator: the same sets everywhere */
static uint32_t lcg(uint32_t *s) {
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static void test_random(void) {
    const double ps[3] = {0.3, 0.5, 0.7};
    int bad = 0;
    uint64_t tri_merged = 0, tri_unit = 0;
    for (int trial = 0; trial < 60; trial++) {
        uint32_t seed = 12345u + (uint32_t)trial;
        int n = 3 + trial % 8;
        double p = ps[trial % 3];
        cg_volume v;
        cg_volume_init(&v, 0.25, 0, CG_VOL_FOG);
        uint64_t count = 0;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                for (int k = 0; k < n; k++)
                    if ((lcg(&seed) & 0xffff) < p * 65536) put(&v, i - 4, j, k + 3), count++;
        if (!count) {
            cg_volume_free(&v);
            continue;
        }
        cg_mesh m, u;
        cg_cubes_info info;
        cg_report rep, repu;
        REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
        REQUIRE(cubes(&v, 1, 0, &u, NULL) == CG_OK);
        int ok = sound(&m, &rep), oku = sound(&u, &repu);
        CHECK(ok);
        CHECK(oku);
        CHECK_EQ(info.voxels, count);
        /* split vertices step 1/1024 voxel aside: each moves the volume
         * by less than 3/1024 voxel volumes */
        double tol = (1e-6 + 3.0 / 1024 * info.split_vertices) * 0.015625;
        CHECK_NEAR(rep.volume, count * 0.015625, tol);
        /* merging keeps the surface: its topology and area */
        CHECK_EQ(rep.euler, repu.euler);
        CHECK_EQ(rep.components, repu.components);
        CHECK_NEAR(rep.area, repu.area, 1e-5 * repu.area + 4.0 / 1024 * info.split_vertices * 0.0625);
        CHECK(info.rectangles <= info.unit_faces);
        /* one thread makes the same mesh as two */
        {
            cg_cubes_options o1 = {0};
            o1.threads = 1;
            cg_mesh m1;
            cg_error e1 = {0};
            cg_mesh_init(&m1);
            REQUIRE(cg_volume_cubes(&v, &o1, &m1, NULL, &e1) == CG_OK);
            CHECK(m1.nf == m.nf && m1.nv == m.nv && !memcmp(m1.corners, m.corners, 3 * sizeof *m.corners * m.nf) &&
                  !memcmp(m1.pos, m.pos, 3 * sizeof *m.pos * m.nv));
            cg_mesh_free(&m1);
        }
        tri_merged += m.nf, tri_unit += u.nf;
        if (!ok || !oku) bad++;
        cg_report_free(&rep), cg_report_free(&repu);
        cg_mesh_free(&m), cg_mesh_free(&u), cg_volume_free(&v);
    }
    CHECK_EQ(bad, 0);
    fprintf(stderr, "random sets: %llu triangles merged, %llu unmerged\n", (unsigned long long)tri_merged,
            (unsigned long long)tri_unit);
    CHECK(tri_merged < tri_unit);
}

static void test_tiles_and_level_sets(void) {
    /* an occupied tile (512 voxels) with a leaf voxel beside it */
    cg_volume v;
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    REQUIRE(cg_volume_set_tile(&v, 8, 0, 0, 1.0f) == CG_OK);
    put(&v, 16, 3, 3);
    cg_mesh m;
    cg_cubes_info info;
    cg_report rep;
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK_EQ(info.voxels, 513);
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, 513, 1e-3);
    CHECK_EQ(rep.components, 1);
    cg_report_free(&rep), cg_mesh_free(&m), cg_volume_free(&v);
    /* a level set: inside is negative, the background positive */
    cg_volume_init(&v, 0.1, 0.3f, CG_VOL_LEVEL_SET);
    for (int i = -3; i <= 3; i++)
        for (int j = -3; j <= 3; j++)
            for (int k = -3; k <= 3; k++) {
                double d = sqrt((double)(i * i + j * j + k * k)) * 0.1 - 0.25;
                cg_volume_set(&v, i, j, k, (float)d, 1);
            }
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK(info.voxels > 0);
    CHECK(sound(&m, &rep));
    CHECK_NEAR(rep.volume, info.voxels * 0.001, 1e-6);
    cg_report_free(&rep), cg_mesh_free(&m);
    /* an occupied background has no outside */
    cg_volume_free(&v);
    cg_volume_init(&v, 0.1, -0.3f, CG_VOL_LEVEL_SET);
    cg_error err = {0};
    cg_mesh_init(&m);
    CHECK(cg_volume_cubes(&v, NULL, &m, NULL, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "background") != NULL);
    cg_mesh_free(&m), cg_volume_free(&v);
    /* nothing occupied: an empty mesh */
    cg_volume_init(&v, 1, 0, CG_VOL_FOG);
    REQUIRE(cubes(&v, 0, 0, &m, &info) == CG_OK);
    CHECK_EQ(m.nf, 0);
    cg_mesh_free(&m), cg_volume_free(&v);
}

int main(void) {
    RUN(test_single);
    RUN(test_block);
    RUN(test_contacts);
    RUN(test_random);
    RUN(test_tiles_and_level_sets);
    TEST_RESULT();
}
