/* csg_pairs.c - every pair of lattice triangles that meet.
 *
 * A hierarchical hashed grid (one grid per power-of-two cell size): each
 * triangle sits in the grid whose cells are at least as large as its box,
 * so it covers at most 2 x 2 x 2 cells there, whatever the mix of sizes (a
 * cube's 12 faces against a million-triangle scan).  Each triangle then
 * looks up the cells its box covers in its own grid and every coarser one;
 * a pair is tested once, in the cell that holds the low corner of the two
 * boxes' overlap (and, within one grid, from its lower-numbered member).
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

typedef struct entry {
    uint64_t key; /* cell coordinates, 21 bits each */
    uint32_t tri;
} entry;

typedef struct grid {
    int shift;         /* cell size 2^shift lattice units */
    uint32_t mask;     /* buckets - 1 */
    uint32_t *start;   /* mask + 2 bucket starts */
    entry *e;
    uint32_t n;
} grid;

typedef struct ctx {
    const csg_soup *s;
    const uint8_t *only;
    const int64_t *lo, *hi; /* boxes, 3 per triangle, relative to the soup's low corner */
    const uint8_t *level;
    grid g[MAX_LEVELS];
    int nlevels;
    /* per task output */
    uint32_t *out[CG_PARALLEL_MAX];
    uint64_t nout[CG_PARALLEL_MAX], cap[CG_PARALLEL_MAX], cand[CG_PARALLEL_MAX];
    int failed;
} ctx;

static inline uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
    return (uint64_t)x | (uint64_t)y << 21 | (uint64_t)z << 42;
}

static inline uint32_t bucket_of(uint64_t key, uint32_t mask) {
    key ^= key >> 29;
    key *= 0xbf58476d1ce4e5b9ULL;
    key ^= key >> 32;
    return (uint32_t)key & mask;
}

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

static void query(void *vc, unsigned task, size_t begin, size_t end) {
    ctx *c = vc;
    for (size_t ti = begin; ti < end && !c->failed; ti++) {
        uint32_t t = (uint32_t)ti;
        const int64_t *tl = c->lo + 3 * ti, *th = c->hi + 3 * ti;
        for (int L = c->level[t]; L < c->nlevels; L++) {
            const grid *g = &c->g[L];
            if (!g->n) continue;
            int64_t c0[3], c1[3];
            for (int k = 0; k < 3; k++) c0[k] = tl[k] >> g->shift, c1[k] = th[k] >> g->shift;
            for (int64_t z = c0[2]; z <= c1[2]; z++)
                for (int64_t y = c0[1]; y <= c1[1]; y++)
                    for (int64_t x = c0[0]; x <= c1[0]; x++) {
                        uint64_t key = cell_key(x, y, z);
                        uint32_t b = bucket_of(key, g->mask);
                        for (uint32_t i = g->start[b]; i < g->start[b + 1]; i++) {
                            if (g->e[i].key != key) continue;
                            uint32_t u = g->e[i].tri;
                            if (u == t || (L == c->level[t] && u < t)) continue;
                            if (c->only && !c->only[t] && !c->only[u]) continue;
                            const int64_t *ul = c->lo + 3 * (size_t)u, *uh = c->hi + 3 * (size_t)u;
                            int apart = 0;
                            int64_t m[3];
                            for (int k = 0; k < 3; k++) {
                                if (ul[k] > th[k] || tl[k] > uh[k]) apart = 1;
                                m[k] = tl[k] > ul[k] ? tl[k] : ul[k];
                            }
                            if (apart) continue;
                            /* the overlap's low corner decides the one cell that tests the pair */
                            if ((m[0] >> g->shift) != x || (m[1] >> g->shift) != y || (m[2] >> g->shift) != z) continue;
                            c->cand[task]++;
                            if (csg_triangles_meet(c->s, t, u) && !push_pair(c, task, t, u)) {
                                c->failed = 1;
                                return;
                            }
                        }
                    }
        }
    }
}

static int cmp_pair(const void *a, const void *b) {
    const uint32_t *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return (x[1] > y[1]) - (x[1] < y[1]);
}

