/* cg_openvdb.cpp - see cg_openvdb.h.  Built as the module libcg_openvdb.so
 * (compiled with hidden visibility, linked with cg_openvdb.map), which
 * exports these two functions alone; callers reach them through the
 * trampolines of cg_openvdb_load.c, which load the module on first use. */
#include "cg_openvdb.h"

#include <openvdb/openvdb.h>
#include <openvdb/io/Stream.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <new>
#include <sstream>
#include <string>

#define CG_OPENVDB_EXPORT __attribute__((visibility("default")))

namespace {

void init_once() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

/* An istream over caller memory, no copy. */
struct membuf : std::streambuf {
    membuf(const uint8_t *b, size_t n) {
        char *p = const_cast<char *>(reinterpret_cast<const char *>(b));
        setg(p, p, p + n);
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        char *base = eback();
        off_type cur = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - base : egptr() - base;
        off_type to = cur + off;
        if (to < 0 || to > egptr() - base) return pos_type(off_type(-1));
        setg(base, base + to, egptr());
        return pos_type(to);
    }
    pos_type seekpos(pos_type p, std::ios_base::openmode m) override {
        return seekoff(off_type(p), std::ios_base::beg, m);
    }
};

uint32_t bits(float x) {
    uint32_t u;
    std::memcpy(&u, &x, 4);
    return u;
}

/* One line: OpenVDB messages may hold newlines. */
std::string one_line(const char *s) {
    std::string r(s ? s : "unknown error");
    for (char &c : r)
        if ((unsigned char)c < 0x20 || (unsigned char)c > 0x7e) c = c == '\n' ? ' ' : '?';
    if (r.size() > 200) r = r.substr(0, 200) + "...";
    return r;
}

const int32_t LIMIT = 1 << 30;

bool in_range(const openvdb::Coord &c, int32_t ext) {
    for (int i = 0; i < 3; i++)
        if (c[i] <= -LIMIT || c[i] > LIMIT - ext) return false;
    return true;
}

cg_result convert(const openvdb::FloatGrid &g, const char *src, cg_volume *v, cg_error *err) {
    /* the transform: uniform scale and translation only */
    const openvdb::math::Transform &xf = g.transform();
    if (!xf.isLinear())
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: grid '%.64s' has a non-linear (%s) transform", src,
                            g.getName().c_str(), xf.mapType().c_str());
    openvdb::math::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    double s = m(0, 0);
    bool uniform = std::isfinite(s) && s > 0;
    for (int i = 0; i < 3 && uniform; i++)
        for (int j = 0; j < 3 && uniform; j++) {
            double want = i == j ? s : 0.0;
            uniform = std::fabs(m(i, j) - want) <= 1e-9 * s;
        }
    if (!uniform)
        return cg_error_set(err, CG_ERR_UNSUPPORTED,
                            "%.200s: grid '%.64s': the transform is not a uniform scale and translation (%s); "
                            "cg volumes have cubic voxels",
                            src, g.getName().c_str(), xf.mapType().c_str());
    openvdb::Vec3d t = m.getTranslation();
    float bg = g.background();
    if (!std::isfinite(bg))
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: grid '%.64s': the background is not finite", src,
                            g.getName().c_str());
    cg_vol_class cls = CG_VOL_UNKNOWN;
    if (g.getGridClass() == openvdb::GRID_LEVEL_SET) cls = CG_VOL_LEVEL_SET;
    else if (g.getGridClass() == openvdb::GRID_FOG_VOLUME) cls = CG_VOL_FOG;
    else {
        openvdb::StringMetadata::ConstPtr c = g.getMetadata<openvdb::StringMetadata>("cg_class");
        if (c && c->value() == "unsigned") cls = CG_VOL_UNSIGNED;
    }
    cg_volume_init(v, s, bg, cls);
    for (int c = 0; c < 3; c++) {
        v->origin[c] = t[c];
        if (!std::isfinite(t[c]))
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: grid '%.64s': the translation is not finite", src,
                                g.getName().c_str());
    }
    std::snprintf(v->name, sizeof v->name, "%s", g.getName().c_str());

    const openvdb::FloatTree &tree = g.tree();
    if (tree.leafCount() < UINT32_MAX && cg_volume_reserve(v, (uint32_t)tree.leafCount()))
        return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %llu leaves", src,
                            (unsigned long long)tree.leafCount());
    for (auto it = tree.cbeginLeaf(); it; ++it) {
        const openvdb::FloatTree::LeafNodeType &leaf = *it;
        openvdb::Coord o = leaf.origin();
        if (!in_range(o, 8))
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: leaf (%d,%d,%d) lies beyond +-2^30", src, o[0],
                                o[1], o[2]);
        cg_vol_leaf *l = cg_volume_touch_leaf(v, o[0], o[1], o[2]);
        if (!l) return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory at %u leaves", src, v->nleaves);
        for (openvdb::Index i = 0; i < CG_VOL_LEAF_VOXELS; i++) {
            float x = leaf.getValue(i);
            if (!std::isfinite(x))
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: voxel (%d,%d,%d) is %s", src, o[0] + int(i >> 6),
                                    o[1] + int((i >> 3) & 7), o[2] + int(i & 7), std::isnan(x) ? "NaN" : "infinite");
            l->v[i] = x;
            cg_vol_leaf_set_active(l, i, leaf.isValueOn(i));
        }
    }
    /* tiles of the internal nodes and the root */
    auto it = tree.cbeginValueAll();
    it.setMaxDepth(openvdb::FloatTree::RootNodeType::LEVEL - 1); /* not the leaves' voxels */
    const uint32_t max_leaves = 1u << 24;
    for (; it; ++it) {
        if (it.getLevel() == 0) continue;
        float x = *it;
        bool on = it.isValueOn();
        if (!on && bits(x) == bits(bg)) continue;
        openvdb::CoordBBox b;
        it.getBoundingBox(b);
        openvdb::Coord lo = b.min(), dim = b.dim();
        if (!std::isfinite(x))
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: tile at (%d,%d,%d) is not finite", src, lo[0], lo[1], lo[2]);
        if (dim[0] > 128 || !in_range(lo, dim[0]))
            return cg_error_set(err, CG_ERR_UNSUPPORTED,
                                "%.200s: %s tile of %d^3 voxels at (%d,%d,%d): cg takes tiles of at most 128^3", src,
                                on ? "an active" : "a", dim[0], lo[0], lo[1], lo[2]);
        for (int32_t i = 0; i < dim[0]; i += 8)
            for (int32_t j = 0; j < dim[1]; j += 8)
                for (int32_t k = 0; k < dim[2]; k += 8) {
                    int32_t p[3] = {lo[0] + i, lo[1] + j, lo[2] + k};
                    /* a fog volume's active tiles are its uniform interiors
                     * (what cg writes, see cg_openvdb_write): tiles here too */
                    if (!on || cls == CG_VOL_FOG) {
                        if (cg_volume_set_tile(v, p[0], p[1], p[2], x) != CG_OK)
                            return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory", src);
                        continue;
                    }
                    if (v->nleaves >= max_leaves)
                        return cg_error_set(err, CG_ERR_UNSUPPORTED,
                                            "%.200s: active tiles expand to more than %u leaves", src, max_leaves);
                    cg_vol_leaf *l = cg_volume_touch_leaf(v, p[0], p[1], p[2]);
                    if (!l) return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory", src);
                    for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) l->v[o] = x;
                    std::memset(l->active, 0xff, sizeof l->active);
                }
    }
    return CG_OK;
}

