/* raster_volume.c - volumes and analytic SDFs in the rasterizer: sphere
 * tracing per sample into the triangles' depth / id buffers (see
 * cg_scene_volume in cg_raster.h for the contract).
 *
 * Why in the sample buffers and not as a pass over the finished picture:
 * a per-sample depth test against the triangles is what makes a mesh and
 * a volume occlude each other with the same anti-aliasing as two meshes,
 * in any scene order, and overlays (wireframe, defects) are hidden by a
 * volume as by a mesh.  A volume sample gets id RASTER_VOL_ID + k; the
 * deferred shading (raster_shade.c) calls raster_volume_shade for it,
 * which traces that one ray again (deterministic, so the same hit) rather
 * than every sample keeping a position: shading runs about once per pixel
 * against S*S traced samples, so the repeat costs 1/S^2 of the tracing,
 * and the buffers stay 8 bytes per sample.
 *
 * Threads: raster_volume_tile runs inside the tile passes (cg_parallel via
 * cg_raster.c), one tile per call, reading the volume through a
 * per-call accessor; nothing is written but the tile's own samples. */
#include "cg_raster_internal.h"
#include "cg_sdf.h"
#include "cg_volume.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

typedef struct raster_vol {
    const cg_volume *v;  /* sampled field, or NULL */
    const cg_sdf *sdf;   /* analytic field when v is NULL */
    double fo[3], fs;    /* object = fo + fs * field point (a volume's index space) */
    double blo[3], bhi[3]; /* field-space box the rays are cut to */
    double imvp[16];     /* clip -> object */
    double iso, sgn;     /* g = sgn * (value - iso) * gscale: > 0 outside */
    double gscale;       /* value units -> field units (distance fields) */
    int dist;            /* the value is a distance: step by it */
    double unit;         /* field length of one voxel (tolerances, fog step) */
    float alb[3];        /* linear albedo */
    int own;             /* alb is the volume's own colour */
    int sx0, sx1, sy0, sy1; /* samples the box may cover (inclusive) */
    /* per node (v->nodes order), per slot: the 8^3 block and its 26
     * neighbours (tiles, background, leaves) have all their values on one
     * side of the surface, so no trilinear stencil with its corner in the
     * block sees a crossing: rays cross such blocks without a sample */
    uint64_t (*safe)[8];
    int8_t *leaf_side;   /* per leaf: 1 / -1 all voxels outside / inside, else 0 */
} raster_vol;

/* One ray in field space: o + t * d (d unit), t in [0, L] from the near
 * to the far plane; clip coordinates of both ends for the depth. */
typedef struct vray {
    double o[3], d[3], L;
    double cn[4], cf[4];
    double t0, t1;
    /* the node lookup of the last empty-space test */
    const cg_vol_node *node;
    int32_t node_key[3];
    int have_node;
} vray;

/* fmin / fmax are calls into libm (their NaN rules); the hot loops'
 * operands are never NaN */
static inline double dmin(double a, double b) { return a < b ? a : b; }
static inline double dmax(double a, double b) { return a > b ? a : b; }

static void mul4(const double *M, const double p[4], double out[4]) {
    for (int r = 0; r < 4; r++) out[r] = M[r] * p[0] + M[4 + r] * p[1] + M[8 + r] * p[2] + M[12 + r] * p[3];
}

/* ---- setup ---------------------------------------------------------------- */

void raster_volume_free(raster_ctx *c) {
    for (int k = 0; c->vol && k < c->nvol; k++) free(c->vol[k].safe), free(c->vol[k].leaf_side);
    free(c->vol);
    c->vol = NULL;
    c->nvol = 0;
}

/* Samples the field box may cover: the projected corners, or the whole
 * image when a corner is behind the eye. */
