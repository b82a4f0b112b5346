/* cg_draco.h - the Draco decoder (libdraco) behind a plain C API.
 *
 * cg_draco_decode has the signature of cg_read_options.draco_decode, so
 * a reader gets .drc files and glTF KHR_draco_mesh_compression primitives
 * by setting that hook (commands do it in cli_read_options()).
 *
 * The decoded mesh has one vertex per Draco point (Draco already splits
 * points at attribute seams), triangles as Draco stores them, positions
 * and, when present, normals, uvs (the first two components of the
 * texture coordinate) and colours (RGBA in [0,1]: integer colours are
 * divided by their type's maximum, RGB gets alpha 1).  Other attributes
 * (generic, ids, weights) are ignored.  A point cloud, or a mesh whose
 * POSITION is not 3 components, is an error; so is a face index or
 * attribute value Draco cannot give.  No C++ exception crosses the
 * boundary.  Available when the build defines CG_HAVE_DRACO.
 */
#ifndef CG_DRACO_H
#define CG_DRACO_H

#include "cg_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decode buf[0..n) into out.  ids: CG_DRACO_NSEM unique attribute ids
 * (-1 = absent) for a glTF primitive, or NULL to take the first attribute
 * of each type (a .drc file).  Errors read "src: Draco: what". */
cg_result cg_draco_decode(const uint8_t *buf, size_t n, const char *src, const int32_t *ids, cg_mesh *out,
                          cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
