/* bench_simplify - cg_simplify against meshoptimizer (meshopt_simplify,
 * meshopt_simplifySloppy) and OpenMesh's Decimater (quadric module), each
 * timed as a whole process would be: read PLY/OFF, simplify, write PLY.
 * Quality: symmetric Hausdorff and mean distance to the input (cg_distance,
 * fractions of the bbox diagonal), manifoldness (cg_report).  Prints
 * ratios; asserts nothing about speed.
 * With -n N each run is repeated N times and the fastest kept; -q skips
 * the quality measures (timing only).  With -x each run is a process of
 * its own (this program re-run with --one), timed from fork to exit: a
 * run in this process reuses the heap pages of the runs before it, which
 * a real command never can (fresh pages cost ~15 us per 4 KiB here).
 *   bench_simplify [-r RATIO]... [-s SAMPLES] [-n N] [-q] [-x] [-m METHOD,...] FILE... */
#include "cg_distance.h"
#include "cg_io.h"
#include "cg_report.h"
#include "cg_simplify.h"
#ifdef CG_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif
#ifdef CG_HAVE_OPENMESH
#include "cg_openmesh_decimate.h"
#endif

#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* CPU time of the process (user + sys, all threads): steadier than wall
 * time on a shared machine, but it charges a second thread in full. */
