/* gen_grid.c - a parametric surface on its index lattice, with the domain's
 * identifications (periodic, twisted, poles) made on indices (cg_gen.h,
 * TOPOLOGY), its measured chord deviation, and Gauss-Legendre quadrature. */
#include "gen_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void gen_uniform(double *a, uint32_t n, double lo, double hi, double shift) {
    for (uint32_t i = 0; i <= n; i++) a[i] = lo + (hi - lo) * ((double)i + shift) / n;
    if (shift == 0) a[n] = hi; /* exactly, so the last row is the domain's end */
}

/* The representative lattice point of (i, j) under the identifications. */
static void canon(const gen_grid *g, uint32_t *pi, uint32_t *pj) {
    uint32_t i = *pi, j = *pj;
    if (j == g->nv && (g->flags & GEN_V_PERIODIC)) j = 0;
    if (j == g->nv && (g->flags & GEN_V_TWIST)) j = 0, i = g->nu - i;
    if (i == g->nu && (g->flags & GEN_U_PERIODIC)) i = 0;
    if (i == g->nu && (g->flags & GEN_U_TWIST)) {
        i = 0;
        j = (uint32_t)(((int64_t)g->vflip - (int64_t)j) % (int64_t)g->nv + (int64_t)g->nv) % g->nv;
    }
    if (i == 0 && (g->flags & GEN_POLE_U0)) j = 0;
    if (i == g->nu && (g->flags & GEN_POLE_U1)) j = 0;
    *pi = i, *pj = j;
}

