/* cg_mesh.c - lifetime, validation and exact welding of cg_mesh. */
#include "cg_mesh.h"
#include "cg_triangulate.h"
#include "cg_alloc_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

cg_result cg_error_set(cg_error *err, cg_result code, const char *fmt, ...) {
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return code;
}

const char *cg_result_name(cg_result r) {
    switch (r) {
    case CG_OK: return "ok";
    case CG_ERR_NOMEM: return "out of memory";
    case CG_ERR_IO: return "i/o error";
    case CG_ERR_PARSE: return "parse error";
    case CG_ERR_INVALID: return "invalid argument";
    case CG_ERR_UNSUPPORTED: return "unsupported";
    case CG_ERR_TOPOLOGY: return "topology error";
    }
    return "unknown error";
}

void cg_mesh_init(cg_mesh *m) { memset(m, 0, sizeof *m); }

static void free_names(char **names, uint32_t n) {
    for (uint32_t i = 0; i < n; i++) free(names[i]);
    free(names);
}

void cg_mesh_free(cg_mesh *m) {
    if (!m) return;
    free(m->pos); free(m->nrm); free(m->uv); free(m->col);
    free(m->corners); free(m->offsets);
    free(m->group); free(m->material);
    free_names(m->group_names, m->ngroup_names);
    free_names(m->material_names, m->nmaterial_names);
    free(m->mtllib);
    memset(m, 0, sizeof *m);
}

void cg_mesh_move(cg_mesh *dst, cg_mesh *src) {
    if (dst == src) return;
    cg_mesh_free(dst);
    *dst = *src;
    memset(src, 0, sizeof *src);
}

static void *dup_array(const void *p, size_t bytes, int *fail) {
    if (!p) return NULL;
    void *q = malloc(bytes ? bytes : 1);
    if (!q) { *fail = 1; return NULL; }
    memcpy(q, p, bytes);
    return q;
}

static char **dup_names(char **names, uint32_t n, int *fail) {
    if (!names) return NULL;
    char **out = calloc(n ? n : 1, sizeof *out);
    if (!out) { *fail = 1; return NULL; }
    for (uint32_t i = 0; i < n; i++)
        if (names[i] && !(out[i] = strdup(names[i]))) *fail = 1;
    return out;
}

cg_result cg_mesh_copy(cg_mesh *dst, const cg_mesh *src, cg_error *err) {
    cg_mesh m;
    int fail = 0;
    size_t nv = src->nv, nf = src->nf;
    cg_mesh_init(&m);
    m.nv = src->nv; m.nf = src->nf; m.ncorners = src->ncorners;
    m.pos = dup_array(src->pos, nv * 3 * sizeof(float), &fail);
    m.nrm = dup_array(src->nrm, nv * 3 * sizeof(float), &fail);
    m.uv = dup_array(src->uv, nv * 2 * sizeof(float), &fail);
    m.col = dup_array(src->col, nv * 4 * sizeof(float), &fail);
    m.corners = dup_array(src->corners, (size_t)src->ncorners * sizeof(uint32_t), &fail);
    m.offsets = dup_array(src->offsets, (nf + 1) * sizeof(uint32_t), &fail);
    m.group = dup_array(src->group, nf * sizeof(uint32_t), &fail);
    m.material = dup_array(src->material, nf * sizeof(uint32_t), &fail);
    m.group_names = dup_names(src->group_names, src->ngroup_names, &fail);
    m.ngroup_names = src->ngroup_names;
    m.material_names = dup_names(src->material_names, src->nmaterial_names, &fail);
    m.nmaterial_names = src->nmaterial_names;
    if (src->mtllib && !(m.mtllib = strdup(src->mtllib))) fail = 1;
    if (fail) {
        cg_mesh_free(&m);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory copying a mesh of %u vertices", src->nv);
    }
    cg_mesh_move(dst, &m);
    return CG_OK;
}

