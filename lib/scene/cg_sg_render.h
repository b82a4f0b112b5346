/* cg_sg_render.h - drawing a scene graph with the software rasterizer.
 *
 * Each instance (a visit of cg_sg_walk placing a mesh with faces) gets a
 * conservative world box (its mesh box's corners mapped); a BVH over those
 * boxes (median splits on the longest axis, two per leaf) is walked against
 * the camera's six frustum planes, so subtrees of instances wholly outside
 * the view are skipped: those are CULLED.  Each remaining instance is drawn
 * once, by cg_render with the mesh's own arrays (nothing copied) and the
 * instance's world matrix as the model, into the window of the picture its
 * projected box covers (the projection narrowed to that window, so its
 * samples are the full picture's); the windows are composited by depth per
 * pixel (premultiplied coverage in linear light, nearest first) over the
 * background.  A pixel one instance covers whole is that render's pixel, so
 * a scene of disjoint instances looks as its flattened mesh would; where
 * instances overlap inside one pixel the edge is resolved per pixel instead
 * of per sample.
 *
 * Preconditions: the meshes have normals unless opt->shading is flat
 * (cg-render computes them); no overlays or volumes (s->lines, volumes are
 * for single meshes).  out->want_depth is honoured (the composited depth);
 * want_normal is not supported (CG_ERR_UNSUPPORTED). */
#ifndef CG_SG_RENDER_H
#define CG_SG_RENDER_H

#include "cg_raster.h"
#include "cg_sg.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_sg_render_stats {
    uint32_t instances;  /* visits placing a mesh with faces */
    uint32_t culled;     /* outside the view frustum (whole BVH subtrees skipped) */
    uint32_t offscreen;  /* inside the frustum but covering no pixel */
    uint32_t drawn;      /* rendered, each once */
    uint32_t bvh_nodes, bvh_visited;
    uint64_t triangles;  /* faces of the drawn instances */
} cg_sg_render_stats;

cg_result cg_sg_render(const cg_sg *s, const cg_sg_instance *w, uint32_t n, const cg_camera *cam,
                       const cg_render_options *opt, cg_image *out, cg_sg_render_stats *st, cg_error *err);

/* What cg_bounding_sphere gives for the flattened scene (box centre of the
 * world vertices, radius to the farthest), without flattening it. */
int cg_sg_bounding_sphere(const cg_sg *s, const cg_sg_instance *w, uint32_t n, double center[3], double *radius);

#ifdef __cplusplus
}
#endif
#endif
