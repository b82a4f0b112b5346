/* cli.h - conventions shared by every cg-* command (see man/cg.7):
 * input is a file or "-"/absent for stdin; -o FILE (or -o -) for output;
 * -f NAME forces a format; --json, --quiet, --help, --version; progress on
 * stderr only when it is a terminal.  Exit codes below. */
#ifndef CG_CLI_H
#define CG_CLI_H
#include "cg_mesh.h"
#include "cg_io.h"
#include "cg_out.h"
#include "cg_volume_io.h"
#include "cg_repair.h"
#include "cg_csg.h"
#include "cg_sg_io.h"

enum {
    CG_EXIT_OK = 0,       /* success */
    CG_EXIT_DEFECTS = 1,  /* the check found defects / target not met */
    CG_EXIT_USAGE = 2,    /* bad command line */
    CG_EXIT_INPUT = 3,    /* unreadable or invalid input */
    CG_EXIT_OUTPUT = 4    /* could not write output */
};

/* Options every command understands.  cli_parse fills it; unknown options
 * are handed to the command's own handler. */
typedef struct cli {
    const char *prog;
    const char *usage;        /* one-paragraph help text */
    const char *inputs[4096]; /* positional arguments */
    int ninputs;
    const char *output;       /* -o, NULL if absent */
    const char *format;       /* -f for output (and -i for input) */
    const char *in_format;
    int json, quiet, verbose;
    int force;                /* --force: allow -o to replace an input file */
    const char *grid;         /* --grid-name NAME: the grid of a .vdb to read (default: the first float grid) */
    int progress;             /* stderr is a terminal and not --quiet */
} cli;

/* Handler for command-specific options.  Return the number of argv entries
 * consumed (1 or 2), 0 if the option is unknown, -1 on a bad value (after
 * printing why). */
typedef int (*cli_option_fn)(cli *c, int argc, char **argv, int i, void *user);

/* Parse argv.  Exits with 0 after --help/--version and with 2 on usage
 * errors. */
