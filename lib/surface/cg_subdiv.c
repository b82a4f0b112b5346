/* cg_subdiv.c - uniform subdivision schemes over cg_he connectivity.  See
 * cg_subdiv.h for the rules.
 *
 * One level: build cg_he (welded positions), compute the new positions in
 * double per he vertex / edge / face, then create output vertices per
 * attribute class (a seam gives several output vertices with the same
 * position) and emit the child faces.  Child crease edges are passed to the
 * next level as pairs of output vertex indices. */
#include "cg_subdiv.h"

#include "cg_geom.h"
#include "cg_he.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NONE CG_HE_NONE

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

int cg_subdiv_scheme_from_name(const char *s) {
    if (!s) return -1;
    if (!strcmp(s, "loop")) return CG_SUBDIV_LOOP;
    if (!strcmp(s, "catmull-clark") || !strcmp(s, "cc") || !strcmp(s, "catmullclark")) return CG_SUBDIV_CATMULL_CLARK;
    if (!strcmp(s, "sqrt3") || !strcmp(s, "root3")) return CG_SUBDIV_SQRT3;
    if (!strcmp(s, "butterfly") || !strcmp(s, "modified-butterfly")) return CG_SUBDIV_BUTTERFLY;
    if (!strcmp(s, "midpoint") || !strcmp(s, "linear")) return CG_SUBDIV_MIDPOINT;
    return -1;
}

const char *cg_subdiv_scheme_name(cg_subdiv_scheme s) {
    switch (s) {
    case CG_SUBDIV_LOOP: return "loop";
    case CG_SUBDIV_CATMULL_CLARK: return "catmull-clark";
    case CG_SUBDIV_SQRT3: return "sqrt3";
    case CG_SUBDIV_BUTTERFLY: return "butterfly";
    case CG_SUBDIV_MIDPOINT: return "midpoint";
    }
    return "?";
}

/* ---- per-level state ----------------------------------------------------------- */

typedef struct level {
    const cg_mesh *m;
    cg_he he;
    cg_subdiv_scheme scheme;
    int odd;            /* sqrt3: odd generation (boundaries trisected) */
    double *P;          /* 3*nv old positions per he vertex */
    uint8_t *sharp;     /* ne: 1 sharp (boundary or crease), 2 crease (not boundary) bit */
    uint8_t *ns;        /* nv: sharp edges at the vertex, saturating at 255 */
    uint32_t *sn;       /* 2*nv: the first two sharp neighbours */
    double *vp, *ep, *fp; /* new positions: 3*nv, 3*ne (sqrt3: 6*ne, two thirds), 3*nf */
    uint8_t *tri;       /* sqrt3, ne: edge trisected */
    uint8_t *seam;      /* ne: the two sides see different attributes */

    /* output */
    cg_mesh *o;
    uint32_t onv, ocap;
    uint32_t *cvh;      /* nh: output vertex of the corner at origin(h) (face half-edges) */
    uint32_t *ceh;      /* nh: output edge point on h's side (sqrt3: the third near origin) */
    uint32_t *ceh2;     /* nh: sqrt3, the third near target(h) */
    uint32_t *cf;       /* nf: output face point */
    uint32_t *face_src; /* output face -> input mesh face */
    uint32_t onf, ofcap;
    uint32_t *crease_out; /* pairs */
    uint32_t ncrease_out, crease_cap;
    int fail;
} level;

static inline uint32_t mv_of(const level *L, uint32_t h) { return L->m->corners[L->he.corner[h]]; }

static int attr_eq(const cg_mesh *m, uint32_t a, uint32_t b) {
    if (a == b) return 1;
    if (m->uv && memcmp(m->uv + 2 * (size_t)a, m->uv + 2 * (size_t)b, 2 * sizeof(float))) return 0;
    if (m->col && memcmp(m->col + 4 * (size_t)a, m->col + 4 * (size_t)b, 4 * sizeof(float))) return 0;
    return 1;
}

/* New output vertex at p with attributes sum w[i] * attr(src[i]). */
static uint32_t out_vertex(level *L, const double *p, const uint32_t *src, const double *w, int k) {
    uint32_t i = L->onv++;
    cg_mesh *o = L->o;
    for (int c = 0; c < 3; c++) o->pos[3 * (size_t)i + c] = (float)p[c];
    if (o->uv)
        for (int c = 0; c < 2; c++) {
            double s = 0;
            for (int j = 0; j < k; j++) s += w[j] * L->m->uv[2 * (size_t)src[j] + c];
            o->uv[2 * (size_t)i + c] = (float)s;
        }
    if (o->col)
        for (int c = 0; c < 4; c++) {
            double s = 0;
            for (int j = 0; j < k; j++) s += w[j] * L->m->col[4 * (size_t)src[j] + c];
            o->col[4 * (size_t)i + c] = (float)s;
        }
    return i;
}

static void emit(level *L, uint32_t src_face, int k, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    cg_mesh *o = L->o;
    uint32_t *q = o->corners + o->ncorners;
    q[0] = a; q[1] = b; q[2] = c;
    if (k == 4) q[3] = d;
    o->ncorners += (uint32_t)k;
    L->face_src[L->onf++] = src_face;
    if (o->offsets) o->offsets[L->onf] = o->ncorners;
}

