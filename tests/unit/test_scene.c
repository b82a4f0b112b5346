/* test_scene.c - the scene graph (cg_sg): TRS order against a hand-made
 * matrix, hierarchy composition, instancing sharing one mesh, cycles
 * refused by name, world boxes, flattening (mirrors flip faces), and a glTF
 * round trip keeping nodes. */
#include "cg_sg.h"
#include "cg_sg_io.h"
#include "test.h"

#include <stdint.h>

/* A unit right tetrahedron, outward (volume 1/6). */
static void tetra(cg_mesh *m) {
    static const float P[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const uint32_t F[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    cg_error err = {0};
    cg_mesh_init(m);
    cg_mesh_alloc(m, 4, 0, 4, 12, 0, &err);
    memcpy(m->pos, P, sizeof P);
    memcpy(m->corners, F, sizeof F);
}

static double volume(const cg_mesh *m) {
    double v = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        const uint32_t *c = m->corners + 3 * f;
        const float *a = m->pos + 3 * c[0], *b = m->pos + 3 * c[1], *d = m->pos + 3 * c[2];
        v += (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
              a[2] * (b[0] * d[1] - b[1] * d[0])) / 6.0;
    }
    return v;
}

/* glTF order: T * R * S.  t = (1,2,3), R = 90 degrees about z, S = (2,3,4):
 * p -> (-3 y + 1, 2 x + 2, 4 z + 3), written out by hand. */
static void test_trs_order(void) {
    cg_sg s;
    cg_error err = {0};
    uint32_t n;
    cg_sg_init(&s);
    REQUIRE(cg_sg_add_node(&s, "a", CG_SG_NONE, &n, &err) == CG_OK);
    const double h = sqrt(0.5), t[3] = {1, 2, 3}, r[4] = {0, 0, h, h}, sc[3] = {2, 3, 4};
    REQUIRE(cg_sg_set_trs(&s, n, t, r, sc, &err) == CG_OK);
    cg_mat4 L = cg_sg_local(&s.nodes[n]);
    const double want[4][4] = {{0, -3, 0, 1}, {2, 0, 0, 2}, {0, 0, 4, 3}, {0, 0, 0, 1}};
    double d = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) d = fmax(d, fabs(CG_MAT4_AT(L, i, j) - want[i][j]));
    CHECK(d < 1e-15);
    /* a zero quaternion is refused */
    const double z[4] = {0, 0, 0, 0};
    CHECK(cg_sg_set_trs(&s, n, NULL, z, NULL, &err) == CG_ERR_INVALID);
    cg_sg_free(&s);
}

/* parent (translate 10,0,0) -> child (scale 2): world = P * C, so the
 * child's origin lands at (10,0,0) and (1,0,0) at (12,0,0). */
