/* fuzz_pipeline.c - one step downstream of the readers: any input (format
 * probed), and when it reads as a small mesh, cg_report, cg_repair and
 * cg_simplify run on it, as `cg-convert x | cg-repair | cg-simplify` would.
 * A reader's output is valid by contract, so each step must succeed and
 * give a valid mesh:
 *   - cg_repair: CG_OK, a valid triangle mesh, its log's after-report
 *     counting the faces it left;
 *   - cg_simplify (ratio 0.5) on the repaired mesh: CG_OK, a valid mesh of
 *     no more triangles than it got.
 * Small: at most FUZZ_PIPE_FACES faces, so an input runs in milliseconds. */
#include "cg_repair.h"
#include "cg_simplify.h"
#include "fuzz_common.h"

#define FUZZ_PIPE_FACES 3000u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    cg_mesh m;
    cg_error err = {0};
    cg_mesh_init(&m);
    if (cg_read_memory(data, size, "fuzz", NULL, &m, &err) != CG_OK) return 0;
    if (m.nf > FUZZ_PIPE_FACES || m.ncorners > 4 * FUZZ_PIPE_FACES) {
        cg_mesh_free(&m);
        return 0;
    }
    cg_report rep;
    cg_report_options ropt = {0};
    memset(&rep, 0, sizeof rep);
    if (cg_report_compute(&m, &ropt, &rep, &err) == CG_OK) cg_report_free(&rep);

    cg_repair_log lg;
    memset(&lg, 0, sizeof lg);
    cg_result r = cg_repair(&m, NULL, &lg, &err);
    if (r != CG_OK) fprintf(stderr, "cg_repair: %s\n", err.msg);
    FUZZ_ASSERT(r == CG_OK || r == CG_ERR_NOMEM, "cg_repair succeeds on a reader's output");
    if (r == CG_OK) {
        cg_error verr = {0};
        if (cg_mesh_validate(&m, &verr) != CG_OK) fprintf(stderr, "repaired: %s\n", verr.msg);
        FUZZ_ASSERT(cg_mesh_validate(&m, &verr) == CG_OK, "the repaired mesh validates");
        FUZZ_ASSERT(cg_mesh_is_triangles(&m), "the repaired mesh is triangles");
        if (lg.have_reports) FUZZ_ASSERT(lg.after.faces == m.nf, "the repair log counts the result");
        cg_repair_log_free(&lg);

        cg_simplify_options so;
        memset(&so, 0, sizeof so);
        so.ratio = 0.5;
        so.threads = 1;
        cg_simplify_stats st;
        cg_mesh out;
        cg_mesh_init(&out);
        r = cg_simplify(&m, &out, &so, &st, &err);
        if (r != CG_OK) fprintf(stderr, "cg_simplify: %s\n", err.msg);
        FUZZ_ASSERT(r == CG_OK || r == CG_ERR_NOMEM, "cg_simplify succeeds on a repaired mesh");
        if (r == CG_OK) {
            FUZZ_ASSERT(cg_mesh_validate(&out, &verr) == CG_OK, "the simplified mesh validates");
            FUZZ_ASSERT(out.nf <= m.nf, "simplification does not add faces");
            cg_mesh_free(&out);
        }
    }
    cg_mesh_free(&m);
    return 0;
}
