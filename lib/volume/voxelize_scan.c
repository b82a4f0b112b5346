/* voxelize_scan.c - solid voxels of a closed mesh by z-rays through the
 * voxel centres (cg_voxelize.h, SCANLINE).
 *
 * Each triangle is projected on the xy-plane and tested against the rays of
 * its bounding box; a ray it covers gets a crossing (z, +-1 by the side the
 * triangle faces).  Sorted along each ray, the running sum of the crossings
 * is the winding number, so overlapping shells and self-intersections count
 * as their winding numbers say, and a centre is inside when the sum is > 0.
 *
 * The sum is the winding number only if every ray meets each sheet exactly
 * once, also where it passes through an edge or a vertex.  The projected
 * point-in-triangle tests are therefore exact (Shewchuk's orientation with
 * a floating filter, on float coordinates so products are exact) and the
 * ties are broken by one symbolic perturbation of the ray, (x + e, y + e^2)
 * (Edelsbrunner and Muecke, "Simulation of Simplicity", 1990): an edge is
 * then on exactly one side of every ray, the same side for both triangles
 * that share it, and a ray never meets a vertical triangle.  It needs the
 * mesh to be a closed chain (every edge used as often in one direction as
 * in the other, positions welded exactly); cg_voxelize_solid checks that
 * and takes the winding-number route otherwise.
 *
 * Work: the projected bounding boxes (rays tested), a counting sort of the
 * crossings by ray, then blocks of 8 x 8 rays turned into leaves (rows of 8
 * bits) and tiles (blocks whose 64 rays are inside over all 8 voxels). */
#include "cg_voxelize.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"
#include "cg_parallel.h"
#include "cg_predicates.h"
#include "voxelize_internal.h"

/* ---- exact orientation on float coordinates -------------------------------- */

/* Sign of twice the area of (a, b, c), exactly (floats widened). */
static inline int orient_sign(double ax, double ay, double bx, double by, double cx, double cy) {
    double d = cg_orient2d_f(ax, ay, bx, by, cx, cy);
    return (d > 0) - (d < 0);
}

/* The side of edge a->b the ray (px + e, py + e^2) is on: the exact sign,
 * or at a tie the sign of the determinant's derivative along the
 * perturbation, -(by - ay) e + (bx - ax) e^2.  Antisymmetric in a, b, as
 * a shared edge needs.  Never 0 for a != b. */
static inline int edge_side(double ax, double ay, double bx, double by, double px, double py) {
    int s = orient_sign(ax, ay, bx, by, px, py);
    if (s) return s;
    if (by != ay) return by < ay ? 1 : -1;
    return bx > ax ? 1 : bx < ax ? -1 : 0;
}

/* ---- crossings ---------------------------------------------------------------- */

/* A crossing: its ray, the direction bit (top bit: the winding number
 * drops, the triangle faces +z), and z in index space.  Bit 30 marks the
 * ends of an exclusion instead (a vertical triangle the ray lies in). */
typedef struct xing {
    uint32_t ray;
    float z;
} xing;

#define XDOWN 0x80000000u
#define XLO 0x40000000u
#define XHI 0xc0000000u
#define XRAY 0x3fffffffu

typedef struct scan_ctx {
    const float *p;        /* 3 per vertex, index space */
    const uint32_t *tris;
    uint32_t ntris;
    int32_t lo[2];         /* ray (0, 0) is voxel column (lo[0], lo[1]) */
    uint32_t nr[2];        /* rays per axis */
    unsigned ntasks;
    xing **buf;            /* per task */
    size_t *n, *cap;
    int oom;
} scan_ctx;

static int push(scan_ctx *s, unsigned t, uint32_t ray, float z) {
    if (s->n[t] == s->cap[t]) {
        size_t c = s->cap[t] ? 2 * s->cap[t] : 4096;
        xing *b = realloc(s->buf[t], c * sizeof *b);
        if (!b) return -1;
        s->buf[t] = b, s->cap[t] = c;
    }
    s->buf[t][s->n[t]++] = (xing){ray, z};
    return 0;
}

