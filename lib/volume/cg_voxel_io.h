/* cg_voxel_io.h - dense voxel formats for occupancy volumes (cg_voxelize.h):
 * binvox (Min's format, common in machine learning; written and read) and
 * NRRD (raw uint8, read by ParaView, 3D Slicer, teem, pynrrd).
 *
 * Both cover the tight box of the occupied voxels (lo..hi of
 * cg_voxel_count), a voxel is occupied when its value is > 1/2, and both
 * stream: no dense copy is made, the writer walks the box through an
 * accessor.  They refuse boxes of more than CG_VOXEL_DENSE_MAX voxels
 * (CG_ERR_INVALID): a dense file of that size helps nobody.
 *
 * binvox (https://www.patrickmin.com/binvox/binvox.html): a cubic grid of
 * side D = the longest side of the box (the box sits at the grid's low
 * corner), voxel index x * D * D + z * D + y (y fastest, then z, then x),
 * run-length pairs (value byte, count byte 1..255).  translate and scale
 * place it in the world: the grid's cell (x, y, z) spans
 * translate + scale * ([x, x+1], ...) / D, so translate is the low corner of
 * voxel lo and scale = D * voxel.
 *
 * NRRD (http://teem.sourceforge.net/nrrd/format.html): NRRD0004, uint8,
 * sizes X Y Z (x fastest), space directions = voxel along each axis, space
 * origin = the world centre of voxel lo (NRRD samples are cell centres). */
#ifndef CG_VOXEL_IO_H
#define CG_VOXEL_IO_H

#include <stdio.h>

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_VOXEL_DENSE_MAX ((uint64_t)1 << 31)

/* The dense voxels the formats would hold (binvox: D^3; NRRD: the box);
 * 0 for an empty volume. */
uint64_t cg_binvox_voxels(const cg_volume *v);
uint64_t cg_nrrd_voxels(const cg_volume *v);

cg_result cg_write_binvox(const cg_volume *v, FILE *f, cg_error *err);

/* 1 when buf starts as a binvox file ("#binvox"). */
int cg_binvox_sniff(const uint8_t *buf, size_t n);
/* A binvox file (any dims, each at most 2^20, at most CG_VOXEL_DENSE_MAX
 * voxels) as the occupancy volume cg-voxelize makes: fog, value 1 and
 * active where occupied, uniform 8^3 blocks as tiles; grid cell (x, y, z)
 * is voxel (x, y, z), the voxel scale / (the longest dim), its centre
 * translate + voxel * (x + 1/2, ...).  Every header field and run is
 * checked: CG_ERR_PARSE naming the line or byte, nothing half-made. */
cg_result cg_read_binvox(const uint8_t *buf, size_t n, const char *src, cg_volume *v, cg_error *err);
cg_result cg_write_nrrd(const cg_volume *v, FILE *f, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
