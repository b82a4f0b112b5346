/* test_draco.c - the Draco bridge (bridge/draco/cg_draco.h) through the readers:
 * .drc files and the KHR_draco_mesh_compression glTF primitive decode to
 * the counts MANIFEST.metrics.json lists; point clouds and damaged
 * bitstreams fail with an error. */
#include "cg_io.h"
#include "test.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <stdint.h>

#ifndef CG_HAVE_DRACO
static void test_bridge(void) { NEED_BRIDGE("Draco", 0); }
/* The encoder through the writers: cube_att.obj (uvs, normals, seams) to
 * .drc and Draco glb in memory, read back: the same faces, positions
 * within half a grid step (qp 11 over the 2-wide cube), normals and uvs
 * kept; qp 0 is exact; bad settings and empty meshes are errors. */
static void write_mem(const cg_mesh *m, const char *fmt, const cg_write_options *wo, char **buf, size_t *n,
                      cg_result *r, cg_error *err) {
    FILE *f = open_memstream(buf, n);
    *r = cg_write_stream(m, f, fmt, wo, err);
    fclose(f);
}

static double max_nearest(const cg_mesh *a, const cg_mesh *b) {
    double worst = 0;
    for (uint32_t v = 0; v < a->nv; v++) {
        double best = 1e30;
        for (uint32_t w = 0; w < b->nv; w++) {
            double s = 0;
            for (int c = 0; c < 3; c++) {
                double d = fabs((double)a->pos[3 * v + c] - b->pos[3 * w + c]);
                if (d > s) s = d;
            }
            if (s < best) best = s;
        }
        if (best > worst) worst = best;
    }
    return worst;
}

static void test_encode(void) {
    NEED_DATA(po, "formats/draco/cube_att.obj");
    cg_mesh o, d;
    cg_error err = {0};
    REQUIRE(cg_read_file(po, NULL, &o, &err) == CG_OK);
    cg_write_options wo = {.draco_encode = cg_draco_encode};
    const char *fmts[] = {"drc", "glb", "gltf"};
    for (int qp = 0; qp <= 11; qp += 11)
        for (int k = 0; k < 3; k++) {
            char *buf = NULL;
            size_t n = 0;
            cg_result r;
            wo.draco = k > 0;
            wo.draco_settings.qp = qp ? qp : CG_DRACO_NONE;
            write_mem(&o, fmts[k], &wo, &buf, &n, &r, &err);
            if (r != CG_OK) fprintf(stderr, "   %s: %s\n", fmts[k], err.msg);
            REQUIRE(r == CG_OK);
            REQUIRE(cg_read_memory_opts((const uint8_t *)buf, n, "t", NULL, &ro, &d, &err) == CG_OK);
            CHECK_EQ(d.nf, o.nf);
            CHECK(d.nrm && d.uv);
            double e = max_nearest(&o, &d), step = qp ? 2.0 / ((1 << qp) - 1) : 0;
            CHECK(e <= step / 2 + 1e-6);
            if (!qp) CHECK(e == 0);
            cg_mesh_free(&d);
            free(buf);
        }
    /* errors: out-of-range bits, and a mesh without triangles */
    char *buf = NULL;
    size_t n = 0;
    cg_result r;
    wo.draco = 0;
    wo.draco_settings.qp = 31;
    write_mem(&o, "drc", &wo, &buf, &n, &r, &err);
    CHECK(r == CG_ERR_INVALID && strstr(err.msg, "position quantisation") != NULL);
    free(buf);
    cg_mesh e;
    cg_mesh_init(&e);
    wo.draco_settings.qp = 0;
    buf = NULL;
    write_mem(&e, "drc", &wo, &buf, &n, &r, &err);
    CHECK(r == CG_ERR_INVALID && strstr(err.msg, "no triangles") != NULL);
    free(buf);
    cg_mesh_free(&o);
}

int main(void) {
    RUN(test_bridge);
    return TEST_RESULT();
}
#else
#include "cg_draco.h"

static const cg_read_options ro = {.draco_decode = cg_draco_decode};

typedef struct expect {
    const char *file;
    uint32_t nv, nf;
    int nrm, uv;
} expect;

