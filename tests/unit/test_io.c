/* test_io.c - the driver table, probing, and safe file writing (lib/cg_io.c). */
#include "cg_io.h"
#include "test.h"

#include <sys/stat.h>
#include <unistd.h>
#include <dirent.h>

static void test_table(void) {
    int n = 0;
    for (const cg_format *f = cg_formats(); f->name; f++) n++;
    CHECK_EQ(n, 4);
    CHECK(cg_format_by_name("ply") && !strcmp(cg_format_by_name("ply-ascii")->name, "ply"));
    CHECK(cg_format_by_name("ply-be") != NULL);
    CHECK(cg_format_by_name("stl-ascii") != NULL);
    CHECK(cg_format_by_name("ply-bogus") == NULL);
    CHECK(cg_format_by_name("xyz") == NULL);
    CHECK(!strcmp(cg_format_by_name("COFF")->name, "off"));
    CHECK(!strcmp(cg_format_by_path("a/b/Model.STL")->name, "stl"));
    CHECK(!strcmp(cg_format_by_path("x.obj")->name, "obj"));
    CHECK(cg_format_by_path("dir.ply/noext") == NULL);
    CHECK(cg_format_by_path("x.") == NULL);
}

static void test_probe(void) {
    const char *ply = "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n";
    const char *off = "OFF\n0 0 0\n";
    const char *obj = "# comment\nv 0 0 0\n";
    CHECK(!strcmp(cg_format_probe((const uint8_t *)ply, strlen(ply))->name, "ply"));
    CHECK(!strcmp(cg_format_probe((const uint8_t *)off, strlen(off))->name, "off"));
    CHECK(!strcmp(cg_format_probe((const uint8_t *)obj, strlen(obj))->name, "obj"));
    /* a binary STL whose header starts with "solid" is still binary */
    uint8_t stl[84 + 50] = {0};
    memcpy(stl, "solid trap", 10);
    stl[80] = 1;
    CHECK(!strcmp(cg_format_probe(stl, sizeof stl)->name, "stl"));
}

static cg_mesh triangle(void) {
    cg_mesh m;
    cg_mesh_init(&m);
    if (cg_mesh_alloc(&m, 3, 0, 1, 3, 0, NULL) != CG_OK) abort();
    float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(m.pos, p, sizeof p);
    for (uint32_t i = 0; i < 3; i++) m.corners[i] = i;
    return m;
}

static int count_dir(const char *dir) {
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

static void test_write_atomic(void) {
    char dir[] = "/tmp/cgioXXXXXX";
    REQUIRE(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/t.ply", dir);
    cg_mesh m = triangle();
    cg_error err = {0};
    CHECK(cg_write_file(&m, path, NULL, NULL, &err) == CG_OK);
    CHECK_EQ(count_dir(dir), 1); /* no temporary left */
    cg_mesh r;
    CHECK(cg_read_file(path, NULL, &r, &err) == CG_OK);
    CHECK_EQ(r.nv, 3);
    CHECK_EQ(r.nf, 1);
    cg_mesh_free(&r);
    /* an invalid mesh fails in the writer or validation and leaves the old file */
    struct stat st0, st1;
    stat(path, &st0);
    snprintf(path, sizeof path, "%s/t.unknown", dir);
    CHECK(cg_write_file(&m, path, NULL, NULL, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "t.unknown") != NULL);
    snprintf(path, sizeof path, "%s/t.ply", dir);
    stat(path, &st1);
    CHECK_EQ(st0.st_size, st1.st_size);
    /* an unwritable directory */
    CHECK(cg_write_file(&m, "/nonexistent-cg-dir/x.ply", NULL, NULL, &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "/nonexistent-cg-dir/x.ply") != NULL);
    unlink(path);
    rmdir(dir);
    cg_mesh_free(&m);
}

static void test_read_errors(void) {
    cg_mesh m;
    cg_error err = {0};
    CHECK(cg_read_memory((const uint8_t *)"", 0, "empty.ply", NULL, &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "empty.ply") != NULL);
    CHECK_EQ(m.nv, 0);
    CHECK(cg_read_file("/nonexistent/x.ply", NULL, &m, &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "/nonexistent/x.ply") != NULL);
    CHECK(cg_read_file("/tmp", NULL, &m, &err) == CG_ERR_IO);
    CHECK(cg_read_memory((const uint8_t *)"v 0 0 0", 7, "x", "nope", &m, &err) == CG_ERR_UNSUPPORTED);
}

static void test_weld(void) {
    float p[] = {0, 0, 0, 1, 2, 3, -0.0f, 0, 0, 1, 2, 3, 1, 2, 4};
    uint32_t remap[5];
    CHECK_EQ(cg_weld_exact(p, 5, remap), 3);
    CHECK_EQ(remap[0], 0);
    CHECK_EQ(remap[1], 1);
    CHECK_EQ(remap[2], 0); /* -0 == +0 */
    CHECK_EQ(remap[3], 1);
    CHECK_EQ(remap[4], 4);
}

static void test_validate_copy(void) {
    cg_mesh m = triangle(), c;
    cg_error err = {0};
    cg_mesh_init(&c);
    CHECK(cg_mesh_validate(&m, &err) == CG_OK);
    CHECK(cg_mesh_copy(&c, &m, &err) == CG_OK);
    CHECK(!memcmp(c.pos, m.pos, 9 * sizeof(float)));
    m.corners[2] = 7;
    CHECK(cg_mesh_validate(&m, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "out of range") != NULL);
    cg_mesh_free(&m);
    cg_mesh_free(&c);
}

int main(void) {
    RUN(test_table);
    RUN(test_probe);
    RUN(test_write_atomic);
    RUN(test_read_errors);
    RUN(test_weld);
    RUN(test_validate_copy);
    return TEST_RESULT();
}
