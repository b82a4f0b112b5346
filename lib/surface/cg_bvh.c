/* cg_bvh.c - AABB tree over triangles: binned SAH build, closest point,
 * ray cast, overlap pairs, culling traversal. */
#include "cg_bvh.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SAH_BINS 16
/* Past this depth splits go to the median, so the depth stays below
 * DEPTH_SAH + 32 and fixed traversal stacks cannot overflow. */
#define DEPTH_SAH 48
#define STACK_MAX 192
/* Below this many triangles a second thread costs more than it saves. */
#define PARALLEL_MIN 20000

/* ---- build ------------------------------------------------------------------ */

/* Build records are partitioned in place, so every pass reads memory in
 * order instead of chasing triangle ids. */
typedef struct prim {
    float mn[3], mx[3], c[3];
    uint32_t id;
} prim;

typedef struct build_ctx {
    prim *p;            /* one per slot, partitioned in place */
    uint32_t leaf_size;
    int median;
} build_ctx;

typedef struct builder {
    const build_ctx *ctx;
    cg_bvh_node *nodes;
    uint32_t n, cap;
    uint32_t depth;
    uint32_t begin, end, base_depth; /* range to build (thread entry) */
    cg_result rc;
} builder;

typedef struct work { uint32_t node, begin, end, depth; } work;

static void range_bounds(const build_ctx *c, uint32_t begin, uint32_t end, float bmin[3],
                         float bmax[3], float cmin[3], float cmax[3]) {
    for (int k = 0; k < 3; k++) {
        bmin[k] = cmin[k] = INFINITY;
        bmax[k] = cmax[k] = -INFINITY;
    }
    for (uint32_t i = begin; i < end; i++) {
        const prim *q = &c->p[i];
        for (int k = 0; k < 3; k++) {
            if (q->mn[k] < bmin[k]) bmin[k] = q->mn[k];
            if (q->mx[k] > bmax[k]) bmax[k] = q->mx[k];
            if (q->c[k] < cmin[k]) cmin[k] = q->c[k];
            if (q->c[k] > cmax[k]) cmax[k] = q->c[k];
        }
    }
}

static float half_area(const float mn[3], const float mx[3]) {
    float dx = mx[0] - mn[0], dy = mx[1] - mn[1], dz = mx[2] - mn[2];
    return dx * dy + dy * dz + dz * dx;
}

/* Quickselect on idx[begin..end) by centroid coordinate axis, so that the
 * element at mid is in place and everything before is <= it. */
static void select_median(const build_ctx *c, uint32_t begin, uint32_t end, uint32_t mid, int axis) {
    prim *p = c->p;
    int64_t lo = begin, hi = (int64_t)end - 1, m = mid;
    while (lo < hi) {
        float pv = p[lo + (hi - lo) / 2].c[axis];
        int64_t i = lo, j = hi;
        while (i <= j) {
            while (p[i].c[axis] < pv) i++;
            while (p[j].c[axis] > pv) j--;
            if (i <= j) {
                prim t = p[i]; p[i] = p[j]; p[j] = t;
                i++;
                j--;
            }
        }
        if (m <= j) hi = j;
        else if (m >= i) lo = i;
        else break;
    }
}

