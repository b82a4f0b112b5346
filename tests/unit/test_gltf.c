/* test_gltf.c - the glTF reader (lib/io/io_gltf.c) and the JSON parser (lib/io/cg_json.c).
 *
 * Corpus files are checked against MANIFEST.metrics.json (vertices, faces,
 * bounding box of the flattened scene).  A synthetic GLB built here checks
 * what the corpus cannot pin down: strip/fan winding, TRS with quaternions,
 * a mirroring node, the normal matrix, sparse accessors, normalized colours,
 * skipped LINES; then corrupted variants of it must fail cleanly (run this
 * under -fsanitize=address,undefined to make "cleanly" mean something). */
#include "cg_io.h"
#include "cg_json.h"
#include "test.h"

#include <float.h>
#include <stdint.h>

/* ---- JSON --------------------------------------------------------------------------- */

static int json_ok(const char *s) {
    cg_json_doc d;
    cg_error err = {0};
    cg_result r = cg_json_parse((const uint8_t *)s, strlen(s), "t", 0, &d, &err);
    cg_json_free(&d);
    if (r != CG_OK) CHECK(strstr(err.msg, "t: byte ") == err.msg);
    return r == CG_OK;
}

static void test_json(void) {
    const char *s = "{\"a\": [1, -2.5e3, true, false, null, \"\\u00e9\\ud83d\\ude00\\n\"], \"b\": {}}";
    cg_json_doc d;
    cg_error err = {0};
    REQUIRE(cg_json_parse((const uint8_t *)s, strlen(s), "t", 0, &d, &err) == CG_OK);
    const cg_json_value *root = cg_json_root(&d), *a = cg_json_get(&d, root, "a");
    REQUIRE(a && a->type == CG_JSON_ARRAY && a->len == 6);
    CHECK(cg_json_at(&d, a, 0)->num == 1.0);
    CHECK(cg_json_at(&d, a, 1)->num == -2500.0);
    CHECK(cg_json_at(&d, a, 2)->type == CG_JSON_TRUE);
    CHECK(cg_json_at(&d, a, 4)->type == CG_JSON_NULL);
    CHECK(!strcmp(cg_json_str(&d, cg_json_at(&d, a, 5)), "\xc3\xa9\xf0\x9f\x98\x80\n"));
    CHECK(cg_json_get(&d, root, "b")->type == CG_JSON_OBJECT);
    CHECK(cg_json_get(&d, root, "c") == NULL);
    cg_json_free(&d);

    CHECK(json_ok("[]") && json_ok(" {} ") && json_ok("0") && json_ok("-0.0e+1") && json_ok("\"\xe2\x82\xac\""));
    const char *bad[] = {"[1,]", "{\"a\":1,}", "01", "1.", ".5", "+1", "1e", "NaN", "[1 2]", "{\"a\" 1}", "{1:2}",
                         "\"\\x\"", "\"\\u12\"", "\"\\ud800\"", "\"\\udc00x\"", "\"a\nb\"", "\"\xc0\xaf\"",
                         "\"\xed\xa0\x80\"", "\"\xf4\x90\x80\x80\"", "\"\x80\"", "[", "\"abc", "{} x", "tru",
                         "\xef\xbb\xbf{}", "1e999", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        if (json_ok(bad[i])) { fprintf(stderr, "   accepted bad JSON: %s\n", bad[i]); CHECK(0); }
    char deep[200];
    memset(deep, '[', 100);
    memset(deep + 100, ']', 100);
    cg_result r = cg_json_parse((const uint8_t *)deep, sizeof deep, "t", 0, &d, &err);
    CHECK(r == CG_ERR_PARSE && strstr(err.msg, "nesting"));
    CHECK(json_ok("[[[[[[[[[[1]]]]]]]]]]"));
}

/* ---- corpus ---------------------------------------------------------------------------- */

typedef struct expect {
    const char *file;
    uint32_t nv, nf;
    float lo[3], hi[3];
} expect;

static const expect corpus[] = {
    {"formats/gltf/2CylinderEngine.glb", 84657, 121496, {-371.692f, -180.972f, -140}, {371.692f, 92.0416f, 128}},
    {"formats/gltf/trimesh_nested.glb", 72, 36, {-1.16701f, -2.3366f, -0.269381f}, {0.269381f, 1, 0.269381f}},
    {"formats/gltf/CesiumMilkTruck/CesiumMilkTruck.gltf", 3564, 3624, {-2.43091f, 0.00145189f, -1.396f},
     {2.438f, 2.58437f, 1.396f}},
    {"formats/gltf/CubeScaledInstances/cube_att.gltf", 96, 48, {-2, 0, 0}, {4, 6, 4}},
    {"more/formats/gltf/SpheresScaledInstances/spheres_scaled_instances.gltf", 693, 672, {-3, -3, -3}, {3, 3, 3}},
    {"more/formats/gltf/TestScene/TestScene.gltf", 836, 1096, {-5, -0.685001f, -5}, {5, 1.86791f, 5}},
    {"more/formats/gltf/three_meshes/three_meshes_two_materials_one_no_material.gltf", 72, 36, {-0.5f, -4.5f, -0.5f},
     {0.5f, 1.5f, 0.5f}},
    {"more/formats/gltf/trimesh_simple_pole.glb", 936, 580, {-0.5f, 0, -6}, {0.5f, 20.5f, 6}},
    {"more/formats/gltf/trimesh_pins.glb", 1698, 3408, {-63.2372f, 8.69099f, 190.167f}, {190.763f, 262.691f, 215.567f}},
    {"more/formats/gltf/Duck.glb", 2399, 4212, {-0.692985f, 0.0992937f, -0.613282f}, {0.961799f, 1.6397f, 0.539252f}},
    {"broken/trimesh_boolean.glb", 2020, 3936, {-2.5f, -1.25f, -1}, {3.20711f, 1.25f, 2.375f}},
    {"more/broken/trimesh_no_indices_3storybuilding.glb", 216, 72, {-23.2071f, -1.40691e-14f, 0}, {32.873f, 9, 63.3614f}},
};

static void bbox(const cg_mesh *m, float lo[3], float hi[3]) {
    for (int c = 0; c < 3; c++) lo[c] = FLT_MAX, hi[c] = -FLT_MAX;
    for (uint32_t v = 0; v < m->nv; v++)
        for (int c = 0; c < 3; c++) {
            float x = m->pos[3 * v + c];
            if (x < lo[c]) lo[c] = x;
            if (x > hi[c]) hi[c] = x;
        }
}

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof corpus / sizeof corpus[0]; i++) {
        const expect *e = &corpus[i];
        const char *p = t_data(e->file);
        if (!p) { NOTE_SKIP_DATA(e->file); continue; }
        cg_mesh m;
        cg_error err = {0};
        if (cg_read_file(p, NULL, &m, &err) != CG_OK) {
            fprintf(stderr, "   %s: %s\n", e->file, err.msg);
            CHECK(0);
            continue;
        }
        CHECK_EQ(m.nv, e->nv);
        CHECK_EQ(m.nf, e->nf);
        CHECK(m.offsets == NULL);
        float lo[3], hi[3];
        bbox(&m, lo, hi);
        for (int c = 0; c < 3; c++) {
            double tol = 1e-5 * (fabs(e->hi[c] - e->lo[c]) + fabs(e->lo[c]) + fabs(e->hi[c]) + 1);
            CHECK_NEAR(lo[c], e->lo[c], tol);
            CHECK_NEAR(hi[c], e->hi[c], tol);
        }
        cg_mesh_free(&m);
    }
    /* CubeScaledInstances: one 24-vertex cube under nodes scaled 1, 4, 2, 3
     * (one of them translated by +2 y, one by +-2 x): the four instances'
     * extents along x are 1, 4, 2, 3 in file order */
    const char *p = t_data("formats/gltf/CubeScaledInstances/cube_att.gltf");
    if (!p) NOTE_SKIP_DATA("formats/gltf/CubeScaledInstances/cube_att.gltf");
    else {
        cg_mesh m;
        cg_error err = {0};
        REQUIRE(cg_read_file(p, NULL, &m, &err) == CG_OK);
        REQUIRE(m.nv == 96);
        const float want[4] = {1, 4, 2, 3};
        for (int k = 0; k < 4; k++) {
            float lo = FLT_MAX, hi = -FLT_MAX;
            for (uint32_t v = 24 * k; v < 24u * (k + 1); v++) {
                if (m.pos[3 * v] < lo) lo = m.pos[3 * v];
                if (m.pos[3 * v] > hi) hi = m.pos[3 * v];
            }
            CHECK_NEAR(hi - lo, want[k], 1e-6);
        }
        CHECK(m.nrm && m.uv);
        cg_mesh_free(&m);
    }
}

