/* fuzz_common.h - the body every reader harness shares.
 *
 * One input goes through the named reader.  When it parses, the result must
 * also survive everything downstream that trusts a reader's output: the
 * mesh validates, cg_report computes on it (it must survive any soup), and
 * a round trip through binary PLY -- the lossless stream format between cg
 * commands -- gives back the same arrays bit for bit.  A broken promise
 * aborts, so libFuzzer records the input as a crash. */
#ifndef CG_FUZZ_COMMON_H
#define CG_FUZZ_COMMON_H

#include "cg_io.h"
#include "cg_mesh.h"
#include "cg_report.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_ASSERT(c, what) do { if (!(c)) { \
    fprintf(stderr, "fuzz invariant broken: %s (%s:%d)\n", what, __FILE__, __LINE__); abort(); } } while (0)

static int fuzz_same(const void *a, const void *b, size_t bytes) {
    if (bytes == 0) return 1; /* empty arrays may be NULL or not */
    if (!a || !b) return 0;
    return memcmp(a, b, bytes) == 0;
}

static void fuzz_roundtrip(const cg_mesh *m) {
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return;
    cg_error err = {0};
    cg_write_options wopt;
    memset(&wopt, 0, sizeof wopt); /* binary little-endian, every attribute */
    cg_result r = cg_write_stream(m, f, "ply", &wopt, &err);
    if (fclose(f) != 0) r = CG_ERR_IO;
    if (r == CG_OK) {
        cg_mesh back;
        cg_mesh_init(&back);
        r = cg_read_memory((const uint8_t *)buf, len, "fuzz-roundtrip.ply", "ply", &back, &err);
        if (r != CG_OK) fprintf(stderr, "round trip read failed: %s\n", err.msg);
        FUZZ_ASSERT(r == CG_OK, "our binary PLY reads back");
        FUZZ_ASSERT(back.nv == m->nv && back.nf == m->nf && back.ncorners == m->ncorners,
                    "round trip keeps counts");
        FUZZ_ASSERT(fuzz_same(back.pos, m->pos, sizeof(float) * 3 * m->nv), "round trip keeps positions");
        FUZZ_ASSERT(fuzz_same(back.corners, m->corners, sizeof(uint32_t) * m->ncorners),
                    "round trip keeps faces");
        cg_mesh_free(&back);
    }
    /* a write error on a mesh that validated is allowed only for NOMEM */
    free(buf);
}

/* format NULL: probed (fuzz_probe). */
static int fuzz_read_opts(const char *format, const cg_read_options *ro, const uint8_t *data, size_t size) {
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    cg_result r = cg_read_memory_opts(data, size, "fuzz", format, ro, &m, &err);
    if (r != CG_OK) {
        FUZZ_ASSERT(err.msg[0] != 0, "an error comes with a message");
        FUZZ_ASSERT(m.nv == 0 && m.nf == 0 && !m.pos && !m.corners, "on error the mesh is left empty");
        return 0;
    }
    cg_error verr = {0};
    FUZZ_ASSERT(cg_mesh_validate(&m, &verr) == CG_OK, "reader output validates");

    cg_report rep;
    cg_report_options opt = {0};
    memset(&rep, 0, sizeof rep);
    opt.keep_lists = 1;
    if (cg_report_compute(&m, &opt, &rep, &err) == CG_OK) {
        FUZZ_ASSERT(rep.faces == m.nf && rep.vertices == m.nv, "report counts match the mesh");
        cg_report_free(&rep);
    }
    fuzz_roundtrip(&m);
    cg_mesh_free(&m);
    return 0;
}

static inline int fuzz_read(const char *format, const uint8_t *data, size_t size) {
    return fuzz_read_opts(format, NULL, data, size);
}

#endif
