/* io_obj_internal.h - knobs of the OBJ reader that tests need (not public). */
#ifndef CG_IO_OBJ_INTERNAL_H
#define CG_IO_OBJ_INTERNAL_H

#include "cg_mesh.h"

#include <stddef.h>
#include <stdint.h>

/* cg_read_obj with an explicit number of parse threads: 1 parses in the
 * calling thread, k > 1 splits the buffer into k chunks at line boundaries
 * whatever its size, 0 chooses by size and core count (as cg_read_obj).
 * Every choice must give the identical mesh. */
cg_result cg_read_obj_threads(const uint8_t *buf, size_t n, const char *src, cg_mesh *out,
                              cg_error *err, unsigned nthreads);

#endif
