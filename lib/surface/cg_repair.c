/* cg_repair.c - the repair pipeline (see cg_repair.h for the steps).
 *
 * Everything but the split works on the triangle set with "wid", the
 * position-weld id of every vertex (cg_weld_exact), and an edge table built
 * by bucketing half-edges by their smaller wid: no per-element allocation,
 * a few linear passes per step. */
#include "cg_repair.h"

#include "cg_bvh.h"
#include "cg_distance.h"
#include "cg_geom.h"
#include "cg_he.h"
#include "cg_triangulate.h"
#include "cg_uf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NONE UINT32_MAX

#define CG_REPAIR_RESOLVE_MAX_FACES 100000u
#define CG_REPAIR_RESOLVE_MAX_PAIRS 1000u
#define CG_REPAIR_SELFINT_BUDGET 10.0 /* seconds for the cut-and-refill tries */
/* The exact arrangement costs about 0.2 ms per pair (cycloidal's 53657
 * pairs: 10 s): beyond this many the union is not tried. */
#define CG_REPAIR_UNION_MAX_PAIRS 150000u

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void *xmalloc(size_t n) { return malloc(n ? n : 1); }
static void *xcalloc(size_t n, size_t s) { return calloc(n ? n : 1, s ? s : 1); }

/* ---- working state --------------------------------------------------------- */

typedef struct work {
    cg_mesh *m;          /* all triangles */
    uint32_t *wid;       /* nv: position class (smallest vertex index) */
    uint8_t *dead;       /* nf: face removed, compacted by compact_faces */
    double diag;
    int strict_budget;   /* the retry: no step may run past the deadline */
    int budget_hit;      /* a step stopped (or skipped a try) for its time budget */
} work;

static cg_result nomem(cg_error *err, const char *what) {
    return cg_error_set(err, CG_ERR_NOMEM, "repair: out of memory (%s)", what);
}

static cg_result refresh_wid(work *w, cg_error *err) {
    free(w->wid);
    w->wid = xmalloc((size_t)w->m->nv * sizeof *w->wid);
    if (!w->wid) return nomem(err, "weld ids");
    cg_weld_exact(w->m->pos, w->m->nv, w->wid);
    return CG_OK;
}

static cg_result reset_dead(work *w, cg_error *err) {
    free(w->dead);
    w->dead = xcalloc(w->m->nf, 1);
    return w->dead ? CG_OK : nomem(err, "face flags");
}

/* Remove dead faces (keeping group/material in step). */
static void compact_faces(work *w) {
    cg_mesh *m = w->m;
    uint32_t k = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        if (w->dead[f]) continue;
        if (k != f) {
            memmove(m->corners + 3 * (size_t)k, m->corners + 3 * (size_t)f, 3 * sizeof(uint32_t));
            if (m->group) m->group[k] = m->group[f];
            if (m->material) m->material[k] = m->material[f];
        }
        k++;
    }
    m->nf = k;
    m->ncorners = 3 * k;
    memset(w->dead, 0, m->nf ? m->nf : 1);
}

static double tri_area2(const float *pos, const uint32_t *c, double n[3]) {
    const float *a = pos + 3 * (size_t)c[0], *b = pos + 3 * (size_t)c[1], *d = pos + 3 * (size_t)c[2];
    double u[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
    double v[3] = {(double)d[0] - a[0], (double)d[1] - a[1], (double)d[2] - a[2]};
    double x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    if (n) { n[0] = x[0]; n[1] = x[1]; n[2] = x[2]; }
    return sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
}

static double dist2(const float *a, const float *b) {
    double x = (double)a[0] - b[0], y = (double)a[1] - b[1], z = (double)a[2] - b[2];
    return x * x + y * y + z * z;
}

/* ---- edge table ------------------------------------------------------------ */

/* Half-edge h = 3f+k runs from corner k to corner k+1 of face f.  Half-edges
 * of the same undirected wid edge are contiguous in ord[start[e]..start[e+1]). */
typedef struct emap {
    uint32_t ne;
    uint32_t *ord;   /* half-edges grouped by edge */
    uint32_t *start; /* ne+1 */
    uint32_t *edge;  /* 3*nf: edge of each half-edge, NONE if unused */
    uint32_t *vend;  /* nv: end in ord of the half-edges whose smaller wid is v */
} emap;

static void emap_free(emap *e) {
    free(e->ord); free(e->start); free(e->edge); free(e->vend);
    memset(e, 0, sizeof *e);
}

static inline uint32_t h_from(const work *w, uint32_t h) { return w->wid[w->m->corners[h]]; }
static inline uint32_t h_to(const work *w, uint32_t h) {
    uint32_t f = h / 3, k = h % 3;
    return w->wid[w->m->corners[3 * f + (k + 1) % 3]];
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static cg_result emap_build(emap *e, const work *w, cg_error *err) {
    const cg_mesh *m = w->m;
    size_t nh = 3 * (size_t)m->nf;
    memset(e, 0, sizeof *e);
    uint32_t *cnt = xcalloc((size_t)m->nv + 1, sizeof *cnt);
    uint64_t *key = xmalloc(nh * sizeof *key);
    e->edge = xmalloc(nh * sizeof *e->edge);
    e->ord = xmalloc(nh * sizeof *e->ord);
    e->start = xmalloc((nh + 1) * sizeof *e->start);
    if (!cnt || !key || !e->edge || !e->ord || !e->start) {
        free(cnt); free(key); emap_free(e);
        return nomem(err, "edge table");
    }
    for (size_t h = 0; h < nh; h++) {
        e->edge[h] = NONE;
        if (w->dead[h / 3]) continue;
        uint32_t a = h_from(w, (uint32_t)h), b = h_to(w, (uint32_t)h);
        if (a == b) continue;
        cnt[(a < b ? a : b) + 1]++;
    }
    for (uint32_t v = 0; v < m->nv; v++) cnt[v + 1] += cnt[v];
    size_t used = cnt[m->nv];
    for (size_t h = 0; h < nh; h++) {
        if (w->dead[h / 3]) continue;
        uint32_t a = h_from(w, (uint32_t)h), b = h_to(w, (uint32_t)h);
        if (a == b) continue;
        uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
        key[cnt[lo]++] = (uint64_t)hi << 32 | h;
    }
    /* cnt[v] is now the end of bucket v; sort each bucket by hi. */
    size_t s = 0;
    for (uint32_t v = 0; v < m->nv; v++) {
        size_t end = cnt[v], len = end - s;
        if (len > 1) {
            if (len <= 24) {
                for (size_t i = s + 1; i < end; i++) {
                    uint64_t x = key[i];
                    size_t j = i;
                    while (j > s && key[j - 1] > x) { key[j] = key[j - 1]; j--; }
                    key[j] = x;
                }
            } else {
                qsort(key + s, len, sizeof *key, cmp_u64);
            }
        }
        for (size_t i = s; i < end; i++) {
            uint32_t h = (uint32_t)key[i];
            if (i == s || (key[i] >> 32) != (key[i - 1] >> 32)) e->start[e->ne++] = (uint32_t)i;
            e->ord[i] = h;
            e->edge[h] = e->ne - 1;
        }
        s = end;
    }
    e->start[e->ne] = (uint32_t)used;
    e->vend = cnt;
    free(key);
    return CG_OK;
}

static inline uint32_t emap_count(const emap *e, uint32_t ed) { return e->start[ed + 1] - e->start[ed]; }

/* comp[f] = component root of each live face (edge-connected through any
 * edge); NONE for dead faces. */
static cg_result components(const work *w, const emap *e, uint32_t *comp, cg_error *err) {
    (void)err;
    uint32_t nf = w->m->nf;
    cg_uf_init(comp, nf);
    for (uint32_t ed = 0; ed < e->ne; ed++)
        for (uint32_t i = e->start[ed] + 1; i < e->start[ed + 1]; i++)
            cg_uf_union(comp, e->ord[e->start[ed]] / 3, e->ord[i] / 3);
    for (uint32_t f = 0; f < nf; f++) comp[f] = w->dead[f] ? NONE : cg_uf_find(comp, f);
    return CG_OK;
}

/* ---- triangulate ----------------------------------------------------------- */

/* The library's one triangulation (cg_triangulate.h): ear clipping in the
 * polygon's plane, exact orientation, n-2 triangles per polygon, groups and
 * materials kept. */
cg_result cg_repair_triangulate(cg_mesh *m, uint32_t *polygons, cg_error *err) {
    if (polygons) *polygons = 0;
    if (!m->offsets) return CG_OK;
    cg_tri_stats st;
    cg_result rc = cg_mesh_triangulate(m, m, &st, err);
    if (rc == CG_ERR_NOMEM) return nomem(err, "triangulation");
    if (rc != CG_OK) return rc;
    if (polygons) *polygons = st.polygons;
    return CG_OK;
}

/* ---- vertex compaction ----------------------------------------------------- */

/* Keep vertices where keep[v] (or referenced ones when keep is NULL) and
 * those merged: map[v] = the vertex v becomes (may be another vertex).
 * Returns the number of vertices removed. */
static cg_result remap_vertices(cg_mesh *m, const uint32_t *map, uint32_t *removed, cg_error *err) {
    uint32_t nv = m->nv;
    uint32_t *used = xcalloc(nv, sizeof *used);
    if (!used) return nomem(err, "vertex map");
    for (uint32_t i = 0; i < m->ncorners; i++) {
        uint32_t v = map ? map[m->corners[i]] : m->corners[i];
        m->corners[i] = v;
        used[v] = 1;
    }
    uint32_t k = 0;
    for (uint32_t v = 0; v < nv; v++) {
        if (!used[v]) { used[v] = NONE; continue; }
        if (k != v) {
            memcpy(m->pos + 3 * (size_t)k, m->pos + 3 * (size_t)v, 3 * sizeof(float));
            if (m->nrm) memcpy(m->nrm + 3 * (size_t)k, m->nrm + 3 * (size_t)v, 3 * sizeof(float));
            if (m->uv) memcpy(m->uv + 2 * (size_t)k, m->uv + 2 * (size_t)v, 2 * sizeof(float));
            if (m->col) memcpy(m->col + 4 * (size_t)k, m->col + 4 * (size_t)v, 4 * sizeof(float));
        }
        used[v] = k++;
    }
    for (uint32_t i = 0; i < m->ncorners; i++) m->corners[i] = used[m->corners[i]];
    m->nv = k;
    if (removed) *removed = nv - k;
    free(used);
    return CG_OK;
}

/* ---- weld ------------------------------------------------------------------ */

static int same_attrs(const cg_mesh *m, uint32_t a, uint32_t b) {
    if (m->nrm && memcmp(m->nrm + 3 * (size_t)a, m->nrm + 3 * (size_t)b, 3 * sizeof(float))) return 0;
    if (m->uv && memcmp(m->uv + 2 * (size_t)a, m->uv + 2 * (size_t)b, 2 * sizeof(float))) return 0;
    if (m->col && memcmp(m->col + 4 * (size_t)a, m->col + 4 * (size_t)b, 4 * sizeof(float))) return 0;
    return 1;
}

/* Merge vertices with equal position and equal attributes.  Vertices of a
 * class are chained (next) so each is compared with the class' distinct
 * members only. */
static cg_result weld_exact_attrs(work *w, uint32_t *welded, cg_error *err) {
    cg_mesh *m = w->m;
    uint32_t nv = m->nv;
    uint32_t *map = xmalloc((size_t)nv * sizeof *map), *head = xmalloc((size_t)nv * sizeof *head);
    uint32_t *nxt = xmalloc((size_t)nv * sizeof *nxt);
    if (!map || !head || !nxt) { free(map); free(head); free(nxt); return nomem(err, "weld"); }
    for (uint32_t v = 0; v < nv; v++) head[v] = NONE;
    uint32_t merged = 0;
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t r = w->wid[v], hit = NONE, steps = 0;
        for (uint32_t u = head[r]; u != NONE && steps < 64; u = nxt[u], steps++)
            if (same_attrs(m, u, v)) { hit = u; break; }
        if (hit != NONE) { map[v] = hit; merged++; continue; }
        map[v] = v;
        nxt[v] = head[r];
        head[r] = v;
    }
    free(head); free(nxt);
    cg_result rc = CG_OK;
    if (merged) {
        /* -0 and +0 weld together: make the kept vertex's position the rep's. */
        rc = remap_vertices(m, map, NULL, err);
    }
    free(map);
    *welded = merged;
    if (rc == CG_OK) rc = refresh_wid(w, err);
    return rc;
}

/* Snap boundary vertices within tol of each other onto one position.  Only
 * boundary vertices move: closed regions are never touched, so fine detail
 * survives; a crack's two sides are both boundary.  Grid hash with cell =
 * tol, union-find, the representative is the class' smallest wid. */
/* floor(c) as a grid index; far-off cells (a coordinate 1e30 tolerances
 * away) share the clamped index: the distance test sorts them out, and the
 * cast never overflows. */
static int64_t cell_index(double c) {
    c = floor(c);
    return c < -4e18 ? (int64_t)-4e18 : c > 4e18 ? (int64_t)4e18 : (int64_t)c;
}

static cg_result weld_tolerance(work *w, double tol, uint32_t *moved, cg_error *err) {
    cg_mesh *m = w->m;
    *moved = 0;
    if (!(tol > 0)) return CG_OK;
    emap e;
    cg_result rc = emap_build(&e, w, err);
    if (rc != CG_OK) return rc;
    uint32_t nv = m->nv;
    uint8_t *bnd = xcalloc(nv, 1);
    uint32_t *cand = xmalloc((size_t)nv * sizeof *cand);
    uint32_t *par = xmalloc((size_t)nv * sizeof *par);
    if (!bnd || !cand || !par) { free(bnd); free(cand); free(par); emap_free(&e); return nomem(err, "weld"); }
    for (uint32_t ed = 0; ed < e.ne; ed++)
        if (emap_count(&e, ed) == 1) {
            uint32_t h = e.ord[e.start[ed]];
            bnd[h_from(w, h)] = bnd[h_to(w, h)] = 1;
        }
    emap_free(&e);
    uint32_t nc = 0;
    for (uint32_t v = 0; v < nv; v++) {
        par[v] = v;
        if (bnd[v] && w->wid[v] == v) cand[nc++] = v;
    }
    /* hash cells */
    uint32_t cap = 1;
    while (cap < 2 * nc + 2) cap <<= 1;
    uint64_t *ckey = xmalloc((size_t)cap * sizeof *ckey);
    uint32_t *chead = xmalloc((size_t)cap * sizeof *chead);
    uint32_t *cnext = xmalloc((size_t)(nc ? nc : 1) * sizeof *cnext);
    if (!ckey || !chead || !cnext) {
        free(bnd); free(cand); free(par); free(ckey); free(chead); free(cnext);
        return nomem(err, "weld grid");
    }
    for (uint32_t i = 0; i < cap; i++) chead[i] = NONE;
#define CELL(x) cell_index((x) / tol)
#define CKEY(i, j, k) (((uint64_t)((i) & 0x1fffff) << 42) | ((uint64_t)((j) & 0x1fffff) << 21) | (uint64_t)((k) & 0x1fffff))
    for (uint32_t i = 0; i < nc; i++) {
        const float *p = m->pos + 3 * (size_t)cand[i];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) { cnext[i] = NONE; continue; }
        uint64_t k = CKEY(CELL(p[0]), CELL(p[1]), CELL(p[2]));
        uint32_t s = (uint32_t)((k * 0x9E3779B97F4A7C15ull) >> 40) & (cap - 1);
        while (chead[s] != NONE && ckey[s] != k) s = (s + 1) & (cap - 1);
        ckey[s] = k;
        cnext[i] = chead[s];
        chead[s] = i;
    }
    double t2 = tol * tol;
    for (uint32_t i = 0; i < nc; i++) {
        const float *p = m->pos + 3 * (size_t)cand[i];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) continue;
        int64_t cx = CELL(p[0]), cy = CELL(p[1]), cz = CELL(p[2]);
        for (int dx = -1; dx <= 1; dx++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dz = -1; dz <= 1; dz++) {
                    uint64_t k = CKEY(cx + dx, cy + dy, cz + dz);
                    uint32_t s = (uint32_t)((k * 0x9E3779B97F4A7C15ull) >> 40) & (cap - 1);
                    while (chead[s] != NONE && ckey[s] != k) s = (s + 1) & (cap - 1);
                    if (chead[s] == NONE) continue;
                    for (uint32_t j = chead[s]; j != NONE; j = cnext[j])
                        if (j > i && dist2(p, m->pos + 3 * (size_t)cand[j]) <= t2) cg_uf_union(par, cand[i], cand[j]);
                }
    }
