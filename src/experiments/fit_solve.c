/* SPDX-License-Identifier: MIT */
/* Calibration (docs/fit.md), the search (experiments/fit_ctx.h): weighted nonlinear least
 * squares by MINPACK's Levenberg-Marquardt (cminpack's lmder), the Jacobian by forward
 * differences whose runs go on every core in batches (lh_run_batch) or are shared by processes
 * (lh_fit_shared); the uncertainties at the optimum are fit_stats.c's.
 *
 * Bounds: x = lo + (hi - lo) (1 + sin u) / 2; lmder searches u. The Jacobian in u is the one in
 * x times dx/du = (hi - lo) cos(u) / 2; the covariance is that of x, from the Jacobian in x at the
 * optimum. */
#include "experiments/fit_ctx.h"
#include "lighthill/io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef LH_HAVE_CMINPACK
#define __cminpack_double__
#include <cminpack.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

/* The model's value of key ("group.key" or "group.key[i]": lh_model_get_value, the key table's):
 * NaN for a key it refuses, or (without an index) whose items differ. */
static double model_value(const lhModel* m, const char* key) {
  double v;
  return lh_model_get_value(m, key, &v, NULL, 0) == LH_OK ? v : NAN;
}

#ifdef LH_HAVE_CMINPACK

static int shared(const fitCtx* c) {
  return c->share && c->share->size > 1;
}

/* The processes of the ntask = nm nchunk tasks of an evaluation of nm points: the tasks in the
 * order of their chunks' cost (decreasing; a chunk's points together), dealt round robin. A rule
 * of the problem and the number of processes only, the same on every process. Fills c->owner,
 * c->counts and c->mine; returns this process's task count. */
static long deal(fitCtx* c, int nm) {
  const int size = c->share->size, rank = c->share->rank;
  for (int r = 0; r < size; r++) c->counts[r] = 0;
  long j = 0;
  for (long ci = 0; ci < c->nchunk; ci++)
    for (int k = 0; k < nm; k++, j++) {
      const int r = (int)(j % size);
      c->owner[(long)k * c->nchunk + c->corder[ci]] = r;
      c->counts[r]++;
    }
  long n = 0;
  for (long t = 0; t < (long)nm * c->nchunk; t++)
    if (c->owner[t] == rank) c->mine[n++] = t;
  return n;
}

static void to_x(const lhFitProblem* p, const double* u, double* x) {
  for (int k = 0; k < p->npar; k++) {
    const double lo = p->par[k].lo, hi = p->par[k].hi;
    double v = lo + (hi - lo) * (1 + sin(u[k])) / 2;
    x[k] = v < lo ? lo : v > hi ? hi : v;
  }
}

/* Run every row for nm points X[k npar ..] into c->results[k nrow ..]: one task per (point,
 * chunk of rows), on every worker. LH_OK, or the first failure (c->err says which). */
