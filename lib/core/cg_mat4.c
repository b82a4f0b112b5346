/* cg_mat4.c - 4x4 homogeneous transforms (see cg_mat4.h for conventions). */
#include "cg_mat4.h"

#include <math.h>
#include <string.h>

#define AT(M, r, c) ((M).m[(c) * 4 + (r)])

cg_mat4 cg_mat4_identity(void) {
    cg_mat4 a;
    memset(&a, 0, sizeof a);
    a.m[0] = a.m[5] = a.m[10] = a.m[15] = 1.0;
    return a;
}

cg_mat4 cg_mat4_translate(double x, double y, double z) {
    cg_mat4 a = cg_mat4_identity();
    AT(a, 0, 3) = x;
    AT(a, 1, 3) = y;
    AT(a, 2, 3) = z;
    return a;
}

cg_mat4 cg_mat4_scale(double x, double y, double z) {
    cg_mat4 a = cg_mat4_identity();
    AT(a, 0, 0) = x;
    AT(a, 1, 1) = y;
    AT(a, 2, 2) = z;
    return a;
}

/* Rodrigues: R = c I + s [k]x + (1 - c) k k^T for the unit axis k. */
cg_mat4 cg_mat4_rotate(double angle, double x, double y, double z) {
    cg_mat4 a = cg_mat4_identity();
    double len = sqrt(x * x + y * y + z * z);
    if (!(len > 0.0) || !isfinite(len)) return a;
    x /= len; y /= len; z /= len;
    double c = cos(angle), s = sin(angle), t = 1.0 - c;
    AT(a, 0, 0) = c + x * x * t;
    AT(a, 0, 1) = x * y * t - z * s;
    AT(a, 0, 2) = x * z * t + y * s;
    AT(a, 1, 0) = x * y * t + z * s;
    AT(a, 1, 1) = c + y * y * t;
    AT(a, 1, 2) = y * z * t - x * s;
    AT(a, 2, 0) = x * z * t - y * s;
    AT(a, 2, 1) = y * z * t + x * s;
    AT(a, 2, 2) = c + z * z * t;
    return a;
}

cg_mat4 cg_mat4_rotate_x(double angle) {
    cg_mat4 a = cg_mat4_identity();
    double c = cos(angle), s = sin(angle);
    AT(a, 1, 1) = c; AT(a, 1, 2) = -s;
    AT(a, 2, 1) = s; AT(a, 2, 2) = c;
    return a;
}

cg_mat4 cg_mat4_rotate_y(double angle) {
    cg_mat4 a = cg_mat4_identity();
    double c = cos(angle), s = sin(angle);
    AT(a, 0, 0) = c; AT(a, 0, 2) = s;
    AT(a, 2, 0) = -s; AT(a, 2, 2) = c;
    return a;
}

cg_mat4 cg_mat4_rotate_z(double angle) {
    cg_mat4 a = cg_mat4_identity();
    double c = cos(angle), s = sin(angle);
    AT(a, 0, 0) = c; AT(a, 0, 1) = -s;
    AT(a, 1, 0) = s; AT(a, 1, 1) = c;
    return a;
}

static void cross3(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static int normalize3(double v[3]) {
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 0.0) || !isfinite(len)) return 0;
    v[0] /= len; v[1] /= len; v[2] /= len;
    return 1;
}

