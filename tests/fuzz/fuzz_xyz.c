/* fuzz_xyz.c - libFuzzer harness for the XYZ point-cloud reader (see fuzz_common.h). */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_read("xyz", data, size); }
