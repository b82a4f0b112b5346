# libFuzzer harnesses, one per reader (CG_FUZZ=ON with clang):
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
file(GLOB CG_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/*.c)
add_library(cg_fuzzlib STATIC ${CG_FUZZ_LIB_SOURCES})
target_include_directories(cg_fuzzlib PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_compile_options(cg_fuzzlib PRIVATE ${CG_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_libraries(cg_fuzzlib PUBLIC m Threads::Threads)

set(CG_FUZZERS)
foreach(fmt ply obj stl off glb)
  add_executable(fuzz_${fmt} fuzz_${fmt}.c)
  target_compile_options(fuzz_${fmt} PRIVATE ${CG_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${fmt} PRIVATE cg_fuzzlib)
  list(APPEND CG_FUZZERS fuzz_${fmt})
endforeach()
add_custom_target(fuzzers DEPENDS ${CG_FUZZERS})
