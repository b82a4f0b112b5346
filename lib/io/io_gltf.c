/* io_gltf.c - glTF 2.0 reader and writer (.gltf, .glb) and the Draco (.drc) reader.
 *
 * CONTAINER.  A .glb is a 12-byte header ("glTF", version 2, total length)
 * and chunks (length, type, data): the first is the JSON, an optional BIN
 * chunk holds buffer 0.  A .gltf is the JSON alone; its buffers are data:
 * URIs (base64) or files relative to the .gltf's directory (none for input
 * from stdin).  Buffers are loaded only when a bufferView in use needs them.
 *
 * VALIDATION, in the spirit of cgltf: every index is range-checked, every
 * accessor is checked against its bufferView and buffer with 64-bit sums
 * (byteOffset, byteStride, count, component size and alignment), index
 * values against the vertex count, component types and normalized flags
 * against what each attribute allows (KHR_mesh_quantization's types
 * included), sparse accessors' indices (strictly increasing, < count).
 * Errors name the file and either the byte offset (GLB structure) or the
 * JSON path ("accessors[3].count: ...").
 *
 * GEOMETRY.  The default scene (else scene 0; with no scenes, every mesh
 * once, untransformed) is walked from its root nodes; each node's matrix or
 * T*R*S is applied, so a mesh used by several nodes appears once per
 * instance, in world space (a subtree listed under several parents is one
 * instance per path: see walk_node).  Normals go through the inverse
 * transpose and are renormalised (kept as stored under a transform whose
 * linear part is the identity); a mirroring transform (negative determinant) swaps two
 * corners so faces stay counter-clockwise.  TRIANGLES are kept as stored;
 * TRIANGLE_STRIP and TRIANGLE_FAN become triangles with the spec's winding,
 * dropping the degenerate ones (strip stitching).  POINTS and LINES
 * primitives, and primitives without POSITION, are skipped silently (cg has
 * no warning channel; see cg(7)).  Skins and morph targets are ignored (the
 * bind pose is read).  Attributes: POSITION, NORMAL, TEXCOORD_0 (v is
 * flipped: glTF's uv origin is top-left, cg's is OBJ's bottom-left),
 * COLOR_0; a primitive lacking one that another primitive has gets zeros (colour:
 * opaque white, glTF's default).  Vertices of different primitives and
 * instances are never welded.  Each face's group is its node's name (else
 * its mesh's, else "node<i>"); its material is the primitive's material
 * name (else "material<i>", "default" for none) when any primitive has one.
 *
 * WRITING (glb, gltf): one mesh, one node, one triangle primitive; see
 * write_gltf below (and io_draco.c for its KHR_draco_mesh_compression path).
 *
 * DRACO.  KHR_draco_mesh_compression primitives and .drc files are decoded
 * through cg_read_options.draco_decode (the Draco bridge), which lib/ does
 * not depend on; without it they are a clear error.
 */
#include "cg_alloc_internal.h"
#include "cg_io.h"
#include "cg_json.h"
#include "cg_mat4.h"
#include "io_internal.h"
#include "io_gltf_internal.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define NONE UINT32_MAX
#define GLB_JSON 0x4e4f534au
#define GLB_BIN 0x004e4942u

enum { GL_BYTE = 5120, GL_UBYTE = 5121, GL_SHORT = 5122, GL_USHORT = 5123, GL_UINT = 5125, GL_FLOAT = 5126 };

typedef struct gbuffer {
    const uint8_t *data; /* byteLength bytes, once loaded */
    size_t size;
    uint8_t *owned;      /* decoded data: URI or loaded file */
    size_t owned_size;
    int mapped, loaded;
} gbuffer;

/* One primitive decoded in its mesh's space. */
typedef struct gprim {
    uint32_t nv, ntri;
    float *pos, *nrm, *uv, *col; /* nrm/uv/col NULL when absent */
    uint32_t *tri;
    uint32_t material;           /* index into materials, NONE for none */
} gprim;

typedef struct gmesh {
    gprim *prims;
    uint32_t nprims;
    int decoded;
} gmesh;

typedef struct ginst {
    cg_mat4 m; /* world matrix */
    uint32_t mesh, node;
} ginst;

/* A validated accessor: element i, component c is at data + i*stride + c*csize. */
typedef struct gacc {
    uint32_t index, count, ncomp, ctype, csize;
    int normalized;
    const uint8_t *data; /* NULL: all zeros (no bufferView) */
    size_t stride;
    int has_view_stride;
    uint32_t scount, sictype;       /* sparse: count and index type (0 = not sparse) */
    const uint8_t *sidx, *sval;
} gacc;

typedef struct gltf {
    const char *src;
    cg_error *err;
    const cg_read_options *opt;
    cg_json_doc doc;
    const cg_json_value *root, *buffers, *views, *accessors, *meshes, *nodes, *materials;
    const uint8_t *bin; /* GLB BIN chunk, or NULL */
    size_t nbin;
    int quantized;      /* KHR_mesh_quantization used: integer attribute types allowed */
    size_t input_size;  /* bytes of the file (bounds what counts may claim) */
    gbuffer *bufs;
    gmesh *mesh;
    ginst *inst;
    uint32_t ninst, cinst;
    uint64_t total_nv, total_nt; /* of the instances so far */
} gltf;

static cg_result gfail(gltf *G, cg_result rc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static cg_result gfail(gltf *G, cg_result rc, const char *fmt, ...) {
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return cg_error_set(G->err, rc, "%s: %s", G->src, what);
}

static cg_result nomem(gltf *G) { return gfail(G, CG_ERR_NOMEM, "out of memory"); }

/* ---- JSON access with paths ---------------------------------------------------- */

static uint32_t arr_len(const cg_json_value *a) { return a && a->type == CG_JSON_ARRAY ? a->len : 0; }

/* Optional array/object member of the given type; wrong type is an error. */
static cg_result get_typed(gltf *G, const cg_json_value *obj, const char *key, cg_json_type t, const char *path,
                           const cg_json_value **out) {
    static const char *const names[] = {"null", "false", "true", "a number", "a string", "an array", "an object"};
    const cg_json_value *v = cg_json_get(&G->doc, obj, key);
    *out = NULL;
    if (!v) return CG_OK;
    int ok = v->type == t || (t == CG_JSON_TRUE && v->type == CG_JSON_FALSE);
    if (!ok) return gfail(G, CG_ERR_PARSE, "%s.%s: must be %s", path, key, t == CG_JSON_TRUE ? "a boolean" : names[t]);
    *out = v;
    return CG_OK;
}

/* Integer member in [lo, hi]; *out = dflt when absent and not required. */
static cg_result get_int(gltf *G, const cg_json_value *obj, const char *key, const char *path, int required,
                         uint64_t lo, uint64_t hi, uint64_t dflt, uint64_t *out) {
    const cg_json_value *v;
    cg_result r = get_typed(G, obj, key, CG_JSON_NUMBER, path, &v);
    if (r != CG_OK) return r;
    if (!v) {
        if (required) return gfail(G, CG_ERR_PARSE, "%s.%s: missing (required)", path, key);
        *out = dflt;
        return CG_OK;
    }
    double d = v->num;
    if (!(d >= (double)lo && d <= (double)hi) || d != floor(d)) /* range first: casting first would be UB */
        return gfail(G, CG_ERR_PARSE, "%s.%s: %.17g is not an integer in %llu..%llu", path, key, d,
                     (unsigned long long)lo, (unsigned long long)hi);
    *out = (uint64_t)d;
    return CG_OK;
}

/* Index member into an array of n entries; NONE when absent (not required). */
static cg_result get_index(gltf *G, const cg_json_value *obj, const char *key, const char *path, int required,
                           uint32_t n, const char *what, uint32_t *out) {
    const cg_json_value *v = cg_json_get(&G->doc, obj, key);
    uint64_t i;
    *out = NONE;
    if (!v && !required) return CG_OK;
    cg_result r = get_int(G, obj, key, path, 1, 0, UINT32_MAX - 1, 0, &i);
    if (r != CG_OK) return r;
    if (i >= n) return gfail(G, CG_ERR_PARSE, "%s.%s: %s %llu out of range (%u defined)", path, key, what,
                             (unsigned long long)i, n);
    *out = (uint32_t)i;
    return CG_OK;
}

/* An array element that is an index into n things. */
static int is_index(const cg_json_value *e, uint32_t n) {
    return e->type == CG_JSON_NUMBER && e->num >= 0 && e->num < (double)n && e->num == floor(e->num);
}

/* Fixed-length array of finite numbers (matrix, translation, ...). */
static cg_result get_numbers(gltf *G, const cg_json_value *obj, const char *key, const char *path, uint32_t k,
                             double *out, int *present) {
    const cg_json_value *a;
    cg_result r = get_typed(G, obj, key, CG_JSON_ARRAY, path, &a);
    *present = a != NULL;
    if (r != CG_OK || !a) return r;
    if (a->len != k) return gfail(G, CG_ERR_PARSE, "%s.%s: must have %u numbers, has %u", path, key, k, a->len);
    for (uint32_t i = 0; i < k; i++) {
        const cg_json_value *e = cg_json_at(&G->doc, a, i);
        if (e->type != CG_JSON_NUMBER) return gfail(G, CG_ERR_PARSE, "%s.%s[%u]: must be a number", path, key, i);
        out[i] = e->num;
    }
    return CG_OK;
}

/* Top-level array member; absent = empty. */
static cg_result top_array(gltf *G, const char *key, const cg_json_value **out) {
    return get_typed(G, G->root, key, CG_JSON_ARRAY, "(root)", out);
}

/* Element i of a top-level array, which must be an object. */
static cg_result element(gltf *G, const cg_json_value *arr, const char *name, uint32_t i, const cg_json_value **out) {
    *out = cg_json_at(&G->doc, arr, i);
    if (!*out || (*out)->type != CG_JSON_OBJECT) return gfail(G, CG_ERR_PARSE, "%s[%u]: must be an object", name, i);
    return CG_OK;
}

/* ---- buffers ------------------------------------------------------------------- */

static int b64(int c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
}

/* Strict base64 ('=' padding optional at the very end). */
static cg_result base64_decode(gltf *G, const char *s, const char *path, uint8_t **out, size_t *n) {
    size_t len = strlen(s), full = len;
    for (int k = 0; k < 2 && len && s[len - 1] == '='; k++) len--;
    if (len % 4 == 1 || (len != full && full % 4)) return gfail(G, CG_ERR_PARSE, "%s.uri: bad base64 length", path);
    uint8_t *o = malloc(len / 4 * 3 + 3);
    if (!o) return nomem(G);
    size_t k = 0;
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < len; i++) {
        int d = b64((unsigned char)s[i]);
        if (d < 0) {
            free(o);
            return gfail(G, CG_ERR_PARSE, "%s.uri: invalid base64 character at offset %zu", path, i);
        }
        acc = acc << 6 | (uint32_t)d;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            o[k++] = (uint8_t)(acc >> bits);
        }
    }
    *out = o;
    *n = k;
    return CG_OK;
}

static int hexval(char c) {
    return c >= '0' && c <= '9' ? c - '0' : (c | 32) >= 'a' && (c | 32) <= 'f' ? (c | 32) - 'a' + 10 : -1;
}

