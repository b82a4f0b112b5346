/* csg_cut.c - the cut of the triangles that meet, in C where every
 * decision can be certified, the hook (CGAL's exact kernel) elsewhere
 * (csg_internal.h, csg_cut_run).
 *
 * WHY.  Most pairs of a boolean cross transversally: no corner of one lies
 * on the other's plane, no edge passes through an edge.  Then each
 * intersection point is named by what makes it (Cherchi, Pellacini,
 * Attene and Livesu, "Interactive and robust mesh booleans", SIGGRAPH Asia
 * 2022, call them implicit points): an edge of one triangle through the
 * plane of another (LPI), or three triangles' planes (TPI, where two
 * segments cross inside a third).  Which points end a segment is decided
 * by integer orientation tests of the input points alone (exact); the
 * triangulation of each triangle along its segments needs orientations of
 * implicit points, evaluated in doubles with a rigorous error bound, as
 * EMBER (Trettner, Nehring-Wirxel and Kobbelt, SIGGRAPH 2022) and Cherchi
 * et al. filter theirs.  A point is the same vertex in every triangle that
 * holds it because it has one name, never because coordinates agree.
 *
 * Where any test touches zero (a corner on a plane, coplanar triangles,
 * shared corners, an edge through an edge) or a bound cannot decide, the
 * whole connected set of meeting triangles goes to the hook, which cuts it
 * exactly: a point lies only on triangles of one such set, so the two
 * parts never share a new point.  Without a hook such a set is an error.
 * The pieces are checked whole: every three-plane point must be made by
 * all three of its triangles, else the set goes to the hook too. */
#include "csg_internal.h"

#include <stdlib.h>
#include <string.h>

#include "cg_parallel.h"
#include "cg_uf.h"

/* ---- doubles with an error bound -------------------------------------------
 * v is within e of the true value.  Each operation adds its own rounding
 * (u |v|) and carries the operands' bounds through; the factor K covers
 * the rounding of the bound's own arithmetic. */
typedef struct ev {
    double v, e;
} ev;
#define EV_U 1.1102230246251565e-16
#define EV_K (1 + 1e-14)

static inline ev ev_of(double x) { ev r = {x, 0}; return r; }
static inline ev ev_add(ev a, ev b) { ev r; r.v = a.v + b.v; r.e = (a.e + b.e + EV_U * fabs(r.v)) * EV_K; return r; }
static inline ev ev_sub(ev a, ev b) { ev r; r.v = a.v - b.v; r.e = (a.e + b.e + EV_U * fabs(r.v)) * EV_K; return r; }
static inline ev ev_mul(ev a, ev b) {
    ev r;
    r.v = a.v * b.v;
    r.e = (fabs(a.v) * b.e + fabs(b.v) * a.e + a.e * b.e + EV_U * fabs(r.v)) * EV_K;
    return r;
}
/* 0 when b's interval holds zero */
static inline int ev_div(ev a, ev b, ev *r) {
    double d = fabs(b.v) - b.e;
    if (!(d > 0)) return 0;
    r->v = a.v / b.v;
    r->e = ((a.e + fabs(r->v) * b.e) / d + EV_U * fabs(r->v)) * EV_K;
    return 1;
}
static inline ev ev_i128(csg_i128 x) { ev r = {(double)x, 0}; r.e = 2 * EV_U * fabs(r.v); return r; }
static inline int ev_sign(ev a) { return a.v > a.e ? 1 : -a.v > a.e ? -1 : 0; }

/* ---- names of points ------------------------------------------------------ */
enum { K_LPI = 0, K_TPI = 1, K_INPUT = 2 };
typedef struct ckey {
    uint32_t a, b, c, type; /* LPI: edge a < b, plane of triangle c; TPI: triangles a < b < c; INPUT: point a */
} ckey;

static int key_cmp(const ckey *x, const ckey *y) {
    if (x->type != y->type) return x->type < y->type ? -1 : 1;
    if (x->a != y->a) return x->a < y->a ? -1 : 1;
    if (x->b != y->b) return x->b < y->b ? -1 : 1;
    if (x->c != y->c) return x->c < y->c ? -1 : 1;
    return 0;
}
static int key_eq(const ckey *x, const ckey *y) { return !key_cmp(x, y); }

static ckey key_tpi(uint32_t x, uint32_t y, uint32_t z) {
    uint32_t t;
    if (x > y) t = x, x = y, y = t;
    if (y > z) t = y, y = z, z = t;
    if (x > y) t = x, x = y, y = t;
    ckey k = {x, y, z, K_TPI};
    return k;
}

/* ---- exact pieces on the lattice -------------------------------------------- */
static void normal128(const int64_t *a, const int64_t *b, const int64_t *c, csg_i128 n[3]) {
    csg_i128 bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    csg_i128 cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    n[0] = by * cz - bz * cy, n[1] = bz * cx - bx * cz, n[2] = bx * cy - by * cx;
}

/* The edge p-q through the plane of (a, b, c): point p + (q - p) num / den.
 * |n| < 2^83, differences < 2^41: each product < 2^124, sums < 2^127. */
static void lpi_frac(const int64_t *p, const int64_t *q, const int64_t *a, const int64_t *b, const int64_t *c,
                     csg_i128 *num, csg_i128 *den) {
    csg_i128 n[3];
    normal128(a, b, c, n);
    *num = *den = 0;
    for (int k = 0; k < 3; k++) *num += n[k] * (csg_i128)(a[k] - p[k]), *den += n[k] * (csg_i128)(q[k] - p[k]);
    if (*den < 0) *num = -*num, *den = -*den;
}

typedef unsigned __int128 u128;
static void mul_u128(u128 a, u128 b, u128 *hi, u128 *lo) {
    uint64_t a0 = (uint64_t)a, a1 = (uint64_t)(a >> 64), b0 = (uint64_t)b, b1 = (uint64_t)(b >> 64);
    u128 p00 = (u128)a0 * b0, p01 = (u128)a0 * b1, p10 = (u128)a1 * b0, p11 = (u128)a1 * b1;
    u128 mid = (p00 >> 64) + (uint64_t)p01 + (uint64_t)p10;
    *lo = (mid << 64) | (uint64_t)p00;
    *hi = p11 + (p01 >> 64) + (p10 >> 64) + (mid >> 64);
}
/* sign of a b - c d, exactly */
static int cmp_prod(csg_i128 a, csg_i128 b, csg_i128 c, csg_i128 d) {
    int s1 = (a > 0) - (a < 0), s2 = (c > 0) - (c < 0);
    s1 *= (b > 0) - (b < 0), s2 *= (d > 0) - (d < 0);
    if (s1 != s2) return s1 > s2 ? 1 : -1;
    if (!s1) return 0;
    u128 h1, l1, h2, l2;
    mul_u128(a < 0 ? -(u128)a : (u128)a, b < 0 ? -(u128)b : (u128)b, &h1, &l1);
    mul_u128(c < 0 ? -(u128)c : (u128)c, d < 0 ? -(u128)d : (u128)d, &h2, &l2);
    int m = h1 != h2 ? (h1 > h2 ? 1 : -1) : l1 != l2 ? (l1 > l2 ? 1 : -1) : 0;
    return s1 * m;
}

/* ---- the pairs ------------------------------------------------------------- */
typedef struct pinfo {
    ckey end[2]; /* the segment's ends, LPI points */
    uint8_t simple;
} pinfo;

