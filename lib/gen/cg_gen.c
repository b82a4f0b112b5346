/* cg_gen.c - the shapes of cg_gen.h: their parameters, grids, counts from
 * curvature, exact areas and volumes, and the refinement to the tolerance. */
#include "gen_internal.h"
#include "cg_geom.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const shape_names[CG_GEN_NSHAPES] = {
    "sphere", "icosphere", "ellipsoid", "torus",  "cylinder", "cone",  "capsule",      "klein",
    "mobius", "hyperboloid", "helicoid", "hypar", "revolve",  "patch", "nurbs-sphere", "helix", "nurbs-circle"};

const char *cg_gen_shape_name(cg_gen_shape s) { return (unsigned)s < CG_GEN_NSHAPES ? shape_names[s] : NULL; }
int cg_gen_shape_is_curve(cg_gen_shape s) { return s == CG_GEN_HELIX || s == CG_GEN_NURBS_CIRCLE; }

cg_gen_params cg_gen_defaults(cg_gen_shape s) {
    cg_gen_params p;
    memset(&p, 0, sizeof p);
    p.shape = s;
    p.radius = 1;
    p.radii[0] = p.radii[1] = p.radii[2] = 1;
    p.height = 2;
    p.turns = 2;
    p.pitch = 1;
    p.size = 1;
    p.tolerance = 1e-3;
    switch (s) {
    case CG_GEN_TORUS: p.major = 1, p.minor = 0.25; break;
    case CG_GEN_KLEIN: p.major = 3, p.minor = 1, p.tolerance = 3e-3; break;
    case CG_GEN_MOBIUS: p.major = 1, p.minor = 0.5; break;
    case CG_GEN_ELLIPSOID: p.radii[0] = 2, p.radii[1] = 1.5, p.radii[2] = 1; break;
    case CG_GEN_CAPSULE: p.height = 1, p.radius = 0.5; break;
    case CG_GEN_HELICOID: p.turns = 1; break;
    default: break;
    }
    return p;
}

uint32_t cg_gen_circle_segments(double r, double tol, double angle) {
    if (!(r > 0) || !(angle > 0)) return 1;
    double half = tol >= r ? M_PI / 2 : acos(1 - tol / r); /* half the angle of one chord */
    double n = ceil(angle / (2 * half) - 1e-12);
    if (n < 1) n = 1;
    if (n > (double)(1u << 24)) n = (double)(1u << 24);
    return (uint32_t)n;
}

/* ---- parameters ------------------------------------------------------------------- */

/* positive, and small enough that the float positions stay finite */
#define POS(name, x) do { \
        if (!((x) > 0) || !isfinite(x)) return cg_error_set(err, CG_ERR_INVALID, name " %g: must be > 0", (double)(x)); \
        if ((x) > 1e30) return cg_error_set(err, CG_ERR_INVALID, name " %g: must be at most 1e30", (double)(x)); \
    } while (0)