/* A vertical triangle's rays: those exactly on its projected segment get
 * the z-interval the triangle covers there, as an exclusion (two entries,
 * XLO then XHI): centres in it lie on the surface. */
static int vertical(scan_ctx *s, unsigned t, const float *A, const float *B, const float *C) {
    const float *P[3] = {A, B, C};
    double lo[2], hi[2];
    for (int k = 0; k < 2; k++)
        lo[k] = fmin(A[k], fmin(B[k], C[k])), hi[k] = fmax(A[k], fmax(B[k], C[k]));
    int d = hi[0] - lo[0] >= hi[1] - lo[1] ? 0 : 1; /* the segment's longer axis */
    /* the two ends of the segment: least and greatest along d */
    const float *E0 = P[0], *E1 = P[0];
    for (int q = 1; q < 3; q++) {
        if (P[q][d] < E0[d]) E0 = P[q];
        if (P[q][d] > E1[d]) E1 = P[q];
    }
    for (int32_t i = (int32_t)ceil(lo[0]); i <= (int32_t)floor(hi[0]); i++)
        for (int32_t j = (int32_t)ceil(lo[1]); j <= (int32_t)floor(hi[1]); j++) {
            double r[2] = {i, j};
            if (E0 != E1 && orient_sign(E0[0], E0[1], E1[0], E1[1], r[0], r[1])) continue;
            double z0 = INFINITY, z1 = -INFINITY;
            for (int q = 0; q < 3; q++) {
                const float *U = P[q], *V = P[(q + 1) % 3];
                double su = U[d], sv = V[d];
                if (su == sv) {
                    if (su != r[d]) continue;
                    z0 = fmin(z0, fmin(U[2], V[2])), z1 = fmax(z1, fmax(U[2], V[2]));
                } else if ((r[d] - su) * (r[d] - sv) <= 0) {
                    double z = U[2] + ((double)V[2] - U[2]) * (r[d] - su) / (sv - su);
                    z0 = fmin(z0, z), z1 = fmax(z1, z);
                }
            }
            if (!(z0 <= z1)) continue;
            uint32_t ray = (uint32_t)(i - s->lo[0]) * s->nr[1] + (uint32_t)(j - s->lo[1]);
            if (push(s, t, ray | XLO, (float)z0) || push(s, t, ray | XHI, (float)z1)) return -1;
        }
    return 0;
}

static void scan_task(void *user, unsigned t) {
    scan_ctx *s = user;
    size_t b = cg_parallel_split(s->ntris, t, s->ntasks), e = cg_parallel_split(s->ntris, t + 1, s->ntasks);
    for (size_t ti = b; ti < e; ti++) {
        const float *A = s->p + 3 * (size_t)s->tris[3 * ti], *B = s->p + 3 * (size_t)s->tris[3 * ti + 1],
                    *C = s->p + 3 * (size_t)s->tris[3 * ti + 2];
        double ax = A[0], ay = A[1], bx = B[0], by = B[1], cx = C[0], cy = C[1];
        int o = orient_sign(ax, ay, bx, by, cx, cy);
        if (!o) {
            /* vertical: no perturbed ray meets it, but the centres on it
             * are on the surface, and those are outside */
            if (vertical(s, t, A, B, C)) {
                s->oom = 1;
                return;
            }
            continue;
        }
        int32_t i0 = (int32_t)ceil(fmin(ax, fmin(bx, cx))), i1 = (int32_t)floor(fmax(ax, fmax(bx, cx)));
        int32_t j0 = (int32_t)ceil(fmin(ay, fmin(by, cy))), j1 = (int32_t)floor(fmax(ay, fmax(by, cy)));
        /* the perturbation moves a ray up and right by an infinitesimal, so
         * a ray on the box's low edge may still be inside, never one past
         * the high edge: the box above is already the complete range */
        /* plane z = A.z + gx (x - A.x) + gy (y - A.y) */
        double ux = bx - ax, uy = by - ay, uz = (double)B[2] - A[2];
        double vx = cx - ax, vy = cy - ay, vz = (double)C[2] - A[2];
        double nz = ux * vy - uy * vx;
        double gx = -(uy * vz - uz * vy) / nz, gy = -(uz * vx - ux * vz) / nz;
        /* facing +z (counter-clockwise seen from above) the ray leaves the
         * solid here: the winding number drops */
        uint32_t dir = o > 0 ? XDOWN : 0;
        for (int32_t i = i0; i <= i1; i++)
            for (int32_t j = j0; j <= j1; j++) {
                double px = i, py = j;
                if (edge_side(ax, ay, bx, by, px, py) != o || edge_side(bx, by, cx, cy, px, py) != o ||
                    edge_side(cx, cy, ax, ay, px, py) != o)
                    continue;
                uint32_t ray = (uint32_t)(i - s->lo[0]) * s->nr[1] + (uint32_t)(j - s->lo[1]);
                float z = (float)(A[2] + gx * (px - ax) + gy * (py - ay));
                if (push(s, t, ray | dir, z)) {
                    s->oom = 1;
                    return;
                }
            }
    }
}

