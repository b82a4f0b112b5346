/* test_report.c - cg_report on tiny fixtures (one per defect) and on the
 * corpus against the independently measured MANIFEST.metrics.json values. */
#include "cg_io.h"
#include "cg_report.h"
#include "test.h"

#include <time.h>

/* Build a mesh from flat arrays into m (zeroed or holding a mesh, which is
 * freed); sizes NULL = all triangles. */
static void make(cg_mesh *m, const float *pos, uint32_t nv, const uint32_t *idx, const uint32_t *sizes,
                 uint32_t nf) {
    uint32_t nc = 0;
    for (uint32_t f = 0; f < nf; f++) nc += sizes ? sizes[f] : 3;
    cg_error err;
    if (cg_mesh_alloc(m, nv, 0, nf, nc, sizes != NULL, &err) != CG_OK) abort();
    memcpy(m->pos, pos, (size_t)nv * 3 * sizeof(float));
    memcpy(m->corners, idx, (size_t)nc * sizeof(uint32_t));
    if (sizes)
        for (uint32_t f = 0; f < nf; f++) m->offsets[f + 1] = m->offsets[f] + sizes[f];
}

static int report(const cg_mesh *m, cg_report *r, int keep) {
    cg_report_options o = {keep, 0, 0};
    cg_error err = {0};
    cg_result res = cg_report_compute(m, &o, r, &err);
    if (res != CG_OK) fprintf(stderr, "report: %s\n", err.msg);
    return res == CG_OK;
}

static const float tet_pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static const uint32_t tet_idx[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

static void test_tetrahedron(void) {
    cg_mesh m = {0};
    cg_report r;
    make(&m, tet_pos, 4, tet_idx, NULL, 4);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.vertices, 4);
    CHECK_EQ(r.faces, 4);
    CHECK_EQ(r.triangles, 4);
    CHECK_EQ(r.corners, 12);
    CHECK_EQ(r.welded_vertices, 4);
    CHECK_EQ(r.edges, 6);
    CHECK_EQ(r.boundary_edges, 0);
    CHECK_EQ(r.boundary_loops, 0);
    CHECK_EQ(r.nonmanifold_edges, 0);
    CHECK_EQ(r.nonmanifold_vertices, 0);
    CHECK_EQ(r.orientation_conflicts, 0);
    CHECK_EQ(r.degenerate_faces, 0);
    CHECK_EQ(r.duplicate_faces, 0);
    CHECK_EQ(r.components, 1);
    CHECK_EQ(r.closed_components, 1);
    CHECK_EQ(r.euler, 2);
    CHECK_EQ(r.genus, 0);
    CHECK(r.closed && r.oriented && r.manifold);
    CHECK_NEAR(r.volume, 1.0 / 6.0, 1e-12);
    CHECK_NEAR(r.area, 1.5 + sqrt(3.0) / 2, 1e-6);
    CHECK_NEAR(r.bbox_max[2], 1.0, 0);
    CHECK(!cg_report_has_defects(&r));
    /* kept lists exist even when empty */
    CHECK(r.boundary_edge_list.idx != NULL && r.boundary_edge_list.n == 0);
    cg_report_free(&r);

    /* one face flipped: its 3 edges conflict */
    uint32_t idx[12];
    memcpy(idx, tet_idx, sizeof idx);
    idx[1] = 1; idx[2] = 2;
    make(&m, tet_pos, 4, idx, NULL, 4);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.orientation_conflicts, 3);
    CHECK_EQ(r.orientation_conflict_list.n, 3);
    CHECK(!r.oriented);
    CHECK(r.closed && r.manifold);
    CHECK_EQ(r.genus, 0);
    CHECK(cg_report_has_defects(&r));
    cg_report_free(&r);
    cg_mesh_free(&m);
}

/* Inside-out tetrahedron: closed, oriented, negative volume. */
/* A NaN vertex is counted and is a defect; it does not switch off the
 * zero-area test of the finite faces (the threshold comes from their box). */
