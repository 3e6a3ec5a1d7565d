/* SPDX-License-Identifier: MIT */
/* The Dormand-Prince 5(4) integrator (docs/integrators.md): the order of the fixed-step 5th-order
 * solution and of the error estimate, the continuous extension against RK4's samples, the error
 * falling with rtol, conservation in an ideal fluid within a bound that scales with rtol, the
 * cruising-speed target against RK4 at 5e-4 s with a third of its evaluations, the evaluation
 * count of RK4, and the refusals and failures (no hang). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "internal.h"
#include "model_util.h"
#include "dp54_util.h"

static lhModel* m;
static lhData *d, *d2;

/* The smooth model of test_rk4_order: drag off (its |v| v is not smooth), a ramped start. */
static lhGait smooth_model(void) {
  tm_amphibot3(&m);
  lh_model_set_hydro(m, LH_HYDRO_REACTIVE | LH_HYDRO_CAUDAL, NULL, 0);
  lhGait g = lh_gait_default();
  g.ramp = 0.5;
  return g;
}

/* Fixed-step DP5 is fifth order (error / 32 when h halves), and the embedded error estimate of one
 * step is O(h^5). */
static void test_order(void) {
  lhGait g = smooth_model();
  const double T = 1.0;
  tm_dp5_fixed(m, d2, &g, T, 1.25e-4);
  double ref[TM_MAXSTATE], err[3];
  memcpy(ref, d2->q, sizeof(ref));
  const double hs[3] = {2e-3, 1e-3, 5e-4};
  for (int i = 0; i < 3; i++) {
    tm_dp5_fixed(m, d, &g, T, hs[i]);
    err[i] = tm_maxdiff(d->q, ref, d->nq);
  }
  double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
  printf("  DP5 fixed-step errors %.3g %.3g %.3g, observed orders %.2f %.2f\n", err[0], err[1],
         err[2], p1, p2);
  CHECK_TRUE(p1 > 4.5 && p1 < 5.6, "DP5 observed order %.2f (h 2e-3 -> 1e-3)", p1);
  CHECK_TRUE(p2 > 4.5 && p2 < 5.6, "DP5 observed order %.2f (h 1e-3 -> 5e-4)", p2);
  /* local error estimate of one step from a moving state (t = 0.7 s) */
  static lhDp54 w;
  tm_dp5_fixed(m, d, &g, 0.7, 1e-3);
  lh_dp54_bind(&w, d);
  double est[3];
  for (int i = 0; i < 3; i++) {
    w.nq = d->nq;
    w.t0 = d->time;
    memcpy(w.y0, d->q, sizeof(double) * (size_t)w.nq);
    lh_forward(m, d, w.t0, w.y0, w.k[0]);
    lh_dp54_attempt(m, d, &w, w.t0 + hs[i], 1,
                    1); /* rtol = atol = 1: err = RMS |err_i| / (1 + |y|) */
    est[i] = w.err;
  }
  double q1 = log2(est[0] / est[1]), q2 = log2(est[1] / est[2]);
  printf("  DP54 error estimates %.3g %.3g %.3g, orders %.2f %.2f\n", est[0], est[1], est[2], q1,
         q2);
  CHECK_TRUE(q1 > 4.4 && q1 < 5.6 && q2 > 4.4 && q2 < 5.6, "error estimate O(h^5): %.2f %.2f", q1,
             q2);
}

/* Samples of lh_run: record the head position and a joint angle at every sample. */
typedef struct {
  long n;
  double v[20001][3];
} rec;
static rec r_rk4, r_dp;
static int on_rec(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  rec* r = (rec*)user;
  (void)o;
  if (r->n < 20001) {
    r->v[r->n][0] = dd->q[0], r->v[r->n][1] = dd->q[1], r->v[r->n][2] = dd->q[6 + mm->njnt];
    r->n++;
  }
  return 0;
}

/* The adaptive run's samples (dense output between steps) follow RK4's at every 5e-4 s, its
 * global error falls with rtol, and its period statistics match. */
