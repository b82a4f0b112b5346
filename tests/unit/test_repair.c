/* test_repair.c - cg_repair on the real broken assets of the corpus: the
 * output must be a manifold, consistently oriented, without degenerate
 * faces; closed and outward where the input was nearly closed; volume close
 * to the clean reference; attributes kept. */
#include "test.h"

#include "cg_bvh.h"
#include "cg_geom.h"
#include "cg_io.h"
#include "cg_repair.h"
#include "cg_report.h"

/* the corpus file rel: 1 read; 0 absent (skip recorded) or unreadable (failure recorded) */
static int load(const char *rel, cg_mesh *m) { return T_LOAD(rel, m); }

/* Surface area measured here, not by the code under test: each face's
 * vector area (Newell's formula, so polygons count too), in double, from
 * the raw arrays; degenerate faces add zero. */
static double own_area(const cg_mesh *m) {
    double a = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t b = m->offsets ? m->offsets[f] : 3 * f, e = m->offsets ? m->offsets[f + 1] : 3 * f + 3;
        double n[3] = {0, 0, 0};
        for (uint32_t i = b; i < e; i++) {
            const float *p = m->pos + 3 * (size_t)m->corners[i];
            const float *q = m->pos + 3 * (size_t)m->corners[i + 1 < e ? i + 1 : b];
            n[0] += ((double)p[1] - q[1]) * ((double)p[2] + q[2]);
            n[1] += ((double)p[2] - q[2]) * ((double)p[0] + q[0]);
            n[2] += ((double)p[0] - q[0]) * ((double)p[1] + q[1]);
        }
        double x = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (x == x) a += x; /* non-finite positions (dropped by the repair) add nothing */
    }
    return a;
}

/* Repair rel with default options; r gets the report of the result and
 * area[0], area[1] (when given) the input's and the result's own_area. */
static int repair_areas(const char *rel, cg_report *r, cg_repair_log *lg, double *area) {
    cg_mesh m;
    cg_error err = {0};
    if (!load(rel, &m)) return 0;
    if (area) area[0] = own_area(&m);
    cg_result rc = cg_repair(&m, NULL, lg, &err);
    if (rc != CG_OK) fprintf(stderr, "   %s: %s\n", rel, err.msg);
    CHECK(rc == CG_OK);
    CHECK(cg_mesh_is_triangles(&m));
    if (area) area[1] = own_area(&m);
    cg_report_options ro = {0};
    CHECK(cg_report_compute(&m, &ro, r, &err) == CG_OK);
    cg_mesh_free(&m);
    return rc == CG_OK;
}
static int repair(const char *rel, cg_report *r, cg_repair_log *lg) { return repair_areas(rel, r, lg, NULL); }

/* Every broken asset cg can read.  Assets that cannot become a manifold
 * without defects are listed with the reason. */
static const char *assets[] = {
    "broken/admesh_block_fill-holes-bad.stl", "broken/admesh_block_nearby-bad.stl",
    "broken/admesh_block_normal-directions-bad.stl", "broken/admesh_block_remove-unconnected-bad.stl",
    "broken/admesh_hourglass.stl", "broken/assimp_Spider_binary.stl", "broken/assimp_regr01.obj",
    "broken/assimp_sphereWithHole.stl", "broken/cgal_blobby-shuffled.off", "broken/cgal_blobby_3cc.off",
    "broken/cgal_cube-shuffled.off", "broken/cgal_degtri_sliding.off", "broken/cgal_elephant-with-holes.off",
    "broken/cgal_mech-holes-shark.off", "broken/draco_non_manifold_wrap.obj", "broken/draco_test_nm.obj",
    "broken/dragon_vrip_res3.ply", "broken/igl_truck.obj", "broken/openscad_bad-stl-tardis.stl",
    "broken/openscad_issue1580-back-to-back.stl", "broken/openscad_toomanyvertices.stl",
    "broken/trimesh_angle_block.STL", "broken/trimesh_bunny.ply", "broken/trimesh_cycloidal.ply",
    "broken/trimesh_featuretype.STL", "broken/trimesh_joined_tetrahedra.obj", "broken/trimesh_multibody.stl",
    "broken/trimesh_soup.stl", "broken/beetle.obj", "more/broken/admesh_conveyor_example.stl",
    "more/broken/admesh_conveyor_fill-holes-bad.stl", "more/broken/admesh_conveyor_nearby-bad.stl",
    "more/broken/admesh_conveyor_normal-directions-bad.stl", "more/broken/admesh_conveyor_remove-unconnected-bad.stl",
    "more/broken/draco_deg_faces.obj", "more/broken/draco_mat_test.obj", "more/broken/draco_three_faces_123.obj",
    "more/broken/igl_cow.off", "more/broken/ogre.obj", "more/broken/trimesh_chair_model.obj",
    "more/broken/trimesh_idler_riser.STL", "more/broken/trimesh_not_convex.obj", "more/broken/trimesh_shared.STL",
    "more/broken/trimesh_teapot.stl", "more/broken/trimesh_two_objects.obj",
};

