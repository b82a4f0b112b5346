/* cg_sdf_mesh.c - mesh -> signed distance band (see cg_sdf_mesh.h).
 *
 * Steps: triangles into index space; the net boundary and its caps; bin
 * triangles (mesh and caps) to leaves; per leaf in parallel: distances,
 * crossing marks and local regions; regions joined across leaves; one
 * winding number per region; the sign of every voxel; flood fill. */
#include "cg_sdf_mesh.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"
#include "cg_parallel.h"
#include "cg_uf.h"
#include "cg_winding.h"

/* Leaf coordinates (index / 8) are packed 21 bits each into a key, so
 * voxel indices stay within +-2^23 (8.4 million voxels from the origin). */
#define KEY_BITS 21
#define KEY_HALF (1 << (KEY_BITS - 1))
#define INDEX_LIMIT ((double)KEY_HALF * 8 - 64)

/* A triangle in index space; float, as the voxel values (and OpenVDB):
 * half the memory traffic of double for the same distances. */
typedef struct tri3 { float p[3][3]; } tri3;

typedef struct sdf_job {
    const cg_sdf_mesh_options *o;
    double band;            /* voxels */
    cg_volume *v;
    /* triangles in index space: mesh first (nsurf), caps after */
    tri3 *tri;
    uint32_t nsurf, ntri;
    const uint8_t *hole;    /* per cap: its loop is a hole's rim (the cap takes part in distances) */
    /* per leaf: triangle list (offsets nleaves + 1) */
    uint32_t *off, *list;
    /* per leaf: 3 x 512 crossing bits; labels; local region counts */
    uint64_t (*cut)[3][8];
    uint16_t *label;        /* nleaves * 512, 0xffff = inactive */
    uint32_t *nlocal;
    float *d2;              /* nleaves * 512 squared distances (voxels^2) */
    const cg_bvh *bvh;      /* dense and wide bands: closest points */
    int dense;
    atomic_uint next;
    unsigned threads;
} sdf_job;

/* ---- small helpers -------------------------------------------------------- */

static uint64_t leaf_key(int32_t lx, int32_t ly, int32_t lz) {
    return ((uint64_t)(uint32_t)(lx + KEY_HALF) << (2 * KEY_BITS)) |
           ((uint64_t)(uint32_t)(ly + KEY_HALF) << KEY_BITS) | (uint64_t)(uint32_t)(lz + KEY_HALF);
}

/* Open-addressed map from leaf key to leaf number. */
typedef struct keymap { uint64_t *key; uint32_t *val; uint32_t cap, n; } keymap;

static uint32_t km_hash(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return (uint32_t)k;
}

/* Grows the map to at least want buckets (a power of two), rehashing. */
static int km_resize(keymap *m, uint32_t want) {
    uint32_t cap = m->cap ? m->cap : 1024;
    while (cap < want) cap *= 2;
    uint64_t *key = cg_alloc_big((size_t)cap * sizeof *key);
    uint32_t *val = cg_alloc_big((size_t)cap * sizeof *val);
    if (!key || !val) return free(key), free(val), 0;
    memset(val, 0xff, (size_t)cap * sizeof *val);
    for (uint32_t i = 0; i < m->cap; i++) {
        if (m->val[i] == UINT32_MAX) continue;
        uint32_t b = km_hash(m->key[i]) & (cap - 1);
        while (val[b] != UINT32_MAX) b = (b + 1) & (cap - 1);
        key[b] = m->key[i];
        val[b] = m->val[i];
    }
    free(m->key);
    free(m->val);
    m->key = key, m->val = val, m->cap = cap;
    return 1;
}

/* The leaf number of k, added (as m->n) when absent and add is set;
 * UINT32_MAX when absent (or out of memory: *oom set). */
static uint32_t km_get(keymap *m, uint64_t k, int add, int *oom) {
    if (add && (uint64_t)(m->n + 1) * 2 > m->cap && !km_resize(m, m->cap * 2)) {
        *oom = 1;
        return UINT32_MAX;
    }
    if (!m->cap) return UINT32_MAX;
    uint32_t b = km_hash(k) & (m->cap - 1);
    while (m->val[b] != UINT32_MAX) {
        if (m->key[b] == k) return m->val[b];
        b = (b + 1) & (m->cap - 1);
    }
    if (!add) return UINT32_MAX;
    m->key[b] = k;
    m->val[b] = m->n;
    return m->n++;
}

static void km_free(keymap *m) {
    free(m->key);
    free(m->val);
    memset(m, 0, sizeof *m);
}

typedef struct pairs { uint32_t *leaf, *tri; size_t n, cap; } pairs;

static int pairs_push(pairs *p, uint32_t leaf, uint32_t tri) {
    if (p->n == p->cap) {
        size_t cap = p->cap ? p->cap * 2 : (size_t)1 << 18;
        uint32_t *a = realloc(p->leaf, cap * sizeof *a);
        if (!a) return 0;
        p->leaf = a;
        uint32_t *b = realloc(p->tri, cap * sizeof *b);
        if (!b) return 0;
        p->tri = b;
        p->cap = cap;
    }
    p->leaf[p->n] = leaf;
    p->tri[p->n++] = tri;
    return 1;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void tri_normal(const tri3 *t, double n[3]) {
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) e1[k] = t->p[1][k] - t->p[0][k], e2[k] = t->p[2][k] - t->p[0][k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

/* Calls back every leaf whose voxels may lie within r (voxels) of
 * triangle t: the leaves of its box grown by r, less those whose centre is
 * farther than r + the leaf's half-diagonal from the triangle's plane. */
typedef int (*leaf_fn)(void *u, int32_t lx, int32_t ly, int32_t lz);
static int for_leaves(const tri3 *t, double r, leaf_fn fn, void *u) {
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = fmin(t->p[0][k], fmin(t->p[1][k], t->p[2][k])) - r;
        hi[k] = fmax(t->p[0][k], fmax(t->p[1][k], t->p[2][k])) + r;
    }
    int32_t l0[3], l1[3];
    for (int k = 0; k < 3; k++) {
        l0[k] = (int32_t)floor(ceil(lo[k]) / 8.0);
        l1[k] = (int32_t)floor(floor(hi[k]) / 8.0);
    }
    double n[3];
    tri_normal(t, n);
    double nl = sqrt(dot3(n, n));
    int plane = nl > 0;
    if (plane) n[0] /= nl, n[1] /= nl, n[2] /= nl;
    double reach = r + 3.5 * sqrt(3.0);
    /* and those farther than r from the triangle's bounding sphere: a
     * voxel within r of the triangle is within R + r of its centre */
    double cen[3], R2 = 0;
    for (int k = 0; k < 3; k++) cen[k] = 0.5 * (lo[k] + hi[k]);
    for (int i = 0; i < 3; i++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) d2 += (t->p[i][k] - cen[k]) * (t->p[i][k] - cen[k]);
        if (d2 > R2) R2 = d2;
    }
    double ball = sqrt(R2) + r, ball2 = ball * ball;
    for (int32_t x = l0[0]; x <= l1[0]; x++)
        for (int32_t y = l0[1]; y <= l1[1]; y++)
            for (int32_t z = l0[2]; z <= l1[2]; z++) {
                int32_t q[3] = {x, y, z};
                double e2 = 0;
                for (int k = 0; k < 3; k++) {
                    double a = q[k] * 8.0 - cen[k], b = cen[k] - (q[k] * 8.0 + 7);
                    double e = a > 0 ? a : b > 0 ? b : 0;
                    e2 += e * e;
                }
                if (e2 > ball2) continue;
                if (plane) {
                    double c[3] = {x * 8.0 + 3.5 - t->p[0][0], y * 8.0 + 3.5 - t->p[0][1], z * 8.0 + 3.5 - t->p[0][2]};
                    if (fabs(dot3(c, n)) > reach) continue;
                }
                if (!fn(u, x, y, z)) return 0;
            }
    return 1;
}

/* ---- the boundary and its caps ---------------------------------------------- */

/* Caps of the net boundary of triangles tris (welded vertex ids remap) as
 * fans from each loop's centroid, appended to *caps (index-space
 * triangles).  Returns 0 on out of memory. */
