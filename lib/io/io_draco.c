/* io_draco.c - the Draco writers: .drc files and glTF primitives with
 * KHR_draco_mesh_compression, through cg_write_options.draco_encode (the
 * Draco bridge's cg_draco_encode; lib/ stays C and does not depend on it).
 *
 * Both hand the encoder the same thing: the mesh's triangles (polygons
 * fan-triangulated by cg_mesh_triangle_list), positions, unit normals (as
 * the glTF writer makes them: cg__gltf_unit_normals), uvs and colours,
 * with the attributes the options drop welded away first (cg__write_mesh).
 * Colours whose every value is k/255 go as exact 8-bit values (RGB when
 * every alpha is 1), as draco_encoder keeps a PLY's uchar colours; others
 * as floats, quantised to settings.qc bits.
 *
 * .drc: the bitstream alone.  Its uvs are cg's (OBJ's bottom-left origin),
 * as draco_encoder stores an OBJ's vt and as cg's .drc reader takes them.
 *
 * glTF: one mesh, one node, one primitive whose extension names the
 * bufferView of the bitstream and each attribute's Draco unique id.  The
 * spec's rules: the extension is in extensionsUsed and extensionsRequired
 * (no uncompressed fallback is written); the accessors have no bufferView,
 * and their count, componentType, type (and normalized) say what the
 * decoded data is: the decoder's point count (the encoder decodes its
 * output to know it: Draco merges points equal in every attribute and drops
 * unused ones), POSITION's min/max the decoded (quantised) bounds; an
 * indices accessor of 3 x the decoded triangles.  uvs are flipped to glTF's
 * top-left origin, as the plain writer flips them.
 */
#include "cg_io.h"
#include "io_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define GLB_JSON 0x4e4f534au
#define GLB_BIN 0x004e4942u

/* The encoder's input, owned: free with prep_free. */
typedef struct prep {
    cg_draco_input in;
    uint32_t *tris;
    float *nrm, *uv;
} prep;

static void prep_free(prep *p) {
    free(p->tris);
    free(p->nrm);
    free(p->uv);
    memset(p, 0, sizeof *p);
}

static cg_result need_encoder(const cg_write_options *opt, const char *what, cg_error *err) {
    if (opt && opt->draco_encode) return CG_OK;
    return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s needs the Draco bridge (cg built without it: apt-get install "
                        "libdraco-dev and rebuild)", what);
}

/* m (attributes already dropped as asked) as the encoder's arrays; gltf:
 * uvs flipped to glTF's origin. */
static cg_result prepare(const cg_mesh *m, int gltf, prep *p, cg_error *err) {
    memset(p, 0, sizeof *p);
    uint32_t nt = 0;
    cg_result r = cg_mesh_triangle_list(m, &p->tris, NULL, &nt, err);
    if (r != CG_OK) return r;
    if (!nt) {
        prep_free(p);
        return cg_error_set(err, CG_ERR_INVALID, "Draco writer: the mesh has %u vertices but no triangles (Draco meshes "
                            "need faces)", m->nv);
    }
    for (size_t i = 0; i < 3 * (size_t)m->nv; i++)
        if (!cg_finite_f32(m->pos[i])) {
            prep_free(p);
            return cg_error_set(err, CG_ERR_INVALID, "Draco writer: vertex %zu has a non-finite coordinate", i / 3);
        }
    p->in.nv = m->nv, p->in.ntri = nt, p->in.pos = m->pos, p->in.tri = p->tris;
    if (m->nrm) {
        if (!(p->nrm = malloc(3 * (size_t)m->nv * sizeof *p->nrm))) goto oom;
        cg__gltf_unit_normals(m, p->tris, nt, p->nrm);
        p->in.nrm = p->nrm;
    }
    if (m->uv && gltf) {
        if (!(p->uv = malloc(2 * (size_t)m->nv * sizeof *p->uv))) goto oom;
        for (size_t i = 0; i < m->nv; i++) p->uv[2 * i] = m->uv[2 * i], p->uv[2 * i + 1] = 1.0f - m->uv[2 * i + 1];
        p->in.uv = p->uv;
    } else {
        p->in.uv = m->uv;
    }
    if (m->col) {
        int u8 = 1, rgb = 1;
        for (size_t i = 0; i < 4 * (size_t)m->nv; i++) {
            float c = m->col[i], k = c * 255.0f;
            if (!(c >= 0.0f && c <= 1.0f) || (float)((int)(k + 0.5f)) / 255.0f != c) u8 = 0;
            if (i % 4 == 3 && c != 1.0f) rgb = 0;
            if (!cg_finite_f32(c)) {
                prep_free(p);
                return cg_error_set(err, CG_ERR_INVALID, "Draco writer: vertex %zu has a non-finite colour", i / 4);
            }
        }
        p->in.col = m->col, p->in.col_u8 = u8, p->in.col_rgb = rgb;
    }
    return CG_OK;
oom:
    prep_free(p);
    return cg_error_set(err, CG_ERR_NOMEM, "Draco writer: out of memory");
}

