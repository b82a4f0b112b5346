/* test_subdiv_oracle.c - lib/surface/cg_subdiv.c against OpenMesh's LoopT, Sqrt3T
 * and CatmullClarkT (tests/oracle/openmesh/cg_openmesh_subdivide.h) on corpus meshes.
 *
 * Per mesh and scheme: the same vertex and face counts; every vertex of
 * ours within 1e-5 of the bounding-box diagonal of one of OpenMesh's and
 * vice versa (our seam copies map to the same OpenMesh vertex); and, through
 * that map, the same faces as oriented cycles.  Catmull-Clark is compared on
 * closed meshes only: OpenMesh's CatmullClarkT moves boundary vertices by
 * (v + e0 + e1) / 3, not by the cubic B-spline rule cg uses. */
#include "cg_io.h"
#include "cg_mesh.h"
#include "cg_openmesh_subdivide.h"
#include "cg_report.h"
#include "cg_subdiv.h"
#include "test.h"

#include <stdint.h>

typedef struct cell { int64_t k[3]; uint32_t v; } cell;

static int cell_cmp(const void *a, const void *b) {
    const cell *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x->k[i] != y->k[i]) return x->k[i] < y->k[i] ? -1 : 1;
    return 0;
}

/* For each vertex of a, the nearest vertex of b within tol (or UINT32_MAX). */
static uint32_t *match(const cg_mesh *a, const cg_mesh *b, double tol) {
    cell *cs = malloc((b->nv + 1) * sizeof *cs);
    uint32_t *map = malloc((a->nv + 1) * sizeof *map);
    double h = 4 * tol;
    for (uint32_t v = 0; v < b->nv; v++) {
        for (int i = 0; i < 3; i++) cs[v].k[i] = (int64_t)floor(b->pos[3 * v + i] / h);
        cs[v].v = v;
    }
    qsort(cs, b->nv, sizeof *cs, cell_cmp);
    for (uint32_t v = 0; v < a->nv; v++) {
        const float *p = a->pos + 3 * v;
        int64_t k[3];
        for (int i = 0; i < 3; i++) k[i] = (int64_t)floor(p[i] / h);
        double best = tol;
        map[v] = UINT32_MAX;
        for (int dx = -1; dx <= 1; dx++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dz = -1; dz <= 1; dz++) {
                    cell key = {{k[0] + dx, k[1] + dy, k[2] + dz}, 0};
                    /* lower bound */
                    size_t lo = 0, hi = b->nv;
                    while (lo < hi) {
                        size_t mid = (lo + hi) / 2;
                        if (cell_cmp(&cs[mid], &key) < 0) lo = mid + 1; else hi = mid;
                    }
                    for (size_t i = lo; i < b->nv && cell_cmp(&cs[i], &key) == 0; i++) {
                        const float *q = b->pos + 3 * cs[i].v;
                        double d = sqrt((p[0] - q[0]) * (double)(p[0] - q[0]) + (p[1] - q[1]) * (double)(p[1] - q[1]) +
                                        (p[2] - q[2]) * (double)(p[2] - q[2]));
                        if (d <= best) { best = d; map[v] = cs[i].v; }
                    }
                }
    }
    free(cs);
    return map;
}

typedef struct fkey { uint32_t k, v[4]; } fkey;
static int fkey_cmp(const void *a, const void *b) { return memcmp(a, b, sizeof(fkey)); }

/* Faces through map, rotated to start at the smallest index, sorted. */
static fkey *face_keys(const cg_mesh *m, const uint32_t *map) {
    fkey *ks = calloc(m->nf + 1, sizeof *ks);
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f), r = 0;
        const uint32_t *c = cg_mesh_face(m, f);
        if (k > 4) k = 4;
        for (uint32_t j = 1; j < k; j++)
            if ((map ? map[c[j]] : c[j]) < (map ? map[c[r]] : c[r])) r = j;
        ks[f].k = k;
        for (uint32_t j = 0; j < k; j++) ks[f].v[j] = map ? map[c[(r + j) % k]] : c[(r + j) % k];
    }
    qsort(ks, m->nf, sizeof *ks, fkey_cmp);
    return ks;
}

