/* cg_volume_ops.h - level-set edits that keep a level set a distance field:
 * re-distancing, offsets (dilate / erode) and morphological open / close.
 *
 * After union, difference, smooth blends or trilinear resampling, a level
 * set's values are only bounds of the distance.  Re-distancing takes its
 * zero set back to an exact distance band: the zero set is contoured
 * (marching cubes, a closed oriented manifold by construction, cg_contour.h)
 * and the band of that surface is computed as for any mesh (cg_sdf_mesh.h:
 * exact distances, the sign of a closed surface's winding number).  An
 * offset by r is the same thing at the iso value r: the exact distance band
 * of the surface where the old field is r, so erosion and dilation stay
 * exact however far they go within the input's band.  Opening by r
 * (erode, then dilate) removes parts thinner than 2r; closing (dilate, then
 * erode) fills gaps and grooves narrower than 2r.
 *
 * The result keeps the input's voxel size and transform.  Precondition: a
 * level set (negative inside) whose band reaches past |r| by at least a
 * voxel (CG_ERR_INVALID otherwise, naming the band needed). */
#ifndef CG_VOLUME_OPS_H
#define CG_VOLUME_OPS_H

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_volume_ops_options {
    double band;         /* half-width of the result in voxels; 0 = the input's (background / voxel, at least 3) */
    unsigned threads;    /* 0 = 2 */
    uint64_t max_memory; /* 0 = 4 GiB */
} cg_volume_ops_options;

/* out = the exact distance band of the surface where in == r (r = 0:
 * re-distancing; r > 0 dilates, r < 0 erodes), in world units.  out must
 * not be in. */
cg_result cg_volume_offset(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out,
                           cg_error *err);
cg_result cg_volume_redistance(const cg_volume *in, const cg_volume_ops_options *o, cg_volume *out, cg_error *err);
/* Opening (r > 0: erode by r, dilate by r) and closing (dilate, erode). */
cg_result cg_volume_open(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out, cg_error *err);
cg_result cg_volume_close(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
