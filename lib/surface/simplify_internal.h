/* simplify_internal.h - what the simplification files share (not
 * installed, not public API): cg_simplify.c (entry and shared helpers),
 * simplify_collapse.c (quadric edge collapse: lean and cg_he engines) and
 * simplify_sloppy.c (grid vertex clustering).
 *
 *  - header-only (static inline): the quadric type and its arithmetic,
 *    face_normal, hash32, the CG_SIMPLIFY_TIMING phase timer.
 *  - in cg_simplify.c: simplify_bbox_diag, simplify_copy_tables,
 *    simplify_attr_flags, simplify_collapse_stats, simplify_face_target.
 *  - the engines cg_simplify dispatches to: simplify_lean and
 *    simplify_collapse (simplify_collapse.c), simplify_sloppy
 *    (simplify_sloppy.c). */
#ifndef CG_SIMPLIFY_INTERNAL_H
#define CG_SIMPLIFY_INTERNAL_H

#include "cg_simplify.h"
#include "cg_he.h"

#include <math.h>
#include <stdint.h>

#define NONE CG_HE_NONE

#ifdef CG_SIMPLIFY_TIMING /* developer aid: phase times on stderr (wall, process CPU) */
#include <stdio.h>
#include <time.h>
static inline double tnow(clockid_t k) {
    struct timespec t;
    clock_gettime(k, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
#define TMARK(name) do { double w_ = tnow(CLOCK_MONOTONIC), c_ = tnow(CLOCK_PROCESS_CPUTIME_ID); \
    fprintf(stderr, "  %-10s %.4f %.4f\n", name, w_ - wlast, c_ - clast); wlast = w_; clast = c_; } while (0)
#define TSTART double wlast = tnow(CLOCK_MONOTONIC), clast = tnow(CLOCK_PROCESS_CPUTIME_ID)
#else
#define TMARK(name) ((void)0)
#define TSTART ((void)0)
#endif

/* ---- quadrics --------------------------------------------------------------
 * Q(p) = p'Ap + 2b'p + c, A symmetric; w sums the plane weights, so
 * Q(p)/w is the mean squared distance to the merged planes.  Face planes
 * weigh 1, more only for large faces (quad_face_plane). */
typedef struct quad {
    double a00, a01, a02, a11, a12, a22, b0, b1, b2, c, w;
} quad;

static inline void quad_plane(quad *q, double nx, double ny, double nz, double d, double w) {
    q->a00 += w * nx * nx; q->a01 += w * nx * ny; q->a02 += w * nx * nz;
    q->a11 += w * ny * ny; q->a12 += w * ny * nz; q->a22 += w * nz * nz;
    q->b0 += w * nx * d; q->b1 += w * ny * d; q->b2 += w * nz * d;
    q->c += w * d * d;
    q->w += w;
}

static inline void quad_add(quad *q, const quad *r) {
    q->a00 += r->a00; q->a01 += r->a01; q->a02 += r->a02;
    q->a11 += r->a11; q->a12 += r->a12; q->a22 += r->a22;
    q->b0 += r->b0; q->b1 += r->b1; q->b2 += r->b2;
    q->c += r->c; q->w += r->w;
}

static inline double quad_eval(const quad *q, const double p[3]) {
    double x = p[0], y = p[1], z = p[2];
    double v = q->a00 * x * x + q->a11 * y * y + q->a22 * z * z +
               2 * (q->a01 * x * y + q->a02 * x * z + q->a12 * y * z) +
               2 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
    return v > 0 ? v : 0;
}

/* Minimise Q(p) + r|p - m|^2: the small Tikhonov term r keeps the system
 * solvable on flat and ridge regions and holds p at m along the directions
 * the planes do not constrain.  Returns 0 when the system is still
 * singular. */
static inline int quad_solve(const quad *q, const double m[3], double p[3]) {
    double r = 1e-6 * (q->a00 + q->a11 + q->a22) + 1e-300;
    double a = q->a00 + r, b = q->a01, c = q->a02, d = q->a11 + r, e = q->a12, f = q->a22 + r;
    double x0 = -q->b0 + r * m[0], x1 = -q->b1 + r * m[1], x2 = -q->b2 + r * m[2];
    double c00 = d * f - e * e, c01 = c * e - b * f, c02 = b * e - c * d;
    double det = a * c00 + b * c01 + c * c02;
    if (!(fabs(det) > 1e-30)) return 0;
    double c11 = a * f - c * c, c12 = b * c - a * e, c22 = a * d - b * b;
    double inv = 1.0 / det;
    p[0] = (c00 * x0 + c01 * x1 + c02 * x2) * inv;
    p[1] = (c01 * x0 + c11 * x1 + c12 * x2) * inv;
    p[2] = (c02 * x0 + c12 * x1 + c22 * x2) * inv;
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

static inline void face_normal(const double *p0, const double *p1, const double *p2, double n[3]) {
    double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    double v[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

static inline uint32_t hash32(uint32_t x) {
    x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
    return x;
}

/* ---- shared helpers (cg_simplify.c) ---------------------------------------- */
double simplify_bbox_diag(const cg_mesh *m, double center[3]);
cg_result simplify_copy_tables(const cg_mesh *src, cg_mesh *out, cg_error *err);
unsigned simplify_attr_flags(const cg_mesh *m);
void simplify_collapse_stats(cg_simplify_stats *st, const cg_mesh *out, uint32_t target, double max_cost,
                             double diag, uint32_t collapses, uint32_t passes);
uint32_t simplify_face_target(const cg_simplify_options *o, uint32_t nf);

/* ---- engines ---------------------------------------------------------------- */
/* simplify_collapse.c: quadric edge collapse.  simplify_lean returns CG_OK
 * with *used = 0 when the mesh is not manifold once welded; the caller
 * then runs simplify_collapse (the cg_he engine). */
cg_result simplify_lean(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o, cg_simplify_stats *st,
                        int *used, cg_error *err);
cg_result simplify_collapse(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o, cg_simplify_stats *st,
                            cg_error *err);
/* simplify_sloppy.c: grid vertex clustering (CG_SIMPLIFY_SLOPPY). */
cg_result simplify_sloppy(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o, cg_simplify_stats *st,
                          cg_error *err);

#endif
