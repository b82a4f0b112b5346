/* cg_raster_internal.h - the rasterizer's private interface: the render
 * context and per-stage types shared by cg_raster.c (entry points, pipeline
 * order), raster_setup.c (triangles, matrices, shading constants, vertex
 * pass, BVH culling, camera helpers), raster_bin.c (clipping, binning) and
 * raster_shade.c (rasterization, shading, overlays), the small hot helpers
 * more than one stage inlines, and hooks into the core for tests. */
#ifndef CG_RASTER_INTERNAL_H
#define CG_RASTER_INTERNAL_H

#include "cg_raster.h"

#include <math.h>
#include <stdatomic.h>
#include <stdint.h>

#define SUBBITS 8
#define SUB (1 << SUBBITS)
#define MAX_THREADS 8
#define OC_NAN 64u
#define BACK_BIT 0x80000000u
#define NO_ID 0xffffffffu
#define PI_F 3.14159265358979f

/* A triangle produced by the clipper: its own screen vertices, and the
 * barycentrics of those vertices in the source triangle. */
typedef struct xtri {
    uint32_t src;
    int32_t X[3], Y[3];
    float d[3];
    float b[3][3];
} xtri;

/* A transformed vertex: fixed-point sample position and depth (valid when
 * oc is 0), and its outcode against the six clip planes. */
typedef struct svert {
    int32_t X, Y;
    float d;
    uint32_t oc;
} svert;

typedef struct tctx {
    uint32_t *count;  /* per tile: entries this thread bins there */
    uint32_t *fill;   /* per tile: next slot in the bin array */
    xtri *x;
    uint32_t nx, capx;
    int nomem;
    uint32_t drawn, clipped;
} tctx;

/* Where raster_tri writes: a window of the sample image. */
typedef struct target {
    float *z;
    uint32_t *id;
    int ox, oy, stride;
    int padded;  /* private buffer with TILE_PAD spare entries: 4-wide
                  * writes may run past a row (values unchanged there) */
} target;
#define TILE_PAD 4

typedef struct raster_ctx {
    const cg_scene *s;
    const cg_render_options *o;
    const uint32_t *tris;
    uint32_t ntris;
    const uint32_t *vis;     /* triangles the BVH kept, or NULL = all */
    uint32_t nvis;
    int nthreads;
    int S, W, H, ow, oh;     /* samples per axis, sample image, output image */
    int T, tx, ty, ntiles;   /* tile size in samples, tile grid */
    int ortho;
    double mvp[16], proj[16];
    float mvpf[16];
    float mv[12], nm[9];     /* object -> view (3x4, column-major), normal matrix */
    /* per vertex, one cache line for four: everything binning, raster and
     * shading read of a vertex, side by side */
    svert *v;
    uint32_t *tcode;         /* per binned triangle: its one tile, TC_SKIP or TC_MANY */
    /* bins: tile-major, thread-minor, one array */
    tctx t[MAX_THREADS];
    uint32_t *binv;
    uint64_t *binstart;      /* ntiles * nthreads + 1 */
    uint32_t xbase[MAX_THREADS + 1];
    /* whole-image sample buffers (only with overlays) */
    float *gz;
    uint32_t *gid;
    uint8_t *ov;             /* overlay palette index per sample, 0 = none */
    float ovcol[256][3];     /* linear */
    int global;
    /* shading constants */
    float albedo[3], f0[3], rough, metal, ks, shin, spec_cut;
    /* The default look folded for shade_fast: ambient term, per light
     * diffuse colour and specular scale. */
    int fast;
    float famb[3], fdiff[3][3], fspec[3][3];
    cg_light L[3];
    int nl;
    float amb[3], bgt[3], bgb[3];
    int use_col, use_nrm;
    cg_image *img;
    uint8_t *count;          /* coverage-count mode (tests), else NULL */
    uint8_t lut[4096];       /* linear -> sRGB */
    atomic_int next;
    int tile_nomem;
    /* volumes traced into the sample buffers (raster_volume.c) */
    struct raster_vol *vol;
    int nvol;
} raster_ctx;

/* Sample ids of volumes: above every triangle id (ntris + clipped pieces,
 * kept below RASTER_VOL_ID), below BACK_BIT and NO_ID. */
