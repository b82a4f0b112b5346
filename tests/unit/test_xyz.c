/* test_xyz.c - XYZ point clouds (lib/io/io_xyz.c): read with and without
 * normals, written back exactly, probed last, every truncation of a valid
 * file read or refused cleanly, errors naming the line; and the line
 * segment count cg-info's wireframe level takes from OBJ and PLY bytes. */
#include "test.h"
#include "cg_io.h"
#include "cg_obj_lines.h"
#include "cg_report.h"

static void test_read_write(void) {
    const char *t = "# a cloud\n0 0 0\n1.5, 2, -3\n\n  4\t5 6e-3\n";
    cg_mesh m;
    cg_error err = {0};
    REQUIRE(cg_read_memory((const uint8_t *)t, strlen(t), "a.xyz", NULL, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 3);
    CHECK_EQ(m.nf, 0);
    CHECK(m.nrm == NULL);
    CHECK(m.pos[3] == 1.5f && m.pos[5] == -3.0f && m.pos[8] == 6e-3f);
    cg_report r;
    cg_report_options ro = {0, 0, 0};
    REQUIRE(cg_report_compute(&m, &ro, &r, &err) == CG_OK);
    CHECK(!strcmp(cg_report_level(&r), "point cloud"));
    r.line_segments = 2;
    CHECK(!strcmp(cg_report_level(&r), "wireframe"));
    cg_report_free(&r);
    /* written and read back: the same bits */
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    REQUIRE(f != NULL);
    CHECK(cg_write_xyz(&m, f, NULL, &err) == CG_OK);
    fclose(f);
    cg_mesh b;
    REQUIRE(cg_read_memory((const uint8_t *)buf, len, "b", "xyz", &b, &err) == CG_OK);
    CHECK(b.nv == m.nv && !memcmp(b.pos, m.pos, 9 * sizeof(float)));
    free(buf);
    cg_mesh_free(&b);
    cg_mesh_free(&m);
    const char *n6 = "0 0 1 0 0 1\n1 0 0 1 0 0\n";
    REQUIRE(cg_read_memory((const uint8_t *)n6, strlen(n6), "n.xyz", NULL, &m, &err) == CG_OK);
    CHECK(m.nv == 2 && m.nrm && m.nrm[3] == 1.0f);
    cg_mesh_free(&m);
}

static void test_probe_and_errors(void) {
    /* every other format wins the probe; a file of numbers is a cloud */
    const char *off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    CHECK(!strcmp(cg_format_probe((const uint8_t *)off, strlen(off))->name, "off"));
    const char *pts = "1 2 3\n4 5 6\n";
    CHECK(!strcmp(cg_format_probe((const uint8_t *)pts, strlen(pts))->name, "xyz"));
    CHECK(cg_format_probe((const uint8_t *)"1 2\n", 4) == NULL);
    cg_mesh m;
    cg_error err = {0};
    const char *mixed = "1 2 3\n4 5 6 0 0 1\n";
    CHECK(cg_read_memory((const uint8_t *)mixed, strlen(mixed), "m.xyz", "xyz", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "m.xyz: line 2") != NULL);
    const char *bad = "1 2 3\n4 x 6\n";
    CHECK(cg_read_memory((const uint8_t *)bad, strlen(bad), "b.xyz", "xyz", &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "line 2") != NULL);
    const char *inf = "1 2 inf\n";
    CHECK(cg_read_memory((const uint8_t *)inf, strlen(inf), "i.xyz", "xyz", &m, &err) == CG_ERR_PARSE);
    /* every truncation reads (fewer points) or is refused, never more */
    const char *t = "0.25 1 2\n3 4 5\n-6 7.5 8\n";
    for (size_t n = 0; n <= strlen(t); n++) {
        cg_error e = {0};
        cg_result r = cg_read_memory((const uint8_t *)t, n, "t.xyz", "xyz", &m, &e);
        CHECK(r == CG_OK || r == CG_ERR_PARSE);
        if (r == CG_OK) CHECK(m.nv >= 1 && m.nv <= 3);
        cg_mesh_free(&m);
    }
}

static void test_line_count(void) {
    const char *obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3\nl 3 1 # closed\n";
    CHECK_EQ(cg_line_segments_count((const uint8_t *)obj, strlen(obj)), 3);
    const char *ply = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n0 0 0\n1 0 0\n0 1\n";
    CHECK_EQ(cg_line_segments_count((const uint8_t *)ply, strlen(ply)), 1);
    CHECK_EQ(cg_line_segments_count((const uint8_t *)"1 2 3\n", 6), 0);
}

int main(void) {
    RUN(test_read_write);
    RUN(test_probe_and_errors);
    RUN(test_line_count);
    return TEST_RESULT();
}