static int make_caps(const double *X, uint32_t nv, const uint32_t *tris, uint32_t nt, const uint32_t *remap,
                     tri3 **caps, uint8_t **holes, uint32_t *ncaps, cg_sdf_mesh_info *info) {
    *caps = NULL;
    *holes = NULL;
    *ncaps = 0;
    /* The directed edges by origin vertex (compressed rows: a vertex has
     * about six), then for each edge a -> b the net count uses(a -> b) -
     * uses(b -> a), read from the two short rows: cache-friendly where a
     * hash of all edges is not. */
    uint32_t *start = cg_calloc_big((size_t)nv + 2, sizeof *start);
    uint32_t *dst = cg_alloc_big(((size_t)nt * 3 + 1) * sizeof *dst);
    if (!start || !dst) return free(start), free(dst), 0;
    for (uint32_t t = 0; t < nt; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = remap[tris[3 * t + e]], b = remap[tris[3 * t + (e + 1) % 3]];
            if (a != b) start[a + 2]++;
        }
    for (uint32_t v = 0; v < nv; v++) start[v + 2] += start[v + 1];
    for (uint32_t t = 0; t < nt; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = remap[tris[3 * t + e]], b = remap[tris[3 * t + (e + 1) % 3]];
            if (a != b) dst[start[a + 1]++] = b;
        }
    /* start[v] .. start[v + 1] is now v's row */
    uint32_t nb = 0, cap = 0, *from = NULL, *to = NULL;
    uint8_t *simple = NULL; /* the edge bounds one face: a hole's edge, not a fin's or a flip's */
    for (uint32_t a = 0; a < nv; a++)
        for (uint32_t i = start[a]; i < start[a + 1]; i++) {
            uint32_t b = dst[i], seen = 0, m_ab = 0, m_ba = 0;
            for (uint32_t k = start[a]; k < i && !seen; k++) seen = dst[k] == b;
            if (seen) continue; /* each distinct a -> b once */
            for (uint32_t k = i; k < start[a + 1]; k++) m_ab += dst[k] == b;
            for (uint32_t k = start[b]; k < start[b + 1]; k++) m_ba += dst[k] == a;
            for (uint32_t c = m_ba; c < m_ab; c++) {
                if (nb == cap) {
                    cap = cap ? cap * 2 : 256;
                    uint32_t *f = realloc(from, (size_t)cap * sizeof *f);
                    if (f) from = f;
                    uint32_t *g = f ? realloc(to, (size_t)cap * sizeof *g) : NULL;
                    if (g) to = g;
                    uint8_t *h = g ? realloc(simple, cap) : NULL;
                    if (h) simple = h;
                    if (!f || !g || !h) return free(start), free(dst), free(from), free(to), free(simple), 0;
                }
                simple[nb] = m_ab == 1 && m_ba == 0;
                from[nb] = a, to[nb++] = b;
            }
        }
    free(start), free(dst);
    info->boundary_edges = nb;
    if (!nb) return 1;
    uint8_t *hole = malloc((size_t)nb);
    if (!hole) return free(from), free(to), free(simple), 0;
    int oom = 0;

    /* out-edges per vertex: sort edge ids by from (counting sort over the
     * distinct vertices, renumbered) */
    uint32_t *order = malloc((size_t)nb * sizeof *order), *used = calloc(nb, sizeof *used);
    keymap vm = {0};
    uint32_t *vid = malloc((size_t)nb * sizeof *vid);
    if (!order || !used || !vid) goto fail;
    for (uint32_t e = 0; e < nb; e++) {
        vid[e] = km_get(&vm, from[e], 1, &oom);
        if (oom) goto fail;
    }
    uint32_t nvb = vm.n;
    uint32_t *cursor = NULL;
    start = calloc((size_t)nvb + 1, sizeof *start);
    if (!start) goto fail;
    for (uint32_t e = 0; e < nb; e++) start[vid[e] + 1]++;
    for (uint32_t i = 0; i < nvb; i++) start[i + 1] += start[i];
    cursor = malloc(((size_t)nvb + 1) * sizeof *cursor);
    if (!cursor) {
        free(start);
        goto fail;
    }
    memcpy(cursor, start, ((size_t)nvb + 1) * sizeof *cursor);
    for (uint32_t e = 0; e < nb; e++) order[cursor[vid[e]]++] = e;
    memcpy(cursor, start, ((size_t)nvb + 1) * sizeof *cursor); /* next unused out-edge per vertex */
    tri3 *out = malloc((size_t)nb * sizeof *out);
    uint32_t *loop = malloc((size_t)nb * sizeof *loop);
    if (!out || !loop) {
        free(out), free(loop), free(start), free(cursor);
        goto fail;
    }
    uint32_t nout = 0;
    for (uint32_t e0 = 0; e0 < nb; e0++) {
        if (used[e0]) continue;
        /* walk from e0 until back at its start vertex (in = out at every
         * vertex of a boundary chain, so the walk cannot get stuck) */
        uint32_t n = 0, e = e0, v0 = from[e0];
        for (;;) {
            used[e] = 1;
            loop[n++] = e;
            uint32_t v = to[e];
            if (v == v0) break;
            uint32_t w = km_get(&vm, v, 0, &oom), next = UINT32_MAX;
            if (w == UINT32_MAX) break; /* cannot happen for a chain; stop the loop open */
            while (cursor[w] < start[w + 1]) {
                uint32_t c = order[cursor[w]++];
                if (!used[c]) {
                    next = c;
                    break;
                }
            }
            if (next == UINT32_MAX) break;
            e = next;
        }
        if (n < 2) continue;
        double c[3] = {0, 0, 0};
        for (uint32_t i = 0; i < n; i++)
            for (int k = 0; k < 3; k++) c[k] += X[3 * (size_t)from[loop[i]] + k];
        for (int k = 0; k < 3; k++) c[k] /= n;
        /* fan (c, to, from): its boundary is the loop reversed, so that
         * mesh + caps is closed */
        int is_hole = 1;
        for (uint32_t i = 0; i < n; i++) is_hole &= simple[loop[i]];
        for (uint32_t i = 0; i < n; i++) {
            hole[nout] = (uint8_t)is_hole;
            tri3 *t = &out[nout++];
            for (int k = 0; k < 3; k++) {
                t->p[0][k] = (float)c[k];
                t->p[1][k] = (float)X[3 * (size_t)to[loop[i]] + k];
                t->p[2][k] = (float)X[3 * (size_t)from[loop[i]] + k];
            }
        }
        info->loops++;
    }
    free(loop), free(start), free(cursor), free(order), free(used), free(vid), free(from), free(to), free(simple);
    km_free(&vm);
    *caps = out;
    *holes = hole;
    *ncaps = nout;
    return 1;
fail:
    free(order), free(used), free(vid), free(from), free(to), free(simple), free(hole);
    km_free(&vm);
    return 0;
}

/* ---- per-leaf work ------------------------------------------------------------ */

/* One z-row of the distance kernel: the constants of a triangle and a row
 * (x, y), so that each lane only adds its z terms. */
typedef struct row_consts {
    float q0[3], q1[3], oz[3];   /* x - v_i.x, y - v_i.y, v_i.z */
    float s[3], ms[3];           /* edge-plane value at z = 0 and its slope */
    float t[3];                  /* edge parameter at z = 0 (times |e|^2) */
    float e[3][3], inv[3];
    float h, hz;                 /* plane distance at z = 0 and its slope */
    int face;
    float r2;
    float cx, cy2, cz, R;        /* bounding sphere: centre z, (x, y) part of |p - c|^2, radius */
} row_consts;

