/* cg_volume_io.c - the native volume stream (.cgv) and the format dispatch
 * (see cg_volume_io.h; the byte layout is doc/volume-format.md). */
#include "cg_volume_io.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#ifdef CG_HAVE_ZLIB
#include <zlib.h>
#endif
#include <strings.h>

#include "cg_io.h"
#include "cg_out.h"
#include "cg_scalar_io.h"
#include "cg_voxel_io.h"

/* ---- layout (doc/volume-format.md) ----------------------------------------- */

enum {
    HDR_SIZE = 72,          /* fixed header, the name follows */
    NODE_MIN = 12 + 64,     /* origin, tile mask (no tile values) */
    LEAF_MIN = 12 + 1 + 64 + 64, /* origin, encoding, active mask, sign mask */
    LEAF_FULL = 12 + 1 + 64 + 512 * 4,
    TRAILER = 4,            /* CRC-32 */
    ENC_FULL = 0,           /* every value stored */
    ENC_SPARSE = 1          /* active values; inactive ones are +-background */
};
#define NAME_MAX_LEN ((uint32_t)sizeof(((cg_volume *)0)->name) - 1)
#define VOL_LIMIT (1 << 30) /* cg_volume.c's index range */

static void crc_table(uint32_t t[256]) {
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[i] = c;
    }
}

/* CRC-32 (IEEE, zlib's): zlib's own when linked, several bytes a step */
static uint32_t crc_update(const uint32_t t[256], uint32_t crc, const uint8_t *p, size_t n) {
#ifdef CG_HAVE_ZLIB
    (void)t;
    while (n) {
        uInt k = n > (1u << 30) ? (1u << 30) : (uInt)n;
        crc = (uint32_t)crc32(crc, p, k);
        p += k, n -= k;
    }
    return crc;
#else
    crc = ~crc;
    for (size_t i = 0; i < n; i++) crc = t[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
    return ~crc;
#endif
}

static uint32_t fbits(float x) {
    uint32_t u;
    memcpy(&u, &x, 4);
    return u;
}

static uint32_t popcount512(const uint64_t m[8]) {
    uint32_t c = 0;
    for (int w = 0; w < 8; w++) c += (uint32_t)__builtin_popcountll(m[w]);
    return c;
}

static int node_has_leaf(const cg_vol_node *n, unsigned s) { return (int)((n->child[s >> 6] >> (s & 63)) & 1u); }

/* A leaf's inactive values are all +background or -background (bit for
 * bit): the sparse encoding keeps it exact. */
static int leaf_sparse(const cg_vol_leaf *l, float bg) {
    uint32_t pb = fbits(bg), nb = fbits(-bg);
    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
        if (cg_vol_leaf_is_active(l, o)) continue;
        uint32_t b = fbits(l->v[o]);
        if (b != pb && b != nb) return 0;
    }
    return 1;
}

static void node_tile_mask(const cg_vol_node *n, float bg, uint64_t m[8]) {
    memset(m, 0, 8 * sizeof *m);
    uint32_t pb = fbits(bg);
    for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++)
        if (!node_has_leaf(n, s) && fbits(n->tile[s]) != pb) m[s >> 6] |= (uint64_t)1 << (s & 63);
}

/* ---- writer --------------------------------------------------------------- */

/* Values go out a few bytes at a time: they gather in a buffer, which the
 * checksum and fwrite see in one piece. */
typedef struct wr {
    FILE *f;
    uint32_t crc, t[256];
    uint64_t written;
    size_t len;
    uint8_t buf[1 << 16];
} wr;

