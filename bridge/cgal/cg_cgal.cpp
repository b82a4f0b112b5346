// cg_cgal.cpp - the CGAL bridge (see cg_cgal.h): the thin calls into CGAL
// (self-intersections, their removal, hole filling, corefinement) and the
// cg_mesh <-> Surface_mesh conversions they share with winding_union.cpp
// (declared in cg_cgal_internal.h).  CGAL headers take about a minute and
// 1-2 GB to compile, so the files here stay few.
#include "cg_cgal_internal.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Projection_traits_xz_3.h>
#include <CGAL/Projection_traits_yz_3.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/intersections.h>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/concurrent_vector.h>
#endif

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

static const uint32_t NONE = UINT32_MAX;
static const double UNION_BUDGET_S = 4.0;

namespace cg_cgal_detail {

bool finite3(const float *p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

static void make_soup(const cg_mesh *m, Soup &s) {
    s.rep.resize(m->nv);
    if (m->nv) cg_weld_exact(m->pos, m->nv, s.rep.data());
    s.tris.reserve(m->nf);
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t k = cg_mesh_face_size(m, f);
        const uint32_t *c = cg_mesh_face(m, f);
        if (k < 3) { s.skipped++; continue; }
        for (uint32_t i = 1; i + 1 < k; i++) {
            Tri t = {{c[0], c[i], c[i + 1]}, {s.rep[c[0]], s.rep[c[i]], s.rep[c[i + 1]]}, f};
            if (t.w[0] == t.w[1] || t.w[1] == t.w[2] || t.w[0] == t.w[2] ||
                !finite3(m->pos + 3 * (size_t)t.c[0]) || !finite3(m->pos + 3 * (size_t)t.c[1]) ||
                !finite3(m->pos + 3 * (size_t)t.c[2])) {
                s.skipped++;
                continue;
            }
            s.tris.push_back(t);
        }
    }
}

Point point_of(const cg_mesh *m, uint32_t v) {
    const float *p = m->pos + 3 * (size_t)v;
    return Point(p[0], p[1], p[2]);
}

// Thrown by the pair sink once max_pairs is reached (as PMP does).
struct Enough {};

#ifdef CGAL_LINKED_WITH_TBB
typedef tbb::concurrent_vector<std::pair<uint32_t, uint32_t>> Pair_sink;
#else
typedef std::vector<std::pair<uint32_t, uint32_t>> Pair_sink;
#endif

// The test of PMP's do_faces_intersect, on welded indices instead of mesh
// adjacency, so that it works on any soup (non-manifold edges included):
// a shared edge intersects only when the two triangles fold onto each
// other, a shared vertex only when an opposite edge pierces the other
// triangle, otherwise any contact counts.
static bool tris_intersect(const Tri &a, const Tri &b, const std::vector<Point> &P) {
    int ia[3], ib[3], ns = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (a.w[i] == b.w[j]) { ia[ns] = i; ib[ns] = j; ns++; }
    const Point &a0 = P[a.w[0]], &a1 = P[a.w[1]], &a2 = P[a.w[2]];
    const Point &b0 = P[b.w[0]], &b1 = P[b.w[1]], &b2 = P[b.w[2]];
    if (ns >= 3) return false;   // duplicate face: cg_report's business
    if (ns == 2) {
        const Point &p = P[a.w[ia[0]]], &q = P[a.w[ia[1]]];
        const Point &r = P[a.w[3 - ia[0] - ia[1]]], &s = P[b.w[3 - ib[0] - ib[1]]];
        return CGAL::coplanar(p, q, r, s) && CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
    }
    K::Triangle_3 ta(a0, a1, a2), tb(b0, b1, b2);
    if (ns == 1) {
        int i = ia[0], j = ib[0];
        K::Segment_3 sa(P[a.w[(i + 1) % 3]], P[a.w[(i + 2) % 3]]);
        K::Segment_3 sb(P[b.w[(j + 1) % 3]], P[b.w[(j + 2) % 3]]);
        return CGAL::do_intersect(ta, sb) || CGAL::do_intersect(tb, sa);
    }
    return CGAL::do_intersect(ta, tb);
}

typedef CGAL::Box_intersection_d::Box_with_info_d<double, 3, uint32_t,
                                                  CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS> Box;

struct Soup_callback {
    const std::vector<Tri> *T;
    const std::vector<Point> *P;
    Pair_sink *out;
    std::atomic<uint64_t> *found;
    uint64_t limit;
    void operator()(const Box *a, const Box *b) const {
        const Tri &ta = (*T)[a->info()], &tb = (*T)[b->info()];
        if (ta.src == tb.src) return;   // fan triangles of one polygon
        if (!tris_intersect(ta, tb, *P)) return;
        out->push_back(std::make_pair(std::min(ta.src, tb.src), std::max(ta.src, tb.src)));
        if (limit && ++*found >= limit) throw Enough();
    }
};

// Sorted unique source-face pairs, truncated to max_pairs.
static void finish_pairs(std::vector<std::pair<uint32_t, uint32_t>> &v, uint64_t max_pairs) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    if (max_pairs && v.size() > max_pairs) v.resize(max_pairs);
}

