/* cg_alloc.c - the big-array allocator and its huge-page policy (see
 * cg_alloc_internal.h). */
#include "cg_alloc_internal.h"

#include <stdint.h>
#include <string.h>
#include <sys/mman.h>

void *cg_alloc_big(size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= CG_HUGE_MIN && bytes <= SIZE_MAX - CG_HUGE_PAGE) {
        void *p = NULL;
        size_t n = (bytes + CG_HUGE_PAGE - 1) & ~(CG_HUGE_PAGE - 1);
        if (posix_memalign(&p, CG_HUGE_PAGE, n) != 0) return NULL;
        madvise(p, n, MADV_HUGEPAGE); /* advice only: failure is harmless */
        return p;
    }
#endif
    return malloc(bytes ? bytes : 1);
}

void *cg_calloc_big(size_t n, size_t size) {
    if (size && n > SIZE_MAX / size) return NULL;
    void *p = cg_alloc_big(n * size);
    if (p) memset(p, 0, n * size);
    return p;
}

void cg_hint_huge(void *p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    uintptr_t a = ((uintptr_t)p + 4095) & ~(uintptr_t)4095, b = ((uintptr_t)p + bytes) & ~(uintptr_t)4095;
    if (p && bytes >= 2 * CG_HUGE_PAGE && b > a) madvise((void *)a, b - a, MADV_HUGEPAGE);
#else
    (void)p, (void)bytes;
#endif
}
