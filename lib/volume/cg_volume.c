/* cg_volume.c - the sparse volume store (see cg_volume.h). */
#include "cg_volume.h"

#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Indices stay within +-2^30 so that i + 64, i - 64 and floor divisions
 * never overflow anywhere a neighbour is computed. */
#define CG_VOL_LIMIT (1 << 30)

void cg_volume_init(cg_volume *v, double voxel, float background, cg_vol_class cls) {
    memset(v, 0, sizeof *v);
    v->voxel = voxel > 0 ? voxel : 1.0;
    v->background = background;
    v->grid_class = cls;
    strcpy(v->name, "surface");
}

void cg_volume_free(cg_volume *v) {
    for (uint32_t i = 0; i < v->nchunks; i++) free(v->chunks[i]);
    free(v->chunks);
    for (uint32_t i = 0; i < v->nnodes; i++) free(v->nodes[i]);
    free(v->leaves);
    free(v->nodes);
    free(v->hash);
    double voxel = v->voxel;
    float bg = v->background;
    cg_vol_class c = v->grid_class;
    cg_volume_init(v, voxel, bg, c);
}

void cg_volume_move(cg_volume *dst, cg_volume *src) {
    if (dst == src) return;
    cg_volume_free(dst);
    *dst = *src;
    memset(src, 0, sizeof *src);
    cg_volume_init(src, dst->voxel, dst->background, dst->grid_class);
}

cg_result cg_volume_copy(cg_volume *dst, const cg_volume *src, cg_error *err) {
    cg_volume_init(dst, src->voxel, src->background, src->grid_class);
    memcpy(dst->origin, src->origin, sizeof dst->origin);
    memcpy(dst->name, src->name, sizeof dst->name);
    for (uint32_t n = 0; n < src->nnodes; n++) {
        const cg_vol_node *a = src->nodes[n];
        cg_vol_node *b = cg_volume_touch_node(dst, a->origin[0], a->origin[1], a->origin[2]);
        if (!b) goto oom;
        memcpy(b->tile, a->tile, sizeof b->tile);
    }
    if (cg_volume_reserve(dst, src->nleaves)) goto oom;
    for (uint32_t i = 0; i < src->nleaves; i++) {
        const cg_vol_leaf *a = src->leaves[i];
        cg_vol_leaf *b = cg_volume_touch_leaf(dst, a->origin[0], a->origin[1], a->origin[2]);
        if (!b) goto oom;
        memcpy(b->active, a->active, sizeof b->active);
        memcpy(b->v, a->v, sizeof b->v);
    }
    return CG_OK;
oom:
    cg_volume_free(dst);
    return cg_error_set(err, CG_ERR_NOMEM, "out of memory copying a volume");
}

static uint32_t node_hash(int32_t i, int32_t j, int32_t k) {
    uint32_t h = (uint32_t)(i >> 6) * 73856093u ^ (uint32_t)(j >> 6) * 19349663u ^ (uint32_t)(k >> 6) * 83492791u;
    return h ^ (h >> 15);
}

static int in_range(int32_t i, int32_t j, int32_t k) {
    return i > -CG_VOL_LIMIT && i < CG_VOL_LIMIT && j > -CG_VOL_LIMIT && j < CG_VOL_LIMIT && k > -CG_VOL_LIMIT &&
           k < CG_VOL_LIMIT;
}

cg_vol_node *cg_volume_find_node(const cg_volume *v, int32_t i, int32_t j, int32_t k) {
    if (!v->hash_cap || !in_range(i, j, k)) return NULL;
    int32_t o0 = cg_vol_floor64(i), o1 = cg_vol_floor64(j), o2 = cg_vol_floor64(k);
    uint32_t mask = v->hash_cap - 1;
    for (uint32_t b = node_hash(i, j, k) & mask;; b = (b + 1) & mask) {
        uint32_t e = v->hash[b];
        if (!e) return NULL;
        cg_vol_node *n = v->nodes[e - 1];
        if (n->origin[0] == o0 && n->origin[1] == o1 && n->origin[2] == o2) return n;
    }
}

