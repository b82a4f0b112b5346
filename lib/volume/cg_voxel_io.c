/* cg_voxel_io.c - binvox and NRRD writers for occupancy volumes, and the
 * binvox reader (cg_voxel_io.h). */
#include "cg_voxel_io.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cg_voxelize.h"

static uint64_t box(const cg_volume *v, int32_t lo[3], uint64_t d[3]) {
    int32_t hi[3];
    if (!cg_voxel_count(v, lo, hi)) return 0;
    for (int k = 0; k < 3; k++) d[k] = (uint64_t)((int64_t)hi[k] - lo[k] + 1);
    return d[0] * d[1] * d[2];
}

uint64_t cg_nrrd_voxels(const cg_volume *v) {
    int32_t lo[3];
    uint64_t d[3];
    return box(v, lo, d);
}

static uint64_t side(const uint64_t d[3]) {
    uint64_t s = d[0] > d[1] ? d[0] : d[1];
    return s > d[2] ? s : d[2];
}

uint64_t cg_binvox_voxels(const cg_volume *v) {
    int32_t lo[3];
    uint64_t d[3];
    if (!box(v, lo, d)) return 0;
    uint64_t s = side(d);
    return s > 2000000 ? UINT64_MAX : s * s * s;
}

static cg_result too_big(cg_error *err, const char *what, uint64_t n) {
    return cg_error_set(err, CG_ERR_INVALID, "%s: a dense grid of %llu voxels (%.2f GiB) is over the %llu-voxel limit",
                        what, (unsigned long long)n, (double)n / 1073741824.0, (unsigned long long)CG_VOXEL_DENSE_MAX);
}

static cg_result io_error(cg_error *err, const char *what) {
    return cg_error_set(err, CG_ERR_IO, "%s: write failed: %s", what, strerror(errno));
}

/* Occupancy of voxel ijk through the accessor (tiles of 1 included). */
static int occ(cg_vol_acc *a, int32_t i, int32_t j, int32_t k) { return cg_vol_acc_get(a, i, j, k) > 0.5f; }

cg_result cg_write_binvox(const cg_volume *v, FILE *f, cg_error *err) {
    int32_t lo[3] = {0, 0, 0};
    uint64_t d[3] = {1, 1, 1};
    /* an empty volume is a 1^3 empty grid: still a valid file */
    uint64_t n = box(v, lo, d) ? cg_binvox_voxels(v) : 1;
    if (n > CG_VOXEL_DENSE_MAX) return too_big(err, "binvox", n);
    uint64_t D = side(d);
    double h = v->voxel;
    fprintf(f, "#binvox 1\ndim %llu %llu %llu\ntranslate %.9g %.9g %.9g\nscale %.9g\ndata\n", (unsigned long long)D,
            (unsigned long long)D, (unsigned long long)D, v->origin[0] + (lo[0] - 0.5) * h,
            v->origin[1] + (lo[1] - 0.5) * h, v->origin[2] + (lo[2] - 0.5) * h, (double)D * h);
    cg_vol_acc a;
    cg_vol_acc_init(&a, v);
    /* the spec's order: index = x * D * D + z * D + y (y fastest) */
    int cur = -1;
    unsigned run = 0;
    for (uint64_t x = 0; x < D; x++)
        for (uint64_t z = 0; z < D; z++)
            for (uint64_t y = 0; y < D; y++) {
                int o = x < d[0] && y < d[1] && z < d[2] &&
                        occ(&a, lo[0] + (int32_t)x, lo[1] + (int32_t)y, lo[2] + (int32_t)z);
                if (o == cur && run < 255) {
                    run++;
                    continue;
                }
                if (run && (fputc(cur, f) == EOF || fputc((int)run, f) == EOF)) return io_error(err, "binvox");
                cur = o, run = 1;
            }
    if (run && (fputc(cur, f) == EOF || fputc((int)run, f) == EOF)) return io_error(err, "binvox");
    if (ferror(f)) return io_error(err, "binvox");
    return CG_OK;
}

cg_result cg_write_nrrd(const cg_volume *v, FILE *f, cg_error *err) {
    int32_t lo[3] = {0, 0, 0};
    uint64_t d[3] = {1, 1, 1};
    uint64_t n = box(v, lo, d);
    if (n > CG_VOXEL_DENSE_MAX) return too_big(err, "nrrd", n);
    double h = v->voxel;
    fprintf(f,
            "NRRD0004\n# occupancy: 1 occupied, 0 empty\ntype: uint8\ndimension: 3\n"
            "space dimension: 3\nsizes: %llu %llu %llu\nspace directions: (%.9g,0,0) (0,%.9g,0) (0,0,%.9g)\n"
            "kinds: domain domain domain\nencoding: raw\nspace origin: (%.9g,%.9g,%.9g)\n\n",
            (unsigned long long)d[0], (unsigned long long)d[1], (unsigned long long)d[2], h, h, h,
            v->origin[0] + lo[0] * h, v->origin[1] + lo[1] * h, v->origin[2] + lo[2] * h);
    cg_vol_acc a;
    cg_vol_acc_init(&a, v);
    unsigned char *row = malloc(d[0]);
    if (!row) return cg_error_set(err, CG_ERR_NOMEM, "nrrd: out of memory");
    /* x fastest: the first axis of sizes */
    for (uint64_t z = 0; z < d[2]; z++)
        for (uint64_t y = 0; y < d[1]; y++) {
            for (uint64_t x = 0; x < d[0]; x++)
                row[x] = n ? (unsigned char)occ(&a, lo[0] + (int32_t)x, lo[1] + (int32_t)y, lo[2] + (int32_t)z) : 0;
            if (fwrite(row, 1, d[0], f) != d[0]) {
                free(row);
                return io_error(err, "nrrd");
            }
        }
    free(row);
    if (ferror(f)) return io_error(err, "nrrd");
    return CG_OK;
}

