/* cg_mesh.h - the indexed face set every cg operation reads and writes.
 *
 * A cg_mesh is a structure of arrays (the seed's "indexed face set"): geometry
 * (positions and per-vertex attributes) is kept apart from topology (the
 * corner array of vertex indices per face).
 *
 * ATTRIBUTE SEAMS.  cg stores attributes per vertex only.  Where one point of
 * the surface carries two uvs or two normals (a uv island border, a hard
 * edge), the mesh holds two vertices with bit-identical positions and
 * different attributes: "split vertices".  Topology is always judged on
 * positions welded when exactly equal (cg_weld_exact), so a seam is not a
 * crack; operations that change connectivity work on the welded classes and
 * keep the split vertices apart.  This is what GPUs and glTF want and what
 * meshoptimizer does; it keeps every array flat and every index one number.
 *
 * FACES.  corners[] holds the vertex indices of all faces, one after another.
 * When every face is a triangle, offsets is NULL and face f is corners[3f..3f+2].
 * Otherwise offsets has nf+1 entries and face f is corners[offsets[f] ..
 * offsets[f+1]-1].  Use cg_mesh_face() to get a face without caring which.
 *
 * OWNERSHIP.  Every array is owned by the mesh and freed by cg_mesh_free().
 * A zeroed cg_mesh is a valid empty mesh.
 */
#ifndef CG_MESH_H
#define CG_MESH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CG_VERSION "0.1.0"

/* One result code for every fallible call; details go to a cg_error. */
typedef enum cg_result {
    CG_OK = 0,
    CG_ERR_NOMEM,       /* allocation failed */
    CG_ERR_IO,          /* could not open, read or write */
    CG_ERR_PARSE,       /* input is malformed */
    CG_ERR_INVALID,     /* argument or mesh violates a precondition */
    CG_ERR_UNSUPPORTED, /* format or feature not available */
    CG_ERR_TOPOLOGY     /* mesh is not a manifold where one is needed */
} cg_result;

/* Error detail.  Callers own it (stack is fine); no global state. */
typedef struct cg_error {
    cg_result code;
    char msg[512];
} cg_error;

