/* test_simplify.c - cg_simplify: face targets, manifold output, error
 * bounds, boundaries, seams (a uv-mapped torus and Spot), sloppy mode. */
#include "test.h"
#include "cg_distance.h"
#include "cg_he.h"
#include "cg_he_edit.h"
#include "cg_io.h"
#include "cg_report.h"
#include "cg_simplify.h"
#include "cg_simplify_within.h"

/* Torus (R=1, r=0.4) on an n x k grid.  With uvs the grid is (n+1) x (k+1)
 * vertices: the wrap-around column and row are split vertices, so the mesh
 * has two uv seams.  Without, the grid is closed by index. */
static void torus(cg_mesh *m, uint32_t n, uint32_t k, int uvs) {
    uint32_t cn = uvs ? n + 1 : n, ck = uvs ? k + 1 : k;
    cg_mesh_init(m);
    cg_mesh_alloc(m, cn * ck, uvs ? CG_ATTR_UV : 0, 2 * n * k, 6 * n * k, 0, NULL);
    for (uint32_t i = 0; i < cn; i++)
        for (uint32_t j = 0; j < ck; j++) {
            double u = 2 * M_PI * (i % n) / n, v = 2 * M_PI * (j % k) / k;
            float *p = m->pos + 3 * (i * ck + j);
            /* a bumpy tube so the quadrics have something to keep */
            double r = 0.4 + 0.03 * sin(5 * u) * cos(3 * v);
            p[0] = (float)((1 + r * cos(v)) * cos(u));
            p[1] = (float)((1 + r * cos(v)) * sin(u));
            p[2] = (float)(r * sin(v));
            if (uvs) { m->uv[2 * (i * ck + j)] = (float)i / n; m->uv[2 * (i * ck + j) + 1] = (float)j / k; }
        }
    uint32_t f = 0;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t j = 0; j < k; j++) {
            uint32_t i1 = uvs ? i + 1 : (i + 1) % n, j1 = uvs ? j + 1 : (j + 1) % k;
            uint32_t a = i * ck + j, b = i1 * ck + j, c = i1 * ck + j1, d = i * ck + j1;
            uint32_t *t = m->corners + 6 * f++;
            t[0] = a; t[1] = b; t[2] = c; t[3] = a; t[4] = c; t[5] = d;
        }
}

/* Flat wavy square, open: one boundary loop. */
static void sheet(cg_mesh *m, uint32_t n) {
    cg_mesh_init(m);
    cg_mesh_alloc(m, (n + 1) * (n + 1), 0, 2 * n * n, 6 * n * n, 0, NULL);
    for (uint32_t i = 0; i <= n; i++)
        for (uint32_t j = 0; j <= n; j++) {
            float *p = m->pos + 3 * (i * (n + 1) + j);
            p[0] = (float)i / n; p[1] = (float)j / n;
            p[2] = (float)(0.05 * sin(6.0 * i / n) * sin(4.0 * j / n));
        }
    for (uint32_t i = 0, f = 0; i < n; i++)
        for (uint32_t j = 0; j < n; j++, f++) {
            uint32_t a = i * (n + 1) + j, b = a + n + 1, *t = m->corners + 6 * f;
            t[0] = a; t[1] = b; t[2] = b + 1; t[3] = a; t[4] = b + 1; t[5] = a + 1;
        }
}

static void report(const cg_mesh *m, cg_report *r) {
    cg_report_options ro = {0};
    cg_error err;
    cg_report_compute(m, &ro, r, &err);
}

static double hausdorff(const cg_mesh *a, const cg_mesh *b, double *mean) {
    cg_distance_options o = {0};
    o.samples = 20000;
    cg_distance_result d;
    cg_error err;
    if (cg_distance_meshes(a, b, &o, &d, &err) != CG_OK) return 1e9;
    if (mean) *mean = d.mean / d.diagonal;
    return d.hausdorff / d.diagonal;
}

