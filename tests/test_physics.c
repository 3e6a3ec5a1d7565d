/* SPDX-License-Identifier: MIT */
/* Physics of the whole pipeline: conservation in an ideal fluid, the power balance, symmetry,
 * invariance, the order of RK4, a closed-form glide, head-first swimming, another m, the planar
 * kernel against the general 6x6 formulation (tests/ref_general.h), and the CPG converging to the
 * gait law. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "chain_model.h"
#include "ref_general.h"
#include "internal.h"
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "model_util.h"

static lhModel *m, *m2;
static lhData *d, *d2;

static double rnd(double a) {
  return a * (2.0 * rand() / RAND_MAX - 1.0);
}

/* Ideal fluid: drag and caudal off, motors passive (K_p = K_d = 0); springs stay (conservative).
 * Over 5 s, E = T + U and the earth-frame impulse are conserved to 1e-9 relative. */
static void test_conservation(int nmod) {
  char err[LH_ERRLEN];
  tm_amphibot_like(&m, nmod, err, sizeof(err));
  for (int j = 1; j <= m->njnt; j++) m->jnt_kp[j] = m->jnt_kd[j] = 0;
  lh_model_set_hydro(m, LH_HYDRO_REACTIVE, err, sizeof(err));
  lhGait g = lh_gait_default();
  lh_data_reset(m, d, &g);
  srand(7);
  d->q[3] = -0.3, d->q[4] = 0.05, d->q[5] = 0.4;
  for (int j = 0; j < m->njnt; j++) d->q[6 + j] = rnd(0.3), d->q[6 + m->njnt + j] = rnd(2.0);
  lhObs o0, o;
  lh_observe(m, d, &o0);
  const double dt = 1e-4;
  double maxE = 0, maxP = 0, maxL = 0;
  const double E0 = o0.kinetic + o0.spring;
  const double P0 = hypot(o0.impulse[0], o0.impulse[1]);
  for (int k = 0; k < 50000; k++) {
    if (lh_step(m, d, dt)) break;
    if (k % 100 == 99) {
      lh_observe(m, d, &o);
      maxE = fmax(maxE, fabs(o.kinetic + o.spring - E0) / E0);
      maxP = fmax(maxP, hypot(o.impulse[0] - o0.impulse[0], o.impulse[1] - o0.impulse[1]) / P0);
      maxL = fmax(maxL, fabs(o.impulse[2] - o0.impulse[2]) / fabs(o0.impulse[2]));
    }
  }
  CHECK_NEAR(d->time, 5.0, 1e-9, 0, "ran 5 s");
  CHECK_TRUE(maxE < 1e-9, "m=%d energy drift %.3g (< 1e-9 relative)", nmod, maxE);
  CHECK_TRUE(maxP < 1e-9, "m=%d linear impulse drift %.3g (< 1e-9 relative)", nmod, maxP);
  CHECK_TRUE(maxL < 1e-9, "m=%d angular impulse drift %.3g (< 1e-9 relative)", nmod, maxL);
  /* something did move: the test is not vacuous */
  CHECK_TRUE(hypot(d->q[0], d->q[1]) > 0.1, "the robot moved (%g m)", hypot(d->q[0], d->q[1]));
  printf("  conservation m=%d: energy %.2e, impulse %.2e, angular %.2e\n", nmod, maxE, maxP, maxL);
}

/* dE/dt = motor + drag + caudal power (E = T + U, D_e = 0), all hydrodynamics and PD on. */
static void test_power_balance(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  lh_data_reset(m, d, &g);
  const double dt = 1e-4;
  lhObs o;
  lh_observe(m, d, &o);
  double E0 = o.kinetic + o.spring, P_prev = o.p_motor + o.p_drag + o.p_caudal, W = 0, Wabs = 0;
  double Pm[3], Ep[3];
  /* Simpson over pairs of steps */
  double maxerr = 0;
  for (int k = 0; k < 20000; k += 2) {
    Pm[0] = P_prev;
    for (int s = 1; s <= 2; s++) {
      lh_step(m, d, dt);
      lh_observe(m, d, &o);
      Pm[s] = o.p_motor + o.p_drag + o.p_caudal;
      Ep[s] = o.kinetic + o.spring;
    }
    double dW = dt / 3 * (Pm[0] + 4 * Pm[1] + Pm[2]);
    W += dW;
    Wabs += dt / 3 * (fabs(Pm[0]) + 4 * fabs(Pm[1]) + fabs(Pm[2]));
    P_prev = Pm[2];
    maxerr = fmax(maxerr, fabs(Ep[2] - E0 - W));
  }
  CHECK_TRUE(Wabs > 0.1, "work exchanged %g J", Wabs);
  CHECK_TRUE(maxerr < 1e-7 * Wabs, "power balance: max |E - E0 - int P| = %.3g J, int |P| = %.3g J",
             maxerr, Wabs);
  printf("  power balance: max error %.2e J of %.3g J exchanged\n", maxerr, Wabs);
}

/* dT/dt = motor + spring + drag + caudal power (T the kinetic energy of the bodies and the added
 * fluid; docs/conventions.md, Power and energy), over the first two periods from rest with a
 * spring that stores energy; Simpson over pairs of steps. Each term dropped in turn breaks it. */
static void test_power_terms(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.amp = 35 * M_PI / 180;
  lh_data_reset(m, d, &g);
  const double dt = 1e-4;
  lhObs o;
  lh_observe(m, d, &o);
  /* the four terms, at the three points of a Simpson panel */
  double P[3][4], W[4] = {0, 0, 0, 0}, Wabs = 0, maxerr[5] = {0, 0, 0, 0, 0};
  const double T0 = o.kinetic;
  double prev[4] = {o.p_motor, o.p_spring, o.p_drag, o.p_caudal};
  for (int k = 0; k < 20000; k += 2) {
    for (int c = 0; c < 4; c++) P[0][c] = prev[c];
    double Tk = 0;
    for (int s = 1; s <= 2; s++) {
      lh_step(m, d, dt);
      lh_observe(m, d, &o);
      P[s][0] = o.p_motor, P[s][1] = o.p_spring, P[s][2] = o.p_drag, P[s][3] = o.p_caudal;
      Tk = o.kinetic;
    }
    for (int c = 0; c < 4; c++) {
      W[c] += dt / 3 * (P[0][c] + 4 * P[1][c] + P[2][c]);
      Wabs += dt / 3 * (fabs(P[0][c]) + 4 * fabs(P[1][c]) + fabs(P[2][c]));
      prev[c] = P[2][c];
    }
    /* maxerr[0]: the full balance; maxerr[1 + c]: term c left out */
    const double sum = W[0] + W[1] + W[2] + W[3];
    maxerr[0] = fmax(maxerr[0], fabs(Tk - T0 - sum));
    for (int c = 0; c < 4; c++) maxerr[1 + c] = fmax(maxerr[1 + c], fabs(Tk - T0 - (sum - W[c])));
  }
  CHECK_TRUE(Wabs > 0.1, "work exchanged %g J", Wabs);
  CHECK_TRUE(maxerr[0] < 1e-7 * Wabs,
             "dT/dt balance: max |T - T0 - int P| = %.3g J, int |P| = %.3g J", maxerr[0], Wabs);
  static const char* name[4] = {"motor", "spring", "drag", "caudal"};
  for (int c = 0; c < 4; c++)
    CHECK_TRUE(maxerr[1 + c] > 1e4 * maxerr[0] && maxerr[1 + c] > 1e-3 * Wabs,
               "without the %s term the balance fails: %.3g J vs %.3g J", name[c], maxerr[1 + c],
               maxerr[0]);
  printf("  dT/dt balance: max error %.2e J of %.3g J exchanged; without motor %.2e, spring %.2e, "
         "drag %.2e, caudal %.2e J\n",
         maxerr[0], Wabs, maxerr[1], maxerr[2], maxerr[3], maxerr[4]);
}