/* Choose where to split [begin, end); returns mid with begin < mid < end. */
static uint32_t split_range(const build_ctx *c, uint32_t begin, uint32_t end, const float cmin[3],
                            const float cmax[3], uint32_t depth) {
    uint32_t n = end - begin;
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (cmax[k] - cmin[k] > cmax[axis] - cmin[axis]) axis = k;
    float ext = cmax[axis] - cmin[axis];
    if (!(ext > 0)) return begin + n / 2; /* coincident centroids: any split will do */
    if (c->median || depth >= DEPTH_SAH) {
        uint32_t mid = begin + n / 2;
        select_median(c, begin, end, mid, axis);
        return mid;
    }
    float best = INFINITY;
    int best_axis = -1, best_bin = 0;
    for (int ax = 0; ax < 3; ax++) {
        float e = cmax[ax] - cmin[ax];
        if (!(e > 0)) continue;
        float scale = (float)SAH_BINS * (1.0f - 1e-6f) / e;
        uint32_t cnt[SAH_BINS] = {0};
        float bmn[SAH_BINS][3], bmx[SAH_BINS][3];
        for (int b = 0; b < SAH_BINS; b++)
            for (int k = 0; k < 3; k++) { bmn[b][k] = INFINITY; bmx[b][k] = -INFINITY; }
        for (uint32_t i = begin; i < end; i++) {
            const prim *q = &c->p[i];
            int b = (int)((q->c[ax] - cmin[ax]) * scale);
            if (b < 0) b = 0;
            if (b >= SAH_BINS) b = SAH_BINS - 1;
            cnt[b]++;
            for (int k = 0; k < 3; k++) {
                if (q->mn[k] < bmn[b][k]) bmn[b][k] = q->mn[k];
                if (q->mx[k] > bmx[b][k]) bmx[b][k] = q->mx[k];
            }
        }
        /* sweep: left[i] = cost of bins 0..i, right side from the end */
        float rarea[SAH_BINS];
        uint32_t rcnt[SAH_BINS];
        float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
        uint32_t acc = 0;
        for (int b = SAH_BINS - 1; b > 0; b--) {
            acc += cnt[b];
            for (int k = 0; k < 3; k++) {
                if (bmn[b][k] < mn[k]) mn[k] = bmn[b][k];
                if (bmx[b][k] > mx[k]) mx[k] = bmx[b][k];
            }
            rcnt[b] = acc;
            rarea[b] = acc ? half_area(mn, mx) : 0;
        }
        for (int k = 0; k < 3; k++) { mn[k] = INFINITY; mx[k] = -INFINITY; }
        acc = 0;
        for (int b = 0; b < SAH_BINS - 1; b++) {
            acc += cnt[b];
            for (int k = 0; k < 3; k++) {
                if (bmn[b][k] < mn[k]) mn[k] = bmn[b][k];
                if (bmx[b][k] > mx[k]) mx[k] = bmx[b][k];
            }
            if (!acc || !rcnt[b + 1]) continue;
            float cost = half_area(mn, mx) * (float)acc + rarea[b + 1] * (float)rcnt[b + 1];
            if (cost < best) { best = cost; best_axis = ax; best_bin = b; }
        }
    }
    if (best_axis < 0) return begin + n / 2;
    float scale = (float)SAH_BINS * (1.0f - 1e-6f) / (cmax[best_axis] - cmin[best_axis]);
    uint32_t i = begin, j = end;
    while (i < j) {
        int b = (int)((c->p[i].c[best_axis] - cmin[best_axis]) * scale);
        if (b <= best_bin) {
            i++;
        } else {
            j--;
            prim t = c->p[i]; c->p[i] = c->p[j]; c->p[j] = t;
        }
    }
    if (i == begin || i == end) return begin + n / 2;
    return i;
}

static int push_node(builder *bd, uint32_t count) {
    if (bd->n + count > bd->cap) {
        uint32_t cap = bd->cap ? bd->cap * 2 : 1024;
        while (cap < bd->n + count) cap *= 2;
        cg_bvh_node *nn = realloc(bd->nodes, (size_t)cap * sizeof *nn);
        if (!nn) return -1;
        bd->nodes = nn;
        bd->cap = cap;
    }
    bd->n += count;
    return 0;
}

/* Build [begin, end) into bd->nodes with its root at local index 0. */
static cg_result build_subtree(builder *bd, uint32_t begin, uint32_t end, uint32_t base_depth) {
    const build_ctx *c = bd->ctx;
    work stack[STACK_MAX];
    int sp = 0;
    if (push_node(bd, 1)) return CG_ERR_NOMEM;
    stack[sp++] = (work){0, begin, end, base_depth + 1};
    while (sp > 0) {
        work w = stack[--sp];
        float cmin[3], cmax[3];
        cg_bvh_node *nd = &bd->nodes[w.node];
        range_bounds(c, w.begin, w.end, nd->min, nd->max, cmin, cmax);
        if (w.depth > bd->depth) bd->depth = w.depth;
        if (w.end - w.begin <= c->leaf_size) {
            nd->first = w.begin;
            nd->count = w.end - w.begin;
            continue;
        }
        uint32_t mid = split_range(c, w.begin, w.end, cmin, cmax, w.depth);
        uint32_t left = bd->n;
        if (push_node(bd, 2)) return CG_ERR_NOMEM;
        nd = &bd->nodes[w.node]; /* realloc may have moved it */
        nd->first = left;
        nd->count = 0;
        if (sp + 2 > STACK_MAX) return CG_ERR_INVALID; /* cannot happen: depth is bounded */
        stack[sp++] = (work){left + 1, mid, w.end, w.depth + 1};
        stack[sp++] = (work){left, w.begin, mid, w.depth + 1};
    }
    return CG_OK;
}

