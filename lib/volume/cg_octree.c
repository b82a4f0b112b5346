/* cg_octree.c - building, simplifying, balancing and querying the adaptive
 * octree (cg_octree.h has the design); the contour is octree_contour.c. */
#include "cg_octree.h"
#include "cg_parallel.h"
#include "cg_sdf_mesh.h"
#include "cg_voxelize.h"
#include "octree_internal.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

void cg_octree_init(cg_octree *o) {
    memset(o, 0, sizeof *o);
    o->grid_class = CG_VOL_LEVEL_SET;
}

void cg_octree_free(cg_octree *o) {
    free(o->child);
    free(o->val);
    cg_octree_init(o);
}

/* ---- node pools ---------------------------------------------------------- */

typedef struct oct_pool {
    uint32_t *child;
    float *val;
    uint32_t n, cap;
} oct_pool;

/* Room for k more nodes; 0 on failure. */
static int pool_reserve(oct_pool *p, uint32_t k) {
    if ((uint64_t)p->n + k <= p->cap) return 1;
    uint64_t cap = p->cap ? (uint64_t)p->cap * 2 : 64;
    while (cap < (uint64_t)p->n + k) cap *= 2;
    if (cap > UINT32_MAX) cap = UINT32_MAX;
    if ((uint64_t)p->n + k > cap) return 0;
    uint32_t *c = realloc(p->child, cap * sizeof *c);
    if (!c) return 0;
    p->child = c;
    float *v = realloc(p->val, cap * 8 * sizeof *v);
    if (!v) return 0;
    p->val = v;
    p->cap = (uint32_t)cap;
    return 1;
}

/* 8 new leaves; their first index, or 0 on failure (0 is never a child). */
static uint32_t pool_add8(oct_pool *p) {
    if (!pool_reserve(p, 8)) return 0;
    uint32_t first = p->n;
    for (uint32_t c = 0; c < 8; c++) p->child[first + c] = 0;
    p->n += 8;
    return first;
}

static void pool_to_tree(oct_pool *p, cg_octree *o) {
    o->child = p->child, o->val = p->val, o->nnodes = p->n, o->cap = p->cap;
    memset(p, 0, sizeof *p);
}
static void tree_to_pool(cg_octree *o, oct_pool *p) {
    p->child = o->child, p->val = o->val, p->n = o->nnodes, p->cap = o->cap;
    o->child = NULL, o->val = NULL, o->nnodes = o->cap = 0;
}

/* ---- corner sign topology ------------------------------------------------- */

/* Number of edge-connected components of the corners in mask (bit c =
 * corner c). */
static int corner_components(unsigned mask) {
    int n = 0;
    unsigned seen = 0;
    for (unsigned c = 0; c < 8; c++) {
        if (!(mask >> c & 1) || (seen >> c & 1)) continue;
        n++;
        unsigned stack = 1u << c;
        seen |= 1u << c;
        while (stack) {
            unsigned q = (unsigned)__builtin_ctz(stack);
            stack &= stack - 1;
            for (unsigned b = 1; b < 8; b <<= 1) {
                unsigned r = q ^ b;
                if ((mask >> r & 1) && !(seen >> r & 1)) seen |= 1u << r, stack |= 1u << r;
            }
        }
    }
    return n;
}

int cg_oct_simple_sheet(unsigned inside) {
    inside &= 0xffu;
    if (inside == 0 || inside == 0xffu) return 1;
    if (corner_components(inside) != 1 || corner_components(~inside & 0xffu) != 1) return 0;
    /* no face with its inside corners on one diagonal */
    for (unsigned a = 0; a < 3; a++) {
        unsigned bit = 4u >> a, u = 4u >> ((a + 1) % 3), w = 4u >> ((a + 2) % 3);
        for (unsigned side = 0; side < 2; side++) {
            unsigned base = side ? bit : 0;
            unsigned c00 = inside >> base & 1, c11 = inside >> (base | u | w) & 1;
            unsigned c10 = inside >> (base | u) & 1, c01 = inside >> (base | w) & 1;
            if (c00 == c11 && c10 == c01 && c00 != c10) return 0;
        }
    }
    return 1;
}

/* ---- the build ------------------------------------------------------------ */

enum { SRC_FN, SRC_VOLUME, SRC_MESH };

typedef struct oct_task {
    uint32_t *list[CG_OCT_MAX_DEPTH + 2];
    uint32_t listcap[CG_OCT_MAX_DEPTH + 2];
    cg_vol_acc acc;
    int failed;
} oct_task;

typedef struct oct_build {
    int kind;
    uint32_t depth;
    double origin[3], h;
    float iso;
    /* SRC_FN */
    cg_oct_fn f;
    void *user;
    double lipschitz;
    /* SRC_VOLUME / SRC_MESH: lattice point i is voxel vlo + i * scale */
    const cg_volume *vol;
    int32_t vlo[3];
    int32_t scale;
    /* primitives refined against: triangles (9 floats each) or volume
     * leaves with an active voxel */
    const float *tri;
    const float *tribox; /* 6 floats per triangle: min, max */
    uint32_t nprim;
    const uint32_t *prim_leaf;
    /* the 64 level-2 subtrees */
    oct_pool sub[64];
    uint32_t sub_lat[64][3];
    atomic_uint next;
    oct_task task[CG_PARALLEL_MAX];
} oct_build;

static float src_value(oct_build *b, oct_task *t, const uint32_t i[3]) {
    if (b->kind == SRC_FN) {
        double p[3];
        for (int c = 0; c < 3; c++) p[c] = b->origin[c] + b->h * (double)i[c];
        return (float)b->f(b->user, p);
    }
    return cg_vol_acc_get(&t->acc, b->vlo[0] + (int32_t)i[0] * b->scale, b->vlo[1] + (int32_t)i[1] * b->scale,
                          b->vlo[2] + (int32_t)i[2] * b->scale);
}

/* Corner values of the cell with lattice corner lat and span s. */
static void src_corners(oct_build *b, oct_task *t, const uint32_t lat[3], uint32_t s, float *v) {
    for (unsigned c = 0; c < 8; c++) {
        uint32_t i[3] = {lat[0] + ((c >> 2) & 1) * s, lat[1] + ((c >> 1) & 1) * s, lat[2] + (c & 1) * s};
        v[c] = src_value(b, t, i);
    }
}

static int straddles(const float *v, float iso) {
    int in = 0, out = 0;
    for (int c = 0; c < 8; c++) {
        if (v[c] < iso) in++;
        else out++;
    }
    return in && out;
}

