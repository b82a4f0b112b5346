/* fuzz_gltf.c - libFuzzer harness for glTF as JSON text (.gltf), the path
 * fuzz_glb's binary seeds rarely reach: the JSON parser, accessors and
 * base64 data: URIs.  Seeds are the corpus's .gltf files with their external
 * buffers embedded as data: URIs by run.sh (a file named "fuzz" has no
 * directory, so an external uri never resolves). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_read("gltf", data, size); }