/* The period means of lh_run (lhPeriodStat): over each period the kinetic energy changes by T
 * times the sum of the four mean powers (to the rectangle rule's error), and the derived figures
 * follow their definitions. */
typedef struct {
  double kin[8];     /* kinetic energy at t = k T */
  lhPeriodStat s[8]; /* period k */
  int ns;
  long steps_per_T;
  long i;
} periodRec;
static int rec_sample(void* user, const lhModel* mm, const lhData* dd, const lhObs* oo) {
  (void)mm, (void)dd;
  periodRec* r = user;
  if (r->i % r->steps_per_T == 0 && r->i / r->steps_per_T < 8)
    r->kin[r->i / r->steps_per_T] = oo->kinetic;
  r->i++;
  return 0;
}
static void rec_period(void* user, const lhPeriodStat* s) {
  periodRec* r = user;
  if (r->ns < 8) r->s[r->ns++] = *s;
}
static void test_period_energy(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.amp = 35 * M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  o.dt = 2.5e-4;
  periodRec r;
  memset(&r, 0, sizeof(r));
  r.steps_per_T = (long)floor(1 / (g.freq * o.dt) + 0.5);
  o.on_sample = rec_sample;
  o.user = &r;
  lhExpResult er;
  int st = lh_run_experiment(m, d, &g, &o, rec_period, &r, &er);
  CHECK_TRUE(st == LH_OK && r.ns == 4, "4 periods (status %d, %d periods)", st, r.ns);
  const double T = 1 / g.freq;
  for (int k = 0; k < r.ns; k++) {
    const lhPeriodStat* s = &r.s[k];
    const double dT = r.kin[k + 1] - r.kin[k];
    const double sum = s->power_motor + s->power_spring + s->power_drag + s->power_caudal;
    const double scale = (fabs(s->power_motor) + fabs(s->power_drag)) * T;
    if (getenv("LH_TEST_VERBOSE"))
      printf("  period %d: error %.3g J, scale %.3g J, spring %.3g J\n", k, sum * T - dT, scale,
             s->power_spring * T);
    /* period 0 holds the jump start (the set point is not 0 at t = 0): the rectangle rule's error
     * there is that of its first steps */
    const double tol = (k == 0 ? 2e-3 : 1e-4) * scale;
    CHECK_TRUE(fabs(sum * T - dT) < tol,
               "period %d: T (mean powers) = %.6g J, kinetic change %.6g J", k, sum * T, dT);
    if (k == 1) /* the springs still store energy, the body still speeds up: every term counts */
      for (int c = 0; c < 4; c++) {
        const double term[4] = {s->power_motor, s->power_spring, s->power_drag, s->power_caudal};
        CHECK_TRUE(fabs((sum - term[c]) * T - dT) > 10 * tol,
                   "period 1 without term %d: %.6g J vs %.6g J", c, (sum - term[c]) * T, dT);
      }
    CHECK_TRUE(s->power_drag < 0, "period %d: drag power %g W <= 0", k, s->power_drag);
    CHECK_TRUE(s->power_motor_positive >= s->power_motor && s->power_motor_positive > 0,
               "period %d: positive motor power %g W >= net %g W", k, s->power_motor_positive,
               s->power_motor);
    CHECK_NEAR(s->cost_of_transport,
               s->power_motor_positive / (m->total_mass * LH_STANDARD_GRAVITY * s->speed), 0, 1e-15,
               "cost of transport");
    CHECK_NEAR(s->energy_per_m, s->power_motor_positive / s->speed, 0, 1e-15, "energy per m");
    CHECK_TRUE(s->saturated_fraction == 0, "no saturation: %g", s->saturated_fraction);
  }
  /* the last period's efficiency from the run's thrust split (the same period) */
  const lhPeriodStat* s = &er.last;
  CHECK_NEAR(s->efficiency,
             s->speed * (er.res.thrust[LH_THRUST_CAUDAL] + er.res.thrust[LH_THRUST_LATERAL]) /
                 s->power_motor_positive,
             0, 1e-12, "efficiency");
  CHECK_TRUE(s->efficiency > 0 && s->efficiency < 1, "efficiency %g in (0, 1)", s->efficiency);
  printf("  period energy: P_motor %.4g W (positive %.4g), drag %.4g, caudal %.4g, spring %.3g W; "
         "CoT %.4g, %.4g J/m, efficiency %.3g\n",
         s->power_motor, s->power_motor_positive, s->power_drag, s->power_caudal, s->power_spring,
         s->cost_of_transport, s->energy_per_m, s->efficiency);
}

/* docs/conventions.md, Servo saturation: with saturate the motor torque never leaves [-L, L],
 * and with a speed limit w the torque that drives a joint on stays under L max(0, 1 - |rdot|/w);
 * the fraction of the period saturated is that of the samples cut. */
