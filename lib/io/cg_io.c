/* cg_io.c - the driver table, whole-file loading, and safe writing.
 *
 * Reading: the input is brought into memory whole (mmap for regular files,
 * a growing buffer for pipes), then the probe picks a driver from the bytes.
 * Writing: through cg_out (a temporary file beside the target, checked,
 * fsynced and renamed over it), so readers of the target see either the old
 * file or the complete new one.
 */
#include "cg_io.h"
#include "cg_out.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

static const cg_format formats[] = {
    {"ply", "ply", "Stanford PLY (ascii, binary little/big endian); variants ply-ascii, ply-be",
     cg_probe_ply, cg_read_ply, cg_write_ply},
    {"obj", "obj", "Wavefront OBJ (v/vt/vn, polygons, groups, materials)", cg_probe_obj, cg_read_obj,
     cg_write_obj},
    {"stl", "stl", "STL (binary, ascii); variant stl-ascii; vertices welded on read", cg_probe_stl,
     cg_read_stl, cg_write_stl},
    {"off", "off coff noff", "Object File Format (OFF, COFF, NOFF); written as plain OFF, variant off-ext keeps "
     "normals, colours, uvs ([ST][C][N]OFF)", cg_probe_off, cg_read_off,
     cg_write_off},
    {"glb", "glb", "glTF 2.0 binary: read: default scene flattened, instances applied, KHR_draco_mesh_compression "
     "with the Draco bridge; write: one mesh, --draco: KHR_draco_mesh_compression", cg_probe_gltf, cg_read_gltf, cg_write_glb},
    {"gltf", "gltf", "glTF 2.0 JSON (external or data: buffers); as glb, written with a data: URI", cg_probe_gltf,
     cg_read_gltf, cg_write_gltf},
    {"drc", "drc", "Draco compressed mesh (needs the Draco bridge; written with --draco-* quantisation, default "
     "draco_encoder's)", cg_probe_drc, cg_read_drc, cg_write_drc},
    {"xyz", "xyz", "XYZ point cloud: x y z [nx ny nz] a line; read as vertices without faces, written without faces",
     cg_probe_xyz, cg_read_xyz, cg_write_xyz},
    {NULL, NULL, NULL, NULL, NULL, NULL},
};

const cg_format *cg_formats(void) { return formats; }

/* "ply-ascii" -> driver "ply" with variant "ascii". */
static const cg_format *split_name(const char *name, const char **variant) {
    const char *dash = strchr(name, '-');
    size_t len = dash ? (size_t)(dash - name) : strlen(name);
    if (variant) *variant = dash ? dash + 1 : NULL;
    for (const cg_format *f = formats; f->name; f++)
        if (strlen(f->name) == len && strncasecmp(f->name, name, len) == 0) return f;
    /* extensions are names too: "coff" -> off */
    for (const cg_format *f = formats; f->name; f++) {
        const char *e = f->extensions;
        while (*e) {
            size_t el = strcspn(e, " ");
            if (el == len && strncasecmp(e, name, len) == 0) return f;
            e += el;
            while (*e == ' ') e++;
        }
    }
    return NULL;
}

const cg_format *cg_format_by_name(const char *name) {
    const char *variant;
    const cg_format *f = split_name(name, &variant);
    if (f && variant) {
        /* only the variants we implement */
        int ok = (!strcmp(f->name, "ply") && (!strcasecmp(variant, "ascii") || !strcasecmp(variant, "be") ||
                                               !strcasecmp(variant, "le") || !strcasecmp(variant, "binary"))) ||
                 (!strcmp(f->name, "stl") && (!strcasecmp(variant, "ascii") || !strcasecmp(variant, "binary"))) ||
                 (!strcmp(f->name, "off") && !strcasecmp(variant, "ext"));
        if (!ok) return NULL;
    }
    return f;
}

const cg_format *cg_format_by_path(const char *path) {
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(slash ? slash : path, '.');
    if (!dot || !dot[1]) return NULL;
    return split_name(dot + 1, NULL);
}

const cg_format *cg_format_probe(const uint8_t *buf, size_t n) {
    const cg_format *best = NULL;
    int best_score = 0;
    for (const cg_format *f = formats; f->name; f++) {
        int s = f->probe(buf, n, n);
        if (s > best_score) best_score = s, best = f;
    }
    return best;
}

