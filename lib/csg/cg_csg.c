/* cg_csg.c - exact mesh booleans by winding numbers (cg_csg.h).
 *
 * The steps of cg_csg.h's HOW, top to bottom: the lattice soup, the pairs
 * (csg_pairs.c), the cut (the hook), patches and their winding numbers
 * (csg_winding.c), the faces that bound the result, the rounding check. */
#include "csg_internal.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cg_alloc_internal.h"
#include "cg_parallel.h"
#include "cg_uf.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the expression ------------------------------------------------------ */

static int allowed(cg_sdf_kind k) {
    return k == CG_SDF_EXTERNAL || k == CG_SDF_UNION || k == CG_SDF_INTERSECTION || k == CG_SDF_DIFFERENCE ||
           k == CG_SDF_COMPLEMENT || k == CG_SDF_XOR;
}

static const char *kind_name(cg_sdf_kind k) {
    switch (k) {
    case CG_SDF_SMOOTH_UNION: case CG_SDF_SMOOTH_INTERSECTION: case CG_SDF_SMOOTH_DIFFERENCE: return "a smooth operation";
    case CG_SDF_OFFSET: return "an offset";
    case CG_SDF_SHELL: return "a shell";
    case CG_SDF_TRANSFORM: return "a transform";
    default: return "a primitive shape";
    }
}

cg_result cg_csg_check_expression(const cg_sdf *e, cg_error *err) {
    if (!e || !e->finished || e->root < 0 || (uint32_t)e->root >= e->nnodes)
        return cg_error_set(err, CG_ERR_INVALID, "csg: the expression is not finished");
    /* the nodes under the root (operands have smaller ids) */
    uint8_t *used = calloc(e->nnodes, 1);
    if (!used) return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    used[e->root] = 1;
    cg_result rc = CG_OK;
    for (int32_t i = e->root; i >= 0 && !rc; i--) {
        if (!used[i]) continue;
        const cg_sdf_node *n = &e->nodes[i];
        if (!allowed(n->kind)) {
            rc = cg_error_set(err, CG_ERR_INVALID,
                              "csg: exact booleans take meshes only, the expression holds %s (use --method sdf)",
                              kind_name(n->kind));
            break;
        }
        if (n->a >= 0) used[n->a] = 1;
        if (n->b >= 0) used[n->b] = 1;
    }
    free(used);
    return rc;
}

static int eval_node(const cg_sdf *e, int32_t i, const uint8_t *in) {
    const cg_sdf_node *n = &e->nodes[i];
    switch (n->kind) {
    case CG_SDF_EXTERNAL: return in[n->ext];
    case CG_SDF_UNION: return eval_node(e, n->a, in) | eval_node(e, n->b, in);
    case CG_SDF_INTERSECTION: return eval_node(e, n->a, in) & eval_node(e, n->b, in);
    case CG_SDF_DIFFERENCE: return eval_node(e, n->a, in) & !eval_node(e, n->b, in);
    case CG_SDF_XOR: return eval_node(e, n->a, in) ^ eval_node(e, n->b, in);
    case CG_SDF_COMPLEMENT: return !eval_node(e, n->a, in);
    default: return 0;
    }
}

int cg_csg_eval(const cg_sdf *e, const uint8_t *inside) { return eval_node(e, e->root, inside); }

/* ---- the lattice soup ------------------------------------------------------ */

typedef struct soup {
    int64_t *P;       /* 3 per point */
    float *fpos;      /* 3 per point: the first input position that went there */
    uint32_t np, pcap;
    uint32_t *slot;   /* hash of points: index + 1, 0 = empty */
    uint32_t smask;
    uint32_t *T;      /* 3 per triangle */
    uint32_t *label;  /* input of each triangle */
    uint32_t *src;    /* source face in its input */
    uint32_t *corner; /* 3 per triangle: its corners' vertices in its input */
    uint32_t nt;
    double scale;     /* lattice units per world unit (a power of two) */
    uint8_t *fresh;   /* per point, when asked: a new vertex of an earlier pass went there */
} soup;

static void soup_free(soup *s) {
    cg_free_big(s->P), cg_free_big(s->fpos), cg_free_big(s->slot), cg_free_big(s->T), cg_free_big(s->label),
        cg_free_big(s->src), cg_free_big(s->corner), free(s->fresh);
    memset(s, 0, sizeof *s);
}

static inline uint32_t hash3(const int64_t *q) {
    uint64_t h = (uint64_t)q[0] * 0x9e3779b97f4a7c15ULL ^ (uint64_t)q[1] * 0xc2b2ae3d27d4eb4fULL ^
                 (uint64_t)q[2] * 0x165667b19e3779f9ULL;
    h ^= h >> 31;
    return (uint32_t)(h ^ h >> 17);
}

/* The point id of lattice point q (added when new); UINT32_MAX when full. */
static uint32_t point_id(soup *s, const int64_t *q, const float *f) {
    uint32_t i = hash3(q) & s->smask;
    for (;;) {
        uint32_t k = s->slot[i];
        if (!k) break;
        const int64_t *p = s->P + 3 * (size_t)(k - 1);
        if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) return k - 1;
        i = (i + 1) & s->smask;
    }
    if (s->np >= s->pcap) return UINT32_MAX;
    uint32_t id = s->np++;
    memcpy(s->P + 3 * (size_t)id, q, 3 * sizeof *q);
    memcpy(s->fpos + 3 * (size_t)id, f, 3 * sizeof *f);
    s->slot[i] = id + 1;
    return id;
}

/* The scale that puts the largest magnitude of every position below
 * 2^38: a power of two, so in-range floats scale exactly. */
static double lattice_scale(const cg_mesh *const *m, uint32_t n) {
    double big = 0;
    for (uint32_t i = 0; i < n; i++)
        for (size_t k = 0; k < 3 * (size_t)m[i]->nv; k++) {
            double a = fabs((double)m[i]->pos[k]);
            if (a > big) big = a;
        }
    int e = 0;
    if (big > 0) frexp(big, &e); /* big < 2^e */
    return ldexp(1.0, 38 - e);
}

