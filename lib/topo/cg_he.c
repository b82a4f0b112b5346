/* cg_he.c - half-edge build (sort directed edges by welded endpoints, pair
 * twins, walk vertex fans), queries, checks and write-back.  See cg_he.h. */
#include "cg_alloc_internal.h"
#include "cg_he.h"
#include "cg_uf.h"

#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#define NONE CG_HE_NONE

void cg_he_free(cg_he *he) {
    if (!he) return;
    free(he->next); free(he->prev); free(he->to); free(he->face); free(he->corner);
    free(he->out); free(he->vertex_origin);
    free(he->fhe); free(he->face_origin);
    free(he->vmap);
    memset(he, 0, sizeof *he);
}

void cg_he_issues_free(cg_he_issues *is) {
    if (!is) return;
    free(is->nonmanifold_edges.idx);
    free(is->orientation_conflicts.idx);
    free(is->nonmanifold_vertices.idx);
    free(is->degenerate_faces.idx);
    memset(is, 0, sizeof *is);
}


/* Growable uint32 array; *fail latches on OOM so callers check once. */
typedef struct u32vec {
    uint32_t *a;
    size_t n, cap;
} u32vec;

static void vec_push(u32vec *v, uint32_t x, int *fail) {
    if (v->n == v->cap) {
        size_t cap = v->cap ? 2 * v->cap : 16;
        uint32_t *a = realloc(v->a, cap * sizeof *a);
        if (!a) { *fail = 1; return; }
        v->a = a;
        v->cap = cap;
    }
    v->a[v->n++] = x;
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int cmp_pair(const void *a, const void *b) {
    const uint32_t *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return x[1] < y[1] ? -1 : x[1] > y[1];
}

static int cmp_u32(const void *a, const void *b) {
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* Mesh face of kept corner k (kstart is the kept faces' corner starts). */
static uint32_t face_of_corner(const uint32_t *kstart, uint32_t nkf, uint32_t k, const uint32_t *face_origin) {
    uint32_t lo = 0, hi = nkf; /* kstart[lo] <= k < kstart[hi] */
    while (hi - lo > 1) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (kstart[mid] <= k) lo = mid; else hi = mid;
    }
    return face_origin[lo];
}

/* Move a vector into an index list (n = count of items of `width` ids). */
static void to_list(cg_index_list *l, u32vec *v, size_t width) {
    l->n = (uint32_t)(v->n / width);
    l->idx = v->a;
    v->a = NULL;
    v->n = v->cap = 0;
}

cg_result cg_he_build(cg_he *he, const cg_mesh *m, const cg_he_options *opt, cg_he_issues *issues,
                      cg_error *err) {
    cg_result rc = CG_OK;
    int fail = 0, split = opt && opt->split_nonmanifold;
    uint32_t nv = m->nv, nf = m->nf;
    cg_he r;
    memset(&r, 0, sizeof r);
    cg_he_free(he);
    if (issues) memset(issues, 0, sizeof *issues);
    if ((rc = cg_mesh_validate(m, err)) != CG_OK) return rc;

    /* Everything the build allocates, freed at the end. */
    uint32_t *remap = NULL, *rep = NULL, *stamp = NULL, *kstart = NULL;
    uint32_t *ov, *tv, *bucket, *mate, *hid, *start = NULL;
    uint32_t *fill = NULL, *base_of = NULL, *parent = NULL;
    uint64_t *keys = NULL;
    u32vec deg = {0}, nme = {0}, conf = {0}, confk = {0}, nmv = {0};
    uint32_t first_nme[3] = {NONE, 0, 0}; /* lo, hi, faces */
    uint32_t first_conf[4] = {NONE, 0, 0, 0}; /* lo, hi, and the two kept corners */
    uint32_t vcap = 0, split_edges = 0;

    /* 1. Weld, and number the classes densely in order of their smallest vertex. */
    size_t nv1 = nv ? nv : 1;
    remap = cg_alloc_big(nv1 * sizeof *remap);
    r.vmap = cg_alloc_big(nv1 * sizeof *r.vmap);
    rep = cg_alloc_big(nv1 * sizeof *rep);
    if (!remap || !r.vmap || !rep) goto nomem;
    cg_weld_exact(m->pos, nv, remap);
    uint32_t nw = 0;
    for (uint32_t v = 0; v < nv; v++) {
        if (remap[v] == v) {
            rep[nw] = v;
            r.vmap[v] = nw++;
        } else {
            r.vmap[v] = r.vmap[remap[v]];
        }
    }

    /* 2. Keep the faces without a repeated welded vertex. */
    stamp = calloc(nw ? nw : 1, sizeof *stamp);
    kstart = cg_alloc_big(((size_t)nf + 1) * sizeof *kstart);
    r.face_origin = cg_alloc_big((nf ? nf : 1) * sizeof *r.face_origin);
    if (!stamp || !kstart || !r.face_origin) goto nomem;
    uint64_t K = 0;
    uint32_t nkf = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t n = cg_mesh_face_size(m, f);
        const uint32_t *c = cg_mesh_face(m, f);
        int bad = n < 3;
        for (uint32_t i = 0; i < n && !bad; i++) {
            uint32_t w = r.vmap[c[i]];
            if (stamp[w] == f + 1) bad = 1;
            stamp[w] = f + 1;
        }
        if (bad) {
            vec_push(&deg, f, &fail);
            continue;
        }
        r.face_origin[nkf] = f;
        kstart[nkf++] = (uint32_t)K;
        K += n;
    }
    kstart[nkf] = (uint32_t)K;
    if (fail) goto nomem;
    if (K > 0x7ffffff0u) {
        rc = cg_error_set(err, CG_ERR_INVALID, "half-edge build: %llu corners is more than 2^31 half-edges allow",
                          (unsigned long long)K);
        goto done;
    }

    /* 3. Directed edges per kept corner: welded origin and target.  There are
     * at most 2K half-edges, so the output arrays are allocated at 2K up front
     * (untouched pages cost nothing) and double as the build's scratch space:
     * page faults, not arithmetic, dominate on large meshes.
     *   ov -> face, tv -> corner, bucket/hid -> to, mate -> prev. */
    size_t K2 = K ? 2 * (size_t)K : 1;
    r.next = cg_alloc_big(K2 * sizeof *r.next);
    r.prev = cg_alloc_big(K2 * sizeof *r.prev);
    r.to = cg_alloc_big(K2 * sizeof *r.to);
    r.face = cg_alloc_big(K2 * sizeof *r.face);
    r.corner = cg_alloc_big(K2 * sizeof *r.corner);
    start = calloc((size_t)nw + 1, sizeof *start);
    fill = cg_alloc_big(((size_t)nw + 1) * sizeof *fill);
    if (!r.next || !r.prev || !r.to || !r.face || !r.corner || !start || !fill) goto nomem;
    ov = r.face;
    tv = r.corner;
    bucket = hid = r.to;
    mate = r.prev;
    for (uint32_t f = 0; f < nkf; f++) {
        uint32_t k0 = kstart[f], n = kstart[f + 1] - k0;
        uint32_t c0 = m->offsets ? m->offsets[r.face_origin[f]] : 3u * r.face_origin[f];
        for (uint32_t i = 0; i < n; i++) ov[k0 + i] = r.vmap[m->corners[c0 + i]];
        for (uint32_t i = 0; i < n; i++) tv[k0 + i] = ov[k0 + (i + 1 < n ? i + 1 : 0)];
    }

    /* 4. Bucket directed edges by their smaller endpoint (counting sort), then
     * sort each bucket by the other endpoint: equal (lo, hi) runs are the
     * undirected edges, in corner order within a run. */
    for (uint32_t k = 0; k < K; k++) start[(ov[k] < tv[k] ? ov[k] : tv[k]) + 1]++;
    for (uint32_t w = 0; w < nw; w++) start[w + 1] += start[w];
    memcpy(fill, start, ((size_t)nw + 1) * sizeof *fill);
    for (uint32_t k = 0; k < K; k++) bucket[fill[ov[k] < tv[k] ? ov[k] : tv[k]]++] = k;
    uint32_t maxb = 0;
    for (uint32_t w = 0; w < nw; w++)
        if (start[w + 1] - start[w] > maxb) maxb = start[w + 1] - start[w];
    keys = malloc((maxb ? maxb : 1) * sizeof *keys);
    if (!keys) goto nomem;
    for (uint32_t k = 0; k < K; k++) mate[k] = NONE;

    for (uint32_t lo = 0; lo < nw; lo++) {
        uint32_t b0 = start[lo], nb = start[lo + 1] - b0;
        for (uint32_t i = 0; i < nb; i++) {
            uint32_t k = bucket[b0 + i];
            uint32_t hi = ov[k] == lo ? tv[k] : ov[k];
            keys[i] = (uint64_t)hi << 32 | k;
        }
        if (nb <= 24) {
            for (uint32_t i = 1; i < nb; i++) {
                uint64_t x = keys[i];
                uint32_t j = i;
                for (; j > 0 && keys[j - 1] > x; j--) keys[j] = keys[j - 1];
                keys[j] = x;
            }
        } else {
            qsort(keys, nb, sizeof *keys, cmp_u64);
        }
        for (uint32_t i = 0; i < nb;) {
            uint32_t hi = (uint32_t)(keys[i] >> 32), j = i + 1;
            while (j < nb && (uint32_t)(keys[j] >> 32) == hi) j++;
            uint32_t g = j - i;
            if (g == 2) {
                uint32_t a = (uint32_t)keys[i], b = (uint32_t)keys[i + 1];
                if (ov[a] != ov[b]) {
                    mate[a] = b;
                    mate[b] = a;
                } else {
                    /* Same direction: cannot be twins; both become boundary. */
                    vec_push(&conf, rep[lo], &fail);
                    vec_push(&conf, rep[hi], &fail);
                    vec_push(&confk, a, &fail);
                    vec_push(&confk, b, &fail);
                    split_edges++;
                    if (first_conf[0] == NONE) {
                        first_conf[0] = rep[lo];
                        first_conf[1] = rep[hi];
                        first_conf[2] = a;
                        first_conf[3] = b;
                    }
                }
            } else if (g > 2) {
                uint32_t emitted = 0;
                vec_push(&nme, rep[lo], &fail);
                vec_push(&nme, rep[hi], &fail);
                stamp[lo] = stamp[hi] = NONE; /* marks "on a non-manifold edge" */
                if (first_nme[0] == NONE) {
                    first_nme[0] = rep[lo];
                    first_nme[1] = rep[hi];
                    first_nme[2] = g;
                }
                /* Greedy: each half-edge takes the first later one running the other way. */
                for (uint32_t p = i; p < j; p++) {
                    uint32_t a = (uint32_t)keys[p];
                    if (mate[a] != NONE) continue;
                    emitted++;
                    for (uint32_t q = p + 1; q < j; q++) {
                        uint32_t b = (uint32_t)keys[q];
                        if (mate[b] == NONE && ov[b] != ov[a]) {
                            mate[a] = b;
                            mate[b] = a;
                            break;
                        }
                    }
                }
                split_edges += emitted - 1;
            }
            i = j;
        }
    }
    if (fail) goto nomem;

    /* 5. Number edges in corner order (locality): edge e = half-edges 2e, 2e+1.
     * ov/tv are dead from here on; a half-edge without a mate gets a boundary twin. */
    uint32_t ne = 0;
    for (uint32_t k = 0; k < K; k++) hid[k] = NONE;
    for (uint32_t k = 0; k < K; k++) {
        if (hid[k] != NONE) continue;
        hid[k] = 2 * ne;
        if (mate[k] != NONE) {
            hid[mate[k]] = 2 * ne + 1;
        } else {
            r.face[2 * ne + 1] = NONE;
            r.corner[2 * ne + 1] = NONE;
        }
        ne++;
    }
    uint32_t nh = 2 * ne;
    for (size_t i = 0; i < confk.n; i++) confk.a[i] = hid[confk.a[i]];
    r.fhe = cg_alloc_big((nkf ? nkf : 1) * sizeof *r.fhe);
    vcap = nw + 16;
    r.out = cg_alloc_big((size_t)vcap * sizeof *r.out);
    r.vertex_origin = cg_alloc_big((size_t)vcap * sizeof *r.vertex_origin);
    if (!r.fhe || !r.out || !r.vertex_origin) goto nomem;
    for (uint32_t f = 0; f < nkf; f++) {
        uint32_t k0 = kstart[f], n = kstart[f + 1] - k0;
        uint32_t c0 = m->offsets ? m->offsets[r.face_origin[f]] : 3u * r.face_origin[f];
        for (uint32_t i = 0; i < n; i++) {
            uint32_t h = hid[k0 + i], hn = hid[k0 + (i + 1 < n ? i + 1 : 0)];
            r.next[h] = hn;
            r.prev[hn] = h;
            r.face[h] = f;
            r.corner[h] = c0 + i;
        }
        r.fhe[f] = hid[k0];
    }
    memset(r.to, 0xff, (nh ? nh : 1) * sizeof *r.to); /* hid is dead too */
    for (uint32_t w = 0; w < nw; w++) {
        r.out[w] = NONE;
        r.vertex_origin[w] = rep[w];
    }

    /* 6. Vertex fans.  rot(h) = twin(prev(h)) turns around origin(h); from any
     * face half-edge it reaches a boundary half-edge (open fan) or comes back
     * (closed fan).  Each fan gets its own vertex id; a boundary half-edge's
     * next is the boundary half-edge leaving the fan at its other end. */
    uint32_t nvcur = nw;
    u32vec bases = {0};
    for (uint32_t h0 = 0; h0 < nh; h0++) {
        if (r.face[h0] == NONE || r.to[h0 ^ 1] != NONE) continue; /* boundary, or origin assigned */
        uint32_t w = r.vmap[m->corners[r.corner[h0]]], g = h0, s = NONE;
        for (;;) {
            uint32_t t = r.prev[g] ^ 1;
            if (r.face[t] == NONE) { s = t; break; }
            if (t == h0) break;
            g = t;
        }
        uint32_t id = w;
        if (r.out[w] != NONE) {
            if (nvcur == vcap) {
                uint32_t cap = vcap + vcap / 2 + 16;
                uint32_t *o = realloc(r.out, (size_t)cap * sizeof *o);
                if (!o) { free(bases.a); goto nomem; }
                r.out = o;
                uint32_t *vo = realloc(r.vertex_origin, (size_t)cap * sizeof *vo);
                if (!vo) { free(bases.a); goto nomem; }
                r.vertex_origin = vo;
                vcap = cap;
            }
            id = nvcur++;
            r.vertex_origin[id] = rep[w];
            vec_push(&bases, w, &fail);
        }
        if (s != NONE) {
            r.to[s ^ 1] = id;
            g = r.next[s ^ 1];
            for (;;) {
                r.to[g ^ 1] = id;
                if (r.face[g ^ 1] == NONE) {
                    r.next[g ^ 1] = s;
                    break;
                }
                g = r.next[g ^ 1];
            }
            r.out[id] = s;
        } else {
            g = h0;
            do {
                r.to[g ^ 1] = id;
                g = r.next[g ^ 1];
            } while (g != h0);
            r.out[id] = h0;
        }
    }
    if (fail) { free(bases.a); goto nomem; }
    for (uint32_t h = 0; h < nh; h++)
        if (r.face[h] == NONE) r.prev[r.next[h]] = h;

    /* 7. Non-manifold vertices as cg_report counts them: fans joined through
     * edges with <= 2 faces (so orientation conflicts join), and vertices on
     * non-manifold edges left out. */
    uint32_t nsplit = nvcur - nw;
    if (nsplit) {
        base_of = bases.a;
        bases.a = NULL;
        parent = malloc((size_t)nvcur * sizeof *parent);
        if (!parent) goto nomem;
        cg_uf_init(parent, nvcur);
        for (size_t i = 0; i + 1 < confk.n; i += 2) {
            uint32_t a = confk.a[i], b = confk.a[i + 1];
            cg_uf_union(parent, r.to[a ^ 1], r.to[b ^ 1]);
            cg_uf_union(parent, r.to[a], r.to[b]);
        }
        for (uint32_t x = nw; x < nvcur; x++) {
            uint32_t w = base_of[x - nw];
            if (stamp[w] == NONE || stamp[w] == NONE - 1) continue;
            if (cg_uf_find(parent, x) != cg_uf_find(parent, w)) {
                stamp[w] = NONE - 1; /* listed */
                vec_push(&nmv, rep[w], &fail);
            }
        }
        if (fail) goto nomem;
        if (nmv.n > 1) qsort(nmv.a, nmv.n, sizeof *nmv.a, cmp_u32);
    }
    free(bases.a);

    if (!split && (first_nme[0] != NONE || first_conf[0] != NONE || nsplit)) {
        if (first_nme[0] != NONE)
            rc = cg_error_set(err, CG_ERR_TOPOLOGY, "non-manifold edge (%u, %u): %u faces share it",
                              first_nme[0], first_nme[1], first_nme[2]);
        else if (first_conf[0] != NONE)
            rc = cg_error_set(err, CG_ERR_TOPOLOGY,
                              "orientation conflict on edge (%u, %u): faces %u and %u traverse it the same way",
                              first_conf[0], first_conf[1],
                              face_of_corner(kstart, nkf, first_conf[2], r.face_origin),
                              face_of_corner(kstart, nkf, first_conf[3], r.face_origin));
        else
            rc = cg_error_set(err, CG_ERR_TOPOLOGY, "non-manifold vertex %u: its faces form more than one fan",
                              nmv.n ? nmv.a[0] : rep[base_of[0]]);
    }
    if (issues) {
        to_list(&issues->nonmanifold_edges, &nme, 2);
        to_list(&issues->orientation_conflicts, &conf, 2);
        to_list(&issues->nonmanifold_vertices, &nmv, 1);
        to_list(&issues->degenerate_faces, &deg, 1);
        issues->split_vertices = nsplit;
        issues->split_edges = split_edges;
    }
    if (rc != CG_OK) goto done;

    /* Give back the unused half of the scratch-sized arrays. */
    uint32_t **shrink[5] = {&r.next, &r.prev, &r.to, &r.face, &r.corner};
    for (int i = 0; i < 5; i++) {
        uint32_t *q = realloc(*shrink[i], (nh ? nh : 1) * sizeof *q);
        if (q) *shrink[i] = q;
    }
    r.nh = nh;
    r.ne = ne;
    r.nv = nvcur;
    r.nf = nkf;
    r.nv_welded = nw;
    r.mesh_nv = nv;
    r.mesh_nf = nf;
    r.mesh_ncorners = m->ncorners;
    *he = r;
    memset(&r, 0, sizeof r);
    goto done;

nomem:
    rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory building half-edges for %u vertices and %u faces", nv, nf);
done:
    cg_he_free(&r);
    free(remap); free(rep); free(stamp); free(kstart);
    free(start); free(fill);
    free(base_of); free(parent); free(keys);
    free(deg.a); free(nme.a); free(conf.a); free(confk.a); free(nmv.a);
    return rc;
}

uint32_t cg_he_vertex_next_outgoing(const cg_he *he, uint32_t v, uint32_t h) {
    if (h == NONE) return he->out[v];
    h = cg_he_rotate_cw(he, h);
    return h == he->out[v] ? NONE : h;
}

uint32_t cg_he_vertex_valence(const cg_he *he, uint32_t v) {
    uint32_t n = 0, h = he->out[v];
    if (h == NONE) return 0;
    do {
        n++;
        h = cg_he_rotate_cw(he, h);
    } while (h != he->out[v] && n <= he->nh);
    return n;
}

uint32_t cg_he_face_valence(const cg_he *he, uint32_t f) {
    uint32_t n = 0, h = he->fhe[f];
    do {
        n++;
        h = he->next[h];
    } while (h != he->fhe[f] && n <= he->nh);
    return n;
}

uint32_t cg_he_boundary_edges(const cg_he *he) {
    uint32_t n = 0;
    for (uint32_t h = 0; h < he->nh; h++) n += he->face[h] == NONE;
    return n;
}

uint32_t cg_he_boundary_loops(const cg_he *he) {
    uint8_t *seen = calloc(he->nh ? he->nh : 1, 1);
    uint32_t loops = 0;
    if (!seen) return NONE;
    for (uint32_t h = 0; h < he->nh; h++) {
        if (he->face[h] != NONE || seen[h]) continue;
        loops++;
        for (uint32_t g = h, n = 0; !seen[g] && n <= he->nh; g = he->next[g], n++) seen[g] = 1;
    }
    free(seen);
    return loops;
}

int64_t cg_he_euler(const cg_he *he) {
    int64_t v = 0;
    for (uint32_t i = 0; i < he->nv; i++) v += he->out[i] != NONE;
    return v - (int64_t)he->ne + (int64_t)he->nf;
}

cg_result cg_he_check(const cg_he *he, cg_error *err) {
    uint32_t nh = he->nh, nv = he->nv, nf = he->nf;
    if (nh != 2 * he->ne) return cg_error_set(err, CG_ERR_INVALID, "he: %u half-edges for %u edges", nh, he->ne);
    for (uint32_t h = 0; h < nh; h++) {
        uint32_t n = he->next[h], p = he->prev[h];
        if (n >= nh || p >= nh) return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u has next/prev out of range", h);
        if (he->prev[n] != h || he->next[p] != h)
            return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u: next and prev are not inverse", h);
        if (he->to[h] >= nv) return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u has target %u of %u", h, he->to[h], nv);
        if (he->to[h] == he->to[h ^ 1]) return cg_error_set(err, CG_ERR_INVALID, "he: edge %u is a loop", h >> 1);
        if (he->to[n ^ 1] != he->to[h])
            return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u ends at %u but next starts at %u", h, he->to[h],
                                he->to[n ^ 1]);
        if (he->face[n] != he->face[h]) return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u and its next differ in face", h);
        if (he->face[h] != NONE && he->face[h] >= nf)
            return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u has face %u of %u", h, he->face[h], nf);
        if ((he->face[h] == NONE) != (he->corner[h] == NONE))
            return cg_error_set(err, CG_ERR_INVALID, "he: half-edge %u: corner and face disagree", h);
        if (he->face[h] == NONE && he->face[h ^ 1] == NONE)
            return cg_error_set(err, CG_ERR_INVALID, "he: edge %u has no face", h >> 1);
    }
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t h = he->fhe[f], n = 0;
        if (h >= nh || he->face[h] != f) return cg_error_set(err, CG_ERR_INVALID, "he: face %u: fhe is not in the face", f);
        do {
            if (++n > nh) return cg_error_set(err, CG_ERR_INVALID, "he: face %u does not close", f);
            h = he->next[h];
        } while (h != he->fhe[f]);
        if (n < 3) return cg_error_set(err, CG_ERR_INVALID, "he: face %u has %u sides", f, n);
    }
    /* One fan per vertex: rotating from out[v] must visit every half-edge leaving v. */
    uint32_t *count = calloc(nv ? nv : 1, sizeof *count);
    if (!count) return cg_error_set(err, CG_ERR_NOMEM, "he: out of memory checking %u vertices", nv);
    for (uint32_t h = 0; h < nh; h++) count[he->to[h ^ 1]]++;
    cg_result rc = CG_OK;
    for (uint32_t v = 0; v < nv && rc == CG_OK; v++) {
        uint32_t h = he->out[v], n = 0, boundary = 0;
        if (h == NONE) {
            if (count[v]) rc = cg_error_set(err, CG_ERR_INVALID, "he: vertex %u has edges but no outgoing half-edge", v);
            continue;
        }
        if (h >= nh || he->to[h ^ 1] != v) {
            rc = cg_error_set(err, CG_ERR_INVALID, "he: vertex %u: out does not leave it", v);
            break;
        }
        do {
            if (he->to[h ^ 1] != v || ++n > count[v]) break;
            boundary += he->face[h] == NONE;
            h = cg_he_rotate_cw(he, h);
        } while (h != he->out[v]);
        if (n != count[v] || h != he->out[v])
            rc = cg_error_set(err, CG_ERR_INVALID, "he: vertex %u: %u half-edges leave it but its fan has %u", v,
                              count[v], n);
        else if (boundary > 1)
            rc = cg_error_set(err, CG_ERR_INVALID, "he: vertex %u has %u boundary half-edges leaving it", v, boundary);
        else if (boundary && he->face[he->out[v]] != NONE)
            rc = cg_error_set(err, CG_ERR_INVALID, "he: boundary vertex %u: out is not the boundary half-edge", v);
    }
    free(count);
    return rc;
}

