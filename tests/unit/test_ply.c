/* test_ply.c - PLY driver: corpus counts (MANIFEST.metrics.json), round
 * trips in every variant, tristrips, and every kind of bad input. */
#include "io_internal.h"
#include "test_mesh.h"

#include <stdint.h>

/* The hand-built binary inputs below are little-endian. */
static int cg_host_le_for_tests(void) {
    const uint16_t one = 1;
    uint8_t b;
    memcpy(&b, &one, 1);
    return b == 1;
}

/* The driver under test, for the shared helpers (test_mesh.h). */
#define read_corpus(rel, m) t_read_corpus(cg_read_ply, rel, m)
#define write_mem(m, o, n) t_write_mem(cg_write_ply, m, o, n)
#define round_trip(m, o, label) t_round_trip(cg_read_ply, cg_write_ply, m, o, label)
#define expect_parse_error(data, n, where) t_expect_parse_error(cg_read_ply, "bad.ply", data, n, where)
#define BAD(text, where) expect_parse_error(text, sizeof(text) - 1, where)

static void test_corpus_counts(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    if (read_corpus("scans/horse.ply", &m)) {
        CHECK_EQ(m.nv, 48485); CHECK_EQ(m.nf, 96966);
        CHECK(m.nrm != NULL); CHECK(m.offsets == NULL);
    }
    if (read_corpus("formats/ply/camel_be.ply", &m)) { CHECK_EQ(m.nv, 9770); CHECK_EQ(m.nf, 19536); }
    if (read_corpus("scans/stanford_bunny_bun_zipper.ply", &m)) { CHECK_EQ(m.nv, 35947); CHECK_EQ(m.nf, 69451); }
    if (read_corpus("scans/dragon_vrip_res4.ply", &m)) { CHECK_EQ(m.nv, 5205); CHECK_EQ(m.nf, 11102); }
    if (read_corpus("broken/trimesh_cycloidal.ply", &m)) {
        CHECK_EQ(m.nv, 21384); CHECK_EQ(m.nf, 43368); CHECK(m.col != NULL);
    }
    if (read_corpus("more/formats/ply/trimesh_fixed_top.ply", &m)) { CHECK_EQ(m.nv, 2374); CHECK_EQ(m.nf, 4772); }
    if (read_corpus("more/large/igea_be.ply", &m)) { CHECK_EQ(m.nv, 134345); CHECK_EQ(m.nf, 268686); }
    if (read_corpus("large/stanford_dragon_vrip.ply", &m)) {
        CHECK_EQ(m.nv, 437645); CHECK_EQ(m.nf, 871414); CHECK_EQ(m.ncorners, 3 * 871414);
        /* bbox from the MANIFEST */
        float lo = 1e30f, hi = -1e30f;
        for (uint32_t i = 0; i < m.nv; i++) {
            if (m.pos[3 * i] < lo) lo = m.pos[3 * i];
            if (m.pos[3 * i] > hi) hi = m.pos[3 * i];
        }
        CHECK_NEAR(lo, -0.10832399874925613, 1e-9);
        CHECK_NEAR(hi, 0.09656620025634766, 1e-9);
    }
    if (read_corpus("formats/ply/assimp_cube_uv.ply", &m)) {
        CHECK_EQ(m.nv, 24); CHECK_EQ(m.nf, 6); CHECK_EQ(m.ncorners, 24);
        CHECK(m.uv != NULL); CHECK(m.nrm != NULL); CHECK(m.offsets != NULL);
        for (uint32_t f = 0; f < m.nf; f++) CHECK_EQ(cg_mesh_face_size(&m, f), 4);
        int in_range = 1;
        for (uint32_t i = 0; i < 2 * m.nv; i++) in_range &= m.uv[i] >= 0.0f && m.uv[i] <= 1.0f;
        CHECK(in_range);
    }
    cg_mesh_free(&m);
}

