# I/O benchmark against peer libraries (CG_BENCH=ON); see README.md.
find_package(assimp CONFIG QUIET)
add_executable(bench_io bench_io.c)
target_link_libraries(bench_io PRIVATE cg)
if(TARGET assimp::assimp)
  message(STATUS "cg bench: assimp found")
  target_link_libraries(bench_io PRIVATE assimp::assimp)
  target_compile_definitions(bench_io PRIVATE CG_HAVE_ASSIMP=1)
else()
  message(STATUS "cg bench: assimp NOT found (apt-get install libassimp-dev)")
endif()
if(TARGET cg_bridge)
  # tinyobjloader and other C++ peers live in bridge/bench_peers.cpp
  target_link_libraries(bench_io PRIVATE cg_bridge)
else()
  message(STATUS "cg bench: no cg_bridge (CG_BRIDGES=OFF): C++ peers skipped")
endif()
# A smoke run on a small mesh keeps the benchmark building and working;
# it asserts nothing about speed.
add_test(NAME bench.bench_io_smoke COMMAND bench_io -n 1 ${CG_SHARED_DATA}/scans/bunny_npm_lowres.obj)
set_tests_properties(bench.bench_io_smoke PROPERTIES ENVIRONMENT "${CG_TEST_ENV}" TIMEOUT 300)
