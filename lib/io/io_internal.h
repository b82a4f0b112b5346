/* io_internal.h - low-level helpers shared by the format drivers (PLY, STL,
 * OBJ, OFF).  Header-only (static inline): nothing here is public API.
 *
 *  - byte order: cg_bswap16/32/64, cg_host_le, unaligned loads/stores.
 *  - text scanning over [p, end) buffers that need NOT be NUL-terminated
 *    (inputs may be mmapped): cg_parse_i64, cg_parse_f64, cg_parse_f32,
 *    cg_text_parse_f32, whitespace skipping, cg_line_of for error messages.
 *  - cg_format_f32: shortest "%g" text that reads back bit-exactly.
 *  - cg__write_mesh: the mesh a writer writes (dropped attributes welded).
 *  - cg__write_error: "write error: <strerror(errno)>" for the writers.
 *
 * Conventions for the parsers: they read one number starting exactly at *pp
 * (no leading whitespace skipped), never read at or past end, and on success
 * store the value, advance *pp past the number and return 1.  They do NOT
 * check what follows the number (OBJ needs '/' as a delimiter, PLY needs
 * whitespace): the caller checks.  On failure they return 0 and leave *pp.
 *
 * cg_parse_f32/f64 are correctly rounded (same result as strtof/strtod in
 * the C locale): the common case (<= 19 significant digits, |exp| <= 22) is
 * done exactly in double arithmetic; anything else (long mantissas, big
 * exponents, "inf", "nan", hex, a float32 double-rounding tie) falls back
 * to strtod/strtof on a NUL-terminated copy of the token (<= 127 chars).
 * cg_text_parse_f32 gives the same floats, and also takes 17-19 digit
 * mantissas on the fast path.  All of them share one scanner,
 * cg__scan_decimal, which yields the exact 64-bit mantissa and exponent.
 */
#ifndef CG_IO_INTERNAL_H
#define CG_IO_INTERNAL_H

#include "cg_io.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- byte order ------------------------------------------------------------ */