/* Draco without the bridge: a clear error, not a crash. */
static void test_no_draco(void) {
    const char *p = t_data("formats/gltf/Box_Draco.glb"), *q = t_data("formats/draco/cube_att.drc");
    if (!p) NOTE_SKIP_DATA("formats/gltf/Box_Draco.glb");
    if (!q) NOTE_SKIP_DATA("formats/draco/cube_att.drc");
    cg_mesh m;
    cg_error err = {0};
    if (p) {
        CHECK(cg_read_file(p, NULL, &m, &err) == CG_ERR_UNSUPPORTED);
        CHECK(strstr(err.msg, "KHR_draco_mesh_compression needs the Draco bridge") != NULL);
    }
    if (q) {
        CHECK(cg_read_file(q, NULL, &m, &err) == CG_ERR_UNSUPPORTED);
        CHECK(strstr(err.msg, "Draco bridge") != NULL);
    }
    /* and writing without the encoder hook: said, nothing half-written */
    const char *o = t_data("formats/draco/cube_att.obj");
    if (!o) { NOTE_SKIP_DATA("formats/draco/cube_att.obj"); return; }
    REQUIRE(cg_read_file(o, NULL, &m, &err) == CG_OK);
    const cg_write_options wo = {.draco = 1};
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    CHECK(cg_write_stream(&m, f, "drc", NULL, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "Draco (.drc) output needs the Draco bridge") != NULL);
    CHECK(cg_write_stream(&m, f, "glb", &wo, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "KHR_draco_mesh_compression output needs the Draco bridge") != NULL);
    fclose(f);
    CHECK(n == 0);
    free(buf);
    cg_mesh_free(&m);
}

