/* cg_scalar_io.h - reading the scalar volumes of medical imaging (CT, MRI):
 * NRRD (.nrrd with the data attached, .nhdr with a detached data file)
 * and MetaImage (.mha with the data attached, .mhd with a data file).
 * cg_volume_read_any dispatches here by the magic bytes, so every volume
 * command reads them (`cg-contour ct.nrrd --iso 300 -o bone.ply`).
 *
 * WHAT IS READ.  Three dimensions of one scalar per voxel:
 *   NRRD       type (int8 .. uint64, float, double and the C aliases
 *              "unsigned char", "short", "ushort", ...), dimension 3,
 *              sizes, endian, encoding raw or gzip, byte skip, line skip,
 *              spacings or space directions (diagonal only), space origin,
 *              data file (relative to the header's directory);
 *   MetaImage  ObjectType Image, NDims 3, DimSize, ElementType MET_CHAR ..
 *              MET_ULONG_LONG, MET_FLOAT, MET_DOUBLE, ElementSpacing,
 *              Offset (Origin, Position), TransformMatrix (diagonal +-1
 *              only), BinaryDataByteOrderMSB, CompressedData, HeaderSize,
 *              ElementDataFile LOCAL or a file name.
 * gzip / zlib data needs zlib (cg_scalar_have_zlib); without it such input
 * is refused with a message saying so.
 *
 * THE RESULT.  A dense block as a cg_volume of class CG_VOL_FOG: every
 * voxel active, the values as float, background = the minimum value (so
 * outside the block reads as "air").  Voxel (i, j, k) is sample (i, j, k)
 * of the file (first axis fastest there).  The origin is the position of
 * the first sample (NRRD space origin, MetaImage Offset); a negative
 * spacing flips that axis so the voxel size is positive.  LIMIT: a
 * cg_volume has one voxel size, so anisotropic spacing (more than 1e-6
 * relative) is refused with a message naming the spacings (resample it
 * first), as are oblique directions.
 *
 * The readers trust nothing: every size is checked against the bytes of
 * the data before anything is allocated, more than 2^31 voxels are refused
 * with the memory they would take, NaN and infinite values are refused.
 * Errors name the source and the header line or the byte offset:
 *     "ct.nrrd: line 3: unknown type 'int12'". */
#ifndef CG_SCALAR_IO_H
#define CG_SCALAR_IO_H

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CG_VOLFMT_NRRD ("NRRD000" magic), CG_VOLFMT_META (a MetaImage header:
 * the text starts with "ObjectType =", "NDims =" or a few other keys; 64
 * bytes are enough), else 0. */
int cg_scalar_sniff(const uint8_t *buf, size_t n);

/* Read the NRRD or MetaImage file in buf[0..n) into v (class CG_VOL_FOG).
 * src names the input in messages; path is its file path, for a detached
 * data file (resolved relative to path's directory; NULL: detached data
 * refused).  On error v is left empty. */
cg_result cg_nrrd_read(const uint8_t *buf, size_t n, const char *src, const char *path, cg_volume *v,
                       cg_error *err);
cg_result cg_metaimage_read(const uint8_t *buf, size_t n, const char *src, const char *path, cg_volume *v,
                            cg_error *err);

/* 1 when gzip / zlib compressed data can be read. */
int cg_scalar_have_zlib(void);

#ifdef __cplusplus
}
#endif
#endif
