# bridge/tetgen - TetGen 1.5 (libtet1.5-dev).  Target cg_tetgen: constrained
# Delaunay and quality tetrahedral meshes of a closed triangle surface
# (cg_tetgen.h), used by cg-tetra.
#
# TetGen has no cmake package: tetgen.h + libtet.  Debian builds the library
# with TETLIBRARY (terminatetetgen throws instead of calling exit), and
# tetgen.h needs the same definition to declare the library API.
find_path(CG_TETGEN_INCLUDE_DIR tetgen.h)
find_library(CG_TETGEN_LIBRARY NAMES tet tetgen)
set(CG_HAVE_TETGEN 0)
if(CG_TETGEN_INCLUDE_DIR AND CG_TETGEN_LIBRARY)
  set(CG_HAVE_TETGEN 1)
  if(NOT TARGET cg::tetgen)
    add_library(cg::tetgen UNKNOWN IMPORTED GLOBAL)
    set_target_properties(cg::tetgen PROPERTIES
      IMPORTED_LOCATION "${CG_TETGEN_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CG_TETGEN_INCLUDE_DIR}"
      INTERFACE_COMPILE_DEFINITIONS "TETLIBRARY")
  endif()
endif()
cg_bridge_note(TetGen CG_HAVE_TETGEN)
if(NOT CG_HAVE_TETGEN)
  message(STATUS "cg bridge: cg_tetgen not built (apt-get install libtet1.5-dev): cg-tetra refuses to run")
  return()
endif()

add_library(cg_tetgen STATIC cg_tetgen.cpp)
cg_bridge_library(cg_tetgen)
target_link_libraries(cg_tetgen PRIVATE cg::tetgen)
target_compile_definitions(cg_tetgen PUBLIC CG_HAVE_TETGEN=1)