// PMP::self_intersections itself, when every usable triangle goes into a
// Surface_mesh; false when one does not (non-manifold input).
static bool pmp_pairs(const Soup &s, const std::vector<Point> &P, uint64_t max_pairs,
                      std::vector<std::pair<uint32_t, uint32_t>> &res) {
    Mesh sm;
    std::vector<VI> vmap(P.size(), Mesh::null_vertex());
    std::vector<uint32_t> face_tri;
    face_tri.reserve(s.tris.size());
    for (size_t t = 0; t < s.tris.size(); t++) {
        const Tri &tr = s.tris[t];
        VI v[3];
        for (int k = 0; k < 3; k++) {
            if (vmap[tr.w[k]] == Mesh::null_vertex()) vmap[tr.w[k]] = sm.add_vertex(P[tr.w[k]]);
            v[k] = vmap[tr.w[k]];
        }
        if (CGAL::collinear(P[tr.w[0]], P[tr.w[1]], P[tr.w[2]])) continue;   // PMP reports (f, f)
        FI f = sm.add_face(v[0], v[1], v[2]);
        if (f == Mesh::null_face()) return false;
        face_tri.push_back((uint32_t)t);
    }
    std::vector<std::pair<FI, FI>> fp;
    if (max_pairs && max_pairs < UINT32_MAX)
        PMP::self_intersections<CGAL::Parallel_if_available_tag>(
            faces(sm), sm, std::back_inserter(fp),
            CGAL::parameters::maximum_number((unsigned)max_pairs));
    else
        PMP::self_intersections<CGAL::Parallel_if_available_tag>(faces(sm), sm, std::back_inserter(fp));
    res.clear();
    for (auto &p : fp) {
        uint32_t a = s.tris[face_tri[p.first]].src, b = s.tris[face_tri[p.second]].src;
        if (a != b) res.push_back(std::make_pair(std::min(a, b), std::max(a, b)));
    }
    return true;
}

void soup_pairs(const Soup &s, const std::vector<Point> &P, uint64_t max_pairs,
                       std::vector<std::pair<uint32_t, uint32_t>> &res) {
    std::vector<Box> boxes;
    boxes.reserve(s.tris.size());
    for (size_t t = 0; t < s.tris.size(); t++) {
        const Tri &tr = s.tris[t];
        const Point &p = P[tr.w[0]], &q = P[tr.w[1]], &r = P[tr.w[2]];
        if (CGAL::collinear(p, q, r)) continue;
        boxes.push_back(Box(p.bbox() + q.bbox() + r.bbox(), (uint32_t)t));
    }
    std::vector<const Box *> ptr;
    ptr.reserve(boxes.size());
    for (const Box &b : boxes) ptr.push_back(&b);
    Pair_sink sink;
    std::atomic<uint64_t> found(0);
    Soup_callback cb = {&s.tris, &P, &sink, &found, max_pairs};
    try {
        CGAL::box_self_intersection_d<CGAL::Parallel_if_available_tag>(ptr.begin(), ptr.end(), cb, std::ptrdiff_t(2000));
    } catch (const Enough &) {
    }
    res.assign(sink.begin(), sink.end());
}

cg_result fail(cg_error *err, const char *what, const std::exception &e) {
    if (dynamic_cast<const std::bad_alloc *>(&e))
        return cg_error_set(err, CG_ERR_NOMEM, "cgal: %s: out of memory", what);
    return cg_error_set(err, CG_ERR_INVALID, "cgal: %s failed: %s", what, e.what());
}

static cg_result count_pairs(const cg_mesh *m, uint64_t max_pairs,
                             std::vector<std::pair<uint32_t, uint32_t>> &res) {
    Soup s;
    make_soup(m, s);
    std::vector<Point> P(m->nv);
    for (uint32_t v = 0; v < m->nv; v++) P[v] = point_of(m, v);   // welded reps are used only
    // Fan triangles of two polygons may give several pairs for one face
    // pair, merged afterwards: the limit can only be handed down for
    // triangle meshes.
    uint64_t limit = cg_mesh_is_triangles(m) ? max_pairs : 0;
    if (!pmp_pairs(s, P, limit, res)) soup_pairs(s, P, limit, res);
    finish_pairs(res, max_pairs);
    return CG_OK;
}

