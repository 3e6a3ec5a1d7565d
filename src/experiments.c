/* Experiments of section 5: the midline of the robot, and lh_run with per-period statistics
 * (earth-frame speed of note 10, the head-frame mean of the paper's formula, peak torque). */
#include "lighthill/experiments.h"

#include <math.h>
#include <string.h>

int lh_midline(const lhModel* m, const lhData* d, double* x, double* y, double* arc) {
  int np = 0, last = -1;
  double s = 0; /* distance of O_j from the nose along the straight body */
  for (int j = 0; j <= m->njnt; j++) {
    if (j > 0) s += m->jnt_offset[j];
    if (!m->body_segment[j]) continue;
    x[np] = d->pose[j][0];
    y[np] = d->pose[j][1];
    if (arc) arc[np] = s;
    np++;
    last = j;
  }
  if (last >= 0) { /* the tail tip: O_n + l_n s_n of the last segment */
    const double l = m->body_length[last], a = d->pose[last][2];
    x[np] = d->pose[last][0] + l * cos(a);
    y[np] = d->pose[last][1] + l * sin(a);
    if (arc) {
      double sl = 0;
      for (int j = 1; j <= last; j++) sl += m->jnt_offset[j];
      arc[np] = sl + l;
    }
    np++;
  }
  return np;
}

typedef struct {
  const lhRunOpts* user_opts; /* the caller's options (its callback and `every`) */
  long calls;                 /* calls so far (0: the sample at t = 0) */
  long nsteps;
  double T, dt;
  int k;                    /* completed periods */
  double pk[2], pk_prev[2]; /* head at the last two period boundaries (interpolated) */
  double tprev, xprev[2];   /* previous sample */
  double vsum[2];           /* sum of V_0 dt over the current period (head frame) */
  double tmax;              /* peak motor torque in the current period */
  lhPeriodFn on_period;
  void* user;
  lhPeriodStat last;
} expCtx;

static int exp_sample(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  expCtx* c = (expCtx*)user;
  const long call = c->calls++;
  if (call == 0) {
    c->pk[0] = c->pk_prev[0] = c->xprev[0] = d->q[0];
    c->pk[1] = c->pk_prev[1] = c->xprev[1] = d->q[1];
    c->tprev = d->time;
  } else {
    const double t = d->time, T = c->T;
    c->vsum[0] += d->q[3] * c->dt;
    c->vsum[1] += d->q[4] * c->dt;
    if (o->max_motor_torque > c->tmax) c->tmax = o->max_motor_torque;
    /* the same boundary test and interpolation as lh_metrics_update (run.c) */
    double tb = (c->k + 1) * T;
    if (t >= tb - 1e-9 * T) {
      double w = (t - c->tprev) > 0 ? (tb - c->tprev) / (t - c->tprev) : 1;
      if (w > 1) w = 1;
      c->pk_prev[0] = c->pk[0];
      c->pk_prev[1] = c->pk[1];
      c->pk[0] = c->xprev[0] + w * (d->q[0] - c->xprev[0]);
      c->pk[1] = c->xprev[1] + w * (d->q[1] - c->xprev[1]);
      lhPeriodStat* s = &c->last;
      s->k = c->k;
      s->t_end = t;
      double dx = c->pk[0] - c->pk_prev[0], dy = c->pk[1] - c->pk_prev[1];
      double L = sqrt(dx * dx + dy * dy);
      s->speed = L / T;
      s->dir[0] = L > 0 ? dx / L : NAN;
      s->dir[1] = L > 0 ? dy / L : NAN;
      double vx = c->vsum[0] / T, vy = c->vsum[1] / T;
      s->speed_head = sqrt(vx * vx + vy * vy);
      s->max_motor_torque = c->tmax;
      c->vsum[0] = c->vsum[1] = 0;
      c->tmax = 0;
      c->k++;
      if (c->on_period) c->on_period(c->user, s);
    }
    c->tprev = t;
    c->xprev[0] = d->q[0];
    c->xprev[1] = d->q[1];
  }
  /* the caller's callback, at the samples lh_run would have given it */
  const lhRunOpts* uo = c->user_opts;
  if (uo->on_sample) {
    const long every = uo->every > 0 ? uo->every : 1;
    if (call == 0 || call % every == 0 || call == c->nsteps)
      return uo->on_sample(uo->user, m, d, o);
  }
  return 0;
}

int lh_run_experiment(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o,
                      lhPeriodFn on_period, void* user, lhExpResult* r) {
  if (!m || !d || !o || !r) return LH_ERR_ARG;
  memset(r, 0, sizeof(*r));
  const lhGait* gg = g ? g : &m->gait;
  expCtx c;
  memset(&c, 0, sizeof(c));
  c.user_opts = o;
  c.nsteps = (o->dt > 0 && o->duration > 0) ? (long)floor(o->duration / o->dt + 1e-9) : 0;
  c.T = gg->freq > 0 ? 1.0 / gg->freq : NAN;
  c.dt = o->dt;
  c.on_period = on_period;
  c.user = user;
  c.last.k = -1;
  c.last.t_end = c.last.speed = c.last.speed_head = c.last.max_motor_torque = NAN;
  c.last.dir[0] = c.last.dir[1] = NAN;
  lhRunOpts ro = *o;
  ro.on_sample = exp_sample;
  ro.user = &c;
  ro.every = 1;
  int st = lh_run(m, d, gg, &ro, &r->res);
  r->last = c.last;
  r->torque_limited = m->torque_limit > 0 && r->res.max_motor_torque > m->torque_limit;
  return st;
}
