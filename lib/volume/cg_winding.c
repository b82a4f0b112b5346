/* cg_winding.c - generalized winding numbers (see cg_winding.h). */
#include "cg_winding.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Traversal stack: a tree deeper than this is rebuilt by median splits. */
#define WIND_STACK 256

double cg_solid_angle(const double p[3], const double a[3], const double b[3], const double c[3]) {
    double A[3], B[3], C[3];
    for (int i = 0; i < 3; i++) A[i] = a[i] - p[i], B[i] = b[i] - p[i], C[i] = c[i] - p[i];
    double la = sqrt(A[0] * A[0] + A[1] * A[1] + A[2] * A[2]);
    double lb = sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
    double lc = sqrt(C[0] * C[0] + C[1] * C[1] + C[2] * C[2]);
    double det = A[0] * (B[1] * C[2] - B[2] * C[1]) - A[1] * (B[0] * C[2] - B[2] * C[0]) +
                 A[2] * (B[0] * C[1] - B[1] * C[0]);
    double ab = A[0] * B[0] + A[1] * B[1] + A[2] * B[2];
    double bc = B[0] * C[0] + B[1] * C[1] + B[2] * C[2];
    double ca = C[0] * A[0] + C[1] * A[1] + C[2] * A[2];
    double den = la * lb * lc + ab * lc + bc * la + ca * lb;
    return 2.0 * atan2(det, den);
}

/* Fills node i's dipole data from its subtree (post-order); returns the
 * subtree's triangle area. */
static double fit_node(cg_winding *w, uint32_t i) {
    const cg_bvh *b = &w->bvh;
    const cg_bvh_node *bn = &b->nodes[i];
    cg_winding_node *wn = &w->nodes[i];
    double area = 0, c[3] = {0, 0, 0};
    memset(wn, 0, sizeof *wn);
    if (bn->count) {
        for (uint32_t s = bn->first; s < bn->first + bn->count; s++) {
            const float *t = b->tri_pos + 9 * (size_t)s;
            double e1[3], e2[3], cr[3];
            for (int k = 0; k < 3; k++) e1[k] = t[3 + k] - t[k], e2[k] = t[6 + k] - t[k];
            cr[0] = e1[1] * e2[2] - e1[2] * e2[1];
            cr[1] = e1[2] * e2[0] - e1[0] * e2[2];
            cr[2] = e1[0] * e2[1] - e1[1] * e2[0];
            double ar = 0.5 * sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
            for (int k = 0; k < 3; k++) {
                wn->n[k] += 0.5 * cr[k];
                c[k] += ar * (t[k] + t[3 + k] + t[6 + k]) / 3.0;
            }
            area += ar;
        }
    } else {
        for (uint32_t ch = bn->first; ch < bn->first + 2; ch++) {
            double a = fit_node(w, ch);
            const cg_winding_node *cn = &w->nodes[ch];
            for (int k = 0; k < 3; k++) wn->n[k] += cn->n[k], c[k] += a * cn->c[k];
            area += a;
        }
    }
    /* the dipole expansion is best about the area-weighted centroid; any
     * centre is valid, since the radius below is measured from it */
    for (int k = 0; k < 3; k++) wn->c[k] = area > 0 ? c[k] / area : 0.5 * ((double)bn->min[k] + bn->max[k]);
    /* radius: the farthest box corner from the centre holds every triangle */
    double r2 = 0;
    for (int corner = 0; corner < 8; corner++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) {
            double x = (corner >> k) & 1 ? bn->max[k] : bn->min[k];
            d2 += (x - wn->c[k]) * (x - wn->c[k]);
        }
        if (d2 > r2) r2 = d2;
    }
    wn->r = sqrt(r2);
    return area;
}

cg_result cg_winding_build(cg_winding *w, const float *pos, uint32_t nv, const uint32_t *tris, uint32_t ntris,
                           double beta, cg_error *err) {
    memset(w, 0, sizeof *w);
    w->beta = beta > 0 ? beta : 3.0;
    cg_bvh_options bo = {0};
    bo.leaf_size = 8;
    /* median splits: a winding number needs a balanced tree, not the
     * tightest boxes, and they build several times faster than SAH */
    bo.median_split = 1;
    cg_result r = cg_bvh_build(&w->bvh, pos, nv, tris, ntris, &bo, err);
    if (r) return r;
    if (w->bvh.depth > WIND_STACK - 2) {
        /* a degenerate SAH tree: the median split bounds the depth by log n */
        cg_bvh_free(&w->bvh);
        bo.median_split = 1;
        if ((r = cg_bvh_build(&w->bvh, pos, nv, tris, ntris, &bo, err))) return r;
    }
    if (w->bvh.nnodes) {
        w->nodes = malloc((size_t)w->bvh.nnodes * sizeof *w->nodes);
        if (!w->nodes) {
            cg_bvh_free(&w->bvh);
            return cg_error_set(err, CG_ERR_NOMEM, "out of memory for the winding-number tree");
        }
        fit_node(w, 0);
    }
    return CG_OK;
}

void cg_winding_free(cg_winding *w) {
    cg_bvh_free(&w->bvh);
    free(w->nodes);
    memset(w, 0, sizeof *w);
}

static double leaf_exact(const cg_bvh *b, const cg_bvh_node *bn, const double p[3]) {
    double sum = 0;
    for (uint32_t s = bn->first; s < bn->first + bn->count; s++) {
        const float *t = b->tri_pos + 9 * (size_t)s;
        double a[3] = {t[0], t[1], t[2]}, bb[3] = {t[3], t[4], t[5]}, c[3] = {t[6], t[7], t[8]};
        sum += cg_solid_angle(p, a, bb, c);
    }
    return sum;
}

double cg_winding_number(const cg_winding *w, const double p[3]) {
    const cg_bvh *b = &w->bvh;
    if (!b->nnodes) return 0;
    uint32_t stack[WIND_STACK];
    int sp = 0;
    stack[sp++] = 0;
    double sum = 0, beta2 = w->beta * w->beta;
    while (sp) {
        uint32_t i = stack[--sp];
        const cg_winding_node *wn = &w->nodes[i];
        const cg_bvh_node *bn = &b->nodes[i];
        double d[3] = {wn->c[0] - p[0], wn->c[1] - p[1], wn->c[2] - p[2]};
        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (d2 > beta2 * wn->r * wn->r) {
            sum += (wn->n[0] * d[0] + wn->n[1] * d[1] + wn->n[2] * d[2]) / (d2 * sqrt(d2));
        } else if (bn->count) {
            sum += leaf_exact(b, bn, p);
        } else {
            /* depth-first: the stack holds at most one entry per level + 1 */
            stack[sp++] = bn->first;
            stack[sp++] = bn->first + 1;
        }
    }
    return sum / (4.0 * M_PI);
}

double cg_winding_number_exact(const cg_winding *w, const double p[3]) {
    const cg_bvh *b = &w->bvh;
    double sum = 0;
    for (uint32_t s = 0; s < b->nslots; s++) {
        const float *t = b->tri_pos + 9 * (size_t)s;
        double a[3] = {t[0], t[1], t[2]}, bb[3] = {t[3], t[4], t[5]}, c[3] = {t[6], t[7], t[8]};
        sum += cg_solid_angle(p, a, bb, c);
    }
    return sum / (4.0 * M_PI);
}