/* Sort each ray's crossings by z and turn them into voxel runs: afterwards
 * the ray's slots hold int32 pairs [k0, k1] (inclusive) of the centres
 * where the winding number is > 0, nrun[r] of them, in increasing order;
 * touching runs are merged, so a block inside the solid is one run. */
typedef struct run_ctx {
    const uint32_t *start; /* nrays + 1 */
    xing *x;               /* crossings sorted by ray (their ray field: the direction bit only) */
    uint32_t *nrun;
    size_t nrays;
    unsigned ntasks;
    int oom;
} run_ctx;

/* a before b along the ray; at one z an exclusion's start comes first */
static inline int xing_before(const xing *a, const xing *b) {
    if (a->z != b->z) return a->z < b->z;
    return a->ray == XLO && b->ray != XLO;
}

/* runs minus the integer centres of the exclusions (both sorted, the
 * exclusions disjoint); returns the new run count, written to out */
static uint32_t subtract(const int32_t *run, uint32_t nr, const int32_t *ex, uint32_t ne, int32_t *out) {
    uint32_t m = 0, e = 0;
    for (uint32_t i = 0; i < nr; i++) {
        int32_t a = run[2 * i], b = run[2 * i + 1];
        while (e < ne && ex[2 * e + 1] < a) e++;
        for (uint32_t f = e; f < ne && ex[2 * f] <= b && a <= b; f++) {
            if (ex[2 * f] > a) out[2 * m] = a, out[2 * m + 1] = ex[2 * f] - 1, m++;
            if (ex[2 * f + 1] >= a) a = ex[2 * f + 1] + 1;
        }
        if (a <= b) out[2 * m] = a, out[2 * m + 1] = b, m++;
    }
    return m;
}

