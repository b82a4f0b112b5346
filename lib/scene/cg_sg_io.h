/* cg_sg_io.h - scene graphs from and to glTF 2.0 (.gltf, .glb).
 *
 * READING keeps the file's nodes as they are: every node (reachable from
 * the default scene or not) in file order with its name, its matrix or
 * its translation / rotation / scale (as stored; the quaternion
 * normalised), its mesh and its children; the roots are the default
 * scene's nodes (else scene 0's; a file without scenes gets as roots the
 * nodes no node lists as a child, and, when it has no nodes either, one
 * new unnamed node per mesh, as the flattening reader places every mesh
 * once).  A glTF MESH becomes ONE cg_mesh: its triangle primitives one
 * after another, decoded by the flattening reader's own code
 * (lib/io/io_gltf.c: accessors, strips and fans, Draco, KHR_mesh_quantization,
 * every index and offset checked), materials per face by name; only the
 * meshes some node uses are decoded, scene mesh i being the i-th such
 * glTF mesh in file order.  A cycle anywhere in the node graph is
 * CG_ERR_PARSE naming the file and the node.
 *
 * WRITING keeps the nodes, in order, with their names, matrix or TRS
 * (identity parts left out), children and meshes; a mesh shared by
 * several nodes is written once.  Each mesh is one TRIANGLES primitive
 * (polygons triangulated), POSITION with min/max, unit NORMAL, TEXCOORD_0,
 * COLOR_0 as present (and not dropped by opt), uint16 or uint32 indices;
 * meshes without faces, or that no node uses, are left out (their nodes
 * keep no mesh).  The scene must pass cg_sg_check.  The buffer is the
 * GLB's BIN chunk (binary) or a base64 data: URI.
 */
#ifndef CG_SG_IO_H
#define CG_SG_IO_H

#include "cg_io.h"
#include "cg_sg.h"

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 1 when buf looks like glTF (JSON with "asset", or a GLB). */
int cg_sg_probe_gltf(const uint8_t *buf, size_t n);
/* Read glTF from memory (src names it in messages and locates external
 * buffers: a path, or "<stdin>").  out is initialised here; on error empty. */
cg_result cg_sg_read_gltf(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                             cg_sg *out, cg_error *err);
/* A scene of one node named name (may be NULL) placing m (MOVED in). */
cg_result cg_sg_from_mesh(cg_sg *out, cg_mesh *m, const char *name, cg_error *err);
/* Write s as .glb (binary) or .gltf to f. */
cg_result cg_sg_write_gltf(const cg_sg *s, FILE *f, const cg_write_options *opt, int binary, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
