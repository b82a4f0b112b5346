/* cg_pipeline.c - pipelines of cg commands, one process group per input. */
#include "cg_pipeline.h"
#include "cg_batch.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

const char *cg_job_status_name(cg_job_status s) {
    static const char *const names[] = {"ok", "failed", "crashed", "timeout", "interrupted", "skipped"};
    return (unsigned)s < sizeof names / sizeof names[0] ? names[s] : "failed";
}

/* ---- parsing ------------------------------------------------------------ */

static void stage_free(cg_pipeline_stage *s) {
    for (int k = 0; k < s->argc; k++) free(s->argv[k]);
    free(s->argv);
    free(s->path);
}

void cg_pipeline_free(cg_pipeline *p) {
    for (int i = 0; i < p->n; i++) stage_free(&p->stages[i]);
    free(p->stages);
    free(p->text);
    *p = (cg_pipeline){0};
}

static cg_result push_word(cg_pipeline_stage *s, const char *w, size_t len, cg_error *err) {
    char **a = realloc(s->argv, (size_t)(s->argc + 2) * sizeof *a);
    if (!a) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    s->argv = a;
    if (!(a[s->argc] = malloc(len + 1))) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    memcpy(a[s->argc], w, len);
    a[s->argc][len] = 0;
    a[++s->argc] = NULL;
    return CG_OK;
}

/* A stage's words are checked: a cg command found in bindir, not cg-batch,
 * not writing an output of its own. */
static cg_result check_stage(cg_pipeline_stage *s, int i, const char *bindir, cg_error *err) {
    if (!s->argc) return cg_error_set(err, CG_ERR_INVALID, "stage %d of the pipeline is empty", i + 1);
    const char *name = s->argv[0];
    int ok = !strncmp(name, "cg-", 3) && name[3];
    for (const char *q = name + 3; ok && *q; q++) ok = (*q >= 'a' && *q <= 'z') || (*q >= '0' && *q <= '9') || *q == '-';
    if (!ok) return cg_error_set(err, CG_ERR_INVALID, "'%s' is not a cg command", name);
    if (!strcmp(name, "cg-batch")) return cg_error_set(err, CG_ERR_INVALID, "'cg-batch' cannot be a stage of a batch");
    size_t L = strlen(bindir) + strlen(name) + 2;
    if (!(s->path = malloc(L))) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    snprintf(s->path, L, "%s/%s", bindir, name);
    struct stat st;
    if (stat(s->path, &st) != 0 || !S_ISREG(st.st_mode) || access(s->path, X_OK) != 0)
        return cg_error_set(err, CG_ERR_INVALID, "'%s' is not a cg command (no %s)", name, s->path);
    for (int k = 1; k < s->argc; k++) {
        const char *a = s->argv[k];
        if (!strcmp(a, "--")) break;
        if (!strncmp(a, "-o", 2) || !strncmp(a, "--output", 8))
            return cg_error_set(err, CG_ERR_INVALID, "%s: '%s': a stage writes no file of its own (the output is cg-batch's -o)",
                                name, a);
    }
    return CG_OK;
}

/* p->text: the stages' words joined by blanks, stages by " | ". */
static cg_result make_text(cg_pipeline *p, cg_error *err) {
    size_t L = 1;
    for (int i = 0; i < p->n; i++)
        for (int k = 0; k < p->stages[i].argc; k++) L += strlen(p->stages[i].argv[k]) + 4;
    free(p->text);
    if (!(p->text = malloc(L))) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    char *o = p->text;
    *o = 0;
    for (int i = 0; i < p->n; i++) {
        if (i) o += sprintf(o, " | ");
        for (int k = 0; k < p->stages[i].argc; k++) o += sprintf(o, "%s%s", k ? " " : "", p->stages[i].argv[k]);
    }
    return CG_OK;
}

cg_result cg_pipeline_append(cg_pipeline *p, const char *word, cg_error *err) {
    if (!p->n) return cg_error_set(err, CG_ERR_INVALID, "empty pipeline");
    cg_result r = push_word(&p->stages[p->n - 1], word, strlen(word), err);
    return r ? r : make_text(p, err);
}