static void test_binary_ascii_twins(void) {
    cg_mesh a, b;
    cg_mesh_init(&a);
    cg_mesh_init(&b);
    if (read_corpus("formats/ply/draco_test_pos_color.ply", &a) &&
        read_corpus("formats/ply/draco_test_pos_color_ascii.ply", &b)) {
        CHECK_EQ(a.nv, 114); CHECK_EQ(a.nf, 224);
        REQUIRE(a.col && b.col);
        /* the ascii twin prints positions with 6 digits: near, not bit-equal;
         * topology and uchar colours are identical */
        CHECK(a.nv == b.nv && a.nf == b.nf && a.ncorners == b.ncorners);
        CHECK(memcmp(a.corners, b.corners, a.ncorners * sizeof(uint32_t)) == 0);
        CHECK(t_same_floats(a.col, b.col, 4 * (size_t)a.nv));
        double dmax = 0;
        for (uint32_t i = 0; i < 3 * a.nv; i++) dmax = fmax(dmax, fabs(a.pos[i] - b.pos[i]));
        CHECK(dmax < 1e-6);
        /* uchar colours map to exactly c/255 */
        int exact = 1;
        for (uint32_t i = 0; i < 4 * a.nv; i++) {
            float c = a.col[i];
            exact &= (float)lrintf(c * 255.0f) / 255.0f == c;
        }
        CHECK(exact);
    }
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

/* A mesh exercising every attribute, awkward floats and mixed polygons. */
static void make_test_mesh(cg_mesh *m, int byte_colors, int big_face) {
    uint32_t nv = big_face ? 300 : 7;
    uint32_t sizes[4] = {3, 4, 3, big_face ? 300 : 5};
    uint32_t nc = sizes[0] + sizes[1] + sizes[2] + sizes[3];
    cg_error err;
    REQUIRE(cg_mesh_alloc(m, nv, CG_ATTR_NORMAL | CG_ATTR_UV | CG_ATTR_COLOR, 4, nc, 1, &err) == CG_OK);
    const float odd[] = {0.1f, -0.0f, 1e-40f /* subnormal */, 3.4028235e38f, -1.17549435e-38f, 123456.789f,
                         1.0f / 3.0f, 7e-10f, -2.5f};
    for (uint32_t i = 0; i < nv; i++) {
        for (int k = 0; k < 3; k++) {
            float x = odd[(i * 3 + (uint32_t)k) % 9];
            m->pos[3 * i + k] = fabsf(x) < 1e30f ? x * (float)(i + 1) : x;
            m->nrm[3 * i + k] = (float)k / 7.0f - (float)i;
        }
        m->uv[2 * i] = (float)i / 11.0f;
        m->uv[2 * i + 1] = 1.0f - (float)i / 13.0f;
        for (int k = 0; k < 4; k++)
            m->col[4 * i + k] = byte_colors ? (float)((i * 37 + (uint32_t)k * 91) % 256) / 255.0f
                                            : (float)(i + 1) / (float)(k + 9);
    }
    uint32_t c = 0;
    m->offsets[0] = 0;
    for (uint32_t f = 0; f < 4; f++) {
        for (uint32_t j = 0; j < sizes[f]; j++) m->corners[c + j] = (f * 2 + j) % nv;
        c += sizes[f];
        m->offsets[f + 1] = c;
    }
}

static void test_round_trips(void) {
    for (int variant = 0; variant < 3; variant++) {
        cg_mesh m;
        cg_mesh_init(&m);
        make_test_mesh(&m, variant != 1, variant == 2);
        cg_write_options o;
        memset(&o, 0, sizeof o);
        o.comment = "round trip\nsecond line";
        round_trip(&m, &o, "le.ply");
        o.big_endian = 1;
        round_trip(&m, &o, "be.ply");
        o.big_endian = 0;
        o.ascii = 1;
        round_trip(&m, &o, "ascii.ply");

        /* header choices: uchar colours when exact, int count for big faces */
        size_t n;
        memset(&o, 0, sizeof o);
        char *b = (char *)write_mem(&m, &o, &n);
        REQUIRE(b);
        char *eh = strstr(b, "end_header\n");
        REQUIRE(eh);
        *eh = 0;
        CHECK((strstr(b, "property uchar red") != NULL) == (variant != 1));
        CHECK((strstr(b, "property list uchar int vertex_indices") != NULL) == (variant != 2));
        CHECK(strstr(b, "property float s\nproperty float t\n") != NULL);
        free(b);
        cg_mesh_free(&m);
    }
    /* triangles only (offsets NULL: the fast paths) and attribute dropping */
    cg_mesh m;
    cg_mesh_init(&m);
    if (read_corpus("scans/horse.ply", &m)) {
        cg_write_options o;
        memset(&o, 0, sizeof o);
        round_trip(&m, &o, "horse-le.ply");
        o.big_endian = 1;
        round_trip(&m, &o, "horse-be.ply");
        o.big_endian = 0;
        o.no_normals = 1;
        size_t n;
        uint8_t *b = write_mem(&m, &o, &n);
        REQUIRE(b);
        cg_mesh back;
        cg_mesh_init(&back);
        cg_error err;
        CHECK_EQ(cg_read_ply(b, n, "x", &back, &err), CG_OK);
        CHECK(back.nrm == NULL);
        CHECK(t_same_floats(back.pos, m.pos, 3 * (size_t)m.nv));
        cg_mesh_free(&back);
        free(b);
    }
    cg_mesh_free(&m);
    /* empty mesh */
    cg_mesh e;
    cg_mesh_init(&e);
    cg_write_options o;
    memset(&o, 0, sizeof o);
    /* the reader allocates the (empty) arrays the writer wrote from NULL */
    t_round_trip_eq(cg_read_ply, cg_write_ply, t_mesh_equal_empty_ok, &e, &o, "empty.ply");
    o.ascii = 1;
    t_round_trip_eq(cg_read_ply, cg_write_ply, t_mesh_equal_empty_ok, &e, &o, "empty-ascii.ply");
}

static void test_tristrips(void) {
    /* strip 0 1 2 3 4: (0 1 2) (2 1 3) (2 3 4); restart; 5 6 6 7: both degenerate;
     * restart; 4 5 6 7: (4 5 6) (6 5 7) */
    static const char text[] =
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 2 0\n1 2 0\n0 3 0\n1 3 0\n"
        "17 0 1 2 3 4 -1 5 6 6 7 -1 4 5 6 7 -1 -1\n";
    static const uint32_t want[] = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 5, 6, 6, 5, 7};
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    cg_result rc = cg_read_ply((const uint8_t *)text, sizeof text - 1, "strip.ply", &m, &err);
    if (rc) fprintf(stderr, "   %s\n", err.msg);
    REQUIRE(rc == CG_OK);
    CHECK_EQ(m.nf, 5);
    CHECK(m.offsets == NULL);
    CHECK(m.ncorners == 15 && memcmp(m.corners, want, sizeof want) == 0);
    /* all triangles face +z, as the strip did */
    int up = 1;
    for (uint32_t f = 0; f < m.nf; f++) {
        const float *a = m.pos + 3 * m.corners[3 * f], *b = m.pos + 3 * m.corners[3 * f + 1],
                    *c = m.pos + 3 * m.corners[3 * f + 2];
        up &= (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0;
    }
    CHECK(up);

    /* the same strip in binary big-endian, uint indices with 0xffffffff restarts */
    uint8_t bin[1024];
    const char *hdr = "ply\nformat binary_big_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
                      "property float z\nelement tristrips 1\nproperty list uint uint vertex_indices\nend_header\n";
    size_t n = strlen(hdr);
    memcpy(bin, hdr, n);
    for (uint32_t i = 0; i < 24; i++) {
        float v = m.pos[i];
        uint32_t u;
        memcpy(&u, &v, 4);
        for (int k = 0; k < 4; k++) bin[n++] = (uint8_t)(u >> (24 - 8 * k));
    }
    static const int64_t strip[] = {17, 0, 1, 2, 3, 4, -1, 5, 6, 6, 7, -1, 4, 5, 6, 7, -1, -1};
    for (int i = 0; i < 18; i++) {
        uint32_t u = (uint32_t)strip[i];
        for (int k = 0; k < 4; k++) bin[n++] = (uint8_t)(u >> (24 - 8 * k));
    }
    cg_mesh b2;
    cg_mesh_init(&b2);
    rc = cg_read_ply(bin, n, "strip-be.ply", &b2, &err);
    if (rc) fprintf(stderr, "   %s\n", err.msg);
    CHECK_EQ(rc, CG_OK);
    CHECK(t_mesh_equal(&m, &b2));
    cg_mesh_free(&b2);
    cg_mesh_free(&m);
}

static void test_skipping(void) {
    /* unknown elements (with lists) before and after, unknown properties,
     * \r\n line ends, vertex_index spelling, face properties after the list */
    static const char text[] =
        "ply\r\nformat ascii 1.0\r\ncomment hi\r\nobj_info x\r\n"
        "element material 2\r\nproperty list uchar float weights\r\nproperty uchar id\r\n"
        "element vertex 4\r\nproperty double x\r\nproperty int quality\r\nproperty float y\r\nproperty float z\r\n"
        "property list int int junk\r\nproperty uchar red\r\nproperty uchar green\r\n"
        "element face 2\r\nproperty list uchar uint vertex_index\r\nproperty float area\r\n"
        "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
        "3 0.5 1e3 -2 7\r\n0 5\r\n"
        "0 1 0 0 2 7 8 1 2\r\n1 2 0 0 0 3 4\r\n0 3 1 0 1 9 5 6\r\n1 4 1 0 0 9 9\r\n"
        "3 0 1 2 0.5\r\n4 0 1 3 2 1.5\r\n0 1\r\n";
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    cg_result rc = cg_read_ply((const uint8_t *)text, sizeof text - 1, "skip.ply", &m, &err);
    if (rc) fprintf(stderr, "   %s\n", err.msg);
    REQUIRE(rc == CG_OK);
    CHECK_EQ(m.nv, 4);
    CHECK_EQ(m.nf, 2);
    CHECK_EQ(m.ncorners, 7);
    CHECK(m.col == NULL); /* no blue: colours incomplete, ignored */
    CHECK(m.pos[3] == 1.0f && m.pos[4] == 0.0f && m.pos[10] == 1.0f);

    /* the same layout in binary little endian */
    uint8_t bin[2048];
    const char *hdr =
        "ply\nformat binary_little_endian 1.0\n"
        "element material 1\nproperty list uchar float weights\n"
        "element vertex 3\nproperty float x\nproperty list ushort short junk\nproperty float y\nproperty float z\n"
        "element face 1\nproperty uchar flags\nproperty list ushort int vertex_indices\nproperty double area\n"
        "end_header\n";
    size_t n = strlen(hdr);
    memcpy(bin, hdr, n);
    bin[n++] = 2; /* weights: 2 floats */
    memset(bin + n, 0, 8); n += 8;
    for (int v = 0; v < 3; v++) {
        float xyz[3] = {(float)v, (float)(v * v), -1.0f};
        memcpy(bin + n, &xyz[0], 4); n += 4;
        bin[n++] = 1; bin[n++] = 0; bin[n++] = 0xaa; bin[n++] = 0xbb; /* junk: 1 short */
        memcpy(bin + n, &xyz[1], 8); n += 8;
    }
    bin[n++] = 0x55;
    bin[n++] = 3; bin[n++] = 0;
    for (int32_t k = 0; k < 3; k++) { memcpy(bin + n, &k, 4); n += 4; }
    memset(bin + n, 0, 8); n += 8;
    if (cg_host_le_for_tests()) {
        rc = cg_read_ply(bin, n, "skip-le.ply", &m, &err);
        if (rc) fprintf(stderr, "   %s\n", err.msg);
        CHECK_EQ(rc, CG_OK);
        CHECK_EQ(m.nv, 3); CHECK_EQ(m.nf, 1);
        CHECK(m.pos[6] == 2.0f && m.pos[7] == 4.0f && m.pos[8] == -1.0f);
        CHECK(m.corners[2] == 2);
    }
    cg_mesh_free(&m);
}

static void test_float_colors_and_alpha(void) {
    static const char text[] =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "property float red\nproperty float green\nproperty float blue\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0.25 0.5 0.1\n1 0 0 1 1 1\n0 1 0 0 0 0\n3 0 1 2\n";
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    REQUIRE(cg_read_ply((const uint8_t *)text, sizeof text - 1, "fc.ply", &m, &err) == CG_OK);
    REQUIRE(m.col);
    CHECK(m.col[0] == 0.25f && m.col[2] == 0.1f && m.col[3] == 1.0f);
    /* 0.1 is not k/255: written as float, read back bit-exact */
    cg_write_options o;
    memset(&o, 0, sizeof o);
    round_trip(&m, &o, "fc-le.ply");
    cg_mesh_free(&m);
}

static void test_bad_inputs(void) {
#define H3 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n" \
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    expect_parse_error("", 0, "line 1");
    BAD("plx\nformat ascii 1.0\n", "line 1");
    BAD("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n", "end_header");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nbogus line here\nend_header\n", "line 4");
    BAD("ply\nformat ebcdic 1.0\nend_header\n", "line 2");
    BAD("ply\nformat ascii 2.0\nend_header\n", "line 2");
    BAD("ply\nelement vertex 1\nproperty float x\nend_header\n", "format");
    BAD("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "line 3");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", "line 4");
    BAD("ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", "line 3");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\nend_header\n", "line 4");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
        "no scalar x, y and z");
    BAD("ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
        "no vertex element");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty uchar n\nend_header\n0 0 0\n1\n", "no vertex_indices");
    BAD("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n3 0 0 0\n", "not of integers");
    /* header counts bounded by the data: fail before allocating */
    BAD("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0123456789", "line 3");
    BAD("ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n", "line 3");
    BAD("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 99999999999\nproperty list uchar int vertex_indices\nend_header\n"
        "012345678901234567890123456789012345", "line 7");
    BAD("ply\nformat binary_little_endian 1.0\nelement junk 10000000000000000000\nproperty list uchar int j\n"
        "end_header\n", "line 3");
    /* ascii data */
    BAD(H3 "0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "line 12: vertex 2: missing value for z"); /* too few */
    BAD(H3 "0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n", "line 11: vertex 1 has more values"); /* too many */
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "face 0 has vertex index 3 out of range");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "line 13: face 0 has vertex index -1");
    BAD(H3 "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "vertex 1");
    BAD(H3 "0 0 0\n1 0 0\n0 1 inf\n3 0 1 2\n", "line 12: vertex 2 has a non-finite");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0 has 2 vertices");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "line 13");              /* list shorter than its count */
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n", "line 13");          /* count beyond uchar */
    BAD(H3 "0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", "bad value \"x\"");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", "line 13");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n", "line 7: element face declares 1 records"); /* face missing */
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n0 1 0\n", "line 13: face 0 has 0 vertices");
    BAD(H3 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\ntrailing\n", "line 14: unexpected data");
    /* binary data */
#define HB "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" \
           "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    {
        uint8_t b[512];
        size_t h = strlen(HB), n;
        memcpy(b, HB, h);
        float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        memcpy(b + h, v, 36);
        uint8_t faces[26] = {3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};
        memcpy(b + h + 36, faces, 26);
        n = h + 62;
        cg_mesh m;
        cg_mesh_init(&m);
        cg_error err = {0};
        CHECK_EQ(cg_read_ply(b, n, "ok.ply", &m, &err), CG_OK);
        CHECK_EQ(m.nf, 2);
        cg_mesh_free(&m);
        if (cg_host_le_for_tests()) {
            char msg[64];
            b[h + 36 + 13 + 5] = 9; /* face 1, second index -> 9 */
            snprintf(msg, sizeof msg, "byte %zu: face 1 has vertex index 9", h + 36 + 13 + 5);
            expect_parse_error((char *)b, n, msg);
            b[h + 36 + 13 + 5] = 0xff; b[h + 36 + 13 + 6] = 0xff; b[h + 36 + 13 + 7] = 0xff; b[h + 36 + 13 + 8] = 0xff;
            expect_parse_error((char *)b, n, "index -1 out of range");
            b[h + 36 + 13 + 5] = 1; b[h + 36 + 13 + 6] = 0; b[h + 36 + 13 + 7] = 0; b[h + 36 + 13 + 8] = 0;
            b[h + 36 + 13] = 200; /* list count runs past the end */
            expect_parse_error((char *)b, n, "byte ");
            b[h + 36 + 13] = 2;
            expect_parse_error((char *)b, n, "face 1 has 2 vertices");
            b[h + 36 + 13] = 3;
            float bad = NAN;
            memcpy(b + h + 16, &bad, 4); /* vertex 1 y */
            snprintf(msg, sizeof msg, "byte %zu: vertex 1 has a non-finite", h + 12);
            expect_parse_error((char *)b, n, msg);
            bad = -INFINITY;
            memcpy(b + h + 16, &bad, 4);
            expect_parse_error((char *)b, n, "vertex 1");
            memset(b + h + 16, 0, 4);
            expect_parse_error((char *)b, n - 1, "byte ");  /* truncated face */
            expect_parse_error((char *)b, h + 20, "line 3"); /* vertex data truncated: caught by the count bound */
        }
    }
}

