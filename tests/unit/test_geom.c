/* test_geom.c - normals, bbox, area, volume, transforms. */
#include "cg_geom.h"
#include "cg_io.h"
#include "test.h"

/* Unit cube [0,1]^3 as 6 outward quads. */
static const float CUBE_POS[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
static const uint32_t CUBE_QUADS[24] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 2, 3, 7, 6, 1, 2, 6, 5, 0, 4, 7, 3};
static const uint32_t CUBE_OFFS[7] = {0, 4, 8, 12, 16, 20, 24};

/* Icosphere: icosahedron subdivided `levels` times, projected on the unit sphere. */
static void icosphere(cg_mesh *m, int levels) {
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    double v0[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                        {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    uint32_t f0[60] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                       3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    uint32_t nf = 20, nv = 12;
    uint32_t cap_f = 20, cap_v = 12;
    for (int l = 0; l < levels; l++) { cap_v += 3 * cap_f; cap_f *= 4; }
    float *pos = malloc(cap_v * 3 * sizeof(float));
    uint32_t *tri = malloc(cap_f * 3 * sizeof(uint32_t));
    for (uint32_t i = 0; i < 12; i++)
        for (int k = 0; k < 3; k++) pos[3 * i + k] = (float)v0[i][k];
    memcpy(tri, f0, sizeof f0);
    for (int l = 0; l < levels; l++) {
        uint32_t *nt = malloc(nf * 12 * sizeof(uint32_t));
        /* midpoints are not shared between faces here; welding makes them so */
        uint32_t nn = 0;
        for (uint32_t f = 0; f < nf; f++) {
            uint32_t a = tri[3 * f], b = tri[3 * f + 1], c = tri[3 * f + 2], mid[3];
            uint32_t e[3][2] = {{a, b}, {b, c}, {c, a}};
            for (int k = 0; k < 3; k++) {
                float *p = pos + 3 * nv;
                for (int d = 0; d < 3; d++) p[d] = 0.5f * (pos[3 * e[k][0] + d] + pos[3 * e[k][1] + d]);
                mid[k] = nv++;
            }
            uint32_t q[12] = {a, mid[0], mid[2], b, mid[1], mid[0], c, mid[2], mid[1], mid[0], mid[1], mid[2]};
            memcpy(nt + nn, q, sizeof q);
            nn += 12;
        }
        free(tri);
        tri = nt;
        nf *= 4;
        (void)cap_v;
    }
    for (uint32_t i = 0; i < nv; i++) {
        float *p = pos + 3 * i;
        double len = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
        for (int k = 0; k < 3; k++) p[k] = (float)(p[k] / len);
    }
    cg_mesh_init(m);
    m->nv = nv; m->pos = pos; m->nf = nf; m->ncorners = 3 * nf; m->corners = tri;
}

static void test_face_normals(void) {
    float n[18];
    cg_face_normals(CUBE_POS, CUBE_QUADS, CUBE_OFFS, 6, n);
    const float want[18] = {0, 0, -1, 0, 0, 1, 0, -1, 0, 0, 1, 0, 1, 0, 0, -1, 0, 0};
    for (int i = 0; i < 18; i++) CHECK_NEAR(n[i], want[i], 1e-7);
    /* degenerate: collinear triangle and a 2-gon give zero */
    const float p[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    const uint32_t c[5] = {0, 1, 2, 0, 1};
    const uint32_t o[3] = {0, 3, 5};
    float z[6] = {9, 9, 9, 9, 9, 9};
    cg_face_normals(p, c, o, 2, z);
    for (int i = 0; i < 6; i++) CHECK(z[i] == 0.0f);
    /* non-planar quad: Newell gives the best-fit normal (z up here) */
    const float q[12] = {0, 0, 0, 1, 0, 0.1f, 1, 1, 0, 0, 1, 0.1f};
    const uint32_t qc[4] = {0, 1, 2, 3};
    const uint32_t qo[2] = {0, 4};
    cg_face_normals(q, qc, qo, 1, z);
    CHECK(z[2] > 0.98f);
    CHECK_NEAR(z[0] * z[0] + z[1] * z[1] + z[2] * z[2], 1, 1e-6);
}

static void test_measures(void) {
    float lo[3], hi[3];
    CHECK_EQ(cg_bbox(CUBE_POS, 8, lo, hi), 8);
    CHECK(lo[0] == 0 && lo[1] == 0 && lo[2] == 0 && hi[0] == 1 && hi[1] == 1 && hi[2] == 1);
    CHECK_NEAR(cg_area(CUBE_POS, CUBE_QUADS, CUBE_OFFS, 6), 6.0, 1e-12);
    CHECK_NEAR(cg_signed_volume(CUBE_POS, CUBE_QUADS, CUBE_OFFS, 6), 1.0, 1e-12);
    /* non-convex planar L-shaped hexagon: area 3 */
    const float l[18] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0};
    const uint32_t lc[6] = {0, 1, 2, 3, 4, 5}, lo6[2] = {0, 6};
    CHECK_NEAR(cg_area(l, lc, lo6, 1), 3.0, 1e-12);
    /* NaN vertices are left out of the box; empty box is zero */
    const float nanp[6] = {NAN, 0, 0, -1, 2, 3};
    CHECK_EQ(cg_bbox(nanp, 2, lo, hi), 1);
    CHECK(lo[0] == -1 && hi[2] == 3);
    CHECK_EQ(cg_bbox(nanp, 0, lo, hi), 0);
    CHECK(lo[0] == 0 && hi[0] == 0);
    /* sphere: area -> 4 pi, volume -> 4/3 pi from below */
    cg_mesh s;
    icosphere(&s, 4);
    double a = cg_mesh_area(&s), v = cg_mesh_signed_volume(&s);
    CHECK(a < 4 * M_PI && a > 0.99 * 4 * M_PI);
    CHECK(v < 4.0 / 3 * M_PI && v > 0.98 * 4.0 / 3 * M_PI);
    cg_mesh_free(&s);
}

static void test_vertex_normals(void) {
    cg_mesh s;
    cg_error err = {0};
    icosphere(&s, 3);
    REQUIRE(cg_mesh_compute_normals(&s, 0, &err) == CG_OK);
    double worst = 1;
    for (uint32_t v = 0; v < s.nv; v++) {
        const float *p = s.pos + 3 * v, *n = s.nrm + 3 * v;
        worst = fmin(worst, p[0] * n[0] + p[1] * n[1] + p[2] * n[2]);
    }
    CHECK(worst > 0.999); /* outward and close to the sphere normal */
    /* Unwelded, the midpoint copies see only their own face: still outward but
     * different copies of one position disagree. */
    float *nw = malloc(s.nv * 3 * sizeof(float));
    REQUIRE(cg_vertex_normals_angle_weighted(s.pos, s.nv, s.corners, NULL, s.nf, CG_NORMALS_NO_WELD, nw, &err) == CG_OK);
    int differ = 0;
    for (uint32_t v = 12; v < s.nv && !differ; v++) differ = memcmp(nw + 3 * v, s.nrm + 3 * v, 12) != 0;
    CHECK(differ);
    free(nw);
    cg_mesh_free(&s);

    /* Angle weighting: a cube corner gets (1,1,1)/sqrt3 however its faces are
     * triangulated (area or count weighting would not). */
    const uint32_t tri[36] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                              2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
    float n[24];
    REQUIRE(cg_vertex_normals_angle_weighted(CUBE_POS, 8, tri, NULL, 12, 0, n, &err) == CG_OK);
    for (int v = 0; v < 8; v++) {
        double c[3] = {CUBE_POS[3 * v] - 0.5, CUBE_POS[3 * v + 1] - 0.5, CUBE_POS[3 * v + 2] - 0.5};
        for (int k = 0; k < 3; k++) CHECK_NEAR(n[3 * v + k], c[k] * 2 / sqrt(3.0), 1e-6);
    }
    /* Seams: a duplicated vertex (same position) gets the same normal when
     * welded, only its own faces' normal with CG_NORMALS_NO_WELD. */
    float p2[27];
    memcpy(p2, CUBE_POS, sizeof CUBE_POS);
    memcpy(p2 + 24, CUBE_POS, 3 * sizeof(float)); /* vertex 8 = copy of 0 */
    uint32_t t2[36];
    memcpy(t2, tri, sizeof tri);
    t2[0] = 8; t2[3] = 8; /* the bottom face (z = 0) uses the copy */
    float n2[27];
    REQUIRE(cg_vertex_normals_angle_weighted(p2, 9, t2, NULL, 12, 0, n2, &err) == CG_OK);
    CHECK(memcmp(n2, n2 + 24, 12) == 0);
    REQUIRE(cg_vertex_normals_angle_weighted(p2, 9, t2, NULL, 12, CG_NORMALS_NO_WELD, n2, &err) == CG_OK);
    CHECK_NEAR(n2[24 + 2], -1, 1e-6);
    CHECK_NEAR(n2[0], -1 / sqrt(2.0), 1e-6);
}

static void test_transform(void) {
    cg_mesh s;
    cg_error err = {0};
    icosphere(&s, 2);
    REQUIRE(cg_mesh_compute_normals(&s, 0, &err) == CG_OK);
    cg_mat4 sc = cg_mat4_scale(3, 1, 0.5), r = cg_mat4_rotate(1.1, 1, -2, 0.5), t = cg_mat4_translate(1, 2, 3);
    cg_mat4 rs = cg_mat4_mul(&r, &sc), m = cg_mat4_mul(&t, &rs);
    double v0 = cg_mesh_signed_volume(&s);
    cg_mesh_transform(&s, &m);
    CHECK_NEAR(cg_mesh_signed_volume(&s), 1.5 * v0, 1e-5 * v0);
    /* the transformed vertex normals agree with normals recomputed from the
     * transformed geometry (approximately: the mesh is coarse) */
    float *fresh = malloc(s.nv * 3 * sizeof(float));
    REQUIRE(cg_vertex_normals_angle_weighted(s.pos, s.nv, s.corners, NULL, s.nf, 0, fresh, &err) == CG_OK);
    double worst = 1;
    for (uint32_t v = 0; v < s.nv; v++) {
        const float *a = s.nrm + 3 * v, *b = fresh + 3 * v;
        worst = fmin(worst, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
        CHECK_NEAR(a[0] * a[0] + a[1] * a[1] + a[2] * a[2], 1, 1e-5);
    }
    CHECK(worst > 0.95);
    free(fresh);
    CHECK(!cg_mesh_transform_flips(&m));
    cg_mat4 mir = cg_mat4_scale(-1, 1, 1);
    CHECK(cg_mesh_transform_flips(&mir));
    cg_mesh_free(&s);
}

static void test_corpus(void) {
    NEED_DATA(path, "scans/bunny_npm_lowres.obj");
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    CHECK_NEAR(cg_mesh_signed_volume(&m), 194.28837181241911, 1e-6 * 194.3);
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    /* closed genus-0 mesh: outward normals integrate to... check by volume:
     * moving every vertex out along its normal grows the volume */
    double v0 = cg_mesh_signed_volume(&m);
    float lo[3], hi[3];
    cg_mesh_bbox(&m, lo, hi);
    double eps = 1e-3 * (hi[0] - lo[0]);
    for (uint32_t v = 0; v < m.nv; v++)
        for (int k = 0; k < 3; k++) m.pos[3 * v + k] += (float)(eps * m.nrm[3 * v + k]);
    CHECK(cg_mesh_signed_volume(&m) > v0 + 0.5 * eps * cg_mesh_area(&m));
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_face_normals);
    RUN(test_measures);
    RUN(test_vertex_normals);
    RUN(test_transform);
    RUN(test_corpus);
    return TEST_RESULT();
}