static cg_result build_soup(const cg_mesh *const *m, uint32_t n, double scale, const uint8_t *vfresh, soup *s,
                            uint32_t *degenerate, cg_error *err) {
    memset(s, 0, sizeof *s);
    s->scale = scale;
    uint64_t nv = 0, ntri = 0;
    uint32_t **tris = calloc(n, sizeof *tris), **face_of = calloc(n, sizeof *face_of), *nts = calloc(n, sizeof *nts);
    cg_result rc = CG_OK;
    if (!tris || !face_of || !nts) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t i = 0; i < n; i++) {
        for (size_t k = 0; k < 3 * (size_t)m[i]->nv; k++)
            if (!isfinite(m[i]->pos[k])) {
                rc = cg_error_set(err, CG_ERR_INVALID, "csg: input %u: vertex %zu has a non-finite coordinate", i + 1,
                                  k / 3);
                goto done;
            }
        if ((rc = cg_mesh_triangle_list(m[i], &tris[i], &face_of[i], &nts[i], err))) goto done;
        nv += m[i]->nv, ntri += nts[i];
    }
    if (nv >= UINT32_MAX / 2 || ntri >= UINT32_MAX / 4) {
        rc = cg_error_set(err, CG_ERR_INVALID, "csg: too large: %llu vertices, %llu triangles", (unsigned long long)nv,
                          (unsigned long long)ntri);
        goto done;
    }
    uint32_t nslot = 1;
    while (nslot < 2 * nv + 2) nslot <<= 1;
    s->pcap = (uint32_t)nv;
    s->smask = nslot - 1;
    s->P = cg_alloc_big((nv + 1) * 3 * sizeof *s->P);
    s->fpos = cg_alloc_big((nv + 1) * 3 * sizeof *s->fpos);
    s->slot = cg_calloc_big(nslot, sizeof *s->slot);
    s->T = cg_alloc_big((ntri + 1) * 3 * sizeof *s->T);
    s->label = cg_alloc_big((ntri + 1) * sizeof *s->label);
    s->src = cg_alloc_big((ntri + 1) * sizeof *s->src);
    s->corner = cg_alloc_big((ntri + 1) * 3 * sizeof *s->corner);
    if (vfresh) s->fresh = calloc(nv + 1, 1);
    if (!s->P || !s->fpos || !s->slot || !s->T || !s->label || !s->src || !s->corner || (vfresh && !s->fresh)) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for %llu triangles", (unsigned long long)ntri);
        goto done;
    }
    for (uint32_t i = 0; i < n; i++) {
        uint32_t *pid = malloc(((size_t)m[i]->nv + 1) * sizeof *pid);
        if (!pid) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        for (uint32_t v = 0; v < m[i]->nv; v++) {
            const float *f = m[i]->pos + 3 * (size_t)v;
            int64_t q[3];
            for (int k = 0; k < 3; k++) q[k] = llrint((double)f[k] * scale);
            pid[v] = point_id(s, q, f);
            if (vfresh && vfresh[v] && pid[v] != UINT32_MAX) s->fresh[pid[v]] = 1;
        }
        for (uint32_t t = 0; t < nts[i]; t++) {
            uint32_t a = pid[tris[i][3 * (size_t)t]], b = pid[tris[i][3 * (size_t)t + 1]], c = pid[tris[i][3 * (size_t)t + 2]];
            const int64_t *pa = s->P + 3 * (size_t)a, *pb = s->P + 3 * (size_t)b, *pc = s->P + 3 * (size_t)c;
            int flat = a == b || b == c || a == c;
            if (!flat) {
                int ax = csg_dominant_axis(pa, pb, pc);
                flat = csg_orient2d(pa, pb, pc, (ax + 1) % 3, (ax + 2) % 3) == 0;
            }
            if (flat) { (*degenerate)++; continue; }
            uint32_t *T = s->T + 3 * (size_t)s->nt;
            T[0] = a, T[1] = b, T[2] = c;
            s->label[s->nt] = i, s->src[s->nt] = face_of[i][t];
            memcpy(s->corner + 3 * (size_t)s->nt, tris[i] + 3 * (size_t)t, 3 * sizeof *s->corner);
            s->nt++;
        }
        free(pid);
    }
done:
    for (uint32_t i = 0; tris && i < n; i++) free(tris[i]), free(face_of[i]);
    free(tris), free(face_of), free(nts);
    if (rc) soup_free(s);
    return rc;
}

/* ---- faces, patches, winding numbers --------------------------------------- */

typedef struct face {
    uint32_t v[3];  /* point ids: < np input points, else new points */
    uint32_t tri;   /* soup triangle it lies on (its own for an uncut one) */
} face;

typedef struct classify {
    const csg_soup *cs;
    const soup *s;
    const face *F;
    const uint32_t *cls_rep; /* representative face of each class */
    const uint32_t *patch_rep; /* a face for the ray: an uncut one when the patch has one */
    uint32_t nlabels;
    int any_open;
    const csg_ray_grid *grids; /* NULL: every ray reads every triangle */
    int *wb, *wf;            /* nlabels per patch */
    const uint32_t *ray_patches;
    uint32_t nray;
    const csg_cut *cut;   /* faces from first_piece on are its pieces */
    uint32_t first_piece;
    uint8_t *fail;        /* per patch: its piece's ray met a triangle at its origin */
} classify;

/* The winding numbers in front of and behind face f's triangle: one ray
 * along the normal's largest axis; when an input is open (its winding
 * number then depends on the ray: a ray through a hole misses a sheet),
 * the median of the rays along every axis the triangle is not parallel
 * to, per input. */