static inline uint16_t cg_bswap16(uint16_t x) { return (uint16_t)((x >> 8) | (x << 8)); }
static inline uint32_t cg_bswap32(uint32_t x) {
    return (x >> 24) | ((x >> 8) & 0xff00u) | ((x << 8) & 0xff0000u) | (x << 24);
}
static inline uint64_t cg_bswap64(uint64_t x) {
    return ((uint64_t)cg_bswap32((uint32_t)x) << 32) | cg_bswap32((uint32_t)(x >> 32));
}
/* 1 on a little-endian host; folds to a constant. */
static inline int cg_host_le(void) {
    const uint16_t one = 1;
    uint8_t b;
    memcpy(&b, &one, 1);
    return b == 1;
}
static inline uint32_t cg_load_u32le(const uint8_t *p) {
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline float cg_load_f32le(const uint8_t *p) {
    uint32_t u = cg_load_u32le(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static inline void cg_store_u32le(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline void cg_store_f32le(uint8_t *p, float f) {
    uint32_t u;
    memcpy(&u, &f, 4);
    cg_store_u32le(p, u);
}

/* Finite test on the bit pattern (works under -ffast-math too). */
static inline int cg_finite_f32(float f) {
    uint32_t u;
    memcpy(&u, &f, 4);
    return (u & 0x7f800000u) != 0x7f800000u;
}

/* ---- text scanning ---------------------------------------------------------- */

/* Horizontal whitespace: everything isspace() accepts except '\n'. */
static inline int cg_is_hspace(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
static inline int cg_is_space(int c) { return c == '\n' || cg_is_hspace(c); }
static inline const uint8_t *cg_skip_hspace(const uint8_t *p, const uint8_t *end) {
    while (p < end && cg_is_hspace(*p)) p++;
    return p;
}
static inline const uint8_t *cg_skip_space(const uint8_t *p, const uint8_t *end) {
    while (p < end && cg_is_space(*p)) p++;
    return p;
}
/* Past the next '\n' (or end). */
static inline const uint8_t *cg_skip_line(const uint8_t *p, const uint8_t *end) {
    const uint8_t *q = p < end ? memchr(p, '\n', (size_t)(end - p)) : NULL;
    return q ? q + 1 : end;
}

/* 1-based line number of pos.  O(pos - buf): call it when reporting an
 * error, not per line, so hot loops need no line counter. */
static inline unsigned long cg_line_of(const uint8_t *buf, const uint8_t *pos) {
    unsigned long line = 1;
    const uint8_t *p = buf;
    while (p < pos) {
        const uint8_t *q = memchr(p, '\n', (size_t)(pos - p));
        if (!q) break;
        line++;
        p = q + 1;
    }
    return line;
}

/* Decimal integer with optional sign; fails on overflow of int64. */
static inline int cg_parse_i64(const uint8_t **pp, const uint8_t *end, int64_t *out) {
    const uint8_t *p = *pp;
    int neg = 0;
    if (p < end && (*p == '-' || *p == '+')) neg = *p++ == '-';
    if (p >= end || (unsigned)(*p - '0') > 9) return 0;
    uint64_t v = 0;
    while (p < end && (unsigned)(*p - '0') <= 9) {
        unsigned d = (unsigned)(*p - '0');
        if (v > (UINT64_C(9223372036854775808) - d) / 10) return 0;
        v = v * 10 + d;
        p++;
    }
    if (!neg && v > (uint64_t)INT64_MAX) return 0;
    *out = neg ? (int64_t)(0 - v) : (int64_t)v;
    *pp = p;
    return 1;
}

/* strtod/strtof on a bounded copy of the token at p; returns chars used. */
static inline size_t cg__slow_number(const uint8_t *p, const uint8_t *end, double *d, float *f) {
    char tmp[128];
    size_t k = 0;
    while (p + k < end && k < sizeof tmp - 1 && !cg_is_space(p[k]) && p[k] != '/' && p[k] != ',') {
        tmp[k] = (char)p[k];
        k++;
    }
    tmp[k] = 0;
    char *e = tmp;
    if (f) *f = strtof(tmp, &e);
    else *d = strtod(tmp, &e);
    return (size_t)(e - tmp);
}

/* A decimal number as scanned: (-1)^neg * m * 10^exp10, where m holds the
 * first 19 significant digits exactly and lost says that a nonzero digit
 * after those was dropped (so the true value is a little above m*10^exp10). */
typedef struct cg__decimal {
    uint64_t m;
    long exp10;
    int neg, lost;
} cg__decimal;

/* Scan the decimal syntax [+-]digits[.digits][(e|E)[+-]digits] at *pp.
 * Returns 1 with *dec filled and *pp advanced past the number, 0 (*pp
 * untouched) when there is no number in this syntax ("inf", "nan", hex is
 * seen as "0" then junk, ...). */
static inline int cg__scan_decimal(const uint8_t **pp, const uint8_t *end, cg__decimal *dec) {
    const uint8_t *p = *pp;
    int neg = 0, any = 0, digits = 0, lost = 0;
    long exp10 = 0;
    uint64_t m = 0;
    if (p < end && (*p == '-' || *p == '+')) neg = *p++ == '-';
    while (p < end && *p == '0') { p++; any = 1; }
    while (p < end && (unsigned)(*p - '0') <= 9) {
        if (digits < 19) { m = m * 10 + (unsigned)(*p - '0'); digits++; }
        else { exp10++; lost |= *p != '0'; }
        p++; any = 1;
    }
    if (p < end && *p == '.') {
        p++;
        if (digits == 0)
            while (p < end && *p == '0') { p++; exp10--; any = 1; }
        while (p < end && (unsigned)(*p - '0') <= 9) {
            if (digits < 19) { m = m * 10 + (unsigned)(*p - '0'); digits++; exp10--; }
            else lost |= *p != '0';
            p++; any = 1;
        }
    }
    if (!any) return 0;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const uint8_t *q = p + 1;
        int eneg = 0;
        if (q < end && (*q == '-' || *q == '+')) eneg = *q++ == '-';
        if (q < end && (unsigned)(*q - '0') <= 9) {
            long e = 0;
            while (q < end && (unsigned)(*q - '0') <= 9) {
                if (e < 100000) e = e * 10 + (*q - '0');
                q++;
            }
            exp10 += eneg ? -e : e;
            p = q;
        }
    }
    dec->m = m;
    dec->exp10 = exp10;
    dec->neg = neg;
    dec->lost = lost;
    *pp = p;
    return 1;
}

/* |dec| as a double: m converted, then one multiply or divide by an exact
 * power of ten.  Returns 2 when *mag is correctly rounded (zero, or m <=
 * 2^53 with nothing lost: a single rounding), 1 when it is only within 2
 * double ulps of the true value (m was rounded, or digits were lost), 0
 * when |exp10| > 22 (no exact power of ten; *mag unset). */
static inline int cg__decimal_mag(const cg__decimal *dec, double *mag) {
    static const double p10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    if (dec->m == 0) { *mag = 0.0; return 2; }
    if (dec->exp10 < -22 || dec->exp10 > 22) return 0;
    double v = (double)dec->m;
    *mag = dec->exp10 < 0 ? v / p10[-dec->exp10] : v * p10[dec->exp10];
    return !dec->lost && dec->m <= (UINT64_C(1) << 53) ? 2 : 1;
}

static inline int cg_parse_f64(const uint8_t **pp, const uint8_t *end, double *out) {
    const uint8_t *p = *pp;
    cg__decimal dec;
    double a;
    if (cg__scan_decimal(&p, end, &dec) && cg__decimal_mag(&dec, &a) == 2) {
        *out = dec.neg ? -a : a;
        *pp = p;
        return 1;
    }
    size_t k = cg__slow_number(*pp, end, out, NULL);
    if (!k) return 0;
    *pp += k;
    return 1;
}

/* The float parsers.  Rounding the double magnitude a again to float is
 * wrong only when a is near a float rounding tie (low 29 bits of a's
 * mantissa near 0x10000000), or when the float would be subnormal or
 * overflow: those go to strtof.  When a is correctly rounded (mag 2), only
 * an exact tie is in doubt.  near_ok also accepts a within 2 ulps (mag 1),
 * refusing anything within 16 ulps of a tie: that makes 17-19 digit
 * mantissas, which "%.17g" writers (libigl, numpy) produce, fast too. */
static inline int cg__parse_f32(const uint8_t **pp, const uint8_t *end, float *out, int near_ok) {
    const uint8_t *p = *pp;
    cg__decimal dec;
    double a;
    if (cg__scan_decimal(&p, end, &dec)) {
        if (dec.m == 0) {
            *out = dec.neg ? -0.0f : 0.0f;
            *pp = p;
            return 1;
        }
        int r = cg__decimal_mag(&dec, &a);
        if ((r == 2 || (r == 1 && near_ok)) && a >= FLT_MIN && a <= FLT_MAX) {
            uint64_t bits;
            memcpy(&bits, &a, 8);
            uint32_t low = (uint32_t)(bits & 0x1fffffffu), tie = 0x10000000u;
            if (r == 2 ? low != tie : (low + 16 - tie) > 32) {
                float f = (float)a;
                *out = dec.neg ? -f : f;
                *pp = p;
                return 1;
            }
        }
    }
    size_t k = cg__slow_number(*pp, end, NULL, out);
    if (!k) return 0;
    *pp += k;
    return 1;
}

/* Correctly rounded: the same float as strtof. */
static inline int cg_parse_f32(const uint8_t **pp, const uint8_t *end, float *out) {
    return cg__parse_f32(pp, end, out, 0);
}

/* The same result as cg_parse_f32 (correctly rounded), but also fast for
 * 17-19 digit mantissas (see cg__parse_f32).  For the text formats (OBJ,
 * OFF), where such mantissas are common. */
static inline int cg_text_parse_f32(const uint8_t **pp, const uint8_t *end, float *out) {
    return cg__parse_f32(pp, end, out, 1);
}

/* Shortest of %.7g/%.8g/%.9g that reads back as exactly x (9 always does).
 * buf needs 32 bytes; returns the length. */
static inline int cg_format_f32(char *buf, float x) {
    if (x == 0.0f) return snprintf(buf, 32, "%s", signbit(x) ? "-0" : "0");
    if (!cg_finite_f32(x)) return snprintf(buf, 32, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
    for (int prec = 7; prec < 9; prec++) {
        int len = snprintf(buf, 32, "%.*g", prec, (double)x);
        if (strtof(buf, NULL) == x) return len;
    }
    return snprintf(buf, 32, "%.9g", (double)x);
}

/* ---- writing -------------------------------------------------------------------- */

/* The mesh a writer should write: m itself, or, when opt drops attributes
 * m has (or the format cannot store them: the CG_ATTR_* flags in cannot),
 * a copy in *tmp without them and with the vertices they alone had split
 * joined (cg_mesh_drop_attributes).  The writer frees *tmp (cg_mesh_free)
 * in every case; *tmp is initialised here. */
static inline cg_result cg__write_mesh(const cg_mesh *m, const cg_write_options *opt, unsigned cannot, cg_mesh *tmp,
                                       const cg_mesh **use, cg_error *err) {
    unsigned drop = cannot;
    cg_mesh_init(tmp);
    *use = m;
    if (opt && opt->no_normals) drop |= CG_ATTR_NORMAL;
    if (opt && opt->no_uvs) drop |= CG_ATTR_UV;
    if (opt && opt->no_colors) drop |= CG_ATTR_COLOR;
    if (!((drop & CG_ATTR_NORMAL) && m->nrm) && !((drop & CG_ATTR_UV) && m->uv) && !((drop & CG_ATTR_COLOR) && m->col))
        return CG_OK;
    cg_result r = cg_mesh_drop_attributes(tmp, m, drop, err);
    if (r == CG_OK) *use = tmp;
    return r;
}

/* glTF pieces the Draco writers (io_draco.c) share with io_gltf.c: unit
 * normals as the glTF writer writes them (3 floats per vertex into out,
 * zero ones from the triangles tris[0..3nt)), and the glTF writer's Draco
 * path (opt->draco: one KHR_draco_mesh_compression primitive). */
void cg__gltf_unit_normals(const cg_mesh *m, const uint32_t *tris, uint32_t nt, float *out);
cg_result cg__write_gltf_draco(const cg_mesh *m, FILE *f, const cg_write_options *opt, int binary, cg_error *err);

/* A writer's I/O failure, naming the reason: "write error: No space left on
 * device" (cg_write_file puts the path in front).  e: errno as left by the
 * failing call (saved by the caller when other calls came between); 0 when
 * the stream's error flag was all there was (reported as EIO). */
static inline cg_result cg__write_error(cg_error *err, int e) {
    return cg_error_set(err, CG_ERR_IO, "write error: %s", strerror(e ? e : EIO));
}

#endif
