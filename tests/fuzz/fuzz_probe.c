/* fuzz_probe.c - libFuzzer harness for the format probe: no format forced
 * (cg_read_memory with format NULL), so every input first goes through
 * cg_format_probe and then whichever reader claims it (see fuzz_common.h).
 * Seeds are small files of every format. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_read(NULL, data, size); }
