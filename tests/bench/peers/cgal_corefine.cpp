// cgal_corefine - CGAL's mesh booleans by corefinement, the peer of
// tests/bench/csg.sh (cg-csg).  Standalone: CGAL only, nothing from lib/.
//
//   cgal_corefine union|intersection|difference A B [-o OUT.ply|.off] [--exact]
//
// Reads A and B (OFF, PLY, OBJ, STL through CGAL::IO::read_polygon_soup, no
// repair) into Surface_mesh, and runs
// PMP::corefine_and_compute_union / _intersection / _difference(A, B, R) on
// Exact_predicates_inexact_constructions_kernel (Epick; default) or, with
// --exact, Exact_predicates_exact_constructions_kernel (Epeck: the
// reference, its volume summed exactly and rounded once).  Prints one JSON
// line on stdout:
//
//   {"op":..,"kernel":"epick","ok":true,"faces":F,"vertices":V,"volume":X,
//    "closed":true,"seconds":OP,"cpu_seconds":C,"read_seconds":R,
//    "write_seconds":W,"process_seconds":P}
//
// seconds = the corefine_and_compute_* call alone (wall clock), cpu_seconds
// = the process's CPU time over it (std::clock; the call is sequential, so
// this is the figure that load from other jobs moves least); process_seconds = from
// main() to the end of writing (the whole process as the shell sees it adds
// exec and library loading).  ok = the function's return value (false when
// CGAL could not make a manifold result).  The result is written as binary
// PLY (or OFF by extension), coordinates as doubles (Epeck: rounded once).
// Exit 0 ok, 1 the operation failed, 2 usage, 3 unreadable input, 4 write.
#include "cgal_mesh_util.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <ctime>
#include <cstring>
#include <iostream>

namespace PMP = CGAL::Polygon_mesh_processing;
typedef CGAL::Exact_predicates_inexact_constructions_kernel Epick;
typedef CGAL::Exact_predicates_exact_constructions_kernel Epeck;
typedef CGAL::Surface_mesh<Epick::Point_3> DMesh;

static double t_start;

static int usage() {
  std::fprintf(stderr, "usage: cgal_corefine union|intersection|difference A B [-o OUT.ply|.off] [--exact]\n");
  return 2;
}

// Mesh of kernel K -> mesh of doubles (the identity for Epick).
template <class Mesh>
static void to_double_mesh(const Mesh &in, DMesh &out) {
  std::vector<DMesh::Vertex_index> map(in.number_of_vertices() + in.number_of_removed_vertices());
  for (auto v : in.vertices()) {
    const auto &p = in.point(v);
    map[v.idx()] = out.add_vertex(Epick::Point_3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
  std::vector<DMesh::Vertex_index> f;
  for (auto fa : in.faces()) {
    f.clear();
    for (auto v : CGAL::vertices_around_face(in.halfedge(fa), in)) f.push_back(map[v.idx()]);
    out.add_face(f);
  }
}

template <class K>
static int run(const char *op, const char *pa, const char *pb, const char *outp, const char *kname) {
  typedef CGAL::Surface_mesh<typename K::Point_3> Mesh;
  Mesh a, b, r;
  double t0 = cgbench::now();
  for (auto &[path, m] : {std::pair<const char *, Mesh *>{pa, &a}, {pb, &b}}) {
    std::string err = cgbench::read_mesh_strict(path, *m);
    if (!err.empty()) { std::fprintf(stderr, "cgal_corefine: %s\n", err.c_str()); return 3; }
    if (!CGAL::is_triangle_mesh(*m)) PMP::triangulate_faces(*m);
    if (!CGAL::is_closed(*m)) { std::fprintf(stderr, "cgal_corefine: %s: not closed\n", path); return 3; }
  }
  double t1 = cgbench::now();
  std::clock_t c1 = std::clock();
  bool ok;
  if (!std::strcmp(op, "union")) ok = PMP::corefine_and_compute_union(a, b, r);
  else if (!std::strcmp(op, "intersection")) ok = PMP::corefine_and_compute_intersection(a, b, r);
  else ok = PMP::corefine_and_compute_difference(a, b, r);
  double t2 = cgbench::now();
  double cpu = double(std::clock() - c1) / CLOCKS_PER_SEC;
  // the volume: exact for Epeck (a lazy exact sum), rounded once
  double volume = CGAL::to_double(PMP::volume(r));
  bool closed = CGAL::is_closed(r);
  double t3 = cgbench::now();
  if (outp) {
    bool wok;
    if constexpr (std::is_same<K, Epick>::value) {
      wok = CGAL::IO::write_polygon_mesh(outp, r, CGAL::parameters::stream_precision(17));
    } else {
      DMesh d;
      to_double_mesh(r, d);
      wok = CGAL::IO::write_polygon_mesh(outp, d, CGAL::parameters::stream_precision(17));
    }
    if (!wok) { std::fprintf(stderr, "cgal_corefine: cannot write %s\n", outp); return 4; }
  }
  double t4 = cgbench::now();
  std::printf("{\"op\":\"%s\",\"kernel\":\"%s\",\"ok\":%s,\"faces\":%zu,\"vertices\":%zu,\"volume\":%.17g,"
              "\"closed\":%s,\"seconds\":%.6f,\"cpu_seconds\":%.6f,\"read_seconds\":%.6f,\"write_seconds\":%.6f,\"process_seconds\":%.6f}\n",
              op, kname, ok ? "true" : "false", (size_t)r.number_of_faces(), (size_t)r.number_of_vertices(), volume,
              closed ? "true" : "false", t2 - t1, cpu, t1 - t0, t4 - t3, t4 - t_start);
  return ok ? 0 : 1;
}

int main(int argc, char **argv) {
  t_start = cgbench::now();
  std::ios::sync_with_stdio(false);
  const char *files[3] = {nullptr, nullptr, nullptr};
  const char *outp = nullptr;
  int nf = 0;
  bool exact = false;
  for (int i = 1; i < argc; i++) {
    if (!std::strcmp(argv[i], "-o") && i + 1 < argc) outp = argv[++i];
    else if (!std::strcmp(argv[i], "--exact")) exact = true;
    else if (!std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help")) return usage();
    else if (argv[i][0] == '-' && argv[i][1]) return usage();
    else if (nf < 3) files[nf++] = argv[i];
    else return usage();
  }
  if (nf != 3) return usage();
  const char *op = files[0];
  if (std::strcmp(op, "union") && std::strcmp(op, "intersection") && std::strcmp(op, "difference")) return usage();
  try {
    return exact ? run<Epeck>(op, files[1], files[2], outp, "epeck") : run<Epick>(op, files[1], files[2], outp, "epick");
  } catch (const std::exception &e) {
    // Epick can meet a construction it cannot round consistently
    std::fprintf(stderr, "cgal_corefine: %s failed: %s\n", op, e.what());
    std::printf("{\"op\":\"%s\",\"kernel\":\"%s\",\"ok\":false,\"error\":\"exception\"}\n", op, exact ? "epeck" : "epick");
    return 1;
  }
}
