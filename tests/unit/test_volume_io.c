/* test_volume_io.c - the native volume stream (lib/volume/cg_volume_io.h,
 * doc/volume-format.md): exact round trips, every truncation refused,
 * damaged headers and records refused with the byte offset, NaN refused,
 * format sniffing and the file functions. */
#include "cg_volume_io.h"
#include "test.h"

#include <stdint.h>
#include <unistd.h>

/* A level set sphere band plus a few odd leaves and tiles, so every
 * encoding and record kind appears. */
static void make_volume(cg_volume *v) {
    cg_volume_init(v, 0.25, 0.75f, CG_VOL_LEVEL_SET);
    v->origin[0] = -1.5, v->origin[1] = 2.0, v->origin[2] = 0.125;
    strcpy(v->name, "ball");
    for (int i = -12; i <= 12; i++)
        for (int j = -12; j <= 12; j++)
            for (int k = -12; k <= 12; k++) {
                double d = (sqrt((double)(i * i + j * j + k * k)) - 9.0) * v->voxel;
                if (fabs(d) < 0.6) cg_volume_set(v, i, j, k, (float)d, 1);
            }
    cg_volume_signed_flood_fill(v);
    /* a leaf with arbitrary inactive values (full encoding) */
    cg_volume_set(v, 100, 3, -70, 0.5f, 1);
    cg_volume_set(v, 101, 3, -70, 0.123f, 0);
    /* a node of tiles alone, one of them non-background; a background-only node */
    cg_volume_set_tile(v, 200, 0, 0, -0.75f);
    cg_volume_set_tile(v, 208, 8, 0, 0.3f);
    cg_volume_touch_node(v, -640, 64, 64);
    /* -0.0 background sign bit */
    cg_volume_set(v, -300, 0, 0, -0.75f, 0);
}

static int volumes_equal(const cg_volume *a, const cg_volume *b) {
    if (a->voxel != b->voxel || a->background != b->background || a->grid_class != b->grid_class) return 0;
    if (memcmp(a->origin, b->origin, sizeof a->origin) || strcmp(a->name, b->name)) return 0;
    if (a->nleaves != b->nleaves || a->nnodes != b->nnodes) return 0;
    for (uint32_t i = 0; i < a->nleaves; i++) {
        const cg_vol_leaf *x = a->leaves[i], *y = b->leaves[i];
        if (memcmp(x->origin, y->origin, sizeof x->origin) || memcmp(x->active, y->active, sizeof x->active) ||
            memcmp(x->v, y->v, sizeof x->v))
            return 0;
    }
    for (uint32_t i = 0; i < a->nnodes; i++) {
        const cg_vol_node *x = a->nodes[i], *y = b->nodes[i];
        if (memcmp(x->origin, y->origin, sizeof x->origin) || memcmp(x->child, y->child, sizeof x->child)) return 0;
        for (unsigned s = 0; s < CG_VOL_NODE_SLOTS; s++) {
            int leaf = (int)((x->child[s >> 6] >> (s & 63)) & 1u);
            if (leaf ? x->leaf[s] != y->leaf[s] : memcmp(&x->tile[s], &y->tile[s], 4)) return 0;
        }
    }
    return 1;
}

static uint8_t *to_bytes(const cg_volume *v, size_t *n) {
    char *buf = NULL;
    FILE *f = open_memstream(&buf, n);
    cg_error err = {0};
    cg_result r = cg_volume_write(f, v, &err);
    fclose(f);
    if (r != CG_OK) {
        fprintf(stderr, "   write: %s\n", err.msg);
        free(buf);
        return NULL;
    }
    return (uint8_t *)buf;
}

static uint32_t crc32_of(const uint8_t *p, size_t n) {
    static uint32_t t[256];
    if (!t[1])
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) c = t[(c ^ p[i]) & 0xff] ^ (c >> 8);
    return ~c;
}
/* After editing bytes: a valid CRC again, so the structure checks are reached. */
static void reseal(uint8_t *p, size_t n) {
    uint32_t c = crc32_of(p, n - 4);
    for (int i = 0; i < 4; i++) p[n - 4 + i] = (uint8_t)(c >> (8 * i));
}
static void put32(uint8_t *p, uint32_t x) {
    for (int i = 0; i < 4; i++) p[i] = (uint8_t)(x >> (8 * i));
}

