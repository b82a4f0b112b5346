/* raster_shade.c - the rasterizer's per-tile passes: rasterizing binned
 * triangles into depth / triangle-id samples, the wireframe, line and point
 * overlays, and deferred shading and resolve (four pixels at a time in SSE2
 * lanes where possible). */
#include "cg_raster_internal.h"

#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* ---- rasterization -------------------------------------------------------- */

static const xtri *get_xtri(const raster_ctx *c, uint32_t k) {
    for (int t = 0; t < c->nthreads; t++)
        if (k < c->xbase[t + 1]) return &c->t[t].x[k - c->xbase[t]];
    return NULL;
}

/* The samples 0..n of a row (offsets from its first) where every edge
 * function e[k] + t * sx[k] is >= 0: [*lo, *hi], or 0 when none. */
static inline int row_span(const int64_t e[3], const int64_t sx[3], int n, int *lo, int *hi) {
    int64_t a = 0, b = n;
    for (int k = 0; k < 3; k++) {
        if (sx[k] > 0) {
            if (e[k] < 0) {
                int64_t t = (-e[k] + sx[k] - 1) / sx[k];
                if (t > a) a = t;
            }
        } else if (sx[k] < 0) {
            if (e[k] < 0) return 0;
            int64_t t = e[k] / -sx[k];
            if (t < b) b = t;
        } else if (e[k] < 0) {
            return 0;
        }
    }
    if (a > b) return 0;
    *lo = (int)a, *hi = (int)b;
    return 1;
}

/* Rasterize into tg the part of a triangle inside the tile at (tx0, ty0). */
void raster_tri(const raster_ctx *c, const target *tg, int tx0, int ty0, const int32_t Xi[3],
                       const int32_t Yi[3], const float di[3], uint32_t id) {
    int32_t X[3] = {Xi[0], Xi[1], Xi[2]}, Y[3] = {Yi[0], Yi[1], Yi[2]};
    float d[3] = {di[0], di[1], di[2]};
    int64_t area = (int64_t)(X[1] - X[0]) * (Y[2] - Y[0]) - (int64_t)(Y[1] - Y[0]) * (X[2] - X[0]);
    if (area == 0) return;
    if (area < 0) { /* back face: make it counter-clockwise, remember */
        int32_t tx = X[1]; X[1] = X[2]; X[2] = tx;
        int32_t ty = Y[1]; Y[1] = Y[2]; Y[2] = ty;
        float td = d[1]; d[1] = d[2]; d[2] = td;
        area = -area;
        id |= BACK_BIT;
    }
    int32_t xmin = X[0], xmax = X[0], ymin = Y[0], ymax = Y[0];
    for (int k = 1; k < 3; k++) {
        if (X[k] < xmin) xmin = X[k];
        if (X[k] > xmax) xmax = X[k];
        if (Y[k] < ymin) ymin = Y[k];
        if (Y[k] > ymax) ymax = Y[k];
    }
    int i0 = sample_lo(xmin), i1 = sample_hi(xmax), j0 = sample_lo(ymin), j1 = sample_hi(ymax);
    if (i0 < tx0) i0 = tx0;
    if (j0 < ty0) j0 = ty0;
    if (i1 > tx0 + c->T - 1) i1 = tx0 + c->T - 1;
    if (j1 > ty0 + c->T - 1) j1 = ty0 + c->T - 1;
    if (i1 >= c->W) i1 = c->W - 1;
    if (j1 >= c->H) j1 = c->H - 1;
    if (i0 > i1 || j0 > j1) return;
    if (!c->count && xmax - xmin <= 64 * SUB && ymax - ymin <= 64 * SUB &&
        (tg->padded || (i0 == i1 && j0 == j1))) {
        /* Small triangle, the common case: edge functions fit in 32 bits
         * (|e| <= 2 * 2^14 * 2^14 inside a box of at most 64 samples).
         * Same functions and fill rule as the general path below. */
        const int32_t px = i0 * SUB + SUB / 2, py = j0 * SUB + SUB / 2;
        const int32_t dx0 = X[2] - X[1], dy0 = Y[2] - Y[1], dx1 = X[0] - X[2], dy1 = Y[0] - Y[2];
        const int32_t dx2 = X[1] - X[0], dy2 = Y[1] - Y[0];
        int32_t e0 = dx0 * (py - Y[1]) - dy0 * (px - X[1]) - !(dy0 < 0 || (dy0 == 0 && dx0 < 0));
        int32_t e1 = dx1 * (py - Y[2]) - dy1 * (px - X[2]) - !(dy1 < 0 || (dy1 == 0 && dx1 < 0));
        int32_t e2 = dx2 * (py - Y[0]) - dy2 * (px - X[0]) - !(dy2 < 0 || (dy2 == 0 && dx2 < 0));
        /* Depth plane in sample units. */
        const float ia = (SUB * (float)SUB) / (float)area, k = 1.0f / SUB;
        const float fx1 = (X[1] - X[0]) * k, fy1 = (Y[1] - Y[0]) * k, fx2 = (X[2] - X[0]) * k, fy2 = (Y[2] - Y[0]) * k;
        const float d1 = d[1] - d[0], d2 = d[2] - d[0];
        const float dzdx = (d1 * fy2 - d2 * fy1) * ia, dzdy = (d2 * fx1 - d1 * fx2) * ia;
        const float zrow = d[0] + dzdx * ((px - X[0]) * k) + dzdy * ((py - Y[0]) * k);
        const size_t stride = (size_t)tg->stride;
        if (i0 == i1 && j0 == j1) { /* one sample: most triangles of dense meshes */
            if ((e0 | e1 | e2) >= 0) {
                size_t idx = (size_t)(j0 - tg->oy) * stride + (size_t)(i0 - tg->ox);
                if (zrow > tg->z[idx]) tg->z[idx] = zrow, tg->id[idx] = id;
            }
            return;
        }
#if defined(__SSE2__)
        /* Four samples at a time; the buffer is private and padded, so
         * lanes past the box are read and written back unchanged. */
        const __m128i lane = _mm_set_epi32(3, 2, 1, 0), minus1 = _mm_set1_epi32(-1);
        const int32_t sx0 = -dy0 * SUB, sx1 = -dy1 * SUB, sx2 = -dy2 * SUB;
        __m128i r0 = _mm_add_epi32(_mm_set1_epi32(e0), _mm_set_epi32(3 * sx0, 2 * sx0, sx0, 0));
        __m128i r1 = _mm_add_epi32(_mm_set1_epi32(e1), _mm_set_epi32(3 * sx1, 2 * sx1, sx1, 0));
        __m128i r2 = _mm_add_epi32(_mm_set1_epi32(e2), _mm_set_epi32(3 * sx2, 2 * sx2, sx2, 0));
        const __m128i s0 = _mm_set1_epi32(4 * sx0), s1 = _mm_set1_epi32(4 * sx1), s2 = _mm_set1_epi32(4 * sx2);
        const __m128i t0 = _mm_set1_epi32(dx0 * SUB), t1 = _mm_set1_epi32(dx1 * SUB), t2 = _mm_set1_epi32(dx2 * SUB);
        const __m128 dz4 = _mm_set1_ps(4 * dzdx), dzy = _mm_set1_ps(dzdy);
        __m128 zr = _mm_add_ps(_mm_set1_ps(zrow), _mm_mul_ps(_mm_set_ps(3, 2, 1, 0), _mm_set1_ps(dzdx)));
        const __m128i idv = _mm_set1_epi32((int32_t)id);
        const int n = i1 - i0 + 1;
        const __m128i last = _mm_cmpgt_epi32(_mm_set1_epi32(((n - 1) & 3) + 1), lane); /* lanes of the last step */
        float *zb = tg->z + (size_t)(j0 - tg->oy) * stride + (size_t)(i0 - tg->ox);
        uint32_t *ib = tg->id + (size_t)(j0 - tg->oy) * stride + (size_t)(i0 - tg->ox);
        for (int j = j0; j <= j1; j++, zb += stride, ib += stride) {
            __m128i a0 = r0, a1 = r1, a2 = r2;
            __m128 z = zr;
            for (int i = 0; i < n; i += 4) {
                __m128i in = _mm_cmpgt_epi32(_mm_or_si128(_mm_or_si128(a0, a1), a2), minus1);
                if (i + 4 >= n) in = _mm_and_si128(in, last);
                if (_mm_movemask_epi8(in)) {
                    __m128 zo = _mm_loadu_ps(zb + i);
                    __m128i m = _mm_and_si128(in, _mm_castps_si128(_mm_cmpgt_ps(z, zo)));
                    __m128 mz = _mm_castsi128_ps(m);
                    _mm_storeu_ps(zb + i, _mm_or_ps(_mm_and_ps(mz, z), _mm_andnot_ps(mz, zo)));
                    __m128i io = _mm_loadu_si128((const __m128i *)(ib + i));
                    _mm_storeu_si128((__m128i *)(ib + i), _mm_or_si128(_mm_and_si128(m, idv), _mm_andnot_si128(m, io)));
                }
                a0 = _mm_add_epi32(a0, s0), a1 = _mm_add_epi32(a1, s1), a2 = _mm_add_epi32(a2, s2);
                z = _mm_add_ps(z, dz4);
            }
            r0 = _mm_add_epi32(r0, t0), r1 = _mm_add_epi32(r1, t1), r2 = _mm_add_epi32(r2, t2);
            zr = _mm_add_ps(zr, dzy);
        }
        return;
#endif
    }
    /* Edge k is opposite vertex k: from v[k+1] to v[k+2].  Top-left rule:
     * samples exactly on an edge belong to it only if it is a left edge
     * (going down, y up) or a top edge (horizontal, going left). */
    int64_t e[3], sx[3], sy[3];
    const int64_t px = (int64_t)i0 * SUB + SUB / 2, py = (int64_t)j0 * SUB + SUB / 2;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int64_t dx = X[b] - X[a], dy = Y[b] - Y[a];
        int topleft = dy < 0 || (dy == 0 && dx < 0);
        e[k] = dx * (py - Y[a]) - dy * (px - X[a]) + (topleft ? 0 : -1);
        sx[k] = -dy * SUB;
        sy[k] = dx * SUB;
    }
    if (c->count) {
        for (int j = j0; j <= j1; j++) {
            int lo, hi;
            if (row_span(e, sx, i1 - i0, &lo, &hi))
                for (int i = i0 + lo; i <= i0 + hi; i++) {
                    uint8_t *n = &c->count[(size_t)j * c->W + i];
                    if (*n < 255) (*n)++;
                }
            e[0] += sy[0], e[1] += sy[1], e[2] += sy[2];
        }
        return;
    }
    /* Depth plane in sample units. */
    float fa = (float)area / (SUB * (float)SUB);
    float x0 = X[0] * (1.0f / SUB), y0 = Y[0] * (1.0f / SUB);
    float x1 = X[1] * (1.0f / SUB) - x0, y1 = Y[1] * (1.0f / SUB) - y0;
    float x2 = X[2] * (1.0f / SUB) - x0, y2 = Y[2] * (1.0f / SUB) - y0;
    float d1 = d[1] - d[0], d2 = d[2] - d[0];
    float dzdx = (d1 * y2 - d2 * y1) / fa, dzdy = (d2 * x1 - d1 * x2) / fa;
    float zrow = d[0] + dzdx * (i0 + 0.5f - x0) + dzdy * (j0 + 0.5f - y0);
    const size_t stride = (size_t)tg->stride;
    if (i0 == i1 && j0 == j1) { /* one sample: the common case for dense meshes */
        if ((e[0] | e[1] | e[2]) >= 0) {
            size_t idx = (size_t)(j0 - tg->oy) * stride + (size_t)(i0 - tg->ox);
            if (zrow > tg->z[idx]) tg->z[idx] = zrow, tg->id[idx] = id;
        }
        return;
    }
    /* Row by row, only over the samples inside (row_span: the same edge
     * functions, solved for the row's first and last covered sample), so a
     * long thin triangle across a tile costs its rows, not the tile. */
    for (int j = j0; j <= j1; j++) {
        int lo, hi;
        if (row_span(e, sx, i1 - i0, &lo, &hi)) {
            float z = zrow + dzdx * (float)lo;
            float *zb = tg->z + (size_t)(j - tg->oy) * stride - tg->ox;
            uint32_t *ib = tg->id + (size_t)(j - tg->oy) * stride - tg->ox;
            for (int i = i0 + lo; i <= i0 + hi; i++) {
                /* Branch-free: the depth test is data the predictor
                 * cannot learn on small triangles. */
                float zo = zb[i];
                uint32_t io = ib[i];
                int m = z > zo;
                zb[i] = m ? z : zo;
                ib[i] = m ? id : io;
                z += dzdx;
            }
        }
        e[0] += sy[0], e[1] += sy[1], e[2] += sy[2];
        zrow += dzdy;
    }
}

