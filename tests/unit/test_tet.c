/* test_tet.c - lib/tet: the cube in 5 and 6 tets (volume, dihedrals, radius-edge),
 * the boundary, clipping, writer -> reader round trips of every format, and
 * corrupt files giving one-line errors with the file and line. */
#include "test.h"
#include "cg_out.h"
#include "cg_report.h"
#include "cg_tet.h"
#include "cg_tet_surface.h"

#include <stdlib.h>
#include <unistd.h>

static const double cube_pts[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                      {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

/* five tets: four corners cut off and the regular tet left in the middle */
static const uint32_t cube5[5][4] = {{0, 1, 3, 4}, {2, 3, 1, 6}, {5, 4, 6, 1}, {7, 6, 4, 3}, {1, 3, 4, 6}};
/* six (Kuhn): the paths 0 -> 6 along the axes */
static const uint32_t cube6[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};

static void make(cg_tetmesh *t, const uint32_t (*tets)[4], uint32_t nt) {
    cg_tetmesh_init(t);
    cg_error err;
    if (cg_tetmesh_alloc(t, 8, nt, 0, &err) != CG_OK) abort();
    memcpy(t->pos, cube_pts, sizeof cube_pts);
    memcpy(t->tets, tets, sizeof(uint32_t) * 4 * nt);
}

/* Orient every tet positively (the tables above are written by eye). */
static void orient(cg_tetmesh *t) {
    for (uint32_t i = 0; i < t->nt; i++)
        if (cg_tet_volume6(t, i) < 0) {
            uint32_t x = t->tets[4 * i + 2];
            t->tets[4 * i + 2] = t->tets[4 * i + 3], t->tets[4 * i + 3] = x;
        }
}

static void test_cube5(void) {
    cg_tetmesh t;
    make(&t, cube5, 5);
    orient(&t);
    cg_error err = {0};
    CHECK(cg_tetmesh_validate(&t, "cube5", &err) == CG_OK);
    cg_tet_quality q;
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK_EQ(q.tets, 5);
    CHECK_EQ(q.negative, 0);
    CHECK_EQ(q.zero, 0);
    CHECK(q.volume == 1.0); /* exactly: 4 * 1/6 + 1/3 in binary */
    CHECK_NEAR(q.min_dihedral, acos(1 / sqrt(3.0)) * 180 / M_PI, 1e-9); /* the corner tets' 54.74 */
    CHECK_NEAR(q.max_dihedral, 90, 1e-9);
    CHECK_EQ(q.boundary_faces, 12);
    /* the middle tet is regular: radius-edge sqrt(6)/4; the corners: sqrt(3)/2 / 1 */
    CHECK_NEAR(q.max_radius_edge, sqrt(3.0) / 2, 1e-12);
    /* its boundary is the closed cube, outward */
    cg_mesh b;
    REQUIRE(cg_tet_boundary(&t, NULL, &b, NULL, &err) == CG_OK);
    CHECK_EQ(b.nf, 12);
    CHECK_EQ(b.nv, 8);
    cg_report r;
    REQUIRE(cg_report_compute(&b, NULL, &r, &err) == CG_OK);
    CHECK(r.closed && r.oriented && r.manifold);
    CHECK_NEAR(r.volume, 1, 1e-6);
    cg_report_free(&r);
    cg_mesh_free(&b);
    /* one tet flipped is counted negative and left out of the angles */
    uint32_t x = t.tets[2];
    t.tets[2] = t.tets[3], t.tets[3] = x;
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK_EQ(q.negative, 1);
    CHECK(q.volume < 1);
    cg_tetmesh_free(&t);
}

static void test_cube6(void) {
    cg_tetmesh t;
    make(&t, cube6, 6);
    orient(&t);
    cg_error err = {0};
    cg_tet_quality q;
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK_NEAR(q.volume, 1, 1e-15);
    for (uint32_t i = 0; i < 6; i++) CHECK_NEAR(cg_tet_volume6(&t, i), 1, 1e-15);
    CHECK_NEAR(q.min_dihedral, 45, 1e-9); /* the Kuhn simplex: 45, 60, 90 */
    CHECK_NEAR(q.max_dihedral, 90, 1e-9);
    CHECK_EQ(q.boundary_faces, 12);
    /* clip at x <= 0.5 by centroid: the tets whose centroid x is below */
    double plane[4] = {1, 0, 0, 0.5};
    uint8_t *keep;
    uint32_t kept;
    REQUIRE(cg_tet_clip_mask(&t, plane, &keep, &kept, &err) == CG_OK);
    CHECK(kept > 0 && kept < 6);
    cg_mesh b;
    uint32_t nm = 7;
    REQUIRE(cg_tet_boundary(&t, keep, &b, &nm, &err) == CG_OK);
    CHECK_EQ(nm, 0);
    cg_report r;
    REQUIRE(cg_report_compute(&b, NULL, &r, &err) == CG_OK);
    CHECK(r.closed && r.oriented); /* a subset's boundary is closed too */
    CHECK(r.volume > 0 && r.volume < 1);
    cg_report_free(&r);
    cg_mesh_free(&b);
    free(keep);
    cg_tetmesh_free(&t);
}

static void test_keep_inside(void) {
    /* the Kuhn cube, regions 1 (tets 0-2) and 2 (tets 3-5); the surface is
     * the boundary of region 1 alone: region 2 is dropped, and the points
     * only region 2 used (4 and 5) go */
    cg_tetmesh t;
    make(&t, cube6, 6);
    orient(&t);
    cg_error err = {0};
    uint8_t keep[6] = {1, 1, 1, 0, 0, 0};
    cg_mesh b;
    REQUIRE(cg_tet_boundary(&t, keep, &b, NULL, &err) == CG_OK);
    t.region = malloc(6 * sizeof *t.region);
    REQUIRE(t.region != NULL);
    for (int i = 0; i < 6; i++) t.region[i] = i < 3 ? 1 : 2;
    uint32_t dropped = 0;
    REQUIRE(cg_tet_keep_inside(&t, b.pos, b.nv, b.corners, b.nf, &dropped, &err) == CG_OK);
    CHECK_EQ(dropped, 3);
    CHECK_EQ(t.nt, 3);
    CHECK_EQ(t.np, 6);
    CHECK(cg_tetmesh_validate(&t, "kept", &err) == CG_OK);
    cg_tet_quality q;
    REQUIRE(cg_tet_quality_compute(&t, &q, &err) == CG_OK);
    CHECK_NEAR(q.volume, 0.5, 1e-15);
    CHECK_EQ(q.negative, 0);
    cg_mesh_free(&b);
    cg_tetmesh_free(&t);
}

static void test_surface(void) {
    /* the cube's boundary as a surface input: welded, counted, judged */
    cg_tetmesh t;
    make(&t, cube5, 5);
    orient(&t);
    cg_error err = {0};
    cg_mesh b;
    REQUIRE(cg_tet_boundary(&t, NULL, &b, NULL, &err) == CG_OK);
    cg_verdict v;
    char why[256];
    REQUIRE(cg_tet_check_surface(&b, NULL, &v, NULL, NULL, why, sizeof why, &err) == CG_OK);
    CHECK(v == CG_VERDICT_UNCHECKED); /* everything but the exact test, which needs CGAL */
    cg_tet_input in;
    REQUIRE(cg_tet_input_from_mesh(&b, &in, &err) == CG_OK);
    CHECK_EQ(in.np, 8);
    CHECK_EQ(in.ntri, 12);
    cg_tet_input_free(&in);
    /* one face dropped: open, and the reason says so */
    b.nf--, b.ncorners -= 3;
    REQUIRE(cg_tet_check_surface(&b, NULL, &v, NULL, NULL, why, sizeof why, &err) == CG_OK);
    CHECK(v == CG_VERDICT_OPEN);
    CHECK(strstr(why, "3 boundary edges") != NULL);
    cg_mesh_free(&b);
    cg_tetmesh_free(&t);
}

static int same(const cg_tetmesh *a, const cg_tetmesh *b) {
    return a->np == b->np && a->nt == b->nt && !memcmp(a->pos, b->pos, sizeof(double) * 3 * a->np) &&
           !memcmp(a->tets, b->tets, sizeof(uint32_t) * 4 * a->nt);
}

static void test_roundtrip(void) {
    char dir[] = "/tmp/cg_test_tet.XXXXXX";
    REQUIRE(mkdtemp(dir) != NULL);
    cg_tetmesh t;
    make(&t, cube5, 5);
    orient(&t);
    /* points that need all 17 digits */
    t.pos[3 * 6 + 0] = 1.0 / 3, t.pos[3 * 6 + 1] = 0.1 + 0.2, t.pos[3 * 6 + 2] = 1e-300 + 1;
    cg_error err = {0};
    REQUIRE(cg_tet_boundary_faces(&t, NULL, &t.faces, &t.nb, NULL, &err) == CG_OK);
    const char *names[] = {"a.vtu", "a.msh", "a.node", "b.ele"};
    for (int i = 0; i < 4; i++) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        CHECK(cg_tet_write_file(&t, path, CG_TETFMT_NONE, &err) == CG_OK);
        cg_tetmesh u;
        cg_result r = cg_tet_read_file(path, &u, &err);
        if (r != CG_OK) fprintf(stderr, "%s\n", err.msg);
        REQUIRE(r == CG_OK);
        CHECK(same(&t, &u));
        if (i > 0) { /* .msh and TetGen carry the boundary faces */
            CHECK_EQ(u.nb, 12);
            CHECK(u.faces && !memcmp(u.faces, t.faces, sizeof(uint32_t) * 3 * 12));
        }
        cg_tetmesh_free(&u);
    }
    /* the TetGen set is three files; no temporary file is left beside them */
    char cmd[512];
    snprintf(cmd, sizeof cmd, "test $(ls -A %s | wc -l) = 8 && test -e %s/a.face && test -e %s/b.node", dir, dir, dir);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    cg_tetmesh_free(&t);
}

/* A corrupt file: the reader fails with one line naming src (and the line). */
static void bad(cg_result (*rd)(const uint8_t *, size_t, const char *, cg_tetmesh *, cg_error *), const char *text,
                const char *want) {
    cg_tetmesh t;
    cg_error err = {0};
    cg_result r = rd((const uint8_t *)text, strlen(text), "x.in", &t, &err);
    CHECK(r != CG_OK);
    CHECK(t.np == 0 && t.nt == 0 && t.pos == NULL);
    CHECK(strncmp(err.msg, "x.in: ", 6) == 0);
    CHECK(strchr(err.msg, '\n') == NULL);
    if (!strstr(err.msg, want)) {
        fprintf(stderr, "message '%s' lacks '%s'\n", err.msg, want);
        CHECK(0);
    }
}

static cg_result rd_tg(const uint8_t *b, size_t n, const char *src, cg_tetmesh *t, cg_error *err) {
    /* the text is "NODE|ELE" */
    const char *s = (const char *)b, *bar = strchr(s, '|');
    return cg_tet_read_tetgen(b, (size_t)(bar - s), src, (const uint8_t *)bar + 1, n - (size_t)(bar - s) - 1, src,
                              NULL, 0, NULL, t, err);
}

static void test_corrupt(void) {
    const char *vtu_head = "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">"
                           "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    char buf[2048];
    snprintf(buf, sizeof buf, "%s0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points><Cells>"
             "<DataArray Name=\"connectivity\" format=\"ascii\">0 1 2 7</DataArray>"
             "<DataArray Name=\"offsets\" format=\"ascii\">4</DataArray>"
             "<DataArray Name=\"types\" format=\"ascii\">10</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>", vtu_head);
    bad(cg_tet_read_vtu, buf, "point 7 out of range");
    snprintf(buf, sizeof buf, "%s0 0 0 1 0 0 0 1 0 0 0</DataArray></Points><Cells></Cells>", vtu_head);
    bad(cg_tet_read_vtu, buf, "line 2: point coordinate expected");
    snprintf(buf, sizeof buf, "%s0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points><Cells>"
             "<DataArray Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>"
             "<DataArray Name=\"offsets\" format=\"ascii\">4</DataArray>"
             "<DataArray Name=\"types\" format=\"ascii\">12</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>", vtu_head);
    bad(cg_tet_read_vtu, buf, "VTK type 12");
    bad(cg_tet_read_vtu, "<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"99999999\" NumberOfCells=\"1\">",
        "cannot fit");
    bad(cg_tet_read_vtu, "hello", "not a VTK XML file");
    /* Gmsh */
    const char *msh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                      "$EndNodes\n$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 9\n$EndElements\n";
    bad(cg_tet_read_msh, msh, "line 19: element 1 names node 9");
    bad(cg_tet_read_msh, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n", "version '2.2'");
    bad(cg_tet_read_msh, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1000000 1 1000000\n", "do not fit");
    bad(cg_tet_read_msh, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 x\n0 1 0\n0 0 1\n$EndNodes\n",
        "line 12: node coordinate expected, found 'x'");
    /* TetGen */
    bad(rd_tg, "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n|1 4 0\n0 0 1 2 4\n", "line 2: tet 0 has point 4 out of range");
    bad(rd_tg, "4 3 0 0\n0 0 0 0\n1 1 0 0\n3 0 1 0\n3 0 0 1\n|1 4 0\n0 0 1 2 3\n", "line 4: record 3 where 2 was expected");
    bad(rd_tg, "4000000 3 0 0\n0 0 0 0\n|1 4 0\n0 0 1 2 3\n", "cannot fit");
    bad(rd_tg, "4 2 0 0\n|", "dimension 2");
    bad(rd_tg, "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n|1 4 0\n0 0 1 2 2\n", "repeats point 2");
    /* and a good one, numbered from 1 with comments, reads */
    const char *ok = "# c\n4 3 0 1\n1 0 0 0 1\n2 1 0 0 1\n3 0 1 0 1\n4 0 0 1 1\n|1 4 0\n1 1 2 3 4 # tet\n";
    cg_tetmesh t;
    cg_error err = {0};
    CHECK(rd_tg((const uint8_t *)ok, strlen(ok), "ok", &t, &err) == CG_OK);
    CHECK(t.nt == 1 && t.tets[3] == 3 && cg_tet_volume6(&t, 0) > 0);
    cg_tetmesh_free(&t);
}

int main(void) {
    RUN(test_cube5);
    RUN(test_cube6);
    RUN(test_keep_inside);
    RUN(test_surface);
    RUN(test_roundtrip);
    RUN(test_corrupt);
    return TEST_RESULT();
}
