/* csg_meet.c - whether two lattice triangles meet beyond shared corners.
 *
 * Exact: every decision is the sign of an orientation (csg_internal.h).
 * Triangles without a shared corner go through Guigue and Devillers'
 * test ("Fast and robust triangle-triangle overlap test using orientation
 * predicates", JGT 8(1), 2003), which needs nothing but orientations and
 * so is exact with exact ones; it counts touching as meeting.  Triangles
 * that share corners would always "touch" there, so they get tests of
 * their own: along a shared edge they meet only when coplanar and on the
 * same side; at a shared vertex only when the segment one cuts from the
 * other's plane leaves the vertex into the other's angle. */
#include "csg_internal.h"

#define PT(s, i) ((s)->P + 3 * (size_t)(i))

int csg_dominant_axis(const int64_t *a, const int64_t *b, const int64_t *c) {
    int64_t bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    int64_t cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    csg_i128 n[3] = {(csg_i128)by * cz - (csg_i128)bz * cy, (csg_i128)bz * cx - (csg_i128)bx * cz,
                     (csg_i128)bx * cy - (csg_i128)by * cx};
    for (int k = 0; k < 3; k++)
        if (n[k] < 0) n[k] = -n[k];
    return n[0] >= n[1] && n[0] >= n[2] ? 0 : n[1] >= n[2] ? 1 : 2;
}

/* 2-D overlap of two coplanar triangles, closed (touching counts): they
 * are apart exactly when an edge of one has the other wholly outside. */
static int coplanar_overlap(const int64_t *const a[3], const int64_t *const b[3]) {
    int ax = csg_dominant_axis(a[0], a[1], a[2]), u = (ax + 1) % 3, v = (ax + 2) % 3;
    for (int side = 0; side < 2; side++) {
        const int64_t *const *p = side ? b : a, *const *q = side ? a : b;
        for (int e = 0; e < 3; e++) {
            const int64_t *e0 = p[e], *e1 = p[(e + 1) % 3], *r = p[(e + 2) % 3];
            int in = csg_orient2d(e0, e1, r, u, v), out = 1;
            for (int k = 0; k < 3 && out; k++) out = csg_orient2d(e0, e1, q[k], u, v) * in < 0;
            if (out) return 0;
        }
    }
    return 1;
}

/* Guigue-Devillers: p1 alone on the positive side of the plane of
 * (p2, q2, r2) and p2 alone on the positive side of (p1, q1, r1), the
 * signs below their "min-max" test on the line of the two planes. */
static int check_min_max(const int64_t *p1, const int64_t *q1, const int64_t *r1, const int64_t *p2,
                         const int64_t *q2, const int64_t *r2) {
    if (csg_orient3d(q1, p2, p1, q2) > 0) return 0;
    if (csg_orient3d(p1, p2, r1, r2) > 0) return 0;
    return 1;
}

static int tri_tri_3d(const int64_t *p1, const int64_t *q1, const int64_t *r1, const int64_t *p2, const int64_t *q2,
                      const int64_t *r2, int dp2, int dq2, int dr2) {
    const int64_t *a[3] = {p1, q1, r1}, *b[3] = {p2, q2, r2};
    if (dp2 > 0) {
        if (dq2 > 0) return check_min_max(p1, r1, q1, r2, p2, q2);
        if (dr2 > 0) return check_min_max(p1, r1, q1, q2, r2, p2);
        return check_min_max(p1, q1, r1, p2, q2, r2);
    }
    if (dp2 < 0) {
        if (dq2 < 0) return check_min_max(p1, q1, r1, r2, p2, q2);
        if (dr2 < 0) return check_min_max(p1, q1, r1, q2, r2, p2);
        return check_min_max(p1, r1, q1, p2, q2, r2);
    }
    if (dq2 < 0) {
        if (dr2 >= 0) return check_min_max(p1, r1, q1, q2, r2, p2);
        return check_min_max(p1, q1, r1, p2, q2, r2);
    }
    if (dq2 > 0) {
        if (dr2 > 0) return check_min_max(p1, r1, q1, p2, q2, r2);
        return check_min_max(p1, q1, r1, q2, r2, p2);
    }
    if (dr2 > 0) return check_min_max(p1, q1, r1, r2, p2, q2);
    if (dr2 < 0) return check_min_max(p1, r1, q1, r2, p2, q2);
    return coplanar_overlap(a, b);
}

