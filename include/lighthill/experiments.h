/* lighthill experiments: the measurements of the paper's section 5 on top of lh_run.
 *
 * - lh_midline: the robot's midline (the polyline of Figs. 8, 12, 13) at the current state;
 * - lh_run_experiment: lh_run plus per-period statistics, among them the head-frame mean velocity
 *   of the paper's printed formula (5.3.1), next to the earth-frame metric of note 10 that
 *   lhResult.speed uses.
 *
 * Like the rest of the library: no printing, no exit, no allocation. */
#ifndef LIGHTHILL_EXPERIMENTS_H
#define LIGHTHILL_EXPERIMENTS_H

#include "lighthill/lighthill.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Most midline vertices: one per body and the tail tip. */
#define LH_MIDLINE_MAX (LH_MAXBODY + 1)

/* The midline at the current state, head to tail: the earth positions (x, y) of the frame
 * origins O_j of the segments (bodies j with m->body_segment[j], in order; O_0 is the nose), then
 * the tail tip O_n + l_n s_n. arc (may be NULL) gets each vertex's distance from the nose along
 * the straight body, m (the tail tip's is m->total_length for a chain of segments). Needs d->pose
 * as lh_observe leaves it. Arrays hold LH_MIDLINE_MAX entries. Returns the number of vertices. */
int lh_midline(const lhModel* m, const lhData* d, double* x, double* y, double* arc);

/* Statistics of one completed period [k T, (k+1) T], T = 1/nu. */
typedef struct lhPeriodStat {
  int k;                   /* period index, 0 = the first period after the start */
  double t_end;            /* time of the step that completed it, s */
  double speed;            /* note 10: |p((k+1)T) - p(kT)| / T, p the head position (earth) with
                              the boundaries interpolated as lh_run does: equals lhResult.speed
                              for the last full period, bit for bit; m/s */
  double dir[2];           /* that displacement as a unit vector (NaN if zero) */
  double speed_head;       /* the paper's printed formula: | (1/T) int V_0 dt |, V_0 the head's
                              linear velocity in the head frame (rectangle rule, one sample per
                              step, the sample at t standing for [t - dt, t]); m/s */
  double max_motor_torque; /* peak |Gamma| of the motors over the period, N m */
} lhPeriodStat;

/* Called once per completed period. */
typedef void (*lhPeriodFn)(void* user, const lhPeriodStat* s);

/* What lh_run_experiment reports. */
typedef struct lhExpResult {
  lhResult res;       /* what lh_run reports */
  lhPeriodStat last;  /* the last completed period (last.k = -1 and NaNs if none) */
  int torque_limited; /* 1 if m->torque_limit > 0 and res.max_motor_torque > m->torque_limit */
} lhExpResult;

/* lh_run(m, d, g, o, &r->res) with the per-period statistics: on_period (may be NULL) gets each
 * completed period. o->on_sample, if set, is still called as lh_run calls it. The trajectory and
 * r->res are exactly lh_run's. Returns what lh_run returns. */
int lh_run_experiment(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* o,
                      lhPeriodFn on_period, void* user, lhExpResult* r);

#ifdef __cplusplus
}
#endif
#endif /* LIGHTHILL_EXPERIMENTS_H */