static double cpu_now(void) {
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

typedef struct row {
    const char *name;
    double seconds, cpu, hausdorff, mean;
    uint32_t faces;
    int manifold;
    long nm_edges;
} row;

static void measure(const cg_mesh *orig, const cg_mesh *m, uint32_t samples, row *r) {
    cg_distance_options o = {0};
    o.samples = samples;
    cg_distance_result d;
    cg_error err;
    r->faces = m->nf;
    r->hausdorff = r->mean = -1;
    if (cg_distance_meshes(orig, m, &o, &d, &err) == CG_OK) {
        r->hausdorff = d.hausdorff / d.diagonal;
        r->mean = d.mean / d.diagonal;
    }
    cg_report rep;
    cg_report_options ro = {0};
    if (cg_report_compute(m, &ro, &rep, &err) == CG_OK) {
        r->manifold = rep.manifold && rep.oriented;
        r->nm_edges = (long)rep.nonmanifold_edges;
        cg_report_free(&rep);
    }
}

static const char *tmp_out = "/tmp/bench_simplify_out.ply";

/* Whole process: read, simplify with 'how', write. */
static int run(const char *path, const char *how, double ratio, cg_mesh *res, double *secs, double *cpu) {
    cg_error err = {0};
    cg_mesh m;
    cg_mesh_init(res);
    double t0 = now(), c0 = cpu_now();
    if (cg_read_file(path, NULL, &m, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return -1; }
    uint32_t target = (uint32_t)(ratio * m.nf + 0.5);
    if (!strcmp(how, "cg") || !strcmp(how, "cg-sloppy")) {
        cg_simplify_options o = {0};
        o.target_faces = target;
        if (how[2]) o.flags = CG_SIMPLIFY_SLOPPY;
        if (cg_simplify(&m, res, &o, NULL, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return -1; }
    }
#ifdef CG_HAVE_MESHOPT
    else if (!strcmp(how, "meshopt") || !strcmp(how, "meshopt-sloppy")) {
        uint32_t *idx = malloc((size_t)m.ncorners * sizeof *idx);
        float e = 0;
        size_t n = how[7] ? meshopt_simplifySloppy(idx, m.corners, m.ncorners, m.pos, m.nv, 12, 3 * (size_t)target, 1e9f, &e)
                          : meshopt_simplify(idx, m.corners, m.ncorners, m.pos, m.nv, 12, 3 * (size_t)target, 1e9f, 0, &e);
        cg_mesh_move(res, &m);
        free(res->corners);
        res->corners = idx;
        res->nf = (uint32_t)(n / 3);
        res->ncorners = (uint32_t)n;
    }
#endif
#ifdef CG_HAVE_OPENMESH
    else if (!strcmp(how, "openmesh")) {
        if (cg_openmesh_decimate(&m, target, res, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return -1; }
    }
#endif
    else { cg_mesh_free(&m); return 1; }
    if (cg_write_file(res, tmp_out, NULL, NULL, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return -1; }
    *secs = now() - t0;
    *cpu = cpu_now() - c0;
    cg_mesh_free(&m);
    return 0;
}

/* -x: one run in a child process (this program with --one); wall time from
 * fork to exit, CPU time of the child.  The result is read back from tmp_out. */
static int run_child(const char *self, const char *path, const char *how, double ratio, cg_mesh *res, double *secs,
                     double *cpu) {
    char r[32];
    snprintf(r, sizeof r, "%.17g", ratio);
    cg_mesh_init(res);
    double t0 = now();
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        execl(self, self, "--one", how, r, path, (char *)NULL);
        _exit(127);
    }
    int status;
    struct rusage u;
    if (wait4(pid, &status, 0, &u) != pid) return -1;
    *secs = now() - t0;
    *cpu = u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return WIFEXITED(status) && WEXITSTATUS(status) == 1 ? 1 : -1;
    cg_error err;
    if (cg_read_file(tmp_out, NULL, res, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); return -1; }
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 5 && !strcmp(argv[1], "--one")) { /* the child of -x */
        cg_mesh res;
        double s, c;
        int r = run(argv[4], argv[2], atof(argv[3]), &res, &s, &c);
        cg_mesh_free(&res);
        return r < 0 ? 2 : r;
    }
    double ratios[8];
    int nr = 0;
    uint32_t samples = 1000000;
    int reps = 1, quality = 1, fresh = 0;
    const char *only = NULL; /* -m a,b: comma-separated methods to run */
    const char *files[16];
    int nfiles = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-r") && i + 1 < argc && nr < 8) ratios[nr++] = atof(argv[++i]);
        else if (!strcmp(argv[i], "-s") && i + 1 < argc) samples = (uint32_t)atol(argv[++i]);
        else if (!strcmp(argv[i], "-n") && i + 1 < argc) reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "-q")) quality = 0;
        else if (!strcmp(argv[i], "-x")) fresh = 1;
        else if (!strcmp(argv[i], "-m") && i + 1 < argc) only = argv[++i];
        else if (nfiles < 16) files[nfiles++] = argv[i];
    }
    if (!nr) { ratios[0] = 0.1; ratios[1] = 0.01; nr = 2; }
    if (!nfiles) {
        fprintf(stderr, "usage: bench_simplify [-r RATIO]... [-s SAMPLES] [-n N] [-q] [-x] [-m METHOD,...] FILE...\n");
        return 2;
    }
    const char *methods[] = {"cg", "meshopt", "openmesh", "cg-sloppy", "meshopt-sloppy"};
    for (int fi = 0; fi < nfiles; fi++) {
        cg_mesh orig;
        cg_error err;
        if (cg_read_file(files[fi], NULL, &orig, &err) != CG_OK) { fprintf(stderr, "%s\n", err.msg); continue; }
        for (int ri = 0; ri < nr; ri++) {
            printf("\n%s  (%u triangles)  target %.3g\n", files[fi], orig.nf, ratios[ri]);
            printf("%-15s %9s %9s %9s %11s %11s %9s %s\n", "method", "seconds", "cpu", "faces", "hausdorff", "mean",
                   "manifold", "nm-edges");
            row rows[5];
            int have[5] = {0};
            for (int k = 0; k < 5; k++) {
                if (only) {
                    size_t l = strlen(methods[k]);
                    const char *p = only;
                    int hit = 0;
                    for (; p && *p; p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL)
                        if (!strncmp(p, methods[k], l) && (p[l] == ',' || !p[l])) hit = 1;
                    if (!hit) continue;
                }
                cg_mesh res;
                double s = 1e30, cs = 1e30;
                int bad = 0;
                for (int rep = 0; rep < (reps > 0 ? reps : 1) && !bad; rep++) {
                    double s1 = 0, c1 = 0;
                    if (rep) cg_mesh_free(&res);
                    bad = (fresh ? run_child("/proc/self/exe", files[fi], methods[k], ratios[ri], &res, &s1, &c1)
                                 : run(files[fi], methods[k], ratios[ri], &res, &s1, &c1)) != 0;
                    if (s1 < s) s = s1;
                    if (c1 < cs) cs = c1;
                }
                if (bad) { cg_mesh_free(&res); continue; }
                rows[k].name = methods[k];
                rows[k].seconds = s;
                rows[k].cpu = cs;
                memset(&rows[k].hausdorff, 0, sizeof rows[k] - offsetof(row, hausdorff));
                rows[k].faces = res.nf;
                if (quality) measure(&orig, &res, samples, &rows[k]);
                have[k] = 1;
                printf("%-15s %9.3f %9.3f %9u %11.3g %11.3g %9s %ld\n", methods[k], s, cs, rows[k].faces,
                       rows[k].hausdorff, rows[k].mean, rows[k].manifold ? "yes" : "no", rows[k].nm_edges);
                cg_mesh_free(&res);
            }
            for (int k = 1; k < 5; k++) {
                int base = k >= 3 ? 3 : 0;
                if (!have[k] || !have[base] || k == 3) continue;
                printf("ratio %s/%s: time %.2f, cpu %.2f, hausdorff %.2f, mean %.2f\n", methods[k], methods[base],
                       rows[k].seconds / rows[base].seconds, rows[k].cpu / rows[base].cpu,
                       rows[k].hausdorff / rows[base].hausdorff,
                       rows[k].mean / rows[base].mean);
            }
        }
        cg_mesh_free(&orig);
    }
    remove(tmp_out);
    return 0;
}
