// cg_openmesh_decimate.cpp - OpenMesh Decimater + ModQuadricT (see the header).
#include "cg_openmesh_decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cstdlib>
#include <exception>
#include <vector>

namespace {
typedef OpenMesh::TriMesh_ArrayKernelT<> Mesh;
}

extern "C" cg_result cg_openmesh_decimate(const cg_mesh *m, uint32_t target_faces, cg_mesh *out,
                                          cg_error *err) {
    cg_mesh_init(out);
    try {
        std::vector<uint32_t> remap(m->nv ? m->nv : 1);
        cg_weld_exact(m->pos, m->nv, remap.data());
        Mesh mesh;
        std::vector<Mesh::VertexHandle> vh(m->nv);
        for (uint32_t v = 0; v < m->nv; v++)
            if (remap[v] == v) vh[v] = mesh.add_vertex(Mesh::Point(m->pos[3 * v], m->pos[3 * v + 1], m->pos[3 * v + 2]));
        for (uint32_t f = 0; f < m->nf; f++) {
            const uint32_t *c = cg_mesh_face(m, f);
            uint32_t k = cg_mesh_face_size(m, f);
            for (uint32_t i = 1; i + 1 < k; i++) {
                uint32_t a = remap[c[0]], b = remap[c[i]], d = remap[c[i + 1]];
                if (a == b || b == d || a == d) continue;
                mesh.add_face(vh[a], vh[b], vh[d]); // invalid handle when refused: skipped
            }
        }
        OpenMesh::Decimater::DecimaterT<Mesh> dec(mesh);
        OpenMesh::Decimater::ModQuadricT<Mesh>::Handle hq;
        dec.add(hq);
        dec.initialize();
        dec.decimate_to_faces(0, target_faces);
        mesh.garbage_collection();
        cg_result r = cg_mesh_alloc(out, (uint32_t)mesh.n_vertices(), 0, (uint32_t)mesh.n_faces(),
                                    3 * (uint32_t)mesh.n_faces(), 0, err);
        if (r) return r;
        for (auto v : mesh.vertices()) {
            const Mesh::Point &p = mesh.point(v);
            for (int i = 0; i < 3; i++) out->pos[3 * v.idx() + i] = p[i];
        }
        uint32_t n = 0;
        for (auto f : mesh.faces())
            for (auto v : mesh.fv_range(f)) out->corners[n++] = (uint32_t)v.idx();
        return CG_OK;
    } catch (const std::exception &e) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "openmesh decimate: %s", e.what());
    } catch (...) {
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "openmesh decimate: unknown exception");
    }
}