typedef struct cut_ctx {
    const csg_soup *s;
    const uint32_t *pairs;
    uint64_t npairs;
    pinfo *pi;
    /* the cut triangles, numbered locally: glob[i] is soup triangle i */
    uint32_t nloc, *glob, *loc;
    uint32_t *pstart, *plist; /* pairs of each local triangle */
    uint8_t *bad;             /* local triangle its cut could not certify */
    struct tout *outs;        /* one per task */
} cut_ctx;

/* A transversal crossing, its ends found by exact signs: 0 when anything
 * touches zero. */
static int pair_simple(const csg_soup *s, uint32_t A, uint32_t B, ckey end[2]) {
    const uint32_t *ta = s->T + 3 * (size_t)A, *tb = s->T + 3 * (size_t)B;
    const int64_t *a[3], *b[3];
    for (int k = 0; k < 3; k++) a[k] = s->P + 3 * (size_t)ta[k], b[k] = s->P + 3 * (size_t)tb[k];
    int sa[3], sb[3];
    for (int k = 0; k < 3; k++) {
        sa[k] = csg_orient3d(b[0], b[1], b[2], a[k]);
        sb[k] = csg_orient3d(a[0], a[1], a[2], b[k]);
        if (!sa[k] || !sb[k]) return 0;
    }
    int nend = 0;
    for (int side = 0; side < 2; side++) {
        const uint32_t *t = side ? tb : ta;
        const int64_t *const *x = side ? b : a, *const *y = side ? a : b;
        const int *sx = side ? sb : sa;
        uint32_t other = side ? A : B;
        for (int k = 0; k < 3; k++) {
            int i = k, j = (k + 1) % 3;
            if (sx[i] == sx[j]) continue;
            int o0 = csg_orient3d(x[i], x[j], y[0], y[1]), o1 = csg_orient3d(x[i], x[j], y[1], y[2]),
                o2 = csg_orient3d(x[i], x[j], y[2], y[0]);
            if (!o0 || !o1 || !o2) return 0;
            if (o0 != o1 || o1 != o2) continue;
            if (nend == 2) return 0;
            uint32_t u = t[i], v = t[j];
            ckey e = {u < v ? u : v, u < v ? v : u, other, K_LPI};
            end[nend++] = e;
        }
    }
    return nend == 2;
}

static void pair_task(void *vc, unsigned t, size_t begin, size_t end) {
    (void)t;
    cut_ctx *c = vc;
    for (size_t i = begin; i < end; i++)
        c->pi[i].simple = (uint8_t)pair_simple(c->s, c->pairs[2 * i], c->pairs[2 * i + 1], c->pi[i].end);
}

/* ---- one triangle's triangulation ------------------------------------------- */
typedef struct cvert {
    ev x, y;
    ckey key;
    double p[3];   /* lattice position, for the output */
    int32_t ln[6]; /* the lines it lies on by its name: partners' segments (>= 0), the triangle's edges (< 0) */
    uint32_t nln;
} cvert;
typedef struct ctri {
    uint32_t v[3];
    int32_t lab[3]; /* edge k = v[k] v[k+1]: -1 free, -2 the triangle's own edge, else the partner it cuts along */
} ctri;

/* per task: what it made, in the order of its triangles */
typedef struct tpi_rec {
    ckey key;
    uint32_t by; /* soup triangle that made it */
} tpi_rec;
typedef struct piece {
    uint32_t v[3]; /* indices into the task's verts */
    uint32_t src;  /* local triangle */
} piece;
typedef struct tout {
    cvert *V;
    uint32_t nv, cv;
    piece *F;
    uint32_t nf, cf;
    tpi_rec *R;
    uint32_t nr, cr;
    int nomem;
} tout;

typedef struct work {
    const csg_soup *s;
    uint32_t T;   /* soup triangle */
    int x, y;     /* projection axes */
    csg_i128 n[3], d; /* its plane */
    cvert *V;
    uint32_t nv, cv;
    ctri *F;
    uint32_t nf, cf;
    uint32_t *part; /* the triangle's partners, 2 each: partner, its line (the first partner in its plane) */
    uint32_t npart, cpart;
    uint32_t *q; /* scratch: edges to flip, 2 per edge */
    uint32_t nq, cq;
    int nomem;
} work;

#define GROW(p, n, c)                                                                              \
    ((n) < (c) ? 1                                                                                 \
               : ((c) = (c) ? 2 * (c) : 16, (p) = (void *)realloc_or_free((p), (size_t)(c) * sizeof *(p)), (p) != NULL))

static void *realloc_or_free(void *p, size_t n) {
    void *q = realloc(p, n);
    if (!q) free(p);
    return q;
}

static ev orient(const work *w, uint32_t a, uint32_t b, uint32_t c) {
    const cvert *A = w->V + a, *B = w->V + b, *C = w->V + c;
    return ev_sub(ev_mul(ev_sub(B->x, A->x), ev_sub(C->y, A->y)), ev_mul(ev_sub(B->y, A->y), ev_sub(C->x, A->x)));
}

/* ---- exact orientations of named points, when the bound cannot tell ------
 * Homogeneous coordinates in big integers (sign and magnitude, 64-bit
 * limbs).  Sizes: an LPI point's numerators are below 2^166 and its
 * denominator below 2^127; a TPI point's (Cramer's rule on three planes,
 * normals below 2^83, offsets below 2^123) below 2^292 and 2^252.  A 3x3
 * determinant of three TPI rows is below 2^(292 + 292 + 252 + 3), a
 * piece's centroid below 2^(292 + 2 * 252 + 2) over 2^(3 * 252 + 2), a
 * ray's tests from it below 2^(797 + 83 + 2): 16 limbs hold every
 * product. */
#define BN 16
typedef struct big {
    uint64_t d[BN];
    int neg;
} big;

static void big_i128(big *r, csg_i128 x) {
    memset(r, 0, sizeof *r);
    u128 m = x < 0 ? -(u128)x : (u128)x;
    r->d[0] = (uint64_t)m, r->d[1] = (uint64_t)(m >> 64), r->neg = x < 0;
}
static int big_zero(const big *a) {
    for (int i = 0; i < BN; i++)
        if (a->d[i]) return 0;
    return 1;
}
static int big_sign(const big *a) { return big_zero(a) ? 0 : a->neg ? -1 : 1; }
static int mag_cmp(const big *a, const big *b) {
    for (int i = BN - 1; i >= 0; i--)
        if (a->d[i] != b->d[i]) return a->d[i] > b->d[i] ? 1 : -1;
    return 0;
}
/* r = a + (negate b ? -b : b) */
static void big_addsub(big *r, const big *a, const big *b, int negb) {
    int bn = b->neg ^ negb;
    big t;
    if (a->neg == bn) {
        u128 c = 0;
        for (int i = 0; i < BN; i++) c += (u128)a->d[i] + b->d[i], t.d[i] = (uint64_t)c, c >>= 64;
        t.neg = a->neg;
    } else {
        const big *x = a, *y = b;
        int xn = a->neg;
        if (mag_cmp(a, b) < 0) x = b, y = a, xn = bn;
        uint64_t br = 0;
        for (int i = 0; i < BN; i++) {
            u128 d = (u128)x->d[i] - y->d[i] - br;
            t.d[i] = (uint64_t)d, br = (uint64_t)(d >> 64) & 1;
        }
        t.neg = xn;
    }
    *r = t;
}
static void big_mul(big *r, const big *a, const big *b) {
    big t;
    memset(&t, 0, sizeof t);
    for (int i = 0; i < BN; i++) {
        if (!a->d[i]) continue;
        u128 c = 0;
        for (int j = 0; i + j < BN; j++) {
            c += (u128)a->d[i] * b->d[j] + t.d[i + j];
            t.d[i + j] = (uint64_t)c, c >>= 64;
        }
    }
    t.neg = a->neg ^ b->neg;
    *r = t;
}
/* a (e i - f h) - b (d i - f g) + c (d h - e g) */
static void big_det3(big *r, const big m[9]) {
    big x, y, t, acc;
    big_mul(&x, &m[4], &m[8]), big_mul(&y, &m[5], &m[7]), big_addsub(&t, &x, &y, 1), big_mul(&acc, &m[0], &t);
    big_mul(&x, &m[3], &m[8]), big_mul(&y, &m[5], &m[6]), big_addsub(&t, &x, &y, 1), big_mul(&t, &m[1], &t);
    big_addsub(&acc, &acc, &t, 1);
    big_mul(&x, &m[3], &m[7]), big_mul(&y, &m[4], &m[6]), big_addsub(&t, &x, &y, 1), big_mul(&t, &m[2], &t);
    big_addsub(r, &acc, &t, 0);
}

