/* cg_strip.c - strips, fans, vertex cache order and statistics, PLY
 * tristrips writer.  See cg_strip.h.
 *
 * Strips are grown greedily over directed-edge adjacency: the triangle after
 * strip triangle k is forced (it is the one across the edge of the last two
 * indices, traversed the other way), so the choices are where a strip starts
 * and which of the start triangle's three rotations it takes.  Size goal:
 * start at an unused triangle with the fewest unused neighbours (a bucket
 * queue), which peels the mesh from its borders inward and leaves few
 * orphans; of up to 16 such starts and their three rotations each, keep the
 * strip with the most triangles per index.  Cache goal: start
 * at the next unused triangle of the vertex-cache order and only grow into
 * triangles that order places close after the ones already emitted, so the
 * strips follow the cache order. */
#include "cg_strip.h"

#include "cg_io.h"
#include "io_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NONE 0xffffffffu

/* ---- directed-edge adjacency ----------------------------------------------------- */

typedef struct adj {
    uint32_t *start;   /* nv+1 */
    uint32_t *to;      /* 3*ntri: target of a directed edge leaving the vertex */
    uint32_t *tri;     /* 3*ntri: its triangle */
    uint32_t *third;   /* 3*ntri: the triangle's third vertex */
} adj;

static void adj_free(adj *a) { free(a->start); free(a->to); free(a->tri); free(a->third); }

/* Only triangles with three distinct indices take part (keep[t]). */
static int adj_build(adj *a, const uint32_t *t, size_t ntri, uint32_t nv, const uint8_t *keep) {
    memset(a, 0, sizeof *a);
    size_t n = ntri ? 3 * ntri : 1;
    a->start = calloc((size_t)nv + 2, sizeof(uint32_t));
    a->to = malloc(n * sizeof(uint32_t));
    a->tri = malloc(n * sizeof(uint32_t));
    a->third = malloc(n * sizeof(uint32_t));
    if (!a->start || !a->to || !a->tri || !a->third) { adj_free(a); return -1; }
    for (size_t i = 0; i < ntri; i++)
        if (keep[i])
            for (int k = 0; k < 3; k++) a->start[t[3 * i + k] + 1]++;
    for (uint32_t v = 0; v < nv; v++) a->start[v + 1] += a->start[v];
    uint32_t *fill = malloc(((size_t)nv + 1) * sizeof(uint32_t));
    if (!fill) { adj_free(a); return -1; }
    memcpy(fill, a->start, (size_t)nv * sizeof(uint32_t));
    for (size_t i = 0; i < ntri; i++) {
        if (!keep[i]) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t u = t[3 * i + k], p = fill[u]++;
            a->to[p] = t[3 * i + (k + 1) % 3];
            a->third[p] = t[3 * i + (k + 2) % 3];
            a->tri[p] = (uint32_t)i;
        }
    }
    free(fill);
    return 0;
}

/* An unused triangle with directed edge u->v (its third vertex in *w). */
static inline uint32_t adj_find(const adj *a, const uint8_t *used, const uint32_t *stamp, uint32_t trial, uint32_t u,
                                uint32_t v, uint32_t *w) {
    for (uint32_t p = a->start[u]; p < a->start[u + 1]; p++)
        if (a->to[p] == v && !used[a->tri[p]] && (!stamp || stamp[a->tri[p]] != trial)) {
            *w = a->third[p];
            return a->tri[p];
        }
    return NONE;
}

static uint8_t *keep_mask(const uint32_t *t, size_t ntri, uint32_t nv, size_t *nkeep) {
    uint8_t *keep = malloc(ntri ? ntri : 1);
    if (!keep) return NULL;
    size_t n = 0;
    for (size_t i = 0; i < ntri; i++) {
        uint32_t a = t[3 * i], b = t[3 * i + 1], c = t[3 * i + 2];
        keep[i] = a != b && b != c && a != c && a < nv && b < nv && c < nv;
        n += keep[i];
    }
    *nkeep = n;
    return keep;
}

size_t cg_stripify_bound(size_t ntri) { return ntri * 6 + 8; }

#define START_CANDIDATES 16

/* ---- strips ----------------------------------------------------------------------- */

