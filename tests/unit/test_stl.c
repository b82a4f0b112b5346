/* test_stl.c - STL driver: ascii/binary detection (the "solid" trap),
 * welding against MANIFEST counts, round trips, bad inputs, truncations. */
#include "test_mesh.h"

#include <stdint.h>

/* The driver under test, for the shared helpers (test_mesh.h). */
#define read_corpus(rel, m) t_read_corpus(cg_read_stl, rel, m)
#define write_mem(m, o, n) t_write_mem(cg_write_stl, m, o, n)
#define expect_parse_error(data, n, where) t_expect_parse_error(cg_read_stl, "bad.stl", data, n, where)
#define BAD(text, where) expect_parse_error(text, sizeof(text) - 1, where)

/* MANIFEST: vertices (= 3 x facets) minus duplicate_position_vertices. */
static void test_corpus_welds(void) {
    static const struct { const char *file; uint32_t nv, nf; } cases[] = {
        {"formats/stl/openscad_import_ascii.stl", 138 - 113, 46},
        {"formats/stl/openscad_import_bin.stl", 138 - 113, 46},
        {"formats/stl/openscad_import_bin_solid.stl", 138 - 113, 46},
        {"formats/stl/admesh_block_binary.stl", 36 - 28, 12},
        {"broken/trimesh_soup.stl", 300, 100},
        {"broken/trimesh_multibody.stl", 96 - 76, 32},
        {"broken/trimesh_angle_block.STL", 2112 - 1714, 704},
        {"broken/trimesh_featuretype.STL", 10428 - 8418, 3476},
        {"broken/admesh_block_nearby-bad.stl", 36 - 27, 12},
        {"broken/admesh_hourglass.stl", 6438 - 5363, 2146},
        {"broken/assimp_Spider_binary.stl", 4104 - 3382, 1368},
        {"broken/openscad_bad-stl-tardis.stl", 10908 - 9112, 3636},
        {"more/formats/stl/trimesh_torus.STL", 26100 - 21750, 8700},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cg_mesh m;
        cg_mesh_init(&m);
        if (read_corpus(cases[i].file, &m)) {
            if (m.nv != cases[i].nv || m.nf != cases[i].nf) fprintf(stderr, "   %s\n", cases[i].file);
            CHECK_EQ(m.nv, cases[i].nv);
            CHECK_EQ(m.nf, cases[i].nf);
            CHECK(m.offsets == NULL);
        }
        cg_mesh_free(&m);
    }
}

static void test_same_mesh_three_ways(void) {
    cg_mesh a, b, c;
    cg_mesh_init(&a); cg_mesh_init(&b); cg_mesh_init(&c);
    if (read_corpus("formats/stl/openscad_import_ascii.stl", &a) &&
        read_corpus("formats/stl/openscad_import_bin.stl", &b) &&
        read_corpus("formats/stl/openscad_import_bin_solid.stl", &c)) {
        CHECK(t_mesh_equal(&a, &b));
        CHECK(t_mesh_equal(&b, &c));
    }
    cg_mesh_free(&a); cg_mesh_free(&b); cg_mesh_free(&c);
    cg_mesh_init(&a); cg_mesh_init(&b);
    if (read_corpus("more/formats/stl/draco_test_sphere_ascii.stl", &a) &&
        read_corpus("more/formats/stl/draco_test_sphere.stl", &b)) {
        /* the ascii twin has 6-digit coordinates: same topology, near positions */
        CHECK_EQ(a.nv, 114);
        CHECK(a.nv == b.nv && a.ncorners == b.ncorners);
        CHECK(memcmp(a.corners, b.corners, 4 * (size_t)a.ncorners) == 0);
        double dmax = 0;
        for (uint32_t i = 0; i < 3 * a.nv; i++) dmax = fmax(dmax, fabs(a.pos[i] - b.pos[i]));
        CHECK(dmax < 1e-6);
    }
    cg_mesh_free(&a); cg_mesh_free(&b);
}

