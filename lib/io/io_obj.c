/* io_obj.c - Wavefront OBJ reader and writer.
 *
 * READING.  Statements: v (x y z, optional w ignored, or x y z r g b vertex
 * colours), vt (u [v [w]]), vn, f (v, v/vt, v//vn, v/vt/vn; negative indices
 * count back from the last v/vt/vn seen; polygons of any size), g/o (per-face
 * group), usemtl (per-face material), mtllib (the first one is kept).  l, p,
 * s, the free-form and display statements of the OBJ spec (vp, cstype, curv,
 * surf, lod, ...) and comments are skipped silently; any other statement
 * (a vendor keyword, a typo) is skipped too, with one note per keyword
 * through cg_read_options.note ("x.obj: line 3: unknown OBJ statement 'foo'
 * skipped (2 lines)").  Lines that do not start with a keyword (digits,
 * punctuation, binary) are an error.  A file without any v statement is an
 * empty mesh (cg writes an empty mesh so), unless it has unknown statements:
 * then it is most likely not OBJ, and an error.  A trailing backslash
 * continues a logical line; \r\n endings are fine.
 *
 * VERTICES.  cg_mesh stores attributes per vertex, so:
 *  - when no face corner references a vt or vn, the mesh vertices are exactly
 *    the file's v lines in order and corners are the v indices (fast path, no
 *    hashing: nv == number of v lines);
 *  - otherwise every distinct (v, vt, vn) index triple used by a corner is
 *    one mesh vertex, in order of first use, so nv == number of distinct
 *    triples, plus one vertex (uv and normal zero) per v line no face uses,
 *    appended in file order so unreferenced vertices are still reported.
 *    Corners without vt (vn) in such a file get uv (normal) zero.
 *
 * GROUPS AND MATERIALS.  When the file has any g/o (usemtl) statement, every
 * face gets a group (material); faces before the first one get "default".
 * Name tables hold only names some face uses, in order of first use.
 *
 * SPEED.  Big buffers are split into chunks at logical line boundaries and
 * parsed in parallel: a first pass counts v/vt/vn lines and newlines per chunk
 * (memchr speed) so each chunk knows its global bases; absolute and relative
 * indices are then resolved and range-checked during the parse, positions go
 * straight into the final array, and the merge only concatenates corners.
 * Numbers go through cg_text_parse_f32 (exact, no strtod in the common case).
 *
 * WRITING.  Without uvs and normals: one v line per vertex, faces "f a b c".
 * With them: vertices that share a bit-exact position (and colour) share one
 * v line again (so split seam vertices are joined), uvs and normals are
 * deduplicated by value, and faces are written v/vt/vn.  Vertices that a
 * plain dedupe would merge wrongly keep their own v line (identical
 * duplicates, unreferenced vertices), so OBJ -> mesh -> OBJ -> mesh gives the
 * identical mesh.  Numbers are the shortest text that reads back exactly.
 * Dropped attributes (opt->no_uvs ...) are welded away first (cg__write_mesh).
 * The mesh's mtllib is written only when the library exists beside the
 * output (opt->path's directory; the current one for a stream): cg writes no
 * .mtl, and a dangling mtllib breaks other readers.  Otherwise a comment says
 * it was left out; usemtl lines are written either way (a reader without the
 * library uses its default material).  An empty mesh is the header comment
 * alone, which the reader takes back as an empty mesh.
 */
#include "cg_alloc_internal.h"
#include "cg_parallel.h"
#include "cg_io.h"
#include "io_internal.h"
#include "io_obj_internal.h"

#include <sys/mman.h>
#include <sys/stat.h>
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define NONE UINT32_MAX
#define INHERIT UINT32_MAX
#define OBJ_PARALLEL_MIN (1u << 20) /* below this one thread is faster */
#define OBJ_MAX_THREADS 8

/* ---- allocation --------------------------------------------------------------- */


/* ---- small growable arrays ------------------------------------------------ */

typedef struct u32vec {
    uint32_t *a;
    size_t n, cap;
} u32vec;

static int u32_grow(u32vec *v, size_t need) {
    size_t cap = v->cap ? v->cap : 64;
    while (cap < need) cap *= 2;
    uint32_t *a = v->a ? realloc(v->a, cap * sizeof *a) : cg_alloc_big(cap * sizeof *a);
    if (!a) return 0;
    v->a = a;
    v->cap = cap;
    return 1;
}
static inline int u32_push(u32vec *v, uint32_t x) {
    if (v->n == v->cap && !u32_grow(v, v->n + 1)) return 0;
    v->a[v->n++] = x;
    return 1;
}
/* Start a lazily created parallel array: n entries of fill, capacity like v. */
static int u32_activate(u32vec *v, size_t n, size_t cap, uint32_t fill) {
    if (!u32_grow(v, cap > n ? cap : n + 1)) return 0;
    for (size_t i = 0; i < n; i++) v->a[i] = fill;
    v->n = n;
    return 1;
}

typedef struct name_ref {
    const uint8_t *s;
    size_t len;
} name_ref;

/* ---- lexing ----------------------------------------------------------------- */

/* Horizontal whitespace; '\r' included so "\r\n" ends a line naturally. */
static inline int is_ws(uint8_t c) { return c == ' ' || (c >= '\t' && c <= '\r' && c != '\n'); }

/* Skip horizontal whitespace and backslash-newline continuations. */
static inline const uint8_t *skip_ws(const uint8_t *p, const uint8_t *e, unsigned long *line) {
    for (;;) {
        while (p < e && is_ws(*p)) p++;
        if (p < e && *p == '\\') {
            const uint8_t *q = p + 1;
            while (q < e && *q == '\r') q++;
            if (q < e && *q == '\n') {
                p = q + 1;
                (*line)++;
                continue;
            }
        }
        return p;
    }
}

/* 1 when the '\n' at q ends a continued line (backslash before it). */
static inline int is_continued(const uint8_t *beg, const uint8_t *q) {
    while (q > beg && q[-1] == '\r') q--;
    return q > beg && q[-1] == '\\';
}

/* Past the end of the logical line starting at or before p. */
static inline const uint8_t *skip_logical_line(const uint8_t *beg, const uint8_t *p, const uint8_t *e,
                                               unsigned long *line) {
    for (;;) {
        const uint8_t *q = p < e ? memchr(p, '\n', (size_t)(e - p)) : NULL;
        if (!q) return e;
        (*line)++;
        if (!is_continued(beg, q)) return q + 1;
        p = q + 1;
    }
}

static inline int at_eol(const uint8_t *p, const uint8_t *e) { return p >= e || *p == '\n' || *p == '#'; }
static inline int is_delim(const uint8_t *p, const uint8_t *e) {
    return p >= e || is_ws(*p) || *p == '\n' || *p == '#' || *p == '\\';
}

/* End of the keyword at p (first whitespace, newline or end). */
static inline const uint8_t *keyword_end(const uint8_t *p, const uint8_t *e) {
    while (p < e && !is_ws(*p) && *p != '\n') p++;
    return p;
}

