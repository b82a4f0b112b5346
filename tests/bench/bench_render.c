/* bench_render - cg's rasterizer against Mesa llvmpipe (OSMesa) on the same
 * mesh, camera and per-pixel Blinn-Phong shading, in the same run.
 *
 *   bench_render [-n FRAMES] [-s WxH] [-r CG_RENDER] [mesh.ply ...]
 *
 * For each mesh prints
 *   frame:   best steady-state frame time (clear + draw + finish), cg at 1x1
 *            and 2x2 supersampling, llvmpipe without AA (OSMesa has no MSAA
 *            default framebuffer);
 *   preview: the whole job of one preview PNG from the PLY file, in process:
 *            read + vertex normals + (context, shaders, upload for GL) +
 *            one frame + PNG write (same libpng writer, same level);
 *   cg-render: with -r, the same job done by the cg-render command itself
 *            (a child process: exec, its allocator settings, wall and the
 *            child's user + system CPU time), against the in-process
 *            llvmpipe preview (libraries loaded, shaders compiled before)
 *            and against an llvmpipe preview process (this program run
 *            with --gl-preview: exec, Mesa's loading, context, shaders);
 * and the ratios llvmpipe / cg.  Default meshes: the bunny (~70k
 * triangles), igea (268k) and the dragon (871k) of the corpus.
 * CG_BENCH_HUGE=1 runs the whole bench with allocator settings like
 * cg-render's own (glibc tunables: transparent huge pages for the heap):
 * first-touch page faults dominate llvmpipe's preview on some virtual
 * machines. */
#include "cg_geom.h"
#include "cg_io.h"
#include "cg_png.h"
#include "cg_raster.h"

#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#ifdef CG_HAVE_OSMESA
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#endif

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* CPU time of the whole process (all threads, llvmpipe's included): on a
 * loaded machine wall time measures the scheduler; CPU time the work. */
static double cpu_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static cg_camera frame_mesh(const cg_mesh *m, int w, int h) {
    double c[3], r, dir[3] = {0.5, 0.36, 0.87}, up[3] = {0, 1, 0};
    cg_bounding_sphere(m->pos, m->nv, c, &r);
    return cg_camera_fit_sphere(c, r, dir, up, 0, (double)w / h, 0);
}

static int load(const char *path, cg_mesh *m) {
    cg_error err = {0};
    if (cg_read_file(path, NULL, m, &err) != CG_OK) {
        fprintf(stderr, "bench_render: %s\n", err.msg);
        return -1;
    }
    if (!m->nrm && cg_mesh_compute_normals(m, 0, &err) != CG_OK) {
        fprintf(stderr, "bench_render: %s\n", err.msg);
        return -1;
    }
    return 0;
}

/* One cg frame; returns ms or -1. */
static double cg_frame(const cg_mesh *m, const cg_camera *cam, int w, int h, int samples, cg_image *keep) {
    cg_scene s;
    cg_scene_from_mesh(&s, m);
    cg_render_options o = {.width = w, .height = h, .samples = samples};
    cg_image img;
    memset(&img, 0, sizeof img);
    cg_error err = {0};
    double t0 = now_ms();
    if (cg_render(&s, cam, &o, &img, &err) != CG_OK) {
        fprintf(stderr, "bench_render: %s\n", err.msg);
        return -1;
    }
    double t = now_ms() - t0;
    if (keep) *keep = img;
    else cg_image_free(&img);
    return t;
}

static double cg_preview(const char *path, int w, int h, const char *png) {
    double t0 = now_ms();
    cg_mesh m;
    cg_mesh_init(&m);
    if (load(path, &m)) return -1;
    cg_camera cam = frame_mesh(&m, w, h);
    cg_image img;
    if (cg_frame(&m, &cam, w, h, 2, &img) < 0) return -1;
    cg_error err = {0};
    if (cg_png_write(png, w, h, 3, img.rgb, 0, 1, &err) != CG_OK) fprintf(stderr, "bench_render: %s\n", err.msg);
    cg_image_free(&img);
    cg_mesh_free(&m);
    return now_ms() - t0;
}

/* The cg-render command on path, as a child: wall ms, and its CPU ms in
 * *cpu; -1 on failure.  posix_spawn (vfork-like), not fork: fork would
 * copy the page tables of this process, which holds meshes and
 * llvmpipe's state, and bill that to cg-render (27 ms for a 300 MB parent
 * on this VM, against 5 ms spawned).  A shell starting the command does
 * not pay it either. */
static double spawn_preview(char *const av[], double *cpu) {
    double t0 = now_ms();
    pid_t pid;
    if (posix_spawn(&pid, av[0], NULL, NULL, av, environ) != 0) return -1;
    int st = 0;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0) return -1;
    double t = now_ms() - t0;
    *cpu = ru.ru_utime.tv_sec * 1e3 + ru.ru_utime.tv_usec * 1e-3 + ru.ru_stime.tv_sec * 1e3 + ru.ru_stime.tv_usec * 1e-3;
    return t;
}

