/* test_raster.c - the shared rasterizer: fill rule, z-buffer, clipping,
 * cracks, camera framing, overlays, and golden images. */
#include "cg_io.h"
#include "cg_png.h"
#include "cg_raster.h"
#include "cg_raster_internal.h"
#include "cg_geom.h"
#include "cg_bvh.h"
#include "test.h"
#include "test_sphere.h"

#include <stdint.h>


static cg_camera look(double ex, double ey, double ez, double tx, double ty, double tz, double fov_deg,
                      double aspect, double n, double f) {
    double e[3] = {ex, ey, ez}, t[3] = {tx, ty, tz}, up[3] = {0, 1, 0};
    cg_camera c;
    c.view = cg_mat4_lookat(e, t, up);
    c.proj = cg_mat4_perspective(fov_deg * M_PI / 180, aspect, n, f);
    c.ortho = 0;
    return c;
}

static void test_fill_rule(void) {
    /* A fan of triangles around an off-grid centre covering a square, plus a
     * grid of quads split along both diagonals: every sample inside is
     * covered exactly once, whatever the edge positions. */
    enum { W = 64, H = 64, N = 24 };
    float xy[2 * (N + 1 + 4)];
    uint32_t tris[3 * N];
    xy[0] = 31.37f, xy[1] = 29.81f;
    for (int k = 0; k < N; k++) {
        double a = 2 * M_PI * k / N;
        xy[2 + 2 * k] = (float)(32 + 30 * cos(a)), xy[3 + 2 * k] = (float)(32 + 30 * sin(a));
        tris[3 * k] = 0, tris[3 * k + 1] = 1 + k, tris[3 * k + 2] = 1 + (k + 1) % N;
    }
    uint8_t cnt[W * H];
    cg_error err = {0};
    REQUIRE(cg_raster_coverage(xy, N + 1, tris, N, W, H, cnt, &err) == CG_OK);
    int inside = 0, once = 0, twice = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double dx = i + 0.5 - 32, dy = j + 0.5 - 32;
            twice += cnt[j * W + i] > 1;
            if (dx * dx + dy * dy < 29.5 * 29.5) inside++, once += cnt[j * W + i] == 1;
        }
    CHECK(inside > 2500);
    CHECK_EQ(once, inside); /* inside the inscribed circle: covered exactly once */
    CHECK_EQ(twice, 0);

    /* Edges exactly through sample centres (x = 10.5) and axis-aligned shared
     * edges: a 2x2 grid of quads with vertices at sample centres. */
    float g[2 * 9];
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) g[2 * (j * 3 + i)] = 4.5f + 10 * i, g[2 * (j * 3 + i) + 1] = 4.5f + 10 * j;
    uint32_t q[3 * 8];
    int t = 0;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            uint32_t a = j * 3 + i, b = a + 1, c = a + 4, d = a + 3;
            if ((i + j) & 1) { q[t++] = a, q[t++] = b, q[t++] = c, q[t++] = a, q[t++] = c, q[t++] = d; }
            else { q[t++] = a, q[t++] = b, q[t++] = d, q[t++] = b, q[t++] = c, q[t++] = d; }
        }
    REQUIRE(cg_raster_coverage(g, 9, q, 8, W, H, cnt, &err) == CG_OK);
    int covered = 0;
    twice = 0;
    for (int i = 0; i < W * H; i++) twice += cnt[i] > 1, covered += cnt[i] > 0;
    CHECK_EQ(twice, 0);
    /* Square [4.5, 24.5]^2: samples 4..23 in each axis on the left/bottom
     * edges (top-left rule: left edges in, the bottom edge out, ...). */
    CHECK_EQ(covered, 20 * 20);
    /* A reversed winding covers the same samples. */
    for (int k = 0; k < 8; k++) {
        uint32_t tmp = q[3 * k + 1];
        q[3 * k + 1] = q[3 * k + 2], q[3 * k + 2] = tmp;
    }
    REQUIRE(cg_raster_coverage(g, 9, q, 8, W, H, cnt, &err) == CG_OK);
    twice = covered = 0;
    for (int i = 0; i < W * H; i++) twice += cnt[i] > 1, covered += cnt[i] > 0;
    CHECK_EQ(twice, 0);
    CHECK_EQ(covered, 20 * 20);
}

