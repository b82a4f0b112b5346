// vdb_peer.cpp - OpenVDB peer of the volume benchmark (issue 14; driven by
// tests/bench/volume.sh, see tests/bench/README.md).  Self-contained: its own
// small mesh reader, nothing from lib/.
//
//   vdb_peer tolevelset MESH N [--band W] [--threads T] [-o OUT.vdb]
//   vdb_peer solid MESH N [--band W] [--threads T] [--against OURS.vdb]
//   vdb_peer tree MESH --voxel H [--band W] [--threads T]   (tests/bench/octree.sh)
//   vdb_peer tomesh IN.vdb [--iso V] [--adaptivity A] [--threads T] [-o OUT.ply]
//   vdb_peer sample IN.vdb POINTS.bin          (float32 values to stdout)
//   vdb_peer compare A.vdb B.vdb [--threads T]
//   vdb_peer stats IN.vdb
//   vdb_peer dense N -o OUT.vdb [--threads T]
//   vdb_peer raw N -o OUT.raw
//
// Every subcommand but sample prints one JSON line on stdout.  Errors: one
// line on stderr, exit 3 (unreadable or bad input) or 2 (usage).

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using openvdb::Vec3s;
using openvdb::Vec3I;
using openvdb::Vec4I;

struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct Usage : std::runtime_error {
    using std::runtime_error::runtime_error;
};