#ifdef CG_HAVE_OSMESA
static const char *vs_src =
    "#version 120\n"
    "attribute vec3 pos; attribute vec3 nrm;\n"
    "uniform mat4 mvp; uniform mat4 mv; uniform mat3 nm;\n"
    "varying vec3 vn; varying vec3 vp;\n"
    "void main() { gl_Position = mvp * vec4(pos, 1.0); vn = nm * nrm; vp = (mv * vec4(pos, 1.0)).xyz; }\n";
/* The same lights and normalised Blinn-Phong as cg's default. */
static const char *fs_src =
    "#version 120\n"
    "varying vec3 vn; varying vec3 vp;\n"
    "vec3 lin(vec3 c) { return pow(c, vec3(2.2)); }\n"
    "void main() {\n"
    "  vec3 n = normalize(vn); if (!gl_FrontFacing) n = -n;\n"
    "  vec3 v = normalize(-vp); vec3 alb = lin(vec3(0.72, 0.77, 0.85));\n"
    "  float shin = 46.7; float ks = 0.14;\n"
    "  vec3 col = vec3(0.10, 0.10, 0.11) * alb;\n"
    "  vec3 ld[2]; vec3 lc[2];\n"
    "  ld[0] = normalize(vec3(-0.45, 0.55, 0.70)); lc[0] = vec3(0.95, 0.93, 0.90);\n"
    "  ld[1] = normalize(vec3(0.65, 0.05, 0.75)); lc[1] = vec3(0.30, 0.32, 0.36);\n"
    "  for (int i = 0; i < 2; i++) {\n"
    "    float nl = dot(n, ld[i]); if (nl <= 0.0) continue;\n"
    "    vec3 hv = normalize(ld[i] + v);\n"
    "    float s = ks * (shin + 8.0) / 8.0 * pow(max(dot(n, hv), 0.0), shin);\n"
    "    col += lc[i] * nl * (alb + vec3(s));\n"
    "  }\n"
    "  gl_FragColor = vec4(pow(clamp(col, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);\n"
    "}\n";

typedef struct gl_state {
    OSMesaContext ctx;
    uint8_t *buf;
    GLuint prog, vbo[3];
    GLsizei count;
    int w, h;
} gl_state;

static GLuint compile(GLenum type, const char *src) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        fprintf(stderr, "bench_render: GLSL: %s\n", log);
    }
    return s;
}

