/* SPDX-License-Identifier: MIT */
/* The 3-D path (docs/3d.md): the planar model through it equals the planar kernel; conservation of
 * impulse and energy in an ideal fluid; sinking with added mass in closed form; roll restoring by
 * the centre of buoyancy; mirror symmetry about the vertical plane; the gaits' depth control. */
#include "check.h"
#include "internal.h"
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static lhModel *m, *m2;
static lhData *d, *d2;

/* lh_accel (planar kernel) = lh_accel3d (3-D path, head level) at random planar states */
static void test_planar_accel(void) {
  tm_amphibot3(&m);
  CHECK_TRUE(!lh_model_is_3d(m), "AmphiBot III runs on the planar kernel");
  unsigned long long st = 11;
  double worst = 0;
  for (int t = 0; t < 50; t++) {
    double r[TM_MAXJNT], rd[TM_MAXJNT], tau[TM_MAXJNT], e0[6], a1[6], a2[6], q1[TM_MAXJNT],
        q2[TM_MAXJNT];
    check_random_state(&st, m->njnt, r, rd, tau, e0);
    CHECK_TRUE(lh_accel(m, d, r, rd, e0, tau, a1, q1) == LH_OK, "planar accel");
    CHECK_TRUE(lh_accel3d(m, d2, r, rd, e0, NULL, tau, a2, q2) == LH_OK, "3-D accel");
    for (int k = 0; k < 6; k++) {
      double e = fabs(a1[k] - a2[k]) / (1e-12 + fabs(a1[k]));
      if (k == 2 || k == 3 || k == 4) e = fabs(a2[k]); /* off-plane: exactly 0 up to rounding */
      worst = fmax(worst, e);
    }
    for (int j = 0; j < m->njnt; j++)
      worst = fmax(worst, fabs(q1[j] - q2[j]) / (1e-12 + fabs(q1[j])));
  }
  printf("planar states through the 3-D recursion: worst relative difference %.3g\n", worst);
  CHECK_TRUE(worst < 1e-10, "planar state through the 3-D recursion: worst relative %.3g", worst);
}

/* a whole swim: AmphiBot III forced through the 3-D path gives the planar results to 1e-10 */
static void test_planar_swim(void) {
  tm_amphibot3(&m);
  tm_copy(&m2, m);
  m2->force3d = 1;
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(m2, err, sizeof(err)) == LH_OK, "finalize forced 3-D: %s", err);
  CHECK_TRUE(lh_model_is_3d(m2), "force3d takes the 3-D path");
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  lhResult r1, r2;
  CHECK_TRUE(lh_run(m, d, NULL, &o, &r1) == LH_OK, "planar run");
  CHECK_TRUE(lh_run(m2, d2, NULL, &o, &r2) == LH_OK, "3-D run: %s", d2->msg);
  const double L = m->total_length;
  CHECK_NEAR(r2.x, r1.x, 1e-10 * L, 1e-10, "x");
  CHECK_NEAR(r2.y, r1.y, 1e-10 * L, 1e-10, "y");
  CHECK_NEAR(r2.yaw, r1.yaw, 1e-10, 1e-10, "yaw");
  CHECK_NEAR(r2.speed, r1.speed, 0, 1e-10, "speed");
  CHECK_NEAR(r2.speed_head, r1.speed_head, 0, 1e-10, "speed_head");
  for (int c = 0; c < 4; c++) CHECK_NEAR(r2.thrust[c], r1.thrust[c], 1e-12, 1e-9, "thrust");
  double worst = 0;
  for (int j = 0; j < m->njnt; j++) {
    worst = fmax(worst, fabs(d->q[LH_Q_R + j] - d2->q[LH_Q3_R + j]));
    worst = fmax(worst, fabs(d->q[lh_q_rdot(m) + j] - d2->q[LH_Q3_R + m->njnt + j]) / 10);
  }
  printf("AmphiBot III 4 s through the 3-D path: x %.3g m, y %.3g m, joints %.3g apart\n",
         fabs(r2.x - r1.x), fabs(r2.y - r1.y), worst);
  CHECK_TRUE(worst < 1e-10, "joint angles and rates after 4 s: worst %.3g", worst);
  double pos[3], ypr[3];
  lh_head_pose(m2, d2, pos, NULL, ypr);
  CHECK_TRUE(pos[2] == 0 && fabs(ypr[1]) < 1e-15 && fabs(ypr[2]) < 1e-15,
             "stays in the plane: z %g, pitch %g, roll %g", pos[2], ypr[1], ypr[2]);
}