static void crease_push(level *L, uint32_t a, uint32_t b) {
    if (L->ncrease_out == L->crease_cap) {
        uint32_t cap = L->crease_cap ? 2 * L->crease_cap : 256;
        uint32_t *p = realloc(L->crease_out, 2 * (size_t)cap * sizeof *p);
        if (!p) { L->fail = 1; return; }
        L->crease_out = p;
        L->crease_cap = cap;
    }
    L->crease_out[2 * (size_t)L->ncrease_out] = a;
    L->crease_out[2 * (size_t)L->ncrease_out + 1] = b;
    L->ncrease_out++;
}

static inline void v3(double *d, const double *s) { d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; }
static inline void add3(double *d, const double *s, double w) { d[0] += w * s[0]; d[1] += w * s[1]; d[2] += w * s[2]; }

static void level_free(level *L) {
    cg_he_free(&L->he);
    free(L->P); free(L->sharp); free(L->ns); free(L->sn);
    free(L->vp); free(L->ep); free(L->fp); free(L->tri); free(L->seam);
    free(L->cvh); free(L->ceh); free(L->ceh2); free(L->cf); free(L->face_src);
    free(L->crease_out);
}

/* The other sharp neighbour of v than 'not', or NONE (v is not on exactly two sharp edges). */
static inline uint32_t other_sharp(const level *L, uint32_t v, uint32_t not) {
    if (L->ns[v] != 2) return NONE;
    uint32_t a = L->sn[2 * (size_t)v], b = L->sn[2 * (size_t)v + 1];
    if (a == not && b != not) return b;
    if (b == not && a != not) return a;
    return NONE;
}

/* The curve neighbour of a away from b, or the reflection 2a - b. */
static void curve_neighbour(const level *L, uint32_t a, uint32_t b, double out[3]) {
    uint32_t n = other_sharp(L, a, b);
    if (n != NONE) { v3(out, L->P + 3 * (size_t)n); return; }
    for (int c = 0; c < 3; c++) out[c] = 2 * L->P[3 * (size_t)a + c] - L->P[3 * (size_t)b + c];
}

/* ---- positions ------------------------------------------------------------------ */

static void face_centroids(level *L) {
    const cg_he *he = &L->he;
    for (uint32_t f = 0; f < he->nf; f++) {
        double s[3] = {0, 0, 0};
        uint32_t h = he->fhe[f], k = 0;
        do { add3(s, L->P + 3 * (size_t)he->to[h], 1.0); k++; h = he->next[h]; } while (h != he->fhe[f]);
        for (int c = 0; c < 3; c++) L->fp[3 * (size_t)f + c] = s[c] / k;
    }
}

static void crease_vertex_rule(const level *L, uint32_t v, double wv, double wn, double *out) {
    const double *p = L->P + 3 * (size_t)v;
    const double *a = L->P + 3 * (size_t)L->sn[2 * (size_t)v], *b = L->P + 3 * (size_t)L->sn[2 * (size_t)v + 1];
    for (int c = 0; c < 3; c++) out[c] = wv * p[c] + wn * (a[c] + b[c]);
}

static void positions_loop(level *L) {
    const cg_he *he = &L->he;
    for (uint32_t v = 0; v < he->nv; v++) {
        double *out = L->vp + 3 * (size_t)v;
        const double *p = L->P + 3 * (size_t)v;
        if (he->out[v] == NONE || L->ns[v] >= 3) { v3(out, p); continue; }
        if (L->ns[v] == 2) { crease_vertex_rule(L, v, 0.75, 0.125, out); continue; }
        double s[3] = {0, 0, 0};
        uint32_t h = he->out[v], n = 0;
        do { add3(s, L->P + 3 * (size_t)he->to[h], 1.0); n++; h = cg_he_rotate_cw(he, h); } while (h != he->out[v]);
        double t = 3.0 + 2.0 * cos(2.0 * M_PI / n), alpha = (40.0 - t * t) / 64.0;
        for (int c = 0; c < 3; c++) out[c] = (1.0 - alpha) * p[c] + alpha / n * s[c];
    }
    for (uint32_t e = 0; e < he->ne; e++) {
        uint32_t h0 = 2 * e, h1 = 2 * e + 1;
        const double *a = L->P + 3 * (size_t)he->to[h1], *b = L->P + 3 * (size_t)he->to[h0];
        double *out = L->ep + 3 * (size_t)e;
        if (L->sharp[e]) { for (int c = 0; c < 3; c++) out[c] = 0.5 * (a[c] + b[c]); continue; }
        const double *cc = L->P + 3 * (size_t)he->to[he->next[h0]], *d = L->P + 3 * (size_t)he->to[he->next[h1]];
        for (int c = 0; c < 3; c++) out[c] = 0.375 * (a[c] + b[c]) + 0.125 * (cc[c] + d[c]);
    }
}