/* The 4-vertex facet is kept as one polygon (see io_stl.c). */
static void test_polygon_facet(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    if (read_corpus("broken/openscad_toomanyvertices.stl", &m)) {
        CHECK_EQ(m.nf, 13);
        CHECK_EQ(m.ncorners, 40);
        CHECK_EQ(m.nv, 40 - 32);
        REQUIRE(m.offsets);
        CHECK_EQ(cg_mesh_face_size(&m, 12), 4);
        CHECK_EQ(cg_mesh_face_size(&m, 11), 3);
    }
    cg_mesh_free(&m);
}

static void test_round_trips(void) {
    /* a tetrahedron plus a quad and a pentagon (fan-triangulated on write);
     * vertices are used in index order so the welded read-back keeps them */
    static const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1,
                                0.1f, 1e-40f, 3.4028235e38f, -7.25f, 1.0f / 3.0f, 2.5e-8f,
                                5, 5, 5, 6, 5, 5, 6, 6, 5};
    static const uint32_t corners[] = {0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0, 4, 5, 6, 7, 4, 6, 8, 7, 5};
    static const uint32_t offs[] = {0, 3, 6, 9, 12, 16, 21};
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    REQUIRE(cg_mesh_alloc(&m, 9, 0, 6, 21, 1, &err) == CG_OK);
    memcpy(m.pos, pos, sizeof pos);
    memcpy(m.corners, corners, sizeof corners);
    memcpy(m.offsets, offs, sizeof offs);
    static const uint32_t tri[] = {0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0, 4, 5, 6, 4, 6, 7,
                                   4, 6, 8, 4, 8, 7, 4, 7, 5};
    for (int ascii = 0; ascii < 2; ascii++) {
        cg_write_options o;
        memset(&o, 0, sizeof o);
        o.ascii = ascii;
        o.comment = "solid-looking comment";
        size_t n;
        uint8_t *b = write_mem(&m, &o, &n);
        REQUIRE(b);
        CHECK(ascii || n == 84 + 50 * 9);
        CHECK(ascii || memcmp(b, "solid", 5) != 0); /* binary header never starts with "solid" */
        CHECK(cg_probe_stl(b, n, n) > 0);
        cg_mesh r;
        cg_mesh_init(&r);
        cg_result rc = cg_read_stl(b, n, ascii ? "rt-ascii.stl" : "rt.stl", &r, &err);
        if (rc) fprintf(stderr, "   %s\n", err.msg);
        CHECK_EQ(rc, CG_OK);
        CHECK_EQ(r.nv, 9);
        CHECK_EQ(r.nf, 9);
        CHECK(r.offsets == NULL);
        CHECK(r.nv == 9 && memcmp(r.pos, pos, sizeof pos) == 0);
        CHECK(r.ncorners == 27 && memcmp(r.corners, tri, sizeof tri) == 0);
        if (!ascii) { /* facet normal of the first triangle (0,1,2): +z */
            float nz;
            memcpy(&nz, b + 84 + 8, 4);
            CHECK(nz == 1.0f);
        }
        cg_mesh_free(&r);
        free(b);
    }
    cg_mesh_free(&m);
}

static void test_negative_zero_weld(void) {
    static const char text[] =
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
        "  FACET NORMAL 0 0 1\n  OUTER LOOP\n  VERTEX -0 -0 -0\n  VERTEX 0 1 0\n  VERTEX -1 0 0\n  ENDLOOP\n"
        "  ENDFACET\nENDSOLID t\n\nsolid second\nendsolid\n";
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    cg_result rc = cg_read_stl((const uint8_t *)text, sizeof text - 1, "z.stl", &m, &err);
    if (rc) fprintf(stderr, "   %s\n", err.msg);
    REQUIRE(rc == CG_OK);
    CHECK_EQ(m.nv, 4);
    CHECK_EQ(m.nf, 2);
    CHECK(m.corners[3] == 0 && m.corners[4] == 2 && m.corners[5] == 3);
    CHECK(!signbit(m.pos[0]));
    cg_mesh_free(&m);
}

#define F3(a, b, c) "facet normal 0 0 0\nouter loop\nvertex " a "\nvertex " b "\nvertex " c "\nendloop\nendfacet\n"

