/* test_voxelize.c - cg_voxelize_solid against lattice counts (cube, sphere,
 * open sphere), cg_voxelize_surface against brute force and an exact
 * square, and the binvox / NRRD writers read back. */
#include "test.h"
#include "test_sphere.h"
#include "cg_voxel_io.h"
#include "cg_voxelize.h"

/* An axis-aligned cube [lo, lo + s]^3, CCW outside. */
static void make_cube(cg_mesh *m, double lo, double s) {
    static const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                 {2, 3, 7}, {2, 7, 6}, {1, 2, 6}, {1, 6, 5}, {0, 4, 7}, {0, 7, 3}};
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, 8, 0, 12, 36, 0, &err)) return;
    for (int i = 0; i < 8; i++) {
        int x = (i == 1 || i == 2 || i == 5 || i == 6), y = (i == 2 || i == 3 || i == 6 || i == 7), z = i >= 4;
        m->pos[3 * i] = (float)(lo + s * x), m->pos[3 * i + 1] = (float)(lo + s * y), m->pos[3 * i + 2] = (float)(lo + s * z);
    }
    for (int t = 0; t < 12; t++)
        for (int k = 0; k < 3; k++) m->corners[3 * t + k] = (uint32_t)f[t][k];
}

static cg_result vox(const cg_mesh *m, double h, int solid, unsigned threads, cg_volume *v) {
    cg_voxelize_options o = {0};
    o.voxel = h, o.threads = threads;
    cg_error err = {0};
    memset(v, 0, sizeof *v);
    cg_result r = solid ? cg_voxelize_solid(m, &o, v, &err) : cg_voxelize_surface(m, &o, v, &err);
    if (r) fprintf(stderr, "voxelize: %s\n", err.msg);
    return r;
}

static void test_cube(void) {
    cg_mesh m;
    /* shifted off the lattice so no centre lies on a face: centres 0.1 ..
     * 1.0 are strictly inside (0.013, 1.013) on each axis */
    make_cube(&m, 0.013, 1.0);
    cg_volume v;
    REQUIRE(vox(&m, 0.1, 1, 2, &v) == CG_OK);
    int32_t lo[3], hi[3];
    CHECK_EQ(cg_voxel_count(&v, lo, hi), 1000);
    CHECK_EQ(lo[0], 1); CHECK_EQ(hi[0], 10); CHECK_EQ(lo[2], 1); CHECK_EQ(hi[2], 10);
    CHECK(v.grid_class == CG_VOL_FOG);
    CHECK(cg_volume_get(&v, 5, 5, 5) == 1.0f && cg_volume_get(&v, 0, 5, 5) == 0.0f && cg_volume_get(&v, 11, 5, 5) == 0.0f);
    cg_volume_free(&v);
    /* a big cube: interior blocks are tiles of 1 */
    REQUIRE(vox(&m, 0.01, 1, 2, &v) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 100 * 100 * 100);
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    CHECK(st.tiles > 0);
    CHECK(st.active_voxels < 1000000);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

static void open_sphere(cg_mesh *m) {
    make_sphere(m, 64, 32, 1.0f);
    uint32_t nf = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        const uint32_t *t = m->corners + 3 * f;
        double y = (m->pos[3 * t[0] + 1] + m->pos[3 * t[1] + 1] + m->pos[3 * t[2] + 1]) / 3;
        if (y > 0.85) continue;
        memmove(m->corners + 3 * nf, t, 3 * sizeof *t);
        nf++;
    }
    m->nf = nf, m->ncorners = 3 * nf;
}

