/* cg_distance.c - sampled surface-to-surface distances over cg_bvh. */
#include "cg_distance.h"
#include "cg_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_SEED 0x9e3779b97f4a7c15ull
#define MAX_THREADS 8

/* Counter-based generator: sample i's numbers depend on (seed, i) only, so
 * the samples do not change with the thread count. */
static uint64_t splitmix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

static int finite3(const float *p) {
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

cg_result cg_distance_triangulate(const cg_mesh *m, uint32_t **tris, uint32_t *ntris, cg_error *err) {
    return cg_mesh_triangle_list(m, tris, NULL, ntris, err);
}

typedef struct job {
    const float *pos;
    const uint32_t *tris;
    uint32_t ntris;
    const double *cum;      /* cumulative area per triangle (ntris entries) */
    double total;
    const uint32_t *verts;  /* vertices to measure */
    const cg_bvh *b;
    uint64_t seed, nsamples, s0, s1;  /* this job: samples [s0, s1) */
    uint32_t v0, v1;                  /* and verts[v0, v1) */
    double within2;
    int inside;
    /* results */
    double max, sum, sumsq, vsum, vsumsq;
    float max_at[3];
    uint32_t within_count, inside_count;
    uint64_t samples_within, samples_inside;
} job;

static void measure(job *j, const float p[3], uint32_t *hint, double *d2_out) {
    cg_bvh_hit h;
    double d2 = INFINITY;
    if (cg_bvh_closest_point_hint(j->b, p, INFINITY, *hint, &h)) {
        d2 = h.dist2;
        *hint = h.tri;
    }
    double d = sqrt(d2);
    if (d > j->max || (j->max != j->max)) {
        j->max = d;
        memcpy(j->max_at, p, sizeof j->max_at);
    }
    *d2_out = d2;
}

static void run_job(void *arg, unsigned t) {
    job *j = (job *)arg + t;
    uint32_t hint = UINT32_MAX;
    j->max = 0;
    if (j->s1 > j->s0 && j->total > 0) {
        /* first triangle of this stratum range by binary search, then walk */
        double u0 = (double)j->s0 / (double)j->nsamples * j->total;
        uint32_t lo = 0, hi = j->ntris - 1;
        while (lo < hi) {
            uint32_t mid = lo + (hi - lo) / 2;
            if (j->cum[mid] <= u0) lo = mid + 1;
            else hi = mid;
        }
        uint32_t t = lo;
        for (uint64_t i = j->s0; i < j->s1; i++) {
            uint64_t r = splitmix64(j->seed ^ (i * 0xd1b54a32d192ed03ull));
            uint64_t r2 = splitmix64(r);
            double ra = (double)(r >> 11) * 0x1.0p-53, rb = (double)(r2 >> 11) * 0x1.0p-53;
            double rc = (double)(splitmix64(r2) >> 11) * 0x1.0p-53; /* place within the stratum */
            double u = ((double)i + rc) / (double)j->nsamples * j->total;
            while (t + 1 < j->ntris && j->cum[t] <= u) t++;
            const uint32_t *v = j->tris + 3 * (size_t)t;
            const float *a = j->pos + 3 * (size_t)v[0], *b = j->pos + 3 * (size_t)v[1],
                        *c = j->pos + 3 * (size_t)v[2];
            double s = sqrt(ra), wa = 1 - s, wb = s * (1 - rb), wc = s * rb;
            float p[3];
            for (int k = 0; k < 3; k++) p[k] = (float)(wa * a[k] + wb * b[k] + wc * c[k]);
            double d2;
            measure(j, p, &hint, &d2);
            if (d2 <= j->within2) j->samples_within++;
            else if (j->inside && cg_bvh_inside(j->b, p)) j->samples_inside++;
            j->sum += sqrt(d2);
            j->sumsq += d2;
        }
    }
    hint = UINT32_MAX;
    for (uint32_t i = j->v0; i < j->v1; i++) {
        double d2;
        measure(j, j->pos + 3 * (size_t)j->verts[i], &hint, &d2);
        j->vsum += sqrt(d2);
        j->vsumsq += d2;
        if (d2 <= j->within2) j->within_count++;
        else if (j->inside && cg_bvh_inside(j->b, j->pos + 3 * (size_t)j->verts[i])) j->inside_count++;
    }
}

cg_result cg_distance_one_sided(const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                                const cg_bvh *b, double within, const cg_distance_options *opt,
                                cg_distance_side *out, cg_error *err) {
    cg_distance_options o = opt ? *opt : (cg_distance_options){0};
    memset(out, 0, sizeof *out);
    uint64_t ns = o.no_samples ? 0 : (o.samples ? o.samples : CG_DISTANCE_DEFAULT_SAMPLES);
    int threads = o.threads > 0 ? (o.threads > MAX_THREADS ? MAX_THREADS : o.threads) : 2;
    double *cum = malloc((size_t)(ntris ? ntris : 1) * sizeof *cum);
    uint8_t *used = calloc(nv ? nv : 1, 1);
    uint32_t *verts = malloc((size_t)(nv ? nv : 1) * sizeof *verts);
    if (!cum || !used || !verts) {
        free(cum); free(used); free(verts);
        return cg_error_set(err, CG_ERR_NOMEM, "distance: out of memory for %u triangles", ntris);
    }
    /* cumulative area; unusable triangles get zero area so no sample lands there */
    double total = 0;
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *v = tris + 3 * (size_t)t;
        double ar = 0;
        if (v[0] < nv && v[1] < nv && v[2] < nv) {
            const float *a = pos + 3 * (size_t)v[0], *bb = pos + 3 * (size_t)v[1], *c = pos + 3 * (size_t)v[2];
            if (finite3(a) && finite3(bb) && finite3(c)) {
                double e1[3] = {(double)bb[0] - a[0], (double)bb[1] - a[1], (double)bb[2] - a[2]};
                double e2[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
                double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2],
                       z = e1[0] * e2[1] - e1[1] * e2[0];
                ar = 0.5 * sqrt(x * x + y * y + z * z);
                if (!isfinite(ar)) ar = 0;
                used[v[0]] = used[v[1]] = used[v[2]] = 1;
            }
        }
        total += ar;
        cum[t] = total;
    }
    uint32_t nverts = 0;
    if (!o.no_vertices)
        for (uint32_t v = 0; v < nv; v++)
            if (used[v]) verts[nverts++] = v;
    free(used);
    if (!(total > 0)) ns = 0;
    job jobs[MAX_THREADS];
    for (int k = 0; k < threads; k++) {
        job *j = &jobs[k];
        memset(j, 0, sizeof *j);
        j->pos = pos; j->tris = tris; j->ntris = ntris; j->cum = cum; j->total = total;
        j->verts = verts; j->b = b;
        j->seed = o.seed ? o.seed : DEFAULT_SEED;
        j->nsamples = ns;
        j->s0 = ns * (uint64_t)k / (uint64_t)threads;
        j->s1 = ns * (uint64_t)(k + 1) / (uint64_t)threads;
        j->v0 = (uint32_t)((uint64_t)nverts * (uint64_t)k / (uint64_t)threads);
        j->v1 = (uint32_t)((uint64_t)nverts * (uint64_t)(k + 1) / (uint64_t)threads);
        j->within2 = within * within;
        j->inside = o.inside;
    }
    cg_parallel_run((unsigned)threads, run_job, jobs);
    double sum = 0, sumsq = 0, vsum = 0, vsumsq = 0;
    for (int k = 0; k < threads; k++) {
        job *j = &jobs[k];
        if (k == 0 || j->max > out->max) {
            out->max = j->max;
            memcpy(out->max_at, j->max_at, sizeof out->max_at);
        }
        sum += j->sum; sumsq += j->sumsq; vsum += j->vsum; vsumsq += j->vsumsq;
        out->vertices_within += j->within_count;
        out->vertices_inside += j->inside_count;
        out->samples_within += j->samples_within;
        out->samples_inside += j->samples_inside;
    }
    out->samples = ns;
    out->vertices = nverts;
    if (ns) {
        out->mean = sum / (double)ns;
        out->rms = sqrt(sumsq / (double)ns);
    } else if (nverts) {
        out->mean = vsum / nverts;
        out->rms = sqrt(vsumsq / nverts);
    }
    if (!b->nnodes && (ns || nverts)) out->max = out->mean = out->rms = INFINITY;
    free(cum);
    free(verts);
    return CG_OK;
}