#undef CELL
#undef CKEY
    uint32_t n = 0;
    for (uint32_t i = 0; i < nc; i++)
        if (cg_uf_find(par, cand[i]) != cand[i]) n++;
    if (n)
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t r = cg_uf_find(par, w->wid[v]);
            if (r != w->wid[v]) memcpy(m->pos + 3 * (size_t)v, m->pos + 3 * (size_t)r, 3 * sizeof(float));
        }
    *moved = n;
    free(bnd); free(cand); free(par); free(ckey); free(chead); free(cnext);
    return n ? refresh_wid(w, err) : CG_OK;
}

/* ---- degenerate faces ------------------------------------------------------ */

/* Vertices of each position class, for moving a class at once. */
typedef struct classes { uint32_t *start, *list; } classes;
static void classes_free(classes *c) { free(c->start); free(c->list); }
static cg_result classes_build(classes *c, const work *w, cg_error *err) {
    uint32_t nv = w->m->nv;
    c->start = xcalloc((size_t)nv + 1, sizeof *c->start);
    c->list = xmalloc((size_t)nv * sizeof *c->list);
    if (!c->start || !c->list) { classes_free(c); return nomem(err, "classes"); }
    for (uint32_t v = 0; v < nv; v++) c->start[w->wid[v] + 1]++;
    for (uint32_t v = 0; v < nv; v++) c->start[v + 1] += c->start[v];
    uint32_t *fill = xmalloc((size_t)nv * sizeof *fill);
    if (!fill) { classes_free(c); return nomem(err, "classes"); }
    memcpy(fill, c->start, (size_t)nv * sizeof *fill);
    for (uint32_t v = 0; v < nv; v++) c->list[fill[w->wid[v]]++] = v;
    free(fill);
    return CG_OK;
}

static void move_class(work *w, const classes *c, uint32_t cls, const float *to) {
    float p[3] = {to[0], to[1], to[2]};
    for (uint32_t i = c->start[cls]; i < c->start[cls + 1]; i++)
        memcpy(w->m->pos + 3 * (size_t)c->list[i], p, sizeof p);
}

/* A face is degenerate when it repeats a position, or when its area is
 * negligible against the bbox (report's zero-area test, with margin) or its
 * height against its longest edge (a sliver float precision cannot hold). */
static int is_degenerate(const work *w, uint32_t f, double thr_abs) {
    const uint32_t *c = w->m->corners + 3 * (size_t)f;
    uint32_t a = w->wid[c[0]], b = w->wid[c[1]], d = w->wid[c[2]];
    if (a == b || b == d || a == d) return 2;
    double a2 = tri_area2(w->m->pos, c, NULL);
    if (!(a2 == a2)) return 0; /* NaN: handled by the finite filter */
    if (a2 <= thr_abs) return 1;
    const float *p = w->m->pos;
    double l = dist2(p + 3 * (size_t)c[0], p + 3 * (size_t)c[1]);
    double l1 = dist2(p + 3 * (size_t)c[1], p + 3 * (size_t)c[2]), l2 = dist2(p + 3 * (size_t)c[2], p + 3 * (size_t)c[0]);
    if (l1 > l) l = l1;
    if (l2 > l) l = l2;
    return a2 * a2 <= 1e-14 * l * l ? 1 : 0;
}

/* Link condition for collapsing u-v: the vertices adjacent to both are
 * exactly the apexes of the faces on u-v, else the collapse pinches the
 * surface (a non-manifold edge or duplicate face appears). */
static int link_ok(const work *w, const uint32_t *vfs, const uint32_t *vfl, uint32_t u, uint32_t v) {
    const cg_mesh *m = w->m;
    uint32_t apex[8], na = 0;
    if (vfs[u + 1] - vfs[u] > 256 || vfs[v + 1] - vfs[v] > 256) return 0;
    for (uint32_t i = vfs[u]; i < vfs[u + 1]; i++) {
        const uint32_t *c = m->corners + 3 * (size_t)vfl[i];
        int hasv = 0;
        for (int k = 0; k < 3; k++) hasv |= w->wid[c[k]] == v;
        if (!hasv) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t x = w->wid[c[k]];
            if (x != u && x != v && na < 8) apex[na++] = x;
        }
    }
    for (uint32_t i = vfs[u]; i < vfs[u + 1]; i++) {
        const uint32_t *c = m->corners + 3 * (size_t)vfl[i];
        for (int k = 0; k < 3; k++) {
            uint32_t x = w->wid[c[k]];
            if (x == u || x == v) continue;
            int isapex = 0;
            for (uint32_t a = 0; a < na; a++) isapex |= apex[a] == x;
            if (isapex) continue;
            for (uint32_t j = vfs[v]; j < vfs[v + 1]; j++) {
                const uint32_t *d = m->corners + 3 * (size_t)vfl[j];
                for (int q = 0; q < 3; q++)
                    if (w->wid[d[q]] == x) return 0;
            }
        }
    }
    return 1;
}

static cg_result fix_degenerate(work *w, cg_repair_log *log, cg_error *err) {
    cg_mesh *m = w->m;
    double thr = 1e-10 * w->diag * w->diag;
    cg_result rc = CG_OK;
    for (int pass = 0; pass < 12; pass++) {
        uint32_t nrep = 0, nzero = 0;
        for (uint32_t f = 0; f < m->nf; f++) {
            if (w->dead[f]) continue;   /* counted when it died */
            int d = is_degenerate(w, f, thr);
            if (d == 2) { w->dead[f] = 1; nrep++; }
            else if (d == 1) nzero++;
        }
        log->degenerate_removed += nrep;
        if (!nzero) break;
        emap e;
        classes cl;
        if ((rc = emap_build(&e, w, err)) != CG_OK) return rc;
        if ((rc = classes_build(&cl, w, err)) != CG_OK) { emap_free(&e); return rc; }
        /* faces around each position class, for the collapse link test */
        uint32_t *vfs = xcalloc((size_t)m->nv + 1, sizeof *vfs), *vfl = xmalloc(3 * (size_t)m->nf * sizeof *vfl);
        if (!vfs || !vfl) { free(vfs); free(vfl); emap_free(&e); classes_free(&cl); return nomem(err, "degenerate"); }
        for (uint32_t f = 0; f < m->nf; f++)
            if (!w->dead[f])
                for (int k = 0; k < 3; k++) vfs[w->wid[m->corners[3 * (size_t)f + k]] + 1]++;
        for (uint32_t v = 0; v < m->nv; v++) vfs[v + 1] += vfs[v];
        for (uint32_t f = 0; f < m->nf; f++)
            if (!w->dead[f])
                for (int k = 0; k < 3; k++) vfl[vfs[w->wid[m->corners[3 * (size_t)f + k]]]++] = f;
        for (uint32_t v = m->nv; v > 0; v--) vfs[v] = vfs[v - 1];
        vfs[0] = 0;
        uint8_t *lockf = xcalloc(m->nf, 1), *lockv = xcalloc(m->nv, 1);
        if (!lockf || !lockv) { free(lockf); free(lockv); emap_free(&e); classes_free(&cl); return nomem(err, "degenerate"); }
        uint32_t ops = 0;
        uint32_t nf0 = m->nf;
        for (uint32_t f = 0; f < nf0; f++) {
            if (w->dead[f] || lockf[f] || is_degenerate(w, f, thr) != 1) continue;
            uint32_t *c = m->corners + 3 * (size_t)f;
            const float *p = m->pos;
            double l[3];
            for (int k = 0; k < 3; k++) l[k] = sqrt(dist2(p + 3 * (size_t)c[k], p + 3 * (size_t)c[(k + 1) % 3]));
            int kmax = l[0] >= l[1] ? (l[0] >= l[2] ? 0 : 2) : (l[1] >= l[2] ? 1 : 2);
            int kmin = l[0] <= l[1] ? (l[0] <= l[2] ? 0 : 2) : (l[1] <= l[2] ? 1 : 2);
            double h = l[kmax] > 0 ? tri_area2(p, c, NULL) / l[kmax] : 0;
            int needle = l[kmin] <= 10 * h || l[kmin] <= 1e-7 * w->diag;
            if (!needle) {
                /* cap: flip the long edge a->b toward the apex c */
                uint32_t hab = 3 * f + (uint32_t)kmax, ed = e.edge[hab];
                uint32_t g = NONE, hg = NONE;
                if (ed != NONE && emap_count(&e, ed) == 2) {
                    uint32_t o = e.ord[e.start[ed]] == hab ? e.ord[e.start[ed] + 1] : e.ord[e.start[ed]];
                    if (h_from(w, o) == h_to(w, hab)) { g = o / 3; hg = o; }
                }
                if (ed != NONE && emap_count(&e, ed) == 1) {
                    /* on the boundary: the cap is only a sliver of the border */
                    w->dead[f] = 1; lockf[f] = 1; ops++; log->caps_flipped++;
                    continue;
                }
                if (g != NONE && !w->dead[g] && !lockf[g] && g != f) {
                    uint32_t ka = (uint32_t)kmax, ma = c[ka], mb = c[(ka + 1) % 3], mc = c[(ka + 2) % 3];
                    uint32_t *cg_ = m->corners + 3 * (size_t)g;
                    uint32_t kg = hg % 3; /* g: b' -> a' -> d */
                    uint32_t gb = cg_[kg], ga = cg_[(kg + 1) % 3], gd = cg_[(kg + 2) % 3];
                    (void)ma; (void)mb;
                    uint32_t t1[3] = {ga, gd, mc}, t2[3] = {gd, gb, mc};
                    double n0[3], n1[3], n2[3];
                    tri_area2(p, cg_, n0);
                    double a1 = tri_area2(p, t1, n1), a2 = tri_area2(p, t2, n2);
                    int ok = w->wid[gd] != w->wid[mc] && a1 > thr && a2 > thr &&
                             n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2] > 0 &&
                             n0[0] * n2[0] + n0[1] * n2[1] + n0[2] * n2[2] > 0;
                    if (ok) {
                        /* the new edge c-d must not exist already */
                        uint32_t x = w->wid[gd], y = w->wid[mc];
                        uint32_t lo = x < y ? x : y, hi = x < y ? y : x;
                        for (uint32_t i = lo ? e.vend[lo - 1] : 0; i < e.vend[lo] && ok; i++) {
                            uint32_t hh = e.ord[i], a = h_from(w, hh), b = h_to(w, hh);
                            if ((a == hi || b == hi) && !w->dead[hh / 3]) ok = 0;
                        }
                    }
                    if (ok) {
                        memcpy(c, t1, sizeof t1);
                        memcpy(cg_, t2, sizeof t2);
                        lockf[f] = lockf[g] = 1;
                        ops++;
                        log->caps_flipped++;
                        continue;
                    }
                }
            }
            /* needle (or a cap that cannot flip): collapse the shortest edge */
            uint32_t u = w->wid[c[kmin]], v = w->wid[c[(kmin + 1) % 3]];
            if (lockv[u] || lockv[v]) continue;
            if (!link_ok(w, vfs, vfl, u, v)) continue;
            move_class(w, &cl, v, m->pos + 3 * (size_t)u);
            lockv[u] = lockv[v] = 1;
            lockf[f] = 1;
            ops++;
            log->needles_collapsed++;
        }
        free(lockf); free(lockv); free(vfs); free(vfl);
        emap_free(&e);
        classes_free(&cl);
        if (!ops) break;
        if ((rc = refresh_wid(w, err)) != CG_OK) return rc;
    }
    /* whatever is left degenerate after the passes goes */
    for (uint32_t f = 0; f < m->nf; f++)
        if (!w->dead[f] && is_degenerate(w, f, thr)) { w->dead[f] = 1; log->degenerate_removed++; }
    compact_faces(w);
    return CG_OK;
}

