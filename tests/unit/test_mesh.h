/* test_mesh.h - helpers shared by the format tests (test_ply/stl/obj/off.c):
 * loading files, reading and writing through a driver, bit-exact mesh
 * comparison and expected parse errors.  The driver is passed as a
 * function pointer (cg_read_ply, cg_write_obj, ...). */
#ifndef CG_TEST_MESH_H
#define CG_TEST_MESH_H
#include "cg_io.h"
#include "test.h"

#include <stdint.h>

typedef cg_result (*t_reader)(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
typedef cg_result (*t_writer)(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
typedef int (*t_equal)(const cg_mesh *a, const cg_mesh *b);

/* CHECK(c), and return 0 from the calling function when it fails. */
#define REQUIRE_OR_ZERO(c) do { CHECK(c); if (!(c)) return 0; } while (0)

/* The whole file in a malloc'd buffer (one spare byte), or NULL with *n = 0. */
static inline uint8_t *t_slurp(const char *path, size_t *n) {
    *n = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    long len = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
    uint8_t *b = len >= 0 && fseek(f, 0, SEEK_SET) == 0 ? malloc((size_t)len + 1) : NULL;
    if (b && fread(b, 1, (size_t)len, f) != (size_t)len) { free(b); b = NULL; }
    fclose(f);
    if (b) *n = (size_t)len;
    return b;
}

/* Read corpus file rel into m with rd: 1 on success; 0 when the corpus lacks
 * it (skipped, noted) or on failure (a failed CHECK, the message printed). */
static inline int t_read_corpus(t_reader rd, const char *rel, cg_mesh *m) {
    const char *path = t_data(rel);
    if (!path) { fprintf(stderr, "   (skipped: %s not found)\n", rel); return 0; }
    size_t n = 0;
    uint8_t *b = t_slurp(path, &n);
    REQUIRE_OR_ZERO(b);
    cg_error err = {0};
    cg_result rc = rd(b, n, rel, m, &err);
    if (rc != CG_OK) fprintf(stderr, "   %s\n", err.msg);
    free(b);
    CHECK_EQ(rc, CG_OK);
    return rc == CG_OK;
}

/* m written by wr (options o, may be NULL) into a malloc'd buffer of *n bytes;
 * a failed write is a failed CHECK and gives NULL. */
static inline uint8_t *t_write_mem(t_writer wr, const cg_mesh *m, const cg_write_options *o, size_t *n) {
    char *buf = NULL;
    *n = 0;
    FILE *f = open_memstream(&buf, n);
    CHECK(f != NULL);
    if (!f) return NULL;
    cg_error err = {0};
    cg_result rc = wr(m, f, o, &err);
    fclose(f);
    if (rc != CG_OK) fprintf(stderr, "   write: %s\n", err.msg);
    CHECK_EQ(rc, CG_OK);
    if (rc != CG_OK) { free(buf); *n = 0; return NULL; }
    return (uint8_t *)buf;
}

/* Two name tables hold the same strings in the same order. */
static inline int t_same_names(char **a, uint32_t na, char **b, uint32_t nb) {
    if (na != nb) return 0;
    for (uint32_t i = 0; i < na; i++)
        if (strcmp(a[i], b[i])) return 0;
    return 1;
}
/* Arrays of n elements equal; with empty_ok, any two of zero length do. */
static inline int t_same_(const void *a, const void *b, size_t n, size_t size, int empty_ok) {
    if (empty_ok && n == 0) return 1;
    if (!a || !b) return a == b;
    return memcmp(a, b, n * size) == 0;
}
/* n floats bit-equal (memcmp: -0 != +0, NaN payloads count); NULL equals only NULL. */
static inline int t_same_floats(const float *a, const float *b, size_t n) { return t_same_(a, b, n, sizeof *a, 0); }
/* The comparison behind t_mesh_equal and t_mesh_equal_empty_ok. */
static inline int t_mesh_equal_(const cg_mesh *a, const cg_mesh *b, int empty_ok) {
    size_t nv = a->nv, nf = a->nf, F = sizeof(float), U = sizeof(uint32_t);
    if (a->nv != b->nv || a->nf != b->nf || a->ncorners != b->ncorners) return 0;
    if (!t_same_(a->pos, b->pos, 3 * nv, F, empty_ok) || !t_same_(a->nrm, b->nrm, 3 * nv, F, empty_ok) ||
        !t_same_(a->uv, b->uv, 2 * nv, F, empty_ok) || !t_same_(a->col, b->col, 4 * nv, F, empty_ok))
        return 0;
    if (!t_same_(a->corners, b->corners, a->ncorners, U, empty_ok)) return 0;
    if (!t_same_(a->offsets, b->offsets, empty_ok && nf == 0 ? 0 : nf + 1, U, empty_ok)) return 0;
    if (!t_same_(a->group, b->group, nf, U, empty_ok) || !t_same_(a->material, b->material, nf, U, empty_ok))
        return 0;
    if (!t_same_names(a->group_names, a->ngroup_names, b->group_names, b->ngroup_names)) return 0;
    if (!t_same_names(a->material_names, a->nmaterial_names, b->material_names, b->nmaterial_names)) return 0;
    if ((a->mtllib == NULL) != (b->mtllib == NULL) || (a->mtllib && strcmp(a->mtllib, b->mtllib))) return 0;
    return 1;
}
/* Bit-for-bit equality of everything a cg_mesh holds: counts, positions,
 * normals, uvs, colours, corners, offsets, groups, materials, both name
 * tables and mtllib (an absent array equals only an absent one). */
static inline int t_mesh_equal(const cg_mesh *a, const cg_mesh *b) { return t_mesh_equal_(a, b, 0); }
/* t_mesh_equal, but a zero-length array equals an absent one (a reader may
 * allocate the arrays of an empty mesh, which its writer wrote from NULL). */
static inline int t_mesh_equal_empty_ok(const cg_mesh *a, const cg_mesh *b) { return t_mesh_equal_(a, b, 1); }
/* Number of faces of m with k corners. */
static inline uint32_t t_faces_of_size(const cg_mesh *m, uint32_t k) {
    uint32_t n = 0;
    for (uint32_t f = 0; f < m->nf; f++) n += cg_mesh_face_size(m, f) == k;
    return n;
}

/* Write m with wr (options o), read it back with rd: the read succeeds, gives
 * m again by eqf, and writing that again gives the same bytes. */
static inline void t_round_trip_eq(t_reader rd, t_writer wr, t_equal eqf, const cg_mesh *m,
                                   const cg_write_options *o, const char *what) {
    size_t len1, len2;
    uint8_t *t1 = t_write_mem(wr, m, o, &len1);
    REQUIRE(t1);
    cg_mesh r;
    cg_mesh_init(&r);
    cg_error err = {0};
    cg_result rc = rd(t1, len1, what, &r, &err);
    if (rc != CG_OK) fprintf(stderr, "   %s: %s\n", what, err.msg);
    CHECK_EQ(rc, CG_OK);
    int eq = eqf(m, &r);
    if (!eq) fprintf(stderr, "   round trip of %s changed the mesh (nv %u -> %u)\n", what, m->nv, r.nv);
    CHECK(eq);
    uint8_t *t2 = t_write_mem(wr, &r, o, &len2);
    CHECK(t2 && len1 == len2 && !memcmp(t1, t2, len1)); /* writing is deterministic */
    free(t1);
    free(t2);
    cg_mesh_free(&r);
}

/* t_round_trip_eq with the bit-exact t_mesh_equal. */
static inline void t_round_trip(t_reader rd, t_writer wr, const cg_mesh *m, const cg_write_options *o,
                                const char *what) {
    t_round_trip_eq(rd, wr, t_mesh_equal, m, o, what);
}

/* Reading n bytes of data as src fails with CG_ERR_PARSE, a message that starts
 * "src: " and contains where, and leaves the output mesh empty. */
static inline void t_expect_parse_error(t_reader rd, const char *src, const void *data, size_t n, const char *where) {
    cg_mesh m;
    cg_mesh_init(&m);
    cg_error err = {0};
    cg_result rc = rd((const uint8_t *)data, n, src, &m, &err);
    size_t k = strlen(src);
    CHECK_EQ(rc, CG_ERR_PARSE);
    CHECK(strncmp(err.msg, src, k) == 0 && err.msg[k] == ':' && err.msg[k + 1] == ' ');
    CHECK(strstr(err.msg, where) != NULL);
    if (rc != CG_ERR_PARSE || !strstr(err.msg, where)) fprintf(stderr, "   got: \"%s\" (wanted \"%s\")\n", err.msg, where);
    CHECK(m.nv == 0 && m.pos == NULL);
    cg_mesh_free(&m);
}

/* Every prefix (0..n bytes, in exact-size buffers so ASan sees overreads) of
 * text s read as src either parses to a valid mesh or fails with CG_ERR_PARSE
 * and a "src: line " message; some prefixes do each.  (t_truncations: the
 * same for written files, binary or not.) */
static inline void t_every_prefix(t_reader rd, const char *src, const char *s) {
    size_t n = strlen(s);
    char want[256];
    snprintf(want, sizeof want, "%s: line ", src);
    int passed = 0, failed = 0, unclear = 0;
    for (size_t k = 0; k <= n; k++) {
        uint8_t *b = malloc(k ? k : 1);
        memcpy(b, s, k);
        cg_mesh m;
        cg_mesh_init(&m);
        cg_error err = {0};
        cg_result r = rd(b, k, src, &m, &err);
        if (r == CG_OK) passed++, unclear += cg_mesh_validate(&m, &err) != CG_OK;
        else failed++, unclear += r != CG_ERR_PARSE || !strstr(err.msg, want);
        cg_mesh_free(&m);
        free(b);
    }
    CHECK(passed > 0 && failed > 0);
    CHECK_EQ(unclear, 0);
}

/* Every proper prefix of the n bytes full (exact-size buffers so ASan sees
 * overreads), read as src, fails with CG_ERR_PARSE and a message starting
 * "src: " that names a line or byte; or parses, when may_parse (text formats:
 * a cut at a line end can be a whole file).  One CHECK for all. */
static inline void t_truncations(t_reader rd, const char *src, const uint8_t *full, size_t n, int may_parse) {
    size_t k = strlen(src);
    int clean = 1;
    for (size_t len = 0; len < n; len++) {
        uint8_t *b = malloc(len ? len : 1);
        memcpy(b, full, len);
        cg_mesh r;
        cg_mesh_init(&r);
        cg_error err = {0};
        cg_result rc = rd(b, len, src, &r, &err);
        if (rc != CG_OK && (rc != CG_ERR_PARSE || strncmp(err.msg, src, k) != 0 || strncmp(err.msg + k, ": ", 2) != 0 ||
                            (!strstr(err.msg, "line ") && !strstr(err.msg, "byte "))))
            clean = 0, fprintf(stderr, "   %s cut to %zu bytes: %s\n", src, len, err.msg);
        if (rc == CG_OK && !may_parse) clean = 0, fprintf(stderr, "   %s cut to %zu bytes parses\n", src, len);
        cg_mesh_free(&r);
        free(b);
    }
    CHECK(clean);
}

/* iters copies of the n bytes full, each with 1 + it % hits bytes set from a
 * deterministic LCG started at seed, read as src: whatever parses validates
 * (a CHECK each); nothing crashes. */
static inline void t_corruptions(t_reader rd, const char *src, const uint8_t *full, size_t n, uint32_t seed, int iters,
                                 int hits) {
    if (n == 0) return;
    for (int it = 0; it < iters; it++) {
        uint8_t *b = malloc(n);
        memcpy(b, full, n);
        for (int k = 0; k < 1 + it % hits; k++) {
            seed = seed * 1664525u + 1013904223u;
            size_t at = (seed >> 8) % n;
            seed = seed * 1664525u + 1013904223u;
            b[at] = (uint8_t)(seed >> 24);
        }
        cg_mesh r;
        cg_mesh_init(&r);
        cg_error err = {0};
        if (rd(b, n, src, &r, &err) == CG_OK) CHECK_EQ(cg_mesh_validate(&r, &err), CG_OK);
        cg_mesh_free(&r);
        free(b);
    }
}
#endif
