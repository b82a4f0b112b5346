/* cg_tet_surface.c - the surface a tet mesh is made from: checked, repaired (cg_tet_surface.h). */
#include "cg_tet_surface.h"
#include "cg_geom.h"

#include "cg_contour.h"
#include "cg_sdf_mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void cg_tet_input_free(cg_tet_input *in) {
    free(in->pts);
    free(in->tris);
    memset(in, 0, sizeof *in);
}

cg_result cg_tet_input_from_mesh(const cg_mesh *m, cg_tet_input *in, cg_error *err) {
    memset(in, 0, sizeof *in);
    uint32_t *tris = NULL, ntri = 0;
    cg_result r = cg_mesh_triangle_list(m, &tris, NULL, &ntri, err);
    if (r != CG_OK) return r;
    uint32_t *remap = malloc(sizeof *remap * ((size_t)m->nv + 1)), *id = malloc(sizeof *id * ((size_t)m->nv + 1));
    if (!remap || !id) {
        free(tris), free(remap), free(id);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u vertices", m->nv);
    }
    /* weld exactly equal positions (seams are no cracks), then number the
     * used classes in vertex order: a clean mesh's vertex i is point i */
    cg_weld_exact(m->pos, m->nv, remap);
    for (uint32_t v = 0; v < m->nv; v++) id[v] = UINT32_MAX;
    for (size_t i = 0; i < 3 * (size_t)ntri; i++) id[remap[tris[i]]] = 0;
    uint32_t np = 0;
    for (uint32_t v = 0; v < m->nv; v++)
        if (id[v] != UINT32_MAX) id[v] = np++;
    for (size_t i = 0; i < 3 * (size_t)ntri; i++) tris[i] = id[remap[tris[i]]];
    double *pts = malloc(3 * sizeof *pts * ((size_t)np + 1));
    if (!pts) {
        free(tris), free(remap), free(id);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u points", np);
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        uint32_t c = remap[v];
        if (c == v && id[c] != UINT32_MAX)
            for (int k = 0; k < 3; k++) pts[3 * (size_t)id[c] + k] = m->pos[3 * (size_t)v + k];
    }
    free(remap), free(id);
    in->pts = pts, in->np = np, in->tris = tris, in->ntri = ntri;
    return CG_OK;
}

cg_result cg_tet_check_surface(const cg_mesh *m, cg_selfint_count_fn count, cg_verdict *v, cg_report *rep,
                               uint64_t *pairs, char *why, size_t why_n, cg_error *err) {
    cg_report r;
    cg_result res = cg_report_compute(m, NULL, &r, err);
    if (res != CG_OK) return res;
    uint64_t np = 0;
    cg_verdict_facts f = {.after = &r, .selfint_checked = 0, .selfint_left = 0, .shape_kept = -1};
    cg_verdict vv = cg_verdict_of(&f);
    /* the exact count only when everything else holds (it is the costly part) */
    if (vv == CG_VERDICT_UNCHECKED && count) {
        if ((res = count(m, &np, err)) != CG_OK) {
            cg_report_free(&r);
            return res;
        }
        f.selfint_checked = 1, f.selfint_left = np;
        vv = cg_verdict_of(&f);
    }
    if (why && why_n) {
        switch (vv) {
        case CG_VERDICT_OK: snprintf(why, why_n, "a closed, oriented 2-manifold without self-intersections"); break;
        case CG_VERDICT_EMPTY: snprintf(why, why_n, "no faces"); break;
        case CG_VERDICT_OPEN:
            snprintf(why, why_n, "not closed: %llu boundary edges in %llu loops, %llu non-manifold edges", (unsigned long long)r.boundary_edges,
                     (unsigned long long)r.boundary_loops, (unsigned long long)r.nonmanifold_edges);
            break;
        case CG_VERDICT_NONMANIFOLD:
            snprintf(why, why_n, "not manifold: %llu non-manifold edges, %llu non-manifold vertices", (unsigned long long)r.nonmanifold_edges,
                     (unsigned long long)r.nonmanifold_vertices);
            break;
        case CG_VERDICT_NOT_ORIENTED:
            snprintf(why, why_n, "not consistently oriented: %llu orientation conflicts", (unsigned long long)r.orientation_conflicts);
            break;
        case CG_VERDICT_DEGENERATE: snprintf(why, why_n, "%llu degenerate faces", (unsigned long long)r.degenerate_faces); break;
        case CG_VERDICT_INWARD: snprintf(why, why_n, "inside out: signed volume %.6g", r.volume); break;
        case CG_VERDICT_UNCHECKED:
            snprintf(why, why_n, "self-intersections not checked (CGAL bridge not built)");
            break;
        case CG_VERDICT_SELF_INTERSECTING:
            snprintf(why, why_n, "self-intersecting: %llu pairs of faces cross", (unsigned long long)np);
            break;
        default: snprintf(why, why_n, "%s", cg_verdict_word(vv)); break;
        }
    }
    if (pairs) *pairs = np;
    if (v) *v = vv;
    if (rep) *rep = r;
    else cg_report_free(&r);
    return CG_OK;
}

