/* cg_tet_io.c - tet mesh files: VTK .vtu (ASCII), Gmsh .msh 4.1 (ASCII),
 * TetGen .node/.ele/.face (cg_tet.h).  Readers check every count against
 * the bytes before allocating and every index against the points; messages
 * carry the line. */
#include "cg_io.h"
#include "cg_out.h"
#include "cg_tet.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- names -------------------------------------------------------------- */

static int ends_with(const char *s, const char *ext) {
    size_t n = strlen(s), e = strlen(ext);
    if (n < e) return 0;
    for (size_t i = 0; i < e; i++)
        if (tolower((unsigned char)s[n - e + i]) != ext[i]) return 0;
    return 1;
}

cg_tet_format cg_tet_format_by_path(const char *path) {
    if (!path) return CG_TETFMT_NONE;
    if (ends_with(path, ".vtu")) return CG_TETFMT_VTU;
    if (ends_with(path, ".msh")) return CG_TETFMT_MSH;
    if (ends_with(path, ".node") || ends_with(path, ".ele")) return CG_TETFMT_TETGEN;
    return CG_TETFMT_NONE;
}

const char *cg_tet_format_name(cg_tet_format f) {
    return f == CG_TETFMT_VTU ? "vtu" : f == CG_TETFMT_MSH ? "msh" : f == CG_TETFMT_TETGEN ? "tetgen" : "none";
}

cg_result cg_tet_tetgen_names(const char *path, char *node, char *ele, char *face, size_t n, cg_error *err) {
    size_t len = strlen(path);
    if (ends_with(path, ".node")) len -= 5;
    else if (ends_with(path, ".ele")) len -= 4;
    if (len + 6 > n || len > 4000) return cg_error_set(err, CG_ERR_INVALID, "%.200s: file name too long", path);
    snprintf(node, n, "%.*s.node", (int)len, path);
    snprintf(ele, n, "%.*s.ele", (int)len, path);
    snprintf(face, n, "%.*s.face", (int)len, path);
    return CG_OK;
}

/* ---- writers ------------------------------------------------------------- */

static cg_result wcheck(FILE *f, cg_error *err) {
    if (ferror(f)) return cg_error_set(err, CG_ERR_IO, "write error: %s", strerror(errno ? errno : EIO));
    return CG_OK;
}

