/* cg_volume.h - the one sparse volume of the library: float voxels in 8^3
 * leaf bricks under 8^3-slot nodes under a hash table.
 *
 * LAYOUT.  Voxel (i, j, k) is an integer index; its centre lies at world
 * position origin + voxel * (i, j, k) (OpenVDB's voxel-centred linear
 * transform, so .vdb files map one to one).  Three levels, as OpenVDB's
 * 5-4-3 tree but shallower (its 32^3 and 16^3 internal levels are one
 * 8^3 level here, so a lookup is one hash probe and two array reads):
 *
 *   root  - open-addressed hash of node coordinates -> node
 *   node  - 8^3 slots of 8^3 voxels each (64^3 voxels): each slot is a leaf
 *           or a tile (one inactive value for the whole 8^3 block)
 *   leaf  - 8^3 float values and a 512-bit active mask
 *
 * A voxel outside every node has the background value.  Inactive voxels
 * keep a value (for a level set: +background outside, -background inside;
 * OpenVDB's convention), so the sign of any point is known, not only in the
 * band.  Slot and voxel order is x-major: offset = (x << 6) | (y << 3) | z
 * of the local coordinates, so a z-row of a leaf is 8 contiguous floats.
 *
 * OWNERSHIP.  The volume owns its leaves and nodes.  Leaves live in one
 * array (v->leaves, v->nleaves), in creation order; algorithms run over it
 * in parallel (any number of threads may read, or write the values and
 * masks of distinct leaves, while no thread adds or removes leaves).  The
 * structure itself (touch, set_tile, prune) is single-threaded.
 *
 * Memory per leaf: sizeof(cg_vol_leaf) = 2 KiB + 80 bytes, from chunks of
 * up to 2 MiB (no per-leaf malloc: a band has tens of thousands); per node
 * 4 KiB + 80 bytes; cg_volume_stats reports the total allocated and the
 * bytes per active voxel (OpenVDB's memUsage counts the same things). */
#ifndef CG_VOLUME_H
#define CG_VOLUME_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_VOL_LEAF_LOG2 3
#define CG_VOL_LEAF_DIM 8      /* voxels per leaf side */
#define CG_VOL_LEAF_VOXELS 512
#define CG_VOL_NODE_LOG2 6     /* voxels per node side = 64 */
#define CG_VOL_NODE_DIM 64
#define CG_VOL_NODE_SLOTS 512  /* 8^3 leaf-sized slots */

/* Offset of local coordinates (each 0..7) in a leaf or in a node's slots. */
#define CG_VOL_OFFSET(x, y, z) (((unsigned)(x) << 6) | ((unsigned)(y) << 3) | (unsigned)(z))

/* What the values mean (the .vdb grid class). */
typedef enum cg_vol_class {
    CG_VOL_UNKNOWN = 0,
    CG_VOL_LEVEL_SET = 1, /* signed distance in world units, negative inside */
    CG_VOL_FOG = 2,       /* density / occupancy, 0 outside */
    CG_VOL_UNSIGNED = 3   /* unsigned distance (a level set of a sheet has no inside) */
} cg_vol_class;

typedef struct cg_vol_leaf {
    int32_t origin[3];   /* index of local voxel (0,0,0); multiples of 8 */
    uint32_t index;      /* position in v->leaves */
    uint64_t active[8];  /* voxel offset o is bit (o & 63) of word (o >> 6) */
    float v[CG_VOL_LEAF_VOXELS];
} cg_vol_leaf;

typedef struct cg_vol_node {
    int32_t origin[3];   /* index of the node's voxel (0,0,0); multiples of 64 */
    uint32_t index;      /* position in v->nodes */
    uint64_t child[8];   /* slot bit set: slot holds a leaf, else a tile */
    uint32_t leaf[CG_VOL_NODE_SLOTS];  /* leaf index (child slots only) */
    float tile[CG_VOL_NODE_SLOTS];     /* tile value (tile slots only) */
} cg_vol_node;