static void test_nonfinite(void) {
    static const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, NAN, 0, 0, 2, 0, 0};
    /* the tetrahedron, a face through the NaN vertex, a zero-area sliver 0-1-5 */
    static const uint32_t idx[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 4, 1, 2, 0, 1, 5};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 6, idx, NULL, 6);
    REQUIRE(report(&m, &r, 0));
    CHECK_EQ(r.nonfinite_vertices, 1);
    CHECK_EQ(r.zero_area_faces, 1);
    CHECK(cg_report_has_defects(&r));
    CHECK(isnan(r.bbox_min[0]));
    cg_report_free(&r);
    cg_mesh_free(&m);
    make(&m, tet_pos, 4, tet_idx, NULL, 4);
    REQUIRE(report(&m, &r, 0));
    CHECK_EQ(r.nonfinite_vertices, 0);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_inside_out(void) {
    uint32_t idx[12];
    for (int f = 0; f < 4; f++) {
        idx[3 * f] = tet_idx[3 * f];
        idx[3 * f + 1] = tet_idx[3 * f + 2];
        idx[3 * f + 2] = tet_idx[3 * f + 1];
    }
    cg_mesh m = {0};
    cg_report r;
    make(&m, tet_pos, 4, idx, NULL, 4);
    REQUIRE(report(&m, &r, 0));
    CHECK(r.closed && r.oriented);
    CHECK_NEAR(r.volume, -1.0 / 6.0, 1e-12);
    CHECK(cg_report_has_defects(&r));
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static const float cube_pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
/* outward quads: bottom, top, front, right, back, left */
static const uint32_t cube_quads[] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};

