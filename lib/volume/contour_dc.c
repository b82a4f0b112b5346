/* contour_dc.c - manifold dual contouring over the blocks of
 * contour_find_blocks: Ju, Losasso, Schaefer, Warren, "Dual contouring of
 * Hermite data" (SIGGRAPH 2002), one vertex per cell loop as in Schaefer,
 * Ju, Warren, "Manifold dual contouring" (IEEE TVCG 13(3), 2007).  The rules
 * are stated in cg_contour.h.
 *
 * Two passes over the blocks, split among the threads in block order:
 *   1. vertices: each crossed cell gets one vertex per loop (the QEF
 *      minimiser of the loop's crossings) and, for each of its three high
 *      faces whose two segments both cells join into one loop each, a face
 *      vertex at the second segment's midpoint (the dual double edge
 *      split); the counts per cell are kept as offsets, and a serial prefix
 *      sum numbers each block's vertices;
 *   2. faces: each crossed grid edge (owned by the block of its low end)
 *      joins the vertices of the loops through it in its 4 cells, counter-
 *      clockwise about the edge seen from its outside end, with the face
 *      vertices of split faces between; a quad is cut along the diagonal
 *      whose triangles bend least, a longer polygon is fanned from its
 *      first face vertex.
 * Output order is block order: the same for any number of threads. */
#include "contour_internal.h"
#include "cg_alloc_internal.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define G11(x, y, z) ((((x) + 1) * 11 + ((y) + 1)) * 11 + ((z) + 1))
#define N11 1331

/* Per crossed block: vertex offsets of its cells (off[c] .. off[c+1]-1:
 * loops then face vertices) and the split faces of each cell (bit = axis). */
typedef struct dc_cells {
    uint16_t off[513];
    uint8_t split[512];
} dc_cells;

typedef struct dc_block {
    uint32_t base, nv;
    uint32_t task;  /* task whose pool holds the cells */
    uint32_t cells; /* index in that pool, UINT32_MAX = no crossed cell */
} dc_block;

typedef struct dc_task {
    contour_buf pos;   /* double[3] per vertex (index space) */
    contour_buf cells; /* dc_cells */
    contour_buf tri;   /* uint32_t[3] */
    uint64_t surface_cells;
    uint32_t face_vertices;
    int nomem;
} dc_task;

typedef struct dc_ctx {
    const contour_job *j;
    dc_block *blk;
    float *pos; /* world positions of all vertices, after pass 1 */
    dc_task task[CG_PARALLEL_MAX];
    int edge_up[3][12]; /* cell edge on its high face w -> the same grid edge in the cell above */
} dc_ctx;

static const int stride11[3] = {121, 11, 1};

static int loops_at(const contour_job *j, const float *g, const uint8_t *in, int x, int y, int z, contour_loops *L) {
    unsigned cube = 0;
    double d[8];
    for (int k = 0; k < 8; k++) {
        int p = G11(x + (k & 1), y + ((k >> 1) & 1), z + ((k >> 2) & 1));
        cube |= (unsigned)in[p] << k;
        d[k] = (double)g[p] - j->iso;
    }
    if (cube == 0 || cube == 255) return 0;
    *L = *contour_cell_loops(j->t, d, cube);
    return 1;
}

/* The second in->out edge of face f (in face order): its segment is the
 * one a split face divides. */
static int second_io_edge(const contour_tables *t, const uint8_t *in, int p, int f) {
    int seen = 0;
    for (int k = 0; k < 4; k++) {
        int ca = t->face_corner[f][k], cb = t->face_corner[f][(k + 1) & 3];
        int ia = in[p + (ca & 1) * 121 + ((ca >> 1) & 1) * 11 + ((ca >> 2) & 1)];
        int ib = in[p + (cb & 1) * 121 + ((cb >> 1) & 1) * 11 + ((cb >> 2) & 1)];
        if (ia && !ib && seen++) return t->face_edge[f][k];
    }
    return -1;
}

static double minmod(double a, double b) {
    if (a * b <= 0) return 0;
    return fabs(a) < fabs(b) ? a : b;
}

/* Crossing point (local index space) and unit normal of cell edge e of the
 * cell at p (index in g). */
