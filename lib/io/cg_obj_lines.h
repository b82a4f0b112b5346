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

#ifdef __cplusplus
}
#endif
#endif