double wall_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double cpu_now() { // CPU time of the whole process (all threads)
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// ---------------------------------------------------------------- mesh reader
struct Mesh {
    std::vector<Vec3s> v;
    std::vector<Vec3I> t;
};

std::string lower_ext(const std::string &path) {
    size_t d = path.find_last_of('.');
    if (d == std::string::npos) return "";
    std::string e = path.substr(d + 1);
    for (auto &c : e) c = (char)std::tolower((unsigned char)c);
    return e;
}

std::string slurp(const std::string &path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw BadInput("cannot open " + path);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Fan-triangulate one polygon of n >= 3 vertex indices, checked against nv.
void add_poly(Mesh &m, const std::vector<long long> &idx, const std::string &what) {
    if (idx.size() < 3) return; // points and edges carry no surface
    const long long nv = (long long)m.v.size();
    for (long long i : idx)
        if (i < 0 || i >= nv) throw BadInput(what + ": vertex index " + std::to_string(i) + " out of range");
    for (size_t k = 1; k + 1 < idx.size(); ++k)
        m.t.emplace_back((uint32_t)idx[0], (uint32_t)idx[k], (uint32_t)idx[k + 1]);
}

// ---- OBJ: v x y z [w], f a[/b[/c]] ... (negative = relative); rest ignored.
void read_obj(const std::string &s, Mesh &m) {
    size_t p = 0, n = s.size();
    std::vector<long long> idx;
    size_t line = 0;
    while (p < n) {
        size_t e = s.find('\n', p);
        if (e == std::string::npos) e = n;
        ++line;
        const char *a = s.data() + p, *b = s.data() + e;
        while (a < b && (*a == ' ' || *a == '\t')) ++a;
        if (b - a >= 2 && a[0] == 'v' && (a[1] == ' ' || a[1] == '\t')) {
            std::string l(a + 2, b);
            float x, y, z;
            if (std::sscanf(l.c_str(), "%f %f %f", &x, &y, &z) != 3)
                throw BadInput("obj line " + std::to_string(line) + ": bad vertex");
            m.v.emplace_back(x, y, z);
        } else if (b - a >= 2 && a[0] == 'f' && (a[1] == ' ' || a[1] == '\t')) {
            idx.clear();
            const char *q = a + 2;
            while (q < b) {
                while (q < b && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
                if (q >= b) break;
                char *end;
                long long i = std::strtoll(q, &end, 10);
                if (end == q) throw BadInput("obj line " + std::to_string(line) + ": bad face");
                if (i < 0) i = (long long)m.v.size() + i; else i -= 1;
                idx.push_back(i);
                q = end;
                while (q < b && *q != ' ' && *q != '\t' && *q != '\r') ++q; // skip /vt/vn
            }
            add_poly(m, idx, "obj line " + std::to_string(line));
        }
        p = e + 1;
    }
}

// ---- OFF: [ST][C][N]OFF header (the counts may follow it without a space),
// counts, vertices, faces "n i0 .. in-1"; # comments.  Plain OFF is read as
// tokens (line breaks anywhere); with C or N the extra per-vertex columns
// vary, so vertices are then one per line and their first three numbers used.
void read_off(const std::string &s, Mesh &m) {
    std::string clean;
    clean.reserve(s.size());
    bool com = false;
    for (char c : s) {
        if (c == '#') com = true;
        if (c == '\n') com = false;
        clean.push_back(com ? ' ' : c);
    }
    std::istringstream in(clean);
    std::string head;
    in >> head;
    size_t o = head.find("OFF");
    if (o == std::string::npos) throw BadInput("off: no OFF header");
    const std::string prefix = head.substr(0, o), tail = head.substr(o + 3);
    const bool per_line = prefix.find('C') != std::string::npos || prefix.find('N') != std::string::npos;
    if (prefix.find('4') != std::string::npos || prefix.find('n') != std::string::npos)
        throw BadInput("off: 4OFF / nOFF not supported");
    long long nv = -1, nf = -1, ne = 0;
    if (!tail.empty()) {
        char *e;
        nv = std::strtoll(tail.c_str(), &e, 10);
        if (*e) throw BadInput("off: bad header " + head);
        if (!(in >> nf >> ne)) throw BadInput("off: bad counts");
    } else if (!(in >> nv >> nf >> ne)) {
        throw BadInput("off: bad counts");
    }
    if (nv < 0 || nf < 0) throw BadInput("off: bad counts");
    m.v.reserve((size_t)nv);
    if (per_line) {
        std::string rest;
        std::getline(in, rest); // end of the counts line
        for (long long i = 0; i < nv;) {
            std::string l;
            if (!std::getline(in, l)) throw BadInput("off: truncated vertices");
            if (l.find_first_not_of(" \t\r") == std::string::npos) continue;
            std::istringstream ls(l);
            float x, y, z;
            if (!(ls >> x >> y >> z)) throw BadInput("off: bad vertex");
            m.v.emplace_back(x, y, z);
            ++i;
        }
    } else {
        for (long long i = 0; i < nv; ++i) {
            float x, y, z;
            if (!(in >> x >> y >> z)) throw BadInput("off: bad or truncated vertex");
            m.v.emplace_back(x, y, z);
        }
    }
    std::vector<long long> idx;
    for (long long f = 0; f < nf; ++f) {
        long long k;
        if (!(in >> k) || k < 0 || k > (1 << 20)) throw BadInput("off: bad face");
        idx.resize((size_t)k);
        for (long long j = 0; j < k; ++j)
            if (!(in >> idx[(size_t)j])) throw BadInput("off: truncated face");
        // face colours, if any, end the line: skip to it
        in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
        add_poly(m, idx, "off face " + std::to_string(f));
    }
}

// ---- STL: binary (size 84 + 50 n), else ASCII "vertex x y z" triples.
void read_stl(const std::string &s, Mesh &m) {
    if (s.size() >= 84) {
        uint32_t n;
        std::memcpy(&n, s.data() + 80, 4);
        if ((uint64_t)84 + (uint64_t)50 * n == s.size()) {
            m.v.reserve((size_t)n * 3);
            m.t.reserve(n);
            for (uint32_t i = 0; i < n; ++i) {
                const char *r = s.data() + 84 + (size_t)50 * i + 12;
                for (int c = 0; c < 3; ++c) {
                    float xyz[3];
                    std::memcpy(xyz, r + 12 * c, 12);
                    m.v.emplace_back(xyz[0], xyz[1], xyz[2]);
                }
                m.t.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
            }
            return;
        }
    }
    if (s.compare(0, 5, "solid") != 0) throw BadInput("stl: neither binary (size mismatch) nor ascii");
    std::istringstream in(s);
    std::string w;
    int k = 0;
    while (in >> w) {
        if (w == "vertex") {
            float x, y, z;
            if (!(in >> x >> y >> z)) throw BadInput("stl: bad vertex");
            m.v.emplace_back(x, y, z);
            if (++k == 3) {
                uint32_t b = (uint32_t)m.v.size() - 3;
                m.t.emplace_back(b, b + 1, b + 2);
                k = 0;
            }
        } else if (w == "endloop") {
            k = 0;
        }
    }
}

// ---- PLY: ascii / binary_little_endian / binary_big_endian; vertex x y z of
// any scalar type, face list vertex_indices|vertex_index; other elements skipped.
enum PType { P_I8, P_U8, P_I16, P_U16, P_I32, P_U32, P_F32, P_F64, P_BAD };
PType ptype(const std::string &t) {
    if (t == "char" || t == "int8") return P_I8;
    if (t == "uchar" || t == "uint8") return P_U8;
    if (t == "short" || t == "int16") return P_I16;
    if (t == "ushort" || t == "uint16") return P_U16;
    if (t == "int" || t == "int32") return P_I32;
    if (t == "uint" || t == "uint32") return P_U32;
    if (t == "float" || t == "float32") return P_F32;
    if (t == "double" || t == "float64") return P_F64;
    return P_BAD;
}
int psize(PType t) {
    static const int sz[] = {1, 1, 2, 2, 4, 4, 4, 8, 0};
    return sz[t];
}
struct PProp {
    std::string name;
    bool list = false;
    PType count = P_BAD, type = P_BAD;
};
struct PElem {
    std::string name;
    long long n = 0;
    std::vector<PProp> props;
};

struct PlyIn {
    const std::string &s;
    size_t p;
    int fmt; // 0 ascii, 1 LE, 2 BE
    double get(PType t) {
        if (fmt == 0) {
            while (p < s.size() && std::isspace((unsigned char)s[p])) ++p;
            if (p >= s.size()) throw BadInput("ply: truncated ascii data");
            const char *b = s.c_str() + p;
            char *e;
            double v = std::strtod(b, &e);
            if (e == b) throw BadInput("ply: bad ascii number");
            p += (size_t)(e - b);
            return v;
        }
        int n = psize(t);
        if (p + (size_t)n > s.size()) throw BadInput("ply: truncated binary data");
        unsigned char b[8];
        std::memcpy(b, s.data() + p, (size_t)n);
        p += (size_t)n;
        if (fmt == 2) std::reverse(b, b + n);
        switch (t) {
        case P_I8: { int8_t v; std::memcpy(&v, b, 1); return v; }
        case P_U8: return b[0];
        case P_I16: { int16_t v; std::memcpy(&v, b, 2); return v; }
        case P_U16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
        case P_I32: { int32_t v; std::memcpy(&v, b, 4); return v; }
        case P_U32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
        case P_F32: { float v; std::memcpy(&v, b, 4); return v; }
        case P_F64: { double v; std::memcpy(&v, b, 8); return v; }
        default: throw BadInput("ply: bad type");
        }
    }
};

void read_ply(const std::string &s, Mesh &m) {
    if (s.compare(0, 3, "ply") != 0) throw BadInput("ply: no 'ply' magic");
    size_t he = s.find("end_header");
    if (he == std::string::npos) throw BadInput("ply: no end_header");
    size_t body = s.find('\n', he);
    if (body == std::string::npos) throw BadInput("ply: no data");
    ++body;
    std::istringstream hs(s.substr(0, he));
    std::string line;
    int fmt = -1;
    std::vector<PElem> elems;
    while (std::getline(hs, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream ls(line);
        std::string w;
        ls >> w;
        if (w == "format") {
            std::string f;
            ls >> f;
            fmt = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
            if (fmt < 0) throw BadInput("ply: unknown format " + f);
        } else if (w == "element") {
            PElem e;
            ls >> e.name >> e.n;
            if (e.n < 0) throw BadInput("ply: bad element count");
            elems.push_back(e);
        } else if (w == "property") {
            if (elems.empty()) throw BadInput("ply: property before element");
            PProp pr;
            std::string t;
            ls >> t;
            if (t == "list") {
                std::string c, v;
                ls >> c >> v >> pr.name;
                pr.list = true;
                pr.count = ptype(c);
                pr.type = ptype(v);
                if (pr.count == P_BAD || pr.type == P_BAD) throw BadInput("ply: bad list type");
            } else {
                ls >> pr.name;
                pr.type = ptype(t);
                if (pr.type == P_BAD) throw BadInput("ply: bad property type " + t);
            }
            elems.back().props.push_back(pr);
        }
    }
    if (fmt < 0) throw BadInput("ply: no format line");
    PlyIn in{s, body, fmt};
    std::vector<long long> idx;
    for (const PElem &e : elems) {
        const bool isv = e.name == "vertex", isf = e.name == "face";
        int ix = -1, iy = -1, iz = -1, il = -1;
        for (int k = 0; k < (int)e.props.size(); ++k) {
            const std::string &n = e.props[(size_t)k].name;
            if (n == "x") ix = k;
            if (n == "y") iy = k;
            if (n == "z") iz = k;
            if (e.props[(size_t)k].list && (n == "vertex_indices" || n == "vertex_index") && il < 0) il = k;
        }
        if (isv && (ix < 0 || iy < 0 || iz < 0)) throw BadInput("ply: vertex without x y z");
        if (isv) m.v.reserve((size_t)e.n);
        for (long long r = 0; r < e.n; ++r) {
            double xyz[3] = {0, 0, 0};
            for (int k = 0; k < (int)e.props.size(); ++k) {
                const PProp &pr = e.props[(size_t)k];
                if (pr.list) {
                    double c = in.get(pr.count);
                    if (c < 0 || c > (1 << 20)) throw BadInput("ply: bad list length");
                    long long cnt = (long long)c;
                    if (isf && k == il) {
                        idx.resize((size_t)cnt);
                        for (long long j = 0; j < cnt; ++j) idx[(size_t)j] = (long long)in.get(pr.type);
                    } else if (fmt != 0) {
                        in.p += (size_t)cnt * (size_t)psize(pr.type);
                    } else {
                        for (long long j = 0; j < cnt; ++j) in.get(pr.type);
                    }
                } else {
                    double v = in.get(pr.type);
                    if (isv) {
                        if (k == ix) xyz[0] = v;
                        else if (k == iy) xyz[1] = v;
                        else if (k == iz) xyz[2] = v;
                    }
                }
            }
            if (isv) m.v.emplace_back((float)xyz[0], (float)xyz[1], (float)xyz[2]);
            if (isf && il >= 0) add_poly(m, idx, "ply face " + std::to_string(r));
        }
    }
}

Mesh read_mesh(const std::string &path) {
    std::string s = slurp(path);
    std::string e = lower_ext(path);
    Mesh m;
    if (e == "ply") read_ply(s, m);
    else if (e == "obj") read_obj(s, m);
    else if (e == "stl") read_stl(s, m);
    else if (e == "off") read_off(s, m);
    else throw BadInput("unknown mesh extension '" + e + "' (ply obj stl off)");
    if (m.v.empty() || m.t.empty()) throw BadInput(path + ": no triangles");
    for (const Vec3s &p : m.v)
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw BadInput(path + ": non-finite vertex coordinate");
    return m;
}

// ---------------------------------------------------------------- grid I/O
openvdb::FloatGrid::Ptr read_float_grid(const std::string &path) {
    openvdb::io::File f(path);
    try {
        f.open(false); // no delayed loading: every leaf buffer resident, so memUsage() is the real figure
    } catch (const std::exception &e) {
        throw BadInput("cannot read " + path + ": " + e.what());
    }
    openvdb::GridPtrVecPtr grids = f.getGrids();
    f.close();
    for (auto &g : *grids)
        if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) return fg;
    throw BadInput(path + ": no float grid");
}

void write_grid(const std::string &path, openvdb::GridBase::Ptr g) {
    openvdb::io::File f(path);
    openvdb::GridPtrVec v{g};
    try {
        f.write(v);
        f.close();
    } catch (const std::exception &e) {
        throw BadInput("cannot write " + path + ": " + e.what());
    }
}

const char *class_name(openvdb::GridClass c) {
    switch (c) {
    case openvdb::GRID_LEVEL_SET: return "level_set";
    case openvdb::GRID_FOG_VOLUME: return "fog_volume";
    case openvdb::GRID_STAGGERED: return "staggered";
    default: return "unknown";
    }
}

// ---------------------------------------------------------------- options
struct Args {
    std::vector<std::string> pos;
    std::string out, against;
    double band = 3, iso = 0, adapt = 0, voxel = 0;
    int threads = 2;
};

Args parse(int argc, char **argv, int first) {
    Args a;
    for (int i = first; i < argc; ++i) {
        std::string s = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) throw Usage(s + " needs a value");
            return argv[++i];
        };
        auto num = [&]() -> double {
            std::string v = val();
            char *e;
            double d = std::strtod(v.c_str(), &e);
            if (*e || v.empty() || !std::isfinite(d)) throw Usage(s + ": bad number '" + v + "'");
            return d;
        };
        if (s == "-o") a.out = val();
        else if (s == "--against") a.against = val();
        else if (s == "--band") a.band = num();
        else if (s == "--iso") a.iso = num();
        else if (s == "--adaptivity") a.adapt = num();
        else if (s == "--threads") a.threads = (int)num();
        else if (s == "--voxel") a.voxel = num();
        else if (s.size() > 1 && s[0] == '-' && !std::isdigit((unsigned char)s[1])) throw Usage("unknown option " + s);
        else a.pos.push_back(s);
    }
    if (a.threads < 1) throw Usage("--threads must be >= 1");
    return a;
}

long parse_n(const std::string &s) {
    char *e;
    long n = std::strtol(s.c_str(), &e, 10);
    if (*e || n < 2 || n > 8192) throw Usage("N must be an integer in 2..8192");
    return n;
}

// The voxel of resolution N: the longest side of the mesh's box / N (as
// cg's --resolution).
double voxel_of(const Mesh &m, long N, const std::string &path) {
    Vec3s lo = m.v[0], hi = m.v[0];
    for (const Vec3s &p : m.v) {
        lo = openvdb::math::minComponent(lo, p);
        hi = openvdb::math::maxComponent(hi, p);
    }
    const double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    if (!(side > 0)) throw BadInput(path + ": degenerate bounding box");
    return side / (double)N;
}

// MESH N of tolevelset and solid: the mesh, its read time and the voxel.
struct MeshAt {
    Mesh m;
    long N;
    double read_s, voxel;
};
MeshAt mesh_at(const Args &a) {
    MeshAt r;
    r.N = parse_n(a.pos[1]);
    if (a.band < 1) throw Usage("--band must be >= 1");
    double t0 = wall_now();
    r.m = read_mesh(a.pos[0]);
    r.read_s = wall_now() - t0;
    r.voxel = voxel_of(r.m, r.N, a.pos[0]);
    return r;
}

// ---------------------------------------------------------------- subcommands
int cmd_tolevelset(const Args &a) {
    if (a.pos.size() != 2) throw Usage("tolevelset MESH N [--band W] [--threads T] [-o OUT.vdb]");
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    MeshAt in = mesh_at(a);
    const long N = in.N;
    const Mesh &m = in.m;
    const double read_s = in.read_s, voxel = in.voxel;
    auto xform = openvdb::math::Transform::createLinearTransform(voxel);
    double c0 = cpu_now(), w0 = wall_now();
    openvdb::FloatGrid::Ptr g = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, m.v, m.t, (float)a.band);
    double secs = wall_now() - w0, cpus = cpu_now() - c0;
    g->setName("surface");
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    const auto act = g->activeVoxelCount();
    const auto leaves = g->tree().leafCount();
    const auto bytes = g->memUsage();
    std::printf("{\"tool\":\"openvdb\",\"op\":\"tolevelset\",\"mesh\":\"%s\",\"n\":%ld,\"band\":%g,\"threads\":%d,"
                "\"voxel\":%.9g,\"vertices\":%zu,\"triangles\":%zu,\"read_seconds\":%.6f,\"seconds\":%.6f,"
                "\"cpu_seconds\":%.6f,\"active_voxels\":%llu,\"leaf_nodes\":%llu,\"bytes\":%llu,"
                "\"bytes_per_active\":%.4f}\n",
                a.pos[0].c_str(), N, a.band, a.threads, voxel, m.v.size(), m.t.size(), read_s, secs, cpus,
                (unsigned long long)act, (unsigned long long)leaves, (unsigned long long)bytes,
                act ? (double)bytes / (double)act : 0.0);
    std::fflush(stdout);
    if (!a.out.empty()) write_grid(a.out, g);
    return 0;
}