/* ---- duplicate faces ------------------------------------------------------- */

static void sort3(uint32_t *a) {
    uint32_t t;
    if (a[0] > a[1]) { t = a[0]; a[0] = a[1]; a[1] = t; }
    if (a[1] > a[2]) { t = a[1]; a[1] = a[2]; a[2] = t; }
    if (a[0] > a[1]) { t = a[0]; a[0] = a[1]; a[1] = t; }
}

/* Parity of the face's winding against its sorted vertex triple. */
static int winding_parity(const uint32_t *w3) {
    /* even permutation of the sorted order -> 0 */
    uint32_t a = w3[0], b = w3[1], c = w3[2];
    return !((a < b && b < c) || (b < c && c < a) || (c < a && a < b));
}

static cg_result remove_duplicates(work *w, cg_repair_log *log, cg_error *err) {
    cg_mesh *m = w->m;
    uint32_t nf = m->nf;
    uint32_t cap = 1;
    while (cap < 2 * nf + 2) cap <<= 1;
    uint32_t *tab = xmalloc((size_t)cap * sizeof *tab), *grp = xmalloc((size_t)nf * sizeof *grp);
    if (!tab || !grp) { free(tab); free(grp); return nomem(err, "duplicates"); }
    for (uint32_t i = 0; i < cap; i++) tab[i] = NONE;
    uint32_t ndup = 0;
    for (uint32_t f = 0; f < nf; f++) {
        grp[f] = f;
        if (w->dead[f]) continue;
        const uint32_t *c = m->corners + 3 * (size_t)f;
        uint32_t k[3] = {w->wid[c[0]], w->wid[c[1]], w->wid[c[2]]};
        sort3(k);
        uint64_t hsh = ((uint64_t)k[0] * 0x9E3779B97F4A7C15ull) ^ ((uint64_t)k[1] * 0xC2B2AE3D27D4EB4Full) ^
                       ((uint64_t)k[2] * 0x165667B19E3779F9ull);
        uint32_t s = (uint32_t)(hsh >> 32) & (cap - 1);
        for (;;) {
            uint32_t g = tab[s];
            if (g == NONE) { tab[s] = f; break; }
            const uint32_t *d = m->corners + 3 * (size_t)g;
            uint32_t q[3] = {w->wid[d[0]], w->wid[d[1]], w->wid[d[2]]};
            sort3(q);
            if (q[0] == k[0] && q[1] == k[1] && q[2] == k[2]) { grp[f] = g; ndup++; break; }
            s = (s + 1) & (cap - 1);
        }
    }
    free(tab);
    if (!ndup) { free(grp); return CG_OK; }
    /* per group: count windings */
    int32_t *bal = xcalloc(nf, sizeof *bal);
    uint32_t *cnt = xcalloc(nf, sizeof *cnt);
    if (!bal || !cnt) { free(grp); free(bal); free(cnt); return nomem(err, "duplicates"); }
    for (uint32_t f = 0; f < nf; f++) {
        if (w->dead[f]) continue;
        const uint32_t *c = m->corners + 3 * (size_t)f;
        uint32_t k[3] = {w->wid[c[0]], w->wid[c[1]], w->wid[c[2]]};
        bal[grp[f]] += winding_parity(k) ? -1 : 1;
        cnt[grp[f]]++;
    }
    /* A group with both windings is a membrane candidate; it is one when its
     * region (candidates joined through edges) touches a face that is not
     * duplicated: two solids glued on a face.  A region that touches only
     * itself is a double-sided sheet: keep one side. */
    emap e;
    cg_result rc = emap_build(&e, w, err);
    if (rc != CG_OK) { free(grp); free(bal); free(cnt); return rc; }
    uint32_t *reg = xmalloc((size_t)nf * sizeof *reg);
    uint8_t *touch = xcalloc(nf, 1);
    if (!reg || !touch) { free(grp); free(bal); free(cnt); free(reg); free(touch); emap_free(&e); return nomem(err, "duplicates"); }
    cg_uf_init(reg, nf);
#define MIXED(f) (cnt[grp[f]] > 1 && (uint32_t)abs(bal[grp[f]]) < cnt[grp[f]])
    for (uint32_t ed = 0; ed < e.ne; ed++) {
        uint32_t first = NONE, plain = 0;
        for (uint32_t i = e.start[ed]; i < e.start[ed + 1]; i++) {
            uint32_t f = e.ord[i] / 3;
            if (!MIXED(f)) { if (cnt[grp[f]] == 1) plain = 1; continue; }
            if (first == NONE) first = grp[f];
            else cg_uf_union(reg, first, grp[f]);
        }
        if (first != NONE && plain) touch[first] = 1;
    }
    for (uint32_t f = 0; f < nf; f++)
        if (touch[f]) touch[cg_uf_find(reg, f)] = 1;
    uint32_t removed = 0, membrane = 0;
    uint8_t *kept = xcalloc(nf, 1);
    if (!kept) { rc = nomem(err, "duplicates"); goto done; }
    for (uint32_t f = 0; f < nf; f++) {
        if (w->dead[f]) continue;
        uint32_t g = grp[f];
        if (cnt[g] < 2) continue;
        if (MIXED(f) && touch[cg_uf_find(reg, g)]) {
            w->dead[f] = 1; membrane++;
            continue;
        }
        /* keep one face, of the majority winding */
        const uint32_t *c = m->corners + 3 * (size_t)f;
        uint32_t k[3] = {w->wid[c[0]], w->wid[c[1]], w->wid[c[2]]};
        int sgn = winding_parity(k) ? -1 : 1;
        if (!kept[g] && (bal[g] == 0 || (bal[g] > 0) == (sgn > 0))) kept[g] = 1;
        else { w->dead[f] = 1; removed++; }
    }
#undef MIXED
    log->duplicate_faces_removed += removed;
    log->membrane_faces_removed += membrane;
    compact_faces(w);
done:
    free(kept); free(grp); free(bal); free(cnt); free(reg); free(touch);
    emap_free(&e);
    return rc;
}

/* ---- orientation ----------------------------------------------------------- */

static void flip_face(cg_mesh *m, uint32_t f) {
    uint32_t *c = m->corners + 3 * (size_t)f, t = c[1];
    c[1] = c[2];
    c[2] = t;
}

/* BFS over 2-face edges; a component keeps the winding of its majority. */
static cg_result orient_consistent(work *w, uint32_t *flipped, cg_error *err) {
    cg_mesh *m = w->m;
    uint32_t nf = m->nf;
    emap e;
    cg_result rc = emap_build(&e, w, err);
    if (rc != CG_OK) return rc;
    uint8_t *st = xcalloc(nf, 1); /* 0 unseen, 1 keep, 2 flip */
    uint32_t *queue = xmalloc((size_t)nf * sizeof *queue), *members = xmalloc((size_t)nf * sizeof *members);
    if (!st || !queue || !members) { free(st); free(queue); free(members); emap_free(&e); return nomem(err, "orient"); }
    uint32_t nflip = 0;
    for (uint32_t s = 0; s < nf; s++) {
        if (st[s] || w->dead[s]) continue;
        uint32_t qh = 0, qt = 0, nm = 0, nfl = 0;
        st[s] = 1;
        queue[qt++] = s;
        while (qh < qt) {
            uint32_t f = queue[qh++];
            members[nm++] = f;
            for (uint32_t k = 0; k < 3; k++) {
                uint32_t h = 3 * f + k, ed = e.edge[h];
                if (ed == NONE || emap_count(&e, ed) != 2) continue;
                uint32_t o = e.ord[e.start[ed]] == h ? e.ord[e.start[ed] + 1] : e.ord[e.start[ed]];
                uint32_t g = o / 3;
                if (g == f || st[g]) continue;
                int same = h_from(w, o) == h_from(w, h);
                st[g] = (uint8_t)(same ? 3 - st[f] : st[f]);
                if (st[g] == 2) nfl++;
                queue[qt++] = g;
            }
        }
        int invert = 2 * nfl > nm;
        for (uint32_t i = 0; i < nm; i++) {
            uint32_t f = members[i];
            if ((st[f] == 2) != invert) { flip_face(m, f); nflip++; }
        }
    }
    *flipped = nflip;
    free(st); free(queue); free(members);
    emap_free(&e);
    return CG_OK;
}

/* ---- split non-manifold ---------------------------------------------------- */

static cg_result split_nonmanifold(work *w, cg_repair_log *log, cg_error *err) {
    cg_mesh *m = w->m;
    cg_he he = {0};
    cg_he_issues is;
    memset(&is, 0, sizeof is);
    cg_he_options ho = {.split_nonmanifold = 1};
    cg_result rc = cg_he_build(&he, m, &ho, &is, err);
    if (rc != CG_OK) { cg_he_issues_free(&is); return rc; }
    log->split_vertices += is.split_vertices;
    log->split_edges += is.split_edges;
    int any = is.split_vertices || is.split_edges;
    cg_he_issues_free(&is);
    if (!any) { cg_he_free(&he); return CG_OK; }
    cg_mesh out;
    cg_mesh_init(&out);
    rc = cg_he_to_mesh(&he, m, &out, err);
    if (rc != CG_OK) { cg_he_free(&he); return rc; }
    /* he vertex of each output vertex, and the ring centroid of each copy */
    uint32_t *hv = xmalloc((size_t)out.nv * sizeof *hv);
    double *acc = xcalloc((size_t)he.nv * 4, sizeof *acc);
    if (!hv || !acc) { free(hv); free(acc); cg_he_free(&he); cg_mesh_free(&out); return nomem(err, "split"); }
    for (uint32_t v = 0; v < out.nv; v++) hv[v] = NONE; /* vertices no face uses */
    for (uint32_t f = 0; f < he.nf; f++) {
        uint32_t h = he.fhe[f];
        const uint32_t *c = out.corners + 3 * (size_t)f;
        double cen[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++)
            for (int a = 0; a < 3; a++) cen[a] += out.pos[3 * (size_t)c[k] + a] / 3.0;
        for (int k = 0; k < 3; k++) {
            uint32_t v = he.to[h ^ 1];
            hv[c[k]] = v;
            if (v >= he.nv_welded) {
                for (int a = 0; a < 3; a++) acc[4 * (size_t)v + a] += cen[a];
                acc[4 * (size_t)v + 3] += 1;
            }
            h = he.next[h];
        }
    }
    /* Move each copy 1e-3 of the way to its fan's centroid: a hair, but its
     * own position, so the report and the next build see separate sheets. */
    float *newp = xmalloc((size_t)he.nv * 3 * sizeof *newp);
    uint8_t *done = xcalloc(he.nv, 1);
    if (!newp || !done) { free(hv); free(acc); free(newp); free(done); cg_he_free(&he); cg_mesh_free(&out); return nomem(err, "split"); }
    for (uint32_t v = 0; v < out.nv; v++) {
        uint32_t x = hv[v];
        if (x == NONE || x >= he.nv || x < he.nv_welded) continue;
        float *p = out.pos + 3 * (size_t)v;
        if (!done[x]) {
            double n = acc[4 * (size_t)x + 3];
            for (int a = 0; a < 3; a++) {
                double c = n > 0 ? acc[4 * (size_t)x + a] / n : p[a];
                float q = (float)(p[a] + 1e-3 * (c - p[a]));
                newp[3 * (size_t)x + a] = q;
            }
            if (!memcmp(newp + 3 * (size_t)x, p, 3 * sizeof(float))) {
                double c = n > 0 ? acc[4 * (size_t)x] / n : p[0];
                newp[3 * (size_t)x] = nextafterf(p[0], c > p[0] ? INFINITY : -INFINITY);
            }
            done[x] = 1;
        }
        memcpy(p, newp + 3 * (size_t)x, 3 * sizeof(float));
    }
    free(hv); free(acc); free(newp); free(done);
    cg_he_free(&he);
    cg_mesh_move(m, &out);
    rc = refresh_wid(w, err);
    if (rc == CG_OK) rc = reset_dead(w, err);
    return rc;
}

/* Edges that still carry more than two faces after the split (a fan that
 * wraps onto itself: the cut cannot separate the sheets at the endpoints)
 * keep one opposite-oriented pair; the other faces go, and the filler
 * closes what that opens. */
static cg_result drop_leftover_nonmanifold(work *w, uint32_t *removed, cg_error *err) {
    emap e;
    cg_result rc = emap_build(&e, w, err);
    if (rc != CG_OK) return rc;
    uint32_t n = 0;
    for (uint32_t ed = 0; ed < e.ne; ed++) {
        uint32_t c = emap_count(&e, ed);
        if (c <= 2) continue;
        uint32_t s0 = e.start[ed], keep0 = e.ord[s0], keep1 = NONE;
        for (uint32_t i = s0 + 1; i < e.start[ed + 1] && keep1 == NONE; i++)
            if (h_from(w, e.ord[i]) != h_from(w, keep0)) keep1 = e.ord[i];
        for (uint32_t i = s0; i < e.start[ed + 1]; i++) {
            uint32_t h = e.ord[i];
            if (h != keep0 && h != keep1 && !w->dead[h / 3]) { w->dead[h / 3] = 1; n++; }
        }
    }
    emap_free(&e);
    *removed = n;
    if (n) compact_faces(w);
    return CG_OK;
}

