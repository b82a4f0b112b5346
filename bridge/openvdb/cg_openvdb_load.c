/* cg_openvdb_load.c - cg_openvdb_read / cg_openvdb_write (cg_openvdb.h) as
 * trampolines into the module libcg_openvdb.so (cg_openvdb.cpp), loaded with
 * dlopen on the first call.
 *
 * Why: linking libopenvdb.so costs every process ~70 ms at start-up (the
 * dynamic linker binds OpenVDB's C++ dependencies), and only the commands
 * that meet a .vdb need it.  Target cg_openvdb (this file, C, static) is what
 * callers link; the module alone links OpenVDB and exports only these two
 * functions.
 *
 * Where the module is looked for, in order (the first file that exists is
 * loaded; its failure is the error):
 *   1. $CG_BRIDGE_DIR, when set and not empty: only there;
 *   2. the running executable's directory (/proc/self/exe), then
 *      CG_BRIDGE_REL_DIR beside it (bindir -> libdir/cg, "../lib/cg"), and
 *      ../lib/cg;
 *   3. CG_BRIDGE_INSTALL_DIR (CMAKE_INSTALL_FULL_LIBDIR/cg);
 *   4. CG_BRIDGE_BUILD_DIR (the build tree's top, where the module is built).
 * A failure is one line of cg_error (CG_ERR_UNSUPPORTED) naming the path
 * tried and dlerror(), or every path tried when none exists. */
#include "cg_openvdb.h"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef CG_OPENVDB_MODULE
#define CG_OPENVDB_MODULE "libcg_openvdb.so"
#endif
#ifndef CG_BRIDGE_REL_DIR
#define CG_BRIDGE_REL_DIR "../lib/cg"
#endif

typedef cg_result (*vdb_read_fn)(const uint8_t *, size_t, const char *, const char *, cg_volume *, cg_error *);
typedef cg_result (*vdb_write_fn)(FILE *, const cg_volume *, cg_error *);

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static vdb_read_fn mod_read;
static vdb_write_fn mod_write;
static char load_msg[400]; /* why loading failed (empty when it worked) */

#define MAX_PATHS 6

/* Append dir/CG_OPENVDB_MODULE (dir/sub/... when sub) to paths, unless too long. */
static void add(char paths[MAX_PATHS][PATH_MAX], int *n, const char *dir, const char *sub) {
    int k = snprintf(paths[*n], PATH_MAX, "%s/%s%s" CG_OPENVDB_MODULE, dir, sub ? sub : "", sub ? "/" : "");
    if (k > 0 && k < PATH_MAX) (*n)++;
}

/* Where to look for the module, in order; returns how many paths. */
static int candidates(char paths[MAX_PATHS][PATH_MAX]) {
    int n = 0;
    const char *env = getenv("CG_BRIDGE_DIR");
    if (env && *env) {
        add(paths, &n, env, NULL);
        return n;
    }
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    char *slash = len > 0 ? (exe[len] = 0, strrchr(exe, '/')) : NULL;
    if (slash) {
        slash[slash == exe] = 0; /* "/cg-info" -> "/" */
        add(paths, &n, exe, NULL);
        add(paths, &n, exe, CG_BRIDGE_REL_DIR);
        if (strcmp(CG_BRIDGE_REL_DIR, "../lib/cg")) add(paths, &n, exe, "../lib/cg");
    }
#ifdef CG_BRIDGE_INSTALL_DIR
    add(paths, &n, CG_BRIDGE_INSTALL_DIR, NULL);
#endif
#ifdef CG_BRIDGE_BUILD_DIR
    add(paths, &n, CG_BRIDGE_BUILD_DIR, NULL);
#endif
    return n;
}

static void load(void) {
    static char paths[MAX_PATHS][PATH_MAX]; /* once per process, under pthread_once */
    int n = candidates(paths);
    char tried[sizeof load_msg] = "";
    size_t k = 0;
    for (int i = 0; i < n; i++) {
        char *path = paths[i], real[PATH_MAX];
        if (access(path, F_OK) != 0) {
            int w = snprintf(tried + k, sizeof tried - k, "%s%s", k ? ", " : "", path);
            if (w > 0) k = k + (size_t)w < sizeof tried ? k + (size_t)w : sizeof tried - 1;
            continue;
        }
        if (realpath(path, real)) path = real; /* no "bin/../lib" in what is said */
        void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        const char *e = NULL;
        if (!h) {
            e = dlerror();
        } else {
            mod_read = (vdb_read_fn)dlsym(h, "cg_openvdb_read");
            mod_write = (vdb_write_fn)dlsym(h, "cg_openvdb_write");
            if (!mod_read || !mod_write) e = dlerror();
        }
        if (e || !mod_read || !mod_write) {
            mod_read = NULL;
            mod_write = NULL;
            int w = snprintf(load_msg, sizeof load_msg, "cannot load %.200s: %.180s", path, e ? e : "symbols missing");
            (void)w;
        }
        return; /* the module stays loaded for the life of the process */
    }
    int w = snprintf(load_msg, sizeof load_msg, "%s not found (tried %s)", CG_OPENVDB_MODULE, tried);
    (void)w;
}

/* 0 when the module is loaded; else err says why (prefixed with src). */
static int ready(const char *src, cg_error *err) {
    pthread_once(&load_once, load);
    if (mod_read && mod_write) return 0;
    if (src)
        cg_error_set(err, CG_ERR_UNSUPPORTED, "%.100s: OpenVDB bridge: %s", src, load_msg);
    else
        cg_error_set(err, CG_ERR_UNSUPPORTED, "OpenVDB bridge: %s", load_msg);
    return -1;
}

cg_result cg_openvdb_read(const uint8_t *buf, size_t n, const char *src, const char *grid, cg_volume *v,
                          cg_error *err) {
    if (ready(src ? src : "<memory>", err) != 0) {
        cg_volume_init(v, 1.0, 0.0f, CG_VOL_UNKNOWN); /* empty on error, as the module leaves it */
        return CG_ERR_UNSUPPORTED;
    }
    return mod_read(buf, n, src, grid, v, err);
}

cg_result cg_openvdb_write(FILE *f, const cg_volume *v, cg_error *err) {
    if (ready(NULL, err) != 0) return CG_ERR_UNSUPPORTED;
    return mod_write(f, v, err);
}
