/* cg_sg_render.c - a scene graph through the rasterizer: a BVH over the
 * instances' world boxes, frustum culling, one render per visible instance
 * into its window, composited by depth.  See cg_sg_render.h. */
#include "cg_sg_render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the mapping of a vertex, as cg_xform_apply rounds it ------------------ */

static void map_f(const cg_mat4 *t, const float *p, float out[3]) {
    double x = p[0], y = p[1], z = p[2];
    for (int r = 0; r < 3; r++)
        out[r] = (float)(CG_MAT4_AT(*t, r, 0) * x + CG_MAT4_AT(*t, r, 1) * y + CG_MAT4_AT(*t, r, 2) * z +
                         CG_MAT4_AT(*t, r, 3));
}

static int placed(const cg_sg *s, const cg_sg_instance *v) { return v->mesh != CG_SG_NONE && s->meshes[v->mesh].nf; }

int cg_sg_bounding_sphere(const cg_sg *s, const cg_sg_instance *w, uint32_t n, double center[3], double *radius) {
    double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    uint64_t cnt = 0;
    for (int pass = 0; pass < 2; pass++) {
        double r2 = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (!placed(s, &w[i])) continue;
            const cg_mesh *m = &s->meshes[w[i].mesh];
            for (uint32_t v = 0; v < m->nv; v++) {
                float q[3];
                map_f(&w[i].world, m->pos + 3 * (size_t)v, q);
                if (!(isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]))) continue;
                if (pass == 0) {
                    for (int k = 0; k < 3; k++) mn[k] = q[k] < mn[k] ? q[k] : mn[k], mx[k] = q[k] > mx[k] ? q[k] : mx[k];
                    cnt++;
                } else {
                    double dx = q[0] - center[0], dy = q[1] - center[1], dz = q[2] - center[2];
                    double d2 = dx * dx + dy * dy + dz * dz;
                    if (d2 > r2) r2 = d2;
                }
            }
        }
        if (pass == 0) {
            if (!cnt) {
                center[0] = center[1] = center[2] = 0, *radius = 1;
                return 0;
            }
            for (int k = 0; k < 3; k++) center[k] = 0.5 * (mn[k] + mx[k]);
        } else {
            *radius = sqrt(r2);
            if (!(*radius > 0)) *radius = 1;
        }
    }
    return 1;
}

/* ---- a BVH over instance boxes --------------------------------------------- */

/* Inner nodes name their children; a leaf holds up to two items. */
typedef struct tnode {
    double lo[3], hi[3];
    uint32_t left, right;  /* inner: children; leaf: left = first item, right = count | LEAF */
} tnode;
#define LEAF 0x80000000u

typedef struct tree {
    tnode *v;
    uint32_t n;
    uint32_t *items;
    const double *box;
} tree;

static uint32_t tbuild(tree *t, uint32_t first, uint32_t count) {
    uint32_t me = t->n++;
    tnode *nd = &t->v[me];
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 3; k++) nd->lo[k] = INFINITY, nd->hi[k] = -INFINITY;
    for (uint32_t i = first; i < first + count; i++) {
        const double *bx = t->box + 6 * (size_t)t->items[i];
        for (int k = 0; k < 3; k++) {
            nd->lo[k] = fmin(nd->lo[k], bx[k]), nd->hi[k] = fmax(nd->hi[k], bx[3 + k]);
            double c = bx[k] + bx[3 + k];
            clo[k] = fmin(clo[k], c), chi[k] = fmax(chi[k], c);
        }
    }
    if (count <= 2) {
        nd->left = first, nd->right = count | LEAF;
        return me;
    }
    int ax = 0;
    for (int k = 1; k < 3; k++)
        if (chi[k] - clo[k] > chi[ax] - clo[ax]) ax = k;
    uint32_t *it = t->items + first; /* insertion sort by centre along ax: stable, deterministic */
    for (uint32_t i = 1; i < count; i++) {
        uint32_t x = it[i], j = i;
        double cx = t->box[6 * (size_t)x + ax] + t->box[6 * (size_t)x + 3 + ax];
        while (j > 0 && t->box[6 * (size_t)it[j - 1] + ax] + t->box[6 * (size_t)it[j - 1] + 3 + ax] > cx)
            it[j] = it[j - 1], j--;
        it[j] = x;
    }
    uint32_t half = count / 2;
    uint32_t l = tbuild(t, first, half), r = tbuild(t, first + half, count - half);
    t->v[me].left = l, t->v[me].right = r;
    return me;
}

/* Frustum planes (a, b, c, d: inside when a x + b y + c z + d >= 0) of clip = M p. */
static void planes(const cg_mat4 *M, double pl[6][4]) {
    for (int k = 0; k < 3; k++)
        for (int sgn = 0; sgn < 2; sgn++)
            for (int c = 0; c < 4; c++)
                pl[2 * k + sgn][c] = CG_MAT4_AT(*M, 3, c) + (sgn ? -1 : 1) * CG_MAT4_AT(*M, k, c);
}

