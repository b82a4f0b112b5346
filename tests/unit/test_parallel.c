/* test_parallel.c - cg_parallel (the one fork/join) and cg_alloc_big (the
 * one big-array allocator). */
#include "test.h"
#include "cg_parallel.h"
#include "cg_alloc_internal.h"

#include <stdatomic.h>
#include <stdint.h>

typedef struct runs {
    atomic_uint count[CG_PARALLEL_MAX + 8];
} runs;

static void count_task(void *ctx, unsigned t) { atomic_fetch_add(&((runs *)ctx)->count[t], 1); }

static void test_run(void) {
    static runs r;
    for (unsigned n = 0; n <= CG_PARALLEL_MAX + 5; n += (n < 4 ? 1 : 23)) {
        for (unsigned t = 0; t < CG_PARALLEL_MAX + 8; t++) atomic_init(&r.count[t], 0);
        cg_parallel_run(n, count_task, &r);
        unsigned ok = 1;
        for (unsigned t = 0; t < CG_PARALLEL_MAX + 8; t++) ok &= atomic_load(&r.count[t]) == (t < n ? 1u : 0u);
        CHECK(ok); /* every task exactly once, those beyond CG_PARALLEL_MAX too */
    }
}

typedef struct cover {
    uint8_t *hit;
    size_t lo[8], hi[8];
} cover;

static void cover_range(void *ctx, unsigned t, size_t b, size_t e) {
    cover *c = ctx;
    c->lo[t] = b, c->hi[t] = e;
    for (size_t i = b; i < e; i++) c->hit[i]++;
}

static void test_for(void) {
    const size_t n = 100003;
    uint8_t *hit = calloc(n, 1);
    REQUIRE(hit);
    for (unsigned k = 0; k <= 8; k++) {
        memset(hit, 0, n);
        cover c = {hit, {0}, {0}};
        cg_parallel_for(k, n, cover_range, &c);
        size_t once = 0;
        for (size_t i = 0; i < n; i++) once += hit[i] == 1;
        CHECK_EQ(once, n);
        unsigned kk = k ? k : 1;
        for (unsigned t = 0; t < kk; t++) { /* the documented split: floor(n * t / k) */
            CHECK_EQ(c.lo[t], (size_t)((uint64_t)n * t / kk));
            CHECK_EQ(c.hi[t], (size_t)((uint64_t)n * (t + 1) / kk));
        }
    }
    CHECK_EQ(cg_parallel_split(10, 1, 2), 5);
    CHECK_EQ(cg_parallel_split(11, 1, 2), 5);
    CHECK_EQ(cg_parallel_split((size_t)UINT32_MAX, 3, 4), (size_t)((uint64_t)UINT32_MAX * 3 / 4));
    free(hit);
}

static void test_alloc(void) {
    size_t sizes[] = {0, 1, 4096, CG_HUGE_MIN - 1, CG_HUGE_MIN, CG_HUGE_PAGE + 1, 3 * CG_HUGE_PAGE};
    for (size_t i = 0; i < sizeof sizes / sizeof *sizes; i++) {
        uint8_t *p = cg_alloc_big(sizes[i]);
        REQUIRE(p);
        if (sizes[i] >= CG_HUGE_MIN) CHECK(((uintptr_t)p & (CG_HUGE_PAGE - 1)) == 0); /* the policy: aligned */
        memset(p, 0xab, sizes[i] ? sizes[i] : 1);
        p = realloc(p, sizes[i] + 100); /* an ordinary malloc block */
        REQUIRE(p);
        CHECK(p[0] == 0xab);
        cg_hint_huge(p, sizes[i] + 100);
        cg_free_big(p);
    }
    uint32_t *z = cg_calloc_big(CG_HUGE_MIN, sizeof *z);
    REQUIRE(z);
    CHECK(z[0] == 0 && z[CG_HUGE_MIN - 1] == 0);
    cg_free_big(z);
    CHECK(cg_calloc_big(SIZE_MAX / 2, 4) == NULL); /* n * size overflows */
}

int main(void) {
    RUN(test_run);
    RUN(test_for);
    RUN(test_alloc);
    return TEST_RESULT();
}