/* ---- components: small ones, outward --------------------------------------- */

typedef struct comp_info {
    uint32_t faces, boundary;
    double area, vol, cen[3];
} comp_info;

/* Stats per component root.  info is indexed by root face. */
static cg_result comp_stats(const work *w, const emap *e, uint32_t *comp, comp_info *info, cg_error *err) {
    cg_result rc = components(w, e, comp, err);
    if (rc != CG_OK) return rc;
    const cg_mesh *m = w->m;
    memset(info, 0, (size_t)m->nf * sizeof *info);
    for (uint32_t f = 0; f < m->nf; f++) {
        if (comp[f] == NONE) continue;
        comp_info *ci = info + comp[f];
        const uint32_t *c = m->corners + 3 * (size_t)f;
        ci->faces++;
        ci->area += 0.5 * tri_area2(m->pos, c, NULL);
        for (int k = 0; k < 3; k++)
            for (int a = 0; a < 3; a++) ci->cen[a] += m->pos[3 * (size_t)c[k] + a];
    }
    for (uint32_t f = 0; f < m->nf; f++)
        if (comp[f] == f && info[f].faces)
            for (int a = 0; a < 3; a++) info[f].cen[a] /= 3.0 * info[f].faces;
    for (uint32_t f = 0; f < m->nf; f++) {
        if (comp[f] == NONE) continue;
        comp_info *ci = info + comp[f];
        const uint32_t *c = m->corners + 3 * (size_t)f;
        double p[3][3];
        for (int k = 0; k < 3; k++)
            for (int a = 0; a < 3; a++) p[k][a] = m->pos[3 * (size_t)c[k] + a] - ci->cen[a];
        ci->vol += (p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) - p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0]) +
                    p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0])) / 6.0;
    }
    for (uint32_t ed = 0; ed < e->ne; ed++)
        if (emap_count(e, ed) == 1) info[comp[e->ord[e->start[ed]] / 3]].boundary++;
    return CG_OK;
}

/* The edge map, component labels and per-component statistics that the
 * component steps share.  On failure everything is freed. */
static cg_result components_of(work *w, emap *e, uint32_t **comp, comp_info **info, const char *what,
                               cg_error *err) {
    cg_mesh *m = w->m;
    *comp = NULL;
    *info = NULL;
    cg_result rc = emap_build(e, w, err);
    if (rc != CG_OK) return rc;
    *comp = xmalloc((size_t)m->nf * sizeof **comp);
    *info = xmalloc((size_t)m->nf * sizeof **info);
    if (!*comp || !*info) rc = nomem(err, what);
    else rc = comp_stats(w, e, *comp, *info, err);
    if (rc != CG_OK) {
        free(*comp); free(*info);
        *comp = NULL; *info = NULL;
        emap_free(e);
    }
    return rc;
}

static cg_result remove_small(work *w, const cg_repair_options *o, cg_repair_log *log, cg_error *err) {
    cg_mesh *m = w->m;
    emap e;
    uint32_t *comp;
    comp_info *info;
    cg_result rc = components_of(w, &e, &comp, &info, "components", err);
    if (rc != CG_OK) return rc;
    double tot_area = 0, tot_vol = 0, best = -1;
    uint32_t largest = NONE;
    for (uint32_t f = 0; f < m->nf; f++)
        if (comp[f] == f) {
            tot_area += info[f].area;
            tot_vol += fabs(info[f].vol);
            if (info[f].area > best) { best = info[f].area; largest = f; }
        }
    uint32_t ncomp_removed = 0, nfaces = 0;
    uint8_t *kill = xcalloc(m->nf, 1);
    if (!kill) { rc = nomem(err, "components"); goto out; }
    for (uint32_t f = 0; f < m->nf; f++) {
        if (comp[f] != f) continue;
        const comp_info *ci = info + f;
        int k = 0;
        if (o->keep_largest && f != largest) k = 1;
        if (o->min_component_faces ? ci->faces < o->min_component_faces : (ci->faces < 4 && ci->boundary > 0)) k = 1;
        if (o->min_component_area > 0 && ci->area < o->min_component_area * tot_area) k = 1;
        if (o->min_component_volume > 0 && fabs(ci->vol) < o->min_component_volume * tot_vol) k = 1;
        if (f == largest && !o->min_component_faces && !o->min_component_area && !o->min_component_volume) k = 0;
        if (k) { kill[f] = 1; ncomp_removed++; }
    }
    for (uint32_t f = 0; f < m->nf; f++)
        if (comp[f] != NONE && kill[comp[f]]) { w->dead[f] = 1; nfaces++; }
    free(kill);
    log->components_removed += ncomp_removed;
    log->component_faces_removed += nfaces;
    compact_faces(w);
out:
    free(comp); free(info);
    emap_free(&e);
    return rc;
}

/* Closed or open, a component whose signed volume about its centroid is
 * negative is inside out (for open ones this is the volume of the surface
 * capped through the centroid, right for the nearly closed). */
static cg_result orient_outward(work *w, uint32_t *flipped_comps, cg_error *err) {
    cg_mesh *m = w->m;
    emap e;
    uint32_t *comp;
    comp_info *info;
    cg_result rc = components_of(w, &e, &comp, &info, "outward", err);
    if (rc != CG_OK) return rc;
    uint32_t n = 0;
    {
        /* an open component must enclose something to have an inside:
         * |volume| against area^1.5 (a hemisphere gives 0.1) */
        for (uint32_t f = 0; f < m->nf; f++)
            if (comp[f] == f) {
                comp_info *ci = info + f;
                int flip = ci->vol < 0 && (ci->boundary == 0 || -ci->vol > 1e-3 * pow(ci->area, 1.5));
                ci->faces = (uint32_t)flip; /* reused as the flag */
                n += (uint32_t)flip;
            }
        for (uint32_t f = 0; f < m->nf; f++)
            if (comp[f] != NONE && info[comp[f]].faces) flip_face(m, f);
    }
    *flipped_comps = n;
    free(comp); free(info);
    emap_free(&e);
    return rc;
}

/* ---- self-intersections: local removal and refill --------------------------- */

/* The same split / small / fill / degenerate sequence the pipeline runs,
 * on a mesh that just lost faces.  Counts go to a scratch log. */
static cg_result reclose(work *w, const cg_repair_options *o, cg_error *err) {
    cg_repair_log sl;
    memset(&sl, 0, sizeof sl);
    cg_repair_options so = *o;
    cg_result rc;
    if ((rc = refresh_wid(w, err)) != CG_OK || (rc = reset_dead(w, err)) != CG_OK) return rc;
    if ((rc = split_nonmanifold(w, &sl, err)) != CG_OK) return rc;
    for (int pass = 0; pass < 4; pass++) {
        uint32_t nrm = 0;
        if ((rc = drop_leftover_nonmanifold(w, &nrm, err)) != CG_OK) return rc;
        if (!nrm) break;
        if ((rc = split_nonmanifold(w, &sl, err)) != CG_OK) return rc;
    }
    so.keep_largest = 0;
    if ((rc = remove_small(w, &so, &sl, err)) != CG_OK) return rc;
    for (int pass = 0; pass < 2; pass++) {
        cg_fill_stats st;
        memset(&st, 0, sizeof st);
        cg_error ferr = {0};
        cg_fill_options fo = {0};
        cg_result fr = o->fill_hook ? o->fill_hook(w->m, 0, &st, &ferr) : cg_fill_holes(w->m, &fo, &st, &ferr);
        if (fr == CG_ERR_NOMEM) return cg_error_set(err, fr, "%s", ferr.msg);
        cg_mesh_compact_offsets(w->m);
        if (fr == CG_OK && w->m->offsets) {
            uint32_t np;
            if ((rc = cg_repair_triangulate(w->m, &np, err)) != CG_OK) return rc;
        }
        if ((rc = refresh_wid(w, err)) != CG_OK || (rc = reset_dead(w, err)) != CG_OK) return rc;
        uint32_t before = sl.degenerate_removed + sl.needles_collapsed + sl.caps_flipped;
        if ((rc = fix_degenerate(w, &sl, err)) != CG_OK) return rc;
        if (sl.degenerate_removed + sl.needles_collapsed + sl.caps_flipped == before) break;
    }
    return CG_OK;
}

/* Fraction of the vertices of ref within tol of m's surface. */
static double frac_within(const cg_mesh *ref, const cg_mesh *m, double tol) {
    double f;
    cg_error e2 = {0};
    return cg_distance_fraction_within(ref, m, tol, &f, &e2) == CG_OK ? f : 0;
}

/* Component root of every face (edge-connected); caller frees. */
static uint32_t *face_components(work *w, cg_error *err) {
    emap e;
    if (refresh_wid(w, err) != CG_OK || reset_dead(w, err) != CG_OK || emap_build(&e, w, err) != CG_OK) return NULL;
    uint32_t *comp = xmalloc((size_t)w->m->nf * sizeof *comp);
    if (comp) components(w, &e, comp, err);
    emap_free(&e);
    return comp;
}

/* Greedy vertex cover of the pair graph: faces by decreasing number of
 * pairs, each taken when it still has an uncovered pair. */
static int cmp_deg(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x > y ? -1 : x < y;
}
static cg_result pair_cover(uint32_t nf, const cg_index_list *pl, uint8_t *mark, cg_error *err) {
    uint32_t *deg = xcalloc((size_t)nf + 1, sizeof *deg), *adj = xmalloc(2 * (size_t)pl->n * sizeof *adj);
    uint64_t *ord = xmalloc((size_t)nf * sizeof *ord);
    uint8_t *cov = xcalloc(pl->n, 1);
    if (!deg || !adj || !ord || !cov) { free(deg); free(adj); free(ord); free(cov); return nomem(err, "pair cover"); }
    for (uint32_t i = 0; i < 2 * pl->n; i++)
        if (pl->idx[i] < nf) deg[pl->idx[i] + 1]++;
    uint32_t no = 0;
    for (uint32_t f = 0; f < nf; f++)
        if (deg[f + 1]) ord[no++] = (uint64_t)deg[f + 1] << 32 | f;
    for (uint32_t f = 0; f < nf; f++) deg[f + 1] += deg[f];
    for (uint32_t i = 0; i < pl->n; i++) {
        uint32_t a = pl->idx[2 * i], b = pl->idx[2 * i + 1];
        if (a >= nf || b >= nf) continue;
        adj[deg[a]++] = i;
        adj[deg[b]++] = i;
    }
    for (uint32_t f = nf; f > 0; f--) deg[f] = deg[f - 1];
    deg[0] = 0;
    qsort(ord, no, sizeof *ord, cmp_deg);
    for (uint32_t k = 0; k < no; k++) {
        uint32_t f = (uint32_t)ord[k], need = 0;
        for (uint32_t j = deg[f]; j < deg[f + 1]; j++) need |= !cov[adj[j]];
        if (!need) continue;
        mark[f] = 1;
        for (uint32_t j = deg[f]; j < deg[f + 1]; j++) cov[adj[j]] = 1;
    }
    free(deg); free(adj); free(ord); free(cov);
    return CG_OK;
}

/* The triangles faces[0 .. n-1] of m as a mesh of their own, positions
 * only, into sub (initialised by the caller); vertices through wid when
 * given (welded ids), else m's own.  vmap: nv scratch. */
static cg_result face_submesh(const cg_mesh *m, const uint32_t *faces, uint32_t n, const uint32_t *wid,
                              uint32_t *vmap, cg_mesh *sub, cg_error *err) {
    uint32_t nvs = 0;
    for (uint32_t v = 0; v < m->nv; v++) vmap[v] = NONE;
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->corners[3 * (size_t)faces[i] + k];
            if (wid) v = wid[v];
            if (vmap[v] == NONE) vmap[v] = nvs++;
        }
    cg_result rc = cg_mesh_alloc(sub, nvs, 0, n, 3 * n, 0, err);
    if (rc != CG_OK) return rc;
    for (uint32_t v = 0; v < m->nv; v++)
        if (vmap[v] != NONE) memcpy(sub->pos + 3 * (size_t)vmap[v], m->pos + 3 * (size_t)v, 3 * sizeof(float));
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->corners[3 * (size_t)faces[i] + k];
            sub->corners[3 * (size_t)i + k] = vmap[wid ? wid[v] : v];
        }
    return CG_OK;
}

/* A face by its corner positions, whatever its rotation. */
static uint64_t face_key(const cg_mesh *m, uint32_t f) {
    uint64_t h[3];
    for (int k = 0; k < 3; k++) {
        const float *p = m->pos + 3 * (size_t)m->corners[3 * (size_t)f + k];
        uint32_t b[3];
        memcpy(b, p, sizeof b);
        uint64_t x = (uint64_t)b[0] * 0x9E3779B97F4A7C15ull ^ (uint64_t)b[1] * 0xC2B2AE3D27D4EB4Full ^
                     (uint64_t)b[2] * 0x165667B19E3779F9ull;
        x ^= x >> 31; x *= 0xBF58476D1CE4E5B9ull; x ^= x >> 29;
        h[k] = x;
    }
    if (h[0] > h[1]) { uint64_t t = h[0]; h[0] = h[1]; h[1] = t; }
    if (h[1] > h[2]) { uint64_t t = h[1]; h[1] = h[2]; h[2] = t; }
    if (h[0] > h[1]) { uint64_t t = h[0]; h[0] = h[1]; h[1] = t; }
    return h[0] ^ (h[1] * 0x94D049BB133111EBull) ^ (h[2] * 0xD6E8FEB86659FD93ull);
}
/* The keys of the faces not marked dead, sorted, in *n (caller frees). */
static uint64_t *face_keys(const cg_mesh *m, const uint8_t *dead, uint32_t *n) {
    uint64_t *k = xmalloc(((size_t)m->nf + 1) * sizeof *k);
    if (!k) return NULL;
    *n = 0;
    for (uint32_t f = 0; f < m->nf; f++)
        if (!dead[f]) k[(*n)++] = face_key(m, f);
    qsort(k, *n, sizeof *k, cmp_u64);
    return k;
}