/* Task t of cg_parallel_run: builds the half arg[t] (a builder *[2]). */
static void build_half(void *arg, unsigned t) {
    builder *bd = ((builder **)arg)[t];
    bd->rc = build_subtree(bd, bd->begin, bd->end, bd->base_depth);
}

void cg_bvh_free(cg_bvh *b) {
    if (!b) return;
    free(b->nodes);
    free(b->tri_index);
    free(b->tri_pos);
    free(b->slot_of);
    free(b->face_of);
    memset(b, 0, sizeof *b);
}

static int finite3(const float *p) {
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

cg_result cg_bvh_build(cg_bvh *b, const float *pos, uint32_t nv, const uint32_t *tris,
                       uint32_t ntris, const cg_bvh_options *opt, cg_error *err) {
    memset(b, 0, sizeof *b);
    if (ntris && (!tris || !pos))
        return cg_error_set(err, CG_ERR_INVALID, "bvh: %u triangles but no positions or indices", ntris);
    cg_bvh_options o = opt ? *opt : (cg_bvh_options){0};
    build_ctx c = {0};
    c.leaf_size = o.leaf_size ? o.leaf_size : 4;
    c.median = o.median_split;
    prim *prims = malloc((size_t)(ntris ? ntris : 1) * sizeof *prims);
    b->slot_of = malloc((size_t)(ntris ? ntris : 1) * sizeof(uint32_t));
    b->tri_index = malloc((size_t)(ntris ? ntris : 1) * sizeof(uint32_t));
    if (!prims || !b->slot_of || !b->tri_index) {
        free(prims);
        cg_bvh_free(b);
        return cg_error_set(err, CG_ERR_NOMEM, "bvh: out of memory for %u triangles", ntris);
    }
    b->ntris = ntris;
    /* boxes and centroids of the usable triangles */
    uint32_t ns = 0;
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *v = tris + 3 * (size_t)t;
        b->slot_of[t] = UINT32_MAX;
        if (v[0] >= nv || v[1] >= nv || v[2] >= nv) continue;
        const float *p0 = pos + 3 * (size_t)v[0], *p1 = pos + 3 * (size_t)v[1], *p2 = pos + 3 * (size_t)v[2];
        if (!finite3(p0) || !finite3(p1) || !finite3(p2)) continue;
        prim *q = &prims[ns++];
        for (int k = 0; k < 3; k++) {
            q->mn[k] = fminf(p0[k], fminf(p1[k], p2[k]));
            q->mx[k] = fmaxf(p0[k], fmaxf(p1[k], p2[k]));
            q->c[k] = 0.5f * (q->mn[k] + q->mx[k]);
        }
        q->id = t;
    }
    b->nslots = ns;
    c.p = prims;
    cg_result rc = CG_OK;
    if (ns == 0) {
        b->nnodes = 0;
    } else {
        int threads = o.threads ? o.threads : 2;
        builder top = {.ctx = &c};
        if (threads < 2 || ns < PARALLEL_MIN) {
            rc = build_subtree(&top, 0, ns, 0);
            b->nodes = top.nodes;
            b->nnodes = top.n;
            b->depth = top.depth;
        } else {
            /* split the root here, build the halves on two threads, then
             * splice: root, left root, right root, left rest, right rest */
            cg_bvh_node root;
            float cmin[3], cmax[3];
            range_bounds(&c, 0, ns, root.min, root.max, cmin, cmax);
            uint32_t mid = split_range(&c, 0, ns, cmin, cmax, 1);
            builder L = {.ctx = &c, .begin = 0, .end = mid, .base_depth = 1};
            builder R = {.ctx = &c, .begin = mid, .end = ns, .base_depth = 1};
            builder *halves[2] = {&L, &R};
            cg_parallel_run(2, build_half, halves);
            rc = L.rc != CG_OK ? L.rc : R.rc;
            if (rc == CG_OK) {
                uint32_t total = 1 + L.n + R.n;
                b->nodes = malloc((size_t)total * sizeof *b->nodes);
                if (!b->nodes) {
                    rc = CG_ERR_NOMEM;
                } else {
                    root.first = 1;
                    root.count = 0;
                    b->nodes[0] = root;
                    for (uint32_t i = 0; i < L.n; i++) {
                        cg_bvh_node nd = L.nodes[i];
                        if (nd.count == 0) nd.first += 2;
                        b->nodes[i == 0 ? 1 : i + 2] = nd;
                    }
                    for (uint32_t i = 0; i < R.n; i++) {
                        cg_bvh_node nd = R.nodes[i];
                        if (nd.count == 0) nd.first += L.n + 1;
                        b->nodes[i == 0 ? 2 : i + L.n + 1] = nd;
                    }
                    b->nnodes = total;
                    b->depth = L.depth > R.depth ? L.depth : R.depth;
                }
            }
            free(L.nodes);
            free(R.nodes);
        }
    }
    for (uint32_t i = 0; i < ns; i++) b->tri_index[i] = prims[i].id;
    free(prims);
    if (rc == CG_OK) {
        b->tri_pos = malloc((size_t)(ns ? ns : 1) * 9 * sizeof(float));
        if (!b->tri_pos) rc = CG_ERR_NOMEM;
    }
    if (rc != CG_OK) {
        cg_bvh_free(b);
        return cg_error_set(err, rc, rc == CG_ERR_NOMEM ? "bvh: out of memory building the tree of %u triangles"
                                                        : "bvh: tree of %u triangles too deep", ntris);
    }
    for (uint32_t s = 0; s < ns; s++) {
        uint32_t t = b->tri_index[s];
        b->slot_of[t] = s;
        for (int j = 0; j < 3; j++)
            memcpy(b->tri_pos + 9 * (size_t)s + 3 * j, pos + 3 * (size_t)tris[3 * (size_t)t + j], 3 * sizeof(float));
    }
    return CG_OK;
}

