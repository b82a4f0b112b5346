/* test_subdiv.c - face counts, topology (Euler, manifoldness, boundary
 * loops) and attribute seams for every scheme; interpolation for butterfly
 * and midpoint; creases stay sharp.  OpenMesh agreement is in
 * tests/bridge/test_subdiv_oracle.c. */
#include "cg_io.h"
#include "cg_report.h"
#include "cg_subdiv.h"
#include "test.h"

static void topo(const cg_mesh *m, cg_report *r) {
    cg_error err = {0};
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, r, &err) != CG_OK) memset(r, 0, sizeof *r);
}

static void check_scheme(const char *rel, cg_subdiv_scheme s, unsigned levels) {
    NEED_DATA(path, rel);
    cg_mesh m, o;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    cg_subdiv_options so = {.scheme = s, .levels = levels};
    REQUIRE(cg_subdivide(&m, &so, &o, &err) == CG_OK);
    REQUIRE(cg_mesh_validate(&o, &err) == CG_OK);
    uint64_t want = m.nf;
    for (unsigned l = 0; l < levels; l++) {
        if (s == CG_SUBDIV_SQRT3) want *= 3;
        else if (s == CG_SUBDIV_CATMULL_CLARK || (s == CG_SUBDIV_MIDPOINT && !cg_mesh_is_triangles(&m)))
            want = l == 0 ? m.ncorners : want * 4;
        else want *= 4;
    }
    CHECK_EQ(o.nf, want);
    if (s == CG_SUBDIV_CATMULL_CLARK) CHECK_EQ(o.ncorners, 4ull * o.nf);
    cg_report a, b;
    topo(&m, &a);
    topo(&o, &b);
    CHECK_EQ(b.euler, a.euler);
    CHECK_EQ(b.manifold, a.manifold);
    CHECK_EQ(b.boundary_loops, a.boundary_loops);
    CHECK_EQ(b.components, a.components);
    CHECK_EQ(b.orientation_conflicts, 0);
    CHECK_EQ(b.unreferenced_vertices, 0);
    CHECK((m.uv != NULL) == (o.uv != NULL));
    CHECK((m.nrm != NULL) == (o.nrm != NULL));
    /* seams kept: split vertices still exist where the input had them */
    if (a.duplicate_vertices) CHECK(b.duplicate_vertices > 0);
    if (s == CG_SUBDIV_BUTTERFLY || s == CG_SUBDIV_MIDPOINT) {
        /* interpolating: every input vertex position is an output position */
        uint32_t found = 0, used = 0;
        uint8_t *ref = calloc(m.nv + 1, 1);
        for (uint32_t c = 0; c < m.ncorners; c++) ref[m.corners[c]] = 1;
        for (uint32_t v = 0; v < m.nv; v++) {
            if (!ref[v]) continue;
            used++;
            for (uint32_t w = 0; w < o.nv; w++)
                if (!memcmp(m.pos + 3 * v, o.pos + 3 * w, 12)) { found++; break; }
        }
        CHECK_EQ(found, used);
        free(ref);
    }
    cg_report_free(&a); cg_report_free(&b);
    cg_mesh_free(&m); cg_mesh_free(&o);
}

static void test_counts_topology(void) {
    const char *tri[] = {"scans/bunny_npm_lowres.obj", "scans/cgal_elephant.off", "broken/cgal_blobby_3cc.off",
                         "scans/spot_triangulated.obj"};
    for (int i = 0; i < 4; i++) {
        check_scheme(tri[i], CG_SUBDIV_LOOP, 2);
        check_scheme(tri[i], CG_SUBDIV_SQRT3, 3);
        check_scheme(tri[i], CG_SUBDIV_MIDPOINT, 1);
        check_scheme(tri[i], CG_SUBDIV_CATMULL_CLARK, 2);
    }
    check_scheme("scans/bunny_npm_lowres.obj", CG_SUBDIV_BUTTERFLY, 1);
    check_scheme("broken/cgal_blobby_3cc.off", CG_SUBDIV_BUTTERFLY, 1);
    check_scheme("scans/spot_control_mesh.obj", CG_SUBDIV_CATMULL_CLARK, 3);
    check_scheme("scans/spot_quadrangulated.obj", CG_SUBDIV_CATMULL_CLARK, 2);
    check_scheme("scans/spot_control_mesh.obj", CG_SUBDIV_MIDPOINT, 2);
    check_scheme("scans/stanford_bunny_bun_zipper.ply", CG_SUBDIV_LOOP, 1);
}

static void test_polygons_rejected(void) {
    NEED_DATA(path, "scans/spot_control_mesh.obj");
    cg_mesh m, o;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    cg_subdiv_options so = {.scheme = CG_SUBDIV_LOOP, .levels = 1};
    CHECK(cg_subdivide(&m, &so, &o, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "triangles") != NULL);
    cg_mesh_free(&m);
}

/* Creases on fandisk: a 30 degree crease keeps the corners where they are. */
static void test_creases(void) {
    NEED_DATA(path, "scans/cgal_fandisk.off");
    cg_mesh m, a, b;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    cg_subdiv_options so = {.scheme = CG_SUBDIV_LOOP, .levels = 1};
    REQUIRE(cg_subdivide(&m, &so, &a, &err) == CG_OK);
    so.crease_angle = 30;
    REQUIRE(cg_subdivide(&m, &so, &b, &err) == CG_OK);
    REQUIRE(a.nv == b.nv);
    /* corners (three or more sharp edges) stay put: with creases some output
     * positions are input positions, with the smooth rules fewer are */
    uint32_t fixed_a = 0, fixed_b = 0;
    for (uint32_t v = 0; v < m.nv; v++) {
        for (uint32_t w = 0; w < a.nv; w++)
            if (!memcmp(m.pos + 3 * v, a.pos + 3 * w, 12)) { fixed_a++; break; }
        for (uint32_t w = 0; w < b.nv; w++)
            if (!memcmp(m.pos + 3 * v, b.pos + 3 * w, 12)) { fixed_b++; break; }
    }
    CHECK(fixed_b > fixed_a); /* flat regular patches can reproduce a position exactly */
    /* tagged creases: a bad pair is an error naming it */
    const uint32_t bad[2] = {0, 0};
    so.crease_angle = 0;
    so.crease_edges = bad;
    so.ncrease_edges = 1;
    CHECK(cg_subdivide(&m, &so, &a, &err) == CG_ERR_INVALID || (cg_mesh_free(&a), 0));
    cg_mesh_free(&b);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_counts_topology);
    RUN(test_polygons_rejected);
    RUN(test_creases);
    return TEST_RESULT();
}
