/* cg_sg.c - the scene graph: building, checking, walking, boxes,
 * flattening.  See cg_sg.h. */
#include "cg_sg.h"
#include "cg_xform.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static cg_result nomem(cg_error *err) { return cg_error_set(err, CG_ERR_NOMEM, "scene: out of memory"); }

/* Grow *p (of *cap elements of size sz) to hold n + 1. */
static int grow(void **p, uint32_t *cap, uint32_t n, size_t sz) {
    if (n < *cap) return 1;
    if (n >= UINT32_MAX / 2) return 0;
    uint32_t c = *cap ? 2 * *cap : 8;
    void *q = realloc(*p, (size_t)c * sz);
    if (!q) return 0;
    *p = q, *cap = c;
    return 1;
}

static char *dup_str(const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

void cg_sg_init(cg_sg *s) { memset(s, 0, sizeof *s); }

void cg_sg_free(cg_sg *s) {
    for (uint32_t i = 0; i < s->nnodes; i++) free(s->nodes[i].name), free(s->nodes[i].children);
    for (uint32_t i = 0; i < s->nmeshes; i++) cg_mesh_free(&s->meshes[i]), free(s->mesh_names[i]);
    free(s->nodes), free(s->meshes), free(s->mesh_names), free(s->roots);
    cg_sg_init(s);
}

cg_result cg_sg_add_mesh(cg_sg *s, cg_mesh *m, const char *name, uint32_t *id, cg_error *err) {
    uint32_t c = s->cmeshes;
    if (!grow((void **)&s->meshes, &c, s->nmeshes, sizeof *s->meshes)) return nomem(err);
    uint32_t c2 = s->cmeshes;
    if (!grow((void **)&s->mesh_names, &c2, s->nmeshes, sizeof *s->mesh_names)) return nomem(err);
    s->cmeshes = c < c2 ? c : c2;
    char *nm = NULL;
    if (name && !(nm = dup_str(name))) return nomem(err);
    cg_mesh_init(&s->meshes[s->nmeshes]);
    cg_mesh_move(&s->meshes[s->nmeshes], m);
    s->mesh_names[s->nmeshes] = nm;
    if (id) *id = s->nmeshes;
    s->nmeshes++;
    return CG_OK;
}

cg_result cg_sg_add_node(cg_sg *s, const char *name, uint32_t mesh, uint32_t *id, cg_error *err) {
    if (mesh != CG_SG_NONE && mesh >= s->nmeshes)
        return cg_error_set(err, CG_ERR_INVALID, "scene: mesh %u out of range (%u meshes)", mesh, s->nmeshes);
    if (!grow((void **)&s->nodes, &s->cnodes, s->nnodes, sizeof *s->nodes)) return nomem(err);
    cg_sg_node *n = &s->nodes[s->nnodes];
    memset(n, 0, sizeof *n);
    if (name && !(n->name = dup_str(name))) return nomem(err);
    n->r[3] = 1;
    n->s[0] = n->s[1] = n->s[2] = 1;
    n->matrix = cg_mat4_identity();
    n->mesh = mesh;
    if (id) *id = s->nnodes;
    s->nnodes++;
    return CG_OK;
}

cg_result cg_sg_add_child(cg_sg *s, uint32_t parent, uint32_t child, cg_error *err) {
    if (parent >= s->nnodes || child >= s->nnodes)
        return cg_error_set(err, CG_ERR_INVALID, "scene: node %u or %u out of range (%u nodes)", parent, child,
                            s->nnodes);
    cg_sg_node *p = &s->nodes[parent];
    if (!grow((void **)&p->children, &p->cchildren, p->nchildren, sizeof *p->children)) return nomem(err);
    p->children[p->nchildren++] = child;
    return CG_OK;
}

cg_result cg_sg_add_root(cg_sg *s, uint32_t node, cg_error *err) {
    if (node >= s->nnodes)
        return cg_error_set(err, CG_ERR_INVALID, "scene: root node %u out of range (%u nodes)", node, s->nnodes);
    if (!grow((void **)&s->roots, &s->croots, s->nroots, sizeof *s->roots)) return nomem(err);
    s->roots[s->nroots++] = node;
    return CG_OK;
}

cg_result cg_sg_set_trs(cg_sg *s, uint32_t node, const double t[3], const double r[4], const double sc[3],
                           cg_error *err) {
    if (node >= s->nnodes) return cg_error_set(err, CG_ERR_INVALID, "scene: node %u out of range", node);
    cg_sg_node *n = &s->nodes[node];
    if (r) {
        double q[4] = {r[0], r[1], r[2], r[3]};
        if (!cg_quat_normalize(q)) return cg_error_set(err, CG_ERR_INVALID, "scene: zero rotation quaternion");
        memcpy(n->r, q, sizeof q);
    }
    if (t) memcpy(n->t, t, sizeof n->t);
    if (sc) memcpy(n->s, sc, sizeof n->s);
    n->has_matrix = 0;
    return CG_OK;
}

void cg_sg_set_matrix(cg_sg *s, uint32_t node, const cg_mat4 *m) {
    if (node >= s->nnodes) return;
    s->nodes[node].matrix = *m;
    s->nodes[node].has_matrix = 1;
}

cg_mat4 cg_sg_local(const cg_sg_node *n) {
    if (n->has_matrix) return n->matrix;
    return cg_mat4_trs(n->t, n->r, n->s);
}

const char *cg_sg_node_label(const cg_sg *s, uint32_t node, char *buf, size_t size) {
    if (node < s->nnodes && s->nodes[node].name)
        snprintf(buf, size, "nodes[%u] '%.80s'", node, s->nodes[node].name);
    else
        snprintf(buf, size, "nodes[%u]", node);
    return buf;
}

uint32_t cg_sg_find(const cg_sg *s, const char *name) {
    for (uint32_t i = 0; i < s->nnodes; i++)
        if (s->nodes[i].name && !strcmp(s->nodes[i].name, name)) return i;
    if (name[0] == '#' && name[1]) {
        char *end;
        unsigned long v = strtoul(name + 1, &end, 10);
        if (!*end && v < s->nnodes) return (uint32_t)v;
    }
    return CG_SG_NONE;
}

/* ---- checking: iterative three-colour DFS over every node ---------------------- */

cg_result cg_sg_check(const cg_sg *s, cg_error *err) {
    char a[128], b[128];
    for (uint32_t i = 0; i < s->nroots; i++)
        if (s->roots[i] >= s->nnodes)
            return cg_error_set(err, CG_ERR_INVALID, "scene: roots[%u]: node %u out of range (%u nodes)", i,
                                s->roots[i], s->nnodes);
    for (uint32_t i = 0; i < s->nnodes; i++) {
        const cg_sg_node *n = &s->nodes[i];
        if (n->mesh != CG_SG_NONE && n->mesh >= s->nmeshes)
            return cg_error_set(err, CG_ERR_INVALID, "%s: mesh %u out of range (%u meshes)",
                                cg_sg_node_label(s, i, a, sizeof a), n->mesh, s->nmeshes);
        for (uint32_t k = 0; k < n->nchildren; k++)
            if (n->children[k] >= s->nnodes)
                return cg_error_set(err, CG_ERR_INVALID, "%s.children[%u]: node %u out of range (%u nodes)",
                                    cg_sg_node_label(s, i, a, sizeof a), k, n->children[k], s->nnodes);
    }
    uint8_t *colour = calloc((size_t)s->nnodes + 1, 1); /* 0 new, 1 on the stack, 2 done */
    uint32_t *stack = malloc(((size_t)s->nnodes + 1) * sizeof *stack), *next = malloc(((size_t)s->nnodes + 1) * sizeof *next);
    cg_result r = CG_OK;
    if (!colour || !stack || !next) r = nomem(err);
    for (uint32_t start = 0; r == CG_OK && start < s->nnodes; start++) {
        if (colour[start]) continue;
        uint32_t sp = 0;
        stack[sp] = start, next[sp] = 0, sp++, colour[start] = 1;
        while (sp && r == CG_OK) {
            uint32_t v = stack[sp - 1];
            const cg_sg_node *n = &s->nodes[v];
            if (next[sp - 1] == n->nchildren) {
                colour[v] = 2, sp--;
                continue;
            }
            uint32_t c = n->children[next[sp - 1]++];
            if (colour[c] == 1)
                r = cg_error_set(err, CG_ERR_INVALID, "%s: cycle: the node is its own descendant (through %s)",
                                 cg_sg_node_label(s, c, a, sizeof a), cg_sg_node_label(s, v, b, sizeof b));
            else if (!colour[c]) {
                colour[c] = 1, stack[sp] = c, next[sp] = 0, sp++;
                if (sp > CG_SG_MAX_DEPTH)
                    r = cg_error_set(err, CG_ERR_INVALID, "%s: node hierarchy deeper than %d",
                                     cg_sg_node_label(s, c, a, sizeof a), CG_SG_MAX_DEPTH);
            }
        }
    }
    free(colour), free(stack), free(next);
    return r;
}

/* ---- walking -------------------------------------------------------------------- */

typedef struct walker {
    const cg_sg *s;
    cg_sg_instance *v;
    uint32_t n, cap;
    uint8_t *on_path;
    cg_error *err;
} walker;

static cg_result visit(walker *W, uint32_t node, const cg_mat4 *parent_world, uint32_t parent, uint32_t depth) {
    const cg_sg *s = W->s;
    char a[128];
    if (node >= s->nnodes)
        return cg_error_set(W->err, CG_ERR_INVALID, "scene: node %u out of range (%u nodes)", node, s->nnodes);
    if (W->on_path[node])
        return cg_error_set(W->err, CG_ERR_INVALID, "%s: cycle: the node is its own ancestor",
                            cg_sg_node_label(s, node, a, sizeof a));
    if (depth >= CG_SG_MAX_DEPTH)
        return cg_error_set(W->err, CG_ERR_INVALID, "%s: node hierarchy deeper than %d",
                            cg_sg_node_label(s, node, a, sizeof a), CG_SG_MAX_DEPTH);
    if (W->n >= CG_SG_MAX_VISITS)
        return cg_error_set(W->err, CG_ERR_UNSUPPORTED, "%s: more than %u node instances",
                            cg_sg_node_label(s, node, a, sizeof a), CG_SG_MAX_VISITS);
    const cg_sg_node *n = &s->nodes[node];
    if (n->mesh != CG_SG_NONE && n->mesh >= s->nmeshes)
        return cg_error_set(W->err, CG_ERR_INVALID, "%s: mesh %u out of range (%u meshes)",
                            cg_sg_node_label(s, node, a, sizeof a), n->mesh, s->nmeshes);
    if (!grow((void **)&W->v, &W->cap, W->n, sizeof *W->v)) return nomem(W->err);
    uint32_t me = W->n++;
    cg_mat4 local = cg_sg_local(n);
    cg_sg_instance *in = &W->v[me];
    in->world = parent_world ? cg_mat4_mul(parent_world, &local) : local;
    in->node = node, in->mesh = n->mesh, in->parent = parent, in->depth = depth;
    W->on_path[node] = 1;
    cg_result r = CG_OK;
    for (uint32_t k = 0; k < n->nchildren && r == CG_OK; k++) {
        cg_mat4 w = W->v[me].world; /* W->v may move */
        r = visit(W, n->children[k], &w, me, depth + 1);
    }
    W->on_path[node] = 0;
    return r;
}

cg_result cg_sg_walk(const cg_sg *s, uint32_t from, const cg_mat4 *base, cg_sg_instance **out, uint32_t *n,
                        cg_error *err) {
    walker W = {s, NULL, 0, 0, calloc((size_t)s->nnodes + 1, 1), err};
    *out = NULL, *n = 0;
    if (!W.on_path) return nomem(err);
    cg_result r = CG_OK;
    if (from != CG_SG_NONE) {
        r = visit(&W, from, base, CG_SG_NONE, 0);
    } else {
        for (uint32_t i = 0; i < s->nroots && r == CG_OK; i++) r = visit(&W, s->roots[i], NULL, CG_SG_NONE, 0);
    }
    free(W.on_path);
    if (r != CG_OK) {
        free(W.v);
        return r;
    }
    *out = W.v, *n = W.n;
    return CG_OK;
}

uint32_t cg_sg_count_instances(const cg_sg *s, const cg_sg_instance *w, uint32_t n) {
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++)
        if (w[i].mesh != CG_SG_NONE && s->meshes[w[i].mesh].nf) k++;
    return k;
}

