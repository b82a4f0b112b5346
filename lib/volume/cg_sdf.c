/* cg_sdf.c - SDF node arena, builders, compilation to a postfix program,
 * the block interpreter, bounds and exactness (cg_sdf.h has the maths). */
#include "cg_sdf.h"
#include "sdf_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Points per interpreter block: the stacks below are BLK wide, 32 KiB in
 * all at BLK 8, small enough for any thread's stack. */
#define BLK 8
/* A tree sharing subtrees (a DAG) expands when compiled; refuse beyond this. */
#define MAX_PROG (1u << 24)

enum { OP_XF_END = 1000 };
static const double DEG = 3.14159265358979323846 / 180.0;

struct cg_sdf_instr {
    int op;       /* a cg_sdf_kind, or OP_XF_END */
    uint32_t ext; /* CG_SDF_EXTERNAL */
    double prm[13];
};

void cg_sdf_init(cg_sdf *s) {
    memset(s, 0, sizeof *s);
    s->root = -1;
}

void cg_sdf_free(cg_sdf *s) {
    if (!s) return;
    for (uint32_t i = 0; i < s->next; i++) free(s->ext[i].name);
    free(s->ext);
    free(s->nodes);
    free(s->prog);
    cg_sdf_init(s);
}

/* ---- argument checks (shared with the parser for its column messages) ---- */

const char *cg_sdf_arg_problem(int what, const double *v, int n, int *bad) {
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) { *bad = i; return "number is not finite"; }
#define POS(i, msg) do { if (!(v[i] > 0)) { *bad = (i); return msg; } } while (0)
    switch (what) {
    case CG_SDF_SPHERE: POS(0, "radius must be positive"); break;
    case CG_SDF_BOX: for (int i = 0; i < 3; i++) POS(i, "size must be positive"); break;
    case CG_SDF_ROUNDBOX:
        for (int i = 0; i < 3; i++) POS(i, "size must be positive");
        POS(3, "radius must be positive");
        if (2 * v[3] > fmin(v[0], fmin(v[1], v[2]))) { *bad = 3; return "radius must be at most half the smallest size"; }
        break;
    case CG_SDF_TORUS: POS(0, "major radius must be positive"); POS(1, "minor radius must be positive"); break;
    case CG_SDF_CAPSULE: POS(6, "radius must be positive"); break;
    case CG_SDF_CYLINDER: case CG_SDF_CONE: POS(0, "radius must be positive"); POS(1, "height must be positive"); break;
    case CG_SDF_PLANE:
        if (v[0] == 0 && v[1] == 0 && v[2] == 0) { *bad = 0; return "normal must not be zero"; }
        break;
    case CG_SDF_ELLIPSOID: for (int i = 0; i < 3; i++) POS(i, "semi-axis must be positive"); break;
    case CG_SDF_SMOOTH_UNION: case CG_SDF_SMOOTH_INTERSECTION: case CG_SDF_SMOOTH_DIFFERENCE:
        POS(0, "smooth radius must be positive"); break;
    case CG_SDF_SHELL: POS(0, "thickness must be positive"); break;
    case SDF_ARGS_SCALE: POS(0, "scale must be positive"); break;
    case SDF_ARGS_ROTATE:
        if (v[0] == 0 && v[1] == 0 && v[2] == 0) { *bad = 0; return "rotation axis must not be zero"; }
        break;
    default: break;
    }
#undef POS
    return NULL;
}

/* ---- builders ------------------------------------------------------------- */

static int32_t fail(cg_sdf *s, cg_result code, const char *what) {
    if (s->build.code == CG_OK) cg_error_set(&s->build, code, "%s", what);
    return -1;
}

static cg_sdf_node *push(cg_sdf *s, cg_sdf_kind kind, int32_t a, int32_t b) {
    s->finished = s->ready = 0;
    if (s->nnodes >= (uint32_t)INT32_MAX) { fail(s, CG_ERR_NOMEM, "too many SDF nodes"); return NULL; }
    if (s->nnodes == s->cap) {
        uint32_t cap = s->cap ? 2 * s->cap : 16;
        cg_sdf_node *n = realloc(s->nodes, (size_t)cap * sizeof *n);
        if (!n) { fail(s, CG_ERR_NOMEM, "out of memory for SDF nodes"); return NULL; }
        s->nodes = n;
        s->cap = cap;
    }
    cg_sdf_node *n = &s->nodes[s->nnodes];
    memset(n, 0, sizeof *n);
    n->kind = kind;
    n->a = a;
    n->b = b;
    return n;
}

static int valid_id(const cg_sdf *s, int32_t id) { return id >= 0 && (uint32_t)id < s->nnodes; }

