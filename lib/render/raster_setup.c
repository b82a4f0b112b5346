/* raster_setup.c - the rasterizer's scene setup: triangulating polygons,
 * matrices, material / light / background constants, the vertex pass, BVH
 * culling of the visible set, and the camera helpers. */
#include "cg_raster_internal.h"
#include "cg_bvh.h"
#include "cg_triangulate.h"

#include <stdlib.h>
#include <string.h>

static int is_zero3(const float *v) { return !v[0] && !v[1] && !v[2]; }

/* ---- triangles, matrices, shading constants ------------------------------ */

/* Triangles: the corners themselves, or the library's triangulation of
 * polygons (cg_triangulate: a big polygon as a strip of short
 * triangles, not a fan whose every triangle spans it). */
cg_result raster_setup_triangles(raster_ctx *c, uint32_t **owned_out) {
    const cg_scene *s = c->s;
    uint32_t *owned = NULL;
    if (!s->offsets) {
        c->tris = s->corners;
        c->ntris = s->nf;
    } else {
        uint64_t nt = 0;
        for (uint32_t f = 0; f < s->nf; f++) {
            uint32_t k = s->offsets[f + 1] - s->offsets[f];
            if (k >= 3) nt += k - 2;
        }
        if (nt >= 0x7fffffffu) return CG_ERR_INVALID;
        owned = malloc((nt ? nt : 1) * 3 * sizeof *owned);
        if (!owned) return CG_ERR_NOMEM;
        uint32_t *w = owned;
        cg_tri_scratch ts = {NULL, 0};
        for (uint32_t f = 0; f < s->nf; f++) {
            const uint32_t *fc = s->corners + s->offsets[f];
            uint32_t k = s->offsets[f + 1] - s->offsets[f];
            if (k < 3) continue;
            int inside = 1; /* indices out of range are dropped later, triangle by triangle */
            for (uint32_t i = 0; i < k && inside; i++) inside = fc[i] < s->nv;
            if (k == 3 || !inside || cg_triangulate_polygon(s->pos, fc, k, w, &ts, NULL, NULL) == (size_t)-1)
                for (uint32_t i = 1; i + 1 < k; i++) w[3 * (i - 1)] = fc[0], w[3 * (i - 1) + 1] = fc[i], w[3 * (i - 1) + 2] = fc[i + 1];
            w += 3 * (size_t)(k - 2);
        }
        cg_tri_scratch_free(&ts);
        c->tris = owned;
        c->ntris = (uint32_t)nt;
    }
    *owned_out = owned;
    if (c->ntris >= 0x7fffffffu) return CG_ERR_INVALID;
    return CG_OK;
}

/* Matrices. */
void raster_setup_view(raster_ctx *c, const cg_camera *cam) {
    const cg_scene *s = c->s;
    const cg_render_options *opt = c->o;
    cg_mat4 model = s->model;
    int zero = 1;
    for (int k = 0; k < 16; k++) zero &= model.m[k] == 0;
    if (zero) model = cg_mat4_identity();
    cg_mat4 mv = cg_mat4_mul(&cam->view, &model);
    cg_mat4 mvp = cg_mat4_mul(&cam->proj, &mv);
    memcpy(c->mvp, mvp.m, sizeof c->mvp);
    for (int k = 0; k < 16; k++) c->mvpf[k] = (float)mvp.m[k];
    memcpy(c->proj, cam->proj.m, sizeof c->proj);
    for (int col = 0; col < 4; col++)
        for (int r = 0; r < 3; r++) c->mv[col * 3 + r] = (float)mv.m[col * 4 + r];
    double nm[9];
    cg_mat4_normal_matrix(&mv, nm);
    for (int k = 0; k < 9; k++) c->nm[k] = (float)nm[k];
    c->use_nrm = s->nrm != NULL;
    c->use_col = s->col && !opt->no_vertex_colors;
}