cg_result cg_bvh_build_mesh(cg_bvh *b, const cg_mesh *m, const cg_bvh_options *opt, cg_error *err) {
    memset(b, 0, sizeof *b);
    uint32_t *tris, *face_of, nt;
    cg_result rc = cg_mesh_triangle_list(m, &tris, &face_of, &nt, err);
    if (rc != CG_OK) return rc;
    rc = cg_bvh_build(b, m->pos, m->nv, tris, nt, opt, err);
    free(tris);
    if (rc != CG_OK) {
        free(face_of);
        return rc;
    }
    b->face_of = face_of;
    return CG_OK;
}

/* ---- closest point ------------------------------------------------------------ */

static inline double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double closest_segment(const double p[3], const double a[3], const double b[3], double out[3],
                              double *tpar) {
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double l = dot3(ab, ab), t = l > 0 ? dot3(ap, ab) / l : 0;
    if (t < 0) t = 0;
    if (t > 1) t = 1;
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        out[k] = a[k] + t * ab[k];
        double d = p[k] - out[k];
        d2 += d * d;
    }
    *tpar = t;
    return d2;
}

static double finish(const double p[3], const double a[3], const double ab[3], const double ac[3],
                     double v, double w, double out[3], double bary[3]) {
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        out[k] = a[k] + v * ab[k] + w * ac[k];
        double d = p[k] - out[k];
        d2 += d * d;
    }
    bary[0] = 1 - v - w;
    bary[1] = v;
    bary[2] = w;
    return d2;
}

double cg_closest_point_triangle(const double p[3], const double a[3], const double b[3],
                                 const double c[3], double out[3], double bary[3]) {
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0) return finish(p, a, ab, ac, 0, 0, out, bary);
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3) return finish(p, a, ab, ac, 1, 0, out, bary);
    double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6) return finish(p, a, ab, ac, 0, 1, out, bary);
    double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    double den = va + vb + vc;
    if (!(den > 0)) {
        /* degenerate (collinear or coincident corners): nearest of the edges */
        double q[3], t, best;
        int which = 0;
        best = closest_segment(p, a, b, out, &t);
        double tb = t;
        double d = closest_segment(p, b, c, q, &t);
        if (d < best) { best = d; which = 1; tb = t; memcpy(out, q, sizeof q); }
        d = closest_segment(p, c, a, q, &t);
        if (d < best) { best = d; which = 2; tb = t; memcpy(out, q, sizeof q); }
        bary[0] = bary[1] = bary[2] = 0;
        bary[which] = 1 - tb;
        bary[(which + 1) % 3] = tb;
        return best;
    }
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return finish(p, a, ab, ac, d1 / (d1 - d3), 0, out, bary);
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return finish(p, a, ab, ac, 0, d2 / (d2 - d6), out, bary);
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return finish(p, a, ab, ac, 1 - w, w, out, bary);
    }
    return finish(p, a, ab, ac, vb / den, vc / den, out, bary);
}

