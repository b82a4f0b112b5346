/* cg_holefill.c - Liepa 2003 hole filling: triangulate, refine, fair.
 *
 * Each boundary loop of the half-edge mesh becomes a "patch" with local
 * vertex ids: 0..n-1 are the loop vertices (fixed), n.. the inserted ones.
 * The patch keeps its triangles in a flat array and its directed edges in
 * a small open-addressing hash (edge -> 3*triangle + corner), which is all
 * the topology that splits and flips need.  Patches are appended to the
 * mesh at the end, so on any error the mesh is untouched.
 */
#include "cg_holefill.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_geom.h"
#include "cg_he.h"
#include "cg_uf.h"

#define NONE UINT32_MAX
#define DP_MAX 200u           /* loops longer than this are split before the O(n^3) DP */
#define DOT_TOL 1e-9          /* worst dihedral cosines closer than this tie (then area decides) */
#define MAX_NEW_VERTS (1u << 22)

/* ---- small vector helpers (double) -------------------------------------- */

static void sub3(const double *a, const double *b, double *o) {
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}
static void cross3(const double *a, const double *b, double *o) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double len3(const double *a) { return sqrt(dot3(a, a)); }
static double dist3(const double *a, const double *b) {
    double d[3];
    sub3(a, b, d);
    return len3(d);
}
/* Area vector (a-c... ) of triangle abc: |out| = 2 * area. */
static void tri_cross(const double *a, const double *b, const double *c, double *o) {
    double u[3], v[3];
    sub3(b, a, u);
    sub3(c, a, v);
    cross3(u, v, o);
}
/* Unit normal of abc and its area; a zero normal when degenerate. */
static double tri_normal(const double *a, const double *b, const double *c, double *n) {
    tri_cross(a, b, c, n);
    double l = len3(n);
    if (l > 0 && isfinite(l)) {
        n[0] /= l, n[1] /= l, n[2] /= l;
    } else {
        n[0] = n[1] = n[2] = 0;
        l = 0;
    }
    return 0.5 * l;
}
/* Interior angle at c of triangle abc. */
static double angle_at(const double *a, const double *b, const double *c) {
    double u[3], v[3], w[3];
    sub3(a, c, u);
    sub3(b, c, v);
    cross3(u, v, w);
    return atan2(len3(w), dot3(u, v));
}

/* ---- hash map u64 -> u32 with tombstones -------------------------------- */

#define HK_EMPTY 0u
#define HK_TOMB 1u

typedef struct hmap {
    uint64_t *k;
    uint32_t *v;
    uint32_t cap, used, live; /* used counts live + tombstones */
} hmap;

static uint64_t ekey(uint32_t a, uint32_t b) { return ((uint64_t)(a + 1u) << 32) | (uint64_t)(b + 1u); }
static uint64_t ukey(uint32_t a, uint32_t b) { return a < b ? ekey(a, b) : ekey(b, a); }
static uint32_t hslot(uint64_t k, uint32_t cap) {
    return (uint32_t)((k * 0x9E3779B97F4A7C15ull) >> 32) & (cap - 1u);
}
static void hmap_free(hmap *h) {
    free(h->k);
    free(h->v);
    memset(h, 0, sizeof *h);
}
static int hmap_grow(hmap *h, uint32_t need) {
    uint32_t cap = 64;
    while (cap < 2u * need + 16u) cap *= 2u;
    uint64_t *k = calloc(cap, sizeof *k);
    uint32_t *v = malloc(cap * sizeof *v);
    if (!k || !v) {
        free(k);
        free(v);
        return 0;
    }
    for (uint32_t i = 0; i < h->cap; i++) {
        if (h->k[i] <= HK_TOMB) continue;
        uint32_t s = hslot(h->k[i], cap);
        while (k[s] != HK_EMPTY) s = (s + 1u) & (cap - 1u);
        k[s] = h->k[i];
        v[s] = h->v[i];
    }
    free(h->k);
    free(h->v);
    h->k = k, h->v = v, h->cap = cap, h->used = h->live;
    return 1;
}
static uint32_t hmap_get(const hmap *h, uint64_t key) {
    if (!h->cap) return NONE;
    for (uint32_t s = hslot(key, h->cap);; s = (s + 1u) & (h->cap - 1u)) {
        if (h->k[s] == HK_EMPTY) return NONE;
        if (h->k[s] == key) return h->v[s];
    }
}
static int hmap_put(hmap *h, uint64_t key, uint32_t val) {
    if (2u * (h->used + 1u) > h->cap && !hmap_grow(h, h->live + 1u)) return 0;
    uint32_t tomb = NONE, s = hslot(key, h->cap);
    for (;; s = (s + 1u) & (h->cap - 1u)) {
        if (h->k[s] == key) {
            h->v[s] = val;
            return 1;
        }
        if (h->k[s] == HK_TOMB && tomb == NONE) tomb = s;
        if (h->k[s] == HK_EMPTY) break;
    }
    if (tomb != NONE) s = tomb;
    else h->used++;
    h->k[s] = key;
    h->v[s] = val;
    h->live++;
    return 1;
}
static void hmap_del(hmap *h, uint64_t key) {
    if (!h->cap) return;
    for (uint32_t s = hslot(key, h->cap);; s = (s + 1u) & (h->cap - 1u)) {
        if (h->k[s] == HK_EMPTY) return;
        if (h->k[s] == key) {
            h->k[s] = HK_TOMB;
            h->live--;
            return;
        }
    }
}
static void hmap_clear(hmap *h) {
    if (h->cap) memset(h->k, 0, h->cap * sizeof *h->k);
    h->used = h->live = 0;
}

/* ---- the patch ----------------------------------------------------------- */

typedef struct patch {
    uint32_t n;          /* loop vertices: local ids 0..n-1 */
    uint32_t nv, capv;   /* all local vertices */
    double *p;           /* 3*capv positions */
    double *sig;         /* capv: Liepa's scale (mean edge length around the vertex) */
    float *uv, *col;     /* 2*capv / 4*capv when the mesh has them */
    int has_uv, has_col;
    uint32_t nt, capt;
    uint32_t *t;         /* 3*capt local vertex ids */
    hmap e;              /* directed patch edge (a, b) -> 3*t + corner of a */
    hmap me;             /* undirected mesh edges between loop vertices */
} patch;