/* "%20" and friends in a relative URI; 0 on a bad escape or %00. */
static int percent_decode(const char *s, char *out) {
    size_t k = 0;
    for (; *s; s++) {
        if (*s == '%') {
            int hi = hexval(s[1]), lo = hi < 0 ? -1 : hexval(s[2]);
            if (lo < 0 || (hi == 0 && lo == 0)) return 0;
            out[k++] = (char)(hi * 16 + lo);
            s += 2;
        } else {
            out[k++] = *s;
        }
    }
    out[k] = 0;
    return 1;
}

static cg_result load_external(gltf *G, gbuffer *b, const char *uri, const char *path) {
    /* a scheme ("http:", "file:") is not a relative path */
    const char *c = uri;
    while ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (c > uri && ((*c >= '0' && *c <= '9') ||
                                                                                 *c == '+' || *c == '-' || *c == '.')))
        c++;
    if (*c == ':' && c > uri + 1)
        return gfail(G, CG_ERR_UNSUPPORTED, "%s.uri: '%.100s': only data: URIs and relative file paths are supported",
                     path, uri);
    if (!*uri || uri[0] == '/')
        return gfail(G, CG_ERR_PARSE, "%s.uri: '%.100s' is not a relative file path", path, uri);
    if (!strcmp(G->src, "<stdin>"))
        return gfail(G, CG_ERR_UNSUPPORTED,
                     "%s.uri: external buffer '%.100s' cannot be found for input from stdin (give the .gltf file, or "
                     "use a .glb)", path, uri);
    const char *slash = strrchr(G->src, '/');
    size_t dirlen = slash ? (size_t)(slash - G->src + 1) : 0, ulen = strlen(uri);
    char *file = malloc(dirlen + ulen + 1);
    if (!file) return nomem(G);
    memcpy(file, G->src, dirlen);
    if (!percent_decode(uri, file + dirlen)) {
        free(file);
        return gfail(G, CG_ERR_PARSE, "%s.uri: '%.100s': bad percent escape", path, uri);
    }
    cg_error e2 = {0};
    cg_result r = cg_file_load(file, &b->owned, &b->owned_size, &b->mapped, &e2);
    free(file);
    if (r != CG_OK) return gfail(G, r, "%s.uri: %.300s", path, e2.msg);
    return CG_OK;
}

/* Buffer i's bytes (loading it the first time). */
static cg_result buffer_data(gltf *G, uint32_t i, const uint8_t **data, size_t *size) {
    gbuffer *b = &G->bufs[i];
    if (!b->loaded) {
        char path[48];
        const cg_json_value *o, *uri;
        uint64_t len;
        snprintf(path, sizeof path, "buffers[%u]", i);
        cg_result r = element(G, G->buffers, "buffers", i, &o);
        if (r == CG_OK) r = get_int(G, o, "byteLength", path, 1, 1, UINT64_C(1) << 53, 0, &len);
        if (r == CG_OK) r = get_typed(G, o, "uri", CG_JSON_STRING, path, &uri);
        if (r != CG_OK) return r;
        const char *u = cg_json_str(&G->doc, uri);
        const uint8_t *d;
        size_t n;
        if (!u) {
            if (i != 0 || !G->bin)
                return gfail(G, CG_ERR_PARSE, "%s: has no uri and is not the GLB binary chunk", path);
            d = G->bin, n = G->nbin;
        } else if (!strncmp(u, "data:", 5)) {
            const char *comma = strchr(u, ',');
            if (!comma || comma - u < 12 || memcmp(comma - 7, ";base64", 7))
                return gfail(G, CG_ERR_UNSUPPORTED, "%s.uri: only base64 data: URIs are supported", path);
            if ((r = base64_decode(G, comma + 1, path, &b->owned, &b->owned_size)) != CG_OK) return r;
            d = b->owned, n = b->owned_size;
        } else {
            if ((r = load_external(G, b, u, path)) != CG_OK) return r;
            d = b->owned, n = b->owned_size;
        }
        if (n < len)
            return gfail(G, CG_ERR_PARSE, "%s.byteLength: %llu but only %zu bytes are there%s", path,
                         (unsigned long long)len, n, u ? "" : " (GLB BIN chunk)");
        b->data = d;
        b->size = (size_t)len;
        b->loaded = 1;
    }
    *data = b->data;
    *size = b->size;
    return CG_OK;
}

/* bufferView i: its bytes and byteStride (0 = none). */
static cg_result view_data(gltf *G, uint32_t i, const uint8_t **data, size_t *size, uint32_t *stride) {
    char path[48];
    const cg_json_value *o;
    uint64_t buf, off, len, st;
    snprintf(path, sizeof path, "bufferViews[%u]", i);
    cg_result r = element(G, G->views, "bufferViews", i, &o);
    if (r == CG_OK) r = get_int(G, o, "buffer", path, 1, 0, arr_len(G->buffers) ? arr_len(G->buffers) - 1 : 0, 0, &buf);
    if (r == CG_OK && !arr_len(G->buffers)) r = gfail(G, CG_ERR_PARSE, "%s.buffer: there are no buffers", path);
    if (r == CG_OK) r = get_int(G, o, "byteOffset", path, 0, 0, UINT64_C(1) << 53, 0, &off);
    if (r == CG_OK) r = get_int(G, o, "byteLength", path, 1, 1, UINT64_C(1) << 53, 0, &len);
    if (r == CG_OK) r = get_int(G, o, "byteStride", path, 0, 4, 252, 0, &st);
    if (r == CG_OK && st % 4) r = gfail(G, CG_ERR_PARSE, "%s.byteStride: %llu is not a multiple of 4", path,
                                        (unsigned long long)st);
    const uint8_t *bd = NULL;
    size_t bn = 0;
    if (r == CG_OK) r = buffer_data(G, (uint32_t)buf, &bd, &bn);
    if (r != CG_OK) return r;
    if (off + len > bn)
        return gfail(G, CG_ERR_PARSE, "%s: byteOffset %llu + byteLength %llu exceeds buffers[%llu].byteLength %zu", path,
                     (unsigned long long)off, (unsigned long long)len, (unsigned long long)buf, bn);
    *data = bd + off;
    *size = (size_t)len;
    *stride = (uint32_t)st;
    return CG_OK;
}

/* ---- accessors ----------------------------------------------------------------- */

static uint32_t comp_size(uint64_t t) {
    switch (t) {
    case GL_BYTE: case GL_UBYTE: return 1;
    case GL_SHORT: case GL_USHORT: return 2;
    case GL_UINT: case GL_FLOAT: return 4;
    default: return 0;
    }
}

