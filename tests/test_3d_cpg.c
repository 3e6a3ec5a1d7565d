/* SPDX-License-Identifier: MIT */
/* The CPG (23) for every motor (docs/3d.md, CPG for every motor): with lhGait.cpg_axes each axis
 * law has its own chain; its amplitudes converge to D^l,r = (A +- offset) / 2, neighbouring
 * motors of a law lock at its phase lag, the yaw chain at 2 pi k / M_y; a CPG pitch offset dives
 * as the law's does; the ideal servo follows the per-axis CPG exactly; the model file keeps it. */
#include "check.h"
#include "internal.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static lhModel* m;
static lhData* d;
static char src[1024];

static void load_eel(void) {
  char path[1100], err[LH_ERRLEN];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", src);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s", err);
}

static double wrap(double a) {
  return a - 2 * M_PI * floor(a / (2 * M_PI) + 0.5);
}

/* the steady chains: amplitudes and phase lags after 12 s */
static void test_chains(void) {
  load_eel();
  lhGait g = m->gait;
  g.cpg = 1, g.cpg_axes = 1;
  g.cpg_pitch_amp = 4 * M_PI / 180, g.cpg_pitch_lag = 40 * M_PI / 180;
  g.cpg_pitch_offset = 1.5 * M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 12;
  lhResult r;
  CHECK_TRUE(lh_run(m, d, &g, &o, &r) == LH_OK, "run: %s", d->msg);
  const int M = m->nmotor;
  const double* phi = d->q + LH_Q3_SHIFT + lh_q_cpg(m);
  const double* th = phi + 2 * M;
  int nb[6 * 64];
  double lag[3], D[3][2];
  lh_cpg_axes(m, &g, nb, lag, D);
  int my = 0, mp = 0;
  double eamp = 0, elag = 0;
  for (int i = 0; i < M; i++) {
    const int L = nb[3 * i];
    my += L == 0, mp += L == 1;
    for (int side = 0; side < 2; side++) eamp = fmax(eamp, fabs(th[2 * i + side] - D[L][side]));
    if (nb[3 * i + 1] >= 0) /* phi_head - phi_i = psi_L */
      elag = fmax(elag, fabs(wrap(phi[2 * nb[3 * i + 1]] - phi[2 * i] - lag[L])));
  }
  CHECK_TRUE(my == 6 && mp == 6, "eel3d: 6 yaw and 6 pitch motors (%d, %d)", my, mp);
  CHECK_NEAR(D[1][0], (g.cpg_pitch_amp + g.cpg_pitch_offset) / 2, 0, 0, "D^l pitch");
  CHECK_NEAR(D[1][1], (g.cpg_pitch_amp - g.cpg_pitch_offset) / 2, 0, 0, "D^r pitch");
  CHECK_NEAR(lag[0], 2 * M_PI * g.waves / 6, 1e-15, 0, "yaw lag 2 pi k / M_y");
  CHECK_TRUE(eamp < 1e-8, "amplitudes at their set points: %.3g rad", eamp);
  CHECK_TRUE(elag < 1e-6, "neighbours locked at the lags: %.3g rad", elag);
  printf("  per-axis CPG after 12 s: amplitudes %.2g rad, lags %.2g rad from their set points\n",
         eamp, elag);
}

/* a CPG pitch offset of 1 deg dives as the law's pitch offset of 1 deg (the same bend, reached
 * through the CPG's amplitude dynamics), and the mirror image climbs */
static double vz_last;
static void on_period(void* user, const lhPeriodStat* s) {
  (void)user;
  vz_last = s->vz;
}
static void test_dive(void) {
  load_eel();
  lhRunOpts o = lh_run_opts_default();
  o.duration = 20;
  o.on_period = on_period;
  lhResult r;
  lhGait law = m->gait;
  law.pitch_offset = M_PI / 180;
  CHECK_TRUE(lh_run(m, d, &law, &o, &r) == LH_OK, "law: %s", d->msg);
  const double vlaw = vz_last;
  lhGait cpg = m->gait;
  cpg.cpg = 1, cpg.cpg_axes = 1, cpg.cpg_pitch_offset = M_PI / 180;
  CHECK_TRUE(lh_run(m, d, &cpg, &o, &r) == LH_OK, "cpg: %s", d->msg);
  const double vcpg = vz_last;
  cpg.cpg_pitch_offset = -M_PI / 180;
  CHECK_TRUE(lh_run(m, d, &cpg, &o, &r) == LH_OK, "cpg climb: %s", d->msg);
  const double vup = vz_last;
  cpg.cpg_pitch_offset = 0;
  CHECK_TRUE(lh_run(m, d, &cpg, &o, &r) == LH_OK, "cpg level: %s", d->msg);
  const double vlevel = vz_last;
  printf("  depth rate after 20 s: law offset 1 deg %.5f m/s, CPG offset 1 deg %.5f, -1 deg "
         "%.5f, 0: %.2g m/s\n",
         vlaw, vcpg, vup, vlevel);
  CHECK_TRUE(vcpg < -0.1 && fabs(vcpg - vlaw) < 0.01 * fabs(vlaw), "CPG dive = law dive: %g %g",
             vcpg, vlaw);
  CHECK_NEAR(vup, -vcpg, 1e-9, 1e-9, "the climb mirrors the dive");
  CHECK_TRUE(fabs(vlevel) < 1e-9, "no offset: level (%g m/s)", vlevel);
  /* the single chain (cpg_axes = 0, as before) drives the pitch motors with the yaw amplitude */
  cpg.cpg_axes = 0, cpg.cpg_pitch_offset = 0;
  CHECK_TRUE(lh_run(m, d, &cpg, &o, &r) == LH_OK, "one chain: %s", d->msg);
  const int M = m->nmotor;
  const double* th = d->q + LH_Q3_SHIFT + lh_q_cpg(m) + 2 * M;
  double e = 0;
  for (int i = 0; i < M; i++) e = fmax(e, fabs(th[2 * i] + th[2 * i + 1] - cpg.amp));
  CHECK_TRUE(e < 1e-8, "one chain: every motor at the yaw amplitude (%.3g rad)", e);
}