static void patch_free(patch *P) {
    free(P->p);
    free(P->sig);
    free(P->uv);
    free(P->col);
    free(P->t);
    hmap_free(&P->e);
    hmap_free(&P->me);
    memset(P, 0, sizeof *P);
}
static int grow(void **a, uint32_t *cap, uint32_t need, size_t elem) {
    if (need <= *cap) return 1;
    uint32_t c = *cap ? *cap : 64;
    while (c < need) c *= 2u;
    void *r = realloc(*a, (size_t)c * elem);
    if (!r) return 0;
    *a = r;
    *cap = c;
    return 1;
}
static int patch_reserve_v(patch *P, uint32_t need) {
    if (need <= P->capv) return 1;
    uint32_t c = P->capv ? P->capv : 64, c0;
    while (c < need) c *= 2u;
    c0 = P->capv;
    if (!grow((void **)&P->p, &c0, c, 3 * sizeof(double))) return 0;
    c0 = P->capv;
    if (!grow((void **)&P->sig, &c0, c, sizeof(double))) return 0;
    c0 = P->capv;
    if (P->has_uv && !grow((void **)&P->uv, &c0, c, 2 * sizeof(float))) return 0;
    c0 = P->capv;
    if (P->has_col && !grow((void **)&P->col, &c0, c, 4 * sizeof(float))) return 0;
    P->capv = c;
    return 1;
}
/* Record triangle t = (a, b, c) in the edge map. */
static int set_tri(patch *P, uint32_t t, uint32_t a, uint32_t b, uint32_t c) {
    uint32_t *T = P->t + 3 * t;
    T[0] = a, T[1] = b, T[2] = c;
    return hmap_put(&P->e, ekey(a, b), 3 * t) && hmap_put(&P->e, ekey(b, c), 3 * t + 1) &&
           hmap_put(&P->e, ekey(c, a), 3 * t + 2);
}
static void unset_tri(patch *P, uint32_t t) {
    const uint32_t *T = P->t + 3 * t;
    hmap_del(&P->e, ekey(T[0], T[1]));
    hmap_del(&P->e, ekey(T[1], T[2]));
    hmap_del(&P->e, ekey(T[2], T[0]));
}
static int add_tri(patch *P, uint32_t a, uint32_t b, uint32_t c) {
    uint32_t cap = P->capt;
    if (!grow((void **)&P->t, &cap, P->nt + 1, 3 * sizeof(uint32_t))) return 0;
    P->capt = cap;
    return set_tri(P, P->nt++, a, b, c);
}
/* An edge (a, b) exists in the patch or, between loop vertices, in the mesh. */
static int edge_exists(const patch *P, uint32_t a, uint32_t b) {
    if (a < P->n && b < P->n && hmap_get(&P->me, ukey(a, b)) != NONE) return 1;
    return hmap_get(&P->e, ekey(a, b)) != NONE || hmap_get(&P->e, ekey(b, a)) != NONE;
}

/* ---- 1. triangulation: Liepa / Barequet-Sharir dynamic programming ------- */

/* Sub-polygon: local vertex ids idx[0..s-1]; en[3e] the unit normal of the
 * face outside edge (idx[e], idx[e+1]) or has[e] = 0 for a cut edge. */
typedef struct poly {
    uint32_t s;
    uint32_t *idx;
    double *en;
    uint8_t *has;
} poly;

/* "a is better than b": larger worst-dihedral cosine first, then smaller area. */
static int better(double ad, double aa, double bd, double ba) {
    if (fabs(ad - bd) > DOT_TOL) return ad > bd;
    return aa < ba;
}

typedef struct dpbuf {
    double *dot, *area, *nrm;
    uint32_t *best;
    size_t cap;
} dpbuf;

static void dpbuf_free(dpbuf *b) {
    free(b->dot);
    free(b->area);
    free(b->nrm);
    free(b->best);
    memset(b, 0, sizeof *b);
}

/* O(s^3) DP over a polygon of at most DP_MAX vertices.  Returns 1 on
 * success, 0 when no valid triangulation exists (every diagonal blocked by
 * an existing edge), -1 on out of memory. */
static int dp_triangulate(patch *P, const poly *Q, dpbuf *B) {
    uint32_t s = Q->s;
    size_t ss = (size_t)s * s;
    if (ss > B->cap) {
        dpbuf_free(B);
        B->dot = malloc(ss * sizeof *B->dot);
        B->area = malloc(ss * sizeof *B->area);
        B->nrm = malloc(3 * ss * sizeof *B->nrm);
        B->best = malloc(ss * sizeof *B->best);
        if (!B->dot || !B->area || !B->nrm || !B->best) {
            dpbuf_free(B);
            return -1;
        }
        B->cap = ss;
    }
    double *D = B->dot, *A = B->area, *N = B->nrm;
    uint32_t *O = B->best;
    const uint32_t *I = Q->idx;
    for (uint32_t i = 0; i + 1 < s; i++) {
        D[i * s + i + 1] = 2.0; /* no triangle yet: neutral */
        A[i * s + i + 1] = 0;
        O[i * s + i + 1] = NONE - 1; /* valid leaf */
    }
    for (uint32_t d = 2; d < s; d++) {
        for (uint32_t i = 0; i + d < s; i++) {
            uint32_t k = i + d, ik = i * s + k;
            O[ik] = NONE;
            if (!(i == 0 && k == s - 1) && edge_exists(P, I[i], I[k])) continue;
            double bd = -DBL_MAX, ba = DBL_MAX, bn[3] = {0, 0, 0};
            uint32_t bm = NONE;
            const double *pi = P->p + 3 * I[i], *pk = P->p + 3 * I[k];
            for (uint32_t m = i + 1; m < k; m++) {
                uint32_t im = i * s + m, mk = m * s + k;
                if (O[im] == NONE || O[mk] == NONE) continue;
                double nt[3], dmin;
                double a = tri_normal(pi, P->p + 3 * I[m], pk, nt);
                if (a <= 0) {
                    dmin = -3.0; /* degenerate: worse than any fold */
                } else {
                    double c;
                    dmin = D[im] < D[mk] ? D[im] : D[mk];
                    c = (m == i + 1) ? (Q->has[i] ? dot3(nt, Q->en + 3 * i) : 1.0) : dot3(nt, N + 3 * im);
                    if (c < dmin) dmin = c;
                    c = (k == m + 1) ? (Q->has[m] ? dot3(nt, Q->en + 3 * m) : 1.0) : dot3(nt, N + 3 * mk);
                    if (c < dmin) dmin = c;
                    if (i == 0 && k == s - 1 && Q->has[s - 1]) {
                        c = dot3(nt, Q->en + 3 * (s - 1));
                        if (c < dmin) dmin = c;
                    }
                }
                double ta = a + A[im] + A[mk];
                if (bm == NONE || better(dmin, ta, bd, ba)) {
                    bd = dmin, ba = ta, bm = m;
                    memcpy(bn, nt, sizeof bn);
                }
            }
            if (bm == NONE) continue;
            D[ik] = bd, A[ik] = ba, O[ik] = bm;
            memcpy(N + 3 * ik, bn, sizeof bn);
        }
    }
    if (O[s - 1] == NONE) return 0;
    /* Emit the triangles: explicit stack of (i, k) ranges. */
    uint32_t *stk = malloc(2 * (size_t)s * sizeof *stk), sp = 0;
    if (!stk) return -1;
    stk[sp++] = 0, stk[sp++] = s - 1;
    while (sp) {
        uint32_t k = stk[--sp], i = stk[--sp];
        if (k - i < 2) continue;
        uint32_t m = O[i * s + k];
        if (!add_tri(P, I[i], I[m], I[k])) {
            free(stk);
            return -1;
        }
        stk[sp++] = i, stk[sp++] = m;
        stk[sp++] = m, stk[sp++] = k;
    }
    free(stk);
    return 1;
}

/* Triangulate a polygon, splitting it along its narrowest waist while it is
 * longer than DP_MAX (a 2000-edge hole then costs a few DPs of 200). */
