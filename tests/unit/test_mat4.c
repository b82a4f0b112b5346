/* test_mat4.c - conventions and algebra of cg_mat4. */
#include "cg_mat4.h"
#include "test.h"

#include <stdint.h>

static const double PI = 3.14159265358979323846;

static double max_diff_identity(const cg_mat4 *a) {
    double d = 0.0;
    for (int i = 0; i < 16; i++) d = fmax(d, fabs(a->m[i] - ((i % 5) == 0 ? 1.0 : 0.0)));
    return d;
}

static void test_layout(void) {
    cg_mat4 t = cg_mat4_translate(1, 2, 3);
    /* column-major: translation in m[12..14] as OpenGL */
    CHECK(t.m[12] == 1 && t.m[13] == 2 && t.m[14] == 3 && t.m[15] == 1);
    CHECK(CG_MAT4_AT(t, 0, 3) == 1);
    double p[3] = {1, 1, 1}, q[3];
    cg_mat4_apply_point(&t, p, q, 0);
    CHECK(q[0] == 2 && q[1] == 3 && q[2] == 4);
    cg_mat4_apply_vector(&t, p, q);
    CHECK(q[0] == 1 && q[1] == 1 && q[2] == 1);
    /* mul(a, b) applies b first: translate then scale vs scale then translate */
    cg_mat4 s = cg_mat4_scale(2, 2, 2);
    cg_mat4 st = cg_mat4_mul(&s, &t); /* scale(translate(p)) */
    double o[3] = {0, 0, 0};
    cg_mat4_apply_point(&st, o, q, 0);
    CHECK(q[0] == 2 && q[1] == 4 && q[2] == 6);
    cg_mat4 ts = cg_mat4_mul(&t, &s);
    cg_mat4_apply_point(&ts, o, q, 0);
    CHECK(q[0] == 1 && q[1] == 2 && q[2] == 3);
}

static void test_rotations(void) {
    double x[3] = {1, 0, 0}, q[3];
    cg_mat4 rz = cg_mat4_rotate_z(PI / 2);
    cg_mat4_apply_vector(&rz, x, q);
    CHECK_NEAR(q[0], 0, 1e-12); CHECK_NEAR(q[1], 1, 1e-12); CHECK_NEAR(q[2], 0, 1e-12);
    /* Rodrigues agrees with the axis rotations */
    cg_mat4 r[3] = {cg_mat4_rotate(0.7, 1, 0, 0), cg_mat4_rotate(0.7, 0, 2, 0), cg_mat4_rotate(0.7, 0, 0, 5)};
    cg_mat4 a[3] = {cg_mat4_rotate_x(0.7), cg_mat4_rotate_y(0.7), cg_mat4_rotate_z(0.7)};
    for (int k = 0; k < 3; k++) {
        double d = 0;
        for (int i = 0; i < 16; i++) d = fmax(d, fabs(r[k].m[i] - a[k].m[i]));
        CHECK(d < 1e-15);
    }
    /* 120 degrees about (1,1,1) cycles the axes x -> y -> z */
    cg_mat4 c = cg_mat4_rotate(2 * PI / 3, 1, 1, 1);
    cg_mat4_apply_vector(&c, x, q);
    CHECK_NEAR(q[0], 0, 1e-12); CHECK_NEAR(q[1], 1, 1e-12); CHECK_NEAR(q[2], 0, 1e-12);
    /* orthonormal: R^T R = I, det 1 */
    cg_mat4 rt = cg_mat4_transpose(&c), i = cg_mat4_mul(&rt, &c);
    CHECK(max_diff_identity(&i) < 1e-14);
    CHECK_NEAR(cg_mat4_determinant(&c), 1.0, 1e-14);
}

static void test_lookat(void) {
    double eye[3] = {3, 4, 5}, target[3] = {-1, 2, 0.5}, up[3] = {0, 1, 0}, q[3];
    cg_mat4 v = cg_mat4_lookat(eye, target, up);
    cg_mat4_apply_point(&v, eye, q, 0);
    CHECK_NEAR(q[0], 0, 1e-12); CHECK_NEAR(q[1], 0, 1e-12); CHECK_NEAR(q[2], 0, 1e-12);
    cg_mat4_apply_point(&v, target, q, 0);
    double dist = sqrt(16 + 4 + 4.5 * 4.5);
    CHECK_NEAR(q[0], 0, 1e-12); CHECK_NEAR(q[1], 0, 1e-12); CHECK_NEAR(q[2], -dist, 1e-12);
    /* up maps into the upper half of the y-z plane */
    double above[3] = {eye[0], eye[1] + 1, eye[2]};
    cg_mat4_apply_point(&v, above, q, 0);
    CHECK_NEAR(q[0], 0, 1e-12);
    CHECK(q[1] > 0);
    /* degenerate: eye == target gives identity */
    cg_mat4 d = cg_mat4_lookat(eye, eye, up);
    CHECK(max_diff_identity(&d) == 0);
}

