/* test_openmesh_oracle.c - three votes on corpus meshes: our readers and
 * cg_report, OpenMesh's readers and half-edge counts (tests/oracle/openmesh/cg_openmesh.h),
 * and the numbers measured into MANIFEST.metrics.json.
 *
 * Checks, per mesh:
 *  - OpenMesh's reader and ours give the same faces, corner by corner, by
 *    position (ours may split vertices at attribute seams, so indices are
 *    compared through positions), and the same distinct positions;
 *  - positions agree to float exactness (a couple of ulps for text formats,
 *    where two parsers may round differently; bit-exact for binary);
 *  - OpenMesh's edges, boundary edges, boundary loops, components and Euler
 *    characteristic, built from our mesh, equal cg_report's and the
 *    manifest's (those two count edges on the fan triangulation of polygons,
 *    OpenMesh on the polygons: the difference is fan_diagonals).  The meshes are manifold, so OpenMesh must accept every face. */
#include "cg_io.h"
#include "cg_mesh.h"
#include "cg_openmesh.h"
#include "cg_report.h"
#include "test.h"

#include <stdint.h>

/* ---- MANIFEST.metrics.json: just enough JSON to pull one number ---------- */

static char *g_manifest; /* read once in main, freed at the end */

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0) { fclose(f); return NULL; }
    long n = ftell(f);
    if (n < 0 || fseek(f, 0, SEEK_SET) != 0) { fclose(f); return NULL; }
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* The value of "key" inside the entry whose "file" is rel; 1 when found. */
static int manifest_num(const char *rel, const char *key, double *out) {
    if (!g_manifest) return 0;
    char pat[512];
    snprintf(pat, sizeof pat, "\"file\": \"%s\"", rel);
    const char *e = strstr(g_manifest, pat);
    if (!e) return 0;
    const char *end = strstr(e + 1, "\"file\":");
    snprintf(pat, sizeof pat, "\"%s\":", key);
    const char *k = strstr(e, pat);
    if (!k || (end && k > end)) return 0;
    char *stop;
    double v = strtod(k + strlen(pat), &stop);
    if (stop == k + strlen(pat)) return 0; /* not a number (e.g. an object) */
    *out = v;
    return 1;
}

/* ---- comparisons ----------------------------------------------------------- */

static int same_pos(const float *a, const float *b, int exact, uint32_t *inexact) {
    int bit = 1;
    for (int i = 0; i < 3; i++) {
        if (a[i] == b[i]) continue;
        bit = 0;
        if (exact) return 0;
        /* two correctly rounding parsers agree; allow 2 ulps for those that don't */
        double tol = 2.0 * fabs((double)a[i]) * 1.1920929e-7 + 1e-38;
        if (fabs((double)a[i] - (double)b[i]) > tol) return 0;
    }
    if (!bit) (*inexact)++;
    return 1;
}

/* Face f of a equals face g of b by corner positions, up to a cyclic shift. */
static int same_face(const cg_mesh *a, uint32_t f, const cg_mesh *b, uint32_t g, int exact,
                     uint32_t *inexact) {
    uint32_t k = cg_mesh_face_size(a, f);
    if (k != cg_mesh_face_size(b, g)) return 0;
    const uint32_t *fa = cg_mesh_face(a, f), *fb = cg_mesh_face(b, g);
    for (uint32_t s = 0; s < k; s++) {
        uint32_t cnt = 0, ok = 1;
        for (uint32_t i = 0; i < k && ok; i++)
            ok = same_pos(a->pos + 3 * (size_t)fa[i], b->pos + 3 * (size_t)fb[(i + s) % k], exact, &cnt);
        if (ok) { *inexact += cnt ? 1 : 0; return 1; }
    }
    return 0;
}

static uint32_t distinct_positions(const cg_mesh *m) {
    if (!m->nv) return 0;
    uint32_t *remap = malloc(sizeof *remap * m->nv);
    if (!remap) return 0;
    uint32_t n = cg_weld_exact(m->pos, m->nv, remap);
    free(remap);
    return n;
}

typedef struct {
    const char *rel;
    int binary;  /* positions must match bit for bit */
} corpus_mesh;

