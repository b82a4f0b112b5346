/* test_batch.c - the fork pool (success, failure, crash, order, worker
 * counts, no inputs), input lists and output names. */
#include "test.h"
#include "cg_batch.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static void nap_ms(int ms) {
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* The input names what the job does: "ok", "fail", "abort", "slow", "big". */
static int job(const char *input, size_t index, FILE *out, void *ctx) {
    (void)ctx;
    if (!strcmp(input, "abort")) {
        struct rlimit no_core = {0, 0};
        setrlimit(RLIMIT_CORE, &no_core);
        fprintf(out, "partial");
        fflush(out);
        abort();
    }
    if (!strcmp(input, "slow")) nap_ms(150);
    if (!strcmp(input, "big")) {
        for (int i = 0; i < 20000; i++) fputs("0123456789", out);
        return 0;
    }
    fprintf(out, "{\"index\":%zu,\"input\":\"%s\"}\n", index, input);
    return !strcmp(input, "fail") ? 3 : 0;
}

typedef struct seen {
    size_t order[16];
    size_t ndone[16];
    int calls;
} seen;

static void on_done(size_t index, const cg_batch_result *r, size_t ndone, void *ctx) {
    seen *s = ctx;
    (void)r;
    s->order[s->calls] = index;
    s->ndone[s->calls] = ndone;
    s->calls++;
}

static void test_mixed(void) {
    const char *in[] = {"slow", "ok", "fail", "abort", "big", "ok"};
    enum { N = sizeof in / sizeof in[0] };
    cg_batch_result r[N];
    seen s = {0};
    cg_batch_options o = {.workers = 2, .done = on_done, .done_ctx = &s};
    cg_error err = {0};
    REQUIRE(cg_batch_run(in, N, job, NULL, &o, r, &err) == CG_OK);
    /* results in input order */
    CHECK(r[0].exited && r[0].exit_code == 0 && !strcmp(r[0].output, "{\"index\":0,\"input\":\"slow\"}\n"));
    CHECK(r[1].exited && r[1].exit_code == 0 && !strcmp(r[1].output, "{\"index\":1,\"input\":\"ok\"}\n"));
    CHECK(r[2].exited && r[2].exit_code == 3 && strstr(r[2].output, "\"index\":2"));
    CHECK(!r[3].exited && r[3].signal == SIGABRT && !strcmp(r[3].output, "partial"));
    CHECK(r[4].exited && r[4].exit_code == 0);
    CHECK_EQ(r[4].output_len, 200000);
    CHECK_EQ(strlen(r[4].output), 200000);
    CHECK(r[5].exited && r[5].exit_code == 0 && strstr(r[5].output, "\"index\":5"));
    CHECK(r[0].seconds >= 0.14 && r[1].seconds >= 0 && r[1].seconds < r[0].seconds);
    /* the callback saw each job once, counting up, the slow one not first */
    CHECK_EQ(s.calls, N);
    int hit[N] = {0};
    for (int k = 0; k < s.calls; k++) {
        CHECK_EQ(s.ndone[k], k + 1);
        if (s.order[k] < N) hit[s.order[k]]++;
    }
    for (int i = 0; i < N; i++) CHECK_EQ(hit[i], 1);
    CHECK(s.order[0] != 0);
    cg_batch_results_free(r, N);
    CHECK(r[0].output == NULL);
}

/* One worker: jobs run one after the other, so they end in input order. */
static void test_one_worker(void) {
    const char *in[] = {"slow", "ok", "slow", "ok"};
    cg_batch_result r[4];
    seen s = {0};
    cg_batch_options o = {.workers = 1, .done = on_done, .done_ctx = &s};
    REQUIRE(cg_batch_run(in, 4, job, NULL, &o, r, NULL) == CG_OK);
    CHECK_EQ(s.calls, 4);
    for (int k = 0; k < 4; k++) CHECK_EQ(s.order[k], k);
    cg_batch_results_free(r, 4);
}