static int box_outside(const double pl[6][4], const double lo[3], const double hi[3]) {
    for (int p = 0; p < 6; p++) {
        double x = pl[p][0] >= 0 ? hi[0] : lo[0], y = pl[p][1] >= 0 ? hi[1] : lo[1], z = pl[p][2] >= 0 ? hi[2] : lo[2];
        if (pl[p][0] * x + pl[p][1] * y + pl[p][2] * z + pl[p][3] < 0) return 1;
    }
    return 0;
}

static void walk_tree(const tree *t, uint32_t k, const double pl[6][4], uint8_t *visible, uint32_t *visited) {
    const tnode *nd = &t->v[k];
    (*visited)++;
    if (box_outside(pl, nd->lo, nd->hi)) return;
    if (nd->right & LEAF) {
        for (uint32_t i = 0; i < (nd->right & ~LEAF); i++) {
            uint32_t it = t->items[nd->left + i];
            const double *bx = t->box + 6 * (size_t)it;
            if (!box_outside(pl, bx, bx + 3)) visible[it] = 1;
        }
        return;
    }
    walk_tree(t, nd->left, pl, visible, visited);
    walk_tree(t, nd->right, pl, visible, visited);
}

/* ---- compositing --------------------------------------------------------------- */

static float to_lin(uint8_t v) {
    float c = v / 255.0f;
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

static uint8_t to_srgb8(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    float s = v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1 / 2.4f) - 0.055f;
    return (uint8_t)lrintf(s * 255.0f);
}