static void test_hierarchy_and_instancing(void) {
    cg_sg s;
    cg_error err = {0};
    cg_mesh m;
    uint32_t mi, p, a, b;
    cg_sg_init(&s);
    tetra(&m);
    REQUIRE(cg_sg_add_mesh(&s, &m, "tet", &mi, &err) == CG_OK);
    CHECK(m.nv == 0); /* moved in */
    REQUIRE(cg_sg_add_node(&s, "parent", CG_SG_NONE, &p, &err) == CG_OK);
    REQUIRE(cg_sg_add_node(&s, "a", mi, &a, &err) == CG_OK);
    REQUIRE(cg_sg_add_node(&s, "b", mi, &b, &err) == CG_OK);
    const double t10[3] = {10, 0, 0}, s2[3] = {2, 2, 2}, tb[3] = {0, 5, 0}, mir[3] = {-1, 1, 1};
    cg_sg_set_trs(&s, p, t10, NULL, NULL, &err);
    cg_sg_set_trs(&s, a, NULL, NULL, s2, &err);
    cg_sg_set_trs(&s, b, tb, NULL, mir, &err); /* a mirror */
    cg_sg_add_child(&s, p, a, &err);
    cg_sg_add_child(&s, p, b, &err);
    cg_sg_add_root(&s, p, &err);
    REQUIRE(cg_sg_check(&s, &err) == CG_OK);
    cg_sg_instance *w;
    uint32_t n;
    REQUIRE(cg_sg_walk(&s, CG_SG_NONE, NULL, &w, &n, &err) == CG_OK);
    CHECK_EQ(n, 3);
    CHECK_EQ(cg_sg_count_instances(&s, w, n), 2);
    CHECK(w[1].mesh == mi && w[2].mesh == mi && w[1].parent == 0 && w[2].depth == 1);
    double o[3] = {1, 0, 0}, q[3];
    cg_mat4_apply_point(&w[1].world, o, q, 0);
    CHECK(q[0] == 12 && q[1] == 0 && q[2] == 0);
    /* world boxes: a = [10,12]x[0,2]x[0,2]; b = [9,10]x[5,6]x[0,1]; the parent's subtree holds both */
    double box[18], sub[18];
    cg_sg_boxes(&s, w, n, 1, box, sub);
    CHECK(box[6] == 10 && box[9] == 12 && box[10] == 2 && box[11] == 2);
    CHECK(box[12] == 9 && box[15] == 10 && box[13] == 5 && box[16] == 6);
    CHECK(!(box[0] <= box[3])); /* the parent has no mesh: empty */
    CHECK(sub[0] == 9 && sub[1] == 0 && sub[3] == 12 && sub[4] == 6 && sub[5] == 2);
    double cb[18];
    cg_sg_boxes(&s, w, n, 0, cb, NULL); /* corners of the mesh box: the same here (axis-aligned maps) */
    CHECK(cb[6] == 10 && cb[9] == 12 && cb[12] == 9);
    /* flattening: both instances, the mesh stored once; the mirrored one still outward */
    cg_mesh f;
    REQUIRE(cg_sg_flatten(&s, w, n, 1, &f, &err) == CG_OK);
    CHECK_EQ(f.nf, 8);
    CHECK_EQ(s.nmeshes, 1);
    CHECK_NEAR(volume(&f), 8.0 / 6 + 1.0 / 6, 1e-6);
    CHECK_EQ(f.ngroup_names, 2);
    CHECK(f.ngroup_names == 2 && !strcmp(f.group_names[0], "a") && !strcmp(f.group_names[1], "b"));
    cg_mesh_free(&f);
    /* extract-like walk from one node, placed by its parent's world */
    cg_sg_instance *w2;
    uint32_t n2;
    REQUIRE(cg_sg_walk(&s, b, &w[0].world, &w2, &n2, &err) == CG_OK);
    CHECK_EQ(n2, 1);
    cg_mat4_apply_point(&w2[0].world, o, q, 0);
    CHECK(q[0] == 9 && q[1] == 5);
    free(w2);
    free(w);
    CHECK_EQ(cg_sg_find(&s, "b"), b);
    CHECK_EQ(cg_sg_find(&s, "#0"), p);
    CHECK_EQ(cg_sg_find(&s, "nope"), CG_SG_NONE);
    cg_sg_free(&s);
}

/* A DAG (one node under two parents) is two instances; a cycle is refused
 * naming the node. */