static void screen_box(const raster_ctx *c, raster_vol *rv) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    int all = 0;
    for (int k = 0; k < 8; k++) {
        double f[3] = {k & 1 ? rv->bhi[0] : rv->blo[0], k & 2 ? rv->bhi[1] : rv->blo[1], k & 4 ? rv->bhi[2] : rv->blo[2]};
        double p[4] = {rv->fo[0] + rv->fs * f[0], rv->fo[1] + rv->fs * f[1], rv->fo[2] + rv->fs * f[2], 1}, cl[4];
        mul4(c->mvp, p, cl);
        if (!(cl[3] > 1e-12) || !isfinite(cl[0]) || !isfinite(cl[1])) {
            all = 1;
            break;
        }
        double sx = (cl[0] / cl[3] * 0.5 + 0.5) * c->W, sy = (cl[1] / cl[3] * 0.5 + 0.5) * c->H;
        x0 = fmin(x0, sx), x1 = fmax(x1, sx), y0 = fmin(y0, sy), y1 = fmax(y1, sy);
    }
    if (all) {
        rv->sx0 = 0, rv->sx1 = c->W - 1, rv->sy0 = 0, rv->sy1 = c->H - 1;
        return;
    }
    /* one sample of margin: the corners' rounding, a silhouette sample */
    x0 = fmax(x0 - 1, 0), y0 = fmax(y0 - 1, 0), x1 = fmin(x1 + 1, c->W - 1), y1 = fmin(y1 + 1, c->H - 1);
    if (x0 > x1 || y0 > y1) {
        rv->sx0 = rv->sy0 = 1, rv->sx1 = rv->sy1 = 0; /* off screen */
        return;
    }
    rv->sx0 = (int)floor(x0), rv->sx1 = (int)ceil(x1), rv->sy0 = (int)floor(y0), rv->sy1 = (int)ceil(y1);
}

/* Side of the surface of the 8^3 block at block coordinates b (voxel / 8):
 * 1 outside, -1 inside, 0 both or on the iso value. */
static int block_side(const raster_vol *rv, const int32_t b[3]) {
    const cg_volume *v = rv->v;
    int32_t i = b[0] * 8, j = b[1] * 8, k = b[2] * 8;
    const cg_vol_node *n = cg_volume_find_node(v, i, j, k);
    double val = v->background;
    if (n) {
        unsigned slot = CG_VOL_OFFSET((i - n->origin[0]) >> 3, (j - n->origin[1]) >> 3, (k - n->origin[2]) >> 3);
        if ((n->child[slot >> 6] >> (slot & 63)) & 1u) return rv->leaf_side[n->leaf[slot]];
        val = n->tile[slot];
    }
    double g = rv->sgn * (val - rv->iso);
    return g > 0 ? 1 : g < 0 ? -1 : 0;
}

static cg_result build_safe(raster_vol *rv) {
    const cg_volume *v = rv->v;
    if (!v->nnodes) return CG_OK;
    rv->safe = calloc(v->nnodes, sizeof *rv->safe);
    rv->leaf_side = malloc(v->nleaves + 1);
    if (!rv->safe || !rv->leaf_side) return CG_ERR_NOMEM;
    /* leaves wholly on one side (the outer half of a level set's band)
     * are as empty as tiles for the crossing */
    for (uint32_t l = 0; l < v->nleaves; l++) {
        int pos = 0, neg = 0;
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
            double g = rv->sgn * ((double)v->leaves[l]->v[o] - rv->iso);
            pos |= g > 0, neg |= !(g > 0);
        }
        rv->leaf_side[l] = (int8_t)(pos && !neg ? 1 : neg && !pos ? -1 : 0);
    }
    for (uint32_t l = 0; l < v->nleaves; l++) { /* -1 needs g < 0 strictly */
        if (rv->leaf_side[l] != -1) continue;
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++)
            if (!(rv->sgn * ((double)v->leaves[l]->v[o] - rv->iso) < 0)) { rv->leaf_side[l] = 0; break; }
    }
    for (uint32_t ni = 0; ni < v->nnodes; ni++) {
        const cg_vol_node *n = v->nodes[ni];
        for (unsigned slot = 0; slot < CG_VOL_NODE_SLOTS; slot++) {
            int32_t b[3] = {(n->origin[0] >> 3) + (int32_t)(slot >> 6), (n->origin[1] >> 3) + (int32_t)((slot >> 3) & 7),
                            (n->origin[2] >> 3) + (int32_t)(slot & 7)};
            int side = block_side(rv, b), ok = side != 0;
            for (int q = 0; q < 27 && ok; q++) {
                if (q == 13) continue;
                int32_t nb[3] = {b[0] + q / 9 - 1, b[1] + (q / 3) % 3 - 1, b[2] + q % 3 - 1};
                ok = block_side(rv, nb) == side;
            }
            if (ok) rv->safe[ni][slot >> 6] |= (uint64_t)1 << (slot & 63);
        }
    }
    return CG_OK;
}

