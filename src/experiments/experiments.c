/* SPDX-License-Identifier: MIT */
/* Experiments of section 5: the midline of the robot, and lh_run with per-period statistics
 * (earth-frame speed, docs/conventions.md, Cruising speed; the head-frame mean of the paper's
 * formula, peak torque). */
#include "lighthill/experiments.h"
#include "internal.h"
#include "dynamics/trig.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

int lh_midline_size(const lhModel* m) {
  return m ? m->nbody + 1 : 0;
}

/* lh_midline's arc lengths alone (the same sums): the straight body's, from the model. */
static int midline_arc(const lhModel* m, double* arc) {
  int np = 0, last = -1;
  double s = 0;
  for (int j = 0; j <= m->njnt; j++) {
    if (j > 0) s += m->jnt_offset[j];
    if (!m->body_segment[j]) continue;
    arc[np++] = s;
    last = j;
  }
  if (last >= 0) {
    double sl = 0;
    for (int j = 1; j <= last; j++) sl += m->jnt_offset[j];
    arc[np++] = sl + m->body_length[last];
  }
  return np;
}

int lh_midline(const lhModel* m, const lhData* d, double* x, double* y, double* arc) {
  if (m->dim3) return lh_midline3d(m, d, x, y, NULL, arc);          /* its horizontal projection */
  double(*pose)[3] = d->work->ml_pose, (*rot)[2] = d->work->ml_rot; /* d's scratch */
  lh_poses(m, d->q, NULL, pose, rot);
  int np = 0, last = -1;
  double s = 0; /* distance of O_j from the nose along the straight body */
  for (int j = 0; j <= m->njnt; j++) {
    if (j > 0) s += m->jnt_offset[j];
    if (!m->body_segment[j]) continue;
    x[np] = pose[j][0];
    y[np] = pose[j][1];
    if (arc) arc[np] = s;
    np++;
    last = j;
  }
  if (last >= 0) { /* the tail tip: O_n + l_n s_n of the last segment */
    const double l = m->body_length[last], a = pose[last][2];
    double sa, ca;
    lh_sincos(a, &sa, &ca);
    x[np] = pose[last][0] + l * ca;
    y[np] = pose[last][1] + l * sa;
    if (arc) {
      double sl = 0;
      for (int j = 1; j <= last; j++) sl += m->jnt_offset[j];
      arc[np] = sl + l;
    }
    np++;
  }
  return np;
}

/* Forward the caller's callbacks and keep the last period. */
typedef struct {
  const lhRunOpts* user_opts;
  lhPeriodFn on_period;
  void* user;
  lhPeriodStat last;
} expWrap;

static int exp_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  const lhRunOpts* uo = ((expWrap*)user)->user_opts;
  return uo->on_sample(uo->user, m, d, o);
}

static void exp_period(void* user, const lhPeriodStat* s) {
  expWrap* w = (expWrap*)user;
  w->last = *s;
  if (w->on_period) w->on_period(w->user, s);
}

int lh_run_experiment(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o,
                      lhPeriodFn on_period, void* user, lhExpResult* r) {
  if (!m || !d || !o || !r) return LH_ERR_ARG;
  memset(r, 0, sizeof(*r));
  expWrap w = {o, on_period, user, {0}};
  lh_period_stat_none(&w.last);
  lhRunOpts ro = *o;
  ro.on_sample = o->on_sample ? exp_sample : NULL;
  ro.on_period = exp_period;
  ro.user = &w;
  int st = lh_run(m, d, g, &ro, &r->res);
  r->last = w.last;
  lh_exp_finish(m, g, r);
  return st;
}

const char* lh_warning_name(int bit) {
  switch (bit) {
  case LH_WARN_DRIFT:
    return "drift";
  case LH_WARN_NO_MOTION:
    return "no_motion";
  case LH_WARN_SPINNING:
    return "spinning";
  case LH_WARN_STARTUP:
    return "startup";
  case LH_WARN_NO_POWER:
    return "no_power";
  default:
    return NULL;
  }
}

