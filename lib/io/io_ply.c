/* io_ply.c - PLY reader and writer (ascii, binary little/big endian).
 *
 * Reader: any scalar and list property types; element "vertex" (x y z and
 * the usual attribute names), "face" (vertex_indices / vertex_index list,
 * polygons of any size), "tristrips" (vertex_indices with -1 restarts,
 * expanded to triangles with alternate ones flipped so that orientation is
 * kept, degenerate strip triangles dropped).  Every other element and
 * property is skipped.  The binary common layouts have fast paths: vertex
 * records without lists are loaded column by column, face records with a
 * single list of 3 four-byte indices are copied by a tight loop.
 *
 * Validation: the header's counts are bounded by the bytes that follow it
 * before anything is allocated; every list count, index and coordinate is
 * checked; errors name "<src>: line N:" (header, ascii) or "<src>: byte N:"
 * (binary data).
 *
 * Writer: binary little-endian by default, opt->big_endian, opt->ascii.
 * Attributes: nx ny nz, s t, red green blue alpha (uchar when every colour
 * is exactly k/255, float otherwise, so colours always round-trip).
 * Dropped attributes (opt->no_uvs ...) are welded away first
 * (cg__write_mesh), except under opt->tristrips, whose indices are the
 * mesh's own.
 *
 * UV NAMES.  "s t" are written, as Blender's exporter does: every Blender
 * importer reads them (the Python one before 3.6 reads nothing else; the
 * C++ one also takes u v and texture_u texture_v), and so do Assimp and
 * trimesh; meshio keeps any property as point data under its own name;
 * Open3D reads no PLY uvs at all.  MeshLab reads texture_u/texture_v only,
 * the one notable reader missed; the reader here takes all of those names.
 */
#include "cg_alloc_internal.h"
#include "cg_io.h"
#include "io_internal.h"

#include <errno.h>
#include <stdarg.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <sys/mman.h>

enum { T_NONE, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 };
static const uint8_t type_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
static const char *const type_name[] = {"?", "char", "uchar", "short", "ushort", "int", "uint", "float", "double"};

enum { FMT_ASCII, FMT_LE, FMT_BE };
enum { E_OTHER, E_VERTEX, E_FACE, E_STRIPS };

/* Vertex channels: where a vertex property lands. */
enum { CH_X, CH_Y, CH_Z, CH_NX, CH_NY, CH_NZ, CH_U, CH_V, CH_R, CH_G, CH_B, CH_A, CH_COUNT };

typedef struct ply_prop {
    char name[64];
    uint8_t type;       /* scalar type; for lists the item type */
    uint8_t count_type; /* list count type, T_NONE for a scalar */
    int8_t channel;     /* vertex channel, or -1 */
    uint8_t is_index;   /* the face / strip index list */
} ply_prop;

typedef struct ply_elem {
    char name[64];
    uint64_t count;
    uint32_t first, nprops; /* into ply_reader.props */
    int kind;
    unsigned long line;     /* header line, for messages */
} ply_elem;

typedef struct ply_reader {
    const uint8_t *buf, *end;
    const char *src;
    cg_error *err;
    int format, swap;
    int allow_nonfinite; /* cg_read_options: NaN/Inf positions accepted */
    ply_elem *elems;
    uint32_t nelems, cap_elems;
    ply_prop *props;
    uint32_t nprops, cap_props;

    uint32_t nv;
    unsigned attrs;
    float *pos, *nrm, *uv, *col;

    uint32_t *corners;
    size_t ncorners, cap_corners;
    uint32_t *offsets; /* NULL while every face is a triangle */
    size_t nf, cap_offsets;
} ply_reader;

static const char *src_name(const char *src) { return src ? src : "<ply>"; }

/* "src: line N: what" for text, "src: byte N: what" for binary data. */
static cg_result vfail(ply_reader *r, const uint8_t *at, int by_byte, const char *fmt, va_list ap) {
    char what[400];
    vsnprintf(what, sizeof what, fmt, ap);
    if (by_byte)
        return cg_error_set(r->err, CG_ERR_PARSE, "%s: byte %zu: %s", src_name(r->src), (size_t)(at - r->buf), what);
    return cg_error_set(r->err, CG_ERR_PARSE, "%s: line %lu: %s", src_name(r->src), cg_line_of(r->buf, at), what);
}

#if defined(__GNUC__)
#define PLY_PRINTF __attribute__((format(printf, 3, 4)))
#else
#define PLY_PRINTF
#endif
static cg_result fail_line(ply_reader *r, const uint8_t *at, const char *fmt, ...) PLY_PRINTF;
static cg_result fail_byte(ply_reader *r, const uint8_t *at, const char *fmt, ...) PLY_PRINTF;
static cg_result fail_line(ply_reader *r, const uint8_t *at, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    cg_result rc = vfail(r, at, 0, fmt, ap);
    va_end(ap);
    return rc;
}
static cg_result fail_byte(ply_reader *r, const uint8_t *at, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    cg_result rc = vfail(r, at, 1, fmt, ap);
    va_end(ap);
    return rc;
}

/* Either message style, by format. */
static cg_result fail_at(ply_reader *r, const uint8_t *at, const char *what) {
    return r->format == FMT_ASCII ? fail_line(r, at, "%s", what) : fail_byte(r, at, "%s", what);
}

static cg_result nomem(ply_reader *r) {
    return cg_error_set(r->err, CG_ERR_NOMEM, "%s: out of memory", src_name(r->src));
}

/* ---- header ------------------------------------------------------------------ */

static int parse_type(const uint8_t *w, size_t n) {
    static const struct { const char *s; int t; } names[] = {
        {"char", T_I8}, {"uchar", T_U8}, {"short", T_I16}, {"ushort", T_U16}, {"int", T_I32},
        {"uint", T_U32}, {"float", T_F32}, {"double", T_F64}, {"int8", T_I8}, {"uint8", T_U8},
        {"int16", T_I16}, {"uint16", T_U16}, {"int32", T_I32}, {"uint32", T_U32},
        {"float32", T_F32}, {"float64", T_F64}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strlen(names[i].s) == n && memcmp(names[i].s, w, n) == 0) return names[i].t;
    return T_NONE;
}

/* Next whitespace-separated word on the current line. */
static size_t next_word(const uint8_t **pp, const uint8_t *end, const uint8_t **w) {
    const uint8_t *p = cg_skip_hspace(*pp, end);
    *w = p;
    while (p < end && !cg_is_space(*p)) p++;
    *pp = p;
    return (size_t)(p - *w);
}

static int word_is(const uint8_t *w, size_t n, const char *s) { return strlen(s) == n && memcmp(w, s, n) == 0; }