static void ray_task(void *vc, unsigned t, size_t begin, size_t end) {
    (void)t;
    classify *c = vc;
    const uint32_t L = c->nlabels;
    int *w = malloc(4 * L * sizeof *w);
    if (!w) return;
    for (size_t i = begin; i < end; i++) {
        uint32_t p = c->ray_patches[i];
        uint32_t f = c->patch_rep[p], tri = c->F[f].tri, l = c->s->label[tri];
        int *wb = c->wb + (size_t)p * L, *wf = c->wf + (size_t)p * L;
        int nr = 0;
        for (int ax = c->any_open ? 0 : -1; ax < (c->any_open ? 3 : 0); ax++) {
            int facing, *r = w + (size_t)L * (1 + nr);
            if (f < c->first_piece) {
                csg_ray_winding(c->cs, c->s->label, L, tri, ax, c->grids, w, &facing);
            } else if (!csg_cut_ray_winding(c->cut, f - c->first_piece, c->cs, c->s->label, L, ax, c->grids, w,
                                            &facing)) {
                c->fail[p] = 1;
                break;
            }
            if (!facing) continue;
            /* in front: the ray left on the side the normal points to */
            for (uint32_t q = 0; q < L; q++) r[q] = w[q] - (facing < 0 && q == l);
            nr++;
        }
        for (uint32_t q = 0; q < L; q++) {
            int x = w[L + q];
            if (nr == 3) { /* the median of three */
                int y = w[2 * L + q], z = w[3 * L + q];
                x = x > y ? (y > z ? y : (x > z ? z : x)) : (x > z ? x : (y > z ? z : y));
            } else if (nr == 2 && w[2 * L + q] < x) {
                x = w[2 * L + q]; /* two disagree: the smaller, a hole rather than a phantom sheet */
            }
            wf[q] = x, wb[q] = x + (q == l); /* behind an outward face: one more */
        }
    }
    free(w);
}