/* Known leftovers: beetle keeps one sliver in a filled patch that neither a
 * collapse (link condition) nor a flip can remove. */
static int known_degenerate(const char *rel) { return strstr(rel, "beetle") != NULL; }

static void test_manifold_everywhere(void) {
    for (size_t i = 0; i < sizeof assets / sizeof assets[0]; i++) {
        cg_report r;
        cg_repair_log lg;
        if (!repair(assets[i], &r, &lg)) continue;
        int bad = r.nonmanifold_edges || r.nonmanifold_vertices || r.orientation_conflicts || r.duplicate_faces ||
                  r.unreferenced_vertices || (r.degenerate_faces && !known_degenerate(assets[i]));
        if (bad)
            fprintf(stderr, "   %s: nm edges %llu, nm vertices %llu, conflicts %llu, degenerate %u, duplicate %u\n",
                    assets[i], (unsigned long long)r.nonmanifold_edges, (unsigned long long)r.nonmanifold_vertices,
                    (unsigned long long)r.orientation_conflicts, r.degenerate_faces, r.duplicate_faces);
        CHECK(!bad);
        CHECK(lg.have_reports);
        CHECK_EQ(lg.after.faces, r.faces);
        cg_report_free(&r);
        cg_repair_log_free(&lg);
    }
}

/* Nearly closed inputs come out closed and outward. */
static void test_closed_outward(void) {
    static const char *closed[] = {
        "broken/admesh_block_fill-holes-bad.stl", "broken/admesh_block_nearby-bad.stl",
        "broken/admesh_block_normal-directions-bad.stl", "broken/admesh_block_remove-unconnected-bad.stl",
        "broken/trimesh_featuretype.STL", "broken/trimesh_angle_block.STL", "broken/assimp_sphereWithHole.stl",
        "broken/cgal_mech-holes-shark.off", "broken/cgal_elephant-with-holes.off", "broken/cgal_blobby-shuffled.off",
        "broken/trimesh_bunny.ply", "broken/dragon_vrip_res3.ply", "broken/openscad_issue1580-back-to-back.stl",
        "scans/stanford_bunny_bun_zipper.ply", "more/broken/admesh_conveyor_example.stl",
        "more/broken/trimesh_idler_riser.STL", "more/broken/trimesh_teapot.stl", "more/broken/igl_cow.off",
    };
    for (size_t i = 0; i < sizeof closed / sizeof closed[0]; i++) {
        cg_report r;
        cg_repair_log lg;
        double area[2];
        if (!repair_areas(closed[i], &r, &lg, area)) continue;
        if (!r.closed || !r.manifold || !r.oriented || !(r.volume > 0))
            fprintf(stderr, "   %s: closed %d manifold %d oriented %d volume %g boundary %llu\n", closed[i], r.closed,
                    r.manifold, r.oriented, r.volume, (unsigned long long)r.boundary_edges);
        CHECK(r.closed && r.manifold && r.oriented);
        CHECK(r.volume > 0);
        CHECK(r.degenerate_faces == 0);
        /* shape kept: at least 90% of the area, measured here on both meshes
         * (the log's own figures must agree with that measure) */
        if (area[1] < 0.9 * area[0]) fprintf(stderr, "   %s: area %g -> %g\n", closed[i], area[0], area[1]);
        CHECK(area[1] >= 0.9 * area[0]);
        CHECK_NEAR(lg.area_after, area[1], 1e-6 * area[1]);
        cg_report_free(&r);
        cg_repair_log_free(&lg);
    }
}

