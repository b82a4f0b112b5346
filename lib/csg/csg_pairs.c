/* csg_pairs.c - every pair of lattice triangles that meet.
 *
 * A hierarchical hashed grid (one grid per power-of-two cell size): each
 * triangle's level is the grid whose cells are at least as large as its
 * box, so it covers at most 2 x 2 x 2 cells there, whatever the mix of
 * sizes (a cube's 12 faces against a million-triangle scan).  It is
 * entered in the cells it covers in that grid and in every coarser one
 * that holds triangles of its own level; a pair is tested in the grid of
 * its coarser member only, in the one cell that holds the low corner of
 * the two boxes' overlap.  Cells are processed whole, their entries
 * carrying the boxes, so the tests read memory in order.
 * No global tree is built: the grid is a counting sort of (cell, triangle)
 * entries, as EMBER (Trettner et al. 2022) avoids a global acceleration
 * structure in favour of local, cache-friendly cells.  The exact test
 * (csg_meet.c) runs on the pairs whose boxes overlap, on every core. */
#include "csg_internal.h"

#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#define MAX_LEVELS 48

/* One triangle in one cell of one grid, its box inline (floats rounded
 * outward, relative to the soup's low corner) so that a cell's tests read
 * memory in order. */
typedef struct entry {
    uint64_t key; /* cell coordinates, 21 bits each */
    float lo[3], hi[3];
    uint32_t tri;
    uint8_t level, grid;
} entry;

typedef struct ctx {
    const csg_soup *s;
    const uint8_t *only;
    const float *lo, *hi; /* boxes, 3 per triangle, relative to the soup's low corner */
    const uint8_t *level;
    int shift0;
    double inv[MAX_LEVELS]; /* 2^-(shift0 + level) */
    uint32_t mask;        /* buckets - 1 */
    uint32_t *start;      /* mask + 2 bucket starts */
    entry *e;
    /* per task output */
    uint32_t *out[CG_PARALLEL_MAX];
    uint64_t nout[CG_PARALLEL_MAX], cap[CG_PARALLEL_MAX], cand[CG_PARALLEL_MAX];
    int failed;
} ctx;

static inline uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
    return (uint64_t)x | (uint64_t)y << 21 | (uint64_t)z << 42;
}

static inline uint32_t bucket_of(uint64_t key, int grid, uint32_t mask) {
    key ^= (uint64_t)grid << 58;
    key ^= key >> 29;
    key *= 0xbf58476d1ce4e5b9ULL;
    key ^= key >> 32;
    return (uint32_t)key & mask;
}

static inline int64_t cell_of(float x, double inv) { return (int64_t)((double)x * inv); } /* x >= 0 */

static int push_pair(ctx *c, unsigned t, uint32_t a, uint32_t b) {
    if (c->nout[t] + 2 > c->cap[t]) {
        uint64_t cap = c->cap[t] ? 2 * c->cap[t] : 4096;
        uint32_t *p = realloc(c->out[t], cap * sizeof *p);
        if (!p) return 0;
        c->out[t] = p, c->cap[t] = cap;
    }
    c->out[t][c->nout[t]++] = a < b ? a : b;
    c->out[t][c->nout[t]++] = a < b ? b : a;
    return 1;
}

/* The pairs of one bucket range: same cell, same grid, the pair's coarser
 * member of this grid's level, boxes overlapping, the overlap's low corner
 * in this cell. */
static void cells_task(void *vc, unsigned task, size_t begin, size_t end) {
    ctx *c = vc;
    for (size_t b = begin; b < end && !c->failed; b++) {
        const entry *e0 = c->e + c->start[b], *e1 = c->e + c->start[b + 1];
        for (const entry *x = e0; x < e1; x++)
            for (const entry *y = x + 1; y < e1; y++) {
                if (x->key != y->key || x->grid != y->grid) continue;
                uint8_t lv = x->level > y->level ? x->level : y->level;
                if (lv != x->grid) continue;
                if (x->lo[0] > y->hi[0] || y->lo[0] > x->hi[0] || x->lo[1] > y->hi[1] || y->lo[1] > x->hi[1] ||
                    x->lo[2] > y->hi[2] || y->lo[2] > x->hi[2])
                    continue;
                if (c->only && !c->only[x->tri] && !c->only[y->tri]) continue;
                double inv = ldexp(1.0, -(c->shift0 + x->grid));
                uint64_t home = cell_key(cell_of(x->lo[0] > y->lo[0] ? x->lo[0] : y->lo[0], inv),
                                         cell_of(x->lo[1] > y->lo[1] ? x->lo[1] : y->lo[1], inv),
                                         cell_of(x->lo[2] > y->lo[2] ? x->lo[2] : y->lo[2], inv));
                if (home != x->key) continue;
                c->cand[task]++;
                if (csg_triangles_meet(c->s, x->tri, y->tri) && !push_pair(c, task, x->tri, y->tri)) {
                    c->failed = 1;
                    return;
                }
            }
    }
}

