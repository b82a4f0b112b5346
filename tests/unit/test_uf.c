/* test_uf.c - cg_uf, the one union-find: smallest element is the root. */
#include "test.h"
#include "cg_uf.h"

#include <stdint.h>

static void test_min_root(void) {
    enum { N = 1000 };
    uint32_t p[N];
    cg_uf_init(p, N);
    for (uint32_t i = 0; i < N; i++) CHECK_EQ(cg_uf_find(p, i), i);
    /* classes by i mod 7, joined in a scrambled order: root = i mod 7 */
    for (uint32_t k = 0; k < N; k++) {
        uint32_t a = (k * 389u) % N, b = (k * 557u + 13u) % N;
        if (a % 7 == b % 7) CHECK_EQ(cg_uf_union(p, a, b), cg_uf_find(p, a));
    }
    for (uint32_t i = 0; i < N; i++)
        if (i + 7 < N) cg_uf_union(p, N - 1 - i, N - 8 - i);
    uint32_t ok = 1;
    for (uint32_t i = 0; i < N; i++) ok &= cg_uf_find(p, i) == i % 7;
    CHECK(ok);
    CHECK_EQ(cg_uf_union(p, 3, 3), 3);
    CHECK_EQ(cg_uf_union(p, 5, 4), 4);
    CHECK_EQ(cg_uf_find(p, 12), 4); /* 12 = 5 mod 7 */
    CHECK_EQ(cg_uf_find(p, 11), 4);
}

int main(void) {
    RUN(test_min_root);
    return TEST_RESULT();
}