/* The named point's coordinates and weight, homogeneous: out[0..2] / out[3]. */
static void hom3(const csg_soup *s, const ckey *k, big out[4]) {
    if (k->type == K_INPUT) {
        const int64_t *p = s->P + 3 * (size_t)k->a;
        for (int i = 0; i < 3; i++) big_i128(&out[i], p[i]);
        big_i128(&out[3], 1);
    } else if (k->type == K_LPI) {
        const int64_t *p = s->P + 3 * (size_t)k->a, *q = s->P + 3 * (size_t)k->b;
        const uint32_t *t = s->T + 3 * (size_t)k->c;
        csg_i128 num, den;
        lpi_frac(p, q, s->P + 3 * (size_t)t[0], s->P + 3 * (size_t)t[1], s->P + 3 * (size_t)t[2], &num, &den);
        big bn, bd, x, y;
        big_i128(&bn, num), big_i128(&bd, den);
        for (int i = 0; i < 3; i++) {
            big_i128(&x, p[i]), big_mul(&x, &x, &bd);
            big_i128(&y, q[i] - p[i]), big_mul(&y, &y, &bn);
            big_addsub(&out[i], &x, &y, 0);
        }
        out[3] = bd;
    } else { /* three planes n . x = d: Cramer's rule */
        big m[9], d[3];
        const uint32_t tr[3] = {k->a, k->b, k->c};
        for (int i = 0; i < 3; i++) {
            const uint32_t *t = s->T + 3 * (size_t)tr[i];
            const int64_t *a = s->P + 3 * (size_t)t[0];
            csg_i128 n[3];
            normal128(a, s->P + 3 * (size_t)t[1], s->P + 3 * (size_t)t[2], n);
            for (int j = 0; j < 3; j++) big_i128(&m[3 * i + j], n[j]);
            big x, y, acc;
            big_i128(&acc, 0);
            for (int j = 0; j < 3; j++) big_i128(&y, a[j]), big_mul(&x, &m[3 * i + j], &y), big_addsub(&acc, &acc, &x, 0);
            d[i] = acc;
        }
        for (int c = 0; c < 3; c++) {
            big mk[9];
            memcpy(mk, m, sizeof mk);
            for (int i = 0; i < 3; i++) mk[3 * i + c] = d[i];
            big_det3(&out[c], mk);
        }
        big_det3(&out[3], m);
    }
}

/* v's coordinates on the projection's axes and its weight */
static void hom(const work *w, const cvert *v, big out[3]) {
    big h[4];
    hom3(w->s, &v->key, h);
    out[0] = h[w->x], out[1] = h[w->y], out[2] = h[3];
}

static int orient_exact(const work *w, uint32_t a, uint32_t b, uint32_t c) {
    big m[9];
    hom(w, w->V + a, m), hom(w, w->V + b, m + 3), hom(w, w->V + c, m + 6);
    big det;
    big_det3(&det, m);
    return big_sign(&det) * big_sign(&m[2]) * big_sign(&m[5]) * big_sign(&m[8]);
}

static int on_line(const cvert *v, int32_t l) {
    for (uint32_t i = 0; i < v->nln; i++)
        if (v->ln[i] == l) return 1;
    return 0;
}

static void add_line(cvert *v, int32_t l) {
    if (!on_line(v, l) && v->nln < 6) v->ln[v->nln++] = l;
}

/* The orientation of (a, b, c): 1 or -1, 0 when their names put them on
 * one line (the bound cannot show an exact zero), UNDECIDED when the
 * bound cannot tell. */
#define UNDECIDED 2
static int osign(const work *w, uint32_t a, uint32_t b, uint32_t c) {
    const cvert *A = w->V + a, *B = w->V + b, *C = w->V + c;
    for (uint32_t i = 0; i < A->nln; i++)
        if (on_line(B, A->ln[i]) && on_line(C, A->ln[i])) return 0;
    int s = ev_sign(orient(w, a, b, c));
    if (!s) s = orient_exact(w, a, b, c); /* an unnamed zero is a degeneracy: the hook's */
    return s ? s : UNDECIDED;
}

static int64_t add_vert(work *w, const ckey *k, ev x, ev y, const double p[3]) {
    for (uint32_t i = 0; i < w->nv; i++)
        if (key_eq(&w->V[i].key, k)) return i;
    if (!GROW(w->V, w->nv, w->cv)) return w->nomem = 1, -1;
    cvert *v = w->V + w->nv;
    v->x = x, v->y = y, v->key = *k, v->nln = 0;
    memcpy(v->p, p, sizeof v->p);
    return w->nv++;
}

static int add_tri(work *w, uint32_t a, uint32_t b, uint32_t c, int32_t la, int32_t lb, int32_t lc) {
    if (!GROW(w->F, w->nf, w->cf)) return w->nomem = 1, 0;
    ctri *t = w->F + w->nf++;
    t->v[0] = a, t->v[1] = b, t->v[2] = c, t->lab[0] = la, t->lab[1] = lb, t->lab[2] = lc;
    return 1;
}

/* the triangle with directed edge u -> v (slot in *k), -1 when none */
static int64_t find_edge(const work *w, uint32_t u, uint32_t v, int *k) {
    for (uint32_t t = 0; t < w->nf; t++)
        for (int j = 0; j < 3; j++)
            if (w->F[t].v[j] == u && w->F[t].v[(j + 1) % 3] == v) { *k = j; return t; }
    return -1;
}

/* p strictly inside edge u-v (known by its name): each side's triangle in two */
static int split_edge(work *w, uint32_t u, uint32_t v, uint32_t p) {
    int hit = 0;
    for (int side = 0; side < 2; side++) {
        int k;
        int64_t t = side ? find_edge(w, v, u, &k) : find_edge(w, u, v, &k);
        if (t < 0) continue;
        hit = 1;
        ctri o = w->F[t];
        uint32_t a = o.v[k], b = o.v[(k + 1) % 3], c = o.v[(k + 2) % 3];
        int32_t lab = o.lab[k], lbc = o.lab[(k + 1) % 3], lca = o.lab[(k + 2) % 3];
        ctri *T = w->F + t;
        T->v[0] = a, T->v[1] = p, T->v[2] = c, T->lab[0] = lab, T->lab[1] = -1, T->lab[2] = lca;
        if (!add_tri(w, p, b, c, lab, lbc, -1)) return 0;
    }
    return hit ? 1 : 0;
}

static int split_tri(work *w, uint32_t t, uint32_t p) {
    ctri o = w->F[t];
    ctri *T = w->F + t;
    T->v[2] = p, T->lab[1] = -1, T->lab[2] = -1;
    return add_tri(w, o.v[1], o.v[2], p, o.lab[1], -1, -1) && add_tri(w, o.v[2], o.v[0], p, o.lab[2], -1, -1);
}

