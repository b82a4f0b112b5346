// bench_peers.cpp - C++ peer readers for tests/bench behind cg_bench_peers.h.

#include "cg_bench_peers.h"

#include <tiny_obj_loader.h>

#include <exception>
#include <istream>
#include <new>
#include <streambuf>
#include <string>
#include <vector>

namespace {

// A read-only streambuf over caller memory: tinyobjloader reads std::istream,
// and an istringstream would copy the whole input first.
class MemBuf : public std::streambuf {
public:
    MemBuf(const char *p, size_t n) {
        char *b = const_cast<char *>(p); // never written: the get area only
        setg(b, b, b + n);
    }
};

} // namespace

extern "C" cg_result cg_peer_tinyobj_read(const char *buf, size_t n, cg_peer_counts *out, cg_error *err) {
    if (!buf || !out) return cg_error_set(err, CG_ERR_INVALID, "cg_peer_tinyobj_read: NULL argument");
    *out = cg_peer_counts{};
    try {
        MemBuf mb(buf, n);
        std::istream in(&mb);
        tinyobj::attrib_t attrib;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        std::string warn, msg;
        // no MaterialReader: mtllib lines are ignored, as in our reader
        bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &msg, &in, nullptr,
                                   /*triangulate=*/false, /*default_vcols_fallback=*/false);
        if (!ok)
            return cg_error_set(err, CG_ERR_PARSE, "tinyobjloader: %s", msg.empty() ? "failed" : msg.c_str());
        out->vertices = attrib.vertices.size() / 3;
        for (const tinyobj::shape_t &s : shapes) {
            out->faces += s.mesh.num_face_vertices.size();
            out->corners += s.mesh.indices.size();
        }
        return CG_OK;
    } catch (const std::bad_alloc &) {
        return cg_error_set(err, CG_ERR_NOMEM, "tinyobjloader: out of memory");
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "tinyobjloader threw: %s", e.what());
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "tinyobjloader threw an unknown exception");
    }
}