static int32_t prim(cg_sdf *s, cg_sdf_kind kind, const double *v, int n) {
    int bad;
    const char *why = cg_sdf_arg_problem(kind, v, n, &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    cg_sdf_node *nd = push(s, kind, -1, -1);
    if (!nd) return -1;
    memcpy(nd->prm, v, (size_t)n * sizeof *v);
    return (int32_t)(s->nnodes++);
}

int32_t cg_sdf_sphere(cg_sdf *s, double r) { return prim(s, CG_SDF_SPHERE, &r, 1); }

int32_t cg_sdf_box(cg_sdf *s, double sx, double sy, double sz) {
    double v[3] = {sx, sy, sz};
    int32_t id = prim(s, CG_SDF_BOX, v, 3);
    if (id >= 0) for (int i = 0; i < 3; i++) s->nodes[id].prm[i] = 0.5 * v[i];
    return id;
}

int32_t cg_sdf_roundbox(cg_sdf *s, double sx, double sy, double sz, double r) {
    double v[4] = {sx, sy, sz, r};
    int32_t id = prim(s, CG_SDF_ROUNDBOX, v, 4);
    if (id >= 0) for (int i = 0; i < 3; i++) s->nodes[id].prm[i] = 0.5 * v[i] - r; /* inner box, dilated by r */
    return id;
}

int32_t cg_sdf_torus(cg_sdf *s, double R, double r) {
    double v[2] = {R, r};
    return prim(s, CG_SDF_TORUS, v, 2);
}

int32_t cg_sdf_capsule(cg_sdf *s, const double a[3], const double b[3], double r) {
    double v[7] = {a[0], a[1], a[2], b[0], b[1], b[2], r};
    return prim(s, CG_SDF_CAPSULE, v, 7);
}

int32_t cg_sdf_cylinder(cg_sdf *s, double r, double h) {
    double v[2] = {r, h};
    int32_t id = prim(s, CG_SDF_CYLINDER, v, 2);
    if (id >= 0) s->nodes[id].prm[1] = 0.5 * h;
    return id;
}

int32_t cg_sdf_cone(cg_sdf *s, double r, double h) {
    double v[2] = {r, h};
    int32_t id = prim(s, CG_SDF_CONE, v, 2);
    if (id >= 0) s->nodes[id].prm[1] = 0.5 * h;
    return id;
}

int32_t cg_sdf_plane(cg_sdf *s, const double n[3], double d) {
    double v[4] = {n[0], n[1], n[2], d};
    int32_t id = prim(s, CG_SDF_PLANE, v, 4);
    if (id >= 0) {
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; i++) s->nodes[id].prm[i] = n[i] / l;
    }
    return id;
}

int32_t cg_sdf_ellipsoid(cg_sdf *s, double a, double b, double c) {
    double v[3] = {a, b, c};
    return prim(s, CG_SDF_ELLIPSOID, v, 3);
}

int32_t cg_sdf_external_find(const cg_sdf *s, const char *name) {
    for (uint32_t i = 0; i < s->next; i++)
        if (!strcmp(s->ext[i].name, name)) return (int32_t)i;
    return -1;
}

int32_t cg_sdf_external(cg_sdf *s, const char *name) {
    if (!name || !*name) return fail(s, CG_ERR_INVALID, "external field without a name");
    int32_t e = cg_sdf_external_find(s, name);
    if (e < 0) {
        if (s->next == s->extcap) {
            uint32_t cap = s->extcap ? 2 * s->extcap : 4;
            cg_sdf_extern *x = realloc(s->ext, (size_t)cap * sizeof *x);
            if (!x) return fail(s, CG_ERR_NOMEM, "out of memory for SDF externals");
            s->ext = x;
            s->extcap = cap;
        }
        size_t len = strlen(name) + 1;
        char *copy = malloc(len);
        if (!copy) return fail(s, CG_ERR_NOMEM, "out of memory for SDF externals");
        memcpy(copy, name, len);
        memset(&s->ext[s->next], 0, sizeof s->ext[s->next]);
        s->ext[s->next].name = copy;
        e = (int32_t)s->next++;
    }
    cg_sdf_node *n = push(s, CG_SDF_EXTERNAL, -1, -1);
    if (!n) return -1;
    n->ext = (uint32_t)e;
    return (int32_t)(s->nnodes++);
}

