/* test_he.c - half-edge build, navigation, non-manifold handling, round trip. */
#include "cg_he.h"
#include "cg_io.h"
#include "test.h"

#include <time.h>

/* Mesh from arrays (copied); offsets NULL for triangles. */
static void mk(cg_mesh *m, const float *pos, uint32_t nv, const uint32_t *corners, uint32_t ncorners,
               const uint32_t *offsets, uint32_t nf) {
    cg_error err;
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, nv, 0, nf, ncorners, offsets != NULL, &err) != CG_OK) abort();
    memcpy(m->pos, pos, (size_t)nv * 3 * sizeof(float));
    memcpy(m->corners, corners, (size_t)ncorners * sizeof(uint32_t));
    if (offsets) memcpy(m->offsets, offsets, ((size_t)nf + 1) * sizeof(uint32_t));
}

/* Position i: distinct points on a twisted curve. */
static void distinct_pos(float *pos, uint32_t n) {
    for (uint32_t i = 0; i < n; i++) {
        pos[3 * i] = (float)cos(i * 0.7);
        pos[3 * i + 1] = (float)sin(i * 0.7);
        pos[3 * i + 2] = (float)i * 0.1f;
    }
}

static uint32_t sum_valence(const cg_he *he) {
    uint32_t s = 0;
    for (uint32_t v = 0; v < he->nv; v++) {
        uint32_t n = 0;
        for (uint32_t h = cg_he_vertex_next_outgoing(he, v, CG_HE_NONE); h != CG_HE_NONE;
             h = cg_he_vertex_next_outgoing(he, v, h)) {
            if (cg_he_origin(he, h) != v) return 0;
            n++;
        }
        if (n != cg_he_vertex_valence(he, v)) return 0;
        s += n;
    }
    return s;
}

/* Build must succeed, the structure must check, and writing back must give
 * exactly the input faces (for clean manifold input). */
static void roundtrip(const cg_mesh *m) {
    cg_he he = {0};
    cg_mesh back;
    cg_error err = {0};
    cg_mesh_init(&back);
    REQUIRE(cg_he_build(&he, m, NULL, NULL, &err) == CG_OK);
    REQUIRE(cg_he_to_mesh(&he, m, &back, &err) == CG_OK);
    CHECK_EQ(back.nv, m->nv);
    CHECK_EQ(back.nf, m->nf);
    REQUIRE(back.ncorners == m->ncorners);
    CHECK(memcmp(back.corners, m->corners, m->ncorners * sizeof(uint32_t)) == 0);
    CHECK((back.offsets == NULL) == (m->offsets == NULL));
    if (back.offsets && m->offsets) CHECK(memcmp(back.offsets, m->offsets, (m->nf + 1) * sizeof(uint32_t)) == 0);
    CHECK(memcmp(back.pos, m->pos, m->nv * 3 * sizeof(float)) == 0);
    cg_mesh_free(&back);
    cg_he_free(&he);
}

static const float CUBE_POS[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
static const uint32_t CUBE_QUADS[24] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 2, 3, 7, 6, 1, 2, 6, 5, 0, 4, 7, 3};
static const uint32_t CUBE_OFFS[7] = {0, 4, 8, 12, 16, 20, 24};