static void runs_task(void *user, unsigned t) {
    run_ctx *s = user;
    size_t b = cg_parallel_split(s->nrays, t, s->ntasks), e = cg_parallel_split(s->nrays, t + 1, s->ntasks);
    int32_t *tmp = NULL;
    uint32_t tmp_cap = 0;
    for (size_t r = b; r < e; r++) {
        xing *x = s->x + s->start[r];
        uint32_t n = s->start[r + 1] - s->start[r], nr = 0, nx = 0;
        /* insertion sort: a ray meets a handful of sheets */
        for (uint32_t i = 1; i < n; i++) {
            xing c = x[i];
            uint32_t j = i;
            while (j && xing_before(&c, &x[j - 1])) x[j] = x[j - 1], j--;
            x[j] = c;
        }
        for (uint32_t i = 0; i < n; i++) nx += (x[i].ray & XLO) != 0;
        /* the exclusions' union, as integer centres, aside (rare: rays in
         * axis-aligned walls) */
        if (nx && n + nx > tmp_cap) {
            int32_t *q = realloc(tmp, 4 * (size_t)(n + nx) * sizeof *q);
            if (!q) {
                s->oom = 1;
                break;
            }
            tmp = q, tmp_cap = n + nx;
        }
        uint32_t ne = 0;
        if (nx) {
            int depth = 0;
            float e0 = 0;
            for (uint32_t i = 0; i < n; i++) {
                if (!(x[i].ray & XLO)) continue;
                if (x[i].ray == XLO) {
                    if (!depth++) e0 = x[i].z;
                } else if (!--depth) {
                    int32_t k0 = (int32_t)ceilf(e0), k1 = (int32_t)floorf(x[i].z);
                    if (k0 <= k1) {
                        if (ne && tmp[2 * ne - 1] + 1 >= k0) tmp[2 * ne - 1] = k1;
                        else tmp[2 * ne] = k0, tmp[2 * ne + 1] = k1, ne++;
                    }
                }
            }
        }
        int32_t *run = (int32_t *)x; /* a run takes the 8 bytes of one crossing */
        int w = 0;
        float zin = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (x[i].ray & XLO) continue;
            int w1 = w + ((x[i].ray & XDOWN) ? -1 : 1);
            if (w <= 0 && w1 > 0) zin = x[i].z;
            if (w > 0 && w1 <= 0) {
                /* centres strictly between the crossings; on a crossing is outside */
                int32_t k0 = (int32_t)floorf(zin) + 1, k1 = (int32_t)ceilf(x[i].z) - 1;
                if (k0 <= k1) {
                    if (nr && run[2 * nr - 1] + 1 >= k0)
                        run[2 * nr - 1] = k1;
                    else
                        run[2 * nr] = k0, run[2 * nr + 1] = k1, nr++;
                }
            }
            w = w1;
        }
        if (ne && nr) {
            /* at most one more run per exclusion: within the ray's n slots */
            int32_t *out = tmp + 2 * ne;
            nr = subtract(run, nr, tmp, ne, out);
            memcpy(run, out, 2 * (size_t)nr * sizeof *run);
        }
        s->nrun[r] = nr;
    }
    free(tmp);
}

/* A block of 8 x 8 rays and 8 voxels: a leaf (its 64 row bytes kept) or a
 * tile (all 512 centres inside). */
typedef struct blk {
    int32_t i, j, k; /* voxel index of the block's (0,0,0) */
    uint32_t leaf;   /* index into the task's bytes, or UINT32_MAX for a tile */
} blk;

typedef struct blk_ctx {
    const uint32_t *start, *nrun;
    const xing *x;
    int32_t lo[2];
    uint32_t nr[2], nb[2]; /* rays and 8-ray blocks per axis */
    unsigned ntasks;
    blk **blks;
    size_t *nblk, *capblk;
    uint8_t **bytes;
    size_t *nbytes, *capbytes;
    int oom;
} blk_ctx;

static int grow(void **p, size_t *cap, size_t need, size_t size) {
    if (need <= *cap) return 0;
    size_t c = *cap ? *cap : 1024;
    while (c < need) c *= 2;
    void *q = realloc(*p, c * size);
    if (!q) return -1;
    *p = q, *cap = c;
    return 0;
}

