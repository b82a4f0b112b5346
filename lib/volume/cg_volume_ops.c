/* cg_volume_ops.c - re-distancing, offsets, open and close (see
 * cg_volume_ops.h). */
#include "cg_volume_ops.h"

#include <math.h>
#include <string.h>

#include "cg_contour.h"
#include "cg_sdf_mesh.h"

cg_result cg_volume_offset(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out,
                           cg_error *err) {
    if (in->grid_class != CG_VOL_LEVEL_SET && in->grid_class != CG_VOL_UNKNOWN)
        return cg_error_set(err, CG_ERR_INVALID, "re-distancing needs a level set (negative inside)");
    if (!isfinite(r)) return cg_error_set(err, CG_ERR_INVALID, "the offset must be a finite number");
    double reach = fabs(in->background) - in->voxel;
    if (fabs(r) > reach)
        return cg_error_set(err, CG_ERR_INVALID,
                            "an offset of %g reaches past the input's band (%g): make it with --band %.0f or more",
                            r, fabs(in->background), ceil(fabs(r) / in->voxel) + 2);
    double band = o && o->band > 0 ? o->band : fmax(3.0, fabs(in->background) / in->voxel);
    cg_contour_options co;
    memset(&co, 0, sizeof co);
    co.iso = r;
    co.threads = o ? (int)o->threads : 0;
    cg_mesh m;
    cg_mesh_init(&m);
    cg_result rc = cg_volume_contour(in, &co, &m, NULL, err);
    if (rc) return rc;
    cg_sdf_mesh_options so;
    memset(&so, 0, sizeof so);
    so.voxel = in->voxel;
    memcpy(so.origin, in->origin, sizeof so.origin);
    so.band = band;
    so.threads = o ? o->threads : 0;
    so.max_memory = o ? o->max_memory : 0;
    rc = cg_sdf_from_mesh(&m, &so, out, NULL, err);
    cg_mesh_free(&m);
    if (rc == CG_OK) memcpy(out->name, in->name, sizeof out->name);
    return rc;
}

cg_result cg_volume_redistance(const cg_volume *in, const cg_volume_ops_options *o, cg_volume *out, cg_error *err) {
    return cg_volume_offset(in, 0, o, out, err);
}

/* Two offsets in a row through a temporary volume. */
static cg_result twice(const cg_volume *in, double r1, double r2, const cg_volume_ops_options *o, cg_volume *out,
                       cg_error *err) {
    if (!(fabs(r1) > 0)) return cg_error_set(err, CG_ERR_INVALID, "the radius must be positive");
    /* the middle band must reach past the second offset */
    cg_volume_ops_options mid = o ? *o : (cg_volume_ops_options){0};
    double need = fabs(r2) / in->voxel + 2;
    if (mid.band < need) mid.band = fmax(need, fmax(3.0, fabs(in->background) / in->voxel));
    cg_volume t;
    cg_volume_init(&t, in->voxel, in->background, in->grid_class);
    cg_result rc = cg_volume_offset(in, r1, &mid, &t, err);
    if (rc == CG_OK) rc = cg_volume_offset(&t, r2, o, out, err);
    cg_volume_free(&t);
    return rc;
}

cg_result cg_volume_open(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out, cg_error *err) {
    return twice(in, -fabs(r), fabs(r), o, out, err);
}

cg_result cg_volume_close(const cg_volume *in, double r, const cg_volume_ops_options *o, cg_volume *out,
                          cg_error *err) {
    return twice(in, fabs(r), -fabs(r), o, out, err);
}