static int eval_points(fitCtx* c, int nm, const double* X) {
  const lhFitProblem* p = c->p;
  const char* keys[LH_FIT_MAXPAR];
  for (int k = 0; k < p->npar; k++) keys[k] = p->par[k].key;
  for (int k = 0; k < nm; k++) {
    char why[LH_ERRLEN];
    int st = lh_model_set_values(c->m, p->npar, keys, X + (size_t)k * (size_t)p->npar, c->models[k],
                                 why, sizeof(why));
    if (st) {
      if (c->err && c->errlen) snprintf(c->err, c->errlen, "fit: %s", why);
      return st;
    }
  }
  const long ntask = (long)nm * c->nchunk;
  const long nrow = p->nrow;
  const int share = shared(c);
  const long nrun = share ? deal(c, nm) : ntask; /* the tasks this process runs */
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(c->nth)
#endif
  for (long j = 0; j < nrun; j++) {
    const long t = share ? c->mine[j] : j;
#ifdef _OPENMP
    const int tid = omp_get_thread_num();
#else
    const int tid = 0;
#endif
    const int k = (int)(t / c->nchunk);
    const fitChunk* ch = &c->chunk[t % c->nchunk];
    const lhModel* mk = c->models[k];
    const lhFitRow* r0 = &p->rows[c->order[ch->start]];
    const lhRunOpts o = lh_fit_row_opts(p, r0);
    lhGait g[LH_BATCH_WIDTH];
    lhExpResult res[LH_BATCH_WIDTH];
    for (int l = 0; l < ch->n; l++) g[l] = p->rows[c->order[ch->start + l]].gait;
    if (c->bw[tid] && lh_batch_supported(mk, &o)) {
      lh_run_batch(mk, c->bw[tid], g, ch->n, &o, res);
    } else {
      for (int l = 0; l < ch->n; l++)
        lh_run_experiment(mk, c->work[tid], &g[l], &o, NULL, NULL, &res[l]);
    }
    for (int l = 0; l < ch->n; l++) {
      if (share)
        c->tpack[(size_t)j * LH_BATCH_WIDTH + (size_t)l] = res[l];
      else
        c->results[(size_t)k * (size_t)nrow + (size_t)c->order[ch->start + l]] = res[l];
    }
  }
  if (share) { /* every process's results, to every process */
    const lhFitShare* sh = c->share;
    const int st = sh->gather(sh->user, LH_OK, c->tpack, c->tall, c->counts,
                              sizeof(lhExpResult) * LH_BATCH_WIDTH);
    if (st) {
      if (c->err && c->errlen)
        snprintf(c->err, c->errlen, "fit: another process failed (%s)", lh_status_str(st));
      return st;
    }
    long off = 0;
    for (int r = 0; r < sh->size; r++) {
      c->pos[r] = off;
      off += c->counts[r];
    }
    for (long t = 0; t < ntask; t++) {
      const int k = (int)(t / c->nchunk);
      const fitChunk* ch = &c->chunk[t % c->nchunk];
      const lhExpResult* src = &c->tall[(size_t)c->pos[c->owner[t]]++ * LH_BATCH_WIDTH];
      for (int l = 0; l < ch->n; l++)
        c->results[(size_t)k * (size_t)nrow + (size_t)c->order[ch->start + l]] = src[l];
    }
  }
  c->sims += (long)nm * nrow;
  return LH_OK;
}

/* The weighted residuals of point k; -1 (the row and quantity in c->err) when a run gave none. */
int lh_fit_residuals(fitCtx* c, int k, double* f, int report) {
  const lhFitProblem* p = c->p;
  for (long i = 0; i < c->nres; i++) {
    const long row = c->res_row[i];
    const lhExpResult* r = &c->results[(size_t)k * (size_t)p->nrow + (size_t)row];
    const double v = lh_fit_quantity(r, c->res_q[i]);
    if (!isfinite(v)) {
      if (report && c->err && c->errlen) {
        char xs[256] = "";
        size_t o = 0;
        for (int j = 0; j < p->npar && o < sizeof(xs); j++)
          o += (size_t)snprintf(xs + o, sizeof(xs) - o, "%s%s = %.9g", j ? ", " : "", p->par[j].key,
                                c->fx[(size_t)k * (size_t)p->npar + (size_t)j]);
        snprintf(c->err, c->errlen, "row %ld: the run (%s) gave no %s: %s%s", row + 1,
                 r->res.status != LH_OK ? lh_sweep_status(r) : "no full period",
                 lh_fit_quantity_name(c->res_q[i]), xs,
                 r->res.status != LH_OK ? "" : " (give a longer duration_s)");
      }
      return -1;
    }
    f[i] = (v - p->rows[row].value[c->res_q[i]]) * c->res_w[i];
  }
  return 0;
}

static double sumsq(const double* f, long n) {
  double s = 0;
  for (long i = 0; i < n; i++) s += f[i] * f[i];
  return s;
}

/* The Jacobian in x at x (residuals f there) into c->jx, forward differences; LH_OK or a
 * failure. */