static void blk_task(void *user, unsigned t) {
    blk_ctx *s = user;
    size_t ncol = (size_t)s->nb[0] * s->nb[1];
    size_t b = cg_parallel_split(ncol, t, s->ntasks), e = cg_parallel_split(ncol, t + 1, s->ntasks);
    for (size_t col = b; col < e && !s->oom; col++) {
        uint32_t bi = (uint32_t)(col / s->nb[1]), bj = (uint32_t)(col % s->nb[1]);
        const int32_t *run[64];
        uint32_t left[64];
        int32_t kmin = INT32_MAX, kmax = INT32_MIN;
        for (unsigned q = 0; q < 64; q++) {
            uint32_t ri = 8 * bi + (q >> 3), rj = 8 * bj + (q & 7);
            size_t r = (size_t)ri * s->nr[1] + rj;
            left[q] = 0;
            if (ri >= s->nr[0] || rj >= s->nr[1] || !s->nrun[r]) continue;
            run[q] = (const int32_t *)(s->x + s->start[r]);
            left[q] = s->nrun[r];
            if (run[q][0] < kmin) kmin = run[q][0];
            if (run[q][2 * left[q] - 1] > kmax) kmax = run[q][2 * left[q] - 1];
        }
        if (kmin > kmax) continue;
        for (int32_t K = kmin & ~7; K <= kmax; K += 8) {
            /* inside a solid every ray's run covers many blocks: while all
             * 64 runs do, the blocks are tiles without a look at the bits */
            int32_t until = INT32_MAX;
            for (unsigned q = 0; q < 64 && until >= K + 7; q++) {
                while (left[q] && run[q][1] < K) run[q] += 2, left[q]--;
                if (!left[q] || run[q][0] > K) until = INT32_MIN;
                else if (run[q][1] < until) until = run[q][1];
            }
            if (until >= K + 7) {
                for (; K + 7 <= until; K += 8) {
                    if (grow((void **)&s->blks[t], &s->capblk[t], s->nblk[t] + 1, sizeof(blk))) {
                        s->oom = 1;
                        return;
                    }
                    s->blks[t][s->nblk[t]++] = (blk){s->lo[0] + 8 * (int32_t)bi, s->lo[1] + 8 * (int32_t)bj, K, UINT32_MAX};
                }
                K -= 8; /* the loop's step comes next */
                continue;
            }
            uint8_t row[64];
            unsigned full = 0, any = 0;
            for (unsigned q = 0; q < 64; q++) {
                unsigned bits = 0;
                /* runs wholly below this block are done with */
                while (left[q] && run[q][1] < K) run[q] += 2, left[q]--;
                for (uint32_t u = 0; u < left[q] && run[q][2 * u] <= K + 7; u++) {
                    int32_t a = run[q][2 * u] > K ? run[q][2 * u] : K, z = run[q][2 * u + 1] < K + 7 ? run[q][2 * u + 1] : K + 7;
                    bits |= (0xffu >> (7 - (z - a))) << (a - K);
                }
                row[q] = (uint8_t)bits;
                full += bits == 0xff, any |= bits;
            }
            if (!any) continue;
            blk k = {s->lo[0] + 8 * (int32_t)bi, s->lo[1] + 8 * (int32_t)bj, K, UINT32_MAX};
            if (full < 64) {
                if (grow((void **)&s->bytes[t], &s->capbytes[t], s->nbytes[t] + 64, 1)) {
                    s->oom = 1;
                    return;
                }
                k.leaf = (uint32_t)(s->nbytes[t] / 64);
                memcpy(s->bytes[t] + s->nbytes[t], row, 64);
                s->nbytes[t] += 64;
            }
            if (grow((void **)&s->blks[t], &s->capblk[t], s->nblk[t] + 1, sizeof(blk))) {
                s->oom = 1;
                return;
            }
            s->blks[t][s->nblk[t]++] = k;
        }
    }
}

/* Is the mesh a closed chain: after welding equal positions, every edge
 * used as often from a to b as from b to a?  -1 when out of memory. */
int cg_voxelize_closed_chain(const cg_mesh *m, const uint32_t *tris, uint32_t ntris) {
    uint32_t *remap = malloc((m->nv ? m->nv : 1) * sizeof *remap);
    uint32_t *rec = cg_alloc_big((size_t)ntris * 6 * sizeof *rec + 1);
    uint32_t *ids = cg_alloc_big((size_t)ntris * 3 * sizeof *ids + 1);
    int32_t *sum = NULL;
    int closed = -1;
    if (!remap || !rec || !ids) goto done;
    cg_weld_exact(m->pos, m->nv, remap);
    uint32_t ne = 0;
    int8_t *sg = malloc((size_t)ntris * 3 + 1);
    if (!sg) goto done;
    for (uint32_t t = 0; t < ntris; t++)
        for (int c = 0; c < 3; c++) {
            uint32_t a = remap[tris[3 * t + c]], b = remap[tris[3 * t + (c + 1) % 3]];
            if (a == b) continue;
            rec[2 * ne] = a < b ? a : b, rec[2 * ne + 1] = a < b ? b : a;
            sg[ne++] = a < b ? 1 : -1;
        }
    uint32_t nc = cg_dedupe_records(rec, ne, 2, ids);
    if (nc == UINT32_MAX || !(sum = calloc(nc ? nc : 1, sizeof *sum))) {
        free(sg);
        goto done;
    }
    for (uint32_t e = 0; e < ne; e++) sum[ids[e]] += sg[e];
    closed = ne > 0;
    for (uint32_t c = 0; c < nc && closed; c++)
        if (sum[c]) closed = 0;
    free(sg);
done:
    free(remap), cg_free_big(rec), cg_free_big(ids), free(sum);
    return closed;
}

