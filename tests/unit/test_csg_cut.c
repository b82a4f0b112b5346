/* test_csg_cut.c - booleans with the cut in C alone (lib/csg/csg_cut.c,
 * no exact kernel hooked in): transversal configurations of turned boxes
 * and UV spheres give valid solids whose volumes keep the
 * inclusion-exclusion identities, three spheres meet at three-plane
 * points, and a configuration that needs the exact kernel (boxes sharing a
 * face) is refused with the reason instead of guessed. */
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_csg.h"
#include "cg_report.h"
#include "csg_internal.h"
#include "test_csg_shapes.h"

typedef struct res {
    cg_result rc;
    double volume;
    uint32_t faces, cut, cut_fast;
    int valid;
    char msg[256];
} res;

/* The boolean, and the result checked apart from the library's verdict:
 * cg_report (closed, oriented, manifold; split copies not welded) and an
 * exact search for crossing pairs on the float result. */
static res run(const cg_mesh *const *in, uint32_t n, const char *expr) {
    res v;
    memset(&v, 0, sizeof v);
    cg_sdf e;
    cg_error err = {0};
    cg_sdf_init(&e);
    if (cg_sdf_parse(expr, &e, &err)) {
        v.rc = CG_ERR_INVALID;
        return v;
    }
    cg_csg_options o = {0}; /* no hooks */
    cg_mesh out;
    cg_mesh_init(&out);
    cg_csg_info info;
    memset(&info, 0, sizeof info);
    v.rc = cg_csg_boolean(in, n, &e, &o, &out, NULL, &info, &err);
    cg_sdf_free(&e);
    if (v.rc) {
        snprintf(v.msg, sizeof v.msg, "%s", err.msg);
        return v;
    }
    v.cut = info.cut, v.cut_fast = info.cut_fast, v.faces = out.nf;
    cg_report rep;
    cg_report_options ro = {0};
    ro.no_weld = 1;
    if (cg_report_compute(&out, &ro, &rep, &err) == CG_OK) {
        v.volume = rep.volume;
        v.valid = info.crossings_left == 0 && (out.nf == 0 || (rep.closed && rep.oriented && rep.manifold));
        cg_report_free(&rep);
    }
    if (t_crossings(&out)) v.valid = 0;
    cg_mesh_free(&out);
    return v;
}

/* union + intersection = A + B, A - B = A - (A & B), xor = union - intersection */
static void identities(const cg_mesh *a, const cg_mesh *b, const char *what) {
    const cg_mesh *in[2] = {a, b};
    res u = run(in, 2, "a.obj | b.obj"), i = run(in, 2, "a.obj & b.obj"), d = run(in, 2, "a.obj - b.obj"),
        x = run(in, 2, "a.obj ^ b.obj");
    CHECK_EQ(u.rc, CG_OK);
    CHECK_EQ(i.rc, CG_OK);
    CHECK_EQ(d.rc, CG_OK);
    CHECK_EQ(x.rc, CG_OK);
    if (u.rc || i.rc || d.rc || x.rc) {
        fprintf(stderr, "  %s: %s%s%s%s\n", what, u.msg, i.msg, d.msg, x.msg);
        return;
    }
    CHECK(u.valid && i.valid && d.valid && x.valid);
    CHECK(u.cut > 0 && u.cut_fast == u.cut && i.cut_fast == i.cut);
    cg_report ra, rb;
    cg_report_options ro = {0};
    cg_error err = {0};
    if (cg_report_compute(a, &ro, &ra, &err) || cg_report_compute(b, &ro, &rb, &err)) {
        CHECK(0);
        return;
    }
    double va = ra.volume, vb = rb.volume, tol = 1e-6 * (va + vb); /* new points rounded to floats */
    CHECK_NEAR(u.volume + i.volume, va + vb, tol);
    CHECK_NEAR(d.volume, va - i.volume, tol);
    CHECK_NEAR(x.volume, u.volume - i.volume, tol);
    CHECK(i.volume > 0 && i.volume < va && i.volume < vb);
    cg_report_free(&ra), cg_report_free(&rb);
}

