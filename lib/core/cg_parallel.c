/* cg_parallel.c - the one fork/join of the library (see cg_parallel.h). */
#include "cg_parallel.h"

#include <pthread.h>

typedef struct task {
    void (*fn)(void *, unsigned);
    void *ctx;
    unsigned t;
} task;

static void *task_main(void *p) {
    task *k = p;
    k->fn(k->ctx, k->t);
    return NULL;
}

void cg_parallel_run(unsigned ntasks, void (*fn)(void *ctx, unsigned t), void *ctx) {
    if (ntasks == 0) return;
    pthread_t th[CG_PARALLEL_MAX];
    task tasks[CG_PARALLEL_MAX];
    unsigned char started[CG_PARALLEL_MAX] = {0};
    unsigned nth = ntasks < CG_PARALLEL_MAX ? ntasks : CG_PARALLEL_MAX;
    for (unsigned t = 1; t < nth; t++) {
        tasks[t] = (task){fn, ctx, t};
        started[t] = pthread_create(&th[t], NULL, task_main, &tasks[t]) == 0;
    }
    fn(ctx, 0);
    for (unsigned t = 1; t < nth; t++)
        if (!started[t]) fn(ctx, t); /* no thread: do its share here */
    for (unsigned t = nth; t < ntasks; t++) fn(ctx, t);
    for (unsigned t = 1; t < nth; t++)
        if (started[t]) pthread_join(th[t], NULL);
}

typedef struct range_job {
    void (*fn)(void *, unsigned, size_t, size_t);
    void *ctx;
    size_t n;
    unsigned k;
} range_job;

static void range_task(void *p, unsigned t) {
    const range_job *r = p;
    r->fn(r->ctx, t, cg_parallel_split(r->n, t, r->k), cg_parallel_split(r->n, t + 1, r->k));
}

void cg_parallel_for(unsigned nthreads, size_t n, void (*fn)(void *ctx, unsigned t, size_t begin, size_t end),
                     void *ctx) {
    if (nthreads <= 1) { fn(ctx, 0, 0, n); return; }
    range_job r = {fn, ctx, n, nthreads};
    cg_parallel_run(nthreads, range_task, &r);
}