/* Entries of every triangle in every grid from its own level up that has
 * triangles of its own (pass 0 counts per bucket, pass 1 fills). */
static uint64_t fill_entries(ctx *c, uint32_t nt, const uint8_t *own, int nlevels, int pass) {
    uint64_t n = 0;
    for (uint32_t t = 0; t < nt; t++) {
        const float *tl = c->lo + 3 * (size_t)t, *th = c->hi + 3 * (size_t)t;
        for (int L = c->level[t]; L < nlevels; L++) {
            if (!own[L]) continue;
            double inv = c->inv[L];
            int64_t x0 = cell_of(tl[0], inv), x1 = cell_of(th[0], inv), y0 = cell_of(tl[1], inv),
                    y1 = cell_of(th[1], inv), z0 = cell_of(tl[2], inv), z1 = cell_of(th[2], inv);
            for (int64_t z = z0; z <= z1; z++)
                for (int64_t y = y0; y <= y1; y++)
                    for (int64_t x = x0; x <= x1; x++) {
                        uint64_t key = cell_key(x, y, z);
                        if (pass == 0) { n++; continue; }
                        uint32_t b = bucket_of(key, L, c->mask);
                        if (pass == 1) { c->start[b + 1]++; continue; }
                        entry *e = &c->e[c->start[b]++];
                        e->key = key;
                        memcpy(e->lo, tl, sizeof e->lo), memcpy(e->hi, th, sizeof e->hi);
                        e->tri = t, e->level = c->level[t], e->grid = (uint8_t)L;
                    }
        }
    }
    return n;
}

static int cmp_pair(const void *a, const void *b) {
    const uint32_t *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return (x[1] > y[1]) - (x[1] < y[1]);
}

/* Outward float rounding of a lattice offset (>= 0). */
static inline float down(int64_t x) {
    float f = (float)x;
    return (double)f > (double)x ? nextafterf(f, -INFINITY) : f;
}
static inline float up(int64_t x) {
    float f = (float)x;
    return (double)f < (double)x ? nextafterf(f, INFINITY) : f;
}

