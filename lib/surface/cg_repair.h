/* cg_repair.h - turn a broken mesh into a consistently oriented 2-manifold,
 * closed wherever the input describes a solid, and say what changed.
 *
 * cg_repair runs these steps in this order (each can be switched off; a
 * zeroed cg_repair_options runs them all with measured defaults):
 *   triangulate   polygons -> triangles (cg_triangulate.h: the library's
 *                 one ear clipping, n-2 triangles per polygon, strips across
 *                 big convex ones); faces with NaN/Inf corners dropped
 *   weld          exact: merge vertices with bit-identical position AND
 *                 attributes (seams stay split); tolerance: boundary vertices
 *                 closer than weld_tol * bbox diagonal snap onto one
 *                 representative position (bit-identical afterwards)
 *   degenerate    repeated-index faces dropped; zero-area faces collapsed:
 *                 needles (two corners almost together) by collapsing the
 *                 shortest edge, caps (a corner on the opposite edge) by
 *                 flipping that long edge, so no hole is left behind
 *   duplicates    faces on the same three positions: an opposite-oriented
 *                 pair touching other faces is an internal membrane (both
 *                 removed); otherwise one copy is kept
 *   unreferenced  vertices used by no face removed
 *   orient        per edge-connected component, BFS across 2-face edges
 *                 flipping neighbours (the majority orientation wins)
 *   split         non-manifold edges and vertices cut (cg_he_build with
 *                 split_nonmanifold); the copies are moved a hair (1e-3 of
 *                 their ring) into their own fan so that positions, which
 *                 define topology everywhere in cg, are no longer shared
 *   small         components below min_component_faces / area / volume
 *                 fraction removed (keep_largest: all but the largest)
 *   outward       closed (and nearly closed) components with negative signed
 *                 volume about their centroid flipped
 *   fill          cg_fill_holes (or opt->fill_hook) on holes of at most
 *                 max_hole_edges edges (cg_fill_holes leaves the outside
 *                 of a flat sheet open: its patch would double the sheet)
 *   selfint       opt->selfint hooks (the CGAL bridge): count; then, with
 *                 the pairs hook, these tries, the first clean one kept:
 *                 (3) the union of the shells in pairs by winding numbers
 *                 (refine hook: cg_cgal_winding_union, exact), cleaned up
 *                 again, the few pairs rounding it to floats leaves cut
 *                 out or united again; (0) cut out the faces of pairs
 *                 within a shell and refill (cg_fill_holes), unite the
 *                 overlapping shells (unite hook), cut and refill what is
 *                 left; (1) drop components stuck into larger ones, then
 *                 cut; (2) cut only.  A cut is a greedy cover of the
 *                 pairs, then all their faces, then growing vertex rings;
 *                 at most 7 rounds, a tenth of the faces and 10 s.  Clean
 *                 = no pair left, closed / manifold / oriented where it
 *                 was, 95% of the area (a union: 90%) and 99% of the
 *                 vertices within 1% of the diagonal kept.  When none is
 *                 clean, a union is kept if its surface lies on the
 *                 input's and 99% of the input's vertices are near it or
 *                 inside it (a union drops the shells' inner parts).  Else
 *                 resolve (meshes up to 100k faces and 1000 pairs).
 *                 A try the budget stops or skips is said in the step's
 *                 detail (and step.budget_hit).
 *   retry         (cg_repair) when the filled mesh keeps pairs the tries
 *                 could not remove, the whole pipeline once more with the
 *                 filling left to the cut and refill, within 0.5-2 s for
 *                 its tries (a quarter of the first run), strictly: no
 *                 union that would take longer (0.2 ms a pair), no extra
 *                 time for the cut after a union.  Kept when clean and no
 *                 worse; either way the fill step's detail says so, with
 *                 its time (log.retried, retry_kept, retry_seconds,
 *                 retry_budget_hit)
 * Topology is judged on positions welded when exactly equal, as cg_report
 * does; attributes follow the vertices, so uvs/normals/colours, groups and
 * materials survive on every kept face.  The output is all triangles.
 * Cost: linear passes plus hashing; hole filling and self-intersections are
 * whatever the filler / hooks cost.
 */
#ifndef CG_REPAIR_H
#define CG_REPAIR_H

#include "cg_holefill.h"
#include "cg_mesh.h"
#include "cg_report.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_selfint_hooks {
    /* count intersecting face pairs of a triangle mesh */
    cg_result (*count)(const cg_mesh *m, uint64_t *pairs, cg_error *err);
    /* resolve them in place (removal); pairs_after = what is left */
    cg_result (*resolve)(cg_mesh *m, uint64_t *pairs_after, cg_error *err);
    /* optional: the intersecting face pairs (pairs->idx holds 2*pairs->n
     * face indices, malloc'ed, the caller frees).  When given, cg_repair
     * first cuts out the faces of the pairs plus a ring around them (whole
     * components stuck into larger ones) and refills with the hole filler,
     * a few rounds with a wider ring; kept only when no pair is left and the
     * result is closed/manifold where the input was, with the area and 99.5%
     * of the vertices within 0.5% of the diagonal kept; otherwise resolve. */
    cg_result (*pairs)(const cg_mesh *m, cg_index_list *pairs, cg_error *err);
    /* optional: replace overlapping closed components of a manifold mesh by
     * their union, in place, positions only (*merged = unions made).  Tried
     * first on the components involved in intersecting pairs. */
    cg_result (*unite)(cg_mesh *m, uint32_t *merged, cg_error *err);
    /* optional: replace the closed components of a manifold mesh by the
     * boundary of their union, self-crossings resolved, in place, positions
     * only; all or nothing (*refined = 0: m untouched).  Tried first, on
     * the components in any pair. */
    cg_result (*refine)(cg_mesh *m, uint32_t *refined, cg_error *err);
} cg_selfint_hooks;

