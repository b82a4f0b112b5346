// cg_tetgen.cpp - TetGen 1.5 behind cg_tetgen.h.  Every throw is caught
// here; with isolate the run happens in a forked child, so TetGen's asserts
// (abort), crashes and endless loops end the child, not the command.
#include "cg_tetgen.h"

#include <tetgen.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <initializer_list>
#include <new>

#include <fcntl.h>
#include <poll.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

namespace {

const char *code_text(int x, cg_result *r) {
    switch (x) {
    case 1: *r = CG_ERR_NOMEM; return "out of memory";
    case 2: *r = CG_ERR_INVALID; return "internal error (TetGen could not mesh this input)";
    case 3: *r = CG_ERR_TOPOLOGY; return "the surface intersects itself";
    case 4: *r = CG_ERR_INVALID; return "a very small input feature size was detected (TetGen -T)";
    case 5: *r = CG_ERR_INVALID; return "two very close input facets were detected";
    case 10: *r = CG_ERR_INVALID; return "input error";
    default: *r = CG_ERR_INVALID; return "unknown error";
    }
}

// The run itself, in whichever process: TetGen's exceptions to a result.
cg_result run(const double *pts, uint32_t np, const uint32_t *tris, uint32_t ntri, const cg_tetgen_options *o,
              cg_tetmesh *out, cg_error *err) {
    cg_tetmesh_init(out);
    if (np < 4 || ntri < 4) return cg_error_set(err, CG_ERR_TOPOLOGY, "%u points, %u triangles: no volume", np, ntri);
    if (np > (uint32_t)INT32_MAX || ntri > (uint32_t)INT32_MAX / 3)
        return cg_error_set(err, CG_ERR_INVALID, "too large for TetGen (%u points, %u triangles)", np, ntri);
    char sw[128];
    cg_tetgen_switches(o, sw, sizeof sw);
    try {
        tetgenio in, res;
        in.firstnumber = 0;
        in.numberofpoints = (int)np;
        in.pointlist = new REAL[3 * (size_t)np];
        std::memcpy(in.pointlist, pts, sizeof(double) * 3 * (size_t)np);
        in.numberoffacets = (int)ntri;
        in.facetlist = new tetgenio::facet[ntri];
        in.facetmarkerlist = nullptr;
        // one polygon per facet, each allocated as tetgenio's destructor frees it
        for (uint32_t i = 0; i < ntri; i++) {
            tetgenio::facet &f = in.facetlist[i];
            f.numberofpolygons = 1;
            f.polygonlist = new tetgenio::polygon[1];
            f.numberofholes = 0;
            f.holelist = nullptr;
            f.polygonlist[0].numberofvertices = 3;
            f.polygonlist[0].vertexlist = new int[3];
            for (int k = 0; k < 3; k++) f.polygonlist[0].vertexlist[k] = (int)tris[3 * (size_t)i + k];
        }
        tetrahedralize(sw, &in, &res);
        if (res.numberoftetrahedra <= 0 || res.numberofpoints <= 0 || !res.tetrahedronlist || !res.pointlist)
            return cg_error_set(err, CG_ERR_TOPOLOGY,
                                "TetGen made no tetrahedra: the surface encloses no volume (open or inside-out?)");
        if (res.numberofcorners != 4)
            return cg_error_set(err, CG_ERR_INVALID, "TetGen returned %d corners per tet", res.numberofcorners);
        cg_result r = cg_tetmesh_alloc(out, (uint32_t)res.numberofpoints, (uint32_t)res.numberoftetrahedra, 0, err);
        if (r != CG_OK) return r;
        std::memcpy(out->pos, res.pointlist, sizeof(double) * 3 * (size_t)out->np);
        if (o->regions && res.numberoftetrahedronattributes >= 1 && res.tetrahedronattributelist) {
            out->region = static_cast<uint32_t *>(std::malloc(sizeof(uint32_t) * ((size_t)out->nt + 1)));
            if (!out->region) {
                cg_tetmesh_free(out);
                return cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u region numbers", out->nt);
            }
            const int na = res.numberoftetrahedronattributes;
            for (size_t i = 0; i < out->nt; i++) {
                double g = res.tetrahedronattributelist[i * (size_t)na];
                out->region[i] = g >= 0 && g < 4294967295.0 ? (uint32_t)g : 0;
            }
        }
        for (size_t i = 0; i < 4 * (size_t)out->nt; i++) {
            int v = res.tetrahedronlist[i];
            if (v < 0 || (uint32_t)v >= out->np) {
                cg_tetmesh_free(out);
                return cg_error_set(err, CG_ERR_INVALID, "TetGen returned point %d of %u", v, (unsigned)res.numberofpoints);
            }
            out->tets[i] = (uint32_t)v;
        }
        return CG_OK;
    } catch (int x) {
        cg_result r;
        const char *what = code_text(x, &r);
        return cg_error_set(err, r, "TetGen: %s (code %d)", what, x);
    } catch (const std::bad_alloc &) {
        return cg_error_set(err, CG_ERR_NOMEM, "TetGen: out of memory");
    } catch (const std::exception &e) {
        return cg_error_set(err, CG_ERR_INVALID, "TetGen: %.300s", e.what());
    } catch (...) {
        return cg_error_set(err, CG_ERR_INVALID, "TetGen: unknown exception");
    }
}

// The child's answer: a header, then the arrays.
struct answer {
    int32_t code;
    uint32_t np, nt;
    int32_t has_region;
    char msg[512];
};

bool write_all(int fd, const void *p, size_t n) {
    const char *c = static_cast<const char *>(p);
    while (n) {
        ssize_t k = write(fd, c, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return false;
        c += k, n -= (size_t)k;
    }
    return true;
}

double now() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Read n bytes with the deadline (0 = none): 1 ok, 0 end of stream, -1 timeout, -2 error.
int read_all(int fd, void *p, size_t n, double deadline) {
    char *c = static_cast<char *>(p);
    while (n) {
        int ms = -1;
        if (deadline > 0) {
            double left = deadline - now();
            if (left <= 0) return -1;
            ms = (int)(left * 1000) + 1;
        }
        pollfd pf = {fd, POLLIN, 0};
        int k = poll(&pf, 1, ms);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) return -2;
        if (k == 0) return -1;
        ssize_t got = read(fd, c, n);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return -2;
        if (got == 0) return 0;
        c += got, n -= (size_t)got;
    }
    return 1;
}

cg_result isolated(const double *pts, uint32_t np, const uint32_t *tris, uint32_t ntri, const cg_tetgen_options *o,
                   cg_tetmesh *out, cg_error *err) {
    cg_tetmesh_init(out);
    int fds[2];
    if (pipe(fds) != 0) return cg_error_set(err, CG_ERR_IO, "pipe: %s", std::strerror(errno));
    std::fflush(stdout);
    std::fflush(stderr);
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close(fds[0]), close(fds[1]);
        return cg_error_set(err, CG_ERR_NOMEM, "fork: %s", std::strerror(e));
    }
    if (pid == 0) {
        // the child: TetGen's text away from stdout, the command's signal
        // handlers (which remove the parent's outputs) back to the defaults
        close(fds[0]);
        for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT}) std::signal(s, SIG_DFL);