static inline double box_dist2(const cg_bvh_node *n, const double p[3]) {
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        double d = 0;
        if (p[k] < n->min[k]) d = n->min[k] - p[k];
        else if (p[k] > n->max[k]) d = p[k] - n->max[k];
        d2 += d * d;
    }
    return d2;
}

typedef struct best_pt {
    double d2;
    uint32_t slot;
    double pt[3], bary[3];
} best_pt;

static inline void test_slot(const cg_bvh *b, uint32_t s, const double p[3], best_pt *best) {
    const float *tp = b->tri_pos + 9 * (size_t)s;
    double a[3] = {tp[0], tp[1], tp[2]}, bb[3] = {tp[3], tp[4], tp[5]}, c[3] = {tp[6], tp[7], tp[8]};
    double q[3], w[3];
    double d2 = cg_closest_point_triangle(p, a, bb, c, q, w);
    if (d2 < best->d2) {
        best->d2 = d2;
        best->slot = s;
        memcpy(best->pt, q, sizeof q);
        memcpy(best->bary, w, sizeof w);
    }
}

int cg_bvh_closest_point_hint(const cg_bvh *b, const float pf[3], double max_dist, uint32_t hint,
                              cg_bvh_hit *hit) {
    if (!b->nnodes) return 0;
    double p[3] = {pf[0], pf[1], pf[2]};
    best_pt best = {.d2 = max_dist * max_dist, .slot = UINT32_MAX};
    if (!(max_dist < INFINITY)) best.d2 = INFINITY;
    if (hint < b->ntris && b->slot_of[hint] != UINT32_MAX) test_slot(b, b->slot_of[hint], p, &best);
    struct { uint32_t node; double d2; } stack[STACK_MAX];
    int sp = 0;
    double d0 = box_dist2(&b->nodes[0], p);
    if (d0 <= best.d2) {
        stack[0].node = 0;
        stack[0].d2 = d0;
        sp = 1;
    }
    while (sp > 0) {
        sp--;
        if (stack[sp].d2 > best.d2) continue;
        const cg_bvh_node *n = &b->nodes[stack[sp].node];
        if (n->count) {
            for (uint32_t s = n->first; s < n->first + n->count; s++) test_slot(b, s, p, &best);
            continue;
        }
        uint32_t l = n->first, r = l + 1;
        double dl = box_dist2(&b->nodes[l], p), dr = box_dist2(&b->nodes[r], p);
        if (dl > dr) {
            uint32_t t = l; l = r; r = t;
            double td = dl; dl = dr; dr = td;
        }
        /* farther first, so the nearer child is popped next */
        if (dr <= best.d2) { stack[sp].node = r; stack[sp].d2 = dr; sp++; }
        if (dl <= best.d2) { stack[sp].node = l; stack[sp].d2 = dl; sp++; }
    }
    if (best.slot == UINT32_MAX) return 0;
    uint32_t t = b->tri_index[best.slot];
    hit->tri = t;
    hit->face = b->face_of ? b->face_of[t] : t;
    for (int k = 0; k < 3; k++) {
        hit->point[k] = (float)best.pt[k];
        hit->bary[k] = (float)best.bary[k];
    }
    hit->dist2 = best.d2;
    hit->t = sqrt(best.d2);
    return 1;
}

int cg_bvh_closest_point(const cg_bvh *b, const float p[3], double max_dist, cg_bvh_hit *hit) {
    return cg_bvh_closest_point_hint(b, p, max_dist, UINT32_MAX, hit);
}

/* ---- ray cast -------------------------------------------------------------------- */

/* Slab test; returns the entry parameter or INFINITY when the box is missed
 * within [tmin, tmax]. */
static inline double ray_box(const cg_bvh_node *n, const double o[3], const double inv[3], double tmin,
                             double tmax) {
    for (int k = 0; k < 3; k++) {
        double t0 = (n->min[k] - o[k]) * inv[k], t1 = (n->max[k] - o[k]) * inv[k];
        if (t0 > t1) { double t = t0; t0 = t1; t1 = t; }
        if (t0 > tmin) tmin = t0;
        if (t1 < tmax) tmax = t1;  /* NaN (0 * inf on a slab plane) keeps the old value */
        if (tmin > tmax) return INFINITY;
    }
    return tmin;
}