static void test_round_trip(void) {
    cg_volume v, w;
    make_volume(&v);
    size_t n;
    uint8_t *b = to_bytes(&v, &n);
    REQUIRE(b);
    CHECK(cg_volume_sniff(b, n) == CG_VOLFMT_NATIVE);
    cg_error err = {0};
    CHECK(cg_volume_read_mem(b, n, "rt.cgv", &w, &err) == CG_OK);
    if (err.msg[0]) fprintf(stderr, "   %s\n", err.msg);
    CHECK(volumes_equal(&v, &w));
    cg_volume_stats sa, sb;
    cg_volume_stats_compute(&v, &sa);
    cg_volume_stats_compute(&w, &sb);
    CHECK_EQ(sa.active_voxels, sb.active_voxels);
    CHECK(sa.active_voxels > 1000);
    CHECK_EQ(cg_volume_get(&w, 200, 0, 0), -0.75f);
    CHECK_EQ(cg_volume_get(&w, 101, 3, -70) == 0.123f, 1);
    /* and written again, the same bytes */
    size_t n2;
    uint8_t *b2 = to_bytes(&w, &n2);
    CHECK(b2 && n2 == n && !memcmp(b, b2, n));
    free(b2);
    /* the sparse encoding pays: a narrow band costs ~4 bytes a voxel */
    CHECK(n < sa.active_voxels * 8 + 4096 * 4);
    cg_volume_free(&w);
    /* an empty volume */
    cg_volume e;
    cg_volume_init(&e, 2.0, 1.0f, CG_VOL_FOG);
    e.name[0] = 0;
    free(b);
    b = to_bytes(&e, &n);
    REQUIRE(b);
    CHECK_EQ(n, 76);
    CHECK(cg_volume_read_mem(b, n, "e.cgv", &w, &err) == CG_OK);
    CHECK(volumes_equal(&e, &w));
    cg_volume_free(&w);
    free(b);
    cg_volume_free(&v);
}

/* Every prefix of a valid stream is refused (with the source named), and
 * none crashes. */
static void test_truncations(void) {
    cg_volume v, w;
    make_volume(&v);
    size_t n;
    uint8_t *b = to_bytes(&v, &n);
    REQUIRE(b);
    int refused = 0, named = 0;
    for (size_t k = 0; k < n; k++) {
        uint8_t *c = malloc(k ? k : 1); /* exact size: ASan sees any overread */
        memcpy(c, b, k);
        cg_error err = {0};
        if (cg_volume_read_mem(c, k, "t.cgv", &w, &err) != CG_OK) refused++;
        else cg_volume_free(&w);
        if (!strncmp(err.msg, "t.cgv: byte ", 12)) named++;
        CHECK_EQ(w.nleaves, 0);
        free(c);
    }
    CHECK_EQ(refused, n);
    CHECK_EQ(named, n);
    /* the same prefixes with the length and CRC made right: the records
     * run out of bytes, the parser must notice (every length up to 3000,
     * then a stride) */
    refused = 0;
    int tried = 0;
    for (size_t k = 76; k < n; k += k < 3000 ? 1 : 13) {
        uint8_t *c = malloc(k);
        memcpy(c, b, k);
        for (int i = 0; i < 8; i++) c[8 + i] = (uint8_t)((uint64_t)k >> (8 * i));
        reseal(c, k);
        cg_error err = {0};
        tried++;
        if (cg_volume_read_mem(c, k, "t.cgv", &w, &err) != CG_OK) refused++;
        else cg_volume_free(&w);
        free(c);
    }
    CHECK_EQ(refused, tried);
    /* one byte more is refused too */
    uint8_t *c = malloc(n + 1);
    memcpy(c, b, n);
    c[n] = 0;
    cg_error err = {0};
    CHECK(cg_volume_read_mem(c, n + 1, "t.cgv", &w, &err) != CG_OK);
    CHECK(strstr(err.msg, "after the end") != NULL);
    free(c);
    free(b);
    cg_volume_free(&v);
}

/* Bit flips anywhere: the CRC refuses them.  In the header, with the CRC
 * made right again: the field checks refuse them (or the flip is harmless
 * and the stream reads). */
