/* cg_raster.c - tiled, two-threaded, deferred-shading software rasterizer
 * (see cg_raster.h for the pipeline and its conventions).
 *
 * This file holds the public entry points and the pipeline order; the stages
 * are raster_setup.c, raster_bin.c and raster_shade.c, sharing
 * cg_raster_internal.h.
 *
 * Memory is the first cost on small machines: fresh pages are expensive to
 * fault in, so per-vertex data is kept to 16 bytes, one record (fixed-point
 * x, y, depth, outcode: view positions and normals are recomputed at
 * shading time from the interpolated object-space values), bins are one
 * counted array, and without overlays the depth / triangle-id buffers are
 * per-thread tiles that are shaded as soon as they are rasterized (tiles
 * no triangle reaches are never cleared).  Big buffers come from cg_alloc_big
 * (transparent huge pages), the threads from cg_parallel_run.  Pixels inside
 * one surface, the great majority, are shaded four at a time in SSE2 lanes. */
#include "cg_raster.h"
#include "cg_raster_internal.h"
#include "cg_bvh.h"
#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* ---- threads ----------------------------------------------------------- */

typedef void (*job_fn)(raster_ctx *c, int t);
typedef struct job {
    raster_ctx *c;
    job_fn fn;
} job;

static void job_task(void *p, unsigned t) {
    const job *j = p;
    j->fn(j->c, (int)t);
}

/* Run fn on every thread index; the caller runs index 0 itself. */
static void run_parallel(raster_ctx *c, job_fn fn) {
    job j = {c, fn};
    cg_parallel_run((unsigned)c->nthreads, job_task, &j);
}

/* ---- driver ------------------------------------------------------------------ */

void cg_image_free(cg_image *img) {
    if (!img) return;
    free(img->rgb);
    free(img->alpha);
    free(img->depth);
    free(img->normal);
    img->rgb = img->alpha = img->normal = NULL;
    img->depth = NULL;
}

void cg_scene_from_mesh(cg_scene *s, const cg_mesh *m) {
    memset(s, 0, sizeof *s);
    s->pos = m->pos;
    s->nv = m->nv;
    s->nrm = m->nrm;
    s->col = m->col;
    s->corners = m->corners;
    s->offsets = m->offsets;
    s->nf = m->nf;
    s->model = cg_mat4_identity();
}

static void free_ctx(raster_ctx *c, uint32_t *owned_tris) {
    if (c->vis && c->vis != (const uint32_t *)c) free((void *)c->vis);
    free(owned_tris);
    free(c->v);
    free(c->tcode);
    for (int t = 0; t < MAX_THREADS; t++) {
        free(c->t[t].count);
        free(c->t[t].fill);
        free(c->t[t].x);
    }
    free(c->binv);
    free(c->binstart);
    free(c->gz), free(c->gid), free(c->ov);
    raster_volume_free(c);
}

static cg_result fail(raster_ctx *c, uint32_t *owned, cg_image *out, cg_error *err, cg_result code, const char *msg) {
    free_ctx(c, owned);
    free(c);
    if (out) cg_image_free(out);
    return cg_error_set(err, code, "render: %s", msg);
}

