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
 * SOLID.  A voxel is inside when its centre is: the sign of
 * cg_sdf_from_mesh (the generalized winding number's, w > 1/2), so open
 * scans, soups and broken meshes fill as their winding numbers say, where
 * a flood fill from outside leaks through the first hole.  A centre on the
 * surface (distance 0) counts as outside.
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

typedef struct cg_voxelize_options {
    double voxel;        /* world voxel size, > 0 (required) */
    double origin[3];    /* world centre of voxel (0,0,0); zero = the world origin */
    unsigned threads;    /* 0 = 2 */
    uint64_t max_memory; /* bytes; 0 = 4 GiB (solid: checked by cg_sdf_from_mesh) */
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