/* A chain of nmod stiff motor modules of equal elliptic segments (0.1 m, 0.2 kg, 6 x 4 cm);
 * pitch = 1: every second joint a pitch joint (y), the others yaw (z). */
static void chain(lhModel** mp, int nmod, int pitch, int hydro) {
  tm_elliptic_chain(mp, nmod, pitch, hydro);
  lhModel* mm = *mp;
  snprintf(mm->name, sizeof(mm->name), "chain");
  char err[LH_ERRLEN];
  int st = lh_model_finalize(mm, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "chain: %s", err);
}

/* An ideal fluid (reactive terms only), no gravity: a free 3-D chain (zero joint torques) started
 * with heave, roll and pitch rates conserves its kinetic energy and all six components of the
 * earth-frame impulse; driven by its motors (internal torques) from rest its impulse stays 0. */
static void test_conservation(void) {
  chain(&m, 4, 1, LH_HYDRO_REACTIVE);
  CHECK_TRUE(lh_model_is_3d(m), "pitch joints take the 3-D path");
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE; /* ctrl = 0: free joints */
  const lhStateLayout L = lh_state_layout(m);
  CHECK_TRUE(L.twist == 7 && L.r == 13 && L.nq == 13 + 2 * m->njnt + 6 * m->nmotor,
             "3-D state layout");
  const double tw[6] = {0.2, -0.05, 0.1, 0.8, -0.3, 0.4};
  for (int k = 0; k < 6; k++) d->q[L.twist + k] = tw[k];
  for (int j = 0; j < m->njnt; j++) d->q[L.r + j] = 0.3 * sin(j + 1), d->q[L.rdot + j] = cos(3 * j);
  lhObs o;
  double P0[6], P[6];
  lh_observe(m, d, &o);
  lh_impulse6(m, d, P0);
  const double T0 = o.kinetic;
  double wT = 0, wP = 0, Pn = 0;
  for (int k = 0; k < 6; k++) Pn = fmax(Pn, fabs(P0[k]));
  for (int i = 0; i < 4000; i++) {
    CHECK_TRUE(lh_step(m, d, 1e-3) == LH_OK, "free 3-D chain step: %s", d->msg);
    if (i % 100 == 99) {
      lh_observe(m, d, &o);
      lh_impulse6(m, d, P);
      wT = fmax(wT, fabs(o.kinetic - T0) / T0);
      for (int k = 0; k < 6; k++) wP = fmax(wP, fabs(P[k] - P0[k]) / Pn);
    }
  }
  double pos[3];
  lh_head_pose(m, d, pos, NULL, NULL);
  CHECK_TRUE(fabs(pos[2]) > 0.01, "the chain moved off the plane (z = %g m)", pos[2]);
  printf("free chain, 4 s: kinetic energy drift %.3g, impulse drift %.3g (relative)\n", wT, wP);
  CHECK_TRUE(wT < 1e-7, "kinetic energy conserved over 4 s: worst relative drift %.3g", wT);
  CHECK_TRUE(wP < 1e-7, "impulse (6 components) conserved over 4 s: worst drift %.3g of max", wP);
  /* driven from rest by the gait, with a pitch wave: the impulse stays 0 */
  lhGait g = lh_gait_default();
  g.pitch_amp = 0.3, g.pitch_waves = 0.5, g.pitch_offset = 0.1;
  lh_data_reset(m, d, &g);
  double worst = 0, scale = 0;
  for (int i = 0; i < 4000; i++) {
    CHECK_TRUE(lh_step(m, d, 5e-4) == LH_OK, "driven chain step: %s", d->msg);
    if (i % 200 == 199) {
      lh_observe(m, d, &o);
      lh_impulse6(m, d, P);
      for (int k = 0; k < 6; k++) worst = fmax(worst, fabs(P[k]));
      /* the scale of the bodies' momenta: sqrt(2 T m_total) */
      scale = fmax(scale, sqrt(2 * o.kinetic * m->total_mass));
    }
  }
  CHECK_TRUE(scale > 1e-3, "the driven chain moves (momentum scale %g N s)", scale);
  printf("driven chain, 2 s: impulse at most %.3g N s (momentum scale %.3g N s)\n", worst, scale);
  CHECK_TRUE(worst < 1e-6 * scale, "driven from rest, the impulse stays 0: worst %.3g N s of %.3g",
             worst, scale);
}