static cg_result acc_open(gltf *G, uint32_t i, gacc *a) {
    static const struct { const char *name; uint32_t n; } types[] = {
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
    char path[48];
    const cg_json_value *o, *type, *norm, *sparse;
    uint64_t ct, count, off;
    uint32_t view;
    memset(a, 0, sizeof *a);
    a->index = i;
    snprintf(path, sizeof path, "accessors[%u]", i);
    cg_result r = element(G, G->accessors, "accessors", i, &o);
    if (r == CG_OK) r = get_int(G, o, "componentType", path, 1, 0, UINT32_MAX, 0, &ct);
    if (r == CG_OK && !comp_size(ct)) r = gfail(G, CG_ERR_PARSE, "%s.componentType: invalid value %llu", path,
                                                (unsigned long long)ct);
    if (r == CG_OK) r = get_int(G, o, "count", path, 1, 1, UINT32_MAX, 0, &count);
    if (r == CG_OK) r = get_typed(G, o, "type", CG_JSON_STRING, path, &type);
    if (r == CG_OK && !type) r = gfail(G, CG_ERR_PARSE, "%s.type: missing (required)", path);
    if (r == CG_OK) r = get_typed(G, o, "normalized", CG_JSON_TRUE, path, &norm);
    if (r == CG_OK) r = get_index(G, o, "bufferView", path, 0, arr_len(G->views), "bufferView", &view);
    if (r == CG_OK) r = get_int(G, o, "byteOffset", path, 0, 0, UINT64_C(1) << 53, 0, &off);
    if (r == CG_OK) r = get_typed(G, o, "sparse", CG_JSON_OBJECT, path, &sparse);
    if (r != CG_OK) return r;
    const char *ts = cg_json_str(&G->doc, type);
    for (size_t k = 0; k < sizeof types / sizeof types[0]; k++)
        if (!strcmp(ts, types[k].name)) a->ncomp = types[k].n;
    if (!a->ncomp) return gfail(G, CG_ERR_PARSE, "%s.type: invalid value '%.40s'", path, ts);
    a->ctype = (uint32_t)ct;
    a->csize = comp_size(ct);
    a->count = (uint32_t)count;
    a->normalized = norm && norm->type == CG_JSON_TRUE;
    if (a->normalized && (ct == GL_FLOAT || ct == GL_UINT))
        return gfail(G, CG_ERR_PARSE, "%s.normalized: not allowed with componentType %llu", path,
                     (unsigned long long)ct);
    if (off % a->csize)
        return gfail(G, CG_ERR_PARSE, "%s.byteOffset: %llu is not a multiple of the component size %u", path,
                     (unsigned long long)off, a->csize);
    uint64_t elem = (uint64_t)a->ncomp * a->csize;
    if (view != NONE) {
        const uint8_t *vd;
        size_t vn;
        uint32_t vs;
        if ((r = view_data(G, view, &vd, &vn, &vs)) != CG_OK) return r;
        if (vs && vs < elem)
            return gfail(G, CG_ERR_PARSE, "%s: bufferViews[%u].byteStride %u is smaller than an element (%llu bytes)",
                         path, view, vs, (unsigned long long)elem);
        a->stride = vs ? vs : (size_t)elem;
        a->has_view_stride = vs != 0;
        uint64_t need = off + (uint64_t)a->stride * (count - 1) + elem;
        if (need > vn)
            return gfail(G, CG_ERR_PARSE,
                         "%s: byteOffset %llu + %llu elements of %llu bytes (stride %zu) need %llu bytes, bufferViews[%u] "
                         "has %zu", path, (unsigned long long)off, (unsigned long long)count, (unsigned long long)elem,
                         a->stride, (unsigned long long)need, view, vn);
        a->data = vd + off;
    } else if (off) {
        return gfail(G, CG_ERR_PARSE, "%s.byteOffset: set without a bufferView", path);
    } else if (count > (UINT64_C(1) << 20) + G->input_size) {
        /* all zeros: legal, but no allocation is sized by a count nothing backs */
        return gfail(G, CG_ERR_PARSE, "%s.count: %llu elements without a bufferView (implausibly many for a %zu-byte input)",
                     path, (unsigned long long)count, G->input_size);
    }
    if (sparse) {
        char sp[80];
        const cg_json_value *idx, *val;
        uint64_t sc, ict, ioff, voff;
        uint32_t iview, vview;
        snprintf(sp, sizeof sp, "%s.sparse", path);
        r = get_int(G, sparse, "count", sp, 1, 1, count, 0, &sc);
        if (r == CG_OK) r = get_typed(G, sparse, "indices", CG_JSON_OBJECT, sp, &idx);
        if (r == CG_OK) r = get_typed(G, sparse, "values", CG_JSON_OBJECT, sp, &val);
        if (r == CG_OK && (!idx || !val)) r = gfail(G, CG_ERR_PARSE, "%s: needs indices and values", sp);
        if (r != CG_OK) return r;
        char ip[96], vp[96];
        snprintf(ip, sizeof ip, "%s.indices", sp);
        snprintf(vp, sizeof vp, "%s.values", sp);
        r = get_index(G, idx, "bufferView", ip, 1, arr_len(G->views), "bufferView", &iview);
        if (r == CG_OK) r = get_int(G, idx, "byteOffset", ip, 0, 0, UINT64_C(1) << 53, 0, &ioff);
        if (r == CG_OK) r = get_int(G, idx, "componentType", ip, 1, 0, UINT32_MAX, 0, &ict);
        if (r == CG_OK && ict != GL_UBYTE && ict != GL_USHORT && ict != GL_UINT)
            r = gfail(G, CG_ERR_PARSE, "%s.componentType: %llu is not an unsigned integer type", ip,
                      (unsigned long long)ict);
        if (r == CG_OK) r = get_index(G, val, "bufferView", vp, 1, arr_len(G->views), "bufferView", &vview);
        if (r == CG_OK) r = get_int(G, val, "byteOffset", vp, 0, 0, UINT64_C(1) << 53, 0, &voff);
        const uint8_t *id = NULL, *vd = NULL;
        size_t in = 0, vn = 0;
        uint32_t is, vs;
        if (r == CG_OK) r = view_data(G, iview, &id, &in, &is);
        if (r == CG_OK) r = view_data(G, vview, &vd, &vn, &vs);
        if (r != CG_OK) return r;
        if (ioff + sc * comp_size(ict) > in)
            return gfail(G, CG_ERR_PARSE, "%s: %llu indices from byteOffset %llu exceed bufferViews[%u] (%zu bytes)", ip,
                         (unsigned long long)sc, (unsigned long long)ioff, iview, in);
        if (voff + sc * elem > vn)
            return gfail(G, CG_ERR_PARSE, "%s: %llu values from byteOffset %llu exceed bufferViews[%u] (%zu bytes)", vp,
                         (unsigned long long)sc, (unsigned long long)voff, vview, vn);
        a->scount = (uint32_t)sc;
        a->sictype = (uint32_t)ict;
        a->sidx = id + ioff;
        a->sval = vd + voff;
    }
    return CG_OK;
}

/* Component value as float, normalised per the glTF rules when asked. */
static float comp_value(const uint8_t *p, uint32_t ctype, int normalized) {
    switch (ctype) {
    case GL_BYTE: { int8_t v = (int8_t)p[0]; return normalized ? (v < -127 ? -1.0f : v / 127.0f) : v; }
    case GL_UBYTE: return normalized ? p[0] / 255.0f : p[0];
    case GL_SHORT: {
        int16_t v;
        memcpy(&v, p, 2);
        if (!cg_host_le()) v = (int16_t)cg_bswap16((uint16_t)v);
        return normalized ? (v < -32767 ? -1.0f : v / 32767.0f) : v;
    }
    case GL_USHORT: {
        uint16_t v = (uint16_t)(p[0] | p[1] << 8);
        return normalized ? v / 65535.0f : v;
    }
    case GL_UINT: return (float)cg_load_u32le(p);
    default: return cg_load_f32le(p);
    }
}

static uint32_t index_value(const uint8_t *p, uint32_t ctype) {
    return ctype == GL_UBYTE ? p[0] : ctype == GL_USHORT ? (uint32_t)(p[0] | p[1] << 8) : cg_load_u32le(p);
}

/* The accessor's elements as floats, out[count*ncomp]; sparse substitution applied. */
/* Sparse entry s of accessor a: the element it replaces, checked to be in
 * range and strictly after the previous one (*prev), as the spec requires. */
static cg_result sparse_slot(gltf *G, const gacc *a, uint32_t s, uint32_t *prev, uint32_t *slot) {
    uint32_t i = index_value(a->sidx + (size_t)s * comp_size(a->sictype), a->sictype);
    if (i >= a->count || (s && i <= *prev))
        return gfail(G, CG_ERR_PARSE, "accessors[%u].sparse.indices[%u]: %u is %s", a->index, s, i,
                     i >= a->count ? "out of range" : "not strictly increasing");
    *prev = *slot = i;
    return CG_OK;
}

static cg_result acc_floats(gltf *G, const gacc *a, float *out) {
    size_t k = a->ncomp;
    if (!a->data) memset(out, 0, (size_t)a->count * k * sizeof(float));
    else
        for (uint32_t i = 0; i < a->count; i++)
            for (size_t c = 0; c < k; c++)
                out[i * k + c] = comp_value(a->data + (size_t)i * a->stride + c * a->csize, a->ctype, a->normalized);
    uint32_t prev = 0, i;
    for (uint32_t s = 0; s < a->scount; s++) {
        cg_result rc = sparse_slot(G, a, s, &prev, &i);
        if (rc != CG_OK) return rc;
        for (size_t c = 0; c < k; c++)
            out[i * k + c] = comp_value(a->sval + (s * k + c) * a->csize, a->ctype, a->normalized);
    }
    return CG_OK;
}

static cg_result acc_indices(gltf *G, const gacc *a, uint32_t *out) {
    if (!a->data) memset(out, 0, (size_t)a->count * sizeof *out);
    else
        for (uint32_t i = 0; i < a->count; i++) out[i] = index_value(a->data + (size_t)i * a->stride, a->ctype);
    uint32_t prev = 0, i;
    for (uint32_t s = 0; s < a->scount; s++) {
        cg_result rc = sparse_slot(G, a, s, &prev, &i);
        if (rc != CG_OK) return rc;
        out[i] = index_value(a->sval + (size_t)s * a->csize, a->ctype);
    }
    return CG_OK;
}

/* ---- primitives ------------------------------------------------------------------ */

enum { SEM_POS, SEM_NRM, SEM_UV, SEM_COL };
static const char *const sem_names[] = {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"};

/* Does the attribute's accessor have a type the spec allows for it? */
static int attr_type_ok(const gltf *G, int sem, const gacc *a) {
    uint32_t t = a->ctype;
    int n = a->normalized;
    switch (sem) {
    case SEM_POS:
        return a->ncomp == 3 && (t == GL_FLOAT || (G->quantized && t != GL_UINT));
    case SEM_NRM:
        return a->ncomp == 3 && (t == GL_FLOAT || (G->quantized && n && (t == GL_BYTE || t == GL_SHORT)));
    case SEM_UV:
        return a->ncomp == 2 && (t == GL_FLOAT || (n && (t == GL_UBYTE || t == GL_USHORT)) ||
                                 (G->quantized && t != GL_UINT));
    default:
        return (a->ncomp == 3 || a->ncomp == 4) && (t == GL_FLOAT || (n && (t == GL_UBYTE || t == GL_USHORT)));
    }
}

static cg_result check_finite(gltf *G, const float *v, size_t n, const char *path, int allow) {
    if (allow) return CG_OK;
    for (size_t i = 0; i < n; i++)
        if (!cg_finite_f32(v[i]))
            return gfail(G, CG_ERR_PARSE, "%s: component %zu is not finite (NaN/Inf not allowed)", path, i);
    return CG_OK;
}

static void prim_free(gprim *p) {
    free(p->pos);
    free(p->nrm);
    free(p->uv);
    free(p->col);
    free(p->tri);
    memset(p, 0, sizeof *p);
}

/* Corner list of a strip/fan/list -> triangles (strips and fans lose their
 * degenerate triangles; lists are kept as stored). */
static cg_result make_triangles(gltf *G, const char *path, uint64_t mode, const uint32_t *idx, uint32_t n, gprim *p) {
    uint64_t cap = mode == 4 ? n / 3 : n >= 3 ? n - 2 : 0;
    if (mode == 4 && n % 3) return gfail(G, CG_ERR_PARSE, "%s: %u indices is not a multiple of 3 (TRIANGLES)", path, n);
    if (mode != 4 && n < 3) return gfail(G, CG_ERR_PARSE, "%s: %u indices, a strip or fan needs 3", path, n);
    p->tri = cg_alloc_big((size_t)(cap ? cap : 1) * 3 * sizeof(uint32_t));
    if (!p->tri) return nomem(G);
    uint32_t k = 0;
    for (uint64_t t = 0; t < cap; t++) {
        uint32_t a, b, c;
        if (mode == 4) a = idx[3 * t], b = idx[3 * t + 1], c = idx[3 * t + 2];
        else if (mode == 5) a = idx[t], b = idx[t + 1 + (t & 1)], c = idx[t + 2 - (t & 1)];
        else a = idx[t + 1], b = idx[t + 2], c = idx[0];
        if (mode != 4 && (a == b || b == c || a == c)) continue;
        p->tri[3 * k] = a, p->tri[3 * k + 1] = b, p->tri[3 * k + 2] = c;
        k++;
    }
    p->ntri = k;
    return CG_OK;
}

static cg_result decode_draco(gltf *G, const cg_json_value *ext, const cg_json_value *attrs, const char *path,
                              gprim *p) {
    char ep[160];
    snprintf(ep, sizeof ep, "%s.extensions.KHR_draco_mesh_compression", path);
    if (!G->opt || !G->opt->draco_decode)
        return gfail(G, CG_ERR_UNSUPPORTED, "%s: KHR_draco_mesh_compression needs the Draco bridge (cg built without it)",
                     ep);
    uint32_t view, vs;
    const cg_json_value *dattrs;
    cg_result r = get_index(G, ext, "bufferView", ep, 1, arr_len(G->views), "bufferView", &view);
    if (r == CG_OK) r = get_typed(G, ext, "attributes", CG_JSON_OBJECT, ep, &dattrs);
    if (r == CG_OK && !dattrs) r = gfail(G, CG_ERR_PARSE, "%s.attributes: missing (required)", ep);
    const uint8_t *d = NULL;
    size_t n = 0;
    if (r == CG_OK) r = view_data(G, view, &d, &n, &vs);
    if (r != CG_OK) return r;
    int32_t ids[CG_DRACO_NSEM];
    for (int s = 0; s < CG_DRACO_NSEM; s++) {
        uint64_t id;
        char ap[200];
        snprintf(ap, sizeof ap, "%s.attributes", ep);
        ids[s] = -1;
        if (!cg_json_get(&G->doc, dattrs, sem_names[s])) continue;
        if ((r = get_int(G, dattrs, sem_names[s], ap, 1, 0, INT32_MAX, 0, &id)) != CG_OK) return r;
        if (!cg_json_get(&G->doc, attrs, sem_names[s]))
            return gfail(G, CG_ERR_PARSE, "%s.%s: not in the primitive's attributes", ap, sem_names[s]);
        ids[s] = (int32_t)id;
    }
    if (ids[CG_DRACO_POSITION] < 0) return gfail(G, CG_ERR_PARSE, "%s.attributes: no POSITION", ep);
    cg_mesh dm;
    cg_mesh_init(&dm);
    char dsrc[300];
    snprintf(dsrc, sizeof dsrc, "%.120s: %.170s", G->src, ep);
    if ((r = G->opt->draco_decode(d, n, dsrc, ids, &dm, G->err)) != CG_OK) {
        cg_mesh_free(&dm);
        return r;
    }
    if (dm.offsets || dm.ncorners != 3u * dm.nf) {
        cg_mesh_free(&dm);
        return gfail(G, CG_ERR_PARSE, "%s: the Draco decoder returned non-triangle faces", ep);
    }
    /* the accessors still describe the decoded data: their counts must agree */
    for (int s = 0; s < CG_DRACO_NSEM; s++) {
        uint32_t ai;
        gacc a;
        char ap[200];
        if (ids[s] < 0) continue;
        snprintf(ap, sizeof ap, "%s.attributes", path);
        if ((r = get_index(G, attrs, sem_names[s], ap, 1, arr_len(G->accessors), "accessor", &ai)) != CG_OK ||
            (r = acc_open(G, ai, &a)) != CG_OK) {
            cg_mesh_free(&dm);
            return r;
        }
        if (a.count != dm.nv) {
            cg_mesh_free(&dm);
            return gfail(G, CG_ERR_PARSE, "accessors[%u].count: %u, but the Draco data decodes to %u vertices (%s.%s)",
                         ai, a.count, dm.nv, ap, sem_names[s]);
        }
    }
    p->nv = dm.nv;
    p->ntri = dm.nf;
    p->pos = dm.pos, p->nrm = dm.nrm, p->uv = dm.uv, p->col = dm.col, p->tri = dm.corners;
    dm.pos = dm.nrm = dm.uv = dm.col = NULL;
    dm.corners = NULL;
    cg_mesh_free(&dm);
    if (!p->nrm && ids[CG_DRACO_NORMAL] >= 0) return gfail(G, CG_ERR_PARSE, "%s: Draco data has no NORMAL", ep);
    return check_finite(G, p->pos, 3 * (size_t)p->nv, ep, G->opt->allow_nonfinite);
}

/* The accessors of a primitive's four attributes and its material, the
 * key under which primitives share one vertex set (NONE where absent);
 * 0 when it cannot share (Draco, not triangles, or anything to report:
 * decode_prim says what). */
typedef struct gshare_key {
    uint32_t acc[4], material;
} gshare_key;

static int share_key(gltf *G, const cg_json_value *po, gshare_key *k) {
    if (po->type != CG_JSON_OBJECT) return 0;
    const cg_json_value *attrs = cg_json_get(&G->doc, po, "attributes"), *exts = cg_json_get(&G->doc, po, "extensions");
    const cg_json_value *mode = cg_json_get(&G->doc, po, "mode"), *mat = cg_json_get(&G->doc, po, "material");
    if (!attrs || attrs->type != CG_JSON_OBJECT || exts) return 0;
    if (mode && !(mode->type == CG_JSON_NUMBER && mode->num >= 4 && mode->num <= 6)) return 0;
    for (int s = 0; s < 4; s++) {
        const cg_json_value *a = cg_json_get(&G->doc, attrs, sem_names[s]);
        if (a && !is_index(a, arr_len(G->accessors))) return 0;
        k->acc[s] = a ? (uint32_t)a->num : NONE;
    }
    if (k->acc[0] == NONE) return 0;
    if (mat && !is_index(mat, arr_len(G->materials))) return 0;
    k->material = mat ? (uint32_t)mat->num : NONE;
    return 1;
}

/* share (may be NULL): an earlier primitive of the mesh with the same
 * attribute accessors and material.  Then the attributes are checked but
 * not decoded again, and the triangles go to share's list (p keeps none):
 * a mesh of many strips or fans over one vertex buffer (cg-strip writes
 * such) is one vertex set, not one copy per primitive. */
static cg_result decode_prim(gltf *G, uint32_t mi, uint32_t pi, const cg_json_value *po, gprim *p, gprim *share) {
    char path[80], ap[120];
    const cg_json_value *attrs, *exts, *draco = NULL;
    uint64_t mode;
    uint32_t idx_acc;
    snprintf(path, sizeof path, "meshes[%u].primitives[%u]", mi, pi);
    snprintf(ap, sizeof ap, "%s.attributes", path);
    memset(p, 0, sizeof *p);
    p->material = NONE;
    if (po->type != CG_JSON_OBJECT) return gfail(G, CG_ERR_PARSE, "%s: must be an object", path);
    cg_result r = get_typed(G, po, "attributes", CG_JSON_OBJECT, path, &attrs);
    if (r == CG_OK && !attrs) r = gfail(G, CG_ERR_PARSE, "%s.attributes: missing (required)", path);
    if (r == CG_OK) r = get_int(G, po, "mode", path, 0, 0, 6, 4, &mode);
    if (r == CG_OK) r = get_index(G, po, "indices", path, 0, arr_len(G->accessors), "accessor", &idx_acc);
    if (r == CG_OK) r = get_index(G, po, "material", path, 0, arr_len(G->materials), "material", &p->material);
    if (r == CG_OK) r = get_typed(G, po, "extensions", CG_JSON_OBJECT, path, &exts);
    if (r == CG_OK && exts) r = get_typed(G, exts, "KHR_draco_mesh_compression", CG_JSON_OBJECT, path, &draco);
    if (r != CG_OK) return r;
    /* every attribute reference must be a valid accessor, used or not */
    for (uint32_t k = 0; k < attrs->len; k++) {
        const cg_json_value *m = cg_json_at(&G->doc, attrs, k);
        uint32_t ai;
        if ((r = get_index(G, attrs, cg_json_key(&G->doc, m), ap, 1, arr_len(G->accessors), "accessor", &ai)) != CG_OK)
            return r;
    }
    if (mode < 4 || !cg_json_get(&G->doc, attrs, "POSITION")) return CG_OK; /* points, lines: skipped */
    if (draco) {
        if ((r = decode_draco(G, draco, attrs, path, p)) != CG_OK) return r;
        if (mode != 4) return gfail(G, CG_ERR_PARSE, "%s.mode: Draco primitives must be TRIANGLES", path);
        return CG_OK;
    }

    float **dst[4] = {&p->pos, &p->nrm, &p->uv, &p->col};
    for (int s = 0; s < 4; s++) {
        uint32_t ai;
        gacc a;
        if ((r = get_index(G, attrs, sem_names[s], ap, 0, arr_len(G->accessors), "accessor", &ai)) != CG_OK) return r;
        if (ai == NONE) continue;
        if ((r = acc_open(G, ai, &a)) != CG_OK) return r;
        if (!attr_type_ok(G, s, &a))
            return gfail(G, CG_ERR_PARSE, "%s.%s: accessors[%u] has componentType %u%s with %u components, not allowed"
                         " for %s", ap, sem_names[s], ai, a.ctype, a.normalized ? " normalized" : "", a.ncomp,
                         sem_names[s]);
        if (s == SEM_POS) p->nv = a.count;
        else if (a.count != p->nv)
            return gfail(G, CG_ERR_PARSE, "%s.%s: accessors[%u].count %u differs from POSITION's %u", ap, sem_names[s],
                         ai, a.count, p->nv);
        if (share) continue; /* decoded with the primitive shared */
        float *v = cg_alloc_big((size_t)a.count * a.ncomp * sizeof(float));
        if (!v) return nomem(G);
        *dst[s] = v;
        if ((r = acc_floats(G, &a, v)) != CG_OK) return r;
        char ep[160];
        snprintf(ep, sizeof ep, "%s.%s (accessors[%u])", ap, sem_names[s], ai);
        if ((r = check_finite(G, v, (size_t)a.count * a.ncomp, ep, s == SEM_POS && G->opt && G->opt->allow_nonfinite))
            != CG_OK)
            return r;
        if (s == SEM_COL && a.ncomp == 3) { /* RGB -> RGBA, in place from the back */
            float *c = realloc(v, (size_t)a.count * 4 * sizeof(float));
            if (!c) return nomem(G);
            *dst[s] = c;
            for (uint32_t i = a.count; i-- > 0;) {
                c[4 * i + 3] = 1.0f;
                c[4 * i + 2] = c[3 * i + 2], c[4 * i + 1] = c[3 * i + 1], c[4 * i] = c[3 * i];
            }
        }
    }

    uint32_t *idx, n = p->nv;
    if (idx_acc != NONE) {
        gacc a;
        if ((r = acc_open(G, idx_acc, &a)) != CG_OK) return r;
        if (a.ncomp != 1 || (a.ctype != GL_UBYTE && a.ctype != GL_USHORT && a.ctype != GL_UINT) || a.normalized)
            return gfail(G, CG_ERR_PARSE, "%s.indices: accessors[%u] must be SCALAR unsigned byte/short/int", path,
                         idx_acc);
        if (a.has_view_stride)
            return gfail(G, CG_ERR_PARSE, "%s.indices: accessors[%u]'s bufferView must not have a byteStride", path,
                         idx_acc);
        n = a.count;
        if (!(idx = malloc((size_t)n * sizeof *idx))) return nomem(G);
        if ((r = acc_indices(G, &a, idx)) != CG_OK) {
            free(idx);
            return r;
        }
        for (uint32_t i = 0; i < n; i++)
            if (idx[i] >= p->nv) {
                uint32_t bad = idx[i];
                free(idx);
                return gfail(G, CG_ERR_PARSE, "%s.indices: accessors[%u] element %u is %u, out of range (%u vertices)",
                             path, idx_acc, i, bad, p->nv);
            }
    } else {
        if (!(idx = malloc((size_t)(n ? n : 1) * sizeof *idx))) return nomem(G);
        for (uint32_t i = 0; i < n; i++) idx[i] = i;
    }
    r = make_triangles(G, idx_acc != NONE ? path : ap, mode, idx, n, p);
    free(idx);
    if (r != CG_OK || !share || !p->ntri) return r;
    uint32_t *t = realloc(share->tri, ((size_t)share->ntri + p->ntri) * 3 * sizeof *t);
    if (!t) return nomem(G);
    memcpy(t + 3 * (size_t)share->ntri, p->tri, (size_t)p->ntri * 3 * sizeof *t);
    share->tri = t, share->ntri += p->ntri;
    free(p->tri), p->tri = NULL, p->ntri = 0;
    return CG_OK;
}

static cg_result decode_mesh(gltf *G, uint32_t mi) {
    gmesh *gm = &G->mesh[mi];
    if (gm->decoded) return CG_OK;
    gm->decoded = 1;
    char path[40];
    const cg_json_value *mo, *prims;
    snprintf(path, sizeof path, "meshes[%u]", mi);
    cg_result r = element(G, G->meshes, "meshes", mi, &mo);
    if (r == CG_OK) r = get_typed(G, mo, "primitives", CG_JSON_ARRAY, path, &prims);
    if (r == CG_OK && (!prims || !prims->len)) r = gfail(G, CG_ERR_PARSE, "%s.primitives: missing or empty", path);
    if (r != CG_OK) return r;
    if (!(gm->prims = calloc(prims->len, sizeof *gm->prims))) return nomem(G);
    gm->nprims = prims->len;
    /* the distinct attribute sets seen so far (few: usually one) */
    gshare_key *keys = malloc((size_t)prims->len * sizeof *keys);
    uint32_t *lead = malloc((size_t)prims->len * sizeof *lead), nkeys = 0;
    if (!keys || !lead) { free(keys), free(lead); return nomem(G); }
    for (uint32_t i = 0; i < prims->len && r == CG_OK; i++) {
        const cg_json_value *po = cg_json_at(&G->doc, prims, i);
        gshare_key k;
        gprim *share = NULL;
        int can = share_key(G, po, &k);
        for (uint32_t j = 0; can && j < nkeys && !share; j++)
            if (!memcmp(&keys[j], &k, sizeof k)) share = &gm->prims[lead[j]];
        r = decode_prim(G, mi, i, po, &gm->prims[i], share);
        if (r == CG_OK && can && !share && gm->prims[i].pos) keys[nkeys] = k, lead[nkeys++] = i;
    }
    free(keys), free(lead);
    return r;
}

/* ---- scene graph ----------------------------------------------------------------- */

static cg_result node_matrix(gltf *G, const cg_json_value *no, const char *path, cg_mat4 *m) {
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    int hm, ht, hr, hs;
    cg_result r = get_numbers(G, no, "matrix", path, 16, m->m, &hm);
    if (r == CG_OK) r = get_numbers(G, no, "translation", path, 3, t, &ht);
    if (r == CG_OK) r = get_numbers(G, no, "rotation", path, 4, q, &hr);
    if (r == CG_OK) r = get_numbers(G, no, "scale", path, 3, s, &hs);
    if (r != CG_OK) return r;
    if (hm && (ht || hr || hs))
        return gfail(G, CG_ERR_PARSE, "%s: has both matrix and translation/rotation/scale", path);
    if (hm) return CG_OK;
    if (!cg_quat_normalize(q)) return gfail(G, CG_ERR_PARSE, "%s.rotation: zero quaternion", path);
    *m = cg_mat4_trs(t, q, s);
    return CG_OK;
}

static cg_result add_instance(gltf *G, const cg_mat4 *m, uint32_t mesh, uint32_t node) {
    cg_result r = decode_mesh(G, mesh);
    if (r != CG_OK) return r;
    uint64_t nv = 0, nt = 0;
    for (uint32_t p = 0; p < G->mesh[mesh].nprims; p++)
        if (G->mesh[mesh].prims[p].ntri) nv += G->mesh[mesh].prims[p].nv, nt += G->mesh[mesh].prims[p].ntri;
    if (!nt) return CG_OK; /* points and lines only: nothing to place */
    G->total_nv += nv, G->total_nt += nt;
    if (G->total_nv >= UINT32_MAX || G->total_nt >= UINT32_MAX / 3)
        return gfail(G, CG_ERR_UNSUPPORTED, "meshes[%u]: with this instance the flattened scene exceeds 2^32 vertices "
                     "or corners", mesh);
    if (G->ninst == G->cinst) {
        uint32_t c = G->cinst ? 2 * G->cinst : 16;
        ginst *g = realloc(G->inst, (size_t)c * sizeof *g);
        if (!g) return nomem(G);
        G->inst = g, G->cinst = c;
    }
    ginst *in = &G->inst[G->ninst++];
    in->m = *m;
    in->mesh = mesh, in->node = node;
    return CG_OK;
}

/* The spec wants the nodes to form disjoint trees, but exporters (Draco's
 * test data among them) instance a subtree by listing it as the child of
 * several nodes.  So the hierarchy is walked as a DAG, every path being one
 * instance; a cycle, a depth above GLTF_MAX_DEPTH or more than
 * GLTF_MAX_VISITS node visits (an exponential DAG) is an error. */
#define GLTF_MAX_DEPTH 1024
#define GLTF_MAX_VISITS 4000000u

typedef struct gwalk {
    uint8_t *on_path;
    uint64_t visits;
} gwalk;

static cg_result walk_node(gltf *G, gwalk *W, uint32_t i, const cg_mat4 *parent, int depth, const char *from) {
    char np[48];
    const cg_json_value *no, *ch;
    cg_mat4 local, world;
    uint32_t nn = arr_len(G->nodes), mesh;
    snprintf(np, sizeof np, "nodes[%u]", i);
    if (W->on_path[i]) return gfail(G, CG_ERR_PARSE, "%s: node %u is its own ancestor (cycle)", from, i);
    if (depth >= GLTF_MAX_DEPTH) return gfail(G, CG_ERR_PARSE, "%s: node hierarchy deeper than %d", from, depth);
    if (++W->visits > GLTF_MAX_VISITS)
        return gfail(G, CG_ERR_UNSUPPORTED, "%s: more than %u node instances", from, GLTF_MAX_VISITS);
    cg_result r = element(G, G->nodes, "nodes", i, &no);
    if (r == CG_OK) r = node_matrix(G, no, np, &local);
    if (r == CG_OK) r = get_index(G, no, "mesh", np, 0, arr_len(G->meshes), "mesh", &mesh);
    if (r == CG_OK) r = get_typed(G, no, "children", CG_JSON_ARRAY, np, &ch);
    if (r != CG_OK) return r;
    world = parent ? cg_mat4_mul(parent, &local) : local;
    if (mesh != NONE && (r = add_instance(G, &world, mesh, i)) != CG_OK) return r;
    W->on_path[i] = 1;
    for (uint32_t k = 0; ch && k < ch->len && r == CG_OK; k++) {
        const cg_json_value *e = cg_json_at(&G->doc, ch, k);
        char cp[80];
        snprintf(cp, sizeof cp, "%s.children[%u]", np, k);
        if (!is_index(e, nn))
            r = gfail(G, CG_ERR_PARSE, "%s: not a node index (%u nodes)", cp, nn);
        else
            r = walk_node(G, W, (uint32_t)e->num, &world, depth + 1, cp);
    }
    W->on_path[i] = 0;
    return r;
}

static cg_result walk_scene(gltf *G, const cg_json_value *scene, uint32_t si) {
    uint32_t nn = arr_len(G->nodes);
    const cg_json_value *roots;
    char path[48];
    gwalk W = {calloc((size_t)nn + 1, 1), 0};
    if (!W.on_path) return nomem(G);
    snprintf(path, sizeof path, "scenes[%u]", si);
    cg_result r = get_typed(G, scene, "nodes", CG_JSON_ARRAY, path, &roots);
    for (uint32_t k = 0; r == CG_OK && roots && k < roots->len; k++) {
        const cg_json_value *e = cg_json_at(&G->doc, roots, k);
        char rp[80];
        snprintf(rp, sizeof rp, "%s.nodes[%u]", path, k);
        if (!is_index(e, nn))
            r = gfail(G, CG_ERR_PARSE, "%s: not a node index (%u nodes)", rp, nn);
        else
            r = walk_node(G, &W, (uint32_t)e->num, NULL, 0, rp);
    }
    free(W.on_path);
    return r;
}

/* ---- flattening -------------------------------------------------------------------- */

static const char *name_of(gltf *G, const cg_json_value *arr, uint32_t i) {
    const cg_json_value *o = cg_json_at(&G->doc, arr, i);
    return cg_json_str(&G->doc, cg_json_get(&G->doc, o, "name"));
}

static cg_result flatten(gltf *G, cg_mesh *out) {
    uint64_t nv = 0, nt = 0;
    unsigned attrs = 0;
    int any_material = 0;
    for (uint32_t k = 0; k < G->ninst; k++) {
        const gmesh *gm = &G->mesh[G->inst[k].mesh];
        for (uint32_t p = 0; p < gm->nprims; p++) {
            const gprim *pr = &gm->prims[p];
            if (!pr->ntri) continue;
            nv += pr->nv, nt += pr->ntri;
            attrs |= (pr->nrm ? CG_ATTR_NORMAL : 0) | (pr->uv ? CG_ATTR_UV : 0) | (pr->col ? CG_ATTR_COLOR : 0);
            any_material |= pr->material != NONE;
        }
    }
    if (nv >= UINT32_MAX || nt >= UINT32_MAX / 3)
        return gfail(G, CG_ERR_UNSUPPORTED, "the flattened scene has %llu vertices and %llu triangles: too many",
                     (unsigned long long)nv, (unsigned long long)nt);
    if (!nt && G->ninst == 0) return CG_OK; /* no mesh in the scene: an empty mesh (cg writes one so) */
    if (!nt) return gfail(G, CG_ERR_PARSE, "no triangles in the scene (points, lines or empty meshes only)");
    cg_result r = cg_mesh_alloc(out, (uint32_t)nv, attrs, (uint32_t)nt, (uint32_t)(3 * nt), 0, G->err);
    if (r != CG_OK) return r;
    out->group = malloc((size_t)nt * sizeof *out->group);
    if (any_material) out->material = malloc((size_t)nt * sizeof *out->material);
    if (!out->group || (any_material && !out->material)) return nomem(G);
    uint32_t v0 = 0, t0 = 0;
    for (uint32_t k = 0; k < G->ninst; k++) {
        const ginst *in = &G->inst[k];
        const gmesh *gm = &G->mesh[in->mesh];
        const double *m = in->m.m;
        double nm[9]; /* column-major */
        int flip = cg_mat4_inverse_transpose3(&in->m, nm) < 0;
        /* untransformed normals are kept bit for bit (a round trip must not renormalise them) */
        int linear_id = m[0] == 1 && m[1] == 0 && m[2] == 0 && m[4] == 0 && m[5] == 1 && m[6] == 0 && m[8] == 0 &&
                        m[9] == 0 && m[10] == 1;
        char gname[32];
        const char *gn = name_of(G, G->nodes, in->node);
        if (!gn && in->node != NONE) gn = name_of(G, G->meshes, in->mesh);
        if (!gn) snprintf(gname, sizeof gname, in->node != NONE ? "node%u" : "mesh%u",
                          in->node != NONE ? in->node : in->mesh), gn = gname;
        uint32_t group = cg_names_intern(&out->group_names, &out->ngroup_names, gn, strlen(gn));
        if (group == UINT32_MAX) return nomem(G);
        for (uint32_t p = 0; p < gm->nprims; p++) {
            const gprim *pr = &gm->prims[p];
            if (!pr->ntri) continue;
            uint32_t mat = 0;
            if (any_material) {
                char mname[32];
                const char *mn = pr->material != NONE ? name_of(G, G->materials, pr->material) : "default";
                if (!mn) snprintf(mname, sizeof mname, "material%u", pr->material), mn = mname;
                if ((mat = cg_names_intern(&out->material_names, &out->nmaterial_names, mn, strlen(mn))) == UINT32_MAX)
                    return nomem(G);
            }
            for (uint32_t i = 0; i < pr->nv; i++) {
                const float *s = pr->pos + 3 * (size_t)i;
                float *d = out->pos + 3 * (size_t)(v0 + i);
                for (int c = 0; c < 3; c++)
                    d[c] = (float)(m[c] * s[0] + m[4 + c] * s[1] + m[8 + c] * s[2] + m[12 + c]);
                if (!(G->opt && G->opt->allow_nonfinite) && !(cg_finite_f32(d[0]) && cg_finite_f32(d[1]) &&
                                                              cg_finite_f32(d[2])))
                    return gfail(G, CG_ERR_PARSE, "nodes[%u]: the transform makes vertex %u of meshes[%u] non-finite",
                                 in->node, i, in->mesh);
                if (out->nrm) {
                    float *dn = out->nrm + 3 * (size_t)(v0 + i);
                    if (!pr->nrm) { dn[0] = dn[1] = dn[2] = 0.0f; }
                    else if (linear_id) { memcpy(dn, pr->nrm + 3 * (size_t)i, 3 * sizeof(float)); }
                    else {
                        const float *sn = pr->nrm + 3 * (size_t)i;
                        double x = nm[0] * sn[0] + nm[3] * sn[1] + nm[6] * sn[2];
                        double y = nm[1] * sn[0] + nm[4] * sn[1] + nm[7] * sn[2];
                        double z = nm[2] * sn[0] + nm[5] * sn[1] + nm[8] * sn[2];
                        double l = sqrt(x * x + y * y + z * z);
                        if (l > 0) x /= l, y /= l, z /= l;
                        dn[0] = (float)x, dn[1] = (float)y, dn[2] = (float)z;
                        if (!(cg_finite_f32(dn[0]) && cg_finite_f32(dn[1]) && cg_finite_f32(dn[2])))
                            return gfail(G, CG_ERR_PARSE, "nodes[%u]: the transform makes normal %u of meshes[%u] "
                                         "non-finite", in->node, i, in->mesh);
                    }
                }
                if (out->uv) {
                    float *du = out->uv + 2 * (size_t)(v0 + i);
                    if (pr->uv) du[0] = pr->uv[2 * (size_t)i], du[1] = 1.0f - pr->uv[2 * (size_t)i + 1];
                    else du[0] = du[1] = 0.0f;
                }
                if (out->col) {
                    float *dc = out->col + 4 * (size_t)(v0 + i);
                    if (pr->col) memcpy(dc, pr->col + 4 * (size_t)i, 4 * sizeof(float));
                    else dc[0] = dc[1] = dc[2] = dc[3] = 1.0f;
                }
            }
            for (uint32_t t = 0; t < pr->ntri; t++) {
                uint32_t *d = out->corners + 3 * (size_t)(t0 + t);
                const uint32_t *s = pr->tri + 3 * (size_t)t;
                d[0] = v0 + s[0];
                d[1] = v0 + s[flip ? 2 : 1];
                d[2] = v0 + s[flip ? 1 : 2];
                out->group[t0 + t] = group;
                if (out->material) out->material[t0 + t] = mat;
            }
            v0 += pr->nv;
            t0 += pr->ntri;
        }
    }
    return CG_OK;
}

/* ---- top level ----------------------------------------------------------------------- */

/* The GLB container: JSON chunk and optional BIN chunk. */
static cg_result glb_chunks(gltf *G, const uint8_t *buf, size_t n, const uint8_t **json, size_t *njson) {
    if (n < 12) return gfail(G, CG_ERR_PARSE, "byte 0: truncated GLB header (%zu bytes, 12 needed)", n);
    uint32_t version = cg_load_u32le(buf + 4), length = cg_load_u32le(buf + 8);
    if (version != 2) return gfail(G, CG_ERR_UNSUPPORTED, "byte 4: GLB version %u (only 2 is supported)", version);
    if (length > n)
        return gfail(G, CG_ERR_PARSE, "byte 8: GLB length %u but the input has %zu bytes (truncated)", length, n);
    if (length < n) return gfail(G, CG_ERR_PARSE, "byte %u: %zu bytes after the end of the GLB", length, n - length);
    *json = NULL;
    size_t off = 12;
    for (uint32_t k = 0; off < length; k++) {
        if (length - off < 8) return gfail(G, CG_ERR_PARSE, "byte %zu: truncated chunk header", off);
        uint32_t clen = cg_load_u32le(buf + off), type = cg_load_u32le(buf + off + 4);
        if (clen > length - off - 8)
            return gfail(G, CG_ERR_PARSE, "byte %zu: chunk %u length %u runs past the end of the GLB (%u bytes)", off, k,
                         clen, length);
        const uint8_t *d = buf + off + 8;
        if (k == 0) {
            if (type != GLB_JSON) return gfail(G, CG_ERR_PARSE, "byte %zu: the first chunk is not JSON", off + 4);
            /* the spec pads with spaces; some exporters pad with NULs: tolerate those only */
            size_t k = clen;
            while (k && d[k - 1] == 0) k--;
            *json = d, *njson = k;
        } else if (type == GLB_BIN) {
            if (k != 1) return gfail(G, CG_ERR_PARSE, "byte %zu: BIN chunk must be the second chunk", off + 4);
            G->bin = d, G->nbin = clen;
        } else if (type == GLB_JSON) {
            return gfail(G, CG_ERR_PARSE, "byte %zu: a second JSON chunk", off + 4);
        } /* other chunk types are skipped, as the spec says */
        off += 8 + (size_t)clen;
    }
    if (!*json) return gfail(G, CG_ERR_PARSE, "byte 12: no JSON chunk");
    return CG_OK;
}

/* asset.version and the required extensions. */
static cg_result check_asset(gltf *G) {
    const cg_json_value *asset, *ver, *req, *used;
    cg_result r = get_typed(G, G->root, "asset", CG_JSON_OBJECT, "(root)", &asset);
    if (r == CG_OK && !asset) r = gfail(G, CG_ERR_PARSE, "asset: missing (required)");
    if (r == CG_OK) r = get_typed(G, asset, "version", CG_JSON_STRING, "asset", &ver);
    if (r == CG_OK && !ver) r = gfail(G, CG_ERR_PARSE, "asset.version: missing (required)");
    if (r != CG_OK) return r;
    const char *v = cg_json_str(&G->doc, ver);
    if (v[0] != '2' || v[1] != '.')
        return gfail(G, CG_ERR_UNSUPPORTED, "asset.version: '%.20s' (only glTF 2.x is supported)", v);
    if ((r = get_typed(G, G->root, "extensionsUsed", CG_JSON_ARRAY, "(root)", &used)) != CG_OK) return r;
    for (uint32_t i = 0; used && i < used->len; i++) {
        const char *e = cg_json_str(&G->doc, cg_json_at(&G->doc, used, i));
        if (e && !strcmp(e, "KHR_mesh_quantization")) G->quantized = 1;
    }
    if ((r = get_typed(G, G->root, "extensionsRequired", CG_JSON_ARRAY, "(root)", &req)) != CG_OK) return r;
    for (uint32_t i = 0; req && i < req->len; i++) {
        const char *e = cg_json_str(&G->doc, cg_json_at(&G->doc, req, i));
        if (!e) return gfail(G, CG_ERR_PARSE, "extensionsRequired[%u]: must be a string", i);
        /* geometry-neutral (materials, textures, lights) or implemented here */
        int ok = !strcmp(e, "KHR_draco_mesh_compression") || !strcmp(e, "KHR_mesh_quantization") ||
                 !strncmp(e, "KHR_materials_", 14) || !strncmp(e, "KHR_texture_", 12) ||
                 !strncmp(e, "EXT_texture_", 12) || !strcmp(e, "KHR_lights_punctual");
        if (!strcmp(e, "KHR_mesh_quantization")) G->quantized = 1;
        if (!ok) return gfail(G, CG_ERR_UNSUPPORTED, "extensionsRequired[%u]: extension %.60s is not supported", i, e);
    }
    return CG_OK;
}

static void gltf_free(gltf *G) {
    uint32_t nb = arr_len(G->buffers), nm = arr_len(G->meshes);
    for (uint32_t i = 0; G->bufs && i < nb; i++)
        if (G->bufs[i].owned) cg_file_release(G->bufs[i].owned, G->bufs[i].owned_size, G->bufs[i].mapped);
    for (uint32_t i = 0; G->mesh && i < nm; i++) {
        for (uint32_t p = 0; p < G->mesh[i].nprims; p++) prim_free(&G->mesh[i].prims[p]);
        free(G->mesh[i].prims);
    }
    free(G->bufs);
    free(G->mesh);
    free(G->inst);
    cg_json_free(&G->doc);
}

/* Container, JSON, asset and the top-level arrays: everything before the
 * scene is walked (shared by the flattening reader and cg__gltf_open). */
static cg_result gltf_begin(gltf *G, const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                            cg_error *err, const cg_json_value **scenes) {
    memset(G, 0, sizeof *G);
    G->src = src, G->err = err, G->opt = opt, G->input_size = n;
    const uint8_t *json = buf;
    size_t njson = n, base = 0;
    cg_result r = CG_OK;
    *scenes = NULL;
    if (n >= 4 && !memcmp(buf, "glTF", 4)) {
        if ((r = glb_chunks(G, buf, n, &json, &njson)) != CG_OK) return r;
        base = (size_t)(json - buf);
    }
    if ((r = cg_json_parse(json, njson, src, base, &G->doc, err)) != CG_OK) return r;
    G->root = cg_json_root(&G->doc);
    if (G->root->type != CG_JSON_OBJECT) r = gfail(G, CG_ERR_PARSE, "(root): must be an object");
    if (r == CG_OK) r = check_asset(G);
    if (r == CG_OK) r = top_array(G, "buffers", &G->buffers);
    if (r == CG_OK) r = top_array(G, "bufferViews", &G->views);
    if (r == CG_OK) r = top_array(G, "accessors", &G->accessors);
    if (r == CG_OK) r = top_array(G, "meshes", &G->meshes);
    if (r == CG_OK) r = top_array(G, "nodes", &G->nodes);
    if (r == CG_OK) r = top_array(G, "materials", &G->materials);
    if (r == CG_OK) r = top_array(G, "scenes", scenes);
    if (r != CG_OK) return r;
    G->bufs = calloc(arr_len(G->buffers) + 1, sizeof *G->bufs);
    G->mesh = calloc(arr_len(G->meshes) + 1, sizeof *G->mesh);
    if (!G->bufs || !G->mesh) return nomem(G);
    return CG_OK;
}

cg_result cg_read_gltf_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                            cg_mesh *out, cg_error *err) {
    gltf G;
    const cg_json_value *scenes = NULL;
    cg_mesh_init(out);
    cg_result r = gltf_begin(&G, buf, n, src, opt, err, &scenes);
    if (r != CG_OK) goto fail;
    if (arr_len(scenes)) {
        uint32_t si;
        const cg_json_value *so;
        if ((r = get_index(&G, G.root, "scene", "(root)", 0, arr_len(scenes), "scene", &si)) != CG_OK) goto fail;
        if (si == NONE) si = 0;
        if ((r = element(&G, scenes, "scenes", si, &so)) != CG_OK) goto fail;
        if ((r = walk_scene(&G, so, si)) != CG_OK) goto fail;
    } else {
        const cg_mat4 id = cg_mat4_identity();
        for (uint32_t i = 0; i < arr_len(G.meshes); i++)
            if ((r = add_instance(&G, &id, i, NONE)) != CG_OK) goto fail;
    }
    if ((r = flatten(&G, out)) != CG_OK) goto fail;
    gltf_free(&G);
    return CG_OK;
fail:
    cg_mesh_free(out);
    gltf_free(&G);
    return r;
}

/* ---- the pieces, for the scene graph reader (io_gltf_internal.h) ---------------------- */

struct cg__gltf {
    gltf G;
    const cg_json_value *scenes;
};

cg_result cg__gltf_open(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt, cg__gltf **out,
                        cg_error *err) {
    cg__gltf *g = calloc(1, sizeof *g);
    *out = NULL;
    if (!g) return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", src);
    cg_result r = gltf_begin(&g->G, buf, n, src, opt, err, &g->scenes);
    if (r != CG_OK) {
        cg__gltf_close(g);
        return r;
    }
    *out = g;
    return CG_OK;
}

void cg__gltf_close(cg__gltf *g) {
    if (!g) return;
    gltf_free(&g->G);
    free(g);
}

uint32_t cg__gltf_nnodes(const cg__gltf *g) { return arr_len(g->G.nodes); }
uint32_t cg__gltf_nmeshes(const cg__gltf *g) { return arr_len(g->G.meshes); }
const char *cg__gltf_mesh_name(cg__gltf *g, uint32_t i) { return name_of(&g->G, g->G.meshes, i); }

cg_result cg__gltf_get_node(cg__gltf *g, uint32_t i, cg__gltf_node *out) {
    gltf *G = &g->G;
    char np[48];
    const cg_json_value *no, *ch, *nm;
    cg_mat4 m;
    int hm, ht, hr, hs;
    memset(out, 0, sizeof *out);
    snprintf(np, sizeof np, "nodes[%u]", i);
    cg_result r = element(G, G->nodes, "nodes", i, &no);
    if (r == CG_OK) r = node_matrix(G, no, np, &m); /* validates matrix / TRS and the quaternion */
    if (r == CG_OK) r = get_index(G, no, "mesh", np, 0, arr_len(G->meshes), "mesh", &out->mesh);
    if (r == CG_OK) r = get_typed(G, no, "children", CG_JSON_ARRAY, np, &ch);
    if (r == CG_OK) r = get_typed(G, no, "name", CG_JSON_STRING, np, &nm);
    if (r != CG_OK) return r;
    out->t[0] = out->t[1] = out->t[2] = 0, out->r[0] = out->r[1] = out->r[2] = 0, out->r[3] = 1;
    out->s[0] = out->s[1] = out->s[2] = 1;
    get_numbers(G, no, "matrix", np, 16, out->matrix, &hm); /* checked by node_matrix */
    get_numbers(G, no, "translation", np, 3, out->t, &ht);
    get_numbers(G, no, "rotation", np, 4, out->r, &hr);
    get_numbers(G, no, "scale", np, 3, out->s, &hs);
    cg_quat_normalize(out->r);
    out->has_matrix = hm;
    out->name = cg_json_str(&G->doc, nm);
    out->nchildren = ch ? ch->len : 0;
    if (!(out->children = malloc(((size_t)out->nchildren + 1) * sizeof *out->children))) return nomem(G);
    for (uint32_t k = 0; k < out->nchildren; k++) {
        const cg_json_value *e = cg_json_at(&G->doc, ch, k);
        if (!is_index(e, arr_len(G->nodes))) {
            free(out->children), out->children = NULL;
            return gfail(G, CG_ERR_PARSE, "%s.children[%u]: not a node index (%u nodes)", np, k, arr_len(G->nodes));
        }
        out->children[k] = (uint32_t)e->num;
    }
    return CG_OK;
}

cg_result cg__gltf_roots(cg__gltf *g, uint32_t **roots, uint32_t *nroots) {
    gltf *G = &g->G;
    *roots = NULL, *nroots = 0;
    if (!arr_len(g->scenes)) return CG_OK;
    uint32_t si, nn = arr_len(G->nodes);
    const cg_json_value *so, *ra;
    char path[48];
    cg_result r = get_index(G, G->root, "scene", "(root)", 0, arr_len(g->scenes), "scene", &si);
    if (r != CG_OK) return r;
    if (si == NONE) si = 0;
    snprintf(path, sizeof path, "scenes[%u]", si);
    if ((r = element(G, g->scenes, "scenes", si, &so)) != CG_OK) return r;
    if ((r = get_typed(G, so, "nodes", CG_JSON_ARRAY, path, &ra)) != CG_OK) return r;
    uint32_t n = ra ? ra->len : 0;
    if (!(*roots = malloc(((size_t)n + 1) * sizeof **roots))) return nomem(G);
    for (uint32_t k = 0; k < n; k++) {
        const cg_json_value *e = cg_json_at(&G->doc, ra, k);
        if (!is_index(e, nn)) {
            free(*roots), *roots = NULL;
            return gfail(G, CG_ERR_PARSE, "%s.nodes[%u]: not a node index (%u nodes)", path, k, nn);
        }
        (*roots)[k] = (uint32_t)e->num;
    }
    *nroots = n;
    return CG_OK;
}

int cg__gltf_has_scenes(const cg__gltf *g) { return arr_len(g->scenes) > 0; }

cg_result cg__gltf_mesh(cg__gltf *g, uint32_t mi, cg_mesh *out) {
    gltf *G = &g->G;
    const cg_mat4 id = cg_mat4_identity();
    cg_mesh_init(out);
    if (mi >= arr_len(G->meshes)) return gfail(G, CG_ERR_INVALID, "meshes[%u]: out of range", mi);
    G->ninst = 0, G->total_nv = 0, G->total_nt = 0;
    cg_result r = add_instance(G, &id, mi, NONE);
    if (r == CG_OK) r = flatten(G, out);
    G->ninst = 0;
    if (r != CG_OK) {
        cg_mesh_free(out);
        return r;
    }
    /* no group: the scene names instances by their nodes */
    if (out->group) {
        free(out->group), out->group = NULL;
        for (uint32_t k = 0; k < out->ngroup_names; k++) free(out->group_names[k]);
        free(out->group_names), out->group_names = NULL, out->ngroup_names = 0;
    }
    return CG_OK;
}

cg_result cg_read_gltf(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_gltf_opts(buf, n, src, NULL, out, err);
}

int cg_probe_gltf(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    if (n >= 12 && !memcmp(buf, "glTF", 4) && cg_load_u32le(buf + 4) == 2) return 100;
    size_t i = 0;
    while (i < n && (buf[i] == ' ' || buf[i] == '\t' || buf[i] == '\r' || buf[i] == '\n')) i++;
    if (i >= n || buf[i] != '{') return 0;
    /* a JSON object with an "asset" member: look in the first 1 MiB */
    size_t k = n < (1u << 20) ? n : (1u << 20);
    for (const uint8_t *p = buf; (p = memchr(p, '"', k - (size_t)(p - buf))) != NULL; p++)
        if ((size_t)(buf + k - p) >= 7 && !memcmp(p, "\"asset\"", 7)) return 80;
    return 0;
}

/* ---- writer ---------------------------------------------------------------------------- */

/* One mesh, one node, one TRIANGLES primitive: POSITION (with the min/max
 * the spec requires), NORMAL, TEXCOORD_0 (v flipped back), COLOR_0 (float
 * RGBA) as present and not dropped by the options, and indices (uint16 when
 * every index fits, else uint32).  Polygons are fan-triangulated; groups
 * and materials are not written.  The BIN data is the GLB's second chunk
 * (glb) or a base64 data: URI (gltf).  glTF wants unit normals (the
 * validator's ACCESSOR_VECTOR3_NON_UNIT is an error): each is normalised
 * (kept bit for bit when already unit to 1e-5), and a zero one replaced by the area-weighted normal of the
 * vertex's triangles (+z for a vertex no triangle with area uses).  Dropped
 * attributes are welded away first (cg__write_mesh).  An empty mesh is a
 * scene without nodes (no buffer); vertices without triangles are an error.
 * Under opt->tristrips the index list's runs are the primitives instead
 * (TRIANGLE_STRIP, or TRIANGLE_FAN with opt->trifans), one accessor each
 * into one index bufferView. */
static cg_result write_gltf_mesh(const cg_mesh *m, FILE *f, const cg_write_options *opt, int binary, cg_error *err);

static cg_result write_gltf(const cg_mesh *m, FILE *f, const cg_write_options *opt, int binary, cg_error *err) {
    if (opt && opt->draco && opt->tristrips)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "glTF writer: Draco compresses triangle lists, not strips or fans");
    if (opt && opt->tristrips) return write_gltf_mesh(m, f, opt, binary, err); /* its indices are the mesh's */
    cg_mesh tmp;
    const cg_mesh *use;
    cg_result r = cg__write_mesh(m, opt, 0, &tmp, &use, err);
    if (r == CG_OK && opt && opt->draco && (use->nv || use->nf)) r = cg__write_gltf_draco(use, f, opt, binary, err);
    else if (r == CG_OK) r = write_gltf_mesh(use, f, opt, binary, err);
    cg_mesh_free(&tmp);
    return r;
}

