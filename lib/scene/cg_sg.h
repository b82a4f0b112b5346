/* cg_sg.h - the scene graph: nodes with local transforms in a DAG, meshes
 * shared between nodes (instancing), world transforms in double.  (The
 * prefix is cg_sg: cg_raster.h's cg_scene is the renderer's draw list.)
 *
 * MODEL (glTF's, which cg reads and writes: cg_sg_io.h):
 *  - a node has an optional name, a local transform (a 4x4 matrix, or
 *    T * R * S: translation, unit quaternion (x, y, z, w), scale, applied
 *    scale first), an optional mesh (an index into the scene's meshes)
 *    and children (indices into its nodes);
 *  - the roots are the nodes the scene starts from;
 *  - a mesh used by several nodes is stored once: every node that refers
 *    to it is an INSTANCE of it, placed by that node's world transform;
 *  - the graph is a DAG, not only a forest: a node listed under two
 *    parents (exporters instance subtrees that way, although glTF asks
 *    for disjoint trees) is visited once per path from a root, each visit
 *    an instance.  A cycle is refused (cg_sg_check, cg_sg_walk);
 *    so is a path deeper than CG_SG_MAX_DEPTH and a walk of more than
 *    CG_SG_MAX_VISITS visits (an exponential DAG).
 *
 * TRANSFORMS follow cg_mat4 (column vectors, p' = M p, column-major): a
 * node's world transform is parent_world * local, composed in double and
 * never rounded to float; vertices are rounded once, when a mesh is
 * mapped (cg_sg_flatten, through cg_xform_apply: normals by the inverse
 * transpose, windings reversed under a negative determinant).
 *
 * MEMORY: the scene owns its nodes, names and meshes; the caller owns the
 * scene (cg_sg_init / cg_sg_free) and every array a function here
 * returns (free()).  No global state; errors are a cg_result plus a
 * message in cg_error naming the node ("nodes[3] 'wheel': ...").
 */
#ifndef CG_SG_H
#define CG_SG_H

#include "cg_mat4.h"
#include "cg_mesh.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CG_SG_NONE UINT32_MAX
#define CG_SG_MAX_DEPTH 1024
#define CG_SG_MAX_VISITS 4000000u

typedef struct cg_sg_node {
    char *name;              /* owned; NULL: unnamed */
    int has_matrix;          /* 1: matrix is the local transform; 0: T * R * S */
    cg_mat4 matrix;
    double t[3], r[4], s[3]; /* translation, unit quaternion (x, y, z, w), scale */
    uint32_t mesh;           /* index into meshes, or CG_SG_NONE */
    uint32_t *children;      /* owned */
    uint32_t nchildren, cchildren;
} cg_sg_node;

typedef struct cg_sg {
    cg_sg_node *nodes;
    uint32_t nnodes, cnodes;
    cg_mesh *meshes;         /* each in its own (model) space */
    char **mesh_names;       /* owned; entries may be NULL */
    uint32_t nmeshes, cmeshes;
    uint32_t *roots;
    uint32_t nroots, croots;
} cg_sg;

/* One visit of a node by cg_sg_walk: the node on one path from a root. */
typedef struct cg_sg_instance {
    cg_mat4 world;           /* the path's product of local transforms */
    uint32_t node;
    uint32_t mesh;           /* the node's mesh or CG_SG_NONE */
    uint32_t parent;         /* the parent's visit (an index into the walk), CG_SG_NONE for a root */
    uint32_t depth;          /* 0 for a root */
} cg_sg_instance;

void cg_sg_init(cg_sg *s);   /* an empty scene (a zeroed cg_sg is one too) */
void cg_sg_free(cg_sg *s);

/* Append mesh m, MOVED into the scene (m is left empty), named name (may be
 * NULL); *id = its index. */