#if defined(__SSE2__)
#include <emmintrin.h>
/* Four lanes z = z0 .. z0 + 3 with SSE2 (every amd64 has it). */
static inline __m128 row4(const row_consts *c, __m128 z) {
    __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    __m128 best = _mm_set1_ps(3.4e38f);
    __m128 inside = c->face ? _mm_castsi128_ps(_mm_set1_epi32(-1)) : zero;
    for (int i = 0; i < 3; i++) {
        __m128 sv = _mm_add_ps(_mm_set1_ps(c->s[i]), _mm_mul_ps(_mm_set1_ps(c->ms[i]), z));
        inside = _mm_and_ps(inside, _mm_cmpge_ps(sv, zero));
        __m128 tt = _mm_mul_ps(_mm_add_ps(_mm_set1_ps(c->t[i]), _mm_mul_ps(_mm_set1_ps(c->e[i][2]), z)),
                               _mm_set1_ps(c->inv[i]));
        tt = _mm_min_ps(_mm_max_ps(tt, zero), one);
        __m128 w0 = _mm_sub_ps(_mm_set1_ps(c->q0[i]), _mm_mul_ps(tt, _mm_set1_ps(c->e[i][0])));
        __m128 w1 = _mm_sub_ps(_mm_set1_ps(c->q1[i]), _mm_mul_ps(tt, _mm_set1_ps(c->e[i][1])));
        __m128 w2 = _mm_sub_ps(_mm_sub_ps(z, _mm_set1_ps(c->oz[i])), _mm_mul_ps(tt, _mm_set1_ps(c->e[i][2])));
        __m128 dd = _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, w0), _mm_mul_ps(w1, w1)), _mm_mul_ps(w2, w2));
        best = _mm_min_ps(best, dd);
    }
    __m128 h = _mm_add_ps(_mm_set1_ps(c->h), _mm_mul_ps(_mm_set1_ps(c->hz), z));
    h = _mm_mul_ps(h, h);
    return _mm_or_ps(_mm_and_ps(inside, h), _mm_andnot_ps(inside, best));
}

static void splat_row(const row_consts *c, float *row) {
    /* a row whose voxels all have a nearer triangle than this one's
     * bounding sphere can offer is skipped: on fine meshes most are */
    __m128 cur0 = _mm_loadu_ps(row), cur1 = _mm_loadu_ps(row + 4);
    __m128 z0 = _mm_setr_ps(0, 1, 2, 3), z1 = _mm_setr_ps(4, 5, 6, 7);
    __m128 cz = _mm_set1_ps(c->cz), cy2 = _mm_set1_ps(c->cy2), R = _mm_set1_ps(c->R);
    __m128 dz0 = _mm_sub_ps(z0, cz), dz1 = _mm_sub_ps(z1, cz);
    __m128 lb0 = _mm_sub_ps(_mm_sqrt_ps(_mm_add_ps(cy2, _mm_mul_ps(dz0, dz0))), R);
    __m128 lb1 = _mm_sub_ps(_mm_sqrt_ps(_mm_add_ps(cy2, _mm_mul_ps(dz1, dz1))), R);
    __m128 need0 = _mm_cmplt_ps(_mm_mul_ps(lb0, _mm_max_ps(lb0, _mm_setzero_ps())), cur0);
    __m128 need1 = _mm_cmplt_ps(_mm_mul_ps(lb1, _mm_max_ps(lb1, _mm_setzero_ps())), cur1);
    if (!_mm_movemask_ps(_mm_or_ps(need0, need1))) return;
    __m128 r2 = _mm_set1_ps(c->r2);
    __m128 lo = row4(c, z0), hi = row4(c, z1);
    _mm_storeu_ps(row, _mm_min_ps(cur0, _mm_min_ps(lo, r2)));
    _mm_storeu_ps(row + 4, _mm_min_ps(cur1, _mm_min_ps(hi, r2)));
}
#else
static void splat_row(const row_consts *c, float *row) {
    for (int z = 0; z < 8; z++) {
        float best = 3.4e38f;
        int inside = c->face;
        for (int i = 0; i < 3; i++) {
            inside &= c->s[i] + c->ms[i] * z >= 0;
            float tt = (c->t[i] + c->e[i][2] * z) * c->inv[i];
            tt = tt < 0 ? 0 : tt > 1 ? 1 : tt;
            float w0 = c->q0[i] - tt * c->e[i][0], w1 = c->q1[i] - tt * c->e[i][1];
            float w2 = z - c->oz[i] - tt * c->e[i][2];
            float dd = w0 * w0 + w1 * w1 + w2 * w2;
            best = dd < best ? dd : best;
        }
        float h = c->h + c->hz * z;
        float dd = inside ? h * h : best;
        dd = dd < c->r2 ? dd : c->r2;
        if (dd < row[z]) row[z] = dd;
    }
}
#endif

/* Squared distances from the voxels of a leaf (local coordinates, origin
 * org) to triangle t, minimised into d2.  Rows along z that meet the ball
 * of radius r around the triangle are evaluated whole (8 voxels, branch
 * free, so the compiler vectorises them); a voxel evaluated needlessly
 * gets its exact distance to one more triangle, which a minimum absorbs.
 * The distance: to the plane inside the triangle's prism (the three edge
 * planes), else to the nearest of the three edges. */