static int channel_of(const char *name) {
    static const struct { const char *s; int ch; } names[] = {
        {"x", CH_X}, {"y", CH_Y}, {"z", CH_Z}, {"nx", CH_NX}, {"ny", CH_NY}, {"nz", CH_NZ},
        {"normal_x", CH_NX}, {"normal_y", CH_NY}, {"normal_z", CH_NZ},
        {"u", CH_U}, {"v", CH_V}, {"s", CH_U}, {"t", CH_V}, {"texture_u", CH_U}, {"texture_v", CH_V},
        {"texture_s", CH_U}, {"texture_t", CH_V},
        {"red", CH_R}, {"green", CH_G}, {"blue", CH_B}, {"alpha", CH_A},
        {"diffuse_red", CH_R}, {"diffuse_green", CH_G}, {"diffuse_blue", CH_B}, {"diffuse_alpha", CH_A}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strcmp(names[i].s, name) == 0) return names[i].ch;
    return -1;
}

/* Decide which properties feed which channel once an element is complete:
 * an attribute is taken only when its whole set is there (nx ny nz; u v;
 * red green blue [alpha]); the first property of a given channel wins. */
static cg_result finish_element(ply_reader *r, ply_elem *e, const uint8_t *line_at) {
    if (e->kind == E_VERTEX) {
        int have[CH_COUNT] = {0};
        for (uint32_t i = 0; i < e->nprops; i++) {
            ply_prop *pr = &r->props[e->first + i];
            pr->channel = -1;
            if (pr->count_type != T_NONE) continue;
            int ch = channel_of(pr->name);
            if (ch >= 0 && !have[ch]) { have[ch] = 1; pr->channel = (int8_t)ch; }
        }
        if (!have[CH_X] || !have[CH_Y] || !have[CH_Z])
            return fail_line(r, line_at, "element vertex has no scalar x, y and z properties");
        int keep[CH_COUNT];
        for (int c = 0; c < CH_COUNT; c++) keep[c] = have[c];
        if (!(have[CH_NX] && have[CH_NY] && have[CH_NZ])) keep[CH_NX] = keep[CH_NY] = keep[CH_NZ] = 0;
        if (!(have[CH_U] && have[CH_V])) keep[CH_U] = keep[CH_V] = 0;
        if (!(have[CH_R] && have[CH_G] && have[CH_B])) keep[CH_R] = keep[CH_G] = keep[CH_B] = keep[CH_A] = 0;
        for (uint32_t i = 0; i < e->nprops; i++) {
            ply_prop *pr = &r->props[e->first + i];
            if (pr->channel >= 0 && !keep[(int)pr->channel]) pr->channel = -1;
        }
        r->attrs = (keep[CH_NX] ? CG_ATTR_NORMAL : 0u) | (keep[CH_U] ? CG_ATTR_UV : 0u) |
                   (keep[CH_R] ? CG_ATTR_COLOR : 0u);
    } else if (e->kind == E_FACE || e->kind == E_STRIPS) {
        int found = 0;
        for (uint32_t i = 0; i < e->nprops; i++) {
            ply_prop *pr = &r->props[e->first + i];
            pr->channel = -1;
            if (!found && pr->count_type != T_NONE &&
                (strcmp(pr->name, "vertex_indices") == 0 || strcmp(pr->name, "vertex_index") == 0)) {
                if (pr->type == T_F32 || pr->type == T_F64)
                    return fail_line(r, line_at, "element %s: %s is a list of %s, not of integers", e->name,
                                     pr->name, type_name[pr->type]);
                pr->is_index = 1;
                found = 1;
            }
        }
        if (!found) {
            if (e->kind == E_FACE && e->count > 0)
                return fail_line(r, line_at, "element face has no vertex_indices list");
            e->kind = E_OTHER;
        }
    }
    return CG_OK;
}

static cg_result parse_header(ply_reader *r, const uint8_t **data) {
    const uint8_t *p = r->buf, *end = r->end;
    if (end - p < 4 || memcmp(p, "ply", 3) != 0 || !(p[3] == '\n' || (p[3] == '\r' && end - p > 4 && p[4] == '\n')))
        return cg_error_set(r->err, CG_ERR_PARSE, "%s: line 1: not a PLY file (no \"ply\" magic line)",
                            src_name(r->src));
    p = cg_skip_line(p, end);
    int have_format = 0;
    ply_elem *cur = NULL;
    for (;;) {
        if (p >= end) return fail_line(r, p, "header has no end_header line");
        const uint8_t *line = p, *w;
        const uint8_t *eol = cg_skip_line(p, end);
        size_t n = next_word(&p, end, &w);
        if (n == 0) {
            /* blank header line: tolerated */
        } else if (word_is(w, n, "comment") || word_is(w, n, "obj_info")) {
            /* ignored */
        } else if (word_is(w, n, "format")) {
            n = next_word(&p, end, &w);
            if (word_is(w, n, "ascii")) r->format = FMT_ASCII;
            else if (word_is(w, n, "binary_little_endian")) r->format = FMT_LE;
            else if (word_is(w, n, "binary_big_endian")) r->format = FMT_BE;
            else return fail_line(r, line, "unknown PLY format \"%.*s\"", (int)(n > 40 ? 40 : n), (const char *)w);
            n = next_word(&p, end, &w);
            if (n == 0 || w[0] != '1') return fail_line(r, line, "unsupported PLY version (expected 1.0)");
            have_format = 1;
        } else if (word_is(w, n, "element")) {
            if (cur) {
                cg_result rc = finish_element(r, cur, line);
                if (rc != CG_OK) return rc;
            }
            n = next_word(&p, end, &w);
            if (n == 0) return fail_line(r, line, "element without a name");
            if (n >= sizeof r->elems[0].name) return fail_line(r, line, "element name too long");
            const uint8_t *num;
            size_t nn = next_word(&p, end, &num);
            int64_t count;
            const uint8_t *q = num;
            if (nn == 0 || !cg_parse_i64(&q, num + nn, &count) || q != num + nn || count < 0)
                return fail_line(r, line, "element %.*s: bad count \"%.*s\"", (int)n, (const char *)w,
                                 (int)(nn > 40 ? 40 : nn), (const char *)num);
            if (r->nelems == r->cap_elems) {
                uint32_t cap = r->cap_elems ? 2 * r->cap_elems : 8;
                ply_elem *ne = realloc(r->elems, cap * sizeof *ne);
                if (!ne) return nomem(r);
                r->elems = ne;
                r->cap_elems = cap;
            }
            cur = &r->elems[r->nelems++];
            memset(cur, 0, sizeof *cur);
            memcpy(cur->name, w, n);
            cur->count = (uint64_t)count;
            cur->first = r->nprops;
            cur->line = cg_line_of(r->buf, line);
            cur->kind = strcmp(cur->name, "vertex") == 0 ? E_VERTEX
                      : strcmp(cur->name, "face") == 0 ? E_FACE
                      : strcmp(cur->name, "tristrips") == 0 ? E_STRIPS : E_OTHER;
            for (uint32_t i = 0; i + 1 < r->nelems; i++)
                if (cur->kind != E_OTHER && r->elems[i].kind == cur->kind)
                    return fail_line(r, line, "second \"%s\" element", cur->name);
        } else if (word_is(w, n, "property")) {
            if (!cur) return fail_line(r, line, "property before any element");
            ply_prop pr;
            memset(&pr, 0, sizeof pr);
            n = next_word(&p, end, &w);
            if (word_is(w, n, "list")) {
                n = next_word(&p, end, &w);
                pr.count_type = (uint8_t)parse_type(w, n);
                if (pr.count_type == T_NONE || pr.count_type == T_F32 || pr.count_type == T_F64)
                    return fail_line(r, line, "bad list count type \"%.*s\"", (int)(n > 40 ? 40 : n), (const char *)w);
                n = next_word(&p, end, &w);
            }
            pr.type = (uint8_t)parse_type(w, n);
            if (pr.type == T_NONE)
                return fail_line(r, line, "unknown property type \"%.*s\"", (int)(n > 40 ? 40 : n), (const char *)w);
            n = next_word(&p, end, &w);
            if (n == 0) return fail_line(r, line, "property without a name");
            if (n >= sizeof pr.name) return fail_line(r, line, "property name too long");
            memcpy(pr.name, w, n);
            pr.channel = -1;
            if (r->nprops == r->cap_props) {
                uint32_t cap = r->cap_props ? 2 * r->cap_props : 32;
                ply_prop *np = realloc(r->props, cap * sizeof *np);
                if (!np) return nomem(r);
                r->props = np;
                r->cap_props = cap;
            }
            r->props[r->nprops++] = pr;
            cur->nprops++;
        } else if (word_is(w, n, "end_header")) {
            if (!have_format) return fail_line(r, line, "header has no format line");
            if (cur) {
                cg_result rc = finish_element(r, cur, line);
                if (rc != CG_OK) return rc;
            }
            *data = eol;
            return CG_OK;
        } else {
            return fail_line(r, line, "unexpected header line \"%.*s\"", (int)(n > 40 ? 40 : n), (const char *)w);
        }
        if (r->nelems > 100000 || r->nprops > 1000000) return fail_line(r, line, "too many elements or properties");
        p = eol;
    }
}

