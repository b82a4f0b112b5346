/* cg_render_sheet.h - contact sheets: rendered pictures side by side in a
 * grid, each labelled beneath (file name, face count, view...), as
 * cg-render --grid and cg-lod --preview show an LoD chain.
 *
 * Cells are laid out row by row, left to right, with a gap around each
 * cell; every cell has the size of the largest picture (smaller ones sit in
 * its top-left corner).  Labels use the built-in font (cg_draw_text) at one
 * size for the whole sheet: scale 2 when every label fits, else 1; a label
 * still too wide is cut with an ellipsis. */
#ifndef CG_RENDER_SHEET_H
#define CG_RENDER_SHEET_H

#include "cg_raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_sheet_options {
    int columns;        /* 0 = about square (ceil of the square root) */
    int no_labels;      /* no label strip under the cells */
    int gap;            /* pixels around cells; 0 = 4 */
    uint8_t paper[3];   /* sheet colour; all zero = near white (250) */
    uint8_t ink[3];     /* label colour; all zero = dark slate */
} cg_sheet_options;

/* Compose n pictures (RGB, cg_image.rgb) with their labels (labels or any
 * label may be NULL) into one RGB image: *rgb is malloc'ed, 3 * *width *
 * *height bytes, row 0 at the top. */
cg_result cg_sheet_compose(const cg_image *const *cells, const char *const *labels, int n,
                           const cg_sheet_options *opt, uint8_t **rgb, int *width, int *height,
                           cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
