/* cg_sg_gltf.c - scene graphs from and to glTF 2.0; see cg_sg_io.h.
 *
 * The reader drives the glTF reader's own pieces (io_gltf_internal.h), so
 * accessors, primitives and every check are the flattening reader's.  The
 * writer is its own (one primitive per mesh, every mesh once, the nodes as
 * they are); it shares the format rules of the single-mesh writer in
 * io_gltf.c (unit normals, v flipped, uint16 indices when they fit). */
#include "cg_sg_io.h"
#include "cg_alloc_internal.h"
#include "cg_report.h"
#include "io_gltf_internal.h"
#include "io_internal.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GLB_JSON 0x4e4f534au
#define GLB_BIN 0x004e4942u

int cg_sg_probe_gltf(const uint8_t *buf, size_t n) { return cg_probe_gltf(buf, n, n) > 0; }

static cg_result node_from_gltf(cg_sg *s, cg__gltf *g, uint32_t i, const uint32_t *mesh_of, cg_error *err) {
    cg__gltf_node gn;
    cg_result r = cg__gltf_get_node(g, i, &gn);
    if (r != CG_OK) return r;
    uint32_t id;
    r = cg_sg_add_node(s, gn.name, gn.mesh == UINT32_MAX ? CG_SG_NONE : mesh_of[gn.mesh], &id, err);
    if (r == CG_OK) {
        cg_sg_node *n = &s->nodes[id];
        n->has_matrix = gn.has_matrix;
        memcpy(n->matrix.m, gn.matrix, sizeof gn.matrix);
        memcpy(n->t, gn.t, sizeof n->t), memcpy(n->r, gn.r, sizeof n->r), memcpy(n->s, gn.s, sizeof n->s);
        /* children name nodes not added yet: taken as they are (checked indices), judged by cg_sg_check */
        n->children = gn.children, n->nchildren = n->cchildren = gn.nchildren;
        gn.children = NULL;
    }
    free(gn.children);
    return r;
}

cg_result cg_sg_read_gltf(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt,
                             cg_sg *out, cg_error *err) {
    cg__gltf *g;
    cg_sg_init(out);
    cg_result r = cg__gltf_open(buf, n, src, opt, &g, err);
    if (r != CG_OK) return r;
    uint32_t nn = cg__gltf_nnodes(g), nm = cg__gltf_nmeshes(g);
    uint32_t *mesh_of = malloc(((size_t)nm + 1) * sizeof *mesh_of), *roots = NULL, nroots = 0;
    uint8_t *is_child = calloc((size_t)nn + 1, 1);
    if (!mesh_of || !is_child) {
        r = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", src);
        goto done;
    }
    for (uint32_t i = 0; i < nm; i++) mesh_of[i] = CG_SG_NONE;
    /* the meshes some node uses, decoded once each */
    for (uint32_t i = 0; i < nn && r == CG_OK; i++) {
        cg__gltf_node gn;
        if ((r = cg__gltf_get_node(g, i, &gn)) != CG_OK) break;
        for (uint32_t k = 0; k < gn.nchildren; k++) is_child[gn.children[k]] = 1;
        free(gn.children);
        if (gn.mesh != UINT32_MAX) mesh_of[gn.mesh] = 0; /* used */
    }
    int no_nodes_no_scenes = !nn && !cg__gltf_has_scenes(g);
    for (uint32_t i = 0; i < nm && r == CG_OK; i++) {
        if (mesh_of[i] == CG_SG_NONE && !no_nodes_no_scenes) continue;
        cg_mesh m;
        if ((r = cg__gltf_mesh(g, i, &m)) != CG_OK) break;
        r = cg_sg_add_mesh(out, &m, cg__gltf_mesh_name(g, i), &mesh_of[i], err);
        cg_mesh_free(&m);
    }
    for (uint32_t i = 0; i < nn && r == CG_OK; i++) r = node_from_gltf(out, g, i, mesh_of, err);
    if (r != CG_OK) goto done;
    if (cg__gltf_has_scenes(g)) {
        if ((r = cg__gltf_roots(g, &roots, &nroots)) != CG_OK) goto done;
        for (uint32_t k = 0; k < nroots && r == CG_OK; k++) r = cg_sg_add_root(out, roots[k], err);
    } else if (nn) {
        for (uint32_t i = 0; i < nn && r == CG_OK; i++)
            if (!is_child[i]) r = cg_sg_add_root(out, i, err);
    } else {
        for (uint32_t i = 0; i < out->nmeshes && r == CG_OK; i++) {
            uint32_t id;
            if ((r = cg_sg_add_node(out, NULL, i, &id, err)) == CG_OK) r = cg_sg_add_root(out, id, err);
        }
    }
    if (r == CG_OK && (r = cg_sg_check(out, err)) != CG_OK) {
        char msg[sizeof err->msg];
        snprintf(msg, sizeof msg, "%s", err ? err->msg : "");
        r = cg_error_set(err, CG_ERR_PARSE, "%s: %s", src, msg);
    }
done:
    free(mesh_of), free(roots), free(is_child);
    cg__gltf_close(g);
    if (r != CG_OK) cg_sg_free(out);
    return r;
}

