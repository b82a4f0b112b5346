/* cg_geom.c - normals, bbox, area, volume and transforms over plain arrays. */
#include "cg_geom.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline uint32_t face_start(const uint32_t *offsets, uint32_t f) {
    return offsets ? offsets[f] : 3u * f;
}
static inline uint32_t face_size(const uint32_t *offsets, uint32_t f) {
    return offsets ? offsets[f + 1] - offsets[f] : 3u;
}

/* Sum of fan cross products about the first corner: the same vector as
 * Newell's formula, with less cancellation far from the origin. */
void cg_face_area_vector(const float *pos, const uint32_t *corners, const uint32_t *offsets,
                         uint32_t f, double out[3]) {
    const uint32_t *c = corners + face_start(offsets, f);
    uint32_t n = face_size(offsets, f);
    double nx = 0, ny = 0, nz = 0;
    if (n >= 3) {
        const float *p0 = pos + 3 * (size_t)c[0];
        const float *p1 = pos + 3 * (size_t)c[1];
        double ax = (double)p1[0] - p0[0], ay = (double)p1[1] - p0[1], az = (double)p1[2] - p0[2];
        for (uint32_t i = 2; i < n; i++) {
            const float *p2 = pos + 3 * (size_t)c[i];
            double bx = (double)p2[0] - p0[0], by = (double)p2[1] - p0[1], bz = (double)p2[2] - p0[2];
            nx += ay * bz - az * by;
            ny += az * bx - ax * bz;
            nz += ax * by - ay * bx;
            ax = bx; ay = by; az = bz;
        }
    }
    out[0] = nx; out[1] = ny; out[2] = nz;
}

static int unit3(double v[3]) {
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 0.0) || !isfinite(len)) {
        v[0] = v[1] = v[2] = 0.0;
        return 0;
    }
    v[0] /= len; v[1] /= len; v[2] /= len;
    return 1;
}

void cg_face_normals(const float *pos, const uint32_t *corners, const uint32_t *offsets,
                     uint32_t nf, float *out) {
    for (uint32_t f = 0; f < nf; f++) {
        double n[3];
        cg_face_area_vector(pos, corners, offsets, f, n);
        unit3(n);
        out[3 * (size_t)f] = (float)n[0];
        out[3 * (size_t)f + 1] = (float)n[1];
        out[3 * (size_t)f + 2] = (float)n[2];
    }
}

cg_result cg_vertex_normals_angle_weighted(const float *pos, uint32_t nv, const uint32_t *corners,
                                           const uint32_t *offsets, uint32_t nf, unsigned flags,
                                           float *out, cg_error *err) {
    double *acc = calloc(nv ? (size_t)nv * 3 : 1, sizeof *acc);
    uint32_t *remap = NULL;
    if (!acc) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", nv);
    if (!(flags & CG_NORMALS_NO_WELD)) {
        remap = malloc((nv ? nv : 1) * sizeof *remap);
        if (!remap) {
            free(acc);
            return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", nv);
        }
        cg_weld_exact(pos, nv, remap);
    }
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = corners + face_start(offsets, f);
        uint32_t n = face_size(offsets, f);
        double fn[3];
        cg_face_area_vector(pos, corners, offsets, f, fn);
        if (n < 3 || !unit3(fn)) continue;
        for (uint32_t i = 0; i < n; i++) {
            const float *p = pos + 3 * (size_t)c[i];
            const float *a = pos + 3 * (size_t)c[i ? i - 1 : n - 1];
            const float *b = pos + 3 * (size_t)c[i + 1 < n ? i + 1 : 0];
            double u[3] = {(double)a[0] - p[0], (double)a[1] - p[1], (double)a[2] - p[2]};
            double v[3] = {(double)b[0] - p[0], (double)b[1] - p[1], (double)b[2] - p[2]};
            double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
            /* atan2 is accurate for angles near 0 and pi, unlike acos of the dot. */
            double ang = atan2(sqrt(cx * cx + cy * cy + cz * cz), u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
            uint32_t w = remap ? remap[c[i]] : c[i];
            acc[3 * (size_t)w] += ang * fn[0];
            acc[3 * (size_t)w + 1] += ang * fn[1];
            acc[3 * (size_t)w + 2] += ang * fn[2];
        }
    }
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t w = remap ? remap[v] : v;
        double n[3] = {acc[3 * (size_t)w], acc[3 * (size_t)w + 1], acc[3 * (size_t)w + 2]};
        unit3(n);
        out[3 * (size_t)v] = (float)n[0];
        out[3 * (size_t)v + 1] = (float)n[1];
        out[3 * (size_t)v + 2] = (float)n[2];
    }
    free(remap);
    free(acc);
    return CG_OK;
}

