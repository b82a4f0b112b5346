// cg_cgal_internal.h - what the CGAL bridge's translation units share
// (C++ only, never installed, not for commands): the kernels and mesh types,
// the welded fan-triangle soup of a cg_mesh and the conversions defined in
// cg_cgal.cpp.  winding_union.cpp uses them, and so does the test-only
// reference pipeline (tests/oracle/cgal/), through the cg_cgal_dev target.
#ifndef CG_CGAL_INTERNAL_H
#define CG_CGAL_INTERNAL_H

#include "cg_cgal.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <cstdint>
#include <exception>
#include <utility>
#include <vector>

namespace PMP = CGAL::Polygon_mesh_processing;
typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef Mesh::Vertex_index VI;
typedef Mesh::Face_index FI;
typedef Mesh::Halfedge_index HI;
// Unions are chained in exact constructions: a union rounded to doubles
// holds collinear slivers that the next corefinement refuses, so each
// union would have to be the last.  Rounded once, to floats, at the end.
typedef CGAL::Exact_predicates_exact_constructions_kernel EK;
typedef CGAL::Surface_mesh<EK::Point_3> EMesh;

namespace cg_cgal_detail {

// One fan triangle of a source face: original corners, welded corners.
struct Tri {
    uint32_t c[3];   // vertex indices of the caller's mesh
    uint32_t w[3];   // welded representatives (cg_weld_exact)
    uint32_t src;    // source face
};

// The caller's triangles, welded by exact position.  'usable' drops
// repeated-index and non-finite triangles: CGAL cannot make sense of them.
struct Soup {
    std::vector<uint32_t> rep;   // nv: welded representative
    std::vector<Tri> tris;       // usable fan triangles
    uint32_t skipped = 0;        // unusable fan triangles
};

bool finite3(const float *p);
Point point_of(const cg_mesh *m, uint32_t v);
// Intersecting pairs of s.tris (indices of source faces) by boxes and exact
// predicates, both cores when TBB is there; max_pairs 0 = all.
void soup_pairs(const Soup &s, const std::vector<Point> &P, uint64_t max_pairs,
                std::vector<std::pair<uint32_t, uint32_t>> &res);
// A caught exception as a cg_result naming the CGAL function 'what'.
cg_result fail(cg_error *err, const char *what, const std::exception &e);
// Fill the holes of sm up to max_edges (0 = all) with
// triangulate_refine_and_fair_hole.
void fill_all(Mesh &sm, uint32_t max_edges, cg_fill_stats &st);
// The caller's welded triangles as a Surface_mesh, positions only; false
// when a triangle does not fit a manifold (the mesh is then incomplete).
bool manifold_mesh(const cg_mesh *m, Mesh &sm);
// A float triangle soup (may be empty), then the meshes, one after
// another, as m's new content (positions only).
cg_result meshes_to_cg(const std::vector<Mesh *> &ms, cg_mesh *m, cg_error *err,
                       const std::vector<float> &soup_pos = {}, const std::vector<uint32_t> &soup_tri = {});
bool has_degenerate_face(const Mesh &c);

} // namespace cg_cgal_detail

#endif
