/* test_openvdb.c - the OpenVDB bridge (bridge/openvdb/cg_openvdb.h): our
 * volumes written as .vdb read back through OpenVDB with the same voxels,
 * masks, tiles, class, name and transform; the corpus .vdb files read with
 * the counts MANIFEST.md gives and survive .vdb -> cg -> .vdb -> cg; grids
 * picked by name; damaged .vdb files fail with one line, never a crash. */
#define _GNU_SOURCE /* memmem */
#include "cg_volume_io.h"
#include "test.h"

#include <stdint.h>

#ifndef CG_HAVE_OPENVDB
static void test_bridge(void) { NEED_BRIDGE("OpenVDB", 0); }
int main(void) {
    RUN(test_bridge);
    return TEST_RESULT();
}
#else
#include "cg_openvdb.h"

static uint8_t *vdb_bytes(const cg_volume *v, size_t *n) {
    char *buf = NULL;
    FILE *f = open_memstream(&buf, n);
    cg_error err = {0};
    cg_result r = cg_openvdb_write(f, v, &err);
    fclose(f);
    if (r != CG_OK) {
        fprintf(stderr, "   cg_openvdb_write: %s\n", err.msg);
        free(buf);
        return NULL;
    }
    return (uint8_t *)buf;
}

static uint8_t *file_bytes(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc((size_t)len);
    *n = fread(b, 1, (size_t)len, f);
    fclose(f);
    return b;
}

/* Every voxel of a's leaves and every tile of a's nodes, looked up in b. */
static int same_voxels(const cg_volume *a, const cg_volume *b) {
    for (uint32_t i = 0; i < a->nleaves; i++) {
        const cg_vol_leaf *l = a->leaves[i];
        for (unsigned o = 0; o < CG_VOL_LEAF_VOXELS; o++) {
            int32_t x = l->origin[0] + (int32_t)(o >> 6), y = l->origin[1] + (int32_t)((o >> 3) & 7),
                    z = l->origin[2] + (int32_t)(o & 7);
            float va = l->v[o], vb = cg_volume_get(b, x, y, z);
            if (memcmp(&va, &vb, 4) || cg_vol_leaf_is_active(l, o) != cg_volume_is_active(b, x, y, z)) {
                fprintf(stderr, "   voxel (%d,%d,%d): %g/%d vs %g/%d\n", x, y, z, va, cg_vol_leaf_is_active(l, o), vb,
                        cg_volume_is_active(b, x, y, z));
                return 0;
            }
        }
    }
    for (uint32_t n = 0; n < a->nnodes; n++) {
        const cg_vol_node *nd = a->nodes[n];
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            if ((nd->child[s >> 6] >> (s & 63)) & 1u) continue;
            int32_t x = nd->origin[0] + (int32_t)(s >> 6) * 8, y = nd->origin[1] + (int32_t)((s >> 3) & 7) * 8,
                    z = nd->origin[2] + (int32_t)(s & 7) * 8;
            if (cg_volume_get(b, x + 3, y + 5, z + 7) != nd->tile[s]) {
                fprintf(stderr, "   tile (%d,%d,%d): %g vs %g\n", x, y, z, nd->tile[s], cg_volume_get(b, x, y, z));
                return 0;
            }
        }
    }
    return 1;
}

static void make_volume(cg_volume *v, cg_vol_class cls) {
    cg_volume_init(v, 0.125, 0.5f, cls);
    v->origin[0] = 1.25, v->origin[1] = -3.0, v->origin[2] = 0.0625;
    strcpy(v->name, "shape");
    for (int i = -20; i <= 20; i++)
        for (int j = -20; j <= 20; j++)
            for (int k = -20; k <= 20; k++) {
                double d = (sqrt((double)(i * i + j * j + k * k)) - 15.0) * v->voxel;
                if (fabs(d) < 0.4) cg_volume_set(v, i, j, k, (float)d, 1);
            }
    if (cls == CG_VOL_LEVEL_SET) cg_volume_signed_flood_fill(v);
    cg_volume_set(v, 300, -7, 65, 0.25f, 0); /* an odd inactive value */
    cg_volume_set_tile(v, 128, 0, 0, 0.125f);
    cg_volume_set_tile(v, 136, 8, 0, -0.5f);
}

