/* SPDX-License-Identifier: MIT */
/* The free surface (docs/conventions.md, Free surface): the immersed fraction of an elliptic
 * section against numerical integration; a body lighter than water released above the surface
 * falls in, its heave decays and it floats at the draft Archimedes gives; a heavier one sinks as
 * without a surface once submerged; the mechanical energy of a passive body is conserved in an
 * ideal fluid and never grows with drag; the key, the setter and their refusals. */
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

/* a straight chain of nmod motor modules of identical segments (l 0.1 m, 0.2 kg, section
 * 0.06 x 0.04 m); joints free in LH_CTRL_TORQUE */
static void chain(lhModel** mp, int nmod, int hydro) {
  tm_elliptic_chain(mp, nmod, 0, hydro);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_finalize(*mp, err, sizeof(err)) == LH_OK, "chain: %s", err);
}

/* every segment's displaced volume rho V = mass / frac, centre of buoyancy at the centre of mass */
static void buoyant(lhModel* mm, double frac) {
  for (int j = 0; j <= mm->njnt; j++) {
    mm->body_buoy[j] = 1;
    mm->body_volume[j] = mm->body_mass[j] / (frac * mm->rho_f);
    mm->body_cob[j][0] = 0.05, mm->body_cob[j][1] = mm->body_cob[j][2] = 0;
  }
}

/* the fraction, mean depth and centroid of the part below the surface by a midpoint grid */
static void numeric(double dep, double an, double ab, double nz, double bz, double* f, double* u,
                    double* cy, double* cz) {
  const int N = 1500;
  double A = 0, Ab = 0, D = 0, Y = 0, Z = 0;
  for (int i = 0; i < N; i++)
    for (int k = 0; k < N; k++) {
      const double uu = -1 + (i + 0.5) * 2.0 / N, vv = -1 + (k + 0.5) * 2.0 / N;
      if (uu * uu + vv * vv > 1) continue;
      const double y = an * uu, z = ab * vv, h = y * nz + z * bz;
      A += 1;
      if (h < dep) Ab += 1, D += dep - h, Y += y, Z += z;
    }
  *f = Ab / A;
  *u = D / A;
  *cy = Ab > 0 ? Y / Ab : 0;
  *cz = Ab > 0 ? Z / Ab : 0;
}

static void test_fraction(void) {
  static const double cases[][5] = {{0.005, 0.03, 0.02, 0.0, 1.0}, {-0.012, 0.03, 0.02, 0.0, 1.0},
                                    {0.01, 0.03, 0.02, 0.6, 0.7},  {-0.02, 0.03, 0.01, -0.8, 0.3},
                                    {0.03, 0.02, 0.02, 0.5, -0.5}, {0.0, 0.05, 0.01, 0.9, 0.1},
                                    {-0.05, 0.03, 0.02, 0.3, 0.9}};
  double worst = 0, worstc = 0;
  for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); c++) {
    const double* k = cases[c];
    double hv, ub, tc, fn, un, cy, cz;
    const double f = lh_surface_fraction(k[0], k[1], k[2], k[3], k[4], &hv, &ub, &tc);
    numeric(k[0], k[1], k[2], k[3], k[4], &fn, &un, &cy, &cz);
    worst = fmax(worst, fmax(fabs(f - fn), fabs(ub - un) / hv));
    /* the centroid across the section: t_c (a_n^2 n_z, a_b^2 b_z) / h_v */
    if (f > 0)
      worstc = fmax(worstc, fmax(fabs(tc * k[1] * k[1] * k[3] / hv - cy),
                                 fabs(tc * k[2] * k[2] * k[4] / hv - cz)) /
                                hv);
  }
  printf("immersed fraction: worst |closed form - grid| %.3g (mean depth / h_v), centroid %.3g "
         "h_v\n",
         worst, worstc);
  CHECK_TRUE(worst < 2e-3 && worstc < 2e-3, "fraction and depth %.3g, centroid %.3g", worst,
             worstc);
  double hv;
  CHECK_TRUE(lh_surface_fraction(1, 0.03, 0.02, 0, 1, &hv, NULL, NULL) == 1 &&
                 lh_surface_fraction(-1, 0.03, 0.02, 0, 1, &hv, NULL, NULL) == 0 &&
                 lh_surface_fraction(0, 0.03, 0.02, 0, 1, &hv, NULL, NULL) == 0.5,
             "all in, all out, half");
}

/* the head's height (m) */
static double head_z(void) {
  double p[3];
  lh_head_pose(m, d, p, NULL, NULL);
  return p[2];
}