static int build_grid(grid *g, const ctx *c, int L, uint32_t nt) {
    uint32_t n = 0;
    for (uint32_t t = 0; t < nt; t++) {
        if (c->level[t] != L) continue;
        const int64_t *tl = c->lo + 3 * (size_t)t, *th = c->hi + 3 * (size_t)t;
        uint32_t k = 1;
        for (int a = 0; a < 3; a++) k *= (uint32_t)((th[a] >> g->shift) - (tl[a] >> g->shift) + 1);
        n += k;
    }
    g->n = n;
    if (!n) return 1;
    uint32_t nb = 1;
    while (nb < n) nb <<= 1;
    g->mask = nb - 1;
    g->start = calloc((size_t)nb + 1, sizeof *g->start);
    g->e = malloc((size_t)n * sizeof *g->e);
    if (!g->start || !g->e) return 0;
    for (int pass = 0; pass < 2; pass++) {
        for (uint32_t t = 0; t < nt; t++) {
            if (c->level[t] != L) continue;
            const int64_t *tl = c->lo + 3 * (size_t)t, *th = c->hi + 3 * (size_t)t;
            for (int64_t z = tl[2] >> g->shift; z <= th[2] >> g->shift; z++)
                for (int64_t y = tl[1] >> g->shift; y <= th[1] >> g->shift; y++)
                    for (int64_t x = tl[0] >> g->shift; x <= th[0] >> g->shift; x++) {
                        uint64_t key = cell_key(x, y, z);
                        uint32_t b = bucket_of(key, g->mask);
                        if (pass == 0) g->start[b + 1]++;
                        else g->e[g->start[b]++] = (entry){key, t};
                    }
        }
        if (pass == 0)
            for (uint32_t b = 0; b < nb; b++) g->start[b + 1] += g->start[b];
    }
    /* the fill advanced each start to the next bucket's: shift back */
    memmove(g->start + 1, g->start, (size_t)nb * sizeof *g->start);
    g->start[0] = 0;
    return 1;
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
    int64_t *lo = cg_alloc_big((size_t)nt * 3 * sizeof *lo), *hi = cg_alloc_big((size_t)nt * 3 * sizeof *hi);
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
     * large enough that 2^21 cells span the soup */
    uint64_t span = 1;
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t *T = s->T + 3 * (size_t)t;
        for (int k = 0; k < 3; k++) {
            int64_t a = s->P[3 * (size_t)T[0] + k], b = s->P[3 * (size_t)T[1] + k], d = s->P[3 * (size_t)T[2] + k];
            int64_t mn = a < b ? (a < d ? a : d) : (b < d ? b : d), mx = a > b ? (a > d ? a : d) : (b > d ? b : d);
            lo[3 * (size_t)t + k] = mn - base[k], hi[3 * (size_t)t + k] = mx - base[k];
            if ((uint64_t)(mx - base[k]) > span) span = (uint64_t)(mx - base[k]);
        }
    }
    enum { SAMPLE = 2048 };
    uint64_t ext[SAMPLE];
    uint32_t ns = nt < SAMPLE ? nt : SAMPLE;
    for (uint32_t i = 0; i < ns; i++) {
        size_t t = (size_t)((uint64_t)i * nt / ns);
        uint64_t e = 0;
        for (int k = 0; k < 3; k++)
            if ((uint64_t)(hi[3 * t + k] - lo[3 * t + k]) > e) e = (uint64_t)(hi[3 * t + k] - lo[3 * t + k]);
        ext[i] = e;
    }
    /* a partial selection is enough for a median */
    for (uint32_t i = 0; i <= ns / 2; i++) {
        uint32_t m = i;
        for (uint32_t j = i + 1; j < ns; j++)
            if (ext[j] < ext[m]) m = j;
        uint64_t x = ext[i];
        ext[i] = ext[m], ext[m] = x;
    }
    int shift0 = 0;
    while (((uint64_t)1 << shift0) < ext[ns / 2]) shift0++;
    while ((span >> shift0) >= ((uint64_t)1 << 20)) shift0++;
    int maxlevel = 0;
    for (uint32_t t = 0; t < nt; t++) {
        uint64_t e = 0;
        for (int k = 0; k < 3; k++)
            if ((uint64_t)(hi[3 * (size_t)t + k] - lo[3 * (size_t)t + k]) > e)
                e = (uint64_t)(hi[3 * (size_t)t + k] - lo[3 * (size_t)t + k]);
        int L = 0;
        while (L < MAX_LEVELS - 1 && ((uint64_t)1 << (shift0 + L)) < e) L++;
        level[t] = (uint8_t)L;
        if (L > maxlevel) maxlevel = L;
    }
    c.lo = lo, c.hi = hi, c.level = level, c.nlevels = maxlevel + 1;
    for (int L = 0; L < c.nlevels; L++) {
        c.g[L].shift = shift0 + L;
        if (!build_grid(&c.g[L], &c, L, nt)) {
            rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for the pair grid");
            goto done;
        }
    }
    if (nthreads < 1) nthreads = 1;
    if (nthreads > CG_PARALLEL_MAX) nthreads = CG_PARALLEL_MAX;
    if (nt < 4096) nthreads = 1;
    cg_parallel_for(nthreads, nt, query, &c);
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
    for (int L = 0; L < MAX_LEVELS; L++) free(c.g[L].start), free(c.g[L].e);
    for (unsigned t = 0; t < CG_PARALLEL_MAX; t++) free(c.out[t]);
    cg_free_big(lo), cg_free_big(hi), free(level);
    return rc;
}
