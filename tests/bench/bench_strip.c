/* bench_strip.c - cg_stripify / cg_optimize_vertex_cache against
 * meshoptimizer (libmeshoptimizer-dev): indices per triangle of strips with
 * restarts (size goal vs meshopt_stripify on the original order and after
 * meshopt_optimizeVertexCache), ACMR (cache goal vs
 * meshopt_optimizeVertexCache; both measured by meshopt_analyzeVertexCache,
 * FIFO 16), and time.  Prints ratios; exits 1 when a bar is missed.
 * Usage: bench_strip [-n REPEATS] MESH...  */
#include "cg_io.h"
#include "cg_strip.h"

#include <meshoptimizer.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static double acmr_of(const uint32_t *t, size_t ntri, uint32_t nv) {
    struct meshopt_VertexCacheStatistics st = meshopt_analyzeVertexCache(t, 3 * ntri, nv, 16, 0, 0);
    return st.acmr;
}

int main(int argc, char **argv) {
    int reps = 3, fails = 0, first = 1;
    if (argc > 2 && !strcmp(argv[1], "-n")) { reps = atoi(argv[2]); first = 3; }
    if (reps < 1) reps = 1;
    for (int a = first; a < argc; a++) {
        cg_mesh m;
        cg_error err = {0};
        if (cg_read_file(argv[a], NULL, &m, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return 2; }
        size_t ntri = 0;
        for (uint32_t f = 0; f < m.nf; f++) ntri += cg_mesh_face_size(&m, f) - 2;
        uint32_t *t = malloc(3 * ntri * sizeof *t), k = 0;
        for (uint32_t f = 0; f < m.nf; f++) {
            const uint32_t *c = cg_mesh_face(&m, f);
            for (uint32_t j = 1; j + 1 < cg_mesh_face_size(&m, f); j++) { t[k++] = c[0]; t[k++] = c[j]; t[k++] = c[j + 1]; }
        }
        /* drop triangles with a repeated index (strips cannot carry them) */
        size_t n3 = 0;
        for (size_t i = 0; i < ntri; i++)
            if (t[3 * i] != t[3 * i + 1] && t[3 * i + 1] != t[3 * i + 2] && t[3 * i] != t[3 * i + 2]) {
                memmove(t + n3, t + 3 * i, 12);
                n3 += 3;
            }
        ntri = n3 / 3;
        uint32_t nv = m.nv;
        size_t bound = meshopt_stripifyBound(3 * ntri);
        if (cg_stripify_bound(ntri) > bound) bound = cg_stripify_bound(ntri);
        uint32_t *opt = malloc(3 * ntri * sizeof *opt), *strip = malloc(bound * sizeof *strip);
        uint32_t *dec = malloc((3 * ntri + 3) * sizeof *dec);
        double t0, tm_vc = 1e9, tm_cg_vc = 1e9, tm_ms = 1e9, tm_cs = 1e9;
        /* meshoptimizer */
        for (int r = 0; r < reps; r++) {
            t0 = now(); meshopt_optimizeVertexCache(opt, t, 3 * ntri, nv); t0 = now() - t0;
            if (t0 < tm_vc) tm_vc = t0;
        }
        double acmr_in = acmr_of(t, ntri, nv), acmr_mo = acmr_of(opt, ntri, nv);
        size_t ms_orig = meshopt_stripify(strip, t, 3 * ntri, nv, ~0u);
        size_t ms_opt = 0;
        for (int r = 0; r < reps; r++) {
            t0 = now(); ms_opt = meshopt_stripify(strip, opt, 3 * ntri, nv, ~0u); t0 = now() - t0;
            if (t0 < tm_ms) tm_ms = t0;
        }
        /* cg */
        for (int r = 0; r < reps; r++) {
            t0 = now(); cg_optimize_vertex_cache(t, ntri, nv, 16, opt, &err); t0 = now() - t0;
            if (t0 < tm_cg_vc) tm_cg_vc = t0;
        }
        double acmr_cgvc = acmr_of(opt, ntri, nv);
        cg_strip_options so = {.goal = CG_STRIP_FOR_SIZE};
        size_t ns, nsz = 0;
        for (int r = 0; r < reps; r++) {
            t0 = now(); nsz = cg_stripify(t, ntri, nv, &so, strip, &ns, &err); t0 = now() - t0;
            if (t0 < tm_cs) tm_cs = t0;
        }
        size_t ns_size = ns, nd = cg_unstripify(strip, nsz, dec);
        double acmr_size = acmr_of(dec, nd, nv);
        so.goal = CG_STRIP_FOR_CACHE;
        size_t ncache = cg_stripify(t, ntri, nv, &so, strip, &ns, &err);
        size_t nd2 = cg_unstripify(strip, ncache, dec);
        double acmr_cache = acmr_of(dec, nd2, nv);
        double ipt_cg = (double)nsz / ntri, ipt_mo = (double)ms_opt / ntri, ipt_mo0 = (double)ms_orig / ntri;
        printf("%s: %zu triangles\n", argv[a], ntri);
        printf("  size : cg %.4f idx/tri (%zu strips, %.1f ms) | meshopt_stripify %.4f after its cache optimiser, "
               "%.4f on the original order (%.1f ms) | ratio cg/meshopt %.3f, %.3f\n",
               ipt_cg, ns_size, tm_cs * 1e3, ipt_mo, ipt_mo0, tm_ms * 1e3, ipt_cg / ipt_mo, ipt_cg / ipt_mo0);
        printf("  cache: ACMR input %.4f | cg --for-cache strips %.4f (%.4f idx/tri), cg optimiser list %.4f (%.1f ms) | "
               "meshopt_optimizeVertexCache %.4f (%.1f ms) | ratio %.3f; size-mode strips ACMR %.4f\n",
               acmr_in, acmr_cache, (double)ncache / ntri, acmr_cgvc, tm_cg_vc * 1e3, acmr_mo, tm_vc * 1e3,
               acmr_cache / acmr_mo, acmr_size);
        if (nd != ntri || nd2 != ntri) { printf("  FAIL: decoded %zu / %zu triangles of %zu\n", nd, nd2, ntri); fails++; }
        if (!(ipt_cg < ipt_mo0 && ipt_cg < ipt_mo)) { printf("  FAIL: size bar\n"); fails++; }
        if (!(acmr_cache <= acmr_mo * 1.0001)) { printf("  MISS: cache bar\n"); fails++; }
        free(t); free(opt); free(strip); free(dec);
        cg_mesh_free(&m);
    }
    return fails ? 1 : 0;
}
