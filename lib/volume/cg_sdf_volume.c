/* cg_sdf_volume.c - signed distance functions <-> volumes (see
 * cg_sdf_volume.h). */
#include "cg_sdf_volume.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cg_parallel.h"

typedef struct block { int32_t o[3]; } block;

typedef struct sample_job {
    const cg_sdf *s;
    cg_volume *v;
    double band;  /* world */
} sample_job;

static void sample_leaves(void *ctx, unsigned t, size_t b, size_t e) {
    (void)t;
    sample_job *j = ctx;
    double pts[3 * 64], val[64];
    float bg = j->v->background;
    for (size_t li = b; li < e; li++) {
        cg_vol_leaf *l = j->v->leaves[li];
        /* 8 rows of 8 at a time through the batch evaluator */
        for (unsigned base = 0; base < CG_VOL_LEAF_VOXELS; base += 64) {
            for (unsigned q = 0; q < 64; q++) {
                unsigned o = base + q;
                pts[3 * q] = (l->origin[0] + (int)(o >> 6)) * j->v->voxel;
                pts[3 * q + 1] = (l->origin[1] + (int)((o >> 3) & 7)) * j->v->voxel;
                pts[3 * q + 2] = (l->origin[2] + (int)(o & 7)) * j->v->voxel;
            }
            cg_sdf_eval_many(j->s, pts, 64, val);
            for (unsigned q = 0; q < 64; q++) {
                unsigned o = base + q;
                double d = val[q];
                if (!isfinite(d)) d = d < 0 ? -bg : bg; /* NaN never reaches a voxel: outside */
                int on = fabs(d) < j->band;
                cg_vol_leaf_set_active(l, o, on);
                l->v[o] = on ? (float)d : (d < 0 ? -bg : bg);
            }
        }
    }
}

cg_result cg_volume_from_sdf(const cg_sdf *s, const cg_sdf_volume_options *o, cg_volume *out, cg_error *err) {
    if (!(o->voxel > 0) || !isfinite(o->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "voxel size must be a positive number");
    cg_result rc = cg_sdf_check(s, err);
    if (rc) return rc;
    double band = o->band > 0 ? o->band : 3;
    double lo[3], hi[3];
    if (o->have_bounds) {
        memcpy(lo, o->lo, sizeof lo);
        memcpy(hi, o->hi, sizeof hi);
    } else if (!cg_sdf_bounds(s, lo, hi)) {
        return cg_error_set(err, CG_ERR_INVALID, "the expression is unbounded (a plane or a complement): give a box");
    }
    cg_volume_init(out, o->voxel, (float)(band * o->voxel), CG_VOL_LEVEL_SET);
    if (!(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2])) return CG_OK; /* empty */
    int32_t b0[3], b1[3];
    double nblocks = 1;
    for (int k = 0; k < 3; k++) {
        double a = floor(lo[k] / o->voxel - band - 1), z = ceil(hi[k] / o->voxel + band + 1);
        if (!(fabs(a) < 8e6 && fabs(z) < 8e6))
            return cg_error_set(err, CG_ERR_INVALID, "the box reaches more than 8 million voxels from the origin");
        b0[k] = cg_vol_floor8((int32_t)a);
        b1[k] = cg_vol_floor8((int32_t)z);
        nblocks *= (b1[k] - b0[k]) / 8 + 1;
    }
    uint64_t cap = o->max_memory ? o->max_memory : (uint64_t)4 << 30;
    /* the blocks themselves are cheap (one evaluation each); the leaves of
     * the band are bounded by the box's surface blocks times the band */
    double worst = nblocks * 16 + fmin(nblocks, 6 * pow(nblocks, 2.0 / 3.0) * (2 * band / 8 + 2)) * sizeof(cg_vol_leaf);
    if (worst > (double)cap)
        return cg_error_set(err, CG_ERR_INVALID, "the volume would need about %.1f GiB (limit %.1f GiB): use a coarser voxel",
                            worst / 1073741824.0, cap / 1073741824.0);
    double margin = band + 3.5 * sqrt(3.0) + 1e-6;
    if (!cg_sdf_is_exact(s)) {
        cg_sdf_exactness ex = cg_sdf_node_exactness(s, s->root);
        if (ex == CG_SDF_APPROX) margin *= 2;
    }
    margin *= o->voxel;
    float bg = out->background;
    block *blocks = NULL;
    size_t nb = 0, capb = 0;
    for (int32_t x = b0[0]; x <= b1[0]; x += 8)
        for (int32_t y = b0[1]; y <= b1[1]; y += 8)
            for (int32_t z = b0[2]; z <= b1[2]; z += 8) {
                double c[3] = {(x + 3.5) * o->voxel, (y + 3.5) * o->voxel, (z + 3.5) * o->voxel};
                double d = cg_sdf_eval(s, c);
                if (!isfinite(d)) d = INFINITY;
                if (fabs(d) > margin) {
                    if (d < 0 && cg_volume_set_tile(out, x, y, z, -bg)) goto oom;
                    continue;
                }
                if (nb == capb) {
                    size_t c2 = capb ? 2 * capb : 1024;
                    block *nbk = realloc(blocks, c2 * sizeof *nbk);
                    if (!nbk) goto oom;
                    blocks = nbk, capb = c2;
                }
                blocks[nb++] = (block){{x, y, z}};
            }
    /* the leaves in one piece of memory of their exact size */
    if (nb > UINT32_MAX || cg_volume_reserve(out, (uint32_t)nb)) goto oom;
    for (size_t i = 0; i < nb; i++)
        if (!cg_volume_touch_leaf(out, blocks[i].o[0], blocks[i].o[1], blocks[i].o[2])) goto oom;
    free(blocks);
    blocks = NULL;
    sample_job j = {s, out, band * o->voxel};
    cg_parallel_for(o->threads ? o->threads : 2, out->nleaves, sample_leaves, &j);
    cg_volume_prune(out);
    return CG_OK;
oom:
    free(blocks);
    cg_volume_free(out);
    return cg_error_set(err, CG_ERR_NOMEM, "out of memory sampling the expression");
}

