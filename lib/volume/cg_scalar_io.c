/* cg_scalar_io.c - NRRD and MetaImage scalar volumes (cg_scalar_io.h). */
#include "cg_scalar_io.h"

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cg_io.h"
#include "cg_volume_io.h"

#ifdef CG_HAVE_ZLIB
#include <zlib.h>
#endif

int cg_scalar_have_zlib(void) {
#ifdef CG_HAVE_ZLIB
    return 1;
#else
    return 0;
#endif
}

/* ---- element types ------------------------------------------------------------ */

enum { T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_I64, T_U64, T_F32, T_F64, T_COUNT };
static const int type_size[T_COUNT] = {1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
static const char *const type_name[T_COUNT] = {"int8",  "uint8",  "int16", "uint16", "int32",
                                               "uint32", "int64", "uint64", "float",  "double"};

static const struct {
    const char *name;
    int type;
} nrrd_types[] = {
    {"signed char", T_I8}, {"int8", T_I8}, {"int8_t", T_I8},
    {"uchar", T_U8}, {"unsigned char", T_U8}, {"uint8", T_U8}, {"uint8_t", T_U8},
    {"short", T_I16}, {"short int", T_I16}, {"signed short", T_I16}, {"signed short int", T_I16},
    {"int16", T_I16}, {"int16_t", T_I16},
    {"ushort", T_U16}, {"unsigned short", T_U16}, {"unsigned short int", T_U16}, {"uint16", T_U16},
    {"uint16_t", T_U16},
    {"int", T_I32}, {"signed int", T_I32}, {"int32", T_I32}, {"int32_t", T_I32},
    {"uint", T_U32}, {"unsigned int", T_U32}, {"uint32", T_U32}, {"uint32_t", T_U32},
    {"longlong", T_I64}, {"long long", T_I64}, {"long long int", T_I64}, {"signed long long", T_I64},
    {"signed long long int", T_I64}, {"int64", T_I64}, {"int64_t", T_I64},
    {"ulonglong", T_U64}, {"unsigned long long", T_U64}, {"unsigned long long int", T_U64},
    {"uint64", T_U64}, {"uint64_t", T_U64},
    {"float", T_F32}, {"double", T_F64},
};

static const struct {
    const char *name;
    int type;
} meta_types[] = {
    {"MET_CHAR", T_I8},   {"MET_UCHAR", T_U8},     {"MET_SHORT", T_I16},     {"MET_USHORT", T_U16},
    {"MET_INT", T_I32},   {"MET_UINT", T_U32},     {"MET_LONG", T_I32},      {"MET_ULONG", T_U32},
    {"MET_LONG_LONG", T_I64}, {"MET_ULONG_LONG", T_U64}, {"MET_FLOAT", T_F32}, {"MET_DOUBLE", T_F64},
};

static uint64_t load_uint(const uint8_t *p, int size, int big) {
    uint64_t u = 0;
    for (int b = 0; b < size; b++) u |= (uint64_t)p[big ? size - 1 - b : b] << (8 * b);
    return u;
}

static double decode(const uint8_t *p, int type, int big) {
    uint64_t u = load_uint(p, type_size[type], big);
    switch (type) {
    case T_I8: return (double)(int8_t)u;
    case T_U8: return (double)u;
    case T_I16: return (double)(int16_t)u;
    case T_U16: return (double)u;
    case T_I32: return (double)(int32_t)u;
    case T_U32: return (double)u;
    case T_I64: return (double)(int64_t)u;
    case T_U64: return (double)u;
    case T_F32: {
        uint32_t w = (uint32_t)u;
        float f;
        memcpy(&f, &w, 4);
        return f;
    }
    default: {
        double d;
        memcpy(&d, &u, 8);
        return d;
    }
    }
}

/* ---- the header both formats fill ---------------------------------------------- */

typedef struct desc {
    const char *src;
    int type;             /* T_*, -1 = not given */
    int type_line;
    int big, have_endian;
    int gzip;
    uint64_t dims[3];
    int have_dims;
    double spacing[3];    /* signed */
    int spacing_line;     /* 0 = not given (voxel 1) */
    double origin[3];
    char file[1024];      /* detached data file, "" = attached */
    int file_line;
    long long byte_skip;  /* -1: the data are the last bytes */
    long long line_skip;
    size_t data_off;      /* attached data start */
    int have_data_off;
} desc;

static void desc_init(desc *d, const char *src) {
    memset(d, 0, sizeof *d);
    d->src = src;
    d->type = -1;
    d->spacing[0] = d->spacing[1] = d->spacing[2] = 1;
}

/* The next line of buf from *pos: [*line, *line + *len) without the line
 * end; 0 at the end of buf.  *ended says whether a '\n' ended it. */
static int next_line(const uint8_t *buf, size_t n, size_t *pos, const char **line, size_t *len, int *ended) {
    if (*pos >= n) return 0;
    const uint8_t *s = buf + *pos;
    const uint8_t *e = memchr(s, '\n', n - *pos);
    size_t l = e ? (size_t)(e - s) : n - *pos;
    *line = (const char *)s;
    *pos += l + (e ? 1 : 0);
    *ended = e != NULL;
    if (l && s[l - 1] == '\r') l--;
    *len = l;
    return 1;
}

static void trim(char *s) {
    size_t l = strlen(s);
    while (l && isspace((unsigned char)s[l - 1])) s[--l] = 0;
    size_t b = 0;
    while (s[b] && isspace((unsigned char)s[b])) b++;
    if (b) memmove(s, s + b, l - b + 1);
}

/* Exactly count numbers separated by blanks (and, for NRRD vectors, commas
 * and parentheses when vec). */
static int parse_numbers(const char *s, double *out, int count, int vec) {
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", s);
    if (vec) {
        size_t l = strlen(tmp);
        if (l < 2 || tmp[0] != '(' || tmp[l - 1] != ')') return 0;
        for (char *p = tmp; *p; p++)
            if (*p == '(' || *p == ')' || *p == ',') *p = ' ';
    }
    char *p = tmp;
    for (int i = 0; i < count; i++) {
        char *e;
        errno = 0;
        out[i] = strtod(p, &e);
        if (e == p || errno || !isfinite(out[i])) return 0;
        p = e;
    }
    while (isspace((unsigned char)*p)) p++;
    return *p == 0;
}

static int parse_sizes(const char *s, uint64_t *out, int max) {
    int n = 0;
    const char *p = s;
    for (;;) {
        while (isspace((unsigned char)*p)) p++;
        if (!*p) return n;
        if (!isdigit((unsigned char)*p) || n == max) return -1;
        char *e;
        errno = 0;
        unsigned long long v = strtoull(p, &e, 10);
        if (errno || v == 0 || v > (1ull << 31)) return -1;
        out[n++] = v;
        p = e;
    }
}

static int parse_int(const char *s, long long *out) {
    char *e;
    errno = 0;
    long long v = strtoll(s, &e, 10);
    while (isspace((unsigned char)*e)) e++;
    if (e == s || *e || errno) return 0;
    *out = v;
    return 1;
}

#define PERR(line, ...) perr(d, line, CG_ERR_PARSE, err, __VA_ARGS__)
static cg_result perr(const desc *d, int line, cg_result code, cg_error *err, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static cg_result perr(const desc *d, int line, cg_result code, cg_error *err, const char *fmt, ...) {
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0) return cg_error_set(err, code, "%.200s: line %d: %s", d->src, line, msg);
    return cg_error_set(err, code, "%.200s: %s", d->src, msg);
}

/* spacing_line set: the three spacings must agree within 1e-6 relative. */
static cg_result check_spacing(const desc *d, cg_error *err) {
    for (int c = 0; c < 3; c++)
        if (!(fabs(d->spacing[c]) > 0))
            return PERR(d->spacing_line, "spacing %.9g of axis %d is not positive", d->spacing[c], c);
    double a = fabs(d->spacing[0]);
    for (int c = 1; c < 3; c++)
        if (fabs(fabs(d->spacing[c]) - a) > 1e-6 * a)
            return perr(d, d->spacing_line, CG_ERR_UNSUPPORTED, err,
                        "spacings %.9g %.9g %.9g differ: a cg volume has one voxel size (resample to "
                        "isotropic voxels first)",
                        fabs(d->spacing[0]), fabs(d->spacing[1]), fabs(d->spacing[2]));
    return CG_OK;
}

/* Directions (three vectors, row a = axis a): diagonal only. */
static cg_result diagonal(desc *d, int line, const double dir[3][3], cg_error *err) {
    for (int a = 0; a < 3; a++) {
        double m = fmax(fabs(dir[a][0]), fmax(fabs(dir[a][1]), fabs(dir[a][2])));
        for (int c = 0; c < 3; c++)
            if (c != a && fabs(dir[a][c]) > 1e-9 * m)
                return perr(d, line, CG_ERR_UNSUPPORTED, err,
                            "axis %d direction (%.6g,%.6g,%.6g) is oblique: only axis-aligned volumes are read "
                            "(resample first)",
                            a, dir[a][0], dir[a][1], dir[a][2]);
        if (!(m > 0)) return PERR(line, "axis %d direction is zero", a);
    }
    return CG_OK;
}

/* ---- the data and the volume ---------------------------------------------------- */

static cg_result make_volume(const desc *d, const uint8_t *data, size_t len, cg_volume *v, cg_error *err) {
    const int size = type_size[d->type];
    const uint64_t nx = d->dims[0], ny = d->dims[1], nz = d->dims[2];
    const uint64_t count = nx * ny * nz;
    const size_t need = (size_t)(count * (uint64_t)size);
    (void)len;
    /* pass 1: finite values and the minimum */
    double lo = INFINITY;
    for (uint64_t s = 0; s < count; s++) {
        double x = decode(data + s * size, d->type, d->big);
        if (!isfinite(x) || fabs(x) > 3.4e38) {
            uint64_t i = s % nx, j = (s / nx) % ny, k = s / (nx * ny);
            return PERR(0, "data byte %llu: sample (%llu,%llu,%llu) is %s", (unsigned long long)(s * size),
                        (unsigned long long)i, (unsigned long long)j, (unsigned long long)k,
                        isfinite(x) ? "beyond float range" : "not finite");
        }
        if (x < lo) lo = x;
    }
    (void)need;
    double voxel = fabs(d->spacing[0]);
    cg_volume_init(v, voxel, (float)lo, CG_VOL_FOG);
    snprintf(v->name, sizeof v->name, "density");
    int flip[3];
    for (int c = 0; c < 3; c++) {
        flip[c] = d->spacing[c] < 0;
        /* a flipped axis starts at the other end */
        v->origin[c] = d->origin[c] + (flip[c] ? d->spacing[c] * (double)(d->dims[c] - 1) : 0.0);
    }
    uint64_t leaves = ((nx + 7) / 8) * ((ny + 7) / 8) * ((nz + 7) / 8);
    if (leaves > UINT32_MAX || cg_volume_reserve(v, (uint32_t)leaves) != CG_OK) {
        cg_volume_free(v);
        return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %llu leaves", d->src,
                            (unsigned long long)leaves);
    }
    for (uint64_t bx = 0; bx < nx; bx += 8)
        for (uint64_t by = 0; by < ny; by += 8)
            for (uint64_t bz = 0; bz < nz; bz += 8) {
                cg_vol_leaf *l = cg_volume_touch_leaf(v, (int32_t)bx, (int32_t)by, (int32_t)bz);
                if (!l) {
                    cg_volume_free(v);
                    return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory making the volume", d->src);
                }
                for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
                    uint64_t i = bx + (o >> 6), j = by + ((o >> 3) & 7), k = bz + (o & 7);
                    if (i >= nx || j >= ny || k >= nz) continue;
                    uint64_t x = flip[0] ? nx - 1 - i : i, y = flip[1] ? ny - 1 - j : j,
                             z = flip[2] ? nz - 1 - k : k;
                    l->v[o] = (float)decode(data + ((z * ny + y) * nx + x) * size, d->type, d->big);
                    cg_vol_leaf_set_active(l, o, 1);
                }
            }
    return CG_OK;
}

