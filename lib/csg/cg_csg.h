/* cg_csg.h - exact mesh booleans by winding numbers.
 *
 * The result of a boolean expression over n meshes (union, intersection,
 * difference, symmetric difference, complement, any nesting) as the
 * boundary of the region the expression defines, where "inside mesh i"
 * means a positive winding number of mesh i.  So inputs that are not
 * perfect solids (small holes, overlapping shells, self-intersections)
 * still give the answer their winding numbers define, as in Zhou,
 * Grinspun, Zorin and Jacobson, "Mesh arrangements for solid geometry"
 * (SIGGRAPH 2016).
 *
 * HOW.  (1) Every coordinate goes onto one integer lattice: the largest
 * magnitude of all inputs below 2^38 (a power-of-two scale, so a float
 * coordinate within 2^16 of the largest magnitude is kept exactly; smaller
 * ones move by less than 2^-17 float steps of the largest).  (2) Triangle
 * pairs that meet other than at a shared vertex or along a shared edge are
 * found exactly (integer orientation predicates behind a floating filter,
 * a hashed grid, both cores).  (3) Only the triangles of those pairs are
 * cut, exactly, along their intersections: transversal crossings in C
 * (csg_cut.c: named intersection points, orientations certified by an
 * error bound or computed in big integers), every set of triangles that
 * touch, overlap in a plane or share a corner through the cut hook (CGAL's
 * exact kernel through the bridge): coplanar overlaps, shared faces,
 * touching edges and points are cut like any crossing, never perturbed
 * away.
 * (4) Faces are joined into patches across edges of exactly two faces;
 * a patch crosses no surface, so one winding vector (one number per input)
 * holds on each of its sides: an exact ray with symbolic perturbation from
 * a face of the patch that was not cut gives it (integer arithmetic), the
 * rational centroid of a piece (exact) where every face was cut in C, the
 * hook's exact ray where it cut them.  (5) The faces whose two
 * sides the expression classifies differently bound the result, turned to
 * face out; coincident faces (shared by inputs) count once.  (6) The new
 * vertices are rounded to floats; the faces they touch are tested again
 * exactly against their neighbourhood, and a result whose rounding made a
 * crossing is cut once more (the boolean of the rounded result with
 * itself), a few rounds at most.
 *
 * Output: triangles, welded, outward, no two with the same corners.  Each
 * face's origin (input and face) is returned when asked; normals, uvs and
 * colours are interpolated from the source face when every input has them.
 * Faces of inputs that were not triangles are fan-split first
 * (cg_mesh_triangle_list); degenerate triangles (repeated or collinear
 * corners on the lattice) are dropped, as they bound nothing.
 *
 * Threads: cg_csg_options.threads (0 = all cores).  No global state. */
#ifndef CG_CSG_H
#define CG_CSG_H

#include <stdint.h>

#include "cg_mesh.h"
#include "cg_sdf.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the cut hook (the bridge's exact arrangement) ------------------------
 * Points are lattice integers held exactly in doubles (|x| < 2^39).  The
 * hook cuts every triangle that appears in a pair along its intersections
 * with its partners (and the triangles coplanar with it that it meets, in
 * one triangulation of their plane, so where they overlap they get the
 * same faces) and returns those pieces: corners < np are input points,
 * corners >= np new points, pts[3*(c - np)] in lattice units rounded to
 * double.  src[k] is the triangle piece k came from; a face shared by
 * several coplanar triangles comes once for each of them. */
typedef struct cg_csg_cut {
    double *pts;
    uint32_t npts;
    uint32_t *tri;
    uint32_t *src;
    uint32_t ntri;
    void *state; /* the hook's exact data, for winding */
} cg_csg_cut;

