/* cg_octree.h - an adaptive octree of a scalar field (a signed distance, or
 * any field with an iso-surface): built from a mesh, a cg_volume or an SDF
 * expression, refined where the surface is; point, ray and neighbour
 * queries, per-level statistics, 2:1 balancing, conversions to and from
 * cg_volume and dense blocks, and a crack-free adaptive contour.
 *
 * LAYOUT (a node pool with 32-bit indices, no pointers).  The root cube
 * [origin, origin + size]^3 is level 0; a node at level l covers a cube of
 * edge size / 2^l.  Nodes live in two parallel arrays: child[n] is the
 * index of the first of n's 8 children, which are always contiguous (child
 * c = (dx << 2) | (dy << 1) | dz, the corner order of cg_vol_lerp3), or 0
 * for a leaf (the root, node 0, is nobody's child); val[8 n .. 8 n + 7] are
 * the field's values at n's 8 corners, for every node, not only leaves (so
 * any level is a coarser field, and collapsing or splitting a node needs no
 * source).  A node's level and position are not stored: every traversal
 * carries them down from the root (at most CG_OCT_MAX_DEPTH steps), which
 * keeps a node at 36 bytes: a leaf costs 36 * 8/7 = 41 bytes with its share
 * of the inner nodes.  Leaves hold corner values rather than bricks because
 * the tree is adaptive to the surface: a flat patch is one big leaf, where a
 * brick tree (OpenVDB) keeps 8^3 values per leaf at one resolution.
 *
 * LATTICE.  Corner values are samples of the field at the points of the
 * finest lattice, origin + size / 2^depth * (i, j, k), 0 <= i, j, k <=
 * 2^depth; two leaves that share a corner hold the same sample there (the
 * source is evaluated at the same point), which is what keeps the contour
 * consistent across levels.
 *
 * BUILD.  Top-down: a cell is split while its level is below depth and the
 * surface may pass through it -- SDF: |f(centre) - iso| <= L * half the
 * cell diagonal (L = 1 for exact and bound SDFs, 2 for approximations;
 * 1-Lipschitz means no surface can be closer); mesh: a triangle overlaps
 * the cell (cg_tri_box_overlap, Akenine-Moeller 2001) or its corners
 * change sign; volume: the cell holds an active voxel, or (level sets) the
 * SDF test.  The 64 cells of level 2 are built on both cores, each into a
 * pool of its own, and the pools are appended in order (deterministic).
 * Then, unless error < 0, the tree is SIMPLIFIED bottom-up (Ju et al. 2002,
 * section 4, with a value test in place of their QEF test): 8 leaf children
 * are merged into their parent when the parent's trilinear interpolant is
 * within error * finest cell of the samples at the 27 lattice points of the
 * children (accumulated over merges; where all 27 lie on one side of the
 * surface, within a quarter of their distance to it, as such a leaf is
 * never contoured), has their signs at all of them, and
 * the parent's corner signs are one simple sheet (inside and outside
 * corners each edge-connected, no ambiguous face), so the contour's
 * topology is unchanged.  Then, with balance, the tree is made 2:1 (no two
 * face-adjacent leaves differ by more than one level) by splitting leaves,
 * children values trilinear from the parent's corners.
 *
 * CONTOUR.  Dual contouring on the octree (Ju, Losasso, Schaefer, Warren,
 * "Dual contouring of Hermite data", SIGGRAPH 2002): cellProc / faceProc /
 * edgeProc visit every minimal edge (an edge of the smallest of the leaves
 * around it) once; each one whose end samples change sign gives a quad (a
 * triangle where one leaf is on two sides of the edge) joining the
 * vertices of its 3 or 4 leaves, so there are no cracks between levels by
 * construction.  A leaf's vertex minimises the quadric error of the
 * crossings on its 12 edges (normals from the trilinear gradient), with a
 * truncated pseudo-inverse about their mass point, clamped to the leaf.
 * On a closed surface away from the root's faces the mesh is closed
 * (watertight whatever the field).  It is manifold where every leaf holds
 * one simple sheet: the simplification only merges such leaves, and before
 * contouring, a leaf whose corner signs are not one sheet (an ambiguous
 * face, whose dual edge 4 quads would share; two components, one vertex
 * for two sheets) has an inside corner moved out to the iso value (the
 * nearest of those that make it one sheet), in every leaf sharing that
 * corner, until every leaf is one sheet: corners only move out, so this
 * ends (a topology change below the cell size; info->moved_corners counts
 * them: 2 to 15 on the closed bunny at depths 4 to 7).  A leaf
 * merged from children whose finer samples hold two sheets could still
 * give a non-manifold vertex; none was seen on the corpus scans.
 *
 * Errors: CG_ERR_INVALID (bad options, empty or unbounded input),
 * CG_ERR_NOMEM, CG_ERR_UNSUPPORTED (more than 2^32 - 1 nodes). */
