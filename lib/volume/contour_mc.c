/* contour_mc.c - marching cubes over the blocks of contour_find_blocks
 * (Lorensen and Cline, "Marching cubes", SIGGRAPH 1987), with the face
 * rule and loop triangulation of cg_contour.c; the guarantees are stated in
 * cg_contour.h.
 *
 * Two passes over the blocks, each split among the threads in block order:
 *   1. vertices: each block makes the vertices of the crossed edges that
 *      start at a corner inside it (edge (p, axis) belongs to the block of
 *      p), records which in a 1536-bit mask (corner offset * 3 + axis) with
 *      per-word ranks, and writes their positions to its task's buffer;
 *      a serial prefix sum gives each block its first vertex number;
 *   2. triangles: each crossed cell traces its loops and looks each edge's
 *      vertex up in the mask of the block that owns it (the block itself or
 *      one of the 7 above it): number = base + rank.
 * Buffers are joined in task order, which is block order, so the output is
 * the same for any number of threads.  No allocation per cell or block. */
#include "contour_internal.h"
#include "cg_parallel.h"

#include <stdlib.h>
#include <string.h>

#define EXTRA_BIT 0x80000000u
#define G9(x, y, z) (((x) * 9 + (y)) * 9 + (z))

typedef struct mc_block {
    uint64_t mask[24];
    uint32_t rank[24];
    uint32_t base, nv;
} mc_block;

typedef struct mc_task {
    contour_buf pos; /* float[3] per vertex */
    contour_buf tri; /* uint32_t[3] per triangle */
    contour_buf extra; /* float[3] per centre vertex (numbered EXTRA_BIT | n until joined) */
    uint64_t surface_cells;
    int nomem;
} mc_task;

typedef struct mc_ctx {
    const contour_job *j;
    mc_block *blk;
    mc_task task[CG_PARALLEL_MAX];
} mc_ctx;

static const int stride9[3] = {81, 9, 1};

static double edge_t(double d0, double d1) {
    double t = d0 / (d0 - d1);
    return t < 1e-3 ? 1e-3 : t > 1 - 1e-3 ? 1 - 1e-3 : t;
}

/* The block's values into g and inside flags into in; 0 when every value
 * is on one side (no cell of the block is crossed). */
static int load(const contour_job *j, cg_vol_acc *a, const int32_t org[3], float *g, uint8_t *in) {
    contour_gather(j->v, a, org, 0, 8, g);
    int nin = 0;
    for (int i = 0; i < 729; i++) nin += in[i] = (double)g[i] < j->iso;
    return nin != 0 && nin != 729;
}

static void pass_vertices(void *vctx, unsigned t, size_t begin, size_t end) {
    mc_ctx *c = vctx;
    const contour_job *j = c->j;
    const cg_volume *v = j->v;
    mc_task *tk = &c->task[t];
    cg_vol_acc a;
    cg_vol_acc_init(&a, v);
    float g[729];
    uint8_t in[729];
    for (size_t bi = begin; bi < end && !tk->nomem; bi++) {
        if (t == 0 && (bi & 255) == 0) contour_progress(j, "vertices", bi - begin, end - begin);
        mc_block *B = &c->blk[bi];
        memset(B, 0, sizeof *B);
        const int32_t *org = j->b->org[bi];
        if (!load(j, &a, org, g, in)) continue;
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++)
                for (int z = 0; z < 8; z++) {
                    int p = G9(x, y, z);
                    unsigned off = CG_VOL_OFFSET(x, y, z);
                    for (int ax = 0; ax < 3; ax++) {
                        int q = p + stride9[ax];
                        if (in[p] == in[q]) continue;
                        unsigned bit = off * 3 + (unsigned)ax;
                        B->mask[bit >> 6] |= (uint64_t)1 << (bit & 63);
                        float *P = contour_buf_grow(&tk->pos, 1);
                        if (!P) { tk->nomem = 1; return; }
                        double te = edge_t((double)g[p] - j->iso, (double)g[q] - j->iso);
                        int32_t ix[3] = {org[0] + x, org[1] + y, org[2] + z};
                        for (int k = 0; k < 3; k++)
                            P[k] = (float)(v->origin[k] + v->voxel * ((double)ix[k] + (k == ax ? te : 0.0)));
                        B->nv++;
                    }
                }
        uint32_t r = 0;
        for (int w = 0; w < 24; w++) {
            B->rank[w] = r;
            r += (uint32_t)__builtin_popcountll(B->mask[w]);
        }
    }
}