cg_result cg_mesh_alloc(cg_mesh *m, uint32_t nv, unsigned attrs, uint32_t nf,
                        uint32_t ncorners, int force_offsets, cg_error *err) {
    cg_mesh_free(m);
    m->nv = nv; m->nf = nf; m->ncorners = ncorners;
    size_t v = nv ? nv : 1;
    m->pos = cg_alloc_big(v * 3 * sizeof(float));
    if (attrs & CG_ATTR_NORMAL) m->nrm = cg_alloc_big(v * 3 * sizeof(float));
    if (attrs & CG_ATTR_UV) m->uv = cg_alloc_big(v * 2 * sizeof(float));
    if (attrs & CG_ATTR_COLOR) m->col = cg_alloc_big(v * 4 * sizeof(float));
    m->corners = cg_alloc_big((ncorners ? (size_t)ncorners : 1) * sizeof(uint32_t));
    if (force_offsets || (uint64_t)ncorners != 3ull * nf)
        m->offsets = cg_alloc_big(((size_t)nf + 1) * sizeof(uint32_t));
    int fail = !m->pos || !m->corners || ((attrs & CG_ATTR_NORMAL) && !m->nrm) ||
               ((attrs & CG_ATTR_UV) && !m->uv) || ((attrs & CG_ATTR_COLOR) && !m->col) ||
               ((force_offsets || (uint64_t)ncorners != 3ull * nf) && !m->offsets);
    if (fail) {
        cg_mesh_free(m);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u vertices and %u faces", nv, nf);
    }
    if (m->offsets) m->offsets[0] = 0;
    return CG_OK;
}

int cg_mesh_is_triangles(const cg_mesh *m) {
    if (!m->offsets) return 1;
    for (uint32_t f = 0; f < m->nf; f++)
        if (m->offsets[f + 1] - m->offsets[f] != 3) return 0;
    return 1;
}

cg_result cg_mesh_triangle_list(const cg_mesh *m, uint32_t **tris, uint32_t **face_of, uint32_t *ntris,
                                cg_error *err) {
    uint64_t nt = cg_triangulated_count(m->offsets, m->nf);
    *tris = NULL;
    if (face_of) *face_of = NULL;
    if (nt > UINT32_MAX / 3)
        return cg_error_set(err, CG_ERR_INVALID, "%llu triangles are too many", (unsigned long long)nt);
    uint32_t *t = cg_alloc_big((size_t)(nt ? nt : 1) * 3 * sizeof *t);
    uint32_t *fo = face_of ? cg_alloc_big((size_t)(nt ? nt : 1) * sizeof *fo) : NULL;
    if (!t || (face_of && !fo)) {
        free(t);
        free(fo);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %llu triangles", (unsigned long long)nt);
    }
    cg_result r = cg_triangulate_faces(m->pos, m->corners, m->offsets, m->nf, t, fo, NULL, err);
    if (r != CG_OK) {
        free(t);
        free(fo);
        return r;
    }
    *tris = t;
    if (face_of) *face_of = fo;
    *ntris = (uint32_t)nt;
    return CG_OK;
}

void cg_mesh_compact_offsets(cg_mesh *m) {
    if (m->offsets && cg_mesh_is_triangles(m)) {
        free(m->offsets);
        m->offsets = NULL;
    }
}

cg_result cg_mesh_validate(const cg_mesh *m, cg_error *err) {
    if (m->nv && !m->pos) return cg_error_set(err, CG_ERR_INVALID, "mesh has %u vertices but no positions", m->nv);
    if (!m->offsets && (uint64_t)m->ncorners != 3ull * m->nf)
        return cg_error_set(err, CG_ERR_INVALID, "mesh has %u corners for %u triangles", m->ncorners, m->nf);
    if (m->offsets) {
        if (m->offsets[0] != 0) return cg_error_set(err, CG_ERR_INVALID, "face offsets do not start at 0");
        for (uint32_t f = 0; f < m->nf; f++)
            if (m->offsets[f + 1] < m->offsets[f] + 1)
                return cg_error_set(err, CG_ERR_INVALID, "face %u has no corners", f);
        if (m->offsets[m->nf] != m->ncorners)
            return cg_error_set(err, CG_ERR_INVALID, "face offsets end at %u, not at %u corners",
                                m->offsets[m->nf], m->ncorners);
    }
    for (uint32_t c = 0; c < m->ncorners; c++)
        if (m->corners[c] >= m->nv)
            return cg_error_set(err, CG_ERR_INVALID, "corner %u has vertex index %u out of range (%u vertices)",
                                c, m->corners[c], m->nv);
    for (uint32_t f = 0; m->group && f < m->nf; f++)
        if (m->group[f] >= m->ngroup_names)
            return cg_error_set(err, CG_ERR_INVALID, "face %u has group %u of %u", f, m->group[f], m->ngroup_names);
    for (uint32_t f = 0; m->material && f < m->nf; f++)
        if (m->material[f] >= m->nmaterial_names)
            return cg_error_set(err, CG_ERR_INVALID, "face %u has material %u of %u", f, m->material[f],
                                m->nmaterial_names);
    return CG_OK;
}