cg_result cg_tet_write_vtu(const cg_tetmesh *t, FILE *f, cg_error *err) {
    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
               "header_type=\"UInt64\">\n"
               "  <UnstructuredGrid>\n"
               "    <Piece NumberOfPoints=\"%u\" NumberOfCells=\"%u\">\n"
               "      <Points>\n"
               "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            t->np, t->nt);
    for (uint32_t i = 0; i < t->np; i++) {
        const double *p = t->pos + 3 * (size_t)i;
        fprintf(f, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    fputs("        </DataArray>\n      </Points>\n      <Cells>\n"
          "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n", f);
    for (uint32_t i = 0; i < t->nt; i++) {
        const uint32_t *q = t->tets + 4 * (size_t)i;
        fprintf(f, "%u %u %u %u\n", q[0], q[1], q[2], q[3]);
    }
    fputs("        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n", f);
    for (uint32_t i = 0; i < t->nt; i++) fprintf(f, "%llu\n", 4ull * (i + 1));
    fputs("        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n", f);
    for (uint32_t i = 0; i < t->nt; i++) fputs("10\n", f);
    fputs("        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f);
    return wcheck(f, err);
}

cg_result cg_tet_write_msh(const cg_tetmesh *t, FILE *f, cg_error *err) {
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (uint32_t i = 0; i < t->np; i++)
        for (int k = 0; k < 3; k++) {
            double x = t->pos[3 * (size_t)i + k];
            if (i == 0 || x < lo[k]) lo[k] = x;
            if (i == 0 || x > hi[k]) hi[k] = x;
        }
    int s = t->nb > 0;
    fprintf(f, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 %d 1\n", s);
    if (s) fprintf(f, "1 %.17g %.17g %.17g %.17g %.17g %.17g 0 0\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    fprintf(f, "1 %.17g %.17g %.17g %.17g %.17g %.17g 0 %d%s\n$EndEntities\n", lo[0], lo[1], lo[2], hi[0], hi[1],
            hi[2], s, s ? " 1" : "");
    fprintf(f, "$Nodes\n1 %u %u %u\n3 1 0 %u\n", t->np, t->np ? 1u : 0u, t->np, t->np);
    for (uint32_t i = 0; i < t->np; i++) fprintf(f, "%u\n", i + 1);
    for (uint32_t i = 0; i < t->np; i++) {
        const double *p = t->pos + 3 * (size_t)i;
        fprintf(f, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    uint64_t ne = (uint64_t)t->nt + t->nb;
    fprintf(f, "$EndNodes\n$Elements\n%d %llu %u %llu\n3 1 4 %u\n", 1 + s, (unsigned long long)ne, ne ? 1u : 0u,
            (unsigned long long)ne, t->nt);
    for (uint32_t i = 0; i < t->nt; i++) {
        const uint32_t *q = t->tets + 4 * (size_t)i;
        fprintf(f, "%u %u %u %u %u\n", i + 1, q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
    }
    if (s) {
        fprintf(f, "2 1 2 %u\n", t->nb);
        for (uint32_t i = 0; i < t->nb; i++) {
            const uint32_t *q = t->faces + 3 * (size_t)i;
            fprintf(f, "%llu %u %u %u\n", (unsigned long long)t->nt + i + 1, q[0] + 1, q[1] + 1, q[2] + 1);
        }
    }
    fputs("$EndElements\n", f);
    return wcheck(f, err);
}

/* TetGen's corner order is cg's (a positive tet has det(b-a, c-a, d-a) > 0),
 * so .ele records are written and read as they are. */
cg_result cg_tet_write_node(const cg_tetmesh *t, FILE *f, cg_error *err) {
    fprintf(f, "%u 3 0 0\n", t->np);
    for (uint32_t i = 0; i < t->np; i++) {
        const double *p = t->pos + 3 * (size_t)i;
        fprintf(f, "%u %.17g %.17g %.17g\n", i, p[0], p[1], p[2]);
    }
    fputs("# written by cg\n", f);
    return wcheck(f, err);
}

cg_result cg_tet_write_ele(const cg_tetmesh *t, FILE *f, cg_error *err) {
    fprintf(f, "%u 4 0\n", t->nt);
    for (uint32_t i = 0; i < t->nt; i++) {
        const uint32_t *q = t->tets + 4 * (size_t)i;
        fprintf(f, "%u %u %u %u %u\n", i, q[0], q[1], q[2], q[3]);
    }
    fputs("# written by cg\n", f);
    return wcheck(f, err);
}

cg_result cg_tet_write_face(const cg_tetmesh *t, FILE *f, cg_error *err) {
    fprintf(f, "%u 0\n", t->nb);
    for (uint32_t i = 0; i < t->nb; i++) {
        const uint32_t *q = t->faces + 3 * (size_t)i;
        fprintf(f, "%u %u %u %u\n", i, q[0], q[1], q[2]);
    }
    fputs("# written by cg\n", f);
    return wcheck(f, err);
}

cg_result cg_tet_write_file(const cg_tetmesh *t, const char *path, cg_tet_format fmt, cg_error *err) {
    if (fmt == CG_TETFMT_NONE) fmt = cg_tet_format_by_path(path);
    if (fmt == CG_TETFMT_NONE)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: unknown tet mesh format (.vtu, .msh, .node, .ele)", path);
    if (fmt != CG_TETFMT_TETGEN) {
        cg_out o;
        cg_result r = cg_out_open(&o, path, err);
        if (r != CG_OK) return r;
        r = fmt == CG_TETFMT_VTU ? cg_tet_write_vtu(t, o.f, err) : cg_tet_write_msh(t, o.f, err);
        if (r != CG_OK) {
            cg_out_abort(&o);
            return r;
        }
        return cg_out_commit(&o, err);
    }
    char names[3][CG_OUT_PATH_MAX];
    cg_result r = cg_tet_tetgen_names(path, names[0], names[1], names[2], sizeof names[0], err);
    if (r != CG_OK) return r;
    cg_out o[3];
    memset(o, 0, sizeof o);
    int n = t->nb ? 3 : 2;
    for (int i = 0; i < n && r == CG_OK; i++) {
        if ((r = cg_out_open(&o[i], names[i], err)) != CG_OK) break;
        r = i == 0 ? cg_tet_write_node(t, o[i].f, err) : i == 1 ? cg_tet_write_ele(t, o[i].f, err)
                                                                  : cg_tet_write_face(t, o[i].f, err);
        if (r == CG_OK) r = cg_out_close(&o[i], err);
    }
    for (int i = 0; i < n && r == CG_OK; i++) r = cg_out_commit(&o[i], err);
    if (r != CG_OK)
        for (int i = 0; i < n; i++) cg_out_abort(&o[i]);
    return r;
}

/* ---- text scanning ------------------------------------------------------- */

typedef struct tx {
    const uint8_t *b;
    size_t n, p;
    uint32_t line; /* of b[p] */
    const char *src;
    int comments;  /* '#' starts a comment to the end of the line (TetGen) */
} tx;

static void tx_init(tx *s, const uint8_t *b, size_t n, const char *src, int comments) {
    s->b = b, s->n = n, s->p = 0, s->line = 1, s->src = src ? src : "<memory>", s->comments = comments;
}

/* Skip blanks; stop at a newline when !cross (returns 1 there). */
static void tx_ws(tx *s) {
    while (s->p < s->n) {
        uint8_t c = s->b[s->p];
        if (c == '\n') s->line++, s->p++;
        else if (isspace(c) || c == ',') s->p++; /* every blank tx_tok stops at: \v, \f too */
        else if (c == '#' && s->comments) {
            while (s->p < s->n && s->b[s->p] != '\n') s->p++;
        } else break;
    }
}

/* The next token (up to 63 bytes) into buf; 0 at the end or at '<' / '$'
 * (the end of a data section), -1 when too long. */
static int tx_tok(tx *s, char buf[64]) {
    tx_ws(s);
    size_t q = s->p;
    while (q < s->n && !isspace(s->b[q]) && s->b[q] != '<' && !(s->comments && s->b[q] == '#') && s->b[q] != ',') q++;
    if (q == s->p) return 0;
    if (q - s->p > 63) return -1;
    memcpy(buf, s->b + s->p, q - s->p);
    buf[q - s->p] = 0;
    s->p = q;
    return 1;
}

#define TXFAIL(s, err, ...) cg_error_set(err, CG_ERR_PARSE, __VA_ARGS__)

static cg_result tx_u64(tx *s, const char *what, uint64_t *v, cg_error *err) {
    char t[64];
    int k = tx_tok(s, t);
    if (k <= 0)
        return TXFAIL(s, err, "%.200s: line %u: %s expected, found %s", s->src, s->line, what,
                      k < 0 ? "a token too long" : s->p >= s->n ? "the end of the file" : "the end of the section");
    char *e;
    errno = 0;
    if (t[0] == '-' || !isdigit((unsigned char)t[0]))
        return TXFAIL(s, err, "%.200s: line %u: %s expected, found '%.40s'", s->src, s->line, what, t);
    unsigned long long x = strtoull(t, &e, 10);
    if (*e || errno)
        return TXFAIL(s, err, "%.200s: line %u: %s expected, found '%.40s'", s->src, s->line, what, t);
    *v = x;
    return CG_OK;
}

static cg_result tx_double(tx *s, const char *what, double *v, cg_error *err) {
    char t[64];
    int k = tx_tok(s, t);
    if (k <= 0)
        return TXFAIL(s, err, "%.200s: line %u: %s expected, found %s", s->src, s->line, what,
                      k < 0 ? "a token too long" : s->p >= s->n ? "the end of the file" : "the end of the section");
    char *e;
    double x = strtod(t, &e);
    if (*e || !isfinite(x))
        return TXFAIL(s, err, "%.200s: line %u: %s expected, found '%.40s'", s->src, s->line, what, t);
    *v = x;
    return CG_OK;
}

/* Skip the rest of the line (attributes, markers TetGen allows). */
static void tx_eol(tx *s) {
    while (s->p < s->n && s->b[s->p] != '\n') s->p++;
}

static size_t find(const uint8_t *b, size_t n, size_t from, const char *needle) {
    size_t k = strlen(needle);
    if (k == 0 || n < k) return SIZE_MAX;
    for (size_t i = from; i + k <= n; i++)
        if (b[i] == (uint8_t)needle[0] && !memcmp(b + i, needle, k)) return i;
    return SIZE_MAX;
}

static uint32_t line_at(const uint8_t *b, size_t p) {
    uint32_t l = 1;
    for (size_t i = 0; i < p; i++) l += b[i] == '\n';
    return l;
}

/* ---- .vtu ---------------------------------------------------------------- */

/* The value of attribute name="..." of the tag from b[p] to its '>': 1
 * found (into v), 0 absent, -1 malformed tag. */
static int xml_attr(const uint8_t *b, size_t n, size_t p, const char *name, char *v, size_t cap) {
    size_t end = p;
    while (end < n && b[end] != '>') end++;
    if (end >= n) return -1;
    size_t k = strlen(name);
    for (size_t i = p; i + k + 2 < end; i++) {
        if (!memcmp(b + i, name, k) && b[i + k] == '=' && (b[i + k + 1] == '"' || b[i + k + 1] == '\'') &&
            isspace(b[i - 1])) {
            uint8_t qch = b[i + k + 1];
            size_t s = i + k + 2, e = s;
            while (e < end && b[e] != qch) e++;
            if (e >= end || e - s >= cap) return -1;
            memcpy(v, b + s, e - s);
            v[e - s] = 0;
            /* values are echoed in messages, which are one line */
            for (char *c = v; *c; c++)
                if ((unsigned char)*c < 0x20 || *c == 0x7f) *c = '?';
            return 1;
        }
    }
    return 0;
}

/* One ascii DataArray starting at tag p: count numbers into dbl (or u64). */
static cg_result vtu_array(const uint8_t *b, size_t n, size_t p, const char *src, const char *what, uint64_t count,
                           double *dbl, uint64_t *u64, cg_error *err) {
    char v[64];
    int a = xml_attr(b, n, p, "format", v, sizeof v);
    if (a < 0) return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: malformed DataArray tag", src, line_at(b, p));
    if (a == 0 || strcmp(v, "ascii"))
        return cg_error_set(err, CG_ERR_UNSUPPORTED,
                            "%.200s: line %u: %s: DataArray format '%s' (cg reads format=\"ascii\" only)", src,
                            line_at(b, p), what, a ? v : "(none)");
    size_t q = p;
    while (q < n && b[q] != '>') q++;
    if (q >= n || b[q - 1] == '/')
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %s: DataArray without data", src, line_at(b, p), what);
    tx s;
    tx_init(&s, b, n, src, 0);
    s.p = q + 1, s.line = line_at(b, q + 1);
    for (uint64_t i = 0; i < count; i++) {
        cg_result r = dbl ? tx_double(&s, what, &dbl[i], err) : tx_u64(&s, what, &u64[i], err);
        if (r != CG_OK) return r;
    }
    tx_ws(&s);
    if (s.p >= s.n || s.b[s.p] != '<')
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %s: more values than the %llu expected", src, s.line,
                            what, (unsigned long long)count);
    return CG_OK;
}

cg_result cg_tet_read_vtu(const uint8_t *b, size_t n, const char *src, cg_tetmesh *t, cg_error *err) {
    cg_tetmesh_init(t);
    if (!src) src = "<memory>";
    size_t p = find(b, n, 0, "<VTKFile");
    if (p == SIZE_MAX) return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: not a VTK XML file (no <VTKFile>)", src);
    char v[64];
    if (xml_attr(b, n, p, "type", v, sizeof v) != 1 || strcmp(v, "UnstructuredGrid"))
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line %u: VTK file type is not UnstructuredGrid", src,
                            line_at(b, p));
    size_t pc = find(b, n, p, "<Piece");
    if (pc == SIZE_MAX) return cg_error_set(err, CG_ERR_PARSE, "%.200s: no <Piece>", src);
    if (find(b, n, pc + 6, "<Piece") != SIZE_MAX)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: more than one <Piece> (cg reads one)", src);
    uint64_t np, nc;
    char *e;
    if (xml_attr(b, n, pc, "NumberOfPoints", v, sizeof v) != 1 || !isdigit((unsigned char)v[0]) ||
        (np = strtoull(v, &e, 10), *e) || xml_attr(b, n, pc, "NumberOfCells", v, sizeof v) != 1 ||
        !isdigit((unsigned char)v[0]) || (nc = strtoull(v, &e, 10), *e))
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: <Piece> needs NumberOfPoints and NumberOfCells", src,
                            line_at(b, pc));
    /* every number takes two bytes at least */
    if (np > n / 6 || nc > n / 8 || np > UINT32_MAX || nc > UINT32_MAX)
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %llu points and %llu cells cannot fit in %zu bytes",
                            src, line_at(b, pc), (unsigned long long)np, (unsigned long long)nc, n);
    size_t pp = find(b, n, pc, "<Points"), pcl = find(b, n, pc, "<Cells");
    if (pp == SIZE_MAX || pcl == SIZE_MAX) return cg_error_set(err, CG_ERR_PARSE, "%.200s: no <Points> or <Cells>", src);
    size_t pend = find(b, n, pcl, "</Cells>");
    if (pend == SIZE_MAX) return cg_error_set(err, CG_ERR_PARSE, "%.200s: <Cells> is not closed", src);
    cg_result r = cg_tetmesh_alloc(t, (uint32_t)np, (uint32_t)nc, 0, err);
    if (r != CG_OK) return r;
    uint64_t *conn = malloc(sizeof *conn * (4 * nc + 1)), *off = malloc(sizeof *off * (nc + 1)),
             *typ = malloc(sizeof *typ * (nc + 1));
    if (!conn || !off || !typ) {
        r = cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %llu cells", src, (unsigned long long)nc);
        goto done;
    }
    size_t da = find(b, n, pp, "<DataArray");
    if (da == SIZE_MAX || da > pcl) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: <Points> has no DataArray", src, line_at(b, pp));
        goto done;
    }
    if (xml_attr(b, n, da, "NumberOfComponents", v, sizeof v) == 1 && strcmp(v, "3")) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: points with %s components (3 expected)", src,
                         line_at(b, da), v);
        goto done;
    }
    if ((r = vtu_array(b, n, da, src, "point coordinate", 3 * np, t->pos, NULL, err)) != CG_OK) goto done;
    int seen = 0;
    /* the connectivity's length is known only from the offsets: read those first */
    size_t dconn = SIZE_MAX;
    for (size_t q = find(b, n, pcl, "<DataArray"); q != SIZE_MAX && q < pend; q = find(b, n, q + 10, "<DataArray")) {
        if (xml_attr(b, n, q, "Name", v, sizeof v) != 1) continue;
        if (!strcmp(v, "connectivity")) dconn = q, seen |= 1;
        else if (!strcmp(v, "offsets")) {
            if ((r = vtu_array(b, n, q, src, "offset", nc, NULL, off, err)) != CG_OK) goto done;
            seen |= 2;
        } else if (!strcmp(v, "types")) {
            if ((r = vtu_array(b, n, q, src, "cell type", nc, NULL, typ, err)) != CG_OK) goto done;
            seen |= 4;
        }
    }
    if (seen != 7) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: <Cells> needs connectivity, offsets and types", src,
                         line_at(b, pcl));
        goto done;
    }
    for (uint64_t i = 0; i < nc; i++) {
        if (typ[i] != 10) {
            r = cg_error_set(err, CG_ERR_UNSUPPORTED,
                             "%.200s: cell %llu has VTK type %llu (cg reads tetrahedra, type 10, only)", src,
                             (unsigned long long)i, (unsigned long long)typ[i]);
            goto done;
        }
        if (off[i] != 4 * (i + 1)) {
            r = cg_error_set(err, CG_ERR_PARSE, "%.200s: cell %llu: offset %llu, expected %llu for a tetrahedron", src,
                             (unsigned long long)i, (unsigned long long)off[i], (unsigned long long)(4 * (i + 1)));
            goto done;
        }
    }
    if ((r = vtu_array(b, n, dconn, src, "point index", 4 * nc, NULL, conn, err)) != CG_OK) goto done;
    for (uint64_t i = 0; i < 4 * nc; i++) {
        if (conn[i] >= np) {
            r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: cell %llu has point %llu out of range (%llu points)",
                             src, line_at(b, dconn), (unsigned long long)(i / 4), (unsigned long long)conn[i],
                             (unsigned long long)np);
            goto done;
        }
        t->tets[i] = (uint32_t)conn[i];
    }
    r = cg_tetmesh_validate(t, src, err);
