/* io_xyz.c - XYZ point clouds: one point a line, "x y z" or "x y z nx ny nz"
 * (spaces, tabs or commas between; # comments and blank lines skipped), the
 * text form Open3D, CloudCompare and MeshLab read and write.
 *
 * READING gives a mesh without faces (a point cloud, cg-info's level),
 * with normals when the first point has six numbers; every point must then
 * have as many.  A line of another count, a malformed number or a
 * non-finite coordinate (unless allow_nonfinite) is an error naming the
 * line.  The probe answers for text whose first point line has 3 or 6
 * numbers, with the lowest score, so every other format wins: a file of
 * numbers is an XYZ cloud only when nothing else claims it.
 *
 * WRITING writes the vertices (with their normals when the mesh has them)
 * and no faces; numbers are the shortest text that reads back exactly. */
#include "cg_io.h"
#include "io_internal.h"

#include <stdlib.h>
#include <string.h>

static int is_sep(uint8_t c) { return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\v' || c == '\f'; }

/* The numbers of the line at *pp (up to 7), *pp moved past its newline;
 * -1 on a malformed number, 0 for a blank or comment line. */
static int line_numbers(const uint8_t **pp, const uint8_t *e, float *v) {
    const uint8_t *p = *pp;
    int n = 0;
    for (;;) {
        while (p < e && is_sep(*p)) p++;
        if (p >= e || *p == '\n' || *p == '#') break;
        if (n == 7) { n = -1; break; }
        if (!cg_text_parse_f32(&p, e, &v[n]) || (p < e && !is_sep(*p) && *p != '\n' && *p != '#')) { n = -1; break; }
        n++;
    }
    while (p < e && *p != '\n') p++;
    if (p < e) p++;
    *pp = p;
    return n;
}

int cg_probe_xyz(const uint8_t *buf, size_t n, size_t total) {
    (void)total;
    const uint8_t *p = buf, *e = buf + n;
    while (p < e) { /* the first point decides; the reader names any later bad line */
        float v[7];
        int k = line_numbers(&p, e, v);
        if (k) return k == 3 || k == 6;
    }
    return 0;
}

cg_result cg_read_xyz_opts(const uint8_t *buf, size_t n, const char *src, const cg_read_options *opt, cg_mesh *out,
                           cg_error *err) {
    if (!src) src = "<xyz>";
    cg_mesh_free(out);
    cg_mesh_init(out);
    const uint8_t *p = buf, *e = buf + n;
    /* count first: a point needs at least 6 bytes ("0 0 0\n"), so the count is bounded by the input */
    size_t cap = n / 6 + 1, np = 0;
    if (cap > UINT32_MAX) cap = UINT32_MAX;
    float *pos = NULL, *nrm = NULL;
    int width = 0;
    unsigned long line = 0;
    cg_result r = CG_OK;
    size_t have = 0;
    while (p < e) {
        float v[7];
        line++;
        int k = line_numbers(&p, e, v);
        if (k == 0) continue;
        if (k < 0) { r = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: a malformed number", src, line); break; }
        if (!width) {
            if (k != 3 && k != 6) { r = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: %d numbers, an XYZ point has 3 (x y z) or 6 (and nx ny nz)", src, line, k); break; }
            width = k;
        } else if (k != width) {
            r = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: %d numbers, the points before have %d", src, line, k, width);
            break;
        }
        if (!(opt && opt->allow_nonfinite) && (!cg_finite_f32(v[0]) || !cg_finite_f32(v[1]) || !cg_finite_f32(v[2]))) {
            r = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: a coordinate is not finite", src, line);
            break;
        }
        if (np == have) {
            size_t grow = have ? have * 2 : 1024;
            if (grow > cap) grow = cap;
            if (np == grow) { r = cg_error_set(err, CG_ERR_PARSE, "%s: line %lu: too many points", src, line); break; }
            float *a = realloc(pos, 3 * grow * sizeof *a);
            if (a) pos = a;
            float *b = width == 6 ? realloc(nrm, 3 * grow * sizeof *b) : NULL;
            if (b) nrm = b;
            if (!a || (width == 6 && !b)) { r = cg_error_set(err, CG_ERR_NOMEM, "%s: out of memory", src); break; }
            have = grow;
        }
        memcpy(pos + 3 * np, v, 3 * sizeof *v);
        if (width == 6) memcpy(nrm + 3 * np, v + 3, 3 * sizeof *v);
        np++;
    }
    if (r == CG_OK && !np) r = cg_error_set(err, CG_ERR_PARSE, "%s: no points", src);
    if (r != CG_OK) {
        free(pos), free(nrm);
        return r;
    }
    out->nv = (uint32_t)np;
    out->pos = pos, out->nrm = nrm;
    return CG_OK;
}

cg_result cg_read_xyz(const uint8_t *buf, size_t n, const char *src, cg_mesh *out, cg_error *err) {
    return cg_read_xyz_opts(buf, n, src, NULL, out, err);
}

cg_result cg_write_xyz(const cg_mesh *m, FILE *f, const cg_write_options *opt, cg_error *err) {
    cg_mesh tmp;
    const cg_mesh *use;
    cg_result r = cg__write_mesh(m, opt, CG_ATTR_UV | CG_ATTR_COLOR, &tmp, &use, err);
    if (r != CG_OK) return r;
    char b[6][32];
    for (uint32_t i = 0; i < use->nv; i++) {
        int k = 3;
        for (int c = 0; c < 3; c++) cg_format_f32(b[c], use->pos[3 * (size_t)i + c]);
        if (use->nrm) {
            for (int c = 0; c < 3; c++) cg_format_f32(b[3 + c], use->nrm[3 * (size_t)i + c]);
            k = 6;
        }
        if (k == 3) fprintf(f, "%s %s %s\n", b[0], b[1], b[2]);
        else fprintf(f, "%s %s %s %s %s %s\n", b[0], b[1], b[2], b[3], b[4], b[5]);
    }
    cg_mesh_free(&tmp);
    if (ferror(f)) return cg__write_error(err, 0);
    return CG_OK;
}
