/* SPDX-License-Identifier: MIT */
/* lighthill calibration: the model values that make the simulator agree with measurements, with
 * their uncertainties (docs/fit.md).
 *
 * Weighted nonlinear least squares: minimise chi^2 = sum over the measurements (row i, quantity
 * q) of ((model_iq(x) - measured_iq) / sigma_iq)^2 over the model values x (keys of the model
 * file, set by lh_model_set_values) within their bounds, by MINPACK's Levenberg-Marquardt
 * (cminpack's lmder). Each bounded value is searched through the transform
 *     x = lo + (hi - lo) (1 + sin u) / 2
 * (u unbounded), so that every trial point lies within the bounds. The Jacobian is by forward
 * differences in x (backward at the upper bound), its columns' runs evaluated together on every
 * core, in batches of LH_BATCH_WIDTH robots where the model allows (lh_run_batch): every
 * residual is one run from rest (lh_run_experiment), the same run as lighthill sweep's for the
 * row's gait, and the fit is bit for bit the same whatever the thread count.
 *
 * Reports: the fitted values; the covariance (J^T J)^-1 of the unscaled values from the
 * Jacobian at the optimum (cminpack's covar; scaled by the residual variance chi^2 / (N - p) when
 * no sigmas are given), standard errors and correlation matrix; chi^2 and the reduced chi^2; the
 * singular values of the column-scaled Jacobian (each column divided by its norm) and, when the
 * smallest is below rcond times the largest, an identifiability warning naming the combination
 * of values (the right singular vector) that the data do not determine.
 *
 * Needs cminpack at build time (lh_fit_available); without it lh_fit returns LH_ERR_ARG and
 * says so. Like the rest of the library: no printing, no exit; lh_fit allocates its work space. */
#ifndef LIGHTHILL_FIT_H
#define LIGHTHILL_FIT_H

#include "lighthill/experiments.h"

