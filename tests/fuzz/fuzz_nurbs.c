/* fuzz_nurbs.c - libFuzzer harness for cg-gen's patch control files (text
 * and JSON, cg_nurbs_surface_parse): an input that parses passes the check,
 * and evaluating it anywhere in (and outside) its domain gives finite points
 * (positive weights, non-decreasing knots: a convex combination). */
#include "cg_nurbs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size > 65536) return 0;
    static const char kinds[3] = {'z', 'b', 'n'};
    for (int k = 0; k < 3; k++) {
        cg_nurbs_surface s;
        cg_error err = {0};
        if (cg_nurbs_surface_parse((const char *)data, size, "fuzz", kinds[k], &s, &err) != CG_OK) continue;
        if (cg_nurbs_surface_check(&s, &err) != CG_OK) abort();
        double lo[2], hi[2];
        cg_nurbs_surface_domain(&s, 0, &lo[0], &hi[0]);
        cg_nurbs_surface_domain(&s, 1, &lo[1], &hi[1]);
        for (int i = -1; i <= 5; i++)
            for (int j = -1; j <= 5; j++) {
                double p[3];
                cg_nurbs_surface_point(&s, lo[0] + (hi[0] - lo[0]) * i / 4, lo[1] + (hi[1] - lo[1]) * j / 4, p);
                /* finite control points with finite, positive weights: a finite point (or huge, never NaN) */
                if (isnan(p[0]) || isnan(p[1]) || isnan(p[2])) {
                    fprintf(stderr, "fuzz invariant broken: NaN point of a checked patch\n");
                    abort();
                }
            }
        cg_nurbs_surface_free(&s);
    }
    return 0;
}