/* ---- binvox reader ---------------------------------------------------------- */

/* One header line of buf from *pos (without its newline) into line[];
 * -1 at the end of the buffer or a line longer than the buffer. */
static int header_line(const uint8_t *buf, size_t n, size_t *pos, char *line, size_t cap) {
    size_t i = *pos, k = 0;
    while (i < n && buf[i] != '\n') {
        if (k + 1 >= cap) return -1;
        line[k++] = (char)buf[i++];
    }
    if (i >= n) return -1;
    if (k && line[k - 1] == '\r') k--;
    line[k] = 0;
    *pos = i + 1;
    return 0;
}

int cg_binvox_sniff(const uint8_t *buf, size_t n) { return n >= 7 && !memcmp(buf, "#binvox", 7); }

cg_result cg_read_binvox(const uint8_t *buf, size_t n, const char *src, cg_volume *v, cg_error *err) {
    if (!src) src = "<memory>";
    cg_volume_init(v, 1.0, 0.0f, CG_VOL_FOG);
    char line[256];
    size_t pos = 0;
    if (header_line(buf, n, &pos, line, sizeof line) || strcmp(line, "#binvox 1"))
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: not a binvox 1 header (expected '#binvox 1')", src);
    unsigned long long dim[3] = {0, 0, 0};
    double tr[3] = {0, 0, 0}, scale = 1;
    int have_dim = 0;
    for (int ln = 2;; ln++) {
        if (header_line(buf, n, &pos, line, sizeof line))
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %d: the header ends before 'data'", src, ln);
        if (!strcmp(line, "data")) break;
        char extra;
        if (!strncmp(line, "dim ", 4)) {
            if (sscanf(line + 4, "%llu %llu %llu %c", &dim[0], &dim[1], &dim[2], &extra) != 3 || !dim[0] || !dim[1] ||
                !dim[2] || dim[0] > 1u << 20 || dim[1] > 1u << 20 || dim[2] > 1u << 20)
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %d: dim wants three sizes in 1..2^20, got '%.60s'",
                                    src, ln, line + 4);
            have_dim = 1;
        } else if (!strncmp(line, "translate ", 10)) {
            if (sscanf(line + 10, "%lf %lf %lf %c", &tr[0], &tr[1], &tr[2], &extra) != 3 || !isfinite(tr[0]) ||
                !isfinite(tr[1]) || !isfinite(tr[2]))
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %d: translate wants three finite numbers, got '%.60s'",
                                    src, ln, line + 10);
        } else if (!strncmp(line, "scale ", 6)) {
            if (sscanf(line + 6, "%lf %c", &scale, &extra) != 1 || !(scale > 0) || !isfinite(scale))
                return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %d: scale wants a positive number, got '%.60s'", src,
                                    ln, line + 6);
        } else {
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %d: unknown header field '%.60s'", src, ln, line);
        }
    }
    if (!have_dim) return cg_error_set(err, CG_ERR_PARSE, "%.200s: the header has no dim line", src);
    uint64_t total = (uint64_t)dim[0] * dim[1] * dim[2];
    if (total > CG_VOXEL_DENSE_MAX) return too_big(err, "binvox", total);
    /* the grid's cell (x, y, z) spans translate + scale * [x, x+1] / D, D
     * the longest side: cell centres are cg's voxel centres */
    uint64_t D = side((const uint64_t[3]){dim[0], dim[1], dim[2]});
    v->voxel = scale / (double)D;
    for (int k = 0; k < 3; k++) v->origin[k] = tr[k] + 0.5 * v->voxel;
    snprintf(v->name, sizeof v->name, "occupancy");
    /* run-length pairs (value 0 or 1, count 1..255) in x, z, y order (y fastest) */
    uint64_t at = 0;
    const uint64_t ny = dim[1], nz = dim[2];
    while (pos + 1 < n && at < total) {
        unsigned val = buf[pos], cnt = buf[pos + 1];
        if (val > 1 || cnt == 0)
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: run (%u, %u): values are 0 or 1, counts 1..255", src,
                                pos, val, cnt);
        if (at + cnt > total)
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: a run passes the %llu voxels of dim", src, pos,
                                (unsigned long long)total);
        for (unsigned q = 0; val && q < cnt; q++) {
            uint64_t i = at + q, x = i / (ny * nz), z = (i / ny) % nz, y = i % ny;
            if (cg_volume_set(v, (int32_t)x, (int32_t)y, (int32_t)z, 1.0f, 1)) {
                cg_volume_free(v);
                return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory", src);
            }
        }
        at += cnt, pos += 2;
    }
    if (at < total) {
        cg_volume_free(v);
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: the data ends after %llu of %llu voxels", src, pos,
                            (unsigned long long)at, (unsigned long long)total);
    }
    if (pos != n) {
        cg_volume_free(v);
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: byte %zu: %zu bytes after the last voxel", src, pos, n - pos);
    }
    /* uniform occupied 8^3 blocks become tiles, as cg-voxelize makes them */
    for (uint32_t li = v->nleaves; li-- > 0;) {
        cg_vol_leaf *l = v->leaves[li];
        if (cg_vol_leaf_count_active(l) == CG_VOL_LEAF_VOXELS &&
            cg_volume_set_tile(v, l->origin[0], l->origin[1], l->origin[2], 1.0f)) {
            cg_volume_free(v);
            return cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory", src);
        }
    }
    return CG_OK;
}