static double volume_of(const char *rel, int repaired) {
    cg_mesh m;
    if (!load(rel, &m)) return NAN;
    cg_error err = {0};
    if (repaired) CHECK(cg_repair(&m, NULL, NULL, &err) == CG_OK);
    double v = cg_mesh_signed_volume(&m);
    cg_mesh_free(&m);
    return v;
}

/* The admesh test variants repair to the volume of their clean reference. */
static void test_reference_volume(void) {
    double vb = volume_of("broken/admesh_block_basic_reference.stl", 0);
    static const char *block[] = {"broken/admesh_block_fill-holes-bad.stl", "broken/admesh_block_nearby-bad.stl",
                                  "broken/admesh_block_normal-directions-bad.stl",
                                  "broken/admesh_block_remove-unconnected-bad.stl"};
    if (vb == vb)
        for (size_t i = 0; i < 4; i++) {
            /* remove-unconnected holds two whole blocks and a stray facet */
            double v = volume_of(block[i], 1), want = i == 3 ? 2.0 : 1.0;
            if (v == v) CHECK_NEAR(v / vb, want, 0.01);
        }
    double vc = volume_of("more/broken/admesh_conveyor_basic_reference.stl", 0);
    static const char *conv[] = {"more/broken/admesh_conveyor_fill-holes-bad.stl",
                                 "more/broken/admesh_conveyor_nearby-bad.stl",
                                 "more/broken/admesh_conveyor_normal-directions-bad.stl",
                                 "more/broken/admesh_conveyor_remove-unconnected-bad.stl"};
    if (vc == vc)
        for (size_t i = 0; i < 4; i++) {
            double v = volume_of(conv[i], 1);
            if (v == v) CHECK_NEAR(v / vc, 1.0, 0.02);
        }
}

/* spot with a patch of faces cut away: the hole closes, uvs and the uv
 * seams (split vertices at one position) survive on every kept face. */
static void test_attributes_kept(void) {
    cg_mesh m;
    if (!load("scans/spot_triangulated.obj", &m)) return;
    REQUIRE(m.uv != NULL);
    uint32_t nf0 = m.nf, nv0 = m.nv;
    /* drop 40 faces from the middle */
    uint32_t cut = nf0 / 2;
    memmove(m.corners + 3 * (size_t)cut, m.corners + 3 * (size_t)(cut + 40), 3 * (size_t)(nf0 - cut - 40) * sizeof *m.corners);
    if (m.group) memmove(m.group + cut, m.group + cut + 40, (nf0 - cut - 40) * sizeof *m.group);
    if (m.material) memmove(m.material + cut, m.material + cut + 40, (nf0 - cut - 40) * sizeof *m.material);
    m.nf -= 40;
    m.ncorners = 3 * m.nf;
    cg_mesh orig;
    cg_mesh_init(&orig);
    cg_error err = {0};
    REQUIRE(cg_mesh_copy(&orig, &m, &err) == CG_OK);
    uint32_t *remap = malloc(nv0 * sizeof *remap);
    uint32_t distinct0 = cg_weld_exact(m.pos, m.nv, remap);
    cg_repair_log lg;
    REQUIRE(cg_repair(&m, NULL, &lg, &err) == CG_OK);
    CHECK(m.uv != NULL);
    CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented);
    CHECK(lg.fill.filled >= 1);
    /* seams survive: more vertices than positions */
    uint32_t *remap2 = malloc(m.nv * sizeof *remap2);
    uint32_t distinct = cg_weld_exact(m.pos, m.nv, remap2);
    CHECK(m.nv > distinct);
    CHECK(nv0 - distinct0 <= m.nv - distinct + 8);
    /* every original face corner's (position, uv) still exists: check the
     * first 200 faces, which are far from the cut */
    int found_all = 1;
    for (uint32_t f = 0; f < 200 && f < orig.nf; f++)
        for (int k = 0; k < 3; k++) {
            uint32_t v = orig.corners[3 * f + k];
            int found = 0;
            for (uint32_t u = 0; u < m.nv && !found; u++)
                found = !memcmp(m.pos + 3 * u, orig.pos + 3 * v, 12) && !memcmp(m.uv + 2 * u, orig.uv + 2 * v, 8);
            found_all &= found;
        }
    CHECK(found_all);
    free(remap); free(remap2);
    cg_repair_log_free(&lg);
    cg_mesh_free(&orig);
    cg_mesh_free(&m);
}