cg_result raster_volume_setup(raster_ctx *c, cg_error *err) {
    const cg_scene *s = c->s;
    if (s->nvolumes > RASTER_MAX_VOLUMES)
        return cg_error_set(err, CG_ERR_INVALID, "render: %u volumes (at most %d)", s->nvolumes, RASTER_MAX_VOLUMES);
    if (c->ntris >= RASTER_VOL_ID / 2)
        return cg_error_set(err, CG_ERR_INVALID, "render: too many triangles to draw volumes with");
    c->vol = calloc(s->nvolumes, sizeof *c->vol);
    if (!c->vol) return cg_error_set(err, CG_ERR_NOMEM, "render: out of memory for volumes");
    c->nvol = (int)s->nvolumes;
    cg_mat4 mvp, imvp;
    memcpy(mvp.m, c->mvp, sizeof mvp.m);
    if (!cg_mat4_inverse(&mvp, &imvp))
        return cg_error_set(err, CG_ERR_INVALID, "render: singular camera / model matrix: no rays for volumes");
    for (uint32_t k = 0; k < s->nvolumes; k++) {
        const cg_scene_volume *sv = &s->volumes[k];
        raster_vol *rv = &c->vol[k];
        memcpy(rv->imvp, imvp.m, sizeof rv->imvp);
        if (sv->volume) {
            const cg_volume *v = sv->volume;
            rv->v = v;
            memcpy(rv->fo, v->origin, sizeof rv->fo);
            rv->fs = v->voxel;
            rv->unit = 1;
            rv->gscale = 1.0 / v->voxel;
            rv->dist = v->grid_class == CG_VOL_LEVEL_SET || v->grid_class == CG_VOL_UNSIGNED;
            if (sv->iso_set) rv->iso = sv->iso;
            else if (v->grid_class == CG_VOL_LEVEL_SET) rv->iso = 0;
            else if (v->grid_class == CG_VOL_UNSIGNED) rv->iso = 0.5 * v->voxel;
            else {
                cg_volume_stats st;
                cg_volume_stats_compute(v, &st);
                rv->iso = st.active_voxels ? 0.5 * st.value_max : 0.5;
            }
            int32_t mn[3], mx[3];
            if (cg_volume_index_bounds(v, mn, mx)) {
                /* one voxel of margin: trilinear samples there blend with the background */
                for (int a = 0; a < 3; a++) rv->blo[a] = mn[a] - 1.0, rv->bhi[a] = mx[a] + 1.0;
            } else {
                for (int a = 0; a < 3; a++) rv->blo[a] = 1, rv->bhi[a] = 0; /* empty: no ray enters */
            }
            rv->sgn = (double)v->background - rv->iso >= 0 ? 1 : -1;
            if (build_safe(rv) != CG_OK) return cg_error_set(err, CG_ERR_NOMEM, "render: out of memory for volumes");
        } else if (sv->sdf) {
            cg_result r = cg_sdf_check(sv->sdf, err);
            if (r != CG_OK) return r;
            rv->sdf = sv->sdf;
            rv->fo[0] = rv->fo[1] = rv->fo[2] = 0, rv->fs = 1;
            rv->gscale = 1, rv->dist = 1, rv->sgn = 1;
            rv->iso = sv->iso_set ? sv->iso : 0;
            int given = 0;
            for (int a = 0; a < 3; a++) given |= sv->lo[a] != 0 || sv->hi[a] != 0;
            if (given) {
                memcpy(rv->blo, sv->lo, sizeof rv->blo);
                memcpy(rv->bhi, sv->hi, sizeof rv->bhi);
            } else if (!cg_sdf_bounds(sv->sdf, rv->blo, rv->bhi)) {
                return cg_error_set(err, CG_ERR_INVALID, "render: sdf %u is unbounded: give its box (lo, hi)", k);
            } else {
                double ext = 0;
                for (int a = 0; a < 3; a++) ext = fmax(ext, rv->bhi[a] - rv->blo[a]);
                /* the interior's box: grown so an iso > 0 or a rounded
                 * bound is inside it too */
                double g = 0.05 * ext + fmax(rv->iso, 0) + 1e-9;
                for (int a = 0; a < 3; a++) rv->blo[a] -= g, rv->bhi[a] += g;
            }
            double diag = 0;
            for (int a = 0; a < 3; a++) diag += (rv->bhi[a] - rv->blo[a]) * (rv->bhi[a] - rv->blo[a]);
            diag = sqrt(diag);
            rv->unit = sv->step_unit > 0 ? sv->step_unit : diag > 0 ? diag / 1024 : 1e-3;
        } else {
            return cg_error_set(err, CG_ERR_INVALID, "render: volume %u has neither a volume nor an sdf", k);
        }
        int zero = !sv->color[0] && !sv->color[1] && !sv->color[2];
        for (int a = 0; a < 3; a++) rv->alb[a] = zero ? c->albedo[a] : srgb_to_linear(sv->color[a]);
        rv->own = !zero;
        screen_box(c, rv);
    }
    return CG_OK;
}