cg_result cg_gen_check(const cg_gen_params *p, cg_error *err) {
    if ((unsigned)p->shape >= CG_GEN_NSHAPES) return cg_error_set(err, CG_ERR_INVALID, "shape %d: unknown", (int)p->shape);
    if (!p->resolution) POS("tolerance", p->tolerance);
    if (p->resolution > (1u << 16))
        return cg_error_set(err, CG_ERR_INVALID, "resolution %u: must be 3..65536", p->resolution);
    if (p->resolution && p->resolution < 3)
        return cg_error_set(err, CG_ERR_INVALID, "resolution %u: must be 3..65536", p->resolution);
    switch (p->shape) {
    case CG_GEN_SPHERE: case CG_GEN_ICOSPHERE: case CG_GEN_NURBS_SPHERE: case CG_GEN_NURBS_CIRCLE:
        POS("radius", p->radius);
        break;
    case CG_GEN_ELLIPSOID:
        for (int k = 0; k < 3; k++)
            if (!(p->radii[k] > 0) || !isfinite(p->radii[k]))
                return cg_error_set(err, CG_ERR_INVALID, "radii %g,%g,%g: each must be > 0", p->radii[0], p->radii[1], p->radii[2]);
        break;
    case CG_GEN_TORUS:
        POS("major", p->major); POS("minor", p->minor);
        if (!(p->minor < p->major))
            return cg_error_set(err, CG_ERR_INVALID, "minor %g: must be less than major %g (a ring torus)", p->minor, p->major);
        break;
    case CG_GEN_CYLINDER: case CG_GEN_CONE:
        POS("radius", p->radius); POS("height", p->height);
        break;
    case CG_GEN_CAPSULE:
        POS("radius", p->radius);
        if (!(p->height >= 0) || !isfinite(p->height))
            return cg_error_set(err, CG_ERR_INVALID, "height %g: must be >= 0", p->height);
        break;
    case CG_GEN_KLEIN:
        POS("major", p->major); POS("minor", p->minor);
        if (!(p->major > 2 * p->minor))
            return cg_error_set(err, CG_ERR_INVALID, "major %g: must be more than twice minor %g (else the figure-8 tube crosses the axis)", p->major, p->minor);
        break;
    case CG_GEN_MOBIUS:
        POS("major", p->major); POS("width", p->minor);
        if (!(p->minor < 2 * p->major))
            return cg_error_set(err, CG_ERR_INVALID, "width %g: must be less than twice major %g", p->minor, p->major);
        break;
    case CG_GEN_HYPERBOLOID:
        if (!(p->radii[0] > 0 && p->radii[1] > 0) || !isfinite(p->radii[0]) || !isfinite(p->radii[1]))
            return cg_error_set(err, CG_ERR_INVALID, "radii %g,%g: both must be > 0", p->radii[0], p->radii[1]);
        POS("height", p->height);
        break;
    case CG_GEN_HELICOID:
        POS("radius", p->radius); POS("turns", p->turns); POS("pitch", p->pitch);
        break;
    case CG_GEN_HELIX:
        POS("radius", p->radius); POS("turns", p->turns);
        if (!isfinite(p->pitch)) return cg_error_set(err, CG_ERR_INVALID, "pitch %g: must be finite", p->pitch);
        break;
    case CG_GEN_HYPAR:
        if (!(p->radii[0] > 0 && p->radii[1] > 0) || !isfinite(p->radii[0]) || !isfinite(p->radii[1]))
            return cg_error_set(err, CG_ERR_INVALID, "radii %g,%g: both must be > 0", p->radii[0], p->radii[1]);
        POS("size", p->size);
        break;
    case CG_GEN_REVOLVE: {
        if (!p->profile || p->nprofile < 2)
            return cg_error_set(err, CG_ERR_INVALID, "profile: %u points, at least 2 (r,z pairs) needed", p->nprofile);
        int closed = p->profile[0] == p->profile[2 * (p->nprofile - 1)] &&
                     p->profile[1] == p->profile[2 * (p->nprofile - 1) + 1];
        for (uint32_t k = 0; k < p->nprofile; k++) {
            double r = p->profile[2 * k], z = p->profile[2 * k + 1];
            if (!isfinite(r) || !isfinite(z) || r < 0)
                return cg_error_set(err, CG_ERR_INVALID, "profile point %u (%g,%g): r must be >= 0 and both finite", k + 1, r, z);
            if (r == 0 && k > 0 && k + 1 < p->nprofile)
                return cg_error_set(err, CG_ERR_INVALID, "profile point %u (%g,%g): only the first and last points may lie on the axis", k + 1, r, z);
            if (k && r == p->profile[2 * k - 2] && z == p->profile[2 * k - 1])
                return cg_error_set(err, CG_ERR_INVALID, "profile point %u (%g,%g): repeats the point before it", k + 1, r, z);
        }
        if (closed && (p->nprofile < 4 || p->profile[0] == 0))
            return cg_error_set(err, CG_ERR_INVALID, "profile: a closed profile needs 3 points off the axis");
        if (p->profile[0] == 0 && p->profile[2 * (p->nprofile - 1)] == 0 && p->nprofile == 2)
            return cg_error_set(err, CG_ERR_INVALID, "profile: both points on the axis make no surface");
        break;
    }
    case CG_GEN_PATCH:
        if (!p->patch) return cg_error_set(err, CG_ERR_INVALID, "patch: none given");
        return cg_nurbs_surface_check(p->patch, err);
    default: break;
    }
    return CG_OK;
}

/* ---- surfaces of revolution: a profile of lines and arcs ------------------------- */

typedef struct piece {
    int arc;
    double a[2], b[2];         /* line: from a to b, (r, z) */
    double c[2], rho, t0, t1;  /* arc: centre, radius, angles */
} piece;

typedef struct rev {
    piece pc[8];
    const double *pts; /* a polyline profile instead (npts points) */
    uint32_t n;        /* pieces */
} rev;

static void piece_at(const rev *R, uint32_t k, double t, double rz[2]) {
    if (R->pts) {
        const double *a = R->pts + 2 * k, *b = a + 2;
        rz[0] = a[0] + (b[0] - a[0]) * t, rz[1] = a[1] + (b[1] - a[1]) * t;
        if (t == 1) rz[0] = b[0], rz[1] = b[1];
        return;
    }
    const piece *p = &R->pc[k];
    if (!p->arc) {
        rz[0] = p->a[0] + (p->b[0] - p->a[0]) * t, rz[1] = p->a[1] + (p->b[1] - p->a[1]) * t;
        if (t == 1) rz[0] = p->b[0], rz[1] = p->b[1];
        return;
    }
    double th = p->t0 + (p->t1 - p->t0) * t;
    rz[0] = p->c[0] + p->rho * cos(th), rz[1] = p->c[1] + p->rho * sin(th);
    if (fabs(rz[0]) < 1e-15 * p->rho) rz[0] = 0; /* the poles exactly on the axis */
    if (rz[0] < 0) rz[0] = 0;
}

static void rev_eval(const void *ctx, double u, double v, double out[3]) {
    const rev *R = ctx;
    double f = floor(u);
    uint32_t k = f < 0 ? 0 : (uint32_t)f;
    if (k >= R->n) k = R->n - 1;
    double rz[2];
    piece_at(R, k, u - k, rz);
    out[0] = rz[0] * cos(v), out[1] = rz[0] * sin(v), out[2] = rz[1];
}

