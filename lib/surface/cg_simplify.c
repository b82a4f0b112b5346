/* cg_simplify.c - the public entry cg_simplify: option checks, polygon
 * triangulation and dispatch to the engines, quadric edge collapse
 * (simplify_collapse.c) and grid vertex clustering (simplify_sloppy.c),
 * plus the helpers both engines use (simplify_internal.h).  See
 * cg_simplify.h for the contract; the references
 * are Garland & Heckbert, "Surface Simplification Using Quadric Error
 * Metrics", SIGGRAPH 1997, and meshoptimizer's simplifier (pass structure,
 * sloppy clustering). */
#include "simplify_internal.h"
#include "cg_triangulate.h"
#include "cg_geom.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

/* ---- input preparation ---------------------------------------------------- */
/* Triangulate polygons into t with the library's one triangulation
 * (cg_triangulate.h; attributes shared: they are per vertex). */
static cg_result triangulate(const cg_mesh *m, cg_mesh *t, cg_error *err) {
    cg_result r = cg_mesh_triangulate(m, t, NULL, err);
    if (r == CG_ERR_NOMEM) return cg_error_set(err, r, "simplify: out of memory triangulating");
    return r;
}

/* ---- helpers both engines use (simplify_internal.h) ------------------------ */
double simplify_bbox_diag(const cg_mesh *m, double center[3]) {
    float lo[3], hi[3];
    cg_bbox(m->pos, m->nv, lo, hi);
    double d = 0;
    for (int i = 0; i < 3; i++) {
        center[i] = 0.5 * ((double)lo[i] + hi[i]);
        d += ((double)hi[i] - lo[i]) * ((double)hi[i] - lo[i]);
    }
    return sqrt(d);
}

/* Copy the names and labels of src's face sf to face df of out. */
cg_result simplify_copy_tables(const cg_mesh *src, cg_mesh *out, cg_error *err) {
    for (uint32_t i = 0; i < src->ngroup_names; i++)
        if (cg_names_intern(&out->group_names, &out->ngroup_names, src->group_names[i],
                            strlen(src->group_names[i])) == UINT32_MAX)
            return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory");
    for (uint32_t i = 0; i < src->nmaterial_names; i++)
        if (cg_names_intern(&out->material_names, &out->nmaterial_names, src->material_names[i],
                            strlen(src->material_names[i])) == UINT32_MAX)
            return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory");
    if (src->mtllib && !(out->mtllib = strdup(src->mtllib)))
        return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory");
    return CG_OK;
}

unsigned simplify_attr_flags(const cg_mesh *m) {
    return (m->nrm ? CG_ATTR_NORMAL : 0) | (m->uv ? CG_ATTR_UV : 0) | (m->col ? CG_ATTR_COLOR : 0);
}

/* Fill st (when given) at the end of any engine (sloppy: no collapses, no passes). */
void simplify_collapse_stats(cg_simplify_stats *st, const cg_mesh *out, uint32_t target, double max_cost, double diag,
                             uint32_t collapses, uint32_t passes) {
    if (!st) return;
    st->faces_out = out->nf;
    st->vertices_out = out->nv;
    st->target_faces = target;
    st->error = diag > 0 ? sqrt(max_cost) / diag : 0;
    st->diagonal = diag;
    st->collapses = collapses;
    st->passes = passes;
}

uint32_t simplify_face_target(const cg_simplify_options *o, uint32_t nf) {
    if (o->target_faces) return o->target_faces < nf ? o->target_faces : nf;
    if (o->ratio > 0 && o->ratio < 1) return (uint32_t)floor(o->ratio * nf + 0.5);
    return o->max_error > 0 ? 0 : nf;
}

/* ---- entry point ---------------------------------------------------------- */
cg_result cg_simplify(const cg_mesh *in, cg_mesh *out, const cg_simplify_options *opt,
                      cg_simplify_stats *stats, cg_error *err) {
    cg_simplify_options o;
    if (opt) o = *opt;
    else memset(&o, 0, sizeof o);
    if (!(o.ratio >= 0 && o.ratio <= 1) || !(o.max_error >= 0) || !isfinite(o.max_error))
        return cg_error_set(err, CG_ERR_INVALID, "simplify: ratio must be in [0,1] and error >= 0");
    if (stats) memset(stats, 0, sizeof *stats);
    cg_result r = cg_mesh_validate(in, err);
    if (r) return r;
    cg_mesh tri, res;
    cg_mesh_init(&tri);
    cg_mesh_init(&res);
    const cg_mesh *m = in;
    if (in->offsets) {
        r = triangulate(in, &tri, err);
        if (r) return r;
        m = &tri;
    }
    if (stats) stats->faces_in = m->nf;
    if (m->nf == 0) {
        r = cg_mesh_copy(&res, m, err);
    } else if (o.flags & CG_SIMPLIFY_SLOPPY) {
        r = simplify_sloppy(m, &res, &o, stats, err);
    } else {
        int used = 0;
        r = simplify_lean(m, &res, &o, stats, &used, err);
        if (!r && !used) r = simplify_collapse(m, &res, &o, stats, err);
    }
    cg_mesh_free(&tri);
    if (r) { cg_mesh_free(&res); return r; }
    cg_mesh_move(out, &res);
    return CG_OK;
}