static void test_interpenetrating(void) {
    /* Red triangle tilted in depth crossing a green one at x = 0: left of
     * the crossing green is nearer, right of it red is. */
    float pos[] = {-1, -1, 0, 1, -1, 0, 0, 1, 0,            /* green, z = 0 */
                   -1, -1, -0.5f, 1, -1, 0.5f, 0, 1, 0};     /* red, z = x / 2 */
    float col[] = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    uint32_t tri[] = {0, 1, 2, 3, 4, 5};
    cg_scene s = {.pos = pos, .nv = 6, .col = col, .corners = tri, .nf = 2};
    cg_camera cam = look(0, 0, 4, 0, 0, 0, 40, 1, 1, 10);
    cg_render_options o = {.width = 64, .height = 64, .samples = 1, .nlights = 1,
                           .lights = {{{0, 0, 1}, {0, 0, 0}}}, .ambient = {1, 1, 1}};
    cg_image img = {0};
    cg_error err = {0};
    REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
    int left_green = 0, right_red = 0, nl = 0, nr = 0;
    for (int y = 20; y < 50; y++)
        for (int x = 0; x < 64; x++) {
            const uint8_t *p = img.rgb + 3 * (y * 64 + x);
            if (img.alpha[y * 64 + x] != 255) continue;
            if (x < 29) nl++, left_green += p[1] > 200 && p[0] < 80;
            if (x > 35) nr++, right_red += p[0] > 200 && p[1] < 80;
        }
    CHECK(nl > 50 && nr > 50);
    CHECK_EQ(left_green, nl);
    CHECK_EQ(right_red, nr);
    cg_image_free(&img);
}

static void test_near_plane(void) {
    /* A floor from behind the camera to far ahead: it crosses the near
     * plane and the side planes; clipped, it must fill the lower half
     * exactly, with no stray pixels above the horizon. */
    float pos[] = {-100, -1, 50, 100, -1, 50, 100, -1, -100, -100, -1, -100};
    uint32_t quad[] = {0, 1, 2, 0, 2, 3};
    cg_scene s = {.pos = pos, .nv = 4, .corners = quad, .nf = 2};
    cg_camera cam = look(0, 0, 0, 0, 0, -1, 60, 1, 0.1, 1000);
    cg_render_options o = {.width = 64, .height = 64, .samples = 2};
    cg_image img = {0};
    cg_error err = {0};
    REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
    CHECK(img.tris_clipped >= 2);
    int bottom_full = 1, top_empty = 1, shaded_ok = 1;
    /* Horizon of the infinite plane is the middle row; the far edge at
     * z = -100 lies just below it. */
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) {
            uint8_t a = img.alpha[y * 64 + x];
            if (y < 31 && a != 0) top_empty = 0;
            if (y >= 34 && a != 255) bottom_full = 0;
            if (y >= 34) { /* lit, smooth: no NaN black holes */
                const uint8_t *p = img.rgb + 3 * (y * 64 + x);
                if (p[0] + p[1] + p[2] < 30) shaded_ok = 0;
            }
        }
    CHECK(bottom_full);
    CHECK(top_empty);
    CHECK(shaded_ok);
    cg_image_free(&img);
}

static void test_no_cracks_inside(void) {
    /* From the centre of a closed sphere every pixel sees the surface. */
    cg_mesh m;
    make_sphere(&m, 61, 37, 1.0f);
    REQUIRE(m.pos != NULL);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    for (int samples = 1; samples <= 3; samples++) {
        cg_camera cam = look(0.013, -0.021, 0.007, 0.3, 0.2, -1, 90, 1.25, 0.01, 10);
        cg_render_options o = {.width = 160, .height = 128, .samples = samples};
        cg_image img = {0};
        cg_error err = {0};
        REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
        int bg = 0;
        for (int i = 0; i < 160 * 128; i++) bg += img.alpha[i] != 255;
        CHECK_EQ(bg, 0);
        cg_image_free(&img);
        /* And culled from outside: back faces dropped, still no hole. */
        double c[3] = {0, 0, 0}, dir[3] = {0.3, 0.4, 1}, up[3] = {0, 1, 0};
        cam = cg_camera_fit_sphere(c, 1.0, dir, up, 0, 1, 0);
        o.cull_backfaces = 1;
        o.width = o.height = 96;
        REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
        CHECK_EQ(img.alpha[48 * 96 + 48], 255);
        int row_cov = 0;
        for (int x = 0; x < 96; x++) row_cov += img.alpha[48 * 96 + x] == 255;
        CHECK(row_cov > 70 && row_cov < 96); /* the sphere fills ~93% of the width */
        CHECK(img.tris_drawn < m.nf);   /* roughly half were back faces */
        cg_image_free(&img);
    }
    cg_mesh_free(&m);
}

