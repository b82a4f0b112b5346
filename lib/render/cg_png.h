/* cg_png.h - PNG output (and input, for golden-image tests) through libpng.
 *
 * Built only when CMake found libpng (CG_HAVE_PNG); otherwise every call
 * fails with CG_ERR_UNSUPPORTED.  Writing is fast by default (previews
 * are written once and looked at): level 1 is SUB-filtered rows run-length
 * coded by cg's own deflate encoder on two threads for images of 256x256
 * and up, many times faster than libpng's default and about as small on
 * renders; levels 2..9 go through zlib.
 */
#ifndef CG_PNG_H
#define CG_PNG_H

#include "cg_mesh.h"
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Write 8-bit pixels (channels 1 gray, 2 gray+alpha, 3 RGB, 4 RGBA), rows
 * top to bottom, stride bytes apart (0 = width*channels).  path "-" =
 * stdout; a file is written to a temporary name and renamed into place.
 * level: 0..9 as zlib's levels, or -1 for the fast default (1). */
cg_result cg_png_write(const char *path, int width, int height, int channels, const uint8_t *px,
                       size_t stride, int level, cg_error *err);
/* The same into an open stream (name is for messages); checks every write. */
cg_result cg_png_write_stream(FILE *f, const char *name, int width, int height, int channels, const uint8_t *px,
                              size_t stride, int level, cg_error *err);
/* Read any PNG as 8-bit RGB (alpha composited onto black is NOT done: alpha
 * is dropped).  *rgb is malloc'ed, 3*w*h bytes. */
cg_result cg_png_read_rgb(const char *path, int *width, int *height, uint8_t **rgb, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
