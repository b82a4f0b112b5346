/* sdf_parse.c - cg_sdf_parse: recursive descent over the grammar in
 * cg_sdf.h, building through the public builders; every error names its
 * line and column. */
#include "cg_sdf.h"
#include "sdf_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_ARGS 8

typedef struct parser {
    const char *t;
    size_t i;
    cg_sdf *s;
    cg_error *err;
    int depth;
    int failed;
    cg_result code; /* of the failure */
} parser;

typedef struct arg {
    int is_num;
    double v;
    int32_t node;
    size_t at;
} arg;

/* One entry per function: sig has 'n' for a number, 's' for a shape. */
typedef struct func {
    const char *name;
    int kind; /* cg_sdf_kind or SDF_ARGS_* */
    const char *sig;
} func;

static const func FUNCS[] = {
    {"sphere", CG_SDF_SPHERE, "n"},
    {"box", CG_SDF_BOX, "nnn"},
    {"roundbox", CG_SDF_ROUNDBOX, "nnnn"},
    {"torus", CG_SDF_TORUS, "nn"},
    {"capsule", CG_SDF_CAPSULE, "nnnnnnn"},
    {"cylinder", CG_SDF_CYLINDER, "nn"},
    {"cone", CG_SDF_CONE, "nn"},
    {"plane", CG_SDF_PLANE, "nnnn"},
    {"ellipsoid", CG_SDF_ELLIPSOID, "nnn"},
    {"union", CG_SDF_UNION, "ss"},
    {"intersection", CG_SDF_INTERSECTION, "ss"},
    {"difference", CG_SDF_DIFFERENCE, "ss"},
    {"xor", CG_SDF_XOR, "ss"},
    {"smooth_union", CG_SDF_SMOOTH_UNION, "ssn"},
    {"smooth_intersection", CG_SDF_SMOOTH_INTERSECTION, "ssn"},
    {"smooth_difference", CG_SDF_SMOOTH_DIFFERENCE, "ssn"},
    {"complement", CG_SDF_COMPLEMENT, "s"},
    {"offset", CG_SDF_OFFSET, "ns"},
    {"shell", CG_SDF_SHELL, "ns"},
    {"translate", SDF_ARGS_TRANSLATE, "nnns"},
    {"scale", SDF_ARGS_SCALE, "ns"},
    {"rotate", SDF_ARGS_ROTATE, "nnnns"},
};

static int32_t perr(parser *ps, size_t at, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int32_t perr(parser *ps, size_t at, const char *fmt, ...) {
    if (ps->failed) return -1;
    ps->failed = 1;
    ps->code = CG_ERR_PARSE;
    int line = 1;
    size_t bol = 0;
    for (size_t k = 0; k < at && ps->t[k]; k++)
        if (ps->t[k] == '\n') line++, bol = k + 1;
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    cg_error_set(ps->err, CG_ERR_PARSE, "expression:%d:%zu: %s", line, at - bol + 1, what);
    return -1;
}

static int32_t nomem(parser *ps, const char *msg) {
    if (ps->failed) return -1;
    ps->failed = 1;
    ps->code = CG_ERR_NOMEM;
    cg_error_set(ps->err, CG_ERR_NOMEM, "%s", msg);
    return -1;
}

/* A builder's failure after the parser's own checks is memory (or a check
 * the parser lacks, reported at the call). */
static int32_t built(parser *ps, int32_t id, size_t at) {
    if (id >= 0) return id;
    if (ps->s->build.code == CG_ERR_NOMEM) return nomem(ps, ps->s->build.msg);
    return perr(ps, at, "%s", ps->s->build.msg);
}

static void skipws(parser *ps) {
    for (;;) {
        char c = ps->t[ps->i];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') ps->i++;
        else if (c == '#') { while (ps->t[ps->i] && ps->t[ps->i] != '\n') ps->i++; }
        else return;
    }
}

static int word_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '/' || c == '\\' || c == ':';
}

/* A number at i: strtod takes something and no word character follows
 * (so "1.ply" is a file and "1x" is no number). */
