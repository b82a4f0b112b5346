/* test_strip.c - strips and fans: decode(encode(m)) == m as a set of
 * oriented triangles on every corpus mesh, both goals, restarts and
 * degenerate joins; the vertex cache optimiser is a permutation; the PLY
 * tristrips writer reads back through cg_read_file. */
#include "cg_io.h"
#include "cg_strip.h"
#include "test.h"

#include <dirent.h>
#include <stdint.h>

typedef struct tk { uint32_t v[3]; } tk;
static int tk_cmp(const void *a, const void *b) { return memcmp(a, b, sizeof(tk)); }

/* Rotate each triangle to start at its smallest index, sort. */
static tk *canon(const uint32_t *t, size_t n) {
    tk *k = malloc((n + 1) * sizeof *k);
    for (size_t i = 0; i < n; i++) {
        const uint32_t *c = t + 3 * i;
        int r = c[1] < c[0] && c[1] <= c[2] ? 1 : c[2] < c[0] && c[2] < c[1] ? 2 : 0;
        for (int j = 0; j < 3; j++) k[i].v[j] = c[(r + j) % 3];
    }
    qsort(k, n, sizeof *k, tk_cmp);
    return k;
}

static uint32_t *tris_of(const cg_mesh *m, size_t *n) {
    size_t k = 0, cnt = 0;
    for (uint32_t f = 0; f < m->nf; f++) cnt += cg_mesh_face_size(m, f) >= 3 ? cg_mesh_face_size(m, f) - 2 : 0;
    uint32_t *t = malloc((3 * cnt + 1) * sizeof *t);
    for (uint32_t f = 0; f < m->nf; f++) {
        const uint32_t *c = cg_mesh_face(m, f);
        for (uint32_t j = 1; j + 1 < cg_mesh_face_size(m, f); j++) {
            if (c[0] == c[j] || c[j] == c[j + 1] || c[0] == c[j + 1]) continue; /* not representable */
            t[k++] = c[0]; t[k++] = c[j]; t[k++] = c[j + 1];
        }
    }
    *n = k / 3;
    return t;
}

static int same(const uint32_t *a, size_t na, const uint32_t *b, size_t nb) {
    if (na != nb) return 0;
    tk *x = canon(a, na), *y = canon(b, nb);
    int ok = memcmp(x, y, na * sizeof *x) == 0;
    free(x); free(y);
    return ok;
}

static void roundtrip_mesh(const char *path) {
    cg_mesh m;
    cg_error err = {0};
    if (cg_read_file(path, NULL, &m, &err) != CG_OK) { /* only the inputs known not to read may fail */
        int known = strstr(path, "inf_nan") != NULL;
        if (!known) fprintf(stderr, "   %s does not read: %s\n", path, err.msg);
        CHECK(known);
        return;
    }
    size_t n;
    uint32_t *t = tris_of(&m, &n);
    uint32_t *s = malloc(cg_stripify_bound(n) * sizeof *s), *d = malloc((3 * n + 3) * sizeof *d);
    for (int goal = 0; goal < 2; goal++)
        for (int nr = 0; nr < 2; nr++) {
            cg_strip_options so = {.goal = goal, .no_restart = nr};
            size_t ns, k = cg_stripify(t, n, m.nv, &so, s, &ns, &err);
            CHECK(k <= cg_stripify_bound(n));
            size_t nd = cg_unstripify(s, k, d);
            int ok = same(t, n, d, nd);
            if (!ok) fprintf(stderr, "strip round trip failed: %s goal %d no_restart %d\n", path, goal, nr);
            CHECK(ok);
        }
    size_t nf, k = cg_fanify(t, n, m.nv, s, &nf, &err);
    size_t nd = cg_unfanify(s, k, d);
    int ok = same(t, n, d, nd);
    if (!ok) fprintf(stderr, "fan round trip failed: %s\n", path);
    CHECK(ok);
    CHECK(cg_optimize_vertex_cache(t, n, m.nv, 16, d, &err) == CG_OK);
    CHECK(same(t, n, d, n));
    free(t); free(s); free(d);
    cg_mesh_free(&m);
}

static int walk(const char *dir) {
    DIR *dp = opendir(dir);
    if (!dp) return 0;
    struct dirent *e;
    int count = 0;
    while ((e = readdir(dp))) {
        if (e->d_name[0] == '.') continue;
        char p[2048];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        DIR *sub = opendir(p);
        if (sub) { closedir(sub); count += walk(p); continue; }
        const char *x = strrchr(e->d_name, '.');
        if (!x || !(strcasecmp(x, ".ply") == 0 || strcasecmp(x, ".obj") == 0 || strcasecmp(x, ".off") == 0 ||
                    strcasecmp(x, ".stl") == 0))
            continue;
        roundtrip_mesh(p);
        count++;
    }
    closedir(dp);
    return count;
}