void lh_exp_finish(const lhModel* m, const lhGait* g, lhExpResult* r) {
  r->torque_limited = m->torque_limit > 0 && r->res.max_motor_torque > m->torque_limit;
  r->warnings = 0;
  r->weight_power = 0;
  const lhPeriodStat* s = &r->last;
  if (r->res.status != LH_OK || r->res.periods < 1 || s->k < 0) return; /* failed or short */
  double W = 0; /* the net weight, N, down (docs/3d.md, Gravity and buoyancy) */
  if (m->dim3)
    for (int j = 0; j < m->nbody; j++) W += m->grav_f[j];
  if (W != 0 && isfinite(s->vz)) r->weight_power = -W * s->vz;
  const double P = s->power_motor_positive;
  if (r->weight_power > 0 && !(r->weight_power <= P)) {
    /* the speed is the weight's: no cost per metre and no efficiency of the gait (a sinker at
     * a tiny amplitude would report an efficiency of hundreds) */
    r->warnings |= LH_WARN_DRIFT;
    r->last.cost_of_transport = r->last.energy_per_m = r->last.efficiency = NAN;
  }
  if (!(s->speed > 0)) r->warnings |= LH_WARN_NO_MOTION;
  if (g && g->turn != 0 && isfinite(r->res.radius) && r->res.radius < 0.1 * m->total_length)
    r->warnings |= LH_WARN_SPINNING;
  if (g && g->freq > 0 && (double)s->k < 2 + (g->ramp > 0 ? g->ramp * g->freq : 0))
    r->warnings |= LH_WARN_STARTUP;
  if (!lh_motor_power_defined(s)) r->warnings |= LH_WARN_NO_POWER;
}

const char* lh_sweep_status(const lhExpResult* r) {
  switch (r->res.status) {
  case LH_OK:
    if (r->res.periods < 1 || !isfinite(r->res.speed)) return "short";
    return r->warnings & LH_WARN_DRIFT ? "drift" : "ok";
  case LH_ERR_DIVERGED:
    return "diverged";
  case LH_ERR_SINGULAR:
    return "singular";
  case LH_ERR_ARG:
    return "invalid";
  default:
    return "error";
  }
}

int lh_sweep_size_check(double n, char* err, size_t errlen) {
  if (n >= 0 && n <= (double)LH_MAX_SWEEP) return LH_OK;
  if (err && errlen)
    snprintf(err, errlen, "%.0f gaits: %s (at most %ld)", n,
             n < 0 ? "a negative count" : "too many", LH_MAX_SWEEP);
  return LH_ERR_ARG;
}