static void check_mesh(const corpus_mesh *cm) {
    NEED_DATA(path, cm->rel);
    fprintf(stderr, "   %s\n", cm->rel);

    cg_mesh ours, om;
    cg_error err = {0};
    cg_mesh_init(&ours);
    cg_mesh_init(&om);
    cg_result r = cg_read_file(path, NULL, &ours, &err);
    if (r != CG_OK) fprintf(stderr, "   cg_read_file: %s\n", err.msg);
    REQUIRE(r == CG_OK);
    r = cg_openmesh_read(path, &om, &err);
    if (r != CG_OK) fprintf(stderr, "   cg_openmesh_read: %s\n", err.msg);
    if (r != CG_OK) { cg_mesh_free(&ours); }
    REQUIRE(r == CG_OK);

    /* vote 1: counts -- ours, OpenMesh's, the manifest's */
    double mv = -1, mf = -1;
    CHECK(manifest_num(cm->rel, "vertices", &mv));
    CHECK(manifest_num(cm->rel, "faces", &mf));
    CHECK_EQ(ours.nf, om.nf);
    CHECK_EQ(ours.nf, (long long)mf);
    CHECK_EQ(om.nv, (long long)mv);
    CHECK_EQ(distinct_positions(&ours), distinct_positions(&om));
    if (ours.nv != om.nv)
        fprintf(stderr, "   note: ours has %u vertices, OpenMesh %u (attribute seams split)\n",
                ours.nv, om.nv);

    /* vote 2: the same faces, corner by corner, by position */
    uint32_t bad_faces = 0, inexact = 0;
    uint32_t nf = ours.nf < om.nf ? ours.nf : om.nf;
    for (uint32_t f = 0; f < nf; f++)
        if (!same_face(&ours, f, &om, f, cm->binary, &inexact)) {
            if (bad_faces < 3) fprintf(stderr, "   face %u differs\n", f);
            bad_faces++;
        }
    CHECK_EQ(bad_faces, 0);
    if (inexact) fprintf(stderr, "   note: %u faces matched within 2 ulp, not bit-exact\n", inexact);
    if (ours.nv == om.nv) { /* same vertex order: compare the arrays too */
        uint32_t bad = 0, ix = 0;
        for (uint32_t v = 0; v < ours.nv; v++)
            if (!same_pos(ours.pos + 3 * (size_t)v, om.pos + 3 * (size_t)v, cm->binary, &ix)) bad++;
        CHECK_EQ(bad, 0);
    }

    /* vote 3: topology -- OpenMesh's half-edge counts vs cg_report vs manifest */
    cg_openmesh_stats st, st_om;
    r = cg_openmesh_stats_compute(&ours, &st, &err);
    if (r != CG_OK) fprintf(stderr, "   cg_openmesh_stats: %s\n", err.msg);
    CHECK(r == CG_OK);
    r = cg_openmesh_stats_compute(&om, &st_om, &err);
    CHECK(r == CG_OK);
    cg_report rep;
    cg_report_options ropt = {0};
    memset(&rep, 0, sizeof rep);
    r = cg_report_compute(&ours, &ropt, &rep, &err);
    if (r != CG_OK) fprintf(stderr, "   cg_report_compute: %s\n", err.msg);
    CHECK(r == CG_OK);

    double me = -1, mbe = -1, mbl = -1, meu = -99999, mcc = -1;
    CHECK(manifest_num(cm->rel, "edges", &me));
    CHECK(manifest_num(cm->rel, "boundary_edges", &mbe));
    CHECK(manifest_num(cm->rel, "boundary_loops", &mbl));
    CHECK(manifest_num(cm->rel, "euler_characteristic", &meu));
    CHECK(manifest_num(cm->rel, "components_edge_connected", &mcc));

    CHECK_EQ(st.rejected_faces, 0);
    CHECK_EQ(st.repeated_faces, 0);
    CHECK_EQ(st.faces, ours.nf);
    CHECK_EQ(st.nonmanifold_vertices, 0);
    /* the manifest and cg_report count edges of the fan triangulation */
    CHECK_EQ(st.edges + st.fan_diagonals, (long long)me);
    CHECK_EQ(st.boundary_edges, (long long)mbe);
    CHECK_EQ(st.boundary_loops, (long long)mbl);
    CHECK_EQ(st.euler, (long long)meu);
    CHECK_EQ(st.components, (long long)mcc);
    /* OpenMesh on its own reading agrees with OpenMesh on ours */
    CHECK_EQ(st_om.edges, st.edges);
    CHECK_EQ(st_om.boundary_loops, st.boundary_loops);
    CHECK_EQ(st_om.euler, st.euler);
    /* cg_report agrees with OpenMesh */
    CHECK_EQ(rep.edges, st.edges + st.fan_diagonals);
    CHECK_EQ(rep.boundary_edges, st.boundary_edges);
    CHECK_EQ(rep.boundary_loops, st.boundary_loops);
    CHECK_EQ(rep.euler, st.euler);
    CHECK_EQ(rep.components, st.components);
    CHECK_EQ(rep.welded_vertices, st.welded_vertices);
    CHECK_EQ(rep.nonmanifold_edges, 0);

    cg_report_free(&rep);
    cg_mesh_free(&ours);
    cg_mesh_free(&om);
}