static void positions_cc(level *L) {
    const cg_he *he = &L->he;
    face_centroids(L);
    for (uint32_t v = 0; v < he->nv; v++) {
        double *out = L->vp + 3 * (size_t)v;
        const double *p = L->P + 3 * (size_t)v;
        if (he->out[v] == NONE || L->ns[v] >= 3) { v3(out, p); continue; }
        if (L->ns[v] == 2) { crease_vertex_rule(L, v, 0.75, 0.125, out); continue; }
        double s[3] = {0, 0, 0}, q[3] = {0, 0, 0};
        uint32_t h = he->out[v], n = 0;
        do {
            add3(s, L->P + 3 * (size_t)he->to[h], 1.0);
            add3(q, L->fp + 3 * (size_t)he->face[h], 1.0);
            n++;
            h = cg_he_rotate_cw(he, h);
        } while (h != he->out[v]);
        double nn = (double)n * n;
        for (int c = 0; c < 3; c++) out[c] = p[c] * (n - 2.0) / n + s[c] / nn + q[c] / nn;
    }
    for (uint32_t e = 0; e < he->ne; e++) {
        uint32_t h0 = 2 * e, h1 = 2 * e + 1;
        const double *a = L->P + 3 * (size_t)he->to[h1], *b = L->P + 3 * (size_t)he->to[h0];
        double *out = L->ep + 3 * (size_t)e;
        if (L->sharp[e]) { for (int c = 0; c < 3; c++) out[c] = 0.5 * (a[c] + b[c]); continue; }
        const double *f0 = L->fp + 3 * (size_t)he->face[h0], *f1 = L->fp + 3 * (size_t)he->face[h1];
        for (int c = 0; c < 3; c++) out[c] = 0.25 * (a[c] + b[c] + f0[c] + f1[c]);
    }
}

static void positions_sqrt3(level *L) {
    const cg_he *he = &L->he;
    face_centroids(L);
    for (uint32_t v = 0; v < he->nv; v++) {
        double *out = L->vp + 3 * (size_t)v;
        const double *p = L->P + 3 * (size_t)v;
        if (he->out[v] == NONE || L->ns[v] >= 3) { v3(out, p); continue; }
        if (L->ns[v] == 2) {
            if (L->odd) crease_vertex_rule(L, v, 19.0 / 27.0, 4.0 / 27.0, out);
            else v3(out, p);
            continue;
        }
        double s[3] = {0, 0, 0};
        uint32_t h = he->out[v], n = 0;
        do { add3(s, L->P + 3 * (size_t)he->to[h], 1.0); n++; h = cg_he_rotate_cw(he, h); } while (h != he->out[v]);
        double alpha = (4.0 - 2.0 * cos(2.0 * M_PI / n)) / 9.0;
        for (int c = 0; c < 3; c++) out[c] = (1.0 - alpha) * p[c] + alpha / n * s[c];
    }
    if (!L->odd) return;
    for (uint32_t e = 0; e < he->ne; e++) {
        if (!L->tri[e]) continue;
        uint32_t a = he->to[2 * e + 1], b = he->to[2 * e];
        double pa[3], pb[3];
        const double *A = L->P + 3 * (size_t)a, *B = L->P + 3 * (size_t)b;
        curve_neighbour(L, a, b, pa);
        curve_neighbour(L, b, a, pb);
        double *qa = L->ep + 6 * (size_t)e, *qb = qa + 3;
        for (int c = 0; c < 3; c++) {
            qa[c] = (pa[c] + 16.0 * A[c] + 10.0 * B[c]) / 27.0;
            qb[c] = (10.0 * A[c] + 16.0 * B[c] + pb[c]) / 27.0;
        }
    }
}

/* Zorin's K-stencil of interior vertex a for the edge a->b (outgoing half-edge h). */
static void butterfly_kstencil(const level *L, uint32_t h, double *out) {
    const cg_he *he = &L->he;
    uint32_t a = he->to[h ^ 1u], K = cg_he_vertex_valence(he, a);
    v3(out, L->P + 3 * (size_t)a);
    for (int c = 0; c < 3; c++) out[c] *= 0.75;
    for (uint32_t j = 0; j < K; j++, h = cg_he_rotate_cw(he, h)) {
        double s;
        if (K == 3) s = j == 0 ? 5.0 / 12.0 : -1.0 / 12.0;
        else if (K == 4) s = j == 0 ? 0.375 : j == 2 ? -0.125 : 0.0;
        else s = (0.25 + cos(2.0 * M_PI * j / K) + 0.5 * cos(4.0 * M_PI * j / K)) / K;
        add3(out, L->P + 3 * (size_t)he->to[h], s);
    }
}

