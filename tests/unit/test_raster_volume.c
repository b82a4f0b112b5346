/* test_raster_volume.c - volumes and SDFs sphere-traced in the rasterizer
 * (cg_scene_volume, lib/render/raster_volume.c): silhouette area and
 * depth of a level-set sphere against the analytic ones, orthographic and
 * perspective; the same sphere as a mesh gives nearly the same picture;
 * meshes and volumes occlude each other per sample. */
#include "cg_geom.h"
#include "cg_raster.h"
#include "cg_sdf.h"
#include "cg_volume.h"
#include "test.h"
#include "test_sphere.h"

#include <stdlib.h>
#include <string.h>

/* A level-set sphere of radius r at c: exact distances on a band of
 * band voxels each side, the rest flood-filled to +-background. */
static void make_vol_sphere(cg_volume *v, double r, const double c[3], double voxel, double band) {
    cg_volume_init(v, voxel, (float)(band * voxel), CG_VOL_LEVEL_SET);
    int lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = (int)floor((c[a] - r) / voxel - band - 1);
        hi[a] = (int)ceil((c[a] + r) / voxel + band + 1);
    }
    for (int i = lo[0]; i <= hi[0]; i++)
        for (int j = lo[1]; j <= hi[1]; j++)
            for (int k = lo[2]; k <= hi[2]; k++) {
                double x = i * voxel - c[0], y = j * voxel - c[1], z = k * voxel - c[2];
                double d = sqrt(x * x + y * y + z * z) - r;
                if (fabs(d) < band * voxel) cg_volume_set(v, i, j, k, (float)d, 1);
            }
    cg_volume_signed_flood_fill(v);
}

/* An axis-aligned box mesh [lo, hi], outward CCW. */
static void make_box(cg_mesh *m, const double lo[3], const double hi[3]) {
    static const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, 8, 0, 12, 36, 0, &err) != CG_OK) return;
    for (int k = 0; k < 8; k++) {
        m->pos[3 * k] = (float)(k & 4 ? hi[0] : lo[0]);
        m->pos[3 * k + 1] = (float)(k & 2 ? hi[1] : lo[1]);
        m->pos[3 * k + 2] = (float)(k & 1 ? hi[2] : lo[2]);
    }
    uint32_t *c = m->corners;
    for (int f = 0; f < 6; f++) {
        *c++ = q[f][0], *c++ = q[f][1], *c++ = q[f][2];
        *c++ = q[f][0], *c++ = q[f][2], *c++ = q[f][3];
    }
}

static cg_camera front_camera(int ortho, double W, double H) {
    double ctr[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, up[3] = {0, 1, 0};
    return cg_camera_fit_sphere(ctr, 1.0, dir, up, 0, W / H, ortho);
}

static double coverage(const cg_image *img) {
    double a = 0;
    for (int i = 0; i < img->width * img->height; i++) a += img->alpha[i] / 255.0;
    return a;
}

static cg_result render(const cg_mesh *m, const cg_scene_volume *vols, uint32_t nv, const cg_camera *cam, int W,
                        int H, const cg_render_options *base, cg_image *img) {
    cg_scene s;
    memset(&s, 0, sizeof s);
    if (m) cg_scene_from_mesh(&s, m);
    s.volumes = vols, s.nvolumes = nv;
    cg_render_options o = base ? *base : (cg_render_options){0};
    o.width = W, o.height = H;
    memset(img, 0, sizeof *img);
    img->want_depth = 1;
    cg_error err = {0};
    cg_result r = cg_render(&s, cam, &o, img, &err);
    if (r != CG_OK) fprintf(stderr, "render: %s\n", err.msg);
    return r;
}

/* Radius in pixels of a unit sphere at the centre of the framing camera. */
static double sphere_px(const cg_camera *cam, int W) {
    if (cam->ortho) return W / 2.0 * cam->proj.m[0];
    double dist = -cam->view.m[14]; /* the eye looks at the origin down -z */
    double s = 1.0 / dist, ta = s / sqrt(1 - s * s);
    return W / 2.0 * ta * cam->proj.m[0];
}

static void test_sphere_area_depth(void) {
    const int W = 256, H = 256;
    double c0[3] = {0, 0, 0};
    cg_volume v;
    make_vol_sphere(&v, 1.0, c0, 1.0 / 32, 3);
    cg_scene_volume sv = {.volume = &v};
    for (int ortho = 1; ortho >= 0; ortho--) {
        cg_camera cam = front_camera(ortho, W, H);
        cg_image img;
        REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &img) == CG_OK);
        double rp = sphere_px(&cam, W), want = M_PI * rp * rp, got = coverage(&img);
        fprintf(stderr, "  %s: area %.1f px, analytic %.1f (%.3f%%)\n", ortho ? "ortho" : "persp", got, want,
                100 * (got - want) / want);
        CHECK(fabs(got - want) < 0.02 * want);
        /* centre pixel: the nearest of its samples, a hair off the axis */
        double dist = -cam.view.m[14];
        float d = img.depth[(size_t)(H / 2) * W + W / 2];
        fprintf(stderr, "  %s: centre depth %.5f, analytic %.5f\n", ortho ? "ortho" : "persp", d, dist - 1.0);
        CHECK_NEAR(d, dist - 1.0, 2e-3);
        CHECK(!isfinite(img.depth[0])); /* a corner: background */
        cg_image_free(&img);
    }
    cg_volume_free(&v);
}