/* Fewest bytes one record of e can take: bounds the header counts. */
static uint64_t min_record_bytes(const ply_reader *r, const ply_elem *e) {
    uint64_t s = 0;
    for (uint32_t i = 0; i < e->nprops; i++) {
        const ply_prop *pr = &r->props[e->first + i];
        if (r->format == FMT_ASCII) s += 2; /* a digit and a separator */
        else s += type_size[pr->count_type != T_NONE ? pr->count_type : pr->type];
    }
    return s;
}

static cg_result check_counts(ply_reader *r, const uint8_t *data) {
    const uint64_t avail = (uint64_t)(r->end - data);
    /* ascii: the very last value may lack its separator */
    const uint64_t slack = r->format == FMT_ASCII ? 1 : 0;
    uint64_t need = 0;
    for (uint32_t i = 0; i < r->nelems; i++) {
        const ply_elem *e = &r->elems[i];
        const uint64_t rec = min_record_bytes(r, e);
        int bad = (e->kind == E_VERTEX || e->kind == E_FACE) && e->count > UINT32_MAX - 1;
        if (!bad && rec) {
            bad = e->count > avail / rec + 1;
            if (!bad) {
                need += e->count * rec; /* no overflow: count * rec <= avail + rec */
                bad = need > avail + slack;
            }
        }
        if (bad)
            return cg_error_set(r->err, CG_ERR_PARSE,
                                "%s: line %lu: element %s declares %" PRIu64 " records, more than the %" PRIu64
                                " bytes after the header can hold",
                                src_name(r->src), e->line, e->name, e->count, avail);
    }
    return CG_OK;
}

/* ---- face accumulation --------------------------------------------------------- */


static cg_result reserve_corners(ply_reader *r, size_t extra) {
    if (extra > UINT32_MAX || r->ncorners + extra > UINT32_MAX)
        return cg_error_set(r->err, CG_ERR_PARSE, "%s: more than 2^32 face corners", src_name(r->src));
    if (r->ncorners + extra <= r->cap_corners) return CG_OK;
    size_t cap = r->cap_corners ? r->cap_corners : 1024;
    while (cap < r->ncorners + extra) cap *= 2;
    uint32_t *c = realloc(r->corners, cap * sizeof *c);
    if (!c) return nomem(r);
    cg_hint_huge(c, cap * sizeof *c);
    r->corners = c;
    r->cap_corners = cap;
    return CG_OK;
}

/* Record a face whose k corners were just appended to r->corners. */
static cg_result add_face(ply_reader *r, uint32_t k) {
    if (r->nf >= UINT32_MAX - 1)
        return cg_error_set(r->err, CG_ERR_PARSE, "%s: more than 2^32 faces", src_name(r->src));
    if (!r->offsets && k == 3) { r->nf++; return CG_OK; }
    if (!r->offsets || r->nf + 2 > r->cap_offsets) {
        size_t cap = r->cap_offsets ? 2 * r->cap_offsets : 2 * r->nf + 64;
        uint32_t *o = realloc(r->offsets, cap * sizeof *o);
        if (!o) return nomem(r);
        if (!r->offsets)
            for (size_t i = 0; i <= r->nf; i++) o[i] = (uint32_t)(3 * i);
        r->offsets = o;
        r->cap_offsets = cap;
    }
    r->offsets[r->nf + 1] = r->offsets[r->nf] + k;
    r->nf++;
    return CG_OK;
}

/* Triangle strip state: the last two indices and the position in the strip. */
typedef struct strip_state { uint32_t a, b; uint64_t n; } strip_state;

static cg_result strip_push(ply_reader *r, strip_state *s, uint32_t v) {
    if (s->n >= 2) {
        uint32_t t0 = s->a, t1 = s->b;
        if ((s->n & 1) == 1) { t0 = s->b; t1 = s->a; } /* odd triangles are flipped */
        if (t0 != t1 && t1 != v && t0 != v) {
            cg_result rc = reserve_corners(r, 3);
            if (rc != CG_OK) return rc;
            r->corners[r->ncorners++] = t0;
            r->corners[r->ncorners++] = t1;
            r->corners[r->ncorners++] = v;
            if ((rc = add_face(r, 3)) != CG_OK) return rc;
        }
    }
    s->a = s->b;
    s->b = v;
    s->n++;
    return CG_OK;
}

/* ---- binary data ------------------------------------------------------------------ */

static inline double load_num(const uint8_t *p, int type, int swap) {
    switch (type) {
    case T_I8: return (int8_t)p[0];
    case T_U8: return p[0];
    case T_I16: case T_U16: {
        uint16_t u;
        memcpy(&u, p, 2);
        if (swap) u = cg_bswap16(u);
        return type == T_I16 ? (double)(int16_t)u : (double)u;
    }
    case T_I32: case T_U32: case T_F32: {
        uint32_t u;
        memcpy(&u, p, 4);
        if (swap) u = cg_bswap32(u);
        if (type == T_I32) return (int32_t)u;
        if (type == T_U32) return u;
        float f;
        memcpy(&f, &u, 4);
        return f;
    }
    case T_F64: {
        uint64_t u;
        memcpy(&u, p, 8);
        if (swap) u = cg_bswap64(u);
        double d;
        memcpy(&d, &u, 8);
        return d;
    }
    }
    return 0;
}

