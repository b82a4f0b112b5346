/* cg_geom.c - normals, bbox, area, volume and transforms over plain arrays. */
#include "cg_alloc_internal.h"
#include "cg_geom.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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


/* atan2(y, x) for y >= 0 in float, within ~2e-7 rad: reduce to [0, 1],
 * then by pi/6 to |t| <= tan(pi/12), where five Taylor terms suffice. */
static inline float atan2_pos(float y, float x) {
    float ax = fabsf(x), mx = ax > y ? ax : y, mn = ax > y ? y : ax;
    if (!(mx > 0)) return 0;
    float t = mn / mx, base = 0;
    if (t > 0.26794919f) { /* 2 - sqrt 3 */
        t = (t * 1.7320508f - 1.0f) / (t + 1.7320508f);
        base = 0.52359878f;
    }
    float t2 = t * t;
    float a = base + t * (1.0f + t2 * (-1.0f / 3 + t2 * (1.0f / 5 + t2 * (-1.0f / 7 + t2 * (1.0f / 9)))));
    if (y > ax) a = 1.57079633f - a;
    return x < 0 ? 3.14159265f - a : a;
}

#if defined(__SSE2__)
/* atan2_pos of (y, x0), (y, x1), (y, x2) at once: the same operations
 * lane by lane, branches turned into selects (y > 0 here). */
static inline void atan2_pos3(float y, float x0, float x1, float x2, float out[4]) {
    const __m128 sign = _mm_set1_ps(-0.0f);
    __m128 x = _mm_set_ps(x2, x2, x1, x0), yv = _mm_set1_ps(y);
    __m128 ax = _mm_andnot_ps(sign, x);
    __m128 mx = _mm_max_ps(ax, yv), mn = _mm_min_ps(ax, yv);
    __m128 t = _mm_div_ps(mn, mx);
    const __m128 r3 = _mm_set1_ps(1.7320508f);
    __m128 tr = _mm_div_ps(_mm_sub_ps(_mm_mul_ps(t, r3), _mm_set1_ps(1.0f)), _mm_add_ps(t, r3));
    __m128 big = _mm_cmpgt_ps(t, _mm_set1_ps(0.26794919f));
    t = _mm_or_ps(_mm_and_ps(big, tr), _mm_andnot_ps(big, t));
    __m128 base = _mm_and_ps(big, _mm_set1_ps(0.52359878f));
    __m128 t2 = _mm_mul_ps(t, t);
    __m128 p = _mm_add_ps(_mm_set1_ps(-1.0f / 7), _mm_mul_ps(t2, _mm_set1_ps(1.0f / 9)));
    p = _mm_add_ps(_mm_set1_ps(1.0f / 5), _mm_mul_ps(t2, p));
    p = _mm_add_ps(_mm_set1_ps(-1.0f / 3), _mm_mul_ps(t2, p));
    p = _mm_add_ps(_mm_set1_ps(1.0f), _mm_mul_ps(t2, p));
    __m128 a = _mm_add_ps(base, _mm_mul_ps(t, p));
    __m128 sw = _mm_cmpgt_ps(yv, ax);
    a = _mm_or_ps(_mm_and_ps(sw, _mm_sub_ps(_mm_set1_ps(1.57079633f), a)), _mm_andnot_ps(sw, a));
    __m128 neg = _mm_cmplt_ps(x, _mm_setzero_ps());
    a = _mm_or_ps(_mm_and_ps(neg, _mm_sub_ps(_mm_set1_ps(3.14159265f), a)), _mm_andnot_ps(neg, a));
    _mm_storeu_ps(out, a);
}
#endif

typedef struct nrm_job {
    const float *pos;
    const uint32_t *corners, *remap;
    uint32_t f0, f1, v0, v1;
    float *acc, *acc2, *out;
} nrm_job;

/* Triangles f0..f1: angle-weighted unit face normals into acc.  The three
 * corner angles share |e1 x e2| = 2 * area, so each is one atan2 of it and
 * a dot product. */
