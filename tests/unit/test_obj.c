/* test_obj.c - the OBJ driver (lib/io/io_obj.c): corpus counts, statements,
 * seams, groups/materials, round trips, bad input, truncation, threads. */
#include "io_internal.h" /* cg_text_parse_f32 */
#include "io_obj_internal.h"
#include "test_mesh.h"

#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>

/* The driver under test, for the shared helpers (test_mesh.h). */
#define read_corpus(rel, m) t_read_corpus(cg_read_obj, rel, m)
#define write_mem(m, n) t_write_mem(cg_write_obj, m, NULL, n)
#define round_trip(m, what) t_round_trip(cg_read_obj, cg_write_obj, m, NULL, what)

/* round_trip as if written to path: the mesh's mtllib is kept when its
 * library is beside path (the corpus file itself, for corpus meshes), and
 * left out when not (so the round trip is exact without it). */
static void round_trip_beside(cg_mesh *m, const char *what, const char *path) {
    cg_write_options o;
    memset(&o, 0, sizeof o);
    o.path = path;
    if (m->mtllib) {
        char lib[2048];
        const char *slash = strrchr(path, '/');
        struct stat st;
        snprintf(lib, sizeof lib, "%.*s%s", slash ? (int)(slash - path + 1) : 0, path, m->mtllib);
        if (stat(lib, &st) != 0) free(m->mtllib), m->mtllib = NULL;
    }
    t_round_trip(cg_read_obj, cg_write_obj, m, &o, what);
}

static int has_text(const uint8_t *b, size_t n, const char *s) {
    size_t k = strlen(s);
    for (size_t i = 0; i + k <= n; i++)
        if (!memcmp(b + i, s, k)) return 1;
    return 0;
}

static cg_result read_str(const char *text, cg_mesh *m, cg_error *err) {
    return cg_read_obj((const uint8_t *)text, strlen(text), "t.obj", m, err);
}

static uint32_t welded(const cg_mesh *m) {
    uint32_t *remap = malloc(((size_t)m->nv + 1) * sizeof *remap);
    uint32_t w = cg_weld_exact(m->pos, m->nv, remap);
    free(remap);
    return w;
}

/* ---- corpus ----------------------------------------------------------------- */

typedef struct corpus_case {
    const char *path;
    uint32_t vlines, faces, dup_positions; /* MANIFEST.metrics.json */
    int seams;                              /* file has vt/vn references */
} corpus_case;

static const corpus_case cases[] = {
    {"scans/homer.obj", 6002, 12000, 0, 0},
    {"scans/bunny_npm_lowres.obj", 1839, 3674, 0, 0},
    {"scans/cheburashka.obj", 6669, 13334, 0, 0},
    {"scans/spot_quadrangulated.obj", 2930, 2928, 0, 1},
    {"scans/spot_triangulated.obj", 2930, 5856, 0, 1},
    {"scans/spot_control_mesh.obj", 188, 180, 0, 1},
    {"formats/obj/fuze.obj", 502, 1000, 0, 1},
    {"formats/obj/rabbit.obj", 644, 678, 0, 1},
    {"formats/obj/igl_cylinder.obj", 220, 202, 0, 1},
    {"formats/obj/assimp_concave_polygon.obj", 64, 1, 0, 1},
    {"formats/draco/cube_att.obj", 8, 12, 0, 1},
    {"broken/assimp_regr01.obj", 2108, 2710, 837, 1},
    {"broken/beetle.obj", 1148, 2053, 0, 1},
    {"broken/trimesh_joined_tetrahedra.obj", 5, 8, 0, 1},
    {"broken/igl_truck.obj", 2956, 4770, 0, 0},
    {"more/formats/obj/beast.obj", 32311, 32364, 0, 1},
    {"more/formats/obj/trimesh_quadknot.obj", 1440, 1440, 0, 1},
    {"more/formats/obj/trimesh_target.obj", 1715, 1660, 0, 0},
    {"more/formats/obj/trimesh_capsule.obj", 5252, 10200, 250, 1},
    {"more/broken/trimesh_not_convex.obj", 288, 96, 244, 0},
    {"more/broken/draco_mat_test.obj", 3576, 1300, 2898, 0},
    {"more/scans/igl_armadillo.obj", 43243, 86482, 0, 0},
    {"more/scans/nefertiti.obj", 49971, 99938, 0, 0},
};

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const corpus_case *c = &cases[i];
        const char *path = t_data(c->path);
        if (!path) { NOTE_SKIP_DATA(c->path); continue; }
        size_t n;
        uint8_t *buf = t_slurp(path, &n);
        REQUIRE(buf);
        cg_mesh m;
        cg_mesh_init(&m);
        cg_error err = {0};
        cg_result r = cg_read_obj(buf, n, c->path, &m, &err);
        if (r != CG_OK) fprintf(stderr, "%s\n", err.msg);
        CHECK(r == CG_OK);
        CHECK_EQ(m.nf, c->faces);
        CHECK_EQ(welded(&m), c->vlines - c->dup_positions);
        if (!c->seams) CHECK_EQ(m.nv, c->vlines); /* fast path: vertices are the v lines */
        else CHECK(m.nv >= c->vlines - c->dup_positions);
        CHECK(cg_mesh_validate(&m, &err) == CG_OK);
        cg_mesh_free(&m);
        free(buf);
    }
}

