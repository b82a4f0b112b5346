/* simplify_collapse.c - quadric edge collapse in passes for cg_simplify:
 * a lean triangle engine (simplify_lean) for meshes manifold once welded,
 * and the cg_he engine (simplify_collapse) for the rest.  Garland &
 * Heckbert's quadrics; the pass structure follows meshoptimizer's
 * simplifier.  Shared pieces: simplify_internal.h. */
#include "simplify_internal.h"
#include "cg_he.h"
#include "cg_he_edit.h"
#include "cg_geom.h"
#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#include <float.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

/* The collapse loops walk edges in cost order, i.e. all over the mesh:
 * they wait on memory, so they ask for the next candidates' data early. */
#if defined(__GNUC__)
#define PREFETCH(p) __builtin_prefetch(p)
#else
#define PREFETCH(p) ((void)0)
#endif

/* Place the collapse of (pa, pb) under the summed quadric Q: at the locked
 * end when one is locked, else at the quadric's minimum if it is solvable
 * and within twice the edge length of the midpoint, else at the best of
 * the ends and the midpoint.  Writes p, returns the quadric error there. */
static inline double quad_place(const quad *Q, const double *pa, const double *pb, int lock_a, int lock_b,
                                double p[3]) {
    double mid[3] = {(pa[0] + pb[0]) * 0.5, (pa[1] + pb[1]) * 0.5, (pa[2] + pb[2]) * 0.5};
    double len2 = (pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                  (pa[2] - pb[2]) * (pa[2] - pb[2]);
    double err;
    if (lock_a || lock_b) {
        const double *t = lock_a ? pa : pb;
        p[0] = t[0]; p[1] = t[1]; p[2] = t[2];
        err = quad_eval(Q, p);
    } else {
        int ok = quad_solve(Q, mid, p);
        if (ok) {
            double dx = p[0] - mid[0], dy = p[1] - mid[1], dz = p[2] - mid[2];
            ok = dx * dx + dy * dy + dz * dz <= 4 * len2;
        }
        if (ok) {
            err = quad_eval(Q, p);
        } else {
            double ea = quad_eval(Q, pa), eb = quad_eval(Q, pb), em = quad_eval(Q, mid);
            const double *t = ea <= eb ? (ea <= em ? pa : mid) : (eb <= em ? pb : mid);
            err = ea <= eb ? (ea <= em ? ea : em) : (eb <= em ? eb : em);
            p[0] = t[0]; p[1] = t[1]; p[2] = t[2];
        }
    }
    return err;
}

/* ---- working state ---------------------------------------------------------- */
typedef struct ctx {
    const cg_mesh *m;  /* triangulated input */
    cg_he he;
    double *pos;       /* 3 * he.nv, centred on the bbox centre */
    quad *q;           /* he.nv */
    uint32_t *cattr;   /* m->ncorners: attribute (mesh) vertex of each corner */
    uint32_t *stamp;   /* he.nv: pass in which the vertex was touched */
    uint8_t *lock;     /* he.nv */
    float *attr;       /* na floats per mesh vertex: uv, normal, colour */
    uint32_t na;
    float *cost;       /* he.ne */
    double center[3], diag;
    double attr_w2;    /* weight^2 * diag^2 / 4, multiplies squared attribute distance */
    double bnd_w;
    double limit;      /* cost limit (absolute, squared) */
    double mean_len;   /* see quad_face_plane */
    int threads;
} ctx;

/* Squared distance between attribute vertices a and b (na floats each);
 * shared by both engines. */
static inline double attr_dist2(const float *attr, uint32_t na, uint32_t a, uint32_t b) {
    if (!na || a == b) return 0;
    const float *x = attr + (size_t)a * na, *y = attr + (size_t)b * na;
    double s = 0;
    for (uint32_t i = 0; i < na; i++) s += (double)(x[i] - y[i]) * (x[i] - y[i]);
    return s;
}

static double attr_d2(const ctx *c, uint32_t a, uint32_t b) { return attr_dist2(c->attr, c->na, a, b); }

static inline uint32_t origin(const cg_he *he, uint32_t h) { return he->to[h ^ 1u]; }

/* The quadric part of an edge's price, for both engines: the summed
 * quadric of ends a and b at the optimal placement p (the plain sum orders
 * the collapses, as in Garland-Heckbert; *mean, may be NULL, gets it per
 * plane), and its plane weight in *w.  DBL_MAX when both ends are locked. */
static inline double pair_error(const quad *q, const double *pos, const uint8_t *lock, uint32_t a, uint32_t b,
                         double p[3], double *mean, double *w) {
    if (lock[a] && lock[b]) {
        if (mean) *mean = DBL_MAX;
        return DBL_MAX;
    }
    quad Q = q[a];
    quad_add(&Q, &q[b]);
    double err = quad_place(&Q, pos + 3 * (size_t)a, pos + 3 * (size_t)b, lock[a], lock[b], p);
    if (mean) *mean = err / (Q.w > 0 ? Q.w : 1);
    *w = Q.w;
    return err;
}

/* Price edge e: cost (absolute squared error plus attribute term) and the
 * placement p.  FLT_MAX when the edge cannot go. */
static float edge_cost(const ctx *c, uint32_t e, double p[3], double *mean) {
    const cg_he *he = &c->he;
    uint32_t h = 2 * e, a = origin(he, h), b = he->to[h];
    if (he->next[h] == NONE) {
        if (mean) *mean = DBL_MAX;
        return FLT_MAX;
    }
    double w, err = pair_error(c->q, c->pos, c->lock, a, b, p, mean, &w);
    if (!(err < DBL_MAX)) return FLT_MAX;
    if (c->na) {
        double d = 0;
        if (he->face[h] != NONE) d = attr_d2(c, c->cattr[he->corner[h]], c->cattr[he->corner[he->next[h]]]);
        if (he->face[h ^ 1u] != NONE) {
            double d2 = attr_d2(c, c->cattr[he->corner[he->next[h ^ 1u]]], c->cattr[he->corner[h ^ 1u]]);
            if (d2 > d) d = d2;
        }
        err += c->attr_w2 * d * w;
        if (mean) *mean += c->attr_w2 * d;
    }
    return err < FLT_MAX ? (float)err : FLT_MAX;
}

/* ---- parallel loops ---------------------------------------------------------- */
typedef struct job {
    ctx *c;
    void (*fn)(ctx *, uint32_t, uint32_t);
} job;

static void job_range(void *arg, unsigned t, size_t lo, size_t hi) {
    (void)t;
    const job *j = arg;
    j->fn(j->c, (uint32_t)lo, (uint32_t)hi);
}

/* Run fn over [0, n) split in two halves on two threads when it pays. */
static void parallel(ctx *c, uint32_t n, void (*fn)(ctx *, uint32_t, uint32_t)) {
    job j = {c, fn};
    cg_parallel_for(c->threads >= 2 && n >= 20000 ? 2 : 1, n, job_range, &j);
}

static void costs_range(ctx *c, uint32_t lo, uint32_t hi) {
    double p[3];
    for (uint32_t e = lo; e < hi; e++) c->cost[e] = edge_cost(c, e, p, NULL);
}

/* Seam edge: the faces on its two sides disagree on an end's attribute vertex. */
static int is_seam(const ctx *c, uint32_t g) {
    const cg_he *he = &c->he;
    uint32_t t = g ^ 1u;
    if (he->face[g] == NONE || he->face[t] == NONE) return 0;
    return c->cattr[he->corner[g]] != c->cattr[he->corner[he->next[t]]] ||
           c->cattr[he->corner[he->next[g]]] != c->cattr[he->corner[t]];
}

/* Add the plane of a face with normal n (length twice its area) through
 * pv; normalises n in place.  0, adding nothing, for a degenerate face.
 * The weight is sqrt(area / mean area) for a face larger than the mean
 * (mean_len: the mean length of n), else 1: with unit weights a few large
 * faces lose to the many small ones around them (cgal's bunny lost 1.6x
 * Hausdorff at 1%), while full area weights let thin spikes of small
 * faces go cheaply (twice the Hausdorff distance on the dragon). */
static int quad_face_plane(quad *q, double n[3], const double *pv, double mean_len) {
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) return 0;
    n[0] /= l; n[1] /= l; n[2] /= l;
    double w = l > mean_len ? sqrt(l / mean_len) : 1.0;
    quad_plane(q, n[0], n[1], n[2], -(n[0] * pv[0] + n[1] * pv[1] + n[2] * pv[2]), w);
    return 1;
}

/* Mean of |(p1 - p0) x (p2 - p0)| over triangles (v0, v1, v2), for
 * quad_face_plane; tri gives them as 3 * nt vertex ids, or NULL for the
 * cg_he faces of he. */
static double mean_normal_len(const double *pos, const uint32_t *tri, uint32_t nt, const cg_he *he) {
    double sum = 0;
    uint32_t n = 0;
    for (uint32_t t = 0; t < nt; t++) {
        uint32_t v[3];
        if (tri) {
            memcpy(v, tri + 3 * (size_t)t, sizeof v);
        } else {
            uint32_t h = he->fhe[t];
            if (h == NONE) continue;
            v[0] = he->to[h ^ 1u]; v[1] = he->to[h]; v[2] = he->to[he->next[h]];
        }
        double nv[3];
        face_normal(pos + 3 * (size_t)v[0], pos + 3 * (size_t)v[1], pos + 3 * (size_t)v[2], nv);
        sum += sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        n++;
    }
    return n && sum > 0 ? sum / n : 1.0;
}

/* Add, with weight w, the plane through edge pa -> pb perpendicular to its
 * face (normal n): the boundary / seam constraint. */
