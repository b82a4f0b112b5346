/* cg_alloc_internal.h - allocation of big arrays (not public).
 *
 * On the virtual machines cg runs on, the first touch of a fresh 4 KiB page
 * costs a page fault of about 15-30 us, a whole 2 MiB transparent huge page
 * about 0.1-0.2 ms: 64 MiB of new arrays take half a second on small pages,
 * more than most algorithms spend on them (0.08 s with huge pages).  So
 * every array that may be large, in every subsystem (readers, half-edge
 * build, report, simplification, rasterizer), goes through cg_alloc_big,
 * and this is the library's one huge-page policy:
 *
 *   - a block of CG_HUGE_MIN (256 KiB) or more is rounded up to a whole
 *     number of CG_HUGE_PAGE (2 MiB) pages, aligned on one, and advised
 *     MADV_HUGEPAGE (advice only: the kernel may ignore it).  The rounded-up
 *     tail is never touched unless used, so it costs address space only;
 *     from 256 KiB one huge page is already cheaper than the small-page
 *     faults of the array it holds;
 *   - a smaller block is plain malloc;
 *   - cg_hint_huge gives the same advice to a block that already exists
 *     (after realloc, or from calloc), for the aligned huge pages inside it.
 *
 * The result is an ordinary malloc block (posix_memalign): free() and
 * realloc() work on it, and cg_free_big is free().  Off Linux every call
 * is plain malloc. */
#ifndef CG_ALLOC_INTERNAL_H
#define CG_ALLOC_INTERNAL_H
#include <stddef.h>
#include <stdlib.h>

#define CG_HUGE_PAGE ((size_t)2 << 20)
#define CG_HUGE_MIN ((size_t)256 << 10)

/* A block of bytes (at least 1), with the policy above; NULL when out of
 * memory.  Its contents are undefined (fresh pages are zero, reused heap
 * is not: do not rely on either). */
void *cg_alloc_big(size_t bytes);
/* cg_alloc_big of n * size bytes, zeroed; NULL when out of memory or when
 * n * size overflows. */
void *cg_calloc_big(size_t n, size_t size);
/* Frees a block of cg_alloc_big / cg_calloc_big (or NULL). */
static inline void cg_free_big(void *p) { free(p); }
/* The same advice for a block that already exists (e.g. after realloc):
 * the whole 4 KiB pages inside [p, p+bytes), when bytes >= 2 huge pages
 * (smaller unaligned blocks hold no whole aligned huge page worth it). */
void cg_hint_huge(void *p, size_t bytes);

#endif
