/* cg-info - counts, bounding box, area, volume, components, genus and
 * manifold/closed/oriented status of a mesh.  Report logic is in lib/topo/cg_report.c.
 * Given a volume (.vdb, .cgv, the volume stream), its voxel size, bounds,
 * counts, memory and value range (cg_volume_stats). */
#include "cli.h"
#include "cg_report.h"
#include "cg_tet.h"

#include <string.h>

static const char usage[] =
    "Usage: cg-info [options] [FILE...]\n"
    "Print counts, bounding box, area, volume, components, genus and the\n"
    "manifold / closed / oriented status of each mesh (stdin when no FILE),\n"
    "and its level: point cloud, wireframe (OBJ l lines, PLY edges), surface, solid.\n"
    "With --json, print the cg.report/1 schema (an array when several files).\n"
    "A volume (.vdb, .cgv or the volume stream) is described instead: voxel\n"
    "size, bounds, active voxels, leaves, nodes, tiles, memory, value range\n"
    "(--json: the cg.volume/1 schema, \"kind\": \"volume\").\n"
    "A tet mesh (.vtu, .msh, .node, .ele) is described by its points, tets,\n"
    "boundary faces, volume and quality (--json: \"kind\": \"tetmesh\").\n";

static void print_triple(FILE *f, const char *open, const double x[3], const char *close) {
    fprintf(f, "%s%.9g %.9g %.9g%s", open, x[0], x[1], x[2], close);
}

/* The world position of index ijk's voxel centre. */
static void centre(const cg_volume *v, const int32_t ijk[3], double w[3]) {
    double x[3] = {ijk[0], ijk[1], ijk[2]};
    cg_volume_index_to_world(v, x, w);
}

static void volume_text(const cg_volume *v, const char *name, FILE *f) {
    cg_volume_stats s;
    cg_volume_stats_compute(v, &s);
    fprintf(f, "source                 %s\n", name);
    fprintf(f, "kind                   volume\n");
    fprintf(f, "grid                   %s (%s)\n", v->name, cg_vol_class_name(v->grid_class));
    fprintf(f, "voxel size             %.9g\n", v->voxel);
    print_triple(f, "origin                 [", v->origin, "]\n");
    fprintf(f, "background             %.9g\n", v->background);
    fprintf(f, "active voxels          %llu\n", (unsigned long long)s.active_voxels);
    fprintf(f, "interior voxels        %llu\n", (unsigned long long)s.interior_voxels);
    fprintf(f, "leaves                 %u\n", s.leaves);
    fprintf(f, "nodes                  %u\n", s.nodes);
    fprintf(f, "tiles                  %u\n", s.tiles);
    fprintf(f, "bytes                  %llu (%.2f per active voxel)\n", (unsigned long long)s.bytes,
            s.bytes_per_active);
    if (!s.active_voxels) {
        fprintf(f, "bbox                   none (no active voxel)\n");
        return;
    }
    fprintf(f, "index bbox             [%d %d %d] - [%d %d %d]\n", s.active_min[0], s.active_min[1],
            s.active_min[2], s.active_max[0], s.active_max[1], s.active_max[2]);
    double lo[3], hi[3];
    centre(v, s.active_min, lo);
    centre(v, s.active_max, hi);
    print_triple(f, "bbox                   [", lo, "]");
    print_triple(f, " - [", hi, "]\n");
    fprintf(f, "value range            %.9g .. %.9g\n", s.value_min, s.value_max);
}

static void json_triple(FILE *f, const char *key, const double x[3]) {
    fprintf(f, ",\n  \"%s\": [%.17g, %.17g, %.17g]", key, x[0], x[1], x[2]);
}

