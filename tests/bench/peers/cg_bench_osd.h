/* cg_bench_osd.h - OpenSubdiv (libosd-dev) uniform refinement behind a C
 * interface, as a speed peer for tests/bench/bench_subdiv.c.
 *
 * Built into cg_bridge only when CG_BENCH is ON and OpenSubdiv is found
 * (CG_HAVE_OSD is then defined for users of cg_bridge).  Nothing C++
 * crosses: exceptions become cg_result + cg_error. */
#ifndef CG_BENCH_OSD_H
#define CG_BENCH_OSD_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { CG_OSD_LOOP = 0, CG_OSD_CATMULL_CLARK = 1 };

typedef struct cg_osd_stats {
    double wall;      /* seconds: Far::TopologyRefinerFactory::Create + RefineUniform + PrimvarRefiner */
    double cpu;       /* the same span in process CPU seconds */
    double wall_topo; /* of which Create + RefineUniform */
    uint64_t nv, nf;  /* vertices and faces of the last level */
} cg_osd_stats;

/* Refine m uniformly levels times with OpenSubdiv's Far API and interpolate
 * the positions (float xyz) level by level with Far::PrimvarRefiner.
 * Positions are welded by exact equality (cg_weld_exact) and unreferenced
 * vertices dropped before timing, as cg_subdivide does; boundaries use
 * VTX_BOUNDARY_EDGE_ONLY (B-spline boundary curves, as cg).  Loop needs
 * triangles.  Only statistics come back, not the mesh. */
cg_result cg_osd_refine(const cg_mesh *m, int scheme, unsigned levels, cg_osd_stats *st, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
