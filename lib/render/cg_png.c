/* cg_png.c - PNG writer and reader over libpng (see cg_png.h). */
#include "cg_png.h"
#include "cg_out.h"
#include "cg_parallel.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef CG_HAVE_PNG
#include <png.h>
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
 * than in rendering.  As pigz does, the rows are split in two halves
 * compressed on two threads as raw deflate streams (the first ended with a
 * sync flush, so the two concatenate into one valid stream), framed by the
 * zlib header and the combined Adler-32.  The result is an ordinary PNG, a
 * few per cent larger (the second half starts without a window).
 *
 * Fresh pages are the other cost (a first touch is a page fault, dear on
 * virtual machines): rows are SUB-filtered a band at a time into a small
 * reused buffer, the compressed halves are written straight from their
 * own buffers, and every allocation is made by the calling thread (a
 * worker's malloc may open a new arena of fresh pages). */
#define BAND_ROWS 32

/* ---- run-length deflate -------------------------------------------------------
 * Level 1 is what zlib calls Z_RLE: literals and distance-1 matches (runs
 * of the previous byte), which on SUB-filtered renders (flat background,
 * smooth shading) is as small as zlib's fast level.  zlib spends ~50
 * instructions a byte on it; this encoder, one dynamic Huffman block per
 * band (histogram pass, then emit pass over the band in cache), about a
 * fifth of that.  RFC 1951 throughout. */
typedef struct bitw {
    uint8_t *p, *end;
    uint64_t acc;
    int n;
} bitw;

static inline void bw_put(bitw *w, uint32_t bits, int n) { /* n <= 32 */
    w->acc |= (uint64_t)bits << w->n;
    w->n += n;
    if (w->n >= 32) { /* room checked per band by the caller */
        uint32_t v = (uint32_t)w->acc;
        w->p[0] = (uint8_t)v, w->p[1] = (uint8_t)(v >> 8), w->p[2] = (uint8_t)(v >> 16), w->p[3] = (uint8_t)(v >> 24);
        w->p += 4;
        w->acc >>= 32;
        w->n -= 32;
    }
}

static void bw_align(bitw *w) { /* pad to a byte with zero bits, write out */
    while (w->n > 0) {
        *w->p++ = (uint8_t)w->acc;
        w->acc >>= 8;
        w->n -= 8;
    }
    w->acc = 0, w->n = 0;
}

/* Length-limited Huffman code lengths: Huffman by the two-queue method over
 * the used symbols sorted by frequency, then lengths above maxlen folded
 * down and the Kraft sum repaired (as miniz does); the rarest symbols get
 * the longest codes.  At least two symbols get a code, so the code is
 * complete (inflate rejects incomplete literal codes). */
static void huff_lengths(const uint32_t *freq, int n, int maxlen, uint8_t *len) {
    int sym[288], m = 0;
    memset(len, 0, (size_t)n);
    for (int k = 0; k < n; k++)
        if (freq[k]) sym[m++] = k;
    if (m < 2) { /* pad with the first unused symbols */
        for (int k = 0; k < n && m < 2; k++)
            if (!freq[k] && (m == 0 || sym[0] != k)) sym[m++] = k;
    }
    for (int i = 1; i < m; i++) { /* insertion sort by frequency (n <= 288) */
        int v = sym[i], j = i;
        while (j > 0 && freq[sym[j - 1]] > freq[v]) sym[j] = sym[j - 1], j--;
        sym[j] = v;
    }
    uint64_t w[2 * 288];
    int parent[2 * 288], depth[2 * 288];
    for (int i = 0; i < m; i++) w[i] = freq[sym[i]] ? freq[sym[i]] : 1;
    int leaf = 0, node = m, nn = m;
    for (int k = 0; k < m - 1; k++) {
        int pick[2];
        for (int t = 0; t < 2; t++) {
            if (leaf < m && (node >= nn || w[leaf] <= w[node])) pick[t] = leaf++;
            else pick[t] = node++;
        }
        w[nn] = w[pick[0]] + w[pick[1]];
        parent[pick[0]] = parent[pick[1]] = nn++;
    }
    depth[nn - 1] = 0;
    for (int i = nn - 2; i >= 0; i--) depth[i] = depth[parent[i]] + 1;
    int count[64] = {0};
    for (int i = 0; i < m; i++) count[depth[i] < 63 ? depth[i] : 63]++;
    for (int d = maxlen + 1; d < 64; d++) count[maxlen] += count[d], count[d] = 0;
    uint32_t kraft = 0;
    for (int d = maxlen; d > 0; d--) kraft += (uint32_t)count[d] << (maxlen - d);
    while (kraft > (1u << maxlen)) { /* lengthen a shorter code to make room */
        count[maxlen]--;
        for (int d = maxlen - 1; d > 0; d--)
            if (count[d]) {
                count[d]--;
                count[d + 1] += 2;
                break;
            }
        kraft--;
    }
    int i = 0; /* sym[] is rarest first */
    for (int d = maxlen; d > 0; d--)
        for (int c = 0; c < count[d]; c++) len[sym[i++]] = (uint8_t)d;
}

/* Canonical codes, bit-reversed for LSB-first output. */
static void huff_codes(const uint8_t *len, int n, uint16_t *code) {
    int bl[16] = {0}, next[16];
    for (int k = 0; k < n; k++) bl[len[k]]++;
    bl[0] = 0;
    for (int b = 1, c = 0; b < 16; b++) next[b] = c = (c + bl[b - 1]) << 1;
    for (int k = 0; k < n; k++) {
        if (!len[k]) continue;
        uint32_t v = (uint32_t)next[len[k]]++, r = 0;
        for (int b = 0; b < len[k]; b++) r = r << 1 | (v >> b & 1);
        code[k] = (uint16_t)r;
    }
}

static const uint16_t len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                      31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
static const uint8_t len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};

