/* cg_holefill.h - fill the holes of a triangle mesh (Liepa 2003).
 *
 * The pipeline of P. Liepa, "Filling holes in meshes" (SGP 2003), the same
 * as CGAL's triangulate_refine_and_fair_hole:
 *   1. triangulate each boundary loop by dynamic programming over the loop's
 *      vertices, minimising first the worst dihedral angle and then the area
 *      (Barequet-Sharir weight); long loops fall back to a cheaper method;
 *   2. refine: split patch triangles until their size matches the scale of
 *      the surrounding mesh (Liepa's sigma, the mean edge length at the
 *      boundary vertices), relaxing patch edges Delaunay-like by flips;
 *   3. fair: move the inserted vertices to minimise a discrete bi-Laplacian
 *      (thin plate, cotangent weights, area-normalised) energy with the
 *      boundary and its neighbour ring fixed, so the patch continues the
 *      surrounding curvature instead of staying flat (conjugate gradients,
 *      matrix-free; no external solver).
 * Loops that touch themselves (a vertex visited twice) are split at the
 * repeated vertex into simple loops, each filled on its own: this also
 * resolves pinched vertices that sit on holes.  Diagonals that would repeat
 * an existing edge are never created, so the result stays a manifold.
 * The outside of a flat sheet (a loop around an edge-connected component
 * whose faces all face one way, to 1e-6, wound against them) is left open
 * and counted as skipped when the sheet is the whole mesh or the loop has
 * more than 200 edges: its patch would be the sheet's own back laid onto
 * it, a zero-volume double cover crossing the sheet everywhere (34 million
 * crossing pairs for a 16000-gon).  Holes in a flat sheet (wound with its
 * faces) are filled, and so is a small flat piece of a larger mesh.
 * Cost: O(n^3) for a loop of n <= 200 edges; longer loops are first cut
 * along their narrowest waist (a 2000-edge hole takes about a second,
 * mostly fairing).
 */
#ifndef CG_HOLEFILL_H
#define CG_HOLEFILL_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_fill_options {   /* zeroed = defaults */
    uint32_t max_hole_edges;       /* leave holes with more boundary edges alone; 0 = no limit */
    int no_refine;                 /* minimal-area triangulation only */
    int no_fair;                   /* no fairing of the inserted vertices */
} cg_fill_options;

typedef struct cg_fill_stats {
    uint32_t holes, filled, skipped;  /* boundary loops found / filled / left alone; a loop
                                         that touches itself counts once per simple part,
                                         except when skipped as a whole for max_hole_edges */
    uint32_t faces_added, vertices_added;
} cg_fill_stats;

/* Fill the holes of a triangle mesh that builds as a manifold half-edge mesh
 * (cg_he_build without splitting) and is consistently oriented.  New faces
 * follow the orientation of the surrounding faces; new vertices get
 * attributes interpolated from the hole's boundary.  CG_ERR_TOPOLOGY if the
 * input is not manifold.
 *
 * Pinched vertices (faces forming several fans) are accepted when the mesh
 * has no other defect: the hole loops through them are split there, and
 * filling closes the fan; non-manifold edges and orientation conflicts
 * give CG_ERR_TOPOLOGY.  Polygons are allowed (new faces are triangles).
 *
 * opt and st may be NULL (defaults / no stats).  Existing vertices and
 * faces keep their indices and order: new vertices are appended after
 * m->nv and new faces after m->nf (with group/material copied from a face
 * next to the hole), so callers can tell the patch apart.  Corners of new
 * faces at the hole's rim use the mesh vertex of the adjacent face (seams
 * kept); new vertices get uvs and colours averaged from the triangle they
 * split (so interpolated from the rim) and normals from the patch's
 * area-weighted face normals.  A boundary of 1 or 2 edges, or a lone
 * triangle, is skipped.  On error m is unchanged. */
cg_result cg_fill_holes(cg_mesh *m, const cg_fill_options *opt, cg_fill_stats *st, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
