/* SPDX-License-Identifier: MIT */
/* Imposed motions in 3-D (docs/3d.md, docs/conventions.md, Imposed motions): the hybrid recursion
 * (lh_accel3d_hybrid) at random 3-D states of chains with yaw, pitch, roll and oblique joints,
 * elliptic sections, gravity and buoyancy, every fluid term on: forward dynamics (lh_accel3d)
 * with the torques it returns gives back the imposed accelerations and the same head
 * acceleration. The ideal servo on a 3-D model keeps every motor on its set point. */
#include "check.h"
#include "internal.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static lhModel* m;
static lhData* d;
static unsigned long long rng = 0x9e3779b97f4a7c15ull;

/* nmod motor modules of uneven segments; the axes cycle through yaw, pitch, roll and an oblique
 * one; elliptic sections; heavier than water with the centre of buoyancy off the centre of mass */
static void chain(int nmod, int hydro) {
  int kinds[TM_MAXMOD];
  for (int i = 0; i < nmod; i++) kinds[i] = LH_MODULE_MOTOR;
  char err[LH_ERRLEN];
  tm_layout(&m, nmod, kinds, err, sizeof(err));
  static const double ax[4][3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0.3, -0.6, 0.74}};
  for (int j = 0; j <= m->njnt; j++) {
    const double l = 0.08 + 0.02 * (j % 3), mass = 0.15 + 0.05 * (j % 2);
    m->body_length[j] = l;
    m->body_mass[j] = mass;
    m->body_ms[j] = mass * l * (0.4 + 0.05 * (j % 2));
    m->body_inertia[j] = mass * l * l / 3;
    m->body_inertia_y[j] = mass * l * l / 3 * 1.05;
    m->body_inertia_x[j] = 0.2 * mass * l * l;
    m->body_height[j] = 0.04;
    m->body_width[j] = 0.05 + 0.01 * (j % 2);
    m->body_perimeter[j] = 0.15;
    m->body_buoy[j] = 1;
    m->body_volume[j] = 0.9 * mass / 1000;
    m->body_cob[j][0] = 0.4 * l, m->body_cob[j][1] = 0.002, m->body_cob[j][2] = 0.004;
    if (j >= 1) {
      m->jnt_offset[j] = m->body_length[j - 1];
      m->jnt_kp[j] = 1;
      for (int k = 0; k < 3; k++) m->jnt_axis[j][k] = ax[(j - 1) % 4][k];
    }
  }
  m->hydro = hydro;
  snprintf(m->name, sizeof(m->name), "chain3d");
  int st = lh_model_finalize(m, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "chain3d: %s", err);
}

/* mask: 0 random, 1 every joint imposed, 2 none */
static double round_trip(int nstates, int mask) {
  const int n = m->njnt;
  double worst = 0;
  for (int s = 0; s < nstates; s++) {
    double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], rdd[TM_MAXJNT], eta0[6], qt[4], e0d[6];
    int imp[TM_MAXJNT];
    for (int k = 0; k < n; k++) {
      r[k] = check_urand(&rng, -0.8, 0.8), rd[k] = check_urand(&rng, -3, 3);
      imp[k] = mask == 1 ? 1 : mask == 2 ? 0 : check_urand(&rng, 0, 1) < 0.5;
      tau[k] = imp[k] ? NAN : check_urand(&rng, -0.3, 0.3); /* NaN: never read */
      rdd[k] = imp[k] ? check_urand(&rng, -20, 20) : NAN;   /* rad/s^2 */
    }
    for (int k = 0; k < 3; k++)
      eta0[k] = check_urand(&rng, -0.5, 0.5), eta0[3 + k] = check_urand(&rng, -1.5, 1.5);
    double nq = 0;
    for (int k = 0; k < 4; k++) qt[k] = check_urand(&rng, -1, 1), nq += qt[k] * qt[k];
    for (int k = 0; k < 4; k++) qt[k] /= sqrt(nq);
    double rdd_imp[TM_MAXJNT];
    memcpy(rdd_imp, rdd, sizeof(rdd_imp));
    int st = lh_accel3d_hybrid(m, d, r, rd, eta0, qt, imp, tau, rdd, e0d);
    CHECK_TRUE(st == LH_OK, "hybrid: %s", d->msg);
    for (int k = 0; k < n; k++) {
      CHECK_TRUE(isfinite(tau[k]) && isfinite(rdd[k]), "joint %d: finite outputs", k + 1);
      if (imp[k]) CHECK_TRUE(rdd[k] == rdd_imp[k], "joint %d: the imposed rddot kept", k + 1);
    }
    /* forward dynamics with the torques just returned */
    double f0d[6], frdd[TM_MAXJNT];
    st = lh_accel3d(m, d, r, rd, eta0, qt, tau, f0d, frdd);
    CHECK_TRUE(st == LH_OK, "forward: %s", d->msg);
    double scale = 0, err = 0;
    for (int k = 0; k < n; k++) scale += fabs(rdd[k]);
    for (int k = 0; k < 6; k++) scale += fabs(e0d[k]);
    for (int k = 0; k < n; k++) err = fmax(err, fabs(frdd[k] - rdd[k]));
    for (int k = 0; k < 6; k++) err = fmax(err, fabs(f0d[k] - e0d[k]));
    CHECK_TRUE(err <= 1e-12 * scale,
               "state %d (mask %d): forward with the returned torques is "
               "%.3g off (scale %.3g)",
               s, mask, err, scale);
    worst = fmax(worst, err / scale);
    if (mask == 2) /* nothing imposed: lh_accel3d itself, bitwise */
      CHECK_TRUE(!memcmp(f0d, e0d, sizeof(f0d)) && !memcmp(frdd, rdd, sizeof(double) * n),
                 "no joint imposed: lh_accel3d bitwise");
    if (s == 0) { /* lh_accel_hybrid on a 3-D model: the head level, quat0 = (1, 0, 0, 0) */
      double t1[TM_MAXJNT], a1[TM_MAXJNT], t2[TM_MAXJNT], a2[TM_MAXJNT], h1[6], h2[6];
      for (int k = 0; k < n; k++) t1[k] = t2[k] = imp[k] ? 0 : tau[k], a1[k] = a2[k] = rdd_imp[k];
      CHECK_TRUE(lh_accel_hybrid(m, d, r, rd, eta0, imp, t1, a1, h1) == LH_OK, "%s", d->msg);
      CHECK_TRUE(lh_accel3d_hybrid(m, d, r, rd, eta0, NULL, imp, t2, a2, h2) == LH_OK, "%s",
                 d->msg);
      CHECK_TRUE(!memcmp(h1, h2, sizeof(h1)) && !memcmp(t1, t2, sizeof(double) * n) &&
                     !memcmp(a1, a2, sizeof(double) * n),
                 "lh_accel_hybrid (3-D model) = lh_accel3d_hybrid, level, bitwise");
    }
  }
  return worst;
}