static void flush_wr(wr *w) {
    w->crc = crc_update(w->t, w->crc, w->buf, w->len);
    fwrite(w->buf, 1, w->len, w->f);
    w->len = 0;
}
static void put(wr *w, const void *p, size_t n) {
    w->written += n;
    const uint8_t *q = p;
    while (n) {
        if (w->len == sizeof w->buf) flush_wr(w);
        size_t k = sizeof w->buf - w->len < n ? sizeof w->buf - w->len : n;
        memcpy(w->buf + w->len, q, k);
        w->len += k, q += k, n -= k;
    }
}
static void put_u8(wr *w, uint8_t x) { put(w, &x, 1); }
static void put_u32(wr *w, uint32_t x) {
    uint8_t b[4] = {(uint8_t)x, (uint8_t)(x >> 8), (uint8_t)(x >> 16), (uint8_t)(x >> 24)};
    put(w, b, 4);
}
static void put_u64(wr *w, uint64_t x) {
    put_u32(w, (uint32_t)x);
    put_u32(w, (uint32_t)(x >> 32));
}
static void put_i32(wr *w, int32_t x) { put_u32(w, (uint32_t)x); }
static void put_f32(wr *w, float x) { put_u32(w, fbits(x)); }
static void put_f64(wr *w, double x) {
    uint64_t u;
    memcpy(&u, &x, 8);
    put_u64(w, u);
}
static void put_mask(wr *w, const uint64_t m[8]) {
    for (int i = 0; i < 8; i++) put_u64(w, m[i]);
}

cg_result cg_volume_write(FILE *f, const cg_volume *v, cg_error *err) {
    if (!(v->voxel > 0) || !isfinite(v->voxel))
        return cg_error_set(err, CG_ERR_INVALID, "volume voxel size %g is not a positive number", v->voxel);
    size_t namelen = strnlen(v->name, sizeof v->name);
    if (namelen > NAME_MAX_LEN) namelen = NAME_MAX_LEN;
    /* the size first: it leads the stream */
    uint64_t total = HDR_SIZE + namelen + TRAILER;
    for (uint32_t n = 0; n < v->nnodes; n++) {
        uint64_t m[8];
        node_tile_mask(v->nodes[n], v->background, m);
        total += NODE_MIN + 4u * popcount512(m);
    }
    for (uint32_t i = 0; i < v->nleaves; i++) {
        const cg_vol_leaf *l = v->leaves[i];
        total += leaf_sparse(l, v->background) ? LEAF_MIN + 4u * cg_vol_leaf_count_active(l) : LEAF_FULL;
    }
    wr *wp = malloc(sizeof *wp);
    if (!wp) return cg_error_set(err, CG_ERR_NOMEM, "volume writer: out of memory");
    wp->f = f, wp->crc = 0, wp->written = 0, wp->len = 0;
    crc_table(wp->t);
    put(wp, CG_VOLUME_MAGIC, CG_VOLUME_MAGIC_LEN);
    put_u64(wp, total);
    put_f64(wp, v->voxel);
    for (int c = 0; c < 3; c++) put_f64(wp, v->origin[c]);
    put_f32(wp, v->background);
    put_u32(wp, (uint32_t)v->grid_class);
    put_u32(wp, v->nnodes);
    put_u32(wp, v->nleaves);
    put_u32(wp, (uint32_t)namelen);
    put_u32(wp, 0); /* flags */
    put(wp, v->name, namelen);
    for (uint32_t n = 0; n < v->nnodes; n++) {
        const cg_vol_node *nd = v->nodes[n];
        uint64_t m[8];
        node_tile_mask(nd, v->background, m);
        for (int c = 0; c < 3; c++) put_i32(wp, nd->origin[c]);
        put_mask(wp, m);
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++)
            if ((m[s >> 6] >> (s & 63)) & 1u) put_f32(wp, nd->tile[s]);
    }
    uint32_t nb = fbits(-v->background);
    for (uint32_t i = 0; i < v->nleaves; i++) {
        const cg_vol_leaf *l = v->leaves[i];
        int sparse = leaf_sparse(l, v->background);
        for (int c = 0; c < 3; c++) put_i32(wp, l->origin[c]);
        put_u8(wp, sparse ? ENC_SPARSE : ENC_FULL);
        put_mask(wp, l->active);
        if (!sparse) {
            for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) put_f32(wp, l->v[o]);
            continue;
        }
        uint64_t neg[8] = {0};
        /* +0 and -0 backgrounds differ only in the sign bit: the bits decide */
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++)
            if (!cg_vol_leaf_is_active(l, o) && fbits(l->v[o]) == nb && fbits(l->v[o]) != fbits(v->background))
                neg[o >> 6] |= (uint64_t)1 << (o & 63);
        put_mask(wp, neg);
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++)
            if (cg_vol_leaf_is_active(l, o)) put_f32(wp, l->v[o]);
    }
    flush_wr(wp);
    uint32_t crc = wp->crc;
    put_u32(wp, crc);
    flush_wr(wp);
    uint64_t written = wp->written;
    free(wp);
    if (fflush(f) != 0 || ferror(f)) return cg_error_set(err, CG_ERR_IO, "write error");
    if (written != total)
        return cg_error_set(err, CG_ERR_INVALID, "volume writer: %llu bytes written, %llu announced",
                            (unsigned long long)written, (unsigned long long)total);
    return CG_OK;
}