#define RASTER_VOL_ID 0x7fffff00u
#define RASTER_MAX_VOLUMES 64
#define RASTER_IS_VOL_ID(id) ((id) >= RASTER_VOL_ID && (id) < RASTER_VOL_ID + RASTER_MAX_VOLUMES)

static inline float srgb_to_linear(float c) {
    if (c <= 0.04045f) return c / 12.92f;
    return powf((c + 0.055f) / 1.055f, 2.4f);
}

/* In float: the result is rounded to float anyway, and every user (vertex
 * pass, clipper, BVH test) goes through here, so shared vertices agree. */
static inline void clip_of(const raster_ctx *c, const float *p, float out[4]) {
    const float *M = c->mvpf;
    const float x = p[0], y = p[1], z = p[2];
    for (int r = 0; r < 4; r++) out[r] = M[r] * x + M[4 + r] * y + M[8 + r] * z + M[12 + r];
}

/* Sample range of a fixed-point box: centres (i + 1/2) * SUB inside. */
static inline int sample_lo(int32_t v) { return (v - SUB / 2 + SUB - 1) >> SUBBITS; }
static inline int sample_hi(int32_t v) { return (v - SUB / 2) >> SUBBITS; }

static inline float dot3(const float *a, const float *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void norm3(float *a) {
    float l = sqrtf(dot3(a, a));
    if (l > 0) a[0] /= l, a[1] /= l, a[2] /= l;
}

/* State of the BVH culling walk (raster_cull_test / raster_cull_leaf). */
typedef struct raster_cull_ctx {
    const raster_ctx *c;
    uint32_t *vis;
    uint32_t n, cap;
    int nomem;
} raster_cull_ctx;

/* ---- across files (a pass runs thread index t of c->nthreads) ----------- */

/* raster_setup.c */
cg_result raster_setup_triangles(raster_ctx *c, uint32_t **owned_out);
void raster_setup_view(raster_ctx *c, const cg_camera *cam);
void raster_setup_shading(raster_ctx *c);
void raster_vertex_pass(raster_ctx *c, int t);
int raster_cull_test(const float mn[3], const float mx[3], void *user);
void raster_cull_leaf(const uint32_t *tris, uint32_t n, void *user);

/* raster_bin.c */
int raster_tri_tiles(const raster_ctx *c, const int32_t X[3], const int32_t Y[3], int r[4]);
float raster_plane_dist(const float *c, int p);
void raster_bin_count_pass(raster_ctx *c, int t);
void raster_bin_fill_pass(raster_ctx *c, int t);

/* raster_shade.c */
void raster_tri(const raster_ctx *c, const target *tg, int tx0, int ty0, const int32_t Xi[3], const int32_t Yi[3],
                const float di[3], uint32_t id);
void raster_tile_pass(raster_ctx *c, int t);
void raster_global_raster_pass(raster_ctx *c, int t);
void raster_overlay_pass(raster_ctx *c);
void raster_global_shade_pass(raster_ctx *c, int t);
void raster_shade_lit(const raster_ctx *c, const float P[3], float N[3], const float alb[3], int own_albedo,
                      float rgb[3]);

/* raster_volume.c */
cg_result raster_volume_setup(raster_ctx *c, cg_error *err);
void raster_volume_free(raster_ctx *c);
int raster_volume_in_tile(const raster_ctx *c, int tile);
void raster_volume_tile(const raster_ctx *c, const target *tg, int tile);
void raster_volume_shade(const raster_ctx *c, uint32_t id, float px, float py, float rgb[3], float nout[3]);

/* Rasterize 2D triangles given in sample coordinates (xy: 2 floats per
 * vertex, y up, sample (i, j) centred at (i + 0.5, j + 0.5)) with the
 * renderer's own fixed-point setup and fill rule, adding 1 to count[j*W + i]
 * for every sample a triangle covers (saturating at 255).  Both windings
 * are drawn.  Used by the watertightness tests. */
cg_result cg_raster_coverage(const float *xy, uint32_t nv, const uint32_t *tris, uint32_t ntris, int W,
                             int H, uint8_t *count, cg_error *err);

#endif