static inline int64_t load_int(const uint8_t *p, int type, int swap) {
    switch (type) {
    case T_I8: return (int8_t)p[0];
    case T_U8: return p[0];
    case T_I16: case T_U16: {
        uint16_t u;
        memcpy(&u, p, 2);
        if (swap) u = cg_bswap16(u);
        return type == T_I16 ? (int64_t)(int16_t)u : (int64_t)u;
    }
    default: {
        uint32_t u;
        memcpy(&u, p, 4);
        if (swap) u = cg_bswap32(u);
        return type == T_I32 ? (int64_t)(int32_t)u : (int64_t)u;
    }
    }
}

/* Scale that maps a colour property of this type to [0,1]. */
static float color_scale(int type) {
    return type == T_F32 || type == T_F64 ? 1.0f : type == T_U16 || type == T_I16 ? 65535.0f : 255.0f;
}

static inline void store_channel(ply_reader *r, int ch, size_t i, float v, float scale) {
    switch (ch) {
    case CH_X: case CH_Y: case CH_Z: r->pos[3 * i + (size_t)(ch - CH_X)] = v; break;
    case CH_NX: case CH_NY: case CH_NZ: r->nrm[3 * i + (size_t)(ch - CH_NX)] = v; break;
    case CH_U: case CH_V: r->uv[2 * i + (size_t)(ch - CH_U)] = v; break;
    default: r->col[4 * i + (size_t)(ch - CH_R)] = scale == 1.0f ? v : v / scale; break;
    }
}

/* dst[i*dstride] = value of the property at src + i*sstride, for n records. */
static void load_column(float *dst, size_t dstride, const uint8_t *src, size_t sstride, size_t n, int type,
                        int swap, float scale) {
    size_t i;
    if (type == T_F32) {
        for (i = 0; i < n; i++) {
            uint32_t u;
            memcpy(&u, src + i * sstride, 4);
            if (swap) u = cg_bswap32(u);
            memcpy(dst + i * dstride, &u, 4);
        }
    } else if (type == T_U8) {
        for (i = 0; i < n; i++) dst[i * dstride] = (float)src[i * sstride] / scale;
    } else {
        for (i = 0; i < n; i++) {
            float v = (float)load_num(src + i * sstride, type, swap);
            dst[i * dstride] = scale == 1.0f ? v : v / scale;
        }
    }
}

static cg_result alloc_vertices(ply_reader *r, uint32_t nv) {
    size_t v = nv ? nv : 1;
    r->nv = nv;
    r->pos = malloc(v * 3 * sizeof(float));
    if (r->attrs & CG_ATTR_NORMAL) r->nrm = malloc(v * 3 * sizeof(float));
    if (r->attrs & CG_ATTR_UV) r->uv = malloc(v * 2 * sizeof(float));
    if (r->attrs & CG_ATTR_COLOR) r->col = malloc(v * 4 * sizeof(float));
    if (!r->pos || ((r->attrs & CG_ATTR_NORMAL) && !r->nrm) || ((r->attrs & CG_ATTR_UV) && !r->uv) ||
        ((r->attrs & CG_ATTR_COLOR) && !r->col))
        return nomem(r);
    cg_hint_huge(r->pos, v * 3 * sizeof(float));
    cg_hint_huge(r->nrm, v * 3 * sizeof(float));
    cg_hint_huge(r->uv, v * 2 * sizeof(float));
    cg_hint_huge(r->col, v * 4 * sizeof(float));
    if (r->col)
        for (size_t i = 0; i < nv; i++) r->col[4 * i + 3] = 1.0f; /* alpha when absent */
    return CG_OK;
}

static cg_result check_finite(ply_reader *r, const uint8_t *base, size_t stride, size_t first, size_t n) {
    if (r->allow_nonfinite) return CG_OK;
    for (size_t i = first; i < first + n; i++) {
        const float *p = r->pos + 3 * i;
        if (!cg_finite_f32(p[0]) || !cg_finite_f32(p[1]) || !cg_finite_f32(p[2])) {
            char what[160];
            snprintf(what, sizeof what, "vertex %zu has a non-finite coordinate (%g %g %g)", i, (double)p[0],
                     (double)p[1], (double)p[2]);
            return fail_at(r, base + (i - first) * stride, what);
        }
    }
    return CG_OK;
}

static cg_result bad_index(ply_reader *r, const uint8_t *at, const char *elem, uint64_t rec, int64_t v) {
    char what[200];
    snprintf(what, sizeof what, "%s %" PRIu64 " has vertex index %" PRId64 " out of range (%u vertices)", elem, rec,
             v, r->nv);
    return fail_at(r, at, what);
}

/* Generic binary record walker: handles any layout, one property at a time. */
static cg_result read_binary_generic(ply_reader *r, const ply_elem *e, const uint8_t **pp) {
    const uint8_t *p = *pp, *end = r->end;
    const ply_prop *props = r->props + e->first;
    strip_state st;
    for (uint64_t i = 0; i < e->count; i++) {
        const uint8_t *rec = p;
        memset(&st, 0, sizeof st);
        for (uint32_t k = 0; k < e->nprops; k++) {
            const ply_prop *pr = &props[k];
            if (pr->count_type == T_NONE) {
                size_t sz = type_size[pr->type];
                if ((size_t)(end - p) < sz)
                    return fail_byte(r, p, "data ends inside %s %" PRIu64 " (property %s)", e->name, i, pr->name);
                if (pr->channel >= 0)
                    store_channel(r, pr->channel, (size_t)i, (float)load_num(p, pr->type, r->swap),
                                  pr->channel >= CH_R ? color_scale(pr->type) : 1.0f);
                p += sz;
                continue;
            }
            size_t csz = type_size[pr->count_type], isz = type_size[pr->type];
            if ((size_t)(end - p) < csz)
                return fail_byte(r, p, "data ends inside %s %" PRIu64 " (list %s)", e->name, i, pr->name);
            int64_t cnt = load_int(p, pr->count_type, r->swap);
            const uint8_t *list = p;
            p += csz;
            if (cnt < 0) return fail_byte(r, list, "%s %" PRIu64 ": negative list count %" PRId64, e->name, i, cnt);
            if ((uint64_t)cnt > (uint64_t)(end - p) / isz)
                return fail_byte(r, list, "%s %" PRIu64 ": list %s of %" PRId64 " items runs past the end of the data",
                                 e->name, i, pr->name, cnt);
            if (!pr->is_index) {
                p += (size_t)cnt * isz;
                continue;
            }
            if (e->kind == E_FACE) {
                if (cnt < 3)
                    return fail_byte(r, list, "face %" PRIu64 " has %" PRId64 " vertices (at least 3 needed)", i, cnt);
                cg_result rc = reserve_corners(r, (size_t)cnt);
                if (rc != CG_OK) return rc;
                for (int64_t j = 0; j < cnt; j++, p += isz) {
                    int64_t v = load_int(p, pr->type, r->swap);
                    if (v < 0 || v >= (int64_t)r->nv) return bad_index(r, p, "face", i, v);
                    r->corners[r->ncorners++] = (uint32_t)v;
                }
                if ((rc = add_face(r, (uint32_t)cnt)) != CG_OK) return rc;
            } else { /* tristrips */
                for (int64_t j = 0; j < cnt; j++, p += isz) {
                    int64_t v = load_int(p, pr->type, r->swap);
                    if (v == -1 || (pr->type == T_U32 && v == UINT32_MAX) || (pr->type == T_U16 && v == 0xffff)) {
                        st.n = 0;
                        continue;
                    }
                    if (v < 0 || v >= (int64_t)r->nv) return bad_index(r, p, "tristrip", i, v);
                    cg_result rc = strip_push(r, &st, (uint32_t)v);
                    if (rc != CG_OK) return rc;
                }
            }
        }
        if (e->kind == E_VERTEX) {
            cg_result rc = check_finite(r, rec, 0, (size_t)i, 1);
            if (rc != CG_OK) return rc;
        }
    }
    *pp = p;
    return CG_OK;
}

