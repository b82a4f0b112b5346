/* cg_xform.c - transformation chains of meshes (see cg_xform.h). */
#include "cg_xform.h"
#include "cg_parallel.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define AT(M, r, c) ((M).m[(c) * 4 + (r)])
#define PAR_MIN 65536u /* vertices below which a loop stays on the calling thread */

void cg_xform_init(cg_xform *x) { memset(x, 0, sizeof *x); }

void cg_xform_free(cg_xform *x) {
    free(x->steps);
    memset(x, 0, sizeof *x);
}

cg_result cg_xform_push(cg_xform *x, const cg_xform_step *s, cg_error *err) {
    if (x->n == x->cap) {
        uint32_t cap = x->cap ? 2 * x->cap : 8;
        cg_xform_step *p = realloc(x->steps, (size_t)cap * sizeof *p);
        if (!p) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
        x->steps = p, x->cap = cap;
    }
    x->steps[x->n++] = *s;
    return CG_OK;
}

/* ---- the pieces --------------------------------------------------------- */

/* sin and cos of deg degrees, exact at multiples of 90 */
static void sincos_deg(double deg, double *s, double *c) {
    double r = fmod(deg, 360.0);
    if (r < 0) r += 360.0;
    if (r == 0) { *s = 0, *c = 1; return; }
    if (r == 90) { *s = 1, *c = 0; return; }
    if (r == 180) { *s = 0, *c = -1; return; }
    if (r == 270) { *s = -1, *c = 0; return; }
    double a = deg * (3.14159265358979323846 / 180.0);
    *s = sin(a), *c = cos(a);
}

cg_mat4 cg_xform_rotate_deg(double deg, double x, double y, double z) {
    cg_mat4 a = cg_mat4_identity();
    double len = sqrt(x * x + y * y + z * z);
    if (!(len > 0.0) || !isfinite(len)) return a;
    x /= len, y /= len, z /= len;
    double s, c;
    sincos_deg(deg, &s, &c);
    double t = 1.0 - c;
    /* Rodrigues, as cg_mat4_rotate */
    AT(a, 0, 0) = c + x * x * t, AT(a, 0, 1) = x * y * t - z * s, AT(a, 0, 2) = x * z * t + y * s;
    AT(a, 1, 0) = x * y * t + z * s, AT(a, 1, 1) = c + y * y * t, AT(a, 1, 2) = y * z * t - x * s;
    AT(a, 2, 0) = x * z * t - y * s, AT(a, 2, 1) = y * z * t + x * s, AT(a, 2, 2) = c + z * z * t;
    return a;
}

cg_mat4 cg_xform_euler_xyz(double rx, double ry, double rz) {
    cg_mat4 x = cg_xform_rotate_deg(rx, 1, 0, 0), y = cg_xform_rotate_deg(ry, 0, 1, 0),
            z = cg_xform_rotate_deg(rz, 0, 0, 1);
    cg_mat4 yx = cg_mat4_mul(&y, &x);
    return cg_mat4_mul(&z, &yx);
}

cg_mat4 cg_xform_shear(const double k[6]) {
    cg_mat4 a = cg_mat4_identity();
    AT(a, 0, 1) = k[0], AT(a, 0, 2) = k[1];
    AT(a, 1, 0) = k[2], AT(a, 1, 2) = k[3];
    AT(a, 2, 0) = k[4], AT(a, 2, 1) = k[5];
    return a;
}

static const struct { const char *name; double metres; } units[] = {
    {"um", 1e-6}, {"mm", 1e-3}, {"cm", 1e-2}, {"dm", 1e-1}, {"m", 1.0}, {"km", 1e3},
    {"in", 0.0254}, {"ft", 0.3048}, {"yd", 0.9144}, {"mi", 1609.344},
};

double cg_xform_unit_metres(const char *name) {
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (!strcmp(name, units[i].name)) return units[i].metres;
    return 0;
}

int cg_xform_is_projective(const cg_mat4 *t) {
    return AT(*t, 3, 0) != 0.0 || AT(*t, 3, 1) != 0.0 || AT(*t, 3, 2) != 0.0 || AT(*t, 3, 3) != 1.0;
}

static double det3(const cg_mat4 *t) {
    return AT(*t, 0, 0) * (AT(*t, 1, 1) * AT(*t, 2, 2) - AT(*t, 1, 2) * AT(*t, 2, 1)) -
           AT(*t, 0, 1) * (AT(*t, 1, 0) * AT(*t, 2, 2) - AT(*t, 1, 2) * AT(*t, 2, 0)) +
           AT(*t, 0, 2) * (AT(*t, 1, 0) * AT(*t, 2, 1) - AT(*t, 1, 1) * AT(*t, 2, 0));
}

