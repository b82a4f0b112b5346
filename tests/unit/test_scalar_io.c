/* test_scalar_io.c - NRRD and MetaImage scalar volumes (lib/volume/cg_scalar_io.h):
 * types, both byte orders, spacing, origin and flipped axes, attached and
 * detached data, gzip/zlib when built, every truncation refused, bad
 * headers refused with the line, and the dispatch of cg_volume_read_any. */
#include "cg_scalar_io.h"
#include "cg_volume_io.h"
#include "test.h"

#include <stdint.h>
#include <stdio.h>
#include <unistd.h>
#if __has_include(<zlib.h>)
#include <zlib.h>
#define T_ZLIB 1
#endif

enum { NX = 5, NY = 4, NZ = 3 };

/* Sample value at file position (x, y, z): distinct, with negatives for signed types. */
static double val(int x, int y, int z, int sgn) { return x + 10 * y + 50 * z - (sgn ? 40 : 0); }

typedef struct { uint8_t *b; size_t n, cap; } buf;
static void put(buf *o, const void *p, size_t n) {
    if (o->n + n > o->cap) o->b = realloc(o->b, o->cap = (o->n + n) * 2 + 64);
    memcpy(o->b + o->n, p, n);
    o->n += n;
}
static void puts_(buf *o, const char *s) { put(o, s, strlen(s)); }

/* The samples, x fastest, as type "u8" / "i16" / "f32", in the byte order. */
static void put_samples(buf *o, const char *type, int big) {
    for (int z = 0; z < NZ; z++)
        for (int y = 0; y < NY; y++)
            for (int x = 0; x < NX; x++) {
                uint8_t b[4];
                int size;
                if (!strcmp(type, "u8")) {
                    b[0] = (uint8_t)val(x, y, z, 0);
                    size = 1;
                } else if (!strcmp(type, "i16")) {
                    uint16_t u = (uint16_t)(int16_t)val(x, y, z, 1);
                    b[0] = (uint8_t)(u & 255), b[1] = (uint8_t)(u >> 8);
                    size = 2;
                } else {
                    float f = (float)(val(x, y, z, 1) + 0.25);
                    uint32_t u;
                    memcpy(&u, &f, 4);
                    for (int q = 0; q < 4; q++) b[q] = (uint8_t)(u >> (8 * q));
                    size = 4;
                }
                if (big)
                    for (int q = 0; q < size / 2; q++) {
                        uint8_t t = b[q];
                        b[q] = b[size - 1 - q], b[size - 1 - q] = t;
                    }
                put(o, b, (size_t)size);
            }
}

static void check_volume(const cg_volume *v, double voxel, const double origin[3], const char *type, int flipx) {
    int sgn = strcmp(type, "u8") != 0;
    double add = !strcmp(type, "f32") ? 0.25 : 0;
    CHECK_NEAR(v->voxel, voxel, 1e-12);
    CHECK(v->grid_class == CG_VOL_FOG);
    double ox = origin[0] + (flipx ? -voxel * (NX - 1) : 0);
    CHECK_NEAR(v->origin[0], ox, 1e-9);
    CHECK_NEAR(v->origin[1], origin[1], 1e-9);
    CHECK_NEAR(v->origin[2], origin[2], 1e-9);
    CHECK_NEAR(v->background, val(0, 0, 0, sgn) + add, 1e-6);
    int bad = 0;
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NY; j++)
            for (int k = 0; k < NZ; k++) {
                int x = flipx ? NX - 1 - i : i;
                if (fabs(cg_volume_get(v, i, j, k) - (val(x, j, k, sgn) + add)) > 1e-6) bad++;
                if (!cg_volume_is_active(v, i, j, k)) bad++;
            }
    CHECK_EQ(bad, 0);
    cg_volume_stats st;
    cg_volume_stats_compute(v, &st);
    CHECK_EQ(st.active_voxels, NX * NY * NZ);
}

static void nrrd_header(buf *o, const char *type, const char *endian, const char *extra) {
    char h[1024];
    snprintf(h, sizeof h, "NRRD0004\n# made by test_scalar_io\ntype: %s\ndimension: 3\nsizes: %d %d %d\n%s%s%s", type,
             NX, NY, NZ, endian ? "endian: " : "", endian ? endian : "", endian ? "\n" : "");
    puts_(o, h);
    puts_(o, extra);
}

static int read_ok(const buf *o, cg_volume *v) {
    cg_error err = {0};
    cg_result r = cg_volume_read_any(o->b, o->n, "t.nrrd", NULL, v, &err);
    if (r != CG_OK) fprintf(stderr, "  read: %s\n", err.msg);
    return r == CG_OK;
}