static void raster_tile(const raster_ctx *c, const target *tg, int tile) {
    int tx0 = (tile % c->tx) * c->T, ty0 = (tile / c->tx) * c->T;
    uint64_t a = c->binstart[(size_t)tile * c->nthreads], b = c->binstart[(size_t)(tile + 1) * c->nthreads];
    for (uint64_t k = a; k < b; k++) {
        uint32_t e = c->binv[k];
        if (e < c->ntris) {
            const uint32_t *v = c->tris + 3 * (size_t)e;
            const svert *s0 = &c->v[v[0]], *s1 = &c->v[v[1]], *s2 = &c->v[v[2]];
            int32_t X[3] = {s0->X, s1->X, s2->X};
            int32_t Y[3] = {s0->Y, s1->Y, s2->Y};
            float d[3] = {s0->d, s1->d, s2->d};
            raster_tri(c, tg, tx0, ty0, X, Y, d, e);
        } else {
            /* Which thread binned it: the slot range tells. */
            int th = 0;
            while (th + 1 < c->nthreads && k >= c->binstart[(size_t)tile * c->nthreads + th + 1]) th++;
            const xtri *x = &c->t[th].x[e - c->ntris];
            raster_tri(c, tg, tx0, ty0, x->X, x->Y, x->d, c->ntris + c->xbase[th] + (e - c->ntris));
        }
    }
}
static void xform_clip(const double *M, const float *p, double out[4]) {
    double x = p[0], y = p[1], z = p[2];
    for (int r = 0; r < 4; r++) out[r] = M[r] * x + M[4 + r] * y + M[8 + r] * z + M[12 + r];
}

/* Clip-space point to sample coordinates and reverse depth. */
static void to_screen(const raster_ctx *c, const double cl[4], double *sx, double *sy, double *d) {
    double iw = 1.0 / cl[3];
    *sx = (cl[0] * iw * 0.5 + 0.5) * c->W;
    *sy = (cl[1] * iw * 0.5 + 0.5) * c->H;
    *d = c->ortho ? (1.0 - cl[2] * iw) * 0.5 : iw;
}

static void plot(raster_ctx *c, int i, int j, double d, float bias, uint8_t pal) {
    if (i < 0 || j < 0 || i >= c->W || j >= c->H) return;
    size_t idx = (size_t)j * c->W + i;
    double scale = c->ortho ? 1.0 : d;
    if (d + bias * scale >= c->gz[idx]) c->ov[idx] = pal;
}