static void test_open_cube(void) {
    const uint32_t sizes[6] = {4, 4, 4, 4, 4, 4};
    cg_mesh m = {0};
    cg_report r;
    make(&m, cube_pos, 8, cube_quads, sizes, 6);
    REQUIRE(report(&m, &r, 0));
    CHECK_EQ(r.triangles, 12);
    CHECK_EQ(r.edges, 18); /* 12 cube edges + 6 fan diagonals */
    CHECK_EQ(r.euler, 2);
    CHECK(r.closed && r.oriented && r.manifold);
    CHECK_NEAR(r.volume, 1.0, 1e-12);
    CHECK_NEAR(r.area, 6.0, 1e-12);
    cg_report_free(&r);
    cg_mesh_free(&m);

    /* top face missing: one hole of 4 edges */
    const uint32_t quads[] = {0, 3, 2, 1, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
    make(&m, cube_pos, 8, quads, sizes, 5);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.faces, 5);
    CHECK_EQ(r.triangles, 10);
    CHECK_EQ(r.edges, 17);
    CHECK_EQ(r.boundary_edges, 4);
    CHECK_EQ(r.boundary_loops, 1);
    CHECK_EQ(r.euler, 1);
    CHECK_EQ(r.components, 1);
    CHECK_EQ(r.closed_components, 0);
    CHECK_EQ(r.genus, -1);
    CHECK(!r.closed && r.manifold && r.oriented);
    REQUIRE(r.boundary_edge_list.n == 4);
    /* boundary edges follow the faces' direction: each vertex starts one */
    int starts[8] = {0};
    for (uint32_t i = 0; i < 4; i++) starts[r.boundary_edge_list.idx[2 * i]]++;
    CHECK(starts[4] == 1 && starts[5] == 1 && starts[6] == 1 && starts[7] == 1);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

/* A cube with an attribute seam: every corner its own vertex (24), welded
 * back to 8 positions, so closed. */
static void test_split_cube(void) {
    float pos[72];
    uint32_t idx[24], sizes[6] = {4, 4, 4, 4, 4, 4};
    for (int c = 0; c < 24; c++) {
        memcpy(pos + 3 * c, cube_pos + 3 * cube_quads[c], 3 * sizeof(float));
        idx[c] = c;
    }
    pos[2] = -0.0f; /* -0 welds with +0 */
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 24, idx, sizes, 6);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.welded_vertices, 8);
    CHECK_EQ(r.duplicate_vertices, 16);
    CHECK_EQ(r.duplicate_vertex_list.n, 16);
    CHECK_EQ(r.boundary_edges, 0);
    CHECK_EQ(r.euler, 2);
    CHECK_EQ(r.genus, 0);
    CHECK(r.closed && r.oriented && r.manifold);
    CHECK(!cg_report_has_defects(&r)); /* seams are not defects */
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_joined_tetrahedra(void) {
    /* two tetrahedra glued on face 0 1 2, which both keep */
    const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1};
    const uint32_t idx[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 1, 2, 0, 4, 1, 0, 2, 4, 1, 4, 2};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 5, idx, NULL, 8);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.edges, 9);
    CHECK_EQ(r.nonmanifold_edges, 3);
    CHECK_EQ(r.nonmanifold_vertices, 0); /* vertices on NM edges are not counted */
    CHECK_EQ(r.duplicate_faces, 1);
    REQUIRE(r.duplicate_face_list.n == 1);
    CHECK_EQ(r.duplicate_face_list.idx[0], 4);
    CHECK_EQ(r.components, 1);
    CHECK_EQ(r.euler, 4);
    CHECK_EQ(r.genus, -1);
    CHECK(!r.closed && !r.manifold && !r.oriented);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_bowtie(void) {
    /* two triangles sharing only vertex 0 */
    const float pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0};
    const uint32_t idx[] = {0, 1, 2, 0, 3, 4};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 5, idx, NULL, 2);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.nonmanifold_vertices, 1);
    REQUIRE(r.nonmanifold_vertex_list.n == 1);
    CHECK_EQ(r.nonmanifold_vertex_list.idx[0], 0);
    CHECK_EQ(r.components, 2);
    CHECK_EQ(r.boundary_edges, 6);
    CHECK_EQ(r.euler, 1);
    CHECK(!r.manifold);
    cg_report_free(&r);

    /* two closed tetrahedra touching at a vertex: pinched, yet each
     * component is a closed manifold of genus 0 */
    const float p2[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
    const uint32_t i2[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6};
    make(&m, p2, 7, i2, NULL, 8);
    REQUIRE(report(&m, &r, 0));
    CHECK_EQ(r.nonmanifold_vertices, 1);
    CHECK_EQ(r.components, 2);
    CHECK_EQ(r.closed_components, 2);
    CHECK_EQ(r.genus, 0);
    CHECK_EQ(r.euler, 7 - 12 + 8);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_soup_and_degenerate(void) {
    /* three separate triangles, one of them twice (STL-style, unshared) */
    const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0,
                         9, 0, 0, 10, 0, 0, 9, 1, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0,
                         7, 7, 7};
    const uint32_t idx[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 13, idx, NULL, 4);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.welded_vertices, 10);
    CHECK_EQ(r.duplicate_vertices, 3);
    CHECK_EQ(r.unreferenced_vertices, 1);
    REQUIRE(r.unreferenced_vertex_list.n == 1);
    CHECK_EQ(r.unreferenced_vertex_list.idx[0], 12);
    CHECK_EQ(r.duplicate_faces, 1);
    CHECK_EQ(r.components, 3);
    CHECK_EQ(r.boundary_edges, 6);   /* the doubled triangle's edges have 2 faces */
    CHECK_EQ(r.boundary_loops, 2);
    CHECK_EQ(r.orientation_conflicts, 3); /* 0 1 2 and 1 2 0 run the same way */
    cg_report_free(&r);
    cg_mesh_free(&m);

    /* a repeated index after the weld and a zero-area (collinear) triangle */
    const float p2[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0};
    const uint32_t i2[] = {0, 1, 2, 0, 1, 3, 1, 4, 5};
    make(&m, p2, 6, i2, NULL, 3);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.repeated_index_faces, 1);
    CHECK_EQ(r.zero_area_faces, 1);
    CHECK_EQ(r.degenerate_faces, 2);
    REQUIRE(r.degenerate_face_list.n == 2);
    CHECK_EQ(r.degenerate_face_list.idx[0], 1);
    CHECK_EQ(r.degenerate_face_list.idx[1], 2);
    /* the repeated-index face takes no part: V 5, E 6, F 2 */
    CHECK_EQ(r.edges, 6);
    CHECK_EQ(r.euler, 1);
    CHECK_EQ(r.components, 2);
    CHECK_EQ(r.nonmanifold_vertices, 1); /* the two triangles meet at vertex 1 */
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_torus(void) {
    enum { N = 12, M = 8 };
    float pos[N * M * 3];
    uint32_t idx[N * M * 6];
    for (int i = 0; i < N; i++)
        for (int j = 0; j < M; j++) {
            double u = 2 * M_PI * i / N, v = 2 * M_PI * j / M;
            float *p = pos + 3 * (i * M + j);
            p[0] = (float)((2 + cos(v)) * cos(u));
            p[1] = (float)((2 + cos(v)) * sin(u));
            p[2] = (float)sin(v);
        }
    int k = 0;
    for (int i = 0; i < N; i++)
        for (int j = 0; j < M; j++) {
            uint32_t a = i * M + j, b = ((i + 1) % N) * M + j, c = ((i + 1) % N) * M + (j + 1) % M,
                     d = i * M + (j + 1) % M;
            idx[k++] = a; idx[k++] = b; idx[k++] = c;
            idx[k++] = a; idx[k++] = c; idx[k++] = d;
        }
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, N * M, idx, NULL, 2 * N * M);
    REQUIRE(report(&m, &r, 0));
    CHECK_EQ(r.euler, 0);
    CHECK_EQ(r.genus, 1);
    CHECK(r.closed && r.oriented && r.manifold);
    CHECK(r.volume > 0);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

