/* cg_io.h - format drivers: OBJ, PLY, STL, OFF, glTF, Draco, over files and streams.
 *
 * A driver table in the manner of GDAL: each driver has a name, extensions,
 * a magic-byte probe and read/write functions.  Reading always parses from
 * memory (a file is read or mapped whole; a stream is slurped), so probes
 * see the real bytes even on a pipe and readers can check every offset
 * against the buffer end.
 *
 * Readers validate every count, index and number before they trust it:
 * error messages name the source, the line (text) or byte offset (binary)
 * and what was wrong, e.g.  "bunny.ply: byte 1234: face 17 has index 99999
 * out of range (35947 vertices)".  No allocation is sized by an unchecked
 * header count: counts are first bounded by what the remaining bytes could
 * hold.  On error the output mesh is left empty.
 *
 * Writers are lossless for what the format carries.  cg_write_file writes
 * through cg_out (cg_out.h): a temporary file next to the target, renamed
 * into place, so a failure never leaves a half-written file and never
 * clobbers the old one.
 */
#ifndef CG_IO_H
#define CG_IO_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Index of each semantic in cg_read_options.draco_decode's ids and
 * cg_draco_output.ids. */
enum { CG_DRACO_POSITION, CG_DRACO_NORMAL, CG_DRACO_TEXCOORD, CG_DRACO_COLOR, CG_DRACO_NSEM };

/* Draco encoder settings (cg-convert --draco-*).  Zeroed = draco_encoder's
 * defaults: positions 11 bits, normals 8, uvs 10, colours 8, compression
 * level 7, Draco's choice of method (edgebreaker; sequential at level 0). */
#define CG_DRACO_NONE (-1)
enum { CG_DRACO_AUTO, CG_DRACO_SEQUENTIAL, CG_DRACO_EDGEBREAKER };
typedef struct cg_draco_settings {
    /* quantisation bits, 1..30, of positions, normals, uvs and colours
     * (colours that are all 8-bit values, as PLY's uchar, are stored as
     * exact 8-bit values instead, as draco_encoder does); 0 = the default;
     * CG_DRACO_NONE = not quantised (exact floats, as draco_encoder's -qp 0) */
    int qp, qn, qt, qc;
    /* compression level 1..10 as draco_encoder's -cl (Draco's speed is
     * 10 - level); 0 = the default, 7; CG_DRACO_NONE = level 0 */
    int level;
    int method; /* CG_DRACO_AUTO, CG_DRACO_SEQUENTIAL, CG_DRACO_EDGEBREAKER */
} cg_draco_settings;

/* What a writer hands the Draco encoder: a triangle mesh as plain arrays. */
typedef struct cg_draco_input {
    uint32_t nv, ntri;
    const float *pos;     /* 3 per vertex, finite */
    const float *nrm;     /* 3 per vertex (unit), or NULL */
    const float *uv;      /* 2 per vertex, or NULL */
    const float *col;     /* 4 per vertex, RGBA in [0,1], or NULL */
    int col_u8;           /* every colour value is k/255: stored exactly as 8-bit, normalised */
    int col_rgb;          /* every alpha is 1: stored as RGB */
    const uint32_t *tri;  /* 3 per triangle, each < nv */
} cg_draco_input;

/* What it gives back.  Draco keeps one point per distinct combination of
 * attribute values (vertices equal in all of them become one, unused ones
 * go), and its edgebreaker drops degenerate triangles, so the counts are
 * those of the bitstream, which the encoder decodes to check. */
typedef struct cg_draco_output {
    uint8_t *data;                 /* malloc'ed bitstream (free) */
    size_t size;
    int32_t ids[CG_DRACO_NSEM];    /* each attribute's unique id, -1 = absent */
    uint32_t npoints, nfaces;      /* what the bitstream decodes to */
    float lo[3], hi[3];            /* the bounds of its decoded positions */
} cg_draco_output;

/* The Draco encoder hook (cg_draco_encode in bridge/draco/cg_draco.h;
 * commands get it through cli_write_options() / cli_write()). */
typedef cg_result (*cg_draco_encode_fn)(const cg_draco_input *in, const cg_draco_settings *s, cg_draco_output *out,
                                        cg_error *err);

