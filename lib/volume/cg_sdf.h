/* cg_sdf.h - signed distance functions: exact primitives, CSG and smooth
 * operations, transforms, external fields, and a small expression language.
 *
 * A cg_sdf is a tree of nodes held in one array (an arena owned by the
 * cg_sdf, no global state).  Build it with the cg_sdf_<shape> / cg_sdf_op /
 * transform calls below, or parse it from text (cg_sdf_parse); then
 * cg_sdf_finish compiles the tree under the root into a flat postfix
 * program that cg_sdf_eval / cg_sdf_eval_many interpret with fixed stacks:
 * no recursion and no allocation per evaluation.  This module depends on
 * core only (not on the volume store).
 *
 * CONVENTIONS.  Distances are doubles, negative inside.  Every primitive is
 * centred on the origin unless it takes points (capsule) or is a plane;
 * axes of revolution are z.
 *
 *   sphere(r)              radius r
 *   box(sx,sy,sz)          FULL sizes: box(1,1,1) is the unit cube [-0.5,0.5]^3
 *   roundbox(sx,sy,sz,r)   full (outer) sizes, edges rounded by r <= min(s)/2
 *   torus(R,r)             ring of radius R in the xy plane, tube radius r
 *   capsule(a,b,r)         segment a-b swept by a ball of radius r
 *   cylinder(r,h)          capped, axis z, z in [-h/2, h/2]
 *   cone(r,h)              capped, axis z, base disc of radius r at z = -h/2,
 *                          apex at z = +h/2
 *   plane(n,d)             half-space dot(n/|n|, p) <= d (d is the signed
 *                          offset along the unit normal); unbounded
 *   ellipsoid(a,b,c)       SEMI-axes a, b, c (ellipsoid(r,r,r) = sphere(r))
 *
 * Sphere, box, roundbox, torus (r <= R), capsule, cylinder, cone and plane
 * are exact Euclidean distances (closed forms after Quilez, "distance
 * functions", iquilezles.org/articles/distfunctions; the cone is the
 * distance in the (radius, z) half-plane to the base and slant segments of
 * its cross-section, signed by the triangle test).  The ellipsoid is
 * Quilez's k0 (k0 - 1) / k1 with k0 = |p/r|, k1 = |p/r^2|: its zero set is
 * the exact ellipsoid and its sign is exact, but its values are an
 * approximation, neither exact nor guaranteed 1-Lipschitz.
 *
 * OPERATIONS.  union min(a,b), intersection max(a,b), difference
 * max(a,-b), symmetric difference (xor: inside exactly one operand)
 * max(min(a,b), -max(a,b)), complement -a; smooth union / intersection /
 * difference with radius k > 0 by the quadratic polynomial smooth minimum
 * (Quilez, "smooth minimum", iquilezles.org/articles/smin):
 *   h = max(k - |a-b|, 0) / k,  smin(a,b) = min(a,b) - h*h*k/4,
 * so min(a,b) - k/4 <= smin <= min(a,b); smax(a,b) = -smin(-a,-b) and the
 * smooth difference is smax(a,-b).  offset(r, a) = a - r (r > 0 dilates,
 * r < 0 erodes); shell(t, a) = |a| - t (a shell of thickness 2t around the
 * surface).  Transforms wrap a subtree: translate, rotate (axis-angle, in
 * degrees, right-handed), uniform scale s > 0 (evaluated as s*f(p/s), so
 * distances scale too); directly nested transforms are composed into one.
 *
 * EXACTNESS (cg_sdf_exactness).  EXACT: the Euclidean signed distance to
 * the node's zero set.  BOUND: 1-Lipschitz with the right sign, hence
 * |f(p)| <= the distance from p to the zero set (safe for sphere tracing and
 * narrow-band culling) -- min, max, negation, the polynomial smooth min,
 * offsets and shells of 1-Lipschitz functions are 1-Lipschitz.  APPROX:
 * sign only (the ellipsoid, an unbound external, an external bound as such).
 * A node is EXACT only when it is an exact primitive or a transform /
 * complement of an EXACT node; a union of exact SDFs is exact outside and a
 * bound inside, so it is BOUND.
 *
 * BOUNDS.  Every node carries an axis-aligned box containing its interior
 * {f < 0}: exact for the primitives, the union / intersection of the
 * operands' boxes (the union for xor too), the first operand's box for
 * differences, grown by k/4 for a smooth union and by r / t for offsets
 * and shells (growth that is exact when the grown operand is a distance
 * outside its interior: exact primitives and their unions), the
 * transformed corners for transforms.
 * Planes, complements and unbound externals are unbounded (+-INFINITY in
 * the box), and so is anything a rotation makes of a box that is
 * unbounded on some axis.  An empty interior is lo = +INF, hi = -INF.
 *
 * EXTERNAL LEAVES.  A leaf may name an external field (a mesh "a.ply", a
 * volume "b.vdb"): the parser records the name, equal names share one
 * external; the caller binds a callback, its bounds and its exactness to
 * each (cg_sdf_bind) before evaluation.  cg_sdf_check reports an unbound
 * external (and an unfinished tree) up front; evaluating one gives NaN.
 *
 * THREADS.  After cg_sdf_finish and binding, cg_sdf_eval, cg_sdf_eval_many,
 * cg_sdf_bounds and the queries only read the cg_sdf: any number of threads
 * may call them at once, provided the external callbacks are themselves
 * safe to call concurrently.  Building, finishing and binding are not.
 */