cg_result cg_render(const cg_scene *s, const cg_camera *cam, const cg_render_options *opt,
                    cg_image *out, cg_error *err) {
    static const cg_render_options zero_opt;
    if (!opt) opt = &zero_opt;
    int ow = opt->width > 0 ? opt->width : 512, oh = opt->height > 0 ? opt->height : 512;
    if (ow > 16384 || oh > 16384)
        return cg_error_set(err, CG_ERR_INVALID, "render: image %dx%d too large (max 16384)", ow, oh);
    raster_ctx *c = calloc(1, sizeof *c);
    if (!c) return cg_error_set(err, CG_ERR_NOMEM, "render: out of memory");
    c->s = s;
    c->o = opt;
    c->ow = ow, c->oh = oh;
    c->S = opt->samples > 0 ? (opt->samples > 4 ? 4 : opt->samples) : 2;
    c->nthreads = opt->threads > 0 ? (opt->threads > MAX_THREADS ? MAX_THREADS : opt->threads) : 2;
    c->W = c->ow * c->S;
    c->H = c->oh * c->S;
    c->T = c->S * (c->S == 1 ? 64 : 32);
    c->ortho = cam->ortho;
    c->img = out;
    out->rgb = out->alpha = out->normal = NULL;
    out->depth = NULL;
    double t0 = now_ms();

    uint32_t *owned = NULL;
    cg_result tr = raster_setup_triangles(c, &owned);
    if (tr != CG_OK)
        return fail(c, owned, NULL, err, tr, tr == CG_ERR_NOMEM ? "out of memory for triangles" : "too many triangles");
    raster_setup_view(c, cam);
    raster_setup_shading(c);
    if (s->nvolumes) {
        cg_result vr = raster_volume_setup(c, err);
        if (vr != CG_OK) {
            free_ctx(c, owned);
            free(c);
            return vr;
        }
    }

    /* Buffers. */
    size_t nv = s->nv ? s->nv : 1, ns = (size_t)c->W * c->H, npx = (size_t)c->ow * c->oh;
    c->v = cg_alloc_big(nv * sizeof *c->v);
    c->tx = (c->W + c->T - 1) / c->T;
    c->ty = (c->H + c->T - 1) / c->T;
    c->ntiles = c->tx * c->ty;
    int bad = !c->v;
    for (int t = 0; t < c->nthreads; t++) {
        c->t[t].count = calloc((size_t)c->ntiles, sizeof(uint32_t));
        c->t[t].fill = calloc((size_t)c->ntiles, sizeof(uint32_t));
        bad |= !c->t[t].count || !c->t[t].fill;
    }
    c->global = opt->wireframe || s->nlines || s->npoints;
    if (c->global) {
        c->gz = cg_alloc_big(ns * 4);
        c->gid = cg_alloc_big(ns * 4);
        c->ov = cg_alloc_big(ns);
        bad |= !c->gz || !c->gid || !c->ov;
    }
    out->width = c->ow, out->height = c->oh;
    out->rgb = cg_alloc_big(npx * 3);
    out->alpha = cg_alloc_big(npx);
    out->depth = out->want_depth ? cg_alloc_big(npx * sizeof *out->depth) : NULL;
    out->normal = out->want_normal ? cg_alloc_big(npx * 3) : NULL;
    bad |= !out->rgb || !out->alpha || (out->want_depth && !out->depth) || (out->want_normal && !out->normal);
    if (bad) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for the image buffers");

    run_parallel(c, raster_vertex_pass);
    raster_cull_ctx cu = {c, NULL, 0, 0, 0};
    /* the tree's triangles are the scene's only when the scene is all
     * triangles (cg_bvh_build_mesh fans polygons; we do not) */
    if (s->bvh && !s->offsets && s->bvh->ntris == c->ntris && c->ntris) {
        cg_bvh_traverse(s->bvh, raster_cull_test, raster_cull_leaf, &cu);
        if (cu.nomem) {
            free(cu.vis);
            return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for the visible set");
        }
        c->vis = cu.vis ? cu.vis : (const uint32_t *)c; /* empty set: any non-NULL pointer */
        c->nvis = cu.n;
        out->tris_culled_bvh = c->ntris - cu.n;
    } else {
        out->tris_culled_bvh = 0;
    }
    double t1 = now_ms();
    c->tcode = cg_alloc_big((size_t)(c->vis ? c->nvis : c->ntris) * 4 + 4);
    if (!c->tcode) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for bins");
    run_parallel(c, raster_bin_count_pass);
    int nomem = 0;
    uint32_t drawn = 0, clipped = 0;
    c->xbase[0] = 0;
    for (int t = 0; t < c->nthreads; t++) {
        c->xbase[t + 1] = c->xbase[t] + c->t[t].nx;
        nomem |= c->t[t].nomem;
        drawn += c->t[t].drawn;
        clipped += c->t[t].clipped;
    }
    if (nomem) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory while clipping");
    size_t nb = (size_t)c->ntiles * c->nthreads;
    c->binstart = malloc((nb + 1) * sizeof *c->binstart);
    if (!c->binstart) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for bins");
    uint64_t acc = 0;
    for (int tile = 0; tile < c->ntiles; tile++)
        for (int t = 0; t < c->nthreads; t++) {
            c->binstart[(size_t)tile * c->nthreads + t] = acc;
            c->t[t].fill[tile] = (uint32_t)acc;
            acc += c->t[t].count[tile];
        }
    c->binstart[nb] = acc;
    if (acc >= 0xffffffffu) return fail(c, owned, out, err, CG_ERR_NOMEM, "too many bin entries");
    c->binv = cg_alloc_big(acc * 4);
    if (!c->binv) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for bins");
    run_parallel(c, raster_bin_fill_pass);
    double t2 = now_ms(), t3;
    atomic_store(&c->next, 0);
    if (!c->global) {
        run_parallel(c, raster_tile_pass);
        t3 = now_ms();
        if (c->tile_nomem) return fail(c, owned, out, err, CG_ERR_NOMEM, "out of memory for tiles");
    } else {
        for (size_t i = 0; i < ns; i++) c->gz[i] = 0.0f;
        memset(c->gid, 0xff, ns * 4);
        memset(c->ov, 0, ns);
        run_parallel(c, raster_global_raster_pass);
        raster_overlay_pass(c);
        t3 = now_ms();
        atomic_store(&c->next, 0);
        run_parallel(c, raster_global_shade_pass);
    }
    double t4 = now_ms();
    out->tris_in = c->ntris;
    out->tris_drawn = drawn;
    out->tris_clipped = clipped;
    out->ms_transform = t1 - t0;
    out->ms_bin = t2 - t1;
    out->ms_raster = t3 - t2; /* without overlays: raster and shade together */
    out->ms_shade = t4 - t3;
    free_ctx(c, owned);
    free(c);
    return CG_OK;
}
cg_result cg_raster_coverage(const float *xy, uint32_t nv, const uint32_t *tris, uint32_t ntris, int W,
                             int H, uint8_t *count, cg_error *err) {
    if (W <= 0 || H <= 0 || W > 16384 || H > 16384)
        return cg_error_set(err, CG_ERR_INVALID, "coverage: bad size %dx%d", W, H);
    raster_ctx *c = calloc(1, sizeof *c);
    if (!c) return cg_error_set(err, CG_ERR_NOMEM, "coverage: out of memory");
    static const cg_render_options zero_opt;
    c->o = &zero_opt;
    c->W = W, c->H = H, c->count = count, c->T = 64;
    memset(count, 0, (size_t)W * H);
    const int32_t XM = W * SUB, YM = H * SUB;
    target tg = {0};
    for (uint32_t t = 0; t < ntris; t++) {
        int32_t X[3], Y[3];
        float d[3] = {1, 1, 1};
        int ok = 1, r[4];
        for (int k = 0; k < 3; k++) {
            uint32_t v = tris[3 * (size_t)t + k];
            if (v >= nv) { ok = 0; break; }
            int32_t x = (int32_t)lrintf(xy[2 * v] * SUB), y = (int32_t)lrintf(xy[2 * v + 1] * SUB);
            X[k] = x < 0 ? 0 : x > XM ? XM : x;
            Y[k] = y < 0 ? 0 : y > YM ? YM : y;
        }
        if (!ok || !raster_tri_tiles(c, X, Y, r)) continue;
        for (int ty = r[2]; ty <= r[3]; ty++) /* one pass per tile, as the renderer does */
            for (int tx = r[0]; tx <= r[1]; tx++) raster_tri(c, &tg, tx * c->T, ty * c->T, X, Y, d, t);
    }
    free(c);
    return CG_OK;
}
