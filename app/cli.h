/* SPDX-License-Identifier: MIT */
/* Shared helpers of the lighthill command-line tool. Exit codes: 0 ok, 1 a run failed
 * (divergence, I/O), 2 bad usage or bad input. All errors go to stderr as
 * "lighthill CMD: what is wrong". */
#ifndef LH_CLI_H
#define LH_CLI_H

#include <cjson/cJSON.h>
#include <stddef.h>
#include <stdio.h>

#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"

#define CLI_EXIT_FAIL 1
#define CLI_EXIT_USAGE 2

/* Print "lighthill <cmd>: <message>\n" to stderr. */
void cli_error(const char* cmd, const char* fmt, ...);
/* Parse a finite double for option opt; on failure print an error naming opt and return 0. */
int cli_double(const char* cmd, const char* opt, const char* s, double* out);
/* Parse an integer in [lo, hi] for option opt. */
int cli_int(const char* cmd, const char* opt, const char* s, long lo, long hi, long* out);
/* The value of option argv[*i] (advancing *i) as one of names[0..n): its index, or -1 with
 * "OPT: 'v' is not WHAT (a, b)" printed. */
int cli_choice(const char* cmd, int argc, char** argv, int* i, const char* what,
               const char* const* names, int n);
/* Take the value of option argv[*i] (advancing *i); prints an error and returns NULL if absent. */
const char* cli_value(const char* cmd, int argc, char** argv, int* i);
/* The value of option argv[*i] (advancing *i) as a finite number >= lo, in unit (for the
 * message); prints the error and returns 0 otherwise. */
int cli_value_min(const char* cmd, int argc, char** argv, int* i, double lo, const char* unit,
                  double* out);
/* Load path (or the built-in AmphiBot III when path is NULL) into a new *m (the caller
 * lh_model_free's it, also on failure); prints the error. 0 on success. */
int cli_load_model(const char* cmd, const char* path, lhModel** m);

/* ---- outputs, inputs, stdout (app/cli_out.c) ---- */
/* Longest output path accepted (bytes, with the NUL). */
#define CLI_PATHMAX 4096

/* Resolve the output path given to option opt (NULL: "output") into res: symlinks are followed
 * (an existing target is realpath'd; a new name is realpath(its directory) + "/" + name). Refused
 * with the message printed and CLI_EXIT_USAGE: an empty or too long name, an existing target that
 * is not a regular file (directory, device, FIFO, socket), a dangling symlink, a missing or
 * unwritable directory. 0 ok. */
int cli_out_resolve(const char* cmd, const char* opt, const char* path, char* res, size_t n);
/* 1 when the resolved paths a and b are the same file (same text, or same device and inode). */
int cli_same_file(const char* a, const char* b);
/* Check n output paths (NULL entries skipped) before a run: each resolves, no two are the same
 * file. 0 ok, else CLI_EXIT_USAGE (printed). */
int cli_outs_distinct(const char* cmd, int n, const char* const* opts, const char* const* paths);

/* Atomic output: the library's (lh_output_open, lighthill/io.h): written into "<resolved
 * path>.tmp.<pid>" ("<the name cut short>~<k>.tmp.<pid>" where that would be too long a name;
 * created O_EXCL, removed on SIGTERM, SIGINT, SIGHUP, SIGXFSZ, SIGPIPE), then renamed over the
 * resolved path on success; standard output ("-") written as it comes. */
typedef struct cliOut {
  FILE* f;
  char path[CLI_PATHMAX];
  const char* tmp; /* the temporary file ("" for stdout, once ended or before) */
  lhOutput* out;   /* the library's output (NULL for stdout) */
} cliOut;
/* 0 ok; CLI_EXIT_USAGE for a bad path, CLI_EXIT_FAIL when the file cannot be created (printed) */
int cli_out_open(const char* cmd, cliOut* o, const char* path);
int cli_out_commit(const char* cmd, cliOut* o); /* fflush + fclose + rename; 0 or CLI_EXIT_FAIL */
void cli_out_abort(cliOut* o);                  /* fclose + remove the tmp */
/* A temporary file the handlers remove (the library's: lh_output_open's, lhSweepSpec.on_temp),
 * and its end; cli_on_temp is the lhTempFn that calls them. */
void cli_tmp_register(const char* path);
void cli_tmp_unregister(const char* path);
void cli_on_temp(void* user, const char* tmp, int live);
/* Install the signal handlers that remove the temporary files, then re-raise. */
void cli_signals_install(void);

