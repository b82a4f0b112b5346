// cg_openmesh.cpp - the OpenMesh bridge: OpenMesh's readers and half-edge
// counts behind the C interface of cg_openmesh.h.
//
// One translation unit on purpose: OpenMesh's headers are heavy and this
// keeps the bridge to a single compile.  Every entry point catches all
// exceptions; nothing C++ leaves this file.

#include "cg_openmesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace {

// Default traits: float points (Vec3f), so positions compare bit for bit
// with cg's float arrays.
using Poly = OpenMesh::PolyMesh_ArrayKernelT<>;

// OpenMesh reports every refused face on its global omerr() stream; in an
// oracle that is noise (we count the refusals).  Restores the previous state.
class MuteOpenMesh {
public:
    MuteOpenMesh() : was_enabled_(::omerr().is_enabled()) { ::omerr().disable(); }
    ~MuteOpenMesh() { if (was_enabled_) ::omerr().enable(); }
    MuteOpenMesh(const MuteOpenMesh &) = delete;
    MuteOpenMesh &operator=(const MuteOpenMesh &) = delete;
private:
    bool was_enabled_;
};

cg_result fail_exception(cg_error *err, const char *where) {
    // Called from inside a catch block: rethrow to learn what it was.
    try {
        throw;
    } catch (const std::bad_alloc &) {
        return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory inside OpenMesh", where);
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "%s: OpenMesh threw: %s", where, e.what());
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "%s: OpenMesh threw an unknown exception", where);
    }
}

// Copy an OpenMesh polygon mesh into a cg_mesh (positions and faces).
cg_result to_cg_mesh(const Poly &pm, const char *src, cg_mesh *out, cg_error *err) {
    const size_t nv = pm.n_vertices(), nf = pm.n_faces();
    size_t ncorners = 0;
    bool all_tri = true;
    for (Poly::FaceHandle fh : pm.faces()) {
        size_t k = pm.valence(fh);
        ncorners += k;
        if (k != 3) all_tri = false;
    }
    const size_t lim = std::numeric_limits<uint32_t>::max() - 1;
    if (nv > lim || nf > lim || ncorners > lim)
        return cg_error_set(err, CG_ERR_UNSUPPORTED,
                            "%s: OpenMesh mesh too large for cg (%zu vertices, %zu faces, %zu corners)",
                            src, nv, nf, ncorners);

    cg_mesh m;
    cg_mesh_init(&m);
    cg_result r = cg_mesh_alloc(&m, (uint32_t)nv, 0, (uint32_t)nf, (uint32_t)ncorners, !all_tri, err);
    if (r != CG_OK) return r;
    for (Poly::VertexHandle vh : pm.vertices()) {
        const Poly::Point &p = pm.point(vh);
        float *d = m.pos + 3 * (size_t)vh.idx();
        d[0] = p[0]; d[1] = p[1]; d[2] = p[2];
    }
    uint32_t c = 0, f = 0;
    for (Poly::FaceHandle fh : pm.faces()) {
        if (m.offsets) m.offsets[f] = c;
        for (Poly::VertexHandle vh : pm.fv_range(fh)) m.corners[c++] = (uint32_t)vh.idx();
        f++;
    }
    if (m.offsets) m.offsets[f] = c;
    cg_mesh_compact_offsets(&m);
    r = cg_mesh_validate(&m, err);
    if (r != CG_OK) {
        cg_mesh_free(&m);
        return r;
    }
    cg_mesh_move(out, &m);
    return CG_OK;
}

} // namespace

extern "C" cg_result cg_openmesh_read(const char *path, cg_mesh *out, cg_error *err) {
    if (!path || !out) return cg_error_set(err, CG_ERR_INVALID, "cg_openmesh_read: NULL argument");
    cg_mesh_free(out);
    // OpenMesh only says "could not read": check the file first so a missing
    // file is reported as an i/o error with its reason.
    FILE *f = std::fopen(path, "rb");
    if (!f) return cg_error_set(err, CG_ERR_IO, "%s: cannot open: %s", path, std::strerror(errno));
    std::fclose(f);
    try {
        MuteOpenMesh mute;
        Poly pm;
        OpenMesh::IO::Options opt; // positions and faces only
        if (!OpenMesh::IO::read_mesh(pm, std::string(path), opt))
            return cg_error_set(err, CG_ERR_PARSE, "%s: OpenMesh could not read the file "
                                "(unknown extension or malformed input)", path);
        return to_cg_mesh(pm, path, out, err);
    } catch (...) {
        cg_mesh_free(out);
        return fail_exception(err, path);
    }
}