static int gl_setup(gl_state *g, const cg_mesh *m, const cg_camera *cam, int w, int h) {
    memset(g, 0, sizeof *g);
    g->w = w, g->h = h;
    g->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    g->buf = malloc((size_t)w * h * 4);
    if (!g->ctx || !g->buf || !OSMesaMakeCurrent(g->ctx, g->buf, GL_UNSIGNED_BYTE, w, h)) {
        fprintf(stderr, "bench_render: OSMesa context failed\n");
        return -1;
    }
    g->prog = glCreateProgram();
    glAttachShader(g->prog, compile(GL_VERTEX_SHADER, vs_src));
    glAttachShader(g->prog, compile(GL_FRAGMENT_SHADER, fs_src));
    glBindAttribLocation(g->prog, 0, "pos");
    glBindAttribLocation(g->prog, 1, "nrm");
    glLinkProgram(g->prog);
    glUseProgram(g->prog);
    cg_mat4 mvp = cg_mat4_mul(&cam->proj, &cam->view);
    float fm[16], fv[16], fn[9];
    double nm[9];
    cg_mat4_normal_matrix(&cam->view, nm);
    for (int k = 0; k < 16; k++) fm[k] = (float)mvp.m[k], fv[k] = (float)cam->view.m[k];
    for (int k = 0; k < 9; k++) fn[k] = (float)nm[k];
    glUniformMatrix4fv(glGetUniformLocation(g->prog, "mvp"), 1, GL_FALSE, fm);
    glUniformMatrix4fv(glGetUniformLocation(g->prog, "mv"), 1, GL_FALSE, fv);
    glUniformMatrix3fv(glGetUniformLocation(g->prog, "nm"), 1, GL_FALSE, fn);
    glGenBuffers(3, g->vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g->vbo[0]);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)m->nv * 12, m->pos, GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, 0);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, g->vbo[1]);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)m->nv * 12, m->nrm, GL_STATIC_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, 0);
    glEnableVertexAttribArray(1);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->vbo[2]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)m->ncorners * 4, m->corners, GL_STATIC_DRAW);
    g->count = (GLsizei)m->ncorners;
    glEnable(GL_DEPTH_TEST);
    glViewport(0, 0, w, h);
    glClearColor(0.9f, 0.9f, 0.92f, 1);
    return 0;
}

static double gl_frame(gl_state *g) {
    double t0 = now_ms();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, g->count, GL_UNSIGNED_INT, 0);
    glFinish();
    return now_ms() - t0;
}

static void gl_free(gl_state *g) {
    if (g->ctx) OSMesaDestroyContext(g->ctx);
    free(g->buf);
}

static double gl_preview(const char *path, int w, int h, const char *png) {
    double t0 = now_ms();
    cg_mesh m;
    cg_mesh_init(&m);
    if (load(path, &m)) return -1;
    cg_camera cam = frame_mesh(&m, w, h);
    gl_state g;
    if (gl_setup(&g, &m, &cam, w, h)) return -1;
    gl_frame(&g);
    /* RGBA bottom-up -> RGB top-down, as a preview needs it. */
    uint8_t *rgb = malloc((size_t)w * h * 3);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const uint8_t *s = g.buf + 4 * ((size_t)(h - 1 - y) * w + x);
            uint8_t *d = rgb + 3 * ((size_t)y * w + x);
            d[0] = s[0], d[1] = s[1], d[2] = s[2];
        }
    cg_error err = {0};
    if (cg_png_write(png, w, h, 3, rgb, 0, 1, &err) != CG_OK) fprintf(stderr, "bench_render: %s\n", err.msg);
    free(rgb);
    gl_free(&g);
    cg_mesh_free(&m);
    return now_ms() - t0;
}
#endif

