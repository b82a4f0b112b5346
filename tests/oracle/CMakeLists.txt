# tests/oracle - C++ that tests and benchmarks link and no command does:
# independent implementations that cg's results are checked against.
#
#   openmesh/  target cg_openmesh      OpenMesh's readers and half-edge
#              counts (tests/bridge/test_openmesh_oracle.c), its Decimater
#              (tests/bench/bench_simplify.c) and subdividers
#              (test_subdiv_oracle.c, bench_subdiv.c); CG_HAVE_OPENMESH.
#              No command uses OpenMesh, so it is no bridge/ of its own.
#   cgal/      target cg_oracle_cgal   the reference repair pipeline written
#              with CGAL (test_cgal.c, tests/bench's cgal_repair), on the
#              CGAL bridge's internals; only when cg_cgal exists.
#
# Added by tests/CMakeLists.txt when CG_BRIDGES is on; a missing library
# leaves its target out, and the tests that need it are reported skipped.

# OpenMesh (libopenmesh-dev): config package, targets OpenMeshCore/OpenMeshTools.
find_package(OpenMesh CONFIG QUIET)
if(OpenMesh_FOUND AND TARGET OpenMeshCore)
  set(CG_HAVE_OPENMESH 1)
else()
  set(CG_HAVE_OPENMESH 0)
endif()
cg_bridge_note(OpenMesh CG_HAVE_OPENMESH)
if(CG_HAVE_OPENMESH)
  add_library(cg_openmesh STATIC openmesh/cg_openmesh.cpp openmesh/cg_openmesh_decimate.cpp
                                 openmesh/cg_openmesh_subdivide.cpp)
  target_include_directories(cg_openmesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/openmesh)
  set_target_properties(cg_openmesh PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  # OpenMesh's VectorT leaves its members uninitialised by design, which GCC
  # reports (-Wmaybe-uninitialized) from code inlined out of OpenMesh headers.
  # Silence only that one; our own code stays -Wall -Wextra clean.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(cg_openmesh PRIVATE -Wno-maybe-uninitialized)
  endif()
  target_link_libraries(cg_openmesh PUBLIC cg PRIVATE OpenMeshCore)
  if(TARGET OpenMeshTools)   # the Decimater
    target_link_libraries(cg_openmesh PRIVATE OpenMeshTools)
  endif()
  target_compile_definitions(cg_openmesh PUBLIC CG_HAVE_OPENMESH=1)
else()
  message(STATUS "cg oracle: OpenMesh NOT found (apt-get install libopenmesh-dev): its oracle tests are skipped")
endif()

if(TARGET cg_cgal)
  add_library(cg_oracle_cgal STATIC cgal/cgal_repair_pipeline.cpp)
  target_include_directories(cg_oracle_cgal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cgal)
  set_target_properties(cg_oracle_cgal PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_link_libraries(cg_oracle_cgal PUBLIC cg cg_cgal)
  cg_cgal_use(cg_oracle_cgal)
endif()