uint32_t cg_bbox(const float *pos, uint32_t nv, float min[3], float max[3]) {
    uint32_t count = 0;
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (uint32_t v = 0; v < nv; v++) {
        const float *p = pos + 3 * (size_t)v;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) continue;
        for (int k = 0; k < 3; k++) {
            if (!count || p[k] < lo[k]) lo[k] = p[k];
            if (!count || p[k] > hi[k]) hi[k] = p[k];
        }
        count++;
    }
    for (int k = 0; k < 3; k++) { min[k] = lo[k]; max[k] = hi[k]; }
    return count;
}

double cg_area(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf) {
    double sum = 0.0;
    for (uint32_t f = 0; f < nf; f++) {
        double n[3];
        cg_face_area_vector(pos, corners, offsets, f, n);
        sum += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return sum;
}

double cg_signed_volume(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf) {
    double sum = 0.0;
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = corners + face_start(offsets, f);
        uint32_t n = face_size(offsets, f);
        if (n < 3) continue;
        const float *a = pos + 3 * (size_t)c[0];
        for (uint32_t i = 1; i + 1 < n; i++) {
            const float *b = pos + 3 * (size_t)c[i];
            const float *d = pos + 3 * (size_t)c[i + 1];
            double cx = (double)b[1] * d[2] - (double)b[2] * d[1];
            double cy = (double)b[2] * d[0] - (double)b[0] * d[2];
            double cz = (double)b[0] * d[1] - (double)b[1] * d[0];
            sum += a[0] * cx + a[1] * cy + a[2] * cz;
        }
    }
    return sum / 6.0;
}

uint32_t cg_mesh_bbox(const cg_mesh *m, float min[3], float max[3]) {
    return cg_bbox(m->pos, m->nv, min, max);
}

double cg_mesh_area(const cg_mesh *m) { return cg_area(m->pos, m->corners, m->offsets, m->nf); }

double cg_mesh_signed_volume(const cg_mesh *m) {
    return cg_signed_volume(m->pos, m->corners, m->offsets, m->nf);
}

cg_result cg_mesh_compute_normals(cg_mesh *m, unsigned flags, cg_error *err) {
    if (!m->nrm) {
        m->nrm = malloc((m->nv ? (size_t)m->nv : 1) * 3 * sizeof(float));
        if (!m->nrm) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", m->nv);
    }
    return cg_vertex_normals_angle_weighted(m->pos, m->nv, m->corners, m->offsets, m->nf, flags, m->nrm, err);
}

void cg_mesh_transform(cg_mesh *m, const cg_mat4 *t) {
    const double *a = t->m;
    int projective = a[3] != 0.0 || a[7] != 0.0 || a[11] != 0.0 || a[15] != 1.0;
    cg_mat4_transform_points_f(t, m->pos, m->nv, projective);
    if (m->nrm) cg_mat4_transform_normals_f(t, m->nrm, m->nv);
}

int cg_mesh_transform_flips(const cg_mat4 *t) {
    const double *a = t->m;
    double det = a[0] * (a[5] * a[10] - a[9] * a[6]) - a[4] * (a[1] * a[10] - a[9] * a[2]) +
                 a[8] * (a[1] * a[6] - a[5] * a[2]);
    return det < 0.0;
}