static int triangulate_poly(patch *P, const poly *Q, dpbuf *B, int depth) {
    uint32_t s = Q->s;
    if (s < 3) return 1;
    if (s <= DP_MAX || depth > 64) {
        if (s > DP_MAX) return 0;
        return dp_triangulate(P, Q, B);
    }
    /* Arc length prefix sums along the polygon. */
    double *arc = malloc(((size_t)s + 1) * sizeof *arc);
    if (!arc) return -1;
    arc[0] = 0;
    for (uint32_t e = 0; e < s; e++)
        arc[e + 1] = arc[e] + dist3(P->p + 3 * Q->idx[e], P->p + 3 * Q->idx[(e + 1) % s]);
    double total = arc[s], bestr = DBL_MAX;
    uint32_t bi = NONE, bj = NONE;
    for (uint32_t i = 0; i < s; i++) {
        for (uint32_t j = i + s / 3; j <= i + s - s / 3 && j < s; j++) {
            if (j <= i + 1) continue;
            double a = arc[j] - arc[i], b = total - a, mn = a < b ? a : b;
            double r = dist3(P->p + 3 * Q->idx[i], P->p + 3 * Q->idx[j]) / (mn > 0 ? mn : DBL_MIN);
            if (r < bestr && !edge_exists(P, Q->idx[i], Q->idx[j])) bestr = r, bi = i, bj = j;
        }
    }
    free(arc);
    if (bi == NONE) return 0;
    /* Two halves: idx[bi..bj] (cut edge bj->bi closes it) and idx[bj..bi+s]. */
    int rc = 1;
    for (int half = 0; half < 2 && rc == 1; half++) {
        uint32_t a = half ? bj : bi, b = half ? bi + s : bj, hs = b - a + 1;
        poly H;
        H.s = hs;
        H.idx = malloc(hs * sizeof *H.idx);
        H.en = malloc(3 * (size_t)hs * sizeof *H.en);
        H.has = malloc(hs);
        if (!H.idx || !H.en || !H.has) rc = -1;
        else {
            for (uint32_t q = 0; q < hs; q++) {
                uint32_t src = (a + q) % s;
                H.idx[q] = Q->idx[src];
                H.has[q] = q + 1 < hs ? Q->has[src] : 0; /* last edge is the cut */
                memcpy(H.en + 3 * q, Q->en + 3 * src, 3 * sizeof(double));
            }
            rc = triangulate_poly(P, &H, B, depth + 1);
        }
        free(H.idx);
        free(H.en);
        free(H.has);
    }
    return rc;
}

/* ---- 2. refinement (Liepa section 4) -------------------------------------- */

/* Flip edge (a, b) of triangle t if the two triangles around it are not
 * locally Delaunay (opposite angles sum above pi) and the flip keeps them
 * facing the same way.  Returns 1 when flipped. */
static int relax_edge(patch *P, uint32_t a, uint32_t b) {
    uint32_t e1 = hmap_get(&P->e, ekey(a, b)), e2 = hmap_get(&P->e, ekey(b, a));
    if (e1 == NONE || e2 == NONE) return 0; /* loop edge: the mesh is on the other side */
    uint32_t t1 = e1 / 3, t2 = e2 / 3;
    uint32_t c = P->t[3 * t1 + (e1 % 3 + 2) % 3], d = P->t[3 * t2 + (e2 % 3 + 2) % 3];
    if (c == d || edge_exists(P, c, d)) return 0;
    const double *pa = P->p + 3 * a, *pb = P->p + 3 * b, *pc = P->p + 3 * c, *pd = P->p + 3 * d;
    if (angle_at(pa, pb, pc) + angle_at(pa, pb, pd) <= M_PI + 1e-9) return 0;
    /* New triangles (a, d, c) and (d, b, c) must not fold over. */
    double n1[3], n2[3], m1[3], m2[3], s[3];
    tri_normal(pa, pb, pc, n1); /* zero when degenerate: then only the new pair is checked */
    tri_normal(pb, pa, pd, n2);
    s[0] = n1[0] + n2[0], s[1] = n1[1] + n2[1], s[2] = n1[2] + n2[2];
    if (tri_normal(pa, pd, pc, m1) <= 0 || tri_normal(pd, pb, pc, m2) <= 0) return 0;
    if (dot3(m1, m2) < 0.0 || dot3(m1, s) <= 0 || dot3(m2, s) <= 0) return 0;
    unset_tri(P, t1);
    unset_tri(P, t2);
    if (!set_tri(P, t1, a, d, c) || !set_tri(P, t2, d, b, c)) return -1;
    return 1;
}

/* Relax every interior edge until none flips (bounded).  -1 on OOM. */
static int relax_all(patch *P) {
    for (int pass = 0; pass < 100; pass++) {
        uint32_t flips = 0;
        for (uint32_t t = 0; t < P->nt; t++) {
            for (int k = 0; k < 3; k++) {
                uint32_t a = P->t[3 * t + k], b = P->t[3 * t + (k + 1) % 3];
                if (a > b) continue; /* each interior edge once */
                int r = relax_edge(P, a, b);
                if (r < 0) return -1;
                flips += (uint32_t)r;
                if (r) break; /* triangle t changed: its other edges next pass */
            }
        }
        if (!flips) break;
    }
    return 1;
}

static int refine(patch *P) {
    const double alpha = sqrt(2.0);
    for (int iter = 0; iter < 64; iter++) {
        uint32_t splits = 0, nt0 = P->nt;
        for (uint32_t t = 0; t < nt0; t++) {
            uint32_t a = P->t[3 * t], b = P->t[3 * t + 1], c = P->t[3 * t + 2];
            double cen[3], sc;
            for (int q = 0; q < 3; q++) cen[q] = (P->p[3 * a + q] + P->p[3 * b + q] + P->p[3 * c + q]) / 3.0;
            sc = (P->sig[a] + P->sig[b] + P->sig[c]) / 3.0;
            int split = 1;
            uint32_t v3[3] = {a, b, c};
            for (int q = 0; q < 3 && split; q++) {
                double dd = alpha * dist3(cen, P->p + 3 * v3[q]);
                if (!(dd > sc && dd > P->sig[v3[q]])) split = 0;
            }
            if (!split) continue;
            if (P->nv - P->n >= MAX_NEW_VERTS) return 1;
            if (!patch_reserve_v(P, P->nv + 1)) return -1;
            uint32_t v = P->nv++;
            memcpy(P->p + 3 * v, cen, sizeof cen);
            P->sig[v] = sc;
            if (P->has_uv)
                for (int q = 0; q < 2; q++)
                    P->uv[2 * v + q] = (P->uv[2 * a + q] + P->uv[2 * b + q] + P->uv[2 * c + q]) / 3.0f;
            if (P->has_col)
                for (int q = 0; q < 4; q++)
                    P->col[4 * v + q] = (P->col[4 * a + q] + P->col[4 * b + q] + P->col[4 * c + q]) / 3.0f;
            unset_tri(P, t);
            if (!set_tri(P, t, a, b, v) || !add_tri(P, b, c, v) || !add_tri(P, c, a, v)) return -1;
            splits++;
            if (relax_edge(P, a, b) < 0 || relax_edge(P, b, c) < 0 || relax_edge(P, c, a) < 0) return -1;
        }
        if (!splits) break;
        if (relax_all(P) < 0) return -1;
    }
    return 1;
}

/* ---- 3. fairing: bi-Laplacian (thin plate), boundary ring fixed ---------- */

/* Minimise the discrete thin-plate energy sum_v |L x_v|^2 / A_v over the
 * loop and new vertices v (L the cotangent Laplacian, A_v a third of the
 * area around v), with only the new vertices free: the loop and its mesh
 * neighbours fix position and tangent plane, as CGAL's fair() with
 * cotangent weights and Voronoi-like areas.  The normal equations
 * (L A^-1 L)_UU x_U = -(...) are symmetric positive definite: solved per
 * coordinate by Jacobi-preconditioned conjugate gradients, matrix-free over
 * a weighted CSR adjacency.  Local ids >= nv are the loop's external mesh
 * neighbours (positions in ext). */