cg_result cg_pipeline_parse(cg_pipeline *p, const char *text, const char *bindir, cg_error *err) {
    *p = (cg_pipeline){0};
    size_t tl = strlen(text);
    char *word = malloc(tl + 1);
    if (!word) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    cg_result rc = CG_OK;
    cg_pipeline_stage cur = {0};
    const char *q = text;
    for (;;) {
        while (*q == ' ' || *q == '\t' || *q == '\n') q++;
        if (!*q || *q == '|') {
            /* the end of a stage */
            cg_pipeline_stage *ns = realloc(p->stages, (size_t)(p->n + 1) * sizeof *ns);
            if (!ns) { rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory"); stage_free(&cur); break; }
            p->stages = ns;
            p->stages[p->n++] = cur;
            cur = (cg_pipeline_stage){0};
            if ((rc = check_stage(&p->stages[p->n - 1], p->n - 1, bindir, err)) != CG_OK) break;
            if (!*q) break;
            q++;
            continue;
        }
        size_t len = 0;
        char quote = 0;
        while (*q && (quote || (*q != ' ' && *q != '\t' && *q != '\n' && *q != '|'))) {
            if (quote && *q == quote) { quote = 0; q++; continue; }
            if (!quote && (*q == '\'' || *q == '"')) { quote = *q++; continue; }
            if (*q == '\\' && quote != '\'' && q[1]) q++;
            if (!quote && (*q == ';' || *q == '&' || *q == '<' || *q == '>' || *q == '`' || *q == '$')) {
                rc = cg_error_set(err, CG_ERR_INVALID, "'%c' in the pipeline: only cg commands joined by | are run (no shell)", *q);
                break;
            }
            word[len++] = *q++;
        }
        if (rc) { stage_free(&cur); break; }
        if (quote) { rc = cg_error_set(err, CG_ERR_INVALID, "unterminated %c quote in the pipeline", quote); stage_free(&cur); break; }
        if ((rc = push_word(&cur, word, len, err)) != CG_OK) { stage_free(&cur); break; }
    }
    free(word);
    if (rc == CG_OK) rc = make_text(p, err);
    if (rc != CG_OK) cg_pipeline_free(p);
    return rc;
}

/* ---- running ------------------------------------------------------------ */

typedef struct job {
    size_t index;
    int active;
    pid_t pgid;
    pid_t *pids;   /* one per stage; 0 once reaped */
    int *status;
    int errfd;     /* the stages' standard error, -1 at its end */
    char err[4096];
    size_t errlen;
    double t0, deadline;
    int timed_out, killed;
} job;

/* In the child, between fork and exec: only system calls. */
static void exec_stage(const cg_pipeline_stage *s, const char *const *argv, int in, int out, int errw, pid_t pgid,
                       pid_t parent, uint64_t mem_limit) {
    setpgid(0, pgid);
#ifdef __linux__
    prctl(PR_SET_PDEATHSIG, SIGKILL); /* no stage outlives cg-batch */
#endif
    if (getppid() != parent) _exit(128 + SIGKILL);
    if (mem_limit) {
        struct rlimit rl = {(rlim_t)mem_limit, (rlim_t)mem_limit};
        setrlimit(RLIMIT_AS, &rl);
    }
    /* the caller's handlers do not survive exec; its blocked set might */
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, NULL);
    if (in != 0) dup2(in, 0);
    if (out != 1) dup2(out, 1);
    dup2(errw, 2);
    /* every other descriptor of the pool is close-on-exec */
    execv(s->path, (char *const *)argv);
    static const char msg[] = "cg-batch: cannot run the stage\n";
    ssize_t w = write(2, msg, sizeof msg - 1);
    (void)w;
    _exit(127);
}

static cg_result cloexec_pipe(int p[2], cg_error *err) {
    if (pipe(p) != 0) return cg_error_set(err, CG_ERR_IO, "pipe: %s", strerror(errno));
    fcntl(p[0], F_SETFD, FD_CLOEXEC);
    fcntl(p[1], F_SETFD, FD_CLOEXEC);
    return CG_OK;
}