/* Does primitive q touch the cell (lattice corner lat, span s)? */
static int prim_touches(const oct_build *b, uint32_t q, const uint32_t lat[3], uint32_t s) {
    if (b->kind == SRC_MESH) {
        double half = 0.5 * b->h * s, ctr[3], hh[3], a[3], bb[3], d[3];
        const float *box = b->tribox + 6 * (size_t)q;
        for (int c = 0; c < 3; c++) {
            ctr[c] = b->origin[c] + b->h * ((double)lat[c] + 0.5 * s);
            hh[c] = half * (1 + 1e-6) + 1e-9 * b->h;
            if (box[c] > ctr[c] + hh[c] || box[3 + c] < ctr[c] - hh[c]) return 0;
        }
        const float *t = b->tri + 9 * (size_t)q;
        for (int c = 0; c < 3; c++) a[c] = t[c], bb[c] = t[3 + c], d[c] = t[6 + c];
        return cg_tri_box_overlap(ctr, hh, a, bb, d);
    }
    /* a volume leaf: any active voxel in the closed voxel range of the cell */
    const cg_vol_leaf *l = b->vol->leaves[b->prim_leaf[q]];
    int32_t lo[3], hi[3];
    for (int c = 0; c < 3; c++) {
        int32_t a = b->vlo[c] + (int32_t)lat[c] * b->scale, e = a + (int32_t)s * b->scale;
        lo[c] = a > l->origin[c] ? a : l->origin[c];
        hi[c] = e < l->origin[c] + 7 ? e : l->origin[c] + 7;
        if (lo[c] > hi[c]) return 0;
    }
    for (int32_t x = lo[0]; x <= hi[0]; x++)
        for (int32_t y = lo[1]; y <= hi[1]; y++)
            for (int32_t z = lo[2]; z <= hi[2]; z++)
                if (cg_vol_leaf_is_active(l, CG_VOL_OFFSET(x - l->origin[0], y - l->origin[1], z - l->origin[2])))
                    return 1;
    return 0;
}

/* Filter the primitives of list level lv touching the cell into level
 * lv + 1; returns their count, or -1 on out of memory. */
static int64_t filter(oct_build *b, oct_task *t, uint32_t lv, uint32_t n, const uint32_t lat[3], uint32_t s) {
    if (t->listcap[lv + 1] < n) {
        uint32_t *p = realloc(t->list[lv + 1], (size_t)n * sizeof *p + 4);
        if (!p) return -1;
        t->list[lv + 1] = p, t->listcap[lv + 1] = n;
    }
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++)
        if (prim_touches(b, t->list[lv][i], lat, s)) t->list[lv + 1][k++] = t->list[lv][i];
    return k;
}

static int want_split(oct_build *b, oct_task *t, const float *v, uint32_t level, const uint32_t lat[3], uint32_t nprim) {
    if (level >= b->depth) return 0;
    if (straddles(v, b->iso)) return 1;
    if (b->kind == SRC_FN) {
        uint32_t s = 1u << (b->depth - level);
        double p[3];
        for (int c = 0; c < 3; c++) p[c] = b->origin[c] + b->h * ((double)lat[c] + 0.5 * s);
        double d = b->f(b->user, p) - b->iso;
        (void)t;
        return !(fabs(d) > b->lipschitz * 0.5 * sqrt(3.0) * b->h * s);
    }
    return nprim > 0;
}

/* Build below node (its values set) in pool p; the primitives touching it
 * are t->list[level][0 .. nprim). */
static int build_rec(oct_build *b, oct_task *t, oct_pool *p, uint32_t node, uint32_t level, const uint32_t lat[3],
                     uint32_t nprim) {
    if (!want_split(b, t, p->val + 8 * (size_t)node, level, lat, nprim)) return 0;
    uint32_t first = pool_add8(p);
    if (!first) return -1;
    p->child[node] = first;
    uint32_t s = 1u << (b->depth - level - 1);
    for (unsigned c = 0; c < 8; c++) {
        uint32_t cl[3] = {lat[0] + ((c >> 2) & 1) * s, lat[1] + ((c >> 1) & 1) * s, lat[2] + (c & 1) * s};
        src_corners(b, t, cl, s, p->val + 8 * (size_t)(first + c));
        int64_t k = 0;
        if (b->kind != SRC_FN && nprim) {
            k = filter(b, t, level, nprim, cl, s);
            if (k < 0) return -1;
        }
        if (build_rec(b, t, p, first + c, level + 1, cl, (uint32_t)k)) return -1;
    }
    return 0;
}

static void build_task(void *ctx, unsigned ti) {
    oct_build *b = ctx;
    oct_task *t = &b->task[ti];
    if (b->vol) cg_vol_acc_init(&t->acc, b->vol);
    for (;;) {
        unsigned s = atomic_fetch_add(&b->next, 1u);
        if (s >= 64 || t->failed) return;
        oct_pool *p = &b->sub[s];
        if (!pool_reserve(p, 1)) { t->failed = 1; return; }
        p->n = 1, p->child[0] = 0;
        uint32_t span = 1u << (b->depth - 2);
        src_corners(b, t, b->sub_lat[s], span, p->val);
        /* level 2's primitives straight from the whole list, boxes first */
        uint32_t n = 0;
        if (b->kind != SRC_FN) {
            if (t->listcap[2] < b->nprim) {
                uint32_t *l = realloc(t->list[2], (size_t)b->nprim * sizeof *l + 4);
                if (!l) { t->failed = 1; return; }
                t->list[2] = l, t->listcap[2] = b->nprim;
            }
            for (uint32_t q = 0; q < b->nprim; q++)
                if (prim_touches(b, q, b->sub_lat[s], span)) t->list[2][n++] = q;
        }
        if (build_rec(b, t, p, 0, 2, b->sub_lat[s], n)) { t->failed = 1; return; }
    }
}