typedef struct csr {
    uint32_t *start;     /* nv + 1 */
    uint32_t *nb;        /* neighbour ids */
    double *w;           /* edge weights */
    double *area;        /* nv */
} csr;

static void csr_free(csr *G) {
    free(G->start), free(G->nb), free(G->w), free(G->area);
    memset(G, 0, sizeof *G);
}

static void lap_apply(const csr *G, const double *x, double *y, uint32_t from, uint32_t to) {
    for (uint32_t v = from; v < to; v++) {
        double s = 0;
        for (uint32_t q = G->start[v]; q < G->start[v + 1]; q++) s += G->w[q] * (x[G->nb[q]] - x[v]);
        y[v] = s;
    }
}

static int fair(patch *P, const csr *G, uint32_t ntot, const double *ext) {
    uint32_t n = P->n, nv = P->nv, nu = nv - n;
    if (!nu) return 1;
    double *x = calloc(ntot, sizeof *x), *q = calloc(ntot, sizeof *q), *y = calloc(ntot, sizeof *y);
    double *r = malloc(nu * sizeof *r), *d = malloc(nu * sizeof *d), *pz = calloc(ntot, sizeof *pz);
    double *z = malloc(nu * sizeof *z), *dg = calloc(nu, sizeof *dg);
    int rc = -1;
    if (!x || !q || !y || !r || !d || !pz || !z || !dg) goto out;
    /* Jacobi: diag(L A^-1 L)_uu = L_uu^2 / A_u + sum_v w_uv^2 / A_v */
    for (uint32_t u = 0; u < nu; u++) {
        uint32_t v = n + u;
        double luu = 0;
        for (uint32_t k = G->start[v]; k < G->start[v + 1]; k++) {
            luu += G->w[k];
            if (G->nb[k] < nv) dg[u] += G->w[k] * G->w[k] / G->area[G->nb[k]];
        }
        dg[u] += luu * luu / G->area[v];
        if (!(dg[u] > 0) || !isfinite(dg[u])) dg[u] = 1;
    }
    /* 1e-7 relative residual is far below float precision of the output */
    uint32_t maxit = nu * 2u + 200u;
    if (maxit > 10000u) maxit = 10000u;
    for (int c = 0; c < 3; c++) {
        for (uint32_t v = 0; v < nv; v++) x[v] = P->p[3 * v + c];
        for (uint32_t v = nv; v < ntot; v++) x[v] = ext[3 * (v - nv) + c];
        /* residual r = -(L A^-1 L x)_U; q is zero outside [0, nv) */
        lap_apply(G, x, q, 0, nv);
        for (uint32_t v = 0; v < nv; v++) q[v] /= G->area[v];
        lap_apply(G, q, y, n, nv);
        double rz = 0, rr0 = 0, rr = 0;
        for (uint32_t u = 0; u < nu; u++) {
            r[u] = -y[n + u];
            z[u] = r[u] / dg[u];
            d[u] = z[u];
            rz += r[u] * z[u];
            rr0 += r[u] * r[u];
        }
        rr = rr0;
        for (uint32_t it = 0; it < maxit && rr > 1e-14 * rr0 && rr > 0; it++) {
            for (uint32_t u = 0; u < nu; u++) pz[n + u] = d[u];
            lap_apply(G, pz, q, 0, nv);
            for (uint32_t v = 0; v < nv; v++) q[v] /= G->area[v];
            lap_apply(G, q, y, n, nv);
            double dAd = 0;
            for (uint32_t u = 0; u < nu; u++) dAd += d[u] * y[n + u];
            if (!(dAd > 0)) break;
            double al = rz / dAd, rz1 = 0;
            rr = 0;
            for (uint32_t u = 0; u < nu; u++) {
                x[n + u] += al * d[u];
                r[u] -= al * y[n + u];
                z[u] = r[u] / dg[u];
                rz1 += r[u] * z[u];
                rr += r[u] * r[u];
            }
            double be = rz1 / rz;
            rz = rz1;
            for (uint32_t u = 0; u < nu; u++) d[u] = z[u] + be * d[u];
        }
        for (uint32_t u = 0; u < nu; u++)
            if (isfinite(x[n + u])) P->p[3 * (n + u) + c] = x[n + u];
    }
    rc = 1;
out:
    free(x), free(q), free(y), free(r), free(d), free(pz), free(z), free(dg);
    return rc;
}

/* Weighted edge list being accumulated for the CSR. */
typedef struct wedges {
    hmap idx;            /* ukey(a, b) -> edge index */
    uint32_t n, cap;
    uint32_t *ab;        /* 2 per edge */
    double *w;
} wedges;

static int wedge_add(wedges *E, uint32_t a, uint32_t b, double w) {
    uint64_t k = ukey(a, b);
    uint32_t e = hmap_get(&E->idx, k);
    if (e == NONE) {
        uint32_t c1 = E->cap, c2 = E->cap;
        if (!grow((void **)&E->ab, &c1, E->n + 1, 2 * sizeof(uint32_t)) ||
            !grow((void **)&E->w, &c2, E->n + 1, sizeof(double)))
            return 0;
        E->cap = c1 < c2 ? c1 : c2;
        e = E->n++;
        E->ab[2 * e] = a, E->ab[2 * e + 1] = b, E->w[e] = 0;
        if (!hmap_put(&E->idx, k, e)) return 0;
    }
    E->w[e] += w;
    return 1;
}

/* Cotangent weights and a third of the area for triangle (a, b, c) of
 * local ids with positions pa, pb, pc; area[] covers ids < nv only. */
static int add_tri_weights(wedges *E, double *area, uint32_t nv, const uint32_t *id, const double *pp[3]) {
    double cr[3];
    tri_cross(pp[0], pp[1], pp[2], cr);
    double dbl = len3(cr);
    for (int k = 0; k < 3; k++)
        if (id[k] < nv) area[id[k]] += dbl / 6.0;
    for (int k = 0; k < 3; k++) {
        /* the edge opposite corner k */
        const double *o = pp[k], *e0 = pp[(k + 1) % 3], *e1 = pp[(k + 2) % 3];
        double u[3], v[3];
        sub3(e0, o, u);
        sub3(e1, o, v);
        double ct = dbl > 0 ? dot3(u, v) / dbl : 0;
        if (!isfinite(ct)) ct = 0;
        if (ct > 1e3) ct = 1e3;
        if (!wedge_add(E, id[(k + 1) % 3], id[(k + 2) % 3], 0.5 * ct)) return 0;
    }
    return 1;
}

/* ---- growing output arrays ------------------------------------------------ */

typedef struct outbuf {
    uint32_t nv, capv, nf, capf;
    float *pos, *nrm, *uv, *col; /* new vertices */
    uint32_t *tri;               /* new faces, mesh vertex ids */
    uint32_t *src_face;          /* a mesh face next to the hole, for group/material */
} outbuf;

static void outbuf_free(outbuf *o) {
    free(o->pos), free(o->nrm), free(o->uv), free(o->col), free(o->tri), free(o->src_face);
    memset(o, 0, sizeof *o);
}

/* ---- one hole ------------------------------------------------------------ */