/* Length 3..258 -> symbol index 0..28, built once per encoder. */
static void len_table(uint8_t lsym[259]) {
    for (int s = 0; s < 29; s++) {
        int hi = s < 28 ? len_base[s + 1] : 259;
        for (int l = len_base[s]; l < hi && l <= 258; l++) lsym[l] = (uint8_t)s;
    }
}

/* How many of p[0..lim) equal b: eight bytes a compare where the byte
 * order allows (a byte-wise loop mispredicts on every short run). */
static inline size_t run_length(const uint8_t *p, size_t lim, uint8_t b) {
    size_t r = 0;
#if defined(__GNUC__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    const uint64_t pat = 0x0101010101010101ull * b;
    for (; r + 8 <= lim; r += 8) {
        uint64_t w;
        memcpy(&w, p + r, 8);
        if (w != pat) return r + (size_t)(__builtin_ctzll(w ^ pat) >> 3);
    }
#endif
    while (r < lim && p[r] == b) r++;
    return r;
}

/* One dynamic-Huffman block holding in[0..n). */
static void rle_block(bitw *w, const uint8_t *in, size_t n, int final, const uint8_t lsym[259]) {
    uint32_t freq[286] = {0};
    /* Pass 1: the same tokens as pass 2, counted. */
    for (size_t i = 0; i < n;) {
        if (i) {
            const size_t r = run_length(in + i, n - i < 258 ? n - i : 258, in[i - 1]);
            if (r >= 3) {
                freq[257 + lsym[r]]++;
                i += r;
                continue;
            }
        }
        freq[in[i++]]++;
    }
    freq[256] = 1;
    uint8_t ll[286], cll[19], seq[288];
    uint16_t lc[286], cc[19];
    huff_lengths(freq, 286, 15, ll);
    int nlit = 286;
    while (nlit > 257 && !ll[nlit - 1]) nlit--;
    /* Code-length sequence: the literal/length code, then two distance
     * codes of one bit (distance 1 is code 0), run-length coded with
     * 16 / 17 / 18. */
    const int total = nlit + 2;
    memcpy(seq, ll, (size_t)nlit);
    seq[nlit] = seq[nlit + 1] = 1;
    uint8_t rs[288], rx[288];
    int nr = 0;
    uint32_t cf[19] = {0};
    for (int i = 0; i < total;) {
        int v = seq[i], r = 1;
        while (i + r < total && seq[i + r] == v) r++;
        int used = r;
        if (v == 0 && r >= 11) rs[nr] = 18, rx[nr++] = (uint8_t)((used = r < 138 ? r : 138) - 11);
        else if (v == 0 && r >= 3) rs[nr] = 17, rx[nr++] = (uint8_t)(r - 3);
        else if (v && r >= 4) rs[nr] = (uint8_t)v, rx[nr++] = 0, rs[nr] = 16, rx[nr++] = (uint8_t)((used = r - 1 < 6 ? r : 7) - 4);
        else rs[nr] = (uint8_t)v, rx[nr++] = 0, used = 1;
        i += used;
    }
    for (int k = 0; k < nr; k++) cf[rs[k]]++;
    huff_lengths(cf, 19, 7, cll);
    huff_codes(ll, 286, lc);
    huff_codes(cll, 19, cc);
    static const uint8_t order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
    int ncl = 19;
    while (ncl > 4 && !cll[order[ncl - 1]]) ncl--;
    bw_put(w, (uint32_t)final, 1);
    bw_put(w, 2, 2); /* dynamic Huffman */
    bw_put(w, (uint32_t)(nlit - 257), 5);
    bw_put(w, 1, 5); /* two distance codes */
    bw_put(w, (uint32_t)(ncl - 4), 4);
    for (int k = 0; k < ncl; k++) bw_put(w, cll[order[k]], 3);
    static const uint8_t rbits[19] = {[16] = 2, [17] = 3, [18] = 7};
    for (int k = 0; k < nr; k++) {
        bw_put(w, cc[rs[k]], cll[rs[k]]);
        if (rs[k] >= 16) bw_put(w, rx[k], rbits[rs[k]]);
    }
    /* Pass 2: emit.  Distance 1 is distance code 0 (code bit 0, no extra bits). */
    for (size_t i = 0; i < n;) {
        if (i) {
            const size_t r = run_length(in + i, n - i < 258 ? n - i : 258, in[i - 1]);
            if (r >= 3) {
                const int s = lsym[r];
                bw_put(w, lc[257 + s], ll[257 + s]);
                if (len_extra[s]) bw_put(w, (uint32_t)(r - len_base[s]), len_extra[s]);
                bw_put(w, 0, 1);
                i += r;
                continue;
            }
        }
        bw_put(w, lc[in[i]], ll[in[i]]);
        i++;
    }
    bw_put(w, lc[256], ll[256]);
}