/* The intersecting pairs after a round of cut and refill, when the round
 * cut a face of every pair it had: every pair left then has a face that
 * is new (its key not among keys, the faces before the round: a patch, or
 * a face the degenerate step changed).  So only the new faces and those
 * whose boxes meet theirs are tested, through the hook on that submesh: on
 * a scan of a million faces with a few hundred pairs that is milliseconds,
 * not seconds.  Returns CG_ERR_UNSUPPORTED (pl empty) when a full count is
 * as cheap (a tenth of the faces or more are new) or the hook fails. */
static cg_result pairs_near_new(const cg_mesh *m, const cg_repair_options *o, const uint64_t *keys, uint32_t nkeys,
                                cg_index_list *pl, cg_error *err) {
    pl->n = 0;
    pl->idx = NULL;
    uint32_t *nw = xmalloc(((size_t)m->nf + 1) * sizeof *nw), nn = 0;
    if (!nw) return nomem(err, "self-intersections");
    for (uint32_t f = 0; f < m->nf; f++) {
        uint64_t key = face_key(m, f);
        if (!bsearch(&key, keys, nkeys, sizeof *keys, cmp_u64)) nw[nn++] = f;
    }
    if (nn > m->nf / 10) { free(nw); return CG_ERR_UNSUPPORTED; }
    cg_bvh b;
    cg_result rc = CG_OK;
    uint32_t *tris = xmalloc(3 * ((size_t)nn + 1) * sizeof *tris), *cand = xmalloc(((size_t)m->nf + 1) * sizeof *cand);
    uint32_t *vmap = xmalloc(((size_t)m->nv + 1) * sizeof *vmap), nc = 0;
    cg_mesh sub;
    cg_mesh_init(&sub);
    if (!tris || !cand || !vmap) { rc = nomem(err, "self-intersections"); goto out; }
    for (uint32_t i = 0; i < nn; i++) memcpy(tris + 3 * (size_t)i, m->corners + 3 * (size_t)nw[i], 3 * sizeof *tris);
    if ((rc = cg_bvh_build(&b, m->pos, m->nv, tris, nn, NULL, err)) != CG_OK) goto out;
    for (uint32_t f = 0; f < m->nf; f++) {
        float lo[3], hi[3];
        const uint32_t *c = m->corners + 3 * (size_t)f;
        for (int k = 0; k < 3; k++) {
            float a = m->pos[3 * (size_t)c[0] + k], bb = m->pos[3 * (size_t)c[1] + k], cc = m->pos[3 * (size_t)c[2] + k];
            lo[k] = fminf(a, fminf(bb, cc));
            hi[k] = fmaxf(a, fmaxf(bb, cc));
        }
        if (cg_bvh_box_overlaps(&b, lo, hi)) cand[nc++] = f;
    }
    cg_bvh_free(&b);
    if ((rc = face_submesh(m, cand, nc, NULL, vmap, &sub, err)) != CG_OK) goto out;
    cg_error serr = {0};
    if (o->selfint->pairs(&sub, pl, &serr) != CG_OK) {
        free(pl->idx);
        pl->idx = NULL;
        pl->n = 0;
        rc = CG_ERR_UNSUPPORTED;
        goto out;
    }
    for (uint32_t i = 0; i < 2 * pl->n; i++) pl->idx[i] = pl->idx[i] < nc ? cand[pl->idx[i]] : NONE;
out:
    cg_mesh_free(&sub);
    free(nw); free(tris); free(cand); free(vmap);
    return rc;
}

/* Cut out the faces of the intersecting pairs, grown by `ring` vertex rings,
 * and refill; drop_comps first removes whole components that intersect a
 * larger one (eyes or teeth stuck through a head).  Rounds repeat on what is
 * left with a wider ring.  Returns in *left the pairs left (UINT64_MAX when
 * a check failed); m is changed whatever the outcome (the caller keeps a
 * copy). */
static cg_result selfint_local(work *w, const cg_repair_options *o, int drop_comps, cg_index_list *pl,
                               uint64_t *left, uint32_t *removed, int *dropped, double deadline, int intra_only,
                               cg_error *err) {
    cg_mesh *m = w->m;
    cg_result rc = CG_OK;
    *left = UINT64_MAX;
    *removed = 0;
    int cut = 0;
    uint32_t nf0 = m->nf;
    for (int round = 0; round < 7 && pl->n; round++) {
        /* a cut that has eaten a tenth of the surface will not keep the
         * shape; and the step has a time budget */
        if (*removed > nf0 / 10) { *left = UINT64_MAX; break; }
        if (now_s() > deadline) { *left = UINT64_MAX; w->budget_hit = 1; break; }
        if (intra_only) {
            /* only the pairs within one component (a union needs each
             * shell free of self-intersections first) */
            uint32_t *comp = face_components(w, err);
            if (!comp) return nomem(err, "self-intersections");
            uint32_t k = 0;
            for (uint32_t i = 0; i < pl->n; i++) {
                uint32_t a = pl->idx[2 * i], b = pl->idx[2 * i + 1];
                if (a < m->nf && b < m->nf && comp[a] == comp[b]) { pl->idx[2 * k] = a; pl->idx[2 * k + 1] = b; k++; }
            }
            free(comp);
            pl->n = k;
            *left = k;
            if (!k) break;
        }
        if ((rc = refresh_wid(w, err)) != CG_OK || (rc = reset_dead(w, err)) != CG_OK) return rc;
        uint8_t *mark = xcalloc(m->nf, 1), *vm = xcalloc(m->nv, 1);
        if (!mark || !vm) { free(mark); free(vm); return nomem(err, "self-intersections"); }
        int did_comp = 0;
        if (drop_comps && round == 0) {
            uint32_t *comp = face_components(w, err);
            if (!comp) { free(mark); free(vm); return nomem(err, "self-intersections"); }
            double *area = xcalloc(m->nf, sizeof *area);
            uint8_t *killc = xcalloc(m->nf, 1);
            if (!area || !killc) { free(area); free(killc); free(comp); free(mark); free(vm); return nomem(err, "self-intersections"); }
            for (uint32_t f = 0; f < m->nf; f++) area[comp[f]] += tri_area2(m->pos, m->corners + 3 * (size_t)f, NULL);
            for (uint32_t i = 0; i < pl->n; i++) {
                uint32_t a = pl->idx[2 * i], b = pl->idx[2 * i + 1];
                if (a >= m->nf || b >= m->nf) continue;
                uint32_t ca = comp[a], cb = comp[b];
                if (ca == cb) continue;
                killc[area[ca] < area[cb] ? ca : cb] = 1;
            }
            for (uint32_t f = 0; f < m->nf; f++)
                if (killc[comp[f]]) { mark[f] = 1; did_comp = 1; }
            *dropped = did_comp;
            free(area); free(killc); free(comp);
        }
        if (!did_comp && cut == 0) {
            /* first cut: a greedy cover of the pairs (faces in most pairs
             * first), so an overlap loses one side, not both */
            rc = pair_cover(m->nf, pl, mark, err);
            if (rc != CG_OK) { free(mark); free(vm); return rc; }
            cut++;
        } else if (!did_comp) {
            for (uint32_t i = 0; i < 2 * pl->n; i++)
                if (pl->idx[i] < m->nf) mark[pl->idx[i]] = 1;
            for (int r = 0; r < cut - 1; r++) {
                for (uint32_t f = 0; f < m->nf; f++)
                    if (mark[f])
                        for (int k = 0; k < 3; k++) vm[w->wid[m->corners[3 * (size_t)f + k]]] = 1;
                for (uint32_t f = 0; f < m->nf; f++)
                    for (int k = 0; k < 3; k++)
                        if (vm[w->wid[m->corners[3 * (size_t)f + k]]]) mark[f] = 1;
            }
            cut++;
        }
        for (uint32_t f = 0; f < m->nf; f++)
            if (mark[f]) { w->dead[f] = 1; (*removed)++; }
        free(mark); free(vm);
        /* every pair lost a face unless whole components went: then the
         * pairs left can be found near the new faces alone (a refill can
         * put back a face exactly as it was: only the survivors count as
         * old) */
        uint32_t nkeys = 0;
        uint64_t *keys = did_comp ? NULL : face_keys(m, w->dead, &nkeys);
        compact_faces(w);
        if ((rc = reclose(w, o, err)) != CG_OK) { free(keys); return rc; }
        free(pl->idx);
        pl->idx = NULL;
        pl->n = 0;
        cg_error serr = {0};
        rc = keys ? pairs_near_new(m, o, keys, nkeys, pl, err) : CG_ERR_UNSUPPORTED;
        free(keys);
        if (rc == CG_ERR_NOMEM) return rc;
        /* a full count when the local one could not be made, or to make
         * sure of a zero */
        if (rc != CG_OK || pl->n == 0) {
            free(pl->idx);
            pl->idx = NULL;
            pl->n = 0;
            if (o->selfint->pairs(m, pl, &serr) != CG_OK) return CG_OK;
        }
        rc = CG_OK;
        *left = pl->n;
    }
    return CG_OK;
}

/* Replace the components that intersect another component by their union
 * (opt->selfint->unite), or, with any_pair, the components in any pair
 * (itself included) by the boundary of their union (opt->selfint->refine).
 * Attributes of the new vertices and labels of the new faces come from the
 * nearest point of the faces they replace. */
static cg_result selfint_unite(work *w, const cg_repair_options *o, const cg_index_list *pl, int any_pair,
                               uint32_t *merged, cg_error *err) {
    cg_result (*hook)(cg_mesh *, uint32_t *, cg_error *) = any_pair ? o->selfint->refine : o->selfint->unite;
    cg_mesh *m = w->m;
    *merged = 0;
    uint32_t *comp = face_components(w, err);
    if (!comp) return nomem(err, "union");
    uint8_t *sel = xcalloc(m->nf, 1);
    uint32_t *vmap = xmalloc((size_t)m->nv * sizeof *vmap);
    uint32_t *sf = xmalloc((size_t)m->nf * sizeof *sf);
    cg_mesh sub;
    cg_mesh_init(&sub);
    cg_bvh b;
    memset(&b, 0, sizeof b);
    cg_result rc = CG_OK;
    if (!sel || !vmap || !sf) { rc = nomem(err, "union"); goto out; }
    for (uint32_t i = 0; i < pl->n; i++) {
        uint32_t a = pl->idx[2 * i], c = pl->idx[2 * i + 1];
        if (a < m->nf && c < m->nf && (any_pair || comp[a] != comp[c])) sel[comp[a]] = sel[comp[c]] = 1;
    }
    uint32_t ns = 0;
    for (uint32_t f = 0; f < m->nf; f++)
        if (sel[comp[f]]) sf[ns++] = f;
    if (!ns) goto out;
    if ((rc = face_submesh(m, sf, ns, w->wid, vmap, &sub, err)) != CG_OK) goto out;
    cg_error uerr = {0};
    if (hook(&sub, merged, &uerr) != CG_OK || !*merged) { *merged = 0; goto out; }
    /* the replaced faces, for carrying attributes over */
    uint32_t *st = xmalloc(3 * (size_t)ns * sizeof *st);
    if (!st) { rc = nomem(err, "union"); goto out; }
    for (uint32_t i = 0; i < ns; i++) memcpy(st + 3 * (size_t)i, m->corners + 3 * (size_t)sf[i], 3 * sizeof(uint32_t));
    cg_bvh_options bo = {0};
    rc = cg_bvh_build(&b, m->pos, m->nv, st, ns, &bo, err);
    if (rc != CG_OK) { free(st); goto out; }
    uint32_t nv0 = m->nv, nv1 = m->nv + sub.nv, nkeep = m->nf - ns, nf1 = nkeep + sub.nf;
    float *pos = realloc(m->pos, 3 * (size_t)nv1 * sizeof *pos);
    if (pos) m->pos = pos;
    float *nrm = m->nrm ? realloc(m->nrm, 3 * (size_t)nv1 * sizeof *nrm) : NULL;
    if (nrm) m->nrm = nrm;
    float *uv = m->uv ? realloc(m->uv, 2 * (size_t)nv1 * sizeof *uv) : NULL;
    if (uv) m->uv = uv;
    float *col = m->col ? realloc(m->col, 4 * (size_t)nv1 * sizeof *col) : NULL;
    if (col) m->col = col;
    uint32_t *corners = xmalloc(3 * (size_t)nf1 * sizeof *corners);
    uint32_t *grp = m->group ? xmalloc((size_t)nf1 * sizeof *grp) : NULL;
    uint32_t *mat = m->material ? xmalloc((size_t)nf1 * sizeof *mat) : NULL;
    if (!pos || (m->nrm && !nrm) || (m->uv && !uv) || (m->col && !col) || !corners || (m->group && !grp) ||
        (m->material && !mat)) {
        free(st); free(corners); free(grp); free(mat);
        rc = nomem(err, "union");
        goto out;
    }
    for (uint32_t i = 0; i < sub.nv; i++) {
        uint32_t v = nv0 + i;
        memcpy(m->pos + 3 * (size_t)v, sub.pos + 3 * (size_t)i, 3 * sizeof(float));
        cg_bvh_hit h;
        uint32_t src = st[0];
        if (cg_bvh_closest_point(&b, sub.pos + 3 * (size_t)i, INFINITY, &h)) {
            int k = h.bary[0] >= h.bary[1] ? (h.bary[0] >= h.bary[2] ? 0 : 2) : (h.bary[1] >= h.bary[2] ? 1 : 2);
            src = st[3 * (size_t)h.tri + k];
        }
        if (m->nrm) memcpy(m->nrm + 3 * (size_t)v, m->nrm + 3 * (size_t)src, 3 * sizeof(float));
        if (m->uv) memcpy(m->uv + 2 * (size_t)v, m->uv + 2 * (size_t)src, 2 * sizeof(float));
        if (m->col) memcpy(m->col + 4 * (size_t)v, m->col + 4 * (size_t)src, 4 * sizeof(float));
    }
    uint32_t k = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        if (sel[comp[f]]) continue;
        memcpy(corners + 3 * (size_t)k, m->corners + 3 * (size_t)f, 3 * sizeof(uint32_t));
        if (grp) grp[k] = m->group[f];
        if (mat) mat[k] = m->material[f];
        k++;
    }
    for (uint32_t i = 0; i < sub.nf; i++, k++) {
        const uint32_t *c = sub.corners + 3 * (size_t)i;
        for (int q = 0; q < 3; q++) corners[3 * (size_t)k + q] = nv0 + c[q];
        if (grp || mat) {
            float cen[3];
            for (int a = 0; a < 3; a++)
                cen[a] = (sub.pos[3 * (size_t)c[0] + a] + sub.pos[3 * (size_t)c[1] + a] + sub.pos[3 * (size_t)c[2] + a]) / 3;
            cg_bvh_hit h;
            uint32_t f = sf[0];
            if (cg_bvh_closest_point(&b, cen, INFINITY, &h)) f = sf[h.tri];
            if (grp) grp[k] = m->group[f];
            if (mat) mat[k] = m->material[f];
        }
    }
    free(st);
    free(m->corners); m->corners = corners;
    free(m->group); m->group = grp;
    free(m->material); m->material = mat;
    m->nv = nv1;
    m->nf = nf1;
    m->ncorners = 3 * nf1;
    uint32_t unref = 0;
    if ((rc = remap_vertices(m, NULL, &unref, err)) != CG_OK) goto out;
    if ((rc = refresh_wid(w, err)) != CG_OK || (rc = reset_dead(w, err)) != CG_OK) goto out;