static void test_tetrahedron(void) {
    const float p[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const uint32_t t[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    mk(&m, p, 4, t, 12, NULL, 4);
    REQUIRE(cg_he_build(&he, &m, NULL, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(he.nv, 4);
    CHECK_EQ(he.ne, 6);
    CHECK_EQ(he.nh, 12);
    CHECK_EQ(he.nf, 4);
    CHECK_EQ(cg_he_euler(&he), 2);
    CHECK_EQ(cg_he_boundary_loops(&he), 0);
    CHECK_EQ(cg_he_boundary_edges(&he), 0);
    CHECK_EQ(is.nonmanifold_edges.n + is.orientation_conflicts.n + is.nonmanifold_vertices.n + is.degenerate_faces.n, 0);
    for (uint32_t v = 0; v < 4; v++) {
        CHECK_EQ(cg_he_vertex_valence(&he, v), 3);
        CHECK(!cg_he_vertex_is_boundary(&he, v));
    }
    CHECK_EQ(sum_valence(&he), 12);
    /* navigation: face 0 walks corners 0, 2, 1 of the mesh in order */
    uint32_t h = he.fhe[0];
    CHECK_EQ(cg_he_origin(&he, h), 0);
    CHECK_EQ(cg_he_target(&he, h), 2);
    CHECK_EQ(he.corner[h], 0);
    h = cg_he_next(&he, h);
    CHECK_EQ(cg_he_origin(&he, h), 2);
    CHECK_EQ(he.corner[h], 1);
    CHECK_EQ(cg_he_prev(&he, h), he.fhe[0]);
    CHECK_EQ(cg_he_face_valence(&he, 0), 3);
    /* twin runs the other way in another face */
    CHECK_EQ(cg_he_origin(&he, cg_he_twin(h)), cg_he_target(&he, h));
    CHECK(cg_he_face(&he, cg_he_twin(h)) != 0);
    CHECK_EQ(cg_he_edge(h), h >> 1);
    CHECK_EQ(cg_he_edge(cg_he_twin(h)), cg_he_edge(h));
    /* rotating around a vertex: ccw undoes cw, and three steps come back
     * (valence 3), visiting each outgoing half-edge of the vertex once */
    uint32_t v = cg_he_origin(&he, h), g = h, seen = 0;
    for (int k = 0; k < 3; k++) {
        CHECK_EQ(cg_he_origin(&he, g), v);
        CHECK_EQ(cg_he_rotate_ccw(&he, cg_he_rotate_cw(&he, g)), g);
        seen |= 1u << cg_he_target(&he, g);
        g = cg_he_rotate_ccw(&he, g);
    }
    CHECK_EQ(g, h);
    CHECK_EQ(seen, 0xfu & ~(1u << v));
    cg_he_issues_free(&is);
    cg_he_free(&he);
    roundtrip(&m);
    cg_mesh_free(&m);
}

/* Cube with split (seam) vertices: every quad has its own 4 vertices, and is
 * triangulated.  Topology must see 8 vertices. */
static void test_cube_seams(void) {
    float p[72];
    uint32_t t[36];
    for (int f = 0; f < 6; f++) {
        for (int i = 0; i < 4; i++) memcpy(p + 3 * (4 * f + i), CUBE_POS + 3 * CUBE_QUADS[4 * f + i], 12);
        uint32_t b = 4 * f, q[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
        memcpy(t + 6 * f, q, sizeof q);
    }
    cg_mesh m;
    cg_he he = {0};
    cg_error err = {0};
    mk(&m, p, 24, t, 36, NULL, 12);
    REQUIRE(cg_he_build(&he, &m, NULL, NULL, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(he.nv, 8);
    CHECK_EQ(he.nv_welded, 8);
    CHECK_EQ(he.ne, 18);
    CHECK_EQ(cg_he_euler(&he), 2);
    CHECK_EQ(cg_he_boundary_loops(&he), 0);
    CHECK_EQ(sum_valence(&he), 36);
    /* the seam vertex of each corner is still reachable; positions agree */
    for (uint32_t h = 0; h < he.nh; h++) {
        uint32_t mv = m.corners[he.corner[h]], v = cg_he_origin(&he, h);
        CHECK(memcmp(m.pos + 3 * mv, m.pos + 3 * he.vertex_origin[v], 12) == 0);
        CHECK_EQ(he.vmap[mv], v);
    }
    cg_he_free(&he);
    roundtrip(&m);
    cg_mesh_free(&m);
}

static void test_quad_cube_and_open(void) {
    cg_mesh m;
    cg_he he = {0};
    cg_error err = {0};
    mk(&m, CUBE_POS, 8, CUBE_QUADS, 24, CUBE_OFFS, 6);
    REQUIRE(cg_he_build(&he, &m, NULL, NULL, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(he.ne, 12);
    CHECK_EQ(cg_he_euler(&he), 2);
    for (uint32_t f = 0; f < 6; f++) CHECK_EQ(cg_he_face_valence(&he, f), 4);
    cg_he_free(&he);
    roundtrip(&m);
    cg_mesh_free(&m);

    /* open cube: drop the top quad (face 1) */
    uint32_t c[20], o[6];
    memcpy(c, CUBE_QUADS, 4 * sizeof *c);
    memcpy(c + 4, CUBE_QUADS + 8, 16 * sizeof *c);
    for (int i = 0; i < 6; i++) o[i] = 4 * i;
    mk(&m, CUBE_POS, 8, c, 20, o, 5);
    REQUIRE(cg_he_build(&he, &m, NULL, NULL, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(cg_he_boundary_loops(&he), 1);
    CHECK_EQ(cg_he_boundary_edges(&he), 4);
    CHECK_EQ(cg_he_euler(&he), 1);
    /* the hole: walk next from a boundary half-edge of a top vertex */
    uint32_t b = he.out[4], n = 0;
    REQUIRE(cg_he_vertex_is_boundary(&he, 4));
    CHECK(cg_he_is_boundary(&he, b));
    do {
        CHECK(cg_he_is_boundary(&he, b));
        CHECK(cg_he_origin(&he, b) >= 4); /* the top ring */
        b = cg_he_next(&he, b);
    } while (++n < 10 && b != he.out[4]);
    CHECK_EQ(n, 4);
    for (uint32_t v = 0; v < 4; v++) CHECK(!cg_he_vertex_is_boundary(&he, v));
    for (uint32_t v = 4; v < 8; v++) CHECK_EQ(cg_he_vertex_valence(&he, v), 3);
    cg_he_free(&he);
    roundtrip(&m);
    cg_mesh_free(&m);
}

static void test_joined_tetrahedra(void) {
    /* ABCD and ABCE share face ABC, listed once per tetrahedron (as trimesh's
     * joined_tetrahedra.obj): edges AB, BC, CA have 4 faces each. */
    const float p[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1};
    const uint32_t t[24] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2, /* D above */
                            0, 1, 2, 0, 4, 1, 1, 4, 2, 0, 2, 4}; /* E below */
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    cg_he_options opt = {0};
    mk(&m, p, 5, t, 24, NULL, 8);
    CHECK(cg_he_build(&he, &m, &opt, &is, &err) == CG_ERR_TOPOLOGY);
    CHECK(strstr(err.msg, "non-manifold edge (0, 1)") != NULL);
    CHECK_EQ(he.nh, 0);
    CHECK_EQ(is.nonmanifold_edges.n, 3);
    CHECK_EQ(is.orientation_conflicts.n, 0);
    CHECK_EQ(is.nonmanifold_vertices.n, 0); /* on non-manifold edges: not counted */
    CHECK(is.nonmanifold_edges.idx[0] == 0 && is.nonmanifold_edges.idx[1] == 1);
    cg_he_issues_free(&is);
    opt.split_nonmanifold = 1;
    REQUIRE(cg_he_build(&he, &m, &opt, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(is.nonmanifold_edges.n, 3);
    CHECK_EQ(is.split_edges, 3);
    CHECK_EQ(is.split_vertices, 3);
    CHECK_EQ(he.nv, 8);
    CHECK_EQ(he.ne, 12);
    CHECK_EQ(cg_he_boundary_loops(&he), 0); /* cut back into two closed tetrahedra */
    CHECK_EQ(cg_he_euler(&he), 4);
    for (uint32_t v = 5; v < 8; v++) CHECK(he.vertex_origin[v] < 3);
    /* writing back keeps all 8 faces and gives the copies their own vertices */
    cg_mesh back;
    cg_mesh_init(&back);
    REQUIRE(cg_he_to_mesh(&he, &m, &back, &err) == CG_OK);
    CHECK_EQ(back.nf, 8);
    CHECK_EQ(back.nv, 8);
    cg_mesh_free(&back);
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);

    /* Without the duplicate face: edges with 3 faces; the odd one out becomes
     * a boundary edge copy. */
    const uint32_t t7[21] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2, 0, 4, 1, 1, 4, 2, 0, 2, 4};
    mk(&m, p, 5, t7, 21, NULL, 7);
    REQUIRE(cg_he_build(&he, &m, &opt, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(is.nonmanifold_edges.n, 3);
    CHECK_EQ(cg_he_boundary_loops(&he), 1);
    CHECK_EQ(cg_he_boundary_edges(&he), 3);
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);
}

static void test_bowtie(void) {
    float p[15];
    distinct_pos(p, 5);
    const uint32_t t[6] = {0, 1, 2, 0, 3, 4};
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    cg_he_options opt = {0};
    mk(&m, p, 5, t, 6, NULL, 2);
    CHECK(cg_he_build(&he, &m, &opt, &is, &err) == CG_ERR_TOPOLOGY);
    CHECK(strstr(err.msg, "non-manifold vertex 0") != NULL);
    REQUIRE(is.nonmanifold_vertices.n == 1);
    CHECK_EQ(is.nonmanifold_vertices.idx[0], 0);
    CHECK_EQ(is.split_vertices, 1);
    cg_he_issues_free(&is);
    opt.split_nonmanifold = 1;
    REQUIRE(cg_he_build(&he, &m, &opt, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(he.nv, 6);
    CHECK_EQ(he.nv_welded, 5);
    CHECK_EQ(he.vertex_origin[5], 0);
    CHECK_EQ(cg_he_boundary_loops(&he), 2);
    CHECK_EQ(cg_he_vertex_valence(&he, 0), 2);
    CHECK_EQ(cg_he_vertex_valence(&he, 5), 2);
    /* attributes and face labels follow the faces into the written mesh */
    m.uv = malloc(5 * 2 * sizeof(float));
    for (int i = 0; i < 10; i++) m.uv[i] = (float)i;
    m.group = malloc(2 * sizeof(uint32_t));
    m.group[0] = 1; m.group[1] = 0;
    m.ngroup_names = 0;
    cg_names_intern(&m.group_names, &m.ngroup_names, "a", 1);
    cg_names_intern(&m.group_names, &m.ngroup_names, "b", 1);
    cg_mesh back;
    cg_mesh_init(&back);
    REQUIRE(cg_he_to_mesh(&he, &m, &back, &err) == CG_OK);
    CHECK(cg_mesh_validate(&back, &err) == CG_OK);
    CHECK_EQ(back.nv, 6);
    CHECK_EQ(back.corners[0], 0);
    CHECK_EQ(back.corners[3], 5);
    CHECK(memcmp(back.pos + 15, back.pos, 12) == 0);
    REQUIRE(back.uv != NULL && back.group != NULL);
    CHECK(back.uv[10] == 0 && back.uv[11] == 1 && back.uv[8] == 8);
    CHECK(back.group[0] == 1 && back.group[1] == 0);
    CHECK(back.ngroup_names == 2 && strcmp(back.group_names[1], "b") == 0);
    CHECK(back.nrm == NULL);
    cg_mesh_free(&back);
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);
}

static void test_mobius(void) {
    /* Möbius strip of n quads split into triangles: top t_i = i, bottom
     * b_i = n + i, the last segment joins back with top and bottom swapped.
     * Non-orientable, so some edge must be traversed twice the same way. */
    enum { N = 8 };
    float p[2 * N * 3];
    distinct_pos(p, 2 * N);
    uint32_t t[N * 6];
    for (uint32_t i = 0; i < N; i++) {
        uint32_t ti = i, bi = N + i, tn = i + 1, bn = N + i + 1;
        if (i == N - 1) { tn = N; bn = 0; } /* the twist */
        uint32_t q[6] = {ti, bi, bn, ti, bn, tn};
        memcpy(t + 6 * i, q, sizeof q);
    }
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    cg_he_options opt = {0};
    mk(&m, p, 2 * N, t, 6 * N, NULL, 2 * N);
    CHECK(cg_he_build(&he, &m, &opt, &is, &err) == CG_ERR_TOPOLOGY);
    CHECK(strstr(err.msg, "orientation conflict") != NULL);
    CHECK(is.orientation_conflicts.n >= 1);
    CHECK_EQ(is.nonmanifold_edges.n, 0);
    CHECK_EQ(is.nonmanifold_vertices.n, 0);
    uint32_t nconf = is.orientation_conflicts.n;
    cg_he_issues_free(&is);
    opt.split_nonmanifold = 1;
    REQUIRE(cg_he_build(&he, &m, &opt, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(is.orientation_conflicts.n, nconf);
    /* the cut rung 0-8 runs from border to border, so both ends come apart */
    CHECK_EQ(is.split_vertices, 2);
    CHECK_EQ(cg_he_boundary_loops(&he), 1); /* cut open into a twisted band: still one border */
    CHECK_EQ(cg_he_boundary_edges(&he), 2 * N + 2 * nconf);
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);

    /* simplest conflict: two triangles on one edge, same direction */
    float q[12];
    distinct_pos(q, 4);
    const uint32_t tt[6] = {0, 1, 2, 0, 1, 3};
    mk(&m, q, 4, tt, 6, NULL, 2);
    CHECK(cg_he_build(&he, &m, NULL, &is, &err) == CG_ERR_TOPOLOGY);
    CHECK(strstr(err.msg, "faces 0 and 1") != NULL);
    CHECK_EQ(is.orientation_conflicts.n, 1);
    cg_he_issues_free(&is);
    cg_mesh_free(&m);
}

static void test_degenerate_and_isolated(void) {
    /* tetrahedron plus: a face with a repeated index, a face whose vertices
     * weld to a repeat (vertex 5 sits on vertex 0), a 2-gon, and an
     * unreferenced vertex 4 */
    const float p[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 7, 7, 7, 0, 0, 0};
    const uint32_t c2[20] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2, 1, 1, 2, 5, 0, 3, 2, 3};
    const uint32_t o2[8] = {0, 3, 6, 9, 12, 15, 18, 20};
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    mk(&m, p, 6, c2, 20, o2, 7);
    REQUIRE(cg_he_build(&he, &m, NULL, &is, &err) == CG_OK);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    REQUIRE(is.degenerate_faces.n == 3);
    CHECK_EQ(is.degenerate_faces.idx[0], 4);
    CHECK_EQ(is.degenerate_faces.idx[1], 5);
    CHECK_EQ(is.degenerate_faces.idx[2], 6);
    CHECK_EQ(he.nf, 4);
    CHECK_EQ(he.face_origin[3], 3);
    CHECK_EQ(he.nv_welded, 5);
    CHECK(cg_he_vertex_is_isolated(&he, 4));
    CHECK_EQ(he.vmap[5], 0);
    CHECK_EQ(cg_he_boundary_loops(&he), 0);
    CHECK_EQ(cg_he_euler(&he), 2);
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);
    /* an empty mesh builds to an empty structure */
    cg_mesh e;
    cg_mesh_init(&e);
    REQUIRE(cg_he_build(&he, &e, NULL, NULL, &err) == CG_OK);
    CHECK_EQ(he.nh, 0);
    CHECK_EQ(cg_he_euler(&he), 0);
    cg_he_free(&he);
}

/* ---- corpus ---------------------------------------------------------------- */

/* the corpus file rel: 1 read; 0 absent (skip recorded) or unreadable (failure recorded) */
static int load(const char *rel, cg_mesh *m) { return T_LOAD(rel, m); }

static void test_corpus_manifold(void) {
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    if (load("scans/cgal_elephant.off", &m)) {
        REQUIRE(cg_he_build(&he, &m, NULL, &is, &err) == CG_OK);
        CHECK(cg_he_check(&he, &err) == CG_OK);
        CHECK_EQ(cg_he_euler(&he), -4);
        CHECK_EQ(cg_he_boundary_loops(&he), 0);
        CHECK_EQ(he.ne, 8337);
        cg_he_issues_free(&is);
        cg_he_free(&he);
        roundtrip(&m);
        cg_mesh_free(&m);
    }
    if (load("scans/stanford_bunny_bun_zipper.ply", &m)) {
        REQUIRE(cg_he_build(&he, &m, NULL, &is, &err) == CG_OK);
        CHECK(cg_he_check(&he, &err) == CG_OK);
        CHECK_EQ(cg_he_boundary_loops(&he), 5);
        CHECK_EQ(cg_he_boundary_edges(&he), 223);
        CHECK_EQ(cg_he_euler(&he), -3);
        cg_he_issues_free(&is);
        cg_he_free(&he);
        roundtrip(&m);
        cg_mesh_free(&m);
    }
}

static void test_corpus_broken(void) {
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    cg_he_options split = {1};
    if (load("broken/trimesh_joined_tetrahedra.obj", &m)) {
        CHECK(cg_he_build(&he, &m, NULL, &is, &err) == CG_ERR_TOPOLOGY);
        CHECK_EQ(is.nonmanifold_edges.n, 3);
        cg_he_issues_free(&is);
        REQUIRE(cg_he_build(&he, &m, &split, &is, &err) == CG_OK);
        CHECK(cg_he_check(&he, &err) == CG_OK);
        CHECK_EQ(is.nonmanifold_edges.n, 3);
        cg_he_issues_free(&is);
        cg_he_free(&he);
        cg_mesh_free(&m);
    }
    if (load("broken/dragon_vrip_res3.ply", &m)) {
        CHECK(cg_he_build(&he, &m, NULL, &is, &err) == CG_ERR_TOPOLOGY);
        CHECK_EQ(is.nonmanifold_edges.n, 2094);
        CHECK_EQ(is.nonmanifold_vertices.n, 5);
        CHECK_EQ(is.orientation_conflicts.n, 0);
        cg_he_issues_free(&is);
        REQUIRE(cg_he_build(&he, &m, &split, &is, &err) == CG_OK);
        CHECK(cg_he_check(&he, &err) == CG_OK);
        CHECK_EQ(he.nf, 47794);
        cg_mesh back;
        cg_mesh_init(&back);
        REQUIRE(cg_he_to_mesh(&he, &m, &back, &err) == CG_OK);
        CHECK(cg_mesh_validate(&back, &err) == CG_OK);
        CHECK_EQ(back.nv, m.nv + is.split_vertices);
        cg_mesh_free(&back);
        cg_he_issues_free(&is);
        cg_he_free(&he);
        cg_mesh_free(&m);
    }
    /* pinched-vertex and orientation counts against the MANIFEST oracle */
    static const struct { const char *f; uint32_t nme, oc, nmv; } oracle[] = {
        {"broken/trimesh_angle_block.STL", 0, 0, 33},
        {"broken/cgal_elephant-with-holes.off", 0, 0, 65},
        {"broken/admesh_hourglass.stl", 0, 72, 0},
        {"broken/igl_truck.obj", 54, 64, 53},
        {"broken/cgal_blobby-shuffled.off", 0, 3069, 0},
        {"more/broken/draco_three_faces_123.obj", 0, 1, 1},
        {"broken/trimesh_cycloidal.ply", 242, 0, 26},
    };
    for (size_t i = 0; i < sizeof oracle / sizeof *oracle; i++) {
        if (!load(oracle[i].f, &m)) continue;
        cg_he_build(&he, &m, NULL, &is, &err);
        CHECK_EQ(is.nonmanifold_edges.n, oracle[i].nme);
        CHECK_EQ(is.orientation_conflicts.n, oracle[i].oc);
        CHECK_EQ(is.nonmanifold_vertices.n, oracle[i].nmv);
        cg_he_issues_free(&is);
        REQUIRE(cg_he_build(&he, &m, &split, NULL, &err) == CG_OK);
        if (cg_he_check(&he, &err) != CG_OK) {
            fprintf(stderr, "   %s: %s\n", oracle[i].f, err.msg);
            t_fail++;
        }
        cg_he_free(&he);
        cg_mesh_free(&m);
    }
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void test_corpus_large(void) {
    cg_mesh m;
    cg_he he = {0};
    cg_he_issues is;
    cg_error err = {0};
    if (!load("large/stanford_dragon_vrip.ply", &m)) return;
    double best = 1e9;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now();
        REQUIRE(cg_he_build(&he, &m, NULL, &is, &err) == CG_OK);
        double t1 = now();
        best = t1 - t0 < best ? t1 - t0 : best;
        if (rep < 2) {
            cg_he_issues_free(&is);
            cg_he_free(&he);
        }
    }
    fprintf(stderr, "   cg_he_build on %u triangles: %.3f s (best of 3)\n", m.nf, best);
    CHECK(cg_he_check(&he, &err) == CG_OK);
    CHECK_EQ(is.degenerate_faces.n, 108);
    CHECK_EQ(cg_he_boundary_loops(&he), 0);
    CHECK_EQ(cg_he_euler(&he), -108);
    CHECK(best < 2.0); /* generous: shared machines; the aim is well under 0.5 s */
    cg_he_issues_free(&is);
    cg_he_free(&he);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_tetrahedron);
    RUN(test_cube_seams);
    RUN(test_quad_cube_and_open);
    RUN(test_joined_tetrahedra);
    RUN(test_bowtie);
    RUN(test_mobius);
    RUN(test_degenerate_and_isolated);
    RUN(test_corpus_manifold);
    RUN(test_corpus_broken);
    RUN(test_corpus_large);
    return TEST_RESULT();
}
