/* cg_xform.h - a chain of transformations of a mesh (cg-transform).
 *
 * A cg_xform is a list of steps applied in order: fixed matrices
 * (translate, rotations, scales, shears, mirrors, unit conversions, a
 * user's 4x4) and steps that depend on the mesh as the steps before them
 * left it (bounding-box centre to the origin, fit into the unit cube, rest
 * on the floor, principal axes).  cg_xform_compose turns the chain into
 * one 4x4 matrix, evaluating the data-dependent steps on the input
 * vertices mapped through the product so far (in double, so nothing is
 * rounded in between); cg_xform_apply maps the mesh by it once: each
 * vertex in double, rounded to float once, normals by the inverse
 * transpose (renormalised), windings reversed when the determinant is
 * negative so a mirrored solid stays outward.
 *
 * CONVENTIONS: cg_mat4's (column vectors, p' = M p, column-major storage;
 * a step applied after the product P so far makes S * P).  Angles here are
 * in DEGREES (the command line's unit); multiples of 90 degrees give exact
 * 0 and +-1.  A step that rotates, scales, shears or mirrors acts about
 * the current pivot (the origin until a pivot step): T(p) L T(-p).
 *
 * PROJECTIVE MATRICES: a user matrix whose last row is not (0 0 0 1) is
 * kept; points are divided by w.  Normals then follow the map's Jacobian
 * at each vertex, J = (A - p' c^T) / w (A the upper 3x3, c the last row's
 * first three entries, p' the mapped point), which is exact; the
 * Jacobian's determinant is det(M) / w^4, so the 4x4 determinant's sign
 * decides the winding for every vertex.  Every vertex must keep w on one
 * side of 0 (none mapped through the plane at infinity), else
 * cg_xform_apply refuses.
 *
 * No global state; errors are a cg_result plus a message in cg_error. */
#ifndef CG_XFORM_H
#define CG_XFORM_H

#include "cg_mat4.h"
#include "cg_mesh.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_xform_kind {
    CG_XFORM_MATRIX = 0, /* m, applied as is (translate, --matrix, units) */
    CG_XFORM_LINEAR,     /* m (no translation) about the current pivot */
    CG_XFORM_PIVOT,      /* the pivot becomes v */
    CG_XFORM_PIVOT_CENTER, /* the pivot becomes the bounding-box centre */
    CG_XFORM_CENTER,     /* bounding-box centre to the origin */
    CG_XFORM_UNIT,       /* uniform scale and shift into [0,1]^3, centred: the longest side spans it */
    CG_XFORM_FLOOR,      /* shift along the up axis so its minimum is 0 */
    CG_XFORM_ALIGN       /* area centroid to the origin, principal axes onto x, y, z */
} cg_xform_kind;

typedef struct cg_xform_step {
    cg_xform_kind kind;
    cg_mat4 m;         /* MATRIX, LINEAR */
    double v[3];       /* PIVOT */
    char what[112];    /* "--scale 0,1,1": the option and its text, for messages */
} cg_xform_step;

typedef struct cg_xform {
    cg_xform_step *steps;
    uint32_t n, cap;
    int up;            /* the axis CG_XFORM_FLOOR rests along: 'x', 'y', or 'z' (0 = 'z', the default) */
} cg_xform;

void cg_xform_init(cg_xform *x);   /* an empty chain (a zeroed cg_xform is one too) */
void cg_xform_free(cg_xform *x);

/* Append the step of option name (without the dashes: "translate",
 * "rotate", "euler", "quat", "pivot", "scale", "shear", "mirror",
 * "matrix", "units", "center", "unit", "floor", "align"; value NULL for
 * the last four) parsed from text:
 *   translate X,Y,Z
 *   rotate DEG,AX,AY,AZ      counter-clockwise DEG about the axis (any length > 0)
 *   euler RX,RY,RZ           degrees about the FIXED x, then y, then z axes:
 *                            R = Rz Ry Rx (extrinsic xyz, scipy's from_euler('xyz'))
 *   quat W,X,Y,Z             scalar first; normalised (a zero quaternion is refused)
 *   pivot X,Y,Z | center     the point later rotations/scalings/shears/mirrors keep
 *   scale S | SX,SY,SZ
 *   shear XY,XZ,YX,YZ,ZX,ZY  x' = x + XY y + XZ z, y' = YX x + y + YZ z, z' = ZX x + ZY y + z
 *   mirror x|y|z             negate that coordinate (about the pivot)
 *   matrix 16 numbers        row-major, separated by commas and/or white space
 *   units FROM:TO            um, mm, cm, dm, m, km, in, ft, yd, mi
 * Numbers must be finite.  CG_ERR_INVALID with a message naming the
 * option and the text ("--scale: '2,x': 'x' is not a number") on a bad
 * value; CG_ERR_NOMEM.  Singular steps are accepted here and judged by
 * cg_xform_check. */
