/* contour_internal.h - what marching cubes (contour_mc.c) and dual
 * contouring (contour_dc.c) share: the cell tables, the face rule and the
 * loops of a cell, the list of 8^3-cell blocks that can hold the surface,
 * gathering a block's values and growable per-task buffers.  cg_contour.c
 * has the code; cg_contour.h the rules. */
#ifndef CONTOUR_INTERNAL_H
#define CONTOUR_INTERNAL_H
#include "cg_contour.h"

/* Corner c of a cell is (c & 1, c >> 1 & 1, c >> 2 & 1).  Edge e = 4 * axis
 * + u + 2 v, where u, v are the low corner's coordinates on the other two
 * axes in increasing order.  Face f = 2 * axis + side (side 1 = the high
 * face); its corners run counter-clockwise seen from outside the cell, and
 * its edge k joins corners k and k + 1. */
typedef struct contour_loops {
    int n;              /* loops */
    uint8_t start[13];  /* loop i is edge[start[i] .. start[i+1]-1] */
    uint8_t edge[12];
    int8_t loop_of[12]; /* loop holding each edge, -1 when not crossed */
    int8_t next[12];    /* the edge after each edge in its loop */
    uint8_t amb;        /* ambiguous faces (4 crossed edges), bit per face */
    uint8_t centre;     /* bit l: no triangulation of loop l avoids joining two
                           vertices of one ambiguous face (MC fans it from a centre) */
    uint8_t mc_tris;    /* triangles MC makes of the cell */
} contour_loops;

typedef struct contour_tables {
    uint8_t edge_corner[12][2]; /* low, high corner */
    uint8_t edge_axis[12];
    uint8_t face_corner[6][4];
    uint8_t face_edge[6][4];
    int8_t common_face[12][12]; /* the face holding both edges, or -1 */
    /* per cube (bit c = corner c inside): its ambiguous faces, their
     * inside and outside corner pairs, and the loops for every decision
     * (pool[first[cube] + s], s = the joined bits of its ambiguous faces
     * in face order) */
    uint8_t amb[256];
    uint8_t amb_in[256][6][2], amb_out[256][6][2];
    uint32_t first[256];
    contour_loops *pool;
} contour_tables;

cg_result contour_tables_init(contour_tables *t, cg_error *err);
void contour_tables_free(contour_tables *t);

/* The loops of a cell (in traversal order: the order walks each face
 * segment from its in->out edge to its out->in edge, face corners taken
 * counter-clockwise from outside: triangles (e0, e2, e1) of a loop face
 * increasing values), by the face rule.  d: the 8 corner values minus iso
 * (inside < 0); inside: bit c for d[c] < 0. */
const contour_loops *contour_cell_loops(const contour_tables *t, const double d[8], unsigned inside);

/* A triangulation of the loop polygon P[0..n-1] (3 <= n <= 12) with the
 * least total area among those whose diagonals (i, j) all have bit j of
 * ok[i] set.  Writes n - 2 triangles (vertex positions in the loop) to
 * tri and returns n - 2, or 0 when no such triangulation exists. */
int contour_triangulate(const double (*P)[3], int n, const uint16_t *ok, uint8_t (*tri)[3]);
/* ok[i] for a loop of edges E[0..n-1]: bit k set unless E[i] and E[k] lie
 * on one ambiguous face (amb). */
void contour_allowed_diagonals(const contour_tables *t, unsigned amb, const uint8_t *E, int n, uint16_t *ok);

/* The blocks to visit: block origins (multiples of 8) of the 8^3 cells
 * whose low corners lie in the block, for every block where some cell may
 * be crossed; in a fixed order (nodes in order, slots in order, then the
 * blocks just below each node).  A hash finds a block by origin. */
typedef struct contour_blocks {
    int32_t (*org)[3];
    uint32_t n, cap;
    uint32_t *hash; /* block index + 1, 0 = empty */
    uint32_t hash_cap;
} contour_blocks;

cg_result contour_find_blocks(const cg_volume *v, double iso, contour_blocks *b, cg_error *err);
/* Index of the block with origin (x, y, z), or UINT32_MAX. */
uint32_t contour_block_find(const contour_blocks *b, int32_t x, int32_t y, int32_t z);
void contour_blocks_free(contour_blocks *b);

/* The values of voxels org + (lo..hi)^3 into g, x-major, side hi - lo + 1. */
void contour_gather(const cg_volume *v, cg_vol_acc *a, const int32_t org[3], int lo, int hi, float *g);

/* A growable array of elements of size bytes. */
typedef struct contour_buf {
    char *p;
    size_t n, cap, size;
} contour_buf;
/* Room for k more elements (returns the first), or NULL when out of memory. */
void *contour_buf_grow(contour_buf *b, size_t k);

/* What a method needs. */
typedef struct contour_job {
    const cg_volume *v;
    double iso;
    unsigned threads;
    const contour_tables *t;
    const contour_blocks *b;
    const cg_contour_options *opt;
    cg_contour_info *info;
} contour_job;

/* Progress from task 0 (the calling thread): fraction of its range done. */
void contour_progress(const contour_job *j, const char *step, size_t done, size_t n);

cg_result contour_mc(const contour_job *j, cg_mesh *out, cg_error *err);
cg_result contour_dc(const contour_job *j, cg_mesh *out, cg_error *err);

#endif