/* The same sphere as a mesh and as a volume: nearly the same picture, and
 * both in one scene composite to it as well. */
static void test_mesh_matches_volume(void) {
    const int W = 200, H = 160;
    double c0[3] = {0, 0, 0};
    cg_volume v;
    make_vol_sphere(&v, 1.0, c0, 1.0 / 32, 3);
    cg_mesh m;
    make_sphere(&m, 192, 96, 1.0f);
    cg_error err = {0};
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    cg_scene_volume sv = {.volume = &v};
    for (int ortho = 0; ortho <= 1; ortho++) {
        cg_camera cam = front_camera(ortho, W, H);
        cg_image a, b, ab;
        REQUIRE(render(&m, NULL, 0, &cam, W, H, NULL, &a) == CG_OK);
        REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &b) == CG_OK);
        REQUIRE(render(&m, &sv, 1, &cam, W, H, NULL, &ab) == CG_OK);
        double dab = 0, dc = 0, dz = 0;
        int nz = 0, n = W * H;
        for (int i = 0; i < 3 * n; i++) dab += abs(a.rgb[i] - b.rgb[i]), dc += abs(a.rgb[i] - ab.rgb[i]);
        for (int i = 0; i < n; i++)
            if (isfinite(a.depth[i]) && isfinite(b.depth[i])) dz = fmax(dz, fabs(a.depth[i] - b.depth[i])), nz++;
        dab /= 3 * n, dc /= 3 * n;
        fprintf(stderr, "  %s: mean |mesh - volume| %.3f, |mesh - both| %.3f, max depth diff %.5f over %d px\n",
                ortho ? "ortho" : "persp", dab, dc, dz, nz);
        CHECK(dab < 1.0);
        CHECK(dc < 1.0);
        CHECK(dz < 0.01);
        cg_image_free(&a), cg_image_free(&b), cg_image_free(&ab);
    }
    cg_mesh_free(&m);
    cg_volume_free(&v);
}

/* A mesh box in front of the volume sphere hides it; behind, it is hidden.
 * The volume is red, the mesh the default grey-blue. */
static void test_occlusion(void) {
    const int W = 128, H = 128;
    double c0[3] = {0, 0, 0};
    cg_volume v;
    make_vol_sphere(&v, 1.0, c0, 1.0 / 24, 3);
    cg_scene_volume sv = {.volume = &v, .color = {0.9f, 0.1f, 0.1f}};
    cg_camera cam = front_camera(0, W, H);
    cam.proj = cg_mat4_perspective(30 * M_PI / 180, 1, 0.5, 10); /* the framing's near plane cuts the box */
    double dist = -cam.view.m[14];
    size_t mid = (size_t)(H / 2) * W + W / 2;
    for (int front = 1; front >= 0; front--) {
        double z = front ? 1.2 : -1.5, lo[3] = {-0.3, -0.3, z - 0.1}, hi[3] = {0.3, 0.3, z + 0.1};
        cg_mesh box;
        make_box(&box, lo, hi);
        cg_image both, vol, msh;
        REQUIRE(render(&box, &sv, 1, &cam, W, H, NULL, &both) == CG_OK);
        REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &vol) == CG_OK);
        REQUIRE(render(&box, NULL, 0, &cam, W, H, NULL, &msh) == CG_OK);
        const cg_image *want = front ? &msh : &vol;
        double wz = front ? dist - (z + 0.1) : dist - 1.0;
        fprintf(stderr, "  box %s: centre rgb %d %d %d (want %d %d %d), depth %.4f (want %.4f)\n",
                front ? "in front" : "behind", both.rgb[3 * mid], both.rgb[3 * mid + 1], both.rgb[3 * mid + 2],
                want->rgb[3 * mid], want->rgb[3 * mid + 1], want->rgb[3 * mid + 2], both.depth[mid], wz);
        CHECK(!memcmp(both.rgb + 3 * mid, want->rgb + 3 * mid, 3));
        CHECK_NEAR(both.depth[mid], wz, 2e-3);
        /* the box's whole footprint: the nearer surface's pixels exactly */
        int bad = 0;
        for (int i = 0; i < W * H; i++)
            if (msh.alpha[i] == 255 && memcmp(both.rgb + 3 * i, want->rgb + 3 * i, 3)) bad++;
        CHECK_EQ(bad, 0);
        /* with overlays (the whole-image buffers) the same */
        cg_render_options wo = {0};
        wo.wireframe = 1;
        cg_image wf;
        REQUIRE(render(&box, &sv, 1, &cam, W, H, &wo, &wf) == CG_OK);
        CHECK_NEAR(wf.depth[mid], wz, 2e-3);
        CHECK(fabs(coverage(&wf) - coverage(&both)) < 1);
        cg_image_free(&wf);
        cg_image_free(&both), cg_image_free(&vol), cg_image_free(&msh);
        cg_mesh_free(&box);
    }
    cg_volume_free(&v);
}