double cg_volume_sample_world(const cg_volume *v, const double p[3]) {
    double x[3];
    cg_volume_world_to_index(v, p, x);
    double f[3];
    int32_t i[3];
    for (int k = 0; k < 3; k++) {
        f[k] = floor(x[k]);
        if (!(fabs(f[k]) < 1e9)) return v->background;
        i[k] = (int32_t)f[k];
    }
    double c[8];
    const cg_vol_leaf *l = cg_volume_find_leaf(v, i[0], i[1], i[2]);
    if (l && (i[0] & 7) < 7 && (i[1] & 7) < 7 && (i[2] & 7) < 7) {
        /* the common case: all 8 corners in one leaf */
        unsigned o = CG_VOL_OFFSET(i[0] & 7, i[1] & 7, i[2] & 7);
        for (int q = 0; q < 8; q++) c[q] = l->v[o + ((q >> 2) & 1) * 64 + ((q >> 1) & 1) * 8 + (q & 1)];
    } else {
        for (int q = 0; q < 8; q++) c[q] = cg_volume_get(v, i[0] + ((q >> 2) & 1), i[1] + ((q >> 1) & 1), i[2] + (q & 1));
    }
    return cg_vol_lerp3(c, x[0] - f[0], x[1] - f[1], x[2] - f[2]);
}

static double field_fn(void *user, const double p[3]) { return cg_volume_sample_world(user, p); }

cg_sdf_field cg_volume_field(const cg_volume *v) {
    cg_sdf_field f;
    memset(&f, 0, sizeof f);
    f.fn = field_fn;
    f.user = (void *)v;
    f.exactness = CG_SDF_BOUND;
    cg_volume_stats st;
    cg_volume_stats_compute(v, &st);
    int32_t lo[3], hi[3];
    if (v->grid_class == CG_VOL_LEVEL_SET && st.interior_voxels && cg_volume_index_bounds(v, lo, hi)) {
        for (int k = 0; k < 3; k++) f.lo[k] = v->origin[k] + lo[k] * v->voxel, f.hi[k] = v->origin[k] + hi[k] * v->voxel;
    } else if (st.active_voxels) {
        for (int k = 0; k < 3; k++)
            f.lo[k] = v->origin[k] + st.active_min[k] * v->voxel, f.hi[k] = v->origin[k] + st.active_max[k] * v->voxel;
    } else {
        for (int k = 0; k < 3; k++) f.lo[k] = 1, f.hi[k] = 0; /* empty */
    }
    return f;
}

cg_result cg_sdf_bind_mesh(cg_sdf *s, uint32_t i, const cg_mesh *m, const cg_sdf_mesh_options *o, cg_volume *field,
                           cg_sdf_mesh_info *info, cg_error *err) {
    if (i >= cg_sdf_external_count(s))
        return cg_error_set(err, CG_ERR_INVALID, "no SDF external %u (%u in all)", i, cg_sdf_external_count(s));
    if (o->dense || o->unsigned_distance)
        return cg_error_set(err, CG_ERR_INVALID, "a mesh in an expression needs a signed narrow band");
    cg_sdf_mesh_options mo = *o;
    /* wide enough that every block the sampler skips is beyond it */
    mo.band = (o->band > 0 ? o->band : 3) + CG_SDF_MESH_MARGIN;
    cg_result rc = cg_sdf_from_mesh(m, &mo, field, info, err);
    if (rc) return rc;
    cg_sdf_field f = cg_volume_field(field);
    return cg_sdf_bind(s, i, &f, err);
}