static const expect meshes[] = {
    {"formats/gltf/Box_Draco.glb", 24, 12, 1, 0},
    {"formats/draco/cube_att.drc", 24, 12, 1, 1},
    {"formats/draco/bunny_gltf.drc", 34834, 69451, 1, 0},
    {"formats/draco/test_nm.obj.edgebreaker.cl10.2.2.drc", 99, 170, 1, 0},
    {"more/formats/draco/test_nm.obj.sequential.1.1.0.drc", 97, 170, 1, 0},
    {"more/formats/draco/car.drc", 1856, 1744, 1, 1},
    {"more/formats/draco/octagon_preserved.drc", 16, 6, 0, 0},
    {"more/formats/draco/cube_att.obj.edgebreaker.cl4.2.2.drc", 24, 12, 1, 1},
};

static void test_counts(void) {
    for (size_t i = 0; i < sizeof meshes / sizeof meshes[0]; i++) {
        const expect *e = &meshes[i];
        const char *p = t_data(e->file);
        if (!p) { NOTE_SKIP_DATA(e->file); continue; }
        cg_mesh m;
        cg_error err = {0};
        if (cg_read_file_opts(p, NULL, &ro, &m, &err) != CG_OK) {
            fprintf(stderr, "   %s: %s\n", e->file, err.msg);
            CHECK(0);
            continue;
        }
        CHECK_EQ(m.nv, e->nv);
        CHECK_EQ(m.nf, e->nf);
        CHECK_EQ(m.nrm != NULL, e->nrm);
        CHECK_EQ(m.uv != NULL, e->uv);
        cg_mesh_free(&m);
    }
}

/* Box_Draco is the unit cube centred at the origin. */
static void test_box(void) {
    NEED_DATA(p, "formats/gltf/Box_Draco.glb");
    cg_mesh m;
    cg_error err = {0};
    REQUIRE(cg_read_file_opts(p, NULL, &ro, &m, &err) == CG_OK);
    float lo = FLT_MAX, hi = -FLT_MAX;
    for (uint32_t i = 0; i < 3 * m.nv; i++) {
        if (m.pos[i] < lo) lo = m.pos[i];
        if (m.pos[i] > hi) hi = m.pos[i];
    }
    CHECK_NEAR(lo, -0.5, 1e-3);
    CHECK_NEAR(hi, 0.5, 1e-3);
    for (uint32_t v = 0; v < m.nv; v++) {
        const float *n = m.nrm + 3 * v;
        CHECK_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1, 1e-3);
    }
    cg_mesh_free(&m);
}

/* cube_att.drc decodes to the positions of its OBJ source (within quantisation). */
static void test_cube_matches_obj(void) {
    NEED_DATA(pd, "formats/draco/cube_att.drc");
    NEED_DATA(po, "formats/draco/cube_att.obj");
    cg_mesh d, o;
    cg_error err = {0};
    REQUIRE(cg_read_file_opts(pd, NULL, &ro, &d, &err) == CG_OK);
    REQUIRE(cg_read_file(po, NULL, &o, &err) == CG_OK);
    int all = 1;
    for (uint32_t v = 0; v < d.nv; v++) {
        double best = 1e30;
        for (uint32_t w = 0; w < o.nv; w++) {
            double s = 0;
            for (int c = 0; c < 3; c++) s += (d.pos[3 * v + c] - o.pos[3 * w + c]) * (d.pos[3 * v + c] - o.pos[3 * w + c]);
            if (s < best) best = s;
        }
        all &= best < 1e-4;
    }
    CHECK(all);
    cg_mesh_free(&d);
    cg_mesh_free(&o);
}

static void test_errors(void) {
    const char *pcs[] = {"formats/draco/pc_color.drc", "more/formats/draco/pc_kd_color.drc"};
    cg_mesh m;
    cg_error err = {0};
    for (int i = 0; i < 2; i++) {
        const char *p = t_data(pcs[i]);
        if (!p) { NOTE_SKIP_DATA(pcs[i]); continue; }
        CHECK(cg_read_file_opts(p, NULL, &ro, &m, &err) == CG_ERR_PARSE);
        CHECK(strstr(err.msg, "no faces") != NULL);
        CHECK(m.pos == NULL);
    }
    /* truncated and damaged bitstreams: an error or a valid mesh, never a crash */
    NEED_DATA(p, "formats/draco/cube_att.drc");
    FILE *f = fopen(p, "rb");
    REQUIRE(f);
    uint8_t buf[4096];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    int fails = 0;
    for (size_t k = 5; k < n; k++) {
        cg_result r = cg_read_memory_opts(buf, k, "t.drc", "drc", &ro, &m, &err);
        fails += r != CG_OK;
        if (r == CG_OK) cg_mesh_free(&m);
    }
    CHECK(fails > 0);
    uint8_t h[4096];
    uint32_t seed = 7;
    for (int it = 0; it < 500; it++) {
        memcpy(h, buf, n);
        seed = seed * 1103515245u + 12345u;
        h[5 + (seed >> 8) % (n - 5)] ^= (uint8_t)(1u << ((seed >> 20) & 7));
        if (cg_read_memory_opts(h, n, "t.drc", "drc", &ro, &m, &err) == CG_OK) cg_mesh_free(&m);
    }
    /* the glTF names the Draco attribute ids: a wrong one is an error */
    CHECK(cg_draco_decode(buf, n, "t.drc", (const int32_t[]){99, -1, -1, -1}, &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "unique id 99") != NULL);
}