int raster_volume_in_tile(const raster_ctx *c, int tile) {
    int x0 = (tile % c->tx) * c->T, y0 = (tile / c->tx) * c->T, x1 = x0 + c->T - 1, y1 = y0 + c->T - 1;
    for (int k = 0; k < c->nvol; k++) {
        const raster_vol *rv = &c->vol[k];
        if (rv->sx0 <= x1 && rv->sx1 >= x0 && rv->sy0 <= y1 && rv->sy1 >= y0) return 1;
    }
    return 0;
}

/* ---- rays and the field ---------------------------------------------------- */

/* The ray of sample position (px, py) (sample units, y up), cut to the
 * field box; 0 when it misses. */
static int make_ray(const raster_ctx *c, const raster_vol *rv, double px, double py, vray *r) {
    double nx = 2 * px / c->W - 1, ny = 2 * py / c->H - 1;
    double hn[4] = {nx, ny, -1, 1}, hf[4] = {nx, ny, 1, 1}, pn[4], pf[4];
    mul4(rv->imvp, hn, pn);
    mul4(rv->imvp, hf, pf);
    if (!(fabs(pn[3]) > 1e-300) || !(fabs(pf[3]) > 1e-300)) return 0;
    double on[4], of[4];
    for (int a = 0; a < 3; a++) on[a] = pn[a] / pn[3], of[a] = pf[a] / pf[3];
    on[3] = of[3] = 1;
    mul4(c->mvp, on, r->cn);
    mul4(c->mvp, of, r->cf);
    double L2 = 0;
    for (int a = 0; a < 3; a++) {
        r->o[a] = (on[a] - rv->fo[a]) / rv->fs;
        r->d[a] = (of[a] - on[a]) / rv->fs;
        L2 += r->d[a] * r->d[a];
    }
    r->L = sqrt(L2);
    if (!(r->L > 0) || !isfinite(r->L)) return 0;
    for (int a = 0; a < 3; a++) r->d[a] /= r->L;
    double t0 = 0, t1 = r->L;
    for (int a = 0; a < 3; a++) { /* slabs */
        if (r->d[a] == 0) {
            if (r->o[a] < rv->blo[a] || r->o[a] > rv->bhi[a]) return 0;
            continue;
        }
        double inv = 1.0 / r->d[a], ta = (rv->blo[a] - r->o[a]) * inv, tb = (rv->bhi[a] - r->o[a]) * inv;
        if (ta > tb) { double x = ta; ta = tb; tb = x; }
        if (ta > t0) t0 = ta;
        if (tb < t1) t1 = tb;
    }
    r->t0 = t0, r->t1 = t1;
    r->have_node = 0;
    return t0 <= t1;
}