double cg_xform_determinant(const cg_mat4 *t) {
    return cg_xform_is_projective(t) ? cg_mat4_determinant(t) : det3(t);
}

/* ---- parsing ------------------------------------------------------------ */

/* Up to max numbers separated by commas and/or white space: the count, or
 * -1 with the message set. */
static int parse_numbers(const char *opt, const char *text, double *v, int max, cg_error *err) {
    const char *p = text;
    int n = 0;
    for (;;) {
        while (isspace((unsigned char)*p)) p++;
        if (!*p) break;
        if (n == max) {
            cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': more than %d numbers", opt, text, max);
            return -1;
        }
        char *end;
        errno = 0;
        double d = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(d) ||
            (*end && *end != ',' && !isspace((unsigned char)*end))) {
            size_t len = strcspn(p, ", \t\n\r\v\f");
            cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': '%.*s' is not a finite number", opt, text,
                         (int)(len > 60 ? 60 : len), p);
            return -1;
        }
        v[n++] = d;
        p = end;
        while (isspace((unsigned char)*p)) p++;
        if (*p == ',') {
            p++;
            while (isspace((unsigned char)*p)) p++;
            if (!*p || *p == ',') {
                cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': a number is missing", opt, text);
                return -1;
            }
        }
    }
    return n;
}

/* Exactly one of the counts in want (terminated by 0), else the message. */
static int numbers(const char *opt, const char *text, double *v, const int *want, const char *form,
                   cg_error *err) {
    int max = 0;
    for (const int *w = want; *w; w++) max = *w > max ? *w : max;
    int n = parse_numbers(opt, text, v, max, err);
    if (n < 0) return -1;
    for (const int *w = want; *w; w++)
        if (n == *w) return n;
    cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': %d number%s, want %s", opt, text, n, n == 1 ? "" : "s", form);
    return -1;
}

static cg_result set_what(cg_xform_step *s, const char *name, const char *text) {
    snprintf(s->what, sizeof s->what, "--%s%s%.*s%s", name, text ? " " : "", 80, text ? text : "",
             text && strlen(text) > 80 ? "..." : "");
    return CG_OK;
}