static void quad_edge_plane(quad *q, const double *pa, const double *pb, const double n[3], double w) {
    double e[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    double k[3] = {e[1] * n[2] - e[2] * n[1], e[2] * n[0] - e[0] * n[2], e[0] * n[1] - e[1] * n[0]};
    double l = sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
    if (!(l > 0)) return;
    k[0] /= l; k[1] /= l; k[2] /= l;
    quad_plane(q, k[0], k[1], k[2], -(k[0] * pa[0] + k[1] * pa[1] + k[2] * pa[2]), w);
}

/* Vertex quadrics: face planes plus, on boundary and seam
 * edges, a plane through the edge perpendicular to its face.  Each vertex
 * sums its own fan, so the two threads never write the same quadric. */
static void quadrics_range(ctx *c, uint32_t lo, uint32_t hi) {
    const cg_he *he = &c->he;
    for (uint32_t v = lo; v < hi; v++) {
        quad *q = &c->q[v];
        memset(q, 0, sizeof *q);
        uint32_t g0 = he->out[v], g = g0;
        if (g == NONE) continue;
        const double *pv = c->pos + 3 * (size_t)v;
        do {
            uint32_t w = he->to[g];
            const double *pw = c->pos + 3 * (size_t)w;
            if (he->face[g] != NONE) {
                double n[3];
                face_normal(pv, pw, c->pos + 3 * (size_t)he->to[he->next[g]], n);
                quad_face_plane(q, n, pv, c->mean_len);
            }
            uint32_t fg = he->face[g] != NONE ? g : g ^ 1u; /* the side that has a face */
            if (he->face[fg] != NONE && (he->face[g] == NONE || he->face[g ^ 1u] == NONE || is_seam(c, g))) {
                uint32_t a = origin(he, fg), b = he->to[fg], o = he->to[he->next[fg]];
                const double *pa = c->pos + 3 * (size_t)a, *pb = c->pos + 3 * (size_t)b;
                double n[3];
                face_normal(pa, pb, c->pos + 3 * (size_t)o, n);
                quad_edge_plane(q, pa, pb, n, c->bnd_w);
            }
            g = he->next[g ^ 1u];
        } while (g != g0);
    }
}

/* ---- one collapse ---------------------------------------------------------- */
typedef struct amap {
    uint32_t n, from[2], to[2];
} amap;

/* Interpolate the attributes of mp's targets toward their sources at p's
 * parameter along p1 -> p0 (the collapse of p0 onto p1 placed at p). */
static void attr_blend(float *attr, uint32_t na, const double *p0, const double *p1, const double p[3],
                       const amap *mp) {
    double d[3] = {p0[0] - p1[0], p0[1] - p1[1], p0[2] - p1[2]};
    double l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double t = l2 > 0 ? ((p[0] - p1[0]) * d[0] + (p[1] - p1[1]) * d[1] + (p[2] - p1[2]) * d[2]) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    if (!na) return;
    for (uint32_t k = 0; k < mp->n; k++) {
        if (mp->from[k] == mp->to[k] || (k == 1 && mp->to[1] == mp->to[0])) continue;
        float *x = attr + (size_t)mp->to[k] * na;
        const float *y = attr + (size_t)mp->from[k] * na;
        for (uint32_t i = 0; i < na; i++) x[i] += (float)t * (y[i] - x[i]);
    }
}

/* Attribute vertices of v0 = origin(h) map to v1's through the edge's
 * faces; every wedge of v0 must be one of them, else a seam would tear. */
static int attr_map(const ctx *c, uint32_t h, amap *mp) {
    const cg_he *he = &c->he;
    uint32_t o = h ^ 1u;
    mp->n = 0;
    if (he->face[h] != NONE) {
        mp->from[mp->n] = c->cattr[he->corner[h]];
        mp->to[mp->n++] = c->cattr[he->corner[he->next[h]]];
    }
    if (he->face[o] != NONE) {
        uint32_t f = c->cattr[he->corner[he->next[o]]], t = c->cattr[he->corner[o]];
        if (mp->n && mp->from[0] == f) {
            if (mp->to[0] != t) return 0;
        } else {
            mp->from[mp->n] = f;
            mp->to[mp->n++] = t;
        }
    }
    uint32_t v0 = origin(he, h), g0 = he->out[v0], g = g0;
    do {
        if (he->face[g] != NONE) {
            uint32_t a = c->cattr[he->corner[g]];
            if (a != mp->from[0] && (mp->n < 2 || a != mp->from[1])) return 0;
        }
        g = he->next[g ^ 1u];
    } while (g != g0);
    return 1;
}

/* Would moving corner pv of face (pv, px, py) to p flip, fold or flatten
 * it?  Shared by both engines' fan checks. */
static int face_flips(const double *pv, const double *px, const double *py, const double p[3]) {
    double n0[3], n1[3];
    face_normal(pv, px, py, n0);
    face_normal(p, px, py, n1);
    double d = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
    double l0 = n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2];
    double l1 = n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2];
    if (d <= 0 || d * d < 0.25 * l0 * l1) return 1; /* turned by more than 60 degrees */
    double ex = (px[0] - p[0]) * (px[0] - p[0]) + (px[1] - p[1]) * (px[1] - p[1]) + (px[2] - p[2]) * (px[2] - p[2]);
    double ey = (py[0] - p[0]) * (py[0] - p[0]) + (py[1] - p[1]) * (py[1] - p[1]) + (py[2] - p[2]) * (py[2] - p[2]);
    if (l1 <= 1e-10 * ex * ey) return 1; /* sliver: near-collinear corners */
    return 0;
}

/* Would moving v to p flip, fold or flatten one of its faces other than
 * the two (f1, f2) that the collapse deletes? */
static int fan_flips(const ctx *c, uint32_t v, const double p[3], uint32_t f1, uint32_t f2) {
    const cg_he *he = &c->he;
    const double *pv = c->pos + 3 * (size_t)v;
    uint32_t g0 = he->out[v], g = g0;
    do {
        uint32_t f = he->face[g];
        if (f != NONE && f != f1 && f != f2) {
            const double *px = c->pos + 3 * (size_t)he->to[g], *py = c->pos + 3 * (size_t)he->to[he->next[g]];
            if (face_flips(pv, px, py, p)) return 1;
        }
        g = he->next[g ^ 1u];
    } while (g != g0);
    return 0;
}

static int collapse_valid(const ctx *c, uint32_t h, const double p[3], amap *mp) {
    const cg_he *he = &c->he;
    uint32_t v0 = origin(he, h), v1 = he->to[h];
    if (c->lock[v0]) return 0;
    if (!attr_map(c, h, mp)) return 0;
    if (!cg_he_collapse_ok(he, h)) return 0;
    uint32_t f1 = he->face[h], f2 = he->face[h ^ 1u];
    return !fan_flips(c, v0, p, f1, f2) && !fan_flips(c, v1, p, f1, f2);
}

static void collapse_apply(ctx *c, uint32_t h, const double p[3], const amap *mp) {
    cg_he *he = &c->he;
    uint32_t v0 = origin(he, h), v1 = he->to[h];
    uint32_t g0 = he->out[v0], g = g0;
    do {
        if (he->face[g] != NONE) {
            uint32_t *a = &c->cattr[he->corner[g]];
            *a = *a == mp->from[0] ? mp->to[0] : mp->to[1];
        }
        g = he->next[g ^ 1u];
    } while (g != g0);
    double *p0 = c->pos + 3 * (size_t)v0, *p1 = c->pos + 3 * (size_t)v1;
    if (c->na) {
        /* Interpolate the attributes at p's parameter along v1 -> v0. */
        attr_blend(c->attr, c->na, p0, p1, p, mp);
    }
    quad_add(&c->q[v1], &c->q[v0]);
    p1[0] = p[0]; p1[1] = p[1]; p1[2] = p[2];
    cg_he_collapse(he, h);
}

/* ---- radix sort of (cost, edge) -------------------------------------------
 * Two 11-bit passes over the top 22 bits of the (positive) float costs:
 * the order is exact to 2^-13 relative, finer than the pass rule needs,
 * and the result lands back in key/id. */
static void radix_sort(uint32_t *key, uint32_t *id, uint32_t *tk, uint32_t *ti, uint32_t n) {
    enum { B = 11, NB = 1 << B };
    static const int shifts[2] = {10, 21};
    for (int pass = 0; pass < 2; pass++) {
        uint32_t hist[NB] = {0};
        int s = shifts[pass];
        for (uint32_t i = 0; i < n; i++) hist[(key[i] >> s) & (NB - 1)]++;
        uint32_t sum = 0;
        for (uint32_t i = 0; i < NB; i++) { uint32_t k = hist[i]; hist[i] = sum; sum += k; }
        for (uint32_t i = 0; i < n; i++) {
            uint32_t d = hist[(key[i] >> s) & (NB - 1)]++;
            tk[d] = key[i];
            ti[d] = id[i];
        }
        uint32_t *x = key; key = tk; tk = x;
        x = id; id = ti; ti = x;
    }
}

static void ctx_free(ctx *c) {
    cg_he_free(&c->he);
    free(c->pos); free(c->q); free(c->cattr); free(c->stamp); free(c->lock);
    free(c->attr); free(c->cost);
}
/* The output mesh of both engines: vertices numbered in input order over
 * those a surviving corner owns (owner[i] != NONE; remap[i] gets the new
 * number or NONE), room for nf triangles and the input's face labels. */
static cg_result out_begin(const cg_mesh *m, const uint32_t *owner, uint32_t *remap, uint32_t nf, cg_mesh *out,
                           cg_error *err) {
    uint32_t nv = 0;
    for (uint32_t i = 0; i < m->nv; i++) remap[i] = owner[i] != NONE ? nv++ : NONE;
    cg_mesh_init(out);
    cg_result r = cg_mesh_alloc(out, nv, simplify_attr_flags(m), nf, 3 * nf, 0, err);
    if (!r && m->group && !(out->group = malloc((size_t)(nf + 1) * sizeof *out->group))) r = CG_ERR_NOMEM;
    if (!r && m->material && !(out->material = malloc((size_t)(nf + 1) * sizeof *out->material))) r = CG_ERR_NOMEM;
    if (r) {
        cg_mesh_free(out);
        return cg_error_set(err, r, "simplify: out of memory writing %u faces", nf);
    }
    return CG_OK;
}

/* Write the surviving faces: vertices are the attribute vertices still
 * referenced, in input order, at their he vertex's position. */