/* Every truncation and some corruption of small valid files: clean failure
 * or success, never a crash (run under ASan/UBSan to make this meaningful). */
static void test_truncations(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    make_test_mesh(&m, 1, 0);
    for (int variant = 0; variant < 3; variant++) {
        cg_write_options o;
        memset(&o, 0, sizeof o);
        o.big_endian = variant == 1;
        o.ascii = variant == 2;
        size_t n;
        uint8_t *full = write_mem(&m, &o, &n);
        REQUIRE(full);
        t_truncations(cg_read_ply, "t.ply", full, n, variant == 2); /* binary: every byte matters */
        t_corruptions(cg_read_ply, "c.ply", full, n, 12345u + (uint32_t)variant, 3000, 4);
        free(full);
    }
    cg_mesh_free(&m);
}

static void test_probe(void) {
    CHECK(cg_probe_ply((const uint8_t *)"ply\nformat", 10, 10) > 0);
    CHECK(cg_probe_ply((const uint8_t *)"ply\r\nformat", 11, 11) > 0);
    CHECK(cg_probe_ply((const uint8_t *)"plyx\n", 5, 5) == 0);
    CHECK(cg_probe_ply((const uint8_t *)"solid x\n", 8, 8) == 0);
    CHECK(cg_probe_ply((const uint8_t *)"pl", 2, 2) == 0);
}

