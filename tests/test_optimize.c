/* SPDX-License-Identifier: MIT */
/* lh_optimize and lh_model_set_values: the constraint is kept and active where it should be, the
 * optimum beats a fine scan of the same problem, the same problem gives the same evaluations on 1
 * and 2 threads, model values are set by their file keys, and bad problems are refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lighthill/io.h"
#include "lighthill/optimize.h"
#include "model_util.h"

/* every evaluation, to compare runs */
typedef struct {
  lhOptEval e[400];
  int n, stop_after;
} evalLog;

static int log_eval(void* user, const lhOptEval* e, const lhData* d) {
  (void)d;
  evalLog* L = (evalLog*)user;
  if (L->n < 400) L->e[L->n++] = *e;
  return L->stop_after > 0 && L->n >= L->stop_after;
}

static int cmp_eval(const void* a, const void* b) {
  const lhOptEval *x = (const lhOptEval*)a, *y = (const lhOptEval*)b;
  if (x->start != y->start) return x->start < y->start ? -1 : 1;
  return x->k < y->k ? -1 : x->k > y->k;
}

/* 1-D: the amplitude at 1 Hz, 0.5 waves, short runs (the last full period's speed and torque) */
static lhOptProblem amp_problem(const lhModel* m) {
  lhOptProblem p = lh_opt_problem_default();
  p.base = m->gait;
  p.base.freq = 1.0;
  p.base.waves = 0.5;
  p.nvar = 1;
  p.var[0].kind = LH_OPT_AMP;
  p.var[0].lo = 10 * M_PI / 180;
  p.var[0].hi = 40 * M_PI / 180;
  p.run.duration = 4.0;
  p.run.stop_distance = 0;
  p.max_evals = 30;
  p.design = 10;
  p.starts = 2;
  return p;
}

