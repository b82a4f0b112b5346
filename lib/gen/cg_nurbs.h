/* cg_nurbs.h - B-spline and NURBS curves and surfaces (Bezier patches are the
 * B-splines of one span), evaluated in double.
 *
 * Evaluation follows Piegl & Tiller, The NURBS Book (2nd ed., Springer
 * 1997): FindSpan (A2.1), BasisFuns (A2.2, the Cox-de Boor recurrence
 * without divisions by zero), and the rational point as the projection of
 * the homogeneous B-spline point (A4.1 for curves, A4.3 for surfaces).
 * Control points are stored Euclidean (x, y, z) with their weight w; the
 * homogeneous point (w x, w y, w z, w) is formed on the fly.
 *
 * Knot vectors are non-decreasing with the end knots of multiplicity at
 * most degree + 1; the curve is defined on [knot[p], knot[n]] (n control
 * points).  A zeroed knot pointer means the clamped uniform vector
 * (p + 1 equal knots at 0 and 1, interior knots evenly spaced), which is
 * also a Bezier patch when n == p + 1.
 *
 * Exact conics: the circle of radius r is the 9-point quadratic NURBS of
 * four 90-degree arcs (weights 1, sqrt(2)/2, ...; The NURBS Book, 7.5,
 * Ex. 7.2) and the sphere is that circle revolved about z by the half
 * circle of 5 points (7.6 / 8.5, surfaces of revolution: weights are the
 * products).  Their points lie on the circle / sphere up to rounding
 * (test_gen checks 1e-12 relative). */
#ifndef CG_NURBS_H
#define CG_NURBS_H
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { CG_NURBS_MAX_DEGREE = 15 };

typedef struct cg_nurbs_surface {
    uint32_t degree[2]; /* p (u), q (v) */
    uint32_t n[2];      /* control points along u, along v */
    double *ctrl;       /* 4 * n[0] * n[1]: x y z w, index (i * n[1] + j), i along u */
    double *knots[2];   /* n[k] + degree[k] + 1 each, or NULL: clamped uniform */
} cg_nurbs_surface;

typedef struct cg_nurbs_curve {
    uint32_t degree, n;
    double *ctrl;  /* 4 * n: x y z w */
    double *knots; /* n + degree + 1, or NULL: clamped uniform */
} cg_nurbs_curve;

/* Check degrees (1..CG_NURBS_MAX_DEGREE), counts (at least degree + 1
 * control points per direction), weights (finite, > 0), coordinates
 * (finite) and knots (non-decreasing, the domain not empty).  The message
 * names what is wrong with its value: "weight 0 of control point (1, 2)
 * must be > 0".  CG_ERR_INVALID. */
cg_result cg_nurbs_surface_check(const cg_nurbs_surface *s, cg_error *err);
cg_result cg_nurbs_curve_check(const cg_nurbs_curve *c, cg_error *err);
/* The parameter domain [lo, hi] of direction dir (0 u, 1 v). */
void cg_nurbs_surface_domain(const cg_nurbs_surface *s, int dir, double *lo, double *hi);
/* The point at (u, v) (clamped into the domain). */
void cg_nurbs_surface_point(const cg_nurbs_surface *s, double u, double v, double out[3]);
void cg_nurbs_curve_domain(const cg_nurbs_curve *c, double *lo, double *hi);
void cg_nurbs_curve_point(const cg_nurbs_curve *c, double t, double out[3]);

/* The exact circle of radius r about the z axis in the xy plane (9 points,
 * degree 2) and the exact sphere of radius r (5 x 9 points, degrees 2, 2;
 * u from the south pole to the north pole, v around z).  Allocated; free
 * with the _free functions. */
cg_result cg_nurbs_circle(double r, cg_nurbs_curve *out, cg_error *err);
cg_result cg_nurbs_sphere(double r, cg_nurbs_surface *out, cg_error *err);
void cg_nurbs_surface_free(cg_nurbs_surface *s);
void cg_nurbs_curve_free(cg_nurbs_curve *c);

/* Read a patch from text (the control file of cg-gen bezier|bspline|nurbs):
 *
 *     # comments and blank lines are skipped
 *     degree P Q          (optional for a Bezier patch: n - 1)
 *     size NU NV          (control points along u and v)
 *     knots-u K0 K1 ...   (optional: NU + P + 1 values; else clamped uniform)
 *     knots-v K0 K1 ...   (optional)
 *     X Y Z [W]           NU * NV lines, v fastest (row i = u index)
 *
 * Commas may separate numbers.  Or the same as JSON (text starting with
 * '{'): {"degree": [P, Q], "points": [[[x, y, z], [x, y, z, w], ...], ...],
 * "knots": [[u knots], [v knots]]}, points[i][j] with i along u.
 * kind 'z' (Bezier) forces the degrees to NU - 1, NV - 1 and refuses
 * knots; 'b' (B-spline) refuses weights; 'n' (NURBS) takes both.  Syntax
 * errors are CG_ERR_PARSE naming "name:LINE: what" (JSON: the member);
 * values out of range (cg_nurbs_surface_check) are CG_ERR_INVALID. */
cg_result cg_nurbs_surface_parse(const char *text, size_t len, const char *name, char kind, cg_nurbs_surface *out,
                                 cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
