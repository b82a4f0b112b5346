/* io_stl.c - STL reader and writer (binary and ascii).
 *
 * Binary vs ascii is decided by size, not by the word "solid": many binary
 * STLs have a header starting with "solid".  A buffer of exactly
 * 84 + 50*count bytes is binary; otherwise text starting with "solid" is
 * ascii; otherwise a binary STL with trailing bytes is accepted.  A binary
 * STL shorter than its count says (cut off, or a count too big for the
 * file) is still taken for binary STL, by the probe too when the bytes look
 * binary, so that the reader can say exactly that: "truncated binary STL",
 * with the byte offset, the triangle count and the expected and actual
 * sizes, instead of "not a mesh format".
 *
 * STL stores a triangle soup; the reader welds corners whose positions are
 * bit-equal (-0 folded onto +0) so the result is an indexed mesh, keeping
 * the order of first occurrence.  Stored facet normals are not kept (the
 * winding defines the orientation; cg_mesh has no per-face normals).
 *
 * Ascii facets with more than 3 vertices (seen in the wild, e.g. OpenSCAD's
 * toomanyvertices test) are read as one polygonal face with all its
 * corners, exactly as written: nothing is dropped or invented, the facet
 * count stays the file's, and a repeated corner shows up as a degenerate
 * face in cg-check.  A facet with fewer than 3 vertices is an error.
 *
 * Writer: binary by default (opt->ascii for text); facet normals computed
 * from the winding; polygons fan-triangulated; faces of fewer than 3
 * corners (points, segments) have no STL form and are skipped.
 */
#include "cg_alloc_internal.h"
#include "cg_io.h"
#include "io_internal.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *src_name(const char *src) { return src ? src : "<stl>"; }

static int is_binary_size(const uint8_t *buf, size_t n) {
    return n >= 84 && (uint64_t)cg_load_u32le(buf + 80) * 50 + 84 == n;
}

/* "solid" after optional whitespace, case-insensitive. */
static int starts_with_solid(const uint8_t *buf, size_t n) {
    const uint8_t *p = cg_skip_space(buf, buf + n);
    return (size_t)(buf + n - p) >= 5 && strncasecmp((const char *)p, "solid", 5) == 0 &&
           ((size_t)(buf + n - p) == 5 || cg_is_space(p[5]));
}

/* Control bytes other than whitespace (NUL above all) in the first bytes:
 * binary data, not text (high bytes may be UTF-8 text: not counted). */
static int has_binary_bytes(const uint8_t *buf, size_t n) {
    if (n > 4096) n = 4096;
    for (size_t i = 0; i < n; i++)
        if ((buf[i] < 0x20 && !cg_is_space(buf[i])) || buf[i] == 0x7f) return 1;
    return 0;
}

static int contains_word(const uint8_t *buf, size_t n, const char *w) {
    size_t k = strlen(w);
    for (size_t i = 0; i + k <= n; i++)
        if ((buf[i] | 0x20) == (w[0] | 0x20) && strncasecmp((const char *)buf + i, w, k) == 0) return 1;
    return 0;
}

/* Weld raw (3 floats per corner) positions into out.  Frees raw. */
static cg_result weld_into(float *raw, uint32_t ncorners, uint32_t *offsets, uint32_t nf, const char *src,
                           cg_mesh *out, cg_error *err) {
    uint32_t *remap = cg_alloc_big((ncorners ? ncorners : 1) * sizeof *remap);
    if (!remap) {
        free(raw); free(offsets);
        return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory welding %u corners", src_name(src), ncorners);
    }
    for (size_t i = 0; i < 3 * (size_t)ncorners; i++)
        if (raw[i] == 0.0f) raw[i] = 0.0f; /* -0 -> +0: equal positions get equal bits */
    uint32_t nv = cg_weld_exact(raw, ncorners, remap);
    float *pos = cg_alloc_big((nv ? nv : 1) * 3 * sizeof *pos);
    if (!pos) {
        free(raw); free(offsets); free(remap);
        return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory for %u vertices", src_name(src), nv);
    }
    /* remap[v] <= v, so an earlier entry is already renumbered when read */
    uint32_t k = 0;
    for (uint32_t v = 0; v < ncorners; v++) {
        if (remap[v] == v) {
            memcpy(pos + 3 * (size_t)k, raw + 3 * (size_t)v, 3 * sizeof *pos);
            remap[v] = k++;
        } else {
            remap[v] = remap[remap[v]];
        }
    }
    free(raw);
    cg_mesh_free(out);
    out->nv = nv;
    out->pos = pos;
    out->nf = nf;
    out->ncorners = ncorners;
    out->corners = remap;
    out->offsets = offsets;
    cg_mesh_compact_offsets(out);
    cg_result rc = cg_mesh_validate(out, err);
    if (rc != CG_OK) cg_mesh_free(out);
    return rc;
}

