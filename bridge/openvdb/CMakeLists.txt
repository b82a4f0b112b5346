# bridge/openvdb - OpenVDB (libopenvdb-dev).  Target cg_openvdb: reading and
# writing .vdb volumes (cg_openvdb.h), which cli.c hands to
# cg_volume_io.h's readers and writers as cg_volume_read_options.vdb_read /
# cg_volume_write_options.vdb_write.  Linked by every command through cg_cli
# (cg_bridge).
#
# Loaded lazily: linking libopenvdb.so costs every process ~70 ms at start-up
# (binding OpenVDB's C++ dependencies), so the C++ (cg_openvdb.cpp) is the
# module libcg_openvdb.so (target cg_openvdb_module, MODULE, hidden
# visibility, exporting only the two functions of cg_openvdb.h), built into
# the top of the build tree beside the commands and installed into
# libdir/cg.  cg_openvdb itself is static C (cg_openvdb_load.c): the two
# functions as trampolines that dlopen the module on first use; where it is
# looked for is in that file ($CG_BRIDGE_DIR, the executable's directory and
# its ../lib/cg, libdir/cg, this build tree).
#
# Debian ships only FindOpenVDB.cmake, which find_package()s Boost iostreams
# as REQUIRED although libopenvdb-dev does not depend on it, so a missing
# libboost-iostreams-dev would abort the whole configure.  Find the header
# and library directly instead, with TBB (a hard dependency of its headers)
# and Imath (Debian builds it with OPENVDB_USE_IMATH_HALF), and make our own
# imported target cg::openvdb (GLOBAL: tests may link it too).
find_path(CG_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(CG_OPENVDB_LIBRARY NAMES openvdb)
find_library(CG_IMATH_LIBRARY NAMES Imath-3_1 Imath)
find_package(TBB CONFIG QUIET)
set(CG_HAVE_OPENVDB 0)
if(CG_OPENVDB_INCLUDE_DIR AND CG_OPENVDB_LIBRARY AND TARGET TBB::tbb)
  set(CG_HAVE_OPENVDB 1)
  if(NOT TARGET cg::openvdb)
    add_library(cg::openvdb UNKNOWN IMPORTED GLOBAL)
    set(deps TBB::tbb Threads::Threads)
    if(CG_IMATH_LIBRARY)
      list(APPEND deps ${CG_IMATH_LIBRARY})
    endif()
    set_target_properties(cg::openvdb PROPERTIES
      IMPORTED_LOCATION "${CG_OPENVDB_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CG_OPENVDB_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${deps}")
  endif()
endif()
cg_bridge_note(OpenVDB CG_HAVE_OPENVDB)
if(NOT CG_HAVE_OPENVDB)
  message(STATUS "cg bridge: cg_openvdb not built (apt-get install libopenvdb-dev): .vdb refused")
  return()
endif()

# the module: OpenVDB and the C++, with its own (hidden) copy of what it
# uses of libcg
add_library(cg_openvdb_module MODULE cg_openvdb.cpp)
cg_bridge_module(cg_openvdb_module cg_openvdb ${CMAKE_CURRENT_SOURCE_DIR}/cg_openvdb.map)
target_link_libraries(cg_openvdb_module PRIVATE cg::openvdb)

# what callers link: the trampolines (C), CG_HAVE_OPENVDB PUBLIC
add_library(cg_openvdb STATIC cg_openvdb_load.c)
target_include_directories(cg_openvdb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(cg_openvdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cg_openvdb PUBLIC cg PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_definitions(cg_openvdb PUBLIC CG_HAVE_OPENVDB=1
  PRIVATE CG_OPENVDB_MODULE="$<TARGET_FILE_NAME:cg_openvdb_module>" ${CG_BRIDGE_MODULE_DIRS})
add_dependencies(cg_openvdb cg_openvdb_module)
