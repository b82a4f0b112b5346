// csg_check - CGAL's verdict on a boolean's result, for tests/bench/csg.sh.
// Standalone: CGAL only, nothing from lib/.
//
//   csg_check MESH
//
// Reads MESH without any repair (cgal_mesh_util.h: a file with non-manifold
// or inconsistently oriented faces is "polygon_mesh":false and nothing else
// is judged) and prints one JSON line on stdout:
//
//   {"polygon_mesh":true,"triangles":true,"faces":F,"vertices":V,
//    "closed":true,"self_intersects":false,"outward":true,
//    "bounds_volume":true,"volume":X,
//    "ok":true,"seconds":S}
//
// closed = CGAL::is_closed; self_intersects = PMP::does_self_intersect
// (exact predicates; faces sharing an edge or vertex count only when they
// overlap); outward = PMP::is_outward_oriented (asked only when closed: the
// component with the topmost vertex faces out); bounds_volume =
// PMP::does_bound_a_volume (asked only when closed and free of
// self-intersections: every component oriented, nested ones inward);
// volume = PMP::volume (Epick, only when closed).  ok = all of them right.
// Exit 0 ok, 1 a check failed, 2 usage, 3 unreadable.
#include "cgal_mesh_util.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/boost/graph/helpers.h>

namespace PMP = CGAL::Polygon_mesh_processing;
typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;

int main(int argc, char **argv) {
  if (argc != 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: csg_check MESH\n");
    return 2;
  }
  double t0 = cgbench::now();
  Mesh m;
  std::string err = cgbench::read_mesh_strict(argv[1], m);
  if (!err.empty() && err.rfind("cannot read", 0) == 0) {
    std::fprintf(stderr, "csg_check: %s\n", err.c_str());
    return 3;
  }
  if (!err.empty()) {
    std::printf("{\"polygon_mesh\":false,\"ok\":false}\n");
    return 1;
  }
  bool tri = CGAL::is_triangle_mesh(m);
  bool closed = CGAL::is_closed(m);
  bool si = tri ? PMP::does_self_intersect<CGAL::Parallel_if_available_tag>(m) : true;
  bool outward = closed && tri && PMP::is_outward_oriented(m);
  // every component oriented so that together they bound a volume (nested
  // shells inward); its precondition is a closed mesh without self-intersection
  bool bounds = closed && tri && !si && PMP::does_bound_a_volume(m);
  double volume = closed && tri ? PMP::volume(m) : 0.0;
  bool ok = tri && closed && !si && outward && bounds;
  std::printf("{\"polygon_mesh\":true,\"triangles\":%s,\"faces\":%zu,\"vertices\":%zu,\"closed\":%s,"
              "\"self_intersects\":%s,\"outward\":%s,\"bounds_volume\":%s,\"volume\":%.17g,\"ok\":%s,\"seconds\":%.3f}\n",
              tri ? "true" : "false", (size_t)m.number_of_faces(), (size_t)m.number_of_vertices(),
              closed ? "true" : "false", si ? "true" : "false", outward ? "true" : "false", bounds ? "true" : "false", volume,
              ok ? "true" : "false", cgbench::now() - t0);
  return ok ? 0 : 1;
}
