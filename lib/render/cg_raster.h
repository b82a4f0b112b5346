/* cg_raster.h - the shared software rasterizer behind every cg preview.
 *
 * PIPELINE (OpenGL conventions, cg_mat4.h): object -> world (scene model
 * matrix) -> view (camera.view, e.g. cg_mat4_lookat) -> clip (camera.proj,
 * cg_mat4_perspective / cg_mat4_ortho).  Triangles that cross any of the six
 * clip planes are clipped in homogeneous clip space before the divide
 * (Sutherland-Hodgman), then divided to NDC and mapped to the viewport.
 *
 * RASTERIZATION.  The image is rendered at samples x samples supersampling
 * (default 2x2).  Vertices are transformed once (structure of arrays, both
 * cores); triangles are set up and binned into tiles of 32x32 output pixels
 * (64x64 at 1 sample) in a first pass, and the tiles are rasterized and
 * shaded in parallel (a shared atomic tile counter), each into a small
 * thread-local depth / id buffer.  Edge functions are evaluated exactly in fixed point (8 bits of
 * subpixel precision; 32-bit and four samples at a time for triangles
 * within 64 samples, the usual case, 64-bit otherwise) with the top-left fill rule, so
 * triangles sharing an edge neither crack nor cover a sample twice.
 * Triangles whose bounding box holds no sample centre are dropped in setup
 * (small-feature culling that changes no pixel).
 *
 * DEPTH is "reverse" and float: 1/w_clip for a perspective camera (larger =
 * nearer, affine in screen space, the float-precision equivalent of
 * reverse-Z), (1 - z_ndc)/2 for an orthographic one.  Cleared to 0.
 *
 * SHADING is deferred: the depth pass stores one triangle id per sample,
 * and every output pixel is shaded once per distinct triangle among its
 * samples (MSAA-style resolve), with perspective-correct barycentrics
 * recomputed at the sample.  Shading cost is thus independent of overdraw.
 * Pixels inside one surface (no depth step among their samples' triangles)
 * are shaded once, four pixels at a time in SSE2 lanes for the default
 * look.  Lighting is computed in view space, in linear RGB, and encoded as
 * sRGB.
 *
 * OVERLAYS (wireframe, edge lists, points) are drawn after the depth pass,
 * depth-tested against it with a polygon offset so they do not z-fight.
 *
 * Thread safety: cg_render is re-entrant; it starts its own threads.
 */
#ifndef CG_RASTER_H
#define CG_RASTER_H

#include "cg_mat4.h"
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum cg_shading {
    CG_SHADE_BLINN_PHONG = 0, /* normalised Blinn-Phong, (n+8)/(8 pi) (N.H)^n (default) */
    CG_SHADE_FLAT,            /* face normals, Lambert diffuse */
    CG_SHADE_LAMBERT,         /* smooth normals, diffuse only */
    CG_SHADE_PHONG,           /* diffuse + (R.V)^n */
    CG_SHADE_COOK_TORRANCE,   /* GGX D, Smith (height-correlated) G, Schlick F */
    CG_SHADE_NORMALS          /* view-space normal as colour (debugging) */
} cg_shading;

typedef struct cg_material {
    float color[3];   /* base colour (albedo, or F0 for metals), sRGB in [0,1] */
    float roughness;  /* perceptual roughness in (0,1]; Blinn exponent derives from it */
    float metalness;  /* 0 dielectric .. 1 metal */
    float ior;        /* dielectric F0 = ((ior-1)/(ior+1))^2; 0 = 1.5 */
    float specular;   /* Phong / Blinn-Phong specular weight; 0 = 0.5 */
} cg_material;

typedef struct cg_light {
    float dir[3];     /* towards the light, view space (need not be unit) */
    float color[3];   /* linear RGB intensity */
} cg_light;

typedef struct cg_camera {
    cg_mat4 view;     /* world -> view */
    cg_mat4 proj;     /* view -> clip */
    int ortho;        /* proj is affine (orthographic): w stays 1 */
} cg_camera;

/* A line overlay: n segments, vertex index pairs into the scene's positions
 * (pairs) or, when pairs is NULL, 2n points of 3 floats in pos. */