static void test_tile_paths_agree(void) {
    /* Without overlays small triangles take the 32-bit, four-wide path into
     * private tiles; an (empty) overlay forces the whole-image buffers and
     * the general 64-bit path.  Same coverage, same colours (the resolve
     * may round one step differently). */
    cg_mesh m;
    make_sphere(&m, 180, 90, 1.0f);
    REQUIRE(m.pos != NULL);
    cg_error err = {0};
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    cg_lines none = {.n = 0};
    double c[3] = {0, 0, 0}, dir[3] = {0.3, 0.5, 1}, up[3] = {0, 1, 0};
    for (int samples = 1; samples <= 3; samples++)
        for (int size = 48; size <= 400; size += 176) {
            cg_camera cam = cg_camera_fit_sphere(c, 1.0, dir, up, 0, 1.25, 0);
            cg_render_options o = {.width = size * 5 / 4, .height = size, .samples = samples};
            cg_image a = {0}, b = {0};
            REQUIRE(cg_render(&s, &cam, &o, &a, &err) == CG_OK);
            s.lines = &none, s.nlines = 1;
            REQUIRE(cg_render(&s, &cam, &o, &b, &err) == CG_OK);
            s.lines = NULL, s.nlines = 0;
            int n = a.width * a.height, alpha_off = 0, rgb_far = 0, covered = 0;
            for (int i = 0; i < n; i++) {
                alpha_off += a.alpha[i] != b.alpha[i];
                covered += a.alpha[i] != 0;
                for (int k = 0; k < 3; k++) rgb_far += abs((int)a.rgb[3 * i + k] - b.rgb[3 * i + k]) > 1;
            }
            CHECK_EQ(alpha_off, 0);
            CHECK_EQ(rgb_far, 0);
            CHECK(covered > n / 3);
            cg_image_free(&a);
            cg_image_free(&b);
        }
    cg_mesh_free(&m);
}

static void test_camera_fit_and_ortho(void) {
    cg_mesh m;
    make_sphere(&m, 32, 16, 2.0f);
    double c[3], r;
    REQUIRE(cg_bounding_sphere(m.pos, m.nv, c, &r));
    CHECK_NEAR(r, 2.0, 1e-5);
    CHECK_NEAR(c[1], 0.0, 1e-6);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    double dir[3] = {0, 0, 1}, up[3] = {0, 1, 0};
    for (int ortho = 0; ortho < 2; ortho++) {
        cg_camera cam = cg_camera_fit_sphere(c, r, dir, up, 0, 2.0, ortho);
        cg_render_options o = {.width = 128, .height = 64};
        cg_image img = {.want_depth = 1, .want_normal = 1};
        cg_error err = {0};
        REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
        /* Fits vertically with a small margin, centred. */
        CHECK_EQ(img.alpha[0 * 128 + 64], 0);
        CHECK_EQ(img.alpha[32 * 128 + 64], 255);
        CHECK_EQ(img.alpha[32 * 128 + 2], 0);
        int top = -1;
        for (int y = 0; y < 64 && top < 0; y++)
            if (img.alpha[y * 128 + 64]) top = y;
        CHECK(top >= 1 && top <= 3);
        /* Depth at the centre: the near side of the sphere, distance - r. */
        cg_mat4 v = cam.view;
        double dist = sqrt(CG_MAT4_AT(v, 0, 3) * CG_MAT4_AT(v, 0, 3) + CG_MAT4_AT(v, 1, 3) * CG_MAT4_AT(v, 1, 3) +
                           CG_MAT4_AT(v, 2, 3) * CG_MAT4_AT(v, 2, 3));
        CHECK_NEAR(img.depth[31 * 128 + 63], dist - 2.0, 0.02);
        CHECK(isinf(img.depth[0]));
        /* Normal at the centre faces the camera: (0.5, 0.5, 1) encoded. */
        CHECK(img.normal[3 * (31 * 128 + 63) + 2] > 245);
        cg_image_free(&img);
    }
    cg_mesh_free(&m);
}