int lh_sweep(const lhModel* m, const lhGait* gaits, long n, const lhRunOpts* o, int threads,
             lhExpResult* results, lhSweepFn on_done, void* user, char* err, size_t errlen) {
  if (!m || !m->finalized || !o || n < 0 || (n > 0 && !gaits) || o->on_sample || o->on_period) {
    if (err && errlen)
      snprintf(err, errlen,
               "sweep: need a finalized model, options without callbacks, and "
               "n >= 0 gaits");
    return LH_ERR_ARG;
  }
  if (lh_sweep_size_check((double)n, err, errlen)) return LH_ERR_ARG;
  /* the gaits go in chunks of LH_BATCH_WIDTH, run in lockstep by lh_run_batch when the model
   * and options allow it (bitwise the scalar runs), else one by one */
  const int batched = lh_batch_supported(m, o);
  const long nchunk = (n + LH_BATCH_WIDTH - 1) / LH_BATCH_WIDTH;
  int nth = 1;
#ifdef _OPENMP
  nth = threads > 0 ? threads : omp_get_max_threads();
#endif
  (void)threads;
  if (nth > nchunk) nth = nchunk > 0 ? (int)nchunk : 1;
  lhData** work = calloc((size_t)nth, sizeof(lhData*));
  lhBatch** bw = calloc((size_t)nth, sizeof(lhBatch*));
  int st = work && bw ? LH_OK : LH_ERR_NOMEM;
  for (int t = 0; st == LH_OK && t < nth; t++) {
    if (!(work[t] = lh_data_new(m))) st = LH_ERR_NOMEM;
    if (batched && (!(bw[t] = lh_batch_new()) || lh_batch_reserve(bw[t], m))) st = LH_ERR_NOMEM;
  }
  int stop = 0;
#ifdef _OPENMP
  omp_lock_t lock; /* serialises on_done (a lock, not a named critical: no global symbol) */
  omp_init_lock(&lock);
#endif
  if (st == LH_OK) {
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
#endif
    for (long c = 0; c < nchunk; c++) {
      int halt;
#ifdef _OPENMP
#pragma omp atomic read
#endif
      halt = stop;
      if (halt) continue;
#ifdef _OPENMP
      const int tid = omp_get_thread_num();
#else
      const int tid = 0;
#endif
      lhData* d = work[tid];
      const long i0 = c * LH_BATCH_WIDTH;
      const int nl = (int)(n - i0 < LH_BATCH_WIDTH ? n - i0 : LH_BATCH_WIDTH);
      lhExpResult r[LH_BATCH_WIDTH];
      int same_ctrl = 1;
      for (int k = 1; k < nl; k++) same_ctrl &= gaits[i0 + k].cpg == gaits[i0].cpg;
      const int lockstep = batched && same_ctrl;
      if (lockstep) lh_run_batch(m, bw[tid], gaits + i0, nl, o, r);
      for (int k = 0; k < nl; k++) {
        if (!lockstep) lh_run_experiment(m, d, &gaits[i0 + k], o, NULL, NULL, &r[k]);
        if (results) results[i0 + k] = r[k];
        if (!on_done) continue;
        const lhData* dk = lockstep ? lh_batch_lane(bw[tid], k) : d; /* its msg, time, pose */
#ifdef _OPENMP
        omp_set_lock(&lock);
#endif
        int halted;
#ifdef _OPENMP
#pragma omp atomic read
#endif
        halted = stop;
        if (!halted && on_done(user, i0 + k, &r[k], dk)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
          stop = 1;
        }
#ifdef _OPENMP
        omp_unset_lock(&lock);
#endif
      }
    }
  }
#ifdef _OPENMP
  omp_destroy_lock(&lock);
#endif
  if (bw)
    for (int t = 0; t < nth; t++) lh_batch_free(bw[t]);
  free(bw);
  if (work)
    for (int t = 0; t < nth; t++) lh_data_free(work[t]);
  free(work);
  if (st == LH_ERR_NOMEM && err && errlen) snprintf(err, errlen, "sweep: out of memory");
  if (st == LH_OK && stop) {
    if (err && errlen) snprintf(err, errlen, "sweep: stopped by the callback");
    st = LH_ERR_STOPPED;
  }
  return st;
}

/* ---- one cycle of a run, sampled at every step (lh_lateral, lh_thrust_cycle) ---------------- */

/* A run from rest to the end of cycle K; sample() gets every step of the cycle: the steps after
 * which exactly K periods were complete before them (K T < t <= (K+1) T, boundaries as the
 * period statistics place them). */
typedef struct cycleRun {
  long K, call, done, prev_done;
  int have;          /* the statistics of cycle K are in stat */
  lhPeriodStat stat; /* of cycle K */
  void (*sample)(struct cycleRun* c, const lhModel* m, const lhData* d, const lhObs* o);
  /* what the samplers keep */
  long ns;
  double hsum[3];     /* pass 1: sum of the head positions */
  double h[3], u[2];  /* pass 2: mean head position, horizontal direction */
  double u3[3], w[3]; /* 3-D: the direction, the vertical normal (lh_lateral) */
  double *lmax, *lo, *hi, *vmax, *vlo, *vhi; /* [nbody + 1] (lh_lateral: d's scratch) */
  long cap;
  int along3; /* lh_thrust_cycle3d on a 3-D model: project on u3 */
  double *t, *thrust, *thrust_z;
} cycleRun;

