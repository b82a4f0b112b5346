# Benchmarks against peer libraries (CG_BENCH=ON); see README.md.  The C++
# peers (tinyobjloader, OpenSubdiv) are small static libraries of their own
# in peers/, built only here; the OpenMesh and CGAL peers are the oracles of
# tests/oracle (cg_openmesh, cg_oracle_cgal).
# tinyobjloader (libtinyobjloader-dev), peer reader of bench_io.
find_package(tinyobjloader CONFIG QUIET)
if(tinyobjloader_FOUND AND TARGET tinyobjloader::tinyobjloader)
  message(STATUS "cg bench: tinyobjloader found")
  add_library(cg_peer_tinyobj STATIC peers/bench_peers.cpp)
  target_include_directories(cg_peer_tinyobj PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/peers)
  target_link_libraries(cg_peer_tinyobj PUBLIC cg PRIVATE tinyobjloader::tinyobjloader)
  target_compile_definitions(cg_peer_tinyobj PUBLIC CG_HAVE_TINYOBJ=1)
else()
  message(STATUS "cg bench: tinyobjloader NOT found (apt-get install libtinyobjloader-dev)")
endif()
# OpenSubdiv (libosd-dev), speed peer of bench_subdiv.
find_path(CG_OSD_INCLUDE_DIR opensubdiv/far/topologyRefinerFactory.h)
find_library(CG_OSD_LIBRARY NAMES osdCPU)
if(CG_OSD_INCLUDE_DIR AND CG_OSD_LIBRARY)
  message(STATUS "cg bench: OpenSubdiv found")
  add_library(cg_peer_osd STATIC peers/bench_osd.cpp)
  target_include_directories(cg_peer_osd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/peers PRIVATE ${CG_OSD_INCLUDE_DIR})
  target_link_libraries(cg_peer_osd PUBLIC cg PRIVATE ${CG_OSD_LIBRARY})
  target_compile_definitions(cg_peer_osd PUBLIC CG_HAVE_OSD=1)
else()
  message(STATUS "cg bench: OpenSubdiv NOT found (apt-get install libosd-dev)")
