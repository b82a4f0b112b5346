// winding_union.cpp - cg_cgal_winding_union (cg_cgal.h): our own union of
// closed shells by winding numbers, on CGAL's exact kernel (an exact
// arrangement of the triangles, one exact ray per patch).  Not a CGAL
// algorithm: it only uses CGAL's kernels, constrained triangulations and
// AABB tree, and the conversions of cg_cgal.cpp (cg_cgal_internal.h).
#include "cg_cgal_internal.h"

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Projection_traits_xz_3.h>
#include <CGAL/Projection_traits_yz_3.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <map>
#include <new>
#include <vector>

static const int UNION_ROUNDS = 4;       // cg_cgal_winding_union, see there

using namespace cg_cgal_detail;

namespace {

// ---- union by winding numbers (cg_cgal_winding_union) ---------------------
//
// The arrangement of a triangle soup, exactly: every triangle that meets
// another beyond a shared vertex or edge is retriangulated (a constrained
// Delaunay triangulation in its own plane, projected on the axis plane it
// is most parallel to, which keeps every coordinate exact; triangles that
// overlap in one plane share one) with the intersection points and
// segments as constraints.  Faces of the
// arrangement then meet only along edges.  A patch (faces joined across
// edges with exactly two faces) does not cross anything, so the winding
// number of the input is constant on each of its sides: one exact ray per
// patch finds it.  The faces with winding > 0 on one side and <= 0 on the
// other bound the union, and are turned to face the outside.  The idea is
// that of Zhou, Grinspun, Zorin and Jacobson, "Mesh arrangements for solid
// geometry" (SIGGRAPH 2016), with rays in place of their propagation.

typedef EK::Point_3 EP;
typedef EK::Segment_3 ES;
typedef EK::Triangle_3 ET;

// Exact points, each stored once: the intersection points two triangles
// share must be the same vertex in both of their triangulations.
struct Arrangement {
    std::vector<EP> P;
    std::map<EP, uint32_t> at;
    std::vector<std::array<uint32_t, 3>> F;
    std::vector<uint32_t> Fsrc;   // the triangle (index into cut_plane's T) each face lies on
    uint32_t id(const EP &p) {
        auto r = at.emplace(p, (uint32_t)P.size());
        if (r.second) P.push_back(p);
        return r.first->second;
    }
};

// What cuts one triangle: points and segments, as arrangement vertices.
struct Constraints {
    std::vector<uint32_t> pts;
    std::vector<std::pair<uint32_t, uint32_t>> segs;
};

static void add_intersection(Arrangement &ar, const ET &a, const ET &b, Constraints &ca, Constraints &cb) {
    auto r = CGAL::intersection(a, b);
    if (!r) return;
    if (const EP *p = boost::get<EP>(&*r)) {
        uint32_t i = ar.id(*p);
        ca.pts.push_back(i);
        cb.pts.push_back(i);
    } else if (const ES *s = boost::get<ES>(&*r)) {
        std::pair<uint32_t, uint32_t> e(ar.id(s->source()), ar.id(s->target()));
        ca.segs.push_back(e);
        cb.segs.push_back(e);
    } else {
        std::vector<EP> poly;
        if (const ET *t = boost::get<ET>(&*r)) poly = {t->vertex(0), t->vertex(1), t->vertex(2)};
        else if (const std::vector<EP> *v = boost::get<std::vector<EP>>(&*r)) poly = *v;
        std::vector<uint32_t> ids;
        for (const EP &p : poly) ids.push_back(ar.id(p));
        for (size_t i = 0; i < ids.size(); i++) {
            std::pair<uint32_t, uint32_t> e(ids[i], ids[(i + 1) % ids.size()]);
            if (e.first == e.second) continue;
            ca.segs.push_back(e);
            cb.segs.push_back(e);
        }
    }
}

struct Vertex_id {
    uint32_t id = UINT32_MAX;   // arrangement vertex; none for a crossing of two constraints
};

// Triangles of one plane (mem: indices into T; two or more when they
// overlap in it), cut along their edges and constraints in one
// triangulation, so that where they overlap they get the same faces (then
// merged as duplicates): each face goes to every member that contains it,
// in that member's orientation.
template <class PT>
static void cut_plane(Arrangement &ar, const std::vector<uint32_t> &mem, const std::vector<std::array<uint32_t, 3>> &T,
                      const std::map<uint32_t, Constraints> &cons, const std::vector<ET> &ET_of,
                      const std::vector<Point> &P) {
    typedef CGAL::Triangulation_vertex_base_with_info_2<Vertex_id, PT> Vb;
    typedef CGAL::Constrained_triangulation_face_base_2<PT> Fb;
    typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
    typedef CGAL::Constrained_Delaunay_triangulation_2<PT, Tds, CGAL::Exact_intersections_tag> CDT;
    CDT cdt;
    std::map<uint32_t, typename CDT::Vertex_handle> vh;
    auto ins = [&](uint32_t i) {
        auto it = vh.find(i);
        if (it != vh.end()) return it->second;
        typename CDT::Vertex_handle v = cdt.insert(ar.P[i]);
        v->info().id = i;
        vh.emplace(i, v);
        return v;
    };
    std::vector<bool> flip(mem.size());
    std::vector<CGAL::Bbox_3> box(mem.size());
    for (size_t m = 0; m < mem.size(); m++) {
        const std::array<uint32_t, 3> &t = T[mem[m]];
        for (int k = 0; k < 3; k++) cdt.insert_constraint(ins(t[k]), ins(t[(k + 1) % 3]));
        auto it = cons.find(mem[m]);
        if (it != cons.end()) {
            for (uint32_t i : it->second.pts) ins(i);
            for (auto &e : it->second.segs) cdt.insert_constraint(ins(e.first), ins(e.second));
        }
        flip[m] = PT().orientation_2_object()(ar.P[t[0]], ar.P[t[1]], ar.P[t[2]]) == CGAL::RIGHT_TURN;
        box[m] = P[t[0]].bbox() + P[t[1]].bbox() + P[t[2]].bbox();
    }
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        uint32_t q[3];
        for (int k = 0; k < 3; k++) {
            Vertex_id &vi = f->vertex(k)->info();
            if (vi.id == UINT32_MAX) vi.id = ar.id(f->vertex(k)->point());
            q[k] = vi.id;
        }
        // one triangle: its triangulation covers it and nothing else
        bool one = mem.size() == 1;
        EP c = one ? EP() : CGAL::centroid(ar.P[q[0]], ar.P[q[1]], ar.P[q[2]]);
        CGAL::Bbox_3 cb = one ? CGAL::Bbox_3() : c.bbox();
        for (size_t m = 0; m < mem.size(); m++) {
            if (!one && (!CGAL::do_overlap(cb, box[m]) || !ET_of[mem[m]].has_on(c))) continue;
            if (flip[m]) ar.F.push_back({q[0], q[2], q[1]});
            else ar.F.push_back({q[0], q[1], q[2]});
            ar.Fsrc.push_back(mem[m]);
        }
    }
}

