/* sdf_internal.h - what cg_sdf.c shares with the expression parser (not public). */
#ifndef CG_SDF_INTERNAL_H
#define CG_SDF_INTERNAL_H
#include "cg_sdf.h"

/* Argument lists checked by cg_sdf_arg_problem: the kinds of cg_sdf_kind
 * (primitives with their user-facing numbers, e.g. BOX sx sy sz; the smooth
 * ops k; OFFSET r; SHELL t) and the transforms below. */
enum { SDF_ARGS_TRANSLATE = 100, SDF_ARGS_SCALE, SDF_ARGS_ROTATE };

/* NULL when the n numbers v are valid arguments of what; else a short
 * message ("radius must be positive") and *bad = the offending index. */
const char *cg_sdf_arg_problem(int what, const double *v, int n, int *bad);

#endif
