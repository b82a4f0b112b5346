/* cg-render - preview meshes and volumes as PNG with the shared rasterizer
 * (lib/render/cg_raster.h).  Frames each mesh by its bounding sphere; --grid
 * lays several meshes or views out as a labelled contact sheet; --defects
 * draws boundary and non-manifold edges and non-manifold vertices over the
 * shaded surface.  A volume input (.cgv, .vdb, a volume stream on stdin) is
 * sphere-traced in the same picture (cg_scene_volume); --volume adds
 * volumes to every picture, so a mesh and a volume share camera, light and
 * depth buffer. */
#include "cli.h"
#include "cg_geom.h"
#include "cg_io.h"
#include "cg_obj_lines.h"
#include "cg_png.h"
#include "cg_raster.h"
#include "cg_render_sheet.h"
#include "cg_tet.h"
#include "cg_report.h"
#include "cg_sg_render.h"
#include "cg_volume.h"
#include "cg_volume_io.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <malloc.h>
#include <stdint.h>
#include <sys/mman.h>
#endif

static const char usage[] =
    "Usage: cg-render [options] [FILE...] -o OUT.png\n"
    "Render a shaded preview of each mesh or volume (stdin when no FILE) as a PNG,\n"
    "framed automatically by its bounding sphere.  Several files (or views) with\n"
    "--grid make a contact sheet labelled with file name and face count.\n"
    "Volumes (.cgv, .vdb, a volume stream) are ray-marched at their iso-surface.\n"
    "\n"
    "  --volume FILE       also draw this volume in every picture (repeatable, up\n"
    "                      to 8; with no FILE the volumes alone, no stdin read)\n"
    "  --iso V             surface value of volumes (default: 0 for level sets,\n"
    "                      half a voxel for unsigned distance, half the largest\n"
    "                      value for fog)\n"
    "  --volume-color C    base colour of volumes (default: the material's)\n"
    "  --size WxH          image size (default 1024x1024; per cell with --grid: 512x512)\n"
    "  --view NAME         front back left right top bottom iso (repeatable: with\n"
    "                      --grid one cell per view)\n"
    "  --azimuth DEG       camera azimuth around the up axis (default 30)\n"
    "  --elevation DEG     camera elevation (default 20)\n"
    "  --up y|z            the mesh's up axis (default y)\n"
    "  --ortho             orthographic projection\n"
    "  --fov DEG           vertical field of view (default 30)\n"
    "  --zoom F            magnify the framed view F times about its centre (default 1)\n"
    "  --shading NAME      blinn (default), flat, lambert, phong, cook-torrance, normals\n"
    "  --material SPEC     KEY=VALUE list, comma separated: color=#rrggbb or a name\n"
    "                      (clay, gold, copper, silver, steel, plastic), roughness=R,\n"
    "                      metalness=M, ior=N, specular=S\n"
    "  --color C           base colour, #rrggbb (shortcut for --material color=C)\n"
    "  --wireframe         draw the triangle edges over the surface\n"
    "  --lines FILE.obj    draw the OBJ's line elements over it (cg-octree --cells)\n"
    "  --background C      #rrggbb, gradient (default), white, black, grey\n"
    "  --transparent       RGBA output, transparent background\n"
    "  --grid              contact sheet of all inputs and views\n"
    "  --columns N         columns of the contact sheet (default: about square)\n"
    "  --no-labels         no labels in --grid cells\n"
    "  --defects           boundary edges red, non-manifold edges magenta,\n"
    "                      non-manifold vertices yellow\n"
    "  --cull              cull back faces (default: two-sided lighting)\n"
    "  --no-vertex-colors  ignore vertex colours\n"
    "  --samples N         supersampling N x N per pixel, 1..4 (default 2)\n"
    "  --threads N         rendering threads (default 2)\n"
    "  --depth FILE        also write the depth image (near white, far dark) as PNG\n"
    "  --normals FILE      also write the view-space normal image as PNG\n"
    "  --compression L     zlib level 0..9 (default 1: fast)\n"
    "  --clip NX,NY,NZ,D   cut away what lies where NX*x+NY*y+NZ*z > D: faces whose\n"
    "                      centroid is there are dropped; a tet mesh (.vtu, .msh,\n"
    "                      .node, .ele) shows the boundary of its kept tets whole\n"
    "                      (a crinkle clip: the inner tets become visible)\n"
    "  --stats             print timings to stderr\n"
    "A tet mesh without --clip is drawn as its boundary.\n"
    "A glTF scene with several nodes or instanced meshes is drawn as a scene:\n"
    "instances outside the view are culled (a BVH over their world boxes), the\n"
    "others drawn once each from the shared mesh (--json: the counts).\n";

#define MAX_VIEWS 16
#define MAX_VOLUMES 8
typedef struct opts {
    int w, h, size_set;
    const char *views[MAX_VIEWS];
    int nviews;
    double az, el, fov, zoom;
    int az_set, el_set;
    int zup, ortho, grid, columns, no_labels, defects, stats, level, transparent;
    const char *depth_path, *normal_path;
    cg_render_options ro;
    int bg_set;
    double ms_prep; /* normals, defect report, framing */
    const char *vol_paths[MAX_VOLUMES]; /* --volume */
    int nvol_paths;
    float iso, vol_color[3];
    int iso_set;
    double clip[4]; /* --clip */
    int clip_set;
    cg_obj_lines cells; /* --lines FILE.obj: e.g. cg-octree --cells */
} opts;