static int cmp_u32x4(const void *a, const void *b) {
    const uint32_t *x = a, *y = b;
    for (int k = 0; k < 4; k++)
        if (x[k] != y[k]) return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* One boolean pass over lattice soup s: the faces of the result with
 * point ids (new points appended to *xpts, lattice units), their source
 * triangles, in *of / *ofsrc.  Closed-ness of each label in *open. */
typedef struct pass_out {
    uint32_t *tri;   /* 3 per face */
    uint32_t *src;   /* soup triangle per face */
    uint8_t *flip;   /* 1: turned against its soup triangle */
    uint32_t nf;
    double *xpts;    /* new points, lattice units */
    uint32_t nx;
} pass_out;

static void pass_out_free(pass_out *o) {
    free(o->tri), free(o->src), free(o->flip), free(o->xpts);
    memset(o, 0, sizeof *o);
}

/* *pairsp: the pairs, found here when NULL (the caller frees them).  fast:
 * cut in C where it can (csg_cut.c); *retry is set when a patch cut in C
 * needs the hook's exact ray, so the caller runs the pass again with every
 * cut in the hook. */
static cg_result pass_once(const soup *s, uint32_t nlabels, const cg_sdf *expr, const cg_csg_options *o,
                           unsigned nthreads, uint32_t **pairsp, uint64_t *npairsp, int fast, int *retry,
                           pass_out *out, uint8_t *open, cg_csg_info *info, cg_error *err) {
    memset(out, 0, sizeof *out);
    csg_soup cs = {s->P, s->np, s->T, s->nt};
    cg_result rc = CG_OK;
    uint32_t *pairs = *pairsp;
    uint64_t npairs = *npairsp, cand = 0;
    double t0 = now();
    face *F = NULL;
    uint32_t *cls = NULL, *cls_rep = NULL, *par = NULL, *patch_rep = NULL, *ray_patches = NULL;
    int *jump = NULL, *wb = NULL, *wf = NULL;
    uint32_t *jump_of = NULL;
    csg_star star = {NULL, NULL};
    uint32_t *class_patch = NULL;
    double *pts = NULL;
    csg_cut xc;
    memset(&xc, 0, sizeof xc);
    const cg_csg_cut *cut = &xc.all;
    uint8_t *cutf = NULL;

    if (o->progress) o->progress(o->progress_user, pairs ? "re-cut" : "pairs", -1);
    if (!pairs) {
        if ((rc = csg_find_pairs(&cs, NULL, nthreads, &pairs, &npairs, &cand, err))) goto done;
        *pairsp = pairs, *npairsp = npairs;
        info->candidates += cand;
    }
    info->pairs += npairs;
    double t1 = now();
    info->seconds_pairs += t1 - t0;

    cutf = calloc(s->nt + 1, 1);
    if (!cutf) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint64_t i = 0; i < 2 * npairs; i++) cutf[pairs[i]] = 1;
    uint32_t ncut = 0;
    for (uint32_t t = 0; t < s->nt; t++) ncut += cutf[t];
    info->cut += ncut;
    if (npairs) {
        pts = malloc(((size_t)s->np + 1) * 3 * sizeof *pts);
        if (!pts) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        for (size_t k = 0; k < 3 * (size_t)s->np; k++) pts[k] = (double)s->P[k];
        if (o->progress) o->progress(o->progress_user, "cut", -1);
        if ((rc = csg_cut_run(&cs, pts, pairs, npairs, o->hooks, fast, nthreads, &xc, err))) goto done;
        info->cut_fast += xc.fast_triangles, info->hook_pairs += xc.hook_pairs;
    }
    double t2 = now();
    info->seconds_cut += t2 - t1;

    if (o->progress) o->progress(o->progress_user, "classify", -1);
    /* faces: the uncut triangles, then the pieces */
    uint32_t nf = s->nt - ncut + cut->ntri;
    F = cg_alloc_big(((size_t)nf + 1) * sizeof *F);
    if (!F) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for %u faces", nf); goto done; }
    uint32_t k = 0;
    for (uint32_t t = 0; t < s->nt; t++)
        if (!cutf[t]) {
            memcpy(F[k].v, s->T + 3 * (size_t)t, sizeof F[k].v);
            F[k++].tri = t;
        }
    uint32_t first_piece = k;
    for (uint32_t i = 0; i < cut->ntri; i++) {
        memcpy(F[k].v, cut->tri + 3 * (size_t)i, sizeof F[k].v);
        F[k++].tri = cut->src[i];
    }
    /* classes: pieces with the same corners are one face of the
     * arrangement (coplanar overlaps); each class's jump of winding
     * numbers across it, in its representative's orientation */
    cls = cg_alloc_big(((size_t)nf + 1) * sizeof *cls);
    cls_rep = cg_alloc_big(((size_t)nf + 1) * sizeof *cls_rep);
    jump_of = cg_alloc_big(((size_t)nf + 1) * sizeof *jump_of); /* UINT32_MAX: its own label, +1 */
    if (!cls || !cls_rep || !jump_of) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    uint32_t ncls = 0;
    for (uint32_t f = 0; f < first_piece; f++) cls[f] = ncls, jump_of[ncls] = UINT32_MAX, cls_rep[ncls++] = f;
    uint32_t npieces = nf - first_piece, njump = 0;
    if (npieces) {
        uint32_t *key = malloc((size_t)npieces * 4 * sizeof *key);
        if (!key) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        for (uint32_t i = 0; i < npieces; i++) {
            uint32_t a = F[first_piece + i].v[0], b = F[first_piece + i].v[1], c = F[first_piece + i].v[2], x;
            if (a > b) x = a, a = b, b = x;
            if (b > c) x = b, b = c, c = x;
            if (a > b) x = a, a = b, b = x;
            key[4 * i] = a, key[4 * i + 1] = b, key[4 * i + 2] = c, key[4 * i + 3] = first_piece + i;
        }
        qsort(key, npieces, 4 * sizeof *key, cmp_u32x4);
        /* count the multi-member classes first for the jump table */
        uint32_t nmulti = 0;
        for (uint32_t i = 0; i < npieces;) {
            uint32_t j = i + 1;
            while (j < npieces && !memcmp(key + 4 * j, key + 4 * i, 3 * sizeof *key)) j++;
            if (j - i > 1) nmulti++;
            i = j;
        }
        jump = calloc((size_t)nmulti * nlabels + 1, sizeof *jump);
        if (!jump) { free(key); rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        for (uint32_t i = 0; i < npieces;) {
            uint32_t j = i + 1;
            while (j < npieces && !memcmp(key + 4 * j, key + 4 * i, 3 * sizeof *key)) j++;
            uint32_t rep = key[4 * i + 3];
            for (uint32_t m = i; m < j; m++) cls[key[4 * m + 3]] = ncls;
            cls_rep[ncls] = rep;
            jump_of[ncls] = UINT32_MAX;
            if (j - i > 1) {
                int *J = jump + (size_t)njump * nlabels;
                const uint32_t *r = F[rep].v;
                for (uint32_t m = i; m < j; m++) {
                    const uint32_t *v = F[key[4 * m + 3]].v;
                    /* same orientation as the representative: a cyclic shift */
                    int same = (v[0] == r[0] && v[1] == r[1]) || (v[0] == r[1] && v[1] == r[2]) ||
                               (v[0] == r[2] && v[1] == r[0]);
                    J[s->label[F[key[4 * m + 3]].tri]] += same ? 1 : -1;
                }
                jump_of[ncls] = njump++;
            }
            ncls++;
            i = j;
        }
        free(key);
    }
    /* edges: join classes across edges with exactly two, running
     * opposite ways, with the same jump; an edge used unevenly by a label
     * leaves that label open */
    {
        uint32_t ntot = s->np + cut->npts;
        uint32_t *rt = cg_alloc_big(((size_t)ncls + 1) * 3 * sizeof *rt);
        if (!rt) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        for (uint32_t c = 0; c < ncls; c++) memcpy(rt + 3 * (size_t)c, F[cls_rep[c]].v, 3 * sizeof *rt);
        rc = csg_star_build(rt, ncls, ntot, &star, err);
        cg_free_big(rt);
        if (rc) goto done;
    }
    par = cg_alloc_big(((size_t)ncls + 1) * sizeof *par);
    if (!par) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    cg_uf_init(par, ncls);
    int *bal = calloc(nlabels + 1, sizeof *bal);
    if (!bal) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t c = 0; c < ncls; c++) {
        const uint32_t *v = F[cls_rep[c]].v;
        for (int e = 0; e < 3; e++) {
            uint32_t a = v[e], b = v[(e + 1) % 3];
            /* the classes on a-b, from a's star: each edge once, from its
             * first class */
            const csg_corner *c0 = star.c + star.start[a], *c1 = star.c + star.start[a + 1];
            uint32_t first = UINT32_MAX, n = 0, g[2] = {0, 0};
            int dir[2] = {0, 0};
            for (const csg_corner *x = c0; x < c1; x++)
                if (x->next == b || x->prev == b) {
                    if (x->face < first) first = x->face;
                    if (n < 2) g[n] = x->face, dir[n] = x->next == b;
                    n++;
                }
            if (first != c) continue;
            if (n == 2) {
                uint32_t l0 = s->label[F[cls_rep[g[0]]].tri], l1 = s->label[F[cls_rep[g[1]]].tri];
                uint32_t j0 = jump_of[g[0]], j1 = jump_of[g[1]];
                int same_jump = j0 == UINT32_MAX && j1 == UINT32_MAX
                                    ? l0 == l1
                                    : (j0 != UINT32_MAX && j1 != UINT32_MAX &&
                                       !memcmp(jump + (size_t)j0 * nlabels, jump + (size_t)j1 * nlabels,
                                               nlabels * sizeof *jump));
                if (dir[0] != dir[1] && same_jump) {
                    cg_uf_union(par, g[0], g[1]);
                    continue;
                }
            }
            /* a boundary, an intersection curve or a fold: each label's uses */
            for (const csg_corner *x = c0; x < c1; x++) {
                if (x->next != b && x->prev != b) continue;
                uint32_t j = jump_of[x->face], l = s->label[F[cls_rep[x->face]].tri];
                int sgn = x->next == b ? 1 : -1;
                if (j == UINT32_MAX) bal[l] += sgn;
                else
                    for (uint32_t q = 0; q < nlabels; q++) bal[q] += sgn * jump[(size_t)j * nlabels + q];
            }
            for (uint32_t q = 0; q < nlabels; q++)
                if (bal[q]) open[q] = 1, bal[q] = 0;
        }
    }
    free(bal);
    /* patches */
    uint32_t npatch = 0;
    patch_rep = cg_alloc_big(((size_t)ncls + 1) * sizeof *patch_rep);
    if (!patch_rep) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    uint32_t *root_patch = patch_rep; /* patch index per root class, filled below */
    for (uint32_t c = 0; c < ncls; c++) root_patch[c] = UINT32_MAX;
    class_patch = cg_alloc_big(((size_t)ncls + 1) * sizeof *class_patch);
    if (!class_patch) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t c = 0; c < ncls; c++) {
        uint32_t r = cg_uf_find(par, c);
        if (root_patch[r] == UINT32_MAX) root_patch[r] = npatch++;
        class_patch[c] = root_patch[r];
    }
    /* a face to classify each patch from: an uncut triangle when there is
     * one (classes < first_piece are uncut triangles) */
    uint32_t *prep = par; /* par is no longer needed */
    for (uint32_t p = 0; p < npatch; p++) prep[p] = UINT32_MAX;
    for (uint32_t c = 0; c < ncls; c++) {
        uint32_t p = class_patch[c];
        if (prep[p] == UINT32_MAX || (c < first_piece && cls_rep[prep[p]] >= first_piece)) prep[p] = c;
    }
    info->patches += npatch;
    wb = calloc((size_t)npatch * nlabels + 1, sizeof *wb);
    wf = calloc((size_t)npatch * nlabels + 1, sizeof *wf);
    ray_patches = malloc(((size_t)npatch + 1) * sizeof *ray_patches);
    uint32_t *face_rep = malloc(((size_t)npatch + 1) * sizeof *face_rep);
    if (!wb || !wf || !ray_patches || !face_rep) {
        free(face_rep);
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        goto done;
    }
    uint32_t nray = 0;
    for (uint32_t p = 0; p < npatch; p++) {
        face_rep[p] = cls_rep[prep[p]];
        if (face_rep[p] < first_piece || face_rep[p] - first_piece < xc.nfast) ray_patches[nray++] = p;
    }
    int any_open = 0;
    for (uint32_t q = 0; q < nlabels; q++) any_open |= open[q];
    /* many rays: a grid per axis makes each read one cell */
    csg_ray_grid grids[3];
    memset(grids, 0, sizeof grids);
    if (nray > 16)
        for (int ax = 0; ax < 3 && !rc; ax++) rc = csg_ray_grid_build(&cs, ax, &grids[ax], err);
    uint8_t *fail = rc ? NULL : calloc((size_t)npatch + 1, 1);
    if (!rc && !fail) rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    classify cc = {&cs, s, F, cls_rep, face_rep, nlabels, any_open, nray > 16 ? grids : NULL, wb, wf, ray_patches, nray,
                   &xc, first_piece, fail};
    if (!rc) cg_parallel_for(nray > 1 ? nthreads : 1, nray, ray_task, &cc);
    for (int ax = 0; ax < 3; ax++) csg_ray_grid_free(&grids[ax]);
    for (uint32_t p = 0; !rc && p < npatch; p++)
        if (fail[p]) { /* cannot happen for a transversal cut; the hook decides if it does */
            if (o->hooks && o->hooks->winding) *retry = 1, rc = CG_ERR_UNSUPPORTED;
            else rc = cg_error_set(err, CG_ERR_UNSUPPORTED, "csg: a ray from a cut face met a triangle at its origin "
                                                            "and no exact kernel is available (cg was built without "
                                                            "the CGAL bridge)");
        }
    free(fail);
    if (rc) { free(face_rep); goto done; }
    for (uint32_t p = 0; p < npatch; p++) {
        uint32_t f = face_rep[p];
        if (f < first_piece || f - first_piece < xc.nfast) continue; /* cast above */
        int found = 0;
        rc = o->hooks->winding(&xc.hook, f - first_piece - xc.nfast, pts, s->np, s->T, s->label, s->nt, nlabels,
                               wb + (size_t)p * nlabels, wf + (size_t)p * nlabels, &found, err);
        if (rc) { free(face_rep); goto done; }
        if (!found) {
            free(face_rep);
            rc = cg_error_set(err, CG_ERR_INVALID, "csg: no clean ray found for a patch of %u faces", 1u);
            goto done;
        }
        info->hook_rays++;
    }
    free(face_rep);
    /* the faces whose sides the expression tells apart */
    uint8_t *in = malloc(nlabels + 1);
    out->tri = malloc(((size_t)ncls + 1) * 3 * sizeof *out->tri);
    out->src = malloc(((size_t)ncls + 1) * sizeof *out->src);
    out->flip = malloc((size_t)ncls + 1);
    if (!in || !out->tri || !out->src || !out->flip) {
        free(in);
        rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
        goto done;
    }
    /* patch verdicts once */
    uint8_t *verdict = malloc((size_t)npatch + 1); /* bit 0: inside behind, bit 1: inside in front */
    if (!verdict) { free(in); rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
    for (uint32_t p = 0; p < npatch; p++) {
        for (uint32_t l = 0; l < nlabels; l++) in[l] = wb[(size_t)p * nlabels + l] > 0;
        int b = cg_csg_eval(expr, in);
        for (uint32_t l = 0; l < nlabels; l++) in[l] = wf[(size_t)p * nlabels + l] > 0;
        int fr = cg_csg_eval(expr, in);
        verdict[p] = (uint8_t)(b | fr << 1);
    }
    free(in);
    for (uint32_t c = 0; c < ncls; c++) {
        uint8_t v = verdict[class_patch[c]];
        if (v == 0 || v == 3) continue;
        const face *f = &F[cls_rep[c]];
        uint32_t *t = out->tri + 3 * (size_t)out->nf;
        t[0] = f->v[0];
        if (v == 1) t[1] = f->v[1], t[2] = f->v[2];
        else t[1] = f->v[2], t[2] = f->v[1]; /* inside in front: turn it */
        /* a piece lies on its triangle in the triangle's orientation */
        out->flip[out->nf] = v != 1;
        out->src[out->nf++] = f->tri;
    }
    free(verdict);
    if (cut->npts) {
        out->xpts = malloc((size_t)cut->npts * 3 * sizeof *out->xpts);
        if (!out->xpts) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto done; }
        memcpy(out->xpts, cut->pts, (size_t)cut->npts * 3 * sizeof *out->xpts);
        out->nx = cut->npts;
    }
    info->seconds_classify += now() - t2;