typedef struct {
  const lhModel* m;
  double tmax, excess, rdmax;
  long n, nsat;
} satRec;
static int sat_sample(void* user, const lhModel* mm, const lhData* dd, const lhObs* oo) {
  satRec* r = user;
  const double L = mm->torque_limit, w = mm->speed_limit;
  const double* rdot = dd->q + 6 + mm->njnt;
  for (int j = 1; j <= mm->njnt; j++) {
    if (mm->jnt_kind[j] != LH_JOINT_MOTOR) continue;
    const double tau = dd->tau[j], v = rdot[j - 1];
    r->tmax = fmax(r->tmax, fabs(tau));
    if (dd->time >= 1.0) r->rdmax = fmax(r->rdmax, fabs(v)); /* after the start */
    if (w > 0 && tau * v > 0) /* driving: under the torque-speed line */
      r->excess = fmax(r->excess, fabs(tau) - L * fmax(0, 1 - fabs(v) / w));
  }
  if (dd->time > 3.0 + 1e-9) { /* the samples of the last period (3, 4] s */
    r->n++;
    r->nsat += oo->saturated > 0;
  }
  return 0;
}
static void test_saturation(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.ramp = 0.5; /* no set-point step at t = 0; the steady peak is 0.65 N m > 0.57 */
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  o.on_sample = sat_sample;
  lhExpResult er;
  satRec free_run = {m, 0, 0, 0, 0, 0};
  o.user = &free_run;
  lh_run_experiment(m, d, &g, &o, NULL, NULL, &er);
  CHECK_TRUE(er.last.max_motor_torque > 0.57, "unsaturated peak %g N m > 0.57",
             er.last.max_motor_torque);
  CHECK_TRUE(er.last.saturated_fraction == 0, "no saturation: fraction %g",
             er.last.saturated_fraction);
  char err[LH_ERRLEN];
  m->saturate = 1;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  satRec cut = {m, 0, 0, 0, 0, 0};
  o.user = &cut;
  lh_run_experiment(m, d, &g, &o, NULL, NULL, &er);
  CHECK_TRUE(er.res.status == LH_OK, "saturated run ok");
  CHECK_TRUE(cut.tmax <= 0.57, "saturated: |Gamma| <= 0.57 N m at every sample (%.17g)", cut.tmax);
  CHECK_TRUE(cut.tmax == 0.57, "... and it reaches the limit (%.17g)", cut.tmax);
  CHECK_TRUE(er.last.saturated_fraction > 0.05 && er.last.saturated_fraction < 1,
             "saturated fraction %g in (0.05, 1)", er.last.saturated_fraction);
  CHECK_NEAR(er.last.saturated_fraction, (double)cut.nsat / (double)cut.n, 0, 1e-12,
             "saturated fraction = the samples cut in the last period");
  /* the speed line: a slow servo */
  m->speed_limit = 2.0;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  satRec slow = {m, 0, 0, 0, 0, 0};
  o.user = &slow;
  lh_run_experiment(m, d, &g, &o, NULL, NULL, &er);
  CHECK_TRUE(er.res.status == LH_OK, "speed-limited run ok");
  CHECK_TRUE(slow.excess <= 0, "driving torque under L (1 - |rdot|/w): excess %.3g N m",
             slow.excess);
  /* (the springs and the fluid can still drive a joint past w against the braking limit L) */
  CHECK_TRUE(slow.rdmax < 0.6 * cut.rdmax,
             "the speed line slows the motor joints: max |rdot| %.3g rad/s (%.3g without it)",
             slow.rdmax, cut.rdmax);
  /* the model file keeps the keys */
  char* js = lh_model_to_json(m);
  static lhModel* back;
  CHECK_TRUE(js && tm_load_json(&back, js, strlen(js), "round trip", err, sizeof(err)) == LH_OK &&
                 back->saturate == 1 && back->speed_limit == 2.0,
             "saturate and speed_limit read back: %s", err);
  lh_free(js);
  printf("  saturation: peak %.4g -> %.4g N m, %.0f%% of the last period cut; speed line: max "
         "|rdot| %.3g -> %.3g rad/s\n",
         free_run.tmax, cut.tmax, 100 * (double)cut.nsat / (double)cut.n, cut.rdmax, slow.rdmax);
}

/* docs/conventions.md, Ideal servo: the motors follow the set points exactly (the state, which
 * integrates the imposed rddot_d, stays on r_d and rdot_d: so rdot_d and rddot_d are the set
 * point's true derivatives, law and CPG); the torques they report close the power balance
 * dT/dt = motor + spring + drag + caudal; the C^2 ramp has a continuous rddot_d at its end. */
static void test_ideal_servo(void) {
  tm_amphibot3(&m);
  const lhStateLayout Ly = lh_state_layout(m);
  for (int variant = 0; variant < 3; variant++) {
    lhGait g = lh_gait_default();
    g.amp = 30 * M_PI / 180;
    g.waves = 0.75;
    if (variant >= 1) g.ramp = 0.7;
    if (variant == 2) g.cpg = 1;
    lh_data_reset(m, d, &g);
    d->ctrl_mode = LH_CTRL_IDEAL;
    if (g.cpg) /* phases off the locked wave, so that every coupling of (23) acts */
      for (int k = 0; k < 2 * m->nmotor; k++) d->q[Ly.cpg + k] += 0.4 * sin(1.7 * k + 0.3);
    lhObs o;
    lh_observe(m, d, &o); /* set points at t = 0 */
    for (int j = 1; j <= m->njnt; j++)
      if (m->jnt_kind[j] == LH_JOINT_MOTOR) {
        d->q[Ly.r + j - 1] = d->rd[m->jnt_motor[j]];
        d->q[Ly.rdot + j - 1] = d->rd_dot[m->jnt_motor[j]];
      }
    const double dt = 2e-4;
    lh_observe(m, d, &o);
    double err_r = 0, err_v = 0, scale_v = 0, Wabs = 0, W = 0, bal = 0;
    const double T0 = o.kinetic;
    double Pp = o.p_motor + o.p_spring + o.p_drag + o.p_caudal, Pm[3];
    for (int k = 0; k < 10000; k += 2) { /* 2 s, Simpson over pairs of steps */
      Pm[0] = Pp;
      for (int st = 1; st <= 2; st++) {
        CHECK_TRUE(lh_step(m, d, dt) == LH_OK, "ideal step");
        lh_observe(m, d, &o);
        Pm[st] = o.p_motor + o.p_spring + o.p_drag + o.p_caudal;
        for (int j = 1; j <= m->njnt; j++) {
          if (m->jnt_kind[j] != LH_JOINT_MOTOR) continue;
          const int i = m->jnt_motor[j];
          err_r = fmax(err_r, fabs(d->q[Ly.r + j - 1] - d->rd[i]));
          err_v = fmax(err_v, fabs(d->q[Ly.rdot + j - 1] - d->rd_dot[i]));
          scale_v = fmax(scale_v, fabs(d->rd_dot[i]));
        }
      }
      W += dt / 3 * (Pm[0] + 4 * Pm[1] + Pm[2]);
      Wabs += dt / 3 * (fabs(Pm[0]) + 4 * fabs(Pm[1]) + fabs(Pm[2]));
      Pp = Pm[2];
      bal = fmax(bal, fabs(o.kinetic - T0 - W));
    }
    CHECK_TRUE(scale_v > 1, "variant %d: the set points move (%g rad/s)", variant, scale_v);
    CHECK_TRUE(err_r < 1e-9 && err_v < 1e-8,
               "variant %d: the motors on the set points: |r - r_d| %.3g rad, |rdot - rdot_d| %.3g "
               "rad/s",
               variant, err_r, err_v);
    CHECK_TRUE(bal < 1e-6 * Wabs, "variant %d: power balance with the ideal torques %.3g of %.3g J",
               variant, bal, Wabs);
    printf("  ideal servo %s%s: |r - r_d| %.2e, |rdot - rdot_d| %.2e, balance %.2e of %.3g J\n",
           g.cpg ? "CPG" : "law", g.ramp > 0 ? ", ramp" : "", err_r, err_v, bal, Wabs);
  }
  /* the ramp's end: rddot_d continuous (C^2) */
  lhGait g = lh_gait_default();
  g.ramp = 0.7;
  lh_data_reset(m, d, &g);
  d->ctrl_mode = LH_CTRL_IDEAL;
  double a[2], e = 1e-7;
  for (int k = 0; k < 2; k++) {
    lh_control(m, d, g.ramp + (k ? e : -e), d->q, NULL);
    a[k] = d->rd_ddot[1];
  }
  CHECK_TRUE(fabs(a[1] - a[0]) < 1e-4, "rddot_d continuous at the ramp's end: %.6g vs %.6g", a[0],
             a[1]);
  lhRunOpts ro = lh_run_opts_default();
  ro.servo = LH_SERVO_IDEAL;
  CHECK_TRUE(!lh_batch_supported(m, &ro), "the batched kernel leaves the ideal servo to lh_run");
  ro.servo = 7;
  lhResult res;
  CHECK_TRUE(lh_run(m, d, &g, &ro, &res) == LH_ERR_ARG && strstr(d->msg, "servo"),
             "a bad servo is refused: %s", d->msg);
}