cg_result cg_xform_add(cg_xform *x, const char *name, const char *text, cg_error *err) {
    cg_xform_step s;
    memset(&s, 0, sizeof s);
    s.m = cg_mat4_identity();
    double v[16];
    static const int three[] = {3, 0}, four[] = {4, 0}, six[] = {6, 0}, sixteen[] = {16, 0},
                     one_or_three[] = {1, 3, 0};
    int takes_value = strcmp(name, "center") && strcmp(name, "unit") && strcmp(name, "floor") && strcmp(name, "align");
    if (takes_value && !text) return cg_error_set(err, CG_ERR_INVALID, "--%s needs a value", name);
    if (!strcmp(name, "translate")) {
        if (numbers(name, text, v, three, "X,Y,Z", err) < 0) return CG_ERR_INVALID;
        s.kind = CG_XFORM_MATRIX, s.m = cg_mat4_translate(v[0], v[1], v[2]);
    } else if (!strcmp(name, "rotate")) {
        if (numbers(name, text, v, four, "DEG,AX,AY,AZ", err) < 0) return CG_ERR_INVALID;
        if (!(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] > 0))
            return cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': the axis is zero", name, text);
        s.kind = CG_XFORM_LINEAR, s.m = cg_xform_rotate_deg(v[0], v[1], v[2], v[3]);
    } else if (!strcmp(name, "euler")) {
        if (numbers(name, text, v, three, "RX,RY,RZ (degrees)", err) < 0) return CG_ERR_INVALID;
        s.kind = CG_XFORM_LINEAR, s.m = cg_xform_euler_xyz(v[0], v[1], v[2]);
    } else if (!strcmp(name, "quat")) {
        if (numbers(name, text, v, four, "W,X,Y,Z", err) < 0) return CG_ERR_INVALID;
        double q[4] = {v[1], v[2], v[3], v[0]}; /* cg_mat4's order: x y z w */
        if (!cg_quat_normalize(q) || !isfinite(q[0] + q[1] + q[2] + q[3]))
            return cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': a zero quaternion is no rotation", name, text);
        s.kind = CG_XFORM_LINEAR, s.m = cg_mat4_from_quat(q);
    } else if (!strcmp(name, "pivot")) {
        if (!strcmp(text, "center") || !strcmp(text, "centre")) {
            s.kind = CG_XFORM_PIVOT_CENTER;
        } else {
            if (numbers(name, text, v, three, "X,Y,Z or center", err) < 0) return CG_ERR_INVALID;
            s.kind = CG_XFORM_PIVOT, s.v[0] = v[0], s.v[1] = v[1], s.v[2] = v[2];
        }
    } else if (!strcmp(name, "scale")) {
        int n = numbers(name, text, v, one_or_three, "S or SX,SY,SZ", err);
        if (n < 0) return CG_ERR_INVALID;
        if (n == 1) v[1] = v[2] = v[0];
        s.kind = CG_XFORM_LINEAR, s.m = cg_mat4_scale(v[0], v[1], v[2]);
    } else if (!strcmp(name, "shear")) {
        if (numbers(name, text, v, six, "XY,XZ,YX,YZ,ZX,ZY", err) < 0) return CG_ERR_INVALID;
        s.kind = CG_XFORM_LINEAR, s.m = cg_xform_shear(v);
    } else if (!strcmp(name, "mirror")) {
        int axis = (text[0] == 'x' || text[0] == 'X') ? 0 : (text[0] == 'y' || text[0] == 'Y') ? 1
                 : (text[0] == 'z' || text[0] == 'Z') ? 2 : -1;
        if (axis < 0 || text[1])
            return cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': want x, y or z", name, text);
        s.kind = CG_XFORM_LINEAR, AT(s.m, axis, axis) = -1;
    } else if (!strcmp(name, "matrix")) {
        if (numbers(name, text, v, sixteen, "16 numbers, row-major", err) < 0) return CG_ERR_INVALID;
        s.kind = CG_XFORM_MATRIX;
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) AT(s.m, r, c) = v[r * 4 + c];
        if (AT(s.m, 3, 0) == 0 && AT(s.m, 3, 1) == 0 && AT(s.m, 3, 2) == 0 && AT(s.m, 3, 3) != 1 &&
            AT(s.m, 3, 3) != 0) {
            /* an affine matrix with w != 1 is the same map divided through */
            double w = AT(s.m, 3, 3);
            for (int i = 0; i < 16; i++) s.m.m[i] /= w;
        }
    } else if (!strcmp(name, "units")) {
        const char *colon = strchr(text, ':');
        char from[16] = "", to[16] = "";
        if (!colon || (size_t)(colon - text) >= sizeof from || strlen(colon + 1) >= sizeof to)
            return cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': want FROM:TO, e.g. mm:m", name, text);
        memcpy(from, text, (size_t)(colon - text));
        strcpy(to, colon + 1);
        double a = cg_xform_unit_metres(from), b = cg_xform_unit_metres(to);
        if (!a || !b)
            return cg_error_set(err, CG_ERR_INVALID, "--%s: '%s': unknown unit '%s' (um, mm, cm, dm, m, km, in, ft, yd, mi)",
                                name, text, !a ? from : to);
        double f = a / b;
        if (a == b) f = 1;
        s.kind = CG_XFORM_MATRIX, s.m = cg_mat4_scale(f, f, f);
    } else if (!strcmp(name, "center") || !strcmp(name, "centre")) {
        if (text) return cg_error_set(err, CG_ERR_INVALID, "--%s takes no value", name);
        s.kind = CG_XFORM_CENTER;
    } else if (!strcmp(name, "unit")) {
        if (text) return cg_error_set(err, CG_ERR_INVALID, "--%s takes no value", name);
        s.kind = CG_XFORM_UNIT;
    } else if (!strcmp(name, "floor")) {
        if (text) return cg_error_set(err, CG_ERR_INVALID, "--%s takes no value", name);
        s.kind = CG_XFORM_FLOOR;
    } else if (!strcmp(name, "align")) {
        if (text) return cg_error_set(err, CG_ERR_INVALID, "--%s takes no value", name);
        s.kind = CG_XFORM_ALIGN;
    } else {
        return cg_error_set(err, CG_ERR_INVALID, "unknown transformation '--%s'", name);
    }
    set_what(&s, name, text);
    return cg_xform_push(x, &s, err);
}

