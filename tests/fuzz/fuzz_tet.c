/* fuzz_tet.c - libFuzzer harness for the tet mesh readers (lib/tet): the
 * first byte picks the reader (0 .vtu, 1 .msh, 2 TetGen: the rest is
 * NODE '|' ELE ['|' FACE]).  A mesh that parses must validate, survive the
 * quality figures and the boundary, and come back equal through its own
 * writer and reader. */
#include "cg_tet.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_ASSERT(c, what) do { if (!(c)) { \
    fprintf(stderr, "fuzz invariant broken: %s (%s:%d)\n", what, __FILE__, __LINE__); abort(); } } while (0)

static cg_result read_as(int kind, const uint8_t *b, size_t n, cg_tetmesh *t, cg_error *err) {
    if (kind == 0) return cg_tet_read_vtu(b, n, "fuzz.vtu", t, err);
    if (kind == 1) return cg_tet_read_msh(b, n, "fuzz.msh", t, err);
    const uint8_t *bar = memchr(b, '|', n);
    if (!bar) return cg_tet_read_tetgen(b, n, "fuzz.node", b, 0, "fuzz.ele", NULL, 0, NULL, t, err);
    size_t nn = (size_t)(bar - b), rest = n - nn - 1;
    const uint8_t *e = bar + 1, *bar2 = memchr(e, '|', rest);
    if (!bar2) return cg_tet_read_tetgen(b, nn, "fuzz.node", e, rest, "fuzz.ele", NULL, 0, NULL, t, err);
    size_t ne = (size_t)(bar2 - e);
    return cg_tet_read_tetgen(b, nn, "fuzz.node", e, ne, "fuzz.ele", bar2 + 1, rest - ne - 1, "fuzz.face", t, err);
}

static int same(const cg_tetmesh *a, const cg_tetmesh *b) {
    return a->np == b->np && a->nt == b->nt && (!a->np || !memcmp(a->pos, b->pos, 24 * (size_t)a->np)) &&
           (!a->nt || !memcmp(a->tets, b->tets, 16 * (size_t)a->nt));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1) return 0;
    int kind = data[0] % 3;
    cg_tetmesh t;
    cg_error err = {0};
    if (read_as(kind, data + 1, size - 1, &t, &err) != CG_OK) {
        FUZZ_ASSERT(t.np == 0 && t.nt == 0 && !t.pos && !t.tets, "a failed read leaves the mesh empty");
        FUZZ_ASSERT(err.msg[0] && !strchr(err.msg, '\n'), "one line of error");
        return 0;
    }
    FUZZ_ASSERT(cg_tetmesh_validate(&t, "fuzz", &err) == CG_OK, "a read mesh validates");
    cg_tet_quality q;
    if (cg_tet_quality_compute(&t, &q, &err) == CG_OK) FUZZ_ASSERT(q.tets == t.nt, "quality counts the tets");
    cg_mesh b;
    if (cg_tet_boundary(&t, NULL, &b, NULL, &err) == CG_OK) {
        FUZZ_ASSERT(cg_mesh_validate(&b, &err) == CG_OK, "the boundary is a valid mesh");
        cg_mesh_free(&b);
    }
    /* round trip through the same format (TetGen: node|ele) */
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (f) {
        cg_result r;
        if (kind == 0) r = cg_tet_write_vtu(&t, f, &err);
        else if (kind == 1) r = cg_tet_write_msh(&t, f, &err);
        else {
            r = cg_tet_write_node(&t, f, &err);
            fputc('|', f);
            if (r == CG_OK) r = cg_tet_write_ele(&t, f, &err);
        }
        if (fclose(f) == 0 && r == CG_OK) {
            cg_tetmesh u;
            r = read_as(kind, (const uint8_t *)buf, len, &u, &err);
            if (r != CG_OK) fprintf(stderr, "re-read: %s\n", err.msg);
            FUZZ_ASSERT(r == CG_OK, "what cg writes, cg reads");
            FUZZ_ASSERT(same(&t, &u), "round trip keeps points and tets");
            cg_tetmesh_free(&u);
        }
        free(buf);
    }
    cg_tetmesh_free(&t);
    return 0;
}