/* n steps of dt; 0 or the status */
static int steps_of(long n, double dt) {
  for (long i = 0; i < n; i++) {
    const int st = lh_step(m, d, dt);
    if (st) return st;
  }
  return 0;
}

/* lighter than water (rho V = m / 0.3), released 3 cm above the surface: falls in, its heave
 * decays, and it floats level at the draft where f(x) = 0.3 */
static void test_float(void) {
  const double frac = 0.3, zs = -0.05, ab = 0.02;
  chain(&m, 2, LH_HYDRO_ALL);
  buoyant(m, frac);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_surface(m, 1, zs, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(lh_model_is_3d(m), "a surface runs the 3-D path");
  /* Archimedes: x = dep / a_b with f(x) = frac (bisection on the closed form) */
  double lo = -1, hi = 1;
  for (int i = 0; i < 100; i++) {
    const double x = 0.5 * (lo + hi);
    if (lh_surface_fraction(x, 1, 1, 0, 1, NULL, NULL, NULL) < frac)
      lo = x;
    else
      hi = x;
  }
  const double zeq = zs - 0.5 * (lo + hi) * ab;
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  const double dt = 1e-3;
  double zmin = 1, amp[3] = {0, 0, 0}, zmean = 0, zfall = 0, fmean = 0;
  int nmean = 0;
  for (int i = 1; i <= 30000; i++) {
    CHECK_TRUE(lh_step(m, d, dt) == LH_OK, "step: %s", d->msg);
    const double z = head_z(), t = i * dt;
    zmin = fmin(zmin, z);
    if (i == 50) zfall = z; /* 0.05 s: still in the air (the bottom reaches the water at 0.078 s) */
    const int w = t <= 2 ? 0 : t > 10 && t <= 12 ? 1 : t > 28 ? 2 : -1;
    if (w >= 0) amp[w] = fmax(amp[w], fabs(z - zeq));
    if (t > 28) {
      lhObs o;
      CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "observe: %s", d->msg);
      zmean += z, fmean += o.immersed_fraction, nmean++;
    }
  }
  zmean /= nmean;
  printf("floating: fell to %.4g m (surface %.4g m); heave amplitude %.3g, %.3g, %.3g m; "
         "mean height %.7g m, Archimedes %.7g m\n",
         zmin, zs, amp[0], amp[1], amp[2], zmean, zeq);
  CHECK_TRUE(zmin < zs, "it falls into the water (lowest %.4g m)", zmin);
  printf("in the air: z(0.05 s) = %.15g m, free fall %.15g m\n", zfall,
         -0.5 * m->gravity * 0.05 * 0.05);
  CHECK_NEAR(zfall, -0.5 * m->gravity * 0.05 * 0.05, 1e-14, 1e-12, "above water only gravity");
  CHECK_TRUE(amp[1] < 0.5 * amp[0] && amp[2] < 0.5 * amp[1], "heave decays: %.3g %.3g %.3g", amp[0],
             amp[1], amp[2]);
  CHECK_NEAR(zmean, zeq, 1e-3 * 2 * ab, 0, "floats at Archimedes' draft (1e-3 of the height)");
  double ypr[3];
  lh_head_pose(m, d, NULL, NULL, ypr);
  /* (the pitch: a slow Munk-moment oscillation of the drift the caudal term's axial force starts)
   */
  CHECK_TRUE(fabs(ypr[1]) < 2e-3 && fabs(ypr[2]) < 1e-9, "level: pitch %g roll %g", ypr[1], ypr[2]);
  /* lhObs.immersed_fraction (swim --json's): floating, the displaced part of the volume is
   * rho_body / rho_water = frac (Archimedes); its mean over 28-30 s (the heave of 1.8e-4 m still
   * moves it by 1.5e-3, and quadratic drag damps it slowly), and the final value of a body
   * released at rest at the draft (5 s) */
  fmean /= nmean;
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  d->q[2] = zeq;
  CHECK_TRUE(steps_of(5000, dt) == 0, "at the draft: %s", d->msg);
  lhObs o;
  CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "observe: %s", d->msg);
  printf("floating: immersed fraction %.7f (mean over 28-30 s), %.7f (released at the draft, "
         "5 s), rho_body / rho_water %.7f\n",
         fmean, o.immersed_fraction, frac);
  CHECK_NEAR(fmean, frac, 1e-3, 0, "mean immersed fraction = rho_body / rho_water");
  CHECK_NEAR(o.immersed_fraction, frac, 1e-3, 0, "immersed fraction = rho_body / rho_water");
  CHECK_TRUE(o.ground_normal == 0 && o.ground_friction == 0, "no ground: no contact force");
}

