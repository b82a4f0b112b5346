/* cg_simplify_within.c - simplification bounded by the measured Hausdorff
 * distance (see cg_simplify_within.h). */
#include "cg_simplify_within.h"
#include "cg_distance.h"

#include <math.h>
#include <string.h>

/* The two-sided sampled Hausdorff distance, relative to in's diagonal;
 * INFINITY when it cannot be measured. */
static double measure(const cg_mesh *in, const cg_mesh *m, cg_error *err) {
    cg_distance_options dop;
    memset(&dop, 0, sizeof dop);
    cg_distance_result r;
    if (cg_distance_meshes(in, m, &dop, &r, err) != CG_OK) return INFINITY;
    if (!(r.diagonal > 0)) return r.hausdorff > 0 ? INFINITY : 0;
    return r.hausdorff / r.diagonal;
}

cg_result cg_simplify_within(const cg_mesh *in, cg_mesh *out, const cg_simplify_options *opt, double max_distance,
                             cg_simplify_stats *st, cg_simplify_within_stats *ws, cg_error *err) {
    if (!(max_distance > 0) || !isfinite(max_distance))
        return cg_error_set(err, CG_ERR_INVALID, "simplify: the distance bound must be positive, got %g",
                            max_distance);
    cg_simplify_options o;
    if (opt) o = *opt;
    else memset(&o, 0, sizeof o);
    cg_simplify_within_stats w = {0, 0, 0};
    cg_simplify_stats best_st, cst;
    memset(&best_st, 0, sizeof best_st);
    cg_mesh best, cand;
    cg_mesh_init(&best);
    cg_mesh_init(&cand);
    int have = 0;
    cg_result rc = CG_OK;
    /* the quadric error runs 2-4 times below the Hausdorff distance: start
     * a third of the way, then search between the best pass (lo) and the
     * nearest failure (hi) */
    double q = max_distance / 3, lo = 0, hi = INFINITY;
    while (w.tries < CG_SIMPLIFY_WITHIN_TRIES) {
        o.max_error = q;
        if ((rc = cg_simplify(in, &cand, &o, &cst, err)) != CG_OK) break;
        w.tries++;
        double d = measure(in, &cand, err);
        int pass = d <= max_distance;
        if (pass && (!have || cand.nf < best.nf)) {
            cg_mesh_free(&best);
            cg_mesh_move(&best, &cand);
            best_st = cst;
            w.distance = d;
            w.quadric = q;
            have = 1;
        }
        cg_mesh_free(&cand);
        if (pass) lo = q > lo ? q : lo;
        else hi = q < hi ? q : hi;
        /* a pass at the face target cannot be beaten */
        if (pass && (o.ratio > 0 || o.target_faces) && cst.faces_out <= cst.target_faces) break;
        if (isinf(hi)) q *= d > 0 ? fmin(4.0, fmax(1.25, 0.9 * max_distance / d)) : 4.0;
        else if (lo == 0) q *= fmax(0.2, fmin(0.8, 0.9 * max_distance / d));
        else if (hi / lo < 1.2) break;
        else q = sqrt(lo * hi);
    }
    if (rc == CG_OK && !have) { /* nothing passed: the input itself is within any bound */
        rc = cg_mesh_copy(&best, in, err);
        best_st.faces_in = best_st.faces_out = in->nf;
        best_st.vertices_out = in->nv;
        w.distance = w.quadric = 0;
    }
    if (rc != CG_OK) {
        cg_mesh_free(&best);
        return rc;
    }
    *out = best; /* overwritten, as cg_simplify does */
    if (st) *st = best_st;
    if (ws) *ws = w;
    return CG_OK;
}
