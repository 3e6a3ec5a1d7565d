/* SPDX-License-Identifier: MIT */
/* Dormand-Prince 5(4) on a 3-D model (docs/3d.md, State and integrator): the Munthe-Kaas
 * construction on the head orientation. Fixed-step DP5 is fifth order on a smooth 3-D swim (yaw
 * and pitch waves, a pitch offset: the head turns about a moving axis); the dense output keeps
 * the quaternion unit and follows RK4's samples; the depth rate of the diving eel within 1e-4 of
 * RK4 at 5e-4 s with at most a third of its evaluations; lh_step_adaptive steps a 3-D model. */
#include "check.h"
#include "internal.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"
#include "dp54_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static lhModel* m;
static lhData *d, *d2;

static void load_eel(const char* src) {
  char path[1024], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
}

/* The smooth swim: drag off (its |v| v is not smooth), a ramped start, a pitch wave and offset
 * beside the yaw wave: the head's rotation axis moves (pitch, yaw and the roll they couple). */
static lhGait smooth_gait(void) {
  lh_model_set_hydro(m, LH_HYDRO_REACTIVE | LH_HYDRO_CAUDAL, NULL, 0);
  lhGait g = m->gait;
  g.ramp = 0.5;
  g.pitch_amp = 8 * M_PI / 180;
  g.pitch_waves = 0.7;
  g.pitch_offset = 3 * M_PI / 180;
  return g;
}

static void test_order(const char* src) {
  load_eel(src);
  lhGait g = smooth_gait();
  const double T = 1.0;
  tm_dp5_fixed(m, d2, &g, T, 1.25e-4);
  double ref[TM_MAXSTATE], err[3];
  memcpy(ref, d2->q, sizeof(ref));
  const double hs[3] = {2e-3, 1e-3, 5e-4};
  for (int i = 0; i < 3; i++) {
    tm_dp5_fixed(m, d, &g, T, hs[i]);
    err[i] = tm_maxdiff(d->q, ref, d->nq);
  }
  const double p1 = log2(err[0] / err[1]), p2 = log2(err[1] / err[2]);
  printf(
      "  3-D DP5 fixed-step errors %.3g %.3g %.3g, observed orders %.2f %.2f (pitch %.3f rad, "
      "roll %.3g rad at 1 s)\n",
      err[0], err[1], err[2], p1, p2, asin(2 * (ref[3] * ref[5] - ref[4] * ref[6])),
      atan2(2 * (ref[3] * ref[4] + ref[5] * ref[6]), 1 - 2 * (ref[4] * ref[4] + ref[5] * ref[5])));
  CHECK_TRUE(p1 > 4.5 && p1 < 5.8, "3-D DP5 observed order %.2f (h 2e-3 -> 1e-3)", p1);
  CHECK_TRUE(p2 > 4.5 && p2 < 5.8, "3-D DP5 observed order %.2f (h 1e-3 -> 5e-4)", p2);
  const double nq = ref[3] * ref[3] + ref[4] * ref[4] + ref[5] * ref[5] + ref[6] * ref[6];
  CHECK_NEAR(nq, 1, 1e-14, 0, "unit quaternion after the fixed steps");
}

/* Dense output: at every sample the quaternion is unit and the head pose follows RK4's at 1.25e-4
 * s within the tolerance's reach */
static double rk_z[16001], rk_q[16001][4];
static long nrec;
static int rec_rk(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  (void)user, (void)mm, (void)o;
  if (nrec < 16001) {
    rk_z[nrec] = dd->q[2];
    memcpy(rk_q[nrec], dd->q + 3, sizeof(rk_q[0]));
  }
  nrec++;
  return 0;
}
static double dz_max, dq_max, norm_max;
static int rec_dp(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  (void)user, (void)mm, (void)o;
  if (nrec < 16001) {
    dz_max = fmax(dz_max, fabs(dd->q[2] - rk_z[nrec]));
    dq_max = fmax(dq_max, tm_maxdiff(dd->q + 3, rk_q[nrec], 4));
    const double* q = dd->q + 3;
    norm_max = fmax(norm_max, fabs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1));
  }
  nrec++;
  return 0;
}