typedef struct strip_ctx {
    const uint32_t *t;
    adj a;
    uint8_t *used;
    uint32_t *stamp;    /* trial marks */
    uint32_t trial;
    const uint32_t *rank; /* cache goal: position in the cache order, or NULL */
    uint32_t window;    /* cache goal: grow only into the next 'window' unused triangles of the order */
    const size_t *cursor; /* position of the first unused triangle in that order */
    int swaps;          /* allow one-index swaps */
    uint32_t *scratch;  /* dry-run output */
} strip_ctx;

/* Extend the strip out[0..q) forward: return the triangles added, the new
 * length in *nout.  Strip sequence position q (q >= 2) makes the triangle
 * (s[q-2], s[q-1], x) for even q and (s[q-1], s[q-2], x) for odd q.  When
 * the forced next triangle is taken but the one across the other new edge
 * (p, v) of the last triangle (p, u, v) is free, a swap turns the strip
 * there for one index: p, u, v becomes p, u, p, v (the triangle moves one
 * place and has its first two indices exchanged, so its winding is kept).
 * Dry runs (emit 0) mark with the current trial stamp, emitting marks used. */
static size_t extend(strip_ctx *s, int emit, uint32_t *out, size_t q, size_t *nout) {
    const uint32_t *stamp = emit ? NULL : s->stamp;
    size_t k = 0;
    for (;;) {
        uint32_t u = out[q - 2], v = out[q - 1], x;
        uint32_t nt = (q & 1) ? adj_find(&s->a, s->used, stamp, s->trial, v, u, &x)
                              : adj_find(&s->a, s->used, stamp, s->trial, u, v, &x);
        int swap = 0;
        if (nt == NONE && s->swaps && q >= 3) {
            /* after the swap the last two are (p, v) at positions q-1, q; the next goes to q+1 */
            uint32_t p = out[q - 3];
            nt = ((q + 1) & 1) ? adj_find(&s->a, s->used, stamp, s->trial, v, p, &x)
                               : adj_find(&s->a, s->used, stamp, s->trial, p, v, &x);
            swap = nt != NONE;
        }
        if (nt == NONE) break;
        if (s->rank && s->rank[nt] >= *s->cursor + s->window) break;
        if (emit) s->used[nt] = 1;
        else s->stamp[nt] = s->trial;
        if (swap) { out[q] = out[q - 1]; out[q - 1] = out[q - 3]; q++; }
        out[q++] = x;
        k++;
    }
    *nout = q;
    return k;
}

/* Grow a strip from triangle t0 rotated by r into out (n indices in *nout);
 * return its length in triangles.  (Growing backward from t0 as well, by
 * reversing the strip and extending it again, was measured: longer first
 * strips, more orphans later, +0.3% indices on horse.) */
static size_t grow(strip_ctx *s, uint32_t t0, int r, int emit, uint32_t *out, size_t *nout) {
    const uint32_t *t = s->t + 3 * (size_t)t0;
    size_t q = 0;
    out[q++] = t[r]; out[q++] = t[(r + 1) % 3]; out[q++] = t[(r + 2) % 3];
    s->trial++;
    if (emit) s->used[t0] = 1;
    else s->stamp[t0] = s->trial;
    return 1 + extend(s, emit, out, q, nout);
}

/* Best rotation of t0 by dry runs: most triangles per index. */
static int best_rotation(strip_ctx *s, uint32_t t0, double *score_out) {
    double best = -1;
    int br = 0;
    for (int r = 0; r < 3; r++) {
        size_t n;
        size_t len = grow(s, t0, r, 0, s->scratch, &n);
        double score = (double)len / (double)(n + 1);
        if (score > best) { best = score; br = r; }
    }
    if (score_out) *score_out = best;
    return br;
}

/* Append one strip (in tmp, n indices) to out: restart or degenerate join. */
static void append_strip(uint32_t *out, size_t *no, const uint32_t *tmp, size_t n, int no_restart, size_t nstrips) {
    if (nstrips > 0) {
        if (!no_restart) out[(*no)++] = CG_STRIP_RESTART;
        else {
            uint32_t last = out[*no - 1];
            int odd = (*no & 1) != 0;
            out[(*no)++] = last;
            out[(*no)++] = tmp[0];
            if (odd) out[(*no)++] = tmp[0];
        }
    }
    memcpy(out + *no, tmp, n * sizeof *tmp);
    *no += n;
}

