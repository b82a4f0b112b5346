/* gen_nurbs.c - B-spline / NURBS evaluation (Piegl & Tiller, The NURBS Book,
 * A2.1, A2.2, A4.1, A4.3), the exact circle and sphere, the control file. */
#include "cg_nurbs.h"
#include "cg_json.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The knot k of a direction with n points and degree p (NULL: clamped uniform). */
static double knot(const double *U, uint32_t n, uint32_t p, uint32_t k) {
    if (U) return U[k];
    if (k <= p) return 0;
    if (k >= n) return 1;
    return (double)(k - p) / (double)(n - p);
}

/* A2.1 FindSpan: the span index s with U[s] <= t < U[s+1], p <= s <= n-1. */
static uint32_t find_span(const double *U, uint32_t n, uint32_t p, double t) {
    if (t >= knot(U, n, p, n)) {
        uint32_t s = n - 1;
        while (s > p && knot(U, n, p, s) >= knot(U, n, p, n)) s--; /* last non-empty span */
        return s;
    }
    if (t <= knot(U, n, p, p)) {
        uint32_t s = p;
        while (s + 1 < n && knot(U, n, p, s + 1) <= t) s++;
        return s;
    }
    uint32_t lo = p, hi = n;
    uint32_t mid = (lo + hi) / 2;
    while (t < knot(U, n, p, mid) || t >= knot(U, n, p, mid + 1)) {
        if (t < knot(U, n, p, mid)) hi = mid;
        else lo = mid;
        mid = (lo + hi) / 2;
    }
    return mid;
}

/* A2.2 BasisFuns: N[0..p] of the p+1 functions non-zero on span s. */
static void basis(const double *U, uint32_t n, uint32_t p, uint32_t s, double t, double *N) {
    double left[CG_NURBS_MAX_DEGREE + 1], right[CG_NURBS_MAX_DEGREE + 1];
    N[0] = 1;
    for (uint32_t j = 1; j <= p; j++) {
        left[j] = t - knot(U, n, p, s + 1 - j);
        right[j] = knot(U, n, p, s + j) - t;
        double saved = 0;
        for (uint32_t r = 0; r < j; r++) {
            double den = right[r + 1] + left[j - r];
            double tmp = den != 0 ? N[r] / den : 0;
            N[r] = saved + right[r + 1] * tmp;
            saved = left[j - r] * tmp;
        }
        N[j] = saved;
    }
}

static double clampd(double t, double lo, double hi) { return t < lo ? lo : t > hi ? hi : t; }

void cg_nurbs_surface_domain(const cg_nurbs_surface *s, int dir, double *lo, double *hi) {
    *lo = knot(s->knots[dir], s->n[dir], s->degree[dir], s->degree[dir]);
    *hi = knot(s->knots[dir], s->n[dir], s->degree[dir], s->n[dir]);
}

void cg_nurbs_surface_point(const cg_nurbs_surface *s, double u, double v, double out[3]) {
    uint32_t p = s->degree[0], q = s->degree[1], nu = s->n[0], nv = s->n[1];
    double lo, hi;
    cg_nurbs_surface_domain(s, 0, &lo, &hi), u = clampd(u, lo, hi);
    cg_nurbs_surface_domain(s, 1, &lo, &hi), v = clampd(v, lo, hi);
    uint32_t su = find_span(s->knots[0], nu, p, u), sv = find_span(s->knots[1], nv, q, v);
    double Nu[CG_NURBS_MAX_DEGREE + 1], Nv[CG_NURBS_MAX_DEGREE + 1];
    basis(s->knots[0], nu, p, su, u, Nu);
    basis(s->knots[1], nv, q, sv, v, Nv);
    /* A4.3: the homogeneous point, then the projection */
    double h[4] = {0, 0, 0, 0};
    for (uint32_t a = 0; a <= p; a++)
        for (uint32_t b = 0; b <= q; b++) {
            const double *c = s->ctrl + 4 * ((size_t)(su - p + a) * nv + (sv - q + b));
            double w = Nu[a] * Nv[b] * c[3];
            h[0] += w * c[0], h[1] += w * c[1], h[2] += w * c[2], h[3] += w;
        }
    for (int k = 0; k < 3; k++) out[k] = h[k] / h[3];
}

void cg_nurbs_curve_domain(const cg_nurbs_curve *c, double *lo, double *hi) {
    *lo = knot(c->knots, c->n, c->degree, c->degree);
    *hi = knot(c->knots, c->n, c->degree, c->n);
}