static void cycle_period(void* user, const lhPeriodStat* s) {
  cycleRun* c = (cycleRun*)user;
  c->done = s->k + 1;
  if (s->k == c->K) {
    c->stat = *s;
    c->have = 1;
  }
}

static int cycle_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  cycleRun* c = (cycleRun*)user;
  const long call = c->call++;
  if (call > 0 && c->prev_done == c->K) c->sample(c, m, d, o);
  c->prev_done = c->done;
  return c->done >= c->K + 1;
}

int lh_cycle_check(const lhModel* m, const lhGait* g, double dt, long cycle, char* err,
                   size_t errlen) {
  if (!m || !g) return LH_ERR_ARG;
  char buf[LH_ERRLEN];
  int st = lh_run_check(m, g, dt, buf, sizeof(buf));
  if (!st && (cycle < 0 || cycle > LH_MAX_CYCLE)) {
    snprintf(buf, sizeof(buf), "cycle: %ld is out of range 0..%ld", cycle, LH_MAX_CYCLE);
    st = LH_ERR_ARG;
  }
  if (!st) {
    const double T = 1.0 / g->freq, steps = ((double)cycle + 1) * T / dt + 2;
    if (T / dt > LH_MAX_CYCLE_STEPS) {
      snprintf(buf, sizeof(buf),
               "dt: %g s gives %.0f steps a cycle of T = %g s (at most %.0f, every one a sample): "
               "use dt >= %g s",
               dt, T / dt, T, LH_MAX_CYCLE_STEPS, T / LH_MAX_CYCLE_STEPS);
      st = LH_ERR_ARG;
    } else if (steps > LH_MAX_STEPS) {
      snprintf(buf, sizeof(buf),
               "cycle: the run to the end of cycle %ld takes %g steps of dt = %g s (at most %.0f)",
               cycle, steps, dt, LH_MAX_STEPS);
      st = LH_ERR_ARG;
    }
  }
  if (st && err && errlen) snprintf(err, errlen, "%s", buf);
  return st ? LH_ERR_ARG : LH_OK;
}

static int cycle_run(const lhModel* m, lhData* d, const lhGait* g, double dt, long K, cycleRun* c) {
  if (!m || !d || !g || K < 0 || !(dt > 0)) return LH_ERR_ARG;
  if (lh_cycle_check(m, g, dt, K, d->msg, sizeof(d->msg))) return LH_ERR_ARG;
  c->K = K;
  c->call = c->done = c->prev_done = 0;
  c->have = 0;
  c->ns = 0;
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = (double)(K + 1) / g->freq + 2 * dt; /* the end of the cycle, a step to spare */
  ro.dt = dt;
  ro.on_sample = cycle_sample;
  ro.on_period = cycle_period;
  ro.user = c;
  ro.every = 1;
  lhResult res;
  int st = lh_run(m, d, g, &ro, &res);
  if (st) return st;
  if (!c->have || c->ns < 1 || !isfinite(c->stat.dir[0]) || !isfinite(c->stat.dir3[0])) {
    snprintf(d->msg, sizeof(d->msg),
             "cycle %ld was not completed or the head did not move (horizontally)", K);
    return LH_ERR_ARG;
  }
  return LH_OK;
}

static void sample_head(cycleRun* c, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)o;
  c->hsum[0] += d->q[0]; /* the midline's first vertex, O_0 */
  c->hsum[1] += d->q[1];
  if (m->dim3) c->hsum[2] += d->q[2];
  c->ns++;
}

