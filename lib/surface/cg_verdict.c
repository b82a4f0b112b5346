/* cg_verdict.c - the repair verdict (see cg_verdict.h). */
#include "cg_verdict.h"
#include "cg_bvh.h"
#include "cg_distance.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

cg_verdict cg_verdict_of(const cg_verdict_facts *f) {
    const cg_report *r = f->after;
    if (!r || r->faces == 0) return CG_VERDICT_EMPTY;
    if (!r->closed) return CG_VERDICT_OPEN;
    if (!r->manifold) return CG_VERDICT_NONMANIFOLD;
    if (!r->oriented) return CG_VERDICT_NOT_ORIENTED;
    if (r->degenerate_faces) return CG_VERDICT_DEGENERATE;
    if (!(r->volume > 0)) return CG_VERDICT_INWARD;
    if (!f->selfint_checked) return CG_VERDICT_UNCHECKED;
    if (f->selfint_left) return CG_VERDICT_SELF_INTERSECTING;
    if (f->shape_kept >= 0 && f->shape_kept < 0.99) return CG_VERDICT_SHAPE_LOST;
    return CG_VERDICT_OK;
}

const char *cg_verdict_word(cg_verdict v) {
    static const char *const words[] = {"ok",       "empty",  "open",      "non-manifold",      "not-oriented",
                                        "degenerate", "inward", "unchecked", "self-intersecting", "shape-lost"};
    return (unsigned)v < sizeof words / sizeof words[0] ? words[v] : "unknown";
}

double cg_verdict_shape_kept(const cg_mesh *input, const cg_mesh *result) {
    uint32_t *ta = NULL, *tb = NULL, na = 0, nb = 0, k = 0;
    cg_error err;
    double kept = -1;
    if (cg_distance_triangulate(input, &ta, &na, &err) != CG_OK) return -1;
    /* the faces repair drops for their NaN/Inf corners are not shape to keep */
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t t = 0; t < na; t++) {
        int finite = 1;
        for (int c = 0; c < 9; c++) finite &= isfinite(input->pos[3 * ta[3 * t + c / 3] + c % 3]);
        if (!finite) continue;
        for (int c = 0; c < 9; c++) {
            float x = input->pos[3 * ta[3 * t + c / 3] + c % 3];
            if (x < lo[c % 3]) lo[c % 3] = x;
            if (x > hi[c % 3]) hi[c % 3] = x;
        }
        memmove(ta + 3 * k++, ta + 3 * t, 3 * sizeof *ta);
    }
    cg_bvh b;
    if (k && result->nf && cg_distance_triangulate(result, &tb, &nb, &err) == CG_OK &&
        cg_bvh_build(&b, result->pos, result->nv, tb, nb, NULL, &err) == CG_OK) {
        double d2 = 0;
        for (int c = 0; c < 3; c++) d2 += ((double)hi[c] - lo[c]) * ((double)hi[c] - lo[c]);
        cg_distance_options dop = {.no_samples = 1, .inside = 1};
        cg_distance_side sd;
        memset(&sd, 0, sizeof sd);
        if (cg_distance_one_sided(input->pos, input->nv, ta, k, &b, 0.01 * sqrt(d2), &dop, &sd, &err) == CG_OK &&
            sd.vertices)
            kept = (double)(sd.vertices_within + sd.vertices_inside) / sd.vertices;
        cg_bvh_free(&b);
    }
    free(ta);
    free(tb);
    return kept;
}