void cg_nurbs_curve_point(const cg_nurbs_curve *c, double t, double out[3]) {
    double lo, hi;
    cg_nurbs_curve_domain(c, &lo, &hi);
    t = clampd(t, lo, hi);
    uint32_t p = c->degree, s = find_span(c->knots, c->n, p, t);
    double N[CG_NURBS_MAX_DEGREE + 1], h[4] = {0, 0, 0, 0};
    basis(c->knots, c->n, p, s, t, N);
    for (uint32_t a = 0; a <= p; a++) { /* A4.1 */
        const double *q = c->ctrl + 4 * (size_t)(s - p + a);
        double w = N[a] * q[3];
        h[0] += w * q[0], h[1] += w * q[1], h[2] += w * q[2], h[3] += w;
    }
    for (int k = 0; k < 3; k++) out[k] = h[k] / h[3];
}

static cg_result check_dir(const char *what, uint32_t p, uint32_t n, const double *U, cg_error *err) {
    if (p < 1 || p > CG_NURBS_MAX_DEGREE)
        return cg_error_set(err, CG_ERR_INVALID, "degree %u%s: must be 1..%d", p, what, CG_NURBS_MAX_DEGREE);
    if (n < p + 1)
        return cg_error_set(err, CG_ERR_INVALID, "size %u%s: a degree %u NURBS needs at least %u control points",
                            n, what, p, p + 1);
    if (U) {
        for (uint32_t k = 0; k < n + p + 1; k++) {
            if (!isfinite(U[k])) return cg_error_set(err, CG_ERR_INVALID, "knot %u%s: not finite", k, what);
            if (k && U[k] < U[k - 1])
                return cg_error_set(err, CG_ERR_INVALID, "knot %u%s %g: the knots must not decrease (%g before it)",
                                    k, what, U[k], U[k - 1]);
        }
        for (uint32_t k = 0; k + p + 1 < n + p + 1; k++)
            if (U[k + p + 1] == U[k])
                return cg_error_set(err, CG_ERR_INVALID, "knot %u%s %g: more than degree %u equal knots", k, what, U[k], p);
        if (!(U[n] > U[p]))
            return cg_error_set(err, CG_ERR_INVALID, "knots%s: the domain [%g, %g] is empty", what, U[p], U[n]);
    }
    return CG_OK;
}

static cg_result check_ctrl(const double *c, uint32_t n, uint32_t nv, cg_error *err) {
    for (uint32_t i = 0; i < n; i++) {
        const double *q = c + 4 * (size_t)i;
        if (!isfinite(q[0]) || !isfinite(q[1]) || !isfinite(q[2]))
            return nv ? cg_error_set(err, CG_ERR_INVALID, "control point (%u, %u): a coordinate is not finite", i / nv, i % nv)
                      : cg_error_set(err, CG_ERR_INVALID, "control point %u: a coordinate is not finite", i);
        if (!(q[3] > 0) || !isfinite(q[3]))
            return nv ? cg_error_set(err, CG_ERR_INVALID, "weight %g of control point (%u, %u): must be > 0", q[3], i / nv, i % nv)
                      : cg_error_set(err, CG_ERR_INVALID, "weight %g of control point %u: must be > 0", q[3], i);
    }
    return CG_OK;
}

cg_result cg_nurbs_surface_check(const cg_nurbs_surface *s, cg_error *err) {
    cg_result r;
    if ((r = check_dir(" (u)", s->degree[0], s->n[0], s->knots[0], err))) return r;
    if ((r = check_dir(" (v)", s->degree[1], s->n[1], s->knots[1], err))) return r;
    return check_ctrl(s->ctrl, s->n[0] * s->n[1], s->n[1], err);
}

cg_result cg_nurbs_curve_check(const cg_nurbs_curve *c, cg_error *err) {
    cg_result r = check_dir("", c->degree, c->n, c->knots, err);
    return r ? r : check_ctrl(c->ctrl, c->n, 0, err);
}

void cg_nurbs_surface_free(cg_nurbs_surface *s) {
    free(s->ctrl), free(s->knots[0]), free(s->knots[1]);
    memset(s, 0, sizeof *s);
}

void cg_nurbs_curve_free(cg_nurbs_curve *c) {
    free(c->ctrl), free(c->knots);
    memset(c, 0, sizeof *c);
}

