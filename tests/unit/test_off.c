/* test_off.c - the OFF driver (lib/io/io_off.c): corpus counts, variants,
 * round trips, bad input, huge header counts, truncation. */
#include "test_mesh.h"

#include <stdint.h>
#include <time.h>

/* The driver under test, for the shared helpers (test_mesh.h). */
#define round_trip(m, what) t_round_trip(cg_read_off, cg_write_off, m, NULL, what)
/* The [ST][C][N]OFF variants are written only when asked for (off-ext). */
static const cg_write_options ext = {.off_variants = 1};
#define round_trip_ext(m, what) t_round_trip(cg_read_off, cg_write_off, m, &ext, what)

static cg_result read_str(const char *text, cg_mesh *m, cg_error *err) {
    return cg_read_off((const uint8_t *)text, strlen(text), "t.off", m, err);
}

typedef struct corpus_case {
    const char *path;
    uint32_t nv, nf;
} corpus_case;

static const corpus_case cases[] = {
    {"formats/off/cgal_mpi.off", 90, 52},
    {"formats/off/cgal_P.off", 26, 25},
    {"formats/off/trimesh_comments.off", 8, 6},
    {"more/formats/off/trimesh_whitespace.off", 8, 6},
    {"scans/cgal_bunny00_closed.off", 37706, 75408},
    {"scans/cgal_fandisk.off", 6475, 12946},
    {"scans/cgal_elephant.off", 2775, 5558},
    {"scans/cgal_camel.off", 9770, 19536},
    {"scans/cgal_bear.off", 13826, 27648},
    {"broken/cgal_elephant-with-holes.off", 2798, 4463},
    {"broken/cgal_blobby-shuffled.off", 2027, 4050},
    {"broken/cgal_degtri_sliding.off", 8, 8},
    {"more/broken/igl_cow.off", 2762, 5520},
    {"more/scans/igl_fertility.off", 4494, 9000},
    {"csg/ballA.off", 1900, 3796},
};

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *path = t_data(cases[i].path);
        if (!path) { NOTE_SKIP_DATA(cases[i].path); continue; }
        size_t n;
        uint8_t *b = t_slurp(path, &n);
        REQUIRE(b);
        cg_mesh m;
        cg_mesh_init(&m);
        cg_error err = {0};
        cg_result r = cg_read_off(b, n, cases[i].path, &m, &err);
        if (r != CG_OK) fprintf(stderr, "%s\n", err.msg);
        CHECK(r == CG_OK);
        CHECK_EQ(m.nv, cases[i].nv);
        CHECK_EQ(m.nf, cases[i].nf);
        CHECK(cg_probe_off(b, n, n) > 0);
        if (!strcmp(cases[i].path, "formats/off/cgal_mpi.off")) {
            static const uint32_t sizes[][2] = {{3, 13}, {4, 12}, {5, 2}, {6, 10}, {7, 3}, {8, 6}, {9, 2}, {10, 4}};
            for (int k = 0; k < 8; k++) CHECK_EQ(t_faces_of_size(&m, sizes[k][0]), sizes[k][1]);
        }
        if (!strcmp(cases[i].path, "formats/off/cgal_P.off")) {
            CHECK_EQ(t_faces_of_size(&m, 3), 2);
            CHECK_EQ(t_faces_of_size(&m, 4), 21);
            CHECK_EQ(t_faces_of_size(&m, 6), 2);
        }
        if (strstr(cases[i].path, "trimesh_")) {
            CHECK_EQ(t_faces_of_size(&m, 4), 6);
            CHECK(m.pos[3] == 0.0f && m.pos[4] == 1.632993f); /* the vertex with a comment after it */
            CHECK(m.col == NULL);                             /* face colours are skipped */
        }
        if (m.offsets == NULL) CHECK(m.ncorners == 3 * m.nf);
        round_trip(&m, cases[i].path);
        cg_mesh_free(&m);
        free(b);
    }
}