typedef struct cg_volume {
    double voxel;          /* world edge length of a voxel, > 0 */
    double origin[3];      /* world position of voxel (0,0,0)'s centre */
    float background;      /* value outside every node (level set: band half-width, world) */
    cg_vol_class grid_class;
    char name[64];         /* grid name ("surface" by default) */

    cg_vol_leaf **leaves;
    uint32_t nleaves, leaf_cap;
    cg_vol_node **nodes;
    uint32_t nnodes, node_cap;
    uint32_t *hash;        /* node index + 1 per bucket, 0 = empty */
    uint32_t hash_cap;     /* power of two */

    /* Leaf storage (private): leaves are carved from chunks that double up
     * to 2 MiB (one huge page each), dropped leaves are reused first. */
    void **chunks;
    uint32_t nchunks, chunk_cap;
    uint32_t chunk_size, chunk_left; /* leaves in the last chunk, and left unused there */
    uint64_t chunk_bytes;       /* total bytes of the chunks */
    cg_vol_leaf *spare;         /* dropped leaves, linked through v[0] */
    uint32_t nspare;
} cg_volume;

/* An empty volume (no nodes): every voxel has the background value. */
void cg_volume_init(cg_volume *v, double voxel, float background, cg_vol_class cls);
void cg_volume_free(cg_volume *v);
void cg_volume_move(cg_volume *dst, cg_volume *src);
cg_result cg_volume_copy(cg_volume *dst, const cg_volume *src, cg_error *err);

/* Index of the leaf/node containing voxel ijk (floor division by 8 / 64). */
static inline int32_t cg_vol_floor8(int32_t i) { return i & ~7; }
static inline int32_t cg_vol_floor64(int32_t i) { return i & ~63; }

/* The node containing voxel ijk, or NULL. */
cg_vol_node *cg_volume_find_node(const cg_volume *v, int32_t i, int32_t j, int32_t k);
/* The leaf containing voxel ijk, or NULL. */
cg_vol_leaf *cg_volume_find_leaf(const cg_volume *v, int32_t i, int32_t j, int32_t k);
/* The leaf containing voxel ijk, made when missing: a new leaf's voxels are
 * inactive with the value of the tile (or background) it replaces.  NULL on
 * out of memory or when ijk lies beyond +-2^30 (indices stay far from
 * int32 overflow in every neighbour computation). */
cg_vol_leaf *cg_volume_touch_leaf(cg_volume *v, int32_t i, int32_t j, int32_t k);
/* The node containing ijk, made when missing with all slots tiles of the
 * background value.  NULL on out of memory / out of range. */
cg_vol_node *cg_volume_touch_node(cg_volume *v, int32_t i, int32_t j, int32_t k);
/* Room for the next nleaves leaves in one piece of memory (for a caller
 * that knows how many it will make).  CG_ERR_NOMEM. */
cg_result cg_volume_reserve(cg_volume *v, uint32_t nleaves);
/* Sets the 8^3 block containing ijk to an inactive tile of value (a leaf
 * there is dropped).  CG_ERR_NOMEM when the node cannot be made. */
cg_result cg_volume_set_tile(cg_volume *v, int32_t i, int32_t j, int32_t k, float value);

/* Value of voxel ijk (leaf value, tile value or background). */
float cg_volume_get(const cg_volume *v, int32_t i, int32_t j, int32_t k);
int cg_volume_is_active(const cg_volume *v, int32_t i, int32_t j, int32_t k);
/* Sets a voxel's value and active state, making its leaf (CG_ERR_NOMEM). */
cg_result cg_volume_set(cg_volume *v, int32_t i, int32_t j, int32_t k, float value, int active);

static inline int cg_vol_leaf_is_active(const cg_vol_leaf *l, unsigned off) {
    return (int)((l->active[off >> 6] >> (off & 63)) & 1u);
}
static inline void cg_vol_leaf_set_active(cg_vol_leaf *l, unsigned off, int on) {
    uint64_t bit = (uint64_t)1 << (off & 63);
    if (on) l->active[off >> 6] |= bit;
    else l->active[off >> 6] &= ~bit;
}
uint32_t cg_vol_leaf_count_active(const cg_vol_leaf *l);

/* A read accessor: caches the last leaf and node, so coherent reads (a
 * stencil, a scanline) cost a compare and an array read.  One per thread;
 * valid while the volume's structure does not change. */
typedef struct cg_vol_acc {
    const cg_volume *v;
    const cg_vol_leaf *leaf;   /* leaf of the last read (or NULL) */
    const cg_vol_node *node;   /* node of the last read (or NULL) */
    int32_t leaf_key[3], node_key[3];
} cg_vol_acc;

