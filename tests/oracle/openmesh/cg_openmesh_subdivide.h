/* cg_openmesh_subdivide.h - OpenMesh's uniform subdividers behind a C
 * interface: the oracle for lib/surface/cg_subdiv.c and a peer for tests/bench.
 *
 * The mesh is welded by exact position (cg_weld_exact, as cg_he does) and
 * built as an OpenMesh mesh with double-precision points; faces OpenMesh
 * refuses are dropped and counted.  Loop and sqrt3 need triangles.  The
 * result has positions and faces only.  Nothing C++ crosses this header. */
#ifndef CG_OPENMESH_SUBDIVIDE_H
#define CG_OPENMESH_SUBDIVIDE_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { CG_OM_LOOP = 0, CG_OM_CATMULL_CLARK = 1, CG_OM_SQRT3 = 2 };

/* Subdivide m with OpenMesh's LoopT / CatmullClarkT / Sqrt3T.  seconds (may
 * be NULL) receives the time of the subdivide() call alone (not the mesh
 * build or conversion); rejected (may be NULL) the faces add_face refused. */
cg_result cg_openmesh_subdivide(const cg_mesh *m, int scheme, unsigned levels, cg_mesh *out,
                                double *seconds, uint32_t *rejected, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