/* More workers than files, and the default worker count. */
static void test_many_workers(void) {
    const char *in[] = {"ok", "fail", "ok"};
    cg_batch_result r[3];
    cg_batch_options o = {.workers = 8};
    REQUIRE(cg_batch_run(in, 3, job, NULL, &o, r, NULL) == CG_OK);
    for (int i = 0; i < 3; i++) CHECK(r[i].exited && r[i].exit_code == (i == 1 ? 3 : 0));
    cg_batch_results_free(r, 3);
    REQUIRE(cg_batch_run(in, 3, job, NULL, NULL, r, NULL) == CG_OK);
    for (int i = 0; i < 3; i++) CHECK(r[i].exited && strstr(r[i].output, in[i]));
    cg_batch_results_free(r, 3);
    int w = cg_batch_default_workers();
    CHECK(w >= 1 && w <= 64);
}

static void test_no_files(void) {
    seen s = {0};
    cg_batch_options o = {.done = on_done, .done_ctx = &s};
    cg_batch_result r[1];
    CHECK(cg_batch_run(NULL, 0, job, NULL, &o, r, NULL) == CG_OK);
    CHECK_EQ(s.calls, 0);
}

static void touch(const char *path) {
    FILE *f = fopen(path, "w");
    if (f) fclose(f);
}

static void test_list(void) {
    char dir[] = "/tmp/cg_batch_testXXXXXX", p[256];
    REQUIRE(mkdtemp(dir) != NULL);
    const char *files[] = {"b.stl", "a.OBJ", "notes.txt", ".hidden.stl", "sub/z.ply", "sub/c.off"};
    snprintf(p, sizeof p, "%s/sub", dir);
    mkdir(p, 0777);
    for (int i = 0; i < 6; i++) { snprintf(p, sizeof p, "%s/%s", dir, files[i]); touch(p); }
    cg_batch_list l = {0};
    cg_error err = {0};
    REQUIRE(cg_batch_list_add(&l, "first.stl", &err) == CG_OK);
    REQUIRE(cg_batch_list_add(&l, dir, &err) == CG_OK);
    REQUIRE(l.n == 5);
    const char *want[] = {"a.OBJ", "b.stl", "sub/c.off", "sub/z.ply"};
    CHECK(!strcmp(l.paths[0], "first.stl"));
    for (int i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s/%s", dir, want[i]);
        CHECK(!strcmp(l.paths[i + 1], p));
    }
    cg_batch_list_free(&l);
    CHECK(l.n == 0 && l.paths == NULL);
    for (int i = 5; i >= 0; i--) { snprintf(p, sizeof p, "%s/%s", dir, files[i]); remove(p); }
    snprintf(p, sizeof p, "%s/sub", dir);
    rmdir(p);
    rmdir(dir);
}

static void test_names(void) {
    char e[16];
    CHECK(!strcmp(cg_batch_output_ext("in/a.STL", NULL, e, sizeof e), "STL"));
    CHECK(!strcmp(cg_batch_output_ext("in/a.stl", "ply", e, sizeof e), "ply"));
    CHECK(!strcmp(cg_batch_output_ext("in/a.txt", NULL, e, sizeof e), "ply"));
    CHECK(!strcmp(cg_batch_output_ext("in.stl/a", NULL, e, sizeof e), "ply"));
    char *taken[3] = {0};
    taken[0] = cg_batch_output_path("out/", "x/part.stl", "ply", taken, 0);
    taken[1] = cg_batch_output_path("out", "y/part.off", "ply", taken, 1);
    taken[2] = cg_batch_output_path("out", "z/part.obj", "ply", taken, 2);
    REQUIRE(taken[0] && taken[1] && taken[2]);
    CHECK(!strcmp(taken[0], "out/part.ply"));
    CHECK(!strcmp(taken[1], "out/part-1.ply"));
    CHECK(!strcmp(taken[2], "out/part-2.ply"));
    char *p = cg_batch_output_path("out", ".hidden", "stl", taken, 3);
    CHECK(p && !strcmp(p, "out/.hidden.stl"));
    free(p);
    for (int i = 0; i < 3; i++) free(taken[i]);
}

int main(void) {
    RUN(test_mixed);
    RUN(test_one_worker);
    RUN(test_many_workers);
    RUN(test_no_files);
    RUN(test_list);
    RUN(test_names);
    return TEST_RESULT();
}