// Solid voxelization the OpenVDB way: meshToLevelSet, then sdfInteriorMask
// (the voxels and tiles with a negative distance).  With --against, the
// voxels of another occupancy grid (value > 1/2, voxels and tiles, active
// or not) compared voxel by voxel in index space: only_ours, only_openvdb.
int cmd_solid(const Args &a) {
    if (a.pos.size() != 2) throw Usage("solid MESH N [--band W] [--threads T] [--against OURS.vdb]");
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    MeshAt in = mesh_at(a);
    const long N = in.N;
    const Mesh &m = in.m;
    const double read_s = in.read_s, voxel = in.voxel;
    auto xform = openvdb::math::Transform::createLinearTransform(voxel);
    double c0 = cpu_now(), w0 = wall_now();
    openvdb::FloatGrid::Ptr g = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, m.v, m.t, (float)a.band);
    double ls_s = wall_now() - w0;
    openvdb::BoolGrid::Ptr mask = openvdb::tools::sdfInteriorMask(*g);
    double secs = wall_now() - w0, cpus = cpu_now() - c0;
    const auto inside = mask->activeVoxelCount();
    long long only_ours = -1, only_vdb = -1, ours_n = -1;
    if (!a.against.empty()) {
        openvdb::FloatGrid::Ptr o = read_float_grid(a.against);
        if (std::fabs(o->voxelSize()[0] - voxel) > 1e-6 * voxel)
            throw BadInput(a.against + ": its voxel is not the voxel of N");
        openvdb::BoolGrid::Ptr om = openvdb::BoolGrid::create(false);
        for (auto it = o->tree().cbeginValueAll(); it; ++it) {
            if (!(*it > 0.5f)) continue;
            if (it.isVoxelValue()) om->tree().setValueOn(it.getCoord(), true);
            else {
                openvdb::CoordBBox b;
                it.getBoundingBox(b);
                om->tree().fill(b, true, true);
            }
        }
        ours_n = (long long)om->activeVoxelCount();
        openvdb::BoolGrid::Ptr d1 = om->deepCopy(), d2 = mask->deepCopy();
        d1->tree().topologyDifference(mask->tree());
        d2->tree().topologyDifference(om->tree());
        only_ours = (long long)d1->activeVoxelCount(), only_vdb = (long long)d2->activeVoxelCount();
    }
    std::printf("{\"tool\":\"openvdb\",\"op\":\"solid\",\"mesh\":\"%s\",\"n\":%ld,\"band\":%g,\"threads\":%d,"
                "\"voxel\":%.9g,\"triangles\":%zu,\"read_seconds\":%.6f,\"levelset_seconds\":%.6f,"
                "\"seconds\":%.6f,\"cpu_seconds\":%.6f,\"inside_voxels\":%llu,\"ours_voxels\":%lld,"
                "\"only_ours\":%lld,\"only_openvdb\":%lld}\n",
                a.pos[0].c_str(), N, a.band, a.threads, voxel, m.t.size(), read_s, ls_s, secs, cpus,
                (unsigned long long)inside, ours_n, only_ours, only_vdb);
    return 0;
}