static int hash_insert(cg_volume *v, uint32_t *hash, uint32_t cap, uint32_t node) {
    const cg_vol_node *n = v->nodes[node];
    uint32_t mask = cap - 1;
    uint32_t b = node_hash(n->origin[0], n->origin[1], n->origin[2]) & mask;
    while (hash[b]) b = (b + 1) & mask;
    hash[b] = node + 1;
    return 1;
}

static int grow_hash(cg_volume *v) {
    uint32_t cap = v->hash_cap ? v->hash_cap * 2 : 64;
    uint32_t *h = calloc(cap, sizeof *h);
    if (!h) return 0;
    for (uint32_t i = 0; i < v->nnodes; i++) hash_insert(v, h, cap, i);
    free(v->hash);
    v->hash = h;
    v->hash_cap = cap;
    return 1;
}

cg_vol_node *cg_volume_touch_node(cg_volume *v, int32_t i, int32_t j, int32_t k) {
    if (!in_range(i, j, k)) return NULL;
    cg_vol_node *n = cg_volume_find_node(v, i, j, k);
    if (n) return n;
    /* load factor at most 1/2 keeps probes short */
    if ((uint64_t)(v->nnodes + 1) * 2 > v->hash_cap && !grow_hash(v)) return NULL;
    if (v->nnodes == v->node_cap) {
        uint32_t cap = v->node_cap ? v->node_cap * 2 : 16;
        cg_vol_node **a = realloc(v->nodes, (size_t)cap * sizeof *a);
        if (!a) return NULL;
        v->nodes = a;
        v->node_cap = cap;
    }
    n = malloc(sizeof *n);
    if (!n) return NULL;
    n->origin[0] = cg_vol_floor64(i);
    n->origin[1] = cg_vol_floor64(j);
    n->origin[2] = cg_vol_floor64(k);
    n->index = v->nnodes;
    memset(n->child, 0, sizeof n->child);
    for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) n->tile[s] = v->background, n->leaf[s] = UINT32_MAX;
    v->nodes[v->nnodes++] = n;
    hash_insert(v, v->hash, v->hash_cap, n->index);
    return n;
}

static unsigned slot_of(int32_t i, int32_t j, int32_t k) {
    return CG_VOL_OFFSET((i >> 3) & 7, (j >> 3) & 7, (k >> 3) & 7);
}

static int node_has_leaf(const cg_vol_node *n, unsigned s) { return (int)((n->child[s >> 6] >> (s & 63)) & 1u); }

cg_vol_leaf *cg_volume_find_leaf(const cg_volume *v, int32_t i, int32_t j, int32_t k) {
    const cg_vol_node *n = cg_volume_find_node(v, i, j, k);
    if (!n) return NULL;
    unsigned s = slot_of(i, j, k);
    return node_has_leaf(n, s) ? v->leaves[n->leaf[s]] : NULL;
}

static int leaf_chunk(cg_volume *v, size_t n);

/* A leaf's storage: a dropped one, else the next of the last chunk, else
 * a new chunk twice the last (16 leaves up to one 2 MiB huge page). */
static cg_vol_leaf *leaf_alloc(cg_volume *v) {
    cg_vol_leaf *l = v->spare;
    if (l) {
        memcpy(&v->spare, l->v, sizeof v->spare);
        v->nspare--;
        return l;
    }
    if (!v->chunk_left && !leaf_chunk(v, 0)) return NULL;
    cg_vol_leaf *base = v->chunks[v->nchunks - 1];
    return &base[v->chunk_size - v->chunk_left--];
}

/* A new chunk of exactly n leaves (n = 0: twice the last one, 16 up to a
 * 2 MiB huge page).  0 on out of memory. */
static int leaf_chunk(cg_volume *v, size_t n) {
    if (!n) {
        size_t per = CG_HUGE_PAGE / sizeof(cg_vol_leaf);
        n = v->chunk_size ? 2 * (size_t)v->chunk_size : 16;
        if (n > per) n = per;
    }
    if (v->nchunks == v->chunk_cap) {
        uint32_t cap = v->chunk_cap ? v->chunk_cap * 2 : 16;
        void **a = realloc(v->chunks, (size_t)cap * sizeof *a);
        if (!a) return 0;
        v->chunks = a;
        v->chunk_cap = cap;
    }
    void *c = cg_alloc_big(n * sizeof(cg_vol_leaf));
    if (!c) return 0;
    v->chunks[v->nchunks++] = c;
    v->chunk_size = v->chunk_left = (uint32_t)n;
    v->chunk_bytes += n * sizeof(cg_vol_leaf);
    return 1;
}