static void test_sphere(void) {
    cg_mesh m, o;
    make_sphere(&m, 64, 32, 1.0f);
    open_sphere(&o);
    cg_volume v, w;
    double h = 0.04;
    REQUIRE(vox(&m, h, 1, 2, &v) == CG_OK);
    REQUIRE(vox(&o, h, 1, 2, &w) == CG_OK);
    double exact = 4.0 / 3.0 * M_PI / (h * h * h);
    uint64_t nc = cg_voxel_count(&v, NULL, NULL), no = cg_voxel_count(&w, NULL, NULL);
    /* the UV sphere is a bit smaller than the sphere: 1% */
    CHECK(fabs(nc / exact - 1) < 0.01);
    fprintf(stderr, "sphere: %llu voxels, 4/3 pi r^3 / h^3 = %.0f; open: %llu\n", (unsigned long long)nc, exact,
            (unsigned long long)no);
    CHECK(fabs((double)no / nc - 1) < 0.03);
    cg_volume_free(&v), cg_volume_free(&w);
    cg_mesh_free(&m), cg_mesh_free(&o);
}

/* Every voxel of a box around the mesh that the exact test says is
 * touched is occupied, and nothing else; and every point sampled on the
 * triangles lies in an occupied voxel (independent of the overlap test). */
static void test_surface_brute(void) {
    cg_mesh m;
    make_sphere(&m, 12, 7, 0.7f);
    for (uint32_t i = 0; i < m.nv; i++) m.pos[3 * i] += 0.031f, m.pos[3 * i + 2] *= 0.6f;
    double h = 0.1;
    for (unsigned threads = 1; threads <= 2; threads++) {
        cg_volume v;
        REQUIRE(vox(&m, h, 0, threads, &v) == CG_OK);
        uint64_t touched = 0, missing = 0, extra = 0;
        for (int i = -10; i <= 10; i++)
            for (int j = -10; j <= 10; j++)
                for (int k = -10; k <= 10; k++) {
                    double c[3] = {i * h, j * h, k * h}, hh[3] = {h / 2, h / 2, h / 2};
                    int t = 0;
                    for (uint32_t f = 0; f < m.nf && !t; f++) {
                        const uint32_t *q = cg_mesh_face(&m, f);
                        double a[3], b[3], d[3];
                        for (int x = 0; x < 3; x++)
                            a[x] = m.pos[3 * q[0] + x], b[x] = m.pos[3 * q[1] + x], d[x] = m.pos[3 * q[2] + x];
                        t = cg_tri_box_overlap(c, hh, a, b, d);
                    }
                    int on = cg_volume_get(&v, i, j, k) > 0.5f;
                    touched += t;
                    missing += t && !on;
                    extra += on && !t;
                }
        CHECK(touched > 100);
        CHECK_EQ(missing, 0);
        CHECK_EQ(extra, 0); /* no tie falls within the 1e-9 slack here */
        CHECK_EQ(cg_voxel_count(&v, NULL, NULL), touched);
        uint64_t outside = 0;
        for (uint32_t f = 0; f < m.nf; f++) {
            const uint32_t *q = cg_mesh_face(&m, f);
            for (int s = 0; s <= 20; s++)
                for (int r = 0; r <= 20 - s; r++) {
                    double u = s / 20.0, w = r / 20.0, p[3];
                    for (int x = 0; x < 3; x++)
                        p[x] = (1 - u - w) * m.pos[3 * q[0] + x] + u * m.pos[3 * q[1] + x] + w * m.pos[3 * q[2] + x];
                    outside += !(cg_volume_get(&v, (int)lround(p[0] / h), (int)lround(p[1] / h), (int)lround(p[2] / h)) > 0.5f);
                }
        }
        CHECK_EQ(outside, 0);
        cg_volume_free(&v);
    }
    /* the overlap test itself: a triangle beside, across and inside a box */
    double c[3] = {0, 0, 0}, hh[3] = {0.5, 0.5, 0.5};
    double a[3] = {0.6, -1, -1}, b[3] = {0.6, 1, -1}, d[3] = {0.6, 0, 1};
    CHECK(!cg_tri_box_overlap(c, hh, a, b, d));
    a[0] = b[0] = d[0] = 0.4;
    CHECK(cg_tri_box_overlap(c, hh, a, b, d));
    /* a plane x + y = 1.1 passes the box's edge x = y = 0.5 at 0.1: only an
     * edge-cross-axis or the plane test separates it */
    double e[3] = {0.55, 0.55, -5}, g[3] = {0.55, 0.55, 5}, k[3] = {5, -3.9, 0};
    CHECK(!cg_tri_box_overlap(c, hh, e, g, k));
    e[0] = e[1] = g[0] = g[1] = 0.45, k[1] = -4.1 + 0.0; /* x + y = 0.9: crosses the corner region */
    CHECK(cg_tri_box_overlap(c, hh, e, g, k));
    double p[3] = {0.1, 0.1, 0.1}, q[3] = {0.2, 0.1, 0.1}, r[3] = {0.1, 0.2, 0.1};
    CHECK(cg_tri_box_overlap(c, hh, p, q, r));
    cg_mesh_free(&m);
}