size_t cg_stripify(const uint32_t *tris, size_t ntri, uint32_t nv, const cg_strip_options *opt, uint32_t *out,
                   size_t *nstrips_out, cg_error *err) {
    static const cg_strip_options defaults;
    if (!opt) opt = &defaults;
    if (err) err->code = CG_OK;
    if (nstrips_out) *nstrips_out = 0;
    size_t nkeep;
    strip_ctx s;
    memset(&s, 0, sizeof s);
    s.t = tris;
    uint8_t *keep = keep_mask(tris, ntri, nv, &nkeep);
    uint32_t *order = NULL, *rank = NULL, *tmp = NULL, *bucket = NULL, *cnt = NULL;
    size_t no = 0, nstrips = 0;
    if (!keep || adj_build(&s.a, tris, ntri, nv, keep)) goto oom;
    s.used = malloc(ntri ? ntri : 1);
    s.stamp = calloc(ntri ? ntri : 1, sizeof(uint32_t));
    tmp = malloc((2 * ntri + 4) * sizeof(uint32_t));
    s.scratch = malloc((2 * ntri + 4) * sizeof(uint32_t));
    s.swaps = 1;
    if (!s.used || !s.stamp || !tmp || !s.scratch) goto oom;
    for (size_t i = 0; i < ntri; i++) s.used[i] = !keep[i];

    if (opt->goal == CG_STRIP_FOR_CACHE) {
        unsigned cs = opt->cache_size ? opt->cache_size : 16;
        order = malloc((ntri ? ntri : 1) * 3 * sizeof(uint32_t));
        rank = malloc((ntri ? ntri : 1) * sizeof(uint32_t));
        uint32_t *ot = malloc((ntri ? ntri : 1) * 3 * sizeof(uint32_t));
        if (!order || !rank || !ot) { free(ot); goto oom; }
        /* optimise the order of the kept triangles, then rank the originals */
        size_t k = 0;
        uint32_t *orig = malloc((nkeep ? nkeep : 1) * sizeof(uint32_t));
        if (!orig) { free(ot); goto oom; }
        for (size_t i = 0; i < ntri; i++)
            if (keep[i]) { memcpy(ot + 3 * k, tris + 3 * i, 12); orig[k++] = (uint32_t)i; }
        /* the optimiser permutes triangles; find which by a tag in an extra pass */
        uint32_t *perm = malloc((nkeep ? nkeep : 1) * sizeof(uint32_t));
        if (!perm) { free(ot); free(orig); goto oom; }
        cg_error e2 = {0};
        if (cg_optimize_vertex_cache_perm(ot, nkeep, nv, cs, perm, &e2) != CG_OK) {
            free(ot); free(orig); free(perm);
            goto oom;
        }
        for (size_t i = 0; i < nkeep; i++) {
            order[i] = orig[perm[i]];
            rank[orig[perm[i]]] = (uint32_t)i;
        }
        free(ot); free(orig); free(perm);
        s.rank = rank;
        /* measured (FIFO 16, meshopt_analyzeVertexCache): window 5 keeps the
         * strips' ACMR within 0.3% of the list order's and under
         * meshopt_optimizeVertexCache on every mesh tried (bunny_npm_lowres
         * 0.663 vs 0.666, horse 0.666 vs 0.681) at 2.36-2.41 indices per
         * triangle; 8 gave 2.14 but 0.671 vs 0.666 on bunny_npm_lowres */
        s.window = 5;
        size_t i = 0;
        s.cursor = &i;
        for (i = 0; i < nkeep; i++) {
            uint32_t t0 = order[i];
            if (s.used[t0]) continue;
            int r = best_rotation(&s, t0, NULL);
            size_t n = 0;
            grow(&s, t0, r, 1, tmp, &n);
            append_strip(out, &no, tmp, n, opt->no_restart, nstrips++);
        }
    } else {
        /* bucket queue on unused-neighbour counts (0..3), lazily updated */
        cnt = malloc((ntri ? ntri : 1) * sizeof(uint32_t));
        bucket = malloc((4 * ntri + 4 * 3 * ntri + 4) * sizeof(uint32_t));
        if (!cnt || !bucket) goto oom;
        for (size_t i = 0; i < ntri; i++) {
            cnt[i] = 0;
            if (!keep[i]) continue;
            for (int k = 0; k < 3; k++) {
                uint32_t u = tris[3 * i + k], v = tris[3 * i + (k + 1) % 3];
                for (uint32_t p = s.a.start[v]; p < s.a.start[v + 1]; p++)
                    if (s.a.to[p] == u && s.a.tri[p] != i) cnt[i]++;
            }
            if (cnt[i] > 3) cnt[i] = 3;
        }
        /* four stacks in one array: entries (tri) pushed with its count at push time */
        size_t cap = 4 * ntri + 4 * 3 * ntri + 4, top[4] = {0, 0, 0, 0};
        size_t per = cap / 4;
        uint32_t *stk[4] = {bucket, bucket + per, bucket + 2 * per, bucket + 3 * per};
        /* push in reverse so that equal counts pop in input order */
        for (size_t i = ntri; i-- > 0;)
            if (keep[i]) stk[cnt[i]][top[cnt[i]]++] = (uint32_t)i;
        for (;;) {
            uint32_t t0 = NONE;
            for (int b = 0; b < 4 && t0 == NONE; b++)
                while (top[b]) {
                    uint32_t c = stk[b][--top[b]];
                    if (!s.used[c] && cnt[c] == (uint32_t)b) { t0 = c; break; }
                }
            if (t0 == NONE) break;
            /* among up to START_CANDIDATES starts of that fewest-free-neighbours
             * bucket, take the one whose best strip has the most triangles per
             * index (measured on horse: 1.258 indices per triangle with 1
             * candidate, 1.249 with 8 and 16; 16 also on bear, bunny00, homer) */
            int b0 = (int)cnt[t0], ncand = 0;
            uint32_t cands[START_CANDIDATES];
            double bs;
            int r = best_rotation(&s, t0, &bs);
            while (ncand + 1 < START_CANDIDATES && top[b0]) {
                uint32_t c = stk[b0][--top[b0]];
                if (s.used[c] || cnt[c] != (uint32_t)b0) continue;
                double sc;
                int rc = best_rotation(&s, c, &sc);
                cands[ncand++] = c;
                if (sc > bs) { bs = sc; cands[ncand - 1] = t0; t0 = c; r = rc; }
            }
            /* the others go back, in their order */
            for (int i = ncand; i-- > 0;) stk[b0][top[b0]++] = cands[i];
            size_t n = 0;
            grow(&s, t0, r, 1, tmp, &n);
            append_strip(out, &no, tmp, n, opt->no_restart, nstrips++);
            /* neighbours of the strip's triangles lose a free neighbour */
            for (size_t j = 0; j + 2 < n; j++) {
                uint32_t q[3] = {tmp[j], tmp[j + 1], tmp[j + 2]};
                for (int e = 0; e < 3; e++) {
                    uint32_t u = q[e], v = q[(e + 1) % 3];
                    for (int dir = 0; dir < 2; dir++) {
                        uint32_t from = dir ? v : u, to = dir ? u : v;
                        for (uint32_t p = s.a.start[from]; p < s.a.start[from + 1]; p++) {
                            uint32_t nt = s.a.tri[p];
                            if (s.a.to[p] != to || s.used[nt] || cnt[nt] == 0) continue;
                            cnt[nt]--;
                            if (top[cnt[nt]] < per) stk[cnt[nt]][top[cnt[nt]]++] = nt;
                        }
                    }
                }
            }
        }
    }
    if (nstrips_out) *nstrips_out = nstrips;
done:
    free(keep); adj_free(&s.a); free(s.used); free(s.stamp); free(s.scratch); free(tmp); free(order); free(rank);
    free(bucket); free(cnt);
    return no;
oom:
    cg_error_set(err, CG_ERR_NOMEM, "stripify: out of memory for %zu triangles", ntri);
    no = 0;
    goto done;
}

