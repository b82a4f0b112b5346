/* cg_voxel_io.c - binvox and NRRD writers for occupancy volumes
 * (cg_voxel_io.h). */
#include "cg_voxel_io.h"

#include <errno.h>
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
