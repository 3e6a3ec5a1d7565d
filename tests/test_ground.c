/* SPDX-License-Identifier: MIT */
/* Ground contact (docs/conventions.md, Ground contact): AmphiBot III's 3-D section in air (no
 * fluid terms, no buoyancy: volume 0) on a ground plane. A body at rest carries its weight; a
 * straight body sliding along its axis decelerates at mu g with the coefficient of its direction;
 * on a slope it stays when tan S < mu and slides at g (sin S - mu cos S) otherwise; lateral
 * undulation crawls head-first with mu_transverse > mu_forward and hardly at all with isotropic
 * friction. Also the keys, the setter's refusals and the dt check. */
#include "check.h"
#include "internal.h"
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char* air_json =
    "{\"format\": \"lighthill-model\", \"version\": 1, \"name\": \"amphibot3-air\",\n"
    " \"modules\": {\"count\": 7, \"kind\": \"sea\"},\n"
    " \"segment\": {\"length\": [0.097, 0.097, 0.097, 0.097, 0.097, 0.097, 0.097, 0.2],\n"
    "   \"mass\": [0.218, 0.218, 0.218, 0.218, 0.218, 0.218, 0.218, 0.248],\n"
    "   \"first_moment\": [6.0e-3, 6.0e-3, 6.0e-3, 6.0e-3, 6.0e-3, 6.0e-3, 6.0e-3, 9.7e-3],\n"
    "   \"inertia\": [3.37e-4, 3.37e-4, 3.37e-4, 3.37e-4, 3.37e-4, 3.37e-4, 3.37e-4, 8.35e-4],\n"
    "   \"height\": 0.057, \"width\": 0.040, \"perimeter\": 0.194, \"volume\": 0},\n"
    " \"shaft\": {\"inertia\": 2.2e-3},\n"
    " \"motor\": {\"kp\": 50, \"kd\": 0.25},\n"
    " \"spring\": {\"ke\": 1.5, \"de\": 0},\n"
    " \"fluid\": {\"terms\": []},\n"
    " \"environment\": {\"ground_z\": -0.0285, \"ground_mu_forward\": 0.2,\n"
    "   \"ground_mu_backward\": 0.4, \"ground_mu_transverse\": 0.6}}\n";

#define AB 0.0285 /* a_b, the section's half height, m */
static lhModel* m;
static lhData* d;
static char err[LH_ERRLEN];

static double weight(const lhModel* mm) {
  return mm->total_mass * mm->gravity;
}

/* n steps of dt; 0 or the status */
static int steps(long n, double dt) {
  for (long i = 0; i < n; i++) {
    const int st = lh_step(m, d, dt);
    if (st) {
      fprintf(stderr, "step %ld: %s\n", i, d->msg);
      return st;
    }
  }
  return 0;
}

/* the model at rest (the motors hold it straight: amplitude 0) */
static void reset_still(void) {
  lhGait g = m->gait;
  g.amp = 0;
  CHECK_TRUE(lh_data_reset(m, d, &g) == LH_OK, "reset: %s", d->msg);
}