static cg_result read_binary(const uint8_t *buf, size_t n, const char *src, int allow_nonfinite, cg_mesh *out,
                             cg_error *err) {
    if (n < 84)
        return cg_error_set(err, CG_ERR_PARSE,
                            "%s: byte %zu: truncated binary STL: the file ends inside the 84-byte header (%zu bytes)",
                            src_name(src), n, n);
    uint32_t nt = cg_load_u32le(buf + 80);
    uint64_t need = (uint64_t)nt * 50 + 84;
    if (need > n) {
        size_t whole = (n - 84) / 50;
        if ((n - 84) % 50)
            return cg_error_set(err, CG_ERR_PARSE,
                                "%s: byte %zu: truncated binary STL: the file ends inside triangle %zu; the header's "
                                "%u triangles need %" PRIu64 " bytes, the file has %zu",
                                src_name(src), 84 + 50 * whole, whole, nt, need, n);
        return cg_error_set(err, CG_ERR_PARSE,
                            "%s: byte 80: truncated binary STL: the header declares %u triangles (%" PRIu64
                            " bytes) but the file has %zu bytes, room for %zu",
                            src_name(src), nt, need, n, whole);
    }
    if (nt > UINT32_MAX / 3)
        return cg_error_set(err, CG_ERR_PARSE, "%s: byte 80: %u facets is more than cg can index", src_name(src), nt);
    float *raw = cg_alloc_big(((size_t)nt * 9 + 1) * sizeof *raw);
    if (!raw) return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory for %u facets", src_name(src), nt);
    const uint8_t *p = buf + 84;
    for (size_t t = 0; t < nt; t++, p += 50) {
        float *q = raw + 9 * t;
        if (cg_host_le()) memcpy(q, p + 12, 36);
        else for (int k = 0; k < 9; k++) q[k] = cg_load_f32le(p + 12 + 4 * k);
    }
    for (size_t t = 0; t < nt && !allow_nonfinite; t++) {
        const float *q = raw + 9 * t;
        for (int k = 0; k < 9; k++)
            if (!cg_finite_f32(q[k])) {
                free(raw);
                return cg_error_set(err, CG_ERR_PARSE, "%s: byte %zu: facet %zu vertex %d has a non-finite coordinate",
                                    src_name(src), 84 + 50 * t + 12 + 4 * (size_t)k, t, k / 3);
            }
    }
    return weld_into(raw, 3 * nt, NULL, nt, src, out, err);
}

/* Ascii: keyword lines.  Tolerant of case, blank lines, missing
 * "outer loop"/"endloop", several solids and a missing final endsolid. */
typedef struct fvec { float *v; size_t n, cap; } fvec;

static int fvec_push3(fvec *a, const float *x) {
    if (a->n + 3 > a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 3 * 1024;
        float *v = realloc(a->v, cap * sizeof *v);
        if (!v) return 0;
        a->v = v;
        a->cap = cap;
    }
    memcpy(a->v + a->n, x, 3 * sizeof *x);
    a->n += 3;
    return 1;
}

static int kw(const uint8_t *w, size_t n, const char *s) { return strlen(s) == n && strncasecmp((const char *)w, s, n) == 0; }

