/* cg_tet.h - tetrahedral meshes: the type, quality measures, the boundary.
 *
 * A cg_tetmesh is points (double x y z) and tetrahedra (four point indices
 * each), with an optional list of boundary triangles (three point indices,
 * outward) that a reader found in the file or a caller set; cg_tet_boundary
 * computes the true boundary from the tets whatever that list says.
 *
 * ORIENTATION.  A tet (a, b, c, d) is positive when
 * det(b - a, c - a, d - a) > 0: seen from d, a b c runs counter-clockwise.
 * That is the convention of VTK, Gmsh, meshio and TetGen's output.  Its
 * outward faces are
 * (a c b), (a b d), (b c d), (a d c).
 *
 * OWNERSHIP.  Every array is owned by the mesh and freed by
 * cg_tetmesh_free; a zeroed cg_tetmesh is a valid empty mesh.  No global
 * state. */
#ifndef CG_TET_H
#define CG_TET_H
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_tetmesh {
    uint32_t np;      /* point count */
    double *pos;      /* 3*np */
    uint32_t nt;      /* tet count */
    uint32_t *tets;   /* 4*nt */
    uint32_t nb;      /* boundary triangles (optional; 0 = none given) */
    uint32_t *faces;  /* 3*nb or NULL */
    uint32_t *region; /* nt region numbers (TetGen -A), or NULL; not written to files */
} cg_tetmesh;

void cg_tetmesh_init(cg_tetmesh *t);
void cg_tetmesh_free(cg_tetmesh *t);
/* Allocate np points, nt tets and nb faces (contents uninitialised); frees
 * what t held.  CG_ERR_NOMEM with a message on failure (t left empty). */
cg_result cg_tetmesh_alloc(cg_tetmesh *t, uint32_t np, uint32_t nt, uint32_t nb, cg_error *err);
/* Every index in range, every coordinate finite, no tet with a repeated
 * point.  src names the mesh in the message ("x.vtu: tet 17 has point
 * 99999 out of range (35947 points)"). */
cg_result cg_tetmesh_validate(const cg_tetmesh *t, const char *src, cg_error *err);

/* Six times the signed volume of tet i (exact sign is not promised:
 * double arithmetic on the differences). */
double cg_tet_volume6(const cg_tetmesh *t, uint32_t i);

/* Quality of a whole mesh.  Dihedral angles in degrees; the radius-edge
 * ratio is circumradius / shortest edge (sqrt(6)/4 = 0.612 for the regular
 * tet; TetGen's -q bound is on this ratio).  A tet is "zero" when
 * |volume| <= 1e-12 * (its longest edge)^3, "negative" when its volume is
 * below that; zero and negative tets are left out of the angle and ratio
 * figures (they have none), volume sums every tet. */
typedef struct cg_tet_quality {
    uint32_t points, tets, boundary_faces;
    uint32_t negative, zero;
    double volume;                      /* sum of signed volumes */
    double min_dihedral, max_dihedral;  /* degrees */
    double max_radius_edge, mean_radius_edge;
    double min_volume, max_volume;      /* of a single tet */
} cg_tet_quality;
/* boundary_faces is the count of faces used by one tet (cg_tet_boundary);
 * it is computed here too.  Needs memory for the face table. */
cg_result cg_tet_quality_compute(const cg_tetmesh *t, cg_tet_quality *q, cg_error *err);
/* JSON object (no newline) and a one-paragraph text report. */
void cg_tet_quality_print_json(const cg_tet_quality *q, FILE *f);
void cg_tet_quality_print_text(const cg_tet_quality *q, const char *name, FILE *f);

/* The faces used by exactly one tet, oriented outward (for positive tets),
 * as a triangle mesh over the points those faces use (positions rounded to
 * float; vertices numbered in order of first use).  keep (NULL = all): only
 * the tets with keep[i] != 0 count, so a subset's boundary (a crinkle clip)
 * comes out closed too.  Faces used by more than two tets make the mesh
 * non-manifold: they count as interior and *nonmanifold (may be NULL)
 * says how many there were. */
cg_result cg_tet_boundary(const cg_tetmesh *t, const uint8_t *keep, cg_mesh *out, uint32_t *nonmanifold,
                          cg_error *err);
/* The same faces as 3 point indices of t each (malloc'ed, caller frees),
 * e.g. for t->faces. */
cg_result cg_tet_boundary_faces(const cg_tetmesh *t, const uint8_t *keep, uint32_t **faces, uint32_t *nfaces,
                                uint32_t *nonmanifold, cg_error *err);

