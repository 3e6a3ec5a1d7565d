/* Shared helpers of the lighthill command-line tool. Exit codes: 0 ok, 1 a run failed
 * (divergence, I/O), 2 bad usage or bad input. All errors go to stderr as
 * "lighthill CMD: what is wrong". */
#ifndef LH_CLI_H
#define LH_CLI_H

#include <stdio.h>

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
/* Take the value of option argv[*i] (advancing *i); prints an error and returns NULL if absent. */
const char* cli_value(const char* cmd, int argc, char** argv, int* i);
/* The value of option argv[*i] (advancing *i) as a finite number >= lo, in unit (for the
 * message); prints the error and returns 0 otherwise. */
int cli_value_min(const char* cmd, int argc, char** argv, int* i, double lo, const char* unit,
                  double* out);
/* Load path (or the built-in AmphiBot III when path is NULL); prints the error. 0 on success. */
int cli_load_model(const char* cmd, const char* path, lhModel* m);

/* Atomic output: write into "<path>.tmp.<pid>", then rename over path on success. */
typedef struct cliOut {
  FILE* f;
  char path[4096];
  char tmp[4200];
} cliOut;
int cli_out_open(const char* cmd, cliOut* o, const char* path); /* 0 ok */
int cli_out_commit(const char* cmd, cliOut* o);                 /* fclose + rename; 0 ok */
void cli_out_abort(cliOut* o);                                  /* fclose + remove the tmp */

/* JSON number: %.17g, or null for NaN/Inf. */
void cli_json_num(FILE* f, double v);
/* 1 when stderr is a terminal (show progress). */
int cli_progress_enabled(void);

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

/* Options shared by the simulating commands. */
typedef struct cliSim {
  const char* model_path;                  /* --model FILE, NULL = built-in AmphiBot III */
  double freq, amp_deg, waves, turn, ramp; /* NaN = the model's default gait */
  int cpg;                                 /* -1 = model default, 0 law, 1 CPG */
  double duration, dt;                     /* s */
  int hydro_off;                           /* LH_HYDRO_* flags switched off */
} cliSim;

/* Defaults: model gait, 10 s, dt = 5e-4 s, all hydrodynamics on. */
void cli_sim_init(cliSim* s);
/* If argv[*i] is a shared option, consume it (and its value): 1; not one: 0; bad value: -1. */
int cli_sim_option(const char* cmd, int argc, char** argv, int* i, cliSim* s);
/* Load the model, apply the hydro switches, build the gait, check dt/duration. 0 ok. */
int cli_sim_finish(const char* cmd, cliSim* s, lhModel* m, lhGait* g);
/* The help text of the shared options. */
void cli_sim_help(FILE* f);

#endif