static void positions_butterfly(level *L) {
    const cg_he *he = &L->he;
    memcpy(L->vp, L->P, 3 * sizeof(double) * he->nv);
    for (uint32_t e = 0; e < he->ne; e++) {
        uint32_t h0 = 2 * e, h1 = 2 * e + 1, a = he->to[h1], b = he->to[h0];
        const double *A = L->P + 3 * (size_t)a, *B = L->P + 3 * (size_t)b;
        double *out = L->ep + 3 * (size_t)e;
        if (L->sharp[e]) {
            double pa[3], pb[3];
            curve_neighbour(L, a, b, pa);
            curve_neighbour(L, b, a, pb);
            for (int c = 0; c < 3; c++) out[c] = 0.5625 * (A[c] + B[c]) - 0.0625 * (pa[c] + pb[c]);
            continue;
        }
        int ia = L->ns[a] == 0, ib = L->ns[b] == 0;
        uint32_t ka = ia ? cg_he_vertex_valence(he, a) : 0, kb = ib ? cg_he_vertex_valence(he, b) : 0;
        if (ia && ib && ka == 6 && kb == 6) {
            const uint32_t nx0 = he->next[h0], pv0 = he->prev[h0], nx1 = he->next[h1], pv1 = he->prev[h1];
            const double *C = L->P + 3 * (size_t)he->to[nx0], *D = L->P + 3 * (size_t)he->to[nx1];
            uint32_t w[4] = {he->to[he->next[nx0 ^ 1u]], he->to[he->next[pv0 ^ 1u]],
                             he->to[he->next[nx1 ^ 1u]], he->to[he->next[pv1 ^ 1u]]};
            for (int c = 0; c < 3; c++) out[c] = 0.5 * (A[c] + B[c]) + 0.125 * (C[c] + D[c]);
            for (int k = 0; k < 4; k++) add3(out, L->P + 3 * (size_t)w[k], -0.0625);
        } else if (ia && ib && ka != 6 && kb != 6) {
            double qa[3], qb[3];
            butterfly_kstencil(L, h1, qa); /* h1 leaves a */
            butterfly_kstencil(L, h0, qb);
            for (int c = 0; c < 3; c++) out[c] = 0.5 * (qa[c] + qb[c]);
        } else if (ia && (!ib || ka != 6)) {
            butterfly_kstencil(L, h1, out);
        } else if (ib) {
            butterfly_kstencil(L, h0, out);
        } else {
            for (int c = 0; c < 3; c++) out[c] = 0.5 * (A[c] + B[c]);
        }
    }
}

static void positions_midpoint(level *L) {
    const cg_he *he = &L->he;
    memcpy(L->vp, L->P, 3 * sizeof(double) * he->nv);
    face_centroids(L);
    for (uint32_t e = 0; e < he->ne; e++) {
        const double *a = L->P + 3 * (size_t)he->to[2 * e + 1], *b = L->P + 3 * (size_t)he->to[2 * e];
        for (int c = 0; c < 3; c++) L->ep[3 * (size_t)e + c] = 0.5 * (a[c] + b[c]);
    }
}

/* ---- output vertices ------------------------------------------------------------ */

/* One output vertex per (he vertex, attribute class) of its corners. */
static cg_result vertex_points(level *L, cg_error *err) {
    const cg_he *he = &L->he;
    uint32_t *head = malloc(((size_t)he->nv + 1) * sizeof *head);
    uint32_t *nxt = malloc(((size_t)he->nh + 1) * sizeof *nxt);
    uint32_t *src = malloc(((size_t)he->nh + 1) * sizeof *src);
    uint32_t *idx = malloc(((size_t)he->nh + 1) * sizeof *idx);
    if (!head || !nxt || !src || !idx) {
        free(head); free(nxt); free(src); free(idx);
        return cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory for vertex points");
    }
    memset(head, 0xff, (size_t)he->nv * sizeof *head);
    uint32_t nn = 0;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f];
        do {
            uint32_t v = he->to[h ^ 1u], mv = mv_of(L, h), k;
            for (k = head[v]; k != NONE; k = nxt[k])
                if (attr_eq(L->m, src[k], mv)) break;
            if (k == NONE) {
                k = nn++;
                src[k] = mv;
                nxt[k] = head[v];
                head[v] = k;
                const double w = 1.0;
                idx[k] = out_vertex(L, L->vp + 3 * (size_t)v, &mv, &w, 1);
            }
            L->cvh[h] = idx[k];
            h = he->next[h];
        } while (h != he->fhe[f]);
    }
    free(head); free(nxt); free(src); free(idx);
    return CG_OK;
}

/* Edge points at t (and 1-t) along each edge side; shared between the two
 * sides unless the edge is a seam.  third: sqrt3 trisection (two points). */
static void edge_points(level *L, int third) {
    const cg_he *he = &L->he;
    for (uint32_t e = 0; e < he->ne; e++) {
        if (third && !L->tri[e]) continue;
        uint32_t h0 = 2 * e, h1 = 2 * e + 1;
        uint32_t first = NONE, first2 = NONE;
        for (int s = 0; s < 2; s++) {
            uint32_t h = s ? h1 : h0;
            if (he->face[h] == NONE) continue;
            uint32_t src[2] = {mv_of(L, h), mv_of(L, he->next[h])};
            if (first != NONE && !L->seam[e]) {
                /* the other side's points, swapped: its origin is our target */
                L->ceh[h] = third ? first2 : first;
                if (third) L->ceh2[h] = first;
                continue;
            }
            if (!third) {
                const double w[2] = {0.5, 0.5};
                L->ceh[h] = out_vertex(L, L->ep + 3 * (size_t)e, src, w, 2);
            } else {
                /* ep holds the third near to[h1] (origin of h0) then near to[h0] */
                const double wa[2] = {2.0 / 3.0, 1.0 / 3.0};
                const double *qo = L->ep + 6 * (size_t)e + (s ? 3 : 0), *qt = L->ep + 6 * (size_t)e + (s ? 0 : 3);
                L->ceh[h] = out_vertex(L, qo, src, wa, 2);
                const uint32_t src2[2] = {src[1], src[0]};
                L->ceh2[h] = out_vertex(L, qt, src2, wa, 2);
            }
            first = L->ceh[h];
            if (third) first2 = L->ceh2[h];
        }
    }
}