/* A straight rigid body heavier than the water it displaces sinks broadside with the added mass
 * of its sections across b: (sum m + sum mu_b l) z'' = -(sum m - rho sum V) g. */
static void test_sinking(void) {
  chain(&m, 1, 0, LH_HYDRO_REACTIVE);
  for (int j = 0; j <= m->njnt; j++) {
    m->body_buoy[j] = 1;
    m->body_volume[j] = 0.8 * m->body_mass[j] / m->rho_f;
    m->body_cob[j][0] = 0.05; /* with the centre of mass: no pitching moment */
  }
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  double M = 0, W = 0, Ma = 0;
  for (int j = 0; j <= m->njnt; j++) {
    M += m->body_mass[j];
    W += (m->body_mass[j] - m->rho_f * m->body_volume[j]) * m->gravity;
    Ma += m->cm * m->rho_f * M_PI * 0.03 * 0.03 * m->body_length[j]; /* mu_b = C_m rho pi a_n^2 */
  }
  const double a = W / (M + Ma);
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  const double T = 1.0;
  for (int i = 0; i < 1000; i++) lh_step(m, d, 1e-3);
  double pos[3], ypr[3];
  lh_head_pose(m, d, pos, NULL, ypr);
  printf("sinking: z(1 s) = %.12g m, closed form %.12g m\n", pos[2], -0.5 * a * T * T);
  CHECK_NEAR(pos[2], -0.5 * a * T * T, 0, 1e-9, "depth after 1 s = -a t^2/2 (added mass mu_b)");
  CHECK_TRUE(fabs(pos[0]) < 1e-12 && fabs(pos[1]) < 1e-12 && fabs(ypr[1]) < 1e-12,
             "sinks straight: x %g, y %g, pitch %g", pos[0], pos[1], ypr[1]);
  /* without the added mass it would fall faster: the test tells the two apart */
  CHECK_TRUE(fabs(0.5 * W / M - 0.5 * a) > 0.1 * a, "added mass matters here");
}

/* the roll of a rigid level chain about its axis, from the Z-Y-X angles */
static double roll_of(const lhModel* mm, const lhData* dd) {
  double ypr[3];
  lh_head_pose(mm, dd, NULL, NULL, ypr);
  return ypr[2];
}

/* Released at 20 deg of roll, a body whose centre of buoyancy is h above its axis swings back as
 * the pendulum I phi'' = -rho V g h sin phi (no roll damping in (16): sections on the axis), with
 * I = sum (I_xx + l J) and J the added inertia about s; with the centre below, it capsizes. */