// The input's triangles in doubles (they are floats: exact) for finding
// candidates fast; every test that decides is exact.
typedef CGAL::AABB_triangle_primitive<K, std::vector<K::Triangle_3>::const_iterator> Tri_primitive;
typedef CGAL::AABB_tree<CGAL::AABB_traits<K, Tri_primitive>> Tri_tree;

// Winding numbers of the soup (T exact, TK the same in doubles, tree over
// TK) just behind and just in front of face (i, j, k) at its centroid p.
// The triangles through p (those of p's own plane that contain it) make
// the jump between the two sides.  A ray from p counts the others it
// crosses; it is cast from p rounded to doubles, so each candidate is
// tested again from p exactly, and a ray whose tests disagree, or that
// grazes an edge or a vertex, is replaced by another (near an edge of a
// closed surface the rounded ray meets the neighbour the exact one misses,
// so a disagreement is always seen).  false when no ray of the few tried
// is clean.
static bool patch_winding(const Tri_tree &tree, const std::vector<ET> &T, const std::vector<K::Triangle_3> &TK,
                          const EP &i, const EP &j, const EP &k, int &back, int &front) {
    static const int dirs[][3] = {{7919, 104729, 1299709}, {-3571, 2741, 9973}, {15485863, -7727, 3001},
                                  {-611953, -86243, 1033}, {4099, 611, -239}, {-7, 101, -1009},
                                  {32452843, 49979687, -50331653}, {3, -5, 7}};
    const EP p = CGAL::centroid(i, j, k);
    const EK::Vector_3 n = CGAL::normal(i, j, k);
    const K::Point_3 pk(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    std::vector<Tri_tree::Primitive_id> hits;
    // the jump: triangles of p's plane that contain it
    CGAL::Bbox_3 pb = pk.bbox();
    double eps = 1e-9 * (1 + std::max({std::fabs(pk.x()), std::fabs(pk.y()), std::fabs(pk.z())}));
    pb = CGAL::Bbox_3(pb.xmin() - eps, pb.ymin() - eps, pb.zmin() - eps, pb.xmax() + eps, pb.ymax() + eps, pb.zmax() + eps);
    tree.all_intersected_primitives(pb, std::back_inserter(hits));
    int jump = 0;
    std::vector<uint32_t> through;
    for (const auto &h : hits) {
        const ET &t = T[h - TK.begin()];
        if (CGAL::orientation(t[0], t[1], t[2], p) != CGAL::COPLANAR || !t.has_on(p)) continue;
        const EK::Vector_3 nt = CGAL::normal(t[0], t[1], t[2]);
        if (CGAL::cross_product(nt, n) != CGAL::NULL_VECTOR) return false;   // another plane through p
        jump += CGAL::sign(nt * n) == CGAL::POSITIVE ? 1 : -1;
        through.push_back((uint32_t)(h - TK.begin()));
    }
    std::sort(through.begin(), through.end());
    for (const auto &dv : dirs) {
        EK::Vector_3 d(dv[0], dv[1], dv[2]);
        CGAL::Sign s = CGAL::sign(d * n);
        if (s == CGAL::ZERO) continue;
        if (s == CGAL::NEGATIVE) d = -d;
        const EP q = p + d;
        hits.clear();
        const K::Vector_3 dk(CGAL::to_double(d.x()), CGAL::to_double(d.y()), CGAL::to_double(d.z()));   // integers
        tree.all_intersected_primitives(K::Ray_3(pk, dk), std::back_inserter(hits));
        int w = 0;
        bool ok = true;
        for (const auto &h : hits) {
            uint32_t ti = (uint32_t)(h - TK.begin());
            if (std::binary_search(through.begin(), through.end(), ti)) continue;
            const ET &t = T[ti];
            const EP &a = t[0], &b = t[1], &c = t[2];
            CGAL::Orientation side = CGAL::orientation(a, b, c, p);
            CGAL::Orientation o1 = CGAL::orientation(p, q, a, b), o2 = CGAL::orientation(p, q, b, c),
                              o3 = CGAL::orientation(p, q, c, a);
            const EK::Vector_3 nt = CGAL::normal(a, b, c);
            CGAL::Sign dn = CGAL::sign(d * nt);
            // a clean crossing: the line through the interior, p off the
            // plane, the plane ahead of p
            if (side == CGAL::COPLANAR || o1 == CGAL::COPLANAR || o2 == CGAL::COPLANAR || o3 == CGAL::COPLANAR ||
                o1 != o2 || o2 != o3 || dn == CGAL::ZERO || (side == CGAL::POSITIVE) == (dn == CGAL::POSITIVE)) {
                ok = false;
                break;
            }
            w += dn == CGAL::POSITIVE ? 1 : -1;
        }
        if (!ok) continue;
        front = w;
        back = w + jump;
        return true;
    }
    return false;
}

// Union-find root with path halving (par[x] == x for a root).
static uint32_t uf_root(std::vector<uint32_t> &par, uint32_t x) {
    while (par[x] != x) x = par[x] = par[par[x]];
    return x;
}

// Boundary of the positive-winding region of the closed, outward soup
// (points P, triangles T); cut = how many of T the arrangement cut.  false
// when a patch's winding could not be found.
static bool winding_union(const std::vector<Point> &P, const std::vector<std::array<uint32_t, 3>> &T,
                          std::vector<float> &opos, std::vector<uint32_t> &otri, uint32_t &cut) {
    // pairs that meet beyond a shared element (exact predicates, both cores)
    Soup s;
    s.tris.resize(T.size());
    for (size_t t = 0; t < T.size(); t++)
        for (int k = 0; k < 3; k++) s.tris[t].c[k] = s.tris[t].w[k] = T[t][k], s.tris[t].src = (uint32_t)t;
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    soup_pairs(s, P, 0, pairs);
    // their intersections, exactly (one thread: lazy exact numbers are not
    // shared safely)
    Arrangement ar;
    ar.P.reserve(P.size());
    for (const Point &p : P) ar.id(EP(p.x(), p.y(), p.z()));
    std::vector<ET> ET_of(T.size());
    for (size_t t = 0; t < T.size(); t++) ET_of[t] = ET(ar.P[T[t][0]], ar.P[T[t][1]], ar.P[T[t][2]]);
    std::map<uint32_t, Constraints> cons;
    for (auto &pr : pairs) add_intersection(ar, ET_of[pr.first], ET_of[pr.second], cons[pr.first], cons[pr.second]);
    cut = (uint32_t)cons.size();
    // triangles that overlap in one plane are cut together
    std::vector<uint32_t> grp(T.size());
    for (size_t t = 0; t < T.size(); t++) grp[t] = (uint32_t)t;
    for (auto &pr : pairs) {
        const std::array<uint32_t, 3> &a = T[pr.first], &b = T[pr.second];
        bool coplanar = true;
        for (int k = 0; k < 3 && coplanar; k++)
            coplanar = CGAL::orientation(P[a[0]], P[a[1]], P[a[2]], P[b[k]]) == CGAL::COPLANAR;
        if (!coplanar) continue;
        uint32_t x = uf_root(grp, pr.first), y = uf_root(grp, pr.second);
        if (x != y) grp[std::max(x, y)] = std::min(x, y);
    }
    std::map<uint32_t, std::vector<uint32_t>> members;
    for (auto &c : cons) members[uf_root(grp, c.first)].push_back(c.first);
    // the arrangement's faces
    for (size_t t = 0; t < T.size(); t++)
        if (!cons.count((uint32_t)t)) ar.F.push_back(T[t]);
    for (auto &g : members) {
        const std::array<uint32_t, 3> &t = T[g.second[0]];
        const Point &pa = P[t[0]], &pb = P[t[1]], &pc = P[t[2]];
        K::Vector_3 n = CGAL::cross_product(pb - pa, pc - pa);
        double ax[3] = {std::fabs(n.x()), std::fabs(n.y()), std::fabs(n.z())};
        int drop = ax[0] >= ax[1] && ax[0] >= ax[2] ? 0 : ax[1] >= ax[2] ? 1 : 2;
        if (drop == 0) cut_plane<CGAL::Projection_traits_yz_3<EK>>(ar, g.second, T, cons, ET_of, P);
        else if (drop == 1) cut_plane<CGAL::Projection_traits_xz_3<EK>>(ar, g.second, T, cons, ET_of, P);
        else cut_plane<CGAL::Projection_traits_xy_3<EK>>(ar, g.second, T, cons, ET_of, P);
    }
    cons.clear();
    // patches: faces joined across edges of exactly two faces, oriented alike
    const size_t nf = ar.F.size();
    std::vector<std::pair<uint64_t, uint32_t>> he;   // (directed edge key, face)
    he.reserve(3 * nf);
    for (size_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++) {
            uint32_t u = ar.F[f][k], v = ar.F[f][(k + 1) % 3];
            he.push_back({(uint64_t)std::min(u, v) << 32 | std::max(u, v), (uint32_t)(2 * f + (u > v))});
        }
    std::sort(he.begin(), he.end());
    std::vector<uint32_t> par(nf);
    for (size_t f = 0; f < nf; f++) par[f] = (uint32_t)f;
    auto find = [&](uint32_t x) { return uf_root(par, x); };
    for (size_t i = 0; i < he.size();) {
        size_t j = i;
        while (j < he.size() && he[j].first == he[i].first) j++;
        if (j - i == 2 && (he[i].second & 1) != (he[i + 1].second & 1)) {
            uint32_t a = find(he[i].second >> 1), b = find(he[i + 1].second >> 1);
            if (a != b) par[a] = b;
        }
        i = j;
    }
    // one winding pair per patch, from its largest face
    std::vector<uint32_t> rep(nf, UINT32_MAX);
    std::vector<double> rep_area(nf, -1);
    for (size_t f = 0; f < nf; f++) {
        uint32_t r = find((uint32_t)f);
        const EP &a = ar.P[ar.F[f][0]], &b = ar.P[ar.F[f][1]], &c = ar.P[ar.F[f][2]];
        double area = CGAL::to_double(CGAL::cross_product(b - a, c - a).squared_length());
        if (area > rep_area[r]) { rep_area[r] = area; rep[r] = (uint32_t)f; }
    }
    std::vector<K::Triangle_3> TK(T.size());
    for (size_t t = 0; t < T.size(); t++) TK[t] = K::Triangle_3(P[T[t][0]], P[T[t][1]], P[T[t][2]]);
    Tri_tree tree(TK.begin(), TK.end());
    tree.build();
    std::vector<int> wb(nf, 0), wf(nf, 0);
    for (size_t r = 0; r < nf; r++) {
        if (rep[r] == UINT32_MAX) continue;
        const auto &F = ar.F[rep[r]];
        if (!patch_winding(tree, ET_of, TK, ar.P[F[0]], ar.P[F[1]], ar.P[F[2]], wb[r], wf[r])) return false;
    }
    // the boundary of the union, each location once
    std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keys;
    keys.reserve(nf);
    for (size_t f = 0; f < nf; f++) {
        uint32_t r = find((uint32_t)f);
        if ((wb[r] > 0) == (wf[r] > 0)) continue;
        std::array<uint32_t, 3> k = ar.F[f];
        std::sort(k.begin(), k.end());
        keys.push_back({k, (uint32_t)f});
    }
    std::sort(keys.begin(), keys.end());
    std::vector<uint32_t> vmap(ar.P.size(), UINT32_MAX);
    opos.clear();
    otri.clear();
    for (size_t i = 0; i < keys.size(); i++) {
        if (i && keys[i].first == keys[i - 1].first) continue;
        uint32_t f = keys[i].second, r = find(f);
        std::array<uint32_t, 3> t = ar.F[f];
        if (wf[r] > 0) std::swap(t[1], t[2]);
        for (uint32_t v : t) {
            if (vmap[v] == UINT32_MAX) {
                vmap[v] = (uint32_t)(opos.size() / 3);
                for (int a = 0; a < 3; a++) opos.push_back((float)CGAL::to_double(ar.P[v][a]));
            }
            otri.push_back(vmap[v]);
        }
    }
    return true;
}

// A float triangle soup as exact-input points and triangles: positions
// closer than tol merged (the clusters of near-coincident intersection
// points that rounding leaves; merging corners keeps the soup a closed
// cycle), triangles whose corners then repeat or are collinear dropped.
static void soup_of_floats(const std::vector<float> &pos, const std::vector<uint32_t> &tri, double tol,
                           std::vector<Point> &P, std::vector<std::array<uint32_t, 3>> &T) {
    const uint32_t nv = (uint32_t)(pos.size() / 3);
    std::vector<uint32_t> ord(nv), par(nv);
    for (uint32_t v = 0; v < nv; v++) ord[v] = par[v] = v;
    std::sort(ord.begin(), ord.end(), [&](uint32_t a, uint32_t b) { return pos[3 * a] < pos[3 * b]; });
    auto find = [&](uint32_t x) { return uf_root(par, x); };
    for (uint32_t i = 0; i < nv; i++) {
        const float *a = &pos[3 * (size_t)ord[i]];
        for (uint32_t j = i + 1; j < nv && pos[3 * (size_t)ord[j]] - a[0] <= tol; j++) {
            const float *b = &pos[3 * (size_t)ord[j]];
            double d2 = 0;
            for (int k = 0; k < 3; k++) d2 += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
            if (d2 > tol * tol) continue;
            uint32_t x = find(ord[i]), y = find(ord[j]);
            if (x != y) par[std::max(x, y)] = std::min(x, y);
        }
    }
    P.clear();
    T.clear();
    std::vector<uint32_t> id(nv, UINT32_MAX);
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t r = find(v);
        if (id[r] == UINT32_MAX) {
            id[r] = (uint32_t)P.size();
            P.push_back(Point(pos[3 * (size_t)r], pos[3 * (size_t)r + 1], pos[3 * (size_t)r + 2]));
        }
        id[v] = id[r];
    }
    for (size_t f = 0; f + 2 < tri.size(); f += 3) {
        std::array<uint32_t, 3> t = {id[tri[f]], id[tri[f + 1]], id[tri[f + 2]]};
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || CGAL::collinear(P[t[0]], P[t[1]], P[t[2]])) continue;
        T.push_back(t);
    }
}

