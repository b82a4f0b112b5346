/* cg_tet.c - the tetrahedral mesh type, its quality and its boundary (cg_tet.h). */
#include "cg_tet.h"
#include "cg_winding.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void cg_tetmesh_init(cg_tetmesh *t) { memset(t, 0, sizeof *t); }

void cg_tetmesh_free(cg_tetmesh *t) {
    free(t->pos);
    free(t->tets);
    free(t->faces);
    free(t->region);
    memset(t, 0, sizeof *t);
}

cg_result cg_tetmesh_alloc(cg_tetmesh *t, uint32_t np, uint32_t nt, uint32_t nb, cg_error *err) {
    cg_tetmesh_free(t);
    t->pos = malloc(3 * sizeof(double) * ((size_t)np + 1));
    t->tets = malloc(4 * sizeof(uint32_t) * ((size_t)nt + 1));
    t->faces = nb ? malloc(3 * sizeof(uint32_t) * (size_t)nb) : NULL;
    if (!t->pos || !t->tets || (nb && !t->faces)) {
        cg_tetmesh_free(t);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u points and %u tets", np, nt);
    }
    t->np = np, t->nt = nt, t->nb = nb;
    return CG_OK;
}

cg_result cg_tetmesh_validate(const cg_tetmesh *t, const char *src, cg_error *err) {
    if (!src) src = "<tet mesh>";
    for (uint32_t i = 0; i < t->np; i++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(t->pos[3 * (size_t)i + k]))
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: point %u has a non-finite coordinate", src, i);
    for (uint32_t i = 0; i < t->nt; i++) {
        const uint32_t *q = t->tets + 4 * (size_t)i;
        for (int k = 0; k < 4; k++) {
            if (q[k] >= t->np)
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: tet %u has point %u out of range (%u points)", src, i,
                                    q[k], t->np);
            for (int l = 0; l < k; l++)
                if (q[l] == q[k])
                    return cg_error_set(err, CG_ERR_PARSE, "%.200s: tet %u repeats point %u", src, i, q[k]);
        }
    }
    for (uint32_t i = 0; i < t->nb; i++)
        for (int k = 0; k < 3; k++)
            if (t->faces[3 * (size_t)i + k] >= t->np)
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: face %u has point %u out of range (%u points)", src,
                                    i, t->faces[3 * (size_t)i + k], t->np);
    return CG_OK;
}

static inline void sub3(double *r, const double *a, const double *b) {
    r[0] = a[0] - b[0], r[1] = a[1] - b[1], r[2] = a[2] - b[2];
}
static inline void cross3(double *r, const double *a, const double *b) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}
static inline double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double cg_tet_volume6(const cg_tetmesh *t, uint32_t i) {
    const uint32_t *q = t->tets + 4 * (size_t)i;
    const double *p0 = t->pos + 3 * (size_t)q[0];
    double a[3], b[3], c[3], x[3];
    sub3(a, t->pos + 3 * (size_t)q[1], p0);
    sub3(b, t->pos + 3 * (size_t)q[2], p0);
    sub3(c, t->pos + 3 * (size_t)q[3], p0);
    cross3(x, b, c);
    return dot3(a, x);
}