cg_result cg_sg_from_mesh(cg_sg *out, cg_mesh *m, const char *name, cg_error *err) {
    uint32_t mi, ni;
    cg_sg_init(out);
    cg_result r = cg_sg_add_mesh(out, m, name, &mi, err);
    if (r == CG_OK) r = cg_sg_add_node(out, name, mi, &ni, err);
    if (r == CG_OK) r = cg_sg_add_root(out, ni, err);
    if (r != CG_OK) cg_sg_free(out);
    return r;
}

/* ---- writing ------------------------------------------------------------------------ */

/* One mesh's data laid out in the buffer. */
typedef struct wmesh {
    const cg_mesh *m;
    cg_mesh tmp;          /* with dropped attributes welded away */
    uint32_t *tris, nt;
    int wn, wt, wc, small;
    uint64_t off[5], size[5]; /* POSITION, NORMAL, TEXCOORD_0, COLOR_0, indices */
    uint32_t acc[5];
    float lo[3], hi[3];
} wmesh;

/* Unit normals (as io_gltf.c's writer: kept when unit to 1e-5, else
 * normalised; zero or non-finite ones from the area-weighted triangle
 * normals, +z when none). */
static void unit_normals(const cg_mesh *m, const uint32_t *tris, uint32_t nt, float *out) {
    int bad = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const float *n = m->nrm + 3 * v;
        double x = n[0], y = n[1], z = n[2], l = sqrt(x * x + y * y + z * z);
        if (fabs(l - 1) <= 1e-5) memcpy(out + 3 * v, n, 3 * sizeof *n);
        else if (l > 1e-30 && isfinite(l))
            out[3 * v] = (float)(x / l), out[3 * v + 1] = (float)(y / l), out[3 * v + 2] = (float)(z / l);
        else out[3 * v] = out[3 * v + 1] = out[3 * v + 2] = NAN, bad = 1;
    }
    if (!bad) return;
    double *acc = calloc(3 * (size_t)m->nv + 1, sizeof *acc);
    for (size_t t = 0; acc && t < nt; t++) {
        const uint32_t *c = tris + 3 * t;
        const float *a = m->pos + 3 * (size_t)c[0], *b = m->pos + 3 * (size_t)c[1], *d = m->pos + 3 * (size_t)c[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) acc[3 * (size_t)c[k] + j] += cr[j];
    }
    for (size_t v = 0; v < m->nv; v++) {
        if (!isnan(out[3 * v])) continue;
        double x = acc ? acc[3 * v] : 0, y = acc ? acc[3 * v + 1] : 0, z = acc ? acc[3 * v + 2] : 0;
        double l = sqrt(x * x + y * y + z * z);
        if (l > 1e-300 && isfinite(l))
            out[3 * v] = (float)(x / l), out[3 * v + 1] = (float)(y / l), out[3 * v + 2] = (float)(z / l);
        else out[3 * v] = 0.0f, out[3 * v + 1] = 0.0f, out[3 * v + 2] = 1.0f;
    }
    free(acc);
}