/* Clipping by the plane (n, d) = plane[0..2], plane[3]: what lies where
 * n.x > d is cut away.  keep[i] (malloc'ed, caller frees) is 1 for the tets
 * whose centroid is kept, the "crinkle clip" of ParaView: the boundary of
 * the kept tets (cg_tet_boundary with keep) shows the inner tets whole. */
cg_result cg_tet_clip_mask(const cg_tetmesh *t, const double plane[4], uint8_t **keep, uint32_t *kept, cg_error *err);
/* The same for a surface, in place: faces whose centroid is cut away are
 * dropped (vertices stay).  Returns the number dropped. */
uint32_t cg_mesh_clip_faces(cg_mesh *m, const double plane[4]);

/* Keep only the regions (t->region) that are inside surface (triangles
 * tris[3*ntris] over pos[3*nv]), by the exact winding number at the
 * centroid of one tet of each region (> 1/2: inside), then drop the points
 * no kept tet uses.  What TetGen fills but the surface does not enclose --
 * the cavity of a hollow solid -- goes.  *dropped (may be NULL) = tets
 * removed.  Without regions nothing changes. */
cg_result cg_tet_keep_inside(cg_tetmesh *t, const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                             uint32_t *dropped, cg_error *err);

/* ---- files (cg_tet_io.c) -------------------------------------------------
 * Formats: VTK XML unstructured grid (.vtu, ASCII data arrays, cell type 10;
 * boundary faces are not stored), Gmsh 4.1 ASCII (.msh: one volume entity
 * of tets (type 4), and the boundary faces as triangles (type 2) of one
 * surface entity when t->nb > 0), TetGen's .node + .ele (+ .face when
 * t->nb > 0), numbered from 0.  Every number is written with 17 digits, so
 * points round trip exactly. */
typedef enum cg_tet_format {
    CG_TETFMT_NONE = 0,
    CG_TETFMT_VTU,
    CG_TETFMT_MSH,
    CG_TETFMT_TETGEN /* .node / .ele / .face */
} cg_tet_format;

/* By the file name's extension (.vtu, .msh, .node, .ele; any case). */
cg_tet_format cg_tet_format_by_path(const char *path);
/* "vtu", "msh", "tetgen" */
const char *cg_tet_format_name(cg_tet_format f);

cg_result cg_tet_write_vtu(const cg_tetmesh *t, FILE *f, cg_error *err);
cg_result cg_tet_write_msh(const cg_tetmesh *t, FILE *f, cg_error *err);
cg_result cg_tet_write_node(const cg_tetmesh *t, FILE *f, cg_error *err);
cg_result cg_tet_write_ele(const cg_tetmesh *t, FILE *f, cg_error *err);
cg_result cg_tet_write_face(const cg_tetmesh *t, FILE *f, cg_error *err);
/* The TetGen file set of path (x.node or x.ele, or x): "x.node", "x.ele",
 * "x.face" into the three buffers of size n.  CG_ERR_INVALID when too long. */
cg_result cg_tet_tetgen_names(const char *path, char *node, char *ele, char *face, size_t n, cg_error *err);
/* Write t to path through cg_out (temporary file + rename; the TetGen set
 * is written whole or not at all: every file closed before any is
 * renamed).  fmt NONE = by the extension. */
cg_result cg_tet_write_file(const cg_tetmesh *t, const char *path, cg_tet_format fmt, cg_error *err);

/* Readers: the bytes buf[0..n) of one file; src names it in messages, which
 * carry the line ("x.msh: line 12: ...").  Every count is checked against
 * what the bytes could hold before it is used; every index against the
 * points.  On error t is left empty. */
cg_result cg_tet_read_vtu(const uint8_t *buf, size_t n, const char *src, cg_tetmesh *t, cg_error *err);
cg_result cg_tet_read_msh(const uint8_t *buf, size_t n, const char *src, cg_tetmesh *t, cg_error *err);
/* TetGen: .node and .ele, and .face when face != NULL (may be absent). */
cg_result cg_tet_read_tetgen(const uint8_t *node, size_t nn, const char *node_src, const uint8_t *ele, size_t ne,
                             const char *ele_src, const uint8_t *face, size_t nf, const char *face_src,
                             cg_tetmesh *t, cg_error *err);
/* A tet mesh file by its extension (for .node/.ele the set beside it,
 * .face when present). */
cg_result cg_tet_read_file(const char *path, cg_tetmesh *t, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
