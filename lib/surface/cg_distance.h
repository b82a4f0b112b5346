/* cg_distance.h - sampled distances between two surfaces: one-sided and
 * symmetric Hausdorff, mean and RMS, and the share of vertices close to the
 * other surface.
 *
 * From mesh A to mesh B: points are taken on A - `samples` points spread
 * uniformly by area (stratified along the cumulative triangle area, with a
 * fixed seed, so runs repeat exactly) plus every vertex of A used by a face
 * - and for each the exact closest point on B is found through an AABB tree
 * (cg_bvh).  Queries run on two threads.
 *
 *  - max:  largest distance over samples and vertices (vertices catch the
 *          spikes area sampling would miss);
 *  - mean, rms: over the area samples only (an unbiased estimate of the
 *          surface mean; with samples = 0, over the vertices);
 *  - vertices_within: vertices of A at distance <= `within` from B.
 * Symmetric: hausdorff = max(max_ab, max_ba); rms and mean pool both sides.
 * Relative figures divide by `diagonal`, the bounding-box diagonal of A.
 *
 * Polygons are fan-triangulated; faces with non-finite or out-of-range
 * vertices are skipped.  An empty B gives infinite distances.
 */
#ifndef CG_DISTANCE_H
#define CG_DISTANCE_H

#include "cg_bvh.h"
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Zeroed options = defaults. */
typedef struct cg_distance_options {
    uint32_t samples;     /* area samples per side; 0 = CG_DISTANCE_DEFAULT_SAMPLES */
    int no_samples;       /* vertices only */
    int no_vertices;      /* area samples only */
    uint64_t seed;        /* 0 = the fixed default seed */
    int threads;          /* 0 = 2 */
    double within;        /* vertex threshold relative to A's diagonal; 0 = 0.01 */
    int inside;           /* count the vertices beyond it that lie inside B
                             (B closed: cg_bvh_inside) in vertices_inside */
} cg_distance_options;

#define CG_DISTANCE_DEFAULT_SAMPLES 200000u

typedef struct cg_distance_side {
    double max, mean, rms;
    float max_at[3];            /* the point of the source mesh farthest from the target */
    uint64_t samples;           /* area samples measured */
    uint64_t samples_within;    /* of those, within the vertex threshold */
    uint64_t samples_inside;    /* of the others, inside the target (option inside) */
    uint32_t vertices;          /* vertices measured */
    uint32_t vertices_within;   /* of those, within the threshold */
    uint32_t vertices_inside;   /* of the others, inside the target (option inside) */
} cg_distance_side;

typedef struct cg_distance_result {
    cg_distance_side ab, ba;    /* A's points to B, B's points to A */
    double hausdorff, mean, rms;
    double diagonal;            /* bounding-box diagonal of A */
    double diagonal_union;      /* of A and B together */
    double within;              /* absolute vertex threshold used */
    double area_a, area_b;
} cg_distance_result;

/* One side over plain arrays: points of the triangles (pos, tris) measured
 * against the surface in tree b; within is absolute. */
cg_result cg_distance_one_sided(const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                                const cg_bvh *b, double within, const cg_distance_options *opt,
                                cg_distance_side *out, cg_error *err);

/* Both sides between two meshes (builds both trees). */
cg_result cg_distance_meshes(const cg_mesh *a, const cg_mesh *b, const cg_distance_options *opt,
                             cg_distance_result *out, cg_error *err);

/* Fraction of ref's vertices within the absolute distance tol of the
 * surface of m (both triangle meshes), in *fraction: the "shape kept" test
 * of repair and its benchmark.  Builds a tree over m. */
cg_result cg_distance_fraction_within(const cg_mesh *ref, const cg_mesh *m, double tol, double *fraction,
                                      cg_error *err);

/* The same, counting also the vertices of ref inside m (m a closed
 * surface): the shape test for a union, which rightly drops what lies
 * inside the solid (a handle's end inside a pot). */
cg_result cg_distance_fraction_kept(const cg_mesh *ref, const cg_mesh *m, double tol, double *fraction,
                                    cg_error *err);

/* A mesh's triangles (cg_mesh_triangle_list), 3 indices each (malloc'ed;
 * caller frees); *ntris gets the count. */
cg_result cg_distance_triangulate(const cg_mesh *m, uint32_t **tris, uint32_t *ntris, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