static void run(const lhModel* mm, lhData* dd, const lhGait* g, double T, double dt) {
  lh_data_reset(mm, dd, g);
  long N = (long)floor(T / dt + 0.5);
  for (long k = 0; k < N; k++)
    if (lh_step(mm, dd, dt)) break;
}

/* A -> -A mirrors the path: (x, y, yaw) -> (x, -y, -yaw). */
static void test_mirror(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default(), gm = g;
  gm.amp = -g.amp;
  run(m, d, &g, 3, 5e-4);
  run(m, d2, &gm, 3, 5e-4);
  CHECK_NEAR(d2->q[0], d->q[0], 1e-12, 0, "mirror x");
  CHECK_NEAR(d2->q[1], -d->q[1], 1e-12, 0, "mirror y");
  CHECK_NEAR(d2->q[2], -d->q[2], 1e-12, 0, "mirror yaw");
  CHECK_TRUE(fabs(d->q[1]) > 1e-3, "the path is not trivially symmetric (y = %g)", d->q[1]);
  for (int j = 0; j < m->njnt; j++) CHECK_NEAR(d2->q[6 + j], -d->q[6 + j], 1e-12, 0, "mirror r");
}

/* Moving the start pose by a rigid motion moves the whole path by it. */
static void test_rigid_invariance(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  run(m, d, &g, 3, 5e-4);
  const double x0 = 1.7, y0 = -0.4, th = 2.1;
  lh_data_reset(m, d2, &g);
  d2->q[0] = x0, d2->q[1] = y0, d2->q[2] = th;
  for (int k = 0; k < 6000; k++) lh_step(m, d2, 5e-4);
  double xe = x0 + cos(th) * d->q[0] - sin(th) * d->q[1];
  double ye = y0 + sin(th) * d->q[0] + cos(th) * d->q[1];
  CHECK_NEAR(d2->q[0], xe, 1e-10, 0, "rigid motion x");
  CHECK_NEAR(d2->q[1], ye, 1e-10, 0, "rigid motion y");
  CHECK_NEAR(d2->q[2], d->q[2] + th, 1e-10, 0, "rigid motion yaw");
  for (int k = 3; k < d->nq; k++) CHECK_NEAR(d2->q[k], d->q[k], 1e-10, 1e-10, "body-frame state");
}

/* RK4 is fourth order: the error falls 16x when dt halves (smooth model: drag off). */
static void test_rk4_order(void) {
  tm_amphibot3(&m);
  lh_model_set_hydro(m, LH_HYDRO_REACTIVE | LH_HYDRO_CAUDAL, NULL, 0);
  lhGait g = lh_gait_default();
  g.ramp = 0.5;
  const double T = 1.0;
  run(m, d2, &g, T, 1.25e-4);
  double ref[TM_MAXSTATE];
  memcpy(ref, d2->q, sizeof(ref));
  double err[3];
  const double dts[3] = {4e-3, 2e-3, 1e-3};
  for (int i = 0; i < 3; i++) {
    run(m, d, &g, T, dts[i]);
    err[i] = 0;
    for (int k = 0; k < d->nq; k++) err[i] = fmax(err[i], fabs(d->q[k] - ref[k]));
  }
  double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
  printf("  RK4 errors %.3g %.3g %.3g, observed orders %.2f %.2f\n", err[0], err[1], err[2], p1,
         p2);
  CHECK_TRUE(p1 > 3.6 && p1 < 4.4, "observed order %.2f (dt 4e-3 -> 2e-3)", p1);
  CHECK_TRUE(p2 > 3.6 && p2 < 4.4, "observed order %.2f (dt 2e-3 -> 1e-3)", p2);
}

/* Straight glide (closed form): A = 0, V_x = -0.5 m/s: 1.774 u' = -1/2 C_1 (0.879) |u| u. */
static void test_glide(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.amp = 0;
  lh_data_reset(m, d, &g);
  d->q[3] = -0.5;
  for (int k = 0; k < 20000; k++) lh_step(m, d, 5e-4);
  CHECK_NEAR(-d->q[0], 3.0958500, 1e-6, 0, "glide distance after 10 s (m)");
  CHECK_NEAR(-d->q[3], 0.2047605, 1e-7, 0, "glide speed after 10 s (m/s)");
  CHECK_NEAR(d->q[1], 0, 1e-15, 0, "no lateral drift");
}

