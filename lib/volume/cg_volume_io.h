/* cg_volume_io.h - reading and writing volumes: the native stream format
 * (.cgv, doc/volume-format.md) here, OpenVDB (.vdb) through hooks that the
 * OpenVDB bridge provides (bridge/openvdb/cg_openvdb.h; commands get them
 * through cli_read_volume / cli_write_volume).
 *
 * The native format is what cg commands pass each other on a pipe when the
 * data is a volume (binary PLY when it is a mesh).  It is lossless: every
 * node, tile, leaf, active mask and value comes back bit for bit, in the
 * same order (leaf and node indices too).
 *
 * The reader trusts nothing: every count is bounded by the bytes left
 * before anything is allocated, every origin and mask is checked, NaN and
 * infinite values are refused, a duplicate node or leaf is refused, and a
 * CRC-32 over the whole stream catches damage the structure does not show.
 * Errors name the source and the byte offset:
 *     "x.cgv: byte 1234: leaf origin (3,0,0) is not a multiple of 8".
 * On error the output volume is left empty. */
#ifndef CG_VOLUME_IO_H
#define CG_VOLUME_IO_H

#include <stdio.h>

#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What cg_volume_sniff and the format look-ups return. */
enum {
    CG_VOLFMT_NONE = 0,
    CG_VOLFMT_NATIVE = 1,
    CG_VOLFMT_VDB = 2,
    CG_VOLFMT_NRRD = 3, /* NRRD .nrrd / .nhdr (cg_scalar_io.h), read only */
    CG_VOLFMT_META = 4, /* MetaImage .mha / .mhd (cg_scalar_io.h), read only */
    CG_VOLFMT_BINVOX = 5 /* binvox (cg_voxel_io.h): read here, written by cg-voxelize */
};

#define CG_VOLUME_MAGIC "CGVOL1\n" /* 8 bytes with its NUL */
#define CG_VOLUME_MAGIC_LEN 8

/* 0 when buf (the first n bytes of an input) is not a volume, CG_VOLFMT_NATIVE
 * for the native format, CG_VOLFMT_VDB for OpenVDB (magic 0x56444220, " BDV"
 * little-endian), CG_VOLFMT_NRRD / CG_VOLFMT_META for the scalar volumes of
 * cg_scalar_io.h.  CG_VOLUME_SNIFF_LEN bytes are enough. */
#define CG_VOLUME_SNIFF_LEN 64
int cg_volume_sniff(const uint8_t *buf, size_t n);
/* "cgv" -> CG_VOLFMT_NATIVE, "vdb" -> CG_VOLFMT_VDB (case-insensitive), else 0. */
int cg_volume_format_by_name(const char *name);
/* By the extension of path: ".cgv" / ".vdb", else 0 ("-" too). */
int cg_volume_format_by_path(const char *path);

/* Write v in the native format.  The size and the checksum are computed as
 * the bytes go, so f may be a pipe. */
cg_result cg_volume_write(FILE *f, const cg_volume *v, cg_error *err);
/* Read the native format from buf[0..n); src names the input in messages. */
cg_result cg_volume_read_mem(const uint8_t *buf, size_t n, const char *src, cg_volume *v, cg_error *err);

/* Zeroed options mean defaults (.vdb refused, detached NRRD/MetaImage data refused). */
typedef struct cg_volume_read_options {
    /* OpenVDB reader for .vdb input (cg_openvdb_read from the bridge):
     * reads the grid named grid (NULL = the first float grid) of the .vdb
     * bytes buf[0..n) into v.  NULL makes .vdb input a clear error. */
    cg_result (*vdb_read)(const uint8_t *buf, size_t n, const char *src, const char *grid, cg_volume *v,
                          cg_error *err);
    const char *grid; /* name of the grid to read, NULL = the first float grid */
    /* The input's file path, for headers that name a data file beside them
     * (NRRD .nhdr, MetaImage .mhd); NULL: such input is refused. */
    const char *path;
} cg_volume_read_options;

typedef struct cg_volume_write_options {
    /* OpenVDB writer for .vdb output (cg_openvdb_write from the bridge);
     * NULL makes .vdb output a clear error. */
    cg_result (*vdb_write)(FILE *f, const cg_volume *v, cg_error *err);
} cg_volume_write_options;

/* Read a volume from memory, the format told by the magic bytes. */
cg_result cg_volume_read_any(const uint8_t *buf, size_t n, const char *src, const cg_volume_read_options *o,
                             cg_volume *v, cg_error *err);
/* Read a volume from path ("-" = stdin); o NULL = defaults. */
cg_result cg_volume_read_file(const char *path, const cg_volume_read_options *o, cg_volume *v, cg_error *err);

/* Write v to path atomically (cg_out.h; "-" = stdout).  format "cgv",
 * "vdb", or NULL = by the extension (".vdb", ".cgv"; stdout: native). */
cg_result cg_volume_write_file(const cg_volume *v, const char *path, const char *format,
                               const cg_volume_write_options *o, cg_error *err);
/* Write into an output opened with cg_out_open, the format from format or
 * else out's target name; the caller commits or aborts. */
struct cg_out;
cg_result cg_volume_write_out(const cg_volume *v, struct cg_out *out, const char *format,
                              const cg_volume_write_options *o, cg_error *err);

/* The grid class as a word: "level_set", "fog", "unsigned", "unknown". */
const char *cg_vol_class_name(cg_vol_class c);

#ifdef __cplusplus
}
#endif
#endif
