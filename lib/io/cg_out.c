/* cg_out.c - atomic output files (see cg_out.h). */
#include "cg_out.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { OUT_BUFSIZE = 1 << 20 };

cg_result cg_out_open(cg_out *o, const char *path, cg_error *err) {
    memset(o, 0, sizeof *o);
    size_t len = strlen(path);
    if (len == 0) return cg_error_set(err, CG_ERR_INVALID, "empty output file name");
    /* room for ".NAME.XXXXXX" beside NAME */
    if (len + 9 >= sizeof o->tmp) return cg_error_set(err, CG_ERR_INVALID, "%.200s...: file name too long", path);
    memcpy(o->path, path, len + 1);
    if (!strcmp(path, "-")) {
        o->f = stdout;
        return CG_OK;
    }
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path + 1) : 0;
    if (dirlen == len) return cg_error_set(err, CG_ERR_INVALID, "%s: is a directory name, not a file", path);
    snprintf(o->tmp, sizeof o->tmp, "%.*s.%s.XXXXXX", (int)dirlen, path, path + dirlen);
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        int e = errno;
        o->tmp[0] = 0;
        return cg_error_set(err, CG_ERR_IO, "%s: cannot create a file beside it: %s", path, strerror(e));
    }
    /* mkstemp makes 0600; give the file the permissions open(2) would */
    mode_t um = umask(0);
    umask(um);
    (void)fchmod(fd, 0666 & ~um);
    o->f = fdopen(fd, "wb");
    if (!o->f) {
        int e = errno;
        close(fd);
        unlink(o->tmp);
        o->tmp[0] = 0;
        return cg_error_set(err, CG_ERR_IO, "%s: %s", path, strerror(e));
    }
    o->buf = malloc(OUT_BUFSIZE);
    if (o->buf) setvbuf(o->f, o->buf, _IOFBF, OUT_BUFSIZE);
    return CG_OK;
}

static void release(cg_out *o) {
    free(o->buf);
    o->buf = NULL;
    o->f = NULL;
}

cg_result cg_out_close(cg_out *o, cg_error *err) {
    if (!o->f) return cg_error_set(err, CG_ERR_INVALID, "%s: output is not open", o->path);
    int e = 0;
    /* ferror catches a write that failed before the last flush */
    errno = 0;
    if (fflush(o->f) != 0 || ferror(o->f)) e = errno ? errno : EIO;
    if (o->f == stdout) {
        release(o);
        return e ? cg_error_set(err, CG_ERR_IO, "<stdout>: write error: %s", strerror(e)) : CG_OK;
    }
    /* fsync before rename: after a crash the name shows the old file or the
     * whole new one, never an empty one */
    if (!e && fsync(fileno(o->f)) != 0 && errno != EINVAL && errno != EROFS) e = errno;
    if (fclose(o->f) != 0 && !e) e = errno;
    release(o);
    if (e) {
        unlink(o->tmp);
        o->tmp[0] = 0;
        return cg_error_set(err, CG_ERR_IO, "%s: write error: %s", o->path, strerror(e));
    }
    return CG_OK;
}

cg_result cg_out_commit(cg_out *o, cg_error *err) {
    if (o->f) {
        cg_result r = cg_out_close(o, err);
        if (r != CG_OK) return r;
    }
    if (!o->tmp[0]) return CG_OK; /* stdout */
    cg_result r = CG_OK;
    if (rename(o->tmp, o->path) != 0) {
        r = cg_error_set(err, CG_ERR_IO, "%s: cannot rename the finished file into place: %s", o->path,
                         strerror(errno));
        unlink(o->tmp);
    }
    o->tmp[0] = 0;
    return r;
}

void cg_out_abort(cg_out *o) {
    if (o->f == stdout) fflush(stdout);
    else if (o->f) fclose(o->f);
    if (o->tmp[0]) unlink(o->tmp);
    o->tmp[0] = 0;
    release(o);
}

int cg_same_file(const char *a, const char *b) {
    struct stat sa, sb;
    if (!a || !b || !strcmp(a, "-") || !strcmp(b, "-")) return 0;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}
