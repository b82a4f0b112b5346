/* cg_cgal_repair_pipeline.h - the reference repair pipeline, written with
 * CGAL: test-only (tests/oracle, target cg_oracle_cgal), linked by
 * tests/bridge/test_cgal.c and tests/bench's cgal_repair, never by a
 * command.  Same conventions as bridge/cgal/cg_cgal.h. */
#ifndef CG_CGAL_REPAIR_PIPELINE_H
#define CG_CGAL_REPAIR_PIPELINE_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The "CGAL repair pipeline" a competent CGAL 5.5 user would write, for the
 * repair benchmark: polygon soup repair (merge duplicate points, remove
 * degenerate/duplicate polygons), orient_polygon_soup (which duplicates
 * non-manifold vertices), polygon_soup_to_polygon_mesh, stitch_borders,
 * remove_degenerate faces, duplicate_non_manifold_vertices,
 * triangulate_refine_and_fair_hole on every hole, orient_to_bound_a_volume
 * when closed, experimental::remove_self_intersections.  Positions only. */
cg_result cg_cgal_repair_pipeline(cg_mesh *m, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