static void test_corpus_details(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    if (read_corpus("scans/spot_quadrangulated.obj", &m)) {
        CHECK_EQ(t_faces_of_size(&m, 4), 2928);
        CHECK(m.uv != NULL && m.nrm == NULL);
        CHECK_EQ(m.nv, 3225); /* distinct (v, vt) pairs: the uv seams */
    }
    cg_mesh_free(&m);

    if (read_corpus("scans/homer.obj", &m)) {
        CHECK(m.offsets == NULL); /* all triangles: canonical form */
        CHECK(m.uv == NULL && m.nrm == NULL && m.col == NULL && m.group == NULL);
    }
    cg_mesh_free(&m);

    if (read_corpus("formats/obj/rabbit.obj", &m)) {
        CHECK_EQ(t_faces_of_size(&m, 3), 176);
        CHECK_EQ(t_faces_of_size(&m, 4), 496);
        CHECK_EQ(t_faces_of_size(&m, 16), 6);
        CHECK(m.nrm != NULL);
        CHECK_EQ(m.ngroup_names, 9);
        CHECK(m.mtllib && !strcmp(m.mtllib, "rabbit.mtl"));
    }
    cg_mesh_free(&m);

    if (read_corpus("formats/obj/fuze.obj", &m)) {
        CHECK_EQ(m.nf, 1000);
        CHECK_EQ(welded(&m), 502);
        CHECK(m.uv && m.nrm);
        CHECK(m.mtllib && !strcmp(m.mtllib, "./fuze.obj.mtl"));
        CHECK(m.material != NULL && m.nmaterial_names == 1);
    }
    cg_mesh_free(&m);

    if (read_corpus("formats/obj/igl_cylinder.obj", &m)) {
        CHECK_EQ(t_faces_of_size(&m, 4), 200);
        CHECK_EQ(t_faces_of_size(&m, 20), 2);
    }
    cg_mesh_free(&m);

    if (read_corpus("more/formats/obj/beast.obj", &m)) {
        CHECK_EQ(t_faces_of_size(&m, 3), 124);
        CHECK_EQ(t_faces_of_size(&m, 4), 32228);
        CHECK_EQ(t_faces_of_size(&m, 5), 10);
        CHECK_EQ(t_faces_of_size(&m, 6), 2);
    }
    cg_mesh_free(&m);

    if (read_corpus("broken/assimp_regr01.obj", &m)) {
        CHECK(m.group && m.material);
        CHECK(m.ngroup_names > 1 && m.nmaterial_names > 1);
        CHECK(m.mtllib && !strcmp(m.mtllib, "./regr01.mtl"));
    }
    cg_mesh_free(&m);

    if (read_corpus("more/formats/obj/trimesh_quadknot.obj", &m)) { /* CRLF, v with colours */
        CHECK(m.col != NULL);
        CHECK_EQ(welded(&m), 1440);
    }
    cg_mesh_free(&m);

    /* NaN / Inf coordinates */
    const char *p = t_data("broken/draco_inf_nan.obj");
    if (!p) NOTE_SKIP_DATA("broken/draco_inf_nan.obj");
    else {
        size_t n;
        uint8_t *buf = t_slurp(p, &n);
        cg_mesh_init(&m);
        cg_error err = {0};
        CHECK(cg_read_obj(buf, n, "draco_inf_nan.obj", &m, &err) == CG_ERR_PARSE);
        CHECK(strstr(err.msg, "draco_inf_nan.obj: line 1:") != NULL);
        CHECK(strstr(err.msg, "inf") != NULL);
        CHECK(m.nv == 0);
        free(buf);
    }
}

/* ---- statements ------------------------------------------------------------------ */