/* The 9-point circle of radius 1 (NURBS Book Ex. 7.2): corners of the
 * square with weight sqrt(2)/2, edge midpoints with weight 1. */
static const double circ9[9][3] = {{1, 0, 1}, {1, 1, M_SQRT1_2}, {0, 1, 1},  {-1, 1, M_SQRT1_2}, {-1, 0, 1},
                                   {-1, -1, M_SQRT1_2}, {0, -1, 1}, {1, -1, M_SQRT1_2}, {1, 0, 1}};
static const double circ9_knots[12] = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};

cg_result cg_nurbs_circle(double r, cg_nurbs_curve *out, cg_error *err) {
    memset(out, 0, sizeof *out);
    out->degree = 2, out->n = 9;
    out->ctrl = malloc(4 * 9 * sizeof(double));
    out->knots = malloc(12 * sizeof(double));
    if (!out->ctrl || !out->knots) {
        cg_nurbs_curve_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < 9; i++) {
        double *q = out->ctrl + 4 * i;
        q[0] = r * circ9[i][0], q[1] = r * circ9[i][1], q[2] = 0, q[3] = circ9[i][2];
    }
    memcpy(out->knots, circ9_knots, sizeof circ9_knots);
    return CG_OK;
}

cg_result cg_nurbs_sphere(double r, cg_nurbs_surface *out, cg_error *err) {
    /* the half circle in the (x, z) plane from the south to the north pole:
     * (0,-r) (r,-r) (r,0) (r,r) (0,r), weights 1 s 1 s 1, knots 0 0 0 .5 .5 1 1 1 */
    static const double half[5][3] = {{0, -1, 1}, {1, -1, M_SQRT1_2}, {1, 0, 1}, {1, 1, M_SQRT1_2}, {0, 1, 1}};
    static const double half_knots[8] = {0, 0, 0, 0.5, 0.5, 1, 1, 1};
    memset(out, 0, sizeof *out);
    out->degree[0] = out->degree[1] = 2;
    out->n[0] = 5, out->n[1] = 9;
    out->ctrl = malloc(4 * 45 * sizeof(double));
    out->knots[0] = malloc(8 * sizeof(double));
    out->knots[1] = malloc(12 * sizeof(double));
    if (!out->ctrl || !out->knots[0] || !out->knots[1]) {
        cg_nurbs_surface_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 9; j++) { /* revolved: x = rho cos, y = rho sin, weight the product */
            double *q = out->ctrl + 4 * (i * 9 + j);
            q[0] = r * half[i][0] * circ9[j][0];
            q[1] = r * half[i][0] * circ9[j][1];
            q[2] = r * half[i][1];
            q[3] = half[i][2] * circ9[j][2];
        }
    memcpy(out->knots[0], half_knots, sizeof half_knots);
    memcpy(out->knots[1], circ9_knots, sizeof circ9_knots);
    return CG_OK;
}

/* ---- the control file ------------------------------------------------------- */

typedef struct rd {
    const char *p, *e, *name;
    unsigned long line;
} rd;

/* The next logical line's start and end (comments and blanks skipped); 0 at the end. */
static int next_line(rd *r, const char **b, const char **e) {
    while (r->p < r->e) {
        const char *s = r->p, *q = memchr(s, '\n', (size_t)(r->e - s));
        if (!q) q = r->e;
        r->p = q < r->e ? q + 1 : q;
        r->line++;
        const char *h = memchr(s, '#', (size_t)(q - s));
        if (h) q = h;
        while (s < q && isspace((unsigned char)*s)) s++;
        while (q > s && isspace((unsigned char)q[-1])) q--;
        if (s < q) {
            *b = s, *e = q;
            return 1;
        }
    }
    return 0;
}

/* Numbers of [b, e) (spaces or commas between) into v (at most max); count, or -1 on a bad token. */
static int numbers(const char *b, const char *e, double *v, int max) {
    char buf[512];
    size_t len = (size_t)(e - b);
    if (len >= sizeof buf) return -1;
    memcpy(buf, b, len);
    buf[len] = 0;
    int n = 0;
    char *s = buf;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == ',' || *s == '\r') s++;
        if (!*s) return n;
        if (n == max) return -1;
        char *q;
        v[n] = strtod(s, &q);
        if (q == s || !(*q == 0 || *q == ' ' || *q == '\t' || *q == ',' || *q == '\r')) return -1;
        n++, s = q;
    }
}

