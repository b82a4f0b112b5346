/* cg-info - counts, bounding box, area, volume, components, genus and
 * manifold/closed/oriented status of a mesh.  Report logic is in lib/topo/cg_report.c. */
#include "cli.h"
#include "cg_report.h"

#include <string.h>

static const char usage[] =
    "Usage: cg-info [options] [FILE...]\n"
    "Print counts, bounding box, area, volume, components, genus and the\n"
    "manifold / closed / oriented status of each mesh (stdin when no FILE).\n"
    "With --json, print the cg.report/1 schema (an array when several files).\n";

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    cli_parse(&c, argc, argv, NULL, NULL);
    int n = c.ninputs ? c.ninputs : 1, status = CG_EXIT_OK;
    if (c.json && n > 1) fputs("[\n", stdout);
    for (int i = 0; i < n; i++) {
        const char *path = c.ninputs ? c.inputs[i] : "-";
        cg_mesh m;
        cg_error err = {0};
        cg_report r;
        /* a NaN or Inf vertex is a defect to report, not a reason to refuse */
        cg_read_options ropt = cli_read_options(&c);
        ropt.allow_nonfinite = 1;
        if (cli_load(&c, path, &ropt, &m, &err) != CG_OK) {
            cli_error(&c, "%s", err.msg);
            status = CG_EXIT_INPUT;
            continue;
        }
        cg_report_options ro = {0};
        if (cg_report_compute(&m, &ro, &r, &err) != CG_OK) {
            cli_error(&c, "%s: %s", path, err.msg);
            cg_mesh_free(&m);
            status = CG_EXIT_INPUT;
            continue;
        }
        const char *name = strcmp(path, "-") ? path : "<stdin>";
        if (c.json) {
            if (n > 1 && i > 0) fputs(",\n", stdout);
            cg_report_print_json(&r, name, stdout);
        } else {
            cg_report_print_text(&r, name, 0, stdout);
        }
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    if (c.json && n > 1) fputs("]\n", stdout);
    return status;
}