/* Material and lights. */
void raster_setup_shading(raster_ctx *c) {
    const cg_render_options *opt = c->o;
    cg_material mat = opt->material;
    if (is_zero3(mat.color)) mat.color[0] = 0.72f, mat.color[1] = 0.77f, mat.color[2] = 0.85f;
    if (mat.roughness <= 0) mat.roughness = 0.45f;
    if (mat.roughness > 1) mat.roughness = 1;
    if (mat.roughness < 0.03f) mat.roughness = 0.03f;
    c->rough = mat.roughness;
    c->metal = mat.metalness < 0 ? 0 : mat.metalness > 1 ? 1 : mat.metalness;
    for (int k = 0; k < 3; k++) c->albedo[k] = srgb_to_linear(mat.color[k]);
    float ior = mat.ior > 0 ? mat.ior : 1.5f;
    float f0d = (ior - 1) / (ior + 1);
    f0d *= f0d;
    for (int k = 0; k < 3; k++) c->f0[k] = f0d * (1 - c->metal) + c->albedo[k] * c->metal;
    c->ks = mat.specular > 0 ? mat.specular : 0.14f;
    float a = c->rough * c->rough;
    c->shin = 2.0f / (a * a) - 2.0f;
    if (c->shin < 1) c->shin = 1;
    if (c->shin > 4096) c->shin = 4096;
    c->spec_cut = expf(logf(1e-4f) / c->shin);
    if (opt->nlights > 0) {
        c->nl = opt->nlights > 3 ? 3 : opt->nlights;
        memcpy(c->L, opt->lights, sizeof c->L[0] * c->nl);
    } else { /* key light above left of the camera, weaker fill from the right */
        c->nl = 2;
        c->L[0] = (cg_light){{-0.45f, 0.55f, 0.70f}, {0.95f, 0.93f, 0.90f}};
        c->L[1] = (cg_light){{0.65f, 0.05f, 0.75f}, {0.30f, 0.32f, 0.36f}};
    }
    for (int i = 0; i < c->nl; i++) norm3(c->L[i].dir);
    if (!opt->no_ambient && is_zero3(opt->ambient)) c->amb[0] = 0.10f, c->amb[1] = 0.10f, c->amb[2] = 0.11f;
    else memcpy(c->amb, opt->ambient, sizeof c->amb);
    c->fast = opt->shading == CG_SHADE_BLINN_PHONG && c->use_nrm && !c->use_col;
    {
        float dw = c->metal > 0 ? 1.0f - c->metal : 1.0f, sc = c->ks * (c->shin + 8) * (1.0f / 8);
        for (int k = 0; k < 3; k++) c->famb[k] = c->amb[k] * (c->albedo[k] * dw + c->f0[k] * 0.5f);
        for (int i = 0; i < c->nl; i++)
            for (int k = 0; k < 3; k++)
                c->fdiff[i][k] = c->L[i].color[k] * c->albedo[k] * dw, c->fspec[i][k] = c->L[i].color[k] * sc;
    }
    if (is_zero3(opt->bg_top) && is_zero3(opt->bg_bottom)) {
        float t[3] = {0.96f, 0.96f, 0.97f}, b[3] = {0.80f, 0.81f, 0.84f};
        for (int k = 0; k < 3; k++) c->bgt[k] = srgb_to_linear(t[k]), c->bgb[k] = srgb_to_linear(b[k]);
    } else {
        for (int k = 0; k < 3; k++)
            c->bgt[k] = srgb_to_linear(opt->bg_top[k]), c->bgb[k] = srgb_to_linear(opt->bg_bottom[k]);
    }
    for (int i = 0; i < 4096; i++) {
        float v = i / 4095.0f;
        float sv = v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1 / 2.4f) - 0.055f;
        c->lut[i] = (uint8_t)lrintf(sv * 255.0f);
    }
}

/* ---- vertex pass --------------------------------------------------------- */