/* Total area of the patch triangles; NaN if any position is not finite. */
static double patch_area(const patch *P) {
    double a = 0;
    for (uint32_t t = 0; t < P->nt; t++) {
        const uint32_t *T = P->t + 3 * t;
        double cr[3];
        tri_cross(P->p + 3 * T[0], P->p + 3 * T[1], P->p + 3 * T[2], cr);
        a += 0.5 * len3(cr);
    }
    return a;
}

/* A refined and faired patch may have at most this many times the area of
 * the plain triangulation of its loop: more means the fairing ran wild
 * (a twisted or nearly degenerate loop), and the plain one is used. */
#define MAX_PATCH_AREA_RATIO 3.0

typedef struct ctx {
    const cg_mesh *m;
    const cg_he *he;
    const cg_fill_options *opt;
    uint32_t *loop_pos;  /* vertex class -> position in the current loop, NONE elsewhere */
    uint32_t *cstart, *clist; /* split copies of each class (NULL when nothing was split) */
    uint8_t *multi;      /* class starts more than one boundary half-edge (a pinch) */
    hmap added;          /* patch edges between pinch classes, across loops */
    uint32_t *rs, *rn, rcap; /* ring of each loop vertex: CSR of neighbour classes */
    patch P;
    dpbuf B;
    outbuf O;
} ctx;

static uint32_t cls(const cg_he *he, uint32_t v) {
    return v < he->nv_welded ? v : he->vmap[he->vertex_origin[v]];
}

/* Neighbour classes of class c over all its fans, appended to C->rn at *k. */
static int class_ring(ctx *C, uint32_t c, uint32_t *k) {
    const cg_he *he = C->he;
    uint32_t ncopy = C->cstart ? C->cstart[c + 1] - C->cstart[c] : 0;
    for (uint32_t q = 0; q <= ncopy; q++) {
        uint32_t v = q ? C->clist[C->cstart[c] + q - 1] : c;
        for (uint32_t h = cg_he_vertex_next_outgoing(he, v, NONE); h != NONE;
             h = cg_he_vertex_next_outgoing(he, v, h)) {
            if (!grow((void **)&C->rn, &C->rcap, *k + 1, sizeof *C->rn)) return 0;
            C->rn[(*k)++] = cls(he, he->to[h]);
        }
    }
    return 1;
}

/* Fill the loop of boundary half-edges hs[0..n-1].  Returns 1 filled,
 * 0 skipped, -1 out of memory. */