/* Moeller-Trumbore, both sides. */
static int ray_tri(const float *tp, const double o[3], const double d[3], double tmin, double tmax,
                   double *t_out, double *u_out, double *v_out) {
    double a[3] = {tp[0], tp[1], tp[2]};
    double e1[3] = {tp[3] - a[0], tp[4] - a[1], tp[5] - a[2]};
    double e2[3] = {tp[6] - a[0], tp[7] - a[1], tp[8] - a[2]};
    double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    double det = dot3(e1, pv);
    if (det == 0 || !isfinite(det)) return 0;
    double inv = 1.0 / det;
    double s[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    double u = dot3(s, pv) * inv;
    if (u < 0 || u > 1) return 0;
    double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
    double v = dot3(d, q) * inv;
    if (v < 0 || u + v > 1) return 0;
    double t = dot3(e2, q) * inv;
    if (t < tmin || t > tmax) return 0;
    *t_out = t;
    *u_out = u;
    *v_out = v;
    return 1;
}

int cg_bvh_raycast(const cg_bvh *b, const float org[3], const float dir[3], double tmin,
                   double tmax, int mode, cg_bvh_hit *hit) {
    if (!b->nnodes) return 0;
    double o[3] = {org[0], org[1], org[2]}, d[3] = {dir[0], dir[1], dir[2]}, inv[3];
    for (int k = 0; k < 3; k++) inv[k] = 1.0 / d[k]; /* +-inf for axis-parallel rays */
    double best_t = tmax, bu = 0, bv = 0;
    uint32_t best_slot = UINT32_MAX;
    struct { uint32_t node; double t; } stack[STACK_MAX];
    int sp = 0;
    double t0 = ray_box(&b->nodes[0], o, inv, tmin, best_t);
    if (t0 < INFINITY) { stack[0].node = 0; stack[0].t = t0; sp = 1; }
    while (sp > 0) {
        sp--;
        if (stack[sp].t > best_t) continue;
        const cg_bvh_node *n = &b->nodes[stack[sp].node];
        if (n->count) {
            for (uint32_t s = n->first; s < n->first + n->count; s++) {
                double t, u, v;
                if (ray_tri(b->tri_pos + 9 * (size_t)s, o, d, tmin, best_t, &t, &u, &v)) {
                    best_t = t; bu = u; bv = v; best_slot = s;
                    if (mode == CG_RAY_ANY) { sp = 0; break; }
                }
            }
            continue;
        }
        uint32_t l = n->first, r = l + 1;
        double tl = ray_box(&b->nodes[l], o, inv, tmin, best_t), tr = ray_box(&b->nodes[r], o, inv, tmin, best_t);
        if (tl > tr) {
            uint32_t x = l; l = r; r = x;
            double tx = tl; tl = tr; tr = tx;
        }
        if (tr < INFINITY) { stack[sp].node = r; stack[sp].t = tr; sp++; }
        if (tl < INFINITY) { stack[sp].node = l; stack[sp].t = tl; sp++; }
    }
    if (best_slot == UINT32_MAX) return 0;
    uint32_t t = b->tri_index[best_slot];
    hit->tri = t;
    hit->face = b->face_of ? b->face_of[t] : t;
    hit->t = best_t;
    hit->bary[0] = (float)(1 - bu - bv);
    hit->bary[1] = (float)bu;
    hit->bary[2] = (float)bv;
    for (int k = 0; k < 3; k++) hit->point[k] = (float)(o[k] + best_t * d[k]);
    hit->dist2 = 0;
    return 1;
}

/* Hits of the whole ray org + t dir, t > 0 (no nearest-first pruning). */
static uint32_t ray_crossings(const cg_bvh *b, const double o[3], const double d[3]) {
    double inv[3];
    for (int k = 0; k < 3; k++) inv[k] = 1.0 / d[k];
    uint32_t stack[STACK_MAX], n = 0;
    int sp = 0;
    if (ray_box(&b->nodes[0], o, inv, 0, INFINITY) < INFINITY) stack[sp++] = 0;
    while (sp > 0) {
        const cg_bvh_node *nd = &b->nodes[stack[--sp]];
        if (nd->count) {
            for (uint32_t s = nd->first; s < nd->first + nd->count; s++) {
                double t, u, v;
                n += (uint32_t)ray_tri(b->tri_pos + 9 * (size_t)s, o, d, 0, INFINITY, &t, &u, &v);
            }
            continue;
        }
        for (uint32_t c = nd->first; c < nd->first + 2; c++)
            if (ray_box(&b->nodes[c], o, inv, 0, INFINITY) < INFINITY && sp < STACK_MAX) stack[sp++] = c;
    }
    return n;
}

int cg_bvh_inside(const cg_bvh *b, const float p[3]) {
    /* skew directions: a ray through an edge or a vertex (counted twice)
     * or grazing a face would be wrong, and three rarely all are */
    static const double dirs[3][3] = {{0.5773, 0.5774, 0.5773}, {-0.6124, 0.3536, 0.7071}, {0.2673, -0.8018, 0.5345}};
    if (!b->nnodes) return 0;
    double o[3] = {p[0], p[1], p[2]};
    int odd = 0;
    for (int r = 0; r < 3; r++) odd += (int)(ray_crossings(b, o, dirs[r]) & 1u);
    return odd >= 2;
}

int cg_bvh_box_overlaps(const cg_bvh *b, const float min[3], const float max[3]) {
    if (!b->nnodes) return 0;
    uint32_t stack[STACK_MAX];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const cg_bvh_node *n = &b->nodes[stack[--sp]];
        if (n->min[0] > max[0] || n->max[0] < min[0] || n->min[1] > max[1] || n->max[1] < min[1] ||
            n->min[2] > max[2] || n->max[2] < min[2])
            continue;
        if (!n->count) {
            if (sp + 2 > STACK_MAX) return 1; /* cannot happen (depth is bounded); conservative */
            stack[sp++] = n->first;
            stack[sp++] = n->first + 1;
            continue;
        }
        for (uint32_t s = n->first; s < n->first + n->count; s++) {
            const float *t = b->tri_pos + 9 * (size_t)s;
            int hit = 1;
            for (int k = 0; k < 3 && hit; k++) {
                float lo = fminf(t[k], fminf(t[3 + k], t[6 + k])), hi = fmaxf(t[k], fmaxf(t[3 + k], t[6 + k]));
                hit = lo <= max[k] && hi >= min[k];
            }
            if (hit) return 1;
        }
    }
    return 0;
}