static void splat_triangle(const tri3 *t, const int32_t org[3], double r, float *d2) {
    float a[3], b[3], c[3];
    for (int k = 0; k < 3; k++)
        a[k] = (float)(t->p[0][k] - org[k]), b[k] = (float)(t->p[1][k] - org[k]), c[k] = (float)(t->p[2][k] - org[k]);
    /* the ball: box centre and the farthest corner from it, grown by r */
    float cen[3], R2 = 0;
    int lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        float mn = fminf(a[k], fminf(b[k], c[k])), mx = fmaxf(a[k], fmaxf(b[k], c[k]));
        cen[k] = 0.5f * (mn + mx);
        lo[k] = mn - r < 0 ? 0 : (int)ceilf(mn - (float)r);
        hi[k] = mx + r > 7 ? 7 : (int)floorf(mx + (float)r);
        if (lo[k] > hi[k]) return;
    }
    const float *v3[3] = {a, b, c};
    for (int i = 0; i < 3; i++) {
        float d = 0;
        for (int k = 0; k < 3; k++) d += (v3[i][k] - cen[k]) * (v3[i][k] - cen[k]);
        if (d > R2) R2 = d;
    }
    float reach = sqrtf(R2) + (float)r, reach2 = reach * reach;
    /* edges e_i from v_i to v_{i+1}, their 1/|e|^2, the normal, and the
     * inward edge normals m_i = n x e_i */
    float e[3][3], inv[3], n[3], m[3][3];
    for (int i = 0; i < 3; i++) {
        const float *p0 = v3[i], *p1 = v3[(i + 1) % 3];
        for (int k = 0; k < 3; k++) e[i][k] = p1[k] - p0[k];
        float l2 = e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2];
        inv[i] = l2 > 0 ? 1.0f / l2 : 0.0f;
    }
    n[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
    n[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
    n[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
    float nl2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    float lmax = fmaxf(1.0f / (inv[0] > 0 ? inv[0] : 1e30f), 1.0f / (inv[1] > 0 ? inv[1] : 1e30f));
    /* a sliver (area tiny beside its edges) is its edges: no face region */
    int face = nl2 > 1e-12f * lmax * lmax;
    float nin = face ? 1.0f / sqrtf(nl2) : 0.0f;
    for (int i = 0; i < 3; i++) {
        m[i][0] = n[1] * e[i][2] - n[2] * e[i][1];
        m[i][1] = n[2] * e[i][0] - n[0] * e[i][2];
        m[i][2] = n[0] * e[i][1] - n[1] * e[i][0];
    }
    float r2 = (float)(r * r);
    for (int x = lo[0]; x <= hi[0]; x++)
        for (int y = lo[1]; y <= hi[1]; y++) {
            float dx = x - cen[0], dy = y - cen[1];
            float rest = reach2 - dx * dx - dy * dy;
            if (rest < 0) continue;
            float hz = sqrtf(rest);
            if (cen[2] + hz < lo[2] || cen[2] - hz > hi[2]) continue;
            /* per row: everything but the z terms is a constant */
            row_consts rc;
            for (int i = 0; i < 3; i++) {
                const float *o = v3[i];
                rc.q0[i] = x - o[0], rc.q1[i] = y - o[1], rc.oz[i] = o[2];
                rc.s[i] = m[i][0] * rc.q0[i] + m[i][1] * rc.q1[i] - m[i][2] * o[2];
                rc.ms[i] = m[i][2];
                rc.t[i] = rc.q0[i] * e[i][0] + rc.q1[i] * e[i][1] - o[2] * e[i][2];
                for (int k = 0; k < 3; k++) rc.e[i][k] = e[i][k];
                rc.inv[i] = inv[i];
            }
            rc.h = ((x - a[0]) * n[0] + (y - a[1]) * n[1] - a[2] * n[2]) * nin;
            rc.hz = n[2] * nin;
            rc.face = face;
            rc.r2 = r2;
            rc.cz = cen[2], rc.cy2 = dx * dx + dy * dy, rc.R = sqrtf(R2);
            splat_row(&rc, d2 + CG_VOL_OFFSET(x, y, 0));
        }
}

/* Marks the grid segments between 6-neighbour voxel centres of the leaf
 * (those starting in it) that triangle t meets: for each axis, the lines
 * of voxel centres along it through the triangle, with a tolerance so that
 * a line through a shared edge or vertex counts for both triangles. */
static void cut_triangle(const tri3 *t, const int32_t org[3], uint64_t cut[3][8]) {
    double p[3][3];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) p[i][k] = t->p[i][k] - org[k];
    for (int ax = 0; ax < 3; ax++) {
        int u = (ax + 1) % 3, w = (ax + 2) % 3;
        double area = (p[1][u] - p[0][u]) * (p[2][w] - p[0][w]) - (p[1][w] - p[0][w]) * (p[2][u] - p[0][u]);
        if (fabs(area) < 1e-14) continue; /* parallel to the lines: its neighbours cut them */
        double s = area > 0 ? 1 : -1, tol = 1e-9 * fabs(area);
        double umin = fmin(p[0][u], fmin(p[1][u], p[2][u])), umax = fmax(p[0][u], fmax(p[1][u], p[2][u]));
        double wmin = fmin(p[0][w], fmin(p[1][w], p[2][w])), wmax = fmax(p[0][w], fmax(p[1][w], p[2][w]));
        int u0 = (int)fmax(0, ceil(umin - 1e-9)), u1 = (int)fmin(7, floor(umax + 1e-9));
        int w0 = (int)fmax(0, ceil(wmin - 1e-9)), w1 = (int)fmin(7, floor(wmax + 1e-9));
        for (int qu = u0; qu <= u1; qu++)
            for (int qw = w0; qw <= w1; qw++) {
                double e[3];
                for (int i = 0; i < 3; i++) {
                    const double *A = p[(i + 1) % 3], *B = p[(i + 2) % 3];
                    e[i] = s * ((B[u] - A[u]) * (qw - A[w]) - (B[w] - A[w]) * (qu - A[u]));
                }
                if (e[0] < -tol || e[1] < -tol || e[2] < -tol) continue;
                double h = (e[0] * p[0][ax] + e[1] * p[1][ax] + e[2] * p[2][ax]) / (e[0] + e[1] + e[2]);
                double f = floor(h);
                int c0 = (int)f;
                int lo = c0, hi = c0;
                if (h - f < 1e-9) lo = c0 - 1;      /* through a voxel centre: both sides */
                if (f + 1 - h < 1e-9) hi = c0 + 1;
                for (int c = lo; c <= hi; c++) {
                    if (c < 0 || c > 7) continue;
                    int xyz[3];
                    xyz[ax] = c, xyz[u] = qu, xyz[w] = qw;
                    unsigned o = CG_VOL_OFFSET(xyz[0], xyz[1], xyz[2]);
                    cut[ax][o >> 6] |= (uint64_t)1 << (o & 63);
                }
            }
    }
}

static int bit(const uint64_t m[8], unsigned o) { return (int)((m[o >> 6] >> (o & 63)) & 1u); }

/* Regions of the leaf's active voxels, 6-connected through unmarked
 * segments: labels 0 .. n-1 (0xffff inactive); returns n. */
static uint32_t label_leaf(const cg_vol_leaf *l, const uint64_t cut[3][8], uint16_t *label) {
    uint16_t queue[CG_VOL_LEAF_VOXELS];
    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) label[o] = 0xffff;
    uint32_t n = 0;
    static const unsigned stride[3] = {64, 8, 1};
    for (unsigned s = 0; s < CG_VOL_LEAF_VOXELS; s++) {
        if (label[s] != 0xffff || !cg_vol_leaf_is_active(l, s)) continue;
        unsigned qh = 0, qt = 0;
        label[s] = (uint16_t)n;
        queue[qt++] = (uint16_t)s;
        while (qh < qt) {
            unsigned o = queue[qh++];
            unsigned c[3] = {o >> 6, (o >> 3) & 7, o & 7};
            for (int ax = 0; ax < 3; ax++) {
                if (c[ax] < 7 && !bit(cut[ax], o)) {
                    unsigned q = o + stride[ax];
                    if (label[q] == 0xffff && cg_vol_leaf_is_active(l, q)) label[q] = (uint16_t)n, queue[qt++] = (uint16_t)q;
                }
                if (c[ax] > 0 && !bit(cut[ax], o - stride[ax])) {
                    unsigned q = o - stride[ax];
                    if (label[q] == 0xffff && cg_vol_leaf_is_active(l, q)) label[q] = (uint16_t)n, queue[qt++] = (uint16_t)q;
                }
            }
        }
        n++;
    }
    return n;
}

static void leaf_task(void *ctx, unsigned t) {
    (void)t;
    sdf_job *j = ctx;
    double r2 = j->band * j->band;
    for (;;) {
        uint32_t li = atomic_fetch_add(&j->next, 1);
        if (li >= j->v->nleaves) break;
        cg_vol_leaf *l = j->v->leaves[li];
        float *d2 = j->d2 + (size_t)li * CG_VOL_LEAF_VOXELS;
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) d2[o] = (float)r2;
        uint64_t (*cut)[8] = j->cut[li];
        memset(cut, 0, sizeof j->cut[li]);
        if (j->bvh) {
            /* dense or a wide band: every voxel's closest point, coherent
             * along rows (a wide band prunes the search at its width) */
            uint32_t hint = UINT32_MAX;
            double reach = j->dense ? INFINITY : j->band;
            for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
                float p[3] = {(float)(l->origin[0] + (int)(o >> 6)), (float)(l->origin[1] + (int)((o >> 3) & 7)),
                              (float)(l->origin[2] + (int)(o & 7))};
                cg_bvh_hit hit;
                if (cg_bvh_closest_point_hint(j->bvh, p, reach, hint, &hit)) {
                    d2[o] = hit.dist2 < r2 || j->dense ? (float)hit.dist2 : (float)r2;
                    hint = hit.tri;
                } else {
                    d2[o] = (float)r2;
                }
            }
        }
        for (uint32_t s = j->off[li]; s < j->off[li + 1]; s++) {
            uint32_t ti = j->list[s];
            if (!j->bvh && (ti < j->nsurf || j->hole[ti - j->nsurf])) splat_triangle(&j->tri[ti], l->origin, j->band, d2);
            if (!j->o->unsigned_distance) cut_triangle(&j->tri[ti], l->origin, cut);
        }
        float vox = (float)j->v->voxel, bg = j->v->background;
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
            int on = j->dense ? 1 : d2[o] < (float)r2;
            cg_vol_leaf_set_active(l, o, on);
            l->v[o] = on ? sqrtf(d2[o]) * vox : bg;
        }
        if (!j->o->unsigned_distance) j->nlocal[li] = label_leaf(l, (const uint64_t(*)[8])cut, j->label + (size_t)li * 512);
    }
}

/* ---- signs ----------------------------------------------------------------------- */

/* The mesh's winding number for the few points that need it (a sample
 * per region, the centres of empty 64^3 blocks), on the leaves the band
 * already made instead of a tree of its own: each triangle belongs to the
 * leaf of its centroid, each leaf keeps its triangles' area vector, centre
 * and radius (Barill et al.'s dipole at the leaf level), and a query takes
 * the dipole of every leaf farther than beta radii, the triangles of the
 * rest.  Building it is one pass over the triangles. */
typedef struct homes {
    uint32_t n;            /* leaves */
    uint32_t *start, *tri; /* triangles of leaf i: tri[start[i] .. start[i + 1]) */
    double *dip;           /* per leaf: area vector (3), centre (3), radius */
    double beta2;
} homes;

static void homes_free(homes *h) {
    free(h->start), free(h->tri), free(h->dip);
    memset(h, 0, sizeof *h);
}

static uint32_t home_of(const cg_volume *v, const tri3 *t) {
    int32_t q[3];
    for (int k = 0; k < 3; k++) q[k] = (int32_t)floor((t->p[0][k] + t->p[1][k] + t->p[2][k]) / 3.0 + 0.5);
    const cg_vol_leaf *l = cg_volume_find_leaf(v, q[0], q[1], q[2]);
    return l ? l->index : 0; /* the centroid's voxel is in the band, so its leaf exists */
}