done:
    csg_cut_free(&xc, o->hooks);
    free(cutf), free(pts), free(jump), free(wb), free(wf), free(ray_patches);
    csg_star_free(&star);
    cg_free_big(F), cg_free_big(cls), cg_free_big(cls_rep), cg_free_big(jump_of), cg_free_big(par), cg_free_big(class_patch),
        cg_free_big(patch_rep);
    if (rc) pass_out_free(out);
    return rc;
}

/* The pass, cut in C first (unless asked not to), again with every cut in
 * the hook when a patch needs the hook's ray.  given (taken over): the
 * pairs of a re-cut after rounding. */
static cg_result boolean_pass(const soup *s, uint32_t nlabels, const cg_sdf *expr, const cg_csg_options *o,
                              unsigned nthreads, uint32_t *given, uint64_t ngiven, pass_out *out, uint8_t *open,
                              cg_csg_info *info, cg_error *err) {
    uint32_t *pairs = given;
    uint64_t npairs = given ? ngiven : 0;
    cg_csg_info saved = *info;
    int retry = 0;
    cg_result rc = pass_once(s, nlabels, expr, o, nthreads, &pairs, &npairs, !o->cut_in_hook, &retry, out, open, info,
                             err);
    if (rc && retry) {
        uint64_t cand = info->candidates;
        double sp = info->seconds_pairs;
        *info = saved;
        info->candidates = cand, info->seconds_pairs = sp, info->retries++;
        memset(open, 0, nlabels);
        rc = pass_once(s, nlabels, expr, o, nthreads, &pairs, &npairs, 0, &retry, out, open, info, err);
    }
    free(pairs);
    return rc;
}

