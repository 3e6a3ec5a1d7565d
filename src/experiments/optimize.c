/* SPDX-License-Identifier: MIT */
/* Gait optimisation (docs/optimize.md): a Latin-hypercube design, then COBYLA local runs from its
 * best distinct points, with the servo's torque limit as an inequality constraint.
 *
 * The variables are scaled to [0, 1] (x = lo + u (hi - lo)), so that one initial step and one
 * tolerance serve every variable whatever its unit. Every evaluation is a run from rest
 * (lh_run_experiment); the design is shared among the workers point by point, the local runs run
 * one per worker; each is sequential and deterministic, so the set of evaluations does not depend
 * on the thread count, and neither does the best one (ties go to the smallest (start, k)). */
#include "lighthill/optimize.h"
#include "lighthill/io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef LH_HAVE_NLOPT
#include <nlopt.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

#define OPT_FAIL_SPEED 0.0  /* what a failed run counts as for COBYLA: no speed, */
#define OPT_FAIL_COT 1e3    /* or a cost of transport far above any swimming gait's, */
#define OPT_FAIL_MARGIN 1.0 /* and a constraint broken by the whole limit */
#define OPT_FAIL_RATE 10.0  /* a 3-D objective (m/s): far worse than any swimming gait's */

int lh_optimize_available(void) {
#ifdef LH_HAVE_NLOPT
  return 1;
#else
  return 0;
#endif
}

lhOptProblem lh_opt_problem_default(void) {
  lhOptProblem p;
  memset(&p, 0, sizeof(p));
  p.objective = LH_OBJ_SPEED;
  p.nvar = 3;
  const double lo[3] = {0.4, 10.0 * M_PI / 180.0, 0.25}, hi[3] = {1.2, 50.0 * M_PI / 180.0, 2.0};
  for (int k = 0; k < 3; k++) {
    p.var[k].kind = LH_OPT_FREQ + k;
    p.var[k].lo = lo[k];
    p.var[k].hi = hi[k];
  }
  p.run = lh_run_opts_default();
  p.run.stop_distance = 5.0;
  p.torque_constraint = 1;
  p.max_evals = 200;
  p.seed = 1;
  p.roll_weight = 1.0;
  return p;
}

static const char* var_name(const lhOptVar* v) {
  static const char* const names[] = {
      "freq",       "amp",         "waves",        "turn",        "",
      "pitch_amp",  "pitch_waves", "pitch_offset", "pitch_phase", "roll_amp",
      "roll_waves", "roll_offset", "roll_phase"};
  return v->kind >= 0 && v->kind <= LH_OPT_ROLL_PHASE && v->kind != LH_OPT_MODEL ? names[v->kind]
                                                                                 : v->key;
}

/* The objectives of a 3-D model (docs/3d.md, Optimisation in 3-D). */
static int obj_3d(int objective) {
  return objective == LH_OBJ_DEPTH_RATE || objective == LH_OBJ_CLIMB_RATE ||
         objective == LH_OBJ_LEVEL;
}
/* 1 when the objective is maximised (speed, climb rate), 0 when minimised. */
static int obj_max(int objective) {
  return objective == LH_OBJ_SPEED || objective == LH_OBJ_CLIMB_RATE;
}
static const char* obj_name(int objective) {
  static const char* const names[] = {"speed", "cost of transport", "depth rate", "climb rate",
                                      "level swim"};
  return names[objective];
}

/* The budget's split: design points and local runs. */
static void opt_sizes(const lhOptProblem* p, long* design, int* starts) {
  long n0 = p->design > 0 ? p->design : 10L * p->nvar;
  if (p->design <= 0 && n0 > p->max_evals / 3) n0 = p->max_evals / 3;
  if (n0 < 1) n0 = 1;
  if (n0 > p->max_evals) n0 = p->max_evals;
  int s = p->starts > 0 ? p->starts : 4;
  if (s > p->max_evals - n0) s = (int)(p->max_evals - n0);
  if (s > n0) s = (int)n0;
  *design = n0;
  *starts = s;
}

/* The lhGait field a pitch or roll variable sets. */
static double* law_field(lhGait* g, int kind) {
  double* const f[8] = {&g->pitch_amp, &g->pitch_waves, &g->pitch_offset, &g->pitch_phase,
                        &g->roll_amp,  &g->roll_waves,  &g->roll_offset,  &g->roll_phase};
  return f[kind - LH_OPT_PITCH_AMP];
}

