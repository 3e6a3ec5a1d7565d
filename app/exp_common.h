/* SPDX-License-Identifier: MIT */
/* What the commands of the paper's section 5 share (docs/architecture.md): small helpers, used by
 * the sweep too, and the options, the run and its callbacks of the single-gait commands midlines,
 * lateral, thrust and transient. Internal to the CLI. */
#ifndef LH_EXP_COMMON_H
#define LH_EXP_COMMON_H

#include <stddef.h>
#include <stdio.h>

#include "cli.h"

/* ---- small helpers ---- */
double now_s(void); /* CLOCK_MONOTONIC, s */
/* v rounded to 15 significant digits (what a range step lands on: 0.4 + 3 * 0.2 -> 1). */
double canon15(double v);

/* ---- the single-gait commands ---- */
enum { OPT_CYCLE = 1, OPT_SNAP = 2, OPT_EVERY = 4, OPT_PERIODS = 8, OPT_QUIET = 16 };
#define EXP_MAXROWS 10000000.0 /* rows of a snapshot CSV (midlines, transient) */

typedef struct {
  cliSim s;
  const char* out;
  const char* speeds; /* transient --speeds FILE */
  long cycle, snapshots, every, periods, per_period;
  int quiet;
} expOpts;

/* State shared by the callbacks of midlines, lateral, thrust and transient. */
typedef struct {
  const lhModel* m;
  double T, dt;
  long K;            /* the cycle measured (midlines, lateral, thrust) */
  long call;         /* sample index = step number (0: t = 0) */
  long done;         /* completed periods */
  lhPeriodStat stat; /* the statistics of cycle K */
  int have_stat;
  long stop_after; /* stop once this many periods are done (-1: at the end of the run) */
  /* snapshots (midlines, transient) */
  long* snap_step; /* step numbers of the snapshots */
  long nsnap, isnap;
  FILE* f;
  char gcols[200];
  /* per-period statistics (transient --speeds) */
  lhPeriodStat* per;
  long nper, capper;
  double* mid; /* the midline snapshots' x, y, z, arc: 4 lh_midline_size(m) (exp_setup) */
} expCtx;

/* The options common to the single-gait commands (allowed: OPT_* bits) in their --help. */
void exp_help_common(int allowed);
/* Parse the options of a single-gait command: 0 go on, 1 help was printed, -1 bad usage. */
int exp_parse(const char* cmd, int argc, char** argv, int allowed, expOpts* e, void (*help)(void));
/* Midline vertices of m: the segment frame origins and the tail tip (lh_midline). */
int midline_points(const lhModel* m);
/* The midline CSV header; a 3-D model adds the column z (docs/3d.md). */
void midline_header(FILE* f, const lhModel* m);
/* Run g for duration with the callbacks of c (midline snapshots, period statistics): 0, or the
 * exit status (the error is printed). */
int exp_run(const char* cmd, const lhModel* m, const lhGait* g, const cliSim* s, double duration,
            expCtx* c, lhExpResult* r);
/* Load the model (into a new *m the caller frees, also on failure) and gait (the CPG forced on when
 * force_cpg and no --law), set up the context for cycle K (K < 0: the first e->periods periods) and
 * the run length *dur, which reaches the end of the last cycle with a step to spare. 0 ok; else the
 * exit status (the error is printed).
 */
int exp_setup(const char* cmd, expOpts* e, lhModel** m, lhGait* g, expCtx* c, int force_cpg, long K,
              double* dur);
/* What exp_setup allocated in c (c zeroed or set up; may be called twice). */
void exp_ctx_free(expCtx* c);
/* N snapshots a period T must fall on distinct steps of dt: 0, or the exit status (printed). */
int snap_check(const char* cmd, const char* opt, long N, double T, double dt);
/* The setup of the one-cycle measurements (lateral, thrust): what they can run (RK4, as they
 * sample every step, and the PD servo), exp_setup of cycle e->cycle, a new *d for the model (the
 * caller frees it, also on failure) and the cycle checked by the library's rules (lh_cycle_check:
 * --cycle, --dt). 0 ok; else the exit status (the error is printed). */
int exp_cycle_setup(const char* cmd, expOpts* e, lhModel** m, lhGait* g, expCtx* c, lhData** d);

#endif