size_t cg_unstripify(const uint32_t *s, size_t n, uint32_t *out) {
    size_t nt = 0, k = 0;
    uint32_t a = 0, b = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t v = s[i];
        if (v == CG_STRIP_RESTART) { k = 0; continue; }
        if (k >= 2) {
            uint32_t t0 = (k & 1) ? b : a, t1 = (k & 1) ? a : b;
            if (t0 != t1 && t1 != v && t0 != v) {
                out[3 * nt] = t0; out[3 * nt + 1] = t1; out[3 * nt + 2] = v;
                nt++;
            }
        }
        a = b; b = v;
        k++;
    }
    return nt;
}

/* ---- fans ------------------------------------------------------------------------- */

size_t cg_fanify(const uint32_t *tris, size_t ntri, uint32_t nv, uint32_t *out, size_t *nfans_out, cg_error *err) {
    if (err) err->code = CG_OK;
    size_t nkeep, no = 0, nfans = 0;
    adj a;
    memset(&a, 0, sizeof a);
    uint8_t *keep = keep_mask(tris, ntri, nv, &nkeep), *used = NULL;
    uint32_t *fw = NULL, *bw = NULL;
    if (!keep || adj_build(&a, tris, ntri, nv, keep)) goto oom;
    used = malloc(ntri ? ntri : 1);
    fw = malloc((ntri + 2) * sizeof(uint32_t));
    bw = malloc((ntri + 2) * sizeof(uint32_t));
    if (!used || !fw || !bw) goto oom;
    for (size_t i = 0; i < ntri; i++) used[i] = !keep[i];
    for (size_t i = 0; i < ntri; i++) {
        if (used[i]) continue;
        /* pick the corner whose fan is longest: count without marking by a second pass */
        int best = 0;
        size_t blen = 0;
        for (int r = 0; r < 3; r++) {
            uint32_t c = tris[3 * i + r], first = tris[3 * i + (r + 1) % 3], last = tris[3 * i + (r + 2) % 3], x;
            size_t len = 1;
            used[i] = 1;
            /* mark temporarily with 2 and undo */
            uint32_t cur = last, t;
            while ((t = adj_find(&a, used, NULL, 0, c, cur, &x)) != NONE && len < ntri) { used[t] = 2; fw[len++] = t; cur = x; }
            size_t lf = len;
            cur = first;
            while ((t = adj_find(&a, used, NULL, 0, cur, c, &x)) != NONE && len < ntri) {
                used[t] = 2; fw[len++] = t;
                /* triangle (c, x', cur) holds cur->c; its third vertex precedes cur */
                cur = x;
            }
            for (size_t j = 1; j < len; j++) used[fw[j]] = 0;
            used[i] = 0;
            (void)lf;
            if (len > blen) { blen = len; best = r; }
        }
        uint32_t c = tris[3 * i + best], first = tris[3 * i + (best + 1) % 3], last = tris[3 * i + (best + 2) % 3], x, t;
        used[i] = 1;
        size_t nf = 0, nb = 0;
        fw[nf++] = first; fw[nf++] = last;
        uint32_t cur = last;
        while ((t = adj_find(&a, used, NULL, 0, c, cur, &x)) != NONE) { used[t] = 1; fw[nf++] = x; cur = x; }
        cur = first;
        while ((t = adj_find(&a, used, NULL, 0, cur, c, &x)) != NONE) { used[t] = 1; bw[nb++] = x; cur = x; }
        if (nfans++) out[no++] = CG_STRIP_RESTART;
        out[no++] = c;
        for (size_t j = nb; j-- > 0;) out[no++] = bw[j];
        for (size_t j = 0; j < nf; j++) out[no++] = fw[j];
    }
    if (nfans_out) *nfans_out = nfans;
done:
    free(keep); adj_free(&a); free(used); free(fw); free(bw);
    return no;
oom:
    cg_error_set(err, CG_ERR_NOMEM, "fanify: out of memory for %zu triangles", ntri);
    no = 0;
    goto done;
}