static void test_dense_and_tolerance(void) {
  lhGait g = smooth_model();
  lhRunOpts o = lh_run_opts_default();
  o.duration = 2;
  lhResult res, rref;
  CHECK_TRUE(lh_run(m, d, &g, &o, &rref) == LH_OK, "RK4 run");
  /* the reference samples: RK4 at dt / 4 (error ~1e-8), every 4th step */
  o.on_sample = on_rec;
  o.user = &r_rk4;
  o.dt = 1.25e-4, o.every = 4;
  r_rk4.n = 0;
  CHECK_TRUE(lh_run(m, d, &g, &o, &res) == LH_OK, "RK4 reference run");
  o.dt = 5e-4, o.every = 1;
  o.integrator = LH_INT_DP54;
  double errs[3];
  const double rt[3] = {1e-5, 1e-7, 1e-9};
  for (int i = 0; i < 3; i++) {
    o.rtol = rt[i], o.atol = 1e-2 * rt[i];
    o.user = &r_dp;
    r_dp.n = 0;
    CHECK_TRUE(lh_run(m, d, &g, &o, &res) == LH_OK, "DP54 run: %s", d->msg);
    CHECK_TRUE(r_dp.n == r_rk4.n, "same samples (%ld, %ld)", r_dp.n, r_rk4.n);
    CHECK_NEAR(d->time, 2.0, 0, 0, "ends at t = 2 s exactly");
    double e = 0;
    for (long k = 0; k < r_dp.n && k < r_rk4.n; k++)
      for (int c = 0; c < 3; c++) e = fmax(e, fabs(r_dp.v[k][c] - r_rk4.v[k][c]));
    errs[i] = e;
    printf("  rtol %.0e: max |sample - RK4 sample| %.3g over %ld samples, %ld evaluations, %ld "
           "steps\n",
           rt[i], e, r_dp.n, res.rhs_evals, res.steps);
  }
  CHECK_TRUE(errs[1] < 1e-6 && errs[2] < 1e-7, "dense samples on RK4's: %.3g %.3g", errs[1],
             errs[2]);
  CHECK_TRUE(errs[0] > 10 * errs[1], "the error falls with rtol: %.3g -> %.3g", errs[0], errs[1]);
  CHECK_NEAR(res.speed, rref.speed, 0, 1e-8, "period speed");
  CHECK_NEAR(res.thrust[1], rref.thrust[1], 1e-9, 1e-5, "period caudal thrust");
}

/* Ideal fluid: drag and caudal off, motors passive (torque mode, ctrl = 0); energy and impulse
 * drift over 5 s of lh_step_adaptive stay below 20 rtol. */
static double conservation(double rtol, long* evals) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  lh_model_set_hydro(m, LH_HYDRO_REACTIVE, err, sizeof(err));
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  unsigned long long s = 7;
  d->q[3] = -0.3, d->q[4] = 0.05, d->q[5] = 0.4;
  for (int j = 0; j < m->njnt; j++)
    d->q[6 + j] = check_urand(&s, -0.3, 0.3), d->q[6 + m->njnt + j] = check_urand(&s, -2, 2);
  lhObs o0, o;
  lh_observe(m, d, &o0);
  const double E0 = o0.kinetic + o0.spring, P0 = hypot(o0.impulse[0], o0.impulse[1]);
  lhAdaptive a = lh_adaptive_default();
  a.rtol = rtol, a.atol = 1e-2 * rtol;
  double drift = 0;
  int st = LH_OK;
  while (st == LH_OK && d->time < 5) {
    a.h_max = 5 - d->time;
    st = lh_step_adaptive(m, d, &a);
    lh_observe(m, d, &o);
    drift = fmax(drift, fabs(o.kinetic + o.spring - E0) / E0);
    drift = fmax(drift, hypot(o.impulse[0] - o0.impulse[0], o.impulse[1] - o0.impulse[1]) / P0);
    drift = fmax(drift, fabs(o.impulse[2] - o0.impulse[2]) / fabs(o0.impulse[2]));
  }
  CHECK_TRUE(st == LH_OK, "ideal fluid run: %s", d->msg);
  CHECK_NEAR(d->time, 5.0, 0, 0, "lands on 5 s exactly");
  CHECK_TRUE(hypot(d->q[0], d->q[1]) > 0.1, "the robot moved (%g m)", hypot(d->q[0], d->q[1]));
  *evals = a.rhs_evals;
  printf("  ideal fluid, rtol %.0e: drift %.3g (%ld steps, %ld rejected, %ld evaluations)\n", rtol,
         drift, a.steps, a.rejected, a.rhs_evals);
  return drift;
}