static void test_statements(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};

    /* negative indices, w ignored, continuation, CRLF, l/p/s skipped */
    const char *a = "# test\r\n"
                    "v 0 0 0 1\r\n"
                    "v 1 0 0\r\n"
                    "v 0 1 0\r\n"
                    "f -3 -2 -1\r\n"
                    "s off\n"
                    "l 1 2\n"
                    "p 1\n"
                    "v 1 1 \\\n 0\n"
                    "f 2 \\\r\n 4 3\n"
                    "vp 0.5\n"
                    "cstype bspline\n";
    CHECK(read_str(a, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 4);
    CHECK_EQ(m.nf, 2);
    CHECK(m.offsets == NULL);
    if (m.nf == 2) {
        CHECK_EQ(m.corners[0], 0);
        CHECK_EQ(m.corners[2], 2);
        CHECK_EQ(m.corners[3], 1);
        CHECK_EQ(m.corners[4], 3);
        CHECK(m.pos[9] == 1 && m.pos[10] == 1 && m.pos[11] == 0);
    }

    /* polygons, groups, materials, mtllib */
    const char *b = "mtllib lib.mtl\n"
                    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                    "f 1 2 3\n"          /* before any g: "default" */
                    "g body\nusemtl red\n"
                    "f 1 2 3 4\n"
                    "o lid\n"
                    "f 2 5 3\n"
                    "usemtl blue\n"
                    "g body\n"
                    "f 1 2 5\n"
                    "g unused\n";
    CHECK(read_str(b, &m, &err) == CG_OK);
    CHECK_EQ(m.nf, 4);
    CHECK(m.offsets != NULL);
    CHECK(m.mtllib && !strcmp(m.mtllib, "lib.mtl"));
    REQUIRE(m.group && m.material);
    CHECK_EQ(m.ngroup_names, 3); /* default, body, lid: "unused" has no face */
    CHECK(!strcmp(m.group_names[m.group[0]], "default"));
    CHECK(!strcmp(m.group_names[m.group[1]], "body"));
    CHECK(!strcmp(m.group_names[m.group[2]], "lid"));
    CHECK_EQ(m.group[3], m.group[1]);
    CHECK_EQ(m.nmaterial_names, 3);
    CHECK(!strcmp(m.material_names[m.material[0]], "default"));
    CHECK(!strcmp(m.material_names[m.material[1]], "red"));
    CHECK(!strcmp(m.material_names[m.material[2]], "red"));
    CHECK(!strcmp(m.material_names[m.material[3]], "blue"));
    CHECK_EQ(cg_mesh_face_size(&m, 1), 4);

    /* seams: v/vt/vn triples become vertices; same triple shares */
    const char *c = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\n"
                    "vt 0 0\nvt 1 0\nvt 0 1\nvt 0.5\n"
                    "vn 0 0 1\n"
                    "f 1/1/1 2/2/1 3/3/1\n"
                    "f 1/4/1 3/3/1 2/2/1\n"
                    "f 1//1 2//1 3//1\n";
    CHECK(read_str(c, &m, &err) == CG_OK);
    CHECK(m.uv && m.nrm);
    CHECK_EQ(m.nv, 7 + 1); /* 7 distinct triples + the unused v 5 5 5 */
    if (m.nv == 8) {
        CHECK_EQ(m.corners[4], 2);  /* 3/3/1 again */
        CHECK(m.uv[2 * m.corners[3]] == 0.5f && m.uv[2 * m.corners[3] + 1] == 0);
        CHECK(m.uv[2 * m.corners[6]] == 0 && m.uv[2 * m.corners[6] + 1] == 0); /* no vt: zero */
        CHECK(m.pos[21] == 5);      /* unreferenced vertex kept, last */
    }
    CHECK_EQ(welded(&m), 4);

    /* vertex colours */
    const char *d = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
    CHECK(read_str(d, &m, &err) == CG_OK);
    REQUIRE(m.col);
    CHECK(m.col[0] == 1 && m.col[1] == 0 && m.col[3] == 1 && m.col[9] == 0 && m.col[10] == 1 && m.col[11] == 1);

    /* exact numbers */
    const char *e = "v 0.1 -0 1e-3\nv 3.4028235e38 1.17549435e-38 0.333333343\nv 1 2 3\nf 1 2 3\n";
    CHECK(read_str(e, &m, &err) == CG_OK);
    if (m.nv == 3) {
        CHECK(m.pos[0] == 0.1f && m.pos[2] == 1e-3f && signbit(m.pos[1]));
        CHECK(m.pos[3] == 3.4028235e38f && m.pos[4] == 1.17549435e-38f && m.pos[5] == 0.333333343f);
    }

    /* points only: no faces is fine */
    CHECK(read_str("v 1 2 3\n", &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 1);
    CHECK_EQ(m.nf, 0);
    cg_mesh_free(&m);
}

static void test_float_parser(void) {
    /* cg_text_parse_f32 must agree with strtof, including near float ties */
    uint64_t s = 0x9E3779B97F4A7C15ull;
    int bad = 0;
    char buf[64];
    for (int i = 0; i < 200000; i++) {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        uint32_t u = (uint32_t)(s >> 32) & 0x7effffffu;
        if ((u >> 23) == 0) u |= 1u << 23;
        float f;
        memcpy(&f, &u, 4);
        double mid = ((double)f + (double)nextafterf(f, INFINITY)) / 2, y = mid;
        switch (i % 4) {
        case 0: y = mid; break;
        case 1: y = nextafter(mid, (s & 2) ? INFINITY : -INFINITY); break;
        case 2: y = f; break;
        default: y = (double)(s % 2000000) / 1000.0 - 1000.0; break;
        }
        snprintf(buf, sizeof buf, "%.*g", 6 + (int)(s % 14), y);
        const uint8_t *p = (const uint8_t *)buf;
        float a = 0, b = strtof(buf, NULL);
        if (!cg_text_parse_f32(&p, p + strlen(buf), &a) || memcmp(&a, &b, 4)) {
            if (bad++ < 5) fprintf(stderr, "parse mismatch for %s\n", buf);
        }
    }
    CHECK_EQ(bad, 0);
}

/* ---- round trips --------------------------------------------------------------------- */

static void test_round_trips(void) {
    static const char *files[] = {"scans/homer.obj", "scans/spot_quadrangulated.obj", "formats/obj/fuze.obj",
                                  "formats/obj/rabbit.obj", "formats/obj/igl_cylinder.obj",
                                  "broken/assimp_regr01.obj", "broken/trimesh_joined_tetrahedra.obj",
                                  "more/formats/obj/trimesh_quadknot.obj", "more/formats/obj/trimesh_capsule.obj",
                                  "more/broken/trimesh_not_convex.obj", "more/broken/draco_mat_test.obj",
                                  "more/broken/trimesh_chair_model.obj", "formats/draco/cube_att.obj"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        cg_mesh m;
        cg_mesh_init(&m);
        if (read_corpus(files[i], &m)) round_trip_beside(&m, files[i], t_data(files[i]));
        cg_mesh_free(&m);
    }
    /* seams with identical duplicate vertices and unreferenced ones */
    const char *s = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nv 9 9 9\nv 0 0 0\n"
                    "vt 0 0\nvt 1 0\nvt 0 1\nvt 0 0\n"
                    "f 1/1 2/2 3/3\nf 4/4 3/3 2/2\nf 1/2 2/1 3/3\n";
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK(read_str(s, &m, &err) == CG_OK);
    round_trip(&m, "seams");
    /* groups, materials, colours, polygons */
    const char *g = "mtllib a.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 0.5 0.5 0.5\n"
                    "f 1 2 3 4\ng a\nusemtl m1\nf 1 2 3\ng b c\nf 1 3 4\nusemtl m2\nf 2 3 4\n";
    CHECK(read_str(g, &m, &err) == CG_OK);
    CHECK(m.group_names && !strcmp(m.group_names[m.group[2]], "b c"));
    char dir[] = "/tmp/cgobjXXXXXX", lib[64], out[64];
    REQUIRE(mkdtemp(dir));
    snprintf(lib, sizeof lib, "%s/a.mtl", dir);
    snprintf(out, sizeof out, "%s/out.obj", dir);
    FILE *fl = fopen(lib, "w");
    REQUIRE(fl);
    fclose(fl);
    round_trip_beside(&m, "groups", out); /* a.mtl is beside out.obj */
    unlink(lib);
    rmdir(dir);
    /* a mesh not from OBJ: attributes zeroed in places, -0 */
    cg_mesh_free(&m);
    REQUIRE(cg_mesh_alloc(&m, 4, CG_ATTR_NORMAL | CG_ATTR_UV, 2, 6, 0, &err) == CG_OK);
    float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -0.0f, 0, 0};
    memcpy(m.pos, pos, sizeof pos);
    memset(m.nrm, 0, 12 * sizeof(float));
    memset(m.uv, 0, 8 * sizeof(float));
    m.uv[2] = 1e-20f;
    uint32_t c[6] = {0, 1, 2, 3, 2, 1};
    memcpy(m.corners, c, sizeof c);
    size_t len;
    uint8_t *t = write_mem(&m, &len);
    cg_mesh r;
    cg_mesh_init(&r);
    CHECK(t && cg_read_obj(t, len, "mem", &r, &err) == CG_OK);
    CHECK(t_mesh_equal(&m, &r)); /* already in first-use order, so even this is exact */
    free(t);
    cg_mesh_free(&r);
    cg_mesh_free(&m);
}

