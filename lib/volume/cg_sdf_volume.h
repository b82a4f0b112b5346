/* cg_sdf_volume.h - sampling signed distance functions into volumes, and
 * volumes as fields of signed distance functions.
 *
 * cg_volume_from_sdf evaluates a finished, bound cg_sdf (cg_sdf.h) at the
 * voxel centres of its narrow band: every 8^3 block of the box the
 * expression bounds (grown by the band) is first tested at its centre, and
 * since an exact or bounding SDF is 1-Lipschitz, a block whose centre value
 * exceeds the band plus the block's half-diagonal has no band voxel and
 * becomes a tile of +-background; the others are evaluated whole, on all
 * threads.  A field that is only approximate (CG_SDF_APPROX: the ellipsoid)
 * gets twice that margin.  So the cost follows the surface, not the box.
 *
 * The transform is the mesh band's: voxel (i, j, k) at world (i, j, k) *
 * voxel, so volumes made either way combine voxel for voxel. */
#ifndef CG_SDF_VOLUME_H
#define CG_SDF_VOLUME_H

#include "cg_sdf.h"
#include "cg_sdf_mesh.h"
#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_sdf_volume_options {
    double voxel;          /* world voxel size, > 0 */
    double band;           /* half-width in voxels; 0 = 3 */
    int have_bounds;       /* use lo/hi instead of the expression's bounds */
    double lo[3], hi[3];   /* world box (required when the expression is unbounded) */
    unsigned threads;      /* 0 = 2 */
    uint64_t max_memory;   /* bytes; 0 = 4 GiB: the block count is checked first */
} cg_sdf_volume_options;

/* out is initialised here.  CG_ERR_INVALID for an unbounded expression
 * without bounds, a box over the memory limit (with the estimate), or an
 * unbound external. */
cg_result cg_volume_from_sdf(const cg_sdf *s, const cg_sdf_volume_options *o, cg_volume *out, cg_error *err);

/* How much wider (in voxels) than the band an expression is sampled with
 * the band of a mesh bound into it must be (cg_sdf_bind_mesh): more than the
 * half-diagonal of an 8^3 block (3.5 * sqrt(3) voxels), so that wherever
 * cg_volume_from_sdf's block test reads the field, it is still a distance
 * and not the clamped background. */
#define CG_SDF_MESH_MARGIN 8

/* Mesh m as external i of s, for sampling s with cg_volume_from_sdf at
 * voxel o->voxel with a band of o->band voxels (0 = 3): m's signed band
 * (cg_sdf_from_mesh with o, the band made CG_SDF_MESH_MARGIN voxels wider)
 * into field, which is then bound to external i as cg_volume_field(field).
 * The rest of o (origin, threads, max_memory, beta, progress) is
 * cg_sdf_from_mesh's; o->dense and o->unsigned_distance must be 0.  field is
 * (re)initialised here (pass a zeroed or initialised volume); it must
 * outlive every evaluation of s, and the caller frees it, on failure too.
 * info (may be NULL) is cg_sdf_from_mesh's: its winding-number counts say
 * whether the mesh encloses anything (a sheet does not).  This is the one
 * place that knows how meshes enter expressions (cg-sdf, cg_csg_sdf).
 * Errors: cg_sdf_from_mesh's; CG_ERR_INVALID for a bad i or options.
 * Threads: o->threads inside; not safe to call on one s from two threads. */
cg_result cg_sdf_bind_mesh(cg_sdf *s, uint32_t i, const cg_mesh *m, const cg_sdf_mesh_options *o, cg_volume *field,
                           cg_sdf_mesh_info *info, cg_error *err);

/* A volume as an external field of a cg_sdf: trilinear samples of its
 * values at world points (the volume's own transform), its active box as
 * the field's box, CG_SDF_BOUND.  The volume must outlive the cg_sdf. */
cg_sdf_field cg_volume_field(const cg_volume *v);
/* The trilinear sample at world point p (thread-safe, no cache). */
double cg_volume_sample_world(const cg_volume *v, const double p[3]);

#ifdef __cplusplus
}
#endif
#endif
