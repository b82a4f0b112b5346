/* test_contour.c - cg_volume_contour (lib/volume/cg_contour.h): marching
 * cubes and dual contouring of analytic level sets (sphere, torus, box, two
 * spheres almost touching, a sphere across leaf and node borders, a tile
 * border) and of random fields (every face ambiguous somewhere): closed,
 * manifold, oriented outward, the right Euler characteristic, volume and
 * area within 1% at r = 20 voxels, no two vertices at one position, the
 * same output for 1 and 2 threads; DC reproduces a box corner; the
 * adaptivity keeps a closed manifold.  The exact self-intersection test is
 * tests/bridge/test_contour_cgal.c. */
#include "test.h"
#include "cg_contour.h"
#include "cg_report.h"

#include <stdint.h>

#define PI 3.14159265358979323846

typedef double (*field_fn)(const double p[3], const double *prm);

static double f_sphere(const double p[3], const double *c) {
    double x = p[0] - c[0], y = p[1] - c[1], z = p[2] - c[2];
    return sqrt(x * x + y * y + z * z) - c[3];
}
static double f_torus(const double p[3], const double *c) { /* R, r about (c0,c1,c2), axis z */
    double x = p[0] - c[0], y = p[1] - c[1], z = p[2] - c[2];
    double q = sqrt(x * x + y * y) - c[3];
    return sqrt(q * q + z * z) - c[4];
}
static double f_box(const double p[3], const double *c) { /* centre c0..2, half sizes c3..5 */
    double q[3], out = 0, in = -1e30;
    for (int k = 0; k < 3; k++) {
        q[k] = fabs(p[k] - c[k]) - c[3 + k];
        out += q[k] > 0 ? q[k] * q[k] : 0;
        if (q[k] > in) in = q[k];
    }
    return out > 0 ? sqrt(out) : in;
}
static double f_two_spheres(const double p[3], const double *c) {
    double a = f_sphere(p, c), b = f_sphere(p, c + 4);
    return a < b ? a : b;
}

/* A level set of f (world units) sampled at voxel centres origin + h*ijk
 * for ijk in [lo, hi]^3, active within band voxels, then flood filled. */
static int make_level_set(cg_volume *v, field_fn f, const double *prm, double h, const double origin[3], int lo,
                          int hi, double band) {
    cg_volume_init(v, h, (float)(band * h), CG_VOL_LEVEL_SET);
    memcpy(v->origin, origin, sizeof v->origin);
    for (int i = lo; i <= hi; i++)
        for (int j = lo; j <= hi; j++)
            for (int k = lo; k <= hi; k++) {
                double p[3] = {origin[0] + h * i, origin[1] + h * j, origin[2] + h * k};
                double d = f(p, prm);
                if (fabs(d) < band * h && cg_volume_set(v, i, j, k, (float)d, 1) != CG_OK) return 0;
            }
    cg_volume_signed_flood_fill(v);
    return 1;
}

static uint64_t rng_state = 88172645463325252ull;
static double rnd(void) { /* xorshift64 in [-1, 1) */
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / (double)(1ull << 52) - 1.0;
}

/* Random values in [-1, 1] on an n^3 block at lo, background 1 (outside). */
static int make_noise(cg_volume *v, int n, int lo, uint64_t seed) {
    rng_state = seed;
    cg_volume_init(v, 1, 1.0f, CG_VOL_UNKNOWN);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++)
                if (cg_volume_set(v, lo + i, lo + j, lo + k, (float)rnd(), 1) != CG_OK) return 0;
    return 1;
}

typedef struct verdict {
    int ok;
    cg_report r;
} verdict;

/* The report of m, and whether it is a closed, oriented 2-manifold facing
 * out, without degenerate faces or two vertices at one position. */
static int closed_manifold_if(const cg_mesh *m, cg_report *r, const char *what, int strict) {
    cg_report_options ro = {0, 0, 0};
    cg_error err = {0};
    if (cg_report_compute(m, &ro, r, &err) != CG_OK) {
        fprintf(stderr, "   %s: report: %s\n", what, err.msg);
        return 0;
    }
    int ok = r->closed && r->manifold && r->oriented && r->volume > 0 && !r->duplicate_faces &&
             !r->unreferenced_vertices && r->triangles > 0;
    if (strict) ok = ok && !r->degenerate_faces && !r->duplicate_vertices;
    if (!ok)
        fprintf(stderr,
                "   %s: %u triangles, closed %d manifold %d oriented %d volume %g; boundary %llu, nm edges %llu, nm "
                "vertices %llu, conflicts %llu, degenerate %u, duplicate vertices %u, duplicate faces %u\n",
                what, r->triangles, r->closed, r->manifold, r->oriented, r->volume,
                (unsigned long long)r->boundary_edges, (unsigned long long)r->nonmanifold_edges,
                (unsigned long long)r->nonmanifold_vertices, (unsigned long long)r->orientation_conflicts,
                r->degenerate_faces, r->duplicate_vertices, r->duplicate_faces);
    return ok;
}

