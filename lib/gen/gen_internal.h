/* gen_internal.h - the parameter-grid mesher and quadrature under cg_gen. */
#ifndef CG_GEN_INTERNAL_H
#define CG_GEN_INTERNAL_H
#include "cg_gen.h"

typedef void (*gen_eval_fn)(const void *ctx, double u, double v, double p[3]);

enum {
    GEN_U_PERIODIC = 1,  /* row nu is row 0 */
    GEN_V_PERIODIC = 2,  /* column nv is column 0 */
    GEN_U_TWIST = 4,     /* row nu is row 0 with the columns reversed (j -> vflip - j mod nv) */
    GEN_V_TWIST = 8,     /* column nv is column 0 with the rows reversed (i -> nu - i) */
    GEN_POLE_U0 = 16,    /* row 0 is one point */
    GEN_POLE_U1 = 32,    /* row nu is one point */
    GEN_FLIP = 64        /* triangles turned (S_u x S_v points inward) */
};

/* A surface on the lattice us[0..nu] x vs[0..nv] of parameter values. */
typedef struct gen_grid {
    gen_eval_fn f;
    const void *ctx;
    const double *us, *vs;
    uint32_t nu, nv;
    unsigned flags;
    uint32_t vflip; /* GEN_U_TWIST: column j of row nu is column (vflip - j) mod nv of row 0 */
} gen_grid;

/* Mesh the grid (triangles, outward when the flags say so); *chord gets
 * the measured deviation (surface at edge midpoints and centroids in
 * parameter space against the flat points).  Limit: 2^28 triangles. */
cg_result gen_grid_mesh(const gen_grid *g, cg_mesh *out, double *chord, cg_error *err);

/* Segments along one direction of f over [lo, hi] such that the midpoint
 * deviation of every chord of 9 iso-curves (the other parameter at 9 values
 * of [olo, ohi]) is within tol; dir 0: along u, 1: along v.  At least min. */
uint32_t gen_numeric_segments(gen_eval_fn f, const void *ctx, int dir, double lo, double hi, double olo,
                              double ohi, double tol, uint32_t min);

/* Integrals over the parameter domain, composite 8-point Gauss-Legendre on
 * panels between the breakpoints ub[0..nub-1], vb[...] (each interval cut
 * into enough panels for 256 per direction): area = int |S_u x S_v| and
 * vol = int S . (S_u x S_v) / 3 (signed; meaningful for closed surfaces).
 * Derivatives by central differences. */
void gen_quadrature(gen_eval_fn f, const void *ctx, const double *ub, uint32_t nub, const double *vb, uint32_t nvb,
                    double *area, double *vol);

/* Uniform values lo + (hi - lo) (i + shift) / n for i = 0..n into a (n + 1 entries). */
void gen_uniform(double *a, uint32_t n, double lo, double hi, double shift);

cg_result gen_icosphere(double r, uint32_t freq, cg_mesh *out, double *chord, cg_error *err);

#endif
