/* cg_triangulate.c - polygons to triangles: ear clipping in the polygon's
 * plane with exact orientation tests (see cg_triangulate.h). */
#include "cg_triangulate.h"
#include "cg_predicates.h"

#include "cg_alloc_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NONE UINT32_MAX

/* ---- exact orientation ------------------------------------------------------ */

/* Twice the signed area of (a, b, c), or only its sign (+-1, 0) when the
 * double evaluation cannot be trusted (coordinates are floats, widened). */
static inline double orient(const double *x, const double *y, uint32_t a, uint32_t b, uint32_t c) {
    return cg_orient2d_f(x[a], y[a], x[b], y[b], x[c], y[c]);
}

/* ---- scratch ------------------------------------------------------------------ */

void cg_tri_scratch_free(cg_tri_scratch *s) {
    if (!s) return;
    free(s->buf);
    s->buf = NULL;
    s->cap = 0;
}

static void *scratch_get(cg_tri_scratch *s, size_t bytes) {
    if (bytes <= s->cap) return s->buf;
    size_t cap = s->cap ? s->cap : 4096;
    while (cap < bytes) cap *= 2;
    void *p = cg_alloc_big(cap);
    if (!p) return NULL;
    free(s->buf);
    s->buf = p;
    s->cap = cap;
    return p;
}

/* ---- ear clipping --------------------------------------------------------- */

typedef struct ec {
    const double *x, *y;
    uint32_t *prev, *next;
    int8_t *cls;      /* +1 strictly convex, 0 collinear or repeated, -1 reflex */
    uint8_t *inset;   /* in the grid of not-strictly-convex vertices */
    uint32_t *gnext, *gprev, *head;
    uint32_t *dq, ndq;  /* corners to drop first: repeated positions and spikes */
    int G;
    double x0, y0, sx, sy; /* grid origin and cells per unit */
    double sgn;            /* +1 when the polygon is counter-clockwise in (x, y) */
    const uint32_t *loop;
    uint32_t *out;
    size_t nout;
    unsigned flags;
} ec;

static inline double O(const ec *E, uint32_t a, uint32_t b, uint32_t c) { return E->sgn * orient(E->x, E->y, a, b, c); }

static inline int cell_x(const ec *E, double x) {
    double f = (x - E->x0) * E->sx;
    int i = f > 0 ? (int)f : 0;
    return i < E->G ? i : E->G - 1;
}
static inline int cell_y(const ec *E, double y) {
    double f = (y - E->y0) * E->sy;
    int i = f > 0 ? (int)f : 0;
    return i < E->G ? i : E->G - 1;
}

static void set_add(ec *E, uint32_t v) {
    if (E->inset[v]) return;
    uint32_t c = (uint32_t)cell_y(E, E->y[v]) * (uint32_t)E->G + (uint32_t)cell_x(E, E->x[v]);
    E->inset[v] = 1;
    E->gprev[v] = NONE;
    E->gnext[v] = E->head[c];
    if (E->head[c] != NONE) E->gprev[E->head[c]] = v;
    E->head[c] = v;
}

static void set_del(ec *E, uint32_t v) {
    if (!E->inset[v]) return;
    E->inset[v] = 0;
    if (E->gprev[v] != NONE) {
        E->gnext[E->gprev[v]] = E->gnext[v];
    } else {
        uint32_t c = (uint32_t)cell_y(E, E->y[v]) * (uint32_t)E->G + (uint32_t)cell_x(E, E->x[v]);
        E->head[c] = E->gnext[v];
    }
    if (E->gnext[v] != NONE) E->gprev[E->gnext[v]] = E->gprev[v];
}

static inline int same_point(const ec *E, uint32_t p, uint32_t q) { return E->x[p] == E->x[q] && E->y[p] == E->y[q]; }

/* A corner with nothing on one side: its position repeats a neighbour's,
 * or the boundary turns back on itself there (a spike).  Its triangle has
 * no area, and dropping it leaves the same region. */
static int droppable(const ec *E, uint32_t v) {
    uint32_t a = E->prev[v], c = E->next[v];
    if (same_point(E, v, a) || same_point(E, v, c)) return 1;
    double ux = E->x[v] - E->x[a], uy = E->y[v] - E->y[a], wx = E->x[c] - E->x[v], wy = E->y[c] - E->y[v];
    return ux * wx + uy * wy <= 0; /* collinear (the caller knows) and turning back */
}

