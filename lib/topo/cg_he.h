/* cg_he.h - half-edge connectivity over a cg_mesh, in flat arrays.
 *
 * LAYOUT (OpenMesh's, in plain C).  Edges are explicit and own two
 * half-edges: edge e is half-edges 2e and 2e+1, so twin(h) = h ^ 1 and no
 * twin array is stored.  Boundaries are explicit too: every half-edge has
 * a twin, and a half-edge with face CG_HE_NONE is a boundary half-edge.
 * Boundary half-edges are linked by next/prev into loops that run around
 * the holes (opposite to the faces' winding), so walking a hole is walking
 * next.  Arrays per half-edge: next, prev, to (the TARGET vertex; origin(h)
 * = to[h ^ 1]), face, corner.  Per vertex: out, one outgoing half-edge,
 * which is a boundary half-edge whenever the vertex is on a boundary
 * (CG_HE_NONE for an isolated vertex).  Per face: fhe, the half-edge that
 * leaves the face's first corner, so walking next from fhe[f] visits the
 * corners in the mesh's order.
 *
 * VERTICES.  Topology uses positions welded when exactly equal
 * (cg_weld_exact).  he vertex ids 0 .. nv_welded-1 are the welded classes of
 * ALL mesh vertices, numbered in the order of each class' smallest mesh
 * vertex index (unreferenced classes become isolated he vertices).  Ids from
 * nv_welded up are copies made when splitting non-manifold vertices.
 * vertex_origin[v] is a mesh vertex with v's position (the class' smallest
 * index), to copy positions/attributes from; vmap[mv] is the he vertex
 * (before splitting) of mesh vertex mv.  Attributes survive through the
 * corners: corner[h] is the mesh corner (index into m->corners) at the
 * ORIGIN of the face half-edge h (CG_HE_NONE on boundary half-edges), so the
 * split seam vertex of a face corner is m->corners[he->corner[h]].
 *
 * FACES.  Faces with a repeated vertex after the weld (or fewer than 3
 * corners) are skipped and reported; he faces are the remaining mesh faces
 * in order, face_origin[f] giving the mesh face index.
 *
 * NON-MANIFOLD INPUT.  Every build analyses the whole mesh and, given an
 * issues struct, lists what it found.  Without split_nonmanifold a mesh with
 * any non-manifold edge, orientation conflict or non-manifold vertex fails
 * with CG_ERR_TOPOLOGY naming the first one.  With it the build cuts the mesh
 * until it is a manifold: on an edge with more than two faces, half-edges
 * are paired greedily in face order, each with the first later unpaired
 * half-edge running the other way, and every half-edge left over gets its
 * own boundary edge copy; the two half-edges of an orientation conflict
 * become two boundary edges; then a vertex whose faces form k > 1 fans
 * becomes k vertices (the first fan keeps the id, the others get new ids
 * appended, with vertex_origin pointing back).
 *
 * EDITS.  The arrays are plain malloc'ed blocks sized to the counts; later
 * topological edits (flip, split, collapse with the link condition) can grow
 * them and mark deleted elements with CG_HE_NONE in fhe/out.
 */
#ifndef CG_HE_H
#define CG_HE_H

#include "cg_mesh.h"
#include "cg_report.h" /* cg_index_list */

