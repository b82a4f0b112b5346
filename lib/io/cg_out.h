/* cg_out.h - the one way cg writes a file: atomically, or not at all.
 *
 * cg_out_open makes a temporary file beside the target (same directory, so
 * rename(2) is atomic: ".NAME.XXXXXX"); the caller writes to o->f;
 * cg_out_commit flushes, checks every error the stream saw, fsyncs, closes
 * and renames it over the target.  Any failure (a full disk, a closed pipe,
 * a read-only directory) removes the temporary file and leaves the target as
 * it was, so a reader never sees half a file.  cg_out_abort throws the
 * temporary file away.  "-" means stdout: written through, flushed and
 * checked, nothing to rename.
 *
 * The struct is caller-owned and holds the temporary name in a fixed array,
 * so a signal handler may unlink(o->tmp) safely (commands/cli.c does, for
 * every output in flight).  No global state here.
 *
 * Errors name the target and the errno text:
 *   "out.ply: write error: No space left on device". */
#ifndef CG_OUT_H
#define CG_OUT_H
#include "cg_mesh.h"
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CG_OUT_PATH_MAX 4096

typedef struct cg_out {
    FILE *f;                      /* write here between open and commit */
    char path[CG_OUT_PATH_MAX];   /* the target; "-" for stdout */
    char tmp[CG_OUT_PATH_MAX];    /* the temporary file; "" when none */
    char *buf;                    /* stdio buffer */
} cg_out;

/* Open path for writing ("-" = stdout).  On failure nothing is created. */
cg_result cg_out_open(cg_out *o, const char *path, cg_error *err);
/* Finish: flush, check, fsync, close, rename into place.  On failure the
 * temporary file is removed and err names the errno.  o is closed either
 * way. */
cg_result cg_out_commit(cg_out *o, cg_error *err);
/* The first half of commit: the data is complete and on disk under the
 * temporary name, o->f is closed; commit (or abort) later.  Several outputs
 * that must appear together (an LoD chain) are all closed, then all
 * committed. */
cg_result cg_out_close(cg_out *o, cg_error *err);
/* Close and remove the temporary file (stdout is only flushed).  Safe on a
 * zeroed or already finished cg_out. */
void cg_out_abort(cg_out *o);

/* 1 when a and b name one file (through symlinks and hard links alike),
 * 0 when they do not, when either does not exist, or either is "-". */
int cg_same_file(const char *a, const char *b);

#ifdef __cplusplus
}
#endif
#endif