extern "C" cg_result cg_openmesh_stats_compute(const cg_mesh *m, cg_openmesh_stats *st, cg_error *err) {
    if (!m || !st) return cg_error_set(err, CG_ERR_INVALID, "cg_openmesh_stats: NULL argument");
    std::memset(st, 0, sizeof *st);
    cg_result r = cg_mesh_validate(m, err);
    if (r != CG_OK) return r;
    try {
        MuteOpenMesh mute;
        std::vector<uint32_t> remap(m->nv ? m->nv : 1);
        st->welded_vertices = m->nv ? cg_weld_exact(m->pos, m->nv, remap.data()) : 0;
        st->input_faces = m->nf;

        // One OpenMesh vertex per welded class, created when a face first
        // offers it, so unreferenced vertices never enter the count.
        Poly pm;
        pm.reserve(st->welded_vertices, 0, m->nf);
        std::vector<Poly::VertexHandle> vh(m->nv ? m->nv : 1);
        std::vector<Poly::VertexHandle> face;
        std::vector<uint32_t> sorted;
        for (uint32_t f = 0; f < m->nf; f++) {
            const uint32_t k = cg_mesh_face_size(m, f);
            const uint32_t *idx = cg_mesh_face(m, f);
            sorted.assign(idx, idx + k);
            for (uint32_t &v : sorted) v = remap[v];
            std::vector<uint32_t> welded = sorted;
            std::sort(sorted.begin(), sorted.end());
            if (k < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
                st->repeated_faces++;
                continue;
            }
            face.clear();
            for (uint32_t v : welded) {
                if (!vh[v].is_valid()) {
                    const float *p = m->pos + 3 * (size_t)v;
                    vh[v] = pm.add_vertex(Poly::Point(p[0], p[1], p[2]));
                }
                face.push_back(vh[v]);
            }
            if (pm.add_face(face).is_valid()) {
                st->faces++;
                st->fan_diagonals += k - 3;
            } else {
                st->rejected_faces++;
            }
        }

        // Vertices created for a refused face only may be isolated.
        for (Poly::VertexHandle v : pm.vertices()) {
            if (pm.is_isolated(v)) continue;
            st->vertices++;
            if (pm.is_boundary(v)) st->boundary_vertices++;
            if (!pm.is_manifold(v)) st->nonmanifold_vertices++;
        }
        st->edges = pm.n_edges();
        for (Poly::EdgeHandle e : pm.edges())
            if (pm.is_boundary(e)) st->boundary_edges++;

        // Boundary loops: cycles of boundary halfedges along next_halfedge.
        std::vector<char> seen(pm.n_halfedges(), 0);
        const size_t nh = pm.n_halfedges();
        for (Poly::HalfedgeHandle h : pm.halfedges()) {
            if (!pm.is_boundary(h) || seen[h.idx()]) continue;
            st->boundary_loops++;
            Poly::HalfedgeHandle c = h;
            for (size_t steps = 0; steps <= nh && !seen[c.idx()]; steps++) {
                seen[c.idx()] = 1;
                c = pm.next_halfedge_handle(c);
            }
        }

        // Face-connected components, by flood fill over shared edges.
        std::vector<char> done(pm.n_faces(), 0);
        std::vector<Poly::FaceHandle> stack;
        for (Poly::FaceHandle f : pm.faces()) {
            if (done[f.idx()]) continue;
            st->components++;
            done[f.idx()] = 1;
            stack.push_back(f);
            while (!stack.empty()) {
                Poly::FaceHandle g = stack.back();
                stack.pop_back();
                for (Poly::FaceHandle n : pm.ff_range(g))
                    if (!done[n.idx()]) { done[n.idx()] = 1; stack.push_back(n); }
            }
        }
        st->euler = (int64_t)st->vertices - (int64_t)st->edges + (int64_t)st->faces;
        return CG_OK;
    } catch (...) {
        std::memset(st, 0, sizeof *st);
        return fail_exception(err, "cg_openmesh_stats");
    }
}

extern "C" const char *cg_openmesh_version(void) {
    static const std::string v = std::to_string(OM_GET_VER) + "." + std::to_string(OM_GET_MAJ);
    return v.c_str();
}