/* Head-first swimming at the default gait, and for a robot with another m. */
static void test_head_first(int nmod) {
  char err[LH_ERRLEN];
  tm_amphibot_like(&m, nmod, err, sizeof(err));
  lhRunOpts ro = lh_run_opts_default();
  lhResult res;
  int st = lh_run(m, d, NULL, &ro, &res);
  CHECK_TRUE(st == LH_OK, "m=%d run ok: %s", nmod, d->msg);
  CHECK_TRUE(res.x < -1.0, "m=%d head first along -s_0: x = %g m", nmod, res.x);
  CHECK_TRUE(res.speed > 0.05 && res.speed < 1.5, "m=%d speed %g m/s", nmod, res.speed);
  /* steady swimming: mean caudal thrust balances the mean drag; reactive body mean ~ 0 */
  double drag = res.thrust[LH_THRUST_LATERAL] + res.thrust[LH_THRUST_AXIAL];
  CHECK_TRUE(res.thrust[LH_THRUST_CAUDAL] > 0, "m=%d caudal term pushes (%g N)", nmod,
             res.thrust[LH_THRUST_CAUDAL]);
  CHECK_TRUE(fabs(res.thrust[LH_THRUST_CAUDAL] + drag + res.thrust[LH_THRUST_REACTIVE]) <
                 0.1 * res.thrust[LH_THRUST_CAUDAL],
             "m=%d period-mean force balance", nmod);
  printf("  m=%d: speed %.4f m/s, x = %.3f m, thrust %.4f %.4f %.4f %.4f N\n", nmod, res.speed,
         res.x, res.thrust[0], res.thrust[1], res.thrust[2], res.thrust[3]);
}

/* The planar kernel against the general 6x6 formulation (tests/ref_general.h) at random states, all
 * hydrodynamics on. */
static void test_planar_vs_general(void) {
  for (int nmod = 2; nmod <= 12; nmod += 5) { /* 2 and 7 AmphiBot-like modules, then the chain
                                                  of chain_model.h */
    char err[LH_ERRLEN];
    if (nmod == 12) {
      CHECK_TRUE(check_chain_model(&m, 6, err, sizeof(err)) == LH_OK, "chain model: %s", err);
    } else
      tm_amphibot_like(&m, nmod, err, sizeof(err));
    CHECK_TRUE(m->nact == 3, "the AmphiBot-like models and the chain are planar");
    srand(3);
    for (int t = 0; t < 50; t++) {
      double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT],
          e0[6] = {rnd(0.5), rnd(0.5), 0, 0, 0, rnd(1)};
      for (int j = 0; j < m->njnt; j++) r[j] = rnd(0.6), rd[j] = rnd(3), tau[j] = rnd(0.5);
      double a1[6], a2[6], q1[TM_MAXJNT], q2[TM_MAXJNT];
      CHECK_TRUE(lh_accel(m, d, r, rd, e0, tau, a1, q1) == LH_OK, "planar accel");
      CHECK_TRUE(ref_accel(m, d2, r, rd, e0, tau, a2, q2) == LH_OK, "general accel");
      /* 1e-12 relative to each vector's scale (the largest entry; ~5e-14 is seen) */
      double sa = 0, sq = 0;
      for (int k = 0; k < 6; k++) sa = fmax(sa, fabs(a2[k]));
      for (int j = 0; j < m->njnt; j++) sq = fmax(sq, fabs(q2[j]));
      for (int k = 0; k < 6; k++)
        CHECK_NEAR(a1[k], a2[k], 1e-12 * sa, 1e-12, "eta0_dot planar = 6x6");
      for (int j = 0; j < m->njnt; j++)
        CHECK_NEAR(q1[j], q2[j], 1e-12 * sq, 1e-12, "rddot planar = 6x6");
    }
    { /* a planar model whose derived nact was edited is refused, not run on the planar kernel */
      double r[TM_MAXJNT] = {0}, rd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0}, e0[6] = {0};
      double a[6], q[TM_MAXJNT];
      tm_copy(&m2, m);
      m2->nact = 6;
      CHECK_TRUE(lh_accel(m2, d2, r, rd, e0, tau, a, q) == LH_ERR_ARG &&
                     strstr(d2->msg, "nact = 6") != NULL,
                 "edited nact refused: %s", d2->msg);
    }
  }
}

/* Hybrid dynamics (docs/conventions.md, Imposed motions): with some joints' accelerations imposed
 * and the others' torques given, lh_accel_hybrid returns every torque; forward dynamics with those
 * torques gives back the imposed accelerations and the head's acceleration to 1e-12, in the planar
 * and the general kernel, which agree with each other. */
static void test_hybrid(void) {
  double worst = 0, worst_pg = 0;
  for (int nmod = 2; nmod <= 7; nmod += 5) {
    char err[LH_ERRLEN];
    tm_amphibot_like(&m, nmod, err, sizeof(err));
    unsigned long long seed = 11 + (unsigned long long)nmod;
    for (int t = 0; t < 50; t++) {
      double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], e0[6];
      check_random_state(&seed, m->njnt, r, rd, tau, e0);
      int imp[TM_MAXJNT];
      double rdd_in[TM_MAXJNT];
      for (int j = 0; j < m->njnt; j++) {
        /* t = 0: all imposed (inverse dynamics); t = 1: none; else a random mix, the motors'
         * pattern of the ideal servo among them */
        imp[j] = t == 0   ? 1
                 : t == 1 ? 0
                 : t == 2 ? m->jnt_kind[j + 1] == LH_JOINT_MOTOR
                          : check_urand(&seed, 0, 1) < 0.5;
        rdd_in[j] = check_urand(&seed, -20, 20);
      }
      double tau_pl[TM_MAXJNT], rdd_pl[TM_MAXJNT];
      for (int g = 0; g < 2; g++) {
        lhData* dd = g ? d2 : d; /* g: the reference (tests/ref_general.h) */
        double T[TM_MAXJNT], Q[TM_MAXJNT], a[6], a_fwd[6], q_fwd[TM_MAXJNT];
        for (int j = 0; j < m->njnt; j++) {
          T[j] = imp[j] ? NAN : tau[j]; /* what is not given must not be read */
          Q[j] = imp[j] ? rdd_in[j] : NAN;
        }
        CHECK_TRUE((g ? ref_accel_hybrid : lh_accel_hybrid)(m, dd, r, rd, e0, imp, T, Q, a) ==
                       LH_OK,
                   "hybrid accel");
        CHECK_TRUE((g ? ref_accel : lh_accel)(m, dd, r, rd, e0, T, a_fwd, q_fwd) == LH_OK,
                   "forward accel");
        /* the scale of the joint-space solve: the sum of |rddot| over the joints (the forward
         * pass's roundoff grows with the chain: ~1e-11 absolute on 15 joints) */
        double S = 1;
        for (int j = 0; j < m->njnt; j++) S += fabs(Q[j]);
        for (int j = 0; j < m->njnt; j++) {
          if (imp[j]) {
            CHECK_TRUE(Q[j] == rdd_in[j], "imposed rddot kept");
            const double e = fabs(q_fwd[j] - rdd_in[j]) / S;
            worst = fmax(worst, e);
            CHECK_TRUE(e < 1e-12, "m=%d case %d joint %d (%s): forward rddot %.17g, imposed %.17g",
                       nmod, t, j + 1, g ? "general" : "planar", q_fwd[j], rdd_in[j]);
          } else {
            CHECK_TRUE(T[j] == tau[j], "given torque kept");
            CHECK_NEAR(q_fwd[j], Q[j], 1e-12 * S, 0, "the free joints' rddot");
          }
        }
        for (int k = 0; k < 6; k++) CHECK_NEAR(a_fwd[k], a[k], 1e-12 * S, 0, "eta0_dot");
        if (g == 0) {
          memcpy(tau_pl, T, sizeof(T));
          memcpy(rdd_pl, Q, sizeof(Q));
        } else {
          for (int j = 0; j < m->njnt; j++) {
            worst_pg = fmax(worst_pg, fabs(T[j] - tau_pl[j]) / (1 + fabs(T[j])));
            worst_pg = fmax(worst_pg, fabs(Q[j] - rdd_pl[j]) / (1 + fabs(Q[j])));
          }
        }
      }
    }
  }
  CHECK_TRUE(worst_pg < 1e-11, "planar and general hybrid kernels agree: %.3g", worst_pg);
  printf("  hybrid dynamics: imposed rddot recovered to %.2e of sum |rddot|; planar vs general "
         "%.2e\n",
         worst, worst_pg);
}

