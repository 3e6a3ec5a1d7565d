/* SPDX-License-Identifier: MIT */
/* Calibration (docs/fit.md): the problem and its rules: the measured quantities, the default
 * problem, lh_fit_check. The search: fit_solve.c; the uncertainties: fit_stats.c
 * (experiments/fit_ctx.h). */
#include "experiments/fit_ctx.h"
#include "lighthill/io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char* const QNAMES[LH_FIT_NQ] = {"speed_mps", "max_motor_torque_nm", "radius_m",
                                              "power_motor_w", "cost_of_transport"};

int lh_fit_available(void) {
#ifdef LH_HAVE_CMINPACK
  return 1;
#else
  return 0;
#endif
}

const char* lh_fit_quantity_name(int q) {
  return q >= 0 && q < LH_FIT_NQ ? QNAMES[q] : NULL;
}

int lh_fit_quantity_find(const char* name) {
  for (int q = 0; name && q < LH_FIT_NQ; q++)
    if (!strcmp(name, QNAMES[q])) return q;
  return -1;
}

double lh_fit_quantity(const lhExpResult* r, int q) {
  if (!r || r->res.status != LH_OK || r->res.periods < 1) return NAN;
  switch (q) {
  case LH_FIT_SPEED:
    return r->res.speed;
  case LH_FIT_TORQUE:
    return r->res.max_motor_torque;
  case LH_FIT_RADIUS:
    return r->res.radius;
  case LH_FIT_POWER:
    return r->last.power_motor;
  case LH_FIT_COT:
    return r->last.cost_of_transport;
  default:
    return NAN;
  }
}

lhFitProblem lh_fit_problem_default(void) {
  lhFitProblem p;
  memset(&p, 0, sizeof(p));
  p.run = lh_run_opts_default();
  for (int k = 0; k < LH_FIT_MAXPAR; k++) p.par[k].x0 = NAN;
  return p;
}

lhRunOpts lh_fit_row_opts(const lhFitProblem* p, const lhFitRow* r) {
  lhRunOpts o = p->run;
  if (r->duration > 0) o.duration = r->duration;
  return o;
}