static void test_constraint(const lhModel* m) {
  if (!lh_optimize_available()) {
    CHECK_TRUE(0, "built without NLopt: lh_optimize cannot be tested");
    return;
  }
  lhOptProblem p = amp_problem(m);
  static evalLog L1, L2;
  memset(&L1, 0, sizeof(L1));
  memset(&L2, 0, sizeof(L2));
  lhOptResult r1, r2;
  char err[LH_ERRLEN];
  p.threads = 1;
  int st = lh_optimize(m, &p, log_eval, &L1, &r1, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "lh_optimize: %d %s", st, err);
  p.threads = 2;
  st = lh_optimize(m, &p, log_eval, &L2, &r2, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "lh_optimize (2 threads): %d %s", st, err);
  CHECK_TRUE(r1.found && r1.best.feasible, "a feasible gait is found");
  CHECK_TRUE(r1.evaluations <= p.max_evals && r1.evaluations == L1.n, "%ld evaluations, %d seen",
             r1.evaluations, L1.n);
  CHECK_TRUE(r1.design == 10 && r1.starts == 2, "design %ld, starts %d", r1.design, r1.starts);
  /* the constraint is kept, and active: A = 25 deg at 1 Hz needs more than 0.57 N m, so the
   * fastest allowed amplitude puts the peak torque at the limit */
  const double lim = m->torque_limit;
  CHECK_TRUE(r1.best.r.res.max_motor_torque <= lim, "peak torque %.9g <= %g",
             r1.best.r.res.max_motor_torque, lim);
  CHECK_NEAR(r1.best.r.res.max_motor_torque, lim, 0, 2e-3, "the constraint is active");
  CHECK_TRUE(r1.best.objective == r1.best.r.res.speed, "objective is the speed");
  /* every feasible evaluation keeps the limit; every infeasible one breaks it */
  for (int i = 0; i < L1.n; i++) {
    const lhOptEval* e = &L1.e[i];
    CHECK_TRUE(e->feasible == (e->r.res.max_motor_torque <= lim && isfinite(e->objective)),
               "feasible flag of evaluation (%d, %ld)", e->start, e->k);
    CHECK_TRUE(e->gait.freq == 1.0 && e->gait.waves == 0.5, "fixed gait values stay");
    CHECK_TRUE(e->gait.amp >= p.var[0].lo && e->gait.amp <= p.var[0].hi, "within the bounds");
    CHECK_TRUE(r1.best.feasible && (!e->feasible || e->objective <= r1.best.objective),
               "the best is the best feasible");
  }
  /* a scan at 0.5 deg over the same range: the optimiser does at least as well as its best
   * feasible point */
  lhData* d = tm_data_big();
  double scan_best = 0;
  for (int a = 0; a <= 60; a++) {
    lhGait g = p.base;
    g.amp = (10 + 0.5 * a) * M_PI / 180;
    lhExpResult er;
    lh_run_experiment(m, d, &g, &p.run, NULL, NULL, &er);
    if (er.res.status == LH_OK && er.res.max_motor_torque <= lim && er.res.speed > scan_best)
      scan_best = er.res.speed;
  }
  lh_data_free(d);
  CHECK_TRUE(scan_best > 0, "the scan has feasible points");
  CHECK_TRUE(r1.best.objective >= scan_best, "optimum %.9g >= best scanned %.9g", r1.best.objective,
             scan_best);
  /* the same evaluations, bit for bit, on 1 and 2 threads */
  CHECK_TRUE(L1.n == L2.n, "evaluations %d vs %d", L1.n, L2.n);
  qsort(L1.e, (size_t)L1.n, sizeof(lhOptEval), cmp_eval);
  qsort(L2.e, (size_t)L2.n, sizeof(lhOptEval), cmp_eval);
  int same = L1.n == L2.n;
  for (int i = 0; same && i < L1.n; i++)
    same = L1.e[i].start == L2.e[i].start && L1.e[i].k == L2.e[i].k &&
           !memcmp(&L1.e[i].x[0], &L2.e[i].x[0], sizeof(double)) &&
           !memcmp(&L1.e[i].r.res.speed, &L2.e[i].r.res.speed, sizeof(double));
  CHECK_TRUE(same, "1 and 2 threads give the same evaluations");
  CHECK_TRUE(!memcmp(&r1.best.x[0], &r2.best.x[0], sizeof(double)), "and the same best");

  /* without the constraint the optimum goes past the limit (the constraint did the work above) */
  p.torque_constraint = 0;
  p.threads = 0;
  lhOptResult r3;
  st = lh_optimize(m, &p, NULL, NULL, &r3, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && r3.found, "unconstrained: %d %s", st, err);
  CHECK_TRUE(r3.best.r.res.max_motor_torque > lim && r3.best.objective > r1.best.objective,
             "unconstrained optimum %.6g m/s at %.4g N m", r3.best.objective,
             r3.best.r.res.max_motor_torque);

  /* a callback that stops it */
  static evalLog L4;
  memset(&L4, 0, sizeof(L4));
  L4.stop_after = 3;
  lhOptResult r4;
  p.threads = 1;
  st = lh_optimize(m, &p, log_eval, &L4, &r4, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_STOPPED && L4.n == 3 && r4.evaluations == 3, "stopped: %d after %d", st,
             L4.n);
}

/* the pieces in any share (as a distributed driver runs them) give lh_optimize's evaluations */
static void test_pieces(const lhModel* m) {
  if (!lh_optimize_available()) return;
  lhOptProblem p = amp_problem(m);
  p.max_evals = 18;
  p.design = 6;
  p.starts = 3;
  static evalLog A, B;
  memset(&A, 0, sizeof(A));
  memset(&B, 0, sizeof(B));
  lhOptResult r;
  char err[LH_ERRLEN];
  int st = lh_optimize(m, &p, log_eval, &A, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "whole: %s", err);
  long n0;
  int ns;
  lh_opt_plan(&p, &n0, &ns);
  CHECK_TRUE(n0 == 6 && ns == 3, "plan %ld %d", n0, ns);
  lhOptEval design[6];
  for (int share = 0; share < 2; share++) /* two "ranks", the second first */
    st |= lh_opt_run_design(m, &p, 1 - share, 2, design, log_eval, &B, err, sizeof(err));
  double u0[3 * LH_OPT_MAXVAR];
  int np = 0;
  st |= lh_opt_pick_starts(&p, design, u0, &np);
  CHECK_TRUE(st == LH_OK && np == 3, "pieces: %d, %d starts", st, np);
  for (int share = 2; share >= 0; share--) /* three "ranks" */
    st |= lh_opt_run_local(m, &p, u0, np, share, 3, log_eval, &B, NULL, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && A.n == B.n, "%d vs %d evaluations", A.n, B.n);
  qsort(A.e, (size_t)A.n, sizeof(lhOptEval), cmp_eval);
  qsort(B.e, (size_t)B.n, sizeof(lhOptEval), cmp_eval);
  int same = A.n == B.n;
  for (int i = 0; same && i < A.n; i++)
    same = !memcmp(&A.e[i].x[0], &B.e[i].x[0], sizeof(double)) &&
           !memcmp(&A.e[i].r.res.speed, &B.e[i].r.res.speed, sizeof(double)) &&
           A.e[i].start == B.e[i].start && A.e[i].k == B.e[i].k;
  CHECK_TRUE(same, "shared pieces give the same evaluations");
}