static int closed_manifold(const cg_mesh *m, cg_report *r, const char *what) {
    return closed_manifold_if(m, r, what, 1);
}

static int contour(const cg_volume *v, cg_contour_method method, double iso, int threads, cg_mesh *m,
                   cg_contour_info *info) {
    cg_contour_options o;
    memset(&o, 0, sizeof o);
    o.method = method;
    o.iso = iso;
    o.threads = threads;
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_volume_contour(v, &o, m, info, &err) != CG_OK) {
        fprintf(stderr, "   contour: %s\n", err.msg);
        return 0;
    }
    return 1;
}

static int same_mesh(const cg_mesh *a, const cg_mesh *b) {
    return a->nv == b->nv && a->nf == b->nf && !memcmp(a->pos, b->pos, (size_t)a->nv * 3 * sizeof(float)) &&
           !memcmp(a->corners, b->corners, (size_t)a->nf * 3 * sizeof(uint32_t));
}

static void sphere_case(cg_contour_method method) {
    cg_volume v;
    double c[4] = {0.3, -0.2, 0.1, 20}, o[3] = {0, 0, 0};
    REQUIRE(make_level_set(&v, f_sphere, c, 1, o, -24, 24, 3));
    cg_mesh m, m1;
    cg_contour_info info, info1;
    REQUIRE(contour(&v, method, 0, 2, &m, &info));
    REQUIRE(contour(&v, method, 0, 1, &m1, &info1));
    cg_report r;
    CHECK(closed_manifold(&m, &r, "sphere"));
    CHECK_EQ(r.euler, 2);
    CHECK_EQ(r.components, 1);
    double V = 4.0 / 3.0 * PI * 8000, A = 4 * PI * 400;
    fprintf(stderr, "   %s sphere r=20: %u triangles, %u vertices, volume %.5f, area %.5f (relative), %llu cells, "
                    "%llu crossed\n",
            method == CG_CONTOUR_MC ? "MC" : "DC", m.nf, m.nv, r.volume / V, r.area / A,
            (unsigned long long)info.cells, (unsigned long long)info.surface_cells);
    CHECK_NEAR(r.volume / V, 1, 0.01);
    CHECK_NEAR(r.area / A, 1, 0.01);
    CHECK(info.closed);
    CHECK_EQ(info.triangles, m.nf);
    CHECK(same_mesh(&m, &m1));
    if (method == CG_CONTOUR_MC) CHECK_EQ(m.nv, r.edges - m.nf + 2); /* V - E + F = 2 */
    cg_report_free(&r);
    cg_mesh_free(&m);
    cg_mesh_free(&m1);
    cg_volume_free(&v);
}
static void test_mc_sphere(void) { sphere_case(CG_CONTOUR_MC); }
static void test_dc_sphere(void) { sphere_case(CG_CONTOUR_DC); }

/* World coordinates: voxel 0.5, origin moved; the sphere crosses leaf and
 * node borders at negative indices. */
static void test_mc_world(void) {
    cg_volume v;
    double c[4] = {10.1, 20.2, -5.3, 6}, o[3] = {10, 20, -5};
    REQUIRE(make_level_set(&v, f_sphere, c, 0.5, o, -16, 16, 3));
    cg_mesh m;
    REQUIRE(contour(&v, CG_CONTOUR_MC, 0, 2, &m, NULL));
    cg_report r;
    CHECK(closed_manifold(&m, &r, "world sphere"));
    for (int k = 0; k < 3; k++) CHECK_NEAR(0.5 * (r.bbox_min[k] + r.bbox_max[k]), c[k], 0.05);
    CHECK_NEAR(r.bbox_max[0] - r.bbox_min[0], 12, 0.3);
    CHECK_NEAR(r.volume / (4.0 / 3.0 * PI * 216), 1, 0.02);
    /* iso moves the surface: the -1 level set is the sphere of radius 5 */
    cg_mesh m2;
    REQUIRE(contour(&v, CG_CONTOUR_MC, -1.0, 2, &m2, NULL));
    cg_report r2;
    CHECK(closed_manifold(&m2, &r2, "iso -1"));
    CHECK_NEAR(r2.volume / (4.0 / 3.0 * PI * 125), 1, 0.03);
    cg_report_free(&r);
    cg_report_free(&r2);
    cg_mesh_free(&m);
    cg_mesh_free(&m2);
    cg_volume_free(&v);
}