static int set_label(work *w, uint32_t a, uint32_t b, int32_t lab) {
    int k, hit = 0;
    int64_t t = find_edge(w, a, b, &k);
    if (t >= 0) w->F[t].lab[k] = lab, hit = 1;
    t = find_edge(w, b, a, &k);
    if (t >= 0) w->F[t].lab[k] = lab, hit = 1;
    return hit;
}

/* Partners in one plane cut the triangle along one line: one line name */
static int32_t part_line(const work *w, uint32_t X) {
    for (uint32_t i = 0; i < w->npart; i++)
        if (w->part[2 * i] == X) return (int32_t)w->part[2 * i + 1];
    return (int32_t)X;
}

/* The point where segment a-b (along partner X) crosses the constrained
 * edge u-v (along partner Y): its name, three planes; its place in the
 * plane and in space. */
static int64_t crossing(work *w, uint32_t a, uint32_t b, uint32_t u, uint32_t v, uint32_t X, uint32_t Y) {
    ev oa = orient(w, u, v, a), ob = orient(w, u, v, b), s;
    if (!ev_div(oa, ev_sub(oa, ob), &s)) return -1;
    const cvert *A = w->V + a, *B = w->V + b;
    ev x = ev_add(A->x, ev_mul(s, ev_sub(B->x, A->x))), y = ev_add(A->y, ev_mul(s, ev_sub(B->y, A->y)));
    /* the dropped coordinate from the plane: n . p = d */
    int z = 3 - w->x - w->y;
    double p[3];
    p[w->x] = x.v, p[w->y] = y.v;
    p[z] = (double)(((long double)w->d - (long double)w->n[w->x] * x.v - (long double)w->n[w->y] * y.v) /
                    (long double)w->n[z]);
    ckey k = key_tpi(w->T, X, Y);
    for (uint32_t i = 0; i < w->nv; i++)
        if (key_eq(&w->V[i].key, &k)) return -1; /* made twice: not a plain crossing */
    int64_t i = add_vert(w, &k, x, y, p);
    if (i >= 0) add_line(w->V + i, part_line(w, X)), add_line(w->V + i, part_line(w, Y));
    return i;
}

static int push_edge(work *w, uint32_t u, uint32_t v) {
    if (!GROW(w->q, w->nq + 1, w->cq)) return w->nomem = 1, 0;
    w->q[w->nq++] = u, w->q[w->nq++] = v;
    return 1;
}

/* Edge k1 of t1 (u -> v, third corner c) and edge k2 of t2 (v -> u,
 * third d) become d - c: triangles (d, v, c) and (c, u, d), the outer
 * edges keeping their labels. */
static void flip(work *w, uint32_t t1, int k1, uint32_t t2, int k2) {
    ctri o1 = w->F[t1], o2 = w->F[t2];
    uint32_t u = o1.v[k1], v = o1.v[(k1 + 1) % 3], c = o1.v[(k1 + 2) % 3], d = o2.v[(k2 + 2) % 3];
    int32_t lvc = o1.lab[(k1 + 1) % 3], lcu = o1.lab[(k1 + 2) % 3];
    int32_t lud = o2.lab[(k2 + 1) % 3], ldv = o2.lab[(k2 + 2) % 3];
    ctri *A = w->F + t1, *B = w->F + t2;
    A->v[0] = d, A->v[1] = v, A->v[2] = c, A->lab[0] = ldv, A->lab[1] = lvc, A->lab[2] = -1;
    B->v[0] = c, B->v[1] = u, B->v[2] = d, B->lab[0] = lcu, B->lab[1] = lud, B->lab[2] = -1;
}

/* Constrain segment a-b along partner X: walk from a, split at crossed
 * constraints (three-plane points), flip the free edges it crosses away
 * (Sloan, "A fast algorithm for generating constrained Delaunay
 * triangulations", 1993, without the Delaunay part).  0: undecidable. */
static int insert_seg(work *w, uint32_t a, uint32_t b, int32_t X, int depth) {
    if (depth > 64) return 0;
    if (set_label(w, a, b, X)) return 1;
    /* the triangle at a whose wedge holds b; a corner on the segment's
     * line (an end or a crossing already made) lies behind a */
    uint32_t r = 0, l = 0;
    int found = 0;
    for (uint32_t t = 0; t < w->nf && !found; t++)
        for (int j = 0; j < 3; j++) {
            if (w->F[t].v[j] != a) continue;
            uint32_t v1 = w->F[t].v[(j + 1) % 3], v2 = w->F[t].v[(j + 2) % 3];
            int o1 = osign(w, a, v1, b), o2 = osign(w, a, b, v2);
            if (o1 == UNDECIDED || o2 == UNDECIDED) return 0;
            if (o1 > 0 && o2 > 0) r = v1, l = v2, found = 1;
            break;
        }
    if (!found) return 0;
    w->nq = 0;
    for (;;) {
        int k;
        int64_t t = find_edge(w, r, l, &k);
        if (t < 0) return 0;
        int32_t lab = w->F[t].lab[k];
        if (lab != -1) {
            if (lab < 0 || lab == X) return 0;
            int64_t p = crossing(w, a, b, r, l, (uint32_t)X, (uint32_t)lab);
            if (p < 0 || !split_edge(w, r, l, (uint32_t)p)) return 0;
            return insert_seg(w, a, (uint32_t)p, X, depth + 1) && insert_seg(w, (uint32_t)p, b, X, depth + 1);
        }
        if (!push_edge(w, r, l)) return 0;
        int64_t t2 = find_edge(w, l, r, &k);
        if (t2 < 0) return 0;
        uint32_t d = w->F[t2].v[(k + 2) % 3];
        if (d == b) break;
        int o = osign(w, a, b, d);
        if (o != 1 && o != -1) return 0;
        if (o > 0) l = d;
        else r = d;
    }
    /* flip the crossed edges away */
    uint64_t guard = 0, limit = 64 + 16 * (uint64_t)w->nq * w->nq;
    size_t head = 0;
    while (head < w->nq) {
        if (++guard > limit) return 0;
        uint32_t u = w->q[head], v = w->q[head + 1];
        head += 2;
        int k1, k2;
        int64_t t1 = find_edge(w, u, v, &k1), t2 = find_edge(w, v, u, &k2);
        if (t1 < 0 || t2 < 0) return 0;
        uint32_t c = w->F[t1].v[(k1 + 2) % 3], d = w->F[t2].v[(k2 + 2) % 3];
        int s1 = osign(w, d, v, c), s2 = osign(w, c, u, d);
        if (s1 == UNDECIDED || s2 == UNDECIDED) return 0;
        if (s1 <= 0 || s2 <= 0) { /* not strictly convex yet: later */
            if (!push_edge(w, u, v)) return 0;
            continue;
        }
        flip(w, (uint32_t)t1, k1, (uint32_t)t2, k2);
        if (c != a && c != b && d != a && d != b) {
            int sc = osign(w, a, b, c), sd = osign(w, a, b, d);
            if ((sc != 1 && sc != -1) || (sd != 1 && sd != -1)) return 0;
            if (sc != sd && !push_edge(w, c, d)) return 0;
        }
        /* the queue is compacted now and then, so it does not grow */
        if (head > 4096 && head * 2 > w->nq) {
            memmove(w->q, w->q + head, (w->nq - head) * sizeof *w->q);
            w->nq -= (uint32_t)head, head = 0;
        }
    }
    return set_label(w, a, b, X);
}

/* Lawson's flips on the free edges, only where the filter is sure: the
 * shapes are what it is for (long slivers are what rounding to floats
 * turns over), the cut is valid either way. */
