/* cg_alloc_internal.h - allocation of big arrays (not public).
 *
 * On the virtual machines cg runs on, the first touch of a fresh 4 KiB page
 * costs a page fault of about 30 us: 64 MiB of new arrays take half a
 * second, more than most algorithms spend on them (0.08 s with transparent
 * huge pages).  So every array that may be large goes through
 * cg_alloc_big, which asks for huge pages on blocks of 4 MiB or more.
 * The result is an ordinary malloc block: free() and realloc() work. */
#ifndef CG_ALLOC_INTERNAL_H
#define CG_ALLOC_INTERNAL_H
#include <stddef.h>

void *cg_alloc_big(size_t bytes);
/* The same advice for a block that already exists (e.g. after realloc):
 * the whole 4 KiB pages inside [p, p+bytes), when bytes >= 4 MiB. */
void cg_hint_huge(void *p, size_t bytes);

#endif
