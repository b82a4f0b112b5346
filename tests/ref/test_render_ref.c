/* test_render_ref.c - an independent reference for cg's rasterizer: the
 * same scenes drawn by Mesa's llvmpipe through OSMesa (libosmesa6-dev; this
 * test is built only when OSMesa is found, tests/CMakeLists.txt).  The
 * golden images of test_raster.c were made by the renderer they test, so
 * they catch changes, not errors; here a second implementation of the same
 * camera must give the same coverage (silhouette mask IoU >= 0.99, no
 * antialiasing on either side) and the same depth (view-space distance,
 * cg's depth image against GL's depth buffer linearised with the same
 * projection) on the pixels both cover.  Scenes: the golden images' sphere
 * and spot cameras, at their 128x128 and at 256x192 (non-square aspect),
 * and the bunny in an orthographic top view. */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>

#include "cg_geom.h"
#include "cg_io.h"
#include "cg_raster.h"
#include "test.h"

#include "test_sphere.h"
#include <stdint.h>


/* llvmpipe: coverage (1 = drawn) and view-space depth (INFINITY off the
 * mesh), top row first like cg's images.  0 on failure. */
static int gl_render(const cg_mesh *m, const cg_camera *cam, int w, int h, uint8_t *cov, float *depth) {
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    uint8_t *buf = malloc((size_t)w * h * 4);
    float *z = malloc((size_t)w * h * sizeof *z);
    int ok = ctx && buf && z && OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, w, h);
    if (ok) {
        glViewport(0, 0, w, h);
        glClearColor(0, 0, 0, 0);
        glClearDepth(1.0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDisable(GL_CULL_FACE); /* cg is two-sided by default */
        float p[16], v[16];
        for (int k = 0; k < 16; k++) p[k] = (float)cam->proj.m[k], v[k] = (float)cam->view.m[k];
        glMatrixMode(GL_PROJECTION);
        glLoadMatrixf(p);
        glMatrixMode(GL_MODELVIEW);
        glLoadMatrixf(v);
        glColor4f(1, 1, 1, 1);
        glEnableClientState(GL_VERTEX_ARRAY);
        glVertexPointer(3, GL_FLOAT, 0, m->pos);
        glDrawElements(GL_TRIANGLES, (GLsizei)m->ncorners, GL_UNSIGNED_INT, m->corners);
        glFinish();
        glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, z);
        const double *P = cam->proj.m;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                size_t s = (size_t)(h - 1 - y) * w + x, d = (size_t)y * w + x;
                cov[d] = buf[4 * s + 3] > 127;
                /* window z -> ndc -> view z (column-major P: clip z = P10 z + P14, w = P11 z + P15) */
                double ndc = 2.0 * z[s] - 1.0, ze = (P[14] - ndc * P[15]) / (ndc * P[11] - P[10]);
                depth[d] = cov[d] ? (float)-ze : INFINITY;
            }
    }
    if (ctx) OSMesaDestroyContext(ctx);
    free(buf);
    free(z);
    return ok;
}

static void compare(const char *what, const cg_mesh *m, const cg_camera *cam, int w, int h, double scale) {
    cg_scene s;
    cg_scene_from_mesh(&s, m);
    cg_render_options o = {.width = w, .height = h, .samples = 1};
    cg_image img;
    memset(&img, 0, sizeof img);
    img.want_depth = 1;
    cg_error err = {0};
    REQUIRE(cg_render(&s, cam, &o, &img, &err) == CG_OK);
    REQUIRE(img.depth != NULL);
    uint8_t *cov = malloc((size_t)w * h);
    float *gd = malloc((size_t)w * h * sizeof *gd);
    int ok = cov && gd && gl_render(m, cam, w, h, cov, gd);
    CHECK(ok);
    if (ok) {
        size_t inter = 0, uni = 0, both = 0, close = 0, ours = 0;
        double worst = 0;
        for (size_t i = 0; i < (size_t)w * h; i++) {
            int a = img.alpha[i] > 127, b = cov[i];
            ours += a;
            inter += a && b;
            uni += a || b;
            if (a && b && isfinite(img.depth[i]) && isfinite(gd[i])) {
                double d = fabs((double)img.depth[i] - gd[i]);
                both++;
                close += d <= 2e-3 * scale;
                if (d > worst) worst = d;
            }
        }
        double iou = uni ? (double)inter / uni : 0, fclose = both ? (double)close / both : 0;
        fprintf(stderr, "   %s %dx%d: coverage %zu px (llvmpipe IoU %.4f); depth within 0.2%% of the size on "
                "%.4f of %zu px (worst %.3g)\n", what, w, h, ours, iou, fclose, both, worst / scale);
        CHECK(ours > (size_t)w * h / 20);
        CHECK(iou >= 0.99); /* 1.0000 with Mesa 22 (both use pixel centres and the top-left rule) */
        CHECK(fclose >= 0.97);
    }
    free(cov);
    free(gd);
    cg_image_free(&img);
}

static void test_sphere(void) {
    cg_mesh m;
    make_sphere(&m, 20, 10, 1.0f);
    REQUIRE(m.nf > 0);
    double c[3] = {0, 0, 0}, dir[3] = {0.5, 0.4, 1}, up[3] = {0, 1, 0};
    cg_camera cam = cg_camera_fit_sphere(c, 1, dir, up, 0, 1, 0); /* sphere_wire_128.png's camera */
    compare("sphere", &m, &cam, 128, 128, 2);
    cam = cg_camera_fit_sphere(c, 1, dir, up, 0, 256.0 / 192, 0);
    compare("sphere", &m, &cam, 256, 192, 2);
    cg_mesh_free(&m);
}

static void test_spot(void) {
    cg_mesh m;
    REQUIRE_READ(t_local("spot.obj"), &m);
    double c[3], r, dir[3] = {0.6, 0.3, 1}, up[3] = {0, 1, 0};
    cg_bounding_sphere(m.pos, m.nv, c, &r);
    cg_camera cam = cg_camera_fit_sphere(c, r, dir, up, 0, 1, 0); /* spot_ggx_128.png's camera */
    compare("spot", &m, &cam, 128, 128, 2 * r);
    cam = cg_camera_fit_sphere(c, r, dir, up, 0, 256.0 / 192, 0);
    compare("spot", &m, &cam, 256, 192, 2 * r);
    cg_mesh_free(&m);
}

static void test_bunny_ortho(void) {
    cg_mesh m;
    REQUIRE_READ(t_local("bunny_lowres.obj"), &m);
    double c[3], r, dir[3] = {0, 1, 0.001}, up[3] = {0, 0, -1};
    cg_bounding_sphere(m.pos, m.nv, c, &r);
    cg_camera cam = cg_camera_fit_sphere(c, r, dir, up, 0, 1, 1);
    compare("bunny (ortho, top)", &m, &cam, 200, 200, 2 * r);
    cg_mesh_free(&m);
}

int main(void) {
    RUN(test_sphere);
    RUN(test_spot);
    RUN(test_bunny_ortho);
    return TEST_RESULT();
}
