/* cg-convert - any supported mesh format to any other, file or pipe; and
 * volumes between .vdb and .cgv (the volume stream). */
#include "cli.h"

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
    "  --no-normals, --no-uvs, --no-colors   drop those attributes\n";

static int options(cli *c, int argc, char **argv, int i, void *user) {
    (void)c; (void)argc;
    cg_write_options *o = user;
    const char *a = argv[i];
    if (!strcmp(a, "--ascii")) o->ascii = 1;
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
    cg_write_options wo = {0};
    cli_parse(&c, argc, argv, options, &wo);
    if (c.ninputs > 1) cli_usage_error(&c, "one input at a time (got %d)", c.ninputs);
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