/* The container checked before OpenVDB sees it: OpenVDB reads past the end
 * of a truncated stream without noticing and then allocates or loops on
 * garbage, so every length and offset of the header, the file metadata and
 * the grid descriptors is checked against the bytes first (the grids' own
 * data, from gridPos to endPos, is left to OpenVDB, which checks its
 * compressed blocks). */
struct cursor {
    const uint8_t *b;
    size_t n, p;
    bool take(size_t k) {
        if (n - p < k) return false;
        p += k;
        return true;
    }
    bool u32(uint32_t &x) {
        if (n - p < 4) return false;
        std::memcpy(&x, b + p, 4);
        p += 4;
        return true;
    }
    bool i64(int64_t &x) {
        if (n - p < 8) return false;
        std::memcpy(&x, b + p, 8);
        p += 8;
        return true;
    }
    bool str(std::string *out = nullptr) {
        uint32_t len;
        if (!u32(len) || n - p < len) return false;
        if (out) out->assign(reinterpret_cast<const char *>(b + p), len);
        p += len;
        return true;
    }
};

cg_result precheck(const uint8_t *buf, size_t n, const char *src, cg_error *err) {
    cursor c{buf, n, 0};
    int64_t magic = 0;
    uint32_t version = 0;
    auto trunc = [&](const char *what) {
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: truncated .vdb (%s)", src, c.p, what);
    };
    if (!c.i64(magic) || magic != 0x56444220) return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte 0: not a VDB file", src);
    if (!c.u32(version)) return trunc("file version");
    if (version < 222 || version > openvdb::OPENVDB_FILE_VERSION)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: byte 8: .vdb file version %u (cg reads 222 to %u)", src,
                            version, (unsigned)openvdb::OPENVDB_FILE_VERSION);
    if (!c.take(8 + 1 + 36)) return trunc("header");
    uint32_t count;
    if (!c.u32(count)) return trunc("file metadata");
    for (uint32_t i = 0; i < count; i++) {
        uint32_t size;
        if (!c.str() || !c.str() || !c.u32(size) || !c.take(size)) return trunc("file metadata");
    }
    uint32_t grids;
    if (!c.u32(grids)) return trunc("grid count");
    if (grids > n) return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: %u grids", src, c.p - 4, grids);
    for (uint32_t g = 0; g < grids; g++) {
        std::string name;
        int64_t gpos, bpos, epos;
        if (!c.str(&name) || !c.str() || !c.str() || !c.i64(gpos) || !c.i64(bpos) || !c.i64(epos))
            return trunc("grid descriptor");
        /* a stream written to a pipe has no offsets: the rest is OpenVDB's */
        if (gpos == 0 && bpos == 0 && epos == 0) return CG_OK;
        if (gpos < (int64_t)c.p || bpos < gpos || epos < bpos)
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: grid '%.64s': offsets %lld, %lld, %lld out of order",
                                src, c.p - 24, name.c_str(), (long long)gpos, (long long)bpos, (long long)epos);
        if ((uint64_t)epos > n)
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: truncated .vdb: grid '%.64s' ends at byte %lld",
                                src, n, name.c_str(), (long long)epos);
        /* the grid's head: compression flags, then its metadata */
        cursor h{buf, (size_t)epos, (size_t)gpos};
        uint32_t flags, metas;
        if (!h.u32(flags) || !h.u32(metas)) return trunc("grid metadata");
        for (uint32_t i = 0; i < metas; i++) {
            uint32_t size;
            if (!h.str() || !h.str() || !h.u32(size) || !h.take(size))
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: grid '%.64s': damaged metadata", src, h.p,
                                    name.c_str());
        }
        c.p = (size_t)epos;
    }
    return CG_OK;
}