static piece line(double r0, double z0, double r1, double z1) {
    piece p = {0, {r0, z0}, {r1, z1}, {0, 0}, 0, 0, 0};
    return p;
}
static piece arc(double cr, double cz, double rho, double t0, double t1) {
    piece p = {1, {0, 0}, {0, 0}, {cr, cz}, rho, t0, t1};
    return p;
}

/* Pappus: area 2 pi int r ds; and int r^2 dz, whose pi |sum| is the volume of a closed profile */
static void piece_integrals(const rev *R, uint32_t k, double *area, double *r2dz) {
    double a[2], b[2];
    if (R->pts || !R->pc[k].arc) {
        piece_at(R, k, 0, a), piece_at(R, k, 1, b);
        double len = hypot(b[0] - a[0], b[1] - a[1]);
        *area = M_PI * (a[0] + b[0]) * len;
        *r2dz = (b[1] - a[1]) * (a[0] * a[0] + a[0] * b[0] + b[0] * b[0]) / 3;
        return;
    }
    const piece *p = &R->pc[k];
    double cx = p->c[0], rho = p->rho, t0 = p->t0, t1 = p->t1;
    *area = 2 * M_PI * rho * fabs(cx * (t1 - t0) + rho * (sin(t1) - sin(t0)));
    /* int (cx + rho cos t)^2 rho cos t dt */
#define F(t) (cx * cx * sin(t) + 2 * cx * rho * ((t) / 2 + sin(2 * (t)) / 4) + rho * rho * (sin(t) - pow(sin(t), 3) / 3))
    *r2dz = rho * (F(t1) - F(t0));
#undef F
}

/* segments of piece k: lines 1, arcs from the curvature (t > 0) or the resolution */
static uint32_t piece_segments(const rev *R, uint32_t k, double t, uint32_t res) {
    if (R->pts || !R->pc[k].arc) return 1;
    const piece *p = &R->pc[k];
    double ang = fabs(p->t1 - p->t0);
    uint32_t n = t > 0 ? cg_gen_circle_segments(p->rho, t, ang) : (uint32_t)ceil(res * ang / (2 * M_PI) - 1e-9);
    uint32_t min = (uint32_t)ceil(ang / (2 * M_PI / 3) - 1e-9); /* a full circle at least 3, a half 2 */
    if (n < min) n = min;
    return n < 1 ? 1 : n;
}

static cg_result mesh_rev(const rev *R, double t, uint32_t res, cg_mesh *out, cg_gen_info *info, cg_error *err) {
    uint32_t nu = 0;
    for (uint32_t k = 0; k < R->n; k++) nu += piece_segments(R, k, t, res);
    double *us = malloc((nu + 1) * sizeof *us);
    if (!us) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    uint32_t m = 0;
    double rmax = 0, shoelace = 0, prev[2] = {0, 0}, first[2] = {0, 0}, A = 0, V = 0;
    for (uint32_t k = 0; k < R->n; k++) {
        uint32_t s = piece_segments(R, k, t, res);
        for (uint32_t i = 0; i < s; i++) us[m++] = k + (double)i / s;
        for (int i = 0; i <= 64; i++) {
            double rz[2];
            piece_at(R, k, i / 64.0, rz);
            if (rz[0] > rmax) rmax = rz[0];
            if (k == 0 && i == 0) first[0] = rz[0], first[1] = rz[1];
            else shoelace += prev[0] * rz[1] - rz[0] * prev[1];
            prev[0] = rz[0], prev[1] = rz[1];
        }
        double a, v;
        piece_integrals(R, k, &a, &v);
        A += a, V += v;
    }
    us[m] = R->n;
    shoelace += prev[0] * first[1] - first[0] * prev[1]; /* closed along the axis (or itself) */
    double last[2];
    piece_at(R, R->n - 1, 1, last);
    unsigned flags = GEN_V_PERIODIC;
    /* a closed profile (the torus's circle ends on its start up to rounding) */
    double scale = rmax + fabs(first[1]) + fabs(last[1]);
    int periodic = fabs(first[0] - last[0]) + fabs(first[1] - last[1]) <= 1e-12 * scale && first[0] > 0;
    if (periodic) flags |= GEN_U_PERIODIC;
    int poles = (first[0] == 0) + (last[0] == 0);
    if (first[0] == 0) flags |= GEN_POLE_U0;
    if (last[0] == 0) flags |= GEN_POLE_U1;
    if (shoelace > 0) flags |= GEN_FLIP; /* counter-clockwise in (r, z): S_u x S_v points in */
    uint32_t nv = t > 0 ? cg_gen_circle_segments(rmax, t, 2 * M_PI) : res;
    if (nv < 3) nv = 3;
    double *vs = malloc((nv + 1) * sizeof *vs);
    if (!vs) return free(us), cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    gen_uniform(vs, nv, 0, 2 * M_PI, 0);
    gen_grid g = {rev_eval, R, us, vs, nu, nv, flags, 0};
    cg_result r = gen_grid_mesh(&g, out, &info->chord_error, err);
    free(us), free(vs);
    info->segments[0] = nu, info->segments[1] = nv;
    info->closed = periodic || poles == 2;
    info->orientable = 1;
    info->euler = periodic ? 0 : poles;
    info->area = A;
    info->volume = info->closed ? M_PI * fabs(V) : NAN;
    info->exact_by = "formula";
    return r;
}