cg_result cg_volume_reserve(cg_volume *v, uint32_t nleaves) {
    if (nleaves <= v->chunk_left) return CG_OK;
    return leaf_chunk(v, nleaves) ? CG_OK : CG_ERR_NOMEM;
}

/* After leaves were dropped: the live ones into one chunk of their exact
 * size, so that the memory reported (and held) is what the leaves need.
 * Indices do not change, only where the leaves live. */
static void compact_leaves(cg_volume *v) {
    /* a few spare leaves are cheaper kept (and counted) than copied away */
    if (!v->nleaves || (uint64_t)v->nspare * 16 < v->nleaves) return;
    cg_vol_leaf *c = cg_alloc_big((size_t)v->nleaves * sizeof(cg_vol_leaf));
    void **list = malloc(16 * sizeof *list);
    if (!c || !list) { /* keep the old storage: correct, only larger */
        free(c), free(list);
        return;
    }
    for (uint32_t i = 0; i < v->nleaves; i++) {
        memcpy(&c[i], v->leaves[i], sizeof *c);
        v->leaves[i] = &c[i];
    }
    for (uint32_t i = 0; i < v->nchunks; i++) free(v->chunks[i]);
    free(v->chunks);
    v->chunks = list;
    v->chunks[0] = c;
    v->nchunks = 1, v->chunk_cap = 16;
    v->chunk_size = v->nleaves, v->chunk_left = 0;
    v->chunk_bytes = (uint64_t)v->nleaves * sizeof(cg_vol_leaf);
    v->spare = NULL;
    v->nspare = 0;
}

static void leaf_release(cg_volume *v, cg_vol_leaf *l) {
    memcpy(l->v, &v->spare, sizeof v->spare);
    v->spare = l;
    v->nspare++;
}

cg_vol_leaf *cg_volume_touch_leaf(cg_volume *v, int32_t i, int32_t j, int32_t k) {
    cg_vol_node *n = cg_volume_touch_node(v, i, j, k);
    if (!n) return NULL;
    unsigned s = slot_of(i, j, k);
    if (node_has_leaf(n, s)) return v->leaves[n->leaf[s]];
    if (v->nleaves == v->leaf_cap) {
        uint32_t cap = v->leaf_cap ? v->leaf_cap * 2 : 64;
        cg_vol_leaf **a = realloc(v->leaves, (size_t)cap * sizeof *a);
        if (!a) return NULL;
        v->leaves = a;
        v->leaf_cap = cap;
    }
    cg_vol_leaf *l = leaf_alloc(v);
    if (!l) return NULL;
    l->origin[0] = cg_vol_floor8(i);
    l->origin[1] = cg_vol_floor8(j);
    l->origin[2] = cg_vol_floor8(k);
    l->index = v->nleaves;
    memset(l->active, 0, sizeof l->active);
    float t = n->tile[s];
    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) l->v[o] = t;
    v->leaves[v->nleaves++] = l;
    n->leaf[s] = l->index;
    n->child[s >> 6] |= (uint64_t)1 << (s & 63);
    return l;
}

/* Removes leaf l from the array (the last leaf takes its place). */
static void drop_leaf(cg_volume *v, cg_vol_node *n, unsigned s) {
    uint32_t li = n->leaf[s];
    cg_vol_leaf *l = v->leaves[li];
    n->child[s >> 6] &= ~((uint64_t)1 << (s & 63));
    n->leaf[s] = UINT32_MAX;
    leaf_release(v, l);
    uint32_t last = --v->nleaves;
    if (li != last) {
        cg_vol_leaf *m = v->leaves[last];
        v->leaves[li] = m;
        m->index = li;
        cg_vol_node *mn = cg_volume_find_node(v, m->origin[0], m->origin[1], m->origin[2]);
        mn->leaf[slot_of(m->origin[0], m->origin[1], m->origin[2])] = li;
    }
}

