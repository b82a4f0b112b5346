/* fuzz_scalar.c - libFuzzer harness for the NRRD and MetaImage readers
 * (cg_scalar_io.h) and the binvox reader (cg_voxel_io.h): the same bytes
 * through all three (attached data only: no
 * path, so a detached data file is refused, not opened).  Seeds from
 * tests/fuzz/scalar_seeds.py. */
#include <stdint.h>

#include "cg_scalar_io.h"
#include "cg_voxel_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    cg_volume v;
    cg_error err = {0};
    cg_nrrd_read(data, size, "fuzz.nrrd", NULL, &v, &err);
    cg_volume_free(&v);
    cg_metaimage_read(data, size, "fuzz.mha", NULL, &v, &err);
    cg_volume_free(&v);
    cg_read_binvox(data, size, "fuzz.binvox", &v, &err);
    cg_volume_free(&v);
    return 0;
}