static void nrm_faces(void *p, unsigned t) {
    nrm_job *j = (nrm_job *)p + t;
    const float *pos = j->pos;
    float *acc = j->acc;
    for (uint32_t f = j->f0; f < j->f1; f++) {
        const uint32_t *c = j->corners + 3 * (size_t)f;
        const float *a = pos + 3 * (size_t)c[0], *b = pos + 3 * (size_t)c[1], *d = pos + 3 * (size_t)c[2];
        float e0[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}; /* a -> b */
        float e1[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]}; /* b -> d */
        float e2[3] = {a[0] - d[0], a[1] - d[1], a[2] - d[2]}; /* d -> a */
        float n[3] = {e0[1] * e1[2] - e0[2] * e1[1], e0[2] * e1[0] - e0[0] * e1[2], e0[0] * e1[1] - e0[1] * e1[0]};
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(len > 0) || !isfinite(len)) continue;
        float il = 1.0f / len;
        n[0] *= il, n[1] *= il, n[2] *= il;
        float c0 = -(e0[0] * e2[0] + e0[1] * e2[1] + e0[2] * e2[2]);
        float c1 = -(e0[0] * e1[0] + e0[1] * e1[1] + e0[2] * e1[2]);
        float c2 = -(e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]);
        float w[4];
#if defined(__SSE2__)
        atan2_pos3(len, c0, c1, c2, w);
#else
        w[0] = atan2_pos(len, c0), w[1] = atan2_pos(len, c1), w[2] = atan2_pos(len, c2);
#endif
        for (int k = 0; k < 3; k++) {
            uint32_t v = j->remap ? j->remap[c[k]] : c[k];
            float *o = acc + 3 * (size_t)v;
            o[0] += w[k] * n[0], o[1] += w[k] * n[1], o[2] += w[k] * n[2];
        }
    }
}

/* Vertices v0..v1: sum the per-thread accumulators, normalise. */
static void nrm_verts(void *p, unsigned t) {
    nrm_job *j = (nrm_job *)p + t;
    for (uint32_t v = j->v0; v < j->v1; v++) {
        uint32_t w = j->remap ? j->remap[v] : v;
        const float *a = j->acc + 3 * (size_t)w;
        float n[3] = {a[0], a[1], a[2]};
        if (j->acc2) {
            const float *b = j->acc2 + 3 * (size_t)w;
            n[0] += b[0], n[1] += b[1], n[2] += b[2];
        }
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        float il = len > 0 && isfinite(len) ? 1.0f / len : 0.0f;
        float *o = j->out + 3 * (size_t)v;
        o[0] = n[0] * il, o[1] = n[1] * il, o[2] = n[2] * il;
    }
}

/* Triangle meshes: float arithmetic, two threads over the faces (each its
 * own accumulator, summed per vertex).  Returns 0 when out of memory. */
static int normals_triangles(const float *pos, uint32_t nv, const uint32_t *corners, uint32_t nf,
                             const uint32_t *remap, float *out) {
    int nt = nf >= 50000 ? 2 : 1;
    size_t na = (size_t)(nv ? nv : 1) * 3;
    float *acc = calloc(na * nt, sizeof *acc);
    if (!acc) return 0;
    cg_hint_huge(acc, na * nt * sizeof *acc);
    nrm_job jb[2];
    for (int t = 0; t < nt; t++)
        jb[t] = (nrm_job){pos, corners, remap, (uint32_t)((uint64_t)nf * t / nt), (uint32_t)((uint64_t)nf * (t + 1) / nt),
                          (uint32_t)((uint64_t)nv * t / nt), (uint32_t)((uint64_t)nv * (t + 1) / nt),
                          acc + na * t, nt > 1 ? acc + na * (1 - t) : NULL, out};
    cg_parallel_run((unsigned)nt, nrm_faces, jb);
    cg_parallel_run((unsigned)nt, nrm_verts, jb);
    free(acc);
    return 1;
}

cg_result cg_vertex_normals_angle_weighted(const float *pos, uint32_t nv, const uint32_t *corners,
                                           const uint32_t *offsets, uint32_t nf, unsigned flags,
                                           float *out, cg_error *err) {
    uint32_t *remap = NULL;
    if (!(flags & CG_NORMALS_NO_WELD)) {
        remap = malloc((nv ? nv : 1) * sizeof *remap);
        if (!remap) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", nv);
        cg_weld_exact(pos, nv, remap);
    }
    if (!offsets) {
        int ok = normals_triangles(pos, nv, corners, nf, remap, out);
        free(remap);
        return ok ? CG_OK : cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", nv);
    }
    double *acc = calloc(nv ? (size_t)nv * 3 : 1, sizeof *acc);
    if (!acc) {
        free(remap);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", nv);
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
        size_t n = (m->nv ? (size_t)m->nv : 1) * 3 * sizeof(float);
        m->nrm = malloc(n);
        if (!m->nrm) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for normals of %u vertices", m->nv);
        cg_hint_huge(m->nrm, n);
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