/* The CPG (23) started as in docs/conventions.md, CPG (23) converges to the law (21), with the same
 * sign of alpha. */
static void test_cpg(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.cpg = 1;
  g.turn = 0.2;
  lh_data_reset(m, d, &g);
  for (int k = 0; k < 10000; k++) lh_step(m, d, 5e-4);
  double qd[TM_MAXSTATE];
  lh_forward(m, d, d->time, d->q, qd);
  double cpg[TM_MAXMOD + 1];
  memcpy(cpg, d->rd, sizeof(cpg));
  g.cpg = 0;
  d->gait = g;
  lh_forward(m, d, d->time, d->q, qd);
  double maxd = 0;
  for (int i = 1; i <= m->nmotor; i++) maxd = fmax(maxd, fabs(cpg[i] - d->rd[i]));
  CHECK_TRUE(maxd < 1e-6, "CPG set points converge to (21): max diff %.3g rad at 5 s", maxd);
  /* and at the start the output is 0 (from rest) and not stuck at 0 a little later */
  g.cpg = 1;
  lh_data_reset(m, d, &g);
  lh_forward(m, d, 0, d->q, qd);
  CHECK_NEAR(d->rd[1], 0, 1e-15, 0, "CPG output starts at 0");
  for (int k = 0; k < 400; k++) lh_step(m, d, 5e-4);
  lh_forward(m, d, d->time, d->q, qd);
  double amp = 0;
  for (int i = 1; i <= m->nmotor; i++) amp = fmax(amp, fabs(d->rd[i]));
  CHECK_TRUE(amp > 0.1, "CPG output grows from rest (%.3g rad at 0.2 s)", amp);
}

/* The smooth start ramp: set points 0 at t = 0, the law itself after the ramp. */
static void test_ramp(void) {
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  g.ramp = 1.0;
  lh_data_reset(m, d, &g);
  double qd[TM_MAXSTATE];
  lh_forward(m, d, 0, d->q, qd);
  CHECK_NEAR(d->rd[1], 0, 1e-15, 0, "ramp: 0 at t = 0");
  lh_forward(m, d, 1.5, d->q, qd);
  CHECK_NEAR(d->rd[3], g.amp * cos(2 * M_PI * (1.5 - 3 * 0.5 / 7)), 1e-15, 0,
             "law (21) after ramp");
}

/* Divergence is a status with time and place, never a crash: a drag 57 times AmphiBot III's makes
 * the head's velocity stiff, which the step check (joints only) does not see, and 5 ms steps blow
 * up. */
static void test_divergence(void) {
  tm_amphibot3(&m);
  m->cd = 100;
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  lhRunOpts ro = lh_run_opts_default();
  ro.dt = 5e-3;
  ro.duration = 1;
  lhResult res;
  int st = lh_run(m, d, NULL, &ro, &res);
  CHECK_TRUE(st == LH_ERR_DIVERGED, "Cd = 100, dt = 5 ms diverges (status %d)", st);
  CHECK_TRUE(strstr(d->msg, "diverged at t =") != NULL, "message says when: %s", d->msg);
  CHECK_TRUE(strstr(d->msg, "joint") || strstr(d->msg, "head"), "message says where: %s", d->msg);
}

/* A joint that blows up is the one named, even when it drags the head with it: stiff motors
 * (K_p = 1e4 N m/rad) stepped by lh_step (which does not check) at 4 times their limit. */
static void test_divergence_names_joint(void) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  for (int k = 1; k <= m->njnt; k++)
    if (m->jnt_kind[k] == LH_JOINT_MOTOR) m->jnt_kp[k] = 1e4;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  lh_data_reset(m, d, NULL);
  int st = LH_OK;
  for (int k = 0; k < 2000 && st == LH_OK; k++) st = lh_step(m, d, 4 * lh_stable_dt(m, NULL));
  CHECK_TRUE(st == LH_ERR_DIVERGED, "stiff motors at 4x the stable step diverge (status %d)", st);
  CHECK_TRUE(strstr(d->msg, "joint") != NULL && strstr(d->msg, "head") == NULL,
             "the message names a joint, not the head: %s", d->msg);
}

/* A run that diverges at a dt well inside the stiffest joint's step is not told to take a smaller
 * dt: stiff motors (K_p = 1e6 N m/rad, stable dt 4.69e-5 s) under a 60 deg gait with no smooth
 * start spin the head past its bound at any dt (1e-5 s and 2e-7 s alike); the message says the
 * start is violent and names the ramp, and with a ramp the run goes. At a dt close to the limit a
 * smaller dt is suggested, with the ramp. */
