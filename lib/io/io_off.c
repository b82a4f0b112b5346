/* io_off.c - Object File Format (Geomview OFF) reader and writer.
 *
 * Header keyword [ST][C][N]OFF ("OFF", "COFF", "NOFF", "CNOFF", "STOFF", ...;
 * 4OFF, nOFF and binary OFF are refused), then "nv nf [ne]" (possibly on the
 * keyword's line, even glued to it: "OFF8 6 12"; a file without keyword is
 * accepted when it starts with the counts).  Vertex:
 *     x y z [nx ny nz] [r g b [a]] [s t]
 * colours as integers 0..255 or floats 0..1 (a line with any '.' or exponent
 * in its colour is read as floats).  Face: "n i1 .. in [colour]", the face
 * colour (rest of the line) is skipped.  '#' starts a comment anywhere.
 *
 * Fixed-size records are read as a token stream (line breaks are free);
 * colour vertices and face colours are line based because their length
 * varies.  Counts are checked against the bytes left before anything is
 * allocated.
 *
 * Writer: plain "OFF" (positions and faces) by default, the header every
 * OFF reader takes (Open3D and meshio refuse NOFF, COFF-with-normals and
 * friends); the seams that uvs and normals split are welded away first
 * (cg__write_mesh), so what is written is the surface, not its cracks.
 * opt->off_variants (format "off-ext") writes [ST][C][N]OFF with the
 * attributes the mesh has, losslessly.
 */
#include "cg_io.h"
#include "io_internal.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef struct off_lex {
    const uint8_t *p, *e;
    unsigned long line;
    const char *src;
    cg_error *err;
    int allow_nonfinite; /* cg_read_options: NaN/Inf positions accepted */
} off_lex;

