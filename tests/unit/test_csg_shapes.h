/* test_csg_shapes.h - solids placed for the boolean tests (tests/unit
 * test_csg_cut.c without the exact kernel, tests/bridge test_csg.c with
 * it): boxes, UV spheres (test_sphere.h), turned and moved, rounded to
 * floats once, as a file would hold them. */
#ifndef CG_TEST_CSG_SHAPES_H
#define CG_TEST_CSG_SHAPES_H
#include <math.h>
#include <stdint.h>

#include <stdlib.h>

#include "cg_geom.h"
#include "cg_mesh.h"
#include "csg_internal.h"
#include "test_sphere.h"

/* The box [x0, x1] x [y0, y1] x [z0, z1], 12 outward triangles. */
static inline void make_box(cg_mesh *m, double x0, double y0, double z0, double x1, double y1, double z1) {
    static const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, 8, 0, 12, 36, 0, &err) != CG_OK) return;
    for (int i = 0; i < 8; i++) {
        m->pos[3 * i] = (float)(i & 1 ? x1 : x0);
        m->pos[3 * i + 1] = (float)(i & 2 ? y1 : y0);
        m->pos[3 * i + 2] = (float)(i & 4 ? z1 : z0);
    }
    for (int q = 0; q < 6; q++) {
        uint32_t *c = m->corners + 6 * q;
        c[0] = quads[q][0], c[1] = quads[q][1], c[2] = quads[q][2];
        c[3] = quads[q][0], c[4] = quads[q][2], c[5] = quads[q][3];
    }
}

/* Turn m by deg degrees about axis (through the origin), then move it by t
 * (Rodrigues' formula in doubles, one rounding to float). */
static inline void place(cg_mesh *m, const double axis[3], double deg, const double t[3]) {
    double l = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double k[3] = {axis[0] / l, axis[1] / l, axis[2] / l}, a = deg * M_PI / 180, c = cos(a), s = sin(a);
    for (uint32_t i = 0; i < m->nv; i++) {
        double p[3] = {m->pos[3 * i], m->pos[3 * i + 1], m->pos[3 * i + 2]};
        double d = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
        double x[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]};
        for (int j = 0; j < 3; j++) m->pos[3 * i + j] = (float)(p[j] * c + x[j] * s + k[j] * d * (1 - c) + t[j]);
    }
}

/* Pairs of faces of m that cross, exactly (csg_find_pairs on m's positions
 * welded where equal, on a lattice of 2^26 per unit: float positions of
 * magnitude below 2^12 are kept exactly); UINT64_MAX when out of memory. */
static inline uint64_t t_crossings(const cg_mesh *m) {
    if (!m->nf) return 0;
    uint32_t *remap = malloc(m->nv * sizeof *remap), *T = malloc(3 * (size_t)m->nf * sizeof *T), *pairs = NULL;
    int64_t *P = malloc(3 * (size_t)m->nv * sizeof *P);
    uint64_t np = UINT64_MAX;
    if (remap && T && P) {
        cg_weld_exact(m->pos, m->nv, remap);
        for (size_t k = 0; k < 3 * (size_t)m->nv; k++) P[k] = llrint(m->pos[k] * 1048576.0 * 64);
        for (size_t k = 0; k < 3 * (size_t)m->nf; k++) T[k] = remap[m->corners[k]];
        csg_soup s = {P, m->nv, T, m->nf};
        cg_error err = {0};
        if (csg_find_pairs(&s, NULL, 2, &pairs, &np, NULL, &err) != CG_OK) np = UINT64_MAX;
    }
    free(pairs), free(remap), free(P), free(T);
    return np;
}
#endif
