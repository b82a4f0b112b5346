/* cg_cubes.c - occupied voxels as merged cube faces, closed and manifold
 * (cg_cubes.h).
 *
 * Coordinates are relative to a corner below the occupied box, so every
 * coordinate is a small non-negative integer: 20 bits each.  Unit faces,
 * lattice lines and their break points are 64-bit keys, sorted by one
 * radix sort; a rectangle grows over consecutive keys and finds its next
 * row by binary search. */
#include "cg_cubes.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_alloc_internal.h"
#include "cg_parallel.h"
#include "cg_uf.h"

#define BITS 20
#define LIM (1u << BITS)
#define MASK ((uint64_t)LIM - 1)
/* how far (voxels) a split vertex steps into its own voxels, at least */
#define SPLIT_MIN (1.0 / 1024)

/* ---- sorting ---------------------------------------------------------------- */

/* LSD radix sort of n keys, 11 bits a pass, passes over bits that vary only. */
static int sort_keys(uint64_t *a, size_t n) {
    if (n < 2) return 0;
    uint64_t or_ = 0, and_ = ~(uint64_t)0;
    for (size_t i = 0; i < n; i++) or_ |= a[i], and_ &= a[i];
    uint64_t vary = or_ ^ and_;
    uint64_t *b = cg_alloc_big(n * sizeof *b);
    if (!b) return -1;
    uint64_t *src = a, *dst = b;
    for (unsigned shift = 0; shift < 64; shift += 11) {
        if (!((vary >> shift) & 0x7ff)) continue;
        size_t count[2049] = {0};
        for (size_t i = 0; i < n; i++) count[((src[i] >> shift) & 0x7ff) + 1]++;
        for (unsigned d = 0; d < 2048; d++) count[d + 1] += count[d];
        for (size_t i = 0; i < n; i++) dst[count[(src[i] >> shift) & 0x7ff]++] = src[i];
        uint64_t *t = src;
        src = dst, dst = t;
    }
    if (src != a) memcpy(a, src, n * sizeof *a);
    cg_free_big(b);
    return 0;
}

static size_t unique_keys(uint64_t *a, size_t n) {
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (!m || a[m - 1] != a[i]) a[m++] = a[i];
    return m;
}

/* first index with a[i] >= k */
static size_t lower_bound(const uint64_t *a, size_t n, uint64_t k) {
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (a[mid] < k) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* ---- growable arrays ---------------------------------------------------------- */

typedef struct keys {
    uint64_t *k;
    size_t n, cap;
} keys;

static int keys_push(keys *a, uint64_t k) {
    if (a->n == a->cap) {
        size_t c = a->cap ? 2 * a->cap : 4096;
        uint64_t *p = realloc(a->k, c * sizeof *p);
        if (!p) return -1;
        a->k = p, a->cap = c;
    }
    a->k[a->n++] = k;
    return 0;
}

/* ---- sheets at a lattice point ------------------------------------------------ */

/* The 8 voxels around a lattice point are bits x + 2y + 4z (voxel = point
 * - 1 + (x, y, z)).  Its 12 internal faces: face 4a + qu + 2qw lies in the
 * plane normal to axis a, on the side qu of axis U = (a+1)%3 and qw of
 * W = (a+2)%3; it separates voxels qu<<U | qw<<W and that | 1<<a. */
typedef struct sheet_table {
    int8_t sheet[256][12]; /* sheet of each boundary face, -1 for others */
    uint8_t n[256];
    float dir[256][4][3];  /* unit vector from the point into a sheet's voxels */
} sheet_table;

static void face_voxels(int f, unsigned *v0, unsigned *v1) {
    int a = f >> 2, U = (a + 1) % 3, W = (a + 2) % 3;
    unsigned b = (unsigned)(f & 1) << U | (unsigned)((f >> 1) & 1) << W;
    *v0 = b, *v1 = b | 1u << a;
}

static void sheet_table_init(sheet_table *t) {
    for (unsigned c = 0; c < 256; c++) {
        uint32_t p[12];
        int bnd[12];
        for (int f = 0; f < 12; f++) {
            unsigned v0, v1;
            face_voxels(f, &v0, &v1);
            bnd[f] = ((c >> v0) & 1) != ((c >> v1) & 1);
            p[f] = (uint32_t)f;
        }
        /* around each half-axis (axis e, side s) lie 4 faces: the two
         * boundary ones join, or with 4 (voxels meeting diagonally) the
         * two of each occupied voxel: voxels connect through faces only */
        for (int e = 0; e < 3; e++)
            for (int s = 0; s < 2; s++) {
                int fs[4], nf = 0;
                for (int f = 0; f < 12; f++) {
                    int a = f >> 2, U = (a + 1) % 3;
                    if (a == e || !bnd[f]) continue;
                    int q = U == e ? (f & 1) : ((f >> 1) & 1);
                    if (q == s) fs[nf++] = f;
                }
                if (nf == 2) cg_uf_union(p, (uint32_t)fs[0], (uint32_t)fs[1]);
                if (nf == 4)
                    for (int i = 0; i < 4; i++)
                        for (int j = i + 1; j < 4; j++) {
                            unsigned a0, a1, b0, b1;
                            face_voxels(fs[i], &a0, &a1), face_voxels(fs[j], &b0, &b1);
                            unsigned oa = (c >> a0) & 1 ? a0 : a1, ob = (c >> b0) & 1 ? b0 : b1;
                            if (oa == ob) cg_uf_union(p, (uint32_t)fs[i], (uint32_t)fs[j]);
                        }
            }
        int id[12], n = 0;
        for (int f = 0; f < 12; f++) id[f] = -1;
        for (int f = 0; f < 12; f++) {
            t->sheet[c][f] = -1;
            if (!bnd[f]) continue;
            uint32_t r = cg_uf_find(p, (uint32_t)f);
            if (id[r] < 0) id[r] = n++;
            t->sheet[c][f] = (int8_t)id[r];
        }
        t->n[c] = (uint8_t)n;
        /* each sheet's way into its own voxels: the mean of its faces'
         * occupied voxel centres, seen from the point */
        memset(t->dir[c], 0, sizeof t->dir[c]);
        for (int f = 0; f < 12; f++) {
            if (t->sheet[c][f] < 0 || t->sheet[c][f] > 3) continue;
            unsigned v0, v1;
            face_voxels(f, &v0, &v1);
            unsigned ov = (c >> v0) & 1 ? v0 : v1;
            for (int k = 0; k < 3; k++) t->dir[c][t->sheet[c][f]][k] += (ov >> k) & 1 ? 0.5f : -0.5f;
        }
        for (int k = 0; k < 4; k++) {
            float *d = t->dir[c][k], l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int q = 0; q < 3; q++) d[q] = l > 0 ? d[q] / l : 0;
        }
    }
}