/* An analytic sphere (cg_sdf) traced directly: same area and depth. */
static void test_sdf(void) {
    const int W = 200, H = 200;
    cg_sdf s;
    cg_sdf_init(&s);
    int32_t root = cg_sdf_sphere(&s, 1.0);
    cg_error err = {0};
    REQUIRE(cg_sdf_finish(&s, root, &err) == CG_OK);
    cg_scene_volume sv = {.sdf = &s};
    cg_camera cam = front_camera(0, W, H);
    cg_image img;
    REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &img) == CG_OK);
    double rp = sphere_px(&cam, W), want = M_PI * rp * rp, got = coverage(&img);
    fprintf(stderr, "  sdf: area %.1f, analytic %.1f\n", got, want);
    CHECK(fabs(got - want) < 0.01 * want);
    CHECK_NEAR(img.depth[(size_t)(H / 2) * W + W / 2], -cam.view.m[14] - 1.0, 1e-3);
    cg_image_free(&img);
    /* an unbounded field without a box is refused */
    double n[3] = {0, 1, 0};
    root = cg_sdf_plane(&s, n, 0);
    REQUIRE(cg_sdf_finish(&s, root, &err) == CG_OK);
    cg_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.volumes = &sv, sc.nvolumes = 1;
    memset(&img, 0, sizeof img);
    CHECK(cg_render(&sc, &cam, NULL, &img, &err) == CG_ERR_INVALID);
    cg_sdf_free(&s);
}

/* A fog volume (a solid ball of density 1) is drawn at half its maximum;
 * the camera inside a level set sees its inside (back faces). */
static void test_fog_and_inside(void) {
    const int W = 128, H = 128;
    cg_volume v;
    cg_volume_init(&v, 1.0 / 16, 0, CG_VOL_FOG);
    for (int i = -20; i <= 20; i++)
        for (int j = -20; j <= 20; j++)
            for (int k = -20; k <= 20; k++) {
                double r = sqrt((double)(i * i + j * j + k * k)) / 16;
                float d = (float)fmin(1, fmax(0, (1.0 - r) * 8 + 0.5)); /* 0.5 at r = 1 */
                if (d > 0) cg_volume_set(&v, i, j, k, d, 1);
            }
    cg_scene_volume sv = {.volume = &v};
    cg_camera cam = front_camera(1, W, H);
    cg_image img;
    REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &img) == CG_OK);
    double rp = sphere_px(&cam, W), want = M_PI * rp * rp, got = coverage(&img);
    fprintf(stderr, "  fog: area %.1f, analytic %.1f\n", got, want);
    CHECK(fabs(got - want) < 0.03 * want);
    cg_image_free(&img);
    cg_volume_free(&v);

    double c0[3] = {0, 0, 0};
    make_vol_sphere(&v, 1.0, c0, 1.0 / 16, 3);
    double e[3] = {0, 0, 0.2}, t[3] = {0, 0, -1}, up[3] = {0, 1, 0};
    cam.view = cg_mat4_lookat(e, t, up);
    cam.proj = cg_mat4_perspective(60 * M_PI / 180, 1, 0.01, 10);
    cam.ortho = 0;
    REQUIRE(render(NULL, &sv, 1, &cam, W, H, NULL, &img) == CG_OK);
    CHECK(coverage(&img) > 0.999 * W * H);
    CHECK_NEAR(img.depth[(size_t)(H / 2) * W + W / 2], 1.2, 3e-3);
    cg_image_free(&img);
    cg_volume_free(&v);
}

int main(void) {
    RUN(test_sphere_area_depth);
    RUN(test_mesh_matches_volume);
    RUN(test_occlusion);
    RUN(test_sdf);
    RUN(test_fog_and_inside);
    return TEST_RESULT();
}