uint32_t cg_names_intern(char ***names, uint32_t *n, const char *name, size_t len) {
    for (uint32_t i = 0; i < *n; i++)
        if (strlen((*names)[i]) == len && memcmp((*names)[i], name, len) == 0) return i;
    /* grow in powers of two; n is small in practice (groups, materials) */
    if ((*n & (*n - 1)) == 0) {
        char **g = realloc(*names, (size_t)(*n ? 2 * *n : 1) * sizeof **names);
        if (!g) return UINT32_MAX;
        *names = g;
    }
    char *s = malloc(len + 1);
    if (!s) return UINT32_MAX;
    memcpy(s, name, len);
    s[len] = 0;
    (*names)[*n] = s;
    return (*n)++;
}

/* Hash of the three coordinate bit patterns, -0 folded onto +0 so that
 * positions equal under == weld together. */
static inline uint32_t bits_of(float x) {
    uint32_t u;
    if (x == 0.0f) x = 0.0f;
    memcpy(&u, &x, 4);
    return u;
}

static inline uint64_t hash3(const float *p) {
    uint64_t h = bits_of(p[0]) * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) ^ (bits_of(p[1]) * 0xC2B2AE3D27D4EB4Full);
    h ^= (h >> 31) ^ (bits_of(p[2]) * 0x165667B19E3779F9ull);
    return h ^ (h >> 32);
}

uint32_t cg_weld_exact(const float *pos, uint32_t nv, uint32_t *remap) {
    if (nv == 0) return 0;
    size_t cap = 1;
    while (cap < (size_t)nv * 2) cap <<= 1;
    uint32_t *table = cg_alloc_big(cap * sizeof *table);
    if (!table) {
        /* Quadratic fallback would be too slow; identity keeps callers sound. */
        for (uint32_t v = 0; v < nv; v++) remap[v] = v;
        return nv;
    }
    memset(table, 0xff, cap * sizeof *table);
    uint32_t distinct = 0;
    for (uint32_t v = 0; v < nv; v++) {
        const float *p = pos + 3 * (size_t)v;
        size_t i = hash3(p) & (cap - 1);
        for (;;) {
            uint32_t u = table[i];
            if (u == UINT32_MAX) {
                table[i] = v;
                remap[v] = v;
                distinct++;
                break;
            }
            const float *q = pos + 3 * (size_t)u;
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2] && !isnan(p[0])) {
                remap[v] = u;
                break;
            }
            i = (i + 1) & (cap - 1);
        }
    }
    free(table);
    return distinct;
}

/* ---- dropping attributes ------------------------------------------------------ */

uint32_t cg_dedupe_records(const uint32_t *rec, uint32_t n, unsigned w, uint32_t *ids) {
    size_t cap = 16;
    while (cap < 2 * (size_t)n) cap <<= 1;
    uint32_t *table = cg_alloc_big(cap * sizeof *table), *first = malloc((n ? n : 1) * sizeof *first);
    if (!table || !first) {
        free(table);
        free(first);
        return UINT32_MAX;
    }
    memset(table, 0xff, cap * sizeof *table);
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t *r = rec + (size_t)i * w;
        uint64_t h = 0x84222325cbf29ce4ull;
        for (unsigned j = 0; j < w; j++) h = (h ^ r[j]) * 0x100000001b3ull, h ^= h >> 29;
        size_t s = (size_t)h & (cap - 1);
        for (;;) {
            uint32_t u = table[s];
            if (u == UINT32_MAX) {
                table[s] = k;
                first[k] = i;
                ids[i] = k++;
                break;
            }
            if (!memcmp(rec + (size_t)first[u] * w, r, w * sizeof *r)) {
                ids[i] = u;
                break;
            }
            s = (s + 1) & (cap - 1);
        }
    }
    free(table);
    free(first);
    return k;
}

/* Append the bit patterns of n floats (or nothing for a NULL array). */
static uint32_t *put_bits(uint32_t *r, const float *a, size_t v, unsigned n) {
    if (!a) return r;
    memcpy(r, a + (size_t)n * v, n * sizeof *r);
    return r + n;
}

