/* raster_bin.c - the rasterizer's binning stage: clipping triangles that
 * cross the clip planes, then counting and filling the per-tile bins. */
#include "cg_raster_internal.h"

#include <stdlib.h>
#include <string.h>

/* ---- binning ------------------------------------------------------------- */

/* Tile range of a screen triangle, or 0 when it is dropped: back-facing
 * and culled, zero area, or no sample centre in its box. */
int raster_tri_tiles(const raster_ctx *c, const int32_t X[3], const int32_t Y[3], int r[4]) {
    int64_t area = (int64_t)(X[1] - X[0]) * (Y[2] - Y[0]) - (int64_t)(Y[1] - Y[0]) * (X[2] - X[0]);
    if (area == 0 || (area < 0 && c->o->cull_backfaces)) return 0;
    int32_t xmin = X[0], xmax = X[0], ymin = Y[0], ymax = Y[0];
    for (int k = 1; k < 3; k++) {
        if (X[k] < xmin) xmin = X[k];
        if (X[k] > xmax) xmax = X[k];
        if (Y[k] < ymin) ymin = Y[k];
        if (Y[k] > ymax) ymax = Y[k];
    }
    int i0 = sample_lo(xmin), i1 = sample_hi(xmax), j0 = sample_lo(ymin), j1 = sample_hi(ymax);
    if (i1 >= c->W) i1 = c->W - 1;
    if (j1 >= c->H) j1 = c->H - 1;
    if (i0 > i1 || j0 > j1) return 0;
    r[0] = i0 / c->T, r[1] = i1 / c->T, r[2] = j0 / c->T, r[3] = j1 / c->T;
    return 1;
}

typedef struct cvert {
    float c[4];
    float b[3];
} cvert;

float raster_plane_dist(const float *c, int p) {
    switch (p) {
    case 0: return c[3] + c[0];
    case 1: return c[3] - c[0];
    case 2: return c[3] + c[1];
    case 3: return c[3] - c[1];
    case 4: return c[3] + c[2];
    default: return c[3] - c[2];
    }
}

/* Clip triangle tri against the planes in mask (homogeneous clip space,
 * Sutherland-Hodgman), then fan the polygon into the thread's xtri list. */
static void clip_tri(raster_ctx *c, tctx *tc, uint32_t tri, const uint32_t v[3], unsigned mask) {
    cvert buf[2][12];
    int n = 3;
    for (int k = 0; k < 3; k++) {
        clip_of(c, c->s->pos + 3 * (size_t)v[k], buf[0][k].c);
        buf[0][k].b[0] = k == 0, buf[0][k].b[1] = k == 1, buf[0][k].b[2] = k == 2;
    }
    int cur = 0;
    for (int p = 0; p < 6 && n >= 3; p++) {
        if (!(mask & (1u << p))) continue;
        cvert *in = buf[cur], *out = buf[cur ^ 1];
        int m = 0;
        for (int k = 0; k < n; k++) {
            const cvert *a = &in[k], *b = &in[(k + 1) % n];
            float da = raster_plane_dist(a->c, p), db = raster_plane_dist(b->c, p);
            if (da >= 0) out[m++] = *a;
            if ((da >= 0) != (db >= 0)) {
                float t = da / (da - db);
                cvert *r = &out[m++];
                for (int j = 0; j < 4; j++) r->c[j] = a->c[j] + t * (b->c[j] - a->c[j]);
                for (int j = 0; j < 3; j++) r->b[j] = a->b[j] + t * (b->b[j] - a->b[j]);
            }
        }
        n = m;
        cur ^= 1;
    }
    if (n < 3) return;
    cvert *poly = buf[cur];
    int32_t X[12], Y[12];
    float d[12];
    const int32_t XM = c->W * SUB, YM = c->H * SUB;
    for (int k = 0; k < n; k++) {
        const float *cl = poly[k].c;
        if (!(cl[3] > 0)) return;
        float iw = 1.0f / cl[3];
        float sx = (cl[0] * iw * 0.5f + 0.5f) * c->W, sy = (cl[1] * iw * 0.5f + 0.5f) * c->H;
        int32_t x = (int32_t)lrintf(sx * SUB), y = (int32_t)lrintf(sy * SUB);
        X[k] = x < 0 ? 0 : x > XM ? XM : x;
        Y[k] = y < 0 ? 0 : y > YM ? YM : y;
        d[k] = c->ortho ? (1.0f - cl[2] * iw) * 0.5f : iw;
    }
    tc->clipped++;
    for (int k = 1; k + 1 < n; k++) {
        if (tc->nx == tc->capx) {
            uint32_t cap = tc->capx ? tc->capx * 2 : 256;
            xtri *nx = realloc(tc->x, cap * sizeof *nx);
            if (!nx) {
                tc->nomem = 1;
                return;
            }
            tc->x = nx, tc->capx = cap;
        }
        xtri *x = &tc->x[tc->nx++];
        int idx[3] = {0, k, k + 1};
        x->src = tri;
        for (int j = 0; j < 3; j++) {
            x->X[j] = X[idx[j]], x->Y[j] = Y[idx[j]], x->d[j] = d[idx[j]];
            memcpy(x->b[j], poly[idx[j]].b, sizeof x->b[j]);
        }
    }
}

