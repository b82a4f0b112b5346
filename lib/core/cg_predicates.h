/* cg_predicates.h - the exact 2-D orientation test, for coordinates that
 * are floats (widened to double): each product of two floats is exact in
 * double, so the determinant is a six-term sum whose sign an expansion
 * gives exactly (Shewchuk, "Adaptive precision floating-point arithmetic
 * and fast robust geometric predicates", DCG 18, 1997).  A floating filter
 * answers first; the expansion runs only near zero.  Header-only: the
 * callers' inner loops inline it. */
#ifndef CG_PREDICATES_H
#define CG_PREDICATES_H

#include <math.h>

/* Knuth's two-sum: x + y == a + b exactly, x = fl(a + b). */
static inline void cg_two_sum(double a, double b, double *x, double *y) {
    double s = a + b, bv = s - a, av = s - bv;
    *x = s;
    *y = (a - av) + (b - bv);
}

/* Sign of t[0] + ... + t[k-1], exactly (grow-expansion with zero
 * elimination; the components come out non-overlapping, increasing in
 * magnitude, so the last one carries the sign).  k <= 6. */
static inline int cg_exact_sum_sign(const double *t, int k) {
    double e[8];
    int m = 0;
    for (int i = 0; i < k; i++) {
        double q = t[i];
        int mm = 0;
        for (int j = 0; j < m; j++) {
            double s, r;
            cg_two_sum(q, e[j], &s, &r);
            if (r != 0) e[mm++] = r;
            q = s;
        }
        if (q != 0) e[mm++] = q;
        m = mm;
    }
    return m ? (e[m - 1] > 0 ? 1 : -1) : 0;
}

/* Twice the signed area of (a, b, c) when the double evaluation can be
 * trusted, else its exact sign (+-1, 0).  Coordinates must be floats. */
static inline double cg_orient2d_f(double ax, double ay, double bx, double by, double cx, double cy) {
    double l = (bx - ax) * (cy - ay), r = (by - ay) * (cx - ax), det = l - r;
    double bound = 3.3306690738754716e-16 * (fabs(l) + fabs(r)); /* (3 + 16 eps) eps: ccwerrboundA */
    if (det > bound || -det > bound) return det;
    double t[6] = {bx * cy, -(bx * ay), -(ax * cy), -(by * cx), by * ax, ay * cx};
    return cg_exact_sum_sign(t, 6);
}

#endif