static void put_double(FILE *js, double x) {
    if (x == 0) x = 0; /* no "-0" */
    char b[40];
    snprintf(b, sizeof b, "%.17g", x);
    /* the shortest text that reads back the same */
    for (int p = 1; p < 17; p++) {
        char c[40];
        snprintf(c, sizeof c, "%.*g", p, x);
        if (strtod(c, NULL) == x) {
            memcpy(b, c, sizeof c);
            break;
        }
    }
    fputs(b, js);
}

/* The nodes as written: glTF wants disjoint trees (the validator's
 * NODE_PARENT_OVERRIDE), so a node under a second parent (or listed as a
 * root and as a child, or twice as a root) is written again, as a copy of
 * its subtree, for every reference after the first; the copies keep the
 * names and share the meshes.  Output node i < nnodes is node i. */
typedef struct onode {
    uint32_t src, *kids, nk;
} onode;

typedef struct olist {
    onode *v;
    uint32_t n, cap;
    uint32_t *roots;
} olist;

static uint32_t onew(olist *o, uint32_t src) {
    if (o->n == o->cap) {
        if (o->n >= CG_SG_MAX_VISITS) return CG_SG_NONE;
        uint32_t c = o->cap ? 2 * o->cap : 16;
        onode *v = realloc(o->v, (size_t)c * sizeof *v);
        if (!v) return CG_SG_NONE;
        o->v = v, o->cap = c;
    }
    o->v[o->n].src = src, o->v[o->n].kids = NULL, o->v[o->n].nk = 0;
    return o->n++;
}

static uint32_t oclone(olist *o, const cg_sg *s, uint32_t src) {
    uint32_t k = onew(o, src);
    if (k == CG_SG_NONE) return k;
    const cg_sg_node *n = &s->nodes[src];
    uint32_t *kids = malloc(((size_t)n->nchildren + 1) * sizeof *kids);
    if (!kids) return CG_SG_NONE;
    o->v[k].kids = kids;
    for (uint32_t c = 0; c < n->nchildren; c++) {
        uint32_t kc = oclone(o, s, n->children[c]);
        if (kc == CG_SG_NONE) return kc;
        o->v[k].kids[c] = kc, o->v[k].nk = c + 1;
    }
    return k;
}

static int olist_build(olist *o, const cg_sg *s) {
    uint8_t *claimed = calloc((size_t)s->nnodes + 1, 1);
    o->roots = malloc(((size_t)s->nroots + 1) * sizeof *o->roots);
    if (!claimed || !o->roots) return free(claimed), 0;
    for (uint32_t i = 0; i < s->nnodes; i++)
        if (onew(o, i) == CG_SG_NONE) return free(claimed), 0;
    for (uint32_t k = 0; k < s->nroots; k++) {
        uint32_t r = s->roots[k];
        if (!claimed[r]) claimed[r] = 1, o->roots[k] = r;
        else if ((o->roots[k] = oclone(o, s, r)) == CG_SG_NONE) return free(claimed), 0;
    }
    for (uint32_t i = 0; i < s->nnodes; i++) {
        const cg_sg_node *n = &s->nodes[i];
        uint32_t *kids = malloc(((size_t)n->nchildren + 1) * sizeof *kids);
        if (!kids) return free(claimed), 0;
        o->v[i].kids = kids;
        for (uint32_t c = 0; c < n->nchildren; c++) {
            uint32_t ch = n->children[c], kc = ch;
            if (claimed[ch]) kc = oclone(o, s, ch);
            else claimed[ch] = 1;
            if (kc == CG_SG_NONE) return free(claimed), 0;
            o->v[i].kids[c] = kc, o->v[i].nk = c + 1;
        }
    }
    free(claimed);
    return 1;
}

static void olist_free(olist *o) {
    for (uint32_t i = 0; i < o->n; i++) free(o->v[i].kids);
    free(o->v), free(o->roots);
}

