/* cg-check - the full defect report; exit 1 when a mesh has defects, 0 when
 * clean, 3 when one cannot be read.  --json lists offending element indices.
 * --self-intersections adds CGAL's intersecting face pairs (bridge/cgal/cg_cgal.h);
 * the report itself comes from lib/, so its output is spliced. */
#include "cli.h"
#include "cg_report.h"
#ifdef CG_HAVE_CGAL_BRIDGE
#include "cg_cgal.h"
#endif

#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-check [options] [FILE...]\n"
    "Report the defects of each mesh (stdin when no FILE): boundary edges and\n"
    "loops, non-manifold edges and vertices, orientation conflicts, degenerate\n"
    "and duplicate faces, duplicate and unreferenced vertices, components.\n"
    "Exit status 0 when every mesh is clean, 1 when one has defects, 3 when\n"
    "one cannot be read.  --json prints the cg.report/1 schema with the index\n"
    "lists of offending elements (an array when several files).\n"
    "  --self-intersections  also count pairs of intersecting faces (CGAL)\n";

static int on_option(cli *c, int argc, char **argv, int i, void *user) {
    (void)c, (void)argc;
    if (strcmp(argv[i], "--self-intersections")) return 0;
    *(int *)user = 1;
    return 1;
}

/* The report, printed to memory so the self-intersections can be added. */
static void print(const cli *c, const cg_report *r, const char *name, int si, uint64_t n,
                  const cg_index_list *l) {
    char *s = NULL, *p;
    size_t len = 0;
    FILE *f = open_memstream(&s, &len);
    if (!f) { cli_error(c, "out of memory"); exit(CG_EXIT_OUTPUT); }
    if (c->json) cg_report_print_json(r, name, f);
    else cg_report_print_text(r, name, 1, f);
    fclose(f);
    if (!si) { fputs(s, stdout); free(s); return; }
    if (c->json) { /* count before "defects", the list last inside it */
        p = strstr(s, ",\n  \"defects\": {");
        size_t cut = p ? (size_t)(p - s) : len - 3, tail = len - 7;
        fwrite(s, 1, cut, stdout);
        printf(",\n  \"self_intersections\": %llu", (unsigned long long)n);
        if (!p) fputs(",\n  \"defects\": {", stdout);
        fwrite(s + cut, 1, p ? tail - cut : 0, stdout);
        printf("%s\n    \"self_intersecting_faces\": [", p ? "," : "");
        for (uint32_t k = 0; l && k < l->n; k++) printf("%s[%u,%u]", k ? "," : "", l->idx[2 * k], l->idx[2 * k + 1]);
        fputs("]\n  }\n}\n", stdout);
    } else {
        p = n ? strstr(s, ": no defects found\n") : NULL;
        if (!p) fputs(s, stdout); /* else the report saw nothing, but there is a defect */
        if (n) printf("%s: %llu self-intersecting face pairs\n", name, (unsigned long long)n);
    }
    free(s);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    int si = 0;
    cli_parse(&c, argc, argv, on_option, &si);
#ifndef CG_HAVE_CGAL_BRIDGE
    if (si) return cli_usage_error(&c, "--self-intersections needs the CGAL bridge (built without it)");
#endif
    int n = c.ninputs ? c.ninputs : 1, defects = 0, unreadable = 0;
    if (c.json && n > 1) fputs("[\n", stdout);
    for (int i = 0; i < n; i++) {
        const char *path = c.ninputs ? c.inputs[i] : "-";
        const char *name = strcmp(path, "-") ? path : "<stdin>";
        cg_mesh m;
        cg_error err = {0};
        cg_report r;
        /* a NaN or Inf vertex is a defect to report, not a reason to refuse */
        cg_read_options ropt = cli_read_options(&c);
        ropt.allow_nonfinite = 1;
        if (cli_load(&c, path, &ropt, &m, &err) != CG_OK) {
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
        uint64_t nsi = 0;
        cg_index_list pairs = {0, NULL};
#ifdef CG_HAVE_CGAL_BRIDGE
        if (si && cg_cgal_self_intersections(&m, 0, &nsi, c.json ? &pairs : NULL, &err) != CG_OK) {
            cli_error(&c, "%s: %s", name, err.msg);
            cg_report_free(&r);
            cg_mesh_free(&m);
            unreadable = 1;
            continue;
        }
#endif
        if (cg_report_has_defects(&r) || nsi) defects = 1;
        if (c.json && n > 1 && i > 0) fputs(",\n", stdout);
        print(&c, &r, name, si, nsi, &pairs);
        free(pairs.idx);
        cg_report_free(&r);
        cg_mesh_free(&m);
    }
    if (c.json && n > 1) fputs("]\n", stdout);
    return unreadable ? CG_EXIT_INPUT : defects ? CG_EXIT_DEFECTS : CG_EXIT_OK;
}
