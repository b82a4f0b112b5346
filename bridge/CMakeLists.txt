# bridge/ - the only C++ in the tree.  Each bridge wraps one C++ library
# behind a plain extern "C" header (cg_<lib>.h): no C++ type or exception
# crosses the boundary; failures come back as cg_result + cg_error.
#
# Every library is looked for here, from the Debian packages, whether or not
# a bridge uses it yet, so that a later bridge only adds its .cpp and one
# target_link_libraries line.  Only libraries a bridge uses are linked.

set(CG_BRIDGE_FOUND)
set(CG_BRIDGE_MISSING)
macro(cg_bridge_note name found)
  if(${found})
    list(APPEND CG_BRIDGE_FOUND ${name})
    message(STATUS "cg bridge: ${name} found")
  else()
    list(APPEND CG_BRIDGE_MISSING ${name})
    message(STATUS "cg bridge: ${name} NOT found")
  endif()
endmacro()

# OpenMesh (libopenmesh-dev): config package, targets OpenMeshCore/OpenMeshTools.
find_package(OpenMesh CONFIG QUIET)
if(OpenMesh_FOUND AND TARGET OpenMeshCore)
  set(CG_HAVE_OPENMESH 1)
else()
  set(CG_HAVE_OPENMESH 0)
endif()
cg_bridge_note(OpenMesh CG_HAVE_OPENMESH)

# CGAL (libcgal-dev): header-only since 5.0; config package, target CGAL::CGAL.
find_package(CGAL CONFIG QUIET)
if(CGAL_FOUND AND TARGET CGAL::CGAL)
  set(CG_HAVE_CGAL 1)
else()
  set(CG_HAVE_CGAL 0)
endif()
cg_bridge_note(CGAL CG_HAVE_CGAL)