out:
    cg_bvh_free(&b);
    cg_mesh_free(&sub);
    free(comp); free(sel); free(vmap); free(sf);
    return rc;
}

/* After a union: the whole cleanup once more, on the mesh the union (and
 * any cut since) left: its welds close the cracks that splitting touching
 * edges leaves.  No outward turn (a union's voids face in) and no collapse
 * of thin faces (the slivers of the intersection curves, rounded from
 * exact points: collapsing them moves vertices through their neighbours). */
static cg_result repair_once(cg_mesh *m, const cg_repair_options *opt, cg_repair_log *logp, uint64_t give_up_at,
                             double budget, cg_error *err);
static cg_result cleanup_again(work *w, const cg_repair_options *o, cg_error *err) {
    cg_repair_options so = *o;
    so.no_selfint = 1;
    so.no_outward = 1;
    so.no_report = 1;
    so.keep_largest = 0;
    so.no_degenerate = 1;
    cg_repair_log sl;
    cg_result rc = repair_once(w->m, &so, &sl, 0, 0, err);
    cg_repair_log_free(&sl);
    if (rc == CG_OK) rc = refresh_wid(w, err);
    if (rc == CG_OK) rc = reset_dead(w, err);
    return rc;
}

/* The union by winding numbers of the components in pl's pairs, then up
 * to three rounds of: the cleanup again (rounding the exact union to floats
 * leaves slivers and edges where shells touch, which it splits), a count,
 * and a cut of the few pairs that leaves (with time of its own: the union
 * may have used the budget) or, where the cut fails, the union again (split
 * sheets that cross are united rather than cut).  *left = pairs left
 * (UINT64_MAX: not known); *merged = 0 when no union was made; *removed +=
 * the faces the cuts removed.  pl is replaced by the last count. */
static cg_result unite_rounds(work *w, const cg_repair_options *o, cg_index_list *pl, double deadline,
                              uint64_t *left, uint32_t *merged, uint32_t *removed, cg_error *err) {
    cg_mesh *m = w->m;
    cg_error serr = {0};
    *left = UINT64_MAX;
    cg_result rc = selfint_unite(w, o, pl, 1, merged, err);
    for (int round = 0; rc == CG_OK && *merged && round < 4; round++) {
        if (w->strict_budget && now_s() > deadline) { w->budget_hit = 1; break; }
        if ((rc = cleanup_again(w, o, err)) != CG_OK) break;
        free(pl->idx);
        pl->idx = NULL;
        pl->n = 0;
        *left = UINT64_MAX;
        if (o->selfint->pairs(m, pl, &serr) != CG_OK) break;
        *left = pl->n;
        if (*left == 0 || round == 3) break;
        cg_mesh pre;
        cg_mesh_init(&pre);
        if ((rc = cg_mesh_copy(&pre, m, err)) != CG_OK) break;
        uint32_t n = 0;
        int dropped = 0;
        /* (the first run gives the cut 5 s of its own; the retry keeps to
         * its deadline) */
        rc = selfint_local(w, o, 0, pl, left, &n, &dropped, w->strict_budget ? deadline : fmax(deadline, now_s() + 5), 0,
                           err);
        if (rc == CG_OK && *left == 0) {
            *removed += n;
            cg_mesh_free(&pre);
            continue;
        }
        cg_mesh_free(m);
        cg_mesh_move(m, &pre);
        if (rc == CG_OK) rc = refresh_wid(w, err);
        if (rc == CG_OK) rc = reset_dead(w, err);
        free(pl->idx);
        pl->idx = NULL;
        pl->n = 0;
        *left = UINT64_MAX;
        if (rc != CG_OK || o->selfint->pairs(m, pl, &serr) != CG_OK) break;
        uint32_t again = 0;
        rc = selfint_unite(w, o, pl, 1, &again, err);
        if (!again) break;
    }
    return rc;
}

/* Seconds the exact union takes per intersecting pair (see
 * CG_REPAIR_UNION_MAX_PAIRS), for the retry's estimate. */
#define CG_REPAIR_UNION_SECONDS_PER_PAIR 2e-4

/* Is m at least as good as ref: closed / manifold / oriented where ref was,
 * no new degenerate faces (for a union: none with repeated positions; it
 * keeps the slivers of its intersection curves), area and shape kept.
 * unite: SEL_CUT for a cut and refill (95% of the area, 99% of the vertices
 * within 1% of the diagonal); SEL_UNION for a union (its surface on ref's,
 * 99% of ref's vertices near it or inside the solid); SEL_REFINE for a
 * union that also keeps the shape (90% of the area, 99% of the vertices). */
enum { SEL_CUT, SEL_UNION, SEL_REFINE };
static int selfint_result_ok(const cg_mesh *ref, const cg_report *r0, const cg_mesh *m, double diag, int unite) {
    cg_report r1;
    cg_report_options ro = {0};
    cg_error e2 = {0};
    if (cg_report_compute(m, &ro, &r1, &e2) != CG_OK) return 0;
    double keep = unite == SEL_UNION ? 0 : unite == SEL_REFINE ? 0.9 : 0.95;
    /* a union keeps the slivers of its intersection curves: only faces with
     * repeated positions count against it */
    uint32_t degen0 = unite == SEL_CUT ? r0->degenerate_faces : r0->repeated_index_faces;
    uint32_t degen1 = unite == SEL_CUT ? r1.degenerate_faces : r1.repeated_index_faces;
    int ok = !((r0->closed && !r1.closed) || (r0->manifold && !r1.manifold) || (r0->oriented && !r1.oriented) ||
               r1.area < keep * r0->area || degen1 > degen0 ||
               (r0->volume > 0 && r1.volume <= 0));
    if (unite == SEL_UNION) {
        cg_report_free(&r1);
        double kept;
        cg_error e3 = {0};
        if (cg_distance_fraction_kept(ref, m, 0.01 * diag, &kept, &e3) != CG_OK) kept = 0;
        return ok && frac_within(m, ref, 0.001 * diag) >= 0.99 && kept >= 0.99;
    }
    cg_report_free(&r1);
    return ok && frac_within(ref, m, 0.01 * diag) >= 0.99;
}

/* ---- pipeline -------------------------------------------------------------- */

static void step_begin(const cg_repair_options *o, cg_repair_log *log, int s, const char *name, double *t0) {
    if (o->progress) o->progress(o->progress_user, name);
    log->step[s].name = name;
    log->step[s].ran = 1;
    *t0 = now_s();
}
static void step_end(cg_repair_log *log, int s, double t0) { log->step[s].seconds = now_s() - t0; }

static const char *step_names[CG_REPAIR_NSTEPS] = {"triangulate", "weld", "weld-tolerance", "degenerate",
                                                   "duplicates", "unreferenced", "orient", "split",
                                                   "small-components", "outward", "fill", "self-intersections"};

void cg_repair_log_free(cg_repair_log *log) {
    if (!log) return;
    if (log->have_reports) {
        cg_report_free(&log->before);
        cg_report_free(&log->after);
    }
    log->have_reports = 0;
}

static void drop_nonfinite(work *w, cg_repair_log *log) {
    cg_mesh *m = w->m;
    uint32_t n = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        const uint32_t *c = m->corners + 3 * (size_t)f;
        for (int k = 0; k < 3; k++) {
            const float *p = m->pos + 3 * (size_t)c[k];
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) { w->dead[f] = 1; n++; break; }
        }
    }
    log->nonfinite_faces_removed = n;
    if (n) compact_faces(w);
}

static double mesh_diag(const cg_mesh *m) {
    float lo[3], hi[3];
    cg_mesh_bbox(m, lo, hi);
    double d = sqrt(((double)hi[0] - lo[0]) * (hi[0] - lo[0]) + ((double)hi[1] - lo[1]) * (hi[1] - lo[1]) +
                    ((double)hi[2] - lo[2]) * (hi[2] - lo[2]));
    return d > 0 && isfinite(d) ? d : 1.0;
}

/* For the retry in cg_repair, which only pays off when cheap and with
 * fewer pairs: give_up_at nonzero = leave self-intersections alone when
 * there are at least that many; budget = seconds for the cut-and-refill
 * tries (0 = CG_REPAIR_SELFINT_BUDGET). */
