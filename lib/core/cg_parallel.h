/* cg_parallel.h - the one fork/join of the library (not public).
 *
 * Every multi-threaded loop in lib/ runs through here: a fixed number of
 * tasks, task 0 on the calling thread and each other task on a thread of
 * its own, all joined before the call returns.  There is no pool (as in
 * the hand-written fork/joins this replaced): the loops are few and long
 * (a pass over a whole mesh or image), callers only go parallel above a
 * size where a thread start is small beside the work, and the library
 * keeps no global state.
 *
 * A task whose thread cannot be started is run on the calling thread,
 * after task 0 and in task order, so the work done, and every output that
 * depends only on how it is split, is the same whether or not threads
 * could be had.  Callers that merge per-task results in task order stay
 * deterministic.
 *
 * Preconditions: fn must be safe to run concurrently for distinct task
 * indices (each task writes only its own part of the output, or uses its
 * own atomics); fn must not call cg_parallel_* recursively expecting more
 * threads (it works, but multiplies threads). */
#ifndef CG_PARALLEL_H
#define CG_PARALLEL_H
#include <stddef.h>
#include <stdint.h>

/* At most this many tasks get threads; more run on the calling thread. */
#define CG_PARALLEL_MAX 64

/* Run fn(ctx, t) for t = 0 .. ntasks-1: t = 0 on the calling thread, the
 * others on threads of their own; returns when all are done.  ntasks 0 or
 * 1 runs (at most) task 0 inline, with no thread. */
void cg_parallel_run(unsigned ntasks, void (*fn)(void *ctx, unsigned t), void *ctx);

/* Begin of part t of [0, n) split in k near-equal parts: floor(n * t / k),
 * in 64 bits (part t is [cg_parallel_split(n, t, k), cg_parallel_split(n,
 * t + 1, k))).  The split every range loop in the library uses, so loops
 * that share arrays between passes agree on which thread owns what.
 * Preconditions: k > 0, t <= k, n * k < 2^64. */
static inline size_t cg_parallel_split(size_t n, unsigned t, unsigned k) {
    return (size_t)((uint64_t)n * t / k);
}

/* Run fn(ctx, t, begin, end) over [0, n) split in nthreads parts by
 * cg_parallel_split, part t on task t of cg_parallel_run.  nthreads 0 is
 * taken as 1 (one call over the whole range on the calling thread). */
void cg_parallel_for(unsigned nthreads, size_t n, void (*fn)(void *ctx, unsigned t, size_t begin, size_t end),
                     void *ctx);

#endif