static void test_projection(void) {
    double n = 0.5, f = 100;
    cg_mat4 p = cg_mat4_perspective(PI / 3, 1.5, n, f);
    double a[3] = {0, 0, -n}, b[3] = {0, 0, -f}, q[3];
    double w = cg_mat4_apply_point(&p, a, q, 1);
    CHECK_NEAR(w, n, 1e-12);
    CHECK_NEAR(q[2], -1, 1e-12);
    cg_mat4_apply_point(&p, b, q, 1);
    CHECK_NEAR(q[2], 1, 1e-12);
    /* top of the frustum at the near plane maps to y = 1 */
    double top[3] = {0, n * tan(PI / 6), -n};
    cg_mat4_apply_point(&p, top, q, 1);
    CHECK_NEAR(q[1], 1, 1e-12);
    double right[3] = {1.5 * n * tan(PI / 6), 0, -n};
    cg_mat4_apply_point(&p, right, q, 1);
    CHECK_NEAR(q[0], 1, 1e-12);
    /* perspective == symmetric frustum */
    double t = n * tan(PI / 6), r = 1.5 * t;
    cg_mat4 fr = cg_mat4_frustum(-r, r, -t, t, n, f);
    double d = 0;
    for (int i = 0; i < 16; i++) d = fmax(d, fabs(fr.m[i] - p.m[i]));
    CHECK(d < 1e-12);
    /* glOrtho maps the box corners to the NDC cube */
    cg_mat4 o = cg_mat4_ortho(-2, 4, -1, 3, 1, 11);
    double lo[3] = {-2, -1, -1}, hi[3] = {4, 3, -11};
    cg_mat4_apply_point(&o, lo, q, 1);
    CHECK_NEAR(q[0], -1, 1e-12); CHECK_NEAR(q[1], -1, 1e-12); CHECK_NEAR(q[2], -1, 1e-12);
    cg_mat4_apply_point(&o, hi, q, 1);
    CHECK_NEAR(q[0], 1, 1e-12); CHECK_NEAR(q[1], 1, 1e-12); CHECK_NEAR(q[2], 1, 1e-12);
}

static void test_inverse(void) {
    uint64_t s = 12345;
    for (int trial = 0; trial < 200; trial++) {
        cg_mat4 a;
        for (int i = 0; i < 16; i++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            a.m[i] = ((double)(s >> 11) / 9007199254740992.0) * 4 - 2;
        }
        cg_mat4 inv;
        if (!cg_mat4_inverse(&a, &inv)) continue;
        cg_mat4 i1 = cg_mat4_mul(&inv, &a), i2 = cg_mat4_mul(&a, &inv);
        double cond = 0;
        for (int i = 0; i < 16; i++) cond = fmax(cond, fabs(inv.m[i]));
        CHECK(max_diff_identity(&i1) < 1e-12 * (1 + cond));
        CHECK(max_diff_identity(&i2) < 1e-12 * (1 + cond));
    }
    /* a composed rigid + scale transform */
    cg_mat4 r = cg_mat4_rotate(0.3, 1, 2, 3), t = cg_mat4_translate(5, -6, 7), sc = cg_mat4_scale(2, 3, 0.5);
    cg_mat4 rt = cg_mat4_mul(&t, &r), m = cg_mat4_mul(&rt, &sc), inv;
    REQUIRE(cg_mat4_inverse(&m, &inv));
    cg_mat4 i1 = cg_mat4_mul(&inv, &m);
    CHECK(max_diff_identity(&i1) < 1e-13);
    CHECK_NEAR(cg_mat4_determinant(&m), 3.0, 1e-12);
    /* singular */
    cg_mat4 z = cg_mat4_scale(1, 0, 1);
    CHECK(!cg_mat4_inverse(&z, &inv));
    cg_mat4 rank3 = cg_mat4_identity(); /* columns 0 and 3 equal */
    for (int r2 = 0; r2 < 4; r2++) rank3.m[3 * 4 + r2] = rank3.m[0 * 4 + r2];
    CHECK(!cg_mat4_inverse(&rank3, &inv));
    /* transpose is an involution */
    cg_mat4 tt = cg_mat4_transpose(&m);
    tt = cg_mat4_transpose(&tt);
    CHECK(memcmp(&tt, &m, sizeof m) == 0);
}