/* The directory of path joined with name (name itself when absolute). */
static void join_dir(const char *path, const char *name, char *out, size_t cap) {
    const char *slash = strrchr(path, '/');
    if (name[0] == '/' || !slash) snprintf(out, cap, "%s", name);
    else snprintf(out, cap, "%.*s/%s", (int)(slash - path), path, name);
}

#ifdef CG_HAVE_ZLIB
static cg_result inflate_all(const desc *d, const uint8_t *in, size_t n, uint8_t *out, size_t need, cg_error *err) {
    z_stream z;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, 15 + 32) != Z_OK) return cg_error_set(err, CG_ERR_NOMEM, "%.200s: zlib init failed", d->src);
    size_t done = 0, used = 0;
    int rc = Z_OK;
    while (done < need) {
        z.next_in = (Bytef *)(in + used);
        size_t ai = n - used > (1u << 30) ? (1u << 30) : n - used;
        z.avail_in = (uInt)ai;
        z.next_out = out + done;
        size_t ao = need - done > (1u << 30) ? (1u << 30) : need - done;
        z.avail_out = (uInt)ao;
        rc = inflate(&z, Z_NO_FLUSH);
        used += ai - z.avail_in;
        done += ao - z.avail_out;
        if (rc == Z_STREAM_END) break;
        if (rc != Z_OK) break;
        if (ai == z.avail_in && ao == z.avail_out) break; /* no progress: input ends */
    }
    if (done == need && rc != Z_STREAM_END) { /* the end of the stream (and its checksum) must follow */
        uint8_t extra;
        z.next_out = &extra;
        z.avail_out = 1;
        size_t before = z.avail_in;
        rc = inflate(&z, Z_FINISH);
        used += before - z.avail_in;
        if (rc == Z_OK || (rc == Z_BUF_ERROR && z.avail_out == 0)) {
            inflateEnd(&z);
            return PERR(0, "compressed data: hold more than the %zu bytes the sizes need", need);
        }
        if (rc != Z_STREAM_END) {
            inflateEnd(&z);
            return PERR(0, "compressed data: byte %zu: %s", used,
                        rc == Z_BUF_ERROR ? "the stream ends before its end (truncated)" : "damaged zlib/gzip stream");
        }
    }
    inflateEnd(&z);
    if (done < need) {
        if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR)
            return PERR(0, "compressed data: byte %zu: %s", used, z.msg ? z.msg : "damaged zlib/gzip stream");
        return PERR(0, "compressed data ends after %zu of the %zu bytes the sizes need", done, need);
    }
    return CG_OK;
}
#endif