static void test_conservation(void) {
  long e1, e2;
  double d6 = conservation(1e-6, &e1), d9 = conservation(1e-9, &e2);
  CHECK_TRUE(d6 < 20 * 1e-6, "drift %.3g < 20 rtol at rtol 1e-6", d6);
  CHECK_TRUE(d9 < 20 * 1e-9, "drift %.3g < 20 rtol at rtol 1e-9", d9);
  CHECK_TRUE(e2 > e1, "a tighter rtol costs more evaluations (%ld, %ld)", e1, e2);
}

/* The target: default gait, 10 s; DP54's cruising speed within 1e-4 of RK4 at 5e-4 s with at most
 * a third of its evaluations (rtol 1e-2, atol 1e-3); at the default tolerances within 1e-6. RK4
 * counts 1 + 4 per step. */
static void test_target(void) {
  tm_amphibot3(&m);
  lhRunOpts o = lh_run_opts_default();
  lhResult rk, dp;
  CHECK_TRUE(lh_run(m, d, NULL, &o, &rk) == LH_OK, "RK4 run");
  CHECK_TRUE(rk.rhs_evals == 80001 && rk.steps == 20000 && rk.rejected == 0,
             "RK4: %ld evaluations, %ld steps", rk.rhs_evals, rk.steps);
  o.integrator = LH_INT_DP54;
  o.rtol = 1e-2, o.atol = 1e-3;
  CHECK_TRUE(lh_run(m, d2, NULL, &o, &dp) == LH_OK, "DP54 run: %s", d2->msg);
  double rel = fabs(dp.speed - rk.speed) / rk.speed;
  printf("  target: RK4 %.10f m/s, %ld evaluations; DP54 (1e-2, 1e-3) %.10f m/s, %ld evaluations "
         "(%.3f), %ld steps, %ld rejected, relative difference %.3g\n",
         rk.speed, rk.rhs_evals, dp.speed, dp.rhs_evals, (double)dp.rhs_evals / rk.rhs_evals,
         dp.steps, dp.rejected, rel);
  CHECK_TRUE(rel < 1e-4, "DP54 speed within 1e-4 of RK4: %.3g", rel);
  CHECK_TRUE(3 * dp.rhs_evals <= rk.rhs_evals, "DP54 evaluations %ld <= RK4's / 3 (%ld)",
             dp.rhs_evals, rk.rhs_evals / 3);
  CHECK_TRUE(dp.periods == rk.periods && d2->time == d->time, "same periods and end time");
  o = lh_run_opts_default();
  o.integrator = LH_INT_DP54;
  CHECK_TRUE(lh_run(m, d2, NULL, &o, &dp) == LH_OK, "DP54 run at the defaults: %s", d2->msg);
  rel = fabs(dp.speed - rk.speed) / rk.speed;
  printf("  defaults (rtol %g, atol %g): %ld evaluations (%.3f of RK4), relative difference %.3g\n",
         o.rtol, o.atol, dp.rhs_evals, (double)dp.rhs_evals / rk.rhs_evals, rel);
  CHECK_TRUE(rel < 1e-6, "DP54 at the defaults within 1e-6 of RK4: %.3g", rel);
}

/* No fixed-step refusal for DP54 (stiff motors run), bad tolerances refused, and a step that
 * cannot succeed fails with a message instead of hanging. */