void raster_vertex_pass(raster_ctx *c, int t) {
    const cg_scene *s = c->s;
    uint32_t lo = (uint32_t)((uint64_t)s->nv * t / c->nthreads);
    uint32_t hi = (uint32_t)((uint64_t)s->nv * (t + 1) / c->nthreads);
    const float W = (float)c->W, H = (float)c->H;
    const int32_t XM = c->W * SUB, YM = c->H * SUB;
    for (uint32_t v = lo; v < hi; v++) {
        float cl[4];
        clip_of(c, s->pos + 3 * (size_t)v, cl);
        float cx = cl[0], cy = cl[1], cz = cl[2], cw = cl[3];
        unsigned oc;
        if (!(isfinite(cx) && isfinite(cy) && isfinite(cz) && isfinite(cw))) oc = OC_NAN;
        else
            oc = (unsigned)(cx < -cw) << 0 | (unsigned)(cx > cw) << 1 | (unsigned)(cy < -cw) << 2 |
                 (unsigned)(cy > cw) << 3 | (unsigned)(cz < -cw) << 4 | (unsigned)(cz > cw) << 5 |
                 (unsigned)(cw <= 0) << 4;
        c->v[v].oc = oc;
        if (!oc) {
            float iw = 1.0f / cw;
            float sx = (cx * iw * 0.5f + 0.5f) * W, sy = (cy * iw * 0.5f + 0.5f) * H;
            int32_t X = (int32_t)lrintf(sx * SUB), Y = (int32_t)lrintf(sy * SUB);
            c->v[v].X = X < 0 ? 0 : X > XM ? XM : X;
            c->v[v].Y = Y < 0 ? 0 : Y > YM ? YM : Y;
            c->v[v].d = c->ortho ? (1.0f - cz * iw) * 0.5f : iw;
        }
    }
}

/* ---- BVH culling ------------------------------------------------------------- */


int raster_cull_test(const float mn[3], const float mx[3], void *user) {
    const raster_cull_ctx *u = user;
    const raster_ctx *c = u->c;
    unsigned all = 0x3f, any = 0;
    float x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int k = 0; k < 8; k++) {
        float p[3] = {k & 1 ? mx[0] : mn[0], k & 2 ? mx[1] : mn[1], k & 4 ? mx[2] : mn[2]}, cl[4];
        clip_of(c, p, cl);
        unsigned oc = (unsigned)(cl[0] < -cl[3]) | (unsigned)(cl[0] > cl[3]) << 1 | (unsigned)(cl[1] < -cl[3]) << 2 |
                      (unsigned)(cl[1] > cl[3]) << 3 | (unsigned)(cl[2] < -cl[3]) << 4 |
                      (unsigned)(cl[2] > cl[3]) << 5 | (unsigned)(!(cl[3] > 0)) << 4;
        all &= oc, any |= oc;
        if (!oc) {
            float sx = (cl[0] / cl[3] * 0.5f + 0.5f) * c->W, sy = (cl[1] / cl[3] * 0.5f + 0.5f) * c->H;
            x0 = fminf(x0, sx), x1 = fmaxf(x1, sx), y0 = fminf(y0, sy), y1 = fmaxf(y1, sy);
        }
    }
    if (all) return CG_CULL_OUT;
    if (any) return CG_CULL_PARTIAL;
    /* Inside: the projected box bounds every triangle in it (convexity),
     * so no sample centre in it means nothing to draw. */
    int32_t X0 = (int32_t)lrintf(x0 * SUB), X1 = (int32_t)lrintf(x1 * SUB);
    int32_t Y0 = (int32_t)lrintf(y0 * SUB), Y1 = (int32_t)lrintf(y1 * SUB);
    if (sample_lo(X0 - 1) > sample_hi(X1 + 1) || sample_lo(Y0 - 1) > sample_hi(Y1 + 1)) return CG_CULL_OUT;
    /* Small on screen: look deeper, where whole subtrees fall between
     * sample centres; large: take it all without more tests. */
    return X1 - X0 < 8 * SUB && Y1 - Y0 < 8 * SUB ? CG_CULL_PARTIAL : CG_CULL_IN;
}