int cg_xform_singular(const cg_mat4 *t) {
    double mx = 0;
    if (cg_xform_is_projective(t)) {
        for (int i = 0; i < 16; i++) mx = fmax(mx, fabs(t->m[i]));
        double d = cg_mat4_determinant(t);
        return !isfinite(d) || fabs(d) <= 1e-14 * mx * mx * mx * mx;
    }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) mx = fmax(mx, fabs(AT(*t, r, c)));
    double d = det3(t);
    return !isfinite(d) || fabs(d) <= 1e-12 * mx * mx * mx;
}

cg_result cg_xform_check(const cg_xform *x, cg_error *err) {
    for (uint32_t i = 0; i < x->n; i++) {
        const cg_xform_step *s = &x->steps[i];
        if ((s->kind == CG_XFORM_MATRIX || s->kind == CG_XFORM_LINEAR) && cg_xform_singular(&s->m))
            return cg_error_set(err, CG_ERR_INVALID,
                                "%s: singular (determinant %.3g): it would flatten the mesh; "
                                "--allow-singular to do it anyway",
                                s->what, cg_xform_determinant(&s->m));
    }
    return CG_OK;
}

int cg_xform_needs_mesh(const cg_xform *x) {
    for (uint32_t i = 0; i < x->n; i++)
        if (x->steps[i].kind >= CG_XFORM_PIVOT_CENTER) return 1;
    return 0;
}

/* ---- measuring the mesh through a matrix -------------------------------- */

static inline int map_point(const cg_mat4 *t, int proj, const float *p, double out[3]) {
    double x = p[0], y = p[1], z = p[2];
    double r0 = AT(*t, 0, 0) * x + AT(*t, 0, 1) * y + AT(*t, 0, 2) * z + AT(*t, 0, 3);
    double r1 = AT(*t, 1, 0) * x + AT(*t, 1, 1) * y + AT(*t, 1, 2) * z + AT(*t, 1, 3);
    double r2 = AT(*t, 2, 0) * x + AT(*t, 2, 1) * y + AT(*t, 2, 2) * z + AT(*t, 2, 3);
    if (proj) {
        double w = AT(*t, 3, 0) * x + AT(*t, 3, 1) * y + AT(*t, 3, 2) * z + AT(*t, 3, 3);
        if (w != 0) r0 /= w, r1 /= w, r2 /= w;
    }
    out[0] = r0, out[1] = r1, out[2] = r2;
    return isfinite(r0) && isfinite(r1) && isfinite(r2);
}

static unsigned thread_count(unsigned nthreads, size_t n) {
    if (n < PAR_MIN) return 1;
    if (!nthreads) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = c > 0 ? (unsigned)c : 1;
    }
    return nthreads > CG_PARALLEL_MAX ? CG_PARALLEL_MAX : nthreads;
}

typedef struct bbox_job {
    const cg_mesh *m;
    const cg_mat4 *t;
    int proj;
    double lo[CG_PARALLEL_MAX][3], hi[CG_PARALLEL_MAX][3];
    uint32_t cnt[CG_PARALLEL_MAX];
} bbox_job;

static void bbox_task(void *ctx, unsigned k, size_t b, size_t e) {
    bbox_job *j = ctx;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, q[3];
    uint32_t n = 0;
    for (size_t v = b; v < e; v++) {
        if (!map_point(j->t, j->proj, j->m->pos + 3 * v, q)) continue;
        for (int a = 0; a < 3; a++) lo[a] = fmin(lo[a], q[a]), hi[a] = fmax(hi[a], q[a]);
        n++;
    }
    memcpy(j->lo[k], lo, sizeof lo), memcpy(j->hi[k], hi, sizeof hi), j->cnt[k] = n;
}

uint32_t cg_xform_bbox(const cg_mesh *m, const cg_mat4 *t, unsigned nthreads, double min[3], double max[3]) {
    bbox_job *j = malloc(sizeof *j);
    unsigned nt = thread_count(nthreads, m->nv);
    uint32_t n = 0;
    if (!j) { /* serial, without the per-task arrays */
        double q[3];
        for (uint32_t v = 0; v < m->nv; v++) {
            if (!map_point(t, cg_xform_is_projective(t), m->pos + 3 * v, q)) continue;
            for (int a = 0; a < 3; a++)
                min[a] = n ? fmin(min[a], q[a]) : q[a], max[a] = n ? fmax(max[a], q[a]) : q[a];
            n++;
        }
        return n;
    }
    j->m = m, j->t = t, j->proj = cg_xform_is_projective(t);
    cg_parallel_for(nt, m->nv, bbox_task, j);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (unsigned k = 0; k < nt; k++) {
        if (!j->cnt[k]) continue;
        n += j->cnt[k];
        for (int a = 0; a < 3; a++) lo[a] = fmin(lo[a], j->lo[k][a]), hi[a] = fmax(hi[a], j->hi[k][a]);
    }
    free(j);
    if (n) memcpy(min, lo, sizeof lo), memcpy(max, hi, sizeof hi);
    return n;
}

