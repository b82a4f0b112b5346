/* test_raster_sheet.c - contact-sheet layout (lib/render/cg_render_sheet.h). */
#include "cg_render_sheet.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static cg_image solid(int w, int h, uint8_t v) {
    cg_image im;
    memset(&im, 0, sizeof im);
    im.width = w, im.height = h;
    im.rgb = malloc((size_t)w * h * 3);
    memset(im.rgb, v, (size_t)w * h * 3);
    return im;
}

static const uint8_t *px(const uint8_t *rgb, int W, int x, int y) { return rgb + 3 * ((size_t)y * W + x); }

static void test_layout(void) {
    cg_image a = solid(40, 30, 10), b = solid(40, 30, 20), c = solid(20, 10, 30);
    const cg_image *cells[3] = {&a, &b, &c};
    const char *labels[3] = {"a.ply  12 faces", NULL, "a label much too long to fit in forty pixels"};
    uint8_t *rgb = NULL;
    int W = 0, H = 0;
    cg_error err = {0};

    /* 3 cells: 2 columns (ceil sqrt), 2 rows; cells 40x30 plus a 22-pixel
     * label strip, gaps of 4. */
    REQUIRE(cg_sheet_compose(cells, labels, 3, NULL, &rgb, &W, &H, &err) == CG_OK);
    CHECK_EQ(W, 2 * 40 + 3 * 4);
    CHECK_EQ(H, 2 * (30 + 22) + 3 * 4);
    CHECK_EQ(px(rgb, W, 0, 0)[0], 250);                  /* paper in the gap */
    CHECK_EQ(px(rgb, W, 4, 4)[0], 10);                   /* cell 0 at (4, 4) */
    CHECK_EQ(px(rgb, W, 4 + 40 + 4, 4)[0], 20);          /* cell 1 to its right */
    CHECK_EQ(px(rgb, W, 4, 4 + 30 + 22 + 4)[1], 30);     /* cell 2 on the next row */
    CHECK_EQ(px(rgb, W, 4 + 25, 4 + 30 + 22 + 4)[0], 250); /* smaller picture: paper beside it */
    int inked = 0, inked1 = 0;
    for (int y = 4 + 30; y < 4 + 30 + 22; y++)
        for (int x = 0; x < W; x++) {
            int dark = px(rgb, W, x, y)[0] < 100;
            if (x < 4 + 40) inked += dark;
            else inked1 += dark;
        }
    CHECK(inked > 0);      /* label under cell 0 */
    CHECK_EQ(inked1, 0);   /* none under cell 1 */
    /* The long label is cut inside its cell. */
    for (int y = 2 * 4 + 30 + 22 + 30; y < H; y++)
        for (int x = 4 + 40; x < W; x++) CHECK(px(rgb, W, x, y)[0] >= 100);
    free(rgb);

    /* One column, no labels. */
    cg_sheet_options o = {.columns = 1, .no_labels = 1, .gap = 2};
    REQUIRE(cg_sheet_compose(cells, labels, 3, &o, &rgb, &W, &H, &err) == CG_OK);
    CHECK_EQ(W, 40 + 2 * 2);
    CHECK_EQ(H, 3 * 30 + 4 * 2);
    CHECK_EQ(px(rgb, W, 2, 2 + 2 * (30 + 2))[0], 30);
    free(rgb);

    CHECK(cg_sheet_compose(cells, labels, 0, NULL, &rgb, &W, &H, &err) == CG_ERR_INVALID);
    CHECK(rgb == NULL);
    free(a.rgb), free(b.rgb), free(c.rgb);
}

int main(void) {
    RUN(test_layout);
    return TEST_RESULT();
}