static void test_roll(void) {
  for (int below = 0; below < 2; below++) {
    chain(&m, 2, 0, LH_HYDRO_ALL);
    const double h = below ? -0.005 : 0.005;
    double I = 0, K = 0;
    for (int j = 0; j <= m->njnt; j++) {
      m->body_buoy[j] = 1;
      m->body_volume[j] = m->body_mass[j] / m->rho_f;
      m->body_cob[j][0] = 0.05;
      m->body_cob[j][2] = h;
      const double an = 0.03, ab = 0.02, dd = an * an - ab * ab;
      I += m->body_mass[j] * (an * an + ab * ab) / 4 + 0.1 * m->rho_f * M_PI * dd * dd / 8;
      K += m->rho_f * m->body_volume[j] * m->gravity * h;
    }
    char err[LH_ERRLEN];
    CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
    lh_data_reset(m, d, NULL);
    d->ctrl_mode = LH_CTRL_SETPOINT; /* ctrl = 0: hold straight */
    const double phi0 = 20 * M_PI / 180;
    d->q[3] = cos(phi0 / 2), d->q[4] = sin(phi0 / 2);
    /* the pendulum by RK4 on (phi, phi') with the same step */
    double ph = phi0, om = 0, maxdev = 0, maxabs = 0;
    const double dt = 5e-4;
    for (int i = 0; i < 4000; i++) {
      CHECK_TRUE(lh_step(m, d, dt) == LH_OK, "roll step: %s", d->msg);
      double k1p = om, k1o = -K / I * sin(ph);
      double k2p = om + 0.5 * dt * k1o, k2o = -K / I * sin(ph + 0.5 * dt * k1p);
      double k3p = om + 0.5 * dt * k2o, k3o = -K / I * sin(ph + 0.5 * dt * k2p);
      double k4p = om + dt * k3o, k4o = -K / I * sin(ph + dt * k3p);
      ph += dt / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
      om += dt / 6 * (k1o + 2 * k2o + 2 * k3o + k4o);
      if (fabs(ph) > 1.5) break;
      double r = roll_of(m, d);
      maxdev = fmax(maxdev, fabs(r - ph));
      maxabs = fmax(maxabs, fabs(r));
    }
    printf("roll, centre of buoyancy %s: |roll - pendulum| <= %.3g rad, max |roll| %.4g rad\n",
           below ? "below" : "above", maxdev, maxabs);
    if (!below) {
      CHECK_TRUE(maxdev < 1e-6, "roll follows the pendulum: worst %.3g rad", maxdev);
      CHECK_TRUE(maxabs < phi0 + 1e-6, "roll stays within 20 deg: max %.4g deg",
                 maxabs * 180 / M_PI);
      CHECK_TRUE(fabs(K) > 0 && 2 * M_PI * sqrt(I / K) < 2.0, "at least one swing in 2 s");
    } else {
      CHECK_TRUE(maxabs > 1.0, "centre of buoyancy below: the roll grows (%.3g rad)", maxabs);
      CHECK_TRUE(maxdev < 1e-5, "and follows the inverted pendulum: worst %.3g rad", maxdev);
    }
  }
}

/* Mirror symmetry about the vertical plane x-z: the yaw wave of amplitude -A gives the mirror
 * image of the swim with +A (y, yaw and roll change sign; x, z and pitch do not). */
