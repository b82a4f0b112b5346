/* cg-scene - scene graphs (lib/scene/cg_sg.h): list a glTF node tree,
 * flatten it, extract one node's subtree, build a scene of instances. */
#include "cli.h"
#include "cg_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
    "Usage: cg-scene list    [FILE] [--exact] [--json]\n"
    "       cg-scene flatten [FILE] [-o OUT]\n"
    "       cg-scene extract NAME [FILE] [--local] [-o OUT]\n"
    "       cg-scene instance MESH [--into SCENE] INSTANCE... [-o OUT.glb]\n"
    "Scene graphs: glTF nodes with names, transforms, children and meshes\n"
    "shared between nodes.  Any other mesh file is a scene of one node.\n"
    "  list      the node tree, one line per visit (a node under two parents is\n"
    "            listed under each): name, mesh, world bounding box of the\n"
    "            node's mesh and of its subtree (--exact: from every vertex;\n"
    "            default: the mapped corners of each mesh's box)\n"
    "  flatten   one mesh, every instance in world space (normals by the\n"
    "            inverse transpose, faces flipped under mirrors); a group per\n"
    "            instance named after its node\n"
    "  extract   the subtree of node NAME (a name, or #N for node N) as one\n"
    "            mesh in world space (its first path from a root); --local:\n"
    "            in the node's own frame (its transform not applied)\n"
    "  instance  a scene placing MESH (any mesh file, flattened first) once\n"
    "            per instance; written to glTF it is stored once.  An instance\n"
    "            is --at X,Y,Z followed by any of\n"
    "              --rotate DEG,AX,AY,AZ   counter-clockwise about the axis\n"
    "              --scale S | SX,SY,SZ\n"
    "              --name NAME             (default: MESH's name and a number)\n"
    "            or --array N,DX,DY,DZ: N instances at k*(DX,DY,DZ), k = 0..N-1.\n"
    "            --into SCENE adds them to SCENE's roots (glTF keeps its nodes)\n"
    "Output: glTF (-o *.glb|*.gltf, -f glb|gltf) keeps the nodes; any other\n"
    "format gets the flattened mesh.  Prints counts on stderr (--json: a JSON\n"
    "line; for list, the tree on stdout).\n";

typedef struct inst {
    double t[3], r[4], s[3];
    const char *name;
} inst;

typedef struct args {
    int exact, local;
    const char *into;
    inst *v;
    uint32_t n, cap;
} args;

/* k comma-separated finite numbers (k2 also accepted when nonzero); returns the count or 0 */
static int numbers(const char *s, double *out, int k, int k2) {
    int n = 0;
    const char *p = s;
    while (n < (k > k2 ? k : k2)) {
        char *end;
        double d = strtod(p, &end);
        if (end == p || !isfinite(d)) return 0;
        out[n++] = d;
        if (*end == 0) break;
        if (*end != ',') return 0;
        p = end + 1;
    }
    if (p[0] && strchr(p, ',')) return 0; /* too many */
    return n == k || n == k2 ? n : 0;
}

static inst *add_inst(cli *c, args *a) {
    if (a->n == a->cap) {
        uint32_t nc = a->cap ? 2 * a->cap : 16;
        inst *v = realloc(a->v, nc * sizeof *v);
        if (!v) { cli_error(c, "out of memory"); exit(CG_EXIT_OUTPUT); }
        a->v = v, a->cap = nc;
    }
    inst *in = &a->v[a->n++];
    memset(in, 0, sizeof *in);
    in->r[3] = 1, in->s[0] = in->s[1] = in->s[2] = 1;
    return in;
}

