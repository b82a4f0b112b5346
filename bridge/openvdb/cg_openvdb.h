/* cg_openvdb.h - OpenVDB (.vdb) volumes behind a plain C API.
 *
 * cg_openvdb_read has the signature of cg_volume_read_options.vdb_read and
 * cg_openvdb_write that of cg_volume_write_options.vdb_write
 * (cg_volume_io.h); commands set both through cli_read_volume /
 * cli_write_volume.
 *
 * Reading takes one FloatGrid (the one named, else the first float grid) of
 * a .vdb held in memory: its linear transform must be a uniform scale and a
 * translation (the voxel size and origin of cg_volume); leaves come over with
 * their values and active masks, inactive tiles become node tiles (or are
 * background), active tiles become leaves with every voxel active.  Grid
 * class, name and background come along.  NaN values, rotated or
 * non-uniform transforms and root-level tiles (4096^3 voxels) are errors.
 * Every OpenVDB exception is caught: a corrupt or truncated file is
 * CG_ERR_PARSE with one line, "x.vdb: OpenVDB: what".
 *
 * Writing makes one FloatGrid with the same leaves, tiles, background, name
 * and class (level set, fog, unknown; unsigned as unknown with metadata
 * cg_class = "unsigned", which the reader maps back), transform
 * createLinearTransform(voxel) translated to the origin, OpenVDB's default
 * compression.  Available when the build defines CG_HAVE_OPENVDB. */
#ifndef CG_OPENVDB_H
#define CG_OPENVDB_H

#include <stdio.h>

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read grid (NULL = the first float grid) of the .vdb bytes buf[0..n) into v
 * (initialised here; empty on error). */
cg_result cg_openvdb_read(const uint8_t *buf, size_t n, const char *src, const char *grid, cg_volume *v,
                          cg_error *err);
/* Write v as a .vdb file with one float grid to f. */
cg_result cg_openvdb_write(FILE *f, const cg_volume *v, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
