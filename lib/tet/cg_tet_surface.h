/* cg_tet_surface.h - what a surface must be before it is filled with tets,
 * and the way to get it there.
 *
 * A tetrahedral mesh of a surface's inside exists only when the surface is
 * a solid's boundary: closed, manifold, consistently oriented outward, no
 * zero-area face and no self-intersection: cg_verdict.h's rules, so
 * "ok" means what it means for cg-repair.  TetGen is not safe on anything
 * else (it asserts, loops or crashes on some broken input), so cg-tetra
 * judges first and refuses, or repairs.
 *
 * Repair: cg_repair (weld, clean, split, orient, fill holes, remove small
 * parts, self-intersections through the hooks), judged again; when that is
 * still not a solid, the mesh's signed distance field by winding numbers
 * (cg_sdf_from_mesh, so holes keep their inside) contoured by marching
 * cubes (cg_volume_contour: closed and manifold by construction) at
 * sdf_resolution voxels along the longest side, judged once more. */
#ifndef CG_TET_SURFACE_H
#define CG_TET_SURFACE_H
#include "cg_mesh.h"
#include "cg_repair.h"
#include "cg_report.h"
#include "cg_verdict.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Points (welded by exact position, unreferenced ones dropped) and
 * triangles (polygons by cg_triangulate) of a mesh, in double, as TetGen
 * takes them. */
typedef struct cg_tet_input {
    double *pts;
    uint32_t np;
    uint32_t *tris;
    uint32_t ntri;
} cg_tet_input;
cg_result cg_tet_input_from_mesh(const cg_mesh *m, cg_tet_input *in, cg_error *err);
void cg_tet_input_free(cg_tet_input *in);

/* The verdict of m as a solid's boundary (shape not judged).  count: an
 * exact self-intersection count (the CGAL bridge's), NULL = not checked,
 * then the verdict of a mesh that passes every other rule is UNCHECKED.
 * rep (may be NULL) receives the report (release with cg_report_free);
 * *pairs (may be NULL) the self-intersecting pairs counted.  why gets one
 * line saying what is wrong ("223 boundary edges in 5 loops"). */
typedef cg_result (*cg_selfint_count_fn)(const cg_mesh *m, uint64_t *pairs, cg_error *err);
cg_result cg_tet_check_surface(const cg_mesh *m, cg_selfint_count_fn count, cg_verdict *v, cg_report *rep,
                               uint64_t *pairs, char *why, size_t why_n, cg_error *err);

typedef struct cg_tet_repair_info {
    cg_verdict after_repair;   /* the verdict after cg_repair */
    int sdf_used;              /* the distance-field round trip ran */
    cg_verdict after_sdf;      /* and its verdict */
    double seconds;
} cg_tet_repair_info;
/* Repair m in place as described above.  hooks: cg_repair's
 * self-intersection hooks (may be NULL); count as for the check;
 * sdf_resolution 0 = 256.  The result's verdict is in info (OK or not:
 * the caller decides). */
cg_result cg_tet_repair_surface(cg_mesh *m, const cg_selfint_hooks *hooks, cg_selfint_count_fn count,
                                uint32_t sdf_resolution, cg_tet_repair_info *info, cg_error *err);

/* m replaced by the marching-cubes surface of its winding-number distance
 * field at resolution sdf_resolution (0 = 256) along its longest side:
 * closed, manifold, without self-intersections, details below a voxel
 * lost.  The last resort of a repair. */
cg_result cg_tet_remesh_surface(cg_mesh *m, uint32_t sdf_resolution, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
