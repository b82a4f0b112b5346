/* octree_contour.c - dual contouring on the adaptive octree (Ju, Losasso,
 * Schaefer, Warren, "Dual contouring of Hermite data", SIGGRAPH 2002,
 * section 3.2: cellProc / faceProc / edgeProc), and the leaves as OBJ
 * line boxes.  cg_octree.h has the contract.
 *
 * Axis a's bit in a child or corner index is 4 >> a (x = 4, y = 2, z = 1).
 * An edge along axis e has the 4 cells around it at q[2 su + sv], su / sv
 * the side (0 low, 1 high) along u = e + 1 and v = e + 2 (mod 3); listed
 * as q[0], q[2], q[3], q[1] they turn counter-clockwise about +e. */
#include "cg_octree.h"
#include "octree_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct dc_ctx {
    const cg_octree *o;
    float *val;    /* the corner values, disambiguated (a copy of o->val) */
    uint32_t *vid; /* vertex of each node, UINT32_MAX = none yet */
    float *pos;
    uint32_t nv, vcap;
    uint32_t *tri;
    uint32_t nt, tcap;
    uint32_t quads, degenerate;
    int fail;
} dc_ctx;

static inline unsigned abit(int a) { return 4u >> a; }

/* Child ch of c, or c itself when it is a leaf. */
static cg_oct_cell sub(const cg_octree *o, const cg_oct_cell *c, unsigned ch) {
    uint32_t first = o->child[c->node];
    if (!first) return *c;
    cg_oct_cell k = {first + ch, c->level + 1,
                     {2 * c->xyz[0] + ((ch >> 2) & 1), 2 * c->xyz[1] + ((ch >> 1) & 1), 2 * c->xyz[2] + (ch & 1)}};
    return k;
}

/* Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi
 * rotations: a becomes diagonal, v holds the eigenvectors as columns. */
static void jacobi3(double a[3][3], double v[3][3]) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) v[i][j] = i == j;
    for (int sweep = 0; sweep < 12; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        if (off < 1e-20) break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (fabs(a[p][q]) < 1e-30) continue;
                double th = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 3; k++) {
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq, a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk, a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq, v[k][q] = s * vkp + c * vkq;
                }
            }
    }
}

/* The leaf's vertex: the QEF minimiser of its edge crossings (truncated
 * pseudo-inverse about the mass point, eigenvalues below a tenth of the
 * largest dropped: Lindstrom 2000 / Ju et al. 2002), clamped into the leaf;
 * fallback (a crossing of the minimal edge that asked) when none of its
 * own edges is crossed. */
static uint32_t leaf_vertex(dc_ctx *D, const cg_oct_cell *c, const double fallback[3]) {
    if (D->vid[c->node] != UINT32_MAX) return D->vid[c->node];
    const cg_octree *o = D->o;
    const float *fv = D->val + 8 * (size_t)c->node;
    double cv[8], size = cg_octree_cell(o) * (double)(1u << (o->depth - c->level)), lo[3];
    for (int k = 0; k < 8; k++) cv[k] = fv[k];
    for (int k = 0; k < 3; k++) lo[k] = o->origin[k] + size * c->xyz[k];
    double ata[3][3] = {{0}}, atb[3] = {0}, mass[3] = {0};
    int n = 0;
    for (int a = 0; a < 3; a++)
        for (unsigned r = 0; r < 4; r++) {
            int b = (a + 1) % 3, w = (a + 2) % 3;
            unsigned c0 = ((r >> 1) ? abit(b) : 0) | ((r & 1) ? abit(w) : 0), c1 = c0 | abit(a);
            double v0 = cv[c0] - o->iso, v1 = cv[c1] - o->iso;
            if ((v0 < 0) == (v1 < 0)) continue;
            double t = v0 / (v0 - v1), tt[3];
            tt[a] = t, tt[b] = (r >> 1), tt[w] = (r & 1);
            double p[3], g[3];
            for (int k = 0; k < 3; k++) p[k] = lo[k] + size * tt[k];
            for (int k = 0; k < 3; k++) {
                double t1[3] = {tt[0], tt[1], tt[2]}, t0[3] = {tt[0], tt[1], tt[2]};
                t1[k] = 1, t0[k] = 0; /* trilinear is linear along each axis */
                g[k] = cg_vol_lerp3(cv, t1[0], t1[1], t1[2]) - cg_vol_lerp3(cv, t0[0], t0[1], t0[2]);
            }
            double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            for (int k = 0; k < 3; k++) mass[k] += p[k];
            n++;
            if (!(gl > 0)) continue;
            for (int k = 0; k < 3; k++) g[k] /= gl;
            double d = g[0] * p[0] + g[1] * p[1] + g[2] * p[2];
            for (int i = 0; i < 3; i++) {
                atb[i] += g[i] * d;
                for (int j = 0; j < 3; j++) ata[i][j] += g[i] * g[j];
            }
        }
    double x[3];
    if (!n) {
        for (int k = 0; k < 3; k++) x[k] = fallback[k];
    } else {
        for (int k = 0; k < 3; k++) mass[k] /= n;
        double rhs[3], ev[3][3], a2[3][3];
        for (int i = 0; i < 3; i++) {
            rhs[i] = atb[i];
            for (int j = 0; j < 3; j++) rhs[i] -= ata[i][j] * mass[j], a2[i][j] = ata[i][j];
        }
        jacobi3(a2, ev);
        double emax = fmax(fabs(a2[0][0]), fmax(fabs(a2[1][1]), fabs(a2[2][2])));
        for (int k = 0; k < 3; k++) x[k] = mass[k];
        for (int e = 0; e < 3; e++) {
            double lam = a2[e][e];
            if (!(fabs(lam) > 0.1 * emax) || emax == 0) continue;
            double proj = ev[0][e] * rhs[0] + ev[1][e] * rhs[1] + ev[2][e] * rhs[2];
            for (int k = 0; k < 3; k++) x[k] += ev[k][e] * proj / lam;
        }
    }
    /* inside the leaf by a hair, so that the vertices of two leaves never
     * meet on their common boundary (a weld would pinch the mesh there) */
    for (int k = 0; k < 3; k++) x[k] = fmin(fmax(x[k], lo[k] + 1e-3 * size), lo[k] + (1 - 1e-3) * size);
    if (D->nv == D->vcap) {
        uint32_t cap = D->vcap ? D->vcap * 2 : 1024;
        float *p = cap > D->vcap ? realloc(D->pos, (size_t)cap * 3 * sizeof *p) : NULL;
        if (!p) {
            D->fail = 1;
            return UINT32_MAX;
        }
        D->pos = p, D->vcap = cap;
    }
    for (int k = 0; k < 3; k++) D->pos[3 * (size_t)D->nv + k] = (float)x[k];
    return D->vid[c->node] = D->nv++;
}