static void test_write_read(void) {
    static const cg_vol_class classes[] = {CG_VOL_LEVEL_SET, CG_VOL_FOG, CG_VOL_UNSIGNED, CG_VOL_UNKNOWN};
    for (size_t c = 0; c < 4; c++) {
        cg_volume v, w;
        make_volume(&v, classes[c]);
        size_t n;
        uint8_t *b = vdb_bytes(&v, &n);
        REQUIRE(b);
        CHECK_EQ(cg_volume_sniff(b, n), CG_VOLFMT_VDB);
        cg_error err = {0};
        if (cg_openvdb_read(b, n, "w.vdb", NULL, &w, &err) != CG_OK) {
            fprintf(stderr, "   %s\n", err.msg);
            CHECK(0);
            free(b);
            cg_volume_free(&v);
            continue;
        }
        cg_volume_stats sa, sb;
        cg_volume_stats_compute(&v, &sa);
        cg_volume_stats_compute(&w, &sb);
        CHECK_EQ(sb.active_voxels, sa.active_voxels);
        CHECK_EQ(sb.leaves, sa.leaves);
        CHECK_EQ(sb.tiles, sa.tiles);
        CHECK(w.grid_class == classes[c]);
        CHECK(!strcmp(w.name, "shape"));
        CHECK_EQ(w.voxel == v.voxel, 1);
        CHECK(!memcmp(w.origin, v.origin, sizeof v.origin));
        CHECK_EQ(w.background == v.background, 1);
        CHECK(same_voxels(&v, &w));
        CHECK(same_voxels(&w, &v));
        /* and back to .vdb: the same voxels again */
        size_t n2;
        uint8_t *b2 = vdb_bytes(&w, &n2);
        cg_volume x;
        CHECK(b2 && cg_openvdb_read(b2, n2, "w2.vdb", NULL, &x, &err) == CG_OK);
        CHECK(same_voxels(&v, &x));
        cg_volume_free(&x);
        free(b2);
        /* grids by name */
        CHECK(cg_openvdb_read(b, n, "w.vdb", "shape", &x, &err) == CG_OK);
        cg_volume_free(&x);
        CHECK(cg_openvdb_read(b, n, "w.vdb", "density", &x, &err) == CG_ERR_INVALID);
        CHECK(strstr(err.msg, "w.vdb: no grid 'density' (grids: 'shape' float)") != NULL);
        CHECK_EQ(x.nleaves, 0);
        /* a grid of another type: the type string patched (int32 has
         * float's size, so the rest still parses) */
        if (c == 0) {
            const char *ft = "Tree_float_5_4_3";
            uint8_t *at = memmem(b, n, ft, strlen(ft));
            CHECK(at != NULL);
            if (at) {
                memcpy(at, "Tree_int32_5_4_3", strlen(ft));
                CHECK(cg_openvdb_read(b, n, "i.vdb", "shape", &x, &err) == CG_ERR_UNSUPPORTED);
                CHECK(strstr(err.msg, "i.vdb: grid 'shape' is int32, not float") != NULL);
                CHECK(cg_openvdb_read(b, n, "i.vdb", NULL, &x, &err) == CG_ERR_UNSUPPORTED);
                CHECK(strstr(err.msg, "i.vdb: no float grid (grids: 'shape' int32)") != NULL);
                if (!strstr(err.msg, "int32")) fprintf(stderr, "   %s\n", err.msg);
            }
        }
        free(b);
        cg_volume_free(&w);
        cg_volume_free(&v);
    }
}