static void test_boxes(void) {
    for (int k = 0; k < 12; k++) {
        cg_mesh a, b;
        make_box(&a, -0.5, -0.5, -0.5, 0.5, 0.5, 0.5);
        make_box(&b, -0.4, -0.3, -0.6, 0.4, 0.3, 0.6);
        double ax1[3] = {1, 2, 3}, ax2[3] = {-2, 1, 0.5 + k}, t0[3] = {0, 0, 0}, t[3] = {0.2, 0.05 * k, -0.1};
        place(&a, ax1, 7 + 3 * k, t0);
        place(&b, ax2, 31 + 11 * k, t);
        identities(&a, &b, "turned boxes");
        cg_mesh_free(&a), cg_mesh_free(&b);
    }
}

static void test_spheres(void) {
    cg_mesh a, b;
    make_sphere(&a, 48, 24, 1);
    make_sphere(&b, 36, 20, 0.7f);
    double ax[3] = {1, 2, 3}, t0[3] = {0, 0, 0}, t[3] = {0.6, 0.05, 0.03};
    place(&b, ax, 7, t);
    place(&a, ax, 0, t0);
    identities(&a, &b, "spheres");
    cg_mesh_free(&a), cg_mesh_free(&b);
}

/* Three spheres: the three surfaces cross at points where three planes
 * meet, each made in all three triangles' cuts. */
static void test_three(void) {
    cg_mesh m[3];
    double ax[3][3] = {{1, 0, 0}, {0, 1, 1}, {1, 1, 0}}, t[3][3] = {{0, 0, 0}, {0.8, 0.1, 0}, {0.35, 0.7, 0.2}};
    for (int i = 0; i < 3; i++) make_sphere(&m[i], 40, 20, 0.6f), place(&m[i], ax[i], 13 * i + 5, t[i]);
    const cg_mesh *in[3] = {&m[0], &m[1], &m[2]};
    res u = run(in, 3, "a.obj | b.obj | c.obj"), i = run(in, 3, "a.obj & b.obj & c.obj"),
        d = run(in, 3, "a.obj - b.obj - c.obj");
    CHECK_EQ(u.rc, CG_OK);
    CHECK_EQ(i.rc, CG_OK);
    CHECK_EQ(d.rc, CG_OK);
    CHECK(u.valid && i.valid && d.valid);
    CHECK(u.cut_fast == u.cut && i.cut > 0 && i.volume > 0);
    /* inclusion-exclusion over three: |A u B u C| = sum - pairs + triple */
    const cg_mesh *ab[2] = {&m[0], &m[1]}, *ac[2] = {&m[0], &m[2]}, *bc[2] = {&m[1], &m[2]};
    res iab = run(ab, 2, "a.obj & b.obj"), iac = run(ac, 2, "a.obj & c.obj"), ibc = run(bc, 2, "a.obj & b.obj");
    double v[3];
    for (int k = 0; k < 3; k++) {
        cg_report r;
        cg_report_options ro = {0};
        cg_error err = {0};
        REQUIRE(cg_report_compute(&m[k], &ro, &r, &err) == CG_OK);
        v[k] = r.volume;
        cg_report_free(&r);
    }
    CHECK_NEAR(u.volume, v[0] + v[1] + v[2] - iab.volume - iac.volume - ibc.volume + i.volume, 1e-6 * u.volume);
    for (int k = 0; k < 3; k++) cg_mesh_free(&m[k]);
}

/* Boxes that share a face need the exact kernel: an error that says so */
static void test_refused(void) {
    cg_mesh a, b;
    make_box(&a, 0, 0, 0, 1, 1, 1);
    make_box(&b, 1, 0.2, 0.2, 2, 0.8, 0.8);
    const cg_mesh *in[2] = {&a, &b};
    res u = run(in, 2, "a.obj | b.obj");
    CHECK_EQ(u.rc, CG_ERR_UNSUPPORTED);
    CHECK(strstr(u.msg, "CGAL") != NULL);
    cg_mesh_free(&a), cg_mesh_free(&b);
}

int main(void) {
    RUN(test_boxes);
    RUN(test_spheres);
    RUN(test_three);
    RUN(test_refused);
    return TEST_RESULT();
}
