/* cg_bench_peers.h - C entry points to C++ peer readers, for tests/bench.
 *
 * Built into cg_bridge only when CG_BENCH is ON (and the peer is found:
 * CG_HAVE_TINYOBJ is then defined for users of cg_bridge).  Like every
 * bridge, nothing C++ crosses: exceptions become cg_result + cg_error. */
#ifndef CG_BENCH_PEERS_H
#define CG_BENCH_PEERS_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a peer parsed, to check that it read the same mesh. */
typedef struct cg_peer_counts {
    uint64_t vertices;  /* positions */
    uint64_t faces;     /* faces as the peer stores them (not triangulated) */
    uint64_t corners;   /* vertex references over all faces */
} cg_peer_counts;

/* Parse an OBJ held in memory with tinyobjloader (no triangulation, no
 * material files), reading straight from buf through a stream buffer so no
 * copy of the bytes is timed. */
cg_result cg_peer_tinyobj_read(const char *buf, size_t n, cg_peer_counts *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
