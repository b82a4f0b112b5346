# bridge/ - the C++ the commands ship with.  One folder and one static
# library per wrapped library, each behind plain extern "C" headers (no C++
# type or exception crosses them; failures come back as cg_result +
# cg_error):
#
#   cgal/   target cg_cgal   defines CG_HAVE_CGAL_BRIDGE (and CG_HAVE_CGAL)
#   draco/  target cg_draco  defines CG_HAVE_DRACO
#   openvdb/ target cg_openvdb defines CG_HAVE_OPENVDB
#   tetgen/ target cg_tetgen defines CG_HAVE_TETGEN
#
# Each folder finds its own library and, when it is missing, builds nothing
# and says so: the other bridges do not depend on it.  Each target defines
# its CG_HAVE_ macro PUBLIC, so a caller compiles its bridge code only when
# the bridge exists.  cg_bridge (INTERFACE) is the umbrella the commands link:
# every bridge that was built.
#
# A new bridge is one more folder with its CMakeLists.txt (find its library, return() when
# missing, add_library(cg_<lib> STATIC ...), cg_bridge_library(cg_<lib>),
# its CG_HAVE_<LIB> PUBLIC) and one name in CG_BRIDGE_LIBS below.  Code that
# only tests and benchmarks need (oracles, peers) is not a bridge: it lives
# in tests/oracle/ and tests/bench/peers/ (OpenMesh, used by no command, is
# all there).

# cg_bridge_note(NAME FOUND): one line per library looked for, and the
# summary at the end of this file (global properties, so that subfolders and
# tests/oracle add to it).
macro(cg_bridge_note name found)
  if(${found})
    set_property(GLOBAL APPEND PROPERTY CG_BRIDGE_FOUND ${name})
    message(STATUS "cg bridge: ${name} found")
  else()
    set_property(GLOBAL APPEND PROPERTY CG_BRIDGE_MISSING ${name})
    message(STATUS "cg bridge: ${name} NOT found")
  endif()
endmacro()

# What every bridge (and tests/oracle's C++) shares: C++17, PIC, its own
# folder as a PUBLIC include directory, the C core PUBLIC.
function(cg_bridge_library target)
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(${target} PUBLIC cg)
endfunction()

set(CG_BRIDGE_LIBS cgal draco openvdb tetgen)
foreach(lib ${CG_BRIDGE_LIBS})
  add_subdirectory(${lib})
endforeach()

get_property(found GLOBAL PROPERTY CG_BRIDGE_FOUND)
get_property(missing GLOBAL PROPERTY CG_BRIDGE_MISSING)
message(STATUS "cg bridge: found [${found}], missing [${missing}]")

# ---- the umbrella -----------------------------------------------------------
add_library(cg_bridge INTERFACE)
set(CG_BRIDGE_TARGETS)
foreach(lib ${CG_BRIDGE_LIBS})
  if(TARGET cg_${lib})
    target_link_libraries(cg_bridge INTERFACE cg_${lib})
    list(APPEND CG_BRIDGE_TARGETS cg_${lib})
  endif()
endforeach()
message(STATUS "cg bridge: built [${CG_BRIDGE_TARGETS}]")
