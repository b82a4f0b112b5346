/* cg_png.c - PNG writer and reader over libpng (see cg_png.h). */
#include "cg_png.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef CG_HAVE_PNG
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <zlib.h>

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

/* ---- two-stream writer for big images --------------------------------------
 * Deflate is sequential, so a 1024x1024 preview would spend longer in zlib
 * than in rendering.  As pigz does, the SUB-filtered rows are split in two
 * halves compressed on two threads as raw deflate streams (the first ended
 * with a sync flush, so the two concatenate into one valid stream), framed
 * by the zlib header and the combined Adler-32.  The result is an ordinary
 * PNG, a few per cent larger (the second half starts without a window). */
typedef struct zpart {
    const uint8_t *px;  /* rows y0..y1 of the image, SUB-filtered into in */
    size_t stride;
    int y0, y1, width, channels;
    uint8_t *in;
    size_t n;
    int level, last;
    uint8_t *out;
    size_t nout;
    uLong adler;
    int ok;
} zpart;

static void *zpart_run(void *p) {
    zpart *z = p;
    z_stream st;
    memset(&st, 0, sizeof st);
    z->ok = 0;
    const size_t rowb = (size_t)z->width * z->channels + 1, ch = (size_t)z->channels;
    for (int y = z->y0; y < z->y1; y++) { /* SUB filter */
        const uint8_t *restrict s = z->px + (size_t)y * z->stride;
        uint8_t *restrict d = z->in + (size_t)(y - z->y0) * rowb;
        d[0] = 1;
        memcpy(d + 1, s, ch);
        for (size_t i = ch; i < rowb - 1; i++) d[1 + i] = (uint8_t)(s[i] - s[i - ch]);
    }
    z->adler = adler32(adler32(0, NULL, 0), z->in, (uInt)z->n);
    /* Level 1: run-length matches only, faster than zlib's fast level and
     * smaller on SUB-filtered renders (flat runs dominate). */
    int strategy = z->level == 1 ? Z_RLE : Z_DEFAULT_STRATEGY;
    if (deflateInit2(&st, z->level, Z_DEFLATED, -15, 8, strategy) != Z_OK) return NULL;
    size_t cap = deflateBound(&st, (uLong)z->n) + 64;
    z->out = malloc(cap);
    if (!z->out) {
        deflateEnd(&st);
        return NULL;
    }
    st.next_in = (Bytef *)z->in;
    st.avail_in = (uInt)z->n;
    st.next_out = z->out;
    st.avail_out = (uInt)cap;
    int r = deflate(&st, z->last ? Z_FINISH : Z_SYNC_FLUSH);
    z->nout = cap - st.avail_out;
    z->ok = z->last ? r == Z_STREAM_END : (r == Z_OK && st.avail_in == 0);
    deflateEnd(&st);
    return NULL;
}

static void put32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

static int write_chunk(FILE *f, const char *type, const uint8_t *data, size_t n) {
    uint8_t hdr[8];
    put32(hdr, (uint32_t)n);
    memcpy(hdr + 4, type, 4);
    uLong crc = crc32(0, hdr + 4, 4);
    if (n) crc = crc32(crc, data, (uInt)n);
    uint8_t tail[4];
    put32(tail, (uint32_t)crc);
    return fwrite(hdr, 1, 8, f) == 8 && (!n || fwrite(data, 1, n, f) == n) && fwrite(tail, 1, 4, f) == 4 ? 0 : -1;
}

static int write_png_parallel(FILE *f, int width, int height, int channels, const uint8_t *px, size_t stride,
                              int level, png_err_ctx *ectx) {
    size_t rowb = (size_t)width * channels + 1, n = rowb * height;
    uint8_t *raw = malloc(n);
    if (!raw) {
        snprintf(ectx->msg, sizeof ectx->msg, "out of memory");
        return -1;
    }
    size_t half = rowb * (height / 2);
    zpart a = {px, stride, 0, height / 2, width, channels, raw, half, level, 0, NULL, 0, 0, 0};
    zpart b = {px, stride, height / 2, height, width, channels, raw + half, n - half, level, 1, NULL, 0, 0, 0};
    pthread_t th;
    int threaded = pthread_create(&th, NULL, zpart_run, &b) == 0;
    zpart_run(&a);
    if (threaded) pthread_join(th, NULL);
    else zpart_run(&b);
    int bad = !a.ok || !b.ok;
    uLong ad = adler32_combine(a.adler, b.adler, (z_off_t)(n - half));
    free(raw);
    if (!bad) {
        static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        static const uint8_t types[5] = {0, 0, 4, 2, 6};
        uint8_t ihdr[13];
        put32(ihdr, (uint32_t)width);
        put32(ihdr + 4, (uint32_t)height);
        ihdr[8] = 8, ihdr[9] = types[channels], ihdr[10] = ihdr[11] = ihdr[12] = 0;
        size_t nz = 2 + a.nout + b.nout + 4;
        uint8_t *z = malloc(nz);
        if (!z) bad = 1;
        else {
            z[0] = 0x78, z[1] = 0x01; /* deflate, 32K window, check bits */
            memcpy(z + 2, a.out, a.nout);
            memcpy(z + 2 + a.nout, b.out, b.nout);
            put32(z + 2 + a.nout + b.nout, (uint32_t)ad);
            bad = fwrite(sig, 1, 8, f) != 8 || write_chunk(f, "IHDR", ihdr, 13) || write_chunk(f, "IDAT", z, nz) ||
                  write_chunk(f, "IEND", NULL, 0);
            free(z);
        }
    }
    free(a.out);
    free(b.out);
    if (bad) snprintf(ectx->msg, sizeof ectx->msg, "%s", "compression or write failed");
    return bad ? -1 : 0;
}

static int write_any(FILE *f, int width, int height, int channels, const uint8_t *px, size_t stride, int level,
                     png_err_ctx *ectx) {
    if (level >= 1 && (size_t)width * height >= 256 * 256 && height >= 2)
        return write_png_parallel(f, width, height, channels, px, stride, level, ectx);
    return write_png_stream(f, width, height, channels, px, stride, level, ectx);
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
        if (write_any(stdout, width, height, channels, px, stride, level, &ectx) || fflush(stdout))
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
    int bad = write_any(f, width, height, channels, px, stride, level, &ectx);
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