/* A planar model through the 3-D path: the 3-D hybrid recursion = the planar kernel's */
static void test_planar(void) {
  tm_amphibot3(&m);
  lhModel* m3 = NULL;
  tm_copy(&m3, m);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_force3d(m3, 1, err, sizeof(err)) == LH_OK, "%s", err);
  const int n = m->njnt;
  double worst = 0;
  for (int s = 0; s < 20; s++) {
    double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], eta0[6], t1[TM_MAXJNT], t2[TM_MAXJNT];
    double a1[TM_MAXJNT], a2[TM_MAXJNT], h1[6], h2[6];
    int imp[TM_MAXJNT];
    check_random_state(&rng, n, r, rd, tau, eta0);
    for (int k = 0; k < n; k++) {
      imp[k] = m->jnt_kind[k + 1] == LH_JOINT_MOTOR && check_urand(&rng, 0, 1) < 0.7;
      t1[k] = t2[k] = tau[k];
      a1[k] = a2[k] = check_urand(&rng, -10, 10);
    }
    CHECK_TRUE(lh_accel_hybrid(m, d, r, rd, eta0, imp, t1, a1, h1) == LH_OK, "%s", d->msg);
    CHECK_TRUE(lh_accel3d_hybrid(m3, d, r, rd, eta0, NULL, imp, t2, a2, h2) == LH_OK, "%s", d->msg);
    double sc = 0, e = 0;
    for (int k = 0; k < n; k++) {
      sc += fabs(a1[k]) + fabs(t1[k]);
      e = fmax(e, fmax(fabs(a2[k] - a1[k]), fabs(t2[k] - t1[k])));
    }
    for (int k = 0; k < 6; k++) sc += fabs(h1[k]), e = fmax(e, fabs(h2[k] - h1[k]));
    worst = fmax(worst, e / sc);
  }
  CHECK_TRUE(worst < 1e-12, "planar kernel hybrid = 3-D hybrid: %.3g relative", worst);
  printf("  planar AmphiBot III, hybrid through the 3-D path: %.2g relative\n", worst);
  lh_model_free(m3);
}

/* The ideal servo on a 3-D model: every motor, yaw and pitch, on its set point at every step */
static double dev_max;
static int on_sample(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  (void)user, (void)o;
  for (int j = 1; j <= mm->njnt; j++)
    if (mm->jnt_motor[j])
      dev_max = fmax(dev_max, fabs(dd->q[LH_Q3_R + j - 1] - dd->rd[mm->jnt_motor[j]]));
  return 0;
}

static void test_ideal_servo(const char* src) {
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
  lhGait g = m->gait;
  g.pitch_offset = 1 * M_PI / 180;
  g.pitch_amp = 3 * M_PI / 180;
  g.pitch_waves = 0.5;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  o.servo = LH_SERVO_IDEAL;
  o.on_sample = on_sample;
  lhResult res;
  dev_max = 0;
  int st = lh_run(m, d, &g, &o, &res);
  CHECK_TRUE(st == LH_OK, "ideal servo on eel3d: %s", d->msg);
  CHECK_TRUE(dev_max < 1e-9, "ideal servo: |r - r_d| = %.3g rad", dev_max);
  CHECK_TRUE(res.max_motor_torque > 0 && isfinite(res.max_motor_torque), "peak torque %g",
             res.max_motor_torque);
  printf("  eel3d ideal servo, 3 s: max |r - r_d| = %.2g rad, peak torque %.4g N m\n", dev_max,
         res.max_motor_torque);
}

int main(int argc, char** argv) {
  d = tm_data_big();
  double w = 0;
  const int hyd[2] = {LH_HYDRO_ALL, 0};
  for (int h = 0; h < 2; h++)
    for (int nmod = 1; nmod <= 9; nmod += 4) {
      chain(nmod, hyd[h]);
      for (int mask = 0; mask < 3; mask++) w = fmax(w, round_trip(40, mask));
    }
  printf("  3-D hybrid round trip (yaw, pitch, roll, oblique; 1, 5, 9 modules): %.2g of scale\n",
         w);
  test_planar();
  test_ideal_servo(argc > 1 ? argv[1] : ".");
  lh_model_free(m);
  lh_data_free(d);
  return check_summary("test_3d_hybrid");
}