// ---- cg_mesh <-> Surface_mesh --------------------------------------------
//
// Vertices are welded classes; each Surface_mesh vertex remembers its class
// (v:cls, the representative vertex index) and each face its source face and
// original corners (f:src, f:corners), so that untouched faces come back
// with the caller's split vertices (seams) and attributes.
struct Conv {
    Mesh sm;
    Mesh::Property_map<VI, uint32_t> vcls;
    Mesh::Property_map<FI, uint32_t> fsrc;
    Mesh::Property_map<FI, std::array<uint32_t, 3>> fcorn;
    std::vector<uint32_t> rep;
    uint32_t dropped = 0;   // fan triangles that could not be added
};

static void conv_maps(Conv &cv) {
    cv.vcls = cv.sm.add_property_map<VI, uint32_t>("v:cls", NONE).first;
    cv.fsrc = cv.sm.add_property_map<FI, uint32_t>("f:src", NONE).first;
    cv.fcorn = cv.sm.add_property_map<FI, std::array<uint32_t, 3>>("f:corners").first;
}

// Build the Surface_mesh: directly when the welded triangles form a
// manifold, otherwise through orient_polygon_soup, which duplicates the
// vertices of non-manifold edges and vertices (and would flip faces of an
// inconsistently oriented input: run cg-repair's orientation first).
static void to_surface_mesh(const cg_mesh *m, Conv &cv) {
    Soup s;
    make_soup(m, s);
    cv.rep = s.rep;
    cv.dropped = s.skipped;
    conv_maps(cv);
    std::vector<VI> vmap(m->nv, Mesh::null_vertex());
    bool ok = true;
    for (const Tri &t : s.tris) {
        VI v[3];
        for (int k = 0; k < 3; k++) {
            if (vmap[t.w[k]] == Mesh::null_vertex()) {
                vmap[t.w[k]] = cv.sm.add_vertex(point_of(m, t.w[k]));
                cv.vcls[vmap[t.w[k]]] = t.w[k];
            }
            v[k] = vmap[t.w[k]];
        }
        FI f = cv.sm.add_face(v[0], v[1], v[2]);
        if (f == Mesh::null_face()) { ok = false; break; }
        cv.fsrc[f] = t.src;
        cv.fcorn[f] = {t.c[0], t.c[1], t.c[2]};
    }
    if (ok) return;

    cv.sm.clear();
    conv_maps(cv);
    std::vector<Point> pts;
    std::vector<uint32_t> pcls;   // point -> class
    std::vector<uint32_t> cls2pt(m->nv, NONE);
    std::vector<std::array<std::size_t, 3>> polys;
    polys.reserve(s.tris.size());
    for (const Tri &t : s.tris) {
        std::array<std::size_t, 3> p;
        for (int k = 0; k < 3; k++) {
            if (cls2pt[t.w[k]] == NONE) {
                cls2pt[t.w[k]] = (uint32_t)pts.size();
                pts.push_back(point_of(m, t.w[k]));
                pcls.push_back(t.w[k]);
            }
            p[k] = cls2pt[t.w[k]];
        }
        polys.push_back(p);
    }
    std::vector<std::array<std::size_t, 3>> before = polys;
    PMP::orient_polygon_soup(pts, polys);
    pcls.resize(pts.size(), NONE);
    for (size_t i = 0; i < polys.size(); i++)   // new points are copies: find their class
        for (int k = 0; k < 3; k++)
            if (pcls[polys[i][k]] == NONE)
                for (int j = 0; j < 3; j++)
                    if (pts[polys[i][k]] == pts[before[i][j]]) pcls[polys[i][k]] = pcls[before[i][j]];
    std::vector<VI> pv(pts.size());
    for (size_t i = 0; i < pts.size(); i++) {
        pv[i] = cv.sm.add_vertex(pts[i]);
        cv.vcls[pv[i]] = pcls[i];
    }
    for (size_t i = 0; i < polys.size(); i++) {
        const Tri &t = s.tris[i];
        FI f = cv.sm.add_face(pv[polys[i][0]], pv[polys[i][1]], pv[polys[i][2]]);
        if (f == Mesh::null_face()) { cv.dropped++; continue; }
        cv.fsrc[f] = t.src;
        // orient_polygon_soup may have reversed the polygon: keep the
        // original corners in the face's order
        bool same = false;
        for (int r = 0; r < 3 && !same; r++)
            same = pcls[polys[i][0]] == t.w[r] && pcls[polys[i][1]] == t.w[(r + 1) % 3];
        if (same) cv.fcorn[f] = {t.c[0], t.c[1], t.c[2]};
        else cv.fcorn[f] = {t.c[0], t.c[2], t.c[1]};
    }
    for (VI v : cv.sm.vertices())   // points orient_polygon_soup left unused
        if (cv.sm.is_isolated(v)) cv.sm.remove_vertex(v);
    cv.sm.collect_garbage();
}