size_t cg_unfanify(const uint32_t *f, size_t n, uint32_t *out) {
    size_t nt = 0, k = 0;
    uint32_t c = 0, b = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t v = f[i];
        if (v == CG_STRIP_RESTART) { k = 0; continue; }
        if (k == 0) c = v;
        else if (k >= 2 && c != b && b != v && c != v) {
            out[3 * nt] = c; out[3 * nt + 1] = b; out[3 * nt + 2] = v;
            nt++;
        }
        b = v;
        k++;
    }
    return nt;
}

/* ---- vertex cache ----------------------------------------------------------------- */

void cg_vcache_analyze(const uint32_t *t, size_t ntri, uint32_t nv, unsigned cache_size, double *acmr, double *atvr) {
    if (!cache_size) cache_size = 16;
    uint32_t *stamp = malloc(((size_t)nv + 1) * sizeof *stamp);
    uint8_t *seen = calloc((size_t)nv + 1, 1);
    size_t misses = 0, unique = 0;
    if (!stamp || !seen) { free(stamp); free(seen); if (acmr) *acmr = NAN; if (atvr) *atvr = NAN; return; }
    /* FIFO: a vertex is cached while fewer than cache_size misses followed its own */
    for (size_t i = 0; i < 3 * ntri; i++) {
        uint32_t v = t[i];
        if (v >= nv) continue;
        if (!seen[v]) { seen[v] = 1; unique++; stamp[v] = (uint32_t)misses; misses++; continue; }
        if (misses - stamp[v] >= cache_size) { stamp[v] = (uint32_t)misses; misses++; }
    }
    if (acmr) *acmr = ntri ? (double)misses / ntri : 0;
    if (atvr) *atvr = unique ? (double)misses / unique : 0;
    free(stamp);
    free(seen);
}