static void test_divergence_violent(void) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  for (int k = 1; k <= m->njnt; k++)
    if (m->jnt_kind[k] == LH_JOINT_MOTOR) m->jnt_kp[k] = 1e6;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  lhGait g = lh_gait_default();
  g.amp = 60 * M_PI / 180;
  g.ramp = 0;
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 0.01;
  lhResult res;
  const double dts[2] = {1e-5, 2e-7};
  for (int i = 0; i < 2; i++) {
    ro.dt = dts[i];
    int st = lh_run(m, d, &g, &ro, &res);
    CHECK_TRUE(st == LH_ERR_DIVERGED && strstr(d->msg, "diverged at t =") &&
                   strstr(d->msg, "well inside the 4.69e-05 s") &&
                   strstr(d->msg, "the set points jump at t = 0") && strstr(d->msg, "gait.ramp") &&
                   strstr(d->msg, "K_p = 1e+06") && !strstr(d->msg, "smaller dt"),
               "dt %g: status %d: %s", dts[i], st, d->msg);
  }
  ro.dt = 4e-5; /* near the limit: a smaller dt, and the ramp */
  int st = lh_run(m, d, &g, &ro, &res);
  CHECK_TRUE(st == LH_ERR_DIVERGED && strstr(d->msg, "try a smaller dt (4e-05 s now)") &&
                 strstr(d->msg, "gait.ramp"),
             "dt 4e-5: status %d: %s", st, d->msg);
  g.ramp = 0.2;
  ro.dt = 1e-5;
  st = lh_run(m, d, &g, &ro, &res);
  CHECK_TRUE(st == LH_OK, "with a ramp of 0.2 s: %d %s", st, d->msg);
}

/* The step check: RK4 steps that do not resolve the stiffest joint, or a gait period shorter
 * than LH_MIN_STEPS_PER_PERIOD steps, are refused before the run; a step that resolves both
 * runs. */
static void test_run_check(void) {
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  int j = -1;
  double h = lh_stable_dt(m, &j);
  CHECK_TRUE(h > 5e-4 && h < 1e-2 && m->jnt_kind[j] == LH_JOINT_MOTOR,
             "AmphiBot III: stable dt %g s set by motor joint %d", h, j);
  CHECK_TRUE(lh_run_check(m, &g, 5e-4, err, sizeof(err)) == LH_OK, "AmphiBot III at 5e-4: %s", err);
  CHECK_TRUE(lh_run_check(m, &g, 0.05, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "dt") &&
                 strstr(err, "joint 1"),
             "AmphiBot III at 0.05 s refused: %s", err);
  g.freq = 1000;
  CHECK_TRUE(lh_run_check(m, &g, 5e-4, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "freq"),
             "1 kHz at 5e-4 s refused: %s", err);
  g.freq = 100; /* T = 0.01 s = 20 steps of 5e-4 s */
  CHECK_TRUE(lh_run_check(m, &g, 5e-4, err, sizeof(err)) == LH_OK, "100 Hz at 5e-4 s: %s", err);
  g = lh_gait_default();
  for (int k = 1; k <= m->njnt; k++)
    if (m->jnt_kind[k] == LH_JOINT_MOTOR) m->jnt_kp[k] = 1e4;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "finalize: %s", err);
  CHECK_TRUE(lh_run_check(m, &g, 5e-4, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "K_p"),
             "K_p = 1e4 at 5e-4 s refused: %s", err);
  CHECK_TRUE(lh_run_check(m, &g, 5e-5, err, sizeof(err)) == LH_OK, "K_p = 1e4 at 5e-5 s: %s", err);
  lhRunOpts ro = lh_run_opts_default();
  ro.dt = 5e-4;
  ro.duration = 0.1;
  lhResult res;
  CHECK_TRUE(lh_run(m, d, &g, &ro, &res) == LH_ERR_ARG, "lh_run refuses K_p = 1e4 at 5e-4 s");
  ro.dt = 5e-5;
  CHECK_TRUE(lh_run(m, d, &g, &ro, &res) == LH_OK, "lh_run: K_p = 1e4 at 5e-5 s runs: %s", d->msg);
}

/* The observation before a step must not leak into it: lh_observe, then a change of the gait (or
 * of the controls), then lh_step gives what the step alone gives. */
static void test_observe_then_step(void) {
  tm_amphibot3(&m);
  lhObs o;
  lh_data_reset(m, d, NULL);
  for (int k = 0; k < 100; k++) lh_step(m, d, 5e-4);
  tm_dcopy(&d2, d);
  lh_observe(m, d, &o);
  d->gait.turn = d2->gait.turn = 0.4;
  lh_step(m, d, 5e-4);
  lh_step(m, d2, 5e-4);
  CHECK_TRUE(!memcmp(d->q, d2->q, sizeof(double) * (size_t)d->nq_cap),
             "observe, change turn, step == step");
  lh_observe(m, d, &o);
  d->ctrl_mode = d2->ctrl_mode = LH_CTRL_SETPOINT;
  for (int i = 1; i <= m->nmotor; i++) d->ctrl[i] = d2->ctrl[i] = 0.1 * i;
  lh_step(m, d, 5e-4);
  lh_step(m, d2, 5e-4);
  CHECK_TRUE(!memcmp(d->q, d2->q, sizeof(double) * (size_t)d->nq_cap),
             "observe, set points, step == step");
}

/* What lhData holds after a step (docs/api.md): the outputs of its last RK4 stage, all of them
 * (RK4's inner stages skip the public copies of M*_j, beta*_j, H_j and eta_dot_j, which the last
 * stage writes: lh_recursion_inner), and the planar kernel's off-plane entries of eta, zeta,
 * beta and eta_dot stay the zeros lh_data_reset left. lh_accel on a work space full of garbage
 * gives what it gives on a clean one, and clears those entries. */