static void test_dag_and_cycle(void) {
    cg_sg s;
    cg_error err = {0};
    cg_mesh m;
    uint32_t mi, r, x, y, leaf;
    cg_sg_init(&s);
    tetra(&m);
    cg_sg_add_mesh(&s, &m, NULL, &mi, &err);
    cg_sg_add_node(&s, "root", CG_SG_NONE, &r, &err);
    cg_sg_add_node(&s, "x", CG_SG_NONE, &x, &err);
    cg_sg_add_node(&s, "y", CG_SG_NONE, &y, &err);
    cg_sg_add_node(&s, "leaf", mi, &leaf, &err);
    cg_sg_add_child(&s, r, x, &err), cg_sg_add_child(&s, r, y, &err);
    cg_sg_add_child(&s, x, leaf, &err), cg_sg_add_child(&s, y, leaf, &err);
    cg_sg_add_root(&s, r, &err);
    cg_sg_instance *w;
    uint32_t n;
    REQUIRE(cg_sg_check(&s, &err) == CG_OK);
    REQUIRE(cg_sg_walk(&s, CG_SG_NONE, NULL, &w, &n, &err) == CG_OK);
    CHECK_EQ(n, 5);
    CHECK_EQ(cg_sg_count_instances(&s, w, n), 2);
    free(w);
    /* leaf -> root closes a cycle */
    cg_sg_add_child(&s, leaf, r, &err);
    memset(&err, 0, sizeof err);
    CHECK(cg_sg_check(&s, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "cycle") != NULL && strstr(err.msg, "nodes[") != NULL);
    memset(&err, 0, sizeof err);
    CHECK(cg_sg_walk(&s, CG_SG_NONE, NULL, &w, &n, &err) == CG_ERR_INVALID);
    CHECK(strstr(err.msg, "'root'") != NULL && strstr(err.msg, "cycle") != NULL);
    cg_sg_free(&s);
}

/* Written to GLB and read back: nodes, names, TRS, one shared mesh. */
static void test_gltf_round_trip(void) {
    cg_sg s, t;
    cg_error err = {0};
    cg_mesh m;
    uint32_t mi, a, b, g;
    cg_sg_init(&s);
    tetra(&m);
    cg_sg_add_mesh(&s, &m, "tet", &mi, &err);
    cg_sg_add_node(&s, "group", CG_SG_NONE, &g, &err);
    cg_sg_add_node(&s, "a", mi, &a, &err);
    cg_sg_add_node(&s, "b \"quoted\"", mi, &b, &err);
    const double t1[3] = {1, 2, 3}, q[4] = {0, 0, 1, 1}, sc[3] = {2, 2, 2};
    cg_sg_set_trs(&s, a, t1, q, sc, &err);
    cg_mat4 M = cg_mat4_translate(0, 0, 7);
    cg_sg_set_matrix(&s, b, &M);
    cg_sg_add_child(&s, g, a, &err), cg_sg_add_child(&s, g, b, &err);
    cg_sg_add_root(&s, g, &err);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    REQUIRE(f && cg_sg_write_gltf(&s, f, NULL, 1, &err) == CG_OK);
    fclose(f);
    CHECK(cg_sg_probe_gltf((const uint8_t *)buf, len));
    REQUIRE(cg_sg_read_gltf((const uint8_t *)buf, len, "mem.glb", NULL, &t, &err) == CG_OK);
    CHECK_EQ(t.nnodes, 3);
    CHECK_EQ(t.nmeshes, 1);
    CHECK_EQ(t.nroots, 1);
    CHECK(t.nodes[2].name && !strcmp(t.nodes[2].name, "b \"quoted\""));
    CHECK(t.nodes[1].mesh == 0 && t.nodes[2].mesh == 0 && t.meshes[0].nf == 4);
    CHECK(!t.nodes[1].has_matrix && t.nodes[1].t[2] == 3 && fabs(t.nodes[1].r[2] - sqrt(0.5)) < 1e-15);
    CHECK(t.nodes[2].has_matrix && t.nodes[2].matrix.m[14] == 7);
    cg_sg_free(&t);
    /* a cycle in the file: refused naming the file and the node */
    const char *bad = "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
                      "\"nodes\":[{\"name\":\"p\",\"children\":[1]},{\"name\":\"q\",\"children\":[0]}]}";
    memset(&err, 0, sizeof err);
    CHECK(cg_sg_read_gltf((const uint8_t *)bad, strlen(bad), "cyc.gltf", NULL, &t, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "cyc.gltf: nodes[") != NULL && strstr(err.msg, "cycle") != NULL);
    /* a child index out of range */
    const char *bad2 = "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[5]}]}";
    memset(&err, 0, sizeof err);
    CHECK(cg_sg_read_gltf((const uint8_t *)bad2, strlen(bad2), "oob.gltf", NULL, &t, &err) == CG_ERR_PARSE);
    CHECK(strstr(err.msg, "nodes[0].children[0]") != NULL);
    free(buf);
    cg_sg_free(&s);
}