static void test_bit_flips(void) {
    cg_volume v, w;
    make_volume(&v);
    size_t n;
    uint8_t *b = to_bytes(&v, &n);
    REQUIRE(b);
    uint8_t *c = malloc(n);
    int crc_refused = 0, flips = 0;
    for (size_t at = 0; at < n; at += 1 + at / 7) {
        for (int bit = 0; bit < 8; bit += 3) {
            memcpy(c, b, n);
            c[at] ^= (uint8_t)(1u << bit);
            cg_error err = {0};
            flips++;
            if (cg_volume_read_mem(c, n, "f.cgv", &w, &err) != CG_OK) crc_refused++;
            else cg_volume_free(&w);
        }
    }
    CHECK_EQ(crc_refused, flips);
    /* header fields, resealed: each flip in the counts, class, flags, name
     * length, voxel size exponent is refused */
    static const size_t fields[] = {8, 15, 23, 53, 56, 59, 60, 63, 64, 68};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++) {
        for (int bit = 0; bit < 8; bit++) {
            memcpy(c, b, n);
            c[fields[f]] ^= (uint8_t)(1u << bit);
            reseal(c, n);
            cg_error err = {0};
            cg_result r = cg_volume_read_mem(c, n, "h.cgv", &w, &err);
            if (r == CG_OK) {
                /* the voxel size's sign bit or the lowest exponent bit may
                 * leave a valid number; nothing else may */
                int harmless = fields[f] == 23 && bit != 7;
                if (!harmless) fprintf(stderr, "   flip byte %zu bit %d accepted\n", fields[f], bit);
                CHECK(harmless);
                cg_volume_free(&w);
            } else {
                CHECK(!strncmp(err.msg, "h.cgv: byte ", 12));
            }
        }
    }
    free(c);
    free(b);
    cg_volume_free(&v);
}

/* One small volume, edited record by record (CRC resealed): the messages. */
static void test_records(void) {
    cg_volume v, w;
    cg_volume_init(&v, 1.0, 3.0f, CG_VOL_LEVEL_SET);
    cg_volume_set(&v, 1, 2, 3, 0.5f, 1);
    cg_volume_set(&v, 9, 2, 3, -0.5f, 1);
    cg_volume_set_tile(&v, 16, 0, 0, 1.0f); /* slot 128 */
    size_t n;
    uint8_t *b = to_bytes(&v, &n);
    REQUIRE(b);
    /* header 72 + name "surface" 7 = 79: node at 79 (76 bytes + one tile),
     * leaf 0 at 159, leaf 1 at 159 + 141 + 4 = 304 */
    REQUIRE(n == 79 + 80 + 2 * 145 + 4);
    uint8_t *c = malloc(n);
    cg_error err = {0};
#define EDIT_EXPECT(stmt, text)                                                              \
    do {                                                                                     \
        memcpy(c, b, n);                                                                     \
        stmt;                                                                                \
        reseal(c, n);                                                                        \
        memset(&err, 0, sizeof err);                                                         \
        CHECK(cg_volume_read_mem(c, n, "x.cgv", &w, &err) != CG_OK);                         \
        if (!strstr(err.msg, text)) fprintf(stderr, "   got '%s', wanted '%s'\n", err.msg, text); \
        CHECK(strstr(err.msg, text) != NULL);                                                \
    } while (0)
    EDIT_EXPECT(put32(c + 159, 3), "x.cgv: byte 159: leaf origin (3,0,0) is not a multiple of 8");
    EDIT_EXPECT(put32(c + 304, 0), "x.cgv: byte 304: leaf (0,0,0) appears twice");
    EDIT_EXPECT(put32(c + 304, 16), "x.cgv: byte 304: leaf (16,0,0) lies on a tile");
    EDIT_EXPECT(put32(c + 79, 32), "byte 79: node origin (32,0,0) is not a multiple of 64");
    EDIT_EXPECT(put32(c + 83, 0x40000000u), "beyond");
    EDIT_EXPECT(put32(c + 159, 512), "lies in no node");
    EDIT_EXPECT(c[171] = 7, "byte 171: leaf (0,0,0): encoding 7");
    EDIT_EXPECT(put32(c + 56, 0xffffffu), "need at least");
    EDIT_EXPECT(put32(c + 60, 0x40000000u), "need at least");
    EDIT_EXPECT(put32(c + 60, 1), "bytes after the last leaf");
    EDIT_EXPECT(put32(c + 52, 9), "byte 52: grid class 9");
    EDIT_EXPECT(put32(c + 48, 0x7fc00000u), "byte 48: background value is not finite");
    EDIT_EXPECT(put32(c + 64, 64), "byte 64: grid name of 64 bytes");
    EDIT_EXPECT(put32(c + 68, 2), "byte 68: flags");
    EDIT_EXPECT(c[72] = 0, "NUL");
    EDIT_EXPECT(put32(c + 155, 0x7fc00000u), "byte 155: node (0,0,0): tile 128 is NaN");
    /* NaN and Inf voxel values: the active value of leaf 0 follows origin,
     * encoding and two masks: 159 + 141 */
    EDIT_EXPECT(put32(c + 300, 0x7fc00000u), "byte 300: leaf (0,0,0): voxel 83 is NaN");
    EDIT_EXPECT(put32(c + 300, 0x7f800000u), "is infinite");
    /* a sign bit on an active voxel (voxel 83 = word 1 bit 19) */
    EDIT_EXPECT(c[159 + 77 + 8 + 2] |= 0x08, "sign bits set on active voxels");
    /* every prefix, length and CRC made right: refused, never a crash */
    int refused = 0;
    for (size_t k = 76; k < n; k++) {
        uint8_t *d = malloc(k);
        memcpy(d, b, k);
        for (int i = 0; i < 8; i++) d[8 + i] = (uint8_t)((uint64_t)k >> (8 * i));
        reseal(d, k);
        if (cg_volume_read_mem(d, k, "x.cgv", &w, &err) != CG_OK) refused++;
        else cg_volume_free(&w);
        free(d);
    }
    CHECK_EQ(refused, n - 76);
    /* not reached without the CRC: a flip with the old CRC says damaged */
    memcpy(c, b, n);
    c[200] ^= 1;
    CHECK(cg_volume_read_mem(c, n, "x.cgv", &w, &err) != CG_OK);
    CHECK(strstr(err.msg, "checksum mismatch") != NULL);
    free(c);
    free(b);
    cg_volume_free(&v);
    /* the writer refuses nothing it made; NaN values written are refused on read */
    cg_volume_init(&v, 1.0, 3.0f, CG_VOL_FOG);
    cg_volume_set(&v, 0, 0, 0, NAN, 1);
    b = to_bytes(&v, &n);
    REQUIRE(b);
    CHECK(cg_volume_read_mem(b, n, "nan.cgv", &w, &err) != CG_OK);
    CHECK(strstr(err.msg, "NaN") != NULL);
    free(b);
    cg_volume_free(&v);
}