static double dist3(const double a[3], const double b[3]) {
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* Deviation of the flat triangle (parameters pu[k], pv[k], points P[k]) from
 * the surface at its edge midpoints and centroid. */
static double tri_chord(const gen_grid *g, const double pu[3], const double pv[3], const double P[3][3]) {
    double worst = 0, s[3], flat[3];
    for (int e = 0; e < 4; e++) {
        double u, v;
        if (e < 3) {
            int a = e, b = (e + 1) % 3;
            u = (pu[a] + pu[b]) / 2, v = (pv[a] + pv[b]) / 2;
            for (int k = 0; k < 3; k++) flat[k] = (P[a][k] + P[b][k]) / 2;
        } else {
            u = (pu[0] + pu[1] + pu[2]) / 3, v = (pv[0] + pv[1] + pv[2]) / 3;
            for (int k = 0; k < 3; k++) flat[k] = (P[0][k] + P[1][k] + P[2][k]) / 3;
        }
        g->f(g->ctx, u, v, s);
        double d = dist3(s, flat);
        if (d > worst) worst = d;
    }
    return worst;
}

cg_result gen_grid_mesh(const gen_grid *g, cg_mesh *out, double *chord, cg_error *err) {
    uint32_t nu = g->nu, nv = g->nv;
    if (nu < 1 || nv < 1 || (uint64_t)nu * nv > (1u << 27))
        return cg_error_set(err, CG_ERR_INVALID, "tolerance: %u x %u cells is more than the limit of 2^27 (a larger tolerance or a lower resolution)", nu, nv);
    uint64_t nlat = (uint64_t)(nu + 1) * (nv + 1);
    uint32_t *id = malloc(nlat * sizeof *id);
    double *pp = malloc(nlat * 3 * sizeof *pp);
    if (!id || !pp) {
        free(id), free(pp);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory (%u x %u grid)", nu, nv);
    }
    /* representatives first (they come earlier in row-major order or are
     * themselves), then everything else points at theirs */
    uint32_t nvert = 0;
    for (uint32_t i = 0; i <= nu; i++)
        for (uint32_t j = 0; j <= nv; j++) {
            uint32_t ci = i, cj = j;
            canon(g, &ci, &cj);
            uint64_t k = (uint64_t)i * (nv + 1) + j;
            if (ci == i && cj == j) {
                id[k] = nvert++;
                g->f(g->ctx, g->us[i], g->vs[j], pp + 3 * k);
            } else {
                id[k] = UINT32_MAX; /* resolved below: the representative may come later (twists) */
            }
        }
    for (uint32_t i = 0; i <= nu; i++)
        for (uint32_t j = 0; j <= nv; j++) {
            uint64_t k = (uint64_t)i * (nv + 1) + j;
            if (id[k] != UINT32_MAX) continue;
            uint32_t ci = i, cj = j;
            canon(g, &ci, &cj);
            uint64_t r = (uint64_t)ci * (nv + 1) + cj;
            id[k] = id[r];
            memcpy(pp + 3 * k, pp + 3 * r, 3 * sizeof *pp);
        }
    /* triangles (a b c) (a c d) per cell, a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1):
     * S_u x S_v is their normal; those with a repeated vertex (at a pole) dropped */
    uint64_t ntri = 0;
    for (uint32_t i = 0; i < nu; i++)
        for (uint32_t j = 0; j < nv; j++) {
            uint32_t a = id[(uint64_t)i * (nv + 1) + j], b = id[(uint64_t)(i + 1) * (nv + 1) + j];
            uint32_t c = id[(uint64_t)(i + 1) * (nv + 1) + j + 1], d = id[(uint64_t)i * (nv + 1) + j + 1];
            ntri += (a != b && b != c && a != c) + (a != c && c != d && a != d);
        }
    cg_mesh_init(out);
    cg_result r = cg_mesh_alloc(out, nvert, 0, (uint32_t)ntri, (uint32_t)(3 * ntri), 0, err);
    if (r) {
        free(id), free(pp);
        return r;
    }
    for (uint64_t k = 0; k < nlat; k++) {
        uint32_t v = id[k];
        for (int c = 0; c < 3; c++) out->pos[3 * (size_t)v + c] = (float)pp[3 * k + c];
    }
    uint32_t t = 0;
    double worst = 0;
    int flip = !!(g->flags & GEN_FLIP);
    for (uint32_t i = 0; i < nu; i++)
        for (uint32_t j = 0; j < nv; j++) {
            uint64_t ka = (uint64_t)i * (nv + 1) + j, kb = ka + nv + 1, kc = kb + 1, kd = ka + 1;
            uint64_t tri[2][3] = {{ka, kb, kc}, {ka, kc, kd}};
            for (int h = 0; h < 2; h++) {
                uint32_t x = id[tri[h][0]], y = id[tri[h][1]], z = id[tri[h][2]];
                if (x == y || y == z || x == z) continue;
                out->corners[3 * t] = x;
                out->corners[3 * t + 1] = flip ? z : y;
                out->corners[3 * t + 2] = flip ? y : z;
                t++;
                double pu[3], pv[3], P[3][3];
                for (int q = 0; q < 3; q++) {
                    uint64_t k = tri[h][q];
                    pu[q] = g->us[k / (nv + 1)], pv[q] = g->vs[k % (nv + 1)];
                    memcpy(P[q], pp + 3 * k, sizeof P[q]);
                }
                double e = tri_chord(g, pu, pv, P);
                if (e > worst) worst = e;
            }
        }
    free(id), free(pp);
    if (chord) *chord = worst;
    return CG_OK;
}

uint32_t gen_numeric_segments(gen_eval_fn f, const void *ctx, int dir, double lo, double hi, double olo,
                              double ohi, double tol, uint32_t min) {
    uint32_t n = min < 4 ? 4 : min;
    for (int iter = 0; iter < 40; iter++) {
        double worst = 0;
        for (int l = 0; l <= 8; l++) {
            double o = olo + (ohi - olo) * l / 8.0;
            double a[3], b[3], m[3];
            for (uint32_t k = 0; k < n; k++) {
                double t0 = lo + (hi - lo) * k / n, t1 = lo + (hi - lo) * (k + 1) / n, tm = (t0 + t1) / 2;
                if (dir == 0) f(ctx, t0, o, a), f(ctx, t1, o, b), f(ctx, tm, o, m);
                else f(ctx, o, t0, a), f(ctx, o, t1, b), f(ctx, o, tm, m);
                double c[3] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
                double d = dist3(c, m);
                if (d > worst) worst = d;
            }
        }
        if (worst <= tol) return n;
        double grow = ceil(n * sqrt(worst / tol) * 1.02);
        if (grow > (1 << 16)) return 1u << 16;
        n = grow > n ? (uint32_t)grow : n + 1;
    }
    return n;
}

/* 8-point Gauss-Legendre on [-1, 1] */
static const double gl_x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                               0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
static const double gl_w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                               0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

/* panel ends: each breakpoint interval cut evenly so there are >= 256 in all */
static double *panels(const double *b, uint32_t nb, uint32_t *np) {
    double span = b[nb - 1] - b[0];
    uint32_t total = 0;
    for (uint32_t k = 0; k + 1 < nb; k++) {
        uint32_t c = (uint32_t)ceil(64.0 * (b[k + 1] - b[k]) / span);
        if (b[k + 1] > b[k]) total += c < 1 ? 1 : c;
    }
    double *p = malloc((total + 1) * sizeof *p);
    if (!p) return NULL;
    uint32_t m = 0;
    p[m++] = b[0];
    for (uint32_t k = 0; k + 1 < nb; k++) {
        if (!(b[k + 1] > b[k])) continue;
        uint32_t c = (uint32_t)ceil(64.0 * (b[k + 1] - b[k]) / span);
        if (c < 1) c = 1;
        for (uint32_t s = 1; s <= c; s++) p[m++] = b[k] + (b[k + 1] - b[k]) * s / c;
    }
    *np = m - 1;
    return p;
}

void gen_quadrature(gen_eval_fn f, const void *ctx, const double *ub, uint32_t nub, const double *vb, uint32_t nvb,
                    double *area, double *vol) {
    uint32_t npu, npv;
    double *pu = panels(ub, nub, &npu), *pv = panels(vb, nvb, &npv);
    double A = 0, V = 0;
    if (!pu || !pv) {
        free(pu), free(pv);
        *area = *vol = NAN;
        return;
    }
    for (uint32_t a = 0; a < npu; a++)
        for (uint32_t b = 0; b < npv; b++) {
            double u0 = pu[a], u1 = pu[a + 1], v0 = pv[b], v1 = pv[b + 1];
            double hu = (u1 - u0) * 1e-4, hv = (v1 - v0) * 1e-4;
            for (int i = 0; i < 8; i++)
                for (int j = 0; j < 8; j++) {
                    double u = (u0 + u1) / 2 + (u1 - u0) / 2 * gl_x[i], v = (v0 + v1) / 2 + (v1 - v0) / 2 * gl_x[j];
                    double w = gl_w[i] * gl_w[j] * (u1 - u0) * (v1 - v0) / 4;
                    double s[3], p1[3], p2[3], q1[3], q2[3], su[3], sv[3];
                    f(ctx, u, v, s);
                    f(ctx, u + hu, v, p1), f(ctx, u - hu, v, p2), f(ctx, u, v + hv, q1), f(ctx, u, v - hv, q2);
                    for (int k = 0; k < 3; k++) su[k] = (p1[k] - p2[k]) / (2 * hu), sv[k] = (q1[k] - q2[k]) / (2 * hv);
                    double n[3] = {su[1] * sv[2] - su[2] * sv[1], su[2] * sv[0] - su[0] * sv[2],
                                   su[0] * sv[1] - su[1] * sv[0]};
                    A += w * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                    V += w * (s[0] * n[0] + s[1] * n[1] + s[2] * n[2]) / 3;
                }
        }
    free(pu), free(pv);
    *area = A, *vol = V;
}
