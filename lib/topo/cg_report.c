/* cg_report.c - defect analysis on the raw indexed face set.
 *
 * Everything is judged on the fan triangulation of the faces over exactly
 * welded positions (see the definitions in cg_report.h).  The work is a few
 * linear passes over flat arrays:
 *   1. weld (hash), fan-triangulate into welded triples, flag repeated-index
 *      and zero-area triangles, accumulate area, volume and bbox;
 *   2. duplicate triangles by an open-addressing hash of the sorted triple;
 *   3. edges: half-edges bucketed by their smaller welded vertex (counting
 *      sort), each bucket sorted by the larger one, so that every edge is a
 *      run of equal keys;
 *   4. union-find over triangles (components), over corners (the fans around
 *      each vertex, joined across 2-face edges) and over vertices (boundary
 *      loops);
 *   5. per-component V, E, F for the genus of the closed manifold ones.
 * Memory is O(corners); no allocation per element. */
#include "cg_alloc_internal.h"
#include "cg_report.h"
#include "cg_uf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* ---- small helpers ---------------------------------------------------------- */

/* Growable index list for the keep_lists output (amortised doubling). */
typedef struct vec {
    uint32_t n, cap;
    uint32_t *a;
    int fail;
} vec;

static void vec_push(vec *v, uint32_t x) {
    if (v->n == v->cap) {
        uint32_t cap = v->cap ? v->cap * 2 : 64;
        uint32_t *a = v->cap < UINT32_MAX / 2 ? realloc(v->a, (size_t)cap * sizeof *a) : NULL;
        if (!a) { v->fail = 1; return; }
        v->a = a;
        v->cap = cap;
    }
    v->a[v->n++] = x;
}

/* A kept list always has a non-NULL idx, even when empty, so printers can
 * tell "kept, nothing found" from "not kept". */
