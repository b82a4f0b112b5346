/* cg_report.h - defect analysis on the raw indexed face set.
 *
 * No half-edge structure is needed: the report works on any soup, however
 * broken.  Topology is judged on positions welded when exactly equal
 * (cg_weld_exact), as STL needs and as users mean "is it closed?"; the
 * duplicates themselves are reported.
 *
 * Definitions (these match the corpus MANIFEST and the cg.report/1 schema):
 *  - degenerate face: a face with a repeated vertex after the weld, or zero
 *    area (|sum of fan cross products| <= 1e-12 * diag^2).  Faces with a
 *    repeated vertex take no part in edge counts, components or Euler.
 *  - edge: an unordered pair of welded vertices adjacent in some face.
 *    boundary: 1 incident face; non-manifold: more than 2.
 *  - orientation conflict: an edge with exactly 2 faces that traverse it in
 *    the same direction.
 *  - non-manifold vertex: a vertex whose incident faces form more than one
 *    fan (faces connected through manifold edges around the vertex), not
 *    counting vertices on non-manifold edges.
 *  - duplicate face: same vertex set as an earlier face (the later ones are
 *    listed).
 *  - duplicate vertex: a vertex whose position equals an earlier vertex's.
 *  - component: an edge-connected set of (non-degenerate) faces.
 *  - euler = V - E + F over referenced welded vertices, edges, faces.
 *  - genus: sum over closed components of (2 - chi_c)/2; -1 when no
 *    component is closed and manifold.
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
    uint32_t *idx;   /* n entries; for edge lists 2*n (welded vertex pairs) */
} cg_index_list;

typedef struct cg_report_options {
    int keep_lists;     /* fill the cg_index_list members (for --json) */
    double zero_area;   /* relative threshold, 0 = 1e-12 (times diag^2) */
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

    /* Offending elements (only when keep_lists). */
    cg_index_list boundary_edge_list;        /* vertex pairs */
    cg_index_list nonmanifold_edge_list;     /* vertex pairs */
    cg_index_list orientation_conflict_list; /* vertex pairs */
    cg_index_list nonmanifold_vertex_list;
    cg_index_list degenerate_face_list;
    cg_index_list duplicate_face_list;
    cg_index_list duplicate_vertex_list;
    cg_index_list unreferenced_vertex_list;
} cg_report;

cg_result cg_report_compute(const cg_mesh *m, const cg_report_options *opt, cg_report *r,
                            cg_error *err);
void cg_report_free(cg_report *r);
/* 1 when the mesh has any defect cg-check reports. */
int cg_report_has_defects(const cg_report *r);

/* Print as JSON (schema cg.report/1) or as human-readable text.
 * source is the file name shown; lists are included when r has them. */
void cg_report_print_json(const cg_report *r, const char *source, FILE *f);
void cg_report_print_text(const cg_report *r, const char *source, int defects_only, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
