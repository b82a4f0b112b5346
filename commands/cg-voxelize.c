/* cg-voxelize - a mesh's voxels: solid (centres inside, by winding numbers)
 * or conservative surface (every voxel a triangle touches), written as a
 * sparse volume (.vdb, .cgv) or a dense grid (.binvox, .nrrd). */
#include "cli.h"
#include "cg_voxel_io.h"
#include "cg_voxelize.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char usage[] =
    "Usage: cg-voxelize MESH (--resolution N | --voxel S) (--solid | --surface) [options] -o OUT\n"
    "The voxels of a mesh: --solid marks the voxels whose centre is inside (by\n"
    "winding numbers, so open and broken meshes fill), --surface every voxel\n"
    "whose cube the surface touches (exact triangle-box overlap).\n"
    "  --resolution N     voxel = the longest side of the bounding box / N\n"
    "  --voxel S          the voxel size in world units\n"
    "  --solid | --surface  what to mark (one is required)\n"
    "  --method auto|scanline|winding  --solid's route (default auto: exact z-rays\n"
    "                     for a closed mesh, generalized winding numbers otherwise)\n"
    "  --max-memory SIZE  refuse work above SIZE bytes (K, M, G suffixes; default 4G)\n"
    "  --threads N        worker threads (default 2)\n"
    "OUT: .vdb (OpenVDB fog volume: 1 occupied, tiles of 1 for uniform\n"
    "interiors), .cgv or - (the cg volume stream), .binvox or .nrrd (dense\n"
    "uint8 grids, at most 2^31 voxels), by the extension; -f vdb|cgv forces one.\n";

typedef struct args {
    unsigned long resolution;
    double voxel;
    int mode; /* 's' solid, 'f' surface */
    uint64_t max_memory;
    unsigned threads;
    cg_voxelize_method method;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--solid") || !strcmp(s, "--surface")) {
        int m = s[3] == 'o' ? 's' : 'f';
        if (a->mode && a->mode != m) return cli_error(c, "give one of --solid or --surface"), -1;
        return a->mode = m, 1;
    }
    if (strcmp(s, "--resolution") && strcmp(s, "--voxel") && strcmp(s, "--max-memory") && strcmp(s, "--threads") &&
        strcmp(s, "--method"))
        return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    const char *v = argv[i + 1];
    if (!strcmp(s, "--method")) {
        if (!strcmp(v, "auto")) a->method = CG_VOXELIZE_AUTO;
        else if (!strcmp(v, "scanline")) a->method = CG_VOXELIZE_SCANLINE;
        else if (!strcmp(v, "winding")) a->method = CG_VOXELIZE_WINDING;
        else return cli_error(c, "--method: expected auto, scanline or winding, got '%s'", v), -1;
        return 2;
    }
    cli_grid_args g = {a->resolution, a->threads, a->max_memory};
    int took = cli_grid_option(c, s, v, &g);
    if (took) {
        a->resolution = g.resolution, a->threads = g.threads, a->max_memory = g.max_memory;
        return took;
    }
    double d;
    if (cli_parse_double(v, &d) || !(d > 0) || !isfinite(d))
        return cli_error(c, "%s: expected a positive number, got '%s'", s, v), -1;
    a->voxel = d;
    return 2;
}

static int ends_with(const char *s, const char *ext) {
    size_t n = strlen(s), e = strlen(ext);
    if (n < e) return 0;
    for (size_t i = 0; i < e; i++)
        if ((s[n - e + i] | 0x20) != ext[i]) return 0;
    return 1;
}

/* 'b' binvox, 'n' nrrd, 'v' a sparse volume (cli_write_volume decides). */
static int out_kind(const cli *c) {
    if (c->format) return 'v'; /* cli_parse takes -f for volume and mesh formats only */
    const char *o = c->output ? c->output : "-";
    return ends_with(o, ".binvox") ? 'b' : ends_with(o, ".nrrd") ? 'n' : 'v';
}