/* ---- synthetic GLB ---------------------------------------------------------------------- */

static const char base_json[] =
    "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[3]}],"
    "\"nodes\":[{\"mesh\":0,\"translation\":[10,0,0],\"scale\":[2,1,1]},{\"mesh\":1,\"scale\":[-1,1,1]},"
    "{\"mesh\":0,\"rotation\":[0,0,0.70710678118654752,0.70710678118654752]},"
    "{\"children\":[0,1,2],\"translation\":[0,0,5]}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"indices\":2,\"mode\":5}]},"
    "{\"primitives\":[{\"attributes\":{\"POSITION\":5,\"COLOR_0\":4},\"indices\":3,\"mode\":6},"
    "{\"attributes\":{\"POSITION\":0},\"mode\":1}]}],"
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
    "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
    "{\"bufferView\":2,\"componentType\":5123,\"count\":4,\"type\":\"SCALAR\"},"
    "{\"bufferView\":3,\"componentType\":5121,\"count\":4,\"type\":\"SCALAR\"},"
    "{\"bufferView\":4,\"componentType\":5121,\"normalized\":true,\"count\":4,\"type\":\"VEC4\"},"
    "{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"sparse\":{\"count\":1,"
    "\"indices\":{\"bufferView\":5,\"componentType\":5121},\"values\":{\"bufferView\":6}}}],"
    "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":48},"
    "{\"buffer\":0,\"byteOffset\":96,\"byteLength\":8},{\"buffer\":0,\"byteOffset\":104,\"byteLength\":4},"
    "{\"buffer\":0,\"byteOffset\":108,\"byteLength\":16},{\"buffer\":0,\"byteOffset\":124,\"byteLength\":1},"
    "{\"buffer\":0,\"byteOffset\":128,\"byteLength\":12}],"
    "\"buffers\":[{\"byteLength\":140}]}";

static void put_f32(uint8_t *p, float f) { memcpy(p, &f, 4); } /* the test host is little-endian */

static void make_bin(uint8_t bin[140]) {
    static const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    memset(bin, 0, 140);
    for (int i = 0; i < 12; i++) put_f32(bin + 4 * i, pos[i]);
    for (int v = 0; v < 4; v++) {
        put_f32(bin + 48 + 12 * v, 0.70710678f);
        put_f32(bin + 52 + 12 * v, 0.70710678f);
    }
    static const uint16_t strip[4] = {0, 1, 3, 2};
    memcpy(bin + 96, strip, 8);
    static const uint8_t fan[4] = {0, 1, 2, 3}, col[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 51, 51, 51, 0};
    memcpy(bin + 104, fan, 4);
    memcpy(bin + 108, col, 16);
    bin[124] = 2;
    put_f32(bin + 128, 5), put_f32(bin + 132, 5), put_f32(bin + 136, 0);
}

/* GLB with the JSON (space padded) and the BIN chunk; caller frees. */
static uint8_t *make_glb(const char *json, const uint8_t *bin, uint32_t nbin, size_t *n) {
    uint32_t nj = (uint32_t)strlen(json), pj = (nj + 3) & ~3u, pb = (nbin + 3) & ~3u;
    uint32_t total = 12 + 8 + pj + (bin ? 8 + pb : 0);
    uint8_t *g = calloc(1, total);
    uint32_t h[3] = {0x46546c67u, 2, total}, cj[2] = {pj, 0x4e4f534au}, cb[2] = {pb, 0x004e4942u};
    memcpy(g, h, 12);
    memcpy(g + 12, cj, 8);
    memset(g + 20, ' ', pj);
    memcpy(g + 20, json, nj);
    if (bin) {
        memcpy(g + 20 + pj, cb, 8);
        memcpy(g + 28 + pj, bin, nbin);
    }
    *n = total;
    return g;
}