static void draw_segment(raster_ctx *c, const float *p0, const float *p1, float half, float bias, uint8_t pal) {
    double a[4], b[4];
    xform_clip(c->mvp, p0, a);
    xform_clip(c->mvp, p1, b);
    double t0 = 0, t1 = 1;
    for (int p = 0; p < 6; p++) { /* Liang-Barsky in homogeneous clip space */
        float fa[4] = {(float)a[0], (float)a[1], (float)a[2], (float)a[3]};
        float fb[4] = {(float)b[0], (float)b[1], (float)b[2], (float)b[3]};
        double da = raster_plane_dist(fa, p), db = raster_plane_dist(fb, p);
        if (da < 0 && db < 0) return;
        if (da < 0) { double t = da / (da - db); if (t > t0) t0 = t; }
        else if (db < 0) { double t = da / (da - db); if (t < t1) t1 = t; }
        if (!(t0 <= t1)) return;
    }
    double ca[4], cb[4];
    for (int k = 0; k < 4; k++) ca[k] = a[k] + t0 * (b[k] - a[k]), cb[k] = a[k] + t1 * (b[k] - a[k]);
    double x0, y0, d0, x1, y1, d1;
    to_screen(c, ca, &x0, &y0, &d0);
    to_screen(c, cb, &x1, &y1, &d1);
    double dx = x1 - x0, dy = y1 - y0, len = fmax(fabs(dx), fabs(dy));
    int steps = (int)ceil(len) + 1;
    if (steps > 4 * (c->W + c->H)) steps = 4 * (c->W + c->H);
    int major_x = fabs(dx) >= fabs(dy);
    /* Samples whose centre lies within half of the line's centre, across
     * the minor axis. */
    for (int s = 0; s <= steps; s++) {
        double t = (double)s / steps;
        double x = x0 + t * dx, y = y0 + t * dy, d = d0 + t * (d1 - d0);
        double m = major_x ? y : x;
        int lo = (int)ceil(m - half - 0.5), hi = (int)floor(m + half - 0.5);
        int a = (int)floor(major_x ? x : y);
        for (int k = lo; k <= hi; k++) {
            if (major_x) plot(c, a, k, d, bias, pal);
            else plot(c, k, a, d, bias, pal);
        }
    }
}

static void draw_point(raster_ctx *c, const float *p, float rad, float bias, uint8_t pal) {
    double a[4];
    xform_clip(c->mvp, p, a);
    float fa[4] = {(float)a[0], (float)a[1], (float)a[2], (float)a[3]};
    for (int k = 0; k < 6; k++)
        if (raster_plane_dist(fa, k) < 0) return;
    double x, y, d;
    to_screen(c, a, &x, &y, &d);
    int r = (int)ceilf(rad);
    for (int j = -r; j <= r; j++)
        for (int i = -r; i <= r; i++) {
            double px = floor(x) + i + 0.5 - x, py = floor(y) + j + 0.5 - y;
            if (px * px + py * py <= (double)rad * rad)
                plot(c, (int)floor(x) + i, (int)floor(y) + j, d, bias, pal);
        }
}

void raster_overlay_pass(raster_ctx *c) {
    const cg_scene *s = c->s;
    const cg_render_options *o = c->o;
    float bias = o->depth_bias > 0 ? o->depth_bias : 0.004f;
    int pal = 1;
    if (o->wireframe) {
        float half = 0.5f * c->S; /* one output pixel wide */
        for (uint32_t i = 0; i < c->ntris; i++) {
            const uint32_t *v = c->tris + 3 * (size_t)i;
            if (v[0] >= s->nv || v[1] >= s->nv || v[2] >= s->nv) continue;
            for (int k = 0; k < 3; k++) {
                uint32_t a = v[k], b = v[(k + 1) % 3];
                draw_segment(c, s->pos + 3 * (size_t)a, s->pos + 3 * (size_t)b, half, bias, (uint8_t)pal);
            }
        }
        const float *wc = o->wire_color;
        float def[3] = {0.15f, 0.17f, 0.2f};
        if (!wc[0] && !wc[1] && !wc[2]) wc = def;
        for (int k = 0; k < 3; k++) c->ovcol[pal][k] = srgb_to_linear(wc[k]);
        pal++;
    }
    for (uint32_t l = 0; l < s->nlines && pal < 256; l++, pal++) {
        const cg_lines *L = &s->lines[l];
        const float *P = L->pos ? L->pos : s->pos;
        float half = 0.5f * (L->width > 0 ? L->width : 1.5f) * c->S;
        for (int k = 0; k < 3; k++) c->ovcol[pal][k] = srgb_to_linear(L->color[k]);
        for (uint32_t i = 0; i < L->n; i++) {
            uint32_t a = L->pairs ? L->pairs[2 * i] : 2 * i, b = L->pairs ? L->pairs[2 * i + 1] : 2 * i + 1;
            if (!L->pos && (a >= s->nv || b >= s->nv)) continue;
            draw_segment(c, P + 3 * (size_t)a, P + 3 * (size_t)b, half, bias * 2, (uint8_t)pal);
        }
    }
    for (uint32_t l = 0; l < s->npoints && pal < 256; l++, pal++) {
        const cg_points *Q = &s->points[l];
        const float *P = Q->pos ? Q->pos : s->pos;
        float r = (Q->radius > 0 ? Q->radius : 3.0f) * c->S;
        for (int k = 0; k < 3; k++) c->ovcol[pal][k] = srgb_to_linear(Q->color[k]);
        for (uint32_t i = 0; i < Q->n; i++) {
            uint32_t a = Q->idx ? Q->idx[i] : i;
            if (!Q->pos && a >= s->nv) continue;
            draw_point(c, P + 3 * (size_t)a, r, bias * 4, (uint8_t)pal);
        }
    }
}

/* The common case, Blinn-Phong with vertex normals, no vertex colours, an
 * unclipped triangle: shade()'s arithmetic with the constants folded and
 * no per-option branches (it runs once per covered pixel). */