/* ---- the occupancy ------------------------------------------------------------ */

typedef struct occ {
    const cg_volume *v;
    cg_vol_acc acc;
    float iso;
    int fog;
    int32_t O[3]; /* absolute voxel index of relative (0, 0, 0) */
} occ;

static inline int occupied_value(const occ *o, float x) { return o->fog ? x > o->iso : x < o->iso; }
static inline int occupied(occ *o, int32_t i, int32_t j, int32_t k) {
    return occupied_value(o, cg_vol_acc_get(&o->acc, i + o->O[0], j + o->O[1], k + o->O[2]));
}

/* Is the 8^3 block at absolute index b an occupied tile? */
static int tile_occupied(occ *o, const int32_t b[3]) {
    const cg_vol_node *nd = cg_volume_find_node(o->v, b[0], b[1], b[2]);
    if (!nd) return 0;
    unsigned q = CG_VOL_OFFSET((b[0] - nd->origin[0]) >> 3, (b[1] - nd->origin[1]) >> 3, (b[2] - nd->origin[2]) >> 3);
    if ((nd->child[q >> 6] >> (q & 63)) & 1u) return 0;
    return occupied_value(o, nd->tile[q]);
}

/* ---- faces ---------------------------------------------------------------------- */

static inline uint64_t face_key(uint32_t p, uint32_t u, uint32_t w) {
    return (uint64_t)p << (2 * BITS) | (uint64_t)u << BITS | w;
}

/* The unit faces of relative voxel r (occupied), into the six lists;
 * only the sides in the bit set sides (bit 2a + s) are looked at, and a
 * leaf's own values answer for neighbours inside it. */
static int voxel_faces(occ *o, const int32_t r[3], unsigned sides, const cg_vol_leaf *l, keys f[6]) {
    for (int a = 0; a < 3; a++) {
        int U = (a + 1) % 3, W = (a + 2) % 3;
        for (int s = 0; s < 2; s++) {
            if (!((sides >> (2 * a + s)) & 1)) continue;
            int32_t n[3] = {r[0], r[1], r[2]};
            n[a] += s ? 1 : -1;
            if (l) {
                int32_t x = n[0] + o->O[0] - l->origin[0], y = n[1] + o->O[1] - l->origin[1], z = n[2] + o->O[2] - l->origin[2];
                if (((unsigned)x | (unsigned)y | (unsigned)z) < 8) {
                    if (occupied_value(o, l->v[CG_VOL_OFFSET(x, y, z)])) continue;
                    goto face;
                }
            }
            if (occupied(o, n[0], n[1], n[2])) continue;
        face:;
            uint32_t p = (uint32_t)(r[a] + s);
            if (keys_push(&f[2 * a + s], face_key(p, (uint32_t)r[U], (uint32_t)r[W]))) return -1;
        }
    }
    return 0;
}

typedef struct rect {
    uint8_t a, s;
    uint32_t p, u, w, du, dw;
} rect;

/* ---- the polygons ------------------------------------------------------------- */

typedef struct build {
    occ *o;
    const sheet_table *st;
    const uint64_t *bp; /* break points: line key | position, sorted */
    size_t nbp;
    uint32_t *rec;      /* vertex records: 2x, 2y, 2z, sheet */
    size_t nrec, caprec;
    uint32_t *off;      /* face starts */
    uint32_t *corner;   /* 4 per face: where its corners are in its list */
    size_t nface, capface;
} build;