/* ---- the result ------------------------------------------------------------ */

/* The pass's faces as a float mesh: used points only, input points at the
 * position they came from, new ones rounded from the lattice. */
static cg_result result_mesh(const soup *s, const pass_out *po, cg_mesh *m, uint8_t **fresh, cg_error *err) {
    uint32_t ntot = s->np + po->nx;
    uint32_t *map = malloc(((size_t)ntot + 1) * sizeof *map);
    if (!map) return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    for (uint32_t i = 0; i < ntot; i++) map[i] = UINT32_MAX;
    uint32_t nv = 0;
    for (size_t k = 0; k < 3 * (size_t)po->nf; k++)
        if (map[po->tri[k]] == UINT32_MAX) map[po->tri[k]] = nv++;
    cg_result rc = cg_mesh_alloc(m, nv, 0, po->nf, 3 * po->nf, 0, err);
    if (rc) { free(map); return rc; }
    uint8_t *fr = calloc((size_t)nv + 1, 1);
    if (!fr) { free(map); cg_mesh_free(m); return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); }
    for (uint32_t i = 0; i < ntot; i++) {
        uint32_t v = map[i];
        if (v == UINT32_MAX) continue;
        float *p = m->pos + 3 * (size_t)v;
        if (i < s->np) memcpy(p, s->fpos + 3 * (size_t)i, 3 * sizeof *p);
        else
            for (int k = 0; k < 3; k++) p[k] = (float)(po->xpts[3 * (size_t)(i - s->np) + k] / s->scale);
        fr[v] = i >= s->np || (s->fresh && s->fresh[i]);
    }
    for (size_t k = 0; k < 3 * (size_t)po->nf; k++) m->corners[k] = map[po->tri[k]];
    free(map);
    *fresh = fr;
    return CG_OK;
}

/* The rounded result m as a one-label soup (fresh: its new vertices) and
 * what rounding broke: pairs of faces with a new vertex that cross or
 * touch others beyond shared corners (*pairs, 2 each), and faces that
 * rounding made degenerate (*degenerate, dropped from the soup). */
static cg_result rounding_defects(const cg_mesh *m, double scale, const uint8_t *fresh, unsigned nthreads, soup *s,
                                  uint32_t **pairs, uint64_t *npairs, uint32_t *degenerate, cg_error *err) {
    const cg_mesh *one[1] = {m};
    *degenerate = 0, *pairs = NULL, *npairs = 0;
    cg_result rc = build_soup(one, 1, scale, fresh, s, degenerate, err);
    if (rc) return rc;
    uint8_t *only = calloc(s->nt + 1, 1);
    if (!only) return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *T = s->T + 3 * (size_t)t;
        only[t] = s->fresh[T[0]] || s->fresh[T[1]] || s->fresh[T[2]];
    }
    csg_soup cs = {s->P, s->np, s->T, s->nt};
    rc = csg_find_pairs_near(&cs, only, nthreads, pairs, npairs, err);
    free(only);
    return rc;
}

/* Normals, uvs and colours of the result, when every input has them:
 * each corner takes its source triangle's attributes at the corner's
 * barycentric coordinates (clamped to the triangle), normals turned with
 * faces that were turned; then vertices are split where corners disagree
 * (seams between inputs, and the inputs' own seams). */
