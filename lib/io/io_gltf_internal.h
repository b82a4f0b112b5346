/* io_gltf_internal.h - the glTF reader's pieces, for the scene graph reader
 * (lib/scene/cg_scene_gltf.c).  Not public API.
 *
 * cg__gltf_open parses and validates the container, the JSON, the asset and
 * the top-level arrays (as cg_read_gltf does before it walks the scene);
 * the rest is read on demand, with the same checks as the flattening reader
 * (every index and offset range-checked, errors naming the file and the JSON
 * path).  Messages go to the cg_error given to cg__gltf_open, which must
 * outlive the handle.  src and buf must outlive it too. */
#ifndef CG_IO_GLTF_INTERNAL_H
#define CG_IO_GLTF_INTERNAL_H

#include "cg_io.h"

typedef struct cg__gltf cg__gltf;

/* One node as stored.  name: NULL or valid until close.  children: malloc'ed
 * (caller frees), each a checked node index. */
typedef struct cg__gltf_node {
    const char *name;
    int has_matrix;      /* matrix given (column-major, as glTF stores it) */
    double matrix[16];
    double t[3], r[4], s[3]; /* TRS (defaults when absent); r normalised */
    uint32_t mesh;       /* UINT32_MAX: none */
    uint32_t *children;
    uint32_t nchildren;
} cg__gltf_node;

cg_result cg__gltf_open(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt, cg__gltf **out,
                        cg_error *err);
void cg__gltf_close(cg__gltf *g);
uint32_t cg__gltf_nnodes(const cg__gltf *g);
uint32_t cg__gltf_nmeshes(const cg__gltf *g);
const char *cg__gltf_mesh_name(cg__gltf *g, uint32_t i);
int cg__gltf_has_scenes(const cg__gltf *g);
cg_result cg__gltf_get_node(cg__gltf *g, uint32_t i, cg__gltf_node *out);
/* The default scene's root nodes (else scene 0's); none when there are no
 * scenes.  *roots malloc'ed (caller frees). */
cg_result cg__gltf_roots(cg__gltf *g, uint32_t **roots, uint32_t *nroots);
/* glTF mesh mi in its own space: its triangle primitives (strips and fans
 * made triangles, Draco decoded) one after another in one cg_mesh, with the
 * flattening reader's attribute and material rules; no groups.  Points and
 * lines only: an empty mesh. */
cg_result cg__gltf_mesh(cg__gltf *g, uint32_t mi, cg_mesh *out);

#endif