typedef struct cg_lines {
    const float *pos;       /* NULL = the scene's positions */
    const uint32_t *pairs;  /* 2n indices, or NULL */
    uint32_t n;
    float color[3];         /* sRGB */
    float width;            /* in output pixels; 0 = 1.5 */
} cg_lines;

/* A point overlay: vertex indices (or n points of pos when idx is NULL). */
typedef struct cg_points {
    const float *pos;
    const uint32_t *idx;
    uint32_t n;
    float color[3];
    float radius;           /* output pixels; 0 = 3 */
} cg_points;

struct cg_bvh;
struct cg_volume;
struct cg_sdf;

/* A field drawn by ray marching (sphere tracing) into the same sample
 * buffers as the triangles: same camera, same shading (the render
 * options' model and lights), same depth buffer, so volumes and meshes
 * occlude each other per sample whatever their order in the scene.
 *
 * For every sample the camera ray is the inverse of the triangles'
 * pipeline (clip -> object through the inverse of proj * view * model, from
 * the near to the far plane), so a mesh and a volume of the same surface
 * line up to the sample.  The ray is cut to the field's box (a volume:
 * its leaves and non-background tiles, cg_volume_index_bounds; an sdf: lo
 * / hi) and to the depth already in the buffer, then marched: by the
 * field's value for distance fields (level sets, unsigned distance,
 * cg_sdf: step |d| + 1/20 voxel, so a surface met head on is bracketed at
 * once), by half a voxel for fog; a volume's 8^3 blocks whose values and
 * whose 26 neighbours' values all lie on one side of the surface are
 * crossed without a sample (a DDA over the blocks), other tiles and absent
 * 64^3 nodes in one step (their trilinear field is constant).  The first
 * sign change of value - iso is refined by regula falsi; the normal is the
 * central-difference gradient (half a voxel) of the trilinear field,
 * facing the eye (two-sided, as triangles without cull_backfaces); a
 * sample is written only where the hit is nearer than the buffer.  Cost:
 * about 20 samples of the field per ray; a 512x512 picture (2x2 samples)
 * of a 256^3 level set takes about 0.9 s on two cores.  Values are read trilinearly in index
 * space (cg_vol_acc_sample): the surface is the trilinear iso-surface,
 * that of marching cubes up to the cells' saddles.
 *
 * The field lives in object space (the scene's model applies to it as to
 * the triangles): a volume at origin + voxel * (i, j, k), an sdf as is. */
typedef struct cg_scene_volume {
    const struct cg_volume *volume; /* a sparse volume, or NULL for sdf */
    const struct cg_sdf *sdf;       /* an analytic field (finished, externals bound), when volume is NULL */
    double lo[3], hi[3];            /* sdf: object box to march in; all zero = cg_sdf_bounds grown by
                                     * 5% (refused when unbounded).  Ignored for a volume. */
    double step_unit;               /* sdf: the "voxel" of its step and refinement tolerances;
                                     * 0 = box diagonal / 1024 */
    float iso;                      /* the surface value, used when iso_set */
    int iso_set;                    /* 0: level sets and sdf 0, unsigned distance half a voxel,
                                     * fog and unknown classes 0.5 * the largest active value */
    float color[3];                 /* sRGB albedo; all zero = the material's colour */
} cg_scene_volume;

/* The geometry of one frame.  Arrays are the cg_mesh layout and are only
 * read; they must stay alive during cg_render. */