// The closed components of m, outward, as one soup with shared positions
// merged; the open ones in rest.
static void closed_soup(const cg_mesh *m, std::vector<Point> &P, std::vector<std::array<uint32_t, 3>> &T,
                        std::vector<Mesh> &cc, std::vector<Mesh *> &rest, bool &manifold) {
    Mesh sm;
    manifold = manifold_mesh(m, sm);
    if (!manifold) return;
    PMP::split_connected_components(sm, cc);
    std::map<Point, uint32_t> at;
    for (Mesh &c : cc) {
        if (!CGAL::is_closed(c) || has_degenerate_face(c)) { rest.push_back(&c); continue; }
        if (!PMP::is_outward_oriented(c)) PMP::reverse_face_orientations(c);
        std::vector<uint32_t> id(c.number_of_vertices() + c.number_of_removed_vertices());
        for (VI v : c.vertices()) {
            auto r = at.emplace(c.point(v), (uint32_t)P.size());
            if (r.second) P.push_back(c.point(v));
            id[v.idx()] = r.first->second;
        }
        for (FI f : c.faces()) {
            std::array<uint32_t, 3> t;
            int k = 0;
            for (VI v : CGAL::vertices_around_face(c.halfedge(f), c))
                if (k < 3) t[k++] = id[v.idx()];
            T.push_back(t);
        }
    }
}

} // namespace