static void test_mirror(void) {
  chain(&m, 6, 1, LH_HYDRO_ALL);
  lhGait g = lh_gait_default();
  g.pitch_amp = 0.2, g.pitch_waves = 0.7, g.pitch_offset = 0.15, g.pitch_phase = 0.4;
  g.turn = 0.3;
  lhGait g2 = g;
  g2.amp = -g.amp;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  lhResult r1, r2;
  CHECK_TRUE(lh_run(m, d, &g, &o, &r1) == LH_OK, "run +A: %s", d->msg);
  CHECK_TRUE(lh_run(m, d2, &g2, &o, &r2) == LH_OK, "run -A: %s", d2->msg);
  double p1[3], p2[3], a1[3], a2[3];
  lh_head_pose(m, d, p1, NULL, a1);
  lh_head_pose(m, d2, p2, NULL, a2);
  CHECK_TRUE(fabs(p1[1]) > 1e-3 && fabs(p1[2]) > 1e-3 && fabs(a1[2]) > 1e-4,
             "a 3-D path: y %g m, z %g m, roll %g rad", p1[1], p1[2], a1[2]);
  CHECK_NEAR(p2[0], p1[0], 1e-12, 1e-9, "x");
  CHECK_NEAR(p2[1], -p1[1], 1e-12, 1e-9, "y mirrored");
  CHECK_NEAR(p2[2], p1[2], 1e-12, 1e-9, "z");
  CHECK_NEAR(a2[0], -a1[0], 1e-12, 1e-9, "yaw mirrored");
  CHECK_NEAR(a2[1], a1[1], 1e-12, 1e-9, "pitch");
  CHECK_NEAR(a2[2], -a1[2], 1e-12, 1e-9, "roll mirrored");
  /* the 3-D midline of that bent, rolled body: the nose at the head's position, consecutive
   * vertices one segment length apart, the frames' positions of the pipeline, and lh_midline
   * its horizontal projection */
  double x[(TM_MAXBODY + 1)], y[(TM_MAXBODY + 1)], z[(TM_MAXBODY + 1)], x2[(TM_MAXBODY + 1)],
      y2[(TM_MAXBODY + 1)];
  lhObs ob;
  lh_observe(m, d, &ob);
  const int np = lh_midline3d(m, d, x, y, z, NULL);
  CHECK_TRUE(np == m->njnt + 2 && lh_midline(m, d, x2, y2, NULL) == np, "midline vertices");
  CHECK_TRUE(x[0] == p1[0] && y[0] == p1[1] && z[0] == p1[2], "the midline starts at the nose");
  double worst = 0;
  for (int p = 0; p + 1 < np; p++) {
    double L = sqrt((x[p + 1] - x[p]) * (x[p + 1] - x[p]) + (y[p + 1] - y[p]) * (y[p + 1] - y[p]) +
                    (z[p + 1] - z[p]) * (z[p + 1] - z[p]));
    worst = fmax(worst, fabs(L - m->body_length[p]));
    if (p <= m->njnt) {
      worst = fmax(worst, fabs(x[p] - d->pos3[p][0]) + fabs(y[p] - d->pos3[p][1]) +
                              fabs(z[p] - d->pos3[p][2]));
    }
    worst = fmax(worst, fabs(x2[p] - x[p]) + fabs(y2[p] - y[p]));
  }
  CHECK_TRUE(worst < 1e-12, "3-D midline: segment lengths and frame positions, worst %.3g m",
             worst);
}

/* AmphiBot III (circular sections) with pitch joints instead of yaw joints, its head rolled by
 * 90 deg about s, swims the planar swim turned about x: the across-b fluid terms (11, 15, 16)
 * of a circular section are those across n, and the pitch law is (21). Both quadratures. */
static void test_rolled_pitch(void) {
  for (int quad = 0; quad < 2; quad++) {
    tm_amphibot3(&m);
    char err[LH_ERRLEN];
    lh_model_set_quadrature(m, quad, err, sizeof(err));
    tm_copy(&m2, m);
    for (int j = 1; j <= m2->njnt; j++) m2->jnt_axis[j][1] = 1, m2->jnt_axis[j][2] = 0;
    CHECK_TRUE(lh_model_finalize(m2, err, sizeof(err)) == LH_OK, "%s", err);
    lhGait g = lh_gait_default();
    lhGait g2 = g;
    g2.pitch_amp = g.amp, g2.pitch_waves = g.waves;
    lh_data_reset(m, d, &g);
    lh_data_reset(m2, d2, &g2);
    d2->q[3] = cos(M_PI / 4), d2->q[4] = sin(M_PI / 4); /* body y is the earth's z */
    for (int i = 0; i < 4000; i++) {
      lh_step(m, d, 5e-4);
      CHECK_TRUE(lh_step(m2, d2, 5e-4) == LH_OK, "pitch swim: %s", d2->msg);
    }
    CHECK_TRUE(fabs(d->q[1]) > 0.01, "the planar swim moved sideways (y = %g m)", d->q[1]);
    CHECK_NEAR(d2->q[0], d->q[0], 1e-11, 1e-9, "x");
    CHECK_NEAR(d2->q[1], d->q[1], 1e-11, 1e-9, "y");
    CHECK_NEAR(d2->q[2], 0, 1e-11, 0, "z");
    for (int j = 0; j < m->njnt; j++)
      CHECK_NEAR(d2->q[LH_Q3_R + j], d->q[LH_Q_R + j], 1e-10, 1e-9, "joint angle");
  }
}

/* The shipped 3-D eel (models/eel3d.json): with a pitch offset it glides down at a steady rate
 * (the depth rate over the last two 5 s windows of 40 s agrees to 2%), with the opposite offset
 * it climbs at the same rate (the vertical mirror: pitch and roll change sign, z too), and with
 * no offset it stays at depth. */