static double diag_of(const cg_mesh *m) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < m->nv; v++)
        for (int i = 0; i < 3; i++) {
            if (m->pos[3 * v + i] < lo[i]) lo[i] = m->pos[3 * v + i];
            if (m->pos[3 * v + i] > hi[i]) hi[i] = m->pos[3 * v + i];
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

static void compare(const char *rel, cg_subdiv_scheme scheme, int om_scheme, unsigned levels) {
    NEED_DATA(path, rel);
    cg_mesh m, ours, theirs;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    /* attributes would split our vertices: compare geometry and topology on positions only */
    free(m.uv); m.uv = NULL;
    free(m.nrm); m.nrm = NULL;
    free(m.col); m.col = NULL;
    cg_subdiv_options so = {.scheme = scheme, .levels = levels};
    REQUIRE(cg_subdivide(&m, &so, &ours, &err) == CG_OK);
    uint32_t rejected = 0;
    double secs = 0;
    REQUIRE(cg_openmesh_subdivide(&m, om_scheme, levels, &theirs, &secs, &rejected, &err) == CG_OK);
    CHECK_EQ(rejected, 0);
    /* OpenMesh keeps unreferenced input vertices (isolated); cg drops them */
    uint8_t *used = calloc(theirs.nv + 1, 1);
    uint32_t nused = 0;
    for (uint32_t c = 0; c < theirs.ncorners; c++) used[theirs.corners[c]] = 1;
    for (uint32_t v = 0; v < theirs.nv; v++) nused += used[v];
    CHECK_EQ(ours.nv, nused);
    CHECK_EQ(ours.nf, theirs.nf);
    double tol = 1e-5 * diag_of(&m);
    uint32_t *ab = match(&ours, &theirs, tol), *ba = match(&theirs, &ours, tol);
    uint32_t miss_a = 0, miss_b = 0;
    for (uint32_t v = 0; v < ours.nv; v++) miss_a += ab[v] == UINT32_MAX;
    for (uint32_t v = 0; v < theirs.nv; v++) miss_b += used[v] && ba[v] == UINT32_MAX;
    free(used);
    CHECK_EQ(miss_a, 0);
    CHECK_EQ(miss_b, 0);
    if (!miss_a && ours.nf == theirs.nf) {
        fkey *ka = face_keys(&ours, ab), *kb = face_keys(&theirs, NULL);
        uint32_t diff = 0;
        for (uint32_t f = 0; f < ours.nf; f++) diff += fkey_cmp(&ka[f], &kb[f]) != 0;
        CHECK_EQ(diff, 0);
        free(ka); free(kb);
    }
    /* topology preserved */
    cg_report r0, r1;
    cg_report_options ro = {0};
    REQUIRE(cg_report_compute(&m, &ro, &r0, &err) == CG_OK);
    REQUIRE(cg_report_compute(&ours, &ro, &r1, &err) == CG_OK);
    CHECK_EQ(r1.euler, r0.euler);
    CHECK_EQ(r1.manifold, r0.manifold);
    CHECK_EQ(r1.boundary_loops, r0.boundary_loops);
    fprintf(stderr, "%s %s x%u: %u faces, %u/%u unmatched, openmesh %.3f s\n", rel, cg_subdiv_scheme_name(scheme),
            levels, ours.nf, miss_a, miss_b, secs);
    cg_report_free(&r0); cg_report_free(&r1);
    free(ab); free(ba);
    cg_mesh_free(&m); cg_mesh_free(&ours); cg_mesh_free(&theirs);
}

static void test_loop(void) {
    compare("scans/bunny_npm_lowres.obj", CG_SUBDIV_LOOP, CG_OM_LOOP, 3);
    compare("scans/cgal_elephant.off", CG_SUBDIV_LOOP, CG_OM_LOOP, 2);
    compare("scans/stanford_bunny_bun_zipper.ply", CG_SUBDIV_LOOP, CG_OM_LOOP, 1);
    compare("broken/cgal_blobby_3cc.off", CG_SUBDIV_LOOP, CG_OM_LOOP, 2);
    compare("scans/spot_triangulated.obj", CG_SUBDIV_LOOP, CG_OM_LOOP, 2);
}

static void test_sqrt3(void) {
    compare("scans/bunny_npm_lowres.obj", CG_SUBDIV_SQRT3, CG_OM_SQRT3, 3);
    compare("scans/cgal_elephant.off", CG_SUBDIV_SQRT3, CG_OM_SQRT3, 2);
    compare("scans/stanford_bunny_bun_zipper.ply", CG_SUBDIV_SQRT3, CG_OM_SQRT3, 2);
    compare("broken/cgal_blobby_3cc.off", CG_SUBDIV_SQRT3, CG_OM_SQRT3, 3);
}

static void test_catmull_clark(void) {
    compare("scans/spot_quadrangulated.obj", CG_SUBDIV_CATMULL_CLARK, CG_OM_CATMULL_CLARK, 2);
    compare("scans/spot_control_mesh.obj", CG_SUBDIV_CATMULL_CLARK, CG_OM_CATMULL_CLARK, 3);
    compare("scans/cgal_elephant.off", CG_SUBDIV_CATMULL_CLARK, CG_OM_CATMULL_CLARK, 1);
}

int main(void) {
    RUN(test_loop);
    RUN(test_sqrt3);
    RUN(test_catmull_clark);
    return TEST_RESULT();
}