cg_result cg_voxelize_scanline(const cg_mesh *m, const uint32_t *tris, uint32_t ntris, const cg_voxelize_options *o,
                               cg_volume *out, cg_error *err) {
    unsigned nt = o->threads ? o->threads : 2;
    if (nt > CG_PARALLEL_MAX) nt = CG_PARALLEL_MAX;
    uint64_t max_memory = o->max_memory ? o->max_memory : (uint64_t)4 << 30;
    /* index space, in floats: shared vertices stay bit-equal, so the exact
     * tests see one geometry, and products of two floats are exact */
    float *p = cg_alloc_big((size_t)m->nv * 3 * sizeof *p + 1);
    if (!p) return cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t t = 0; t < ntris; t++)
        for (int c = 0; c < 3; c++) {
            uint32_t v = tris[3 * t + c];
            for (int k = 0; k < 3; k++) {
                double x = ((double)m->pos[3 * (size_t)v + k] - o->origin[k]) / o->voxel;
                if (!(fabs(x) < 4e6)) { /* also NaN */
                    cg_free_big(p);
                    return cg_error_set(err, CG_ERR_INVALID,
                                        "voxelize: vertex %u is %s voxels from the origin (the limit is 4e6)", v,
                                        isfinite(x) ? "more than 4e6" : "not finite");
                }
                p[3 * (size_t)v + k] = (float)x;
                lo[k] = fmin(lo[k], x), hi[k] = fmax(hi[k], x);
            }
        }
    cg_volume_free(out);
    cg_volume_init(out, o->voxel, 0, CG_VOL_FOG);
    memcpy(out->origin, o->origin, sizeof out->origin);
    snprintf(out->name, sizeof out->name, "occupancy");
    if (!ntris) {
        cg_free_big(p);
        return CG_OK;
    }
    scan_ctx s = {0};
    s.p = p, s.tris = tris, s.ntris = ntris, s.ntasks = ntris < 4096 ? 1 : nt;
    for (int k = 0; k < 2; k++) {
        s.lo[k] = (int32_t)ceil(lo[k]) & ~7;
        s.nr[k] = (uint32_t)(((int32_t)floor(hi[k]) - s.lo[k] + 8) & ~7);
    }
    size_t nrays = (size_t)s.nr[0] * s.nr[1];
    /* the ray table (a start per ray) and a run count per ray */
    if (nrays > XRAY) {
        cg_free_big(p);
        return cg_error_set(err, CG_ERR_INVALID, "voxelize: %u x %u rays are more than 2^30; lower the resolution",
                            s.nr[0], s.nr[1]);
    }
    if ((double)nrays * 8 > (double)max_memory) {
        cg_free_big(p);
        return cg_error_set(err, CG_ERR_INVALID, "voxelize: %u x %u rays need %.2f GiB, over the limit of %.2f GiB",
                            s.nr[0], s.nr[1], nrays * 8.0 / 1073741824.0, max_memory / 1073741824.0);
    }
    xing *buf[CG_PARALLEL_MAX] = {0};
    size_t n[CG_PARALLEL_MAX] = {0}, cap[CG_PARALLEL_MAX] = {0};
    s.buf = buf, s.n = n, s.cap = cap;
    cg_parallel_run(s.ntasks, scan_task, &s);
    cg_free_big(p);
    size_t total = 0;
    for (unsigned t = 0; t < s.ntasks; t++) total += n[t];
    uint32_t *start = cg_calloc_big(nrays + 1, sizeof *start);
    uint32_t *nrun = cg_alloc_big(nrays * sizeof *nrun + 1);
    xing *x = cg_alloc_big(total * sizeof *x + 1);
    cg_result r = CG_OK;
    if (s.oom || total >= UINT32_MAX || !start || !nrun || !x) {
        r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory (%zu crossings)", total);
        goto done;
    }
    /* counting sort by ray; the ray field keeps only the direction */
    for (unsigned t = 0; t < s.ntasks; t++)
        for (size_t q = 0; q < n[t]; q++) start[(buf[t][q].ray & XRAY) + 1]++;
    for (size_t q = 0; q < nrays; q++) start[q + 1] += start[q];
    for (unsigned t = 0; t < s.ntasks; t++) {
        for (size_t q = 0; q < n[t]; q++) {
            uint32_t ray = buf[t][q].ray & XRAY;
            uint32_t at = start[ray]++;
            x[at] = (xing){buf[t][q].ray & ~XRAY, buf[t][q].z};
        }
        free(buf[t]), buf[t] = NULL;
    }
    memmove(start + 1, start, nrays * sizeof *start);
    start[0] = 0;
    run_ctx rc = {start, x, nrun, nrays, nt, 0};
    cg_parallel_run(nt, runs_task, &rc);
    if (rc.oom) {
        r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
        goto done;
    }

    blk_ctx bc = {0};
    blk *blks[CG_PARALLEL_MAX] = {0};
    uint8_t *bytes[CG_PARALLEL_MAX] = {0};
    size_t nblk[CG_PARALLEL_MAX] = {0}, capblk[CG_PARALLEL_MAX] = {0}, nbytes[CG_PARALLEL_MAX] = {0},
           capbytes[CG_PARALLEL_MAX] = {0};
    bc.start = start, bc.nrun = nrun, bc.x = x, bc.ntasks = nt;
    memcpy(bc.lo, s.lo, sizeof bc.lo), memcpy(bc.nr, s.nr, sizeof bc.nr);
    bc.nb[0] = s.nr[0] / 8, bc.nb[1] = s.nr[1] / 8;
    bc.blks = blks, bc.nblk = nblk, bc.capblk = capblk, bc.bytes = bytes, bc.nbytes = nbytes, bc.capbytes = capbytes;
    cg_parallel_run(nt, blk_task, &bc);
    size_t nleaves = 0;
    for (unsigned t = 0; t < nt; t++) nleaves += nbytes[t] / 64;
    if (bc.oom) {
        r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
    } else if ((double)nleaves * sizeof(cg_vol_leaf) > (double)max_memory || nleaves >= UINT32_MAX / 2) {
        r = cg_error_set(err, CG_ERR_INVALID, "voxelize: %zu leaves need %.2f GiB, over the limit of %.2f GiB", nleaves,
                         (double)nleaves * sizeof(cg_vol_leaf) / 1073741824.0, max_memory / 1073741824.0);
    } else if (cg_volume_reserve(out, (uint32_t)nleaves)) {
        r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory (%zu leaves)", nleaves);
    }
    /* the structure is single-threaded: leaves and tiles in block order */
    for (unsigned t = 0; t < nt && !r; t++)
        for (size_t q = 0; q < nblk[t] && !r; q++) {
            const blk *k = &blks[t][q];
            if (k->leaf == UINT32_MAX) {
                if (cg_volume_set_tile(out, k->i, k->j, k->k, 1.0f))
                    r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
                continue;
            }
            cg_vol_leaf *l = cg_volume_touch_leaf(out, k->i, k->j, k->k);
            if (!l) {
                r = cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
                break;
            }
            /* row q = (x, y) is 8 z-voxels at offset 8q: byte q of the mask */
            const uint8_t *row = bytes[t] + 64 * (size_t)k->leaf;
            for (unsigned w = 0; w < 8; w++) {
                uint64_t word = 0;
                for (unsigned q2 = 0; q2 < 8; q2++) word |= (uint64_t)row[8 * w + q2] << (8 * q2);
                l->active[w] = word;
            }
            for (unsigned o2 = 0; o2 < CG_VOL_LEAF_VOXELS; o2++) l->v[o2] = (float)((row[o2 >> 3] >> (o2 & 7)) & 1u);
        }
    for (unsigned t = 0; t < nt; t++) free(blks[t]), free(bytes[t]);
done:
    for (unsigned t = 0; t < CG_PARALLEL_MAX; t++) free(buf[t]);
    cg_free_big(start), cg_free_big(nrun), cg_free_big(x);
    if (r) cg_volume_free(out);
    return r;
}