/* the ideal servo on the per-axis CPG: every motor on its set point */
static double dev_max;
static int on_sample(void* user, const lhModel* mm, const lhData* dd, const lhObs* ob) {
  (void)user, (void)ob;
  for (int j = 1; j <= mm->njnt; j++)
    if (mm->jnt_motor[j])
      dev_max = fmax(dev_max, fabs(dd->q[LH_Q3_R + j - 1] - dd->rd[mm->jnt_motor[j]]));
  return 0;
}
static void test_ideal(void) {
  load_eel();
  lhGait g = m->gait;
  g.cpg = 1, g.cpg_axes = 1, g.cpg_pitch_amp = 5 * M_PI / 180, g.cpg_pitch_lag = 0.5;
  g.cpg_pitch_offset = M_PI / 180;
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  o.servo = LH_SERVO_IDEAL;
  o.on_sample = on_sample;
  lhResult r;
  dev_max = 0;
  CHECK_TRUE(lh_run(m, d, &g, &o, &r) == LH_OK, "ideal: %s", d->msg);
  printf("  ideal servo on the per-axis CPG, 3 s: |r - r_d| <= %.2g rad\n", dev_max);
  CHECK_TRUE(dev_max < 1e-9, "ideal servo, per-axis CPG: %.3g rad", dev_max);
}

/* checks and the model file */
static void test_file(void) {
  char err[LH_ERRLEN];
  lhGait g = lh_gait_default();
  lhModelFault f;
  g.cpg_pitch_offset = 0.01;
  CHECK_TRUE(lh_gait_validate(&g, &f) && !strcmp(f.field, "gait.cpg_pitch_offset"),
             "a per-axis value without cpg_axes: %s", f.msg);
  g.cpg_axes = 1;
  CHECK_TRUE(!lh_gait_validate(&g, &f), "with cpg_axes: ok");
  g.cpg_pitch_amp = 3.2;
  CHECK_TRUE(lh_gait_validate(&g, &f) && !strcmp(f.field, "gait.cpg_pitch_offset"),
             "|A| + |offset| >= pi: %s", f.msg);
  g.cpg_pitch_amp = 0, g.cpg_roll_lag = NAN;
  CHECK_TRUE(lh_gait_validate(&g, &f) && !strcmp(f.field, "gait.cpg_roll_lag"), "NaN: %s", f.msg);
  g.cpg_roll_lag = 0;
  tm_amphibot3(&m);
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "pitch"),
             "a pitch chain without pitch motors: %s", err);
  g.cpg_pitch_offset = 0; /* cpg_axes with every value 0 on a planar model: one chain only */
  CHECK_TRUE(lh_gait_model_check(m, &g, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "cpg_axes"),
             "cpg_axes on a model without pitch or roll motors: %s", err);
  load_eel();
  char* js = lh_model_to_json(m);
  CHECK_TRUE(js && !strstr(js, "cpg_pitch"), "eel3d written without the per-axis keys");
  /* a file with one per-axis key: cpg_axes, the six written back, the same gait bitwise */
  const char* at = js ? strstr(js, "\"gait\": {") : NULL;
  CHECK_TRUE(at != NULL, "gait group");
  if (!at) return;
  size_t n = strlen(js) + 64, pre = (size_t)(at - js) + strlen("\"gait\": {");
  char* j2 = malloc(n);
  snprintf(j2, n, "%.*s\"cpg_pitch_offset_deg\": 1, %s", (int)pre, js, js + pre);
  lhModel* m2 = NULL;
  CHECK_TRUE(lh_model_load_json(j2, strlen(j2), "cpg.json", &m2, err, sizeof(err)) == LH_OK, "%s",
             err);
  if (m2) {
    CHECK_TRUE(m2->gait.cpg_axes == 1 && m2->gait.cpg_pitch_offset == M_PI / 180,
               "cpg_axes from the key");
    char* j3 = lh_model_to_json(m2);
    CHECK_TRUE(j3 && strstr(j3, "\"cpg_pitch_amplitude_deg\": 0") &&
                   strstr(j3, "\"cpg_pitch_lag_deg\": 0") && !strstr(j3, "cpg_roll") &&
                   strstr(j3, "\"cpg_pitch_offset_deg\": 1"),
               "the pitch chain's three keys written (no roll motor): %s",
               j3 ? strstr(j3, "\"gait\"") : "");
    lhModel* m3 = NULL;
    CHECK_TRUE(j3 && lh_model_load_json(j3, strlen(j3), "cpg3.json", &m3, err, sizeof(err)) == 0,
               "%s", err);
    if (m3) CHECK_TRUE(!memcmp(&m3->gait, &m2->gait, sizeof(lhGait)), "round trip bitwise");
    lh_model_free(m3);
    lh_free(j3);
  }
  lh_model_free(m2);
  free(j2);
  lh_free(js);
}

int main(int argc, char** argv) {
  snprintf(src, sizeof(src), "%s", argc > 1 ? argv[1] : ".");
  d = tm_data_big();
  test_chains();
  test_dive();
  test_ideal();
  test_file();
  lh_model_free(m);
  lh_data_free(d);
  return check_summary("test_3d_cpg");
}