static int parse_hex_color(const char *s, float out[3]) {
    if (*s == '#') s++;
    if (strlen(s) != 6) return -1;
    for (int k = 0; k < 6; k++)
        if (!isxdigit((unsigned char)s[k])) return -1;
    unsigned long v = strtoul(s, NULL, 16);
    out[0] = ((v >> 16) & 255) / 255.0f, out[1] = ((v >> 8) & 255) / 255.0f, out[2] = (v & 255) / 255.0f;
    return 0;
}

static int parse_color(const char *s, float out[3]) {
    static const struct { const char *name; float c[3]; } names[] = {
        {"white", {1, 1, 1}}, {"black", {0, 0, 0}}, {"grey", {0.5f, 0.5f, 0.5f}},
        {"gray", {0.5f, 0.5f, 0.5f}}, {"red", {0.85f, 0.1f, 0.1f}}, {"green", {0.2f, 0.7f, 0.25f}},
        {"blue", {0.2f, 0.35f, 0.85f}}, {"clay", {0.80f, 0.62f, 0.50f}}, {"gold", {1.0f, 0.77f, 0.34f}},
        {"copper", {0.96f, 0.64f, 0.54f}}, {"silver", {0.97f, 0.96f, 0.91f}},
        {"steel", {0.77f, 0.78f, 0.78f}}, {"plastic", {0.72f, 0.77f, 0.85f}},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (!strcmp(s, names[i].name)) {
            memcpy(out, names[i].c, sizeof names[i].c);
            return 0;
        }
    return parse_hex_color(s, out);
}

static int parse_material(cli *c, opts *o, const char *spec) {
    char buf[512];
    snprintf(buf, sizeof buf, "%s", spec);
    cg_material *m = &o->ro.material;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        char *eq = strchr(tok, '=');
        double v = 0;
        if (!eq) { /* a bare name: a preset */
            if (parse_color(tok, m->color)) goto bad;
            if (!strcmp(tok, "gold") || !strcmp(tok, "copper") || !strcmp(tok, "silver") || !strcmp(tok, "steel"))
                m->metalness = 1, m->roughness = m->roughness > 0 ? m->roughness : 0.3f;
            continue;
        }
        *eq = 0;
        const char *k = tok, *val = eq + 1;
        if (!strcmp(k, "color") || !strcmp(k, "colour")) {
            if (parse_color(val, m->color)) goto bad;
            continue;
        }
        if (cli_parse_double(val, &v) || v < 0) goto bad;
        if (!strcmp(k, "roughness")) m->roughness = (float)(v > 1 ? 1 : v);
        else if (!strcmp(k, "metalness") || !strcmp(k, "metallic")) m->metalness = (float)(v > 1 ? 1 : v);
        else if (!strcmp(k, "ior")) m->ior = (float)v;
        else if (!strcmp(k, "specular")) m->specular = (float)v;
        else goto bad;
    }
    return 0;
bad:
    cli_usage_error(c, "bad --material '%s' (e.g. color=#c0a080,roughness=0.4,metalness=0)", spec);
    return -1;
}