#ifdef __linux__
        // the child dies with the command (killed, or stopped by a signal
        // while TetGen runs), never meshing on as an orphan
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(1);
#endif
        int to = o->quiet ? open("/dev/null", O_WRONLY) : dup(2);
        if (to >= 0) dup2(to, 1), close(to);
        cg_tetmesh t;
        cg_error e = {};
        cg_result r = run(pts, np, tris, ntri, o, &t, &e);
        std::fflush(stdout);
        answer a = {};
        a.code = (int32_t)r;
        std::memcpy(a.msg, e.msg, sizeof a.msg);
        a.msg[sizeof a.msg - 1] = 0;
        if (r == CG_OK) a.np = t.np, a.nt = t.nt, a.has_region = t.region != nullptr;
        bool ok = write_all(fds[1], &a, sizeof a);
        if (ok && r == CG_OK)
            ok = write_all(fds[1], t.pos, sizeof(double) * 3 * (size_t)t.np) &&
                 write_all(fds[1], t.tets, sizeof(uint32_t) * 4 * (size_t)t.nt) &&
                 (!t.region || write_all(fds[1], t.region, sizeof(uint32_t) * (size_t)t.nt));
        _exit(ok ? 0 : 1);
    }
    close(fds[1]);
    double deadline = o->time_limit > 0 ? now() + o->time_limit : 0;
    answer a = {};
    int k = read_all(fds[0], &a, sizeof a, deadline);
    cg_result r = CG_OK;
    if (k == 1 && a.code != CG_OK) {
        a.msg[sizeof a.msg - 1] = 0;
        r = cg_error_set(err, (cg_result)a.code, "%s", a.msg);
    } else if (k == 1) {
        r = cg_tetmesh_alloc(out, a.np, a.nt, 0, err);
        if (r == CG_OK) {
            k = read_all(fds[0], out->pos, sizeof(double) * 3 * (size_t)a.np, deadline);
            if (k == 1) k = read_all(fds[0], out->tets, sizeof(uint32_t) * 4 * (size_t)a.nt, deadline);
            if (k == 1 && a.has_region) {
                out->region = static_cast<uint32_t *>(std::malloc(sizeof(uint32_t) * ((size_t)a.nt + 1)));
                if (!out->region) r = cg_error_set(err, CG_ERR_NOMEM, "out of memory for %u region numbers", a.nt);
                else k = read_all(fds[0], out->region, sizeof(uint32_t) * (size_t)a.nt, deadline);
            }
        }
    }
    if (k == -1) kill(pid, SIGKILL);
    close(fds[0]);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (r != CG_OK && k == 1) { // TetGen's own error (or no memory here), already set
        cg_tetmesh_free(out);
        return r;
    }
    if (k == -1) {
        cg_tetmesh_free(out);
        return cg_error_set(err, CG_ERR_INVALID, "TetGen did not finish within %g s (stopped)", o->time_limit);
    }
    if (WIFSIGNALED(st)) {
        cg_tetmesh_free(out);
        int s = WTERMSIG(st);
        return cg_error_set(err, CG_ERR_INVALID, "TetGen %s (signal %d: %s) on this input",
                            s == SIGABRT ? "failed an internal assertion" : "crashed", s, strsignal(s));
    }
    if (k != 1 || r != CG_OK || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        cg_tetmesh_free(out);
        if (r != CG_OK) return r;
        return cg_error_set(err, CG_ERR_INVALID, "TetGen exited with status %d before sending the mesh",
                            WIFEXITED(st) ? WEXITSTATUS(st) : -1);
    }
    return CG_OK;
}

}  // namespace

