/* csg_winding.c - winding numbers by one exact ray.
 *
 * The ray leaves three times the centroid of an uncut triangle t (so the
 * origin is a lattice point of the threefold lattice and every test stays
 * in integers) along the axis t's normal is largest on.  A triangle is
 * crossed when the origin, shifted by (e, e^2) on the two other axes for
 * an infinitesimal e, falls inside its projection and its plane lies
 * ahead.  The shift decides every tie by the sign of the first term of
 * the expanded orientation (Edelsbrunner and Muecke, simulation of
 * simplicity), so a ray through an edge or a vertex of a closed surface
 * crosses it exactly once, and triangles parallel to the ray (zero
 * projected area) are never crossed.  Each crossing adds the sign of the
 * crossed normal along the ray to its label's count: for outward
 * surfaces, +1 when the ray leaves a solid. */
#include "csg_internal.h"

#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"

/* orient2d of (p, q, o) on (u, v), with o shifted by (e, e^2). */
static inline int side_perturbed(const int64_t *p, const int64_t *q, const int64_t *o, int u, int v) {
    int s = csg_orient2d(p, q, o, u, v);
    if (s) return s;
    if (p[v] != q[v]) return p[v] > q[v] ? 1 : -1;
    return (q[u] > p[u]) - (q[u] < p[u]);
}

/* The triangles a ray along the grid's axis from lattice point (x, y) on
 * the other two axes may cross: its cell's list, then the big ones. */
static void cell_of(const csg_ray_grid *g, double x, double y, uint32_t *i, uint32_t *j) {
    double a = (x - g->lo[0]) * g->inv[0], b = (y - g->lo[1]) * g->inv[1];
    *i = a < 0 ? 0 : a >= g->G ? g->G - 1 : (uint32_t)a;
    *j = b < 0 ? 0 : b >= g->G ? g->G - 1 : (uint32_t)b;
}

void csg_ray_grid_cell(const csg_ray_grid *g, double x, double y, const uint32_t **list, uint32_t *n) {
    uint32_t i, j;
    cell_of(g, x, y, &i, &j);
    size_t c = (size_t)j * g->G + i;
    *list = g->tri + g->start[c], *n = g->start[c + 1] - g->start[c];
}

cg_result csg_ray_grid_build(const csg_soup *s, int ax, csg_ray_grid *g, cg_error *err) {
    memset(g, 0, sizeof *g);
    int u = (ax + 1) % 3, v = (ax + 2) % 3;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (uint32_t i = 0; i < s->np; i++) {
        double x = (double)s->P[3 * (size_t)i + u], y = (double)s->P[3 * (size_t)i + v];
        lo[0] = x < lo[0] ? x : lo[0], hi[0] = x > hi[0] ? x : hi[0];
        lo[1] = y < lo[1] ? y : lo[1], hi[1] = y > hi[1] ? y : hi[1];
    }
    uint32_t G = 1;
    while (G * G * 4 < s->nt && G < 1024) G <<= 1;
    g->G = G;
    for (int k = 0; k < 2; k++) g->lo[k] = lo[k], g->inv[k] = hi[k] > lo[k] ? G / (hi[k] - lo[k]) * (1 - 1e-12) : 0;
    g->start = cg_calloc_big((size_t)G * G + 2, sizeof *g->start);
    if (!g->start) return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for a ray grid");
    /* two passes: count, fill; a triangle covering more than 64 cells is big */
    for (int pass = 0; pass < 2; pass++) {
        uint32_t nbig = 0;
        for (uint32_t t = 0; t < s->nt; t++) {
            const uint32_t *T = s->T + 3 * (size_t)t;
            double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
            for (int c = 0; c < 3; c++) {
                double x = (double)s->P[3 * (size_t)T[c] + u], y = (double)s->P[3 * (size_t)T[c] + v];
                a0 = x < a0 ? x : a0, a1 = x > a1 ? x : a1, b0 = y < b0 ? y : b0, b1 = y > b1 ? y : b1;
            }
            uint32_t i0, j0, i1, j1;
            cell_of(g, a0, b0, &i0, &j0);
            cell_of(g, a1, b1, &i1, &j1);
            if ((uint64_t)(i1 - i0 + 1) * (j1 - j0 + 1) > 64) {
                if (pass) g->big[nbig] = t;
                nbig++;
                continue;
            }
            for (uint32_t j = j0; j <= j1; j++)
                for (uint32_t i = i0; i <= i1; i++) {
                    if (!pass) g->start[(size_t)j * G + i + 2]++;
                    else g->tri[g->start[(size_t)j * G + i + 1]++] = t;
                }
        }
        if (!pass) {
            for (size_t c = 0; c < (size_t)G * G; c++) g->start[c + 2] += g->start[c + 1];
            g->tri = cg_alloc_big(((size_t)g->start[(size_t)G * G + 1] + 1) * sizeof *g->tri);
            g->big = malloc(((size_t)nbig + 1) * sizeof *g->big);
            g->nbig = nbig;
            if (!g->tri || !g->big) {
                csg_ray_grid_free(g);
                return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for a ray grid");
            }
        }
    }
    g->ready = 1;
    return CG_OK;
}

