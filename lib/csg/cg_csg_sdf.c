/* cg_csg_sdf.c - mesh booleans through signed distance fields (see
 * cg_csg_sdf.h): the meshes' bands (cg_sdf_bind_mesh), the expression
 * sampled (cg_volume_from_sdf), its zero set contoured (cg_volume_contour). */
#include "cg_csg_sdf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cg_contour.h"
#include "cg_parallel.h"
#include "cg_sdf_mesh.h"
#include "cg_sdf_volume.h"
#include "cg_volume.h"

/* The band the expression is sampled with (voxels): all marching cubes
 * needs is the sign on both sides of the surface. */
#define RESULT_BAND 3.0

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static unsigned thread_count(int threads) {
    long n = threads > 0 ? threads : sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1) n = 1;
    if (n > CG_PARALLEL_MAX) n = CG_PARALLEL_MAX;
    return (unsigned)n;
}

/* NULL when the band of a mesh (info mi, volume v) has an inside to
 * combine; else why not, in buf.  The sign is the generalized winding
 * number's (inside: w > 1/2).  A closed mesh has w in {0, 1} off its
 * surface, -1 inside when it faces inward.  A flat open sheet has
 * |w| < 1/2 everywhere: no voxel inside, whichever way it faces; a bent
 * one whose faces look into its hollow likewise (measured on paraboloid
 * sheets of every depth).  Facing out of its hollow, a bent sheet is a
 * bowl whose hollow, capped across the rim, is inside (w > 1/2 there), as
 * for a ball with a hole or a scan with holes: those are used.  The
 * ambiguous-voxel count does not tell the two apart (a bowl has more such
 * voxels, relative to its band, than a flat sheet); the inside does. */
static const char *no_volume(const cg_sdf_mesh_info *mi, const cg_volume *v, char *buf, size_t n) {
    if (!mi->triangles) return "no usable triangle";
    cg_volume_stats st;
    cg_volume_stats_compute(v, &st);
    if (st.interior_voxels) return NULL;
    if (mi->boundary_edges)
        snprintf(buf, n, "an open sheet (%u boundary edge%s) whose winding number exceeds 1/2 nowhere: nothing is inside",
                 mi->boundary_edges, mi->boundary_edges == 1 ? "" : "s");
    else
        snprintf(buf, n, "a closed surface whose winding number exceeds 1/2 nowhere (facing inward?): nothing is inside");
    return buf;
}

/* A progress report of a step that has none of its own. */
static void forward(const cg_csg_sdf_options *o, const char *what, double f) {
    if (o->progress) o->progress(o->progress_user, what, f);
}

cg_result cg_csg_sdf(cg_sdf *expr, const cg_mesh *const *meshes, uint32_t n, const cg_csg_sdf_options *o, cg_mesh *out,
                     cg_csg_sdf_info *info, cg_error *err) {
    double t0 = now();
    if (info) memset(info, 0, sizeof *info);
    if (!out) return cg_error_set(err, CG_ERR_INVALID, "no output mesh");
    cg_mesh_free(out);
    if (!expr || !expr->finished)
        return cg_error_set(err, CG_ERR_INVALID, "the expression is not finished (cg_sdf_parse or cg_sdf_finish)");
    if (!o || !(o->voxel > 0) || !isfinite(o->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "voxel size must be a positive number, got %g", o ? o->voxel : NAN);
    uint32_t next = cg_sdf_external_count(expr);
    if (n != next)
        return cg_error_set(err, CG_ERR_INVALID, "the expression names %u mesh%s, %u given", next, next == 1 ? "" : "es", n);
    for (uint32_t i = 0; i < n; i++)
        if (!meshes || !meshes[i])
            return cg_error_set(err, CG_ERR_INVALID, "mesh %u '%s' is missing (NULL)", i, cg_sdf_external_name(expr, i));
    unsigned threads = thread_count(o->threads);
    uint64_t cap = o->max_memory ? o->max_memory : UINT64_MAX, used = 0;

    cg_volume *fields = calloc(n ? n : 1, sizeof *fields), result;
    if (!fields) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    cg_volume_init(&result, o->voxel, 1, CG_VOL_LEVEL_SET);
    cg_result rc = CG_OK;
    uint32_t triangles = 0;
    for (uint32_t i = 0; i < n; i++) {
        const char *name = cg_sdf_external_name(expr, i);
        cg_volume_init(&fields[i], o->voxel, 1, CG_VOL_LEVEL_SET);
        if (used >= cap) {
            rc = cg_error_set(err, CG_ERR_INVALID, "mesh %u '%s': the bands so far take the whole memory limit (%.1f GiB)", i,
                              name, cap / 1073741824.0);
            break;
        }
        cg_sdf_mesh_options mo;
        memset(&mo, 0, sizeof mo);
        mo.voxel = o->voxel, mo.band = RESULT_BAND, mo.threads = threads, mo.max_memory = cap - used;
        if (o->progress) mo.progress = o->progress, mo.progress_user = o->progress_user;
        cg_sdf_mesh_info mi;
        cg_error e;
        memset(&e, 0, sizeof e);
        rc = cg_sdf_bind_mesh(expr, i, meshes[i], &mo, &fields[i], &mi, &e);
        if (rc) {
            cg_error_set(err, rc, "mesh %u '%s': %s", i, name, e.msg);
            break;
        }
        char buf[200];
        const char *why = no_volume(&mi, &fields[i], buf, sizeof buf);
        if (why) {
            rc = cg_error_set(err, CG_ERR_INVALID, "mesh %u '%s' defines no volume: %s", i, name, why);
            break;
        }
        triangles += mi.triangles;
        cg_volume_stats st;
        cg_volume_stats_compute(&fields[i], &st);
        used += st.bytes;
    }
    if (!rc) {
        cg_sdf_volume_options so;
        memset(&so, 0, sizeof so);
        so.voxel = o->voxel, so.band = RESULT_BAND, so.threads = threads;
        so.max_memory = used < cap ? cap - used : 1;
        forward(o, "sample", 0);
        rc = cg_volume_from_sdf(expr, &so, &result, err);
        forward(o, "sample", 1);
    }
    /* the fields are needed only for sampling: unbind and free them (all
     * n: calloc's zeroes are empty volumes) */
    for (uint32_t i = 0; i < n; i++) {
        cg_sdf_bind(expr, i, NULL, NULL);
        cg_volume_free(&fields[i]);
    }
    free(fields);
    if (!rc) {
        cg_volume_stats st;
        cg_volume_stats_compute(&result, &st);
        if (info) info->active_voxels = st.active_voxels, info->triangles_in = triangles;
        cg_contour_options co;
        memset(&co, 0, sizeof co);
        co.iso = 0, co.method = CG_CONTOUR_MC, co.threads = (int)threads;
        co.progress = o->progress, co.progress_user = o->progress_user;
        rc = cg_volume_contour(&result, &co, out, NULL, err);
        if (rc) cg_mesh_free(out);
    }
    cg_volume_free(&result);
    if (info) info->seconds = now() - t0;
    return rc;
}