cg_result cg_he_to_mesh(const cg_he *he, const cg_mesh *src, cg_mesh *out, cg_error *err) {
    if (src->nv != he->mesh_nv || src->nf != he->mesh_nf || src->ncorners != he->mesh_ncorners)
        return cg_error_set(err, CG_ERR_INVALID,
                            "he to mesh: source mesh has %u vertices and %u faces, half-edges were built from %u and %u",
                            src->nv, src->nf, he->mesh_nv, he->mesh_nf);
    /* A mesh vertex used by corners of two he vertices (after a split) needs
     * a copy for each he vertex but the first one seen. */
    uint32_t nv = src->nv;
    uint32_t *owner = malloc((nv ? nv : 1) * sizeof *owner);
    uint32_t *pairs = NULL;
    size_t np = 0, ncorn = 0;
    int all_tri = 1;
    cg_mesh m;
    cg_mesh_init(&m);
    if (!owner) goto nomem;
    memset(owner, 0xff, (nv ? nv : 1) * sizeof *owner);
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f], n = 0;
        do {
            uint32_t mv = src->corners[he->corner[h]], v = he->to[h ^ 1];
            if (owner[mv] == NONE) owner[mv] = v;
            else if (owner[mv] != v) np++;
            n++;
            h = he->next[h];
        } while (h != he->fhe[f]);
        ncorn += n;
        all_tri &= n == 3;
    }
    if (np) {
        pairs = malloc(np * 2 * sizeof *pairs);
        if (!pairs) goto nomem;
        np = 0;
        for (uint32_t h = 0; h < he->nh; h++) {
            if (he->face[h] == NONE) continue;
            uint32_t mv = src->corners[he->corner[h]], v = he->to[h ^ 1];
            if (owner[mv] != v) {
                pairs[2 * np] = v;
                pairs[2 * np + 1] = mv;
                np++;
            }
        }
        qsort(pairs, np, 2 * sizeof *pairs, cmp_pair);
        size_t u = 0;
        for (size_t i = 0; i < np; i++)
            if (!u || cmp_pair(pairs + 2 * i, pairs + 2 * (u - 1))) {
                pairs[2 * u] = pairs[2 * i];
                pairs[2 * u + 1] = pairs[2 * i + 1];
                u++;
            }
        np = u;
    }
    if ((uint64_t)nv + np > NONE - 1 || ncorn > NONE - 1) {
        free(owner);
        free(pairs);
        return cg_error_set(err, CG_ERR_INVALID, "he to mesh: too many vertices or corners");
    }
    unsigned attrs = (src->nrm ? CG_ATTR_NORMAL : 0) | (src->uv ? CG_ATTR_UV : 0) | (src->col ? CG_ATTR_COLOR : 0);
    cg_result rc = cg_mesh_alloc(&m, nv + (uint32_t)np, attrs, he->nf, (uint32_t)ncorn, !all_tri, err);
    if (rc != CG_OK) {
        free(owner);
        free(pairs);
        return rc;
    }
    if (nv) memcpy(m.pos, src->pos, (size_t)nv * 3 * sizeof(float));
    if (src->nrm && nv) memcpy(m.nrm, src->nrm, (size_t)nv * 3 * sizeof(float));
    if (src->uv && nv) memcpy(m.uv, src->uv, (size_t)nv * 2 * sizeof(float));
    if (src->col && nv) memcpy(m.col, src->col, (size_t)nv * 4 * sizeof(float));
    for (size_t i = 0; i < np; i++) {
        uint32_t mv = pairs[2 * i + 1], d = nv + (uint32_t)i;
        memcpy(m.pos + 3 * (size_t)d, src->pos + 3 * (size_t)mv, 3 * sizeof(float));
        if (src->nrm) memcpy(m.nrm + 3 * (size_t)d, src->nrm + 3 * (size_t)mv, 3 * sizeof(float));
        if (src->uv) memcpy(m.uv + 2 * (size_t)d, src->uv + 2 * (size_t)mv, 2 * sizeof(float));
        if (src->col) memcpy(m.col + 4 * (size_t)d, src->col + 4 * (size_t)mv, 4 * sizeof(float));
    }
    uint32_t c = 0;
    for (uint32_t f = 0; f < he->nf; f++) {
        uint32_t h = he->fhe[f];
        if (m.offsets) m.offsets[f] = c;
        do {
            uint32_t mv = src->corners[he->corner[h]], v = he->to[h ^ 1], id = mv;
            if (owner[mv] != v) {
                uint32_t key[2] = {v, mv};
                const uint32_t *hit = bsearch(key, pairs, np, 2 * sizeof *pairs, cmp_pair);
                id = nv + (uint32_t)((hit - pairs) / 2);
            }
            m.corners[c++] = id;
            h = he->next[h];
        } while (h != he->fhe[f]);
    }
    if (m.offsets) m.offsets[he->nf] = c;
    free(owner);
    free(pairs);
    owner = NULL;
    pairs = NULL;

    int fail = 0;
    if (src->group) {
        if (!(m.group = malloc((he->nf ? he->nf : 1) * sizeof *m.group))) fail = 1;
        for (uint32_t f = 0; !fail && f < he->nf; f++) m.group[f] = src->group[he->face_origin[f]];
    }
    if (src->material) {
        if (!(m.material = malloc((he->nf ? he->nf : 1) * sizeof *m.material))) fail = 1;
        for (uint32_t f = 0; !fail && f < he->nf; f++) m.material[f] = src->material[he->face_origin[f]];
    }
    for (uint32_t i = 0; !fail && i < src->ngroup_names; i++)
        if (cg_names_intern(&m.group_names, &m.ngroup_names, src->group_names[i], strlen(src->group_names[i])) != i)
            fail = 1;
    for (uint32_t i = 0; !fail && i < src->nmaterial_names; i++)
        if (cg_names_intern(&m.material_names, &m.nmaterial_names, src->material_names[i],
                            strlen(src->material_names[i])) != i)
            fail = 1;
    if (!fail && src->mtllib && !(m.mtllib = strdup(src->mtllib))) fail = 1;
    if (fail) goto nomem;
    cg_mesh_move(out, &m);
    return CG_OK;

nomem:
    free(owner);
    free(pairs);
    cg_mesh_free(&m);
    return cg_error_set(err, CG_ERR_NOMEM, "he to mesh: out of memory for %u faces", he->nf);
}
