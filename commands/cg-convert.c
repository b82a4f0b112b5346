/* cg-convert - any supported mesh format to any other, file or pipe; and
 * volumes between .vdb and .cgv (the volume stream). */
#include "cli.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-convert [options] [IN] [-o OUT]\n"
    "Convert a mesh between formats.  The input format is found from its\n"
    "bytes, the output format from OUT's extension or -f; to stdout the\n"
    "default is binary little-endian PLY, the stream format of cg pipes.\n"
    "glTF to glTF (.glb, .gltf) keeps the scene's nodes, names, transforms\n"
    "and shared meshes; to any other format the scene is flattened.\n"
    "A volume (.vdb, .cgv) converts to a volume: the format from OUT's\n"
    "extension or -f cgv|vdb; to stdout the cg volume stream.\n"
    "  --formats      list the format drivers and exit\n"
    "  --ascii        text variant of PLY/STL\n"
    "  --big-endian   big-endian binary PLY\n"
    "  --no-normals, --no-uvs, --no-colors   drop those attributes\n"
    "Draco (the Draco bridge): -f drc or OUT.drc writes a .drc file; --draco\n"
    "writes glb/gltf with KHR_draco_mesh_compression.  Settings as\n"
    "draco_encoder's, defaults in brackets:\n"
    "  --draco        compress the glTF primitive with Draco\n"
    "  --draco-qp N   position quantisation bits, 0..30, 0 = exact floats [11]\n"
    "  --draco-qn N   normal bits, 0 or 2..30 [8]\n"
    "  --draco-qt N   uv bits, 0..30 [10]\n"
    "  --draco-qc N   colour bits, 0..30 [8]; 8-bit colours are kept exact\n"
    "  --draco-cl N   compression level 0..10, draco_encoder's -cl [7]\n"
    "  --draco-speed N  Draco's encoding speed 0..10, the same as --draco-cl 10-N\n"
    "  --draco-method sequential|edgebreaker  [Draco's choice: edgebreaker,\n"
    "                 sequential at level 0]\n";

typedef struct convert_args {
    cg_write_options wo;
    const char *draco_opt; /* the first --draco-* setting given, for the check that it applies */
} convert_args;

/* --draco-* N: an integer in lo..hi (and not skip), or exit 2 naming the option. */
static int draco_int(cli *c, const char *opt, const char *v, long lo, long hi, long skip) {
    char *end;
    errno = 0;
    long n = strtol(v, &end, 10);
    if (!*v || *end || errno || n < lo || n > hi || n == skip) {
        if (skip >= lo)
            cli_usage_error(c, "%s: '%s' is not an integer in %ld..%ld other than %ld", opt, v, lo, hi, skip);
        cli_usage_error(c, "%s: '%s' is not an integer in %ld..%ld", opt, v, lo, hi);
    }
    return (int)n;
}

