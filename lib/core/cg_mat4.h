/* cg_mat4.h - homogeneous 4x4 transforms.
 *
 * CONVENTIONS (those of OpenGL and the GLU helpers, so matrices can be handed
 * to a GL uniform after a cast to float):
 *  - storage is column-major: element (row r, column c) is m[c*4 + r];
 *  - points and vectors are column vectors, p' = M p;
 *  - composition is right to left: cg_mat4_mul(a, b) = a*b applies b first;
 *  - angles are in RADIANS everywhere (rotate, perspective's fovy);
 *  - view space is right-handed looking down -z; clip space has z in [-w, w]
 *    (NDC z in [-1, 1], near plane -> -1, far plane -> +1).
 * Matrices are doubles for precision; the *_f helpers apply them to float
 * arrays such as cg_mesh positions, computing in double.
 */
#ifndef CG_MAT4_H
#define CG_MAT4_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_mat4 {
    double m[16]; /* column-major: m[col*4 + row] */
} cg_mat4;

/* Element accessor (row, column). */
#define CG_MAT4_AT(M, row, col) ((M).m[(col) * 4 + (row)])

cg_mat4 cg_mat4_identity(void);
cg_mat4 cg_mat4_translate(double x, double y, double z);
cg_mat4 cg_mat4_scale(double x, double y, double z);
/* Rotation by angle (radians, counter-clockwise looking down the axis towards
 * the origin) about axis (need not be unit; a zero axis gives identity). */
cg_mat4 cg_mat4_rotate(double angle, double ax, double ay, double az);
cg_mat4 cg_mat4_rotate_x(double angle);
cg_mat4 cg_mat4_rotate_y(double angle);
cg_mat4 cg_mat4_rotate_z(double angle);
/* gluLookAt: view matrix taking eye to the origin, target onto the -z axis
 * and up into the y-z half plane with y >= 0.  Returns identity when eye ==
 * target or up is parallel to the view direction. */
cg_mat4 cg_mat4_lookat(const double eye[3], const double target[3], const double up[3]);
/* gluPerspective with fovy in radians; near, far > 0. */
cg_mat4 cg_mat4_perspective(double fovy, double aspect, double znear, double zfar);
/* glFrustum and glOrtho. */
cg_mat4 cg_mat4_frustum(double l, double r, double b, double t, double n, double f);
cg_mat4 cg_mat4_ortho(double l, double r, double b, double t, double n, double f);

cg_mat4 cg_mat4_mul(const cg_mat4 *a, const cg_mat4 *b);
cg_mat4 cg_mat4_transpose(const cg_mat4 *a);
double cg_mat4_determinant(const cg_mat4 *a);
/* General inverse (cofactor expansion).  Returns 1 and writes *out, or 0
 * (out untouched) when a is singular: |det| <= 1e-300 or not finite, or
 * relative to the matrix' scale, |det| <= 1e-14 * max|a_ij|^4. */
int cg_mat4_inverse(const cg_mat4 *a, cg_mat4 *out);

/* Inverse transpose of the upper 3x3 (cofactor matrix / det), the
 * transform of normals that keeps their direction right, into out (3x3,
 * column-major: out[col*3 + row]); all zero when det is 0.  Returns det,
 * expanded along the first row: its sign says whether the transform
 * flips orientation (winding must then be reversed).  Unlike
 * cg_mat4_normal_matrix it is scaled by 1/det, so normals it maps of a
 * rotation-and-uniform-scale keep their length up to 1/scale. */
double cg_mat4_inverse_transpose3(const cg_mat4 *a, double out[9]);

/* Quaternions are double[4] in glTF's order (x, y, z, w), w the scalar
 * part; a unit quaternion is a rotation.
 * cg_quat_normalize divides each component by the length; returns 0 (q
 * untouched) when the length is not > 0 (zero or NaN). */
int cg_quat_normalize(double q[4]);
/* The rotation of the unit quaternion q (precondition: |q| = 1, e.g. from
 * cg_quat_normalize; otherwise the result is not a rotation). */
cg_mat4 cg_mat4_from_quat(const double q[4]);
/* T * R * S, glTF's node transform: scale by s, rotate by the unit
 * quaternion q, translate by t.  Composed directly (not by products of
 * whole matrices), so the zero entries are exact +0. */
cg_mat4 cg_mat4_trs(const double t[3], const double q[4], const double s[3]);

/* Apply to a point (w = 1).  With divide, the result is divided by the
 * resulting w (perspective divide; w == 0 leaves x y z undivided).  Returns w. */
double cg_mat4_apply_point(const cg_mat4 *a, const double p[3], double out[3], int divide);
/* Apply to a direction (w = 0): translation ignored. */
void cg_mat4_apply_vector(const cg_mat4 *a, const double v[3], double out[3]);
/* The normal matrix: cofactor matrix of the upper 3x3 (= det * inverse
 * transpose), sign-corrected so it equals the inverse transpose up to a
 * positive factor.  It exists even for singular matrices.  out is 3x3,
 * column-major (out[col*3 + row]). */
void cg_mat4_normal_matrix(const cg_mat4 *a, double out[9]);
/* Transform a normal by the normal matrix and renormalise (zero stays zero). */
void cg_mat4_apply_normal(const cg_mat4 *a, const double n[3], double out[3]);

/* In-place float array helpers: n points / normals of 3 floats each. */
void cg_mat4_transform_points_f(const cg_mat4 *a, float *xyz, size_t n, int divide);
void cg_mat4_transform_vectors_f(const cg_mat4 *a, float *xyz, size_t n);
void cg_mat4_transform_normals_f(const cg_mat4 *a, float *xyz, size_t n);

#ifdef __cplusplus
}
#endif
#endif
