/* cg_render_sheet.c - contact-sheet layout (see cg_render_sheet.h). */
#include "cg_render_sheet.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LABEL_H 22 /* pixels of label strip: 16-pixel text plus margins */

cg_result cg_sheet_compose(const cg_image *const *cells, const char *const *labels, int n,
                           const cg_sheet_options *opt, uint8_t **rgb, int *width, int *height,
                           cg_error *err) {
    static const cg_sheet_options zero;
    if (!opt) opt = &zero;
    *rgb = NULL;
    *width = *height = 0;
    if (n <= 0) return cg_error_set(err, CG_ERR_INVALID, "sheet: no cells");
    int cw = 1, ch = 1;
    for (int k = 0; k < n; k++) {
        if (!cells[k] || !cells[k]->rgb) return cg_error_set(err, CG_ERR_INVALID, "sheet: cell %d has no picture", k);
        if (cells[k]->width > cw) cw = cells[k]->width;
        if (cells[k]->height > ch) ch = cells[k]->height;
    }
    int cols = opt->columns > 0 ? opt->columns : (int)ceil(sqrt((double)n));
    if (cols > n) cols = n;
    const int rows = (n + cols - 1) / cols, gap = opt->gap > 0 ? opt->gap : 4;
    const int label_h = opt->no_labels ? 0 : LABEL_H;
    const int64_t W = (int64_t)cols * cw + (int64_t)(cols + 1) * gap;
    const int64_t H = (int64_t)rows * (ch + label_h) + (int64_t)(rows + 1) * gap;
    if (W > 65535 || H > 65535)
        return cg_error_set(err, CG_ERR_INVALID, "sheet: %lldx%lld pixels is too large (max 65535)", (long long)W,
                            (long long)H);
    uint8_t *sheet = malloc((size_t)(W * H * 3));
    if (!sheet) return cg_error_set(err, CG_ERR_NOMEM, "sheet: out of memory for %lldx%lld pixels", (long long)W,
                                    (long long)H);
    const uint8_t *paper = opt->paper, *ink = opt->ink;
    static const uint8_t def_paper[3] = {250, 250, 250}, def_ink[3] = {40, 44, 52};
    if (!paper[0] && !paper[1] && !paper[2]) paper = def_paper;
    if (!ink[0] && !ink[1] && !ink[2]) ink = def_ink;
    for (size_t i = 0; i < (size_t)(W * H); i++) memcpy(sheet + 3 * i, paper, 3);
    /* One label size for the whole sheet: the largest that fits them all. */
    int scale = 2;
    for (int k = 0; k < n && labels; k++)
        if (labels[k] && cg_text_width(labels[k], 2) > cw - 8) scale = 1;
    for (int k = 0; k < n; k++) {
        const int cx = gap + (k % cols) * (cw + gap), cy = gap + (k / cols) * (ch + label_h + gap);
        const cg_image *im = cells[k];
        for (int y = 0; y < im->height; y++)
            memcpy(sheet + 3 * ((size_t)(cy + y) * W + cx), im->rgb + 3 * (size_t)y * im->width, 3 * (size_t)im->width);
        if (opt->no_labels || !labels || !labels[k]) continue;
        char lab[256];
        snprintf(lab, sizeof lab, "%s", labels[k]);
        size_t len = strlen(lab); /* still too wide: cut with an ellipsis */
        while (len > 4 && cg_text_width(lab, scale) > cw - 8) {
            lab[--len] = 0;
            memcpy(lab + len - 3, "...", 3);
        }
        cg_draw_text(sheet, (int)W, (int)H, cx + 4, cy + ch + (label_h - 8 * scale) / 2, lab, scale, ink);
    }
    *rgb = sheet;
    *width = (int)W;
    *height = (int)H;
    return CG_OK;
}