typedef struct cg_csg_hooks {
    cg_result (*cut)(const double *pts, uint32_t np, const uint32_t *tri, uint32_t nt, const uint32_t *pairs,
                     uint64_t npairs, cg_csg_cut *out, cg_error *err);
    /* The winding numbers of each label just behind (back) and in front of
     * piece k, exactly (a ray from its centroid against every triangle;
     * label[t] < nlabels is triangle t's input).  *found = 0 when no ray
     * of the few tried was clean. */
    cg_result (*winding)(const cg_csg_cut *cut, uint32_t k, const double *pts, uint32_t np, const uint32_t *tri,
                         const uint32_t *label, uint32_t nt, uint32_t nlabels, int *back, int *front, int *found,
                         cg_error *err);
    void (*free)(cg_csg_cut *cut);
} cg_csg_hooks;

typedef struct cg_csg_options {
    int threads;               /* 0 = all cores */
    const cg_csg_hooks *hooks; /* the exact kernel for touching and coplanar sets (CG_ERR_UNSUPPORTED when NULL and one is met) */
    int max_rounds;            /* re-cuts after rounding; 0 = the default 3 */
    int cut_in_hook;           /* 1: every cut through the hook (for comparison); 0: in C where certified */
    /* optional: called at each step ("pairs", "cut", "classify", "rounding"),
     * fraction < 0 (a step of unknown length), from the calling thread */
    void (*progress)(void *user, const char *what, double fraction);
    void *progress_user;
} cg_csg_options;

typedef struct cg_csg_info {
    uint32_t triangles_in;  /* of all inputs, after fan-splitting */
    uint32_t degenerate;    /* dropped: repeated or collinear corners */
    uint64_t candidates;    /* triangle pairs whose boxes overlap */
    uint64_t pairs;         /* pairs that meet beyond shared corners */
    uint32_t cut;           /* triangles cut */
    uint32_t cut_fast;      /* of them, cut in C (transversal crossings, certified) */
    uint64_t hook_pairs;    /* pairs cut by the hook (touching, coplanar, undecided) */
    uint32_t retries;       /* passes run again in the hook for a patch on cut triangles only */
    uint32_t patches;
    uint32_t hook_rays;     /* patches the hook's ray classified */
    uint32_t rounds;        /* re-cuts after rounding */
    uint64_t crossings_left; /* intersecting face pairs the rounding left (0 when clean) */
    uint32_t split;         /* vertices added where parts touch along an edge or at a point */
    /* the result, measured on its indices (split vertices stay apart):
     * every edge used once each way, one fan of faces per vertex */
    int closed, manifold;
    uint64_t boundary_edges, nonmanifold_edges, nonmanifold_vertices;
    double volume;          /* signed, divergence theorem */
    uint32_t open_inputs;   /* inputs with edges not used once each way (welded on the lattice) */
    double seconds_pairs, seconds_cut, seconds_classify, seconds_total;
} cg_csg_info;

/* The expression's program: which cg_sdf nodes a boolean may hold.  expr
 * must be finished (cg_sdf_parse does it); its externals are the inputs,
 * in cg_sdf_external order (meshes[i] is external i).  Unions,
 * intersections, differences, symmetric differences (CG_SDF_XOR when the
 * parser has it), complements and externals are allowed; anything else
 * (primitives, smooth operations, offsets, transforms) is refused with
 * CG_ERR_INVALID naming it ("use --method sdf"). */
cg_result cg_csg_check_expression(const cg_sdf *expr, cg_error *err);

/* Evaluate the expression on inside[i] (0/1 per input). */
int cg_csg_eval(const cg_sdf *expr, const uint8_t *inside);

/* The boolean: out (freed first) gets the result; origin (may be NULL)
 * receives 2 * out->nf entries, (input, source face) per face, malloc'ed,
 * the caller frees.  Errors: CG_ERR_INVALID for a bad expression or
 * count, CG_ERR_UNSUPPORTED without a cut hook, CG_ERR_NOMEM, the hook's
 * own.  info may be NULL. */
cg_result cg_csg_boolean(const cg_mesh *const *meshes, uint32_t n, const cg_sdf *expr, const cg_csg_options *o,
                         cg_mesh *out, uint32_t **origin, cg_csg_info *info, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