static inline uint64_t line_key(int b, const uint32_t X[3]) {
    return (uint64_t)b << 62 | (uint64_t)X[(b + 1) % 3] << 41 | (uint64_t)X[(b + 2) % 3] << BITS;
}

static int push_rec(build *B, uint32_t x, uint32_t y, uint32_t z, uint32_t sheet) {
    if (B->nrec + 4 > B->caprec) {
        size_t c = B->caprec ? 2 * B->caprec : 1 << 14;
        uint32_t *p = realloc(B->rec, c * sizeof *p);
        if (!p) return -1;
        B->rec = p, B->caprec = c;
    }
    uint32_t *q = B->rec + B->nrec;
    q[0] = x, q[1] = y, q[2] = z, q[3] = sheet;
    B->nrec += 4;
    return 0;
}

/* The vertex of lattice point X for rectangle R: the sheet of R's unit
 * face at X. */
static int push_point(build *B, const rect *R, const uint32_t X[3]) {
    int a = R->a, U = (a + 1) % 3, W = (a + 2) % 3;
    unsigned c = 0;
    for (unsigned b = 0; b < 8; b++)
        c |= (unsigned)occupied(B->o, (int32_t)X[0] - 1 + (int32_t)(b & 1), (int32_t)X[1] - 1 + (int32_t)((b >> 1) & 1),
                                (int32_t)X[2] - 1 + (int32_t)(b >> 2))
             << b;
    int qu = X[U] < R->u + R->du, qw = X[W] < R->w + R->dw; /* towards R's inside */
    int sh = B->st->sheet[c][4 * a + qu + 2 * qw];
    if (sh < 0) sh = 15; /* cannot happen for a face of R; kept apart if it does */
    /* the pattern rides along (a point has one): the position needs it */
    return push_rec(B, 2 * X[0], 2 * X[1], 2 * X[2], (uint32_t)sh | c << 8);
}

/* The edge of R from corner P along axis b, direction dir, n units: P, then
 * the break points and the midpoints of diagonal unit edges in between
 * (the end is the next edge's start). */
static int push_edge(build *B, const rect *R, const uint32_t P[3], int b, int dir, uint32_t n) {
    if (push_point(B, R, P)) return -1;
    int a = R->a;
    int c1 = (b + 1) % 3, c2 = (b + 2) % 3;
    /* R's inside voxel next to this edge: below the plane for a face
     * looking +a, towards R's inside on the other in-plane axis */
    int q = 3 - a - b; /* R's other in-plane axis */
    int32_t in[3];
    in[a] = (int32_t)P[a] - (R->s ? 1 : 0);
    in[q] = (int32_t)P[q] - (P[q] == (q == (a + 1) % 3 ? R->u + R->du : R->w + R->dw) ? 1 : 0);
    uint64_t lk = line_key(b, P);
    uint32_t lo = dir > 0 ? P[b] : P[b] - n, hi = dir > 0 ? P[b] + n : P[b];
    /* a unit edge has no point inside: no search */
    size_t i0 = 0, i1 = 0;
    if (n > 1) {
        i0 = lower_bound(B->bp, B->nbp, lk | (lo + 1));
        i1 = i0 + lower_bound(B->bp + i0, B->nbp - i0, lk | hi);
    }
    size_t next = dir > 0 ? i0 : i1; /* break points strictly inside, in walking order */
    for (uint32_t t = 0; t < n; t++) {
        uint32_t x = dir > 0 ? P[b] + t : P[b] - t; /* the unit edge [x, x + dir] */
        uint32_t e0 = dir > 0 ? x : x - 1;          /* its low end along b */
        if (t) {
            int is_bp = dir > 0 ? (next < i1 && (B->bp[next] & MASK) == x) : (next > i0 && (B->bp[next - 1] & MASK) == x);
            if (is_bp) {
                uint32_t X[3] = {P[0], P[1], P[2]};
                X[b] = x;
                if (push_point(B, R, X)) return -1;
                next += dir > 0 ? 1 : (size_t)-1;
            }
        }
        /* the 4 voxels around the unit edge: diagonal contact? */
        int32_t v[3];
        v[b] = (int32_t)e0;
        int o4[4];
        for (int k = 0; k < 4; k++) {
            v[c1] = (int32_t)P[c1] - 1 + (k & 1), v[c2] = (int32_t)P[c2] - 1 + (k >> 1);
            o4[k] = occupied(B->o, v[0], v[1], v[2]);
        }
        if (o4[0] == o4[3] && o4[1] == o4[2] && o4[0] != o4[1]) {
            /* the midpoint, one per occupied voxel: R's inside voxel */
            uint32_t side = (uint32_t)(in[c1] - ((int32_t)P[c1] - 1)) | (uint32_t)(in[c2] - ((int32_t)P[c2] - 1)) << 1;
            uint32_t M[3] = {2 * P[0], 2 * P[1], 2 * P[2]};
            M[b] = 2 * e0 + 1;
            if (push_rec(B, M[0], M[1], M[2], 16 + side)) return -1;
        }
    }
    return 0;
}