cg_result cg_sg_add_mesh(cg_sg *s, cg_mesh *m, const char *name, uint32_t *id, cg_error *err);
/* Append a node with the identity transform (T = 0, R = (0,0,0,1), S = 1),
 * mesh (CG_SG_NONE or an index < nmeshes) and no children. */
cg_result cg_sg_add_node(cg_sg *s, const char *name, uint32_t mesh, uint32_t *id, cg_error *err);
/* child under parent (both < nnodes; cycles are found by cg_sg_check). */
cg_result cg_sg_add_child(cg_sg *s, uint32_t parent, uint32_t child, cg_error *err);
cg_result cg_sg_add_root(cg_sg *s, uint32_t node, cg_error *err);
/* Set node's local transform (t, r, sc may each be NULL: unchanged; r is
 * normalised, a zero quaternion is CG_ERR_INVALID), or its matrix. */
cg_result cg_sg_set_trs(cg_sg *s, uint32_t node, const double t[3], const double r[4], const double sc[3],
                           cg_error *err);
void cg_sg_set_matrix(cg_sg *s, uint32_t node, const cg_mat4 *m);

/* The local transform of n: its matrix, or T * R * S (cg_mat4_trs). */
cg_mat4 cg_sg_local(const cg_sg_node *n);
/* "nodes[3] 'wheel'" or "nodes[3]" into buf (for messages). */
const char *cg_sg_node_label(const cg_sg *s, uint32_t node, char *buf, size_t size);
/* The first node named name, else, for "#N", node N; CG_SG_NONE if none. */
uint32_t cg_sg_find(const cg_sg *s, const char *name);

/* Every index in range (mesh, children, roots) and no cycle among ALL nodes
 * (reachable from a root or not): CG_ERR_INVALID naming the node, "nodes[4]
 * 'b': cycle: it is its own descendant (through nodes[2] 'a')". */
cg_result cg_sg_check(const cg_sg *s, cg_error *err);

/* Walk the DAG from the roots (from node `from` alone, placed by *base,
 * when from != CG_SG_NONE; base NULL = identity), depth first, children
 * in order: one cg_sg_instance per visit into *out (malloc'ed), *n of
 * them.  Precondition: none (the walk checks indices and cycles itself). */
cg_result cg_sg_walk(const cg_sg *s, uint32_t from, const cg_mat4 *base, cg_sg_instance **out, uint32_t *n,
                        cg_error *err);

/* Number of visits that place a mesh with faces (the instances). */
uint32_t cg_sg_count_instances(const cg_sg *s, const cg_sg_instance *w, uint32_t n);

/* Box of mesh's vertices mapped by world: exact (every vertex mapped, in
 * double) or, with exact = 0, the mapped corners of the mesh's own box (a
 * conservative box, O(1) per instance).  Returns 0 (min/max untouched)
 * when the mesh has no finite vertex. */
int cg_sg_mesh_box(const cg_mesh *m, const cg_mat4 *world, int exact, double min[3], double max[3]);

/* Per visit of walk w[0..n): the world box of the visit's mesh (box) and of
 * everything under the visit, itself included (subtree); lo > hi (+inf,
 * -inf) when empty.  Each array 6 doubles per visit (min xyz, max xyz); either
 * may be NULL. */
void cg_sg_boxes(const cg_sg *s, const cg_sg_instance *w, uint32_t n, int exact, double *box,
                    double *subtree);

/* One mesh of the instances in w[0..n) (mesh != NONE): each mesh copied,
 * mapped by its world transform (cg_xform_apply: one rounding, normals by
 * the inverse transpose, windings reversed for a negative determinant),
 * then concatenated (cg_mesh_concat: a group per instance named after its
 * node, else "node<i>", unless the mesh has groups of its own; materials
 * merged by name; an attribute kept when every instance's mesh has it).
 * nthreads as cg_xform_apply.  out is initialised here. */
cg_result cg_sg_flatten(const cg_sg *s, const cg_sg_instance *w, uint32_t n, unsigned nthreads,
                           cg_mesh *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