/* The corpus: the scene's flattening is the flattening reader's result. */
static void test_corpus_flatten(void) {
    NEED_DATA(path, "formats/gltf/CesiumMilkTruck/CesiumMilkTruck.gltf");
    cg_mesh flat;
    REQUIRE_READ(path, &flat);
    uint8_t *data;
    size_t size;
    int mapped;
    cg_error err = {0};
    REQUIRE(cg_file_load(path, &data, &size, &mapped, &err) == CG_OK);
    cg_sg s;
    REQUIRE(cg_sg_read_gltf(data, size, path, NULL, &s, &err) == CG_OK);
    cg_file_release(data, size, mapped);
    CHECK_EQ(s.nnodes, 5);
    CHECK_EQ(s.nmeshes, 2);
    cg_sg_instance *w;
    uint32_t n;
    REQUIRE(cg_sg_walk(&s, CG_SG_NONE, NULL, &w, &n, &err) == CG_OK);
    CHECK_EQ(cg_sg_count_instances(&s, w, n), 3);
    cg_mesh m;
    REQUIRE(cg_sg_flatten(&s, w, n, 1, &m, &err) == CG_OK);
    CHECK_EQ(m.nv, flat.nv);
    CHECK_EQ(m.nf, flat.nf);
    double dmax = 0;
    for (size_t i = 0; i < 3 * (size_t)m.nv && m.nv == flat.nv; i++) dmax = fmax(dmax, fabs(m.pos[i] - flat.pos[i]));
    CHECK(dmax <= 1e-6); /* the same instances in the same order */
    free(w);
    cg_mesh_free(&m), cg_mesh_free(&flat);
    cg_sg_free(&s);
}

/* Every truncation and a byte flip at every offset of a small GLB: the scene
 * reader fails with a message and an empty scene, or reads a valid scene
 * (meshoptimizer's decoder test; run under ASan/valgrind for the memory side). */
static void test_truncations(void) {
    NEED_DATA(path, "formats/gltf/trimesh_nested.glb");
    uint8_t *data;
    size_t size;
    int mapped;
    cg_error err = {0};
    REQUIRE(cg_file_load(path, &data, &size, &mapped, &err) == CG_OK);
    uint8_t *buf = malloc(size);
    REQUIRE(buf != NULL);
    uint32_t ok = 0, bad = 0, msgs = 0, valid = 0;
    for (size_t n = 0; n <= size; n++) {
        for (int flip = 0; flip < 2; flip++) {
            memcpy(buf, data, size);
            size_t len = flip ? size : n;
            if (flip) {
                if (n >= size) continue;
                buf[n] ^= (uint8_t)(0x5a + n);
            }
            cg_sg s;
            memset(&err, 0, sizeof err);
            if (cg_sg_read_gltf(buf, len, "t.glb", NULL, &s, &err) == CG_OK) {
                ok++;
                valid += cg_sg_check(&s, &err) == CG_OK;
                cg_sg_free(&s);
            } else {
                bad++;
                msgs += err.msg[0] != 0 && s.nnodes == 0 && s.nmeshes == 0;
            }
        }
    }
    CHECK(bad > 0 && ok > 0);
    CHECK_EQ(msgs, bad);
    CHECK_EQ(valid, ok);
    free(buf);
    cg_file_release(data, size, mapped);
}

int main(void) {
    RUN(test_trs_order);
    RUN(test_hierarchy_and_instancing);
    RUN(test_dag_and_cycle);
    RUN(test_gltf_round_trip);
    RUN(test_corpus_flatten);
    RUN(test_truncations);
    return TEST_RESULT();
}
