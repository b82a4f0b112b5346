/* voxelize_internal.h - the scanline route of cg_voxelize_solid (never
 * installed). */
#ifndef CG_VOXELIZE_INTERNAL_H
#define CG_VOXELIZE_INTERNAL_H

#include "cg_voxelize.h"

/* 1 when the triangles, positions welded exactly, form a closed chain
 * (every edge used as often a->b as b->a), 0 when not, -1 out of memory. */
int cg_voxelize_closed_chain(const cg_mesh *m, const uint32_t *tris, uint32_t ntris);

/* Solid voxels of a closed chain by z-rays (voxelize_scan.c).  out is
 * freed and made anew. */
cg_result cg_voxelize_scanline(const cg_mesh *m, const uint32_t *tris, uint32_t ntris, const cg_voxelize_options *o,
                               cg_volume *out, cg_error *err);

#endif