void cli_parse(cli *c, int argc, char **argv, cli_option_fn fn, void *user);
/* Error helpers: print "prog: msg" on stderr. */
void cli_error(const cli *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
int cli_usage_error(const cli *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Reader options for commands: the defaults plus, when cg is built with
 * the Draco bridge, the Draco decoder (.drc and glTF Draco primitives), and
 * the readers' notes printed on stderr unless --quiet. */
cg_read_options cli_read_options(const cli *c);
/* Read path ("-" or NULL: stdin, refused with usage when it is a terminal)
 * with ro (NULL: cli_read_options). */
cg_result cli_load(const cli *c, const char *path, const cg_read_options *ro, cg_mesh *m, cg_error *err);
/* Read input i ("-" when absent) or exit 3 with the reader's message. */
int cli_read(const cli *c, const char *path, cg_mesh *m);
/* ---- scenes (cg_sg_io.h) ----
 * cli_load_scene reads path as a scene graph: glTF (by its bytes, or -i
 * gltf|glb) keeps its nodes (*is_gltf = 1); any other mesh becomes a scene
 * of one node named after the file.  cli_read_scene exits 3 on bad input. */
cg_result cli_load_scene(const cli *c, const char *path, cg_sg *s, int *is_gltf, cg_error *err);
int cli_read_scene(const cli *c, const char *path, cg_sg *s, int *is_gltf);
/* 1 when the output (-f, else -o's extension) is glb or gltf. */
int cli_output_is_gltf(const cli *c);
/* Write the scene to -o as glTF keeping its nodes (-f / the extension says
 * glb or gltf), else flattened (cg_sg_flatten) to any mesh format, or exit 4
 * (as cli_write; a scene with a cycle is exit 3). */
int cli_write_scene(const cli *c, const cg_sg *s, const cg_write_options *opt);

/* ---- volumes (cg_volume_io.h): .cgv, the stream between commands, and
 * .vdb through the OpenVDB bridge when it is built.  Stdin is read once and
 * kept (cli holds the bytes until exit), so a command may look at it
 * (cli_is_volume) and then read it as a mesh or a volume. */
/* The volume reader/writer hooks: the OpenVDB bridge's when built. */
cg_volume_read_options cli_volume_read_options(const cli *c);
cg_volume_write_options cli_volume_write_options(const cli *c);
/* What path ("-"/NULL: stdin, refused with usage when a terminal) holds:
 * CG_VOLFMT_NATIVE / VDB / NRRD / META for a volume, 0 for anything else (a
 * mesh, or a file that cannot be opened: the reader says why). */
int cli_is_volume(const cli *c, const char *path);
/* Read a volume from path ("-"/NULL: stdin); "x.vdb: OpenVDB support not
 * built (apt-get install libopenvdb-dev)" without the bridge. */
cg_result cli_load_volume(const cli *c, const char *path, cg_volume *v, cg_error *err);
/* The same, or exit 3 with the reader's message. */
int cli_read_volume(const cli *c, const char *path, cg_volume *v);
/* A mesh or a volume, whichever path holds (the bytes are read once; -i
 * NAME of a mesh format forces a mesh).  ro: mesh reader options (NULL:
 * cli_read_options).  Free with cli_input_free. */
typedef struct cli_input {
    int is_volume;
    cg_mesh mesh;   /* when !is_volume */
    cg_volume vol;  /* when is_volume */
} cli_input;
cg_result cli_load_any(const cli *c, const char *path, const cg_read_options *ro, cli_input *in, cg_error *err);
void cli_input_free(cli_input *in);
/* The line segments (OBJ l, PLY edge elements) of path ("-": stdin's kept
 * bytes), which a cg_mesh does not hold: cg-info's wireframe level.  0
 * when there are none or the file cannot be read again. */
uint64_t cli_line_segments(const cli *c, const char *path);
/* Write the volume to -o (stdout when absent), the format from -f or the
 * extension (stdout: the native stream; .vdb needs the bridge), or exit 4;
 * refuses to overwrite an input as cli_write does. */
int cli_write_volume(const cli *c, const cg_volume *v);
/* Exit 4 with a message when path names one of the inputs (through a
 * symlink or a hard link too; stdin when it is that file), unless --force. */
void cli_check_output(const cli *c, const char *path);
/* Every file a command writes goes through these: cli_out_open checks the
 * path, opens a temporary file beside it (cg_out.h) and registers it so a
 * fatal signal removes it; it exits 4 on failure.  cli_out_commit renames
 * it into place and returns CG_EXIT_OK, or prints why and returns
 * CG_EXIT_OUTPUT (the temporary file is gone).  cli_out_abort drops it. */
void cli_out_open(const cli *c, const char *path, cg_out *o);
int cli_out_commit(const cli *c, cg_out *o);
void cli_out_abort(cg_out *o);
/* The same without printing or exiting (for batch workers): the message
 * goes to err. */
cg_result cli_out_begin(const cli *c, const char *path, cg_out *o, cg_error *err);
cg_result cli_out_end(cg_out *o, cg_error *err);
/* An output folder: made when missing (1) or already there (0); exits 4
 * when it cannot be.  A folder this run made is removed again, when still
 * empty, on a fatal signal or by cli_unmake_dir (after a failure);
 * cli_keep_dir says the outputs are in place. */
int cli_make_dir(const cli *c, const char *path);
void cli_unmake_dir(void);
void cli_keep_dir(void);
/* Writer options for commands: the defaults plus, when cg is built with
 * the Draco bridge, the Draco encoder (.drc and glTF Draco primitives). */
cg_write_options cli_write_options(const cli *c);
/* Write the mesh to -o (stdout when absent) or exit 4.  opt (NULL: the
 * defaults) gets the Draco encoder when it has none (cli_write_options);
 * Draco output (-f drc, a .drc name, opt->draco) from a build without the
 * bridge exits 2, saying so, before anything is written. */
int cli_write(const cli *c, const cg_mesh *m, const cg_write_options *opt);
/* One progress line on stderr, only when it is a terminal and not --quiet
 * (c->progress): "prog: what 42%", redrawn at most ten times a second;
 * fraction < 0 prints what alone (a step of unknown length).
 * cli_progress_end clears the line before other output. */
void cli_progress(const cli *c, const char *what, double fraction);
void cli_progress_end(const cli *c);
/* Seconds on the monotonic clock, for the timings commands report. */
double cli_now(void);
/* Parse numbers strictly; return 0 on success. */
int cli_parse_double(const char *s, double *out);
int cli_parse_uint(const char *s, unsigned long *out);
/* A size such as 8G or 512M (powers of 1024); 0 when it parses. */
int cli_parse_size(const char *s, uint64_t *out);
/* The grid options of the volume builders (cg-sdf, cg-voxelize): option s
 * with value v, when it is --resolution N (1..10^6), --threads N (capped
 * at 64) or --max-memory SIZE: 2 when taken, -1 on a bad value (said),
 * 0 when s is none of them. */
typedef struct cli_grid_args {
    unsigned long resolution;
    unsigned threads;
    uint64_t max_memory;
} cli_grid_args;
int cli_grid_option(cli *c, const char *s, const char *v, cli_grid_args *g);
/* Longest side of the box of m's finite vertices (0 when none), the voxel
 * of --resolution N being this / N; the box's sides in side[3] when not
 * NULL. */
double cli_mesh_longest_side(const cg_mesh *m, double side[3]);
/* The CGAL bridge's exact self-intersection hooks for cg_repair (count,
 * resolve, pairs, union), or NULL when cg is built without it. */
const cg_selfint_hooks *cli_selfint_hooks(void);
/* The file name without its folder and extension ("stdin" for -),
 * malloc'ed (NULL when out of memory): the group an input's faces get. */
char *cli_file_label(const char *path);
/* The CGAL bridge's exact cut for cg_csg, or NULL without it. */
const cg_csg_hooks *cli_csg_hooks(void);
#endif
