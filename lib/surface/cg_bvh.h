/* cg_bvh.h - one axis-aligned bounding-box tree over the triangles of a mesh.
 *
 * Built once (binned SAH over triangle centroids, O(n log n), the two top
 * subtrees on two threads), then queried read-only from any number of
 * threads: closest point (with face and barycentrics), ray cast (first or
 * any hit), enumeration of triangle pairs whose boxes overlap (the broad
 * phase of self-intersection tests) and a generic box traversal for
 * frustum or box culling.
 *
 * LAYOUT.  nodes[] is one flat array, nodes[0] the root.  An inner node has
 * count == 0 and its children at first and first + 1; a leaf holds the
 * triangles tri_index[first .. first + count - 1] (input triangle ids).
 * Node bounds are public so a renderer can cull with its own code.
 *
 * INPUT.  Plain arrays: pos (3 floats per vertex) and tris (3 indices per
 * triangle).  Triangles with a vertex index out of range or a non-finite
 * coordinate are left out of the tree (they are no surface); degenerate
 * (zero-area) triangles stay in and behave as segments or points.  The tree
 * copies the coordinates it needs, so pos may be freed after the build.
 * cg_bvh_build_mesh fan-triangulates polygons (c0, ci, ci+1) and records the
 * source face of every triangle.
 *
 * Distances are computed in double from float coordinates.
 */
#ifndef CG_BVH_H
#define CG_BVH_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_bvh_node {
    float min[3], max[3];
    uint32_t first;   /* inner: left child (right = first + 1); leaf: first slot */
    uint32_t count;   /* triangles in the leaf; 0 for an inner node */
} cg_bvh_node;

typedef struct cg_bvh {
    uint32_t nnodes;
    cg_bvh_node *nodes;
    uint32_t ntris;        /* triangles given to the build (ids are < ntris) */
    uint32_t nslots;       /* triangles in the tree (finite, in range) */
    uint32_t *tri_index;   /* slot -> input triangle id, in leaf order */
    float *tri_pos;        /* 9 floats per slot: the triangle's corners */
    uint32_t *slot_of;     /* triangle id -> slot, UINT32_MAX when left out */
    uint32_t *face_of;     /* triangle id -> source face (mesh build), else NULL */
    uint32_t depth;        /* levels of the tree (root alone = 1) */
} cg_bvh;

/* Zeroed options = defaults. */
typedef struct cg_bvh_options {
    uint32_t leaf_size;    /* max triangles per leaf, 0 = 4 */
    int median_split;      /* split at the median centroid of the longest axis instead of SAH */
    int threads;           /* 0 = 2 (the two top subtrees in parallel); 1 = no threads */
} cg_bvh_options;

cg_result cg_bvh_build(cg_bvh *b, const float *pos, uint32_t nv, const uint32_t *tris,
                       uint32_t ntris, const cg_bvh_options *opt, cg_error *err);
/* Triangulates every face of m (cg_mesh_triangle_list); triangle ids then
 * number those triangles in face order and face_of maps them to faces. */
cg_result cg_bvh_build_mesh(cg_bvh *b, const cg_mesh *m, const cg_bvh_options *opt, cg_error *err);
void cg_bvh_free(cg_bvh *b);

typedef struct cg_bvh_hit {
    uint32_t tri;      /* input triangle id; UINT32_MAX when nothing was found */
    uint32_t face;     /* source face (face_of[tri]) or tri when built from arrays */
    float point[3];    /* the closest point / the hit point */
    float bary[3];     /* weights of the triangle's corners 0, 1, 2 (sum 1) */
    double dist2;      /* closest point: squared distance */
    double t;          /* ray cast: parameter along dir (point = org + t dir) */
} cg_bvh_hit;

/* Closest point on the mesh to p, searched within max_dist (INFINITY = no
 * limit).  Branch and bound over the tree, nearer child first, pruning every
 * box farther than the best triangle so far.  Returns 1 when found (hit
 * filled), 0 when the tree is empty or nothing lies within max_dist. */