static void face_points(level *L, const uint32_t *skip) {
    const cg_he *he = &L->he;
    for (uint32_t f = 0; f < he->nf; f++) {
        if (skip && skip[f] != NONE) { L->cf[f] = NONE; continue; }
        uint32_t src[64], k = 0, h = he->fhe[f];
        double w[64];
        uint32_t n = cg_he_face_valence(he, f);
        if (n <= 64) {
            do { src[k] = mv_of(L, h); w[k] = 1.0 / n; k++; h = he->next[h]; } while (h != he->fhe[f]);
            L->cf[f] = out_vertex(L, L->fp + 3 * (size_t)f, src, w, (int)k);
        } else {
            /* big polygons: attributes of the first corner only would be wrong; average in two steps */
            uint32_t i = out_vertex(L, L->fp + 3 * (size_t)f, NULL, NULL, 0);
            cg_mesh *o = L->o;
            do {
                uint32_t mv = mv_of(L, h);
                for (int c = 0; o->uv && c < 2; c++) o->uv[2 * (size_t)i + c] += L->m->uv[2 * (size_t)mv + c] / (float)n;
                for (int c = 0; o->col && c < 4; c++) o->col[4 * (size_t)i + c] += L->m->col[4 * (size_t)mv + c] / (float)n;
                h = he->next[h];
            } while (h != he->fhe[f]);
            L->cf[f] = i;
        }
    }
}

/* ---- faces ---------------------------------------------------------------------- */

static void faces_tri4(level *L) {
    const cg_he *he = &L->he;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h0 = he->fhe[f], h1 = he->next[h0], h2 = he->next[h1], sf = he->face_origin[f];
        uint32_t V0 = L->cvh[h0], V1 = L->cvh[h1], V2 = L->cvh[h2];
        uint32_t E0 = L->ceh[h0], E1 = L->ceh[h1], E2 = L->ceh[h2];
        emit(L, sf, 3, V0, E0, E2, 0);
        emit(L, sf, 3, E0, V1, E1, 0);
        emit(L, sf, 3, E2, E1, V2, 0);
        emit(L, sf, 3, E0, E1, E2, 0);
    }
}

static void faces_quads(level *L) {
    const cg_he *he = &L->he;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f], sf = he->face_origin[f];
        do {
            emit(L, sf, 4, L->cvh[h], L->ceh[h], L->cf[f], L->ceh[he->prev[h]]);
            h = he->next[h];
        } while (h != he->fhe[f]);
    }
}

static void creases_split(level *L) {
    const cg_he *he = &L->he;
    for (uint32_t e = 0; e < he->ne; e++) {
        if (!(L->sharp[e] & 2)) continue;
        uint32_t h = he->face[2 * e] != NONE ? 2 * e : 2 * e + 1;
        crease_push(L, L->cvh[h], L->ceh[h]);
        crease_push(L, L->ceh[h], L->cvh[he->next[h]]);
    }
}

/* sqrt3: the triangle apex on h's side after the 1-to-3 split. */
static uint32_t sqrt3_apex(const level *L, uint32_t h, const uint32_t *ftri) {
    const cg_he *he = &L->he;
    uint32_t f = he->face[h], t = ftri[f];
    if (t == NONE) return L->cf[f];
    if (h == he->next[t]) return L->ceh2[t];
    return L->ceh[t]; /* h == prev(t) */
}

/* ftri[f]: the trisected half-edge of f, or NONE for a centroid split. */
static void sqrt3_face_modes(const level *L, uint32_t *ftri) {
    const cg_he *he = &L->he;
    memset(ftri, 0xff, (size_t)he->nf * sizeof *ftri);
    for (uint32_t h = 0; h < he->nh; h++)
        if (he->face[h] != NONE && L->tri[h >> 1]) ftri[he->face[h]] = h;
}

