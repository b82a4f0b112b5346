/* test.h - the smallest test harness that does the job: CHECK keeps going,
 * REQUIRE stops the test function, and TEST_RESULT prints a tally and gives
 * the exit status.
 *
 * Skips are not passes.  SKIP(why) records a skip and leaves the test
 * function; NEED_DATA(var, rel) does so when a corpus file is absent and
 * NEED_BRIDGE(name) when a bridge was not built -- but under
 * CG_REQUIRE_DATA=1 / CG_REQUIRE_BRIDGES=1 (set by CI) those two are
 * failures instead.  TEST_RESULT: 1 on any failure, and 1 when no check ran
 * and nothing was skipped (a test that proves nothing fails); 77 (ctest's
 * SKIP_RETURN_CODE) when nothing ran because everything was skipped; else 0.
 * REQUIRE_READ(path, m) reads a file and fails (with the reader's message)
 * when it does not read: a corpus file that stops reading is a regression,
 * never a silent skip. */
#ifndef CG_TEST_H
#define CG_TEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cg_io.h"

static int t_pass, t_fail, t_skip;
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

static inline int t_env_on(const char *name) {
    const char *v = getenv(name);
    return v && *v && strcmp(v, "0") != 0;
}
/* Record a skip (kind "data" / "bridge" / NULL for any other reason); under
 * CG_REQUIRE_DATA / CG_REQUIRE_BRIDGES a data / bridge skip is a failure.
 * Returns 0 so that loaders can `return t_skipped(...)`. */
static inline int t_skipped(const char *file, int line, const char *kind, const char *why) {
    int required = kind && ((!strcmp(kind, "data") && t_env_on("CG_REQUIRE_DATA")) ||
                            (!strcmp(kind, "bridge") && t_env_on("CG_REQUIRE_BRIDGES")));
    if (required) {
        t_fail++;
        fprintf(stderr, "%s:%d: FAIL (required %s missing): %s\n", file, line, kind, why);
    } else {
        t_skip++;
        fprintf(stderr, "%s:%d: SKIP: %s\n", file, line, why);
    }
    return 0;
}
#define SKIP(why) do { t_skipped(__FILE__, __LINE__, NULL, (why)); return; } while (0)
#define NOTE_SKIP_DATA(rel) t_skipped(__FILE__, __LINE__, "data", (rel))
#define SKIP_DATA(rel) do { t_skipped(__FILE__, __LINE__, "data", (rel)); return; } while (0)
#define NEED_BRIDGE(name, have) do { if (!(have)) { \
    t_skipped(__FILE__, __LINE__, "bridge", name " bridge not built"); return; } } while (0)

static inline int t_result(void) {
    printf("%d passed, %d failed, %d skipped\n", t_pass, t_fail, t_skip);
    if (t_fail) return 1;
    if (t_pass == 0 && t_skip) return 77;
    if (t_pass == 0) { fprintf(stderr, "no check ran: a test that proves nothing fails\n"); return 1; }
    return 0;
}
#define TEST_RESULT() t_result()

/* Path of a corpus file (../shared/data), or NULL when the corpus is absent. */
static inline const char *t_data(const char *rel) {
    static char buf[8][1024];
    static int k;
    const char *root = getenv("CG_DATA");
    if (!root) root = "../shared/data";
    char *b = buf[k++ & 7];
    snprintf(b, 1024, "%s/%s", root, rel);
    FILE *f = fopen(b, "rb");
    if (!f) return NULL;
    fclose(f);
    return b;
}
/* const char *var = the corpus file rel, or skip the test function. */
#define NEED_DATA(var, rel) const char *var = t_data(rel); \
    if (!var) { t_skipped(__FILE__, __LINE__, "data", (rel)); return; }
/* Loaders returning int: 0 after recording the skip. */
#define T_DATA_OR_SKIP(var, rel, fail_value) const char *var = t_data(rel); \
    if (!var) { t_skipped(__FILE__, __LINE__, "data", (rel)); return fail_value; }

/* Read a file into m (initialised here); a failed read is a failure. */
#define REQUIRE_READ(path, m) do { cg_error _re; memset(&_re, 0, sizeof _re); cg_mesh_init(m); \
    if (cg_read_file((path), NULL, (m), &_re) == CG_OK) t_pass++; else { t_fail++; \
    fprintf(stderr, "%s:%d: REQUIRE_READ failed: %s: %s\n", __FILE__, __LINE__, (path), _re.msg); \
    return; } } while (0)
/* The same for int-returning loaders: evaluates to 1 when read, 0 (failure recorded) when not. */
static inline int t_read_ok(const char *file, int line, const char *path, int ok, const char *msg) {
    if (ok) { t_pass++; return 1; }
    t_fail++;
    fprintf(stderr, "%s:%d: reading %s failed: %s\n", file, line, path, msg);
    return 0;
}

/* Load the corpus file rel into m (initialised here): 1 when read; 0 when
 * absent (a data skip recorded) or unreadable (a failure recorded). */
static inline int t_load_at(const char *file, int line, const char *rel, cg_mesh *m) {
    cg_mesh_init(m);
    const char *p = t_data(rel);
    if (!p) return t_skipped(file, line, "data", rel);
    cg_error err;
    memset(&err, 0, sizeof err);
    return t_read_ok(file, line, p, cg_read_file(p, NULL, m, &err) == CG_OK, err.msg);
}
#define T_LOAD(rel, m) t_load_at(__FILE__, __LINE__, (rel), (m))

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