static void test_eel_depth(const char* src) {
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  int st = tm_load_file(&m, path, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "load %s: %s", path, err);
  if (st) return;
  CHECK_TRUE(lh_model_is_3d(m), "eel3d runs on the 3-D path");
  double rate[3][2], zend[3];
  for (int c = 0; c < 3; c++) {
    lhGait g = m->gait;
    g.pitch_offset = (c == 0 ? 1 : c == 1 ? -1 : 0) * M_PI / 180;
    lh_data_reset(m, d, &g);
    double z30 = 0, z35 = 0;
    for (int i = 1; i <= 20000; i++) { /* 40 s at dt = 2 ms */
      CHECK_TRUE(lh_step(m, d, 2e-3) == LH_OK, "eel3d step: %s", d->msg);
      if (i == 15000) z30 = d->q[2];
      if (i == 17500) z35 = d->q[2];
    }
    rate[c][0] = (z35 - z30) / 5;
    rate[c][1] = (d->q[2] - z35) / 5;
    zend[c] = d->q[2];
  }
  printf("eel3d depth rates +1 deg: %.5g then %.5g m/s; -1 deg: %.5g m/s; 0: z %.3g m\n",
         rate[0][0], rate[0][1], rate[1][1], zend[2]);
  CHECK_TRUE(rate[0][1] < -0.1, "+1 deg: dives (%.4g m/s)", rate[0][1]);
  CHECK_NEAR(rate[0][1], rate[0][0], 0, 0.02, "+1 deg: a steady depth rate");
  CHECK_NEAR(rate[1][1], -rate[0][1], 1e-9, 1e-6, "-1 deg: climbs at the same rate");
  CHECK_TRUE(fabs(zend[2]) < 1e-9, "no offset: stays at depth (z = %.3g m after 40 s)", zend[2]);
}

/* models/amphibot3_3d.json (elliptic sections, centres of buoyancy at the centres of mass) runs
 * on the 3-D path and swims AmphiBot III's planar swim (to 1e-10) */
static void test_amphibot3_3d(const char* src) {
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/amphibot3_3d.json", src);
  int st = tm_load_file(&m2, path, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "load %s: %s", path, err);
  if (st) return;
  CHECK_TRUE(lh_model_is_3d(m2), "amphibot3_3d runs on the 3-D path");
  tm_amphibot3(&m);
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  lhResult r1, r2;
  CHECK_TRUE(lh_run(m, d, NULL, &o, &r1) == LH_OK, "planar run");
  CHECK_TRUE(lh_run(m2, d2, NULL, &o, &r2) == LH_OK, "3-D run: %s", d2->msg);
  CHECK_NEAR(r2.x, r1.x, 1e-11, 1e-10, "x");
  CHECK_NEAR(r2.y, r1.y, 1e-11, 1e-10, "y");
  CHECK_NEAR(r2.speed, r1.speed, 0, 1e-10, "speed");
  CHECK_TRUE(fabs(d2->q[2]) < 1e-12, "level: z = %g m", d2->q[2]);
}

/* The gait laws of a 3-D model (docs/3d.md, Gaits): (21) on the yaw motors numbered among
 * themselves, A_p cos(2 pi (nu t - i k_p / M_p) + phi_p) + offset_p on the pitch motors, the roll
 * law on the roll motors (an axis is classed by its largest component). */