static void test_outputs_after_step(void) {
  tm_amphibot3(&m);
  lh_data_reset(m, d, NULL);
  for (int k = 0; k < 300; k++) lh_step(m, d, 5e-4);
  /* the recursion is a function of the kinematics, the fluid forces and the torques in d: run
   * again on them, it must give the copies the step left */
  tm_dcopy(&d2, d);
  CHECK_TRUE(lh_recursion(m, d2) == LH_OK, "recursion on the last stage's inputs");
  CHECK_TRUE(
      !memcmp(d->Mstar, d2->Mstar, sizeof(d->Mstar[0]) * (size_t)d->nbody_cap) &&
          !memcmp(d->beta_star, d2->beta_star, sizeof(d->beta_star[0]) * (size_t)d->nbody_cap) &&
          !memcmp(d->H, d2->H, sizeof(d->H[0]) * (size_t)d->nbody_cap) &&
          !memcmp(d->eta_dot, d2->eta_dot, sizeof(d->eta_dot[0]) * (size_t)d->nbody_cap),
      "after lh_step, M*, beta*, H and eta_dot are those of its last stage");
  int nz = 0;
  for (int j = 0; j <= m->njnt; j++) {
    for (int k = 2; k <= 4; k++)
      nz += d->eta[j][k] != 0 || d->beta[j][k] != 0 || d->eta_dot[j][k] != 0;
    for (int k = 2; k <= 5; k++) nz += d->zeta[j][k] != 0;
  }
  CHECK_TRUE(nz == 0, "planar kernel: off-plane entries stay 0 (%d are not)", nz);
  /* lh_accel on garbage (every byte 0xff: NaN doubles) and on a reset lhData */
  double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], e0[6] = {0.1, 0.02, 0, 0, 0, 0.3};
  double a1[6], a2[6], q1[TM_MAXJNT], q2[TM_MAXJNT];
  for (int j = 0; j < m->njnt; j++) r[j] = 0.1 * sin(j), rd[j] = 0.2 * cos(j), tau[j] = 0.01 * j;
  memset(d2->q, 0xff, (size_t)((char*)d2 + d2->nbytes - (char*)d2->q)); /* every array */
  memset(d2->F_caudal, 0xff, sizeof(d2->F_caudal));
  lh_data_reset(m, d, NULL);
  CHECK_TRUE(lh_accel(m, d, r, rd, e0, tau, a1, q1) == LH_OK &&
                 lh_accel(m, d2, r, rd, e0, tau, a2, q2) == LH_OK,
             "lh_accel on a reset and on a garbage work space");
  CHECK_TRUE(!memcmp(a1, a2, sizeof(a1)) && !memcmp(q1, q2, (size_t)m->njnt * sizeof(double)),
             "lh_accel: garbage in the work space changes nothing");
  nz = 0;
  for (int j = 0; j <= m->njnt; j++) {
    for (int k = 2; k <= 4; k++)
      nz += !(d2->eta[j][k] == 0 && d2->beta[j][k] == 0 && d2->eta_dot[j][k] == 0);
    for (int k = 2; k <= 5; k++) nz += !(d2->zeta[j][k] == 0);
  }
  CHECK_TRUE(nz == 0, "lh_accel clears the off-plane entries of its work space (%d are not)", nz);
}

/* Closed-loop control: set points held by the PD law, torques applied as given. */
static void test_controls(void) {
  tm_amphibot3(&m);
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_SETPOINT;
  for (int i = 1; i <= m->nmotor; i++) d->ctrl[i] = 0.2;
  for (int k = 0; k < 4000; k++) lh_step(m, d, 5e-4);
  double qd[TM_MAXSTATE];
  lh_forward(m, d, d->time, d->q, qd);
  for (int j = 1; j <= m->njnt; j++)
    if (m->jnt_kind[j] == LH_JOINT_MOTOR)
      CHECK_TRUE(fabs(d->q[6 + j - 1] - 0.2) < 2e-2, "set point 0.2 rad held at joint %d: %g", j,
                 d->q[6 + j - 1]);
  CHECK_NEAR(d->rd[3], 0.2, 0, 0, "rd follows ctrl");
  d->ctrl_mode = LH_CTRL_TORQUE;
  for (int i = 1; i <= m->nmotor; i++) d->ctrl[i] = 0.01 * i;
  lh_forward(m, d, d->time, d->q, qd);
  for (int j = 1; j <= m->njnt; j++)
    if (m->jnt_kind[j] == LH_JOINT_MOTOR)
      CHECK_TRUE(d->tau[j] == 0.01 * m->jnt_motor[j], "torque mode: Gamma_%d = ctrl", j);
    else
      CHECK_TRUE(d->tau[j] == -m->jnt_ke[j] * d->q[6 + j - 1], "spring %d stays passive", j);
}

/* Golden regression: the default swim and a turning CPG gait, 10 s. Regenerate only on purpose
 * (a change of the physics), from `lighthill swim --json [--cpg --turn 0.2 --freq 0.6 --amp 35
 * --waves 1]`, and say why in the commit. Tolerance 1e-9 relative: refactors that only reorder
 * floating-point operations stay inside it. */
static void test_golden(void) {
  static const struct {
    int cpg;
    double freq, amp_deg, waves, turn;
    double speed, x, y, yaw, thrust[4], tmax;
  } gold[2] = {
      {0,
       1.0,
       25,
       0.5,
       0,
       0.6678447673091557,
       -6.029299677850848,
       0.8097229774156199,
       -0.41958785460097786,
       {1.683142359042546e-05, 0.26081055914236106, 0.0024552301921788567, -0.2632506211659636},
       0.6463523064594314},
      {1,
       0.6,
       35,
       1.0,
       0.2,
       0.32216472540943514,
       1.0410154000595395,
       1.2216232093957975,
       -4.130698385522891,
       {-0.03392607518865594, 0.0874398710601289, 0.09527991461605391, -0.0631991617028041},
       0.15770001509361545},
  };
  tm_amphibot3(&m);
  for (int c = 0; c < 2; c++) {
    lhGait g = lh_gait_default();
    g.cpg = gold[c].cpg, g.freq = gold[c].freq, g.amp = gold[c].amp_deg * M_PI / 180.0;
    g.waves = gold[c].waves, g.turn = gold[c].turn;
    lhRunOpts ro = lh_run_opts_default();
    lhResult r;
    CHECK_TRUE(lh_run(m, d, &g, &ro, &r) == LH_OK, "golden run %d", c);
    CHECK_NEAR(r.speed, gold[c].speed, 0, 1e-9, "golden speed");
    CHECK_NEAR(r.x, gold[c].x, 0, 1e-9, "golden x");
    CHECK_NEAR(r.y, gold[c].y, 0, 1e-9, "golden y");
    CHECK_NEAR(r.yaw, gold[c].yaw, 0, 1e-9, "golden yaw");
    for (int k = 0; k < 4; k++)
      CHECK_NEAR(r.thrust[k], gold[c].thrust[k], 1e-12, 1e-8, "golden thrust");
    CHECK_NEAR(r.max_motor_torque, gold[c].tmax, 0, 1e-9, "golden peak torque");
  }
}

int main(void) {
  d = tm_data_big();
  d2 = tm_data_big();
  test_golden();
  test_conservation(7);
  test_conservation(3);
  test_power_balance();
  test_power_terms();
  test_period_energy();
  test_saturation();
  test_ideal_servo();
  test_mirror();
  test_rigid_invariance();
  test_rk4_order();
  test_glide();
  test_head_first(7);
  test_head_first(4);
  test_head_first(10);
  test_planar_vs_general();
  test_hybrid();
  test_cpg();
  test_ramp();
  test_divergence();
  test_run_check();
  test_divergence_names_joint();
  test_divergence_violent();
  test_observe_then_step();
  test_outputs_after_step();
  test_controls();
  return check_summary("test_physics");
}
