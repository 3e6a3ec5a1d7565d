/* SPDX-License-Identifier: MIT */
/* Batched runs (lh_run_batch) against the scalar run (lh_run_experiment), bit for bit: every
 * field of every result, for gaits that cruise, turn, ramp, use the CPG, stop at a distance, are
 * refused by the step check, or diverge; for partial batches; for every shipped model and for the
 * exact drag integrals; and a whole sweep (lh_sweep batches its gaits) against scalar runs.
 * Prints how many lanes were compared. */
#include "check.h"
#include "chain_model.h"
#include "lighthill/experiments.h"
#include "lighthill/io.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static lhData* d;
static lhBatch* B;
static long lanes;

/* Compare the batch of gaits g[0..n) with scalar runs. */
static void compare(const lhModel* m, const lhGait* g, int n, const lhRunOpts* o,
                    const char* what) {
  lhExpResult rb[LH_BATCH_WIDTH], rs;
  int st = lh_run_batch(m, B, g, n, o, rb);
  CHECK_TRUE(st == LH_OK, "%s: lh_run_batch status %d", what, st);
  for (int i = 0; i < n; i++) {
    memset(&rs, 0, sizeof(rs));
    lh_run_experiment(m, d, &g[i], o, NULL, NULL, &rs);
    int same = !memcmp(&rb[i], &rs, sizeof(rs));
    CHECK_TRUE(same,
               "%s, lane %d (nu %g, A %g, k %g, alpha %g): batch speed %.17g status %d t %.17g, "
               "scalar speed %.17g status %d t %.17g",
               what, i, g[i].freq, g[i].amp, g[i].waves, g[i].turn, rb[i].res.speed,
               rb[i].res.status, rb[i].res.t_end, rs.res.speed, rs.res.status, rs.res.t_end);
    if (rs.res.status != LH_OK && rs.res.status != LH_ERR_ARG)
      CHECK_TRUE(!strcmp(lh_batch_lane(B, i)->msg, d->msg), "%s, lane %d: msg '%s' vs '%s'", what,
                 i, lh_batch_lane(B, i)->msg, d->msg);
    lanes++;
  }
}

static lhGait gait(double freq, double amp_deg, double waves, double turn) {
  lhGait g = lh_gait_default();
  g.freq = freq;
  g.amp = amp_deg * M_PI / 180;
  g.waves = waves;
  g.turn = turn;
  return g;
}

static void test_gaits(const lhModel* m, const char* name) {
  char what[128];
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  lhGait g[4] = {gait(1, 25, 0.5, 0), gait(0.6, 35, 1, 0.2), gait(0.8, 45, 1.5, -0.3),
                 gait(0.4, 30, 0.75, 0.1)};
  snprintf(what, sizeof(what), "%s: four law gaits", name);
  compare(m, g, 4, &o, what);
  g[1].ramp = 1.5; /* smooth start */
  snprintf(what, sizeof(what), "%s: with a ramp", name);
  compare(m, g, 4, &o, what);
  for (int i = 0; i < 4; i++) g[i].cpg = 1;
  snprintf(what, sizeof(what), "%s: CPG", name);
  compare(m, g, 4, &o, what);
  for (int i = 0; i < 4; i++) g[i].cpg = 0;
  o.stop_distance = 0.4; /* lanes stop at different steps */
  snprintf(what, sizeof(what), "%s: stop distance", name);
  compare(m, g, 4, &o, what);
  o.stop_distance = 0;
  g[2].freq = 1000; /* refused: 2 steps a period */
  snprintf(what, sizeof(what), "%s: a refused gait", name);
  compare(m, g, 3, &o, what);
  o.duration = 0.7; /* no full period */
  snprintf(what, sizeof(what), "%s: short runs, one lane", name);
  compare(m, g, 1, &o, what);
}

static void test_divergence(void) {
  lhModel* m = NULL;
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  m->cd = 100; /* stiff drag: 5 ms steps blow up, at times that depend on the gait */
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  lhRunOpts o = lh_run_opts_default();
  o.duration = 1;
  o.dt = 5e-3;
  lhGait g[4] = {gait(1, 25, 0.5, 0), gait(2, 10, 1, 0), gait(0.5, 45, 1.5, 0.3),
                 gait(1.5, 5, 0.5, 0)};
  compare(m, g, 4, &o, "divergence");
  lh_model_free(m);
}

/* A sweep (lh_sweep runs batches) equals scalar runs, for 1 and 2 threads. */
static void test_sweep(const lhModel* m) {
  enum { N = 11 };
  lhGait g[N];
  for (int i = 0; i < N; i++) g[i] = gait(0.4 + 0.1 * i, 20 + 2 * i, 0.5 + 0.1 * i, i % 3 * 0.1);
  lhRunOpts o = lh_run_opts_default();
  o.duration = 2;
  o.stop_distance = 0.6;
  lhExpResult r1[N], r2[N], rs;
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_sweep(m, g, N, &o, 1, r1, NULL, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(lh_sweep(m, g, N, &o, 2, r2, NULL, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  for (int i = 0; i < N; i++) {
    memset(&rs, 0, sizeof(rs));
    lh_run_experiment(m, d, &g[i], &o, NULL, NULL, &rs);
    CHECK_TRUE(!memcmp(&r1[i], &rs, sizeof(rs)) && !memcmp(&r2[i], &rs, sizeof(rs)),
               "sweep cell %d: 1 thread %.17g, 2 threads %.17g, scalar %.17g", i, r1[i].res.speed,
               r2[i].res.speed, rs.res.speed);
  }
}

int main(int argc, char** argv) {
  d = tm_data_big();
  B = lh_batch_new();
  lhModel* m = NULL;
  tm_amphibot3(&m);
  if (!d || !B || !m) return 1;
  lhRunOpts o = lh_run_opts_default();
  CHECK_TRUE(lh_batch_supported(m, &o), "AmphiBot III is batched");
  o.integrator = LH_INT_DP54;
  CHECK_TRUE(!lh_batch_supported(m, &o), "DP54 is not batched");
  test_gaits(m, "amphibot3");
  test_sweep(m);
  char err[LH_ERRLEN];
  m->saturate = 1; /* the servo's limits: torque, then the torque-speed line */
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  test_gaits(m, "amphibot3, saturated");
  m->speed_limit = 3.0;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  test_gaits(m, "amphibot3, saturated with a speed limit");
  tm_amphibot3(&m);
  m->quadrature = LH_QUAD_EXACT;
  CHECK_TRUE(lh_model_finalize(m, err, sizeof(err)) == LH_OK, "%s", err);
  test_gaits(m, "amphibot3, exact drag");
  static const char* files[] = {"models/eel12.json", "models/tapered.json"};
  for (int k = 0; k < 2; k++) {
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", argc > 1 ? argv[1] : ".", files[k]);
    int st = tm_load_file(&m, path, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "%s: %s", path, err);
    if (st == LH_OK) test_gaits(m, files[k]);
  }
  /* chain_model.h's chain of massive segments (every term of the recursion live), with 4 Gauss
   * points (the general loop, not the unrolled 6-point one) */
  {
    int st = check_chain_model(&m, 4, err, sizeof(err));
    CHECK_TRUE(st == LH_OK && m->ngauss == 4, "chain model: %s", err);
    if (st == LH_OK) test_gaits(m, "chain of segments, 4 Gauss points");
  }
  test_divergence();
  printf("test_batch: %ld lanes compared with scalar runs\n", lanes);
  lh_model_free(m);
  lh_data_free(d);
  lh_batch_free(B);
  return check_summary("test_batch");
}