static cg_result off_fail(off_lex *L, cg_result rc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static cg_result off_fail(off_lex *L, cg_result rc, const char *fmt, ...) {
    char what[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return cg_error_set(L->err, rc, "%s: line %lu: %s", L->src, L->line, what);
}

/* Skip whitespace, newlines and comments. */
static void off_skip(off_lex *L) {
    const uint8_t *p = L->p, *e = L->e;
    while (p < e) {
        if (*p == '\n') {
            L->line++;
            p++;
        } else if (cg_is_hspace(*p)) {
            p++;
        } else if (*p == '#') {
            while (p < e && *p != '\n') p++;
        } else {
            break;
        }
    }
    L->p = p;
}

/* Skip horizontal whitespace and a comment; 1 when at end of line/file. */
static int off_eol(off_lex *L) {
    const uint8_t *p = L->p, *e = L->e;
    while (p < e && cg_is_hspace(*p)) p++;
    if (p < e && *p == '#')
        while (p < e && *p != '\n') p++;
    L->p = p;
    return p >= e || *p == '\n';
}

static void off_skip_line(off_lex *L) {
    const uint8_t *q = L->p < L->e ? memchr(L->p, '\n', (size_t)(L->e - L->p)) : NULL;
    L->p = q ? q : L->e;
}

static int off_delim(const off_lex *L, const uint8_t *p) { return p >= L->e || cg_is_space(*p) || *p == '#'; }

static void off_token(char *out, size_t cap, const uint8_t *p, const uint8_t *e) {
    size_t k = 0;
    while (p < e && k + 1 < cap && k < 24 && !cg_is_space(*p)) {
        out[k++] = (*p >= 0x20 && *p < 0x7f) ? (char)*p : '?';
        p++;
    }
    out[k] = 0;
}

/* Next number as a float, after whitespace, newlines and comments; a
 * position coordinate (is_pos) may be NaN/Inf when the options allow it. */
static cg_result off_float(off_lex *L, float *out, const char *what, uint32_t i, int is_pos) {
    off_skip(L);
    if (L->p >= L->e) return off_fail(L, CG_ERR_PARSE, "unexpected end of file in %s %u", what, i);
    const uint8_t *q = L->p;
    if (!cg_text_parse_f32(&q, L->e, out) || !off_delim(L, q)) {
        char t[32];
        off_token(t, sizeof t, L->p, L->e);
        return off_fail(L, CG_ERR_PARSE, "malformed number '%s' in %s %u", t, what, i);
    }
    if (!(is_pos && L->allow_nonfinite) && !cg_finite_f32(*out)) {
        char t[32];
        off_token(t, sizeof t, L->p, L->e);
        return off_fail(L, CG_ERR_PARSE, "%s %u has a non-finite number '%s' (NaN/Inf not allowed)", what, i, t);
    }
    L->p = q;
    return CG_OK;
}

static cg_result off_uint(off_lex *L, uint64_t max, uint64_t *out, const char *what) {
    off_skip(L);
    if (L->p >= L->e) return off_fail(L, CG_ERR_PARSE, "unexpected end of file reading %s", what);
    const uint8_t *q = L->p;
    int64_t v;
    if (!cg_parse_i64(&q, L->e, &v) || !off_delim(L, q)) {
        char t[32];
        off_token(t, sizeof t, L->p, L->e);
        return off_fail(L, CG_ERR_PARSE, "malformed %s '%s'", what, t);
    }
    if (v < 0 || (uint64_t)v > max)
        return off_fail(L, CG_ERR_PARSE, "%s %lld out of range (0..%llu)", what, (long long)v,
                        (unsigned long long)max);
    L->p = q;
    *out = (uint64_t)v;
    return CG_OK;
}

/* Header keyword flags. */
enum { OFF_ST = 1, OFF_C = 2, OFF_N = 4 };

/* Parse [ST][C][N][4][n]OFF at p; returns its length or 0. */
static size_t off_keyword(const uint8_t *p, const uint8_t *e, unsigned *flags, int *dim4) {
    const uint8_t *s = p;
    unsigned f = 0;
    *dim4 = 0;
    if (e - p >= 2 && p[0] == 'S' && p[1] == 'T') f |= OFF_ST, p += 2;
    if (p < e && *p == 'C') f |= OFF_C, p++;
    if (p < e && *p == 'N') f |= OFF_N, p++;
    if (p < e && *p == '4') *dim4 = 1, p++;
    if (p < e && *p == 'n') *dim4 = 1, p++;
    if (e - p < 3 || memcmp(p, "OFF", 3)) return 0;
    p += 3;
    /* "OFF8 6 12" is seen in the wild; "OFFSET" is not OFF */
    if (p < e && !cg_is_space(*p) && *p != '#' && (unsigned)(*p - '0') > 9) return 0;
    *flags = f;
    return (size_t)(p - s);
}

int cg_probe_off(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    const uint8_t *p = buf, *e = buf + n;
    if (e - p >= 3 && !memcmp(p, "\xEF\xBB\xBF", 3)) p += 3;
    for (;;) {
        while (p < e && cg_is_space(*p)) p++;
        if (p < e && *p == '#') {
            while (p < e && *p != '\n') p++;
            continue;
        }
        break;
    }
    unsigned flags;
    int dim4;
    return off_keyword(p, e, &flags, &dim4) ? 100 : 0;
}

cg_result cg_read_off(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_off_opts(buf, n, src, NULL, out, err);
}

cg_result cg_read_off_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err) {
    if (!buf) buf = (const uint8_t *)"", n = 0;
    off_lex L = {buf, buf + n, 1, src ? src : "<off>", err, opt && opt->allow_nonfinite};
    cg_mesh m;
    cg_result rc;
    cg_mesh_init(&m);
    cg_mesh_free(out);
    if (n >= 3 && !memcmp(buf, "\xEF\xBB\xBF", 3)) L.p += 3;

    off_skip(&L);
    unsigned flags = 0;
    int dim4 = 0;
    size_t kl = off_keyword(L.p, L.e, &flags, &dim4);
    if (kl) {
        if (dim4) return off_fail(&L, CG_ERR_UNSUPPORTED, "4D / nOFF files are not supported");
        L.p += kl;
        if (!off_eol(&L) && L.e - L.p >= 6 && !memcmp(L.p, "BINARY", 6))
            return off_fail(&L, CG_ERR_UNSUPPORTED, "binary OFF is not supported");
    } else if (L.p >= L.e || (unsigned)(*L.p - '0') > 9) {
        char t[32];
        off_token(t, sizeof t, L.p, L.e);
        if (L.p >= L.e) return off_fail(&L, CG_ERR_PARSE, "empty file: no OFF header");
        return off_fail(&L, CG_ERR_PARSE, "expected the OFF header, found '%s'", t);
    }

    uint64_t nv, nf, ne = 0;
    if ((rc = off_uint(&L, UINT32_MAX - 1, &nv, "vertex count")) != CG_OK) return rc;
    if ((rc = off_uint(&L, UINT32_MAX - 1, &nf, "face count")) != CG_OK) return rc;
    /* the edge count is optional when the line ends */
    if (!off_eol(&L) && (rc = off_uint(&L, UINT64_MAX >> 1, &ne, "edge count")) != CG_OK) return rc;
    (void)ne;

    /* Bound the counts by the bytes left: a vertex takes at least two bytes
     * per number ("0 "), a face at least 8 ("3 0 0 0\n"). */
    unsigned nnum = 3 + (flags & OFF_N ? 3 : 0) + (flags & OFF_C ? 3 : 0) + (flags & OFF_ST ? 2 : 0);
    uint64_t rem = (uint64_t)(L.e - L.p) + 1;
    if (nv * 2 * nnum > rem || nf * 8 > rem || nv * 2 * nnum + nf * 8 > rem + 8)
        return off_fail(&L, CG_ERR_PARSE,
                        "header claims %llu vertices and %llu faces but only %llu bytes follow (truncated file?)",
                        (unsigned long long)nv, (unsigned long long)nf, (unsigned long long)rem - 1);

    unsigned attrs = (flags & OFF_N ? CG_ATTR_NORMAL : 0) | (flags & OFF_C ? CG_ATTR_COLOR : 0) |
                     (flags & OFF_ST ? CG_ATTR_UV : 0);
    /* corners are not known yet: start at 3 per face, grow as needed */
    if ((rc = cg_mesh_alloc(&m, (uint32_t)nv, attrs, (uint32_t)nf, (uint32_t)(3 * nf), 1, err)) != CG_OK) return rc;
    size_t ccap = 3 * (size_t)nf;

    for (uint32_t v = 0; v < nv; v++) {
        float *p = m.pos + 3 * (size_t)v;
        for (int j = 0; j < 3; j++)
            if ((rc = off_float(&L, &p[j], "vertex", v, 1)) != CG_OK) goto fail;
        if (flags & OFF_N)
            for (int j = 0; j < 3; j++)
                if ((rc = off_float(&L, &m.nrm[3 * (size_t)v + j], "vertex normal", v, 0)) != CG_OK) goto fail;
        if (flags & OFF_C) {
            /* the rest of this line: r g b [a] [s t] */
            float vals[6];
            int isint[6], k = 0;
            while (!off_eol(&L)) {
                if (k == 6) {
                    rc = off_fail(&L, CG_ERR_PARSE, "vertex %u has too many numbers", v);
                    goto fail;
                }
                const uint8_t *t0 = L.p;
                if ((rc = off_float(&L, &vals[k], "vertex colour", v, 0)) != CG_OK) goto fail;
                isint[k] = 1;
                for (const uint8_t *s = t0; s < L.p; s++)
                    if (*s == '.' || *s == 'e' || *s == 'E') isint[k] = 0;
                k++;
            }
            int nc = k - (flags & OFF_ST ? 2 : 0);
            if (nc != 3 && nc != 4) {
                rc = off_fail(&L, CG_ERR_PARSE, "vertex %u has %d colour components (expected 3 or 4)", v,
                              nc < 0 ? 0 : nc);
                goto fail;
            }
            int ints = 1;
            for (int j = 0; j < nc; j++) ints &= isint[j];
            float *c = m.col + 4 * (size_t)v;
            c[3] = 1.0f;
            for (int j = 0; j < nc; j++) {
                if (ints && (vals[j] < 0 || vals[j] > 255)) {
                    rc = off_fail(&L, CG_ERR_PARSE, "vertex %u colour component %g out of range 0..255", v,
                                  (double)vals[j]);
                    goto fail;
                }
                c[j] = ints ? vals[j] / 255.0f : vals[j];
            }
            if (flags & OFF_ST) {
                m.uv[2 * (size_t)v] = vals[nc];
                m.uv[2 * (size_t)v + 1] = vals[nc + 1];
            }
        } else if (flags & OFF_ST) {
            for (int j = 0; j < 2; j++)
                if ((rc = off_float(&L, &m.uv[2 * (size_t)v + j], "vertex texture coordinate", v, 0)) != CG_OK)
                    goto fail;
        }
    }

    size_t nc = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint64_t k;
        off_skip(&L);
        if (L.p >= L.e) {
            rc = off_fail(&L, CG_ERR_PARSE, "unexpected end of file: face %u of %llu missing", f,
                          (unsigned long long)nf);
            goto fail;
        }
        if ((rc = off_uint(&L, (uint64_t)(L.e - L.p) / 2, &k, "face size")) != CG_OK) goto fail;
        if (k < 3) {
            rc = off_fail(&L, CG_ERR_PARSE, "face %u has %u vertices (at least 3 needed)", f, (unsigned)k);
            goto fail;
        }
        if (nc + k >= UINT32_MAX) {
            rc = off_fail(&L, CG_ERR_PARSE, "too many face corners");
            goto fail;
        }
        if (nc + k > ccap) {
            size_t cap = ccap ? ccap : 16;
            while (cap < nc + k) cap *= 2;
            uint32_t *g = realloc(m.corners, cap * sizeof *g);
            if (!g) {
                rc = off_fail(&L, CG_ERR_NOMEM, "out of memory for face %u", f);
                goto fail;
            }
            m.corners = g;
            ccap = cap;
        }
        for (uint64_t j = 0; j < k; j++) {
            uint64_t idx;
            off_skip(&L);
            if (L.p >= L.e) {
                rc = off_fail(&L, CG_ERR_PARSE, "unexpected end of file in face %u", f);
                goto fail;
            }
            const uint8_t *q = L.p;
            int64_t iv;
            if (!cg_parse_i64(&q, L.e, &iv) || !off_delim(&L, q)) {
                char t[32];
                off_token(t, sizeof t, L.p, L.e);
                rc = off_fail(&L, CG_ERR_PARSE, "malformed index '%s' in face %u", t, f);
                goto fail;
            }
            if (iv < 0 || (uint64_t)iv >= nv) {
                rc = off_fail(&L, CG_ERR_PARSE, "face %u has index %lld out of range (%llu vertices)", f,
                              (long long)iv, (unsigned long long)nv);
                goto fail;
            }
            L.p = q;
            idx = (uint64_t)iv;
            m.corners[nc++] = (uint32_t)idx;
        }
        m.offsets[f + 1] = (uint32_t)nc;
        /* the face colour, if any, is the rest of the line */
        if (!off_eol(&L)) off_skip_line(&L);
    }
    m.ncorners = (uint32_t)nc;
    cg_mesh_compact_offsets(&m);
    if ((rc = cg_mesh_validate(&m, err)) != CG_OK) goto fail;
    cg_mesh_move(out, &m);
    return CG_OK;
fail:
    cg_mesh_free(&m);
    return rc;
}