/* Gait and model of the scaled point u. */
static void opt_point(const lhOptProblem* p, const double* u, double* x, lhGait* g) {
  *g = p->base;
  for (int k = 0; k < p->nvar; k++) {
    const lhOptVar* v = &p->var[k];
    x[k] = v->lo + u[k] * (v->hi - v->lo);
    if (u[k] >= 1) x[k] = v->hi; /* exact bounds */
    if (u[k] <= 0) x[k] = v->lo;
    switch (v->kind) {
    case LH_OPT_FREQ:
      g->freq = x[k];
      break;
    case LH_OPT_AMP:
      g->amp = x[k];
      break;
    case LH_OPT_WAVES:
      g->waves = x[k];
      break;
    case LH_OPT_TURN:
      g->turn = x[k];
      break;
    default: /* the pitch and roll laws */
      if (v->kind > LH_OPT_MODEL) *law_field(g, v->kind) = x[k];
      break;
    }
  }
}

static int opt_model(const lhModel* m, const lhOptProblem* p, const double* x, lhModel* out,
                     char* err, size_t errlen) {
  const char* keys[LH_OPT_MAXVAR];
  double vals[LH_OPT_MAXVAR];
  int n = 0;
  for (int k = 0; k < p->nvar; k++)
    if (p->var[k].kind == LH_OPT_MODEL) {
      keys[n] = p->var[k].key;
      vals[n++] = x[k];
    }
  if (!n) return LH_OK;
  return lh_model_set_values(m, n, keys, vals, out, err, errlen);
}

/* 1 when the model key names the model-file value name (group.key), indexed or not (blanks
 * around it ignored). */
static int key_is(const char* key, const char* name) {
  while (*key == ' ' || *key == '\t') key++;
  const size_t n = strlen(name);
  if (strncmp(key, name, n)) return 0;
  key += n;
  while (*key == ' ' || *key == '\t') key++;
  return *key == 0 || *key == '[';
}

static int has_model_vars(const lhOptProblem* p) {
  for (int k = 0; k < p->nvar; k++)
    if (p->var[k].kind == LH_OPT_MODEL) return 1;
  return 0;
}