static void test_overlays_and_shadings(void) {
    cg_mesh m;
    make_sphere(&m, 24, 12, 1.0f);
    cg_error err = {0};
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    double c[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, up[3] = {0, 1, 0};
    cg_camera cam = cg_camera_fit_sphere(c, 1, dir, up, 0, 1, 0);
    /* A red line across the front and one hidden behind the sphere. */
    float lp[] = {-0.7f, 0, 1.0f, 0.7f, 0, 1.0f, -0.7f, 0.3f, -1.0f, 0.7f, 0.3f, -1.0f};
    cg_lines ln[2] = {{.pos = lp, .n = 1, .color = {1, 0, 0}, .width = 2},
                      {.pos = lp + 6, .n = 1, .color = {0, 0, 1}, .width = 2}};
    s.lines = ln, s.nlines = 2;
    cg_render_options o = {.width = 64, .height = 64};
    cg_image img = {0};
    REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
    int red = 0;
    for (int y = 29; y < 35; y++) {
        const uint8_t *p = img.rgb + 3 * (y * 64 + 32);
        red += p[0] > 180 && p[1] < 60 && p[2] < 60;
    }
    CHECK(red >= 1);
    const uint8_t *p;
    int blue = 0;
    for (int i = 0; i < 64 * 64; i++) blue += img.rgb[3 * i + 2] > 150 && img.rgb[3 * i] < 80;
    CHECK_EQ(blue, 0);
    cg_image_free(&img);
    s.nlines = 0;
    cg_shading all[] = {CG_SHADE_BLINN_PHONG, CG_SHADE_FLAT, CG_SHADE_LAMBERT, CG_SHADE_PHONG,
                        CG_SHADE_COOK_TORRANCE, CG_SHADE_NORMALS};
    for (size_t k = 0; k < sizeof all / sizeof all[0]; k++) {
        o.shading = all[k];
        o.material.metalness = k == 4 ? 1.0f : 0.0f;
        o.material.color[0] = 0.9f, o.material.color[1] = 0.6f, o.material.color[2] = 0.3f;
        REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
        p = img.rgb + 3 * (28 * 64 + 28);
        CHECK(p[0] > 40);   /* lit, not black */
        CHECK(img.alpha[32 * 64 + 32] == 255);
        cg_image_free(&img);
    }
    cg_mesh_free(&m);
}

/* Compare with a committed golden image; tolerance for float differences
 * across compilers: mean |diff| <= 1.5 and <= 0.5% pixels off by > 40. */
static void golden(const char *name, const cg_image *img) {
    char path[1024];
    const char *src = getenv("CG_SRC");
    snprintf(path, sizeof path, "%s/tests/golden/%s", src ? src : "..", name);
    cg_error err = {0};
    if (getenv("CG_UPDATE_GOLDEN")) {
        CHECK(cg_png_write(path, img->width, img->height, 3, img->rgb, 0, 9, &err) == CG_OK);
        return;
    }
    int w, h;
    uint8_t *g = NULL;
    if (cg_png_read_rgb(path, &w, &h, &g, &err) != CG_OK) {
        fprintf(stderr, "golden %s: %s (set CG_UPDATE_GOLDEN=1 to create)\n", name, err.msg);
        CHECK(0);
        return;
    }
    CHECK_EQ(w, img->width);
    CHECK_EQ(h, img->height);
    if (w == img->width && h == img->height) {
        double sum = 0;
        int far = 0;
        for (int i = 0; i < 3 * w * h; i++) {
            int d = abs((int)g[i] - img->rgb[i]);
            sum += d;
            far += d > 40;
        }
        double mean = sum / (3.0 * w * h);
        if (mean > 1.5 || far > w * h * 3 / 200)
            fprintf(stderr, "golden %s: mean diff %.3f, %d channels off by > 40\n", name, mean, far);
        CHECK(mean <= 1.5);
        CHECK(far <= w * h * 3 / 200);
    }
    free(g);
}

static void test_golden(void) {
#ifndef CG_HAVE_PNG
    NEED_BRIDGE("libpng (golden images)", 0);
#endif
    cg_mesh m;
    make_sphere(&m, 20, 10, 1.0f);
    cg_error err = {0};
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    double c[3] = {0, 0, 0}, dir[3] = {0.5, 0.4, 1}, up[3] = {0, 1, 0};
    cg_camera cam = cg_camera_fit_sphere(c, 1, dir, up, 0, 1, 0);
    cg_render_options o = {.width = 128, .height = 128, .wireframe = 1};
    cg_image img = {0};
    REQUIRE(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
    golden("sphere_wire_128.png", &img);
    cg_image_free(&img);
    cg_mesh_free(&m);

    const char *spot = t_local("spot.obj");
    REQUIRE_READ(spot, &m);
    {
        if (!m.nrm) cg_mesh_compute_normals(&m, 0, &err);
        cg_scene_from_mesh(&s, &m);
        double r, dir2[3] = {0.6, 0.3, 1};
        cg_bounding_sphere(m.pos, m.nv, c, &r);
        cam = cg_camera_fit_sphere(c, r, dir2, up, 0, 1, 0);
        cg_render_options o2 = {.width = 128, .height = 128, .shading = CG_SHADE_COOK_TORRANCE};
        REQUIRE(cg_render(&s, &cam, &o2, &img, &err) == CG_OK);
        golden("spot_ggx_128.png", &img);
        cg_image_free(&img);
        cg_mesh_free(&m);
    }
}

static void test_text(void) {
    uint8_t img[3 * 100 * 20];
    memset(img, 0, sizeof img);
    const uint8_t white[3] = {255, 255, 255};
    int w = cg_draw_text(img, 100, 20, 2, 2, "Ab1", 1, white);
    CHECK_EQ(w, 18);
    CHECK_EQ(cg_text_width("Ab1", 2), 34);
    int lit = 0;
    for (int i = 0; i < 100 * 20; i++) lit += img[3 * i] == 255;
    CHECK(lit > 20 && lit < 100);
}

static void test_errors(void) {
    float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    uint32_t bad[] = {0, 1, 7};
    cg_scene s = {.pos = pos, .nv = 3, .corners = bad, .nf = 1};
    cg_camera cam = look(0, 0, 3, 0, 0, 0, 40, 1, 1, 10);
    cg_render_options o = {.width = 20000, .height = 10};
    cg_image img = {0};
    cg_error err = {0};
    CHECK(cg_render(&s, &cam, &o, &img, &err) == CG_ERR_INVALID);
    o.width = 16;
    CHECK(cg_render(&s, &cam, &o, &img, &err) == CG_OK); /* bad index: triangle skipped */
    CHECK_EQ(img.tris_drawn, 0);
    cg_image_free(&img);
    /* An empty scene renders the background. */
    s.nf = 0;
    CHECK(cg_render(&s, &cam, &o, &img, &err) == CG_OK);
    CHECK_EQ(img.alpha[0], 0);
    cg_image_free(&img);
}

static void test_bvh_culling(void) {
    /* Culling through the tree must not change a pixel: zoomed in (most of
     * the sphere outside the frustum) and far away (sub-pixel clusters). */
    cg_mesh m;
    make_sphere(&m, 300, 150, 1.0f);
    cg_error err = {0};
    REQUIRE(cg_mesh_compute_normals(&m, 0, &err) == CG_OK);
    cg_bvh b;
    REQUIRE(cg_bvh_build_mesh(&b, &m, NULL, &err) == CG_OK);
    cg_scene s;
    cg_scene_from_mesh(&s, &m);
    cg_camera cams[2] = {look(0.3, 0.2, 1.6, 0.2, 0.1, 0.9, 25, 1, 0.05, 10),
                         look(0, 0, 400, 0, 0, 0, 30, 1, 100, 1000)};
    for (int k = 0; k < 2; k++) {
        cg_render_options o = {.width = 96, .height = 96};
        cg_image a = {0}, c = {0};
        s.bvh = NULL;
        REQUIRE(cg_render(&s, &cams[k], &o, &a, &err) == CG_OK);
        s.bvh = &b;
        REQUIRE(cg_render(&s, &cams[k], &o, &c, &err) == CG_OK);
        if (c.tris_culled_bvh <= m.nf / 2) fprintf(stderr, "camera %d: culled %u of %u\n", k, c.tris_culled_bvh, m.nf);
        CHECK(c.tris_culled_bvh > m.nf / 2);
        CHECK(memcmp(a.rgb, c.rgb, 3 * 96 * 96) == 0);
        int cov = 0;
        for (int i = 0; i < 96 * 96; i++) cov += a.alpha[i] > 0;
        CHECK(cov > 0);
        cg_image_free(&a);
        cg_image_free(&c);
    }
    cg_bvh_free(&b);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_fill_rule);
    RUN(test_interpenetrating);
    RUN(test_near_plane);
    RUN(test_no_cracks_inside);
    RUN(test_tile_paths_agree);
    RUN(test_camera_fit_and_ortho);
    RUN(test_overlays_and_shadings);
    RUN(test_bvh_culling);
    RUN(test_golden);
    RUN(test_text);
    RUN(test_errors);
    return TEST_RESULT();
}