static uint32_t vertex_of(const mc_block *const nb[8], int x, int y, int z, int ax) {
    const mc_block *B = nb[(x >> 3) | ((y >> 3) << 1) | ((z >> 3) << 2)];
    unsigned bit = CG_VOL_OFFSET(x & 7, y & 7, z & 7) * 3 + (unsigned)ax;
    uint64_t below = B->mask[bit >> 6] & (((uint64_t)1 << (bit & 63)) - 1);
    return B->base + B->rank[bit >> 6] + (uint32_t)__builtin_popcountll(below);
}

static void pass_triangles(void *vctx, unsigned t, size_t begin, size_t end) {
    mc_ctx *c = vctx;
    const contour_job *j = c->j;
    const contour_tables *tb = j->t;
    mc_task *tk = &c->task[t];
    cg_vol_acc a;
    cg_vol_acc_init(&a, j->v);
    float g[729];
    uint8_t in[729];
    int coff[8];
    for (int k = 0; k < 8; k++) coff[k] = (k & 1) * 81 + ((k >> 1) & 1) * 9 + ((k >> 2) & 1);
    for (size_t bi = begin; bi < end && !tk->nomem; bi++) {
        if (t == 0 && (bi & 255) == 0) contour_progress(j, "triangles", bi - begin, end - begin);
        const int32_t *org = j->b->org[bi];
        if (!load(j, &a, org, g, in)) continue;
        const mc_block *nb[8];
        for (int d = 0; d < 8; d++) {
            uint32_t k = contour_block_find(j->b, org[0] + 8 * (d & 1), org[1] + 8 * ((d >> 1) & 1),
                                            org[2] + 8 * ((d >> 2) & 1));
            nb[d] = k == UINT32_MAX ? NULL : &c->blk[k];
        }
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++)
                for (int z = 0; z < 8; z++) {
                    int p = G9(x, y, z);
                    unsigned cube = 0;
                    for (int k = 0; k < 8; k++) cube |= (unsigned)in[p + coff[k]] << k;
                    if (cube == 0 || cube == 255) continue;
                    tk->surface_cells++;
                    double d[8];
                    for (int k = 0; k < 8; k++) d[k] = (double)g[p + coff[k]] - j->iso;
                    contour_loops L;
                    contour_cell_loops(tb, d, cube, &L);
                    for (int l = 0; l < L.n; l++) {
                        int n = L.start[l + 1] - L.start[l];
                        const uint8_t *E = L.edge + L.start[l];
                        uint32_t id[12];
                        double P[12][3];
                        uint16_t ok[12];
                        for (int i = 0; i < n; i++) {
                            int e = E[i], ax = tb->edge_axis[e], c0 = tb->edge_corner[e][0];
                            int cx = x + (c0 & 1), cy = y + ((c0 >> 1) & 1), cz = z + ((c0 >> 2) & 1);
                            id[i] = vertex_of(nb, cx, cy, cz, ax);
                            double te = edge_t(d[c0], d[tb->edge_corner[e][1]]);
                            P[i][0] = cx, P[i][1] = cy, P[i][2] = cz;
                            P[i][ax] += te;
                            ok[i] = 0;
                        }
                        for (int i = 0; i < n; i++)
                            for (int k = i + 1; k < n; k++) {
                                int f = tb->common_face[E[i]][E[k]];
                                if (f >= 0 && ((L.amb >> f) & 1u)) continue;
                                ok[i] |= (uint16_t)(1u << k);
                                ok[k] |= (uint16_t)(1u << i);
                            }
                        uint8_t tri[10][3];
                        int nt = contour_triangulate((const double(*)[3])P, n, ok, tri);
                        uint32_t *T;
                        if (!nt) { /* a tube through two or three ambiguous faces: a centre vertex */
                            float *C = contour_buf_grow(&tk->extra, 1);
                            T = contour_buf_grow(&tk->tri, (size_t)n);
                            if (!C || !T) { tk->nomem = 1; return; }
                            double m[3] = {0, 0, 0};
                            for (int i = 0; i < n; i++)
                                for (int k = 0; k < 3; k++) m[k] += P[i][k] / n;
                            for (int k = 0; k < 3; k++)
                                C[k] = (float)(j->v->origin[k] + j->v->voxel * ((double)org[k] + m[k]));
                            uint32_t cid = EXTRA_BIT | (uint32_t)(tk->extra.n - 1);
                            for (int i = 0; i < n; i++) {
                                T[3 * i] = cid;
                                T[3 * i + 1] = id[(i + 1) % n];
                                T[3 * i + 2] = id[i];
                            }
                            continue;
                        }
                        T = contour_buf_grow(&tk->tri, (size_t)nt);
                        if (!T) { tk->nomem = 1; return; }
                        for (int i = 0; i < nt; i++) { /* reversed: normals toward increasing values */
                            T[3 * i] = id[tri[i][0]];
                            T[3 * i + 1] = id[tri[i][2]];
                            T[3 * i + 2] = id[tri[i][1]];
                        }
                    }
                }
    }
}