int lh_opt_check(const lhModel* m, const lhOptProblem* p, char* err, size_t errlen) {
#define OPT_ERR(...)                                                                               \
  do {                                                                                             \
    if (err && errlen) snprintf(err, errlen, __VA_ARGS__);                                         \
    return LH_ERR_ARG;                                                                             \
  } while (0)
  if (!m || !m->finalized || !p) OPT_ERR("optimize: need a finalized model and a problem");
  if (p->objective < LH_OBJ_SPEED || p->objective > LH_OBJ_LEVEL)
    OPT_ERR("optimize: objective %d is not speed, cot, depth_rate, climb_rate or level",
            p->objective);
  if (obj_3d(p->objective) && !m->dim3)
    OPT_ERR("optimize: the objective %s is of a 3-D model, and the model %s runs in the plane "
            "(no pitch, roll or oblique joint, no buoyancy; force the 3-D path to measure its "
            "zero depth rate; docs/3d.md)",
            obj_name(p->objective), m->name);
  if (p->objective == LH_OBJ_LEVEL && !(isfinite(p->min_speed) && p->min_speed > 0))
    OPT_ERR("optimize: the level objective needs a minimum speed min_speed > 0 m/s (got %g): "
            "a robot that does not swim is level",
            p->min_speed);
  if (p->objective == LH_OBJ_LEVEL && !(isfinite(p->roll_weight) && p->roll_weight >= 0))
    OPT_ERR("optimize: roll_weight %g (need a finite weight >= 0, m/s per rad)", p->roll_weight);
  if (p->nvar < 1 || p->nvar > LH_OPT_MAXVAR)
    OPT_ERR("optimize: %d variables (need 1..%d)", p->nvar, LH_OPT_MAXVAR);
  if (p->max_evals < 2 || p->max_evals > LH_OPT_MAXEVAL)
    OPT_ERR("optimize: a budget of %ld evaluations (need 2..%ld)", p->max_evals, LH_OPT_MAXEVAL);
  if (p->design < 0 || p->design > p->max_evals)
    OPT_ERR("optimize: %ld design points (need 0..the budget, %ld)", p->design, p->max_evals);
  if (p->starts < 0 || p->starts > 64) OPT_ERR("optimize: %d local runs (need 0..64)", p->starts);
  if (!(p->xtol >= 0 && p->xtol < 1)) OPT_ERR("optimize: xtol %g (need 0 <= xtol < 1)", p->xtol);
  if (p->run.on_sample || p->run.on_period) OPT_ERR("optimize: the run options have callbacks");
  if (p->torque_constraint && !(m->torque_limit > 0))
    OPT_ERR("optimize: the torque constraint needs the model's motor.torque_limit > 0");
  for (int k = 0; k < p->nvar; k++) {
    const lhOptVar* v = &p->var[k];
    if (v->kind < LH_OPT_FREQ || v->kind > LH_OPT_ROLL_PHASE)
      OPT_ERR("optimize: variable %d has kind %d", k, v->kind);
    if (v->kind > LH_OPT_MODEL) { /* a pitch or roll law: the model needs motors of that axis */
      const int want = v->kind <= LH_OPT_PITCH_PHASE ? LH_LAW_PITCH : LH_LAW_ROLL;
      int n = 0;
      for (int i = 1; i <= m->nmotor; i++) n += lh_model_motor_law(m, i) == want;
      if (!n)
        OPT_ERR("optimize: variable %s: the model %s has no %s motor (a joint whose axis is "
                "largest along %s; docs/3d.md, Gaits), so the law would move nothing",
                var_name(v), m->name, want == LH_LAW_PITCH ? "pitch" : "roll",
                want == LH_LAW_PITCH ? "y" : "x");
    }
    if (v->kind == LH_OPT_MODEL && !memchr(v->key, 0, sizeof(v->key)))
      OPT_ERR("optimize: variable %d: the key is not terminated", k);
    if (v->kind == LH_OPT_MODEL &&
        (key_is(v->key, "motor.torque_limit") || key_is(v->key, "motor.saturate")))
      OPT_ERR("optimize: %s cannot be a variable: the torque limit is the constraint every "
              "evaluation is judged by (and the saturation switch decides whether it is "
              "enforced), so a search over it would relax its own constraint; set it in the "
              "model file (docs/optimize.md)",
              v->key);
    if (!isfinite(v->lo) || !isfinite(v->hi) || !(v->lo < v->hi))
      OPT_ERR("optimize: %s: bounds %g:%g (need finite lo < hi)", var_name(v), v->lo, v->hi);
    for (int j = 0; j < k; j++) {
      const lhOptVar* w = &p->var[j];
      if (w->kind == v->kind && (v->kind != LH_OPT_MODEL || !strcmp(w->key, v->key)))
        OPT_ERR("optimize: %s is a variable twice", var_name(v));
    }
  }
  /* a gait with no wave at any point (A = 0 and not a variable, no pitch or roll wave) does not
   * swim: its speed is 0 everywhere and its cost of transport undefined */
  int amp_var = 0;
  for (int k = 0; k < p->nvar; k++)
    amp_var |= p->var[k].kind == LH_OPT_AMP || p->var[k].kind == LH_OPT_PITCH_AMP ||
               p->var[k].kind == LH_OPT_ROLL_AMP;
  if (!amp_var && p->base.amp == 0 && p->base.pitch_amp == 0 && p->base.roll_amp == 0)
    OPT_ERR("optimize: the wave amplitude is 0 at every point (amp fixed at 0, no pitch or roll "
            "wave): the motors make no wave, so no gait swims and the objective (%s) is %s; "
            "search the amplitude over a range or fix it at a non-zero value",
            obj_name(p->objective),
            p->objective == LH_OBJ_COT ? "undefined everywhere" : "0 everywhere");
  /* every corner of the box: the gait passes the library's checks, the model values load */
  lhModel* mm = has_model_vars(p) ? lh_model_copy(m) : NULL;
  if (has_model_vars(p) && !mm) OPT_ERR("optimize: out of memory");
  const long corners = 1L << (p->nvar < 12 ? p->nvar : 12);
  int st = LH_OK;
  for (long c = 0; c < corners && st == LH_OK; c++) {
    double u[LH_OPT_MAXVAR], x[LH_OPT_MAXVAR];
    for (int k = 0; k < p->nvar; k++) u[k] = k < 12 ? (double)((c >> k) & 1) : 0.5;
    lhGait g;
    opt_point(p, u, x, &g);
    char why[LH_ERRLEN];
    const lhModel* mc = m;
    if (mm) {
      if ((st = opt_model(m, p, x, mm, why, sizeof(why)))) {
        if (err && errlen) snprintf(err, errlen, "optimize: at the bounds: %s", why);
        break;
      }
      mc = mm;
    }
    lhModelFault f;
    if (lh_gait_validate(&g, &f)) {
      if (err && errlen) snprintf(err, errlen, "optimize: at the bounds: %s", f.msg);
      st = LH_ERR_ARG;
    } else if (lh_run_check_opts(mc, &g, &p->run, why, sizeof(why))) {
      if (err && errlen)
        snprintf(err, errlen, "optimize: at the bounds (nu = %g Hz): %s", g.freq, why);
      st = LH_ERR_ARG;
    }
  }
  lh_model_free(mm);
  return st == LH_ERR_NOMEM ? LH_ERR_NOMEM : st ? LH_ERR_ARG : LH_OK;
#undef OPT_ERR
}