/* Vertex records without lists: fixed stride, loaded column by column. */
static cg_result read_binary_vertices(ply_reader *r, const ply_elem *e, const uint8_t **pp) {
    const ply_prop *props = r->props + e->first;
    size_t stride = 0, n = r->nv;
    for (uint32_t k = 0; k < e->nprops; k++) stride += type_size[props[k].type];
    const uint8_t *base = *pp;
    if (n && (size_t)(r->end - base) / n < stride)
        return fail_byte(r, r->end, "data ends inside the vertex element (%zu records of %zu bytes needed)", n, stride);
    size_t off = 0;
    if (!r->swap && stride == 12 && props[0].channel == CH_X && props[1].channel == CH_Y &&
        props[2].channel == CH_Z && props[0].type == T_F32 && props[1].type == T_F32 && props[2].type == T_F32) {
        memcpy(r->pos, base, n * 12); /* the plain x y z float layout */
    } else {
        for (uint32_t k = 0; k < e->nprops; k++) {
            const ply_prop *pr = &props[k];
            int ch = pr->channel;
            if (ch >= 0) {
                float *dst;
                size_t ds;
                if (ch <= CH_Z) { dst = r->pos + (ch - CH_X); ds = 3; }
                else if (ch <= CH_NZ) { dst = r->nrm + (ch - CH_NX); ds = 3; }
                else if (ch <= CH_V) { dst = r->uv + (ch - CH_U); ds = 2; }
                else { dst = r->col + (ch - CH_R); ds = 4; }
                load_column(dst, ds, base + off, stride, n, pr->type, r->swap,
                            ch >= CH_R ? color_scale(pr->type) : 1.0f);
            }
            off += type_size[pr->type];
        }
    }
    cg_result rc = check_finite(r, base, stride, 0, n);
    if (rc != CG_OK) return rc;
    *pp = base + n * stride;
    return CG_OK;
}

/* Face records with exactly one list (the indices) among fixed-size
 * properties: two passes, the first sizes the corner array and checks
 * bounds, the second copies (triangles with 4-byte indices: tight loop). */
static cg_result read_binary_faces(ply_reader *r, const ply_elem *e, const uint8_t **pp) {
    const ply_prop *props = r->props + e->first;
    size_t prefix = 0, suffix = 0;
    int csz_t = 0, isz_t = 0, seen = 0;
    for (uint32_t k = 0; k < e->nprops; k++) {
        if (props[k].is_index) { seen = 1; csz_t = props[k].count_type; isz_t = props[k].type; continue; }
        if (seen) suffix += type_size[props[k].type];
        else prefix += type_size[props[k].type];
    }
    const size_t csz = type_size[csz_t], isz = type_size[isz_t];
    const uint8_t *p = *pp, *end = r->end, *start = p;
    const int swap = r->swap;
    const uint64_t nf = e->count;
    uint64_t total = 0;
    int all3 = 1;
    for (uint64_t f = 0; f < nf; f++) {
        const uint8_t *rec = p;
        if ((size_t)(end - p) < prefix + csz)
            return fail_byte(r, rec, "data ends inside face %" PRIu64 " of %" PRIu64, f, nf);
        p += prefix;
        int64_t cnt = csz == 1 && csz_t == T_U8 ? (int64_t)p[0] : load_int(p, csz_t, swap);
        if (cnt < 3)
            return fail_byte(r, p, "face %" PRIu64 " has %" PRId64 " vertices (at least 3 needed)", f, cnt);
        p += csz;
        if ((uint64_t)cnt > (uint64_t)(end - p) / isz || (size_t)(end - p) - (size_t)cnt * isz < suffix)
            return fail_byte(r, rec, "data ends inside face %" PRIu64 " of %" PRIu64 " (%" PRId64 " vertices)", f, nf,
                             cnt);
        p += (size_t)cnt * isz + suffix;
        total += (uint64_t)cnt;
        all3 &= cnt == 3;
    }
    if (nf == 0) {
        *pp = p;
        return CG_OK; /* nothing to copy, and corners may still be NULL */
    }
    cg_result rc = reserve_corners(r, total > UINT32_MAX ? (size_t)UINT32_MAX + 1 : (size_t)total);
    if (rc != CG_OK) return rc;
    p = start;
    uint32_t *dst = r->corners + r->ncorners;
    const uint32_t nv = r->nv;
    if (all3 && csz == 1 && isz == 4) {
        const size_t step = prefix + 13 + suffix;
        for (uint64_t f = 0; f < nf; f++, p += step, dst += 3) memcpy(dst, p + prefix + 1, 12);
        if (swap)
            for (size_t i = 0; i < 3 * nf; i++) r->corners[r->ncorners + i] = cg_bswap32(r->corners[r->ncorners + i]);
        /* int32 -1 reads as 0xffffffff: one unsigned compare catches both ends */
        uint32_t bad = 0;
        const uint32_t *c = r->corners + r->ncorners;
        for (size_t i = 0; i < 3 * nf; i++) bad |= c[i] >= nv;
        if (bad)
            for (size_t i = 0; i < 3 * nf; i++)
                if (c[i] >= nv) {
                    int64_t v = isz_t == T_I32 ? (int64_t)(int32_t)c[i] : (int64_t)c[i];
                    return bad_index(r, start + (i / 3) * step + prefix + 1 + (i % 3) * 4, "face", i / 3, v);
                }
        r->ncorners += 3 * nf;
        for (uint64_t f = 0; f < nf; f++)
            if ((rc = add_face(r, 3)) != CG_OK) return rc;
    } else {
        for (uint64_t f = 0; f < nf; f++) {
            p += prefix;
            uint32_t cnt = (uint32_t)load_int(p, csz_t, swap);
            p += csz;
            for (uint32_t j = 0; j < cnt; j++, p += isz) {
                int64_t v = load_int(p, isz_t, swap);
                if (v < 0 || v >= (int64_t)nv) return bad_index(r, p, "face", f, v);
                r->corners[r->ncorners++] = (uint32_t)v;
            }
            p += suffix;
            if ((rc = add_face(r, cnt)) != CG_OK) return rc;
        }
    }
    *pp = p;
    return CG_OK;
}