static int options(cli *c, int argc, char **argv, int i, void *user) {
    args *a = user;
    const char *s = argv[i];
    if (!strcmp(s, "--exact")) return a->exact = 1, 1;
    if (!strcmp(s, "--local")) return a->local = 1, 1;
    static const char *const with_value[] = {"--at", "--rotate", "--scale", "--name", "--array", "--into", NULL};
    int known = 0;
    for (int k = 0; with_value[k]; k++) known |= !strcmp(s, with_value[k]);
    if (!known) return 0;
    if (i + 1 >= argc) return cli_error(c, "option %s needs a value", s), -1;
    const char *v = argv[i + 1];
    double d[4];
    if (!strcmp(s, "--into")) {
        a->into = v;
    } else if (!strcmp(s, "--at")) {
        if (!numbers(v, d, 3, 0)) return cli_error(c, "--at: '%s': want X,Y,Z", v), -1;
        memcpy(add_inst(c, a)->t, d, 3 * sizeof *d);
    } else if (!strcmp(s, "--array")) {
        if (!numbers(v, d, 4, 0) || d[0] < 1 || d[0] > 1e6 || d[0] != floor(d[0]))
            return cli_error(c, "--array: '%s': want N,DX,DY,DZ with N a count from 1 to 1000000", v), -1;
        for (int k = 0; k < (int)d[0]; k++) {
            inst *in = add_inst(c, a);
            in->t[0] = k * d[1], in->t[1] = k * d[2], in->t[2] = k * d[3];
        }
    } else {
        if (!a->n) return cli_error(c, "%s: give --at X,Y,Z (or --array) first: %s belongs to an instance", s, s), -1;
        inst *in = &a->v[a->n - 1];
        if (!strcmp(s, "--name")) {
            in->name = v;
        } else if (!strcmp(s, "--scale")) {
            int n = numbers(v, d, 1, 3);
            if (!n) return cli_error(c, "--scale: '%s': want S or SX,SY,SZ", v), -1;
            for (int k = 0; k < 3; k++) in->s[k] = d[n == 1 ? 0 : k];
            if (in->s[0] == 0 || in->s[1] == 0 || in->s[2] == 0)
                return cli_error(c, "--scale: '%s': singular (a zero scale)", v), -1;
        } else { /* --rotate */
            if (!numbers(v, d, 4, 0)) return cli_error(c, "--rotate: '%s': want DEG,AX,AY,AZ", v), -1;
            double l = sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]), h = d[0] * M_PI / 360;
            if (!(l > 0)) return cli_error(c, "--rotate: '%s': the axis is zero", v), -1;
            double q[4] = {d[1] / l * sin(h), d[2] / l * sin(h), d[3] / l * sin(h), cos(h)};
            /* compose with an earlier --rotate of this instance: q * r (the new one after) */
            const double *r = in->r;
            double o[4] = {q[3] * r[0] + q[0] * r[3] + q[1] * r[2] - q[2] * r[1],
                           q[3] * r[1] - q[0] * r[2] + q[1] * r[3] + q[2] * r[0],
                           q[3] * r[2] + q[0] * r[1] - q[1] * r[0] + q[2] * r[3],
                           q[3] * r[3] - q[0] * r[0] - q[1] * r[1] - q[2] * r[2]};
            memcpy(in->r, o, sizeof o);
        }
    }
    return 2;
}

static FILE *report_stream(const cli *c) {
    return (!c->output || !strcmp(c->output, "-")) ? stderr : stdout; /* stdout may carry the mesh */
}

static void json_box(FILE *f, const double *b) {
    if (!(b[0] <= b[3])) { fputs("null", f); return; }
    fprintf(f, "{\"min\": [%.9g, %.9g, %.9g], \"max\": [%.9g, %.9g, %.9g]}", b[0], b[1], b[2], b[3], b[4], b[5]);
}

static void text_box(FILE *f, const double *b) {
    if (!(b[0] <= b[3])) { fputs("-", f); return; }
    fprintf(f, "[%.6g %.6g %.6g]..[%.6g %.6g %.6g]", b[0], b[1], b[2], b[3], b[4], b[5]);
}

