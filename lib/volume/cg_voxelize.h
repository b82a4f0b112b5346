/* cg_voxelize.h - a mesh's voxels: solid (voxel centres inside, by winding
 * numbers) and conservative surface (every voxel the triangles touch).
 *
 * TRANSFORM.  As cg_sdf_mesh.h: voxel (i, j, k) is the cube of edge voxel
 * centred at world origin + (i, j, k) * voxel.
 *
 * RESULT.  A CG_VOL_FOG volume, background 0: an occupied voxel has value 1
 * and is active; an empty one is 0 and inactive.  Solid voxelization keeps
 * uniform interiors as tiles: an (inactive) tile of value 1 means the whole
 * 8^3 block is occupied, so the occupied count is the active voxels plus
 * 512 per tile of 1 (cg_voxel_count).  Tiles are what makes a solid at
 * resolution 1024 cost its surface, not its volume.
 *
 * SOLID.  A voxel is inside when its centre's winding number is > 1/2;
 * a centre on the surface counts as outside.  Two routes, one answer:
 *   SCANLINE  for a closed chain (positions welded exactly, every edge
 *             used as often a->b as b->a: closed meshes, also with
 *             overlapping shells, self-intersections and non-manifold
 *             edges), where the winding number is an integer: z-rays
 *             through the voxel centres, exact crossing tests with
 *             symbolic perturbation (voxelize_scan.c).  Costs the rays
 *             and crossings, not the volume.
 *   WINDING   for anything else: the sign of cg_sdf_from_mesh (the
 *             generalized winding number, Barill et al. 2018), so open
 *             scans, soups and broken meshes fill as their winding numbers
 *             say, where a flood fill or a ray parity leaks through the
 *             first hole.
 * CG_VOXELIZE_AUTO takes the scanline when the mesh is a closed chain.
 *
 * SURFACE.  Conservative: every voxel whose closed cube meets a triangle,
 * by the separating axis test of Akenine-Moller ("Fast 3D triangle-box
 * overlap testing", Journal of Graphics Tools 6(1), 2001): 3 box normals,
 * the triangle normal, 9 edge cross products.  Each triangle is tested
 * against the voxels of its bounding box; the triangles are split between
 * threads, each into a volume of its own, merged by OR. */
#ifndef CG_VOXELIZE_H
#define CG_VOXELIZE_H

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_voxelize_method {
    CG_VOXELIZE_AUTO = 0,
    CG_VOXELIZE_SCANLINE, /* CG_ERR_INVALID when the mesh is not a closed chain */
    CG_VOXELIZE_WINDING
} cg_voxelize_method;

typedef struct cg_voxelize_options {
    double voxel;        /* world voxel size, > 0 (required) */
    double origin[3];    /* world centre of voxel (0,0,0); zero = the world origin */
    unsigned threads;    /* 0 = 2 */
    uint64_t max_memory; /* bytes; 0 = 4 GiB, checked before the big allocations */
    cg_voxelize_method method;  /* solid only */
    cg_voxelize_method *used;   /* optional out (solid): the route taken */
} cg_voxelize_options;

/* out is initialised here (pass a zeroed or initialised volume). */
cg_result cg_voxelize_solid(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err);
cg_result cg_voxelize_surface(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err);

/* Does the closed box centre c, half-size h (each axis) meet the triangle
 * abc?  Exact up to rounding (Akenine-Moller 2001). */
int cg_tri_box_overlap(const double c[3], const double h[3], const double a[3], const double b[3],
                       const double d[3]);

/* Occupied voxels of a voxelization (value > 1/2: active voxels and tiles
 * of 1), and their inclusive index bounds (untouched when none). */
uint64_t cg_voxel_count(const cg_volume *v, int32_t lo[3], int32_t hi[3]);

#ifdef __cplusplus
}
#endif
#endif