/* ---- writer ------------------------------------------------------------------- */

static int put_float(FILE *f, float x, int force_point) {
    char t[40];
    int len = cg_format_f32(t + 1, x);
    t[0] = ' ';
    if (force_point && !memchr(t + 1, '.', (size_t)len) && !memchr(t + 1, 'e', (size_t)len)) {
        memcpy(t + 1 + len, ".0", 2);
        len += 2;
    }
    return fwrite(t, 1, (size_t)len + 1, f) == (size_t)len + 1;
}

/* 1 when every colour component is exactly k/255 (as uint8 colours are). */
static int colours_are_bytes(const float *col, uint32_t nv) {
    for (size_t i = 0; i < 4 * (size_t)nv; i++) {
        float c = col[i];
        if (!(c >= 0.0f && c <= 1.0f)) return 0;
        float k = (float)(long)(c * 255.0f + 0.5f);
        if (k / 255.0f != c) return 0;
    }
    return 1;
}

static cg_result write_off(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err);

cg_result cg_write_off(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_mesh tmp;
    const cg_mesh *use;
    int ext = opt && opt->off_variants;
    cg_result r = cg__write_mesh(m, opt, ext ? 0 : CG_ATTR_NORMAL | CG_ATTR_UV | CG_ATTR_COLOR, &tmp, &use, err);
    if (r == CG_OK) r = write_off(use, f, opt, err);
    cg_mesh_free(&tmp);
    return r;
}

