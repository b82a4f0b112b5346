/* cg_repair_json.h - the cg.repair/1 schema: one repair as one JSON line.
 *
 * What cg-repair --json prints, one object per file (doc/repair-schema.md
 * lists every key): the file, its output, the verdict word, an error, the
 * time, the kept area, the defect counts before and after, each step of the
 * pipeline, holes filled and self-intersections.  A file that failed before
 * its repair ran has no log: only schema, file, output, result, error and
 * seconds are printed.
 *
 * cg_repair_summary is the same outcome as a fixed binary record, for a
 * process that hands it to another (cg-repair's batch workers send one to
 * their parent before the JSON line), so the JSON is never read back.
 */
#ifndef CG_REPAIR_JSON_H
#define CG_REPAIR_JSON_H

#include "cg_repair.h"

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CG_REPAIR_SCHEMA "cg.repair/1"

/* One cg.repair/1 object and a newline on f.  lg may be NULL (the file
 * failed before or in the repair: no figures); output and error may be
 * NULL (printed as null, and left out, respectively); result is a word of
 * cg_verdict_word or "failed"; seconds is the time the caller measured. */
void cg_repair_log_print_json(const cg_repair_log *lg, const char *file, const char *output, const char *result,
                              const char *error, double seconds, FILE *f);

#define CG_REPAIR_SUMMARY_MAGIC 0x31725263u /* "cRr1" */

typedef struct cg_repair_summary {
    uint32_t magic;                      /* CG_REPAIR_SUMMARY_MAGIC */
    uint32_t have_log;                   /* 0: the counts below are unknown */
    uint32_t faces_before, faces_after;  /* lg->before.faces, lg->after.faces */
    uint32_t holes_filled;               /* lg->fill.filled */
    char result[24];                     /* as given, NUL-terminated, cut to fit */
    char error[600];                     /* "" when none; cut to fit */
} cg_repair_summary;

/* Fill s from the same arguments as cg_repair_log_print_json. */
void cg_repair_summary_set(cg_repair_summary *s, const cg_repair_log *lg, const char *result, const char *error);
/* Read a summary from the start of buf[0..n): 1 when n holds a whole one
 * with the right magic (copied to s, NULs forced at the ends), else 0. */
int cg_repair_summary_get(cg_repair_summary *s, const void *buf, size_t n);

#ifdef __cplusplus
}
#endif
#endif
