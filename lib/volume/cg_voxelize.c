/* cg_voxelize.c - solid voxels by z-rays (closed chains, voxelize_scan.c)
 * or the sign of cg_sdf_from_mesh, surface voxels by triangle-box overlap
 * (cg_voxelize.h). */
#include "cg_voxelize.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_parallel.h"
#include "cg_sdf_mesh.h"
#include "voxelize_internal.h"

/* ---- solid --------------------------------------------------------------- */

static cg_result solid_by_winding(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err);

cg_result cg_voxelize_solid(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err) {
    if (!o || !(o->voxel > 0) || !isfinite(o->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "voxelize: the voxel size must be positive");
    if (o->method == CG_VOXELIZE_WINDING) {
        if (o->used) *o->used = CG_VOXELIZE_WINDING;
        return solid_by_winding(m, o, out, err);
    }
    uint32_t *tris = NULL, ntris = 0;
    cg_result r = cg_mesh_triangle_list(m, &tris, NULL, &ntris, err);
    if (r) return r;
    int closed = cg_voxelize_closed_chain(m, tris, ntris);
    if (closed < 0) {
        free(tris);
        return cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
    }
    if (closed) {
        if (o->used) *o->used = CG_VOXELIZE_SCANLINE;
        r = cg_voxelize_scanline(m, tris, ntris, o, out, err);
        free(tris);
        return r;
    }
    free(tris);
    if (o->method == CG_VOXELIZE_SCANLINE)
        return cg_error_set(err, CG_ERR_INVALID,
                            "voxelize: the scanline route needs a closed mesh (an edge is used more often one way "
                            "than the other); the winding-number route takes any mesh");
    if (o->used) *o->used = CG_VOXELIZE_WINDING;
    return solid_by_winding(m, o, out, err);
}

/* The sign of the winding-number distance field, as occupancy. */
static cg_result solid_by_winding(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err) {
    cg_sdf_mesh_options so = {0};
    so.voxel = o->voxel;
    memcpy(so.origin, o->origin, sizeof so.origin);
    /* only the sign is wanted: the thinnest band the flood fill takes */
    so.band = 2;
    so.threads = o->threads;
    so.max_memory = o->max_memory;
    cg_volume s;
    memset(&s, 0, sizeof s);
    cg_result r = cg_sdf_from_mesh(m, &so, &s, NULL, err);
    if (r) {
        cg_volume_free(&s);
        return r;
    }
    /* the sign becomes occupancy in place: every leaf voxel and every tile
     * carries its sign, so nothing needs evaluating again */
    for (uint32_t li = 0; li < s.nleaves; li++) {
        cg_vol_leaf *l = s.leaves[li];
        for (unsigned q = 0; q < CG_VOL_LEAF_VOXELS; q++) {
            int in = l->v[q] < 0;
            l->v[q] = in ? 1.0f : 0.0f;
            cg_vol_leaf_set_active(l, q, in);
        }
    }
    for (uint32_t ni = 0; ni < s.nnodes; ni++) {
        cg_vol_node *n = s.nodes[ni];
        for (unsigned q = 0; q < CG_VOL_NODE_SLOTS; q++)
            if (!((n->child[q >> 6] >> (q & 63)) & 1u)) n->tile[q] = n->tile[q] < 0 ? 1.0f : 0.0f;
    }
    s.background = 0;
    s.grid_class = CG_VOL_FOG;
    snprintf(s.name, sizeof s.name, "occupancy");
    /* empty leaves become 0 tiles and nodes of 0 tiles go; full leaves stay
     * leaves (active), interior blocks stay tiles of 1 */
    cg_volume_prune(&s);
    if (out->nleaves || out->nnodes) cg_volume_free(out);
    cg_volume_move(out, &s);
    return CG_OK;
}

/* ---- triangle-box overlap (Akenine-Moller 2001) -------------------------- */

static void sub3(double r[3], const double a[3], const double b[3]) {
    for (int k = 0; k < 3; k++) r[k] = a[k] - b[k];
}
static void cross3(double r[3], const double a[3], const double b[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Is axis a separating for the triangle v[3] (box-relative) and the box of
 * half-size h?  A zero axis (parallel edges) separates nothing. */
static int separates(const double a[3], const double v[3][3], const double h[3]) {
    double p0 = dot3(a, v[0]), p1 = dot3(a, v[1]), p2 = dot3(a, v[2]);
    double lo = fmin(p0, fmin(p1, p2)), hi = fmax(p0, fmax(p1, p2));
    double rad = h[0] * fabs(a[0]) + h[1] * fabs(a[1]) + h[2] * fabs(a[2]);
    return lo > rad || hi < -rad;
}

int cg_tri_box_overlap(const double c[3], const double h[3], const double a[3], const double b[3],
                       const double d[3]) {
    double v[3][3], e[3][3];
    sub3(v[0], a, c), sub3(v[1], b, c), sub3(v[2], d, c);
    /* the box's normals: the triangle's bounding box against the box */
    for (int k = 0; k < 3; k++) {
        double lo = fmin(v[0][k], fmin(v[1][k], v[2][k])), hi = fmax(v[0][k], fmax(v[1][k], v[2][k]));
        if (lo > h[k] || hi < -h[k]) return 0;
    }
    sub3(e[0], v[1], v[0]), sub3(e[1], v[2], v[1]), sub3(e[2], v[0], v[2]);
    /* the triangle's plane */
    double n[3];
    cross3(n, e[0], e[1]);
    if (separates(n, v, h)) return 0;
    /* the nine edge x box-axis directions */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {
            double u[3] = {0, 0, 0}, ax[3];
            u[k] = 1;
            cross3(ax, e[i], u);
            if (separates(ax, v, h)) return 0;
        }
    return 1;
}

/* ---- surface ------------------------------------------------------------- */

typedef struct surf_ctx {
    const cg_mesh *m;
    const uint32_t *tris;
    uint32_t ntris;
    double voxel, origin[3];
    unsigned ntasks;
    cg_volume *vols;
    cg_result *res;
} surf_ctx;

static void surf_task(void *user, unsigned t) {
    surf_ctx *s = user;
    cg_volume *v = &s->vols[t];
    size_t b = cg_parallel_split(s->ntris, t, s->ntasks), e = cg_parallel_split(s->ntris, t + 1, s->ntasks);
    /* a hair over half a voxel (index space): the closed cube, so a
     * triangle exactly on a voxel face marks both voxels, whatever the
     * rounding (conservative) */
    const double hh[3] = {0.5 * (1 + 1e-9), 0.5 * (1 + 1e-9), 0.5 * (1 + 1e-9)};
    cg_vol_leaf *leaf = NULL;
    for (size_t ti = b; ti < e; ti++) {
        const uint32_t *c = s->tris + 3 * ti;
        double p[3][3];
        int ok = 1;
        for (int q = 0; q < 3; q++) {
            if (c[q] >= s->m->nv) ok = 0;
            for (int k = 0; ok && k < 3; k++) {
                p[q][k] = (s->m->pos[3 * (size_t)c[q] + k] - s->origin[k]) / s->voxel;
                if (!isfinite(p[q][k]) || fabs(p[q][k]) > 1e9) ok = 0;
            }
        }
        if (!ok) continue;
        /* index space: voxel i spans [i - 1/2, i + 1/2] */
        int32_t lo[3], hi[3];
        for (int k = 0; k < 3; k++) {
            lo[k] = (int32_t)floor(fmin(p[0][k], fmin(p[1][k], p[2][k])) - 0.5);
            hi[k] = (int32_t)ceil(fmax(p[0][k], fmax(p[1][k], p[2][k])) + 0.5);
        }
        /* columns along the normal's dominant axis w: the plane meets a
         * column's cubes only within a few voxels of where it crosses the
         * column's axis, so a large slanted triangle costs its area, not
         * its bounding box's volume */
        double e0[3], e1[3], n[3];
        for (int k = 0; k < 3; k++) e0[k] = p[1][k] - p[0][k], e1[k] = p[2][k] - p[0][k];
        n[0] = e0[1] * e1[2] - e0[2] * e1[1], n[1] = e0[2] * e1[0] - e0[0] * e1[2], n[2] = e0[0] * e1[1] - e0[1] * e1[0];
        int w = fabs(n[0]) >= fabs(n[1]) && fabs(n[0]) >= fabs(n[2]) ? 0 : fabs(n[1]) >= fabs(n[2]) ? 1 : 2;
        int u = (w + 1) % 3, q = (w + 2) % 3;
        double dd = n[0] * p[0][0] + n[1] * p[0][1] + n[2] * p[0][2];
        /* over the column's cubes the plane's w varies by this much either
         * side of its value at the axis (plus the cube's own half) */
        double slack = fabs(n[w]) > 0 ? 0.5 * (fabs(n[u]) + fabs(n[q])) / fabs(n[w]) + 0.5 + 1e-6 : INFINITY;
        int32_t x[3];
        for (x[u] = lo[u]; x[u] <= hi[u]; x[u]++)
            for (x[q] = lo[q]; x[q] <= hi[q]; x[q]++) {
                int32_t a = lo[w], b = hi[w];
                if (isfinite(slack)) {
                    double wc = (dd - n[u] * x[u] - n[q] * x[q]) / n[w];
                    double fa = floor(wc - slack), fb = ceil(wc + slack);
                    if (fa > a) a = (int32_t)fa;
                    if (fb < b) b = (int32_t)fb;
                }
                for (x[w] = a; x[w] <= b; x[w]++) {
                    double cc[3] = {x[0], x[1], x[2]};
                    if (!cg_tri_box_overlap(cc, hh, p[0], p[1], p[2])) continue;
                    /* the last leaf is cached: neighbouring voxels of a
                     * triangle mostly share one (leaf memory is stable
                     * while leaves are only added) */
                    if (!leaf || cg_vol_floor8(x[0]) != leaf->origin[0] || cg_vol_floor8(x[1]) != leaf->origin[1] ||
                        cg_vol_floor8(x[2]) != leaf->origin[2]) {
                        leaf = cg_volume_touch_leaf(v, x[0], x[1], x[2]);
                        if (!leaf) {
                            s->res[t] = CG_ERR_NOMEM;
                            return;
                        }
                    }
                    unsigned off = CG_VOL_OFFSET(x[0] & 7, x[1] & 7, x[2] & 7);
                    leaf->v[off] = 1.0f;
                    cg_vol_leaf_set_active(leaf, off, 1);
                }
            }
    }
}

cg_result cg_voxelize_surface(const cg_mesh *m, const cg_voxelize_options *o, cg_volume *out, cg_error *err) {
    if (!o || !(o->voxel > 0) || !isfinite(o->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "voxelize: the voxel size must be positive");
    uint32_t *tris = NULL, ntris = 0;
    cg_result r = cg_mesh_triangle_list(m, &tris, NULL, &ntris, err);
    if (r) return r;
    unsigned nt = o->threads ? o->threads : 2;
    if (nt > CG_PARALLEL_MAX) nt = CG_PARALLEL_MAX;
    if (ntris < 4096) nt = 1; /* a thread start costs more than a small mesh */
    surf_ctx s = {m, tris, ntris, o->voxel, {o->origin[0], o->origin[1], o->origin[2]}, nt, NULL, NULL};
    s.vols = calloc(nt, sizeof *s.vols);
    s.res = calloc(nt, sizeof *s.res);
    if (!s.vols || !s.res) {
        free(tris), free(s.vols), free(s.res);
        return cg_error_set(err, CG_ERR_NOMEM, "voxelize: out of memory");
    }
    for (unsigned t = 0; t < nt; t++) {
        cg_volume_init(&s.vols[t], o->voxel, 0, CG_VOL_FOG);
        memcpy(s.vols[t].origin, o->origin, sizeof s.vols[t].origin);
    }
    cg_parallel_run(nt, surf_task, &s);
    free(tris);
    r = CG_OK;
    for (unsigned t = 0; t < nt; t++)
        if (s.res[t]) r = s.res[t];
    /* merge by OR into the first volume, leaf by leaf */
    cg_volume *v = &s.vols[0];
    for (unsigned t = 1; t < nt && !r; t++) {
        const cg_volume *w = &s.vols[t];
        for (uint32_t li = 0; li < w->nleaves && !r; li++) {
            const cg_vol_leaf *l = w->leaves[li];
            cg_vol_leaf *d = cg_volume_touch_leaf(v, l->origin[0], l->origin[1], l->origin[2]);
            if (!d) {
                r = CG_ERR_NOMEM;
                break;
            }
            for (int q = 0; q < 8; q++) d->active[q] |= l->active[q];
            for (unsigned q = 0; q < CG_VOL_LEAF_VOXELS; q++)
                if (cg_vol_leaf_is_active(l, q)) d->v[q] = 1.0f;
        }
    }
    for (unsigned t = 1; t < nt; t++) cg_volume_free(&s.vols[t]);
    if (r) {
        cg_volume_free(v);
        free(s.vols), free(s.res);
        return cg_error_set(err, r, "voxelize: out of memory");
    }
    snprintf(v->name, sizeof v->name, "occupancy");
    if (out->nleaves || out->nnodes) cg_volume_free(out);
    cg_volume_move(out, v);
    free(s.vols), free(s.res);
    return CG_OK;
}

/* ---- counting ------------------------------------------------------------ */

uint64_t cg_voxel_count(const cg_volume *v, int32_t lo[3], int32_t hi[3]) {
    uint64_t n = 0;
    int32_t a[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, b[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    for (uint32_t li = 0; li < v->nleaves; li++) {
        const cg_vol_leaf *l = v->leaves[li];
        /* which local x, y and z hold an occupied voxel: 8 bits each */
        unsigned mx = 0, my = 0, mz = 0, c = 0;
        for (unsigned q = 0; q < CG_VOL_LEAF_VOXELS; q += 8) {
            unsigned row = 0;
            for (unsigned z = 0; z < 8; z++) row |= (unsigned)(l->v[q + z] > 0.5f) << z;
            if (!row) continue;
            c += (unsigned)__builtin_popcount(row);
            mx |= 1u << (q >> 6), my |= 1u << ((q >> 3) & 7), mz |= row;
        }
        if (!c) continue;
        n += c;
        const unsigned m3[3] = {mx, my, mz};
        for (int k = 0; k < 3; k++) {
            int32_t x0 = l->origin[k] + __builtin_ctz(m3[k]), x1 = l->origin[k] + 31 - __builtin_clz(m3[k]);
            a[k] = x0 < a[k] ? x0 : a[k], b[k] = x1 > b[k] ? x1 : b[k];
        }
    }
    for (uint32_t ni = 0; ni < v->nnodes; ni++) {
        const cg_vol_node *nd = v->nodes[ni];
        for (unsigned q = 0; q < CG_VOL_NODE_SLOTS; q++) {
            if (((nd->child[q >> 6] >> (q & 63)) & 1u) || !(nd->tile[q] > 0.5f)) continue;
            int32_t x[3] = {nd->origin[0] + 8 * (int32_t)(q >> 6), nd->origin[1] + 8 * (int32_t)((q >> 3) & 7),
                            nd->origin[2] + 8 * (int32_t)(q & 7)};
            for (int k = 0; k < 3; k++) a[k] = x[k] < a[k] ? x[k] : a[k], b[k] = x[k] + 7 > b[k] ? x[k] + 7 : b[k];
            n += 512;
        }
    }
    if (n && lo) memcpy(lo, a, sizeof a);
    if (n && hi) memcpy(hi, b, sizeof b);
    return n;
}
