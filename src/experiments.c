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
  w.last.k = -1;
  w.last.t_end = w.last.speed = w.last.speed_head = w.last.max_motor_torque = NAN;
  w.last.dir[0] = w.last.dir[1] = NAN;
  lhRunOpts ro = *o;
  ro.on_sample = o->on_sample ? exp_sample : NULL;
  ro.on_period = exp_period;
  ro.user = &w;
  int st = lh_run(m, d, g, &ro, &r->res);
  r->last = w.last;
  r->torque_limited = m->torque_limit > 0 && r->res.max_motor_torque > m->torque_limit;
  return st;
}