static int options(cli *c, int argc, char **argv, int i, void *user) {
    convert_args *ca = user;
    cg_write_options *o = &ca->wo;
    cg_draco_settings *ds = &o->draco_settings;
    const char *a = argv[i];
    if (!strncmp(a, "--draco-", 8)) {
        static const char *const names[] = {"--draco-qp", "--draco-qn", "--draco-qt", "--draco-qc", "--draco-cl",
                                            "--draco-speed", "--draco-method"};
        int k = -1;
        for (int j = 0; j < (int)(sizeof names / sizeof names[0]); j++)
            if (!strcmp(a, names[j])) k = j;
        if (k < 0) return 0;
        if (i + 1 >= argc) cli_usage_error(c, "option %s needs a value", a);
        const char *v = argv[i + 1];
        if (!ca->draco_opt) ca->draco_opt = names[k];
        int n;
        switch (k) {
        case 0: n = draco_int(c, a, v, 0, 30, -1), ds->qp = n ? n : CG_DRACO_NONE; break;
        case 1: n = draco_int(c, a, v, 0, 30, 1), ds->qn = n ? n : CG_DRACO_NONE; break;
        case 2: n = draco_int(c, a, v, 0, 30, -1), ds->qt = n ? n : CG_DRACO_NONE; break;
        case 3: n = draco_int(c, a, v, 0, 30, -1), ds->qc = n ? n : CG_DRACO_NONE; break;
        case 4: n = draco_int(c, a, v, 0, 10, -1), ds->level = n ? n : CG_DRACO_NONE; break;
        case 5: n = 10 - draco_int(c, a, v, 0, 10, -1), ds->level = n ? n : CG_DRACO_NONE; break;
        default:
            if (!strcmp(v, "sequential")) ds->method = CG_DRACO_SEQUENTIAL;
            else if (!strcmp(v, "edgebreaker")) ds->method = CG_DRACO_EDGEBREAKER;
            else cli_usage_error(c, "%s: '%s' is neither sequential nor edgebreaker", a, v);
        }
        return 2;
    }
    if (!strcmp(a, "--draco")) o->draco = 1;
    else if (!strcmp(a, "--ascii")) o->ascii = 1;
    else if (!strcmp(a, "--big-endian")) o->big_endian = 1;
    else if (!strcmp(a, "--no-normals")) o->no_normals = 1;
    else if (!strcmp(a, "--no-uvs")) o->no_uvs = 1;
    else if (!strcmp(a, "--no-colors") || !strcmp(a, "--no-colours")) o->no_colors = 1;
    else if (!strcmp(a, "--formats")) {
        for (const cg_format *f = cg_formats(); f->name; f++)
            printf("%-5s  .%-14s %s\n", f->name, f->extensions, f->description);
        printf("%-5s  .%-14s %s\n", "cgv", "cgv", "cg volume stream (volumes)");
        printf("%-5s  .%-14s %s\n", "vdb", "vdb", "OpenVDB float grid (volumes; needs the OpenVDB bridge)");
        exit(CG_EXIT_OK);
    } else return 0;
    return 1;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    convert_args ca = {.wo = {0}};
    cli_parse(&c, argc, argv, options, &ca);
    cg_write_options wo = ca.wo;
    if (c.ninputs > 1) cli_usage_error(&c, "one input at a time (got %d)", c.ninputs);
    /* Draco settings apply to Draco output only: said, not ignored */
    const char *out = c.output && strcmp(c.output, "-") ? c.output : NULL;
    const cg_format *of = c.format ? cg_format_by_name(c.format) : out ? cg_format_by_path(out) : NULL;
    int drc = of && !strcmp(of->name, "drc"), gltf = of && (!strcmp(of->name, "glb") || !strcmp(of->name, "gltf"));
    if (wo.draco && !gltf)
        cli_usage_error(&c, "--draco compresses glb/gltf output (%s); a .drc file is -f drc or -o NAME.drc",
                        of ? of->name : "stdout: ply");
    if (ca.draco_opt && !drc && !wo.draco)
        cli_usage_error(&c, "%s: the output is not Draco (use -f drc, -o NAME.drc, or --draco with glb/gltf)",
                        ca.draco_opt);
    const char *in = c.ninputs ? c.inputs[0] : "-";
    if (!c.in_format && cli_is_volume(&c, in)) {
        cg_volume v;
        cli_read_volume(&c, in, &v);
        cli_write_volume(&c, &v);
        cg_volume_free(&v);
        return CG_EXIT_OK;
    }
    if (cli_output_is_gltf(&c)) { /* glTF to glTF keeps the nodes (cg_sg_io.h) */
        cg_sg s;
        int from_gltf;
        cli_read_scene(&c, in, &s, &from_gltf);
        if (from_gltf) {
            cli_write_scene(&c, &s, &wo);
        } else { /* any other input: the one-mesh writer, as before */
            cg_mesh m;
            cg_mesh_init(&m);
            cg_mesh_move(&m, &s.meshes[0]);
            cli_write(&c, &m, &wo);
            cg_mesh_free(&m);
        }
        cg_sg_free(&s);
        return CG_EXIT_OK;
    }
    cg_mesh m;
    cli_read(&c, in, &m);
    cli_write(&c, &m, &wo);
    cg_mesh_free(&m);
    return CG_EXIT_OK;
}