static void hermite(const contour_job *j, const float *g, int p, int e, const int cxyz[3], double P[3], double N[3]) {
    const contour_tables *t = j->t;
    int c0 = t->edge_corner[e][0], ax = t->edge_axis[e];
    int a = p + (c0 & 1) * 121 + ((c0 >> 1) & 1) * 11 + ((c0 >> 2) & 1), b = a + stride11[ax];
    double d0 = (double)g[a] - j->iso, d1 = (double)g[b] - j->iso;
    double te = d0 / (d0 - d1);
    P[0] = cxyz[0] + (c0 & 1), P[1] = cxyz[1] + ((c0 >> 1) & 1), P[2] = cxyz[2] + ((c0 >> 2) & 1);
    P[ax] += te;
    double len = 0;
    for (int w = 0; w < 3; w++) {
        if (w == ax) N[w] = (double)g[b] - (double)g[a];
        else {
            int s = stride11[w];
            double ma = minmod((double)g[a + s] - g[a], (double)g[a] - g[a - s]);
            double mb = minmod((double)g[b + s] - g[b], (double)g[b] - g[b - s]);
            N[w] = ma + te * (mb - ma);
        }
        len += N[w] * N[w];
    }
    len = sqrt(len);
    for (int w = 0; w < 3; w++) N[w] /= len;
}

/* Eigen-decomposition of a symmetric 3x3 matrix by Jacobi rotations:
 * A becomes diagonal (eigenvalues), V holds the eigenvectors as columns. */
static void jacobi3(double A[3][3], double V[3][3]) {
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) V[i][k] = i == k;
    for (int sweep = 0; sweep < 12; sweep++) {
        double off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
        if (off < 1e-24) break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (fabs(A[p][q]) < 1e-30) continue;
                double th = (A[q][q] - A[p][p]) / (2 * A[p][q]);
                double tt = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(tt * tt + 1), s = tt * c;
                for (int k = 0; k < 3; k++) { /* A = J^T A J */
                    double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq;
                    V[k][q] = s * vkp + c * vkq;
                }
            }
    }
}

/* The QEF minimiser of loop l, by the pseudo-inverse truncated at 2% of
 * the largest eigenvalue about the mass point, clamped to the bounding box
 * of the crossings (so within the cell). */
static void qef_vertex(const contour_job *j, const float *g, int p, const int cxyz[3], const contour_loops *L, int l,
                       double X[3]) {
    double A[3][3] = {{0}}, B[3] = {0}, C[3] = {0}, lo[3], hi[3];
    int n = L->start[l + 1] - L->start[l];
    for (int i = 0; i < n; i++) {
        double P[3], N[3];
        hermite(j, g, p, L->edge[L->start[l] + i], cxyz, P, N);
        for (int r = 0; r < 3; r++) {
            lo[r] = i ? fmin(lo[r], P[r]) : P[r];
            hi[r] = i ? fmax(hi[r], P[r]) : P[r];
        }
        double nd = N[0] * P[0] + N[1] * P[1] + N[2] * P[2];
        for (int r = 0; r < 3; r++) {
            for (int s = 0; s < 3; s++) A[r][s] += N[r] * N[s];
            B[r] += N[r] * nd;
            C[r] += P[r] / n;
        }
    }
    double R[3]; /* B - A C */
    for (int r = 0; r < 3; r++) R[r] = B[r] - (A[r][0] * C[0] + A[r][1] * C[1] + A[r][2] * C[2]);
    double V[3][3];
    jacobi3(A, V);
    double lmax = fmax(A[0][0], fmax(A[1][1], A[2][2]));
    for (int r = 0; r < 3; r++) X[r] = C[r];
    for (int k = 0; k < 3; k++) {
        double lam = A[k][k];
        if (!(lam > 0.02 * lmax)) continue;
        double u = (V[0][k] * R[0] + V[1][k] * R[1] + V[2][k] * R[2]) / lam;
        for (int r = 0; r < 3; r++) X[r] += u * V[r][k];
    }
    for (int r = 0; r < 3; r++) X[r] = X[r] < lo[r] ? lo[r] : X[r] > hi[r] ? hi[r] : X[r];
}

static int load(const contour_job *j, cg_vol_acc *a, const int32_t org[3], float *g, uint8_t *in) {
    contour_gather(j->v, a, org, -1, 9, g);
    int nin = 0, nall = 0;
    for (int x = 0; x <= 8; x++)
        for (int y = 0; y <= 8; y++)
            for (int z = 0; z <= 8; z++) nin += (double)g[G11(x, y, z)] < j->iso, nall++;
    for (int i = 0; i < N11; i++) in[i] = (double)g[i] < j->iso;
    return nin != 0 && nin != nall;
}