static cg_result start_job(const cg_pipeline *p, const char *input, int outfd, const cg_pipeline_options *opt, job *j,
                           cg_error *err) {
    int ep[2];
    if (cloexec_pipe(ep, err)) return CG_ERR_IO;
    int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull < 0) {
        close(ep[0]), close(ep[1]);
        return cg_error_set(err, CG_ERR_IO, "/dev/null: %s", strerror(errno));
    }
    fcntl(outfd, F_SETFD, FD_CLOEXEC);
    /* the first stage's words, then "--" and the input */
    const cg_pipeline_stage *s0 = &p->stages[0];
    const char **argv0 = malloc((size_t)(s0->argc + 3) * sizeof *argv0);
    if (!argv0) {
        close(ep[0]), close(ep[1]), close(devnull);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    for (int k = 0; k < s0->argc; k++) argv0[k] = s0->argv[k];
    argv0[s0->argc] = "--";
    argv0[s0->argc + 1] = input;
    argv0[s0->argc + 2] = NULL;
    pid_t parent = getpid();
    int in = devnull;
    cg_result rc = CG_OK;
    j->pgid = 0;
    for (int i = 0; i < p->n; i++) {
        int pp[2] = {-1, -1};
        int out = outfd;
        if (i + 1 < p->n) {
            if ((rc = cloexec_pipe(pp, err)) != CG_OK) break;
            out = pp[1];
        }
        pid_t pid = fork();
        if (pid < 0) {
            rc = cg_error_set(err, CG_ERR_IO, "fork: %s", strerror(errno));
            if (pp[0] >= 0) close(pp[0]), close(pp[1]);
            break;
        }
        if (pid == 0)
            exec_stage(&p->stages[i], i ? (const char *const *)p->stages[i].argv : argv0, in, out, ep[1], j->pgid, parent,
                       opt->mem_limit);
        if (!j->pgid) j->pgid = pid;
        setpgid(pid, j->pgid); /* both sides, so neither races the other */
        j->pids[i] = pid;
        close(in);
        in = pp[0];
        if (pp[1] >= 0) close(pp[1]);
    }
    if (in >= 0 && in != devnull) close(in);
    free(argv0);
    close(ep[1]);
    j->errfd = ep[0];
    j->errlen = 0;
    j->t0 = now_s();
    j->deadline = opt->timeout > 0 ? j->t0 + opt->timeout : 0;
    j->timed_out = j->killed = 0;
    j->active = 1;
    if (rc != CG_OK && j->pgid) kill(-j->pgid, SIGKILL), j->killed = 1;
    return rc;
}

static int has_note(const char *s, size_t len) {
    if (len >= 5 && !memcmp(s, "note:", 5)) return 1;
    for (size_t i = 0; i + 8 <= len; i++)
        if (!memcmp(s + i, ": note: ", 8)) return 1;
    return 0;
}

/* The message of a job: with a prefix ("cg-simplify: ", the failing
 * stage's), the last line starting with it that is not a note (a command
 * prints its error last, before it exits); else the first line of what the
 * stages said that is not a note. */
static void first_message(const job *j, const char *prefix, char *msg, size_t n) {
    msg[0] = 0;
    if (prefix) {
        size_t pl = strlen(prefix);
        const char *s = j->err, *end = j->err + j->errlen;
        while (s < end) {
            const char *nl = memchr(s, '\n', (size_t)(end - s));
            size_t len = nl ? (size_t)(nl - s) : (size_t)(end - s);
            if (len > pl && !memcmp(s, prefix, pl) && !has_note(s, len)) snprintf(msg, n, "%.*s", (int)len, s);
            s += len + 1;
        }
        if (msg[0]) return;
    }
    const char *s = j->err, *end = j->err + j->errlen;
    const char *fallback = NULL;
    while (s < end) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        size_t len = nl ? (size_t)(nl - s) : (size_t)(end - s);
        if (len && !fallback) fallback = s;
        if (len && !has_note(s, len)) {
            snprintf(msg, n, "%.*s", (int)len, s);
            return;
        }
        s += len + 1;
    }
    if (fallback) {
        const char *nl = memchr(fallback, '\n', (size_t)(end - fallback));
        snprintf(msg, n, "%.*s", (int)(nl ? nl - fallback : end - fallback), fallback);
    }
}