/* Locate the data (attached or the data file), check its size, decompress,
 * make the volume. */
static cg_result finish(const desc *d, const uint8_t *buf, size_t n, const char *path, cg_volume *v,
                        cg_error *err) {
    cg_result r;
    if (d->type < 0) return PERR(0, "no element type in the header");
    if (!d->have_dims) return PERR(0, "no sizes in the header");
    if ((r = check_spacing(d, err)) != CG_OK) return r;
    double dcount = (double)d->dims[0] * (double)d->dims[1] * (double)d->dims[2];
    int size = type_size[d->type];
    if (dcount > (double)(1ull << 31))
        return perr(d, 0, CG_ERR_UNSUPPORTED, err,
                    "%llu x %llu x %llu = %.0f voxels: more than 2^31 (as a volume about %.1f GiB)",
                    (unsigned long long)d->dims[0], (unsigned long long)d->dims[1], (unsigned long long)d->dims[2],
                    dcount, dcount * (sizeof(cg_vol_leaf) / 512.0) / (1 << 30));
    uint64_t count = d->dims[0] * d->dims[1] * d->dims[2];
    size_t need = (size_t)count * (size_t)size;
    if (d->gzip && !cg_scalar_have_zlib())
        return perr(d, 0, CG_ERR_UNSUPPORTED, err, "compressed data needs zlib, not built in (write it raw)");
    const uint8_t *data;
    size_t len;
    uint8_t *file = NULL;
    size_t fsize = 0;
    int mapped = 0;
    const char *dsrc = d->src;
    char full[1200];
    if (d->file[0]) {
        if (!path)
            return PERR(d->file_line, "the data are in '%.300s', beside the header: read the header as a file",
                        d->file);
        join_dir(path, d->file, full, sizeof full);
        if ((r = cg_file_load(full, &file, &fsize, &mapped, err)) != CG_OK) {
            char msg[sizeof err->msg];
            snprintf(msg, sizeof msg, "%s", err->msg);
            return perr(d, d->file_line, r, err, "data file: %.300s", msg);
        }
        data = file, len = fsize;
        dsrc = full;
    } else {
        if (!d->have_data_off) return PERR(0, "the header ends without data");
        data = buf + d->data_off, len = n - d->data_off;
    }
    size_t base = d->file[0] ? 0 : d->data_off; /* byte offsets in messages are of the file holding the data */
    /* line skip, then byte skip */
    for (long long s = 0; s < d->line_skip; s++) {
        const uint8_t *e = memchr(data, '\n', len);
        if (!e) {
            r = cg_error_set(err, CG_ERR_PARSE, "%.300s: the data end within the %lld lines to skip", dsrc,
                             d->line_skip);
            goto out;
        }
        base += (size_t)(e + 1 - data);
        len -= (size_t)(e + 1 - data);
        data = e + 1;
    }
    if (d->byte_skip == -1) {
        if (d->gzip) {
            r = cg_error_set(err, CG_ERR_PARSE, "%.200s: byte skip -1 with compressed data", d->src);
            goto out;
        }
        if (len >= need) base += len - need, data += len - need, len = need;
    } else if (d->byte_skip > 0) {
        if ((unsigned long long)d->byte_skip > len) {
            r = cg_error_set(err, CG_ERR_PARSE, "%.300s: byte %zu: the data end within the %lld bytes to skip",
                             dsrc, base + len, d->byte_skip);
            goto out;
        }
        base += (size_t)d->byte_skip, data += d->byte_skip, len -= (size_t)d->byte_skip;
    }
    if (d->gzip) {
#ifdef CG_HAVE_ZLIB
        /* deflate expands at most 1032:1: a bound before the allocation */
        if ((double)need > (double)len * 1032.0 + 1024) {
            r = cg_error_set(err, CG_ERR_PARSE,
                             "%.300s: byte %zu: %zu compressed bytes cannot hold the %zu bytes of %llu x %llu x %llu %s",
                             dsrc, base, len, need, (unsigned long long)d->dims[0], (unsigned long long)d->dims[1],
                             (unsigned long long)d->dims[2], type_name[d->type]);
            goto out;
        }
        uint8_t *raw = malloc(need ? need : 1);
        if (!raw) {
            r = cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %zu bytes of data", d->src, need);
            goto out;
        }
        desc dd = *d;
        dd.src = dsrc;
        if ((r = inflate_all(&dd, data, len, raw, need, err)) == CG_OK) r = make_volume(d, raw, need, v, err);
        free(raw);
#endif
    } else if (len < need) {
        r = cg_error_set(err, CG_ERR_PARSE,
                         "%.300s: byte %zu: the data end after %zu of the %zu bytes of %llu x %llu x %llu %s", dsrc,
                         base + len, len, need, (unsigned long long)d->dims[0], (unsigned long long)d->dims[1],
                         (unsigned long long)d->dims[2], type_name[d->type]);
    } else {
        r = make_volume(d, data, len, v, err);
    }
out:
    if (file) cg_file_release(file, fsize, mapped);
    return r;
}

