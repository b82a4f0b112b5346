/* cg_png.c - PNG writer and reader over libpng (see cg_png.h). */
#include "cg_png.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef CG_HAVE_PNG
#include <png.h>
#include <setjmp.h>

typedef struct png_err_ctx {
    char msg[256];
} png_err_ctx;

static void on_png_error(png_structp p, png_const_charp msg) {
    png_err_ctx *e = png_get_error_ptr(p);
    if (e) snprintf(e->msg, sizeof e->msg, "%s", msg);
    png_longjmp(p, 1);
}
static void on_png_warning(png_structp p, png_const_charp msg) {
    (void)p;
    (void)msg;
}

/* The libpng part on its own, so no local is live across setjmp. */
static int write_png_stream(FILE *f, int width, int height, int channels, const uint8_t *px,
                            size_t stride, int level, png_err_ctx *ectx) {
    static const int types[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                 PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, ectx, on_png_error, on_png_warning);
    if (!p) return -1;
    png_infop info = png_create_info_struct(p);
    if (!info || setjmp(png_jmpbuf(p))) {
        png_destroy_write_struct(&p, &info);
        return -1;
    }
    png_init_io(p, f);
    png_set_compression_level(p, level);
    png_set_filter(p, 0, level <= 3 ? PNG_FILTER_SUB : PNG_ALL_FILTERS);
    png_set_IHDR(p, info, (png_uint_32)width, (png_uint_32)height, 8, types[channels],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(p, info);
    for (int y = 0; y < height; y++) png_write_row(p, (png_const_bytep)(px + (size_t)y * stride));
    png_write_end(p, info);
    png_destroy_write_struct(&p, &info);
    return 0;
}

cg_result cg_png_write(const char *path, int width, int height, int channels, const uint8_t *px,
                       size_t stride, int level, cg_error *err) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || !px)
        return cg_error_set(err, CG_ERR_INVALID, "%s: bad image %dx%d with %d channels", path, width,
                            height, channels);
    if (!stride) stride = (size_t)width * channels;
    if (level < 0 || level > 9) level = 1;
    png_err_ctx ectx = {{0}};
    if (!strcmp(path, "-")) {
        if (write_png_stream(stdout, width, height, channels, px, stride, level, &ectx) || fflush(stdout))
            return cg_error_set(err, CG_ERR_IO, "<stdout>: PNG write failed: %s",
                                ectx.msg[0] ? ectx.msg : strerror(errno));
        return CG_OK;
    }
    size_t n = strlen(path);
    char *tmp = malloc(n + 32);
    if (!tmp) return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", path);
    /* Temporary name in the same directory so rename() is atomic. */
    const char *slash = strrchr(path, '/');
    size_t dir = slash ? (size_t)(slash - path) + 1 : 0;
    snprintf(tmp, n + 32, "%.*s.%s.%ld.tmp", (int)dir, path, path + dir, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        cg_error_set(err, CG_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
        free(tmp);
        return CG_ERR_IO;
    }
    int bad = write_png_stream(f, width, height, channels, px, stride, level, &ectx);
    int saved = errno;
    if (fclose(f)) bad = 1;
    if (bad || rename(tmp, path)) {
        if (!bad) saved = errno;
        remove(tmp);
        free(tmp);
        return cg_error_set(err, CG_ERR_IO, "%s: PNG write failed: %s", path,
                            ectx.msg[0] ? ectx.msg : strerror(saved));
    }
    free(tmp);
    return CG_OK;
}

static int read_png_stream(FILE *f, int *w, int *h, uint8_t **out, png_err_ctx *ectx) {
    png_structp p = png_create_read_struct(PNG_LIBPNG_VER_STRING, ectx, on_png_error, on_png_warning);
    if (!p) return -1;
    png_infop info = png_create_info_struct(p);
    uint8_t *volatile buf = NULL;
    if (!info || setjmp(png_jmpbuf(p))) {
        png_destroy_read_struct(&p, &info, NULL);
        free(buf);
        return -1;
    }
    png_init_io(p, f);
    png_read_info(p, info);
    png_uint_32 width = png_get_image_width(p, info), height = png_get_image_height(p, info);
    int type = png_get_color_type(p, info), depth = png_get_bit_depth(p, info);
    if (depth == 16) png_set_strip_16(p);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(p);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(p);
    if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(p);
    if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(p);
    png_read_update_info(p, info);
    if (png_get_rowbytes(p, info) != (size_t)width * 3 || width > 65535 || height > 65535) {
        snprintf(ectx->msg, sizeof ectx->msg, "unsupported PNG layout");
        png_destroy_read_struct(&p, &info, NULL);
        return -1;
    }
    buf = malloc((size_t)width * height * 3 + 1);
    if (!buf) {
        snprintf(ectx->msg, sizeof ectx->msg, "out of memory");
        png_destroy_read_struct(&p, &info, NULL);
        return -1;
    }
    for (png_uint_32 y = 0; y < height; y++) png_read_row(p, buf + (size_t)y * width * 3, NULL);
    png_destroy_read_struct(&p, &info, NULL);
    *w = (int)width;
    *h = (int)height;
    *out = buf;
    return 0;
}

cg_result cg_png_read_rgb(const char *path, int *width, int *height, uint8_t **rgb, cg_error *err) {
    *rgb = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return cg_error_set(err, CG_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    png_err_ctx ectx = {{0}};
    int bad = read_png_stream(f, width, height, rgb, &ectx);
    fclose(f);
    if (bad) return cg_error_set(err, CG_ERR_PARSE, "%s: bad PNG: %s", path, ectx.msg);
    return CG_OK;
}

#else /* !CG_HAVE_PNG */

cg_result cg_png_write(const char *path, int width, int height, int channels, const uint8_t *px,
                       size_t stride, int level, cg_error *err) {
    (void)width, (void)height, (void)channels, (void)px, (void)stride, (void)level;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: cg was built without libpng", path);
}
cg_result cg_png_read_rgb(const char *path, int *width, int *height, uint8_t **rgb, cg_error *err) {
    (void)width, (void)height;
    *rgb = NULL;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: cg was built without libpng", path);
}
#endif
