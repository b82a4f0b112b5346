# libFuzzer harnesses (CG_FUZZ=ON with clang):
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang-14 -DCG_FUZZ=ON -DCG_BRIDGES=OFF
# tests/fuzz/run.sh does that, builds seed corpora and runs each harness.
#
# The library is compiled a second time here, instrumented for coverage and
# with ASan/UBSan, so the fuzzers see inside the readers; the normal `cg`
# target is left as it is.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(WARNING "CG_FUZZ needs clang (libFuzzer); C compiler is ${CMAKE_C_COMPILER_ID}: fuzzers not built")
  return()
endif()

set(CG_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                  -fno-omit-frame-pointer -g)
add_library(cg_fuzzlib STATIC ${CG_LIB_SOURCES})
target_include_directories(cg_fuzzlib PUBLIC ${CG_LIB_INCLUDE_DIRS})
target_compile_options(cg_fuzzlib PRIVATE ${CG_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(cg_fuzzlib PUBLIC m Threads::Threads)

# One harness per reader (ply obj stl off glb, gltf: JSON text; cgv: the
# volume stream, its length and CRC made right so the structure is reached;
# scalar: NRRD and MetaImage; tet: the tet mesh readers of lib/tet; xyz:
# point clouds; nurbs: cg-gen's patch control files, text and JSON),
# the format probe (probe: no format forced), and one step downstream
# (pipeline: any format, then cg_report, cg_repair, cg_simplify).
set(CG_FUZZERS)
foreach(fmt ply obj stl off glb gltf cgv scalar tet xyz nurbs probe pipeline)
  add_executable(fuzz_${fmt} fuzz_${fmt}.c)
  target_compile_options(fuzz_${fmt} PRIVATE ${CG_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${fmt} PRIVATE cg_fuzzlib)
  list(APPEND CG_FUZZERS fuzz_${fmt})
endforeach()

# Draco (.drc): the fuzz build has no cg_bridge (CG_BRIDGES=OFF), so the
# bridge's decoder (bridge/draco/cg_draco.cpp, C++ against libdraco) is compiled
# into this harness alone, instrumented like the library; libdraco is not.
# Needs a clang C++ compiler (run.sh passes clang++-14) and libdraco-dev.
find_package(draco CONFIG QUIET)
if(draco_FOUND AND TARGET draco::draco AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_drc fuzz_drc.c ${PROJECT_SOURCE_DIR}/bridge/draco/cg_draco.cpp)
  set_target_properties(fuzz_drc PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON LINKER_LANGUAGE CXX)
  target_include_directories(fuzz_drc PRIVATE ${PROJECT_SOURCE_DIR}/bridge/draco)
  target_compile_options(fuzz_drc PRIVATE ${CG_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(fuzz_drc PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_drc PRIVATE cg_fuzzlib draco::draco)
  list(APPEND CG_FUZZERS fuzz_drc)
else()
  message(STATUS "cg fuzz: fuzz_drc not built (needs libdraco-dev and a clang C++ compiler, "
                 "CMAKE_CXX_COMPILER=clang++-14; C++ compiler is ${CMAKE_CXX_COMPILER_ID})")
endif()
add_custom_target(fuzzers DEPENDS ${CG_FUZZERS})
# run.sh reads which harnesses this configuration has
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzzers.txt "${CG_FUZZERS}\n")