cg_mat4 cg_mat4_lookat(const double eye[3], const double target[3], const double up[3]) {
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double s[3], u[3];
    cg_mat4 a = cg_mat4_identity();
    if (!normalize3(f)) return a;
    cross3(f, up, s);
    if (!normalize3(s)) return a;
    cross3(s, f, u);
    for (int c = 0; c < 3; c++) {
        AT(a, 0, c) = s[c];
        AT(a, 1, c) = u[c];
        AT(a, 2, c) = -f[c];
    }
    AT(a, 0, 3) = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    AT(a, 1, 3) = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    AT(a, 2, 3) = (f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
    return a;
}

cg_mat4 cg_mat4_perspective(double fovy, double aspect, double n, double f) {
    cg_mat4 a;
    double t = 1.0 / tan(0.5 * fovy);
    memset(&a, 0, sizeof a);
    AT(a, 0, 0) = t / aspect;
    AT(a, 1, 1) = t;
    AT(a, 2, 2) = (f + n) / (n - f);
    AT(a, 2, 3) = 2.0 * f * n / (n - f);
    AT(a, 3, 2) = -1.0;
    return a;
}

cg_mat4 cg_mat4_frustum(double l, double r, double b, double t, double n, double f) {
    cg_mat4 a;
    memset(&a, 0, sizeof a);
    AT(a, 0, 0) = 2.0 * n / (r - l);
    AT(a, 0, 2) = (r + l) / (r - l);
    AT(a, 1, 1) = 2.0 * n / (t - b);
    AT(a, 1, 2) = (t + b) / (t - b);
    AT(a, 2, 2) = -(f + n) / (f - n);
    AT(a, 2, 3) = -2.0 * f * n / (f - n);
    AT(a, 3, 2) = -1.0;
    return a;
}

cg_mat4 cg_mat4_ortho(double l, double r, double b, double t, double n, double f) {
    cg_mat4 a = cg_mat4_identity();
    AT(a, 0, 0) = 2.0 / (r - l);
    AT(a, 0, 3) = -(r + l) / (r - l);
    AT(a, 1, 1) = 2.0 / (t - b);
    AT(a, 1, 3) = -(t + b) / (t - b);
    AT(a, 2, 2) = -2.0 / (f - n);
    AT(a, 2, 3) = -(f + n) / (f - n);
    return a;
}

cg_mat4 cg_mat4_mul(const cg_mat4 *a, const cg_mat4 *b) {
    cg_mat4 c;
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += AT(*a, row, k) * AT(*b, k, col);
            AT(c, row, col) = s;
        }
    return c;
}

cg_mat4 cg_mat4_transpose(const cg_mat4 *a) {
    cg_mat4 t;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) AT(t, r, c) = AT(*a, c, r);
    return t;
}

/* Adjugate by 2x2 sub-determinants (the usual Laplace expansion along
 * pairs of rows); inv receives adj(a), the return value is det(a). */
static double adjugate(const double *m, double *inv) {
    double s0 = m[0] * m[5] - m[4] * m[1];
    double s1 = m[0] * m[6] - m[4] * m[2];
    double s2 = m[0] * m[7] - m[4] * m[3];
    double s3 = m[1] * m[6] - m[5] * m[2];
    double s4 = m[1] * m[7] - m[5] * m[3];
    double s5 = m[2] * m[7] - m[6] * m[3];
    double c5 = m[10] * m[15] - m[14] * m[11];
    double c4 = m[9] * m[15] - m[13] * m[11];
    double c3 = m[9] * m[14] - m[13] * m[10];
    double c2 = m[8] * m[15] - m[12] * m[11];
    double c1 = m[8] * m[14] - m[12] * m[10];
    double c0 = m[8] * m[13] - m[12] * m[9];
    double det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
    inv[0] = m[5] * c5 - m[6] * c4 + m[7] * c3;
    inv[1] = -m[1] * c5 + m[2] * c4 - m[3] * c3;
    inv[2] = m[13] * s5 - m[14] * s4 + m[15] * s3;
    inv[3] = -m[9] * s5 + m[10] * s4 - m[11] * s3;
    inv[4] = -m[4] * c5 + m[6] * c2 - m[7] * c1;
    inv[5] = m[0] * c5 - m[2] * c2 + m[3] * c1;
    inv[6] = -m[12] * s5 + m[14] * s2 - m[15] * s1;
    inv[7] = m[8] * s5 - m[10] * s2 + m[11] * s1;
    inv[8] = m[4] * c4 - m[5] * c2 + m[7] * c0;
    inv[9] = -m[0] * c4 + m[1] * c2 - m[3] * c0;
    inv[10] = m[12] * s4 - m[13] * s2 + m[15] * s0;
    inv[11] = -m[8] * s4 + m[9] * s2 - m[11] * s0;
    inv[12] = -m[4] * c3 + m[5] * c1 - m[6] * c0;
    inv[13] = m[0] * c3 - m[1] * c1 + m[2] * c0;
    inv[14] = -m[12] * s3 + m[13] * s1 - m[14] * s0;
    inv[15] = m[8] * s3 - m[9] * s1 + m[10] * s0;
    return det;
}