/* Reap every stage of j and judge it (the leftmost failure that is not a
 * broken pipe, as that is the cause; a broken pipe alone when nothing else). */
static void finish_job(const cg_pipeline *p, job *j, cg_job_result *r, int interrupted) {
    if (j->errfd >= 0) close(j->errfd), j->errfd = -1;
    for (int i = 0; i < p->n; i++) {
        if (!j->pids[i]) { j->status[i] = -1; continue; }
        while (waitpid(j->pids[i], &j->status[i], 0) < 0 && errno == EINTR) {}
        j->pids[i] = 0;
    }
    *r = (cg_job_result){.status = CG_JOB_OK, .stage = -1};
    r->seconds = now_s() - j->t0;
    int pick = -1, pipe_only = -1;
    for (int i = 0; i < p->n; i++) {
        int st = j->status[i];
        if (st == -1) { if (pick < 0) pick = i; continue; }
        if (WIFEXITED(st) && WEXITSTATUS(st) == 0) continue;
        int pipe_death = (WIFSIGNALED(st) && WTERMSIG(st) == SIGPIPE) || (WIFEXITED(st) && WEXITSTATUS(st) == 141);
        if (pipe_death) { if (pipe_only < 0) pipe_only = i; continue; }
        if (pick < 0) pick = i;
    }
    if (pick < 0) pick = pipe_only;
    char prefix[256];
    if (pick >= 0) snprintf(prefix, sizeof prefix, "%s: ", p->stages[pick].argv[0]);
    first_message(j, pick >= 0 ? prefix : NULL, r->message, sizeof r->message);
    if (pick >= 0) {
        int st = j->status[pick];
        r->stage = pick;
        if (st == -1) r->status = CG_JOB_FAILED, r->exit_code = 127;
        else if (WIFEXITED(st)) r->status = CG_JOB_FAILED, r->exit_code = WEXITSTATUS(st);
        else r->status = CG_JOB_CRASHED, r->term_signal = WTERMSIG(st);
    }
    if (j->timed_out) {
        r->status = CG_JOB_TIMEOUT;
        r->term_signal = SIGKILL;
        r->exit_code = 0;
        snprintf(r->message, sizeof r->message, "killed after the time limit (%.1f s)", r->seconds);
    } else if (interrupted) {
        r->status = CG_JOB_INTERRUPTED;
        snprintf(r->message, sizeof r->message, "interrupted");
    } else if (r->status != CG_JOB_OK && !r->message[0]) {
        if (r->status == CG_JOB_CRASHED) snprintf(r->message, sizeof r->message, "%s killed by signal %d (%s)",
                                                   p->stages[pick].argv[0], r->term_signal, strsignal(r->term_signal));
        else snprintf(r->message, sizeof r->message, "%s exited with status %d", p->stages[pick].argv[0], r->exit_code);
    }
    j->active = 0;
}