#ifndef CG_OCTREE_H
#define CG_OCTREE_H
#include <stdio.h>

#include "cg_sdf.h"
#include "cg_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_OCT_MAX_DEPTH 16

typedef struct cg_octree {
    double origin[3];   /* world position of the root's (0,0,0) corner */
    double size;        /* world edge of the root cube */
    uint32_t depth;     /* deepest level a leaf may have (root = 0) */
    float iso;          /* the surface is f = iso */
    float background;   /* value of a volume made from it (level set: band half-width) */
    cg_vol_class grid_class;
    uint32_t nnodes, cap;
    uint32_t *child;    /* first child, 0 = leaf */
    float *val;         /* 8 corner values per node */
} cg_octree;

/* A node with its place: level and integer cell coordinates at that
 * level (0 .. 2^level - 1). */
typedef struct cg_oct_cell {
    uint32_t node, level;
    uint32_t xyz[3];
} cg_oct_cell;

typedef struct cg_octree_options {
    uint32_t depth;     /* 3 .. CG_OCT_MAX_DEPTH (required) */
    double error;       /* simplification bound in finest cells; 0 = 0.25; < 0 = no simplification */
    int balance;        /* make the tree 2:1 after simplification */
    float iso;          /* volumes: the iso value (default 0) */
    unsigned threads;   /* 0 = 2 */
    uint64_t max_memory;/* mesh builds: bytes of the distance band; 0 = 4 GiB */
} cg_octree_options;

void cg_octree_init(cg_octree *o);
void cg_octree_free(cg_octree *o);
static inline int cg_oct_is_leaf(const cg_octree *o, uint32_t n) { return o->child[n] == 0; }
/* World edge of a finest cell. */
static inline double cg_octree_cell(const cg_octree *o) { return o->size / (double)(1u << o->depth); }

/* Builders: out is initialised here (freed first when it holds nodes).
 * The root cube is the input's box grown so that the surface stays at
 * least 2 finest cells inside it. */
/* f: any field with Lipschitz constant lipschitz (>= the true one for the
 * refinement to be safe); lo/hi: a finite box containing its interior. */
typedef double (*cg_oct_fn)(void *user, const double p[3]);
cg_result cg_octree_from_fn(cg_oct_fn f, void *user, double lipschitz, const double lo[3], const double hi[3],
                            const cg_octree_options *opt, cg_octree *out, cg_error *err);
/* s must be finished and ready (cg_sdf_check); its bounds must be finite
 * (else CG_ERR_INVALID). */
cg_result cg_octree_from_sdf(const cg_sdf *s, const cg_octree_options *opt, cg_octree *out, cg_error *err);
/* The volume's trilinear field; finest cell = voxel * 2^k (k >= 0, the
 * least that covers the active voxels), lattice on voxel centres. */
cg_result cg_octree_from_volume(const cg_volume *v, const cg_octree_options *opt, cg_octree *out, cg_error *err);
/* A narrow-band SDF of the mesh (cg_sdf_from_mesh, signed by winding
 * numbers) at the finest cell, sampled at the lattice; refined by
 * triangle-box overlap. */
cg_result cg_octree_from_mesh(const cg_mesh *m, const cg_octree_options *opt, cg_octree *out, cg_error *err);
/* A dense block (voxel centres at origin + voxel * (lo + (x, y, z))). */
cg_result cg_octree_from_dense(const cg_dense *d, double voxel, const double origin[3], cg_vol_class cls,
                               float background, const cg_octree_options *opt, cg_octree *out, cg_error *err);