/* Levels 0..2 in o, the 64 subtrees in parallel, appended in order. */
static cg_result build_tree(oct_build *b, unsigned threads, cg_octree *o, cg_error *err) {
    oct_pool p = {0};
    if (!pool_reserve(&p, 73)) return cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    p.n = 1, p.child[0] = 1;
    oct_task *t0 = &b->task[0];
    if (b->vol) cg_vol_acc_init(&t0->acc, b->vol);
    uint32_t zero[3] = {0, 0, 0};
    src_corners(b, t0, zero, 1u << b->depth, p.val);
    pool_add8(&p);
    uint32_t h1 = 1u << (b->depth - 1), h2 = 1u << (b->depth - 2);
    for (unsigned c = 0; c < 8; c++) {
        uint32_t l1[3] = {((c >> 2) & 1) * h1, ((c >> 1) & 1) * h1, (c & 1) * h1};
        src_corners(b, t0, l1, h1, p.val + 8 * (1 + c));
        p.child[1 + c] = 9 + 8 * c;
        pool_add8(&p);
        for (unsigned d = 0; d < 8; d++) {
            uint32_t *l2 = b->sub_lat[8 * c + d];
            l2[0] = l1[0] + ((d >> 2) & 1) * h2, l2[1] = l1[1] + ((d >> 1) & 1) * h2, l2[2] = l1[2] + (d & 1) * h2;
        }
    }
    atomic_init(&b->next, 0u);
    if (threads < 1) threads = 1;
    if (threads > CG_PARALLEL_MAX) threads = CG_PARALLEL_MAX;
    cg_parallel_run(threads, build_task, b);
    int failed = 0;
    for (unsigned i = 0; i < threads; i++) {
        failed |= b->task[i].failed;
        for (int l = 0; l < CG_OCT_MAX_DEPTH + 2; l++) free(b->task[i].list[l]);
    }
    uint64_t total = 73;
    for (int s = 0; s < 64; s++) total += b->sub[s].n ? b->sub[s].n - 1 : 0;
    cg_result r = CG_OK;
    if (failed) r = cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    else if (total > UINT32_MAX) r = cg_error_set(err, CG_ERR_UNSUPPORTED, "octree of more than 2^32 - 1 nodes");
    else if (!pool_reserve(&p, (uint32_t)(total - p.n)))
        r = cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    for (int s = 0; s < 64 && r == CG_OK; s++) {
        oct_pool *q = &b->sub[s];
        uint32_t at = 9 + (uint32_t)s, base = p.n - 1; /* local i >= 1 goes to base + i */
        memcpy(p.val + 8 * (size_t)at, q->val, 8 * sizeof(float));
        p.child[at] = q->child[0] ? base + q->child[0] : 0;
        for (uint32_t i = 1; i < q->n; i++) {
            p.child[base + i] = q->child[i] ? base + q->child[i] : 0;
            memcpy(p.val + 8 * (size_t)(base + i), q->val + 8 * (size_t)i, 8 * sizeof(float));
        }
        p.n += q->n - 1;
    }
    for (int s = 0; s < 64; s++) free(b->sub[s].child), free(b->sub[s].val);
    if (r != CG_OK) {
        free(p.child), free(p.val);
        return r;
    }
    pool_to_tree(&p, o);
    return CG_OK;
}

/* ---- traversal helpers ---------------------------------------------------- */

int cg_octree_find(const cg_octree *o, uint32_t level, const uint32_t xyz[3], cg_oct_cell *out) {
    if (!o->nnodes || level > o->depth) return 0;
    for (int c = 0; c < 3; c++)
        if (xyz[c] >> level) return 0;
    uint32_t n = 0, l = 0;
    while (l < level && o->child[n]) {
        unsigned sh = level - l - 1;
        unsigned c = ((xyz[0] >> sh & 1) << 2) | ((xyz[1] >> sh & 1) << 1) | (xyz[2] >> sh & 1);
        n = o->child[n] + c;
        l++;
    }
    out->node = n, out->level = l;
    for (int c = 0; c < 3; c++) out->xyz[c] = xyz[c] >> (level - l);
    return 1;
}

int cg_octree_neighbor(const cg_octree *o, const cg_oct_cell *c, int dir, cg_oct_cell *out) {
    if (dir < 0 || dir > 5) return 0;
    uint32_t q[3] = {c->xyz[0], c->xyz[1], c->xyz[2]};
    int a = dir >> 1;
    if (dir & 1) q[a]++;
    else if (q[a] == 0) return 0;
    else q[a]--;
    return cg_octree_find(o, c->level, q, out);
}

/* Lattice coordinates (finest units, as doubles) of world p. */
static void to_lattice(const cg_octree *o, const double p[3], double u[3]) {
    double h = cg_octree_cell(o);
    for (int c = 0; c < 3; c++) u[c] = (p[c] - o->origin[c]) / h;
}

int cg_octree_locate(const cg_octree *o, const double p[3], cg_oct_cell *leaf) {
    if (!o->nnodes) return 0;
    double u[3];
    to_lattice(o, p, u);
    uint32_t full = 1u << o->depth, xyz[3];
    for (int c = 0; c < 3; c++) {
        if (!(u[c] >= 0 && u[c] <= full)) return 0;
        xyz[c] = u[c] >= full ? full - 1 : (uint32_t)u[c];
    }
    return cg_octree_find(o, o->depth, xyz, leaf);
}

/* Trilinear value of node n (level l, cell xyz) at lattice point u. */
static double cell_sample(const cg_octree *o, const cg_oct_cell *c, const double u[3]) {
    double s = (double)(1u << (o->depth - c->level)), cv[8], t[3];
    for (int k = 0; k < 8; k++) cv[k] = o->val[8 * (size_t)c->node + k];
    for (int k = 0; k < 3; k++) t[k] = (u[k] - (double)c->xyz[k] * s) / s;
    return cg_vol_lerp3(cv, t[0], t[1], t[2]);
}

double cg_octree_sample(const cg_octree *o, const double p[3]) {
    cg_oct_cell c;
    if (!cg_octree_locate(o, p, &c)) return NAN;
    double u[3];
    to_lattice(o, p, u);
    return cell_sample(o, &c, u);
}

cg_result cg_octree_leaves(const cg_octree *o, cg_oct_cell **cells, uint32_t *n, cg_error *err) {
    *cells = NULL, *n = 0;
    if (!o->nnodes) return CG_OK;
    uint32_t nl = 0;
    for (uint32_t i = 0; i < o->nnodes; i++) nl += o->child[i] == 0;
    cg_oct_cell *out = malloc((size_t)nl * sizeof *out + 1);
    cg_oct_cell *stack = malloc((size_t)(8 * CG_OCT_MAX_DEPTH + 8) * sizeof *stack);
    if (!out || !stack) {
        free(out), free(stack);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory listing octree leaves");
    }
    uint32_t sp = 0, k = 0;
    stack[sp++] = (cg_oct_cell){0, 0, {0, 0, 0}};
    while (sp) {
        cg_oct_cell c = stack[--sp];
        if (!o->child[c.node]) {
            if (k < nl) out[k++] = c;
            continue;
        }
        for (int ch = 7; ch >= 0; ch--)
            stack[sp++] = (cg_oct_cell){o->child[c.node] + (uint32_t)ch, c.level + 1,
                                        {2 * c.xyz[0] + ((ch >> 2) & 1), 2 * c.xyz[1] + ((ch >> 1) & 1),
                                         2 * c.xyz[2] + (ch & 1)}};
    }
    free(stack);
    *cells = out, *n = k;
    return CG_OK;
}