static void faces_sqrt3(level *L, const uint32_t *ftri) {
    const cg_he *he = &L->he;
    for (uint32_t f = 0; f < he->nf; f++)
        if (ftri[f] != NONE) {
            uint32_t t = ftri[f];
            emit(L, he->face_origin[f], 3, L->ceh[t], L->ceh2[t], L->cvh[he->prev[t]], 0);
        }
    for (uint32_t e = 0; e < he->ne; e++) {
        uint32_t h0 = 2 * e, h1 = 2 * e + 1;
        int interior = he->face[h0] != NONE && he->face[h1] != NONE;
        if (interior && !L->sharp[e] && !L->seam[e]) {
            uint32_t x = sqrt3_apex(L, h0, ftri), y = sqrt3_apex(L, h1, ftri);
            emit(L, he->face_origin[he->face[h0]], 3, L->cvh[h0], y, x, 0);
            emit(L, he->face_origin[he->face[h1]], 3, L->cvh[h1], x, y, 0);
            continue;
        }
        for (int s = 0; s < 2; s++) {
            uint32_t h = s ? h1 : h0;
            if (he->face[h] == NONE || L->tri[e]) continue;
            emit(L, he->face_origin[he->face[h]], 3, L->cvh[h], L->cvh[he->next[h]], sqrt3_apex(L, h, ftri), 0);
        }
        if (L->sharp[e] & 2) {
            uint32_t h = he->face[h0] != NONE ? h0 : h1;
            if (L->tri[e]) {
                crease_push(L, L->cvh[h], L->ceh[h]);
                crease_push(L, L->ceh[h], L->ceh2[h]);
                crease_push(L, L->ceh2[h], L->cvh[he->next[h]]);
            } else crease_push(L, L->cvh[h], L->cvh[he->next[h]]);
        }
    }
}

static cg_result copy_names(cg_mesh *o, const cg_mesh *m, cg_error *err) {
    int fail = 0;
    for (uint32_t i = 0; i < m->ngroup_names && !fail; i++)
        fail = cg_names_intern(&o->group_names, &o->ngroup_names, m->group_names[i], strlen(m->group_names[i])) == UINT32_MAX;
    for (uint32_t i = 0; i < m->nmaterial_names && !fail; i++)
        fail = cg_names_intern(&o->material_names, &o->nmaterial_names, m->material_names[i],
                               strlen(m->material_names[i])) == UINT32_MAX;
    if (!fail && m->mtllib && !(o->mtllib = strdup(m->mtllib))) fail = 1;
    return fail ? cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory for names") : CG_OK;
}

/* ---- one level ------------------------------------------------------------------ */

static uint32_t find_edge(const cg_he *he, uint32_t a, uint32_t b) {
    if (a >= he->nv || b >= he->nv) return NONE;
    for (uint32_t h = cg_he_vertex_next_outgoing(he, a, NONE); h != NONE; h = cg_he_vertex_next_outgoing(he, a, h))
        if (he->to[h] == b) return h >> 1;
    return NONE;
}