static void test_gait_laws(void) {
  chain(&m, 6, 1, LH_HYDRO_ALL);                    /* joints 1, 3, 5 yaw; 2, 4, 6 pitch */
  m->jnt_axis[5][0] = 0.9, m->jnt_axis[5][2] = 0.3; /* joint 5: mostly x, a roll joint */
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  lhGait g = lh_gait_default();
  g.turn = 0.1;
  g.pitch_amp = 0.2, g.pitch_waves = 0.6, g.pitch_offset = 0.05, g.pitch_phase = 0.7;
  g.roll_amp = 0.1, g.roll_waves = 0.3, g.roll_offset = -0.02, g.roll_phase = -0.4;
  lh_data_reset(m, d, &g);
  double qd[TM_MAXSTATE];
  const double t = 0.37;
  lh_forward(m, d, t, d->q, qd);
  const int yaw[2] = {1, 3}, pitch[3] = {2, 4, 6};
  for (int k = 0; k < 2; k++) {
    double want = g.amp * (cos(2 * M_PI * (g.freq * t - (k + 1) * g.waves / 2)) + g.turn);
    CHECK_NEAR(d->rd[m->jnt_motor[yaw[k]]], want, 1e-14, 0, "yaw law (21) among the yaw motors");
  }
  for (int k = 0; k < 3; k++) {
    double want =
        g.pitch_amp * cos(2 * M_PI * (g.freq * t - (k + 1) * g.pitch_waves / 3) + g.pitch_phase) +
        g.pitch_offset;
    CHECK_NEAR(d->rd[m->jnt_motor[pitch[k]]], want, 1e-14, 0, "pitch law");
  }
  double want =
      g.roll_amp * cos(2 * M_PI * (g.freq * t - g.roll_waves) + g.roll_phase) + g.roll_offset;
  CHECK_NEAR(d->rd[m->jnt_motor[5]], want, 1e-14, 0, "roll law (one roll motor)");
}

/* lh_stable_dt of a 3-D model from the articulated inertias about its own joint axes: the
 * H_j of the 3-D recursion at rest */
static void test_stable_dt(void) {
  chain(&m, 6, 1, LH_HYDRO_ALL);
  double r[TM_MAXJNT] = {0}, rd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0}, e0[6] = {0}, a[6],
         q[TM_MAXJNT];
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, NULL, tau, a, q) == LH_OK, "accel at rest");
  double best = INFINITY;
  for (int j = 1; j <= m->njnt; j++) {
    const double H = d->H[j], k = m->jnt_kp[j], c = m->jnt_kd[j], disc = c * c - 4 * H * k;
    best = fmin(best, 1 / (disc >= 0 ? (c + sqrt(disc)) / (2 * H) : sqrt(k / H)));
  }
  CHECK_NEAR(lh_stable_dt(m, NULL), best, 0, 1e-12, "lh_stable_dt from the 3-D H_j");
}

/* the head position at t = 11 s and 12 s (on_sample of lh_run) */
static double pos11[3], pos12[3];
static int at_times(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  (void)user, (void)mm, (void)o;
  if (fabs(dd->time - 11) < 1e-9) memcpy(pos11, dd->q, sizeof(pos11));
  if (fabs(dd->time - 12) < 1e-9) memcpy(pos12, dd->q, sizeof(pos12));
  return 0;
}

/* The cruising speed of a 3-D model is its 3-D displacement over the last period / T */
static void test_speed3d(const char* src) {
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  if (tm_load_file(&m, path, err, sizeof(err))) return;
  lhGait g = m->gait;
  g.pitch_offset = 2 * M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 12;
  o.on_sample = at_times;
  lhResult r;
  CHECK_TRUE(lh_run(m, d, &g, &o, &r) == LH_OK, "eel3d run: %s", d->msg);
  const double dx = pos12[0] - pos11[0], dy = pos12[1] - pos11[1], dz = pos12[2] - pos11[2];
  CHECK_TRUE(fabs(dz) > 0.1 * sqrt(dx * dx + dy * dy), "a dive: dz %g m in the period", dz);
  CHECK_NEAR(r.speed, sqrt(dx * dx + dy * dy + dz * dz), 1e-12, 1e-12, "3-D cruising speed");
}

/* The front ends' checks of a 3-D model (docs/3d.md): lh_gait_model_check refuses a pitch or roll
 * law without such a motor (and lh_run_check with it), lh_ctrl_check and lh_step the ideal servo,
 * lh_accel3d takes any finite non-zero quaternion however small or large its entries. */