#define MAX_CACHE 64

/* Forsyth-style scores, tuned for the FIFO cache that is measured (and that
 * hardware has) rather than Forsyth's LRU.  The simulated cache is a FIFO:
 * a hit leaves a vertex where it is, misses enter at the front.  Scores are
 * looked up by FIFO position over a window a little longer than the cache
 * (cache_size + cache_size / 8: vertices just pushed out are still next to
 * the front), 0.75 for the last triangle's vertices and the three newest,
 * then (1 - x)^0.25 decay, plus 4 / sqrt(remaining valence).  These came
 * from a small grid search (window, decay power, last-triangle score,
 * valence scale and power) scored with meshopt_analyzeVertexCache, FIFO 16,
 * on horse, bun_zipper, cgal_bear, cgal_camel, and held on homer,
 * cheburashka, fandisk, spot, bunny00 and the full dragon: 0.655-0.679
 * ACMR, 1-4% under meshopt_optimizeVertexCache on each; the LRU model with
 * linear decay and 2 / sqrt(valence) gave 0.693-0.711. */
typedef struct vc_score {
    float pos[MAX_CACHE + 4]; /* by FIFO position; unused past the window */
    float val[64];            /* by remaining valence (clamped to 63) */
    unsigned window;
} vc_score;

static void vc_score_init(vc_score *sc, unsigned cs) {
    unsigned w = cs + cs / 8;
    if (w > MAX_CACHE) w = MAX_CACHE;
    sc->window = w;
    for (unsigned i = 0; i < MAX_CACHE + 4; i++)
        sc->pos[i] = i >= w ? 0.0f : i < 3 ? 0.75f : powf(1.0f - (float)(i - 3) / (float)(w - 3), 0.25f);
    sc->val[0] = 0.0f;
    for (unsigned l = 1; l < 64; l++) sc->val[l] = 4.0f / sqrtf((float)l);
}

static inline float vscore(const vc_score *sc, int pos, uint32_t live) {
    if (live == 0) return -1.0f;
    return (pos >= 0 ? sc->pos[pos] : 0.0f) + sc->val[live < 63 ? live : 63];
}