/* ---- bad input --------------------------------------------------------------------- */

static void test_bad_input(void) {
    static const char *bad[] = {
        "hello world\n",                      /* no vertices, unknown statement: not OBJ */
        "# c\nfoo 1 2\nbar\n",                /* the same */
        "f 1 2 3\n",                          /* no vertices */
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", /* no vt lines */
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/\n" "f 1 2 a\n",
        "v 0 0\n",
        "v 0 0 0 0 0\n",
        "v 1 2 3 4 5 6 7 8\n",
        "v 1.5.5 0 0\n",
        "v 1e 0 0\n",
        "v - 0 0\n",
        "v 0x10 0 0\n",
        "v nan 0 0\n",
        "v 0 -inf 0\n",
        "v 0 0 1e39\n",
        "v 0 0 0\nvn 1 0\n",
        "v 0 0 0\nvt\n",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\n\x01\x02\x03\x04\n",
        "\x7f" "ELF\x02\x01\x01\0\0\0\0",
        "v 0 0 0\n{ 1 2 3 }\n",
        "v 0 0 0\nv 1 \\ 0 0\n",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        size_t len = strlen(bad[i]);
        if (i == 27) len = 12; /* has NUL bytes */
        int fails = t_fail;
        t_expect_parse_error(cg_read_obj, "bad.obj", bad[i], len, "bad.obj: line ");
        if (t_fail != fails) fprintf(stderr, "   (bad input %zu)\n", i);
    }
    /* the line is named */
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK(read_str("v 0 0 0\nv 1 0 0\n\nv 0 1 0\nf 1 2 7\n", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "t.obj: line 5:") != NULL && strstr(err.msg, "7") != NULL);
    CHECK(read_str("v 0 0 0\nv 1 0 \\\n0\nv 0 nan 0\n", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "line 4:") != NULL);
    CHECK(read_str("# c\n\nfoo 1\n", &m, &err) == CG_ERR_PARSE && strstr(err.msg, "line 3: unknown statement 'foo'") &&
          strstr(err.msg, "no vertices"));
}