/* JSON output: build a cJSON tree, print it with lh_json_print (lighthill/io.h: strings escaped
 * by cJSON). Numbers: cli_jnum (lh_format_exact's text, the shortest that reads back as exactly
 * v: 0.0005, not 0.00050000000000000001) or cli_jnumf (a printf format), null when not finite.
 * Files are read by lh_text_read. */
cJSON* cli_jnum(double v);
cJSON* cli_jnumf(const char* fmt, double v);

/* Reopen closed descriptors 0-2 on /dev/null (read-only, so writes to a closed stdout fail). */
void cli_std_fds(void);
/* Flush and close stdout: CLI_EXIT_FAIL with a message when the results could not be written
 * (full device, closed stdout). */
int cli_stdout_finish(const char* cmd);

/* Repeated options: each command keeps one cliSeen; cli_once returns 0, or prints an error
 * naming the option and returns -1 when it was already given. */
typedef struct {
  const char* opt[64];
  int n;
} cliSeen;
int cli_once(const char* cmd, cliSeen* seen, const char* opt);
/* 1 when opt was given (recorded by cli_once). */
int cli_seen(const cliSeen* seen, const char* opt);

/* The number of ranks a launcher (mpirun, mpiexec, srun) says this process belongs to, from
 * its environment; 0 when it was not started by one. */
long cli_mpi_launched(void);
#ifdef LH_HAVE_MPI
/* Join the MPI world a launcher started this process in: MPI_Init_thread (MPI_THREAD_FUNNELED:
 * only the calling thread makes MPI calls) unless main did it already, then *size and *rank of
 * MPI_COMM_WORLD. Returns 1 when it initialised MPI (the caller ends with MPI_Finalize), 0 when
 * MPI was initialised before. */
int cli_mpi_join(int* argc, char*** argv, int* size, int* rank);
#endif

/* 1 when stderr is a terminal (show progress). */
int cli_progress_enabled(void);
/* Run `$LIGHTHILL_PYTHON -m lighthill.<module> OPTS... -` (the interpreter: $LIGHTHILL_PYTHON,
 * else /usr/bin/python3, else python3; the package beside this executable or the source tree's,
 * with this liblighthill) on text written to its stdin; opts NULL-terminated, at most 19. 0, or
 * CLI_EXIT_FAIL with the message printed (app/cmd_view.c). */
int cli_python_run(const char* cmd, const char* module, const char* const* opts, const char* text,
                   size_t len);

/* The sentence that explains warning bit w (LH_WARN_*) of r, of gait g on model m
 * (docs/file-formats.md, Warnings), into b. */
void cli_warning_text(char* b, size_t n, const lhModel* m, const lhGait* g, const lhExpResult* r,
                      int w);