static cg_result carry_attributes(const cg_mesh *const *m, uint32_t n, const soup *s, const uint32_t *org,
                                  cg_mesh *res, cg_error *err) {
    unsigned attrs = CG_ATTR_NORMAL | CG_ATTR_UV | CG_ATTR_COLOR;
    for (uint32_t i = 0; i < n; i++)
        attrs &= (m[i]->nrm ? CG_ATTR_NORMAL : 0) | (m[i]->uv ? CG_ATTR_UV : 0) | (m[i]->col ? CG_ATTR_COLOR : 0);
    if (!attrs || !res->nf) return CG_OK;
    const uint32_t nc = 3 * res->nf;
    enum { W = 1 + 3 + 2 + 4 }; /* vertex, normal, uv, colour */
    uint32_t *rec = malloc((size_t)nc * W * sizeof *rec), *ids = malloc((size_t)nc * sizeof *ids);
    if (!rec || !ids) { free(rec), free(ids); return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); }
    for (uint32_t f = 0; f < res->nf; f++) {
        const uint32_t *o = org + 4 * (size_t)f;
        const cg_mesh *src = m[o[0]];
        const uint32_t *sc = s->corner + 3 * (size_t)o[2];
        const float *A = src->pos + 3 * (size_t)sc[0], *B = src->pos + 3 * (size_t)sc[1], *C = src->pos + 3 * (size_t)sc[2];
        double e0[3], e1[3];
        for (int k = 0; k < 3; k++) e0[k] = (double)B[k] - A[k], e1[k] = (double)C[k] - A[k];
        double d00 = 0, d01 = 0, d11 = 0;
        for (int k = 0; k < 3; k++) d00 += e0[k] * e0[k], d01 += e0[k] * e1[k], d11 += e1[k] * e1[k];
        double den = d00 * d11 - d01 * d01;
        for (int j = 0; j < 3; j++) {
            uint32_t c = 3 * f + (uint32_t)j, v = res->corners[c];
            const float *p = res->pos + 3 * (size_t)v;
            double d20 = 0, d21 = 0;
            for (int k = 0; k < 3; k++) {
                double q = (double)p[k] - A[k];
                d20 += q * e0[k], d21 += q * e1[k];
            }
            double b1 = den > 0 ? (d11 * d20 - d01 * d21) / den : 0, b2 = den > 0 ? (d00 * d21 - d01 * d20) / den : 0;
            b1 = b1 < 0 ? 0 : b1 > 1 ? 1 : b1, b2 = b2 < 0 ? 0 : b2 > 1 - b1 ? 1 - b1 : b2;
            double w[3] = {1 - b1 - b2, b1, b2};
            float a[9] = {0};
            if (attrs & CG_ATTR_NORMAL) {
                double nn[3] = {0, 0, 0}, l = 0;
                for (int k = 0; k < 3; k++)
                    for (int q = 0; q < 3; q++) nn[k] += w[q] * src->nrm[3 * (size_t)sc[q] + k];
                for (int k = 0; k < 3; k++) l += nn[k] * nn[k];
                l = l > 0 ? (o[3] ? -1 : 1) / sqrt(l) : 0;
                for (int k = 0; k < 3; k++) a[k] = (float)(nn[k] * l);
            }
            if (attrs & CG_ATTR_UV)
                for (int k = 0; k < 2; k++) {
                    double x = 0;
                    for (int q = 0; q < 3; q++) x += w[q] * src->uv[2 * (size_t)sc[q] + k];
                    a[3 + k] = (float)x;
                }
            if (attrs & CG_ATTR_COLOR)
                for (int k = 0; k < 4; k++) {
                    double x = 0;
                    for (int q = 0; q < 3; q++) x += w[q] * src->col[4 * (size_t)sc[q] + k];
                    a[5 + k] = (float)x;
                }
            rec[(size_t)c * W] = v;
            memcpy(rec + (size_t)c * W + 1, a, sizeof a);
        }
    }
    uint32_t nv = cg_dedupe_records(rec, nc, W, ids);
    cg_mesh out;
    cg_mesh_init(&out);
    cg_result rc = nv == UINT32_MAX ? cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory")
                                    : cg_mesh_alloc(&out, nv, attrs, res->nf, nc, 0, err);
    if (!rc) {
        for (uint32_t c = 0; c < nc; c++) {
            uint32_t v = ids[c];
            const uint32_t *r = rec + (size_t)c * W;
            float a[9];
            memcpy(a, r + 1, sizeof a);
            memcpy(out.pos + 3 * (size_t)v, res->pos + 3 * (size_t)r[0], 3 * sizeof(float));
            if (out.nrm) memcpy(out.nrm + 3 * (size_t)v, a, 3 * sizeof(float));
            if (out.uv) memcpy(out.uv + 2 * (size_t)v, a + 3, 2 * sizeof(float));
            if (out.col) memcpy(out.col + 4 * (size_t)v, a + 5, 4 * sizeof(float));
            out.corners[c] = v;
        }
        cg_mesh_move(res, &out);
    }
    free(rec), free(ids);
    return rc;
}