typedef struct cg_scene {
    const float *pos;        /* 3*nv */
    uint32_t nv;
    const float *nrm;        /* 3*nv per-vertex normals, or NULL = face normals */
    const float *col;        /* 4*nv RGBA vertex colours (used as albedo), or NULL */
    const uint32_t *corners; /* faces back to back */
    const uint32_t *offsets; /* nf+1 face starts or NULL = triangles */
    uint32_t nf;
    cg_mat4 model;           /* object -> world; zeroed = identity */
    const cg_lines *lines;   /* overlays, drawn in order */
    uint32_t nlines;
    const cg_points *points;
    uint32_t npoints;
    /* Optional AABB tree over the same triangles, e.g. from
     * cg_bvh_build_mesh: subtrees outside the frustum are skipped, and so
     * are subtrees whose projected box holds no sample centre (small-feature
     * culling that changes no pixel).  Pays off for huge meshes seen in part
     * or from afar, over many frames; ignored when its triangle count
     * differs from the scene's, and for scenes with polygons (offsets set:
     * they are cut by cg_triangulate, the tree's fan triangles are not the
     * same). */
    const struct cg_bvh *bvh;
    /* Fields ray-marched into the same picture (cg_scene_volume), up to 64. */
    const cg_scene_volume *volumes;
    uint32_t nvolumes;
} cg_scene;

/* Fill a cg_scene from a mesh (identity model, no overlays). */
void cg_scene_from_mesh(cg_scene *s, const cg_mesh *m);

typedef struct cg_render_options {
    int width, height;        /* output pixels; 0 = 512 */
    int samples;              /* supersampling per axis 1..4; 0 = 2 (2x2) */
    int threads;              /* 0 = 2 */
    cg_shading shading;
    cg_material material;     /* all zero = the default grey-blue */
    int nlights;              /* 0 = default key + fill; up to 3 */
    cg_light lights[3];
    float ambient[3];         /* linear; all zero = default subtle ambient */
    int no_ambient;           /* really no ambient */
    float bg_top[3], bg_bottom[3]; /* sRGB vertical gradient; both zero = light grey */
    int transparent;          /* reserved: cg_image.alpha always carries the coverage */
    int cull_backfaces;       /* else two-sided: back faces shaded with flipped normal */
    int no_vertex_colors;     /* ignore scene.col */
    int wireframe;            /* draw every triangle edge */
    float wire_color[3];      /* sRGB; all zero = dark grey */
    float depth_bias;         /* polygon offset for overlays, relative; 0 = 0.004 */
} cg_render_options;

/* The rendered picture.  rgb is 3*width*height bytes, row 0 at the top.
 * depth (width*height floats: view-space distance along -z, INFINITY on
 * background) and normal (3*width*height bytes, view-space normal * 0.5 +
 * 0.5, background 0) are filled only when requested before the call by
 * setting want_depth / want_normal.  Free with cg_image_free. */
typedef struct cg_image {
    int width, height;
    uint8_t *rgb;
    uint8_t *alpha;    /* coverage per pixel 0..255 */
    float *depth;
    uint8_t *normal;
    int want_depth, want_normal;
    /* Statistics of the last render. */
    uint32_t tris_in, tris_drawn, tris_clipped;
    uint32_t tris_culled_bvh;  /* triangles skipped by the BVH traversal */
    double ms_transform, ms_bin, ms_raster, ms_shade;
} cg_image;

void cg_image_free(cg_image *img);

cg_result cg_render(const cg_scene *s, const cg_camera *cam, const cg_render_options *opt,
                    cg_image *out, cg_error *err);

/* Camera framing a bounding sphere (centre, radius) from direction dir
 * (world vector from the centre towards the eye), with up vector up, for an
 * image of the given aspect (width / height).  fovy in radians (0 = 30
 * degrees); ortho frames the sphere with an orthographic projection. */
cg_camera cg_camera_fit_sphere(const double center[3], double radius, const double dir[3],
                               const double up[3], double fovy, double aspect, int ortho);
/* Bounding sphere of the referenced vertices (Ritter, then grown to contain
 * all): returns 0 when there is no finite vertex. */
int cg_bounding_sphere(const float *pos, uint32_t nv, double center[3], double *radius);

/* Tiny built-in 5x7 bitmap font: draw ASCII text into an RGB image at
 * pixel (x, y) (top-left of the text), scale >= 1.  Characters outside
 * 32..126 draw as '?'.  Returns the width in pixels drawn. */
int cg_draw_text(uint8_t *rgb, int width, int height, int x, int y, const char *text,
                 int scale, const uint8_t color[3]);
/* Width in pixels of text at scale. */
int cg_text_width(const char *text, int scale);

#ifdef __cplusplus
}
#endif
#endif