/* ok &= OP, keeping the errno of the first failure in *e. */
#define OFF_PUT(ok, e, op) do { if (ok) { errno = 0; if (!(op)) { (ok) = 0; (e) = errno ? errno : EIO; } } } while (0)

static cg_result write_off(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_write_options none;
    if (!opt) memset(&none, 0, sizeof none), opt = &none;
    const float *uv = opt->no_uvs ? NULL : m->uv, *nrm = opt->no_normals ? NULL : m->nrm;
    const float *col = opt->no_colors ? NULL : m->col;
    int ok = 1, e = 0;
    OFF_PUT(ok, e, fprintf(f, "%s%s%sOFF\n", uv ? "ST" : "", col ? "C" : "", nrm ? "N" : "") > 0);
    if (opt->comment) {
        const char *s = opt->comment;
        while (*s) {
            size_t len = strcspn(s, "\n");
            OFF_PUT(ok, e, fprintf(f, "# %.*s\n", (int)len, s) > 0);
            s += len + (s[len] == '\n');
        }
    }
    OFF_PUT(ok, e, fprintf(f, "%u %u 0\n", m->nv, m->nf) > 0);
    int bytes = col && colours_are_bytes(col, m->nv);
    for (uint32_t v = 0; v < m->nv && ok; v++) {
        const float *p = m->pos + 3 * (size_t)v;
        /* the first number has no leading space */
        char t[40];
        int len = cg_format_f32(t, p[0]);
        OFF_PUT(ok, e, fwrite(t, 1, (size_t)len, f) == (size_t)len);
        OFF_PUT(ok, e, put_float(f, p[1], 0) && put_float(f, p[2], 0));
        if (nrm)
            for (int j = 0; j < 3; j++) OFF_PUT(ok, e, put_float(f, nrm[3 * (size_t)v + j], 0));
        if (col)
            for (int j = 0; j < 4; j++) {
                float c = col[4 * (size_t)v + j];
                if (bytes) OFF_PUT(ok, e, fprintf(f, " %ld", (long)(c * 255.0f + 0.5f)) > 0);
                else OFF_PUT(ok, e, put_float(f, c, 1)); /* a '.' marks 0..1 floats */
            }
        if (uv)
            for (int j = 0; j < 2; j++) OFF_PUT(ok, e, put_float(f, uv[2 * (size_t)v + j], 0));
        OFF_PUT(ok, e, fputc('\n', f) != EOF);
    }
    for (uint32_t fc = 0; fc < m->nf && ok; fc++) {
        uint32_t k = cg_mesh_face_size(m, fc);
        const uint32_t *fv = cg_mesh_face(m, fc);
        OFF_PUT(ok, e, fprintf(f, "%u", k) > 0);
        for (uint32_t j = 0; j < k; j++) {
            if (fv[j] >= m->nv)
                return cg_error_set(err, CG_ERR_INVALID, "off writer: face %u has vertex %u out of range (%u)", fc,
                                    fv[j], m->nv);
            OFF_PUT(ok, e, fprintf(f, " %u", fv[j]) > 0);
        }
        OFF_PUT(ok, e, fputc('\n', f) != EOF);
    }
    OFF_PUT(ok, e, fflush(f) == 0 && !ferror(f));
    if (!ok) return cg__write_error(err, e);
    return CG_OK;
}