static void add_tri(dc_ctx *D, uint32_t a, uint32_t b, uint32_t c) {
    if (D->nt == D->tcap) {
        uint32_t cap = D->tcap ? D->tcap * 2 : 1024;
        uint32_t *t = cap > D->tcap ? realloc(D->tri, (size_t)cap * 3 * sizeof *t) : NULL;
        if (!t) {
            D->fail = 1;
            return;
        }
        D->tri = t, D->tcap = cap;
    }
    D->tri[3 * (size_t)D->nt] = a, D->tri[3 * (size_t)D->nt + 1] = b, D->tri[3 * (size_t)D->nt + 2] = c;
    D->nt++;
}

static double dist2(const float *p, const float *q) {
    double s = 0;
    for (int k = 0; k < 3; k++) s += (double)(p[k] - q[k]) * (p[k] - q[k]);
    return s;
}

/* A minimal edge with its 4 leaves: a polygon when its ends change sign. */
static void process_edge(dc_ctx *D, const cg_oct_cell q[4], int e) {
    const cg_octree *o = D->o;
    int u = (e + 1) % 3, v = (e + 2) % 3, deep = 0;
    for (int k = 1; k < 4; k++)
        if (q[k].level > q[deep].level) deep = k;
    unsigned su = (unsigned)deep >> 1, sv = (unsigned)deep & 1;
    unsigned c0 = (su ? 0 : abit(u)) | (sv ? 0 : abit(v)), c1 = c0 | abit(e);
    const float *fv = D->val + 8 * (size_t)q[deep].node;
    double v0 = fv[c0] - o->iso, v1 = fv[c1] - o->iso;
    if ((v0 < 0) == (v1 < 0)) return;
    /* the crossing, for a leaf none of whose own edges is crossed */
    double size = cg_octree_cell(o) * (double)(1u << (o->depth - q[deep].level)), p[3];
    for (int k = 0; k < 3; k++) p[k] = o->origin[k] + size * ((double)q[deep].xyz[k] + ((c0 & abit(k)) ? 1 : 0));
    p[e] += size * (v0 / (v0 - v1));
    static const int ring[4] = {0, 2, 3, 1};
    uint32_t id[4], node[4];
    int n = 0;
    for (int i = 0; i < 4; i++) {
        int k = v0 < 0 ? ring[i] : ring[3 - i]; /* normals towards increasing values */
        if (n && node[n - 1] == q[k].node) continue;
        if (n == 3 && node[0] == q[k].node) continue;
        node[n] = q[k].node;
        id[n] = leaf_vertex(D, &q[k], p);
        if (D->fail) return;
        n++;
    }
    if (n > 1 && node[n - 1] == node[0]) n--;
    D->quads++;
    if (n == 3) {
        D->degenerate++;
        add_tri(D, id[0], id[1], id[2]);
    } else if (n == 4) {
        /* the shorter diagonal */
        const float *P = D->pos;
        if (dist2(P + 3 * (size_t)id[0], P + 3 * (size_t)id[2]) <= dist2(P + 3 * (size_t)id[1], P + 3 * (size_t)id[3])) {
            add_tri(D, id[0], id[1], id[2]);
            add_tri(D, id[0], id[2], id[3]);
        } else {
            add_tri(D, id[0], id[1], id[3]);
            add_tri(D, id[1], id[2], id[3]);
        }
    }
}

