/* cg_json.c - strict recursive-descent JSON parser (see cg_json.h).
 *
 * Children of a container are parsed onto a scratch stack; when the
 * container closes they are moved, contiguous, to the end of the value
 * array (their own children were moved there when they closed), so the
 * DOM needs no per-node allocation.
 */
#include "cg_json.h"
#include "io_internal.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef struct jparser {
    const uint8_t *buf, *p, *end;
    const char *src;
    size_t base;
    cg_error *err;
    cg_json_value *v, *stack; /* final values; scratch of open containers' children */
    size_t nv, cv, ns, cs;
    char *str;
    size_t nstr, cstr;
} jparser;

static cg_result jfail(jparser *P, const uint8_t *at, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static cg_result jfail(jparser *P, const uint8_t *at, const char *fmt, ...) {
    char what[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return cg_error_set(P->err, CG_ERR_PARSE, "%s: byte %zu: JSON: %s", P->src, P->base + (size_t)(at - P->buf),
                        what);
}

static int grow(void **a, size_t *cap, size_t need, size_t elem) {
    if (need <= *cap) return 1;
    size_t c = *cap ? *cap : 64;
    while (c < need) c *= 2;
    void *g = realloc(*a, c * elem);
    if (!g) return 0;
    *a = g;
    *cap = c;
    return 1;
}

static cg_result push(jparser *P, const cg_json_value *val) {
    if (P->ns >= UINT32_MAX - 1 || !grow((void **)&P->stack, &P->cs, P->ns + 1, sizeof *P->stack))
        return cg_error_set(P->err, CG_ERR_NOMEM, "%s: out of memory parsing JSON", P->src);
    P->stack[P->ns++] = *val;
    return CG_OK;
}

static void skip_ws(jparser *P) {
    while (P->p < P->end && (*P->p == ' ' || *P->p == '\t' || *P->p == '\n' || *P->p == '\r')) P->p++;
}

static int str_put(jparser *P, const char *s, size_t k) {
    if (!k) return 1;
    if (!grow((void **)&P->str, &P->cstr, P->nstr + k, 1)) return 0;
    memcpy(P->str + P->nstr, s, k);
    P->nstr += k;
    return 1;
}

static int hex4(const uint8_t *p, const uint8_t *end, uint32_t *out) {
    uint32_t v = 0;
    if (end - p < 4) return 0;
    for (int i = 0; i < 4; i++) {
        int c = p[i], d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
                        : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0) return 0;
        v = v * 16 + (uint32_t)d;
    }
    *out = v;
    return 1;
}

/* Length of the valid UTF-8 sequence at p (1..4), or 0. */
static int utf8_len(const uint8_t *p, const uint8_t *end) {
    uint8_t c = p[0];
    int k;
    uint32_t cp;
    if (c < 0x80) return 1;
    if (c >= 0xc2 && c <= 0xdf) k = 2, cp = c & 0x1f;
    else if (c >= 0xe0 && c <= 0xef) k = 3, cp = c & 0x0f;
    else if (c >= 0xf0 && c <= 0xf4) k = 4, cp = c & 0x07;
    else return 0;
    if (end - p < k) return 0;
    for (int i = 1; i < k; i++) {
        if ((p[i] & 0xc0) != 0x80) return 0;
        cp = cp << 6 | (p[i] & 0x3f);
    }
    if ((k == 3 && cp < 0x800) || (k == 4 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
    return k;
}

/* String at P->p (the opening quote); appends the decoded text and a NUL
 * to the string table and returns its offset in *off. */
static cg_result parse_string(jparser *P, uint32_t *off, uint32_t *len) {
    const uint8_t *start = P->p++;
    size_t o = P->nstr;
    if (o >= UINT32_MAX) return jfail(P, start, "document too large");
    for (;;) {
        const uint8_t *run = P->p;
        while (P->p < P->end && *P->p != '"' && *P->p != '\\' && *P->p >= 0x20 && *P->p < 0x80) P->p++;
        if (!str_put(P, (const char *)run, (size_t)(P->p - run))) goto oom;
        if (P->p >= P->end) return jfail(P, start, "unterminated string");
        uint8_t c = *P->p;
        if (c == '"') break;
        if (c < 0x20) return jfail(P, P->p, "control character 0x%02x in a string (must be escaped)", c);
        if (c >= 0x80) {
            int k = utf8_len(P->p, P->end);
            if (!k) return jfail(P, P->p, "invalid UTF-8 in a string");
            if (!str_put(P, (const char *)P->p, (size_t)k)) goto oom;
            P->p += k;
            continue;
        }
        /* backslash */
        const uint8_t *esc = P->p++;
        if (P->p >= P->end) return jfail(P, start, "unterminated string");
        char ch;
        switch (*P->p++) {
        case '"': ch = '"'; break;
        case '\\': ch = '\\'; break;
        case '/': ch = '/'; break;
        case 'b': ch = '\b'; break;
        case 'f': ch = '\f'; break;
        case 'n': ch = '\n'; break;
        case 'r': ch = '\r'; break;
        case 't': ch = '\t'; break;
        case 'u': {
            uint32_t cp, lo;
            if (!hex4(P->p, P->end, &cp)) return jfail(P, esc, "bad \\u escape");
            P->p += 4;
            if (cp >= 0xdc00 && cp <= 0xdfff) return jfail(P, esc, "unpaired surrogate \\u%04x", cp);
            if (cp >= 0xd800 && cp <= 0xdbff) {
                if (P->end - P->p < 6 || P->p[0] != '\\' || P->p[1] != 'u' || !hex4(P->p + 2, P->end, &lo) ||
                    lo < 0xdc00 || lo > 0xdfff)
                    return jfail(P, esc, "unpaired surrogate \\u%04x", cp);
                P->p += 6;
                cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
            }
            char u[4];
            size_t k;
            if (cp < 0x80) u[0] = (char)cp, k = 1;
            else if (cp < 0x800) u[0] = (char)(0xc0 | cp >> 6), u[1] = (char)(0x80 | (cp & 0x3f)), k = 2;
            else if (cp < 0x10000)
                u[0] = (char)(0xe0 | cp >> 12), u[1] = (char)(0x80 | ((cp >> 6) & 0x3f)),
                u[2] = (char)(0x80 | (cp & 0x3f)), k = 3;
            else
                u[0] = (char)(0xf0 | cp >> 18), u[1] = (char)(0x80 | ((cp >> 12) & 0x3f)),
                u[2] = (char)(0x80 | ((cp >> 6) & 0x3f)), u[3] = (char)(0x80 | (cp & 0x3f)), k = 4;
            if (!str_put(P, u, k)) goto oom;
            continue;
        }
        default: return jfail(P, esc, "invalid escape '\\%c'", esc[1] >= 0x20 && esc[1] < 0x7f ? esc[1] : '?');
        }
        if (!str_put(P, &ch, 1)) goto oom;
    }
    P->p++; /* closing quote */
    if (P->nstr - o >= UINT32_MAX || !str_put(P, "", 1)) goto oom;
    *off = (uint32_t)o;
    *len = (uint32_t)(P->nstr - o - 1);
    return CG_OK;
oom:
    return cg_error_set(P->err, CG_ERR_NOMEM, "%s: out of memory parsing JSON", P->src);
}

/* Number in the RFC grammar: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)? */
static cg_result parse_number(jparser *P, double *out) {
    const uint8_t *s = P->p, *p = s, *e = P->end;
    if (p < e && *p == '-') p++;
    if (p >= e || (unsigned)(*p - '0') > 9) return jfail(P, s, "invalid number");
    if (*p == '0') {
        p++;
        if (p < e && (unsigned)(*p - '0') <= 9) return jfail(P, s, "number with a leading zero");
    } else {
        while (p < e && (unsigned)(*p - '0') <= 9) p++;
    }
    if (p < e && *p == '.') {
        p++;
        if (p >= e || (unsigned)(*p - '0') > 9) return jfail(P, s, "invalid number (no digit after '.')");
        while (p < e && (unsigned)(*p - '0') <= 9) p++;
    }
    if (p < e && (*p == 'e' || *p == 'E')) {
        p++;
        if (p < e && (*p == '+' || *p == '-')) p++;
        if (p >= e || (unsigned)(*p - '0') > 9) return jfail(P, s, "invalid number (bad exponent)");
        while (p < e && (unsigned)(*p - '0') <= 9) p++;
    }
    const uint8_t *q = s;
    if (!cg_parse_f64(&q, p, out) || q != p) return jfail(P, s, "invalid number");
    if (isinf(*out)) return jfail(P, s, "number out of range");
    P->p = p;
    return CG_OK;
}

static cg_result parse_value(jparser *P, cg_json_value *val, int depth);

/* Array or object at P->p; children go through the scratch stack. */
static cg_result parse_container(jparser *P, cg_json_value *val, int depth) {
    const uint8_t *open = P->p;
    int obj = *P->p == '{';
    uint8_t close = obj ? '}' : ']';
    if (depth >= CG_JSON_MAX_DEPTH) return jfail(P, open, "nesting deeper than %d", CG_JSON_MAX_DEPTH);
    P->p++;
    size_t mark = P->ns;
    skip_ws(P);
    if (P->p < P->end && *P->p == close) {
        P->p++;
    } else {
        for (;;) {
            cg_json_value child;
            uint32_t key = UINT32_MAX, klen;
            cg_result r;
            skip_ws(P);
            if (obj) {
                if (P->p >= P->end || *P->p != '"') return jfail(P, P->p, "expected a string key");
                if ((r = parse_string(P, &key, &klen)) != CG_OK) return r;
                skip_ws(P);
                if (P->p >= P->end || *P->p != ':') return jfail(P, P->p, "expected ':' after a key");
                P->p++;
                skip_ws(P);
            }
            if ((r = parse_value(P, &child, depth + 1)) != CG_OK) return r;
            child.key = key;
            if ((r = push(P, &child)) != CG_OK) return r;
            skip_ws(P);
            if (P->p < P->end && *P->p == ',') {
                P->p++;
                skip_ws(P);
                if (P->p < P->end && *P->p == close) return jfail(P, P->p, "trailing comma");
                continue;
            }
            if (P->p < P->end && *P->p == close) {
                P->p++;
                break;
            }
            if (P->p >= P->end) return jfail(P, open, "unterminated %s", obj ? "object" : "array");
            return jfail(P, P->p, "expected ',' or '%c'", close);
        }
    }
    size_t k = P->ns - mark;
    if (P->nv + k >= UINT32_MAX || !grow((void **)&P->v, &P->cv, P->nv + k + 1, sizeof *P->v))
        return cg_error_set(P->err, CG_ERR_NOMEM, "%s: out of memory parsing JSON", P->src);
    if (k) memcpy(P->v + P->nv, P->stack + mark, k * sizeof *P->v);
    val->type = obj ? CG_JSON_OBJECT : CG_JSON_ARRAY;
    val->first = (uint32_t)P->nv;
    val->len = (uint32_t)k;
    P->nv += k;
    P->ns = mark;
    return CG_OK;
}

static cg_result parse_value(jparser *P, cg_json_value *val, int depth) {
    memset(val, 0, sizeof *val);
    val->key = UINT32_MAX;
    if (P->p >= P->end) return jfail(P, P->p, "unexpected end of input");
    const uint8_t *s = P->p;
    size_t left = (size_t)(P->end - s);
    switch (*s) {
    case '{':
    case '[': return parse_container(P, val, depth);
    case '"': val->type = CG_JSON_STRING; return parse_string(P, &val->first, &val->len);
    case 't':
        if (left >= 4 && !memcmp(s, "true", 4)) { val->type = CG_JSON_TRUE; P->p += 4; return CG_OK; }
        break;
    case 'f':
        if (left >= 5 && !memcmp(s, "false", 5)) { val->type = CG_JSON_FALSE; P->p += 5; return CG_OK; }
        break;
    case 'n':
        if (left >= 4 && !memcmp(s, "null", 4)) { val->type = CG_JSON_NULL; P->p += 4; return CG_OK; }
        break;
    default:
        if (*s == '-' || (unsigned)(*s - '0') <= 9) {
            val->type = CG_JSON_NUMBER;
            return parse_number(P, &val->num);
        }
    }
    if (*s >= 0x20 && *s < 0x7f) return jfail(P, s, "unexpected character '%c'", *s);
    return jfail(P, s, "unexpected byte 0x%02x", *s);
}

cg_result cg_json_parse(const uint8_t *buf, size_t n, const char *src, size_t base, cg_json_doc *doc,
                        cg_error *err) {
    jparser P = {.buf = buf, .p = buf, .end = buf + n, .src = src, .base = base, .err = err};
    cg_json_value root;
    memset(doc, 0, sizeof *doc);
    if (n >= 3 && buf[0] == 0xef && buf[1] == 0xbb && buf[2] == 0xbf)
        return jfail(&P, buf, "byte order mark (not allowed)");
    skip_ws(&P);
    cg_result r = parse_value(&P, &root, 0);
    if (r == CG_OK) {
        skip_ws(&P);
        if (P.p != P.end) r = jfail(&P, P.p, "trailing characters after the document");
    }
    if (r == CG_OK && !grow((void **)&P.v, &P.cv, P.nv + 1, sizeof *P.v))
        r = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory parsing JSON", src);
    free(P.stack);
    if (r != CG_OK) {
        free(P.v);
        free(P.str);
        return r;
    }
    P.v[P.nv++] = root;
    doc->v = P.v;
    doc->nv = (uint32_t)P.nv;
    doc->strings = P.str;
    doc->nstrings = P.nstr;
    return CG_OK;
}

void cg_json_free(cg_json_doc *doc) {
    free(doc->v);
    free(doc->strings);
    memset(doc, 0, sizeof *doc);
}

const cg_json_value *cg_json_get(const cg_json_doc *d, const cg_json_value *obj, const char *key) {
    if (!obj || obj->type != CG_JSON_OBJECT) return NULL;
    for (uint32_t i = 0; i < obj->len; i++) {
        const cg_json_value *m = &d->v[obj->first + i];
        if (!strcmp(d->strings + m->key, key)) return m;
    }
    return NULL;
}

const cg_json_value *cg_json_at(const cg_json_doc *d, const cg_json_value *arr, uint32_t i) {
    if (!arr || (arr->type != CG_JSON_ARRAY && arr->type != CG_JSON_OBJECT) || i >= arr->len) return NULL;
    return &d->v[arr->first + i];
}

const char *cg_json_str(const cg_json_doc *d, const cg_json_value *v) {
    return v && v->type == CG_JSON_STRING ? d->strings + v->first : NULL;
}

const char *cg_json_key(const cg_json_doc *d, const cg_json_value *v) {
    return v && v->key != UINT32_MAX ? d->strings + v->key : NULL;
}