/* The outward faces of a positive tet (a b c d): (a c b), (a b d), (b c d), (a d c). */
static const uint8_t face_of[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

cg_result cg_tet_quality_compute(const cg_tetmesh *t, cg_tet_quality *q, cg_error *err) {
    memset(q, 0, sizeof *q);
    q->points = t->np, q->tets = t->nt;
    q->min_dihedral = 180, q->max_dihedral = 0;
    q->min_volume = INFINITY, q->max_volume = -INFINITY;
    double sum_re = 0;
    uint32_t good = 0;
    for (uint32_t i = 0; i < t->nt; i++) {
        const uint32_t *tt = t->tets + 4 * (size_t)i;
        const double *p[4];
        for (int k = 0; k < 4; k++) p[k] = t->pos + 3 * (size_t)tt[k];
        double a[3], b[3], c[3], x[3];
        sub3(a, p[1], p[0]);
        sub3(b, p[2], p[0]);
        sub3(c, p[3], p[0]);
        cross3(x, b, c);
        double v6 = dot3(a, x), v = v6 / 6;
        q->volume += v;
        if (v < q->min_volume) q->min_volume = v;
        if (v > q->max_volume) q->max_volume = v;
        /* the six edges: shortest and longest */
        static const uint8_t E[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
        double lmin = INFINITY, lmax = 0;
        for (int e = 0; e < 6; e++) {
            double d[3];
            sub3(d, p[E[e][1]], p[E[e][0]]);
            double l = sqrt(dot3(d, d));
            if (l < lmin) lmin = l;
            if (l > lmax) lmax = l;
        }
        double tiny = 1e-12 * lmax * lmax * lmax;
        if (fabs(v) <= tiny) {
            q->zero++;
            continue;
        }
        if (v < 0) {
            q->negative++;
            continue;
        }
        /* circumradius: |a|^2 (b x c) + |b|^2 (c x a) + |c|^2 (a x b) over 2 a.(b x c) */
        double bc[3], ca[3], ab[3];
        cross3(bc, b, c), cross3(ca, c, a), cross3(ab, a, b);
        double la = dot3(a, a), lb = dot3(b, b), lc = dot3(c, c), r[3];
        for (int k = 0; k < 3; k++) r[k] = la * bc[k] + lb * ca[k] + lc * ab[k];
        double R = sqrt(dot3(r, r)) / (2 * v6);
        double re = R / lmin;
        sum_re += re, good++;
        if (re > q->max_radius_edge) q->max_radius_edge = re;
        /* dihedral angle between two faces = 180 - the angle of their outward normals */
        double n[4][3];
        for (int f = 0; f < 4; f++) {
            double u[3], w[3];
            sub3(u, p[face_of[f][1]], p[face_of[f][0]]);
            sub3(w, p[face_of[f][2]], p[face_of[f][0]]);
            cross3(n[f], u, w);
            double l = sqrt(dot3(n[f], n[f]));
            for (int k = 0; k < 3; k++) n[f][k] /= l;
        }
        for (int f = 0; f < 4; f++)
            for (int g = f + 1; g < 4; g++) {
                double cs = -dot3(n[f], n[g]);
                if (cs > 1) cs = 1;
                if (cs < -1) cs = -1;
                double ang = acos(cs) * (180.0 / 3.14159265358979323846);
                if (ang < q->min_dihedral) q->min_dihedral = ang;
                if (ang > q->max_dihedral) q->max_dihedral = ang;
            }
    }
    if (!good) q->min_dihedral = q->max_dihedral = 0;
    if (!t->nt) q->min_volume = q->max_volume = 0;
    q->mean_radius_edge = good ? sum_re / good : 0;
    uint32_t *faces, nb;
    cg_result r = cg_tet_boundary_faces(t, NULL, &faces, &nb, NULL, err);
    if (r != CG_OK) return r;
    q->boundary_faces = nb;
    free(faces);
    return CG_OK;
}

void cg_tet_quality_print_json(const cg_tet_quality *q, FILE *f) {
    fprintf(f,
            "{\"points\": %u, \"tets\": %u, \"boundary_faces\": %u, \"volume\": %.17g, \"negative_tets\": %u, "
            "\"zero_volume_tets\": %u, \"min_tet_volume\": %.9g, \"max_tet_volume\": %.9g, \"min_dihedral\": %.6f, "
            "\"max_dihedral\": %.6f, \"max_radius_edge\": %.6f, \"mean_radius_edge\": %.6f}",
            q->points, q->tets, q->boundary_faces, q->volume, q->negative, q->zero, q->min_volume, q->max_volume,
            q->min_dihedral, q->max_dihedral, q->max_radius_edge, q->mean_radius_edge);
}

void cg_tet_quality_print_text(const cg_tet_quality *q, const char *name, FILE *f) {
    fprintf(f, "%s: %u points, %u tets, %u boundary faces, volume %.9g\n", name, q->points, q->tets, q->boundary_faces,
            q->volume);
    fprintf(f, "  dihedral angles %.3f .. %.3f deg, radius-edge ratio max %.4f (mean %.4f)\n", q->min_dihedral,
            q->max_dihedral, q->max_radius_edge, q->mean_radius_edge);
    fprintf(f, "  %u negative, %u zero-volume tets; tet volume %.6g .. %.6g\n", q->negative, q->zero, q->min_volume,
            q->max_volume);
}

/* ---- boundary: faces bucketed by their smallest point, sorted within -------- */

typedef struct face_key {
    uint64_t key; /* (middle << 32) | largest point */
    uint32_t id;  /* tet * 4 + local face */
    uint32_t pad;
} face_key;

static int cmp_key(const void *a, const void *b) {
    uint64_t x = ((const face_key *)a)->key, y = ((const face_key *)b)->key;
    return x < y ? -1 : x > y;
}

static void sort3(const uint32_t *f, uint32_t s[3]) {
    uint32_t a = f[0], b = f[1], c = f[2], t;
    if (a > b) t = a, a = b, b = t;
    if (b > c) t = b, b = c, c = t;
    if (a > b) t = a, a = b, b = t;
    s[0] = a, s[1] = b, s[2] = c;
}

cg_result cg_tet_boundary_faces(const cg_tetmesh *t, const uint8_t *keep, uint32_t **faces, uint32_t *nfaces,
                                uint32_t *nonmanifold, cg_error *err) {
    *faces = NULL, *nfaces = 0;
    if (nonmanifold) *nonmanifold = 0;
    if (t->nt > UINT32_MAX / 4) return cg_error_set(err, CG_ERR_INVALID, "%u tets: too many for the face table", t->nt);
    uint32_t nf = 0;
    for (uint32_t i = 0; i < t->nt; i++)
        if (!keep || keep[i]) nf += 4;
    uint32_t *start = calloc((size_t)t->np + 2, sizeof *start);
    face_key *fk = malloc(sizeof *fk * ((size_t)nf + 1));
    uint32_t *tri = malloc(3 * sizeof *tri * ((size_t)nf + 1));
    if (!start || !fk || !tri) {
        free(start), free(fk), free(tri);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for the faces of %u tets", t->nt);
    }
    /* counting sort by the smallest point */
    for (uint32_t i = 0; i < t->nt; i++) {
        if (keep && !keep[i]) continue;
        for (int l = 0; l < 4; l++) {
            uint32_t f[3], s[3];
            for (int k = 0; k < 3; k++) f[k] = t->tets[4 * (size_t)i + face_of[l][k]];
            sort3(f, s);
            start[s[0] + 2]++;
        }
    }
    for (uint32_t v = 0; v < t->np; v++) start[v + 2] += start[v + 1];
    for (uint32_t i = 0; i < t->nt; i++) {
        if (keep && !keep[i]) continue;
        for (int l = 0; l < 4; l++) {
            uint32_t f[3], s[3];
            for (int k = 0; k < 3; k++) f[k] = t->tets[4 * (size_t)i + face_of[l][k]];
            sort3(f, s);
            face_key *e = &fk[start[s[0] + 1]++];
            e->key = (uint64_t)s[1] << 32 | s[2];
            e->id = i * 4 + (uint32_t)l;
            e->pad = 0;
        }
    }
    /* start[v] .. start[v + 1] is now bucket v */
    uint32_t nb = 0, nm = 0;
    for (uint32_t v = 0; v < t->np; v++) {
        uint32_t b0 = start[v], b1 = start[v + 1], n = b1 - b0;
        face_key *e = fk + b0;
        if (n > 16) qsort(e, n, sizeof *e, cmp_key);
        else
            for (uint32_t i = 1; i < n; i++) {
                face_key x = e[i];
                uint32_t j = i;
                while (j > 0 && e[j - 1].key > x.key) e[j] = e[j - 1], j--;
                e[j] = x;
            }
        for (uint32_t i = 0; i < n;) {
            uint32_t j = i + 1;
            while (j < n && e[j].key == e[i].key) j++;
            if (j - i == 1) {
                uint32_t tt = e[i].id >> 2, l = e[i].id & 3;
                for (int k = 0; k < 3; k++) tri[3 * (size_t)nb + k] = t->tets[4 * (size_t)tt + face_of[l][k]];
                nb++;
            } else if (j - i > 2) {
                nm++;
            }
            i = j;
        }
    }
    free(start), free(fk);
    if (nonmanifold) *nonmanifold = nm;
    *faces = tri, *nfaces = nb;
    return CG_OK;
}

cg_result cg_tet_boundary(const cg_tetmesh *t, const uint8_t *keep, cg_mesh *out, uint32_t *nonmanifold,
                          cg_error *err) {
    cg_mesh_init(out);
    uint32_t *tri, nb;
    cg_result r = cg_tet_boundary_faces(t, keep, &tri, &nb, nonmanifold, err);
    if (r != CG_OK) return r;
    uint32_t *vmap = malloc(sizeof *vmap * ((size_t)t->np + 1));
    if (!vmap) {
        free(tri);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u points", t->np);
    }
    /* compact the points */
    for (uint32_t v = 0; v < t->np; v++) vmap[v] = UINT32_MAX;
    uint32_t nv = 0;
    for (size_t i = 0; i < 3 * (size_t)nb; i++)
        if (vmap[tri[i]] == UINT32_MAX) vmap[tri[i]] = nv++;
    r = cg_mesh_alloc(out, nv, 0, nb, 3 * nb, 0, err);
    if (r == CG_OK) {
        for (uint32_t v = 0; v < t->np; v++)
            if (vmap[v] != UINT32_MAX)
                for (int k = 0; k < 3; k++) out->pos[3 * (size_t)vmap[v] + k] = (float)t->pos[3 * (size_t)v + k];
        for (size_t i = 0; i < 3 * (size_t)nb; i++) out->corners[i] = vmap[tri[i]];
    }
    free(vmap), free(tri);
    return r;
}

/* ---- clipping by a plane ------------------------------------------------- */

cg_result cg_tet_clip_mask(const cg_tetmesh *t, const double plane[4], uint8_t **keep, uint32_t *kept, cg_error *err) {
    *keep = malloc((size_t)t->nt + 1);
    if (!*keep) return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u tets", t->nt);
    uint32_t k = 0;
    for (uint32_t i = 0; i < t->nt; i++) {
        double s = 0;
        for (int c = 0; c < 4; c++) s += dot3(plane, t->pos + 3 * (size_t)t->tets[4 * (size_t)i + c]);
        (*keep)[i] = s / 4 <= plane[3];
        k += (*keep)[i];
    }
    if (kept) *kept = k;
    return CG_OK;
}

uint32_t cg_mesh_clip_faces(cg_mesh *m, const double plane[4]) {
    uint32_t nf = 0, nc = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f), start = m->offsets ? m->offsets[f] : 3 * f;
        double s = 0;
        for (uint32_t j = 0; j < k; j++) {
            const float *p = m->pos + 3 * (size_t)m->corners[start + j];
            s += plane[0] * p[0] + plane[1] * p[1] + plane[2] * p[2];
        }
        if (k && s / k > plane[3]) continue; /* on the side the normal points to: cut away */
        /* compact in place: the kept face's corners move down */
        memmove(m->corners + nc, m->corners + start, sizeof *m->corners * k);
        if (m->offsets) m->offsets[nf] = nc;
        if (m->group) m->group[nf] = m->group[f];
        if (m->material) m->material[nf] = m->material[f];
        nc += k, nf++;
    }
    uint32_t removed = m->nf - nf;
    m->nf = nf, m->ncorners = nc;
    if (m->offsets) m->offsets[nf] = nc;
    return removed;
}