// Back to a cg_mesh, into out (m is the original).  See cg_cgal.h.
static cg_result from_surface_mesh(Conv &cv, const cg_mesh *m, cg_mesh *out, cg_error *err) {
    Mesh &sm = cv.sm;
    sm.collect_garbage();
    const uint32_t nsv = (uint32_t)sm.number_of_vertices();
    // Nearest (in edges) original class for every vertex: multi-source BFS.
    std::vector<uint32_t> near(nsv, NONE);
    std::deque<VI> q;
    for (VI v : sm.vertices())
        if (cv.vcls[v] != NONE) { near[v.idx()] = cv.vcls[v]; q.push_back(v); }
    while (!q.empty()) {
        VI v = q.front();
        q.pop_front();
        if (sm.is_isolated(v)) continue;
        for (VI w : CGAL::vertices_around_target(sm.halfedge(v), sm))
            if (near[w.idx()] == NONE) { near[w.idx()] = near[v.idx()]; q.push_back(w); }
    }
    // Class position after CGAL (smoothing may have moved vertices).
    std::vector<uint32_t> cls_sv(m->nv, NONE);
    for (VI v : sm.vertices())
        if (cv.vcls[v] != NONE) cls_sv[cv.vcls[v]] = v.idx();

    // Output vertices: all original vertices, then the new ones; faces.
    std::vector<uint32_t> newidx(nsv, NONE);
    uint32_t nnew = 0;
    for (VI v : sm.vertices())
        if (cv.vcls[v] == NONE) newidx[v.idx()] = m->nv + nnew++;
    std::vector<uint32_t> corners;
    std::vector<uint32_t> fsrc;
    corners.reserve(3 * sm.number_of_faces());
    for (FI f : sm.faces()) {
        HI h = sm.halfedge(f);
        VI v[3] = {sm.target(h), sm.target(sm.next(h)), sm.source(h)};
        // v[2] = source(h) closes the loop: order target(h), target(next), source(h)
        uint32_t cls[3] = {cv.vcls[v[0]], cv.vcls[v[1]], cv.vcls[v[2]]};
        uint32_t c[3];
        int rot = -1;
        if (cv.fsrc[f] != NONE) {
            const std::array<uint32_t, 3> &o = cv.fcorn[f];
            for (int r = 0; r < 3 && rot < 0; r++)
                if (cls[0] == cv.rep[o[r]] && cls[1] == cv.rep[o[(r + 1) % 3]] &&
                    cls[2] == cv.rep[o[(r + 2) % 3]])
                    rot = r;
            if (rot >= 0)
                for (int k = 0; k < 3; k++) c[k] = o[(k + rot) % 3];
        }
        if (rot < 0)
            for (int k = 0; k < 3; k++) c[k] = cls[k] != NONE ? cls[k] : newidx[v[k].idx()];
        corners.insert(corners.end(), c, c + 3);
        fsrc.push_back(cv.fsrc[f]);
    }
    // Labels of new faces: those of a neighbouring face (BFS over faces).
    const uint32_t nf = (uint32_t)fsrc.size();
    if (m->group || m->material) {
        std::deque<FI> fq;
        for (FI f : sm.faces()) if (fsrc[f.idx()] != NONE) fq.push_back(f);
        while (!fq.empty()) {
            FI f = fq.front();
            fq.pop_front();
            for (HI h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) {
                FI g = sm.face(sm.opposite(h));
                if (g != Mesh::null_face() && fsrc[g.idx()] == NONE) {
                    fsrc[g.idx()] = fsrc[f.idx()];
                    fq.push_back(g);
                }
            }
        }
    }
    // Keep only referenced vertices.
    const uint32_t ntot = m->nv + nnew;
    std::vector<uint32_t> remap(ntot, NONE);
    std::vector<uint32_t> order;
    for (uint32_t c : corners)
        if (remap[c] == NONE) { remap[c] = 0; }
    uint32_t nv = 0;
    for (uint32_t i = 0; i < ntot; i++)
        if (remap[i] != NONE) { remap[i] = nv++; order.push_back(i); }
    unsigned attrs = (m->nrm ? CG_ATTR_NORMAL : 0) | (m->uv ? CG_ATTR_UV : 0) | (m->col ? CG_ATTR_COLOR : 0);
    cg_mesh r;
    cg_mesh_init(&r);
    if (cg_mesh_alloc(&r, nv, attrs, nf, 3 * nf, 0, err) != CG_OK) return err ? err->code : CG_ERR_NOMEM;
    std::vector<uint32_t> new_sv(nnew);
    for (VI v : sm.vertices())
        if (cv.vcls[v] == NONE) new_sv[newidx[v.idx()] - m->nv] = v.idx();
    for (uint32_t i = 0; i < nv; i++) {
        uint32_t o = order[i], attr_from, sv;
        if (o < m->nv) {
            attr_from = o;
            sv = cls_sv[cv.rep[o]];
        } else {
            sv = new_sv[o - m->nv];
            attr_from = near[sv] != NONE ? near[sv] : NONE;
        }
        if (sv != NONE) {
            const Point &p = sm.point(VI(sv));
            r.pos[3 * i] = (float)p.x(); r.pos[3 * i + 1] = (float)p.y(); r.pos[3 * i + 2] = (float)p.z();
        } else {
            memcpy(r.pos + 3 * i, m->pos + 3 * (size_t)o, 3 * sizeof(float));
        }
        if (r.nrm) {
            if (attr_from != NONE) memcpy(r.nrm + 3 * i, m->nrm + 3 * (size_t)attr_from, 3 * sizeof(float));
            else memset(r.nrm + 3 * i, 0, 3 * sizeof(float));
        }
        if (r.uv) {
            if (attr_from != NONE) memcpy(r.uv + 2 * i, m->uv + 2 * (size_t)attr_from, 2 * sizeof(float));
            else memset(r.uv + 2 * i, 0, 2 * sizeof(float));
        }
        if (r.col) {
            if (attr_from != NONE) memcpy(r.col + 4 * i, m->col + 4 * (size_t)attr_from, 4 * sizeof(float));
            else for (int k = 0; k < 4; k++) r.col[4 * i + k] = 1.0f;
        }
    }
    for (uint32_t k = 0; k < 3 * nf; k++) r.corners[k] = remap[corners[k]];
    // Face labels and their name tables.
    struct Lab { uint32_t **arr; char ***names; uint32_t *nnames; uint32_t *src; char **srcnames; uint32_t nsrc; };
    Lab labs[2] = {{&r.group, &r.group_names, &r.ngroup_names, m->group, m->group_names, m->ngroup_names},
                   {&r.material, &r.material_names, &r.nmaterial_names, m->material, m->material_names,
                    m->nmaterial_names}};
    for (Lab &l : labs) {
        if (!l.src) continue;
        *l.arr = (uint32_t *)malloc(sizeof(uint32_t) * (nf ? nf : 1));
        if (!*l.arr) { cg_mesh_free(&r); return cg_error_set(err, CG_ERR_NOMEM, "cgal: out of memory"); }
        for (uint32_t f = 0; f < nf; f++) (*l.arr)[f] = fsrc[f] != NONE ? l.src[fsrc[f]] : 0;
        for (uint32_t i = 0; i < l.nsrc; i++)
            if (cg_names_intern(l.names, l.nnames, l.srcnames[i], strlen(l.srcnames[i])) == UINT32_MAX) {
                cg_mesh_free(&r);
                return cg_error_set(err, CG_ERR_NOMEM, "cgal: out of memory");
            }
    }
    if (m->mtllib && !(r.mtllib = strdup(m->mtllib))) {
        cg_mesh_free(&r);
        return cg_error_set(err, CG_ERR_NOMEM, "cgal: out of memory");
    }
    cg_mesh_move(out, &r);
    return CG_OK;
}