#ifndef CG_SDF_H
#define CG_SDF_H

#include <stddef.h>
#include <stdint.h>

#include "cg_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Deepest value stack / nest of (uncomposed) transforms a program may need;
 * cg_sdf_finish refuses deeper trees (the parser refuses nesting deeper
 * than CG_SDF_MAX_NEST first, which keeps within it). */
#define CG_SDF_MAX_STACK 128
#define CG_SDF_MAX_NEST 40

typedef enum cg_sdf_kind {
    CG_SDF_SPHERE,
    CG_SDF_BOX,
    CG_SDF_ROUNDBOX,
    CG_SDF_TORUS,
    CG_SDF_CAPSULE,
    CG_SDF_CYLINDER,
    CG_SDF_CONE,
    CG_SDF_PLANE,
    CG_SDF_ELLIPSOID,
    CG_SDF_EXTERNAL,
    CG_SDF_UNION,
    CG_SDF_INTERSECTION,
    CG_SDF_DIFFERENCE,
    CG_SDF_SMOOTH_UNION,
    CG_SDF_SMOOTH_INTERSECTION,
    CG_SDF_SMOOTH_DIFFERENCE,
    CG_SDF_COMPLEMENT,
    CG_SDF_OFFSET,
    CG_SDF_SHELL,
    CG_SDF_TRANSFORM,
    CG_SDF_XOR /* appended last: the values above keep their numbers */
} cg_sdf_kind;

typedef enum cg_sdf_exactness {
    CG_SDF_EXACT = 0, /* Euclidean signed distance */
    CG_SDF_BOUND = 1, /* 1-Lipschitz, correct sign: |f| <= distance */
    CG_SDF_APPROX = 2 /* correct sign only */
} cg_sdf_exactness;

/* An external field: fn(user, p) is its signed distance at p (negative
 * inside); lo/hi box its interior (+-INFINITY allowed); exactness as above.
 * fn is called from every thread that evaluates the cg_sdf. */
typedef double (*cg_sdf_fn)(void *user, const double p[3]);
typedef struct cg_sdf_field {
    cg_sdf_fn fn;
    void *user;
    double lo[3], hi[3];
    cg_sdf_exactness exactness;
} cg_sdf_field;

/* One node.  prm by kind:
 *   SPHERE r | BOX hx hy hz (half sizes) | ROUNDBOX inner half sizes, r |
 *   TORUS R r | CAPSULE ax ay az bx by bz r | CYLINDER r h/2 | CONE r h/2 |
 *   PLANE unit n, d | ELLIPSOID a b c | smooth ops k | OFFSET r | SHELL t |
 *   TRANSFORM: local = M p + c (M row-major prm[0..8], c prm[9..11]),
 *   distance factor prm[12]; the forward map world = F local + g in
 *   prm[13..21], prm[22..24].
 * lo/hi/exactness are filled by cg_sdf_finish and cg_sdf_bind. */