/* the cost of transport: the objective is the last period's, and the best is the least */
static void test_cot(const lhModel* m) {
  if (!lh_optimize_available()) return;
  lhOptProblem p = amp_problem(m);
  p.objective = LH_OBJ_COT;
  p.max_evals = 16;
  p.design = 8;
  static evalLog L;
  memset(&L, 0, sizeof(L));
  lhOptResult r;
  char err[LH_ERRLEN];
  int st = lh_optimize(m, &p, log_eval, &L, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && r.found, "cot: %d %s", st, err);
  CHECK_TRUE(r.best.objective == r.best.r.last.cost_of_transport && r.best.objective > 0,
             "the objective is the cost of transport (%g)", r.best.objective);
  int least = 1;
  for (int i = 0; i < L.n; i++)
    if (L.e[i].feasible) least &= L.e[i].objective >= r.best.objective;
  CHECK_TRUE(least, "the best has the least cost of transport");
}

/* a model value as a variable: the tail fin's length */
static void test_model_variable(const lhModel* m) {
  if (!lh_optimize_available()) return;
  lhOptProblem p = amp_problem(m);
  p.var[0].kind = LH_OPT_MODEL;
  snprintf(p.var[0].key, sizeof(p.var[0].key), "segment.length[7]");
  p.var[0].lo = 0.1;
  p.var[0].hi = 0.3;
  p.base.amp = 20 * M_PI / 180;
  p.torque_constraint = 0;
  p.max_evals = 12;
  p.design = 6;
  p.starts = 1;
  static evalLog L;
  memset(&L, 0, sizeof(L));
  lhOptResult r;
  char err[LH_ERRLEN];
  int st = lh_optimize(m, &p, log_eval, &L, &r, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && r.found, "fin length: %d %s", st, err);
  /* each evaluation ran its own fin: rerun two of them by hand */
  lhModel* mm = lh_model_copy(m);
  lhData* d = tm_data_big();
  for (int i = 0; i < 2 && i < L.n; i++) {
    const char* key = "segment.length[7]";
    st = lh_model_set_values(m, 1, &key, &L.e[i].x[0], mm, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "set: %s", err);
    lhExpResult er;
    lh_run_experiment(mm, d, &L.e[i].gait, &p.run, NULL, NULL, &er);
    CHECK_TRUE(!memcmp(&er.res.speed, &L.e[i].r.res.speed, sizeof(double)),
               "evaluation %d reruns to the same speed (%.17g vs %.17g)", i, er.res.speed,
               L.e[i].r.res.speed);
  }
  CHECK_TRUE(L.n >= 2 && L.e[0].r.res.speed != L.e[1].r.res.speed, "the fin changes the speed");
  lh_model_free(mm);
  lh_data_free(d);
}