typedef struct corpus {
    const char *file, *name;
    uint64_t active;
    double voxel;
} corpus;
/* MANIFEST.md: "volume: spot, 190092 active voxels, voxel size 0.01342" */
static const corpus files[] = {
    {"formats/vdb/spot_levelset.vdb", "spot", 190092, 0.01342},
    {"more/formats/vdb/fertility_levelset.vdb", "fertility", 146955, 1.556},
};

static void test_corpus(void) {
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        const char *p = t_data(files[i].file);
        if (!p) {
            NOTE_SKIP_DATA(files[i].file);
            continue;
        }
        cg_volume v, w;
        cg_error err = {0};
        cg_volume_read_options ro = {.vdb_read = cg_openvdb_read};
        if (cg_volume_read_file(p, &ro, &v, &err) != CG_OK) {
            fprintf(stderr, "   %s\n", err.msg);
            CHECK(0);
            continue;
        }
        cg_volume_stats s;
        cg_volume_stats_compute(&v, &s);
        CHECK_EQ(s.active_voxels, files[i].active);
        CHECK_NEAR(v.voxel, files[i].voxel, 0.0005 * files[i].voxel + 1e-4);
        CHECK(v.grid_class == CG_VOL_LEVEL_SET);
        CHECK(!strcmp(v.name, files[i].name));
        /* a level set: active values within the band, interior exists */
        CHECK(s.value_min >= -v.background * 1.0001f && s.value_max <= v.background * 1.0001f);
        CHECK(s.interior_voxels > 0);
        /* .vdb -> cg -> .vdb -> cg: the same voxels */
        size_t n;
        uint8_t *b = vdb_bytes(&v, &n);
        CHECK(b && cg_openvdb_read(b, n, "again.vdb", NULL, &w, &err) == CG_OK);
        CHECK(same_voxels(&v, &w));
        cg_volume_free(&w);
        free(b);
        cg_volume_free(&v);
    }
}

/* Truncated and damaged .vdb: an error of one line naming the file. */
static void test_damaged(void) {
    NEED_DATA(p, "formats/vdb/spot_levelset.vdb");
    size_t n;
    uint8_t *b = file_bytes(p, &n);
    REQUIRE(b && n > 4096);
    int refused = 0, tried = 0, one_line = 0;
    size_t cuts[64];
    int nc = 0;
    for (size_t k = 0; k < 300 && nc < 40; k += 7) cuts[nc++] = k; /* the header */
    for (int i = 1; nc < 64; i++) cuts[nc++] = n / 25 * (size_t)i;
    for (int i = 0; i < nc; i++) {
        if (cuts[i] >= n) continue;
        cg_volume w;
        cg_error err = {0};
        uint8_t *c = malloc(cuts[i] ? cuts[i] : 1);
        memcpy(c, b, cuts[i]);
        tried++;
        if (cg_openvdb_read(c, cuts[i], "cut.vdb", NULL, &w, &err) != CG_OK) {
            refused++;
            one_line += !strchr(err.msg, '\n') && !strncmp(err.msg, "cut.vdb: ", 9);
        } else {
            cg_volume_free(&w);
        }
        free(c);
    }
    CHECK_EQ(refused, tried);
    CHECK_EQ(one_line, tried);
    /* bytes flipped in the grid descriptor area (name, type) */
    for (size_t at = 8; at < 200; at += 11) {
        cg_volume w;
        cg_error err = {0};
        uint8_t *c = malloc(n);
        memcpy(c, b, n);
        c[at] ^= 0x5a;
        if (cg_openvdb_read(c, n, "flip.vdb", NULL, &w, &err) == CG_OK) cg_volume_free(&w);
        else CHECK(!strchr(err.msg, '\n'));
        free(c);
    }
    free(b);
}

int main(void) {
    RUN(test_write_read);
    RUN(test_corpus);
    RUN(test_damaged);
    return TEST_RESULT();
}
#endif
