/* csg_manifold.c - a boolean's result made a 2-manifold where solids touch.
 *
 * Where two parts of a result meet only along an edge or at a point (two
 * cubes sharing an edge), the edge has four faces, or the vertex two fans.
 * Around such an edge the faces are sorted by angle (exactly, on the
 * lattice: a half-plane test, then orientations), and each face is paired
 * with the neighbour on its inner side: rotating positively about the
 * edge u -> v, a face that runs u -> v has its front on the side of
 * increasing angle, so the solid it bounds lies towards the face before
 * it.  Then the corners around each vertex are joined across edges of two
 * faces and across those pairs; each group of corners becomes a vertex of
 * its own.  The result is the same surface, split where it touched
 * itself. */
#include "csg_internal.h"

#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"
#include "cg_geom.h"
#include "cg_uf.h"

typedef struct around {
    const int64_t *u, *v, *w0; /* the edge and a reference direction */
} around;

/* Which half-turn about u -> v (from w0) w lies in: 0 for [0, pi), 1 for
 * [pi, 2 pi).  w0 itself is 0. */
static int half_of(const around *a, const int64_t *w) {
    int s = csg_orient3d(a->u, a->v, a->w0, w);
    if (s > 0) return 0;
    if (s < 0) return 1;
    /* in the plane of u, v, w0: on w0's side of the line or the other,
     * from the projection that keeps the plane's orientation */
    int ax = csg_dominant_axis(a->u, a->v, a->w0), x = (ax + 1) % 3, y = (ax + 2) % 3;
    return csg_orient2d(a->u, a->v, w, x, y) == csg_orient2d(a->u, a->v, a->w0, x, y) ? 0 : 1;
}

/* Is w before x in positive rotation about u -> v from w0? */
static int before(const around *a, const int64_t *w, const int64_t *x) {
    int hw = half_of(a, w), hx = half_of(a, x);
    if (hw != hx) return hw < hx;
    /* same half-turn: x is further round when (u, v, w, x) is positive */
    return csg_orient3d(a->u, a->v, w, x) > 0;
}

/* The corners at x (star entries c0 .. c1) grouped into fans: joined
 * across edges with one face each way, across the angular pairs where an
 * edge has more.  grp[i] receives the group of corner c0 + i (0-based, in
 * order of first corner); returns the group count. */
/* The edges whose faces pair across the crack (see csg_make_manifold),
 * sorted keys min << 32 | max. */
typedef struct crackset {
    uint64_t *k;
    size_t n, cap;
} crackset;

static int is_crack(const crackset *cs, uint32_t a, uint32_t b) {
    uint64_t key = (uint64_t)(a < b ? a : b) << 32 | (a < b ? b : a);
    size_t lo = 0, hi = cs->n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (cs->k[mid] < key) lo = mid + 1;
        else hi = mid;
    }
    return lo < cs->n && cs->k[lo] == key;
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static uint32_t fans_at(const int64_t *P, uint32_t x, const csg_corner *c0, const csg_corner *c1, uint32_t *grp,
                        uint32_t *id, const crackset *cs, uint32_t *multi, uint32_t *nmulti) {
    uint32_t n = (uint32_t)(c1 - c0);
    *nmulti = 0;
    for (uint32_t i = 0; i < n; i++) grp[i] = i;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t nb = c0[i].next;
        /* faces on edge x-nb: running x -> nb (next == nb) and back (prev == nb) */
        uint32_t fw[64], bw[64], nf = 0, nbk = 0, first = UINT32_MAX;
        for (uint32_t j = 0; j < n; j++) {
            if (c0[j].next == nb) { if (nf < 64) fw[nf++] = j; if (j < first) first = j; }
            if (c0[j].prev == nb && nbk < 64) bw[nbk++] = j;
        }
        if (first != i) continue; /* each edge once */
        if (nf == 1 && nbk == 1) { cg_uf_union(grp, fw[0], bw[0]); continue; }
        if (nf != nbk || nf < 2 || nf + nbk > 64) continue; /* a boundary or a fold: left apart */
        /* sort all by angle about x -> nb; a face running x -> nb pairs
         * with the one before it */
        uint32_t all[64], m = 0;
        for (uint32_t k = 0; k < nf; k++) all[m++] = fw[k];
        for (uint32_t k = 0; k < nbk; k++) all[m++] = bw[k];
        /* the third corner of corner j's face: for x -> nb it is prev, else next */
        #define THIRD(j) (c0[j].next == nb ? c0[j].prev : c0[j].next)
        around a = {P + 3 * (size_t)x, P + 3 * (size_t)nb, P + 3 * (size_t)THIRD(all[0])};
        for (uint32_t k = 1; k < m; k++)
            for (uint32_t l = k; l > 0 && before(&a, P + 3 * (size_t)THIRD(all[l]), P + 3 * (size_t)THIRD(all[l - 1])); l--) {
                uint32_t t = all[l]; all[l] = all[l - 1], all[l - 1] = t;
            }
        #undef THIRD
        if (*nmulti < 64) multi[(*nmulti)++] = nb;
        int crack = is_crack(cs, x, nb);
        for (uint32_t k = 0; k < m; k++)
            if (c0[all[k]].next == nb) cg_uf_union(grp, all[k], all[(k + (crack ? 1 : m - 1)) % m]);
    }
    /* roots are the smallest members (cg_uf.h): number them in order */
    uint32_t ng = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t r = cg_uf_find(grp, i);
        id[i] = r == i ? ng++ : id[r];
    }
    memcpy(grp, id, n * sizeof *grp);
    return ng;
}

