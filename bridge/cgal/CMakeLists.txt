# bridge/cgal - CGAL (libcgal-dev, header-only since 5.0; config package,
# target CGAL::CGAL, which brings GMP and MPFR).  Target cg_cgal:
#   cg_cgal.cpp        the thin PMP calls: self-intersections, their removal,
#                      hole filling, union by corefinement; the conversions
#   winding_union.cpp  our own union by winding numbers on CGAL's exact kernel
#   cg_cgal.h          the C API (CG_HAVE_CGAL_BRIDGE); cg_cgal_internal.h
#                      the C++ the two files (and tests/oracle/cgal) share
# Linked by cg-check (--self-intersections) and cg-repair through cg_bridge.

# CGAL for a target: PMP needs Eigen for hole fairing and the
# self-intersection removal; TBB, when found, parallelises the detection.
# Also called by tests/oracle/cgal, so that code built on the bridge's
# internals sees CGAL the same way.
# (CGAL's config adds its module folder to CMAKE_MODULE_PATH only the first
# time it is found, so the folder is kept in CG_CGAL_MODULES_DIR.)
function(cg_cgal_use target)
  find_package(CGAL CONFIG QUIET)
  list(APPEND CMAKE_MODULE_PATH ${CG_CGAL_MODULES_DIR})
  target_link_libraries(${target} PRIVATE CGAL::CGAL)
  # GCC 12 reports -Wmaybe-uninitialized from code inlined out of CGAL's and
  # Eigen's headers, not ours
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  find_package(Eigen3 3.1.0 QUIET)
  include(CGAL_Eigen3_support)
  if(TARGET CGAL::Eigen3_support)
    target_link_libraries(${target} PRIVATE CGAL::Eigen3_support)
  else()
    message(WARNING "cg bridge: Eigen3 not found (libeigen3-dev): CGAL hole filling will not build")
  endif()
  include(CGAL_TBB_support)
  if(TARGET CGAL::TBB_support)
    target_link_libraries(${target} PRIVATE CGAL::TBB_support)
  endif()
endfunction()

find_package(CGAL CONFIG QUIET)
if(CGAL_FOUND AND TARGET CGAL::CGAL)
  set(CG_CGAL_MODULES_DIR "${CGAL_MODULES_DIR}" CACHE INTERNAL "CGAL's cmake modules")
  set(CG_HAVE_CGAL 1)
else()
  set(CG_HAVE_CGAL 0)
endif()
cg_bridge_note(CGAL CG_HAVE_CGAL)
if(NOT CG_HAVE_CGAL)
  message(STATUS "cg bridge: cg_cgal not built (apt-get install libcgal-dev): no --self-intersections, no CGAL repair steps")
  return()
endif()

add_library(cg_cgal STATIC cg_cgal.cpp winding_union.cpp)
cg_bridge_library(cg_cgal)
cg_cgal_use(cg_cgal)
target_compile_definitions(cg_cgal PUBLIC CG_HAVE_CGAL=1 CG_HAVE_CGAL_BRIDGE=1)
