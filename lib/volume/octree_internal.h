/* octree_internal.h - pieces shared by cg_octree.c and octree_contour.c. */
#ifndef CG_OCTREE_INTERNAL_H
#define CG_OCTREE_INTERNAL_H
/* 1 when the corners in inside (bit c = corner c of cg_vol_lerp3's order)
 * and the others are each one edge-connected set and no face has its
 * inside corners on one diagonal: a cell the surface crosses as one simple
 * sheet (Ju et al. 2002's topological safety test, on the corners). */
int cg_oct_simple_sheet(unsigned inside);

#include "cg_octree.h"

/* The leaves that have finest-grid lattice point i as a corner (found from
 * the 8 finest cells around it; a leaf may come more than once): up to 8
 * (leaf, corner) pairs, corner bits as cg_vol_lerp3's (x = 4, y = 2,
 * z = 1).  Returns their count. */
unsigned cg_oct_lattice_corners(const cg_octree *o, const uint32_t i[3], cg_oct_cell cell[8], unsigned corner[8]);
#endif