static void classify(ec *E, uint32_t v) {
    double o = O(E, E->prev[v], v, E->next[v]);
    E->cls[v] = (int8_t)(o > 0 ? 1 : o < 0 ? -1 : 0);
    if (E->cls[v] > 0) set_del(E, v);
    else set_add(E, v);
    if (E->cls[v] == 0 && droppable(E, v)) E->dq[E->ndq++] = v;
}

/* Does the edge from corner k of ear (a, b, c) to q point strictly into the
 * ear's angle at k?  (The ear is positive: its inside is left of a->b,
 * b->c and c->a.) */
static int enters(const ec *E, uint32_t a, uint32_t b, uint32_t c, int k, uint32_t q) {
    if (k == 0) return O(E, a, b, q) > 0 && O(E, c, a, q) > 0;
    if (k == 1) return O(E, a, b, q) > 0 && O(E, b, c, q) > 0;
    return O(E, b, c, q) > 0 && O(E, c, a, q) > 0;
}

/* Is the positive triangle (a, b, c) free of other (not strictly convex)
 * vertices, in its closed area?  A vertex at one of its corners (the
 * polygon touches itself there) is allowed when neither of its edges goes
 * into the triangle. */
static int ear_free(const ec *E, uint32_t a, uint32_t b, uint32_t c) {
    const double *x = E->x, *y = E->y;
    double lx = fmin(x[a], fmin(x[b], x[c])), hx = fmax(x[a], fmax(x[b], x[c]));
    double ly = fmin(y[a], fmin(y[b], y[c])), hy = fmax(y[a], fmax(y[b], y[c]));
    int i0 = cell_x(E, lx), i1 = cell_x(E, hx), j0 = cell_y(E, ly), j1 = cell_y(E, hy);
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++)
            for (uint32_t p = E->head[(size_t)j * E->G + i]; p != NONE; p = E->gnext[p]) {
                if (p == a || p == b || p == c) continue;
                if (x[p] < lx || x[p] > hx || y[p] < ly || y[p] > hy) continue;
                if (O(E, a, b, p) < 0 || O(E, b, c, p) < 0 || O(E, c, a, p) < 0) continue;
                int k = same_point(E, p, a) ? 0 : same_point(E, p, b) ? 1 : same_point(E, p, c) ? 2 : -1;
                if (k < 0) return 0;
                if (enters(E, a, b, c, k, E->prev[p]) || enters(E, a, b, c, k, E->next[p])) return 0;
            }
    return 1;
}

static inline int is_ear(const ec *E, uint32_t b) {
    return E->cls[b] > 0 && ear_free(E, E->prev[b], b, E->next[b]);
}

static inline double len2(const ec *E, uint32_t a, uint32_t b) {
    double dx = E->x[b] - E->x[a], dy = E->y[b] - E->y[a];
    return dx * dx + dy * dy;
}

/* The strip goes on at b when b is an ear whose new diagonal is at most
 * 1.5 times as long as the last one (a round stretch's chords grow by at
 * most that: 2 edges, 3, 4, ...).  Beyond it the strip would reach across
 * the polygon (from one spike of a star to the next) or double its chord
 * (the every-other-vertex pattern of tiny caps), and the scan's nearby
 * ears are better. */
static inline int strip_ear(const ec *E, uint32_t b, double last2) {
    return len2(E, E->prev[b], E->next[b]) <= 2.25 * last2 && is_ear(E, b);
}

/* Cut the ear at b: emit (prev, b, next), unlink b, reclassify its
 * neighbours. */
static void clip(ec *E, uint32_t b) {
    uint32_t a = E->prev[b], c = E->next[b];
    uint32_t *o = E->out + 3 * E->nout++;
    o[0] = E->loop[a], o[1] = E->loop[b], o[2] = E->loop[c];
    E->next[a] = c;
    E->prev[c] = a;
    set_del(E, b);
    E->cls[b] = 2; /* gone */
    classify(E, a);
    classify(E, c);
}

