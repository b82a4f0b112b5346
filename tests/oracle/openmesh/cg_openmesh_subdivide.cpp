/* cg_openmesh_subdivide.cpp - see cg_openmesh_subdivide.h. */
#include "cg_openmesh_subdivide.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/CatmullClarkT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/Sqrt3T.hh>

#include <chrono>
#include <exception>
#include <new>
#include <vector>

namespace {

struct DTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
using Tri = OpenMesh::TriMesh_ArrayKernelT<DTraits>;
using Poly = OpenMesh::PolyMesh_ArrayKernelT<DTraits>;

template <class M> uint32_t build(M &om, const cg_mesh *m) {
    std::vector<uint32_t> remap(m->nv ? m->nv : 1);
    if (m->nv) cg_weld_exact(m->pos, m->nv, remap.data());
    std::vector<typename M::VertexHandle> vh(m->nv);
    for (uint32_t v = 0; v < m->nv; v++)
        if (remap[v] == v) vh[v] = om.add_vertex(typename M::Point(m->pos[3 * v], m->pos[3 * v + 1], m->pos[3 * v + 2]));
    uint32_t rejected = 0;
    std::vector<typename M::VertexHandle> face;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f);
        const uint32_t *c = cg_mesh_face(m, f);
        face.clear();
        for (uint32_t j = 0; j < k; j++) face.push_back(vh[remap[c[j]]]);
        if (!om.add_face(face).is_valid()) rejected++;
    }
    return rejected;
}

template <class M> cg_result to_cg(const M &om, cg_mesh *out, cg_error *err) {
    uint32_t nv = (uint32_t)om.n_vertices(), nf = (uint32_t)om.n_faces();
    uint64_t nc = 0;
    for (auto f : om.faces()) nc += om.valence(f);
    cg_result rc = cg_mesh_alloc(out, nv, 0, nf, (uint32_t)nc, 0, err);
    if (rc != CG_OK) return rc;
    for (auto v : om.vertices()) {
        auto p = om.point(v);
        for (int c = 0; c < 3; c++) out->pos[3 * (size_t)v.idx() + c] = (float)p[c];
    }
    uint32_t k = 0, fi = 0;
    for (auto f : om.faces()) {
        for (auto v : om.fv_range(f)) out->corners[k++] = (uint32_t)v.idx();
        fi++;
        if (out->offsets) out->offsets[fi] = k;
    }
    return CG_OK;
}

template <class M, class S> cg_result run(const cg_mesh *m, unsigned levels, cg_mesh *out, double *seconds,
                                          uint32_t *rejected, cg_error *err) {
    M om;
    uint32_t rej = build(om, m);
    if (rejected) *rejected = rej;
    S sub;
    auto t0 = std::chrono::steady_clock::now();
    sub.attach(om);
    sub(levels);
    sub.detach();
    auto t1 = std::chrono::steady_clock::now();
    if (seconds) *seconds = std::chrono::duration<double>(t1 - t0).count();
    return to_cg(om, out, err);
}

} // namespace

extern "C" cg_result cg_openmesh_subdivide(const cg_mesh *m, int scheme, unsigned levels, cg_mesh *out,
                                           double *seconds, uint32_t *rejected, cg_error *err) {
    cg_mesh_init(out);
    try {
        switch (scheme) {
        case CG_OM_LOOP: return run<Tri, OpenMesh::Subdivider::Uniform::LoopT<Tri, double>>(m, levels, out, seconds, rejected, err);
        case CG_OM_SQRT3: return run<Tri, OpenMesh::Subdivider::Uniform::Sqrt3T<Tri, double>>(m, levels, out, seconds, rejected, err);
        case CG_OM_CATMULL_CLARK:
            return run<Poly, OpenMesh::Subdivider::Uniform::CatmullClarkT<Poly, double>>(m, levels, out, seconds, rejected, err);
        default: return cg_error_set(err, CG_ERR_INVALID, "openmesh subdivide: unknown scheme %d", scheme);
        }
    } catch (const std::bad_alloc &) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "openmesh subdivide: out of memory");
    } catch (const std::exception &e) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_INVALID, "openmesh subdivide: %s", e.what());
    } catch (...) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_INVALID, "openmesh subdivide: unknown exception");
    }
}