/* ---- the other grid surfaces ------------------------------------------------------ */

typedef struct sctx {
    double a, b, c, d; /* shape constants */
} sctx;

static void ellipsoid_eval(const void *x, double u, double v, double o[3]) {
    const sctx *s = x;
    o[0] = s->a * sin(u) * cos(v), o[1] = s->b * sin(u) * sin(v), o[2] = s->c * cos(u);
    if (u == 0 || u == M_PI) o[0] = o[1] = 0;
}
static void klein_eval(const void *x, double u, double v, double o[3]) { /* the figure-8 immersion */
    const sctx *s = x;
    double c2 = cos(u / 2), s2 = sin(u / 2), w = s->a + s->b * (c2 * sin(v) - s2 * sin(2 * v));
    o[0] = w * cos(u), o[1] = w * sin(u), o[2] = s->b * (s2 * sin(v) + c2 * sin(2 * v));
}
static void mobius_eval(const void *x, double u, double v, double o[3]) {
    const sctx *s = x;
    double w = s->a + u * cos(v / 2);
    o[0] = w * cos(v), o[1] = w * sin(v), o[2] = u * sin(v / 2);
}
static void hyperboloid_eval(const void *x, double u, double v, double o[3]) { /* ruled: a circle plus lines */
    const sctx *s = x;
    o[0] = s->a * (cos(v) - u * sin(v)), o[1] = s->a * (sin(v) + u * cos(v)), o[2] = s->c * u;
}
static void helicoid_eval(const void *x, double u, double v, double o[3]) {
    const sctx *s = x;
    o[0] = u * cos(v), o[1] = u * sin(v), o[2] = s->c * v;
}
static void hypar_eval(const void *x, double u, double v, double o[3]) {
    const sctx *s = x;
    o[0] = u, o[1] = v, o[2] = u * u / (s->a * s->a) - v * v / (s->b * s->b);
}
static void patch_eval(const void *x, double u, double v, double o[3]) { cg_nurbs_surface_point(x, u, v, o); }

typedef struct surf {
    gen_eval_fn f;
    const void *ctx;
    double u0, u1, v0, v1, vshift;
    unsigned flags;
    int vflip_m1; /* GEN_U_TWIST with vflip = nv - 1 */
    uint32_t nu, nv;
} surf;

static cg_result mesh_surf(const surf *s, cg_mesh *out, cg_gen_info *info, cg_error *err) {
    double *us = malloc((s->nu + 1) * sizeof *us), *vs = malloc((s->nv + 1) * sizeof *vs);
    if (!us || !vs) return free(us), free(vs), cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    gen_uniform(us, s->nu, s->u0, s->u1, 0);
    gen_uniform(vs, s->nv, s->v0, s->v1, s->vshift);
    gen_grid g = {s->f, s->ctx, us, vs, s->nu, s->nv, s->flags, s->vflip_m1 ? s->nv - 1 : 0};
    cg_result r = gen_grid_mesh(&g, out, &info->chord_error, err);
    free(us), free(vs);
    info->segments[0] = s->nu, info->segments[1] = s->nv;
    return r;
}

static void quad(const surf *s, const double *ub, uint32_t nub, const double *vb, uint32_t nvb, double *A, double *V) {
    double u2[2] = {s->u0, s->u1}, v2[2] = {s->v0, s->v1};
    if (!ub) ub = u2, nub = 2;
    if (!vb) vb = v2, nvb = 2;
    gen_quadrature(s->f, s->ctx, ub, nub, vb, nvb, A, V);
}

/* counts along u and v: numeric from the midpoint deviation (t > 0), or res */
/* the longest of 9 iso-curves along direction dir, as a 256-chord polyline */
static double iso_length(const surf *s, int dir) {
    double best = 0;
    for (int l = 0; l <= 8; l++) {
        double len = 0, a[3], b[3];
        for (int k = 0; k <= 256; k++) {
            double x = dir ? s->u0 + (s->u1 - s->u0) * l / 8 : s->u0 + (s->u1 - s->u0) * k / 256;
            double y = dir ? s->v0 + (s->v1 - s->v0) * k / 256 : s->v0 + (s->v1 - s->v0) * l / 8;
            s->f(s->ctx, x, y, b);
            if (k) len += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
            memcpy(a, b, sizeof a);
        }
        best = len > best ? len : best;
    }
    return best;
}

/* Cells at most this many times longer than wide: where a surface twists
 * (the skew rulings of a hyperboloid, a helicoid) long thin cells give
 * triangles within the tolerance whose normals are not the surface's, and
 * their area does not converge (Schwarz's lantern). */
enum { GEN_MAX_ASPECT = 1 };