void write_ply(const std::string &path, const std::vector<Vec3s> &pts, const std::vector<Vec3I> &tris,
               const std::vector<Vec4I> &quads) {
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) throw BadInput("cannot write " + path);
    const size_t nt = tris.size() + 2 * quads.size();
    std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment vdb_peer volumeToMesh\n"
                    "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
                 pts.size(), nt);
    std::fwrite(pts.data(), sizeof(Vec3s), pts.size(), f);
    // volumeToMesh's winding is inward for a level set (negative inside);
    // reversed here so the PLY's normals point outward.
    auto put = [&](uint32_t a, uint32_t b, uint32_t c) {
        unsigned char rec[13];
        rec[0] = 3;
        int32_t v[3] = {(int32_t)a, (int32_t)c, (int32_t)b};
        std::memcpy(rec + 1, v, 12);
        std::fwrite(rec, 1, 13, f);
    };
    for (const Vec3I &t : tris) put(t[0], t[1], t[2]);
    for (const Vec4I &q : quads) {
        put(q[0], q[1], q[2]);
        put(q[0], q[2], q[3]);
    }
    if (std::fclose(f) != 0) throw BadInput("cannot write " + path);
}

int cmd_tomesh(const Args &a) {
    if (a.pos.size() != 1) throw Usage("tomesh IN.vdb [--iso V] [--adaptivity A] [--threads T] [-o OUT.ply]");
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    auto g = read_float_grid(a.pos[0]);
    std::vector<Vec3s> pts;
    std::vector<Vec3I> tris;
    std::vector<Vec4I> quads;
    double c0 = cpu_now(), w0 = wall_now();
    openvdb::tools::volumeToMesh(*g, pts, tris, quads, a.iso, a.adapt);
    double secs = wall_now() - w0, cpus = cpu_now() - c0;
    const size_t nt = tris.size() + 2 * quads.size();
    const auto act = g->activeVoxelCount();
    std::printf("{\"tool\":\"openvdb\",\"op\":\"tomesh\",\"input\":\"%s\",\"iso\":%g,\"adaptivity\":%g,\"threads\":%d,"
                "\"active_voxels\":%llu,\"seconds\":%.6f,\"cpu_seconds\":%.6f,\"points\":%zu,\"quads\":%zu,"
                "\"tris\":%zu,\"triangles\":%zu,\"triangles_per_second\":%.1f,\"voxels_per_second\":%.1f}\n",
                a.pos[0].c_str(), a.iso, a.adapt, a.threads, (unsigned long long)act, secs, cpus, pts.size(),
                quads.size(), tris.size(), nt, secs > 0 ? nt / secs : 0.0, secs > 0 ? act / secs : 0.0);
    std::fflush(stdout);
    if (!a.out.empty()) write_ply(a.out, pts, tris, quads);
    return 0;
}