static inline void shade_fast(const raster_ctx *c, uint32_t id, float px, float py, float rgb[3], float nout[3]) {
    const uint32_t t = id & ~BACK_BIT;
    const uint32_t *v = c->tris + 3 * (size_t)t;
    const uint32_t v0 = v[0], v1 = v[1], v2 = v[2];
    const float k = 1.0f / SUB;
    const float x0 = c->v[v0].X * k, y0 = c->v[v0].Y * k, x1 = c->v[v1].X * k, y1 = c->v[v1].Y * k;
    const float x2 = c->v[v2].X * k, y2 = c->v[v2].Y * k;
    float q0 = 1, q1 = 1, q2 = 1;
    if (!c->ortho) q0 = c->v[v0].d, q1 = c->v[v1].d, q2 = c->v[v2].d;
    float l0 = ((x2 - x1) * (py - y1) - (y2 - y1) * (px - x1)) * q0;
    float l1 = ((x0 - x2) * (py - y2) - (y0 - y2) * (px - x2)) * q1;
    float l2 = ((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)) * q2;
    float sum = l0 + l1 + l2;
    float is = sum != 0 ? 1.0f / sum : 1.0f;
    l0 *= is, l1 *= is, l2 *= is;
    const float *p0 = c->s->pos + 3 * (size_t)v0, *p1 = c->s->pos + 3 * (size_t)v1, *p2 = c->s->pos + 3 * (size_t)v2;
    const float *n0 = c->s->nrm + 3 * (size_t)v0, *n1 = c->s->nrm + 3 * (size_t)v1, *n2 = c->s->nrm + 3 * (size_t)v2;
    float po[3], no[3], P[3], N[3];
    for (int j = 0; j < 3; j++) {
        po[j] = l0 * p0[j] + l1 * p1[j] + l2 * p2[j];
        no[j] = l0 * n0[j] + l1 * n1[j] + l2 * n2[j];
    }
    const float *M = c->mv, *NM = c->nm;
    for (int r = 0; r < 3; r++) {
        P[r] = M[r] * po[0] + M[3 + r] * po[1] + M[6 + r] * po[2] + M[9 + r];
        N[r] = NM[r] * no[0] + NM[3 + r] * no[1] + NM[6 + r] * no[2];
    }
    float nl2 = N[0] * N[0] + N[1] * N[1] + N[2] * N[2];
    float in = nl2 > 0 ? 1.0f / sqrtf(nl2) : 0.0f;
    if (id & BACK_BIT) in = -in;
    N[0] *= in, N[1] *= in, N[2] *= in;
    nout[0] = N[0], nout[1] = N[1], nout[2] = N[2];
    float V[3] = {0, 0, 1};
    if (!c->ortho) {
        float vl2 = P[0] * P[0] + P[1] * P[1] + P[2] * P[2];
        float iv = vl2 > 0 ? -1.0f / sqrtf(vl2) : 0.0f;
        V[0] = P[0] * iv, V[1] = P[1] * iv, V[2] = P[2] * iv;
    }
    float NV = N[0] * V[0] + N[1] * V[1] + N[2] * V[2];
    if (NV < 1e-3f) { /* silhouette: bend the normal back towards the eye */
        float b = 1e-3f - NV;
        for (int j = 0; j < 3; j++) N[j] += b * V[j];
        norm3(N);
    }
    float r0 = c->famb[0], r1 = c->famb[1], r2 = c->famb[2];
    for (int i = 0; i < c->nl; i++) {
        const float *Ld = c->L[i].dir;
        float NL = N[0] * Ld[0] + N[1] * Ld[1] + N[2] * Ld[2];
        if (NL <= 0) continue;
        float H[3] = {Ld[0] + V[0], Ld[1] + V[1], Ld[2] + V[2]};
        float hl2 = H[0] * H[0] + H[1] * H[1] + H[2] * H[2];
        float NH = hl2 > 0 ? (N[0] * H[0] + N[1] * H[1] + N[2] * H[2]) / sqrtf(hl2) : 0.0f;
        float sp = NH > c->spec_cut ? powf(NH, c->shin) * NL : 0.0f;
        r0 += NL * c->fdiff[i][0] + sp * c->fspec[i][0];
        r1 += NL * c->fdiff[i][1] + sp * c->fspec[i][1];
        r2 += NL * c->fdiff[i][2] + sp * c->fspec[i][2];
    }
    rgb[0] = r0, rgb[1] = r1, rgb[2] = r2;
}

/* Shade triangle id at sample position (px, py); writes linear rgb and the
 * view-space normal. */
static void shade(const raster_ctx *c, uint32_t id, float px, float py, float rgb[3], float nout[3]) {
    if (RASTER_IS_VOL_ID(id)) { /* a volume's sample: traced again here (raster_volume.c) */
        raster_volume_shade(c, id, px, py, rgb, nout);
        return;
    }
    if (c->fast && (id & ~BACK_BIT) < c->ntris) {
        shade_fast(c, id, px, py, rgb, nout);
        return;
    }
    int back = (id & BACK_BIT) != 0;
    uint32_t t = id & ~BACK_BIT;
    const uint32_t *v;
    float sx[3], sy[3], q[3], b[3];
    const xtri *x = NULL;
    if (t < c->ntris) {
        v = c->tris + 3 * (size_t)t;
        for (int k = 0; k < 3; k++) {
            sx[k] = c->v[v[k]].X * (1.0f / SUB), sy[k] = c->v[v[k]].Y * (1.0f / SUB);
            q[k] = c->ortho ? 1.0f : c->v[v[k]].d;
        }
    } else {
        x = get_xtri(c, t - c->ntris);
        v = c->tris + 3 * (size_t)x->src;
        for (int k = 0; k < 3; k++) {
            sx[k] = x->X[k] * (1.0f / SUB), sy[k] = x->Y[k] * (1.0f / SUB);
            q[k] = c->ortho ? 1.0f : x->d[k];
        }
    }
    /* Screen-space barycentrics, then perspective correction by 1/w. */
    float l[3], sum = 0;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, bb = (k + 2) % 3;
        l[k] = ((sx[bb] - sx[a]) * (py - sy[a]) - (sy[bb] - sy[a]) * (px - sx[a])) * q[k];
        sum += l[k];
    }
    if (sum == 0) sum = 1;
    for (int k = 0; k < 3; k++) l[k] /= sum;
    if (x) {
        for (int k = 0; k < 3; k++) b[k] = l[0] * x->b[0][k] + l[1] * x->b[1][k] + l[2] * x->b[2][k];
    } else {
        b[0] = l[0], b[1] = l[1], b[2] = l[2];
    }
    /* Interpolate in object space, transform once (both maps are linear). */
    const float *pos = c->s->pos;
    const float *p0 = pos + 3 * (size_t)v[0], *p1 = pos + 3 * (size_t)v[1], *p2 = pos + 3 * (size_t)v[2];
    float po[3], no[3], P[3], N[3];
    for (int k = 0; k < 3; k++) po[k] = b[0] * p0[k] + b[1] * p1[k] + b[2] * p2[k];
    const float *M = c->mv, *NM = c->nm;
    for (int r = 0; r < 3; r++) P[r] = M[r] * po[0] + M[3 + r] * po[1] + M[6 + r] * po[2] + M[9 + r];
    if (c->use_nrm && c->o->shading != CG_SHADE_FLAT) {
        const float *nr = c->s->nrm;
        const float *n0 = nr + 3 * (size_t)v[0], *n1 = nr + 3 * (size_t)v[1], *n2 = nr + 3 * (size_t)v[2];
        for (int k = 0; k < 3; k++) no[k] = b[0] * n0[k] + b[1] * n1[k] + b[2] * n2[k];
    } else {
        float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        no[0] = e1[1] * e2[2] - e1[2] * e2[1];
        no[1] = e1[2] * e2[0] - e1[0] * e2[2];
        no[2] = e1[0] * e2[1] - e1[1] * e2[0];
    }
    for (int r = 0; r < 3; r++) N[r] = NM[r] * no[0] + NM[3 + r] * no[1] + NM[6 + r] * no[2];
    norm3(N);
    if (back) N[0] = -N[0], N[1] = -N[1], N[2] = -N[2];
    nout[0] = N[0], nout[1] = N[1], nout[2] = N[2];
    if (c->o->shading == CG_SHADE_NORMALS) {
        for (int k = 0; k < 3; k++) rgb[k] = srgb_to_linear(N[k] * 0.5f + 0.5f);
        return;
    }
    float alb[3] = {c->albedo[0], c->albedo[1], c->albedo[2]};
    if (c->use_col) {
        const float *c0 = c->s->col + 4 * (size_t)v[0], *c1 = c->s->col + 4 * (size_t)v[1],
                    *c2 = c->s->col + 4 * (size_t)v[2];
        for (int k = 0; k < 3; k++) alb[k] = srgb_to_linear(b[0] * c0[k] + b[1] * c1[k] + b[2] * c2[k]);
    }
    raster_shade_lit(c, P, N, alb, c->use_col, rgb);
}

/* The lighting of shade(), for any surface point: view-space position P
 * and unit normal N (bent here towards the eye at silhouettes), linear
 * albedo alb; own_albedo: alb is the point's own colour, which metals take
 * as F0 too (vertex colours, a volume's colour). */