/* No shared corner: the whole test. */
static int apart_meet(const int64_t *p1, const int64_t *q1, const int64_t *r1, const int64_t *p2, const int64_t *q2,
                      const int64_t *r2) {
    /* sides of T1's corners against T2's plane, and the other way */
    int dp1 = csg_orient3d(p2, q2, r2, p1), dq1 = csg_orient3d(p2, q2, r2, q1), dr1 = csg_orient3d(p2, q2, r2, r1);
    if (dp1 * dq1 > 0 && dp1 * dr1 > 0) return 0;
    int dp2 = csg_orient3d(p1, q1, r1, p2), dq2 = csg_orient3d(p1, q1, r1, q2), dr2 = csg_orient3d(p1, q1, r1, r2);
    if (dp2 * dq2 > 0 && dp2 * dr2 > 0) return 0;
    if (dp1 > 0) {
        if (dq1 > 0) return tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2);
        if (dr1 > 0) return tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2);
        return tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2);
    }
    if (dp1 < 0) {
        if (dq1 < 0) return tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2);
        if (dr1 < 0) return tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2);
        return tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2);
    }
    if (dq1 < 0) {
        if (dr1 >= 0) return tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2);
        return tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2);
    }
    if (dq1 > 0) {
        if (dr1 > 0) return tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2);
        return tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2);
    }
    if (dr1 > 0) return tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2);
    if (dr1 < 0) return tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2);
    const int64_t *a[3] = {p1, q1, r1}, *b[3] = {p2, q2, r2};
    return coplanar_overlap(a, b);
}

/* p in the closed angle of (v, a1, a2) at v, all in one plane projected
 * on (u, w): on a2's side of v-a1 and on a1's side of v-a2. */
static int in_angle(const int64_t *v, const int64_t *a1, const int64_t *a2, const int64_t *p, int u, int w) {
    int s = csg_orient2d(v, a1, a2, u, w);
    return csg_orient2d(v, a1, p, u, w) * s >= 0 && csg_orient2d(v, p, a2, u, w) * s >= 0;
}

/* One shared corner v: A = (v, a1, a2), B = (v, b1, b2). */
static int vertex_meet(const int64_t *v, const int64_t *a1, const int64_t *a2, const int64_t *b1, const int64_t *b2) {
    int s1 = csg_orient3d(v, b1, b2, a1), s2 = csg_orient3d(v, b1, b2, a2);
    if (s1 == 0 && s2 == 0) { /* one plane: do the angles at v overlap? */
        int ax = csg_dominant_axis(v, a1, a2), u = (ax + 1) % 3, w = (ax + 2) % 3;
        return in_angle(v, a1, a2, b1, u, w) || in_angle(v, a1, a2, b2, u, w) || in_angle(v, b1, b2, a1, u, w);
    }
    if (s1 * s2 > 0) return 0; /* A meets B's plane only at v */
    int t1 = csg_orient3d(v, a1, a2, b1), t2 = csg_orient3d(v, a1, a2, b2);
    if (t1 * t2 > 0) return 0;
    /* B's segment on A's plane leaves v towards the point where b1-b2
     * crosses it: inside A's angle at v? (the two edge orientations of a
     * segment-triangle test, the far edge dropped) */
    int o1 = csg_orient3d(b1, b2, v, a1), o2 = csg_orient3d(b1, b2, a2, v);
    /* both have the sign of (b2 - b1) . n_A for a point inside the angle
     * (and the opposite one in the vertical angle) */
    int ref = t2 > t1 ? 1 : -1;
    return o1 * ref >= 0 && o2 * ref >= 0;
}

int csg_triangles_meet(const csg_soup *s, uint32_t ta, uint32_t tb) {
    const uint32_t *A = s->T + 3 * (size_t)ta, *B = s->T + 3 * (size_t)tb;
    int in_b[3] = {-1, -1, -1}, shared = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (A[i] == B[j]) in_b[i] = j, shared++;
    if (shared == 3) return 1; /* the same triangle twice */
    if (shared == 0)
        return apart_meet(PT(s, A[0]), PT(s, A[1]), PT(s, A[2]), PT(s, B[0]), PT(s, B[1]), PT(s, B[2]));
    if (shared == 2) {
        int ia = in_b[0] < 0 ? 0 : in_b[1] < 0 ? 1 : 2;
        int jb = 3 - in_b[(ia + 1) % 3] - in_b[(ia + 2) % 3];
        const int64_t *u = PT(s, A[(ia + 1) % 3]), *v = PT(s, A[(ia + 2) % 3]), *a = PT(s, A[ia]), *b = PT(s, B[jb]);
        if (csg_orient3d(u, v, a, b) != 0) return 0;
        int ax = csg_dominant_axis(u, v, a), x = (ax + 1) % 3, y = (ax + 2) % 3;
        return csg_orient2d(u, v, a, x, y) == csg_orient2d(u, v, b, x, y);
    }
    int ia = in_b[0] >= 0 ? 0 : in_b[1] >= 0 ? 1 : 2, jb = in_b[ia];
    return vertex_meet(PT(s, A[ia]), PT(s, A[(ia + 1) % 3]), PT(s, A[(ia + 2) % 3]), PT(s, B[(jb + 1) % 3]),
                       PT(s, B[(jb + 2) % 3]));
}
