/* bench_contour.c - cg_volume_contour's speed: marching cubes (and dual
 * contouring) on the narrow band of a sphere of radius 200 voxels
 * (triangles per second, 1 and 2 threads; OpenVDB's volumeToMesh makes
 * 3.3-6.3 M triangles per CPU second) and on dense 256^3 fields (voxels
 * per second; VTK's Flying Edges 150-210 M voxels/s on 512^3).  Usage:
 * bench_contour [radius] [dense side] [OUT.cgv | x]; prints one line per
 * run, the best of 3 (OUT.cgv: writes the band and stops, for
 * tests/bench/peers/vdb_peer tomesh after a conversion to .vdb; x: stops
 * after the first run, for a profiler). */
#include "cg_contour.h"
#include "cg_volume_io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int sphere_band(cg_volume *v, int r, double band) {
    cg_volume_init(v, 1, (float)band, CG_VOL_LEVEL_SET);
    int n = r + (int)band + 1;
    for (int i = -n; i <= n; i++)
        for (int j = -n; j <= n; j++) {
            double rho2 = (double)i * i + (double)j * j, lo = r - band, hi = r + band;
            if (rho2 > hi * hi) continue;
            double k2lo = lo * lo - rho2, k2hi = hi * hi - rho2;
            int klo = k2lo > 0 ? (int)floor(sqrt(k2lo)) : 0, khi = (int)ceil(sqrt(k2hi));
            for (int k = klo; k <= khi; k++)
                for (int s = -1; s <= 1; s += 2) {
                    if (k == 0 && s > 0) continue;
                    double d = sqrt(rho2 + (double)k * k) - (r + 0.3);
                    if (fabs(d) < band && cg_volume_set(v, i, j, s * k, (float)d, 1) != CG_OK) return 0;
                }
        }
    cg_volume_signed_flood_fill(v);
    return 1;
}

static void run(const char *what, const cg_volume *v, cg_contour_method m, int threads, double voxels) {
    cg_contour_options o;
    memset(&o, 0, sizeof o);
    o.method = m;
    o.threads = threads;
    double best = 1e30;
    cg_contour_info info;
    for (int rep = 0; rep < 3; rep++) {
        cg_mesh out;
        cg_mesh_init(&out);
        cg_error err = {0};
        double t0 = now();
        if (cg_volume_contour(v, &o, &out, &info, &err) != CG_OK) {
            fprintf(stderr, "contour: %s\n", err.msg);
            exit(1);
        }
        double t = now() - t0;
        if (t < best) best = t;
        cg_mesh_free(&out);
    }
    printf("%-28s %s %d thread%s: %9u triangles %8.1f ms  %6.2f M tri/s  %7.1f M voxels/s  (%llu blocks)\n", what,
           m == CG_CONTOUR_MC ? "MC" : "DC", threads, threads > 1 ? "s" : " ", info.triangles, best * 1e3,
           info.triangles / best * 1e-6, voxels / best * 1e-6, (unsigned long long)info.blocks);
}

int main(int argc, char **argv) {
    int r = argc > 1 ? atoi(argv[1]) : 200, side = argc > 2 ? atoi(argv[2]) : 256;
    cg_volume v;
    double t0 = now();
    if (!sphere_band(&v, r, 3)) return 1;
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    printf("sphere r=%d band 3: %llu active voxels, %u leaves (built in %.2f s)\n", r,
           (unsigned long long)st.active_voxels, st.leaves, now() - t0);
    char what[64];
    snprintf(what, sizeof what, "sphere band r=%d", r);
    run(what, &v, CG_CONTOUR_MC, 1, (double)st.active_voxels);
    if (argc > 3 && strcmp(argv[3], "x")) { /* bench_contour R 0 OUT.cgv: the band for a peer (vdb_peer tomesh) */
        cg_error err = {0};
        if (cg_volume_write_file(&v, argv[3], NULL, NULL, &err) != CG_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
    }
    if (argc > 3) return 0; /* bench_contour R 0 x: the first run alone (for a profiler) */
    run(what, &v, CG_CONTOUR_MC, 2, (double)st.active_voxels);
    run(what, &v, CG_CONTOUR_DC, 2, (double)st.active_voxels);
    cg_volume_free(&v);

    for (int field = 0; field < 2 && side > 0; field++) {
        cg_dense d;
        d.lo[0] = d.lo[1] = d.lo[2] = 0;
        d.dims[0] = d.dims[1] = d.dims[2] = (uint32_t)side;
        size_t n = (size_t)side * side * side;
        d.v = malloc(n * sizeof(float));
        if (!d.v) return 1;
        double c = 0.5 * (side - 1);
        for (int i = 0; i < side; i++)
            for (int j = 0; j < side; j++)
                for (int k = 0; k < side; k++) {
                    double x = i - c, y = j - c, z = k - c, f;
                    if (field == 0) f = sqrt(x * x + y * y + z * z) - 0.4 * side;
                    else { /* a gyroid of period 32 voxels: surface everywhere */
                        double s = 2 * 3.14159265358979 / 32;
                        f = sin(s * i) * cos(s * j) + sin(s * j) * cos(s * k) + sin(s * k) * cos(s * i);
                    }
                    d.v[((size_t)i * side + j) * side + k] = (float)f;
                }
        cg_volume dv;
        cg_volume_init(&dv, 1, field == 0 ? 1e30f : 1.0f, CG_VOL_UNKNOWN);
        cg_error err = {0};
        if (cg_volume_from_dense(&dv, &d, -1, &err) != CG_OK) {
            fprintf(stderr, "from_dense: %s\n", err.msg);
            return 1;
        }
        free(d.v);
        snprintf(what, sizeof what, "dense %d^3 %s", side, field == 0 ? "sphere" : "gyroid");
        run(what, &dv, CG_CONTOUR_MC, 1, (double)n);
        run(what, &dv, CG_CONTOUR_MC, 2, (double)n);
        cg_volume_free(&dv);
    }
    return 0;
}