int lh_fit_check(const lhModel* m, const lhFitProblem* p, char* err, size_t errlen) {
  if (!m || !m->finalized || !p) FIT_ERR("fit: need a finalized model and a problem");
  if (p->npar < 1 || p->npar > LH_FIT_MAXPAR)
    FIT_ERR("fit: %d values to fit (need 1..%d)", p->npar, LH_FIT_MAXPAR);
  if (p->nrow < 1 || p->nrow > LH_FIT_MAXROWS || !p->rows)
    FIT_ERR("fit: %ld measured rows (need 1..%ld)", p->nrow, LH_FIT_MAXROWS);
  if (p->max_sims < 0 || p->max_sims > LH_FIT_MAXSIMS)
    FIT_ERR("fit: a budget of %ld simulations (need 0..%ld)", p->max_sims, LH_FIT_MAXSIMS);
  if (!(p->ftol >= 0 && p->ftol < 1) || !(p->xtol >= 0 && p->xtol < 1))
    FIT_ERR("fit: ftol %g, xtol %g (need 0 <= tol < 1)", p->ftol, p->xtol);
  if (!(p->fd_step >= 0 && p->fd_step < 0.1))
    FIT_ERR("fit: fd_step %g (need 0 <= fd_step < 0.1)", p->fd_step);
  if (!(p->rcond >= 0 && p->rcond < 1)) FIT_ERR("fit: rcond %g (need 0 <= rcond < 1)", p->rcond);
  if (p->run.on_sample || p->run.on_period) FIT_ERR("fit: the run options have callbacks");
  const char* keys[LH_FIT_MAXPAR];
  double lo[LH_FIT_MAXPAR], hi[LH_FIT_MAXPAR];
  for (int k = 0; k < p->npar; k++) {
    const lhFitParam* v = &p->par[k];
    if (!memchr(v->key, 0, sizeof(v->key)) || !v->key[0])
      FIT_ERR("fit: value %d: the key is empty or not terminated", k);
    if (!isfinite(v->lo) || !isfinite(v->hi) || !(v->lo < v->hi))
      FIT_ERR("fit: %s: bounds %g:%g (need finite lo < hi)", v->key, v->lo, v->hi);
    if (!isnan(v->x0) && !(v->x0 >= v->lo && v->x0 <= v->hi))
      FIT_ERR("fit: %s: the start %g is outside its bounds %g:%g", v->key, v->x0, v->lo, v->hi);
    for (int j = 0; j < k; j++)
      if (!strcmp(p->par[j].key, v->key)) FIT_ERR("fit: %s is fitted twice", v->key);
    keys[k] = v->key;
    lo[k] = v->lo;
    hi[k] = v->hi;
  }
  /* the keys exist and their bounds load (both corners of the box) */
  lhModel* mm = lh_model_copy(m);
  if (!mm) FIT_ERR("fit: out of memory");
  char why[LH_ERRLEN];
  int st = lh_model_set_values(m, p->npar, keys, lo, mm, why, sizeof(why));
  if (!st) st = lh_model_set_values(m, p->npar, keys, hi, mm, why, sizeof(why));
  lh_model_free(mm);
  if (st) FIT_ERR("fit: at the bounds: %s", why);
  /* the rows */
  int nsig = 0, nmeas = 0;
  for (long i = 0; i < p->nrow; i++) {
    const lhFitRow* r = &p->rows[i];
    const lhRunOpts o = lh_fit_row_opts(p, r);
    if (!(r->duration >= 0) || !isfinite(r->duration))
      FIT_ERR("row %ld: duration %g s (need > 0, or 0 for the default)", i + 1, r->duration);
    if ((st = lh_run_limits_check(&o, why, sizeof(why)))) FIT_ERR("row %ld: %s", i + 1, why);
    if ((st = lh_run_check_opts(m, &r->gait, &o, why, sizeof(why))))
      FIT_ERR("row %ld: %s", i + 1, why);
    if (r->gait.freq * o.duration < 1)
      FIT_ERR("row %ld: a run of %g s at %g Hz completes no full period (need duration >= 1 / "
              "freq; the measured values are those of the last full period)",
              i + 1, o.duration, r->gait.freq);
    int any = 0;
    for (int q = 0; q < LH_FIT_NQ; q++) {
      const double v = r->value[q], s = r->sigma[q];
      if (isnan(v)) {
        if (!isnan(s)) FIT_ERR("row %ld: sigma_%s without %s", i + 1, QNAMES[q], QNAMES[q]);
        continue;
      }
      if (!isfinite(v)) FIT_ERR("row %ld: %s = %g is not finite", i + 1, QNAMES[q], v);
      if (!isnan(s) && !(s > 0 && isfinite(s)))
        FIT_ERR("row %ld: sigma_%s = %g (need > 0)", i + 1, QNAMES[q], s);
      if (q == LH_FIT_RADIUS && r->gait.turn == 0)
        FIT_ERR("row %ld: radius_m is measured for a straight gait (turn = 0): its radius is "
                "infinite",
                i + 1);
      any = 1;
      nmeas++;
      nsig += !isnan(s);
    }
    if (!any) FIT_ERR("row %ld: no measured value", i + 1);
  }
  if (nmeas < p->npar)
    FIT_ERR("fit: %d measurement%s for %d values: the data cannot determine more values than "
            "they have measurements (fit at most %d of them, or give more rows)",
            nmeas, nmeas == 1 ? "" : "s", p->npar, nmeas);
  if (nsig && nsig != nmeas)
    FIT_ERR("fit: %d of the %d measurements have a sigma: give every one a sigma, or none (equal "
            "weights)",
            nsig, nmeas);
  return LH_OK;
}
