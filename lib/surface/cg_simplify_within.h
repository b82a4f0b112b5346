/* cg_simplify_within.h - simplification bounded by the real distance.
 *
 * cg_simplify's max_error bounds a quadric error (an RMS distance to merged
 * planes), which is a few times below the Hausdorff distance a user
 * measures.  cg_simplify_within gives the promise users mean: the result's
 * two-sided Hausdorff distance to the input, as cg_distance_meshes samples
 * it (every vertex and CG_DISTANCE_DEFAULT_SAMPLES area samples each way:
 * what cg-distance prints), is at most max_distance (a fraction of the
 * input's bounding-box diagonal).
 *
 * How: simplify with a quadric limit, measure, and search the limit:
 * shrink it by the measured overshoot until a result passes, then bisect
 * (geometrically) between the best pass and the nearest failure to keep as
 * few faces as the bound allows, in at most CG_SIMPLIFY_WITHIN_TRIES
 * simplifications.  Only a measured result is returned, and only when it
 * passes; when even the smallest limit tried fails (a mesh whose every
 * collapse moves it farther), out is a copy of in (distance 0).
 *
 * Preconditions: in has triangles (cg_simplify's); opt->max_error is
 * ignored (the search sets it); a face target in opt still applies (the
 * result meets the distance bound and has no fewer faces than the target).
 */
#ifndef CG_SIMPLIFY_WITHIN_H
#define CG_SIMPLIFY_WITHIN_H
#include "cg_simplify.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_SIMPLIFY_WITHIN_TRIES 8

typedef struct cg_simplify_within_stats {
    double distance;    /* measured Hausdorff distance of out, fraction of the diagonal */
    double quadric;     /* the quadric limit that gave out */
    unsigned tries;     /* simplifications run */
} cg_simplify_within_stats;

cg_result cg_simplify_within(const cg_mesh *in, cg_mesh *out, const cg_simplify_options *opt, double max_distance,
                             cg_simplify_stats *st, cg_simplify_within_stats *ws, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