void csg_ray_grid_free(csg_ray_grid *g) {
    cg_free_big(g->start), cg_free_big(g->tri), free(g->big);
    memset(g, 0, sizeof *g);
}

void csg_ray_winding(const csg_soup *s, const uint32_t *label, uint32_t nlabels, uint32_t t, int axis,
                     const csg_ray_grid *grids, int *w, int *facing) {
    memset(w, 0, nlabels * sizeof *w);
    const uint32_t *T = s->T + 3 * (size_t)t;
    const int64_t *a = s->P + 3 * (size_t)T[0], *b = s->P + 3 * (size_t)T[1], *c = s->P + 3 * (size_t)T[2];
    int ax = axis >= 0 ? axis : csg_dominant_axis(a, b, c), u = (ax + 1) % 3, v = (ax + 2) % 3;
    int64_t o[3];
    for (int k = 0; k < 3; k++) o[k] = a[k] + b[k] + c[k];
    *facing = csg_orient2d(a, b, c, u, v);
    if (!*facing) return; /* t parallel to this axis: no ray along it */
    /* the candidates: a grid cell's list and the big ones, or every triangle */
    const csg_ray_grid *g = grids && grids[ax].ready ? &grids[ax] : NULL;
    const uint32_t *list = NULL, *list2 = NULL;
    uint32_t n1 = s->nt, n2 = 0;
    if (g) {
        csg_ray_grid_cell(g, (double)o[u] / 3, (double)o[v] / 3, &list, &n1);
        list2 = g->big, n2 = g->nbig;
    }
    for (uint32_t k = 0; k < n1 + n2; k++) {
        uint32_t q = !g ? k : k < n1 ? list[k] : list2[k - n1];
        if (q == t) continue;
        const uint32_t *Q = s->T + 3 * (size_t)q;
        const int64_t *p0 = s->P + 3 * (size_t)Q[0], *p1 = s->P + 3 * (size_t)Q[1], *p2 = s->P + 3 * (size_t)Q[2];
        /* boxes on the threefold lattice: cheap rejections first */
        int64_t mu = 3 * p0[u], Mu = mu, mv = 3 * p0[v], Mv = mv, Ma = 3 * p0[ax];
        int64_t x;
        x = 3 * p1[u], mu = x < mu ? x : mu, Mu = x > Mu ? x : Mu;
        x = 3 * p2[u], mu = x < mu ? x : mu, Mu = x > Mu ? x : Mu;
        if (o[u] < mu || o[u] > Mu) continue;
        x = 3 * p1[v], mv = x < mv ? x : mv, Mv = x > Mv ? x : Mv;
        x = 3 * p2[v], mv = x < mv ? x : mv, Mv = x > Mv ? x : Mv;
        if (o[v] < mv || o[v] > Mv) continue;
        x = 3 * p1[ax], Ma = x > Ma ? x : Ma;
        x = 3 * p2[ax], Ma = x > Ma ? x : Ma;
        if (Ma < o[ax]) continue; /* wholly behind the origin */
        int64_t q0[3], q1[3], q2[3];
        for (int k = 0; k < 3; k++) q0[k] = 3 * p0[k], q1[k] = 3 * p1[k], q2[k] = 3 * p2[k];
        int sg = csg_orient2d(q0, q1, q2, u, v);
        if (!sg) continue; /* parallel to the ray */
        if (side_perturbed(q0, q1, o, u, v) != sg || side_perturbed(q1, q2, o, u, v) != sg ||
            side_perturbed(q2, q0, o, u, v) != sg)
            continue;
        /* ahead: the origin on the side of the plane the ray comes from */
        int o3 = csg_orient3d(q0, q1, q2, o);
        if (o3 * sg >= 0) continue; /* behind (0: on it, which an uncut t rules out) */
        w[label[q]] += sg;
    }
}
