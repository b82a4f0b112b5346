/* cg_openmesh.h - OpenMesh behind a C interface, used as a test oracle.
 *
 * OpenMesh is an independent half-edge implementation with its own readers.
 * cg uses it to cross-check two things: that our readers produce the same
 * vertices and faces as OpenMesh's, and that the topology our cg_report
 * computes on the raw face set (edges, boundary edges and loops, Euler)
 * agrees with what a half-edge structure counts after building the mesh.
 *
 * Nothing C++ crosses this header: every call catches all exceptions and
 * returns a cg_result with a message in the cg_error.  The output mesh is
 * owned by the caller (cg_mesh_free) and left empty on error.
 */
#ifndef CG_OPENMESH_H
#define CG_OPENMESH_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read path with OpenMesh's own reader (format chosen by OpenMesh from the
 * extension: .obj .off .ply .stl .om) into a polygon mesh, converted to a
 * cg_mesh with positions and faces only (offsets NULL when all triangles).
 * OpenMesh separates faces it cannot add (non-manifold) by duplicating their
 * vertices, and its STL reader welds by position; the result shows that.
 * Not thread-safe: it mutes OpenMesh's global error log during the read. */
cg_result cg_openmesh_read(const char *path, cg_mesh *out, cg_error *err);

/* What OpenMesh counts after building a polygon half-edge mesh from m.
 * Vertices are first welded by exact position (cg_weld_exact), as cg_report
 * does; faces that repeat a welded vertex are not offered to OpenMesh.
 *
 * Where the definitions part from cg_report's (which judges the fan
 * triangulation of each face):
 *  - edges: OpenMesh counts polygon edges; add fan_diagonals for cg_report's.
 *  - a polygon with a repeated vertex is skipped whole; cg_report keeps its
 *    fan triangles that do not repeat one.
 *  - boundary_loops are cycles of boundary halfedges.  At a pinched vertex
 *    (two boundary gaps meeting) OpenMesh's cycles split where cg_report's
 *    loops (boundary edges joined through shared vertices) stay one, so the
 *    two agree when nonmanifold_vertices is 0, and OpenMesh's count is never
 *    smaller.
 *  - faces OpenMesh refuses (a third face on an edge, a flipped neighbour)
 *    are left out of every count, so on non-manifold input the counts
 *    describe the accepted part only. */
typedef struct cg_openmesh_stats {
    uint32_t input_faces;        /* m->nf */
    uint32_t repeated_faces;     /* faces with a repeated welded vertex: skipped */
    uint32_t rejected_faces;     /* add_face refused (complex edge / vertex) */
    uint32_t faces;              /* faces OpenMesh accepted */
    uint32_t vertices;           /* welded vertices referenced by accepted faces */
    uint32_t welded_vertices;    /* distinct positions among all of m's vertices */
    uint64_t edges;              /* OpenMesh edges (polygon edges) */
    uint64_t fan_diagonals;      /* sum of (size - 3) over accepted faces: the
                                    interior edges a fan triangulation adds.
                                    cg_report judges faces fan-triangulated, so
                                    its edge count is edges + fan_diagonals
                                    (unless a diagonal repeats an edge) */
    uint64_t boundary_edges;     /* edges with one face */
    uint64_t boundary_loops;     /* cycles of boundary halfedges */
    uint64_t boundary_vertices;  /* vertices OpenMesh flags as boundary */
    uint64_t nonmanifold_vertices; /* vertices whose fans OpenMesh cannot join (!is_manifold) */
    uint32_t components;         /* face-connected components of accepted faces */
    int64_t euler;               /* vertices - edges + faces */
} cg_openmesh_stats;

cg_result cg_openmesh_stats_compute(const cg_mesh *m, cg_openmesh_stats *st, cg_error *err);

/* The OpenMesh version this bridge was built against, e.g. "9.0". */
const char *cg_openmesh_version(void);

#ifdef __cplusplus
}
#endif
#endif
