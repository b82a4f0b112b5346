/* bench_subdiv.c - cg_subdivide against OpenMesh's LoopT / Sqrt3T /
 * CatmullClarkT (tests/oracle/openmesh/cg_openmesh_subdivide.h) and, for Loop and
 * Catmull-Clark, OpenSubdiv's Far uniform refinement with PrimvarRefiner
 * position interpolation (tests/bench/peers/cg_bench_osd.h), same mesh and levels, in
 * one run; prints best-of-n times (wall and CPU) and the ratios.
 * Exits 1 when cg is slower than OpenMesh or more than 2x OpenSubdiv (wall),
 * unless -k (report only: the ctest smoke run on a shared machine).
 * Usage: bench_subdiv [-k] [-n REPEATS] MESH SCHEME LEVELS ... */
#include "cg_io.h"
#include "cg_openmesh_subdivide.h"
#include "cg_subdiv.h"
#ifdef CG_HAVE_OSD
#include "cg_bench_osd.h"
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double clk(clockid_t id) {
    struct timespec t;
    clock_gettime(id, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
    int reps = 3, a = 1, report_only = 0;
    if (argc > a && !strcmp(argv[a], "-k")) { report_only = 1; a++; }
    if (argc > a + 1 && !strcmp(argv[a], "-n")) { reps = atoi(argv[a + 1]); a += 2; }
    if (reps < 1) reps = 1;
    int slower = 0;
    for (; a + 2 < argc; a += 3) {
        cg_mesh m, o;
        cg_error err = {0};
        if (cg_read_file(argv[a], NULL, &m, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
        free(m.uv); m.uv = NULL; free(m.nrm); m.nrm = NULL; free(m.col); m.col = NULL;
        int s = cg_subdiv_scheme_from_name(argv[a + 1]);
        if (s < 0) { fprintf(stderr, "bench_subdiv: unknown scheme '%s'\n", argv[a + 1]); return 2; }
        unsigned levels = (unsigned)atoi(argv[a + 2]);
        int om = s == CG_SUBDIV_LOOP ? CG_OM_LOOP : s == CG_SUBDIV_SQRT3 ? CG_OM_SQRT3 : CG_OM_CATMULL_CLARK;
        double best_cg = 1e9, cpu_cg = 1e9, best_om = 1e9, best_osd = 1e9, cpu_osd = 1e9;
        uint32_t cg_nv = 0, cg_nf = 0;
        unsigned long long osd_nv = 0, osd_nf = 0;
        for (int r = 0; r < reps; r++) {
            cg_subdiv_options so = {.scheme = (cg_subdiv_scheme)s, .levels = levels};
            double t0 = clk(CLOCK_MONOTONIC), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
            if (cg_subdivide(&m, &so, &o, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
            t0 = clk(CLOCK_MONOTONIC) - t0;
            c0 = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
            if (t0 < best_cg) best_cg = t0;
            if (c0 < cpu_cg) cpu_cg = c0;
            cg_nv = o.nv; cg_nf = o.nf;
            cg_mesh_free(&o);
            if (s == CG_SUBDIV_LOOP || s == CG_SUBDIV_SQRT3 || s == CG_SUBDIV_CATMULL_CLARK) {
                double secs;
                if (cg_openmesh_subdivide(&m, om, levels, &o, &secs, NULL, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
                if (secs < best_om) best_om = secs;
                cg_mesh_free(&o);
            }
#ifdef CG_HAVE_OSD
            if (s == CG_SUBDIV_LOOP || s == CG_SUBDIV_CATMULL_CLARK) {
                cg_osd_stats st;
                if (cg_osd_refine(&m, s == CG_SUBDIV_LOOP ? CG_OSD_LOOP : CG_OSD_CATMULL_CLARK, levels, &st, &err) != CG_OK) {
                    fprintf(stderr, "%s\n", err.msg);
                    return 2;
                }
                if (st.wall < best_osd) best_osd = st.wall;
                if (st.cpu < cpu_osd) cpu_osd = st.cpu;
                osd_nv = st.nv; osd_nf = st.nf;
            }
#endif
        }
        printf("%s %s x%u: cg %.1f ms (cpu %.1f ms, %u v %u f)", argv[a], argv[a + 1], levels, best_cg * 1e3,
               cpu_cg * 1e3, cg_nv, cg_nf);
        if (best_om < 1e9) {
            printf(" | OpenMesh %.1f ms (subdivide() only), OpenMesh/cg %.2fx", best_om * 1e3, best_om / best_cg);
            slower += best_cg > best_om;
        }
        if (best_osd < 1e9) {
            printf(" | OpenSubdiv %.1f ms (cpu %.1f ms, %llu v %llu f), cg/OpenSubdiv wall %.2fx cpu %.2fx", best_osd * 1e3,
                   cpu_osd * 1e3, osd_nv, osd_nf, best_cg / best_osd, cpu_cg / cpu_osd);
            slower += best_cg > 2 * best_osd;
        }
        printf("\n");
        cg_mesh_free(&m);
    }
    return slower && !report_only ? 1 : 0;
}
