/* cg_strip.h - triangle strips and fans for index-buffer work, vertex cache
 * optimisation and analysis, and a PLY "tristrips" writer.
 *
 * Arrays in, arrays out (meshoptimizer style): a triangle list is 3 vertex
 * indices per triangle; strips and fans are index streams where
 * CG_STRIP_RESTART (0xffffffff, the PLY -1) ends a primitive.
 *
 * STRIP ORIENTATION.  Strip triangle k (counted from the last restart) is
 * (s[k], s[k+1], s[k+2]) for even k and (s[k+1], s[k], s[k+2]) for odd k, so
 * every triangle keeps the winding of the input.  Fan triangle k is
 * (f[0], f[k+1], f[k+2]).  Triangles with a repeated index (the joins of
 * strips without restarts) are dropped on decoding, so the encoders drop
 * them from the input too: decode(encode(t)) is t without its triangles
 * that repeat an index, as a set of oriented triangles (each up to
 * rotation, multiplicity kept).
 *
 * Adjacency is by vertex index (not welded position), as on the GPU: a uv
 * seam is a strip border.
 */
#ifndef CG_STRIP_H
#define CG_STRIP_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_STRIP_RESTART 0xffffffffu

typedef enum cg_strip_goal {
    CG_STRIP_FOR_SIZE = 0,  /* fewest indices: long strips started where they can grow */
    CG_STRIP_FOR_CACHE = 1  /* vertex cache order first, strips that follow it */
} cg_strip_goal;

typedef struct cg_strip_options {
    cg_strip_goal goal;
    int no_restart;          /* join strips with degenerate triangles instead of restarts */
    unsigned cache_size;     /* FIFO size for the cache goal and the statistics; 0 = 16 */
} cg_strip_options;

/* Upper bound of the indices cg_stripify / cg_fanify write for ntri triangles. */
size_t cg_stripify_bound(size_t ntri);

/* Triangle list -> strips.  out holds cg_stripify_bound(ntri) entries;
 * returns the number written and (nstrips may be NULL) the strip count.
 * Fails only on out of memory (returns 0 and sets err; 0 is also the
 * answer for an empty list, distinguish by err->code). */
size_t cg_stripify(const uint32_t *tris, size_t ntri, uint32_t nv, const cg_strip_options *opt, uint32_t *out,
                   size_t *nstrips, cg_error *err);
/* Triangle list -> fans separated by CG_STRIP_RESTART. */
size_t cg_fanify(const uint32_t *tris, size_t ntri, uint32_t nv, uint32_t *out, size_t *nfans, cg_error *err);

/* Strips / fans -> triangle list (3 per triangle, degenerate ones dropped).
 * out holds 3 * n entries at most; returns the number of triangles. */
size_t cg_unstripify(const uint32_t *strip, size_t n, uint32_t *out);
size_t cg_unfanify(const uint32_t *fan, size_t n, uint32_t *out);

/* Reorder triangles for a FIFO post-transform cache (Forsyth's linear-speed
 * algorithm: vertex scores from cache position and remaining valence, with
 * the cache simulated as the FIFO it is and scores tuned for it).
 * out may equal tris.  Fails only on out of memory. */
cg_result cg_optimize_vertex_cache(const uint32_t *tris, size_t ntri, uint32_t nv, unsigned cache_size,
                                   uint32_t *out, cg_error *err);

/* The same, as a permutation: perm[i] is the input triangle placed i-th. */
cg_result cg_optimize_vertex_cache_perm(const uint32_t *tris, size_t ntri, uint32_t nv, unsigned cache_size,
                                        uint32_t *perm, cg_error *err);

/* FIFO cache simulation over a triangle list: average cache misses per
 * triangle (ACMR) and per referenced vertex (ATVR). */
void cg_vcache_analyze(const uint32_t *tris, size_t ntri, uint32_t nv, unsigned cache_size, double *acmr,
                       double *atvr);

/* Write m's vertices (the PLY writer's layout: x y z, nx ny nz, s t, colours)
 * and a "tristrips" element: one list of vertex indices with -1 restarts.
 * opt: ascii / big_endian / no_* as for cg_write_ply. */
struct cg_write_options;
cg_result cg_write_ply_tristrips(const cg_mesh *m, const uint32_t *strip, size_t n, FILE *f,
                                 const struct cg_write_options *opt, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
