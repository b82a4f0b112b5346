/* contour_mc.c - marching cubes over the blocks of contour_find_blocks
 * (Lorensen and Cline, "Marching cubes", SIGGRAPH 1987), with the face
 * rule and loop triangulation of cg_contour.c; the guarantees are stated in
 * cg_contour.h.
 *
 * Two passes over the blocks, each split among the threads in block order,
 * writing straight into the output arrays:
 *   1. count: each block marks the crossed edges that start at a corner
 *      inside it (edge (p, axis) belongs to the block of p) in a 1536-bit
 *      mask (corner offset * 3 + axis) with per-word ranks, and counts the
 *      triangles and loop centres its cells make (the cell tables know
 *      both); serial prefix sums then give each block its first edge
 *      vertex, centre vertex (after all edge vertices) and triangle;
 *   2. write: each block writes its edge vertices' positions in mask
 *      order, and each crossed cell triangulates its loops, looking each
 *      edge's vertex up in the mask of the block that owns it (the block
 *      itself or one of the 7 above it): number = base + rank.
 * Every number depends on the blocks alone, so the output is the same for
 * any number of threads.  No allocation per cell or block.  Sign tests run
 * on bit rows: a z-row of 9 corners is 9 bits, and a row of 8 cells whose
 * 4 corner rows are all inside or all outside is skipped at once. */
#include "contour_internal.h"
#include "cg_parallel.h"

#include <stdlib.h>
#include <string.h>

#define G9(x, y, z) (((x) * 9 + (y)) * 9 + (z))

typedef struct mc_block {
    uint64_t mask[24];
    uint32_t rank[24];
    uint32_t base, nv;   /* first edge vertex, edge vertices */
    uint32_t cbase, nc;  /* first centre vertex, centres */
    uint64_t tbase, nt;  /* first triangle, triangles */
} mc_block;

typedef struct mc_ctx {
    const contour_job *j;
    mc_block *blk;
    float (*range)[2]; /* min, max of each leaf's values (v->leaves order) */
    cg_mesh *out;
    uint64_t surface_cells[CG_PARALLEL_MAX];
} mc_ctx;

static double edge_t(double d0, double d1) {
    double t = d0 / (d0 - d1);
    return t < 1e-3 ? 1e-3 : t > 1 - 1e-3 ? 1 - 1e-3 : t;
}

static unsigned popcount64(uint64_t x) { return (unsigned)__builtin_popcountll(x); }

/* The block's values into g and its inside bits into rows (bit z of row
 * x * 9 + y); 0 when every value is on one side. */
static int load(const contour_job *j, cg_vol_acc *a, const int32_t org[3], float *g, uint16_t *rows) {
    contour_gather(j->v, a, org, 0, 8, g);
    unsigned any = 0, all = 0x1ff;
    for (int r = 0; r < 81; r++) {
        unsigned bits = 0;
        for (int z = 0; z < 9; z++) bits |= (unsigned)((double)g[r * 9 + z] < j->iso) << z;
        rows[r] = (uint16_t)bits;
        any |= bits;
        all &= bits;
    }
    return any != 0 && all != 0x1ff;
}

/* Crossed cells of the row (x, y): bit z set when cell (x, y, z) is crossed. */
static unsigned crossed_cells(const uint16_t *rows, int x, int y) {
    unsigned r0 = rows[x * 9 + y], r1 = rows[(x + 1) * 9 + y], r2 = rows[x * 9 + y + 1], r3 = rows[(x + 1) * 9 + y + 1];
    unsigned a = r0 & r1 & r2 & r3, o = r0 | r1 | r2 | r3;
    unsigned all = a & (a >> 1), none = ~(o | (o >> 1));
    return ~(all | none) & 0xffu;
}

static unsigned cube_at(const uint16_t *rows, int x, int y, int z) {
    unsigned c = 0;
    for (int k = 0; k < 8; k++) c |= ((unsigned)(rows[(x + (k & 1)) * 9 + y + ((k >> 1) & 1)] >> (z + (k >> 2))) & 1u) << k;
    return c;
}

static void corner_values(const contour_job *j, const float *g, int x, int y, int z, double d[8]) {
    for (int k = 0; k < 8; k++) d[k] = (double)g[G9(x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2))] - j->iso;
}

/* Crossed edges starting at the corners of row (x, y), axis ax: bit z. */
static unsigned crossed_edges(const uint16_t *rows, int x, int y, int ax) {
    unsigned r = rows[x * 9 + y];
    unsigned o = ax == 0 ? rows[(x + 1) * 9 + y] : ax == 1 ? rows[x * 9 + y + 1] : r >> 1;
    return (r ^ o) & 0xffu;
}

static void pass_range(void *vctx, unsigned t, size_t begin, size_t end) {
    mc_ctx *c = vctx;
    (void)t;
    for (size_t i = begin; i < end; i++) {
        const float *x = c->j->v->leaves[i]->v;
        float lo = x[0], hi = x[0];
        for (int k = 1; k < CG_VOL_LEAF_VOXELS; k++) {
            lo = x[k] < lo ? x[k] : lo;
            hi = x[k] > hi ? x[k] : hi;
        }
        c->range[i][0] = lo, c->range[i][1] = hi;
    }
}