static int on_option(cli *c, int argc, char **argv, int i, void *user) {
    opts *o = user;
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    double d;
    unsigned long u;
#define NEED() do { if (!v) { cli_usage_error(c, "option %s needs a value", a); return -1; } } while (0)
    if (!strcmp(a, "--size")) {
        NEED();
        int w, h;
        char x;
        if (sscanf(v, "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 || w > 16384 ||
            h > 16384)
            return cli_usage_error(c, "bad --size '%s' (WxH, e.g. 800x600)", v), -1;
        o->w = w, o->h = h, o->size_set = 1;
        return 2;
    }
    if (!strcmp(a, "--view")) {
        NEED();
        static const char *ok[] = {"front", "back", "left", "right", "top", "bottom", "iso"};
        int found = 0;
        for (int k = 0; k < 7; k++) found |= !strcmp(v, ok[k]);
        if (!found) return cli_usage_error(c, "unknown --view '%s'", v), -1;
        if (o->nviews == MAX_VIEWS) return cli_usage_error(c, "too many --view options"), -1;
        o->views[o->nviews++] = v;
        return 2;
    }
    if (!strcmp(a, "--zoom")) {
        NEED();
        if (cli_parse_double(v, &d) || !(d > 0 && d <= 1e6)) return cli_usage_error(c, "--zoom: '%s': want a factor > 0", v), -1;
        o->zoom = d;
        return 2;
    }
    if (!strcmp(a, "--azimuth") || !strcmp(a, "--elevation") || !strcmp(a, "--fov")) {
        NEED();
        if (cli_parse_double(v, &d) || !isfinite(d)) return cli_usage_error(c, "bad %s '%s'", a, v), -1;
        if (a[2] == 'a') o->az = d, o->az_set = 1;
        else if (a[2] == 'e') o->el = d, o->el_set = 1;
        else {
            if (d <= 0 || d >= 179) return cli_usage_error(c, "--fov must be in (0, 179) degrees"), -1;
            o->fov = d;
        }
        return 2;
    }
    if (!strcmp(a, "--up")) {
        NEED();
        if (strcmp(v, "y") && strcmp(v, "z")) return cli_usage_error(c, "--up must be y or z"), -1;
        o->zup = v[0] == 'z';
        return 2;
    }
    if (!strcmp(a, "--shading")) {
        NEED();
        static const struct { const char *n; cg_shading s; } sh[] = {
            {"blinn", CG_SHADE_BLINN_PHONG}, {"blinn-phong", CG_SHADE_BLINN_PHONG}, {"flat", CG_SHADE_FLAT},
            {"lambert", CG_SHADE_LAMBERT}, {"phong", CG_SHADE_PHONG}, {"cook-torrance", CG_SHADE_COOK_TORRANCE},
            {"ggx", CG_SHADE_COOK_TORRANCE}, {"pbr", CG_SHADE_COOK_TORRANCE}, {"normals", CG_SHADE_NORMALS}};
        for (size_t k = 0; k < sizeof sh / sizeof sh[0]; k++)
            if (!strcmp(v, sh[k].n)) {
                o->ro.shading = sh[k].s;
                return 2;
            }
        return cli_usage_error(c, "unknown --shading '%s'", v), -1;
    }
    if (!strcmp(a, "--material")) {
        NEED();
        return parse_material(c, o, v) ? -1 : 2;
    }
    if (!strcmp(a, "--color") || !strcmp(a, "--colour")) {
        NEED();
        if (parse_color(v, o->ro.material.color)) return cli_usage_error(c, "bad colour '%s'", v), -1;
        return 2;
    }
    if (!strcmp(a, "--background")) {
        NEED();
        if (!strcmp(v, "gradient")) return 2;
        float col[3];
        if (parse_color(v, col)) return cli_usage_error(c, "bad --background '%s'", v), -1;
        memcpy(o->ro.bg_top, col, sizeof col);
        memcpy(o->ro.bg_bottom, col, sizeof col);
        if (!col[0] && !col[1] && !col[2]) o->ro.bg_top[0] = 1e-6f; /* zero means "default" */
        o->bg_set = 1;
        return 2;
    }
    if (!strcmp(a, "--samples") || !strcmp(a, "--threads") || !strcmp(a, "--columns") ||
        !strcmp(a, "--compression")) {
        NEED();
        if (cli_parse_uint(v, &u)) return cli_usage_error(c, "bad %s '%s'", a, v), -1;
        if (a[2] == 's') {
            if (u < 1 || u > 4) return cli_usage_error(c, "--samples must be 1..4"), -1;
            o->ro.samples = (int)u;
        } else if (a[2] == 't') {
            if (u < 1 || u > 8) return cli_usage_error(c, "--threads must be 1..8"), -1;
            o->ro.threads = (int)u;
        } else if (a[3] == 'o' && a[4] == 'l') {
            if (u < 1 || u > 64) return cli_usage_error(c, "--columns must be 1..64"), -1;
            o->columns = (int)u;
        } else {
            if (u > 9) return cli_usage_error(c, "--compression must be 0..9"), -1;
            o->level = (int)u;
        }
        return 2;
    }
    if (!strcmp(a, "--depth") || !strcmp(a, "--normals")) {
        NEED();
        if (a[2] == 'd') o->depth_path = v;
        else o->normal_path = v;
        return 2;
    }
    if (!strcmp(a, "--volume")) {
        NEED();
        if (o->nvol_paths == MAX_VOLUMES) return cli_usage_error(c, "too many --volume options (at most %d)", MAX_VOLUMES), -1;
        o->vol_paths[o->nvol_paths++] = v;
        return 2;
    }
    if (!strcmp(a, "--iso")) {
        NEED();
        if (cli_parse_double(v, &d) || !isfinite(d)) return cli_usage_error(c, "bad --iso '%s'", v), -1;
        o->iso = (float)d, o->iso_set = 1;
        return 2;
    }
    if (!strcmp(a, "--volume-color") || !strcmp(a, "--volume-colour")) {
        NEED();
        if (parse_color(v, o->vol_color)) return cli_usage_error(c, "bad colour '%s'", v), -1;
        if (!o->vol_color[0] && !o->vol_color[1] && !o->vol_color[2]) o->vol_color[0] = 1e-6f; /* zero means "default" */
        return 2;
    }
    if (!strcmp(a, "--clip")) {
        NEED();
        char *e;
        const char *p = v;
        for (int k = 0; k < 4; k++) {
            o->clip[k] = strtod(p, &e);
            if (e == p || !isfinite(o->clip[k]) || (k < 3 ? *e != ',' : *e != 0))
                return cli_usage_error(c, "--clip: expected NX,NY,NZ,D, got '%s'", v), -1;
            p = e + 1;
        }
        if (o->clip[0] == 0 && o->clip[1] == 0 && o->clip[2] == 0)
            return cli_usage_error(c, "--clip: the normal is zero"), -1;
        return o->clip_set = 1, 2;
    }
    if (!strcmp(a, "--ortho")) return o->ortho = 1, 1;
    if (!strcmp(a, "--wireframe")) return o->ro.wireframe = 1, 1;
    if (!strcmp(a, "--lines")) {
        NEED();
        cg_error err = {0};
        if (cg_obj_lines_read(v, &o->cells, &err)) cli_error(c, "%s", err.msg), exit(CG_EXIT_INPUT);
        return 2;
    }
    if (!strcmp(a, "--grid")) return o->grid = 1, 1;
    if (!strcmp(a, "--no-labels")) return o->no_labels = 1, 1;
    if (!strcmp(a, "--defects")) return o->defects = 1, 1;
    if (!strcmp(a, "--cull")) return o->ro.cull_backfaces = 1, 1;
    if (!strcmp(a, "--no-vertex-colors")) return o->ro.no_vertex_colors = 1, 1;
    if (!strcmp(a, "--stats")) return o->stats = 1, 1;
    if (!strcmp(a, "--transparent")) return o->transparent = 1, 1;
    return 0;
#undef NEED
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* World direction from the centre to the eye for a view, in a y-up frame. */
static void view_dir(const opts *o, const char *view, double dir[3], double up[3]) {
    double az = 30, el = 20;
    up[0] = 0, up[1] = 1, up[2] = 0;
    if (view) {
        if (!strcmp(view, "front")) az = 0, el = 0;
        else if (!strcmp(view, "back")) az = 180, el = 0;
        else if (!strcmp(view, "left")) az = -90, el = 0;
        else if (!strcmp(view, "right")) az = 90, el = 0;
        else if (!strcmp(view, "top")) az = 0, el = 90;
        else if (!strcmp(view, "bottom")) az = 0, el = -90;
        else az = 45, el = 35.264389682754654;
    }
    if (o->az_set) az = o->az;
    if (o->el_set) el = o->el;
    double a = az * M_PI / 180, e = el * M_PI / 180;
    dir[0] = sin(a) * cos(e), dir[1] = sin(e), dir[2] = cos(a) * cos(e);
    if (fabs(cos(e)) < 1e-9) { /* straight up or down: screen up is -z (top) or +z (bottom) */
        dir[0] = 0, dir[2] = 0;
        up[0] = -sin(a) * (e > 0 ? 1 : -1), up[1] = 0, up[2] = -cos(a) * (e > 0 ? 1 : -1);
    }
    if (o->zup) { /* rotate the y-up frame to z-up: (x, y, z) -> (x, -z, y) */
        double d1 = dir[1], d2 = dir[2], u1 = up[1], u2 = up[2];
        dir[1] = -d2, dir[2] = d1;
        up[1] = -u2, up[2] = u1;
    }
}

typedef struct cell {
    cg_image img;
    char label[256];
} cell;

static const char *base_name(const char *p) {
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* Bounding sphere of the mesh's vertices and the volumes' surfaces, for
 * framing.  Meshes alone: cg_bounding_sphere, as always.  A volume counts
 * by its active voxels' centres (a level set's band, a fog's density:
 * tighter than the box of its tiles, whose corners would frame a ball at
 * sqrt 3 its size), else the corners of its index bounds; an sdf by its
 * box. */
static void frame_sphere(const cg_mesh *m, const cg_scene_volume *sv, int nsv, double center[3], double *radius) {
    if (!nsv) {
        cg_bounding_sphere(m ? m->pos : NULL, m ? m->nv : 0, center, radius);
        return;
    }
    double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY}, r2 = 0;
    for (int pass = 0; pass < 2; pass++) {
#define ADD(px, py, pz)                                                                                     \
    do {                                                                                                    \
        double p_[3] = {(px), (py), (pz)};                                                                  \
        if (!(isfinite(p_[0]) && isfinite(p_[1]) && isfinite(p_[2]))) break;                                \
        for (int a_ = 0; a_ < 3; a_++) {                                                                    \
            if (pass == 0) mn[a_] = fmin(mn[a_], p_[a_]), mx[a_] = fmax(mx[a_], p_[a_]);                    \
            p_[a_] -= center[a_];                                                                           \
        }                                                                                                   \
        if (pass == 1) r2 = fmax(r2, p_[0] * p_[0] + p_[1] * p_[1] + p_[2] * p_[2]);                        \
    } while (0)
        for (uint32_t i = 0; m && i < m->nv; i++) ADD(m->pos[3 * i], m->pos[3 * i + 1], m->pos[3 * i + 2]);
        for (int k = 0; k < nsv; k++) {
            const cg_volume *v = sv[k].volume;
            if (!v) {
                for (int q = 0; q < 8; q++)
                    ADD(q & 1 ? sv[k].hi[0] : sv[k].lo[0], q & 2 ? sv[k].hi[1] : sv[k].lo[1], q & 4 ? sv[k].hi[2] : sv[k].lo[2]);
                continue;
            }
            uint64_t nact = 0;
            for (uint32_t l = 0; l < v->nleaves; l++) {
                const cg_vol_leaf *lf = v->leaves[l];
                for (unsigned off = 0; off < CG_VOL_LEAF_VOXELS; off++) {
                    if (!cg_vol_leaf_is_active(lf, off)) continue;
                    nact++;
                    ADD(v->origin[0] + v->voxel * (lf->origin[0] + (int)(off >> 6)),
                        v->origin[1] + v->voxel * (lf->origin[1] + (int)((off >> 3) & 7)),
                        v->origin[2] + v->voxel * (lf->origin[2] + (int)(off & 7)));
                }
            }
            int32_t lo[3], hi[3];
            if (!nact && cg_volume_index_bounds(v, lo, hi))
                for (int q = 0; q < 8; q++)
                    ADD(v->origin[0] + v->voxel * (q & 1 ? hi[0] : lo[0]), v->origin[1] + v->voxel * (q & 2 ? hi[1] : lo[1]),
                        v->origin[2] + v->voxel * (q & 4 ? hi[2] : lo[2]));
        }
#undef ADD
        if (pass == 0) {
            if (!(mn[0] <= mx[0])) { /* nothing at all */
                center[0] = center[1] = center[2] = 0, *radius = 1;
                return;
            }
            for (int a = 0; a < 3; a++) center[a] = 0.5 * (mn[a] + mx[a]);
        }
    }
    *radius = sqrt(r2) > 0 ? sqrt(r2) : 1;
}

/* --zoom: the image magnified about its centre (the eye, near and far stay). */
static void zoom_camera(const opts *o, cg_camera *cam) {
    if (!(o->zoom > 0) || o->zoom == 1) return;
    cg_mat4 z = cg_mat4_scale(o->zoom, o->zoom, 1);
    cam->proj = cg_mat4_mul(&z, &cam->proj);
}

/* Render one mesh (NULL: none) and the volumes sv for one view into img;
 * returns a CG_EXIT code. */
static int render_one(const cli *c, opts *o, cg_mesh *m, const cg_scene_volume *sv, int nsv, const char *view,
                      int w, int h, cg_image *img, double *ms_render) {
    cg_error err = {0};
    double t_start = now_ms();
    cg_report rep;
    memset(&rep, 0, sizeof rep);
    cg_mesh none;
    cg_mesh_init(&none);
    if (!m) m = &none; /* volumes alone: an empty mesh, nothing to prepare */
    else if (!m->nrm && o->ro.shading != CG_SHADE_FLAT) {
        if (cg_mesh_compute_normals(m, 0, &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            return CG_EXIT_INPUT;
        }
    }
    cg_scene s;
    cg_scene_from_mesh(&s, m);
    s.volumes = sv, s.nvolumes = (uint32_t)nsv;
    cg_lines lines[3];
    cg_points pts;
    if (o->defects && m != &none) {
        cg_report_options ropt = {.keep_lists = 1};
        if (cg_report_compute(m, &ropt, &rep, &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            return CG_EXIT_INPUT;
        }
        lines[0] = (cg_lines){.pairs = rep.boundary_edge_list.idx, .n = rep.boundary_edge_list.n,
                              .color = {0.90f, 0.08f, 0.08f}, .width = 2.0f};
        lines[1] = (cg_lines){.pairs = rep.nonmanifold_edge_list.idx, .n = rep.nonmanifold_edge_list.n,
                              .color = {0.85f, 0.0f, 0.85f}, .width = 2.5f};
        pts = (cg_points){.idx = rep.nonmanifold_vertex_list.idx, .n = rep.nonmanifold_vertex_list.n,
                          .color = {1.0f, 0.85f, 0.0f}, .radius = 3.5f};
        s.lines = lines, s.nlines = 2;
        s.points = &pts, s.npoints = 1;
    }
    if (o->cells.n) {
        lines[s.nlines] = (cg_lines){.pos = o->cells.pos, .pairs = o->cells.pairs, .n = o->cells.n,
                                     .color = {0.1f, 0.4f, 0.85f}, .width = 1.0f};
        s.lines = lines, s.nlines++;
    }
    double center[3], radius, dir[3], up[3];
    frame_sphere(m, sv, nsv, center, &radius);
    view_dir(o, view, dir, up);
    double fov = (o->fov > 0 ? o->fov : 30) * M_PI / 180;
    cg_camera cam = cg_camera_fit_sphere(center, radius, dir, up, fov, (double)w / h, o->ortho);
    zoom_camera(o, &cam);
    cg_render_options ro = o->ro;
    ro.width = w, ro.height = h;
    img->want_depth = o->depth_path != NULL;
    img->want_normal = o->normal_path != NULL;
    double t0 = now_ms();
    cg_result r = cg_render(&s, &cam, &ro, img, &err);
    *ms_render = now_ms() - t0;
    o->ms_prep += t0 - t_start;
    cg_report_free(&rep);
    if (r != CG_OK) {
        cli_error(c, "%s", err.msg);
        return CG_EXIT_OUTPUT;
    }
    return CG_EXIT_OK;
}

static int write_png(const cli *c, const char *path, int w, int h, int ch, const uint8_t *px, int level) {
    cg_error err = {0};
    cg_out o;
    cli_out_open(c, path, &o);
    if (cg_png_write_stream(o.f, path, w, h, ch, px, 0, level, &err) != CG_OK) {
        cli_out_abort(&o);
        cli_error(c, "%s", err.msg);
        return CG_EXIT_OUTPUT;
    }
    return cli_out_commit(c, &o);
}

/* Interleave rgb and alpha for --transparent. */
static uint8_t *to_rgba(const uint8_t *rgb, const uint8_t *alpha, size_t n) {
    uint8_t *p = malloc(n * 4 + 1);
    if (!p) return NULL;
    for (size_t i = 0; i < n; i++)
        p[4 * i] = rgb[3 * i], p[4 * i + 1] = rgb[3 * i + 1], p[4 * i + 2] = rgb[3 * i + 2], p[4 * i + 3] = alpha[i];
    return p;
}

static int write_aux(const cli *c, const opts *o, const cg_image *img) {
    int st = CG_EXIT_OK;
    size_t n = (size_t)img->width * img->height;
    if (o->normal_path && img->normal)
        st |= write_png(c, o->normal_path, img->width, img->height, 3, img->normal, o->level);
    if (o->depth_path && img->depth) {
        uint8_t *g = malloc(n + 1);
        if (!g) {
            cli_error(c, "out of memory");
            return CG_EXIT_OUTPUT;
        }
        float lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < n; i++)
            if (isfinite(img->depth[i])) {
                if (img->depth[i] < lo) lo = img->depth[i];
                if (img->depth[i] > hi) hi = img->depth[i];
            }
        float span = hi > lo ? hi - lo : 1;
        for (size_t i = 0; i < n; i++)
            g[i] = isfinite(img->depth[i]) ? (uint8_t)lrintf(255.0f - 215.0f * (img->depth[i] - lo) / span) : 0;
        st |= write_png(c, o->depth_path, img->width, img->height, 1, g, o->level);
        free(g);
    }
    return st ? CG_EXIT_OUTPUT : CG_EXIT_OK;
}

#ifdef __linux__
/* Give the heap transparent huge pages: the first malloc grew it by the top
 * pad (64 MiB, all a preview needs but the input file), which is advised
 * here.  The heap's head, below its first 2 MiB boundary, can only have
 * small pages: it is filled with one block that is never touched (nor
 * freed), so the mesh arrays that come next start on huge pages.  Returns
 * whether the heap was big enough to advise. */
static int advise_heap(void) {
    void *p = malloc(1);
    const uintptr_t huge = (uintptr_t)2 << 20, at = (uintptr_t)p;
    uintptr_t lo = (at + huge - 1) & ~(huge - 1), hi = (uintptr_t)sbrk(0);
    int ok = p && hi > lo && hi - lo >= 8 * huge;
    if (ok) {
        madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
        if (lo - at > 8192) (void)!malloc(lo - at - 4096);
    }
    free(p);
    return ok;
}

/* Meshes of a million triangles are tens of MB of fresh heap, and a first
 * touch of a 4 KiB page is a page fault (~10-40 us measured on virtual
 * machines, against ~0.1 ms for a whole 2 MiB huge page).  So, before the
 * first allocation: big blocks stay in the heap (no fresh mmaps), the heap
 * grows in big steps (top pad) and never shrinks (freed pages are reused,
 * not faulted in again), one arena (a worker thread's malloc would open a
 * new arena of small pages), and the heap gets transparent huge pages
 * (advise_heap).  This reaches every allocation of the process (reader,
 * normals, PNG), which madvise on the renderer's own buffers cannot.
 * Returns whether the heap has huge pages. */
static int tune_heap(void) {
    if (getenv("CG_NO_REEXEC") || getenv("CG_NO_HUGE_HEAP")) return 0;
#ifdef __GLIBC__
    if (!getenv("GLIBC_TUNABLES")) { /* the user's own settings win */
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
        mallopt(M_TOP_PAD, 64 << 20);
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
        mallopt(M_ARENA_MAX, 1);
    }
#endif
    return advise_heap();
}
#endif

/* A scene volume with the command's --iso and --volume-color. */
static cg_scene_volume scene_volume(const opts *o, const cg_volume *v) {
    cg_scene_volume sv;
    memset(&sv, 0, sizeof sv);
    sv.volume = v;
    sv.iso = o->iso, sv.iso_set = o->iso_set;
    memcpy(sv.color, o->vol_color, sizeof sv.color);
    return sv;
}

/* Read input path as a mesh (into m) or, when it holds a volume and no
 * mesh format is forced with -i, a volume (into v): returns 1 for a
 * volume.  Exits 3 with the reader's message on failure. */
static int read_input(const cli *c, const opts *o, const char *path, cg_mesh *m, cg_volume *v) {
    if (!c->in_format && path && cg_tet_format_by_path(path) != CG_TETFMT_NONE) {
        /* a tet mesh: the boundary of (the kept part of) it */
        cg_tetmesh t;
        cg_error err = {0};
        uint8_t *keep = NULL;
        if (cg_tet_read_file(path, &t, &err) != CG_OK ||
            (o->clip_set && cg_tet_clip_mask(&t, o->clip, &keep, NULL, &err) != CG_OK) ||
            cg_tet_boundary(&t, keep, m, NULL, &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            exit(CG_EXIT_INPUT);
        }
        free(keep);
        cg_tetmesh_free(&t);
        return 0;
    }
    if (!c->in_format && cli_is_volume(c, path)) {
        cli_read_volume(c, path, v);
        return 1;
    }
    cli_read(c, path, m);
    if (o->clip_set) cg_mesh_clip_faces(m, o->clip);
    return 0;
}

/* A glTF file (by extension or magic) that may hold a scene, with no option
 * that only single meshes have (--defects, --clip, --lines, --normals). */
static int scene_input(const cli *c, const opts *o, const char *path) {
    if (o->defects || o->clip_set || o->cells.n || o->normal_path || !strcmp(path, "-")) return 0;
    if (c->in_format) return !strcmp(c->in_format, "glb") || !strcmp(c->in_format, "gltf");
    const cg_format *f = cg_format_by_path(path);
    if (f && (!strcmp(f->name, "glb") || !strcmp(f->name, "gltf"))) return 1;
    FILE *fp = fopen(path, "rb");
    char m[4] = {0};
    if (!fp) return 0;
    size_t k = fread(m, 1, 4, fp);
    fclose(fp);
    return k == 4 && !memcmp(m, "glTF", 4);
}

/* Several nodes, or a mesh placed more than once. */
static int scene_worth(const cg_sg *s) {
    if (s->nnodes > 1) return 1;
    for (uint32_t i = 0; i < s->nnodes; i++)
        if (s->nodes[i].nchildren) return 1;
    return 0;
}

static int render_scene(const cli *c, opts *o, cg_sg *s, const char *out, double t_start, double ms_read) {
    cg_error err = {0};
    double t0 = now_ms();
    for (uint32_t i = 0; i < s->nmeshes; i++)
        if (!s->meshes[i].nrm && s->meshes[i].nf && o->ro.shading != CG_SHADE_FLAT &&
            cg_mesh_compute_normals(&s->meshes[i], 0, &err) != CG_OK) {
            cli_error(c, "%s", err.msg);
            return CG_EXIT_INPUT;
        }
    cg_sg_instance *w;
    uint32_t n;
    if (cg_sg_walk(s, CG_SG_NONE, NULL, &w, &n, &err) != CG_OK) {
        cli_error(c, "%s: %s", c->inputs[0], err.msg);
        return CG_EXIT_INPUT;
    }
    double center[3], radius, dir[3], up[3];
    cg_sg_bounding_sphere(s, w, n, center, &radius);
    view_dir(o, o->nviews ? o->views[0] : NULL, dir, up);
    double fov = (o->fov > 0 ? o->fov : 30) * M_PI / 180;
    cg_camera cam = cg_camera_fit_sphere(center, radius, dir, up, fov, (double)o->w / o->h, o->ortho);
    zoom_camera(o, &cam);
    cg_render_options ro = o->ro;
    ro.width = o->w, ro.height = o->h;
    cg_image img;
    memset(&img, 0, sizeof img);
    img.want_depth = o->depth_path != NULL;
    cg_sg_render_stats rs;
    double t1 = now_ms();
    cg_result r = cg_sg_render(s, w, n, &cam, &ro, &img, &rs, &err);
    double ms_render = now_ms() - t1;
    free(w);
    if (r != CG_OK) {
        cli_error(c, "%s", err.msg);
        return CG_EXIT_OUTPUT;
    }
    int st;
    if (o->transparent) {
        uint8_t *p = to_rgba(img.rgb, img.alpha, (size_t)img.width * img.height);
        st = p ? write_png(c, out, img.width, img.height, 4, p, o->level) : CG_EXIT_OUTPUT;
        free(p);
    } else {
        st = write_png(c, out, img.width, img.height, 3, img.rgb, o->level);
    }
    if (st == CG_EXIT_OK) st = write_aux(c, o, &img);
    if (st == CG_EXIT_OK && c->json)
        fprintf(strcmp(out, "-") ? stdout : stderr,
                "{\"scene\": true, \"nodes\": %u, \"meshes\": %u, \"instances\": %u, \"culled\": %u, "
                "\"offscreen\": %u, \"drawn\": %u, \"triangles\": %llu, \"bvh_nodes\": %u, \"bvh_visited\": %u, "
                "\"read_ms\": %.1f, \"render_ms\": %.1f, \"total_ms\": %.1f}\n",
                s->nnodes, s->nmeshes, rs.instances, rs.culled, rs.offscreen, rs.drawn,
                (unsigned long long)rs.triangles, rs.bvh_nodes, rs.bvh_visited, ms_read, ms_render,
                now_ms() - t_start);
    if (o->stats)
        fprintf(stderr, "%s: scene: %u instances (%u culled, %u off screen, %u drawn, %llu triangles), prep %.1f ms, "
                        "render %.1f ms, total %.1f ms\n", c->prog, rs.instances, rs.culled, rs.offscreen, rs.drawn,
                (unsigned long long)rs.triangles, t1 - t0, ms_render, now_ms() - t_start);
    cg_image_free(&img);
    return st;
}

int main(int argc, char **argv) {
#ifdef __linux__
    (void)tune_heap();
#endif
    cli c = {.usage = usage};
    opts o;
    memset(&o, 0, sizeof o);
    o.level = 1;
    cli_parse(&c, argc, argv, on_option, &o);
    const char *out = c.output ? c.output : "-";
    if (!strcmp(out, "-") && isatty(1))
        return cli_usage_error(&c, "refusing to write a PNG to a terminal: use -o FILE.png");
    int ninputs = c.ninputs ? c.ninputs : 1;
    int nviews = o.nviews ? o.nviews : 1;
    if (!o.grid && (ninputs > 1 || nviews > 1)) o.grid = 1; /* several pictures: a sheet */
    if (o.grid && !o.size_set) o.w = o.h = 512;
    if (!o.size_set && !o.grid) o.w = o.h = 1024;
    if (o.transparent) o.ro.transparent = 1;
    double t_start = now_ms(), ms_read = 0, ms_render = 0;
    /* --volume: read once, drawn in every picture after the input's own */
    cg_volume extra[MAX_VOLUMES];
    cg_scene_volume sv[MAX_VOLUMES + 1];
    for (int k = 0; k < o.nvol_paths; k++) cli_read_volume(&c, o.vol_paths[k], &extra[k]);
    ms_read = now_ms() - t_start;
    /* volumes alone: no input, nothing read from stdin */
    const int no_input = !c.ninputs && o.nvol_paths;

    if (!o.grid && !no_input && !o.nvol_paths && c.ninputs && scene_input(&c, &o, c.inputs[0])) {
        cg_sg sg;
        cli_read_scene(&c, c.inputs[0], &sg, NULL);
        if (scene_worth(&sg)) {
            ms_read = now_ms() - t_start;
            int st = render_scene(&c, &o, &sg, out, t_start, ms_read);
            cg_sg_free(&sg);
            return st;
        }
        cg_sg_free(&sg); /* one node, one mesh: the mesh path, as before */
    }
    if (!o.grid) {
        cg_mesh m;
        cg_mesh_init(&m);
        cg_volume inv;
        int in_vol = 0, nsv = 0;
        double t0 = now_ms();
        if (!no_input) in_vol = read_input(&c, &o, c.ninputs ? c.inputs[0] : "-", &m, &inv);
        ms_read += now_ms() - t0;
        if (in_vol) sv[nsv++] = scene_volume(&o, &inv);
        for (int k = 0; k < o.nvol_paths; k++) sv[nsv++] = scene_volume(&o, &extra[k]);
        cg_image img;
        memset(&img, 0, sizeof img);
        int st = render_one(&c, &o, in_vol || no_input ? NULL : &m, sv, nsv, o.nviews ? o.views[0] : NULL, o.w, o.h,
                            &img, &ms_render);
        if (st == CG_EXIT_OK) {
            double t1 = now_ms();
            if (o.transparent) {
                uint8_t *p = to_rgba(img.rgb, img.alpha, (size_t)img.width * img.height);
                st = p ? write_png(&c, out, img.width, img.height, 4, p, o.level) : CG_EXIT_OUTPUT;
                free(p);
            } else {
                st = write_png(&c, out, img.width, img.height, 3, img.rgb, o.level);
            }
            if (st == CG_EXIT_OK) st = write_aux(&c, &o, &img);
            if (o.stats)
                fprintf(stderr,
                        "%s: %u triangles (%u drawn, %u clipped), read %.1f ms, normals %.1f ms, render %.1f ms "
                        "(transform %.1f, bin %.1f, raster+shade %.1f, overlays+shade %.1f), png %.1f ms, "
                        "total %.1f ms\n",
                        c.prog, img.tris_in, img.tris_drawn, img.tris_clipped, ms_read, o.ms_prep, ms_render,
                        img.ms_transform, img.ms_bin, img.ms_raster, img.ms_shade, now_ms() - t1,
                        now_ms() - t_start);
            if (o.stats && nsv) fprintf(stderr, "%s: %d volumes ray-marched with the triangles\n", c.prog, nsv);
        }
        cg_image_free(&img);
        cg_mesh_free(&m);
        if (in_vol) cg_volume_free(&inv);
        for (int k = 0; k < o.nvol_paths; k++) cg_volume_free(&extra[k]);
        return st;
    }

    /* Contact sheet: inputs x views cells, labelled. */
    int ncells = ninputs * nviews;
    cell *cells = calloc((size_t)ncells, sizeof *cells);
    if (!cells) {
        cli_error(&c, "out of memory");
        return CG_EXIT_OUTPUT;
    }
    int st = CG_EXIT_OK;
    for (int i = 0; i < ninputs && st == CG_EXIT_OK; i++) {
        const char *path = c.ninputs ? c.inputs[i] : "-";
        cg_mesh m;
        cg_mesh_init(&m);
        cg_volume inv;
        int in_vol = 0, nsv = 0;
        if (!no_input) in_vol = read_input(&c, &o, path, &m, &inv);
        if (in_vol) sv[nsv++] = scene_volume(&o, &inv);
        for (int k = 0; k < o.nvol_paths; k++) sv[nsv++] = scene_volume(&o, &extra[k]);
        for (int v = 0; v < nviews && st == CG_EXIT_OK; v++) {
            cell *ce = &cells[i * nviews + v];
            double ms;
            st = render_one(&c, &o, in_vol || no_input ? NULL : &m, sv, nsv, o.nviews ? o.views[v] : NULL, o.w, o.h,
                            &ce->img, &ms);
            ms_render += ms;
            const char *name = no_input ? base_name(o.vol_paths[0]) : strcmp(path, "-") ? base_name(path) : "<stdin>";
            char what[96];
            if (in_vol || no_input) {
                const cg_volume *vv = in_vol ? &inv : &extra[0];
                snprintf(what, sizeof what, "%s volume, %u leaves", cg_vol_class_name(vv->grid_class), vv->nleaves);
            } else {
                snprintf(what, sizeof what, "%u faces", m.nf);
            }
            if (o.nviews)
                snprintf(ce->label, sizeof ce->label, "%s %s  %s", name, o.views[v], what);
            else
                snprintf(ce->label, sizeof ce->label, "%s  %s", name, what);
        }
        cg_mesh_free(&m);
        if (in_vol) cg_volume_free(&inv);
    }
    if (st == CG_EXIT_OK) {
        const cg_image **imgs = malloc((size_t)ncells * sizeof *imgs);
        const char **labels = malloc((size_t)ncells * sizeof *labels);
        cg_sheet_options so = {.columns = o.columns, .no_labels = o.no_labels};
        uint8_t *sheet = NULL;
        int W, H;
        cg_error err = {0};
        for (int k = 0; imgs && labels && k < ncells; k++) imgs[k] = &cells[k].img, labels[k] = cells[k].label;
        if (!imgs || !labels || cg_sheet_compose(imgs, labels, ncells, &so, &sheet, &W, &H, &err) != CG_OK) {
            cli_error(&c, "%s", imgs && labels ? err.msg : "out of memory");
            st = CG_EXIT_OUTPUT;
        } else {
            st = write_png(&c, out, W, H, 3, sheet, o.level);
            free(sheet);
        }
        free(imgs);
        free(labels);
    }
    if (o.stats)
        fprintf(stderr, "%s: %d cells, render %.1f ms, total %.1f ms\n", c.prog, ncells, ms_render,
                now_ms() - t_start);
    for (int k = 0; k < ncells; k++) cg_image_free(&cells[k].img);
    free(cells);
    for (int k = 0; k < o.nvol_paths; k++) cg_volume_free(&extra[k]);
    return st;
}
