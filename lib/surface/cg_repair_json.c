/* cg_repair_json.c - cg.repair/1: a repair log as one JSON line, and the
 * same outcome as a fixed record (cg_repair_json.h). */
#include "cg_repair_json.h"

#include "cg_report.h" /* cg_json_string */

#include <math.h>
#include <string.h>

/* A number, or null when it is not finite (NaN/Inf inputs): JSON has no NaN. */
static void json_num(FILE *f, const char *key, double x) {
    if (isfinite(x)) fprintf(f, ",\"%s\":%.9g", key, x);
    else fprintf(f, ",\"%s\":null", key);
}

/* The defect counts of a report: the compact subset of cg.report/1 the
 * repair log has always carried (area and volume with %.9g). */
static void json_counts(FILE *f, const cg_report *r) {
    fprintf(f,
            "{\"vertices\":%u,\"faces\":%u,\"triangles\":%u,\"boundary_edges\":%llu,\"boundary_loops\":%llu,"
            "\"nonmanifold_edges\":%llu,\"nonmanifold_vertices\":%llu,\"orientation_conflicts\":%llu,"
            "\"degenerate_faces\":%u,\"duplicate_faces\":%u,\"unreferenced_vertices\":%u,\"components\":%u,"
            "\"closed_components\":%u,\"closed\":%s,\"oriented\":%s,\"manifold\":%s",
            r->vertices, r->faces, r->triangles, (unsigned long long)r->boundary_edges,
            (unsigned long long)r->boundary_loops, (unsigned long long)r->nonmanifold_edges,
            (unsigned long long)r->nonmanifold_vertices, (unsigned long long)r->orientation_conflicts,
            r->degenerate_faces, r->duplicate_faces, r->unreferenced_vertices, r->components, r->closed_components,
            r->closed ? "true" : "false", r->oriented ? "true" : "false", r->manifold ? "true" : "false");
    json_num(f, "area", r->area);
    json_num(f, "volume", r->volume);
    fputc('}', f);
}

void cg_repair_log_print_json(const cg_repair_log *lg, const char *file, const char *output, const char *result,
                              const char *error, double seconds, FILE *f) {
    fputs("{\"schema\":\"" CG_REPAIR_SCHEMA "\",\"file\":", f);
    cg_json_string(f, file);
    fputs(",\"output\":", f);
    cg_json_string(f, output); /* NULL: null */
    fputs(",\"result\":", f);
    cg_json_string(f, result ? result : "failed");
    if (error) {
        fputs(",\"error\":", f);
        cg_json_string(f, error);
    }
    fprintf(f, ",\"seconds\":%.4f", seconds);
    if (lg) {
        json_num(f, "area_kept", lg->area_before > 0 && isfinite(lg->area_before) ? lg->area_after / lg->area_before
                                 : isfinite(lg->area_before)                       ? 1.0
                                                                                   : NAN);
        fputs(",\"before\":", f);
        json_counts(f, &lg->before);
        fputs(",\"after\":", f);
        json_counts(f, &lg->after);
        fputs(",\"steps\":[", f);
        for (int s = 0; s < CG_REPAIR_NSTEPS; s++) {
            const cg_repair_step *st = &lg->step[s];
            fprintf(f, "%s{\"name\":", s ? "," : "");
            cg_json_string(f, st->name);
            fprintf(f, ",\"ran\":%s,\"changed\":%llu,\"seconds\":%.4f,\"detail\":", st->ran ? "true" : "false",
                    (unsigned long long)st->changed, st->seconds);
            cg_json_string(f, st->detail);
            fputc('}', f);
        }
        fputc(']', f);
        fprintf(f,
                ",\"holes_filled\":%u,\"self_intersections_checked\":%s,\"self_intersections_before\":%llu,"
                "\"self_intersections_after\":%llu",
                lg->fill.filled, lg->selfint_checked ? "true" : "false", (unsigned long long)lg->selfint_before,
                (unsigned long long)lg->selfint_after);
    }
    fputs("}\n", f);
}

static void copy_cut(char *dst, size_t n, const char *src) {
    size_t k = src ? strlen(src) : 0;
    if (k >= n) k = n - 1;
    if (k) memcpy(dst, src, k);
    dst[k] = 0;
}

void cg_repair_summary_set(cg_repair_summary *s, const cg_repair_log *lg, const char *result, const char *error) {
    memset(s, 0, sizeof *s);
    s->magic = CG_REPAIR_SUMMARY_MAGIC;
    if (lg) {
        s->have_log = 1;
        s->faces_before = lg->before.faces;
        s->faces_after = lg->after.faces;
        s->holes_filled = lg->fill.filled;
    }
    copy_cut(s->result, sizeof s->result, result ? result : "failed");
    copy_cut(s->error, sizeof s->error, error);
}

int cg_repair_summary_get(cg_repair_summary *s, const void *buf, size_t n) {
    if (!buf || n < sizeof *s) return 0;
    memcpy(s, buf, sizeof *s);
    if (s->magic != CG_REPAIR_SUMMARY_MAGIC) return 0;
    s->result[sizeof s->result - 1] = 0;
    s->error[sizeof s->error - 1] = 0;
    return 1;
}