/* Commands (each parses its own argv: argv[0] is the command name). */
int cmd_swim(int argc, char** argv);
int cmd_accel(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_model(int argc, char** argv);
int cmd_sweep(int argc, char** argv);
int cmd_midlines(int argc, char** argv);
int cmd_lateral(int argc, char** argv);
int cmd_thrust(int argc, char** argv);
int cmd_transient(int argc, char** argv);
int cmd_view(int argc, char** argv);
int cmd_animate(int argc, char** argv);
int cmd_optimize(int argc, char** argv);
int cmd_fit(int argc, char** argv);

/* Options shared by the simulating commands. */
typedef struct cliSim {
  const char* model_path;                  /* --model FILE, NULL = built-in AmphiBot III */
  double freq, amp_deg, waves, turn, ramp; /* NaN = the model's default gait */
  int cpg;                                 /* -1 = model default, 0 law, 1 CPG */
  int quadrature;                          /* -1 = the model's, else lhQuadrature */
  int integrator;                          /* LH_INT_RK4 (default) or LH_INT_DP54 */
  double rtol, atol;                       /* DP54 tolerances; NaN = the library's defaults */
  double duration, dt;                     /* s */
  int hydro_off;                           /* LH_HYDRO_* flags switched off */
  int saturate;                            /* --saturate: the servo's limits cut the torque */
  int servo;                               /* --servo: LH_SERVO_PD (default) or LH_SERVO_IDEAL */
  double pitch_amp_deg, pitch_waves;       /* the pitch wave (docs/3d.md); NaN = the model's */
  double pitch_offset_deg, pitch_phase_deg;
  double roll_amp_deg, roll_waves; /* the roll wave (docs/3d.md); NaN = the model's */
  double roll_offset_deg, roll_phase_deg;
  double cpg_axis_deg[6]; /* --cpg-pitch-amp, -lag, -offset, --cpg-roll-*; NaN = the model's */
  int force3d;            /* --3d: the planar model through the 3-D path */
  int has_current;        /* --current given */
  double current[3];      /* --current UX,UY[,UZ]: the water's velocity, m/s (earth frame) */
  int start_ground;       /* --start-ground: a run in a current starts at rest over ground */
  int has_surface;        /* --surface given */
  double surface_z;       /* --surface Z: the water's free surface z = Z, m (earth frame) */
  /* the ground (docs/conventions.md, Ground contact): --ground Z (m), --ground-slope DEG[,DIR]
   * (deg), --mu F,B,T; has_* 0: not given */
  int has_ground, has_slope, has_mu;
  double ground_z, slope_deg[2], mu[3];
  cliSeen seen; /* options given (repeats are refused) */
  int grid;     /* sweep: every gait run comes from the grid and is checked by the caller, so
                 * cli_sim_finish does not refuse the base gait's period (lh_run_check_opts) */
} cliSim;

/* Upper limits of the shared options (larger values are refused, exit 2). */
#define CLI_MAX_DURATION 1e6 /* s, also --ramp */
#define CLI_MAX_DISTANCE 1e6 /* m, --stop-distance */
/* Check a gait by the library's rules (lh_gait_validate), the message naming the option
 * (--freq, --amp, ...) that set the field broken. 0 ok. */
int cli_gait_check(const char* cmd, const lhGait* g);
/* Print the message of a library check that failed (st != 0), a leading "field:" of the run's
 * limits (lh_run_limits_check, lh_cycle_check: duration, dt, cycle, ...) named as the option
 * that sets it. 0 when st is 0, else -1. */
int cli_lib_check(const char* cmd, int st, const char* err);

/* Defaults: model gait, 10 s, dt = 5e-4 s, all hydrodynamics on. */
void cli_sim_init(cliSim* s);
/* If argv[*i] is a shared option, consume it (and its value): 1; not one: 0; bad value: -1. */
int cli_sim_option(const char* cmd, int argc, char** argv, int* i, cliSim* s);
/* Load the model into a new *m (the caller frees it, also on failure), apply the hydro switches,
 * build the gait, check dt/duration. 0 ok. */
int cli_sim_finish(const char* cmd, cliSim* s, lhModel** m, lhGait* g);
/* The run options of s: duration, dt, integrator and tolerances (no callbacks). */
lhRunOpts cli_run_opts(const cliSim* s);
/* The help text of the shared options. */
void cli_sim_help(FILE* f);

/* ---- standard output as an output, inputs, shipped models (app/cli_files.c) ---- */
/* 1 when path names standard output: "-" (or /dev/stdout, /dev/fd/1, /proc/self/fd/1).
 * cli_out_resolve gives it as "-", cli_out_open writes to stdout (no temporary file). */
int cli_is_stdout(const char* path);
/* For an output that cannot go to standard output: CLI_EXIT_USAGE with a message naming opt
 * and saying why when path is "-"; else 0. */
int cli_no_stdout(const char* cmd, const char* opt, const char* path, const char* why);
/* stdout held an output (flushed here); what the command prints next goes to stderr. 0 ok. */
int cli_stdout_to_stderr(const char* cmd);
/* 1 when a or b is standard output and the other the same (stdout redirected to that file). */
int cli_same_stdout(const char* a, const char* b);
/* The inputs no output may be: cli_input_add(opt, path) for a file read (cli_load_model adds
 * the model); cli_out_resolve adds each output it resolves (cli_output_add). Either refuses,
 * CLI_EXIT_USAGE with a message naming both options, a file that is already the other kind. */
int cli_input_add(const char* cmd, const char* opt, const char* path);
int cli_output_add(const char* cmd, const char* opt, const char* resolved);
/* The file of --model NAME: NAME itself when it exists (or cannot be looked at); else, for a
 * name without '/', NAME or NAME.json among the shipped models (the installed
 * <prefix>/share/lighthill/models found from this executable's location, then the source
 * tree's models/). 0 ok; -1 with a message listing the shipped names. */
int cli_model_find(const char* cmd, const char* name, char* path, size_t n);
/* lighthill model list: the shipped models, their one-line descriptions and where they are. */
int cli_model_list(const char* cmd);
/* A number's text (as %.17g wrote it) as a JSON number in its shortest exact form
 * (lh_format_exact), null when not finite; the text itself when it is not a number. */
cJSON* cli_jnum_text(const char* s);

#endif