#ifdef __cplusplus
extern "C" {
#endif

#define CG_HE_NONE UINT32_MAX

typedef struct cg_he {
    uint32_t nh;        /* half-edges = 2 * ne */
    uint32_t ne;        /* edges */
    uint32_t nv;        /* vertices (welded classes + split copies) */
    uint32_t nf;        /* faces */
    uint32_t nv_welded; /* ids below this are welded classes, above are copies */

    uint32_t *next;     /* nh */
    uint32_t *prev;     /* nh */
    uint32_t *to;       /* nh: target vertex */
    uint32_t *face;     /* nh: face, CG_HE_NONE on boundary half-edges */
    uint32_t *corner;   /* nh: mesh corner at the origin, CG_HE_NONE on boundary */

    uint32_t *out;           /* nv: outgoing half-edge (boundary one on a boundary) */
    uint32_t *vertex_origin; /* nv: a mesh vertex with this position */

    uint32_t *fhe;           /* nf: half-edge leaving the face's first corner */
    uint32_t *face_origin;   /* nf: mesh face index */

    uint32_t mesh_nv, mesh_nf, mesh_ncorners; /* sizes of the mesh built from */
    uint32_t *vmap;          /* mesh_nv: he vertex (before splitting) of each mesh vertex */
} cg_he;

typedef struct cg_he_options {
    int split_nonmanifold; /* cut non-manifold edges and vertices instead of failing */
} cg_he_options;

/* What a build found.  Vertex ids in the lists are representative mesh
 * vertex ids (the smallest mesh index of the welded class, i.e. the
 * cg_weld_exact remap value, as cg_report uses); edges are (lo, hi) pairs. */
typedef struct cg_he_issues {
    cg_index_list nonmanifold_edges;     /* edges with more than 2 faces */
    cg_index_list orientation_conflicts; /* 2 faces traversing the edge the same way */
    cg_index_list nonmanifold_vertices;  /* faces form > 1 fan, through edges with <= 2
                                            faces; vertices on non-manifold edges are
                                            not listed (as cg_report) */
    cg_index_list degenerate_faces;      /* mesh faces skipped: repeated vertex / < 3 corners */
    uint32_t split_vertices;             /* vertex copies a split makes (or would make) */
    uint32_t split_edges;                /* edge copies a split makes (or would make) */
} cg_he_issues;

/* Build he from m.  opt and issues may be NULL.  he is overwritten (any
 * previous content freed); on failure it is left empty.  A zeroed cg_he is
 * a valid empty structure.  *issues is overwritten, not freed (call
 * cg_he_issues_free between builds); it is filled on success and on
 * CG_ERR_TOPOLOGY alike.  O(corners) expected time and memory: welding is
 * hashed, edges are bucketed by vertex (counting sort). */
cg_result cg_he_build(cg_he *he, const cg_mesh *m, const cg_he_options *opt, cg_he_issues *issues,
                      cg_error *err);
void cg_he_free(cg_he *he);
void cg_he_issues_free(cg_he_issues *issues);

/* Write the faces back as a mesh.  src must be the mesh he was built from:
 * the output has src's vertices and attributes (seams intact) plus, after a
 * vertex split, one copy of each mesh vertex per extra he vertex using it;
 * faces are he's faces with src's corners, groups and materials.  For a
 * manifold mesh without degenerate faces this reproduces src's faces. */
cg_result cg_he_to_mesh(const cg_he *he, const cg_mesh *src, cg_mesh *out, cg_error *err);

/* Navigation. */
static inline uint32_t cg_he_twin(uint32_t h) { return h ^ 1u; }
static inline uint32_t cg_he_edge(uint32_t h) { return h >> 1; }
static inline uint32_t cg_he_next(const cg_he *he, uint32_t h) { return he->next[h]; }
static inline uint32_t cg_he_prev(const cg_he *he, uint32_t h) { return he->prev[h]; }
static inline uint32_t cg_he_target(const cg_he *he, uint32_t h) { return he->to[h]; }
static inline uint32_t cg_he_origin(const cg_he *he, uint32_t h) { return he->to[h ^ 1u]; }
static inline uint32_t cg_he_face(const cg_he *he, uint32_t h) { return he->face[h]; }
static inline int cg_he_is_boundary(const cg_he *he, uint32_t h) { return he->face[h] == CG_HE_NONE; }
static inline int cg_he_edge_is_boundary(const cg_he *he, uint32_t e) {
    return he->face[2 * e] == CG_HE_NONE || he->face[2 * e + 1] == CG_HE_NONE;
}
static inline int cg_he_vertex_is_isolated(const cg_he *he, uint32_t v) { return he->out[v] == CG_HE_NONE; }
static inline int cg_he_vertex_is_boundary(const cg_he *he, uint32_t v) {
    return he->out[v] != CG_HE_NONE && he->face[he->out[v]] == CG_HE_NONE;
}
/* Outgoing half-edges around origin(h), clockwise (next(twin(h))) and
 * counter-clockwise (twin(prev(h))) for counter-clockwise faces.  Starting
 * at out[v] and rotating clockwise visits the boundary half-edge first:
 *     uint32_t h = he->out[v];
 *     if (h != CG_HE_NONE) do { ...; h = cg_he_rotate_cw(he, h); } while (h != he->out[v]);
 */
static inline uint32_t cg_he_rotate_cw(const cg_he *he, uint32_t h) { return he->next[h ^ 1u]; }
static inline uint32_t cg_he_rotate_ccw(const cg_he *he, uint32_t h) { return he->prev[h] ^ 1u; }

/* Iterate outgoing half-edges of v: pass CG_HE_NONE first, then the previous
 * result; returns CG_HE_NONE when done. */
uint32_t cg_he_vertex_next_outgoing(const cg_he *he, uint32_t v, uint32_t h);

uint32_t cg_he_vertex_valence(const cg_he *he, uint32_t v);
uint32_t cg_he_face_valence(const cg_he *he, uint32_t f);
uint32_t cg_he_boundary_loops(const cg_he *he);
uint32_t cg_he_boundary_edges(const cg_he *he);
/* V - E + F over non-isolated vertices. */
int64_t cg_he_euler(const cg_he *he);
/* Check every invariant (twins, next/prev inverse, loops, faces, fans);
 * CG_ERR_INVALID with the first violation.  O(nh). */
cg_result cg_he_check(const cg_he *he, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