/* Every proper prefix is refused. */
static void all_truncations_fail(const buf *o, const char *name) {
    int accepted = 0;
    for (size_t n = 0; n < o->n; n++) {
        cg_volume v;
        cg_error err = {0};
        if (cg_volume_read_any(o->b, n, name, NULL, &v, &err) == CG_OK) accepted++, cg_volume_free(&v);
        else if (!strstr(err.msg, name)) accepted += 1000;
    }
    CHECK_EQ(accepted, 0);
}

static void test_nrrd(void) {
    static const double o0[3] = {0, 0, 0}, o1[3] = {1.5, -2, 3.25};
    cg_volume v;
    /* uint8, no endian needed, no spacing: voxel 1 */
    buf o = {0};
    nrrd_header(&o, "unsigned char", NULL, "encoding: raw\n\n");
    put_samples(&o, "u8", 0);
    CHECK(cg_volume_sniff(o.b, o.n) == CG_VOLFMT_NRRD);
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 1.0, o0, "u8", 0);
    cg_volume_free(&v);
    all_truncations_fail(&o, "t.nrrd");
    /* int16 both byte orders, spacings, origin */
    for (int big = 0; big < 2; big++) {
        o.n = 0;
        nrrd_header(&o, big ? "short" : "int16", big ? "big" : "little",
                    "encoding: raw\nspace: left-posterior-superior\nspacings: 0.5 0.5 0.5\n"
                    "space origin: (1.5,-2, 3.25)\nkinds: domain domain domain\nkey:=value: x\n\n");
        put_samples(&o, "i16", big);
        REQUIRE(read_ok(&o, &v));
        check_volume(&v, 0.5, o1, "i16", 0);
        cg_volume_free(&v);
        if (!big) all_truncations_fail(&o, "t.nrrd");
    }
    /* float, space directions with x flipped */
    o.n = 0;
    nrrd_header(&o, "float", "little",
                "encoding: raw\nspace dimension: 3\nspace directions: (-0.25,0,0) (0,0.25,0) (0,0,0.25)\n"
                "space origin: (1.5,-2,3.25)\n\n");
    put_samples(&o, "f32", 0);
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 0.25, o1, "f32", 1);
    cg_volume_free(&v);
    /* byte skip -1 ignores junk before the data; trailing bytes are ignored */
    o.n = 0;
    nrrd_header(&o, "uint8", NULL, "byte skip: -1\n\nJUNK");
    put_samples(&o, "u8", 0);
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 1.0, o0, "u8", 0);
    cg_volume_free(&v);
    free(o.b);
}

static void bad(const char *extra_after_magic, const char *want, int line) {
    buf o = {0};
    puts_(&o, "NRRD0004\n");
    puts_(&o, extra_after_magic);
    puts_(&o, "\n");
    put_samples(&o, "i16", 0);
    cg_volume v;
    cg_error err = {0};
    cg_result r = cg_volume_read_any(o.b, o.n, "bad.nrrd", NULL, &v, &err);
    CHECK(r != CG_OK);
    char l[32];
    snprintf(l, sizeof l, "line %d:", line);
    int ok = strstr(err.msg, "bad.nrrd") && strstr(err.msg, want) && (line == 0 || strstr(err.msg, l));
    if (!ok) fprintf(stderr, "  unexpected message '%s' (wanted '%s', %s)\n", err.msg, want, l);
    CHECK(ok);
    CHECK_EQ(v.nleaves, 0);
    cg_volume_free(&v);
    free(o.b);
}

static void test_bad_headers(void) {
    bad("type: int12\ndimension: 3\nsizes: 5 4 3\nendian: little\n", "unknown type", 2);
    bad("type: short\ndimension: 2\nsizes: 5 12\nendian: little\n", "dimension 2", 3);
    bad("type: short\ndimension: 3\nsizes: 5 4\nendian: little\n", "sizes", 4);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: middle\n", "endian", 5);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nencoding: bzip2\n", "bzip2", 6);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\n", "no endian", 2);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\n"
        "space directions: (0.5,0.1,0) (0,0.5,0) (0,0,0.5)\n",
        "oblique", 6);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nspacings: 0.5 0.5 1.25\n", "0.5 0.5 1.25", 6);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nspacings: 0.5 0 0.5\n", "not positive", 6);
    bad("type: short\ndimension: 3\nsizes: 500 400 300\nendian: little\n", "data end after", 0);
    bad("type: short\ndimension: 3\nsizes: 2048 2048 1024\nendian: little\n", "more than 2^31", 0);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\nspace origin: (1,2)\n", "space origin", 6);
    bad("type: short\ndimension: 3\nsizes: 5 4 3\nendian: little\ndata file: x.raw\n", "x.raw", 6);
    bad("type: short\ngarbage line\n", "neither a field", 3);
    /* a NaN sample */
    buf o = {0};
    puts_(&o, "NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 2\nendian: little\n\n");
    float f[2] = {1.0f, NAN};
    put(&o, f, sizeof f);
    cg_volume v;
    cg_error err = {0};
    CHECK(cg_volume_read_any(o.b, o.n, "nan.nrrd", NULL, &v, &err) != CG_OK);
    CHECK(strstr(err.msg, "not finite") != NULL);
    cg_volume_free(&v);
    free(o.b);
}

