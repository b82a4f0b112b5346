/* csg_internal.h - what the files of lib/csg share (not public).
 *
 * Exact predicates on lattice points.  Coordinates are integers with
 * |x| < 2^40 held in int64 (inputs are below 2^38; a ray origin is three
 * times a centroid): differences stay below 2^41, so a 2-D orientation is
 * exact in 128 bits (products < 2^82) and so is a 3-D one (a cross product
 * below 2^83 times a difference below 2^41, three terms: < 2^126).  Every
 * coordinate and difference is also exact in a double, which gives the
 * floating filter its answer first; the 128-bit sum runs only near zero.
 */
#ifndef CSG_INTERNAL_H
#define CSG_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "cg_csg.h"

typedef __int128 csg_i128;

/* Sign of (b - a) x (c - a) . (d - a): positive when d is on the side the
 * normal of the counter-clockwise triangle (a, b, c) points to. */
static inline int csg_orient3d(const int64_t *a, const int64_t *b, const int64_t *c, const int64_t *d) {
    int64_t bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    int64_t cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    int64_t dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
    double p1 = (double)by * (double)cz, q1 = (double)bz * (double)cy;
    double p2 = (double)bz * (double)cx, q2 = (double)bx * (double)cz;
    double p3 = (double)bx * (double)cy, q3 = (double)by * (double)cx;
    double det = (p1 - q1) * (double)dx + (p2 - q2) * (double)dy + (p3 - q3) * (double)dz;
    double perm = (fabs(p1) + fabs(q1)) * fabs((double)dx) + (fabs(p2) + fabs(q2)) * fabs((double)dy) +
                  (fabs(p3) + fabs(q3)) * fabs((double)dz);
    double bound = 1.0e-15 * perm; /* > (7 + 56 eps) eps, Shewchuk's o3derrboundA */
    if (det > bound) return 1;
    if (-det > bound) return -1;
    csg_i128 nx = (csg_i128)by * cz - (csg_i128)bz * cy;
    csg_i128 ny = (csg_i128)bz * cx - (csg_i128)bx * cz;
    csg_i128 nz = (csg_i128)bx * cy - (csg_i128)by * cx;
    csg_i128 e = nx * dx + ny * dy + nz * dz;
    return (e > 0) - (e < 0);
}

/* Sign of the 2-D orientation of (a, b, c) on axes (u, v). */
static inline int csg_orient2d(const int64_t *a, const int64_t *b, const int64_t *c, int u, int v) {
    int64_t bu = b[u] - a[u], bv = b[v] - a[v], cu = c[u] - a[u], cv = c[v] - a[v];
    double l = (double)bu * (double)cv, r = (double)bv * (double)cu, det = l - r;
    double bound = 4.0e-16 * (fabs(l) + fabs(r));
    if (det > bound) return 1;
    if (-det > bound) return -1;
    csg_i128 e = (csg_i128)bu * cv - (csg_i128)bv * cu;
    return (e > 0) - (e < 0);
}

/* The axis the normal of (a, b, c) is largest along (exact: compares
 * 128-bit components), for projecting coplanar triangles. */
int csg_dominant_axis(const int64_t *a, const int64_t *b, const int64_t *c);

/* A triangle soup on the lattice: P[3*i] the points (distinct), T[3*t]
 * the corners (three distinct points, not collinear). */
typedef struct csg_soup {
    const int64_t *P;
    uint32_t np;
    const uint32_t *T;
    uint32_t nt;
} csg_soup;

/* 1 when triangles s and t meet other than at the corners they share
 * (a shared corner is the same point index): crossing, touching at a
 * point that is not a shared corner, overlapping in a plane. */
int csg_triangles_meet(const csg_soup *s, uint32_t a, uint32_t b);

/* Every pair (a < b) of triangles of s that meet (csg_triangles_meet),
 * found through a hashed grid of their boxes on nthreads threads, in
 * *pairs (2 per pair, malloc'ed, sorted); *candidates = box overlaps
 * tested.  only (may be NULL): pairs need one triangle with only[t] set. */
cg_result csg_find_pairs(const csg_soup *s, const uint8_t *only, unsigned nthreads, uint32_t **pairs,
                         uint64_t *npairs, uint64_t *candidates, cg_error *err);

/* The same for the pairs with a member flagged in only, looking at the
 * triangles near the flagged ones only (a boolean's new faces). */
cg_result csg_find_pairs_near(const csg_soup *s, const uint8_t *only, unsigned nthreads, uint32_t **pairs,
                              uint64_t *npairs, cg_error *err);