static void volume_json(const cg_volume *v, const char *name, FILE *f) {
    cg_volume_stats s;
    cg_volume_stats_compute(v, &s);
    fputs("{\n  \"schema\": \"cg.volume/1\",\n  \"source\": ", f);
    cg_json_string(f, name);
    fputs(",\n  \"kind\": \"volume\",\n  \"grid\": ", f);
    cg_json_string(f, v->name);
    fprintf(f, ",\n  \"class\": \"%s\",\n  \"voxel_size\": %.17g", cg_vol_class_name(v->grid_class), v->voxel);
    json_triple(f, "origin", v->origin);
    fprintf(f, ",\n  \"background\": %.9g,\n  \"active_voxels\": %llu,\n  \"interior_voxels\": %llu,\n"
               "  \"leaves\": %u,\n  \"nodes\": %u,\n  \"tiles\": %u,\n  \"bytes\": %llu,\n"
               "  \"bytes_per_active_voxel\": %.6g",
            v->background, (unsigned long long)s.active_voxels, (unsigned long long)s.interior_voxels, s.leaves,
            s.nodes, s.tiles, (unsigned long long)s.bytes, s.bytes_per_active);
    if (s.active_voxels) {
        double lo[3], hi[3];
        centre(v, s.active_min, lo);
        centre(v, s.active_max, hi);
        fprintf(f, ",\n  \"index_min\": [%d, %d, %d],\n  \"index_max\": [%d, %d, %d]", s.active_min[0],
                s.active_min[1], s.active_min[2], s.active_max[0], s.active_max[1], s.active_max[2]);
        json_triple(f, "bbox_min", lo);
        json_triple(f, "bbox_max", hi);
        fprintf(f, ",\n  \"value_min\": %.9g,\n  \"value_max\": %.9g", s.value_min, s.value_max);
    } else {
        fputs(",\n  \"index_min\": null,\n  \"index_max\": null,\n  \"bbox_min\": null,\n  \"bbox_max\": null,\n"
              "  \"value_min\": null,\n  \"value_max\": null", f);
    }
    fputs("\n}\n", f);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    cli_parse(&c, argc, argv, NULL, NULL);
    int n = c.ninputs ? c.ninputs : 1, status = CG_EXIT_OK;
    if (c.json && n > 1) fputs("[\n", stdout);
    for (int i = 0; i < n; i++) {
        const char *path = c.ninputs ? c.inputs[i] : "-";
        cg_error err = {0};
        cg_report r;
        /* a NaN or Inf vertex is a defect to report, not a reason to refuse */
        cg_read_options ropt = cli_read_options(&c);
        ropt.allow_nonfinite = 1;
        if (!c.in_format && cg_tet_format_by_path(path) != CG_TETFMT_NONE) {
            /* a tet mesh: its counts, volume and quality (cg_tet.h) */
            cg_tetmesh t;
            cg_tet_quality q;
            if (cg_tet_read_file(path, &t, &err) != CG_OK || cg_tet_quality_compute(&t, &q, &err) != CG_OK) {
                cli_error(&c, "%s", err.msg);
                status = CG_EXIT_INPUT;
                continue;
            }
            if (c.json) {
                if (n > 1 && i > 0) fputs(",\n", stdout);
                fputs("{\"schema\": \"cg.tetmesh/1\", \"source\": ", stdout);
                cg_json_string(stdout, path);
                fputs(", \"kind\": \"tetmesh\", \"quality\": ", stdout);
                cg_tet_quality_print_json(&q, stdout);
                fputs("}\n", stdout);
            } else {
                cg_tet_quality_print_text(&q, path, stdout);
            }
            cg_tetmesh_free(&t);
            continue;
        }
        cli_input in;
        if (cli_load_any(&c, path, &ropt, &in, &err) != CG_OK) {
            cli_error(&c, "%s", err.msg);
            status = CG_EXIT_INPUT;
            continue;
        }
        const char *name = strcmp(path, "-") ? path : "<stdin>";
        if (in.is_volume) {
            if (c.json && n > 1 && i > 0) fputs(",\n", stdout);
            if (c.json) volume_json(&in.vol, name, stdout);
            else volume_text(&in.vol, name, stdout);
            cli_input_free(&in);
            continue;
        }
        cg_mesh m = in.mesh;
        cg_report_options ro = {0};
        if (cg_report_compute(&m, &ro, &r, &err) != CG_OK) {
            cli_error(&c, "%s: %s", path, err.msg);
            cg_mesh_free(&m);
            status = CG_EXIT_INPUT;
            continue;
        }
        if (!r.triangles) r.line_segments = cli_line_segments(&c, path); /* a wireframe, or points alone */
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
