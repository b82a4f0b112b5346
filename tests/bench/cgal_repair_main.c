/* cgal_repair - the CGAL 5.5 repair pipeline of the repair benchmark
 * (cg_cgal_repair_pipeline in tests/oracle/cgal/cg_cgal_repair_pipeline.h): read IN, repair, write OUT.
 *
 *   cgal_repair in.stl out.ply
 *
 * Prints one line on stdout, "cgal_repair IN repair_s=S total_s=T faces=N",
 * where S times the pipeline alone and T includes reading and writing.
 * Exit status: 0 repaired and written, 1 the pipeline failed (nothing
 * written), 2 usage, 3 unreadable input, 4 output not written. */
#include "cg_cgal_repair_pipeline.h"
#include "cg_io.h"

#include <stdio.h>
#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: cgal_repair IN OUT\n");
        return 2;
    }
    cg_mesh m;
    cg_error err = {0};
    double t0 = now();
    if (cg_read_file(argv[1], NULL, &m, &err) != CG_OK) {
        fprintf(stderr, "cgal_repair: %s\n", err.msg);
        return 3;
    }
    double t1 = now();
    if (cg_cgal_repair_pipeline(&m, &err) != CG_OK) {
        fprintf(stderr, "cgal_repair: %s: %s\n", argv[1], err.msg);
        cg_mesh_free(&m);
        return 1;
    }
    double t2 = now();
    if (cg_write_file(&m, argv[2], NULL, NULL, &err) != CG_OK) {
        fprintf(stderr, "cgal_repair: %s\n", err.msg);
        cg_mesh_free(&m);
        return 4;
    }
    printf("cgal_repair %s repair_s=%.6f total_s=%.6f faces=%u\n", argv[1], t2 - t1, now() - t0, m.nf);
    cg_mesh_free(&m);
    return 0;
}