enum { L_OTHER, L_V, L_VT, L_VN };
static inline int classify(const uint8_t *p, const uint8_t *k) {
    size_t len = (size_t)(k - p);
    if (len == 0 || p[0] != 'v' || len > 2) return L_OTHER;
    if (len == 1) return L_V;
    return p[1] == 't' ? L_VT : p[1] == 'n' ? L_VN : L_OTHER;
}

/* Copy a token for an error message, printable characters only. */
static void token_text(char *out, size_t cap, const uint8_t *p, const uint8_t *e) {
    size_t k = 0;
    while (p < e && k + 1 < cap && k < 24 && !is_ws(*p) && *p != '\n') {
        out[k++] = (*p >= 0x20 && *p < 0x7f) ? (char)*p : '?';
        p++;
    }
    out[k] = 0;
}

/* ---- the chunk parser --------------------------------------------------------- */

typedef struct obj_ctx obj_ctx;

/* An unknown statement keyword: where it first appears and how often. */
typedef struct unknown_kw {
    const uint8_t *s;
    size_t len;
    unsigned long line;
    size_t count;
} unknown_kw;
#define OBJ_MAX_UNKNOWN 16 /* distinct keywords noted one by one; the rest summed */

typedef struct obj_chunk {
    obj_ctx *ctx;
    const uint8_t *beg, *end;
    /* pass 1 */
    size_t nv, nvt, nvn, nfl;
    unsigned long nlines;
    /* global bases, from prefix sums */
    size_t v0, vt0, vn0;
    unsigned long line0;
    /* pass 2 */
    float *col;          /* 3 per local v line, lazily (white before the first) */
    size_t col_cap;
    u32vec cv, ct, cn;   /* per corner: v, vt, vn (ct/cn lazily, NONE when absent) */
    u32vec fsize;        /* corners per face */
    u32vec fgroup, fmat; /* per face: local name id or INHERIT (lazily) */
    name_ref *gnames, *mnames;
    size_t ngnames, nmnames, gcap, mcap;
    uint32_t gcur, mcur;
    name_ref mtllib;
    unknown_kw unk[OBJ_MAX_UNKNOWN];
    unsigned nunk;
    size_t unk_more;            /* statements of further unknown keywords */
    unsigned long unk_more_line;
    cg_result rc;
    char msg[400];
} obj_chunk;

struct obj_ctx {
    const uint8_t *buf;
    size_t n;
    const char *src;
    int allow_nonfinite; /* cg_read_options: NaN/Inf positions accepted */
    size_t tv, tvt, tvn; /* totals */
    float *pos, *uv, *nrm;
};

