/* cg_he_edit.h - topological edits on a cg_he: edge collapse with the link
 * condition (Dey, Edelsbrunner et al. 1999; OpenMesh's is_collapse_ok).
 *
 * Deleted elements stay in the arrays, marked: a deleted edge has
 * next[2e] == next[2e+1] == CG_HE_NONE, a deleted face fhe[f] == CG_HE_NONE,
 * a deleted (or isolated) vertex out[v] == CG_HE_NONE.  The corner array
 * keeps its meaning on the surviving face half-edges (mesh corner at the
 * origin), so attributes can still be found through it.  Call nothing from
 * cg_he.h that assumes a compact structure (cg_he_check, cg_he_to_mesh)
 * after an edit: write the result out yourself from the surviving faces.
 */
#ifndef CG_HE_EDIT_H
#define CG_HE_EDIT_H

#include "cg_he.h"

#ifdef __cplusplus
extern "C" {
#endif

static inline int cg_he_edge_is_deleted(const cg_he *he, uint32_t e) { return he->next[2 * e] == CG_HE_NONE; }
static inline int cg_he_face_is_deleted(const cg_he *he, uint32_t f) { return he->fhe[f] == CG_HE_NONE; }

/* 1 when collapsing half-edge h (its origin merges into its target) keeps
 * a triangle mesh a 2-manifold without degenerate faces: the link
 * condition (the one-rings of the two ends share exactly the apexes of the
 * edge's faces), no interior edge between two boundary vertices, no apex
 * left with a dangling face (interior apex of valence 3, boundary apex of
 * valence 2), no end of valence 2 (a boundary ear).  Only for triangle faces; O(valence^2), no scratch memory. */
int cg_he_collapse_ok(const cg_he *he, uint32_t h);

/* Collapse h: origin(h) is deleted, its half-edges now end at target(h);
 * the one or two faces of the edge are deleted with the edge and one of
 * each face's other two edges (OpenMesh's collapse + collapse_loop).
 * The caller checks cg_he_collapse_ok first. */
void cg_he_collapse(cg_he *he, uint32_t h);

#ifdef __cplusplus
}
#endif
#endif