cg_result cg_file_load(const char *path, uint8_t **data, size_t *size, int *mapped, cg_error *err) {
    int fd = 0;
    int is_stdin = !strcmp(path, "-");
    const char *name = is_stdin ? "<stdin>" : path;
    *data = NULL; *size = 0; *mapped = 0;
    if (!is_stdin && (fd = open(path, O_RDONLY)) < 0)
        return cg_error_set(err, CG_ERR_IO, "%s: cannot open: %s", name, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
        if (!is_stdin) close(fd);
        return cg_error_set(err, CG_ERR_IO, "%s: is a directory", name);
    }
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        void *p = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p != MAP_FAILED) {
            madvise(p, (size_t)st.st_size, MADV_SEQUENTIAL | MADV_WILLNEED);
            if (!is_stdin) close(fd);
            *data = p; *size = (size_t)st.st_size; *mapped = 1;
            return CG_OK;
        }
    }
    /* A pipe, or mmap refused: read into a growing buffer. */
    size_t cap = 1 << 20, n = 0;
    uint8_t *buf = malloc(cap);
    if (!buf) {
        if (!is_stdin) close(fd);
        return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", name);
    }
    for (;;) {
        if (n == cap) {
            uint8_t *g = realloc(buf, cap * 2);
            if (!g) {
                free(buf);
                if (!is_stdin) close(fd);
                return cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory after %zu bytes", name, n);
            }
            buf = g; cap *= 2;
        }
        ssize_t r = read(fd, buf + n, cap - n);
        if (r == 0) break;
        if (r < 0) {
            if (errno == EINTR) continue;
            int e = errno;
            free(buf);
            if (!is_stdin) close(fd);
            return cg_error_set(err, CG_ERR_IO, "%s: read error at byte %zu: %s", name, n, strerror(e));
        }
        n += (size_t)r;
    }
    if (!is_stdin) close(fd);
    *data = buf; *size = n;
    return CG_OK;
}

void cg_file_release(uint8_t *data, size_t size, int mapped) {
    if (!data) return;
    if (mapped) munmap(data, size);
    else free(data);
}

/* The driver's reader with options: glTF and Draco always take them (the
 * Draco hook); the others when there are options, else their plain read. */
static cg_result read_with(const cg_format *f, const uint8_t *buf, size_t n, const char *src,
                           const cg_read_options *opt, cg_mesh *out, cg_error *err) {
    if (f->read == cg_read_gltf) return cg_read_gltf_opts(buf, n, src, opt, out, err);
    if (f->read == cg_read_drc) return cg_read_drc_opts(buf, n, src, opt, out, err);
    if (!opt) return f->read(buf, n, src, out, err);
    if (f->read == cg_read_obj) return cg_read_obj_opts(buf, n, src, opt, out, err);
    if (f->read == cg_read_ply) return cg_read_ply_opts(buf, n, src, opt, out, err);
    if (f->read == cg_read_stl) return cg_read_stl_opts(buf, n, src, opt, out, err);
    if (f->read == cg_read_off) return cg_read_off_opts(buf, n, src, opt, out, err);
    if (f->read == cg_read_xyz) return cg_read_xyz_opts(buf, n, src, opt, out, err);
    return f->read(buf, n, src, out, err);
}

cg_result cg_read_memory(const uint8_t *buf, size_t n, const char *src, const char *format,
                         cg_mesh *out, cg_error *err) {
    return cg_read_memory_opts(buf, n, src, format, NULL, out, err);
}

cg_result cg_read_memory_opts(const uint8_t *buf, size_t n, const char *src, const char *format,
                              const cg_read_options *opt, cg_mesh *out, cg_error *err) {
    const cg_format *f = NULL;
    cg_mesh_init(out);
    if (format) {
        if (!(f = cg_format_by_name(format)))
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: unknown format '%s' (cg-convert --formats lists them)",
                                src, format);
    } else {
        if (n == 0) return cg_error_set(err, CG_ERR_PARSE, "%s: byte 0: empty input", src);
        f = cg_format_probe(buf, n);
        if (!f) {
            /* the extension only breaks ties; content decides */
            const cg_format *byext = cg_format_by_path(src);
            if (byext && byext->probe(buf, n, n) > 0) f = byext;
        }
        if (!f)
            return cg_error_set(err, CG_ERR_PARSE, "%s: byte 0: not a mesh format cg can read (OBJ, PLY, STL, OFF, glTF, Draco)",
                                src);
    }
    cg_result r = read_with(f, buf, n, src, opt, out, err);
    if (r != CG_OK) {
        cg_mesh_free(out);
        return r;
    }
    r = cg_mesh_validate(out, err);
    if (r != CG_OK) {
        /* a reader bug, not an input problem: say so */
        char msg[sizeof err->msg] = "";
        if (err) memcpy(msg, err->msg, sizeof msg);
        cg_mesh_free(out);
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: %s reader produced an invalid mesh: %.250s", src, f->name,
                            msg);
    }
    return CG_OK;
}