/* ---- reader --------------------------------------------------------------- */

typedef struct rd {
    const uint8_t *b;
    size_t n, pos; /* n excludes the trailer */
    const char *src;
    cg_error *err;
} rd;

static uint32_t get_u32(rd *r) {
    const uint8_t *p = r->b + r->pos;
    r->pos += 4;
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint64_t get_u64(rd *r) {
    uint64_t lo = get_u32(r);
    return lo | (uint64_t)get_u32(r) << 32;
}
static float get_f32(rd *r) {
    uint32_t u = get_u32(r);
    float x;
    memcpy(&x, &u, 4);
    return x;
}
static double get_f64(rd *r) {
    uint64_t u = get_u64(r);
    double x;
    memcpy(&x, &u, 8);
    return x;
}
static void get_mask(rd *r, uint64_t m[8]) {
    for (int i = 0; i < 8; i++) m[i] = get_u64(r);
}
static int have(const rd *r, size_t k) { return r->n - r->pos >= k; }

#define FAIL(at, ...) fail(r, (at), __VA_ARGS__)
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static cg_result fail(rd *r, size_t at, const char *fmt, ...) {
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return cg_error_set(r->err, CG_ERR_PARSE, "%.100s: byte %zu: %s", r->src, at, msg);
}

static cg_result read_body(rd *r, cg_volume *v) {
    size_t at = CG_VOLUME_MAGIC_LEN + 8;
    double voxel = get_f64(r), origin[3];
    if (!isfinite(voxel) || !(voxel > 0)) return FAIL(at, "voxel size %g is not a positive number", voxel);
    for (int c = 0; c < 3; c++) {
        origin[c] = get_f64(r);
        if (!isfinite(origin[c])) return FAIL(at + 8 + 8 * (size_t)c, "origin %c is not finite", "xyz"[c]);
    }
    float bg = get_f32(r);
    if (!isfinite(bg)) return FAIL(48, "background value is not finite");
    uint32_t cls = get_u32(r);
    if (cls > CG_VOL_UNSIGNED) return FAIL(52, "grid class %u is not one of 0..3", cls);
    uint32_t nnodes = get_u32(r), nleaves = get_u32(r), namelen = get_u32(r), flags = get_u32(r);
    if (namelen > NAME_MAX_LEN) return FAIL(64, "grid name of %u bytes (at most %u)", namelen, NAME_MAX_LEN);
    if (flags) return FAIL(68, "flags 0x%x: none is defined", flags);
    if (!have(r, namelen)) return FAIL(r->pos, "the grid name runs past the end");
    if (memchr(r->b + r->pos, 0, namelen)) return FAIL(r->pos, "the grid name holds a NUL byte");
    cg_volume_init(v, voxel, bg, (cg_vol_class)cls);
    memcpy(v->origin, origin, sizeof origin);
    memcpy(v->name, r->b + r->pos, namelen);
    v->name[namelen] = 0;
    r->pos += namelen;
    /* the counts against the bytes left, before anything is made */
    uint64_t least = (uint64_t)nnodes * NODE_MIN + (uint64_t)nleaves * LEAF_MIN;
    if (least > r->n - r->pos)
        return FAIL(56, "%u nodes and %u leaves need at least %llu bytes, %zu are left", nnodes, nleaves,
                    (unsigned long long)least, r->n - r->pos);
    if ((uint64_t)nleaves > (uint64_t)nnodes * CG_VOL_NODE_SLOTS)
        return FAIL(60, "%u leaves do not fit in %u nodes", nleaves, nnodes);
    /* each node's tile mask, until the leaves are in: a leaf may not land on a tile */
    uint64_t (*tiles)[8] = malloc(((size_t)nnodes + 1) * sizeof *tiles);
    if (!tiles) return cg_error_set(r->err, CG_ERR_NOMEM, "%.100s: out of memory", r->src);
    cg_result res = CG_OK;
    for (uint32_t n = 0; n < nnodes && res == CG_OK; n++) {
        size_t rec = r->pos;
        if (!have(r, NODE_MIN)) {
            res = FAIL(rec, "node %u runs past the end", n);
            break;
        }
        int32_t o[3];
        for (int c = 0; c < 3; c++) o[c] = (int32_t)get_u32(r);
        for (int c = 0; c < 3 && res == CG_OK; c++) {
            if (o[c] & 63) res = FAIL(rec, "node origin (%d,%d,%d) is not a multiple of 64", o[0], o[1], o[2]);
            else if (o[c] <= -VOL_LIMIT || o[c] >= VOL_LIMIT)
                res = FAIL(rec, "node origin (%d,%d,%d) is beyond +-2^30", o[0], o[1], o[2]);
        }
        if (res != CG_OK) break;
        if (cg_volume_find_node(v, o[0], o[1], o[2])) {
            res = FAIL(rec, "node (%d,%d,%d) appears twice", o[0], o[1], o[2]);
            break;
        }
        uint64_t *m = tiles[n];
        get_mask(r, m);
        uint32_t nt = popcount512(m);
        if (!have(r, 4u * (size_t)nt)) {
            res = FAIL(rec, "node (%d,%d,%d): %u tile values run past the end", o[0], o[1], o[2], nt);
            break;
        }
        cg_vol_node *nd = cg_volume_touch_node(v, o[0], o[1], o[2]);
        if (!nd) {
            res = cg_error_set(r->err, CG_ERR_NOMEM, "%.100s: out of memory at node %u", r->src, n);
            break;
        }
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            if (!((m[s >> 6] >> (s & 63)) & 1u)) continue;
            size_t vat = r->pos;
            float t = get_f32(r);
            if (!isfinite(t)) {
                res = FAIL(vat, "node (%d,%d,%d): tile %u is %s", o[0], o[1], o[2], s, isnan(t) ? "NaN" : "infinite");
                break;
            }
            nd->tile[s] = t;
        }
    }
    float nbg = -bg;
    /* the count was checked against the bytes left: room for exactly that many */
    if (nleaves && res == CG_OK && cg_volume_reserve(v, nleaves))
        res = cg_error_set(r->err, CG_ERR_NOMEM, "%.100s: out of memory for %u leaves", r->src, nleaves);
    for (uint32_t i = 0; i < nleaves && res == CG_OK; i++) {
        size_t rec = r->pos;
        if (!have(r, LEAF_MIN)) {
            res = FAIL(rec, "leaf %u runs past the end", i);
            break;
        }
        int32_t o[3];
        for (int c = 0; c < 3; c++) o[c] = (int32_t)get_u32(r);
        if ((o[0] | o[1] | o[2]) & 7) {
            res = FAIL(rec, "leaf origin (%d,%d,%d) is not a multiple of 8", o[0], o[1], o[2]);
            break;
        }
        const cg_vol_node *nd = cg_volume_find_node(v, o[0], o[1], o[2]);
        if (!nd) {
            res = FAIL(rec, "leaf (%d,%d,%d) lies in no node of the stream", o[0], o[1], o[2]);
            break;
        }
        unsigned s = CG_VOL_OFFSET((o[0] >> 3) & 7, (o[1] >> 3) & 7, (o[2] >> 3) & 7);
        if (node_has_leaf(nd, s)) {
            res = FAIL(rec, "leaf (%d,%d,%d) appears twice", o[0], o[1], o[2]);
            break;
        }
        if ((tiles[nd->index][s >> 6] >> (s & 63)) & 1u) {
            res = FAIL(rec, "leaf (%d,%d,%d) lies on a tile of its node", o[0], o[1], o[2]);
            break;
        }
        uint8_t enc = r->b[r->pos++];
        if (enc != ENC_FULL && enc != ENC_SPARSE) {
            res = FAIL(rec + 12, "leaf (%d,%d,%d): encoding %u is not 0 or 1", o[0], o[1], o[2], enc);
            break;
        }
        uint64_t act[8], neg[8] = {0};
        get_mask(r, act);
        uint32_t na = popcount512(act);
        if (enc == ENC_SPARSE) {
            get_mask(r, neg);
            int bad = 0;
            for (int w = 0; w < 8; w++) bad |= (neg[w] & act[w]) != 0;
            if (bad) {
                res = FAIL(rec + 77, "leaf (%d,%d,%d): sign bits set on active voxels", o[0], o[1], o[2]);
                break;
            }
        }
        size_t need = enc == ENC_SPARSE ? 4u * (size_t)na : 4u * CG_VOL_LEAF_VOXELS;
        if (!have(r, need)) {
            res = FAIL(rec, "leaf (%d,%d,%d): values run past the end", o[0], o[1], o[2]);
            break;
        }
        cg_vol_leaf *l = cg_volume_touch_leaf(v, o[0], o[1], o[2]);
        if (!l) {
            res = cg_error_set(r->err, CG_ERR_NOMEM, "%.100s: out of memory at leaf %u", r->src, i);
            break;
        }
        memcpy(l->active, act, sizeof act);
        for (unsigned k = 0; k < CG_VOL_LEAF_VOXELS; k++) {
            int on = (int)((act[k >> 6] >> (k & 63)) & 1u);
            if (enc == ENC_SPARSE && !on) {
                l->v[k] = (neg[k >> 6] >> (k & 63)) & 1u ? nbg : bg;
                continue;
            }
            size_t vat = r->pos;
            float x = get_f32(r);
            if (!isfinite(x)) {
                res = FAIL(vat, "leaf (%d,%d,%d): voxel %u is %s", o[0], o[1], o[2], k, isnan(x) ? "NaN" : "infinite");
                break;
            }
            l->v[k] = x;
        }
    }
    free(tiles);
    if (res != CG_OK) return res;
    if (r->pos != r->n) return FAIL(r->pos, "%zu bytes after the last leaf", r->n - r->pos);
    return CG_OK;
}

