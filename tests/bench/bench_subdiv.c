/* bench_subdiv.c - cg_subdivide against OpenMesh's LoopT / Sqrt3T /
 * CatmullClarkT (bridge/cg_openmesh_subdivide.h), same mesh and levels, in
 * one run; prints times and the ratio.  (The OpenSubdiv peer,
 * bridge/bench_osd.cpp, is not written yet.)
 * Usage: bench_subdiv [-n REPEATS] MESH SCHEME LEVELS ... */
#include "cg_io.h"
#include "cg_openmesh_subdivide.h"
#include "cg_subdiv.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
    int reps = 3, a = 1;
    if (argc > 2 && !strcmp(argv[1], "-n")) { reps = atoi(argv[2]); a = 3; }
    int slower = 0;
    for (; a + 2 < argc; a += 3) {
        cg_mesh m, o;
        cg_error err = {0};
        if (cg_read_file(argv[a], NULL, &m, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
        free(m.uv); m.uv = NULL; free(m.nrm); m.nrm = NULL; free(m.col); m.col = NULL;
        int s = cg_subdiv_scheme_from_name(argv[a + 1]);
        unsigned levels = (unsigned)atoi(argv[a + 2]);
        int om = s == CG_SUBDIV_LOOP ? CG_OM_LOOP : s == CG_SUBDIV_SQRT3 ? CG_OM_SQRT3 : CG_OM_CATMULL_CLARK;
        double best_cg = 1e9, best_om = 1e9;
        for (int r = 0; r < reps; r++) {
            cg_subdiv_options so = {.scheme = (cg_subdiv_scheme)s, .levels = levels};
            double t0 = now();
            if (cg_subdivide(&m, &so, &o, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
            t0 = now() - t0;
            if (t0 < best_cg) best_cg = t0;
            cg_mesh_free(&o);
            double secs;
            if (cg_openmesh_subdivide(&m, om, levels, &o, &secs, NULL, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
            if (secs < best_om) best_om = secs;
            cg_mesh_free(&o);
        }
        printf("%s %s x%u: cg %.1f ms, OpenMesh %.1f ms (subdivide() only), OpenMesh/cg %.2fx\n", argv[a],
               argv[a + 1], levels, best_cg * 1e3, best_om * 1e3, best_om / best_cg);
        slower += best_cg > best_om;
        cg_mesh_free(&m);
    }
    return slower ? 1 : 0;
}