static int cmp_d(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv) {
#ifdef __linux__
    /* CG_BENCH_HUGE=1: run under allocator settings like those cg-render
     * gives itself (see its tune_heap), so the in-process previews, cg's and
     * llvmpipe's alike, get huge pages too.  Off by default: llvmpipe is
     * measured as an application would run it (the -r row measures the
     * command as shipped). */
    if (getenv("CG_BENCH_HUGE") && !getenv("GLIBC_TUNABLES")) {
        setenv("GLIBC_TUNABLES",
               "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.top_pad=67108864:"
               "glibc.malloc.trim_threshold=268435456:glibc.malloc.arena_max=1",
               1);
        execv("/proc/self/exe", argv);
        unsetenv("GLIBC_TUNABLES");
    }
#endif
#ifdef CG_HAVE_OSMESA
    /* The llvmpipe side of the process row: one preview in a fresh process
     * (same reader, normals, camera and PNG writer as cg-render). */
    if (argc == 4 && !strcmp(argv[1], "--gl-preview")) return gl_preview(argv[2], 1024, 1024, argv[3]) < 0;
#endif
    int frames = 5, w = 1024, h = 1024;
    const char *files[64], *cgr = NULL;
    int nfiles = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-n") && i + 1 < argc) frames = atoi(argv[++i]);
        else if (!strcmp(argv[i], "-r") && i + 1 < argc) cgr = argv[++i];
        else if (!strcmp(argv[i], "-s") && i + 1 < argc) {
            if (sscanf(argv[++i], "%dx%d", &w, &h) != 2) return 2;
        } else if (nfiles < 64) files[nfiles++] = argv[i];
    }
    if (frames < 1) frames = 1;
    static char defaults[3][1024];
    if (!nfiles) {
        const char *root = getenv("CG_DATA");
        if (!root) root = "../shared/data";
        const char *rel[3] = {"scans/stanford_bunny_bun_zipper.ply", "more/large/igea_be.ply",
                              "large/stanford_dragon_vrip.ply"};
        for (int k = 0; k < 3; k++) {
            snprintf(defaults[k], sizeof defaults[k], "%s/%s", root, rel[k]);
            files[nfiles++] = defaults[k];
        }
    }
    printf("bench_render: %dx%d, best of %d frames, per-pixel normalised Blinn-Phong, 2 lights\n", w, h, frames);
#ifndef CG_HAVE_OSMESA
    printf("  (built without OSMesa: llvmpipe columns skipped; apt-get install libosmesa6-dev)\n");
