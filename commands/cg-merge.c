/* cg-merge - meshes concatenated into one file, no boolean (the inputs of
 * cg-csg, scenes of parts).  The library's cg_mesh_concat does the work. */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-merge [options] MESH MESH... [-o OUT]\n"
    "The meshes one after another in one mesh: vertices and faces as they\n"
    "are, nothing welded, nothing cut (for a boolean see cg-csg).  Each input\n"
    "becomes a group named after its file (OBJ g, kept by formats with\n"
    "groups) unless it has groups of its own; materials are merged by name.\n"
    "Normals, uvs and colours are kept when every input has them.\n"
    "  --no-groups   no group per input\n"
    "Prints parts, vertices, faces on stderr (--json: a JSON line).\n";

typedef struct args {
    int no_groups;
} args;

static int options(cli *c, int argc, char **argv, int i, void *user) {
    (void)c, (void)argc;
    args *a = user;
    if (!strcmp(argv[i], "--no-groups")) return a->no_groups = 1, 1;
    return 0;
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a = {0};
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs < 1) cli_usage_error(&c, "give the meshes to merge");
    double t0 = cli_now();
    uint32_t n = (uint32_t)c.ninputs;
    cg_mesh *m = calloc(n, sizeof *m);
    const cg_mesh **parts = calloc(n, sizeof *parts);
    char **labels = calloc(n, sizeof *labels);
    if (!m || !parts || !labels) {
        cli_error(&c, "out of memory");
        return CG_EXIT_OUTPUT;
    }
    for (uint32_t i = 0; i < n; i++) {
        cli_read(&c, c.inputs[i], &m[i]); /* exits on bad input, naming it */
        parts[i] = &m[i];
        if (!(labels[i] = cli_file_label(c.inputs[i]))) {
            cli_error(&c, "out of memory");
            return CG_EXIT_OUTPUT;
        }
    }
    cg_mesh out;
    cg_mesh_init(&out);
    unsigned dropped = 0;
    cg_error err = {0};
    cg_result r = cg_mesh_concat(&out, parts, n, a.no_groups ? NULL : (const char *const *)labels, &dropped, &err);
    for (uint32_t i = 0; i < n; i++) cg_mesh_free(&m[i]), free(labels[i]);
    free(m), free(parts), free(labels);
    if (r) {
        cli_error(&c, "%s", err.msg);
        return r == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    if (dropped && !c.quiet)
        fprintf(stderr, "%s: note: %s%s%s dropped (not every input has them)\n", c.prog,
                dropped & CG_ATTR_NORMAL ? "normals " : "", dropped & CG_ATTR_UV ? "uvs " : "",
                dropped & CG_ATTR_COLOR ? "colours " : "");
    cli_write(&c, &out, NULL);
    double secs = cli_now() - t0;
    if (c.json) {
        FILE *f = (!c.output || !strcmp(c.output, "-")) ? stderr : stdout; /* stdout may carry the mesh */
        fprintf(f, "{\"parts\": %u, \"vertices\": %u, \"faces\": %u, \"groups\": %u, \"materials\": %u, "
                   "\"dropped\": {\"normals\": %s, \"uvs\": %s, \"colors\": %s}, \"seconds\": %.3f}\n",
                n, out.nv, out.nf, out.ngroup_names, out.nmaterial_names, dropped & CG_ATTR_NORMAL ? "true" : "false",
                dropped & CG_ATTR_UV ? "true" : "false", dropped & CG_ATTR_COLOR ? "true" : "false", secs);
    } else if (!c.quiet) {
        fprintf(stderr, "%s: %u parts, %u vertices, %u faces, %.3f s\n", c.prog, n, out.nv, out.nf, secs);
    }
    cg_mesh_free(&out);
    return CG_EXIT_OK;
}