cg_result csg_find_pairs(const csg_soup *s, const uint8_t *only, unsigned nthreads, uint32_t **pairs,
                         uint64_t *npairs, uint64_t *candidates, cg_error *err) {
    *pairs = NULL, *npairs = 0;
    if (candidates) *candidates = 0;
    const uint32_t nt = s->nt;
    if (nt < 2) return CG_OK;
    ctx c;
    memset(&c, 0, sizeof c);
    c.s = s, c.only = only;
    float *lo = cg_alloc_big((size_t)nt * 3 * sizeof *lo), *hi = cg_alloc_big((size_t)nt * 3 * sizeof *hi);
    uint8_t *level = malloc(nt);
    cg_result rc = CG_OK;
    if (!lo || !hi || !level) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for %u triangle boxes", nt);
        goto done;
    }
    int64_t base[3] = {INT64_MAX, INT64_MAX, INT64_MAX};
    for (uint32_t i = 0; i < s->np; i++)
        for (int k = 0; k < 3; k++)
            if (s->P[3 * (size_t)i + k] < base[k]) base[k] = s->P[3 * (size_t)i + k];
    /* boxes; the smallest cell: the median extent, a power of two, and
     * large enough that 2^20 cells span the soup */
    double span = 1;
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t *T = s->T + 3 * (size_t)t;
        for (int k = 0; k < 3; k++) {
            int64_t a = s->P[3 * (size_t)T[0] + k], b = s->P[3 * (size_t)T[1] + k], d = s->P[3 * (size_t)T[2] + k];
            int64_t mn = a < b ? (a < d ? a : d) : (b < d ? b : d), mx = a > b ? (a > d ? a : d) : (b > d ? b : d);
            lo[3 * (size_t)t + k] = down(mn - base[k]), hi[3 * (size_t)t + k] = up(mx - base[k]);
            if (hi[3 * (size_t)t + k] > span) span = hi[3 * (size_t)t + k];
        }
    }
    enum { SAMPLE = 2048 };
    double ext[SAMPLE];
    uint32_t ns = nt < SAMPLE ? nt : SAMPLE;
    for (uint32_t i = 0; i < ns; i++) {
        size_t t = (size_t)((uint64_t)i * nt / ns);
        double e = 0;
        for (int k = 0; k < 3; k++)
            if ((double)hi[3 * t + k] - lo[3 * t + k] > e) e = (double)hi[3 * t + k] - lo[3 * t + k];
        ext[i] = e;
    }
    for (uint32_t i = 0; i <= ns / 2; i++) { /* a partial selection is enough for a median */
        uint32_t m = i;
        for (uint32_t j = i + 1; j < ns; j++)
            if (ext[j] < ext[m]) m = j;
        double x = ext[i];
        ext[i] = ext[m], ext[m] = x;
    }
    int shift0 = 0;
    while (ldexp(1.0, shift0) < 2 * ext[ns / 2]) shift0++; /* cells twice the median: fewer entries */
    while (span / ldexp(1.0, shift0) >= (double)(1 << 20)) shift0++;
    int nlevels = 1;
    uint8_t own[MAX_LEVELS] = {0};
    for (uint32_t t = 0; t < nt; t++) {
        double e = 0;
        for (int k = 0; k < 3; k++)
            if ((double)hi[3 * (size_t)t + k] - lo[3 * (size_t)t + k] > e)
                e = (double)hi[3 * (size_t)t + k] - lo[3 * (size_t)t + k];
        int L = 0;
        while (L < MAX_LEVELS - 1 && ldexp(1.0, shift0 + L) < e) L++;
        level[t] = (uint8_t)L, own[L] = 1;
        if (L + 1 > nlevels) nlevels = L + 1;
    }
    c.lo = lo, c.hi = hi, c.level = level, c.shift0 = shift0;
    for (int L = 0; L < MAX_LEVELS; L++) c.inv[L] = ldexp(1.0, -(shift0 + L));
    uint64_t n = fill_entries(&c, nt, own, nlevels, 0);
    if (n >= UINT32_MAX / 2) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: %llu grid entries: too many", (unsigned long long)n);
        goto done;
    }
    uint32_t nb = 1;
    while (nb < n) nb <<= 1;
    c.mask = nb - 1;
    c.start = cg_calloc_big((size_t)nb + 1, sizeof *c.start);
    c.e = cg_alloc_big(((size_t)n + 1) * sizeof *c.e);
    if (!c.start || !c.e) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for the pair grid");
        goto done;
    }
    fill_entries(&c, nt, own, nlevels, 1);
    for (uint32_t b = 0; b < nb; b++) c.start[b + 1] += c.start[b];
    fill_entries(&c, nt, own, nlevels, 2);
    /* the fill advanced each start to the next bucket's: shift back */
    memmove(c.start + 1, c.start, (size_t)nb * sizeof *c.start);
    c.start[0] = 0;
    if (nthreads < 1) nthreads = 1;
    if (nthreads > CG_PARALLEL_MAX) nthreads = CG_PARALLEL_MAX;
    if (nt < 4096) nthreads = 1;
    cg_parallel_for(nthreads, nb, cells_task, &c);
    if (c.failed) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for intersecting pairs");
        goto done;
    }
    uint64_t total = 0, cand = 0;
    for (unsigned t = 0; t < nthreads; t++) total += c.nout[t], cand += c.cand[t];
    if (candidates) *candidates = cand;
    if (total) {
        uint32_t *all = malloc(total * sizeof *all);
        if (!all) {
            rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for intersecting pairs");
            goto done;
        }
        uint64_t at = 0;
        for (unsigned t = 0; t < nthreads; t++) memcpy(all + at, c.out[t], c.nout[t] * sizeof *all), at += c.nout[t];
        qsort(all, total / 2, 2 * sizeof *all, cmp_pair);
        *pairs = all, *npairs = total / 2;
    }