typedef struct zpart {
    const uint8_t *px;  /* rows y0..y1 of the image */
    size_t stride;
    int y0, y1, width, channels;
    int rle;            /* level 1: our encoder, else zlib's */
    z_stream st;
    int inited;
    uint8_t *band;      /* BAND_ROWS filtered rows */
    uint8_t *out;
    size_t cap, nout;
    uLong adler;
    int last, ok;
} zpart;

static void zpart_run(void *p, unsigned t) {
    zpart *z = (zpart *)p + t;
    const size_t rowb = (size_t)z->width * z->channels + 1, ch = (size_t)z->channels;
    z->ok = 0;
    z->adler = adler32(0, NULL, 0);
    z->st.next_out = z->out;
    z->st.avail_out = (uInt)z->cap;
    bitw w = {z->out, z->out + z->cap, 0, 0};
    uint8_t lsym[259];
    if (z->rle) len_table(lsym);
    for (int y = z->y0; y < z->y1; y += BAND_ROWS) {
        int y1 = y + BAND_ROWS < z->y1 ? y + BAND_ROWS : z->y1;
        for (int r = y; r < y1; r++) { /* SUB filter */
            const uint8_t *restrict s = z->px + (size_t)r * z->stride;
            uint8_t *restrict d = z->band + (size_t)(r - y) * rowb;
            d[0] = 1;
            memcpy(d + 1, s, ch);
            for (size_t i = ch; i < rowb - 1; i++) d[1 + i] = (uint8_t)(s[i] - s[i - ch]);
        }
        size_t n = (size_t)(y1 - y) * rowb;
        z->adler = adler32(z->adler, z->band, (uInt)n);
        if (z->rle) {
            /* A block costs at most 15 bits a byte plus its header. */
            if ((size_t)(w.end - w.p) < 2 * n + 1024) return;
            rle_block(&w, z->band, n, z->last && y1 == z->y1, lsym);
            continue;
        }
        z->st.next_in = z->band;
        z->st.avail_in = (uInt)n;
        int flush = y1 < z->y1 ? Z_NO_FLUSH : z->last ? Z_FINISH : Z_SYNC_FLUSH;
        int r = deflate(&z->st, flush);
        /* The output holds deflateBound of the whole half: it never fills. */
        if (z->st.avail_in || (flush == Z_FINISH ? r != Z_STREAM_END : r != Z_OK)) return;
    }
    if (z->rle) {
        if (!z->last) { /* sync flush: an empty stored block ends the half on a byte */
            bw_put(&w, 0, 3);
            bw_align(&w);
            memcpy(w.p, "\x00\x00\xff\xff", 4);
            w.p += 4;
        }
        bw_align(&w);
        z->nout = (size_t)(w.p - z->out);
    } else {
        z->nout = z->cap - z->st.avail_out;
    }
    z->ok = 1;
}