static cg_result write_out(ctx *c, cg_mesh *out, cg_error *err) {
    const cg_mesh *m = c->m;
    const cg_he *he = &c->he;
    uint32_t *remap = cg_alloc_big((size_t)(m->nv + 1) * sizeof *remap);
    uint32_t *owner = cg_alloc_big((size_t)(m->nv + 1) * sizeof *owner);
    if (!remap || !owner) { free(remap); free(owner); return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory"); }
    for (uint32_t i = 0; i < m->nv; i++) owner[i] = NONE;
    uint32_t nf = 0;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f];
        if (h == NONE) continue;
        nf++;
        for (int k = 0; k < 3; k++, h = he->next[h]) owner[c->cattr[he->corner[h]]] = origin(he, h);
    }
    cg_result r = out_begin(m, owner, remap, nf, out, err);
    if (r) {
        free(remap); free(owner);
        return r;
    }
    uint32_t uo = 0, no = m->uv ? 2 : 0, co = no + (m->nrm ? 3 : 0); /* attr layout: uv, normal, colour */
    for (uint32_t i = 0; i < m->nv; i++) {
        uint32_t j = remap[i];
        if (j == NONE) continue;
        const double *p = c->pos + 3 * (size_t)owner[i];
        for (int k = 0; k < 3; k++) out->pos[3 * j + k] = (float)(p[k] + c->center[k]);
        if (!c->na) continue; /* no attributes (and no attribute array) */
        const float *a = c->attr + (size_t)i * c->na;
        if (m->uv) memcpy(out->uv + 2 * (size_t)j, a + uo, 2 * sizeof(float));
        if (m->nrm) {
            double x = a[no], y = a[no + 1], z = a[no + 2], l = sqrt(x * x + y * y + z * z);
            if (l > 0) { x /= l; y /= l; z /= l; }
            out->nrm[3 * j] = (float)x; out->nrm[3 * j + 1] = (float)y; out->nrm[3 * j + 2] = (float)z;
        }
        if (m->col) memcpy(out->col + 4 * (size_t)j, a + co, 4 * sizeof(float));
    }
    uint32_t n = 0;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f];
        if (h == NONE) continue;
        for (int k = 0; k < 3; k++, h = he->next[h]) out->corners[3 * n + k] = remap[c->cattr[he->corner[h]]];
        if (out->group) out->group[n] = m->group[he->face_origin[f]];
        if (out->material) out->material[n] = m->material[he->face_origin[f]];
        n++;
    }
    free(remap); free(owner);
    return simplify_copy_tables(m, out, err);
}

/* Cost weights shared by both engines: attribute term (weight^2 * diag^2 / 4),
 * boundary / seam plane weight, and the absolute squared error limit. */
static void collapse_weights(const cg_simplify_options *o, double diag, double *attr_w2, double *bnd_w,
                             double *limit) {
    double aw = o->attribute_weight < 0 ? 0 : o->attribute_weight > 0 ? o->attribute_weight : 0.01;
    *attr_w2 = aw * aw * diag * diag * 0.25;
    *bnd_w = o->boundary_weight > 0 ? o->boundary_weight : 4.0;
    *limit = o->max_error > 0 ? (o->max_error * diag) * (o->max_error * diag) : DBL_MAX;
}

/* Sort keys for the finite costs among cost[0, ne): the float's bits (as
 * costs are >= 0 they sort as integers) and the edge's name, names[e] or e
 * when names is NULL.  Returns how many. */
static uint32_t cost_keys(const float *cost, uint32_t ne, const uint32_t *names, uint32_t *key, uint32_t *id) {
    uint32_t n = 0;
    for (uint32_t e = 0; e < ne; e++) {
        float k = cost[e];
        if (k < FLT_MAX) {
            uint32_t bits;
            memcpy(&bits, &k, sizeof bits);
            key[n] = bits;
            id[n++] = names ? names[e] : e;
        }
    }
    return n;
}

/* Tell o->progress (if any) how far from nf_in faces toward target nf is. */
static void report_progress(const cg_simplify_options *o, uint32_t nf_in, uint32_t nf, uint32_t target) {
    if (o->progress && nf_in > target)
        o->progress(o->progress_user, (double)(nf_in - nf) / (double)(nf_in - target));
}

/* ---- lean engine ------------------------------------------------------------
 * For triangle meshes that are manifold once welded (the common case) the
 * collapses run on a plain triangle array with a vertex -> triangle CSR
 * (as meshoptimizer does) instead of cg_he: a collapse rewrites the moving
 * vertex's triangles in place, and the adjacency is rebuilt between
 * passes.  Within a pass only unstamped vertices are examined, and their
 * triangle lists are exact (a vertex only gains triangles by being a
 * collapse target, which stamps it), so the link condition, boundary and
 * flip checks read the live topology.  Same quadrics, placement, checks
 * and seam rules as the cg_he engine, which stays for non-manifold input. */
typedef struct lean {
    const cg_mesh *m;
    uint32_t nv, nt;     /* welded vertices, triangles in the arrays */
    uint32_t *tri;       /* 3 * nt welded vertices; a dead triangle repeats one */
    uint32_t *tc;        /* 3 * nt: attribute (mesh) vertex of each corner */
    uint32_t *tf;        /* nt: mesh face */
    uint32_t *off;       /* nv + 2: CSR offsets */
    uint32_t *adj;       /* 3 per corner, by vertex: next vertex, previous vertex, corner */
    uint32_t *remap;     /* nv: where a vertex went in this pass (itself if not) */
    uint8_t *eb;         /* 3 * nt: edge from corner k to k+1 has no twin */
    uint32_t *vorig;     /* nv: smallest mesh vertex of the class */
    uint32_t *vmap;      /* mesh nv: welded vertex (while building) */
    double *pos;         /* 3 * nv, centred */
    quad *q;
    uint32_t *stamp;
    /* The price of the edge each corner names (price_range), kept across
     * passes: an edge whose two ends the last pass left alone has the same
     * quadrics, placement and attributes, so the same price.  Valid once a
     * pass has priced (lean_compact keeps it and the stamps in step). */
    float *ccost;
    int ccost_ok;
    uint8_t *lock;
    uint8_t *side;       /* nv: half of the split for the collapse threads */
    uint8_t *inner;      /* nv: all neighbours (at the start of the pass) on the same side */
    float *attr;
    uint32_t na;
    uint32_t *key, *id;  /* 3 * nt: the pass's edges, see price_range */
    uint32_t pass;
    double center[3], diag, attr_w2, bnd_w, limit;
    int threads;
    void *block;         /* every array above lives in it (see arena) */
} lean;

/* The lean engine's arrays are pieces of one block, cut at 64-byte
 * boundaries: one huge-page allocation instead of a dozen, as first
 * touches of fresh 4 KiB pages were a tenth of the time on a 70k-face
 * mesh.  With base NULL it only counts. */
typedef struct arena {
    char *base;
    size_t used;
} arena;

static void *arena_take(arena *A, size_t bytes) {
    size_t at = A->used;
    A->used += (bytes + 64) & ~(size_t)63;
    return A->base ? A->base + at : NULL;
}