/* ---- evaluations ---------------------------------------------------------------------------- */

/* What the workers of one phase share: the callback (serialised by the lock) and the stop flag. */
typedef struct {
  const lhModel* m;
  const lhOptProblem* p;
  lhOptFn on_eval;
  void* user;
  int stop;
  long nevals;
#ifdef _OPENMP
  omp_lock_t lock;
#endif
} optShared;

typedef struct {
  optShared* S;
  lhData* d;
  lhModel* mm; /* the model with the point's values (NULL without model variables) */
  int start;
  long k;
  /* the last point run, for COBYLA's constraint call at the same point */
  double u_last[LH_OPT_MAXVAR];
  int have_last;
  double f_last, c_last, s_last; /* objective, torque and speed constraints */
#ifdef LH_HAVE_NLOPT
  nlopt_opt opt; /* the local run in progress */
#endif
} optWorker;

int lh_opt_better(const lhOptProblem* p, const lhOptEval* a, const lhOptEval* b) {
  if (a->feasible != b->feasible) return a->feasible;
  if (a->feasible) {
    if (a->objective != b->objective)
      return obj_max(p->objective) ? a->objective > b->objective : a->objective < b->objective;
  } else {
    const double ma = isnan(a->torque_margin) ? INFINITY : a->torque_margin;
    const double mb = isnan(b->torque_margin) ? INFINITY : b->torque_margin;
    if (ma != mb) return ma < mb;
  }
  return a->start != b->start ? a->start < b->start : a->k < b->k;
}

static void evaluate(optWorker* w, const double* u, lhOptEval* e) {
  const optShared* S = w->S;
  const lhOptProblem* p = S->p;
  memset(e, 0, sizeof(*e));
  e->start = w->start;
  e->k = w->k++;
  opt_point(p, u, e->x, &e->gait);
  const lhModel* m = S->m;
  int st = LH_OK;
  if (w->mm) {
    char why[LH_ERRLEN];
    st = opt_model(S->m, p, e->x, w->mm, why, sizeof(why));
    if (st) { /* a value inside the bounds that the model rules refuse */
      e->r.res.status = LH_ERR_ARG;
      e->r.res.speed = e->r.res.max_motor_torque = NAN;
      e->r.last.k = -1;
      snprintf(w->d->msg, sizeof(w->d->msg), "%s", why);
    }
    m = w->mm;
  }
  if (!st) lh_run_experiment(m, w->d, &e->gait, &p->run, NULL, NULL, &e->r);
  /* (a drifting robot's speed is its sinking or rising, not the gait's: no objective, so never
   * feasible, docs/optimize.md) */
  const int ok = e->r.res.status == LH_OK && e->r.res.periods >= 1 && isfinite(e->r.res.speed) &&
                 !(e->r.warnings & LH_WARN_DRIFT);
  e->objective = NAN;
  if (ok) switch (p->objective) {
    case LH_OBJ_SPEED:
      e->objective = e->r.res.speed;
      break;
    case LH_OBJ_COT:
      e->objective = e->r.last.cost_of_transport;
      break;
    case LH_OBJ_DEPTH_RATE: /* docs/3d.md, Optimisation in 3-D: the last period's vz */
    case LH_OBJ_CLIMB_RATE:
      e->objective = e->r.last.vz;
      break;
    default: /* LH_OBJ_LEVEL */
      e->objective = fabs(e->r.last.vz) + p->roll_weight * fabs(e->r.last.roll);
      break;
    }
  e->torque_margin = NAN;
  if (m->torque_limit > 0 && isfinite(e->r.res.max_motor_torque))
    e->torque_margin = e->r.res.max_motor_torque - m->torque_limit;
  e->feasible = isfinite(e->objective) && (!p->torque_constraint || e->torque_margin <= 0);
  if (p->objective == LH_OBJ_LEVEL) e->feasible = e->feasible && e->r.res.speed >= p->min_speed;
}

