/* cg-distance - sampled Hausdorff, mean and RMS distance between two meshes,
 * absolute and relative to the first mesh's bounding-box diagonal.  The
 * sampling and the tree queries are in lib/surface/cg_distance.c. */
#include "cli.h"
#include "cg_distance.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-distance [options] A B\n"
    "Measure the distance between the surfaces of meshes A and B: points are\n"
    "sampled uniformly by area on each (plus every vertex) and the closest\n"
    "point on the other is found exactly.  Prints the one-sided maxima and\n"
    "means, the symmetric Hausdorff distance, the RMS, and each relative to\n"
    "the bounding-box diagonal of A; and the share of A's (and B's) vertices\n"
    "within --within of the other surface.  One of A and B may be '-' (stdin).\n"
    "\n"
    "  --samples N     area samples on each mesh (default 200000; 0 = vertices only)\n"
    "  --within F      vertex threshold, a fraction of A's diagonal (default 0.01)\n"
    "  --seed N        sampling seed (default fixed: runs repeat exactly)\n"
    "  --no-vertices   area samples only\n"
    "  --inside        also count the vertices beyond --within that lie inside\n"
    "                  the other mesh (meaningful when it is a closed solid)\n"
    "  --threads N     query threads (default 2)\n";

typedef struct opts {
    cg_distance_options d;
} opts;

static int on_option(cli *c, int argc, char **argv, int i, void *user) {
    opts *o = user;
    const char *a = argv[i];
    unsigned long u;
    double x;
    if (!strcmp(a, "--no-vertices")) { o->d.no_vertices = 1; return 1; }
    if (!strcmp(a, "--inside")) { o->d.inside = 1; return 1; }
    if (!strcmp(a, "--samples") || !strcmp(a, "--within") || !strcmp(a, "--seed") || !strcmp(a, "--threads")) {
        if (i + 1 >= argc) return cli_usage_error(c, "option %s needs a value", a), -1;
        const char *v = argv[i + 1];
        if (!strcmp(a, "--within")) {
            if (cli_parse_double(v, &x) || !(x > 0) || !isfinite(x))
                return cli_usage_error(c, "--within needs a positive number, not '%s'", v), -1;
            o->d.within = x;
        } else {
            if (cli_parse_uint(v, &u) || (strcmp(a, "--seed") && u > UINT32_MAX))
                return cli_usage_error(c, "%s needs a whole number, not '%s'", a, v), -1;
            if (!strcmp(a, "--samples")) {
                if (u == 0) o->d.no_samples = 1;
                else o->d.samples = (uint32_t)u;
            } else if (!strcmp(a, "--seed")) {
                o->d.seed = u;
            } else {
                if (u < 1 || u > 8) return cli_usage_error(c, "--threads must be 1 to 8"), -1;
                o->d.threads = (int)u;
            }
        }
        return 2;
    }
    return 0;
}

/* JSON has no infinity: an empty mesh's distances print as null. */
static void jnum(FILE *f, const char *key, double v, int comma) {
    if (isfinite(v)) fprintf(f, "  \"%s\": %.9g%s\n", key, v, comma ? "," : "");
    else fprintf(f, "  \"%s\": null%s\n", key, comma ? "," : "");
}

static void jstr(FILE *f, const char *key, const char *s) {
    fprintf(f, "  \"%s\": \"", key);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\') fprintf(f, "\\%c", ch);
        else if (ch < 0x20) fprintf(f, "\\u%04x", ch);
        else fputc(ch, f);
    }
    fputs("\",\n", f);
}