static void test_variants(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};

    /* counts on the keyword line, comments everywhere, face colour */
    CHECK(read_str("# lead\nOFF 3 1 0 # c\n0 0 0\n1 0 # mid\n 0\n0 1 0\n3 0 1 2 255 0 0\n", &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 3);
    CHECK_EQ(m.nf, 1);
    CHECK(m.offsets == NULL && m.col == NULL);

    /* no edge count, glued keyword, headerless */
    CHECK(read_str("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &m, &err) == CG_OK);
    CHECK_EQ(m.nf, 1);
    CHECK(read_str("OFF3 1 0\n0 0 0 1 0 0 0 1 0 3 0 1 2\n", &m, &err) == CG_OK);
    CHECK_EQ(m.nf, 1);
    CHECK(read_str("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 3);

    /* COFF: integer colours (with and without alpha) and float colours */
    CHECK(read_str("COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0 128\n0 1 0 0.5 0.25 1 0.75\n3 0 1 2\n", &m, &err) ==
          CG_OK);
    REQUIRE(m.col);
    CHECK(m.col[0] == 1.0f && m.col[1] == 0.0f && m.col[3] == 1.0f);
    CHECK(m.col[5] == 1.0f && m.col[7] == 128 / 255.0f);
    CHECK(m.col[8] == 0.5f && m.col[9] == 0.25f && m.col[10] == 1.0f && m.col[11] == 0.75f);
    round_trip_ext(&m, "coff");

    /* NOFF, CNOFF, STOFF */
    CHECK(read_str("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 -1\n3 0 1 2\n", &m, &err) == CG_OK);
    REQUIRE(m.nrm);
    CHECK(m.nrm[2] == 1.0f && m.nrm[8] == -1.0f);
    round_trip_ext(&m, "noff");
    CHECK(read_str("CNOFF\n3 1 0\n0 0 0 0 0 1 10 20 30\n1 0 0 0 0 1 1 2 3 4\n0 1 0 0 0 1 0 0 0\n3 0 1 2\n", &m,
                   &err) == CG_OK);
    CHECK(m.nrm && m.col && m.col[0] == 10 / 255.0f && m.col[7] == 4 / 255.0f);
    round_trip_ext(&m, "cnoff");
    CHECK(read_str("STOFF\n3 1 0\n0 0 0 0.5 1\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n", &m, &err) == CG_OK);
    CHECK(m.uv && m.uv[0] == 0.5f && m.uv[1] == 1.0f);
    round_trip_ext(&m, "stoff");
    CHECK(read_str("STCOFF\n3 1 0\n0 0 0 1 2 3 0.5 1\n1 0 0 1 2 3 1 0\n0 1 0 1 2 3 0 1\n3 0 1 2\n", &m, &err) ==
          CG_OK);
    CHECK(m.uv && m.col && m.uv[0] == 0.5f && m.col[0] == 1 / 255.0f);
    round_trip_ext(&m, "stcoff");

    /* float colours that print as integers still round-trip */
    cg_mesh_free(&m);
    REQUIRE(cg_mesh_alloc(&m, 3, CG_ATTR_COLOR, 1, 3, 0, &err) == CG_OK);
    float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, c[12] = {1, 0, 0, 1, 0, 1, 0, 1, 0.3f, 0.3f, 0.3f, 1};
    memcpy(m.pos, p, sizeof p);
    memcpy(m.col, c, sizeof c);
    for (uint32_t i = 0; i < 3; i++) m.corners[i] = i;
    round_trip_ext(&m, "float colours");

    /* an empty mesh */
    CHECK(read_str("OFF\n0 0 0\n", &m, &err) == CG_OK);
    CHECK(m.nv == 0 && m.nf == 0);
    cg_mesh_free(&m);
}

static void test_bad_input(void) {
    static const char *bad[] = {
        "",
        "# nothing\n",
        "PLY\n",
        "OFF\n",
        "OFF\n3\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n",                  /* truncated vertices */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n",           /* missing face */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",    /* truncated face */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",  /* index out of range */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", /* negative index */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",    /* 2 vertices */
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n",
        "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 1e40\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0.0.0\n0 1 0\n3 0 1 2\n",
        "OFF\n-3 1 0\n",
        "OFF\n4000000000 1 0\n0 0 0\n",
        "OFF\n4294967295 4294967295 0\n",
        "OFF\n99999999999999999999999 1 0\n",
        "OFF\n3 400000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n",
        "COFF\n3 1 0\n0 0 0 1 2\n1 0 0 1 2 3\n0 1 0 1 2 3\n3 0 1 2\n",
        "COFF\n3 1 0\n0 0 0 300 0 0\n1 0 0 1 2 3\n0 1 0 1 2 3\n3 0 1 2\n",
        "OFF\n1.5 1 0\n",
        "\x01\x02OFF\n",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int fails = t_fail;
        t_expect_parse_error(cg_read_off, "bad.off", bad[i], strlen(bad[i]), "bad.off: line ");
        if (t_fail != fails) fprintf(stderr, "   (bad input %zu)\n", i);
    }
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    CHECK(read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n\n3 0 1 7\n", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "line 7:") != NULL && strstr(err.msg, "7 out of range") != NULL);
    CHECK(read_str("4OFF\n1 0 0\n0 0 0 0\n", &m, &err) == CG_ERR_UNSUPPORTED);
    CHECK(read_str("OFF BINARY\n", &m, &err) == CG_ERR_UNSUPPORTED);

    /* a header claiming 4e9 vertices fails fast, before allocating */
    clock_t t0 = clock();
    CHECK(read_str("OFF\n4000000000 4000000000 0\n0 0 0\n", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "4000000000") != NULL);
    CHECK((double)(clock() - t0) / CLOCKS_PER_SEC < 0.5);
}

static void test_truncation(void) {
    const char *s = "# cut\nCOFF\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0 128\n0.5 1e-3 0 0.5 0.5 0.5\n"
                    "1 1 1 1 1 1 1 # x\n3 0 1 2 1 0 0\n4 0 1 3 2\n";
    t_every_prefix(cg_read_off, "cut.off", s);
}

static void test_probe(void) {
    const char *yes[] = {"OFF\n", "  # c\n\nCOFF 1 2 3", "NOFF\n", "CNOFF\n", "STOFF\n", "OFF8 6 12\n"};
    const char *no[] = {"OFFSET 1\n", "ply\n", "v 1 2 3\n", "solid x\n", "3 1 0\n"};
    for (size_t i = 0; i < sizeof yes / sizeof yes[0]; i++)
        CHECK(cg_probe_off((const uint8_t *)yes[i], strlen(yes[i]), strlen(yes[i])) > 0);
    for (size_t i = 0; i < sizeof no / sizeof no[0]; i++)
        CHECK_EQ(cg_probe_off((const uint8_t *)no[i], strlen(no[i]), strlen(no[i])), 0);
}

/* Plain OFF by default (Open3D and meshio read nothing else), the seams the
 * dropped attributes split welded; the variants behind "off-ext". */
static void test_plain_default(void) {
    cg_mesh m, r;
    cg_mesh_init(&m);
    cg_mesh_init(&r);
    cg_error err = {0};
    /* a quad with a normal seam along its diagonal: 6 vertices, 4 points */
    REQUIRE(read_str("NOFF\n6 2 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 0 0 0 1 0\n1 1 0 0 1 0\n0 1 0 0 1 0\n"
                     "3 0 1 2\n3 3 4 5\n", &m, &err) == CG_OK);
    size_t len;
    char *t = (char *)t_write_mem(cg_write_off, &m, NULL, &len);
    REQUIRE(t);
    CHECK(len > 4 && !memcmp(t, "OFF\n", 4));
    CHECK(strstr(t, "\n4 2 0\n") != NULL);
    CHECK(cg_read_off((const uint8_t *)t, len, "p.off", &r, &err) == CG_OK);
    CHECK(r.nv == 4 && r.nf == 2 && !r.nrm);
    free(t);
    cg_mesh_free(&r);
    /* "off-ext" reaches the writer: NOFF, lossless */
    CHECK(cg_format_by_name("off-ext") != NULL && cg_format_by_name("off-bogus") == NULL);
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    REQUIRE(f);
    CHECK(cg_write_stream(&m, f, "off-ext", NULL, &err) == CG_OK);
    fclose(f);
    CHECK(n > 5 && !memcmp(buf, "NOFF\n", 5));
    CHECK(cg_read_off((const uint8_t *)buf, n, "e.off", &r, &err) == CG_OK);
    CHECK(t_mesh_equal(&m, &r));
    free(buf);
    cg_mesh_free(&r);
    /* and plain through the stream too, with colours and uvs dropped */
    REQUIRE(read_str("STCOFF\n3 1 0\n0 0 0 1 2 3 0.5 1\n1 0 0 1 2 3 1 0\n0 1 0 1 2 3 0 1\n3 0 1 2\n", &m, &err) ==
            CG_OK);
    buf = NULL;
    f = open_memstream(&buf, &n);
    REQUIRE(f);
    CHECK(cg_write_stream(&m, f, "off", NULL, &err) == CG_OK);
    fclose(f);
    CHECK(n > 4 && !memcmp(buf, "OFF\n3 1 0\n0 0 0\n", 16));
    free(buf);
    /* a failed write names the reason */
    f = fopen("/dev/full", "w");
    if (f) {
        CHECK(cg_write_off(&m, f, NULL, &err) == CG_ERR_IO);
        CHECK(strstr(err.msg, "write error: No space left on device") != NULL);
        fclose(f);
    }
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_corpus);
    RUN(test_variants);
    RUN(test_bad_input);
    RUN(test_truncation);
    RUN(test_probe);
    RUN(test_plain_default);
    return TEST_RESULT();
}
