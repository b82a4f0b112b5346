/* cg_batch.c - a fork pool for per-file jobs, input lists, output names. */
#include "cg_batch.h"
#include "cg_io.h"

#include <dirent.h>
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

int cg_batch_default_workers(void) {
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A job in flight: the read end of its pipe and what came through it. */
typedef struct slot {
    size_t index;
    pid_t pid;
    int fd;
    char *buf;
    size_t len, cap;
    double t0;
} slot;

static void child(const char *const *inputs, size_t index, cg_batch_job_fn job, void *ctx, slot *s, int nw,
                  int fd, pid_t parent) {
#ifdef __linux__
    /* a job never outlives the pool: when the parent dies (a signal, a
     * crash), the kernel sends the job SIGTERM, whose handler (the
     * command's) removes its temporary files; a parent already gone before
     * this line is caught by getppid */
    prctl(PR_SET_PDEATHSIG, SIGTERM);
#endif
    if (getppid() != parent) _exit(128 + SIGTERM);
    /* the other jobs' pipes are not ours to hold */
    for (int k = 0; k < nw; k++)
        if (s[k].fd >= 0) close(s[k].fd);
    FILE *f = fdopen(fd, "w");
    if (!f) _exit(127);
    int rc = job(inputs[index], index, f, ctx);
    fclose(f);
    _exit(rc & 0xff);
}

/* The job in s has closed its pipe: reap it and hand its result over. */
static void finish(slot *s, cg_batch_result *results, size_t *ndone, const cg_batch_options *opt) {
    close(s->fd);
    s->fd = -1;
    int status = 0;
    while (waitpid(s->pid, &status, 0) < 0 && errno == EINTR) {}
    cg_batch_result *r = &results[s->index];
    r->exited = WIFEXITED(status);
    r->exit_code = r->exited ? WEXITSTATUS(status) : 0;
    r->signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    r->seconds = now_s() - s->t0;
    r->output = s->buf;
    r->output_len = s->len;
    s->buf = NULL;
    s->len = s->cap = 0;
    (*ndone)++;
    if (opt && opt->done) opt->done(s->index, r, *ndone, opt->done_ctx);
}

/* Read what is there; 1 when the pipe is at its end (or broken). */
static int drain(slot *s, cg_result *rc, cg_error *err) {
    if (s->len + 4097 > s->cap) {
        size_t nc = s->cap ? 2 * s->cap : 8192;
        char *b = realloc(s->buf, nc);
        if (!b) { *rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory"); return 0; }
        s->buf = b;
        s->cap = nc;
    }
    ssize_t r = read(s->fd, s->buf + s->len, 4096);
    if (r > 0) { s->len += (size_t)r; return 0; }
    if (r < 0 && (errno == EINTR || errno == EAGAIN)) return 0;
    s->buf[s->len] = 0;
    return 1;
}

cg_result cg_batch_run(const char *const *inputs, size_t n, cg_batch_job_fn job, void *ctx,
                       const cg_batch_options *opt, cg_batch_result *results, cg_error *err) {
    for (size_t i = 0; i < n; i++) results[i] = (cg_batch_result){0};
    int nw = opt && opt->workers > 0 ? opt->workers : cg_batch_default_workers();
    if ((size_t)nw > n) nw = n ? (int)n : 1;
    slot *s = calloc((size_t)nw, sizeof *s);
    struct pollfd *pf = calloc((size_t)nw, sizeof *pf);
    int *which = calloc((size_t)nw, sizeof *which);
    if (!s || !pf || !which) {
        free(s); free(pf); free(which);
        return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    }
    for (int k = 0; k < nw; k++) s[k].fd = -1;
    size_t next = 0, ndone = 0;
    cg_result rc = CG_OK;
    while (rc == CG_OK && ndone < n) {
        for (int k = 0; k < nw && next < n; k++) {
            if (s[k].fd >= 0) continue;
            int p[2];
            if (pipe(p) != 0) { rc = cg_error_set(err, CG_ERR_IO, "pipe: %s", strerror(errno)); break; }
            s[k].t0 = now_s();
            pid_t self = getpid(), pid = fork();
            if (pid < 0) {
                rc = cg_error_set(err, CG_ERR_IO, "fork: %s", strerror(errno));
                close(p[0]); close(p[1]);
                break;
            }
            if (pid == 0) { close(p[0]); child(inputs, next, job, ctx, s, nw, p[1], self); }
            close(p[1]);
            s[k].index = next++;
            s[k].pid = pid;
            s[k].fd = p[0];
        }
        if (rc != CG_OK) break;
        int np = 0;
        for (int k = 0; k < nw; k++)
            if (s[k].fd >= 0) { pf[np] = (struct pollfd){.fd = s[k].fd, .events = POLLIN}; which[np++] = k; }
        if (poll(pf, (nfds_t)np, -1) < 0) {
            if (errno == EINTR) continue;
            rc = cg_error_set(err, CG_ERR_IO, "poll: %s", strerror(errno));
            break;
        }
        for (int q = 0; q < np && rc == CG_OK; q++) {
            if (!(pf[q].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            slot *j = &s[which[q]];
            if (drain(j, &rc, err)) finish(j, results, &ndone, opt);
        }
    }
    /* the pool failed: let the jobs already started end, without their output */
    for (int k = 0; k < nw; k++)
        if (s[k].fd >= 0) {
            close(s[k].fd);
            while (waitpid(s[k].pid, NULL, 0) < 0 && errno == EINTR) {}
            free(s[k].buf);
        }
    free(s); free(pf); free(which);
    return rc;
}

void cg_batch_results_free(cg_batch_result *results, size_t n) {
    for (size_t i = 0; i < n; i++) {
        free(results[i].output);
        results[i].output = NULL;
    }
}

/* ---- input lists ------------------------------------------------------------ */

static cg_result list_push(cg_batch_list *l, const char *p, cg_error *err) {
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 64;
        char **q = realloc(l->paths, nc * sizeof *q);
        if (!q) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
        l->paths = q;
        l->cap = nc;
    }
    if (!(l->paths[l->n] = strdup(p))) return cg_error_set(err, CG_ERR_NOMEM, "out of memory");
    l->n++;
    return CG_OK;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* Mesh files under dir; the whole subtree sorted by path, for a stable order.
 * Unreadable subdirectories are skipped. */
static cg_result scan_dir(cg_batch_list *l, const char *dir, int depth, cg_error *err) {
    DIR *d = opendir(dir);
    if (!d) return cg_error_set(err, CG_ERR_IO, "%s: cannot read directory: %s", dir, strerror(errno));
    size_t first = l->n;
    const char *sep = dir[strlen(dir) - 1] == '/' ? "" : "/";
    cg_result rc = CG_OK;
    struct dirent *e;
    while (rc == CG_OK && (e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        size_t L = strlen(dir) + strlen(e->d_name) + 2;
        char *p = malloc(L);
        if (!p) { rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory"); break; }
        snprintf(p, L, "%s%s%s", dir, sep, e->d_name);
        struct stat st;
        if (stat(p, &st) == 0) {
            if (S_ISDIR(st.st_mode) && depth < 16) {
                cg_error sub = {0};
                if (scan_dir(l, p, depth + 1, &sub) == CG_ERR_NOMEM) rc = cg_error_set(err, CG_ERR_NOMEM, "out of memory");
            } else if (S_ISREG(st.st_mode) && cg_format_by_path(p)) {
                rc = list_push(l, p, err);
            }
        }
        free(p);
    }
    closedir(d);
    qsort(l->paths + first, l->n - first, sizeof *l->paths, cmp_str);
    return rc;
}

cg_result cg_batch_list_add(cg_batch_list *l, const char *path, cg_error *err) {
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return scan_dir(l, path, 0, err);
    return list_push(l, path, err);
}

void cg_batch_list_free(cg_batch_list *l) {
    for (size_t i = 0; i < l->n; i++) free(l->paths[i]);
    free(l->paths);
    *l = (cg_batch_list){0};
}

/* ---- output names ------------------------------------------------------------ */

const char *cg_batch_output_ext(const char *input, const char *format, char *buf, size_t n) {
    const cg_format *f = format ? cg_format_by_name(format) : NULL;
    if (f) {
        snprintf(buf, n, "%.*s", (int)strcspn(f->extensions, " "), f->extensions);
        return buf;
    }
    const char *dot = strrchr(input, '.'), *sl = strrchr(input, '/');
    snprintf(buf, n, "%s", dot && (!sl || dot > sl) && cg_format_by_path(input) ? dot + 1 : "ply");
    return buf;
}

char *cg_batch_output_path(const char *dir, const char *input, const char *ext, char *const *taken,
                           size_t ntaken) {
    const char *b = strrchr(input, '/');
    b = b ? b + 1 : input;
    const char *dot = strrchr(b, '.');
    int stem = dot && dot != b ? (int)(dot - b) : (int)strlen(b);
    const char *sep = *dir && dir[strlen(dir) - 1] == '/' ? "" : "/";
    size_t L = strlen(dir) + strlen(b) + strlen(ext) + 32;
    char *p = malloc(L);
    if (!p) return NULL;
    snprintf(p, L, "%s%s%.*s.%s", dir, sep, stem, b, ext);
    for (int k = 1;; k++) {
        int clash = 0;
        for (size_t j = 0; j < ntaken && !clash; j++) clash = !strcmp(taken[j], p);
        if (!clash) return p;
        snprintf(p, L, "%s%s%.*s-%d.%s", dir, sep, stem, b, k, ext);
    }
}