cg_result cg_volume_read_mem(const uint8_t *buf, size_t n, const char *src, cg_volume *v, cg_error *err) {
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
    if (!src) src = "<memory>";
    if (n < CG_VOLUME_MAGIC_LEN || memcmp(buf, CG_VOLUME_MAGIC, CG_VOLUME_MAGIC_LEN))
        return cg_error_set(err, CG_ERR_PARSE, "%.100s: byte 0: not a cg volume stream (no CGVOL1 magic)", src);
    if (n < HDR_SIZE + TRAILER)
        return cg_error_set(err, CG_ERR_PARSE, "%.100s: byte %zu: truncated: the header alone is %d bytes", src, n,
                            HDR_SIZE + TRAILER);
    rd r = {buf, n - TRAILER, CG_VOLUME_MAGIC_LEN, src, err};
    uint64_t total = get_u64(&r);
    if (total > n)
        return cg_error_set(err, CG_ERR_PARSE, "%.100s: byte %zu: truncated: the stream says %llu bytes", src, n,
                            (unsigned long long)total);
    if (total < n)
        return cg_error_set(err, CG_ERR_PARSE, "%.100s: byte %llu: %llu bytes after the end of the stream", src,
                            (unsigned long long)total, (unsigned long long)(n - total));
    uint32_t t[256];
    crc_table(t);
    uint32_t crc = crc_update(t, 0, buf, n - TRAILER);
    rd tr = {buf, n, n - TRAILER, src, err};
    uint32_t stored = get_u32(&tr);
    if (crc != stored)
        return cg_error_set(err, CG_ERR_PARSE, "%.100s: byte %zu: checksum mismatch (CRC-32 %08x, stored %08x): the stream is damaged",
                            src, n - TRAILER, crc, stored);
    cg_result res = read_body(&r, v);
    if (res != CG_OK) cg_volume_free(v);
    return res;
}