static cg_result repair_once(cg_mesh *m, const cg_repair_options *opt, cg_repair_log *logp, uint64_t give_up_at,
                             double budget, cg_error *err) {
    cg_repair_options o0;
    memset(&o0, 0, sizeof o0);
    const cg_repair_options *o = opt ? opt : &o0;
    cg_repair_log lg;
    cg_repair_log *log = logp ? logp : &lg;
    memset(log, 0, sizeof *log);
    for (int s = 0; s < CG_REPAIR_NSTEPS; s++) log->step[s].name = step_names[s];
    double tstart = now_s(), t0;
    cg_result rc = cg_mesh_validate(m, err);
    if (rc != CG_OK) return rc;
    if (!o->no_report) {
        cg_report_options ro = {0};
        if ((rc = cg_report_compute(m, &ro, &log->before, err)) != CG_OK) return rc;
        log->area_before = log->before.area;
    } else {
        log->area_before = cg_mesh_area(m);
    }
    work w = {.m = m, .strict_budget = budget > 0};

    step_begin(o, log, CG_STEP_TRIANGULATE, "triangulate", &t0);
    if ((rc = cg_repair_triangulate(m, &log->polygons_triangulated, err)) != CG_OK) goto fail;
    if ((rc = refresh_wid(&w, err)) != CG_OK || (rc = reset_dead(&w, err)) != CG_OK) goto fail;
    drop_nonfinite(&w, log);
    w.diag = mesh_diag(m);
    log->step[CG_STEP_TRIANGULATE].changed = log->polygons_triangulated;
    snprintf(log->step[CG_STEP_TRIANGULATE].detail, sizeof log->step[0].detail,
             "%u polygons triangulated, %u faces with NaN/Inf corners removed", log->polygons_triangulated,
             log->nonfinite_faces_removed);
    step_end(log, CG_STEP_TRIANGULATE, t0);

    if (!o->no_weld) {
        step_begin(o, log, CG_STEP_WELD, "weld", &t0);
        if ((rc = weld_exact_attrs(&w, &log->vertices_welded, err)) != CG_OK) goto fail;
        log->step[CG_STEP_WELD].changed = log->vertices_welded;
        snprintf(log->step[CG_STEP_WELD].detail, sizeof log->step[0].detail,
                 "%u vertices merged (same position and attributes)", log->vertices_welded);
        step_end(log, CG_STEP_WELD, t0);
    }
    if (!o->no_weld_tol) {
        step_begin(o, log, CG_STEP_WELD_TOL, "weld-tolerance", &t0);
        double tol = (o->weld_tol > 0 ? o->weld_tol : CG_REPAIR_DEFAULT_WELD_TOL) * w.diag;
        log->weld_tol_abs = tol;
        if ((rc = weld_tolerance(&w, tol, &log->vertices_welded_tol, err)) != CG_OK) goto fail;
        log->step[CG_STEP_WELD_TOL].changed = log->vertices_welded_tol;
        snprintf(log->step[CG_STEP_WELD_TOL].detail, sizeof log->step[0].detail,
                 "%u boundary positions snapped within %.3g", log->vertices_welded_tol, tol);
        step_end(log, CG_STEP_WELD_TOL, t0);
    }
    if (!o->no_degenerate) {
        step_begin(o, log, CG_STEP_DEGENERATE, "degenerate", &t0);
        if ((rc = fix_degenerate(&w, log, err)) != CG_OK) goto fail;
        log->step[CG_STEP_DEGENERATE].changed = log->degenerate_removed + log->needles_collapsed + log->caps_flipped;
        snprintf(log->step[CG_STEP_DEGENERATE].detail, sizeof log->step[0].detail,
                 "%u faces removed, %u needles collapsed, %u caps flipped", log->degenerate_removed,
                 log->needles_collapsed, log->caps_flipped);
        step_end(log, CG_STEP_DEGENERATE, t0);
    }
    if (!o->no_duplicates) {
        step_begin(o, log, CG_STEP_DUPLICATES, "duplicates", &t0);
        if ((rc = remove_duplicates(&w, log, err)) != CG_OK) goto fail;
        log->step[CG_STEP_DUPLICATES].changed = log->duplicate_faces_removed + log->membrane_faces_removed;
        snprintf(log->step[CG_STEP_DUPLICATES].detail, sizeof log->step[0].detail,
                 "%u duplicate faces removed, %u membrane faces removed", log->duplicate_faces_removed,
                 log->membrane_faces_removed);
        step_end(log, CG_STEP_DUPLICATES, t0);
    }
    if (!o->no_unreferenced) {
        step_begin(o, log, CG_STEP_UNREFERENCED, "unreferenced", &t0);
        if ((rc = remap_vertices(m, NULL, &log->unreferenced_removed, err)) != CG_OK) goto fail;
        if ((rc = refresh_wid(&w, err)) != CG_OK) goto fail;
        log->step[CG_STEP_UNREFERENCED].changed = log->unreferenced_removed;
        snprintf(log->step[CG_STEP_UNREFERENCED].detail, sizeof log->step[0].detail, "%u vertices removed",
                 log->unreferenced_removed);
        step_end(log, CG_STEP_UNREFERENCED, t0);
    }
    if (!o->no_orient) {
        step_begin(o, log, CG_STEP_ORIENT, "orient", &t0);
        if ((rc = orient_consistent(&w, &log->faces_flipped, err)) != CG_OK) goto fail;
        log->step[CG_STEP_ORIENT].changed = log->faces_flipped;
        snprintf(log->step[CG_STEP_ORIENT].detail, sizeof log->step[0].detail, "%u faces flipped",
                 log->faces_flipped);
        step_end(log, CG_STEP_ORIENT, t0);
    }
    if (!o->no_split) {
        step_begin(o, log, CG_STEP_SPLIT, "split", &t0);
        if ((rc = split_nonmanifold(&w, log, err)) != CG_OK) goto fail;
        for (int pass = 0; pass < 4; pass++) {
            uint32_t nrm = 0;
            if ((rc = drop_leftover_nonmanifold(&w, &nrm, err)) != CG_OK) goto fail;
            if (!nrm) break;
            log->split_faces_removed += nrm;
            if ((rc = split_nonmanifold(&w, log, err)) != CG_OK) goto fail;
        }
        log->step[CG_STEP_SPLIT].changed = log->split_vertices + log->split_edges;
        snprintf(log->step[CG_STEP_SPLIT].detail, sizeof log->step[0].detail, "%u vertex copies, %u edge copies, %u faces removed",
                 log->split_vertices, log->split_edges, log->split_faces_removed);
        step_end(log, CG_STEP_SPLIT, t0);
    }
    if (!o->no_small) {
        step_begin(o, log, CG_STEP_SMALL, "small-components", &t0);
        if ((rc = remove_small(&w, o, log, err)) != CG_OK) goto fail;
        log->step[CG_STEP_SMALL].changed = log->components_removed;
        snprintf(log->step[CG_STEP_SMALL].detail, sizeof log->step[0].detail, "%u components (%u faces) removed",
                 log->components_removed, log->component_faces_removed);
        step_end(log, CG_STEP_SMALL, t0);
    }
    if (!o->no_orient && !o->no_outward) {
        step_begin(o, log, CG_STEP_OUTWARD, "outward", &t0);
        if ((rc = orient_outward(&w, &log->components_flipped_outward, err)) != CG_OK) goto fail;
        step_end(log, CG_STEP_OUTWARD, t0);
    }
    if (!o->no_fill) {
        step_begin(o, log, CG_STEP_FILL, "fill", &t0);
        cg_error ferr = {0};
        cg_result fr;
        if (o->fill_hook) {
            fr = o->fill_hook(m, o->max_hole_edges, &log->fill, &ferr);
        } else {
            cg_fill_options fo = {.max_hole_edges = o->max_hole_edges};
            fr = cg_fill_holes(m, &fo, &log->fill, &ferr);
        }
        if (fr == CG_ERR_NOMEM) { rc = cg_error_set(err, fr, "%s", ferr.msg); goto fail; }
        cg_mesh_compact_offsets(m);
        if (fr == CG_OK && m->offsets) {
            uint32_t np;
            if ((rc = cg_repair_triangulate(m, &np, err)) != CG_OK) goto fail;
        }
        log->step[CG_STEP_FILL].changed = log->fill.filled;
        if (fr != CG_OK)
            snprintf(log->step[CG_STEP_FILL].detail, sizeof log->step[0].detail, "not filled: %.140s", ferr.msg);
        else
            snprintf(log->step[CG_STEP_FILL].detail, sizeof log->step[0].detail,
                     "%u of %u holes filled (%u left), %u faces and %u vertices added", log->fill.filled,
                     log->fill.holes, log->fill.skipped, log->fill.faces_added, log->fill.vertices_added);
        if ((rc = refresh_wid(&w, err)) != CG_OK || (rc = reset_dead(&w, err)) != CG_OK) goto fail;
        step_end(log, CG_STEP_FILL, t0);
        if (!o->no_orient && !o->no_outward && fr == CG_OK && log->fill.filled) {
            uint32_t n2 = 0;
            double t1 = now_s();
            if ((rc = orient_outward(&w, &n2, err)) != CG_OK) goto fail;
            log->components_flipped_outward += n2;
            log->step[CG_STEP_OUTWARD].seconds += now_s() - t1;
        }
    }
    if (!o->no_fill && log->fill.faces_added && (!o->no_duplicates || !o->no_split)) {
        /* A patch can land on faces that already exist elsewhere (a hole
         * whose rim touches another sheet): clean up once more and refill
         * what that opened. */
        uint32_t d0 = log->duplicate_faces_removed + log->membrane_faces_removed, s0 = log->split_faces_removed;
        uint32_t sv0 = log->split_vertices + log->split_edges;
        double t1 = now_s();
        if (!o->no_duplicates && (rc = remove_duplicates(&w, log, err)) != CG_OK) goto fail;
        if (!o->no_split) {
            if ((rc = split_nonmanifold(&w, log, err)) != CG_OK) goto fail;
            for (int pass = 0; pass < 4; pass++) {
                uint32_t nrm = 0;
                if ((rc = drop_leftover_nonmanifold(&w, &nrm, err)) != CG_OK) goto fail;
                if (!nrm) break;
                log->split_faces_removed += nrm;
                if ((rc = split_nonmanifold(&w, log, err)) != CG_OK) goto fail;
            }
        }
        log->step[CG_STEP_SPLIT].seconds += now_s() - t1;
        if (d0 != log->duplicate_faces_removed + log->membrane_faces_removed || s0 != log->split_faces_removed ||
            sv0 != log->split_vertices + log->split_edges) {
            cg_fill_stats st2;
            memset(&st2, 0, sizeof st2);
            cg_error ferr = {0};
            cg_result fr;
            if (o->fill_hook) {
                fr = o->fill_hook(m, o->max_hole_edges, &st2, &ferr);
            } else {
                cg_fill_options fo = {.max_hole_edges = o->max_hole_edges};
                fr = cg_fill_holes(m, &fo, &st2, &ferr);
            }
            if (fr == CG_ERR_NOMEM) { rc = cg_error_set(err, fr, "%s", ferr.msg); goto fail; }
            if (fr == CG_OK) {
                log->fill.filled += st2.filled;
                log->fill.faces_added += st2.faces_added;
                log->fill.vertices_added += st2.vertices_added;
                log->fill.skipped = st2.skipped;
            }
            if ((rc = refresh_wid(&w, err)) != CG_OK || (rc = reset_dead(&w, err)) != CG_OK) goto fail;
        }
    }
    if (!o->no_degenerate && !o->no_fill) {
        /* the filler's patches may hold slivers: the same collapse/flip */
        uint32_t before = log->degenerate_removed + log->needles_collapsed + log->caps_flipped;
        double t1 = now_s();
        if ((rc = fix_degenerate(&w, log, err)) != CG_OK) goto fail;
        log->step[CG_STEP_DEGENERATE].seconds += now_s() - t1;
        log->step[CG_STEP_DEGENERATE].changed = log->degenerate_removed + log->needles_collapsed + log->caps_flipped;
        if (log->step[CG_STEP_DEGENERATE].changed != before) {
            /* a sliver that could not be collapsed was removed: close that */
            cg_fill_stats st2;
            memset(&st2, 0, sizeof st2);
            cg_error ferr = {0};
            cg_fill_options fo = {.max_hole_edges = o->max_hole_edges};
            cg_result fr = o->fill_hook ? o->fill_hook(m, o->max_hole_edges, &st2, &ferr)
                                        : cg_fill_holes(m, &fo, &st2, &ferr);
            if (fr == CG_ERR_NOMEM) { rc = cg_error_set(err, fr, "%s", ferr.msg); goto fail; }
            if (fr == CG_OK && st2.filled) {
                log->fill.filled += st2.filled;
                log->fill.faces_added += st2.faces_added;
                log->fill.vertices_added += st2.vertices_added;
                if ((rc = refresh_wid(&w, err)) != CG_OK || (rc = reset_dead(&w, err)) != CG_OK) goto fail;
            }
        }
        if (log->step[CG_STEP_DEGENERATE].changed != before)
            snprintf(log->step[CG_STEP_DEGENERATE].detail, sizeof log->step[0].detail,
                     "%u faces removed, %u needles collapsed, %u caps flipped", log->degenerate_removed,
                     log->needles_collapsed, log->caps_flipped);
    }
    if (!o->no_unreferenced) {
        uint32_t more = 0;
        if ((rc = remap_vertices(m, NULL, &more, err)) != CG_OK) goto fail;
        log->unreferenced_removed += more;
        log->step[CG_STEP_UNREFERENCED].changed = log->unreferenced_removed;
        snprintf(log->step[CG_STEP_UNREFERENCED].detail, sizeof log->step[0].detail, "%u vertices removed",
                 log->unreferenced_removed);
        if ((rc = refresh_wid(&w, err)) != CG_OK) goto fail;
    }
    if (log->step[CG_STEP_OUTWARD].ran) {
        log->step[CG_STEP_OUTWARD].changed = log->components_flipped_outward;
        snprintf(log->step[CG_STEP_OUTWARD].detail, sizeof log->step[0].detail, "%u components turned outward",
                 log->components_flipped_outward);
    }
    if (!o->no_selfint && o->selfint && o->selfint->count) {
        step_begin(o, log, CG_STEP_SELFINT, "self-intersections", &t0);
        cg_error serr = {0};
        /* the list when there is a hook for it (one pass over the mesh,
         * not two), else the count */
        cg_index_list pl0 = {0};
        cg_result sr = o->selfint->pairs ? o->selfint->pairs(m, &pl0, &serr) : CG_ERR_UNSUPPORTED;
        if (sr == CG_OK) {
            log->selfint_before = pl0.n;
        } else {
            free(pl0.idx);
            pl0.idx = NULL;
            pl0.n = 0;
            sr = o->selfint->count(m, &log->selfint_before, &serr);
        }
        log->selfint_after = log->selfint_before;
        if (sr == CG_OK) log->selfint_checked = 1;
        if (sr == CG_OK && give_up_at && log->selfint_before >= give_up_at)
            sr = cg_error_set(&serr, CG_ERR_UNSUPPORTED, "not resolved: no fewer pairs than with the holes filled");
        int reverted = 0, local_done = 0;
        double sbudget = 0; /* the cut-and-refill tries' budget, seconds */
        uint32_t local_removed = 0, local_merged = 0;
        int local_refined = 0;
        if (sr == CG_OK && log->selfint_before && o->selfint->pairs) {
            /* Our own cut-and-refill first: fast, and it keeps attributes. */
            cg_mesh keep, alt;
            cg_mesh_init(&keep);
            cg_mesh_init(&alt);
            uint32_t alt_removed = 0, alt_merged = 0;
            int mode1_dropped = 1;
            /* more time for a large mesh with few pairs (a scan's local
             * defects: every round rebuilds the connectivity of the whole
             * mesh); not for assemblies crossing everywhere, which the
             * cut does not fix anyway */
            double scale = log->selfint_before < m->nf / 100 ? 1 + m->nf / 250000.0 : 1;
            sbudget = (budget > 0 ? budget : CG_REPAIR_SELFINT_BUDGET) * scale;
            double deadline = now_s() + sbudget;
            cg_report r0;
            cg_report_options ro = {0};
            if ((rc = cg_mesh_copy(&keep, m, err)) != CG_OK) { free(pl0.idx); goto fail; }
            if (cg_report_compute(&keep, &ro, &r0, &serr) == CG_OK) {
                /* 3: the union by winding numbers of the components in
                 * pairs (it keeps all of the surface that bounds the solid,
                 * and takes shells that cross themselves, but drops the
                 * attributes' seams); 0: union of the overlapping
                 * components, then cut and refill; 1: drop components
                 * stuck into larger ones, then cut; 2: cut and refill
                 * only.  The union first, except for a scan's few local
                 * defects (the same test as for the larger budget), where
                 * a cut is cheaper than a union of the whole surface. */
                static const int union_first[] = {3, 0, 1, 2}, cut_first[] = {0, 1, 2, 3};
                const int *order = scale > 1 ? cut_first : union_first;
                for (int oi = 0; oi < 4 && !local_done; oi++) {
                    int mode = order[oi];
                    cg_index_list pl = {0};
                    uint64_t left = UINT64_MAX;
                    uint32_t nrm = 0, merged = 0;
                    int dropped = 0;
                    if (mode == 0 && !o->selfint->unite) continue;
                    if (mode == 2 && !mode1_dropped) continue; /* the same cut as mode 1 */
                    if (mode == 3 && (!o->selfint->refine || pl0.n > CG_REPAIR_UNION_MAX_PAIRS)) continue;
                    if (now_s() > deadline) { w.budget_hit = 1; break; }
                    if (mode == 3 && w.strict_budget && now_s() + pl0.n * CG_REPAIR_UNION_SECONDS_PER_PAIR > deadline) {
                        w.budget_hit = 1; /* the union alone would take longer than the retry may */
                        continue;
                    }
                    if (pl0.idx && (pl.idx = xmalloc(2 * (size_t)pl0.n * sizeof *pl.idx)) != NULL) {
                        pl.n = pl0.n;
                        memcpy(pl.idx, pl0.idx, 2 * (size_t)pl0.n * sizeof *pl.idx);
                        if (mode == 3) {
                            rc = unite_rounds(&w, o, &pl, deadline, &left, &merged, &nrm, err);
                            if (rc == CG_OK && left == 0) local_merged = merged;
                        } else if (mode == 0) {
                            /* shells that intersect themselves first, then
                             * the union of the clean shells */
                            uint64_t ileft = 0;
                            rc = selfint_local(&w, o, 0, &pl, &ileft, &nrm, &dropped, deadline, 1, err);
                            if (rc == CG_OK && nrm) {
                                free(pl.idx);
                                pl.idx = NULL;
                                pl.n = 0;
                                if (o->selfint->pairs(m, &pl, &serr) != CG_OK) { free(pl.idx); pl.idx = NULL; pl.n = 0; }
                            } else if (rc == CG_OK) {
                                /* nothing cut: the filter above left only the intra pairs */
                                pl.n = pl0.n;
                                memcpy(pl.idx, pl0.idx, 2 * (size_t)pl0.n * sizeof *pl.idx);
                            }
                            if (rc == CG_OK && pl.n && now_s() > deadline) w.budget_hit = 1;
                            else if (rc == CG_OK && pl.n) rc = selfint_unite(&w, o, &pl, 0, &merged, err);
                            if (rc == CG_OK && merged) {
                                free(pl.idx);
                                pl.idx = NULL;
                                pl.n = 0;
                                if (o->selfint->pairs(m, &pl, &serr) != CG_OK) merged = 0;
                                left = pl.n;
                            }
                            if (!merged && nrm && pl.idx) left = pl.n;
                        }
                        if (rc == CG_OK && mode < 3 && (mode > 0 || merged || nrm) && pl.n) {
                            uint32_t n2 = 0;
                            rc = selfint_local(&w, o, mode == 1, &pl, &left, &n2, &dropped, deadline, 0, err);
                            nrm += n2;
                        }
                        if (rc != CG_OK) { free(pl.idx); free(pl0.idx); cg_report_free(&r0); cg_mesh_free(&keep); cg_mesh_free(&alt); goto fail; }
                        if (mode == 0 && merged) local_merged = merged;
                        if (mode == 1) mode1_dropped = dropped;
                    }
                    free(pl.idx);
                    if (left == 0 && selfint_result_ok(&keep, &r0, m, w.diag, mode == 3 ? SEL_REFINE : SEL_CUT)) {
                        local_done = 1;
                        local_refined = mode == 3;
                        local_removed = nrm;
                        log->selfint_after = 0;
                    } else {
                        /* A union drops the shells' parts inside the solid:
                         * their vertices are then far from the result, which
                         * is still the right solid.  Kept as the fallback
                         * when it invents nothing (its surface lies on the
                         * input's) and no cut keeps the shape. */
                        if ((mode == 0 || mode == 3) && merged && left == 0 && !alt.nf && selfint_result_ok(&keep, &r0, m, w.diag, SEL_UNION)) {
                            cg_mesh_move(&alt, m);
                            alt_removed = nrm;
                            alt_merged = merged;
                        }
                        local_merged = 0;
                        cg_mesh_free(m);
                        if ((rc = cg_mesh_copy(m, &keep, err)) != CG_OK) { free(pl0.idx); cg_report_free(&r0); cg_mesh_free(&keep); cg_mesh_free(&alt); goto fail; }
                    }
                }
                cg_report_free(&r0);
            }
            free(pl0.idx);
            pl0.idx = NULL;
            if (!local_done && alt.nf) {
                cg_mesh_move(m, &alt);
                local_done = 1;
                local_removed = alt_removed;
                local_merged = alt_merged;
                log->selfint_after = 0;
            }
            cg_mesh_free(&alt);
            cg_mesh_free(&keep);
            if (local_done && !o->no_unreferenced) {
                uint32_t more = 0;
                if ((rc = remap_vertices(m, NULL, &more, err)) != CG_OK) goto fail;
                log->unreferenced_removed += more;
                log->step[CG_STEP_UNREFERENCED].changed = log->unreferenced_removed;
                snprintf(log->step[CG_STEP_UNREFERENCED].detail, sizeof log->step[0].detail, "%u vertices removed",
                         log->unreferenced_removed);
            }
            if ((rc = refresh_wid(&w, err)) != CG_OK || (rc = reset_dead(&w, err)) != CG_OK) goto fail;
        }
        free(pl0.idx); /* when the cut-and-refill tries did not run */
        /* CGAL's removal costs tens of seconds on meshes with thousands of
         * pairs and never paid off there on the corpus: capped */
        if (sr == CG_OK && log->selfint_before && !local_done && o->selfint->resolve && m->nf <= CG_REPAIR_RESOLVE_MAX_FACES &&
            log->selfint_before <= CG_REPAIR_RESOLVE_MAX_PAIRS) {
            /* Keep the result only when it is no worse: the resolver may
             * open a closed mesh or eat much of the surface. */
            cg_mesh keep;
            cg_mesh_init(&keep);
            if ((rc = cg_mesh_copy(&keep, m, err)) != CG_OK) goto fail;
            cg_report r0, r1;
            cg_report_options ro = {0};
            int have0 = cg_report_compute(&keep, &ro, &r0, &serr) == CG_OK;
            sr = o->selfint->resolve(m, &log->selfint_after, &serr);
            if (sr == CG_ERR_NOMEM) { cg_mesh_free(&keep); if (have0) cg_report_free(&r0); rc = cg_error_set(err, sr, "%s", serr.msg); goto fail; }
            int worse = sr != CG_OK;
            if (!worse && have0 && cg_report_compute(m, &ro, &r1, &serr) == CG_OK) {
                worse = (r0.closed && !r1.closed) || (r0.manifold && !r1.manifold) || (r0.oriented && !r1.oriented) ||
                        r1.area < 0.97 * r0.area || r1.degenerate_faces > r0.degenerate_faces;
                cg_report_free(&r1);
            }
            if (have0) cg_report_free(&r0);
            if (worse) {
                cg_mesh_move(m, &keep);
                log->selfint_after = log->selfint_before;
                reverted = sr == CG_OK ? 1 : 2;
                sr = CG_OK;
            }
            cg_mesh_free(&keep);
        }
        log->step[CG_STEP_SELFINT].changed = log->selfint_before - log->selfint_after;
        if (sr != CG_OK)
            snprintf(log->step[CG_STEP_SELFINT].detail, sizeof log->step[0].detail, "failed: %.140s", serr.msg);
        else {
            char note[96];
            if (reverted == 2) snprintf(note, sizeof note, " (resolver failed: %.70s)", serr.msg);
            else snprintf(note, sizeof note, "%s", reverted == 1 ? " (resolution made the mesh worse: reverted)"
                                             : !local_done ? ""
                                             : local_refined ? " (united: the parts inside the solid removed)"
                                             : local_merged ? (local_removed ? " (components united, cut out and refilled)" : " (components united)")
                                             : local_removed ? " (cut out and refilled)" : "");
            snprintf(log->step[CG_STEP_SELFINT].detail, sizeof log->step[0].detail,
                     "%llu intersecting face pairs, %llu left%s", (unsigned long long)log->selfint_before,
                     (unsigned long long)log->selfint_after, note);
        }
        if (w.budget_hit) {
            size_t k = strlen(log->step[CG_STEP_SELFINT].detail);
            snprintf(log->step[CG_STEP_SELFINT].detail + k, sizeof log->step[0].detail - k,
                     " (tries stopped at their %.3g s time budget)", sbudget);
            log->step[CG_STEP_SELFINT].budget_hit = 1;
        }
        step_end(log, CG_STEP_SELFINT, t0);
    }
    free(w.wid);
    free(w.dead);
    if (!o->no_report) {
        cg_report_options ro = {0};
        if ((rc = cg_report_compute(m, &ro, &log->after, err)) != CG_OK) {
            cg_report_free(&log->before);
            return rc;
        }
        log->have_reports = 1;
        log->area_after = log->after.area;
    } else {
        log->area_after = cg_mesh_area(m);
    }
    log->seconds = now_s() - tstart;
    if (log == &lg) cg_repair_log_free(&lg);
    return CG_OK;
fail:
    free(w.wid);
    free(w.dead);
    if (!o->no_report) cg_report_free(&log->before);
    return rc;
}