done:
    cg_free_big(c.start), cg_free_big(c.e);
    for (unsigned t = 0; t < CG_PARALLEL_MAX; t++) free(c.out[t]);
    cg_free_big(lo), cg_free_big(hi), free(level);
    return rc;
}

/* The pairs with a flagged member, without a grid of the whole soup: the
 * flagged triangles' boxes mark a coarse 64^3 mask, only the triangles
 * that touch a marked cell go into the grid. */
cg_result csg_find_pairs_near(const csg_soup *s, const uint8_t *only, unsigned nthreads, uint32_t **pairs,
                              uint64_t *npairs, cg_error *err) {
    *pairs = NULL, *npairs = 0;
    enum { G = 64 };
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    uint32_t nflag = 0;
    for (uint32_t t = 0; t < s->nt; t++) {
        if (!only[t]) continue;
        nflag++;
        for (int c = 0; c < 3; c++) {
            const int64_t *p = s->P + 3 * (size_t)s->T[3 * (size_t)t + c];
            for (int k = 0; k < 3; k++) lo[k] = p[k] < lo[k] ? p[k] : lo[k], hi[k] = p[k] > hi[k] ? p[k] : hi[k];
        }
    }
    if (!nflag) return CG_OK;
    double cell[3];
    for (int k = 0; k < 3; k++) cell[k] = ((double)hi[k] - (double)lo[k]) / G + 1;
    uint8_t *mask = calloc(G * G * G, 1);
    uint32_t *sel = malloc(((size_t)s->nt + 1) * sizeof *sel), *T = NULL;
    uint8_t *only2 = NULL;
    cg_result rc = CG_OK;
    if (!mask || !sel) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    /* a triangle's cell range, clamped; 0 when it misses the mask box */
    #define RANGE(t, c0, c1)                                                                         \
        int c0[3], c1[3], miss = 0;                                                                  \
        for (int k = 0; k < 3; k++) {                                                                \
            int64_t a = INT64_MAX, b = INT64_MIN;                                                    \
            for (int c = 0; c < 3; c++) {                                                            \
                int64_t x = s->P[3 * (size_t)s->T[3 * (size_t)(t) + c] + k];                         \
                a = x < a ? x : a, b = x > b ? x : b;                                                \
            }                                                                                        \
            if (b < lo[k] || a > hi[k]) miss = 1;                                                    \
            double fa = ((double)a - (double)lo[k]) / cell[k], fb = ((double)b - (double)lo[k]) / cell[k]; \
            c0[k] = fa < 0 ? 0 : fa >= G ? G - 1 : (int)fa;                                          \
            c1[k] = fb < 0 ? 0 : fb >= G ? G - 1 : (int)fb;                                          \
        }
    for (uint32_t t = 0; t < s->nt; t++) {
        if (!only[t]) continue;
        RANGE(t, c0, c1)
        (void)miss;
        for (int z = c0[2]; z <= c1[2]; z++)
            for (int y = c0[1]; y <= c1[1]; y++)
                for (int x = c0[0]; x <= c1[0]; x++) mask[(z * G + y) * G + x] = 1;
    }
    uint32_t nsel = 0;
    for (uint32_t t = 0; t < s->nt; t++) {
        int take = only[t];
        if (!take) {
            RANGE(t, c0, c1)
            for (int z = c0[2]; !miss && !take && z <= c1[2]; z++)
                for (int y = c0[1]; !take && y <= c1[1]; y++)
                    for (int x = c0[0]; !take && x <= c1[0]; x++) take = mask[(z * G + y) * G + x];
        }
        if (take) sel[nsel++] = t;
    }
    #undef RANGE
    T = malloc(((size_t)nsel + 1) * 3 * sizeof *T);
    only2 = malloc((size_t)nsel + 1);
    if (!T || !only2) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t i = 0; i < nsel; i++) {
        memcpy(T + 3 * (size_t)i, s->T + 3 * (size_t)sel[i], 3 * sizeof *T);
        only2[i] = only[sel[i]];
    }
    csg_soup sub = {s->P, s->np, T, nsel};
    if ((rc = csg_find_pairs(&sub, only2, nthreads, pairs, npairs, NULL, err))) goto done;
    for (uint64_t i = 0; i < 2 * *npairs; i++) (*pairs)[i] = sel[(*pairs)[i]];
    /* order is kept: sel is increasing */
done:
    free(mask), free(sel), free(T), free(only2);
    return rc;
}