cg_result cg_sg_write_gltf(const cg_sg *s, FILE *f, const cg_write_options *opt, int binary, cg_error *err) {
    static const cg_write_options none = {0};
    if (!opt) opt = &none;
    cg_result r = cg_sg_check(s, err);
    if (r != CG_OK) return r;
    wmesh *W = calloc((size_t)s->nmeshes + 1, sizeof *W);
    uint32_t *out_index = malloc(((size_t)s->nmeshes + 1) * sizeof *out_index), nout = 0, na = 0;
    uint8_t *used = calloc((size_t)s->nmeshes + 1, 1), *bin = NULL;
    char *json = NULL;
    size_t njson = 0;
    uint64_t total = 0;
    olist O = {0};
    if (!W || !out_index || !used) goto oom;
    for (uint32_t i = 0; i < s->nnodes; i++)
        if (s->nodes[i].mesh != CG_SG_NONE) used[s->nodes[i].mesh] = 1;
    for (uint32_t i = 0; i < s->nmeshes; i++) {
        wmesh *w = &W[i];
        cg_mesh_init(&w->tmp);
        out_index[i] = CG_SG_NONE;
        if (!used[i] || !s->meshes[i].nf) continue;
        if ((r = cg__write_mesh(&s->meshes[i], opt, 0, &w->tmp, &w->m, err)) != CG_OK) goto fail;
        if ((r = cg_mesh_triangle_list(w->m, &w->tris, NULL, &w->nt, err)) != CG_OK) goto fail;
        if (!w->nt) continue;
        const cg_mesh *m = w->m;
        w->lo[0] = w->lo[1] = w->lo[2] = FLT_MAX, w->hi[0] = w->hi[1] = w->hi[2] = -FLT_MAX;
        for (size_t k = 0; k < 3 * (size_t)m->nv; k++) {
            float x = m->pos[k];
            if (!cg_finite_f32(x)) {
                r = cg_error_set(err, CG_ERR_INVALID, "glTF writer: mesh %u vertex %zu has a non-finite coordinate",
                                 i, k / 3);
                goto fail;
            }
            if (x < w->lo[k % 3]) w->lo[k % 3] = x;
            if (x > w->hi[k % 3]) w->hi[k % 3] = x;
        }
        w->wn = m->nrm && !opt->no_normals, w->wt = m->uv && !opt->no_uvs, w->wc = m->col && !opt->no_colors;
        w->small = m->nv <= 65535;
        uint64_t nv = m->nv;
        uint64_t sz[5] = {12 * nv, w->wn ? 12 * nv : 0, w->wt ? 8 * nv : 0, w->wc ? 16 * nv : 0,
                          (uint64_t)3 * w->nt * (w->small ? 2 : 4)};
        for (int k = 0; k < 5; k++) {
            w->size[k] = sz[k], w->off[k] = total, total += (sz[k] + 3) & ~(uint64_t)3;
            w->acc[k] = sz[k] ? na++ : CG_SG_NONE;
        }
        out_index[i] = nout++;
    }
    if (total > UINT32_MAX - (UINT32_C(1) << 24)) {
        r = cg_error_set(err, CG_ERR_INVALID, "glTF writer: %llu bytes of data exceed a GLB's 4 GiB",
                         (unsigned long long)total);
        goto fail;
    }
    if (total && !(bin = cg_alloc_big((size_t)total))) goto oom;
    if (total) memset(bin, 0, (size_t)total);
    for (uint32_t i = 0; i < s->nmeshes; i++) {
        wmesh *w = &W[i];
        if (out_index[i] == CG_SG_NONE) continue;
        const cg_mesh *m = w->m;
        for (size_t k = 0; k < 3 * (size_t)m->nv; k++) cg_store_f32le(bin + w->off[0] + 4 * k, m->pos[k]);
        if (w->wn) {
            float *un = malloc(3 * (size_t)m->nv * sizeof *un + 1);
            if (!un) goto oom;
            unit_normals(m, w->tris, w->nt, un);
            for (size_t k = 0; k < 3 * (size_t)m->nv; k++) cg_store_f32le(bin + w->off[1] + 4 * k, un[k]);
            free(un);
        }
        if (w->wt)
            for (size_t k = 0; k < m->nv; k++) {
                cg_store_f32le(bin + w->off[2] + 8 * k, m->uv[2 * k]);
                cg_store_f32le(bin + w->off[2] + 8 * k + 4, 1.0f - m->uv[2 * k + 1]);
            }
        if (w->wc)
            for (size_t k = 0; k < 4 * (size_t)m->nv; k++) cg_store_f32le(bin + w->off[3] + 4 * k, m->col[k]);
        for (size_t k = 0; k < 3 * (size_t)w->nt; k++) {
            uint8_t *d = bin + w->off[4] + k * (w->small ? 2 : 4);
            if (w->small) d[0] = (uint8_t)w->tris[k], d[1] = (uint8_t)(w->tris[k] >> 8);
            else cg_store_u32le(d, w->tris[k]);
        }
    }

    if (!olist_build(&O, s)) goto oom;
    FILE *js = open_memstream(&json, &njson);
    if (!js) goto oom;
    fprintf(js, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"cg %s\"},\"scene\":0,\"scenes\":[{", CG_VERSION);
    if (s->nroots) {
        fputs("\"nodes\":[", js);
        for (uint32_t k = 0; k < s->nroots; k++) fprintf(js, "%s%u", k ? "," : "", O.roots[k]);
        fputc(']', js);
    }
    fputs("}]", js);
    if (O.n) {
        fputs(",\"nodes\":[", js);
        for (uint32_t i = 0; i < O.n; i++) {
            const cg_sg_node *n = &s->nodes[O.v[i].src];
            int first = 1;
            fputs(i ? ",{" : "{", js);
#define SEP() (first ? (first = 0, "") : ",")
            if (n->name) {
                fprintf(js, "%s\"name\":", SEP());
                cg_json_string(js, n->name);
            }
            if (n->mesh != CG_SG_NONE && out_index[n->mesh] != CG_SG_NONE)
                fprintf(js, "%s\"mesh\":%u", SEP(), out_index[n->mesh]);
            if (O.v[i].nk) {
                fprintf(js, "%s\"children\":[", SEP());
                for (uint32_t k = 0; k < O.v[i].nk; k++) fprintf(js, "%s%u", k ? "," : "", O.v[i].kids[k]);
                fputc(']', js);
            }
            if (n->has_matrix) {
                int id = 1;
                for (int k = 0; k < 16; k++) id &= n->matrix.m[k] == (k % 5 == 0);
                if (!id) {
                    fprintf(js, "%s\"matrix\":[", SEP());
                    for (int k = 0; k < 16; k++) fputs(k ? "," : "", js), put_double(js, n->matrix.m[k]);
                    fputc(']', js);
                }
            } else {
                if (n->t[0] != 0 || n->t[1] != 0 || n->t[2] != 0) {
                    fprintf(js, "%s\"translation\":[", SEP());
                    for (int k = 0; k < 3; k++) fputs(k ? "," : "", js), put_double(js, n->t[k]);
                    fputc(']', js);
                }
                if (n->r[0] != 0 || n->r[1] != 0 || n->r[2] != 0 || n->r[3] != 1) {
                    fprintf(js, "%s\"rotation\":[", SEP());
                    for (int k = 0; k < 4; k++) fputs(k ? "," : "", js), put_double(js, n->r[k]);
                    fputc(']', js);
                }
                if (n->s[0] != 1 || n->s[1] != 1 || n->s[2] != 1) {
                    fprintf(js, "%s\"scale\":[", SEP());
                    for (int k = 0; k < 3; k++) fputs(k ? "," : "", js), put_double(js, n->s[k]);
                    fputc(']', js);
                }
            }
#undef SEP
            fputc('}', js);
        }
        fputc(']', js);
    }
    if (nout) {
        static const char *const sem[4] = {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"};
        static const char *const type[5] = {"VEC3", "VEC3", "VEC2", "VEC4", "SCALAR"};
        uint32_t k2 = 0;
        fputs(",\"meshes\":[", js);
        for (uint32_t i = 0; i < s->nmeshes; i++) {
            const wmesh *w = &W[i];
            if (out_index[i] == CG_SG_NONE) continue;
            fputs(k2++ ? ",{" : "{", js);
            if (s->mesh_names[i]) fputs("\"name\":", js), cg_json_string(js, s->mesh_names[i]), fputc(',', js);
            fputs("\"primitives\":[{\"attributes\":{", js);
            for (int k = 0; k < 4; k++)
                if (w->acc[k] != CG_SG_NONE) fprintf(js, "%s\"%s\":%u", k ? "," : "", sem[k], w->acc[k]);
            fprintf(js, "},\"indices\":%u,\"mode\":4}]}", w->acc[4]);
        }
        fputs("],\"accessors\":[", js);
        for (uint32_t i = 0; i < s->nmeshes; i++) {
            const wmesh *w = &W[i];
            if (out_index[i] == CG_SG_NONE) continue;
            for (int k = 0; k < 5; k++) {
                if (w->acc[k] == CG_SG_NONE) continue;
                fprintf(js, "%s{\"bufferView\":%u,\"componentType\":%d,\"count\":%llu,\"type\":\"%s\"",
                        w->acc[k] ? "," : "", w->acc[k], k < 4 ? 5126 : w->small ? 5123 : 5125,
                        (unsigned long long)(k < 4 ? w->m->nv : 3ull * w->nt), type[k]);
                if (k == 0) {
                    char a[32], b[32], c[32];
                    cg_format_f32(a, w->lo[0]), cg_format_f32(b, w->lo[1]), cg_format_f32(c, w->lo[2]);
                    fprintf(js, ",\"min\":[%s,%s,%s]", a, b, c);
                    cg_format_f32(a, w->hi[0]), cg_format_f32(b, w->hi[1]), cg_format_f32(c, w->hi[2]);
                    fprintf(js, ",\"max\":[%s,%s,%s]", a, b, c);
                }
                fputc('}', js);
            }
        }
        fputs("],\"bufferViews\":[", js);
        for (uint32_t i = 0; i < s->nmeshes; i++) {
            const wmesh *w = &W[i];
            if (out_index[i] == CG_SG_NONE) continue;
            for (int k = 0; k < 5; k++)
                if (w->acc[k] != CG_SG_NONE)
                    fprintf(js, "%s{\"buffer\":0,\"byteOffset\":%llu,\"byteLength\":%llu,\"target\":%d}",
                            w->acc[k] ? "," : "", (unsigned long long)w->off[k], (unsigned long long)w->size[k],
                            k < 4 ? 34962 : 34963);
        }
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
        fputs("}]", js);
    }
    fputc('}', js);
    if (fclose(js) != 0 || !json) goto oom;

    int e = 0;
#define PUT(op) do { if (!e) { errno = 0; if (!(op)) e = errno ? errno : EIO; } } while (0)
    if (!binary) {
        PUT(fwrite(json, 1, njson, f) == njson);
        PUT(fputc('\n', f) != EOF);
    } else {
        uint64_t pj = (njson + 3) & ~(size_t)3, len = 12 + 8 + pj + (total ? 8 + total : 0);
        if (len > UINT32_MAX) {
            r = cg_error_set(err, CG_ERR_INVALID, "glTF writer: %llu bytes exceed a GLB's 4 GiB",
                             (unsigned long long)len);
            goto fail;
        }
        uint8_t h[20];
        memcpy(h, "glTF", 4);
        cg_store_u32le(h + 4, 2);
        cg_store_u32le(h + 8, (uint32_t)len);
        cg_store_u32le(h + 12, (uint32_t)pj);
        cg_store_u32le(h + 16, GLB_JSON);
        PUT(fwrite(h, 1, 20, f) == 20);
        PUT(fwrite(json, 1, njson, f) == njson);
        PUT(fwrite("   ", 1, (size_t)(pj - njson), f) == (size_t)(pj - njson));
        if (total) {
            cg_store_u32le(h, (uint32_t)total);
            cg_store_u32le(h + 4, GLB_BIN);
            PUT(fwrite(h, 1, 8, f) == 8);
            PUT(fwrite(bin, 1, (size_t)total, f) == (size_t)total);
        }
    }
    PUT(fflush(f) == 0 && !ferror(f));
#undef PUT
    r = e ? cg__write_error(err, e) : CG_OK;
    goto fail; /* the common clean-up */
oom:
    r = cg_error_set(err, CG_ERR_NOMEM, "glTF writer: out of memory");
fail:
    for (uint32_t i = 0; W && i < s->nmeshes; i++) cg_mesh_free(&W[i].tmp), free(W[i].tris);
    free(W), free(out_index), free(used), free(json);
    olist_free(&O);
    cg_free_big(bin);
    return r;
}