/* ---- regions: keep what the surface encloses ----------------------------- */

cg_result cg_tet_keep_inside(cg_tetmesh *t, const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                             uint32_t *dropped, cg_error *err) {
    if (dropped) *dropped = 0;
    if (!t->region || !t->nt) return CG_OK;
    uint32_t maxr = 0;
    for (uint32_t i = 0; i < t->nt; i++)
        if (t->region[i] > maxr) maxr = t->region[i];
    if (maxr > t->nt) return cg_error_set(err, CG_ERR_INVALID, "region number %u of %u tets", maxr, t->nt);
    /* 0 = not seen, 1 = outside, 2 = inside */
    uint8_t *state = calloc((size_t)maxr + 1, 1);
    uint32_t *pmap = malloc(sizeof *pmap * ((size_t)t->np + 1));
    if (!state || !pmap) {
        free(state), free(pmap);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u regions", maxr);
    }
    cg_winding w;
    cg_result r = cg_winding_build(&w, pos, nv, tris, ntris, 0, err);
    if (r != CG_OK) {
        free(state), free(pmap);
        return r;
    }
    for (uint32_t i = 0; i < t->nt; i++) {
        uint32_t g = t->region[i];
        if (state[g]) continue;
        double c[3] = {0, 0, 0};
        for (int k = 0; k < 4; k++)
            for (int j = 0; j < 3; j++) c[j] += t->pos[3 * (size_t)t->tets[4 * (size_t)i + k] + j] / 4;
        /* exact for the usual one or two regions, the tree's for many */
        double wn = maxr <= 16 ? cg_winding_number_exact(&w, c) : cg_winding_number(&w, c);
        state[g] = wn > 0.5 ? 2 : 1;
    }
    cg_winding_free(&w);
    uint32_t nt = 0;
    for (uint32_t i = 0; i < t->nt; i++) {
        if (state[t->region[i]] != 2) continue;
        memmove(t->tets + 4 * (size_t)nt, t->tets + 4 * (size_t)i, 4 * sizeof *t->tets);
        t->region[nt++] = t->region[i];
    }
    free(state);
    if (dropped) *dropped = t->nt - nt;
    if (nt == t->nt) {
        free(pmap);
        return CG_OK;
    }
    t->nt = nt;
    /* the points only dropped tets used go too, the rest keep their order */
    for (uint32_t v = 0; v < t->np; v++) pmap[v] = UINT32_MAX;
    for (size_t i = 0; i < 4 * (size_t)nt; i++) pmap[t->tets[i]] = 0;
    uint32_t np = 0;
    for (uint32_t v = 0; v < t->np; v++)
        if (pmap[v] != UINT32_MAX) {
            pmap[v] = np;
            memmove(t->pos + 3 * (size_t)np, t->pos + 3 * (size_t)v, 3 * sizeof *t->pos);
            np++;
        }
    for (size_t i = 0; i < 4 * (size_t)nt; i++) t->tets[i] = pmap[t->tets[i]];
    t->np = np;
    free(pmap);
    /* faces given before no longer index the points */
    free(t->faces);
    t->faces = NULL, t->nb = 0;
    return CG_OK;
}