extern "C" void cg_tetgen_switches(const cg_tetgen_options *o, char *buf, size_t n) {
    int k = std::snprintf(buf, n, "pz%s%s%s", o->verbose ? "V" : "Q", o->keep_boundary ? "Y" : "", o->regions ? "A" : "");
    if (k < 0 || (size_t)k >= n) return;
    if (o->quality > 0 || o->min_dihedral > 0) {
        double q = o->quality > 0 ? o->quality : 2.0;
        int m = o->min_dihedral > 0 ? std::snprintf(buf + k, n - k, "q%.9g/%.9g", q, o->min_dihedral)
                                    : std::snprintf(buf + k, n - k, "q%.9g", q);
        if (m < 0 || (size_t)m >= n - k) return;
        k += m;
    }
    if (o->max_volume > 0) std::snprintf(buf + k, n - k, "a%.9g", o->max_volume);
}

extern "C" cg_result cg_tetgen_tetrahedralize(const double *pts, uint32_t np, const uint32_t *tris, uint32_t ntri,
                                              const cg_tetgen_options *o, cg_tetmesh *out, cg_error *err) {
    cg_tetgen_options def = {};
    if (!o) o = &def;
    for (size_t i = 0; i < 3 * (size_t)ntri; i++)
        if (tris[i] >= np)
            return cg_error_set(err, CG_ERR_INVALID, "triangle %zu has point %u of %u", i / 3, tris[i], np);
    try {
        return o->isolate ? isolated(pts, np, tris, ntri, o, out, err) : run(pts, np, tris, ntri, o, out, err);
    } catch (...) {
        cg_tetmesh_free(out);
        return cg_error_set(err, CG_ERR_NOMEM, "TetGen bridge: out of memory");
    }
}
