/* cg-strip - triangle strips and fans for index buffers, vertex cache
 * reordering and statistics.  The algorithms are in lib/surface/cg_strip.c. */
#include "cli.h"
#include "cg_strip.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char usage[] =
    "Usage: cg-strip [options] [IN] [-o OUT]\n"
    "Turn a mesh's triangles into triangle strips (default) or fans.  OUT gets\n"
    "the vertices and a PLY 'tristrips' element (-1 restarts), glTF/GLB\n"
    "TRIANGLE_STRIP or TRIANGLE_FAN primitives (-f gltf|glb or a .gltf/.glb\n"
    "name; one primitive per strip, strips joined by degenerate triangles\n"
    "unless --restart), or a plain index buffer with --index.  Statistics go\n"
    "to stderr (stdout with --json).\n"
    "  --for-size       fewest indices (default)\n"
    "  --for-cache      vertex cache order first (Forsyth), strips that follow it\n"
    "  --restart        separate strips with the restart index -1 (default)\n"
    "  --degenerate     join strips with degenerate triangles instead\n"
    "  --fans           triangle fans (restart-separated; index buffers and glTF)\n"
    "  --index bin|json write an index buffer: little-endian uint32 (restart\n"
    "                   0xffffffff) or JSON {primitive, restart, indices}\n"
    "  --cache-size N   FIFO size for --for-cache and ACMR/ATVR (default 16)\n"
    "  --from-strip F, --from-fan F   decode the index buffer F (bin) over IN's\n"
    "                   vertices back to a triangle list and write it as a mesh\n"
    "  --to-triangles   write IN's triangles as a plain mesh (PLY tristrips read back)\n"
    "  --ascii          ascii PLY\n";

typedef struct opts {
    cg_strip_options so;
    int fans, to_tris, ascii, restart_given;
    const char *index_fmt;
    const char *from_strip, *from_fan;
} opts;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    opts *o = user;
    const char *a = argv[i];
    if (!strcmp(a, "--for-size")) o->so.goal = CG_STRIP_FOR_SIZE;
    else if (!strcmp(a, "--for-cache")) o->so.goal = CG_STRIP_FOR_CACHE;
    else if (!strcmp(a, "--restart")) o->so.no_restart = 0, o->restart_given = 1;
    else if (!strcmp(a, "--degenerate") || !strcmp(a, "--no-restart")) o->so.no_restart = 1;
    else if (!strcmp(a, "--fans")) o->fans = 1;
    else if (!strcmp(a, "--to-triangles")) o->to_tris = 1;
    else if (!strcmp(a, "--ascii")) o->ascii = 1;
    else if (!strcmp(a, "--index") || !strcmp(a, "--cache-size") || !strcmp(a, "--from-strip") ||
             !strcmp(a, "--from-fan")) {
        if (i + 1 >= argc) { cli_usage_error(c, "%s needs a value", a); return -1; }
        const char *v = argv[i + 1];
        if (!strcmp(a, "--index")) {
            if (strcmp(v, "bin") && strcmp(v, "json")) { cli_usage_error(c, "--index wants bin or json, got '%s'", v); return -1; }
            o->index_fmt = v;
        } else if (!strcmp(a, "--cache-size")) {
            unsigned long n;
            if (cli_parse_uint(v, &n) || n < 4 || n > 60) { cli_usage_error(c, "--cache-size wants 4..60, got '%s'", v); return -1; }
            o->so.cache_size = (unsigned)n;
        } else if (!strcmp(a, "--from-strip")) o->from_strip = v;
        else o->from_fan = v;
        return 2;
    } else return 0;
    return 1;
}

/* The mesh's triangles, polygons cut by the library's one triangulation
 * (cg_mesh_triangle_list), as every command cuts them. */
static uint32_t *triangles_of(const cg_mesh *m, size_t *ntri) {
    uint32_t *t, n;
    cg_error err = {0};
    if (cg_mesh_triangle_list(m, &t, NULL, &n, &err) != CG_OK) return NULL;
    *ntri = n;
    return t;
}