/* ---- NRRD ---------------------------------------------------------------------- */

int cg_scalar_sniff(const uint8_t *buf, size_t n) {
    if (n >= 8 && !memcmp(buf, "NRRD000", 7) && isdigit(buf[7])) return CG_VOLFMT_NRRD;
    static const char *const keys[] = {"ObjectType", "ObjectSubType", "NDims", "Comment", "DimSize"};
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
        size_t l = strlen(keys[k]);
        if (n <= l || memcmp(buf, keys[k], l)) continue;
        size_t p = l;
        while (p < n && (buf[p] == ' ' || buf[p] == '\t')) p++;
        if (p < n && buf[p] == '=') return CG_VOLFMT_META;
    }
    return CG_VOLFMT_NONE;
}

cg_result cg_nrrd_read(const uint8_t *buf, size_t n, const char *src, const char *path, cg_volume *v,
                       cg_error *err) {
    desc dd, *d = &dd;
    if (!src) src = path ? path : "<memory>";
    desc_init(d, src);
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_FOG);
    if (!(n >= 8 && !memcmp(buf, "NRRD000", 7) && isdigit(buf[7])))
        return PERR(1, "not a NRRD file (no NRRD000x magic)");
    size_t pos = 0;
    const char *line;
    size_t len;
    int ended, lno = 0, dimension = 0, dim_line = 0;
    int space_dim = 0;
    cg_result r;
    next_line(buf, n, &pos, &line, &len, &ended); /* the magic */
    lno = 1;
    while (next_line(buf, n, &pos, &line, &len, &ended)) {
        lno++;
        if (len == 0) {
            if (!ended) break;
            d->data_off = pos;
            d->have_data_off = 1;
            break;
        }
        if (len >= 1000) return PERR(lno, "header line longer than 1000 bytes");
        char s[1024];
        memcpy(s, line, len);
        s[len] = 0;
        if (memchr(s, 0, len)) return PERR(lno, "NUL byte in the header");
        if (s[0] == '#') continue;
        char *colon = strstr(s, ": ");
        char *kv = strstr(s, ":=");
        if (kv && (!colon || kv < colon)) continue; /* key/value pair */
        if (!colon) return PERR(lno, "'%.60s' is neither a field (name: value) nor a comment", s);
        *colon = 0;
        char *key = s, *val = colon + 2;
        trim(key);
        trim(val);
        if (!strcmp(key, "type")) {
            d->type = -1;
            for (size_t t = 0; t < sizeof nrrd_types / sizeof *nrrd_types; t++)
                if (!strcmp(val, nrrd_types[t].name)) d->type = nrrd_types[t].type;
            if (d->type < 0) return PERR(lno, "unknown type '%.60s'", val);
            d->type_line = lno;
        } else if (!strcmp(key, "dimension")) {
            long long dim;
            if (!parse_int(val, &dim)) return PERR(lno, "bad dimension '%.60s'", val);
            if (dim != 3)
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "dimension %lld: only 3-dimensional volumes are read",
                            dim);
            dimension = 3, dim_line = lno;
        } else if (!strcmp(key, "sizes")) {
            int k = parse_sizes(val, d->dims, 3);
            if (k != 3) return PERR(lno, "sizes '%.60s' are not 3 sizes of 1 to 2^31", val);
            d->have_dims = 1;
        } else if (!strcmp(key, "endian")) {
            if (!strcmp(val, "little")) d->big = 0;
            else if (!strcmp(val, "big")) d->big = 1;
            else return PERR(lno, "endian '%.60s' (little or big)", val);
            d->have_endian = 1;
        } else if (!strcmp(key, "encoding")) {
            if (!strcmp(val, "raw")) d->gzip = 0;
            else if (!strcmp(val, "gzip") || !strcmp(val, "gz")) d->gzip = 1;
            else return perr(d, lno, CG_ERR_UNSUPPORTED, err, "encoding '%.60s' is not read (raw or gzip)", val);
        } else if (!strcmp(key, "spacings")) {
            if (!parse_numbers(val, d->spacing, 3, 0)) return PERR(lno, "spacings '%.80s' are not 3 numbers", val);
            d->spacing_line = lno;
        } else if (!strcmp(key, "space directions")) {
            double dir[3][3];
            char *p = val;
            for (int a = 0; a < 3; a++) {
                while (*p == ' ') p++;
                char *e = strchr(p, ')');
                if (*p != '(' || !e) return PERR(lno, "space directions '%.80s' are not 3 vectors (x,y,z)", val);
                char vec[256];
                snprintf(vec, sizeof vec, "%.*s", (int)(e + 1 - p), p);
                if (!parse_numbers(vec, dir[a], 3, 1))
                    return PERR(lno, "space directions '%.80s' are not 3 vectors (x,y,z)", val);
                p = e + 1;
            }
            while (*p == ' ') p++;
            if (*p) return PERR(lno, "space directions '%.80s' are not 3 vectors (x,y,z)", val);
            if ((r = diagonal(d, lno, (const double(*)[3])dir, err)) != CG_OK) return r;
            for (int a = 0; a < 3; a++) d->spacing[a] = dir[a][a];
            d->spacing_line = lno;
        } else if (!strcmp(key, "space origin")) {
            if (!parse_numbers(val, d->origin, 3, 1)) return PERR(lno, "space origin '%.80s' is not (x,y,z)", val);
        } else if (!strcmp(key, "space dimension")) {
            long long sd;
            if (!parse_int(val, &sd) || sd != 3)
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "space dimension '%.60s': only 3 is read", val);
            space_dim = 3;
        } else if (!strcmp(key, "space")) {
            static const char *const spaces[] = {"right-anterior-superior", "RAS", "left-anterior-superior", "LAS",
                                                 "left-posterior-superior", "LPS", "scanner-xyz", "3D-right-handed",
                                                 "3D-left-handed"};
            int ok = 0;
            for (size_t q = 0; q < sizeof spaces / sizeof *spaces; q++) ok |= !strcmp(val, spaces[q]);
            if (!ok) return perr(d, lno, CG_ERR_UNSUPPORTED, err, "space '%.60s' is not a 3D space", val);
            space_dim = 3;
        } else if (!strcmp(key, "data file") || !strcmp(key, "datafile")) {
            if (!strncmp(val, "LIST", 4) || strchr(val, '%') || strchr(val, ' '))
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "data file '%.60s': only one data file is read", val);
            if (!val[0]) return PERR(lno, "empty data file name");
            snprintf(d->file, sizeof d->file, "%s", val);
            d->file_line = lno;
        } else if (!strcmp(key, "byte skip") || !strcmp(key, "byteskip")) {
            if (!parse_int(val, &d->byte_skip) || d->byte_skip < -1) return PERR(lno, "bad byte skip '%.60s'", val);
        } else if (!strcmp(key, "line skip") || !strcmp(key, "lineskip")) {
            if (!parse_int(val, &d->line_skip) || d->line_skip < 0) return PERR(lno, "bad line skip '%.60s'", val);
        }
        /* other fields (kinds, centers, units, content, ...) do not change the samples */
    }
    (void)space_dim;
    if (!dimension) return PERR(lno, "no dimension field before the end of the header");
    (void)dim_line;
    if (d->type >= 0 && type_size[d->type] > 1 && !d->have_endian)
        return PERR(d->type_line, "no endian field for %s samples", type_name[d->type]);
    if (!d->file[0] && !d->have_data_off)
        return PERR(lno, "the header ends without the blank line before the data (nor names a data file)");
    r = finish(d, buf, n, path, v, err);
    if (r != CG_OK) cg_volume_free(v), cg_volume_init(v, 1.0, 0.0f, CG_VOL_FOG);
    return r;
}

