/* cg_mesh_concat.c - meshes one after another in one mesh (cg_mesh.h). */
#include "cg_mesh.h"

#include <stdlib.h>
#include <string.h>

/* Interns the part's label names (a group or material table) and returns
 * the part's index -> output index map (NULL when the part has none, or
 * when out of memory: *fail set). */
static uint32_t *intern_table(char ***names, uint32_t *n, char *const *src, uint32_t nsrc, int *fail) {
    if (!nsrc) return NULL;
    uint32_t *map = malloc(nsrc * sizeof *map);
    if (!map) return *fail = 1, NULL;
    for (uint32_t i = 0; i < nsrc; i++) {
        map[i] = cg_names_intern(names, n, src[i] ? src[i] : "", src[i] ? strlen(src[i]) : 0);
        if (map[i] == UINT32_MAX) *fail = 1;
    }
    return map;
}

cg_result cg_mesh_concat(cg_mesh *out, const cg_mesh *const *parts, uint32_t nparts, const char *const *labels,
                         unsigned *dropped, cg_error *err) {
    uint64_t nv = 0, nf = 0, nc = 0;
    unsigned have = CG_ATTR_NORMAL | CG_ATTR_UV | CG_ATTR_COLOR, any = 0;
    int polygons = 0, groups = labels != NULL, materials = 0;
    for (uint32_t i = 0; i < nparts; i++) {
        const cg_mesh *p = parts[i];
        nv += p->nv, nf += p->nf, nc += p->ncorners;
        unsigned a = (p->nrm ? CG_ATTR_NORMAL : 0) | (p->uv ? CG_ATTR_UV : 0) | (p->col ? CG_ATTR_COLOR : 0);
        have &= a, any |= a;
        polygons |= p->offsets != NULL;
        groups |= p->group != NULL;
        materials |= p->material != NULL;
    }
    if (nv >= UINT32_MAX || nf >= UINT32_MAX || nc >= UINT32_MAX)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "merge: %llu vertices, %llu faces: more than 2^32",
                            (unsigned long long)nv, (unsigned long long)nf);
    if (dropped) *dropped = any & ~have;
    cg_mesh m;
    cg_mesh_init(&m);
    cg_result r = cg_mesh_alloc(&m, (uint32_t)nv, have, (uint32_t)nf, (uint32_t)nc, polygons, err);
    if (r) return r;
    int fail = 0;
    if (groups && !(m.group = malloc((nf ? nf : 1) * sizeof *m.group))) fail = 1;
    if (materials && !(m.material = malloc((nf ? nf : 1) * sizeof *m.material))) fail = 1;
    uint32_t v0 = 0, f0 = 0, c0 = 0;
    for (uint32_t i = 0; i < nparts && !fail; i++) {
        const cg_mesh *p = parts[i];
        memcpy(m.pos + 3 * (size_t)v0, p->pos, 3 * sizeof *p->pos * p->nv);
        if (m.nrm) memcpy(m.nrm + 3 * (size_t)v0, p->nrm, 3 * sizeof *p->nrm * p->nv);
        if (m.uv) memcpy(m.uv + 2 * (size_t)v0, p->uv, 2 * sizeof *p->uv * p->nv);
        if (m.col) memcpy(m.col + 4 * (size_t)v0, p->col, 4 * sizeof *p->col * p->nv);
        for (uint32_t q = 0; q < p->ncorners; q++) m.corners[c0 + q] = p->corners[q] + v0;
        if (m.offsets)
            for (uint32_t f = 0; f < p->nf; f++) m.offsets[f0 + f] = c0 + (p->offsets ? p->offsets[f] : 3 * f);
        /* labels: a part's own groups, else the part's label as its group */
        if (m.group) {
            uint32_t *gm = intern_table(&m.group_names, &m.ngroup_names, p->group_names, p->ngroup_names, &fail);
            uint32_t own = UINT32_MAX;
            if (!p->group || !gm) {
                const char *l = labels ? labels[i] : "";
                own = cg_names_intern(&m.group_names, &m.ngroup_names, l, strlen(l));
                if (own == UINT32_MAX) fail = 1;
            }
            for (uint32_t f = 0; f < p->nf; f++)
                m.group[f0 + f] = p->group && gm && p->group[f] < p->ngroup_names ? gm[p->group[f]] : own;
            free(gm);
        }
        if (m.material) {
            /* a part without materials gets "default", as the OBJ reader
             * names faces before the first usemtl */
            uint32_t *mm = intern_table(&m.material_names, &m.nmaterial_names, p->material_names, p->nmaterial_names, &fail);
            uint32_t def = UINT32_MAX;
            if (!p->material || !mm) {
                def = cg_names_intern(&m.material_names, &m.nmaterial_names, "default", 7);
                if (def == UINT32_MAX) fail = 1;
            }
            for (uint32_t f = 0; f < p->nf; f++)
                m.material[f0 + f] = p->material && mm && p->material[f] < p->nmaterial_names ? mm[p->material[f]] : def;
            free(mm);
        }
        if (!m.mtllib && p->mtllib && !(m.mtllib = strdup(p->mtllib))) fail = 1;
        v0 += p->nv, f0 += p->nf, c0 += p->ncorners;
    }
    if (m.offsets) m.offsets[nf] = (uint32_t)nc;
    if (fail) {
        cg_mesh_free(&m);
        return cg_error_set(err, CG_ERR_NOMEM, "merge: out of memory");
    }
    cg_mesh_move(out, &m);
    return CG_OK;
}