#endif
    for (int f = 0; f < nfiles; f++) {
        cg_mesh m;
        cg_mesh_init(&m);
        if (load(files[f], &m)) continue;
        const char *name = strrchr(files[f], '/') ? strrchr(files[f], '/') + 1 : files[f];
        cg_camera cam = frame_mesh(&m, w, h);
        double t1[64], t2[64], c1[64], c2[64];
        int n = frames > 64 ? 64 : frames;
        cg_frame(&m, &cam, w, h, 1, NULL); /* warm caches */
        for (int k = 0; k < n; k++) {
            double c0 = cpu_ms();
            t1[k] = cg_frame(&m, &cam, w, h, 1, NULL);
            c1[k] = cpu_ms() - c0;
        }
        for (int k = 0; k < n; k++) {
            double c0 = cpu_ms();
            t2[k] = cg_frame(&m, &cam, w, h, 2, NULL);
            c2[k] = cpu_ms() - c0;
        }
        qsort(c1, n, sizeof *c1, cmp_d);
        qsort(c2, n, sizeof *c2, cmp_d);
        qsort(t1, n, sizeof *t1, cmp_d);
        qsort(t2, n, sizeof *t2, cmp_d);
        printf("%s: %u triangles\n", name, m.nf);
        printf("  frame    cg 1x1 %8.1f ms (median %.1f, cpu %.1f)   cg 2x2 SSAA %8.1f ms (median %.1f, cpu %.1f)\n",
               t1[0], t1[n / 2], c1[0], t2[0], t2[n / 2], c2[0]);
        char png[256];
        snprintf(png, sizeof png, "/tmp/bench_render_cg_%d.png", f);
        double pc = 1e30, pcc = 1e30;
        for (int k = 0; k < 3; k++) {
            double c0 = cpu_ms(), t = cg_preview(files[f], w, h, png), cc = cpu_ms() - c0;
            if (t >= 0 && t < pc) pc = t;
            if (t >= 0 && cc < pcc) pcc = cc;
        }
#ifdef CG_HAVE_OSMESA
        gl_state g;
        if (gl_setup(&g, &m, &cam, w, h) == 0) {
            double tg[64], cgl[64], first = gl_frame(&g);
            for (int k = 0; k < n; k++) {
                double c0 = cpu_ms();
                tg[k] = gl_frame(&g);
                cgl[k] = cpu_ms() - c0;
            }
            qsort(tg, n, sizeof *tg, cmp_d);
            qsort(cgl, n, sizeof *cgl, cmp_d);
            printf("  frame    llvmpipe %8.1f ms (median %.1f, cpu %.1f, first %.1f)\n", tg[0], tg[n / 2], cgl[0],
                   first);
            printf("  ratio    frame llvmpipe / cg 1x1 = %.2fx (cpu %.2fx), llvmpipe / cg 2x2 = %.2fx (cpu %.2fx)\n",
                   tg[0] / t1[0], cgl[0] / c1[0], tg[0] / t2[0], cgl[0] / c2[0]);
            gl_free(&g);
        }
        char gpng[256];
        snprintf(gpng, sizeof gpng, "/tmp/bench_render_gl_%d.png", f);
        double pg = 1e30, pgc = 1e30;
        for (int k = 0; k < 3; k++) {
            double c0 = cpu_ms(), t = gl_preview(files[f], w, h, gpng), cc = cpu_ms() - c0;
            if (t >= 0 && t < pg) pg = t;
            if (t >= 0 && cc < pgc) pgc = cc;
        }
        printf("  preview  cg %8.1f ms (cpu %.1f)   llvmpipe %8.1f ms (cpu %.1f)   ratio %.2fx (cpu %.2fx)\n", pc, pcc,
               pg, pgc, pg / pc, pgc / pcc);
        if (cgr && w == 1024 && h == 1024) { /* cg-render's default size */
            char rpng[256], ppng[256];
            snprintf(rpng, sizeof rpng, "/tmp/bench_render_cgr_%d.png", f);
            snprintf(ppng, sizeof ppng, "/tmp/bench_render_glp_%d.png", f);
            char *rav[] = {(char *)cgr, (char *)files[f], "-o", rpng, NULL};
            char *gav[] = {"/proc/self/exe", "--gl-preview", (char *)files[f], ppng, NULL};
            /* Interleaved, best of 3 each: both sides pay exec, library
             * loading and first-touch memory, as a shell user does. */
            double pr = 1e30, prc = 1e30, pp = 1e30, ppc = 1e30;
            for (int k = 0; k < 3; k++) {
                double cc = 0, t = spawn_preview(rav, &cc);
                if (t >= 0 && t < pr) pr = t;
                if (t >= 0 && cc < prc) prc = cc;
                t = spawn_preview(gav, &cc);
                if (t >= 0 && t < pp) pp = t;
                if (t >= 0 && cc < ppc) ppc = cc;
            }
            if (pr < 1e30)
                printf("  preview  cg-render %8.1f ms (cpu %.1f)   ratio llvmpipe in-process / cg-render %.2fx (cpu %.2fx)\n",
                       pr, prc, pg / pr, pgc / prc);
            else
                printf("  preview  cg-render %s failed\n", cgr);
            if (pr < 1e30 && pp < 1e30)
                printf("  process  llvmpipe preview process %8.1f ms (cpu %.1f)   ratio llvmpipe process / cg-render %.2fx (cpu %.2fx)\n",
                       pp, ppc, pp / pr, ppc / prc);
        }
        printf("           pictures: %s %s\n", png, gpng);
#else
        printf("  preview  cg %8.1f ms (cpu %.1f) (%s)\n", pc, pcc, png);
#endif
        cg_mesh_free(&m);
    }
    return 0;
}