typedef struct cg_sdf_node {
    cg_sdf_kind kind;
    int32_t a, b;  /* operands (node ids, smaller than this node's), -1 when absent */
    uint32_t ext;  /* CG_SDF_EXTERNAL: index into cg_sdf.ext */
    double prm[25];
    double lo[3], hi[3];
    cg_sdf_exactness exactness;
} cg_sdf_node;

typedef struct cg_sdf_extern {
    char *name;
    int bound;
    cg_sdf_field field;
} cg_sdf_extern;

struct cg_sdf_instr; /* the compiled program, private to cg_sdf.c */

/* A zeroed cg_sdf is an empty one (cg_sdf_init does that); cg_sdf_free
 * releases everything.  Read the fields, change them only through calls. */
typedef struct cg_sdf {
    cg_sdf_node *nodes;
    uint32_t nnodes, cap;
    cg_sdf_extern *ext;
    uint32_t next, extcap;
    int32_t root;       /* set by cg_sdf_finish; meaningless before */
    int finished;
    int ready;          /* finished and every external the program reads is bound */
    struct cg_sdf_instr *prog;
    uint32_t nprog;
    cg_error build;     /* the first builder failure (code CG_OK when none) */
} cg_sdf;

void cg_sdf_init(cg_sdf *s);
void cg_sdf_free(cg_sdf *s);

/* Builders: each returns the new node's id (>= 0), or -1 after recording
 * the first failure (out of memory, a parameter out of range, an operand
 * id that is not a node: e.g. the -1 of an earlier failure) in s->build,
 * which cg_sdf_finish reports.  Ranges: radii, sizes and k > 0; roundbox
 * r <= min(s)/2; capsule a may equal b (a sphere); plane n != 0;
 * scale s > 0; rotation axis != 0; every number finite.  Any builder
 * call after cg_sdf_finish makes the cg_sdf unfinished again. */
int32_t cg_sdf_sphere(cg_sdf *s, double r);
int32_t cg_sdf_box(cg_sdf *s, double sx, double sy, double sz);
int32_t cg_sdf_roundbox(cg_sdf *s, double sx, double sy, double sz, double r);
int32_t cg_sdf_torus(cg_sdf *s, double R, double r);
int32_t cg_sdf_capsule(cg_sdf *s, const double a[3], const double b[3], double r);
int32_t cg_sdf_cylinder(cg_sdf *s, double r, double h);
int32_t cg_sdf_cone(cg_sdf *s, double r, double h);
int32_t cg_sdf_plane(cg_sdf *s, const double n[3], double d);
int32_t cg_sdf_ellipsoid(cg_sdf *s, double a, double b, double c);
/* A leaf for the external field called name (copied); equal names share
 * one external. */
int32_t cg_sdf_external(cg_sdf *s, const char *name);
/* op is one of UNION .. SMOOTH_DIFFERENCE or XOR; k is used by the smooth
 * ones (XOR has no smooth form). */
int32_t cg_sdf_op(cg_sdf *s, cg_sdf_kind op, int32_t a, int32_t b, double k);
int32_t cg_sdf_complement(cg_sdf *s, int32_t a);
int32_t cg_sdf_offset(cg_sdf *s, double r, int32_t a);
int32_t cg_sdf_shell(cg_sdf *s, double t, int32_t a);
int32_t cg_sdf_translate(cg_sdf *s, const double t[3], int32_t a);
int32_t cg_sdf_scale(cg_sdf *s, double f, int32_t a);
int32_t cg_sdf_rotate(cg_sdf *s, const double axis[3], double degrees, int32_t a);

/* Compile the tree under root for evaluation and compute every node's
 * bounds and exactness.  Fails with the builder's first failure, with
 * CG_ERR_INVALID for a bad root or a tree deeper than CG_SDF_MAX_STACK,
 * CG_ERR_NOMEM.  May be called again (e.g. with another root). */
cg_result cg_sdf_finish(cg_sdf *s, int32_t root, cg_error *err);

