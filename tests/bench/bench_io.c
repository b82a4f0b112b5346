/* bench_io.c - read/write throughput of our PLY, OBJ and STL drivers against
 * peer libraries on the same bytes, in the same run.
 *
 *   bench_io [-n RUNS] [mesh]     (default: the corpus' large dragon, 5 runs)
 *
 * The mesh is read once; binary PLY, OBJ and binary STL versions are written
 * with our writers into a temporary directory.  Each measurement is the best
 * wall-clock time (CLOCK_MONOTONIC) of RUNS runs, as MB/s of the file's size
 * (input bytes for reads, output bytes for writes; 1 MB = 1e6 bytes).  Reads
 * parse from memory (the bytes are loaded beforehand, for every library);
 * writes go through stdio to a file in the temp dir (page cache).
 *
 * Peers: assimp (C API: aiImportFileFromMemory, aiExportScene) and, when
 * tinyobjloader is found, tinyobjloader (C++, tests/bench/peers/bench_peers.cpp).
 * A memcpy of the input is the baseline.  Targets are printed, not asserted. */
#include "cg_io.h"
#include "cg_mesh.h"
#if defined(CG_HAVE_TINYOBJ)
#include "cg_bench_peers.h"
#endif
#if defined(CG_HAVE_ASSIMP)
#include <assimp/cexport.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>
#endif

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static long file_size(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    long n = -1;
    if (fseek(f, 0, SEEK_END) == 0) n = ftell(f);
    fclose(f);
    return n;
}

/* ---- one timed operation ------------------------------------------------- */

typedef struct job {
    const char *fmt;         /* "ply", "obj", "stl": our driver or peer hint */
    const uint8_t *buf;      /* input bytes for reads */
    size_t n;
    const cg_mesh *mesh;     /* input mesh for our writes */
    const char *out_path;    /* output file for writes */
    const void *peer_scene;  /* assimp scene for its writes */
    uint64_t faces, verts;   /* what the read produced (sanity check) */
    char err[512];
} job;

typedef int (*job_fn)(job *j);

/* Best of runs, in seconds; negative on failure (message in j->err). */
static double best_of(job_fn fn, job *j, int runs) {
    double best = -1;
    for (int i = 0; i < runs; i++) {
        double t0 = now();
        if (fn(j) != 0) return -1;
        double t = now() - t0;
        if (best < 0 || t < best) best = t;
    }
    return best;
}

static int our_read(job *j) {
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    cg_result r = cg_read_memory(j->buf, j->n, "bench", j->fmt, &m, &err);
    if (r != CG_OK) { snprintf(j->err, sizeof j->err, "%s", err.msg); return -1; }
    j->faces = m.nf;
    j->verts = m.nv;
    cg_mesh_free(&m);
    return 0;
}

static int our_write(job *j) {
    FILE *f = fopen(j->out_path, "wb");
    if (!f) { snprintf(j->err, sizeof j->err, "%s: %s", j->out_path, strerror(errno)); return -1; }
    cg_error err = {0};
    cg_write_options opt;
    memset(&opt, 0, sizeof opt); /* binary little-endian PLY/STL */
    cg_result r = cg_write_stream(j->mesh, f, j->fmt, &opt, &err);
    if (fclose(f) != 0 && r == CG_OK) {
        snprintf(j->err, sizeof j->err, "%s: close failed", j->out_path);
        return -1;
    }
    if (r != CG_OK) { snprintf(j->err, sizeof j->err, "%s", err.msg); return -1; }
    return 0;
}

static int mem_copy(job *j) {
    uint8_t *dst = malloc(j->n ? j->n : 1);
    if (!dst) { snprintf(j->err, sizeof j->err, "out of memory"); return -1; }
    memcpy(dst, j->buf, j->n);
    /* keep the copy observable so it is not optimised away */
    volatile uint8_t sink = dst[j->n / 2];
    (void)sink;
    free(dst);
    return 0;
}

#if defined(CG_HAVE_ASSIMP)
static int assimp_read(job *j) {
    if (j->n > 0xffffffffu) { snprintf(j->err, sizeof j->err, "too large for assimp"); return -1; }
    const struct aiScene *s = aiImportFileFromMemory((const char *)j->buf, (unsigned)j->n, 0, j->fmt);
    if (!s) { snprintf(j->err, sizeof j->err, "assimp: %s", aiGetErrorString()); return -1; }
    j->faces = j->verts = 0;
    for (unsigned i = 0; i < s->mNumMeshes; i++) {
        j->faces += s->mMeshes[i]->mNumFaces;
        j->verts += s->mMeshes[i]->mNumVertices;
    }
    aiReleaseImport(s);
    return 0;
}