/* The polygon's vertices 0..n-1 in E (x, y, sgn set); writes n-2 triangles. */
static void ear_clip(ec *E, uint32_t n, uint32_t start) {
    for (uint32_t i = 0; i < n; i++) {
        E->prev[i] = i ? i - 1 : n - 1;
        E->next[i] = i + 1 < n ? i + 1 : 0;
        E->inset[i] = 0;
    }
    for (int c = 0; c < E->G * E->G; c++) E->head[c] = NONE;
    E->ndq = 0;
    for (uint32_t i = 0; i < n; i++) classify(E, i);

    uint32_t rem = n, v = start, stop = start;
    int level = 1, strip = 0, fwd_first = 1;
    uint32_t sa = NONE, sc = NONE; /* ends of the last cut diagonal */
    while (rem > 3) {
        if (E->ndq) {
            uint32_t d = E->dq[--E->ndq];
            if (E->cls[d] != 0 || !droppable(E, d)) continue; /* gone or changed since */
            E->flags |= CG_TRI_DEGENERATE;
            uint32_t c = E->next[d];
            clip(E, d);
            rem--;
            strip = 0;
            level = 1;
            v = stop = c;
            continue;
        }
        if (strip) {
            /* continue the strip: the ear beyond the new diagonal, on the
             * side not taken last time first */
            uint32_t first = fwd_first ? sc : sa, second = fwd_first ? sa : sc;
            double last2 = len2(E, sa, sc);
            uint32_t pick = strip_ear(E, first, last2) ? first : strip_ear(E, second, last2) ? second : NONE;
            if (pick != NONE) {
                int fwd = pick == sc;
                sa = E->prev[pick], sc = E->next[pick];
                clip(E, pick);
                rem--;
                fwd_first = !fwd;
                v = sc; /* live */
                continue;
            }
            strip = 0;
            v = sc;
            stop = v;
        }
        int cut = 0;
        if (level == 1) {
            cut = is_ear(E, v);
        } else if (level == 2) {
            cut = E->cls[v] == 0; /* zero-area ear at a repeated or collinear corner */
            if (cut) E->flags |= CG_TRI_DEGENERATE;
        } else if (level == 3) {
            cut = E->cls[v] > 0; /* most convex we have: cut regardless */
            if (cut) E->flags |= CG_TRI_FORCED;
        } else {
            cut = 1;
            E->flags |= CG_TRI_FORCED;
        }
        if (cut) {
            uint32_t a = E->prev[v], c = E->next[v];
            clip(E, v);
            rem--;
            if (level == 1) {
                strip = 1;
                sa = a, sc = c;
                fwd_first = 1;
            }
            level = 1;
            v = c;
            stop = v;
            continue;
        }
        v = E->next[v];
        if (v == stop) level++;
    }
    uint32_t a = E->prev[v], c = E->next[v];
    uint32_t *o = E->out + 3 * E->nout++;
    o[0] = E->loop[a], o[1] = E->loop[v], o[2] = E->loop[c];
    if (E->flags == 0 && !(O(E, a, v, c) > 0)) E->flags |= O(E, a, v, c) == 0 ? CG_TRI_DEGENERATE : CG_TRI_FORCED;
}

static void fan(const uint32_t *loop, size_t n, uint32_t *out) {
    for (size_t i = 1; i + 1 < n; i++) {
        out[3 * (i - 1)] = loop[0];
        out[3 * (i - 1) + 1] = loop[i];
        out[3 * (i - 1) + 2] = loop[i + 1];
    }
}

