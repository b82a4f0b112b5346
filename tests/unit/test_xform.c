/* test_xform.c - cg_xform: the analytic matrices of each operation, the
 * order of composition and the pivot, the parsers' messages, singular
 * steps, normals by the inverse transpose (and by the Jacobian of a
 * projective matrix), windings reversed by a negative determinant, and the
 * principal axes of a known box and of a turned tetrahedron. */
#include "cg_geom.h"
#include "cg_xform.h"
#include "test.h"

#define AT CG_MAT4_AT

static double mdiff(const cg_mat4 *a, const cg_mat4 *b) {
    double d = 0;
    for (int i = 0; i < 16; i++) d = fmax(d, fabs(a->m[i] - b->m[i]));
    return d;
}

/* the chain of one "--name text" pair list, composed without a mesh */
static cg_mat4 chain(const char *const *ops, int n) {
    cg_xform x;
    cg_xform_init(&x);
    cg_error err = {0};
    for (int i = 0; i < n; i++) {
        cg_result r = cg_xform_add(&x, ops[2 * i], ops[2 * i + 1], &err);
        if (r) fprintf(stderr, "   %s\n", err.msg);
        CHECK_EQ(r, CG_OK);
    }
    cg_mat4 t = cg_mat4_identity();
    CHECK_EQ(cg_xform_compose(&x, NULL, 1, &t, &err), CG_OK);
    cg_xform_free(&x);
    return t;
}

static void apply(const cg_mat4 *t, double x, double y, double z, double out[3]) {
    double p[3] = {x, y, z};
    cg_mat4_apply_point(t, p, out, cg_xform_is_projective(t));
}

static void test_analytic(void) {
    double q[3];
    /* quarter turns are exact */
    cg_mat4 rz = cg_xform_rotate_deg(90, 0, 0, 1);
    apply(&rz, 1, 0, 0, q);
    CHECK(q[0] == 0 && q[1] == 1 && q[2] == 0);
    cg_mat4 r180 = cg_xform_rotate_deg(-180, 0, 2, 0);
    apply(&r180, 1, 2, 3, q);
    CHECK(q[0] == -1 && q[1] == 2 && q[2] == -3);
    /* other angles agree with cg_mat4_rotate (radians) */
    cg_mat4 a = cg_xform_rotate_deg(37, 1, 2, 3), b = cg_mat4_rotate(37 * 3.14159265358979323846 / 180, 1, 2, 3);
    CHECK(mdiff(&a, &b) < 1e-15);
    /* euler: fixed axes x then y then z: x -> x -> -z; y -> z -> x */
    cg_mat4 e = cg_xform_euler_xyz(90, 90, 0);
    apply(&e, 1, 0, 0, q);
    CHECK(q[0] == 0 && q[1] == 0 && q[2] == -1);
    apply(&e, 0, 1, 0, q);
    CHECK(q[0] == 1 && q[1] == 0 && q[2] == 0);
    cg_mat4 e3 = cg_xform_euler_xyz(10, 20, 30);
    cg_mat4 rx = cg_xform_rotate_deg(10, 1, 0, 0), ry = cg_xform_rotate_deg(20, 0, 1, 0),
            rz30 = cg_xform_rotate_deg(30, 0, 0, 1);
    cg_mat4 yx = cg_mat4_mul(&ry, &rx), zyx = cg_mat4_mul(&rz30, &yx);
    CHECK(mdiff(&e3, &zyx) < 1e-16);
    /* quat W,X,Y,Z = a quarter turn about z; any length */
    const char *qo[] = {"quat", "2,0,0,2"};
    cg_mat4 qm = chain(qo, 1);
    CHECK(mdiff(&qm, &rz) < 1e-15);
    /* shear rows */
    const char *so[] = {"shear", "1,2,3,4,5,6"};
    cg_mat4 sh = chain(so, 1);
    CHECK(AT(sh, 0, 1) == 1 && AT(sh, 0, 2) == 2 && AT(sh, 1, 0) == 3 && AT(sh, 1, 2) == 4 && AT(sh, 2, 0) == 5 &&
          AT(sh, 2, 1) == 6 && AT(sh, 0, 0) == 1 && AT(sh, 3, 3) == 1);
    /* matrix is row-major; white space works as well as commas */
    const char *mo[] = {"matrix", "1 0 0 7\n0 1 0 8\n0 0 1 9\n0 0 0 1"};
    cg_mat4 mm = chain(mo, 1);
    CHECK(AT(mm, 0, 3) == 7 && AT(mm, 1, 3) == 8 && AT(mm, 2, 3) == 9);
    /* an affine matrix with w != 1 is divided through */
    const char *mw[] = {"matrix", "2,0,0,2, 0,2,0,0, 0,0,2,0, 0,0,0,2"};
    cg_mat4 m2 = chain(mw, 1);
    CHECK(!cg_xform_is_projective(&m2) && AT(m2, 0, 0) == 1 && AT(m2, 0, 3) == 1);
    /* mirror, units */
    const char *mi[] = {"mirror", "y"};
    cg_mat4 my = chain(mi, 1);
    CHECK(AT(my, 1, 1) == -1 && cg_xform_determinant(&my) == -1);
    const char *un[] = {"units", "mm:m"}, *un2[] = {"units", "ft:in"}, *un3[] = {"units", "in:mm"};
    cg_mat4 u1 = chain(un, 1), u2 = chain(un2, 1), u3 = chain(un3, 1);
    CHECK(AT(u1, 0, 0) == 1e-3 && AT(u1, 2, 2) == 1e-3);
    CHECK_NEAR(AT(u2, 1, 1), 12, 1e-14);
    CHECK_NEAR(AT(u3, 0, 0), 25.4, 1e-13);
}