/* ---- overlap pairs ------------------------------------------------------------------ */

static inline int boxes_overlap(const float *amin, const float *amax, const float *bmin,
                                const float *bmax, float eps) {
    return amin[0] - eps <= bmax[0] && bmin[0] - eps <= amax[0] && amin[1] - eps <= bmax[1] &&
           bmin[1] - eps <= amax[1] && amin[2] - eps <= bmax[2] && bmin[2] - eps <= amax[2];
}

static void tri_box(const float *tp, float mn[3], float mx[3]) {
    for (int k = 0; k < 3; k++) {
        mn[k] = fminf(tp[k], fminf(tp[3 + k], tp[6 + k]));
        mx[k] = fmaxf(tp[k], fmaxf(tp[3 + k], tp[6 + k]));
    }
}

cg_result cg_bvh_overlap_pairs(const cg_bvh *a, const cg_bvh *b, float eps, cg_bvh_pair_fn fn,
                               void *user, uint64_t *npairs, cg_error *err) {
    int self = !b || b == a;
    if (!b) b = a;
    uint64_t count = 0;
    if (npairs) *npairs = 0;
    if (!a->nnodes || !b->nnodes) return CG_OK;
    size_t cap = 256, sp = 0;
    uint32_t *stack = malloc(cap * 2 * sizeof *stack);
    if (!stack) return cg_error_set(err, CG_ERR_NOMEM, "bvh: out of memory for the overlap stack");
    stack[sp * 2] = 0;
    stack[sp * 2 + 1] = 0;
    sp++;
    int stop = 0;
    cg_result rc = CG_OK;
    while (sp > 0 && !stop) {
        sp--;
        uint32_t ia = stack[sp * 2], ib = stack[sp * 2 + 1];
        const cg_bvh_node *na = &a->nodes[ia], *nb = &b->nodes[ib];
        uint32_t push[3][2];
        int np = 0;
        if (self && ia == ib) {
            if (na->count) {
                for (uint32_t s = na->first; s < na->first + na->count && !stop; s++) {
                    float mn[3], mx[3];
                    tri_box(a->tri_pos + 9 * (size_t)s, mn, mx);
                    for (uint32_t u = s + 1; u < na->first + na->count; u++) {
                        float mn2[3], mx2[3];
                        tri_box(a->tri_pos + 9 * (size_t)u, mn2, mx2);
                        if (!boxes_overlap(mn, mx, mn2, mx2, eps)) continue;
                        uint32_t x = a->tri_index[s], y = a->tri_index[u];
                        count++;
                        if (fn && fn(x < y ? x : y, x < y ? y : x, user)) { stop = 1; break; }
                    }
                }
                continue;
            }
            uint32_t l = na->first;
            push[np][0] = l; push[np][1] = l; np++;
            push[np][0] = l + 1; push[np][1] = l + 1; np++;
            push[np][0] = l; push[np][1] = l + 1; np++;
        } else {
            if (!boxes_overlap(na->min, na->max, nb->min, nb->max, eps)) continue;
            if (na->count && nb->count) {
                for (uint32_t s = na->first; s < na->first + na->count && !stop; s++) {
                    float mn[3], mx[3];
                    tri_box(a->tri_pos + 9 * (size_t)s, mn, mx);
                    for (uint32_t u = nb->first; u < nb->first + nb->count; u++) {
                        float mn2[3], mx2[3];
                        tri_box(b->tri_pos + 9 * (size_t)u, mn2, mx2);
                        if (!boxes_overlap(mn, mx, mn2, mx2, eps)) continue;
                        uint32_t x = a->tri_index[s], y = b->tri_index[u];
                        if (self && x > y) { uint32_t t = x; x = y; y = t; }
                        count++;
                        if (fn && fn(x, y, user)) { stop = 1; break; }
                    }
                }
                continue;
            }
            /* descend the larger box (or the only inner node) */
            int split_a = !na->count && (nb->count || half_area(na->min, na->max) >= half_area(nb->min, nb->max));
            if (split_a) {
                push[np][0] = na->first; push[np][1] = ib; np++;
                push[np][0] = na->first + 1; push[np][1] = ib; np++;
            } else {
                push[np][0] = ia; push[np][1] = nb->first; np++;
                push[np][0] = ia; push[np][1] = nb->first + 1; np++;
            }
        }
        if (sp + (size_t)np > cap) {
            uint32_t *ns = realloc(stack, cap * 4 * sizeof *stack);
            if (!ns) {
                rc = cg_error_set(err, CG_ERR_NOMEM, "bvh: out of memory for the overlap stack");
                break;
            }
            stack = ns;
            cap *= 2;
        }
        for (int k = 0; k < np; k++) {
            stack[sp * 2] = push[k][0];
            stack[sp * 2 + 1] = push[k][1];
            sp++;
        }
    }
    free(stack);
    if (npairs) *npairs = count;
    return rc;
}