static ev incircle(const work *w, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    const cvert *A = w->V + a, *B = w->V + b, *C = w->V + c, *D = w->V + d;
    ev adx = ev_sub(A->x, D->x), ady = ev_sub(A->y, D->y), bdx = ev_sub(B->x, D->x), bdy = ev_sub(B->y, D->y);
    ev cdx = ev_sub(C->x, D->x), cdy = ev_sub(C->y, D->y);
    ev al = ev_add(ev_mul(adx, adx), ev_mul(ady, ady)), bl = ev_add(ev_mul(bdx, bdx), ev_mul(bdy, bdy));
    ev cl = ev_add(ev_mul(cdx, cdx), ev_mul(cdy, cdy));
    ev t1 = ev_mul(al, ev_sub(ev_mul(bdx, cdy), ev_mul(cdx, bdy)));
    ev t2 = ev_mul(bl, ev_sub(ev_mul(cdx, ady), ev_mul(adx, cdy)));
    ev t3 = ev_mul(cl, ev_sub(ev_mul(adx, bdy), ev_mul(bdx, ady)));
    return ev_add(ev_add(t1, t2), t3);
}

static void delaunay(work *w) {
    for (int pass = 0; pass < 32; pass++) {
        int flipped = 0;
        for (uint32_t t1 = 0; t1 < w->nf; t1++)
            for (int k1 = 0; k1 < 3; k1++) {
                if (w->F[t1].lab[k1] != -1) continue;
                uint32_t u = w->F[t1].v[k1], v = w->F[t1].v[(k1 + 1) % 3], c = w->F[t1].v[(k1 + 2) % 3];
                int k2;
                int64_t t2 = find_edge(w, v, u, &k2);
                if (t2 < 0) continue;
                uint32_t d = w->F[t2].v[(k2 + 2) % 3];
                if (ev_sign(incircle(w, u, v, c, d)) <= 0) continue;
                if (osign(w, d, v, c) != 1 || osign(w, c, u, d) != 1) continue;
                flip(w, t1, k1, (uint32_t)t2, k2);
                flipped = 1;
                break;
            }
        if (!flipped) break;
    }
}

/* LPI point: edge p-q of the soup through the plane of triangle tri */
static void lpi_point(const csg_soup *s, uint32_t pu, uint32_t pv, uint32_t tri, int x, int y, ev *ex, ev *ey,
                      double pos[3], csg_i128 *num, csg_i128 *den) {
    const int64_t *p = s->P + 3 * (size_t)pu, *q = s->P + 3 * (size_t)pv;
    const uint32_t *t = s->T + 3 * (size_t)tri;
    lpi_frac(p, q, s->P + 3 * (size_t)t[0], s->P + 3 * (size_t)t[1], s->P + 3 * (size_t)t[2], num, den);
    ev tt = ev_of(0);
    ev_div(ev_i128(*num), ev_i128(*den), &tt); /* den != 0: p and q are on either side */
    *ex = ev_add(ev_of((double)p[x]), ev_mul(tt, ev_of((double)(q[x] - p[x]))));
    *ey = ev_add(ev_of((double)p[y]), ev_mul(tt, ev_of((double)(q[y] - p[y]))));
    long double f = (long double)*num / (long double)*den;
    for (int k = 0; k < 3; k++) pos[k] = (double)((long double)p[k] + f * (long double)(q[k] - p[k]));
}

typedef struct epoint {
    uint32_t v;      /* local vertex */
    csg_i128 num, den;
} epoint;

static int cmp_epoint(const void *a, const void *b) {
    const epoint *x = a, *y = b;
    return cmp_prod(x->num, y->den, y->num, x->den);
}

/* Cut local triangle i: 0 when something could not be decided. */
static int cut_one(cut_ctx *c, work *w, uint32_t i, epoint **ep, uint32_t *cep) {
    const csg_soup *s = c->s;
    uint32_t T = c->glob[i];
    const uint32_t *t = s->T + 3 * (size_t)T;
    const int64_t *P0 = s->P + 3 * (size_t)t[0], *P1 = s->P + 3 * (size_t)t[1], *P2 = s->P + 3 * (size_t)t[2];
    int ax = csg_dominant_axis(P0, P1, P2);
    w->T = T, w->x = (ax + 1) % 3, w->y = (ax + 2) % 3;
    normal128(P0, P1, P2, w->n);
    w->d = w->n[0] * P0[0] + w->n[1] * P0[1] + w->n[2] * P0[2];
    w->nv = w->nf = 0;
    int ccw = csg_orient2d(P0, P1, P2, w->x, w->y) > 0;
    for (int k = 0; k < 3; k++) {
        const int64_t *p = s->P + 3 * (size_t)t[k];
        ckey key = {t[k], 0, 0, K_INPUT};
        double pos[3] = {(double)p[0], (double)p[1], (double)p[2]};
        int64_t vi = add_vert(w, &key, ev_of((double)p[w->x]), ev_of((double)p[w->y]), pos);
        if (vi < 0) return 0;
        add_line(w->V + vi, -(k + 3)), add_line(w->V + vi, -((k + 2) % 3 + 3));
    }
    if (ccw) { if (!add_tri(w, 0, 1, 2, -2, -2, -2)) return 0; }
    else if (!add_tri(w, 0, 2, 1, -2, -2, -2)) return 0;
    /* the points on the triangle's edges, in order along each */
    for (int k = 0; k < 3; k++) {
        uint32_t u = t[k], v = t[(k + 1) % 3], lo = u < v ? u : v, hi = u < v ? v : u;
        uint32_t n = 0;
        for (uint32_t j = c->pstart[i]; j < c->pstart[i + 1]; j++) {
            const pinfo *pi = c->pi + c->plist[j];
            for (int e = 0; e < 2; e++) {
                const ckey *kk = &pi->end[e];
                if (kk->a != lo || kk->b != hi) continue;
                if (n + 1 > *cep) {
                    *cep = 2 * (n + 1);
                    epoint *q = realloc(*ep, (size_t)*cep * sizeof **ep);
                    if (!q) return w->nomem = 1, 0;
                    *ep = q;
                }
                ev ex, ey;
                double pos[3];
                lpi_point(s, lo, hi, kk->c, w->x, w->y, &ex, &ey, pos, &(*ep)[n].num, &(*ep)[n].den);
                int64_t vi = add_vert(w, kk, ex, ey, pos);
                if (vi < 0) return 0;
                add_line(w->V + vi, -(k + 3));
                (*ep)[n++].v = (uint32_t)vi;
            }
        }
        if (!n) continue;
        qsort(*ep, n, sizeof **ep, cmp_epoint);
        for (uint32_t j = 1; j < n; j++)
            if (!cmp_epoint(*ep + j - 1, *ep + j)) return 0; /* two planes through one point of the edge */
        /* along lo -> hi; the triangle's local corners are 0, 1, 2 */
        uint32_t clo = u < v ? (uint32_t)k : (uint32_t)(k + 1) % 3, chi = u < v ? (uint32_t)(k + 1) % 3 : (uint32_t)k;
        uint32_t prev = clo;
        for (uint32_t j = 0; j < n; j++) {
            if (!split_edge(w, prev, chi, (*ep)[j].v)) return 0;
            prev = (*ep)[j].v;
        }
    }
    /* the partners' edges through the triangle */
    uint32_t first_inner = w->nv;
    for (uint32_t j = c->pstart[i]; j < c->pstart[i + 1]; j++) {
        const pinfo *pi = c->pi + c->plist[j];
        for (int e = 0; e < 2; e++) {
            const ckey *kk = &pi->end[e];
            if (kk->c != T) continue;
            ev ex, ey;
            double pos[3];
            csg_i128 num, den;
            lpi_point(s, kk->a, kk->b, T, w->x, w->y, &ex, &ey, pos, &num, &den);
            if (add_vert(w, kk, ex, ey, pos) < 0) return 0;
        }
    }
    /* each end lies on its partner's segment; coplanar partners (the two
     * halves of a planar quad) share their line */
    w->npart = 0;
    for (uint32_t j = c->pstart[i]; j < c->pstart[i + 1]; j++) {
        uint32_t pr = c->plist[j];
        uint32_t X = c->pairs[2 * pr] == T ? c->pairs[2 * pr + 1] : c->pairs[2 * pr], L = X;
        const uint32_t *tx = s->T + 3 * (size_t)X;
        for (uint32_t q = 0; q < w->npart && L == X; q++) {
            const uint32_t *ty = s->T + 3 * (size_t)w->part[2 * q];
            int same = 1;
            for (int e = 0; e < 3 && same; e++)
                same = !csg_orient3d(s->P + 3 * (size_t)ty[0], s->P + 3 * (size_t)ty[1], s->P + 3 * (size_t)ty[2],
                                     s->P + 3 * (size_t)tx[e]);
            if (same) L = w->part[2 * q + 1];
        }
        if (!GROW(w->part, 2 * w->npart + 1, w->cpart)) return w->nomem = 1, 0;
        w->part[2 * w->npart] = X, w->part[2 * w->npart + 1] = L, w->npart++;
        for (uint32_t q = 0; q < w->nv; q++)
            if (key_eq(&w->V[q].key, &c->pi[pr].end[0]) || key_eq(&w->V[q].key, &c->pi[pr].end[1]))
                add_line(w->V + q, (int32_t)L);
    }
    /* ... then placed: inside a triangle, or on an edge when its names
     * put it on the line of the edge's two ends (coplanar partners) */
    for (uint32_t vi = first_inner; vi < w->nv; vi++) {
        int64_t in = -1;
        int on = -1;
        for (uint32_t f = 0; f < w->nf && in < 0; f++) {
            const uint32_t *v = w->F[f].v;
            int o[3], zero = -1, ok = 1;
            for (int e = 0; e < 3 && ok; e++) {
                o[e] = osign(w, v[e], v[(e + 1) % 3], vi);
                if (o[e] == 0 && zero < 0) zero = e;
                else ok = o[e] == 1;
            }
            if (ok) in = f, on = zero;
        }
        if (in < 0) return 0;
        if (on < 0) {
            if (!split_tri(w, (uint32_t)in, vi)) return 0;
        } else if (!split_edge(w, w->F[in].v[on], w->F[in].v[(on + 1) % 3], vi)) {
            return 0;
        }
    }
    /* the segments */
    for (uint32_t j = c->pstart[i]; j < c->pstart[i + 1]; j++) {
        uint32_t pr = c->plist[j];
        const pinfo *pi = c->pi + pr;
        uint32_t X = c->pairs[2 * pr] == T ? c->pairs[2 * pr + 1] : c->pairs[2 * pr];
        int64_t a = -1, b = -1;
        for (uint32_t q = 0; q < w->nv; q++) {
            if (key_eq(&w->V[q].key, &pi->end[0])) a = q;
            if (key_eq(&w->V[q].key, &pi->end[1])) b = q;
        }
        if (a < 0 || b < 0 || a == b || !insert_seg(w, (uint32_t)a, (uint32_t)b, (int32_t)X, 0)) return 0;
    }
    (void)ccw;
    delaunay(w);
    return 1;
}