static void sample_lateral(cycleRun* c, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)o;
  double *x = d->work->lx, *y = d->work->ly, *z = d->work->lz; /* d's scratch */
  const int np = m->dim3 ? lh_midline3d(m, d, x, y, z, NULL) : lh_midline(m, d, x, y, NULL);
  const double nx = -c->u[1], ny = c->u[0];
  for (int p = 0; p < np; p++) {
    double yl = (x[p] - c->h[0]) * nx + (y[p] - c->h[1]) * ny;
    if (fabs(yl) > c->lmax[p]) c->lmax[p] = fabs(yl);
    if (yl < c->lo[p]) c->lo[p] = yl;
    if (yl > c->hi[p]) c->hi[p] = yl;
    if (!m->dim3) continue;
    const double v =
        (x[p] - c->h[0]) * c->w[0] + (y[p] - c->h[1]) * c->w[1] + (z[p] - c->h[2]) * c->w[2];
    if (fabs(v) > c->vmax[p]) c->vmax[p] = fabs(v);
    if (v < c->vlo[p]) c->vlo[p] = v;
    if (v > c->vhi[p]) c->vhi[p] = v;
  }
  c->ns++;
}

static void sample_thrust(cycleRun* c, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)m;
  if (c->ns < c->cap) {
    c->t[c->ns] = d->time;
    for (int k = 0; k < 4; k++)
      c->thrust[4 * c->ns + k] = o->thrust[k][0] * c->u[0] + o->thrust[k][1] * c->u[1];
    if (c->along3) /* lh_thrust_cycle3d on a 3-D model: along u3 */
      for (int k = 0; k < 4; k++)
        c->thrust[4 * c->ns + k] =
            o->thrust[k][0] * c->u3[0] + o->thrust[k][1] * c->u3[1] + o->thrust_z[k] * c->u3[2];
    if (c->thrust_z) /* the vertical components (0 in the plane) */
      for (int k = 0; k < 4; k++) c->thrust_z[4 * c->ns + k] = o->thrust_z[k];
  }
  c->ns++;
}

/* Pass 1: the direction u of cycle K (horizontal, and u3 in 3-D) and the mean head position over
 * its steps. */
static int cycle_direction(const lhModel* m, lhData* d, const lhGait* g, double dt, long K,
                           cycleRun* c) {
  memset(c, 0, sizeof(*c));
  c->sample = sample_head;
  int st = cycle_run(m, d, g, dt, K, c);
  if (st) return st;
  c->u[0] = c->stat.dir[0];
  c->u[1] = c->stat.dir[1];
  c->h[0] = c->hsum[0] / (double)c->ns;
  c->h[1] = c->hsum[1] / (double)c->ns;
  c->h[2] = c->hsum[2] / (double)c->ns;
  for (int k = 0; k < 3; k++) c->u3[k] = c->stat.dir3[k];
  /* w = u3 x n, n = (-u_y, u_x, 0): the unit normal of u3 in the vertical plane through it, up */
  const double* u3 = c->u3;
  double w[3] = {-u3[2] * c->u[0], -u3[2] * c->u[1], u3[0] * c->u[0] + u3[1] * c->u[1]};
  const double wn = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  for (int k = 0; k < 3; k++) c->w[k] = w[k] / wn;
  return LH_OK;
}

