/* cg_draco.cpp - see cg_draco.h. */
#include "cg_draco.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>

/* Draco trusts the counts in a file's header: 423 crafted bytes make it
 * ask for 5 GiB (found by tests/fuzz/fuzz_drc).  While a buffer decodes,
 * a single allocation larger than the most such a buffer can describe
 * (64 MiB + 4 KiB per input byte) throws bad_alloc, which cg_draco_decode
 * reports as an error instead of the process being killed.  The global
 * operator new of a cg command is this one; outside a decode the cap is 0
 * (none) and it is plain malloc. */
namespace {
thread_local size_t g_alloc_cap = 0;
struct alloc_cap {
    explicit alloc_cap(size_t n) { g_alloc_cap = ((size_t)64 << 20) + (n > ((size_t)1 << 40) ? (size_t)1 << 52 : n << 12); }
    ~alloc_cap() { g_alloc_cap = 0; }
};
} // namespace

void *operator new(size_t n) {
    if (g_alloc_cap && n > g_alloc_cap) throw std::bad_alloc();
    void *p = std::malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    return p;
}
void *operator new[](size_t n) { return operator new(n); }
/* the nothrow forms too, so that every new of the program pairs with the
 * deletes below (malloc and free underneath) */
void *operator new(size_t n, const std::nothrow_t &) noexcept {
    if (g_alloc_cap && n > g_alloc_cap) return nullptr;
    return std::malloc(n ? n : 1);
}
void *operator new[](size_t n, const std::nothrow_t &t) noexcept { return operator new(n, t); }
void operator delete(void *p, const std::nothrow_t &) noexcept { std::free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { std::free(p); }
void operator delete(void *p) noexcept { std::free(p); }
void operator delete[](void *p) noexcept { std::free(p); }
void operator delete(void *p, size_t) noexcept { std::free(p); }
void operator delete[](void *p, size_t) noexcept { std::free(p); }

namespace {

using draco::GeometryAttribute;

/* Copy attribute att (k components wanted, missing ones filled from fill)
 * per point into dst[np * k]. */
bool copy_attribute(const draco::PointAttribute *att, uint32_t np, int k, const float *fill, float *dst) {
    float v[4];
    int have = att->num_components() < k ? att->num_components() : k;
    for (uint32_t p = 0; p < np; p++) {
        draco::AttributeValueIndex ai = att->mapped_index(draco::PointIndex(p));
        if (ai.value() >= att->size()) return false;
        if (!att->ConvertValue<float>(ai, (int8_t)have, v)) return false;
        for (int c = have; c < k; c++) v[c] = fill[c];
        std::memcpy(dst + (size_t)p * k, v, (size_t)k * sizeof(float));
    }
    return true;
}

/* Integer colours mean [0, max]: Draco's ConvertValue only normalises when
 * the attribute says so, glTF and .drc colours often do not. */
float colour_scale(const draco::PointAttribute *att) {
    if (att->normalized()) return 1.0f;
    switch (att->data_type()) {
    case draco::DT_UINT8: return 1.0f / 255.0f;
    case draco::DT_UINT16: return 1.0f / 65535.0f;
    case draco::DT_UINT32: return 1.0f / 4294967295.0f;
    default: return 1.0f;
    }
}

cg_result decode(const uint8_t *buf, size_t n, const char *src, const int32_t *ids, cg_mesh *out, cg_error *err) {
    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(buf), n);
    auto type = draco::Decoder::GetEncodedGeometryType(&db);
    if (!type.ok())
        return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: %s", src, type.status().error_msg());
    if (type.value() != draco::TRIANGULAR_MESH) {
        /* say how many points the cloud has: it is a clearer message */
        draco::DecoderBuffer pb;
        pb.Init(reinterpret_cast<const char *>(buf), n);
        draco::Decoder pd;
        auto pc = pd.DecodePointCloudFromBuffer(&pb);
        if (pc.ok())
            return cg_error_set(err, CG_ERR_PARSE, "%s: Draco point cloud (%u points, no faces): not a mesh", src,
                                (unsigned)pc.value()->num_points());
        return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: not a triangle mesh (no faces)", src);
    }
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok()) return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: %s", src, res.status().error_msg());
    const draco::Mesh &m = *res.value();
    uint32_t np = m.num_points(), nf = m.num_faces();
    if (nf == 0) return cg_error_set(err, CG_ERR_PARSE, "%s: Draco mesh with %u points and no faces", src, np);
    if (nf > UINT32_MAX / 3) return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: Draco: %u faces: too many", src, nf);

    static const GeometryAttribute::Type types[CG_DRACO_NSEM] = {GeometryAttribute::POSITION, GeometryAttribute::NORMAL,
                                                                 GeometryAttribute::TEX_COORD, GeometryAttribute::COLOR};
    static const char *const names[CG_DRACO_NSEM] = {"POSITION", "NORMAL", "TEX_COORD", "COLOR"};
    const draco::PointAttribute *att[CG_DRACO_NSEM];
    for (int s = 0; s < CG_DRACO_NSEM; s++) {
        if (!ids) {
            att[s] = m.GetNamedAttribute(types[s]);
        } else if (ids[s] < 0) {
            att[s] = nullptr;
        } else if (!(att[s] = m.GetAttributeByUniqueId((uint32_t)ids[s]))) {
            return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: no attribute with unique id %d (for %s)", src,
                                (int)ids[s], names[s]);
        }
    }
    if (!att[CG_DRACO_POSITION]) return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: no POSITION attribute", src);
    if (att[CG_DRACO_POSITION]->num_components() != 3)
        return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: POSITION has %d components, 3 needed", src,
                            (int)att[CG_DRACO_POSITION]->num_components());

    unsigned flags = (att[CG_DRACO_NORMAL] ? CG_ATTR_NORMAL : 0) | (att[CG_DRACO_TEXCOORD] ? CG_ATTR_UV : 0) |
                     (att[CG_DRACO_COLOR] ? CG_ATTR_COLOR : 0);
    cg_result r = cg_mesh_alloc(out, np, flags, nf, 3 * nf, 0, err);
    if (r != CG_OK) return r;
    static const float zero[4] = {0, 0, 0, 0}, opaque[4] = {0, 0, 0, 1};
    float *dst[CG_DRACO_NSEM] = {out->pos, out->nrm, out->uv, out->col};
    static const int comps[CG_DRACO_NSEM] = {3, 3, 2, 4};
    for (int s = 0; s < CG_DRACO_NSEM; s++) {
        if (!att[s]) continue;
        if (!copy_attribute(att[s], np, comps[s], s == CG_DRACO_COLOR ? opaque : zero, dst[s])) {
            cg_mesh_free(out);
            return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: %s attribute values cannot be read", src, names[s]);
        }
    }
    if (out->col) {
        float k = colour_scale(att[CG_DRACO_COLOR]);
        int nc = att[CG_DRACO_COLOR]->num_components();
        for (size_t i = 0; i < (size_t)np; i++)
            for (int c = 0; c < (nc < 4 ? nc : 4); c++) out->col[4 * i + c] *= k;
    }
    for (uint32_t f = 0; f < nf; f++) {
        const draco::Mesh::Face &face = m.face(draco::FaceIndex(f));
        for (int c = 0; c < 3; c++) {
            uint32_t v = face[c].value();
            if (v >= np) {
                cg_mesh_free(out);
                return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: face %u has point %u out of range (%u points)", src,
                                    f, v, np);
            }
            out->corners[3 * (size_t)f + c] = v;
        }
    }
    return CG_OK;
}

} // namespace