static int assimp_write(job *j) {
    /* assimp's ids: binary variants are "plyb" and "stlb" */
    const char *id = strcmp(j->fmt, "ply") == 0 ? "plyb" : strcmp(j->fmt, "stl") == 0 ? "stlb" : "obj";
    if (aiExportScene((const struct aiScene *)j->peer_scene, id, j->out_path, 0) != aiReturn_SUCCESS) {
        snprintf(j->err, sizeof j->err, "assimp export %s: %s", id, aiGetErrorString());
        return -1;
    }
    return 0;
}
#endif

#if defined(CG_HAVE_TINYOBJ)
static int tinyobj_read(job *j) {
    cg_peer_counts c;
    cg_error err = {0};
    if (cg_peer_tinyobj_read((const char *)j->buf, j->n, &c, &err) != CG_OK) {
        snprintf(j->err, sizeof j->err, "%s", err.msg);
        return -1;
    }
    j->faces = c.faces;
    j->verts = c.vertices;
    return 0;
}
#endif

/* ---- the table ----------------------------------------------------------- */

/* ours_secs > 0: print ours/peer as the ratio of times on the same mesh
 * (equal to the MB/s ratio for reads, which share the bytes; for writes the
 * peers' output sizes differ, so time is the fair measure). */
static void row(const char *op, const char *who, double secs, double bytes, double ours_secs,
                const char *target, const job *j, int show_counts) {
    if (secs < 0) {
        printf("%-16s %-14s %10s  %9s  %s\n", op, who, "FAILED", "", j->err);
        return;
    }
    double mbs = bytes / secs / 1e6;
    char ratio[32] = "";
    if (ours_secs > 0) snprintf(ratio, sizeof ratio, "%.2fx", secs / ours_secs);
    printf("%-16s %-14s %10.1f  %9s  %-22s", op, who, mbs, ratio, target ? target : "");
    if (show_counts) printf(" (%llu v, %llu f)", (unsigned long long)j->verts, (unsigned long long)j->faces);
    printf("\n");
}

static const char *target_note(char *buf, size_t n, double mbs, double goal) {
    snprintf(buf, n, "target >= %.0f: %s", goal, mbs >= goal ? "met" : "NOT met");
    return buf;
}

static int load(const char *path, uint8_t **buf, size_t *n) {
    long sz = file_size(path);
    if (sz < 0) return -1;
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    *buf = malloc((size_t)sz + 1);
    if (!*buf || fread(*buf, 1, (size_t)sz, f) != (size_t)sz) { fclose(f); free(*buf); return -1; }
    fclose(f);
    *n = (size_t)sz;
    return 0;
}