/* Largest uv extent of a face: a face that mixed the two sides of a seam
 * spans almost the whole [0,1] range. */
static double max_uv_span(const cg_mesh *m) {
    double s = 0;
    for (uint32_t f = 0; f < m->nf; f++)
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 2; c++) {
                double d = fabs(m->uv[2 * m->corners[3 * f + a] + c] - m->uv[2 * m->corners[3 * f + (a + 1) % 3] + c]);
                if (d > s) s = d;
            }
    return s;
}

static void test_torus_targets(void) {
    cg_mesh m, out;
    torus(&m, 120, 60, 0);
    cg_mesh_init(&out);
    const double ratios[] = {0.5, 0.1, 0.02};
    for (int i = 0; i < 3; i++) {
        cg_simplify_options o = {0};
        o.ratio = ratios[i];
        cg_simplify_stats st;
        cg_error err;
        REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
        uint32_t want = (uint32_t)(ratios[i] * m.nf + 0.5);
        CHECK(out.nf <= want + want / 100 + 1 && out.nf + want / 100 + 1 >= want);
        CHECK_EQ(st.faces_out, out.nf);
        cg_report r;
        report(&out, &r);
        CHECK(r.manifold && r.closed && r.oriented);
        CHECK_EQ(r.genus, 1);
        CHECK_EQ(r.degenerate_faces, 0);
        CHECK_EQ(r.duplicate_faces, 0);
        CHECK(r.volume > 0); /* no flipped faces turning it inside out */
        double mean, h = hausdorff(&m, &out, &mean);
        fprintf(stderr, "   torus %.2f: %u faces, error %.2g, hausdorff %.2g, mean %.2g\n", ratios[i], out.nf,
                st.error, h, mean);
        CHECK(h < (i == 2 ? 0.03 : 0.01));
        CHECK(st.error <= h + 1e-9); /* the RMS plane distance is a lower bound in practice */
        cg_report_free(&r);
    }
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

static void test_error_limit(void) {
    cg_mesh m, out;
    torus(&m, 120, 60, 0);
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.max_error = 1e-3;
    cg_simplify_stats st;
    cg_error err;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    CHECK(st.error <= 1e-3);
    CHECK(out.nf < m.nf / 2);  /* a smooth torus goes far at 1e-3 */
    double h = hausdorff(&m, &out, NULL);
    CHECK(h < 1e-2);
    uint32_t loose = out.nf;
    o.max_error = 1e-4;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    CHECK(st.error <= 1e-4);
    CHECK(out.nf > loose);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

static void test_seams(void) {
    cg_mesh m, out;
    torus(&m, 80, 40, 1);
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.ratio = 0.1;
    cg_simplify_stats st;
    cg_error err;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    REQUIRE(out.uv != NULL);
    cg_report r;
    report(&out, &r);
    /* the seams are stitched (welded report closed) and still split */
    CHECK(r.closed && r.manifold && r.oriented);
    CHECK(r.duplicate_vertices > 0);
    CHECK(max_uv_span(&out) < 0.5);
    CHECK(out.nf <= 641);
    cg_report_free(&r);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

static void test_boundary(void) {
    cg_mesh m, out;
    sheet(&m, 60);
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.ratio = 0.1;
    o.flags = CG_SIMPLIFY_LOCK_BOUNDARY;
    cg_simplify_stats st;
    cg_error err;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    cg_report r;
    cg_report_options ro = {.keep_lists = 1};
    REQUIRE(cg_report_compute(&out, &ro, &r, &err) == CG_OK);
    CHECK(r.manifold && r.oriented);
    CHECK_EQ(r.boundary_loops, 1);
    CHECK_EQ(r.boundary_edges, 240); /* locked: every boundary vertex and edge kept */
    /* and in place: on the square's border */
    int moved = 0;
    for (uint32_t i = 0; i < 2 * r.boundary_edge_list.n; i++) {
        const float *p = out.pos + 3 * r.boundary_edge_list.idx[i];
        if (!(p[0] == 0 || p[0] == 1 || p[1] == 0 || p[1] == 1)) moved++;
    }
    CHECK_EQ(moved, 0);
    cg_report_free(&r);
    /* without the lock the border is still there, simplified by its quadrics */
    o.flags = 0;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    report(&out, &r);
    CHECK(r.manifold && r.boundary_loops == 1);
    CHECK(r.boundary_edges < 240);
    CHECK(hausdorff(&m, &out, NULL) < 0.01);
    cg_report_free(&r);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

static void test_sloppy(void) {
    cg_mesh m, out;
    torus(&m, 120, 60, 0);
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.ratio = 0.05;
    o.flags = CG_SIMPLIFY_SLOPPY;
    cg_simplify_stats st;
    cg_error err;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    CHECK(out.nf <= st.target_faces);
    CHECK(out.nf > st.target_faces / 3);
    CHECK(st.grid > 1);
    CHECK(hausdorff(&m, &out, NULL) < 0.05);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

static void test_collapse_primitive(void) {
    /* A tetrahedron: every collapse would leave two faces back to back. */
    cg_mesh m;
    cg_mesh_init(&m);
    cg_mesh_alloc(&m, 4, 0, 4, 12, 0, NULL);
    const float p[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const uint32_t t[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    memcpy(m.pos, p, sizeof p);
    memcpy(m.corners, t, sizeof t);
    cg_he he = {0};
    cg_error err;
    REQUIRE(cg_he_build(&he, &m, NULL, NULL, &err) == CG_OK);
    for (uint32_t h = 0; h < he.nh; h++) CHECK(!cg_he_collapse_ok(&he, h));
    cg_he_free(&he);
    cg_mesh_free(&m);
    /* An octahedron: collapses are fine and keep a closed manifold. */
    cg_mesh_init(&m);
    cg_mesh_alloc(&m, 6, 0, 8, 24, 0, NULL);
    const float q[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    const uint32_t s[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    memcpy(m.pos, q, sizeof q);
    memcpy(m.corners, s, sizeof s);
    REQUIRE(cg_he_build(&he, &m, NULL, NULL, &err) == CG_OK);
    uint32_t h = 0;
    REQUIRE(cg_he_collapse_ok(&he, h));
    cg_he_collapse(&he, h);
    uint32_t alive = 0;
    for (uint32_t f = 0; f < he.nf; f++) alive += !cg_he_face_is_deleted(&he, f);
    CHECK_EQ(alive, 6);
    /* 5 vertices, 6 faces: the next collapse leaves a valence-3 apex pair */
    int any = 0;
    for (uint32_t g = 0; g < he.nh; g++)
        if (!cg_he_edge_is_deleted(&he, g >> 1) && cg_he_collapse_ok(&he, g)) any = 1;
    CHECK(any);
    cg_he_free(&he);
    cg_mesh_free(&m);
}

static void test_corpus(void) {
    const char *spot = t_data("scans/spot_triangulated.obj");
    if (!spot) NOTE_SKIP_DATA("scans/spot_triangulated.obj");
    else {
        cg_mesh m, out;
        cg_error err;
        REQUIRE(cg_read_file(spot, NULL, &m, &err) == CG_OK);
        cg_mesh_init(&out);
        cg_simplify_options o = {0};
        o.ratio = 0.2;
        cg_simplify_stats st;
        REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
        cg_report r;
        report(&out, &r);
        CHECK(r.closed && r.manifold && r.oriented);
        CHECK(r.duplicate_vertices > 0); /* uv seams still split */
        CHECK(out.nf <= st.target_faces + st.target_faces / 100 + 1);
        CHECK(out.nf + st.target_faces / 100 + 1 >= st.target_faces);
        /* uv islands intact: no face spans far more uv than the input's largest */
        CHECK(max_uv_span(&out) < 2 * max_uv_span(&m) + 0.05);
        double h = hausdorff(&m, &out, NULL);
        fprintf(stderr, "   spot 20%%: %u faces, hausdorff %.2g\n", out.nf, h);
        CHECK(h < 0.01);
        cg_report_free(&r);
        cg_mesh_free(&out);
        cg_mesh_free(&m);
    }
    const char *bun = t_data("scans/stanford_bunny_bun_zipper.ply");
    if (!bun) NOTE_SKIP_DATA("scans/stanford_bunny_bun_zipper.ply");
    else {
        cg_mesh m, out;
        cg_error err;
        REQUIRE(cg_read_file(bun, NULL, &m, &err) == CG_OK);
        cg_mesh_init(&out);
        cg_simplify_options o = {0};
        o.ratio = 0.01;
        cg_simplify_stats st;
        REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
        cg_report r;
        report(&out, &r);
        CHECK(r.manifold && r.oriented);
        CHECK_EQ(r.boundary_loops, 5); /* the holes stay holes */
        CHECK(out.nf <= st.target_faces + st.target_faces / 100 + 1);
        double h = hausdorff(&m, &out, NULL);
        fprintf(stderr, "   bunny 1%%: %u faces, hausdorff %.2g\n", out.nf, h);
        CHECK(h < 0.03);
        cg_report_free(&r);
        cg_mesh_free(&out);
        cg_mesh_free(&m);
    }
}

/* The lean engine splits the big passes between two threads (each takes
 * the collapses on its side of a plane, the edges near it come after):
 * one thread and two must both give a closed manifold torus at the
 * target, seams intact, and about the same error. */
static void test_threads(void) {
    cg_mesh m, out[2];
    torus(&m, 300, 120, 1); /* 72000 faces: big enough for the split */
    double h[2] = {0, 0};
    for (int t = 0; t < 2; t++) {
        cg_mesh_init(&out[t]);
        cg_simplify_options o = {0};
        o.ratio = 0.05;
        o.threads = t + 1;
        cg_simplify_stats st;
        cg_error err;
        REQUIRE(cg_simplify(&m, &out[t], &o, &st, &err) == CG_OK);
        CHECK(out[t].nf <= st.target_faces + st.target_faces / 100 + 1);
        CHECK(out[t].nf + st.target_faces / 100 + 1 >= st.target_faces);
        cg_report r;
        report(&out[t], &r);
        CHECK(r.manifold && r.closed && r.oriented);
        CHECK_EQ(r.genus, 1);
        CHECK_EQ(r.degenerate_faces, 0);
        CHECK(r.volume > 0);
        CHECK(max_uv_span(&out[t]) < 0.5); /* no face across a seam */
        h[t] = hausdorff(&m, &out[t], NULL);
        fprintf(stderr, "   %d thread(s): %u faces, hausdorff %.2g\n", t + 1, out[t].nf, h[t]);
        cg_report_free(&r);
    }
    CHECK(h[1] < 1.5 * h[0] + 1e-4);
    cg_mesh_free(&out[0]);
    cg_mesh_free(&out[1]);
    cg_mesh_free(&m);
}

/* Non-manifold input (a fin on a torus edge, and two tori sharing one
 * vertex) goes to the cg_he engine, which cuts it; manifold input takes
 * the lean engine.  Both must reach the target and give a valid mesh, and
 * the manifold parts must stay manifold. */
static void test_nonmanifold(void) {
    cg_mesh m, out;
    torus(&m, 40, 20, 0);
    cg_mesh_init(&out);
    /* a fin: a third face on the edge (0, 1) */
    cg_mesh fin;
    cg_mesh_init(&fin);
    REQUIRE(cg_mesh_alloc(&fin, m.nv + 1, 0, m.nf + 1, m.ncorners + 3, 0, NULL) == CG_OK);
    memcpy(fin.pos, m.pos, 3 * sizeof(float) * m.nv);
    memcpy(fin.corners, m.corners, sizeof(uint32_t) * m.ncorners);
    fin.pos[3 * m.nv] = 2; fin.pos[3 * m.nv + 1] = 0; fin.pos[3 * m.nv + 2] = 0.5f;
    fin.corners[m.ncorners] = 0; fin.corners[m.ncorners + 1] = 1; fin.corners[m.ncorners + 2] = m.nv;
    /* two tori sharing a vertex: copy the torus, shifted so its vertex 0 lands on vertex 0 */
    cg_mesh bow;
    cg_mesh_init(&bow);
    REQUIRE(cg_mesh_alloc(&bow, 2 * m.nv, 0, 2 * m.nf, 2 * m.ncorners, 0, NULL) == CG_OK);
    for (uint32_t v = 0; v < m.nv; v++)
        for (int k = 0; k < 3; k++) {
            bow.pos[3 * v + k] = m.pos[3 * v + k];
            bow.pos[3 * (m.nv + v) + k] = 2 * m.pos[k] - m.pos[3 * v + k]; /* point mirror through vertex 0 */
        }
    for (uint32_t i = 0; i < m.ncorners; i++) {
        bow.corners[i] = m.corners[i];
        bow.corners[m.ncorners + i] = m.corners[i] + m.nv;
    }
    const cg_mesh *cases[3] = {&m, &fin, &bow};
    for (int i = 0; i < 3; i++) {
        cg_simplify_options o = {0};
        o.ratio = 0.25;
        cg_simplify_stats st;
        cg_error err;
        REQUIRE(cg_simplify(cases[i], &out, &o, &st, &err) == CG_OK);
        CHECK(cg_mesh_validate(&out, &err) == CG_OK);
        uint32_t want = (uint32_t)(0.25 * cases[i]->nf + 0.5);
        CHECK(out.nf <= want + want / 100 + 1);
        CHECK(out.nf > want / 2);
        cg_report r;
        report(&out, &r);
        CHECK_EQ(r.degenerate_faces, 0);
        if (i == 0) CHECK(r.manifold && r.closed && r.oriented);
        fprintf(stderr, "   case %d: %u -> %u faces, manifold %d\n", i, cases[i]->nf, out.nf, r.manifold);
        cg_report_free(&r);
    }
    cg_mesh_free(&bow);
    cg_mesh_free(&fin);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

/* cg_simplify_within keeps the measured Hausdorff distance within the
 * bound: checked with an independent, denser sampling (another seed). */
static void test_within(void) {
    NEED_DATA(path, "scans/stanford_bunny_bun_zipper.ply");
    cg_mesh m, out;
    REQUIRE_READ(path, &m);
    cg_error err = {0};
    const double bounds[] = {0.003, 0.01};
    uint32_t prev = UINT32_MAX;
    for (int k = 0; k < 2; k++) {
        cg_simplify_stats st;
        cg_simplify_within_stats ws;
        cg_mesh_init(&out);
        REQUIRE(cg_simplify_within(&m, &out, NULL, bounds[k], &st, &ws, &err) == CG_OK);
        CHECK(out.nf < m.nf / 4);
        CHECK(out.nf < prev); /* a looser bound keeps fewer faces */
        prev = out.nf;
        CHECK(ws.distance <= bounds[k]);
        CHECK(ws.tries >= 1 && ws.tries <= CG_SIMPLIFY_WITHIN_TRIES);
        cg_distance_options dop = {.samples = 600000, .seed = 12345};
        cg_distance_result r;
        REQUIRE(cg_distance_meshes(&m, &out, &dop, &r, &err) == CG_OK);
        CHECK(r.hausdorff / r.diagonal <= 1.02 * bounds[k]);
        cg_mesh_free(&out);
    }
    /* a bound nothing meets but the input itself: the input, distance 0 */
    cg_simplify_within_stats ws;
    cg_mesh_init(&out);
    REQUIRE(cg_simplify_within(&m, &out, NULL, 1e-9, NULL, &ws, &err) == CG_OK);
    CHECK_EQ(out.nf, m.nf);
    CHECK(ws.distance == 0);
    cg_mesh_free(&out);
    /* with a face target, the target wins when it is the tighter limit */
    cg_simplify_options o = {.target_faces = 20000};
    cg_simplify_stats st;
    cg_mesh_init(&out);
    REQUIRE(cg_simplify_within(&m, &out, &o, 0.05, &st, &ws, &err) == CG_OK);
    CHECK(out.nf >= 19900 && out.nf <= 20200); /* the target, within cg_simplify's 1% */
    CHECK(ws.distance <= 0.05);
    cg_mesh_free(&out);
    CHECK(cg_simplify_within(&m, &out, NULL, 0, NULL, NULL, &err) == CG_ERR_INVALID);
    CHECK(cg_simplify_within(&m, &out, NULL, NAN, NULL, NULL, &err) == CG_ERR_INVALID);
    cg_mesh_free(&m);
}

static void test_bad_options(void) {
    cg_mesh m, out;
    torus(&m, 8, 6, 0);
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.ratio = 2;
    cg_error err;
    CHECK(cg_simplify(&m, &out, &o, NULL, &err) == CG_ERR_INVALID);
    o.ratio = 0;
    CHECK(cg_simplify(&m, &out, &o, NULL, &err) == CG_OK); /* no target: unchanged */
    CHECK_EQ(out.nf, m.nf);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
}

/* The lean engine welds by sorting the vertices into cells of a coarse
 * grid over the bounding box; a cell crowded past its limit (here a small
 * torus next to one far, unused vertex) falls back to hashing.  Either
 * way the uv seams must be welded, so the torus stays one closed piece
 * and no face crosses a seam. */
static void test_crowded_weld(void) {
    cg_mesh t, m, out;
    torus(&t, 60, 24, 1);
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, t.nv + 1, CG_ATTR_UV, t.nf, t.ncorners, 0, NULL) == CG_OK);
    for (uint32_t i = 0; i < 3 * t.nv; i++) m.pos[i] = t.pos[i] * 1e-3f;
    memcpy(m.uv, t.uv, 2 * (size_t)t.nv * sizeof *m.uv);
    memcpy(m.corners, t.corners, t.ncorners * sizeof *m.corners);
    for (int k = 0; k < 3; k++) m.pos[3 * (size_t)t.nv + k] = 1000.0f;
    m.uv[2 * (size_t)t.nv] = m.uv[2 * (size_t)t.nv + 1] = 0;
    cg_mesh_init(&out);
    cg_simplify_options o = {0};
    o.ratio = 0.2;
    cg_simplify_stats st;
    cg_error err;
    REQUIRE(cg_simplify(&m, &out, &o, &st, &err) == CG_OK);
    CHECK(out.nf <= st.target_faces + st.target_faces / 100 + 1);
    cg_report r;
    report(&out, &r);
    CHECK(r.manifold && r.closed && r.oriented);
    CHECK_EQ(r.genus, 1);
    CHECK(max_uv_span(&out) < 0.5);
    cg_report_free(&r);
    cg_mesh_free(&out);
    cg_mesh_free(&m);
    cg_mesh_free(&t);
}

int main(void) {
    RUN(test_collapse_primitive);
    RUN(test_torus_targets);
    RUN(test_error_limit);
    RUN(test_seams);
    RUN(test_boundary);
    RUN(test_sloppy);
    RUN(test_threads);
    RUN(test_nonmanifold);
    RUN(test_within);
    RUN(test_bad_options);
    RUN(test_crowded_weld);
    RUN(test_corpus);
    return TEST_RESULT();
}
