// cgal_mesh_util.h - what the CSG benchmark's CGAL programs share
// (cgal_corefine.cpp, csg_check.cpp): a strict reader into a Surface_mesh
// and a wall clock.  Standalone (CGAL only, nothing from lib/).
#ifndef CG_BENCH_CGAL_MESH_UTIL_H
#define CG_BENCH_CGAL_MESH_UTIL_H

#include <CGAL/Surface_mesh.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace cgbench {

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Reads OFF/PLY/OBJ/STL (CGAL::IO::read_polygon_soup) into MESH without
// repairing anything: no point merging, no reorientation, so a defect of
// the file stays a defect of the mesh.  Returns "" or what went wrong
// ("not a polygon mesh" when the soup has non-manifold edges or vertices,
// or inconsistently oriented neighbours).
template <class Mesh>
std::string read_mesh_strict(const std::string &path, Mesh &mesh) {
  typedef typename boost::property_traits<
      typename boost::property_map<Mesh, CGAL::vertex_point_t>::type>::value_type Point;
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_polygon_soup(path, points, polygons) || points.empty())
    return "cannot read " + path;
  if (!CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    return path + ": not a polygon mesh (non-manifold or inconsistently oriented faces)";
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  return "";
}

}  // namespace cgbench

#endif
