/* test_raster_png.c - the PNG writer (lib/render/cg_png.h): what it writes reads
 * back bit for bit through libpng, for every channel count, for the
 * two-thread run-length encoder (level 1, big images) and for zlib. */
#include "cg_png.h"
#include "test.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Image kinds that stress different paths: flat (long runs), noise (all
 * literals), a gradient (short runs), and a mix. */
static void fill(uint8_t *px, int w, int h, int ch, int kind, uint32_t seed) {
    uint32_t r = seed;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int k = 0; k < ch; k++) {
                r = r * 1664525u + 1013904223u;
                uint8_t v;
                switch (kind) {
                case 0: v = 200; break;
                case 1: v = (uint8_t)(r >> 24); break;
                case 2: v = (uint8_t)(x / 3 + y + 40 * k); break;
                default: v = (x / 16 + y / 16) % 3 ? (uint8_t)(180 + k) : (uint8_t)(r >> 29); break;
                }
                px[((size_t)y * w + x) * ch + k] = v;
            }
}

static void test_round_trip(void) {
#ifndef CG_HAVE_PNG
    NEED_BRIDGE("libpng", 0);
#endif
    char path[64];
    snprintf(path, sizeof path, "/tmp/cg_test_png_%ld.png", (long)getpid());
    const int sizes[][2] = {{300, 257}, {256, 256}, {1, 60000}, {17, 3}, {640, 480}};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++)
        for (int ch = 3; ch <= 4; ch++)
            for (int kind = 0; kind < 4; kind++)
                for (int level = 1; level <= 2; level++) {
                    const int w = sizes[s][0], h = sizes[s][1];
                    uint8_t *px = malloc((size_t)w * h * ch);
                    REQUIRE(px);
                    fill(px, w, h, ch, kind, (uint32_t)(s * 7 + kind));
                    cg_error err = {0};
                    CHECK(cg_png_write(path, w, h, ch, px, 0, level, &err) == CG_OK);
                    int rw = 0, rh = 0;
                    uint8_t *rgb = NULL;
                    CHECK(cg_png_read_rgb(path, &rw, &rh, &rgb, &err) == CG_OK);
                    CHECK_EQ(rw, w);
                    CHECK_EQ(rh, h);
                    int same = rgb != NULL;
                    for (size_t i = 0; same && i < (size_t)w * h; i++)
                        same = !memcmp(rgb + 3 * i, px + ch * i, 3);
                    if (!same) fprintf(stderr, "%dx%d ch %d kind %d level %d differs\n", w, h, ch, kind, level);
                    CHECK(same);
                    free(rgb);
                    free(px);
                }
    remove(path);
}

int main(void) {
    RUN(test_round_trip);
    return TEST_RESULT();
}