cg_result cg_csg_boolean(const cg_mesh *const *meshes, uint32_t n, const cg_sdf *expr, const cg_csg_options *o,
                         cg_mesh *out, uint32_t **origin, cg_csg_info *info, cg_error *err) {
    cg_csg_info dummy;
    if (!info) info = &dummy;
    memset(info, 0, sizeof *info);
    if (origin) *origin = NULL;
    double t0 = now();
    if (!meshes || !n || !expr || !out || !o) return cg_error_set(err, CG_ERR_INVALID, "csg: no input");
    cg_result rc = cg_csg_check_expression(expr, err);
    if (rc) return rc;
    if (cg_sdf_external_count(expr) != n)
        return cg_error_set(err, CG_ERR_INVALID, "csg: the expression names %u meshes, %u given",
                            cg_sdf_external_count(expr), n);
    unsigned nthreads = o->threads > 0 ? (unsigned)o->threads : 2;
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (o->threads <= 0 && ncpu > 0) nthreads = (unsigned)ncpu;
    int rounds = o->max_rounds > 0 ? o->max_rounds : 3;

    soup s;
    double scale = lattice_scale(meshes, n);
    if ((rc = build_soup(meshes, n, scale, NULL, &s, &info->degenerate, err))) return rc;
    info->triangles_in = s.nt + info->degenerate;
    /* an input that bounds nothing (no triangle, a flat sheet: no signed
     * volume) cannot take part in a boolean */
    {
        double *vol = calloc(n, sizeof *vol), lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        if (!vol) { soup_free(&s); return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); }
        for (uint32_t t = 0; t < s.nt; t++) {
            const int64_t *a = s.P + 3 * (size_t)s.T[3 * (size_t)t], *b = s.P + 3 * (size_t)s.T[3 * (size_t)t + 1],
                          *c = s.P + 3 * (size_t)s.T[3 * (size_t)t + 2];
            vol[s.label[t]] += (double)a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) +
                               (double)a[1] * ((double)b[2] * c[0] - (double)b[0] * c[2]) +
                               (double)a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
        }
        for (uint32_t i = 0; i < s.np; i++)
            for (int k = 0; k < 3; k++) {
                double x = (double)s.P[3 * (size_t)i + k];
                lo[k] = x < lo[k] ? x : lo[k], hi[k] = x > hi[k] ? x : hi[k];
            }
        double d = 0;
        for (int k = 0; k < 3; k++) d += s.np ? (hi[k] - lo[k]) * (hi[k] - lo[k]) : 0;
        d = sqrt(d);
        for (uint32_t i = 0; i < n; i++)
            if (!(fabs(vol[i]) / 6 > 1e-9 * d * d * d)) {
                free(vol), soup_free(&s);
                return cg_error_set(err, CG_ERR_INVALID,
                                    "csg: input %u defines no volume (%s): a boolean needs solids, closed or nearly so",
                                    i + 1, meshes[i]->nf ? "a sheet with no inside" : "no faces");
            }
        free(vol);
    }
    uint8_t *open = calloc(n + 1, 1);
    if (!open) { soup_free(&s); return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); }
    pass_out po;
    rc = boolean_pass(&s, n, expr, o, nthreads, NULL, 0, &po, open, info, err);
    for (uint32_t i = 0; i < n; i++) info->open_inputs += open[i];
    if (rc) { free(open); soup_free(&s); return rc; }
    /* provenance before the mesh replaces the soup */
    /* each face's origin: input, input face, soup triangle, turned */
    uint32_t *org = malloc(((size_t)po.nf + 1) * 4 * sizeof *org);
    if (!org) { rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory"); goto fail; }
    for (uint32_t f = 0; f < po.nf; f++)
        org[4 * f] = s.label[po.src[f]], org[4 * f + 1] = s.src[po.src[f]], org[4 * f + 2] = po.src[f],
        org[4 * f + 3] = po.flip[f];
    cg_mesh res;
    cg_mesh_init(&res);
    uint8_t *fresh = NULL;
    if ((rc = result_mesh(&s, &po, &res, &fresh, err))) goto fail;
    /* rounding: test the faces with new vertices; while rounding left
     * crossings, cut the result again (its own union) along those, a few
     * rounds */
    uint64_t bad = 0;
    cg_sdf self;
    cg_sdf_init(&self);
    int32_t leaf = cg_sdf_external(&self, "result");
    if (leaf < 0 || (rc = cg_sdf_finish(&self, leaf, err))) { cg_sdf_free(&self); cg_mesh_free(&res); free(fresh); goto fail; }
    for (int r = 0; po.nx; r++) {
        soup s2;
        uint32_t *pairs2 = NULL, deg = 0;
        uint64_t np2 = 0;
        rc = rounding_defects(&res, scale, fresh, nthreads, &s2, &pairs2, &np2, &deg, err);
        free(fresh), fresh = NULL;
        if (rc) { soup_free(&s2); break; }
        bad = np2 + deg;
        if (!bad || r == rounds) { free(pairs2); soup_free(&s2); break; }
        pass_out p2;
        uint8_t open2 = 0;
        rc = boolean_pass(&s2, 1, &self, o, nthreads, pairs2, np2, &p2, &open2, info, err);
        if (rc) { soup_free(&s2); break; }
        cg_mesh r2;
        cg_mesh_init(&r2);
        rc = result_mesh(&s2, &p2, &r2, &fresh, err);
        if (!rc) {
            uint32_t *o2 = malloc(((size_t)p2.nf + 1) * 4 * sizeof *o2);
            if (!o2) rc = cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory");
            else {
                for (uint32_t f = 0; f < p2.nf; f++) {
                    uint32_t prev = s2.src[p2.src[f]]; /* the rounded result's face */
                    memcpy(o2 + 4 * f, org + 4 * prev, 4 * sizeof *o2);
                    o2[4 * f + 3] ^= p2.flip[f];
                }
                free(org), org = o2;
            }
        }
        pass_out_free(&p2);
        soup_free(&s2);
        if (rc) { cg_mesh_free(&r2); break; }
        cg_mesh_move(&res, &r2);
        info->rounds++;
    }
    free(fresh);
    cg_sdf_free(&self);
    if (rc) { cg_mesh_free(&res); goto fail; }
    info->crossings_left = bad;
    if ((rc = csg_make_manifold(&res, scale, &info->split, err))) { cg_mesh_free(&res); goto fail; }
    csg_solid sv;
    if ((rc = csg_check_solid(&res, &sv, err))) { cg_mesh_free(&res); goto fail; }
    info->closed = sv.closed, info->manifold = sv.manifold, info->volume = sv.volume;
    info->boundary_edges = sv.boundary, info->nonmanifold_edges = sv.nonmanifold_edges;
    info->nonmanifold_vertices = sv.nonmanifold_vertices;
    if ((rc = carry_attributes(meshes, n, &s, org, &res, err))) { cg_mesh_free(&res); goto fail; }
    cg_mesh_move(out, &res);
    if (origin) {
        for (uint32_t f = 0; f < out->nf; f++) org[2 * f] = org[4 * f], org[2 * f + 1] = org[4 * f + 1];
        *origin = org, org = NULL;
    }
    info->seconds_total = now() - t0;
fail:
    free(org);
    pass_out_free(&po);
    free(open);
    soup_free(&s);
    return rc;
}