static int jacobian_x(fitCtx* c, const double* x, const double* f) {
  const lhFitProblem* p = c->p;
  const int n = p->npar;
  double h[LH_FIT_MAXPAR];
  for (int j = 0; j < n; j++) {
    const double lo = p->par[j].lo, hi = p->par[j].hi;
    const double fd = p->fd_step > 0 ? p->fd_step : 1e-6;
    double s = fd * fmax(fabs(x[j]), 1e-3 * (hi - lo));
    if (x[j] + s > hi) s = -s;
    for (int k = 0; k < n; k++) c->fx[(size_t)j * (size_t)n + (size_t)k] = x[k];
    const double xp = x[j] + s;
    c->fx[(size_t)j * (size_t)n + (size_t)j] = xp;
    h[j] = xp - x[j]; /* the step actually taken */
  }
  int st = eval_points(c, n, c->fx);
  if (st) return st;
  double* col = c->col;
  for (int j = 0; j < n; j++) {
    if (lh_fit_residuals(c, j, col, 1)) return LH_ERR_DIVERGED;
    for (long i = 0; i < c->nres; i++)
      c->jx[(size_t)j * (size_t)c->nres + (size_t)i] = (col[i] - f[i]) / h[j];
  }
  memcpy(c->jx_at, x, sizeof(double) * (size_t)n);
  c->have_jx = 1;
  c->njac++;
  return LH_OK;
}

static int fit_fcn(void* user, int mres, int n, const double* u, double* fvec, double* fjac,
                   int ldfjac, int iflag) {
  fitCtx* c = (fitCtx*)user;
  const lhFitProblem* p = c->p;
  if (iflag == 0) return 0;
  double x[LH_FIT_MAXPAR];
  to_x(p, u, x);
  const long cost = (iflag == 1 ? 1 : n) * p->nrow;
  if (c->sims + cost > c->budget) {
    c->budget_out = 1;
    return -1;
  }
  if (iflag == 1) {
    memcpy(c->fx, x, sizeof(double) * (size_t)n);
    int st = eval_points(c, 1, c->fx);
    if (!st && lh_fit_residuals(c, 0, fvec, !c->start_done)) st = LH_ERR_DIVERGED;
    if (st && (!c->start_done || st == LH_ERR_NOMEM)) {
      c->status = st;
      return -1;
    }
    if (st) /* a trial point where a run fails or a value breaks a rule: a rejected step */
      for (long i = 0; i < mres; i++) fvec[i] = 1e10;
    c->nev++;
    const double s = st ? INFINITY : sumsq(fvec, mres);
    if (!c->start_done) c->chi2_start = s;
    c->start_done = 1;
    if (s < c->best_chi2) c->best_chi2 = s;
  } else {
    int st = jacobian_x(c, x, fvec);
    if (st) {
      c->status = st;
      return -1;
    }
    for (int j = 0; j < n; j++) {
      const double dxdu = (p->par[j].hi - p->par[j].lo) * cos(u[j]) / 2;
      for (long i = 0; i < mres; i++)
        fjac[(size_t)j * (size_t)ldfjac + (size_t)i] =
            c->jx[(size_t)j * (size_t)c->nres + (size_t)i] * dxdu;
    }
  }
  if (c->on_eval && c->on_eval(c->user, c->sims, c->best_chi2)) {
    c->status = LH_ERR_STOPPED;
    if (c->err && c->errlen) snprintf(c->err, c->errlen, "fit: stopped");
    return -1;
  }
  return 0;
}

static const char* info_text(int info) {
  switch (info) {
  case 1:
    return "converged: the relative reduction of chi^2 is below ftol";
  case 2:
    return "converged: the relative step is below xtol";
  case 3:
    return "converged: both the chi^2 reduction and the step are below their tolerances";
  case 4:
    return "converged: the residuals are orthogonal to the Jacobian's columns";
  case 5:
    return "not converged: the simulation budget ran out";
  case 6:
    return "not converged: ftol is too small, chi^2 cannot decrease further";
  case 7:
    return "not converged: xtol is too small, the values cannot improve further";
  case 8:
    return "not converged: gtol is too small";
  default:
    return "not converged";
  }
}

#endif

int lh_fit(const lhModel* m, const lhFitProblem* p, lhFitFn on_eval, void* user, lhFitResult* out,
           double* fitted, char* err, size_t errlen) {
  return lh_fit_shared(m, p, NULL, on_eval, user, out, fitted, err, errlen);
}

