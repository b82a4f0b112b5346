/* cg_he_edit.c - edge collapse on cg_he (see cg_he_edit.h).  The pointer
 * surgery is OpenMesh's PolyConnectivity::collapse_edge / collapse_loop
 * over the flat arrays. */
#include "cg_he_edit.h"

#define NONE CG_HE_NONE

static void link(cg_he *he, uint32_t a, uint32_t b) {
    he->next[a] = b;
    he->prev[b] = a;
}

static uint32_t valence(const cg_he *he, uint32_t v) {
    uint32_t n = 0, h = he->out[v];
    if (h == NONE) return 0;
    do { n++; h = he->next[h ^ 1u]; } while (h != he->out[v]);
    return n;
}

/* Keep out[v] on the boundary half-edge when there is one (the cg_he
 * invariant the boundary queries rely on). */
static void adjust_outgoing(cg_he *he, uint32_t v) {
    uint32_t h = he->out[v];
    if (h == NONE) return;
    do {
        if (he->face[h] == NONE) { he->out[v] = h; return; }
        h = he->next[h ^ 1u];
    } while (h != he->out[v]);
}

int cg_he_collapse_ok(const cg_he *he, uint32_t h) {
    uint32_t o = h ^ 1u, v0 = he->to[o], v1 = he->to[h];
    if (he->next[h] == NONE || v0 == v1) return 0;
    uint32_t vl = NONE, vr = NONE;
    if (he->face[h] != NONE) {
        uint32_t h1 = he->next[h], h2 = he->next[h1];
        if (he->next[h2] != h) return 0; /* triangles only */
        if (he->face[h1 ^ 1u] == NONE && he->face[h2 ^ 1u] == NONE) return 0;
        vl = he->to[h1];
    }
    if (he->face[o] != NONE) {
        uint32_t o1 = he->next[o], o2 = he->next[o1];
        if (he->next[o2] != o) return 0;
        if (he->face[o1 ^ 1u] == NONE && he->face[o2 ^ 1u] == NONE) return 0;
        vr = he->to[o1];
    }
    if (vl == vr) return 0; /* both missing, or a 2-gon */
    int b0 = he->face[he->out[v0]] == NONE, b1 = he->face[he->out[v1]] == NONE;
    if (b0 && b1 && he->face[h] != NONE && he->face[o] != NONE) return 0;
    /* An apex whose only other neighbour would be shared by two faces. */
    if (vl != NONE) {
        uint32_t k = valence(he, vl);
        if (k <= 2 || (k == 3 && he->face[he->out[vl]] != NONE)) return 0;
    }
    if (vr != NONE) {
        uint32_t k = valence(he, vr);
        if (k <= 2 || (k == 3 && he->face[he->out[vr]] != NONE)) return 0;
    }
    /* Link condition: common neighbours are exactly vl and vr.  v1's ring
     * goes to a local array first: 36 compares beat 36 pointer chases. */
    uint32_t ring[64], nr = 0, b = he->out[v1];
    do {
        if (nr == 64) break;
        ring[nr++] = he->to[b];
        b = he->next[b ^ 1u];
    } while (b != he->out[v1]);
    /* An end of valence 2 is a boundary ear: removing it is not a collapse
     * this primitive does (the ear's two edges are both on the boundary). */
    if (nr <= 2 || valence(he, v0) <= 2) return 0;
    if (nr < 64 || b == he->out[v1]) {
        uint32_t a = he->out[v0];
        do {
            uint32_t w = he->to[a];
            if (w != v1 && w != vl && w != vr)
                for (uint32_t i = 0; i < nr; i++)
                    if (ring[i] == w) return 0;
            a = he->next[a ^ 1u];
        } while (a != he->out[v0]);
        return 1;
    }
    uint32_t a = he->out[v0];
    do {
        uint32_t w = he->to[a];
        if (w != v1 && w != vl && w != vr) {
            uint32_t b = he->out[v1];
            do {
                if (he->to[b] == w) return 0;
                b = he->next[b ^ 1u];
            } while (b != he->out[v1]);
        }
        a = he->next[a ^ 1u];
    } while (a != he->out[v0]);
    return 1;
}

/* h0 and next(h0) form a 2-gon: merge it away, keeping next(h0)'s edge. */
static void collapse_loop(cg_he *he, uint32_t h0) {
    uint32_t h1 = he->next[h0], o0 = h0 ^ 1u, o1 = h1 ^ 1u;
    uint32_t v0 = he->to[h0], v1 = he->to[h1];
    uint32_t fh = he->face[h0], fo = he->face[o0];
    link(he, h1, he->next[o0]);
    link(he, he->prev[o0], h1);
    he->face[h1] = fo;
    he->corner[h1] = he->corner[o0]; /* h1 now stands for o0: same origin, o0's corner */
    he->out[v0] = h1;
    adjust_outgoing(he, v0);
    he->out[v1] = o1;
    adjust_outgoing(he, v1);
    if (fo != NONE && he->fhe[fo] == o0) he->fhe[fo] = h1;
    if (fh != NONE) he->fhe[fh] = NONE;
    he->next[h0] = he->next[o0] = NONE;
    he->face[h0] = he->face[o0] = NONE;
}

void cg_he_collapse(cg_he *he, uint32_t h) {
    uint32_t hn = he->next[h], hp = he->prev[h];
    uint32_t o = h ^ 1u, on = he->next[o], op = he->prev[o];
    uint32_t fh = he->face[h], fo = he->face[o];
    uint32_t vh = he->to[h], vo = he->to[o];

    /* Incoming half-edges of vo end at vh now. */
    uint32_t g = he->out[vo];
    do {
        he->to[g ^ 1u] = vh;
        g = he->next[g ^ 1u];
    } while (g != he->out[vo]);

    link(he, hp, hn);
    link(he, op, on);
    if (fh != NONE) he->fhe[fh] = hn;
    if (fo != NONE) he->fhe[fo] = on;
    if (he->out[vh] == o) he->out[vh] = hn;
    adjust_outgoing(he, vh);
    he->out[vo] = NONE;
    he->next[h] = he->next[o] = NONE;
    he->face[h] = he->face[o] = NONE;

    if (he->next[he->next[hn]] == hn) collapse_loop(he, he->next[hn]);
    if (he->next[he->next[on]] == on) collapse_loop(he, he->next[on]);
}