cg_result csg_make_manifold(cg_mesh *m, double scale, uint32_t *split, cg_error *err) {
    *split = 0;
    const uint32_t nf = m->nf, nv = m->nv;
    if (!nf) return CG_OK;
    int64_t *P = cg_alloc_big(((size_t)nv + 1) * 3 * sizeof *P);
    csg_star st = {NULL, NULL};
    cg_result rc = CG_OK;
    uint32_t *newv = NULL, extra = 0, cap = 0, *grp = NULL;
    uint32_t *fixc = NULL; /* (corner index, group) to renumber */
    crackset cracks = {NULL, 0, 0};
    size_t nfix = 0, fixcap = 0;
    if (!P) return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    for (size_t k = 0; k < 3 * (size_t)nv; k++) P[k] = llrint((double)m->pos[k] * scale);
    if ((rc = csg_star_build(m->corners, nf, nv, &st, err))) goto done;
    uint32_t maxdeg = 0;
    for (uint32_t x = 0; x < nv; x++)
        if (st.start[x + 1] - st.start[x] > maxdeg) maxdeg = st.start[x + 1] - st.start[x];
    grp = malloc(((size_t)maxdeg + 1) * 2 * sizeof *grp);
    if (!grp) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    /* Pairing each face with the one across the solid wedge keeps touching
     * solids apart.  Where that leaves a vertex one group though an edge
     * there has four faces (thin cracks, each a cone closed around the
     * vertex, meeting along the edge), the edge's faces pair across the
     * crack instead, which keeps the solid whole and splits the vertex:
     * the same point set, a manifold either way.  The choice is the edge's,
     * so both its ends use it; rounds until no vertex asks for more. */
    uint32_t mlist[64], nm;
    for (int round = 0; round < 4; round++) {
        size_t before = cracks.n;
        for (uint32_t x = 0; x < nv; x++) {
            const csg_corner *c0 = st.c + st.start[x], *c1 = st.c + st.start[x + 1];
            if (c1 - c0 < 4) continue;
            uint32_t ng = fans_at(P, x, c0, c1, grp, grp + maxdeg + 1, &cracks, mlist, &nm);
            if (ng >= 2 || !nm) continue;
            for (uint32_t i = 0; i < nm; i++) {
                if (is_crack(&cracks, x, mlist[i])) continue;
                if (cracks.n == cracks.cap) {
                    size_t c = cracks.cap ? 2 * cracks.cap : 64;
                    uint64_t *t = realloc(cracks.k, c * sizeof *t);
                    if (!t) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
                    cracks.k = t, cracks.cap = c;
                }
                uint32_t a = x < mlist[i] ? x : mlist[i], b = x < mlist[i] ? mlist[i] : x;
                cracks.k[cracks.n++] = (uint64_t)a << 32 | b;
                qsort(cracks.k, cracks.n, sizeof *cracks.k, cmp_u64);
            }
        }
        if (cracks.n == before) break;
    }
    for (uint32_t x = 0; x < nv; x++) {
        const csg_corner *c0 = st.c + st.start[x], *c1 = st.c + st.start[x + 1];
        if (c1 - c0 < 2) continue;
        uint32_t ng = fans_at(P, x, c0, c1, grp, grp + maxdeg + 1, &cracks, mlist, &nm);
        if (ng < 2) continue;
        /* group 0 keeps x; the others get copies */
        if (extra + ng > cap) {
            cap = 2 * (extra + ng) + 64;
            uint32_t *t = realloc(newv, cap * sizeof *t);
            if (!t) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
            newv = t;
        }
        uint32_t base = extra;
        for (uint32_t g = 1; g < ng; g++) newv[extra++] = x;
        for (const csg_corner *c = c0; c < c1; c++) {
            uint32_t g = grp[c - c0];
            if (!g) continue;
            if (nfix + 2 > fixcap) {
                fixcap = 2 * (nfix + 2) + 256;
                uint32_t *t = realloc(fixc, fixcap * sizeof *t);
                if (!t) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
                fixc = t;
            }
            fixc[nfix++] = 3 * c->face + c->k;
            fixc[nfix++] = nv + base + g - 1;
        }
    }
    if (extra) {
        float *pos = realloc(m->pos, ((size_t)nv + extra) * 3 * sizeof *pos);
        if (!pos) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        m->pos = pos;
        for (uint32_t i = 0; i < extra; i++) memcpy(pos + 3 * (size_t)(nv + i), pos + 3 * (size_t)newv[i], 3 * sizeof *pos);
        for (size_t i = 0; i < nfix; i += 2) m->corners[fixc[i]] = fixc[i + 1];
        m->nv = nv + extra;
    }
    *split = extra;
done:
    free(grp), free(cracks.k);
    csg_star_free(&st);
    cg_free_big(P);
    free(newv), free(fixc);
    return rc;
}

