/* cg_pipeline.h - a pipeline of cg commands run on many inputs, each input
 * in a process group of its own (cg-batch).
 *
 * A pipeline is the text 'cg-repair | cg-simplify --ratio 0.5': stages
 * separated by '|', each a cg-NAME and its arguments (words split at blanks,
 * '...' and "..." quote, \ escapes one character).  Every stage must name a
 * cg command found in the given folder; anything else is refused.
 *
 * Running it on one input: the stages are exec'ed as processes connected by
 * pipes, all in one new process group; the first reads the input file (its
 * path the last argument, after "--"), the last writes to the file
 * descriptor the caller gives (a temporary file, renamed by the caller on
 * success); every stage's standard error goes to one pipe, and the job's
 * message is the failing stage's last line there that is not a note (its
 * error: a command prints it last), else the first line that is not a note.  A time limit kills the group
 * (SIGKILL); a memory limit is RLIMIT_AS in every stage.  When the caller's
 * process dies, the stages get SIGKILL (PR_SET_PDEATHSIG on Linux), so none
 * outlives it.
 *
 * cg_pipeline_run schedules n such jobs, at most `workers` at a time, in
 * input order, calling back as each starts (to open its output) and ends
 * (to commit or drop it).  *stop (set by the caller's signal handler) kills
 * the jobs in flight and ends the run early: those jobs and the ones never
 * started are reported CG_JOB_INTERRUPTED.  No global state; POSIX (fork,
 * execv, pipe, poll, setpgid, setrlimit). */
#ifndef CG_PIPELINE_H
#define CG_PIPELINE_H
#include "cg_mesh.h"
#include <signal.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cg_pipeline_stage {
    char **argv; /* argv[0] = "cg-NAME", NULL-terminated */
    int argc;
    char *path;  /* the executable: dir/cg-NAME */
} cg_pipeline_stage;

typedef struct cg_pipeline {
    cg_pipeline_stage *stages;
    int n;
    char *text;  /* the stages re-joined with single blanks: what --resume hashes */
} cg_pipeline;

/* Parse text; the commands are looked for in bindir.  CG_ERR_INVALID with
 * a message naming the word ("'sh' is not a cg command") when a stage is
 * empty, not a cg-* command, not found, is cg-batch itself, or names its
 * own output (-o: the output is the batch's). */
cg_result cg_pipeline_parse(cg_pipeline *p, const char *text, const char *bindir, cg_error *err);
void cg_pipeline_free(cg_pipeline *p);
/* Append a word to the last stage (cg-batch's -f FMT), text updated. */
cg_result cg_pipeline_append(cg_pipeline *p, const char *word, cg_error *err);

typedef enum cg_job_status {
    CG_JOB_OK = 0,
    CG_JOB_FAILED,      /* a stage exited non-zero (exit_code) */
    CG_JOB_CRASHED,     /* a stage died of a signal (term_signal) */
    CG_JOB_TIMEOUT,     /* killed after the time limit */
    CG_JOB_INTERRUPTED, /* the run was stopped (*stop) before this job ended */
    CG_JOB_SKIPPED      /* not run (the caller's choice: begin returned 1) */
} cg_job_status;

typedef struct cg_job_result {
    cg_job_status status;
    int stage;        /* the stage that failed (0-based), -1 when none */
    int exit_code;    /* its exit status when it exited */
    int term_signal;  /* the signal that killed it */
    char message[512];/* what the failing stage said last (see above) */
    double seconds;
} cg_job_result;

/* Called before job i starts: return the descriptor the last stage writes
 * (>= 0, the callee owns it and closes it in end), -1 to skip the job
 * (CG_JOB_SKIPPED, end is still called), -2 to fail it with err's message
 * as an output error (CG_JOB_FAILED, exit_code 4), -3 as an input error
 * (exit_code 3). */
typedef int (*cg_pipeline_begin_fn)(size_t i, void *ctx, cg_error *err);
/* Called after job i ended (every job, in completion order), r filled;
 * the callee commits or removes its output and may change r (a failed
 * rename makes it CG_JOB_FAILED). */
typedef void (*cg_pipeline_end_fn)(size_t i, cg_job_result *r, void *ctx);

typedef struct cg_pipeline_options {
    int workers;            /* 0: all online CPUs (cg_batch_default_workers) */
    double timeout;         /* seconds per job; 0: none */
    uint64_t mem_limit;     /* bytes of address space per stage; 0: none */
    volatile sig_atomic_t *stop; /* optional: non-zero stops the run */
    cg_pipeline_begin_fn begin;
    cg_pipeline_end_fn end;
    void *ctx;
} cg_pipeline_options;

/* Run p on inputs[0..n), results[0..n) filled in input order.  Fails only
 * when the pool itself cannot work (fork, pipe, poll, memory), after
 * stopping the jobs in flight. */
cg_result cg_pipeline_run(const cg_pipeline *p, const char *const *inputs, size_t n, const cg_pipeline_options *opt,
                          cg_job_result *results, cg_error *err);

/* The names of the statuses as the log writes them: "ok", "failed",
 * "crashed", "timeout", "interrupted", "skipped". */
const char *cg_job_status_name(cg_job_status s);

/* ---- resume keys ------------------------------------------------------- */

/* 64-bit FNV-1a, continued from h (start with CG_HASH_INIT). */
#define CG_HASH_INIT 0xcbf29ce484222325ull
uint64_t cg_hash_bytes(uint64_t h, const void *data, size_t n);
/* The hash of a file's bytes, continued from h; CG_ERR_IO naming it. */
cg_result cg_hash_file(const char *path, uint64_t h, uint64_t *out, cg_error *err);

#ifdef __cplusplus
}
#endif
#endif