/* ---- formats and files ------------------------------------------------------ */

int cg_volume_sniff(const uint8_t *buf, size_t n) {
    if (n >= CG_VOLUME_MAGIC_LEN && !memcmp(buf, CG_VOLUME_MAGIC, CG_VOLUME_MAGIC_LEN)) return CG_VOLFMT_NATIVE;
    /* OpenVDB: int32 0x56444220 little-endian, then the file version */
    if (n >= 8 && buf[0] == 0x20 && buf[1] == 0x42 && buf[2] == 0x44 && buf[3] == 0x56) return CG_VOLFMT_VDB;
    if (cg_binvox_sniff(buf, n)) return CG_VOLFMT_BINVOX;
    return cg_scalar_sniff(buf, n); /* NRRD, MetaImage */
}

int cg_volume_format_by_name(const char *name) {
    if (!name) return CG_VOLFMT_NONE;
    if (!strcasecmp(name, "cgv")) return CG_VOLFMT_NATIVE;
    if (!strcasecmp(name, "vdb")) return CG_VOLFMT_VDB;
    return CG_VOLFMT_NONE;
}

int cg_volume_format_by_path(const char *path) {
    const char *dot = path ? strrchr(path, '.') : NULL;
    const char *slash = path ? strrchr(path, '/') : NULL;
    if (!dot || (slash && dot < slash)) return CG_VOLFMT_NONE;
    return cg_volume_format_by_name(dot + 1);
}