static int push_rect(build *B, const rect *R) {
    int a = R->a, U = (a + 1) % 3, W = (a + 2) % 3;
    if (B->nface + 2 > B->capface) {
        size_t c = B->capface ? 2 * B->capface : 1 << 12;
        uint32_t *p = realloc(B->off, c * sizeof *p);
        if (!p) return -1;
        B->off = p;
        p = realloc(B->corner, 4 * c * sizeof *p);
        if (!p) return -1;
        B->corner = p, B->capface = c;
    }
    uint32_t first = (uint32_t)(B->nrec / 4);
    B->off[B->nface++] = first;
    uint32_t C[4][3];
    const uint32_t cu[4] = {R->u, R->u + R->du, R->u + R->du, R->u}, cw[4] = {R->w, R->w, R->w + R->dw, R->w + R->dw};
    for (int i = 0; i < 4; i++) C[i][a] = R->p, C[i][U] = cu[i], C[i][W] = cw[i];
    /* counter-clockwise seen from +a: +U, +W, -U, -W; reversed for -a */
    static const int order[2][4] = {{0, 3, 2, 1}, {0, 1, 2, 3}};
    for (int i = 0; i < 4; i++) {
        const uint32_t *P = C[order[R->s][i]], *Q = C[order[R->s][(i + 1) % 4]];
        int b = P[U] != Q[U] ? U : W;
        int dir = Q[b] > P[b] ? 1 : -1;
        uint32_t n = dir > 0 ? Q[b] - P[b] : P[b] - Q[b];
        B->corner[4 * (B->nface - 1) + i] = (uint32_t)(B->nrec / 4) - first;
        if (push_edge(B, R, P, b, dir, n)) return -1;
    }
    return 0;
}

/* A rectangle's polygon (n vertices, corners at c[4]) as triangles, none of
 * zero area: two for a plain quad; a fan from a corner whose two sides hold
 * no other vertex; else a fan from the centre (vertex ctr). */
/* A side of the polygon with no vertex between its corners? */
static int clean_side(uint32_t n, const uint32_t c[4], int k) { return (c[(k + 1) % 4] + n - c[k]) % n == 1; }

/* The triangulation a rectangle's polygon gets: 0 a fan from the centre
 * (n triangles, a vertex more), else n - 2 triangles without one. */
static int fan_corner(uint32_t n, const uint32_t c[4]);
static int needs_centre(uint32_t n, const uint32_t c[4]) {
    if (n == 4 || fan_corner(n, c) >= 0) return 0;
    return !((clean_side(n, c, 1) && clean_side(n, c, 3)) || (clean_side(n, c, 0) && clean_side(n, c, 2)));
}

static int fan_corner(uint32_t n, const uint32_t c[4]) {
    for (int k = 0; k < 4; k++)
        if ((c[k] + n - c[(k + 3) % 4]) % n == 1 && (c[(k + 1) % 4] + n - c[k]) % n == 1) return k;
    return -1;
}


static double along(const float *pos, uint32_t o, uint32_t v, const double d[3]) {
    double s = 0;
    for (int q = 0; q < 3; q++) s += ((double)pos[3 * (size_t)v + q] - pos[3 * (size_t)o + q]) * d[q];
    return s;
}

static uint32_t rect_triangles(const uint32_t *id, uint32_t n, const uint32_t c[4], uint32_t ctr, const float *pos,
                               uint32_t *t) {
    if (n == 4) {
        t[0] = id[0], t[1] = id[1], t[2] = id[2], t[3] = id[0], t[4] = id[2], t[5] = id[3];
        return 2;
    }
    int kc = fan_corner(n, c);
    if (kc >= 0) {
        for (uint32_t j = 1; j + 1 < n; j++)
            t[3 * (j - 1)] = id[c[kc]], t[3 * (j - 1) + 1] = id[(c[kc] + j) % n], t[3 * (j - 1) + 2] = id[(c[kc] + j + 1) % n];
        return n - 2;
    }
    /* vertices on two opposite sides only: a strip between them, every
     * triangle with a vertex on each line */
    for (int k = 0; k < 2; k++) {
        if (!clean_side(n, c, k + 1) || !clean_side(n, c, (k + 3) % 4)) continue;
        uint32_t a = c[k], ae = c[k + 1], b = c[(k + 3) % 4], be = c[k + 2], m = 0;
        double d[3];
        for (int q = 0; q < 3; q++) d[q] = (double)pos[3 * (size_t)id[ae] + q] - pos[3 * (size_t)id[a] + q];
        while (a != ae || b != be) {
            uint32_t an = (a + 1) % n, bn = (b + n - 1) % n;
            int take_a = b == be || (a != ae && along(pos, id[c[k]], id[an], d) <= along(pos, id[c[k]], id[bn], d));
            if (take_a) t[3 * m] = id[a], t[3 * m + 1] = id[an], t[3 * m + 2] = id[b], a = an;
            else t[3 * m] = id[a], t[3 * m + 1] = id[bn], t[3 * m + 2] = id[b], b = bn;
            m++;
        }
        return m;
    }
    for (uint32_t j = 0; j < n; j++) t[3 * j] = ctr, t[3 * j + 1] = id[j], t[3 * j + 2] = id[(j + 1) % n];
    return n;
}