static void edge_proc(dc_ctx *D, const cg_oct_cell q[4], int e) {
    const cg_octree *o = D->o;
    if (D->fail) return;
    if (!o->child[q[0].node] && !o->child[q[1].node] && !o->child[q[2].node] && !o->child[q[3].node]) {
        process_edge(D, q, e);
        return;
    }
    int u = (e + 1) % 3, v = (e + 2) % 3;
    for (unsigned h = 0; h < 2; h++) {
        cg_oct_cell r[4];
        for (unsigned k = 0; k < 4; k++) {
            unsigned su = k >> 1, sv = k & 1;
            r[k] = sub(o, &q[k], (h ? abit(e) : 0) | (su ? 0 : abit(u)) | (sv ? 0 : abit(v)));
        }
        edge_proc(D, r, e);
    }
}

/* The face between n0 (low side of axis a) and n1. */
static void face_proc(dc_ctx *D, const cg_oct_cell *n0, const cg_oct_cell *n1, int a) {
    const cg_octree *o = D->o;
    if (D->fail || (!o->child[n0->node] && !o->child[n1->node])) return;
    int b = (a + 1) % 3, c = (a + 2) % 3;
    for (unsigned k = 0; k < 4; k++) {
        unsigned m = ((k >> 1) ? abit(b) : 0) | ((k & 1) ? abit(c) : 0);
        cg_oct_cell s0 = sub(o, n0, m | abit(a)), s1 = sub(o, n1, m);
        face_proc(D, &s0, &s1, a);
    }
    const int inplane[2] = {b, c};
    for (int i = 0; i < 2; i++) {
        int e = inplane[i], f = inplane[1 - i], u = (e + 1) % 3;
        for (unsigned h = 0; h < 2; h++) {
            cg_oct_cell q[4];
            for (unsigned sa = 0; sa < 2; sa++)
                for (unsigned sf = 0; sf < 2; sf++) {
                    const cg_oct_cell *n = sa ? n1 : n0;
                    cg_oct_cell k = sub(o, n, (sa ? 0 : abit(a)) | (sf ? abit(f) : 0) | (h ? abit(e) : 0));
                    unsigned su = u == a ? sa : sf, sv = u == a ? sf : sa;
                    q[2 * su + sv] = k;
                }
            edge_proc(D, q, e);
        }
    }
}

static void cell_proc(dc_ctx *D, const cg_oct_cell *c) {
    const cg_octree *o = D->o;
    if (D->fail || !o->child[c->node]) return;
    cg_oct_cell k[8];
    for (unsigned ch = 0; ch < 8; ch++) k[ch] = sub(o, c, ch);
    for (unsigned ch = 0; ch < 8; ch++) cell_proc(D, &k[ch]);
    for (int a = 0; a < 3; a++)
        for (unsigned ch = 0; ch < 8; ch++)
            if (!(ch & abit(a))) face_proc(D, &k[ch], &k[ch | abit(a)], a);
    for (int e = 0; e < 3; e++) {
        int u = (e + 1) % 3, v = (e + 2) % 3;
        for (unsigned h = 0; h < 2; h++) {
            cg_oct_cell q[4];
            for (unsigned i = 0; i < 4; i++)
                q[i] = k[(h ? abit(e) : 0) | ((i >> 1) ? abit(u) : 0) | ((i & 1) ? abit(v) : 0)];
            edge_proc(D, q, e);
        }
    }
}

/* Gives lattice point i the value v in every leaf that has it as a corner
 * (so the leaves around it keep agreeing on its sign). */
static void set_lattice(const cg_octree *o, float *val, const uint32_t i[3], float v) {
    cg_oct_cell cell[8];
    unsigned corner[8], n = cg_oct_lattice_corners(o, i, cell, corner);
    for (unsigned q = 0; q < n; q++) val[8 * (size_t)cell[q].node + corner[q]] = v;
}

/* Leaves whose corner signs are not one simple sheet (an ambiguous face:
 * two sheets meeting at one dual edge, a non-manifold edge of the mesh;
 * two components: one vertex for two sheets) get an inside corner moved
 * just outside (to iso), in every leaf that shares the corner: the one
 * nearest iso among those that make the leaf one sheet, else the nearest.
 * Corners only ever move out, so the passes end (at most 64 are run); a
 * topology change below the resolution of the cell, as marching cubes'
 * face rule makes.  Returns the number of moves. */