static int number_at(const parser *ps, size_t i, double *v, size_t *end, int *range) {
    const char *p = ps->t + i;
    char c = *p;
    if (!((c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-' || c == 'i' || c == 'I' || c == 'n' || c == 'N'))
        return 0;
    char *e;
    errno = 0;
    double x = strtod(p, &e);
    if (e == p || word_char(*e)) return 0;
    *range = errno == ERANGE && fabs(x) > 1;
    *v = x;
    *end = i + (size_t)(e - p);
    return 1;
}

static int32_t parse_expr(parser *ps);

/* '~' number after a binary operator: the smooth radius, or 0 when absent. */
static int smooth_k(parser *ps, double *k) {
    *k = 0;
    skipws(ps);
    if (ps->t[ps->i] != '~') return 1;
    ps->i++;
    skipws(ps);
    size_t at = ps->i, end;
    int range;
    if (!number_at(ps, at, k, &end, &range)) return perr(ps, at, "expected a number after '~'"), 0;
    if (range || !isfinite(*k)) return perr(ps, at, "number is not finite"), 0;
    if (!(*k > 0)) return perr(ps, at, "smooth radius must be positive"), 0;
    ps->i = end;
    return 1;
}

static const func *lookup(const char *w, size_t n) {
    for (size_t f = 0; f < sizeof FUNCS / sizeof FUNCS[0]; f++)
        if (strlen(FUNCS[f].name) == n && !memcmp(FUNCS[f].name, w, n)) return &FUNCS[f];
    return NULL;
}

static int32_t call(parser *ps, const func *fn, size_t at) {
    arg a[MAX_ARGS];
    int na = 0, nsig = (int)strlen(fn->sig);
    ps->i++; /* '(' */
    skipws(ps);
    if (ps->t[ps->i] != ')') {
        for (;;) {
            skipws(ps);
            arg x = {0, 0, -1, ps->i};
            double v;
            size_t end;
            int range;
            char want = na < nsig ? fn->sig[na] : '?';
            if (want != 's' && number_at(ps, ps->i, &v, &end, &range)) {
                if (range || !isfinite(v)) return perr(ps, x.at, "number is not finite");
                x.is_num = 1;
                x.v = v;
                ps->i = end;
            } else if (want == 'n') {
                return perr(ps, x.at, "argument %d of %s must be a number", na + 1, fn->name);
            } else {
                x.node = parse_expr(ps);
                if (x.node < 0) return -1;
            }
            if (na < MAX_ARGS) a[na] = x;
            na++;
            skipws(ps);
            if (ps->t[ps->i] == ',') { ps->i++; continue; }
            if (ps->t[ps->i] == ')') break;
            return perr(ps, ps->i, "expected ',' or ')'");
        }
    }
    ps->i++; /* ')' */
    if (na != nsig)
        return perr(ps, at, "%s takes %d argument%s, got %d", fn->name, nsig, nsig == 1 ? "" : "s", na);
    double v[MAX_ARGS];
    int nv = 0, bad = 0, vat[MAX_ARGS];
    int32_t sh[2] = {-1, -1};
    int ns = 0;
    for (int k = 0; k < na; k++) {
        if (a[k].is_num) vat[nv] = k, v[nv++] = a[k].v;
        else sh[ns++] = a[k].node;
    }
    const char *why = cg_sdf_arg_problem(fn->kind, v, nv, &bad);
    if (why) return perr(ps, a[vat[bad]].at, "%s", why);
    cg_sdf *s = ps->s;
    int32_t id;
    switch (fn->kind) {
    case CG_SDF_SPHERE: id = cg_sdf_sphere(s, v[0]); break;
    case CG_SDF_BOX: id = cg_sdf_box(s, v[0], v[1], v[2]); break;
    case CG_SDF_ROUNDBOX: id = cg_sdf_roundbox(s, v[0], v[1], v[2], v[3]); break;
    case CG_SDF_TORUS: id = cg_sdf_torus(s, v[0], v[1]); break;
    case CG_SDF_CAPSULE: id = cg_sdf_capsule(s, v, v + 3, v[6]); break;
    case CG_SDF_CYLINDER: id = cg_sdf_cylinder(s, v[0], v[1]); break;
    case CG_SDF_CONE: id = cg_sdf_cone(s, v[0], v[1]); break;
    case CG_SDF_PLANE: id = cg_sdf_plane(s, v, v[3]); break;
    case CG_SDF_ELLIPSOID: id = cg_sdf_ellipsoid(s, v[0], v[1], v[2]); break;
    case CG_SDF_UNION: case CG_SDF_INTERSECTION: case CG_SDF_DIFFERENCE: case CG_SDF_XOR:
        id = cg_sdf_op(s, fn->kind, sh[0], sh[1], 0);
        break;
    case CG_SDF_SMOOTH_UNION: case CG_SDF_SMOOTH_INTERSECTION: case CG_SDF_SMOOTH_DIFFERENCE:
        id = cg_sdf_op(s, fn->kind, sh[0], sh[1], v[0]);
        break;
    case CG_SDF_COMPLEMENT: id = cg_sdf_complement(s, sh[0]); break;
    case CG_SDF_OFFSET: id = cg_sdf_offset(s, v[0], sh[0]); break;
    case CG_SDF_SHELL: id = cg_sdf_shell(s, v[0], sh[0]); break;
    case SDF_ARGS_TRANSLATE: id = cg_sdf_translate(s, v, sh[0]); break;
    case SDF_ARGS_SCALE: id = cg_sdf_scale(s, v[0], sh[0]); break;
    default: id = cg_sdf_rotate(s, v, v[3], sh[0]); break;
    }
    return built(ps, id, at);
}

static int32_t factor(parser *ps) {
    skipws(ps);
    size_t at = ps->i;
    char c = ps->t[at];
    if (++ps->depth > CG_SDF_MAX_NEST) return perr(ps, at, "expression nests deeper than %d levels", CG_SDF_MAX_NEST);
    int32_t id = -1;
    double v;
    size_t end;
    int range;
    if (c == '(') {
        ps->i++;
        id = parse_expr(ps);
        if (id < 0) return -1;
        skipws(ps);
        if (ps->t[ps->i] != ')') return perr(ps, ps->i, "expected ')'");
        ps->i++;
    } else if (c == '"') {
        size_t b = at + 1, e = b;
        while (ps->t[e] && ps->t[e] != '"' && ps->t[e] != '\n') e++;
        if (ps->t[e] != '"') return perr(ps, at, "unterminated quoted name");
        if (e == b) return perr(ps, at, "empty file name");
        char *name = malloc(e - b + 1);
        if (!name) return nomem(ps, "out of memory parsing");
        memcpy(name, ps->t + b, e - b);
        name[e - b] = 0;
        id = built(ps, cg_sdf_external(ps->s, name), at);
        free(name);
        ps->i = e + 1;
    } else if (number_at(ps, at, &v, &end, &range)) {
        return perr(ps, at, "expected a shape, got the number '%.*s'", (int)(end - at), ps->t + at);
    } else if (word_char(c)) {
        size_t e = at;
        while (word_char(ps->t[e])) e++;
        const char *w = ps->t + at;
        int n = (int)(e - at);
        ps->i = e;
        skipws(ps);
        int has_path = memchr(w, '.', (size_t)n) || memchr(w, '/', (size_t)n);
        if (ps->t[ps->i] == '(') {
            const func *fn = lookup(w, (size_t)n);
            if (!fn) return perr(ps, at, "unknown primitive '%.*s'", n, w);
            id = call(ps, fn, at);
        } else if (has_path) {
            char *name = malloc((size_t)n + 1);
            if (!name) return nomem(ps, "out of memory parsing");
            memcpy(name, w, (size_t)n);
            name[n] = 0;
            id = built(ps, cg_sdf_external(ps->s, name), at);
            free(name);
        } else if (lookup(w, (size_t)n)) {
            return perr(ps, ps->i, "expected '(' after '%.*s'", n, w);
        } else {
            return perr(ps, at, "unknown name '%.*s' (a file name needs a '.' or a '/'; quote others)", n, w);
        }
    } else if (!c) {
        return perr(ps, at, "expected a shape, got the end of the expression");
    } else {
        return perr(ps, at, "expected a shape, got '%c'", c);
    }
    ps->depth--;
    return id;
}

static int32_t term(parser *ps) {
    int32_t a = factor(ps);
    while (a >= 0) {
        skipws(ps);
        size_t at = ps->i;
        if (ps->t[at] != '&') break;
        ps->i++;
        double k;
        if (!smooth_k(ps, &k)) return -1;
        int32_t b = factor(ps);
        if (b < 0) return -1;
        a = built(ps, cg_sdf_op(ps->s, k > 0 ? CG_SDF_SMOOTH_INTERSECTION : CG_SDF_INTERSECTION, a, b, k), at);
    }
    return a;
}

static int32_t parse_expr(parser *ps) {
    int32_t a = term(ps);
    while (a >= 0) {
        skipws(ps);
        size_t at = ps->i;
        char c = ps->t[at];
        if (c != '|' && c != '-' && c != '^') break;
        ps->i++;
        double k = 0;
        if (c == '^') {
            skipws(ps);
            if (ps->t[ps->i] == '~') return perr(ps, ps->i, "'^' (xor) has no smooth form");
        } else if (!smooth_k(ps, &k)) {
            return -1;
        }
        int32_t b = term(ps);
        if (b < 0) return -1;
        cg_sdf_kind op = c == '^'   ? CG_SDF_XOR
                         : c == '|' ? (k > 0 ? CG_SDF_SMOOTH_UNION : CG_SDF_UNION)
                                    : (k > 0 ? CG_SDF_SMOOTH_DIFFERENCE : CG_SDF_DIFFERENCE);
        a = built(ps, cg_sdf_op(ps->s, op, a, b, k), at);
    }
    return a;
}

cg_result cg_sdf_parse(const char *text, cg_sdf *out, cg_error *err) {
    cg_sdf_init(out);
    if (!text) return cg_error_set(err, CG_ERR_INVALID, "no expression");
    parser ps = {text, 0, out, err, 0, 0, CG_OK};
    int32_t root = parse_expr(&ps);
    if (root >= 0) {
        skipws(&ps);
        if (text[ps.i]) root = perr(&ps, ps.i, "expected an operator or the end, got '%c'", text[ps.i]);
    }
    if (root < 0) return ps.code;
    return cg_sdf_finish(out, root, err);
}
