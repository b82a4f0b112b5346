/* io_obj_lines.c - OBJ line elements (cg_obj_lines.h). */
#include "cg_obj_lines.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cg_obj_lines_free(cg_obj_lines *l) {
    free(l->pos);
    free(l->pairs);
    memset(l, 0, sizeof *l);
}

static int grow(void **p, uint32_t *cap, uint32_t need, size_t elem) {
    if (need <= *cap) return 1;
    uint64_t c = *cap ? (uint64_t)*cap * 2 : 1024;
    while (c < need) c *= 2;
    if (c > UINT32_MAX / 4) return 0;
    void *q = realloc(*p, c * elem);
    if (!q) return 0;
    *p = q, *cap = (uint32_t)c;
    return 1;
}

cg_result cg_obj_lines_read(const char *path, cg_obj_lines *out, cg_error *err) {
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "rb");
    if (!f) return cg_error_set(err, CG_ERR_IO, "%s: %s", path, strerror(errno));
    char line[4096];
    unsigned long ln = 0;
    uint32_t vcap = 0, pcap = 0;
    cg_result r = CG_OK;
    while (r == CG_OK && fgets(line, sizeof line, f)) {
        ln++;
        char *s = line;
        while (*s == ' ' || *s == '\t') s++;
        if (s[0] == 'v' && (s[1] == ' ' || s[1] == '\t')) {
            char *e = s + 1;
            if (!grow((void **)&out->pos, &vcap, 3 * (out->nv + 1), sizeof(float))) {
                r = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", path);
                break;
            }
            for (int c = 0; c < 3; c++) {
                char *q;
                double x = strtod(e, &q);
                if (q == e || !isfinite(x)) {
                    r = cg_error_set(err, CG_ERR_PARSE, "%s:%lu: bad vertex coordinate", path, ln);
                    break;
                }
                out->pos[3 * (size_t)out->nv + c] = (float)x;
                e = q;
            }
            out->nv++;
        } else if (s[0] == 'l' && (s[1] == ' ' || s[1] == '\t')) {
            char *e = s + 1;
            long prev = -1;
            for (;;) {
                char *q;
                long i = strtol(e, &q, 10);
                if (q == e) break;
                while (*q && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\n') q++; /* "i/t" */
                e = q;
                long idx = i > 0 ? i - 1 : (long)out->nv + i;
                if (i == 0 || idx < 0 || idx >= (long)out->nv) {
                    r = cg_error_set(err, CG_ERR_PARSE, "%s:%lu: line index %ld names no vertex", path, ln, i);
                    break;
                }
                if (prev >= 0) {
                    if (!grow((void **)&out->pairs, &pcap, 2 * (out->n + 1), sizeof(uint32_t))) {
                        r = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", path);
                        break;
                    }
                    out->pairs[2 * (size_t)out->n] = (uint32_t)prev, out->pairs[2 * (size_t)out->n + 1] = (uint32_t)idx;
                    out->n++;
                }
                prev = idx;
            }
        }
    }
    if (r == CG_OK && ferror(f)) r = cg_error_set(err, CG_ERR_IO, "%s: read error", path);
    fclose(f);
    if (r) cg_obj_lines_free(out);
    return r;
}

static void put_u32le(uint8_t *b, uint32_t x) { b[0] = (uint8_t)x, b[1] = (uint8_t)(x >> 8), b[2] = (uint8_t)(x >> 16), b[3] = (uint8_t)(x >> 24); }

void cg_obj_lines_write(const cg_obj_lines *l, int format, FILE *f) {
    if (format == CG_LINES_OBJ) {
        fprintf(f, "# cg lines: %u vertices, %u segments\n", l->nv, l->n);
        for (uint32_t i = 0; i < l->nv; i++)
            fprintf(f, "v %.9g %.9g %.9g\n", l->pos[3 * i], l->pos[3 * i + 1], l->pos[3 * i + 2]);
        for (uint32_t s = 0; s < l->n;) { /* chained segments (a b)(b c)... as one statement */
            fprintf(f, "l %u %u", l->pairs[2 * s] + 1, l->pairs[2 * s + 1] + 1);
            s++;
            while (s < l->n && l->pairs[2 * s] == l->pairs[2 * s - 1]) fprintf(f, " %u", l->pairs[2 * s + 1] + 1), s++;
            fputc('\n', f);
        }
        return;
    }
    int ascii = format == CG_LINES_PLY_ASCII;
    fprintf(f, "ply\nformat %s 1.0\ncomment cg lines\nelement vertex %u\nproperty float x\nproperty float y\n"
               "property float z\nelement edge %u\nproperty int vertex1\nproperty int vertex2\nend_header\n",
            ascii ? "ascii" : "binary_little_endian", l->nv, l->n);
    for (uint32_t i = 0; i < l->nv; i++) {
        if (ascii) {
            fprintf(f, "%.9g %.9g %.9g\n", l->pos[3 * i], l->pos[3 * i + 1], l->pos[3 * i + 2]);
            continue;
        }
        uint8_t b[12];
        for (int k = 0; k < 3; k++) {
            uint32_t x;
            memcpy(&x, l->pos + 3 * i + k, 4);
            put_u32le(b + 4 * k, x);
        }
        fwrite(b, 1, 12, f);
    }
    for (uint32_t s = 0; s < l->n; s++) {
        if (ascii) {
            fprintf(f, "%u %u\n", l->pairs[2 * s], l->pairs[2 * s + 1]);
            continue;
        }
        uint8_t b[8];
        put_u32le(b, l->pairs[2 * s]), put_u32le(b + 4, l->pairs[2 * s + 1]);
        fwrite(b, 1, 8, f);
    }
}

uint64_t cg_line_segments_count(const uint8_t *buf, size_t n) {
    const uint8_t *p = buf, *e = buf + n;
    if (n >= 4 && !memcmp(buf, "ply", 3) && (buf[3] == '\n' || buf[3] == '\r')) {
        /* the header: "element edge N" */
        while (p < e) {
            const uint8_t *q = memchr(p, '\n', (size_t)(e - p));
            if (!q) q = e;
            size_t len = (size_t)(q - p);
            if (len >= 10 && !memcmp(p, "end_header", 10)) break;
            if (len > 13 && !memcmp(p, "element edge ", 13)) {
                uint64_t v = 0;
                for (const uint8_t *d = p + 13; d < q && *d >= '0' && *d <= '9'; d++) v = v * 10 + (uint64_t)(*d - '0');
                return v;
            }
            p = q + 1;
        }
        return 0;
    }
    uint64_t segs = 0;
    while (p < e) {
        const uint8_t *q = memchr(p, '\n', (size_t)(e - p));
        if (!q) q = e;
        while (p < q && (*p == ' ' || *p == '\t')) p++;
        if (q - p > 2 && p[0] == 'l' && (p[1] == ' ' || p[1] == '\t')) {
            uint64_t k = 0;
            for (const uint8_t *s = p + 1; s < q;) {
                while (s < q && (*s == ' ' || *s == '\t' || *s == '\r')) s++;
                if (s >= q || *s == '#') break;
                k++;
                while (s < q && *s != ' ' && *s != '\t' && *s != '\r') s++;
            }
            if (k > 1) segs += k - 1;
        }
        p = q + 1;
    }
    return segs;
}
