/* cg_openmesh_decimate.h - OpenMesh's Decimater with the quadric module,
 * behind a C interface: the peer cg_simplify is benchmarked against.
 * Nothing C++ crosses this header; failures come back as cg_result. */
#ifndef CG_OPENMESH_DECIMATE_H
#define CG_OPENMESH_DECIMATE_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decimate the triangles of m (welded by exact position first, faces with a
 * repeated welded vertex or that OpenMesh refuses skipped) down to
 * target_faces with OpenMesh::Decimater::DecimaterT + ModQuadricT
 * (Garland-Heckbert, collapse onto an endpoint).  out gets positions and
 * triangles only. */
cg_result cg_openmesh_decimate(const cg_mesh *m, uint32_t target_faces, cg_mesh *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