static void test_corpus_roundtrip(void) {
    const char *root = getenv("CG_DATA");
    if (!root) root = "../shared/data";
    DIR *dp = opendir(root);
    if (!dp) SKIP_DATA(root);
    closedir(dp);
    int n = walk(root);
    CHECK(n > 100); /* the corpus holds well over a hundred meshes */
    fprintf(stderr, "round trip on %d corpus files\n", n);
}

static void test_small(void) {
    /* a quad strip of 4 triangles: 0-1-2-3-4-5 zig-zag, counter-clockwise */
    const uint32_t t[] = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
    uint32_t s[64], d[64];
    size_t ns, k = cg_stripify(t, 4, 6, NULL, s, &ns, NULL);
    CHECK_EQ(ns, 1);
    CHECK_EQ(k, 6);
    CHECK(same(t, 4, d, cg_unstripify(s, k, d)));
    const uint32_t odd[] = {0, 1, 2, 5, 6, 7};
    cg_strip_options so = {.no_restart = 1};
    k = cg_stripify(odd, 2, 8, &so, s, &ns, NULL);
    CHECK(same(odd, 2, d, cg_unstripify(s, k, d)));
    double acmr, atvr;
    cg_vcache_analyze(t, 4, 6, 16, &acmr, &atvr);
    CHECK_NEAR(acmr, 1.5, 1e-12);
    CHECK_NEAR(atvr, 1.0, 1e-12);
}

static void test_ply_tristrips(void) {
    NEED_DATA(path, "scans/horse.ply");
    cg_mesh m, back;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    size_t n;
    uint32_t *t = tris_of(&m, &n), *s = malloc(cg_stripify_bound(n) * sizeof *s);
    size_t ns, k = cg_stripify(t, n, m.nv, NULL, s, &ns, &err);
    /* issue bar: 1.25 indices per triangle or less with restarts (measured 1.248) */
    CHECK((double)k / n <= 1.25);
    /* FIFO 16 ACMR of the cache order (measured 0.664; meshopt_optimizeVertexCache 0.681) */
    {
        uint32_t *o = malloc(3 * n * sizeof *o);
        REQUIRE(o);
        double acmr, atvr;
        CHECK(cg_optimize_vertex_cache(t, n, m.nv, 16, o, &err) == CG_OK);
        cg_vcache_analyze(o, n, m.nv, 16, &acmr, &atvr);
        CHECK(acmr < 0.675);
        /* the permutation form places the same triangles in the same order */
        uint32_t *perm = malloc(n * sizeof *perm);
        unsigned char *used = calloc(n, 1);
        REQUIRE(perm && used);
        CHECK(cg_optimize_vertex_cache_perm(t, n, m.nv, 16, perm, &err) == CG_OK);
        int same_order = 1, once = 1;
        for (size_t i = 0; i < n; i++) {
            if (perm[i] >= n || used[perm[i]]) { once = 0; break; }
            used[perm[i]] = 1;
            same_order &= !memcmp(o + 3 * i, t + 3 * (size_t)perm[i], 3 * sizeof *o);
        }
        CHECK(once);
        CHECK(same_order);
        free(perm);
        free(used);
        free(o);
    }
    for (int ascii = 0; ascii < 2; ascii++) {
        char tmp[] = "/tmp/cg_strip_XXXXXX";
        int fd = mkstemp(tmp);
        REQUIRE(fd >= 0);
        FILE *f = fdopen(fd, "wb");
        cg_write_options wo = {.ascii = ascii};
        CHECK(cg_write_ply_tristrips(&m, s, k, f, &wo, &err) == CG_OK);
        fclose(f);
        REQUIRE(cg_read_file(tmp, NULL, &back, &err) == CG_OK);
        CHECK_EQ(back.nv, m.nv);
        CHECK(back.nv == m.nv && !memcmp(back.pos, m.pos, 12 * (size_t)m.nv));
        CHECK(same(t, n, back.corners, back.nf));
        cg_mesh_free(&back);
        remove(tmp);
    }
    free(t); free(s);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_small);
    RUN(test_ply_tristrips);
    RUN(test_corpus_roundtrip);
    return TEST_RESULT();
}