/* Report e (serialised) to the caller; 1 when the phase must stop. */
static int report(optWorker* w, const lhOptEval* e) {
  optShared* S = w->S;
  int stop;
#ifdef _OPENMP
  omp_set_lock(&S->lock);
#endif
  S->nevals++;
  if (S->on_eval && !S->stop && S->on_eval(S->user, e, w->d)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
    S->stop = 1; /* (atomic: stopped() reads it outside the lock) */
  }
  stop = S->stop;
#ifdef _OPENMP
  omp_unset_lock(&S->lock);
#endif
  return stop;
}

static int stopped(optShared* S) {
  int s;
#ifdef _OPENMP
#pragma omp atomic read
#endif
  s = S->stop;
  return s;
}

/* A phase's workers: nth of them, each with a data (and a model for model variables). */
static int workers_new(const lhModel* m, const lhOptProblem* p, lhOptFn on_eval, void* user,
                       int nth, optShared* S, optWorker** W) {
  memset(S, 0, sizeof(*S));
  S->m = m;
  S->p = p;
  S->on_eval = on_eval;
  S->user = user;
  *W = calloc((size_t)nth, sizeof(optWorker));
  if (!*W) return LH_ERR_NOMEM;
  for (int t = 0; t < nth; t++) {
    (*W)[t].S = S;
    if (!((*W)[t].d = lh_data_new(m))) return LH_ERR_NOMEM;
    if (has_model_vars(p) && !((*W)[t].mm = lh_model_copy(m))) return LH_ERR_NOMEM;
  }
#ifdef _OPENMP
  omp_init_lock(&S->lock);
#endif
  return LH_OK;
}

static void workers_free(optShared* S, optWorker* W, int nth, int inited) {
  for (int t = 0; W && t < nth; t++) {
    lh_data_free(W[t].d);
    lh_model_free(W[t].mm);
  }
  free(W);
#ifdef _OPENMP
  if (inited) omp_destroy_lock(&S->lock);
#else
  (void)S;
  (void)inited;
#endif
}

/* The worker of the calling thread. */
static optWorker* this_worker(optWorker* W) {
#ifdef _OPENMP
  return &W[omp_get_thread_num()];
#else
  return &W[0];
#endif
}

static int phase_threads(const lhOptProblem* p, long items) {
  int nth = 1;
#ifdef _OPENMP
  nth = p->threads > 0 ? p->threads : omp_get_max_threads();
#else
  (void)p;
#endif
  if (nth > items) nth = items > 0 ? (int)items : 1;
  return nth;
}

static int phase_error(int st, char* err, size_t errlen) {
  if (err && errlen)
    snprintf(err, errlen, "optimize: %s",
             st == LH_ERR_NOMEM ? "out of memory" : "stopped by the caller");
  return st;
}

/* ---- the design: a Latin hypercube ------------------------------------------------------------
 */