done:
    free(conn), free(off), free(typ);
    if (r != CG_OK) cg_tetmesh_free(t);
    return r;
}

/* ---- .msh 4.1 ------------------------------------------------------------ */

/* Gmsh's node count per element type (0 = unknown to cg). */
static unsigned msh_nodes(uint32_t type) {
    static const unsigned k[] = {0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13};
    return type < sizeof k / sizeof k[0] ? k[type] : 0;
}

static cg_result msh_expect(tx *s, const char *word, cg_error *err) {
    char t[64];
    int k = tx_tok(s, t);
    if (k <= 0 || strcmp(t, word))
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: '%s' expected, found %s%.40s%s", s->src, s->line,
                            word, k > 0 ? "'" : "", k > 0 ? t : "the end of the file", k > 0 ? "'" : "");
    return CG_OK;
}

cg_result cg_tet_read_msh(const uint8_t *b, size_t n, const char *src, cg_tetmesh *t, cg_error *err) {
    cg_tetmesh_init(t);
    tx s;
    tx_init(&s, b, n, src, 0);
    cg_result r;
    char tk[64];
    uint32_t *tagmap = NULL, *tets = NULL, *faces = NULL;
    double *pos = NULL;
    uint64_t mintag = 0, ntags = 0, np = 0, nt = 0, nb = 0;
    int have_nodes = 0, have_elems = 0;
    if ((r = msh_expect(&s, "$MeshFormat", err)) != CG_OK) return r;
    tk[0] = 0; /* printed below even when no token came */
    if (tx_tok(&s, tk) <= 0 || strncmp(tk, "4.1", 3))
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line %u: Gmsh format version '%.20s' (cg reads 4.1)",
                            src, s.line, tk);
    uint64_t ft, ds;
    if ((r = tx_u64(&s, "file type", &ft, err)) != CG_OK || (r = tx_u64(&s, "data size", &ds, err)) != CG_OK) return r;
    if (ft != 0)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line %u: binary .msh (cg reads ASCII)", src, s.line);
    if ((r = msh_expect(&s, "$EndMeshFormat", err)) != CG_OK) return r;
    for (;;) {
        int k = tx_tok(&s, tk);
        if (k == 0 && s.p >= s.n) break;
        if (k <= 0 || tk[0] != '$') {
            r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: a $Section expected", src, s.line);
            goto fail;
        }
        if (!strcmp(tk, "$Nodes")) {
            if (have_nodes) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: a second $Nodes", src, s.line);
                goto fail;
            }
            uint64_t nblocks, nn, lo, hi;
            if ((r = tx_u64(&s, "entity block count", &nblocks, err)) || (r = tx_u64(&s, "node count", &nn, err)) ||
                (r = tx_u64(&s, "min node tag", &lo, err)) || (r = tx_u64(&s, "max node tag", &hi, err)))
                goto fail;
            /* a node takes 8 bytes at least (its tag and three numbers) */
            if (nn > (n - s.p) / 8 || nn > UINT32_MAX || nblocks > nn + 1 || (nn && (hi < lo || hi - lo >= 8 * nn + 1024))) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %llu nodes with tags %llu..%llu do not fit the file",
                                 src, s.line, (unsigned long long)nn, (unsigned long long)lo, (unsigned long long)hi);
                goto fail;
            }
            mintag = lo, ntags = nn ? hi - lo + 1 : 0;
            pos = malloc(sizeof *pos * (3 * nn + 1));
            tagmap = malloc(sizeof *tagmap * (ntags + 1));
            if (!pos || !tagmap) {
                r = cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %llu nodes", src, (unsigned long long)nn);
                goto fail;
            }
            for (uint64_t i = 0; i < ntags; i++) tagmap[i] = UINT32_MAX;
            for (uint64_t bl = 0; bl < nblocks; bl++) {
                uint64_t dim, tag, par, m;
                if ((r = tx_u64(&s, "entity dimension", &dim, err)) || (r = tx_u64(&s, "entity tag", &tag, err)) ||
                    (r = tx_u64(&s, "parametric flag", &par, err)) || (r = tx_u64(&s, "block node count", &m, err)))
                    goto fail;
                if (par) {
                    r = cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line %u: parametric nodes", src, s.line);
                    goto fail;
                }
                if (m > nn - np) {
                    r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: more nodes than the %llu announced", src,
                                     s.line, (unsigned long long)nn);
                    goto fail;
                }
                for (uint64_t i = 0; i < m; i++) {
                    uint64_t g;
                    if ((r = tx_u64(&s, "node tag", &g, err))) goto fail;
                    if (g < mintag || g - mintag >= ntags || tagmap[g - mintag] != UINT32_MAX) {
                        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: node tag %llu out of range or repeated",
                                         src, s.line, (unsigned long long)g);
                        goto fail;
                    }
                    tagmap[g - mintag] = (uint32_t)(np + i);
                }
                for (uint64_t i = 0; i < 3 * m; i++)
                    if ((r = tx_double(&s, "node coordinate", &pos[3 * np + i], err))) goto fail;
                np += m;
            }
            if (np != nn) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %llu nodes read, %llu announced", src, s.line,
                                 (unsigned long long)np, (unsigned long long)nn);
                goto fail;
            }
            if ((r = msh_expect(&s, "$EndNodes", err))) goto fail;
            have_nodes = 1;
        } else if (!strcmp(tk, "$Elements")) {
            if (!have_nodes || have_elems) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: $Elements before $Nodes or twice", src, s.line);
                goto fail;
            }
            uint64_t nblocks, ne, lo, hi;
            if ((r = tx_u64(&s, "entity block count", &nblocks, err)) || (r = tx_u64(&s, "element count", &ne, err)) ||
                (r = tx_u64(&s, "min element tag", &lo, err)) || (r = tx_u64(&s, "max element tag", &hi, err)))
                goto fail;
            if (ne > (n - s.p) / 4 || ne > UINT32_MAX || nblocks > ne + 1) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: %llu elements do not fit the file", src, s.line,
                                 (unsigned long long)ne);
                goto fail;
            }
            tets = malloc(sizeof *tets * (4 * ne + 1));
            faces = malloc(sizeof *faces * (3 * ne + 1));
            if (!tets || !faces) {
                r = cg_error_set(err, CG_ERR_NOMEM, "%.200s: out of memory for %llu elements", src, (unsigned long long)ne);
                goto fail;
            }
            uint64_t seen = 0;
            for (uint64_t bl = 0; bl < nblocks; bl++) {
                uint64_t dim, tag, type, m;
                if ((r = tx_u64(&s, "entity dimension", &dim, err)) || (r = tx_u64(&s, "entity tag", &tag, err)) ||
                    (r = tx_u64(&s, "element type", &type, err)) || (r = tx_u64(&s, "block element count", &m, err)))
                    goto fail;
                unsigned k = type < 64 ? msh_nodes((uint32_t)type) : 0;
                if (!k) {
                    r = cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line %u: Gmsh element type %llu", src, s.line,
                                     (unsigned long long)type);
                    goto fail;
                }
                if (m > ne - seen) {
                    r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: more elements than the %llu announced", src,
                                     s.line, (unsigned long long)ne);
                    goto fail;
                }
                for (uint64_t i = 0; i < m; i++) {
                    uint64_t etag, g;
                    uint32_t c[10];
                    if ((r = tx_u64(&s, "element tag", &etag, err))) goto fail;
                    for (unsigned j = 0; j < k; j++) {
                        if ((r = tx_u64(&s, "node tag", &g, err))) goto fail;
                        if (g < mintag || g - mintag >= ntags || tagmap[g - mintag] == UINT32_MAX) {
                            r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: element %llu names node %llu, which is not in $Nodes",
                                             src, s.line, (unsigned long long)etag, (unsigned long long)g);
                            goto fail;
                        }
                        if (j < 10) c[j] = tagmap[g - mintag];
                    }
                    if (type == 4) memcpy(tets + 4 * nt++, c, 4 * sizeof *c);
                    else if (type == 2) memcpy(faces + 3 * nb++, c, 3 * sizeof *c);
                    /* other elements (points, lines, higher order) are not part of a linear tet mesh */
                }
                seen += m;
            }
            if ((r = msh_expect(&s, "$EndElements", err))) goto fail;
            have_elems = 1;
        } else {
            /* another section ($Entities, $PhysicalNames, ...): skip to its end */
            char end[70];
            snprintf(end, sizeof end, "$End%s", tk + 1);
            size_t q = find(b, n, s.p, end);
            if (q == SIZE_MAX) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: section %s is not closed", src, s.line, tk);
                goto fail;
            }
            for (; s.p < q; s.p++) s.line += b[s.p] == '\n';
            s.p = q + strlen(end);
        }
    }
    if (!have_nodes || !have_elems) {
        r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: no $Nodes or no $Elements", src, s.line);
        goto fail;
    }
    t->np = (uint32_t)np, t->pos = pos;
    t->nt = (uint32_t)nt, t->tets = tets;
    t->nb = (uint32_t)nb, t->faces = nb ? faces : NULL;
    if (!nb) free(faces);
    free(tagmap);
    if ((r = cg_tetmesh_validate(t, src, err)) != CG_OK) cg_tetmesh_free(t);
    return r;