void raster_shade_lit(const raster_ctx *c, const float P[3], float N[3], const float alb[3], int own_albedo,
                      float rgb[3]) {
    float V[3] = {0, 0, 1};
    if (!c->ortho) V[0] = -P[0], V[1] = -P[1], V[2] = -P[2], norm3(V);
    float NV = dot3(N, V);
    /* Interpolated normals can face away at silhouettes: bend them back. */
    if (NV < 1e-3f) {
        float k = 1e-3f - NV;
        for (int j = 0; j < 3; j++) N[j] += k * V[j];
        norm3(N);
        NV = dot3(N, V);
        if (NV < 1e-4f) NV = 1e-4f;
    }
    float diffuse_w = c->metal > 0 ? 1.0f - c->metal : 1.0f;
    float f0[3] = {c->f0[0], c->f0[1], c->f0[2]};
    if (own_albedo && c->metal > 0)
        for (int k = 0; k < 3; k++) f0[k] = c->f0[k] * (1 - c->metal) + alb[k] * c->metal;
    for (int k = 0; k < 3; k++) rgb[k] = c->amb[k] * (alb[k] * diffuse_w + f0[k] * 0.5f);
    for (int i = 0; i < c->nl; i++) {
        const float *Ld = c->L[i].dir, *Lc = c->L[i].color;
        float NL = dot3(N, Ld);
        if (NL <= 0) continue;
        float spec[3] = {0, 0, 0}, kd = 1.0f;
        switch (c->o->shading) {
        case CG_SHADE_FLAT:
        case CG_SHADE_LAMBERT: break;
        case CG_SHADE_PHONG: {
            float R[3];
            for (int k = 0; k < 3; k++) R[k] = 2 * NL * N[k] - Ld[k];
            float RV = dot3(R, V);
            if (RV > c->spec_cut) {
                float s = c->ks * powf(RV, c->shin) / NL;
                spec[0] = spec[1] = spec[2] = s;
            }
            break;
        }
        case CG_SHADE_COOK_TORRANCE: {
            float H[3] = {Ld[0] + V[0], Ld[1] + V[1], Ld[2] + V[2]};
            norm3(H);
            float NH = dot3(N, H), VH = dot3(V, H);
            if (NH < 0) NH = 0;
            if (VH < 0) VH = 0;
            float a = c->rough * c->rough, a2 = a * a;
            float dn = NH * NH * (a2 - 1) + 1;
            float D = a2 / (PI_F * dn * dn);
            /* Height-correlated Smith visibility G / (4 NL NV). */
            float gv = NL * sqrtf(NV * NV * (1 - a2) + a2), gl = NV * sqrtf(NL * NL * (1 - a2) + a2);
            float Vis = 0.5f / (gv + gl);
            float fw = 1 - VH, fw5 = fw * fw * fw * fw * fw;
            float Fm = 0;
            for (int k = 0; k < 3; k++) {
                float F = f0[k] + (1 - f0[k]) * fw5;
                spec[k] = PI_F * D * Vis * F;
                Fm += F;
            }
            kd = 1 - Fm / 3;
            break;
        }
        default: { /* normalised Blinn-Phong */
            float H[3] = {Ld[0] + V[0], Ld[1] + V[1], Ld[2] + V[2]};
            norm3(H);
            float NH = dot3(N, H);
            if (NH > c->spec_cut) { /* below the cut (N.H)^n < 1e-4: no visible highlight */
                float s = c->ks * (c->shin + 8) * (1.0f / 8) * powf(NH, c->shin);
                spec[0] = spec[1] = spec[2] = s;
            }
            break;
        }
        }
        for (int k = 0; k < 3; k++)
            rgb[k] += Lc[k] * NL * (alb[k] * diffuse_w * kd + spec[k]);
    }
}

static uint8_t lin_to_srgb8(const uint8_t *lut, float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return lut[(int)(v * 4095.0f + 0.5f)];
}

/* Pixels inside one surface in the common case, four at a time:
 * shade_fast's arithmetic, operation for operation, in SSE2 lanes (the
 * vertex data is gathered per lane; powf becomes pow4).  Pixels are queued
 * as the tile is resolved and written when four are ready, and at the end
 * of the tile. */
typedef struct px_batch {
    uint32_t id[4];
    float px[4], py[4];
    size_t o[4];
    int cov[4];       /* covered samples of the pixel (of 4 at 2x2, else all) */
    float bg[4][3];   /* background colour of the rest, times their count */
    float inv;        /* 1 / samples per pixel */
    int n;
} px_batch;

#if defined(__SSE2__)
static inline __m128 sel(__m128 m, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
static inline __m128 dot3v(const __m128 a[3], const __m128 b[3]) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(a[0], b[0]), _mm_mul_ps(a[1], b[1])), _mm_mul_ps(a[2], b[2]));
}

/* Three floats at p + 3 * v as a vector (the fourth lane is junk); the
 * last record is read on its own, so nothing past the array is touched. */
static inline __m128 load3(const float *p, uint32_t v, uint32_t n) {
    const float *q = p + 3 * (size_t)v;
    return v + 1 < n ? _mm_loadu_ps(q) : _mm_set_ps(0.0f, q[2], q[1], q[0]);
}

/* x^y for x in (0, 1] and y >= 1, four lanes: exp2(y log2 x) by short
 * series (log of the mantissa reduced to [0.71, 1.41], exp2 of the
 * fraction reduced to [-1/2, 1/2]); relative error ~1e-6 against powf,
 * below what an 8-bit pixel shows. */
static inline __m128 pow4(__m128 x, __m128 y) {
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128i bits = _mm_castps_si128(x);
    const __m128i e = _mm_sub_epi32(_mm_srli_epi32(bits, 23), _mm_set1_epi32(127));
    __m128 m = _mm_castsi128_ps(_mm_or_si128(_mm_and_si128(bits, _mm_set1_epi32(0x007fffff)), _mm_set1_epi32(0x3f800000)));
    const __m128 big = _mm_cmpgt_ps(m, _mm_set1_ps(1.41421356f));
    m = sel(big, _mm_mul_ps(m, _mm_set1_ps(0.5f)), m);
    const __m128 ef = _mm_add_ps(_mm_cvtepi32_ps(e), _mm_and_ps(big, one));
    const __m128 t = _mm_div_ps(_mm_sub_ps(m, one), _mm_add_ps(m, one)), t2 = _mm_mul_ps(t, t);
    __m128 p = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1.0f / 7), t2), _mm_set1_ps(1.0f / 5));
    p = _mm_add_ps(_mm_mul_ps(p, t2), _mm_set1_ps(1.0f / 3));
    p = _mm_add_ps(_mm_mul_ps(p, t2), one); /* ln m = 2 t p */
    const __m128 l2 = _mm_add_ps(ef, _mm_mul_ps(_mm_set1_ps(2.88539008f), _mm_mul_ps(t, p)));
    const __m128 z = _mm_max_ps(_mm_mul_ps(y, l2), _mm_set1_ps(-126.0f));
    const __m128i zi = _mm_cvtps_epi32(z); /* nearest */
    const __m128 u = _mm_mul_ps(_mm_sub_ps(z, _mm_cvtepi32_ps(zi)), _mm_set1_ps(0.69314718f));
    __m128 q = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1.0f / 720), u), _mm_set1_ps(1.0f / 120));
    q = _mm_add_ps(_mm_mul_ps(q, u), _mm_set1_ps(1.0f / 24));
    q = _mm_add_ps(_mm_mul_ps(q, u), _mm_set1_ps(1.0f / 6));
    q = _mm_add_ps(_mm_mul_ps(q, u), _mm_set1_ps(0.5f));
    q = _mm_add_ps(_mm_mul_ps(q, u), one);
    q = _mm_add_ps(_mm_mul_ps(q, u), one);
    return _mm_mul_ps(q, _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(zi, _mm_set1_epi32(127)), 23)));
}