/* heavier (rho V = 0.8 m) and deep under the surface: the sinking of test_3d in closed form,
 * (sum m + sum mu_b l) z'' = -(sum m - rho sum V) g */
static void test_sink(void) {
  chain(&m, 1, LH_HYDRO_REACTIVE);
  buoyant(m, 1 / 0.8);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_surface(m, 1, 1.0, err, sizeof(err)) == LH_OK, "%s", err);
  double M = 0, W = 0, Ma = 0;
  for (int j = 0; j <= m->njnt; j++) {
    M += m->body_mass[j];
    W += (m->body_mass[j] - m->rho_f * m->body_volume[j]) * m->gravity;
    Ma += m->cm * m->rho_f * M_PI * 0.03 * 0.03 * m->body_length[j];
  }
  const double a = W / (M + Ma);
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  for (int i = 0; i < 1000; i++) lh_step(m, d, 1e-3);
  printf("sinking under a surface: z(1 s) = %.12g m, closed form %.12g m\n", head_z(), -0.5 * a);
  CHECK_NEAR(head_z(), -0.5 * a, 0, 1e-9, "submerged: sinks as without a surface");
  lhObs o;
  CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "observe: %s", d->msg);
  CHECK_NEAR(o.immersed_fraction, 1, 1e-12, 0, "submerged: immersed fraction 1");
  /* released astride the surface (centre 1 cm below it): once its top is under, it accelerates
   * at a again */
  CHECK_TRUE(lh_model_set_surface(m, 1, 0.01, err, sizeof(err)) == LH_OK, "%s", err);
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  double t1 = -1, v1 = 0, t2 = -1, v2 = 0, a0 = 0;
  for (int i = 1; i <= 3000 && t2 < 0; i++) {
    lh_step(m, d, 1e-3);
    double R[9];
    lh_quat_to_rot(d->q + 3, R);
    const double* V = d->q + LH_Q3_TWIST;
    const double vz = R[6] * V[0] + R[7] * V[1] + R[8] * V[2];
    if (i == 50) a0 = vz / 0.05;
    if (t1 < 0 && head_z() < 0.01 - 0.02 - 0.005)
      t1 = d->time, v1 = vz;
    else if (t1 >= 0 && d->time >= t1 + 0.3)
      t2 = d->time, v2 = vz;
  }
  const double a12 = (v2 - v1) / (t2 - t1);
  printf("sinking from the surface: mean acceleration %.4g m/s^2 in the first 0.05 s, %.12g m/s^2 "
         "submerged (closed form %.12g)\n",
         a0, a12, -a);
  CHECK_TRUE(t2 > 0, "it goes under");
  /* (there 80 % immersed: less buoyancy, less added mass) */
  CHECK_TRUE(-a0 > 1.2 * a, "astride the surface it sinks faster (%.3g m/s^2)", a0);
  CHECK_NEAR(a12, -a, 0, 1e-9, "under the surface: the sinking without one");
}

/* a passive chain (free joints) released tilted and rolling across the surface: E = kinetic
 * (rigid + phi M_a) + weight + buoyancy potential; conserved (ideal fluid) or never growing
 * (drag) */
static double energy_run(int hydro, double dt, double* worst_up, double* E0, double* K0) {
  chain(&m, 3, hydro);
  buoyant(m, 0.5);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_surface(m, 1, 0.005, err, sizeof(err)) == LH_OK, "%s", err);
  lh_data_reset(m, d, NULL);
  d->ctrl_mode = LH_CTRL_TORQUE;
  const double th = 0.25; /* rolled 0.5 rad about x, then pitched */
  d->q[3] = cos(th), d->q[4] = sin(th) * 0.8, d->q[5] = sin(th) * 0.6;
  d->q[LH_Q3_TWIST + 2] = -0.3, d->q[LH_Q3_TWIST + 3] = 2, d->q[LH_Q3_TWIST + 4] = -1;
  double qd[TM_MAXSTATE], tw[6];
  memcpy(tw, d->q + LH_Q3_TWIST, sizeof(tw)); /* K0: E less E at rest */
  memset(d->q + LH_Q3_TWIST, 0, sizeof(tw));
  lh_forward(m, d, 0, d->q, qd);
  const double Erest = lh_surface_energy(m, d);
  memcpy(d->q + LH_Q3_TWIST, tw, sizeof(tw));
  CHECK_TRUE(lh_forward(m, d, 0, d->q, qd) == LH_OK, "forward");
  double E = lh_surface_energy(m, d);
  *E0 = E, *worst_up = 0, *K0 = E - Erest;
  lhObs o; /* the observation's kinetic energy is the immersed one */
  CHECK_TRUE(lh_observe(m, d, &o) == LH_OK, "observe");
  CHECK_NEAR(o.kinetic, *K0, 1e-12, 1e-9, "lh_observe's kinetic energy with a surface");
  for (int i = 0; i < (int)(2 / dt + 0.5); i++) {
    CHECK_TRUE(lh_step(m, d, dt) == LH_OK, "step: %s", d->msg);
    lh_forward(m, d, d->time, d->q, qd);
    const double En = lh_surface_energy(m, d);
    *worst_up = fmax(*worst_up, En - E);
    E = En;
  }
  return E;
}