int cg_bvh_closest_point(const cg_bvh *b, const float p[3], double max_dist, cg_bvh_hit *hit);
/* Same, starting from triangle hint (an id from an earlier hit, e.g. the
 * previous query point's): coherent query streams prune far faster.
 * UINT32_MAX = no hint. */
int cg_bvh_closest_point_hint(const cg_bvh *b, const float p[3], double max_dist, uint32_t hint,
                              cg_bvh_hit *hit);

enum { CG_RAY_FIRST = 0, CG_RAY_ANY = 1 };
/* Ray org + t dir, t in [tmin, tmax] (dir need not be unit; t is in its
 * units).  Both sides of a triangle are hit.  mode CG_RAY_FIRST finds the
 * nearest hit, CG_RAY_ANY stops at the first one found (occlusion).
 * Returns 1 on a hit. */
int cg_bvh_raycast(const cg_bvh *b, const float org[3], const float dir[3], double tmin,
                   double tmax, int mode, cg_bvh_hit *hit);

/* Is p inside the closed surface in the tree: the parity of the crossings
 * of three skew rays from p, by majority.  Orientation does not matter;
 * meaningful only when the triangles bound a volume (closed, no
 * self-intersections). */
int cg_bvh_inside(const cg_bvh *b, const float p[3]);

/* Does any triangle's bounding box overlap the box [min, max]? */
int cg_bvh_box_overlaps(const cg_bvh *b, const float min[3], const float max[3]);

/* Called for each pair; return nonzero to stop the enumeration. */
typedef int (*cg_bvh_pair_fn)(uint32_t tri_a, uint32_t tri_b, void *user);
/* Every pair of triangles whose bounding boxes, grown by eps on each side,
 * overlap: between a and b, or within a when b is NULL or b == a (then each
 * unordered pair once, tri_a < tri_b, and no triangle with itself).
 * Triangles sharing a vertex are included (the caller's narrow phase decides).
 * *npairs (may be NULL) gets the number of pairs reported.  Fails only on
 * out of memory (the pairs reported so far stand). */
cg_result cg_bvh_overlap_pairs(const cg_bvh *a, const cg_bvh *b, float eps, cg_bvh_pair_fn fn,
                               void *user, uint64_t *npairs, cg_error *err);

/* Generic culling traversal.  test(min, max) says what to do with a node's
 * box: CG_CULL_OUT skips it, CG_CULL_PARTIAL descends, CG_CULL_IN takes the
 * whole subtree without more tests.  leaf() receives the triangle ids of
 * each accepted leaf.  test may be NULL (everything). */
enum { CG_CULL_OUT = 0, CG_CULL_PARTIAL = 1, CG_CULL_IN = 2 };
typedef int (*cg_bvh_test_fn)(const float min[3], const float max[3], void *user);
typedef void (*cg_bvh_leaf_fn)(const uint32_t *tris, uint32_t n, void *user);
void cg_bvh_traverse(const cg_bvh *b, cg_bvh_test_fn test, cg_bvh_leaf_fn leaf, void *user);
/* Box test for a frustum given as planes (a, b, c, d) with inside where
 * a x + b y + c z + d >= 0.  user points to a cg_bvh_frustum, or to a struct
 * whose first member is one (so the leaf callback can find its own data). */
typedef struct cg_bvh_frustum {
    float planes[6][4];
    int nplanes;
} cg_bvh_frustum;
int cg_bvh_frustum_test(const float min[3], const float max[3], void *frustum);

/* Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
 * Detection 5.1.5), in double; bary gets the weights of a, b, c.  Returns
 * the squared distance.  Exposed for tests and narrow phases. */
double cg_closest_point_triangle(const double p[3], const double a[3], const double b[3],
                                 const double c[3], double out[3], double bary[3]);

#ifdef __cplusplus
}
#endif
#endif
