/* simplify_sloppy.c - grid vertex clustering for cg_simplify
 * (CG_SIMPLIFY_SLOPPY): vertices snap to the cells of the largest grid
 * that keeps at most the target faces, each used cell becomes one vertex
 * at its quadric-optimal point (after meshoptimizer's sloppy simplifier).
 * Shared pieces: simplify_internal.h. */
#include "simplify_internal.h"
#include "cg_geom.h"
#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

/* ---- sloppy: grid vertex clustering ----------------------------------------- */
typedef struct sloppy {
    const cg_mesh *m;
    float lo[3];
    double scale;   /* cells per unit length for the current grid */
    uint32_t grid;
    uint32_t *vid;  /* nv: cell id */
    uint32_t count[2];
    int threads;
    /* face planes into the cells (planes_range) */
    double center[3];
    const uint32_t *cell; /* nv: dense cell index */
    quad *cq[2];          /* nc: cell quadrics, one array per thread */
    uint32_t *tri;        /* 3 * nf: faces spanning three cells, as cells */
} sloppy;

typedef struct sjob {
    sloppy *s;
    void (*fn)(sloppy *, uint32_t, uint32_t, int);
} sjob;

static void sjob_range(void *arg, unsigned t, size_t lo, size_t hi) {
    const sjob *j = arg;
    j->fn(j->s, (uint32_t)lo, (uint32_t)hi, (int)t);
}

/* fn over [0, n), in two halves (slots 0 and 1) on two threads when it
 * pays; count[1] is 0 when slot 1 did not run. */
static void sparallel(sloppy *s, uint32_t n, void (*fn)(sloppy *, uint32_t, uint32_t, int)) {
    sjob j = {s, fn};
    unsigned k = s->threads >= 2 && n >= 50000 ? 2 : 1;
    cg_parallel_for(k, n, sjob_range, &j);
    if (k == 1) s->count[1] = 0;
}

static void ids_range(sloppy *s, uint32_t lo, uint32_t hi, int slot) {
    (void)slot;
    const float *p = s->m->pos;
    uint32_t g = s->grid, gm = g - 1;
    for (uint32_t v = lo; v < hi; v++) {
        uint32_t k[3];
        for (int i = 0; i < 3; i++) {
            double x = ((double)p[3 * (size_t)v + i] - s->lo[i]) * s->scale;
            k[i] = x >= 0 ? (x < gm ? (uint32_t)x : gm) : 0;
        }
        s->vid[v] = (k[0] * g + k[1]) * g + k[2];
    }
}

static void count_range(sloppy *s, uint32_t lo, uint32_t hi, int slot) {
    const uint32_t *c = s->m->corners, *id = s->vid;
    uint32_t n = 0;
    for (uint32_t f = lo; f < hi; f++) {
        uint32_t a = id[c[3 * f]], b = id[c[3 * f + 1]], d = id[c[3 * f + 2]];
        n += a != b && b != d && a != d;
    }
    s->count[slot] = n;
}

/* grid = cells along the longest side; fractional, so that the count can
 * be steered finely (one cell more on a side is several percent more
 * faces at low targets) */
static uint32_t sloppy_count(sloppy *s, double grid, double extent) {
    s->grid = (uint32_t)ceil(grid);
    s->scale = extent > 0 ? grid / extent : 0;
    s->count[0] = s->count[1] = 0;
    sparallel(s, s->m->nv, ids_range);
    sparallel(s, s->m->nf, count_range);
    return s->count[0] + s->count[1];
}


/* Face planes into the cells of their corners (area-weighted), and the
 * faces that span three cells, from tri[3 * lo] on; count[slot] gets how
 * many.  Each thread adds to its own quadric array. */