/* A flat square [0.02, 0.98]^2 at z = 0, voxel 0.1: voxels i, j = 0..10 of
 * layer k = 0 exactly (no cube face lies on the square's edges). */
static void test_surface_square(void) {
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    REQUIRE(cg_mesh_alloc(&m, 4, 0, 2, 6, 0, &err) == CG_OK);
    float P[12] = {0.02f, 0.02f, 0, 0.98f, 0.02f, 0, 0.98f, 0.98f, 0, 0.02f, 0.98f, 0};
    uint32_t C[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m.pos, P, sizeof P), memcpy(m.corners, C, sizeof C);
    cg_volume v;
    REQUIRE(vox(&m, 0.1, 0, 2, &v) == CG_OK);
    int32_t lo[3], hi[3];
    CHECK_EQ(cg_voxel_count(&v, lo, hi), 121);
    CHECK_EQ(lo[0], 0); CHECK_EQ(hi[0], 10); CHECK_EQ(lo[1], 0); CHECK_EQ(hi[1], 10); CHECK_EQ(lo[2], 0); CHECK_EQ(hi[2], 0);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

/* Reads back what a writer wrote into a temporary file. */
static unsigned char *slurp(FILE *f, size_t *n) {
    fflush(f);
    long len = ftell(f);
    rewind(f);
    unsigned char *b = malloc((size_t)len + 1);
    *n = fread(b, 1, (size_t)len, f);
    return b;
}

static void test_writers(void) {
    cg_mesh m;
    make_sphere(&m, 24, 12, 1.0f);
    for (uint32_t i = 0; i < m.nv; i++) m.pos[3 * i + 1] *= 0.5f; /* not cubic: binvox pads */
    cg_volume v;
    REQUIRE(vox(&m, 0.15, 1, 2, &v) == CG_OK);
    int32_t lo[3], hi[3];
    uint64_t n = cg_voxel_count(&v, lo, hi);
    REQUIRE(n > 100);
    int d[3] = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
    cg_error err = {0};

    /* binvox: header, then runs in x, z, y order (y fastest) */
    FILE *f = tmpfile();
    REQUIRE(f && cg_write_binvox(&v, f, &err) == CG_OK);
    size_t len;
    unsigned char *b = slurp(f, &len);
    fclose(f);
    int D = 0;
    double t[3], s;
    REQUIRE(sscanf((char *)b, "#binvox 1\ndim %d %*d %*d\ntranslate %lf %lf %lf\nscale %lf", &D, &t[0], &t[1], &t[2], &s) == 5);
    CHECK_EQ(D, d[0] > d[2] ? d[0] : d[2]);
    CHECK_NEAR(s, D * 0.15, 1e-6);
    CHECK_NEAR(t[0], (lo[0] - 0.5) * 0.15, 1e-6);
    unsigned char *p = (unsigned char *)strstr((char *)b, "data\n");
    REQUIRE(p);
    p += 5;
    uint64_t idx = 0, ones = 0, bad = 0;
    for (; p + 1 < b + len + 1 && p < b + len; p += 2)
        for (int r = 0; r < p[1]; r++, idx++) {
            int x = (int)(idx / ((uint64_t)D * D)), z = (int)(idx / D % D), y = (int)(idx % D);
            int want = cg_volume_get(&v, lo[0] + x, lo[1] + y, lo[2] + z) > 0.5f;
            if (x >= d[0] || y >= d[1] || z >= d[2]) want = 0;
            ones += p[0];
            bad += (p[0] != 0) != want;
        }
    CHECK_EQ(idx, (uint64_t)D * D * D);
    CHECK_EQ(ones, n);
    CHECK_EQ(bad, 0);
    free(b);

    /* NRRD: header, a blank line, x fastest */
    f = tmpfile();
    REQUIRE(f && cg_write_nrrd(&v, f, &err) == CG_OK);
    b = slurp(f, &len);
    fclose(f);
    CHECK(!strncmp((char *)b, "NRRD0004\n", 9));
    char want_sizes[64];
    snprintf(want_sizes, sizeof want_sizes, "sizes: %d %d %d\n", d[0], d[1], d[2]);
    CHECK(strstr((char *)b, want_sizes) != NULL);
    p = (unsigned char *)strstr((char *)b, "\n\n");
    REQUIRE(p);
    p += 2;
    REQUIRE((size_t)(b + len - p) == (size_t)d[0] * d[1] * d[2]);
    ones = bad = 0;
    for (int z = 0; z < d[2]; z++)
        for (int y = 0; y < d[1]; y++)
            for (int x = 0; x < d[0]; x++, p++) {
                ones += *p;
                bad += (*p != 0) != (cg_volume_get(&v, lo[0] + x, lo[1] + y, lo[2] + z) > 0.5f);
            }
    CHECK_EQ(ones, n);
    CHECK_EQ(bad, 0);
    free(b);
    CHECK(cg_nrrd_voxels(&v) == (uint64_t)d[0] * d[1] * d[2]);
    cg_volume_free(&v);
    cg_mesh_free(&m);
}

/* ---- the scanline route ------------------------------------------------- */

static cg_result vox_method(const cg_mesh *m, double h, cg_voxelize_method method, unsigned threads, cg_volume *v,
                            cg_voxelize_method *used) {
    cg_voxelize_options o = {0};
    o.voxel = h, o.threads = threads, o.method = method, o.used = used;
    cg_error err = {0};
    memset(v, 0, sizeof *v);
    cg_result r = cg_voxelize_solid(m, &o, v, &err);
    if (r && method != CG_VOXELIZE_SCANLINE) fprintf(stderr, "voxelize: %s\n", err.msg);
    return r;
}

/* An octahedron |x| + |y| + |z| <= 5 with its vertices on voxel centres: z-rays
 * run through its vertices, along its edges' projections and through its
 * apexes, where only exact tests with one consistent tie rule count each
 * sheet once.  Inside: |x| + |y| + |z| <= 4, 129 centres; the 4 * 25 + 2
 * centres on the surface are outside. */
static void make_octahedron(cg_mesh *m, float r, float cx, float cy, float cz) {
    static const float p[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, 6, 0, 8, 24, 0, &err)) return;
    for (int i = 0; i < 6; i++)
        m->pos[3 * i] = cx + r * p[i][0], m->pos[3 * i + 1] = cy + r * p[i][1], m->pos[3 * i + 2] = cz + r * p[i][2];
    for (int t = 0; t < 8; t++)
        for (int k = 0; k < 3; k++) m->corners[3 * t + k] = (uint32_t)f[t][k];
}