/* ---- statistics ----------------------------------------------------------- */

void cg_octree_stats_compute(const cg_octree *o, cg_octree_stats *s) {
    memset(s, 0, sizeof *s);
    s->depth = o->depth;
    s->finest_cell = o->nnodes ? cg_octree_cell(o) : 0;
    if (!o->nnodes) return;
    /* breadth-first by levels: a node's children are one level down */
    uint32_t *stack = malloc((size_t)(8 * CG_OCT_MAX_DEPTH + 8) * 2 * sizeof *stack);
    if (!stack) return;
    uint32_t sp = 0;
    stack[sp++] = 0, stack[sp++] = 0;
    while (sp) {
        uint32_t l = stack[--sp], n = stack[--sp];
        cg_octree_level *lv = &s->level[l];
        lv->nodes++;
        if (!o->child[n]) {
            lv->leaves++;
            if (straddles(o->val + 8 * (size_t)n, o->iso)) lv->surface_leaves++;
            continue;
        }
        for (uint32_t c = 0; c < 8; c++) stack[sp++] = o->child[n] + c, stack[sp++] = l + 1;
    }
    free(stack);
    for (uint32_t l = 0; l <= o->depth; l++) {
        s->level[l].occupancy = (double)s->level[l].nodes / pow(8.0, l);
        s->nodes += s->level[l].nodes, s->leaves += s->level[l].leaves;
        s->surface_leaves += s->level[l].surface_leaves;
    }
    s->bytes = (uint64_t)o->nnodes * (sizeof(uint32_t) + 8 * sizeof(float)) + sizeof *o;
    s->bytes_per_leaf = s->leaves ? (double)s->bytes / (double)s->leaves : 0;
    s->balanced = cg_octree_is_balanced(o);
}

int cg_octree_is_balanced(const cg_octree *o) {
    cg_oct_cell *cells;
    uint32_t n;
    cg_error e = {0};
    if (cg_octree_leaves(o, &cells, &n, &e)) return 0;
    int ok = 1;
    for (uint32_t i = 0; i < n && ok; i++)
        for (int d = 0; d < 6 && ok; d++) {
            cg_oct_cell nb;
            /* a neighbour more than one level finer shows up from its side
             * as a leaf more than one level coarser */
            if (cg_octree_neighbor(o, &cells[i], d, &nb) && o->child[nb.node] == 0 && nb.level + 1 < cells[i].level)
                ok = 0;
        }
    free(cells);
    return ok;
}

/* ---- balance -------------------------------------------------------------- */

/* Values of new lattice points: from the source during a build, else from
 * the leaves that already have the point as a corner (so every leaf
 * touching a point holds the same value there), else trilinear. */
typedef float (*lattice_fn)(void *ctx, const cg_octree *o, const cg_oct_cell *parent, const uint32_t i[3]);

unsigned cg_oct_lattice_corners(const cg_octree *o, const uint32_t i[3], cg_oct_cell cell[8], unsigned corner[8]) {
    uint32_t full = 1u << o->depth;
    unsigned n = 0;
    for (unsigned oct = 0; oct < 8; oct++) {
        uint32_t q[3];
        int ok = 1;
        for (int c = 0; c < 3; c++) {
            uint32_t side = (oct >> (2 - c)) & 1;
            if (side ? i[c] >= full : i[c] == 0) ok = 0;
            q[c] = side ? i[c] : i[c] - 1;
        }
        cg_oct_cell c;
        if (!ok || !cg_octree_find(o, o->depth, q, &c)) continue;
        uint32_t s = 1u << (o->depth - c.level);
        unsigned k = 0;
        for (int a = 0; a < 3 && ok; a++) {
            uint32_t lo = c.xyz[a] * s;
            if (i[a] == lo) continue;
            if (i[a] == lo + s) k |= 4u >> a;
            else ok = 0;
        }
        if (ok) cell[n] = c, corner[n++] = k;
    }
    return n;
}

static float lattice_from_tree(void *ctx, const cg_octree *o, const cg_oct_cell *parent, const uint32_t i[3]) {
    (void)ctx;
    cg_oct_cell cell[8];
    unsigned corner[8], n = cg_oct_lattice_corners(o, i, cell, corner);
    for (unsigned q = 0; q < n; q++)
        if (cell[q].level > parent->level) return o->val[8 * (size_t)cell[q].node + corner[q]];
    double u[3] = {i[0], i[1], i[2]};
    return (float)cell_sample(o, parent, u);
}

static float lattice_from_source(void *ctx, const cg_octree *o, const cg_oct_cell *parent, const uint32_t i[3]) {
    (void)o, (void)parent;
    oct_build *b = ctx;
    return src_value(b, &b->task[0], i);
}

static cg_result split_leaf(oct_pool *p, cg_octree *o, const cg_oct_cell *c, lattice_fn fn, void *ctx) {
    uint32_t first = pool_add8(p);
    if (!first) return CG_ERR_NOMEM;
    o->child = p->child, o->val = p->val, o->nnodes = p->n, o->cap = p->cap;
    uint32_t s = 1u << (o->depth - c->level - 1);
    for (unsigned ch = 0; ch < 8; ch++)
        for (unsigned k = 0; k < 8; k++) {
            uint32_t i[3];
            for (int a = 0; a < 3; a++)
                i[a] = c->xyz[a] * 2 * s + (((ch >> (2 - a)) & 1) + ((k >> (2 - a)) & 1)) * s;
            p->val[8 * (size_t)(first + ch) + k] = fn(ctx, o, c, i);
        }
    o->child[c->node] = first;
    return CG_OK;
}

