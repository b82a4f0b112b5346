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
#include "cg_uf.h"

typedef struct half {
    uint64_t key;  /* min << 32 | max */
    uint32_t fd;   /* face << 2 | edge slot (0..2) */
} half;

static int cmp_half(const void *a, const void *b) {
    const half *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return (x->fd > y->fd) - (x->fd < y->fd);
}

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

cg_result csg_make_manifold(cg_mesh *m, double scale, uint32_t *split, cg_error *err) {
    *split = 0;
    const uint32_t nf = m->nf, nv = m->nv;
    if (!nf) return CG_OK;
    int64_t *P = cg_alloc_big(((size_t)nv + 1) * 3 * sizeof *P);
    half *H = cg_alloc_big(((size_t)nf * 3 + 1) * sizeof *H);
    uint32_t *par = cg_alloc_big(((size_t)nf * 3 + 1) * sizeof *par);
    uint32_t *mate = cg_alloc_big(((size_t)nf * 3 + 1) * sizeof *mate); /* paired half per half */
    cg_result rc = CG_OK;
    if (!P || !H || !par || !mate) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (size_t k = 0; k < 3 * (size_t)nv; k++) P[k] = llrint((double)m->pos[k] * scale);
    for (uint32_t f = 0; f < nf; f++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = m->corners[3 * (size_t)f + e], b = m->corners[3 * (size_t)f + (e + 1) % 3];
            H[3 * (size_t)f + e].key = a < b ? ((uint64_t)a << 32 | b) : ((uint64_t)b << 32 | a);
            H[3 * (size_t)f + e].fd = f << 2 | (uint32_t)e;
            mate[3 * (size_t)f + e] = UINT32_MAX;
        }
    qsort(H, 3 * (size_t)nf, sizeof *H, cmp_half);
    int nonmanifold = 0;
    for (size_t i = 0; i < 3 * (size_t)nf;) {
        size_t j = i + 1;
        while (j < 3 * (size_t)nf && H[j].key == H[i].key) j++;
        size_t cnt = j - i;
        if (cnt == 2) {
            uint32_t h0 = (H[i].fd >> 2) * 3 + (H[i].fd & 3), h1 = (H[i + 1].fd >> 2) * 3 + (H[i + 1].fd & 3);
            mate[h0] = h1, mate[h1] = h0;
        } else if (cnt > 2 && cnt % 2 == 0 && cnt <= 64) {
            nonmanifold = 1;
            uint32_t u = (uint32_t)(H[i].key >> 32), v = (uint32_t)H[i].key;
            uint32_t hs[64], w[64];
            for (size_t k = 0; k < cnt; k++) {
                uint32_t f = H[i + k].fd >> 2, e = H[i + k].fd & 3;
                hs[k] = 3 * f + e;
                w[k] = m->corners[3 * (size_t)f + (e + 2) % 3];
            }
            around a = {P + 3 * (size_t)u, P + 3 * (size_t)v, P + 3 * (size_t)w[0]};
            /* insertion sort by angle */
            for (size_t k = 1; k < cnt; k++)
                for (size_t l = k; l > 0 && before(&a, P + 3 * (size_t)w[l], P + 3 * (size_t)w[l - 1]); l--) {
                    uint32_t t = w[l]; w[l] = w[l - 1], w[l - 1] = t;
                    t = hs[l], hs[l] = hs[l - 1], hs[l - 1] = t;
                }
            /* a face running u -> v pairs with the one before it */
            for (size_t k = 0; k < cnt; k++) {
                uint32_t f = hs[k] / 3, e = hs[k] % 3;
                if (m->corners[3 * (size_t)f + e] != u) continue; /* runs v -> u */
                uint32_t prev = hs[(k + cnt - 1) % cnt];
                mate[hs[k]] = prev, mate[prev] = hs[k];
            }
        }
        i = j;
    }
    /* corners: corner 3f + e sits at m->corners[3f + e]; half 3f + e runs
     * from corner e to corner e + 1 */
    cg_uf_init(par, 3 * nf);
    for (uint32_t h = 0; h < 3 * nf; h++) {
        uint32_t g = mate[h];
        if (g == UINT32_MAX || g < h) continue;
        uint32_t fh = h / 3, eh = h % 3, fg = g / 3, eg = g % 3;
        uint32_t h0 = 3 * fh + eh, h1 = 3 * fh + (eh + 1) % 3, g0 = 3 * fg + eg, g1 = 3 * fg + (eg + 1) % 3;
        /* the same vertex at both ends: opposite directions pair start with end */
        if (m->corners[h0] == m->corners[g1]) cg_uf_union(par, h0, g1), cg_uf_union(par, h1, g0);
        else cg_uf_union(par, h0, g0), cg_uf_union(par, h1, g1);
    }
    /* one vertex per corner group; the first group at a vertex keeps it */
    uint32_t *vert = cg_alloc_big(((size_t)nf * 3 + 1) * sizeof *vert);
    uint32_t *taken = cg_calloc_big((size_t)nv + 1, sizeof *taken);
    if (!vert || !taken) {
        cg_free_big(vert), cg_free_big(taken);
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        goto done;
    }
    uint32_t extra = 0;
    for (uint32_t c = 0; c < 3 * nf; c++) vert[c] = UINT32_MAX;
    for (uint32_t c = 0; c < 3 * nf; c++) {
        uint32_t r = cg_uf_find(par, c);
        if (vert[r] != UINT32_MAX) continue;
        uint32_t v = m->corners[c];
        if (!taken[v]) taken[v] = 1, vert[r] = v;
        else vert[r] = nv + extra++;
    }
    if (extra) {
        float *pos = realloc(m->pos, ((size_t)nv + extra) * 3 * sizeof *pos);
        if (!pos) {
            cg_free_big(vert), cg_free_big(taken);
            rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
            goto done;
        }
        m->pos = pos;
        for (uint32_t c = 0; c < 3 * nf; c++) {
            uint32_t r = cg_uf_find(par, c), v = vert[r];
            if (v >= nv) memcpy(m->pos + 3 * (size_t)v, m->pos + 3 * (size_t)m->corners[c], 3 * sizeof *pos);
        }
        for (uint32_t c = 0; c < 3 * nf; c++) m->corners[c] = vert[cg_uf_find(par, c)];
        m->nv = nv + extra;
    }
    *split = extra;
    (void)nonmanifold;
    cg_free_big(vert), cg_free_big(taken);
done:
    cg_free_big(P), cg_free_big(H), cg_free_big(par), cg_free_big(mate);
    return rc;
}
