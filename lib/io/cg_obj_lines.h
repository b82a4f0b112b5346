/* cg_obj_lines.h - the line elements ("l") of an OBJ file, for overlays
 * (cg-render --lines: e.g. the leaf boxes cg-octree --cells writes).
 *
 * Reads "v x y z" and "l i j [k ...]" statements (a polyline gives one
 * segment per consecutive pair; negative indices count back from the last
 * vertex, as in faces); everything else is skipped.  An index that names
 * no vertex, a non-finite coordinate or a malformed number is CG_ERR_PARSE
 * with "path:LINE: what". */
#ifndef CG_OBJ_LINES_H
#define CG_OBJ_LINES_H
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_obj_lines {
    float *pos;      /* 3 * nv */
    uint32_t nv;
    uint32_t *pairs; /* 2 * n vertex indices */
    uint32_t n;
} cg_obj_lines;

cg_result cg_obj_lines_read(const char *path, cg_obj_lines *out, cg_error *err);
void cg_obj_lines_free(cg_obj_lines *l);

/* Write the lines to f as an OBJ (v lines, then one "l" statement per run
 * of chained segments: a polyline is one statement, a closed one ends on
 * its first vertex) or as a PLY of a vertex and an edge element
 * (vertex1 vertex2, the layout Open3D's line sets and meshio read),
 * binary little-endian or ASCII.  Numbers: %.9g (floats read back
 * exactly).  The stream's errors are the caller's (cg_out_commit). */
enum { CG_LINES_OBJ, CG_LINES_PLY, CG_LINES_PLY_ASCII };
/* The line segments a file holds, from its bytes: a PLY's edge element
 * count (its header), or the segments of an OBJ's "l" statements (k - 1
 * for k indices); 0 for anything else.  For cg-info's level (a cg_mesh
 * keeps no lines). */
uint64_t cg_line_segments_count(const uint8_t *buf, size_t n);
void cg_obj_lines_write(const cg_obj_lines *l, int format, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