/* base_json with the first `from` replaced by `to`. */
static char *edit(const char *from, const char *to) {
    const char *at = strstr(base_json, from);
    if (!at) { fprintf(stderr, "   test bug: '%s' not in the JSON\n", from); exit(2); }
    size_t a = (size_t)(at - base_json), nf = strlen(from), nt = strlen(to), n = strlen(base_json);
    char *s = malloc(n - nf + nt + 1);
    memcpy(s, base_json, a);
    memcpy(s + a, to, nt);
    memcpy(s + a + nt, at + nf, n - a - nf + 1);
    return s;
}

static cg_result read_glb(const char *json, const uint8_t *bin, cg_mesh *m, cg_error *err) {
    size_t n;
    uint8_t *g = make_glb(json, bin, 140, &n);
    cg_result r = cg_read_memory(g, n, "t.glb", NULL, m, err);
    free(g);
    return r;
}

static void tri_normal(const cg_mesh *m, uint32_t f, double n[3]) {
    const uint32_t *c = cg_mesh_face(m, f);
    const float *a = m->pos + 3 * c[0], *b = m->pos + 3 * c[1], *d = m->pos + 3 * c[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    n[0] = u[1] * v[2] - u[2] * v[1], n[1] = u[2] * v[0] - u[0] * v[2], n[2] = u[0] * v[1] - u[1] * v[0];
}

static void test_synthetic(void) {
    uint8_t bin[140];
    make_bin(bin);
    cg_mesh m;
    cg_error err = {0};
    if (read_glb(base_json, bin, &m, &err) != CG_OK) fprintf(stderr, "   %s\n", err.msg);
    REQUIRE(m.nv == 12);
    CHECK_EQ(m.nf, 6); /* strip 2 + fan 2 + strip 2; the LINES primitive is skipped */
    /* node0: scale (2,1,1), translate (10,0,5) */
    CHECK_NEAR(m.pos[0], 10, 1e-6); CHECK_NEAR(m.pos[2], 5, 1e-6);
    CHECK_NEAR(m.pos[3], 12, 1e-6);
    /* normal (1,1,0)/sqrt2 through the inverse transpose of diag(2,1,1) */
    REQUIRE(m.nrm != NULL);
    CHECK_NEAR(m.nrm[0], 1 / sqrt(5.0), 1e-6); CHECK_NEAR(m.nrm[1], 2 / sqrt(5.0), 1e-6); CHECK_NEAR(m.nrm[2], 0, 1e-6);
    CHECK(m.nrm[12] == 0 && m.nrm[14] == 0); /* mesh 1 has no normals: zeros */
    /* node1: sparse vertex 2 = (5,5,0), mirrored in x */
    CHECK_NEAR(m.pos[3 * 6], -5, 1e-6); CHECK_NEAR(m.pos[3 * 6 + 1], 5, 1e-6); CHECK_NEAR(m.pos[3 * 6 + 2], 5, 1e-6);
    /* node2: rotation by 90 degrees about z: (1,0,0) -> (0,1,0) */
    CHECK_NEAR(m.pos[3 * 9], 0, 1e-6); CHECK_NEAR(m.pos[3 * 9 + 1], 1, 1e-6); CHECK_NEAR(m.pos[3 * 9 + 2], 5, 1e-6);
    /* colours: normalized u8 on mesh 1, white elsewhere */
    REQUIRE(m.col != NULL);
    CHECK(m.col[0] == 1 && m.col[1] == 1 && m.col[3] == 1);
    CHECK(m.col[16] == 1 && m.col[17] == 0 && m.col[19] == 1);
    CHECK_NEAR(m.col[16 + 12], 0.2, 1e-7); CHECK(m.col[16 + 15] == 0);
    CHECK(m.uv == NULL);
    /* strips, fans and the mirrored instance all face +z */
    for (uint32_t f = 0; f < m.nf; f++) {
        double n[3];
        tri_normal(&m, f, n);
        CHECK(n[2] > 0);
    }
    CHECK_EQ(m.ngroup_names, 3);
    CHECK(m.material == NULL);
    cg_mesh_free(&m);

    /* a subtree under two parents is two instances; NUL padding of the JSON chunk is tolerated */
    char *js2 = NULL;
    for (int pad = 0; pad < 2; pad++) { /* a JSON length that leaves padding bytes */
        free(js2);
        js2 = edit("{\"children\":[0,1,2],\"translation\":[0,0,5]}],",
                   pad ? "{\"children\":[0,1,2,4],\"translation\":[0,0,5]},{\"name\":\"again\",\"children\":[1]}], "
                       : "{\"children\":[0,1,2,4],\"translation\":[0,0,5]},{\"name\":\"again\",\"children\":[1]}],");
        if (strlen(js2) % 4) break;
    }
    size_t n2;
    uint8_t *g2 = make_glb(js2, bin, 140, &n2);
    uint32_t jl;
    memcpy(&jl, g2 + 12, 4);
    REQUIRE(jl > strlen(js2));
    g2[20 + jl - 1] = 0; /* the last padding byte becomes a NUL */
    cg_result r2 = cg_read_memory(g2, n2, "t.glb", NULL, &m, &err);
    if (r2 != CG_OK) fprintf(stderr, "   %s\n", err.msg);
    CHECK(r2 == CG_OK);
    if (r2 == CG_OK) {
        CHECK_EQ(m.nv, 16); /* node 1 (the fan) twice */
        CHECK_EQ(m.nf, 8);
        CHECK_EQ(m.ngroup_names, 3); /* the group is the mesh's node, reached twice */
        cg_mesh_free(&m);
    }
    free(g2);
    free(js2);

    /* the same as a .gltf with a base64 data: URI */
    static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *uri = malloc(200 + 4 * 140 / 3 + 4), *o = uri;
    o += sprintf(o, "{\"byteLength\":140,\"uri\":\"data:application/octet-stream;base64,");
    for (int i = 0; i < 140; i += 3) {
        uint32_t v = (uint32_t)bin[i] << 16 | (i + 1 < 140 ? bin[i + 1] << 8 : 0) | (i + 2 < 140 ? bin[i + 2] : 0);
        *o++ = b64[v >> 18], *o++ = b64[(v >> 12) & 63];
        *o++ = i + 1 < 140 ? b64[(v >> 6) & 63] : '=';
        *o++ = i + 2 < 140 ? b64[v & 63] : '=';
    }
    strcpy(o, "\"}");
    char *js = edit("{\"byteLength\":140}", uri);
    REQUIRE(cg_read_memory((const uint8_t *)js, strlen(js), "t.gltf", NULL, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 12);
    CHECK_EQ(m.nf, 6);
    CHECK_NEAR(m.pos[3 * 6], -5, 1e-6);
    cg_mesh_free(&m);
    free(js);
    /* external buffers cannot be found for stdin */
    js = edit("{\"byteLength\":140}", "{\"byteLength\":140,\"uri\":\"x.bin\"}");
    CHECK(cg_read_memory((const uint8_t *)js, strlen(js), "<stdin>", NULL, &m, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "buffers[0].uri") && strstr(err.msg, "stdin"));
    CHECK(cg_read_memory((const uint8_t *)js, strlen(js), "/nonexistent/t.gltf", NULL, &m, &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "buffers[0].uri") != NULL);
    free(js);
    free(uri);
}

/* Each edit of the JSON must fail with an error that names `want`. */
static void expect_fail(const char *from, const char *to, const uint8_t *bin, const char *want) {
    char *js = edit(from, to);
    cg_mesh m;
    cg_error err = {0};
    cg_result r = read_glb(js, bin, &m, &err);
    if (r == CG_OK || !strstr(err.msg, want)) {
        fprintf(stderr, "   edit '%s' -> '%s': %s (wanted '%s')\n", from, to, r == CG_OK ? "accepted" : err.msg, want);
        CHECK(0);
    } else {
        CHECK(m.nv == 0 && m.pos == NULL);
    }
    if (r == CG_OK) cg_mesh_free(&m);
    free(js);
}

static void test_corrupt(void) {
    uint8_t bin[140];
    make_bin(bin);
    size_t n;
    uint8_t *g = make_glb(base_json, bin, 140, &n);
    cg_mesh m;
    cg_error err = {0};
    /* every truncation fails, none crashes */
    int fails = 0;
    for (size_t k = 0; k < n; k++) fails += cg_read_memory(g, k, "t.glb", "gltf", &m, &err) != CG_OK;
    CHECK_EQ(fails, n);
    CHECK(cg_read_memory(g, 7, "t.glb", "gltf", &m, &err) == CG_ERR_PARSE && strstr(err.msg, "byte 0: truncated"));
    /* header length past the end; chunk length past the end */
    uint8_t *h = malloc(n);
    memcpy(h, g, n);
    h[8] += 4;
    CHECK(cg_read_memory(h, n, "t.glb", NULL, &m, &err) == CG_ERR_PARSE && strstr(err.msg, "byte 8:"));
    memcpy(h, g, n);
    h[12 + 3] = 0x40;
    CHECK(cg_read_memory(h, n, "t.glb", NULL, &m, &err) == CG_ERR_PARSE && strstr(err.msg, "byte 12: chunk 0"));
    /* a flipped byte anywhere must not crash (it may still read) */
    uint32_t seed = 12345;
    for (int it = 0; it < 3000; it++) {
        memcpy(h, g, n);
        seed = seed * 1103515245u + 12345u;
        size_t at = (seed >> 8) % n;
        seed = seed * 1103515245u + 12345u;
        h[at] ^= (uint8_t)(1u << ((seed >> 16) & 7));
        if (cg_read_memory(h, n, "t.glb", NULL, &m, &err) == CG_OK) cg_mesh_free(&m);
    }
    free(h);
    free(g);

    /* semantic errors, each named by its JSON path */
    expect_fail("\"count\":4,\"type\":\"VEC3\"}", "\"count\":5,\"type\":\"VEC3\"}", bin, "accessors[0]: byteOffset 0 + 5");
    expect_fail("\"byteOffset\":48,\"byteLength\":48", "\"byteOffset\":100,\"byteLength\":48", bin,
                "bufferViews[1]: byteOffset 100 + byteLength 48 exceeds");
    expect_fail("{\"bufferView\":0,\"componentType\":5126", "{\"bufferView\":0,\"byteOffset\":2,\"componentType\":5126",
                bin, "accessors[0].byteOffset: 2 is not a multiple");
    expect_fail("\"componentType\":5123", "\"componentType\":5124", bin, "accessors[2].componentType: invalid");
    expect_fail("\"count\":4,\"type\":\"SCALAR\"},{\"bufferView\":3", "\"count\":0,\"type\":\"SCALAR\"},{\"bufferView\":3",
                bin, "accessors[2].count");
    expect_fail("\"componentType\":5121,\"normalized\":true", "\"componentType\":5126,\"normalized\":true", bin,
                "accessors[4].normalized");
    expect_fail("\"POSITION\":0,\"NORMAL\":1", "\"POSITION\":0,\"NORMAL\":9", bin,
                "meshes[0].primitives[0].attributes.NORMAL: accessor 9 out of range");
    expect_fail("\"POSITION\":0,\"NORMAL\":1", "\"POSITION\":0,\"NORMAL\":2", bin, "not allowed for NORMAL");
    expect_fail("\"indices\":2,\"mode\":5", "\"indices\":2,\"mode\":9", bin, "meshes[0].primitives[0].mode");
    expect_fail("\"children\":[0,1,2]", "\"children\":[0,1,2,3]", bin, "cycle");
    expect_fail("\"children\":[0,1,2]", "\"children\":[0,1,7]", bin, "nodes[3].children[2]: not a node index");
    expect_fail("\"scale\":[-1,1,1]", "\"scale\":[-1,1]", bin, "nodes[1].scale: must have 3 numbers");
    expect_fail("\"mesh\":1,\"scale\"", "\"mesh\":1,\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],\"scale\"", bin,
                "nodes[1]: has both matrix");
    expect_fail("\"version\":\"2.0\"", "\"version\":\"1.0\"", bin, "asset.version");
    expect_fail("\"version\":\"2.0\"}", "\"version\":\"2.0\"},\"extensionsRequired\":[\"EXT_meshopt_compression\"]", bin,
                "EXT_meshopt_compression is not supported");
    expect_fail("{\"byteLength\":140}", "{\"byteLength\":400}", bin, "buffers[0].byteLength: 400");
    expect_fail("\"buffers\":[{\"byteLength\":140}]}", "\"buffers\":[{\"byteLength\":140}],}", bin, "trailing comma");
    expect_fail("\"sparse\":{\"count\":1", "\"sparse\":{\"count\":5", bin, "accessors[5].sparse.count");
    expect_fail("\"rotation\":[0,0,0.70710678118654752,0.70710678118654752]", "\"rotation\":[0,0,0,0]", bin,
                "nodes[2].rotation: zero quaternion");
    expect_fail("\"mesh\":1,", "\"mesh\":1e300,", bin, "nodes[1].mesh: 1.0000000000000001e+300 is not an integer");
    expect_fail("\"children\":[0,1,2]", "\"children\":[0,1,-2]", bin, "nodes[3].children[2]: not a node index");
    expect_fail("{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"}",
                "{\"componentType\":5126,\"count\":4000000000,\"type\":\"VEC3\"}", bin,
                "accessors[0].count: 4000000000 elements without a bufferView");
    expect_fail("\"indices\":2,\"mode\":5", "\"indices\":2,\"mode\":5,\"extensions\":{\"KHR_draco_mesh_compression\":"
                "{\"bufferView\":0,\"attributes\":{\"POSITION\":0}}}", bin,
                "KHR_draco_mesh_compression needs the Draco bridge");
    /* index and sparse-index values out of range */
    uint8_t b2[140];
    memcpy(b2, bin, 140);
    b2[96 + 4] = 7; /* strip index 2 = 7 */
    expect_fail("\"scene\":0", "\"scene\":0", b2, "meshes[0].primitives[0].indices: accessors[2] element 2 is 7, out of range");
    memcpy(b2, bin, 140);
    b2[124] = 4;
    expect_fail("\"scene\":0", "\"scene\":0", b2, "accessors[5].sparse.indices[0]: 4 is out of range");
    memcpy(b2, bin, 140);
    put_f32(b2 + 4, NAN);
    expect_fail("\"scene\":0", "\"scene\":0", b2, "not finite");
    /* ... but NaN positions are read when the options allow them */
    char *js = edit("\"scene\":0", "\"scene\":0");
    size_t gn;
    uint8_t *gg = make_glb(js, b2, 140, &gn);
    cg_read_options ro = {.allow_nonfinite = 1};
    CHECK(cg_read_memory_opts(gg, gn, "t.glb", NULL, &ro, &m, &err) == CG_OK);
    if (m.pos) cg_mesh_free(&m);
    free(gg);
    free(js);
}


/* ---- writer -------------------------------------------------------------------------------- */

static int same_f32(const float *a, const float *b, size_t n) { return n == 0 || (a && b && !memcmp(a, b, 4 * n)); }

/* m -> format -> mesh: positions, normals, colours and faces bit-exact, uvs
 * within the rounding of the v flip. */
static void roundtrip(const cg_mesh *m, const char *format, size_t *bytes) {
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    cg_error err = {0};
    cg_result r = cg_write_stream(m, f, format, NULL, &err);
    fclose(f);
    if (r != CG_OK) fprintf(stderr, "   write %s: %s\n", format, err.msg);
    REQUIRE(r == CG_OK);
    *bytes = len;
    cg_mesh back;
    r = cg_read_memory((const uint8_t *)buf, len, "rt", NULL, &back, &err);
    if (r != CG_OK) fprintf(stderr, "   read back %s: %s\n", format, err.msg);
    free(buf);
    REQUIRE(r == CG_OK);
    CHECK_EQ(back.nv, m->nv);
    CHECK_EQ(back.nf, m->nf);
    CHECK(same_f32(back.pos, m->pos, 3 * (size_t)m->nv));
    CHECK((back.nrm != NULL) == (m->nrm != NULL) && same_f32(back.nrm, m->nrm, m->nrm ? 3 * (size_t)m->nv : 0));
    CHECK((back.col != NULL) == (m->col != NULL) && same_f32(back.col, m->col, m->col ? 4 * (size_t)m->nv : 0));
    CHECK((back.uv != NULL) == (m->uv != NULL));
    if (back.uv && m->uv) {
        double worst = 0;
        for (size_t i = 0; i < 2 * (size_t)m->nv; i++) worst = fmax(worst, fabs(back.uv[i] - m->uv[i]));
        CHECK(worst <= 1e-7);
    }
    if (back.nf == m->nf) CHECK(!memcmp(back.corners, m->corners, 4 * (size_t)m->ncorners));
    cg_mesh_free(&back);
}

static void test_writer(void) {
    const char *files[] = {"more/formats/gltf/Duck.glb", "formats/gltf/2CylinderEngine.glb",
                           "formats/gltf/CesiumMilkTruck/CesiumMilkTruck.gltf"};
    for (int i = 0; i < 3; i++) {
        const char *p = t_data(files[i]);
        if (!p) { NOTE_SKIP_DATA(files[i]); continue; }
        cg_mesh m;
        REQUIRE_READ(p, &m);
        size_t nglb, ngltf;
        roundtrip(&m, "glb", &nglb);
        roundtrip(&m, "gltf", &ngltf);
        CHECK(ngltf > nglb); /* base64 is bigger */
        cg_mesh_free(&m);
    }
    /* a quad with colours: fan-triangulated, uint16 indices */
    cg_mesh q;
    cg_mesh_init(&q);
    cg_error err = {0};
    REQUIRE(cg_mesh_alloc(&q, 4, CG_ATTR_COLOR, 1, 4, 1, &err) == CG_OK);
    static const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    memcpy(q.pos, pos, sizeof pos);
    for (int i = 0; i < 16; i++) q.col[i] = (float)i / 16;
    for (uint32_t i = 0; i < 4; i++) q.corners[i] = i;
    q.offsets[1] = 4;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    REQUIRE(cg_write_stream(&q, f, "glb", NULL, &err) == CG_OK);
    fclose(f);
    cg_mesh back;
    REQUIRE(cg_read_memory((const uint8_t *)buf, len, "q.glb", NULL, &back, &err) == CG_OK);
    CHECK_EQ(back.nf, 2);
    CHECK(back.col && same_f32(back.col, q.col, 16));
    CHECK(back.nrm == NULL && back.uv == NULL);
    CHECK(len % 4 == 0);
    cg_mesh_free(&back);
    free(buf);
    /* no triangles: an error, not an invalid file */
    q.nf = 0, q.ncorners = 0;
    buf = NULL;
    f = open_memstream(&buf, &len);
    CHECK(cg_write_stream(&q, f, "glb", NULL, &err) == CG_ERR_INVALID);
    fclose(f);
    free(buf);
    q.nf = 1, q.ncorners = 4;
    cg_mesh_free(&q);
}

/* Written normals are unit length (the validator's NON_UNIT error): scaled
 * ones normalised, zero ones from the faces; unit ones kept exactly.  And
 * a failed write names the reason. */
static void test_writer_normals(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    REQUIRE(cg_mesh_alloc(&m, 4, CG_ATTR_NORMAL, 2, 6, 0, &err) == CG_OK);
    float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5};
    float nrm[12] = {0, 0, 6.283185f, 0, 0, 0, 0.6f, 0.8f, 0, 0, 0, 0};
    uint32_t c[6] = {0, 1, 2, 2, 1, 0};
    memcpy(m.pos, pos, sizeof pos);
    memcpy(m.nrm, nrm, sizeof nrm);
    memcpy(m.corners, c, sizeof c);
    m.nf = 1, m.ncorners = 3; /* vertex 3 unused, the second face dropped */
    for (int binary = 0; binary < 2; binary++) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        REQUIRE(f);
        CHECK(cg_write_stream(&m, f, binary ? "glb" : "gltf", NULL, &err) == CG_OK);
        fclose(f);
        cg_mesh back;
        REQUIRE(cg_read_memory((const uint8_t *)buf, len, "n.glb", NULL, &back, &err) == CG_OK);
        REQUIRE(back.nrm && back.nv == 4);
        for (uint32_t v = 0; v < 4; v++) {
            const float *n = back.nrm + 3 * v;
            CHECK_NEAR(sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]), 1.0, 1e-6);
        }
        CHECK(back.nrm[2] == 1.0f);                       /* 2 pi z -> z */
        CHECK(back.nrm[3] == 0 && back.nrm[4] == 0 && back.nrm[5] == 1.0f); /* zero: the face's normal */
        CHECK(back.nrm[6] == 0.6f && back.nrm[7] == 0.8f); /* unit: as stored */
        CHECK(back.nrm[11] == 1.0f);                      /* unused and zero: +z */
        cg_mesh_free(&back);
        free(buf);
    }
    FILE *f = fopen("/dev/full", "w");
    if (f) {
        CHECK(cg_write_glb(&m, f, NULL, &err) == CG_ERR_IO);
        CHECK(strstr(err.msg, "write error: No space left on device") != NULL);
        fclose(f);
    }
    /* no normals, no uvs: the seams they split are one vertex again */
    cg_mesh_free(&m);
    REQUIRE(cg_mesh_alloc(&m, 4, CG_ATTR_UV, 2, 6, 0, &err) == CG_OK);
    float p2[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0}, uv[8] = {0, 0, 1, 0, 0, 1, 0.5f, 0.5f};
    uint32_t c2[6] = {0, 1, 2, 3, 2, 1};
    memcpy(m.pos, p2, sizeof p2);
    memcpy(m.uv, uv, sizeof uv);
    memcpy(m.corners, c2, sizeof c2);
    cg_write_options o;
    memset(&o, 0, sizeof o);
    o.no_uvs = 1;
    char *buf = NULL;
    size_t len = 0;
    f = open_memstream(&buf, &len);
    REQUIRE(f);
    CHECK(cg_write_stream(&m, f, "glb", &o, &err) == CG_OK);
    fclose(f);
    cg_mesh back;
    REQUIRE(cg_read_memory((const uint8_t *)buf, len, "w.glb", NULL, &back, &err) == CG_OK);
    CHECK_EQ(back.nv, 3);
    CHECK(back.uv == NULL);
    cg_mesh_free(&back);
    free(buf);
    cg_mesh_free(&m);
}

/* An empty mesh is written (a scene without nodes) and read back empty;
 * the validator accepts it (tests/cmd/interop.sh). */
static void test_writer_empty(void) {
    cg_mesh e, back;
    cg_mesh_init(&e);
    cg_error err = {0};
    for (int binary = 0; binary < 2; binary++) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        REQUIRE(f);
        CHECK(cg_write_stream(&e, f, binary ? "glb" : "gltf", NULL, &err) == CG_OK);
        fclose(f);
        if (binary) CHECK(len % 4 == 0 && len >= 20 && !memcmp(buf, "glTF", 4));
        CHECK(cg_read_memory((const uint8_t *)buf, len, "e.glb", NULL, &back, &err) == CG_OK);
        CHECK(back.nv == 0 && back.nf == 0);
        cg_mesh_free(&back);
        free(buf);
    }
}

int main(void) {
    RUN(test_json);
    RUN(test_corpus);
    RUN(test_no_draco);
    RUN(test_synthetic);
    RUN(test_corrupt);
    RUN(test_writer);
    RUN(test_writer_normals);
    RUN(test_writer_empty);
    return TEST_RESULT();
}
