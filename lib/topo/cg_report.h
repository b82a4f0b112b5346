/* cg_report.h - defect analysis on the raw indexed face set.
 *
 * No half-edge structure is needed: the report works on any soup, however
 * broken.  Topology is judged on positions welded when exactly equal
 * (cg_weld_exact), as STL needs and as users mean "is it closed?"; the
 * duplicates themselves are reported.
 *
 * Definitions (these reproduce every OBJ/PLY/STL/OFF count of the corpus
 * MANIFEST.metrics.json and are the cg.report/1 schema, doc/report-schema.md):
 *  - polygons are fan-triangulated first, (c0, ci, ci+1) for i = 1..k-2, and
 *    everything below is counted on those triangles: "triangles" is their
 *    number, and faces in defect counts (degenerate, duplicate) and in Euler
 *    are triangles.  So a polygon that visits a vertex twice yields fan
 *    triangles that overlap (assimp_concave_polygon.obj: one 66-gon gives 64
 *    triangles, 2 non-manifold edges, 1 duplicate face).  Lists of faces hold
 *    the index of the source face, once per offending triangle.
 *  - degenerate face: a triangle with a repeated vertex after the weld, or of
 *    zero area (|cross| <= zero_area * diag^2, diag = diagonal of the bounding
 *    box).  Triangles with a repeated vertex take no part in edges,
 *    components, fans or Euler; zero-area ones do.  A face of fewer than 3
 *    corners counts as one repeated-index face.
 *  - edge: an unordered pair of welded vertices adjacent in some usable
 *    triangle (diagonals of the fans included).  boundary: 1 incident
 *    triangle; non-manifold: more than 2.
 *  - boundary loops: connected components of the graph of boundary edges
 *    (two holes touching at one vertex count as one loop).
 *  - orientation conflict: an edge with exactly 2 triangles that traverse it
 *    in the same direction.
 *  - non-manifold vertex: a vertex whose incident triangles form more than
 *    one fan (triangles joined through the 2-triangle edges around it), not
 *    counting vertices on non-manifold edges.
 *  - duplicate face: same welded vertex set as an earlier triangle (the
 *    later ones are counted and listed).
 *  - duplicate vertex: a vertex whose position equals an earlier vertex's.
 *  - unreferenced vertex: used by no face corner (before the weld).
 *  - component: an edge-connected set of usable triangles (joined through
 *    any shared edge, non-manifold ones included).
 *  - euler = V - E + F: welded vertices of usable triangles, edges, usable
 *    triangles.
 *  - closed component: no boundary or non-manifold edge and every vertex a
 *    single fan within it.  genus: sum over closed components of
 *    (2 - chi_c)/2; -1 when there is none.
 *  - area, volume: sums over all fan triangles in double; volume is the
 *    signed divergence-theorem volume about the origin.
 *  - bbox: over the referenced vertices (NaN coordinates give NaN, printed
 *    as null in JSON); zeros for a mesh without faces.
 * Vertex indices in edge and non-manifold vertex lists are welded
 * representatives: the smallest vertex index with that position.
 * Cost: O(corners) time and memory, a few linear passes, no per-element
 * allocation (the 871k-triangle dragon takes ~0.2 s).
 */
#ifndef CG_REPORT_H
#define CG_REPORT_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_REPORT_SCHEMA "cg.report/1"

/* A list of element indices (faces, vertices, or edges as vertex pairs). */
typedef struct cg_index_list {
    uint32_t n;
    uint32_t *idx;   /* n entries; for edge lists 2*n (welded vertex pairs);
                        non-NULL whenever the list was kept, even if n == 0 */
} cg_index_list;

typedef struct cg_report_options {
    int keep_lists;     /* fill the cg_index_list members (for --json) */
    double zero_area;   /* relative threshold, 0 = 1e-12 (times diag^2) */
    int no_weld;        /* measure the indexed mesh as it is: vertices that
                           share a position stay apart (a boolean's result
                           split where solids touch) */
} cg_report_options;

typedef struct cg_report {
    uint32_t vertices, faces, triangles;
    uint64_t corners;
    uint32_t welded_vertices;       /* distinct positions */
    uint64_t edges;
    uint64_t boundary_edges, boundary_loops;
    uint64_t nonmanifold_edges, nonmanifold_vertices;
    uint64_t orientation_conflicts;
    uint32_t degenerate_faces;      /* repeated index or zero area */
    uint32_t repeated_index_faces;  /* subset: repeated index after weld */
    uint32_t zero_area_faces;       /* subset: zero area (no repeat) */
    uint32_t duplicate_faces;
    uint32_t duplicate_vertices;
    uint32_t unreferenced_vertices;
    uint32_t nonfinite_vertices;    /* referenced, with a NaN or Inf coordinate */
    uint32_t components;
    uint32_t closed_components;
    int64_t euler;
    int64_t genus;                  /* -1 when undefined */
    int closed;                     /* no boundary edges, no non-manifold edges */
    int oriented;                   /* no orientation conflicts and no NM edges */
    int manifold;                   /* no NM edges and no NM vertices */
    double area;
    double volume;                  /* signed, by the divergence theorem */
    double bbox_min[3], bbox_max[3];
    uint64_t line_segments;         /* line elements the file had (OBJ l, PLY edge), which a
                                       cg_mesh does not keep: set by the caller
                                       (cg_line_segments_count), 0 from cg_report_compute */

    /* Offending elements (only when keep_lists). */
    cg_index_list boundary_edge_list;        /* vertex pairs, in face direction */
    cg_index_list nonmanifold_edge_list;     /* vertex pairs, smaller first */
    cg_index_list orientation_conflict_list; /* vertex pairs, smaller first */
    cg_index_list nonmanifold_vertex_list;
    cg_index_list degenerate_face_list;
    cg_index_list duplicate_face_list;
    cg_index_list duplicate_vertex_list;
    cg_index_list unreferenced_vertex_list;
} cg_report;

cg_result cg_report_compute(const cg_mesh *m, const cg_report_options *opt, cg_report *r,
                            cg_error *err);
void cg_report_free(cg_report *r);
/* 1 when the mesh has any defect cg-check reports: boundary, non-manifold
 * edges or vertices, orientation conflicts, degenerate or duplicate faces,
 * unreferenced or non-finite vertices, or inside-out (closed, oriented,
 * volume < 0).
 * Duplicate vertices are not defects: they are how seams are stored. */
int cg_report_has_defects(const cg_report *r);
/* The seed's levels of topology: "point cloud" (vertices, no faces, no
 * lines), "wireframe" (no faces, line segments), "surface" (faces that are
 * not a solid), "solid" (faces: closed, manifold, oriented, not inside out).
 * In the JSON ("level") and the text report. */
const char *cg_report_level(const cg_report *r);

/* Print as JSON (schema cg.report/1) or as human-readable text.
 * source is the file name shown; lists are included when r has them. */
void cg_report_print_json(const cg_report *r, const char *source, FILE *f);
void cg_report_print_text(const cg_report *r, const char *source, int defects_only, FILE *f);
/* Print s as a JSON string literal (escaped, quoted); NULL prints null.
 * Shared by every command that writes JSON. */
void cg_json_string(FILE *f, const char *s);

#ifdef __cplusplus
}
#endif
#endif