cg_result cg_optimize_vertex_cache_perm(const uint32_t *tris, size_t ntri, uint32_t nv, unsigned cs, uint32_t *perm,
                                        cg_error *err) {
    if (!cs) cs = 16;
    if (cs < 4) cs = 4;
    if (cs > MAX_CACHE - 8) cs = MAX_CACHE - 8;
    vc_score sc;
    vc_score_init(&sc, cs);
    const uint32_t w = sc.window;
    uint32_t *start = calloc((size_t)nv + 2, sizeof *start), *list = malloc((3 * ntri + 1) * sizeof *list);
    uint32_t *live = calloc((size_t)nv + 1, sizeof *live);
    float *vs = malloc(((size_t)nv + 1) * sizeof *vs);
    int32_t *cpos = malloc(((size_t)nv + 1) * sizeof *cpos);
    uint8_t *done = calloc(ntri + 1, 1);
    if (!start || !list || !live || !vs || !cpos || !done) {
        free(start); free(list); free(live); free(vs); free(cpos); free(done);
        return cg_error_set(err, CG_ERR_NOMEM, "vertex cache: out of memory for %zu triangles", ntri);
    }
    for (size_t i = 0; i < 3 * ntri; i++) live[tris[i]]++;
    for (uint32_t v = 0; v < nv; v++) start[v + 1] = start[v] + live[v];
    {
        uint32_t *fill = (uint32_t *)cpos; /* reuse as scratch */
        for (uint32_t v = 0; v < nv; v++) fill[v] = start[v];
        for (size_t i = 0; i < 3 * ntri; i++) list[fill[tris[i]]++] = (uint32_t)(i / 3);
    }
    for (uint32_t v = 0; v < nv; v++) { cpos[v] = -1; vs[v] = vscore(&sc, -1, live[v]); }
    uint32_t cache[MAX_CACHE + 4], nc = 0, ncache[MAX_CACHE + 4];
    size_t cursor = 0;
    uint32_t best = ntri ? 0 : NONE;
    float bests = -1;
    for (size_t i = 0; i < ntri; i++) {
        float s = vs[tris[3 * i]] + vs[tris[3 * i + 1]] + vs[tris[3 * i + 2]];
        if (s > bests) { bests = s; best = (uint32_t)i; }
    }
    for (size_t emitted = 0; emitted < ntri; emitted++) {
        if (best == NONE) {
            /* nothing live around the cache: continue in input order */
            while (cursor < ntri && done[cursor]) cursor++;
            best = (uint32_t)cursor;
        }
        uint32_t t = best;
        const uint32_t *c = tris + 3 * (size_t)t;
        done[t] = 1;
        perm[emitted] = t;
        /* drop t from its vertices' live lists */
        for (int k = 0; k < 3; k++) {
            uint32_t v = c[k];
            uint32_t *l = list + start[v];
            for (uint32_t j = 0; j < live[v]; j++)
                if (l[j] == t) { l[j] = l[live[v] - 1]; break; }
            live[v]--;
        }
        /* FIFO: t's vertices outside the window enter at the front, the rest keep their order */
        uint32_t m = 0;
        for (int k = 0; k < 3; k++) {
            uint32_t v = c[k];
            if (cpos[v] >= 0) continue;
            int dup = 0;
            for (uint32_t j = 0; j < m; j++) dup |= ncache[j] == v;
            if (!dup) ncache[m++] = v;
        }
        for (uint32_t j = 0; j < nc; j++) ncache[m++] = cache[j];
        /* positions and scores; vertices pushed out of the window get position -1 */
        for (uint32_t j = 0; j < m; j++) {
            uint32_t v = ncache[j];
            cpos[v] = j < w ? (int32_t)j : -1;
            vs[v] = vscore(&sc, cpos[v], live[v]);
        }
        /* the last triangle's vertices score as the newest, wherever they sit */
        for (int k = 0; k < 3; k++) vs[c[k]] = vscore(&sc, cpos[c[k]] >= 0 ? 0 : -1, live[c[k]]);
        best = NONE;
        bests = -1;
        for (uint32_t j = 0; j < m; j++) {
            uint32_t v = ncache[j];
            const uint32_t *l = list + start[v];
            for (uint32_t q = 0; q < live[v]; q++) {
                const uint32_t *u = tris + 3 * (size_t)l[q];
                float s = vs[u[0]] + vs[u[1]] + vs[u[2]];
                if (s > bests) { bests = s; best = l[q]; }
            }
        }
        nc = m < w ? m : w;
        memcpy(cache, ncache, nc * sizeof *cache);
    }
    free(start); free(list); free(live); free(vs); free(cpos); free(done);
    return CG_OK;
}

cg_result cg_optimize_vertex_cache(const uint32_t *tris, size_t ntri, uint32_t nv, unsigned cache_size, uint32_t *out,
                                   cg_error *err) {
    uint32_t *perm = malloc((ntri + 1) * sizeof *perm), *copy = malloc((3 * ntri + 1) * sizeof *copy);
    if (!perm || !copy) {
        free(perm); free(copy);
        return cg_error_set(err, CG_ERR_NOMEM, "vertex cache: out of memory for %zu triangles", ntri);
    }
    memcpy(copy, tris, 3 * ntri * sizeof *copy);
    cg_result rc = cg_optimize_vertex_cache_perm(copy, ntri, nv, cache_size, perm, err);
    if (rc == CG_OK)
        for (size_t i = 0; i < ntri; i++) memcpy(out + 3 * i, copy + 3 * (size_t)perm[i], 3 * sizeof *out);
    free(perm); free(copy);
    return rc;
}

/* ---- PLY tristrips writer ---------------------------------------------------------- */

cg_result cg_write_ply_tristrips(const cg_mesh *m, const uint32_t *strip, size_t n, FILE *f,
                                 const cg_write_options *opt, cg_error *err) {
    static const uint32_t none[1];
    cg_write_options o = {0};
    if (opt) o = *opt;
    o.tristrips = strip ? strip : none; /* an empty list is still a strip element */
    o.ntristrips = n;
    return cg_write_ply(m, f, &o, err); /* the PLY writer owns the layout */
}