# OpenVDB (libopenvdb-dev): Debian ships only FindOpenVDB.cmake, which
# find_package()s Boost iostreams as REQUIRED although libopenvdb-dev does not
# depend on it, so a missing libboost-iostreams-dev would abort the whole
# configure.  Find the header and library directly instead, with TBB (a hard
# dependency of its headers) and Blosc, and make our own imported target.
find_path(CG_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(CG_OPENVDB_LIBRARY NAMES openvdb)
find_package(TBB CONFIG QUIET)
set(CG_HAVE_OPENVDB 0)
if(CG_OPENVDB_INCLUDE_DIR AND CG_OPENVDB_LIBRARY AND TARGET TBB::tbb)
  set(CG_HAVE_OPENVDB 1)
  if(NOT TARGET cg::openvdb)
    add_library(cg::openvdb UNKNOWN IMPORTED)
    set_target_properties(cg::openvdb PROPERTIES
      IMPORTED_LOCATION "${CG_OPENVDB_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CG_OPENVDB_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "TBB::tbb;Threads::Threads")
  endif()
endif()
cg_bridge_note(OpenVDB CG_HAVE_OPENVDB)

# TetGen (libtet1.5-dev): no cmake package; tetgen.h + libtet.  Debian builds
# it with TETLIBRARY, which tetgen.h needs defined to declare the library API.
find_path(CG_TETGEN_INCLUDE_DIR tetgen.h)
find_library(CG_TETGEN_LIBRARY NAMES tet tetgen)
if(CG_TETGEN_INCLUDE_DIR AND CG_TETGEN_LIBRARY)
  set(CG_HAVE_TETGEN 1)
  if(NOT TARGET cg::tetgen)
    add_library(cg::tetgen UNKNOWN IMPORTED)
    set_target_properties(cg::tetgen PROPERTIES
      IMPORTED_LOCATION "${CG_TETGEN_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CG_TETGEN_INCLUDE_DIR}"
      INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
  endif()
else()
  set(CG_HAVE_TETGEN 0)
endif()
cg_bridge_note(TetGen CG_HAVE_TETGEN)

# Draco (libdraco-dev): config package 'draco', target draco::draco.
find_package(draco CONFIG QUIET)
if(draco_FOUND AND TARGET draco::draco)
  set(CG_HAVE_DRACO 1)
else()
  set(CG_HAVE_DRACO 0)
endif()
cg_bridge_note(Draco CG_HAVE_DRACO)

message(STATUS "cg bridge: found [${CG_BRIDGE_FOUND}], missing [${CG_BRIDGE_MISSING}]")

# ---- the bridge library ------------------------------------------------------
# OpenMesh is the first bridge and the one the tests rely on: without it there
# is no cg_bridge target and the bridge tests are simply not built.
if(NOT CG_HAVE_OPENMESH)
  message(WARNING "cg bridge: OpenMesh not found (apt-get install libopenmesh-dev); cg_bridge not built")
  return()
endif()

set(CG_BRIDGE_SOURCES cg_openmesh.cpp)
list(APPEND CG_BRIDGE_SOURCES cg_openmesh_decimate.cpp)
list(APPEND CG_BRIDGE_SOURCES cg_openmesh_subdivide.cpp) # cg_subdiv oracle (tests/bridge/test_subdiv_oracle.c)
if(CG_BENCH)
  # Peer readers for tests/bench (tinyobjloader is C++); only in bench builds.
  find_package(tinyobjloader CONFIG QUIET)
  if(tinyobjloader_FOUND AND TARGET tinyobjloader::tinyobjloader)
    list(APPEND CG_BRIDGE_SOURCES bench_peers.cpp)
    set(CG_HAVE_TINYOBJ 1)
  else()
    set(CG_HAVE_TINYOBJ 0)
  endif()
  cg_bridge_note(tinyobjloader CG_HAVE_TINYOBJ)
  # OpenSubdiv (libosd-dev), speed peer of tests/bench/bench_subdiv.c.
  find_path(CG_OSD_INCLUDE_DIR opensubdiv/far/topologyRefinerFactory.h)
  find_library(CG_OSD_LIBRARY NAMES osdCPU)
  if(CG_OSD_INCLUDE_DIR AND CG_OSD_LIBRARY)
    list(APPEND CG_BRIDGE_SOURCES bench_osd.cpp)
    set(CG_HAVE_OSD 1)
  else()
    set(CG_HAVE_OSD 0)
  endif()
  cg_bridge_note(OpenSubdiv CG_HAVE_OSD)
endif()

add_library(cg_bridge STATIC ${CG_BRIDGE_SOURCES})
target_include_directories(cg_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(cg_bridge PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                      CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
# OpenMesh's VectorT leaves its members uninitialised by design, which GCC
# reports (-Wmaybe-uninitialized) from code inlined out of OpenMesh headers.
# Silence only that one; our own code stays -Wall -Wextra clean.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(cg_bridge PRIVATE -Wno-maybe-uninitialized)
endif()
target_link_libraries(cg_bridge PUBLIC cg PRIVATE OpenMeshCore)
target_compile_definitions(cg_bridge PUBLIC CG_HAVE_OPENMESH=1)
# Later bridges only add their file: each is compiled and linked when it
# exists and its library was found.  A bridge whose library is missing is
# left out (its header's functions then do not exist: callers check
# CG_HAVE_<LIB>, which is defined PUBLIC for each bridge built).
foreach(spec "cg_cgal.cpp;CG_HAVE_CGAL;CGAL::CGAL"
             "cg_openvdb.cpp;CG_HAVE_OPENVDB;cg::openvdb"
             "cg_tetgen.cpp;CG_HAVE_TETGEN;cg::tetgen"
             "cg_draco.cpp;CG_HAVE_DRACO;draco::draco")
  list(GET spec 0 src)
  list(GET spec 1 flag)
  list(GET spec 2 lib)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    if(${flag})
      target_sources(cg_bridge PRIVATE ${src})
      target_link_libraries(cg_bridge PRIVATE ${lib})
      target_compile_definitions(cg_bridge PUBLIC ${flag}=1)
      message(STATUS "cg bridge: building ${src}")
    else()
      message(STATUS "cg bridge: ${src} skipped (library not found)")
    endif()
  endif()
endforeach()

if(CG_BENCH AND CG_HAVE_TINYOBJ)
  target_link_libraries(cg_bridge PRIVATE tinyobjloader::tinyobjloader)
  target_compile_definitions(cg_bridge PUBLIC CG_HAVE_TINYOBJ=1)
endif()
if(CG_BENCH AND CG_HAVE_OSD)
  target_include_directories(cg_bridge PRIVATE ${CG_OSD_INCLUDE_DIR})
  target_link_libraries(cg_bridge PRIVATE ${CG_OSD_LIBRARY})
  target_compile_definitions(cg_bridge PUBLIC CG_HAVE_OSD=1)
endif()
# CGAL bridge (cg_cgal.cpp, added by the loop above): PMP needs Eigen for
# hole fairing and the self-intersection removal; TBB, when found,
# parallelises the detection.  CGAL::CGAL brings GMP and MPFR.
if(CG_HAVE_CGAL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cg_cgal.cpp)
  find_package(Eigen3 3.1.0 QUIET)
  include(CGAL_Eigen3_support)
  if(TARGET CGAL::Eigen3_support)
    target_link_libraries(cg_bridge PRIVATE CGAL::Eigen3_support)
  else()
    message(WARNING "cg bridge: Eigen3 not found (libeigen3-dev): CGAL hole filling will not build")
  endif()
  include(CGAL_TBB_support)
  if(TARGET CGAL::TBB_support)
    target_link_libraries(cg_bridge PRIVATE CGAL::TBB_support)
  endif()
  target_compile_definitions(cg_bridge PUBLIC CG_HAVE_CGAL_BRIDGE=1)
endif()
