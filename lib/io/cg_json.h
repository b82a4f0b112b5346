/* cg_json.h - a small strict JSON (RFC 8259) parser into a flat DOM.
 *
 * Used by the glTF reader.  Strict: UTF-8 is validated (no overlongs, no
 * surrogates, nothing above U+10FFFF, no BOM), escapes are the RFC's and
 * \u surrogate pairs must pair up, control characters in strings, trailing
 * commas, leading zeros, NaN/Infinity and trailing garbage are errors;
 * nesting is limited to CG_JSON_MAX_DEPTH.  Numbers are correctly rounded
 * doubles (as strtod).  Duplicate object keys are kept; lookups find the
 * first.
 *
 * The DOM is one array of values: the children of an array or object are
 * contiguous (v[first] .. v[first+len-1]), so walking it needs no pointers
 * and the whole document is two allocations, freed by cg_json_free.
 */
#ifndef CG_JSON_H
#define CG_JSON_H

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CG_JSON_MAX_DEPTH 64

typedef enum cg_json_type {
    CG_JSON_NULL,
    CG_JSON_FALSE,
    CG_JSON_TRUE,
    CG_JSON_NUMBER,
    CG_JSON_STRING,
    CG_JSON_ARRAY,
    CG_JSON_OBJECT
} cg_json_type;

typedef struct cg_json_value {
    cg_json_type type;
    uint32_t key;   /* member of an object: offset of its key in strings; else UINT32_MAX */
    uint32_t len;   /* string: bytes (without the NUL); array/object: children */
    uint32_t first; /* string: offset in strings; array/object: index of the first child */
    double num;     /* number */
} cg_json_value;

typedef struct cg_json_doc {
    cg_json_value *v; /* v[nv-1] is the root */
    uint32_t nv;
    char *strings;    /* decoded strings and keys, each NUL-terminated */
    size_t nstrings;
} cg_json_doc;

/* Parse buf[0..n).  Errors read "src: byte N: what" with N counted from
 * base (the offset of buf in the file, e.g. 20 for a GLB JSON chunk).  On
 * error doc is left empty. */
cg_result cg_json_parse(const uint8_t *buf, size_t n, const char *src, size_t base, cg_json_doc *doc,
                        cg_error *err);
void cg_json_free(cg_json_doc *doc);

static inline const cg_json_value *cg_json_root(const cg_json_doc *d) { return d->nv ? &d->v[d->nv - 1] : NULL; }
/* Member of an object by key, or NULL (also when obj is not an object). */
const cg_json_value *cg_json_get(const cg_json_doc *d, const cg_json_value *obj, const char *key);
/* Element i of an array (or member i of an object), or NULL. */
const cg_json_value *cg_json_at(const cg_json_doc *d, const cg_json_value *arr, uint32_t i);
/* A string value's text (NUL-terminated), or NULL when v is not a string. */
const char *cg_json_str(const cg_json_doc *d, const cg_json_value *v);
/* An object member's key, or NULL. */
const char *cg_json_key(const cg_json_doc *d, const cg_json_value *v);

#ifdef __cplusplus
}
#endif
#endif