static void test_mc_torus(void) {
    cg_volume v;
    double c[5] = {0.2, 0.1, 0.3, 14, 5}, o[3] = {0, 0, 0};
    REQUIRE(make_level_set(&v, f_torus, c, 1, o, -22, 22, 3));
    for (int meth = 0; meth < 2; meth++) {
        cg_mesh m;
        REQUIRE(contour(&v, (cg_contour_method)meth, 0, 2, &m, NULL));
        cg_report r;
        CHECK(closed_manifold(&m, &r, meth ? "DC torus" : "MC torus"));
        CHECK_EQ(r.euler, 0);
        CHECK_EQ(r.genus, 1);
        double V = 2 * PI * PI * 14 * 25, A = 4 * PI * PI * 14 * 5;
        fprintf(stderr, "   %s torus: volume %.5f area %.5f (relative)\n", meth ? "DC" : "MC", r.volume / V, r.area / A);
        CHECK_NEAR(r.volume / V, 1, 0.02);
        CHECK_NEAR(r.area / A, 1, 0.02);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    cg_volume_free(&v);
}

/* Two spheres 0.3 voxels apart: the gap closes some faces' diagonals. */
static void test_two_spheres(void) {
    cg_volume v;
    double c[8] = {-6.15, 0.05, 0.1, 6, 6.15, 0.05, 0.1, 6}, o[3] = {0, 0, 0};
    REQUIRE(make_level_set(&v, f_two_spheres, c, 1, o, -16, 16, 3));
    for (int meth = 0; meth < 2; meth++) {
        cg_mesh m;
        REQUIRE(contour(&v, (cg_contour_method)meth, 0, 2, &m, NULL));
        cg_report r;
        CHECK(closed_manifold(&m, &r, meth ? "DC two spheres" : "MC two spheres"));
        CHECK(r.components == 1 || r.components == 2);
        CHECK_EQ(r.euler, r.components == 2 ? 4 : 2);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    cg_volume_free(&v);
}

/* Random fields: every configuration and ambiguous face arises; closed,
 * manifold, oriented, and the same output for 1 and 2 threads. */
static void test_noise(void) {
    uint64_t dc_degenerate = 0, dc_dup = 0;
    for (int s = 0; s < 6; s++) {
        cg_volume v;
        REQUIRE(make_noise(&v, 20, s * 5 - 10, 1234567 + 977 * (uint64_t)s));
        for (int meth = 0; meth < 2; meth++) {
            cg_mesh m, m1;
            cg_contour_info info;
            double iso = s & 1 ? 0.25 : 0;
            REQUIRE(contour(&v, (cg_contour_method)meth, iso, 2, &m, &info));
            REQUIRE(contour(&v, (cg_contour_method)meth, iso, 1, &m1, NULL));
            cg_report r;
            char what[64];
            snprintf(what, sizeof what, "%s noise %d", meth ? "DC" : "MC", s);
            /* DC vertices clamped to their cells may meet (at a shared cell
             * corner) and give zero-area triangles: still a manifold */
            CHECK(closed_manifold_if(&m, &r, what, meth == CG_CONTOUR_MC));
            CHECK(info.closed);
            if (meth == CG_CONTOUR_DC) dc_degenerate += r.degenerate_faces, dc_dup += r.duplicate_vertices;
            CHECK(same_mesh(&m, &m1));
            if (s == 0)
                fprintf(stderr, "   %s: %u triangles, %u components, genus %lld, %u extra vertices, %llu crossed cells\n",
                        what, m.nf, r.components, (long long)r.genus, info.extra_vertices,
                        (unsigned long long)info.surface_cells);
            cg_report_free(&r);
            cg_mesh_free(&m);
            cg_mesh_free(&m1);
        }
        cg_volume_free(&v);
    }
    fprintf(stderr, "   DC over 6 random fields: %llu zero-area triangles, %llu vertices sharing a position\n",
            (unsigned long long)dc_degenerate, (unsigned long long)dc_dup);
}

/* A box: MC closed; DC puts a vertex on each corner (within 0.05 voxel). */
static void test_box(void) {
    cg_volume v;
    double c[6] = {0.5, 0.5, 0.5, 8, 6, 5}, o[3] = {0, 0, 0}; /* corners at x.5: inside cells */
    REQUIRE(make_level_set(&v, f_box, c, 1, o, -14, 14, 3));
    for (int meth = 0; meth < 2; meth++) {
        cg_mesh m;
        REQUIRE(contour(&v, (cg_contour_method)meth, 0, 2, &m, NULL));
        cg_report r;
        CHECK(closed_manifold(&m, &r, meth ? "DC box" : "MC box"));
        CHECK_EQ(r.euler, 2);
        double V = 8 * 8 * 6 * 5;
        fprintf(stderr, "   %s box: volume %.5f (relative)\n", meth ? "DC" : "MC", r.volume / V);
        CHECK_NEAR(r.volume / V, 1, meth ? 0.01 : 0.03);
        if (meth == CG_CONTOUR_DC) {
            double worst = 0;
            for (int k = 0; k < 8; k++) {
                double q[3] = {c[0] + (k & 1 ? c[3] : -c[3]), c[1] + (k & 2 ? c[4] : -c[4]),
                               c[2] + (k & 4 ? c[5] : -c[5])};
                double best = 1e30;
                for (uint32_t i = 0; i < m.nv; i++) {
                    double dx = m.pos[3 * i] - q[0], dy = m.pos[3 * i + 1] - q[1], dz = m.pos[3 * i + 2] - q[2];
                    double d = sqrt(dx * dx + dy * dy + dz * dz);
                    if (d < best) best = d;
                }
                if (best > worst) worst = best;
            }
            fprintf(stderr, "   DC box: farthest corner from a vertex %.4g voxel\n", worst);
            CHECK(worst < 0.05);
        }
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    cg_volume_free(&v);
}

/* Surfaces between tiles: an inside tile next to background (no leaf at
 * all) still gives a closed surface: a cube of the tile's size. */
static void test_tiles(void) {
    cg_volume v;
    cg_volume_init(&v, 1, 1.0f, CG_VOL_LEVEL_SET);
    REQUIRE(cg_volume_set_tile(&v, 8, 8, 8, -1.0f) == CG_OK);
    REQUIRE(cg_volume_set_tile(&v, 16, 8, 8, -1.0f) == CG_OK);
    cg_mesh m;
    REQUIRE(contour(&v, CG_CONTOUR_MC, 0, 2, &m, NULL));
    cg_report r;
    CHECK(closed_manifold(&m, &r, "tiles"));
    CHECK_EQ(r.euler, 2);
    CHECK_NEAR(r.volume, 16 * 8 * 8, 16 * 8 * 8 * 0.02); /* the crossing is midway: 16 x 8 x 8 */
    cg_report_free(&r);
    cg_mesh_free(&m);
    /* nothing crosses iso 5: an empty mesh, not an error */
    cg_contour_info info;
    REQUIRE(contour(&v, CG_CONTOUR_MC, 5, 2, &m, &info));
    CHECK_EQ(m.nf, 0);
    CHECK_EQ(info.triangles, 0);
    cg_mesh_free(&m);
    cg_volume_free(&v);
    /* a volume without nodes has no surface, whichever side its background is */
    cg_volume_init(&v, 1, -1.0f, CG_VOL_LEVEL_SET);
    for (int meth = 0; meth < 2; meth++) {
        REQUIRE(contour(&v, (cg_contour_method)meth, 0, 2, &m, &info));
        CHECK_EQ(m.nf, 0);
        CHECK_EQ(m.nv, 0);
        CHECK_EQ(info.blocks, 0);
        cg_mesh_free(&m);
    }
    cg_volume_free(&v);
}

static void test_adaptivity(void) {
    cg_volume v;
    double c[4] = {0.3, -0.2, 0.1, 12}, o[3] = {0, 0, 0};
    REQUIRE(make_level_set(&v, f_sphere, c, 1, o, -16, 16, 3));
    cg_contour_options opt;
    memset(&opt, 0, sizeof opt);
    opt.adaptivity = 0.2;
    cg_mesh m;
    cg_mesh_init(&m);
    cg_contour_info info;
    cg_error err = {0};
    REQUIRE(cg_volume_contour(&v, &opt, &m, &info, &err) == CG_OK);
    cg_report r;
    CHECK(closed_manifold(&m, &r, "adaptive"));
    fprintf(stderr, "   adaptivity 0.2: %u -> %u triangles (simplified %d)\n", info.triangles_before, m.nf,
            info.simplified);
    CHECK(info.simplified);
    CHECK(m.nf < info.triangles_before);
    CHECK_NEAR(r.volume / (4.0 / 3.0 * PI * 1728), 1, 0.03);
    cg_report_free(&r);
    cg_mesh_free(&m);
    /* bad options are refused */
    opt.adaptivity = -1;
    CHECK(cg_volume_contour(&v, &opt, &m, NULL, &err) == CG_ERR_INVALID);
    opt.adaptivity = 0;
    opt.method = (cg_contour_method)7;
    CHECK(cg_volume_contour(&v, &opt, &m, NULL, &err) == CG_ERR_INVALID);
    cg_volume_free(&v);
}

int main(void) {
    RUN(test_mc_sphere);
    RUN(test_mc_world);
    RUN(test_mc_torus);
    RUN(test_two_spheres);
    RUN(test_noise);
    RUN(test_box);
    RUN(test_tiles);
    RUN(test_dc_sphere);
    RUN(test_adaptivity);
    return TEST_RESULT();
}
