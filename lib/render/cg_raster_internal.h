/* cg_raster_internal.h - hooks into the rasterizer core for tests. */
#ifndef CG_RASTER_INTERNAL_H
#define CG_RASTER_INTERNAL_H

#include "cg_raster.h"

/* Rasterize 2D triangles given in sample coordinates (xy: 2 floats per
 * vertex, y up, sample (i, j) centred at (i + 0.5, j + 0.5)) with the
 * renderer's own fixed-point setup and fill rule, adding 1 to count[j*W + i]
 * for every sample a triangle covers (saturating at 255).  Both windings
 * are drawn.  Used by the watertightness tests. */
cg_result cg_raster_coverage(const float *xy, uint32_t nv, const uint32_t *tris, uint32_t ntris, int W,
                             int H, uint8_t *count, cg_error *err);

#endif
