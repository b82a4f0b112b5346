/* fuzz_glb.c - libFuzzer harness for the glTF reader, GLB and JSON (see fuzz_common.h).
 * Seeds are the corpus's .glb files; external buffers never resolve ("fuzz"
 * has no directory), so .gltf text exercises the JSON and data: URI paths. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_read("gltf", data, size); }