/* Zeroed options mean defaults. */
typedef struct cg_write_options {
    int ascii;        /* PLY/STL: text variant instead of binary */
    int big_endian;   /* PLY binary: big-endian instead of little-endian */
    int no_normals;   /* drop attributes on write */
    int no_uvs;
    int no_colors;
    const char *comment; /* header comment where the format has one */
    /* Write this index list (UINT32_MAX restarts a strip; cg_strip.h makes
     * such lists) in place of the faces: PLY as one `tristrips` element
     * (-1 restarts), glTF as TRIANGLE_STRIP primitives, or TRIANGLE_FAN
     * with trifans (glTF only; PLY has no fans), one primitive per run
     * between restarts (glTF forbids restart values), sharing the
     * vertex attributes.  Indices are the mesh's own (nothing is welded). */
    const uint32_t *tristrips;
    size_t ntristrips;
    int trifans;
    /* OFF only: write the header variants [ST][C][N]OFF that carry uvs,
     * colours and normals (format name "off-ext" sets it).  By default a
     * plain "OFF" (positions and faces) is written, the one header every
     * OFF reader takes (Open3D and meshio refuse NOFF, CNOFF, STOFF...). */
    int off_variants;
    /* Where the output goes, for writers that refer to files beside it (the
     * OBJ writer's mtllib check).  cg_write_file sets it from its path when
     * NULL; NULL for a stream means the current directory. */
    const char *path;
    /* Draco: the encoder for .drc output and, with draco set, glTF
     * KHR_draco_mesh_compression primitives (glb, gltf); NULL (lib/ alone)
     * makes both a clear error.  draco_settings: zeroed = the defaults. */
    cg_draco_encode_fn draco_encode;
    int draco;
    cg_draco_settings draco_settings;
} cg_write_options;

/* Zeroed options mean defaults: the strict reader every cg_read_* is. */
typedef struct cg_read_options {
    /* Accept NaN/Inf vertex POSITIONS instead of failing (normals, uvs and
     * colours stay strict).  For repair tools that then drop the faces that
     * use such vertices; everything else wants the default. */
    int allow_nonfinite;
    /* Draco decoder for .drc input and glTF KHR_draco_mesh_compression
     * primitives; NULL (lib/ alone) makes both a clear error.  The Draco
     * bridge provides cg_draco_decode (bridge/draco/cg_draco.h); commands get it
     * through cli_read_options().  It decodes the Draco bitstream buf[0..n)
     * into out (triangles; positions, and normals/uvs/colours when found)
     * and fails with "no faces" on a point cloud.  ids says which Draco
     * attribute (by unique id) holds each CG_DRACO_* semantic, -1 = none
     * (a glTF primitive's "attributes" map); ids NULL means "by type" (a
     * .drc file: the first POSITION, NORMAL, TEX_COORD, COLOR attribute). */
    cg_result (*draco_decode)(const uint8_t *buf, size_t n, const char *src, const int32_t *ids,
                              cg_mesh *out, cg_error *err);
    /* Notes: things a reader skipped or changed that the input is still
     * valid without, one complete line of text each (no trailing newline),
     * naming the source and the line or byte, e.g.
     *     "x.obj: line 3: unknown OBJ statement 'foo' skipped (2 lines)".
     * Called from the reading thread, after the parse, in input order,
     * only when the read succeeds; msg is valid during the call only.  NULL
     * = no notes.  Commands print them on stderr unless --quiet. */
    void (*note)(void *note_ctx, const char *msg);
    void *note_ctx;
} cg_read_options;