double cg_mat4_determinant(const cg_mat4 *a) {
    double inv[16];
    return adjugate(a->m, inv);
}

int cg_mat4_inverse(const cg_mat4 *a, cg_mat4 *out) {
    double inv[16], mx = 0.0;
    double det = adjugate(a->m, inv);
    for (int i = 0; i < 16; i++) mx = fmax(mx, fabs(a->m[i]));
    /* Relative test: det scales with the 4th power of the entries. */
    if (!isfinite(det) || fabs(det) <= 1e-300 || fabs(det) <= 1e-14 * mx * mx * mx * mx) return 0;
    for (int i = 0; i < 16; i++) out->m[i] = inv[i] / det;
    return 1;
}

double cg_mat4_apply_point(const cg_mat4 *a, const double p[3], double out[3], int divide) {
    double r[4];
    for (int i = 0; i < 4; i++)
        r[i] = AT(*a, i, 0) * p[0] + AT(*a, i, 1) * p[1] + AT(*a, i, 2) * p[2] + AT(*a, i, 3);
    if (divide && r[3] != 0.0) {
        r[0] /= r[3]; r[1] /= r[3]; r[2] /= r[3];
    }
    out[0] = r[0]; out[1] = r[1]; out[2] = r[2];
    return r[3];
}

void cg_mat4_apply_vector(const cg_mat4 *a, const double v[3], double out[3]) {
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = AT(*a, i, 0) * v[0] + AT(*a, i, 1) * v[1] + AT(*a, i, 2) * v[2];
    out[0] = r[0]; out[1] = r[1]; out[2] = r[2];
}

void cg_mat4_normal_matrix(const cg_mat4 *a, double out[9]) {
    /* Columns of the upper 3x3; the cofactor matrix is [c1 x c2, c2 x c0, c0 x c1]
     * as columns, which equals det * inverse-transpose. */
    double c0[3] = {AT(*a, 0, 0), AT(*a, 1, 0), AT(*a, 2, 0)};
    double c1[3] = {AT(*a, 0, 1), AT(*a, 1, 1), AT(*a, 2, 1)};
    double c2[3] = {AT(*a, 0, 2), AT(*a, 1, 2), AT(*a, 2, 2)};
    double k0[3], k1[3], k2[3];
    cross3(c1, c2, k0);
    cross3(c2, c0, k1);
    cross3(c0, c1, k2);
    double det = c0[0] * k0[0] + c0[1] * k0[1] + c0[2] * k0[2];
    double sg = det < 0.0 ? -1.0 : 1.0; /* keep the orientation of the inverse transpose */
    for (int r = 0; r < 3; r++) {
        out[0 * 3 + r] = sg * k0[r];
        out[1 * 3 + r] = sg * k1[r];
        out[2 * 3 + r] = sg * k2[r];
    }
}

static void apply3(const double *nm, const double n[3], double out[3]) {
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = nm[0 * 3 + i] * n[0] + nm[1 * 3 + i] * n[1] + nm[2 * 3 + i] * n[2];
    if (!normalize3(r)) r[0] = r[1] = r[2] = 0.0;
    out[0] = r[0]; out[1] = r[1]; out[2] = r[2];
}