extern "C" cg_result cg_draco_decode(const uint8_t *buf, size_t n, const char *src, const int32_t *ids, cg_mesh *out,
                                     cg_error *err) {
    cg_mesh_init(out);
    try {
        alloc_cap cap(n);
        return decode(buf, n, src, ids, out, err);
    } catch (const std::bad_alloc &) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "%s: Draco: out of memory", src);
    } catch (const std::exception &e) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: %s", src, e.what());
    } catch (...) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_PARSE, "%s: Draco: decoder failed", src);
    }
}

/* ---- encoder ---------------------------------------------------------------- */

namespace {

/* Settings as draco_encoder takes them: bits (0 = not quantised) and the
 * compression level; zero fields are its defaults. */
int bits_of(int v, int def) { return v == 0 ? def : v == CG_DRACO_NONE ? 0 : v; }

/* k components per vertex, from src with stride floats per vertex. */
int add_float_attribute(draco::Mesh &mesh, GeometryAttribute::Type type, int k, int stride, uint32_t nv,
                        const float *src) {
    GeometryAttribute ga;
    ga.Init(type, nullptr, (uint8_t)k, draco::DT_FLOAT32, false, sizeof(float) * k, 0);
    int id = mesh.AddAttribute(ga, true, nv);
    draco::PointAttribute *att = mesh.attribute(id);
    float v[4];
    for (uint32_t i = 0; i < nv; i++) {
        std::memcpy(v, src + (size_t)i * stride, sizeof(float) * k);
        att->SetAttributeValue(draco::AttributeValueIndex(i), v);
    }
    return id;
}

cg_result encode(const cg_draco_input *in, const cg_draco_settings *s, cg_draco_output *out, cg_error *err) {
    static const cg_draco_settings defaults = {};
    if (!s) s = &defaults;
    if (!in->pos || !in->tri || in->ntri == 0)
        return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: no triangles (Draco meshes need faces)");
    const int qp = bits_of(s->qp, 11), qn = bits_of(s->qn, 8), qt = bits_of(s->qt, 10), qc = bits_of(s->qc, 8);
    const int level = s->level == 0 ? 7 : s->level == CG_DRACO_NONE ? 0 : s->level;
    const int bits[4] = {qp, qn, qt, qc};
    static const char *const opt_names[4] = {"position", "normal", "uv", "colour"};
    for (int k = 0; k < 4; k++)
        if (bits[k] < 0 || bits[k] > 30)
            return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: %d %s quantisation bits (0..30)", bits[k],
                                opt_names[k]);
    if (qn == 1) return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: normals need 2 or more quantisation bits");
    if (level < 0 || level > 10)
        return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: compression level %d (0..10)", level);
    const uint32_t nv = in->nv;
    for (size_t i = 0; i < 3 * (size_t)in->ntri; i++)
        if (in->tri[i] >= nv)
            return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: triangle %zu has vertex %u out of range (%u vertices)",
                                i / 3, in->tri[i], nv);

    draco::Mesh mesh;
    mesh.set_num_points(nv);
    mesh.SetNumFaces(in->ntri);
    for (uint32_t f = 0; f < in->ntri; f++) {
        const uint32_t *t = in->tri + 3 * (size_t)f;
        draco::Mesh::Face face = {draco::PointIndex(t[0]), draco::PointIndex(t[1]), draco::PointIndex(t[2])};
        mesh.SetFace(draco::FaceIndex(f), face);
    }
    int att[CG_DRACO_NSEM] = {-1, -1, -1, -1};
    att[CG_DRACO_POSITION] = add_float_attribute(mesh, GeometryAttribute::POSITION, 3, 3, nv, in->pos);
    if (in->nrm) att[CG_DRACO_NORMAL] = add_float_attribute(mesh, GeometryAttribute::NORMAL, 3, 3, nv, in->nrm);
    if (in->uv) att[CG_DRACO_TEXCOORD] = add_float_attribute(mesh, GeometryAttribute::TEX_COORD, 2, 2, nv, in->uv);
    if (in->col) {
        const int k = in->col_rgb ? 3 : 4;
        if (in->col_u8) {
            GeometryAttribute ga;
            ga.Init(GeometryAttribute::COLOR, nullptr, (uint8_t)k, draco::DT_UINT8, true, (int64_t)k, 0);
            int id = mesh.AddAttribute(ga, true, nv);
            draco::PointAttribute *a = mesh.attribute(id);
            uint8_t v[4];
            for (uint32_t i = 0; i < nv; i++) {
                for (int c = 0; c < k; c++) {
                    float x = in->col[4 * (size_t)i + c] * 255.0f;
                    v[c] = (uint8_t)(x <= 0 ? 0 : x >= 255 ? 255 : (int)std::lround(x));
                }
                a->SetAttributeValue(draco::AttributeValueIndex(i), v);
            }
            att[CG_DRACO_COLOR] = id;
        } else {
            att[CG_DRACO_COLOR] = add_float_attribute(mesh, GeometryAttribute::COLOR, k, 4, nv, in->col);
        }
    }
    /* as draco_encoder's readers do: shared values, then shared points */
    mesh.DeduplicateAttributeValues();
    mesh.DeduplicatePointIds();

    draco::Encoder enc;
    if (qp > 0) enc.SetAttributeQuantization(GeometryAttribute::POSITION, qp);
    if (qn > 0) enc.SetAttributeQuantization(GeometryAttribute::NORMAL, qn);
    if (qt > 0) enc.SetAttributeQuantization(GeometryAttribute::TEX_COORD, qt);
    if (qc > 0 && in->col && !in->col_u8) enc.SetAttributeQuantization(GeometryAttribute::COLOR, qc);
    enc.SetSpeedOptions(10 - level, 10 - level);
    if (s->method == CG_DRACO_SEQUENTIAL) enc.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    else if (s->method == CG_DRACO_EDGEBREAKER) enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    draco::EncoderBuffer eb;
    draco::Status st = enc.EncodeMeshToBuffer(mesh, &eb);
    if (!st.ok()) return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: %s", st.error_msg());

    /* decode what was made: the counts and bounds a reader will see */
    draco::DecoderBuffer db;
    db.Init(eb.data(), eb.size());
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: its own output does not decode: %s",
                            res.status().error_msg());
    const draco::Mesh &dm = *res.value();
    const draco::PointAttribute *dp = nullptr;
    for (int k = 0; k < CG_DRACO_NSEM; k++) {
        out->ids[k] = att[k] < 0 ? -1 : (int32_t)mesh.attribute(att[k])->unique_id();
        if (att[k] >= 0 && !dm.GetAttributeByUniqueId((uint32_t)out->ids[k]))
            return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: the %s attribute did not come back", opt_names[k]);
    }
    dp = dm.GetAttributeByUniqueId((uint32_t)out->ids[CG_DRACO_POSITION]);
    out->npoints = dm.num_points();
    out->nfaces = dm.num_faces();
    if (!out->nfaces) return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: every triangle was dropped (degenerate)");
    for (int c = 0; c < 3; c++) out->lo[c] = FLT_MAX, out->hi[c] = -FLT_MAX;
    for (uint32_t i = 0; i < dp->size(); i++) {
        float v[3];
        if (!dp->ConvertValue<float>(draco::AttributeValueIndex(i), 3, v))
            return cg_error_set(err, CG_ERR_INVALID, "Draco encoder: decoded positions cannot be read");
        for (int c = 0; c < 3; c++) {
            if (v[c] < out->lo[c]) out->lo[c] = v[c];
            if (v[c] > out->hi[c]) out->hi[c] = v[c];
        }
    }
    out->data = static_cast<uint8_t *>(std::malloc(eb.size() ? eb.size() : 1));
    if (!out->data) return cg_error_set(err, CG_ERR_NOMEM, "Draco encoder: out of memory");
    std::memcpy(out->data, eb.data(), eb.size());
    out->size = eb.size();
    return CG_OK;
}

} // namespace

extern "C" cg_result cg_draco_encode(const cg_draco_input *in, const cg_draco_settings *s, cg_draco_output *out,
                                     cg_error *err) {
    std::memset(out, 0, sizeof *out);
    for (int k = 0; k < CG_DRACO_NSEM; k++) out->ids[k] = -1;
    cg_result r;
    try {
        r = encode(in, s, out, err);
    } catch (const std::bad_alloc &) {
        r = cg_error_set(err, CG_ERR_NOMEM, "Draco encoder: out of memory");
    } catch (const std::exception &e) {
        r = cg_error_set(err, CG_ERR_INVALID, "Draco encoder: %s", e.what());
    } catch (...) {
        r = cg_error_set(err, CG_ERR_INVALID, "Draco encoder: failed");
    }
    if (r != CG_OK) {
        std::free(out->data);
        out->data = nullptr;
        out->size = 0;
    }
    return r;
}