/* Every prefix of a valid file either parses or fails with a message. */
static void test_truncation(void) {
    const char *s = "mtllib x.mtl\r\no thing\nv 0.5 -1e-2 3 1 0.5 0\nv 1 0 0 0 0 0\nv 0 1 0 1 1 1\n"
                    "v 1 1 1 0.2 0.2 0.2\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                    "usemtl a\ng left \\\nside\nf 1/1/1 2/2/1 3/3/1\nf -1/-1 -2/-2 -3/-3 -4/-1\n"
                    "s 1\n# end\nf 1//1 2//1 4//1\n";
    t_every_prefix(cg_read_obj, "cut.obj", s);
}

/* ---- threads -------------------------------------------------------------------------- */

static void same_for_all_threads(const uint8_t *buf, size_t n, const char *what) {
    cg_mesh ref;
    cg_mesh_init(&ref);
    cg_error err = {0};
    cg_result r0 = cg_read_obj_threads(buf, n, what, &ref, &err, 1);
    char msg0[512];
    memcpy(msg0, err.msg, sizeof msg0);
    for (unsigned t = 2; t <= 8; t++) {
        cg_mesh m;
        cg_mesh_init(&m);
        cg_result r = cg_read_obj_threads(buf, n, what, &m, &err, t);
        CHECK(r == r0);
        if (r0 == CG_OK) {
            int eq = t_mesh_equal(&ref, &m);
            if (!eq) fprintf(stderr, "%s: %u threads give a different mesh\n", what, t);
            CHECK(eq);
        } else {
            CHECK(!strcmp(msg0, err.msg)); /* the same first error, same line */
        }
        cg_mesh_free(&m);
    }
    cg_mesh_free(&ref);
}

