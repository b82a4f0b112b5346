/* cg_contour.c - cg_volume_contour: the blocks to visit, the cell tables,
 * the face rule and cell loops, the loop triangulation, and the optional
 * simplification.  The methods are contour_mc.c and contour_dc.c; the
 * rules are stated in cg_contour.h. */
#include "contour_internal.h"
#include "cg_parallel.h"
#include "cg_report.h"
#include "cg_simplify_within.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- tables ------------------------------------------------------------- */

static int edge_id(unsigned c, unsigned axis) {
    unsigned x[3] = {c & 1u, (c >> 1) & 1u, (c >> 2) & 1u};
    unsigned o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
    return (int)(4 * axis + x[o1] + 2 * x[o2]);
}

static void tables_fill(contour_tables *t) {
    memset(t, 0, sizeof *t);
    for (unsigned c = 0; c < 8; c++)
        for (unsigned a = 0; a < 3; a++) {
            if (c & (1u << a)) continue;
            int e = edge_id(c, a);
            t->edge_corner[e][0] = (uint8_t)c;
            t->edge_corner[e][1] = (uint8_t)(c | (1u << a));
            t->edge_axis[e] = (uint8_t)a;
        }
    static const uint8_t ccw[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (unsigned a = 0; a < 3; a++)
        for (unsigned s = 0; s < 2; s++) {
            unsigned f = 2 * a + s, b = (a + 1) % 3, cc = (a + 2) % 3;
            for (unsigned k = 0; k < 4; k++) {
                unsigned q = s ? k : (4 - k) & 3; /* the low face runs the other way round */
                unsigned c = (s << a) | ((unsigned)ccw[q][0] << b) | ((unsigned)ccw[q][1] << cc);
                t->face_corner[f][k] = (uint8_t)c;
            }
            for (unsigned k = 0; k < 4; k++) {
                unsigned c0 = t->face_corner[f][k], c1 = t->face_corner[f][(k + 1) & 3];
                unsigned diff = c0 ^ c1, ax = diff == 1 ? 0 : diff == 2 ? 1 : 2;
                t->face_edge[f][k] = (uint8_t)edge_id(c0 & c1, ax);
            }
        }
    memset(t->common_face, -1, sizeof t->common_face);
    for (int f = 0; f < 6; f++)
        for (int k = 0; k < 4; k++)
            for (int l = 0; l < 4; l++)
                if (k != l) t->common_face[t->face_edge[f][k]][t->face_edge[f][l]] = (int8_t)f;
}

/* ---- the face rule and the loops of a cell ------------------------------ */

/* The loops of cube (inside corners) with ambiguous face f joined when
 * bit f of joined is set. */
static void loops_from_decisions(const contour_tables *t, unsigned inside, unsigned joined, contour_loops *L) {
    memset(L->loop_of, -1, sizeof L->loop_of);
    memset(L->next, -1, sizeof L->next);
    L->amb = 0;
    L->n = 0;
    for (int f = 0; f < 6; f++) {
        const uint8_t *fc = t->face_corner[f];
        int io[2], oi[2], nio = 0, noi = 0;
        for (int k = 0; k < 4; k++) {
            unsigned ia = (inside >> fc[k]) & 1u, ib = (inside >> fc[(k + 1) & 3]) & 1u;
            if (ia && !ib) io[nio++] = k;
            else if (!ia && ib) oi[noi++] = k;
        }
        if (nio == 0) continue;
        if (nio == 1) {
            L->next[t->face_edge[f][io[0]]] = (int8_t)t->face_edge[f][oi[0]];
            continue;
        }
        L->amb |= (uint8_t)(1u << f);
        for (int i = 0; i < 2; i++) {
            int k = io[i], partner = (joined >> f) & 1u ? (k + 1) & 3 : (k + 3) & 3;
            L->next[t->face_edge[f][k]] = (int8_t)t->face_edge[f][partner];
        }
    }
    int ne = 0;
    for (int e = 0; e < 12; e++) {
        if (L->next[e] < 0 || L->loop_of[e] >= 0) continue;
        L->start[L->n] = (uint8_t)ne;
        for (int x = e; L->loop_of[x] < 0; x = L->next[x]) {
            L->loop_of[x] = (int8_t)L->n;
            L->edge[ne++] = (uint8_t)x;
        }
        L->n++;
    }
    L->start[L->n] = (uint8_t)ne;
}

cg_result contour_tables_init(contour_tables *t, cg_error *err) {
    tables_fill(t);
    /* the ambiguous faces of each cube and their corner pairs */
    uint32_t total = 0;
    for (unsigned cube = 0; cube < 256; cube++) {
        t->amb[cube] = 0;
        for (int f = 0; f < 6; f++) {
            const uint8_t *fc = t->face_corner[f];
            unsigned b[4];
            for (int k = 0; k < 4; k++) b[k] = (cube >> fc[k]) & 1u;
            if (b[0] == b[2] && b[1] == b[3] && b[0] != b[1]) {
                t->amb[cube] |= (uint8_t)(1u << f);
                int k = b[0] ? 0 : 1; /* an inside corner */
                t->amb_in[cube][f][0] = fc[k], t->amb_in[cube][f][1] = fc[k + 2];
                t->amb_out[cube][f][0] = fc[k + 1], t->amb_out[cube][f][1] = fc[(k + 3) & 3];
            }
        }
        t->first[cube] = total;
        total += 1u << __builtin_popcount(t->amb[cube]);
    }
    t->pool = malloc((size_t)total * sizeof *t->pool);
    if (!t->pool) return cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory");
    for (unsigned cube = 0; cube < 256; cube++) {
        unsigned amb = t->amb[cube], n = 1u << __builtin_popcount(amb);
        for (unsigned sub = 0; sub < n; sub++) {
            /* spread the bits of sub over the ambiguous faces */
            unsigned joined = 0, bit = 0;
            for (int f = 0; f < 6; f++)
                if ((amb >> f) & 1u) joined |= ((sub >> bit++) & 1u) << f;
            contour_loops *L = &t->pool[t->first[cube] + sub];
            loops_from_decisions(t, cube, joined, L);
            /* which loops no allowed triangulation fits: a matter of the
             * ambiguous faces alone, so any positions tell */
            L->centre = 0;
            L->mc_tris = 0;
            for (int l = 0; l < L->n; l++) {
                int n = L->start[l + 1] - L->start[l];
                const uint8_t *E = L->edge + L->start[l];
                double P[12][3];
                uint16_t ok[12];
                uint8_t tri[10][3];
                contour_allowed_diagonals(t, L->amb, E, n, ok);
                for (int i = 0; i < n; i++)
                    P[i][0] = cos(2 * 3.14159265358979 * i / n), P[i][1] = sin(2 * 3.14159265358979 * i / n), P[i][2] = 0;
                if (contour_triangulate((const double(*)[3])P, n, ok, tri)) L->mc_tris += (uint8_t)(n - 2);
                else L->centre |= (uint8_t)(1u << l), L->mc_tris += (uint8_t)n;
            }
        }
    }
    return CG_OK;
}

void contour_tables_free(contour_tables *t) {
    free(t->pool);
    t->pool = NULL;
}

const contour_loops *contour_cell_loops(const contour_tables *t, const double d[8], unsigned inside) {
    unsigned amb = t->amb[inside], sub = 0, bit = 0;
    for (int f = 0; amb >> f; f++) {
        if (!((amb >> f) & 1u)) continue;
        /* the asymptotic decider: joined when |f(p) f(q)| > |f(r) f(s)| */
        double pin = d[t->amb_in[inside][f][0]] * d[t->amb_in[inside][f][1]];
        double pout = d[t->amb_out[inside][f][0]] * d[t->amb_out[inside][f][1]];
        sub |= (unsigned)(fabs(pin) > fabs(pout)) << bit++;
    }
    return &t->pool[t->first[inside] + sub];
}

/* ---- triangulation of a loop ------------------------------------------- */

void contour_allowed_diagonals(const contour_tables *t, unsigned amb, const uint8_t *E, int n, uint16_t *ok) {
    for (int i = 0; i < n; i++) ok[i] = 0;
    for (int i = 0; i < n; i++)
        for (int k = i + 1; k < n; k++) {
            int f = t->common_face[E[i]][E[k]];
            if (f >= 0 && ((amb >> f) & 1u)) continue;
            ok[i] |= (uint16_t)(1u << k);
            ok[k] |= (uint16_t)(1u << i);
        }
}

static double tri_area(const double *a, const double *b, const double *c) {
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
    return sqrt(x * x + y * y + z * z);
}

static int chord_ok(const uint16_t *ok, int n, int i, int j) {
    return j == i + 1 || (i == 0 && j == n - 1) || ((ok[i] >> j) & 1u);
}

static int emit_split(const uint8_t split[12][12], int i, int j, uint8_t (*tri)[3], int nt) {
    if (j - i < 2) return nt;
    int k = split[i][j];
    tri[nt][0] = (uint8_t)i;
    tri[nt][1] = (uint8_t)k;
    tri[nt][2] = (uint8_t)j;
    nt++;
    nt = emit_split(split, i, k, tri, nt);
    return emit_split(split, k, j, tri, nt);
}

int contour_triangulate(const double (*P)[3], int n, const uint16_t *ok, uint8_t (*tri)[3]) {
    if (n == 3) {
        tri[0][0] = 0, tri[0][1] = 1, tri[0][2] = 2;
        return 1;
    }
    if (n == 4) {
        int a = (ok[0] >> 2) & 1u, b = (ok[1] >> 3) & 1u;
        if (a && b) {
            double s02 = tri_area(P[0], P[1], P[2]) + tri_area(P[0], P[2], P[3]);
            double s13 = tri_area(P[1], P[2], P[3]) + tri_area(P[1], P[3], P[0]);
            if (s13 < s02) a = 0;
        }
        if (a) {
            tri[0][0] = 0, tri[0][1] = 1, tri[0][2] = 2;
            tri[1][0] = 0, tri[1][1] = 2, tri[1][2] = 3;
            return 2;
        }
        if (b) {
            tri[0][0] = 1, tri[0][1] = 2, tri[0][2] = 3;
            tri[1][0] = 1, tri[1][1] = 3, tri[1][2] = 0;
            return 2;
        }
        return 0;
    }
    /* Minimum-weight triangulation of a polygon (Gilbert 1979; Klincsek
     * 1980): best[i][j] over the sub-polygon i..j, for chords allowed. */
    double best[12][12];
    uint8_t split[12][12];
    for (int gap = 1; gap < n; gap++)
        for (int i = 0; i + gap < n; i++) {
            int j = i + gap;
            best[i][j] = gap == 1 ? 0 : HUGE_VAL;
            split[i][j] = 0;
            if (gap == 1 || !chord_ok(ok, n, i, j)) continue;
            for (int k = i + 1; k < j; k++) {
                if (!chord_ok(ok, n, i, k) || !chord_ok(ok, n, k, j)) continue;
                double c = best[i][k] + best[k][j];
                if (!(c < HUGE_VAL)) continue;
                c += tri_area(P[i], P[k], P[j]);
                if (c < best[i][j]) best[i][j] = c, split[i][j] = (uint8_t)k;
            }
        }
    if (!(best[0][n - 1] < HUGE_VAL)) return 0;
    return emit_split(split, 0, n - 1, tri, 0);
}

/* ---- the blocks --------------------------------------------------------- */

enum { CLS_OUT = 0, CLS_IN = 1, CLS_LEAF = 2 };

/* Classifies 8^3 blocks, caching the last node looked up. */
typedef struct block_cls {
    const cg_volume *v;
    double iso;
    const cg_vol_node *node;
    int32_t key[3];
    int valid;
} block_cls;

static int classify(block_cls *c, int32_t x, int32_t y, int32_t z) {
    int32_t k[3] = {cg_vol_floor64(x), cg_vol_floor64(y), cg_vol_floor64(z)};
    if (!c->valid || k[0] != c->key[0] || k[1] != c->key[1] || k[2] != c->key[2]) {
        c->node = cg_volume_find_node(c->v, x, y, z);
        memcpy(c->key, k, sizeof k);
        c->valid = 1;
    }
    if (!c->node) return c->v->background < c->iso ? CLS_IN : CLS_OUT;
    unsigned s = CG_VOL_OFFSET((x >> 3) & 7, (y >> 3) & 7, (z >> 3) & 7);
    if ((c->node->child[s >> 6] >> (s & 63)) & 1u) return CLS_LEAF;
    return c->node->tile[s] < c->iso ? CLS_IN : CLS_OUT;
}

/* 1 when some cell with its low corner in block (x, y, z) may be crossed:
 * a leaf among the 8 blocks its cells reach, or both classes. */
static int block_needed(block_cls *c, int32_t x, int32_t y, int32_t z) {
    int seen = 0;
    for (int d = 0; d < 8; d++) {
        int cls = classify(c, x + 8 * (d & 1), y + 8 * ((d >> 1) & 1), z + 8 * ((d >> 2) & 1));
        if (cls == CLS_LEAF) return 1;
        seen |= 1 << cls;
    }
    return seen == 3;
}

static uint32_t block_hash(int32_t x, int32_t y, int32_t z) {
    uint32_t h = (uint32_t)x * 73856093u ^ (uint32_t)y * 19349663u ^ (uint32_t)z * 83492791u;
    return h ^ (h >> 15);
}

uint32_t contour_block_find(const contour_blocks *b, int32_t x, int32_t y, int32_t z) {
    if (!b->hash_cap) return UINT32_MAX;
    uint32_t m = b->hash_cap - 1;
    for (uint32_t h = block_hash(x, y, z) & m;; h = (h + 1) & m) {
        uint32_t s = b->hash[h];
        if (!s) return UINT32_MAX;
        const int32_t *o = b->org[s - 1];
        if (o[0] == x && o[1] == y && o[2] == z) return s - 1;
    }
}

static int add_block(contour_blocks *b, int32_t x, int32_t y, int32_t z) {
    if (b->n == b->cap) {
        uint32_t cap = b->cap ? 2 * b->cap : 256;
        void *p = realloc(b->org, (size_t)cap * sizeof *b->org);
        if (!p) return 0;
        b->org = p;
        b->cap = cap;
    }
    b->org[b->n][0] = x, b->org[b->n][1] = y, b->org[b->n][2] = z;
    b->n++;
    return 1;
}

cg_result contour_find_blocks(const cg_volume *v, double iso, contour_blocks *b, cg_error *err) {
    memset(b, 0, sizeof *b);
    block_cls c = {v, iso, NULL, {0, 0, 0}, 0};
    for (uint32_t ni = 0; ni < v->nnodes; ni++) {
        const cg_vol_node *nd = v->nodes[ni];
        /* the node's own slots */
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            int32_t x = nd->origin[0] + 8 * (int32_t)(s >> 6), y = nd->origin[1] + 8 * (int32_t)((s >> 3) & 7),
                    z = nd->origin[2] + 8 * (int32_t)(s & 7);
            if (block_needed(&c, x, y, z) && !add_block(b, x, y, z)) goto nomem;
        }
        /* blocks just below it that lie in no node: taken by the first node
         * (in corner order) their cells reach */
        for (int32_t i = -1; i < 8; i++)
            for (int32_t j = -1; j < 8; j++)
                for (int32_t k = -1; k < 8; k++) {
                    if (i >= 0 && j >= 0 && k >= 0) continue;
                    int32_t x = nd->origin[0] + 8 * i, y = nd->origin[1] + 8 * j, z = nd->origin[2] + 8 * k;
                    if (cg_volume_find_node(v, x, y, z)) continue;
                    const cg_vol_node *first = NULL;
                    for (int d = 0; d < 8 && !first; d++)
                        first = cg_volume_find_node(v, x + 8 * (d & 1), y + 8 * ((d >> 1) & 1),
                                                    z + 8 * ((d >> 2) & 1));
                    if (first != nd) continue;
                    if (block_needed(&c, x, y, z) && !add_block(b, x, y, z)) goto nomem;
                }
    }
    uint32_t cap = 16;
    while (cap < 2 * b->n) cap *= 2;
    b->hash = calloc(cap, sizeof *b->hash);
    if (!b->hash) goto nomem;
    b->hash_cap = cap;
    for (uint32_t i = 0; i < b->n; i++) {
        uint32_t h = block_hash(b->org[i][0], b->org[i][1], b->org[i][2]) & (cap - 1);
        while (b->hash[h]) h = (h + 1) & (cap - 1);
        b->hash[h] = i + 1;
    }
    return CG_OK;
nomem:
    contour_blocks_free(b);
    return cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory listing blocks");
}