/* A polygon that visits vertices twice is fan-triangulated first, as the
 * corpus measurements do (cf. formats/obj/assimp_concave_polygon.obj). */
static void test_polygon_fan(void) {
    /* hexagon 0 1 2 3 1 4: vertex 1 appears twice */
    const float pos[] = {0, 0, 0, 1, 0, 0, 2, 0.5f, 0, 2, 1.5f, 0, 0.5f, 2, 0};
    const uint32_t idx[] = {0, 1, 2, 3, 1, 4};
    const uint32_t sizes[] = {6};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 5, idx, sizes, 1);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.faces, 1);
    CHECK_EQ(r.triangles, 4);
    /* fan: 0 1 2, 0 2 3, 0 3 1, 0 1 4 */
    CHECK_EQ(r.repeated_index_faces, 0);
    CHECK_EQ(r.edges, 8);
    CHECK_EQ(r.nonmanifold_edges, 1); /* 0-1: three fan triangles */
    CHECK_EQ(r.euler, 5 - 8 + 4);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

static void test_empty_and_invalid(void) {
    cg_mesh m = {0};
    cg_report r;
    cg_mesh_init(&m);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.faces, 0);
    CHECK_EQ(r.components, 0);
    CHECK_EQ(r.euler, 0);
    CHECK_EQ(r.genus, -1);
    CHECK(!cg_report_has_defects(&r));
    cg_report_free(&r);

    make(&m, tet_pos, 4, tet_idx, NULL, 4);
    m.corners[5] = 9;
    cg_error err = {0};
    CHECK(cg_report_compute(&m, NULL, &r, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "out of range") != NULL);
    cg_mesh_free(&m);
}

static void test_json(void) {
    const float pos[] = {INFINITY, NAN, 0, 1, 0, 0, 0, 1, 0};
    const uint32_t idx[] = {0, 1, 2};
    cg_mesh m = {0};
    cg_report r;
    make(&m, pos, 3, idx, NULL, 1);
    REQUIRE(report(&m, &r, 1));
    CHECK_EQ(r.boundary_edges, 3);
    CHECK_EQ(r.boundary_loops, 1);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    REQUIRE(f != NULL);
    cg_report_print_json(&r, "a \"quoted\"\\name.obj", f);
    fclose(f);
    CHECK(strstr(buf, "\"schema\": \"cg.report/1\"") != NULL);
    CHECK(strstr(buf, "\"source\": \"a \\\"quoted\\\"\\\\name.obj\"") != NULL);
    CHECK(strstr(buf, "\"volume\": null") != NULL);
    CHECK(strstr(buf, "\"boundary_edges\": 3") != NULL);
    CHECK(strstr(buf, "\"defects\": {") != NULL);
    CHECK(strstr(buf, "nan") == NULL && strstr(buf, "inf") == NULL);
    free(buf);
    buf = NULL;
    f = open_memstream(&buf, &len);
    REQUIRE(f != NULL);
    cg_report_print_text(&r, "t.obj", 1, f);
    cg_report_print_text(&r, "t.obj", 0, f);
    fclose(f);
    CHECK(strstr(buf, "3 boundary edges in 1 loops") != NULL);
    CHECK(strstr(buf, "non-manifold edges") != NULL);
    free(buf);
    cg_report_free(&r);
    cg_mesh_free(&m);
}

/* Corpus files against MANIFEST.metrics.json (independently measured:
 * welded = vertices - duplicate_position_vertices, which does not depend on
 * how a reader splits or merges vertices).  Genus is ours, checked against
 * the Euler characteristics MANIFEST.md quotes for the closed ones. */
typedef struct expect {
    const char *file;
    long welded, faces, triangles, edges, boundary, loops, nm_edges, nm_vertices, conflicts;
    long repeated, zero_area, dup_faces, unreferenced, components, euler, genus;
    double volume;
} expect;

