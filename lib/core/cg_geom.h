/* cg_geom.h - per-face and per-vertex geometry: normals, bbox, area, volume,
 * transforms.
 *
 * The array functions take the cg_mesh layout as plain arrays (meshoptimizer
 * style): pos is 3 floats per vertex; corners holds the faces back to back;
 * offsets has nf+1 face starts or is NULL when every face is a triangle.
 * Sums are accumulated in double.  The cg_mesh_* functions are conveniences
 * over the same code.
 */
#ifndef CG_GEOM_H
#define CG_GEOM_H

#include "cg_mat4.h"
#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Newell normal (area vector, |n| = 2 * area for a planar polygon) of face
 * f, unnormalised, in double. */
void cg_face_area_vector(const float *pos, const uint32_t *corners, const uint32_t *offsets,
                         uint32_t f, double out[3]);

/* Unit normal per face (3*nf floats), Newell's method, so polygons that are
 * not planar get the best-fit plane normal.  Degenerate faces (zero or
 * non-finite area vector) get the zero vector. */
void cg_face_normals(const float *pos, const uint32_t *corners, const uint32_t *offsets,
                     uint32_t nf, float *out);

enum {
    /* Do not weld: split vertices (attribute seams) keep the normal of their
     * own faces only, i.e. hard edges stay hard. */
    CG_NORMALS_NO_WELD = 1
};

/* Angle-weighted vertex normals (Thuermer & Wuethrich 1998): each vertex
 * sums the unit normals of its faces weighted by the face's interior angle
 * at that corner, then normalises.  By default the sum is taken over
 * positions welded when exactly equal (cg_weld_exact), so the two sides of
 * a uv seam get the same normal; flags = CG_NORMALS_NO_WELD keeps them
 * apart.  out is 3*nv floats; unreferenced vertices and vertices whose sum
 * vanishes get the zero vector.  Fails only on out of memory. */
cg_result cg_vertex_normals_angle_weighted(const float *pos, uint32_t nv, const uint32_t *corners,
                                           const uint32_t *offsets, uint32_t nf, unsigned flags,
                                           float *out, cg_error *err);

/* Bounding box of the vertices with finite coordinates.  Returns how many
 * vertices were counted; with 0, min and max are set to 0. */
uint32_t cg_bbox(const float *pos, uint32_t nv, float min[3], float max[3]);
/* Surface area: sum of |Newell vector| / 2 (exact for planar polygons,
 * convex or not). */
double cg_area(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf);
/* Signed volume by the divergence theorem over fan triangles, about the
 * origin: sum of p0 . (p1 x p2) / 6.  Positive for a closed mesh with
 * outward (counter-clockwise seen from outside) faces; for open meshes the
 * value depends on the origin. */
double cg_signed_volume(const float *pos, const uint32_t *corners, const uint32_t *offsets, uint32_t nf);

uint32_t cg_mesh_bbox(const cg_mesh *m, float min[3], float max[3]);
double cg_mesh_area(const cg_mesh *m);
double cg_mesh_signed_volume(const cg_mesh *m);
/* m->nrm = angle-weighted normals (allocated if absent). */
cg_result cg_mesh_compute_normals(cg_mesh *m, unsigned flags, cg_error *err);
/* Apply t to positions (with perspective divide when the bottom row is not
 * (0 0 0 1)) and the inverse transpose of its upper 3x3 to normals,
 * renormalised (exact for affine t; for a projective t normals are only
 * approximate).  Face
 * winding is not changed, so a mirroring t (negative determinant) turns
 * the mesh inside out; see cg_mesh_transform_flips. */
void cg_mesh_transform(cg_mesh *m, const cg_mat4 *t);
/* 1 when t has a negative determinant (mirrors, so windings should be reversed). */
int cg_mesh_transform_flips(const cg_mat4 *t);

#ifdef __cplusplus
}
#endif
#endif