cg_result cg_mesh_drop_attributes(cg_mesh *dst, const cg_mesh *src, unsigned drop, cg_error *err) {
    const int dn = (drop & CG_ATTR_NORMAL) && src->nrm, dt = (drop & CG_ATTR_UV) && src->uv,
              dc = (drop & CG_ATTR_COLOR) && src->col;
    const float *kn = dn ? NULL : src->nrm, *kt = dt ? NULL : src->uv, *kc = dc ? NULL : src->col;
    cg_mesh m;
    cg_mesh_init(&m);
    cg_result r = cg_mesh_copy(&m, src, err);
    if (r != CG_OK || !(dn || dt || dc)) {
        if (r == CG_OK) cg_mesh_move(dst, &m);
        return r;
    }
    if (dn) free(m.nrm), m.nrm = NULL;
    if (dt) free(m.uv), m.uv = NULL;
    if (dc) free(m.col), m.col = NULL;
    for (uint32_t c = 0; c < src->ncorners; c++)
        if (src->corners[c] >= src->nv) { /* nothing sensible to weld: the writer reports it */
            cg_mesh_move(dst, &m);
            return CG_OK;
        }
    const uint32_t nv = src->nv;
    /* full records: every attribute; kept records: position, the kept
     * attributes, the repeat number of the full record (so whole duplicates
     * stay apart: they are not seams) and, for a vertex no face uses, its
     * own index (it stays alone, still reported as unreferenced). */
    const unsigned wf = 3 + (src->nrm ? 3 : 0) + (src->uv ? 2 : 0) + (src->col ? 4 : 0);
    const unsigned wk = 3 + (kn ? 3 : 0) + (kt ? 2 : 0) + (kc ? 4 : 0) + 2;
    size_t big = nv ? nv : 1;
    uint32_t *rec = calloc(big * (wf > wk ? wf : wk), sizeof *rec), *full = malloc(big * sizeof *full);
    uint32_t *seen = calloc(big, sizeof *seen), *ids = malloc(big * sizeof *ids);
    uint8_t *used = calloc(big, 1);
    uint32_t nk = 0, nfull = 0;
    if (!rec || !full || !seen || !ids || !used) goto oom;
    for (uint32_t c = 0; c < src->ncorners; c++) used[src->corners[c]] = 1;
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t *q = put_bits(rec + (size_t)v * wf, src->pos, v, 3);
        q = put_bits(q, src->nrm, v, 3);
        q = put_bits(q, src->uv, v, 2);
        put_bits(q, src->col, v, 4);
    }
    if ((nfull = cg_dedupe_records(rec, nv, wf, full)) == UINT32_MAX) goto oom;
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t *q = put_bits(rec + (size_t)v * wk, src->pos, v, 3);
        q = put_bits(q, kn, v, 3);
        q = put_bits(q, kt, v, 2);
        q = put_bits(q, kc, v, 4);
        q[0] = seen[full[v]]++;
        q[1] = used[v] ? 0 : v + 1;
    }
    if ((nk = cg_dedupe_records(rec, nv, wk, ids)) == UINT32_MAX) goto oom;
    if (nk < nv) {
        /* classes are numbered in order of first appearance: compact in place */
        for (uint32_t v = 0, next = 0; v < nv; v++)
            if (ids[v] == next) {
                memcpy(m.pos + 3 * (size_t)next, src->pos + 3 * (size_t)v, 3 * sizeof(float));
                if (kn) memcpy(m.nrm + 3 * (size_t)next, kn + 3 * (size_t)v, 3 * sizeof(float));
                if (kt) memcpy(m.uv + 2 * (size_t)next, kt + 2 * (size_t)v, 2 * sizeof(float));
                if (kc) memcpy(m.col + 4 * (size_t)next, kc + 4 * (size_t)v, 4 * sizeof(float));
                next++;
            }
        m.nv = nk;
        for (uint32_t c = 0; c < m.ncorners; c++) m.corners[c] = ids[m.corners[c]];
    }
    free(rec); free(full); free(seen); free(ids); free(used);
    cg_mesh_move(dst, &m);
    return CG_OK;
oom:
    free(rec); free(full); free(seen); free(ids); free(used);
    cg_mesh_free(&m);
    return cg_error_set(err, CG_ERR_NOMEM, "out of memory welding %u vertices", nv);
}