/* Two meshes as one (b's faces reversed when flip). */
static void concat(cg_mesh *out, const cg_mesh *a, const cg_mesh *b, int flip) {
    cg_error err = {0};
    cg_mesh_init(out);
    if (cg_mesh_alloc(out, a->nv + b->nv, 0, a->nf + b->nf, 3 * (a->nf + b->nf), 0, &err)) return;
    memcpy(out->pos, a->pos, 3 * sizeof(float) * a->nv);
    memcpy(out->pos + 3 * a->nv, b->pos, 3 * sizeof(float) * b->nv);
    memcpy(out->corners, a->corners, 3 * sizeof(uint32_t) * a->nf);
    for (uint32_t f = 0; f < b->nf; f++)
        for (int k = 0; k < 3; k++) out->corners[3 * (a->nf + f) + k] = a->nv + b->corners[3 * f + (flip ? 2 - k : k)];
}

static void test_scanline(void) {
    cg_voxelize_method used = CG_VOXELIZE_AUTO;
    cg_volume v, w;
    cg_mesh m, n, u;
    /* degenerate rays: the octahedron on the lattice, also off the origin
     * and across the block boundaries */
    make_octahedron(&m, 5, 0, 0, 0);
    REQUIRE(vox_method(&m, 1, CG_VOXELIZE_AUTO, 1, &v, &used) == CG_OK);
    CHECK(used == CG_VOXELIZE_SCANLINE);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 129);
    CHECK(cg_volume_get(&v, 0, 0, 4) == 1.0f && cg_volume_get(&v, 0, 0, 5) == 0.0f && cg_volume_get(&v, 2, 2, 0) == 1.0f);
    cg_volume_free(&v), cg_mesh_free(&m);
    make_octahedron(&m, 37, 5, 7, -3); /* inside: |x|+|y|+|z| <= 36: (2n+1)(2n^2+2n+3)/3, n = 36 */
    REQUIRE(vox_method(&m, 1, CG_VOXELIZE_AUTO, 2, &v, &used) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 73 * (2 * 36 * 36 + 2 * 36 + 3) / 3);
    cg_volume_free(&v), cg_mesh_free(&m);
    /* the cube with its faces on centres: 9^3 strictly inside */
    make_cube(&m, 0, 1);
    REQUIRE(vox_method(&m, 0.1, CG_VOXELIZE_SCANLINE, 2, &v, NULL) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 729);
    cg_volume_free(&v);
    /* turned 45 degrees about z, corners on centres: the vertical walls hold
     * the rays x + y = 0, 10 and x - y = -10, 0 (on the surface: outside);
     * inside |x| + |y - 5| <= 4 (41 rays) times z = 1 .. 9 */
    cg_mesh_free(&m);
    make_cube(&m, 0, 1);
    for (uint32_t i = 0; i < m.nv; i++) {
        float x = m.pos[3 * i], y = m.pos[3 * i + 1];
        m.pos[3 * i] = 5 * (x - y), m.pos[3 * i + 1] = 5 * (x + y), m.pos[3 * i + 2] *= 10;
    }
    REQUIRE(vox_method(&m, 1, CG_VOXELIZE_SCANLINE, 2, &v, NULL) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 41 * 9);
    REQUIRE(vox_method(&m, 1, CG_VOXELIZE_WINDING, 2, &w, NULL) == CG_OK);
    CHECK_EQ(cg_voxel_count(&w, NULL, NULL), 41 * 9);
    cg_volume_free(&v), cg_volume_free(&w), cg_mesh_free(&m);
    make_cube(&m, 0, 1);
    /* reversed: winding -1 everywhere inside, nothing is in */
    concat(&u, &m, &m, 1);
    u.nf = 12, u.ncorners = 36;
    for (uint32_t f = 0; f < 12; f++) {
        uint32_t t = u.corners[3 * f];
        u.corners[3 * f] = u.corners[3 * f + 2], u.corners[3 * f + 2] = t;
    }
    REQUIRE(vox_method(&u, 0.1, CG_VOXELIZE_SCANLINE, 2, &v, NULL) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 0);
    cg_volume_free(&v), cg_mesh_free(&u);
    /* two overlapping cubes in one mesh (winding 2 where they overlap):
     * their union; a cube with a reversed cube inside: the shell between */
    make_cube(&n, 0.513, 1.0);
    cg_mesh_free(&m), make_cube(&m, 0.013, 1.0);
    concat(&u, &m, &n, 0);
    REQUIRE(vox_method(&u, 0.1, CG_VOXELIZE_AUTO, 2, &v, &used) == CG_OK);
    CHECK(used == CG_VOXELIZE_SCANLINE);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 2 * 1000 - 5 * 5 * 5);
    REQUIRE(vox_method(&u, 0.1, CG_VOXELIZE_WINDING, 2, &w, &used) == CG_OK);
    CHECK(used == CG_VOXELIZE_WINDING);
    CHECK_EQ(cg_voxel_count(&w, NULL, NULL), 2 * 1000 - 5 * 5 * 5);
    cg_volume_free(&v), cg_volume_free(&w), cg_mesh_free(&u), cg_mesh_free(&n);
    make_cube(&n, 0.313, 0.4); /* centres 0.4 .. 0.7 inside it: 4^3 */
    concat(&u, &m, &n, 1);
    REQUIRE(vox_method(&u, 0.1, CG_VOXELIZE_AUTO, 2, &v, &used) == CG_OK);
    CHECK_EQ(cg_voxel_count(&v, NULL, NULL), 1000 - 64);
    cg_volume_free(&v), cg_mesh_free(&u), cg_mesh_free(&n), cg_mesh_free(&m);
    /* the UV sphere: both routes, both thread counts, voxel for voxel */
    make_sphere(&m, 48, 24, 1.0f);
    for (double h = 0.013; h < 0.2; h *= 2.3) {
        REQUIRE(vox_method(&m, h, CG_VOXELIZE_SCANLINE, 1, &v, NULL) == CG_OK);
        REQUIRE(vox_method(&m, h, CG_VOXELIZE_WINDING, 2, &w, NULL) == CG_OK);
        uint64_t a = cg_voxel_count(&v, NULL, NULL), b = cg_voxel_count(&w, NULL, NULL);
        CHECK_EQ(a, b);
        int32_t lo[3], hi[3];
        cg_voxel_count(&w, lo, hi);
        uint64_t differ = 0;
        for (int32_t i = lo[0]; i <= hi[0]; i++)
            for (int32_t j = lo[1]; j <= hi[1]; j++)
                for (int32_t k = lo[2]; k <= hi[2]; k++) differ += cg_volume_get(&v, i, j, k) != cg_volume_get(&w, i, j, k);
        CHECK_EQ(differ, 0);
        cg_volume_free(&v), cg_volume_free(&w);
        REQUIRE(vox_method(&m, h, CG_VOXELIZE_SCANLINE, 2, &v, NULL) == CG_OK);
        CHECK_EQ(cg_voxel_count(&v, NULL, NULL), a);
        cg_volume_free(&v);
    }
    cg_mesh_free(&m);
    /* an open mesh: the scanline refuses, auto takes the winding numbers */
    open_sphere(&m);
    CHECK(vox_method(&m, 0.05, CG_VOXELIZE_SCANLINE, 2, &v, NULL) == CG_ERR_INVALID);
    cg_volume_free(&v);
    REQUIRE(vox_method(&m, 0.05, CG_VOXELIZE_AUTO, 2, &v, &used) == CG_OK);
    CHECK(used == CG_VOXELIZE_WINDING);
    CHECK(cg_voxel_count(&v, NULL, NULL) > 20000);
    cg_volume_free(&v), cg_mesh_free(&m);
}

int main(void) {
    RUN(test_cube);
    RUN(test_sphere);
    RUN(test_scanline);
    RUN(test_surface_brute);
    RUN(test_surface_square);
    RUN(test_writers);
    return TEST_RESULT();
}