/* ---- boxes ---------------------------------------------------------------------- */

int cg_sg_mesh_box(const cg_mesh *m, const cg_mat4 *world, int exact, double min[3], double max[3]) {
    if (exact) return cg_xform_bbox(m, world, 1, min, max) > 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint32_t cnt = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const float *p = m->pos + 3 * v;
        if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) continue;
        for (int a = 0; a < 3; a++) lo[a] = fmin(lo[a], p[a]), hi[a] = fmax(hi[a], p[a]);
        cnt++;
    }
    if (!cnt) return 0;
    double l[3] = {INFINITY, INFINITY, INFINITY}, h[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; c++) {
        double p[3] = {c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]}, q[3];
        cg_mat4_apply_point(world, p, q, 1);
        for (int a = 0; a < 3; a++) l[a] = fmin(l[a], q[a]), h[a] = fmax(h[a], q[a]);
    }
    memcpy(min, l, sizeof l), memcpy(max, h, sizeof h);
    return 1;
}

void cg_sg_boxes(const cg_sg *s, const cg_sg_instance *w, uint32_t n, int exact, double *box,
                    double *subtree) {
    for (uint32_t i = 0; i < n; i++) {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        if (w[i].mesh != CG_SG_NONE) cg_sg_mesh_box(&s->meshes[w[i].mesh], &w[i].world, exact, lo, hi);
        if (box) memcpy(box + 6 * i, lo, sizeof lo), memcpy(box + 6 * i + 3, hi, sizeof hi);
        if (subtree) memcpy(subtree + 6 * i, lo, sizeof lo), memcpy(subtree + 6 * i + 3, hi, sizeof hi);
    }
    if (!subtree) return;
    /* a visit's parent comes before it: fold children into parents from the back */
    for (uint32_t i = n; i-- > 0;) {
        uint32_t p = w[i].parent;
        if (p == CG_SG_NONE) continue;
        for (int a = 0; a < 3; a++) {
            subtree[6 * p + a] = fmin(subtree[6 * p + a], subtree[6 * i + a]);
            subtree[6 * p + 3 + a] = fmax(subtree[6 * p + 3 + a], subtree[6 * i + 3 + a]);
        }
    }
}