cg_result csg_check_solid(const cg_mesh *m, csg_solid *v, cg_error *err) {
    memset(v, 0, sizeof *v);
    csg_star st = {NULL, NULL};
    cg_result rc = csg_star_build(m->corners, m->nf, m->nv, &st, err);
    if (rc) return rc;
    for (uint32_t x = 0; x < m->nv; x++) {
        const csg_corner *c0 = st.c + st.start[x], *c1 = st.c + st.start[x + 1];
        /* edges x -> nb: one face each way, else a defect */
        for (const csg_corner *c = c0; c < c1; c++) {
            uint32_t nb = c->next, same = 0, back = 0;
            for (const csg_corner *d = c0; d < c1; d++) same += d->next == nb, back += d->prev == nb;
            if (back == 0) v->boundary++;
            else if (same > 1 || back > 1) v->nonmanifold_edges++;
        }
        /* one fan: corners joined across their edges */
        uint32_t n = (uint32_t)(c1 - c0);
        if (n < 2) continue;
        if (n > v->scratch_n) {
            uint32_t *t = realloc(v->scratch, (size_t)n * sizeof *t);
            if (!t) { csg_star_free(&st); return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); }
            v->scratch = t, v->scratch_n = n;
        }
        uint32_t *par = v->scratch;
        for (uint32_t i = 0; i < n; i++) par[i] = i;
        for (uint32_t i = 0; i < n; i++)
            for (uint32_t j = 0; j < n; j++)
                if (c0[i].next == c0[j].prev) cg_uf_union(par, i, j);
        uint32_t roots = 0;
        for (uint32_t i = 0; i < n; i++) roots += cg_uf_find(par, i) == i;
        if (roots > 1) v->nonmanifold_vertices++;
    }
    csg_star_free(&st);
    free(v->scratch), v->scratch = NULL, v->scratch_n = 0;
    v->volume = cg_mesh_signed_volume(m);
    v->closed = v->boundary == 0 && v->nonmanifold_edges == 0;
    v->manifold = v->nonmanifold_edges == 0 && v->nonmanifold_vertices == 0;
    return CG_OK;
}