static cg_result chunk_fail(obj_chunk *c, unsigned long line, cg_result rc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static cg_result chunk_fail(obj_chunk *c, unsigned long line, cg_result rc, const char *fmt, ...) {
    char what[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    snprintf(c->msg, sizeof c->msg, "%s: line %lu: %s", c->ctx->src, line, what);
    c->rc = rc;
    return rc;
}

/* Pass 1: count v/vt/vn statements and newlines. */
static void count_chunk(void *arg, unsigned t) {
    obj_chunk *c = (obj_chunk *)arg + t;
    const uint8_t *beg = c->ctx->buf, *p = c->beg, *e = c->end;
    unsigned long line = 0;
    size_t nv = 0, nvt = 0, nvn = 0, nfl = 0;
    while (p < e) {
        p = skip_ws(p, e, &line);
        if (p >= e) break;
        if (*p == 'v') {
            int k = classify(p, keyword_end(p, e));
            nv += k == L_V;
            nvt += k == L_VT;
            nvn += k == L_VN;
        }
        nfl += *p == 'f' && p + 1 < e && is_ws(p[1]);
        if (*p == '\n') {
            line++;
            p++;
        } else {
            p = skip_logical_line(beg, p, e, &line);
        }
    }
    c->nv = nv;
    c->nvt = nvt;
    c->nvn = nvn;
    c->nfl = nfl;
    c->nlines = line;
}

/* Parse up to max numbers on the rest of the statement into vals; the
 * first `lenient` of them may be NaN/Inf. */
static int parse_floats(obj_chunk *c, const uint8_t **pp, const uint8_t *e, unsigned long *line, float *vals,
                        int max, int lenient, const char *what) {
    const uint8_t *p = *pp;
    int k = 0;
    for (;;) {
        p = skip_ws(p, e, line);
        if (at_eol(p, e)) break;
        if (k == max) {
            chunk_fail(c, *line, CG_ERR_PARSE, "%s has more than %d numbers", what, max);
            return -1;
        }
        const uint8_t *q = p;
        if (!cg_text_parse_f32(&q, e, &vals[k]) || !is_delim(q, e)) {
            char t[32];
            token_text(t, sizeof t, p, e);
            chunk_fail(c, *line, CG_ERR_PARSE, "malformed number '%s' in %s", t, what);
            return -1;
        }
        if (k >= lenient && !cg_finite_f32(vals[k])) {
            char t[32];
            token_text(t, sizeof t, p, e);
            chunk_fail(c, *line, CG_ERR_PARSE, "%s has a non-finite number '%s' (NaN/Inf not allowed)", what, t);
            return -1;
        }
        p = q;
        k++;
    }
    *pp = p;
    return k;
}

/* A decimal integer of at most 18 digits (indices need 10). */
static inline int parse_int(const uint8_t **pp, const uint8_t *e, int64_t *out) {
    const uint8_t *p = *pp;
    int neg = 0;
    if (p < e && (*p == '-' || *p == '+')) neg = *p++ == '-';
    const uint8_t *d0 = p;
    uint64_t v = 0;
    while (p < e && (unsigned)(*p - '0') <= 9) v = v * 10 + (unsigned)(*p++ - '0');
    if (p == d0 || p - d0 > 18) return 0;
    *out = neg ? -(int64_t)v : (int64_t)v;
    *pp = p;
    return 1;
}

/* One index of a face corner: 1-based, or negative = relative to seen. */
static int parse_index(obj_chunk *c, const uint8_t **pp, const uint8_t *e, unsigned long line, size_t seen,
                       size_t total, const char *what, uint32_t *out) {
    int64_t i;
    const uint8_t *p = *pp;
    if (!parse_int(&p, e, &i)) {
        char t[32];
        token_text(t, sizeof t, *pp, e);
        chunk_fail(c, line, CG_ERR_PARSE, "malformed face corner '%s'", t);
        return 0;
    }
    if (i > 0 && (uint64_t)i <= total) {
        *out = (uint32_t)(i - 1);
    } else if (i < 0 && (uint64_t)(-(i + 1)) < seen) {
        *out = (uint32_t)((int64_t)seen + i);
    } else {
        if (i == 0)
            chunk_fail(c, line, CG_ERR_PARSE, "%s index 0 (OBJ indices start at 1)", what);
        else if (i > 0)
            chunk_fail(c, line, CG_ERR_PARSE, "%s index %lld out of range (%zu in the file)", what, (long long)i,
                       total);
        else
            chunk_fail(c, line, CG_ERR_PARSE, "relative %s index %lld out of range (%zu defined so far)", what,
                       (long long)i, seen);
        return 0;
    }
    *pp = p;
    return 1;
}

/* The rest of the statement, trimmed (may be empty). */
static name_ref rest_name(const uint8_t *p, const uint8_t *e) {
    const uint8_t *q = p < e ? memchr(p, '\n', (size_t)(e - p)) : NULL;
    if (!q) q = e;
    while (p < q && is_ws(*p)) p++;
    while (q > p && (is_ws(q[-1]) || q[-1] == '\\')) q--;
    name_ref r = {p, (size_t)(q - p)};
    return r;
}

static int add_name(name_ref **names, size_t *n, size_t *cap, name_ref r) {
    if (*n == *cap) {
        size_t nc = *cap ? *cap * 2 : 8;
        name_ref *g = realloc(*names, nc * sizeof *g);
        if (!g) return 0;
        *names = g;
        *cap = nc;
    }
    (*names)[(*n)++] = r;
    return 1;
}

#define OOM(c, line) chunk_fail((c), (line), CG_ERR_NOMEM, "out of memory")

/* Statements of the OBJ spec (and mg/maplib/usemap) that cg reads or skips
 * on purpose; anything else is unknown. */
static int known_keyword(const uint8_t *p, size_t len) {
    static const char *const known[] = {"v", "vt", "vn", "vp", "f", "fo", "l", "p", "o", "g", "s", "mg", "mtllib",
                                        "usemtl", "maplib", "usemap", "cstype", "deg", "bmat", "step", "curv",
                                        "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "bevel",
                                        "c_interp", "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech",
                                        "call", "csh", "res", NULL};
    for (int i = 0; known[i]; i++)
        if (strlen(known[i]) == len && !memcmp(known[i], p, len)) return 1;
    return 0;
}

/* Count a skipped statement whose keyword is p[0..len). */
static void note_unknown(obj_chunk *c, const uint8_t *p, size_t len, unsigned long line) {
    if (known_keyword(p, len)) return;
    for (unsigned i = 0; i < c->nunk; i++)
        if (c->unk[i].len == len && !memcmp(c->unk[i].s, p, len)) {
            c->unk[i].count++;
            return;
        }
    if (c->nunk < OBJ_MAX_UNKNOWN) {
        unknown_kw u = {p, len, line, 1};
        c->unk[c->nunk++] = u;
    } else if (c->unk_more++ == 0) {
        c->unk_more_line = line;
    }
}

static void parse_chunk(void *arg, unsigned t) {
    obj_chunk *c = (obj_chunk *)arg + t;
    obj_ctx *x = c->ctx;
    const uint8_t *beg = x->buf, *p = c->beg, *e = c->end;
    unsigned long line = c->line0 + 1;
    size_t lv = 0, lvt = 0, lvn = 0;
    c->gcur = c->mcur = INHERIT;
    /* room for quads: pages never touched cost nothing, regrowth copies */
    if (!u32_grow(&c->cv, 4 * c->nfl + 16) || !u32_grow(&c->fsize, c->nfl + 16)) {
        OOM(c, line);
        return;
    }
    while (p < e) {
        p = skip_ws(p, e, &line);
        if (p >= e) break;
        if (*p == '\n') {
            p++;
            line++;
            continue;
        }
        const uint8_t *k = keyword_end(p, e);
        size_t klen = (size_t)(k - p);
        uint8_t k0 = *p;
        if (k0 == 'v' && klen <= 2) {
            int kind = classify(p, k);
            float vals[8];
            if (kind == L_V) {
                int nf = parse_floats(c, &k, e, &line, vals, 7, x->allow_nonfinite ? 3 : 0, "vertex");
                if (nf < 0) return;
                if (nf != 3 && nf != 4 && nf != 6) {
                    chunk_fail(c, line, CG_ERR_PARSE,
                               "vertex has %d numbers (expected x y z, x y z w or x y z r g b)", nf);
                    return;
                }
                float *dst = x->pos + 3 * (c->v0 + lv);
                dst[0] = vals[0];
                dst[1] = vals[1];
                dst[2] = vals[2];
                if (nf == 6 && !c->col) {
                    c->col_cap = c->nv ? c->nv : 1;
                    if (!(c->col = malloc(c->col_cap * 3 * sizeof(float)))) {
                        OOM(c, line);
                        return;
                    }
                    for (size_t i = 0; i < 3 * lv; i++) c->col[i] = 1.0f;
                }
                if (c->col) {
                    float *cc = c->col + 3 * lv;
                    cc[0] = nf == 6 ? vals[3] : 1.0f;
                    cc[1] = nf == 6 ? vals[4] : 1.0f;
                    cc[2] = nf == 6 ? vals[5] : 1.0f;
                }
                lv++;
            } else if (kind == L_VT) {
                int nf = parse_floats(c, &k, e, &line, vals, 3, 0, "texture coordinate");
                if (nf < 0) return;
                if (nf < 1) {
                    chunk_fail(c, line, CG_ERR_PARSE, "texture coordinate has no numbers");
                    return;
                }
                float *dst = x->uv + 2 * (c->vt0 + lvt);
                dst[0] = vals[0];
                dst[1] = nf > 1 ? vals[1] : 0.0f;
                lvt++;
            } else if (kind == L_VN) {
                int nf = parse_floats(c, &k, e, &line, vals, 3, 0, "normal");
                if (nf < 0) return;
                if (nf != 3) {
                    chunk_fail(c, line, CG_ERR_PARSE, "normal has %d numbers (expected 3)", nf);
                    return;
                }
                float *dst = x->nrm + 3 * (c->vn0 + lvn);
                dst[0] = vals[0];
                dst[1] = vals[1];
                dst[2] = vals[2];
                lvn++;
            } else {
                note_unknown(c, p, klen, line); /* vp is known */
                p = skip_logical_line(beg, p, e, &line);
                continue;
            }
            p = k;
        } else if (k0 == 'f' && klen == 1) {
            unsigned long fline = line;
            size_t nc = 0;
            p = k;
            for (;;) {
                p = skip_ws(p, e, &line);
                if (at_eol(p, e)) break;
                uint32_t iv, it = NONE, in = NONE;
                if (!parse_index(c, &p, e, line, c->v0 + lv, x->tv, "vertex", &iv)) return;
                if (p < e && *p == '/') {
                    p++;
                    if (p < e && *p != '/' && !is_delim(p, e) &&
                        !parse_index(c, &p, e, line, c->vt0 + lvt, x->tvt, "texture", &it))
                        return;
                    if (p < e && *p == '/') {
                        p++;
                        if (!is_delim(p, e) && !parse_index(c, &p, e, line, c->vn0 + lvn, x->tvn, "normal", &in))
                            return;
                    }
                }
                if (!is_delim(p, e)) {
                    char t[32];
                    token_text(t, sizeof t, p, e);
                    chunk_fail(c, line, CG_ERR_PARSE, "malformed face corner near '%s'", t);
                    return;
                }
                if (it != NONE && !c->ct.a && !u32_activate(&c->ct, c->cv.n, c->cv.cap, NONE)) {
                    OOM(c, line);
                    return;
                }
                if (in != NONE && !c->cn.a && !u32_activate(&c->cn, c->cv.n, c->cv.cap, NONE)) {
                    OOM(c, line);
                    return;
                }
                if (!u32_push(&c->cv, iv) || (c->ct.a && !u32_push(&c->ct, it)) ||
                    (c->cn.a && !u32_push(&c->cn, in))) {
                    OOM(c, line);
                    return;
                }
                nc++;
            }
            if (nc < 3) {
                chunk_fail(c, fline, CG_ERR_PARSE, "face has %zu vertices (at least 3 needed)", nc);
                return;
            }
            if (nc > UINT32_MAX - 1) {
                chunk_fail(c, fline, CG_ERR_PARSE, "face has too many vertices");
                return;
            }
            if (!u32_push(&c->fsize, (uint32_t)nc) || (c->fgroup.a && !u32_push(&c->fgroup, c->gcur)) ||
                (c->fmat.a && !u32_push(&c->fmat, c->mcur))) {
                OOM(c, line);
                return;
            }
        } else if (((k0 == 'g' || k0 == 'o') && klen == 1) || (klen == 6 && !memcmp(p, "usemtl", 6))) {
            int grp = k0 != 'u';
            u32vec *fv = grp ? &c->fgroup : &c->fmat;
            if (!fv->a && !u32_activate(fv, c->fsize.n, c->fsize.cap, INHERIT)) {
                OOM(c, line);
                return;
            }
            name_ref r = rest_name(k, e);
            if (r.len == 0) r.s = (const uint8_t *)"default", r.len = 7; /* bare "g" */
            if (grp ? !add_name(&c->gnames, &c->ngnames, &c->gcap, r)
                    : !add_name(&c->mnames, &c->nmnames, &c->mcap, r)) {
                OOM(c, line);
                return;
            }
            if (grp) c->gcur = (uint32_t)(c->ngnames - 1);
            else c->mcur = (uint32_t)(c->nmnames - 1);
            p = skip_logical_line(beg, p, e, &line);
            continue;
        } else if (klen == 6 && !memcmp(p, "mtllib", 6)) {
            if (!c->mtllib.s) {
                name_ref r = rest_name(k, e);
                if (r.len) c->mtllib = r;
            }
            p = skip_logical_line(beg, p, e, &line);
            continue;
        } else if (k0 == '#' || ((k0 | 0x20) >= 'a' && (k0 | 0x20) <= 'z') || k0 == '_') {
            /* comments, l, p, s, and statements we do not use */
            if (k0 != '#') note_unknown(c, p, klen, line);
            p = skip_logical_line(beg, p, e, &line);
            continue;
        } else {
            char t[32];
            token_text(t, sizeof t, p, e);
            chunk_fail(c, line, CG_ERR_PARSE, "unexpected '%s' at the start of a statement (not an OBJ file?)", t);
            return;
        }
        /* end of a v/vt/vn/f statement */
        p = skip_ws(p, e, &line);
        if (p < e && *p == '#') {
            p = skip_logical_line(beg, p, e, &line);
        } else if (p < e) {
            if (*p != '\n') { /* parse_floats and the face loop stop only at eol */
                chunk_fail(c, line, CG_ERR_PARSE, "unexpected text after a statement");
                return;
            }
            p++;
            line++;
        }
    }
}

/* ---- merging ------------------------------------------------------------------ */

static uint32_t intern_ref(char ***names, uint32_t *n, name_ref r) {
    return cg_names_intern(names, n, (const char *)r.s, r.len);
}

/* Per-face labels from the chunks' local ids; 0 on OOM. */
static int merge_labels(obj_chunk *ch, unsigned nch, int grp, uint32_t *out, char ***names, uint32_t *nnames) {
    name_ref cur = {(const uint8_t *)"default", 7};
    uint32_t cur_id = NONE;
    size_t f0 = 0;
    for (unsigned k = 0; k < nch; k++) {
        obj_chunk *c = &ch[k];
        size_t nl = grp ? c->ngnames : c->nmnames;
        name_ref *nm = grp ? c->gnames : c->mnames;
        const u32vec *fv = grp ? &c->fgroup : &c->fmat;
        uint32_t *map = NULL;
        if (nl) {
            if (!(map = malloc(nl * sizeof *map))) return 0;
            memset(map, 0xff, nl * sizeof *map);
        }
        for (size_t f = 0; f < c->fsize.n; f++) {
            uint32_t l = fv->a ? fv->a[f] : INHERIT;
            uint32_t id;
            if (l == INHERIT) {
                if (cur_id == NONE && (cur_id = intern_ref(names, nnames, cur)) == NONE) goto oom;
                id = cur_id;
            } else {
                if (map[l] == NONE && (map[l] = intern_ref(names, nnames, nm[l])) == NONE) goto oom;
                id = map[l];
            }
            out[f0 + f] = id;
        }
        f0 += c->fsize.n;
        if (nl) {
            cur = nm[nl - 1];
            cur_id = map[nl - 1];
        }
        free(map);
        continue;
    oom:
        free(map);
        return 0;
    }
    return 1;
}

static inline uint64_t hash_triple(uint32_t a, uint32_t b, uint32_t c) {
    uint64_t h = a * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) ^ (b * 0xC2B2AE3D27D4EB4Full);
    h ^= (h >> 31) ^ (c * 0x165667B19E3779F9ull);
    return h ^ (h >> 32);
}

/* Double the triple table (NULL on OOM, the old one freed either way). */
static uint32_t *rehash(uint32_t *table, size_t *cap, const uint32_t *kv, const uint32_t *kt, const uint32_t *kn,
                        size_t nv) {
    size_t nc = *cap * 2;
    free(table);
    if (!(table = malloc(nc * sizeof *table))) return NULL;
    memset(table, 0xff, nc * sizeof *table);
    for (size_t v = 0; v < nv; v++) {
        size_t h = hash_triple(kv[v], kt[v], kn[v]) & (nc - 1);
        while (table[h] != NONE) h = (h + 1) & (nc - 1);
        table[h] = (uint32_t)v;
    }
    *cap = nc;
    return table;
}

static void free_chunks(obj_chunk *ch, unsigned nch) {
    for (unsigned k = 0; k < nch; k++) {
        obj_chunk *c = &ch[k];
        free(c->col);
        free(c->cv.a);
        free(c->ct.a);
        free(c->cn.a);
        free(c->fsize.a);
        free(c->fgroup.a);
        free(c->fmat.a);
        free(c->gnames);
        free(c->mnames);
    }
}

static cg_result build_mesh(obj_ctx *x, obj_chunk *ch, unsigned nch, cg_mesh *m, cg_error *err);

/* The notes for the unknown statements of all chunks, in file order: one
 * per keyword (first line, count), then one for the keywords beyond
 * OBJ_MAX_UNKNOWN.  Returns whether there were any. */
static int unknown_notes(const obj_ctx *x, obj_chunk *ch, unsigned nch, const cg_read_options *opt) {
    unknown_kw all[OBJ_MAX_UNKNOWN];
    unsigned nall = 0;
    size_t more = 0;
    unsigned long more_line = 0;
    for (unsigned k = 0; k < nch; k++) {
        const obj_chunk *c = &ch[k];
        for (unsigned i = 0; i < c->nunk; i++) {
            const unknown_kw *u = &c->unk[i];
            unsigned j = 0;
            while (j < nall && !(all[j].len == u->len && !memcmp(all[j].s, u->s, u->len))) j++;
            if (j < nall) all[j].count += u->count;
            else if (nall < OBJ_MAX_UNKNOWN) all[nall++] = *u;
            else {
                if (!more) more_line = u->line;
                more += u->count;
            }
        }
        if (c->unk_more) {
            if (!more) more_line = c->unk_more_line;
            more += c->unk_more;
        }
    }
    if (opt && opt->note) {
        char msg[512], t[32];
        for (unsigned j = 0; j < nall; j++) {
            token_text(t, sizeof t, all[j].s, all[j].s + all[j].len);
            snprintf(msg, sizeof msg, "%s: line %lu: unknown OBJ statement '%s'%s skipped (%zu line%s)", x->src,
                     all[j].line, t, all[j].len > 24 ? "..." : "", all[j].count, all[j].count == 1 ? "" : "s");
            opt->note(opt->note_ctx, msg);
        }
        if (more) {
            snprintf(msg, sizeof msg, "%s: line %lu: %zu more statements of other unknown OBJ keywords skipped",
                     x->src, more_line, more);
            opt->note(opt->note_ctx, msg);
        }
    }
    return nall > 0 || more > 0;
}

static cg_result read_obj(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt, cg_mesh *out,
                          cg_error *err, unsigned nthreads) {
    obj_ctx x;
    obj_chunk ch[OBJ_MAX_THREADS];
    cg_mesh m;
    cg_result rc;
    if (!src) src = "<obj>";
    if (!buf) buf = (const uint8_t *)"", n = 0;
    cg_mesh_free(out);
    memset(&x, 0, sizeof x);
    memset(ch, 0, sizeof ch);
    cg_mesh_init(&m);
    x.buf = buf;
    x.n = n;
    x.src = src;
    x.allow_nonfinite = opt && opt->allow_nonfinite;

    unsigned nch = nthreads;
    if (nch == 0) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        nch = n < OBJ_PARALLEL_MIN ? 1 : cpus < 1 ? 1 : (unsigned)cpus;
    }
    if (nch > OBJ_MAX_THREADS) nch = OBJ_MAX_THREADS;
    if (nch < 1) nch = 1;

    /* chunk boundaries just after a '\n' that ends a logical line */
    const uint8_t *e = buf + n, *start = buf;
    if (n >= 3 && !memcmp(buf, "\xEF\xBB\xBF", 3)) start += 3; /* UTF-8 byte order mark */
    for (unsigned k = 0; k < nch; k++) {
        ch[k].ctx = &x;
        ch[k].beg = start;
        const uint8_t *stop = e;
        if (k + 1 < nch) {
            const uint8_t *t = buf + (n / nch) * (k + 1);
            if (t < start) t = start;
            for (;;) {
                const uint8_t *q = t < e ? memchr(t, '\n', (size_t)(e - t)) : NULL;
                if (!q) { stop = e; break; }
                if (!is_continued(buf, q)) { stop = q + 1; break; }
                t = q + 1;
            }
        }
        ch[k].end = stop;
        start = stop;
    }

    cg_parallel_run(nch, count_chunk, ch); /* one thread per chunk, the first here */
    unsigned long lines = 0;
    for (unsigned k = 0; k < nch; k++) {
        ch[k].v0 = x.tv;
        ch[k].vt0 = x.tvt;
        ch[k].vn0 = x.tvn;
        ch[k].line0 = lines;
        x.tv += ch[k].nv;
        x.tvt += ch[k].nvt;
        x.tvn += ch[k].nvn;
        lines += ch[k].nlines;
    }
    if (x.tv >= UINT32_MAX || x.tvt >= UINT32_MAX || x.tvn >= UINT32_MAX) {
        rc = cg_error_set(err, CG_ERR_PARSE, "%s: line 1: too many vertices for a cg_mesh", src);
        goto done;
    }
    x.pos = cg_alloc_big((x.tv ? x.tv : 1) * 3 * sizeof(float));
    x.uv = cg_alloc_big((x.tvt ? x.tvt : 1) * 2 * sizeof(float));
    x.nrm = cg_alloc_big((x.tvn ? x.tvn : 1) * 3 * sizeof(float));
    if (!x.pos || !x.uv || !x.nrm) {
        rc = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory for %zu vertices", src, x.tv);
        goto done;
    }

    cg_parallel_run(nch, parse_chunk, ch);
    for (unsigned k = 0; k < nch; k++)
        if (ch[k].rc != CG_OK) {
            rc = cg_error_set(err, ch[k].rc, "%s", ch[k].msg);
            goto done;
        }
    /* after the parse, so that garbage is reported as such.  No vertex at
     * all is an empty mesh, unless unknown statements say "not OBJ". */
    if (x.tv == 0) {
        int unknown = 0;
        for (unsigned k = 0; k < nch; k++) unknown |= ch[k].nunk > 0 || ch[k].unk_more > 0;
        if (unknown) {
            const obj_chunk *c = ch;
            while (!c->nunk) c++; /* a chunk has unk_more only beyond OBJ_MAX_UNKNOWN keywords */
            char t[32];
            token_text(t, sizeof t, c->unk[0].s, c->unk[0].s + c->unk[0].len);
            rc = cg_error_set(err, CG_ERR_PARSE,
                              "%s: line %lu: unknown statement '%s' and no vertices (no 'v' statement in the file): "
                              "not an OBJ file?", src, c->unk[0].line, t);
            goto done;
        }
    }

    rc = build_mesh(&x, ch, nch, &m, err);
    if (rc == CG_OK && m.nv == 0) { /* an empty mesh is a zeroed one */
        char *lib = m.mtllib;
        m.mtllib = NULL;
        cg_mesh_free(&m);
        m.mtllib = lib;
    }
    if (rc == CG_OK) rc = cg_mesh_validate(&m, err);
    if (rc == CG_OK) {
        cg_mesh_move(out, &m);
        unknown_notes(&x, ch, nch, opt);
    }

done:
    cg_mesh_free(&m);
    free(x.pos);
    free(x.uv);
    free(x.nrm);
    free_chunks(ch, nch);
    return rc;
}