static void test_bad_inputs(void) {
    expect_parse_error("", 0, "byte 0");
    BAD("hello world", "byte ");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 1 0") "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 1 1\n"
        "endloop\nendfacet\nendsolid\n", "line 14: facet starting on line 9 has 2 vertices");
    BAD("solid x\n" F3("0 0 0", "1 zero 0", "0 1 0") "endsolid\n", "line 5: bad vertex coordinate \"zero\"");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 nan 0") "endsolid\n", "line 6: non-finite");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 1 inf") "endsolid\n", "line 6");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 1") "endsolid\n", "line 6");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 1 0 0") "endsolid\n", "line 6");
    BAD("solid x\nvertex 0 0 0\nendsolid\n", "line 2: \"vertex\" outside a facet");
    BAD("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", "line 2: facet not closed");
    BAD("solid x\nfacet normal 0 0 1\nfacet normal 0 0 1\n", "line 3");
    BAD("solid x\nbanana\nendsolid\n", "line 2: unexpected \"banana\"");
    BAD("solid x\n" F3("0 0 0", "1 0 0", "0 1 0") "endsolid\nendsolid\n", "line 10");
    /* binary: truncated body, non-finite coordinate */
    uint8_t b[84 + 50 * 2];
    memset(b, 0, sizeof b);
    b[80] = 2;
    float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (int t = 0; t < 2; t++)
        for (int k = 0; k < 9; k++) {
            uint32_t u;
            memcpy(&u, &v[k], 4);
            for (int j = 0; j < 4; j++) b[84 + 50 * t + 12 + 4 * k + j] = (uint8_t)(u >> (8 * j));
        }
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK_EQ(cg_read_stl(b, sizeof b, "ok.stl", &m, &err), CG_OK);
    CHECK_EQ(m.nv, 3);
    CHECK_EQ(m.nf, 2);
    cg_mesh_free(&m);
    b[80] = 3; /* claims 3 facets, holds 2 */
    expect_parse_error(b, sizeof b,
                       "byte 80: truncated binary STL: the header declares 3 triangles (234 bytes) but the file has "
                       "184 bytes, room for 2");
    b[80] = 200;
    b[83] = 200; /* ~3.4e9 facets in a 184-byte file: fails before allocating */
    expect_parse_error(b, sizeof b, "byte 80");
    b[80] = 2; b[83] = 0;
    b[84 + 50 + 12 + 4 * 4 + 3] = 0x7f; b[84 + 50 + 12 + 4 * 4 + 2] = 0xc0; /* facet 1 vertex 1 y = NaN */
    expect_parse_error(b, sizeof b, "byte 162: facet 1 vertex 1 has a non-finite coordinate");
}

/* Every truncation of a small binary and ascii STL: clean result, no crash. */
static void test_truncations(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err;
    REQUIRE(cg_mesh_alloc(&m, 4, 0, 4, 12, 0, &err) == CG_OK);
    static const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const uint32_t c[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3};
    memcpy(m.pos, pos, sizeof pos);
    memcpy(m.corners, c, sizeof c);
    for (int ascii = 0; ascii < 2; ascii++) {
        cg_write_options o;
        memset(&o, 0, sizeof o);
        o.ascii = ascii;
        size_t n;
        uint8_t *full = write_mem(&m, &o, &n);
        REQUIRE(full);
        t_truncations(cg_read_stl, "t.stl", full, n, ascii);
        t_corruptions(cg_read_stl, "c.stl", full, n, 777u + (uint32_t)ascii, 2000, 3);
        free(full);
    }
    cg_mesh_free(&m);
}