static cg_result balance_with(cg_octree *o, lattice_fn fn, void *ctx, cg_error *err) {
    cg_oct_cell *q;
    uint32_t n;
    if (cg_octree_leaves(o, &q, &n, err)) return err->code;
    uint64_t cap = n; /* what cg_octree_leaves allocated */
    oct_pool p; /* aliases o's arrays while splitting (split_leaf keeps o in step) */
    tree_to_pool(o, &p);
    o->child = p.child, o->val = p.val, o->nnodes = p.n, o->cap = p.cap;
    cg_result r = CG_OK;
    while (n && r == CG_OK) {
        cg_oct_cell c = q[--n];
        if (o->child[c.node]) continue; /* split since it was queued */
        for (int d = 0; d < 6 && r == CG_OK; d++) {
            cg_oct_cell nb;
            if (!cg_octree_neighbor(o, &c, d, &nb) || o->child[nb.node] || nb.level + 1 >= c.level) continue;
            if ((r = split_leaf(&p, o, &nb, fn, ctx)) != CG_OK) break;
            if (n + 9 > cap) {
                cg_oct_cell *g = realloc(q, (size_t)(cap * 2 + 9) * sizeof *g);
                if (!g) { r = CG_ERR_NOMEM; break; }
                q = g, cap = cap * 2 + 9;
            }
            for (unsigned ch = 0; ch < 8; ch++)
                q[n++] = (cg_oct_cell){o->child[nb.node] + ch, nb.level + 1,
                                       {2 * nb.xyz[0] + ((ch >> 2) & 1), 2 * nb.xyz[1] + ((ch >> 1) & 1),
                                        2 * nb.xyz[2] + (ch & 1)}};
            q[n++] = c; /* look at c again: the new neighbour may still be too coarse */
            break;
        }
    }
    free(q);
    o->child = p.child, o->val = p.val, o->nnodes = p.n, o->cap = p.cap;
    if (r != CG_OK) return cg_error_set(err, CG_ERR_NOMEM, "out of memory balancing an octree");
    return CG_OK;
}

cg_result cg_octree_balance(cg_octree *o, cg_error *err) {
    if (!o->nnodes) return CG_OK;
    return balance_with(o, lattice_from_tree, NULL, err);
}

/* ---- simplification ------------------------------------------------------- */

typedef struct oct_simplify {
    cg_octree *o;
    float *e;       /* accumulated error per node */
    double tol;
    int keep_balance;
} oct_simplify;

/* Would making c a leaf leave a face neighbour's children that are not
 * leaves against it? */
static int collapse_unbalances(const cg_octree *o, const cg_oct_cell *c) {
    for (int d = 0; d < 6; d++) {
        cg_oct_cell nb;
        if (!cg_octree_neighbor(o, c, d, &nb) || nb.level != c->level || !o->child[nb.node]) continue;
        int a = d >> 1;
        unsigned facing = (d & 1) ? 0 : 1; /* the neighbour's children on the shared face */
        for (unsigned ch = 0; ch < 8; ch++)
            if (((ch >> (2 - a)) & 1) == facing && o->child[o->child[nb.node] + ch]) return 1;
    }
    return 0;
}

static void simplify_rec(oct_simplify *S, const cg_oct_cell *c) {
    cg_octree *o = S->o;
    uint32_t first = o->child[c->node];
    if (!first) return;
    int leaves = 1;
    for (unsigned ch = 0; ch < 8; ch++) {
        cg_oct_cell k = {first + ch, c->level + 1,
                         {2 * c->xyz[0] + ((ch >> 2) & 1), 2 * c->xyz[1] + ((ch >> 1) & 1), 2 * c->xyz[2] + (ch & 1)}};
        simplify_rec(S, &k);
        if (o->child[first + ch]) leaves = 0;
    }
    if (!leaves || c->level == 0) return;
    const float *pv = o->val + 8 * (size_t)c->node;
    unsigned inside = 0;
    for (unsigned k = 0; k < 8; k++)
        if (pv[k] < o->iso) inside |= 1u << k;
    if (!cg_oct_simple_sheet(inside)) return;
    double cv[8], worst = 0, emax = 0, near = INFINITY;
    int side = -1, one_side = 1;
    for (unsigned k = 0; k < 8; k++) cv[k] = pv[k], emax = fmax(emax, S->e[first + k]);
    for (unsigned a = 0; a < 3; a++)
        for (unsigned b = 0; b < 3; b++)
            for (unsigned d = 0; d < 3; d++) {
                unsigned ch = ((a == 2) << 2) | ((b == 2) << 1) | (d == 2);
                unsigned k = ((a - (a == 2)) << 2) | ((b - (b == 2)) << 1) | (d - (d == 2));
                double v = o->val[8 * (size_t)(first + ch) + k];
                double t = cg_vol_lerp3(cv, 0.5 * a, 0.5 * b, 0.5 * d);
                if ((v < o->iso) != (t < o->iso)) return;
                worst = fmax(worst, fabs(v - t));
                near = fmin(near, fabs(v - o->iso));
                if (side < 0) side = v < o->iso;
                else if (side != (v < o->iso)) one_side = 0;
            }
    /* away from the surface (every sample on one side) the bound grows to a
     * quarter of the distance: such a leaf is never contoured, its values
     * only need their sign and a fair distance */
    double allow = one_side ? fmax(S->tol, 0.25 * near) : S->tol;
    if (emax + worst > allow) return;
    if (S->keep_balance && collapse_unbalances(o, c)) return;
    o->child[c->node] = 0;
    S->e[c->node] = (float)(emax + worst);
}

/* Rebuild the pool breadth-first, dropping nodes no longer reachable. */
static cg_result compact(cg_octree *o, cg_error *err) {
    uint32_t *q = malloc((size_t)o->nnodes * sizeof *q);
    uint32_t *nc = malloc((size_t)o->nnodes * sizeof *nc);
    float *nv = malloc((size_t)o->nnodes * 8 * sizeof *nv);
    if (!q || !nc || !nv) {
        free(q), free(nc), free(nv);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory compacting an octree");
    }
    uint32_t head = 0, tail = 1;
    q[0] = 0;
    while (head < tail) {
        uint32_t old = q[head];
        memcpy(nv + 8 * (size_t)head, o->val + 8 * (size_t)old, 8 * sizeof(float));
        if (o->child[old]) {
            nc[head] = tail;
            for (uint32_t c = 0; c < 8; c++) q[tail++] = o->child[old] + c;
        } else {
            nc[head] = 0;
        }
        head++;
    }
    free(q), free(o->child), free(o->val);
    uint32_t *sc = realloc(nc, (size_t)tail * sizeof *sc);
    float *sv = realloc(nv, (size_t)tail * 8 * sizeof *sv);
    o->child = sc ? sc : nc, o->val = sv ? sv : nv;
    o->nnodes = o->cap = tail;
    return CG_OK;
}

static cg_result simplify(cg_octree *o, double tol, int keep_balance, cg_error *err) {
    float *e = calloc(o->nnodes, sizeof *e);
    if (!e) return cg_error_set(err, CG_ERR_NOMEM, "out of memory simplifying an octree");
    oct_simplify S = {o, e, tol, keep_balance};
    cg_oct_cell root = {0, 0, {0, 0, 0}};
    simplify_rec(&S, &root);
    free(e);
    return compact(o, err);
}