static void meta_header(buf *o, const char *type, const char *extra, const char *file) {
    char h[1024];
    snprintf(h, sizeof h,
             "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = %s\n%sElementDataFile = %s\n", NX, NY,
             NZ, type, extra, file);
    puts_(o, h);
}

static void test_metaimage(void) {
    static const double o1[3] = {1.5, -2, 3.25};
    cg_volume v;
    buf o = {0};
    for (int big = 0; big < 2; big++) {
        o.n = 0;
        meta_header(&o, "MET_SHORT",
                    big ? "BinaryData = True\nBinaryDataByteOrderMSB = True\nElementSpacing = 0.5 0.5 0.5\n"
                          "Offset = 1.5 -2 3.25\n"
                        : "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementSpacing = 0.5 0.5 0.5\n"
                          "Offset = 1.5 -2 3.25\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n",
                    "LOCAL");
        put_samples(&o, "i16", big);
        CHECK(cg_volume_sniff(o.b, o.n) == CG_VOLFMT_META);
        REQUIRE(read_ok(&o, &v));
        check_volume(&v, 0.5, o1, "i16", 0);
        cg_volume_free(&v);
        all_truncations_fail(&o, "t.mha");
    }
    o.n = 0;
    meta_header(&o, "MET_FLOAT", "ElementSpacing = 0.25 0.25 0.25\nOffset = 1.5 -2 3.25\nTransformMatrix = -1 0 0 0 1 0 0 0 1\n", "LOCAL");
    put_samples(&o, "f32", 0);
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 0.25, o1, "f32", 1);
    cg_volume_free(&v);
    /* bad headers */
    const struct { const char *type, *extra, *want; int line; } bads[] = {
        {"MET_FOO", "", "unknown ElementType", 4},
        {"MET_SHORT", "ElementSpacing = 1 1 2\n", "1 1 2", 5},
        {"MET_SHORT", "TransformMatrix = 0 1 0 1 0 0 0 0 1\n", "oblique", 5},
        {"MET_SHORT", "ElementNumberOfChannels = 3\n", "ElementNumberOfChannels", 5},
        {"MET_SHORT", "BinaryData = False\n", "text data", 5},
    };
    for (size_t b = 0; b < sizeof bads / sizeof *bads; b++) {
        o.n = 0;
        meta_header(&o, bads[b].type, bads[b].extra, "LOCAL");
        put_samples(&o, "i16", 0);
        cg_error err = {0};
        CHECK(cg_volume_read_any(o.b, o.n, "bad.mha", NULL, &v, &err) != CG_OK);
        char l[32];
        snprintf(l, sizeof l, "line %d:", bads[b].line);
        int ok = strstr(err.msg, "bad.mha") && strstr(err.msg, bads[b].want) && strstr(err.msg, l);
        if (!ok) fprintf(stderr, "  unexpected message '%s' (wanted '%s', %s)\n", err.msg, bads[b].want, l);
        CHECK(ok);
        cg_volume_free(&v);
    }
    o.n = 0;
    puts_(&o, "ObjectType = Image\nNDims = 2\nDimSize = 5 12\nElementType = MET_SHORT\nElementDataFile = LOCAL\n");
    cg_error err = {0};
    CHECK(cg_volume_read_any(o.b, o.n, "d2.mha", NULL, &v, &err) != CG_OK);
    CHECK(strstr(err.msg, "line 2:") && strstr(err.msg, "NDims 2"));
    cg_volume_free(&v);
    free(o.b);
}

static void write_file(const char *path, const buf *o) {
    FILE *f = fopen(path, "wb");
    REQUIRE(f);
    fwrite(o->b, 1, o->n, f);
    fclose(f);
}