/* Meshes with holes and pinched vertices but no edge with more than two
 * faces, so OpenMesh accepts every face: topology only, from our reader.
 * Boundary loops differ by definition at pinched vertices (cg_openmesh.h). */
static void check_topology(const char *rel) {
    NEED_DATA(path, rel);
    fprintf(stderr, "   %s\n", rel);
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    cg_result r = cg_read_file(path, NULL, &m, &err);
    if (r != CG_OK) fprintf(stderr, "   cg_read_file: %s\n", err.msg);
    REQUIRE(r == CG_OK);
    cg_openmesh_stats st;
    cg_report rep;
    cg_report_options ropt = {0};
    memset(&rep, 0, sizeof rep);
    CHECK(cg_openmesh_stats_compute(&m, &st, &err) == CG_OK);
    CHECK(cg_report_compute(&m, &ropt, &rep, &err) == CG_OK);
    double me = -1, mbe = -1, mbl = -1, meu = -99999, mcc = -1, mnv = -1;
    CHECK(manifest_num(rel, "edges", &me));
    CHECK(manifest_num(rel, "boundary_edges", &mbe));
    CHECK(manifest_num(rel, "boundary_loops", &mbl));
    CHECK(manifest_num(rel, "euler_characteristic", &meu));
    CHECK(manifest_num(rel, "components_edge_connected", &mcc));
    CHECK(manifest_num(rel, "nonmanifold_vertices", &mnv));
    CHECK_EQ(st.rejected_faces, 0);
    CHECK_EQ(st.edges + st.fan_diagonals, (long long)me);
    CHECK_EQ(st.boundary_edges, (long long)mbe);
    CHECK_EQ(st.euler, (long long)meu);
    CHECK_EQ(st.components, (long long)mcc);
    CHECK_EQ(st.nonmanifold_vertices, (long long)mnv);
    CHECK(st.boundary_loops >= (uint64_t)mbl);
    if (st.nonmanifold_vertices == 0) CHECK_EQ(st.boundary_loops, (long long)mbl);
    CHECK_EQ(rep.edges, st.edges + st.fan_diagonals);
    CHECK_EQ(rep.boundary_edges, st.boundary_edges);
    CHECK_EQ(rep.boundary_loops, (long long)mbl);
    CHECK_EQ(rep.euler, st.euler);
    CHECK_EQ(rep.components, st.components);
    CHECK_EQ(rep.nonmanifold_vertices, st.nonmanifold_vertices);
    cg_report_free(&rep);
    cg_mesh_free(&m);
}

static const char *open_meshes[] = {
    "broken/assimp_sphereWithHole.stl",
    "broken/cgal_elephant-with-holes.off",
    "broken/trimesh_angle_block.STL",
    "broken/draco_test_nm.obj",
    "broken/cgal_blobby_3cc.off",
    "broken/cgal_mech-holes-shark.off",
    "broken/trimesh_featuretype.STL",
};

static void test_open_meshes(void) {
    for (size_t i = 0; i < sizeof open_meshes / sizeof open_meshes[0]; i++) check_topology(open_meshes[i]);
}

static const corpus_mesh meshes[] = {
    {"scans/cgal_elephant.off", 0},
    {"scans/bunny_npm_lowres.obj", 0},
    {"scans/stanford_bunny_bun_zipper.ply", 0},
    {"scans/horse.ply", 1},
    {"formats/ply/camel_be.ply", 1},
    {"scans/spot_quadrangulated.obj", 0},
    {"formats/off/cgal_mpi.off", 0},
    /* more closed manifolds, cheap to check */
    {"scans/spot_triangulated.obj", 0},
    {"scans/cgal_camel.off", 0},
    {"scans/cgal_fandisk.off", 0},
    {"scans/homer.obj", 0},
    {"scans/cheburashka.obj", 0},
};

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof meshes / sizeof meshes[0]; i++) check_mesh(&meshes[i]);
}

/* The bridge itself, independent of the readers: a closed tetrahedron, an
 * open quad strip, a bow-tie OpenMesh must refuse, and bad input. */