/* ---- builders ------------------------------------------------------------- */

static cg_result check_options(const cg_octree_options *opt, cg_error *err) {
    if (!opt || opt->depth < 3 || opt->depth > CG_OCT_MAX_DEPTH)
        return cg_error_set(err, CG_ERR_INVALID, "octree depth must be 3 to %d", CG_OCT_MAX_DEPTH);
    if (!isfinite(opt->error) || !isfinite(opt->iso))
        return cg_error_set(err, CG_ERR_INVALID, "octree error and iso must be finite");
    return CG_OK;
}

/* The root cube around [lo, hi] with the surface 2 finest cells inside. */
static int root_cube(const double lo[3], const double hi[3], uint32_t depth, double origin[3], double *size) {
    double ext = 0;
    for (int c = 0; c < 3; c++) {
        if (!isfinite(lo[c]) || !isfinite(hi[c]) || lo[c] > hi[c]) return 0;
        ext = fmax(ext, hi[c] - lo[c]);
    }
    if (!(ext > 0)) ext = fmax(1e-6, 1e-6 * fabs(lo[0]));
    double n = (double)(1u << depth);
    *size = ext * n / (n - 4);
    for (int c = 0; c < 3; c++) origin[c] = 0.5 * (lo[c] + hi[c]) - 0.5 * *size;
    return 1;
}

/* Everything after the refinement: balance (from the source), simplify,
 * compact. */
static cg_result finish_build(oct_build *b, const cg_octree_options *opt, cg_octree *o, cg_error *err) {
    cg_result r;
    if (opt->balance && (r = balance_with(o, lattice_from_source, b, err)) != CG_OK) return r;
    if (opt->error >= 0) {
        double tol = (opt->error > 0 ? opt->error : 0.25) * cg_octree_cell(o);
        return simplify(o, tol, opt->balance, err);
    }
    return compact(o, err);
}

static void setup(oct_build *b, const cg_octree_options *opt, cg_octree *o, const double origin[3], double size) {
    cg_octree_free(o);
    o->depth = opt->depth, o->size = size, o->iso = opt->iso;
    memcpy(o->origin, origin, sizeof o->origin);
    b->depth = opt->depth, b->h = size / (double)(1u << opt->depth), b->iso = opt->iso;
    memcpy(b->origin, origin, sizeof b->origin);
    o->background = (float)(3 * b->h);
}

cg_result cg_octree_from_fn(cg_oct_fn f, void *user, double lipschitz, const double lo[3], const double hi[3],
                            const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    cg_result r = check_options(opt, err);
    if (r) return r;
    double origin[3], size;
    if (!f || !(lipschitz > 0) || !root_cube(lo, hi, opt->depth, origin, &size))
        return cg_error_set(err, CG_ERR_INVALID, "octree of a field: needs a function, a Lipschitz bound > 0 and a finite box");
    oct_build *b = calloc(1, sizeof *b);
    if (!b) return cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    setup(b, opt, out, origin, size);
    out->grid_class = CG_VOL_LEVEL_SET;
    b->kind = SRC_FN, b->f = f, b->user = user, b->lipschitz = lipschitz;
    r = build_tree(b, opt->threads ? opt->threads : 2, out, err);
    if (r == CG_OK) r = finish_build(b, opt, out, err);
    free(b);
    if (r) cg_octree_free(out);
    return r;
}

static double sdf_fn(void *user, const double p[3]) { return cg_sdf_eval(user, p); }

cg_result cg_octree_from_sdf(const cg_sdf *s, const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    cg_result r = cg_sdf_check(s, err);
    if (r) return r;
    double lo[3], hi[3];
    if (!cg_sdf_bounds(s, lo, hi)) return cg_error_set(err, CG_ERR_INVALID, "the expression is unbounded");
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2])
        return cg_error_set(err, CG_ERR_INVALID, "the expression's interior is empty");
    double L = cg_sdf_node_exactness(s, -1) == CG_SDF_APPROX ? 2.0 : 1.0;
    return cg_octree_from_fn(sdf_fn, (void *)s, L, lo, hi, opt, out, err);
}

/* Volume-backed builds: lattice point i is voxel vlo + i * scale. */
static cg_result build_from_volume(oct_build *b, const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    cg_result r = build_tree(b, opt->threads ? opt->threads : 2, out, err);
    if (r == CG_OK) r = finish_build(b, opt, out, err);
    return r;
}

cg_result cg_octree_from_volume(const cg_volume *v, const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    cg_result r = check_options(opt, err);
    if (r) return r;
    cg_volume_stats st;
    cg_volume_stats_compute(v, &st);
    if (!st.active_voxels) return cg_error_set(err, CG_ERR_INVALID, "the volume has no active voxel");
    int64_t n = 0;
    for (int c = 0; c < 3; c++) n = n > st.active_max[c] - st.active_min[c] + 5 ? n : st.active_max[c] - st.active_min[c] + 5;
    int64_t full = (int64_t)1 << opt->depth, scale = 1;
    while (full * scale < n) scale *= 2;
    if (full * scale > ((int64_t)1 << 30))
        return cg_error_set(err, CG_ERR_INVALID, "the volume is too large for an octree of depth %u", opt->depth);
    oct_build *b = calloc(1, sizeof *b);
    uint32_t *leaves = malloc((size_t)v->nleaves * sizeof *leaves + 4);
    if (!b || !leaves) {
        free(b), free(leaves);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    }
    double origin[3];
    b->kind = SRC_VOLUME, b->vol = v, b->scale = (int32_t)scale, b->prim_leaf = leaves;
    for (int c = 0; c < 3; c++) {
        int64_t mid = ((int64_t)st.active_min[c] + st.active_max[c]) / 2;
        b->vlo[c] = (int32_t)(mid - full * scale / 2);
        origin[c] = v->origin[c] + v->voxel * (double)b->vlo[c];
    }
    setup(b, opt, out, origin, v->voxel * (double)(full * scale));
    out->grid_class = v->grid_class, out->background = v->background;
    for (uint32_t i = 0; i < v->nleaves; i++)
        if (cg_vol_leaf_count_active(v->leaves[i])) leaves[b->nprim++] = i;
    r = build_from_volume(b, opt, out, err);
    free(leaves), free(b);
    if (r) cg_octree_free(out);
    return r;
}

