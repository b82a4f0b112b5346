/* fuzz_drc.c - libFuzzer harness for Draco input: .drc bitstreams through
 * the Draco bridge's decoder (bridge/draco/cg_draco.cpp, compiled into this
 * harness alone: the fuzz build has no cg_bridge), then the checks of
 * fuzz_common.h on what it decoded.  libdraco itself is not instrumented;
 * its crashes are reported like ours. */
#include "cg_draco.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    cg_read_options ro;
    memset(&ro, 0, sizeof ro);
    ro.draco_decode = cg_draco_decode;
    return fuzz_read_opts("drc", &ro, data, size);
}