fail:
    free(pos), free(tagmap), free(tets), free(faces);
    return r;
}

/* ---- TetGen -------------------------------------------------------------- */

/* The header line of a TetGen file: up to 4 numbers, then records of
 * "index v..." numbered from first (0 or 1, set by the first record). */
static cg_result tg_header(tx *s, uint64_t *h, int nh, cg_error *err) {
    tx_ws(s);
    uint32_t line = s->line;
    for (int i = 0; i < nh; i++) {
        h[i] = 0;
        tx_ws(s);
        if (s->line != line || s->p >= s->n) {
            if (i == 0) return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: empty file", s->src, s->line);
            break; /* the rest of the header is optional */
        }
        cg_result r = tx_u64(s, "header number", &h[i], err);
        if (r != CG_OK) return r;
        /* stop at the end of the header line */
        size_t q = s->p;
        while (q < s->n && (s->b[q] == ' ' || s->b[q] == '\t' || s->b[q] == '\r')) q++;
        if (q >= s->n || s->b[q] == '\n' || s->b[q] == '#') {
            for (int j = i + 1; j < nh; j++) h[j] = 0;
            tx_eol(s);
            return CG_OK;
        }
    }
    tx_eol(s);
    return CG_OK;
}

static cg_result tg_index(tx *s, uint64_t want, uint64_t *first, int is_first, cg_error *err) {
    uint64_t i;
    cg_result r = tx_u64(s, "record number", &i, err);
    if (r != CG_OK) return r;
    if (is_first) {
        if (i > 1) return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: numbering starts at %llu (0 or 1 expected)", s->src, s->line, (unsigned long long)i);
        *first = i;
    } else if (i != want + *first) {
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: record %llu where %llu was expected", s->src, s->line,
                            (unsigned long long)i, (unsigned long long)(want + *first));
    }
    return CG_OK;
}