/* Unit normals for the nv vertices into out (3 floats each), from nrm where
 * it has a usable direction, else from the triangles tris[0..3nt). */
static void unit_normals(const cg_mesh *m, const uint32_t *tris, uint32_t nt, float *out) {
    uint32_t bad = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const float *n = m->nrm + 3 * v;
        double x = n[0], y = n[1], z = n[2], l = sqrt(x * x + y * y + z * z);
        if (fabs(l - 1) <= 1e-5) { /* unit already (to float rounding): kept bit for bit */
            memcpy(out + 3 * v, n, 3 * sizeof *n);
        } else if (l > 1e-30 && isfinite(l)) {
            out[3 * v] = (float)(x / l), out[3 * v + 1] = (float)(y / l), out[3 * v + 2] = (float)(z / l);
        } else {
            out[3 * v] = out[3 * v + 1] = out[3 * v + 2] = NAN; /* to compute */
            bad++;
        }
    }
    if (!bad) return;
    double *acc = calloc(3 * (size_t)m->nv, sizeof *acc);
    for (size_t t = 0; acc && t < nt; t++) {
        const uint32_t *c = tris + 3 * t;
        const float *a = m->pos + 3 * (size_t)c[0], *b = m->pos + 3 * (size_t)c[1], *d = m->pos + 3 * (size_t)c[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        for (int k = 0; k < 3; k++)
            if (isnan(out[3 * (size_t)c[k]]))
                for (int j = 0; j < 3; j++) acc[3 * (size_t)c[k] + j] += cr[j];
    }
    for (size_t v = 0; v < m->nv; v++) {
        if (!isnan(out[3 * v])) continue;
        double x = acc ? acc[3 * v] : 0, y = acc ? acc[3 * v + 1] : 0, z = acc ? acc[3 * v + 2] : 0;
        double l = sqrt(x * x + y * y + z * z);
        if (l > 1e-300 && isfinite(l)) out[3 * v] = (float)(x / l), out[3 * v + 1] = (float)(y / l), out[3 * v + 2] = (float)(z / l);
        else out[3 * v] = 0.0f, out[3 * v + 1] = 0.0f, out[3 * v + 2] = 1.0f;
    }
    free(acc);
}

