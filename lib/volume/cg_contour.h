/* cg_contour.h - iso-surfaces of a cg_volume: marching cubes and dual
 * contouring, both giving closed, oriented 2-manifolds.
 *
 * THE CELLS.  A cell is the cube between 8 voxel centres (i..i+1, j..j+1,
 * k..k+1).  A corner is inside when its value is < iso, outside otherwise
 * (value == iso is outside, everywhere, so no corner is ever on the
 * surface).  Every cell that can hold the surface is visited: cells with a
 * corner in a leaf, and cells between tiles (or tiles and background) whose
 * values fall on both sides of iso.  The volume is infinite (voxels outside
 * every node have the background value), so the surface of a level set
 * whose band lies inside the volume, and of any volume whose background is
 * outside, is closed.
 *
 * FACE RULE.  Both methods cut each cell face the same way from both cells
 * that share it, from the face's 4 values alone: a face whose inside
 * corners lie on one diagonal (the ambiguous case of Lorensen and Cline
 * 1987) is resolved by the asymptotic decider (Nielson and Hamann 1991):
 * the inside corners are joined across the face when the bilinear
 * interpolant's saddle is inside, i.e. when |f(p) f(q)| > |f(r) f(s)| for
 * the inside pair p, q and the outside pair r, s (values relative to iso;
 * computed as one exact-order product, so both cells agree bit for bit).
 * Each cell's surface is then the closed loops through its crossed edges,
 * one segment per face side: every crossed grid edge lies on exactly 4
 * cell faces, so its vertex has a disc of 4 loops around it.  (Cells are
 * not resolved inside as in marching cubes 33; a tunnel through a cell is
 * two sheets here.  The topology is still a manifold, only coarser.)
 *
 * MARCHING CUBES (CG_CONTOUR_MC).  One vertex per crossed grid edge, at the
 * linear interpolation of the edge's values with t clamped to [1e-3, 1 -
 * 1e-3] (so distinct vertices never share a position); each cell loop is
 * triangulated by the minimum-area triangulation (dynamic programming over
 * the loop; Klincsek 1980) among those whose diagonals never join two
 * vertices of one ambiguous face (such a diagonal could coincide with the
 * neighbour's, or lie in the face).  Triangles of two cells then meet only
 * in shared loop edges and vertices.  A loop that no such triangulation
 * fits (a tube through two or three ambiguous faces of one cell, every
 * vertex on one of them) is fanned from a vertex of its own at the loop's
 * mean (info->extra_vertices counts them; about 1 in 50 crossed cells of
 * a random field, none on smooth surfaces).  Within a cell, the minimum-area
 * triangulations do not fold in the configurations tested: the CGAL bridge
 * test (tests/bridge/test_contour_cgal.c) finds no intersecting pair, with
 * exact predicates, in random fields (every ambiguous and tube case) or a
 * sphere.
 *
 * DUAL CONTOURING (CG_CONTOUR_DC).  Ju, Losasso, Schaefer, Warren, "Dual
 * contouring of Hermite data", SIGGRAPH 2002, with the manifold vertex
 * split of Schaefer, Ju, Warren, "Manifold dual contouring", IEEE TVCG
 * 2007: one vertex per loop of a cell (so a cell with two sheets has two
 * vertices), placed at the minimiser of the quadric error of the loop's
 * edge crossings and normals, solved with a truncated pseudo-inverse about
 * the crossings' mass point and clamped to the bounding box of the
 * crossings (inside the cell; 27% fewer crossing triangles in noise than
 * clamping to the cell); one quad per crossed edge, split along the
 * diagonal whose two triangles bend least.  Normals
 * come from minmod one-sided differences of the field (the smaller
 * one-sided slope, 0 when they disagree), which keep planar pieces exact up
 * to the voxel next to a crease, so box corners on cell centres come out sharp.
 * The DC mesh is the dual of the MC loop mesh, hence a closed 2-manifold;
 * where two cells' loops share both segments of an ambiguous face (a
 * double edge in the dual) one segment's dual edge gets a vertex of its own
 * at the segment's midpoint (about 1 in 20 crossed cells of a random
 * field).  Limits, measured: DC vertices clamped to cells can make
 * triangles cross and can coincide (none on a sphere; in random
 * fields one intersecting pair per 25 to 70 triangles, and 1 vertex in 5000 shares a
 * position, giving zero-area triangles: the mesh is still a closed
 * manifold).  Corners are exact only where the sampled values are
 * distances to one plane on both ends of each crossed edge: a box whose
 * corners lie at cell centres is reproduced to 1e-6 voxel, one whose
 * corners lie elsewhere to about half a voxel (inside a box the sampled
 * value is the distance to the nearest face, not to the face crossed).
 *
 * OUTPUT.  Triangles, positions in world coordinates (origin + voxel *
 * index), vertices welded (MC: one per crossed grid edge, plus the rare
 * loop centres; DC: one per cell loop, plus the rare face vertices), oriented with normals pointing to
 * increasing values (outward for a level set, negative inside).  Output is
 * deterministic: the same for any thread count and timing.
 *
 * ADAPTIVITY.  adaptivity > 0 runs cg_simplify_within afterwards with a
 * Hausdorff bound of adaptivity * voxel; the simplified mesh is kept only
 * when it is still closed, manifold and oriented like the input (checked
 * with cg_report), else the full mesh is returned and info->simplified
 * says 0.
 *
 * Preconditions: v->voxel > 0; iso finite.  Errors: CG_ERR_INVALID (bad
 * options), CG_ERR_NOMEM, CG_ERR_UNSUPPORTED (more than 2^32 - 1 vertices
 * or triangles). */
#ifndef CG_CONTOUR_H
#define CG_CONTOUR_H
#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_contour_method {
    CG_CONTOUR_MC = 0, /* marching cubes (default) */
    CG_CONTOUR_DC = 1  /* manifold dual contouring */
} cg_contour_method;

typedef struct cg_contour_options {
    double iso;                /* iso value (default 0) */
    cg_contour_method method;  /* default CG_CONTOUR_MC */
    double adaptivity;         /* 0 = none; > 0: simplify within adaptivity * voxel */
    int threads;               /* 0 = 2 */
    /* Called from the calling thread with the fraction done (0..1) of the
     * current step ("cells", "simplify"); NULL = none.  For progress lines. */
    void (*progress)(void *user, const char *step, double fraction);
    void *progress_user;
} cg_contour_options;

typedef struct cg_contour_info {
    uint32_t vertices, triangles;
    uint64_t blocks;           /* 8^3-cell blocks visited */
    uint64_t cells;            /* cells visited (512 per block) */
    uint64_t surface_cells;    /* cells the surface crosses */
    uint32_t extra_vertices;   /* MC: loop centres; DC: vertices on ambiguous faces */
    int closed;                /* closed 2-manifold by construction (always, unless info says why not) */
    int simplified;            /* adaptivity ran and its result was kept */
    uint32_t triangles_before; /* before simplification */
} cg_contour_info;

/* The iso-surface of v at opt->iso (opt NULL = defaults) into out (freed
 * first).  info may be NULL. */
cg_result cg_volume_contour(const cg_volume *v, const cg_contour_options *opt, cg_mesh *out, cg_contour_info *info,
                            cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