static void put32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

/* A chunk whose data is the concatenation of n pieces. */
static int write_chunk(FILE *f, const char *type, const uint8_t *const *data, const size_t *len, int n) {
    uint8_t hdr[8], tail[4];
    size_t total = 0;
    for (int i = 0; i < n; i++) total += len[i];
    put32(hdr, (uint32_t)total);
    memcpy(hdr + 4, type, 4);
    uLong crc = crc32(0, hdr + 4, 4);
    int bad = fwrite(hdr, 1, 8, f) != 8;
    for (int i = 0; i < n && !bad; i++) {
        crc = crc32(crc, data[i], (uInt)len[i]);
        bad = len[i] && fwrite(data[i], 1, len[i], f) != len[i];
    }
    put32(tail, (uint32_t)crc);
    return bad || fwrite(tail, 1, 4, f) != 4 ? -1 : 0;
}

static int write_png_parallel(FILE *f, int width, int height, int channels, const uint8_t *px, size_t stride,
                              int level, png_err_ctx *ectx) {
    const size_t rowb = (size_t)width * channels + 1;
    const int strategy = Z_DEFAULT_STRATEGY; /* levels 2..9: zlib */
    zpart z[2];
    memset(z, 0, sizeof z);
    int bad = 0;
    for (int k = 0; k < 2; k++) {
        zpart *p = &z[k];
        p->px = px, p->stride = stride, p->width = width, p->channels = channels;
        p->y0 = k ? height / 2 : 0, p->y1 = k ? height : height / 2, p->last = k;
        p->rle = level == 1;
        const size_t n = rowb * (size_t)(p->y1 - p->y0);
        if (bad || (!p->rle && deflateInit2(&p->st, level, Z_DEFLATED, -15, 8, strategy) != Z_OK)) {
            bad = 1;
            continue;
        }
        p->inited = !p->rle;
        /* Untouched capacity costs no pages. */
        p->cap = p->rle ? 2 * n + 2048 : deflateBound(&p->st, (uLong)n) + 64;
        p->out = malloc(p->cap);
        p->band = malloc(rowb * BAND_ROWS);
        bad |= !p->out || !p->band;
    }
    if (!bad) {
        cg_parallel_run(2, zpart_run, z);
        bad = !z[0].ok || !z[1].ok;
    }
    if (!bad) {
        static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        static const uint8_t types[5] = {0, 0, 4, 2, 6};
        uint8_t ihdr[13], zhead[2] = {0x78, 0x01}, ztail[4]; /* deflate, 32K window, check bits */
        put32(ihdr, (uint32_t)width);
        put32(ihdr + 4, (uint32_t)height);
        ihdr[8] = 8, ihdr[9] = types[channels], ihdr[10] = ihdr[11] = ihdr[12] = 0;
        put32(ztail, (uint32_t)adler32_combine(z[0].adler, z[1].adler, (z_off_t)(rowb * (size_t)(height - height / 2))));
        const uint8_t *h1[1] = {ihdr}, *idat[4] = {zhead, z[0].out, z[1].out, ztail};
        const size_t l1[1] = {13}, li[4] = {2, z[0].nout, z[1].nout, 4};
        bad = fwrite(sig, 1, 8, f) != 8 || write_chunk(f, "IHDR", h1, l1, 1) || write_chunk(f, "IDAT", idat, li, 4) ||
              write_chunk(f, "IEND", NULL, NULL, 0);
    } else if (!z[0].out || !z[1].out || !z[0].band || !z[1].band) {
        snprintf(ectx->msg, sizeof ectx->msg, "out of memory");
    }
    for (int k = 0; k < 2; k++) {
        if (z[k].inited) deflateEnd(&z[k].st);
        free(z[k].out);
        free(z[k].band);
    }
    if (bad && !ectx->msg[0]) snprintf(ectx->msg, sizeof ectx->msg, "%s", "compression or write failed");
    return bad ? -1 : 0;
}

