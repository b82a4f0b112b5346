/* test_sphere.h - the UV sphere of the golden images, shared by the
 * rasterizer's tests and its llvmpipe reference (tests/ref). */
#ifndef CG_TEST_SPHERE_H
#define CG_TEST_SPHERE_H
#include "cg_mesh.h"
#include <math.h>
#include <stdint.h>

/* A closed UV sphere: shared seam and single pole vertices, CCW outside. */
static inline void make_sphere(cg_mesh *m, int nu, int nv, float r) {
    uint32_t nvert = (uint32_t)(nu * (nv - 1) + 2), nf = (uint32_t)(2 * nu * (nv - 2) + 2 * nu);
    cg_error err = {0};
    cg_mesh_init(m);
    if (cg_mesh_alloc(m, nvert, 0, nf, 3 * nf, 0, &err) != CG_OK) return;
    uint32_t k = 1;
    m->pos[0] = 0, m->pos[1] = r, m->pos[2] = 0;
    for (int j = 1; j < nv; j++) {
        double th = M_PI * j / nv;
        for (int i = 0; i < nu; i++, k++) {
            double ph = 2 * M_PI * i / nu;
            m->pos[3 * k] = (float)(r * sin(th) * cos(ph));
            m->pos[3 * k + 1] = (float)(r * cos(th));
            m->pos[3 * k + 2] = (float)(-r * sin(th) * sin(ph));
        }
    }
    m->pos[3 * k] = 0, m->pos[3 * k + 1] = -r, m->pos[3 * k + 2] = 0;
    uint32_t south = k, *c = m->corners;
#define RING(j, i) (1 + (uint32_t)((j) - 1) * nu + (uint32_t)(((i) % nu + nu) % nu))
    for (int i = 0; i < nu; i++) *c++ = 0, *c++ = RING(1, i), *c++ = RING(1, i + 1);
    for (int j = 1; j < nv - 1; j++)
        for (int i = 0; i < nu; i++) {
            uint32_t a = RING(j, i), b = RING(j + 1, i), d = RING(j + 1, i + 1), e = RING(j, i + 1);
            *c++ = a, *c++ = b, *c++ = d;
            *c++ = a, *c++ = d, *c++ = e;
        }
    for (int i = 0; i < nu; i++) *c++ = south, *c++ = RING(nv - 1, i + 1), *c++ = RING(nv - 1, i);
#undef RING
}
#endif