static int homes_build(homes *h, const cg_volume *v, const tri3 *tri, uint32_t n, double beta) {
    memset(h, 0, sizeof *h);
    h->n = v->nleaves;
    h->beta2 = (beta > 0 ? beta : 3) * (beta > 0 ? beta : 3);
    h->start = calloc((size_t)h->n + 2, sizeof *h->start);
    h->tri = cg_alloc_big(((size_t)n + 1) * sizeof *h->tri);
    h->dip = calloc((size_t)h->n * 7 + 1, sizeof *h->dip);
    uint32_t *home = cg_alloc_big(((size_t)n + 1) * sizeof *home);
    if (!h->start || !h->tri || !h->dip || !home) return free(home), homes_free(h), 0;
    double *area = calloc((size_t)h->n + 1, sizeof *area);
    if (!area) return free(home), homes_free(h), 0;
    for (uint32_t t = 0; t < n; t++) {
        uint32_t L = home[t] = home_of(v, &tri[t]);
        h->start[L + 2]++;
        double n3[3];
        tri_normal(&tri[t], n3);
        double ar = 0.5 * sqrt(dot3(n3, n3));
        double *d = h->dip + 7 * (size_t)L;
        for (int k = 0; k < 3; k++) {
            d[k] += 0.5 * n3[k];
            d[3 + k] += ar * (tri[t].p[0][k] + tri[t].p[1][k] + tri[t].p[2][k]) / 3.0;
        }
        area[L] += ar;
    }
    for (uint32_t L = 0; L < h->n; L++) {
        double *d = h->dip + 7 * (size_t)L;
        const cg_vol_leaf *l = v->leaves[L];
        for (int k = 0; k < 3; k++) d[3 + k] = area[L] > 0 ? d[3 + k] / area[L] : l->origin[k] + 3.5;
        h->start[L + 2] += h->start[L + 1];
    }
    free(area);
    for (uint32_t t = 0; t < n; t++) {
        uint32_t L = home[t];
        h->tri[h->start[L + 1]++] = t;
        double *d = h->dip + 7 * (size_t)L;
        for (int c = 0; c < 3; c++) {
            double e = 0;
            for (int k = 0; k < 3; k++) e += (tri[t].p[c][k] - d[3 + k]) * (tri[t].p[c][k] - d[3 + k]);
            if (e > d[6] * d[6]) d[6] = sqrt(e);
        }
    }
    free(home);
    return 1;
}

static double homes_winding(const homes *h, const tri3 *tri, const double p[3]) {
    double sum = 0;
    for (uint32_t L = 0; L < h->n; L++) {
        const double *d = h->dip + 7 * (size_t)L;
        double q[3] = {d[3] - p[0], d[4] - p[1], d[5] - p[2]};
        double d2 = dot3(q, q);
        if (d2 > h->beta2 * d[6] * d[6]) {
            sum += (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / (d2 * sqrt(d2));
            continue;
        }
        for (uint32_t i = h->start[L]; i < h->start[L + 1]; i++) {
            const tri3 *t = &tri[h->tri[i]];
            double a[3] = {t->p[0][0], t->p[0][1], t->p[0][2]}, b[3] = {t->p[1][0], t->p[1][1], t->p[1][2]},
                   c[3] = {t->p[2][0], t->p[2][1], t->p[2][2]};
            sum += cg_solid_angle(p, a, b, c);
        }
    }
    return sum / (4.0 * M_PI);
}

typedef struct sign_job {
    sdf_job *j;
    const homes *surf;               /* the mesh */
    const cg_winding *caps;          /* NULL when closed */
    const uint32_t *base;            /* first global region of each leaf */
    uint32_t *uf;                    /* flattened: region -> root */
    uint32_t nregions;
    const uint32_t *sample;          /* root region -> leaf * 512 + offset, UINT32_MAX none */
    int32_t *k;                      /* root region -> integer winding number */
    double *err;                     /* root region -> |w - k| at the sample */
    uint64_t ambiguous[CG_PARALLEL_MAX], overlap[CG_PARALLEL_MAX];
} sign_job;

static void voxel_point(const cg_vol_leaf *l, unsigned o, double p[3]) {
    p[0] = l->origin[0] + (double)(o >> 6);
    p[1] = l->origin[1] + (double)((o >> 3) & 7);
    p[2] = l->origin[2] + (double)(o & 7);
}

static void region_task(void *ctx, unsigned t, size_t b, size_t e) {
    (void)t;
    sign_job *s = ctx;
    for (size_t r = b; r < e; r++) {
        uint32_t smp = s->sample[r];
        if (smp == UINT32_MAX) continue;
        const cg_vol_leaf *l = s->j->v->leaves[smp / 512];
        double p[3];
        voxel_point(l, smp % 512, p);
        double w = homes_winding(s->surf, s->j->tri, p) + (s->caps ? cg_winding_number(s->caps, p) : 0);
        double k = floor(w + 0.5);
        s->k[r] = (int32_t)k;
        s->err[r] = fabs(w - k);
    }
}

static void sign_task(void *ctx, unsigned t, size_t b, size_t e) {
    sign_job *s = ctx;
    uint64_t amb = 0, ovl = 0;
    for (size_t li = b; li < e; li++) {
        cg_vol_leaf *l = s->j->v->leaves[li];
        const uint16_t *lab = s->j->label + li * 512;
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
            if (lab[o] == 0xffff) continue;
            uint32_t root = s->uf[s->base[li] + lab[o]];
            double w = s->k[root];
            if (s->caps) {
                double p[3];
                voxel_point(l, o, p);
                w -= cg_winding_number(s->caps, p);
            }
            if (w > 0.25 && w < 0.75) amb++;
            if (w > 1.5 || w < -0.5) ovl++;
            if (w > 0.5) l->v[o] = -l->v[o];
        }
    }
    s->ambiguous[t] = amb;
    s->overlap[t] = ovl;
}