cg_result cg_read_obj_threads(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err,
                              unsigned nthreads) {
    return read_obj(buf, n, src, NULL, out, err, nthreads);
}

cg_result cg_read_obj(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return read_obj(buf, n, src, NULL, out, err, 0);
}

cg_result cg_read_obj_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err) {
    return read_obj(buf, n, src, opt, out, err, 0);
}

static cg_result build_mesh(obj_ctx *x, obj_chunk *ch, unsigned nch, cg_mesh *m, cg_error *err) {
    size_t nc = 0, nf = 0;
    int has_t = 0, has_n = 0, has_col = 0, has_g = 0, has_m = 0, tri = 1;
    const name_ref *mtl = NULL;
    for (unsigned k = 0; k < nch; k++) {
        obj_chunk *c = &ch[k];
        nc += c->cv.n;
        nf += c->fsize.n;
        has_t |= c->ct.a != NULL;
        has_n |= c->cn.a != NULL;
        has_col |= c->col != NULL;
        has_g |= c->ngnames > 0;
        has_m |= c->nmnames > 0;
        if (!mtl && c->mtllib.s) mtl = &c->mtllib;
        for (size_t f = 0; tri && f < c->fsize.n; f++) tri = c->fsize.a[f] == 3;
    }
    if (nc >= UINT32_MAX || nf >= UINT32_MAX)
        return cg_error_set(err, CG_ERR_PARSE, "%s: line 1: too many faces for a cg_mesh", x->src);
    m->nf = (uint32_t)nf;
    m->ncorners = (uint32_t)nc;
    m->corners = cg_alloc_big((nc ? nc : 1) * sizeof(uint32_t));
    if (!m->corners) goto oom;
    if (!tri) {
        if (!(m->offsets = malloc((nf + 1) * sizeof(uint32_t)))) goto oom;
        uint32_t o = 0, f0 = 0;
        m->offsets[0] = 0;
        for (unsigned k = 0; k < nch; k++) {
            for (size_t f = 0; f < ch[k].fsize.n; f++) m->offsets[++f0] = (o += ch[k].fsize.a[f]);
        }
    }
    if (has_g || has_m) {
        if (has_g && (!(m->group = malloc((nf ? nf : 1) * sizeof(uint32_t))) ||
                      !merge_labels(ch, nch, 1, m->group, &m->group_names, &m->ngroup_names)))
            goto oom;
        if (has_m && (!(m->material = malloc((nf ? nf : 1) * sizeof(uint32_t))) ||
                      !merge_labels(ch, nch, 0, m->material, &m->material_names, &m->nmaterial_names)))
            goto oom;
        if (nf == 0) { /* labels without faces carry nothing */
            free(m->group);
            free(m->material);
            m->group = m->material = NULL;
        }
    }
    if (mtl && !(m->mtllib = strndup((const char *)mtl->s, mtl->len))) goto oom;

    /* per v line colours, gathered (white where a chunk had none) */
    float *vcol = NULL;
    if (has_col) {
        if (!(vcol = malloc(x->tv * 3 * sizeof(float)))) goto oom;
        for (unsigned k = 0; k < nch; k++) {
            float *d = vcol + 3 * ch[k].v0;
            if (ch[k].col) memcpy(d, ch[k].col, ch[k].nv * 3 * sizeof(float));
            else for (size_t i = 0; i < 3 * ch[k].nv; i++) d[i] = 1.0f;
        }
    }

    if (!has_t && !has_n) {
        /* fast path: vertices are the v lines */
        size_t c0 = 0;
        if (nch == 1 && ch[0].cv.a) { /* take the array, no copy */
            free(m->corners);
            m->corners = ch[0].cv.a;
            ch[0].cv.a = NULL;
        }
        for (unsigned k = 0; k < nch; k++) {
            if (ch[k].cv.n && ch[k].cv.a) memcpy(m->corners + c0, ch[k].cv.a, ch[k].cv.n * sizeof(uint32_t));
            c0 += ch[k].cv.n;
        }
        m->nv = (uint32_t)x->tv;
        m->pos = x->pos;
        x->pos = NULL;
        if (vcol) {
            if (!(m->col = malloc((size_t)m->nv * 4 * sizeof(float)))) { free(vcol); goto oom; }
            for (size_t v = 0; v < m->nv; v++) {
                memcpy(m->col + 4 * v, vcol + 3 * v, 3 * sizeof(float));
                m->col[4 * v + 3] = 1.0f;
            }
            free(vcol);
        }
        return CG_OK;
    }

    /* seams: one vertex per distinct (v, vt, vn) triple, in order of first use.
     * The table starts at twice the largest attribute count (typical files
     * have about that many triples) and doubles at half load: a table sized
     * by corners would be several times bigger and miss the cache. */
    size_t cap = 16, guess = x->tv > x->tvt ? x->tv : x->tvt;
    if (x->tvn > guess) guess = x->tvn;
    if (guess > nc) guess = nc;
    while (cap < 2 * guess) cap <<= 1;
    uint32_t *table = malloc(cap * sizeof *table);
    size_t maxv = nc + x->tv;
    uint32_t *kv = malloc(maxv * sizeof *kv), *kt = malloc(maxv * sizeof *kt), *kn = malloc(maxv * sizeof *kn);
    uint8_t *used = calloc(x->tv, 1);
    if (!table || !kv || !kt || !kn || !used) {
        free(table); free(kv); free(kt); free(kn); free(used); free(vcol);
        goto oom;
    }
    memset(table, 0xff, cap * sizeof *table);
    size_t nv = 0, c0 = 0;
    for (unsigned k = 0; k < nch; k++) {
        obj_chunk *c = &ch[k];
        for (size_t i = 0; i < c->cv.n; i++) {
            uint32_t a = c->cv.a[i], b = c->ct.a ? c->ct.a[i] : NONE, d = c->cn.a ? c->cn.a[i] : NONE;
            size_t h = hash_triple(a, b, d) & (cap - 1);
            for (;;) {
                uint32_t u = table[h];
                if (u == NONE) {
                    table[h] = (uint32_t)nv;
                    kv[nv] = a; kt[nv] = b; kn[nv] = d;
                    used[a] = 1;
                    m->corners[c0 + i] = (uint32_t)nv++;
                    if (2 * nv > cap && !(table = rehash(table, &cap, kv, kt, kn, nv))) {
                        free(kv); free(kt); free(kn); free(used); free(vcol);
                        goto oom;
                    }
                    break;
                }
                if (kv[u] == a && kt[u] == b && kn[u] == d) {
                    m->corners[c0 + i] = u;
                    break;
                }
                h = (h + 1) & (cap - 1);
            }
        }
        c0 += c->cv.n;
    }
    free(table);
    for (size_t v = 0; v < x->tv; v++)
        if (!used[v]) { kv[nv] = (uint32_t)v; kt[nv] = kn[nv] = NONE; nv++; }
    free(used);
    if (nv >= UINT32_MAX) {
        free(kv); free(kt); free(kn); free(vcol);
        return cg_error_set(err, CG_ERR_PARSE, "%s: line 1: too many vertices for a cg_mesh", x->src);
    }
    m->nv = (uint32_t)nv;
    m->pos = cg_alloc_big(nv * 3 * sizeof(float));
    if (has_t) m->uv = cg_alloc_big(nv * 2 * sizeof(float));
    if (has_n) m->nrm = cg_alloc_big(nv * 3 * sizeof(float));
    if (has_col) m->col = malloc(nv * 4 * sizeof(float));
    if (!m->pos || (has_t && !m->uv) || (has_n && !m->nrm) || (has_col && !m->col)) {
        free(kv); free(kt); free(kn); free(vcol);
        goto oom;
    }
    for (size_t v = 0; v < nv; v++) {
        memcpy(m->pos + 3 * v, x->pos + 3 * (size_t)kv[v], 3 * sizeof(float));
        if (has_t) {
            if (kt[v] != NONE) memcpy(m->uv + 2 * v, x->uv + 2 * (size_t)kt[v], 2 * sizeof(float));
            else m->uv[2 * v] = m->uv[2 * v + 1] = 0.0f;
        }
        if (has_n) {
            if (kn[v] != NONE) memcpy(m->nrm + 3 * v, x->nrm + 3 * (size_t)kn[v], 3 * sizeof(float));
            else m->nrm[3 * v] = m->nrm[3 * v + 1] = m->nrm[3 * v + 2] = 0.0f;
        }
        if (has_col) {
            memcpy(m->col + 4 * v, vcol + 3 * (size_t)kv[v], 3 * sizeof(float));
            m->col[4 * v + 3] = 1.0f;
        }
    }
    free(kv); free(kt); free(kn); free(vcol);
    return CG_OK;
oom:
    return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory for %zu faces", x->src, nf);
}

