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

#include <string.h>

/* orient2d of (p, q, o) on (u, v), with o shifted by (e, e^2). */
static inline int side_perturbed(const int64_t *p, const int64_t *q, const int64_t *o, int u, int v) {
    int s = csg_orient2d(p, q, o, u, v);
    if (s) return s;
    if (p[v] != q[v]) return p[v] > q[v] ? 1 : -1;
    return (q[u] > p[u]) - (q[u] < p[u]);
}

void csg_ray_winding(const csg_soup *s, const uint32_t *label, uint32_t nlabels, uint32_t t, int axis, int *w,
                     int *facing) {
    memset(w, 0, nlabels * sizeof *w);
    const uint32_t *T = s->T + 3 * (size_t)t;
    const int64_t *a = s->P + 3 * (size_t)T[0], *b = s->P + 3 * (size_t)T[1], *c = s->P + 3 * (size_t)T[2];
    int ax = axis >= 0 ? axis : csg_dominant_axis(a, b, c), u = (ax + 1) % 3, v = (ax + 2) % 3;
    int64_t o[3];
    for (int k = 0; k < 3; k++) o[k] = a[k] + b[k] + c[k];
    *facing = csg_orient2d(a, b, c, u, v);
    if (!*facing) return; /* t parallel to this axis: no ray along it */
    for (uint32_t q = 0; q < s->nt; q++) {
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
