/* fuzz_cgv.c - libFuzzer harness for the native volume stream reader
 * (cg_volume_read_mem, doc/volume-format.md).
 *
 * Random bytes would all stop at the CRC, so an input that starts with the
 * magic gets its length field and CRC made right first: the fuzzer reaches
 * every structural check.  A volume that reads must write, read back and
 * write again to the same bytes (the writer's output is canonical). */
#include "cg_volume_io.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_ASSERT(c, what) do { if (!(c)) { \
    fprintf(stderr, "fuzz invariant broken: %s (%s:%d)\n", what, __FILE__, __LINE__); abort(); } } while (0)

static uint32_t crc32_of(const uint8_t *p, size_t n) {
    static uint32_t t[256];
    if (!t[1])
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) c = t[(c ^ p[i]) & 0xff] ^ (c >> 8);
    return ~c;
}

static uint8_t *write_mem(const cg_volume *v, size_t *n) {
    char *buf = NULL;
    FILE *f = open_memstream(&buf, n);
    if (!f) return NULL;
    cg_error err = {0};
    cg_result r = cg_volume_write(f, v, &err);
    fclose(f);
    if (r != CG_OK) {
        free(buf);
        return NULL;
    }
    return (uint8_t *)buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    uint8_t *b = malloc(size ? size : 1);
    if (!b) return 0;
    memcpy(b, data, size);
    if (size >= 76 && !memcmp(b, CG_VOLUME_MAGIC, CG_VOLUME_MAGIC_LEN)) {
        for (int i = 0; i < 8; i++) b[8 + i] = (uint8_t)((uint64_t)size >> (8 * i));
        uint32_t c = crc32_of(b, size - 4);
        for (int i = 0; i < 4; i++) b[size - 4 + i] = (uint8_t)(c >> (8 * i));
    }
    cg_volume v, w;
    cg_error err = {0};
    if (cg_volume_read_mem(b, size, "fuzz.cgv", &v, &err) == CG_OK) {
        size_t n1, n2;
        uint8_t *w1 = write_mem(&v, &n1);
        FUZZ_ASSERT(w1, "a volume that read writes");
        FUZZ_ASSERT(cg_volume_read_mem(w1, n1, "fuzz-rt.cgv", &w, &err) == CG_OK, "our stream reads back");
        uint8_t *w2 = write_mem(&w, &n2);
        FUZZ_ASSERT(w2 && n2 == n1 && !memcmp(w1, w2, n1), "write, read, write: the same bytes");
        FUZZ_ASSERT(w.nleaves == v.nleaves && w.nnodes == v.nnodes, "round trip keeps counts");
        free(w1);
        free(w2);
        cg_volume_free(&w);
        cg_volume_free(&v);
    } else {
        FUZZ_ASSERT(v.nleaves == 0 && v.nnodes == 0, "a refused stream leaves the volume empty");
        FUZZ_ASSERT(!strncmp(err.msg, "fuzz.cgv: ", 10), "errors name the source");
    }
    free(b);
    return 0;
}
