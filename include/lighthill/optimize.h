/* SPDX-License-Identifier: MIT */
/* lighthill optimisation: the best gait (and model values) within bounds, under the servo's
 * torque limit as a constraint (docs/optimize.md).
 *
 * The method: a space-filling initial design (a Latin hypercube drawn from the seed), run on every
 * core, then local runs of NLopt's COBYLA (derivative-free, with the torque limit as an inequality
 * constraint, not a penalty) from the best distinct points of the design, the local runs in
 * parallel. Every evaluation is one lh_run_experiment from rest; the same problem and seed give
 * the same evaluations, bit for bit, whatever the thread count.
 *
 * Needs NLopt at build time (lh_optimize_available); without it lh_optimize returns LH_ERR_ARG
 * and says so. Like the rest of the library: no printing, no exit. */
#ifndef LIGHTHILL_OPTIMIZE_H
#define LIGHTHILL_OPTIMIZE_H

#include "lighthill/experiments.h"

#ifdef __cplusplus
extern "C" {
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

#define LH_OPT_MAXVAR 16       /* variables of one problem */
#define LH_OPT_KEYLEN 96       /* longest model key, with its NUL */
#define LH_OPT_MAXEVAL 100000L /* largest evaluation budget */

/* What a variable sets. */
typedef enum {
  LH_OPT_FREQ = 0, /* gait nu, Hz */
  LH_OPT_AMP,      /* gait A, rad */
  LH_OPT_WAVES,    /* gait k */
  LH_OPT_TURN,     /* gait alpha */
  LH_OPT_MODEL,    /* a numeric value of the model file, named by its key (lh_model_set_values) */
  /* the pitch and roll laws of a 3-D gait (docs/3d.md, Gaits; lhGait.pitch_* and roll_*): a
   * model with no motor of that axis refuses them (lh_gait_model_check) */
  LH_OPT_PITCH_AMP,    /* A_p, rad */
  LH_OPT_PITCH_WAVES,  /* k_p */
  LH_OPT_PITCH_OFFSET, /* rad (pitch axes +y: > 0 dives) */
  LH_OPT_PITCH_PHASE,  /* phi_p, rad */
  LH_OPT_ROLL_AMP,     /* rad */
  LH_OPT_ROLL_WAVES,
  LH_OPT_ROLL_OFFSET, /* rad */
  LH_OPT_ROLL_PHASE   /* rad */
} lhOptVarKind;

/* What is optimised. */
typedef enum {
  LH_OBJ_SPEED = 0, /* maximise the cruising speed (lhResult.speed), m/s */
  LH_OBJ_COT,       /* minimise the cost of transport of the last period (lhPeriodStat) */
  /* 3-D models only (lh_model_is_3d; docs/3d.md, Optimisation in 3-D), of the last full period: */
  LH_OBJ_DEPTH_RATE, /* minimise the depth rate lhPeriodStat.vz (earth z up): the fastest dive */
  LH_OBJ_CLIMB_RATE, /* maximise it: the fastest climb */
  LH_OBJ_LEVEL       /* minimise |vz| + roll_weight |roll| (the mean head roll, lhPeriodStat.roll):
                        the straightest level swim, subject to speed >= min_speed (> 0) */
} lhObjective;

typedef struct lhOptVar {
  int kind;                /* lhOptVarKind */
  char key[LH_OPT_KEYLEN]; /* LH_OPT_MODEL: "segment.length[7]" (one item) or "fluid.cd" */
  double lo, hi;           /* bounds, lo < hi, in the variable's unit (amp in rad) */
} lhOptVar;

typedef struct lhOptProblem {
  int objective; /* lhObjective */
  int nvar;      /* 1..LH_OPT_MAXVAR */
  lhOptVar var[LH_OPT_MAXVAR];
  lhGait base;             /* the gait's values that are not variables */
  lhRunOpts run;           /* every evaluation's run (no callbacks) */
  int torque_constraint;   /* 1: the peak motor torque of the last period <= the model's
                              torque_limit (which must then be > 0) */
  long max_evals;          /* evaluation budget, design included, 2..LH_OPT_MAXEVAL */
  long design;             /* initial-design points; 0: 10 per variable, at most a third of
                              the budget */
  int starts;              /* local runs after the design; 0: 4 */
  double xtol;             /* a local run stops when a step moves every variable by less than
                              xtol of its range; 0: 1e-4 */
  unsigned long long seed; /* the design's random draw */
  int threads;             /* worker threads, <= 0: all cores */
  double min_speed;        /* LH_OBJ_LEVEL only: a second constraint, the cruising speed
                              (lhResult.speed) >= min_speed, m/s (must be > 0 there) */
  double roll_weight;      /* LH_OBJ_LEVEL only: the weight of |mean roll| against |vz|, m/s per
                              rad (>= 0; lh_opt_problem_default: 1) */
} lhOptProblem;

/* Maximise speed over (freq, amp, waves) in the bounds of the CLI's default, with the model's
 * torque limit as the constraint (when it has one), 200 evaluations, seed 1, the sweep's run
 * (10 s, RK4, dt = 5e-4 s, stop at 5 m). The caller sets base (the model's gait). */
lhOptProblem lh_opt_problem_default(void);

/* One evaluation. */
typedef struct lhOptEval {
  int start;               /* 0: the initial design; s >= 1: the s-th local run */
  long k;                  /* its number within the design or that local run, from 0 */
  double x[LH_OPT_MAXVAR]; /* the variables' values (units of lhOptVar) */
  lhGait gait;             /* the gait it ran */
  lhExpResult r;           /* what the run gave */
  double objective;        /* the speed (m/s), the cost of transport, the depth rate vz (m/s,
                              LH_OBJ_DEPTH_RATE and LH_OBJ_CLIMB_RATE) or |vz| + roll_weight
                              |roll| (m/s); NaN when the run failed or gave no full period */
  double torque_margin;    /* max_motor_torque - torque_limit, N m; NaN without limit */
  int feasible;            /* the run gave an objective and kept the constraint (LH_OBJ_LEVEL:
                              and speed >= min_speed) */
} lhOptEval;

/* Called for every evaluation as it finishes (calls are serialised; in completion order: sort by
 * (start, k) for a deterministic order). d is the worker's data (d->msg explains a failure). A
 * non-zero return stops the optimisation: no further evaluation starts. */
typedef int (*lhOptFn)(void* user, const lhOptEval* e, const lhData* d);

typedef struct lhOptResult {
  lhOptEval best;       /* the best feasible evaluation, ties to the smallest (start, k); when none
                           is feasible (found = 0), the one closest to the torque limit */
  int found;            /* 1 when an evaluation was feasible */
  long evaluations;     /* evaluations run */
  long design;          /* of which in the initial design */
  int starts;           /* local runs made */
  int nlopt_status[64]; /* NLopt's result code of each local run (the first 64) */
} lhOptResult;

/* 1 when the library was built with NLopt. */
int lh_optimize_available(void);
/* Check p against m (bounds, keys, budget, the constraint's limit, that every corner's gait
 * passes lh_run_check_opts): LH_OK, or LH_ERR_ARG with a message naming the variable or field. */
int lh_opt_check(const lhModel* m, const lhOptProblem* p, char* err, size_t errlen);
/* Solve p for the model m. on_eval may be NULL. Returns LH_OK (out filled), LH_ERR_ARG (err
 * says which input), LH_ERR_NOMEM, or LH_ERR_STOPPED when on_eval stopped it (out holds what was
 * found so far). Allocates its work space (a model and a data per worker). */
int lh_optimize(const lhModel* m, const lhOptProblem* p, lhOptFn on_eval, void* user,
                lhOptResult* out, char* err, size_t errlen);

/* ---- the pieces of lh_optimize, for drivers that share its work (lh_optimize_mpi) ------------
 * lh_optimize is: lh_opt_run_design(.., 0, 1, ..), lh_opt_pick_starts, lh_opt_run_local(.., 0, 1,
 * ..), the best by lh_opt_better. A driver may run the design points and the local runs of p in
 * any share (first, first + stride, ...) on any number of processes, as long as
 * lh_opt_pick_starts sees the whole design: the evaluations are the same, bit for bit. */

/* The design's size and the most local runs of p. */
void lh_opt_plan(const lhOptProblem* p, long* design, int* starts);
/* Evaluate the design points i = first, first + stride, ... (< the design's size) into design[i]
 * (design has the design's size; other entries untouched), on p->threads workers; on_eval as in
 * lh_optimize. LH_OK, LH_ERR_ARG, LH_ERR_NOMEM or LH_ERR_STOPPED. */
int lh_opt_run_design(const lhModel* m, const lhOptProblem* p, long first, long stride,
                      lhOptEval* design, lhOptFn on_eval, void* user, char* err, size_t errlen);
/* The local runs' start points from the whole design: u0[s * LH_OPT_MAXVAR + k] (scaled to [0,
 * 1]), *nstarts of them (at most 64). LH_OK or LH_ERR_NOMEM. */
int lh_opt_pick_starts(const lhOptProblem* p, const lhOptEval* design, double* u0, int* nstarts);
/* Run the local runs s = first, first + stride, ... (< nstarts) from u0, one per worker;
 * nlopt_status[s] (may be NULL; 64 entries) gets NLopt's result code. Returns as
 * lh_opt_run_design. */
int lh_opt_run_local(const lhModel* m, const lhOptProblem* p, const double* u0, int nstarts,
                     int first, int stride, lhOptFn on_eval, void* user, int* nlopt_status,
                     char* err, size_t errlen);
/* 1 when a is better than b: feasible first, then the objective, then (infeasible) the smaller
 * torque margin, then the smaller (start, k). */
int lh_opt_better(const lhOptProblem* p, const lhOptEval* a, const lhOptEval* b);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_OPTIMIZE_H */