static void test_order_and_pivot(void) {
    double q[3];
    const char *ts[] = {"translate", "1,0,0", "scale", "2"};
    cg_mat4 a = chain(ts, 2);
    apply(&a, 0, 0, 0, q);
    CHECK(q[0] == 2 && q[1] == 0 && q[2] == 0); /* translated, then scaled */
    const char *st[] = {"scale", "2", "translate", "1,0,0"};
    cg_mat4 b = chain(st, 2);
    apply(&b, 0, 0, 0, q);
    CHECK(q[0] == 1 && q[1] == 0 && q[2] == 0);
    /* rotate then translate is not translate then rotate */
    const char *rt[] = {"rotate", "90,0,0,1", "translate", "1,0,0"};
    cg_mat4 c = chain(rt, 2);
    apply(&c, 1, 0, 0, q);
    CHECK(q[0] == 1 && q[1] == 1 && q[2] == 0);
    /* the pivot stays fixed for what follows it, not for what came before */
    const char *pv[] = {"pivot", "1,1,1", "scale", "2,3,4"};
    cg_mat4 d = chain(pv, 2);
    apply(&d, 1, 1, 1, q);
    CHECK(q[0] == 1 && q[1] == 1 && q[2] == 1);
    apply(&d, 0, 0, 0, q);
    CHECK(q[0] == -1 && q[1] == -2 && q[2] == -3);
    const char *pr[] = {"pivot", "0,1,0", "rotate", "90,0,0,1", "mirror", "x"};
    cg_mat4 e = chain(pr, 3);
    apply(&e, 0, 1, 0, q);
    CHECK(q[0] == 0 && q[1] == 1 && q[2] == 0);
    apply(&e, 1, 1, 0, q); /* (1,1) -> rotate about (0,1): (0,2) -> mirror about x = 0: (0,2) */
    CHECK(q[0] == 0 && q[1] == 2 && q[2] == 0);
    const char *sp[] = {"scale", "2", "pivot", "5,5,5", "translate", "1,1,1"};
    cg_mat4 f = chain(sp, 3);
    apply(&f, 1, 1, 1, q);
    CHECK(q[0] == 3 && q[1] == 3 && q[2] == 3);
    /* translation is not pivoted */
    const char *tp[] = {"pivot", "5,5,5", "translate", "1,0,0"};
    cg_mat4 g = chain(tp, 2);
    apply(&g, 0, 0, 0, q);
    CHECK(q[0] == 1 && q[1] == 0 && q[2] == 0);
}