void contour_blocks_free(contour_blocks *b) {
    free(b->org);
    free(b->hash);
    memset(b, 0, sizeof *b);
}

/* ---- gathering values ---------------------------------------------------- */

void contour_gather(const cg_volume *v, cg_vol_acc *a, const int32_t org[3], int lo, int hi, float *g) {
    /* block by block: one leaf lookup for each 8^3 block the box meets */
    int side = hi - lo + 1;
    for (int bx = cg_vol_floor8(lo); bx <= hi; bx += 8)
        for (int by = cg_vol_floor8(lo); by <= hi; by += 8)
            for (int bz = cg_vol_floor8(lo); bz <= hi; bz += 8) {
                const cg_vol_leaf *leaf = cg_volume_find_leaf(v, org[0] + bx, org[1] + by, org[2] + bz);
                float fill = leaf ? 0.0f : cg_vol_acc_get(a, org[0] + bx, org[1] + by, org[2] + bz);
                int x0 = bx < lo ? lo : bx, x1 = bx + 7 > hi ? hi : bx + 7;
                int y0 = by < lo ? lo : by, y1 = by + 7 > hi ? hi : by + 7;
                int z0 = bz < lo ? lo : bz, z1 = bz + 7 > hi ? hi : bz + 7;
                for (int x = x0; x <= x1; x++)
                    for (int y = y0; y <= y1; y++) {
                        float *row = g + ((size_t)(x - lo) * side + (size_t)(y - lo)) * side - lo;
                        if (leaf) {
                            const float *src = leaf->v + CG_VOL_OFFSET(x - bx, y - by, 0) - bz;
                            for (int z = z0; z <= z1; z++) row[z] = src[z];
                        } else {
                            for (int z = z0; z <= z1; z++) row[z] = fill;
                        }
                    }
            }
}