void cg_mat4_apply_normal(const cg_mat4 *a, const double n[3], double out[3]) {
    double nm[9];
    cg_mat4_normal_matrix(a, nm);
    apply3(nm, n, out);
}

void cg_mat4_transform_points_f(const cg_mat4 *a, float *xyz, size_t n, int divide) {
    for (size_t i = 0; i < n; i++) {
        float *p = xyz + 3 * i;
        double q[3] = {p[0], p[1], p[2]};
        cg_mat4_apply_point(a, q, q, divide);
        p[0] = (float)q[0]; p[1] = (float)q[1]; p[2] = (float)q[2];
    }
}

void cg_mat4_transform_vectors_f(const cg_mat4 *a, float *xyz, size_t n) {
    for (size_t i = 0; i < n; i++) {
        float *p = xyz + 3 * i;
        double q[3] = {p[0], p[1], p[2]};
        cg_mat4_apply_vector(a, q, q);
        p[0] = (float)q[0]; p[1] = (float)q[1]; p[2] = (float)q[2];
    }
}

void cg_mat4_transform_normals_f(const cg_mat4 *a, float *xyz, size_t n) {
    double nm[9];
    cg_mat4_normal_matrix(a, nm);
    for (size_t i = 0; i < n; i++) {
        float *p = xyz + 3 * i;
        double q[3] = {p[0], p[1], p[2]};
        apply3(nm, q, q);
        p[0] = (float)q[0]; p[1] = (float)q[1]; p[2] = (float)q[2];
    }
}

double cg_mat4_inverse_transpose3(const cg_mat4 *m, double out[9]) {
    /* rows a b c / d e f / g h i */
    double a = AT(*m, 0, 0), b = AT(*m, 0, 1), c = AT(*m, 0, 2);
    double d = AT(*m, 1, 0), e = AT(*m, 1, 1), f = AT(*m, 1, 2);
    double g = AT(*m, 2, 0), h = AT(*m, 2, 1), i = AT(*m, 2, 2);
    double A = e * i - f * h, B = f * g - d * i, C = d * h - e * g;
    double det = a * A + b * B + c * C;
    double inv = det != 0 ? 1.0 / det : 0.0;
    /* the cofactor matrix / det: row r at out[r], out[3 + r], out[6 + r] */
    out[0] = A * inv, out[3] = B * inv, out[6] = C * inv;
    out[1] = (c * h - b * i) * inv, out[4] = (a * i - c * g) * inv, out[7] = (b * g - a * h) * inv;
    out[2] = (b * f - c * e) * inv, out[5] = (c * d - a * f) * inv, out[8] = (a * e - b * d) * inv;
    return det;
}

int cg_quat_normalize(double q[4]) {
    double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(len > 0)) return 0;
    for (int k = 0; k < 4; k++) q[k] /= len;
    return 1;
}

/* Column-major 3x3 rotation of the unit quaternion (x, y, z, w). */
static void quat_rot3(const double q[4], double R[9]) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y + z * w), R[2] = 2 * (x * z - y * w);
    R[3] = 2 * (x * y - z * w), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z + x * w);
    R[6] = 2 * (x * z + y * w), R[7] = 2 * (y * z - x * w), R[8] = 1 - 2 * (x * x + y * y);
}

cg_mat4 cg_mat4_trs(const double t[3], const double q[4], const double s[3]) {
    double R[9];
    cg_mat4 m;
    quat_rot3(q, R);
    for (int c = 0; c < 3; c++) {
        for (int k = 0; k < 3; k++) m.m[c * 4 + k] = R[c * 3 + k] * s[c];
        m.m[c * 4 + 3] = 0;
    }
    m.m[12] = t[0], m.m[13] = t[1], m.m[14] = t[2], m.m[15] = 1;
    return m;
}

cg_mat4 cg_mat4_from_quat(const double q[4]) {
    static const double t[3] = {0, 0, 0}, s[3] = {1, 1, 1};
    return cg_mat4_trs(t, q, s);
}