/* ---- probe -------------------------------------------------------------------- */

/* By the statements present, not by the absence of others (the reader
 * skips unknown ones): v or f in the first 64 lines is OBJ; only comments
 * and other known statements is a weak guess; unknown keywords alone, or
 * any line that does not start with a keyword (as the reader would refuse
 * it), is not OBJ. */
int cg_probe_obj(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    const uint8_t *p = buf, *e = buf + (n < 4096 ? n : 4096);
    int geometry = 0, lines = 0, known = 0, comments = 0;
    if (e - p >= 3 && !memcmp(p, "\xEF\xBB\xBF", 3)) p += 3; /* UTF-8 byte order mark */
    while (p < e && lines < 64) {
        while (p < e && (is_ws(*p) || *p == '\n')) p++;
        if (p >= e) break;
        const uint8_t *q = memchr(p, '\n', (size_t)(e - p));
        if (!q && e < buf + n) break; /* a line cut by the probe window: do not judge it */
        const uint8_t *le = q ? q : e;
        for (const uint8_t *s = p; s < le; s++)
            if (*s == 0) return 0; /* binary */
        if (*p == '#') {
            comments++;
        } else {
            if (!(((*p | 0x20) >= 'a' && (*p | 0x20) <= 'z') || *p == '_')) return 0;
            const uint8_t *k = keyword_end(p, le);
            size_t len = (size_t)(k - p);
            if (known_keyword(p, len)) {
                known++;
                geometry |= (len == 1 && (*p == 'v' || *p == 'f'));
            }
        }
        lines++;
        p = q ? q + 1 : e;
    }
    return geometry ? 40 : known || (comments && comments == lines) ? 5 : 0;
}