/* Winding numbers of every label at a ray origin: w[label[u]] gets the
 * signed crossings of the ray from the centroid of triangle t along axis
 * `axis` (+ direction; -1: the axis t's normal is largest on), t itself
 * excluded; *facing 0 when t is parallel to the axis (w is then unset).  The caller guarantees that no
 * other triangle touches t except along shared corners.  Exact, with a
 * symbolic perturbation of the ray (Edelsbrunner and Muecke's simulation
 * of simplicity, first order), so rays through edges and vertices count
 * each sheet once.  Returns the axis used (the one t's normal is largest
 * along, so t is crossed, not grazed) and whether the normal points along
 * the ray (+1) or against it (-1) in *facing. */
typedef struct csg_ray_grid csg_ray_grid;
void csg_ray_winding(const csg_soup *s, const uint32_t *label, uint32_t nlabels, uint32_t t, int axis,
                     const csg_ray_grid *grids, int *w, int *facing);

/* For many rays: the triangles bucketed by their box projected along an
 * axis (a G x G grid over the soup, G ~ sqrt(n / 4); a triangle covering
 * more than 64 cells is kept in a list every ray reads), so a ray reads
 * one cell.  grids[3] (one per axis, ready = 1) go to csg_ray_winding. */
struct csg_ray_grid {
    int ready;
    uint32_t G;
    double lo[2], inv[2];
    uint32_t *start; /* G * G + 2 */
    uint32_t *tri, *big, nbig;
};
cg_result csg_ray_grid_build(const csg_soup *s, int axis, csg_ray_grid *g, cg_error *err);
/* The triangles listed in the cell of (x, y) (the grid's two axes); the
 * big ones are g->big. */
void csg_ray_grid_cell(const csg_ray_grid *g, double x, double y, const uint32_t **list, uint32_t *n);
void csg_ray_grid_free(csg_ray_grid *g);

/* The corners at each vertex of a triangle list: st.c[st.start[v] ..
 * st.start[v + 1]) are v's corners, each with its face, its slot k in the
 * face and the face's next and previous vertex after v. */
typedef struct csg_corner {
    uint32_t face, k, next, prev;
} csg_corner;
typedef struct csg_star {
    uint32_t *start; /* nv + 2 */
    csg_corner *c;
} csg_star;
cg_result csg_star_build(const uint32_t *tri, uint32_t nf, uint32_t nv, csg_star *st, cg_error *err);
void csg_star_free(csg_star *st);

/* Split m (a boolean's result: triangles, closed, oriented) where it
 * touches itself along an edge or at a vertex, so that it is a
 * 2-manifold: faces around an edge of four or more are paired by angle
 * (exact on the lattice of scale), corners grouped into fans, one vertex
 * per fan.  *split = vertices added.  Positions only are copied. */
cg_result csg_make_manifold(cg_mesh *m, double scale, uint32_t *split, cg_error *err);

/* What cg_csg promises of a result, measured on its indices (vertices
 * that share a position stay apart): edges used once each way (closed,
 * and oriented with it), one fan per vertex (manifold), the volume. */
typedef struct csg_solid {
    uint64_t boundary, nonmanifold_edges, nonmanifold_vertices;
    int closed, manifold;
    double volume;
    uint32_t *scratch, scratch_n; /* internal */
} csg_solid;
cg_result csg_check_solid(const cg_mesh *m, csg_solid *v, cg_error *err);

/* The cut of the triangles that meet (csg_cut.c): transversal crossings
 * in C, named points and certified orientations; every connected set of
 * meeting triangles with anything else (touching, coplanar, undecided)
 * through hooks->cut (an error without it).  fast = 0 sends everything
 * to the hook.  all: the pieces, those cut here first (nfast), then the
 * hook's, whose pieces and points (after ours) hook holds as well, for
 * the hook's winding. */
typedef struct csg_cut {
    cg_csg_cut all;
    uint32_t nfast;          /* pieces [0, nfast) were cut here */
    uint32_t fast_triangles; /* triangles cut here */
    uint64_t hook_pairs;     /* pairs sent to the hook */
    cg_csg_cut hook;
    void *names;             /* the corners of the pieces cut here, by name (3 per piece) */
} csg_cut;
cg_result csg_cut_run(const csg_soup *s, const double *pts, const uint32_t *pairs, uint64_t npairs,
                      const cg_csg_hooks *hooks, int fast, unsigned nthreads, csg_cut *out, cg_error *err);
void csg_cut_free(csg_cut *c, const cg_csg_hooks *hooks);

/* csg_ray_winding for piece k < c->nfast: the ray leaves the piece's
 * centroid (rational, exact), along axis (-1: the one its triangle's
 * normal is largest on).  Returns 0 when the ray meets a triangle at its
 * origin (w is then unset), which a piece of a transversal cut rules out. */
int csg_cut_ray_winding(const csg_cut *c, uint32_t k, const csg_soup *s, const uint32_t *label, uint32_t nlabels,
                        int axis, const csg_ray_grid *grids, int *w, int *facing);

#endif