#ifdef __cplusplus
extern "C" {
#endif
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility push(default)
#endif

#define LH_FIT_MAXPAR 16        /* fitted values of one problem */
#define LH_FIT_KEYLEN 96        /* longest model key, with its NUL */
#define LH_FIT_MAXROWS 100000L  /* measured runs */
#define LH_FIT_MAXSIMS 1000000L /* largest simulation budget */

/* What a row can measure: the sweep's output columns (docs/reproduction.md) of the same name. */
typedef enum {
  LH_FIT_SPEED = 0, /* speed_mps: the cruising speed of the last full period, m/s */
  LH_FIT_TORQUE,    /* max_motor_torque_nm: the peak motor torque of the last full period, N m */
  LH_FIT_RADIUS,    /* radius_m: the turning radius (a turning gait, turn != 0), m */
  LH_FIT_POWER,     /* power_motor_w: the mean motor power of the last full period, W */
  LH_FIT_COT,       /* cost_of_transport: that of the last full period */
  LH_FIT_NQ
} lhFitQuantity;

/* "speed_mps", "max_motor_torque_nm", "radius_m", "power_motor_w", "cost_of_transport"; NULL
 * for another value. */
const char* lh_fit_quantity_name(int q);
/* The quantity of that name, or -1. */
int lh_fit_quantity_find(const char* name);
/* The quantity q of a run's result (NaN when the run failed or has no full period). */
double lh_fit_quantity(const lhExpResult* r, int q);

/* A fitted model value. */
typedef struct lhFitParam {
  char key[LH_FIT_KEYLEN]; /* a model-file key (lh_model_set_values): "fluid.cd",
                              "segment.length[7]" */
  double lo, hi;           /* bounds, finite, lo < hi, in the key's SI unit */
  double x0;               /* start; NaN: the model's value (clipped into the bounds; the
                              midpoint when the model's file does not give the key) */
} lhFitParam;

/* One measured run. */
typedef struct lhFitRow {
  lhGait gait;             /* the gait run from rest */
  double duration;         /* s; 0: the problem's run.duration */
  double value[LH_FIT_NQ]; /* measured values; NaN: not measured in this row */
  double sigma[LH_FIT_NQ]; /* their standard deviations, > 0; NaN: no sigma (equal weights) */
} lhFitRow;

typedef struct lhFitProblem {
  int npar;                      /* 1..LH_FIT_MAXPAR */
  lhFitParam par[LH_FIT_MAXPAR]; /* distinct keys */
  long nrow;                     /* 1..LH_FIT_MAXROWS */
  const lhFitRow* rows;          /* nrow rows; every measurement has a sigma, or none has */
  lhRunOpts run;                 /* every run's options (no callbacks) */
  long max_sims;  /* simulation budget of the search (a residual evaluation costs nrow runs, a
                     Jacobian npar nrow); 0: 100 (npar + 1) nrow. The covariance may take one
                     more Jacobian at the end, when the last was not taken at the optimum */
  double ftol;    /* relative reduction of chi^2 at which the search stops; 0: 1e-10 */
  double xtol;    /* relative step of the (scaled) values at which it stops; 0: 1e-10 */
  double fd_step; /* the finite-difference step, relative: h = fd_step max(|x|, 1e-3 (hi - lo));
                     0: 1e-6 */
  double rcond;   /* identifiability threshold on the smallest over the largest singular value
                     of the column-scaled Jacobian; 0: 1e-4 */
  int threads;    /* worker threads; <= 0: all cores */
} lhFitProblem;

/* Defaults: no values, no rows, the sweep's run (10 s, RK4, dt = 5e-4 s, no stop distance). */
lhFitProblem lh_fit_problem_default(void);

/* Called after each evaluation of the residuals or of a Jacobian (serialised, from the calling
 * thread): sims is the number of simulations so far, chi2 the best chi^2 so far. A non-zero
 * return stops the fit (LH_ERR_STOPPED). */
typedef int (*lhFitFn)(void* user, long sims, double chi2);

typedef struct lhFitResult {
  int npar;
  long nres;                /* measurements (residuals) N */
  double x[LH_FIT_MAXPAR];  /* fitted values */
  double x0[LH_FIT_MAXPAR]; /* the start */
  double se[LH_FIT_MAXPAR]; /* standard errors (NaN when the covariance is singular) */
  double cov[LH_FIT_MAXPAR * LH_FIT_MAXPAR];  /* covariance, row-major, npar x npar */
  double corr[LH_FIT_MAXPAR * LH_FIT_MAXPAR]; /* correlation matrix */
  int at_bound[LH_FIT_MAXPAR];    /* 1: the value ended within 1e-6 (hi - lo) of a bound */
  double chi2;                    /* sum of squared weighted residuals at the optimum */
  double chi2_start;              /* at the start */
  double chi2_red;                /* chi2 / (N - npar); NaN when N <= npar */
  int weighted;                   /* 1: sigmas given; 0: equal weights (sigma 1), and the
                                     covariance scaled by chi2_red */
  long sims;                      /* simulations run */
  int evaluations;                /* residual evaluations (lmder's nfev) */
  int jacobians;                  /* Jacobian evaluations (njev, the last one at the optimum
                                     included) */
  int info;                       /* lmder's info code (1..4: converged; 5: the budget ran out;
                                     6..8: tolerances too small) */
  int converged;                  /* info in 1..4 */
  char info_text[128];            /* what info means */
  double sv[LH_FIT_MAXPAR];       /* singular values of the column-scaled Jacobian, largest first */
  double null_vec[LH_FIT_MAXPAR]; /* the right singular vector of the smallest one: the direction
                                     (in values scaled by their Jacobian columns' norms) the data
                                     determine least; its largest entry > 0 */
  int identifiable;               /* 0: sv[npar - 1] < rcond sv[0] */
  char identifiability[LH_ERRLEN]; /* when not identifiable: which combination, in words */
} lhFitResult;

/* 1 when the library was built with cminpack. */
int lh_fit_available(void);
/* Check p against m (keys load at the bounds, rows' gaits pass lh_run_check, measurements
 * finite, sigmas > 0 and all-or-none, radius only for turning gaits, at least npar measurements
 * in all): LH_OK, or LH_ERR_ARG with
 * a message naming the value or the row ("row 3: ..."). */
int lh_fit_check(const lhModel* m, const lhFitProblem* p, char* err, size_t errlen);
/* Fit p's values to p's rows for the model m. fitted (may be NULL; nrow LH_FIT_NQ entries,
 * row-major) gets each row's model values at the optimum (NaN where not measured). Returns LH_OK
 * (out filled: check out->converged and out->identifiable), LH_ERR_ARG (err names the input, or
 * "built without cminpack"), LH_ERR_NOMEM, LH_ERR_STOPPED (on_eval), or the status of a run that
 * failed at the start or in a Jacobian (err names the row and the values). */
int lh_fit(const lhModel* m, const lhFitProblem* p, lhFitFn on_eval, void* user, lhFitResult* out,
           double* fitted, char* err, size_t errlen);

/* ---- runs shared by cooperating processes (lh_fit_mpi in liblighthill_mpi, docs/mpi.md) ----
 *
 * Every process runs the same Levenberg-Marquardt search (lh_fit_shared with the same m and p)
 * and each runs only its share of every evaluation's simulations: the tasks (a fitted point and
 * up to LH_BATCH_WIDTH rows of one duration and controller, the same tasks as lh_fit's) are dealt
 * to the processes by a rule that depends only on p and share->size; gather then gives every
 * process the others' results, so that every process sees the same bytes and takes the same
 * steps: the result is lh_fit's, bit for bit, whatever the number of processes and threads. */

/* Collective over the processes, called by each at the same points of the fit (with the same
 * counts and elem): status is this process's LH_OK or failure. When every process passed LH_OK
 * and counts is not NULL, all receives the concatenation in rank order of every process's mine
 * (counts[r] elements of elem bytes from process r; mine holds counts[rank] of them), and gather
 * returns LH_OK; otherwise it returns the lowest (most negative) status over the processes,
 * exchanging nothing. The same return on every process. */
typedef int (*lhFitGatherFn)(void* user, int status, const void* mine, void* all,
                             const long* counts, size_t elem);

typedef struct lhFitShare {
  int rank, size;       /* this process, 0..size-1, of size >= 1 */
  lhFitGatherFn gather; /* the exchange (not called when size is 1) */
  void* user;
} lhFitShare;

/* lh_fit with the runs shared (share NULL or share->size 1: lh_fit). Every process passes the
 * same m (the same model file: lh_model_to_json's text) and p (rows included; p->threads may
 * differ) and gets the same out and fitted. on_eval is called on every process at the same
 * points: its return must be the same on every process (lh_fit_mpi's is rank 0's, broadcast). */
int lh_fit_shared(const lhModel* m, const lhFitProblem* p, const lhFitShare* share, lhFitFn on_eval,
                  void* user, lhFitResult* out, double* fitted, char* err, size_t errlen);

#if defined(__GNUC__) || defined(__clang__)
#pragma GCC visibility pop
#endif
#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_FIT_H */