const char *cg_vol_class_name(cg_vol_class c) {
    switch (c) {
    case CG_VOL_LEVEL_SET: return "level_set";
    case CG_VOL_FOG: return "fog";
    case CG_VOL_UNSIGNED: return "unsigned";
    default: return "unknown";
    }
}

static cg_result no_vdb(const char *src, cg_error *err) {
    return cg_error_set(err, CG_ERR_UNSUPPORTED,
                        "%.200s: OpenVDB support not built (apt-get install libopenvdb-dev)", src);
}

cg_result cg_volume_read_any(const uint8_t *buf, size_t n, const char *src, const cg_volume_read_options *o,
                             cg_volume *v, cg_error *err) {
    static const cg_volume_read_options none = {0};
    if (!o) o = &none;
    if (!src) src = "<memory>";
    int kind = cg_volume_sniff(buf, n);
    if (kind == CG_VOLFMT_VDB) {
        cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
        if (!o->vdb_read) return no_vdb(src, err);
        cg_result r = o->vdb_read(buf, n, src, o->grid, v, err);
        if (r != CG_OK) cg_volume_free(v);
        return r;
    }
    if (kind == CG_VOLFMT_BINVOX) return cg_read_binvox(buf, n, src, v, err);
    if (kind == CG_VOLFMT_NRRD || kind == CG_VOLFMT_META)
        return (kind == CG_VOLFMT_NRRD ? cg_nrrd_read : cg_metaimage_read)(buf, n, src, o->path, v, err);
    if (kind != CG_VOLFMT_NATIVE) {
        cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
        return cg_error_set(err, CG_ERR_PARSE,
                            "%.200s: byte 0: not a volume (neither a cg volume stream, OpenVDB, NRRD, MetaImage nor binvox)",
                            src);
    }
    cg_result r = cg_volume_read_mem(buf, n, src, v, err);
    if (r == CG_OK && o->grid && strcmp(o->grid, v->name)) {
        r = cg_error_set(err, CG_ERR_INVALID, "%.200s: no grid '%.64s' (the stream holds '%s')", src, o->grid, v->name);
        cg_volume_free(v);
    }
    return r;
}

