/* test.h - the smallest test harness that does the job: CHECK keeps going,
 * REQUIRE stops the test function, and TEST_MAIN prints a tally and
 * returns non-zero on any failure. */
#ifndef CG_TEST_H
#define CG_TEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int t_pass, t_fail;
#define CHECK(c) do { if (c) t_pass++; else { t_fail++; \
    fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #c); } } while (0)
#define REQUIRE(c) do { if (c) t_pass++; else { t_fail++; \
    fprintf(stderr, "%s:%d: REQUIRE failed: %s\n", __FILE__, __LINE__, #c); return; } } while (0)
#define CHECK_EQ(a, b) do { long long _a = (long long)(a), _b = (long long)(b); if (_a == _b) t_pass++; \
    else { t_fail++; fprintf(stderr, "%s:%d: %s == %lld, expected %s == %lld\n", __FILE__, __LINE__, \
    #a, _a, #b, _b); } } while (0)
#define CHECK_NEAR(a, b, tol) do { double _a = (a), _b = (b); if (fabs(_a - _b) <= (tol)) t_pass++; \
    else { t_fail++; fprintf(stderr, "%s:%d: %s == %.9g, expected %.9g (tol %g)\n", __FILE__, __LINE__, \
    #a, _a, _b, (double)(tol)); } } while (0)
#define RUN(fn) do { fprintf(stderr, "-- %s\n", #fn); fn(); } while (0)
#define TEST_RESULT() (printf("%d passed, %d failed\n", t_pass, t_fail), t_fail ? 1 : 0)

/* Path of a corpus file (../shared/data), or NULL when the corpus is absent. */
static inline const char *t_data(const char *rel) {
    static char buf[4][1024];
    static int k;
    const char *root = getenv("CG_DATA");
    if (!root) root = "../shared/data";
    char *b = buf[k++ & 3];
    snprintf(b, 1024, "%s/%s", root, rel);
    FILE *f = fopen(b, "rb");
    if (!f) return NULL;
    fclose(f);
    return b;
}
/* Path of a file in the repository's data/ directory. */
static inline const char *t_local(const char *rel) {
    static char buf[4][1024];
    static int k;
    const char *root = getenv("CG_LOCAL_DATA");
    if (!root) root = "data";
    char *b = buf[k++ & 3];
    snprintf(b, 1024, "%s/%s", root, rel);
    return b;
}
#endif
