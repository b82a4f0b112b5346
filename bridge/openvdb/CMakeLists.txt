# bridge/openvdb - OpenVDB (libopenvdb-dev).  Target cg_openvdb: reading and
# writing .vdb volumes (cg_openvdb.h), which cli.c hands to
# cg_volume_io.h's readers and writers as cg_volume_read_options.vdb_read /
# cg_volume_write_options.vdb_write.  Linked by every command through cg_cli
# (cg_bridge).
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

add_library(cg_openvdb STATIC cg_openvdb.cpp)
cg_bridge_library(cg_openvdb)
target_link_libraries(cg_openvdb PRIVATE cg::openvdb)
target_compile_definitions(cg_openvdb PUBLIC CG_HAVE_OPENVDB=1)