static int do_list(cli *c, const args *a, cg_sg *s, const char *src) {
    cg_error err = {0};
    cg_sg_instance *w;
    uint32_t n;
    if (cg_sg_walk(s, CG_SG_NONE, NULL, &w, &n, &err) != CG_OK) {
        cli_error(c, "%s: %s", src, err.msg);
        return CG_EXIT_INPUT;
    }
    double *box = malloc((6 * (size_t)n + 6) * sizeof *box), *sub = malloc((6 * (size_t)n + 6) * sizeof *sub);
    if (!box || !sub) { cli_error(c, "out of memory"); return CG_EXIT_OUTPUT; }
    cg_sg_boxes(s, w, n, a->exact, box, sub);
    uint32_t ninst = cg_sg_count_instances(s, w, n);
    double all[6] = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < n; i++)
        if (w[i].parent == CG_SG_NONE)
            for (int k = 0; k < 3; k++) all[k] = fmin(all[k], sub[6 * i + k]), all[3 + k] = fmax(all[3 + k], sub[6 * i + 3 + k]);
    uint64_t nt = 0;
    for (uint32_t i = 0; i < n; i++) if (w[i].mesh != CG_SG_NONE) nt += s->meshes[w[i].mesh].nf;
    if (c->json) {
        printf("{\"source\": ");
        cg_json_string(stdout, src);
        printf(", \"nodes\": %u, \"meshes\": %u, \"roots\": [", s->nnodes, s->nmeshes);
        for (uint32_t k = 0; k < s->nroots; k++) printf("%s%u", k ? ", " : "", s->roots[k]);
        printf("], \"visits\": %u, \"instances\": %u, \"faces\": %llu, \"bbox\": ", n, ninst, (unsigned long long)nt);
        json_box(stdout, all);
        printf(", \"exact\": %s, \"tree\": [", a->exact ? "true" : "false");
        for (uint32_t i = 0; i < n; i++) {
            const cg_sg_node *nd = &s->nodes[w[i].node];
            printf("%s\n  {\"node\": %u, \"name\": ", i ? "," : "", w[i].node);
            cg_json_string(stdout, nd->name);
            printf(", \"depth\": %u, \"parent\": ", w[i].depth);
            if (w[i].parent == CG_SG_NONE) printf("null");
            else printf("%u", w[i].parent);
            printf(", \"mesh\": ");
            if (w[i].mesh == CG_SG_NONE) printf("null");
            else printf("%u", w[i].mesh);
            printf(", \"world\": [");
            for (int r = 0; r < 4; r++)
                for (int k = 0; k < 4; k++) printf("%s%.17g", r || k ? ", " : "", CG_MAT4_AT(w[i].world, r, k));
            printf("], \"bbox\": ");
            json_box(stdout, box + 6 * i);
            printf(", \"subtree_bbox\": ");
            json_box(stdout, sub + 6 * i);
            putchar('}');
        }
        printf("],\n \"mesh_list\": [");
        for (uint32_t m = 0; m < s->nmeshes; m++) {
            uint32_t users = 0;
            for (uint32_t i = 0; i < n; i++) users += w[i].mesh == m;
            printf("%s{\"id\": %u, \"name\": ", m ? ", " : "", m);
            cg_json_string(stdout, s->mesh_names[m]);
            printf(", \"vertices\": %u, \"faces\": %u, \"instances\": %u}", s->meshes[m].nv, s->meshes[m].nf, users);
        }
        printf("]}\n");
    } else {
        printf("%s: %u nodes, %u meshes, %u instances, %llu faces; bbox ", src, s->nnodes, s->nmeshes, ninst,
               (unsigned long long)nt);
        text_box(stdout, all);
        putchar('\n');
        for (uint32_t i = 0; i < n; i++) {
            const cg_sg_node *nd = &s->nodes[w[i].node];
            printf("%*s#%u %s", 2 * (int)w[i].depth, "", w[i].node, nd->name ? nd->name : "(unnamed)");
            if (w[i].mesh != CG_SG_NONE) {
                const char *mn = s->mesh_names[w[i].mesh];
                printf("  mesh %u%s%s%s (%u faces) ", w[i].mesh, mn ? " '" : "", mn ? mn : "", mn ? "'" : "",
                       s->meshes[w[i].mesh].nf);
                text_box(stdout, box + 6 * i);
            }
            if (s->nodes[w[i].node].nchildren) {
                printf("  subtree ");
                text_box(stdout, sub + 6 * i);
            }
            putchar('\n');
        }
    }
    free(w), free(box), free(sub);
    return CG_EXIT_OK;
}

static void report(const cli *c, const char *what, uint32_t ninst, const cg_mesh *m, double secs) {
    if (c->json)
        fprintf(report_stream(c), "{\"command\": \"%s\", \"instances\": %u, \"vertices\": %u, \"faces\": %u, "
                                  "\"seconds\": %.3f}\n", what, ninst, m->nv, m->nf, secs);
    else if (!c->quiet)
        fprintf(stderr, "%s %s: %u instances, %u vertices, %u faces, %.3f s\n", c->prog, what, ninst, m->nv, m->nf,
                secs);
}