int cmd_sample(const Args &a) {
    if (a.pos.size() != 2) throw Usage("sample IN.vdb POINTS.bin  (float32 xyz world points; float32 values to stdout)");
    auto g = read_float_grid(a.pos[0]);
    std::string s = slurp(a.pos[1]);
    if (s.size() % 12) throw BadInput(a.pos[1] + ": size is not a multiple of 12 bytes (float32 xyz)");
    const size_t n = s.size() / 12;
    std::vector<float> out(n);
    // GridSampler keeps a reference to the accessor: it must outlive the sampler
    openvdb::FloatGrid::ConstAccessor acc = g->getConstAccessor();
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> smp(acc, g->transform());
    for (size_t i = 0; i < n; ++i) {
        float p[3];
        std::memcpy(p, s.data() + 12 * i, 12); // little-endian host
        out[i] = smp.wsSample(openvdb::Vec3d(p[0], p[1], p[2]));
    }
    if (std::fwrite(out.data(), 4, n, stdout) != n) throw BadInput("write to stdout failed");
    return 0;
}

int cmd_compare(const Args &a) {
    if (a.pos.size() != 2) throw Usage("compare A.vdb B.vdb [--threads T]");
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    auto A = read_float_grid(a.pos[0]);
    auto B = read_float_grid(a.pos[1]);
    const double hA = A->voxelSize()[0], hB = B->voxelSize()[0];
    // Iterate A's active voxels with |a| < 1 voxel of A; sample B (trilinear,
    // world space) at the same centre.  Per leaf partial sums, then reduced.
    openvdb::tree::LeafManager<const openvdb::FloatTree> lm(A->tree());
    struct Acc {
        double sum2 = 0, maxd = 0;
        unsigned long long near = 0, signed_n = 0, sign_bad = 0, outside_b = 0;
    };
    std::vector<Acc> part(lm.leafCount());
    const float bgB = std::abs(B->background());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, lm.leafCount()), [&](const tbb::blocked_range<size_t> &r) {
        openvdb::FloatGrid::ConstAccessor acc = B->getConstAccessor(); // one per task, outlives smp
        openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> smp(acc, B->transform());
        for (size_t li = r.begin(); li != r.end(); ++li) {
            Acc &c = part[li];
            for (auto it = lm.leaf(li).cbeginValueOn(); it; ++it) {
                const double va = *it / hA; // voxels
                if (std::abs(va) >= 1.0) continue;
                const openvdb::Vec3d w = A->transform().indexToWorld(it.getCoord());
                const double vb = smp.wsSample(w) / hA;
                const double d = vb - va;
                c.near++;
                c.sum2 += d * d;
                c.maxd = std::max(c.maxd, std::abs(d));
                if (std::abs(vb * hA) >= bgB * 0.999) c.outside_b++;
                if (std::abs(va) > 0.5) {
                    c.signed_n++;
                    if ((va < 0) != (vb < 0)) c.sign_bad++;
                }
            }
        }
    });
    Acc t;
    for (const Acc &c : part) {
        t.sum2 += c.sum2;
        t.maxd = std::max(t.maxd, c.maxd);
        t.near += c.near;
        t.signed_n += c.signed_n;
        t.sign_bad += c.sign_bad;
        t.outside_b += c.outside_b;
    }
    std::printf("{\"tool\":\"openvdb\",\"op\":\"compare\",\"a\":\"%s\",\"b\":\"%s\",\"voxel_a\":%.9g,\"voxel_b\":%.9g,"
                "\"near_voxels\":%llu,\"rms_voxels\":%.6f,\"max_abs_voxels\":%.6f,\"sign_checked\":%llu,"
                "\"sign_disagree\":%llu,\"sign_disagree_fraction\":%.6g,\"b_at_background\":%llu}\n",
                a.pos[0].c_str(), a.pos[1].c_str(), hA, hB, t.near, t.near ? std::sqrt(t.sum2 / t.near) : 0.0, t.maxd,
                t.signed_n, t.sign_bad, t.signed_n ? (double)t.sign_bad / t.signed_n : 0.0, t.outside_b);
    return 0;
}