static void shade4_fast(const raster_ctx *c, const px_batch *b, float out[3][4]) {
    /* Gather: per triangle vertex, each lane's record loaded whole and the
     * four transposed into x / y / z (or X / Y / d) vectors. */
    const svert *sv = c->v;
    const float *pos = c->s->pos, *nrm = c->s->nrm;
    const uint32_t nv = c->s->nv;
    uint32_t vi[3][4];
    for (int l = 0; l < 4; l++) {
        const uint32_t *v = c->tris + 3 * (size_t)(b->id[l] & ~BACK_BIT);
        vi[0][l] = v[0], vi[1][l] = v[1], vi[2][l] = v[2];
    }
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), k = _mm_set1_ps(1.0f / SUB);
    const __m128 px = _mm_loadu_ps(b->px), py = _mm_loadu_ps(b->py);
    __m128 x[3], y[3], q[3], pv[3][3], nvv[3][3], L[3];
    for (int i = 0; i < 3; i++) {
        /* (SSE loads may alias any type.) */
        __m128 r0 = _mm_loadu_ps((const float *)(const void *)&sv[vi[i][0]]);
        __m128 r1 = _mm_loadu_ps((const float *)(const void *)&sv[vi[i][1]]);
        __m128 r2 = _mm_loadu_ps((const float *)(const void *)&sv[vi[i][2]]);
        __m128 r3 = _mm_loadu_ps((const float *)(const void *)&sv[vi[i][3]]);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        x[i] = _mm_mul_ps(_mm_cvtepi32_ps(_mm_castps_si128(r0)), k);
        y[i] = _mm_mul_ps(_mm_cvtepi32_ps(_mm_castps_si128(r1)), k);
        q[i] = r2;
        for (int a = 0; a < 2; a++) {
            const float *src = a ? nrm : pos;
            __m128 c0 = load3(src, vi[i][0], nv), c1 = load3(src, vi[i][1], nv);
            __m128 c2 = load3(src, vi[i][2], nv), c3 = load3(src, vi[i][3], nv);
            _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
            __m128 *dst = a ? nvv[i] : pv[i];
            dst[0] = c0, dst[1] = c1, dst[2] = c2;
        }
    }
    for (int i = 0; i < 3; i++) { /* edge i runs from vertex i+1 to i+2 */
        const int a = (i + 1) % 3, e = (i + 2) % 3;
        __m128 t = _mm_sub_ps(_mm_mul_ps(_mm_sub_ps(x[e], x[a]), _mm_sub_ps(py, y[a])),
                              _mm_mul_ps(_mm_sub_ps(y[e], y[a]), _mm_sub_ps(px, x[a])));
        L[i] = c->ortho ? t : _mm_mul_ps(t, q[i]);
    }
    __m128 sum = _mm_add_ps(_mm_add_ps(L[0], L[1]), L[2]);
    __m128 is = sel(_mm_cmpneq_ps(sum, zero), _mm_div_ps(one, sum), one);
    for (int i = 0; i < 3; i++) L[i] = _mm_mul_ps(L[i], is);
    __m128 po[3], no[3], P[3], N[3];
    for (int j = 0; j < 3; j++) {
        po[j] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(L[0], pv[0][j]), _mm_mul_ps(L[1], pv[1][j])), _mm_mul_ps(L[2], pv[2][j]));
        no[j] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(L[0], nvv[0][j]), _mm_mul_ps(L[1], nvv[1][j])), _mm_mul_ps(L[2], nvv[2][j]));
    }
    const float *M = c->mv, *NM = c->nm;
    for (int r = 0; r < 3; r++) {
        P[r] = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(M[r]), po[0]), _mm_mul_ps(_mm_set1_ps(M[3 + r]), po[1])),
                                     _mm_mul_ps(_mm_set1_ps(M[6 + r]), po[2])),
                          _mm_set1_ps(M[9 + r]));
        N[r] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(NM[r]), no[0]), _mm_mul_ps(_mm_set1_ps(NM[3 + r]), no[1])),
                          _mm_mul_ps(_mm_set1_ps(NM[6 + r]), no[2]));
    }
    __m128 nl2 = dot3v(N, N);
    __m128 in = _mm_and_ps(_mm_cmpgt_ps(nl2, zero), _mm_div_ps(one, _mm_sqrt_ps(nl2)));
    const __m128i backs = _mm_and_si128(_mm_loadu_si128((const __m128i *)b->id), _mm_set1_epi32((int32_t)BACK_BIT));
    in = _mm_xor_ps(in, _mm_castsi128_ps(backs)); /* BACK_BIT is the float sign bit */
    for (int r = 0; r < 3; r++) N[r] = _mm_mul_ps(N[r], in);
    __m128 V[3] = {zero, zero, one};
    if (!c->ortho) {
        __m128 vl2 = dot3v(P, P);
        __m128 iv = _mm_and_ps(_mm_cmpgt_ps(vl2, zero), _mm_div_ps(_mm_set1_ps(-1.0f), _mm_sqrt_ps(vl2)));
        for (int r = 0; r < 3; r++) V[r] = _mm_mul_ps(P[r], iv);
    }
    const __m128 eps = _mm_set1_ps(1e-3f);
    __m128 NV = dot3v(N, V), bend = _mm_cmplt_ps(NV, eps);
    if (_mm_movemask_ps(bend)) { /* silhouette: bend the normal back towards the eye */
        __m128 bb = _mm_sub_ps(eps, NV), Nb[3];
        for (int r = 0; r < 3; r++) Nb[r] = _mm_add_ps(N[r], _mm_mul_ps(bb, V[r]));
        __m128 len = _mm_sqrt_ps(dot3v(Nb, Nb)), ok = _mm_and_ps(bend, _mm_cmpgt_ps(len, zero));
        for (int r = 0; r < 3; r++) N[r] = sel(ok, _mm_div_ps(Nb[r], len), sel(bend, Nb[r], N[r]));
    }
    __m128 acc[3];
    for (int j = 0; j < 3; j++) acc[j] = _mm_set1_ps(c->famb[j]);
    for (int i = 0; i < c->nl; i++) {
        const float *Ld = c->L[i].dir;
        const __m128 Lv[3] = {_mm_set1_ps(Ld[0]), _mm_set1_ps(Ld[1]), _mm_set1_ps(Ld[2])};
        __m128 NL = dot3v(N, Lv), lit = _mm_cmpgt_ps(NL, zero);
        if (!_mm_movemask_ps(lit)) continue;
        __m128 H[3] = {_mm_add_ps(Lv[0], V[0]), _mm_add_ps(Lv[1], V[1]), _mm_add_ps(Lv[2], V[2])};
        __m128 hl2 = dot3v(H, H);
        __m128 NH = _mm_and_ps(_mm_cmpgt_ps(hl2, zero), _mm_div_ps(dot3v(N, H), _mm_sqrt_ps(hl2)));
        const __m128 hot = _mm_and_ps(lit, _mm_cmpgt_ps(NH, _mm_set1_ps(c->spec_cut)));
        __m128 sp = zero;
        if (_mm_movemask_ps(hot)) sp = _mm_and_ps(hot, _mm_mul_ps(pow4(NH, _mm_set1_ps(c->shin)), NL));
        for (int j = 0; j < 3; j++)
            acc[j] = _mm_add_ps(acc[j], _mm_and_ps(lit, _mm_add_ps(_mm_mul_ps(NL, _mm_set1_ps(c->fdiff[i][j])),
                                                                  _mm_mul_ps(sp, _mm_set1_ps(c->fspec[i][j])))));
    }
    for (int j = 0; j < 3; j++) _mm_storeu_ps(out[j], acc[j]);
}
#endif