/* Copy a cut triangle's result into its task's output; pieces turned to
 * the triangle's own orientation. */
static int emit(tout *o, const work *w, uint32_t i, int ccw) {
    uint32_t base = o->nv;
    for (uint32_t v = 0; v < w->nv; v++) {
        if (!GROW(o->V, o->nv, o->cv)) return 0;
        o->V[o->nv++] = w->V[v];
        if (w->V[v].key.type == K_TPI) {
            if (!GROW(o->R, o->nr, o->cr)) return 0;
            o->R[o->nr].key = w->V[v].key, o->R[o->nr++].by = w->T;
        }
    }
    for (uint32_t f = 0; f < w->nf; f++) {
        if (!GROW(o->F, o->nf, o->cf)) return 0;
        piece *p = o->F + o->nf++;
        const uint32_t *v = w->F[f].v;
        p->v[0] = base + v[0];
        p->v[1] = base + (ccw ? v[1] : v[2]);
        p->v[2] = base + (ccw ? v[2] : v[1]);
        p->src = i;
    }
    return 1;
}

static void tri_task(void *vc, unsigned task, size_t begin, size_t end) {
    cut_ctx *c = vc;
    tout *o = c->outs + task;
    work w;
    memset(&w, 0, sizeof w);
    w.s = c->s;
    epoint *ep = NULL;
    uint32_t cep = 0;
    for (size_t i = begin; i < end && !o->nomem; i++) {
        int ok = 1;
        for (uint32_t j = c->pstart[i]; j < c->pstart[i + 1] && ok; j++) ok = c->pi[c->plist[j]].simple;
        if (ok) ok = cut_one(c, &w, (uint32_t)i, &ep, &cep);
        if (w.nomem) { o->nomem = 1; break; }
        if (!ok) { c->bad[i] = 1; continue; }
        const uint32_t *t = c->s->T + 3 * (size_t)c->glob[i];
        const int64_t *P = c->s->P;
        int ccw = csg_orient2d(P + 3 * (size_t)t[0], P + 3 * (size_t)t[1], P + 3 * (size_t)t[2], w.x, w.y) > 0;
        if (!emit(o, &w, (uint32_t)i, ccw)) o->nomem = 1;
    }
    free(w.V), free(w.F), free(w.q), free(w.part), free(ep);
}

/* ---- the whole cut ----------------------------------------------------------- */
typedef struct vref {
    ckey key;
    uint32_t task, v; /* the task's vertex */
} vref;

static int cmp_vref(const void *a, const void *b) {
    const vref *x = a, *y = b;
    int k = key_cmp(&x->key, &y->key);
    if (k) return k;
    return x->task != y->task ? (x->task < y->task ? -1 : 1) : (x->v > y->v) - (x->v < y->v);
}
static int cmp_tpi(const void *a, const void *b) {
    const tpi_rec *x = a, *y = b;
    int k = key_cmp(&x->key, &y->key);
    return k ? k : (x->by > y->by) - (x->by < y->by);
}

void csg_cut_free(csg_cut *c, const cg_csg_hooks *hooks) {
    free(c->all.pts), free(c->all.tri), free(c->all.src), free(c->names);
    if (hooks && hooks->free && (c->hook.state || c->hook.tri)) hooks->free(&c->hook);
    memset(c, 0, sizeof *c);
}