static inline uint32_t lnext(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
static inline uint32_t lprev(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

/* Two threads share a loop by taking its chunks in turn (an atomic
 * counter), not half each: when the machine is busy and the second
 * thread starts late or not at all, the first does its share instead of
 * waiting for it.  Which thread runs a chunk changes nothing. */
enum { NCHUNK = 8 };
typedef struct lpar {
    lean *L;
    uint32_t n, k;       /* [0, n) in k chunks */
    void (*fn)(lean *, uint32_t, uint32_t, int *);
    int res[NCHUNK];     /* each chunk's result (fn's last argument) */
    atomic_uint next;
} lpar;

static uint32_t lchunk(const lpar *P, uint32_t i) { return (uint32_t)((uint64_t)P->n * i / P->k); }

static void lpar_work(void *arg, unsigned t) {
    (void)t;
    lpar *P = arg;
    for (uint32_t i; (i = atomic_fetch_add(&P->next, 1)) < P->k;)
        P->fn(P->L, lchunk(P, i), lchunk(P, i + 1), &P->res[i]);
}

/* fn over [0, n), in chunks on two threads when it pays; fills P. */
static void lparallel(lean *L, uint32_t n, void (*fn)(lean *, uint32_t, uint32_t, int *), lpar *P) {
    P->L = L;
    P->n = n;
    P->k = L->threads >= 2 && n >= 20000 ? NCHUNK : 1;
    P->fn = fn;
    memset(P->res, 0, sizeof P->res);
    atomic_init(&P->next, 0);
    cg_parallel_run(P->k > 1 ? 2 : 1, lpar_work, P);
}

/* Live corner of v whose edge goes v -> w, or NONE. */
static uint32_t find_dir(const lean *L, uint32_t v, uint32_t w) {
    for (uint32_t i = L->off[v]; i < L->off[v + 1]; i++) {
        const uint32_t *e = L->adj + 3 * (size_t)i;
        uint32_t x = L->remap[e[0]], y = L->remap[e[1]];
        if (x == w && x != y && y != v) return e[2];
    }
    return NONE;
}

static void lean_adjacency(lean *L) {
    uint32_t *off = L->off, n3 = 3 * L->nt;
    memset(off, 0, ((size_t)L->nv + 2) * sizeof *off);
    for (uint32_t i = 0; i < n3; i++) off[L->tri[i] + 2]++;
    for (uint32_t v = 0; v < L->nv; v++) off[v + 2] += off[v + 1];
    for (uint32_t i = 0; i < n3; i++) {
        uint32_t *e = L->adj + 3 * (size_t)off[L->tri[i] + 1]++;
        e[0] = L->tri[lnext(i)]; e[1] = L->tri[lprev(i)]; e[2] = i;
    }
}

/* The live triangles around v: triangle, corner of v, and the next and
 * previous vertices.  Returns the count, or cap + 1 when there are more. */
typedef struct fan {
    uint32_t n, t[64], c[64], nx[64], pv[64];
} fan;

static uint32_t fan_get(const lean *L, uint32_t v, fan *F) {
    uint32_t n = 0;
    for (uint32_t i = L->off[v]; i < L->off[v + 1]; i++) {
        const uint32_t *e = L->adj + 3 * (size_t)i;
        uint32_t x = L->remap[e[0]], y = L->remap[e[1]];
        if (x == y || x == v || y == v) continue; /* collapsed in this pass */
        if (n == 64) return F->n = 65;
        F->t[n] = e[2] / 3;
        F->c[n] = e[2];
        F->nx[n] = x;
        F->pv[n] = y;
        n++;
    }
    return F->n = n;
}

/* Does edge v -> nx[i] have no twin (a face nx[i] -> v)? */
static int fan_open(const fan *F, uint32_t i) {
    for (uint32_t j = 0; j < F->n; j++)
        if (F->pv[j] == F->nx[i]) return 0;
    return 1;
}

/* Is the fan open?  Around a manifold vertex (checked by scan_check, kept
 * by the link condition) the faces form one fan: the next vertices are
 * the previous ones, except that an open fan swaps one for another, so
 * the sums differ. */
static int fan_boundary(const fan *F) {
    uint32_t sn = 0, sp = 0;
    for (uint32_t i = 0; i < F->n; i++) { sn += F->nx[i]; sp += F->pv[i]; }
    return sn != sp;
}

/* Boundary flags of every corner's edge, and that each vertex is
 * manifold: every directed edge once, one fan.  The collapses keep the
 * flags (lean_merge_open), so this runs once. */
static void scan_check(lean *L, uint32_t lo, uint32_t hi, int *bad) {
    fan F;
    for (uint32_t v = lo; v < hi && !*bad; v++) {
        if (fan_get(L, v, &F) > 64) { *bad = 1; return; } /* huge fan: let the general engine judge it */
        uint32_t nb = 0, n = F.n;
        for (uint32_t i = 0; i < n; i++) {
            nb += L->eb[F.c[i]] = (uint8_t)fan_open(&F, i);
            for (uint32_t j = i + 1; j < n; j++)
                if (F.nx[j] == F.nx[i]) { *bad = 1; return; }
        }
        if (!n) continue;
        if (nb > 1) { *bad = 1; return; }
        /* Walk the fan from its boundary edge (or anywhere): it must reach every triangle. */
        uint32_t i0 = 0;
        if (nb)
            while (!L->eb[F.c[i0]]) i0++;
        uint32_t i = i0, k = 0;
        do {
            k++;
            uint32_t y = F.pv[i], j = 0; /* the next face around v has v -> y */
            while (j < n && F.nx[j] != y) j++;
            i = j;
        } while (i < n && i != i0 && k <= n);
        if (k != n || (nb ? i < n : i != i0)) { *bad = 1; return; }
    }
}

/* inner[v]: do all v's neighbours lie on its side?  Then so do its
 * neighbours all through the pass's threaded collapses, as a vertex only
 * merges into one on its own side there. */
static void lean_inner(lean *L) {
    memset(L->inner, 1, L->nv);
    const uint8_t *side = L->side;
    for (uint32_t t = 0; t < L->nt; t++) {
        const uint32_t *x = L->tri + 3 * (size_t)t;
        if (side[x[0]] != side[x[1]] || side[x[1]] != side[x[2]])
            L->inner[x[0]] = L->inner[x[1]] = L->inner[x[2]] = 0;
    }
}

/* Vertex quadrics, a face at a time (its plane computed once, not once
 * per corner): the face plane to its corners and, on boundary and seam
 * edges, a plane through the edge perpendicular to the face; boundary
 * edges go to both ends, seam edges to the origin in each of their two
 * faces (as the cg_he engine).  Faces [t0, t1), adding only to vertices
 * in [vlo, vhi), so that two threads can share the work. */
static void face_quadrics(lean *L, uint32_t t0, uint32_t t1, uint32_t vlo, uint32_t vhi, double mean_len) {
    for (uint32_t t = t0; t < t1; t++) {
        const uint32_t *x = L->tri + 3 * (size_t)t;
        int in[3];
        for (int k = 0; k < 3; k++) in[k] = x[k] - vlo < vhi - vlo;
        if (!in[0] && !in[1] && !in[2]) continue;
        const double *p[3] = {L->pos + 3 * (size_t)x[0], L->pos + 3 * (size_t)x[1], L->pos + 3 * (size_t)x[2]};
        double n[3];
        face_normal(p[0], p[1], p[2], n);
        quad f;
        memset(&f, 0, sizeof f);
        if (!quad_face_plane(&f, n, p[0], mean_len)) continue;
        for (int k = 0; k < 3; k++)
            if (in[k]) quad_add(&L->q[x[k]], &f);
        for (int k = 0; k < 3; k++) {
            uint32_t c = 3 * t + k, k1 = k == 2 ? 0 : k + 1;
            int open = L->eb[c], take = open;
            if (!take && L->na) { /* without attributes there are no seams */
                uint32_t o = find_dir(L, x[k1], x[k]);
                take = o != NONE && (L->tc[c] != L->tc[lnext(o)] || L->tc[lnext(c)] != L->tc[o]);
            }
            if (!take || !(in[k] || (open && in[k1]))) continue;
            memset(&f, 0, sizeof f);
            quad_edge_plane(&f, p[k], p[k1], n, L->bnd_w);
            if (in[k]) quad_add(&L->q[x[k]], &f);
            if (open && in[k1]) quad_add(&L->q[x[k1]], &f);
        }
    }
}

typedef struct qjob {
    lean *L;
    uint32_t t0, t1, vlo, vhi;
    double mean_len;
} qjob;

/* Task 1: the faces from t0 on for the vertices from vlo on; task 0:
 * the faces before t0 for the vertices before vlo. */
static void qjob_run(void *arg, unsigned t) {
    const qjob *j = arg;
    if (t) face_quadrics(j->L, j->t0, j->t1, j->vlo, j->vhi, j->mean_len);
    else face_quadrics(j->L, 0, j->t0, 0, j->vlo, j->mean_len);
}

/* The faces are in order of their lowest vertex (simplify_lean, sh its
 * shift), so those from some F on touch only vertices from some V on: a
 * second thread takes them, this one the faces before F for the vertices
 * before V, then those faces' few corners from V on. */
static void lean_quadrics(lean *L, uint32_t sh) {
    memset(L->q, 0, (size_t)L->nv * sizeof *L->q);
    double mean_len = mean_normal_len(L->pos, L->tri, L->nt, NULL);
    uint32_t nt = L->nt, nv = L->nv, V = ((nv / 2) >> sh) << sh, lo = 0, hi = nt;
    qjob j = {L, 0, nt, V, nv, mean_len};
    if (L->threads >= 2 && nt >= 50000) {
        while (lo < hi) { /* F: the first face whose lowest vertex is V or more */
            uint32_t mid = lo + (hi - lo) / 2;
            const uint32_t *x = L->tri + 3 * (size_t)mid;
            uint32_t m = x[0] < x[1] ? (x[0] < x[2] ? x[0] : x[2]) : (x[1] < x[2] ? x[1] : x[2]);
            if (m < V) lo = mid + 1;
            else hi = mid;
        }
        j.t0 = lo;
        cg_parallel_run(2, qjob_run, &j);
        face_quadrics(L, 0, lo, V, nv, mean_len);
        return;
    }
    face_quadrics(L, 0, nt, 0, nv, mean_len);
}

static double lattr_d2(const lean *L, uint32_t a, uint32_t b) { return attr_dist2(L->attr, L->na, a, b); }

/* Price edge (a, b), c1 the corner of a in a face a -> b: as edge_cost. */
static float lean_cost(const lean *L, uint32_t a, uint32_t b, uint32_t c1, uint32_t c2, double p[3], double *mean) {
    double w, err = pair_error(L->q, L->pos, L->lock, a, b, p, mean, &w);
    if (!(err < DBL_MAX)) return FLT_MAX;
    if (L->na) {
        double d = lattr_d2(L, L->tc[c1], L->tc[lnext(c1)]);
        uint32_t o = c2 == NONE - 1 ? find_dir(L, b, a) : c2; /* NONE - 1: look it up */
        if (o != NONE) {
            double d2 = lattr_d2(L, L->tc[lnext(o)], L->tc[o]);
            if (d2 > d) d = d2;
        }
        err += L->attr_w2 * d * w;
        if (mean) *mean += L->attr_w2 * d;
    }
    return err < FLT_MAX ? (float)err : FLT_MAX;
}

/* Price the edges of vertices [lo, hi): each interior edge once (from
 * its lower end), each boundary edge from its only face.  From key[k],
 * id[k] on (k = off[lo]: room enough), writes the sort key (the cost's
 * float bits: costs are >= 0, so they sort as integers) and the corner
 * that names the edge (3t + k, the edge's lower end, leading to the
 * other); edges that cannot
 * go are left out.  The sort reads bits 10 and up of the key; the two
 * lowest tell the collapse threads the side of a and whether the collapse
 * may reach beyond it (lean_run).  The count goes to *count. */
static void price_range(lean *L, uint32_t lo, uint32_t hi, int *count) {
    double p[3];
    uint32_t n0 = L->off[lo], n = n0;
    /* By vertex, not by face: the quadric of a stays in cache for all its edges. */
    for (uint32_t a = lo; a < hi; a++)
        for (uint32_t i = L->off[a]; i < L->off[a + 1]; i++) {
            const uint32_t *e = L->adj + 3 * (size_t)i;
            uint32_t b = e[0], c = e[2];
            if (!(a < b || L->eb[c])) continue;
            float k;
            if (L->ccost_ok && L->stamp[a] != L->pass - 1 && L->stamp[b] != L->pass - 1) k = L->ccost[c];
            else L->ccost[c] = k = lean_cost(L, a, b, c, NONE - 1, p, NULL);
            if (!(k < FLT_MAX)) continue;
            uint32_t bits;
            memcpy(&bits, &k, sizeof bits);
            uint32_t across = L->side[a] != L->side[b] || !L->inner[a] || !L->inner[b];
            L->key[n] = (bits & ~3u) | L->side[a] | across << 1;
            L->id[n++] = c;
        }
    *count = (int)(n - n0);
}

/* Price every edge (on two threads) and sort them by cost into key, id;
 * returns how many. */
static uint32_t lean_price(lean *L, uint32_t *tk, uint32_t *ti) {
    lpar par;
    lparallel(L, L->nv, price_range, &par);
    L->ccost_ok = 1;
    uint32_t n = 0;
    for (uint32_t i = 0; i < par.k; i++) { /* close the gaps between the chunks */
        uint32_t from = L->off[lchunk(&par, i)], k = (uint32_t)par.res[i];
        if (from != n) {
            memmove(L->key + n, L->key + from, k * sizeof *L->key);
            memmove(L->id + n, L->id + from, k * sizeof *L->id);
        }
        n += k;
    }
    radix_sort(L->key, L->id, tk, ti, n);
    return n;
}

static int fan_flips_lean(const lean *L, const fan *F, uint32_t v, const double p[3], uint32_t f1, uint32_t f2) {
    const double *pv = L->pos + 3 * (size_t)v;
    for (uint32_t i = 0; i < F->n; i++) {
        if (F->t[i] == f1 || F->t[i] == f2) continue;
        const double *px = L->pos + 3 * (size_t)F->nx[i], *py = L->pos + 3 * (size_t)F->pv[i];
        if (face_flips(pv, px, py, p)) return 1;
    }
    return 0;
}

/* Is w a neighbour in F (open: F is an open fan)? */
static int fan_has(const fan *F, uint32_t w, int open) {
    for (uint32_t j = 0; j < F->n; j++)
        if (F->nx[j] == w || (open && F->pv[j] == w)) return 1;
    return 0;
}

/* Faces of F containing w. */
static uint32_t fan_count(const fan *F, uint32_t w) {
    uint32_t k = 0;
    for (uint32_t j = 0; j < F->n; j++) k += F->nx[j] == w || F->pv[j] == w;
    return k;
}

/* cg_he_collapse_ok + attr_map + fan_flips for a -> b, on the fans.  a
 * and b are unstamped, so their fans are exact (apexes may be stale, so
 * nothing is read from their lists). */
static int lean_valid(const lean *L, uint32_t a, uint32_t b, const double p[3], amap *mp, fan *A, fan *B) {
    if (L->lock[a]) return 0;
    uint32_t ft[2], apex[2] = {NONE, NONE}, nft = 0;
    mp->n = 0;
    for (uint32_t i = 0; i < A->n; i++) {
        if (A->nx[i] != b && A->pv[i] != b) continue;
        if (nft == 2) return 0;
        uint32_t cb = A->nx[i] == b ? lnext(A->c[i]) : lprev(A->c[i]);
        ft[nft] = A->t[i];
        apex[nft++] = A->nx[i] == b ? A->pv[i] : A->nx[i];
        if (!L->na) continue; /* no attributes: every corner of a vertex names its class */
        uint32_t f = L->tc[A->c[i]], t = L->tc[cb];
        if (mp->n && mp->from[0] == f) {
            if (mp->to[0] != t) return 0;
        } else {
            mp->from[mp->n] = f;
            mp->to[mp->n++] = t;
        }
    }
    if (!nft || (nft == 2 && apex[0] == apex[1])) return 0;
    for (uint32_t s = 0; s < nft; s++) /* a face whose two other edges are both on the boundary */
        if (fan_count(A, apex[s]) == 1 && fan_count(B, apex[s]) == 1) return 0;
    int b0 = fan_boundary(A), b1 = fan_boundary(B);
    if (b0 && b1 && nft == 2) return 0;
    /* An end of valence 2 is a boundary ear. */
    if (A->n + (uint32_t)b0 <= 2 || B->n + (uint32_t)b1 <= 2) return 0;
    /* An interior apex of valence 3 would leave two faces on the same three
     * vertices.  The link condition catches it unless its third neighbour
     * is the other apex, i.e. unless both fans hold a face on the two
     * apexes.  (A boundary apex of valence 2 was caught above.) */
    if (nft == 2) {
        int ina = 0, inb = 0;
        for (uint32_t i = 0; i < A->n && !ina; i++)
            ina = (A->nx[i] == apex[0] && A->pv[i] == apex[1]) || (A->nx[i] == apex[1] && A->pv[i] == apex[0]);
        for (uint32_t i = 0; i < B->n && ina && !inb; i++)
            inb = (B->nx[i] == apex[0] && B->pv[i] == apex[1]) || (B->nx[i] == apex[1] && B->pv[i] == apex[0]);
        if (ina && inb) return 0;
    }
    /* every wedge of a must map */
    for (uint32_t i = 0; i < A->n && L->na; i++) {
        uint32_t x = L->tc[A->c[i]];
        if (x != mp->from[0] && (mp->n < 2 || x != mp->from[1])) return 0;
    }
    /* Link condition: the common neighbours are exactly the apexes.  A
     * closed fan names each neighbour once among its next vertices. */
    for (uint32_t i = 0; i < A->n; i++)
        for (int s = 0; s < 1 + b0; s++) {
            uint32_t w = s ? A->pv[i] : A->nx[i];
            if (w != b && w != apex[0] && w != apex[1] && fan_has(B, w, b1)) return 0;
        }
    uint32_t f1 = ft[0], f2 = nft == 2 ? ft[1] : NONE;
    return !fan_flips_lean(L, A, a, p, f1, f2) && !fan_flips_lean(L, B, b, p, f1, f2);
}

/* Mark the edge of F's face (other than dead) from F's centre to x open. */
static void fan_mark_open(lean *L, const fan *F, uint32_t x, uint32_t dead) {
    for (uint32_t j = 0; j < F->n; j++) {
        if (F->t[j] == dead) continue;
        if (F->nx[j] == x) L->eb[F->c[j]] = 1;
        else if (F->pv[j] == x) L->eb[lprev(F->c[j])] = 1;
    }
}

/* Keep the boundary flags true across the collapse of a onto b: edges
 * (a, x) and (b, x) of a deleted face (a, b, x) become one, which is open
 * when just one of them had a face beyond the deleted one (neither having
 * one is refused by lean_valid). */
static void lean_merge_open(lean *L, const fan *A, const fan *B, uint32_t b) {
    for (uint32_t i = 0; i < A->n; i++) {
        uint32_t x = A->nx[i] == b ? A->pv[i] : A->pv[i] == b ? A->nx[i] : NONE;
        if (x == NONE) continue;
        uint32_t ka = fan_count(A, x), kb = fan_count(B, x); /* both count the deleted face */
        if (ka == 2 && kb == 1) fan_mark_open(L, A, x, A->t[i]);
        else if (kb == 2 && ka == 1) fan_mark_open(L, B, x, A->t[i]);
    }
}

static void lean_apply(lean *L, uint32_t a, uint32_t b, const double p[3], const amap *mp, const fan *A,
                       const fan *B) {
    lean_merge_open(L, A, B, b);
    double *p0 = L->pos + 3 * (size_t)a, *p1 = L->pos + 3 * (size_t)b;
    if (L->na) {
        /* Interpolate the attributes at p's parameter along b -> a. */
        attr_blend(L->attr, L->na, p0, p1, p, mp);
    }
    for (uint32_t i = 0; i < A->n && L->na; i++) {
        uint32_t *x = &L->tc[A->c[i]];
        *x = *x == mp->from[0] ? mp->to[0] : mp->to[1];
    }
    L->remap[a] = b; /* the triangles follow at the end of the pass */
    quad_add(&L->q[b], &L->q[a]);
    p1[0] = p[0]; p1[1] = p[1]; p1[2] = p[2];
}

/* Drop dead triangles. */
static void lean_compact(lean *L) {
    /* One sweep: apply the pass's collapses, drop dead triangles, and mark
     * the vertices still used in inner (lean_inner rewrites it next). */
    uint32_t n = 0;
    uint8_t *used = L->inner;
    memset(used, 0, L->nv);
    for (uint32_t t = 0; t < L->nt; t++) {
        const uint32_t *x = L->tri + 3 * (size_t)t;
        uint32_t a = L->remap[x[0]], b = L->remap[x[1]], c = L->remap[x[2]];
        if (a == b || b == c || a == c) continue;
        uint32_t *y = L->tri + 3 * (size_t)n;
        y[0] = a; y[1] = b; y[2] = c;
        used[a] = used[b] = used[c] = 1;
        if (n != t) {
            memcpy(L->ccost + 3 * (size_t)n, L->ccost + 3 * (size_t)t, 3 * sizeof *L->ccost);
            memcpy(L->eb + 3 * (size_t)n, L->eb + 3 * (size_t)t, 3);
            if (L->na) memcpy(L->tc + 3 * (size_t)n, L->tc + 3 * (size_t)t, 3 * sizeof *x);
            L->tf[n] = L->tf[t];
        }
        n++;
    }
    L->nt = n;
    uint32_t *map = L->remap, nv = 0;
    for (uint32_t v = 0; v < L->nv; v++) nv += used[v];
    /* Once half the vertices are gone, renumber the rest (in order, so
     * in place, and so each edge keeps its lower end and cached price):
     * the per-pass loops over vertices shrink with the mesh. */
    if (nv > L->nv / 2) {
        for (uint32_t v = 0; v < L->nv; v++) map[v] = v;
        return;
    }
    nv = 0;
    for (uint32_t v = 0; v < L->nv; v++) {
        if (!used[v]) { map[v] = NONE; continue; }
        map[v] = nv;
        memmove(L->pos + 3 * (size_t)nv, L->pos + 3 * (size_t)v, 3 * sizeof *L->pos);
        L->q[nv] = L->q[v];
        L->lock[nv] = L->lock[v];
        L->side[nv] = L->side[v];
        L->vorig[nv] = L->vorig[v];
        L->stamp[nv] = L->stamp[v];
        nv++;
    }
    for (uint32_t i = 0; i < 3 * n; i++) L->tri[i] = map[L->tri[i]];
    for (uint32_t v = 0; v < nv; v++) map[v] = v;
    L->nv = nv;
}

static void lean_free(lean *L) { free(L->block); }

static cg_result lean_write(lean *L, cg_mesh *out, cg_error *err) {
    const cg_mesh *m = L->m;
    lean_compact(L);
    uint32_t nf = L->nt;
    if (!L->na) /* corners were not followed: each names its class's vertex */
        for (uint32_t c = 0; c < 3 * nf; c++) L->tc[c] = L->vorig[L->tri[c]];
    uint32_t *remap = L->key, *owner = L->key + m->nv + 1; /* the sort keys are done with */
    for (uint32_t i = 0; i < m->nv; i++) owner[i] = NONE;
    for (uint32_t c = 0; c < 3 * nf; c++) owner[L->tc[c]] = L->tri[c];
    cg_result r = out_begin(m, owner, remap, nf, out, err);
    if (r) return r;
    uint32_t uo = 0, no = m->uv ? 2 : 0, co = no + (m->nrm ? 3 : 0);
    for (uint32_t i = 0; i < m->nv; i++) {
        uint32_t j = remap[i];
        if (j == NONE) continue;
        const double *p = L->pos + 3 * (size_t)owner[i];
        for (int k = 0; k < 3; k++) out->pos[3 * j + k] = (float)(p[k] + L->center[k]);
        if (!L->na) continue;
        const float *a = L->attr + (size_t)i * L->na;
        if (m->uv) memcpy(out->uv + 2 * (size_t)j, a + uo, 2 * sizeof(float));
        if (m->nrm) {
            double x = a[no], y = a[no + 1], z = a[no + 2], l = sqrt(x * x + y * y + z * z);
            if (l > 0) { x /= l; y /= l; z /= l; }
            out->nrm[3 * j] = (float)x; out->nrm[3 * j + 1] = (float)y; out->nrm[3 * j + 2] = (float)z;
        }
        if (m->col) memcpy(out->col + 4 * (size_t)j, a + co, 4 * sizeof(float));
    }
    for (uint32_t c = 0; c < 3 * nf; c++) out->corners[c] = remap[L->tc[c]];
    for (uint32_t t = 0; t < nf; t++) {
        if (out->group) out->group[t] = m->group[L->tf[t]];
        if (out->material) out->material[t] = m->material[L->tf[t]];
    }
    return simplify_copy_tables(m, out, err);
}

/* ---- the collapses of a pass ------------------------------------------------
 * One walk over the pass's sorted edges collapses the cheap ones whose
 * ends are untouched in this pass.  With two threads each walks the list
 * for the collapses on its side of a plane splitting the vertices in two
 * halves: a collapse whose two ends and all their neighbours lie on its
 * side reads and writes only that side's vertices, triangles and corners,
 * so the threads never touch the same data.  The few edges near the plane
 * are deferred to a serial walk after them, in cost order. */
typedef struct lrun {
    lean *L;
    const uint32_t *list;  /* walk list[from, to), or the candidates [from, to) when NULL */
    uint32_t from, to;
    int side;              /* -1: serial; 0, 1: that side's collapses only, defer the border */
    uint32_t budget;       /* stop once this many faces are gone */
    uint32_t patience;     /* faces to remove before error_goal may stop the walk */
    float error_goal;
    uint32_t removed, done, end; /* end: the candidate the walk stopped at (to when it ran out) */
    double max_cost;
    uint32_t *deferred, ndeferred;
    uint32_t refused;      /* candidates the checks refused (flip, link, limit): they stay cheap */
} lrun;

static void lean_run(lrun *R) {
    lean *L = R->L;
    const uint32_t *key = L->key, *id = L->id, *list = R->list, pass = L->pass;
    fan fans[2];
    enum { AHEAD = 8 }; /* prefetch distance, in candidates */
#define CAND(j) (list ? list[j] : (j))
    /* With a side, skip the other thread's edges by their key alone (bit 0:
     * the side of the first end; bit 1: the collapse may reach across). */
    uint32_t mask = R->side >= 0 ? 1u : 0u, mine = R->side >= 0 ? (uint32_t)R->side : 0u, pmask = 3 * mask;
    for (uint32_t j = R->from; j < R->to && j < R->from + 2 * AHEAD; j++) PREFETCH(&L->tri[id[CAND(j)]]);
    R->end = R->to;
    for (uint32_t j = R->from; j < R->to; j++) {
        uint32_t i = CAND(j);
        float k;
        memcpy(&k, &key[i], sizeof k);
        if (R->removed >= R->budget || (k > R->error_goal && R->removed > R->patience)) { R->end = i; break; }
        if ((key[i] & mask) != mine) continue;
        if (j + 2 * AHEAD < R->to && (key[CAND(j + 2 * AHEAD)] & pmask) == mine)
            PREFETCH(&L->tri[id[CAND(j + 2 * AHEAD)]]);
        if (j + AHEAD < R->to && (key[CAND(j + AHEAD)] & pmask) == mine) {
            uint32_t c = id[CAND(j + AHEAD)], x = L->tri[c], y = L->tri[lnext(c)];
            PREFETCH(&L->stamp[x]);
            PREFETCH(&L->stamp[y]);
            PREFETCH(&L->off[x]);
            PREFETCH(&L->off[y]);
        }
        if (j + AHEAD / 2 < R->to && (key[CAND(j + AHEAD / 2)] & pmask) == mine) {
            /* then the ends' adjacency, unless they are taken */
            uint32_t c = id[CAND(j + AHEAD / 2)], x = L->tri[c], y = L->tri[lnext(c)];
            if (L->stamp[x] != pass && L->stamp[y] != pass) {
                PREFETCH(&L->adj[3 * (size_t)L->off[x]]);
                PREFETCH(&L->adj[3 * (size_t)L->off[y]]);
                PREFETCH(&L->q[x]);
                PREFETCH(&L->q[y]);
                PREFETCH(&L->lock[x]);
                PREFETCH(&L->lock[y]);
            }
        }
        if (R->side >= 0 && (key[i] & 2)) { /* for the serial walk */
            R->deferred[R->ndeferred++] = i;
            continue;
        }
        /* the pass does not rewrite tri: an edge's ends are still there */
        uint32_t a = L->tri[id[i]], b = L->tri[lnext(id[i])];
        if (L->stamp[a] == pass || L->stamp[b] == pass) continue;
        PREFETCH((const char *)&L->q[a] + 64);
        PREFETCH((const char *)&L->q[b] + 64);
        PREFETCH(&L->pos[3 * (size_t)a]);
        PREFETCH(&L->pos[3 * (size_t)b]);
        /* the face the edge was listed from may have changed apex, not ends */
        fan *A = &fans[0], *B = &fans[1];
        if (fan_get(L, a, A) > 64 || fan_get(L, b, B) > 64) { R->refused++; continue; } /* huge valence: leave it */
        for (uint32_t t = 0; t < A->n; t++) PREFETCH(&L->pos[3 * (size_t)A->nx[t]]); /* for the flip tests */
        for (uint32_t t = 0; t < B->n; t++) PREFETCH(&L->pos[3 * (size_t)B->nx[t]]);
        uint32_t c1 = NONE;
        for (uint32_t t = 0; t < A->n && c1 == NONE; t++)
            if (A->nx[t] == b) c1 = A->c[t];
        if (c1 == NONE) continue;
        double p[3], mean;
        uint32_t c2 = NONE;
        for (uint32_t t = 0; t < B->n && c2 == NONE && L->na; t++)
            if (B->nx[t] == a) c2 = B->c[t];
        lean_cost(L, a, b, c1, c2, p, &mean);
        if (mean > L->limit) { R->refused++; continue; }
        amap mp;
        if (!lean_valid(L, a, b, p, &mp, A, B)) {
            uint32_t x = a; a = b; b = x;
            fan *X = A; A = B; B = X;
            if (!lean_valid(L, a, b, p, &mp, A, B)) { R->refused++; continue; }
        }
        uint32_t gone = fan_count(A, b);
        lean_apply(L, a, b, p, &mp, A, B);
        L->stamp[a] = L->stamp[b] = pass;
        R->removed += gone;
        R->done++;
        if (mean > R->max_cost) R->max_cost = mean;
    }
#undef CAND
}

/* The two sides' walks, taken in turn by the threads (as lpar). */
typedef struct lsides {
    lrun *R;
    atomic_uint next;
} lsides;

static void lsides_work(void *arg, unsigned t) {
    (void)t;
    lsides *S = arg;
    for (uint32_t i; (i = atomic_fetch_add(&S->next, 1)) < 2;) lean_run(&S->R[i]);
}

/* Split the vertices in two halves by x (a histogram median), for the
 * two collapse threads. */
static void lean_sides(lean *L) {
    enum { NB = 1024 };
    uint32_t hist[NB] = {0};
    double lo = DBL_MAX, hi = -DBL_MAX;
    for (uint32_t v = 0; v < L->nv; v++) {
        double x = L->pos[3 * (size_t)v];
        if (x < lo) lo = x;
        if (x > hi) hi = x;
    }
    double scale = hi > lo ? NB / (hi - lo) : 0;
    for (uint32_t v = 0; v < L->nv; v++) {
        int k = (int)((L->pos[3 * (size_t)v] - lo) * scale);
        hist[k < 0 ? 0 : k >= NB ? NB - 1 : k]++;
    }
    uint32_t sum = 0, split = 0;
    while (split < NB - 1 && (sum += hist[split]) < L->nv / 2) split++;
    for (uint32_t v = 0; v < L->nv; v++) {
        int k = (int)((L->pos[3 * (size_t)v] - lo) * scale);
        L->side[v] = k > (int)split;
    }
    lean_inner(L);
}

/* Collapse the cheap edges among the pass's n sorted candidates, removing
 * at most goal faces (error_goal: see the caller).  tk, ti (n entries
 * each, free after the sort) hold the threads' deferred lists.  Adds the
 * faces removed to *removed, raises *max_cost; returns the collapses. */
static uint32_t lean_pass(lean *L, uint32_t n, uint32_t goal, float error_goal, uint32_t *tk, uint32_t *ti,
                          uint32_t *removed, double *max_cost, uint32_t *refused) {
    lrun S = {L, NULL, 0, n, -1, goal, goal / 6, error_goal, 0, 0, 0, *max_cost, NULL, 0, 0};
    if (L->threads >= 2 && n >= 50000 && goal >= 64) {
        lrun R[2];
        for (int s = 0; s < 2; s++) {
            R[s] = S;
            R[s].side = s;
            R[s].budget = goal / 2 - 1;
            R[s].patience = goal / 12;
            R[s].deferred = s ? ti : tk;
        }
        lsides sd = {R, 0};
        atomic_init(&sd.next, 0);
        cg_parallel_run(2, lsides_work, &sd);
        /* the deferred edges before the first stop, in cost order */
        uint32_t m = R[0].end < R[1].end ? R[0].end : R[1].end, nd = 0;
        uint32_t *d = tk + R[0].ndeferred; /* merged after list 0 (tk has n entries) */
        for (uint32_t x = 0, y = 0; x < R[0].ndeferred || y < R[1].ndeferred;) {
            uint32_t u = x < R[0].ndeferred ? tk[x] : UINT32_MAX, w = y < R[1].ndeferred ? ti[y] : UINT32_MAX;
            uint32_t i = u < w ? u : w;
            if (u < w) x++; else y++;
            if (i < m) d[nd++] = i;
        }
#ifdef CG_SIMPLIFY_TIMING
        fprintf(stderr, "  threads: done %u+%u, deferred %u+%u (%u before %u)\n", R[0].done, R[1].done,
                R[0].ndeferred, R[1].ndeferred, nd, m);
#endif
        S.removed = R[0].removed + R[1].removed;
        S.done = R[0].done + R[1].done;
        S.refused = R[0].refused + R[1].refused;
        S.max_cost = R[0].max_cost > R[1].max_cost ? R[0].max_cost : R[1].max_cost;
        S.list = d;
        S.to = nd;
        lean_run(&S);
        /* then on from the first stop, serially */
        S.list = NULL;
        S.from = m;
        S.to = n;
    }
    lean_run(&S);
    *removed += S.removed;
    *refused = S.refused;
    if (S.max_cost > *max_cost) *max_cost = S.max_cost;
    return S.done;
}

/* Weld exactly equal positions (as cg_weld_exact) and number the welded
 * vertices in Morton order (7 bits an axis): scanned meshes list theirs
 * in no useful order, and the loops over edges and faces then find a
 * vertex's neighbours' quadrics and positions in nearby cache lines.
 * Equal positions share a cell, so each vertex is compared with the ones
 * before it in its cell's run of the sorted order; the class is named by
 * its first vertex (vorig) and vmap gets every vertex's class.  Returns
 * the class count, or NONE when a cell holds over 256 vertices (a dense
 * cluster in a large box: the caller then hashes).  tmp: 4 * nv0 words. */
static uint32_t lean_weld(lean *L, uint32_t nv0, uint32_t *tmp) {
    uint32_t *key = tmp, *id = tmp + nv0, *cls = id + nv0, *h = cls + nv0;
    const float *pos = L->m->pos;
    double s = L->diag > 0 ? 127.99 / L->diag : 0;
    for (uint32_t v = 0; v < nv0; v++) {
        const float *p = pos + 3 * (size_t)v;
        uint32_t code = 0;
        for (int k = 0; k < 3; k++) { /* |p - center| <= diag / 2 on each axis */
            double x = ((double)p[k] - L->center[k]) * s + 64;
            uint32_t q = x > 0 ? (x < 127 ? (uint32_t)x : 127) : 0;
            q = (q | q << 8) & 0x0000f00fu; /* spread 7 bits to every third */
            q = (q | q << 4) & 0x000c30c3u;
            q = (q | q << 2) & 0x00249249u;
            code |= q << k;
        }
        key[v] = code << 10; /* radix_sort reads bits 10 and up */
        id[v] = v;
    }
    radix_sort(key, id, cls, h, nv0);
    uint32_t nw = 0;
    for (uint32_t i = 0, j; i < nv0; i = j) {
        for (j = i + 1; j < nv0 && key[j] == key[i]; j++) {}
        if (j - i > 256) return NONE;
        for (uint32_t x = i; x < j; x++) { /* a hash of the bits first (-0 as 0, as cg_weld_exact) */
            const float *p = pos + 3 * (size_t)id[x];
            uint32_t b[3];
            for (int k = 0; k < 3; k++) {
                float f = p[k] == 0 ? 0.0f : p[k];
                memcpy(&b[k], &f, 4);
            }
            h[x] = hash32(b[0] ^ hash32(b[1] ^ hash32(b[2])));
        }
        for (uint32_t x = i; x < j; x++) {
            const float *p = pos + 3 * (size_t)id[x];
            uint32_t c = NONE;
            for (uint32_t y = i; y < x && c == NONE && !isnan(p[0]); y++) {
                if (h[y] != h[x]) continue;
                const float *r = pos + 3 * (size_t)id[y];
                if (r[0] == p[0] && r[1] == p[1] && r[2] == p[2]) c = cls[y];
            }
            if (c == NONE) L->vorig[c = nw++] = id[x];
            cls[x] = c;
            L->vmap[id[x]] = c;
        }
    }
    return nw;
}

/* Returns CG_OK with *used = 0 when the mesh is not manifold once welded
 * (the caller then runs the cg_he engine). */
cg_result simplify_lean(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o,
                        cg_simplify_stats *st, int *used, cg_error *err) {
    TSTART;
    lean L;
    memset(&L, 0, sizeof L);
    *used = 0;
    if (m->offsets || m->nf > UINT32_MAX / 6) return CG_OK;
    L.m = m;
    L.threads = o->threads > 0 ? o->threads : 2;
    L.diag = simplify_bbox_diag(m, L.center);
    uint32_t nv0 = m->nv, nf0 = m->nf;
    L.na = (m->uv ? 2 : 0) + (m->nrm ? 3 : 0) + (m->col ? 4 : 0);
    uint32_t *keys = NULL, *remap;
    size_t nscratch = 12 * (size_t)nf0 + 4 > 6 * (size_t)nv0 + 6 ? 12 * (size_t)nf0 + 4 : 6 * (size_t)nv0 + 6;
    /* Twice: once to size the block, once to hand out its pieces. */
    for (int pass = 0; pass < 2; pass++) {
        arena A = {L.block, 0};
        keys = arena_take(&A, nscratch * sizeof *keys);
        L.tri = arena_take(&A, 3 * (size_t)nf0 * sizeof *L.tri);
        L.adj = arena_take(&A, 9 * (size_t)nf0 * sizeof *L.adj);
        L.ccost = arena_take(&A, 3 * (size_t)nf0 * sizeof *L.ccost);
        L.eb = arena_take(&A, 3 * (size_t)nf0);
        L.tf = arena_take(&A, (size_t)nf0 * sizeof *L.tf);
        L.vorig = arena_take(&A, ((size_t)nv0 + 1) * sizeof *L.vorig);
        L.off = arena_take(&A, ((size_t)nv0 + 2) * sizeof *L.off);
        L.remap = arena_take(&A, ((size_t)nv0 + 1) * sizeof *L.remap);
        L.pos = arena_take(&A, 3 * ((size_t)nv0 + 1) * sizeof *L.pos);
        L.q = arena_take(&A, ((size_t)nv0 + 1) * sizeof *L.q);
        L.stamp = arena_take(&A, ((size_t)nv0 + 1) * sizeof *L.stamp);
        L.lock = arena_take(&A, (size_t)nv0 + 1);
        L.side = arena_take(&A, (size_t)nv0 + 1);
        L.inner = arena_take(&A, (size_t)nv0 + 1);
        L.tc = arena_take(&A, 3 * (size_t)nf0 * sizeof *L.tc); /* written last without attributes */
        L.attr = L.na ? arena_take(&A, (size_t)nv0 * L.na * sizeof *L.attr) : NULL;
        if (!pass && !(L.block = cg_alloc_big(A.used))) goto nomem;
    }
    /* The weld's remap and the mesh -> welded map live in the sort keys' space until the first pass. */
    remap = keys;
    L.vmap = keys + nv0 + 1;
    uint32_t nw = lean_weld(&L, nv0, keys + 2 * ((size_t)nv0 + 1));
    if (nw == NONE) { /* a crowded cell: hash instead, in input order */
        cg_weld_exact(m->pos, nv0, remap);
        nw = 0;
        for (uint32_t v = 0; v < nv0; v++) {
            if (remap[v] == v) { L.vorig[nw] = v; L.vmap[v] = nw++; }
            else L.vmap[v] = L.vmap[remap[v]];
        }
    }
    L.nv = nw;
    /* The faces in order of their lowest vertex, for the same reason. */
    uint32_t *fkey = keys + 2 * ((size_t)nv0 + 1), *fid = fkey + nf0, nt = 0, sh = 0;
    while (nw > 1 && ((nw - 1) >> sh) >= (1u << 22)) sh++;
    for (uint32_t f = 0; f < nf0; f++) {
        const uint32_t *fc = m->corners + 3 * (size_t)f;
        uint32_t a = L.vmap[fc[0]], b = L.vmap[fc[1]], c = L.vmap[fc[2]];
        if (a == b || b == c || a == c) continue; /* degenerate: cg_he_build skips it too */
        uint32_t lo = a < b ? (a < c ? a : c) : (b < c ? b : c);
        fkey[nt] = (lo >> sh) << 10;
        fid[nt++] = f;
    }
    radix_sort(fkey, fid, fid + nf0, fid + 2 * (size_t)nf0, nt);
    for (uint32_t i = 0; i < nt; i++) {
        uint32_t f = fid[i];
        const uint32_t *fc = m->corners + 3 * (size_t)f;
        uint32_t *t = L.tri + 3 * (size_t)i, *tc = L.tc + 3 * (size_t)i;
        t[0] = L.vmap[fc[0]]; t[1] = L.vmap[fc[1]]; t[2] = L.vmap[fc[2]];
        /* Without attributes, duplicate positions are not seams: corners
         * name the weld class, filled in when writing. */
        if (L.na) { tc[0] = fc[0]; tc[1] = fc[1]; tc[2] = fc[2]; }
        L.tf[i] = f;
    }
    L.nt = nt;
    L.vmap = NULL;
    memset(L.stamp, 0, ((size_t)nw + 1) * sizeof *L.stamp);
    memset(L.lock, 0, (size_t)nw + 1);
    for (uint32_t v = 0; v < nw; v++) L.remap[v] = v;
    lean_adjacency(&L);
    TMARK("lean_build");
    lpar par;
    lparallel(&L, nw, scan_check, &par);
    int bad = 0;
    for (uint32_t i = 0; i < par.k; i++) bad |= par.res[i];
    if (bad) { /* not manifold: the cg_he engine cuts it */
        lean_free(&L);
        return CG_OK;
    }
    *used = 1;
    TMARK("manifold");
    for (uint32_t v = 0; v < nw; v++) {
        const float *p = m->pos + 3 * (size_t)L.vorig[v];
        for (int k = 0; k < 3; k++) L.pos[3 * (size_t)v + k] = p[k] - L.center[k];
    }
    if (L.na) {
        for (uint32_t i = 0; i < nv0; i++) {
            float *a = L.attr + (size_t)i * L.na;
            if (m->uv) { memcpy(a, m->uv + 2 * (size_t)i, 2 * sizeof(float)); a += 2; }
            if (m->nrm) { memcpy(a, m->nrm + 3 * (size_t)i, 3 * sizeof(float)); a += 3; }
            if (m->col) memcpy(a, m->col + 4 * (size_t)i, 4 * sizeof(float));
        }
    }
    if (o->flags & CG_SIMPLIFY_LOCK_BOUNDARY)
        for (uint32_t c = 0; c < 3 * L.nt; c++)
            if (L.eb[c]) L.lock[L.tri[c]] = L.lock[L.tri[lnext(c)]] = 1;
    collapse_weights(o, L.diag, &L.attr_w2, &L.bnd_w, &L.limit);
    lean_quadrics(&L, sh);
    lean_sides(&L);
    TMARK("quadrics");

    uint32_t nf = L.nt, target = simplify_face_target(o, nf0);
    uint32_t cap = 3 * nf0 + 1, *key = L.key = keys, *id = L.id = keys + cap, *tk = id + cap, *ti = tk + cap;
    double max_cost = 0;
    uint32_t passes = 0, collapses = 0, refused = 0;
    while (nf > target && passes < 200) {
        passes++;
        L.pass = passes;
        if (passes > 1) {
            lean_compact(&L);
            TMARK("compact");
            lean_adjacency(&L);
            TMARK("adjacency");
            lean_inner(&L);
            TMARK("inner");
        }
        uint32_t n = lean_price(&L, tk, ti);
        TMARK("price");
        if (!n) break;
        /* Edges the checks refused last pass are mostly refused again
         * (their price is kept while their ends are untouched): they do
         * not count towards the goal, or near the end every pass would
         * stop at the cheap refused ones after a handful of collapses. */
        uint32_t goal = nf - target, edge_goal = goal / 2 + refused;
        /* Many cheap collapses are blocked by their neighbours' in the
         * same pass, so accept up to 1.5x the cost of the goal-th edge
         * before waiting for the next pass (meshoptimizer's rule). */
        float error_goal = FLT_MAX;
        if (edge_goal < n) memcpy(&error_goal, &key[edge_goal], sizeof error_goal);
        if (error_goal < FLT_MAX / 2) error_goal *= 1.5f;
        uint32_t removed = 0, done = lean_pass(&L, n, goal, error_goal, tk, ti, &removed, &max_cost, &refused);
        nf -= removed;
        collapses += done;
        TMARK("collapse");
        report_progress(o, nf0, nf, target);
        if (!done) break;
    }
    cg_result r = lean_write(&L, out, err);
    TMARK("write_out");
    simplify_collapse_stats(st, out, target, max_cost, L.diag, collapses, passes);
    lean_free(&L);
    return r;
nomem:
    lean_free(&L);
    return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory for %u faces", nf0);
}

cg_result simplify_collapse(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o,
                            cg_simplify_stats *st, cg_error *err) {
    TSTART;
    ctx c;
    memset(&c, 0, sizeof c);
    c.m = m;
    c.threads = o->threads > 0 ? o->threads : 2;
    c.diag = simplify_bbox_diag(m, c.center);
    cg_he_options ho = {.split_nonmanifold = 1};
    cg_result r = cg_he_build(&c.he, m, &ho, NULL, err);
    if (r) return r;
    TMARK("he_build");
    cg_he *he = &c.he;
    uint32_t nv = he->nv;
    c.na = (m->uv ? 2 : 0) + (m->nrm ? 3 : 0) + (m->col ? 4 : 0);
    c.pos = cg_alloc_big((size_t)(3 * (size_t)nv + 1) * sizeof *c.pos);
    c.q = cg_alloc_big((size_t)(nv + 1) * sizeof *c.q);
    c.cattr = cg_alloc_big((size_t)(m->ncorners + 1) * sizeof *c.cattr);
    c.stamp = cg_calloc_big((size_t)nv + 1, sizeof *c.stamp);
    c.lock = cg_calloc_big((size_t)nv + 1, 1);
    c.cost = cg_alloc_big((size_t)(he->ne + 1) * sizeof *c.cost);
    c.attr = c.na ? cg_alloc_big((size_t)m->nv * c.na * sizeof *c.attr + 1) : NULL;
    uint32_t *keys = cg_alloc_big((size_t)(4 * (size_t)he->ne + 4) * sizeof *keys);
    uint32_t *owner = cg_alloc_big((size_t)(m->nv + 1) * sizeof *owner);
    if (!c.pos || !c.q || !c.cattr || !c.stamp || !c.lock || !c.cost || (c.na && !c.attr) || !keys || !owner) {
        free(keys); free(owner); ctx_free(&c);
        return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory for %u vertices", nv);
    }
    for (uint32_t v = 0; v < nv; v++) {
        const float *p = m->pos + 3 * (size_t)he->vertex_origin[v];
        for (int k = 0; k < 3; k++) c.pos[3 * v + k] = p[k] - c.center[k];
    }
    if (c.na) {
        for (uint32_t i = 0; i < m->nv; i++) {
            float *a = c.attr + (size_t)i * c.na;
            if (m->uv) { memcpy(a, m->uv + 2 * (size_t)i, 2 * sizeof(float)); a += 2; }
            if (m->nrm) { memcpy(a, m->nrm + 3 * (size_t)i, 3 * sizeof(float)); a += 3; }
            if (m->col) memcpy(a, m->col + 4 * (size_t)i, 4 * sizeof(float));
        }
    }
    /* Corners name their attribute vertex; without attributes, duplicate
     * positions are not seams, so every corner names its weld class. */
    for (uint32_t i = 0; i < m->nv; i++) owner[i] = NONE;
    for (uint32_t h = 0; h < he->nh; h++) {
        if (he->face[h] == NONE) continue;
        uint32_t v = origin(he, h), a = c.na ? m->corners[he->corner[h]] : he->vertex_origin[v];
        c.cattr[he->corner[h]] = a;
        /* an attribute vertex shared by two he vertices (a non-manifold cut) pins both */
        if (owner[a] == NONE) owner[a] = v;
        else if (owner[a] != v) c.lock[v] = c.lock[owner[a]] = 1;
    }
    free(owner);
    if (o->flags & CG_SIMPLIFY_LOCK_BOUNDARY)
        for (uint32_t v = 0; v < nv; v++)
            if (he->out[v] != NONE && he->face[he->out[v]] == NONE) c.lock[v] = 1;
    collapse_weights(o, c.diag, &c.attr_w2, &c.bnd_w, &c.limit);
    TMARK("setup");
    c.mean_len = mean_normal_len(c.pos, NULL, he->nf, he);
    parallel(&c, nv, quadrics_range);
    TMARK("quadrics");

    uint32_t nf_in = m->nf, nf = he->nf, target = simplify_face_target(o, nf_in);
    uint32_t *key = keys, *id = keys + he->ne + 1, *tk = id + he->ne + 1, *ti = tk + he->ne + 1;
    double max_cost = 0;
    uint32_t passes = 0, collapses = 0;
    while (nf > target && passes < 200) {
        passes++;
        parallel(&c, he->ne, costs_range);
        TMARK("costs");
        uint32_t n = cost_keys(c.cost, he->ne, NULL, key, id);
        if (!n) break;
        radix_sort(key, id, tk, ti, n);
        TMARK("sort");
        uint32_t goal = nf - target, edge_goal = goal / 2, removed = 0, done = 0;
        /* Many cheap collapses are blocked by their neighbours' in the
         * same pass, so accept up to 1.5x the cost of the goal-th edge
         * before waiting for the next pass (meshoptimizer's rule). */
        float error_goal = edge_goal < n ? 1.5f * c.cost[id[edge_goal]] : FLT_MAX;
        for (uint32_t i = 0; i < n && nf > target; i++) {
            uint32_t e = id[i];
            float k = c.cost[e];
            if (k > error_goal && removed > goal / 6) break;
            uint32_t h = 2 * e, a = origin(he, h), b = he->to[h];
            if (c.stamp[a] == passes || c.stamp[b] == passes || he->next[h] == NONE) continue;
            double p[3], mean;
            edge_cost(&c, e, p, &mean);
            if (mean > c.limit) continue;
            amap mp;
            if (!collapse_valid(&c, h, p, &mp)) {
                h ^= 1u;
                if (!collapse_valid(&c, h, p, &mp)) continue;
            }
            uint32_t gone = (he->face[h] != NONE) + (he->face[h ^ 1u] != NONE);
            collapse_apply(&c, h, p, &mp);
            c.stamp[a] = c.stamp[b] = passes;
            nf -= gone;
            removed += gone;
            done++;
            if (mean > max_cost) max_cost = mean;
        }
        collapses += done;
        TMARK("collapse");
        report_progress(o, nf_in, nf, target);
        if (!done) break;
    }
    free(keys);
    r = write_out(&c, out, err);
    TMARK("write_out");
    simplify_collapse_stats(st, out, target, max_cost, c.diag, collapses, passes);
    ctx_free(&c);
    return r;
}