static const expect corpus[] = {
    {"large/stanford_dragon_vrip.ply", 435545, 871414, 871414, 1306959, 0, 0, 0, 0, 0, 108, 166, 0, 0, 1, -108, 55, 0.0004782809214912479},
    {"scans/stanford_bunny_bun_zipper.ply", 35947, 69451, 69451, 104288, 223, 5, 0, 0, 0, 0, 0, 0, 1113, 1, -3, -1, 0.0007700565241248461},
    {"scans/cgal_elephant.off", 2775, 5558, 5558, 8337, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, -4, 3, 0.04620123472608186},
    {"scans/dragon_vrip_res4.ply", 5205, 11102, 11102, 15796, 0, 0, 803, 4, 0, 0, 0, 502, 2, 5, 509, 0, 0.0004692883789246971},
    {"scans/horse.ply", 48485, 96966, 96966, 145449, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 0, -0.00026341827700552883},
    {"scans/spot_quadrangulated.obj", 2930, 2928, 5856, 8784, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 0, 0.7178865104706514},
    {"broken/trimesh_bunny.ply", 8171, 16301, 16301, 24363, 123, 5, 150, 0, 0, 0, 0, 87, 25, 1, 84, -1, 0.0007688513824830242},
    {"broken/trimesh_soup.stl", 300, 100, 100, 300, 300, 100, 0, 0, 0, 0, 0, 0, 0, 100, 100, -1, -0.04861744712323864},
    {"broken/trimesh_multibody.stl", 20, 32, 32, 48, 0, 0, 0, 0, 12, 0, 0, 0, 0, 2, 4, 0, 0.003697747280473593},
    {"broken/trimesh_angle_block.STL", 398, 704, 704, 1139, 166, 4, 0, 33, 0, 0, 0, 0, 0, 1, -37, -1, 1.145522542530532},
    {"broken/trimesh_cycloidal.ply", 21384, 43368, 43368, 64810, 0, 0, 242, 26, 0, 0, 0, 0, 0, 112, -58, 78, 1.865640753050717},
    {"broken/trimesh_joined_tetrahedra.obj", 5, 8, 8, 9, 0, 0, 3, 0, 0, 0, 0, 1, 0, 1, 4, -1, 0.8660254},
    {"broken/openscad_issue1580-back-to-back.stl", 6, 10, 10, 13, 0, 0, 2, 0, 0, 0, 2, 1, 0, 1, 3, -1, 10.666666666666666},
    {"broken/cgal_elephant-with-holes.off", 2733, 4463, 4463, 7371, 1353, 106, 0, 65, 0, 0, 0, 0, 0, 1, -175, -1, 0.03829481995445743},
    {"broken/cgal_blobby-shuffled.off", 2027, 4050, 4050, 6075, 0, 0, 0, 0, 3069, 0, 0, 0, 0, 1, 2, 0, -6.123069706646409e-05},
    {"broken/cgal_degtri_sliding.off", 8, 8, 8, 15, 6, 1, 0, 0, 0, 0, 4, 0, 0, 1, 1, -1, 0.0},
    {"broken/igl_truck.obj", 2956, 4770, 4770, 7822, 1388, 144, 54, 53, 64, 0, 0, 0, 0, 59, -96, 3, -0.057544988819274535},
    {"broken/draco_test_nm.obj", 114, 170, 170, 270, 30, 3, 0, 2, 0, 0, 0, 0, 17, 1, -3, -1, 3.2106863837909274},
    {"formats/obj/rabbit.obj", 644, 678, 1252, 1878, 0, 0, 0, 0, 0, 0, 0, 0, 0, 9, 18, 0, 6.648506089242197},
    {"formats/obj/assimp_concave_polygon.obj", 64, 1, 64, 126, 63, 2, 2, 0, 0, 0, 0, 1, 0, 1, 2, -1, -0.09377973451040007},
    {"formats/off/cgal_mpi.off", 90, 52, 180, 270, 0, 0, 0, 0, 0, 0, 2, 0, 0, 1, 0, 1, 1971.062695723608},
    {"formats/off/cgal_P.off", 26, 25, 52, 78, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 9.25},
    {"formats/ply/camel_be.ply", 9770, 19536, 19536, 29304, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 0, 0.046755745201959804},
    {"more/scans/igl_fertility.off", 4494, 9000, 9000, 13500, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, -6, 4, 432186.0189683083},
    {"more/formats/obj/beast.obj", 32311, 32364, 64618, 96925, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 4, -1, 528357.3502120407},
    {"more/formats/obj/trimesh_capsule.obj", 5002, 10200, 10200, 15000, 0, 0, 0, 0, 0, 200, 0, 0, 0, 1, 2, 0, 7.3214314471408555},
    {"more/formats/stl/trimesh_torus.STL", 4350, 8700, 8700, 13050, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 4.9175473223140225},
    {"more/broken/draco_deg_faces.obj", 6, 4, 4, 7, 5, 1, 0, 0, 0, 1, 0, 0, 1, 1, 1, -1, -2.828200333333333e-07},
    {"more/broken/trimesh_chair_model.obj", 3158, 12756, 12756, 9527, 0, 0, 9518, 0, 0, 0, 0, 6382, 0, 3, 6387, -1, -8.828553823152635e-19},
};