static void test_set_values(const lhModel* m) {
  lhModel* a = lh_model_copy(m);
  char err[LH_ERRLEN];
  const char* k1[] = {"segment.length[7]", "fluid.cd", "motor.kp"};
  const double v1[] = {0.25, 2.0, 40.0};
  int st = lh_model_set_values(m, 3, k1, v1, a, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "set: %s", err);
  if (st == LH_OK) {
    CHECK_TRUE(a->body_length[a->njnt] == 0.25, "the tail's length %g", a->body_length[a->njnt]);
    CHECK_TRUE(a->body_length[0] == m->body_length[0], "the head's unchanged");
    CHECK_TRUE(a->cd == 2.0, "cd %g", a->cd);
    int all = 1;
    for (int j = 1; j <= a->njnt; j++)
      if (a->jnt_motor[j]) all &= a->jnt_kp[j] == 40.0;
    CHECK_TRUE(all, "every motor's kp");
    CHECK_TRUE(a->finalized, "finalized");
  }
  /* a value written once for all items, then one item: spread into a list */
  const char* k2[] = {"segment.height[0]"};
  const double v2[] = {0.06};
  st = lh_model_set_values(m, 1, k2, v2, a, err, sizeof(err));
  CHECK_TRUE(st == LH_OK && a->body_height[0] == 0.06 && a->body_height[a->njnt] == 0.057,
             "one item of a shared value: %s", err);
  /* no change: the same model, bit for bit (through the file) */
  st = lh_model_set_values(m, 0, NULL, NULL, a, err, sizeof(err));
  char *ja = lh_model_to_json(a), *jm = lh_model_to_json(m);
  CHECK_TRUE(st == LH_OK && ja && jm && !strcmp(ja, jm), "an empty edit is the same model");
  free(ja);
  free(jm);
  /* keys of the file that the model's JSON leaves out at their defaults (fluid.gravity, the 3-D
   * segment keys, motor.speed_limit): settable all the same, the other items keeping theirs */
  {
    const char* k3[] = {"fluid.gravity", "segment.width[2]", "motor.speed_limit",
                        "segment.inertia_x"};
    const double v3[] = {5.0, 0.04, 30.0, 1e-4};
    st = lh_model_set_values(m, 4, k3, v3, a, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "keys left out at their defaults: %s", err);
    if (st == LH_OK) {
      const int j2 = 4; /* segment item 2 of AmphiBot III is body 4 */
      CHECK_TRUE(a->gravity == 5.0 && a->body_width[j2] == 0.04 && a->body_width[0] == 0 &&
                     a->speed_limit == 30.0 && a->body_inertia_x[0] == 1e-4 &&
                     a->body_inertia_x[a->njnt] == 1e-4 && !a->body_buoy[0],
                 "gravity %g, width[2] %g, width[0] %g, speed_limit %g, inertia_x %g", a->gravity,
                 a->body_width[j2], a->body_width[0], a->speed_limit, a->body_inertia_x[0]);
    }
    const char* kv[] = {"segment.volume[1]"};
    const double vv[] = {3e-4};
    st = lh_model_set_values(m, 1, kv, vv, a, err, sizeof(err));
    CHECK_TRUE(st == LH_OK && a->body_volume[2] == 3e-4 && a->body_buoy[0] &&
                   a->body_volume[0] == m->body_mass[0] / m->rho_f,
               "one volume, the others neutral: %s (%g, %g)", err, a->body_volume[2],
               a->body_volume[0]);
    const char* vec[] = {"joint.axis", "segment.centre_of_buoyancy[0]", "motor.saturate"};
    for (size_t i = 0; i < sizeof(vec) / sizeof(vec[0]); i++) {
      const double v = 0.1;
      st = lh_model_set_values(m, 1, &vec[i], &v, a, err, sizeof(err));
      CHECK_TRUE(st == LH_ERR_ARG && strstr(err, vec[i]) &&
                     strstr(err, "is not a number or a list of numbers"),
                 "%s refused: %d %s", vec[i], st, err);
    }
  }
  /* the values set and the values kept are the doubles, bit for bit (cJSON alone prints 15 digits
   * when they read back within an ulp: 52 of these 1000 values, and 0.1 + 0.2, came back 1 ulp
   * off) */
  {
    lhModel* m2 = lh_model_copy(m);
    m2->cf = 0.1 + 0.2; /* 0.30000000000000004 */
    m2->body_mass[0] = 0.218 * 1.1;
    int same = 1, n_set = 0;
    for (int i = 0; i < 1000; i++) {
      const char* k = "fluid.cd";
      const double v = 1.0 + i * 0.0012345678901234567;
      st = lh_model_set_values(m2, 1, &k, &v, a, err, sizeof(err));
      same &= st == LH_OK && a->cf == m2->cf && a->body_mass[0] == m2->body_mass[0];
      n_set += st == LH_OK && a->cd == v;
    }
    CHECK_TRUE(same && n_set == 1000, "values set exactly: %d of 1000, kept: %d (%s)", n_set, same,
               err);
    lh_model_free(m2);
  }
  /* refusals, naming the key */
  const char* bad[] = {"segment.length[8]",  "segment.nothing",    "fluid", "gait.freq",
                       "segment.length[-1]", "segment.length[1]x", "name.x"};
  for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
    const double v = 0.1;
    st = lh_model_set_values(m, 1, &bad[i], &v, a, err, sizeof(err));
    CHECK_TRUE(st == LH_ERR_ARG && strstr(err, bad[i]), "%s refused: %d %s", bad[i], st, err);
  }
  const char* neg[] = {"segment.mass[3]"};
  const double vneg = -1;
  st = lh_model_set_values(m, 1, neg, &vneg, a, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_MODEL && strstr(err, "segment.mass[3]"), "a rule broken: %d %s", st, err);
  const double vnan = NAN;
  st = lh_model_set_values(m, 1, neg, &vnan, a, err, sizeof(err));
  CHECK_TRUE(st == LH_ERR_ARG, "NaN refused: %s", err);
  lh_model_free(a);
}