/* ---- culling ---------------------------------------------------------------------------- */

void cg_bvh_traverse(const cg_bvh *b, cg_bvh_test_fn test, cg_bvh_leaf_fn leaf, void *user) {
    if (!b->nnodes) return;
    struct { uint32_t node; int in; } stack[STACK_MAX];
    int sp = 0;
    stack[sp].node = 0;
    stack[sp].in = test == NULL;
    sp++;
    while (sp > 0) {
        sp--;
        const cg_bvh_node *n = &b->nodes[stack[sp].node];
        int in = stack[sp].in;
        if (!in) {
            int r = test(n->min, n->max, user);
            if (r == CG_CULL_OUT) continue;
            in = r == CG_CULL_IN;
        }
        if (n->count) {
            if (leaf) leaf(b->tri_index + n->first, n->count, user);
            continue;
        }
        stack[sp].node = n->first + 1; stack[sp].in = in; sp++;
        stack[sp].node = n->first; stack[sp].in = in; sp++;
    }
}

int cg_bvh_frustum_test(const float min[3], const float max[3], void *frustum) {
    const cg_bvh_frustum *f = frustum;
    int result = CG_CULL_IN;
    for (int i = 0; i < f->nplanes; i++) {
        const float *pl = f->planes[i];
        /* the box corner farthest along the normal, and the nearest */
        float px = pl[0] >= 0 ? max[0] : min[0], nx = pl[0] >= 0 ? min[0] : max[0];
        float py = pl[1] >= 0 ? max[1] : min[1], ny = pl[1] >= 0 ? min[1] : max[1];
        float pz = pl[2] >= 0 ? max[2] : min[2], nz = pl[2] >= 0 ? min[2] : max[2];
        if (pl[0] * px + pl[1] * py + pl[2] * pz + pl[3] < 0) return CG_CULL_OUT;
        if (pl[0] * nx + pl[1] * ny + pl[2] * nz + pl[3] < 0) result = CG_CULL_PARTIAL;
    }
    return result;
}