static double now_ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof corpus / sizeof *corpus; i++) {
        const expect *x = &corpus[i];
        const char *path = t_data(x->file);
        if (!path) { NOTE_SKIP_DATA(x->file); continue; }
        cg_mesh m;
        cg_error err = {0};
        cg_mesh_init(&m);
        if (cg_read_file(path, NULL, &m, &err) != CG_OK) {
            fprintf(stderr, "%s: %s\n", x->file, err.msg);
            CHECK(!"corpus file unreadable");
            continue;
        }
        cg_report r;
        double t0 = now_ms();
        int ok = report(&m, &r, 1);
        double ms = now_ms() - t0;
        if (m.nf > 100000) fprintf(stderr, "   %s: %u faces in %.0f ms\n", x->file, m.nf, ms);
        CHECK(ok);
        if (!ok) { cg_mesh_free(&m); continue; }
        int fails = t_fail;
        CHECK_EQ(r.welded_vertices, x->welded);
        CHECK_EQ(r.faces, x->faces);
        CHECK_EQ(r.triangles, x->triangles);
        CHECK_EQ(r.edges, x->edges);
        CHECK_EQ(r.boundary_edges, x->boundary);
        CHECK_EQ(r.boundary_loops, x->loops);
        CHECK_EQ(r.nonmanifold_edges, x->nm_edges);
        CHECK_EQ(r.nonmanifold_vertices, x->nm_vertices);
        CHECK_EQ(r.orientation_conflicts, x->conflicts);
        CHECK_EQ(r.repeated_index_faces, x->repeated);
        CHECK_EQ(r.zero_area_faces, x->zero_area);
        CHECK_EQ(r.duplicate_faces, x->dup_faces);
        CHECK_EQ(r.unreferenced_vertices, x->unreferenced);
        CHECK_EQ(r.components, x->components);
        CHECK_EQ(r.euler, x->euler);
        CHECK_EQ(r.genus, x->genus);
        /* the oracle parsed text to float64, cg stores float32: with the
         * cancellation of flipped faces the volumes differ at ~1e-6 */
        if (isnan(x->volume)) CHECK(isnan(r.volume));
        else CHECK_NEAR(r.volume, x->volume, 1e-5 * fabs(x->volume) + 1e-15);
        /* the kept lists agree with the counts */
        CHECK_EQ(r.boundary_edge_list.n, r.boundary_edges);
        CHECK_EQ(r.nonmanifold_edge_list.n, r.nonmanifold_edges);
        CHECK_EQ(r.orientation_conflict_list.n, r.orientation_conflicts);
        CHECK_EQ(r.nonmanifold_vertex_list.n, r.nonmanifold_vertices);
        CHECK_EQ(r.degenerate_face_list.n, r.degenerate_faces);
        CHECK_EQ(r.duplicate_face_list.n, r.duplicate_faces);
        CHECK_EQ(r.unreferenced_vertex_list.n, r.unreferenced_vertices);
        CHECK_EQ(r.duplicate_vertex_list.n, r.duplicate_vertices);
        if (t_fail != fails) fprintf(stderr, "   ^ in %s\n", x->file);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
}

int main(void) {
    RUN(test_tetrahedron);
    RUN(test_nonfinite);
    RUN(test_inside_out);
    RUN(test_open_cube);
    RUN(test_split_cube);
    RUN(test_joined_tetrahedra);
    RUN(test_bowtie);
    RUN(test_soup_and_degenerate);
    RUN(test_torus);
    RUN(test_polygon_fan);
    RUN(test_empty_and_invalid);
    RUN(test_json);
    RUN(test_corpus);
    return TEST_RESULT();
}