int main(int argc, char **argv) {
    cli c = {.usage = usage};
    args a = {0};
    cli_parse(&c, argc, argv, options, &a);
    if (c.ninputs < 1) cli_usage_error(&c, "give a subcommand: list, flatten, extract or instance");
    const char *cmd = c.inputs[0];
    double t0 = cli_now();
    cg_error err = {0};
    int is_list = !strcmp(cmd, "list"), is_flat = !strcmp(cmd, "flatten"), is_ext = !strcmp(cmd, "extract"),
        is_inst = !strcmp(cmd, "instance");
    if (!is_list && !is_flat && !is_ext && !is_inst)
        cli_usage_error(&c, "unknown subcommand '%s' (list, flatten, extract, instance)", cmd);
    if (!is_inst && (a.n || a.into)) cli_usage_error(&c, "--at, --array, --rotate, --scale, --name, --into belong to instance");
    if (!is_list && a.exact) cli_usage_error(&c, "--exact belongs to list");
    if (!is_ext && a.local) cli_usage_error(&c, "--local belongs to extract");
    int need = is_ext || is_inst ? 2 : 1; /* words before the input */
    if (c.ninputs > need + (is_inst ? 0 : 1)) cli_usage_error(&c, "too many arguments for %s", cmd);
    if (is_ext && c.ninputs < 2) cli_usage_error(&c, "extract: give the node's NAME (or #N)");
    if (is_inst && c.ninputs < 2) cli_usage_error(&c, "instance: give the MESH to place");
    if (is_inst && !a.n) cli_usage_error(&c, "instance: give at least one --at X,Y,Z (or --array N,DX,DY,DZ)");
    const char *in = is_inst ? c.inputs[1] : c.ninputs > need ? c.inputs[need] : "-";
    const char *src = strcmp(in, "-") ? in : "<stdin>";
    cg_sg s;

    if (is_inst) {
        cg_mesh m;
        cli_read(&c, in, &m);
        char *label = cli_file_label(in);
        if (a.into) cli_read_scene(&c, a.into, &s, NULL);
        else cg_sg_init(&s);
        uint32_t mi, first = s.nnodes;
        cg_result r = cg_sg_add_mesh(&s, &m, label, &mi, &err);
        for (uint32_t k = 0; k < a.n && r == CG_OK; k++) {
            char nm[300];
            uint32_t id;
            if (!a.v[k].name) snprintf(nm, sizeof nm, "%s.%u", label ? label : "mesh", k);
            r = cg_sg_add_node(&s, a.v[k].name ? a.v[k].name : nm, mi, &id, &err);
            if (r == CG_OK) r = cg_sg_set_trs(&s, id, a.v[k].t, a.v[k].r, a.v[k].s, &err);
            if (r == CG_OK) r = cg_sg_add_root(&s, id, &err);
        }
        free(label);
        cg_mesh_free(&m);
        if (r != CG_OK) { cli_error(&c, "%s", err.msg); return CG_EXIT_OUTPUT; }
        cli_write_scene(&c, &s, NULL);
        uint32_t nf = 0;
        for (uint32_t k = first; k < s.nnodes; k++) nf += s.meshes[mi].nf;
        if (c.json)
            fprintf(report_stream(&c), "{\"command\": \"instance\", \"instances\": %u, \"nodes\": %u, \"meshes\": %u, "
                                       "\"faces\": %u, \"seconds\": %.3f}\n", a.n, s.nnodes, s.nmeshes, nf, cli_now() - t0);
        else if (!c.quiet)
            fprintf(stderr, "%s instance: %u instances of %u faces, %u nodes, %u meshes, %.3f s\n", c.prog, a.n,
                    s.meshes[mi].nf, s.nnodes, s.nmeshes, cli_now() - t0);
        cg_sg_free(&s);
        free(a.v);
        return CG_EXIT_OK;
    }

    cli_read_scene(&c, in, &s, NULL);
    if (is_list) {
        int rc = do_list(&c, &a, &s, src);
        cg_sg_free(&s);
        return rc;
    }
    uint32_t from = CG_SG_NONE;
    cg_mat4 base = cg_mat4_identity();
    cg_sg_instance *w = NULL;
    uint32_t n = 0;
    if (is_ext) {
        from = cg_sg_find(&s, c.inputs[1]);
        if (from == CG_SG_NONE) {
            cli_error(&c, "%s: no node named '%s' (%u nodes; #N names node N)", src, c.inputs[1], s.nnodes);
            return CG_EXIT_INPUT;
        }
        if (a.local) {
            cg_sg_set_matrix(&s, from, &base); /* the node's own transform is not applied */
        } else { /* the node's first visit from the roots gives its parent's world transform */
            if (cg_sg_walk(&s, CG_SG_NONE, NULL, &w, &n, &err) != CG_OK) {
                cli_error(&c, "%s: %s", src, err.msg);
                return CG_EXIT_INPUT;
            }
            for (uint32_t i = 0; i < n; i++)
                if (w[i].node == from) {
                    if (w[i].parent != CG_SG_NONE) base = w[w[i].parent].world;
                    break;
                }
            free(w);
        }
    }
    if (cg_sg_walk(&s, from, &base, &w, &n, &err) != CG_OK) {
        cli_error(&c, "%s: %s", src, err.msg);
        return CG_EXIT_INPUT;
    }
    cg_mesh m;
    if (cg_sg_flatten(&s, w, n, 0, &m, &err) != CG_OK) {
        cli_error(&c, "%s: %s", src, err.msg);
        return err.code == CG_ERR_NOMEM ? CG_EXIT_OUTPUT : CG_EXIT_INPUT;
    }
    uint32_t ninst = cg_sg_count_instances(&s, w, n);
    free(w);
    cg_sg_free(&s);
    cli_write(&c, &m, NULL);
    report(&c, cmd, ninst, &m, cli_now() - t0);
    cg_mesh_free(&m);
    return CG_EXIT_OK;
}