static void test_dense(const char* src) {
  load_eel(src);
  lhGait g = m->gait;
  g.pitch_offset = M_PI / 180;
  g.pitch_amp = 5 * M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 4;
  o.dt = 1.25e-4;
  o.every = 2; /* samples every 2.5e-4 s */
  o.on_sample = rec_rk;
  lhResult r;
  nrec = 0;
  CHECK_TRUE(lh_run(m, d, &g, &o, &r) == LH_OK, "RK4: %s", d->msg);
  o.dt = 2.5e-4, o.every = 1;
  o.integrator = LH_INT_DP54;
  o.rtol = 1e-6, o.atol = 1e-8;
  o.on_sample = rec_dp;
  nrec = 0, dz_max = dq_max = norm_max = 0;
  CHECK_TRUE(lh_run(m, d2, &g, &o, &r) == LH_OK, "DP54: %s", d2->msg);
  CHECK_TRUE(nrec == 16001, "16001 samples: %ld", nrec);
  printf("  3-D dense output (rtol 1e-6) vs RK4 at 1.25e-4 s, every 0.25 ms over 4 s: z %.2g m, "
         "quaternion %.2g, | |q|^2 - 1 | %.2g; %ld steps\n",
         dz_max, dq_max, norm_max, r.steps);
  CHECK_TRUE(dz_max < 1e-6 && dq_max < 1e-6, "dense samples: z %.3g m, q %.3g", dz_max, dq_max);
  CHECK_TRUE(norm_max < 1e-14, "dense quaternions unit: %.3g", norm_max);
  CHECK_TRUE(4 * r.steps < nrec, "most samples inside steps (dense output): %ld steps", r.steps);
}

/* The diving eel's depth rate over the last period of 10 s */
static double vz_last;
static void on_period(void* user, const lhPeriodStat* s) {
  (void)user;
  vz_last = s->vz;
}

static void test_target(const char* src) {
  load_eel(src);
  lhGait g = m->gait;
  g.pitch_offset = M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.on_period = on_period;
  lhResult rk, dp;
  CHECK_TRUE(lh_run(m, d, &g, &o, &rk) == LH_OK, "RK4: %s", d->msg);
  const double vz_rk = vz_last;
  o.integrator = LH_INT_DP54;
  o.rtol = 5e-3, o.atol = 3e-5;
  CHECK_TRUE(lh_run(m, d2, &g, &o, &dp) == LH_OK, "DP54: %s", d2->msg);
  const double vz_dp = vz_last, rel = fabs(vz_dp - vz_rk) / fabs(vz_rk);
  printf("  eel3d, pitch offset 1 deg, 10 s: depth rate RK4 %.8f m/s (%ld evaluations), DP54 "
         "(rtol 5e-3, atol 3e-5) %.8f m/s (%ld evaluations, %.3f of RK4's; %ld steps, %ld "
         "rejected): %.2g relative\n",
         vz_rk, rk.rhs_evals, vz_dp, dp.rhs_evals, (double)dp.rhs_evals / rk.rhs_evals, dp.steps,
         dp.rejected, rel);
  CHECK_TRUE(vz_rk < -0.2, "the eel dives: %g m/s", vz_rk);
  CHECK_TRUE(rel < 1e-4, "DP54's depth rate within 1e-4 of RK4's: %.3g", rel);
  CHECK_TRUE(3 * dp.rhs_evals <= rk.rhs_evals, "DP54 evaluations %ld <= RK4's / 3 (%ld)",
             dp.rhs_evals, rk.rhs_evals / 3);
  CHECK_TRUE(fabs(dp.yaw - rk.yaw) < 1e-3 && dp.periods == rk.periods,
             "the yaw from the quaternion: %g %g", dp.yaw, rk.yaw);
  o.rtol = LH_DP54_RTOL, o.atol = LH_DP54_ATOL;
  CHECK_TRUE(lh_run(m, d2, &g, &o, &dp) == LH_OK, "DP54 defaults: %s", d2->msg);
  const double rel2 = fabs(vz_last - vz_rk) / fabs(vz_rk);
  printf("  defaults (rtol %g, atol %g): %ld evaluations (%.3f of RK4's), %.2g relative\n", o.rtol,
         o.atol, dp.rhs_evals, (double)dp.rhs_evals / rk.rhs_evals, rel2);
  CHECK_TRUE(rel2 < 2e-5, "DP54 at the defaults: %.3g", rel2);
}

/* lh_step_adaptive on a 3-D model: one accepted step a call, the quaternion unit */
static void test_step_adaptive(const char* src) {
  load_eel(src);
  lhGait g = m->gait;
  g.pitch_offset = M_PI / 180;
  CHECK_TRUE(lh_data_reset(m, d, &g) == LH_OK, "%s", d->msg);
  lhAdaptive a = lh_adaptive_default();
  int st = LH_OK;
  while (st == LH_OK && d->time < 2) {
    a.h_max = 2 - d->time;
    st = lh_step_adaptive(m, d, &a);
  }
  CHECK_TRUE(st == LH_OK && d->time == 2, "lh_step_adaptive to 2 s: %s", d->msg);
  const double* q = d->q + 3;
  CHECK_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1, 1e-14, 0, "unit q");
  CHECK_TRUE(a.steps > 10 && d->q[0] < -0.1, "%ld steps, x = %g m", a.steps, d->q[0]);
}

int main(int argc, char** argv) {
  const char* src = argc > 1 ? argv[1] : ".";
  d = tm_data_big();
  d2 = tm_data_big();
  test_order(src);
  test_dense(src);
  test_target(src);
  test_step_adaptive(src);
  lh_model_free(m);
  lh_data_free(d);
  lh_data_free(d2);
  return check_summary("test_3d_adaptive");
}
