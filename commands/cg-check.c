/* cg-check - the full defect report; exit 1 when a mesh has defects, 0 when
 * clean, 3 when one cannot be read.  --json lists offending element indices. */
#include "cli.h"
#include "cg_report.h"

#include <string.h>

static const char usage[] =
    "Usage: cg-check [options] [FILE...]\n"
    "Report the defects of each mesh (stdin when no FILE): boundary edges and\n"
    "loops, non-manifold edges and vertices, orientation conflicts, degenerate\n"
    "and duplicate faces, duplicate and unreferenced vertices, components.\n"
    "Exit status 0 when every mesh is clean, 1 when one has defects, 3 when\n"
    "one cannot be read.  --json prints the cg.report/1 schema with the index\n"
    "lists of offending elements (an array when several files).\n";

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    cli_parse(&c, argc, argv, NULL, NULL);
    int n = c.ninputs ? c.ninputs : 1, defects = 0, unreadable = 0;
    if (c.json && n > 1) fputs("[\n", stdout);
    for (int i = 0; i < n; i++) {
        const char *path = c.ninputs ? c.inputs[i] : "-";
        const char *name = strcmp(path, "-") ? path : "<stdin>";
        cg_mesh m;
        cg_error err = {0};
        cg_report r;
        if (cg_read_file(path, c.in_format, &m, &err) != CG_OK) {
            cli_error(&c, "%s", err.msg);
            unreadable = 1;
            continue;
        }
        cg_report_options ro = {.keep_lists = c.json};
        if (cg_report_compute(&m, &ro, &r, &err) != CG_OK) {
            cli_error(&c, "%s: %s", name, err.msg);
            cg_mesh_free(&m);
            unreadable = 1;
            continue;
        }
        if (cg_report_has_defects(&r)) defects = 1;
        if (c.json) {
            if (n > 1 && i > 0) fputs(",\n", stdout);
            cg_report_print_json(&r, name, stdout);
        } else {
            cg_report_print_text(&r, name, 1, stdout);
        }
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    if (c.json && n > 1) fputs("]\n", stdout);
    return unreadable ? CG_EXIT_INPUT : defects ? CG_EXIT_DEFECTS : CG_EXIT_OK;
}