static void flush_batch(const raster_ctx *c, px_batch *b) {
    if (!b->n) return;
    float rgb[3][4];
#if defined(__SSE2__)
    for (int l = b->n; l < 4; l++) b->id[l] = b->id[0], b->px[l] = b->px[0], b->py[l] = b->py[0];
    shade4_fast(c, b, rgb);
#else
    for (int l = 0; l < b->n; l++) {
        float one[3], n[3];
        shade_fast(c, b->id[l], b->px[l], b->py[l], one, n);
        rgb[0][l] = one[0], rgb[1][l] = one[1], rgb[2][l] = one[2];
    }
#endif
    const int all = c->S * c->S;
    for (int l = 0; l < b->n; l++) {
        uint8_t *px = c->img->rgb + 3 * b->o[l];
        if (b->cov[l] == all) {
            px[0] = lin_to_srgb8(c->lut, rgb[0][l]);
            px[1] = lin_to_srgb8(c->lut, rgb[1][l]);
            px[2] = lin_to_srgb8(c->lut, rgb[2][l]);
            c->img->alpha[b->o[l]] = 255;
        } else {
            const float w = (float)b->cov[l];
            for (int k = 0; k < 3; k++) px[k] = lin_to_srgb8(c->lut, (rgb[k][l] * w + b->bg[l][k]) * b->inv);
            c->img->alpha[b->o[l]] = (uint8_t)((255 * b->cov[l] + all / 2) / all);
        }
    }
    b->n = 0;
}

/* Queue pixel o: triangle id shaded at sample (sx, sy), over cov of its
 * samples, the background bg over the others. */
static inline void batch_push(const raster_ctx *c, px_batch *b, uint32_t id, int sx, int sy, size_t o, int cov,
                              const float bg[3]) {
    const int l = b->n++, nbg = c->S * c->S - cov;
    b->id[l] = id, b->px[l] = (float)sx + 0.5f, b->py[l] = (float)sy + 0.5f, b->o[l] = o, b->cov[l] = cov;
    for (int k = 0; k < 3; k++) b->bg[l][k] = bg[k] * nbg;
    if (b->n == 4) flush_batch(c, b);
}

/* The vertical background gradient at output row row, linear and sRGB. */
static void row_background(const raster_ctx *c, int row, float bg[3], uint8_t bg8[3]) {
    const float t = c->oh > 1 ? (float)row / (c->oh - 1) : 0.5f;
    for (int k = 0; k < 3; k++) {
        bg[k] = c->bgt[k] + (c->bgb[k] - c->bgt[k]) * t;
        bg8[k] = lin_to_srgb8(c->lut, bg[k]);
    }
}

/* A tile no triangle reaches (often half the picture): background, with
 * no buffers to clear and no samples to resolve. */
static void background_tile(const raster_ctx *c, int tile) {
    const int S = c->S, T = c->T;
    const int tx0 = (tile % c->tx) * T, ty0 = (tile / c->tx) * T;
    const int tx1 = tx0 + T < c->W ? tx0 + T : c->W, ty1 = ty0 + T < c->H ? ty0 + T : c->H;
    cg_image *img = c->img;
    for (int yu = ty0 / S; yu < ty1 / S; yu++) {
        const int row = c->oh - 1 - yu;
        float bg[3];
        uint8_t bg8[3];
        row_background(c, row, bg, bg8);
        for (int x = tx0 / S; x < tx1 / S; x++) {
            const size_t o = (size_t)row * c->ow + x;
            memcpy(img->rgb + 3 * o, bg8, 3);
            img->alpha[o] = 0;
            if (img->depth) img->depth[o] = INFINITY;
            if (img->normal) memset(img->normal + 3 * o, 0, 3);
        }
    }
}

/* Resolve the output pixels of one tile: shade each distinct triangle
 * among a pixel's samples once, at its first sample, weighted by count. */