static void test_synthetic(void) {
    static const float tet_pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const uint32_t tet_tri[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    cg_mesh m;
    cg_error err = {0};
    cg_openmesh_stats st;
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 4, 0, 4, 12, 0, &err) == CG_OK);
    memcpy(m.pos, tet_pos, sizeof tet_pos);
    memcpy(m.corners, tet_tri, sizeof tet_tri);
    REQUIRE(cg_openmesh_stats_compute(&m, &st, &err) == CG_OK);
    CHECK_EQ(st.vertices, 4);
    CHECK_EQ(st.faces, 4);
    CHECK_EQ(st.edges, 6);
    CHECK_EQ(st.boundary_edges, 0);
    CHECK_EQ(st.boundary_loops, 0);
    CHECK_EQ(st.euler, 2);
    CHECK_EQ(st.components, 1);

    /* the same tetrahedron as an STL-like soup: 12 vertices, welded to 4 */
    cg_mesh soup;
    cg_mesh_init(&soup);
    REQUIRE(cg_mesh_alloc(&soup, 12, 0, 4, 12, 0, &err) == CG_OK);
    for (uint32_t c = 0; c < 12; c++) {
        memcpy(soup.pos + 3 * c, tet_pos + 3 * tet_tri[c], 3 * sizeof(float));
        soup.corners[c] = c;
    }
    REQUIRE(cg_openmesh_stats_compute(&soup, &st, &err) == CG_OK);
    CHECK_EQ(st.welded_vertices, 4);
    CHECK_EQ(st.vertices, 4);
    CHECK_EQ(st.edges, 6);
    CHECK_EQ(st.euler, 2);
    cg_mesh_free(&soup);

    /* two quads sharing an edge: one boundary loop of 6 edges, plus an
     * isolated vertex that must not count */
    static const float strip_pos[] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 9, 9, 9};
    static const uint32_t strip_idx[] = {0, 1, 4, 3, 1, 2, 5, 4};
    REQUIRE(cg_mesh_alloc(&m, 7, 0, 2, 8, 1, &err) == CG_OK);
    memcpy(m.pos, strip_pos, sizeof strip_pos);
    memcpy(m.corners, strip_idx, sizeof strip_idx);
    m.offsets[0] = 0; m.offsets[1] = 4; m.offsets[2] = 8;
    REQUIRE(cg_openmesh_stats_compute(&m, &st, &err) == CG_OK);
    CHECK_EQ(st.vertices, 6);
    CHECK_EQ(st.welded_vertices, 7);
    CHECK_EQ(st.faces, 2);
    CHECK_EQ(st.edges, 7);
    CHECK_EQ(st.boundary_edges, 6);
    CHECK_EQ(st.boundary_loops, 1);
    CHECK_EQ(st.fan_diagonals, 2);
    CHECK_EQ(st.euler, 1);

    /* three triangles on one edge: OpenMesh refuses the third (complex edge);
     * a face with a repeated vertex is skipped before OpenMesh sees it */
    static const float fin_pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
    static const uint32_t fin_tri[] = {0, 1, 2, 1, 0, 3, 0, 1, 4, 0, 0, 2};
    REQUIRE(cg_mesh_alloc(&m, 5, 0, 4, 12, 0, &err) == CG_OK);
    memcpy(m.pos, fin_pos, sizeof fin_pos);
    memcpy(m.corners, fin_tri, sizeof fin_tri);
    REQUIRE(cg_openmesh_stats_compute(&m, &st, &err) == CG_OK);
    CHECK_EQ(st.input_faces, 4);
    CHECK_EQ(st.faces, 2);
    CHECK_EQ(st.rejected_faces, 1);
    CHECK_EQ(st.repeated_faces, 1);
    CHECK_EQ(st.vertices, 4); /* vertex 4 was only in the refused face */

    /* out-of-range index: an error, not a crash */
    m.corners[5] = 99;
    CHECK(cg_openmesh_stats_compute(&m, &st, &err) != CG_OK);
    CHECK(err.msg[0] != 0);
    cg_mesh_free(&m);

    /* reader errors come back as cg errors */
    cg_mesh out;
    cg_mesh_init(&out);
    CHECK(cg_openmesh_read("/nonexistent/x.ply", &out, &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "/nonexistent/x.ply") != NULL);
    CHECK_EQ(out.nv, 0);
    CHECK(cg_openmesh_version()[0] != 0);
}

int main(void) {
    const char *mp = t_data("MANIFEST.metrics.json");
    if (mp) g_manifest = slurp(mp);
    RUN(test_synthetic);
    if (g_manifest) {
        RUN(test_corpus);
        RUN(test_open_meshes);
    } else NOTE_SKIP_DATA("MANIFEST.metrics.json (corpus checks)");
    free(g_manifest);
    return TEST_RESULT();
}