static inline void bin_add(raster_ctx *c, tctx *tc, int fill, uint32_t entry, const int r[4]) {
    for (int ty = r[2]; ty <= r[3]; ty++)
        for (int tx = r[0]; tx <= r[1]; tx++) {
            int tile = ty * c->tx + tx;
            if (fill) c->binv[tc->fill[tile]++] = entry;
            else tc->count[tile]++;
        }
}

/* Two passes over the same triangles: count per tile, then fill the one
 * bin array (no per-tile allocation).  The count pass leaves each
 * triangle's single tile (or TC_SKIP / TC_MANY) in c->tcode, so the fill
 * pass reads one word instead of redoing setup for most triangles. */
#define TC_SKIP 0xffffffffu
#define TC_MANY 0xfffffffeu
static void bin_triangles(raster_ctx *c, int t, int fill) {
    tctx *tc = &c->t[t];
    uint32_t total = c->vis ? c->nvis : c->ntris;
    uint32_t lo = (uint32_t)((uint64_t)total * t / c->nthreads);
    uint32_t hi = (uint32_t)((uint64_t)total * (t + 1) / c->nthreads);
    const uint32_t nv = c->s->nv;
    uint32_t *code = c->tcode;
    int r[4];
    for (uint32_t k = lo; k < hi; k++) {
        uint32_t i = c->vis ? c->vis[k] : k;
        if (fill) {
            uint32_t tile = code[k];
            if (tile == TC_SKIP) continue;
            if (tile != TC_MANY) {
                c->binv[tc->fill[tile]++] = i;
                continue;
            }
        }
        const uint32_t *v = c->tris + 3 * (size_t)i;
        if (!fill) code[k] = TC_SKIP;
        if (v[0] >= nv || v[1] >= nv || v[2] >= nv) continue;
        const svert *s0 = &c->v[v[0]], *s1 = &c->v[v[1]], *s2 = &c->v[v[2]];
        unsigned a = s0->oc, b = s1->oc, d = s2->oc;
        if ((a | b | d) & OC_NAN) continue;
        if (a & b & d) continue; /* all outside one plane */
        if (!(a | b | d)) {
            int32_t X[3] = {s0->X, s1->X, s2->X};
            int32_t Y[3] = {s0->Y, s1->Y, s2->Y};
            if (raster_tri_tiles(c, X, Y, r)) {
                bin_add(c, tc, fill, i, r);
                if (!fill) {
                    tc->drawn++;
                    code[k] = r[0] == r[1] && r[2] == r[3] ? (uint32_t)(r[2] * c->tx + r[0]) : TC_MANY;
                }
            }
        } else if (!fill) {
            clip_tri(c, tc, i, v, a | b | d);
        }
    }
    for (uint32_t k = 0; k < tc->nx; k++)
        if (raster_tri_tiles(c, tc->x[k].X, tc->x[k].Y, r)) {
            bin_add(c, tc, fill, c->ntris + k, r);
            tc->drawn += !fill;
        }
}

void raster_bin_count_pass(raster_ctx *c, int t) { bin_triangles(c, t, 0); }
void raster_bin_fill_pass(raster_ctx *c, int t) { bin_triangles(c, t, 1); }