int lh_lateral(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle,
               lhLateral* out) {
  if (!out || !m || !d) return LH_ERR_ARG;
  if (!out->arc || !out->lat_max || !out->lat_half_range || !out->vert_max ||
      !out->vert_half_range || out->cap < lh_midline_size(m)) {
    snprintf(d->msg, sizeof(d->msg),
             "lh_lateral: out needs its arrays of cap >= %d entries (lh_midline_size)",
             lh_midline_size(m));
    return LH_ERR_ARG;
  }
  if (!lh_fits(m, d)) return lh_data_reset(m, d, g); /* its refusal, d->msg */
  cycleRun c;
  int st = cycle_direction(m, d, g, dt, cycle, &c);
  if (st) return st;
  const long ns1 = c.ns;
  lhWork* wk = d->work;
  c.lmax = wk->lmax, c.lo = wk->llo, c.hi = wk->lhi, c.vmax = wk->vmax, c.vlo = wk->vlo;
  c.vhi = wk->vhi;
  for (int p = 0; p < lh_midline_size(m); p++) {
    c.lmax[p] = c.vmax[p] = 0;
    c.lo[p] = c.vlo[p] = INFINITY;
    c.hi[p] = c.vhi[p] = -INFINITY;
  }
  c.sample = sample_lateral;
  if ((st = cycle_run(m, d, g, dt, cycle, &c))) return st;
  if (c.ns != ns1) { /* the same run twice: cannot differ */
    snprintf(d->msg, sizeof(d->msg), "lateral: the two passes over cycle %ld differ", cycle);
    return LH_ERR_ARG;
  }
  { /* every value 0, the caller's arrays kept */
    lhLateral keep = *out;
    memset(out, 0, sizeof(*out));
    out->cap = keep.cap;
    out->arc = keep.arc, out->lat_max = keep.lat_max, out->lat_half_range = keep.lat_half_range;
    out->vert_max = keep.vert_max, out->vert_half_range = keep.vert_half_range;
    const size_t nb = sizeof(double) * (size_t)keep.cap;
    memset(out->arc, 0, nb), memset(out->lat_max, 0, nb), memset(out->lat_half_range, 0, nb);
    memset(out->vert_max, 0, nb), memset(out->vert_half_range, 0, nb);
  }
  out->np = midline_arc(m, out->arc); /* the straight robot at rest */
  out->cycle = cycle;
  out->samples = c.ns;
  out->dir[0] = c.u[0];
  out->dir[1] = c.u[1];
  out->head_mean[0] = c.h[0];
  out->head_mean[1] = c.h[1];
  for (int k = 0; k < 3; k++) out->dir3[k] = c.u3[k];
  out->head_mean_z = c.h[2];
  for (int p = 0; p < out->np; p++) {
    out->lat_max[p] = c.lmax[p];
    out->lat_half_range[p] = 0.5 * (c.hi[p] - c.lo[p]);
    if (m->dim3) {
      out->vert_max[p] = c.vmax[p];
      out->vert_half_range[p] = 0.5 * (c.vhi[p] - c.vlo[p]);
    }
  }
  return LH_OK;
}

long lh_cycle_samples(const lhGait* g, double dt) {
  return (long)(1.0 / g->freq / dt) + 4;
}

/* lh_thrust_cycle and lh_thrust_cycle3d (along3: on u3 for a 3-D model) */
static int thrust_cycle(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle,
                        long cap, double* t, double* thrust, double* thrust_z, long* ns, int along3,
                        double dir[2], double dir3[3]) {
  if (!t || !thrust || !ns || cap < 1) return LH_ERR_ARG;
  cycleRun c;
  int st = cycle_direction(m, d, g, dt, cycle, &c);
  if (st) return st;
  c.sample = sample_thrust;
  c.cap = cap;
  c.t = t;
  c.thrust = thrust;
  c.thrust_z = thrust_z;
  c.along3 = along3 && m->dim3;
  if ((st = cycle_run(m, d, g, dt, cycle, &c))) return st;
  if (c.ns > cap) {
    snprintf(d->msg, sizeof(d->msg), "thrust: cycle %ld has %ld samples, more than cap = %ld",
             cycle, c.ns, cap);
    return LH_ERR_ARG;
  }
  *ns = c.ns;
  if (dir) dir[0] = c.u[0], dir[1] = c.u[1];
  if (dir3)
    for (int k = 0; k < 3; k++) dir3[k] = c.u3[k];
  return LH_OK;
}

int lh_thrust_cycle(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle, long cap,
                    double* t, double* thrust, long* ns, double dir[2]) {
  return thrust_cycle(m, d, g, dt, cycle, cap, t, thrust, NULL, ns, 0, dir, NULL);
}

int lh_thrust_cycle3d(const lhModel* m, lhData* d, const lhGait* g, double dt, long cycle, long cap,
                      double* t, double* thrust, double* thrust_z, long* ns, double dir3[3]) {
  return thrust_cycle(m, d, g, dt, cycle, cap, t, thrust, thrust_z, ns, 1, NULL, dir3);
}
