/* io_obj_internal.h - knobs of the OBJ reader that tests need (not public). */
#ifndef CG_IO_OBJ_INTERNAL_H
#define CG_IO_OBJ_INTERNAL_H

#include "cg_mesh.h"
#include "io_internal.h"

/* cg_read_obj with an explicit number of parse threads: 1 parses in the
 * calling thread, k > 1 splits the buffer into k chunks at line boundaries
 * whatever its size, 0 chooses by size and core count (as cg_read_obj).
 * Every choice must give the identical mesh. */
cg_result cg_read_obj_threads(const uint8_t *buf, size_t n, const char *src, cg_mesh *out,
                              cg_error *err, unsigned nthreads);

/* Like cg_parse_f32 (correctly rounded: the same float as strtof) but also
 * fast for 17-19 digit mantissas, which "%.17g" writers (libigl, numpy)
 * produce: the mantissa is accumulated exactly in 64 bits and scaled in
 * double, which is within 2 double ulps of the true value; rounding that to
 * float is only in doubt within a few ulps of a float tie, and those few go
 * to cg_parse_f32.  Shared by the OBJ and OFF readers. */
static inline int cg_text_parse_f32(const uint8_t **pp, const uint8_t *end, float *out) {
    static const double p10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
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
    if (!any) return cg_parse_f32(pp, end, out); /* inf, nan, or not a number */
    if (p < end && (*p == 'e' || *p == 'E')) {
        const uint8_t *q = p + 1;
        int eneg = 0;
        if (q < end && (*q == '-' || *q == '+')) eneg = *q++ == '-';
        if (q < end && (unsigned)(*q - '0') <= 9) {
            long x = 0;
            while (q < end && (unsigned)(*q - '0') <= 9) {
                if (x < 100000) x = x * 10 + (*q - '0');
                q++;
            }
            exp10 += eneg ? -x : x;
            p = q;
        }
    }
    if (m == 0) {
        *out = neg ? -0.0f : 0.0f;
        *pp = p;
        return 1;
    }
    if (exp10 >= -22 && exp10 <= 22) {
        double d = (double)m;
        d = exp10 < 0 ? d / p10[-exp10] : d * p10[exp10];
        if (d >= FLT_MIN && d <= FLT_MAX) {
            uint64_t bits;
            memcpy(&bits, &d, 8);
            uint32_t low = (uint32_t)(bits & 0x1fffffffu), tie = 0x10000000u;
            int exact = !lost && m <= (UINT64_C(1) << 53);
            if (exact ? low != tie : (low + 16 - tie) > 32) {
                float f = (float)d;
                *out = neg ? -f : f;
                *pp = p;
                return 1;
            }
        }
    }
    return cg_parse_f32(pp, end, out);
}

#endif
