cmake_minimum_required(VERSION 3.18)
project(cg VERSION 0.1.0 LANGUAGES C CXX)

# C11 for lib/ and commands/, C++17 only in bridge/.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()

option(CG_SANITIZE "build with AddressSanitizer and UBSan" OFF)
option(CG_FUZZ "build libFuzzer harnesses (needs clang)" OFF)
option(CG_BRIDGES "build the C++ bridges (CGAL, OpenMesh, ...)" ON)
option(CG_BENCH "build benchmarks against peer libraries" OFF)

include(GNUInstallDirs)
include(CTest)
add_compile_options(-Wall -Wextra)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(CG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O2)
endif()

find_package(Threads REQUIRED)
find_package(PNG)

# ---- the C core --------------------------------------------------------------
# lib/ is one folder per subsystem (doc/architecture.md has the map); the
# headers have unique cg_ names, are included by name alone and install flat
# under include/cg/.
set(CG_LIB_DIRS core io topo surface render batch volume tet csg gen scene)
set(CG_LIB_SOURCES)
set(CG_LIB_HEADERS)
set(CG_LIB_INCLUDES)
set(CG_LIB_INCLUDE_DIRS) # plain paths, for targets that compile lib/ again (tests/fuzz)
foreach(d ${CG_LIB_DIRS})
  file(GLOB s CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/${d}/*.c)
  file(GLOB h CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/${d}/*.h)
  list(APPEND CG_LIB_SOURCES ${s})
  list(APPEND CG_LIB_HEADERS ${h})
  list(APPEND CG_LIB_INCLUDES $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib/${d}>)
  list(APPEND CG_LIB_INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/lib/${d})
endforeach()
list(FILTER CG_LIB_HEADERS EXCLUDE REGEX "_internal\\.h$")
# The distance kernels are written as fixed-length row loops for the
# vectoriser, which -O2 (GCC 12) only runs at its cheapest cost model.
set_source_files_properties(${PROJECT_SOURCE_DIR}/lib/volume/cg_sdf_mesh.c PROPERTIES COMPILE_OPTIONS "-O3")
add_library(cg ${CG_LIB_SOURCES})
target_include_directories(cg PUBLIC ${CG_LIB_INCLUDES} $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/cg>)
target_link_libraries(cg PUBLIC m Threads::Threads)
if(PNG_FOUND)
  target_link_libraries(cg PUBLIC PNG::PNG)
  target_compile_definitions(cg PUBLIC CG_HAVE_PNG=1)
  if(TARGET ZLIB::ZLIB) # libpng's zlib: gzip NRRD / compressed MetaImage data (cg_scalar_io.c)
    target_compile_definitions(cg PRIVATE CG_HAVE_ZLIB=1)
  endif()
endif()
set_target_properties(cg PROPERTIES PUBLIC_HEADER "${CG_LIB_HEADERS}" POSITION_INDEPENDENT_CODE ON)

# ---- bridges: C++ wrapped behind extern "C" headers --------------------------
if(CG_BRIDGES)
  add_subdirectory(bridge)
endif()

# ---- commands ----------------------------------------------------------------
add_library(cg_cli STATIC commands/cli.c)
target_link_libraries(cg_cli PUBLIC cg)
if(TARGET cg_bridge)
  # every bridge that was built (bridge/CMakeLists.txt: cg_cgal, cg_draco, cg_openvdb
  # -- the last only a loader; OpenVDB comes in with libcg_openvdb.so on first use):
  # cli_read_options hands the Draco decoder to the readers, cg-check and
  # cg-repair call CGAL; each bridge's CG_HAVE_ macro comes with it
  target_link_libraries(cg_cli PUBLIC cg_bridge)
endif()
file(GLOB CG_COMMANDS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/commands/cg-*.c)
set(CG_COMMAND_TARGETS)
foreach(src ${CG_COMMANDS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cg_cli) # and the bridges, through cg_cli
  list(APPEND CG_COMMAND_TARGETS ${name})
endforeach()
# the bridges loaded on first use (bridge/CMakeLists.txt, cg_bridge_module:
# libcg_openvdb.so) are built with the commands, beside them
get_property(CG_BRIDGE_MODULES GLOBAL PROPERTY CG_BRIDGE_MODULES)
if(CG_BRIDGE_MODULES)
  foreach(name ${CG_COMMAND_TARGETS})
    add_dependencies(${name} ${CG_BRIDGE_MODULES})
  endforeach()
endif()

install(TARGETS cg EXPORT cgTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cg)
install(TARGETS ${CG_COMMAND_TARGETS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(CG_BRIDGE_MODULES) # where the commands look for them: libdir/cg (bridge/openvdb/cg_openvdb_load.c)
  install(TARGETS ${CG_BRIDGE_MODULES} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/cg)
endif()
file(GLOB CG_MAN1 ${PROJECT_SOURCE_DIR}/man/*.1)
file(GLOB CG_MAN7 ${PROJECT_SOURCE_DIR}/man/*.7)
install(FILES ${CG_MAN1} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${CG_MAN7} DESTINATION ${CMAKE_INSTALL_MANDIR}/man7)

# ---- tests -------------------------------------------------------------------
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# ---- packaging: find_package(cg) and pkg-config for programs linking the library
# cgConfig.cmake gives the imported target cg::cg (headers under
# include/cg, included by bare name; m, Threads and libpng when built with
# it come along); cg.pc the same for pkg-config.  Both are relocatable:
# `cmake --install build --prefix P` works for any P (tests/cmd/consumer.sh).
include(CMakePackageConfigHelpers)
set(CG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cg)
set(CG_CONFIG_PNG ${PNG_FOUND})
install(EXPORT cgTargets NAMESPACE cg:: DESTINATION ${CG_CMAKE_DIR})
configure_package_config_file(cmake/cgConfig.cmake.in ${PROJECT_BINARY_DIR}/cgConfig.cmake
                              INSTALL_DESTINATION ${CG_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cgConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cgConfig.cmake ${PROJECT_BINARY_DIR}/cgConfigVersion.cmake
        DESTINATION ${CG_CMAKE_DIR})
add_library(cg::cg ALIAS cg) # the same name inside this tree (add_subdirectory users)
if(PNG_FOUND)
  set(CG_PC_CFLAGS " -DCG_HAVE_PNG=1")
  set(CG_PC_REQUIRES "libpng")
else()
  set(CG_PC_CFLAGS "")
  set(CG_PC_REQUIRES "")
endif()
# paths relative to the .pc file's own directory (lib/pkgconfig)
file(RELATIVE_PATH CG_PC_TO_PREFIX /x/${CMAKE_INSTALL_LIBDIR}/pkgconfig /x)
string(REGEX REPLACE "/$" "" CG_PC_TO_PREFIX "${CG_PC_TO_PREFIX}")
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(CG_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(CG_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(CG_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  set(CG_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
configure_file(cg.pc.in ${PROJECT_BINARY_DIR}/cg.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cg.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
