/* cg_batch.h - run one job per input file in worker processes.
 *
 * Each job runs in its own forked process, so a crash, an abort or a leak in
 * one file never stops or taints the others.  The job writes whatever it wants
 * to report (a line of JSON, a struct) to a stream that the pool collects;
 * the pool reports each job's exit status and those bytes, in input order,
 * and optionally as each job ends.  POSIX only (fork, pipe, poll).  On
 * Linux a job is sent SIGTERM when the pool's process dies, so stopping the
 * parent (Ctrl-C, timeout(1)) stops every job: give the process a SIGTERM
 * handler that removes the job's temporary files (commands/cli.c has one). */
#ifndef CG_BATCH_H
#define CG_BATCH_H
#include "cg_mesh.h"
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A job, run in the child: index is the input's position.  Its return value
 * is the child's exit status (0..255).  The child ends with _exit, so
 * buffered stdio of the parent is never written twice. */
typedef int (*cg_batch_job_fn)(const char *input, size_t index, FILE *out, void *ctx);

typedef struct cg_batch_result {
    int exited;      /* 1: the job returned (or exited) with exit_code */
    int exit_code;
    int signal;      /* when exited == 0: the signal that killed it */
    char *output;    /* what it wrote to out, NUL-terminated; "" when nothing */
    size_t output_len;
    double seconds;  /* wall time from fork to exit */
} cg_batch_result;

/* Called in the parent as each job ends (completion order), ndone counting
 * it, e.g. to print a row or a progress line. */
typedef void (*cg_batch_done_fn)(size_t index, const cg_batch_result *r, size_t ndone, void *ctx);

typedef struct cg_batch_options {
    int workers;          /* worker processes; 0: cg_batch_default_workers() */
    cg_batch_done_fn done; /* optional */
    void *done_ctx;
} cg_batch_options;

/* Online CPUs, between 1 and 64. */
int cg_batch_default_workers(void);

/* Run job over inputs[0..n), at most opt->workers at a time (opt may be
 * NULL), filling results[0..n) in input order.  A failing or crashing job is
 * reported in its result and the others go on; the call fails only when the
 * pool itself cannot work (pipe, fork, poll: CG_ERR_IO; memory: CG_ERR_NOMEM),
 * after waiting for the jobs already started.  Free with
 * cg_batch_results_free in both cases. */
cg_result cg_batch_run(const char *const *inputs, size_t n, cg_batch_job_fn job, void *ctx,
                       const cg_batch_options *opt, cg_batch_result *results, cg_error *err);
void cg_batch_results_free(cg_batch_result *results, size_t n);

/* ---- input lists and output names ---------------------------------------- */

/* A growing list of paths; zero-initialize, free with cg_batch_list_free. */
typedef struct cg_batch_list {
    char **paths;
    size_t n, cap;
} cg_batch_list;

/* Append path; a directory adds the mesh files under it (known extensions,
 * recursively, hidden entries skipped, sorted per directory).  CG_ERR_IO when
 * the directory cannot be opened (nothing added), CG_ERR_NOMEM. */
cg_result cg_batch_list_add(cg_batch_list *l, const char *path, cg_error *err);
void cg_batch_list_free(cg_batch_list *l);

/* Extension of the output for input: the first one of format when it names
 * a format, else the input's own when it is a known mesh type, else "ply".
 * Written to buf (16 bytes are plenty). */
const char *cg_batch_output_ext(const char *input, const char *format, char *buf, size_t n);

/* dir/<input's basename without its extension>.<ext>, with "-1", "-2"...
 * after the stem while it equals one of taken[0..ntaken).  Malloc'd; NULL
 * when out of memory. */
char *cg_batch_output_path(const char *dir, const char *input, const char *ext, char *const *taken,
                           size_t ntaken);

#ifdef __cplusplus
}
#endif
#endif