static int fill_loop(ctx *C, const uint32_t *hs, uint32_t n) {
    const cg_mesh *m = C->m;
    const cg_he *he = C->he;
    patch *P = &C->P;
    int rc = -1;
    uint32_t *lv = malloc(n * sizeof *lv), *mv = malloc(n * sizeof *mv);
    poly Q = {n, NULL, NULL, NULL};
    Q.idx = malloc(n * sizeof *Q.idx);
    Q.en = malloc(3 * (size_t)n * sizeof *Q.en);
    Q.has = malloc(n);
    double *ext = NULL;
    uint32_t *flat = NULL;
    csr G = {NULL, NULL, NULL, NULL};
    if (!lv || !mv || !Q.idx || !Q.en || !Q.has) goto done;

    P->n = n, P->nv = 0, P->nt = 0;
    P->has_uv = m->uv != NULL, P->has_col = m->col != NULL;
    hmap_clear(&P->e);
    hmap_clear(&P->me);
    if (!patch_reserve_v(P, n)) goto done;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t h = hs[i], t = h ^ 1u;
        lv[i] = cls(he, he->to[t]);
        mv[i] = m->corners[he->corner[he->next[t]]]; /* this face's (seam) vertex at the loop vertex */
        C->loop_pos[lv[i]] = i;
        for (int q = 0; q < 3; q++) P->p[3 * i + q] = m->pos[3 * mv[i] + q];
        if (P->has_uv) memcpy(P->uv + 2 * i, m->uv + 2 * mv[i], 2 * sizeof(float));
        if (P->has_col) memcpy(P->col + 4 * i, m->col + 4 * mv[i], 4 * sizeof(float));
        double av[3];
        cg_face_area_vector(m->pos, m->corners, m->offsets, he->face_origin[he->face[t]], av);
        double l = len3(av);
        Q.has[i] = l > 0 && isfinite(l);
        for (int q = 0; q < 3; q++) Q.en[3 * i + q] = Q.has[i] ? av[q] / l : 0;
        Q.idx[i] = i;
    }
    P->nv = n;
    /* Rings of the loop vertices; scale; the mesh edges between loop
     * vertices (which the patch must not repeat), and at pinches the edges
     * earlier patches made. */
    C->rs = realloc(C->rs, ((size_t)n + 1) * sizeof *C->rs);
    if (!C->rs) goto done;
    uint32_t nr = 0;
    for (uint32_t i = 0; i < n; i++) {
        C->rs[i] = nr;
        if (!class_ring(C, lv[i], &nr)) goto done;
    }
    C->rs[n] = nr;
    for (uint32_t i = 0; i < n; i++) {
        double s = 0;
        uint32_t k = C->rs[i + 1] - C->rs[i];
        for (uint32_t q = C->rs[i]; q < C->rs[i + 1]; q++) {
            uint32_t w = C->rn[q];
            const float *wp = m->pos + 3 * he->vertex_origin[w];
            double d[3] = {wp[0] - P->p[3 * i], wp[1] - P->p[3 * i + 1], wp[2] - P->p[3 * i + 2]};
            s += len3(d);
            if (C->loop_pos[w] != NONE && !hmap_put(&P->me, ukey(i, C->loop_pos[w]), 1)) goto done;
        }
        P->sig[i] = k ? s / k : 0;
    }
    if (C->multi) {
        uint32_t *pin = NULL, np = 0, pcap = 0;
        for (uint32_t i = 0; i < n; i++)
            if (C->multi[lv[i]]) {
                if (!grow((void **)&pin, &pcap, np + 1, sizeof *pin)) goto done;
                pin[np++] = i;
            }
        for (uint32_t a = 0; a < np; a++)
            for (uint32_t b = a + 1; b < np; b++)
                if (hmap_get(&C->added, ukey(lv[pin[a]], lv[pin[b]])) != NONE &&
                    !hmap_put(&P->me, ukey(pin[a], pin[b]), 1)) {
                    free(pin);
                    goto done;
                }
        free(pin);
    }

    int tr = triangulate_poly(P, &Q, &C->B, 0);
    if (tr < 0) goto done;
    if (tr == 0 || P->nt != n - 2) {
        rc = 0;
        goto done;
    }
    /* the plain triangulation, kept to fall back to */
    double flat_area = patch_area(P);
    flat = malloc(3 * (size_t)P->nt * sizeof *flat);
    if (!flat) goto done;
    memcpy(flat, P->t, 3 * (size_t)P->nt * sizeof *flat);
    if (!C->opt->no_refine) {
        if (refine(P) < 0) goto done;
    }
    uint32_t nv = P->nv;
    if (!C->opt->no_fair && nv > n) {
        /* Weighted adjacency over the patch triangles and the mesh faces
         * around the loop; external vertices get local ids nv.. */
        wedges E;
        hmap extid, fseen;
        uint32_t next = 0, ecap = 0;
        int ok = 1;
        memset(&E, 0, sizeof E);
        memset(&extid, 0, sizeof extid);
        memset(&fseen, 0, sizeof fseen);
        G.area = calloc(nv, sizeof *G.area);
        if (!G.area) ok = 0;
        for (uint32_t t = 0; ok && t < P->nt; t++) {
            const uint32_t *T = P->t + 3 * t;
            const double *pp[3] = {P->p + 3 * T[0], P->p + 3 * T[1], P->p + 3 * T[2]};
            ok = add_tri_weights(&E, G.area, nv, T, pp);
        }
        for (uint32_t i = 0; ok && i < n; i++) {
            uint32_t c = lv[i], ncopy = C->cstart ? C->cstart[c + 1] - C->cstart[c] : 0;
            for (uint32_t q = 0; ok && q <= ncopy; q++) {
                uint32_t v = q ? C->clist[C->cstart[c] + q - 1] : c;
                for (uint32_t h = cg_he_vertex_next_outgoing(he, v, NONE); ok && h != NONE;
                     h = cg_he_vertex_next_outgoing(he, v, h)) {
                    uint32_t f = he->face[h];
                    if (f == NONE || hmap_get(&fseen, ekey(f, 0)) != NONE) continue;
                    if (!hmap_put(&fseen, ekey(f, 0), 1)) {
                        ok = 0;
                        break;
                    }
                    /* local ids of the face's corners */
                    uint32_t id[64], k = 0, g = he->fhe[f];
                    const double *pp[64];
                    do {
                        uint32_t w = cls(he, he->to[he->prev[g]]), l = C->loop_pos[w];
                        if (l == NONE) {
                            l = hmap_get(&extid, ekey(w, 0));
                            if (l == NONE) {
                                if (!grow((void **)&ext, &ecap, next + 1, 3 * sizeof(double)) ||
                                    !hmap_put(&extid, ekey(w, 0), nv + next)) {
                                    ok = 0;
                                    break;
                                }
                                const float *wp = m->pos + 3 * he->vertex_origin[w];
                                for (int d = 0; d < 3; d++) ext[3 * next + d] = wp[d];
                                l = nv + next++;
                            }
                        }
                        id[k++] = l;
                        g = he->next[g];
                    } while (g != he->fhe[f] && k < 64);
                    if (!ok) break;
                    /* resolve positions only now: growing ext moves it */
                    for (uint32_t j = 0; j < k; j++) pp[j] = id[j] < nv ? P->p + 3 * id[j] : ext + 3 * (id[j] - nv);
                    if (k == 3) {
                        ok = add_tri_weights(&E, G.area, nv, id, pp);
                    } else {
                        /* polygon: uniform weights, fan area */
                        for (uint32_t j = 0; ok && j < k; j++) ok = wedge_add(&E, id[j], id[(j + 1) % k], 0.5);
                        for (uint32_t j = 1; ok && j + 1 < k; j++) {
                            double cr[3];
                            tri_cross(pp[0], pp[j], pp[j + 1], cr);
                            for (uint32_t jj = 0; jj < k; jj++)
                                if (id[jj] < nv) G.area[id[jj]] += len3(cr) / (2.0 * k);
                        }
                    }
                }
            }
        }
        if (ok) {
            /* CSR rows for ids < nv; weights clamped positive so L stays a
             * proper smoother on obtuse triangulations */
            G.start = calloc((size_t)nv + 2, sizeof *G.start);
            if (!G.start) ok = 0;
            for (uint32_t e = 0; ok && e < E.n; e++) {
                if (E.ab[2 * e] < nv) G.start[E.ab[2 * e] + 2]++;
                if (E.ab[2 * e + 1] < nv) G.start[E.ab[2 * e + 1] + 2]++;
            }
            if (ok) {
                for (uint32_t v = 0; v < nv; v++) G.start[v + 2] += G.start[v + 1];
                uint32_t nnz = G.start[nv + 1];
                G.nb = malloc((nnz ? nnz : 1) * sizeof *G.nb);
                G.w = malloc((nnz ? nnz : 1) * sizeof *G.w);
                if (!G.nb || !G.w) ok = 0;
            }
            for (uint32_t e = 0; ok && e < E.n; e++) {
                uint32_t a = E.ab[2 * e], b = E.ab[2 * e + 1];
                double w = E.w[e] > 1e-4 ? E.w[e] : 1e-4;
                if (a < nv) G.nb[G.start[a + 1]] = b, G.w[G.start[a + 1]++] = w;
                if (b < nv) G.nb[G.start[b + 1]] = a, G.w[G.start[b + 1]++] = w;
            }
            for (uint32_t v = 0; ok && v < nv; v++)
                if (!(G.area[v] > 0)) G.area[v] = 1e-30 + 1e-12 * (v ? G.area[v - 1] : 1.0);
        }
        free(E.ab), free(E.w);
        hmap_free(&E.idx);
        hmap_free(&extid);
        hmap_free(&fseen);
        if (!ok) goto done;
        if (fair(P, &G, nv + next, ext) < 0) goto done;
    }
    if (nv > n) {
        double a = patch_area(P);
        if (!(a <= MAX_PATCH_AREA_RATIO * flat_area) && isfinite(flat_area)) {
            /* the triangles of the plain fill use loop vertices only */
            memcpy(P->t, flat, 3 * (size_t)(n - 2) * sizeof *flat);
            P->nt = n - 2;
            P->nv = nv = n;
        }
    }

    /* Append to the output: new vertices, then faces in mesh vertex ids. */
    {
        outbuf *O = &C->O;
        uint32_t nn = nv - n, base = m->nv + O->nv;
        uint32_t cap = O->capv;
        if (nn) {
            uint32_t need = O->nv + nn;
            if (need > O->capv) {
                uint32_t c = O->capv ? O->capv : 256;
                while (c < need) c *= 2u;
                cap = O->capv;
                if (!grow((void **)&O->pos, &cap, c, 3 * sizeof(float))) goto done;
                cap = O->capv;
                if (!grow((void **)&O->nrm, &cap, c, 3 * sizeof(float))) goto done;
                cap = O->capv;
                if (m->uv && !grow((void **)&O->uv, &cap, c, 2 * sizeof(float))) goto done;
                cap = O->capv;
                if (m->col && !grow((void **)&O->col, &cap, c, 4 * sizeof(float))) goto done;
                O->capv = c;
            }
            /* normals of the new vertices: area-weighted patch face normals */
            double *acc = calloc(3 * (size_t)nn, sizeof *acc);
            if (!acc) goto done;
            for (uint32_t t = 0; t < P->nt; t++) {
                const uint32_t *T = P->t + 3 * t;
                double cr[3];
                tri_cross(P->p + 3 * T[0], P->p + 3 * T[1], P->p + 3 * T[2], cr);
                for (int k = 0; k < 3; k++)
                    if (T[k] >= n)
                        for (int q = 0; q < 3; q++) acc[3 * (T[k] - n) + q] += cr[q];
            }
            for (uint32_t u = 0; u < nn; u++) {
                uint32_t o = O->nv + u, v = n + u;
                double l = len3(acc + 3 * u);
                for (int q = 0; q < 3; q++) {
                    O->pos[3 * o + q] = (float)P->p[3 * v + q];
                    O->nrm[3 * o + q] = l > 0 ? (float)(acc[3 * u + q] / l) : 0.0f;
                }
                if (m->uv) memcpy(O->uv + 2 * o, P->uv + 2 * v, 2 * sizeof(float));
                if (m->col) memcpy(O->col + 4 * o, P->col + 4 * v, 4 * sizeof(float));
            }
            free(acc);
        }
        cap = O->capf;
        uint32_t cap2 = O->capf;
        if (!grow((void **)&O->tri, &cap, O->nf + P->nt, 3 * sizeof(uint32_t)) ||
            !grow((void **)&O->src_face, &cap2, O->nf + P->nt, sizeof(uint32_t)))
            goto done;
        O->capf = cap < cap2 ? cap : cap2;
        uint32_t sf = he->face_origin[he->face[hs[0] ^ 1u]];
        for (uint32_t t = 0; t < P->nt; t++) {
            for (int k = 0; k < 3; k++) {
                uint32_t v = P->t[3 * t + k];
                O->tri[3 * O->nf + k] = v < n ? mv[v] : base + (v - n);
            }
            O->src_face[O->nf++] = sf;
        }
        O->nv += nn;
    }
    if (C->multi)
        for (uint32_t t = 0; t < P->nt; t++)
            for (int k = 0; k < 3; k++) {
                uint32_t a = P->t[3 * t + k], b = P->t[3 * t + (k + 1) % 3];
                if (a < n && b < n && C->multi[lv[a]] && C->multi[lv[b]] &&
                    !hmap_put(&C->added, ukey(lv[a], lv[b]), 1))
                    goto done;
            }
    rc = 1;