/* Parse text (grammar below) into out (initialised here; free it with
 * cg_sdf_free also on failure) and finish it.  Errors are CG_ERR_PARSE
 * with one line "expression:LINE:COL: what" (1-based, COL in bytes), e.g.
 *   expression:1:13: unknown primitive 'sphre'    sphere(1) | sphre(2)
 *   expression:1:11: expected ')'                (sphere(1)
 *   expression:1:1: sphere takes 1 argument, got 2  sphere(1, 2)
 *   expression:1:8: radius must be positive      sphere(-1)
 * or CG_ERR_NOMEM.
 *
 * GRAMMAR (whitespace free between tokens; '#' comments to the end of line):
 *   expr    := term  { ('|' | '-') [ '~' number ] term | '^' term }
 *                                                          left associative
 *   term    := factor { '&' [ '~' number ] factor }        left associative
 *   factor  := '(' expr ')' | name '(' [ arg { ',' arg } ] ')' | file
 *   arg     := number | expr
 *   file    := "quoted name" | a bare word of [A-Za-z0-9_./\\:] containing
 *              a '.' or a '/' that is not a number (a.ply, ../x/b.vdb);
 *              names with '-', spaces or other characters must be quoted
 *   number  := C strtod syntax (sign, decimals, exponent; in the C locale's
 *              decimal point), finite; quoted names have no escapes and
 *              end at the line
 * So '&' binds tighter than '|', '-' and '^' (xor), which are equal:
 * a | b - c & d is (a | b) - (c & d), a | b ^ c & d is (a | b) ^ (c & d).
 * '|~k', '&~k', '-~k' are the smooth union, intersection and difference
 * with radius k; '^' has no smooth form ('^~' is refused).  Functions
 * (names are case sensitive; s = a shape argument, numbers otherwise):
 *   sphere(r) box(sx,sy,sz) roundbox(sx,sy,sz,r) torus(R,r)
 *   capsule(x0,y0,z0,x1,y1,z1,r) cylinder(r,h) cone(r,h) plane(nx,ny,nz,d)
 *   ellipsoid(a,b,c) union(s,s) intersection(s,s) difference(s,s) xor(s,s)
 *   smooth_union(s,s,k) smooth_intersection(s,s,k) smooth_difference(s,s,k)
 *   complement(s) offset(r,s) shell(t,s) translate(x,y,z,s) scale(f,s)
 *   rotate(ax,ay,az,degrees,s)
 * Nesting (parentheses and calls) deeper than CG_SDF_MAX_NEST is refused. */
cg_result cg_sdf_parse(const char *text, cg_sdf *out, cg_error *err);

/* Externals: count, name, index of a name (-1 when absent), binding.
 * cg_sdf_bind copies *f and refreshes bounds and exactness; f->fn NULL
 * unbinds. */
uint32_t cg_sdf_external_count(const cg_sdf *s);
const char *cg_sdf_external_name(const cg_sdf *s, uint32_t i);
int32_t cg_sdf_external_find(const cg_sdf *s, const char *name);
cg_result cg_sdf_bind(cg_sdf *s, uint32_t i, const cg_sdf_field *f, cg_error *err);

/* CG_OK when s is finished and every external it uses is bound; else
 * CG_ERR_INVALID naming the first problem ("external 'a.ply' is not bound"). */
cg_result cg_sdf_check(const cg_sdf *s, cg_error *err);

/* The signed distance at p.  NaN when s is not finished or an external is
 * unbound (cg_sdf_check first).  Thread-safe (see THREADS). */
double cg_sdf_eval(const cg_sdf *s, const double p[3]);
/* out[i] = cg_sdf_eval(s, pts + 3i) for i < n, evaluated in blocks so the
 * interpreter's dispatch is paid once per block.  out and pts must not
 * overlap.  Thread-safe. */
void cg_sdf_eval_many(const cg_sdf *s, const double *pts, size_t n, double *out);

/* Box of the root's interior {f < 0}: returns 1 when it is finite (possibly
 * empty: lo > hi), 0 when it is unbounded on some axis (those entries are
 * +-INFINITY: the caller must refuse or give explicit bounds) or s is not
 * finished. */
int cg_sdf_bounds(const cg_sdf *s, double lo[3], double hi[3]);
/* Exactness of node id (of the root when id < 0); APPROX for a bad id. */
cg_sdf_exactness cg_sdf_node_exactness(const cg_sdf *s, int32_t id);
/* 1 when the root is EXACT. */
int cg_sdf_is_exact(const cg_sdf *s);

#ifdef __cplusplus
}
#endif
#endif