static void pass_vertices(void *vctx, unsigned t, size_t begin, size_t end) {
    dc_ctx *c = vctx;
    const contour_job *j = c->j;
    const contour_tables *tb = j->t;
    dc_task *tk = &c->task[t];
    cg_vol_acc a;
    cg_vol_acc_init(&a, j->v);
    float g[N11];
    uint8_t in[N11];
    for (size_t bi = begin; bi < end && !tk->nomem; bi++) {
        if (t == 0 && (bi & 63) == 0) contour_progress(j, "cells", (bi - begin) / 2, end - begin);
        dc_block *B = &c->blk[bi];
        memset(B, 0, sizeof *B);
        B->cells = UINT32_MAX;
        B->task = t;
        const int32_t *org = j->b->org[bi];
        if (!load(j, &a, org, g, in)) continue;
        dc_cells *C = contour_buf_grow(&tk->cells, 1);
        if (!C) { tk->nomem = 1; return; }
        B->cells = (uint32_t)(tk->cells.n - 1);
        uint32_t nv = 0;
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++)
                for (int z = 0; z < 8; z++) {
                    unsigned cell = CG_VOL_OFFSET(x, y, z);
                    C->off[cell] = (uint16_t)nv;
                    C->split[cell] = 0;
                    contour_loops L, L2;
                    if (!loops_at(j, g, in, x, y, z, &L)) continue;
                    tk->surface_cells++;
                    int p = G11(x, y, z), cxyz[3] = {x, y, z};
                    double *X = contour_buf_grow(&tk->pos, (size_t)L.n);
                    if (!X) { tk->nomem = 1; return; }
                    for (int l = 0; l < L.n; l++) qef_vertex(j, g, p, cxyz, &L, l, X + 3 * l);
                    nv += (uint32_t)L.n;
                    for (int w = 0; w < 3; w++) {
                        int f = 2 * w + 1;
                        if (!((L.amb >> f) & 1u)) continue;
                        int up[3] = {x, y, z};
                        up[w]++;
                        if (!loops_at(j, g, in, up[0], up[1], up[2], &L2)) continue;
                        int e0 = -1, e1 = -1;
                        for (int k = 0; k < 4; k++) {
                            int e = tb->face_edge[f][k];
                            if (L.next[e] < 0) continue; /* not an in->out start... every face edge is crossed */
                            int ca = tb->face_corner[f][k];
                            int ia = in[p + (ca & 1) * 121 + ((ca >> 1) & 1) * 11 + ((ca >> 2) & 1)];
                            if (!ia) continue;
                            if (e0 < 0) e0 = e;
                            else e1 = e;
                        }
                        if (e0 < 0 || e1 < 0) continue;
                        if (L.loop_of[e0] != L.loop_of[e1]) continue;
                        if (L2.loop_of[c->edge_up[w][e0]] != L2.loop_of[c->edge_up[w][e1]]) continue;
                        /* both sides join both segments: a double dual edge, split */
                        double *M = contour_buf_grow(&tk->pos, 1);
                        if (!M) { tk->nomem = 1; return; }
                        double P0[3], P1[3], N[3];
                        hermite(j, g, p, e1, cxyz, P0, N);
                        hermite(j, g, p, L.next[e1], cxyz, P1, N);
                        for (int r = 0; r < 3; r++) M[r] = 0.5 * (P0[r] + P1[r]);
                        C->split[cell] |= (uint8_t)(1u << w);
                        tk->face_vertices++;
                        nv++;
                    }
                }
        C->off[512] = (uint16_t)nv;
        B->nv = nv;
    }
}

/* Vertex number of loop l (or face vertex of axis w when l < 0) of the
 * cell at local (x, y, z) of the block, x etc. in -1..7. */
static uint32_t cell_vertex(const dc_ctx *c, const dc_block *const nb[8], int x, int y, int z, int l, int w) {
    const dc_block *B = nb[((x + 8) >> 3) | (((y + 8) >> 3) << 1) | (((z + 8) >> 3) << 2)];
    const dc_cells *C = (const dc_cells *)c->task[B->task].cells.p + B->cells;
    unsigned cell = CG_VOL_OFFSET(x & 7, y & 7, z & 7);
    if (l >= 0) return B->base + C->off[cell] + (uint32_t)l;
    unsigned sp = C->split[cell];
    uint32_t nf = (uint32_t)__builtin_popcount(sp), before = (uint32_t)__builtin_popcount(sp & ((1u << w) - 1));
    return B->base + C->off[cell + 1] - nf + before;
}

static int cell_split(const dc_ctx *c, const dc_block *const nb[8], int x, int y, int z, int w) {
    const dc_block *B = nb[((x + 8) >> 3) | (((y + 8) >> 3) << 1) | (((z + 8) >> 3) << 2)];
    const dc_cells *C = (const dc_cells *)c->task[B->task].cells.p + B->cells;
    return (C->split[CG_VOL_OFFSET(x & 7, y & 7, z & 7)] >> w) & 1;
}