static int has_list(const ply_reader *r, const ply_elem *e, int *nlists) {
    int n = 0;
    for (uint32_t k = 0; k < e->nprops; k++) n += r->props[e->first + k].count_type != T_NONE;
    if (nlists) *nlists = n;
    return n > 0;
}

static cg_result read_binary(ply_reader *r, const uint8_t *p) {
    for (uint32_t i = 0; i < r->nelems; i++) {
        const ply_elem *e = &r->elems[i];
        int nlists;
        has_list(r, e, &nlists);
        cg_result rc;
        if (e->nprops == 0) continue;
        if (e->kind == E_VERTEX && nlists == 0) rc = read_binary_vertices(r, e, &p);
        else if (e->kind == E_FACE && nlists == 1) rc = read_binary_faces(r, e, &p);
        else if (e->kind == E_OTHER && nlists == 0) {
            size_t stride = (size_t)min_record_bytes(r, e);
            if (e->count > (uint64_t)(r->end - p) / stride)
                return fail_byte(r, r->end, "data ends inside element %s (%" PRIu64 " records of %zu bytes)", e->name,
                                 e->count, stride);
            p += (size_t)e->count * stride;
            rc = CG_OK;
        } else {
            rc = read_binary_generic(r, e, &p);
        }
        if (rc != CG_OK) return rc;
    }
    return CG_OK; /* trailing bytes after the last element are tolerated (padding) */
}

/* ---- ascii data ---------------------------------------------------------------------- */

static cg_result ascii_value_error(ply_reader *r, const uint8_t *at, const ply_elem *e, uint64_t i,
                                   const ply_prop *pr, const char *what) {
    const uint8_t *w = at;
    while (w < r->end && !cg_is_space(*w) && w - at < 30) w++;
    if (w == at) return fail_line(r, at, "%s %" PRIu64 ": missing value for %s (%s)", e->name, i, pr->name, what);
    return fail_line(r, at, "%s %" PRIu64 ": bad value \"%.*s\" for %s (%s)", e->name, i, (int)(w - at),
                     (const char *)at, pr->name, what);
}

static int int_in_range(int64_t v, int type) {
    switch (type) {
    case T_I8: return v >= INT8_MIN && v <= INT8_MAX;
    case T_U8: return v >= 0 && v <= UINT8_MAX;
    case T_I16: return v >= INT16_MIN && v <= INT16_MAX;
    case T_U16: return v >= 0 && v <= UINT16_MAX;
    case T_I32: return v >= INT32_MIN && v <= INT32_MAX;
    case T_U32: return v >= 0 && v <= (int64_t)UINT32_MAX;
    }
    return 1;
}

/* One value on the current line; *ok = 0 when it is missing or malformed. */
static inline const uint8_t *ascii_int(const uint8_t *p, const uint8_t *end, int type, int64_t *v, int *ok) {
    const uint8_t *q = p;
    *ok = cg_parse_i64(&q, end, v) && (q == end || cg_is_space(*q)) && int_in_range(*v, type);
    return q;
}

static cg_result read_ascii(ply_reader *r, const uint8_t *p) {
    const uint8_t *end = r->end;
    for (uint32_t ei = 0; ei < r->nelems; ei++) {
        const ply_elem *e = &r->elems[ei];
        const ply_prop *props = r->props + e->first;
        if (e->nprops == 0) continue;
        strip_state st;
        for (uint64_t i = 0; i < e->count; i++) {
            p = cg_skip_space(p, end);
            const uint8_t *rec = p;
            if (p >= end) return fail_line(r, p, "data ends before %s %" PRIu64 " of %" PRIu64, e->name, i, e->count);
            memset(&st, 0, sizeof st);
            for (uint32_t k = 0; k < e->nprops; k++) {
                const ply_prop *pr = &props[k];
                int ok;
                p = cg_skip_hspace(p, end);
                if (pr->count_type == T_NONE) {
                    if (pr->channel < 0) { /* skip the token */
                        const uint8_t *q = p;
                        while (q < end && !cg_is_space(*q)) q++;
                        if (q == p) return ascii_value_error(r, p, e, i, pr, type_name[pr->type]);
                        p = q;
                        continue;
                    }
                    float v;
                    if (pr->type == T_F32 || pr->type == T_F64) {
                        const uint8_t *q = p;
                        if (pr->type == T_F32) ok = cg_parse_f32(&q, end, &v);
                        else { double d; ok = cg_parse_f64(&q, end, &d); v = (float)d; }
                        if (!ok || (q < end && !cg_is_space(*q))) return ascii_value_error(r, p, e, i, pr, type_name[pr->type]);
                        p = q;
                    } else {
                        int64_t iv;
                        const uint8_t *q = ascii_int(p, end, pr->type, &iv, &ok);
                        if (!ok) return ascii_value_error(r, p, e, i, pr, type_name[pr->type]);
                        p = q;
                        v = (float)iv;
                    }
                    store_channel(r, pr->channel, (size_t)i, v, pr->channel >= CH_R ? color_scale(pr->type) : 1.0f);
                    continue;
                }
                int64_t cnt;
                const uint8_t *q = ascii_int(p, end, pr->count_type, &cnt, &ok);
                if (!ok) return ascii_value_error(r, p, e, i, pr, "list count");
                if (cnt < 0 || (uint64_t)cnt > (uint64_t)(end - q))
                    return fail_line(r, p, "%s %" PRIu64 ": list count %" PRId64 " is impossible", e->name, i, cnt);
                p = q;
                if (pr->is_index && e->kind == E_FACE) {
                    if (cnt < 3)
                        return fail_line(r, rec, "face %" PRIu64 " has %" PRId64 " vertices (at least 3 needed)", i, cnt);
                    cg_result rc = reserve_corners(r, (size_t)cnt);
                    if (rc != CG_OK) return rc;
                }
                for (int64_t j = 0; j < cnt; j++) {
                    p = cg_skip_hspace(p, end);
                    if (!pr->is_index) {
                        q = p;
                        while (q < end && !cg_is_space(*q)) q++;
                        if (q == p) return ascii_value_error(r, p, e, i, pr, "list item");
                        p = q;
                        continue;
                    }
                    int64_t v;
                    q = ascii_int(p, end, T_NONE, &v, &ok);
                    if (!ok) return ascii_value_error(r, p, e, i, pr, "vertex index");
                    if (e->kind == E_STRIPS && v == -1) { st.n = 0; p = q; continue; }
                    if (v < 0 || v >= (int64_t)r->nv) return bad_index(r, p, e->kind == E_FACE ? "face" : "tristrip", i, v);
                    p = q;
                    if (e->kind == E_FACE) r->corners[r->ncorners++] = (uint32_t)v;
                    else {
                        cg_result rc = strip_push(r, &st, (uint32_t)v);
                        if (rc != CG_OK) return rc;
                    }
                }
                if (pr->is_index && e->kind == E_FACE) {
                    cg_result rc = add_face(r, (uint32_t)cnt);
                    if (rc != CG_OK) return rc;
                }
            }
            p = cg_skip_hspace(p, end);
            if (p < end && *p != '\n')
                return fail_line(r, p, "%s %" PRIu64 " has more values than the %u properties declared", e->name, i,
                                 e->nprops);
            if (e->kind == E_VERTEX && !r->allow_nonfinite) {
                const float *v = r->pos + 3 * (size_t)i;
                if (!cg_finite_f32(v[0]) || !cg_finite_f32(v[1]) || !cg_finite_f32(v[2]))
                    return fail_line(r, rec, "vertex %" PRIu64 " has a non-finite coordinate (%g %g %g)", i,
                                     (double)v[0], (double)v[1], (double)v[2]);
            }
        }
    }
    p = cg_skip_space(p, end);
    if (p < end) return fail_line(r, p, "unexpected data after the last element");
    return CG_OK;
}

