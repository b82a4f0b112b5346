#include "contour_internal.h"
cg_result contour_dc(const contour_job *j, cg_mesh *out, cg_error *err) {
    (void)j; (void)out;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: dual contouring not built yet");
}
