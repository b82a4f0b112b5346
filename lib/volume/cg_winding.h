/* cg_winding.h - generalized winding numbers of triangle sets, exact and
 * fast (hierarchical), the one inside/outside test of the volume code.
 *
 * The generalized winding number of a triangle set S at a point p is the
 * signed solid angle S subtends at p over 4 pi (Jacobson, Kavan and
 * Sorkine-Hornung, "Robust inside-outside segmentation using generalized
 * winding numbers", SIGGRAPH 2013).  For a closed, outward-oriented surface
 * it is 1 inside and 0 outside; for an open, broken or self-intersecting
 * one it degrades gracefully (about 1/2 in a hole's plane, 2 where two
 * shells overlap), so "w > 1/2" is the inside test that works on real data.
 *
 * Exact: the sum of the triangles' solid angles (Van Oosterom and Strackee,
 * "The solid angle of a plane triangle", IEEE Trans. Biomed. Eng. 1983).
 * Fast: a bounding-volume tree over the triangles keeps each node's
 * area-weighted normal sum and centre; a node seen from farther than
 * beta times its radius contributes its dipole term N.(c - p) / |c - p|^3
 * instead of its triangles (Barill, Dickson, Schmidt, Levin and Jacobson,
 * "Fast winding numbers for soups and clouds", SIGGRAPH 2018, first order).
 * The error of a dipole term falls as (r / d)^2; beta = 3 keeps the sum
 * within about 0.02 of the exact value at points a voxel or more away from
 * the surface, which is all the sign of a distance field needs.
 *
 * The tree is read-only after the build; queries may run on any number of
 * threads. */
#ifndef CG_WINDING_H
#define CG_WINDING_H

#include "cg_bvh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Signed solid angle of triangle (a, b, c) at p, in steradians (positive
 * when p sees the triangle's back, i.e. lies on the side its normal points
 * away from, so the angles of a closed outward surface sum to 4 pi inside). */
double cg_solid_angle(const double p[3], const double a[3], const double b[3], const double c[3]);

typedef struct cg_winding_node {
    double n[3];      /* sum of the area vectors (cross / 2) of the node's triangles */
    double c[3];      /* area-weighted centroid (box centre when the area is 0) */
    double r;         /* radius of a sphere about c holding every triangle */
} cg_winding_node;

typedef struct cg_winding {
    cg_bvh bvh;               /* the tree (its own copy of the triangles) */
    cg_winding_node *nodes;   /* one per bvh node */
    double beta;              /* far-field ratio, default 3 */
} cg_winding;

/* Builds the tree over triangles tris (3 indices each) of pos (3 floats per
 * vertex).  Triangles with a bad index or a non-finite corner are left
 * out (as in cg_bvh).  beta <= 0 means 3. */
cg_result cg_winding_build(cg_winding *w, const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                           double beta, cg_error *err);
void cg_winding_free(cg_winding *w);

/* Winding number at p: fast (hierarchical) and exact (every triangle). */
double cg_winding_number(const cg_winding *w, const double p[3]);
double cg_winding_number_exact(const cg_winding *w, const double p[3]);

#ifdef __cplusplus
}
#endif
#endif