static int vec_to_list(vec *v, cg_index_list *l, int pairs) {
    if (!v->a && !(v->a = malloc(sizeof *v->a))) return 0;
    l->n = pairs ? v->n / 2 : v->n;
    l->idx = v->a;
    v->a = NULL;
    v->n = v->cap = 0;
    return 1;
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* All scratch arrays come from one block.  Page faults dominate the run
 * time of a one-shot report on a large mesh (every array is touched once or
 * twice), so the block comes from cg_alloc_big (transparent huge pages). */
typedef struct arena {
    uint8_t *base;
    size_t used;
} arena;

static size_t round64(size_t n) { return (n + 63) & ~(size_t)63; }

static void *arena_take(arena *a, size_t bytes) {
    void *p = a->base + a->used;
    a->used += round64(bytes);
    return p;
}


/* Triangle flags. */
enum { T_REPEAT = 1, T_ZERO = 2, T_DUP = 4 };
/* Vertex flags (welded representatives). */
enum { V_USED_RAW = 1, V_ON_NM = 2, V_ON_BOUNDARY = 4 };

/* Sort one bucket of (other << 32 | halfedge) keys; buckets are tiny except
 * around very high valence vertices. */
static void sort_bucket(uint64_t *e, uint32_t n) {
    if (n > 24) {
        qsort(e, n, sizeof *e, cmp_u64);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint64_t x = e[i];
        uint32_t j = i;
        while (j > 0 && e[j - 1] > x) { e[j] = e[j - 1]; j--; }
        e[j] = x;
    }
}

/* ---- the report ----------------------------------------------------------- */

void cg_report_free(cg_report *r) {
    if (!r) return;
    free(r->boundary_edge_list.idx);
    free(r->nonmanifold_edge_list.idx);
    free(r->orientation_conflict_list.idx);
    free(r->nonmanifold_vertex_list.idx);
    free(r->degenerate_face_list.idx);
    free(r->duplicate_face_list.idx);
    free(r->duplicate_vertex_list.idx);
    free(r->unreferenced_vertex_list.idx);
    memset(r, 0, sizeof *r);
}

cg_result cg_report_compute(const cg_mesh *m, const cg_report_options *opt, cg_report *r,
                            cg_error *err) {
    cg_report_options defaults = {0, 0.0, 0};
    if (!opt) opt = &defaults;
    memset(r, 0, sizeof *r);
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: no mesh");
    if (m->nv && !m->pos) return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: mesh has no positions");
    if (!m->offsets && (uint64_t)m->ncorners != 3ull * m->nf)
        return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: %u corners for %u triangles",
                            m->ncorners, m->nf);
    if (m->offsets && m->offsets[m->nf] != m->ncorners)
        return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: face offsets end at %u, not at %u corners",
                            m->offsets[m->nf], m->ncorners);

    const uint32_t nv = m->nv, nf = m->nf;
    const int keep = opt->keep_lists;
    const double zrel = opt->zero_area > 0 ? opt->zero_area : 1e-12;
    cg_result res = CG_OK;

    /* Count fan triangles; check indices (the report must survive any soup). */
    uint64_t nt64 = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f);
        if (m->offsets && m->offsets[f + 1] < m->offsets[f])
            return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: face %u has decreasing offsets", f);
        if (k >= 3) nt64 += k - 2;
    }
    for (uint32_t c = 0; c < m->ncorners; c++)
        if (m->corners[c] >= nv)
            return cg_error_set(err, CG_ERR_INVALID,
                                "cg_report_compute: corner %u has vertex index %u out of range (%u vertices)",
                                c, m->corners[c], nv);
    if (nt64 > UINT32_MAX / 3)
        return cg_error_set(err, CG_ERR_INVALID, "cg_report_compute: %llu triangles are too many",
                            (unsigned long long)nt64);
    const uint32_t nt = (uint32_t)nt64;

    /* Scratch sizes; per-component arrays are bounded by nt. */
    const size_t V = (size_t)nv + 2, T = (size_t)nt + 1, H = 3 * (size_t)nt + 1;
    size_t total = round64(V * 4) * 4 + round64(V) * 2 + round64(H * 4) * 2 + round64(H * 8) +
                   round64(T * 4) * (m->offsets ? 6 : 5) + round64(T) * 2;
    arena ar = {cg_alloc_big(total), 0};
    uint64_t *pairs = NULL;
    vec lb = {0}, lnm = {0}, lconf = {0}, lnmv = {0}, ldeg = {0}, ldupf = {0}, ldupv = {0}, lunref = {0};
    if (!ar.base) goto nomem;
    uint32_t *remap = arena_take(&ar, V * 4), *bstart = arena_take(&ar, V * 4);
    uint32_t *vuf = arena_take(&ar, V * 4);
    uint8_t *vflag = arena_take(&ar, V), *fans = arena_take(&ar, V);
    uint32_t *tri = arena_take(&ar, H * 4), *cuf = arena_take(&ar, H * 4);
    uint64_t *ent = arena_take(&ar, H * 8);
    uint32_t *tuf = arena_take(&ar, T * 4), *tsrc = m->offsets ? arena_take(&ar, T * 4) : NULL;
    uint32_t *cF = arena_take(&ar, T * 4), *cE = arena_take(&ar, T * 4), *cV = arena_take(&ar, T * 4);
    uint32_t *cFan = arena_take(&ar, T * 4);
    uint8_t *tflag = arena_take(&ar, T), *cBad = arena_take(&ar, T);
    memset(vflag, 0, V);
    memset(fans, 0, V);
    memset(bstart, 0, V * 4);
    memset(tflag, 0, T);

    r->vertices = nv;
    r->faces = nf;
    r->triangles = nt;
    r->corners = m->ncorners;

    /* 1. Weld, positions summary. */
    if (opt && opt->no_weld) {
        for (uint32_t v = 0; v < nv; v++) remap[v] = v;
        r->welded_vertices = nv;
    } else {
        r->welded_vertices = cg_weld_exact(m->pos, nv, remap);
    }
    r->duplicate_vertices = nv - r->welded_vertices;
    for (uint32_t c = 0; c < m->ncorners; c++) vflag[m->corners[c]] |= V_USED_RAW;
    /* The box spans the referenced vertices (stray unreferenced points
     * would otherwise inflate it and the zero-area threshold). */
    for (int i = 0; i < 3; i++) {
        r->bbox_min[i] = INFINITY;
        r->bbox_max[i] = -INFINITY;
    }
    uint32_t nref = 0;
    double fmin[3] = {INFINITY, INFINITY, INFINITY}, fmax[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < nv; v++) {
        if (remap[v] != v && keep) vec_push(&ldupv, v);
        if (!(vflag[v] & V_USED_RAW)) {
            r->unreferenced_vertices++;
            if (keep) vec_push(&lunref, v);
            continue;
        }
        nref++;
        const float *p = m->pos + 3 * (size_t)v;
        int finite = isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
        if (!finite) r->nonfinite_vertices++;
        for (int i = 0; i < 3; i++) {
            double x = p[i];
            if (finite) {
                if (x < fmin[i]) fmin[i] = x;
                if (x > fmax[i]) fmax[i] = x;
            }
            /* NaN poisons the box, as it does for numpy: the caller sees it. */
            if (isnan(x) || isnan(r->bbox_min[i])) { r->bbox_min[i] = r->bbox_max[i] = NAN; continue; }
            if (x < r->bbox_min[i]) r->bbox_min[i] = x;
            if (x > r->bbox_max[i]) r->bbox_max[i] = x;
        }
    }
    if (!nref)
        for (int i = 0; i < 3; i++) r->bbox_min[i] = r->bbox_max[i] = 0.0;
    /* the zero-area threshold from the finite vertices' box, so one NaN
     * corner does not switch the degeneracy test off for the rest */
    if (nref == r->nonfinite_vertices)
        for (int i = 0; i < 3; i++) fmin[i] = fmax[i] = 0.0;
    double dx = fmax[0] - fmin[0], dy = fmax[1] - fmin[1], dz = fmax[2] - fmin[2];
    const double zthr = zrel * (dx * dx + dy * dy + dz * dz);

    /* Fan-triangulate over welded indices; area, volume, degeneracy. */
    {
        uint32_t t = 0;
        double area = 0, vol = 0;
        for (uint32_t f = 0; f < nf; f++) {
            uint32_t k = cg_mesh_face_size(m, f);
            const uint32_t *fc = cg_mesh_face(m, f);
            if (k < 3) {
                /* A face with fewer than 3 corners has no triangle: report
                 * it as degenerate (repeated-index class, no topology). */
                r->repeated_index_faces++;
                if (keep) vec_push(&ldeg, f);
                continue;
            }
            for (uint32_t i = 1; i + 1 < k; i++, t++) {
                uint32_t a = fc[0], b = fc[i], c = fc[i + 1];
                const float *pa = m->pos + 3 * (size_t)a, *pb = m->pos + 3 * (size_t)b,
                            *pc = m->pos + 3 * (size_t)c;
                double ux = (double)pb[0] - pa[0], uy = (double)pb[1] - pa[1], uz = (double)pb[2] - pa[2];
                double wx = (double)pc[0] - pa[0], wy = (double)pc[1] - pa[1], wz = (double)pc[2] - pa[2];
                double nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
                double cr = sqrt(nx * nx + ny * ny + nz * nz);
                area += 0.5 * cr;
                /* p_a . (p_b x p_c) / 6, in double. */
                double bx = pb[0], by = pb[1], bz = pb[2], cx = pc[0], cy = pc[1], cz = pc[2];
                vol += (pa[0] * (by * cz - bz * cy) + pa[1] * (bz * cx - bx * cz) + pa[2] * (bx * cy - by * cx)) / 6.0;
                a = remap[a]; b = remap[b]; c = remap[c];
                tri[3 * (size_t)t] = a; tri[3 * (size_t)t + 1] = b; tri[3 * (size_t)t + 2] = c;
                if (tsrc) tsrc[t] = f;
                if (a == b || b == c || a == c) {
                    tflag[t] = T_REPEAT;
                    r->repeated_index_faces++;
                    if (keep) vec_push(&ldeg, f);
                } else if (cr <= zthr) {
                    tflag[t] = T_ZERO;
                    r->zero_area_faces++;
                    if (keep) vec_push(&ldeg, f);
                }
            }
        }
        r->area = area;
        r->volume = vol;
    }
    r->degenerate_faces = r->repeated_index_faces + r->zero_area_faces;

    /* 3. Bucket the half-edges of the usable triangles by smaller vertex. */
    for (uint32_t t = 0; t < nt; t++) {
        if (tflag[t] & T_REPEAT) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t a = tri[3 * (size_t)t + k], b = tri[3 * (size_t)t + (k + 1) % 3];
            bstart[(a < b ? a : b) + 1]++;
        }
    }
    for (uint32_t v = 0; v < nv; v++) bstart[v + 1] += bstart[v];
    {
        /* bstart[v] is the fill cursor, then (shifted) the bucket start. */
        for (uint32_t t = 0; t < nt; t++) {
            if (tflag[t] & T_REPEAT) continue;
            for (int k = 0; k < 3; k++) {
                uint32_t h = 3 * t + k;
                uint32_t a = tri[h], b = tri[3 * (size_t)t + (k + 1) % 3];
                uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
                ent[bstart[lo]++] = (uint64_t)hi << 32 | h;
            }
        }
        for (uint32_t v = nv; v > 0; v--) bstart[v] = bstart[v - 1];
        bstart[0] = 0;
        for (uint32_t v = 0; v < nv; v++) sort_bucket(ent + bstart[v], bstart[v + 1] - bstart[v]);
    }

    /* 4. Walk the edges: counts, unions, lists. */
    cg_uf_init(tuf, nt);
    cg_uf_init(cuf, 3 * nt);
    cg_uf_init(vuf, nv);
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t i = bstart[v], end = bstart[v + 1];
        while (i < end) {
            uint32_t o = (uint32_t)(ent[i] >> 32), j = i + 1;
            while (j < end && (uint32_t)(ent[j] >> 32) == o) j++;
            uint32_t n = j - i;
            r->edges++;
            uint32_t h0 = (uint32_t)ent[i], t0 = h0 / 3;
            /* Duplicate triangles share all three edges; each is tested on
             * its lowest edge (v, o), i.e. when its third vertex w > o.  A
             * run is sorted by half-edge, hence by triangle. */
            for (uint32_t k = i + 1; k < j; k++) {
                uint32_t hk = (uint32_t)ent[k], wk = tri[3 * (hk / 3) + (hk % 3 + 2) % 3];
                if (wk < o) continue;
                for (uint32_t l = i; l < k; l++) {
                    uint32_t hl = (uint32_t)ent[l];
                    if (tri[3 * (hl / 3) + (hl % 3 + 2) % 3] == wk) {
                        tflag[hk / 3] |= T_DUP;
                        break;
                    }
                }
            }
            if (n == 1) {
                r->boundary_edges++;
                vflag[v] |= V_ON_BOUNDARY;
                vflag[o] |= V_ON_BOUNDARY;
                cg_uf_union(vuf, v, o);
                if (keep) { /* in the face's direction, so loops can be followed */
                    vec_push(&lb, tri[h0]);
                    vec_push(&lb, tri[3 * t0 + (h0 % 3 + 1) % 3]);
                }
            } else if (n == 2) {
                uint32_t h1 = (uint32_t)ent[i + 1], t1 = h1 / 3;
                uint32_t n0 = 3 * t0 + (h0 % 3 + 1) % 3, n1 = 3 * t1 + (h1 % 3 + 1) % 3;
                cg_uf_union(tuf, t0, t1);
                /* corners of v and of o in each triangle, joined across the edge */
                uint32_t c0v = tri[h0] == v ? h0 : n0, c0o = tri[h0] == v ? n0 : h0;
                uint32_t c1v = tri[h1] == v ? h1 : n1, c1o = tri[h1] == v ? n1 : h1;
                cg_uf_union(cuf, c0v, c1v);
                cg_uf_union(cuf, c0o, c1o);
                if (tri[h0] == tri[h1]) {
                    r->orientation_conflicts++;
                    if (keep) { vec_push(&lconf, v); vec_push(&lconf, o); }
                }
            } else {
                r->nonmanifold_edges++;
                vflag[v] |= V_ON_NM;
                vflag[o] |= V_ON_NM;
                for (uint32_t k = i + 1; k < j; k++) cg_uf_union(tuf, t0, (uint32_t)ent[k] / 3);
                if (keep) { vec_push(&lnm, v); vec_push(&lnm, o); }
            }
            i = j;
        }
    }

    for (uint32_t t = 0; t < nt; t++)
        if (tflag[t] & T_DUP) {
            r->duplicate_faces++;
            if (keep) vec_push(&ldupf, tsrc ? tsrc[t] : t);
        }

    /* Boundary loops: components of the boundary-edge graph. */
    for (uint32_t v = 0; v < nv; v++)
        if ((vflag[v] & V_ON_BOUNDARY) && cg_uf_find(vuf, v) == v) r->boundary_loops++;

    /* Components: flatten, then compact ids in place (a root is the
     * smallest member (cg_uf's rule), so it is renamed before the rest of
     * its set). */
    uint32_t ncomp = 0;
    for (uint32_t t = 0; t < nt; t++) tuf[t] = cg_uf_find(tuf, t);
    for (uint32_t t = 0; t < nt; t++) {
        if (tflag[t] & T_REPEAT) { tuf[t] = UINT32_MAX; continue; }
        tuf[t] = tuf[t] == t ? ncomp++ : tuf[tuf[t]];
    }
    r->components = ncomp;

    /* Fans: one root corner per fan.  A vertex with two fans is pinched. */
    for (uint32_t t = 0; t < nt; t++) {
        if (tflag[t] & T_REPEAT) continue;
        for (uint32_t c = 3 * t; c < 3 * t + 3; c++)
            if (cg_uf_find(cuf, c) == c && fans[tri[c]] < 255) fans[tri[c]]++;
    }
    uint64_t vused = 0;
    for (uint32_t v = 0; v < nv; v++) {
        if (fans[v]) vused++;
        if (fans[v] > 1 && !(vflag[v] & V_ON_NM)) {
            r->nonmanifold_vertices++;
            if (keep) vec_push(&lnmv, v);
        }
    }
    {
        /* F counts the usable triangles (faces with < 3 corners have none) */
        uint64_t fcount = 0;
        for (uint32_t t = 0; t < nt; t++) fcount += !(tflag[t] & T_REPEAT);
        r->euler = (int64_t)vused - (int64_t)r->edges + (int64_t)fcount;
    }

    /* 5. Per component V, E, F; closed manifold ones give the genus. */
    memset(cF, 0, (size_t)ncomp * 4);
    memset(cE, 0, (size_t)ncomp * 4);
    memset(cV, 0, (size_t)ncomp * 4);
    memset(cFan, 0, (size_t)ncomp * 4);
    memset(cBad, 0, ncomp);
    {
        size_t npairs = 0, cap = 0;
        for (uint32_t t = 0; t < nt; t++) {
            if (tflag[t] & T_REPEAT) continue;
            uint32_t cc = tuf[t];
            cF[cc]++;
            for (uint32_t c = 3 * t; c < 3 * t + 3; c++) {
                if (cuf[c] != c) continue; /* not the root corner of its fan */
                uint32_t v = tri[c];
                cFan[cc]++;
                if (fans[v] == 1) { cV[cc]++; continue; }
                /* pinched vertex: its (component, vertex) pairs are sorted below */
                if (npairs == cap) {
                    size_t ncap = cap ? 2 * cap : 64;
                    uint64_t *p = realloc(pairs, ncap * sizeof *p);
                    if (!p) goto nomem;
                    pairs = p;
                    cap = ncap;
                }
                pairs[npairs++] = (uint64_t)cc << 32 | v;
            }
        }
        if (npairs) qsort(pairs, npairs, sizeof *pairs, cmp_u64);
        for (size_t i = 0; i < npairs; i++)
            if (i == 0 || pairs[i] != pairs[i - 1]) cV[pairs[i] >> 32]++;
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t i = bstart[v], end = bstart[v + 1];
            while (i < end) {
                uint32_t o = (uint32_t)(ent[i] >> 32), j = i + 1;
                while (j < end && (uint32_t)(ent[j] >> 32) == o) j++;
                uint32_t cc = tuf[(uint32_t)ent[i] / 3];
                cE[cc]++;
                if (j - i != 2) cBad[cc] = 1;
                i = j;
            }
        }
        int64_t genus = 0;
        for (uint32_t cc = 0; cc < ncomp; cc++) {
            if (cBad[cc] || cFan[cc] != cV[cc]) continue;
            int64_t chi = (int64_t)cV[cc] - (int64_t)cE[cc] + (int64_t)cF[cc];
            r->closed_components++;
            genus += (2 - chi) / 2;
        }
        r->genus = r->closed_components ? genus : -1;
    }

    r->closed = r->boundary_edges == 0 && r->nonmanifold_edges == 0;
    r->oriented = r->orientation_conflicts == 0 && r->nonmanifold_edges == 0;
    r->manifold = r->nonmanifold_edges == 0 && r->nonmanifold_vertices == 0;

    if (keep) {
        if (lb.fail || lnm.fail || lconf.fail || lnmv.fail || ldeg.fail || ldupf.fail || ldupv.fail || lunref.fail)
            goto nomem;
        if (!vec_to_list(&lb, &r->boundary_edge_list, 1) || !vec_to_list(&lnm, &r->nonmanifold_edge_list, 1) ||
            !vec_to_list(&lconf, &r->orientation_conflict_list, 1) ||
            !vec_to_list(&lnmv, &r->nonmanifold_vertex_list, 0) ||
            !vec_to_list(&ldeg, &r->degenerate_face_list, 0) || !vec_to_list(&ldupf, &r->duplicate_face_list, 0) ||
            !vec_to_list(&ldupv, &r->duplicate_vertex_list, 0) ||
            !vec_to_list(&lunref, &r->unreferenced_vertex_list, 0))
            goto nomem;
    }
    goto done;