/* Queries.  Point: the leaf containing world p (0 when p is outside the
 * root), and the field there (trilinear in the leaf; NAN outside). */
int cg_octree_locate(const cg_octree *o, const double p[3], cg_oct_cell *leaf);
double cg_octree_sample(const cg_octree *o, const double p[3]);
/* The node at (level, xyz) or the leaf above it: the deepest node on the
 * way from the root; 0 when xyz is outside the level's range. */
int cg_octree_find(const cg_octree *o, uint32_t level, const uint32_t xyz[3], cg_oct_cell *out);
/* The face neighbour of cell c across face dir (0..5: -x +x -y +y -z +z):
 * the node of c's level there, or the leaf above it; 0 at the root's
 * boundary. */
int cg_octree_neighbor(const cg_octree *o, const cg_oct_cell *c, int dir, cg_oct_cell *out);
/* The first crossing of the surface along origin + t dir (dir need not be
 * unit), 0 <= t <= tmax: returns 1 with t, the point and its leaf; 0 when
 * the ray misses.  Leaves are visited front to back; within a leaf the
 * trilinear field is stepped in 16 parts and the first sign change is
 * bisected. */
typedef struct cg_oct_hit {
    double t, p[3];
    cg_oct_cell leaf;
} cg_oct_hit;
int cg_octree_ray(const cg_octree *o, const double origin[3], const double dir[3], double tmax, cg_oct_hit *hit);

/* Statistics per level and in total. */
typedef struct cg_octree_level {
    uint64_t nodes, leaves, surface_leaves; /* surface: corners on both sides of iso */
    double occupancy;                       /* nodes / 8^level */
} cg_octree_level;
typedef struct cg_octree_stats {
    uint32_t depth;
    cg_octree_level level[CG_OCT_MAX_DEPTH + 1];
    uint64_t nodes, leaves, surface_leaves;
    uint64_t bytes;            /* pool (child + values) and the struct */
    double bytes_per_leaf;
    double finest_cell;        /* world edge of a finest cell */
    int balanced;              /* 2:1 holds (checked) */
} cg_octree_stats;
void cg_octree_stats_compute(const cg_octree *o, cg_octree_stats *s);
/* 1 when no two face-adjacent leaves differ by more than one level. */
int cg_octree_is_balanced(const cg_octree *o);
/* Make the tree 2:1 (see BALANCE above).  CG_ERR_NOMEM. */
cg_result cg_octree_balance(cg_octree *o, cg_error *err);
/* Every leaf, with its place, in depth-first order (free *cells). */
cg_result cg_octree_leaves(const cg_octree *o, cg_oct_cell **cells, uint32_t *n, cg_error *err);

/* Conversions.  To a volume: voxel = finest cell, voxel centres on the
 * lattice; voxels of leaves whose corner values come within band (value
 * units; <= 0: 3 finest cells for level sets, 0 otherwise) of iso are
 * active with the trilinear value, the rest inactive (level sets: signed
 * by flood fill).  To a dense block: the whole lattice ((2^depth + 1)^3
 * values, refused above 2^28). */
cg_result cg_octree_to_volume(const cg_octree *o, double band, cg_volume *out, cg_error *err);
cg_result cg_octree_to_dense(const cg_octree *o, cg_dense *out, cg_error *err);

/* The iso-surface by dual contouring on the octree (CONTOUR above):
 * triangles, world positions, normals towards increasing values. */
typedef struct cg_octree_contour_info {
    uint32_t vertices, triangles, quads, degenerate; /* degenerate: quads that were triangles */
    uint32_t moved_corners;  /* corners moved across iso to make every leaf one sheet */
} cg_octree_contour_info;
cg_result cg_octree_contour(const cg_octree *o, cg_mesh *out, cg_octree_contour_info *info, cg_error *err);

/* The leaves' boxes as OBJ line elements ("v" and "l"), for a wireframe
 * preview (cg-render --lines); surface_only: only leaves the surface
 * crosses.  CG_ERR_IO on a write error. */
cg_result cg_octree_write_cells(const cg_octree *o, FILE *f, int surface_only, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
