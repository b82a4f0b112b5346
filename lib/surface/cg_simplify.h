/* cg_simplify.h - mesh simplification: quadric edge collapse and vertex
 * clustering.
 *
 * cg_simplify (default): Garland & Heckbert 1997 quadric error metrics
 * with optimal vertex placement (the 3x3 quadric system; endpoints or the
 * midpoint when it is ill-conditioned).  Collapses run in passes (as
 * meshoptimizer does): every pass prices all edges, sorts them and
 * collapses the cheapest independent ones, so no priority queue is kept.
 * With two threads (the default) each pass's collapses are shared by a
 * plane splitting the vertices in halves: each thread takes the collapses
 * on its side, the few near the plane follow serially, so one thread and
 * two give slightly different (equally good) results.
 * Each collapse is checked by the link condition, so a manifold input
 * stays manifold; a collapse that would flip or fold a face (normal
 * turning by more than 60 degrees) or make one degenerate is refused.
 * Boundaries get edge-plane quadrics (or are locked with lock_boundary).
 * Attribute seams (split vertices, see cg_mesh.h) are kept: a seam vertex
 * only collapses along the seam, onto the next seam vertex, so both sides
 * stay stitched; uvs, normals and colours are interpolated at the new
 * position.  Attribute differences across an edge add to its cost
 * (attribute_weight).  Triangles only: polygons are fan-triangulated
 * first.  Meshes that are manifold once welded run on a lean triangle
 * array with a vertex -> triangle adjacency; others go through cg_he,
 * which cuts the non-manifold edges and vertices (cg_he split_nonmanifold)
 * and locks the cut vertices (same rules, slower).
 *
 * CG_SIMPLIFY_SLOPPY: vertex clustering on a uniform grid (Rossignac &
 * Borrel 1993; meshopt_simplifySloppy), the grid found by interpolation search on
 * the face target, one quadric-optimal vertex per cell.  Much faster, no
 * manifold guarantee, attributes of one vertex per cell, seams not kept.
 *
 * Errors are fractions of the bounding-box diagonal.  Collapses are
 * ordered by the plain quadric sum (one plane per face, as Garland-
 * Heckbert, of weight 1, or sqrt(area / mean area) for faces larger than
 * the mean: full area weights let thin spikes go cheaply).  The error
 * reported (and limited by max_error) is the square root of the worst
 * collapse's quadric error divided by its plane weight, i.e. an RMS
 * distance to the merged planes; the Hausdorff distance to the input is
 * typically a few times larger.
 */
#ifndef CG_SIMPLIFY_H
#define CG_SIMPLIFY_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    CG_SIMPLIFY_SLOPPY = 1,        /* vertex clustering instead of edge collapse */
    CG_SIMPLIFY_LOCK_BOUNDARY = 2  /* boundary vertices never move or go */
};

/* Zeroed options mean: no face target (ratio 1), no error limit, defaults. */
typedef struct cg_simplify_options {
    double ratio;             /* target faces = ratio * triangles (0 = not set) */
    uint32_t target_faces;    /* absolute face target (0 = not set); wins over ratio */
    double max_error;         /* stop before exceeding this error (0 = no limit) */
    unsigned flags;           /* CG_SIMPLIFY_* */
    double attribute_weight;  /* weight of uv/normal/colour differences; < 0 = 0, 0 = default 0.01 */
    double boundary_weight;   /* weight of boundary and seam edge quadrics (0 = default 4) */
    int threads;              /* 0 = 2 */
    /* Called now and then with the fraction of the work done (may be NULL). */
    void (*progress)(void *user, double done);
    void *progress_user;
} cg_simplify_options;

typedef struct cg_simplify_stats {
    uint32_t faces_in;        /* triangles of the input */
    uint32_t faces_out, vertices_out;
    uint32_t target_faces;    /* what the options asked for */
    double error;             /* achieved error, fraction of the bbox diagonal */
    double diagonal;          /* bounding-box diagonal used */
    uint32_t collapses, passes;
    uint32_t grid;            /* sloppy: cells along the longest axis */
} cg_simplify_stats;

/* Simplify in into out (out is overwritten; in is not changed).  stats may
 * be NULL.  out keeps in's attributes, groups and materials.  Fails with
 * CG_ERR_NOMEM, or CG_ERR_INVALID on bad options. */
cg_result cg_simplify(const cg_mesh *in, cg_mesh *out, const cg_simplify_options *opt,
                      cg_simplify_stats *stats, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