cg_result cg_volume_set_tile(cg_volume *v, int32_t i, int32_t j, int32_t k, float value) {
    cg_vol_node *n = cg_volume_touch_node(v, i, j, k);
    if (!n) return CG_ERR_NOMEM;
    unsigned s = slot_of(i, j, k);
    if (node_has_leaf(n, s)) drop_leaf(v, n, s);
    n->tile[s] = value;
    return CG_OK;
}

float cg_volume_get(const cg_volume *v, int32_t i, int32_t j, int32_t k) {
    const cg_vol_node *n = cg_volume_find_node(v, i, j, k);
    if (!n) return v->background;
    unsigned s = slot_of(i, j, k);
    if (!node_has_leaf(n, s)) return n->tile[s];
    return v->leaves[n->leaf[s]]->v[CG_VOL_OFFSET(i & 7, j & 7, k & 7)];
}

int cg_volume_is_active(const cg_volume *v, int32_t i, int32_t j, int32_t k) {
    const cg_vol_leaf *l = cg_volume_find_leaf(v, i, j, k);
    return l ? cg_vol_leaf_is_active(l, CG_VOL_OFFSET(i & 7, j & 7, k & 7)) : 0;
}

cg_result cg_volume_set(cg_volume *v, int32_t i, int32_t j, int32_t k, float value, int active) {
    cg_vol_leaf *l = cg_volume_touch_leaf(v, i, j, k);
    if (!l) return CG_ERR_NOMEM;
    unsigned o = CG_VOL_OFFSET(i & 7, j & 7, k & 7);
    l->v[o] = value;
    cg_vol_leaf_set_active(l, o, active);
    return CG_OK;
}

uint32_t cg_vol_leaf_count_active(const cg_vol_leaf *l) {
    uint32_t c = 0;
    for (int w = 0; w < 8; w++) c += (uint32_t)__builtin_popcountll(l->active[w]);
    return c;
}

/* ---- accessor ------------------------------------------------------------- */

void cg_vol_acc_init(cg_vol_acc *a, const cg_volume *v) {
    memset(a, 0, sizeof *a);
    a->v = v;
}

float cg_vol_acc_slow(cg_vol_acc *a, int32_t i, int32_t j, int32_t k) {
    const cg_vol_node *n = a->node;
    if (!n || cg_vol_floor64(i) != a->node_key[0] || cg_vol_floor64(j) != a->node_key[1] ||
        cg_vol_floor64(k) != a->node_key[2]) {
        n = cg_volume_find_node(a->v, i, j, k);
        a->node = n;
        a->node_key[0] = cg_vol_floor64(i);
        a->node_key[1] = cg_vol_floor64(j);
        a->node_key[2] = cg_vol_floor64(k);
    }
    a->leaf = NULL;
    if (!n) return a->v->background;
    unsigned s = slot_of(i, j, k);
    if (!node_has_leaf(n, s)) return n->tile[s];
    const cg_vol_leaf *l = a->v->leaves[n->leaf[s]];
    a->leaf = l;
    a->leaf_key[0] = l->origin[0];
    a->leaf_key[1] = l->origin[1];
    a->leaf_key[2] = l->origin[2];
    return l->v[CG_VOL_OFFSET(i & 7, j & 7, k & 7)];
}

float cg_vol_acc_sample(cg_vol_acc *a, double x, double y, double z) {
    double fx = floor(x), fy = floor(y), fz = floor(z);
    if (!(fabs(fx) < CG_VOL_LIMIT && fabs(fy) < CG_VOL_LIMIT && fabs(fz) < CG_VOL_LIMIT)) return a->v->background;
    int32_t i = (int32_t)fx, j = (int32_t)fy, k = (int32_t)fz;
    double tx = x - fx, ty = y - fy, tz = z - fz;
    double c[8];
    for (int q = 0; q < 8; q++) c[q] = cg_vol_acc_get(a, i + ((q >> 2) & 1), j + ((q >> 1) & 1), k + (q & 1));
    return (float)cg_vol_lerp3(c, tx, ty, tz);
}

/* ---- statistics ------------------------------------------------------------ */

