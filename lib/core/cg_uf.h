/* cg_uf.h - the one union-find of the library (not public).
 *
 * A disjoint-set forest stored in the caller's array of n uint32_t parent
 * indices (so it can live in scratch memory and be flattened in place into
 * a root per element).  find halves paths; union makes the smaller root
 * the root of the merged set, so the root of every set is its smallest
 * element, whatever the order of the unions.  Callers rely on that rule:
 * the defect report compacts component ids in order of their first face,
 * repair takes a weld class' smallest vertex as its representative, and the
 * results stay deterministic.  (So no union by size or rank: the root
 * rule is what the callers need; path halving keeps the trees flat.)
 *
 * Inline: find sits in the inner loops of the report, the half-edge build,
 * repair and hole filling.
 *
 * Preconditions: every index passed is < n; p was set up by cg_uf_init
 * and changed only by cg_uf_find / cg_uf_union (or is such a forest
 * flattened in place); one thread at a time uses p (find writes too). */
#ifndef CG_UF_H
#define CG_UF_H
#include <stdint.h>

/* Every element its own set: p[i] = i for i < n. */
static inline void cg_uf_init(uint32_t *p, uint32_t n) {
    for (uint32_t i = 0; i < n; i++) p[i] = i;
}

/* The root of x's set (path halving on the way). */
static inline uint32_t cg_uf_find(uint32_t *p, uint32_t x) {
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

/* Merge the sets of a and b; the smaller root becomes the root of both.
 * Returns that root. */
static inline uint32_t cg_uf_union(uint32_t *p, uint32_t a, uint32_t b) {
    a = cg_uf_find(p, a);
    b = cg_uf_find(p, b);
    if (a < b) p[b] = a;
    else if (b < a) p[a] = b;
    return a < b ? a : b;
}

#endif