static std::vector<HI> border_cycles(Mesh &sm) {
    std::vector<HI> cycles;
    PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
    return cycles;
}

static uint32_t cycle_length(const Mesh &sm, HI h) {
    uint32_t n = 0;
    for (HI g : CGAL::halfedges_around_face(h, sm)) { (void)g; n++; }
    return n;
}

// Fill the holes of sm up to max_edges (0 = all) with
// triangulate_refine_and_fair_hole.
void fill_all(Mesh &sm, uint32_t max_edges, cg_fill_stats &st) {
    std::vector<HI> cycles = border_cycles(sm);
    st.holes += (uint32_t)cycles.size();
    for (HI h : cycles) {
        if (max_edges && cycle_length(sm, h) > max_edges) { st.skipped++; continue; }
        std::vector<FI> nf;
        std::vector<VI> nv;
        auto res = PMP::triangulate_refine_and_fair_hole(sm, h, std::back_inserter(nf), std::back_inserter(nv));
        if (std::get<0>(res)) st.filled++;
        else st.skipped++;
        st.faces_added += (uint32_t)nf.size();
        st.vertices_added += (uint32_t)nv.size();
    }
}

// The caller's welded triangles as a Surface_mesh, positions only; false
// when a triangle does not fit a manifold (the mesh is then incomplete).
bool manifold_mesh(const cg_mesh *m, Mesh &sm) {
    Soup s;
    make_soup(m, s);
    std::vector<VI> vmap(m->nv, Mesh::null_vertex());
    for (const Tri &t : s.tris) {
        VI v[3];
        for (int k = 0; k < 3; k++) {
            if (vmap[t.w[k]] == Mesh::null_vertex()) vmap[t.w[k]] = sm.add_vertex(point_of(m, t.w[k]));
            v[k] = vmap[t.w[k]];
        }
        if (sm.add_face(v[0], v[1], v[2]) == Mesh::null_face()) return false;
    }
    return true;
}