static void test_probe(void) {
    size_t n;
    const char *p = t_data("formats/stl/openscad_import_bin_solid.stl");
    if (!p) NOTE_SKIP_DATA("formats/stl/openscad_import_bin_solid.stl");
    else {
        uint8_t *b = t_slurp(p, &n);
        CHECK_EQ(cg_probe_stl(b, n, n), 90);
        CHECK_EQ(cg_probe_ply(b, n, n), 0);
        free(b);
    }
    p = t_data("formats/stl/openscad_import_ascii.stl");
    if (!p) NOTE_SKIP_DATA("formats/stl/openscad_import_ascii.stl");
    else {
        uint8_t *b = t_slurp(p, &n);
        CHECK_EQ(cg_probe_stl(b, n < 4096 ? n : 4096, n), 80);
        free(b);
    }
    CHECK_EQ(cg_probe_stl((const uint8_t *)"  solid x\nendsolid x\n", 21, 21), 20);
    CHECK_EQ(cg_probe_stl((const uint8_t *)"solidify\nfacet", 14, 14), 0);
    CHECK_EQ(cg_probe_stl((const uint8_t *)"ply\n", 4, 4), 0);
}

/* A truncated binary STL is found by the probe (it used to be "not a mesh
 * format") and the reader says where and by how much; a count bigger than
 * the file is named. */
static void test_truncated_binary(void) {
    uint8_t b[84 + 50 * 3];
    memset(b, 0, sizeof b);
    memcpy(b, "exported by a CAD tool", 22);
    b[80] = 3;
    float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (int t = 0; t < 3; t++)
        for (int k = 0; k < 9; k++) {
            v[0] = (float)t;
            memcpy(b + 84 + 50 * t + 12 + 4 * k, &v[k], 4);
        }
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    for (int solid = 0; solid < 2; solid++) {
        if (solid) memcpy(b, "solid part", 10); /* the header trap too */
        size_t cut = 84 + 50 * 2 + 17;    /* inside the third triangle */
        const cg_format *f = cg_format_probe(b, cut);
        CHECK(f && !strcmp(f->name, "stl"));
        CHECK(cg_read_memory(b, cut, "cut.stl", NULL, &m, &err) == CG_ERR_PARSE);
        CHECK(strstr(err.msg, "cut.stl: byte 184: truncated binary STL: the file ends inside triangle 2; the "
                              "header's 3 triangles need 234 bytes, the file has 201") != NULL);
        if (!strstr(err.msg, "byte 184")) fprintf(stderr, "   got: %s\n", err.msg);
        /* cut at a triangle boundary: the count is more than the file holds */
        CHECK(cg_read_memory(b, 84 + 50, "short.stl", NULL, &m, &err) == CG_ERR_PARSE);
        CHECK(strstr(err.msg, "short.stl: byte 80: truncated binary STL: the header declares 3 triangles (234 "
                              "bytes) but the file has 134 bytes, room for 1") != NULL);
        /* a header only, no triangle at all */
        CHECK(cg_read_memory(b, 84, "hdr.stl", NULL, &m, &err) == CG_ERR_PARSE);
        CHECK(strstr(err.msg, "truncated binary STL") != NULL);
    }
    /* an absurd count names itself */
    b[83] = 0x7f;
    CHECK(cg_read_memory(b, sizeof b, "big.stl", NULL, &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "2130706435 triangles") != NULL);
    /* other binary files are still nobody's */
    uint8_t png[200] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    CHECK(cg_format_probe(png, sizeof png) == NULL);
    /* trailing bytes after a whole binary STL: read, as before, and probed now */
    b[83] = 0;
    b[80] = 2;
    CHECK(cg_read_memory(b, sizeof b, "trail.stl", NULL, &m, &err) == CG_OK);
    CHECK_EQ(m.nf, 2);
    cg_mesh_free(&m);
    /* a failed write names the reason */
    FILE *f = fopen("/dev/full", "w");
    if (f) {
        REQUIRE(cg_read_memory(b, 84 + 100, "ok.stl", NULL, &m, &err) == CG_OK);
        CHECK(cg_write_stl(&m, f, NULL, &err) == CG_ERR_IO);
        CHECK(strstr(err.msg, "write error: No space left on device") != NULL);
        fclose(f);
        cg_mesh_free(&m);
    }
}

int main(void) {
    RUN(test_corpus_welds);
    RUN(test_same_mesh_three_ways);
    RUN(test_polygon_facet);
    RUN(test_round_trips);
    RUN(test_negative_zero_weld);
    RUN(test_bad_inputs);
    RUN(test_truncations);
    RUN(test_probe);
    RUN(test_truncated_binary);
    return TEST_RESULT();
}