static const char *method_name(int mode, cg_voxelize_method used) {
    if (mode != 's') return "overlap";
    return used == CG_VOXELIZE_SCANLINE ? "scanline" : "winding";
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a;
    memset(&a, 0, sizeof a);
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs != 1) cli_usage_error(&c, "give one mesh");
    if (!a.resolution == !(a.voxel > 0)) cli_usage_error(&c, "give one of --resolution N or --voxel S");
    if (!a.mode) cli_usage_error(&c, "give one of --solid or --surface");
    int kind = out_kind(&c);
    const char *out = c.output ? c.output : "-";
    if (kind != 'v' && !strcmp(out, "-") && isatty(1))
        cli_usage_error(&c, "refusing to write a binary grid to a terminal; use -o FILE or a pipe");
    if (kind != 'v' && strcmp(out, "-")) cli_check_output(&c, out);
    const char *in = c.inputs[0];
    double t0 = cli_now();
    cg_mesh m;
    cli_read(&c, in, &m);
    cg_voxelize_options o = {0};
    double ext[3];
    double L = cli_mesh_longest_side(&m, ext);
    o.voxel = a.voxel > 0 ? a.voxel : L / (double)a.resolution;
    o.threads = a.threads, o.max_memory = a.max_memory, o.method = a.method;
    cg_voxelize_method used = CG_VOXELIZE_AUTO;
    o.used = &used;
    if (!(o.voxel > 0)) {
        cli_error(&c, "%s: the mesh has no extent: give --voxel", in);
        return CG_EXIT_INPUT;
    }
    if (kind != 'v') {
        /* the dense grid from the bounding box (a voxel more per side than
         * the surface can reach), refused before the work is done */
        double n = 1, D = 0;
        for (int k = 0; k < 3; k++) {
            double dk = floor(ext[k] / o.voxel) + 2;
            n *= dk, D = fmax(D, dk);
        }
        if (kind == 'b') n = D * D * D;
        if (n > (double)CG_VOXEL_DENSE_MAX) {
            cli_error(&c, "a dense %s grid of about %.0f voxels (%.2f GiB) is over the limit of %llu; lower "
                          "--resolution or write .vdb",
                      kind == 'b' ? "binvox" : "nrrd", n, n / 1073741824.0, (unsigned long long)CG_VOXEL_DENSE_MAX);
            return CG_EXIT_USAGE;
        }
    }
    cg_volume v;
    cg_volume_init(&v, o.voxel, 0, CG_VOL_FOG);
    cg_error err = {0};
    cg_result r = a.mode == 's' ? cg_voxelize_solid(&m, &o, &v, &err) : cg_voxelize_surface(&m, &o, &v, &err);
    cg_mesh_free(&m);
    if (r) {
        cli_error(&c, "%s: %s", in, err.msg);
        /* the memory estimate's refusal is the command line's fault */
        if (r == CG_ERR_INVALID && strstr(err.msg, "GiB")) return CG_EXIT_USAGE;
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    int32_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
    uint64_t occupied = cg_voxel_count(&v, lo, hi);
    if (kind == 'v') {
        cli_write_volume(&c, &v);
    } else {
        /* refuse before a byte is written: a dense grid of billions of
         * voxels is a mistake in --resolution, not a file anyone wants */
        uint64_t n = kind == 'b' ? cg_binvox_voxels(&v) : cg_nrrd_voxels(&v);
        if (n > CG_VOXEL_DENSE_MAX) {
            cli_error(&c, "a dense %s grid of %llu voxels (%.2f GiB) is over the limit of %llu; lower --resolution or "
                          "write .vdb",
                      kind == 'b' ? "binvox" : "nrrd", (unsigned long long)n, (double)n / 1073741824.0,
                      (unsigned long long)CG_VOXEL_DENSE_MAX);
            return CG_EXIT_USAGE;
        }
        cg_out f;
        cli_out_open(&c, out, &f);
        r = kind == 'b' ? cg_write_binvox(&v, f.f, &err) : cg_write_nrrd(&v, f.f, &err);
        if (r) {
            cli_out_abort(&f);
            cli_error(&c, "%s", err.msg);
            return CG_EXIT_OUTPUT;
        }
        if (cli_out_commit(&c, &f) != CG_EXIT_OK) return CG_EXIT_OUTPUT;
    }
    double secs = cli_now() - t0;
    uint64_t dims[3];
    for (int k = 0; k < 3; k++) dims[k] = occupied ? (uint64_t)((int64_t)hi[k] - lo[k] + 1) : 0;
    cg_volume_stats st;
    cg_volume_stats_compute(&v, &st);
    if (c.json) {
        FILE *f = strcmp(out, "-") ? stdout : stderr;
        fprintf(f,
                "{\"mode\": \"%s\", \"method\": \"%s\", \"voxel_size\": %.9g, \"resolution\": %lu, \"occupied_voxels\": %llu, "
                "\"dims\": [%llu, %llu, %llu], \"index_min\": [%d, %d, %d], \"active_voxels\": %llu, "
                "\"seconds\": %.3f}\n",
                a.mode == 's' ? "solid" : "surface", method_name(a.mode, used), o.voxel, a.resolution,
                (unsigned long long)occupied,
                (unsigned long long)dims[0], (unsigned long long)dims[1], (unsigned long long)dims[2], lo[0], lo[1],
                lo[2], (unsigned long long)st.active_voxels, secs);
    } else if (!c.quiet) {
        fprintf(stderr, "%s: %s (%s), voxel %.6g, %llu voxels occupied in a %llu x %llu x %llu box, %.3f s\n",
                c.prog, a.mode == 's' ? "solid" : "surface", method_name(a.mode, used), o.voxel, (unsigned long long)occupied, (unsigned long long)dims[0],
                (unsigned long long)dims[1], (unsigned long long)dims[2], secs);
    }
    cg_volume_free(&v);
    if (!occupied) {
        cli_error(&c, "%s: no voxel occupied", in);
        return CG_EXIT_DEFECTS;
    }
    return CG_EXIT_OK;
}