static void test_check(const lhModel* m) {
  char err[LH_ERRLEN];
  lhOptProblem p = amp_problem(m);
  CHECK_TRUE(lh_opt_check(m, &p, err, sizeof(err)) == LH_OK, "the problem is fine: %s", err);
  lhOptProblem q = p;
  q.var[0].lo = q.var[0].hi;
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "amp"),
             "empty range: %s", err);
  q = p;
  q.var[0].hi = NAN;
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG, "NaN bound: %s", err);
  q = p;
  q.max_evals = 1;
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG, "budget 1: %s", err);
  q = p;
  q.nvar = 2;
  q.var[1] = q.var[0];
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "twice"),
             "a variable twice: %s", err);
  q = p;
  q.var[0].kind = LH_OPT_FREQ;
  q.var[0].lo = 0.5;
  q.var[0].hi = 1e3; /* periods of 2 steps: refused by lh_run_check */
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "bounds"),
             "a corner the run check refuses: %s", err);
  q = p;
  q.var[0].kind = LH_OPT_MODEL;
  snprintf(q.var[0].key, sizeof(q.var[0].key), "segment.mass[2]");
  q.var[0].lo = -0.1;
  q.var[0].hi = 0.3;
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "segment.mass"),
             "a model bound the rules refuse: %s", err);
  /* the limit the constraint is judged by, and the switch that enforces it, are no variables */
  const char* fixed[] = {"motor.torque_limit", "motor.saturate", "motor.torque_limit[0]"};
  for (int k = 0; k < 3; k++) {
    q = p;
    q.var[0].kind = LH_OPT_MODEL;
    snprintf(q.var[0].key, sizeof(q.var[0].key), "%s", fixed[k]);
    q.var[0].lo = 0;
    q.var[0].hi = 1;
    CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, "cannot be a variable") && strstr(err, fixed[k]),
               "%s as a variable: %s", fixed[k], err);
  }
  /* (a neighbour of the name is an ordinary key) */
  q = p;
  q.var[0].kind = LH_OPT_MODEL;
  snprintf(q.var[0].key, sizeof(q.var[0].key), "motor.torque_limits");
  q.var[0].lo = 0;
  q.var[0].hi = 1;
  CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG &&
                 !strstr(err, "cannot be a variable"),
             "motor.torque_limits is not the limit: %s", err);
  /* no wave at any point: the objective is undefined (cot) or 0 (speed) everywhere */
  for (int obj = LH_OBJ_SPEED; obj <= LH_OBJ_COT; obj++) {
    q = p;
    q.objective = obj;
    q.var[0].kind = LH_OPT_FREQ;
    q.var[0].lo = 0.5;
    q.var[0].hi = 1.0;
    q.base.amp = 0;
    CHECK_TRUE(lh_opt_check(m, &q, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, "amplitude is 0 at every point"),
               "amp 0 everywhere (objective %d): %s", obj, err);
  }
  lhModel* z = lh_model_copy(m);
  z->torque_limit = 0;
  CHECK_TRUE(lh_opt_check(z, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "torque_limit"),
             "a constraint without a limit: %s", err);
  lh_model_free(z);
}

int main(void) {
  lhModel* m = NULL;
  tm_amphibot3(&m);
  test_set_values(m);
  test_check(m);
  test_constraint(m);
  test_model_variable(m);
  test_cot(m);
  test_pieces(m);
  lh_model_free(m);
  return check_summary("optimize");
}