static void test_front_end_checks(void) {
  char err[LH_ERRLEN];
  lhGait g = lh_gait_default();
  tm_amphibot3(&m); /* planar: no pitch, no roll motor */
  g.pitch_amp = 5 * M_PI / 180;
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "gait pitch_amp") && strstr(err, "no pitch motor"),
             "a pitch law on a planar model is refused: %s", err);
  CHECK_TRUE(lh_run_check(m, &g, 5e-4, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "pitch"),
             "lh_run_check refuses it too: %s", err);
  lhRunOpts o = lh_run_opts_default();
  o.duration = 0.1;
  lhResult res;
  CHECK_TRUE(lh_run(m, d, &g, &o, &res) == LH_ERR_ARG, "lh_run refuses it");
  g.pitch_amp = 0;
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_OK, "no pitch law: ok");
  chain(&m, 6, 1, LH_HYDRO_ALL); /* yaw and pitch motors, no roll motor */
  g.pitch_amp = 0.1;
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_OK, "pitch law on pitch motors");
  g.roll_offset = 0.1;
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "gait roll_offset") && strstr(err, "no roll motor"),
             "a roll law without a roll motor: %s", err);
  g = lh_gait_default();

  /* every control mode, the ideal servo too, drives a 3-D model (tests/test_3d_hybrid.c) */
  CHECK_TRUE(lh_ctrl_check(m, 7, err, sizeof(err)) == LH_ERR_ARG, "an unknown mode");
  for (int k = LH_CTRL_GAIT; k <= LH_CTRL_IDEAL; k++)
    CHECK_TRUE(lh_ctrl_check(m, k, err, sizeof(err)) == LH_OK, "mode %d on a 3-D model", k);
  lh_data_reset(m, d, &g);
  d->ctrl_mode = LH_CTRL_IDEAL;
  CHECK_TRUE(lh_step(m, d, 5e-4) == LH_OK && d->time == 5e-4, "lh_step, ideal servo, 3-D: %s",
             d->msg);
  tm_amphibot3(&m2);
  CHECK_TRUE(lh_ctrl_check(m2, LH_CTRL_IDEAL, err, sizeof(err)) == LH_OK, "planar: ideal ok");

  /* quaternions: scaled by their largest entry, so 1e308 and 1e-300 entries are orientations */
  double r[TM_MAXJNT] = {0}, rd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0}, e0[6] = {0};
  double a1[6], a2[6], b1[TM_MAXJNT], b2[TM_MAXJNT];
  const double qa[4] = {1, 1, 0, 0}, qb[4] = {1e308, 1e308, 0, 0}, qc[4] = {1e-300, 0, 0, 0};
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, qa, tau, a1, b1) == LH_OK, "quat (1, 1, 0, 0)");
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, qb, tau, a2, b2) == LH_OK, "(1e308, 1e308, 0, 0): %s",
             d->msg);
  for (int k = 0; k < 6; k++) CHECK_NEAR(a2[k], a1[k], 1e-12, 1e-12, "1e308 quat: eta0_dot");
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, NULL, tau, a1, b1) == LH_OK, "level");
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, qc, tau, a2, b2) == LH_OK, "(1e-300, 0, 0, 0): %s",
             d->msg);
  for (int k = 0; k < 6; k++) CHECK_NEAR(a2[k], a1[k], 1e-12, 1e-12, "1e-300 quat: eta0_dot");
  const double qz[4] = {0, 0, 0, 0}, qi[4] = {INFINITY, 0, 0, 0};
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, qz, tau, a2, b2) == LH_ERR_ARG &&
                 strstr(d->msg, "quat0") && strstr(d->msg, "zero"),
             "a zero quaternion: %s", d->msg);
  CHECK_TRUE(lh_accel3d(m, d, r, rd, e0, qi, tau, a2, b2) == LH_ERR_ARG &&
                 strstr(d->msg, "not finite"),
             "an infinite quaternion: %s", d->msg);
}

int main(int argc, char** argv) {
  d = tm_data_big();
  d2 = tm_data_big();
  test_front_end_checks();
  test_speed3d(argc > 1 ? argv[1] : ".");
  test_stable_dt();
  test_gait_laws();
  test_amphibot3_3d(argc > 1 ? argv[1] : ".");
  test_eel_depth(argc > 1 ? argv[1] : ".");
  test_rolled_pitch();
  test_conservation();
  test_sinking();
  test_roll();
  test_mirror();
  test_planar_accel();
  test_planar_swim();
  return check_summary("test_3d");
}