/* Record an error (printf-style) and return code.  A NULL err is allowed. */
cg_result cg_error_set(cg_error *err, cg_result code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
const char *cg_result_name(cg_result r);

typedef struct cg_mesh {
    uint32_t nv;       /* vertex count */
    float *pos;        /* 3*nv, x y z */
    float *nrm;        /* 3*nv or NULL */
    float *uv;         /* 2*nv or NULL */
    float *col;        /* 4*nv RGBA in [0,1] or NULL (uint8 colours map exactly: c/255) */

    uint32_t nf;       /* face count */
    uint32_t ncorners; /* length of corners */
    uint32_t *corners; /* vertex indices, faces back to back */
    uint32_t *offsets; /* nf+1 face starts, or NULL when every face is a triangle */

    /* Optional per-face labels: OBJ g/o -> group, usemtl -> material.
     * Each is an index into the matching name table, or NULL when absent. */
    uint32_t *group;
    uint32_t *material;
    char **group_names;
    uint32_t ngroup_names;
    char **material_names;
    uint32_t nmaterial_names;
    char *mtllib;      /* OBJ material library reference, or NULL */
} cg_mesh;

void cg_mesh_init(cg_mesh *m);
void cg_mesh_free(cg_mesh *m);
/* Move src into dst (dst freed first); src becomes empty. */
void cg_mesh_move(cg_mesh *dst, cg_mesh *src);
/* Deep copy. */
cg_result cg_mesh_copy(cg_mesh *dst, const cg_mesh *src, cg_error *err);

/* Allocate arrays for nv vertices (positions always; attributes as flagged)
 * and nf faces with ncorners corners (offsets only when ncorners != 3*nf or
 * when force_offsets).  Contents are uninitialised.  Frees what m held. */
enum { CG_ATTR_NORMAL = 1, CG_ATTR_UV = 2, CG_ATTR_COLOR = 4 };
cg_result cg_mesh_alloc(cg_mesh *m, uint32_t nv, unsigned attrs, uint32_t nf,
                        uint32_t ncorners, int force_offsets, cg_error *err);

static inline uint32_t cg_mesh_face_size(const cg_mesh *m, uint32_t f) {
    return m->offsets ? m->offsets[f + 1] - m->offsets[f] : 3u;
}
static inline const uint32_t *cg_mesh_face(const cg_mesh *m, uint32_t f) {
    return m->corners + (m->offsets ? m->offsets[f] : 3u * f);
}
int cg_mesh_is_triangles(const cg_mesh *m);
/* Every face as triangles, by the one polygon triangulation of
 * cg_triangulate.h (triangles copied, polygons ear-clipped), into a new
 * array of 3*ntris vertex indices; face_of (may be NULL) receives each
 * triangle's source face.  Faces with fewer than 3 corners give none.
 * Caller frees both. */
cg_result cg_mesh_triangle_list(const cg_mesh *m, uint32_t **tris, uint32_t **face_of, uint32_t *ntris,
                                cg_error *err);
/* The parts one after another in out (freed first): vertices and faces
 * in order, part i's vertex v becoming v + the vertices before it.  An
 * attribute (normals, uvs, colours) is kept only when every part has it;
 * *dropped (may be NULL) gets the CG_ATTR_* flags some part had and some
 * lacked.  Groups: a part's own, else labels[i] (labels may be NULL: then
 * groups only when some part has them, "" for the others); materials
 * merged by name, "default" for parts without.  Polygons stay polygons. */
cg_result cg_mesh_concat(cg_mesh *out, const cg_mesh *const *parts, uint32_t nparts, const char *const *labels,
                         unsigned *dropped, cg_error *err);
/* Drop offsets if every face is a triangle (keeps the representation canonical). */
void cg_mesh_compact_offsets(cg_mesh *m);

/* Check internal consistency: index ranges, offsets monotone, counts.
 * Readers call it before returning; operations may call it in debug builds. */
cg_result cg_mesh_validate(const cg_mesh *m, cg_error *err);

/* Append name to a name table, returning its index (or UINT32_MAX on OOM).
 * Returns the existing index when the name is already there. */
uint32_t cg_names_intern(char ***names, uint32_t *n, const char *name, size_t len);

/* Weld vertices whose positions are bit-for-bit equal (with -0 == +0).
 * remap[v] receives the smallest vertex index with the same position, so
 * remap[remap[v]] == remap[v].  Returns the number of distinct positions.
 * O(n) expected, hashing. */
uint32_t cg_weld_exact(const float *pos, uint32_t nv, uint32_t *remap);
/* ids[i] = class of record i of n records of w 32-bit words (records equal
 * bit for bit share a class), classes numbered in order of first
 * appearance.  Returns the class count, or UINT32_MAX when out of memory. */
uint32_t cg_dedupe_records(const uint32_t *rec, uint32_t n, unsigned w, uint32_t *ids);

/* A deep copy of src without the attributes in drop (CG_ATTR_* flags), with
 * the vertices that only those attributes had split joined again: vertices
 * whose positions and remaining attributes are all bit-identical become one
 * (a uv seam without uvs is no seam).  Vertices that were already whole
 * duplicates of each other (every attribute equal) stay apart, the k-th copy
 * joining the k-th copies of its split siblings, and vertices no face uses
 * stay alone: so only seams are closed, never cracks or defects.  Vertex
 * order is kept (each joined vertex takes the place of its first member);
 * faces, groups and materials are copied.  dst may not be src.  Dropping
 * attributes src does not have is a plain copy. */
cg_result cg_mesh_drop_attributes(cg_mesh *dst, const cg_mesh *src, unsigned drop, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