static uint32_t *load_bin(const cli *c, const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) { cli_error(c, "%s: %s", path, strerror(errno)); exit(CG_EXIT_INPUT); }
    if (fseek(f, 0, SEEK_END) != 0) { cli_error(c, "%s: cannot seek", path); exit(CG_EXIT_INPUT); }
    long sz = ftell(f);
    rewind(f);
    if (sz < 0 || sz % 4) { cli_error(c, "%s: byte 0: size %ld is not a whole number of uint32 indices", path, sz); exit(CG_EXIT_INPUT); }
    uint32_t *a = malloc((size_t)sz + 4);
    if (!a || fread(a, 1, (size_t)sz, f) != (size_t)sz) { cli_error(c, "%s: read failed", path); exit(CG_EXIT_INPUT); }
    fclose(f);
    *n = (size_t)sz / 4;
    return a;
}

static int write_index(const cli *c, const char *fmt, const char *prim, const uint32_t *idx, size_t n, uint32_t nv) {
    cg_out o;
    cli_out_open(c, c->output ? c->output : "-", &o);
    FILE *f = o.f;
    if (!strcmp(fmt, "bin")) fwrite(idx, 4, n, f);
    else {
        fprintf(f, "{\"primitive\": \"%s\", \"restart\": %u, \"vertex_count\": %u, \"index_count\": %zu, \"indices\": [",
                prim, CG_STRIP_RESTART, nv, n);
        for (size_t i = 0; i < n; i++) fprintf(f, i ? ",%u" : "%u", idx[i]);
        fprintf(f, "]}\n");
    }
    return cli_out_commit(c, &o);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    opts o = {0};
    cli_parse(&c, argc, argv, options, &o);
    if (c.ninputs > 1) cli_usage_error(&c, "one input at a time (got %d)", c.ninputs);
    /* glTF out: by -f or the output's name */
    const cg_format *of = c.format ? cg_format_by_name(c.format) : c.output ? cg_format_by_path(c.output) : NULL;
    const int gltf = !o.index_fmt && of && (!strcmp(of->name, "gltf") || !strcmp(of->name, "glb"));
    if (o.fans && !o.index_fmt && !gltf)
        cli_usage_error(&c, "--fans needs --index bin|json or glTF output (PLY has no fan element)");
    /* glTF forbids restart values: strips are joined by degenerate
     * triangles into one primitive, unless restarts (one primitive each)
     * are asked for */
    if (gltf && !o.fans && !o.restart_given) o.so.no_restart = 1;
    cg_mesh m;
    cli_read(&c, c.ninputs ? c.inputs[0] : "-", &m);
    cg_error err = {0};
    cg_write_options wo = {.ascii = o.ascii};

    if (o.to_tris || o.from_strip || o.from_fan) {
        if (o.from_strip || o.from_fan) {
            size_t n;
            uint32_t *idx = load_bin(&c, o.from_strip ? o.from_strip : o.from_fan, &n);
            for (size_t i = 0; i < n; i++)
                if (idx[i] != CG_STRIP_RESTART && idx[i] >= m.nv) {
                    cli_error(&c, "%s: byte %zu: index %u out of range (%u vertices)", o.from_strip ? o.from_strip : o.from_fan,
                              4 * i, idx[i], m.nv);
                    return CG_EXIT_INPUT;
                }
            uint32_t *t = malloc((3 * n + 3) * sizeof *t);
            if (!t) { cli_error(&c, "out of memory"); return CG_EXIT_OUTPUT; }
            size_t nt = o.from_strip ? cg_unstripify(idx, n, t) : cg_unfanify(idx, n, t);
            free(idx);
            free(m.corners); free(m.offsets); free(m.group); free(m.material);
            m.corners = t; m.offsets = NULL; m.group = NULL; m.material = NULL;
            m.nf = (uint32_t)nt; m.ncorners = (uint32_t)(3 * nt);
        }
        cli_write(&c, &m, &wo);
        cg_mesh_free(&m);
        return CG_EXIT_OK;
    }

    size_t ntri = 0;
    uint32_t *t = triangles_of(&m, &ntri);
    uint32_t *out = t ? malloc(cg_stripify_bound(ntri) * sizeof *out) : NULL;
    uint32_t *dec = out ? malloc((3 * ntri + 3) * sizeof *dec) : NULL;
    if (!dec) { cli_error(&c, "out of memory for %zu triangles", ntri); return CG_EXIT_OUTPUT; }
    unsigned cs = o.so.cache_size ? o.so.cache_size : 16;
    size_t n, nprim;
    n = o.fans ? cg_fanify(t, ntri, m.nv, out, &nprim, &err) : cg_stripify(t, ntri, m.nv, &o.so, out, &nprim, &err);
    if (err.code != CG_OK) { cli_error(&c, "%s", err.msg); return CG_EXIT_OUTPUT; }
    size_t nd = o.fans ? cg_unfanify(out, n, dec) : cg_unstripify(out, n, dec);
    double acmr0, atvr0, acmr1, atvr1;
    cg_vcache_analyze(t, ntri, m.nv, cs, &acmr0, &atvr0);
    cg_vcache_analyze(dec, nd, m.nv, cs, &acmr1, &atvr1);
    const char *prim = o.fans ? "triangle_fan" : "triangle_strip";
    FILE *sf = c.json ? stdout : stderr;
    if (c.json || !c.quiet)
        fprintf(sf, c.json ? "{\"primitive\": \"%s\", \"goal\": \"%s\", \"restart\": %s, \"triangles\": %zu, "
                             "\"triangles_out\": %zu, \"primitives\": %zu, \"indices\": %zu, "
                             "\"indices_per_triangle\": %.4f, \"cache_size\": %u, \"acmr_before\": %.4f, "
                             "\"atvr_before\": %.4f, \"acmr_after\": %.4f, \"atvr_after\": %.4f}\n"
                           : "%s (%s, %s): %zu triangles -> %zu, %zu primitives, %zu indices, %.4f indices/triangle; "
                             "cache %u: ACMR %.4f -> %.4f, ATVR %.4f -> %.4f\n",
                prim, o.so.goal == CG_STRIP_FOR_CACHE ? "cache" : "size",
                c.json ? (o.so.no_restart && !o.fans ? "false" : "true") : (o.so.no_restart && !o.fans ? "degenerate joins" : "restarts"),
                ntri, nd, nprim, n, ntri ? (double)n / ntri : 0.0, cs,
                acmr0, c.json ? atvr0 : acmr1, c.json ? acmr1 : atvr0, atvr1);
    int rc = CG_EXIT_OK;
    if (o.index_fmt) rc = write_index(&c, o.index_fmt, prim, out, n, m.nv);
    else if (gltf && (c.output || !c.json)) {
        wo.tristrips = out, wo.ntristrips = n, wo.trifans = o.fans;
        rc = cli_write(&c, &m, &wo);
    } else if (c.output || !c.json) {
        const char *path = c.output ? c.output : "-";
        if (!strcmp(path, "-") && isatty(1))
            cli_usage_error(&c, "refusing to write binary PLY to a terminal; use -o FILE or a pipe");
        cg_out po;
        cli_out_open(&c, path, &po);
        if (cg_write_ply_tristrips(&m, out, n, po.f, &wo, &err) != CG_OK) {
            cli_out_abort(&po);
            cli_error(&c, "%s: %s", path, err.msg);
            rc = CG_EXIT_OUTPUT;
        } else {
            rc = cli_out_commit(&c, &po);
        }
    }
    free(t); free(out); free(dec);
    cg_mesh_free(&m);
    return rc;
}