static void test_threads(void) {
    static const char *files[] = {"scans/homer.obj", "broken/assimp_regr01.obj", "formats/obj/rabbit.obj",
                                  "more/formats/obj/beast.obj", "more/formats/obj/trimesh_quadknot.obj",
                                  "more/broken/trimesh_chair_model.obj"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        const char *p = t_data(files[i]);
        if (!p) { NOTE_SKIP_DATA(files[i]); continue; }
        size_t n;
        uint8_t *b = t_slurp(p, &n);
        REQUIRE(b);
        same_for_all_threads(b, n, files[i]);
        free(b);
    }
    /* synthetic: relative indices, groups and materials changing across
     * chunk boundaries, colours only in part of the file, continuations */
    size_t cap = 1 << 20, n = 0;
    char *s = malloc(cap);
    REQUIRE(s);
    for (int i = 0; i < 3000; i++) {
        if (i % 7 == 0) n += (size_t)snprintf(s + n, cap - n, "g grp%d\n", i % 5);
        if (i % 11 == 0) n += (size_t)snprintf(s + n, cap - n, "usemtl mat%d\n", i % 3);
        if (i > 2000) n += (size_t)snprintf(s + n, cap - n, "v %d.5 %d \\\n %d 0.5 0.25 1\n", i, -i, i % 9);
        else n += (size_t)snprintf(s + n, cap - n, "v %d.5 %d %d\n", i, -i, i % 9);
        n += (size_t)snprintf(s + n, cap - n, "vt 0.%d 0.5\n", i % 10);
        if (i >= 2) {
            if (i % 3 == 0) n += (size_t)snprintf(s + n, cap - n, "f -1 -2 -3\n");
            else if (i % 3 == 1) n += (size_t)snprintf(s + n, cap - n, "f %d/%d %d/%d %d/-2\n", i + 1, i + 1, i, i, i - 1);
            else n += (size_t)snprintf(s + n, cap - n, "# c\nf %d %d %d 1\n", i + 1, i, i - 1);
        }
    }
    same_for_all_threads((const uint8_t *)s, n, "synthetic");
    /* and an error in the second half is reported with the same line */
    n += (size_t)snprintf(s + n, cap - n, "f 1 2 999999\n");
    same_for_all_threads((const uint8_t *)s, n, "synthetic-bad");
    free(s);
}

static void test_probe(void) {
    const char *yes[] = {"# comment\nv 0 0 0\n", "v 1 2 3\nf 1 1 1\n", "mtllib a.mtl\no x\n",
                         "\xEF\xBB\xBFv 1 2 3\n"};
    const char *no[] = {"ply\nformat ascii 1.0\n", "OFF\n3 1 0\n", "solid x\nfacet normal 0 0 1\n",
                        "hello world\n", "v 1 2 3\0\0\0"};
    for (size_t i = 0; i < 4; i++) CHECK(cg_probe_obj((const uint8_t *)yes[i], strlen(yes[i]), strlen(yes[i])) > 0);
    for (size_t i = 0; i < 4; i++) CHECK_EQ(cg_probe_obj((const uint8_t *)no[i], strlen(no[i]), strlen(no[i])), 0);
    CHECK_EQ(cg_probe_obj((const uint8_t *)no[4], 10, 10), 0);
    /* text with only comments is a weak guess */
    const char *c = "# just a comment\n";
    int weak = cg_probe_obj((const uint8_t *)c, strlen(c), strlen(c));
    CHECK(weak > 0 && weak < cg_probe_obj((const uint8_t *)yes[0], strlen(yes[0]), strlen(yes[0])));
}


/* ---- issue 12: tolerant reading, notes, empty meshes, mtllib, welding, errors ---- */

typedef struct notes {
    int n;
    char msg[8][256];
} notes;
static void on_note(void *ctx, const char *msg) {
    notes *ns = ctx;
    if (ns->n < 8) snprintf(ns->msg[ns->n], sizeof ns->msg[0], "%s", msg);
    ns->n++;
}

/* An OBJ with statements cg does not know is still OBJ (the probe used to
 * say "not a mesh format"); each unknown keyword is one note with its first
 * line and count, and the spec's statements that cg skips give none. */