void raster_cull_leaf(const uint32_t *tris, uint32_t n, void *user) {
    raster_cull_ctx *u = user;
    if (u->nomem) return;
    if (u->n + n > u->cap) {
        uint32_t cap = u->cap ? u->cap : 1024;
        while (cap < u->n + n) cap *= 2;
        uint32_t *v = realloc(u->vis, cap * sizeof *v);
        if (!v) {
            u->nomem = 1;
            return;
        }
        u->vis = v, u->cap = cap;
    }
    memcpy(u->vis + u->n, tris, n * sizeof *tris);
    u->n += n;
}

/* ---- camera helpers ---------------------------------------------------------- */

int cg_bounding_sphere(const float *pos, uint32_t nv, double center[3], double *radius) {
    /* Centre of the bounding box, radius to the farthest vertex: simple,
     * within 15% of optimal on real meshes, and deterministic. */
    double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint32_t n = 0;
    for (uint32_t v = 0; v < nv; v++) {
        const float *p = pos + 3 * (size_t)v;
        if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) continue;
        for (int k = 0; k < 3; k++) {
            if (p[k] < mn[k]) mn[k] = p[k];
            if (p[k] > mx[k]) mx[k] = p[k];
        }
        n++;
    }
    if (!n) {
        center[0] = center[1] = center[2] = 0;
        *radius = 1;
        return 0;
    }
    for (int k = 0; k < 3; k++) center[k] = 0.5 * (mn[k] + mx[k]);
    double r2 = 0;
    for (uint32_t v = 0; v < nv; v++) {
        const float *p = pos + 3 * (size_t)v;
        if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) continue;
        double dx = p[0] - center[0], dy = p[1] - center[1], dz = p[2] - center[2];
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > r2) r2 = d2;
    }
    *radius = sqrt(r2);
    if (!(*radius > 0)) *radius = 1;
    return 1;
}

cg_camera cg_camera_fit_sphere(const double center[3], double radius, const double dir[3],
                               const double up[3], double fovy, double aspect, int ortho) {
    cg_camera cam;
    if (!(fovy > 0 && fovy < 3.1)) fovy = 30.0 * 3.14159265358979 / 180.0;
    if (!(aspect > 0)) aspect = 1;
    if (!(radius > 0)) radius = 1;
    double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double d[3] = {0, 0, 1};
    if (l > 0) d[0] = dir[0] / l, d[1] = dir[1] / l, d[2] = dir[2] / l;
    /* The narrower of the two fields of view must hold the sphere. */
    double half = fovy / 2;
    double halfx = atan(tan(half) * aspect);
    double fit = half < halfx ? half : halfx;
    double dist = radius * 1.04 / sin(fit);
    double eye[3] = {center[0] + d[0] * dist, center[1] + d[1] * dist, center[2] + d[2] * dist};
    double upv[3] = {up[0], up[1], up[2]};
    /* up parallel to the view direction: pick another. */
    double cx = d[1] * upv[2] - d[2] * upv[1], cy = d[2] * upv[0] - d[0] * upv[2], cz = d[0] * upv[1] - d[1] * upv[0];
    if (cx * cx + cy * cy + cz * cz < 1e-12) upv[0] = 0, upv[1] = 0, upv[2] = d[1] > 0 ? -1 : 1;
    cam.view = cg_mat4_lookat(eye, center, upv);
    double zn = dist - radius * 1.1, zf = dist + radius * 1.1;
    if (zn < dist * 1e-3) zn = dist * 1e-3;
    if (ortho) {
        double h = radius * 1.04, w = h;
        if (aspect >= 1) w = h * aspect;
        else h = w / aspect;
        cam.proj = cg_mat4_ortho(-w, w, -h, h, zn, zf);
    } else {
        cam.proj = cg_mat4_perspective(fovy, aspect, zn, zf);
    }
    cam.ortho = ortho;
    return cam;
}
