/* cg_subdiv.h - uniform subdivision: Loop, Catmull-Clark, sqrt(3), modified
 * butterfly, midpoint.
 *
 * Each level builds the half-edge connectivity of the current mesh
 * (cg_he, positions welded when exactly equal, non-manifold parts cut) and
 * writes a new indexed face set:
 *  - LOOP (triangles only, x4 faces): Loop's weights, alpha(n) = (40 - (3 +
 *    2 cos(2 pi / n))^2) / 64, as OpenMesh's LoopT.
 *  - CATMULL_CLARK (any polygons; every n-gon gives n quads): face point =
 *    vertex average, edge point = (a + b + f0 + f1) / 4, vertex = ((n-2) v +
 *    (1/n) sum(neighbours) + (1/n) sum(face points)) / n.
 *  - SQRT3 (Kobbelt; triangles only, x3 faces): face centroids inserted, old
 *    vertices relaxed with alpha(n) = (4 - 2 cos(2 pi / n)) / 9, old edges
 *    flipped.  Boundary (and crease) edges are not flipped; on odd levels
 *    (the 2nd, 4th, ...) they are trisected with the (1 16 10)/27 masks and
 *    their vertices move by (4 19 4)/27, on even levels they stay, as in
 *    Kobbelt's paper and OpenMesh's Sqrt3T, so two levels refine a boundary
 *    curve by 3.
 *  - BUTTERFLY (triangles only, x4, interpolating): Zorin's modified
 *    butterfly: the 10-point stencil between regular vertices, the K-stencil
 *    (K = 3, 4, >= 5) at an extraordinary end (the average of both when both
 *    are), the 4-point rule (-1 9 9 -1)/16 on boundary and crease curves;
 *    interior edges touching the boundary at both ends take the midpoint.
 *  - MIDPOINT: linear; triangles split in 4, other polygons in quads around
 *    the centroid (bilinear).
 *
 * BOUNDARIES AND CREASES.  Boundary edges, edges whose dihedral angle (the
 * angle between the two face normals) exceeds crease_angle degrees on the
 * input, and edges listed in crease_edges are sharp.  Their children stay
 * sharp on every level.  Loop and Catmull-Clark refine sharp curves as
 * cubic B-splines: edge point = midpoint, a vertex on two sharp edges moves
 * to (1 6 1)/8 of itself and its two sharp neighbours, a vertex on three or
 * more stays put (a corner).  sqrt(3) and butterfly use their curve rules
 * above.  (OpenMesh's CatmullClarkT uses (v + e0 + e1)/3 on the boundary
 * instead of the B-spline rule, so boundary vertices differ from it.)
 *
 * ATTRIBUTES.  uvs and colours are interpolated linearly (face-varying
 * linear, OpenSubdiv's FVAR_LINEAR_ALL): an edge point gets the average of
 * its edge's two corner values, a face point the average of the face's
 * corners, a vertex keeps its value.  Seams survive: where the two faces of
 * an edge (or the faces around a vertex) see different uvs or colours, the
 * new points are split vertices with bit-identical positions.  sqrt(3) does
 * not flip seam edges.  Normals, when the input has them, are recomputed
 * (angle-weighted, welded) on the result.  Per-face groups and materials are
 * inherited.  Unreferenced input vertices are dropped.
 *
 * Cost per level: O(corners) time and memory.
 */
#ifndef CG_SUBDIV_H
#define CG_SUBDIV_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_subdiv_scheme {
    CG_SUBDIV_LOOP = 0,
    CG_SUBDIV_CATMULL_CLARK,
    CG_SUBDIV_SQRT3,
    CG_SUBDIV_BUTTERFLY,
    CG_SUBDIV_MIDPOINT
} cg_subdiv_scheme;

typedef struct cg_subdiv_options {
    cg_subdiv_scheme scheme;
    unsigned levels;              /* 0 = copy (attributes as above) */
    double crease_angle;          /* degrees; <= 0 = no angle creases */
    const uint32_t *crease_edges; /* ncrease_edges pairs of input vertex indices, or NULL */
    uint32_t ncrease_edges;
    /* Called before each level with the levels done so far and the face
     * count about to be refined, from the calling thread; NULL = none. */
    void (*progress)(void *user, unsigned level, uint32_t faces);
    void *progress_user;
} cg_subdiv_options;

/* Subdivide m into out (overwritten; left empty on error).  Fails with
 * CG_ERR_INVALID for a triangle-only scheme on polygons and for a result
 * over 2^32-1 vertices or corners. */
cg_result cg_subdivide(const cg_mesh *m, const cg_subdiv_options *opt, cg_mesh *out, cg_error *err);

/* "loop", "catmull-clark" (also "cc"), "sqrt3", "butterfly", "midpoint"
 * (also "linear"); -1 when unknown. */
int cg_subdiv_scheme_from_name(const char *name);
const char *cg_subdiv_scheme_name(cg_subdiv_scheme s);

#ifdef __cplusplus
}
#endif
#endif