/* bbox of the finite vertices used by triangles; returns 0 when none */
static int used_bbox(const float *pos, uint32_t nv, const uint32_t *tris, uint32_t nt, double mn[3],
                     double mx[3]) {
    int any = 0;
    for (int k = 0; k < 3; k++) { mn[k] = INFINITY; mx[k] = -INFINITY; }
    for (size_t i = 0; i < 3 * (size_t)nt; i++) {
        if (tris[i] >= nv) continue;
        const float *p = pos + 3 * (size_t)tris[i];
        if (!finite3(p)) continue;
        any = 1;
        for (int k = 0; k < 3; k++) {
            if (p[k] < mn[k]) mn[k] = p[k];
            if (p[k] > mx[k]) mx[k] = p[k];
        }
    }
    return any;
}

static double diag(const double mn[3], const double mx[3]) {
    double d = 0;
    for (int k = 0; k < 3; k++) d += (mx[k] - mn[k]) * (mx[k] - mn[k]);
    return sqrt(d);
}

static double tri_area_sum(const float *pos, uint32_t nv, const uint32_t *tris, uint32_t nt) {
    double s = 0;
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t *v = tris + 3 * (size_t)t;
        if (v[0] >= nv || v[1] >= nv || v[2] >= nv) continue;
        const float *a = pos + 3 * (size_t)v[0], *b = pos + 3 * (size_t)v[1], *c = pos + 3 * (size_t)v[2];
        double e1[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
        double e2[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
        double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2], z = e1[0] * e2[1] - e1[1] * e2[0];
        double ar = 0.5 * sqrt(x * x + y * y + z * z);
        if (isfinite(ar)) s += ar;
    }
    return s;
}