static int keyword(const char *b, const char *e, const char *k, const char **rest) {
    size_t n = strlen(k);
    if ((size_t)(e - b) < n || memcmp(b, k, n) || (b + n < e && !isspace((unsigned char)b[n]))) return 0;
    *rest = b + n;
    return 1;
}

/* The JSON form: {"degree": [P, Q], "points": [[[x,y,z(,w)], ...], ...], "knots": [[...], [...]]} */
static cg_result parse_json(const char *text, size_t len, const char *name, char kind, cg_nurbs_surface *out,
                            cg_error *err) {
    cg_json_doc d;
    cg_result r = cg_json_parse((const uint8_t *)text, len, name, 0, &d, err);
    if (r) return r;
    const cg_json_value *root = cg_json_root(&d), *pts = cg_json_get(&d, root, "points");
    const cg_json_value *deg = cg_json_get(&d, root, "degree"), *kn = cg_json_get(&d, root, "knots");
#define JFAIL(code, ...) do { r = cg_error_set(err, code, __VA_ARGS__); goto done; } while (0)
    if (!root || root->type != CG_JSON_OBJECT) JFAIL(CG_ERR_PARSE, "%s: expected a JSON object", name);
    for (uint32_t i = 0; i < root->len; i++) {
        const char *k = cg_json_key(&d, cg_json_at(&d, root, i));
        if (strcmp(k, "points") && strcmp(k, "degree") && strcmp(k, "knots"))
            JFAIL(CG_ERR_PARSE, "%s: unknown member \"%s\" (points, degree, knots)", name, k);
    }
    if (!pts || pts->type != CG_JSON_ARRAY || !pts->len || pts->len > 4096)
        JFAIL(CG_ERR_PARSE, "%s: points: expected an array of 1..4096 rows of points", name);
    const cg_json_value *row0 = cg_json_at(&d, pts, 0);
    if (row0->type != CG_JSON_ARRAY || !row0->len || row0->len > 4096)
        JFAIL(CG_ERR_PARSE, "%s: points[0]: expected an array of points", name);
    out->n[0] = pts->len, out->n[1] = row0->len;
    if (!(out->ctrl = malloc(4 * (size_t)out->n[0] * out->n[1] * sizeof(double)))) JFAIL(CG_ERR_NOMEM, "%s: out of memory", name);
    for (uint32_t i = 0; i < out->n[0]; i++) {
        const cg_json_value *row = cg_json_at(&d, pts, i);
        if (row->type != CG_JSON_ARRAY || row->len != out->n[1])
            JFAIL(CG_ERR_PARSE, "%s: points[%u]: expected %u points, like points[0]", name, i, out->n[1]);
        for (uint32_t j = 0; j < out->n[1]; j++) {
            const cg_json_value *p = cg_json_at(&d, row, j);
            if (p->type != CG_JSON_ARRAY || (p->len != 3 && p->len != 4))
                JFAIL(CG_ERR_PARSE, "%s: points[%u][%u]: expected [x, y, z] or [x, y, z, w]", name, i, j);
            double *q = out->ctrl + 4 * ((size_t)i * out->n[1] + j);
            q[3] = 1;
            for (uint32_t c = 0; c < p->len; c++) {
                const cg_json_value *x = cg_json_at(&d, p, c);
                if (x->type != CG_JSON_NUMBER) JFAIL(CG_ERR_PARSE, "%s: points[%u][%u][%u]: not a number", name, i, j, c);
                q[c] = x->num;
            }
            if (p->len == 4 && kind != 'n' && q[3] != 1)
                JFAIL(CG_ERR_PARSE, "%s: points[%u][%u]: weights belong to a NURBS (cg-gen nurbs)", name, i, j);
        }
    }
    if (kind == 'z') {
        if (deg || kn) JFAIL(CG_ERR_PARSE, "%s: a Bezier patch has no degree or knots (its degree is size - 1)", name);
        if (out->n[0] < 2 || out->n[1] < 2)
            JFAIL(CG_ERR_INVALID, "size %u %u: a Bezier patch needs at least 2 x 2 control points", out->n[0], out->n[1]);
        out->degree[0] = out->n[0] - 1, out->degree[1] = out->n[1] - 1;
    } else {
        if (!deg || deg->type != CG_JSON_ARRAY || deg->len != 2)
            JFAIL(CG_ERR_PARSE, "%s: degree: expected [P, Q]", name);
        for (int k = 0; k < 2; k++) {
            const cg_json_value *x = cg_json_at(&d, deg, (uint32_t)k);
            if (x->type != CG_JSON_NUMBER || x->num != floor(x->num)) JFAIL(CG_ERR_PARSE, "%s: degree[%d]: expected an integer", name, k);
            if (x->num < 1 || x->num > CG_NURBS_MAX_DEGREE) JFAIL(CG_ERR_INVALID, "degree %g: must be 1..%d", x->num, CG_NURBS_MAX_DEGREE);
            out->degree[k] = (uint32_t)x->num;
        }
    }
    if (kn) {
        if (kn->type != CG_JSON_ARRAY || kn->len != 2) JFAIL(CG_ERR_PARSE, "%s: knots: expected [[u knots], [v knots]]", name);
        for (int k = 0; k < 2; k++) {
            const cg_json_value *a = cg_json_at(&d, kn, (uint32_t)k);
            uint32_t need = out->n[k] + out->degree[k] + 1;
            if (a->type != CG_JSON_ARRAY) JFAIL(CG_ERR_PARSE, "%s: knots[%d]: expected an array", name, k);
            if (a->len != need)
                JFAIL(CG_ERR_INVALID, "knots-%c: %u knots, size %u and degree %u need %u", k ? 'v' : 'u', a->len, out->n[k], out->degree[k], need);
            if (!(out->knots[k] = malloc(need * sizeof(double)))) JFAIL(CG_ERR_NOMEM, "%s: out of memory", name);
            for (uint32_t i = 0; i < need; i++) {
                const cg_json_value *x = cg_json_at(&d, a, i);
                if (x->type != CG_JSON_NUMBER) JFAIL(CG_ERR_PARSE, "%s: knots[%d][%u]: not a number", name, k, i);
                out->knots[k][i] = x->num;
            }
        }
    }
    r = cg_nurbs_surface_check(out, err);
done:
#undef JFAIL
    cg_json_free(&d);
    if (r) cg_nurbs_surface_free(out);
    return r;
}