/* The shared number parsers (io_internal.h) must agree with strtof/strtod
 * bit for bit, and cg_format_f32 must read back exactly. */
static void test_number_parsers(void) {
    uint64_t seed = 0x1234567887654321ull;
    int bad32 = 0, bad64 = 0, badfmt = 0;
    for (int it = 0; it < 200000; it++) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        uint32_t r = (uint32_t)(seed >> 32);
        char s[64];
        float x;
        uint32_t bits = r;
        memcpy(&x, &bits, 4);
        if (!cg_finite_f32(x)) x = (float)r / 7.0f;
        switch (it % 5) {
        case 0: snprintf(s, sizeof s, "%.9g", (double)x); break;
        case 1: snprintf(s, sizeof s, "%.6f", (double)((int32_t)r) / 1e5); break;
        case 2: snprintf(s, sizeof s, "%.17g", (double)x * 1.0000001); break;
        case 3: snprintf(s, sizeof s, "%de%d", (int)(r % 100000) - 50000, (int)(r >> 24) % 60 - 30); break;
        default: snprintf(s, sizeof s, "%.25f", (double)(r % 1000) / 997.0); break;
        }
        const uint8_t *p = (const uint8_t *)s, *end = p + strlen(s);
        float f;
        double d;
        if (!cg_parse_f32(&p, end, &f) || p != end || memcmp(&f, &(float){strtof(s, NULL)}, 4) != 0) bad32++;
        p = (const uint8_t *)s;
        if (!cg_parse_f64(&p, end, &d) || p != end || d != strtod(s, NULL)) bad64++;
        char t[32];
        int len = cg_format_f32(t, x);
        p = (const uint8_t *)t;
        if (!cg_parse_f32(&p, p + len, &f) || memcmp(&f, &x, 4) != 0) badfmt++;
    }
    CHECK_EQ(bad32, 0);
    CHECK_EQ(bad64, 0);
    CHECK_EQ(badfmt, 0);
    /* float rounding ties and edge cases (the double-rounding trap) */
    static const char *edge[] = {"1.0000000596046448", "1.0000000596046446", "1.00000005960464477539062500001", "1.000000059604644775390625",
                                 "0.5000000298023223876953125", "3.4028235677973366e38", "1e-45", "7e-46",
                                 "1.17549435e-38", "-0", "+.5", "5.", "00012.50e+2", "1e400", "-1e-400",
                                 "123456789012345678901234567890", "0.000000000000000000000000000001234"};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
        const uint8_t *p = (const uint8_t *)edge[i], *end = p + strlen(edge[i]);
        float f = 0, want = strtof(edge[i], NULL);
        CHECK(cg_parse_f32(&p, end, &f) && p == end && memcmp(&f, &want, 4) == 0);
    }
    const uint8_t *p = (const uint8_t *)"1.5/2";
    float f;
    CHECK(cg_parse_f32(&p, p + 5, &f) && f == 1.5f && *p == '/');
    p = (const uint8_t *)"abc";
    CHECK(!cg_parse_f32(&p, p + 3, &f));
    int64_t v;
    p = (const uint8_t *)"-9223372036854775808";
    CHECK(cg_parse_i64(&p, p + 20, &v) && v == INT64_MIN);
    p = (const uint8_t *)"9223372036854775808";
    CHECK(!cg_parse_i64(&p, p + 19, &v));
    const uint8_t text[] = "a\nb\n\nc";
    CHECK_EQ(cg_line_of(text, text + 5), 4);
    CHECK_EQ(cg_line_of(text, text), 1);
}

