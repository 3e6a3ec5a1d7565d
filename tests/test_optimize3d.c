/* SPDX-License-Identifier: MIT */
/* lh_optimize on a 3-D model (docs/3d.md, Optimisation in 3-D): the depth_rate objective of an
 * evaluation is its last period's lhPeriodStat.vz bit for bit, and a run of the same gait gives
 * it again; a search of the pitch offset over [-3, 3] deg on models/eel3d.json finds the bound
 * that dives (+3 deg: pitch axes +y, a positive offset dives) for depth_rate and the one that
 * climbs for climb_rate (to 0.05 deg), within 8 and 10 evaluations; the level objective is |vz| +
 * roll_weight |roll| with the speed constraint kept; the 3-D objectives and the laws of a missing
 * axis are refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lighthill/io.h"
#include "lighthill/optimize.h"
#include "model_util.h"

typedef struct {
  lhOptEval e[64];
  int n;
} evalLog;

static int log_eval(void* user, const lhOptEval* e, const lhData* d) {
  (void)d;
  evalLog* L = (evalLog*)user;
  if (L->n < 64) L->e[L->n++] = *e;
  return 0;
}

/* The pitch offset over [-3, 3] deg, short coarse runs, 8 evaluations. */
static lhOptProblem offset_problem(const lhModel* m, int objective) {
  lhOptProblem p = lh_opt_problem_default();
  p.objective = objective;
  p.base = m->gait;
  p.nvar = 1;
  p.var[0].kind = LH_OPT_PITCH_OFFSET;
  p.var[0].lo = -3 * M_PI / 180;
  p.var[0].hi = 3 * M_PI / 180;
  p.run.duration = 3.0;
  p.run.dt = 2e-3;
  p.run.stop_distance = 0;
  p.max_evals = 8;
  p.design = 4;
  p.starts = 1;
  p.threads = 2;
  return p;
}

static void test_dive(const lhModel* m, int objective) {
  const int climb = objective == LH_OBJ_CLIMB_RATE;
  lhOptProblem p = offset_problem(m, objective);
  /* (1 Hz, 20 deg: the peak torque passes the limit near level and at the climbing bound; the
   * dive keeps the constraint, the climb and the level swim search without it) */
  p.torque_constraint = !climb;
  if (climb) p.max_evals = 10;
  static evalLog L;
  memset(&L, 0, sizeof(L));
  lhOptResult r;
  char err[LH_ERRLEN] = "";
  int st = lh_optimize(m, &p, log_eval, &L, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && r.found, "%s: status %d: %s", climb ? "climb" : "dive", st, err);
  if (st != LH_OK || !r.found) return;
  int exact = 1;
  for (int i = 0; i < L.n; i++)
    if (!isnan(L.e[i].objective)) exact &= L.e[i].objective == L.e[i].r.last.vz;
  CHECK_TRUE(exact, "every evaluation's objective is its lhPeriodStat.vz, bit for bit");
  /* the same gait run on its own gives the same depth rate */
  lhData* d = lh_data_new(m);
  lhExpResult x;
  lh_run_experiment(m, d, &r.best.gait, &p.run, NULL, NULL, &x);
  CHECK_TRUE(x.res.status == LH_OK && x.last.vz == r.best.objective,
             "the best gait run alone: vz %.17g, the optimum's objective %.17g", x.last.vz,
             r.best.objective);
  lh_data_free(d);
  const double bound = climb ? p.var[0].lo : p.var[0].hi;
  /* the dive reaches the bound exactly; COBYLA's steps shrink on the climb's flat approach to it
   * (measured -2.994 deg after 10) */
  CHECK_TRUE(climb ? fabs(r.best.x[0] - bound) < 0.05 * M_PI / 180
                   : r.best.x[0] == bound && r.best.gait.pitch_offset == bound,
             "%s: the best offset %.6g deg is the bound %.6g deg (%ld evaluations)",
             climb ? "climb" : "dive", r.best.x[0] * 180 / M_PI, bound * 180 / M_PI, r.evaluations);
  CHECK_TRUE(climb ? r.best.objective > 0.05 : r.best.objective < -0.05,
             "%s: the depth rate at the bound %.6g m/s", climb ? "climb" : "dive",
             r.best.objective);
  printf("  eel3d pitch offset [-3, 3] deg, %s: best %.6g deg, vz %.6g m/s, %ld evaluations\n",
         climb ? "climb_rate" : "depth_rate", r.best.x[0] * 180 / M_PI, r.best.objective,
         r.evaluations);
}