done:
    for (uint32_t i = 0; i < n && lv; i++) C->loop_pos[lv[i]] = NONE;
    free(lv), free(mv), free(Q.idx), free(Q.en), free(Q.has), free(ext), free(flat);
    csr_free(&G);
    return rc;
}

/* ---- flat sheets ---------------------------------------------------------- */

/* Per edge-connected face component: the sum of its face area vectors and
 * of their lengths.  A component whose faces all face one way (the two
 * agree to 1e-6) is a flat sheet; a loop around it wound against its faces
 * is its outside (an inner hole is wound with them), and a patch there
 * would be the sheet's own back laid onto it: a zero-volume double cover
 * whose every triangle crosses the sheet's (a 16000-gon's: 34 million
 * pairs).  Such a loop is left open when the sheet is all there is (a
 * lone flat polygon or grid: nothing to close) or when it is long (more
 * than DP_MAX edges: the crossings grow with its square).  A small flat
 * piece of a larger asset is filled as before: the repair's later steps
 * deal with its two sides. */
typedef struct sheets {
    uint32_t *root; /* nf: union-find over faces across interior edges */
    double *area;   /* 5 per root face: area vector, sum of lengths, faces */
} sheets;

static int sheets_build(sheets *S, const cg_mesh *m, const cg_he *he) {
    S->root = malloc((he->nf ? he->nf : 1) * sizeof *S->root);
    S->area = calloc(5 * (size_t)(he->nf ? he->nf : 1), sizeof *S->area);
    if (!S->root || !S->area) return 0;
    cg_uf_init(S->root, he->nf);
    for (uint32_t h = 0; h < he->nh; h += 2) {
        uint32_t f = he->face[h], g = he->face[h + 1];
        if (f == NONE || g == NONE) continue;
        cg_uf_union(S->root, f, g);
    }
    for (uint32_t f = 0; f < he->nf; f++) {
        double av[3];
        cg_face_area_vector(m->pos, m->corners, m->offsets, he->face_origin[f], av);
        double *A = S->area + 5 * (size_t)cg_uf_find(S->root, f);
        A[4] += 1;
        if (!(isfinite(av[0]) && isfinite(av[1]) && isfinite(av[2]))) continue;
        A[0] += av[0], A[1] += av[1], A[2] += av[2], A[3] += len3(av);
    }
    return 1;
}

static void sheets_free(sheets *S) {
    free(S->root), free(S->area);
    S->root = NULL, S->area = NULL;
}