/* ---- entry points --------------------------------------------------------------------- */

static void reader_free(ply_reader *r) {
    free(r->elems); free(r->props);
    free(r->pos); free(r->nrm); free(r->uv); free(r->col);
    free(r->corners); free(r->offsets);
}

cg_result cg_read_ply(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_ply_opts(buf, n, src, NULL, out, err);
}

cg_result cg_read_ply_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err) {
    ply_reader r;
    memset(&r, 0, sizeof r);
    r.allow_nonfinite = opt && opt->allow_nonfinite;
    r.buf = buf;
    r.end = buf + n;
    r.src = src;
    r.err = err;
    cg_mesh_free(out);
    if (!buf || n == 0) return cg_error_set(err, CG_ERR_PARSE, "%s: line 1: empty input", src_name(src));
    const uint8_t *data = NULL;
    cg_result rc = parse_header(&r, &data);
    if (rc == CG_OK) rc = check_counts(&r, data);
    const ply_elem *ve = NULL;
    for (uint32_t i = 0; rc == CG_OK && i < r.nelems; i++)
        if (r.elems[i].kind == E_VERTEX) ve = &r.elems[i];
    if (rc == CG_OK && !ve) rc = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: no vertex element", src_name(src),
                                              cg_line_of(buf, data));
    if (rc == CG_OK) rc = alloc_vertices(&r, (uint32_t)ve->count);
    if (rc == CG_OK) {
        r.swap = r.format != FMT_ASCII && (r.format == FMT_LE) != cg_host_le();
        rc = r.format == FMT_ASCII ? read_ascii(&r, data) : read_binary(&r, data);
    }
    if (rc == CG_OK) {
        out->nv = r.nv;
        out->pos = r.pos; out->nrm = r.nrm; out->uv = r.uv; out->col = r.col;
        out->nf = (uint32_t)r.nf;
        out->ncorners = (uint32_t)r.ncorners;
        out->corners = r.corners;
        out->offsets = r.offsets;
        r.pos = r.nrm = r.uv = r.col = NULL;
        r.corners = r.offsets = NULL;
        cg_mesh_compact_offsets(out);
        rc = cg_mesh_validate(out, err);
        if (rc != CG_OK) cg_mesh_free(out);
    }
    reader_free(&r);
    return rc;
}

int cg_probe_ply(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    if (n >= 4 && memcmp(buf, "ply\n", 4) == 0) return 100;
    if (n >= 5 && memcmp(buf, "ply\r\n", 5) == 0) return 100;
    return 0;
}

/* ---- writer ------------------------------------------------------------------------------ */

typedef struct wbuf {
    FILE *f;
    uint8_t *b;
    size_t n, cap;
    int failed;
} wbuf;

/* failed: the errno of the first failed write (EIO when it left none) */
static void wb_put(wbuf *w, const void *s, size_t len) {
    if (w->failed) return;
    errno = 0;
    if (fwrite(s, 1, len, w->f) != len) w->failed = errno ? errno : EIO;
}
static void wb_flush(wbuf *w) {
    if (w->n) wb_put(w, w->b, w->n);
    w->n = 0;
}
static inline uint8_t *wb_reserve(wbuf *w, size_t k) {
    if (w->n + k > w->cap) wb_flush(w);
    uint8_t *p = w->b + w->n;
    w->n += k;
    return p;
}
static void wb_str(wbuf *w, const char *s, size_t len) {
    if (len > w->cap) { wb_flush(w); wb_put(w, s, len); return; }
    memcpy(wb_reserve(w, len), s, len);
}
static inline void put32(uint8_t *p, uint32_t u, int swap) {
    if (swap) u = cg_bswap32(u);
    memcpy(p, &u, 4);
}
static inline void putf(uint8_t *p, float f, int swap) {
    uint32_t u;
    memcpy(&u, &f, 4);
    put32(p, u, swap);
}

static int colors_are_bytes(const cg_mesh *m) {
    for (size_t i = 0; i < 4 * (size_t)m->nv; i++) {
        float x = m->col[i];
        if (!(x >= 0.0f && x <= 1.0f)) return 0;
        float back = (float)lrintf(x * 255.0f) / 255.0f;
        if (memcmp(&back, &x, 4) != 0) return 0;
    }
    return 1;
}

static cg_result write_ply(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);

cg_result cg_write_ply(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    if (opt && opt->tristrips) return write_ply(m, f, opt, err);
    cg_mesh tmp;
    const cg_mesh *use;
    cg_result r = cg__write_mesh(m, opt, 0, &tmp, &use, err);
    if (r == CG_OK) r = write_ply(use, f, opt, err);
    cg_mesh_free(&tmp);
    return r;
}