/* ---- the whole ------------------------------------------------------------------ */

/* Grows rectangles over the sorted unique unit faces of one facing. */
static int merge(const uint64_t *k, size_t n, int a, int s, int no_merge, rect **out, size_t *nout, size_t *cap) {
    uint8_t *done = calloc(n ? n : 1, 1);
    if (!done) return -1;
    for (size_t i = 0; i < n; i++) {
        if (done[i]) continue;
        size_t len = 1;
        if (!no_merge)
            while (i + len < n && k[i + len] == k[i] + len && !done[i + len] && ((k[i] + len) & MASK) != 0) len++;
        for (size_t t = 0; t < len; t++) done[i + t] = 1;
        uint32_t rows = 1;
        while (!no_merge) {
            uint64_t want = k[i] + ((uint64_t)rows << BITS);
            if (((want >> BITS) & MASK) == 0) break; /* the row wrapped */
            size_t j = lower_bound(k, n, want);
            size_t t = 0;
            while (t < len && j + t < n && k[j + t] == want + t && !done[j + t]) t++;
            if (t < len) break;
            for (t = 0; t < len; t++) done[j + t] = 1;
            rows++;
        }
        if (*nout == *cap) {
            size_t c = *cap ? 2 * *cap : 4096;
            rect *p = realloc(*out, c * sizeof *p);
            if (!p) {
                free(done);
                return -1;
            }
            *out = p, *cap = c;
        }
        rect R = {(uint8_t)a, (uint8_t)s, (uint32_t)(k[i] >> (2 * BITS)), (uint32_t)((k[i] >> BITS) & MASK),
                  (uint32_t)(k[i] & MASK), rows, (uint32_t)len};
        (*out)[(*nout)++] = R;
    }
    free(done);
    return 0;
}

/* ---- the parallel steps ---------------------------------------------------------- */

typedef struct faces_ctx {
    const occ *oc;
    unsigned nt;
    keys f[CG_PARALLEL_MAX][6];
    uint64_t voxels[CG_PARALLEL_MAX];
    int oom;
} faces_ctx;

static void faces_task(void *user, unsigned t) {
    faces_ctx *c = user;
    occ oc = *c->oc; /* an accessor of its own */
    cg_vol_acc_init(&oc.acc, oc.v);
    const cg_volume *v = oc.v;
    keys *f = c->f[t];
    size_t b = cg_parallel_split(v->nleaves, t, c->nt), e = cg_parallel_split(v->nleaves, t + 1, c->nt);
    for (size_t li = b; li < e; li++) {
        const cg_vol_leaf *l = v->leaves[li];
        for (unsigned q = 0; q < CG_VOL_LEAF_VOXELS; q++) {
            if (!occupied_value(&oc, l->v[q])) continue;
            c->voxels[t]++;
            int32_t x[3] = {l->origin[0] + (int32_t)(q >> 6) - oc.O[0], l->origin[1] + (int32_t)((q >> 3) & 7) - oc.O[1],
                            l->origin[2] + (int32_t)(q & 7) - oc.O[2]};
            if (voxel_faces(&oc, x, 63, l, f)) {
                c->oom = 1;
                return;
            }
        }
    }
    b = cg_parallel_split(v->nnodes, t, c->nt), e = cg_parallel_split(v->nnodes, t + 1, c->nt);
    for (size_t ni = b; ni < e; ni++) {
        const cg_vol_node *nd = v->nodes[ni];
        for (unsigned q = 0; q < CG_VOL_NODE_SLOTS; q++) {
            if (((nd->child[q >> 6] >> (q & 63)) & 1u) || !occupied_value(&oc, nd->tile[q])) continue;
            c->voxels[t] += 512;
            int32_t o[3] = {nd->origin[0] + 8 * (int32_t)(q >> 6) - oc.O[0],
                            nd->origin[1] + 8 * (int32_t)((q >> 3) & 7) - oc.O[1], nd->origin[2] + 8 * (int32_t)(q & 7) - oc.O[2]};
            /* a side against another occupied tile has no face: only the
             * sides against leaves and empty blocks are looked at */
            unsigned sides = 0;
            for (int d = 0; d < 6; d++) {
                int32_t nb[3] = {o[0] + oc.O[0], o[1] + oc.O[1], o[2] + oc.O[2]};
                nb[d >> 1] += d & 1 ? 8 : -8;
                if (!tile_occupied(&oc, nb)) sides |= 1u << d;
            }
            for (int i = 0; i < 8 && sides; i++)
                for (int j = 0; j < 8; j++)
                    for (int k = 0; k < 8; k++) {
                        unsigned on = (i == 0 ? 1u : 0) | (i == 7 ? 2u : 0) | (j == 0 ? 4u : 0) | (j == 7 ? 8u : 0) |
                                      (k == 0 ? 16u : 0) | (k == 7 ? 32u : 0);
                        if (!(on & sides)) continue;
                        int32_t x[3] = {o[0] + i, o[1] + j, o[2] + k};
                        if (voxel_faces(&oc, x, on & sides, NULL, f)) {
                            c->oom = 1;
                            return;
                        }
                    }
        }
    }
}

