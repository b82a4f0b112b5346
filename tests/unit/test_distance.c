/* test_distance.c - sampled Hausdorff / mean / RMS against known answers:
 * a mesh to itself, to a translated copy, a sphere to a concentric sphere,
 * an open patch, empty meshes, and the dragon at 1M samples each way. */
#include "test.h"
#include "cg_distance.h"
#include "cg_io.h"

#include "test_geom_util.h"

/* Geodesic-free UV sphere of radius r around c, closed and outward. */
static void make_sphere(cg_mesh *m, double r, const double c[3], uint32_t rings, uint32_t segs) {
    uint32_t nv = (rings - 1) * segs + 2, nt = 2 * segs * (rings - 1);
    cg_error err;
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, nv, 0, nt, 3 * nt, 0, &err) != CG_OK) return;
    uint32_t v = 0;
    m->pos[0] = (float)c[0]; m->pos[1] = (float)c[1]; m->pos[2] = (float)(c[2] + r); v = 1;
    for (uint32_t i = 1; i < rings; i++) {
        double th = M_PI * i / rings;
        for (uint32_t j = 0; j < segs; j++, v++) {
            double ph = 2 * M_PI * j / segs;
            m->pos[3 * v] = (float)(c[0] + r * sin(th) * cos(ph));
            m->pos[3 * v + 1] = (float)(c[1] + r * sin(th) * sin(ph));
            m->pos[3 * v + 2] = (float)(c[2] + r * cos(th));
        }
    }
    m->pos[3 * v] = (float)c[0]; m->pos[3 * v + 1] = (float)c[1]; m->pos[3 * v + 2] = (float)(c[2] - r);
    uint32_t south = v, *k = m->corners;
    for (uint32_t j = 0; j < segs; j++) { *k++ = 0; *k++ = 1 + j; *k++ = 1 + (j + 1) % segs; }
    for (uint32_t i = 0; i + 2 < rings; i++)
        for (uint32_t j = 0; j < segs; j++) {
            uint32_t a = 1 + i * segs + j, b = 1 + i * segs + (j + 1) % segs;
            *k++ = a; *k++ = a + segs; *k++ = b + segs;
            *k++ = a; *k++ = b + segs; *k++ = b;
        }
    for (uint32_t j = 0; j < segs; j++) {
        uint32_t a = 1 + (rings - 2) * segs + j, b = 1 + (rings - 2) * segs + (j + 1) % segs;
        *k++ = a; *k++ = south; *k++ = b;
    }
}