cg_result cg_read_file(const char *path, const char *format, cg_mesh *out, cg_error *err) {
    return cg_read_file_opts(path, format, NULL, out, err);
}

cg_result cg_read_file_opts(const char *path, const char *format, const cg_read_options *opt, cg_mesh *out,
                            cg_error *err) {
    uint8_t *data;
    size_t size;
    int mapped;
    const char *name = strcmp(path, "-") ? path : "<stdin>";
    cg_mesh_init(out);
    cg_result r = cg_file_load(path, &data, &size, &mapped, err);
    if (r != CG_OK) return r;
    r = cg_read_memory_opts(data, size, name, format, opt, out, err);
    cg_file_release(data, size, mapped);
    return r;
}

/* Resolve a driver and the write options its variant implies. */
static cg_result pick_writer(const char *path, const char *format, const cg_write_options *opt,
                             const cg_format **f, cg_write_options *o, cg_error *err) {
    const char *variant = NULL;
    if (opt) *o = *opt;
    else memset(o, 0, sizeof *o);
    if (format) {
        if (!(*f = cg_format_by_name(format)))
            return cg_error_set(err, CG_ERR_UNSUPPORTED, "unknown output format '%s' (cg-convert --formats lists them)",
                                format);
        split_name(format, &variant);
    } else if (path && strcmp(path, "-")) {
        if (!(*f = cg_format_by_path(path)))
            return cg_error_set(err, CG_ERR_UNSUPPORTED,
                                "%s: cannot tell the output format from the extension; use -f NAME", path);
    } else {
        *f = cg_format_by_name("ply"); /* the stream format between cg commands */
    }
    if (!(*f)->write)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%s: cg reads %s but cannot write it", path ? path : "<stdout>",
                            (*f)->name);
    if (variant) {
        if (!strcasecmp(variant, "ascii")) o->ascii = 1;
        if (!strcasecmp(variant, "be")) o->big_endian = 1;
        if (!strcasecmp(variant, "ext")) o->off_variants = 1;
    }
    if (!o->path) o->path = path; /* for writers that look beside the output (OBJ's mtllib) */
    return CG_OK;
}

cg_result cg_write_stream(const cg_mesh *m, FILE *fp, const char *format, const cg_write_options *opt,
                          cg_error *err) {
    const cg_format *f;
    cg_write_options o;
    cg_result r = pick_writer(NULL, format, opt, &f, &o, err);
    if (r != CG_OK) return r;
    r = f->write(m, fp, &o, err);
    if (r == CG_OK && (fflush(fp) != 0 || ferror(fp)))
        r = cg_error_set(err, CG_ERR_IO, "write error: %s", strerror(errno));
    return r;
}

cg_result cg_write_out(const cg_mesh *m, cg_out *out, const char *format, const cg_write_options *opt,
                       cg_error *err) {
    const cg_format *f;
    cg_write_options o;
    const char *path = out->path;
    cg_result r = pick_writer(strcmp(path, "-") ? path : NULL, format, opt, &f, &o, err);
    if (r != CG_OK) return r;
    if ((r = f->write(m, out->f, &o, err)) != CG_OK && err && !strstr(err->msg, path)) {
        char msg[sizeof err->msg];
        memcpy(msg, err->msg, sizeof msg);
        cg_error_set(err, r, "%.200s: %.300s", path, msg);
    }
    return r;
}

cg_result cg_write_file(const cg_mesh *m, const char *path, const char *format, const cg_write_options *opt,
                        cg_error *err) {
    const cg_format *f;
    cg_write_options o;
    /* a bad format name fails before anything is created */
    cg_result r = pick_writer(strcmp(path, "-") ? path : NULL, format, opt, &f, &o, err);
    if (r != CG_OK) return r;
    cg_out out;
    if ((r = cg_out_open(&out, path, err)) != CG_OK) return r;
    if ((r = cg_write_out(m, &out, format, opt, err)) != CG_OK) {
        cg_out_abort(&out);
        return r;
    }
    return cg_out_commit(&out, err);
}
