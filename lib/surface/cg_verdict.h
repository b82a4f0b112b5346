/* cg_verdict.h - what "ok" means for a repaired solid, in one place.
 *
 * A repair result is "ok" only when every one of these holds, checked in
 * this order; the first that fails names the verdict:
 *   empty            it has at least one face
 *   open             no boundary edge, no non-manifold edge (cg_report.closed)
 *   non-manifold     no non-manifold edge or vertex
 *   not-oriented     no orientation conflict
 *   degenerate       no zero-area face
 *   inward           signed volume > 0
 *   unchecked        self-intersections were counted by an exact test
 *                    (the CGAL bridge; without it nothing can be promised)
 *   self-intersecting  that count is 0
 *   shape-lost       >= 99% of the input's vertices lie within 1% of the
 *                    input's bounding-box diagonal from the result or inside
 *                    it (cg_distance_fraction_kept; a union rightly drops
 *                    what is inside the solid), as tests/bench/repair_judge
 * cg-repair prints the word, puts it in its JSON as "result", and exits 1
 * under --closed unless it is "ok". */
#ifndef CG_VERDICT_H
#define CG_VERDICT_H
#include "cg_mesh.h"
#include "cg_report.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_verdict {
    CG_VERDICT_OK,
    CG_VERDICT_EMPTY,
    CG_VERDICT_OPEN,
    CG_VERDICT_NONMANIFOLD,
    CG_VERDICT_NOT_ORIENTED,
    CG_VERDICT_DEGENERATE,
    CG_VERDICT_INWARD,
    CG_VERDICT_UNCHECKED,
    CG_VERDICT_SELF_INTERSECTING,
    CG_VERDICT_SHAPE_LOST
} cg_verdict;

/* The facts a verdict is made of.  shape_kept < 0 = not measured (then the
 * shape rule is not applied: callers that have the input measure it with
 * cg_verdict_shape_kept). */
typedef struct cg_verdict_facts {
    const cg_report *after;   /* cg_report_compute of the result */
    int selfint_checked;      /* an exact self-intersection count ran on the result */
    uint64_t selfint_left;    /* and found this many pairs */
    double shape_kept;        /* fraction of input vertices kept (see above) */
} cg_verdict_facts;

cg_verdict cg_verdict_of(const cg_verdict_facts *f);
/* "ok", "open", ... as in the list above. */
const char *cg_verdict_word(cg_verdict v);
/* The shape rule's fraction: input's vertices within 1% of its diagonal
 * from result, or inside it.  -1 on failure (out of memory) or an empty
 * input. */
double cg_verdict_shape_kept(const cg_mesh *input, const cg_mesh *result);

#ifdef __cplusplus
}
#endif
#endif