static void test_keys(void) {
  CHECK_TRUE(tm_load_json(&m, air_json, strlen(air_json), "air.json", err, sizeof(err)) == LH_OK,
             "%s", err);
  CHECK_TRUE(m->ground.on == 1 && m->dim3 == 1, "a ground runs the 3-D path");
  CHECK_NEAR(m->ground.z, -0.0285, 0, 0, "ground_z");
  CHECK_NEAR(m->ground.stiffness, LH_GROUND_STIFFNESS, 0, 0, "the default stiffness");
  double v = 0;
  CHECK_TRUE(lh_model_get_value(m, "environment.ground_mu_transverse", &v, err, sizeof(err)) == 0,
             "%s", err);
  CHECK_NEAR(v, 0.6, 0, 0, "get_value");
  /* the file written and read back: the same ground */
  lhModel* m2 = NULL;
  char* text = lh_model_to_json(m);
  CHECK_TRUE(text && strstr(text, "\"ground_z\""), "the writer writes the ground");
  if (text) {
    CHECK_TRUE(tm_load_json(&m2, text, strlen(text), "back.json", err, sizeof(err)) == LH_OK, "%s",
               err);
    CHECK_TRUE(m2 && !memcmp(&m2->ground, &m->ground, sizeof(lhGround)), "round trip");
  }
  lh_free(text);
  /* a ground at z = 0 (the default z) is still written */
  lhGround g;
  lh_model_get_ground(m, &g);
  g.z = 0;
  CHECK_TRUE(lh_model_set_ground(m2, &g, err, sizeof(err)) == LH_OK, "%s", err);
  text = lh_model_to_json(m2);
  CHECK_TRUE(text && strstr(text, "\"ground_z\": 0"), "ground_z 0 written: %s", text ? "" : "-");
  lh_free(text);
  /* refusals: named, the model unchanged */
  lhGround bad = g;
  bad.mu_transverse = -0.1;
  const lhGround before = m2->ground;
  CHECK_TRUE(lh_model_set_ground(m2, &bad, err, sizeof(err)) == LH_ERR_MODEL, "mu < 0 refused");
  CHECK_TRUE(strstr(err, "ground_mu_transverse") != NULL, "named: %s", err);
  CHECK_TRUE(!memcmp(&before, &m2->ground, sizeof(lhGround)), "unchanged");
  bad = g, bad.stiffness = 0;
  CHECK_TRUE(lh_model_set_ground(m2, &bad, err, sizeof(err)) == LH_ERR_MODEL, "K = 0 refused");
  CHECK_TRUE(strstr(err, "ground_stiffness") != NULL, "named: %s", err);
  bad = g, bad.slope = 85 * M_PI / 180;
  CHECK_TRUE(lh_model_set_ground(m2, &bad, err, sizeof(err)) == LH_ERR_MODEL, "85 deg refused");
  bad = g, bad.v_slip = NAN;
  CHECK_TRUE(lh_model_set_ground(m2, &bad, err, sizeof(err)) == LH_ERR_MODEL, "NaN refused");
  /* a bad value in a file: refused naming the key */
  const char* bj = "{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"count\": 1,"
                   " \"kind\": \"motor\"}, \"segment\": {\"length\": 0.1, \"mass\": 0.2, "
                   "\"height\": 0.05, \"perimeter\": 0.15}, \"motor\": {\"kp\": 1, \"kd\": 0.1},"
                   " \"environment\": {\"ground_damping\": -1}}";
  CHECK_TRUE(tm_load_json(&m2, bj, strlen(bj), "bad.json", err, sizeof(err)) != LH_OK, "refused");
  CHECK_TRUE(strstr(err, "ground_damping") != NULL, "the file's key named: %s", err);
  /* removing the ground: the planar model again */
  tm_amphibot3(&m2);
  CHECK_TRUE(m2->dim3 == 0, "AmphiBot III is planar");
  CHECK_TRUE(lh_model_set_ground(m2, &g, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(m2->dim3 == 1, "with a ground: 3-D");
  CHECK_TRUE(lh_model_set_ground(m2, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(m2->dim3 == 0 && m2->ground.on == 0, "without: planar again");
  lh_model_free(m2);
}

/* the dt the contact needs: refused beyond it, with the largest that does */
static void test_dt(void) {
  lhGround g;
  lh_model_get_ground(m, &g);
  const double hs = lh_ground_dt(m, NULL);
  /* the tail, 0.248 kg over 0.2 m, sets the normal mode: sqrt(K / rho) (underdamped here) */
  const double rho = 0.248 / 0.2, lam = sqrt(g.stiffness / rho);
  const double lf = 0.6 * m->gravity / g.v_slip; /* the friction's relaxation */
  CHECK_NEAR(hs, 1 / fmax(lam, lf), 0, 1e-12, "lh_ground_dt");
  lhGait gt = m->gait;
  CHECK_TRUE(lh_run_check(m, &gt, 0.99 * hs, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(lh_run_check(m, &gt, 1.01 * hs, err, sizeof(err)) == LH_ERR_ARG, "too long a dt");
  CHECK_TRUE(strstr(err, "ground contact") != NULL, "says why: %s", err);
}

/* a body at rest carries its weight (no buoyancy: volume 0) */
static void test_rest(void) {
  reset_still();
  CHECK_TRUE(steps(3000, 5e-4) == 0, "rest run");
  lhObs o;
  CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "%s", d->msg);
  CHECK_NEAR(d->work->gnd_normal, weight(m), 0, 1e-3, "the normal forces carry the weight");
  printf("rest: sum f_n = %.6f N, weight %.6f N, head z = %.6g m\n", d->work->gnd_normal, weight(m),
         d->q[2]);
  CHECK_NEAR(o.ground_normal, weight(m), 0, 1e-3, "lhObs.ground_normal: the weight");
  CHECK_TRUE(o.ground_friction < 1e-6 * weight(m), "at rest: no friction (%g N)",
             o.ground_friction);
  CHECK_TRUE(o.immersed_fraction == 1, "no surface: immersed fraction 1");
  /* the period means of lh_run (swim --json's ground_normal_n, ground_friction_n) */
  lhGait g = m->gait;
  g.amp = 0;
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 3, ro.dt = 5e-4;
  lhExpResult er;
  CHECK_TRUE(lh_run_experiment(m, d, &g, &ro, NULL, NULL, &er) == LH_OK, "run: %s", d->msg);
  printf("rest: period means sum f_n = %.6f N, friction %.3g N (period %d)\n",
         er.last.ground_normal, er.last.ground_friction, er.last.k);
  CHECK_TRUE(er.last.k >= 1, "periods completed");
  CHECK_NEAR(er.last.ground_normal, weight(m), 0, 1e-3, "period-mean normal force: the weight");
  CHECK_TRUE(er.last.ground_friction < 1e-6 * weight(m), "period-mean friction %g N",
             er.last.ground_friction);
  /* it sinks in by about rho g / K (uniform segments: the head's) */
  CHECK_TRUE(d->q[2] < 0 && d->q[2] > -1e-3, "penetration %g m", d->q[2]);
}

/* the length-weighted mean height of the segments' mid-points above the plane z = -AB: with
 * every Gauss point in contact, sum f_n = K sum w_i l_j pen_i = m g fixes the mean penetration */
static double mean_height(void) {
  static double pos[TM_MAXBODY][3], rot[TM_MAXBODY][9];
  lh_poses3d(m, d->q, pos, rot);
  double s = 0, L = 0;
  for (int j = 0; j <= m->njnt; j++) {
    if (!m->body_segment[j]) continue;
    const double l = m->body_length[j];
    s += l * (pos[j][2] + 0.5 * l * rot[j][6] + AB);
    L += l;
  }
  return s / L;
}

/* the contact is on the section's lowest point: rolled onto its side (90 deg about s), the body
 * rests on its half width a_n, not its half height a_b (its mean height a_b - a_n lower than the
 * level body's); launched upwards, the contact pushes or lets go, never pulls (its damping
 * would) */
static void test_side_and_lift(void) {
  reset_still();
  if (steps(3000, 5e-4)) return;
  const double h0 = mean_height();
  reset_still();
  d->q[3] = cos(M_PI / 4), d->q[4] = sin(M_PI / 4), d->q[5] = d->q[6] = 0;
  if (steps(3000, 5e-4)) return;
  const double h1 = mean_height();
  printf("side: mean height %.9f m, level %.9f m: difference %.9f (a_n - a_b = -0.0085)\n", h1, h0,
         h1 - h0);
  CHECK_NEAR(h1 - h0, 0.020 - AB, 1e-5, 0,
             "on its side: on a_n"); /* (the sag tilts the segments: a_n cos phi) */
  reset_still();
  if (steps(3000, 5e-4)) return;
  d->q[LH_Q3_TWIST + 2] = 1; /* 1 m/s up: C pen_rate = -200 N/m^2 against K pen = 29 N/m^2 */
  lhObs o;
  CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "%s", d->msg);
  CHECK_TRUE(d->work->gnd_normal >= 0, "never pulling: sum f_n = %g N", d->work->gnd_normal);
}

/* settled at rest, then launched along its axis at speed v0 (< 0: head-first, along -s) */
static double slide_decel(double v0) {
  reset_still();
  if (steps(2000, 5e-4)) return NAN;
  d->q[LH_Q3_TWIST] += v0;
  if (steps(100, 5e-4)) return NAN;
  const double t1 = d->time, v1 = d->q[LH_Q3_TWIST];
  if (steps(300, 5e-4)) return NAN;
  return (d->q[LH_Q3_TWIST] - v1) / (d->time - t1);
}

static void test_slide(void) {
  const double g = m->gravity;
  const double af = slide_decel(-1), ab = slide_decel(1);
  printf("slide: head-first %.6f m/s^2 (mu_f g = %.6f), tail-first %.6f (mu_b g = %.6f)\n", af,
         0.2 * g, ab, -0.4 * g);
  CHECK_NEAR(af, 0.2 * g, 0, 1e-3, "head-first: decelerates at mu_forward g");
  CHECK_NEAR(ab, -0.4 * g, 0, 1e-3, "tail-first: at mu_backward g");
}

/* on a slope S rising towards +x, the body lying along it (s uphill), released at rest: the head's
 * acceleration along s (downhill: < 0) from 0.3 s to 0.6 s, and its speed at the end */
static double slope_run(double S_deg, double mu, double* vend) {
  lhGround g;
  lh_model_get_ground(m, &g);
  const double S = S_deg * M_PI / 180;
  g.slope = S, g.slope_dir = 0;
  g.mu_forward = g.mu_backward = g.mu_transverse = mu;
  g.z = -AB / cos(S); /* O_0 at the origin, a_b above the plane */
  if (lh_model_set_ground(m, &g, err, sizeof(err))) {
    fprintf(stderr, "%s\n", err);
    return NAN;
  }
  reset_still();
  /* pitched by -S about y: s = (cos S, 0, sin S), b = the plane's normal */
  d->q[3] = cos(-S / 2), d->q[4] = 0, d->q[5] = sin(-S / 2), d->q[6] = 0;
  if (steps(600, 5e-4)) return NAN;
  const double t1 = d->time, v1 = d->q[LH_Q3_TWIST];
  if (steps(600, 5e-4)) return NAN;
  *vend = d->q[LH_Q3_TWIST];
  return (d->q[LH_Q3_TWIST] - v1) / (d->time - t1);
}

static void test_slope(void) {
  const double mu = 0.5, gr = m->gravity;
  double v;
  /* tan 20 deg = 0.36 < mu: it stays (creeping below v_slip, the regularisation) */
  double a = slope_run(20, mu, &v);
  printf("slope 20 deg, mu 0.5: acceleration %.3g m/s^2, speed %.3g m/s\n", a, v);
  CHECK_TRUE(fabs(v) < LH_GROUND_VSLIP && fabs(a) < 0.01, "stays: v = %g m/s, a = %g", v, a);
  /* tan 35 deg = 0.70 > mu: it slides down at g (sin S - mu cos S) */
  const double S = 35 * M_PI / 180;
  a = slope_run(35, mu, &v);
  printf("slope 35 deg, mu 0.5: acceleration %.6f m/s^2 (g (sin S - mu cos S) = %.6f)\n", a,
         -gr * (sin(S) - mu * cos(S)));
  CHECK_NEAR(a, -gr * (sin(S) - mu * cos(S)), 0, 1e-3, "slides at g (sin S - mu cos S)");
  CHECK_TRUE(v < -0.3, "sliding downhill: %g m/s", v);
}

/* the centroid of the frames' origins O_j, and the chord from the tail's O_n to the head's O_0 */
static void centroid(double c[3], double chord[3]) {
  static double pos[TM_MAXBODY][3], rot[TM_MAXBODY][9];
  lh_poses3d(m, d->q, pos, rot);
  c[0] = c[1] = c[2] = 0;
  for (int j = 0; j <= m->njnt; j++)
    for (int k = 0; k < 3; k++) c[k] += pos[j][k] / m->nbody;
  for (int k = 0; k < 3; k++) chord[k] = pos[0][k] - pos[m->njnt][k];
}

/* lateral undulation on land (the gait (21), 1 Hz, 25 deg, one wave k = 1, a 1 s ramp; mu_f = mu_b
 * = 0.2): the centroid's mean velocity over periods 4 to 6, its component head-first (along the
 * chord tail to head, the mean of the window's ends) in *along and its magnitude returned */
static double crawl(double ratio, double* along) {
  lhGround g;
  lh_model_get_ground(m, &g);
  g.slope = 0, g.z = -AB;
  g.mu_forward = g.mu_backward = 0.2, g.mu_transverse = 0.2 * ratio;
  *along = NAN;
  if (lh_model_set_ground(m, &g, err, sizeof(err))) {
    fprintf(stderr, "%s\n", err);
    return NAN;
  }
  lhGait gt = m->gait;
  gt.ramp = 1, gt.waves = 1;
  CHECK_TRUE(lh_data_reset(m, d, &gt) == LH_OK, "reset: %s", d->msg);
  if (steps(6000, 5e-4)) return NAN;
  double c0[3], h0[3], c1[3], h1[3];
  centroid(c0, h0);
  const double t0 = d->time;
  if (steps(6000, 5e-4)) return NAN;
  centroid(c1, h1);
  const double T = d->time - t0;
  double u[2] = {h0[0] + h1[0], h0[1] + h1[1]};
  const double un = hypot(u[0], u[1]);
  const double vx = (c1[0] - c0[0]) / T, vy = (c1[1] - c0[1]) / T;
  *along = (vx * u[0] + vy * u[1]) / un;
  return hypot(vx, vy);
}

static void test_crawl(void) {
  static const double ratio[4] = {1, 2, 5, 10};
  double v[4], a[4];
  printf("crawl: mu_t/mu_f  speed (m/s)  head-first (m/s), mu_f = mu_b = 0.2, one wave\n");
  for (int k = 0; k < 4; k++) {
    v[k] = crawl(ratio[k], &a[k]);
    printf("crawl: %5g  %.4f  %.4f\n", ratio[k], v[k], a[k]);
  }
  CHECK_TRUE(v[0] < 0.2 * a[1], "isotropic: hardly moves (%g m/s)", v[0]);
  for (int k = 1; k < 4; k++)
    CHECK_TRUE(a[k] > 0.02 && a[k] > 0.9 * v[k], "mu_t/mu_f = %g: head-first (%g of %g m/s)",
               ratio[k], a[k], v[k]);
}

int main(void) {
  test_keys();
  d = m ? lh_data_new(m) : NULL;
  if (!d) return 1;
  test_dt();
  test_rest();
  test_side_and_lift();
  test_slide();
  test_slope();
  test_crawl();
  lh_data_free(d);
  lh_model_free(m);
  return check_summary("test_ground");
}