/* The encoder through the writers: cube_att.obj (uvs, normals, seams) to
 * .drc and Draco glb in memory, read back: the same faces, positions
 * within half a grid step (qp 11 over the 2-wide cube), normals and uvs
 * kept; qp 0 is exact; bad settings and empty meshes are errors. */
static void write_mem(const cg_mesh *m, const char *fmt, const cg_write_options *wo, char **buf, size_t *n,
                      cg_result *r, cg_error *err) {
    FILE *f = open_memstream(buf, n);
    *r = cg_write_stream(m, f, fmt, wo, err);
    fclose(f);
}

static double max_nearest(const cg_mesh *a, const cg_mesh *b) {
    double worst = 0;
    for (uint32_t v = 0; v < a->nv; v++) {
        double best = 1e30;
        for (uint32_t w = 0; w < b->nv; w++) {
            double s = 0;
            for (int c = 0; c < 3; c++) {
                double d = fabs((double)a->pos[3 * v + c] - b->pos[3 * w + c]);
                if (d > s) s = d;
            }
            if (s < best) best = s;
        }
        if (best > worst) worst = best;
    }
    return worst;
}

static void test_encode(void) {
    NEED_DATA(po, "formats/draco/cube_att.obj");
    cg_mesh o, d;
    cg_error err = {0};
    REQUIRE(cg_read_file(po, NULL, &o, &err) == CG_OK);
    cg_write_options wo = {.draco_encode = cg_draco_encode};
    const char *fmts[] = {"drc", "glb", "gltf"};
    for (int qp = 0; qp <= 11; qp += 11)
        for (int k = 0; k < 3; k++) {
            char *buf = NULL;
            size_t n = 0;
            cg_result r;
            wo.draco = k > 0;
            wo.draco_settings.qp = qp ? qp : CG_DRACO_NONE;
            write_mem(&o, fmts[k], &wo, &buf, &n, &r, &err);
            if (r != CG_OK) fprintf(stderr, "   %s: %s\n", fmts[k], err.msg);
            REQUIRE(r == CG_OK);
            REQUIRE(cg_read_memory_opts((const uint8_t *)buf, n, "t", NULL, &ro, &d, &err) == CG_OK);
            CHECK_EQ(d.nf, o.nf);
            CHECK(d.nrm && d.uv);
            double e = max_nearest(&o, &d), step = qp ? 2.0 / ((1 << qp) - 1) : 0;
            CHECK(e <= step / 2 + 1e-6);
            if (!qp) CHECK(e == 0);
            cg_mesh_free(&d);
            free(buf);
        }
    /* errors: out-of-range bits, and a mesh without triangles */
    char *buf = NULL;
    size_t n = 0;
    cg_result r;
    wo.draco = 0;
    wo.draco_settings.qp = 31;
    write_mem(&o, "drc", &wo, &buf, &n, &r, &err);
    CHECK(r == CG_ERR_INVALID && strstr(err.msg, "position quantisation") != NULL);
    free(buf);
    cg_mesh e;
    cg_mesh_init(&e);
    wo.draco_settings.qp = 0;
    buf = NULL;
    write_mem(&e, "drc", &wo, &buf, &n, &r, &err);
    CHECK(r == CG_ERR_INVALID && strstr(err.msg, "no triangles") != NULL);
    free(buf);
    cg_mesh_free(&o);
}

int main(void) {
    RUN(test_counts);
    RUN(test_box);
    RUN(test_cube_matches_obj);
    RUN(test_errors);
    RUN(test_encode);
    return TEST_RESULT();
}
#endif