/* Steps switch off; a concave polygon is ear-clipped, not fanned. */
static void test_options_and_polygons(void) {
    cg_mesh m;
    cg_error err = {0};
    if (load("broken/admesh_block_fill-holes-bad.stl", &m)) {
        cg_repair_options o = {.no_fill = 1};
        cg_repair_log lg;
        REQUIRE(cg_repair(&m, &o, &lg, &err) == CG_OK);
        CHECK(!lg.after.closed);
        CHECK(!lg.step[CG_STEP_FILL].ran);
        CHECK_EQ(lg.after.boundary_edges, 3);
        cg_repair_log_free(&lg);
        cg_mesh_free(&m);
    }
    /* L-shaped hexagon: a fan from corner 0 would leave the polygon */
    static const float P[] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0};
    REQUIRE(cg_mesh_alloc(&m, 6, 0, 1, 6, 1, &err) == CG_OK);
    memcpy(m.pos, P, sizeof P);
    /* start the polygon at the reflex corner (1,1) */
    static const uint32_t C[] = {3, 4, 5, 0, 1, 2};
    memcpy(m.corners, C, sizeof C);
    m.offsets[0] = 0;
    m.offsets[1] = 6;
    double a0 = cg_mesh_area(&m);
    uint32_t np = 0;
    REQUIRE(cg_repair_triangulate(&m, &np, &err) == CG_OK);
    CHECK_EQ(np, 1);
    CHECK_EQ(m.nf, 4);
    CHECK(m.offsets == NULL);
    double a1 = 0;
    for (uint32_t f = 0; f < m.nf; f++) {
        double n[3];
        cg_face_area_vector(m.pos, m.corners, NULL, f, n);
        CHECK(n[2] > 0); /* every triangle keeps the polygon's winding */
        a1 += 0.5 * fabs(n[2]);
    }
    CHECK_NEAR(a1, a0, 1e-9);
    cg_mesh_free(&m);
    /* empty mesh */
    cg_mesh_init(&m);
    CHECK(cg_repair(&m, NULL, NULL, &err) == CG_OK);
    CHECK_EQ(m.nf, 0);
    cg_mesh_free(&m);
}

/* Hooks are called, and a failing hook does not fail the repair. */
static int hook_calls;
static cg_result fake_count(const cg_mesh *m, uint64_t *pairs, cg_error *err) {
    (void)m; (void)err;
    hook_calls++;
    *pairs = 5;
    return CG_OK;
}
static cg_result fake_resolve(cg_mesh *m, uint64_t *after, cg_error *err) {
    (void)m; (void)after;
    hook_calls++;
    return cg_error_set(err, CG_ERR_TOPOLOGY, "fake resolve: refused");
}
static void test_hooks(void) {
    cg_mesh m;
    if (!load("broken/cgal_cube-shuffled.off", &m)) return;
    cg_selfint_hooks h = {fake_count, fake_resolve, NULL, NULL, NULL};
    cg_repair_options o = {.selfint = &h};
    cg_repair_log lg;
    cg_error err = {0};
    CHECK(cg_repair(&m, &o, &lg, &err) == CG_OK);
    CHECK_EQ(hook_calls, 2);
    CHECK(lg.selfint_checked);
    CHECK_EQ(lg.selfint_before, 5);
    CHECK(strstr(lg.step[CG_STEP_SELFINT].detail, "refused") != NULL);
    CHECK(lg.after.closed && lg.after.volume > 0);
    cg_repair_log_free(&lg);
    cg_mesh_free(&m);
}