static void test_detached(void) {
    static const double o0[3] = {0, 0, 0};
    char dir[] = "/tmp/cg_scalar_XXXXXX";
    REQUIRE(mkdtemp(dir));
    char p[256];
    buf o = {0}, data = {0};
    put_samples(&data, "i16", 0);
    snprintf(p, sizeof p, "%s/ct.raw", dir);
    write_file(p, &data);
    nrrd_header(&o, "int16", "little", "data file: ct.raw\n");
    snprintf(p, sizeof p, "%s/ct.nhdr", dir);
    write_file(p, &o);
    cg_volume v;
    cg_error err = {0};
    CHECK(cg_volume_read_file(p, NULL, &v, &err) == CG_OK);
    if (err.msg[0]) fprintf(stderr, "  %s\n", err.msg);
    check_volume(&v, 1.0, o0, "i16", 0);
    cg_volume_free(&v);
    /* from memory without a path: refused, naming the data file */
    CHECK(cg_volume_read_any(o.b, o.n, "ct.nhdr", NULL, &v, &err) != CG_OK);
    CHECK(strstr(err.msg, "ct.raw") && strstr(err.msg, "line 7:"));
    cg_volume_free(&v);
    o.n = 0;
    meta_header(&o, "MET_SHORT", "", "ct.raw");
    snprintf(p, sizeof p, "%s/ct.mhd", dir);
    write_file(p, &o);
    CHECK(cg_volume_read_file(p, NULL, &v, &err) == CG_OK);
    check_volume(&v, 1.0, o0, "i16", 0);
    cg_volume_free(&v);
    /* a missing data file names it */
    o.n = 0;
    meta_header(&o, "MET_SHORT", "", "gone.raw");
    write_file(p, &o);
    CHECK(cg_volume_read_file(p, NULL, &v, &err) != CG_OK);
    CHECK(strstr(err.msg, "gone.raw") != NULL);
    cg_volume_free(&v);
    /* a short data file */
    data.n -= 1;
    snprintf(p, sizeof p, "%s/ct.raw", dir);
    write_file(p, &data);
    snprintf(p, sizeof p, "%s/ct.nhdr", dir);
    CHECK(cg_volume_read_file(p, NULL, &v, &err) != CG_OK);
    CHECK(strstr(err.msg, "ct.raw") && strstr(err.msg, "data end after"));
    cg_volume_free(&v);
    const char *names[] = {"ct.raw", "ct.nhdr", "ct.mhd"};
    for (int q = 0; q < 3; q++) {
        snprintf(p, sizeof p, "%s/%s", dir, names[q]);
        unlink(p);
    }
    rmdir(dir);
    free(o.b);
    free(data.b);
}

static void test_compressed(void) {
#ifdef T_ZLIB
    if (!cg_scalar_have_zlib()) SKIP("built without zlib");
    static const double o0[3] = {0, 0, 0};
    buf raw = {0};
    put_samples(&raw, "i16", 0);
    uLongf zn = compressBound(raw.n);
    uint8_t *z = malloc(zn);
    REQUIRE(compress2(z, &zn, raw.b, raw.n, 9) == Z_OK);
    buf o = {0};
    meta_header(&o, "MET_SHORT", "CompressedData = True\n", "LOCAL");
    put(&o, z, zn);
    cg_volume v;
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 1.0, o0, "i16", 0);
    cg_volume_free(&v);
    all_truncations_fail(&o, "t.mha");
    /* gzip framing for NRRD */
    o.n = 0;
    nrrd_header(&o, "short", "little", "encoding: gzip\n\n");
    z_stream s;
    memset(&s, 0, sizeof s);
    REQUIRE(deflateInit2(&s, 6, Z_DEFLATED, 31, 8, Z_DEFAULT_STRATEGY) == Z_OK);
    uint8_t gz[4096];
    s.next_in = raw.b, s.avail_in = (uInt)raw.n, s.next_out = gz, s.avail_out = sizeof gz;
    REQUIRE(deflate(&s, Z_FINISH) == Z_STREAM_END);
    put(&o, gz, sizeof gz - s.avail_out);
    deflateEnd(&s);
    REQUIRE(read_ok(&o, &v));
    check_volume(&v, 1.0, o0, "i16", 0);
    cg_volume_free(&v);
    all_truncations_fail(&o, "t.nrrd");
    free(z);
    free(o.b);
    free(raw.b);
#else
    SKIP("no zlib.h");
#endif
}

int main(void) {
    RUN(test_nrrd);
    RUN(test_bad_headers);
    RUN(test_metaimage);
    RUN(test_detached);
    RUN(test_compressed);
    return TEST_RESULT();
}