static cg_result encode(const cg_mesh *m, const cg_write_options *opt, int gltf, prep *p, cg_draco_output *out,
                        cg_error *err) {
    memset(out, 0, sizeof *out);
    cg_result r = prepare(m, gltf, p, err);
    if (r != CG_OK) return r;
    r = opt->draco_encode(&p->in, &opt->draco_settings, out, err);
    if (r != CG_OK) prep_free(p);
    return r;
}

cg_result cg_write_drc(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_result r = need_encoder(opt, "Draco (.drc) output", err);
    if (r != CG_OK) return r;
    cg_mesh tmp;
    const cg_mesh *use;
    prep p;
    cg_draco_output out;
    if ((r = cg__write_mesh(m, opt, 0, &tmp, &use, err)) == CG_OK && (r = encode(use, opt, 0, &p, &out, err)) == CG_OK) {
        errno = 0;
        if (fwrite(out.data, 1, out.size, f) != out.size || fflush(f) != 0 || ferror(f)) r = cg__write_error(err, errno);
        free(out.data);
        prep_free(&p);
    }
    cg_mesh_free(&tmp);
    return r;
}

cg_result cg__write_gltf_draco(const cg_mesh *m, FILE *f, const cg_write_options *opt, int binary, cg_error *err) {
    cg_result r = need_encoder(opt, "glTF KHR_draco_mesh_compression output", err);
    if (r != CG_OK) return r;
    prep p;
    cg_draco_output d;
    if ((r = encode(m, opt, 1, &p, &d, err)) != CG_OK) return r;
    const int has[CG_DRACO_NSEM] = {1, p.in.nrm != NULL, p.in.uv != NULL, p.in.col != NULL};
    static const char *const sem[CG_DRACO_NSEM] = {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"};
    char *json = NULL;
    size_t njson = 0;
    FILE *js = open_memstream(&json, &njson);
    if (!js) {
        free(d.data);
        prep_free(&p);
        return cg_error_set(err, CG_ERR_NOMEM, "glTF writer: out of memory");
    }
    uint32_t acc[CG_DRACO_NSEM], na = 0;
    for (int k = 0; k < CG_DRACO_NSEM; k++) acc[k] = has[k] ? na++ : UINT32_MAX;
    fprintf(js, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"cg %s\"},"
                "\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
                "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],"
                "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],\"meshes\":[{\"primitives\":[{"
                "\"attributes\":{",
            CG_VERSION);
    for (int k = 0, n = 0; k < CG_DRACO_NSEM; k++)
        if (has[k]) fprintf(js, "%s\"%s\":%u", n++ ? "," : "", sem[k], acc[k]);
    fprintf(js, "},\"indices\":%u,\"mode\":4,\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":0,"
                "\"attributes\":{", na);
    for (int k = 0, n = 0; k < CG_DRACO_NSEM; k++)
        if (has[k]) fprintf(js, "%s\"%s\":%d", n++ ? "," : "", sem[k], (int)d.ids[k]);
    fputs("}}}}]}],\"accessors\":[", js);
    char a[32], b[32], c[32];
    cg_format_f32(a, d.lo[0]), cg_format_f32(b, d.lo[1]), cg_format_f32(c, d.lo[2]);
    fprintf(js, "{\"componentType\":5126,\"count\":%u,\"type\":\"VEC3\",\"min\":[%s,%s,%s]", d.npoints, a, b, c);
    cg_format_f32(a, d.hi[0]), cg_format_f32(b, d.hi[1]), cg_format_f32(c, d.hi[2]);
    fprintf(js, ",\"max\":[%s,%s,%s]}", a, b, c);
    if (has[CG_DRACO_NORMAL]) fprintf(js, ",{\"componentType\":5126,\"count\":%u,\"type\":\"VEC3\"}", d.npoints);
    if (has[CG_DRACO_TEXCOORD]) fprintf(js, ",{\"componentType\":5126,\"count\":%u,\"type\":\"VEC2\"}", d.npoints);
    if (has[CG_DRACO_COLOR])
        fprintf(js, ",{\"componentType\":%d,%s\"count\":%u,\"type\":\"%s\"}", p.in.col_u8 ? 5121 : 5126,
                p.in.col_u8 ? "\"normalized\":true," : "", d.npoints, p.in.col_rgb ? "VEC3" : "VEC4");
    /* indices: 16-bit when every index fits below the restart value */
    fprintf(js, ",{\"componentType\":%d,\"count\":%llu,\"type\":\"SCALAR\"}", d.npoints <= 65535 ? 5123 : 5125,
            3ull * d.nfaces);
    fprintf(js, "],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu}],\"buffers\":[{\"byteLength\":%zu",
            d.size, d.size);
    if (!binary) {
        static const char b64c[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        fputs(",\"uri\":\"data:application/octet-stream;base64,", js);
        for (size_t i = 0; i < d.size; i += 3) {
            uint32_t v = (uint32_t)d.data[i] << 16 | (i + 1 < d.size ? (uint32_t)d.data[i + 1] << 8 : 0) |
                         (i + 2 < d.size ? d.data[i + 2] : 0);
            char q[4] = {b64c[v >> 18], b64c[(v >> 12) & 63], i + 1 < d.size ? b64c[(v >> 6) & 63] : '=',
                         i + 2 < d.size ? b64c[v & 63] : '='};
            fwrite(q, 1, 4, js);
        }
        fputc('"', js);
    }
    fputs("}]}", js);
    prep_free(&p);
    if (fclose(js) != 0 || !json) {
        free(json);
        free(d.data);
        return cg_error_set(err, CG_ERR_NOMEM, "glTF writer: out of memory");
    }

    int e = 0;
#define PUT(op) do { if (!e) { errno = 0; if (!(op)) e = errno ? errno : EIO; } } while (0)
    if (!binary) {
        PUT(fwrite(json, 1, njson, f) == njson);
        PUT(fputc('\n', f) != EOF);
    } else {
        size_t pj = (njson + 3) & ~(size_t)3, pb = (d.size + 3) & ~(size_t)3;
        uint64_t len = 12 + 8 + (uint64_t)pj + 8 + pb;
        if (len > UINT32_MAX) {
            free(json);
            free(d.data);
            return cg_error_set(err, CG_ERR_INVALID, "glTF writer: %llu bytes exceed a GLB's 4 GiB",
                                (unsigned long long)len);
        }
        uint8_t h[20];
        static const uint8_t zero[4];
        memcpy(h, "glTF", 4);
        cg_store_u32le(h + 4, 2);
        cg_store_u32le(h + 8, (uint32_t)len);
        cg_store_u32le(h + 12, (uint32_t)pj);
        cg_store_u32le(h + 16, GLB_JSON);
        PUT(fwrite(h, 1, 20, f) == 20);
        PUT(fwrite(json, 1, njson, f) == njson);
        PUT(fwrite("   ", 1, pj - njson, f) == pj - njson);
        cg_store_u32le(h, (uint32_t)pb);
        cg_store_u32le(h + 4, GLB_BIN);
        PUT(fwrite(h, 1, 8, f) == 8);
        PUT(fwrite(d.data, 1, d.size, f) == d.size);
        PUT(fwrite(zero, 1, pb - d.size, f) == pb - d.size);
    }
    PUT(fflush(f) == 0 && !ferror(f));
#undef PUT
    free(json);
    free(d.data);
    return e ? cg__write_error(err, e) : CG_OK;
}