/* A naive self-intersection detector for the pairs hook (the real one is
 * CGAL's): triangles not sharing a position whose edge crosses the other's
 * interior, found through cg_bvh's pair enumeration. */
typedef struct naive { const cg_mesh *m; uint32_t n, cap; uint32_t *idx; } naive;
static int seg_tri(const float *p, const float *q, const float *a, const float *b, const float *c) {
    double u[3], v[3], n[3], dp = 0, dq = 0;
    for (int k = 0; k < 3; k++) { u[k] = (double)b[k] - a[k]; v[k] = (double)c[k] - a[k]; }
    n[0] = u[1] * v[2] - u[2] * v[1]; n[1] = u[2] * v[0] - u[0] * v[2]; n[2] = u[0] * v[1] - u[1] * v[0];
    for (int k = 0; k < 3; k++) { dp += n[k] * ((double)p[k] - a[k]); dq += n[k] * ((double)q[k] - a[k]); }
    if ((dp > 0) == (dq > 0) || dp == dq) return 0;
    double t = dp / (dp - dq), x[3];
    for (int k = 0; k < 3; k++) x[k] = p[k] + t * ((double)q[k] - p[k]);
    const float *t3[3] = {a, b, c};
    int pos = 0, neg = 0;
    for (int e = 0; e < 3; e++) {
        const float *s0 = t3[e], *s1 = t3[(e + 1) % 3];
        double w[3] = {(double)s1[0] - s0[0], (double)s1[1] - s0[1], (double)s1[2] - s0[2]};
        double r[3] = {x[0] - s0[0], x[1] - s0[1], x[2] - s0[2]};
        double cr[3] = {w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]};
        double d = cr[0] * n[0] + cr[1] * n[1] + cr[2] * n[2];
        pos |= d > 0; neg |= d < 0;
    }
    return !(pos && neg);
}
static int naive_pair(uint32_t ta, uint32_t tb, void *user) {
    naive *nv = user;
    const cg_mesh *m = nv->m;
    const uint32_t *A = m->corners + 3 * (size_t)ta, *B = m->corners + 3 * (size_t)tb;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (!memcmp(m->pos + 3 * (size_t)A[i], m->pos + 3 * (size_t)B[j], 3 * sizeof(float))) return 0;
    int hit = 0;
    for (int e = 0; e < 3 && !hit; e++) {
        hit |= seg_tri(m->pos + 3 * (size_t)A[e], m->pos + 3 * (size_t)A[(e + 1) % 3], m->pos + 3 * (size_t)B[0],
                       m->pos + 3 * (size_t)B[1], m->pos + 3 * (size_t)B[2]);
        hit |= seg_tri(m->pos + 3 * (size_t)B[e], m->pos + 3 * (size_t)B[(e + 1) % 3], m->pos + 3 * (size_t)A[0],
                       m->pos + 3 * (size_t)A[1], m->pos + 3 * (size_t)A[2]);
    }
    if (!hit) return 0;
    if (nv->n == nv->cap) {
        nv->cap = nv->cap ? 2 * nv->cap : 64;
        nv->idx = realloc(nv->idx, 2 * (size_t)nv->cap * sizeof *nv->idx);
        if (!nv->idx) return 1;
    }
    nv->idx[2 * nv->n] = ta < tb ? ta : tb;
    nv->idx[2 * nv->n + 1] = ta < tb ? tb : ta;
    nv->n++;
    return 0;
}
static cg_result naive_pairs(const cg_mesh *m, cg_index_list *pl, cg_error *err) {
    cg_bvh b;
    naive nv = {m, 0, 0, NULL};
    pl->n = 0;
    pl->idx = NULL;
    if (cg_bvh_build(&b, m->pos, m->nv, m->corners, m->nf, NULL, err) != CG_OK) return err->code;
    cg_result rc = cg_bvh_overlap_pairs(&b, NULL, 0, naive_pair, &nv, NULL, err);
    cg_bvh_free(&b);
    pl->n = nv.n;
    pl->idx = nv.idx ? nv.idx : malloc(1);
    return rc;
}
static cg_result naive_count(const cg_mesh *m, uint64_t *pairs, cg_error *err) {
    cg_index_list pl;
    cg_result rc = naive_pairs(m, &pl, err);
    *pairs = pl.n;
    free(pl.idx);
    return rc;
}

