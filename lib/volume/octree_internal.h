/* octree_internal.h - pieces shared by cg_octree.c and octree_contour.c. */
#ifndef CG_OCTREE_INTERNAL_H
#define CG_OCTREE_INTERNAL_H
/* 1 when the corners in inside (bit c = corner c of cg_vol_lerp3's order)
 * and the others are each one edge-connected set and no face has its
 * inside corners on one diagonal: a cell the surface crosses as one simple
 * sheet (Ju et al. 2002's topological safety test, on the corners). */
int cg_oct_simple_sheet(unsigned inside);
#endif