void *contour_buf_grow(contour_buf *b, size_t k) {
    if (b->n + k > b->cap) {
        size_t cap = b->cap ? b->cap : 1024;
        while (cap < b->n + k) cap *= 2;
        void *p = realloc(b->p, cap * b->size);
        if (!p) return NULL;
        b->p = p;
        b->cap = cap;
    }
    void *r = b->p + b->n * b->size;
    b->n += k;
    return r;
}

void contour_progress(const contour_job *j, const char *step, size_t done, size_t n) {
    if (j->opt->progress && n) j->opt->progress(j->opt->progress_user, step, (double)done / (double)n);
}

/* ---- the entry point ----------------------------------------------------- */

/* Simplify within adaptivity * voxel; keep the result only when it is as
 * closed, manifold and oriented as the input. */
static cg_result simplify(const cg_volume *v, const cg_contour_options *o, cg_mesh *m, cg_contour_info *info,
                          cg_error *err) {
    cg_report before, after;
    cg_report_options ro = {0, 0, 0};
    cg_result r = cg_report_compute(m, &ro, &before, err);
    if (r != CG_OK) return r;
    double diag = 0;
    for (int c = 0; c < 3; c++) diag += (before.bbox_max[c] - before.bbox_min[c]) * (before.bbox_max[c] - before.bbox_min[c]);
    diag = sqrt(diag);
    cg_report_free(&before);
    if (!(diag > 0)) return CG_OK;
    cg_simplify_options so;
    memset(&so, 0, sizeof so);
    so.threads = o->threads;
    so.ratio = 1e-9; /* as far as the bound allows */
    cg_simplify_stats st;
    cg_simplify_within_stats ws;
    cg_mesh s;
    cg_mesh_init(&s);
    if (o->progress) o->progress(o->progress_user, "simplify", 0);
    r = cg_simplify_within(m, &s, &so, o->adaptivity * v->voxel / diag, &st, &ws, err);
    if (r != CG_OK) return r;
    r = cg_report_compute(&s, &ro, &after, err);
    if (r != CG_OK) {
        cg_mesh_free(&s);
        return r;
    }
    int keep = after.closed && after.manifold && after.oriented && after.volume * before.volume >= 0 &&
               after.triangles > 0 && !after.degenerate_faces;
    cg_report_free(&after);
    if (keep) {
        cg_mesh_move(m, &s);
        info->simplified = 1;
    }
    cg_mesh_free(&s);
    return CG_OK;
}