int cmd_stats(const Args &a) {
    if (a.pos.size() != 1) throw Usage("stats IN.vdb");
    auto g = read_float_grid(a.pos[0]);
    const auto act = g->activeVoxelCount();
    const auto bytes = g->memUsage();
    openvdb::CoordBBox bb = g->evalActiveVoxelBoundingBox();
    const auto v = g->voxelSize();
    std::printf("{\"tool\":\"openvdb\",\"op\":\"stats\",\"input\":\"%s\",\"name\":\"%s\",\"class\":\"%s\","
                "\"voxel\":[%.9g,%.9g,%.9g],\"background\":%.9g,\"active_voxels\":%llu,\"leaf_nodes\":%llu,"
                "\"active_tiles\":%llu,\"bytes\":%llu,\"bytes_per_active\":%.4f,"
                "\"index_bbox\":[[%d,%d,%d],[%d,%d,%d]]}\n",
                a.pos[0].c_str(), g->getName().c_str(), class_name(g->getGridClass()), v[0], v[1], v[2],
                (double)g->background(), (unsigned long long)act, (unsigned long long)g->tree().leafCount(),
                (unsigned long long)g->tree().activeTileCount(), (unsigned long long)bytes,
                act ? (double)bytes / act : 0.0, bb.min().x(), bb.min().y(), bb.min().z(), bb.max().x(), bb.max().y(),
                bb.max().z());
    return 0;
}

