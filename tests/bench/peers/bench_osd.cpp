/* bench_osd.cpp - see cg_bench_osd.h. */
#include "cg_bench_osd.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <exception>
#include <memory>
#include <new>
#include <time.h>
#include <vector>

namespace {

using namespace OpenSubdiv;

struct Pt {
    float p[3];
    void Clear(void * = nullptr) { p[0] = p[1] = p[2] = 0.0f; }
    void AddWithWeight(const Pt &s, float w) {
        p[0] += w * s.p[0];
        p[1] += w * s.p[1];
        p[2] += w * s.p[2];
    }
};

double clk(clockid_t id) {
    struct timespec t;
    clock_gettime(id, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

cg_result refine(const cg_mesh *m, int scheme, unsigned levels, cg_osd_stats *st, cg_error *err) {
    // Weld and compact outside the timed span (cg_he's weld is inside cg's
    // time, so this only favours OpenSubdiv).
    std::vector<uint32_t> remap(m->nv ? m->nv : 1), id(m->nv ? m->nv : 1, UINT32_MAX);
    if (m->nv) cg_weld_exact(m->pos, m->nv, remap.data());
    std::vector<int> nvpf, idx;
    std::vector<Pt> base;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f);
        const uint32_t *c = cg_mesh_face(m, f);
        if (scheme == CG_OSD_LOOP && k != 3)
            return cg_error_set(err, CG_ERR_INVALID, "osd refine: face %u has %u corners, Loop needs triangles", f, k);
        nvpf.push_back((int)k);
        for (uint32_t j = 0; j < k; j++) {
            uint32_t v = remap[c[j]];
            if (id[v] == UINT32_MAX) {
                id[v] = (uint32_t)base.size();
                Pt p = {{m->pos[3 * (size_t)v], m->pos[3 * (size_t)v + 1], m->pos[3 * (size_t)v + 2]}};
                base.push_back(p);
            }
            idx.push_back((int)id[v]);
        }
    }
    typedef Far::TopologyDescriptor Desc;
    Desc desc;
    desc.numVertices = (int)base.size();
    desc.numFaces = (int)nvpf.size();
    desc.numVertsPerFace = nvpf.data();
    desc.vertIndicesPerFace = idx.data();
    Sdc::Options so;
    so.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    Sdc::SchemeType type = scheme == CG_OSD_LOOP ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK;

    double w0 = clk(CLOCK_MONOTONIC), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
    std::unique_ptr<Far::TopologyRefiner> r(
        Far::TopologyRefinerFactory<Desc>::Create(desc, Far::TopologyRefinerFactory<Desc>::Options(type, so)));
    if (!r) return cg_error_set(err, CG_ERR_INVALID, "osd refine: TopologyRefinerFactory rejected the mesh");
    Far::TopologyRefiner::UniformOptions uo((int)levels);
    uo.fullTopologyInLastLevel = false;
    r->RefineUniform(uo);
    double w1 = clk(CLOCK_MONOTONIC);
    std::vector<Pt> vb((size_t)r->GetNumVerticesTotal());
    std::copy(base.begin(), base.end(), vb.begin());
    Far::PrimvarRefiner pr(*r);
    Pt *src = vb.data();
    for (int l = 1; l <= (int)levels; l++) {
        Pt *dst = src + r->GetLevel(l - 1).GetNumVertices();
        pr.Interpolate(l, src, dst);
        src = dst;
    }
    double w2 = clk(CLOCK_MONOTONIC), c2 = clk(CLOCK_PROCESS_CPUTIME_ID);
    if (st) {
        st->wall = w2 - w0;
        st->cpu = c2 - c0;
        st->wall_topo = w1 - w0;
        st->nv = (uint64_t)r->GetLevel((int)levels).GetNumVertices();
        st->nf = (uint64_t)r->GetLevel((int)levels).GetNumFaces();
    }
    return CG_OK;
}

} // namespace

extern "C" cg_result cg_osd_refine(const cg_mesh *m, int scheme, unsigned levels, cg_osd_stats *st, cg_error *err) {
    try {
        if (scheme != CG_OSD_LOOP && scheme != CG_OSD_CATMULL_CLARK)
            return cg_error_set(err, CG_ERR_INVALID, "osd refine: unknown scheme %d", scheme);
        return refine(m, scheme, levels, st, err);
    } catch (const std::bad_alloc &) {
        return cg_error_set(err, CG_ERR_NOMEM, "osd refine: out of memory");
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "osd refine: %s", e.what());
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "osd refine: unknown exception");
    }
}