cg_result cg_volume_contour(const cg_volume *v, const cg_contour_options *opt, cg_mesh *out, cg_contour_info *info,
                            cg_error *err) {
    cg_contour_options o;
    cg_contour_info dummy;
    if (opt) o = *opt;
    else memset(&o, 0, sizeof o);
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    cg_mesh_free(out);
    cg_mesh_init(out);
    if (!v || !(v->voxel > 0) || !isfinite(v->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "contour: the volume's voxel size must be positive");
    if (!isfinite(o.iso)) return cg_error_set(err, CG_ERR_INVALID, "contour: iso must be finite");
    if (o.method != CG_CONTOUR_MC && o.method != CG_CONTOUR_DC)
        return cg_error_set(err, CG_ERR_INVALID, "contour: unknown method %d", (int)o.method);
    if (!(o.adaptivity >= 0) || !isfinite(o.adaptivity))
        return cg_error_set(err, CG_ERR_INVALID, "contour: adaptivity must be a non-negative number");
    if (o.threads <= 0) o.threads = 2;
    if (o.threads > CG_PARALLEL_MAX) o.threads = CG_PARALLEL_MAX;

    contour_tables t;
    cg_result r = contour_tables_init(&t, err);
    if (r != CG_OK) return r;
    contour_blocks b;
    if (o.progress) o.progress(o.progress_user, "blocks", 0);
    r = contour_find_blocks(v, o.iso, &b, err);
    if (r != CG_OK) {
        contour_tables_free(&t);
        return r;
    }
    contour_job j = {v, o.iso, (unsigned)o.threads, &t, &b, &o, info};
    info->blocks = b.n;
    info->cells = (uint64_t)b.n * 512u;
    info->closed = 1;
    r = o.method == CG_CONTOUR_DC ? contour_dc(&j, out, err) : contour_mc(&j, out, err);
    contour_blocks_free(&b);
    contour_tables_free(&t);
    if (r != CG_OK) {
        cg_mesh_free(out);
        return r;
    }
    info->triangles_before = out->nf;
    if (o.adaptivity > 0 && out->nf > 0) {
        r = simplify(v, &o, out, info, err);
        if (r != CG_OK) {
            cg_mesh_free(out);
            return r;
        }
    }
    info->vertices = out->nv;
    info->triangles = out->nf;
    return CG_OK;
}