static void test_unknown_statements(void) {
    const char *s = "# vendor file\nv 0 0 0\nfoo bar\nv 1 0 0\nfoo baz\nv 0 1 0\ns 1\nl 1 2\nvp 0.5\n"
                    "vendor_x 1 2 3\nvq 1\nf 1 2 3\n";
    size_t n = strlen(s);
    CHECK(cg_probe_obj((const uint8_t *)s, n, n) >= 40);
    const cg_format *f = cg_format_probe((const uint8_t *)s, n);
    CHECK(f && !strcmp(f->name, "obj"));
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK(cg_read_memory((const uint8_t *)s, n, "x.obj", NULL, &m, &err) == CG_OK); /* probed */
    CHECK_EQ(m.nv, 3);
    CHECK_EQ(m.nf, 1);
    cg_mesh_free(&m);
    notes ns = {0};
    cg_read_options o;
    memset(&o, 0, sizeof o);
    o.note = on_note;
    o.note_ctx = &ns;
    CHECK(cg_read_memory_opts((const uint8_t *)s, n, "x.obj", NULL, &o, &m, &err) == CG_OK);
    CHECK_EQ(m.nf, 1);
    CHECK_EQ(ns.n, 3);
    CHECK(!strcmp(ns.msg[0], "x.obj: line 3: unknown OBJ statement 'foo' skipped (2 lines)"));
    CHECK(!strcmp(ns.msg[1], "x.obj: line 10: unknown OBJ statement 'vendor_x' skipped (1 line)"));
    CHECK(!strcmp(ns.msg[2], "x.obj: line 11: unknown OBJ statement 'vq' skipped (1 line)"));
    cg_mesh_free(&m);
    /* the same notes whatever the thread count (cg_read_obj_opts picks it by
     * size; a big file with the keyword in several chunks) */
    size_t cap = 1 << 22, k = 0;
    char *big = malloc(cap);
    REQUIRE(big);
    for (int i = 0; i < 150000; i++) {
        k += (size_t)snprintf(big + k, cap - k, "v %d 0 0\n", i);
        if (i % 1000 == 999) k += (size_t)snprintf(big + k, cap - k, "zzz %d\n", i);
    }
    ns.n = 0;
    CHECK(cg_read_obj_opts((const uint8_t *)big, k, "big.obj", &o, &m, &err) == CG_OK);
    CHECK_EQ(ns.n, 1);
    CHECK(!strcmp(ns.msg[0], "big.obj: line 1001: unknown OBJ statement 'zzz' skipped (150 lines)"));
    cg_mesh_free(&m);
    free(big);
    /* no notes without a callback, and none on failure */
    ns.n = 0;
    CHECK(cg_read_memory_opts((const uint8_t *)"foo\nv 0 0 0\nf 1 2 3\n", 19, "x.obj", "obj", &o, &m, &err) ==
          CG_ERR_PARSE);
    CHECK_EQ(ns.n, 0);
}

/* An empty mesh written as OBJ reads back as an empty mesh (it used to be
 * "no vertices"), through the probe too. */
static void test_empty(void) {
    cg_mesh e, r;
    cg_mesh_init(&e);
    cg_mesh_init(&r);
    cg_error err = {0};
    size_t len;
    uint8_t *t = write_mem(&e, &len);
    REQUIRE(t);
    CHECK(cg_read_memory(t, len, "empty.obj", NULL, &r, &err) == CG_OK);
    CHECK(r.nv == 0 && r.nf == 0 && r.pos == NULL && r.corners == NULL);
    CHECK(t_mesh_equal(&e, &r));
    free(t);
    cg_mesh_free(&r);
    CHECK(read_str("", &r, &err) == CG_OK && r.nv == 0);
    CHECK(read_str("# only a comment\n\ng x\ns off\n", &r, &err) == CG_OK && r.nv == 0 && r.nf == 0);
    cg_mesh_free(&r);
}

/* mtllib only with its library: written when the .mtl is beside the output,
 * left out (as a comment) when it is not. */
static void test_mtllib(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK(read_str("mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n", &m, &err) == CG_OK);
    REQUIRE(m.mtllib);
    char dir[] = "/tmp/cgmtlXXXXXX", lib[64], out[64];
    REQUIRE(mkdtemp(dir));
    snprintf(lib, sizeof lib, "%s/lib.mtl", dir);
    snprintf(out, sizeof out, "%s/out.obj", dir);
    cg_mesh r;
    cg_mesh_init(&r);
    REQUIRE(cg_write_file(&m, out, NULL, NULL, &err) == CG_OK);
    size_t n;
    uint8_t *b = t_slurp(out, &n);
    REQUIRE(b);
    CHECK(!has_text(b, n, "\nmtllib "));
    CHECK(has_text(b, n, "# not written (no such file beside this one): mtllib lib.mtl\n"));
    CHECK(has_text(b, n, "usemtl red"));
    free(b);
    CHECK(cg_read_file(out, NULL, &r, &err) == CG_OK && r.mtllib == NULL && r.nf == 1);
    cg_mesh_free(&r);
    FILE *fl = fopen(lib, "w");
    REQUIRE(fl);
    fputs("newmtl red\nKd 1 0 0\n", fl);
    fclose(fl);
    REQUIRE(cg_write_file(&m, out, NULL, NULL, &err) == CG_OK);
    CHECK(cg_read_file(out, NULL, &r, &err) == CG_OK && r.mtllib && !strcmp(r.mtllib, "lib.mtl"));
    cg_mesh_free(&r);
    unlink(out);
    unlink(lib);
    rmdir(dir);
    cg_mesh_free(&m);
}