/* A small closed octahedron stuck halfway through a closed surface (an eye
 * through a head): the pairs hook finds the crossing, the repair drops the
 * piece that adds nothing to the shape, the result is clean. */
static void test_selfint_local(void) {
    cg_mesh m;
    if (!load("broken/assimp_sphereWithHole.stl", &m)) return;
    cg_error err = {0};
    REQUIRE(cg_repair(&m, NULL, NULL, &err) == CG_OK);
    float lo[3], hi[3];
    cg_mesh_bbox(&m, lo, hi);
    double diag = sqrt(((double)hi[0] - lo[0]) * (hi[0] - lo[0]) + ((double)hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       ((double)hi[2] - lo[2]) * (hi[2] - lo[2]));
    /* octahedron of radius 0.3% of the diagonal around the first vertex */
    uint32_t nv0 = m.nv, nf0 = m.nf;
    cg_mesh o;
    cg_mesh_init(&o);
    REQUIRE(cg_mesh_alloc(&o, nv0 + 6, 0, nf0 + 8, 3 * (nf0 + 8), 0, &err) == CG_OK);
    memcpy(o.pos, m.pos, 3 * (size_t)nv0 * sizeof(float));
    memcpy(o.corners, m.corners, 3 * (size_t)nf0 * sizeof(uint32_t));
    const float *c0 = m.pos;
    float r = (float)(0.003 * diag);
    for (int k = 0; k < 6; k++) {
        for (int a = 0; a < 3; a++) o.pos[3 * (nv0 + k) + a] = c0[a] + (float)0.3e-3 * (float)diag * (float)(a + 1) * 0.1f;
        o.pos[3 * (nv0 + k) + k / 2] += k % 2 ? -r : r;
    }
    static const uint32_t oct[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (int f = 0; f < 8; f++)
        for (int k = 0; k < 3; k++) o.corners[3 * (nf0 + f) + k] = nv0 + oct[f][k];
    uint64_t before = 0;
    CHECK(naive_count(&o, &before, &err) == CG_OK);
    CHECK(before > 0);
    cg_selfint_hooks h = {naive_count, NULL, naive_pairs, NULL, NULL};
    cg_repair_options opt = {.selfint = &h};
    cg_repair_log lg;
    CHECK(cg_repair(&o, &opt, &lg, &err) == CG_OK);
    CHECK_EQ(lg.selfint_before, before);
    CHECK_EQ(lg.selfint_after, 0);
    uint64_t after = 1;
    CHECK(naive_count(&o, &after, &err) == CG_OK);
    CHECK_EQ(after, 0);
    CHECK(lg.after.closed && lg.after.manifold && lg.after.oriented && lg.after.volume > 0);
    CHECK(lg.after.area > 0.99 * lg.before.area - 1e-9);
    cg_repair_log_free(&lg);
    cg_mesh_free(&o);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_manifold_everywhere);
    RUN(test_closed_outward);
    RUN(test_reference_volume);
    RUN(test_attributes_kept);
    RUN(test_options_and_polygons);
    RUN(test_hooks);
    RUN(test_selfint_local);
    return TEST_RESULT();
}
