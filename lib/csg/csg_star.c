/* csg_star.c - the faces around each vertex, in one pass.
 *
 * A compressed table (counting sort by vertex) of the corners at every
 * vertex, each with the corner's next and previous vertex inline: the two
 * faces of an edge a-b are found in a's short list without touching the
 * faces themselves, and no global edge table (a sort or a hash of three
 * entries per face) is built.  The patch joins of cg_csg.c and the fan
 * split of csg_manifold.c both walk it. */
#include "csg_internal.h"

#include <stdlib.h>

#include "cg_alloc_internal.h"

cg_result csg_star_build(const uint32_t *tri, uint32_t nf, uint32_t nv, csg_star *st, cg_error *err) {
    st->start = cg_calloc_big((size_t)nv + 2, sizeof *st->start);
    st->c = cg_alloc_big(((size_t)nf * 3 + 1) * sizeof *st->c);
    if (!st->start || !st->c) {
        csg_star_free(st);
        return cg_error_set(err, CG_ERR_NOMEM, "csg: out of memory for the vertex stars of %u faces", nf);
    }
    for (size_t k = 0; k < 3 * (size_t)nf; k++) st->start[tri[k] + 2]++;
    for (uint32_t v = 0; v < nv; v++) st->start[v + 2] += st->start[v + 1];
    for (uint32_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++) {
            const uint32_t *t = tri + 3 * (size_t)f;
            csg_corner *c = &st->c[st->start[t[k] + 1]++];
            c->face = f, c->k = (uint32_t)k, c->next = t[(k + 1) % 3], c->prev = t[(k + 2) % 3];
        }
    return CG_OK;
}

void csg_star_free(csg_star *st) {
    cg_free_big(st->start), cg_free_big(st->c);
    st->start = NULL, st->c = NULL;
}