std::string grid_list(const openvdb::GridPtrVec &grids) {
    std::string s;
    for (const auto &g : grids) {
        if (!g) continue;
        if (!s.empty()) s += ", ";
        s += "'" + g->getName() + "' " + g->valueType();
    }
    return s.empty() ? "none" : s;
}

}  // namespace

extern "C" CG_OPENVDB_EXPORT cg_result cg_openvdb_read(const uint8_t *buf, size_t n, const char *src,
                                                       const char *grid, cg_volume *v, cg_error *err) {
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN);
    if (!src) src = "<memory>";
    cg_result r = CG_OK;
    try {
        init_once();
        if ((r = precheck(buf, n, src, err)) != CG_OK) return r;
        membuf mb(buf, n);
        std::istream is(&mb);
        openvdb::io::Stream stream(is, /*delayLoad=*/false);
        openvdb::GridPtrVecPtr grids = stream.getGrids();
        if (!grids || grids->empty()) return cg_error_set(err, CG_ERR_PARSE, "%.200s: no grid in the file", src);
        openvdb::GridBase::Ptr pick;
        for (const auto &g : *grids) {
            if (!g) continue;
            if (grid ? g->getName() == grid : g->isType<openvdb::FloatGrid>()) {
                pick = g;
                break;
            }
        }
        if (!pick && grid)
            return cg_error_set(err, CG_ERR_INVALID, "%.200s: no grid '%.64s' (grids: %.200s)", src, grid,
                                grid_list(*grids).c_str());
        if (!pick)
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: no float grid (grids: %.200s)", src,
                                grid_list(*grids).c_str());
        openvdb::FloatGrid::Ptr fg = openvdb::gridPtrCast<openvdb::FloatGrid>(pick);
        if (!fg)
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: grid '%.64s' is %s, not float", src,
                                pick->getName().c_str(), pick->valueType().c_str());
        r = convert(*fg, src, v, err);
    } catch (const std::bad_alloc &) {
        r = cg_error_set(err, CG_ERR_NOMEM, "%.200s: OpenVDB: out of memory", src);
    } catch (const std::exception &e) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: OpenVDB: %.250s (corrupt or truncated .vdb)", src,
                         one_line(e.what()).c_str());
    } catch (...) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: OpenVDB: unknown error (corrupt or truncated .vdb)", src);
    }
    if (r != CG_OK) cg_volume_free(v);
    return r;
}