// The analytic field of the dense contouring benchmark, on the unit cube with
// voxel h = 1/N, sample (i,j,k) at world (i h, j h, k h): a gyroid of 5
// periods across the cube, its amplitude modulated along z, plus a small
// higher-frequency ripple, divided by the gyroid's gradient scale so that
// values are roughly a distance in world units near the surface.
inline float field(long i, long j, long k, long N) {
    const double two_pi = 6.283185307179586;
    const double x = (double)i / N, y = (double)j / N, z = (double)k / N;
    const double w = two_pi * 5.0;
    double g = std::sin(w * x) * std::cos(w * y) + std::sin(w * y) * std::cos(w * z) + std::sin(w * z) * std::cos(w * x);
    g *= 0.75 + 0.5 * z;                                                   // thicker walls at the top
    g += 0.15 * std::sin(two_pi * 13.0 * x) * std::sin(two_pi * 11.0 * y); // ripple
    g += 0.3 * (std::sqrt((x - .5) * (x - .5) + (y - .5) * (y - .5) + (z - .5) * (z - .5)) - 0.35) * 4.0; // a bubble
    return (float)(g / w);
}

int cmd_dense(const Args &a) {
    if (a.pos.size() != 1 || a.out.empty()) throw Usage("dense N -o OUT.vdb [--threads T]");
    const long N = parse_n(a.pos[0]);
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    const double h = 1.0 / N;
    auto g = openvdb::FloatGrid::create((float)(3 * h));
    g->setTransform(openvdb::math::Transform::createLinearTransform(h));
    g->setName("dense");
    g->setGridClass(openvdb::GRID_UNKNOWN); // fully active, not a narrow band
    auto &tree = g->tree();
    const long L = 8; // LeafNode<float,3>::DIM
    for (long k = 0; k < N; k += L)
        for (long j = 0; j < N; j += L)
            for (long i = 0; i < N; i += L) tree.touchLeaf(openvdb::Coord((int)i, (int)j, (int)k));
    openvdb::tree::LeafManager<openvdb::FloatTree> lm(tree);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, lm.leafCount()), [&](const tbb::blocked_range<size_t> &r) {
        for (size_t li = r.begin(); li != r.end(); ++li) {
            auto &leaf = lm.leaf(li);
            const openvdb::Coord o = leaf.origin();
            for (openvdb::Index n = 0; n < leaf.SIZE; ++n) {
                const openvdb::Coord c = leaf.offsetToLocalCoord(n) + o;
                if (c.x() < N && c.y() < N && c.z() < N) leaf.setValueOn(n, field(c.x(), c.y(), c.z(), N));
                else leaf.setValueOff(n, g->background());
            }
        }
    });
    const auto act = g->activeVoxelCount();
    const auto bytes = g->memUsage();
    write_grid(a.out, g);
    std::printf("{\"tool\":\"openvdb\",\"op\":\"dense\",\"n\":%ld,\"voxel\":%.9g,\"active_voxels\":%llu,"
                "\"leaf_nodes\":%llu,\"bytes\":%llu,\"bytes_per_active\":%.4f}\n",
                N, h, (unsigned long long)act, (unsigned long long)tree.leafCount(), (unsigned long long)bytes,
                act ? (double)bytes / act : 0.0);
    return 0;
}

