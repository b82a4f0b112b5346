/* test_concat.c - cg_mesh_concat: indices offset, attributes kept only when
 * every part has them, polygons, groups and materials merged by name. */
#include "test.h"

/* a triangle (or a quad when quad) at x offset dx, with normals if nrm */
static void part(cg_mesh *m, int quad, int nrm, float dx) {
    cg_error err = {0};
    cg_mesh_init(m);
    uint32_t nv = quad ? 4 : 3;
    if (cg_mesh_alloc(m, nv, nrm ? CG_ATTR_NORMAL : 0, 1, nv, quad, &err)) return;
    static const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (uint32_t i = 0; i < nv; i++) {
        for (int k = 0; k < 3; k++) m->pos[3 * i + k] = p[i][k] + (k == 0 ? dx : 0);
        if (nrm) m->nrm[3 * i] = 0, m->nrm[3 * i + 1] = 0, m->nrm[3 * i + 2] = 1;
        m->corners[i] = i;
    }
    if (quad) m->offsets[0] = 0, m->offsets[1] = 4;
}

static void test_concat(void) {
    cg_mesh a, b, c, out;
    part(&a, 0, 1, 0), part(&b, 1, 1, 5), part(&c, 0, 0, 10);
    /* b has a material of its own */
    cg_error err = {0};
    b.material = malloc(sizeof *b.material);
    REQUIRE(b.material != NULL);
    b.material[0] = cg_names_intern(&b.material_names, &b.nmaterial_names, "steel", 5);
    const cg_mesh *parts[3] = {&a, &b, &c};
    const char *labels[3] = {"a", "b", "c"};
    unsigned dropped = 0;
    cg_mesh_init(&out);
    REQUIRE(cg_mesh_concat(&out, parts, 2, labels, &dropped, &err) == CG_OK);
    CHECK_EQ(out.nv, 7);
    CHECK_EQ(out.nf, 2);
    CHECK(out.nrm != NULL && dropped == 0);
    CHECK(out.offsets != NULL && out.offsets[1] == 3 && out.offsets[2] == 7);
    CHECK_EQ(out.corners[3], 3);
    CHECK_EQ(out.corners[6], 6);
    CHECK(out.pos[3 * 3] == 5.0f);
    CHECK(cg_mesh_validate(&out, &err) == CG_OK);
    CHECK_EQ(out.ngroup_names, 2);
    CHECK(!strcmp(out.group_names[out.group[1]], "b"));
    CHECK(out.material && !strcmp(out.material_names[out.material[0]], "default") &&
          !strcmp(out.material_names[out.material[1]], "steel"));
    /* c has no normals: dropped for all, said */
    REQUIRE(cg_mesh_concat(&out, parts, 3, NULL, &dropped, &err) == CG_OK);
    CHECK_EQ(out.nv, 10);
    CHECK(out.nrm == NULL && dropped == CG_ATTR_NORMAL);
    CHECK(out.group == NULL);
    CHECK(cg_mesh_validate(&out, &err) == CG_OK);
    /* one part is a copy; none is an empty mesh */
    REQUIRE(cg_mesh_concat(&out, parts, 1, NULL, NULL, &err) == CG_OK);
    CHECK(out.nv == 3 && out.nf == 1 && out.offsets == NULL);
    REQUIRE(cg_mesh_concat(&out, parts, 0, NULL, NULL, &err) == CG_OK);
    CHECK(out.nv == 0 && out.nf == 0);
    cg_mesh_free(&out), cg_mesh_free(&a), cg_mesh_free(&b), cg_mesh_free(&c);
}

int main(void) {
    RUN(test_concat);
    TEST_RESULT();
}