static uint32_t disambiguate(const cg_octree *o, float *val, const cg_oct_cell *cells, uint32_t n) {
    uint32_t moves = 0;
    for (int pass = 0; pass < 64; pass++) {
        uint32_t before = moves;
        for (uint32_t k = 0; k < n; k++) {
            float *v = val + 8 * (size_t)cells[k].node;
            unsigned inside = 0;
            for (unsigned c = 0; c < 8; c++)
                if (v[c] < o->iso) inside |= 1u << c;
            if (cg_oct_simple_sheet(inside)) continue;
            int best = -1, good = 0;
            for (unsigned c = 0; c < 8; c++) {
                if (!(inside >> c & 1)) continue;
                int g = cg_oct_simple_sheet(inside & ~(1u << c));
                if (best < 0 || g > good || (g == good && fabsf(v[c] - o->iso) < fabsf(v[best] - o->iso)))
                    best = (int)c, good = g;
            }
            uint32_t s = 1u << (o->depth - cells[k].level), at[3];
            for (int a = 0; a < 3; a++) at[a] = cells[k].xyz[a] * s + (((unsigned)best & abit(a)) ? s : 0);
            set_lattice(o, val, at, o->iso);
            moves++;
        }
        if (moves == before) break;
    }
    return moves;
}

cg_result cg_octree_contour(const cg_octree *o, cg_mesh *out, cg_octree_contour_info *info, cg_error *err) {
    cg_mesh_free(out);
    cg_mesh_init(out);
    if (info) memset(info, 0, sizeof *info);
    if (!o->nnodes) return CG_OK;
    dc_ctx D;
    memset(&D, 0, sizeof D);
    D.o = o;
    D.vid = malloc((size_t)o->nnodes * sizeof *D.vid);
    D.val = malloc((size_t)o->nnodes * 8 * sizeof *D.val);
    cg_oct_cell *cells = NULL;
    uint32_t n = 0;
    if (!D.vid || !D.val || cg_octree_leaves(o, &cells, &n, err)) {
        free(D.vid), free(D.val);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory contouring an octree");
    }
    memset(D.vid, 0xff, (size_t)o->nnodes * sizeof *D.vid);
    memcpy(D.val, o->val, (size_t)o->nnodes * 8 * sizeof *D.val);
    uint32_t moved = disambiguate(o, D.val, cells, n);
    free(cells);
    cg_oct_cell root = {0, 0, {0, 0, 0}};
    cell_proc(&D, &root);
    free(D.vid), free(D.val);
    if (D.fail) {
        free(D.pos), free(D.tri);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory contouring an octree");
    }
    out->nv = D.nv, out->pos = D.pos;
    out->nf = D.nt, out->ncorners = 3 * D.nt, out->corners = D.tri;
    if (info)
        info->vertices = D.nv, info->triangles = D.nt, info->quads = D.quads, info->degenerate = D.degenerate,
        info->moved_corners = moved;
    return CG_OK;
}

cg_result cg_octree_write_cells(const cg_octree *o, FILE *f, int surface_only, cg_error *err) {
    cg_oct_cell *cells;
    uint32_t n;
    cg_result r = cg_octree_leaves(o, &cells, &n, err);
    if (r) return r;
    double h = o->nnodes ? cg_octree_cell(o) : 0;
    uint64_t base = 1;
    fprintf(f, "# cg-octree leaf cells: %u leaves\n", n);
    for (uint32_t i = 0; i < n; i++) {
        const float *v = o->val + 8 * (size_t)cells[i].node;
        if (surface_only) {
            int in = 0;
            for (int k = 0; k < 8; k++) in += v[k] < o->iso;
            if (in == 0 || in == 8) continue;
        }
        double s = h * (double)(1u << (o->depth - cells[i].level));
        for (unsigned k = 0; k < 8; k++)
            fprintf(f, "v %.9g %.9g %.9g\n", o->origin[0] + s * (cells[i].xyz[0] + ((k >> 2) & 1)),
                    o->origin[1] + s * (cells[i].xyz[1] + ((k >> 1) & 1)), o->origin[2] + s * (cells[i].xyz[2] + (k & 1)));
        for (unsigned k = 0; k < 8; k++)
            for (unsigned b = 1; b < 8; b <<= 1)
                if (!(k & b)) fprintf(f, "l %llu %llu\n", (unsigned long long)(base + k), (unsigned long long)(base + (k | b)));
        base += 8;
    }
    free(cells);
    if (ferror(f)) return cg_error_set(err, CG_ERR_IO, "write error");
    return CG_OK;
}