/* Cyclic Jacobi on the symmetric 3x3 a (row-major, destroyed): eigenvalues
 * in w, eigenvectors as the columns of v (row-major). */
static void jacobi3(double a[9], double w[3], double v[9]) {
    for (int i = 0; i < 9; i++) v[i] = (i % 4 == 0);
    for (int sweep = 0; sweep < 64; sweep++) {
        double off = fabs(a[1]) + fabs(a[2]) + fabs(a[5]);
        double diag = fabs(a[0]) + fabs(a[4]) + fabs(a[8]);
        if (off == 0 || off <= 1e-300 || off < 1e-18 * diag) break;
        static const int P[3] = {0, 0, 1}, Q[3] = {1, 2, 2};
        for (int k = 0; k < 3; k++) {
            int p = P[k], q = Q[k];
            double apq = a[p * 3 + q];
            if (apq == 0) continue;
            double theta = (a[q * 3 + q] - a[p * 3 + p]) / (2 * apq);
            double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
            double c = 1 / sqrt(t * t + 1), s = t * c;
            for (int r = 0; r < 3; r++) { /* a = J^T a J, columns p, q */
                double arp = a[r * 3 + p], arq = a[r * 3 + q];
                a[r * 3 + p] = c * arp - s * arq;
                a[r * 3 + q] = s * arp + c * arq;
            }
            for (int r = 0; r < 3; r++) { /* rows p, q */
                double apr = a[p * 3 + r], aqr = a[q * 3 + r];
                a[p * 3 + r] = c * apr - s * aqr;
                a[q * 3 + r] = s * apr + c * aqr;
            }
            a[p * 3 + q] = a[q * 3 + p] = 0;
            for (int r = 0; r < 3; r++) {
                double vrp = v[r * 3 + p], vrq = v[r * 3 + q];
                v[r * 3 + p] = c * vrp - s * vrq;
                v[r * 3 + q] = s * vrp + c * vrq;
            }
        }
    }
    w[0] = a[0], w[1] = a[4], w[2] = a[8];
}


/* Triangle tri's corners mapped by t into p, its area into *a; 0 when a
 * corner does not map (w = 0 under a projective t). */
static int mapped_triangle(const cg_mat4 *t, int proj, const cg_mesh *m, const uint32_t *tri, double p[3][3], double *a) {
    int ok = 1;
    for (int k = 0; k < 3; k++) ok &= map_point(t, proj, m->pos + 3 * (size_t)tri[k], p[k]);
    if (!ok) return 0;
    double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    *a = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    return 1;
}

