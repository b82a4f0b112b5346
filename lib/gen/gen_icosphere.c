/* gen_icosphere.c - the geodesic sphere: each face of the icosahedron cut
 * into freq^2 triangles (class I subdivision), the points pushed out to the
 * sphere.  A point on an edge is computed from the edge's two corners in
 * the order of their indices, so the two faces sharing it compute the same
 * bits and the exact weld (cg_weld_exact) joins them: closed by
 * construction, V = 10 freq^2 + 2. */
#include "gen_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double phi = 1.6180339887498948482;
static const int ico_faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                     {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                     {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};

cg_result gen_icosphere(double r, uint32_t freq, cg_mesh *out, double *chord, cg_error *err) {
    double V[12][3] = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
                       {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
    if (freq > 4096) return cg_error_set(err, CG_ERR_INVALID, "resolution %u: an icosphere takes at most 4096", freq);
    uint64_t per = (uint64_t)(freq + 1) * (freq + 2) / 2, nraw = 20 * per, ntri = 20 * (uint64_t)freq * freq;
    float *pos = malloc(3 * nraw * sizeof *pos);
    double *dp = malloc(3 * nraw * sizeof *dp);
    uint32_t *remap = malloc(nraw * sizeof *remap), *corners = malloc(3 * ntri * sizeof *corners);
    if (!pos || !dp || !remap || !corners) {
        free(pos), free(dp), free(remap), free(corners);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory (icosphere of frequency %u)", freq);
    }
    uint64_t t = 0;
    double worst = 0;
    for (int f = 0; f < 20; f++) {
        int id[3] = {ico_faces[f][0], ico_faces[f][1], ico_faces[f][2]};
        /* outward: (B - A) x (C - A) along A + B + C */
        const double *A = V[id[0]], *B = V[id[1]], *C = V[id[2]];
        double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]}, e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        if (n[0] * (A[0] + B[0] + C[0]) + n[1] * (A[1] + B[1] + C[1]) + n[2] * (A[2] + B[2] + C[2]) < 0) {
            int x = id[1];
            id[1] = id[2], id[2] = x;
        }
        uint64_t base = f * per;
#define IDX(a, b) (base + (uint64_t)(a) * (2 * freq + 3 - (a)) / 2 + (b))
        for (uint32_t a = 0; a <= freq; a++)
            for (uint32_t b = 0; a + b <= freq; b++) {
                uint32_t w[3] = {freq - a - b, a, b};
                /* sum in the order of the corners' indices: shared points get the same bits */
                int ord[3] = {0, 1, 2};
                for (int i = 0; i < 3; i++)
                    for (int j = i + 1; j < 3; j++)
                        if (id[ord[j]] < id[ord[i]]) { int x = ord[i]; ord[i] = ord[j], ord[j] = x; }
                double s[3] = {0, 0, 0};
                for (int q = 0; q < 3; q++)
                    if (w[ord[q]])
                        for (int k = 0; k < 3; k++) s[k] += (double)w[ord[q]] * V[id[ord[q]]][k];
                double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
                uint64_t i = IDX(a, b);
                for (int k = 0; k < 3; k++) dp[3 * i + k] = r * s[k] / len, pos[3 * i + k] = (float)dp[3 * i + k];
            }
        for (uint32_t a = 0; a < freq; a++)
            for (uint32_t b = 0; a + b < freq; b++) {
                uint64_t tri[2][3] = {{IDX(a, b), IDX(a + 1, b), IDX(a, b + 1)}, {IDX(a + 1, b), IDX(a + 1, b + 1), IDX(a, b + 1)}};
                for (int h = 0; h < (a + b + 1 < freq ? 2 : 1); h++) {
                    for (int q = 0; q < 3; q++) corners[3 * t + q] = (uint32_t)tri[h][q];
                    t++;
                    /* the flat triangle's deepest point: its plane's distance from the centre */
                    const double *P = dp + 3 * tri[h][0], *Q = dp + 3 * tri[h][1], *R = dp + 3 * tri[h][2];
                    double u[3] = {Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]}, v[3] = {R[0] - P[0], R[1] - P[1], R[2] - P[2]};
                    double m[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
                    double d = r - fabs(m[0] * P[0] + m[1] * P[1] + m[2] * P[2]) / sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
                    if (d > worst) worst = d;
                }
            }
#undef IDX
    }
    free(dp);
    cg_weld_exact(pos, (uint32_t)nraw, remap);
    /* compact: the representatives in order */
    uint32_t *newid = malloc(nraw * sizeof *newid), nv = 0;
    if (!newid) {
        free(pos), free(remap), free(corners);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    for (uint64_t i = 0; i < nraw; i++) newid[i] = remap[i] == i ? nv++ : UINT32_MAX;
    cg_mesh_init(out);
    cg_result res = cg_mesh_alloc(out, nv, 0, (uint32_t)t, (uint32_t)(3 * t), 0, err);
    if (!res) {
        for (uint64_t i = 0; i < nraw; i++)
            if (newid[i] != UINT32_MAX) memcpy(out->pos + 3 * (size_t)newid[i], pos + 3 * i, 3 * sizeof *pos);
        for (uint64_t c = 0; c < 3 * t; c++) out->corners[c] = newid[remap[corners[c]]];
    }
    free(pos), free(remap), free(corners), free(newid);
    *chord = worst;
    return res;
}