static void normal_of(const float *P, uint32_t a, uint32_t b, uint32_t d, double n[3]) {
    double u[3], v[3];
    for (int k = 0; k < 3; k++) u[k] = (double)P[3 * b + k] - P[3 * a + k], v[k] = (double)P[3 * d + k] - P[3 * a + k];
    n[0] = u[1] * v[2] - u[2] * v[1], n[1] = u[2] * v[0] - u[0] * v[2], n[2] = u[0] * v[1] - u[1] * v[0];
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l > 0)
        for (int k = 0; k < 3; k++) n[k] /= l;
}

static void pass_faces(void *vctx, unsigned t, size_t begin, size_t end) {
    dc_ctx *c = vctx;
    const contour_job *j = c->j;
    const contour_tables *tb = j->t;
    dc_task *tk = &c->task[t];
    cg_vol_acc a;
    cg_vol_acc_init(&a, j->v);
    float g[N11];
    uint8_t in[N11];
    static const int ring[4][2] = {{0, 0}, {-1, 0}, {-1, -1}, {0, -1}};
    for (size_t bi = begin; bi < end && !tk->nomem; bi++) {
        if (t == 0 && (bi & 63) == 0) contour_progress(j, "cells", (end - begin + bi - begin) / 2, end - begin);
        const int32_t *org = j->b->org[bi];
        if (c->blk[bi].cells == UINT32_MAX) continue; /* no crossed cell: no crossed edge of its own either */
        load(j, &a, org, g, in);
        const dc_block *nb[8];
        for (int d = 0; d < 8; d++) {
            uint32_t k = contour_block_find(j->b, org[0] - 8 * !(d & 1), org[1] - 8 * !((d >> 1) & 1),
                                            org[2] - 8 * !((d >> 2) & 1));
            nb[d] = k == UINT32_MAX || c->blk[k].cells == UINT32_MAX ? NULL : &c->blk[k];
        }
        for (int x = 0; x < 8; x++)
            for (int y = 0; y < 8; y++)
                for (int z = 0; z < 8; z++) {
                    int p = G11(x, y, z);
                    for (int ax = 0; ax < 3; ax++) {
                        if (in[p] == in[p + stride11[ax]]) continue;
                        int bx = (ax + 1) % 3, cx = (ax + 2) % 3;
                        uint32_t poly[8];
                        int np = 0, cell[4][3], cedge[4], first_face = -1;
                        contour_loops L[4];
                        for (int k = 0; k < 4; k++) {
                            int q[3] = {x, y, z};
                            q[bx] += ring[k][0];
                            q[cx] += ring[k][1];
                            memcpy(cell[k], q, sizeof cell[k]);
                            unsigned corner = ((unsigned)(-ring[k][0]) << bx) | ((unsigned)(-ring[k][1]) << cx);
                            int e = 0;
                            for (; e < 12; e++)
                                if (tb->edge_axis[e] == ax && tb->edge_corner[e][0] == corner) break;
                            cedge[k] = e;
                            loops_at(j, g, in, q[0], q[1], q[2], &L[k]);
                        }
                        for (int k = 0; k < 4; k++) {
                            poly[np++] = cell_vertex(c, nb, cell[k][0], cell[k][1], cell[k][2], L[k].loop_of[cedge[k]], 0);
                            /* the face between cell k and k+1, seen from its lower cell */
                            int lo = k == 0 ? 1 : k == 3 ? 3 : 2, w = k == 0 || k == 2 ? bx : cx;
                            const int *q = cell[lo];
                            if (!cell_split(c, nb, q[0], q[1], q[2], w)) continue;
                            int s = second_io_edge(tb, in, G11(q[0], q[1], q[2]), 2 * w + 1);
                            if (s < 0 || (cedge[lo] != s && cedge[lo] != L[lo].next[s])) continue;
                            if (first_face < 0) first_face = np;
                            poly[np++] = cell_vertex(c, nb, q[0], q[1], q[2], -1, w);
                        }
                        if (!in[p]) /* outside at the low end: the normal points down the axis */
                            for (int i = 0, k = np - 1; i < k; i++, k--) {
                                uint32_t s = poly[i];
                                poly[i] = poly[k], poly[k] = s;
                            }
                        if (first_face >= 0 && !in[p]) first_face = np - 1 - first_face;
                        uint32_t *T = contour_buf_grow(&tk->tri, (size_t)(np - 2));
                        if (!T) { tk->nomem = 1; return; }
                        if (np == 4) {
                            double n0[3], n1[3], m0[3], m1[3];
                            normal_of(c->pos, poly[0], poly[1], poly[2], n0);
                            normal_of(c->pos, poly[0], poly[2], poly[3], n1);
                            normal_of(c->pos, poly[1], poly[2], poly[3], m0);
                            normal_of(c->pos, poly[1], poly[3], poly[0], m1);
                            double d02 = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
                            double d13 = m0[0] * m1[0] + m0[1] * m1[1] + m0[2] * m1[2];
                            int s = d13 > d02 ? 1 : 0;
                            uint32_t q0 = poly[s], q1 = poly[s + 1], q2 = poly[s + 2], q3 = poly[(s + 3) & 3];
                            T[0] = q0, T[1] = q1, T[2] = q2;
                            T[3] = q0, T[4] = q2, T[5] = q3;
                        } else {
                            for (int i = 1; i + 1 < np; i++) {
                                T[3 * (i - 1)] = poly[first_face];
                                T[3 * (i - 1) + 1] = poly[(first_face + i) % np];
                                T[3 * (i - 1) + 2] = poly[(first_face + i + 1) % np];
                            }
                        }
                    }
                }
    }
}