nomem:
    res = cg_error_set(err, CG_ERR_NOMEM, "cg_report_compute: out of memory for %u vertices and %u faces", nv, nf);
    cg_report_free(r);
done:
    free(ar.base);
    free(pairs);
    free(lb.a); free(lnm.a); free(lconf.a); free(lnmv.a); free(ldeg.a); free(ldupf.a); free(ldupv.a);
    free(lunref.a);
    return res;
}


/* ---- output --------------------------------------------------------------- */

static int inside_out(const cg_report *r) {
    return r->faces && r->closed && r->oriented && r->volume < 0;
}

const char *cg_report_level(const cg_report *r) {
    if (!r->triangles) return r->line_segments ? "wireframe" : "point cloud";
    return r->closed && r->manifold && r->oriented && !inside_out(r) ? "solid" : "surface";
}

void cg_json_string(FILE *f, const char *s) {
    if (!s) { fputs("null", f); return; }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p == '\n') fputs("\\n", f);
        else if (*p == '\t') fputs("\\t", f);
        else if (*p < 0x20) fprintf(f, "\\u%04x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* JSON has no NaN or Inf: print null. */
static void json_double(FILE *f, double x, const char *fmt) {
    if (isfinite(x)) fprintf(f, fmt, x);
    else fputs("null", f);
}

static void json_list(FILE *f, const char *key, const cg_index_list *l, int pairs, int *first) {
    fprintf(f, "%s\n    \"%s\": [", *first ? "" : ",", key);
    *first = 0;
    for (uint32_t i = 0; i < l->n; i++) {
        if (pairs) fprintf(f, "%s[%u,%u]", i ? "," : "", l->idx[2 * (size_t)i], l->idx[2 * (size_t)i + 1]);
        else fprintf(f, "%s%u", i ? "," : "", l->idx[i]);
    }
    fputc(']', f);
}

void cg_report_print_json(const cg_report *r, const char *source, FILE *f) {
    fprintf(f, "{\n  \"schema\": \"%s\",\n  \"source\": ", CG_REPORT_SCHEMA);
    cg_json_string(f, source);
    fprintf(f, ",\n  \"vertices\": %u,\n  \"welded_vertices\": %u,\n  \"faces\": %u,\n  \"triangles\": %u,\n"
               "  \"corners\": %llu,\n  \"edges\": %llu,\n",
            r->vertices, r->welded_vertices, r->faces, r->triangles, (unsigned long long)r->corners,
            (unsigned long long)r->edges);
    fprintf(f, "  \"boundary_edges\": %llu,\n  \"boundary_loops\": %llu,\n  \"nonmanifold_edges\": %llu,\n"
               "  \"nonmanifold_vertices\": %llu,\n  \"orientation_conflicts\": %llu,\n",
            (unsigned long long)r->boundary_edges, (unsigned long long)r->boundary_loops,
            (unsigned long long)r->nonmanifold_edges, (unsigned long long)r->nonmanifold_vertices,
            (unsigned long long)r->orientation_conflicts);
    fprintf(f, "  \"degenerate_faces\": %u,\n  \"repeated_index_faces\": %u,\n  \"zero_area_faces\": %u,\n"
               "  \"duplicate_faces\": %u,\n  \"duplicate_vertices\": %u,\n  \"unreferenced_vertices\": %u,\n"
               "  \"nonfinite_vertices\": %u,\n",
            r->degenerate_faces, r->repeated_index_faces, r->zero_area_faces, r->duplicate_faces,
            r->duplicate_vertices, r->unreferenced_vertices, r->nonfinite_vertices);
    fprintf(f, "  \"components\": %u,\n  \"closed_components\": %u,\n  \"euler\": %lld,\n  \"genus\": %lld,\n",
            r->components, r->closed_components, (long long)r->euler, (long long)r->genus);
    fprintf(f, "  \"closed\": %s,\n  \"oriented\": %s,\n  \"manifold\": %s,\n  \"inside_out\": %s,\n",
            r->closed ? "true" : "false", r->oriented ? "true" : "false", r->manifold ? "true" : "false",
            inside_out(r) ? "true" : "false");
    fputs("  \"level\": ", f);
    cg_json_string(f, cg_report_level(r));
    if (r->line_segments) fprintf(f, ",\n  \"line_segments\": %llu", (unsigned long long)r->line_segments);
    fputs(",\n  \"area\": ", f);
    json_double(f, r->area, "%.17g");
    fputs(",\n  \"volume\": ", f);
    json_double(f, r->volume, "%.17g");
    fputs(",\n  \"bbox\": {\"min\": [", f);
    for (int i = 0; i < 3; i++) {
        if (i) fputs(", ", f);
        json_double(f, r->bbox_min[i], "%.9g");
    }
    fputs("], \"max\": [", f);
    for (int i = 0; i < 3; i++) {
        if (i) fputs(", ", f);
        json_double(f, r->bbox_max[i], "%.9g");
    }
    fputs("]}", f);
    int kept = r->boundary_edge_list.idx || r->nonmanifold_edge_list.idx || r->orientation_conflict_list.idx ||
               r->nonmanifold_vertex_list.idx || r->degenerate_face_list.idx || r->duplicate_face_list.idx ||
               r->duplicate_vertex_list.idx || r->unreferenced_vertex_list.idx;
    if (kept) {
        int first = 1;
        fputs(",\n  \"defects\": {", f);
        json_list(f, "boundary_edges", &r->boundary_edge_list, 1, &first);
        json_list(f, "nonmanifold_edges", &r->nonmanifold_edge_list, 1, &first);
        json_list(f, "orientation_conflicts", &r->orientation_conflict_list, 1, &first);
        json_list(f, "nonmanifold_vertices", &r->nonmanifold_vertex_list, 0, &first);
        json_list(f, "degenerate_faces", &r->degenerate_face_list, 0, &first);
        json_list(f, "duplicate_faces", &r->duplicate_face_list, 0, &first);
        json_list(f, "duplicate_vertices", &r->duplicate_vertex_list, 0, &first);
        json_list(f, "unreferenced_vertices", &r->unreferenced_vertex_list, 0, &first);
        fputs("\n  }", f);
    }
    fputs("\n}\n", f);
}

/* Duplicate vertices are not defects: they are how attribute seams are
 * stored (see cg_mesh.h). */
int cg_report_has_defects(const cg_report *r) {
    return r->boundary_edges || r->nonmanifold_edges || r->nonmanifold_vertices || r->orientation_conflicts ||
           r->degenerate_faces || r->duplicate_faces || r->unreferenced_vertices || r->nonfinite_vertices ||
           inside_out(r);
}

static const char *yes_no(int b) { return b ? "yes" : "no"; }

/* The first few entries of a list, for the text output. */
static void text_list(FILE *f, const cg_index_list *l, int pairs) {
    enum { SHOW = 8 };
    if (!l->idx || !l->n) { fputc('\n', f); return; }
    fputs("  [", f);
    for (uint32_t i = 0; i < l->n && i < SHOW; i++) {
        if (pairs) fprintf(f, "%s%u-%u", i ? " " : "", l->idx[2 * (size_t)i], l->idx[2 * (size_t)i + 1]);
        else fprintf(f, "%s%u", i ? " " : "", l->idx[i]);
    }
    fprintf(f, "%s]\n", l->n > SHOW ? " ..." : "");
}

void cg_report_print_text(const cg_report *r, const char *source, int defects_only, FILE *f) {
    const char *src = source ? source : "-";
    if (defects_only) {
        int any = 0;
#define DEFECT(cond, list, pairs, ...)                                                                   \
    do {                                                                                                  \
        if (cond) {                                                                                       \
            fprintf(f, "%s: ", src);                                                                      \
            fprintf(f, __VA_ARGS__);                                                                      \
            text_list(f, list, pairs);                                                                    \
            any = 1;                                                                                      \
        }                                                                                                 \
    } while (0)
        DEFECT(r->boundary_edges, &r->boundary_edge_list, 1, "%llu boundary edges in %llu loops",
               (unsigned long long)r->boundary_edges, (unsigned long long)r->boundary_loops);
        DEFECT(r->nonmanifold_edges, &r->nonmanifold_edge_list, 1, "%llu non-manifold edges (more than 2 faces)",
               (unsigned long long)r->nonmanifold_edges);
        DEFECT(r->nonmanifold_vertices, &r->nonmanifold_vertex_list, 0, "%llu non-manifold (pinched) vertices",
               (unsigned long long)r->nonmanifold_vertices);
        DEFECT(r->orientation_conflicts, &r->orientation_conflict_list, 1,
               "%llu edges with inconsistent face orientation", (unsigned long long)r->orientation_conflicts);
        DEFECT(r->degenerate_faces, &r->degenerate_face_list, 0,
               "%u degenerate faces (%u repeated vertex, %u zero area)", r->degenerate_faces,
               r->repeated_index_faces, r->zero_area_faces);
        DEFECT(r->duplicate_faces, &r->duplicate_face_list, 0, "%u duplicate faces", r->duplicate_faces);
        DEFECT(r->unreferenced_vertices, &r->unreferenced_vertex_list, 0, "%u unreferenced vertices",
               r->unreferenced_vertices);
        static const cg_index_list none = {0, NULL};
        DEFECT(r->nonfinite_vertices, &none, 0, "%u vertices with NaN or Inf coordinates", r->nonfinite_vertices);
        DEFECT(inside_out(r), &none, 0, "inside-out (closed and oriented, negative volume %.9g)", r->volume);
#undef DEFECT
        if (!any) fprintf(f, "%s: no defects found\n", src);
        return;
    }
    fprintf(f, "%-22s %s\n", "source", src);
    fprintf(f, "%-22s %u (%u welded, %u duplicate, %u unreferenced)\n", "vertices", r->vertices,
            r->welded_vertices, r->duplicate_vertices, r->unreferenced_vertices);
    fprintf(f, "%-22s %u (%u triangles, %llu corners)\n", "faces", r->faces, r->triangles,
            (unsigned long long)r->corners);
    fprintf(f, "%-22s %llu\n", "edges", (unsigned long long)r->edges);
    fprintf(f, "%-22s %llu in %llu loops\n", "boundary edges", (unsigned long long)r->boundary_edges,
            (unsigned long long)r->boundary_loops);
    fprintf(f, "%-22s %llu\n", "non-manifold edges", (unsigned long long)r->nonmanifold_edges);
    fprintf(f, "%-22s %llu\n", "non-manifold vertices", (unsigned long long)r->nonmanifold_vertices);
    fprintf(f, "%-22s %llu\n", "orientation conflicts", (unsigned long long)r->orientation_conflicts);
    fprintf(f, "%-22s %u (%u repeated vertex, %u zero area)\n", "degenerate faces", r->degenerate_faces,
            r->repeated_index_faces, r->zero_area_faces);
    fprintf(f, "%-22s %u\n", "duplicate faces", r->duplicate_faces);
    fprintf(f, "%-22s %u (%u closed manifold)\n", "components", r->components, r->closed_components);
    fprintf(f, "%-22s %lld\n", "euler", (long long)r->euler);
    if (r->genus >= 0) fprintf(f, "%-22s %lld\n", "genus", (long long)r->genus);
    else fprintf(f, "%-22s -\n", "genus");
    fprintf(f, "%-22s closed %s, oriented %s, manifold %s%s\n", "topology", yes_no(r->closed), yes_no(r->oriented),
            yes_no(r->manifold), inside_out(r) ? ", inside-out" : "");
    fprintf(f, "%-22s %s", "level", cg_report_level(r));
    if (r->line_segments) fprintf(f, " (%llu line segments)", (unsigned long long)r->line_segments);
    fputc('\n', f);
    fprintf(f, "%-22s %.9g\n", "area", r->area);
    fprintf(f, "%-22s %.9g\n", "volume", r->volume);
    fprintf(f, "%-22s [%.9g %.9g %.9g] - [%.9g %.9g %.9g]\n", "bbox", r->bbox_min[0], r->bbox_min[1],
            r->bbox_min[2], r->bbox_max[0], r->bbox_max[1], r->bbox_max[2]);
}