extern "C" {

cg_result cg_cgal_winding_union(cg_mesh *m, uint32_t *united, cg_error *err) {
    if (united) *united = 0;
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: winding union: no mesh");
    const char *step = "conversion";
    try {
        std::vector<Point> P;
        std::vector<std::array<uint32_t, 3>> T;
        std::vector<Mesh> cc;
        std::vector<Mesh *> rest;
        bool manifold;
        closed_soup(m, P, T, cc, rest, manifold);
        if (!manifold) return cg_error_set(err, CG_ERR_TOPOLOGY, "cgal: winding union: input is not a manifold");
        if (T.empty()) return CG_OK;
        step = "arrangement";
        std::vector<float> opos;
        std::vector<uint32_t> otri;
        uint32_t cut = 0;
        if (!winding_union(P, T, opos, otri, cut) || otri.empty()) return CG_OK;
        // Rounding to floats moves the new vertices by up to half a float
        // step: near-coincident intersection points merge and slivers can
        // cross their neighbours.  The rounded union is a closed cycle
        // again, so its own union (faces of repeated or collinear corners
        // dropped) cuts what rounding broke, at a smaller scale each round.
        CGAL::Bbox_3 bb;
        for (const Point &p : P) bb += p.bbox();
        double big = std::max({std::fabs(bb.xmin()), std::fabs(bb.xmax()), std::fabs(bb.ymin()), std::fabs(bb.ymax()),
                               std::fabs(bb.zmin()), std::fabs(bb.zmax())});
        double diag = std::sqrt(CGAL::square(bb.xmax() - bb.xmin()) + CGAL::square(bb.ymax() - bb.ymin()) +
                                CGAL::square(bb.zmax() - bb.zmin()));
        // a few float steps at the largest coordinate, at least 1e-7 of the diagonal
        const double tol = std::max(1e-7 * diag, 4 * big * FLT_EPSILON);
        // Each round takes the welded soup of the last; the soup with the
        // fewest cut triangles is kept (none: the rounding is clean).
        std::vector<float> bpos;
        std::vector<uint32_t> btri;
        uint32_t best = UINT32_MAX;
        for (int round = 0; round < UNION_ROUNDS && best; round++) {
            soup_of_floats(opos, otri, tol, P, T);
            std::vector<float> p2;
            std::vector<uint32_t> t2;
            if (!winding_union(P, T, p2, t2, cut) || t2.empty()) break;
            if (cut < best) {
                best = cut;
                bpos.resize(3 * P.size());
                for (size_t v = 0; v < P.size(); v++)
                    for (int a = 0; a < 3; a++) bpos[3 * v + a] = (float)P[v][a];
                btri.clear();
                for (auto &t : T) btri.insert(btri.end(), t.begin(), t.end());
                if (!best) { bpos.swap(p2); btri.swap(t2); }   // its own boundary: inner copies gone
            }
            opos.swap(p2);
            otri.swap(t2);
        }
        if (best != UINT32_MAX) { opos.swap(bpos); otri.swap(btri); }
        step = "output";
        cg_result rc = meshes_to_cg(rest, m, err, opos, otri);
        if (rc != CG_OK) return rc;
        if (united) *united = 1;
        return CG_OK;
    } catch (const std::exception &e) {
        return fail(err, step, e);
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "cgal: winding union: %s failed", step);
    }
}

} // extern "C"