static int32_t unary(cg_sdf *s, cg_sdf_kind kind, int32_t a, double v) {
    if (!valid_id(s, a)) return fail(s, CG_ERR_INVALID, "SDF operand is not a node");
    int bad;
    const char *why = cg_sdf_arg_problem(kind, &v, 1, &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    cg_sdf_node *n = push(s, kind, a, -1);
    if (!n) return -1;
    n->prm[0] = v;
    return (int32_t)(s->nnodes++);
}

/* The binary operations: UNION .. SMOOTH_DIFFERENCE, and XOR (appended
 * after TRANSFORM, so not in that range). */
static int is_binary(int op) { return (op >= CG_SDF_UNION && op <= CG_SDF_SMOOTH_DIFFERENCE) || op == CG_SDF_XOR; }
static int is_smooth(int op) { return op >= CG_SDF_SMOOTH_UNION && op <= CG_SDF_SMOOTH_DIFFERENCE; }

int32_t cg_sdf_op(cg_sdf *s, cg_sdf_kind op, int32_t a, int32_t b, double k) {
    if (!is_binary(op)) return fail(s, CG_ERR_INVALID, "not a binary SDF operation");
    if (!valid_id(s, a) || !valid_id(s, b)) return fail(s, CG_ERR_INVALID, "SDF operand is not a node");
    int bad;
    const char *why = cg_sdf_arg_problem(op, &k, is_smooth(op), &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    cg_sdf_node *n = push(s, op, a, b);
    if (!n) return -1;
    n->prm[0] = is_smooth(op) ? k : 0;
    return (int32_t)(s->nnodes++);
}

int32_t cg_sdf_complement(cg_sdf *s, int32_t a) { return unary(s, CG_SDF_COMPLEMENT, a, 0); }
int32_t cg_sdf_offset(cg_sdf *s, double r, int32_t a) { return unary(s, CG_SDF_OFFSET, a, r); }
int32_t cg_sdf_shell(cg_sdf *s, double t, int32_t a) { return unary(s, CG_SDF_SHELL, a, t); }

/* A transform node from its forward map world = F local + g, scale f. */
static int32_t xform(cg_sdf *s, int32_t a, const double F[9], const double g[3], double f, const double Finv[9]) {
    if (!valid_id(s, a)) return fail(s, CG_ERR_INVALID, "SDF operand is not a node");
    cg_sdf_node *n = push(s, CG_SDF_TRANSFORM, a, -1);
    if (!n) return -1;
    double *p = n->prm;
    memcpy(p, Finv, 9 * sizeof *p);
    for (int i = 0; i < 3; i++) p[9 + i] = -(Finv[3 * i] * g[0] + Finv[3 * i + 1] * g[1] + Finv[3 * i + 2] * g[2]);
    p[12] = f;
    memcpy(p + 13, F, 9 * sizeof *p);
    memcpy(p + 22, g, 3 * sizeof *p);
    return (int32_t)(s->nnodes++);
}

static const double ID3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

int32_t cg_sdf_translate(cg_sdf *s, const double t[3], int32_t a) {
    int bad;
    const char *why = cg_sdf_arg_problem(SDF_ARGS_TRANSLATE, t, 3, &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    return xform(s, a, ID3, t, 1.0, ID3);
}

int32_t cg_sdf_scale(cg_sdf *s, double f, int32_t a) {
    int bad;
    const char *why = cg_sdf_arg_problem(SDF_ARGS_SCALE, &f, 1, &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    double F[9] = {f, 0, 0, 0, f, 0, 0, 0, f}, Fi[9] = {1 / f, 0, 0, 0, 1 / f, 0, 0, 0, 1 / f};
    static const double zero[3] = {0, 0, 0};
    return xform(s, a, F, zero, f, Fi);
}

int32_t cg_sdf_rotate(cg_sdf *s, const double axis[3], double degrees, int32_t a) {
    double v[4] = {axis[0], axis[1], axis[2], degrees};
    int bad;
    const char *why = cg_sdf_arg_problem(SDF_ARGS_ROTATE, v, 4, &bad);
    if (why) return fail(s, CG_ERR_INVALID, why);
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double x = v[0] / l, y = v[1] / l, z = v[2] / l;
    /* quarter turns exactly, so a rotated half-space keeps axis-aligned bounds */
    double q = fmod(degrees, 360.0), c, sn;
    if (q < 0) q += 360.0;
    if (q == 0) c = 1, sn = 0;
    else if (q == 90) c = 0, sn = 1;
    else if (q == 180) c = -1, sn = 0;
    else if (q == 270) c = 0, sn = -1;
    else c = cos(q * DEG), sn = sin(q * DEG);
    double t = 1 - c; /* Rodrigues: c I + sn [u]x + t u u^T */
    double R[9] = {c + t * x * x,      t * x * y - sn * z, t * x * z + sn * y,
                   t * x * y + sn * z, c + t * y * y,      t * y * z - sn * x,
                   t * x * z - sn * y, t * y * z + sn * x, c + t * z * z};
    double Rt[9] = {R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]};
    static const double zero[3] = {0, 0, 0};
    return xform(s, a, R, zero, 1.0, Rt);
}

/* ---- bounds and exactness (children precede parents in the array) -------- */

static void box_set(cg_sdf_node *n, double x0, double y0, double z0, double x1, double y1, double z1) {
    n->lo[0] = x0; n->lo[1] = y0; n->lo[2] = z0;
    n->hi[0] = x1; n->hi[1] = y1; n->hi[2] = z1;
}
static void box_inf(cg_sdf_node *n) { box_set(n, -INFINITY, -INFINITY, -INFINITY, INFINITY, INFINITY, INFINITY); }
static int box_empty(const double lo[3], const double hi[3]) { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
static void box_canon(cg_sdf_node *n) {
    if (box_empty(n->lo, n->hi)) box_set(n, INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY);
}
static void box_grow(cg_sdf_node *n, double r) {
    if (box_empty(n->lo, n->hi) || !(r > 0)) return;
    for (int i = 0; i < 3; i++) n->lo[i] -= r, n->hi[i] += r;
}
static cg_sdf_exactness worse(cg_sdf_exactness a, cg_sdf_exactness b) { return a > b ? a : b; }

static void refresh(cg_sdf *s) {
    for (uint32_t i = 0; i < s->nnodes; i++) {
        cg_sdf_node *n = &s->nodes[i];
        const double *p = n->prm;
        const cg_sdf_node *A = n->a >= 0 ? &s->nodes[n->a] : NULL, *B = n->b >= 0 ? &s->nodes[n->b] : NULL;
        n->exactness = CG_SDF_EXACT;
        switch (n->kind) {
        case CG_SDF_SPHERE: box_set(n, -p[0], -p[0], -p[0], p[0], p[0], p[0]); break;
        case CG_SDF_BOX: box_set(n, -p[0], -p[1], -p[2], p[0], p[1], p[2]); break;
        case CG_SDF_ROUNDBOX:
            box_set(n, -p[0] - p[3], -p[1] - p[3], -p[2] - p[3], p[0] + p[3], p[1] + p[3], p[2] + p[3]);
            break;
        case CG_SDF_TORUS:
            box_set(n, -p[0] - p[1], -p[0] - p[1], -p[1], p[0] + p[1], p[0] + p[1], p[1]);
            if (p[1] > p[0]) n->exactness = CG_SDF_BOUND; /* spindle: the tube overlaps itself */
            break;
        case CG_SDF_CAPSULE:
            for (int k = 0; k < 3; k++) n->lo[k] = fmin(p[k], p[3 + k]) - p[6], n->hi[k] = fmax(p[k], p[3 + k]) + p[6];
            break;
        case CG_SDF_CYLINDER: case CG_SDF_CONE: box_set(n, -p[0], -p[0], -p[1], p[0], p[0], p[1]); break;
        case CG_SDF_PLANE: box_inf(n); break;
        case CG_SDF_ELLIPSOID:
            box_set(n, -p[0], -p[1], -p[2], p[0], p[1], p[2]);
            if (!(p[0] == p[1] && p[1] == p[2])) n->exactness = CG_SDF_APPROX;
            break;
        case CG_SDF_EXTERNAL: {
            const cg_sdf_extern *e = &s->ext[n->ext];
            if (e->bound) {
                memcpy(n->lo, e->field.lo, sizeof n->lo);
                memcpy(n->hi, e->field.hi, sizeof n->hi);
                n->exactness = e->field.exactness;
                box_canon(n);
            } else {
                box_inf(n);
                n->exactness = CG_SDF_APPROX;
            }
            break;
        }
        case CG_SDF_UNION: case CG_SDF_SMOOTH_UNION: case CG_SDF_XOR: /* xor's interior lies in the union's */
            for (int k = 0; k < 3; k++) n->lo[k] = fmin(A->lo[k], B->lo[k]), n->hi[k] = fmax(A->hi[k], B->hi[k]);
            if (n->kind == CG_SDF_SMOOTH_UNION) box_grow(n, 0.25 * p[0]); /* smin >= min - k/4 */
            n->exactness = worse(CG_SDF_BOUND, worse(A->exactness, B->exactness));
            break;
        case CG_SDF_INTERSECTION: case CG_SDF_SMOOTH_INTERSECTION:
            for (int k = 0; k < 3; k++) n->lo[k] = fmax(A->lo[k], B->lo[k]), n->hi[k] = fmin(A->hi[k], B->hi[k]);
            box_canon(n);
            n->exactness = worse(CG_SDF_BOUND, worse(A->exactness, B->exactness));
            break;
        case CG_SDF_DIFFERENCE: case CG_SDF_SMOOTH_DIFFERENCE:
            memcpy(n->lo, A->lo, sizeof n->lo);
            memcpy(n->hi, A->hi, sizeof n->hi);
            n->exactness = worse(CG_SDF_BOUND, worse(A->exactness, B->exactness));
            break;
        case CG_SDF_COMPLEMENT: box_inf(n); n->exactness = A->exactness; break;
        case CG_SDF_OFFSET: case CG_SDF_SHELL:
            memcpy(n->lo, A->lo, sizeof n->lo);
            memcpy(n->hi, A->hi, sizeof n->hi);
            box_grow(n, p[0]);
            n->exactness = n->kind == CG_SDF_OFFSET && p[0] == 0 ? A->exactness : worse(CG_SDF_BOUND, A->exactness);
            break;
        case CG_SDF_TRANSFORM: {
            const double *F = p + 13, *g = p + 22;
            n->exactness = A->exactness;
            if (box_empty(A->lo, A->hi)) { memcpy(n->lo, A->lo, sizeof n->lo); memcpy(n->hi, A->hi, sizeof n->hi); break; }
            int finite = 1, diag = F[1] == 0 && F[2] == 0 && F[3] == 0 && F[5] == 0 && F[6] == 0 && F[7] == 0;
            for (int k = 0; k < 3; k++) finite &= isfinite(A->lo[k]) && isfinite(A->hi[k]);
            if (diag) { /* per axis, so infinities stay on their axis (a half turn flips the sides) */
                for (int k = 0; k < 3; k++) {
                    double u = F[4 * k] * A->lo[k] + g[k], w = F[4 * k] * A->hi[k] + g[k];
                    n->lo[k] = fmin(u, w), n->hi[k] = fmax(u, w);
                }
            } else if (!finite) {
                box_inf(n);
            } else {
                for (int k = 0; k < 3; k++) n->lo[k] = INFINITY, n->hi[k] = -INFINITY;
                for (int c = 0; c < 8; c++) {
                    double q[3] = {c & 1 ? A->hi[0] : A->lo[0], c & 2 ? A->hi[1] : A->lo[1], c & 4 ? A->hi[2] : A->lo[2]};
                    for (int k = 0; k < 3; k++) {
                        double w = F[3 * k] * q[0] + F[3 * k + 1] * q[1] + F[3 * k + 2] * q[2] + g[k];
                        n->lo[k] = fmin(n->lo[k], w);
                        n->hi[k] = fmax(n->hi[k], w);
                    }
                }
            }
            break;
        }
        }
    }
}

/* ready = finished and every external the program reads is bound */
static void update_ready(cg_sdf *s) {
    s->ready = s->finished;
    for (uint32_t i = 0; s->ready && i < s->nprog; i++)
        if (s->prog[i].op == CG_SDF_EXTERNAL && !s->ext[s->prog[i].ext].bound) s->ready = 0;
}

/* ---- compilation ------------------------------------------------------------ */

typedef struct visit { int32_t node; int phase; double f; } visit;

static int emit(struct cg_sdf_instr **prog, uint32_t *n, uint32_t *cap, const struct cg_sdf_instr *in) {
    if (*n == *cap) {
        if (*cap >= MAX_PROG) return 0;
        uint32_t c = *cap ? 2 * *cap : 32;
        struct cg_sdf_instr *p = realloc(*prog, (size_t)c * sizeof *p);
        if (!p) return 0;
        *prog = p;
        *cap = c;
    }
    (*prog)[(*n)++] = *in;
    return 1;
}

cg_result cg_sdf_finish(cg_sdf *s, int32_t root, cg_error *err) {
    s->finished = s->ready = 0;
    if (s->build.code != CG_OK) return cg_error_set(err, s->build.code, "%s", s->build.msg);
    if (!valid_id(s, root)) return cg_error_set(err, CG_ERR_INVALID, "SDF root %d is not a node", (int)root);
    visit *st = malloc((2 * (size_t)s->nnodes + 4) * sizeof *st);
    if (!st) return cg_error_set(err, CG_ERR_NOMEM, "out of memory compiling an SDF");
    struct cg_sdf_instr *prog = NULL, in;
    uint32_t np = 0, cap = 0;
    size_t top = 0;
    int ok = 1;
    st[top++] = (visit){root, 0, 0};
    while (ok && top) {
        visit v = st[--top];
        const cg_sdf_node *n = &s->nodes[v.node];
        memset(&in, 0, sizeof in);
        if (v.phase == 2) { /* leave a transform: scale the distance back */
            in.op = OP_XF_END;
            in.prm[0] = v.f;
            ok = emit(&prog, &np, &cap, &in);
        } else if (v.phase == 1 || n->a < 0) { /* an operation after its operands, or a leaf */
            in.op = (int)n->kind;
            in.ext = n->ext;
            memcpy(in.prm, n->prm, sizeof in.prm);
            ok = emit(&prog, &np, &cap, &in);
        } else if (n->kind == CG_SDF_TRANSFORM) {
            /* compose directly nested transforms: local = Mc (M p + c) + cc */
            double M[9], c[3], f = n->prm[12];
            memcpy(M, n->prm, sizeof M);
            memcpy(c, n->prm + 9, sizeof c);
            int32_t child = n->a;
            while (s->nodes[child].kind == CG_SDF_TRANSFORM) {
                const double *q = s->nodes[child].prm;
                double M2[9], c2[3];
                for (int i = 0; i < 3; i++) {
                    for (int j = 0; j < 3; j++)
                        M2[3 * i + j] = q[3 * i] * M[j] + q[3 * i + 1] * M[3 + j] + q[3 * i + 2] * M[6 + j];
                    c2[i] = q[3 * i] * c[0] + q[3 * i + 1] * c[1] + q[3 * i + 2] * c[2] + q[9 + i];
                }
                memcpy(M, M2, sizeof M);
                memcpy(c, c2, sizeof c);
                f *= q[12];
                child = s->nodes[child].a;
            }
            in.op = CG_SDF_TRANSFORM;
            memcpy(in.prm, M, sizeof M);
            memcpy(in.prm + 9, c, sizeof c);
            ok = emit(&prog, &np, &cap, &in);
            st[top++] = (visit){v.node, 2, f};
            st[top++] = (visit){child, 0, 0};
        } else {
            st[top++] = (visit){v.node, 1, 0};
            if (n->b >= 0) st[top++] = (visit){n->b, 0, 0};
            st[top++] = (visit){n->a, 0, 0};
        }
    }
    free(st);
    if (!ok) {
        free(prog);
        return np >= MAX_PROG ? cg_error_set(err, CG_ERR_INVALID, "SDF program longer than %u instructions (shared subtrees expand)", MAX_PROG)
                              : cg_error_set(err, CG_ERR_NOMEM, "out of memory compiling an SDF");
    }
    /* the stacks the interpreter will need */
    int sp = 0, pd = 0, maxsp = 0, maxpd = 0;
    for (uint32_t i = 0; i < np; i++) {
        int op = prog[i].op;
        if (op == CG_SDF_TRANSFORM) { if (++pd > maxpd) maxpd = pd; }
        else if (op == OP_XF_END) pd--;
        else if (is_binary(op)) sp--;
        else if (op < CG_SDF_UNION) { if (++sp > maxsp) maxsp = sp; }
    }
    if (maxsp > CG_SDF_MAX_STACK || maxpd >= CG_SDF_MAX_STACK) {
        free(prog);
        return cg_error_set(err, CG_ERR_INVALID, "SDF tree too deep to evaluate (needs %d values and %d nested transforms; %d at most)",
                            maxsp, maxpd, CG_SDF_MAX_STACK);
    }
    free(s->prog);
    s->prog = prog;
    s->nprog = np;
    s->root = root;
    s->finished = 1;
    refresh(s);
    update_ready(s);
    return CG_OK;
}

/* ---- externals ---------------------------------------------------------------- */

uint32_t cg_sdf_external_count(const cg_sdf *s) { return s->next; }
const char *cg_sdf_external_name(const cg_sdf *s, uint32_t i) { return i < s->next ? s->ext[i].name : NULL; }

cg_result cg_sdf_bind(cg_sdf *s, uint32_t i, const cg_sdf_field *f, cg_error *err) {
    if (i >= s->next) return cg_error_set(err, CG_ERR_INVALID, "no SDF external %u (%u in all)", i, s->next);
    cg_sdf_extern *e = &s->ext[i];
    if (f && f->fn && (unsigned)f->exactness > CG_SDF_APPROX)
        return cg_error_set(err, CG_ERR_INVALID, "external '%s': exactness %d is not a cg_sdf_exactness", e->name,
                            (int)f->exactness);
    if (!f || !f->fn) {
        e->bound = 0;
    } else {
        for (int k = 0; k < 3; k++)
            if (isnan(f->lo[k]) || isnan(f->hi[k]))
                return cg_error_set(err, CG_ERR_INVALID, "external '%s': NaN in its bounds", e->name);
        e->field = *f;
        e->bound = 1;
    }
    refresh(s);
    update_ready(s);
    return CG_OK;
}

cg_result cg_sdf_check(const cg_sdf *s, cg_error *err) {
    if (!s->finished) return cg_error_set(err, CG_ERR_INVALID, "SDF not finished (cg_sdf_finish)");
    for (uint32_t i = 0; i < s->nprog; i++)
        if (s->prog[i].op == CG_SDF_EXTERNAL && !s->ext[s->prog[i].ext].bound)
            return cg_error_set(err, CG_ERR_INVALID, "external '%s' is not bound", s->ext[s->prog[i].ext].name);
    return CG_OK;
}

/* ---- the primitives --------------------------------------------------------------- */

static inline double len2(double x, double y) { return sqrt(x * x + y * y); }
static inline double clamp01(double t) { return t < 0 ? 0 : t > 1 ? 1 : t; }

static inline double sd_box(const double *p, const double *h) {
    double qx = fabs(p[0]) - h[0], qy = fabs(p[1]) - h[1], qz = fabs(p[2]) - h[2];
    double ox = fmax(qx, 0), oy = fmax(qy, 0), oz = fmax(qz, 0);
    return sqrt(ox * ox + oy * oy + oz * oz) + fmin(fmax(qx, fmax(qy, qz)), 0);
}

static inline double sd_capsule(const double *p, const double *q) {
    double pa[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]}, ba[3] = {q[3] - q[0], q[4] - q[1], q[5] - q[2]};
    double bb = ba[0] * ba[0] + ba[1] * ba[1] + ba[2] * ba[2];
    double h = bb > 0 ? clamp01((pa[0] * ba[0] + pa[1] * ba[1] + pa[2] * ba[2]) / bb) : 0;
    double x = pa[0] - h * ba[0], y = pa[1] - h * ba[1], z = pa[2] - h * ba[2];
    return sqrt(x * x + y * y + z * z) - q[6];
}

static inline double sd_cylinder(const double *p, const double *q) {
    double dx = len2(p[0], p[1]) - q[0], dz = fabs(p[2]) - q[1];
    return fmin(fmax(dx, dz), 0) + len2(fmax(dx, 0), fmax(dz, 0));
}

/* In the (rho, z) half-plane the cross-section is the triangle (0,-hh),
 * (r,-hh), (0,hh); its side on the axis is not surface, so the distance is
 * to the base and slant segments, negative inside the triangle. */
static inline double sd_cone(const double *p, const double *q) {
    double r = q[0], hh = q[1], h = 2 * hh;
    double rho = len2(p[0], p[1]), z = p[2];
    double dbase = len2(fmax(rho - r, 0), z + hh);
    double wx = rho - r, wz = z + hh, ex = -r, ez = h; /* slant from (r,-hh) to (0,hh) */
    double t = clamp01((wx * ex + wz * ez) / (ex * ex + ez * ez));
    double dslant = len2(wx - t * ex, wz - t * ez);
    double d = fmin(dbase, dslant);
    return z > -hh && rho * h < r * (hh - z) ? -d : d;
}

static inline double sd_ellipsoid(const double *p, const double *q) {
    double x = p[0] / q[0], y = p[1] / q[1], z = p[2] / q[2];
    double k0 = sqrt(x * x + y * y + z * z);
    x /= q[0], y /= q[1], z /= q[2];
    double k1 = sqrt(x * x + y * y + z * z);
    if (k1 == 0) return -fmin(q[0], fmin(q[1], q[2]));
    return k0 * (k0 - 1) / k1;
}

static inline double smin(double a, double b, double k) {
    double h = fmax(k - fabs(a - b), 0) / k;
    return fmin(a, b) - h * h * k * 0.25;
}

/* ---- the interpreter ----------------------------------------------------------- */

static void run(const cg_sdf *s, const double *pts, int n, double *out) {
    double P[CG_SDF_MAX_STACK][BLK][3];
    double V[CG_SDF_MAX_STACK][BLK];
    int sp = 0, pd = 0;
    for (int k = 0; k < n; k++) P[0][k][0] = pts[3 * k], P[0][k][1] = pts[3 * k + 1], P[0][k][2] = pts[3 * k + 2];
#define LEAF(expr) do { double *v = V[sp++]; for (int k = 0; k < n; k++) { const double *p = P[pd][k]; v[k] = (expr); } } while (0)
#define BIN(expr) do { double *a_ = V[sp - 2], *b_ = V[sp - 1]; sp--; \
        for (int k = 0; k < n; k++) { double a = a_[k], b = b_[k]; a_[k] = (expr); } } while (0)
#define UN(expr) do { double *v = V[sp - 1]; for (int k = 0; k < n; k++) { double a = v[k]; v[k] = (expr); } } while (0)
    for (uint32_t i = 0; i < s->nprog; i++) {
        const struct cg_sdf_instr *in = &s->prog[i];
        const double *q = in->prm;
        switch (in->op) {
        case CG_SDF_SPHERE: LEAF(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - q[0]); break;
        case CG_SDF_BOX: LEAF(sd_box(p, q)); break;
        case CG_SDF_ROUNDBOX: LEAF(sd_box(p, q) - q[3]); break;
        case CG_SDF_TORUS: LEAF(len2(len2(p[0], p[1]) - q[0], p[2]) - q[1]); break;
        case CG_SDF_CAPSULE: LEAF(sd_capsule(p, q)); break;
        case CG_SDF_CYLINDER: LEAF(sd_cylinder(p, q)); break;
        case CG_SDF_CONE: LEAF(sd_cone(p, q)); break;
        case CG_SDF_PLANE: LEAF(q[0] * p[0] + q[1] * p[1] + q[2] * p[2] - q[3]); break;
        case CG_SDF_ELLIPSOID: LEAF(sd_ellipsoid(p, q)); break;
        case CG_SDF_EXTERNAL: {
            const cg_sdf_field *f = &s->ext[in->ext].field;
            LEAF(f->fn(f->user, p));
            break;
        }
        case CG_SDF_UNION: BIN(fmin(a, b)); break;
        case CG_SDF_INTERSECTION: BIN(fmax(a, b)); break;
        case CG_SDF_DIFFERENCE: BIN(fmax(a, -b)); break;
        case CG_SDF_SMOOTH_UNION: BIN(smin(a, b, q[0])); break;
        case CG_SDF_SMOOTH_INTERSECTION: BIN(-smin(-a, -b, q[0])); break;
        case CG_SDF_SMOOTH_DIFFERENCE: BIN(-smin(-a, b, q[0])); break;
        case CG_SDF_XOR: BIN(fmax(fmin(a, b), -fmax(a, b))); break;
        case CG_SDF_COMPLEMENT: UN(-a); break;
        case CG_SDF_OFFSET: UN(a - q[0]); break;
        case CG_SDF_SHELL: UN(fabs(a) - q[0]); break;
        case CG_SDF_TRANSFORM:
            for (int k = 0; k < n; k++) {
                const double *p = P[pd][k];
                double *o = P[pd + 1][k];
                for (int j = 0; j < 3; j++) o[j] = q[3 * j] * p[0] + q[3 * j + 1] * p[1] + q[3 * j + 2] * p[2] + q[9 + j];
            }
            pd++;
            break;
        case OP_XF_END: pd--; UN(a * q[0]); break;
        }
    }
#undef LEAF
#undef BIN
#undef UN
    for (int k = 0; k < n; k++) out[k] = V[0][k];
}

double cg_sdf_eval(const cg_sdf *s, const double p[3]) {
    if (!s->ready) return NAN;
    double d;
    run(s, p, 1, &d);
    return d;
}

void cg_sdf_eval_many(const cg_sdf *s, const double *pts, size_t n, double *out) {
    if (!s->ready) {
        for (size_t i = 0; i < n; i++) out[i] = NAN;
        return;
    }
    for (size_t i = 0; i < n; i += BLK) run(s, pts + 3 * i, n - i < BLK ? (int)(n - i) : BLK, out + i);
}

/* ---- queries ----------------------------------------------------------------------- */

int cg_sdf_bounds(const cg_sdf *s, double lo[3], double hi[3]) {
    if (!s->finished) {
        for (int k = 0; k < 3; k++) lo[k] = -INFINITY, hi[k] = INFINITY;
        return 0;
    }
    const cg_sdf_node *n = &s->nodes[s->root];
    int finite = 1;
    for (int k = 0; k < 3; k++) {
        lo[k] = n->lo[k], hi[k] = n->hi[k];
        if (lo[k] <= hi[k]) finite &= isfinite(lo[k]) && isfinite(hi[k]);
    }
    return finite;
}

cg_sdf_exactness cg_sdf_node_exactness(const cg_sdf *s, int32_t id) {
    if (id < 0) id = s->root;
    if (!s->finished || !valid_id(s, id)) return CG_SDF_APPROX;
    return s->nodes[id].exactness;
}

int cg_sdf_is_exact(const cg_sdf *s) { return cg_sdf_node_exactness(s, -1) == CG_SDF_EXACT; }