static double seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

cg_result cg_tet_remesh_surface(cg_mesh *m, uint32_t sdf_resolution, cg_error *err) {
    float lo[3], hi[3];
    cg_mesh_bbox(m, lo, hi);
    double L = 0;
    for (int k = 0; k < 3; k++) L = fmax(L, (double)hi[k] - lo[k]);
    if (!(L > 0) || !isfinite(L)) return cg_error_set(err, CG_ERR_INVALID, "the mesh has no extent: no distance field");
    cg_sdf_mesh_options so;
    memset(&so, 0, sizeof so);
    so.voxel = L / (sdf_resolution ? sdf_resolution : 256);
    cg_volume vol;
    memset(&vol, 0, sizeof vol);
    cg_volume_init(&vol, so.voxel, 0, CG_VOL_LEVEL_SET);
    cg_result r = cg_sdf_from_mesh(m, &so, &vol, NULL, err);
    if (r != CG_OK) {
        cg_volume_free(&vol);
        return r;
    }
    cg_mesh c;
    cg_mesh_init(&c);
    r = cg_volume_contour(&vol, NULL, &c, NULL, err);
    cg_volume_free(&vol);
    if (r != CG_OK) {
        cg_mesh_free(&c);
        return r;
    }
    cg_mesh_move(m, &c);
    return CG_OK;
}

cg_result cg_tet_repair_surface(cg_mesh *m, const cg_selfint_hooks *hooks, cg_selfint_count_fn count,
                                uint32_t sdf_resolution, cg_tet_repair_info *info, cg_error *err) {
    double t0 = seconds();
    cg_tet_repair_info dummy;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    cg_repair_options ro;
    memset(&ro, 0, sizeof ro);
    ro.selfint = hooks;
    ro.no_report = 1;
    cg_mesh before;
    cg_mesh_init(&before);
    cg_result r = cg_mesh_copy(&before, m, err);
    if (r != CG_OK) return r;
    if ((r = cg_repair(m, &ro, NULL, err)) != CG_OK) goto done;
    cg_verdict v;
    if ((r = cg_tet_check_surface(m, count, &v, NULL, NULL, NULL, 0, err)) != CG_OK) goto done;
    info->after_repair = info->after_sdf = v;
    /* UNCHECKED is as good as the build allows: TetGen's own test follows */
    if (v == CG_VERDICT_OK || v == CG_VERDICT_UNCHECKED) goto done;
    /* the distance field of the input (not of the repair's result: that may
     * have lost parts), signed by winding numbers */
    if ((r = cg_tet_remesh_surface(&before, sdf_resolution, err)) != CG_OK) goto done;
    info->sdf_used = 1;
    if ((r = cg_tet_check_surface(&before, count, &v, NULL, NULL, NULL, 0, err)) != CG_OK) goto done;
    info->after_sdf = v;
    cg_mesh_move(m, &before);
done:
    cg_mesh_free(&before);
    info->seconds = seconds() - t0;
    return r;
}