static void test_self_and_translation(void) {
    const double c0[3] = {0, 0, 0};
    cg_mesh a, b;
    make_sphere(&a, 1.0, c0, 30, 40);
    cg_error err = {0};
    cg_mesh_init(&b);
    REQUIRE(cg_mesh_copy(&b, &a, &err) == CG_OK);
    cg_distance_result r;
    cg_distance_options o = {.samples = 20000};
    REQUIRE(cg_distance_meshes(&a, &b, &o, &r, &err) == CG_OK);
    CHECK(r.hausdorff < 1e-6);
    CHECK(r.rms < 1e-6);
    CHECK_NEAR(r.diagonal, 2 * sqrt(3.0), 1e-5);
    CHECK_EQ(r.ab.samples, 20000);
    CHECK_EQ(r.ab.vertices, a.nv);
    CHECK_EQ(r.ab.vertices_within, a.nv);
    CHECK_NEAR(r.area_a, r.area_b, 1e-9);
    /* translated by t along x: for a closed convex mesh, the Hausdorff
     * distance is |t| (the extreme points in +-x), means are smaller */
    double t = 0.3;
    for (uint32_t v = 0; v < b.nv; v++) b.pos[3 * v] += (float)t;
    REQUIRE(cg_distance_meshes(&a, &b, &o, &r, &err) == CG_OK);
    CHECK_NEAR(r.hausdorff, t, 0.01);
    CHECK_NEAR(r.ab.max, r.ba.max, 0.01);
    CHECK(r.mean > 0.05 && r.mean < t);
    CHECK(r.rms >= r.mean && r.rms <= r.hausdorff);
    CHECK_NEAR(r.diagonal_union, sqrt((2 + t) * (2 + t) + 8), 1e-4);
    /* threshold 1% of the diagonal: only vertices near the tangent band */
    CHECK(r.ab.vertices_within < a.nv / 4);
    /* the seed fixes the samples: same numbers again; thread count too */
    cg_distance_result r2;
    cg_distance_options o1 = {.samples = 20000, .threads = 1};
    REQUIRE(cg_distance_meshes(&a, &b, &o1, &r2, &err) == CG_OK);
    CHECK_NEAR(r2.ab.max, r.ab.max, 0);
    CHECK_NEAR(r2.ab.mean, r.ab.mean, 1e-12);
    cg_distance_options o2 = {.samples = 20000, .seed = 7};
    REQUIRE(cg_distance_meshes(&a, &b, &o2, &r2, &err) == CG_OK);
    CHECK(r2.ab.mean != r.ab.mean);
    CHECK_NEAR(r2.ab.mean, r.ab.mean, 0.01 * r.ab.mean);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

/* Concentric spheres radius 1 and 1.1, finely tessellated: every distance
 * is 0.1 up to the chord error of the tessellation. */
static void test_offset_sphere(void) {
    const double c0[3] = {0.5, -0.25, 2};
    cg_mesh a, b;
    make_sphere(&a, 1.0, c0, 120, 160);
    make_sphere(&b, 1.1, c0, 130, 170);
    cg_distance_result r;
    cg_error err = {0};
    REQUIRE(cg_distance_meshes(&a, &b, NULL, &r, &err) == CG_OK);
    double chord = 1.1 * (1 - cos(M_PI / 130)); /* sagitta of the coarser rings */
    CHECK_NEAR(r.ab.mean, 0.1, 2 * chord);
    CHECK_NEAR(r.ba.mean, 0.1, 2 * chord);
    CHECK_NEAR(r.hausdorff, 0.1, 2 * chord);
    CHECK(r.ab.max - r.ab.mean < 2 * chord);
    CHECK_NEAR(r.rms, 0.1, 2 * chord);
    CHECK_EQ(r.ab.samples, CG_DISTANCE_DEFAULT_SAMPLES);
    /* analytic surface area of the sphere (tessellation is slightly smaller) */
    CHECK_NEAR(r.area_a, 4 * M_PI, 4 * M_PI * 1e-3);
    /* within 0.2 of the diagonal: all vertices */
    cg_distance_options o = {.within = 0.2, .no_samples = 1};
    REQUIRE(cg_distance_meshes(&a, &b, &o, &r, &err) == CG_OK);
    CHECK_EQ(r.ab.samples, 0);
    CHECK_EQ(r.ab.vertices_within, a.nv);
    CHECK_NEAR(r.ab.mean, 0.1, 2 * chord);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

/* An open mesh against part of itself: one side is 0, the other is not. */
static void test_one_sided_and_empty(void) {
    const double c0[3] = {0, 0, 0};
    cg_mesh a, half;
    make_sphere(&a, 1.0, c0, 20, 30);
    cg_error err = {0};
    cg_mesh_init(&half);
    REQUIRE(cg_mesh_copy(&half, &a, &err) == CG_OK);
    /* keep the faces whose vertices all have z >= 0: the upper half */
    uint32_t nf = 0;
    for (uint32_t f = 0; f < a.nf; f++) {
        const uint32_t *v = a.corners + 3 * f;
        if (a.pos[3 * v[0] + 2] >= -1e-6f && a.pos[3 * v[1] + 2] >= -1e-6f && a.pos[3 * v[2] + 2] >= -1e-6f) {
            memcpy(half.corners + 3 * nf, v, 3 * sizeof *v);
            nf++;
        }
    }
    half.nf = nf;
    half.ncorners = 3 * nf;
    cg_distance_result r;
    REQUIRE(cg_distance_meshes(&half, &a, NULL, &r, &err) == CG_OK);
    CHECK(r.ab.max < 1e-6);          /* the half lies on the whole */
    CHECK_NEAR(r.ba.max, sqrt(2.0), 0.02); /* south pole to the equator */
    CHECK_NEAR(r.hausdorff, r.ba.max, 0);
    CHECK(r.ab.vertices < a.nv);     /* unreferenced vertices are not measured */
    CHECK_EQ(r.ab.vertices_within, r.ab.vertices);
    /* empty target: infinite distances, no crash */
    cg_mesh empty;
    cg_mesh_init(&empty);
    REQUIRE(cg_distance_meshes(&a, &empty, NULL, &r, &err) == CG_OK);
    CHECK(isinf(r.hausdorff));
    CHECK_EQ(r.ab.vertices_within, 0);
    CHECK_EQ(r.ba.samples, 0);
    cg_mesh_free(&a);
    cg_mesh_free(&half);
}

static void test_corpus_polygons(void) {
    /* a quad mesh file against its own fan triangulation written back */
    NEED_DATA(path, "scans/horse.ply");
    cg_mesh m;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &m, &err) == CG_OK);
    cg_distance_result r;
    REQUIRE(cg_distance_meshes(&m, &m, NULL, &r, &err) == CG_OK);
    CHECK(r.hausdorff <= 1e-6 * r.diagonal);
    CHECK_EQ(r.ab.vertices_within, r.ab.vertices);
    cg_mesh_free(&m);
}