static void planes_range(sloppy *s, uint32_t lo, uint32_t hi, int slot) {
    const cg_mesh *m = s->m;
    const uint32_t *cell = s->cell;
    quad *cq = s->cq[slot];
    uint32_t *tri = s->tri + 3 * (size_t)lo, nt = 0;
    for (uint32_t f = lo; f < hi; f++) {
        const uint32_t *fc = m->corners + 3 * (size_t)f;
        uint32_t a = cell[fc[0]], b = cell[fc[1]], c = cell[fc[2]];
        double p[3][3];
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) p[k][i] = (double)m->pos[3 * (size_t)fc[k] + i] - s->center[i];
        double n[3];
        face_normal(p[0], p[1], p[2], n);
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0) {
            n[0] /= l; n[1] /= l; n[2] /= l;
            double d = -(n[0] * p[0][0] + n[1] * p[0][1] + n[2] * p[0][2]), w = l * 0.5;
            /* once per distinct cell, weighted by its corners (most faces lie in one cell) */
            if (a == b && b == c) {
                quad_plane(&cq[a], n[0], n[1], n[2], d, 3 * w);
            } else if (a == b || b == c || a == c) {
                uint32_t two = a == b || a == c ? a : b, one = a == b ? c : a == c ? b : a;
                quad_plane(&cq[two], n[0], n[1], n[2], d, 2 * w);
                quad_plane(&cq[one], n[0], n[1], n[2], d, w);
            } else {
                quad_plane(&cq[a], n[0], n[1], n[2], d, w);
                quad_plane(&cq[b], n[0], n[1], n[2], d, w);
                quad_plane(&cq[c], n[0], n[1], n[2], d, w);
            }
        }
        if (a != b && b != c && a != c) { tri[3 * nt] = a; tri[3 * nt + 1] = b; tri[3 * nt + 2] = c; nt++; }
    }
    s->count[slot] = nt;
}