cg_result csg_cut_run(const csg_soup *s, const double *pts, const uint32_t *pairs, uint64_t npairs,
                      const cg_csg_hooks *hooks, int fast, unsigned nthreads, csg_cut *out, cg_error *err) {
    memset(out, 0, sizeof *out);
    cg_result rc = CG_OK;
    cut_ctx c;
    memset(&c, 0, sizeof c);
    c.s = s, c.pairs = pairs, c.npairs = npairs;
    uint32_t *par = NULL, *hook_pairs = NULL, *id = NULL;
    uint8_t *badc = NULL;
    vref *refs = NULL;
    tpi_rec *R = NULL;
    unsigned ntask = nthreads ? nthreads : 1;
    if (ntask > CG_PARALLEL_MAX) ntask = CG_PARALLEL_MAX;
    c.pi = malloc((size_t)(npairs + 1) * sizeof *c.pi);
    c.loc = malloc(((size_t)s->nt + 1) * sizeof *c.loc);
    c.outs = calloc(ntask, sizeof *c.outs);
    if (!c.pi || !c.loc || !c.outs) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    /* local numbering and the pairs of each triangle */
    for (uint32_t t = 0; t < s->nt; t++) c.loc[t] = UINT32_MAX;
    for (uint64_t i = 0; i < 2 * npairs; i++)
        if (c.loc[pairs[i]] == UINT32_MAX) c.loc[pairs[i]] = c.nloc++;
    c.glob = malloc(((size_t)c.nloc + 1) * sizeof *c.glob);
    c.pstart = calloc((size_t)c.nloc + 2, sizeof *c.pstart);
    c.plist = malloc((size_t)(2 * npairs + 1) * sizeof *c.plist);
    c.bad = calloc((size_t)c.nloc + 1, 1);
    par = malloc(((size_t)c.nloc + 1) * sizeof *par);
    if (!c.glob || !c.pstart || !c.plist || !c.bad || !par) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        goto done;
    }
    for (uint32_t t = 0; t < s->nt; t++)
        if (c.loc[t] != UINT32_MAX) c.glob[c.loc[t]] = t;
    for (uint64_t i = 0; i < 2 * npairs; i++) c.pstart[c.loc[pairs[i]] + 1]++;
    for (uint32_t i = 0; i < c.nloc; i++) c.pstart[i + 1] += c.pstart[i];
    {
        uint32_t *fill = malloc(((size_t)c.nloc + 1) * sizeof *fill);
        if (!fill) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        memcpy(fill, c.pstart, (size_t)c.nloc * sizeof *fill);
        for (uint64_t i = 0; i < 2 * npairs; i++) c.plist[fill[c.loc[pairs[i]]]++] = (uint32_t)(i / 2);
        free(fill);
    }
    cg_uf_init(par, c.nloc);
    for (uint64_t i = 0; i < npairs; i++) cg_uf_union(par, c.loc[pairs[2 * i]], c.loc[pairs[2 * i + 1]]);
    if (fast) {
        cg_parallel_for(npairs > 256 ? ntask : 1, npairs, pair_task, &c);
        cg_parallel_for(c.nloc > 64 ? ntask : 1, c.nloc, tri_task, &c);
        for (unsigned k = 0; k < ntask; k++)
            if (c.outs[k].nomem) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory in the cut"); goto done; }
    } else {
        for (uint32_t i = 0; i < c.nloc; i++) c.bad[i] = 1;
    }
    /* sets with an undecided triangle go to the hook; so do sets whose
     * three-plane points are not made by all three of their triangles */
    badc = calloc((size_t)c.nloc + 1, 1);
    if (!badc) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t i = 0; i < c.nloc; i++)
        if (c.bad[i]) badc[cg_uf_find(par, i)] = 1;
    uint64_t nr = 0, nref = 0;
    for (unsigned k = 0; k < ntask; k++) nr += c.outs[k].nr, nref += c.outs[k].nv;
    R = malloc((size_t)(nr + 1) * sizeof *R);
    if (!R) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    nr = 0;
    for (unsigned k = 0; k < ntask; k++) memcpy(R + nr, c.outs[k].R, (size_t)c.outs[k].nr * sizeof *R), nr += c.outs[k].nr;
    qsort(R, nr, sizeof *R, cmp_tpi);
    for (uint64_t i = 0; i < nr;) {
        uint64_t j = i + 1;
        while (j < nr && key_eq(&R[j].key, &R[i].key)) j++;
        int ok = j - i == 3 && R[i].by == R[i].key.a && R[i + 1].by == R[i].key.b && R[i + 2].by == R[i].key.c;
        if (!ok)
            for (uint64_t q = i; q < j; q++) badc[cg_uf_find(par, c.loc[R[q].by])] = 1;
        i = j;
    }
    /* the certified sets: name each point once */
    refs = malloc((size_t)(nref + 1) * sizeof *refs);
    if (!refs) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    uint64_t nf = 0;
    nref = 0;
    for (unsigned k = 0; k < ntask; k++) {
        const tout *o = c.outs + k;
        for (uint32_t f = 0; f < o->nf; f++) nf += !badc[cg_uf_find(par, o->F[f].src)];
        for (uint32_t v = 0; v < o->nv; v++)
            if (o->V[v].key.type != K_INPUT) refs[nref].key = o->V[v].key, refs[nref].task = k, refs[nref++].v = v;
    }
    qsort(refs, nref, sizeof *refs, cmp_vref);
    id = NULL;
    uint32_t **vid = calloc(ntask, sizeof *vid);
    if (!vid) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (unsigned k = 0; k < ntask && !rc; k++) {
        vid[k] = malloc(((size_t)c.outs[k].nv + 1) * sizeof **vid);
        if (!vid[k]) rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        else
            for (uint32_t v = 0; v < c.outs[k].nv; v++)
                vid[k][v] = c.outs[k].V[v].key.type == K_INPUT ? c.outs[k].V[v].key.a : UINT32_MAX;
    }
    uint32_t nnew = 0;
    double *P = NULL;
    if (!rc) {
        P = malloc(((size_t)nref + 1) * 3 * sizeof *P);
        if (!P) rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    }
    for (uint64_t i = 0; i < nref && !rc;) {
        uint64_t j = i + 1;
        while (j < nref && key_eq(&refs[j].key, &refs[i].key)) j++;
        memcpy(P + 3 * (size_t)nnew, c.outs[refs[i].task].V[refs[i].v].p, 3 * sizeof *P);
        for (uint64_t q = i; q < j; q++) vid[refs[q].task][refs[q].v] = s->np + nnew;
        nnew++;
        i = j;
    }
    /* the hook's part */
    uint64_t nh = 0;
    if (!rc) {
        for (uint64_t i = 0; i < npairs; i++) nh += badc[cg_uf_find(par, c.loc[pairs[2 * i]])];
        if (nh) {
            if (!hooks || !hooks->cut)
                rc = cg_error_set(err, CG_ERR_UNSUPPORTED,
                                  "csg: the inputs touch or overlap (coplanar faces, a corner on a face) and no exact "
                                  "cut is available for that (cg was built without the CGAL bridge): use --method sdf");
            else if (!(hook_pairs = malloc((size_t)(2 * nh) * sizeof *hook_pairs)))
                rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
            else {
                nh = 0;
                for (uint64_t i = 0; i < npairs; i++)
                    if (badc[cg_uf_find(par, c.loc[pairs[2 * i]])])
                        hook_pairs[2 * nh] = pairs[2 * i], hook_pairs[2 * nh + 1] = pairs[2 * i + 1], nh++;
                rc = hooks->cut(pts, s->np, s->T, s->nt, hook_pairs, nh, &out->hook, err);
            }
        }
    }
    if (!rc) {
        uint32_t nt = (uint32_t)nf + out->hook.ntri, np = nnew + out->hook.npts;
        out->all.pts = malloc(((size_t)np + 1) * 3 * sizeof *out->all.pts);
        out->all.tri = malloc(((size_t)nt + 1) * 3 * sizeof *out->all.tri);
        out->all.src = malloc(((size_t)nt + 1) * sizeof *out->all.src);
        ckey *names = malloc((3 * nf + 1) * sizeof *names);
        out->names = names;
        if (!out->all.pts || !out->all.tri || !out->all.src || !names) rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        else {
            memcpy(out->all.pts, P, (size_t)nnew * 3 * sizeof *P);
            if (out->hook.npts) memcpy(out->all.pts + 3 * (size_t)nnew, out->hook.pts, (size_t)out->hook.npts * 3 * sizeof *P);
            uint32_t f = 0;
            for (unsigned k = 0; k < ntask; k++) {
                const tout *o = c.outs + k;
                for (uint32_t q = 0; q < o->nf; q++) {
                    if (badc[cg_uf_find(par, o->F[q].src)]) continue;
                    for (int e = 0; e < 3; e++) {
                        out->all.tri[3 * (size_t)f + e] = vid[k][o->F[q].v[e]];
                        names[3 * (size_t)f + e] = o->V[o->F[q].v[e]].key;
                    }
                    out->all.src[f++] = c.glob[o->F[q].src];
                }
            }
            for (uint32_t q = 0; q < out->hook.ntri; q++, f++) {
                for (int e = 0; e < 3; e++) {
                    uint32_t v = out->hook.tri[3 * (size_t)q + e];
                    out->all.tri[3 * (size_t)f + e] = v < s->np ? v : v + nnew;
                }
                out->all.src[f] = out->hook.src[q];
            }
            out->all.ntri = nt, out->all.npts = np;
            out->nfast = (uint32_t)nf, out->hook_pairs = nh;
            for (uint32_t i = 0; i < c.nloc; i++)
                if (!badc[cg_uf_find(par, i)]) out->fast_triangles++;
        }
    }
    free(P);
    for (unsigned k = 0; vid && k < ntask; k++) free(vid[k]);
    free(vid);