cg_result cg_octree_from_dense(const cg_dense *d, double voxel, const double origin[3], cg_vol_class cls,
                               float background, const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    if (!(voxel > 0) || !isfinite(voxel)) return cg_error_set(err, CG_ERR_INVALID, "voxel size must be positive");
    cg_volume v;
    cg_volume_init(&v, voxel, background, cls);
    memcpy(v.origin, origin, sizeof v.origin);
    cg_result r = cg_volume_from_dense(&v, d, 0.0f, err);
    if (r == CG_OK) r = cg_octree_from_volume(&v, opt, out, err);
    cg_volume_free(&v);
    return r;
}

cg_result cg_octree_from_mesh(const cg_mesh *m, const cg_octree_options *opt, cg_octree *out, cg_error *err) {
    cg_result r = check_options(opt, err);
    if (r) return r;
    /* triangles (polygons fanned), boxes and the mesh box */
    uint64_t nt = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = m->offsets ? m->offsets[f + 1] - m->offsets[f] : 3;
        if (k >= 3) nt += k - 2;
    }
    if (nt > UINT32_MAX) return cg_error_set(err, CG_ERR_UNSUPPORTED, "more than 2^32 - 1 triangles");
    float *tri = malloc(nt * 9 * sizeof *tri + 4), *box = malloc(nt * 6 * sizeof *box + 4);
    if (!tri || !box) {
        free(tri), free(box);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint32_t n = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t s = m->offsets ? m->offsets[f] : 3 * f, k = m->offsets ? m->offsets[f + 1] - s : 3;
        for (uint32_t j = 1; j + 1 < k; j++) {
            uint32_t id[3] = {m->corners[s], m->corners[s + j], m->corners[s + j + 1]};
            int ok = 1;
            for (int q = 0; q < 3 && ok; q++) {
                if (id[q] >= m->nv) { ok = 0; break; }
                for (int c = 0; c < 3; c++)
                    if (!isfinite(m->pos[3 * (size_t)id[q] + c])) ok = 0;
            }
            if (!ok) continue;
            float *t = tri + 9 * (size_t)n, *b = box + 6 * (size_t)n;
            for (int c = 0; c < 3; c++) b[c] = INFINITY, b[3 + c] = -INFINITY;
            for (int q = 0; q < 3; q++)
                for (int c = 0; c < 3; c++) {
                    float x = m->pos[3 * (size_t)id[q] + c];
                    t[3 * q + c] = x;
                    b[c] = fminf(b[c], x), b[3 + c] = fmaxf(b[3 + c], x);
                    lo[c] = fmin(lo[c], x), hi[c] = fmax(hi[c], x);
                }
            n++;
        }
    }
    if (!n) {
        free(tri), free(box);
        return cg_error_set(err, CG_ERR_INVALID, "the mesh has no usable triangle");
    }
    double origin[3], size;
    root_cube(lo, hi, opt->depth, origin, &size);
    oct_build *b = calloc(1, sizeof *b);
    if (!b) {
        free(tri), free(box);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory building an octree");
    }
    setup(b, opt, out, origin, size);
    /* the distances: a band at the finest cell, lattice point i = voxel i */
    cg_sdf_mesh_options so;
    memset(&so, 0, sizeof so);
    so.voxel = b->h;
    memcpy(so.origin, origin, sizeof so.origin);
    so.threads = opt->threads;
    so.max_memory = opt->max_memory;
    cg_volume sdf;
    cg_volume_init(&sdf, b->h, 0, CG_VOL_LEVEL_SET);
    r = cg_sdf_from_mesh(m, &so, &sdf, NULL, err);
    if (r == CG_OK) {
        out->grid_class = CG_VOL_LEVEL_SET, out->background = sdf.background;
        b->kind = SRC_MESH, b->vol = &sdf, b->scale = 1, b->tri = tri, b->tribox = box, b->nprim = n;
        r = build_from_volume(b, opt, out, err);
    }
    cg_volume_free(&sdf);
    free(tri), free(box), free(b);
    if (r) cg_octree_free(out);
    return r;
}

/* ---- ray ------------------------------------------------------------------ */

typedef struct ray_ctx {
    const cg_octree *o;
    double org[3], dir[3], inv[3], tmax;
    cg_oct_hit *hit;
} ray_ctx;

/* Slab test of the cell against the ray: entry and exit t. */
static int ray_box(const ray_ctx *R, const cg_oct_cell *c, double *t0, double *t1) {
    double h = cg_octree_cell(R->o) * (double)(1u << (R->o->depth - c->level)), a = 0, b = R->tmax;
    for (int k = 0; k < 3; k++) {
        double lo = R->o->origin[k] + h * c->xyz[k], hi = lo + h;
        if (R->dir[k] == 0) {
            if (R->org[k] < lo || R->org[k] > hi) return 0;
            continue;
        }
        double u = (lo - R->org[k]) * R->inv[k], v = (hi - R->org[k]) * R->inv[k];
        if (u > v) { double w = u; u = v; v = w; }
        a = fmax(a, u), b = fmin(b, v);
    }
    *t0 = a, *t1 = b;
    return a <= b;
}

static double ray_field(const ray_ctx *R, const cg_oct_cell *c, double t) {
    double p[3], u[3];
    for (int k = 0; k < 3; k++) p[k] = R->org[k] + t * R->dir[k];
    to_lattice(R->o, p, u);
    return cell_sample(R->o, c, u) - R->o->iso;
}

static int ray_rec(ray_ctx *R, const cg_oct_cell *c) {
    double t0, t1;
    if (!ray_box(R, c, &t0, &t1)) return 0;
    const cg_octree *o = R->o;
    uint32_t first = o->child[c->node];
    if (!first) {
        const float *v = o->val + 8 * (size_t)c->node;
        if (!straddles(v, o->iso)) return 0;
        double a = t0, fa = ray_field(R, c, a);
        for (int s = 1; s <= 16; s++) {
            double b = t0 + (t1 - t0) * s / 16.0, fb = ray_field(R, c, b);
            if ((fa < 0) != (fb < 0)) {
                for (int it = 0; it < 48; it++) {
                    double m = 0.5 * (a + b), fm = ray_field(R, c, m);
                    if ((fm < 0) == (fa < 0)) a = m, fa = fm;
                    else b = m;
                }
                R->hit->t = 0.5 * (a + b);
                for (int k = 0; k < 3; k++) R->hit->p[k] = R->org[k] + R->hit->t * R->dir[k];
                R->hit->leaf = *c;
                return 1;
            }
            a = b, fa = fb;
        }
        return 0;
    }
    cg_oct_cell kids[8];
    double te[8];
    int nk = 0;
    for (unsigned ch = 0; ch < 8; ch++) {
        cg_oct_cell k = {first + ch, c->level + 1,
                         {2 * c->xyz[0] + ((ch >> 2) & 1), 2 * c->xyz[1] + ((ch >> 1) & 1), 2 * c->xyz[2] + (ch & 1)}};
        double a, b;
        if (!ray_box(R, &k, &a, &b)) continue;
        int at = nk++;
        while (at > 0 && te[at - 1] > a) kids[at] = kids[at - 1], te[at] = te[at - 1], at--;
        kids[at] = k, te[at] = a;
    }
    for (int i = 0; i < nk; i++)
        if (ray_rec(R, &kids[i])) return 1;
    return 0;
}