/* Alternative hole filler (e.g. the CGAL bridge's cg_cgal_fill_holes). */
typedef cg_result (*cg_fill_hook)(cg_mesh *m, uint32_t max_hole_edges, cg_fill_stats *st, cg_error *err);

#define CG_REPAIR_DEFAULT_WELD_TOL 1e-5 /* of the bbox diagonal, boundary vertices only */

typedef struct cg_repair_options { /* zeroed = defaults */
    int no_weld;            /* no exact attribute-aware weld */
    int no_weld_tol;        /* no tolerance weld */
    double weld_tol;        /* fraction of the bbox diagonal; 0 = default */
    int no_degenerate;
    int no_duplicates;
    int no_unreferenced;
    int no_orient;          /* neither consistent nor outward orientation */
    int no_outward;
    int no_split;
    int no_fill;
    uint32_t max_hole_edges;      /* 0 = no limit */
    int no_small;                 /* keep every component */
    uint32_t min_component_faces; /* 0 = default (components of < 4 faces that are open) */
    double min_component_area;    /* fraction of the total area; 0 = none */
    double min_component_volume;  /* fraction of the total |volume|; 0 = none */
    int keep_largest;             /* keep only the component with the most area */
    int no_selfint;
    const cg_selfint_hooks *selfint; /* NULL = step skipped */
    cg_fill_hook fill_hook;          /* NULL = cg_fill_holes */
    int no_report;                   /* skip the before/after cg_report */
    /* Called as each step starts, with its name ("weld", "fill", ...), from
     * the calling thread; NULL = none.  For progress lines. */
    void (*progress)(void *user, const char *step);
    void *progress_user;
} cg_repair_options;

enum {
    CG_STEP_TRIANGULATE, CG_STEP_WELD, CG_STEP_WELD_TOL, CG_STEP_DEGENERATE, CG_STEP_DUPLICATES,
    CG_STEP_UNREFERENCED, CG_STEP_ORIENT, CG_STEP_SPLIT, CG_STEP_SMALL, CG_STEP_OUTWARD,
    CG_STEP_FILL, CG_STEP_SELFINT, CG_REPAIR_NSTEPS
};

typedef struct cg_repair_step {
    const char *name;  /* "weld", "fill", ... */
    int ran;           /* 0 when switched off or not applicable */
    uint64_t changed;  /* main count: vertices welded, faces removed, ... */
    double seconds;
    int budget_hit;    /* the step stopped (or skipped a try) at its time budget; the detail says so */
    char detail[160];  /* one line: what the count means and the secondary counts */
} cg_repair_step;

typedef struct cg_repair_log {
    cg_repair_step step[CG_REPAIR_NSTEPS];
    /* the main figures, also in step[] */
    uint32_t polygons_triangulated, nonfinite_faces_removed;
    uint32_t vertices_welded, vertices_welded_tol;
    double weld_tol_abs;                  /* tolerance used, in model units */
    uint32_t degenerate_removed, needles_collapsed, caps_flipped;
    uint32_t duplicate_faces_removed, membrane_faces_removed;
    uint32_t unreferenced_removed;
    uint32_t faces_flipped, components_flipped_outward;
    uint32_t split_vertices, split_edges;
    uint32_t split_faces_removed;         /* faces left on an edge the split could not cut */
    uint32_t components_removed, component_faces_removed;
    cg_fill_stats fill;
    int selfint_checked;
    uint64_t selfint_before, selfint_after;
    double area_before, area_after;       /* area_after / area_before = kept */
    double seconds;                       /* the whole repair, retry included */
    /* cg_repair's retry (see there): run, kept, its seconds, and whether it
     * stopped at its time budget (also in the fill step's detail) */
    int retried, retry_kept, retry_budget_hit;
    double retry_seconds;
    int have_reports;
    cg_report before, after;              /* cg_report_compute on input and output */
} cg_repair_log;

/* Repair m in place.  opt and log may be NULL.  Fails only on out of memory
 * or invalid input (CG_ERR_INVALID with a message); a filler or hook error
 * is noted in the step's detail and the pipeline goes on.  Release the
 * reports with cg_repair_log_free. */
cg_result cg_repair(cg_mesh *m, const cg_repair_options *opt, cg_repair_log *log, cg_error *err);
void cg_repair_log_free(cg_repair_log *log);

/* Single steps, for callers that need only one (all work on triangles;
 * cg_repair_triangulate makes them).  Each returns what it changed. */
cg_result cg_repair_triangulate(cg_mesh *m, uint32_t *polygons, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