/* --no-uvs --no-normals welds the seams they split (the assimp cube: 24
 * vertices on 8 corners), the uv names are Blender's s t, and a failed write says why. */
static void test_drop_weld_and_errors(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    if (read_corpus("formats/ply/assimp_cube_uv.ply", &m)) {
        CHECK_EQ(m.nv, 24);
        REQUIRE(m.uv);
        cg_write_options o;
        memset(&o, 0, sizeof o);
        size_t n;
        char *b = (char *)write_mem(&m, &o, &n);
        REQUIRE(b);
        CHECK(strstr(b, "property float s\nproperty float t\n") != NULL);
        free(b);
        o.no_uvs = o.no_normals = 1; /* it has face normals too */
        uint8_t *w = write_mem(&m, &o, &n);
        REQUIRE(w);
        cg_mesh back;
        cg_mesh_init(&back);
        CHECK_EQ(cg_read_ply(w, n, "w.ply", &back, &err), CG_OK);
        CHECK_EQ(back.nv, 8);
        CHECK_EQ(back.nf, 6);
        CHECK(back.uv == NULL);
        cg_mesh_free(&back);
        free(w);
        FILE *f = fopen("/dev/full", "w");
        if (f) {
            CHECK(cg_write_ply(&m, f, NULL, &err) == CG_ERR_IO);
            CHECK(strstr(err.msg, "write error: No space left on device") != NULL);
            fclose(f);
        }
    }
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_number_parsers);
    RUN(test_corpus_counts);
    RUN(test_binary_ascii_twins);
    RUN(test_round_trips);
    RUN(test_tristrips);
    RUN(test_skipping);
    RUN(test_float_colors_and_alpha);
    RUN(test_bad_inputs);
    RUN(test_truncations);
    RUN(test_probe);
    RUN(test_drop_weld_and_errors);
    return TEST_RESULT();
}