/* Is the loop of boundary half-edges hs[0..n-1] the outside of a flat sheet? */
static int flat_outside(sheets *S, const cg_mesh *m, const cg_he *he, const uint32_t *hs, uint32_t n) {
    uint32_t r = cg_uf_find(S->root, he->face[hs[0] ^ 1u]);
    for (uint32_t i = 1; i < n; i++)
        if (cg_uf_find(S->root, he->face[hs[i] ^ 1u]) != r) return 0;
    const double *A = S->area + 5 * (size_t)r;
    if (!(n > DP_MAX || A[4] == he->nf)) return 0;
    double la = len3(A);
    if (!(A[3] > 0) || la < (1 - 1e-6) * A[3]) return 0;
    /* Newell vector of the loop, about its first vertex */
    const float *o = m->pos + 3 * (size_t)he->vertex_origin[he->to[hs[0]]];
    double L[3] = {0, 0, 0};
    for (uint32_t i = 0; i < n; i++) {
        const float *p = m->pos + 3 * (size_t)he->vertex_origin[he->to[hs[i]]];
        const float *q = m->pos + 3 * (size_t)he->vertex_origin[he->to[hs[(i + 1) % n]]];
        double a[3] = {(double)p[0] - o[0], (double)p[1] - o[1], (double)p[2] - o[2]};
        double b[3] = {(double)q[0] - o[0], (double)q[1] - o[1], (double)q[2] - o[2]};
        L[0] += (a[1] - b[1]) * (a[2] + b[2]);
        L[1] += (a[2] - b[2]) * (a[0] + b[0]);
        L[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return dot3(L, A) < 0;
}

/* ---- driver ------------------------------------------------------------- */

cg_result cg_fill_holes(cg_mesh *m, const cg_fill_options *opt, cg_fill_stats *st, cg_error *err) {
    cg_fill_options dflt;
    cg_fill_stats S;
    cg_he he;
    cg_result rc;
    memset(&dflt, 0, sizeof dflt);
    memset(&S, 0, sizeof S);
    memset(&he, 0, sizeof he);
    if (!opt) opt = &dflt;
    if (st) memset(st, 0, sizeof *st);

    /* Manifold input, or input whose only defect is pinched vertices: a
     * pinch on a hole is resolved by filling (the loop is split there and
     * each part closes one gap of the vertex's fan), so build split then. */
    cg_he_issues iss;
    rc = cg_he_build(&he, m, NULL, &iss, err);
    if (rc == CG_ERR_TOPOLOGY && !iss.nonmanifold_edges.n && !iss.orientation_conflicts.n) {
        cg_he_options ho = {1};
        rc = cg_he_build(&he, m, &ho, NULL, err);
    }
    cg_he_issues_free(&iss);
    if (rc != CG_OK) {
        if (rc == CG_ERR_TOPOLOGY && err) {
            char tmp[sizeof err->msg];
            memcpy(tmp, err->msg, sizeof tmp);
            cg_error_set(err, rc, "cg_fill_holes: mesh is not manifold: %.400s", tmp);
        }
        return rc;
    }
    ctx C;
    memset(&C, 0, sizeof C);
    C.m = m, C.he = &he, C.opt = opt;
    uint8_t *seen = calloc(he.nh ? he.nh : 1, 1);
    uint32_t *hs = NULL, hcap = 0, *stk = NULL, scap = 0, *vpos = NULL;
    sheets SH = {NULL, NULL};
    uint32_t nw = he.nv_welded;
    C.loop_pos = malloc((nw ? nw : 1) * sizeof *C.loop_pos);
    vpos = malloc((nw ? nw : 1) * sizeof *vpos);
    rc = CG_OK;
    if (!seen || !C.loop_pos || !vpos) goto oom0;
    for (uint32_t v = 0; v < nw; v++) C.loop_pos[v] = vpos[v] = NONE;
    if (he.nv > nw) {
        /* copies of each class, for rings over all of a pinched vertex's fans */
        C.cstart = calloc((size_t)nw + 2, sizeof *C.cstart);
        C.clist = malloc((he.nv - nw) * sizeof *C.clist);
        C.multi = calloc(nw ? nw : 1, 1);
        if (!C.cstart || !C.clist || !C.multi) goto oom0;
        for (uint32_t v = nw; v < he.nv; v++) C.cstart[cls(&he, v) + 2]++;
        for (uint32_t c = 0; c < nw; c++) C.cstart[c + 2] += C.cstart[c + 1];
        for (uint32_t v = nw; v < he.nv; v++) C.clist[C.cstart[cls(&he, v) + 1]++] = v;
        uint8_t *cnt = calloc(nw ? nw : 1, 1);
        if (!cnt) goto oom0;
        for (uint32_t h = 0; h < he.nh; h++)
            if (he.face[h] == NONE) {
                uint32_t c = cls(&he, he.to[h]);
                if (cnt[c] < 2) cnt[c]++;
                if (cnt[c] > 1) C.multi[c] = 1;
            }
        free(cnt);
    }

    for (uint32_t h0 = 0; h0 < he.nh; h0++) {
        if (he.face[h0] != NONE || seen[h0]) continue;
        uint32_t n = 0;
        for (uint32_t h = h0; !seen[h]; h = he.next[h]) {
            seen[h] = 1;
            if (!grow((void **)&hs, &hcap, n + 1, sizeof *hs)) goto oom0;
            hs[n++] = h;
        }
        if (opt->max_hole_edges && n > opt->max_hole_edges) {
            S.holes++, S.skipped++;
            continue;
        }
        if (!SH.root && !sheets_build(&SH, m, &he)) goto oom0;
        if (flat_outside(&SH, m, &he, hs, n)) {
            S.holes++, S.skipped++;
            continue;
        }
        /* Split the loop where it visits a vertex again: a stack of
         * half-edges; meeting a class already on it pops a simple loop. */
        uint32_t sp = 0;
        for (uint32_t i = 0; i <= n; i++) {
            uint32_t sub = 0, base = 0;
            if (i < n) {
                uint32_t c = cls(&he, he.to[hs[i] ^ 1u]);
                if (vpos[c] != NONE) {
                    base = vpos[c];
                    sub = sp - base;
                }
            } else {
                sub = sp, base = 0;
            }
            if (sub || i == n) {
                for (uint32_t q = base; q < sp; q++) vpos[cls(&he, he.to[stk[q] ^ 1u])] = NONE;
                if (sub) {
                    const uint32_t *L = stk + base;
                    S.holes++;
                    /* Two edges back and forth cannot be filled; a lone
                     * triangle's boundary would be closed by its own back. */
                    if (sub < 3 || (sub == 3 && he.face[L[0] ^ 1u] == he.face[L[1] ^ 1u] &&
                                    he.face[L[1] ^ 1u] == he.face[L[2] ^ 1u])) {
                        S.skipped++;
                    } else {
                        int r = fill_loop(&C, L, sub);
                        if (r < 0) goto oom0;
                        if (r) S.filled++;
                        else S.skipped++;
                    }
                }
                sp = base;
            }
            if (i < n) {
                if (!grow((void **)&stk, &scap, sp + 1, sizeof *stk)) goto oom0;
                vpos[cls(&he, he.to[hs[i] ^ 1u])] = sp;
                stk[sp++] = hs[i];
            }
        }
    }

    /* Commit: append the new vertices and faces to m. */
    if (C.O.nf) {
        outbuf *O = &C.O;
        uint32_t nv = m->nv + O->nv, nf = m->nf + O->nf, nc = m->ncorners + 3 * O->nf;
        float *pos = realloc(m->pos, 3 * (size_t)nv * sizeof *pos);
        if (!pos) goto oom;
        m->pos = pos;
        if (m->nrm) {
            float *a = realloc(m->nrm, 3 * (size_t)nv * sizeof *a);
            if (!a) goto oom;
            m->nrm = a;
        }
        if (m->uv) {
            float *a = realloc(m->uv, 2 * (size_t)nv * sizeof *a);
            if (!a) goto oom;
            m->uv = a;
        }
        if (m->col) {
            float *a = realloc(m->col, 4 * (size_t)nv * sizeof *a);
            if (!a) goto oom;
            m->col = a;
        }
        uint32_t *cr = realloc(m->corners, (size_t)nc * sizeof *cr);
        if (!cr) goto oom;
        m->corners = cr;
        if (m->offsets) {
            uint32_t *of = realloc(m->offsets, ((size_t)nf + 1) * sizeof *of);
            if (!of) goto oom;
            m->offsets = of;
        }
        if (m->group) {
            uint32_t *g = realloc(m->group, (size_t)nf * sizeof *g);
            if (!g) goto oom;
            m->group = g;
        }
        if (m->material) {
            uint32_t *g = realloc(m->material, (size_t)nf * sizeof *g);
            if (!g) goto oom;
            m->material = g;
        }
        /* Everything is allocated: nothing can fail from here. */
        if (O->nv) { /* no new vertices: the arrays were never allocated */
        memcpy(m->pos + 3 * (size_t)m->nv, O->pos, 3 * (size_t)O->nv * sizeof(float));
        if (m->nrm) memcpy(m->nrm + 3 * (size_t)m->nv, O->nrm, 3 * (size_t)O->nv * sizeof(float));
        if (m->uv) memcpy(m->uv + 2 * (size_t)m->nv, O->uv, 2 * (size_t)O->nv * sizeof(float));
        if (m->col) memcpy(m->col + 4 * (size_t)m->nv, O->col, 4 * (size_t)O->nv * sizeof(float));
        }
        memcpy(m->corners + m->ncorners, O->tri, 3 * (size_t)O->nf * sizeof(uint32_t));
        for (uint32_t f = 0; f < O->nf; f++) {
            if (m->offsets) m->offsets[m->nf + f + 1] = m->ncorners + 3 * (f + 1);
            if (m->group) m->group[m->nf + f] = m->group[O->src_face[f]];
            if (m->material) m->material[m->nf + f] = m->material[O->src_face[f]];
        }
        S.vertices_added = O->nv, S.faces_added = O->nf;
        m->nv = nv, m->nf = nf, m->ncorners = nc;
    }
    goto done;
oom0:
    rc = cg_error_set(err, CG_ERR_NOMEM, "cg_fill_holes: out of memory filling holes of a %u-face mesh", m->nf);
    goto done;
oom:
    /* Arrays may have grown but the counts are unchanged, so m is intact. */
    rc = cg_error_set(err, CG_ERR_NOMEM, "cg_fill_holes: out of memory appending %u faces", C.O.nf);
done:
    if (st) *st = S;
    sheets_free(&SH);
    free(seen);
    free(hs);
    free(stk);
    free(vpos);
    free(C.loop_pos);
    free(C.cstart);
    free(C.clist);
    free(C.multi);
    free(C.rs);
    free(C.rn);
    hmap_free(&C.added);
    patch_free(&C.P);
    dpbuf_free(&C.B);
    outbuf_free(&C.O);
    cg_he_free(&he);
    return rc;
}