/* ---- writer ------------------------------------------------------------------- */

typedef struct obj_out {
    FILE *f;
    char buf[1 << 15];
    size_t n;
    int fail; /* errno of the first failed write (EIO when it left none) */
} obj_out;

static void out_put(obj_out *o, const char *s, size_t len) {
    if (o->fail) return;
    errno = 0;
    if (fwrite(s, 1, len, o->f) != len) o->fail = errno ? errno : EIO;
}
static void out_flush(obj_out *o) {
    if (o->n) out_put(o, o->buf, o->n);
    o->n = 0;
}
static void out_str(obj_out *o, const char *s, size_t len) {
    if (o->n + len > sizeof o->buf) out_flush(o);
    if (len > sizeof o->buf) {
        out_put(o, s, len);
        return;
    }
    memcpy(o->buf + o->n, s, len);
    o->n += len;
}
static void out_float(obj_out *o, float x) {
    char t[40];
    t[0] = ' ';
    int len = cg_format_f32(t + 1, x);
    out_str(o, t, (size_t)len + 1);
}
static void out_uint(obj_out *o, char lead, uint32_t v) {
    char t[16];
    int k = 15;
    do t[k--] = (char)('0' + v % 10); while ((v /= 10) && k > 0);
    t[k] = lead;
    out_str(o, t + k, (size_t)(16 - k));
}
/* A name on one line: newlines in it would start a new statement. */
static void out_line(obj_out *o, const char *key, const char *s) {
    out_str(o, key, strlen(key));
    for (; *s; s++) {
        char c = (*s == '\n' || *s == '\r') ? ' ' : *s;
        out_str(o, &c, 1);
    }
    out_str(o, "\n", 1);
}