cg_result cg_pipeline_run(const cg_pipeline *p, const char *const *inputs, size_t n, const cg_pipeline_options *opt,
                          cg_job_result *results, cg_error *err) {
    int nw = opt->workers > 0 ? opt->workers : cg_batch_default_workers();
    if ((size_t)nw > n) nw = n ? (int)n : 1;
    job *jobs = calloc((size_t)nw, sizeof *jobs);
    struct pollfd *pf = calloc((size_t)nw, sizeof *pf);
    int *which = calloc((size_t)nw, sizeof *which);
    int ok = jobs && pf && which;
    for (int k = 0; ok && k < nw; k++) {
        jobs[k].pids = calloc((size_t)p->n, sizeof *jobs[k].pids);
        jobs[k].status = calloc((size_t)p->n, sizeof *jobs[k].status);
        jobs[k].errfd = -1;
        ok = jobs[k].pids && jobs[k].status;
    }
    cg_result rc = ok ? CG_OK : cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    size_t next = 0, ndone = 0;
    for (size_t i = 0; i < n; i++) results[i] = (cg_job_result){.status = CG_JOB_INTERRUPTED, .stage = -1};
    while (rc == CG_OK && ndone < n && !(opt->stop && *opt->stop)) {
        for (int k = 0; k < nw && next < n && !(opt->stop && *opt->stop); k++) {
            if (jobs[k].active) continue;
            size_t i = next++;
            cg_error berr = {0};
            int fd = opt->begin ? opt->begin(i, opt->ctx, &berr) : 1;
            if (fd < 0) {
                cg_job_result *r = &results[i];
                *r = (cg_job_result){.status = fd == -1 ? CG_JOB_SKIPPED : CG_JOB_FAILED, .stage = -1};
                if (fd != -1) r->exit_code = fd == -3 ? 3 : 4, snprintf(r->message, sizeof r->message, "%s", berr.msg);
                if (opt->end) opt->end(i, r, opt->ctx);
                ndone++;
                k--; /* this slot is still free */
                continue;
            }
            jobs[k].index = i;
            if ((rc = start_job(p, inputs[i], fd, opt, &jobs[k], err)) != CG_OK) {
                finish_job(p, &jobs[k], &results[i], 0);
                results[i].status = CG_JOB_FAILED;
                if (opt->end) opt->end(i, &results[i], opt->ctx);
                ndone++;
                break;
            }
        }
        if (rc != CG_OK) break;
        int np = 0;
        double t = now_s(), wait = -1;
        for (int k = 0; k < nw; k++) {
            if (!jobs[k].active) continue;
            if (jobs[k].deadline > 0) {
                if (t >= jobs[k].deadline && !jobs[k].killed) {
                    kill(-jobs[k].pgid, SIGKILL);
                    jobs[k].killed = jobs[k].timed_out = 1;
                }
                double w = jobs[k].deadline - t;
                if (!jobs[k].killed && (wait < 0 || w < wait)) wait = w;
            }
            pf[np] = (struct pollfd){.fd = jobs[k].errfd, .events = POLLIN};
            which[np++] = k;
        }
        if (!np) continue;
        int ms = wait < 0 ? -1 : (int)(wait * 1000) + 1;
        if (opt->stop && (ms < 0 || ms > 200)) ms = 200; /* a signal between the check and poll is seen soon */
        int pr = poll(pf, (nfds_t)np, ms);
        if (pr < 0) {
            if (errno == EINTR) continue;
            rc = cg_error_set(err, CG_ERR_IO, "poll: %s", strerror(errno));
            break;
        }
        for (int q = 0; q < np; q++) {
            if (!(pf[q].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            job *j = &jobs[which[q]];
            char buf[4096];
            ssize_t got = read(j->errfd, buf, sizeof buf);
            if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
            if (got > 0) {
                size_t room = sizeof j->err - 1 - j->errlen;
                size_t take = (size_t)got < room ? (size_t)got : room;
                memcpy(j->err + j->errlen, buf, take);
                j->errlen += take;
                continue;
            }
            size_t i = j->index;
            finish_job(p, j, &results[i], 0);
            if (opt->end) opt->end(i, &results[i], opt->ctx);
            ndone++;
        }
    }
    /* stopped (a signal, or the pool failed): kill what runs, report it */
    for (int k = 0; jobs && k < nw; k++) {
        if (!jobs[k].active) continue;
        kill(-jobs[k].pgid, SIGKILL);
        size_t i = jobs[k].index;
        finish_job(p, &jobs[k], &results[i], 1);
        if (opt->end) opt->end(i, &results[i], opt->ctx);
    }
    for (int k = 0; jobs && k < nw; k++) free(jobs[k].pids), free(jobs[k].status);
    free(jobs), free(pf), free(which);
    return rc;
}

/* ---- hashes ------------------------------------------------------------- */

uint64_t cg_hash_bytes(uint64_t h, const void *data, size_t n) {
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

cg_result cg_hash_file(const char *path, uint64_t h, uint64_t *out, cg_error *err) {
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return cg_error_set(err, CG_ERR_IO, "%s: %s", path, strerror(errno));
    unsigned char buf[1 << 15];
    for (;;) {
        ssize_t got = read(fd, buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) {
            int e = errno;
            close(fd);
            return cg_error_set(err, CG_ERR_IO, "%s: read error: %s", path, strerror(e));
        }
        if (!got) break;
        h = cg_hash_bytes(h, buf, (size_t)got);
    }
    close(fd);
    *out = h;
    return CG_OK;
}