static void test_checks(void) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  for (int k = 1; k <= m->njnt; k++)
    if (m->jnt_kind[k] == LH_JOINT_MOTOR) m->jnt_kp[k] = 1e4;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  lhGait g = lh_gait_default();
  lhRunOpts o = lh_run_opts_default();
  o.duration = 0.2;
  CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_ERR_ARG, "RK4 refused: %s", err);
  o.integrator = LH_INT_DP54;
  CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_OK, "DP54 accepted: %s", err);
  lhResult res;
  CHECK_TRUE(lh_run(m, d, &g, &o, &res) == LH_OK, "K_p = 1e4 runs with DP54: %s", d->msg);
  printf("  K_p = 1e4, 0.2 s: %ld steps, %ld rejected\n", res.steps, res.rejected);
  const double bad[][2] = {{0, 1e-8}, {NAN, 1e-8}, {1, 1e-8},       {1e-13, 1e-8},
                           {1e-6, 0}, {1e-6, -1},  {1e-6, INFINITY}};
  for (int i = 0; i < 7; i++) {
    o.rtol = bad[i][0], o.atol = bad[i][1];
    CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, i < 4 ? "rtol" : "atol"),
               "rtol %g atol %g refused: %s", o.rtol, o.atol, err);
    CHECK_TRUE(lh_run(m, d, &g, &o, &res) == LH_ERR_ARG, "lh_run refuses it");
  }
  o = lh_run_opts_default();
  o.integrator = 7;
  CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "integrator"),
             "integrator 7 refused: %s", err);
  o.integrator = LH_INT_DP54;
  g.freq = 100; /* T = 0.01 s: 20 samples of 5e-4 s */
  CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_OK, "100 Hz: %s", err);
  g.freq = 1000;
  CHECK_TRUE(lh_run_check_opts(m, &g, &o, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "freq"),
             "1 kHz refused: %s", err);
  /* a NaN in the state where the pipeline does not look (a CPG phase, CPG off): every error
   * estimate is NaN, every attempt rejected, the step shrinks below 1e-12 s */
  tm_amphibot3(&m);
  lh_data_reset(m, d, NULL);
  d->q[6 + 2 * m->njnt + 3] = NAN;
  tm_dcopy(&d2, d);
  lhAdaptive a = lh_adaptive_default();
  a.h = 1e-3;
  int st = lh_step_adaptive(m, d, &a);
  CHECK_TRUE(st == LH_ERR_DIVERGED && strstr(d->msg, "diverged at t =") && strstr(d->msg, "1e-12"),
             "NaN state: status %d, %s", st, d->msg);
  CHECK_TRUE(strstr(d->msg, "CPG oscillator 3") != NULL, "names the entry: %s", d->msg);
  CHECK_TRUE(strstr(d->msg, "after rejected steps") &&
                 strstr(d->msg, "below the minimum of 1e-12 s"),
             "says the step shrank by rejections: %s", d->msg);
  CHECK_TRUE(d->time == 0 && a.rejected > 10, "no step taken, %ld rejected", a.rejected);
  a = lh_adaptive_default();
  a.rtol = 0;
  CHECK_TRUE(lh_step_adaptive(m, d, &a) == LH_ERR_ARG && strstr(d->msg, "rtol"),
             "lh_step_adaptive refuses rtol 0: %s", d->msg);
}

/* A stiff model (K_p = 1e8 N m/rad) whose gait jumps at t = 0: the first step size is below the
 * minimum before any attempt, and the message says so (it said "the error still 0 times the
 * tolerance", of an attempt never made) and names the ramp; with a ramp the run goes. A step size
 * below the minimum after an accepted step is told as such. */
static void test_stiff_messages(void) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  for (int k = 1; k <= m->njnt; k++)
    if (m->jnt_kind[k] == LH_JOINT_MOTOR) m->jnt_kp[k] = 1e8;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  lhGait g = lh_gait_default();
  g.ramp = 0;
  lhRunOpts o = lh_run_opts_default();
  o.integrator = LH_INT_DP54;
  o.duration = 0.02;
  lhResult res;
  int st = lh_run(m, d, &g, &o, &res);
  CHECK_TRUE(st == LH_ERR_DIVERGED && strstr(d->msg, "diverged at t = 0 s") &&
                 strstr(d->msg, "the DP54 step size at the start is") &&
                 strstr(d->msg, "below the minimum of 1e-12 s, before any attempt") &&
                 strstr(d->msg, "gait.ramp") && !strstr(d->msg, "times the tolerance"),
             "K_p = 1e8, no ramp: %d %s", st, d->msg);
  g.ramp = 1;
  st = lh_run(m, d, &g, &o, &res);
  CHECK_TRUE(st == LH_OK, "K_p = 1e8 with a ramp: %d %s", st, d->msg);
  /* lh_step_adaptive: an accepted step, then a proposal below the minimum */
  tm_amphibot3(&m);
  lh_data_reset(m, d, NULL);
  lhAdaptive a = lh_adaptive_default();
  a.h = 1e-4;
  st = lh_step_adaptive(m, d, &a);
  CHECK_TRUE(st == LH_OK, "a first step: %s", d->msg);
  a.h = 1e-13;
  st = lh_step_adaptive(m, d, &a);
  CHECK_TRUE(st == LH_ERR_DIVERGED &&
                 strstr(d->msg, "proposed after the last accepted step is 1e-13 s") &&
                 !strstr(d->msg, "times the tolerance"),
             "a proposal of 1e-13 s: %d %s", st, d->msg);
}

int main(void) {
  d = tm_data_big();
  d2 = tm_data_big();
  test_order();
  test_dense_and_tolerance();
  test_conservation();
  test_target();
  test_checks();
  test_stiff_messages();
  return check_summary("test_adaptive");
}