cg_result cg_tet_read_tetgen(const uint8_t *nb_, size_t nn, const char *node_src, const uint8_t *eb, size_t ne,
                             const char *ele_src, const uint8_t *fb, size_t nf, const char *face_src,
                             cg_tetmesh *t, cg_error *err) {
    cg_tetmesh_init(t);
    tx s;
    uint64_t h[4], first = 0;
    cg_result r;
    tx_init(&s, nb_, nn, node_src, 1);
    if ((r = tg_header(&s, h, 4, err)) != CG_OK) return r;
    uint64_t np = h[0];
    if (h[1] != 3)
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: dimension %llu (3 expected)", s.src, (unsigned long long)h[1]);
    if (np > nn / 8 || np > UINT32_MAX)
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: %llu points cannot fit in %zu bytes", s.src,
                            (unsigned long long)np, nn);
    tx e;
    tx_init(&e, eb, ne, ele_src, 1);
    uint64_t he[4];
    if ((r = tg_header(&e, he, 3, err)) != CG_OK) return r;
    uint64_t nt = he[0];
    if (he[1] != 4 && he[1] != 10)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: line 1: %llu nodes per tetrahedron (4 or 10 expected)",
                            e.src, (unsigned long long)he[1]);
    if (nt > ne / 10 || nt > UINT32_MAX)
        return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: %llu tets cannot fit in %zu bytes", e.src,
                            (unsigned long long)nt, ne);
    uint64_t nbf = 0, hf[2] = {0, 0};
    tx f;
    if (fb) {
        tx_init(&f, fb, nf, face_src, 1);
        if ((r = tg_header(&f, hf, 2, err)) != CG_OK) return r;
        nbf = hf[0];
        if (nbf > nf / 8 || nbf > UINT32_MAX)
            return cg_error_set(err, CG_ERR_PARSE, "%.200s: line 1: %llu faces cannot fit in %zu bytes", f.src,
                                (unsigned long long)nbf, nf);
    }
    if ((r = cg_tetmesh_alloc(t, (uint32_t)np, (uint32_t)nt, (uint32_t)nbf, err)) != CG_OK) return r;
    for (uint64_t i = 0; i < np; i++) {
        if ((r = tg_index(&s, i, &first, i == 0, err))) goto fail;
        for (int k = 0; k < 3; k++)
            if ((r = tx_double(&s, "coordinate", &t->pos[3 * i + k], err))) goto fail;
        tx_eol(&s); /* attributes, boundary marker */
    }
    uint64_t firste = 0;
    for (uint64_t i = 0; i < nt; i++) {
        if ((r = tg_index(&e, i, &firste, i == 0, err))) goto fail;
        uint64_t c[4];
        for (int k = 0; k < 4; k++) {
            if ((r = tx_u64(&e, "point number", &c[k], err))) goto fail;
            if (c[k] < first || c[k] - first >= np) {
                r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: tet %llu has point %llu out of range (%llu points from %llu)",
                                 e.src, e.line, (unsigned long long)i, (unsigned long long)c[k], (unsigned long long)np,
                                 (unsigned long long)first);
                goto fail;
            }
        }
        uint32_t *q = t->tets + 4 * i;
        for (int k = 0; k < 4; k++) q[k] = (uint32_t)(c[k] - first);
        tx_eol(&e);
    }
    if (fb) {
        uint64_t firstf = 0;
        for (uint64_t i = 0; i < nbf; i++) {
            if ((r = tg_index(&f, i, &firstf, i == 0, err))) goto fail;
            for (int k = 0; k < 3; k++) {
                uint64_t c;
                if ((r = tx_u64(&f, "point number", &c, err))) goto fail;
                if (c < first || c - first >= np) {
                    r = cg_error_set(err, CG_ERR_PARSE, "%.200s: line %u: face %llu has point %llu out of range",
                                     f.src, f.line, (unsigned long long)i, (unsigned long long)c);
                    goto fail;
                }
                t->faces[3 * i + k] = (uint32_t)(c - first);
            }
            tx_eol(&f);
        }
    }
    if ((r = cg_tetmesh_validate(t, node_src, err)) == CG_OK) return CG_OK;
