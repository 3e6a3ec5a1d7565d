/* lighthill experiments: the measurements of the paper's section 5 on top of lh_run.
 *
 * - lh_midline: the robot's midline (the polyline of Figs. 8, 12, 13) at the current state;
 * - lh_run_experiment: lh_run with a callback per completed period (lhPeriodStat, lighthill.h:
 *   the earth-frame speed of note 10 and the head-frame mean of the paper's printed formula).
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