extern "C" CG_OPENVDB_EXPORT cg_result cg_openvdb_write(FILE *f, const cg_volume *v, cg_error *err) {
    try {
        init_once();
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(v->background);
        g->setName(v->name);
        openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(v->voxel);
        xf->postTranslate(openvdb::Vec3d(v->origin[0], v->origin[1], v->origin[2]));
        g->setTransform(xf);
        switch (v->grid_class) {
        case CG_VOL_LEVEL_SET: g->setGridClass(openvdb::GRID_LEVEL_SET); break;
        case CG_VOL_FOG: g->setGridClass(openvdb::GRID_FOG_VOLUME); break;
        case CG_VOL_UNSIGNED:
            g->setGridClass(openvdb::GRID_UNKNOWN);
            g->insertMeta("cg_class", openvdb::StringMetadata("unsigned"));
            break;
        default: g->setGridClass(openvdb::GRID_UNKNOWN); break;
        }
        openvdb::FloatTree &tree = g->tree();
        for (uint32_t i = 0; i < v->nleaves; i++) {
            const cg_vol_leaf *l = v->leaves[i];
            openvdb::FloatTree::LeafNodeType *leaf =
                tree.touchLeaf(openvdb::Coord(l->origin[0], l->origin[1], l->origin[2]));
            for (openvdb::Index o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
                leaf->setValueOnly(o, l->v[o]);
                leaf->setActiveState(o, cg_vol_leaf_is_active(l, o) != 0);
            }
        }
        uint32_t bgb = bits(v->background);
        for (uint32_t n = 0; n < v->nnodes; n++) {
            const cg_vol_node *nd = v->nodes[n];
            for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
                if ((nd->child[s >> 6] >> (s & 63)) & 1u) continue;
                if (bits(nd->tile[s]) == bgb) continue;
                openvdb::Coord c(nd->origin[0] + int32_t(s >> 6) * 8, nd->origin[1] + int32_t((s >> 3) & 7) * 8,
                                 nd->origin[2] + int32_t(s & 7) * 8);
                /* a fog volume's tiles are occupied space (a solid's
                 * interior): active, as OpenVDB's fog convention has it,
                 * so activeVoxelCount and interior masks see the solid */
                tree.addTile(1, c, nd->tile[s], v->grid_class == CG_VOL_FOG);
            }
        }
        std::ostringstream os(std::ios::binary);
        openvdb::GridCPtrVec grids;
        grids.push_back(g);
        openvdb::io::Stream(os).write(grids);
        const std::string &s = os.str();
        if (std::fwrite(s.data(), 1, s.size(), f) != s.size() || std::fflush(f) != 0)
            return cg_error_set(err, CG_ERR_IO, "write error");
    } catch (const std::bad_alloc &) {
        return cg_error_set(err, CG_ERR_NOMEM, "OpenVDB: out of memory");
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "OpenVDB: %.300s", one_line(e.what()).c_str());
    }
    return CG_OK;
}