/* The report of m, or of the log when it has one. */
static cg_result final_report(const cg_mesh *m, const cg_repair_log *log, cg_report *r, int *own, cg_error *err) {
    *own = 0;
    if (log->have_reports) {
        *r = log->after;
        return CG_OK;
    }
    cg_report_options ro = {0};
    cg_result rc = cg_report_compute(m, &ro, r, err);
    if (rc == CG_OK) *own = 1;
    return rc;
}

/* The pipeline, and when its hole filling left self-intersections that the
 * cut could not resolve (the patches of a wide opening run through the
 * surface: beetle.obj), once more with the filling left to the
 * self-intersection step, which cuts the crossing faces out and refills
 * what is open then.  The second result is kept only when it is free of
 * intersections and no worse otherwise. */
cg_result cg_repair(cg_mesh *m, const cg_repair_options *opt, cg_repair_log *logp, cg_error *err) {
    cg_repair_options o0;
    memset(&o0, 0, sizeof o0);
    const cg_repair_options *o = opt ? opt : &o0;
    if (o->no_fill || o->no_selfint || !o->selfint || !o->selfint->count) return repair_once(m, o, logp, 0, 0, err);
    cg_repair_log lg;
    cg_repair_log *log = logp ? logp : &lg;
    cg_mesh orig;
    cg_mesh_init(&orig);
    double tstart = now_s();
    cg_result rc = cg_mesh_copy(&orig, m, err);
    if (rc != CG_OK) return rc;
    rc = repair_once(m, o, log, 0, 0, err);
    if (rc != CG_OK || !log->selfint_checked || log->selfint_after == 0 || !log->fill.faces_added) {
        cg_mesh_free(&orig);
        if (rc == CG_OK && log == &lg) cg_repair_log_free(&lg);
        return rc;
    }
    /* our cut and refill only, within a fraction of the first run's time
     * (where it pays off it takes a fraction of a second) */
    cg_repair_options o2 = *o;
    cg_selfint_hooks h2 = *o->selfint;
    h2.resolve = NULL;
    o2.selfint = &h2;
    o2.no_fill = 1;
    double budget = 0.25 * log->seconds;
    budget = budget < 0.5 ? 0.5 : budget > 2.0 ? 2.0 : budget;
    cg_repair_log l2;
    cg_error e2 = {0};
    uint64_t first_left = log->selfint_after;
    int better = 0, ran2 = 0, hit2 = 0;
    double t2 = now_s(), first_seconds = log->seconds;
    if (repair_once(&orig, &o2, &l2, first_left, budget, &e2) == CG_OK) {
        ran2 = 1;
        hit2 = l2.step[CG_STEP_SELFINT].budget_hit;
        cg_report r1, r2;
        int own1 = 0, own2 = 0;
        if (l2.selfint_checked && l2.selfint_after == 0 && final_report(m, log, &r1, &own1, &e2) == CG_OK) {
            if (final_report(&orig, &l2, &r2, &own2, &e2) == CG_OK) {
                /* a flat sheet closed onto itself by its fill (a strip
                 * whose two sides now touch) encloses nothing: its being
                 * closed counts for nothing against the intersections */
                int flat1 = r1.closed && !(fabs(r1.volume) > 1e-6 * pow(r1.area, 1.5));
                better = flat1 ? l2.area_after >= 0.9 * l2.area_before
                               : (r2.closed || !r1.closed) && (r2.manifold || !r1.manifold) &&
                                     (r2.oriented || !r1.oriented) && (r2.volume > 0 || !(r1.volume > 0)) &&
                                     r2.closed_components >= r1.closed_components &&
                                     l2.area_after >= 0.9 * l2.area_before;
                if (own2) cg_report_free(&r2);
            }
            if (own1) cg_report_free(&r1);
        }
        if (better) {
            cg_repair_log_free(log);
            *log = l2;
            cg_mesh_free(m);
            cg_mesh_move(m, &orig);
            log->step[CG_STEP_FILL].ran = 1;
            snprintf(log->step[CG_STEP_FILL].detail, sizeof log->step[0].detail,
                     "left to the self-intersection step (filling first left %llu intersecting pairs; that run took "
                     "%.2f s)", (unsigned long long)first_left, first_seconds);
        } else {
            cg_repair_log_free(&l2);
        }
    }
    /* the retry, kept or not, is in the report */
    log->retried = 1;
    log->retry_kept = better;
    log->retry_budget_hit = hit2;
    log->retry_seconds = now_s() - t2;
    if (!better) {
        cg_repair_step *fs = &log->step[CG_STEP_FILL];
        size_t k = strlen(fs->detail);
        snprintf(fs->detail + k, sizeof fs->detail - k, "; retried with the filling left to the cut: %s (%.2f s%s)",
                 !ran2 ? "failed" : "not better", log->retry_seconds, hit2 ? ", stopped at its budget" : "");
    }
    if (hit2) log->step[CG_STEP_FILL].budget_hit = 1;
    log->seconds = now_s() - tstart; /* both runs */
    cg_mesh_free(&orig);
    if (log == &lg) cg_repair_log_free(&lg);
    return CG_OK;
}