cg_result simplify_sloppy(const cg_mesh *m, cg_mesh *out, const cg_simplify_options *o,
                          cg_simplify_stats *st, cg_error *err) {
    TSTART;
    sloppy s;
    memset(&s, 0, sizeof s);
    s.m = m;
    s.threads = o->threads > 0 ? o->threads : 2;
    float hi[3];
    cg_bbox(m->pos, m->nv, s.lo, hi);
    double center[3], diag = simplify_bbox_diag(m, center);
    double extent = 0;
    for (int i = 0; i < 3; i++) if (hi[i] - s.lo[i] > extent) extent = (double)hi[i] - s.lo[i];
    uint32_t target = simplify_face_target(o, m->nf);
    s.vid = cg_alloc_big((size_t)(m->nv + 1) * sizeof *s.vid);
    if (!s.vid) return cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory");
    /* Largest grid whose clustering keeps at most target faces; with only
     * an error limit, the grid whose cell is that size. */
    double lo = 1, hi_g = 1024, best = 1;
    if (target >= m->nf && o->max_error > 0) {
        double cell = o->max_error * diag;
        best = cell > 0 ? fmin(1024, ceil(extent / cell)) : 1024;
        if (best < 1) best = 1;
        sloppy_count(&s, best, extent);
    } else {
        /* The count grows about as the grid squared: guess from the last
         * count (meshoptimizer's interpolation search), kept inside the
         * bracket, bisect when it would not move; stop within 1% under the
         * target, or when the bracket is a hundredth of a cell wide. */
        double g = 32, last = 0;
        for (int it = 0; it < 16 && hi_g - lo > 0.01; it++) {
            uint32_t n = sloppy_count(&s, g, extent);
#ifdef CG_SIMPLIFY_TIMING
            fprintf(stderr, "  grid %.3f: %u faces (target %u)\n", g, n, target);
#endif
            last = g;
            if (n <= target) {
                best = g;
                lo = g;
                if (n >= target - target / 100) break;
            } else {
                hi_g = g;
            }
            double guess = n ? g * sqrt((double)target / n) : 2.0 * g;
            g = guess > lo && guess < hi_g ? guess : 0.5 * (lo + hi_g);
            if (fabs(g - last) < 1e-3) g = 0.5 * (lo + hi_g);
        }
        if (last != best) sloppy_count(&s, best, extent); /* vid must hold best's cells */
    }

    TMARK("grid");
    /* Cells: hash the ids to dense indices. */
    /* Sized for the cells the target suggests, grown when that is short:
     * fresh memory is slow to touch. */
    uint32_t cap = 1, want = target < m->nv / 2 ? 2 * target + 1024 : m->nv;
    if (want > m->nv) want = m->nv;
    while (cap < 2 * want + 2) cap <<= 1;
    uint32_t *tab = cg_alloc_big((size_t)cap * 2 * sizeof *tab); /* (id, cell) pairs */
    uint32_t *cell = cg_alloc_big((size_t)(m->nv + 1) * sizeof *cell);
    quad *cq = NULL;
    double *csum = NULL;
    uint32_t *rep = NULL, *tri = NULL;
    cg_result r = CG_OK;
    if (!tab || !cell) goto nomem;
    uint32_t nc;
restart:
    memset(tab, 0xff, (size_t)cap * 2 * sizeof *tab);
    nc = 0;
    for (uint32_t v = 0; v < m->nv; v++) {
        uint32_t id = s.vid[v], k = hash32(id) & (cap - 1);
        while (tab[2 * k] != NONE && tab[2 * k] != id) k = (k + 1) & (cap - 1);
        if (tab[2 * k] == NONE) {
            if (2 * (nc + 1) > cap) { /* more cells than guessed */
                free(tab);
                cap <<= 1;
                if (!(tab = cg_alloc_big((size_t)cap * 2 * sizeof *tab))) goto nomem;
                goto restart;
            }
            tab[2 * k] = id;
            tab[2 * k + 1] = nc++;
        }
        cell[v] = tab[2 * k + 1];
    }
    TMARK("cells");
    cq = cg_calloc_big((size_t)nc + 1, sizeof *cq);
    csum = cg_calloc_big(4 * (size_t)nc + 1, sizeof *csum);
    rep = cg_alloc_big((size_t)(nc + 1) * sizeof *rep);
    tri = cg_alloc_big((size_t)(3 * (size_t)m->nf + 1) * sizeof *tri);
    if (!cq || !csum || !rep || !tri) goto nomem;
    for (uint32_t i = 0; i < nc; i++) rep[i] = NONE;
    for (uint32_t v = 0; v < m->nv; v++) {
        double *a = csum + 4 * (size_t)cell[v];
        for (int i = 0; i < 3; i++) a[i] += (double)m->pos[3 * (size_t)v + i] - center[i];
        a[3] += 1;
        if (rep[cell[v]] == NONE) rep[cell[v]] = v;
    }
    /* Face planes into the cells of their corners; keep faces spanning 3
     * cells.  With two threads the second sums into its own quadrics and
     * writes its faces from the middle of tri on. */
    memcpy(s.center, center, sizeof center);
    s.cell = cell;
    s.cq[0] = cq;
    s.tri = tri;
    int two = s.threads >= 2 && m->nf >= 50000;
    if (two && !(s.cq[1] = cg_calloc_big((size_t)nc + 1, sizeof *cq))) goto nomem;
    s.count[0] = s.count[1] = 0;
    if (two) sparallel(&s, m->nf, planes_range);
    else planes_range(&s, 0, m->nf, 0);
    uint32_t nt = s.count[0];
    if (s.count[1]) {
        memmove(tri + 3 * (size_t)nt, tri + 3 * (size_t)(m->nf / 2), 3 * (size_t)s.count[1] * sizeof *tri);
        nt += s.count[1];
    }
    if (s.cq[1]) {
        for (uint32_t i = 0; i < nc; i++) quad_add(&cq[i], &s.cq[1][i]);
        free(s.cq[1]);
        s.cq[1] = NULL;
    }
    TMARK("planes");
    /* Drop repeated triangles (same three cells, either winding). */
    if (cap < 2 * (size_t)nt + 2) {
        while (cap < 2 * (size_t)nt + 2) cap <<= 1;
        free(tab);
        if (!(tab = cg_alloc_big((size_t)cap * 2 * sizeof *tab))) goto nomem;
    }
    memset(tab, 0xff, (size_t)cap * 2 * sizeof *tab);
    uint32_t kept = 0;
    for (uint32_t t = 0; t < nt; t++) {
        uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
        uint32_t x = a < b ? a : b, y = a < b ? b : a, z = c;
        if (z < x) { uint32_t w = x; x = z; z = w; }
        if (z < y) { uint32_t w = y; y = z; z = w; }
        uint32_t h = hash32(x * 0x9e3779b1u ^ hash32(y * 0x85ebca6bu ^ hash32(z))), k = h & (cap - 1);
        int dup = 0;
        while (tab[2 * k] != NONE) {
            uint32_t u = tab[2 * k + 1];
            uint32_t ua = tri[3 * u], ub = tri[3 * u + 1], uc = tri[3 * u + 2];
            if (tab[2 * k] == h && (ua == x || ub == x || uc == x) && (ua == y || ub == y || uc == y) &&
                (ua == z || ub == z || uc == z)) { dup = 1; break; }
            k = (k + 1) & (cap - 1);
        }
        if (dup) continue;
        if (h == NONE) h = 0;
        tab[2 * k] = h;
        tab[2 * k + 1] = kept;
        memmove(tri + 3 * kept, tri + 3 * t, 3 * sizeof *tri);
        kept++;
    }
    TMARK("dedup");
    /* Used cells become output vertices. */
    uint32_t *vmap = cell; /* reuse: cell index -> output vertex */
    for (uint32_t i = 0; i < nc; i++) vmap[i] = NONE;
    uint32_t nvo = 0;
    for (uint32_t t = 0; t < 3 * kept; t++)
        if (vmap[tri[t]] == NONE) vmap[tri[t]] = nvo++;
    cg_mesh_init(out);
    r = cg_mesh_alloc(out, nvo, simplify_attr_flags(m), kept, 3 * kept, 0, err);
    if (r) goto done;
    double max_err = 0, cellsize = extent / best;
    for (uint32_t i = 0; i < nc; i++) {
        uint32_t j = vmap[i];
        if (j == NONE) continue;
        const double *a = csum + 4 * (size_t)i;
        double mean[3] = {a[0] / a[3], a[1] / a[3], a[2] / a[3]}, p[3];
        /* Quadric-optimal point, unless it leaves the cell's neighbourhood. */
        if (!quad_solve(&cq[i], mean, p) ||
            fabs(p[0] - mean[0]) > cellsize || fabs(p[1] - mean[1]) > cellsize || fabs(p[2] - mean[2]) > cellsize)
            memcpy(p, mean, sizeof p);
        double e = cq[i].w > 0 ? quad_eval(&cq[i], p) / cq[i].w : 0;
        if (e > max_err) max_err = e;
        for (int k = 0; k < 3; k++) out->pos[3 * (size_t)j + k] = (float)(p[k] + center[k]);
        uint32_t v = rep[i];
        if (m->nrm) memcpy(out->nrm + 3 * (size_t)j, m->nrm + 3 * (size_t)v, 3 * sizeof(float));
        if (m->uv) memcpy(out->uv + 2 * (size_t)j, m->uv + 2 * (size_t)v, 2 * sizeof(float));
        if (m->col) memcpy(out->col + 4 * (size_t)j, m->col + 4 * (size_t)v, 4 * sizeof(float));
    }
    for (uint32_t t = 0; t < 3 * kept; t++) out->corners[t] = vmap[tri[t]];
    r = simplify_copy_tables(m, out, err);
    TMARK("output");
    simplify_collapse_stats(st, out, target, max_err, diag, 0, 0);
    if (st) st->grid = (uint32_t)ceil(best); /* cells along the longest side, the last one partly used */
    goto done;
nomem:
    r = cg_error_set(err, CG_ERR_NOMEM, "simplify: out of memory clustering %u vertices", m->nv);
done:
    free(s.vid); free(tab); free(cell); free(cq); free(s.cq[1]); free(csum); free(rep); free(tri);
    return r;
}