namespace {

// ---- the cut hook of cg_csg (cg_cgal_csg_cut, cg_cgal_csg_winding) ----------
//
// The arrangement above, for the triangles cg_csg found meeting: only
// they are converted to exact points and cut (the rest of the soup never
// enters CGAL).  Where every face of a patch was cut, its winding numbers
// come from an exact ray per label, against every triangle of the soup,
// filtered in doubles first.

struct Csg_state {
    Arrangement ar;
    std::vector<uint32_t> in_id;   // arrangement point -> soup point, UINT32_MAX for a new one
    std::vector<double> box;       // 6 per soup triangle, made by the first winding call
};

// Axis directions first: their filter is four comparisons per triangle;
// the odd ones when an axis ray grazes an edge.
static const int CSG_DIRS[][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                                  {7919, 104729, 1299709}, {-3571, 2741, 9973}, {15485863, -7727, 3001},
                                  {-611953, -86243, 1033}, {4099, 611, -239}, {-7, 101, -1009},
                                  {32452843, 49979687, -50331653}, {3, -5, 7}};

// Could the ray (o, d) meet the box [lo, hi] grown by eps?  (doubles: a
// filter only; every triangle it keeps is tested exactly)
static bool ray_box(const double o[3], const double d[3], const double lo[3], const double hi[3], double eps) {
    double t0 = 0, t1 = INFINITY;
    for (int k = 0; k < 3; k++) {
        double l = lo[k] - eps, h = hi[k] + eps;
        if (d[k] == 0) {
            if (o[k] < l || o[k] > h) return false;
            continue;
        }
        double a = (l - o[k]) / d[k], b = (h - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a), t1 = std::min(t1, b);
        if (t0 > t1 * (1 + 1e-12) + 1e-300) return false;
    }
    return true;
}

} // namespace

