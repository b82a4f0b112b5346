/* cg_csg_sdf.h - mesh booleans through signed distance fields: the
 * approximate, always-robust alternative to exact booleans (cg-csg
 * --method sdf --voxel S).
 *
 * WHAT.  The boolean expression is a parsed cg_sdf (cg_sdf_parse: '|'
 * union, '&' intersection, '-' difference, '^' symmetric difference,
 * parentheses, and anything else the grammar allows: transforms, offsets,
 * smooth blends, primitives) whose externals are the meshes: external i is
 * meshes[i], in cg_sdf_external order (the order of first appearance in the
 * text).  Each mesh becomes its signed distance band at voxel o->voxel,
 * signed by generalized winding numbers (cg_sdf_from_mesh through
 * cg_sdf_bind_mesh, the path cg-sdf takes for the same expression), the
 * expression is sampled into a narrow band of that voxel
 * (cg_volume_from_sdf), and its zero set is contoured back by marching
 * cubes (cg_volume_contour, CG_CONTOUR_MC, iso 0).
 *
 * THE RESULT is a triangle mesh, welded (one vertex per crossed grid edge),
 * a closed, oriented 2-manifold with normals outward, in the meshes' world
 * coordinates; possibly empty (an intersection of disjoint solids: CG_OK,
 * 0 triangles).  It is the boolean up to the voxel: surfaces move by a
 * fraction of a voxel, sharp edges and corners are rounded off at the
 * voxel's scale, and parts or gaps thinner than about a voxel may vanish
 * or merge.  The inputs need not be closed or clean: open, overlapping and
 * self-intersecting meshes take the inside their winding numbers define.
 * The cost follows the surface: about (area / voxel^2) * 22 voxels per
 * mesh band (3 + CG_SDF_MESH_MARGIN each side) and 6 per result, so
 * halving the voxel quadruples it; most of the time is the meshes' exact
 * distances (two 4k-triangle balls of radius 6.9: 0.8 s at voxel 0.2,
 * 2.3 s at 0.1, on two cores).
 *
 * PRECONDITIONS.  expr finished (cg_sdf_parse / cg_sdf_finish does that);
 * n == cg_sdf_external_count(expr) and every meshes[i] non-NULL; the
 * expression bounded (a complement or a plane not intersected away is
 * refused); o->voxel > 0 and finite.  Every mesh must define a volume: a
 * mesh without a usable triangle, or whose winding number exceeds 1/2 at no
 * voxel of its band (a single open sheet, flat or bent; a closed surface
 * facing inward) has no inside to combine and is refused rather than
 * silently contributing nothing.  Open meshes that do enclose something (a
 * scan with holes, a bowl) are used with the inside their winding numbers
 * give.  out is a zeroed or initialised mesh; it is freed first, and holds
 * the result on CG_OK and an empty mesh otherwise.  expr's externals are bound to the meshes'
 * fields during the call and unbound again before it returns (so expr can
 * be reused, and is left unbound).  info may be NULL.
 *
 * ERRORS.  CG_ERR_INVALID: a precondition above ("voxel size must be a
 * positive number", "the expression names 2 meshes, 3 given", "the
 * expression is unbounded ..."), a mesh that defines no volume (the message
 * names it: "mesh 1 'b.ply' defines no volume: an open sheet (160 boundary
 * edges) whose winding number exceeds 1/2 nowhere: nothing is inside"), or a
 * band over o->max_memory (with the estimate); CG_ERR_NOMEM;
 * CG_ERR_UNSUPPORTED (a result of more than 2^32 - 1 vertices).  A failure
 * from one mesh's band is prefixed by that mesh's index and name.
 *
 * THREADS.  The distances, signs, sampling and contouring run on o->threads
 * threads (0 = every online core).  The call is reentrant (no global state)
 * but it binds expr's externals: two calls must not share one expr. */
#ifndef CG_CSG_SDF_H
#define CG_CSG_SDF_H

#include <stdint.h>

#include "cg_mesh.h"
#include "cg_sdf.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_csg_sdf_options {
    double voxel;        /* > 0, world units */
    int threads;         /* 0 = all cores */
    uint64_t max_memory; /* bytes, 0 = none: the mesh bands and the result's band together, checked
                            before each is allocated (the contour's memory is not counted) */
    /* Called from the calling thread between and within steps ("triangles",
     * "bin", "distance", "sign" of each mesh's band, "sample", "cells") with
     * the fraction of that step done; NULL = none. */
    void (*progress)(void *user, const char *what, double fraction);
    void *progress_user;
} cg_csg_sdf_options;

typedef struct cg_csg_sdf_info {
    uint64_t active_voxels; /* of the result's band (the sampled expression) */
    uint32_t triangles_in;  /* triangles of all meshes used for their bands */
    double seconds;         /* wall clock of the whole call */
} cg_csg_sdf_info;

/* The boolean expr (a parsed cg_sdf whose externals are the meshes:
 * external i is meshes[i], in cg_sdf_external order) evaluated on signed
 * distance fields of voxel o->voxel and contoured back to a closed mesh
 * (marching cubes, outward).  See above for the preconditions, errors and
 * threads. */
cg_result cg_csg_sdf(cg_sdf *expr, const cg_mesh *const *meshes, uint32_t n, const cg_csg_sdf_options *o, cg_mesh *out,
                     cg_csg_sdf_info *info, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