fail:
    cg_tetmesh_free(t);
    return r;
}

cg_result cg_tet_read_file(const char *path, cg_tetmesh *t, cg_error *err) {
    cg_tetmesh_init(t);
    cg_tet_format fmt = cg_tet_format_by_path(path);
    uint8_t *d[3] = {NULL, NULL, NULL};
    size_t n[3] = {0, 0, 0};
    int mapped[3] = {0, 0, 0};
    cg_result r;
    if (fmt == CG_TETFMT_NONE)
        return cg_error_set(err, CG_ERR_UNSUPPORTED, "%.200s: not a tet mesh file (.vtu, .msh, .node, .ele)", path);
    if (fmt != CG_TETFMT_TETGEN) {
        if ((r = cg_file_load(path, &d[0], &n[0], &mapped[0], err)) != CG_OK) return r;
        r = fmt == CG_TETFMT_VTU ? cg_tet_read_vtu(d[0], n[0], path, t, err) : cg_tet_read_msh(d[0], n[0], path, t, err);
        cg_file_release(d[0], n[0], mapped[0]);
        return r;
    }
    char names[3][CG_OUT_PATH_MAX];
    if ((r = cg_tet_tetgen_names(path, names[0], names[1], names[2], sizeof names[0], err)) != CG_OK) return r;
    if ((r = cg_file_load(names[0], &d[0], &n[0], &mapped[0], err)) != CG_OK) return r;
    if ((r = cg_file_load(names[1], &d[1], &n[1], &mapped[1], err)) != CG_OK) {
        cg_file_release(d[0], n[0], mapped[0]);
        return r;
    }
    cg_error ignore;
    int have_face = cg_file_load(names[2], &d[2], &n[2], &mapped[2], &ignore) == CG_OK;
    r = cg_tet_read_tetgen(d[0], n[0], names[0], d[1], n[1], names[1], have_face ? d[2] : NULL, n[2], names[2], t, err);
    for (int i = 0; i < 3; i++)
        if (d[i]) cg_file_release(d[i], n[i], mapped[i]);
    return r;
}
