/* cg_draco.h - the Draco decoder and encoder (libdraco) behind a plain C API.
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
 *
 * cg_draco_encode has the signature of cg_write_options.draco_encode: the
 * .drc writer and the glTF writer's KHR_draco_mesh_compression primitives
 * (commands set it in cli_write()).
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

/* Encode in (triangles and attributes as plain arrays) with settings s
 * (NULL = the defaults, zeroed cg_draco_settings) into out->data (malloc'ed:
 * the caller frees it), the signature of cg_write_options.draco_encode.
 * Vertices become Draco points, deduplicated as draco_encoder deduplicates
 * what it reads (equal attribute values shared, so a seam's positions are
 * one value and the connectivity stays whole; points equal in every
 * attribute merged); normals are quantised octahedrally, positions, uvs
 * and float colours on a grid over their bounding box; 8-bit colours are
 * stored exactly.  The bitstream is decoded once before it is returned:
 * out->npoints, nfaces, lo and hi are what a decoder gets.  Errors read
 * "Draco encoder: what"; no C++ exception crosses the boundary. */
cg_result cg_draco_encode(const cg_draco_input *in, const cg_draco_settings *s, cg_draco_output *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