cg_result contour_mc(const contour_job *j, cg_mesh *out, cg_error *err) {
    cg_result r = CG_OK;
    mc_ctx *c = calloc(1, sizeof *c);
    if (!c) return cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory");
    c->j = j;
    unsigned nt = j->threads;
    if (j->b->n < 4 * (size_t)nt) nt = 1; /* a thread start costs more than a few blocks */
    for (unsigned t = 0; t < nt; t++) {
        c->task[t].pos.size = 3 * sizeof(float);
        c->task[t].tri.size = 3 * sizeof(uint32_t);
        c->task[t].extra.size = 3 * sizeof(float);
    }
    c->blk = j->b->n ? malloc((size_t)j->b->n * sizeof *c->blk) : NULL;
    if (j->b->n && !c->blk) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    cg_parallel_for(nt, j->b->n, pass_vertices, c);
    uint64_t nv = 0, ntri = 0;
    for (unsigned t = 0; t < nt; t++)
        if (c->task[t].nomem) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    for (uint32_t i = 0; i < j->b->n; i++) {
        c->blk[i].base = (uint32_t)nv;
        nv += c->blk[i].nv;
    }
    if (nv >= EXTRA_BIT) { r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^31 vertices"); goto done; }
    cg_parallel_for(nt, j->b->n, pass_triangles, c);
    for (unsigned t = 0; t < nt; t++) {
        if (c->task[t].nomem) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
        ntri += c->task[t].tri.n;
        j->info->surface_cells += c->task[t].surface_cells;
        j->info->extra_vertices += (uint32_t)c->task[t].extra.n;
    }
    uint64_t nall = nv + j->info->extra_vertices;
    if (nall >= EXTRA_BIT) { r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^31 vertices"); goto done; }
    if (3 * ntri >= UINT32_MAX) { r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^32 corners"); goto done; }
    r = cg_mesh_alloc(out, (uint32_t)nall, 0, (uint32_t)ntri, (uint32_t)(3 * ntri), 0, err);
    if (r != CG_OK) goto done;
    /* edge vertices in block order, then centre vertices in block order */
    size_t pv = 0, pt = 0, pe = nv;
    for (unsigned t = 0; t < nt; t++) {
        mc_task *tk = &c->task[t];
        if (tk->pos.n) memcpy(out->pos + 3 * pv, tk->pos.p, tk->pos.n * 3 * sizeof(float));
        if (tk->extra.n) memcpy(out->pos + 3 * pe, tk->extra.p, tk->extra.n * 3 * sizeof(float));
        uint32_t *T = (uint32_t *)tk->tri.p, *O = out->corners + 3 * pt;
        for (size_t i = 0; i < 3 * tk->tri.n; i++) O[i] = T[i] & EXTRA_BIT ? (uint32_t)pe + (T[i] & ~EXTRA_BIT) : T[i];
        pv += tk->pos.n;
        pe += tk->extra.n;
        pt += tk->tri.n;
    }
done:
    for (unsigned t = 0; t < CG_PARALLEL_MAX; t++) {
        free(c->task[t].pos.p);
        free(c->task[t].tri.p);
        free(c->task[t].extra.p);
    }
    free(c->blk);
    free(c);
    return r;
}