static void counts(surf *s, double t, uint32_t res, uint32_t minu, uint32_t minv) {
    if (t > 0) {
        s->nu = gen_numeric_segments(s->f, s->ctx, 0, s->u0, s->u1, s->v0, s->v1, t, minu);
        s->nv = gen_numeric_segments(s->f, s->ctx, 1, s->v0, s->v1, s->u0, s->u1, t, minv);
        double lu = iso_length(s, 0) / s->nu, lv = iso_length(s, 1) / s->nv; /* cell sides */
        if (lu > GEN_MAX_ASPECT * lv) s->nu = (uint32_t)ceil(s->nu * lu / (GEN_MAX_ASPECT * lv));
        if (lv > GEN_MAX_ASPECT * lu) s->nv = (uint32_t)ceil(s->nv * lv / (GEN_MAX_ASPECT * lu));
    } else {
        s->nu = res > minu ? res : minu, s->nv = res > minv ? res : minv;
    }
}

/* A patch: its closed sides found by position (1e-9 of its size), oriented outward when closed. */
static cg_result mesh_patch(const cg_nurbs_surface *P, double t, uint32_t res, int exact_sphere, double radius,
                            cg_mesh *out, cg_gen_info *info, cg_error *err) {
    surf s = {patch_eval, P, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    cg_nurbs_surface_domain(P, 0, &s.u0, &s.u1);
    cg_nurbs_surface_domain(P, 1, &s.v0, &s.v1);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < P->n[0] * P->n[1]; i++)
        for (int k = 0; k < 3; k++) {
            double x = P->ctrl[4 * i + k];
            lo[k] = x < lo[k] ? x : lo[k], hi[k] = x > hi[k] ? x : hi[k];
        }
    double eps = 1e-9 * hypot(hypot(hi[0] - lo[0], hi[1] - lo[1]), hi[2] - lo[2]);
    int pole0 = 1, pole1 = 1, perv = 1, peru = 1;
    double a[3], b[3], c0[3], c1[3];
    patch_eval(P, s.u0, s.v0, c0), patch_eval(P, s.u1, s.v0, c1);
    for (int l = 0; l <= 16; l++) {
        double u = s.u0 + (s.u1 - s.u0) * l / 16, v = s.v0 + (s.v1 - s.v0) * l / 16;
        patch_eval(P, s.u0, v, a), pole0 &= fabs(a[0] - c0[0]) + fabs(a[1] - c0[1]) + fabs(a[2] - c0[2]) <= eps;
        patch_eval(P, s.u1, v, a), pole1 &= fabs(a[0] - c1[0]) + fabs(a[1] - c1[1]) + fabs(a[2] - c1[2]) <= eps;
        patch_eval(P, u, s.v0, a), patch_eval(P, u, s.v1, b);
        perv &= fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) <= eps;
        patch_eval(P, s.u0, v, a), patch_eval(P, s.u1, v, b);
        peru &= fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) <= eps;
    }
    if (peru) pole0 = pole1 = 0;
    s.flags = (pole0 ? GEN_POLE_U0 : 0) | (pole1 ? GEN_POLE_U1 : 0) | (perv ? GEN_V_PERIODIC : 0) |
              (peru ? GEN_U_PERIODIC : 0);
    counts(&s, t, res, perv || peru ? 3 : 1, perv || peru ? 3 : 1);
    if (pole0 + pole1 == 2 && s.nu < 2) s.nu = 2;
    cg_result r = mesh_surf(&s, out, info, err);
    if (r) return r;
    info->closed = (peru || pole0 + pole1 == 2) && perv;
    info->orientable = 1;
    info->euler = perv && peru ? 0 : perv ? pole0 + pole1 : peru ? 0 : 1;
    /* knots as quadrature breakpoints */
    double *kb[2] = {NULL, NULL};
    uint32_t nk[2] = {0, 0};
    for (int d = 0; d < 2; d++) {
        uint32_t nn = P->n[d] + P->degree[d] + 1;
        kb[d] = malloc((nn + 2) * sizeof(double));
        if (!kb[d]) continue;
        double dlo = d ? s.v0 : s.u0, dhi = d ? s.v1 : s.u1;
        kb[d][nk[d]++] = dlo;
        for (uint32_t k = 0; k < nn && P->knots[d]; k++)
            if (P->knots[d][k] > kb[d][nk[d] - 1] && P->knots[d][k] < dhi) kb[d][nk[d]++] = P->knots[d][k];
        if (!P->knots[d])
            for (uint32_t k = 1; k + P->degree[d] < P->n[d]; k++) kb[d][nk[d]++] = (double)k / (P->n[d] - P->degree[d]);
        kb[d][nk[d]++] = dhi;
    }
    double A, V;
    quad(&s, kb[0], kb[0] ? nk[0] : 0, kb[1], kb[1] ? nk[1] : 0, &A, &V);
    free(kb[0]), free(kb[1]);
    if (info->closed && cg_mesh_signed_volume(out) < 0) { /* turn inside out */
        for (uint32_t f = 0; f < out->nf; f++) {
            uint32_t x = out->corners[3 * f + 1];
            out->corners[3 * f + 1] = out->corners[3 * f + 2], out->corners[3 * f + 2] = x;
        }
    }
    info->area = A, info->volume = info->closed ? fabs(V) : NAN;
    info->exact_by = "quadrature";
    if (exact_sphere) {
        info->area = 4 * M_PI * radius * radius, info->volume = 4.0 / 3 * M_PI * radius * radius * radius;
        info->exact_by = "formula";
    }
    return CG_OK;
}