size_t cg_triangulate_polygon(const float *pos, const uint32_t *loop, size_t n, uint32_t *out, cg_tri_scratch *scratch,
                              unsigned *flags, cg_error *err) {
    if (flags) *flags = 0;
    if (n < 3) return 0;
    if (n == 3) {
        out[0] = loop[0], out[1] = loop[1], out[2] = loop[2];
        return 1;
    }
    if (n > UINT32_MAX / 4) { /* cannot be indexed: a fan, flagged */
        fan(loop, n, out);
        if (flags) *flags = CG_TRI_FORCED;
        return n - 2;
    }
    /* Newell normal about the first corner (translation-invariant, so far
     * from the origin loses nothing), to pick the plane to work in. */
    double nn[3] = {0, 0, 0};
    const float *p0 = pos + 3 * (size_t)loop[0];
    for (size_t i = 0; i < n; i++) {
        const float *p = pos + 3 * (size_t)loop[i], *q = pos + 3 * (size_t)loop[i + 1 < n ? i + 1 : 0];
        double py = (double)p[1] - p0[1], pz = (double)p[2] - p0[2], px = (double)p[0] - p0[0];
        double qy = (double)q[1] - p0[1], qz = (double)q[2] - p0[2], qx = (double)q[0] - p0[0];
        nn[0] += (py - qy) * (pz + qz);
        nn[1] += (pz - qz) * (px + qx);
        nn[2] += (px - qx) * (py + qy);
    }
    int ax = fabs(nn[0]) > fabs(nn[1]) ? (fabs(nn[0]) > fabs(nn[2]) ? 0 : 2) : (fabs(nn[1]) > fabs(nn[2]) ? 1 : 2);
    if (!(nn[ax] != 0) || !isfinite(nn[ax])) { /* no area in any plane, or not finite */
        fan(loop, n, out);
        if (flags) *flags = CG_TRI_FLAT;
        return n - 2;
    }
    int ux = (ax + 1) % 3, uy = (ax + 2) % 3; /* (ux, uy, ax) right-handed: ccw in (u, v) = +normal */

    if (n == 4) {
        /* c0-c2 when it is inside the quad (the fan's cut), else c1-c3 */
        double x[4], y[4];
        for (int i = 0; i < 4; i++) {
            x[i] = pos[3 * (size_t)loop[i] + ux];
            y[i] = pos[3 * (size_t)loop[i] + uy];
        }
        double s = nn[ax] > 0 ? 1 : -1;
        if (s * orient(x, y, 0, 1, 2) > 0 && s * orient(x, y, 0, 2, 3) > 0) {
            fan(loop, n, out);
        } else {
            out[0] = loop[1], out[1] = loop[2], out[2] = loop[3];
            out[3] = loop[1], out[4] = loop[3], out[5] = loop[0];
            if (!(s * orient(x, y, 1, 2, 3) > 0 && s * orient(x, y, 1, 3, 0) > 0) && flags) {
                double o1 = s * orient(x, y, 1, 2, 3), o2 = s * orient(x, y, 1, 3, 0);
                *flags = o1 < 0 || o2 < 0 ? CG_TRI_FORCED : CG_TRI_DEGENERATE;
            }
        }
        return 2;
    }

    /* Grid: about two not-strictly-convex vertices per cell, counted after
     * classification; sized for the worst case here. */
    size_t gmax = (size_t)sqrt((double)n / 2) + 1;
    size_t bytes = 2 * n * sizeof(double) + 7 * n * sizeof(uint32_t) + 2 * n + gmax * gmax * sizeof(uint32_t) + 64;
    cg_tri_scratch own = {NULL, 0};
    cg_tri_scratch *S = scratch ? scratch : &own;
    char *buf = scratch_get(S, bytes);
    if (!buf) {
        fan(loop, n, out);
        if (flags) *flags = CG_TRI_FORCED;
        cg_error_set(err, CG_ERR_NOMEM, "triangulate: out of memory for a polygon of %zu corners", n);
        return (size_t)-1;
    }
    ec E;
    memset(&E, 0, sizeof E);
    double *x = (double *)buf, *y = x + n;
    E.x = x, E.y = y;
    E.prev = (uint32_t *)(y + n);
    E.next = E.prev + n;
    E.gnext = E.next + n;
    E.gprev = E.gnext + n;
    E.head = E.gprev + n;
    E.dq = E.head + gmax * gmax; /* 3n: every classification may queue */
    E.cls = (int8_t *)(E.dq + 3 * n);
    E.inset = (uint8_t *)E.cls + n;
    E.loop = loop;
    E.out = out;
    E.sgn = nn[ax] > 0 ? 1 : -1;

    double lx = INFINITY, hx = -INFINITY, ly = INFINITY, hy = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        x[i] = pos[3 * (size_t)loop[i] + ux];
        y[i] = pos[3 * (size_t)loop[i] + uy];
        lx = fmin(lx, x[i]), hx = fmax(hx, x[i]), ly = fmin(ly, y[i]), hy = fmax(hy, y[i]);
    }
    /* not-strictly-convex corners, for the grid size */
    size_t nc = 0;
    for (size_t i = 0; i < n; i++) {
        double o = E.sgn * orient(x, y, (uint32_t)(i ? i - 1 : n - 1), (uint32_t)i, (uint32_t)(i + 1 < n ? i + 1 : 0));
        nc += !(o > 0);
    }
    size_t g = (size_t)sqrt((double)nc / 2);
    E.G = (int)(g < 1 ? 1 : g > gmax ? gmax : g);
    E.x0 = lx, E.y0 = ly;
    E.sx = hx > lx ? E.G / (hx - lx) : 0;
    E.sy = hy > ly ? E.G / (hy - ly) : 0;
    if (!isfinite(E.sx)) E.sx = 0;
    if (!isfinite(E.sy)) E.sy = 0;
    /* the strip starts at the extreme corner along the longer side of the
     * box (lexicographically least there: never reflex) */
    uint32_t start = 0;
    int alongx = hx - lx >= hy - ly;
    for (uint32_t i = 1; i < n; i++) {
        double k = alongx ? x[i] : y[i], ks = alongx ? x[start] : y[start];
        double t = alongx ? y[i] : x[i], ts = alongx ? y[start] : x[start];
        if (k < ks || (k == ks && t < ts)) start = i;
    }
    ear_clip(&E, (uint32_t)n, start);
    if (flags) *flags = E.flags;
    cg_tri_scratch_free(&own);
    return n - 2;
}

/* ---- face sets and meshes --------------------------------------------------- */