/* 1 when every library named by mtllib (space separated, or the whole
 * text as one name) is a file relative to the directory of out (NULL or
 * "-": the current directory). */
static int mtllib_exists(const char *mtllib, const char *out) {
    size_t dl = 0;
    const char *slash = out && strcmp(out, "-") ? strrchr(out, '/') : NULL;
    if (slash) dl = (size_t)(slash - out) + 1;
    struct stat st;
    char path[4096];
    if (!*mtllib) return 0;
    if (snprintf(path, sizeof path, "%.*s%s", (int)(mtllib[0] == '/' ? 0 : dl), out ? out : "", mtllib) <
            (int)sizeof path && stat(path, &st) == 0 && S_ISREG(st.st_mode))
        return 1;
    for (const char *s = mtllib; *s;) {
        while (*s == ' ' || *s == '\t') s++;
        size_t len = strcspn(s, " \t");
        if (!len) break;
        if (snprintf(path, sizeof path, "%.*s%.*s", (int)(s[0] == '/' ? 0 : dl), out ? out : "", (int)len, s) >=
                (int)sizeof path || stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            return 0;
        s += len;
    }
    return 1;
}

static cg_result write_obj(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);

cg_result cg_write_obj(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_mesh tmp;
    const cg_mesh *use;
    cg_result r = cg__write_mesh(m, opt, 0, &tmp, &use, err);
    if (r == CG_OK) r = write_obj(use, f, opt, err);
    cg_mesh_free(&tmp);
    return r;
}

static cg_result write_obj(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_write_options none;
    if (!opt) memset(&none, 0, sizeof none), opt = &none;
    const float *uv = opt->no_uvs ? NULL : m->uv, *nrm = opt->no_normals ? NULL : m->nrm;
    const float *col = opt->no_colors ? NULL : m->col;
    uint32_t nv = m->nv;
    obj_out *o = malloc(sizeof *o);
    uint32_t *vid = NULL, *tid = NULL, *nid = NULL, *rec = NULL, *full = NULL;
    uint8_t *used = NULL;
    if (!o) return cg_error_set(err, CG_ERR_NOMEM, "obj writer: out of memory");
    o->f = f;
    o->n = 0;
    o->fail = 0;

    out_line(o, "# ", "written by cg " CG_VERSION);
    if (opt->comment) {
        const char *s = opt->comment;
        while (*s) { /* one comment line per line of text */
            size_t len = strcspn(s, "\n");
            out_str(o, "# ", 2);
            out_str(o, s, len);
            out_str(o, "\n", 1);
            s += len + (s[len] == '\n');
        }
    }
    if (m->mtllib && mtllib_exists(m->mtllib, opt->path)) out_line(o, "mtllib ", m->mtllib);
    else if (m->mtllib) out_line(o, "# not written (no such file beside this one): mtllib ", m->mtllib);

    uint32_t nvt = 0, nvn = 0;
    if (!uv && !nrm) {
        for (uint32_t v = 0; v < nv; v++) {
            out_str(o, "v", 1);
            for (int j = 0; j < 3; j++) out_float(o, m->pos[3 * (size_t)v + j]);
            if (col)
                for (int j = 0; j < 3; j++) out_float(o, col[4 * (size_t)v + j]);
            out_str(o, "\n", 1);
        }
    } else {
        /* words per full record: pos 3, col 4, uv 2, nrm 3 */
        unsigned wf = 3 + (col ? 4 : 0) + (uv ? 2 : 0) + (nrm ? 3 : 0), wp = 3 + (col ? 4 : 0) + 2;
        size_t big = (size_t)(nv ? nv : 1);
        vid = malloc(big * sizeof *vid);
        tid = malloc(big * sizeof *tid);
        nid = malloc(big * sizeof *nid);
        used = calloc(big, 1);
        rec = malloc(big * (wf > wp ? wf : wp) * sizeof *rec);
        full = malloc(big * sizeof *full);
        if (!vid || !tid || !nid || !used || !rec || !full) goto oom;
        for (uint32_t c = 0; c < m->ncorners; c++)
            if (m->corners[c] < nv) used[m->corners[c]] = 1;
        /* identical whole vertices must stay apart: count repeats */
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t *r = rec + (size_t)v * wf;
            memcpy(r, m->pos + 3 * (size_t)v, 12), r += 3;
            if (col) memcpy(r, col + 4 * (size_t)v, 16), r += 4;
            if (uv) memcpy(r, uv + 2 * (size_t)v, 8), r += 2;
            if (nrm) memcpy(r, nrm + 3 * (size_t)v, 12);
        }
        uint32_t nfull = cg_dedupe_records(rec, nv, wf, full);
        if (nfull == UINT32_MAX) goto oom;
        uint32_t *seen = calloc(nfull ? nfull : 1, sizeof *seen);
        if (!seen) goto oom;
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t *r = rec + (size_t)v * wp;
            memcpy(r, m->pos + 3 * (size_t)v, 12);
            if (col) memcpy(r + 3, col + 4 * (size_t)v, 16);
            r[wp - 2] = seen[full[v]]++;           /* repeat number */
            r[wp - 1] = used[v] ? 0 : v + 1;       /* unreferenced: alone */
        }
        free(seen);
        uint32_t npos = cg_dedupe_records(rec, nv, wp, vid);
        if (npos == UINT32_MAX) goto oom;
        for (uint32_t v = 0, next = 0; v < nv; v++)
            if (vid[v] == next) {
                next++;
                out_str(o, "v", 1);
                for (int j = 0; j < 3; j++) out_float(o, m->pos[3 * (size_t)v + j]);
                if (col)
                    for (int j = 0; j < 3; j++) out_float(o, col[4 * (size_t)v + j]);
                out_str(o, "\n", 1);
            }
        if (uv) {
            if ((nvt = cg_dedupe_records((const uint32_t *)uv, nv, 2, tid)) == UINT32_MAX) goto oom;
            for (uint32_t v = 0, next = 0; v < nv; v++)
                if (tid[v] == next) {
                    next++;
                    out_str(o, "vt", 2);
                    out_float(o, uv[2 * (size_t)v]);
                    out_float(o, uv[2 * (size_t)v + 1]);
                    out_str(o, "\n", 1);
                }
        }
        if (nrm) {
            if ((nvn = cg_dedupe_records((const uint32_t *)nrm, nv, 3, nid)) == UINT32_MAX) goto oom;
            for (uint32_t v = 0, next = 0; v < nv; v++)
                if (nid[v] == next) {
                    next++;
                    out_str(o, "vn", 2);
                    for (int j = 0; j < 3; j++) out_float(o, nrm[3 * (size_t)v + j]);
                    out_str(o, "\n", 1);
                }
        }
    }

    uint32_t g = NONE, mt = NONE;
    for (uint32_t fc = 0; fc < m->nf; fc++) {
        if (m->group && m->group[fc] != g && m->group[fc] < m->ngroup_names) {
            g = m->group[fc];
            out_line(o, "g ", m->group_names[g]);
        }
        if (m->material && m->material[fc] != mt && m->material[fc] < m->nmaterial_names) {
            mt = m->material[fc];
            out_line(o, "usemtl ", m->material_names[mt]);
        }
        uint32_t k = cg_mesh_face_size(m, fc);
        const uint32_t *fv = cg_mesh_face(m, fc);
        out_str(o, "f", 1);
        for (uint32_t j = 0; j < k; j++) {
            uint32_t v = fv[j];
            if (v >= nv) {
                free(vid); free(tid); free(nid); free(used); free(rec); free(full); free(o);
                return cg_error_set(err, CG_ERR_INVALID, "obj writer: face %u has vertex %u out of range (%u)", fc, v,
                                    nv);
            }
            if (!uv && !nrm) {
                out_uint(o, ' ', v + 1);
                continue;
            }
            out_uint(o, ' ', vid[v] + 1);
            if (uv) out_uint(o, '/', tid[v] + 1);
            else out_str(o, "/", 1);
            if (nrm) out_uint(o, '/', nid[v] + 1);
        }
        out_str(o, "\n", 1);
    }
    out_flush(o);
    errno = 0;
    if (!o->fail && (fflush(f) != 0 || ferror(f))) o->fail = errno ? errno : EIO;
    int fail = o->fail;
    free(vid); free(tid); free(nid); free(used); free(rec); free(full); free(o);
    if (fail) return cg__write_error(err, fail);
    return CG_OK;
oom:
    free(vid); free(tid); free(nid); free(used); free(rec); free(full); free(o);
    return cg_error_set(err, CG_ERR_NOMEM, "obj writer: out of memory for %u vertices", nv);
}