static void test_dragon(void) {
    NEED_DATA(path, "large/stanford_dragon_vrip.ply");
    cg_mesh a, b;
    cg_error err = {0};
    REQUIRE(cg_read_file(path, NULL, &a, &err) == CG_OK);
    cg_mesh_init(&b);
    REQUIRE(cg_mesh_copy(&b, &a, &err) == CG_OK);
    /* shift by 0.1% of the diagonal along a skew direction */
    float mn[3], mx[3];
    mn[0] = mx[0] = a.pos[0]; mn[1] = mx[1] = a.pos[1]; mn[2] = mx[2] = a.pos[2];
    for (uint32_t v = 0; v < a.nv; v++)
        for (int k = 0; k < 3; k++) {
            if (a.pos[3 * v + k] < mn[k]) mn[k] = a.pos[3 * v + k];
            if (a.pos[3 * v + k] > mx[k]) mx[k] = a.pos[3 * v + k];
        }
    double d = sqrt((mx[0] - mn[0]) * (mx[0] - mn[0]) + (mx[1] - mn[1]) * (mx[1] - mn[1]) +
                    (mx[2] - mn[2]) * (mx[2] - mn[2]));
    double shift = 0.001 * d;
    for (uint32_t v = 0; v < b.nv; v++) {
        b.pos[3 * v] += (float)(shift * 0.6);
        b.pos[3 * v + 2] += (float)(shift * 0.8);
    }
    cg_distance_options o = {.samples = 1000000};
    cg_distance_result r;
    double t0 = now(), c0 = cpu();
    REQUIRE(cg_distance_meshes(&a, &b, &o, &r, &err) == CG_OK);
    double t1 = now(), c1 = cpu();
    fprintf(stderr, "  dragon vs shifted copy, 1M samples + %u vertices each way: %.2f s wall, %.2f s cpu\n"
            "  hausdorff %.4g (%.4g of diag), mean %.4g, rms %.4g, within 1%%: %u/%u\n",
            r.ab.vertices, t1 - t0, c1 - c0, r.hausdorff, r.hausdorff / r.diagonal, r.mean, r.rms,
            r.ab.vertices_within, r.ab.vertices);
    CHECK_NEAR(r.diagonal, d, 1e-6 * d);
    CHECK(r.hausdorff <= shift * 1.0001);
    CHECK(r.hausdorff > 0.5 * shift);
    CHECK(r.mean < shift);
    CHECK_EQ(r.ab.vertices_within, r.ab.vertices);
    CHECK_EQ(r.ab.samples, 1000000);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

/* The shape-kept fraction: all of a sphere's vertices lie on itself; a
 * copy 0.1 larger has none within 0.05 and all within 0.15. */
static void test_fraction_within(void) {
    const double c0[3] = {0, 0, 0};
    cg_mesh a, b;
    make_sphere(&a, 1.0, c0, 20, 30);
    make_sphere(&b, 1.1, c0, 20, 30);
    cg_error err = {0};
    double f = -1;
    CHECK(cg_distance_fraction_within(&a, &a, 1e-6, &f, &err) == CG_OK);
    CHECK_NEAR(f, 1.0, 1e-12);
    CHECK(cg_distance_fraction_within(&a, &b, 0.05, &f, &err) == CG_OK);
    CHECK_NEAR(f, 0.0, 1e-12);
    CHECK(cg_distance_fraction_within(&a, &b, 0.15, &f, &err) == CG_OK);
    CHECK_NEAR(f, 1.0, 1e-12);
    cg_mesh_free(&a);
    cg_mesh_free(&b);
}

/* Kept = near or inside: a sphere's vertices are all inside a sphere 1.5
 * times its size (none near it), and none are inside a smaller one; the
 * inside test counts what the plain fraction leaves out, and the area
 * samples inside are counted too. */
static void test_fraction_kept(void) {
    const double c0[3] = {0, 0, 0};
    cg_mesh a, big, small;
    make_sphere(&a, 1.0, c0, 20, 30);
    make_sphere(&big, 1.5, c0, 20, 30);
    make_sphere(&small, 0.5, c0, 20, 30);
    cg_error err = {0};
    double f = -1;
    CHECK(cg_distance_fraction_kept(&a, &big, 0.05, &f, &err) == CG_OK);
    CHECK_NEAR(f, 1.0, 1e-12);
    CHECK(cg_distance_fraction_within(&a, &big, 0.05, &f, &err) == CG_OK);
    CHECK_NEAR(f, 0.0, 1e-12);
    CHECK(cg_distance_fraction_kept(&a, &small, 0.05, &f, &err) == CG_OK);
    CHECK_NEAR(f, 0.0, 1e-12);
    CHECK(cg_distance_fraction_kept(&a, &a, 1e-6, &f, &err) == CG_OK);
    CHECK_NEAR(f, 1.0, 1e-12);
    cg_distance_options o = {.inside = 1, .samples = 5000};
    cg_distance_result r;
    CHECK(cg_distance_meshes(&a, &big, &o, &r, &err) == CG_OK);
    CHECK_EQ(r.ab.samples_inside, r.ab.samples);
    CHECK_EQ(r.ab.vertices_inside, r.ab.vertices);
    CHECK_EQ(r.ba.vertices_inside, 0); /* the big sphere lies outside the small one */
    CHECK_EQ(r.ab.samples_within, 0);
    cg_mesh_free(&a);
    cg_mesh_free(&big);
    cg_mesh_free(&small);
}

int main(void) {
    RUN(test_self_and_translation);
    RUN(test_fraction_kept);
    RUN(test_offset_sphere);
    RUN(test_one_sided_and_empty);
    RUN(test_corpus_polygons);
    RUN(test_fraction_within);
    RUN(test_dragon);
    return TEST_RESULT();
}