cg_result cg_distance_meshes(const cg_mesh *a, const cg_mesh *b, const cg_distance_options *opt,
                             cg_distance_result *out, cg_error *err) {
    cg_distance_options o = opt ? *opt : (cg_distance_options){0};
    memset(out, 0, sizeof *out);
    uint32_t *ta = NULL, *tb = NULL, na = 0, nb = 0;
    cg_bvh ba = {0}, bb = {0};
    cg_bvh_options bo = {.threads = o.threads};
    cg_result rc = cg_distance_triangulate(a, &ta, &na, err);
    if (rc == CG_OK) rc = cg_distance_triangulate(b, &tb, &nb, err);
    if (rc == CG_OK) rc = cg_bvh_build(&ba, a->pos, a->nv, ta, na, &bo, err);
    if (rc == CG_OK) rc = cg_bvh_build(&bb, b->pos, b->nv, tb, nb, &bo, err);
    if (rc == CG_OK) {
        double amn[3], amx[3], bmn[3], bmx[3];
        int ha = used_bbox(a->pos, a->nv, ta, na, amn, amx);
        int hb = used_bbox(b->pos, b->nv, tb, nb, bmn, bmx);
        out->diagonal = ha ? diag(amn, amx) : 0;
        if (ha && hb) {
            double umn[3], umx[3];
            for (int k = 0; k < 3; k++) {
                umn[k] = fmin(amn[k], bmn[k]);
                umx[k] = fmax(amx[k], bmx[k]);
            }
            out->diagonal_union = diag(umn, umx);
        } else {
            out->diagonal_union = ha ? out->diagonal : hb ? diag(bmn, bmx) : 0;
        }
        out->within = (o.within > 0 ? o.within : 0.01) * out->diagonal;
        out->area_a = tri_area_sum(a->pos, a->nv, ta, na);
        out->area_b = tri_area_sum(b->pos, b->nv, tb, nb);
        rc = cg_distance_one_sided(a->pos, a->nv, ta, na, &bb, out->within, &o, &out->ab, err);
    }
    if (rc == CG_OK) rc = cg_distance_one_sided(b->pos, b->nv, tb, nb, &ba, out->within, &o, &out->ba, err);
    if (rc == CG_OK) {
        out->hausdorff = fmax(out->ab.max, out->ba.max);
        if (isinf(out->ab.max) || isinf(out->ba.max)) out->hausdorff = INFINITY;
        /* pool the two sides, weighted by the number of points each measured */
        double wa = (double)(out->ab.samples ? out->ab.samples : out->ab.vertices);
        double wb = (double)(out->ba.samples ? out->ba.samples : out->ba.vertices);
        if (wa + wb > 0) {
            out->mean = (out->ab.mean * wa + out->ba.mean * wb) / (wa + wb);
            out->rms = sqrt((out->ab.rms * out->ab.rms * wa + out->ba.rms * out->ba.rms * wb) / (wa + wb));
        }
    }
    cg_bvh_free(&ba);
    cg_bvh_free(&bb);
    free(ta);
    free(tb);
    return rc;
}

static cg_result fraction_of(const cg_mesh *ref, const cg_mesh *m, double tol, int inside, double *fraction,
                             cg_error *err) {
    *fraction = 0;
    cg_bvh b;
    cg_result rc = cg_bvh_build_mesh(&b, m, NULL, err);
    if (rc != CG_OK) return rc;
    cg_distance_options dop = {.no_samples = 1, .inside = inside};
    cg_distance_side sd;
    memset(&sd, 0, sizeof sd);
    rc = cg_distance_one_sided(ref->pos, ref->nv, ref->corners, ref->nf, &b, tol, &dop, &sd, err);
    if (rc == CG_OK && sd.vertices) *fraction = (double)(sd.vertices_within + sd.vertices_inside) / sd.vertices;
    cg_bvh_free(&b);
    return rc;
}

cg_result cg_distance_fraction_within(const cg_mesh *ref, const cg_mesh *m, double tol, double *fraction,
                                      cg_error *err) {
    return fraction_of(ref, m, tol, 0, fraction, err);
}

cg_result cg_distance_fraction_kept(const cg_mesh *ref, const cg_mesh *m, double tol, double *fraction,
                                    cg_error *err) {
    return fraction_of(ref, m, tol, 1, fraction, err);
}