void cg_vol_acc_init(cg_vol_acc *a, const cg_volume *v);
float cg_vol_acc_slow(cg_vol_acc *a, int32_t i, int32_t j, int32_t k);
static inline float cg_vol_acc_get(cg_vol_acc *a, int32_t i, int32_t j, int32_t k) {
    if (a->leaf && cg_vol_floor8(i) == a->leaf_key[0] && cg_vol_floor8(j) == a->leaf_key[1] &&
        cg_vol_floor8(k) == a->leaf_key[2])
        return a->leaf->v[CG_VOL_OFFSET(i & 7, j & 7, k & 7)];
    return cg_vol_acc_slow(a, i, j, k);
}
/* Trilinear interpolation of the 8 corner values c[(dx << 2) | (dy << 1) |
 * dz] at fractions (tx, ty, tz) of the cell: the one interpolation every
 * sampler (accessor, world sampling, the ray marcher) uses. */
static inline double cg_vol_lerp3(const double c[8], double tx, double ty, double tz) {
    double r = 0;
    for (int q = 0; q < 4; q++) {
        double e = c[2 * q] + (c[2 * q + 1] - c[2 * q]) * tz;
        r += e * ((q >> 1) ? tx : 1 - tx) * ((q & 1) ? ty : 1 - ty);
    }
    return r;
}
/* Trilinear interpolation at a point in index space (voxel centres at
 * integers). */
float cg_vol_acc_sample(cg_vol_acc *a, double x, double y, double z);

/* World <-> index space. */
static inline void cg_volume_world_to_index(const cg_volume *v, const double w[3], double x[3]) {
    for (int c = 0; c < 3; c++) x[c] = (w[c] - v->origin[c]) / v->voxel;
}
static inline void cg_volume_index_to_world(const cg_volume *v, const double x[3], double w[3]) {
    for (int c = 0; c < 3; c++) w[c] = v->origin[c] + x[c] * v->voxel;
}

typedef struct cg_volume_stats {
    uint64_t active_voxels;
    uint64_t interior_voxels;  /* level set: voxels with a negative value (leaves and tiles) */
    uint32_t leaves, nodes, tiles;
    uint64_t bytes;            /* everything the volume allocated */
    double bytes_per_active;   /* bytes / active_voxels (0 when none) */
    int32_t active_min[3], active_max[3];  /* index bounds of active voxels (inclusive) */
    float value_min, value_max;            /* over active voxels */
} cg_volume_stats;
void cg_volume_stats_compute(const cg_volume *v, cg_volume_stats *s);
/* Index bounds of all leaves and nodes' non-background tiles (inclusive);
 * returns 0 when the volume is empty. */
int cg_volume_index_bounds(const cg_volume *v, int32_t min[3], int32_t max[3]);

/* Drops leaves with no active voxel whose values are all one value, making
 * them tiles; drops nodes that are all background tiles.  Leaf indices
 * change (the array is compacted), and the leaves move to storage of their
 * exact size (pointers to leaves do not survive a prune). */
void cg_volume_prune(cg_volume *v);

/* Level sets: gives every inactive voxel and tile the sign of the active
 * voxels it sees (+background outside, -background inside), as OpenVDB's
 * signedFloodFill: within a leaf along rows from active voxels, then tile
 * slots of a node from the faces of neighbouring leaves.  Nodes wholly
 * inside, with no leaf, are the caller's (cg_sdf_from_mesh adds them from
 * winding numbers).  Precondition: active values are signed distances of a
 * band at least 2 voxels wide on each side. */
void cg_volume_signed_flood_fill(cg_volume *v);

/* A dense block of voxels: dims[0] * dims[1] * dims[2] floats, x-major
 * (z fastest), voxel (lo + (x, y, z)). */
typedef struct cg_dense {
    int32_t lo[3];
    uint32_t dims[3];
    float *v;
} cg_dense;
void cg_dense_free(cg_dense *d);
/* The voxels of [lo, lo + dims) read from the volume. */
cg_result cg_volume_to_dense(const cg_volume *v, const int32_t lo[3], const uint32_t dims[3], cg_dense *d,
                             cg_error *err);
/* A volume from a dense block: voxels whose value differs from background
 * by more than tolerance are active (tolerance < 0: every voxel active). */
cg_result cg_volume_from_dense(cg_volume *v, const cg_dense *d, float tolerance, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