static void test_sniff_and_files(void) {
    static const uint8_t vdb[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    CHECK_EQ(cg_volume_sniff(vdb, 8), CG_VOLFMT_VDB);
    CHECK_EQ(cg_volume_sniff(vdb, 3), 0);
    CHECK_EQ(cg_volume_sniff((const uint8_t *)"ply\nformat", 10), 0);
    CHECK_EQ(cg_volume_format_by_name("VDB"), CG_VOLFMT_VDB);
    CHECK_EQ(cg_volume_format_by_name("ply"), 0);
    CHECK_EQ(cg_volume_format_by_path("a/b.cgv"), CG_VOLFMT_NATIVE);
    CHECK_EQ(cg_volume_format_by_path("a.b/c"), 0);
    cg_error err = {0};
    cg_volume w;
    /* .vdb without the hook: a clear error */
    CHECK(cg_volume_read_any(vdb, 8, "x.vdb", NULL, &w, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "x.vdb: OpenVDB support not built") != NULL);
    CHECK(cg_volume_read_any((const uint8_t *)"solid x\n", 8, "x.stl", NULL, &w, &err) == CG_ERR_PARSE);
    /* files, atomically */
    cg_volume v;
    make_volume(&v);
    char dir[] = "/tmp/cgvolioXXXXXX";
    REQUIRE(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/v.cgv", dir);
    CHECK(cg_volume_write_file(&v, path, NULL, NULL, &err) == CG_OK);
    CHECK(cg_volume_read_file(path, NULL, &w, &err) == CG_OK);
    CHECK(volumes_equal(&v, &w));
    cg_volume_free(&w);
    cg_volume_read_options ro = {.grid = "other"};
    CHECK(cg_volume_read_file(path, &ro, &w, &err) != CG_OK);
    CHECK(strstr(err.msg, "no grid 'other'") != NULL);
    ro.grid = "ball";
    CHECK(cg_volume_read_file(path, &ro, &w, &err) == CG_OK);
    cg_volume_free(&w);
    char p2[256];
    snprintf(p2, sizeof p2, "%s/v.vdb", dir);
    CHECK(cg_volume_write_file(&v, p2, NULL, NULL, &err) == CG_ERR_UNSUPPORTED);
    CHECK(access(p2, F_OK) != 0); /* nothing left behind */
    snprintf(p2, sizeof p2, "%s/v.xyz", dir);
    CHECK(cg_volume_write_file(&v, p2, NULL, NULL, &err) == CG_ERR_UNSUPPORTED);
    CHECK(strstr(err.msg, "use -f cgv") != NULL);
    CHECK(cg_volume_write_file(&v, p2, "cgv", NULL, &err) == CG_OK);
    unlink(p2);
    unlink(path);
    rmdir(dir);
    cg_volume_free(&v);
}

int main(void) {
    RUN(test_round_trip);
    RUN(test_truncations);
    RUN(test_bit_flips);
    RUN(test_records);
    RUN(test_sniff_and_files);
    return TEST_RESULT();
}
