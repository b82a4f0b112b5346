// cgal_repair_pipeline.cpp - the reference repair pipeline written with CGAL
// 5.5 (cg_cgal_repair_pipeline.h), for tests/bridge/test_cgal.c and the
// repair benchmark (tests/bench/cgal_repair_main.c).  Test-only: it is not
// part of the shipped CGAL bridge; it borrows the bridge's helpers
// (bridge/cgal/cg_cgal_internal.h).
#include "cg_cgal_repair_pipeline.h"
#include "cg_cgal_internal.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Projection_traits_xz_3.h>
#include <CGAL/Projection_traits_yz_3.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <map>
#include <new>
#include <vector>

using namespace cg_cgal_detail;

extern "C" {

cg_result cg_cgal_repair_pipeline(cg_mesh *m, cg_error *err) {
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: repair pipeline: no mesh");
    const char *step = "soup";
    try {
        std::vector<Point> pts;
        std::vector<std::vector<std::size_t>> polys;
        pts.reserve(m->nv);
        for (uint32_t v = 0; v < m->nv; v++) pts.push_back(point_of(m, v));
        polys.reserve(m->nf);
        for (uint32_t f = 0; f < m->nf; f++) {
            const uint32_t *c = cg_mesh_face(m, f);
            polys.emplace_back(c, c + cg_mesh_face_size(m, f));
        }
        // Non-finite points would poison every predicate: drop their polygons.
        polys.erase(std::remove_if(polys.begin(), polys.end(),
                                   [&](const std::vector<std::size_t> &p) {
                                       for (std::size_t v : p)
                                           if (!finite3(m->pos + 3 * v)) return true;
                                       return false;
                                   }),
                    polys.end());
        step = "PMP::repair_polygon_soup";
        PMP::repair_polygon_soup(pts, polys);
        step = "PMP::orient_polygon_soup";
        PMP::orient_polygon_soup(pts, polys);
        Mesh sm;
        step = "PMP::polygon_soup_to_polygon_mesh";
        PMP::polygon_soup_to_polygon_mesh(pts, polys, sm);
        step = "PMP::triangulate_faces";
        PMP::triangulate_faces(sm);
        step = "PMP::stitch_borders";
        PMP::stitch_borders(sm);
        step = "PMP::remove_degenerate_faces";
        PMP::remove_degenerate_faces(sm);
        step = "PMP::duplicate_non_manifold_vertices";
        PMP::duplicate_non_manifold_vertices(sm);
        step = "PMP::triangulate_refine_and_fair_hole";
        cg_fill_stats st = {0, 0, 0, 0, 0};
        fill_all(sm, 0, st);
        step = "PMP::experimental::remove_self_intersections";
        if (PMP::does_self_intersect<CGAL::Parallel_if_available_tag>(sm))
            PMP::experimental::remove_self_intersections(sm);
        step = "PMP::orient_to_bound_a_volume";
        if (CGAL::is_closed(sm) && !PMP::does_self_intersect<CGAL::Parallel_if_available_tag>(sm))
            PMP::orient_to_bound_a_volume(sm);
        else if (CGAL::is_closed(sm) && !PMP::is_outward_oriented(sm))
            PMP::reverse_face_orientations(sm);
        sm.collect_garbage();

        cg_mesh r;
        cg_mesh_init(&r);
        const uint32_t nv = (uint32_t)sm.number_of_vertices(), nf = (uint32_t)sm.number_of_faces();
        if (cg_mesh_alloc(&r, nv, 0, nf, 3 * nf, 0, err) != CG_OK) return err ? err->code : CG_ERR_NOMEM;
        for (VI v : sm.vertices()) {
            const Point &p = sm.point(v);
            r.pos[3 * v.idx()] = (float)p.x();
            r.pos[3 * v.idx() + 1] = (float)p.y();
            r.pos[3 * v.idx() + 2] = (float)p.z();
        }
        uint32_t k = 0;
        for (FI f : sm.faces())
            for (VI v : CGAL::vertices_around_face(sm.halfedge(f), sm)) r.corners[k++] = (uint32_t)v.idx();
        cg_mesh_move(m, &r);
        return CG_OK;
    } catch (const std::exception &e) {
        return fail(err, step, e);
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "cgal: %s failed", step);
    }
}

} // extern "C"