void cg_volume_stats_compute(const cg_volume *v, cg_volume_stats *s) {
    memset(s, 0, sizeof *s);
    s->leaves = v->nleaves;
    s->nodes = v->nnodes;
    s->bytes = sizeof *v + (uint64_t)v->leaf_cap * sizeof(void *) + (uint64_t)v->node_cap * sizeof(void *) +
               (uint64_t)v->hash_cap * sizeof(uint32_t) + v->chunk_bytes + (uint64_t)v->chunk_cap * sizeof(void *) +
               (uint64_t)v->nnodes * sizeof(cg_vol_node);
    int first = 1;
    s->value_min = s->value_max = 0;
    for (uint32_t n = 0; n < v->nnodes; n++) {
        const cg_vol_node *nd = v->nodes[n];
        for (unsigned sl = 0; sl < CG_VOL_NODE_SLOTS; sl++)
            if (!node_has_leaf(nd, sl)) {
                if (nd->tile[sl] != v->background) s->tiles++;
                if (nd->tile[sl] < 0 && v->grid_class == CG_VOL_LEVEL_SET) s->interior_voxels += 512;
            }
    }
    for (uint32_t li = 0; li < v->nleaves; li++) {
        const cg_vol_leaf *l = v->leaves[li];
        if (v->grid_class == CG_VOL_LEVEL_SET) {
            unsigned neg = 0;
            for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) neg += l->v[o] < 0;
            s->interior_voxels += neg;
        }
        uint32_t na = cg_vol_leaf_count_active(l);
        if (!na) continue;
        s->active_voxels += na;
        /* the box: a leaf's active voxels lie in its 8^3, so only leaves
         * that could extend it are scanned voxel by voxel */
        int extends = first;
        for (int c = 0; c < 3 && !extends; c++)
            extends = l->origin[c] < s->active_min[c] || l->origin[c] + 7 > s->active_max[c];
        for (int w = 0; w < 8; w++)
            for (uint64_t m = l->active[w]; m; m &= m - 1) {
                unsigned o = (unsigned)w * 64 + (unsigned)__builtin_ctzll(m);
                float x = l->v[o];
                if (first) s->value_min = s->value_max = x;
                if (x < s->value_min) s->value_min = x;
                if (x > s->value_max) s->value_max = x;
                if (!extends) continue;
                int32_t p[3] = {l->origin[0] + (int32_t)(o >> 6), l->origin[1] + (int32_t)((o >> 3) & 7),
                                l->origin[2] + (int32_t)(o & 7)};
                if (first)
                    for (int c = 0; c < 3; c++) s->active_min[c] = s->active_max[c] = p[c];
                first = 0;
                for (int c = 0; c < 3; c++) {
                    if (p[c] < s->active_min[c]) s->active_min[c] = p[c];
                    if (p[c] > s->active_max[c]) s->active_max[c] = p[c];
                }
            }
    }
    s->bytes_per_active = s->active_voxels ? (double)s->bytes / (double)s->active_voxels : 0;
}

int cg_volume_index_bounds(const cg_volume *v, int32_t min[3], int32_t max[3]) {
    int any = 0;
    for (uint32_t n = 0; n < v->nnodes; n++) {
        const cg_vol_node *nd = v->nodes[n];
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            if (!node_has_leaf(nd, s) && nd->tile[s] == v->background) continue;
            int32_t lo[3] = {nd->origin[0] + (int32_t)(s >> 6) * 8, nd->origin[1] + (int32_t)((s >> 3) & 7) * 8,
                             nd->origin[2] + (int32_t)(s & 7) * 8};
            for (int c = 0; c < 3; c++) {
                if (!any || lo[c] < min[c]) min[c] = lo[c];
                if (!any || lo[c] + 7 > max[c]) max[c] = lo[c] + 7;
            }
            any = 1;
        }
    }
    return any;
}

/* ---- pruning ---------------------------------------------------------------- */

