/* cg_cubes.h - voxels back to a mesh as cubes: the boundary faces of the
 * occupied voxels, coplanar neighbours merged greedily into rectangles
 * (the "Minecraft" look), as a closed, oriented 2-manifold.
 *
 * OCCUPIED.  Voxel (i, j, k) is occupied when its value is > iso in a fog
 * volume (occupancy, density) and < iso otherwise (a level set: inside is
 * negative); tiles count as their 8^3 voxels.  Its cube spans world
 * origin + voxel * (i -+ 1/2, j -+ 1/2, k -+ 1/2).
 *
 * MERGING.  The unit faces between an occupied and an empty voxel, per
 * plane and facing, merged greedily into maximal rectangles (rows first,
 * then as many whole rows as match; Lysenko's "Meshing in a Minecraft game",
 * 2012).  A rectangle's edges carry every corner of the rectangles on the
 * same line as a vertex (a straight angle), so no T-junction is left: each
 * edge of the result is shared by exactly two faces.  Each rectangle is
 * then cut into triangles, none of zero area: two for a plain quad, a fan
 * from a corner whose sides hold no extra vertex, else a fan from its
 * centre; or kept as a convex polygon, counter-clockwise from outside
 * (options.polygons; such polygons have straight angles, which fans from a
 * corner turn into zero-area triangles).
 *
 * MANIFOLD.  The occupied voxels are connected through faces only: where
 * two touch along an edge or at a corner alone, the surface is split
 * there.  Each lattice point gets one vertex per sheet of the surface
 * through it (a table over the 256 occupancy patterns of its 8 voxels),
 * and an edge where two voxels meet diagonally gets a midpoint vertex per
 * voxel, so the two sheets share no edge.  Coincident vertices are then
 * the only trace of the contact; every vertex's faces form one fan.
 *
 * Preconditions: v->voxel > 0; the occupied voxels within +-2^19 of their
 * bounding box's corner (CG_ERR_UNSUPPORTED otherwise). */
#ifndef CG_CUBES_H
#define CG_CUBES_H

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_cubes_options {
    double iso;  /* occupancy threshold (default 0: any positive fog value, any negative distance) */
    int no_merge; /* 1: one quad per unit face (no greedy merging) */
    int polygons; /* 1: rectangles as polygons (with their straight-angle vertices), not triangles */
    unsigned threads; /* 0 = 2; the result is the same for any number */
} cg_cubes_options;

typedef struct cg_cubes_info {
    uint64_t voxels;      /* occupied voxels */
    uint64_t unit_faces;  /* boundary unit faces before merging */
    uint32_t rectangles;  /* rectangles (the faces with options.polygons) */
    uint32_t split_vertices; /* extra vertex copies at edge and corner contacts */
} cg_cubes_info;

/* The cube surface of v's occupied voxels into out (freed first; empty
 * when nothing is occupied).  info may be NULL. */
cg_result cg_volume_cubes(const cg_volume *v, const cg_cubes_options *o, cg_mesh *out, cg_cubes_info *info,
                          cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