static void shade_tile(const raster_ctx *c, const target *tg, int tile) {
    const int S = c->S, ow = c->ow, oh = c->oh, T = c->T;
    const float inv = 1.0f / (S * S);
    cg_image *img = c->img;
    int tx0 = (tile % c->tx) * T, ty0 = (tile / c->tx) * T;
    int tx1 = tx0 + T < c->W ? tx0 + T : c->W, ty1 = ty0 + T < c->H ? ty0 + T : c->H;
    px_batch batch;
    batch.n = 0;
    batch.inv = inv;
    for (int yu = ty0 / S; yu < ty1 / S; yu++) {
        int row = oh - 1 - yu, sy0 = yu * S; /* output row 0 is the top */
        float bg[3];
        uint8_t bg8[3];
        row_background(c, row, bg, bg8);
        const int plain = !c->ov && !img->depth && !img->normal;
        for (int x = tx0 / S; x < tx1 / S; x++) {
            uint32_t ids[16];
            int cnt[16], first[16], nu = 0, nbg = 0, best = -1;
            float zf[16];
            float acc[3] = {0, 0, 0}, nsum[3] = {0, 0, 0}, zmax = 0;
            if (plain) {
                /* Interior pixel: every sample on one triangle (or none). */
                const uint32_t *row0 = tg->id + (size_t)(sy0 - tg->oy) * tg->stride + (size_t)(x * S - tg->ox);
                uint32_t id0 = row0[0];
                int same = 1;
                if (S == 2) {
                    same = row0[1] == id0 && row0[tg->stride] == id0 && row0[tg->stride + 1] == id0;
                } else {
                    for (int j = 0; j < S && same; j++)
                        for (int i = 0; i < S; i++) same &= row0[(size_t)j * tg->stride + i] == id0;
                }
                if (same && id0 == NO_ID) {
                    size_t o = (size_t)row * ow + x;
                    uint8_t *px = img->rgb + 3 * o;
                    px[0] = bg8[0], px[1] = bg8[1], px[2] = bg8[2];
                    img->alpha[o] = 0;
                    continue;
                }
                if (same && c->fast && (id0 & ~BACK_BIT) < c->ntris) {
                    batch_push(c, &batch, id0, x * S, sy0, (size_t)row * ow + x, S * S, bg);
                    continue;
                }
                if (same) {
                    float rgb[3], n[3];
                    shade(c, id0, (float)(x * S) + 0.5f, (float)sy0 + 0.5f, rgb, n);
                    size_t o = (size_t)row * ow + x;
                    uint8_t *px = img->rgb + 3 * o;
                    px[0] = lin_to_srgb8(c->lut, rgb[0]);
                    px[1] = lin_to_srgb8(c->lut, rgb[1]);
                    px[2] = lin_to_srgb8(c->lut, rgb[2]);
                    img->alpha[o] = 255;
                    continue;
                }
                if (S == 2) { /* the default: the loop below, unrolled for four samples */
                    const size_t st = (size_t)tg->stride;
                    const float *zr = tg->z + (size_t)(sy0 - tg->oy) * st + (size_t)(x * S - tg->ox);
                    const uint32_t q[4] = {row0[0], row0[1], row0[st], row0[st + 1]};
                    const float zq[4] = {zr[0], zr[1], zr[st], zr[st + 1]};
                    int cn[4], fs[4];
                    uint32_t us[4];
                    for (int k = 0; k < 4; k++) {
                        if (q[k] == NO_ID) { nbg++; continue; }
                        int u = 0;
                        while (u < nu && us[u] != q[k]) u++;
                        if (u == nu) us[nu] = q[k], cn[nu] = 0, fs[nu] = k, nu++;
                        cn[u]++;
                    }
                    int b = 0;
                    for (int u = 1; u < nu; u++)
                        if (cn[u] > cn[b]) b = u;
                    /* One surface (no depth step among its triangles): one
                     * shade over all covered samples, queued. */
                    const float zb0 = zq[fs[b]], tol0 = c->ortho ? 0.004f : 0.01f * zb0;
                    int step = 0;
                    for (int u = 0; u < nu; u++) step |= fabsf(zq[fs[u]] - zb0) > tol0;
                    if (!step && c->fast && (us[b] & ~BACK_BIT) < c->ntris) {
                        batch_push(c, &batch, us[b], x * S + (fs[b] & 1), sy0 + (fs[b] >> 1), (size_t)row * ow + x,
                                   4 - nbg, bg);
                        continue;
                    }
                    float brgb[3], n[3], rgb[3];
                    shade(c, us[b], (float)(x * S + (fs[b] & 1)) + 0.5f, (float)(sy0 + (fs[b] >> 1)) + 0.5f, brgb, n);
                    for (int k = 0; k < 3; k++) acc[k] = brgb[k] * cn[b] + bg[k] * nbg;
                    float zb = zq[fs[b]], tol = c->ortho ? 0.004f : 0.01f * zb;
                    for (int u = 0; u < nu; u++) {
                        if (u == b) continue;
                        const float *src = brgb;
                        if (fabsf(zq[fs[u]] - zb) > tol) {
                            shade(c, us[u], (float)(x * S + (fs[u] & 1)) + 0.5f, (float)(sy0 + (fs[u] >> 1)) + 0.5f,
                                  rgb, n);
                            src = rgb;
                        }
                        for (int k = 0; k < 3; k++) acc[k] += src[k] * cn[u];
                    }
                    size_t o = (size_t)row * ow + x;
                    uint8_t *px = img->rgb + 3 * o;
                    px[0] = lin_to_srgb8(c->lut, acc[0] * 0.25f);
                    px[1] = lin_to_srgb8(c->lut, acc[1] * 0.25f);
                    px[2] = lin_to_srgb8(c->lut, acc[2] * 0.25f);
                    img->alpha[o] = (uint8_t)((255 * (4 - nbg) + 2) / 4);
                    continue;
                }
            }
            for (int j = 0; j < S; j++)
                for (int i = 0; i < S; i++) {
                    int sx = x * S + i, syy = sy0 + j;
                    size_t idx = (size_t)(syy - tg->oy) * tg->stride + (size_t)(sx - tg->ox);
                    uint32_t id = tg->id[idx];
                    int over = 0;
                    if (c->ov && c->ov[idx]) {
                        const float *oc = c->ovcol[c->ov[idx]];
                        acc[0] += oc[0], acc[1] += oc[1], acc[2] += oc[2];
                        over = 1;
                        if (id == NO_ID) continue;
                    }
                    if (id == NO_ID) { nbg++; continue; }
                    if (tg->z[idx] > zmax) zmax = tg->z[idx];
                    int u = 0;
                    while (u < nu && ids[u] != id) u++;
                    if (u == nu) ids[nu] = id, cnt[nu] = 0, first[nu] = j * S + i, zf[nu] = tg->z[idx], nu++;
                    cnt[u] += over ? 0x10000 : 1; /* covered, colour from the overlay */
                }
            for (int u = 0; u < nu; u++)
                if (best < 0 || (cnt[u] & 0xffff) + (cnt[u] >> 16) > (cnt[best] & 0xffff) + (cnt[best] >> 16))
                    best = u;
            /* Shade the dominant triangle; the others only where they are
             * another surface (a depth step), not the next triangle of the
             * same smooth surface: shading cost stays near one per pixel
             * while occlusion edges inside the silhouette keep their AA. */
            float brgb[3] = {0, 0, 0};
            if (nu) {
                float n[3];
                int fi = first[best] % S, fj = first[best] / S;
                shade(c, ids[best], (float)(x * S + fi) + 0.5f, (float)(sy0 + fj) + 0.5f, brgb, n);
                nsum[0] = n[0], nsum[1] = n[1], nsum[2] = n[2];
            }
            for (int u = 0; u < nu; u++) {
                int fill = cnt[u] & 0xffff;
                if (!fill) continue;
                float rgb[3] = {brgb[0], brgb[1], brgb[2]};
                if (u != best) {
                    float zb = zf[best], zu = zf[u], tol = c->ortho ? 0.004f : 0.01f * zb;
                    if (fabsf(zu - zb) > tol) {
                        float n[3];
                        int fi = first[u] % S, fj = first[u] / S;
                        shade(c, ids[u], (float)(x * S + fi) + 0.5f, (float)(sy0 + fj) + 0.5f, rgb, n);
                    }
                }
                acc[0] += rgb[0] * fill, acc[1] += rgb[1] * fill, acc[2] += rgb[2] * fill;
            }
            acc[0] += bg[0] * nbg, acc[1] += bg[1] * nbg, acc[2] += bg[2] * nbg;
            size_t o = (size_t)row * ow + x;
            uint8_t *px = img->rgb + 3 * o;
            px[0] = lin_to_srgb8(c->lut, acc[0] * inv);
            px[1] = lin_to_srgb8(c->lut, acc[1] * inv);
            px[2] = lin_to_srgb8(c->lut, acc[2] * inv);
            img->alpha[o] = (uint8_t)lrintf(255.0f * (S * S - nbg) * inv);
            if (img->depth) {
                float dist = INFINITY;
                if (nu) {
                    if (!c->ortho) dist = 1.0f / zmax;
                    else { /* ndc z -> eye z through the ortho matrix */
                        double zn = 1.0 - 2.0 * zmax;
                        dist = (float)(-(zn - c->proj[14]) / c->proj[10]);
                    }
                }
                img->depth[o] = dist;
            }
            if (img->normal) {
                uint8_t *np = img->normal + 3 * o;
                for (int k = 0; k < 3; k++) np[k] = nu ? (uint8_t)lrintf((nsum[k] * 0.5f + 0.5f) * 255.0f) : 0;
            }
        }
    }
    flush_batch(c, &batch);
}

/* Without overlays: rasterize each tile into a thread-local buffer and
 * shade it at once; the whole-image sample buffers never exist. */
void raster_tile_pass(raster_ctx *c, int t) {
    (void)t;
    size_t n = (size_t)c->T * c->T;
    target tg = {malloc((n + TILE_PAD) * sizeof(float)), malloc((n + TILE_PAD) * sizeof(uint32_t)), 0, 0, c->T, 1};
    if (!tg.z || !tg.id) {
        free(tg.z), free(tg.id);
        c->tile_nomem = 1;
        return;
    }
    for (;;) {
        int tile = atomic_fetch_add(&c->next, 1);
        if (tile >= c->ntiles) break;
        if (c->binstart[(size_t)tile * c->nthreads] == c->binstart[(size_t)(tile + 1) * c->nthreads] &&
            !(c->nvol && raster_volume_in_tile(c, tile))) {
            background_tile(c, tile);
            continue;
        }
        tg.ox = (tile % c->tx) * c->T, tg.oy = (tile / c->tx) * c->T;
        for (size_t i = 0; i < n + TILE_PAD; i++) tg.z[i] = 0.0f;
        memset(tg.id, 0xff, (n + TILE_PAD) * sizeof(uint32_t));
        raster_tile(c, &tg, tile);
        if (c->nvol) raster_volume_tile(c, &tg, tile); /* after the triangles: it reads their depth */
        shade_tile(c, &tg, tile);
    }
    free(tg.z), free(tg.id);
}

void raster_global_raster_pass(raster_ctx *c, int t) {
    (void)t;
    target tg = {c->gz, c->gid, 0, 0, c->W, 0};
    for (;;) {
        int tile = atomic_fetch_add(&c->next, 1);
        if (tile >= c->ntiles) break;
        raster_tile(c, &tg, tile);
        if (c->nvol) raster_volume_tile(c, &tg, tile);
    }
}

void raster_global_shade_pass(raster_ctx *c, int t) {
    (void)t;
    target tg = {c->gz, c->gid, 0, 0, c->W, 0};
    for (;;) {
        int tile = atomic_fetch_add(&c->next, 1);
        if (tile >= c->ntiles) break;
        shade_tile(c, &tg, tile);
    }
}