void cg_volume_prune(cg_volume *v) {
    for (uint32_t n = 0; n < v->nnodes; n++) {
        cg_vol_node *nd = v->nodes[n];
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            if (!node_has_leaf(nd, s)) continue;
            cg_vol_leaf *l = v->leaves[nd->leaf[s]];
            int uniform = 1;
            for (int w = 0; w < 8 && uniform; w++) uniform = l->active[w] == 0;
            for (unsigned o = 1; o < CG_VOL_LEAF_VOXELS && uniform; o++) uniform = l->v[o] == l->v[0];
            if (!uniform) continue;
            float t = l->v[0];
            drop_leaf(v, nd, s);
            nd->tile[s] = t;
        }
    }
    /* nodes of background tiles alone go; the hash is rebuilt */
    uint32_t kept = 0;
    for (uint32_t n = 0; n < v->nnodes; n++) {
        cg_vol_node *nd = v->nodes[n];
        int empty = 1;
        for (int w = 0; w < 8 && empty; w++) empty = nd->child[w] == 0;
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS && empty; s++) empty = nd->tile[s] == v->background;
        if (empty) {
            free(nd);
            continue;
        }
        nd->index = kept;
        v->nodes[kept++] = nd;
    }
    if (kept != v->nnodes) {
        v->nnodes = kept;
        memset(v->hash, 0, (size_t)v->hash_cap * sizeof *v->hash);
        for (uint32_t n = 0; n < kept; n++) hash_insert(v, v->hash, v->hash_cap, n);
    }
    compact_leaves(v);
}

/* ---- signed flood fill -------------------------------------------------------- */

/* Within a leaf: each inactive voxel takes the sign of the nearest active
 * voxel found along its z-row, else its y-column, else its x-line
 * (a voxel at least 2 voxels from the surface sees no sign change between
 * itself and the band's edge, so any active voxel on a line it reaches
 * through inactive voxels carries its sign).  Returns 0 when the leaf has
 * no active voxel. */
static int fill_leaf(cg_vol_leaf *l, float bg) {
    int any = 0;
    for (int w = 0; w < 8; w++) any |= l->active[w] != 0;
    if (!any) return 0;
    /* sign per voxel: 0 unknown, 1 outside, -1 inside */
    signed char sg[CG_VOL_LEAF_VOXELS];
    unsigned unknown = CG_VOL_LEAF_VOXELS - cg_vol_leaf_count_active(l);
    if (!unknown) return 1;
    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++)
        sg[o] = cg_vol_leaf_is_active(l, o) ? (l->v[o] < 0 ? -1 : 1) : 0;
    /* sweeps along each axis, forward and back, until every voxel has a
     * sign (z, y, x: three sweeps reach any voxel of a brick with an
     * active voxel, so one round nearly always does) */
    static const unsigned stride[3] = {64, 8, 1};
    for (int round = 0; unknown && round < 4; round++) {
        for (int ax = 2; ax >= 0 && unknown; ax--) {
            unsigned st = stride[ax];
            for (unsigned base = 0; base < CG_VOL_LEAF_VOXELS; base++) {
                if ((base / st) % 8) continue; /* base = start of a line along ax */
                signed char cur = 0;
                for (int t = 0; t < 8; t++) {
                    unsigned o = base + (unsigned)t * st;
                    if (sg[o]) cur = sg[o];
                    else if (cur) sg[o] = cur, unknown--;
                }
                cur = 0;
                for (int t = 7; t >= 0; t--) {
                    unsigned o = base + (unsigned)t * st;
                    if (sg[o]) cur = sg[o];
                    else if (cur) sg[o] = cur, unknown--;
                }
            }
        }
    }
    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++)
        if (!cg_vol_leaf_is_active(l, o)) l->v[o] = sg[o] < 0 ? -bg : bg;
    return 1;
}

static void fill_leaves(void *ctx, unsigned t, size_t b, size_t e) {
    (void)t;
    cg_volume *v = ctx;
    float bg = fabsf(v->background);
    for (size_t li = b; li < e; li++) fill_leaf(v->leaves[li], bg);
}