static int add_fails(const char *name, const char *text, const char *want1, const char *want2) {
    cg_xform x;
    cg_xform_init(&x);
    cg_error err = {0};
    cg_result r = cg_xform_add(&x, name, text, &err);
    cg_xform_free(&x);
    int ok = r == CG_ERR_INVALID && strstr(err.msg, want1) && (!want2 || strstr(err.msg, want2));
    if (!ok) fprintf(stderr, "   --%s %s: %d '%s'\n", name, text ? text : "", r, err.msg);
    return ok;
}

static void test_bad_values(void) {
    CHECK(add_fails("scale", "2,x", "--scale", "'x'"));
    CHECK(add_fails("scale", "1,2", "--scale", "S or SX,SY,SZ"));
    CHECK(add_fails("translate", "1,,2", "--translate", "missing"));
    CHECK(add_fails("translate", "1,2,3,", "--translate", "missing"));
    CHECK(add_fails("translate", "nan,0,0", "--translate", "'nan'"));
    CHECK(add_fails("rotate", "90,0,0,0", "--rotate", "axis is zero"));
    CHECK(add_fails("quat", "0,0,0,0", "--quat", "zero quaternion"));
    CHECK(add_fails("mirror", "w", "--mirror", "'w'"));
    CHECK(add_fails("matrix", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0", "--matrix", "15 numbers"));
    CHECK(add_fails("units", "mm:furlong", "--units", "'furlong'"));
    CHECK(add_fails("units", "mm", "--units", "FROM:TO"));
    CHECK(add_fails("pivot", "middle", "--pivot", "'middle'"));
    CHECK(add_fails("twist", "1", "twist", NULL));
    /* singular steps: accepted by add, named by check */
    const char *sing[][2] = {{"scale", "0"}, {"scale", "1,0,1"}, {"shear", "1,0,1,0,0,0"},
                             {"matrix", "1,2,3,0, 2,4,6,0, 0,0,1,0, 0,0,0,1"}};
    for (int i = 0; i < 4; i++) {
        cg_xform x;
        cg_xform_init(&x);
        cg_error err = {0};
        CHECK_EQ(cg_xform_add(&x, "translate", "1,2,3", &err), CG_OK);
        CHECK_EQ(cg_xform_add(&x, sing[i][0], sing[i][1], &err), CG_OK);
        CHECK_EQ(cg_xform_check(&x, &err), CG_ERR_INVALID);
        CHECK(strstr(err.msg, sing[i][0]) && strstr(err.msg, "singular") && strstr(err.msg, "--allow-singular"));
        cg_xform_free(&x);
    }
    /* tiny but regular scales are not singular (mm to km) */
    cg_xform x;
    cg_xform_init(&x);
    cg_error err = {0};
    CHECK_EQ(cg_xform_add(&x, "units", "um:km", &err), CG_OK);
    CHECK_EQ(cg_xform_add(&x, "scale", "1e-3,2e-3,1e-3", &err), CG_OK);
    CHECK_EQ(cg_xform_check(&x, &err), CG_OK);
    cg_xform_free(&x);
}

/* the 12 triangles of the box [lo, hi], outward, with per-vertex normals
 * unset (nrm NULL) */
static void box(cg_mesh *m, const double lo[3], const double hi[3]) {
    static const uint32_t tri[36] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                     2, 3, 7, 2, 7, 6, 1, 2, 6, 1, 6, 5, 0, 4, 7, 0, 7, 3};
    cg_error err = {0};
    cg_mesh_init(m);
    CHECK_EQ(cg_mesh_alloc(m, 8, 0, 12, 36, 0, &err), CG_OK);
    for (int v = 0; v < 8; v++) {
        int bx = (v == 1 || v == 2 || v == 5 || v == 6), by = (v == 2 || v == 3 || v == 6 || v == 7), bz = v >= 4;
        m->pos[3 * v + 0] = (float)(bx ? hi[0] : lo[0]);
        m->pos[3 * v + 1] = (float)(by ? hi[1] : lo[1]);
        m->pos[3 * v + 2] = (float)(bz ? hi[2] : lo[2]);
    }
    memcpy(m->corners, tri, sizeof tri);
}

static void test_determinant_flip(void) {
    double lo[3] = {0, 0, 0}, hi[3] = {1, 2, 3};
    cg_mesh m;
    box(&m, lo, hi);
    double v0 = cg_mesh_signed_volume(&m);
    CHECK_NEAR(v0, 6, 1e-12);
    cg_error err = {0};
    cg_xform_stats st;
    cg_mat4 s = cg_mat4_scale(2, 3, 0.5);
    CHECK_EQ(cg_xform_apply(&m, &s, 1, &st, &err), CG_OK);
    CHECK(!st.flipped && st.det == 3);
    CHECK_NEAR(cg_mesh_signed_volume(&m), 3 * v0, 1e-9);
    uint32_t c0[36];
    memcpy(c0, m.corners, sizeof c0);
    for (int axis = 0; axis < 3; axis++) {
        cg_mat4 mir = cg_mat4_identity();
        AT(mir, axis, axis) = -1;
        CHECK_EQ(cg_xform_apply(&m, &mir, 1, &st, &err), CG_OK);
        CHECK(st.flipped && st.det == -1);
        CHECK_NEAR(cg_mesh_signed_volume(&m), 3 * v0, 1e-9); /* still outward */
    }
    /* each face kept its first corner and was reversed an odd number of times */
    for (int f = 0; f < 12; f++)
        CHECK(m.corners[3 * f] == c0[3 * f] && m.corners[3 * f + 1] == c0[3 * f + 2] &&
              m.corners[3 * f + 2] == c0[3 * f + 1]);
    cg_mesh_free(&m);
    /* a polygon: (c0, c1, c2, c3) -> (c0, c3, c2, c1) */
    cg_mesh q;
    cg_mesh_init(&q);
    CHECK_EQ(cg_mesh_alloc(&q, 4, 0, 1, 4, 0, &err), CG_OK);
    for (int i = 0; i < 12; i++) q.pos[i] = (float)i;
    q.offsets[0] = 0, q.offsets[1] = 4;
    for (uint32_t i = 0; i < 4; i++) q.corners[i] = i;
    cg_mat4 mx = cg_mat4_scale(-1, 1, 1);
    CHECK_EQ(cg_xform_apply(&q, &mx, 1, NULL, &err), CG_OK);
    CHECK(q.corners[0] == 0 && q.corners[1] == 3 && q.corners[2] == 2 && q.corners[3] == 1);
    cg_mesh_free(&q);
}

static void tri_normal(const float *a, const float *b, const float *c, double n[3]) {
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = u[1] * v[2] - u[2] * v[1], n[1] = u[2] * v[0] - u[0] * v[2], n[2] = u[0] * v[1] - u[1] * v[0];
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    n[0] /= l, n[1] /= l, n[2] /= l;
}

/* one triangle with its face normal at each vertex; after t the stored
 * normals must be the new face normal (the inverse transpose keeps them
 * perpendicular), unit length */
static void test_inverse_transpose(void) {
    const char *ops[] = {"shear", "0.5,0,0.25,0,0,2", "scale", "1,3,0.2", "rotate", "33,1,1,0", "mirror", "z"};
    cg_mat4 t = chain(ops, 4);
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK_EQ(cg_mesh_alloc(&m, 3, CG_ATTR_NORMAL, 1, 3, 0, &err), CG_OK);
    const float p[9] = {0.1f, 0.2f, 0.3f, 1.5f, -0.2f, 0.7f, 0.4f, 1.1f, -0.5f};
    memcpy(m.pos, p, sizeof p);
    for (uint32_t i = 0; i < 3; i++) m.corners[i] = i;
    double n0[3];
    tri_normal(p, p + 3, p + 6, n0);
    for (int v = 0; v < 3; v++)
        for (int d = 0; d < 3; d++) m.nrm[3 * v + d] = (float)n0[d];
    cg_xform_stats st;
    CHECK_EQ(cg_xform_apply(&m, &t, 1, &st, &err), CG_OK);
    CHECK(st.flipped); /* the mirror */
    double n1[3];
    /* the winding was reversed, so the face normal of the new corners */
    const float *a = m.pos + 3 * m.corners[0], *b = m.pos + 3 * m.corners[1], *c = m.pos + 3 * m.corners[2];
    tri_normal(a, b, c, n1);
    double dot = 0, len = 0;
    for (int d = 0; d < 3; d++) dot += n1[d] * m.nrm[d], len += (double)m.nrm[d] * m.nrm[d];
    CHECK_NEAR(dot, 1, 1e-6);
    CHECK_NEAR(len, 1, 1e-6);
    cg_mesh_free(&m);
}

static void test_projective(void) {
    /* w = z/2 + 1: the plane x = 1 maps to Z + 2X = 2, normal (2,0,1)/sqrt5;
     * the plane z = 2 maps to Z = 1, normal (0,0,1) */
    const char *ops[] = {"matrix", "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0.5,1"};
    cg_mat4 t = chain(ops, 1);
    CHECK(cg_xform_is_projective(&t));
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK_EQ(cg_mesh_alloc(&m, 3, CG_ATTR_NORMAL, 1, 3, 0, &err), CG_OK);
    const float p[9] = {1, 0, 2, 1, 1, 2, 1, 0, 3};
    const float n[9] = {1, 0, 0, 0, 0, 1, 1, 0, 0};
    memcpy(m.pos, p, sizeof p), memcpy(m.nrm, n, sizeof n);
    for (uint32_t i = 0; i < 3; i++) m.corners[i] = i;
    cg_xform_stats st;
    CHECK_EQ(cg_xform_apply(&m, &t, 1, &st, &err), CG_OK);
    CHECK(st.projective && !st.flipped);
    CHECK_NEAR(m.pos[0], 0.5, 1e-7); CHECK_NEAR(m.pos[2], 1, 1e-7);
    CHECK_NEAR(m.pos[6], 0.4, 1e-7); CHECK_NEAR(m.pos[8], 1.2, 1e-7);
    CHECK_NEAR(m.nrm[0], 2 / sqrt(5), 1e-7); CHECK_NEAR(m.nrm[1], 0, 1e-7); CHECK_NEAR(m.nrm[2], 1 / sqrt(5), 1e-7);
    CHECK_NEAR(m.nrm[6], 2 / sqrt(5), 1e-7); CHECK_NEAR(m.nrm[8], 1 / sqrt(5), 1e-7);
    CHECK_NEAR(m.nrm[3], 0, 1e-7); CHECK_NEAR(m.nrm[4], 0, 1e-7); CHECK_NEAR(m.nrm[5], 1, 1e-7);
    /* vertices on both sides of w = 0 are refused, the mesh untouched */
    m.pos[2] = -4; /* w = -1 */
    float keep[9];
    memcpy(keep, m.pos, sizeof keep);
    CHECK_EQ(cg_xform_apply(&m, &t, 1, &st, &err), CG_ERR_INVALID);
    CHECK(strstr(err.msg, "plane at infinity") != NULL);
    CHECK(!memcmp(keep, m.pos, sizeof keep));
    m.pos[2] = -2; /* w = 0 */
    CHECK_EQ(cg_xform_apply(&m, &t, 1, &st, &err), CG_ERR_INVALID);
    CHECK(strstr(err.msg, "vertex 0") != NULL);
    cg_mesh_free(&m);
}

static void bbox_of(const cg_mesh *m, const cg_mat4 *t, double lo[3], double hi[3]) {
    CHECK(cg_xform_bbox(m, t, 1, lo, hi) == m->nv);
}

static cg_mat4 compose_on(const char *const *ops, int n, const cg_mesh *m) {
    cg_xform x;
    cg_xform_init(&x);
    cg_error err = {0};
    for (int i = 0; i < n; i++) CHECK_EQ(cg_xform_add(&x, ops[2 * i], ops[2 * i + 1], &err), CG_OK);
    cg_mat4 t = cg_mat4_identity();
    cg_result r = cg_xform_compose(&x, m, 0, &t, &err);
    if (r) fprintf(stderr, "   %s\n", err.msg);
    CHECK_EQ(r, CG_OK);
    cg_xform_free(&x);
    return t;
}

static void test_data_steps(void) {
    double lo[3] = {1, 2, 3}, hi[3] = {2, 6, 4}, a[3], b[3];
    cg_mesh m;
    box(&m, lo, hi);
    const char *c1[] = {"center", NULL};
    cg_mat4 t = compose_on(c1, 1, &m);
    bbox_of(&m, &t, a, b);
    CHECK(a[0] == -0.5 && b[0] == 0.5 && a[1] == -2 && b[1] == 2 && a[2] == -0.5 && b[2] == 0.5);
    /* the data steps see the mesh as the steps before left it */
    const char *c2[] = {"scale", "2", "floor", NULL};
    t = compose_on(c2, 2, &m);
    bbox_of(&m, &t, a, b);
    CHECK(a[2] == 0 && b[2] == 2 && a[0] == 2);
    const char *c3[] = {"unit", NULL};
    t = compose_on(c3, 1, &m);
    bbox_of(&m, &t, a, b);
    CHECK(a[1] == 0 && b[1] == 1);
    CHECK_NEAR(a[0], 0.375, 1e-15); CHECK_NEAR(b[0], 0.625, 1e-15);
    const char *c4[] = {"rotate", "90,1,0,0", "pivot", "center", "scale", "3", "floor", NULL};
    cg_xform x;
    cg_xform_init(&x);
    cg_error err = {0};
    for (int i = 0; i < 4; i++) CHECK_EQ(cg_xform_add(&x, c4[2 * i], c4[2 * i + 1], &err), CG_OK);
    x.up = 'y';
    CHECK_EQ(cg_xform_compose(&x, &m, 1, &t, &err), CG_OK);
    cg_xform_free(&x);
    bbox_of(&m, &t, a, b);
    /* rotated: y in [-4,-3], z in [2,6]; scaled about the centre (1.5,-3.5,4): y in [-5,-2]; floor on y */
    CHECK(a[1] == 0 && b[1] == 3);
    CHECK_NEAR(a[2], -2, 1e-12); CHECK_NEAR(b[2], 10, 1e-12);
    /* an empty mesh has nothing to centre */
    cg_mesh e;
    cg_mesh_init(&e);
    cg_xform_init(&x);
    CHECK_EQ(cg_xform_add(&x, "center", NULL, &err), CG_OK);
    CHECK_EQ(cg_xform_compose(&x, &e, 1, &t, &err), CG_ERR_INVALID);
    CHECK(strstr(err.msg, "--center") != NULL);
    cg_xform_free(&x);
    cg_mesh_free(&m);
}

static void test_pca_box(void) {
    /* a 1 x 3 x 2 box centred at (5,-2,3), turned: --align takes it to a
     * 3 x 2 x 1 box centred at the origin, axis-parallel */
    double lo[3] = {4.5, -3.5, 2}, hi[3] = {5.5, -0.5, 4}, a[3], b[3];
    cg_mesh m;
    box(&m, lo, hi);
    const char *ops[] = {"euler", "30,40,50", "translate", "1,2,3", "align", NULL};
    cg_mat4 t = compose_on(ops, 3, &m);
    CHECK_NEAR(cg_xform_determinant(&t), 1, 1e-12);
    bbox_of(&m, &t, a, b);
    CHECK_NEAR(a[0], -1.5, 1e-6); CHECK_NEAR(b[0], 1.5, 1e-6);
    CHECK_NEAR(a[1], -1, 1e-6); CHECK_NEAR(b[1], 1, 1e-6);
    CHECK_NEAR(a[2], -0.5, 1e-6); CHECK_NEAR(b[2], 0.5, 1e-6);
    /* the variances of a box surface: for sides (sx, sy, sz) along x, the
     * area-weighted mean of x^2 over the six faces */
    double c[3], e[9], var[3];
    cg_mat4 id = cg_mat4_identity();
    cg_error err = {0};
    CHECK_EQ(cg_xform_pca(&m, &id, c, e, var, &err), CG_OK);
    CHECK_NEAR(c[0], 5, 1e-6); CHECK_NEAR(c[1], -2, 1e-6); CHECK_NEAR(c[2], 3, 1e-6);
    /* sides 1 (x), 3 (y), 2 (z); area 2(3 + 2 + 6) = 22.  Along y (side 3):
     * faces normal to y (area 2 each) at +-1.5: 2*2*2.25 = 9; the four
     * other faces (areas 3, 3, 6, 6 = 18) spread over y: 18 * 9/12 = 13.5;
     * (9 + 13.5) / 22 */
    CHECK_NEAR(var[0], 22.5 / 22, 1e-6);
    CHECK(fabs(fabs(e[1]) - 1) < 1e-6); /* the major axis is y */
    CHECK(e[1] > 0);                     /* symmetric: the largest component positive */
    CHECK(fabs(fabs(e[5]) - 1) < 1e-6); /* then z */
    cg_mesh_free(&m);
}

/* an irregular tetrahedron turned two ways aligns to the same vertices:
 * the sign convention (third moments) does not depend on the input frame */
static void test_pca_invariant(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK_EQ(cg_mesh_alloc(&m, 4, 0, 4, 12, 0, &err), CG_OK);
    const float p[12] = {0, 0, 0, 4, 0, 0, 0.5f, 2, 0, 0.7f, 0.6f, 1};
    const uint32_t f[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    memcpy(m.pos, p, sizeof p), memcpy(m.corners, f, sizeof f);
    const char *o1[] = {"euler", "10,20,30", "align", NULL}, *o2[] = {"rotate", "123,-1,2,0.5", "translate", "7,8,9",
                                                                     "align", NULL};
    cg_mat4 t1 = compose_on(o1, 2, &m), t2 = compose_on(o2, 3, &m);
    double maxd = 0;
    for (int v = 0; v < 4; v++) {
        double q[3] = {p[3 * v], p[3 * v + 1], p[3 * v + 2]}, a[3], b[3];
        cg_mat4_apply_point(&t1, q, a, 0);
        cg_mat4_apply_point(&t2, q, b, 0);
        for (int d = 0; d < 3; d++) maxd = fmax(maxd, fabs(a[d] - b[d]));
    }
    CHECK(maxd < 1e-9);
    CHECK_NEAR(cg_xform_determinant(&t1), 1, 1e-12);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_analytic);
    RUN(test_order_and_pivot);
    RUN(test_bad_values);
    RUN(test_determinant_flip);
    RUN(test_inverse_transpose);
    RUN(test_projective);
    RUN(test_data_steps);
    RUN(test_pca_box);
    RUN(test_pca_invariant);
    return TEST_RESULT();
}