/* The rasterizer's reverse depth at ray parameter t (cg_raster.h DEPTH). */
static double depth_at(const raster_ctx *c, const vray *r, double t) {
    double u = t / r->L, z = r->cn[2] + (r->cf[2] - r->cn[2]) * u, w = r->cn[3] + (r->cf[3] - r->cn[3]) * u;
    return c->ortho ? (1.0 - z / w) * 0.5 : 1.0 / w;
}

/* The ray parameter where the reverse depth is zb (the buffer's), or L. */
static double t_of_depth(const raster_ctx *c, const vray *r, double zb) {
    double t;
    if (c->ortho) { /* w is 1: z_ndc affine in t */
        double z = 1.0 - 2.0 * zb, dz = r->cf[2] - r->cn[2];
        t = dz != 0 ? r->L * (z - r->cn[2]) / dz : r->L;
    } else {
        double w = 1.0 / zb, dw = r->cf[3] - r->cn[3];
        t = dw != 0 ? r->L * (w - r->cn[3]) / dw : r->L;
    }
    return isfinite(t) ? t : r->L;
}

/* cg_vol_acc_sample, operation for operation, with the common cases made
 * cheap: a stencil inside one leaf reads it directly (the accessor's
 * cache would compare keys eight times), one inside a tile or an absent
 * node is that one value (the accessor would miss eight times: it caches
 * leaves only).  Stencils across blocks take the accessor's way. */
/* floor for |x| < 2^31: a call to floor() costs more than the sample on
 * x86-64 without SSE4.1 */
static inline int32_t ifloor(double x) {
    int32_t i = (int32_t)x;
    return i - (x < (double)i);
}

static inline double vol_sample(cg_vol_acc *a, const double p[3]) {
    if (!(fabs(p[0]) < 1e9 && fabs(p[1]) < 1e9 && fabs(p[2]) < 1e9)) return a->v->background;
    int32_t i = ifloor(p[0]), j = ifloor(p[1]), k = ifloor(p[2]);
    double fx = i, fy = j, fz = k;
    if ((i & 7) == 7 || (j & 7) == 7 || (k & 7) == 7) return cg_vol_acc_sample(a, p[0], p[1], p[2]);
    float v0 = cg_vol_acc_get(a, i, j, k); /* makes a->leaf that of (i, j, k), or NULL */
    const cg_vol_leaf *l = a->leaf;
    if (!l || cg_vol_floor8(i) != a->leaf_key[0] || cg_vol_floor8(j) != a->leaf_key[1] ||
        cg_vol_floor8(k) != a->leaf_key[2])
        return v0; /* a tile or the background: constant over the block */
    const float *b = l->v + CG_VOL_OFFSET(i & 7, j & 7, k & 7);
    double tx = p[0] - fx, ty = p[1] - fy, tz = p[2] - fz;
    double c[8];
    for (int q = 0; q < 8; q++) c[q] = b[(((q >> 2) & 1) << 6) | (((q >> 1) & 1) << 3) | (q & 1)];
    return (float)cg_vol_lerp3(c, tx, ty, tz);
}

