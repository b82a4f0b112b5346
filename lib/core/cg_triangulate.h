/* cg_triangulate.h - polygons to triangles, one algorithm for every command.
 *
 * A polygon (a face of 4 or more corners) becomes n-2 triangles over its own
 * corners, no new vertices, every corner used, each triangle wound like the
 * polygon.  Everything in cg that needs triangles (repair, render, simplify,
 * strip, the hole filler's input) calls this, so a polygon is cut the same
 * way everywhere.  (The defect report alone still judges polygons as fans,
 * on purpose: see doc/architecture.md.)
 *
 * METHOD.  Ear clipping (G. H. Meisters, "Polygons have ears", Amer. Math.
 * Monthly 82, 1975; D. Eberly, "Triangulation by ear clipping", Geometric
 * Tools, 2002) in the plane of the polygon:
 *   - plane: the dominant axis of the Newell normal is dropped, so the 2D
 *     coordinates are the input floats themselves; the orientation test
 *     (the 2x2 determinant) is then evaluated exactly: a floating-point
 *     filter and, when it cannot decide, an exact sum of the six float
 *     products (each exact in double), as in J. R. Shewchuk, "Adaptive
 *     precision floating-point arithmetic and fast robust geometric
 *     predicates", DCG 18, 1997.  Nearly collinear runs (a 16000-gon's
 *     neighbours are 1e-7 off a line) are judged right.
 *   - ear test: only vertices that are not strictly convex can lie in an
 *     ear (Eberly); they are kept in a uniform grid over the polygon's box,
 *     so a test looks at the few of them near the ear (the z-order hash of
 *     mapbox/earcut serves the same purpose).  A convex polygon has none:
 *     every test is O(1).
 *   - order: after an ear (a, b, c) is cut, the next ears are tried at c
 *     and a in turn (while the new diagonal is at most 1.5 times as long
 *     as a-c), so a convex stretch becomes a strip across the polygon
 *     (triangles of height ~ the edge length), not a fan (one vertex of
 *     valence n, triangles reaching across the whole polygon) nor the
 *     "every other vertex" pattern (n/2 triangles of three neighbouring
 *     corners, whose height on a large round polygon is at the precision
 *     of the coordinates).  The strip starts at the extreme vertex along
 *     the polygon's longest extent.  Elsewhere the scan goes on around the
 *     polygon as in earcut.
 * Cost: O(n) per polygon for convex ones, O(n * k) in general (k reflex
 * vertices near an ear: a few); O(n^2) only for adversarial shapes.  A
 * 16000-gon takes a couple of milliseconds.  Quads (n = 4) are cut along
 * c0-c2 (the fan's choice, so quad meshes keep their look) unless that
 * diagonal leaves the quad, then along c1-c3.
 *
 * DEGENERATE INPUT.  Duplicate points, collinear runs, spikes, polygons that
 * touch themselves (a keyhole), cross themselves or are far from planar
 * never fail and always give n-2 triangles: when no proper ear is left,
 * a zero-area ear at a repeated or collinear corner is cut, and failing
 * that the most convex corner is cut regardless (the triangles may then
 * overlap: the polygon had no valid triangulation in its plane).  Those
 * polygons are flagged CG_TRI_DEGENERATE / CG_TRI_FORCED.  A polygon with
 * no area in any plane (all corners on one line) gets the fan.
 */
#ifndef CG_TRIANGULATE_H
#define CG_TRIANGULATE_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reusable scratch memory for cg_triangulate_polygon (a zeroed struct is
 * empty; grown on demand; cg_tri_scratch_free releases it). */
typedef struct cg_tri_scratch {
    void *buf;
    size_t cap;
} cg_tri_scratch;
void cg_tri_scratch_free(cg_tri_scratch *s);

/* Flags returned by cg_triangulate_polygon (0 = a proper triangulation:
 * every triangle strictly positive in the polygon's plane). */
enum {
    CG_TRI_DEGENERATE = 1, /* some triangle has zero area (repeated/collinear corners) */
    CG_TRI_FORCED = 2,     /* no valid ear was left: some triangle may overlap others */
    CG_TRI_FLAT = 4        /* the polygon has no area in any plane: fan */
};

/* Triangulate the polygon loop[0..n-1] (vertex indices into pos, 3 floats
 * per vertex; the caller guarantees loop[i] < the vertex count and finite
 * positions are not required, NaNs just make a fan).  Writes 3*(n-2) vertex
 * indices, values taken from loop, to out_tris (the caller's array, at
 * least 3*(n-2) entries); every triangle keeps the loop's winding.  n < 3
 * writes nothing.  scratch may be NULL (then memory is allocated and freed
 * inside).  *flags (may be NULL) receives CG_TRI_* bits.  Returns the
 * number of triangles written (n-2, or 0 for n < 3), or (size_t)-1 when
 * scratch memory could not be allocated (err says so; out_tris then holds
 * the fan, so a caller may go on). */
size_t cg_triangulate_polygon(const float *pos, const uint32_t *loop, size_t n, uint32_t *out_tris,
                              cg_tri_scratch *scratch, unsigned *flags, cg_error *err);

/* Triangles that faces [offsets] give: sum of (size - 2) over faces of 3+
 * corners (offsets NULL: nf, all triangles). */
uint64_t cg_triangulated_count(const uint32_t *offsets, uint32_t nf);

typedef struct cg_tri_stats {
    uint32_t polygons;  /* faces of 4+ corners cut */
    uint32_t degenerate; /* of them flagged CG_TRI_DEGENERATE or CG_TRI_FLAT */
    uint32_t forced;    /* of them flagged CG_TRI_FORCED */
    uint32_t max_size;  /* largest face */
} cg_tri_stats;

/* Triangulate the faces of a face set (corners/offsets as in cg_mesh;
 * offsets NULL = triangles, copied).  tris: the caller's array of 3 *
 * cg_triangulated_count(offsets, nf) entries; face_of (may be NULL): one
 * entry per triangle, its source face.  Faces of fewer than 3 corners give
 * none.  st may be NULL.  CG_ERR_NOMEM only. */
cg_result cg_triangulate_faces(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf,
                               uint32_t *tris, uint32_t *face_of, cg_tri_stats *st, cg_error *err);

/* out = in with every face triangulated (faces of < 3 corners dropped),
 * offsets NULL; vertices and their attributes, name tables and per-face
 * group/material (copied to each triangle of a face) kept.  out may be in:
 * converted in place (only the face arrays are replaced).  An all-triangle
 * in is copied (or left alone in place).  On error out is unchanged (in
 * place: in is unchanged). */
cg_result cg_mesh_triangulate(const cg_mesh *in, cg_mesh *out, cg_tri_stats *st, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