endif()
foreach(t cg_peer_tinyobj cg_peer_osd)
  if(TARGET ${t})
    set_target_properties(${t} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  endif()
endforeach()

# I/O benchmark.
find_package(assimp CONFIG QUIET)
add_executable(bench_io bench_io.c)
target_link_libraries(bench_io PRIVATE cg)
if(TARGET assimp::assimp)
  message(STATUS "cg bench: assimp found")
  target_link_libraries(bench_io PRIVATE assimp::assimp)
  target_compile_definitions(bench_io PRIVATE CG_HAVE_ASSIMP=1)
else()
  message(STATUS "cg bench: assimp NOT found (apt-get install libassimp-dev)")
endif()
if(TARGET cg_peer_tinyobj)
  target_link_libraries(bench_io PRIVATE cg_peer_tinyobj)
endif()
# A smoke run on a small mesh keeps the benchmark building and working;
# it asserts nothing about speed.
add_test(NAME bench.bench_io_smoke COMMAND bench_io -n 1 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj)
set_tests_properties(bench.bench_io_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)

# Rasterizer benchmark against Mesa llvmpipe through OSMesa (libosmesa6-dev).
add_executable(bench_render bench_render.c)
target_link_libraries(bench_render PRIVATE cg)
find_library(CG_OSMESA_LIB OSMesa)
find_path(CG_OSMESA_INCLUDE GL/osmesa.h)
if(CG_OSMESA_LIB AND CG_OSMESA_INCLUDE)
  target_include_directories(bench_render PRIVATE ${CG_OSMESA_INCLUDE})
  target_link_libraries(bench_render PRIVATE ${CG_OSMESA_LIB})
  target_compile_definitions(bench_render PRIVATE CG_HAVE_OSMESA=1)
else()
  message(STATUS "cg bench: OSMesa NOT found (apt-get install libosmesa6-dev)")
endif()
add_test(NAME bench.bench_render_smoke COMMAND bench_render -n 1 -s 128x128 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj)
set_tests_properties(bench.bench_render_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)

# CGAL repair pipeline harness for bench_repair.sh (tests/oracle/cgal).
if(TARGET cg_oracle_cgal)
  add_executable(cgal_repair cgal_repair_main.c)
  target_link_libraries(cgal_repair PRIVATE cg cg_oracle_cgal)
  add_test(NAME bench.cgal_repair_smoke COMMAND cgal_repair ${CG_SHARED_DATA}/broken/admesh_block_fill-holes-bad.stl
           ${CMAKE_CURRENT_BINARY_DIR}/cgal_repair_smoke.ply)
  set_tests_properties(bench.cgal_repair_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)
else()
  message(STATUS "cg bench: no CGAL bridge (cg_oracle_cgal): cgal_repair not built")
endif()

# Simplification benchmark: cg_simplify vs meshoptimizer and OpenMesh's Decimater.
find_path(CG_MESHOPT_INCLUDE_DIR meshoptimizer.h)
find_library(CG_MESHOPT_LIBRARY NAMES meshoptimizer)
add_executable(bench_simplify bench_simplify.c)
target_link_libraries(bench_simplify PRIVATE cg)
if(CG_MESHOPT_INCLUDE_DIR AND CG_MESHOPT_LIBRARY)
  target_include_directories(bench_simplify PRIVATE ${CG_MESHOPT_INCLUDE_DIR})
  target_link_libraries(bench_simplify PRIVATE ${CG_MESHOPT_LIBRARY})
  target_compile_definitions(bench_simplify PRIVATE CG_HAVE_MESHOPT=1)
endif()
if(TARGET cg_openmesh)
  target_link_libraries(bench_simplify PRIVATE cg_openmesh)   # the Decimater (OpenMeshTools)
endif()
add_test(NAME bench.bench_simplify_smoke COMMAND bench_simplify -r 0.1 -s 20000 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj)
set_tests_properties(bench.bench_simplify_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)

# Subdivision and strip benchmarks (issue 5): cg vs OpenMesh's subdividers
# (tests/oracle's cg_openmesh) and vs meshoptimizer's stripify / vertex cache.
find_library(CG_MESHOPT_LIBRARY NAMES meshoptimizer)
find_path(CG_MESHOPT_INCLUDE_DIR meshoptimizer.h)
if(CG_MESHOPT_LIBRARY AND CG_MESHOPT_INCLUDE_DIR)
  add_executable(bench_strip bench_strip.c)
  target_include_directories(bench_strip PRIVATE ${CG_MESHOPT_INCLUDE_DIR})
  target_link_libraries(bench_strip PRIVATE cg ${CG_MESHOPT_LIBRARY} stdc++)
  add_test(NAME bench.bench_strip_smoke COMMAND bench_strip -n 1 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj)
  set_tests_properties(bench.bench_strip_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)
else()
  message(STATUS "cg bench: meshoptimizer NOT found (apt-get install libmeshoptimizer-dev): bench_strip skipped")
endif()
if(TARGET cg_openmesh)
  add_executable(bench_subdiv bench_subdiv.c)
  target_link_libraries(bench_subdiv PRIVATE cg cg_openmesh)
  if(TARGET cg_peer_osd)
    target_link_libraries(bench_subdiv PRIVATE cg_peer_osd)
  endif()
  # -k: report the times, do not judge them (shared machine)
  add_test(NAME bench.bench_subdiv_smoke COMMAND bench_subdiv -k -n 1 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj loop 1
           ${CG_SHARED_DATA}/scans/spot_control_mesh.obj cc 2)
  set_tests_properties(bench.bench_subdiv_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)
endif()

# Contouring benchmark: cg_volume_contour on a sphere's band and dense
# fields (bench_contour.c); its OpenVDB peer is vdb_peer tomesh.
add_executable(bench_contour bench_contour.c)
target_link_libraries(bench_contour PRIVATE cg)

# Volume benchmark peers (issue 14; tests/bench/volume.sh): vdb_peer, a
# standalone OpenVDB driver (meshToLevelSet, volumeToMesh, sampling, field
# comparison, the dense analytic grid), and peers/vtk_flying_edges.py (VTK's
# Flying Edges through python3-vtk9, run from the source tree, nothing to
# build).  OpenVDB is found as bridge/CMakeLists.txt does (header + library,
# not Debian's FindOpenVDB.cmake, which wants Boost iostreams); its headers
# also need TBB and, built with OPENVDB_USE_IMATH_HALF as Debian's is, Imath.
find_path(CG_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(CG_OPENVDB_LIBRARY NAMES openvdb)
find_library(CG_IMATH_LIBRARY NAMES Imath-3_1 Imath)
find_package(TBB CONFIG QUIET)
if(CG_OPENVDB_INCLUDE_DIR AND CG_OPENVDB_LIBRARY AND TARGET TBB::tbb)
  message(STATUS "cg bench: OpenVDB found (vdb_peer)")
  add_executable(vdb_peer peers/vdb_peer.cpp)
  set_target_properties(vdb_peer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_include_directories(vdb_peer PRIVATE ${CG_OPENVDB_INCLUDE_DIR})
  target_link_libraries(vdb_peer PRIVATE ${CG_OPENVDB_LIBRARY} TBB::tbb Threads::Threads)
  if(CG_IMATH_LIBRARY)
    target_link_libraries(vdb_peer PRIVATE ${CG_IMATH_LIBRARY})
  endif()
  add_test(NAME bench.vdb_peer_smoke COMMAND vdb_peer tolevelset ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj 32)
  set_tests_properties(bench.vdb_peer_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)
else()
  message(STATUS "cg bench: OpenVDB NOT found (apt-get install libopenvdb-dev): vdb_peer not built")
endif()

# Mesh-boolean benchmark peers (tests/bench/csg.sh): cgal_corefine, CGAL's
# corefine_and_compute_union/_intersection/_difference on Surface_mesh
# (Epick, or Epeck with --exact), and csg_check, CGAL's verdict on a result
# (closed, does_self_intersect, is_outward_oriented, does_bound_a_volume).
# Standalone programs on CGAL alone (libcgal-dev, header-only; GMP/MPFR come
# with CGAL::CGAL), nothing from lib/; the manifold peer is a node script
# (peers/manifold_csg.mjs, npm package manifold-3d), nothing to build.
# Built by the bench build only; csg.sh is run on demand, not by ctest.
find_package(CGAL CONFIG QUIET)
if(CGAL_FOUND AND TARGET CGAL::CGAL)
  message(STATUS "cg bench: CGAL found (cgal_corefine, csg_check)")
  add_executable(cgal_corefine peers/cgal_corefine.cpp)
  add_executable(csg_check peers/csg_check.cpp)
  if(CG_CGAL_MODULES_DIR)
    list(APPEND CMAKE_MODULE_PATH ${CG_CGAL_MODULES_DIR})
  elseif(CGAL_MODULES_DIR)
    list(APPEND CMAKE_MODULE_PATH ${CGAL_MODULES_DIR})
  endif()
  include(CGAL_TBB_support OPTIONAL)
  foreach(t cgal_corefine csg_check)
    set_target_properties(${t} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
    target_link_libraries(${t} PRIVATE CGAL::CGAL)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${t} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endforeach()
  # the checker's self-intersection test on both cores (corefinement is
  # sequential in CGAL 5.5 whatever is linked, so the peer stays without TBB)
  if(TARGET CGAL::TBB_support)
    target_link_libraries(csg_check PRIVATE CGAL::TBB_support)
  endif()
else()
  message(STATUS "cg bench: CGAL NOT found (apt-get install libcgal-dev): cgal_corefine, csg_check not built")
endif()