// The tree of a mesh's level set at a given voxel size (the octree
// benchmark's finest cell): build time of meshToLevelSet alone, memUsage,
// nodes per level (leaf, the two internal levels), leaf and active voxels.
int cmd_tree(const Args &a) {
    if (a.pos.size() != 1 || !(a.voxel > 0)) throw Usage("tree MESH --voxel H [--band W] [--threads T]");
    if (a.band < 1) throw Usage("--band must be >= 1");
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    Mesh m = read_mesh(a.pos[0]);
    auto xform = openvdb::math::Transform::createLinearTransform(a.voxel);
    double c0 = cpu_now(), w0 = wall_now();
    openvdb::FloatGrid::Ptr g = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, m.v, m.t, (float)a.band);
    double secs = wall_now() - w0, cpus = cpu_now() - c0;
    const auto &tree = g->tree();
    std::vector<openvdb::Index32> nodes = tree.nodeCount(); // leaf level first
    const auto act = tree.activeVoxelCount();
    const auto leaves = tree.leafCount();
    const auto bytes = g->memUsage();
    const double leaf_voxels = (double)leaves * openvdb::FloatTree::LeafNodeType::NUM_VALUES;
    std::printf("{\"tool\":\"openvdb\",\"op\":\"tree\",\"mesh\":\"%s\",\"voxel\":%.9g,\"band\":%g,\"threads\":%d,"
                "\"triangles\":%zu,\"seconds\":%.6f,\"cpu_seconds\":%.6f,\"leaf_nodes\":%llu,\"internal1\":%llu,"
                "\"internal2\":%llu,\"leaf_voxels\":%.0f,\"active_voxels\":%llu,\"bytes\":%llu,"
                "\"bytes_per_leaf_voxel\":%.4f,\"bytes_per_active\":%.4f}\n",
                a.pos[0].c_str(), a.voxel, a.band, a.threads, m.t.size(), secs, cpus, (unsigned long long)leaves,
                (unsigned long long)(nodes.size() > 1 ? nodes[1] : 0), (unsigned long long)(nodes.size() > 2 ? nodes[2] : 0),
                leaf_voxels, (unsigned long long)act, (unsigned long long)bytes,
                leaf_voxels > 0 ? (double)bytes / leaf_voxels : 0.0, act ? (double)bytes / (double)act : 0.0);
    return 0;
}

// The same field, raw float32 little-endian, x fastest: value (i,j,k) at
// float offset i + N*(j + N*k) -- vtkImageData's point order (numpy shape
// (N,N,N) indexed [k][j][i]).  Spacing 1/N, origin 0, as the VDB grid.
int cmd_raw(const Args &a) {
    if (a.pos.size() != 1 || a.out.empty()) throw Usage("raw N -o OUT.raw");
    const long N = parse_n(a.pos[0]);
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, (size_t)a.threads);
    FILE *f = std::fopen(a.out.c_str(), "wb");
    if (!f) throw BadInput("cannot write " + a.out);
    std::vector<float> row((size_t)N * N);
    for (long k = 0; k < N; ++k) {
        tbb::parallel_for(tbb::blocked_range<long>(0, N), [&](const tbb::blocked_range<long> &r) {
            for (long j = r.begin(); j != r.end(); ++j)
                for (long i = 0; i < N; ++i) row[(size_t)(i + N * j)] = field(i, j, k, N);
        });
        if (std::fwrite(row.data(), 4, row.size(), f) != row.size()) { std::fclose(f); throw BadInput("cannot write " + a.out); }
    }
    if (std::fclose(f) != 0) throw BadInput("cannot write " + a.out);
    std::printf("{\"tool\":\"openvdb\",\"op\":\"raw\",\"n\":%ld,\"order\":\"x_fastest\",\"voxel\":%.9g,\"bytes\":%llu}\n",
                N, 1.0 / N, (unsigned long long)N * N * N * 4);
    return 0;
}

const char *USAGE =
    "usage: vdb_peer tolevelset MESH N [--band W] [--threads T] [-o OUT.vdb]\n"
    "       vdb_peer solid MESH N [--band W] [--threads T] [--against OURS.vdb]\n"
    "       vdb_peer tree MESH --voxel H [--band W] [--threads T]\n"
    "       vdb_peer tomesh IN.vdb [--iso V] [--adaptivity A] [--threads T] [-o OUT.ply]\n"
    "       vdb_peer sample IN.vdb POINTS.bin\n"
    "       vdb_peer compare A.vdb B.vdb [--threads T]\n"
    "       vdb_peer stats IN.vdb\n"
    "       vdb_peer dense N -o OUT.vdb [--threads T]\n"
    "       vdb_peer raw N -o OUT.raw [--threads T]\n";

} // namespace

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fputs(USAGE, stderr);
        return 2;
    }
    const std::string cmd = argv[1];
    try {
        openvdb::initialize();
        Args a = parse(argc, argv, 2);
        if (cmd == "tolevelset") return cmd_tolevelset(a);
        if (cmd == "solid") return cmd_solid(a);
        if (cmd == "tomesh") return cmd_tomesh(a);
        if (cmd == "tree") return cmd_tree(a);
        if (cmd == "sample") return cmd_sample(a);
        if (cmd == "compare") return cmd_compare(a);
        if (cmd == "stats") return cmd_stats(a);
        if (cmd == "dense") return cmd_dense(a);
        if (cmd == "raw") return cmd_raw(a);
        std::fputs(USAGE, stderr);
        return 2;
    } catch (const Usage &e) {
        std::fprintf(stderr, "vdb_peer %s: %s\n", cmd.c_str(), e.what());
        return 2;
    } catch (const BadInput &e) {
        std::fprintf(stderr, "vdb_peer %s: %s\n", cmd.c_str(), e.what());
        return 3;
    } catch (const std::bad_alloc &) {
        std::fprintf(stderr, "vdb_peer %s: out of memory\n", cmd.c_str());
        return 3;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "vdb_peer %s: %s\n", cmd.c_str(), e.what());
        return 3;
    }
}