void cg__gltf_unit_normals(const cg_mesh *m, const uint32_t *tris, uint32_t nt, float *out) {
    unit_normals(m, tris, nt, out);
}

static cg_result write_gltf_mesh(const cg_mesh *m, FILE *f, const cg_write_options *opt, int binary, cg_error *err) {
    static const cg_write_options none = {0};
    if (!opt) opt = &none;
    const int wn = m->nrm && !opt->no_normals, wt = m->uv && !opt->no_uvs, wc = m->col && !opt->no_colors;
    uint32_t *tris = NULL, nt = 0;
    char *json = NULL;
    size_t njson = 0;
    uint8_t *bin = NULL;
    uint64_t *run = NULL;
    cg_result r = cg_mesh_triangle_list(m, &tris, NULL, &nt, err);
    if (r != CG_OK) return r;
    if (!nt && !m->nv) { /* an empty mesh: a scene without nodes, which the reader takes back as empty */
        free(tris);
        static const char doc[] = "{\"asset\":{\"version\":\"2.0\",\"generator\":\"cg " CG_VERSION "\"},"
                                  "\"scene\":0,\"scenes\":[{}]}";
        size_t nj = sizeof doc - 1, pj = (nj + 3) & ~(size_t)3;
        uint8_t h[20];
        int e = 0;
        errno = 0;
        if (binary) {
            memcpy(h, "glTF", 4);
            cg_store_u32le(h + 4, 2);
            cg_store_u32le(h + 8, (uint32_t)(20 + pj));
            cg_store_u32le(h + 12, (uint32_t)pj);
            cg_store_u32le(h + 16, GLB_JSON);
            if (fwrite(h, 1, 20, f) != 20 || fwrite(doc, 1, nj, f) != nj || fwrite("   ", 1, pj - nj, f) != pj - nj)
                e = errno ? errno : EIO;
        } else if (fwrite(doc, 1, nj, f) != nj || fputc('\n', f) == EOF) {
            e = errno ? errno : EIO;
        }
        if (!e && (fflush(f) != 0 || ferror(f))) e = errno ? errno : EIO;
        return e ? cg__write_error(err, e) : CG_OK;
    }
    if (!nt) {
        free(tris);
        return cg_error_set(err, CG_ERR_INVALID,
                            "glTF writer: the mesh has %u vertices but no triangles (cg writes no POINTS primitive)", m->nv);
    }
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (size_t i = 0; i < 3 * (size_t)m->nv; i++) {
        float x = m->pos[i];
        if (!cg_finite_f32(x)) {
            free(tris);
            return cg_error_set(err, CG_ERR_INVALID, "glTF writer: vertex %zu has a non-finite coordinate", i / 3);
        }
        if (x < lo[i % 3]) lo[i % 3] = x;
        if (x > hi[i % 3]) hi[i % 3] = x;
    }
    const int small = m->nv <= 65535; /* 65535 itself is the restart value, not an index */
    /* the primitives: one TRIANGLES list, or the strips' runs */
    const uint32_t *strip = opt->tristrips;
    const size_t nstrip = strip ? opt->ntristrips : 0;
    uint64_t nidx = strip ? 0 : (uint64_t)3 * nt;
    size_t nrun = strip ? 0 : 1;
    for (size_t i = 0; i < nstrip;) {
        size_t j = i;
        while (j < nstrip && strip[j] != UINT32_MAX) {
            if (strip[j] >= m->nv) {
                free(tris);
                return cg_error_set(err, CG_ERR_INVALID, "glTF writer: strip index %zu is %u, out of range (%u vertices)",
                                    j, strip[j], m->nv);
            }
            j++;
        }
        if (j - i >= 3) nrun++, nidx += j - i;
        i = j + 1;
    }
    if (strip && !nrun) {
        free(tris);
        return cg_error_set(err, CG_ERR_INVALID, "glTF writer: the strip list holds no run of 3 indices");
    }
    const uint64_t nv = m->nv, sizes[5] = {12 * nv, wn ? 12 * nv : 0, wt ? 8 * nv : 0, wc ? 16 * nv : 0,
                                           nidx * (small ? 2 : 4)};
    uint64_t total = 0, offs[5];
    for (int k = 0; k < 5; k++) offs[k] = total, total += sizes[k];
    uint64_t padded = (total + 3) & ~(uint64_t)3;
    if (padded > UINT32_MAX - (UINT32_C(1) << 20)) {
        free(tris);
        return cg_error_set(err, CG_ERR_INVALID, "glTF writer: %llu bytes of data exceed a GLB's 4 GiB",
                            (unsigned long long)padded);
    }
    if (!(bin = cg_alloc_big((size_t)padded))) goto oom;
    memset(bin + total, 0, (size_t)(padded - total));
    for (size_t i = 0; i < 3 * (size_t)m->nv; i++) cg_store_f32le(bin + 4 * i, m->pos[i]);
    if (wn) {
        float *un = malloc(3 * (size_t)m->nv * sizeof *un);
        if (!un) goto oom;
        unit_normals(m, tris, nt, un);
        for (size_t i = 0; i < 3 * (size_t)m->nv; i++) cg_store_f32le(bin + offs[1] + 4 * i, un[i]);
        free(un);
    }
    if (wt)
        for (size_t i = 0; i < (size_t)m->nv; i++) {
            cg_store_f32le(bin + offs[2] + 8 * i, m->uv[2 * i]);
            cg_store_f32le(bin + offs[2] + 8 * i + 4, 1.0f - m->uv[2 * i + 1]);
        }
    if (wc) for (size_t i = 0; i < 4 * (size_t)m->nv; i++) cg_store_f32le(bin + offs[3] + 4 * i, m->col[i]);
    /* runs of indices: each run's first index and count, for its accessor */
    run = malloc((2 * nrun + 2) * sizeof *run);
    if (!run) goto oom;
    if (!strip) run[0] = 0, run[1] = nidx;
    {
        uint64_t at = 0;
        size_t r = 0;
        for (size_t i = 0; i < (strip ? nstrip : 3 * (size_t)nt);) {
            size_t j = i;
            if (strip) while (j < nstrip && strip[j] != UINT32_MAX) j++;
            else j = 3 * (size_t)nt;
            if (j - i >= 3 || !strip) {
                if (strip) run[2 * r] = at, run[2 * r + 1] = j - i, r++;
                for (size_t k = i; k < j; k++, at++) {
                    uint32_t x = strip ? strip[k] : tris[k];
                    uint8_t *d = bin + offs[4] + at * (small ? 2 : 4);
                    if (small) d[0] = (uint8_t)x, d[1] = (uint8_t)(x >> 8);
                    else cg_store_u32le(d, x);
                }
            }
            i = j + 1;
        }
    }
    free(tris);
    tris = NULL;

    FILE *js = open_memstream(&json, &njson);
    if (!js) goto oom;
    char a[32], b[32], c[32];
    fprintf(js, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"cg %s\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
                "\"nodes\":[{\"mesh\":0}],\"meshes\":[{\"primitives\":[",
            CG_VERSION);
    static const char *const sem[4] = {NULL, "NORMAL", "TEXCOORD_0", "COLOR_0"};
    static const char *const type[5] = {"VEC3", "VEC3", "VEC2", "VEC4", "SCALAR"};
    uint32_t acc[5], na = 0;
    for (int k = 0; k < 5; k++) acc[k] = sizes[k] ? na++ : NONE;
    const int mode = !strip ? 4 : opt->trifans ? 6 : 5;
    for (size_t r = 0; r < nrun; r++) { /* run r's indices: accessor acc[4] + r */
        fprintf(js, "%s{\"attributes\":{\"POSITION\":0", r ? "," : "");
        for (int k = 1; k < 4; k++)
            if (acc[k] != NONE) fprintf(js, ",\"%s\":%u", sem[k], acc[k]);
        fprintf(js, "},\"indices\":%llu,\"mode\":%d}", (unsigned long long)(acc[4] + r), mode);
    }
    fputs("]}],\"accessors\":[", js);
    for (int k = 0; k < 5; k++) {
        if (acc[k] == NONE) continue;
        if (k == 4) { /* the index accessors, one per run, in the one index bufferView */
            for (size_t r = 0; r < nrun; r++)
                fprintf(js, ",{\"bufferView\":%u,\"byteOffset\":%llu,\"componentType\":%d,\"count\":%llu,\"type\":\"SCALAR\"}",
                        acc[k], (unsigned long long)(run[2 * r] * (small ? 2 : 4)), small ? GL_USHORT : GL_UINT,
                        (unsigned long long)run[2 * r + 1]);
            continue;
        }
        fprintf(js, "%s{\"bufferView\":%u,\"componentType\":%d,\"count\":%llu,\"type\":\"%s\"", acc[k] ? "," : "",
                acc[k], GL_FLOAT, (unsigned long long)nv, type[k]);
        if (k == 0) {
            cg_format_f32(a, lo[0]), cg_format_f32(b, lo[1]), cg_format_f32(c, lo[2]);
            fprintf(js, ",\"min\":[%s,%s,%s]", a, b, c);
            cg_format_f32(a, hi[0]), cg_format_f32(b, hi[1]), cg_format_f32(c, hi[2]);
            fprintf(js, ",\"max\":[%s,%s,%s]", a, b, c);
        }
        fputc('}', js);
    }
    fputs("],\"bufferViews\":[", js);
    for (int k = 0; k < 5; k++)
        if (acc[k] != NONE)
            fprintf(js, "%s{\"buffer\":0,\"byteOffset\":%llu,\"byteLength\":%llu,\"target\":%d}", acc[k] ? "," : "",
                    (unsigned long long)offs[k], (unsigned long long)sizes[k], k < 4 ? 34962 : 34963);
    fprintf(js, "],\"buffers\":[{\"byteLength\":%llu", (unsigned long long)total);
    if (!binary) {
        static const char b64c[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        fputs(",\"uri\":\"data:application/octet-stream;base64,", js);
        for (uint64_t i = 0; i < total; i += 3) {
            uint32_t v = (uint32_t)bin[i] << 16 | (i + 1 < total ? (uint32_t)bin[i + 1] << 8 : 0) |
                         (i + 2 < total ? bin[i + 2] : 0);
            char q[4] = {b64c[v >> 18], b64c[(v >> 12) & 63], i + 1 < total ? b64c[(v >> 6) & 63] : '=',
                         i + 2 < total ? b64c[v & 63] : '='};
            fwrite(q, 1, 4, js);
        }
        fputc('"', js);
    }
    fputs("}]}", js);
    if (fclose(js) != 0 || !json) goto oom;

    int e = 0;
#define GLTF_PUT(op) do { if (!e) { errno = 0; if (!(op)) e = errno ? errno : EIO; } } while (0)
    if (!binary) {
        GLTF_PUT(fwrite(json, 1, njson, f) == njson);
        GLTF_PUT(fputc('\n', f) != EOF);
    } else {
        uint64_t pj = (njson + 3) & ~(size_t)3, len = 12 + 8 + pj + 8 + padded;
        if (len > UINT32_MAX) {
            r = cg_error_set(err, CG_ERR_INVALID, "glTF writer: %llu bytes exceed a GLB's 4 GiB",
                             (unsigned long long)len);
            goto done;
        }
        uint8_t h[20];
        memcpy(h, "glTF", 4);
        cg_store_u32le(h + 4, 2);
        cg_store_u32le(h + 8, (uint32_t)len);
        cg_store_u32le(h + 12, (uint32_t)pj);
        cg_store_u32le(h + 16, GLB_JSON);
        GLTF_PUT(fwrite(h, 1, 20, f) == 20);
        GLTF_PUT(fwrite(json, 1, njson, f) == njson);
        GLTF_PUT(fwrite("   ", 1, (size_t)(pj - njson), f) == (size_t)(pj - njson));
        cg_store_u32le(h, (uint32_t)padded);
        cg_store_u32le(h + 4, GLB_BIN);
        GLTF_PUT(fwrite(h, 1, 8, f) == 8);
        GLTF_PUT(fwrite(bin, 1, (size_t)padded, f) == (size_t)padded);
    }
    GLTF_PUT(fflush(f) == 0 && !ferror(f));
#undef GLTF_PUT
    r = e ? cg__write_error(err, e) : CG_OK;
done:
    free(json);
    free(bin);
    free(run);
    return r;
oom:
    free(tris);
    free(json);
    free(bin);
    free(run);
    return cg_error_set(err, CG_ERR_NOMEM, "glTF writer: out of memory");
}

cg_result cg_write_glb(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    return write_gltf(m, f, opt, 1, err);
}

cg_result cg_write_gltf(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    return write_gltf(m, f, opt, 0, err);
}

/* ---- Draco (.drc) ------------------------------------------------------------------- */

cg_result cg_read_drc_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                           cg_mesh *out, cg_error *err) {
    cg_mesh_init(out);
    if (!opt || !opt->draco_decode)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: Draco (.drc) input needs the Draco bridge (cg built without it)",
                            src);
    cg_result r = opt->draco_decode(buf, n, src, NULL, out, err);
    if (r == CG_OK && !opt->allow_nonfinite)
        for (size_t i = 0; i < 3 * (size_t)out->nv; i++)
            if (!cg_finite_f32(out->pos[i])) {
                r = cg_error_set(err, CG_ERR_PARSE, "%s: vertex %zu has a non-finite coordinate (NaN/Inf not allowed)",
                                 src, i / 3);
                break;
            }
    if (r != CG_OK) cg_mesh_free(out);
    return r;
}

cg_result cg_read_drc(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_drc_opts(buf, n, src, NULL, out, err);
}

int cg_probe_drc(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    return n >= 5 && !memcmp(buf, "DRACO", 5) ? 100 : 0;
}