/* Signs every active voxel (steps 2 and 3 of the header). */
static cg_result sign_band(sdf_job *j, cg_sdf_mesh_info *info, cg_error *err) {
    cg_volume *v = j->v;
    cg_result rc = CG_OK;
    homes surf = {0};
    cg_winding caps = {0};
    int have_caps = j->ntri > j->nsurf;
    uint32_t *base = malloc(((size_t)v->nleaves + 1) * sizeof *base);
    uint32_t *uf = NULL, *sample = NULL;
    int32_t *k = NULL;
    double *rerr = NULL;
    float *cap_pos = NULL;
    uint32_t *cap_tris = NULL;
    if (!base) goto oom;
    base[0] = 0;
    for (uint32_t li = 0; li < v->nleaves; li++) base[li + 1] = base[li] + j->nlocal[li];
    uint32_t nreg = base[v->nleaves];
    uf = malloc(((size_t)nreg + 1) * sizeof *uf);
    if (!uf) goto oom;
    cg_uf_init(uf, nreg);
    /* join regions across leaf faces: the segment from a leaf's last layer
     * to the next leaf's first belongs to the lower leaf's marks */
    for (uint32_t li = 0; li < v->nleaves; li++) {
        const cg_vol_leaf *l = v->leaves[li];
        const uint16_t *la = j->label + (size_t)li * 512;
        for (int ax = 0; ax < 3; ax++) {
            int32_t q[3] = {l->origin[0], l->origin[1], l->origin[2]};
            q[ax] += 8;
            const cg_vol_leaf *m = cg_volume_find_leaf(v, q[0], q[1], q[2]);
            if (!m) continue;
            const uint16_t *lb = j->label + (size_t)m->index * 512;
            for (int a = 0; a < 8; a++)
                for (int b = 0; b < 8; b++) {
                    int c0[3], c1[3];
                    c0[ax] = 7, c1[ax] = 0;
                    c0[(ax + 1) % 3] = c1[(ax + 1) % 3] = a;
                    c0[(ax + 2) % 3] = c1[(ax + 2) % 3] = b;
                    unsigned o0 = CG_VOL_OFFSET(c0[0], c0[1], c0[2]), o1 = CG_VOL_OFFSET(c1[0], c1[1], c1[2]);
                    if (la[o0] == 0xffff || lb[o1] == 0xffff || bit(j->cut[li][ax], o0)) continue;
                    cg_uf_union(uf, base[li] + la[o0], base[m->index] + lb[o1]);
                }
        }
    }
    for (uint32_t r = 0; r < nreg; r++) uf[r] = cg_uf_find(uf, r);
    /* each region's sample: its voxel farthest from the surface */
    sample = malloc(((size_t)nreg + 1) * sizeof *sample);
    float *best = malloc(((size_t)nreg + 1) * sizeof *best);
    k = calloc((size_t)nreg + 1, sizeof *k);
    rerr = calloc((size_t)nreg + 1, sizeof *rerr);
    if (!sample || !best || !k || !rerr) {
        free(best);
        goto oom;
    }
    for (uint32_t r = 0; r < nreg; r++) sample[r] = UINT32_MAX, best[r] = -1;
    for (uint32_t li = 0; li < v->nleaves; li++) {
        const uint16_t *la = j->label + (size_t)li * 512;
        const float *d2 = j->d2 + (size_t)li * 512;
        for (unsigned o = 0; o < 512; o++) {
            if (la[o] == 0xffff) continue;
            uint32_t root = uf[base[li] + la[o]];
            if (d2[o] > best[root]) best[root] = d2[o], sample[root] = li * 512 + o;
        }
    }
    free(best);
    for (uint32_t r = 0; r < nreg; r++) info->regions += uf[r] == r;
    if (!homes_build(&surf, v, j->tri, j->nsurf, j->o->beta)) goto oom;
    if (have_caps) {
        uint32_t nc = j->ntri - j->nsurf;
        cap_pos = malloc((size_t)nc * 9 * sizeof *cap_pos);
        cap_tris = malloc((size_t)nc * 3 * sizeof *cap_tris);
        if (!cap_pos || !cap_tris) goto oom;
        for (uint32_t c = 0; c < nc; c++)
            for (int i = 0; i < 3; i++) {
                for (int q = 0; q < 3; q++) cap_pos[9 * (size_t)c + 3 * i + q] = (float)j->tri[j->nsurf + c].p[i][q];
                cap_tris[3 * (size_t)c + i] = 3 * c + (uint32_t)i;
            }
        if ((rc = cg_winding_build(&caps, cap_pos, nc * 3, cap_tris, nc, j->o->beta, err))) goto done;
    }
    sign_job s = {0};
    s.j = j, s.surf = &surf, s.caps = have_caps ? &caps : NULL, s.base = base, s.uf = uf, s.nregions = nreg;
    s.sample = sample, s.k = k, s.err = rerr;
    cg_parallel_for(j->threads, nreg, region_task, &s);
    for (uint32_t r = 0; r < nreg; r++)
        if (sample[r] != UINT32_MAX && rerr[r] > info->max_region_error) info->max_region_error = rerr[r];
    cg_parallel_for(j->threads, v->nleaves, sign_task, &s);
    for (unsigned t = 0; t < j->threads; t++) info->ambiguous_voxels += s.ambiguous[t], info->overlap_voxels += s.overlap[t];

    /* outside the band: flood fill, and the 64^3 blocks with no surface by
     * the winding number at their centre */
    /* leaves the binning made but no band voxel reached hold no sign:
     * as tiles of the background they take their neighbours' */
    cg_volume_prune(v);
    cg_volume_signed_flood_fill(v);
    int32_t lo[3], hi[3];
    if (cg_volume_index_bounds(v, lo, hi)) {
        for (int32_t x = cg_vol_floor64(lo[0]); x <= hi[0]; x += 64)
            for (int32_t y = cg_vol_floor64(lo[1]); y <= hi[1]; y += 64)
                for (int32_t z = cg_vol_floor64(lo[2]); z <= hi[2]; z += 64) {
                    if (cg_volume_find_node(v, x, y, z)) continue;
                    double p[3] = {x + 31.5, y + 31.5, z + 31.5};
                    double w = homes_winding(&surf, j->tri, p);
                    if (w <= 0.5) continue;
                    cg_vol_node *n = cg_volume_touch_node(v, x, y, z);
                    if (!n) goto oom;
                    for (unsigned sl = 0; sl < CG_VOL_NODE_SLOTS; sl++) n->tile[sl] = -v->background;
                }
    }
    goto done;
oom:
    rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory signing the distance band");
done:
    homes_free(&surf);
    cg_winding_free(&caps);
    free(base), free(uf), free(sample), free(k), free(rerr), free(cap_pos), free(cap_tris);
    return rc;
}

/* ---- the whole ---------------------------------------------------------------------- */

typedef struct bin_ctx { keymap *km; pairs *pr; uint32_t tri; int add, oom; } bin_ctx;

static int bin_leaf(void *u, int32_t lx, int32_t ly, int32_t lz) {
    bin_ctx *b = u;
    uint32_t id = km_get(b->km, leaf_key(lx, ly, lz), b->add, &b->oom);
    if (b->oom) return 0;
    if (id == UINT32_MAX) return 1;
    if (!pairs_push(b->pr, id, b->tri)) return b->oom = 1, 0;
    return 1;
}

/* Binning on several threads: part t of the mesh's triangles into a map
 * and pair list of its own (or, dense, looked up in the shared map). */
typedef struct bin_task { keymap km; pairs pr; uint32_t *map; int oom; } bin_task;
typedef struct bin_job {
    bin_task *task;
    const tri3 *tri;
    uint32_t n;
    keymap *shared;   /* dense: the leaves exist, look them up only */
    double reach;
    unsigned parts;
} bin_job;

static void bin_part(void *ctx, unsigned t) {
    bin_job *j = ctx;
    bin_task *bt = &j->task[t];
    uint32_t b = (uint32_t)cg_parallel_split(j->n, t, j->parts), e = (uint32_t)cg_parallel_split(j->n, t + 1, j->parts);
    bin_ctx bc = {j->shared ? j->shared : &bt->km, &bt->pr, 0, !j->shared, 0};
    if (!j->shared && !km_resize(&bt->km, 4096)) {
        bt->oom = 1;
        return;
    }
    for (uint32_t i = b; i < e; i++) {
        bc.tri = i;
        if (!for_leaves(&j->tri[i], j->reach, bin_leaf, &bc)) break;
    }
    bt->oom = bc.oom;
}

/* Numbers a part's leaves (local numbers) into km's: bt->map (none for a
 * dense part, which used km's numbers).  0 on out of memory. */
static int merge_part(bin_task *bt, keymap *km, int dense) {
    int oom = 0;
    if (dense) return 1;
    bt->map = malloc(((size_t)bt->km.n + 1) * sizeof *bt->map);
    uint64_t *keys = malloc(((size_t)bt->km.n + 1) * sizeof *keys);
    if (!bt->map || !keys) return free(keys), 0;
    for (uint32_t b = 0; b < bt->km.cap; b++)
        if (bt->km.val[b] != UINT32_MAX) keys[bt->km.val[b]] = bt->km.key[b];
    for (uint32_t i = 0; i < bt->km.n && !oom; i++) bt->map[i] = km_get(km, keys[i], 1, &oom);
    free(keys);
    return !oom;
}

/* Calls fn for every (leaf in km's numbers, triangle) pair: the parts' in
 * order, then pr's. */
static uint32_t part_leaf(const bin_task *bt, size_t p) { return bt->map ? bt->map[bt->pr.leaf[p]] : bt->pr.leaf[p]; }