static cg_result read_ascii(const uint8_t *buf, size_t n, const char *src, int allow_nonfinite, cg_mesh *out,
                            cg_error *err) {
    const uint8_t *p = buf, *end = buf + n;
    fvec raw = {0};
    uint32_t *offsets = NULL;          /* only once a polygon facet shows up */
    size_t nf = 0, cap_off = 0;
    unsigned long line = 0;
    int in_solid = 0, in_facet = 0, nsolids = 0;
    size_t facet_start = 0;            /* raw.n at "facet" */
    unsigned long facet_line = 0;
    const char *what = NULL;
    char whatbuf[160];
    while (p < end) {
        line++;
        const uint8_t *eol = cg_skip_line(p, end);
        const uint8_t *w = cg_skip_hspace(p, eol), *we = w;
        while (we < eol && !cg_is_space(*we)) we++;
        size_t wn = (size_t)(we - w);
        if (wn == 0) { p = eol; continue; }
        if (kw(w, wn, "solid")) {
            if (in_solid) { what = "\"solid\" inside a solid (missing endsolid)"; goto fail; }
            in_solid = 1;
            nsolids++;
        } else if (kw(w, wn, "endsolid")) {
            if (!in_solid) { what = "\"endsolid\" without \"solid\""; goto fail; }
            if (in_facet) { what = "\"endsolid\" inside a facet (missing endfacet)"; goto fail; }
            in_solid = 0;
        } else if (kw(w, wn, "facet")) {
            if (!in_solid) { what = "\"facet\" outside a solid"; goto fail; }
            if (in_facet) { what = "\"facet\" inside a facet (missing endfacet)"; goto fail; }
            in_facet = 1;
            facet_start = raw.n;
            facet_line = line;
        } else if (kw(w, wn, "outer") || kw(w, wn, "endloop")) {
            if (!in_facet) { snprintf(whatbuf, sizeof whatbuf, "\"%.*s\" outside a facet", (int)wn, (const char *)w); what = whatbuf; goto fail; }
        } else if (kw(w, wn, "vertex")) {
            if (!in_facet) { what = "\"vertex\" outside a facet"; goto fail; }
            float x[3];
            const uint8_t *q = we;
            for (int k = 0; k < 3; k++) {
                q = cg_skip_hspace(q, eol);
                const uint8_t *t = q;
                if (!cg_parse_f32(&q, eol, &x[k]) || (q < eol && !cg_is_space(*q))) {
                    const uint8_t *te = t;
                    while (te < eol && !cg_is_space(*te) && te - t < 30) te++;
                    snprintf(whatbuf, sizeof whatbuf, "bad vertex coordinate \"%.*s\"", (int)(te - t), (const char *)t);
                    what = whatbuf;
                    goto fail;
                }
                if (!allow_nonfinite && !cg_finite_f32(x[k])) {
                    snprintf(whatbuf, sizeof whatbuf, "non-finite vertex coordinate \"%.*s\"", (int)(q - t), (const char *)t);
                    what = whatbuf;
                    goto fail;
                }
            }
            if (cg_skip_space(q, eol) != eol) { what = "more than 3 coordinates on a vertex line"; goto fail; }
            if (raw.n / 3 >= UINT32_MAX - 8) { what = "too many vertices"; goto fail; }
            if (!fvec_push3(&raw, x)) goto nomem;
        } else if (kw(w, wn, "endfacet")) {
            if (!in_facet) { what = "\"endfacet\" outside a facet"; goto fail; }
            size_t k = (raw.n - facet_start) / 3;
            if (k < 3) {
                snprintf(whatbuf, sizeof whatbuf, "facet starting on line %lu has %zu vertices (3 needed)", facet_line, k);
                what = whatbuf;
                goto fail;
            }
            if (k != 3 && !offsets) {
                cap_off = 2 * nf + 64;
                offsets = malloc(cap_off * sizeof *offsets);
                if (!offsets) goto nomem;
                for (size_t i = 0; i <= nf; i++) offsets[i] = (uint32_t)(3 * i);
            }
            if (offsets) {
                if (nf + 2 > cap_off) {
                    uint32_t *o = realloc(offsets, 2 * cap_off * sizeof *o);
                    if (!o) goto nomem;
                    offsets = o;
                    cap_off *= 2;
                }
                offsets[nf + 1] = (uint32_t)(raw.n / 3);
            }
            nf++;
            in_facet = 0;
        } else {
            snprintf(whatbuf, sizeof whatbuf, "unexpected \"%.*s\"", (int)(wn > 40 ? 40 : wn), (const char *)w);
            what = whatbuf;
            goto fail;
        }
        p = eol;
    }
    if (in_facet) {
        line = facet_line;
        what = "facet not closed by endfacet before the end of the input";
        goto fail;
    }
    if (nsolids == 0) { line = 1; what = "no \"solid\""; goto fail; }
    return weld_into(raw.v, (uint32_t)(raw.n / 3), offsets, (uint32_t)nf, src, out, err);
fail:
    free(raw.v); free(offsets);
    return cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: %s", src_name(src), line, what);
nomem:
    free(raw.v); free(offsets);
    return cg_error_set(err, CG_ERR_NOMEM, "%s: line %lu: out of memory", src_name(src), line);
}