static inline double field_g(const raster_vol *rv, cg_vol_acc *a, const double p[3]) {
    double val = rv->v ? vol_sample(a, p) : cg_sdf_eval(rv->sdf, p);
    return rv->sgn * (val - rv->iso) * rv->gscale;
}

static inline double g_at(const raster_vol *rv, cg_vol_acc *a, const vray *r, double t) {
    double p[3] = {r->o[0] + t * r->d[0], r->o[1] + t * r->d[1], r->o[2] + t * r->d[2]};
    return field_g(rv, a, p);
}

/* Distance along the ray to the end of the constant-valued region around
 * parameter t: an 8^3 tile or an absent 64^3 node, less the last voxel
 * row (whose trilinear stencil reaches the neighbour).  0 when p is in a
 * leaf's block or on that last row. */
static double empty_run(const raster_vol *rv, vray *r, double t) {
    double p[3] = {r->o[0] + t * r->d[0], r->o[1] + t * r->d[1], r->o[2] + t * r->d[2]};
    int32_t i[3];
    for (int a = 0; a < 3; a++) i[a] = ifloor(p[a]); /* p is inside the box: small */
    int32_t nk[3] = {cg_vol_floor64(i[0]), cg_vol_floor64(i[1]), cg_vol_floor64(i[2])};
    if (!r->have_node || nk[0] != r->node_key[0] || nk[1] != r->node_key[1] || nk[2] != r->node_key[2]) {
        r->node = cg_volume_find_node(rv->v, i[0], i[1], i[2]);
        memcpy(r->node_key, nk, sizeof nk);
        r->have_node = 1;
    }
    int32_t lo[3];
    int bs;
    if (!r->node) {
        memcpy(lo, nk, sizeof lo);
        bs = CG_VOL_NODE_DIM;
    } else {
        unsigned slot = CG_VOL_OFFSET((i[0] - nk[0]) >> 3, (i[1] - nk[1]) >> 3, (i[2] - nk[2]) >> 3);
        if ((r->node->child[slot >> 6] >> (slot & 63)) & 1u) return 0;
        for (int a = 0; a < 3; a++) lo[a] = cg_vol_floor8(i[a]);
        bs = CG_VOL_LEAF_DIM;
    }
    double run = INFINITY;
    for (int a = 0; a < 3; a++) {
        double hi = lo[a] + bs - 1.0;
        if (p[a] > hi) return 0;
        if (r->d[a] > 0) run = dmin(run, (hi - p[a]) / r->d[a]);
        else if (r->d[a] < 0) run = dmin(run, (lo[a] - p[a]) / r->d[a]);
    }
    return run > 0 ? run : 0;
}

/* Distance along the ray through consecutive safe blocks from parameter
 * t (up to t1), block by block (a DDA over the 8^3 grid: no samples);
 * 0 when the block at t is not safe. */
static double safe_run(const raster_vol *rv, vray *r, double t, double t1) {
    const double t_in = t;
    while (t < t1) {
        double p[3] = {r->o[0] + t * r->d[0], r->o[1] + t * r->d[1], r->o[2] + t * r->d[2]};
        int32_t i[3];
        for (int a = 0; a < 3; a++) i[a] = ifloor(p[a]);
        int32_t nk[3] = {cg_vol_floor64(i[0]), cg_vol_floor64(i[1]), cg_vol_floor64(i[2])};
        if (!r->have_node || nk[0] != r->node_key[0] || nk[1] != r->node_key[1] || nk[2] != r->node_key[2]) {
            r->node = cg_volume_find_node(rv->v, i[0], i[1], i[2]);
            memcpy(r->node_key, nk, sizeof nk);
            r->have_node = 1;
        }
        if (!r->node) break; /* empty_run's business */
        unsigned slot = CG_VOL_OFFSET((i[0] - nk[0]) >> 3, (i[1] - nk[1]) >> 3, (i[2] - nk[2]) >> 3);
        if (!((rv->safe[r->node->index][slot >> 6] >> (slot & 63)) & 1u)) break;
        double ex = INFINITY;
        for (int a = 0; a < 3; a++) {
            double lo = cg_vol_floor8(i[a]);
            if (r->d[a] > 0) ex = dmin(ex, (lo + 8 - p[a]) / r->d[a]);
            else if (r->d[a] < 0) ex = dmin(ex, (lo - p[a]) / r->d[a]);
        }
        /* just past the face: into the next block (the whole closed box
         * is safe, a hair beyond it is the neighbour's start) */
        t += dmax(ex, 0) + 1e-6;
    }
    return t - t_in;
}