/* One mesh with per-direction tolerance t (0: p->resolution). */
static cg_result build(const cg_gen_params *p, double t, cg_mesh *out, cg_gen_info *info, cg_error *err) {
    uint32_t res = p->resolution;
    rev R;
    memset(&R, 0, sizeof R);
    surf s;
    memset(&s, 0, sizeof s);
    sctx k = {0, 0, 0, 0};
    s.ctx = &k;
    double r = p->radius;
    switch (p->shape) {
    case CG_GEN_SPHERE:
        R.pc[0] = arc(0, 0, r, M_PI / 2, -M_PI / 2), R.n = 1;
        return mesh_rev(&R, t, res, out, info, err);
    case CG_GEN_TORUS:
        R.pc[0] = arc(p->major, 0, p->minor, 0, 2 * M_PI), R.n = 1;
        return mesh_rev(&R, t, res, out, info, err);
    case CG_GEN_CYLINDER: {
        double h = p->height / 2;
        R.pc[0] = line(0, h, r, h), R.pc[1] = line(r, h, r, -h), R.pc[2] = line(r, -h, 0, -h), R.n = 3;
        return mesh_rev(&R, t, res, out, info, err);
    }
    case CG_GEN_CONE: {
        double h = p->height / 2;
        R.pc[0] = line(0, h, r, -h), R.pc[1] = line(r, -h, 0, -h), R.n = 2;
        return mesh_rev(&R, t, res, out, info, err);
    }
    case CG_GEN_CAPSULE: {
        double h = p->height / 2;
        R.pc[0] = arc(0, h, r, M_PI / 2, 0), R.n = 1;
        if (h > 0) R.pc[R.n++] = line(r, h, r, -h);
        R.pc[R.n++] = arc(0, -h, r, 0, -M_PI / 2);
        return mesh_rev(&R, t, res, out, info, err);
    }
    case CG_GEN_REVOLVE:
        R.pts = p->profile, R.n = p->nprofile - 1;
        return mesh_rev(&R, t, res, out, info, err);
    case CG_GEN_ELLIPSOID: {
        k.a = p->radii[0], k.b = p->radii[1], k.c = p->radii[2];
        double big = fmax(k.a, fmax(k.b, k.c));
        s.f = ellipsoid_eval, s.u0 = 0, s.u1 = M_PI, s.v0 = 0, s.v1 = 2 * M_PI;
        s.flags = GEN_POLE_U0 | GEN_POLE_U1 | GEN_V_PERIODIC;
        /* uniform parameters on an ellipse of semi-axes p >= q deviate like a circle of radius p */
        s.nu = t > 0 ? cg_gen_circle_segments(big, t, M_PI) : (res + 1) / 2;
        s.nv = t > 0 ? cg_gen_circle_segments(big, t, 2 * M_PI) : res;
        if (s.nu < 2) s.nu = 2;
        if (s.nv < 3) s.nv = 3;
        cg_result e = mesh_surf(&s, out, info, err);
        quad(&s, NULL, 0, NULL, 0, &info->area, &info->volume);
        info->closed = 1, info->orientable = 1, info->euler = 2;
        info->volume = 4.0 / 3 * M_PI * k.a * k.b * k.c;
        info->exact_by = "quadrature (area), formula (volume)";
        return e;
    }
    case CG_GEN_KLEIN: {
        k.a = p->major, k.b = p->minor;
        s.f = klein_eval, s.u0 = 0, s.u1 = 2 * M_PI, s.v0 = 0, s.v1 = 2 * M_PI, s.vshift = 0.5;
        /* (2pi, v) is (0, -v): the twist; no sample on v = 0 or pi, where the tube crosses itself */
        s.flags = GEN_U_TWIST | GEN_V_PERIODIC, s.vflip_m1 = 1;
        counts(&s, t, res, 3, 4);
        cg_result e = mesh_surf(&s, out, info, err);
        double V;
        quad(&s, NULL, 0, NULL, 0, &info->area, &V);
        info->closed = 1, info->orientable = 0, info->self_intersecting = 1, info->euler = 0;
        info->volume = NAN, info->exact_by = "quadrature";
        return e;
    }
    case CG_GEN_MOBIUS: {
        k.a = p->major;
        s.f = mobius_eval, s.u0 = -p->minor / 2, s.u1 = p->minor / 2, s.v0 = 0, s.v1 = 2 * M_PI;
        s.flags = GEN_V_TWIST;
        counts(&s, t, res, 1, 3);
        if (res) s.nu = res / 8 > 1 ? res / 8 : 1;
        cg_result e = mesh_surf(&s, out, info, err);
        double V;
        quad(&s, NULL, 0, NULL, 0, &info->area, &V);
        info->closed = 0, info->orientable = 0, info->euler = 0;
        info->volume = NAN, info->exact_by = "quadrature";
        return e;
    }
    case CG_GEN_HYPERBOLOID: {
        k.a = p->radii[0], k.c = p->radii[1];
        double tm = p->height / (2 * k.c);
        s.f = hyperboloid_eval, s.u0 = -tm, s.u1 = tm, s.v0 = 0, s.v1 = 2 * M_PI;
        s.flags = GEN_V_PERIODIC | GEN_FLIP; /* S_t x S_v points at the axis */
        counts(&s, t, res, 1, cg_gen_circle_segments(k.a * sqrt(1 + tm * tm), t, 2 * M_PI));
        cg_result e = mesh_surf(&s, out, info, err);
        double V;
        quad(&s, NULL, 0, NULL, 0, &info->area, &V);
        info->closed = 0, info->orientable = 1, info->euler = 0;
        info->volume = NAN, info->exact_by = "quadrature";
        return e;
    }
    case CG_GEN_HELICOID: {
        k.c = p->pitch / (2 * M_PI);
        s.f = helicoid_eval, s.u0 = -r, s.u1 = r, s.v0 = 0, s.v1 = 2 * M_PI * p->turns;
        counts(&s, t, res, 1, t > 0 ? cg_gen_circle_segments(r, t, s.v1) : 3);
        if (!(t > 0)) s.nv = (uint32_t)ceil(res * p->turns), s.nu = res / 4 > 1 ? res / 4 : 1;
        cg_result e = mesh_surf(&s, out, info, err);
        double V;
        quad(&s, NULL, 0, NULL, 0, &info->area, &V);
        /* exact: int |S_u x S_v| = turns 2pi [u sqrt(u^2+c^2) + c^2 asinh(u/c)] over [0, r] */
        double c = k.c;
        info->area = p->turns * 2 * M_PI * (r * sqrt(r * r + c * c) + c * c * asinh(r / c));
        info->closed = 0, info->orientable = 1, info->euler = 1;
        info->volume = NAN, info->exact_by = "formula";
        return e;
    }
    case CG_GEN_HYPAR: {
        k.a = p->radii[0], k.b = p->radii[1];
        s.f = hypar_eval, s.u0 = -p->size, s.u1 = p->size, s.v0 = -p->size, s.v1 = p->size;
        counts(&s, t, res, 1, 1);
        cg_result e = mesh_surf(&s, out, info, err);
        double V;
        quad(&s, NULL, 0, NULL, 0, &info->area, &V);
        info->closed = 0, info->orientable = 1, info->euler = 1;
        info->volume = NAN, info->exact_by = "quadrature";
        return e;
    }
    case CG_GEN_PATCH:
        return mesh_patch(p->patch, t, res, 0, 0, out, info, err);
    case CG_GEN_NURBS_SPHERE: {
        cg_nurbs_surface S;
        cg_result e = cg_nurbs_sphere(r, &S, err);
        if (e) return e;
        e = mesh_patch(&S, t, res, 1, r, out, info, err);
        cg_nurbs_surface_free(&S);
        return e;
    }
    case CG_GEN_ICOSPHERE: {
        uint32_t freq = res;
        if (t > 0) { /* triangles of about edge angle 1.107 / freq: their centre sinks r (1 - cos(angle / sqrt 3)) */
            double half = 2 * t >= r ? M_PI / 2 : acos(1 - 2 * t / r);
            freq = (uint32_t)ceil(1.1071487 / sqrt(3) / half);
        }
        if (freq < 1) freq = 1;
        if (freq > 4096)
            return cg_error_set(err, CG_ERR_INVALID, "tolerance %g: an icosphere of radius %g would need frequency %u, more than 4096", 2 * t, r, freq);
        for (;;) {
            cg_result e = gen_icosphere(r, freq, out, &info->chord_error, err);
            if (e || !(t > 0) || info->chord_error <= 2 * t || freq > 4096) break;
            freq++;
        }
        info->segments[0] = info->segments[1] = freq;
        info->closed = 1, info->orientable = 1, info->euler = 2;
        info->area = 4 * M_PI * r * r, info->volume = 4.0 / 3 * M_PI * r * r * r;
        info->exact_by = "formula";
        return CG_OK;
    }
    default: return cg_error_set(err, CG_ERR_INVALID, "shape %s: not a surface", cg_gen_shape_name(p->shape));
    }
}