static cg_result write_ply(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    static const cg_write_options defaults;
    if (!opt) opt = &defaults;
    cg_result rc = cg_mesh_validate(m, err);
    if (rc != CG_OK) return rc;
    const int ascii = opt->ascii, be = opt->big_endian && !ascii;
    const int swap = !ascii && (be ? cg_host_le() : !cg_host_le());
    const int wn = m->nrm && !opt->no_normals, wt = m->uv && !opt->no_uvs, wc = m->col && !opt->no_colors;
    const int cbytes = wc && colors_are_bytes(m);
    uint32_t maxk = 3;
    if (m->offsets)
        for (uint32_t i = 0; i < m->nf; i++)
            if (cg_mesh_face_size(m, i) > maxk) maxk = cg_mesh_face_size(m, i);
    const int ucount = maxk < 256;
    const char *itype = m->nv > INT32_MAX ? "uint" : "int";
    const uint32_t *strip = opt->tristrips;
    const size_t nstrip = strip ? opt->ntristrips : 0;
    if (strip) {
        if (nstrip > INT32_MAX || m->nv > INT32_MAX)
            return cg_error_set(err, CG_ERR_INVALID, "ply tristrips: %zu indices over %u vertices do not fit int", nstrip,
                                m->nv);
        for (size_t i = 0; i < nstrip; i++)
            if (strip[i] != UINT32_MAX && strip[i] >= m->nv)
                return cg_error_set(err, CG_ERR_INVALID, "ply tristrips: index %zu is %u, out of range (%u vertices)", i,
                                    strip[i], m->nv);
    }

    wbuf w = {f, NULL, 0, 1 << 20, 0};
    w.b = malloc(w.cap);
    if (!w.b) return cg_error_set(err, CG_ERR_NOMEM, "ply: out of memory for the write buffer");

    char hdr[2048];
    int hl = snprintf(hdr, sizeof hdr, "ply\nformat %s 1.0\n",
                      ascii ? "ascii" : be ? "binary_big_endian" : "binary_little_endian");
    wb_str(&w, hdr, (size_t)hl);
    if (opt->comment) {
        /* one comment line per line of the comment */
        const char *c = opt->comment;
        while (*c) {
            size_t len = strcspn(c, "\r\n");
            wb_str(&w, "comment ", 8);
            wb_str(&w, c, len);
            wb_str(&w, "\n", 1);
            c += len;
            while (*c == '\r' || *c == '\n') c++;
        }
    }
    hl = snprintf(hdr, sizeof hdr, "element vertex %u\nproperty float x\nproperty float y\nproperty float z\n%s%s%s",
                  m->nv, wn ? "property float nx\nproperty float ny\nproperty float nz\n" : "",
                  wt ? "property float s\nproperty float t\n" : "",
                  !wc ? "" : cbytes ? "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
                                    : "property float red\nproperty float green\nproperty float blue\nproperty float alpha\n");
    wb_str(&w, hdr, (size_t)hl);
    if (strip) hl = snprintf(hdr, sizeof hdr, "element tristrips 1\nproperty list int int vertex_indices\nend_header\n");
    else hl = snprintf(hdr, sizeof hdr, "element face %u\nproperty list %s %s vertex_indices\nend_header\n", m->nf,
                       ucount ? "uchar" : "int", itype);
    wb_str(&w, hdr, (size_t)hl);

    if (ascii) {
        char num[32];
        for (size_t i = 0; i < m->nv && !w.failed; i++) {
            char line[512];
            size_t len = 0;
            const float *vals[3] = {m->pos + 3 * i, wn ? m->nrm + 3 * i : NULL, wt ? m->uv + 2 * i : NULL};
            const int cnt[3] = {3, 3, 2};
            for (int a = 0; a < 3; a++)
                for (int k = 0; vals[a] && k < cnt[a]; k++) {
                    int l = cg_format_f32(num, vals[a][k]);
                    if (len) line[len++] = ' ';
                    memcpy(line + len, num, (size_t)l);
                    len += (size_t)l;
                }
            for (int k = 0; wc && k < 4; k++) {
                float x = m->col[4 * i + (size_t)k];
                int l = cbytes ? snprintf(num, sizeof num, "%ld", lrintf(x * 255.0f)) : cg_format_f32(num, x);
                line[len++] = ' ';
                memcpy(line + len, num, (size_t)l);
                len += (size_t)l;
            }
            line[len++] = '\n';
            wb_str(&w, line, len);
        }
        if (strip) {
            int l = snprintf(hdr, sizeof hdr, "%zu", nstrip);
            wb_str(&w, hdr, (size_t)l);
            for (size_t i = 0; i < nstrip && !w.failed; i++) {
                l = strip[i] == UINT32_MAX ? snprintf(hdr, sizeof hdr, " -1") : snprintf(hdr, sizeof hdr, " %u", strip[i]);
                wb_str(&w, hdr, (size_t)l);
            }
            wb_str(&w, "\n", 1);
        }
        for (uint32_t fi = 0; !strip && fi < m->nf && !w.failed; fi++) {
            uint32_t k = cg_mesh_face_size(m, fi);
            const uint32_t *c = cg_mesh_face(m, fi);
            int l = snprintf(hdr, sizeof hdr, "%u", k);
            wb_str(&w, hdr, (size_t)l);
            for (uint32_t j = 0; j < k; j++) {
                l = snprintf(hdr, sizeof hdr, " %u", c[j]);
                wb_str(&w, hdr, (size_t)l);
            }
            wb_str(&w, "\n", 1);
        }
    } else {
        const size_t vsize = 12 + (wn ? 12 : 0) + (wt ? 8 : 0) + (wc ? (cbytes ? 4 : 16) : 0);
        if (vsize == 12 && !swap) {
            wb_flush(&w);
            if (m->nv) wb_put(&w, m->pos, 12 * (size_t)m->nv);
        } else {
            for (size_t i = 0; i < m->nv; i++) {
                uint8_t *p = wb_reserve(&w, vsize);
                for (int k = 0; k < 3; k++, p += 4) putf(p, m->pos[3 * i + (size_t)k], swap);
                for (int k = 0; wn && k < 3; k++, p += 4) putf(p, m->nrm[3 * i + (size_t)k], swap);
                for (int k = 0; wt && k < 2; k++, p += 4) putf(p, m->uv[2 * i + (size_t)k], swap);
                for (int k = 0; wc && k < 4; k++) {
                    float x = m->col[4 * i + (size_t)k];
                    if (cbytes) *p++ = (uint8_t)lrintf(x * 255.0f);
                    else { putf(p, x, swap); p += 4; }
                }
            }
        }
        if (strip) {
            put32(wb_reserve(&w, 4), (uint32_t)nstrip, swap);
            for (size_t i = 0; i < nstrip; i++) put32(wb_reserve(&w, 4), strip[i], swap); /* UINT32_MAX is -1 */
        } else if (!m->offsets && ucount) {
            const size_t chunk = 65536;
            for (size_t f0 = 0; f0 < m->nf && !w.failed; f0 += chunk) {
                size_t nfc = m->nf - f0 < chunk ? m->nf - f0 : chunk;
                uint8_t *p = wb_reserve(&w, 13 * nfc);
                const uint32_t *c = m->corners + 3 * f0;
                if (!swap)
                    for (size_t i = 0; i < nfc; i++, p += 13, c += 3) { p[0] = 3; memcpy(p + 1, c, 12); }
                else
                    for (size_t i = 0; i < nfc; i++, p += 13, c += 3) {
                        p[0] = 3;
                        put32(p + 1, c[0], 1); put32(p + 5, c[1], 1); put32(p + 9, c[2], 1);
                    }
            }
        } else {
            for (uint32_t fi = 0; fi < m->nf && !w.failed; fi++) {
                uint32_t k = cg_mesh_face_size(m, fi);
                const uint32_t *c = cg_mesh_face(m, fi);
                if (ucount) *wb_reserve(&w, 1) = (uint8_t)k;
                else put32(wb_reserve(&w, 4), k, swap);
                for (uint32_t j = 0; j < k; j++) {
                    if (w.n + 4 > w.cap) wb_flush(&w);
                    put32(wb_reserve(&w, 4), c[j], swap);
                }
            }
        }
    }
    wb_flush(&w);
    free(w.b);
    errno = 0;
    if (!w.failed && (fflush(f) != 0 || ferror(f))) w.failed = errno ? errno : EIO;
    if (w.failed) return cg__write_error(err, w.failed);
    return CG_OK;
}