done:
    if (rc) csg_cut_free(out, hooks);
    for (unsigned k = 0; c.outs && k < ntask; k++) free(c.outs[k].V), free(c.outs[k].F), free(c.outs[k].R);
    free(c.outs), free(c.pi), free(c.loc), free(c.glob), free(c.pstart), free(c.plist), free(c.bad);
    free(par), free(badc), free(refs), free(R), free(hook_pairs), free(id);
    return rc;
}

/* ---- winding numbers from a piece ------------------------------------------ */

static double big_double(const big *a) {
    double x = 0;
    for (int i = BN - 1; i >= 0; i--) x = x * 18446744073709551616.0 + (double)a->d[i];
    return a->neg ? -x : x;
}

/* sign of (q - p)_u (o_v - p_v) - (q - p)_v (o_u - p_u) for o = O / W */
static int side_big(const int64_t *p, const int64_t *q, const big O[4], int u, int v) {
    big a, b, t, x, y;
    big_i128(&t, p[v]), big_mul(&t, &t, &O[3]), big_addsub(&a, &O[v], &t, 1);
    big_i128(&t, q[u] - p[u]), big_mul(&x, &t, &a);
    big_i128(&t, p[u]), big_mul(&t, &t, &O[3]), big_addsub(&b, &O[u], &t, 1);
    big_i128(&t, q[v] - p[v]), big_mul(&y, &t, &b);
    big_addsub(&x, &x, &y, 1);
    int s = big_sign(&x) * big_sign(&O[3]);
    if (s) return s;
    /* the origin shifted by (e, e^2): as csg_winding.c's side_perturbed */
    if (p[v] != q[v]) return p[v] > q[v] ? 1 : -1;
    return (q[u] > p[u]) - (q[u] < p[u]);
}

int csg_cut_ray_winding(const csg_cut *c, uint32_t k, const csg_soup *s, const uint32_t *label, uint32_t nlabels,
                        int axis, const csg_ray_grid *grids, int *w, int *facing) {
    memset(w, 0, nlabels * sizeof *w);
    const ckey *nm = (const ckey *)c->names + 3 * (size_t)k;
    uint32_t t = c->all.src[k];
    const uint32_t *T = s->T + 3 * (size_t)t;
    const int64_t *a = s->P + 3 * (size_t)T[0], *b = s->P + 3 * (size_t)T[1], *cc = s->P + 3 * (size_t)T[2];
    int ax = axis >= 0 ? axis : csg_dominant_axis(a, b, cc), u = (ax + 1) % 3, v = (ax + 2) % 3;
    *facing = csg_orient2d(a, b, cc, u, v);
    if (!*facing) return 1;
    /* the centroid: sum of X_i W_j W_k over 3 W_1 W_2 W_3 */
    big h[3][4], O[4], t1, t2;
    for (int i = 0; i < 3; i++) hom3(s, &nm[i], h[i]);
    for (int i = 0; i < 3; i++) {
        big_i128(&O[i], 0);
        for (int j = 0; j < 3; j++) {
            big_mul(&t1, &h[(j + 1) % 3][3], &h[(j + 2) % 3][3]);
            big_mul(&t2, &h[j][i], &t1);
            big_addsub(&O[i], &O[i], &t2, 0);
        }
    }
    big_mul(&t1, &h[0][3], &h[1][3]), big_mul(&t1, &t1, &h[2][3]), big_i128(&t2, 3), big_mul(&O[3], &t1, &t2);
    double od[3], W = big_double(&O[3]);
    for (int i = 0; i < 3; i++) od[i] = big_double(&O[i]) / W;
    const csg_ray_grid *g = grids && grids[ax].ready ? &grids[ax] : NULL;
    const uint32_t *list = NULL, *list2 = NULL;
    uint32_t n1 = s->nt, n2 = 0;
    if (g) csg_ray_grid_cell(g, od[u], od[v], &list, &n1), list2 = g->big, n2 = g->nbig;
    for (uint32_t i = 0; i < n1 + n2; i++) {
        uint32_t q = !g ? i : i < n1 ? list[i] : list2[i - n1];
        if (q == t) continue;
        const uint32_t *Q = s->T + 3 * (size_t)q;
        const int64_t *p0 = s->P + 3 * (size_t)Q[0], *p1 = s->P + 3 * (size_t)Q[1], *p2 = s->P + 3 * (size_t)Q[2];
        /* boxes in doubles, with a margin far above the centroid's rounding */
        double lo[3], hi[3];
        for (int e = 0; e < 3; e++) {
            double x0 = (double)p0[e], x1 = (double)p1[e], x2 = (double)p2[e];
            lo[e] = fmin(x0, fmin(x1, x2)), hi[e] = fmax(x0, fmax(x1, x2));
        }
        double m = 1 + 1e-9 * (fabs(od[0]) + fabs(od[1]) + fabs(od[2]));
        if (od[u] < lo[u] - m || od[u] > hi[u] + m || od[v] < lo[v] - m || od[v] > hi[v] + m || hi[ax] < od[ax] - m)
            continue;
        int sg = csg_orient2d(p0, p1, p2, u, v);
        if (!sg) continue; /* parallel to the ray */
        if (side_big(p0, p1, O, u, v) != sg || side_big(p1, p2, O, u, v) != sg || side_big(p2, p0, O, u, v) != sg)
            continue;
        /* ahead: n . (o - p0), times W's sign */
        csg_i128 n[3];
        normal128(p0, p1, p2, n);
        big acc, x, y;
        big_i128(&acc, 0);
        for (int e = 0; e < 3; e++) {
            big_i128(&x, p0[e]), big_mul(&x, &x, &O[3]), big_addsub(&y, &O[e], &x, 1);
            big_i128(&x, n[e]), big_mul(&x, &x, &y), big_addsub(&acc, &acc, &x, 0);
        }
        int o3 = big_sign(&acc) * big_sign(&O[3]);
        if (!o3) return 0;
        if (o3 * sg >= 0) continue;
        w[label[q]] += sg;
    }
    return 1;
}