int main(int argc, char **argv) {
    int runs = 5;
    const char *mesh_path = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-n") == 0 && i + 1 < argc) runs = atoi(argv[++i]);
        else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "usage: bench_io [-n RUNS] [mesh]\n");
            return 2;
        } else mesh_path = argv[i];
    }
    if (runs < 1) runs = 1;
    static char def[1024];
    if (!mesh_path) {
        const char *root = getenv("CG_DATA");
        snprintf(def, sizeof def, "%s/large/stanford_dragon_vrip.ply", root ? root : "../shared/data");
        mesh_path = def;
    }

    cg_mesh mesh;
    cg_error err = {0};
    cg_mesh_init(&mesh);
    if (cg_read_file(mesh_path, NULL, &mesh, &err) != CG_OK) {
        fprintf(stderr, "bench_io: %s\n", err.msg);
        return 1;
    }
    /* positions and faces only: the same content in every format */
    free(mesh.nrm); mesh.nrm = NULL;
    free(mesh.uv); mesh.uv = NULL;
    free(mesh.col); mesh.col = NULL;

    char dir[] = "/tmp/cg-bench-XXXXXX";
    if (!mkdtemp(dir)) { perror("bench_io: mkdtemp"); return 1; }
    const char *fmts[] = {"ply", "obj", "stl"};
    char in_path[3][1100], out_path[3][1100], peer_path[3][1100];
    for (int k = 0; k < 3; k++) {
        snprintf(in_path[k], sizeof in_path[k], "%s/in.%s", dir, fmts[k]);
        snprintf(out_path[k], sizeof out_path[k], "%s/out.%s", dir, fmts[k]);
        snprintf(peer_path[k], sizeof peer_path[k], "%s/peer.%s", dir, fmts[k]);
        if (cg_write_file(&mesh, in_path[k], fmts[k], NULL, &err) != CG_OK) {
            fprintf(stderr, "bench_io: writing %s: %s\n", in_path[k], err.msg);
            return 1;
        }
    }

    printf("bench_io: %s: %u vertices, %u faces; best of %d runs; MB = 1e6 bytes\n", mesh_path, mesh.nv,
           mesh.nf, runs);
    printf("%-16s %-14s %10s  %9s  %s\n", "operation", "library", "MB/s", "ours/peer", "");

    int status = 0;
    char note[64];
    for (int k = 0; k < 3; k++) {
        uint8_t *buf = NULL;
        size_t n = 0;
        if (load(in_path[k], &buf, &n) != 0) { fprintf(stderr, "bench_io: cannot load %s\n", in_path[k]); return 1; }
        char op[32];
        const char *variant = k == 1 ? "" : " bin";

        if (k == 0) {
            job jm = {.buf = buf, .n = n};
            row("memcpy", "libc", best_of(mem_copy, &jm, runs), (double)n, 0, NULL, &jm, 0);
        }

        /* read */
        snprintf(op, sizeof op, "read %s%s", fmts[k], variant);
        job jo = {.fmt = fmts[k], .buf = buf, .n = n};
        double t_ours = best_of(our_read, &jo, runs);
        double ours_mbs = t_ours > 0 ? (double)n / t_ours / 1e6 : 0;
        const char *tn = NULL;
        if (k == 0) tn = target_note(note, sizeof note, ours_mbs, 1000);
        if (k == 1) tn = target_note(note, sizeof note, ours_mbs, 160);
        if (t_ours < 0) status = 1;
        printf("%-16s %-14s %8.1f MB (%zu bytes)\n", op, "input", (double)n / 1e6, n);
        row(op, "cg", t_ours, (double)n, 0, tn, &jo, 1);
#if defined(CG_HAVE_ASSIMP)
        job ja = {.fmt = fmts[k], .buf = buf, .n = n};
        row(op, "assimp", best_of(assimp_read, &ja, runs), (double)n, t_ours, NULL, &ja, 1);
#endif
#if defined(CG_HAVE_TINYOBJ)
        if (k == 1) {
            job jt = {.fmt = fmts[k], .buf = buf, .n = n};
            row(op, "tinyobjloader", best_of(tinyobj_read, &jt, runs), (double)n, t_ours, NULL, &jt, 1);
        }
#endif

        /* write */
        snprintf(op, sizeof op, "write %s%s", fmts[k], variant);
        job jw = {.fmt = fmts[k], .mesh = &mesh, .out_path = out_path[k]};
        double t_w = best_of(our_write, &jw, runs);
        long wbytes = file_size(out_path[k]);
        double w_mbs = t_w > 0 && wbytes > 0 ? (double)wbytes / t_w / 1e6 : 0;
        if (t_w < 0) status = 1;
        row(op, "cg", t_w, (double)wbytes, 0, k == 0 ? target_note(note, sizeof note, w_mbs, 1000) : NULL,
            &jw, 0);
#if defined(CG_HAVE_ASSIMP)
        const struct aiScene *scene = aiImportFileFromMemory((const char *)buf, (unsigned)n, 0, fmts[k]);
        if (scene) {
            job jp = {.fmt = fmts[k], .out_path = peer_path[k], .peer_scene = scene};
            double t_p = best_of(assimp_write, &jp, runs);
            long pbytes = file_size(peer_path[k]);
            row(op, "assimp", t_p, (double)pbytes, t_w, NULL, &jp, 0);
            aiReleaseImport(scene);
        }
#endif
        free(buf);
    }

    for (int k = 0; k < 3; k++) {
        unlink(in_path[k]);
        unlink(out_path[k]);
        unlink(peer_path[k]);
    }
    rmdir(dir);
    cg_mesh_free(&mesh);
    printf("targets: OBJ read >= 160 MB/s (2x fast_obj's 80 MB/s); binary PLY read and write >= 1000 MB/s\n");
    return status;
}