static int cmp_key(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Adds the 26 neighbours of every leaf in the map, layers times (the
 * leaves a wide band needs beyond the surface's own). */
static int grow_leaves(keymap *km, int layers) {
    uint64_t *keys = malloc(((size_t)km->n + 1) * sizeof *keys);
    if (!keys) return 0;
    size_t cap = (size_t)km->n + 1, n = km->n;
    for (uint32_t b = 0; b < km->cap; b++)
        if (km->val[b] != UINT32_MAX) keys[km->val[b]] = km->key[b];
    size_t begin = 0;
    int oom = 0;
    for (int layer = 0; layer < layers; layer++) {
        size_t end = n;
        for (size_t i = begin; i < end; i++) {
            uint64_t k = keys[i];
            int32_t c[3] = {(int32_t)((k >> (2 * KEY_BITS)) & ((1u << KEY_BITS) - 1)),
                            (int32_t)((k >> KEY_BITS) & ((1u << KEY_BITS) - 1)), (int32_t)(k & ((1u << KEY_BITS) - 1))};
            for (int dx = -1; dx <= 1; dx++)
                for (int dy = -1; dy <= 1; dy++)
                    for (int dz = -1; dz <= 1; dz++) {
                        int32_t q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
                        if (q[0] < 1 || q[1] < 1 || q[2] < 1 || q[0] >= (1 << KEY_BITS) - 1 ||
                            q[1] >= (1 << KEY_BITS) - 1 || q[2] >= (1 << KEY_BITS) - 1)
                            continue;
                        uint64_t nk = ((uint64_t)q[0] << (2 * KEY_BITS)) | ((uint64_t)q[1] << KEY_BITS) | (uint64_t)q[2];
                        uint32_t before = km->n;
                        km_get(km, nk, 1, &oom);
                        if (oom) return free(keys), 0;
                        if (km->n == before) continue;
                        if (n == cap) {
                            uint64_t *a = realloc(keys, cap * 2 * sizeof *a);
                            if (!a) return free(keys), 0;
                            keys = a, cap *= 2;
                        }
                        keys[n++] = nk;
                    }
        }
        begin = end;
    }
    free(keys);
    return 1;
}

uint64_t cg_sdf_mesh_estimate(const cg_mesh *m, const cg_sdf_mesh_options *o) {
    double vox = o->voxel, band = o->band > 0 ? o->band : 3;
    if (!(vox > 0) || !m->nv) return 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) {
            float x = m->pos[3 * (size_t)i + k];
            if (!isfinite(x)) continue;
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
    if (!(lo[0] <= hi[0])) return 0;
    double n[3];
    for (int k = 0; k < 3; k++) n[k] = (hi[k] - lo[k]) / vox + 2 * band + 2;
    double leaves;
    if (o->dense) {
        leaves = ceil(n[0] / 8 + 1) * ceil(n[1] / 8 + 1) * ceil(n[2] / 8 + 1);
    } else {
        /* the band's leaves: surface area (in leaf faces) times the leaf
         * layers the band spans, bounded by the box */
        double area = 0;
        uint32_t *tris = NULL, nt = 0;
        if (cg_mesh_triangle_list(m, &tris, NULL, &nt, NULL) == CG_OK) {
            for (uint32_t t = 0; t < nt; t++) {
                const float *a = m->pos + 3 * (size_t)tris[3 * t], *b = m->pos + 3 * (size_t)tris[3 * t + 1],
                            *c = m->pos + 3 * (size_t)tris[3 * t + 2];
                double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
                double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
                double ar = 0.5 * sqrt(dot3(cr, cr));
                if (isfinite(ar)) area += ar;
            }
            free(tris);
        }
        double faces = area / (vox * vox * 64);
        leaves = faces * (2 * band / 8 + 2) + (double)m->nf;
        double box = ceil(n[0] / 8 + 1) * ceil(n[1] / 8 + 1) * ceil(n[2] / 8 + 1);
        if (leaves > box) leaves = box;
    }
    /* per leaf: the leaf, its distances, marks and labels */
    double per = sizeof(cg_vol_leaf) + 512 * 4 + 192 + 1024 + 16;
    double bytes = leaves * per + (double)m->nf * 64;
    return bytes > 1.8e19 ? UINT64_MAX : (uint64_t)bytes;
}

static void progress(const cg_sdf_mesh_options *o, const char *step, double f) {
    if (o->progress) o->progress(o->progress_user, step, f);
}

cg_result cg_sdf_from_mesh(const cg_mesh *m, const cg_sdf_mesh_options *o, cg_volume *out, cg_sdf_mesh_info *info,
                           cg_error *err) {
    cg_sdf_mesh_info dummy;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    if (!(o->voxel > 0) || !isfinite(o->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "voxel size must be a positive number");
    double band = o->band > 0 ? o->band : 3;
    if (band < 1.5 || !isfinite(band)) return cg_error_set(err, CG_ERR_INVALID, "band must be at least 1.5 voxels");
    uint64_t cap = o->max_memory ? o->max_memory : (uint64_t)4 << 30;
    info->estimated_bytes = cg_sdf_mesh_estimate(m, o);
    if (info->estimated_bytes > cap)
        return cg_error_set(err, CG_ERR_INVALID,
                            "the %s would need about %.1f GiB (limit %.1f GiB): use a coarser voxel or raise the limit",
                            o->dense ? "dense grid" : "band", info->estimated_bytes / 1073741824.0, cap / 1073741824.0);
    if (out->nleaves || out->nnodes) cg_volume_free(out);
    cg_volume_init(out, o->voxel, (float)(band * o->voxel), o->unsigned_distance ? CG_VOL_UNSIGNED : CG_VOL_LEVEL_SET);
    for (int k = 0; k < 3; k++) out->origin[k] = isfinite(o->origin[k]) ? o->origin[k] : 0;

    cg_result rc = CG_OK;
    uint32_t *tris = NULL, nt = 0, *remap = NULL, *ftris = NULL;
    double *X = NULL;
    float *fX = NULL;
    tri3 *tri = NULL, *caps = NULL;
    uint8_t *holes = NULL;
    uint32_t ncaps = 0, nsurf = 0;
    keymap km = {0};
    pairs pr = {0};
    bin_task bt[CG_PARALLEL_MAX];
    unsigned nparts = 0;
    sdf_job j;
    memset(&j, 0, sizeof j);
    cg_bvh bvh = {0};
    if (!m->nv || !m->nf) return CG_OK;
    progress(o, "triangles", 0);
    if ((rc = cg_mesh_triangle_list(m, &tris, NULL, &nt, err))) return rc;
    X = cg_alloc_big((size_t)m->nv * 3 * sizeof *X);
    fX = cg_alloc_big((size_t)m->nv * 3 * sizeof *fX);
    remap = cg_alloc_big((size_t)m->nv * sizeof *remap);
    ftris = cg_alloc_big(((size_t)nt + 1) * 3 * sizeof *ftris);
    tri = cg_alloc_big(((size_t)nt + 1) * sizeof *tri);
    if (!X || !fX || !remap || !ftris || !tri) goto oom;
    for (uint32_t i = 0; i < 3 * m->nv; i++) {
        X[i] = (m->pos[i] - o->origin[i % 3]) / o->voxel;
        fX[i] = (float)X[i];
    }
    for (uint32_t t = 0; t < nt; t++) {
        int ok = 1;
        for (int c = 0; c < 3; c++) {
            uint32_t vi = tris[3 * t + c];
            if (vi >= m->nv) {
                ok = 0;
                break;
            }
            for (int k = 0; k < 3; k++) {
                double x = X[3 * (size_t)vi + k];
                if (!isfinite(x) || fabs(x) > INDEX_LIMIT) ok = 0;
            }
        }
        if (!ok) {
            info->skipped++;
            continue;
        }
        for (int c = 0; c < 3; c++) {
            ftris[3 * (size_t)nsurf + c] = tris[3 * t + c];
            for (int k = 0; k < 3; k++) tri[nsurf].p[c][k] = (float)X[3 * (size_t)tris[3 * t + c] + k];
        }
        nsurf++;
    }
    info->triangles = nsurf;
    if (info->skipped && nsurf == 0) {
        int far = 0;
        for (uint32_t i = 0; i < 3 * m->nv && !far; i++) far = isfinite(X[i]) && fabs(X[i]) > INDEX_LIMIT;
        if (far) {
            rc = cg_error_set(err, CG_ERR_INVALID, "the mesh lies more than %.0f voxels from the origin", INDEX_LIMIT);
            goto done;
        }
    }
    if (!nsurf) goto done;
    if (!o->unsigned_distance) {
        progress(o, "boundary", 0);
        cg_weld_exact(m->pos, m->nv, remap);
        if (!make_caps(X, m->nv, ftris, nsurf, remap, &caps, &holes, &ncaps, info)) goto oom;
        if (ncaps) {
            tri3 *all = realloc(tri, ((size_t)nsurf + ncaps) * sizeof *all);
            if (!all) goto oom;
            tri = all;
            memcpy(tri + nsurf, caps, (size_t)ncaps * sizeof *caps);
        }
    }
    uint32_t ntri = nsurf + ncaps;

    /* bin: the mesh's triangles make leaves, the caps only mark the leaves
     * that exist */
    progress(o, "bin", 0);
    bin_ctx bc = {&km, &pr, 0, 1, 0};
    if (!km_resize(&km, 4096)) goto oom;
    if (o->dense) {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (uint32_t t = 0; t < nsurf; t++)
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < 3; k++) lo[k] = fmin(lo[k], tri[t].p[c][k]), hi[k] = fmax(hi[k], tri[t].p[c][k]);
        int32_t l0[3], l1[3];
        for (int k = 0; k < 3; k++) l0[k] = (int32_t)floor(ceil(lo[k] - band) / 8), l1[k] = (int32_t)floor(floor(hi[k] + band) / 8);
        for (int32_t x = l0[0]; x <= l1[0]; x++)
            for (int32_t y = l0[1]; y <= l1[1]; y++)
                for (int32_t z = l0[2]; z <= l1[2]; z++) {
                    km_get(&km, leaf_key(x, y, z), 1, &bc.oom);
                    if (bc.oom) goto oom;
                }
        bc.add = 0; /* dense: the triangles only mark crossings */
    }
    /* A wide band is cheaper by closest-point queries per voxel than by
     * splatting each triangle over (2 band + 1)^3 voxels: the triangles are
     * then binned for their crossings only, and the leaves grown to the
     * band's width by layers. */
    int wide = !o->dense && band > 6;
    /* the mesh's triangles on all threads, each into a map and pair list of
     * its own (the maps are small: one entry per leaf), merged in thread
     * order; then the caps, which only look leaves up */
    {
        unsigned nt = o->threads ? o->threads : 2;
        if (nt > CG_PARALLEL_MAX) nt = CG_PARALLEL_MAX;
        if (nsurf < 20000) nt = 1;
        memset(bt, 0, sizeof bt);
        nparts = nt;
        bin_job bj = {bt, tri, nsurf, o->dense ? &km : NULL, o->dense || wide ? 1.5 : band, nt};
        cg_parallel_run(nt, bin_part, &bj);
        int failed = 0;
        for (unsigned t = 0; t < nt; t++) failed |= bt[t].oom;
        for (unsigned t = 0; t < nt && !failed; t++) failed = !merge_part(&bt[t], &km, o->dense);
        for (unsigned t = 0; t < nt; t++) km_free(&bt[t].km);
        if (failed) goto oom;
    }
    progress(o, "bin", 0.9);
    /* the caps of holes span them: they make leaves and distances as the
     * mesh does, so the surface across a hole is the cap (where the
     * winding number is 1/2 for a flat hole), not a voxel staircase; the
     * other caps (of fins and flips, which lie on the mesh) only mark */
    for (uint32_t t = nsurf; t < ntri; t++) {
        int h = holes[t - nsurf] && !o->dense;
        bc.tri = t;
        bc.add = h;
        if (!for_leaves(&tri[t], h && !wide ? band : 1.5, bin_leaf, &bc)) goto oom;
    }
    bc.add = 0;
    if (wide && !grow_leaves(&km, (int)ceil((band - 1.5) / 8.0))) goto oom;
    /* the exact leaf count, checked before the leaves are made */
    size_t npairs = pr.n;
    for (unsigned t = 0; t < nparts; t++) npairs += bt[t].pr.n;
    uint64_t need = (uint64_t)km.n * (sizeof(cg_vol_leaf) + 512 * 4 + 192 + 1024 + 16) + npairs * 8;
    if (need > cap) {
        rc = cg_error_set(err, CG_ERR_INVALID, "the %s needs %.1f GiB (limit %.1f GiB): use a coarser voxel or raise the limit",
                          o->dense ? "dense grid" : "band", need / 1073741824.0, cap / 1073741824.0);
        goto done;
    }
    /* leaves in key order (a deterministic, spatially coherent order) */
    {
        uint32_t nl = km.n;
        uint64_t *keys = malloc(((size_t)nl + 1) * sizeof *keys);
        uint32_t *newid = malloc(((size_t)nl + 1) * sizeof *newid);
        if (!keys || !newid) {
            free(keys), free(newid);
            goto oom;
        }
        for (uint32_t b = 0; b < km.cap; b++)
            if (km.val[b] != UINT32_MAX) keys[km.val[b]] = km.key[b];
        /* make the leaves in key order (x-major, as the volume's offsets),
         * whatever the threads saw first; the volume numbers them so */
        qsort(keys, nl, sizeof *keys, cmp_key);
        if (cg_volume_reserve(out, nl)) {
            free(keys), free(newid);
            goto oom;
        }
        for (uint32_t i = 0; i < nl; i++) {
            uint64_t k = keys[i];
            int32_t lx = (int32_t)((k >> (2 * KEY_BITS)) & ((1u << KEY_BITS) - 1)) - KEY_HALF;
            int32_t ly = (int32_t)((k >> KEY_BITS) & ((1u << KEY_BITS) - 1)) - KEY_HALF;
            int32_t lz = (int32_t)(k & ((1u << KEY_BITS) - 1)) - KEY_HALF;
            cg_vol_leaf *l = cg_volume_touch_leaf(out, lx * 8, ly * 8, lz * 8);
            if (!l) {
                free(keys), free(newid);
                goto oom;
            }
            newid[km_get(&km, k, 0, &bc.oom)] = l->index;
        }
        free(keys);
        j.off = calloc((size_t)out->nleaves + 1, sizeof *j.off);
        j.list = cg_alloc_big((npairs + 1) * sizeof *j.list);
        if (!j.off || !j.list) {
            free(newid);
            goto oom;
        }
        for (unsigned t = 0; t < nparts; t++)
            for (size_t p = 0; p < bt[t].pr.n; p++) j.off[newid[part_leaf(&bt[t], p)] + 1]++;
        for (size_t p = 0; p < pr.n; p++) j.off[newid[pr.leaf[p]] + 1]++;
        for (uint32_t i = 0; i < out->nleaves; i++) j.off[i + 1] += j.off[i];
        uint32_t *fill = malloc(((size_t)out->nleaves + 1) * sizeof *fill);
        if (!fill) {
            free(newid);
            goto oom;
        }
        memcpy(fill, j.off, ((size_t)out->nleaves + 1) * sizeof *fill);
        for (unsigned t = 0; t < nparts; t++)
            for (size_t p = 0; p < bt[t].pr.n; p++) j.list[fill[newid[part_leaf(&bt[t], p)]]++] = bt[t].pr.tri[p];
        for (size_t p = 0; p < pr.n; p++) j.list[fill[newid[pr.leaf[p]]]++] = pr.tri[p];
        free(fill);
        free(newid);
    }
    free(pr.leaf), free(pr.tri);
    memset(&pr, 0, sizeof pr);
    for (unsigned t = 0; t < nparts; t++) free(bt[t].pr.leaf), free(bt[t].pr.tri), free(bt[t].map);
    nparts = 0;
    km_free(&km);

    progress(o, "distance", 0);
    j.o = o, j.band = band, j.v = out, j.tri = tri, j.nsurf = nsurf, j.ntri = ntri, j.hole = holes;
    j.threads = o->threads ? o->threads : 2;
    if (j.threads > CG_PARALLEL_MAX) j.threads = CG_PARALLEL_MAX;
    size_t nl = out->nleaves;
    j.d2 = cg_alloc_big(nl * 512 * sizeof(float) + 1);
    j.cut = cg_alloc_big(nl * sizeof *j.cut + 1);
    j.label = cg_alloc_big(nl * 512 * sizeof(uint16_t) + 1);
    j.nlocal = calloc(nl + 1, sizeof *j.nlocal);
    if (!j.d2 || !j.cut || !j.label || !j.nlocal) goto oom;
    j.dense = o->dense;
    if (o->dense || wide) {
        cg_bvh_options bo = {0};
        if ((rc = cg_bvh_build(&bvh, fX, m->nv, ftris, nsurf, &bo, err))) goto done;
        j.bvh = &bvh;
    }
    atomic_init(&j.next, 0);
    cg_parallel_run(j.threads, leaf_task, &j);
    if (!o->unsigned_distance) {
        progress(o, "sign", 0);
        if ((rc = sign_band(&j, info, err))) goto done;
    }
    cg_volume_prune(out);
    for (uint32_t li = 0; li < out->nleaves; li++) info->active_voxels += cg_vol_leaf_count_active(out->leaves[li]);
    goto done;
oom:
    rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory making the distance field");
done:
    if (rc) cg_volume_free(out);
    cg_bvh_free(&bvh);
    free(tris), free(X), free(fX), free(remap), free(ftris), free(tri), free(caps), free(holes);
    free(pr.leaf), free(pr.tri);
    for (unsigned t = 0; t < nparts; t++) free(bt[t].pr.leaf), free(bt[t].pr.tri), free(bt[t].map);
    km_free(&km);
    free(j.off), free(j.list), free(j.nlocal);
    cg_free_big(j.d2), cg_free_big(j.cut), cg_free_big(j.label);
    return rc;
}