cg_result contour_dc(const contour_job *j, cg_mesh *out, cg_error *err) {
    cg_result r = CG_OK;
    dc_ctx *c = calloc(1, sizeof *c);
    if (!c) return cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory");
    c->j = j;
    const contour_tables *tb = j->t;
    for (int w = 0; w < 3; w++)
        for (int e = 0; e < 12; e++) {
            unsigned c0 = tb->edge_corner[e][0] & ~(1u << w);
            c->edge_up[w][e] = -1;
            for (int f = 0; f < 12; f++)
                if (tb->edge_axis[f] == tb->edge_axis[e] && tb->edge_corner[f][0] == c0) c->edge_up[w][e] = f;
        }
    unsigned nt = j->threads;
    if (j->b->n < 4 * (size_t)nt) nt = 1;
    for (unsigned t = 0; t < nt; t++) {
        c->task[t].pos.size = 3 * sizeof(double);
        c->task[t].cells.size = sizeof(dc_cells);
        c->task[t].tri.size = 3 * sizeof(uint32_t);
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
    if (nv >= UINT32_MAX) { r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^32 vertices"); goto done; }
    c->pos = cg_alloc_big(nv ? (size_t)nv * 3 * sizeof(float) : 1);
    if (!c->pos) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    /* world positions, block order: the blocks of each task are consecutive */
    {
        size_t pv = 0;
        const cg_volume *v = j->v;
        for (unsigned t = 0; t < nt; t++) {
            const double *X = (const double *)c->task[t].pos.p;
            size_t i = 0;
            for (size_t bi = cg_parallel_split(j->b->n, t, nt); bi < cg_parallel_split(j->b->n, t + 1, nt); bi++)
                for (uint32_t k = 0; k < c->blk[bi].nv; k++, i++, pv++)
                    for (int q = 0; q < 3; q++)
                        c->pos[3 * pv + q] = (float)(v->origin[q] + v->voxel * ((double)j->b->org[bi][q] + X[3 * i + q]));
        }
    }
    cg_parallel_for(nt, j->b->n, pass_faces, c);
    for (unsigned t = 0; t < nt; t++) {
        if (c->task[t].nomem) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
        ntri += c->task[t].tri.n;
        j->info->surface_cells += c->task[t].surface_cells;
        j->info->extra_vertices += c->task[t].face_vertices;
    }
    if (3 * ntri >= UINT32_MAX) { r = cg_error_set(err, CG_ERR_UNSUPPORTED, "contour: more than 2^32 corners"); goto done; }
    out->corners = cg_alloc_big(ntri ? (size_t)ntri * 3 * sizeof(uint32_t) : 1);
    if (!out->corners) { r = cg_error_set(err, CG_ERR_NOMEM, "contour: out of memory"); goto done; }
    {
        size_t pt = 0;
        for (unsigned t = 0; t < nt; t++) {
            if (c->task[t].tri.n)
                memcpy(out->corners + 3 * pt, c->task[t].tri.p, c->task[t].tri.n * 3 * sizeof(uint32_t));
            pt += c->task[t].tri.n;
        }
    }
    out->pos = c->pos;
    c->pos = NULL;
    out->nv = (uint32_t)nv;
    out->nf = (uint32_t)ntri;
    out->ncorners = (uint32_t)(3 * ntri);
done:
    for (unsigned t = 0; t < CG_PARALLEL_MAX; t++) {
        free(c->task[t].pos.p);
        free(c->task[t].cells.p);
        free(c->task[t].tri.p);
    }
    cg_free_big(c->pos);
    free(c->blk);
    free(c);
    return r;
}