static void test_energy(void) {
  double up, E0, K0;
  /* (without the Lagrangian terms of the added mass: -0.165 J in the ideal fluid and rises of
   * 4.5e-4 J in a step with drag, dt 5e-4 s) */
  const double E1 = energy_run(LH_HYDRO_REACTIVE, 2.5e-4, &up, &E0, &K0);
  printf("ideal fluid, 2 s across the surface: E %.9g -> %.9g J (kinetic at the start %.4g J)\n",
         E0, E1, K0);
  CHECK_TRUE(K0 > 0.01, "it moves (kinetic energy %.3g J)", K0);
  CHECK_TRUE(fabs(E1 - E0) < 1e-3 * K0, "conserved in an ideal fluid: %.3g J of %.3g J",
             fabs(E1 - E0), K0);
  const double E2 = energy_run(LH_HYDRO_ALL, 2.5e-4, &up, &E0, &K0);
  printf("with drag: E %.9g -> %.9g J, largest rise in a step %.3g J\n", E0, E2, up);
  CHECK_TRUE(E2 < E0 - 0.5 * K0, "drag dissipates: %.6g -> %.6g J", E0, E2);
  CHECK_TRUE(up < 1e-4 * K0,
             "never grows (to the integrator's error): the largest rise in a "
             "step %.3g J of %.3g J",
             up, K0);
}

static void test_key(void) {
  chain(&m, 2, LH_HYDRO_ALL);
  CHECK_TRUE(!lh_model_is_3d(m) && !lh_model_get_surface(m, NULL), "no surface by default");
  char err[LH_ERRLEN];
  lhModel* m0 = NULL;
  tm_copy(&m0, m);
  CHECK_TRUE(lh_model_set_surface(m, 1, 2e4, err, sizeof(err)) == LH_ERR_MODEL &&
                 strstr(err, "surface_z") && !lh_model_get_surface(m, NULL),
             "out of bounds refused: %s", err);
  CHECK_TRUE(lh_model_set_surface(m, 1, NAN, err, sizeof(err)) == LH_ERR_MODEL, "NaN refused: %s",
             err);
  CHECK_TRUE(lh_model_set_surface(m, 2, 0, err, sizeof(err)) == LH_ERR_ARG, "has 2 refused");
  CHECK_TRUE(lh_model_set_surface(m, 1, 0.25, err, sizeof(err)) == LH_OK, "%s", err);
  double z;
  CHECK_TRUE(lh_model_get_surface(m, &z) && z == 0.25 && lh_model_is_3d(m), "set: %g", z);
  /* the file: written, read back the same */
  char* js = lh_model_to_json(m);
  CHECK_TRUE(js && strstr(js, "\"surface_z\""), "written as environment.surface_z");
  lhModel* m2 = NULL;
  if (js) {
    CHECK_TRUE(tm_load_json(&m2, js, strlen(js), "back", err, sizeof(err)) == LH_OK, "%s", err);
    CHECK_TRUE(m2 && lh_model_get_surface(m2, &z) && z == 0.25, "read back");
    lh_free(js);
  }
  CHECK_TRUE(lh_model_set_surface(m, 0, 0, err, sizeof(err)) == LH_OK &&
                 !lh_model_get_surface(m, NULL) && !lh_model_is_3d(m),
             "removed: planar again");
  js = lh_model_to_json(m);
  CHECK_TRUE(js && !strstr(js, "surface_z"), "no surface: not written: %s", js ? js : "");
  if (js) lh_free(js);
  (void)m0;
  lh_model_free(m0);
  lh_model_free(m2);
}

int main(int argc, char** argv) {
  (void)argc, (void)argv;
  d = tm_data_big();
  test_key();
  test_fraction();
  test_sink();
  test_float();
  test_energy();
  lh_model_free(m);
  lh_data_free(d);
  return check_summary("test_surface");
}
