/* test_geom_util.h - small helpers shared by the geometry unit tests
 * (test_bvh.c, test_distance.c): wall-clock and process-CPU timers. */
#ifndef CG_TEST_GEOM_UTIL_H
#define CG_TEST_GEOM_UTIL_H
#include <time.h>

/* Seconds on the monotonic clock. */
static inline double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Seconds of CPU time used by this process (all threads). */
static inline double cpu(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

#endif