cg_result cg_sg_render(const cg_sg *s, const cg_sg_instance *w, uint32_t n, const cg_camera *cam,
                       const cg_render_options *opt, cg_image *out, cg_sg_render_stats *st, cg_error *err) {
    static const cg_render_options zero;
    cg_sg_render_stats dummy;
    if (!opt) opt = &zero;
    if (!st) st = &dummy;
    memset(st, 0, sizeof *st);
    const int want_depth = out->want_depth;
    if (out->want_normal)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "scene render: the normal image is not made for scenes");
    const int W = opt->width > 0 ? opt->width : 512, H = opt->height > 0 ? opt->height : 512;
    /* the background, and the buffers, from a render of nothing */
    cg_scene empty;
    memset(&empty, 0, sizeof empty);
    empty.model = cg_mat4_identity();
    cg_render_options o = *opt;
    o.width = W, o.height = H;
    cg_result r = cg_render(&empty, cam, &o, out, err);
    out->want_depth = want_depth;
    if (r != CG_OK) return r;
    size_t np = (size_t)W * H;
    float *lin = calloc(3 * np, sizeof *lin), *A = calloc(np, sizeof *A), *D = malloc(np * sizeof *D);
    uint8_t *whole = calloc(np, 1); /* the front contribution covered the pixel whole: its bytes are in out */
    double *box = malloc((6 * (size_t)n + 6) * sizeof *box);
    uint32_t *items = malloc(((size_t)n + 1) * sizeof *items);
    uint8_t *visible = calloc((size_t)n + 1, 1);
    tree t = {calloc(2 * (size_t)n + 2, sizeof(tnode)), 0, items, box};
    cg_image sub;
    memset(&sub, 0, sizeof sub);
    if (!lin || !A || !D || !whole || !box || !items || !visible || !t.v) {
        r = cg_error_set(err, CG_ERR_NOMEM, "scene render: out of memory");
        goto done;
    }
    for (size_t i = 0; i < np; i++) D[i] = INFINITY;
    uint32_t ni = 0;
    for (uint32_t i = 0; i < n; i++) {
        double *b = box + 6 * (size_t)i;
        for (int k = 0; k < 3; k++) b[k] = INFINITY, b[3 + k] = -INFINITY;
        if (!placed(s, &w[i])) continue;
        if (!cg_sg_mesh_box(&s->meshes[w[i].mesh], &w[i].world, 0, b, b + 3)) continue;
        items[ni++] = i;
    }
    st->instances = cg_sg_count_instances(s, w, n);
    cg_mat4 M = cg_mat4_mul(&cam->proj, &cam->view);
    double pl[6][4];
    planes(&M, pl);
    if (ni) {
        tbuild(&t, 0, ni);
        st->bvh_nodes = t.n;
        walk_tree(&t, 0, pl, visible, &st->bvh_visited);
    }
    for (uint32_t i = 0; i < n; i++) {
        if (!placed(s, &w[i])) continue;
        if (!visible[i]) { st->culled++; continue; }
        const cg_mesh *m = &s->meshes[w[i].mesh];
        const double *b = box + 6 * (size_t)i;
        /* the window: the projected box corners, one pixel of margin; behind the eye: everything */
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        int full = 0;
        for (int q = 0; q < 8 && !full; q++) {
            double p[3] = {q & 1 ? b[3] : b[0], q & 2 ? b[4] : b[1], q & 4 ? b[5] : b[2]}, c[4];
            for (int rr = 0; rr < 4; rr++)
                c[rr] = CG_MAT4_AT(M, rr, 0) * p[0] + CG_MAT4_AT(M, rr, 1) * p[1] + CG_MAT4_AT(M, rr, 2) * p[2] +
                        CG_MAT4_AT(M, rr, 3);
            if (!(c[3] > 1e-12)) { full = 1; break; }
            double px = (c[0] / c[3] + 1) * 0.5 * W, py = (1 - c[1] / c[3]) * 0.5 * H;
            x0 = fmin(x0, px), x1 = fmax(x1, px), y0 = fmin(y0, py), y1 = fmax(y1, py);
        }
        int ix0 = 0, ix1 = W, iy0 = 0, iy1 = H;
        if (!full) {
            ix0 = x0 - 1 < 0 ? 0 : x0 - 1 > W ? W : (int)floor(x0 - 1);
            ix1 = x1 + 2 > W ? W : x1 + 2 < 0 ? 0 : (int)ceil(x1 + 1);
            iy0 = y0 - 1 < 0 ? 0 : y0 - 1 > H ? H : (int)floor(y0 - 1);
            iy1 = y1 + 2 > H ? H : y1 + 2 < 0 ? 0 : (int)ceil(y1 + 1);
        }
        if (ix1 <= ix0 || iy1 <= iy0) { st->offscreen++; continue; }
        int sw = ix1 - ix0, sh = iy1 - iy0;
        /* the projection narrowed to the window: NDC [xl, xr] x [yb, yt] -> [-1, 1]^2 */
        double xl = 2.0 * ix0 / W - 1, xr = 2.0 * ix1 / W - 1, yt = 1 - 2.0 * iy0 / H, yb = 1 - 2.0 * iy1 / H;
        double cx = 0.5 * (xl + xr), hx = 0.5 * (xr - xl), cy = 0.5 * (yb + yt), hy = 0.5 * (yt - yb);
        cg_mat4 S = cg_mat4_identity();
        CG_MAT4_AT(S, 0, 0) = 1 / hx, CG_MAT4_AT(S, 0, 3) = -cx / hx;
        CG_MAT4_AT(S, 1, 1) = 1 / hy, CG_MAT4_AT(S, 1, 3) = -cy / hy;
        cg_camera sc = *cam;
        sc.proj = cg_mat4_mul(&S, &cam->proj);
        cg_scene one;
        cg_scene_from_mesh(&one, m);
        one.model = w[i].world;
        cg_render_options so = *opt;
        so.width = sw, so.height = sh;
        so.bg_top[0] = so.bg_top[1] = so.bg_top[2] = 1e-9f; /* black: the coverage alone, premultiplied */
        memcpy(so.bg_bottom, so.bg_top, sizeof so.bg_top);
        sub.want_depth = 1, sub.want_normal = 0;
        if ((r = cg_render(&one, &sc, &so, &sub, err)) != CG_OK) goto done;
        st->drawn++;
        st->triangles += m->nf;
        for (int y = 0; y < sh; y++)
            for (int x = 0; x < sw; x++) {
                size_t si = (size_t)y * sw + x, o2 = (size_t)(iy0 + y) * W + (ix0 + x);
                uint8_t a8 = sub.alpha[si];
                if (!a8) continue;
                float a = a8 / 255.0f, d = sub.depth[si];
                const uint8_t *c8 = sub.rgb + 3 * si;
                float c[3] = {to_lin(c8[0]), to_lin(c8[1]), to_lin(c8[2])};
                if (d < D[o2]) { /* in front */
                    for (int k = 0; k < 3; k++) lin[3 * o2 + k] = c[k] + (1 - a) * lin[3 * o2 + k];
                    A[o2] = a + (1 - a) * A[o2];
                    D[o2] = d;
                    whole[o2] = a8 == 255;
                    if (a8 == 255) memcpy(out->rgb + 3 * o2, c8, 3);
                } else {
                    float rest = 1 - A[o2];
                    for (int k = 0; k < 3; k++) lin[3 * o2 + k] += rest * c[k];
                    A[o2] += rest * a;
                }
            }
        cg_image_free(&sub);
    }
    /* over the background the empty render drew */
    for (size_t i = 0; i < np; i++) {
        if (A[i] <= 0) continue;
        if (!whole[i]) {
            uint8_t *px = out->rgb + 3 * i;
            for (int k = 0; k < 3; k++) px[k] = to_srgb8(lin[3 * i + k] + (1 - A[i]) * to_lin(px[k]));
        }
        float a = A[i] * 255.0f + 0.5f;
        out->alpha[i] = a >= 255 ? 255 : (uint8_t)a;
        if (out->depth) out->depth[i] = D[i];
    }
    out->tris_in = (uint32_t)(st->triangles > UINT32_MAX ? UINT32_MAX : st->triangles);
done:
    cg_image_free(&sub);
    free(lin), free(A), free(D), free(whole), free(box), free(items), free(visible), free(t.v);
    if (r != CG_OK) cg_image_free(out);
    return r;
}
