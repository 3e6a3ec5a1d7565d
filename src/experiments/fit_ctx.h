/* SPDX-License-Identifier: MIT */
/* What the calibration's files share (internal; docs/fit.md): the problem's rules
 * (experiments/fit.c), the search (fit_solve.c: the runs, the residuals, the Jacobian, MINPACK's
 * lmder), the uncertainties at the optimum (fit_stats.c). */
#ifndef LH_EXPERIMENTS_FIT_CTX_H
#define LH_EXPERIMENTS_FIT_CTX_H

#include <stdio.h>

#include "internal.h"
#include "lighthill/fit.h"

#define FIT_ERR(...)                                                                               \
  do {                                                                                             \
    if (err && errlen) snprintf(err, errlen, __VA_ARGS__);                                         \
    return LH_ERR_ARG;                                                                             \
  } while (0)

/* The run options of row r: the problem's, with the row's duration where it gives one. */
lhRunOpts lh_fit_row_opts(const lhFitProblem* p, const lhFitRow* r);

#ifdef LH_HAVE_CMINPACK
typedef struct {
  long start;
  int n;
} fitChunk;

typedef struct {
  const lhModel* m;
  const lhFitProblem* p;
  long nres;
  long* res_row; /* [nres] the row of each residual */
  int* res_q;    /* [nres] its quantity */
  double* res_w; /* [nres] 1 / sigma (1 without sigmas) */
  long* order;   /* [nrow] the rows sorted by (duration, controller) */
  fitChunk* chunk;
  long nchunk;
  int nth, nalloc; /* workers; work spaces allocated */
  lhData** work;
  lhBatch** bw;
  lhModel** models;     /* [npar + 1], each lh_model_copy of m */
  lhExpResult* results; /* [(npar + 1) nrow] */
  double* fx;           /* [npar + 1] x of each model */
  double* jx;           /* [nres npar] the last Jacobian in x, column-major */
  double jx_at[LH_FIT_MAXPAR];
  int have_jx;
  long sims, budget;
  int nev, njac; /* residual evaluations and Jacobians made */
  double best_chi2;
  lhFitFn on_eval;
  void* user;
  int status; /* the first failure (a run, a model value, memory, stopped, budget) */
  int budget_out;
  char* err;
  size_t errlen;
  double chi2_start;
  int start_done; /* the start was evaluated (later failed trial points are rejected steps) */
  double* col;    /* [nres] a Jacobian column's residuals */
  /* runs shared by processes (lh_fit_shared): NULL or size 1 alone */
  const lhFitShare* share;
  long* corder;       /* [nchunk] the chunks by decreasing cost (the deal's order) */
  int* owner;         /* [(npar + 1) nchunk] the process of each task of an evaluation */
  long* mine;         /* [(npar + 1) nchunk] this process's tasks, increasing */
  long* counts;       /* [size] tasks per process */
  long* pos;          /* [size] */
  lhExpResult* tpack; /* [(npar + 1) nchunk LH_BATCH_WIDTH] this process's tasks' results */
  lhExpResult* tall;  /* the same, every process's, in rank order */
  double* ubuf;       /* [size 2 LH_FIT_MAXPAR] every process's start (u, then x) */
} fitCtx;

/* The weighted residuals of point k; -1 (the row and quantity in c->err) when a run gave none. */
int lh_fit_residuals(fitCtx* c, int k, double* f, int report);
/* The covariance, standard errors, correlations and the identifiability at x (residuals f,
 * Jacobian c->jx). */
int lh_fit_statistics(fitCtx* c, const double* x, lhFitResult* out);
#endif

#endif
