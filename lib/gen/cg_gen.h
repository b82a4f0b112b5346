/* cg_gen.h - surfaces and curves from their parametric definitions,
 * tessellated to a chord tolerance or a fixed resolution (cg-gen).
 *
 * SHAPES.  The seed's surface models: spheres (UV: a half circle revolved;
 * icosphere: the geodesic subdivision of the icosahedron), the ellipsoid
 * x = a sin u cos v, y = b sin u sin v, z = c cos u, the torus, capped
 * cylinder and cone, the capsule, the Klein bottle (the "figure-8"
 * immersion, which crosses itself along a circle: a closed non-orientable
 * surface cannot be embedded in R^3), the Moebius strip, the ruled surfaces
 * (hyperboloid of one sheet, helicoid, hyperbolic paraboloid), surfaces of
 * revolution of a profile of (r, z) points, Bezier / B-spline / NURBS
 * patches (cg_nurbs.h; the exact NURBS sphere), and polylines (the helix;
 * the exact NURBS circle).
 *
 * TOPOLOGY.  Every grid surface is meshed on the index lattice of its
 * parameters with the identifications of its domain made on indices, not
 * on positions: a periodic direction shares its first and last row, a
 * twisted one (Moebius, Klein) shares them reversed, and a row where the
 * surface shrinks to a point (a pole: the sphere's, the cone's apex, a
 * cap's centre) is one vertex with one triangle per cell, never a
 * degenerate one.  So closed surfaces are closed 2-manifolds by
 * construction (cg_report: closed, manifold, and the Euler characteristic
 * of the surface: 2 for spheres, 0 for the torus and the Klein bottle),
 * oriented outward; a patch whose control net closes on itself (the NURBS
 * sphere) has its coinciding rows found by position (1e-9 of its size) and
 * identified the same way.
 *
 * TOLERANCE.  A chord tolerance T bounds the distance between each flat
 * triangle and the surface.  The counts per direction come from the
 * curvature: an arc of radius r cut into n chords of angle t deviates by
 * r (1 - cos(t/2)), so a full circle needs n = ceil(pi / acos(1 - T/r))
 * (cg_gen_circle_segments); each of the two directions gets T/2, because
 * a triangle's worst point (the middle of its long edge) sums both
 * directions' sagittas.  Where no closed form is at hand (Klein, patches,
 * ruled surfaces) the count per direction is found from the measured
 * midpoint deviation of iso-curves.  Then the mesh is measured (the
 * surface at the parameter midpoints of every edge and at every centroid
 * against the flat point) and refined until that is within T too.
 *
 * AREA AND VOLUME.  Exact values where a formula exists (Pappus for
 * everything revolved, 4/3 pi abc for the ellipsoid), otherwise Gauss-
 * Legendre quadrature of |S_u x S_v| (and of S . (S_u x S_v) / 3 for the
 * volume of a closed orientable patch) on panels aligned with the knots;
 * info->exact_by says which.  An inscribed mesh is within T of the surface,
 * so its volume is within T * area of the exact one.
 *
 * Errors: CG_ERR_INVALID for a parameter out of range, the message starting
 * with the parameter's name (cg-gen's option without the dashes) and its
 * value: "radius -1: must be > 0".  No global state. */
#ifndef CG_GEN_H
#define CG_GEN_H
#include "cg_mesh.h"
#include "cg_nurbs.h"
#include "cg_obj_lines.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_gen_shape {
    CG_GEN_SPHERE,
    CG_GEN_ICOSPHERE,
    CG_GEN_ELLIPSOID,
    CG_GEN_TORUS,
    CG_GEN_CYLINDER,
    CG_GEN_CONE,
    CG_GEN_CAPSULE,
    CG_GEN_KLEIN,
    CG_GEN_MOBIUS,
    CG_GEN_HYPERBOLOID,
    CG_GEN_HELICOID,
    CG_GEN_HYPAR,
    CG_GEN_REVOLVE,
    CG_GEN_PATCH,        /* Bezier, B-spline or NURBS: params.patch */
    CG_GEN_NURBS_SPHERE, /* the exact rational sphere, as a patch */
    CG_GEN_HELIX,        /* polylines from here on */
    CG_GEN_NURBS_CIRCLE,
    CG_GEN_NSHAPES
} cg_gen_shape;

/* "sphere", "icosphere", ..., "nurbs-circle"; NULL past the end. */
const char *cg_gen_shape_name(cg_gen_shape s);
/* 1 for the polylines (cg_gen_curve), 0 for surfaces (cg_gen_surface). */
int cg_gen_shape_is_curve(cg_gen_shape s);

typedef struct cg_gen_params {
    cg_gen_shape shape;
    double tolerance;    /* chord tolerance (> 0), used when resolution == 0 */
    uint32_t resolution; /* segments around (closed directions); 0: from the tolerance */
    double radius;       /* sphere, icosphere, cylinder, cone, capsule, helicoid, helix, nurbs-* */
    double radii[3];     /* ellipsoid a b c; hyperboloid a c (waist, asymptote slope); hypar a b */
    double major, minor; /* torus R r; klein R (circle) and r (figure-8 size); mobius R, width */
    double height;       /* cylinder, cone, hyperboloid; capsule: of its cylinder part */
    double turns;        /* helicoid, helix */
    double pitch;        /* helicoid, helix: rise per turn */
    double size;         /* hypar: half the side of the square domain */
    const double *profile; /* revolve: nprofile (r, z) pairs, r >= 0 */
    uint32_t nprofile;
    const cg_nurbs_surface *patch; /* CG_GEN_PATCH */
} cg_gen_params;

/* The defaults of cg-gen for shape s (radius 1, torus 1 and 0.25, ...),
 * tolerance 1e-3 of the shape's size, resolution 0. */
cg_gen_params cg_gen_defaults(cg_gen_shape s);

/* What the surface is (from its definition) and how it was meshed. */
typedef struct cg_gen_info {
    int dimension;         /* 2 surface, 1 curve */
    int closed;            /* no boundary */
    int orientable;
    int self_intersecting; /* the immersion crosses itself (Klein) */
    int euler;             /* Euler characteristic of the surface (curve: 0 closed, 1 open) */
    double area, volume;   /* exact; NaN when not defined (volume of an open or
                              non-orientable surface), curves: length in area */
    const char *exact_by;  /* "formula" or "quadrature" */
    uint32_t segments[2];  /* cells along u and v of the last grid (icosphere: frequency) */
    double chord_error;    /* measured deviation (see TOLERANCE), <= tolerance when one was asked */
} cg_gen_info;

/* Segments of a circular arc of radius r and angle `angle` (radians) whose
 * chords stay within tol: ceil(angle / (2 acos(1 - tol / r))), at least 1
 * (tol >= r: 1 per half turn). */
uint32_t cg_gen_circle_segments(double r, double tol, double angle);

/* Validate p (CG_ERR_INVALID naming the parameter) without building. */
cg_result cg_gen_check(const cg_gen_params *p, cg_error *err);
/* A surface shape into out (triangles, no attributes), info filled. */
cg_result cg_gen_surface(const cg_gen_params *p, cg_mesh *out, cg_gen_info *info, cg_error *err);
/* A curve shape as one polyline: out->pairs are consecutive segments
 * (i, i+1), closed curves returning to vertex 0. */
cg_result cg_gen_curve(const cg_gen_params *p, cg_obj_lines *out, cg_gen_info *info, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