// A float triangle soup (may be empty), then the meshes, one after
// another, as m's new content (positions only).
cg_result meshes_to_cg(const std::vector<Mesh *> &ms, cg_mesh *m, cg_error *err,
                              const std::vector<float> &soup_pos, const std::vector<uint32_t> &soup_tri) {
    uint32_t nv = (uint32_t)(soup_pos.size() / 3), nf = (uint32_t)(soup_tri.size() / 3);
    for (Mesh *a : ms) {
        a->collect_garbage();
        nv += (uint32_t)a->number_of_vertices();
        nf += (uint32_t)a->number_of_faces();
    }
    cg_mesh r;
    cg_mesh_init(&r);
    if (cg_mesh_alloc(&r, nv, 0, nf, 3 * nf, 0, err) != CG_OK) return err ? err->code : CG_ERR_NOMEM;
    if (!soup_pos.empty()) memcpy(r.pos, soup_pos.data(), soup_pos.size() * sizeof(float));
    if (!soup_tri.empty()) memcpy(r.corners, soup_tri.data(), soup_tri.size() * sizeof(uint32_t));
    uint32_t vb = (uint32_t)(soup_pos.size() / 3), k = (uint32_t)soup_tri.size();
    for (Mesh *a : ms) {
        for (VI v : a->vertices()) {
            const Point &p = a->point(v);
            r.pos[3 * (vb + v.idx())] = (float)p.x();
            r.pos[3 * (vb + v.idx()) + 1] = (float)p.y();
            r.pos[3 * (vb + v.idx()) + 2] = (float)p.z();
        }
        for (FI f : a->faces())
            for (VI v : CGAL::vertices_around_face(a->halfedge(f), *a)) r.corners[k++] = vb + (uint32_t)v.idx();
        vb += (uint32_t)a->number_of_vertices();
    }
    cg_mesh_move(m, &r);
    return CG_OK;
}

bool has_degenerate_face(const Mesh &c) {
    for (FI f : c.faces())
        if (PMP::is_degenerate_triangle_face(f, c)) return true;
    return false;
}