cg_result cg_read_stl(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_stl_opts(buf, n, src, NULL, out, err);
}

cg_result cg_read_stl_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err) {
    int lax = opt && opt->allow_nonfinite;
    cg_mesh_free(out);
    if (!buf || n == 0) return cg_error_set(err, CG_ERR_PARSE, "%s: byte 0: empty input", src_name(src));
    if (is_binary_size(buf, n)) return read_binary(buf, n, src, lax, out, err);
    if (starts_with_solid(buf, n)) {
        /* A binary file with trailing bytes can still start with "solid":
         * only NUL-free text that mentions facets or ends its solid is ascii. */
        size_t head = n < 4096 ? n : 4096;
        int text = memchr(buf, 0, head < 84 ? head : 84) == NULL &&
                   (contains_word(buf, head, "facet") || contains_word(buf, head, "endsolid"));
        /* not ascii, but too short or not binary either: the ascii reader's message */
        if (text || n < 84 || !has_binary_bytes(buf, n)) return read_ascii(buf, n, src, lax, out, err);
    }
    if (n < 84)
        return cg_error_set(err, CG_ERR_PARSE, "%s: byte %zu: not an STL file (no \"solid\", and shorter than the 84-byte binary header)",
                            src_name(src), n);
    return read_binary(buf, n, src, lax, out, err); /* reports a truncated body */
}

/* Bytes that start other binary files the probe should not call STL. */
static int other_magic(const uint8_t *b, size_t n) {
    static const char *const magic[] = {"\x89PNG", "PK\x03\x04", "\x1f\x8b", "\x7f" "ELF", "\xff\xd8\xff", "%PDF",
                                        "glTF", "DRACO", "ply", "GIF8", NULL};
    for (int i = 0; magic[i]; i++) {
        size_t k = strlen(magic[i]);
        if (n >= k && !memcmp(b, magic[i], k)) return 1;
    }
    return 0;
}

int cg_probe_stl(const uint8_t *buf, size_t n, size_t total) {
    if (n >= 84 && (uint64_t)cg_load_u32le(buf + 80) * 50 + 84 == total) return 90;
    if (starts_with_solid(buf, n)) {
        size_t head = n < 4096 ? n : 4096;
        if (contains_word(buf, head, "facet")) return 80;
        if (contains_word(buf, head, "endsolid")) return 20;
    }
    /* A header and a count, and a size that does not match (cut off, or
     * trailing bytes): binary STL when the bytes are binary and the first
     * triangle (when there) is 12 finite numbers of sane size.  A weak
     * guess, so the reader can say what is wrong with it. */
    if (n >= 84 && total >= 84 && cg_load_u32le(buf + 80) > 0 && has_binary_bytes(buf, n) && !other_magic(buf, n)) {
        if (n >= 84 + 48)
            for (int k = 0; k < 12; k++) {
                float x = cg_load_f32le(buf + 84 + 4 * k);
                if (!cg_finite_f32(x) || fabsf(x) > 1e30f) return 0;
            }
        return 10;
    }
    return 0;
}

/* ---- writer ------------------------------------------------------------------ */

static void tri_normal(const float *a, const float *b, const float *c, float *nrm) {
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
    double l = sqrt(x * x + y * y + z * z);
    if (!(l > 0) || !isfinite(l)) { nrm[0] = nrm[1] = nrm[2] = 0.0f; return; }
    nrm[0] = (float)(x / l); nrm[1] = (float)(y / l); nrm[2] = (float)(z / l);
}