static int write_any(FILE *f, int width, int height, int channels, const uint8_t *px, size_t stride, int level,
                     png_err_ctx *ectx) {
    if (level >= 1 && (size_t)width * height >= 256 * 256 && height >= 2)
        return write_png_parallel(f, width, height, channels, px, stride, level, ectx);
    return write_png_stream(f, width, height, channels, px, stride, level, ectx);
}

cg_result cg_png_write_stream(FILE *f, const char *name, int width, int height, int channels, const uint8_t *px,
                              size_t stride, int level, cg_error *err) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || !px)
        return cg_error_set(err, CG_ERR_INVALID, "%s: bad image %dx%d with %d channels", name, width,
                            height, channels);
    if (!stride) stride = (size_t)width * channels;
    if (level < 0 || level > 9) level = 1;
    png_err_ctx ectx = {{0}};
    errno = 0;
    if (write_any(f, width, height, channels, px, stride, level, &ectx) || fflush(f) || ferror(f))
        return cg_error_set(err, CG_ERR_IO, "%s: PNG write failed: %s", name,
                            errno ? strerror(errno) : ectx.msg[0] ? ectx.msg : "I/O error");
    return CG_OK;
}

cg_result cg_png_write(const char *path, int width, int height, int channels, const uint8_t *px,
                       size_t stride, int level, cg_error *err) {
    cg_out o;
    cg_result r = cg_out_open(&o, path, err);
    if (r != CG_OK) return r;
    r = cg_png_write_stream(o.f, path, width, height, channels, px, stride, level, err);
    if (r != CG_OK) {
        cg_out_abort(&o);
        return r;
    }
    return cg_out_commit(&o, err);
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
cg_result cg_png_write_stream(FILE *f, const char *name, int width, int height, int channels, const uint8_t *px,
                              size_t stride, int level, cg_error *err) {
    (void)f, (void)width, (void)height, (void)channels, (void)px, (void)stride, (void)level;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: cg was built without libpng", name);
}
cg_result cg_png_read_rgb(const char *path, int *width, int *height, uint8_t **rgb, cg_error *err) {
    (void)width, (void)height;
    *rgb = NULL;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: cg was built without libpng", path);
}
#endif