cg_result cg_volume_read_file(const char *path, const cg_volume_read_options *o, cg_volume *v, cg_error *err) {
    uint8_t *data;
    size_t size;
    int mapped;
    const char *name = strcmp(path, "-") ? path : "<stdin>";
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
    cg_result r = cg_file_load(path, &data, &size, &mapped, err);
    if (r != CG_OK) return r;
    cg_volume_read_options with_path = {0};
    if (o) with_path = *o;
    if (!with_path.path && strcmp(path, "-")) with_path.path = path;
    r = cg_volume_read_any(data, size, name, &with_path, v, err);
    cg_file_release(data, size, mapped);
    return r;
}

static cg_result pick_format(const char *path, const char *format, int *kind, cg_error *err) {
    if (format) {
        if (!(*kind = cg_volume_format_by_name(format)))
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "unknown volume format '%.100s' (cgv or vdb)", format);
    } else if (path && strcmp(path, "-")) {
        if (!(*kind = cg_volume_format_by_path(path)))
            return cg_error_set(err, CG_ERR_UNSUPPORTED,
                                "%.300s: cannot tell the volume format from the extension; use -f cgv or -f vdb", path);
    } else {
        *kind = CG_VOLFMT_NATIVE; /* the stream between cg commands */
    }
    return CG_OK;
}

cg_result cg_volume_write_out(const cg_volume *v, cg_out *out, const char *format, const cg_volume_write_options *o,
                              cg_error *err) {
    int kind;
    cg_result r = pick_format(out->path, format, &kind, err);
    if (r != CG_OK) return r;
    const char *name = strcmp(out->path, "-") ? out->path : "<stdout>";
    if (kind == CG_VOLFMT_VDB) {
        if (!o || !o->vdb_write) return no_vdb(name, err);
        r = o->vdb_write(out->f, v, err);
    } else {
        r = cg_volume_write(out->f, v, err);
    }
    if (r != CG_OK && err && !strstr(err->msg, name)) {
        char msg[sizeof err->msg];
        memcpy(msg, err->msg, sizeof msg);
        cg_error_set(err, r, "%.200s: %.300s", name, msg);
    }
    return r;
}

cg_result cg_volume_write_file(const cg_volume *v, const char *path, const char *format,
                               const cg_volume_write_options *o, cg_error *err) {
    int kind;
    /* a bad format fails before anything is created */
    cg_result r = pick_format(path, format, &kind, err);
    if (r != CG_OK) return r;
    cg_out out;
    if ((r = cg_out_open(&out, path, err)) != CG_OK) return r;
    if ((r = cg_volume_write_out(v, &out, format, o, err)) != CG_OK) {
        cg_out_abort(&out);
        return r;
    }
    return cg_out_commit(&out, err);
}