int lh_fit_shared(const lhModel* m, const lhFitProblem* p, const lhFitShare* share, lhFitFn on_eval,
                  void* user, lhFitResult* out, double* fitted, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (share && (share->size < 1 || share->rank < 0 || share->rank >= share->size ||
                (share->size > 1 && !share->gather)))
    FIT_ERR("fit: a share of rank %d of %d processes%s", share->rank, share->size,
            share->gather ? "" : " without a gather");
  if (!out) FIT_ERR("fit: no result");
  memset(out, 0, sizeof(*out));
#ifndef LH_HAVE_CMINPACK
  (void)m;
  (void)p;
  (void)share;
  (void)on_eval;
  (void)user;
  (void)fitted;
  (void)model_value;
  FIT_ERR("fit: this lighthill was built without cminpack (Debian libcminpack-dev): install it "
          "and rebuild to fit model values");
#else
  int st = lh_fit_check(m, p, err, errlen);
  if (st) return st;
  const int n = p->npar;
  const long nrow = p->nrow;
  fitCtx c;
  memset(&c, 0, sizeof(c));
  c.m = m;
  c.p = p;
  c.share = share;
  c.err = err;
  c.errlen = errlen;
  c.on_eval = on_eval;
  c.user = user;
  c.best_chi2 = INFINITY;
  c.budget = p->max_sims > 0 ? p->max_sims : 100L * (n + 1) * nrow;
  int nsig = 0;
  for (long i = 0; i < nrow; i++)
    for (int q = 0; q < LH_FIT_NQ; q++)
      if (!isnan(p->rows[i].value[q])) {
        c.nres++;
        nsig += !isnan(p->rows[i].sigma[q]);
      }
  out->npar = n;
  out->nres = c.nres;
  out->weighted = nsig > 0;
  c.nth = 1;
#ifdef _OPENMP
  c.nth = p->threads > 0 ? p->threads : omp_get_max_threads();
#endif
  /* work space */
  c.res_row = malloc(sizeof(long) * (size_t)c.nres);
  c.res_q = malloc(sizeof(int) * (size_t)c.nres);
  c.res_w = malloc(sizeof(double) * (size_t)c.nres);
  c.order = malloc(sizeof(long) * (size_t)nrow);
  c.chunk = malloc(sizeof(fitChunk) * (size_t)nrow);
  c.work = calloc((size_t)c.nth, sizeof(lhData*));
  c.bw = calloc((size_t)c.nth, sizeof(lhBatch*));
  c.models = calloc((size_t)(n + 1), sizeof(lhModel*));
  for (int k = 0; c.models && k <= n; k++)
    if (!(c.models[k] = lh_model_copy(m))) st = LH_ERR_NOMEM;
  c.results = malloc(sizeof(lhExpResult) * (size_t)(n + 1) * (size_t)nrow);
  c.fx = malloc(sizeof(double) * (size_t)(n + 1) * (size_t)n);
  c.jx = malloc(sizeof(double) * (size_t)c.nres * (size_t)n);
  double* fvec = malloc(sizeof(double) * (size_t)c.nres);
  double* fjac = malloc(sizeof(double) * (size_t)c.nres * (size_t)n);
  double* wa4 = malloc(sizeof(double) * (size_t)c.nres);
  c.col = malloc(sizeof(double) * (size_t)c.nres);
  st = c.res_row && c.res_q && c.res_w && c.order && c.chunk && c.work && c.bw && c.models &&
               c.results && c.fx && c.jx && fvec && fjac && wa4 && c.col
           ? st
           : LH_ERR_NOMEM;
  if (shared(&c)) {
    const size_t nt = (size_t)(n + 1) * (size_t)nrow; /* at least the tasks of an evaluation */
    c.corder = malloc(sizeof(long) * (size_t)nrow);
    c.owner = malloc(sizeof(int) * nt);
    c.mine = malloc(sizeof(long) * nt);
    c.counts = malloc(sizeof(long) * (size_t)share->size);
    c.pos = malloc(sizeof(long) * (size_t)share->size);
    c.tpack = calloc(nt * LH_BATCH_WIDTH, sizeof(lhExpResult));
    c.tall = calloc(nt * LH_BATCH_WIDTH, sizeof(lhExpResult));
    c.ubuf = calloc((size_t)share->size * 2 * LH_FIT_MAXPAR, sizeof(double));
    if (!(c.corder && c.owner && c.mine && c.counts && c.pos && c.tpack && c.tall && c.ubuf))
      st = LH_ERR_NOMEM;
  }
  c.nalloc = c.work && c.bw ? c.nth : 0;
  for (int t = 0; st == LH_OK && t < c.nalloc; t++) {
    if (!(c.work[t] = lh_data_new(m))) st = LH_ERR_NOMEM;
    if (!(c.bw[t] = lh_batch_new()) || lh_batch_reserve(c.bw[t], m)) st = LH_ERR_NOMEM;
  }
  if (st == LH_OK) {
    long k = 0;
    for (long i = 0; i < nrow; i++)
      for (int q = 0; q < LH_FIT_NQ; q++)
        if (!isnan(p->rows[i].value[q])) {
          c.res_row[k] = i;
          c.res_q[k] = q;
          c.res_w[k++] = out->weighted ? 1.0 / p->rows[i].sigma[q] : 1.0;
        }
    /* rows sorted by (duration, controller), stable: chunks of one run option and controller */
    for (long i = 0; i < nrow; i++) {
      const lhRunOpts oi = lh_fit_row_opts(p, &p->rows[i]);
      long j = i;
      while (j > 0) {
        const lhFitRow* rj = &p->rows[c.order[j - 1]];
        const lhRunOpts oj = lh_fit_row_opts(p, rj);
        if (oj.duration < oi.duration ||
            (oj.duration == oi.duration && rj->gait.cpg <= p->rows[i].gait.cpg))
          break;
        c.order[j] = c.order[j - 1];
        j--;
      }
      c.order[j] = i;
    }
    for (long i = 0; i < nrow;) {
      const lhFitRow* r0 = &p->rows[c.order[i]];
      const double d0 = lh_fit_row_opts(p, r0).duration;
      int w = 1;
      while (w < LH_BATCH_WIDTH && i + w < nrow) {
        const lhFitRow* rw = &p->rows[c.order[i + w]];
        if (lh_fit_row_opts(p, rw).duration != d0 || rw->gait.cpg != r0->gait.cpg) break;
        w++;
      }
      c.chunk[c.nchunk].start = i;
      c.chunk[c.nchunk++].n = w;
      i += w;
    }
    if (c.nth > (int)(c.nchunk * (n + 1))) c.nth = (int)(c.nchunk * (n + 1));
    if (shared(&c)) {
      /* the deal's order: the chunks by decreasing cost (a run's steps; a batch of robots in
       * lockstep costs about one run), ties by index */
      const int batched = lh_batch_supported(m, &p->run);
      for (long i = 0; i < c.nchunk; i++) {
        const double ci = lh_fit_row_opts(p, &p->rows[c.order[c.chunk[i].start]]).duration *
                          (batched ? 1 : c.chunk[i].n);
        long j = i;
        while (j > 0) {
          const fitChunk* cj = &c.chunk[c.corder[j - 1]];
          const double cjc =
              lh_fit_row_opts(p, &p->rows[c.order[cj->start]]).duration * (batched ? 1 : cj->n);
          if (cjc >= ci) break;
          c.corder[j] = c.corder[j - 1];
          j--;
        }
        c.corder[j] = i;
      }
    }
  }
  if (shared(&c)) /* every process could allocate its work space */
    st = share->gather(share->user, st, NULL, NULL, NULL, 0);
  if (st == LH_OK) {
    /* the start: given, or the model's value, kept off the bounds by 1e-3 of the range (where
     * dx/du vanishes) */
    double u[LH_FIT_MAXPAR];
    for (int j = 0; j < n; j++) {
      const lhFitParam* v = &p->par[j];
      double x0 = isnan(v->x0) ? model_value(m, v->key) : v->x0;
      if (isnan(x0)) x0 = (v->lo + v->hi) / 2;
      const double marg = 1e-3 * (v->hi - v->lo);
      if (x0 < v->lo + marg) x0 = v->lo + marg;
      if (x0 > v->hi - marg) x0 = v->hi - marg;
      out->x0[j] = x0;
      double s = 2 * (x0 - v->lo) / (v->hi - v->lo) - 1;
      u[j] = asin(s < -1 ? -1 : s > 1 ? 1 : s);
    }
    if (shared(&c)) { /* rank 0's start on every process (each read the model's values) */
      double um[2 * LH_FIT_MAXPAR] = {0};
      memcpy(um, u, sizeof(double) * (size_t)n);
      memcpy(um + LH_FIT_MAXPAR, out->x0, sizeof(double) * (size_t)n);
      for (int r = 0; r < share->size; r++) c.counts[r] = 1;
      if (share->gather(share->user, LH_OK, um, c.ubuf, c.counts, sizeof(um)) == LH_OK) {
        memcpy(u, c.ubuf, sizeof(double) * (size_t)n);
        memcpy(out->x0, c.ubuf + LH_FIT_MAXPAR, sizeof(double) * (size_t)n);
      }
    }
    const double ftol = p->ftol > 0 ? p->ftol : 1e-10, xtol = p->xtol > 0 ? p->xtol : 1e-10;
    double diag[LH_FIT_MAXPAR], qtf[LH_FIT_MAXPAR], wa1[LH_FIT_MAXPAR], wa2[LH_FIT_MAXPAR],
        wa3[LH_FIT_MAXPAR];
    int ipvt[LH_FIT_MAXPAR], nfev = 0, njev = 0;
    /* a residual evaluation costs nrow runs; lmder's own count is a backstop */
    const int maxfev = (int)(c.budget / nrow + 1);
    const int info = lmder(fit_fcn, &c, (int)c.nres, n, u, fvec, fjac, (int)c.nres, ftol, xtol, 0.0,
                           maxfev, diag, 1, 100.0, 0, &nfev, &njev, ipvt, qtf, wa1, wa2, wa3, wa4);
    (void)nfev; /* (lmder's counts include a call the budget refused) */
    (void)njev;
    if (c.status) {
      st = c.status;
    } else if (info < 0 && !c.budget_out) {
      st = LH_ERR_STOPPED;
    } else if (info == 0) {
      st = LH_ERR_ARG;
      if (err && errlen) snprintf(err, errlen, "fit: lmder refused its input");
    } else {
      out->info = c.budget_out ? 5 : info;
      out->converged = out->info >= 1 && out->info <= 4;
      snprintf(out->info_text, sizeof(out->info_text), "%s", info_text(out->info));
      double x[LH_FIT_MAXPAR] = {0};
      to_x(p, u, x);
      memcpy(out->x, x, sizeof(double) * (size_t)n);
      out->chi2 = sumsq(fvec, c.nres);
      out->chi2_start = c.chi2_start;
      out->chi2_red = c.nres > n ? out->chi2 / (double)(c.nres - n) : NAN;
      for (int j = 0; j < n; j++) {
        const double lo = p->par[j].lo, hi = p->par[j].hi;
        out->at_bound[j] = x[j] - lo <= 1e-6 * (hi - lo) || hi - x[j] <= 1e-6 * (hi - lo);
      }
      /* the Jacobian in x at the optimum (the last one, when it was taken there) */
      if (!(c.have_jx && !memcmp(c.jx_at, x, sizeof(double) * (size_t)n))) {
        st = jacobian_x(&c, x, fvec);
      }
      if (st == LH_OK) st = lh_fit_statistics(&c, x, out);
      if (st == LH_OK && fitted) {
        for (long i = 0; i < nrow * LH_FIT_NQ; i++) fitted[i] = NAN;
        for (long i = 0; i < c.nres; i++) {
          const long row = c.res_row[i];
          const int q = c.res_q[i];
          fitted[row * LH_FIT_NQ + q] = p->rows[row].value[q] + fvec[i] / c.res_w[i];
        }
      }
    }
    out->sims = c.sims;
    out->evaluations = c.nev;
    out->jacobians = c.njac;
  }
  if (st == LH_ERR_NOMEM && err && errlen) snprintf(err, errlen, "fit: out of memory");
  for (int t = 0; t < c.nalloc; t++) {
    lh_batch_free(c.bw[t]);
    lh_data_free(c.work[t]);
  }
  free(c.bw);
  free(c.work);
  free(c.res_row);
  free(c.res_q);
  free(c.res_w);
  free(c.order);
  free(c.chunk);
  for (int k = 0; c.models && k <= n; k++) lh_model_free(c.models[k]);
  free(c.models);
  free(c.results);
  free(c.fx);
  free(c.jx);
  free(fvec);
  free(fjac);
  free(wa4);
  free(c.col);
  free(c.corder);
  free(c.owner);
  free(c.mine);
  free(c.counts);
  free(c.pos);
  free(c.tpack);
  free(c.tall);
  free(c.ubuf);
  return st;
#endif
}