/* The zero of g in (a, b), g(a) = fa and g(b) = fb of opposite signs:
 * regula falsi with the Illinois halving (superlinear, never leaves the
 * bracket), to a thousandth of a voxel. */
static double refine(const raster_vol *rv, cg_vol_acc *acc, const vray *r, double a, double fa, double b, double fb) {
    const double tol = 1e-3 * rv->unit;
    int side = 0;
    for (int it = 0; it < 24 && b - a > tol; it++) {
        double m = (fa * b - fb * a) / (fa - fb);
        if (!(m > a && m < b)) m = 0.5 * (a + b);
        double fm = g_at(rv, acc, r, m);
        if (fm == 0) return m;
        if ((fm > 0) == (fa > 0)) {
            a = m, fa = fm;
            if (side == -1) fb *= 0.5;
            side = -1;
        } else {
            b = m, fb = fm;
            if (side == 1) fa *= 0.5;
            side = 1;
        }
    }
    double m = fa != fb ? (fa * b - fb * a) / (fa - fb) : 0.5 * (a + b);
    return m >= a && m <= b ? m : 0.5 * (a + b);
}

/* The first crossing of the iso-surface on [r->t0, t1], or -1; *inside:
 * the ray started inside (the hit is a back face). */
static double march(const raster_vol *rv, cg_vol_acc *acc, vray *r, double t1, int *inside) {
    double t = r->t0, g = g_at(rv, acc, r, t);
    *inside = 0;
    if (!isfinite(g)) return -1;
    if (g == 0) return t;
    const int pos = g > 0;
    *inside = !pos;
    const double minstep = 0.05 * rv->unit, fixed = 0.5 * rv->unit;
    double maxn = (t1 - t) / (rv->dist ? minstep : fixed) + 64;
    long n = maxn > 1e6 ? 1000000 : (long)maxn;
    while (n-- > 0 && t < t1) {
        if (rv->safe) { /* safe blocks: no sample until the chain ends */
            double sr = safe_run(rv, r, t, t1);
            if (sr > 0) {
                double tn = t + sr < t1 ? t + sr : t1;
                double gn = g_at(rv, acc, r, tn);
                if (!isfinite(gn)) return -1;
                if (gn == 0) return tn;
                if ((gn > 0) != pos) return refine(rv, acc, r, t, g, tn, gn);
                t = tn, g = gn;
                continue;
            }
        }
        /* A constant region has no crossing; at its end the field is
         * still g (known, not sampled), so the usual step follows from
         * there: one sample per block crossed. */
        double run = rv->v ? empty_run(rv, r, t) : 0;
        if (!(run > 1e-6)) run = 0;
        /* + minstep: a surface met head on is passed, so bracketed at once */
        double tn = t + run + (rv->dist ? fabs(g) + minstep : fixed);
        if (tn > t1) tn = t1;
        double gn = g_at(rv, acc, r, tn);
        if (!isfinite(gn)) return -1;
        if (gn == 0) return tn;
        if ((gn > 0) != pos) return refine(rv, acc, r, t, g, tn, gn);
        t = tn, g = gn;
    }
    return -1;
}

/* ---- passes ----------------------------------------------------------------- */