uint64_t cg_triangulated_count(const uint32_t *offsets, uint32_t nf) {
    if (!offsets) return nf;
    uint64_t nt = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t k = offsets[f + 1] - offsets[f];
        if (k >= 3) nt += k - 2;
    }
    return nt;
}

cg_result cg_triangulate_faces(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf,
                               uint32_t *tris, uint32_t *face_of, cg_tri_stats *st, cg_error *err) {
    cg_tri_stats S;
    memset(&S, 0, sizeof S);
    if (!offsets) {
        memcpy(tris, corners, 3 * (size_t)nf * sizeof *tris);
        if (face_of)
            for (uint32_t f = 0; f < nf; f++) face_of[f] = f;
        if (st) *st = S;
        return CG_OK;
    }
    cg_tri_scratch sc = {NULL, 0};
    size_t t = 0;
    cg_result rc = CG_OK;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t k = offsets[f + 1] - offsets[f];
        const uint32_t *c = corners + offsets[f];
        if (k < 3) continue;
        if (k > S.max_size) S.max_size = k;
        if (k == 3) {
            tris[3 * t] = c[0], tris[3 * t + 1] = c[1], tris[3 * t + 2] = c[2];
        } else {
            unsigned fl = 0;
            S.polygons++;
            if (cg_triangulate_polygon(pos, c, k, tris + 3 * t, &sc, &fl, err) == (size_t)-1) {
                rc = CG_ERR_NOMEM;
                break;
            }
            if (fl & (CG_TRI_DEGENERATE | CG_TRI_FLAT)) S.degenerate++;
            if (fl & CG_TRI_FORCED) S.forced++;
        }
        if (face_of)
            for (uint32_t i = 0; i + 2 < k; i++) face_of[t + i] = f;
        t += k - 2;
    }
    cg_tri_scratch_free(&sc);
    if (st) *st = S;
    return rc;
}

cg_result cg_mesh_triangulate(const cg_mesh *in, cg_mesh *out, cg_tri_stats *st, cg_error *err) {
    if (st) memset(st, 0, sizeof *st);
    if (!in->offsets) {
        if (in == out) return CG_OK;
        return cg_mesh_copy(out, in, err);
    }
    uint64_t nt = cg_triangulated_count(in->offsets, in->nf);
    if (nt > UINT32_MAX / 3) return cg_error_set(err, CG_ERR_INVALID, "triangulate: %llu triangles are too many", (unsigned long long)nt);
    uint32_t *tris = cg_alloc_big((size_t)(nt ? nt : 1) * 3 * sizeof *tris);
    uint32_t *fo = (in->group || in->material) ? cg_alloc_big((size_t)(nt ? nt : 1) * sizeof *fo) : NULL;
    uint32_t *grp = in->group ? malloc((size_t)(nt ? nt : 1) * sizeof *grp) : NULL;
    uint32_t *mat = in->material ? malloc((size_t)(nt ? nt : 1) * sizeof *mat) : NULL;
    if (!tris || ((in->group || in->material) && !fo) || (in->group && !grp) || (in->material && !mat)) {
        free(tris), free(fo), free(grp), free(mat);
        return cg_error_set(err, CG_ERR_NOMEM, "triangulate: out of memory for %llu triangles", (unsigned long long)nt);
    }
    cg_result rc = cg_triangulate_faces(in->pos, in->corners, in->offsets, in->nf, tris, fo, st, err);
    if (rc != CG_OK) {
        free(tris), free(fo), free(grp), free(mat);
        return rc;
    }
    for (uint64_t t = 0; t < nt; t++) {
        if (grp) grp[t] = in->group[fo[t]];
        if (mat) mat[t] = in->material[fo[t]];
    }
    free(fo);
    cg_mesh *m = out;
    if (in != out) {
        /* a copy of everything but the faces */
        cg_mesh tmp = *in;
        tmp.nf = 0, tmp.ncorners = 0, tmp.corners = NULL, tmp.offsets = NULL, tmp.group = NULL, tmp.material = NULL;
        cg_mesh cp;
        cg_mesh_init(&cp);
        if ((rc = cg_mesh_copy(&cp, &tmp, err)) != CG_OK) {
            free(tris), free(grp), free(mat);
            return rc;
        }
        cg_mesh_move(out, &cp);
    } else {
        free(m->corners), free(m->offsets), free(m->group), free(m->material);
    }
    m->corners = tris, m->offsets = NULL, m->group = grp, m->material = mat;
    m->nf = (uint32_t)nt, m->ncorners = (uint32_t)(3 * nt);
    return CG_OK;
}