void cg_volume_signed_flood_fill(cg_volume *v) {
    float bg = fabsf(v->background);
    /* leaves are independent: both cores (a few thousand leaves at least,
     * or the thread start costs more than it saves) */
    cg_parallel_for(v->nleaves >= 2048 ? 2 : 1, v->nleaves, fill_leaves, v);
    for (uint32_t n = 0; n < v->nnodes; n++) {
        cg_vol_node *nd = v->nodes[n];
        /* tile signs: 0 unknown; seeded from the leaves' facing voxels */
        signed char sg[CG_VOL_NODE_SLOTS];
        memset(sg, 0, sizeof sg);
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++)
            if (!node_has_leaf(nd, s) && nd->tile[s] != v->background) sg[s] = nd->tile[s] < 0 ? -1 : 1;
        for (int round = 0; round < 64; round++) {
            int changed = 0;
            for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
                if (node_has_leaf(nd, s) || sg[s]) continue;
                int x = (int)(s >> 6), y = (int)((s >> 3) & 7), z = (int)(s & 7);
                static const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
                for (int e = 0; e < 6 && !sg[s]; e++) {
                    int X = x + d[e][0], Y = y + d[e][1], Z = z + d[e][2];
                    if (X < 0 || Y < 0 || Z < 0 || X > 7 || Y > 7 || Z > 7) continue;
                    unsigned t = CG_VOL_OFFSET(X, Y, Z);
                    if (node_has_leaf(nd, t)) {
                        /* the middle voxel of the leaf face that looks at slot s */
                        const cg_vol_leaf *l = v->leaves[nd->leaf[t]];
                        int lx = d[e][0] > 0 ? 0 : d[e][0] < 0 ? 7 : 4;
                        int ly = d[e][1] > 0 ? 0 : d[e][1] < 0 ? 7 : 4;
                        int lz = d[e][2] > 0 ? 0 : d[e][2] < 0 ? 7 : 4;
                        sg[s] = l->v[CG_VOL_OFFSET(lx, ly, lz)] < 0 ? -1 : 1;
                    } else if (sg[t]) {
                        sg[s] = sg[t];
                    }
                }
                if (sg[s]) changed = 1;
            }
            if (!changed) break;
        }
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++)
            if (!node_has_leaf(nd, s) && sg[s]) nd->tile[s] = sg[s] < 0 ? -bg : bg;
    }
}

/* ---- dense blocks --------------------------------------------------------------- */

void cg_dense_free(cg_dense *d) {
    free(d->v);
    memset(d, 0, sizeof *d);
}

cg_result cg_volume_to_dense(const cg_volume *v, const int32_t lo[3], const uint32_t dims[3], cg_dense *d,
                             cg_error *err) {
    memset(d, 0, sizeof *d);
    uint64_t n = (uint64_t)dims[0] * dims[1] * dims[2];
    if (!n || n > ((uint64_t)1 << 34) / sizeof(float))
        return cg_error_set(err, CG_ERR_INVALID, "dense block of %ux%ux%u voxels is empty or too big", dims[0],
                            dims[1], dims[2]);
    d->v = malloc((size_t)n * sizeof(float));
    if (!d->v) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for a %ux%ux%u dense block", dims[0], dims[1], dims[2]);
    memcpy(d->lo, lo, sizeof d->lo);
    memcpy(d->dims, dims, sizeof d->dims);
    cg_vol_acc a;
    cg_vol_acc_init(&a, v);
    size_t o = 0;
    for (uint32_t x = 0; x < dims[0]; x++)
        for (uint32_t y = 0; y < dims[1]; y++)
            for (uint32_t z = 0; z < dims[2]; z++)
                d->v[o++] = cg_vol_acc_get(&a, lo[0] + (int32_t)x, lo[1] + (int32_t)y, lo[2] + (int32_t)z);
    return CG_OK;
}

cg_result cg_volume_from_dense(cg_volume *v, const cg_dense *d, float tolerance, cg_error *err) {
    size_t o = 0;
    for (uint32_t x = 0; x < d->dims[0]; x++)
        for (uint32_t y = 0; y < d->dims[1]; y++)
            for (uint32_t z = 0; z < d->dims[2]; z++, o++) {
                float val = d->v[o];
                if (!isfinite(val))
                    return cg_error_set(err, CG_ERR_INVALID, "dense voxel (%u,%u,%u) is not finite", x, y, z);
                if (tolerance >= 0 && fabsf(val - v->background) <= tolerance) continue;
                if (cg_volume_set(v, d->lo[0] + (int32_t)x, d->lo[1] + (int32_t)y, d->lo[2] + (int32_t)z, val, 1))
                    return cg_error_set(err, CG_ERR_NOMEM, "out of memory making a volume from a dense block");
            }
    return CG_OK;
}