cg_result cg_xform_add(cg_xform *x, const char *name, const char *text, cg_error *err);
/* Append a step made by the caller (what: for messages, may be NULL). */
cg_result cg_xform_push(cg_xform *x, const cg_xform_step *s, cg_error *err);

/* CG_ERR_INVALID naming the first singular step ("--scale 0,1,1: singular
 * (determinant 0): ..."), else CG_OK.  Singular: |det| <= 1e-12 max|a_ij|^3
 * over the upper 3x3, or for a projective matrix |det| <= 1e-14 max|a_ij|^4
 * over the 4x4, or not finite. */
cg_result cg_xform_check(const cg_xform *x, cg_error *err);
/* 1 when t is singular by that test (e.g. the composed matrix, whose
 * determinant may underflow where no step's does). */
int cg_xform_singular(const cg_mat4 *t);
/* 1 when some step depends on the mesh (compose then needs it). */
int cg_xform_needs_mesh(const cg_xform *x);

/* The chain as one matrix into *out.  m may be NULL when no step needs
 * the mesh.  Data-dependent steps measure m's finite vertices mapped
 * (in double) by the product so far; a mesh without finite vertices (or
 * without area, for align; without extent, for unit) is CG_ERR_INVALID
 * naming the step.  nthreads 0: every online CPU (loops go parallel above
 * 64k vertices).  Deterministic. */
cg_result cg_xform_compose(const cg_xform *x, const cg_mesh *m, unsigned nthreads, cg_mat4 *out, cg_error *err);

/* 1 when the last row of t is not (0 0 0 1). */
int cg_xform_is_projective(const cg_mat4 *t);
/* The 4x4 determinant (the 3x3's for an affine matrix). */
double cg_xform_determinant(const cg_mat4 *t);

typedef struct cg_xform_stats {
    double det;        /* determinant of t */
    int flipped;       /* windings reversed (det < 0) */
    int projective;    /* points divided by w */
} cg_xform_stats;

/* Map m by t in place: positions (double, one rounding to float; divided
 * by w when projective), normals (inverse transpose or the Jacobian's,
 * renormalised; a normal mapped to zero stays zero), windings reversed
 * when det(t) < 0 (each face keeps its first corner: (c0, cn-1, ..., c1)).
 * uvs and colours are untouched.  A projective t that sends a finite
 * vertex to w = 0 or gives w both signs is CG_ERR_INVALID (nothing
 * changed).  stats may be NULL.  Both cores above 64k vertices. */
cg_result cg_xform_apply(cg_mesh *m, const cg_mat4 *t, unsigned nthreads, cg_xform_stats *stats, cg_error *err);

/* ---- the pieces, for callers and tests ---- */
/* Rotation by deg degrees about (ax, ay, az); identity for a zero axis. */
cg_mat4 cg_xform_rotate_deg(double deg, double ax, double ay, double az);
/* R = Rz(rz) Ry(ry) Rx(rx), degrees. */
cg_mat4 cg_xform_euler_xyz(double rx, double ry, double rz);
/* k = XY, XZ, YX, YZ, ZX, ZY (see shear above). */
cg_mat4 cg_xform_shear(const double k[6]);
/* Metres per unit of name ("mm" -> 0.001), 0 when unknown. */
double cg_xform_unit_metres(const char *name);
/* Box of m's finite vertices mapped by t (divided by w when projective):
 * returns their count (0: min/max untouched). */
uint32_t cg_xform_bbox(const cg_mesh *m, const cg_mat4 *t, unsigned nthreads, double min[3], double max[3]);
/* Principal axes of m's surface mapped by t, area-weighted (exact second
 * moments of each triangle; polygons by cg_mesh_triangle_list):
 * centroid, axes[3*k..3*k+2] = unit axis k (variance var[k], descending),
 * a right-handed frame.  Signs: axes 0 and 1 point where the surface's
 * third central moment along them is positive; when it is negligible
 * (|m3| <= 1e-6 var^1.5: a symmetric shape), where their component of
 * largest magnitude is positive (the first such on a tie); axis 2 =
 * axis 0 x axis 1.  CG_ERR_INVALID when the surface has no area. */
cg_result cg_xform_pca(const cg_mesh *m, const cg_mat4 *t, double centroid[3], double axes[9], double var[3],
                       cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