static unsigned long long splitmix64(unsigned long long* s) {
  unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
static double uniform01(unsigned long long* s) { /* [0, 1), 53 bits */
  return (double)(splitmix64(s) >> 11) * 0x1.0p-53;
}
static long uniform_below(unsigned long long* s, long n) { /* [0, n): n << 2^53 */
  return (long)(uniform01(s) * (double)n);
}

/* n points in [0,1]^d: each variable's range cut into n equal cells, one point per cell, the
 * cells of each variable permuted at random, the point uniform inside its cell. */
static void latin_hypercube(long n, int d, unsigned long long seed, double* u, long* perm) {
  unsigned long long s = seed;
  for (int k = 0; k < d; k++) {
    for (long i = 0; i < n; i++) perm[i] = i;
    for (long i = n - 1; i > 0; i--) { /* Fisher-Yates */
      const long j = uniform_below(&s, i + 1);
      const long t = perm[i];
      perm[i] = perm[j];
      perm[j] = t;
    }
    for (long i = 0; i < n; i++) u[i * d + k] = ((double)perm[i] + uniform01(&s)) / (double)n;
  }
}

/* The design's points, u[i * nvar + k] (malloc'd, NULL when out of memory). */
static double* design_points(const lhOptProblem* p, long n0) {
  double* u = malloc(sizeof(double) * (size_t)(n0 * p->nvar));
  long* perm = malloc(sizeof(long) * (size_t)n0);
  if (u && perm) latin_hypercube(n0, p->nvar, p->seed, u, perm);
  free(perm);
  if (!perm) {
    free(u);
    return NULL;
  }
  return u;
}

void lh_opt_plan(const lhOptProblem* p, long* design, int* starts) {
  opt_sizes(p, design, starts);
}

int lh_opt_run_design(const lhModel* m, const lhOptProblem* p, long first, long stride,
                      lhOptEval* design, lhOptFn on_eval, void* user, char* err, size_t errlen) {
  int st = lh_opt_check(m, p, err, errlen);
  if (st) return st;
  long n0;
  int ns;
  opt_sizes(p, &n0, &ns);
  if (first < 0 || stride < 1 || !design) {
    if (err && errlen) snprintf(err, errlen, "optimize: bad design share");
    return LH_ERR_ARG;
  }
  const long mine = first < n0 ? (n0 - first + stride - 1) / stride : 0;
  const int nth = phase_threads(p, mine);
  optShared S;
  optWorker* W = NULL;
  double* u = design_points(p, n0);
  st = u ? workers_new(m, p, on_eval, user, nth, &S, &W) : LH_ERR_NOMEM;
  const int inited = st == LH_OK;
  if (st == LH_OK) {
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
#endif
    for (long j = 0; j < mine; j++) {
      if (stopped(&S)) continue;
      optWorker* w = this_worker(W);
      const long i = first + j * stride;
      w->start = 0;
      w->k = i;
      evaluate(w, u + i * p->nvar, &design[i]);
      report(w, &design[i]); /* (a stop it asks for is S.stop, seen by stopped()) */
    }
    if (S.stop) st = LH_ERR_STOPPED;
  }
  workers_free(&S, W, nth, inited);
  free(u);
  return st ? phase_error(st, err, errlen) : LH_OK;
}

int lh_opt_pick_starts(const lhOptProblem* p, const lhOptEval* design, double* u0, int* nstarts) {
  long n0;
  int ns;
  opt_sizes(p, &n0, &ns);
  *nstarts = 0;
  const int d = p->nvar;
  double* u = design_points(p, n0);
  long* order = malloc(sizeof(long) * (size_t)n0);
  if (!u || !order) {
    free(u);
    free(order);
    return LH_ERR_NOMEM;
  }
  /* the best design points in the order of lh_opt_better, each at least a tenth of the range
   * away (in some variable) from the starts already taken; then the next best */
  for (long i = 0; i < n0; i++) { /* insertion sort: the design is small */
    long j = i;
    while (j > 0 && lh_opt_better(p, &design[i], &design[order[j - 1]])) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = i;
  }
  long pick[64];
  int np = 0;
  for (long a = 0; a < n0 && np < ns; a++) {
    int far = 1;
    for (int b = 0; b < np && far; b++) {
      double dist = 0;
      for (int k = 0; k < d; k++) {
        const double du = fabs(u[order[a] * d + k] - u[pick[b] * d + k]);
        if (du > dist) dist = du;
      }
      far = dist >= 0.1;
    }
    if (far) pick[np++] = order[a];
  }
  for (long a = 0; a < n0 && np < ns; a++) {
    int taken = 0;
    for (int b = 0; b < np; b++) taken |= pick[b] == order[a];
    if (!taken) pick[np++] = order[a];
  }
  for (int s = 0; s < np; s++)
    for (int k = 0; k < d; k++) u0[s * LH_OPT_MAXVAR + k] = u[pick[s] * d + k];
  *nstarts = np;
  free(u);
  free(order);
  return LH_OK;
}

/* ---- the local runs: COBYLA -------------------------------------------------------------------
 */

#ifdef LH_HAVE_NLOPT
static void local_eval(optWorker* w, const double* u) {
  int same = w->have_last;
  for (int k = 0; same && k < w->S->p->nvar; k++) same = u[k] == w->u_last[k];
  if (same) return;
  const lhOptProblem* p = w->S->p;
  lhOptEval e;
  evaluate(w, u, &e);
  if (report(w, &e)) nlopt_force_stop(w->opt);
  memcpy(w->u_last, u, sizeof(double) * (size_t)p->nvar);
  w->have_last = 1;
  if (isfinite(e.objective))
    w->f_last = obj_max(p->objective) ? -e.objective : e.objective;
  else
    w->f_last = p->objective == LH_OBJ_SPEED ? -OPT_FAIL_SPEED
                : p->objective == LH_OBJ_COT ? OPT_FAIL_COT
                                             : OPT_FAIL_RATE;
  /* LH_OBJ_LEVEL: the speed constraint relative to the minimum, 1 - speed / min_speed <= 0 */
  w->s_last =
      isfinite(e.objective) ? 1 - e.r.res.speed / fmax(p->min_speed, 1e-300) : OPT_FAIL_MARGIN;
  /* the constraint, relative to the limit: peak torque / limit - 1 <= 0 */
  w->c_last = isfinite(e.torque_margin) && isfinite(e.objective)
                  ? e.torque_margin / w->S->m->torque_limit
                  : OPT_FAIL_MARGIN;
}

static double local_objective(unsigned n, const double* u, double* grad, void* data) {
  (void)n;
  (void)grad; /* derivative-free */
  optWorker* w = (optWorker*)data;
  local_eval(w, u);
  return w->f_last;
}

static double local_constraint(unsigned n, const double* u, double* grad, void* data) {
  (void)n;
  (void)grad;
  optWorker* w = (optWorker*)data;
  local_eval(w, u); /* COBYLA asks at the point it just evaluated: no new run */
  return w->c_last;
}

static double local_speed_constraint(unsigned n, const double* u, double* grad, void* data) {
  (void)n;
  (void)grad;
  optWorker* w = (optWorker*)data;
  local_eval(w, u);
  return w->s_last;
}

static int local_run(optWorker* w, const double* u0, long budget, double xtol) {
  const lhOptProblem* p = w->S->p;
  const unsigned n = (unsigned)p->nvar;
  nlopt_opt o = nlopt_create(NLOPT_LN_COBYLA, n);
  if (!o) return NLOPT_OUT_OF_MEMORY;
  double lb[LH_OPT_MAXVAR], ub[LH_OPT_MAXVAR], dx[LH_OPT_MAXVAR], u[LH_OPT_MAXVAR],
      xa[LH_OPT_MAXVAR];
  for (unsigned k = 0; k < n; k++) {
    lb[k] = 0;
    ub[k] = 1;
    u[k] = u0[k];
    dx[k] = 0.1; /* a first step of a tenth of the range */
    xa[k] = xtol;
  }
  nlopt_set_lower_bounds(o, lb);
  nlopt_set_upper_bounds(o, ub);
  nlopt_set_min_objective(o, local_objective, w);
  if (p->torque_constraint) nlopt_add_inequality_constraint(o, local_constraint, w, 0.0);
  if (p->objective == LH_OBJ_LEVEL)
    nlopt_add_inequality_constraint(o, local_speed_constraint, w, 0.0);
  nlopt_set_initial_step(o, dx);
  nlopt_set_xtol_abs(o, xa);
  nlopt_set_maxeval(o, (int)budget);
  double f = 0;
  w->have_last = 0;
  w->opt = o;
  const nlopt_result r = nlopt_optimize(o, u, &f);
  w->opt = NULL;
  nlopt_destroy(o);
  return (int)r;
}
#endif

int lh_opt_run_local(const lhModel* m, const lhOptProblem* p, const double* u0, int nstarts,
                     int first, int stride, lhOptFn on_eval, void* user, int* nlopt_status,
                     char* err, size_t errlen) {
#ifndef LH_HAVE_NLOPT
  (void)m;
  (void)p;
  (void)u0;
  (void)nstarts;
  (void)first;
  (void)stride;
  (void)on_eval;
  (void)user;
  (void)nlopt_status;
  if (err && errlen)
    snprintf(err, errlen, "optimize: this lighthill was built without NLopt (libnlopt-dev)");
  return LH_ERR_ARG;
#else
  int st = lh_opt_check(m, p, err, errlen);
  if (st) return st;
  if (nstarts < 0 || nstarts > 64 || (nstarts > 0 && !u0) || first < 0 || stride < 1) {
    if (err && errlen) snprintf(err, errlen, "optimize: bad local-run share");
    return LH_ERR_ARG;
  }
  long n0;
  int ns;
  opt_sizes(p, &n0, &ns);
  const long left = p->max_evals - n0;
  const double xtol = p->xtol > 0 ? p->xtol : 1e-4;
  const int mine = first < nstarts ? (nstarts - first + stride - 1) / stride : 0;
  const int nth = phase_threads(p, mine);
  optShared S;
  optWorker* W = NULL;
  st = workers_new(m, p, on_eval, user, nth, &S, &W);
  const int inited = st == LH_OK;
  if (st == LH_OK && mine > 0) {
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
#endif
    for (int j = 0; j < mine; j++) {
      if (stopped(&S)) continue;
      optWorker* w = this_worker(W);
      const int s = first + j * stride;
      w->start = s + 1;
      w->k = 0;
      const long budget = left / nstarts + (s < left % nstarts ? 1 : 0);
      const int r = local_run(w, u0 + (size_t)s * LH_OPT_MAXVAR, budget, xtol);
      if (nlopt_status) nlopt_status[s] = r;
    }
    if (S.stop) st = LH_ERR_STOPPED;
  }
  workers_free(&S, W, nth, inited);
  return st ? phase_error(st, err, errlen) : LH_OK;
#endif
}

/* ---- the whole optimisation ---------------------------------------------------------------------
 */

/* lh_optimize's callback around the caller's: keeps the best and counts */
typedef struct {
  const lhOptProblem* p;
  lhOptFn on_eval;
  void* user;
  lhOptResult* out;
  int have_best;
} optTrack;

static int track_eval(void* user, const lhOptEval* e, const lhData* d) {
  optTrack* t = (optTrack*)user;
  t->out->evaluations++;
  if (e->start == 0) t->out->design++;
  if (!t->have_best || lh_opt_better(t->p, e, &t->out->best)) {
    t->out->best = *e;
    t->have_best = 1;
  }
  return t->on_eval ? t->on_eval(t->user, e, d) : 0;
}

int lh_optimize(const lhModel* m, const lhOptProblem* p, lhOptFn on_eval, void* user,
                lhOptResult* out, char* err, size_t errlen) {
  if (!out) {
    if (err && errlen) snprintf(err, errlen, "optimize: no result to fill");
    return LH_ERR_ARG;
  }
  memset(out, 0, sizeof(*out));
  if (!lh_optimize_available()) {
    if (err && errlen)
      snprintf(err, errlen, "optimize: this lighthill was built without NLopt (libnlopt-dev)");
    return LH_ERR_ARG;
  }
  int st = lh_opt_check(m, p, err, errlen);
  if (st) return st;
  long n0;
  int ns;
  opt_sizes(p, &n0, &ns);
  lhOptEval* design = calloc((size_t)n0, sizeof(lhOptEval));
  double* u0 = malloc(sizeof(double) * LH_OPT_MAXVAR * 64);
  if (!design || !u0) {
    free(design);
    free(u0);
    return phase_error(LH_ERR_NOMEM, err, errlen);
  }
  optTrack t = {p, on_eval, user, out, 0};
  st = lh_opt_run_design(m, p, 0, 1, design, track_eval, &t, err, errlen);
  int np = 0;
  if (st == LH_OK && ns > 0) st = lh_opt_pick_starts(p, design, u0, &np);
  if (st == LH_OK && np > 0)
    st = lh_opt_run_local(m, p, u0, np, 0, 1, track_eval, &t, out->nlopt_status, err, errlen);
  if (st == LH_ERR_NOMEM) phase_error(st, err, errlen);
  out->starts = np;
  out->found = t.have_best && out->best.feasible;
  free(design);
  free(u0);
  return st;
}