static void test_normals(void) {
    /* A plane x + y = 0 with normal (1,1,0)/sqrt2 under scale (4,1,1): the
     * transformed normal must stay perpendicular to transformed tangents. */
    cg_mat4 s = cg_mat4_scale(4, 1, 1);
    cg_mat4 r = cg_mat4_rotate(0.4, 0.3, -1, 2);
    cg_mat4 m = cg_mat4_mul(&r, &s);
    double n[3] = {1 / sqrt(2.0), 1 / sqrt(2.0), 0}, t1[3] = {1, -1, 0}, t2[3] = {0, 0, 1};
    double nn[3], a[3], b[3];
    cg_mat4_apply_normal(&m, n, nn);
    cg_mat4_apply_vector(&m, t1, a);
    cg_mat4_apply_vector(&m, t2, b);
    CHECK_NEAR(nn[0] * a[0] + nn[1] * a[1] + nn[2] * a[2], 0, 1e-12);
    CHECK_NEAR(nn[0] * b[0] + nn[1] * b[1] + nn[2] * b[2], 0, 1e-12);
    CHECK_NEAR(sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]), 1, 1e-12);
    /* the plain matrix would not keep it perpendicular */
    double bad[3];
    cg_mat4_apply_vector(&m, n, bad);
    CHECK(fabs(bad[0] * a[0] + bad[1] * a[1] + bad[2] * a[2]) > 0.1);
    /* mirror: normal flips with the geometry like the inverse transpose */
    cg_mat4 mir = cg_mat4_scale(-1, 1, 1);
    double ex[3] = {1, 0, 0};
    cg_mat4_apply_normal(&mir, ex, nn);
    CHECK_NEAR(nn[0], -1, 1e-15);
    /* float helpers */
    float pts[6] = {1, 2, 3, 0, 0, 0}, nrm[3] = {0, 0, 2};
    cg_mat4 t = cg_mat4_translate(1, 1, 1);
    cg_mat4_transform_points_f(&t, pts, 2, 0);
    CHECK(pts[0] == 2 && pts[1] == 3 && pts[2] == 4 && pts[3] == 1);
    cg_mat4_transform_normals_f(&s, nrm, 1);
    CHECK(nrm[0] == 0 && nrm[1] == 0 && nrm[2] == 1);
    /* vectors ignore the translation, and scale without renormalising */
    float vec[6] = {1, 2, 3, 0, 0, 1};
    cg_mat4 sc = cg_mat4_scale(2, 3, 4), ts = cg_mat4_mul(&t, &sc);
    cg_mat4_transform_vectors_f(&ts, vec, 2);
    CHECK(vec[0] == 2 && vec[1] == 6 && vec[2] == 12 && vec[3] == 0 && vec[4] == 0 && vec[5] == 4);
}

/* Quaternions and glTF's TRS: what the glTF reader composes its nodes with. */
static void test_quat_trs(void) {
    double q[4] = {0, 0, 2, 2}; /* 90 degrees about z, not unit */
    CHECK(cg_quat_normalize(q));
    CHECK_NEAR(q[2], sqrt(0.5), 1e-15);
    double zq[4] = {0, 0, 0, 0};
    CHECK(!cg_quat_normalize(zq));
    cg_mat4 r = cg_mat4_from_quat(q), rz = cg_mat4_rotate_z(acos(0.0));
    double err = 0;
    for (int i = 0; i < 16; i++) err = fmax(err, fabs(r.m[i] - rz.m[i]));
    CHECK(err < 1e-15);
    double t[3] = {1, 2, 3}, s[3] = {2, 3, 4};
    cg_mat4 m = cg_mat4_trs(t, q, s), T = cg_mat4_translate(1, 2, 3), S = cg_mat4_scale(2, 3, 4);
    cg_mat4 TR = cg_mat4_mul(&T, &r), ref = cg_mat4_mul(&TR, &S);
    err = 0;
    for (int i = 0; i < 16; i++) err = fmax(err, fabs(m.m[i] - ref.m[i]));
    CHECK(err < 1e-14);
    CHECK(m.m[3] == 0 && m.m[7] == 0 && m.m[11] == 0 && m.m[15] == 1);
    /* inverse transpose: det returned, normals of a mirror flip */
    double it[9];
    cg_mat4 mir = cg_mat4_scale(-2, 1, 1);
    CHECK_NEAR(cg_mat4_inverse_transpose3(&mir, it), -2, 0);
    CHECK_NEAR(it[0], -0.5, 0);
    CHECK(it[4] == 1 && it[8] == 1 && it[1] == 0 && it[3] == 0);
    cg_mat4 sh = cg_mat4_identity();
    CG_MAT4_AT(sh, 0, 1) = 1; /* shear x += y */
    CHECK_NEAR(cg_mat4_inverse_transpose3(&sh, it), 1, 0);
    CHECK(it[1] == -1 && it[3] == 0); /* (inverse)^T: row 1, column 0 is -1 */
    cg_mat4 zero = cg_mat4_scale(0, 1, 1);
    CHECK(cg_mat4_inverse_transpose3(&zero, it) == 0 && it[4] == 0);
}

int main(void) {
    RUN(test_quat_trs);
    RUN(test_layout);
    RUN(test_rotations);
    RUN(test_lookat);
    RUN(test_projection);
    RUN(test_inverse);
    RUN(test_normals);
    return TEST_RESULT();
}
