# bridge/ - the C++ the commands ship with.  One folder and one static
# library per wrapped library, each behind plain extern "C" headers (no C++
# type or exception crosses them; failures come back as cg_result +
# cg_error):
#
#   cgal/   target cg_cgal   defines CG_HAVE_CGAL_BRIDGE (and CG_HAVE_CGAL)
#   draco/  target cg_draco  defines CG_HAVE_DRACO
#   openvdb/ target cg_openvdb defines CG_HAVE_OPENVDB (OpenVDB itself is in
#            the module libcg_openvdb.so, loaded on first use)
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
# its CG_HAVE_<LIB> PUBLIC) and one name in CG_BRIDGE_LIBS below; when merely
# linking the library slows every command's start (time an empty main linked
# with it), its C++ becomes a module loaded on first use, as openvdb/ does
# (cg_bridge_module() below).  Code that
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

# cg_bridge_module(TARGET NAME MAP): a bridge loaded on demand (dlopen), for
# a library whose mere linking costs every command start-up time (OpenVDB:
# ~70 ms; Draco ~1.5 ms, GMP/MPFR under 1 ms, TetGen ~0.2 ms and in
# cg-tetra alone: they stay linked).
# TARGET is a MODULE named libNAME.so, built into the top of the build tree
# (beside the commands), compiled with hidden visibility and linked with the
# version script MAP (the extern "C" functions alone are exported; the copy
# of libcg it links stays inside); the top-level CMakeLists.txt makes every
# command depend on it and installs it into libdir/cg.  Its loader (the
# static target callers link) compiles with CG_BRIDGE_MODULE_DIRS, the
# places to look besides $CG_BRIDGE_DIR and the executable's directory:
# CG_BRIDGE_REL_DIR (bindir to libdir/cg, relative, so an installed tree
# moved elsewhere still finds its own), CG_BRIDGE_INSTALL_DIR and
# CG_BRIDGE_BUILD_DIR.
file(RELATIVE_PATH CG_BRIDGE_REL_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/cg)
set(CG_BRIDGE_MODULE_DIRS "CG_BRIDGE_REL_DIR=\"${CG_BRIDGE_REL_DIR}\""
                          "CG_BRIDGE_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/cg\""
                          "CG_BRIDGE_BUILD_DIR=\"${PROJECT_BINARY_DIR}\"")
function(cg_bridge_module target name map)
  cg_bridge_library(${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${name} PREFIX lib
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                        C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        INSTALL_RPATH "$ORIGIN/.." LINK_DEPENDS ${map})
  target_link_options(${target} PRIVATE -Wl,--version-script=${map})
  if(NOT CG_SANITIZE) # a sanitizer's runtime may be the executable's (clang's static one)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  set_property(GLOBAL APPEND PROPERTY CG_BRIDGE_MODULES ${target})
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