typedef struct merge_ctx {
    keys *f; /* 6 facings */
    unsigned nt;
    int no_merge;
    rect *rects[6];
    size_t n[6], cap[6];
    int oom;
} merge_ctx;

static void merge_task(void *user, unsigned t) {
    merge_ctx *c = user;
    for (unsigned d = t; d < 6; d += c->nt) {
        if (sort_keys(c->f[d].k, c->f[d].n)) {
            c->oom = 1;
            return;
        }
        c->f[d].n = unique_keys(c->f[d].k, c->f[d].n);
        if (merge(c->f[d].k, c->f[d].n, (int)(d >> 1), (int)(d & 1), c->no_merge, &c->rects[d], &c->n[d], &c->cap[d])) {
            c->oom = 1;
            return;
        }
    }
}

typedef struct poly_ctx {
    const build *proto;
    const rect *rects;
    size_t nrect;
    unsigned nt;
    build part[CG_PARALLEL_MAX];
    int oom;
} poly_ctx;

static void poly_task(void *user, unsigned t) {
    poly_ctx *c = user;
    build *B = &c->part[t];
    occ oc = *c->proto->o;
    cg_vol_acc_init(&oc.acc, oc.v);
    memset(B, 0, sizeof *B);
    B->o = &oc, B->st = c->proto->st, B->bp = c->proto->bp, B->nbp = c->proto->nbp;
    size_t b = cg_parallel_split(c->nrect, t, c->nt), e = cg_parallel_split(c->nrect, t + 1, c->nt);
    for (size_t i = b; i < e; i++)
        if (push_rect(B, &c->rects[i])) {
            c->oom = 1;
            break;
        }
    B->o = NULL;
}