extern "C" {

cg_result cg_cgal_csg_cut(const double *pts, uint32_t np, const uint32_t *tri, uint32_t nt, const uint32_t *pairs,
                          uint64_t npairs, cg_csg_cut *out, cg_error *err) {
    std::memset(out, 0, sizeof *out);
    Csg_state *st = nullptr;
    try {
        st = new Csg_state;
        Arrangement &ar = st->ar;
        // the cut triangles, numbered locally, their corners first in the arrangement
        std::vector<uint32_t> loc(nt, UINT32_MAX), glob;
        std::vector<uint32_t> pid(np, UINT32_MAX);
        for (uint64_t i = 0; i < 2 * npairs; i++) {
            uint32_t t = pairs[i];
            if (t >= nt) return cg_error_set(err, CG_ERR_INVALID, "cgal: csg cut: pair names triangle %u of %u", t, nt);
            if (loc[t] != UINT32_MAX) continue;
            loc[t] = (uint32_t)glob.size();
            glob.push_back(t);
        }
        std::vector<std::array<uint32_t, 3>> T(glob.size());
        std::vector<Point> P;   // arrangement points in doubles, for cut_plane's boxes
        for (size_t i = 0; i < glob.size(); i++)
            for (int k = 0; k < 3; k++) {
                uint32_t v = tri[3 * (size_t)glob[i] + k];
                if (v >= np) return cg_error_set(err, CG_ERR_INVALID, "cgal: csg cut: corner %u of %u", v, np);
                if (pid[v] == UINT32_MAX) {
                    const double *q = pts + 3 * (size_t)v;
                    pid[v] = ar.id(EP(q[0], q[1], q[2]));
                    if (pid[v] == st->in_id.size()) st->in_id.push_back(v);
                    P.push_back(Point(q[0], q[1], q[2]));
                }
                T[i][k] = pid[v];
            }
        std::vector<ET> ET_of(T.size());
        for (size_t t = 0; t < T.size(); t++) ET_of[t] = ET(ar.P[T[t][0]], ar.P[T[t][1]], ar.P[T[t][2]]);
        std::map<uint32_t, Constraints> cons;
        for (uint64_t i = 0; i < npairs; i++) {
            uint32_t a = loc[pairs[2 * i]], b = loc[pairs[2 * i + 1]];
            add_intersection(ar, ET_of[a], ET_of[b], cons[a], cons[b]);
        }
        // coplanar triangles that meet are cut in one triangulation
        std::vector<uint32_t> grp(T.size());
        for (size_t t = 0; t < T.size(); t++) grp[t] = (uint32_t)t;
        for (uint64_t i = 0; i < npairs; i++) {
            uint32_t x0 = loc[pairs[2 * i]], y0 = loc[pairs[2 * i + 1]];
            const std::array<uint32_t, 3> &a = T[x0], &b = T[y0];
            bool coplanar = true;
            for (int k = 0; k < 3 && coplanar; k++)
                coplanar = CGAL::orientation(ar.P[a[0]], ar.P[a[1]], ar.P[a[2]], ar.P[b[k]]) == CGAL::COPLANAR;
            if (!coplanar) continue;
            uint32_t x = uf_root(grp, x0), y = uf_root(grp, y0);
            if (x != y) grp[std::max(x, y)] = std::min(x, y);
        }
        std::map<uint32_t, std::vector<uint32_t>> members;
        for (size_t t = 0; t < T.size(); t++) members[uf_root(grp, (uint32_t)t)].push_back((uint32_t)t);
        std::vector<Point> Pd(P.begin(), P.end());
        for (auto &g : members) {
            const std::array<uint32_t, 3> &t = T[g.second[0]];
            const EP &pa = ar.P[t[0]], &pb = ar.P[t[1]], &pc = ar.P[t[2]];
            EK::Vector_3 n = CGAL::cross_product(pb - pa, pc - pa);
            double ax[3] = {std::fabs(CGAL::to_double(n.x())), std::fabs(CGAL::to_double(n.y())),
                            std::fabs(CGAL::to_double(n.z()))};
            int drop = ax[0] >= ax[1] && ax[0] >= ax[2] ? 0 : ax[1] >= ax[2] ? 1 : 2;
            if (drop == 0) cut_plane<CGAL::Projection_traits_yz_3<EK>>(ar, g.second, T, cons, ET_of, Pd);
            else if (drop == 1) cut_plane<CGAL::Projection_traits_xz_3<EK>>(ar, g.second, T, cons, ET_of, Pd);
            else cut_plane<CGAL::Projection_traits_xy_3<EK>>(ar, g.second, T, cons, ET_of, Pd);
        }
        // out: soup ids for soup points, np + k for new ones
        st->in_id.resize(ar.P.size(), UINT32_MAX);
        std::vector<uint32_t> oid(ar.P.size());
        uint32_t nnew = 0;
        for (size_t i = 0; i < ar.P.size(); i++) oid[i] = st->in_id[i] != UINT32_MAX ? st->in_id[i] : np + nnew++;
        out->pts = (double *)std::malloc(((size_t)nnew + 1) * 3 * sizeof(double));
        out->tri = (uint32_t *)std::malloc((ar.F.size() + 1) * 3 * sizeof(uint32_t));
        out->src = (uint32_t *)std::malloc((ar.F.size() + 1) * sizeof(uint32_t));
        if (!out->pts || !out->tri || !out->src) throw std::bad_alloc();
        for (size_t i = 0; i < ar.P.size(); i++) {
            if (st->in_id[i] != UINT32_MAX) continue;
            double *q = out->pts + 3 * (size_t)(oid[i] - np);
            for (int k = 0; k < 3; k++) q[k] = CGAL::to_double(ar.P[i][k]);
        }
        for (size_t f = 0; f < ar.F.size(); f++) {
            for (int k = 0; k < 3; k++) out->tri[3 * f + k] = oid[ar.F[f][k]];
            out->src[f] = glob[ar.Fsrc[f]];
        }
        out->npts = nnew;
        out->ntri = (uint32_t)ar.F.size();
        out->state = st;
        return CG_OK;
    } catch (const std::exception &e) {
        delete st;
        std::free(out->pts), std::free(out->tri), std::free(out->src);
        std::memset(out, 0, sizeof *out);
        return cg_error_set(err, dynamic_cast<const std::bad_alloc *>(&e) ? CG_ERR_NOMEM : CG_ERR_INVALID,
                            "cgal: csg cut: %s", e.what());
    }
}

cg_result cg_cgal_csg_winding(const cg_csg_cut *cut, uint32_t k, const double *pts, uint32_t np, const uint32_t *tri,
                              const uint32_t *label, uint32_t nt, uint32_t nlabels, int *back, int *front, int *found,
                              cg_error *err) {
    *found = 0;
    (void)np;
    const Csg_state *st = (const Csg_state *)cut->state;
    if (!st || k >= st->ar.F.size()) return cg_error_set(err, CG_ERR_INVALID, "cgal: csg winding: no piece %u", k);
    try {
        const Arrangement &ar = st->ar;
        const EP &i = ar.P[ar.F[k][0]], &j = ar.P[ar.F[k][1]], &l = ar.P[ar.F[k][2]];
        const EP p = CGAL::centroid(i, j, l);
        const EK::Vector_3 n = CGAL::normal(i, j, l);
        const double pk[3] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
        double big = 1;
        for (int a = 0; a < 3; a++) big = std::max(big, std::fabs(pk[a]));
        const double eps = 1e-6 * big;   // lattice units: doubles are far finer
        auto ex = [&](uint32_t v) { const double *q = pts + 3 * (size_t)v; return EP(q[0], q[1], q[2]); };
        std::vector<double> &B = const_cast<Csg_state *>(st)->box;
        if (B.size() != 6 * (size_t)nt) {
            B.resize(6 * (size_t)nt);
            for (uint32_t t = 0; t < nt; t++)
                for (int a = 0; a < 3; a++) {
                    double lo = INFINITY, hi = -INFINITY;
                    for (int c = 0; c < 3; c++) {
                        double x = pts[3 * (size_t)tri[3 * (size_t)t + c] + a];
                        lo = std::min(lo, x), hi = std::max(hi, x);
                    }
                    B[6 * (size_t)t + a] = lo, B[6 * (size_t)t + 3 + a] = hi;
                }
        }
        auto box = [&](uint32_t t, double lo[3], double hi[3]) {
            for (int a = 0; a < 3; a++) lo[a] = B[6 * (size_t)t + a], hi[a] = B[6 * (size_t)t + 3 + a];
        };
        // the jump: triangles of p's plane that contain it
        std::vector<int> jump(nlabels, 0);
        std::vector<uint32_t> through;
        for (uint32_t t = 0; t < nt; t++) {
            double lo[3], hi[3];
            box(t, lo, hi);
            bool in = true;
            for (int a = 0; a < 3 && in; a++) in = pk[a] >= lo[a] - eps && pk[a] <= hi[a] + eps;
            if (!in) continue;
            ET tr(ex(tri[3 * (size_t)t]), ex(tri[3 * (size_t)t + 1]), ex(tri[3 * (size_t)t + 2]));
            if (CGAL::orientation(tr[0], tr[1], tr[2], p) != CGAL::COPLANAR || !tr.has_on(p)) continue;
            const EK::Vector_3 nt2 = CGAL::normal(tr[0], tr[1], tr[2]);
            if (CGAL::cross_product(nt2, n) != CGAL::NULL_VECTOR) return CG_OK;   // another plane through p
            jump[label[t]] += CGAL::sign(nt2 * n) == CGAL::POSITIVE ? 1 : -1;
            through.push_back(t);
        }
        std::vector<int> w(nlabels);
        for (const auto &dv : CSG_DIRS) {
            EK::Vector_3 d(dv[0], dv[1], dv[2]);
            CGAL::Sign s = CGAL::sign(d * n);
            if (s == CGAL::ZERO) continue;
            if (s == CGAL::NEGATIVE) d = -d;
            const double dd[3] = {CGAL::to_double(d.x()), CGAL::to_double(d.y()), CGAL::to_double(d.z())};
            const int axis = dd[0] == 0 && dd[1] == 0 ? 2 : dd[1] == 0 && dd[2] == 0 ? 0 : dd[0] == 0 && dd[2] == 0 ? 1 : -1;
            const EP q = p + d;
            std::fill(w.begin(), w.end(), 0);
            bool ok = true;
            size_t ti = 0;
            for (uint32_t t = 0; t < nt && ok; t++) {
                if (ti < through.size() && through[ti] == t) { ti++; continue; }
                double lo[3], hi[3];
                box(t, lo, hi);
                if (axis >= 0) {
                    int u = (axis + 1) % 3, v = (axis + 2) % 3;
                    if (pk[u] < lo[u] - eps || pk[u] > hi[u] + eps || pk[v] < lo[v] - eps || pk[v] > hi[v] + eps) continue;
                    if (dd[axis] > 0 ? hi[axis] < pk[axis] - eps : lo[axis] > pk[axis] + eps) continue;
                } else if (!ray_box(pk, dd, lo, hi, eps)) {
                    continue;
                }
                const EP a = ex(tri[3 * (size_t)t]), b = ex(tri[3 * (size_t)t + 1]), c = ex(tri[3 * (size_t)t + 2]);
                CGAL::Orientation side = CGAL::orientation(a, b, c, p);
                CGAL::Orientation o1 = CGAL::orientation(p, q, a, b), o2 = CGAL::orientation(p, q, b, c),
                                  o3 = CGAL::orientation(p, q, c, a);
                if (o1 != o2 || o2 != o3) {
                    // a miss, unless the line grazes an edge or vertex
                    if (o1 == CGAL::COPLANAR || o2 == CGAL::COPLANAR || o3 == CGAL::COPLANAR) {
                        int nz = (o1 != CGAL::COPLANAR) + (o2 != CGAL::COPLANAR) + (o3 != CGAL::COPLANAR);
                        CGAL::Orientation f = o1 != CGAL::COPLANAR ? o1 : o2 != CGAL::COPLANAR ? o2 : o3;
                        bool rest_same = (o1 == CGAL::COPLANAR || o1 == f) && (o2 == CGAL::COPLANAR || o2 == f) &&
                                         (o3 == CGAL::COPLANAR || o3 == f);
                        if (nz && rest_same) ok = false;   // through an edge or vertex of this triangle
                    }
                    continue;
                }
                if (o1 == CGAL::COPLANAR) { ok = false; continue; }   // all three zero: the line lies in its plane
                const EK::Vector_3 nt2 = CGAL::normal(a, b, c);
                CGAL::Sign dn = CGAL::sign(d * nt2);
                if (side == CGAL::COPLANAR || dn == CGAL::ZERO) { ok = false; continue; }
                if ((side == CGAL::POSITIVE) == (dn == CGAL::POSITIVE)) continue;   // behind p
                w[label[t]] += dn == CGAL::POSITIVE ? 1 : -1;
            }
            if (!ok) continue;
            for (uint32_t a = 0; a < nlabels; a++) front[a] = w[a], back[a] = w[a] + jump[a];
            *found = 1;
            return CG_OK;
        }
        return CG_OK;
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "cgal: csg winding: %s", e.what());
    }
}

void cg_cgal_csg_free(cg_csg_cut *cut) {
    delete (Csg_state *)cut->state;
    std::free(cut->pts), std::free(cut->tri), std::free(cut->src);
    std::memset(cut, 0, sizeof *cut);
}

} // extern "C"