typedef struct cg_format {
    const char *name;        /* "ply", "obj", "stl", "off", ... */
    const char *extensions;  /* space separated, lower case, no dot */
    const char *description;
    /* Nonzero when buf (the first n bytes, n may be the whole input) looks
     * like this format; higher values mean more certain. */
    int (*probe)(const uint8_t *buf, size_t n, size_t total);
    cg_result (*read)(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
    cg_result (*write)(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
} cg_format;

/* The driver table, terminated by a NULL name. */
const cg_format *cg_formats(void);
const cg_format *cg_format_by_name(const char *name);
/* By the file name's extension (case-insensitive); NULL when unknown. */
const cg_format *cg_format_by_path(const char *path);
/* By content; NULL when nothing matches. */
const cg_format *cg_format_probe(const uint8_t *buf, size_t n);

/* Read a whole file ("-" = stdin) into memory.  *data is malloc'ed or
 * mmapped: release with cg_file_release. */
cg_result cg_file_load(const char *path, uint8_t **data, size_t *size, int *mapped, cg_error *err);
void cg_file_release(uint8_t *data, size_t size, int mapped);

/* Read a mesh from path ("-" = stdin).  format NULL = probe the bytes (the
 * extension is a tie-breaker only). */
cg_result cg_read_file(const char *path, const char *format, cg_mesh *out, cg_error *err);
cg_result cg_read_memory(const uint8_t *buf, size_t n, const char *src, const char *format,
                         cg_mesh *out, cg_error *err);
/* The same with reader options (opt NULL = defaults = the calls above). */
cg_result cg_read_file_opts(const char *path, const char *format, const cg_read_options *opt, cg_mesh *out,
                            cg_error *err);
cg_result cg_read_memory_opts(const uint8_t *buf, size_t n, const char *src, const char *format,
                              const cg_read_options *opt, cg_mesh *out, cg_error *err);

/* Write to path ("-" = stdout).  format NULL = from the extension; for
 * stdout (or an unknown extension) the default is binary little-endian PLY,
 * the stream format between cg commands.  Format names may carry a variant:
 * "ply-ascii", "ply-be", "stl-ascii", "off-ext" (opt->off_variants).
 *
 * Dropping attributes (opt->no_normals, no_uvs, no_colors, or a format that
 * cannot store them, as plain OFF) welds the vertices that only the dropped
 * attributes had split (cg_mesh_drop_attributes): a uv seam written without
 * uvs is not a crack.
 *
 * OBJ: the mesh's mtllib line is written only when the .mtl it names exists
 * (relative to the output file's directory for cg_write_file; to the current
 * directory for a stream, where cg cannot know): cg never writes .mtl files,
 * and a dangling mtllib makes other tools fail or warn. */
cg_result cg_write_file(const cg_mesh *m, const char *path, const char *format,
                        const cg_write_options *opt, cg_error *err);
cg_result cg_write_stream(const cg_mesh *m, FILE *f, const char *format,
                          const cg_write_options *opt, cg_error *err);
/* Write into an output opened with cg_out_open (cg_out.h), the format from
 * format or else out's target name; the caller commits or aborts. */
struct cg_out;
cg_result cg_write_out(const cg_mesh *m, struct cg_out *out, const char *format,
                       const cg_write_options *opt, cg_error *err);

/* Individual drivers (also reachable through the table). */
cg_result cg_read_obj(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_ply(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_stl(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_off(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_gltf(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_drc(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
/* XYZ point clouds (lib/io/io_xyz.c): a mesh without faces, normals when
 * the points have six numbers. */
cg_result cg_read_xyz(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err);
cg_result cg_read_xyz_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
cg_result cg_write_xyz(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
int cg_probe_xyz(const uint8_t *buf, size_t n, size_t total);
cg_result cg_write_obj(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
cg_result cg_write_ply(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
cg_result cg_write_stl(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
cg_result cg_write_off(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
/* glTF 2.0: one mesh, one node, one triangle primitive; .glb (binary) or
 * .gltf (JSON with the buffer as a base64 data: URI).  With opt->draco the
 * primitive is KHR_draco_mesh_compression through opt->draco_encode
 * (extensionsUsed and extensionsRequired; accessors without bufferViews). */
cg_result cg_write_glb(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
cg_result cg_write_gltf(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
/* Draco .drc through opt->draco_encode (an error without it): triangles
 * (polygons fan-triangulated), positions, normals, uvs, colours; groups and
 * materials are not written. */
cg_result cg_write_drc(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);
/* Drivers with reader options (opt NULL = defaults = cg_read_obj etc.). */
cg_result cg_read_obj_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
cg_result cg_read_ply_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
cg_result cg_read_stl_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
cg_result cg_read_off_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
/* glTF 2.0 (.gltf with external or data: buffers, .glb): the default
 * scene flattened into world space; see lib/io/io_gltf.c and cg(7). */
cg_result cg_read_gltf_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                            cg_mesh *out, cg_error *err);
/* Draco .drc through opt->draco_decode (an error without it). */
cg_result cg_read_drc_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err);
int cg_probe_obj(const uint8_t *buf, size_t n, size_t total);
int cg_probe_ply(const uint8_t *buf, size_t n, size_t total);
int cg_probe_stl(const uint8_t *buf, size_t n, size_t total);
int cg_probe_off(const uint8_t *buf, size_t n, size_t total);
int cg_probe_gltf(const uint8_t *buf, size_t n, size_t total);
int cg_probe_drc(const uint8_t *buf, size_t n, size_t total);

#ifdef __cplusplus
}
#endif
#endif
