/* cg_tetgen.h - TetGen 1.5 behind a plain C API: a closed triangle surface
 * in, a tetrahedral mesh of its inside out.
 *
 * The input is points and triangles of a closed, oriented 2-manifold
 * without self-intersections (cg-tetra checks that first, because TetGen
 * is not safe on anything else: it asserts, loops or crashes on some broken
 * inputs).  TetGen is run with -p (the constrained Delaunay tetrahedrization
 * of the surface), -z (numbered from 0) and -Q (quiet), plus:
 *   quality > 0       -q quality[/min_dihedral]: refine until every tet's
 *                     radius-edge ratio is <= quality (TetGen needs > 1; 1.414
 *                     is the common choice) and dihedral >= min_dihedral
 *   min_dihedral > 0  alone: -q2/min_dihedral (TetGen's default ratio 2)
 *   max_volume > 0    -a: no tet larger than that
 *   keep_boundary     -Y: no Steiner point on the surface (its triangles are
 *                     the mesh's boundary faces, one for one)
 *
 * Failure is a cg_result with one line, never an exception, exit or crash:
 * TetGen's terminatetetgen throws an int in the library build; each code
 * maps to a result (1 out of memory: CG_ERR_NOMEM; 3 self-intersection: CG_ERR_TOPOLOGY;
 * 4 small feature, 5 close facets, 10 input error: CG_ERR_INVALID;
 * 2 internal error: CG_ERR_INVALID).  An empty result (TetGen "succeeds"
 * with no tets on an open surface) is CG_ERR_TOPOLOGY.  With isolate, TetGen
 * runs in a forked child that sends the mesh back through a pipe, so an
 * abort (its asserts), a crash or a run past time_limit seconds comes back
 * as an error naming what happened, and whatever TetGen prints goes to
 * stderr (or nowhere when quiet), never to stdout.  Without isolate, a
 * bad input can take the process down: TetGen 1.5 segfaults on two cubes
 * crossing each other (tests/bridge/test_tetgen.c), where the child's
 * death comes back as "TetGen crashed (signal 11 ...)".
 *
 * Tets come out positive (cg_tet.h: det(b-a, c-a, d-a) > 0, TetGen's own
 * order); out->faces is left empty (cg_tet_boundary computes the boundary).
 * TetGen fills every region the surface bounds, the cavity of a hollow
 * solid too: with regions, out->region tells them apart.
 * Available when the build defines CG_HAVE_TETGEN. */
#ifndef CG_TETGEN_H
#define CG_TETGEN_H

#include "cg_tet.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_tetgen_options { /* zeroed = plain -p, in process */
    double quality;       /* radius-edge bound; 0 = no quality refinement */
    double min_dihedral;  /* degrees; 0 = TetGen's default */
    double max_volume;    /* 0 = no bound */
    int keep_boundary;    /* -Y */
    int quiet;            /* TetGen's text discarded (isolate: else to stderr) */
    int isolate;          /* run TetGen in a child process (see above) */
    double time_limit;    /* seconds, isolate only; 0 = none */
    int verbose;          /* -V */
    int regions;          /* -A: out->region numbers the regions the surface separates
                           * (cg_tet_keep_inside then drops the cavities) */
} cg_tetgen_options;

/* TetGen's switch string for o ("pzQq1.414/0a0.1"), into buf of size n. */
void cg_tetgen_switches(const cg_tetgen_options *o, char *buf, size_t n);

/* Tetrahedralize the surface (np points, ntri triangles of 3 indices) into
 * out (initialised here; empty on error). */
cg_result cg_tetgen_tetrahedralize(const double *pts, uint32_t np, const uint32_t *tris, uint32_t ntri,
                                   const cg_tetgen_options *o, cg_tetmesh *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