void raster_volume_tile(const raster_ctx *c, const target *tg, int tile) {
    int x0 = (tile % c->tx) * c->T, y0 = (tile / c->tx) * c->T;
    int x1 = x0 + c->T < c->W ? x0 + c->T : c->W, y1 = y0 + c->T < c->H ? y0 + c->T : c->H;
    for (int k = 0; k < c->nvol; k++) {
        const raster_vol *rv = &c->vol[k];
        int i0 = x0 > rv->sx0 ? x0 : rv->sx0, i1 = x1 - 1 < rv->sx1 ? x1 - 1 : rv->sx1;
        int j0 = y0 > rv->sy0 ? y0 : rv->sy0, j1 = y1 - 1 < rv->sy1 ? y1 - 1 : rv->sy1;
        cg_vol_acc acc;
        if (rv->v) cg_vol_acc_init(&acc, rv->v);
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                size_t idx = (size_t)(j - tg->oy) * tg->stride + (size_t)(i - tg->ox);
                float zb = tg->z[idx];
                vray r;
                if (!make_ray(c, rv, i + 0.5, j + 0.5, &r)) continue;
                /* nothing behind what the buffer holds can show */
                double t1 = r.t1;
                if (zb > 0) t1 = dmin(t1, t_of_depth(c, &r, zb) + 1e-3 * rv->unit);
                if (t1 < r.t0) continue;
                int inside;
                double t = march(rv, &acc, &r, t1, &inside);
                if (t < 0) continue;
                float d = (float)depth_at(c, &r, t);
                if (d > zb) tg->z[idx] = d, tg->id[idx] = RASTER_VOL_ID + (uint32_t)k;
            }
    }
}

void raster_volume_shade(const raster_ctx *c, uint32_t id, float px, float py, float rgb[3], float nout[3]) {
    const raster_vol *rv = &c->vol[id - RASTER_VOL_ID];
    cg_vol_acc acc;
    if (rv->v) cg_vol_acc_init(&acc, rv->v);
    vray r;
    double t = -1;
    int inside = 0;
    if (make_ray(c, rv, px, py, &r)) t = march(rv, &acc, &r, r.t1, &inside);
    float N[3] = {0, 0, 1}, P[3] = {0, 0, -1};
    if (t >= 0) {
        double p[3], h = 0.5 * rv->unit, gr[3];
        for (int a = 0; a < 3; a++) p[a] = r.o[a] + t * r.d[a];
        for (int a = 0; a < 3; a++) { /* central differences: g grows outwards */
            double q[3] = {p[0], p[1], p[2]};
            q[a] = p[a] + h;
            double gp = field_g(rv, &acc, q);
            q[a] = p[a] - h;
            gr[a] = gp - field_g(rv, &acc, q);
        }
        /* field axes are object axes (uniform scale): the object normal is
         * the gradient, to view space by the normal matrix */
        const float *M = c->mv, *NM = c->nm;
        float ob[3], no[3] = {(float)gr[0], (float)gr[1], (float)gr[2]};
        for (int a = 0; a < 3; a++) ob[a] = (float)(rv->fo[a] + rv->fs * p[a]);
        for (int q = 0; q < 3; q++) {
            P[q] = M[q] * ob[0] + M[3 + q] * ob[1] + M[6 + q] * ob[2] + M[9 + q];
            N[q] = NM[q] * no[0] + NM[3 + q] * no[1] + NM[6 + q] * no[2];
        }
        norm3(N);
        if (inside) N[0] = -N[0], N[1] = -N[1], N[2] = -N[2]; /* a back face: two-sided */
        if (!(dot3(N, N) > 0.5f)) N[0] = 0, N[1] = 0, N[2] = 1; /* flat field: face the eye */
    }
    nout[0] = N[0], nout[1] = N[1], nout[2] = N[2];
    if (c->o->shading == CG_SHADE_NORMALS) {
        for (int k = 0; k < 3; k++) rgb[k] = srgb_to_linear(N[k] * 0.5f + 0.5f);
        return;
    }
    raster_shade_lit(c, P, N, rv->alb, rv->own, rgb);
}