static cg_result refine(const cg_mesh *m, cg_subdiv_scheme scheme, unsigned gen, double crease_angle,
                        const uint32_t *creases, uint32_t ncreases, int strict_creases, cg_mesh *o,
                        uint32_t **crease_out, uint32_t *ncrease_out, cg_error *err) {
    level L;
    memset(&L, 0, sizeof L);
    L.m = m;
    L.o = o;
    L.scheme = scheme;
    L.odd = gen & 1u;
    cg_mesh_init(o);
    int tris_only = scheme == CG_SUBDIV_LOOP || scheme == CG_SUBDIV_SQRT3 || scheme == CG_SUBDIV_BUTTERFLY;
    if (tris_only && !cg_mesh_is_triangles(m)) {
        for (uint32_t f = 0; f < m->nf; f++)
            if (cg_mesh_face_size(m, f) != 3)
                return cg_error_set(err, CG_ERR_INVALID, "subdivide: %s needs triangles, face %u has %u corners "
                                    "(triangulate first)", cg_subdiv_scheme_name(scheme), f, cg_mesh_face_size(m, f));
    }
    cg_he_options ho = {.split_nonmanifold = 1};
    cg_result rc = cg_he_build(&L.he, m, &ho, NULL, err);
    if (rc != CG_OK) return rc;
    const cg_he *he = &L.he;
    int quads = scheme == CG_SUBDIV_CATMULL_CLARK || (scheme == CG_SUBDIV_MIDPOINT && !cg_mesh_is_triangles(m));
    int sq3 = scheme == CG_SUBDIV_SQRT3;

    size_t nv = he->nv ? he->nv : 1, ne = he->ne ? he->ne : 1, nf = he->nf ? he->nf : 1, nh = he->nh ? he->nh : 1;
    L.P = malloc(3 * nv * sizeof(double));
    L.vp = malloc(3 * nv * sizeof(double));
    L.ep = malloc((sq3 ? 6 : 3) * ne * sizeof(double));
    L.fp = malloc(3 * nf * sizeof(double));
    L.sharp = calloc(ne, 1);
    L.seam = calloc(ne, 1);
    L.tri = calloc(ne, 1);
    L.ns = calloc(nv, 1);
    L.sn = malloc(2 * nv * sizeof(uint32_t));
    L.cvh = malloc(nh * sizeof(uint32_t));
    L.ceh = malloc(nh * sizeof(uint32_t));
    L.ceh2 = sq3 ? malloc(nh * sizeof(uint32_t)) : NULL;
    L.cf = malloc(nf * sizeof(uint32_t));
    if (!L.P || !L.vp || !L.ep || !L.fp || !L.sharp || !L.seam || !L.tri || !L.ns || !L.sn || !L.cvh || !L.ceh ||
        (sq3 && !L.ceh2) || !L.cf) {
        level_free(&L);
        return cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory for %u edges", he->ne);
    }
    for (uint32_t v = 0; v < he->nv; v++)
        for (int c = 0; c < 3; c++) L.P[3 * (size_t)v + c] = m->pos[3 * (size_t)he->vertex_origin[v] + c];

    /* sharp edges: boundary, tagged, angle (first level only) */
    for (uint32_t e = 0; e < he->ne; e++)
        if (cg_he_edge_is_boundary(he, e)) L.sharp[e] = 1;
    for (uint32_t i = 0; i < ncreases; i++) {
        uint32_t a = creases[2 * (size_t)i], b = creases[2 * (size_t)i + 1];
        uint32_t e = a < m->nv && b < m->nv ? find_edge(he, he->vmap[a], he->vmap[b]) : NONE;
        if (e == NONE) {
            if (!strict_creases) continue;
            level_free(&L);
            return cg_error_set(err, CG_ERR_INVALID, "subdivide: crease edge %u (%u, %u) is not an edge of the mesh", i, a, b);
        }
        if (!L.sharp[e]) L.sharp[e] = 3;
    }
    if (crease_angle > 0) {
        double cosmax = cos(crease_angle * M_PI / 180.0);
        float *fn = malloc(3 * nf * sizeof(float));
        if (!fn) { level_free(&L); return cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory"); }
        for (uint32_t f = 0; f < he->nf; f++) {
            double n[3];
            cg_face_area_vector(m->pos, m->corners, m->offsets, he->face_origin[f], n);
            double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int c = 0; c < 3; c++) fn[3 * (size_t)f + c] = l > 0 ? (float)(n[c] / l) : 0.0f;
        }
        for (uint32_t e = 0; e < he->ne; e++) {
            if (L.sharp[e]) continue;
            const float *a = fn + 3 * (size_t)he->face[2 * e], *b = fn + 3 * (size_t)he->face[2 * e + 1];
            double d = (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2];
            if (d < cosmax && (a[0] || a[1] || a[2]) && (b[0] || b[1] || b[2])) L.sharp[e] = 3;
        }
        free(fn);
    }
    for (uint32_t e = 0; e < he->ne; e++) {
        if (!L.sharp[e]) continue;
        uint32_t ends[2] = {he->to[2 * e + 1], he->to[2 * e]};
        for (int s = 0; s < 2; s++) {
            uint32_t v = ends[s];
            if (L.ns[v] < 2) L.sn[2 * (size_t)v + L.ns[v]] = ends[1 - s];
            if (L.ns[v] < 255) L.ns[v]++;
        }
    }
    /* seams: the two sides' corners differ in attributes */
    if (m->uv || m->col)
        for (uint32_t e = 0; e < he->ne; e++) {
            uint32_t h0 = 2 * e, h1 = 2 * e + 1;
            if (he->face[h0] == NONE || he->face[h1] == NONE) continue;
            L.seam[e] = !attr_eq(m, mv_of(&L, h0), mv_of(&L, he->next[h1])) ||
                        !attr_eq(m, mv_of(&L, he->next[h0]), mv_of(&L, h1));
        }
    /* sqrt3 odd levels: trisect a sharp edge when each of its faces has it as its only sharp edge */
    if (sq3 && L.odd) {
        uint8_t *fs = calloc(nf, 1);
        if (!fs) { level_free(&L); return cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory"); }
        for (uint32_t h = 0; h < he->nh; h++)
            if (he->face[h] != NONE && L.sharp[h >> 1] && fs[he->face[h]] < 255) fs[he->face[h]]++;
        for (uint32_t e = 0; e < he->ne; e++) {
            if (!L.sharp[e]) continue;
            int ok = 1;
            for (int s = 0; s < 2; s++) {
                uint32_t f = he->face[2 * e + (uint32_t)s];
                if (f != NONE && fs[f] != 1) ok = 0;
            }
            L.tri[e] = (uint8_t)ok;
        }
        free(fs);
    }

    switch (scheme) {
    case CG_SUBDIV_LOOP: positions_loop(&L); break;
    case CG_SUBDIV_CATMULL_CLARK: positions_cc(&L); break;
    case CG_SUBDIV_SQRT3: positions_sqrt3(&L); break;
    case CG_SUBDIV_BUTTERFLY: positions_butterfly(&L); break;
    case CG_SUBDIV_MIDPOINT: positions_midpoint(&L); break;
    }

    /* output sizes (upper bound for vertices, exact for faces) */
    uint64_t nfaceh = 0;
    for (uint32_t h = 0; h < he->nh; h++) nfaceh += he->face[h] != NONE;
    uint64_t vcap = nfaceh + (sq3 ? 2 : 1) * nfaceh + he->nf;
    uint64_t onf = sq3 ? 3ull * he->nf : quads ? nfaceh : 4ull * he->nf;
    uint64_t oncorners = quads ? 4 * onf : 3 * onf;
    if (vcap > UINT32_MAX - 1 || oncorners > UINT32_MAX - 1) {
        level_free(&L);
        return cg_error_set(err, CG_ERR_INVALID, "subdivide: result too large (%llu corners)", (unsigned long long)oncorners);
    }
    unsigned attrs = (m->uv ? CG_ATTR_UV : 0) | (m->col ? CG_ATTR_COLOR : 0);
    rc = cg_mesh_alloc(o, (uint32_t)vcap, attrs, (uint32_t)onf, (uint32_t)oncorners, quads, err);
    L.face_src = malloc((onf ? onf : 1) * sizeof(uint32_t));
    if (rc != CG_OK || !L.face_src) {
        level_free(&L);
        cg_mesh_free(o);
        return rc != CG_OK ? rc : cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory");
    }
    o->ncorners = 0;

    rc = vertex_points(&L, err);
    if (rc == CG_OK) {
        if (sq3) {
            uint32_t *ftri = malloc(nf * sizeof *ftri);
            if (!ftri) rc = cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory");
            else {
                sqrt3_face_modes(&L, ftri);
                edge_points(&L, 1);
                face_points(&L, ftri);
                faces_sqrt3(&L, ftri);
                free(ftri);
            }
        } else {
            edge_points(&L, 0);
            if (quads) face_points(&L, NULL);
            if (quads) faces_quads(&L);
            else faces_tri4(&L);
            creases_split(&L);
        }
    }
    if (rc == CG_OK && L.fail) rc = cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory for creases");
    if (rc == CG_OK && L.onf != onf)
        rc = cg_error_set(err, CG_ERR_INVALID, "subdivide: internal error: %u faces made, %llu expected", L.onf,
                          (unsigned long long)onf);
    if (rc != CG_OK) {
        level_free(&L);
        cg_mesh_free(o);
        return rc;
    }
    /* shrink to the vertices made */
    o->nv = L.onv;
    size_t keep = L.onv ? L.onv : 1;
    float *p;
    if ((p = realloc(o->pos, 3 * keep * sizeof(float)))) o->pos = p;
    if (o->uv && (p = realloc(o->uv, 2 * keep * sizeof(float)))) o->uv = p;
    if (o->col && (p = realloc(o->col, 4 * keep * sizeof(float)))) o->col = p;
    /* groups and materials follow the parent face */
    if (m->group || m->material) {
        if (m->group && !(o->group = malloc((onf ? onf : 1) * sizeof(uint32_t)))) rc = CG_ERR_NOMEM;
        if (m->material && !(o->material = malloc((onf ? onf : 1) * sizeof(uint32_t)))) rc = CG_ERR_NOMEM;
        for (uint32_t f = 0; rc == CG_OK && f < onf; f++) {
            if (o->group) o->group[f] = m->group[L.face_src[f]];
            if (o->material) o->material[f] = m->material[L.face_src[f]];
        }
    }
    if (rc != CG_OK) {
        level_free(&L);
        cg_mesh_free(o);
        return cg_error_set(err, CG_ERR_NOMEM, "subdivide: out of memory for face labels");
    }
    if ((rc = copy_names(o, m, err)) != CG_OK) {
        level_free(&L);
        cg_mesh_free(o);
        return rc;
    }
    *crease_out = L.crease_out;
    *ncrease_out = L.ncrease_out;
    L.crease_out = NULL;
    level_free(&L);
    return CG_OK;
}

cg_result cg_subdivide(const cg_mesh *m, const cg_subdiv_options *opt, cg_mesh *out, cg_error *err) {
    static const cg_subdiv_options defaults = {.scheme = CG_SUBDIV_LOOP, .levels = 1};
    if (!opt) opt = &defaults;
    cg_result rc = cg_mesh_validate(m, err);
    if (rc != CG_OK) return rc;
    if ((unsigned)opt->scheme > CG_SUBDIV_MIDPOINT)
        return cg_error_set(err, CG_ERR_INVALID, "subdivide: unknown scheme %d", (int)opt->scheme);
    cg_mesh cur, next;
    cg_mesh_init(&cur);
    cg_mesh_init(&next);
    const cg_mesh *src = m;
    uint32_t *creases = NULL, ncreases = 0;
    for (unsigned l = 0; l < opt->levels; l++) {
        uint32_t *nc = NULL, nnc = 0;
        if (opt->progress) opt->progress(opt->progress_user, l, src->nf);
        rc = refine(src, opt->scheme, l, l == 0 ? opt->crease_angle : 0.0, l == 0 ? opt->crease_edges : creases,
                    l == 0 ? opt->ncrease_edges : ncreases, l == 0, &next, &nc, &nnc, err);
        free(creases);
        creases = nc;
        ncreases = nnc;
        if (rc != CG_OK) break;
        cg_mesh_move(&cur, &next);
        src = &cur;
    }
    free(creases);
    if (rc == CG_OK && opt->levels == 0) rc = cg_mesh_copy(&cur, m, err);
    if (rc == CG_OK && opt->levels > 0) {
        if (m->nrm) rc = cg_mesh_compute_normals(&cur, 0, err);
    }
    if (rc != CG_OK) {
        cg_mesh_free(&cur);
        cg_mesh_free(&next);
        cg_mesh_init(out);
        return rc;
    }
    cg_mesh_init(out); /* out is overwritten, not freed: it may be uninitialised */
    cg_mesh_move(out, &cur);
    return CG_OK;
}
