/* test_io.c - the driver table, probing, and safe file writing (lib/io/cg_io.c). */
#include "cg_io.h"
#include "cg_out.h"
#include "test.h"

#include <math.h>
#include <sys/stat.h>
#include <unistd.h>
#include <dirent.h>

static void test_table(void) {
    int n = 0;
    for (const cg_format *f = cg_formats(); f->name; f++) n++;
    CHECK_EQ(n, 8); /* ply obj stl off glb gltf drc xyz */
    CHECK(cg_format_by_name("ply") && !strcmp(cg_format_by_name("ply-ascii")->name, "ply"));
    CHECK(cg_format_by_name("ply-be") != NULL);
    CHECK(cg_format_by_name("stl-ascii") != NULL);
    CHECK(cg_format_by_name("ply-bogus") == NULL);
    CHECK(cg_format_by_name("xyz") != NULL && cg_format_by_name("xyz-bogus") == NULL);
    CHECK(cg_format_by_name("pts") == NULL);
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

/* cg_out: the temporary file lives beside the target until commit; abort
 * and failures leave nothing; close + commit renames several together. */
static void test_out(void) {
    char dir[] = "/tmp/cgoutXXXXXX";
    REQUIRE(mkdtemp(dir));
    char path[256], other[256];
    snprintf(path, sizeof path, "%s/a.txt", dir);
    snprintf(other, sizeof other, "%s/b.txt", dir);
    cg_error err = {0};
    cg_out o;
    REQUIRE(cg_out_open(&o, path, &err) == CG_OK);
    CHECK(o.tmp[0] && !strncmp(o.tmp, dir, strlen(dir)) && strstr(o.tmp, "/.a.txt."));
    fputs("hello\n", o.f);
    CHECK_EQ(count_dir(dir), 1);          /* the temporary only */
    CHECK(access(path, F_OK) != 0);        /* not visible yet */
    CHECK(cg_out_commit(&o, &err) == CG_OK);
    CHECK_EQ(count_dir(dir), 1);
    CHECK(access(path, F_OK) == 0);
    /* abort keeps the old file and removes the temporary */
    REQUIRE(cg_out_open(&o, path, &err) == CG_OK);
    fputs("half", o.f);
    cg_out_abort(&o);
    CHECK_EQ(count_dir(dir), 1);
    FILE *f = fopen(path, "r");
    char line[16] = "";
    CHECK(f && fgets(line, sizeof line, f) && !strcmp(line, "hello\n"));
    if (f) fclose(f);
    cg_out_abort(&o); /* twice is harmless */
    /* two outputs closed, then committed together */
    cg_out a, b;
    REQUIRE(cg_out_open(&a, other, &err) == CG_OK && cg_out_open(&b, path, &err) == CG_OK);
    fputs("a", a.f), fputs("b", b.f);
    CHECK(cg_out_close(&a, &err) == CG_OK && cg_out_close(&b, &err) == CG_OK);
    CHECK(access(other, F_OK) != 0);
    CHECK(cg_out_commit(&a, &err) == CG_OK && cg_out_commit(&b, &err) == CG_OK);
    CHECK(access(other, F_OK) == 0);
    CHECK_EQ(count_dir(dir), 2);
    /* the same file by another name */
    char link[256];
    snprintf(link, sizeof link, "%s/link.txt", dir);
    CHECK(symlink(path, link) == 0);
    CHECK(cg_same_file(link, path));
    CHECK(!cg_same_file(other, path));
    CHECK(!cg_same_file("-", path));
    CHECK(!cg_same_file("/nonexistent-cg", path));
    /* errors name the file; a missing folder creates nothing */
    CHECK(cg_out_open(&o, "/nonexistent-cg-dir/x.ply", &err) == CG_ERR_IO);
    CHECK(strstr(err.msg, "/nonexistent-cg-dir/x.ply") && strstr(err.msg, "No such file"));
    CHECK(cg_out_open(&o, "", &err) == CG_ERR_INVALID);
    unlink(link), unlink(path), unlink(other);
    rmdir(dir);
    /* result names */
    CHECK(!strcmp(cg_result_name(CG_OK), "ok"));
    CHECK(!strcmp(cg_result_name(CG_ERR_NOMEM), "out of memory"));
    CHECK(!strcmp(cg_result_name((cg_result)99), "unknown error"));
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

/* Reads one buffer strictly (must fail) and with allow_nonfinite (must give
 * 4 vertices, the NaN/Inf ones kept as read, 2 faces). */
static void check_nonfinite(const char *fmt, const uint8_t *buf, size_t n, int bad_vertex) {
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    cg_read_options strict = {0}, lax = {.allow_nonfinite = 1};
    CHECK(cg_read_memory(buf, n, fmt, fmt, &m, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "non-finite") != NULL);
    CHECK_EQ(m.nv, 0);
    CHECK(cg_read_memory_opts(buf, n, fmt, fmt, &strict, &m, &err) == CG_ERR_PARSE);
    CHECK(cg_read_memory_opts(buf, n, fmt, fmt, NULL, &m, &err) == CG_ERR_PARSE);
    REQUIRE(cg_read_memory_opts(buf, n, fmt, fmt, &lax, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, 4);
    CHECK_EQ(m.nf, 2);
    int nonfinite = 0;
    for (uint32_t v = 0; v < m.nv; v++)
        for (int k = 0; k < 3; k++) nonfinite += !isfinite(m.pos[3 * v + k]);
    CHECK(nonfinite > 0);
    if (bad_vertex >= 0) CHECK(isnan(m.pos[3 * bad_vertex + 1]) && isinf(m.pos[3 * bad_vertex + 2]));
    cg_mesh_free(&m);
}

static void test_nonfinite(void) {
    static const char obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 nan inf\nf 1 2 3\nf 2 4 3\n";
    check_nonfinite("obj", (const uint8_t *)obj, sizeof obj - 1, 3);
    static const char off[] = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 nan inf\n3 0 1 2\n3 1 3 2\n";
    check_nonfinite("off", (const uint8_t *)off, sizeof off - 1, 3);
    static const char ply[] = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n1 nan inf\n3 0 1 2\n3 1 3 2\n";
    check_nonfinite("ply", (const uint8_t *)ply, sizeof ply - 1, 3);
    static const char stl[] = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                              "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 nan inf\n"
                              "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    check_nonfinite("stl", (const uint8_t *)stl, sizeof stl - 1, -1);
    /* binary PLY and STL take the other code paths: write strict-readable
     * meshes, poke a NaN in, read back */
    cg_mesh t = triangle();
    const char *fmts[] = {"ply", "stl"};
    for (int i = 0; i < 2; i++) {
        char *buf = NULL;
        size_t n = 0;
        FILE *f = open_memstream(&buf, &n);
        REQUIRE(f);
        cg_error err = {0};
        CHECK(cg_write_stream(&t, f, fmts[i], NULL, &err) == CG_OK);
        fclose(f);
        /* the last 4-byte float of the first vertex's x in both layouts */
        float nanv = NAN;
        size_t at = i == 0 ? (size_t)(strstr(buf, "end_header\n") - buf) + 11 : 84 + 12;
        memcpy(buf + at, &nanv, 4);
        cg_mesh m;
        cg_mesh_init(&m);
        cg_read_options lax = {.allow_nonfinite = 1};
        CHECK(cg_read_memory((const uint8_t *)buf, n, fmts[i], fmts[i], &m, &err) == CG_ERR_PARSE);
        CHECK(cg_read_memory_opts((const uint8_t *)buf, n, fmts[i], fmts[i], &lax, &m, &err) == CG_OK);
        CHECK_EQ(m.nf, 1);
        cg_mesh_free(&m);
        free(buf);
    }
    cg_mesh_free(&t);
    /* normals stay strict even in lax mode */
    static const char objn[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 nan 1\nf 1//1 2//1 3//1\n";
    cg_mesh m;
    cg_error err = {0};
    cg_read_options lax = {.allow_nonfinite = 1};
    cg_mesh_init(&m);
    CHECK(cg_read_memory_opts((const uint8_t *)objn, sizeof objn - 1, "obj", "obj", &lax, &m, &err) == CG_ERR_PARSE);
}

int main(void) {
    RUN(test_table);
    RUN(test_probe);
    RUN(test_write_atomic);
    RUN(test_out);
    RUN(test_read_errors);
    RUN(test_weld);
    RUN(test_validate_copy);
    RUN(test_nonfinite);
    return TEST_RESULT();
}