cg_result cg_write_stl(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    static const cg_write_options defaults;
    if (!opt) opt = &defaults;
    cg_result rc = cg_mesh_validate(m, err);
    if (rc != CG_OK) return rc;
    uint64_t ntri = 0;
    for (uint32_t i = 0; i < m->nf; i++) {
        uint32_t k = cg_mesh_face_size(m, i);
        if (k >= 3) ntri += k - 2;
    }
    int failed = 0;
    if (opt->ascii) {
        char a[32], b[32], c[32];
        if (fputs("solid cg\n", f) < 0) failed = 1;
        for (uint32_t i = 0; i < m->nf && !failed; i++) {
            uint32_t k = cg_mesh_face_size(m, i);
            const uint32_t *fc = cg_mesh_face(m, i);
            for (uint32_t j = 1; j + 1 < k; j++) {
                const float *v[3] = {m->pos + 3 * (size_t)fc[0], m->pos + 3 * (size_t)fc[j], m->pos + 3 * (size_t)fc[j + 1]};
                float nrm[3];
                tri_normal(v[0], v[1], v[2], nrm);
                cg_format_f32(a, nrm[0]); cg_format_f32(b, nrm[1]); cg_format_f32(c, nrm[2]);
                if (fprintf(f, "  facet normal %s %s %s\n    outer loop\n", a, b, c) < 0) failed = 1;
                for (int t = 0; t < 3; t++) {
                    cg_format_f32(a, v[t][0]); cg_format_f32(b, v[t][1]); cg_format_f32(c, v[t][2]);
                    if (fprintf(f, "      vertex %s %s %s\n", a, b, c) < 0) failed = 1;
                }
                if (fputs("    endloop\n  endfacet\n", f) < 0) failed = 1;
            }
        }
        if (fputs("endsolid cg\n", f) < 0) failed = 1;
    } else {
        if (ntri > UINT32_MAX)
            return cg_error_set(err, CG_ERR_INVALID, "stl: %" PRIu64 " triangles do not fit a binary STL", ntri);
        uint8_t hdr[84];
        memset(hdr, 0, sizeof hdr);
        const char *c = opt->comment ? opt->comment : "binary STL written by cg " CG_VERSION;
        /* never start with "solid": naive readers would take it for ascii */
        const char *lead = c + strspn(c, " \t\r\n\v\f");
        size_t off = strncasecmp(lead, "solid", 5) == 0 ? 4 : 0;
        if (off) memcpy(hdr, "cg: ", 4);
        size_t len = strlen(c);
        memcpy(hdr + off, c, len > 80 - off ? 80 - off : len);
        cg_store_u32le(hdr + 80, (uint32_t)ntri);
        if (fwrite(hdr, 1, 84, f) != 84) failed = 1;
        enum { CHUNK = 8192 };
        uint8_t *out = malloc(CHUNK * 50);
        if (!out) return cg_error_set(err, CG_ERR_NOMEM, "stl: out of memory for the write buffer");
        size_t nb = 0;
        for (uint32_t i = 0; i < m->nf && !failed; i++) {
            uint32_t k = cg_mesh_face_size(m, i);
            const uint32_t *fc = cg_mesh_face(m, i);
            for (uint32_t j = 1; j + 1 < k; j++) {
                const float *v[3] = {m->pos + 3 * (size_t)fc[0], m->pos + 3 * (size_t)fc[j], m->pos + 3 * (size_t)fc[j + 1]};
                float nrm[3];
                tri_normal(v[0], v[1], v[2], nrm);
                uint8_t *q = out + 50 * nb;
                for (int t = 0; t < 3; t++) cg_store_f32le(q + 4 * t, nrm[t]);
                for (int t = 0; t < 9; t++) cg_store_f32le(q + 12 + 4 * t, v[t / 3][t % 3]);
                q[48] = q[49] = 0;
                if (++nb == CHUNK) {
                    if (fwrite(out, 50, nb, f) != nb) failed = 1;
                    nb = 0;
                }
            }
        }
        if (nb && !failed && fwrite(out, 50, nb, f) != nb) failed = 1;
        free(out);
    }
    if (failed || fflush(f) != 0 || ferror(f)) return cg__write_error(err, errno);
    return CG_OK;
}
