/* test_triangulate.c - cg_triangulate: n-2 triangles over the polygon's own
 * corners, each wound like the polygon, covering it exactly (every boundary
 * edge once, every diagonal twice in opposite directions, the areas adding
 * up to the polygon's), on convex, star, comb, spiral, collinear,
 * duplicate, keyhole, tilted, non-planar and broken polygons. */
#include "test.h"

#include "cg_triangulate.h"

#include <stdint.h>
#include <time.h>

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A polygon under test: positions (3 floats each) and the loop 0..n-1. */
typedef struct poly {
    float *pos;
    uint32_t *loop;
    size_t n;
} poly;

static void poly_make(poly *P, size_t n) {
    P->n = n;
    P->pos = calloc(3 * n, sizeof *P->pos);
    P->loop = malloc(n * sizeof *P->loop);
    for (size_t i = 0; i < n; i++) P->loop[i] = (uint32_t)i;
}
static void poly_free(poly *P) { free(P->pos), free(P->loop); }
static void set2(poly *P, size_t i, double x, double y) {
    P->pos[3 * i] = (float)x, P->pos[3 * i + 1] = (float)y, P->pos[3 * i + 2] = 0;
}

static void newell(const poly *P, double nn[3]) {
    nn[0] = nn[1] = nn[2] = 0;
    const float *o = P->pos + 3 * (size_t)P->loop[0];
    for (size_t i = 0; i < P->n; i++) {
        const float *p = P->pos + 3 * (size_t)P->loop[i], *q = P->pos + 3 * (size_t)P->loop[(i + 1) % P->n];
        double a[3] = {(double)p[0] - o[0], (double)p[1] - o[1], (double)p[2] - o[2]};
        double b[3] = {(double)q[0] - o[0], (double)q[1] - o[1], (double)q[2] - o[2]};
        nn[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nn[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nn[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* Twice the signed area of triangle t projected along the unit normal u. */
static double tri_area2(const float *pos, const uint32_t *t, const double u[3]) {
    const float *a = pos + 3 * (size_t)t[0], *b = pos + 3 * (size_t)t[1], *c = pos + 3 * (size_t)t[2];
    double e[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
    double f[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
    double x[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    return x[0] * u[0] + x[1] * u[1] + x[2] * u[2];
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

typedef struct result {
    size_t nt;
    unsigned flags;
    int indices_ok;      /* every index a loop corner, no repeated corner in a triangle */
    size_t negative;     /* triangles wound against the polygon */
    size_t zero;         /* triangles of zero (projected) area */
    int edges_ok;        /* boundary edges once, diagonals twice opposite */
    double area, poly_area; /* sum of triangle areas, polygon area (both along the normal) */
    double ms;
} result;

/* Triangulate P and measure the result.  Edge check by position in the
 * loop (the loop has distinct indices). */
static result run(const poly *P) {
    result R;
    memset(&R, 0, sizeof R);
    size_t n = P->n;
    uint32_t *tris = malloc(3 * (n > 2 ? n - 2 : 1) * sizeof *tris);
    cg_error err = {0};
    double t0 = now_s();
    R.nt = cg_triangulate_polygon(P->pos, P->loop, n, tris, NULL, &R.flags, &err);
    R.ms = 1e3 * (now_s() - t0);
    if (R.nt == (size_t)-1) {
        free(tris);
        return R;
    }
    double nn[3];
    newell(P, nn);
    double l = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    double u[3] = {l > 0 ? nn[0] / l : 0, l > 0 ? nn[1] / l : 0, l > 0 ? nn[2] / l : 1};
    R.poly_area = 0.5 * l;
    /* position of each vertex in the loop */
    uint32_t maxv = 0;
    for (size_t i = 0; i < n; i++)
        if (P->loop[i] > maxv) maxv = P->loop[i];
    uint32_t *at = malloc(((size_t)maxv + 1) * sizeof *at);
    for (size_t i = 0; i <= maxv; i++) at[i] = UINT32_MAX;
    for (size_t i = 0; i < n; i++) at[P->loop[i]] = (uint32_t)i;
    R.indices_ok = 1;
    uint64_t *e = malloc(3 * (R.nt ? R.nt : 1) * sizeof *e);
    for (size_t t = 0; t < R.nt; t++) {
        const uint32_t *T = tris + 3 * t;
        for (int k = 0; k < 3; k++)
            if (T[k] > maxv || at[T[k]] == UINT32_MAX) R.indices_ok = 0;
        if (T[0] == T[1] || T[1] == T[2] || T[0] == T[2]) R.indices_ok = 0;
        if (!R.indices_ok) break;
        double a = tri_area2(P->pos, T, u);
        if (a < 0) R.negative++;
        if (a == 0) R.zero++;
        R.area += 0.5 * a;
        for (int k = 0; k < 3; k++) e[3 * t + k] = (uint64_t)at[T[k]] << 32 | at[T[(k + 1) % 3]];
    }
    if (R.indices_ok) {
        /* boundary edge i -> i+1 exactly once; any other directed edge
         * (a diagonal) once, with its reverse once */
        qsort(e, 3 * R.nt, sizeof *e, cmp_u64);
        R.edges_ok = 1;
        size_t boundary = 0;
        for (size_t i = 0; i < 3 * R.nt && R.edges_ok; i++) {
            if (i && e[i] == e[i - 1]) R.edges_ok = 0; /* a directed edge twice */
            uint32_t a = (uint32_t)(e[i] >> 32), b = (uint32_t)e[i];
            if (b == (a + 1) % n) {
                boundary++;
                continue;
            }
            uint64_t rev = (uint64_t)b << 32 | a;
            if (!bsearch(&rev, e, 3 * R.nt, sizeof *e, cmp_u64)) R.edges_ok = 0;
        }
        if (boundary != n) R.edges_ok = 0;
    }
    free(e);
    free(at);
    free(tris);
    return R;
}

/* The full check of a polygon that has a proper triangulation. */
static void expect_proper(const char *name, const poly *P) {
    result R = run(P);
    fprintf(stderr, "   %-28s n=%-6zu %8.2f ms  flags %u\n", name, P->n, R.ms, R.flags);
    CHECK_EQ(R.nt, P->n - 2);
    CHECK(R.indices_ok);
    CHECK_EQ(R.flags, 0);
    CHECK_EQ(R.negative, 0);
    CHECK_EQ(R.zero, 0);
    CHECK(R.edges_ok);
    CHECK_NEAR(R.area, R.poly_area, 1e-9 * (R.poly_area > 1 ? R.poly_area : 1) * (1 + P->n / 1000.0));
    if (R.negative || !R.edges_ok || R.flags) fprintf(stderr, "   ^ %s failed\n", name);
}

/* A polygon that has none (or only a degenerate one): still n-2 triangles
 * over its corners, no crash. */
static result expect_survives(const char *name, const poly *P) {
    result R = run(P);
    fprintf(stderr, "   %-28s n=%-6zu %8.2f ms  flags %u\n", name, P->n, R.ms, R.flags);
    CHECK_EQ(R.nt, P->n - 2);
    CHECK(R.indices_ok);
    return R;
}

static void regular(poly *P, size_t n, double r) {
    poly_make(P, n);
    for (size_t i = 0; i < n; i++) set2(P, i, r * cos(2 * M_PI * i / n), r * sin(2 * M_PI * i / n));
}

static void reverse(poly *P) {
    for (size_t i = 0, j = P->n - 1; i < j; i++, j--) {
        uint32_t t = P->loop[i];
        P->loop[i] = P->loop[j];
        P->loop[j] = t;
    }
}

static void test_convex(void) {
    static const size_t sizes[] = {5, 6, 17, 100, 1000, 16000};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++) {
        poly P;
        char name[64];
        regular(&P, sizes[k], 1.0);
        snprintf(name, sizeof name, "regular %zu-gon", sizes[k]);
        expect_proper(name, &P);
        reverse(&P);
        snprintf(name, sizeof name, "regular %zu-gon, clockwise", sizes[k]);
        expect_proper(name, &P);
        poly_free(&P);
    }
    /* far from the origin, big radius: the orientation test stays exact */
    poly P;
    poly_make(&P, 4000);
    for (size_t i = 0; i < P.n; i++)
        set2(&P, i, 1e4 + 50 * cos(2 * M_PI * i / P.n), -3e4 + 50 * sin(2 * M_PI * i / P.n));
    expect_proper("4000-gon at (1e4, -3e4)", &P);
    poly_free(&P);
    /* the strip: no vertex of the 16000-gon gets more than a few triangles
     * (a fan would give one vertex all of them) */
    regular(&P, 16000, 1.0);
    uint32_t *tris = malloc(3 * (P.n - 2) * sizeof *tris), *deg = calloc(P.n, sizeof *deg);
    cg_error err = {0};
    CHECK_EQ(cg_triangulate_polygon(P.pos, P.loop, P.n, tris, NULL, NULL, &err), P.n - 2);
    uint32_t maxdeg = 0;
    for (size_t i = 0; i < 3 * (P.n - 2); i++)
        if (++deg[tris[i]] > maxdeg) maxdeg = deg[tris[i]];
    CHECK(maxdeg <= 8);
    free(tris), free(deg);
    poly_free(&P);
}

static void test_quads(void) {
    poly P;
    poly_make(&P, 4);
    set2(&P, 0, 0, 0), set2(&P, 1, 1, 0), set2(&P, 2, 1, 1), set2(&P, 3, 0, 1);
    uint32_t t[6];
    cg_error err = {0};
    CHECK_EQ(cg_triangulate_polygon(P.pos, P.loop, 4, t, NULL, NULL, &err), 2);
    CHECK(t[0] == 0 && t[1] == 1 && t[2] == 2 && t[3] == 0 && t[4] == 2 && t[5] == 3); /* the fan's diagonal */
    expect_proper("square", &P);
    /* a dart whose reflex corner is c3: c0-c2 leaves it, c1-c3 does not */
    set2(&P, 0, 0, 0), set2(&P, 1, 2, 1), set2(&P, 2, 0, 2), set2(&P, 3, 0.5, 1);
    expect_proper("dart, reflex at c3", &P);
    set2(&P, 0, 0.5, 1), set2(&P, 1, 0, 0), set2(&P, 2, 2, 1), set2(&P, 3, 0, 2);
    expect_proper("dart, reflex at c0", &P);
    poly_free(&P);
    /* a triangle is itself */
    poly_make(&P, 3);
    set2(&P, 0, 0, 0), set2(&P, 1, 1, 0), set2(&P, 2, 0, 1);
    CHECK_EQ(cg_triangulate_polygon(P.pos, P.loop, 3, t, NULL, NULL, &err), 1);
    CHECK(t[0] == 0 && t[1] == 1 && t[2] == 2);
    CHECK_EQ(cg_triangulate_polygon(P.pos, P.loop, 2, t, NULL, NULL, &err), 0);
    poly_free(&P);
}

static void star(poly *P, size_t n, double r0, double r1) {
    poly_make(P, n);
    for (size_t i = 0; i < n; i++) {
        double r = i % 2 ? r1 : r0;
        set2(P, i, r * cos(2 * M_PI * i / n), r * sin(2 * M_PI * i / n));
    }
}

/* teeth comb: a bar along x with `teeth` teeth of height h pointing up */
static void comb(poly *P, size_t teeth, double h) {
    poly_make(P, 4 * teeth + 2);
    size_t k = 0;
    set2(P, k++, 0, -1);
    set2(P, k++, 2.0 * teeth, -1);
    for (size_t i = teeth; i-- > 0;) { /* right to left along the top */
        double x0 = 2.0 * i, x1 = x0 + 1;
        set2(P, k++, x1 + 1, 0);
        set2(P, k++, x1, h);
        set2(P, k++, x0 + 0.5, h);
        set2(P, k++, x0 + 0.5, 0);
    }
    P->n = k;
}

/* a thick spiral band: outer arm out, inner arm back */
static void spiral(poly *P, size_t m, double turns) {
    poly_make(P, 2 * m);
    for (size_t i = 0; i < m; i++) {
        double t = turns * 2 * M_PI * i / (m - 1), r = 1 + t;
        set2(P, i, (r + 0.8) * cos(t), (r + 0.8) * sin(t));
        set2(P, 2 * m - 1 - i, r * cos(t), r * sin(t));
    }
}

static void test_nonconvex(void) {
    poly P;
    star(&P, 1000, 1.0, 0.3);
    expect_proper("star 500 spikes", &P);
    reverse(&P);
    expect_proper("star, clockwise", &P);
    poly_free(&P);
    star(&P, 16000, 1.0, 0.95);
    expect_proper("star 8000 spikes", &P);
    poly_free(&P);
    comb(&P, 250, 30);
    expect_proper("comb 250 teeth", &P);
    poly_free(&P);
    comb(&P, 4000, 5);
    expect_proper("comb 4000 teeth", &P);
    poly_free(&P);
    spiral(&P, 500, 3);
    expect_proper("spiral 3 turns", &P);
    poly_free(&P);
    spiral(&P, 8000, 6);
    expect_proper("spiral 6 turns, 16000", &P);
    poly_free(&P);
    /* L shape starting at its reflex corner */
    poly_make(&P, 6);
    static const double L[] = {1, 1, 1, 2, 0, 2, 0, 0, 2, 0, 2, 1};
    for (int i = 0; i < 6; i++) set2(&P, (size_t)i, L[2 * i], L[2 * i + 1]);
    expect_proper("L from the reflex corner", &P);
    poly_free(&P);
    /* random star-shaped polygons */
    unsigned s = 12345;
    for (int k = 0; k < 200; k++) {
        size_t n = 5 + (size_t)(k * 7 % 300);
        poly_make(&P, n);
        for (size_t i = 0; i < n; i++) {
            s = s * 1103515245u + 12345u;
            double r = 0.1 + (s >> 8 & 0xffff) / 65536.0;
            set2(&P, i, r * cos(2 * M_PI * i / n), r * sin(2 * M_PI * i / n));
        }
        result R = run(&P);
        CHECK_EQ(R.nt, n - 2);
        CHECK(R.indices_ok && R.edges_ok && R.negative == 0 && R.zero == 0 && R.flags == 0);
        CHECK_NEAR(R.area, R.poly_area, 1e-9);
        if (!(R.edges_ok && R.negative == 0 && R.zero == 0 && R.flags == 0)) fprintf(stderr, "   random star %d failed\n", k);
        poly_free(&P);
    }
}

static void test_collinear_duplicates(void) {
    /* a square with 9 extra points on every side: all on the boundary, yet
     * no triangle needs to be flat */
    poly P;
    poly_make(&P, 40);
    for (int side = 0; side < 4; side++)
        for (int i = 0; i < 10; i++) {
            double t = i / 10.0, x, y;
            if (side == 0) x = t, y = 0;
            else if (side == 1) x = 1, y = t;
            else if (side == 2) x = 1 - t, y = 1;
            else x = 0, y = 1 - t;
            set2(&P, (size_t)(10 * side + i), x, y);
        }
    expect_proper("square, collinear sides", &P);
    poly_free(&P);
    /* a long straight run on one side of a triangle */
    poly_make(&P, 203);
    for (int i = 0; i <= 200; i++) set2(&P, (size_t)i, i / 200.0, 0);
    set2(&P, 201, 1, 1), set2(&P, 202, 0, 1);
    expect_proper("collinear run of 200", &P);
    poly_free(&P);
    /* repeated positions (distinct vertices): zero-area triangles are the
     * only way, but none is inverted and the area is right */
    poly_make(&P, 8);
    static const double D[] = {0, 0, 1, 0, 1, 0, 2, 0, 2, 2, 0, 2, 0, 2, 0, 1};
    for (int i = 0; i < 8; i++) set2(&P, (size_t)i, D[2 * i], D[2 * i + 1]);
    result R = expect_survives("repeated corners", &P);
    CHECK_EQ(R.negative, 0);
    CHECK(R.edges_ok);
    CHECK_NEAR(R.area, 4.0, 1e-12);
    CHECK(R.flags & CG_TRI_DEGENERATE);
    poly_free(&P);
    /* a spike: the polygon goes out and comes back along one line */
    poly_make(&P, 6);
    static const double S[] = {0, 0, 1, 0, 1, 1, 1, 2, 1, 1, 0, 1};
    for (int i = 0; i < 6; i++) set2(&P, (size_t)i, S[2 * i], S[2 * i + 1]);
    R = expect_survives("spike", &P);
    CHECK_EQ(R.negative, 0);
    CHECK_NEAR(R.area, 1.0, 1e-12);
    poly_free(&P);
    /* all on one line: the fan, flagged */
    poly_make(&P, 7);
    for (int i = 0; i < 7; i++) set2(&P, (size_t)i, i < 4 ? i : 6 - i, 0);
    R = expect_survives("all collinear", &P);
    CHECK(R.flags & CG_TRI_FLAT);
    poly_free(&P);
    /* a square with a square hole joined by a bridge (a keyhole: the bridge
     * corners appear twice, as distinct vertices at one position) */
    poly_make(&P, 10);
    static const double K[] = {0, 0, 4, 0, 4, 4, 0, 4, 0, 0, /* back at the start: the bridge */
                               1, 1, 1, 3, 3, 3, 3, 1, 1, 1};
    for (int i = 0; i < 10; i++) set2(&P, (size_t)i, K[2 * i], K[2 * i + 1]);
    R = expect_survives("keyhole", &P);
    CHECK_EQ(R.negative, 0);
    CHECK_NEAR(R.area, 12.0, 1e-12);
    CHECK(R.edges_ok);
    CHECK(!(R.flags & CG_TRI_FORCED));
    poly_free(&P);
}

static void rotate(poly *P, double ax, double ay) {
    for (size_t i = 0; i < P->n; i++) {
        float *p = P->pos + 3 * i;
        double x = p[0], y = p[1], z = p[2];
        double y1 = y * cos(ax) - z * sin(ax), z1 = y * sin(ax) + z * cos(ax);
        double x2 = x * cos(ay) + z1 * sin(ay), z2 = -x * sin(ay) + z1 * cos(ay);
        p[0] = (float)x2, p[1] = (float)y1, p[2] = (float)z2;
    }
}

static void test_3d(void) {
    /* tilted planes: every dominant axis */
    static const double rot[][2] = {{0.3, 0.2}, {1.4, 0.1}, {0.2, 1.3}, {2.5, 2.9}};
    for (int k = 0; k < 4; k++) {
        poly P;
        char name[64];
        star(&P, 1000, 1.0, 0.4);
        rotate(&P, rot[k][0], rot[k][1]);
        snprintf(name, sizeof name, "tilted star %d", k);
        result R = run(&P);
        fprintf(stderr, "   %-28s n=%-6zu %8.2f ms  flags %u\n", name, P.n, R.ms, R.flags);
        CHECK_EQ(R.nt, P.n - 2);
        CHECK(R.indices_ok && R.edges_ok);
        CHECK_EQ(R.negative, 0);
        CHECK_NEAR(R.area, R.poly_area, 1e-5 * R.poly_area);
        poly_free(&P);
        regular(&P, 16000, 1.0);
        rotate(&P, rot[k][0], rot[k][1]);
        R = run(&P);
        CHECK_EQ(R.nt, P.n - 2);
        CHECK(R.indices_ok && R.edges_ok);
        CHECK_NEAR(R.area, R.poly_area, 1e-5 * R.poly_area);
        poly_free(&P);
    }
    /* non-planar: a hexagon zigzagging up and down, and a noisy 200-gon */
    poly P;
    regular(&P, 6, 1.0);
    for (size_t i = 0; i < 6; i++) P.pos[3 * i + 2] = i % 2 ? 0.5f : -0.5f;
    result R = expect_survives("saddle hexagon", &P);
    CHECK(R.edges_ok);
    poly_free(&P);
    regular(&P, 200, 1.0);
    unsigned s = 7;
    for (size_t i = 0; i < 200; i++) {
        s = s * 1103515245u + 12345u;
        P.pos[3 * i + 2] = (float)((s >> 8 & 0xffff) / 65536.0 * 0.3);
    }
    R = expect_survives("noisy 200-gon", &P); /* (a cap's normal may tip over: no sign check) */
    CHECK(R.edges_ok);
    poly_free(&P);
}

static void test_broken(void) {
    /* self-crossing: bowtie and pentagram; NaN; an index repeated */
    poly P;
    poly_make(&P, 6);
    static const double B[] = {0, 0, 2, 2, 2, 1, 2, 0, 0, 2, 0, 1};
    for (int i = 0; i < 6; i++) set2(&P, (size_t)i, B[2 * i], B[2 * i + 1]);
    expect_survives("bowtie", &P);
    poly_free(&P);
    poly_make(&P, 5);
    for (int i = 0; i < 5; i++) set2(&P, (size_t)i, cos(4 * M_PI * i / 5), sin(4 * M_PI * i / 5));
    expect_survives("pentagram", &P);
    poly_free(&P);
    regular(&P, 50, 1.0);
    P.pos[3 * 7] = NAN;
    expect_survives("a NaN corner", &P);
    P.pos[3 * 7] = INFINITY;
    expect_survives("an Inf corner", &P);
    poly_free(&P);
    /* the same vertex index twice in the loop (a pinched polygon) */
    regular(&P, 12, 1.0);
    P.loop[6] = P.loop[0];
    uint32_t t[30];
    unsigned fl = 0;
    cg_error err = {0};
    CHECK_EQ(cg_triangulate_polygon(P.pos, P.loop, 12, t, NULL, &fl, &err), 10);
    for (int i = 0; i < 30; i++) CHECK(t[i] < 12);
    poly_free(&P);
    /* a spiral's arms squeezed until they cross: no triangulation exists */
    spiral(&P, 300, 3);
    for (size_t i = 0; i < P.n; i++) P.pos[3 * i] *= (float)(1 + 0.4 * sin((double)i));
    expect_survives("crossing spiral", &P);
    poly_free(&P);
}

/* Scratch reuse across polygons of different sizes, and the face-set /
 * mesh helpers (groups and materials follow their faces). */
static void test_mesh(void) {
    cg_mesh m;
    cg_error err = {0};
    /* faces: quad, triangle, hexagon (L), a 2-corner face */
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 10, 0, 4, 4 + 3 + 6 + 2, 1, &err) == CG_OK);
    static const float P[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 1, 0, 3, 1, 0, 3, 2, 0, 4, 2, 0, 4, 0, 0};
    memcpy(m.pos, P, sizeof P);
    static const uint32_t C[] = {0, 1, 2, 3, 1, 4, 5, 4, 9, 8, 7, 6, 5, 0, 1};
    memcpy(m.corners, C, sizeof C);
    static const uint32_t OFF[] = {0, 4, 7, 13, 15};
    memcpy(m.offsets, OFF, sizeof OFF);
    m.group = malloc(4 * sizeof *m.group);
    m.material = malloc(4 * sizeof *m.material);
    for (uint32_t f = 0; f < 4; f++) m.group[f] = f, m.material[f] = 10 + f;
    CHECK_EQ(cg_triangulated_count(m.offsets, m.nf), 2 + 1 + 4);
    uint32_t tris[21], fo[7];
    cg_tri_stats st;
    REQUIRE(cg_triangulate_faces(m.pos, m.corners, m.offsets, m.nf, tris, fo, &st, &err) == CG_OK);
    CHECK_EQ(st.polygons, 2);
    CHECK_EQ(st.max_size, 6);
    CHECK_EQ(st.forced, 0);
    CHECK(fo[0] == 0 && fo[1] == 0 && fo[2] == 1 && fo[3] == 2 && fo[6] == 2);
    cg_mesh out;
    cg_mesh_init(&out);
    REQUIRE(cg_mesh_triangulate(&m, &out, &st, &err) == CG_OK);
    CHECK_EQ(out.nf, 7);
    CHECK(out.offsets == NULL);
    CHECK_EQ(out.nv, 10);
    CHECK(memcmp(out.corners, tris, sizeof tris) == 0);
    CHECK(out.group[2] == 1 && out.material[2] == 11 && out.group[5] == 2 && out.material[6] == 12);
    CHECK_EQ(m.nf, 4); /* the input untouched */
    double a0 = 0, a1 = 0, u[3] = {0, 0, 1};
    for (uint32_t f = 0; f < 3; f++) {
        uint32_t k = m.offsets[f + 1] - m.offsets[f];
        for (uint32_t i = 1; i + 1 < k; i++) {
            uint32_t t3[3] = {m.corners[m.offsets[f]], m.corners[m.offsets[f] + i], m.corners[m.offsets[f] + i + 1]};
            a0 += tri_area2(m.pos, t3, u); /* signed: the fan's sum is the area, even for the L */
        }
    }
    for (uint32_t t = 0; t < out.nf; t++) {
        double a = tri_area2(out.pos, out.corners + 3 * t, u);
        CHECK(a > 0);
        a1 += a;
    }
    CHECK_NEAR(a1, a0, 1e-12);
    /* in place */
    REQUIRE(cg_mesh_triangulate(&m, &m, NULL, &err) == CG_OK);
    CHECK_EQ(m.nf, 7);
    CHECK(m.offsets == NULL);
    CHECK(memcmp(m.corners, tris, sizeof tris) == 0);
    CHECK(m.material[6] == 12);
    CHECK_EQ(m.ncorners, 21);
    for (uint32_t i = 0; i < m.ncorners; i++) CHECK(m.corners[i] < m.nv);
    /* already triangles: in place is a no-op, a copy is a copy */
    REQUIRE(cg_mesh_triangulate(&m, &m, NULL, &err) == CG_OK);
    CHECK_EQ(m.nf, 7);
    cg_mesh_free(&out);
    cg_mesh_free(&m);

    cg_tri_scratch sc = {NULL, 0};
    poly Q;
    for (int k = 0; k < 3; k++) {
        star(&Q, k == 1 ? 2000 : 20, 1, 0.5);
        uint32_t *t = malloc(3 * (Q.n - 2) * sizeof *t);
        unsigned fl = 9;
        CHECK_EQ(cg_triangulate_polygon(Q.pos, Q.loop, Q.n, t, &sc, &fl, &err), Q.n - 2);
        CHECK_EQ(fl, 0);
        free(t);
        poly_free(&Q);
    }
    cg_tri_scratch_free(&sc);
    CHECK(sc.buf == NULL);
}

int main(void) {
    RUN(test_convex);
    RUN(test_quads);
    RUN(test_nonconvex);
    RUN(test_collinear_duplicates);
    RUN(test_3d);
    RUN(test_broken);
    RUN(test_mesh);
    return TEST_RESULT();
}