/* ---- MetaImage ------------------------------------------------------------------ */

static int meta_bool(const char *s, int *out) {
    if (!strcasecmp(s, "true") || !strcmp(s, "1")) return *out = 1, 1;
    if (!strcasecmp(s, "false") || !strcmp(s, "0")) return *out = 0, 1;
    return 0;
}

cg_result cg_metaimage_read(const uint8_t *buf, size_t n, const char *src, const char *path, cg_volume *v,
                            cg_error *err) {
    desc dd, *d = &dd;
    if (!src) src = path ? path : "<memory>";
    desc_init(d, src);
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_FOG);
    size_t pos = 0;
    const char *line;
    size_t len;
    int ended, lno = 0, ndims = 0, image = 0, have_file = 0, binary = 1;
    cg_result r;
    while (next_line(buf, n, &pos, &line, &len, &ended)) {
        lno++;
        if (len >= 1000) return PERR(lno, "header line longer than 1000 bytes");
        char s[1024];
        memcpy(s, line, len);
        s[len] = 0;
        if (memchr(s, 0, len)) return PERR(lno, "NUL byte in the header");
        char *eq = strchr(s, '=');
        if (!eq) {
            trim(s);
            if (!s[0]) continue;
            return PERR(lno, "'%.60s' is not 'Key = Value'", s);
        }
        *eq = 0;
        char *key = s, *val = eq + 1;
        trim(key);
        trim(val);
        if (!strcasecmp(key, "ObjectType")) {
            if (strcasecmp(val, "Image"))
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "ObjectType '%.60s': only Image is read", val);
            image = 1;
        } else if (!strcasecmp(key, "NDims")) {
            long long k;
            if (!parse_int(val, &k)) return PERR(lno, "bad NDims '%.60s'", val);
            if (k != 3)
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "NDims %lld: only 3-dimensional volumes are read", k);
            ndims = 3;
        } else if (!strcasecmp(key, "DimSize")) {
            if (parse_sizes(val, d->dims, 3) != 3) return PERR(lno, "DimSize '%.60s' is not 3 sizes of 1 to 2^31", val);
            d->have_dims = 1;
        } else if (!strcasecmp(key, "ElementType")) {
            d->type = -1;
            for (size_t t = 0; t < sizeof meta_types / sizeof *meta_types; t++)
                if (!strcasecmp(val, meta_types[t].name)) d->type = meta_types[t].type;
            if (d->type < 0) return PERR(lno, "unknown ElementType '%.60s'", val);
        } else if (!strcasecmp(key, "ElementSpacing")) {
            double sp[3];
            if (!parse_numbers(val, sp, 3, 0)) return PERR(lno, "ElementSpacing '%.80s' is not 3 numbers", val);
            for (int c = 0; c < 3; c++) d->spacing[c] = (d->spacing[c] < 0 ? -1 : 1) * sp[c];
            d->spacing_line = lno;
        } else if (!strcasecmp(key, "Offset") || !strcasecmp(key, "Origin") || !strcasecmp(key, "Position")) {
            if (!parse_numbers(val, d->origin, 3, 0)) return PERR(lno, "%s '%.80s' is not 3 numbers", key, val);
        } else if (!strcasecmp(key, "TransformMatrix") || !strcasecmp(key, "Rotation") ||
                   !strcasecmp(key, "Orientation")) {
            double m[9], dir[3][3];
            if (!parse_numbers(val, m, 9, 0)) return PERR(lno, "%s '%.80s' is not 9 numbers", key, val);
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++) dir[a][c] = m[3 * a + c];
            if ((r = diagonal(d, lno, (const double(*)[3])dir, err)) != CG_OK) return r;
            for (int a = 0; a < 3; a++) d->spacing[a] = fabs(d->spacing[a]) * (dir[a][a] < 0 ? -1 : 1);
        } else if (!strcasecmp(key, "BinaryData")) {
            if (!meta_bool(val, &binary)) return PERR(lno, "BinaryData '%.60s' (True or False)", val);
            if (!binary) return perr(d, lno, CG_ERR_UNSUPPORTED, err, "text data (BinaryData = False) is not read");
        } else if (!strcasecmp(key, "BinaryDataByteOrderMSB") || !strcasecmp(key, "ElementByteOrderMSB")) {
            if (!meta_bool(val, &d->big)) return PERR(lno, "%s '%.60s' (True or False)", key, val);
            d->have_endian = 1;
        } else if (!strcasecmp(key, "CompressedData")) {
            if (!meta_bool(val, &d->gzip)) return PERR(lno, "CompressedData '%.60s' (True or False)", val);
        } else if (!strcasecmp(key, "ElementNumberOfChannels")) {
            long long k;
            if (!parse_int(val, &k) || k != 1)
                return perr(d, lno, CG_ERR_UNSUPPORTED, err, "ElementNumberOfChannels '%.60s': only 1 is read", val);
        } else if (!strcasecmp(key, "HeaderSize")) {
            if (!parse_int(val, &d->byte_skip) || d->byte_skip < -1) return PERR(lno, "bad HeaderSize '%.60s'", val);
        } else if (!strcasecmp(key, "ElementDataFile")) {
            have_file = 1;
            if (!strcasecmp(val, "LOCAL")) {
                if (!ended) return PERR(lno, "the header ends without the data");
                d->data_off = pos;
                d->have_data_off = 1;
            } else {
                if (!val[0]) return PERR(lno, "empty ElementDataFile");
                if (!strncasecmp(val, "LIST", 4) || strchr(val, '%') || strchr(val, ' '))
                    return perr(d, lno, CG_ERR_UNSUPPORTED, err, "ElementDataFile '%.60s': only one data file is read",
                                val);
                snprintf(d->file, sizeof d->file, "%s", val);
                d->file_line = lno;
            }
            break; /* the last field: the data follow */
        }
        /* other keys (ElementSize, AnatomicalOrientation, CenterOfRotation, ...) do not change the samples */
    }
    if (!have_file) return PERR(lno, "the header ends without ElementDataFile");
    if (!image) return PERR(lno, "no 'ObjectType = Image' in the header");
    if (!ndims) return PERR(lno, "no NDims in the header");
    if (!d->have_dims) return PERR(lno, "no DimSize in the header");
    if (d->type < 0) return PERR(lno, "no ElementType in the header");
    r = finish(d, buf, n, path, v, err);
    if (r != CG_OK) cg_volume_free(v), cg_volume_init(v, 1.0, 0.0f, CG_VOL_FOG);
    return r;
}
