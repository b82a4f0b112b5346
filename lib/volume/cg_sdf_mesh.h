/* cg_sdf_mesh.h - a mesh's signed distance field, as a narrow band (or a
 * dense block) of a cg_volume, with its sign from winding numbers.
 *
 * DISTANCE.  Exact Euclidean distance to the nearest triangle, for every
 * voxel within the band (half-width `band` voxels; OpenVDB's default 3).
 * The triangles are binned to the 8^3 leaves their band reaches, and each
 * leaf, on its own thread, takes the minimum over its triangles of the
 * point-triangle distance (Ericson, Real-Time Collision Detection 5.1.5).
 * Dense mode (every voxel of the box around the mesh, grown by the band)
 * asks cg_bvh for each voxel's closest point instead.
 *
 * SIGN.  The sign is the generalized winding number's (cg_winding.h): a
 * voxel is inside when w > 1/2.  So open meshes (scans with holes), soups,
 * overlapping shells and flipped patches get the answer their winding
 * numbers define, where a flood fill from outside (OpenVDB's
 * meshToLevelSet) leaks through the first hole and loses the interior.
 * Evaluating w at every band voxel would cost more than the distances, so:
 *   1. the mesh's net boundary (edges whose face orientations do not
 *      cancel: holes, flipped patches, non-manifold fins) is split into
 *      loops, and each loop gets a cap C (a fan from its centroid), so that
 *      S + C is a closed 2-cycle.  For a closed mesh C is empty.
 *   2. w_{S+C} is an integer, constant off S + C.  The band voxels are
 *      split into regions by the grid segments that S or C crosses (every
 *      segment between 6-neighbours a triangle meets is marked, with a
 *      tolerance, so a region never spans a crossing); one evaluation of
 *      w_{S+C} per region gives its integer k.
 *   3. w_S = k - w_C at every voxel, with w_C from a small winding tree of
 *      the caps (often a single far-field term).
 * Closed meshes cost one winding number per region (a handful), open ones
 * a cheap cap term per voxel.  Voxels whose w lies between 1/4 and 3/4
 * (near a hole's rim) or beyond [-1/2, 3/2] (overlaps, inverted shells)
 * are counted in the info: the verdict a caller should pass on.
 *
 * A cap whose loop is a hole's rim (every edge bounds one face) also takes
 * part in the distances, so the surface across a hole is the cap, where
 * the winding number is 1/2 for a flat hole, and not a staircase of voxel
 * faces; caps of fins and flipped patches lie on the mesh and only split
 * regions.
 *
 * Outside the band, values are +-band * voxel (the background), signed by
 * flood fill from the band (OpenVDB's convention), and 64^3 blocks with no
 * surface take the sign of w at their centre.
 *
 * Transform: voxel (i, j, k) is centred at world origin + (i, j, k) *
 * voxel (OpenVDB's voxel-centred transform; origin zero by default).
 *
 * Preconditions: any triangles or polygons (fan-triangulated); triangles
 * with a bad index or a non-finite corner are skipped and counted.  The
 * memory the band needs is estimated before anything is allocated and
 * checked against max_memory (CG_ERR_INVALID, with the estimate). */
#ifndef CG_SDF_MESH_H
#define CG_SDF_MESH_H

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_sdf_mesh_options {
    double voxel;          /* world voxel size, > 0 (required) */
    double origin[3];      /* world centre of voxel (0,0,0); zero = the world origin */
    double band;           /* half-width in voxels; 0 = 3; at least 1.5 */
    int dense;             /* every voxel of the grown box, not a band */
    int unsigned_distance; /* |d| only, grid class unsigned */
    unsigned threads;      /* 0 = 2 */
    uint64_t max_memory;   /* bytes; 0 = 4 GiB */
    double beta;           /* winding-number far-field ratio; 0 = 3 */
    /* progress: called from the calling thread between steps */
    void (*progress)(void *user, const char *step, double fraction);
    void *progress_user;
} cg_sdf_mesh_options;

typedef struct cg_sdf_mesh_info {
    uint32_t triangles;          /* triangles used */
    uint32_t skipped;            /* triangles skipped (bad index, non-finite) */
    uint32_t boundary_edges;     /* edges of the net boundary (0: closed and consistently oriented) */
    uint32_t loops;              /* boundary loops capped */
    uint32_t regions;            /* sign regions of the band */
    uint64_t active_voxels;
    uint64_t ambiguous_voxels;   /* 1/4 < w < 3/4: the sign there is a guess */
    uint64_t overlap_voxels;     /* w > 3/2 or w < -1/2: overlapping or inverted shells */
    double max_region_error;     /* largest |w - round(w)| at a region's sample */
    uint64_t estimated_bytes;    /* the estimate checked against max_memory */
} cg_sdf_mesh_info;

/* The estimate of the bytes a band (or dense block) would take. */
uint64_t cg_sdf_mesh_estimate(const cg_mesh *m, const cg_sdf_mesh_options *o);

/* out is initialised here (any previous contents are freed first when
 * out->nleaves or out->nnodes is nonzero: pass a zeroed or initialised
 * volume).  info may be NULL.  An empty mesh gives an empty volume
 * (CG_OK; info->triangles == 0). */
cg_result cg_sdf_from_mesh(const cg_mesh *m, const cg_sdf_mesh_options *o, cg_volume *out, cg_sdf_mesh_info *info,
                           cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