/* Without uvs and normals, the vertices only they had split are one again:
 * a quad cut by a uv seam is 4 vertices, not 6 (and identical duplicates
 * and unused vertices are kept). */
static void test_drop_weld(void) {
    const char *s = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 7 7 7\n"
                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 0.2 0.2\n"
                    "vn 0 0 1\n"
                    "f 1/1/1 2/2/1 3/3/1\nf 1/5/1 3/6/1 4/4/1\n";
    cg_mesh m, r;
    cg_mesh_init(&m);
    cg_mesh_init(&r);
    cg_error err = {0};
    REQUIRE(read_str(s, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 7); /* 6 corners' triples + the unused v */
    cg_write_options o;
    memset(&o, 0, sizeof o);
    o.no_uvs = o.no_normals = 1;
    size_t len;
    uint8_t *t = t_write_mem(cg_write_obj, &m, &o, &len);
    REQUIRE(t);
    CHECK(cg_read_obj(t, len, "w.obj", &r, &err) == CG_OK);
    CHECK_EQ(r.nv, 5);
    CHECK_EQ(r.nf, 2);
    CHECK(!r.uv && !r.nrm);
    free(t);
    cg_mesh_free(&r);
    /* only the uvs: the normal is the same everywhere, so the same weld */
    o.no_normals = 0;
    t = t_write_mem(cg_write_obj, &m, &o, &len);
    REQUIRE(t);
    CHECK(cg_read_obj(t, len, "w.obj", &r, &err) == CG_OK);
    CHECK_EQ(r.nv, 5);
    CHECK(r.nrm && !r.uv);
    free(t);
    cg_mesh_free(&r);
    /* the library function: whole duplicates stay apart */
    cg_mesh d;
    cg_mesh_init(&d);
    REQUIRE(cg_mesh_alloc(&d, 4, CG_ATTR_UV, 2, 6, 0, &err) == CG_OK);
    float pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0};
    float uv[8] = {0, 0, 1, 0, 0, 1, 0, 0}; /* vertex 3 is a whole copy of 0 */
    uint32_t c[6] = {0, 1, 2, 3, 2, 1};
    memcpy(d.pos, pos, sizeof pos);
    memcpy(d.uv, uv, sizeof uv);
    memcpy(d.corners, c, sizeof c);
    CHECK(cg_mesh_drop_attributes(&r, &d, CG_ATTR_UV, &err) == CG_OK);
    CHECK_EQ(r.nv, 4);
    CHECK(r.uv == NULL);
    cg_mesh_free(&r);
    d.uv[6] = 0.5f; /* now a seam: welded */
    CHECK(cg_mesh_drop_attributes(&r, &d, CG_ATTR_UV, &err) == CG_OK);
    CHECK_EQ(r.nv, 3);
    CHECK_EQ(r.corners[3], 0);
    cg_mesh_free(&r);
    CHECK(cg_mesh_drop_attributes(&r, &d, CG_ATTR_NORMAL, &err) == CG_OK); /* nothing to drop: a copy */
    CHECK(t_mesh_equal(&r, &d));
    cg_mesh_free(&r);
    cg_mesh_free(&d);
    cg_mesh_free(&m);
}

/* A failed write names the reason. */
static void test_write_error(void) {
    FILE *f = fopen("/dev/full", "w");
    if (!f) { fprintf(stderr, "   no /dev/full: skipped\n"); return; }
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    REQUIRE(read_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", &m, &err) == CG_OK);
    CHECK(cg_write_obj(&m, f, NULL, &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "write error: No space left on device") != NULL);
    fclose(f);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_corpus);
    RUN(test_corpus_details);
    RUN(test_statements);
    RUN(test_float_parser);
    RUN(test_round_trips);
    RUN(test_bad_input);
    RUN(test_truncation);
    RUN(test_threads);
    RUN(test_probe);
    RUN(test_unknown_statements);
    RUN(test_empty);
    RUN(test_mtllib);
    RUN(test_drop_weld);
    RUN(test_write_error);
    return TEST_RESULT();
}