// The same triangles under another kernel: exact for chained unions, and
// back to doubles (then to floats by meshes_to_cg) once they are done; the
// caller counts the pairs again, as rounding can leave slivers that touch.
template <class To, class From>
static To convert_mesh(const From &src) {
    typedef typename To::Point P;
    To dst;
    std::vector<typename To::Vertex_index> vm(src.number_of_vertices() + src.number_of_removed_vertices());
    for (typename From::Vertex_index v : src.vertices()) {
        const typename From::Point &p = src.point(v);
        vm[v.idx()] = dst.add_vertex(P(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
    }
    for (typename From::Face_index f : src.faces()) {
        std::array<typename To::Vertex_index, 3> t;
        int k = 0;
        for (typename From::Vertex_index v : CGAL::vertices_around_face(src.halfedge(f), src))
            if (k < 3) t[k++] = vm[v.idx()];
        dst.add_face(t[0], t[1], t[2]);
    }
    return dst;
}

// The union of two closed exact solids into out; false when CGAL refuses
// it or the result is not closed (copies: corefinement changes its inputs).
static bool exact_union(const EMesh &a, const EMesh &b, EMesh &out) {
    EMesh a1 = a, b1 = b;
    try {
        return PMP::corefine_and_compute_union(a1, b1, out) && CGAL::is_closed(out);
    } catch (...) {
        return false;
    }
}

} // namespace cg_cgal_detail

using namespace cg_cgal_detail;

extern "C" {

cg_result cg_cgal_self_intersections(const cg_mesh *m, uint64_t max_pairs, uint64_t *count,
                                     cg_index_list *pairs, cg_error *err) {
    if (count) *count = 0;
    if (pairs) { pairs->n = 0; pairs->idx = NULL; }
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: self_intersections: no mesh");
    try {
        std::vector<std::pair<uint32_t, uint32_t>> res;
        count_pairs(m, max_pairs, res);
        if (res.size() > UINT32_MAX / 2)
            return cg_error_set(err, CG_ERR_NOMEM, "cgal: self_intersections: %zu pairs is too many to list",
                                res.size());
        if (count) *count = res.size();
        if (pairs) {
            pairs->idx = (uint32_t *)malloc(sizeof(uint32_t) * (2 * res.size() + 1));
            if (!pairs->idx) return cg_error_set(err, CG_ERR_NOMEM, "cgal: self_intersections: out of memory");
            for (size_t i = 0; i < res.size(); i++) {
                pairs->idx[2 * i] = res[i].first;
                pairs->idx[2 * i + 1] = res[i].second;
            }
            pairs->n = (uint32_t)res.size();
        }
        return CG_OK;
    } catch (const std::exception &e) {
        if (pairs) { free(pairs->idx); pairs->idx = NULL; pairs->n = 0; }
        return fail(err, "PMP::self_intersections", e);
    } catch (...) {
        if (pairs) { free(pairs->idx); pairs->idx = NULL; pairs->n = 0; }
        return cg_error_set(err, CG_ERR_INVALID, "cgal: PMP::self_intersections failed");
    }
}

cg_result cg_cgal_resolve_self_intersections(cg_mesh *m, uint64_t *pairs_after, cg_error *err) {
    if (pairs_after) *pairs_after = 0;
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: remove_self_intersections: no mesh");
    cg_mesh best;
    cg_mesh_init(&best);
    try {
        std::vector<std::pair<uint32_t, uint32_t>> res;
        count_pairs(m, 0, res);
        const uint64_t n0 = res.size();
        if (pairs_after) *pairs_after = n0;
        if (n0 == 0) return CG_OK;   // nothing to do: leave the mesh untouched
        cg_report r0;
        cg_report_options ro = {0, 0, 0};
        if (cg_report_compute(m, &ro, &r0, err) != CG_OK) return err ? err->code : CG_ERR_INVALID;
        const double area0 = r0.area;
        const int closed0 = r0.closed, manifold0 = r0.manifold;
        cg_report_free(&r0);   // (it clears the struct)
        // Two tries: keeping the genus (CGAL's default), then allowing it to
        // change (which also lets CGAL cut through pinched vertices).  A try
        // is kept only if it leaves fewer pairs, keeps 90% of the area and
        // does not open a closed mesh or break a manifold one; the fewest
        // pairs win, then the most area.  Nothing kept: mesh unchanged.
        uint64_t best_pairs = n0;
        double best_area = 0;
        for (int attempt = 0; attempt < 2 && best_pairs > 0; attempt++) {
            Conv cv;
            to_surface_mesh(m, cv);
            const bool was_closed = CGAL::is_closed(cv.sm);
            PMP::experimental::remove_self_intersections(cv.sm,
                                                         CGAL::parameters::preserve_genus(attempt == 0));
            // The removal cuts out the intersecting region and refills it;
            // when a refill fails it leaves a hole.  A solid stays a solid.
            if (was_closed && !CGAL::is_closed(cv.sm)) {
                cg_fill_stats st = {0, 0, 0, 0, 0};
                fill_all(cv.sm, 0, st);
            }
            cg_mesh out;
            cg_mesh_init(&out);
            cg_result rc = from_surface_mesh(cv, m, &out, err);
            if (rc != CG_OK) { cg_mesh_free(&best); return rc; }
            cg_report r1;
            if (cg_report_compute(&out, &ro, &r1, err) != CG_OK) {
                cg_mesh_free(&out);
                cg_mesh_free(&best);
                return err ? err->code : CG_ERR_INVALID;
            }
            count_pairs(&out, 0, res);
            const uint64_t n1 = res.size();
            const bool ok = n1 < n0 && r1.area >= 0.9 * area0 && (!closed0 || r1.closed) &&
                            (!manifold0 || r1.manifold);
            if (ok && (n1 < best_pairs || (n1 == best_pairs && r1.area > best_area))) {
                cg_mesh_move(&best, &out);
                best_pairs = n1;
                best_area = r1.area;
            }
            cg_report_free(&r1);
            cg_mesh_free(&out);
        }
        if (best_pairs < n0) cg_mesh_move(m, &best);
        cg_mesh_free(&best);
        if (pairs_after) *pairs_after = best_pairs;
        return CG_OK;
    } catch (const std::exception &e) {
        cg_mesh_free(&best);
        return fail(err, "PMP::experimental::remove_self_intersections", e);
    } catch (...) {
        cg_mesh_free(&best);
        return cg_error_set(err, CG_ERR_INVALID, "cgal: PMP::experimental::remove_self_intersections failed");
    }
}

cg_result cg_cgal_fill_holes(cg_mesh *m, uint32_t max_hole_edges, cg_fill_stats *st, cg_error *err) {
    cg_fill_stats local = {0, 0, 0, 0, 0};
    if (!st) st = &local;
    *st = local;
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: triangulate_refine_and_fair_hole: no mesh");
    try {
        Conv cv;
        to_surface_mesh(m, cv);
        fill_all(cv.sm, max_hole_edges, *st);
        if (st->faces_added == 0) return CG_OK;
        cg_mesh out;
        cg_mesh_init(&out);
        cg_result rc = from_surface_mesh(cv, m, &out, err);
        if (rc != CG_OK) return rc;
        cg_mesh_move(m, &out);
        return CG_OK;
    } catch (const std::exception &e) {
        return fail(err, "PMP::triangulate_refine_and_fair_hole", e);
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "cgal: PMP::triangulate_refine_and_fair_hole failed");
    }
}

cg_result cg_cgal_union_components(cg_mesh *m, uint32_t *merged, cg_error *err) {
    if (merged) *merged = 0;
    if (!m) return cg_error_set(err, CG_ERR_INVALID, "cgal: corefine_and_compute_union: no mesh");
    const char *step = "conversion";
    try {
        Mesh sm;
        if (!manifold_mesh(m, sm))
            return cg_error_set(err, CG_ERR_TOPOLOGY, "cgal: corefine_and_compute_union: input is not a manifold");
        step = "PMP::split_connected_components";
        std::vector<Mesh> cc;
        PMP::split_connected_components(sm, cc);
        // Closed, self-intersection free components can be united; the
        // largest first so each union adds a small piece to the big one.
        std::vector<Mesh *> solid, rest;
        step = "PMP::does_self_intersect";
        for (Mesh &c : cc) {
            // corefinement's precondition: no degenerate triangle (it
            // crashes on them in release builds)
            if (!has_degenerate_face(c) && CGAL::is_closed(c) && !PMP::does_self_intersect(c)) {
                if (!PMP::is_outward_oriented(c)) PMP::reverse_face_orientations(c);
                solid.push_back(&c);
            } else {
                rest.push_back(&c);
            }
        }
        std::sort(solid.begin(), solid.end(),
                  [](const Mesh *a, const Mesh *b) { return a->number_of_faces() > b->number_of_faces(); });
        std::vector<EMesh> acc;
        std::vector<CGAL::Bbox_3> acc_box;
        uint32_t n = 0;
        step = "PMP::corefine_and_compute_union";
        // Each union corefines the growing solid again: on assemblies of
        // a hundred interpenetrating shells that takes tens of seconds (and
        // the result loses too much to be kept).  Past the budget the rest
        // stays as it is.
        const auto t_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(UNION_BUDGET_S);
        for (Mesh *c : solid) {
            EMesh ec = convert_mesh<EMesh>(*c);
            CGAL::Bbox_3 bc = PMP::bbox(*c);
            bool done = false;
            // Union with the first accumulated solid it overlaps (bounding
            // boxes); a separate solid starts its own.
            for (size_t i = 0; i < acc.size() && std::chrono::steady_clock::now() <= t_end; i++) {
                if (!CGAL::do_overlap(acc_box[i], bc)) continue;
                EMesh out;
                if (exact_union(acc[i], ec, out)) {
                    acc[i] = std::move(out);
                    acc_box[i] += bc;
                    n++;
                    done = true;
                    break;
                }
            }
            if (!done) {
                acc.push_back(std::move(ec));
                acc_box.push_back(bc);
            }
        }
        // A shell that bridges two accumulated solids joined only the
        // first: unite the solids themselves until none overlaps another.
        for (bool again = true; again && std::chrono::steady_clock::now() <= t_end;) {
            again = false;
            for (size_t i = 0; i < acc.size() && !again; i++)
                for (size_t j = i + 1; j < acc.size() && !again; j++) {
                    if (!CGAL::do_overlap(acc_box[i], acc_box[j]) || std::chrono::steady_clock::now() > t_end) continue;
                    EMesh out;
                    bool touch = false;
                    try {
                        touch = PMP::do_intersect(acc[i], acc[j]);
                    } catch (...) {
                    }
                    if (!touch || !exact_union(acc[i], acc[j], out)) continue;
                    acc[i] = std::move(out);
                    acc_box[i] += acc_box[j];
                    acc.erase(acc.begin() + j);
                    acc_box.erase(acc_box.begin() + j);
                    n++;
                    again = true;
                }
        }
        step = "output";
        std::vector<Mesh> outm;
        outm.reserve(acc.size() + rest.size());
        for (EMesh &a : acc) outm.push_back(convert_mesh<Mesh>(a));
        std::vector<Mesh *> all;
        for (Mesh &a : outm) all.push_back(&a);
        for (Mesh *c : rest) all.push_back(c);
        cg_result rc = meshes_to_cg(all, m, err);
        if (rc != CG_OK) return rc;
        if (merged) *merged = n;
        return CG_OK;
    } catch (const std::exception &e) {
        return fail(err, step, e);
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "cgal: %s failed", step);
    }
}

} // extern "C"
