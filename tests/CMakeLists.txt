# Unit tests (C, one file per module: tests/unit/test_*.c) and command tests
# (tests/cmd/*.sh, run against the built binaries and ../shared/data).
#
# Every test here exits 77 when it was skipped (corpus, bridge or libpng
# absent: tests/unit/test.h SKIP, tests/cmd/common.bash skip); the
# SKIP_RETURN_CODE property set at the end makes ctest report those as
# skipped, not passed.  CG_REQUIRE_DATA=1 / CG_REQUIRE_BRIDGES=1 in the
# environment (CI: scripts/test.sh) turn a missing corpus / bridge into a
# failure; they are passed through to the tests by ctest's environment.
set(CG_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "the shared mesh corpus")
set(CG_TEST_ENV "CG_DATA=${CG_SHARED_DATA}" "CG_LOCAL_DATA=${PROJECT_SOURCE_DIR}/data"
                "CG_BIN=${PROJECT_BINARY_DIR}" "CG_SRC=${PROJECT_SOURCE_DIR}")

file(GLOB CG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src ${CG_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_link_libraries(${name} PRIVATE cg)
  add_test(NAME unit.${name} COMMAND ${name})
  set_tests_properties(unit.${name} PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 600)
endforeach()

# A stand-in test that is skipped (or fails under CG_REQUIRE_BRIDGES=1) in
# place of tests that could not be built here.
macro(cg_missing_test name why)
  add_test(NAME ${name} COMMAND sh -c "echo '${why}'; case \"\${CG_REQUIRE_BRIDGES:-0}\" in 0|'') exit 77;; *) echo 'CG_REQUIRE_BRIDGES=1: a missing bridge is an error'; exit 1;; esac")
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${CG_TEST_ENV}")
endmacro()

# Bridge tests (tests/bridge/test_*.c), each linked with the bridge and
# oracle targets it needs (bridge/, tests/oracle/); one whose targets were
# not built here (CG_BRIDGES=OFF, a library absent) is a skipped stand-in.
if(CG_BRIDGES)
  add_subdirectory(oracle)
endif()
set(CG_BRIDGE_TEST_NEEDS_test_cgal cg_cgal cg_oracle_cgal)
set(CG_BRIDGE_TEST_NEEDS_test_draco cg_draco)
set(CG_BRIDGE_TEST_NEEDS_test_contour_cgal cg_cgal)
set(CG_BRIDGE_TEST_NEEDS_test_csg cg_cgal)
set(CG_BRIDGE_TEST_NEEDS_test_openvdb cg_openvdb)
set(CG_BRIDGE_TEST_NEEDS_test_tetgen cg_tetgen)
set(CG_BRIDGE_TEST_NEEDS_test_openmesh_oracle cg_openmesh)
set(CG_BRIDGE_TEST_NEEDS_test_subdiv_oracle cg_openmesh)
file(GLOB CG_BRIDGE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bridge/test_*.c)
foreach(src ${CG_BRIDGE_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(needs ${CG_BRIDGE_TEST_NEEDS_${name}})
  if(NOT needs)
    message(FATAL_ERROR "tests/bridge/${name}.c: name the targets it needs (CG_BRIDGE_TEST_NEEDS_${name}) in tests/CMakeLists.txt")
  endif()
  set(missing)
  foreach(t ${needs})
    if(NOT TARGET ${t})
      list(APPEND missing ${t})
    endif()
  endforeach()
  if(missing)
    list(JOIN missing " " missing)
    cg_missing_test(bridge.${name} "${name}: ${missing} not built (CG_BRIDGES=OFF or library absent): skipped")
  else()
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
    target_link_libraries(${name} PRIVATE cg ${needs})
    add_test(NAME bridge.${name} COMMAND ${name})
    set_tests_properties(bridge.${name} PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 600)
  endif()
endforeach()

# An independent reference for the rasterizer: the same scenes drawn by
# Mesa's llvmpipe through OSMesa (libosmesa6-dev), compared on coverage and
# depth (tests/ref/test_render_ref.c).
find_library(CG_OSMESA_LIB OSMesa)
find_path(CG_OSMESA_INCLUDE GL/osmesa.h)
if(CG_OSMESA_LIB AND CG_OSMESA_INCLUDE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ref/test_render_ref.c)
  add_executable(test_render_ref ref/test_render_ref.c)
  target_include_directories(test_render_ref PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit ${CG_OSMESA_INCLUDE})
  target_link_libraries(test_render_ref PRIVATE cg ${CG_OSMESA_LIB})
  add_test(NAME ref.test_render_ref COMMAND test_render_ref)
  set_tests_properties(ref.test_render_ref PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 600)
else()
  cg_missing_test(ref.test_render_ref "OSMesa not found (apt-get install libosmesa6-dev): llvmpipe reference skipped")
endif()

file(GLOB CG_CMD_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd/*.sh)
foreach(script ${CG_CMD_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cmd.${name} COMMAND bash ${script})
  set_tests_properties(cmd.${name} PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 900)
endforeach()

# exit 77 = skipped, for every test registered in this directory
get_property(CG_ALL_TESTS DIRECTORY PROPERTY TESTS)
if(CG_ALL_TESTS)
  set_tests_properties(${CG_ALL_TESTS} PROPERTIES SKIP_RETURN_CODE 77)
endif()

if(CG_FUZZ)
  add_subdirectory(fuzz)
endif()
if(CG_BENCH)
  add_subdirectory(bench)
endif()
