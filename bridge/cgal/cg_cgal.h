/* cg_cgal.h - CGAL (Polygon Mesh Processing) behind a plain C API.
 *
 * Everything here converts a cg_mesh to a CGAL::Surface_mesh, runs one PMP
 * algorithm and converts back.  The conversion welds vertices by exact
 * position (cg_weld_exact), so attribute seams are not cracks, and
 * fan-triangulates polygons (c0, ci, ci+1) like cg_report.  Faces that do not
 * fit a manifold Surface_mesh (non-manifold edges, repeated indices) are
 * skipped by the conversion; functions that need them say what they do.
 *
 * Kernel: Exact_predicates_inexact_constructions_kernel (exact predicates,
 * double constructions).  Face indices in results are indices of the
 * caller's faces (source faces, as in cg_report's lists).
 *
 * Attributes: operations that only read the mesh keep it untouched.  The
 * operations that rebuild it (resolve, fill, repair pipeline) return
 * positions plus the attributes that can be carried honestly: a vertex that
 * survives keeps the attributes of the original vertex it came from (the
 * smallest index of its exact-position class); new vertices take those of
 * the nearest surviving original vertex on their face.  Seams (split
 * vertices) do not survive a CGAL round trip: CGAL has one vertex per point.
 * Face labels (group, material) are dropped by those operations.
 *
 * Errors: every C++ exception is caught and returned as a cg_result with a
 * one-line message naming the CGAL function.  Available when the build
 * defines CG_HAVE_CGAL_BRIDGE (target cg_cgal, bridge/cgal/CMakeLists.txt,
 * CGAL found).  The thin CGAL calls are in cg_cgal.cpp, our own union by
 * winding numbers in winding_union.cpp; the reference repair pipeline
 * written with CGAL is test-only (tests/oracle/cgal).
 */
#ifndef CG_CGAL_H
#define CG_CGAL_H

#include "cg_mesh.h"
#include "cg_report.h"
#include "cg_holefill.h"
#include "cg_csg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Face pairs (i, j), i < j, of a triangle mesh whose triangles intersect
 * other than at a shared vertex/edge (CGAL PMP::self_intersections).
 * pairs may be NULL (count only); max_pairs 0 = no limit.
 * Polygons are fan-triangulated; a pair is reported once per pair of source
 * faces, and fan triangles of one polygon crossing each other are not
 * reported (a polygon cannot be paired with itself).  Triangles are
 * tested as a soup (no manifold conversion), with exact predicates: unlike
 * a floating-point checker, coplanar overlaps and triangles touching at a
 * point that is not a shared vertex count.  Zero-area triangles are
 * ignored (CGAL cannot define their intersection).  When pairs is given,
 * pairs->idx holds 2*pairs->n face indices, sorted by (i, j); the caller
 * frees pairs->idx.  *count is the number of pairs found (at most
 * max_pairs when max_pairs > 0).  Uses both cores when TBB is available. */
cg_result cg_cgal_self_intersections(const cg_mesh *m, uint64_t max_pairs, uint64_t *count,
                                     cg_index_list *pairs, cg_error *err);

/* Resolve self-intersections in place with CGAL's experimental
 * remove_self_intersections (it cuts out the intersecting region and refills
 * it by smoothing or hole filling).  (A union, which keeps the surface and
 * removes only what lies inside, is cg_cgal_winding_union below.)  Two tries, keeping the genus then
 * not; holes a try leaves in a closed mesh are filled.  A try is kept only if
 * it leaves fewer pairs, keeps 90% of the area and neither opens a closed
 * mesh nor breaks a manifold one: otherwise the mesh is left untouched (so
 * this never makes a mesh worse; *pairs_after then equals the count before).
 * Works best on a manifold, consistently oriented triangle mesh (run
 * cg-repair's cleanup first): non-manifold input goes through
 * orient_polygon_soup, which CGAL's removal often handles badly.
 * *pairs_after (may be NULL) is the number of intersecting pairs left.  A
 * mesh that was changed comes back as triangles, with attributes as
 * described at the top of this file; one that was not is left as it was. */
cg_result cg_cgal_resolve_self_intersections(cg_mesh *m, uint64_t *pairs_after, cg_error *err);

/* CGAL's triangulate_refine_and_fair_hole on every hole up to max_hole_edges
 * boundary edges (0 = all): the reference for our own hole filler
 * (cg_fill_holes).  Same preconditions and attribute rules as above.
 * st (may be NULL) receives the counts. */
cg_result cg_cgal_fill_holes(cg_mesh *m, uint32_t max_hole_edges, cg_fill_stats *st,
                             cg_error *err);

/* Union of the closed components of a manifold triangle mesh that overlap
 * (PMP::corefine_and_compute_union, largest component first): a solid
 * modelled as interpenetrating shells (eyes stuck into a head, a handle
 * through a pot) becomes one shell without self-intersections.  Components
 * that are open or intersect themselves, and unions CGAL refuses, are left
 * as they are, and so is every shell not reached within 4 s (assemblies of
 * a hundred interpenetrating shells would take tens of seconds).  Positions only (attributes and labels are dropped; the
 * caller carries them over).  *merged (may be NULL) = unions made.
 * CG_ERR_TOPOLOGY when the mesh does not build as a manifold. */
cg_result cg_cgal_union_components(cg_mesh *m, uint32_t *merged, cg_error *err);

/* The union of the closed components of a manifold triangle mesh, by
 * winding numbers (our own algorithm on CGAL's exact kernel,
 * winding_union.cpp): the closed, non-degenerate components (each turned
 * outward first) are cut along every intersection with one another and
 * with themselves, exactly (an arrangement: coplanar overlaps and three
 * triangles through one point included), and the faces with a positive
 * winding number on one side and none on the other are kept, facing out.
 * Shells that interpenetrate, fold through themselves or touch along faces
 * become the boundary of their union.  Open components are kept as they
 * are.  Positions only (attributes and labels are dropped; the caller
 * carries them over).  Intersection points are exact until they are
 * rounded to floats at the end: the caller must count the pairs again.
 * *united = 1 when m was replaced, 0 when it was left untouched (nothing
 * closed, or a winding number that no ray could find).
 * CG_ERR_TOPOLOGY when the mesh does not build as a manifold. */
cg_result cg_cgal_winding_union(cg_mesh *m, uint32_t *united, cg_error *err);

/* The cut hook of cg_csg (cg_csg.h's cg_csg_hooks): the same exact
 * arrangement as the winding union, for the triangles of the given pairs
 * only, and the exact ray that classifies a patch whose faces were all
 * cut.  One thread at a time per cut (CGAL's lazy exact numbers are not
 * shared safely). */
cg_result cg_cgal_csg_cut(const double *pts, uint32_t np, const uint32_t *tri, uint32_t nt, const uint32_t *pairs,
                          uint64_t npairs, cg_csg_cut *out, cg_error *err);
cg_result cg_cgal_csg_winding(const cg_csg_cut *cut, uint32_t k, const double *pts, uint32_t np, const uint32_t *tri,
                              const uint32_t *label, uint32_t nt, uint32_t nlabels, int *back, int *front, int *found,
                              cg_error *err);
void cg_cgal_csg_free(cg_csg_cut *cut);

#ifdef __cplusplus
}
#endif
#endif