static void test_level(const lhModel* m) {
  lhOptProblem p = offset_problem(m, LH_OBJ_LEVEL);
  p.min_speed = 0.1;
  p.roll_weight = 2.0;
  p.max_evals = 12;
  p.torque_constraint = 0;
  static evalLog L;
  memset(&L, 0, sizeof(L));
  lhOptResult r;
  char err[LH_ERRLEN] = "";
  int st = lh_optimize(m, &p, log_eval, &L, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && r.found, "level: status %d: %s", st, err);
  if (st != LH_OK || !r.found) return;
  int exact = 1, feas = 1;
  for (int i = 0; i < L.n; i++) {
    const lhOptEval* e = &L.e[i];
    if (!isnan(e->objective))
      exact &= e->objective == fabs(e->r.last.vz) + 2.0 * fabs(e->r.last.roll);
    if (e->feasible) feas &= e->r.res.speed >= 0.1;
  }
  CHECK_TRUE(exact, "level: every objective is |vz| + 2 |roll|");
  CHECK_TRUE(feas, "level: the feasible evaluations keep the minimum speed");
  CHECK_TRUE(fabs(r.best.x[0]) < 1 * M_PI / 180 && fabs(r.best.r.last.vz) < 0.02,
             "level: the best offset %.6g deg (vz %.3g m/s) is near level",
             r.best.x[0] * 180 / M_PI, r.best.r.last.vz);
  /* a minimum speed no gait reaches: nothing feasible */
  p.min_speed = 10;
  st = lh_optimize(m, &p, NULL, NULL, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && !r.found, "level at 10 m/s: found %d", r.found);
}

static void test_refused(const lhModel* eel) {
  char err[LH_ERRLEN] = "";
  lhModel* planar = NULL;
  tm_amphibot3(&planar);
  lhOptProblem p = lh_opt_problem_default();
  p.base = planar->gait;
  const int objs[3] = {LH_OBJ_DEPTH_RATE, LH_OBJ_CLIMB_RATE, LH_OBJ_LEVEL};
  for (int k = 0; k < 3; k++) {
    p.objective = objs[k];
    p.min_speed = 0.1;
    err[0] = 0;
    CHECK_TRUE(lh_opt_check(planar, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "plane"),
               "a 3-D objective on a planar model: %s", err);
  }
  lh_model_free(planar);
  p = offset_problem(eel, LH_OBJ_LEVEL);
  p.min_speed = 0;
  CHECK_TRUE(lh_opt_check(eel, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "min_speed"),
             "level without a minimum speed: %s", err);
  p = offset_problem(eel, LH_OBJ_DEPTH_RATE);
  p.var[0].kind = LH_OPT_ROLL_OFFSET;
  CHECK_TRUE(lh_opt_check(eel, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "roll motor"),
             "a roll law on a model without roll motors: %s", err);
  p.objective = 7;
  p.var[0].kind = LH_OPT_PITCH_OFFSET;
  CHECK_TRUE(lh_opt_check(eel, &p, err, sizeof(err)) == LH_ERR_ARG, "objective 7: %s", err);
}

int main(int argc, char** argv) {
  if (!lh_optimize_available()) {
    CHECK_TRUE(0, "built without NLopt: lh_optimize cannot be tested");
    return check_summary("optimize3d");
  }
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", argc > 1 ? argv[1] : ".");
  lhModel* m = NULL;
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
  if (!m) return check_summary("optimize3d");
  test_refused(m);
  test_dive(m, LH_OBJ_DEPTH_RATE);
  test_dive(m, LH_OBJ_CLIMB_RATE);
  test_level(m);
  lh_model_free(m);
  return check_summary("optimize3d");
}