int cg_octree_ray(const cg_octree *o, const double origin[3], const double dir[3], double tmax, cg_oct_hit *hit) {
    if (!o->nnodes || !(tmax >= 0)) return 0;
    ray_ctx R = {.o = o, .tmax = tmax, .hit = hit};
    for (int k = 0; k < 3; k++) {
        R.org[k] = origin[k], R.dir[k] = dir[k];
        R.inv[k] = dir[k] != 0 ? 1.0 / dir[k] : 0;
        if (!isfinite(origin[k]) || !isfinite(dir[k])) return 0;
    }
    if (dir[0] == 0 && dir[1] == 0 && dir[2] == 0) return 0;
    cg_oct_cell root = {0, 0, {0, 0, 0}};
    return ray_rec(&R, &root);
}

/* ---- conversions ---------------------------------------------------------- */

cg_result cg_octree_to_volume(const cg_octree *o, double band, cg_volume *out, cg_error *err) {
    if (!o->nnodes) return cg_error_set(err, CG_ERR_INVALID, "empty octree");
    double h = cg_octree_cell(o);
    int ls = o->grid_class == CG_VOL_LEVEL_SET;
    if (!(band > 0)) band = ls ? 3 * h : 0;
    float bg = ls ? (float)band : o->background;
    cg_volume_init(out, h, bg, o->grid_class);
    memcpy(out->origin, o->origin, sizeof out->origin);
    cg_oct_cell *cells;
    uint32_t n;
    cg_result r = cg_octree_leaves(o, &cells, &n, err);
    if (r) return r;
    for (uint32_t i = 0; i < n && r == CG_OK; i++) {
        const float *v = o->val + 8 * (size_t)cells[i].node;
        float mn = v[0], mx = v[0];
        for (int k = 1; k < 8; k++) mn = fminf(mn, v[k]), mx = fmaxf(mx, v[k]);
        if (band > 0 ? (mn > o->iso + band || mx < o->iso - band) : !straddles(v, o->iso)) continue;
        uint32_t s = 1u << (o->depth - cells[i].level);
        for (uint32_t x = 0; x <= s && r == CG_OK; x++)
            for (uint32_t y = 0; y <= s && r == CG_OK; y++)
                for (uint32_t z = 0; z <= s; z++) {
                    double u[3] = {(double)(cells[i].xyz[0] * s + x), (double)(cells[i].xyz[1] * s + y),
                                   (double)(cells[i].xyz[2] * s + z)};
                    double val = cell_sample(o, &cells[i], u);
                    if (band > 0 && fabs(val - o->iso) > band) continue;
                    if (cg_volume_set(out, (int32_t)u[0], (int32_t)u[1], (int32_t)u[2], (float)val, 1)) {
                        r = cg_error_set(err, CG_ERR_NOMEM, "out of memory making a volume from an octree");
                        break;
                    }
                }
    }
    if (r == CG_OK && ls) {
        cg_volume_signed_flood_fill(out);
        /* 8^3 blocks wholly inside a leaf that is wholly inside, where no
         * leaf was made, are inside tiles (the flood fill does not reach
         * nodes with no leaf) */
        for (uint32_t i = 0; i < n && r == CG_OK; i++) {
            const float *v = o->val + 8 * (size_t)cells[i].node;
            float mx = v[0];
            for (int k = 1; k < 8; k++) mx = fmaxf(mx, v[k]);
            uint32_t s = 1u << (o->depth - cells[i].level);
            if (!(mx < o->iso - band) || s < 8) continue;
            for (uint32_t x = 0; x < s; x += 8)
                for (uint32_t y = 0; y < s; y += 8)
                    for (uint32_t z = 0; z < s; z += 8) {
                        int32_t I = (int32_t)(cells[i].xyz[0] * s + x), J = (int32_t)(cells[i].xyz[1] * s + y),
                                K = (int32_t)(cells[i].xyz[2] * s + z);
                        if (cg_volume_find_leaf(out, I, J, K)) continue;
                        if (cg_volume_set_tile(out, I, J, K, -bg)) {
                            r = cg_error_set(err, CG_ERR_NOMEM, "out of memory making a volume from an octree");
                            break;
                        }
                    }
        }
    }
    free(cells);
    if (r) cg_volume_free(out);
    return r;
}

cg_result cg_octree_to_dense(const cg_octree *o, cg_dense *out, cg_error *err) {
    memset(out, 0, sizeof *out);
    if (!o->nnodes) return cg_error_set(err, CG_ERR_INVALID, "empty octree");
    uint64_t side = ((uint64_t)1 << o->depth) + 1;
    if (side * side * side > ((uint64_t)1 << 28))
        return cg_error_set(err, CG_ERR_INVALID, "a dense block of depth %u would have %llu values (limit 2^28)", o->depth,
                            (unsigned long long)(side * side * side));
    out->v = malloc(side * side * side * sizeof(float));
    if (!out->v) return cg_error_set(err, CG_ERR_NOMEM, "out of memory making a dense block");
    for (int c = 0; c < 3; c++) out->dims[c] = (uint32_t)side, out->lo[c] = 0;
    cg_oct_cell *cells;
    uint32_t n;
    cg_result r = cg_octree_leaves(o, &cells, &n, err);
    if (r) {
        cg_dense_free(out);
        return r;
    }
    for (uint32_t i = 0; i < n; i++) {
        uint32_t s = 1u << (o->depth - cells[i].level);
        for (uint32_t x = 0; x <= s; x++)
            for (uint32_t y = 0; y <= s; y++)
                for (uint32_t z = 0; z <= s; z++) {
                    uint64_t X = cells[i].xyz[0] * s + x, Y = cells[i].xyz[1] * s + y, Z = cells[i].xyz[2] * s + z;
                    double u[3] = {(double)X, (double)Y, (double)Z};
                    out->v[(X * side + Y) * side + Z] = (float)cell_sample(o, &cells[i], u);
                }
    }
    free(cells);
    return CG_OK;
}