/* ---- flattening ------------------------------------------------------------------- */

cg_result cg_sg_flatten(const cg_sg *s, const cg_sg_instance *w, uint32_t n, unsigned nthreads,
                           cg_mesh *out, cg_error *err) {
    cg_mesh_init(out);
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++)
        if (w[i].mesh != CG_SG_NONE && s->meshes[w[i].mesh].nf) k++;
    if (!k) return CG_OK;
    cg_mesh *parts = calloc(k, sizeof *parts);
    const cg_mesh **pp = calloc(k, sizeof *pp);
    char **labels = calloc(k, sizeof *labels);
    cg_result r = CG_OK;
    if (!parts || !pp || !labels) r = nomem(err);
    uint32_t j = 0;
    for (uint32_t i = 0; i < n && r == CG_OK; i++) {
        if (w[i].mesh == CG_SG_NONE || !s->meshes[w[i].mesh].nf) continue;
        cg_mesh_init(&parts[j]);
        const cg_sg_node *nd = &s->nodes[w[i].node];
        char buf[32];
        if (!nd->name) snprintf(buf, sizeof buf, "node%u", w[i].node);
        labels[j] = dup_str(nd->name ? nd->name : buf);
        pp[j] = &parts[j];
        j++;
        if (!labels[j - 1]) { r = nomem(err); break; }
        if ((r = cg_mesh_copy(&parts[j - 1], &s->meshes[w[i].mesh], err)) != CG_OK) break;
        r = cg_xform_apply(&parts[j - 1], &w[i].world, nthreads, NULL, err);
        if (r != CG_OK) {
            char a[128], msg[sizeof err->msg];
            snprintf(msg, sizeof msg, "%s", err ? err->msg : "");
            r = cg_error_set(err, r, "%s: %s", cg_sg_node_label(s, w[i].node, a, sizeof a), msg);
        }
    }
    if (r == CG_OK) r = cg_mesh_concat(out, pp, k, (const char *const *)labels, NULL, err);
    for (uint32_t i = 0; i < j; i++) cg_mesh_free(&parts[i]), free(labels[i]);
    free(parts), free(pp), free(labels);
    if (r != CG_OK) cg_mesh_free(out);
    return r;
}