static double rel(double v, double d) { return d > 0 ? v / d : (v == 0 ? 0 : INFINITY); }

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    opts o = {0};
    cli_parse(&c, argc, argv, on_option, &o);
    if (c.ninputs != 2) cli_usage_error(&c, "need two meshes, A and B (got %d)", c.ninputs);
    if (!strcmp(c.inputs[0], "-") && !strcmp(c.inputs[1], "-"))
        cli_usage_error(&c, "only one of A and B can be stdin");
    cg_mesh a, b;
    cli_read(&c, c.inputs[0], &a);
    cli_read(&c, c.inputs[1], &b);
    cg_distance_result r;
    cg_error err = {0};
    if (cg_distance_meshes(&a, &b, &o.d, &r, &err) != CG_OK) {
        cli_error(&c, "%s", err.msg);
        cg_mesh_free(&a);
        cg_mesh_free(&b);
        return CG_EXIT_INPUT;
    }
    double d = r.diagonal;
    double wab = r.ab.vertices ? (double)r.ab.vertices_within / r.ab.vertices : 1.0;
    double wba = r.ba.vertices ? (double)r.ba.vertices_within / r.ba.vertices : 1.0;
    if (c.json) {
        FILE *f = stdout;
        fputs("{\n", f);
        jstr(f, "a", c.inputs[0]);
        jstr(f, "b", c.inputs[1]);
        jnum(f, "hausdorff", r.hausdorff, 1);
        jnum(f, "max_ab", r.ab.max, 1);
        jnum(f, "max_ba", r.ba.max, 1);
        jnum(f, "mean_ab", r.ab.mean, 1);
        jnum(f, "mean_ba", r.ba.mean, 1);
        jnum(f, "mean", r.mean, 1);
        jnum(f, "rms", r.rms, 1);
        jnum(f, "diagonal", d, 1);
        jnum(f, "diagonal_union", r.diagonal_union, 1);
        jnum(f, "hausdorff_rel", rel(r.hausdorff, d), 1);
        jnum(f, "max_ab_rel", rel(r.ab.max, d), 1);
        jnum(f, "max_ba_rel", rel(r.ba.max, d), 1);
        jnum(f, "mean_ab_rel", rel(r.ab.mean, d), 1);
        jnum(f, "mean_ba_rel", rel(r.ba.mean, d), 1);
        jnum(f, "mean_rel", rel(r.mean, d), 1);
        jnum(f, "rms_rel", rel(r.rms, d), 1);
        jnum(f, "within", r.within, 1);
        jnum(f, "within_rel", rel(r.within, d), 1);
        fprintf(f, "  \"vertices_a\": %u,\n  \"vertices_b\": %u,\n", r.ab.vertices, r.ba.vertices);
        fprintf(f, "  \"vertices_a_within\": %u,\n  \"vertices_b_within\": %u,\n", r.ab.vertices_within,
                r.ba.vertices_within);
        jnum(f, "fraction_a_within", wab, 1);
        jnum(f, "fraction_b_within", wba, 1);
        jnum(f, "area_fraction_a_within", r.ab.samples ? (double)r.ab.samples_within / r.ab.samples : 1.0, 1);
        jnum(f, "area_fraction_b_within", r.ba.samples ? (double)r.ba.samples_within / r.ba.samples : 1.0, 1);
        if (o.d.inside) {
            fprintf(f, "  \"vertices_a_inside\": %u,\n  \"vertices_b_inside\": %u,\n", r.ab.vertices_inside,
                    r.ba.vertices_inside);
            jnum(f, "area_fraction_a_inside", r.ab.samples ? (double)r.ab.samples_inside / r.ab.samples : 0.0, 1);
            jnum(f, "fraction_a_kept", r.ab.vertices ? (double)(r.ab.vertices_within + r.ab.vertices_inside) / r.ab.vertices : 1.0, 1);
        }
        fprintf(f, "  \"samples\": %llu,\n", (unsigned long long)r.ab.samples);
        fprintf(f, "  \"max_ab_at\": [%.9g, %.9g, %.9g],\n", r.ab.max_at[0], r.ab.max_at[1], r.ab.max_at[2]);
        fprintf(f, "  \"max_ba_at\": [%.9g, %.9g, %.9g],\n", r.ba.max_at[0], r.ba.max_at[1], r.ba.max_at[2]);
        jnum(f, "area_a", r.area_a, 1);
        jnum(f, "area_b", r.area_b, 0);
        fputs("}\n", f);
    } else {
        printf("A: %s (%u vertices measured, area %.6g)\n", c.inputs[0], r.ab.vertices, r.area_a);
        printf("B: %s (%u vertices measured, area %.6g)\n", c.inputs[1], r.ba.vertices, r.area_b);
        printf("samples per side: %llu area + vertices; diagonal of A %.6g\n",
               (unsigned long long)r.ab.samples, d);
        printf("%-22s %14s %12s\n", "", "absolute", "of diagonal");
        printf("%-22s %14.6g %11.4f%%\n", "hausdorff", r.hausdorff, 100 * rel(r.hausdorff, d));
        printf("%-22s %14.6g %11.4f%%\n", "max A->B", r.ab.max, 100 * rel(r.ab.max, d));
        printf("%-22s %14.6g %11.4f%%\n", "max B->A", r.ba.max, 100 * rel(r.ba.max, d));
        printf("%-22s %14.6g %11.4f%%\n", "mean A->B", r.ab.mean, 100 * rel(r.ab.mean, d));
        printf("%-22s %14.6g %11.4f%%\n", "mean B->A", r.ba.mean, 100 * rel(r.ba.mean, d));
        printf("%-22s %14.6g %11.4f%%\n", "rms", r.rms, 100 * rel(r.rms, d));
        printf("vertices of A within %.6g of B: %u of %u (%.2f%%)\n", r.within, r.ab.vertices_within,
               r.ab.vertices, 100 * wab);
        printf("vertices of B within %.6g of A: %u of %u (%.2f%%)\n", r.within, r.ba.vertices_within,
               r.ba.vertices, 100 * wba);
        if (o.d.inside)
            printf("vertices of A farther but inside B: %u; of B inside A: %u\n", r.ab.vertices_inside,
                   r.ba.vertices_inside);
    }
    cg_mesh_free(&a);
    cg_mesh_free(&b);
    return CG_EXIT_OK;
}