cg_result cg_xform_pca(const cg_mesh *m, const cg_mat4 *t, double centroid[3], double axes[9], double var[3],
                       cg_error *err) {
    uint32_t *tris = NULL, ntris = 0;
    cg_result r = cg_mesh_triangle_list(m, &tris, NULL, &ntris, err);
    if (r) return r;
    int proj = cg_xform_is_projective(t);
    /* pass 1: area and centroid (each triangle's area at its centroid) */
    double area = 0, c[3] = {0, 0, 0};
    for (uint32_t i = 0; i < ntris; i++) {
        double p[3][3], a;
        if (!mapped_triangle(t, proj, m, tris + 3 * (size_t)i, p, &a)) continue;
        area += a;
        for (int d = 0; d < 3; d++) c[d] += a * (p[0][d] + p[1][d] + p[2][d]) / 3;
    }
    if (!(area > 0) || !isfinite(area)) {
        free(tris);
        return cg_error_set(err, CG_ERR_INVALID, "the surface has no area");
    }
    for (int d = 0; d < 3; d++) c[d] /= area;
    /* pass 2: central second moments, exact per triangle:
     * int_T x x^T dA = A/12 (sum_i v_i v_i^T + s s^T), s = sum_i v_i */
    double C[9] = {0};
    for (uint32_t i = 0; i < ntris; i++) {
        double p[3][3], a;
        if (!mapped_triangle(t, proj, m, tris + 3 * (size_t)i, p, &a)) continue;
        double s[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++)
            for (int d = 0; d < 3; d++) p[k][d] -= c[d], s[d] += p[k][d];
        for (int r2 = 0; r2 < 3; r2++)
            for (int c2 = r2; c2 < 3; c2++) {
                double q = s[r2] * s[c2];
                for (int k = 0; k < 3; k++) q += p[k][r2] * p[k][c2];
                C[r2 * 3 + c2] += a / 12 * q;
            }
    }
    for (int r2 = 0; r2 < 3; r2++)
        for (int c2 = 0; c2 < r2; c2++) C[r2 * 3 + c2] = C[c2 * 3 + r2];
    for (int i = 0; i < 9; i++) C[i] /= area;
    double w[3], V[9];
    jacobi3(C, w, V);
    int ord[3] = {0, 1, 2}; /* descending variance, stable */
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (w[ord[j]] > w[ord[i]]) { int tmp = ord[i]; ord[i] = ord[j]; ord[j] = tmp; }
    double e[3][3];
    for (int k = 0; k < 3; k++) {
        for (int d = 0; d < 3; d++) e[k][d] = V[d * 3 + ord[k]];
        var[k] = w[ord[k]] > 0 ? w[ord[k]] : 0;
        double len = sqrt(e[k][0] * e[k][0] + e[k][1] * e[k][1] + e[k][2] * e[k][2]);
        for (int d = 0; d < 3; d++) e[k][d] /= len;
    }
    /* pass 3: third central moments along axes 0 and 1, exact per triangle:
     * int_T u^3 dA = A/10 (sum u_i^3 + sum_{i!=j} u_i^2 u_j + u_0 u_1 u_2) */
    double m3[2] = {0, 0};
    for (uint32_t i = 0; i < ntris; i++) {
        double p[3][3], a;
        if (!mapped_triangle(t, proj, m, tris + 3 * (size_t)i, p, &a)) continue;
        for (int ax = 0; ax < 2; ax++) {
            double u[3];
            for (int k = 0; k < 3; k++)
                u[k] = (p[k][0] - c[0]) * e[ax][0] + (p[k][1] - c[1]) * e[ax][1] + (p[k][2] - c[2]) * e[ax][2];
            double q = u[0] * u[0] * u[0] + u[1] * u[1] * u[1] + u[2] * u[2] * u[2] + u[0] * u[1] * u[2];
            for (int k = 0; k < 3; k++)
                for (int l = 0; l < 3; l++)
                    if (k != l) q += u[k] * u[k] * u[l];
            m3[ax] += a / 10 * q;
        }
    }
    free(tris);
    for (int ax = 0; ax < 2; ax++) {
        double mom = m3[ax] / area, sd = sqrt(var[ax]);
        int neg;
        if (fabs(mom) > 1e-6 * sd * sd * sd) {
            neg = mom < 0;
        } else { /* symmetric along it: the largest component positive */
            int big = 0;
            for (int d = 1; d < 3; d++)
                if (fabs(e[ax][d]) > fabs(e[ax][big]) * (1 + 1e-12)) big = d;
            neg = e[ax][big] < 0;
        }
        if (neg)
            for (int d = 0; d < 3; d++) e[ax][d] = -e[ax][d];
    }
    e[2][0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
    e[2][1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
    e[2][2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
    for (int k = 0; k < 3; k++)
        for (int d = 0; d < 3; d++) axes[3 * k + d] = e[k][d];
    for (int d = 0; d < 3; d++) centroid[d] = c[d];
    return CG_OK;
}

/* ---- composing ---------------------------------------------------------- */

static int up_axis(int up) { return up == 'x' ? 0 : up == 'y' ? 1 : 2; }

cg_result cg_xform_compose(const cg_xform *x, const cg_mesh *m, unsigned nthreads, cg_mat4 *out, cg_error *err) {
    cg_mat4 P = cg_mat4_identity();
    double pivot[3] = {0, 0, 0};
    for (uint32_t i = 0; i < x->n; i++) {
        const cg_xform_step *s = &x->steps[i];
        cg_mat4 S = cg_mat4_identity();
        double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        if (s->kind >= CG_XFORM_PIVOT_CENTER) {
            if (!m) return cg_error_set(err, CG_ERR_INVALID, "%s needs the mesh", s->what);
            if (s->kind != CG_XFORM_ALIGN && !cg_xform_bbox(m, &P, nthreads, lo, hi))
                return cg_error_set(err, CG_ERR_INVALID, "%s: the mesh has no finite vertices", s->what);
        }
        switch (s->kind) {
        case CG_XFORM_MATRIX:
            S = s->m;
            break;
        case CG_XFORM_LINEAR: {
            cg_mat4 a = cg_mat4_translate(-pivot[0], -pivot[1], -pivot[2]);
            cg_mat4 b = cg_mat4_translate(pivot[0], pivot[1], pivot[2]);
            cg_mat4 la = cg_mat4_mul(&s->m, &a);
            S = cg_mat4_mul(&b, &la);
            break;
        }
        case CG_XFORM_PIVOT:
            memcpy(pivot, s->v, sizeof pivot);
            break;
        case CG_XFORM_PIVOT_CENTER:
            for (int d = 0; d < 3; d++) pivot[d] = 0.5 * (lo[d] + hi[d]);
            break;
        case CG_XFORM_CENTER:
            S = cg_mat4_translate(-0.5 * (lo[0] + hi[0]), -0.5 * (lo[1] + hi[1]), -0.5 * (lo[2] + hi[2]));
            break;
        case CG_XFORM_UNIT: {
            double side = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
            if (!(side > 0) || !isfinite(side))
                return cg_error_set(err, CG_ERR_INVALID, "%s: the mesh has no extent (one point)", s->what);
            double k = 1 / side;
            cg_mat4 sc = cg_mat4_scale(k, k, k);
            cg_mat4 tr = cg_mat4_translate(0.5 - k * 0.5 * (lo[0] + hi[0]), 0.5 - k * 0.5 * (lo[1] + hi[1]),
                                           0.5 - k * 0.5 * (lo[2] + hi[2]));
            S = cg_mat4_mul(&tr, &sc);
            break;
        }
        case CG_XFORM_FLOOR: {
            int a = up_axis(x->up);
            double d[3] = {0, 0, 0};
            d[a] = -lo[a];
            S = cg_mat4_translate(d[0], d[1], d[2]);
            break;
        }
        case CG_XFORM_ALIGN: {
            double c[3], e[9], var[3];
            cg_error e2 = {0};
            cg_result r = cg_xform_pca(m, &P, c, e, var, &e2);
            if (r) return cg_error_set(err, r, "%s%s%s", r == CG_ERR_INVALID ? s->what : "",
                                       r == CG_ERR_INVALID ? ": " : "", e2.msg);
            cg_mat4 R = cg_mat4_identity();
            for (int k = 0; k < 3; k++)
                for (int d = 0; d < 3; d++) AT(R, k, d) = e[3 * k + d];
            cg_mat4 tr = cg_mat4_translate(-c[0], -c[1], -c[2]);
            S = cg_mat4_mul(&R, &tr);
            break;
        }
        }
        P = cg_mat4_mul(&S, &P);
    }
    *out = P;
    return CG_OK;
}

/* ---- applying ----------------------------------------------------------- */

typedef struct apply_job {
    cg_mesh *m;
    const cg_mat4 *t;
    int proj;
    double nm[9]; /* affine: sign(det) * cofactor matrix, row-major */
    double sign;  /* projective: the sign of det */
    int flip;
    double wlo[CG_PARALLEL_MAX], whi[CG_PARALLEL_MAX];
    uint32_t wbad[CG_PARALLEL_MAX]; /* first vertex with w == 0, or UINT32_MAX */
} apply_job;

static void cofactor3(const double A[9], double C[9]) { /* row-major in and out */
    C[0] = A[4] * A[8] - A[5] * A[7], C[1] = A[5] * A[6] - A[3] * A[8], C[2] = A[3] * A[7] - A[4] * A[6];
    C[3] = A[2] * A[7] - A[1] * A[8], C[4] = A[0] * A[8] - A[2] * A[6], C[5] = A[1] * A[6] - A[0] * A[7];
    C[6] = A[1] * A[5] - A[2] * A[4], C[7] = A[2] * A[3] - A[0] * A[5], C[8] = A[0] * A[4] - A[1] * A[3];
}

static void w_task(void *ctx, unsigned k, size_t b, size_t e) {
    apply_job *j = ctx;
    const cg_mat4 *t = j->t;
    double lo = INFINITY, hi = -INFINITY;
    uint32_t bad = UINT32_MAX;
    for (size_t v = b; v < e; v++) {
        const float *p = j->m->pos + 3 * v;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) continue;
        double w = AT(*t, 3, 0) * p[0] + AT(*t, 3, 1) * p[1] + AT(*t, 3, 2) * p[2] + AT(*t, 3, 3);
        if (w == 0 && bad == UINT32_MAX) bad = (uint32_t)v;
        lo = fmin(lo, w), hi = fmax(hi, w);
    }
    j->wlo[k] = lo, j->whi[k] = hi, j->wbad[k] = bad;
}

static void apply_task(void *ctx, unsigned k, size_t b, size_t e) {
    (void)k;
    apply_job *j = ctx;
    cg_mesh *m = j->m;
    const cg_mat4 *t = j->t;
    for (size_t v = b; v < e; v++) {
        float *p = m->pos + 3 * v;
        double x = p[0], y = p[1], z = p[2];
        double q[3], w = 1;
        for (int r = 0; r < 3; r++) q[r] = AT(*t, r, 0) * x + AT(*t, r, 1) * y + AT(*t, r, 2) * z + AT(*t, r, 3);
        if (j->proj) {
            w = AT(*t, 3, 0) * x + AT(*t, 3, 1) * y + AT(*t, 3, 2) * z + AT(*t, 3, 3);
            if (w != 0) q[0] /= w, q[1] /= w, q[2] /= w;
        }
        p[0] = (float)q[0], p[1] = (float)q[1], p[2] = (float)q[2];
        if (!m->nrm) continue;
        float *n = m->nrm + 3 * v;
        double nm[9], r[3];
        const double *M = j->nm;
        if (j->proj) { /* the Jacobian's normal matrix at this vertex: J' = A - p' c^T */
            double J[9], C[9];
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++) J[a * 3 + c] = AT(*t, a, c) - q[a] * AT(*t, 3, c);
            cofactor3(J, C);
            for (int i = 0; i < 9; i++) nm[i] = j->sign * C[i];
            M = nm;
        }
        for (int a = 0; a < 3; a++) r[a] = M[a * 3 + 0] * n[0] + M[a * 3 + 1] * n[1] + M[a * 3 + 2] * n[2];
        double len = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (len > 0 && isfinite(len)) n[0] = (float)(r[0] / len), n[1] = (float)(r[1] / len), n[2] = (float)(r[2] / len);
        else n[0] = n[1] = n[2] = 0;
    }
}

cg_result cg_xform_apply(cg_mesh *m, const cg_mat4 *t, unsigned nthreads, cg_xform_stats *stats, cg_error *err) {
    apply_job *j = calloc(1, sizeof *j);
    if (!j) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    j->m = m, j->t = t, j->proj = cg_xform_is_projective(t);
    unsigned nt = thread_count(nthreads, m->nv);
    double det = cg_xform_determinant(t);
    j->sign = det < 0 ? -1 : 1;
    j->flip = det < 0;
    if (j->proj && m->nv) {
        cg_parallel_for(nt, m->nv, w_task, j);
        double lo = INFINITY, hi = -INFINITY;
        uint32_t bad = UINT32_MAX;
        for (unsigned k = 0; k < nt; k++) {
            lo = fmin(lo, j->wlo[k]), hi = fmax(hi, j->whi[k]);
            if (bad == UINT32_MAX) bad = j->wbad[k];
        }
        if (bad != UINT32_MAX || (lo < 0 && hi > 0) || !isfinite(lo) || !isfinite(hi)) {
            free(j);
            if (bad != UINT32_MAX)
                return cg_error_set(err, CG_ERR_INVALID,
                                    "the projective matrix sends vertex %u to w = 0 (to infinity)", bad);
            if (lo < 0 && hi > 0)
                return cg_error_set(err, CG_ERR_INVALID,
                                    "the projective matrix gives w from %.3g to %.3g: the mesh would be torn "
                                    "through the plane at infinity", lo, hi);
        }
    }
    if (!j->proj) {
        double A[9], C[9];
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 3; c++) A[a * 3 + c] = AT(*t, a, c);
        cofactor3(A, C);
        for (int i = 0; i < 9; i++) j->nm[i] = j->sign * C[i];
    }
    cg_parallel_for(nt, m->nv, apply_task, j);
    if (j->flip) {
        for (uint32_t f = 0; f < m->nf; f++) {
            uint32_t n = cg_mesh_face_size(m, f);
            uint32_t *c = m->corners + (m->offsets ? m->offsets[f] : 3u * f);
            for (uint32_t a = 1, b = n - 1; a < b; a++, b--) {
                uint32_t tmp = c[a];
                c[a] = c[b], c[b] = tmp;
            }
        }
    }
    if (stats) stats->det = det, stats->flipped = j->flip, stats->projective = j->proj;
    free(j);
    return CG_OK;
}