/* 1 when the values of the 8 blocks the block's cells reach (their leaves'
 * ranges, or tile values) are all on one side of iso: nothing to gather. */
static int block_uniform(const mc_ctx *c, cg_vol_acc *a, const int32_t org[3]) {
    const contour_job *j = c->j;
    int in = 0, out = 0;
    for (int d = 0; d < 8; d++) {
        int32_t x = org[0] + 8 * (d & 1), y = org[1] + 8 * ((d >> 1) & 1), z = org[2] + 8 * ((d >> 2) & 1);
        const cg_vol_leaf *l = cg_volume_find_leaf(j->v, x, y, z);
        double lo, hi;
        if (l) lo = c->range[l->index][0], hi = c->range[l->index][1];
        else lo = hi = cg_vol_acc_get(a, x, y, z);
        if (hi < j->iso) in = 1;
        else if (lo >= j->iso) out = 1;
        else return 0;
    }
    return !(in && out);
}

static void pass_count(void *vctx, unsigned t, size_t begin, size_t end) {
    mc_ctx *c = vctx;
    const contour_job *j = c->j;
    cg_vol_acc a;
    cg_vol_acc_init(&a, j->v);
    float g[729];
    uint16_t rows[81];
    for (size_t bi = begin; bi < end; bi++) {
        if (t == 0 && (bi & 255) == 0) contour_progress(j, "cells", (bi - begin) / 2, end - begin);
        mc_block *B = &c->blk[bi];
        memset(B, 0, sizeof *B);
        if (block_uniform(c, &a, j->b->org[bi]) || !load(j, &a, j->b->org[bi], g, rows)) continue;
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++) {
                for (int ax = 0; ax < 3; ax++) {
                    unsigned e = crossed_edges(rows, x, y, ax);
                    for (; e; e &= e - 1) {
                        unsigned bit = CG_VOL_OFFSET(x, y, __builtin_ctz(e)) * 3 + (unsigned)ax;
                        B->mask[bit >> 6] |= (uint64_t)1 << (bit & 63);
                    }
                }
                for (unsigned cells = crossed_cells(rows, x, y); cells; cells &= cells - 1) {
                    int z = __builtin_ctz(cells);
                    double d[8];
                    corner_values(j, g, x, y, z, d);
                    const contour_loops *L = contour_cell_loops(j->t, d, cube_at(rows, x, y, z));
                    B->nt += L->mc_tris;
                    B->nc += (uint32_t)popcount64(L->centre);
                    c->surface_cells[t]++;
                }
            }
        uint32_t r = 0;
        for (int w = 0; w < 24; w++) {
            B->rank[w] = r;
            r += popcount64(B->mask[w]);
        }
        B->nv = r;
    }
}

static uint32_t vertex_of(const mc_block *const nb[8], int x, int y, int z, int ax) {
    const mc_block *B = nb[(x >> 3) | ((y >> 3) << 1) | ((z >> 3) << 2)];
    unsigned bit = CG_VOL_OFFSET(x & 7, y & 7, z & 7) * 3 + (unsigned)ax;
    uint64_t below = B->mask[bit >> 6] & (((uint64_t)1 << (bit & 63)) - 1);
    return B->base + B->rank[bit >> 6] + popcount64(below);
}