cg_result cg_gen_surface(const cg_gen_params *p, cg_mesh *out, cg_gen_info *info, cg_error *err) {
    memset(info, 0, sizeof *info);
    cg_mesh_init(out);
    cg_result r = cg_gen_check(p, err);
    if (r) return r;
    if (cg_gen_shape_is_curve(p->shape))
        return cg_error_set(err, CG_ERR_INVALID, "shape %s: a curve (cg_gen_curve)", cg_gen_shape_name(p->shape));
    info->dimension = 2;
    double T = p->resolution ? 0 : p->tolerance, t = T / 2;
    for (int iter = 0;; iter++) {
        cg_mesh_free(out);
        memset(info, 0, sizeof *info);
        info->dimension = 2;
        r = build(p, t, out, info, err);
        if (r || !T || info->chord_error <= T) return r;
        if (iter == 12)
            return cg_error_set(err, CG_ERR_INVALID, "tolerance %g: not reached (%g after 12 refinements)", T, info->chord_error);
        t *= 0.95 * T / info->chord_error; /* the deviation goes with the square of the cell: with t */
    }
}

/* ---- polylines -------------------------------------------------------------------- */

cg_result cg_gen_curve(const cg_gen_params *p, cg_obj_lines *out, cg_gen_info *info, cg_error *err) {
    memset(info, 0, sizeof *info);
    memset(out, 0, sizeof *out);
    cg_result r = cg_gen_check(p, err);
    if (r) return r;
    if (!cg_gen_shape_is_curve(p->shape))
        return cg_error_set(err, CG_ERR_INVALID, "shape %s: a surface (cg_gen_surface)", cg_gen_shape_name(p->shape));
    info->dimension = 1;
    info->orientable = 1;
    info->volume = NAN;
    info->exact_by = "formula";
    double rad = p->radius, T = p->resolution ? 0 : p->tolerance;
    cg_nurbs_curve C;
    memset(&C, 0, sizeof C);
    uint32_t n; /* segments */
    int closed = p->shape == CG_GEN_NURBS_CIRCLE;
    double c = p->pitch / (2 * M_PI), tmax = 2 * M_PI * p->turns;
    if (closed) {
        if ((r = cg_nurbs_circle(rad, &C, err))) return r;
        /* per quarter: the rational parameter runs faster in the middle; measured */
        uint32_t q = 1;
        if (T > 0)
            for (int iter = 0; iter < 60; iter++) { /* the sagitta goes with 1 / q^2 */
                double worst = 0, a[3], b[3];
                for (uint32_t i = 0; i < q; i++) {
                    cg_nurbs_curve_point(&C, 0.25 * i / q, a), cg_nurbs_curve_point(&C, 0.25 * (i + 1) / q, b);
                    double m = rad - hypot(hypot((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), (a[2] + b[2]) / 2);
                    worst = m > worst ? m : worst;
                }
                if (worst <= T || q >= (1u << 22)) break;
                double grow = ceil(q * sqrt(worst / T) * 1.01);
                q = grow > q ? (grow > (1u << 22) ? 1u << 22 : (uint32_t)grow) : q + 1;
            }
        else
            q = (p->resolution + 3) / 4;
        n = 4 * q;
        info->area = 2 * M_PI * rad;
    } else {
        /* the helix turns like a circle of radius r in its parameter: r dt^2 / 8 per chord */
        n = T > 0 ? cg_gen_circle_segments(rad, T, tmax) : (uint32_t)ceil(p->resolution * p->turns);
        if (n < 1) n = 1;
        info->area = tmax * sqrt(rad * rad + c * c);
    }
    if (n > (1u << 26)) {
        cg_nurbs_curve_free(&C);
        return cg_error_set(err, CG_ERR_INVALID, "tolerance %g: %u segments is more than the limit of 2^26", T, n);
    }
    uint32_t nv = closed ? n : n + 1;
    out->pos = malloc(3 * (size_t)nv * sizeof *out->pos);
    out->pairs = malloc(2 * (size_t)n * sizeof *out->pairs);
    if (!out->pos || !out->pairs) {
        cg_nurbs_curve_free(&C), cg_obj_lines_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    double worst = 0, prev[3] = {0, 0, 0}, first[3] = {0, 0, 0};
    for (uint32_t i = 0; i <= n; i++) {
        double x[3], tm = 0;
        if (closed) {
            double s = (double)i / n;
            cg_nurbs_curve_point(&C, s, x);
            if (i) { /* the chord's middle sinks this far inside the circle */
                double mid = rad - hypot(hypot((prev[0] + x[0]) / 2, (prev[1] + x[1]) / 2), (prev[2] + x[2]) / 2);
                worst = mid > worst ? mid : worst;
            }
        } else {
            tm = tmax * i / n;
            x[0] = rad * cos(tm), x[1] = rad * sin(tm), x[2] = c * tm;
            if (i) { /* the chord's middle against the helix at the middle parameter */
                double h = tmax * ((double)i - 0.5) / n, m[3] = {rad * cos(h), rad * sin(h), c * h};
                double d = hypot(hypot(m[0] - (prev[0] + x[0]) / 2, m[1] - (prev[1] + x[1]) / 2), m[2] - (prev[2] + x[2]) / 2);
                worst = d > worst ? d : worst;
            }
        }
        if (i == 0) memcpy(first, x, sizeof first);
        memcpy(prev, x, sizeof prev);
        if (i < nv)
            for (int k = 0; k < 3; k++) out->pos[3 * (size_t)i + k] = (float)x[k];
    }
    for (uint32_t i = 0; i < n; i++) out->pairs[2 * i] = i, out->pairs[2 * i + 1] = closed && i + 1 == n ? 0 : i + 1;
    out->nv = nv, out->n = n;
    cg_nurbs_curve_free(&C);
    info->closed = closed;
    info->euler = closed ? 0 : 1;
    info->segments[0] = n;
    info->chord_error = worst;
    return CG_OK;
}