cg_result cg_volume_cubes(const cg_volume *v, const cg_cubes_options *opt, cg_mesh *out, cg_cubes_info *info,
                          cg_error *err) {
    cg_cubes_options o = {0};
    if (opt) o = *opt;
    cg_cubes_info inf;
    memset(&inf, 0, sizeof inf);
    if (!(v->voxel > 0)) return cg_error_set(err, CG_ERR_INVALID, "cubes: the voxel size must be positive");
    occ oc = {v, {0}, (float)o.iso, v->grid_class == CG_VOL_FOG, {0, 0, 0}};
    if (occupied_value(&oc, v->background))
        return cg_error_set(err, CG_ERR_INVALID,
                            "cubes: the background (%g) is occupied at iso %g: the voxels have no outside",
                            (double)v->background, o.iso);
    /* the box of the blocks that hold occupied voxels */
    int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    for (uint32_t li = 0; li < v->nleaves; li++)
        for (int c = 0; c < 3; c++) {
            if (v->leaves[li]->origin[c] < lo[c]) lo[c] = v->leaves[li]->origin[c];
            if (v->leaves[li]->origin[c] + 7 > hi[c]) hi[c] = v->leaves[li]->origin[c] + 7;
        }
    for (uint32_t ni = 0; ni < v->nnodes; ni++) {
        const cg_vol_node *nd = v->nodes[ni];
        for (unsigned q = 0; q < CG_VOL_NODE_SLOTS; q++) {
            if (((nd->child[q >> 6] >> (q & 63)) & 1u) || !occupied_value(&oc, nd->tile[q])) continue;
            int32_t b[3] = {nd->origin[0] + 8 * (int32_t)(q >> 6), nd->origin[1] + 8 * (int32_t)((q >> 3) & 7),
                            nd->origin[2] + 8 * (int32_t)(q & 7)};
            for (int c = 0; c < 3; c++) {
                if (b[c] < lo[c]) lo[c] = b[c];
                if (b[c] + 7 > hi[c]) hi[c] = b[c] + 7;
            }
        }
    }
    cg_mesh_free(out);
    cg_mesh_init(out);
    if (lo[0] > hi[0]) {
        if (info) *info = inf;
        return CG_OK;
    }
    for (int c = 0; c < 3; c++) {
        if ((int64_t)hi[c] - lo[c] + 4 >= (int64_t)LIM)
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "cubes: the occupied box is %lld voxels long, over %u",
                                (long long)hi[c] - lo[c] + 1, LIM - 4);
        oc.O[c] = lo[c] - 1; /* relative coordinates start at 1: neighbours stay >= 0 */
    }
    cg_vol_acc_init(&oc.acc, v);

    keys f[6];
    memset(f, 0, sizeof f);
    rect *rects = NULL;
    size_t nrect = 0, caprect = 0;
    keys bp = {0};
    build B;
    memset(&B, 0, sizeof B);
    uint32_t *ids = NULL;
    cg_result r = CG_OK;
    /* every occupied voxel's boundary faces, on both cores: leaves voxel
     * by voxel, tiles over their six sides only */
    unsigned nt = o.threads ? o.threads : 2;
    if (nt > CG_PARALLEL_MAX) nt = CG_PARALLEL_MAX;
    faces_ctx fc = {&oc, nt, {{{0}}}, {0}, 0};
    cg_parallel_run(nt, faces_task, &fc);
    for (unsigned t = 0; t < nt; t++) inf.voxels += fc.voxels[t];
    r = fc.oom ? CG_ERR_NOMEM : CG_OK;
    for (int d = 0; d < 6 && !r; d++)
        for (unsigned t = 0; t < nt && !r; t++)
            for (size_t q = 0; q < fc.f[t][d].n && !r; q++)
                if (keys_push(&f[d], fc.f[t][d].k[q])) r = CG_ERR_NOMEM;
    for (unsigned t = 0; t < nt; t++)
        for (int d = 0; d < 6; d++) free(fc.f[t][d].k);
    /* each facing sorted and merged on its own */
    merge_ctx mc = {f, nt, o.no_merge, {0}, {0}, {0}, 0};
    if (!r) cg_parallel_run(nt, merge_task, &mc);
    if (mc.oom) r = CG_ERR_NOMEM;
    for (int d = 0; d < 6; d++) {
        inf.unit_faces += f[d].n;
        for (size_t q = 0; q < mc.n[d] && !r; q++) {
            if (nrect == caprect) {
                size_t c = caprect ? 2 * caprect : 4096;
                rect *pr = realloc(rects, c * sizeof *pr);
                if (!pr) {
                    r = CG_ERR_NOMEM;
                    break;
                }
                rects = pr, caprect = c;
            }
            rects[nrect++] = mc.rects[d][q];
        }
        free(mc.rects[d]);
        free(f[d].k), f[d].k = NULL;
    }
    /* break points: both ends of every rectangle edge, on its line */
    for (size_t i = 0; i < nrect && !r; i++) {
        const rect *R = &rects[i];
        int a = R->a, U = (a + 1) % 3, W = (a + 2) % 3;
        for (int c = 0; c < 4 && !r; c++) {
            uint32_t X[3];
            X[a] = R->p, X[U] = R->u + (c & 1 ? R->du : 0), X[W] = R->w + (c & 2 ? R->dw : 0);
            if (keys_push(&bp, line_key(U, X) | X[U]) || keys_push(&bp, line_key(W, X) | X[W])) r = CG_ERR_NOMEM;
        }
    }
    if (!r && sort_keys(bp.k, bp.n)) r = CG_ERR_NOMEM;
    if (!r) bp.n = unique_keys(bp.k, bp.n);
    sheet_table *st = r ? NULL : malloc(sizeof *st);
    if (!r && !st) r = CG_ERR_NOMEM;
    if (!r) {
        sheet_table_init(st);
        B.o = &oc, B.st = st, B.bp = bp.k, B.nbp = bp.n;
        poly_ctx pc = {&B, rects, nrect, nt, {{0}}, 0};
        cg_parallel_run(nt, poly_task, &pc);
        if (pc.oom) r = CG_ERR_NOMEM;
        /* the parts in order: the same lists as one thread makes */
        for (unsigned t = 0; t < nt; t++) {
            build *P = &pc.part[t];
            for (size_t i = 0; i < P->nface && !r; i++) {
                uint32_t nrec_i = (uint32_t)((i + 1 < P->nface ? P->off[i + 1] : P->nrec / 4) - P->off[i]);
                if (B.nface + 2 > B.capface) {
                    size_t c = B.capface ? 2 * B.capface : 1 << 12;
                    uint32_t *q1 = realloc(B.off, c * sizeof *q1), *q2 = q1 ? realloc(B.corner, 4 * c * sizeof *q2) : NULL;
                    if (q1) B.off = q1;
                    if (!q2) {
                        r = CG_ERR_NOMEM;
                        break;
                    }
                    B.corner = q2, B.capface = c;
                }
                B.off[B.nface] = (uint32_t)(B.nrec / 4);
                memcpy(B.corner + 4 * B.nface, P->corner + 4 * i, 4 * sizeof *B.corner);
                B.nface++;
                for (uint32_t q = 0; q < nrec_i && !r; q++) {
                    const uint32_t *R4 = P->rec + 4 * ((size_t)P->off[i] + q);
                    if (push_rec(&B, R4[0], R4[1], R4[2], R4[3])) r = CG_ERR_NOMEM;
                }
            }
            free(P->rec), free(P->off), free(P->corner);
        }
    }
    free(bp.k);
    /* a centre vertex for each rectangle that may need one (triangles) */
    size_t npoly = B.nrec / 4;
    if (!r && !o.polygons)
        for (size_t i = 0; i < nrect && !r; i++) {
            const rect *R = &rects[i];
            int a = R->a, U = (a + 1) % 3, W = (a + 2) % 3;
            uint32_t n = (uint32_t)((i + 1 < B.nface ? B.off[i + 1] : npoly) - B.off[i]);
            uint32_t X[3];
            X[a] = 2 * R->p, X[U] = 2 * R->u + R->du, X[W] = 2 * R->w + R->dw;
            if (needs_centre(n, B.corner + 4 * i) && push_rec(&B, X[0], X[1], X[2], 64 + 2 * (uint32_t)a + R->s))
                r = CG_ERR_NOMEM;
        }
    free(rects);
    size_t nrec = B.nrec / 4;
    if (!r && (nrec >= UINT32_MAX / 2 || B.nface >= UINT32_MAX)) r = CG_ERR_UNSUPPORTED;
    ids = r ? NULL : cg_alloc_big((nrec ? nrec : 1) * sizeof *ids);
    if (!r && !ids) r = CG_ERR_NOMEM;
    uint32_t nv = 0;
    if (!r) {
        nv = cg_dedupe_records(B.rec, (uint32_t)nrec, 4, ids);
        if (nv == UINT32_MAX) r = CG_ERR_NOMEM;
    }
    /* triangles: a quad makes 2, a polygon of n at most n */
    size_t ntri = 0;
    for (size_t i = 0; i < B.nface && !r && !o.polygons; i++) {
        uint32_t n = (uint32_t)((i + 1 < B.nface ? B.off[i + 1] : npoly) - B.off[i]);
        ntri += needs_centre(n, B.corner + 4 * i) ? n : n - 2;
    }
    if (!r && ntri >= UINT32_MAX / 3) r = CG_ERR_UNSUPPORTED;
    if (!r && o.polygons && cg_mesh_alloc(out, nv, 0, (uint32_t)B.nface, (uint32_t)npoly, 1, err)) r = CG_ERR_NOMEM;
    if (!r && !o.polygons && cg_mesh_alloc(out, nv, 0, (uint32_t)ntri, (uint32_t)(3 * ntri), 0, err)) r = CG_ERR_NOMEM;
    if (!r) {
        /* positions: lattice point X is voxel corner X + O - 1/2; the
         * copies where sheets touch step SPLIT voxels into their own
         * voxels, so no two vertices coincide and the sheets neither
         * touch nor cross */
        /* the step stays clear of float rounding at the mesh's coordinates */
        double big = 0;
        for (int c = 0; c < 3; c++) {
            double e0 = fabs(v->origin[c] + v->voxel * (lo[c] - 1.0)), e1 = fabs(v->origin[c] + v->voxel * (hi[c] + 1.0));
            big = fmax(big, fmax(e0, e1));
        }
        double SPLIT = fmax(SPLIT_MIN, 64 * FLT_EPSILON * big / v->voxel);
        for (size_t q = 0; q < nrec; q++) {
            const uint32_t *R4 = B.rec + 4 * q;
            double d[3] = {0, 0, 0};
            if (R4[3] >= 256) {
                unsigned c = R4[3] >> 8, sh = R4[3] & 15;
                if (st->n[c] > 1 && sh < 4)
                    for (int k = 0; k < 3; k++) d[k] = SPLIT * st->dir[c][sh][k];
            } else if (R4[3] >= 16 && R4[3] < 20) {
                int b = (R4[0] & 1) ? 0 : (R4[1] & 1) ? 1 : 2, c1 = (b + 1) % 3, c2 = (b + 2) % 3;
                unsigned side = R4[3] - 16;
                d[c1] = SPLIT * M_SQRT1_2 * ((side & 1) ? 1 : -1), d[c2] = SPLIT * M_SQRT1_2 * ((side & 2) ? 1 : -1);
            }
            for (int c = 0; c < 3; c++)
                out->pos[3 * (size_t)ids[q] + c] =
                    (float)(v->origin[c] + v->voxel * (0.5 * R4[c] + oc.O[c] - 0.5 + d[c]));
        }
        if (o.polygons) {
            for (size_t q = 0; q < npoly; q++) out->corners[q] = ids[q];
            for (size_t i = 0; i < B.nface; i++) out->offsets[i] = B.off[i];
            out->offsets[B.nface] = (uint32_t)npoly;
        } else {
            uint32_t nt = 0;
            size_t next_ctr = npoly;
            for (size_t i = 0; i < B.nface; i++) {
                uint32_t n = (uint32_t)((i + 1 < B.nface ? B.off[i + 1] : npoly) - B.off[i]);
                uint32_t ctr = needs_centre(n, B.corner + 4 * i) ? ids[next_ctr++] : 0;
                nt += rect_triangles(ids + B.off[i], n, B.corner + 4 * i, ctr, out->pos, out->corners + 3 * (size_t)nt);
            }
            out->nf = nt, out->ncorners = 3 * nt;
        }
        inf.rectangles = (uint32_t)B.nface;
        /* the copies: vertices minus distinct positions */
        for (size_t q = 0; q < nrec; q++) B.rec[4 * q + 3] = B.rec[4 * q + 3] >= 64 && B.rec[4 * q + 3] < 256;
        uint32_t npos = cg_dedupe_records(B.rec, (uint32_t)nrec, 4, ids);
        if (npos != UINT32_MAX) inf.split_vertices = nv - npos;
    }
    cg_free_big(ids);
    free(st);
    free(B.rec), free(B.off), free(B.corner);
    for (int d = 0; d < 6; d++) free(f[d].k);
    if (r) {
        cg_mesh_free(out);
        if (r == CG_ERR_NOMEM) return cg_error_set(err, r, "cubes: out of memory");
        return cg_error_set(err, r, "cubes: more than 2^32 vertices or faces");
    }
    if (info) *info = inf;
    return CG_OK;
}