static void pass_write(void *vctx, unsigned t, size_t begin, size_t end) {
    mc_ctx *c = vctx;
    const contour_job *j = c->j;
    const cg_volume *v = j->v;
    const contour_tables *tb = j->t;
    cg_vol_acc a;
    cg_vol_acc_init(&a, v);
    float g[729];
    uint16_t rows[81];
    for (size_t bi = begin; bi < end; bi++) {
        if (t == 0 && (bi & 255) == 0) contour_progress(j, "cells", (end - begin + bi - begin) / 2, end - begin);
        const mc_block *B = &c->blk[bi];
        if (!B->nv && !B->nt) continue;
        const int32_t *org = j->b->org[bi];
        load(j, &a, org, g, rows);
        /* edge vertices, in mask order */
        float *P = c->out->pos + 3 * (size_t)B->base;
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++) {
                unsigned e[3];
                for (int ax = 0; ax < 3; ax++) e[ax] = crossed_edges(rows, x, y, ax);
                unsigned any = e[0] | e[1] | e[2];
                for (; any; any &= any - 1) {
                    int z = __builtin_ctz(any);
                    for (int ax = 0; ax < 3; ax++) {
                        if (!((e[ax] >> z) & 1u)) continue;
                        int q = G9(x + (ax == 0), y + (ax == 1), z + (ax == 2));
                        double te = edge_t((double)g[G9(x, y, z)] - j->iso, (double)g[q] - j->iso);
                        int32_t ix[3] = {org[0] + x, org[1] + y, org[2] + z};
                        for (int k = 0; k < 3; k++)
                            *P++ = (float)(v->origin[k] + v->voxel * ((double)ix[k] + (k == ax ? te : 0.0)));
                    }
                }
            }
        if (!B->nt) continue;
        const mc_block *nb[8];
        for (int d = 0; d < 8; d++) {
            uint32_t k = contour_block_find(j->b, org[0] + 8 * (d & 1), org[1] + 8 * ((d >> 1) & 1),
                                            org[2] + 8 * ((d >> 2) & 1));
            nb[d] = k == UINT32_MAX ? NULL : &c->blk[k];
        }
        uint32_t *T = c->out->corners + 3 * B->tbase;
        uint32_t cid = B->cbase;
        float *C = c->out->pos + 3 * (size_t)B->cbase;
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++)
                for (unsigned cells = crossed_cells(rows, x, y); cells; cells &= cells - 1) {
                    int z = __builtin_ctz(cells);
                    double d[8];
                    corner_values(j, g, x, y, z, d);
                    const contour_loops *L = contour_cell_loops(tb, d, cube_at(rows, x, y, z));
                    for (int l = 0; l < L->n; l++) {
                        int n = L->start[l + 1] - L->start[l];
                        const uint8_t *E = L->edge + L->start[l];
                        uint32_t id[12];
                        double Q[12][3];
                        for (int i = 0; i < n; i++) {
                            int e = E[i], ax = tb->edge_axis[e], c0 = tb->edge_corner[e][0];
                            int cx = x + (c0 & 1), cy = y + ((c0 >> 1) & 1), cz = z + ((c0 >> 2) & 1);
                            id[i] = vertex_of(nb, cx, cy, cz, ax);
                            Q[i][0] = cx, Q[i][1] = cy, Q[i][2] = cz;
                            Q[i][ax] += edge_t(d[c0], d[tb->edge_corner[e][1]]);
                        }
                        if ((L->centre >> l) & 1u) {
                            /* a tube through ambiguous faces: fanned from its mean */
                            double m[3] = {0, 0, 0};
                            for (int i = 0; i < n; i++)
                                for (int k = 0; k < 3; k++) m[k] += Q[i][k] / n;
                            for (int k = 0; k < 3; k++)
                                *C++ = (float)(v->origin[k] + v->voxel * ((double)org[k] + m[k]));
                            for (int i = 0; i < n; i++, T += 3) /* reversed: normals toward increasing values */
                                T[0] = cid, T[1] = id[(i + 1) % n], T[2] = id[i];
                            cid++;
                            continue;
                        }
                        uint16_t ok[12];
                        uint8_t tri[10][3];
                        contour_allowed_diagonals(tb, L->amb, E, n, ok);
                        int nt = contour_triangulate((const double(*)[3])Q, n, ok, tri);
                        for (int i = 0; i < nt; i++, T += 3)
                            T[0] = id[tri[i][0]], T[1] = id[tri[i][2]], T[2] = id[tri[i][1]];
                    }
                }
    }
}

cg_result contour_mc(const contour_job *j, cg_mesh *out, cg_error *err) {
    cg_result r = CG_OK;
    mc_ctx *c = calloc(1, sizeof *c);
    if (!c) return cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory");
    c->j = j;
    c->out = out;
    unsigned nt = j->threads;
    if (j->b->n < 4 * (size_t)nt) nt = 1; /* a thread start costs more than a few blocks */
    c->blk = j->b->n ? malloc((size_t)j->b->n * sizeof *c->blk) : NULL;
    if (j->b->n && !c->blk) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    c->range = j->v->nleaves ? malloc((size_t)j->v->nleaves * sizeof *c->range) : NULL;
    if (j->v->nleaves && !c->range) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    cg_parallel_for(j->v->nleaves < 64 ? 1 : nt, j->v->nleaves, pass_range, c);
    cg_parallel_for(nt, j->b->n, pass_count, c);
    uint64_t nv = 0, nc = 0, ntri = 0;
    for (uint32_t i = 0; i < j->b->n; i++) {
        nv += c->blk[i].nv;
        nc += c->blk[i].nc;
        c->blk[i].tbase = ntri;
        ntri += c->blk[i].nt;
    }
    if (nv + nc >= UINT32_MAX || 3 * ntri >= UINT32_MAX) {
        r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^32 vertices or corners");
        goto done;
    }
    for (uint32_t i = 0, e = 0, m = (uint32_t)nv; i < j->b->n; i++) {
        c->blk[i].base = e;
        c->blk[i].cbase = m;
        e += c->blk[i].nv;
        m += c->blk[i].nc;
    }
    for (unsigned t = 0; t < nt; t++) j->info->surface_cells += c->surface_cells[t];
    j->info->extra_vertices = (uint32_t)nc;
    r = cg_mesh_alloc(out, (uint32_t)(nv + nc), 0, (uint32_t)ntri, (uint32_t)(3 * ntri), 0, err);
    if (r != CG_OK) goto done;
    cg_parallel_for(nt, j->b->n, pass_write, c);
done:
    free(c->range);
    free(c->blk);
    free(c);
    return r;
}