cg_result cg_nurbs_surface_parse(const char *text, size_t len, const char *name, char kind, cg_nurbs_surface *out,
                                 cg_error *err) {
    memset(out, 0, sizeof *out);
    size_t k = 0;
    while (k < len && isspace((unsigned char)text[k])) k++;
    if (k < len && text[k] == '{') return parse_json(text, len, name, kind, out, err);
    rd r = {text, text + len, name, 0};
    const char *b, *e, *rest;
    int have_size = 0, have_degree = 0;
    double *kn[2] = {NULL, NULL};
    uint32_t nkn[2] = {0, 0};
    size_t npts = 0, need = 0;
    cg_result res = CG_OK;
#define FAIL(code, ...) do { res = cg_error_set(err, code, __VA_ARGS__); goto fail; } while (0)
    while (next_line(&r, &b, &e)) {
        double v[4];
        if (keyword(b, e, "degree", &rest)) {
            int n = numbers(rest, e, v, 2);
            if (n < 1 || v[0] != floor(v[0]) || (n == 2 && v[1] != floor(v[1])))
                FAIL(CG_ERR_PARSE, "%s:%lu: degree: expected one or two integers", name, r.line);
            if (kind == 'z') FAIL(CG_ERR_PARSE, "%s:%lu: a Bezier patch has no degree line (it is size - 1)", name, r.line);
            if (v[0] < 1 || v[0] > CG_NURBS_MAX_DEGREE || (n == 2 && (v[1] < 1 || v[1] > CG_NURBS_MAX_DEGREE)))
                FAIL(CG_ERR_INVALID, "degree %g: must be 1..%d", n == 2 && (v[0] >= 1 && v[0] <= CG_NURBS_MAX_DEGREE) ? v[1] : v[0], CG_NURBS_MAX_DEGREE);
            out->degree[0] = (uint32_t)v[0], out->degree[1] = n == 2 ? (uint32_t)v[1] : (uint32_t)v[0];
            have_degree = 1;
        } else if (keyword(b, e, "size", &rest)) {
            int n = numbers(rest, e, v, 2);
            if (n < 1 || v[0] != floor(v[0]) || v[0] < 1 || v[0] > 4096 || (n == 2 && (v[1] != floor(v[1]) || v[1] < 1 || v[1] > 4096)))
                FAIL(CG_ERR_PARSE, "%s:%lu: size: expected one or two integers 1..4096", name, r.line);
            if (have_size) FAIL(CG_ERR_PARSE, "%s:%lu: a second size line", name, r.line);
            out->n[0] = (uint32_t)v[0], out->n[1] = n == 2 ? (uint32_t)v[1] : 1;
            need = (size_t)out->n[0] * out->n[1];
            if (!(out->ctrl = malloc(4 * need * sizeof(double)))) FAIL(CG_ERR_NOMEM, "%s: out of memory", name);
            have_size = 1;
        } else if (keyword(b, e, "knots-u", &rest) || keyword(b, e, "knots-v", &rest)) {
            int d = b[6] == 'v';
            if (kind == 'z') FAIL(CG_ERR_PARSE, "%s:%lu: a Bezier patch has no knots", name, r.line);
            if (kn[d]) FAIL(CG_ERR_PARSE, "%s:%lu: a second knots-%c line", name, r.line, d ? 'v' : 'u');
            if (!(kn[d] = malloc(8192 * sizeof(double)))) FAIL(CG_ERR_NOMEM, "%s: out of memory", name);
            /* long knot vectors: parse token by token */
            const char *s = rest;
            nkn[d] = 0;
            while (s < e) {
                while (s < e && (isspace((unsigned char)*s) || *s == ',')) s++;
                if (s >= e) break;
                const char *t = s;
                while (t < e && !isspace((unsigned char)*t) && *t != ',') t++;
                double x;
                if (numbers(s, t, &x, 1) != 1 || nkn[d] == 8192)
                    FAIL(CG_ERR_PARSE, "%s:%lu: knots-%c: bad number '%.*s'", name, r.line, d ? 'v' : 'u', (int)(t - s > 40 ? 40 : t - s), s);
                kn[d][nkn[d]++] = x;
                s = t;
            }
        } else if (isdigit((unsigned char)*b) || *b == '-' || *b == '+' || *b == '.') {
            if (!have_size) FAIL(CG_ERR_PARSE, "%s:%lu: a control point before the size line", name, r.line);
            int n = numbers(b, e, v, 4);
            if (n < 3) FAIL(CG_ERR_PARSE, "%s:%lu: expected X Y Z [W]", name, r.line);
            if (n == 4 && kind != 'n' && v[3] != 1)
                FAIL(CG_ERR_PARSE, "%s:%lu: weights belong to a NURBS (cg-gen nurbs), not a %s patch", name, r.line, kind == 'z' ? "Bezier" : "B-spline");
            if (npts == need) FAIL(CG_ERR_PARSE, "%s:%lu: more than the %zu control points of size %u %u", name, r.line, need, out->n[0], out->n[1]);
            double *q = out->ctrl + 4 * npts++;
            q[0] = v[0], q[1] = v[1], q[2] = v[2], q[3] = n == 4 ? v[3] : 1;
        } else {
            FAIL(CG_ERR_PARSE, "%s:%lu: unknown line '%.*s'", name, r.line, (int)(e - b > 40 ? 40 : e - b), b);
        }
    }
    if (!have_size) FAIL(CG_ERR_PARSE, "%s: no size line", name);
    if (npts != need) FAIL(CG_ERR_PARSE, "%s: %zu control points, size %u %u needs %zu", name, npts, out->n[0], out->n[1], need);
    if (kind == 'z') {
        out->degree[0] = out->n[0] - 1, out->degree[1] = out->n[1] > 1 ? out->n[1] - 1 : 1;
        if (out->n[0] < 2 || out->n[1] < 2)
            FAIL(CG_ERR_INVALID, "size %u %u: a Bezier patch needs at least 2 x 2 control points", out->n[0], out->n[1]);
    } else if (!have_degree) {
        FAIL(CG_ERR_PARSE, "%s: no degree line", name);
    }
    for (int d = 0; d < 2; d++)
        if (kn[d]) {
            if (nkn[d] != out->n[d] + out->degree[d] + 1)
                FAIL(CG_ERR_INVALID, "knots-%c: %u knots, size %u and degree %u need %u", d ? 'v' : 'u', nkn[d], out->n[d],
                     out->degree[d], out->n[d] + out->degree[d] + 1);
            out->knots[d] = kn[d], kn[d] = NULL;
        }
    if ((res = cg_nurbs_surface_check(out, err))) goto fail;
    return CG_OK;
fail:
#undef FAIL
    free(kn[0]), free(kn[1]);
    cg_nurbs_surface_free(out);
    return res;
}
