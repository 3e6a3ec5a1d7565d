/* SPDX-License-Identifier: MIT */
/* lh_fit (docs/fit.md): synthetic measurements of AmphiBot III from known fluid coefficients
 * (C_f, C_d, C_m) are recovered to 1e-6 relative without noise and within two reported standard
 * errors with 1 % noise; two values that enter the model only through their product (C_f and the
 * segments' perimeter P: C_1 = C_f rho_f P, section 5.2.2) are flagged as not identifiable; the
 * result is the same on 1 and 2 threads; bad problems are refused. Short runs (3 s). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "lighthill/fit.h"
#include "lighthill/io.h"
#include "model_util.h"

#define NROW 20
#define DURATION 3.0

static const double TRUTH[3] = {0.006, 1.75, 0.5}; /* AmphiBot III's C_f, C_d, C_m (Table 1) */

/* 20 gaits: 5 frequencies x 4 (amplitude, waves) */
static void gaits(const lhModel* m, lhGait* g) {
  const double f[5] = {0.6, 0.8, 1.0, 1.2, 1.4};
  const double a[4] = {20, 35, 25, 40}, k[4] = {0.5, 0.5, 1.0, 1.0};
  for (int i = 0; i < NROW; i++) {
    g[i] = m->gait;
    g[i].freq = f[i / 4];
    g[i].amp = a[i % 4] * M_PI / 180;
    g[i].waves = k[i % 4];
    g[i].turn = 0;
  }
}

/* a standard normal draw (Box-Muller on the harness's xorshift) */
static double gauss(unsigned long long* s) {
  const double u1 = check_urand(s, 1e-300, 1), u2 = check_urand(s, 0, 1);
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* The rows: speed and peak torque of the model's runs, with relative noise `noise` (and sigmas
 * noise |value| when noise > 0). */
static void make_rows(const lhModel* m, double noise, lhFitRow* rows) {
  lhGait g[NROW];
  gaits(m, g);
  lhRunOpts o = lh_run_opts_default();
  o.duration = DURATION;
  lhExpResult r[NROW];
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_sweep(m, g, NROW, &o, 0, r, NULL, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  unsigned long long seed = 20231;
  for (int i = 0; i < NROW; i++) {
    memset(&rows[i], 0, sizeof(rows[i]));
    rows[i].gait = g[i];
    for (int q = 0; q < LH_FIT_NQ; q++) rows[i].value[q] = rows[i].sigma[q] = NAN;
    const int qs[2] = {LH_FIT_SPEED, LH_FIT_TORQUE};
    for (int k = 0; k < 2; k++) {
      const double v = lh_fit_quantity(&r[i], qs[k]);
      CHECK_TRUE(isfinite(v), "row %d: quantity %d", i, qs[k]);
      rows[i].value[qs[k]] = noise > 0 ? v * (1 + noise * gauss(&seed)) : v;
      if (noise > 0) rows[i].sigma[qs[k]] = noise * fabs(v);
    }
  }
}

static lhFitProblem coef_problem(const lhFitRow* rows) {
  lhFitProblem p = lh_fit_problem_default();
  p.npar = 3;
  const char* keys[3] = {"fluid.cf", "fluid.cd", "fluid.cm"};
  const double lo[3] = {0.001, 0.5, 0.1}, hi[3] = {0.03, 5, 2}, x0[3] = {0.01, 2.5, 0.35};
  for (int k = 0; k < 3; k++) {
    snprintf(p.par[k].key, sizeof(p.par[k].key), "%s", keys[k]);
    p.par[k].lo = lo[k];
    p.par[k].hi = hi[k];
    p.par[k].x0 = x0[k];
  }
  p.nrow = NROW;
  p.rows = rows;
  p.run.duration = DURATION;
  return p;
}

static void test_noise_free(const lhModel* m, lhFitRow* rows) {
  make_rows(m, 0, rows);
  lhFitProblem p = coef_problem(rows);
  lhFitResult r;
  double fitted[NROW * LH_FIT_NQ];
  char err[LH_ERRLEN];
  p.threads = 1;
  int st = lh_fit(m, &p, NULL, NULL, &r, fitted, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "noise-free fit: %d %s", st, err);
  CHECK_TRUE(r.converged, "noise-free: %s", r.info_text);
  CHECK_TRUE(r.identifiable, "noise-free: %s", r.identifiability);
  for (int k = 0; k < 3; k++) CHECK_NEAR(r.x[k], TRUTH[k], 0, 1e-6, p.par[k].key);
  CHECK_TRUE(r.chi2 < 1e-20 && r.chi2_start > 1e-6, "chi2 %g (start %g)", r.chi2, r.chi2_start);
  CHECK_TRUE(r.nres == 2 * NROW && !r.weighted, "nres %ld weighted %d", r.nres, r.weighted);
  CHECK_TRUE(r.sims == (long)NROW * (r.evaluations + 3L * r.jacobians),
             "simulations %ld = rows (evaluations %d + 3 Jacobians %d)", r.sims, r.evaluations,
             r.jacobians);
  CHECK_NEAR(fitted[0 * LH_FIT_NQ + LH_FIT_SPEED], rows[0].value[LH_FIT_SPEED], 0, 1e-9,
             "row 0 fitted speed");
  CHECK_TRUE(isnan(fitted[0 * LH_FIT_NQ + LH_FIT_RADIUS]), "unmeasured quantity NaN");
  printf("noise-free: cf %.12g cd %.12g cm %.12g, %ld simulations\n", r.x[0], r.x[1], r.x[2],
         r.sims);
  /* the same fit on 2 threads: bit for bit */
  lhFitResult r2;
  p.threads = 2;
  st = lh_fit(m, &p, NULL, NULL, &r2, NULL, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "2 threads: %s", err);
  CHECK_TRUE(!memcmp(r.x, r2.x, sizeof(r.x)) && r.sims == r2.sims && r.chi2 == r2.chi2,
             "1 and 2 threads differ");
}

/* The covariance against (J^T W J)^-1 formed here: the Jacobian of the weighted residuals by
 * central differences of sweeps at x +- h, the 3 x 3 inverse by cofactors. */
static void check_covariance(const lhModel* m, const lhFitProblem* p, const lhFitResult* r) {
  lhGait g[NROW];
  gaits(m, g);
  lhRunOpts o = lh_run_opts_default();
  o.duration = DURATION;
  const int qs[2] = {LH_FIT_SPEED, LH_FIT_TORQUE};
  double J[2 * NROW][3];
  lhModel* mm = lh_model_copy(m);
  const char* keys[3] = {p->par[0].key, p->par[1].key, p->par[2].key};
  for (int j = 0; j < 3; j++) {
    double f[2][2 * NROW];
    const double h = 1e-4 * r->x[j];
    for (int side = 0; side < 2; side++) {
      double x[3] = {r->x[0], r->x[1], r->x[2]};
      x[j] += side ? h : -h;
      char err[LH_ERRLEN];
      CHECK_TRUE(lh_model_set_values(m, 3, keys, x, mm, err, sizeof(err)) == LH_OK, "%s", err);
      lhExpResult res[NROW];
      CHECK_TRUE(lh_sweep(mm, g, NROW, &o, 0, res, NULL, NULL, err, sizeof(err)) == LH_OK, "%s",
                 err);
      for (int i = 0; i < NROW; i++)
        for (int k = 0; k < 2; k++)
          f[side][2 * i + k] = lh_fit_quantity(&res[i], qs[k]) / p->rows[i].sigma[qs[k]];
    }
    for (int i = 0; i < 2 * NROW; i++) J[i][j] = (f[1][i] - f[0][i]) / (2 * h);
  }
  lh_model_free(mm);
  double A[3][3] = {{0}};
  for (int i = 0; i < 2 * NROW; i++)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) A[a][b] += J[i][a] * J[i][b];
  const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      /* the cofactor of A[b][a] over det */
      const int r0 = (b + 1) % 3, r1 = (b + 2) % 3, c0 = (a + 1) % 3, c1 = (a + 2) % 3;
      const double inv = (A[r0][c0] * A[r1][c1] - A[r0][c1] * A[r1][c0]) / det;
      CHECK_NEAR(r->cov[a * 3 + b], inv, 0, 1e-3, "covariance entry against (J^T W J)^-1");
    }
}

static void test_noisy(const lhModel* m, lhFitRow* rows) {
  make_rows(m, 0.01, rows);
  lhFitProblem p = coef_problem(rows);
  lhFitResult r;
  char err[LH_ERRLEN];
  int st = lh_fit(m, &p, NULL, NULL, &r, NULL, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "noisy fit: %d %s", st, err);
  CHECK_TRUE(r.converged && r.identifiable && r.weighted, "noisy: %s; %s", r.info_text,
             r.identifiability);
  for (int k = 0; k < 3; k++) {
    printf("1%% noise: %s = %.6g +- %.3g (truth %g, %.2f standard errors)\n", p.par[k].key, r.x[k],
           r.se[k], TRUTH[k], (r.x[k] - TRUTH[k]) / r.se[k]);
    CHECK_TRUE(r.se[k] > 0 && r.se[k] < 0.5 * TRUTH[k], "%s: se %g", p.par[k].key, r.se[k]);
    CHECK_TRUE(fabs(r.x[k] - TRUTH[k]) <= 2 * r.se[k], "%s: %g is %.2f se from %g", p.par[k].key,
               r.x[k], (r.x[k] - TRUTH[k]) / r.se[k], TRUTH[k]);
  }
  check_covariance(m, &p, &r);
  printf("1%% noise: chi2 %.4g, reduced %.4g, %ld simulations\n", r.chi2, r.chi2_red, r.sims);
  CHECK_TRUE(r.chi2_red > 0.3 && r.chi2_red < 3, "reduced chi2 %g", r.chi2_red);
  for (int i = 0; i < 3; i++) {
    CHECK_NEAR(r.corr[i * 3 + i], 1, 1e-12, 0, "correlation diagonal");
    for (int j = 0; j < 3; j++) {
      CHECK_NEAR(r.cov[i * 3 + j], r.cov[j * 3 + i], 1e-30, 1e-9, "covariance symmetric");
      CHECK_TRUE(fabs(r.corr[i * 3 + j]) <= 1 + 1e-12, "correlation %g", r.corr[i * 3 + j]);
    }
  }
}

/* C_f and the perimeter P enter only through C_1 = C_f rho_f P */
static void test_product(const lhModel* m, lhFitRow* rows) {
  make_rows(m, 0, rows);
  lhFitProblem p = coef_problem(rows);
  p.npar = 2;
  snprintf(p.par[1].key, sizeof(p.par[1].key), "segment.perimeter");
  p.par[1].lo = 0.05;
  p.par[1].hi = 0.5;
  p.par[1].x0 = NAN; /* the model's (0.194 m) */
  p.par[0].x0 = 0.008;
  lhFitResult r;
  char err[LH_ERRLEN];
  int st = lh_fit(m, &p, NULL, NULL, &r, NULL, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "product fit: %d %s", st, err);
  CHECK_NEAR(r.x0[1], 0.194, 0, 1e-12, "warm start from the model's perimeter");
  CHECK_TRUE(!r.identifiable, "C_f and P flagged (sv %g %g)", r.sv[0], r.sv[1]);
  CHECK_TRUE(strstr(r.identifiability, "fluid.cf") &&
                 strstr(r.identifiability, "segment.perimeter"),
             "the message names both: %s", r.identifiability);
  CHECK_NEAR(fabs(r.null_vec[0]), sqrt(0.5), 1e-3, 0, "combination entry of C_f");
  CHECK_NEAR(fabs(r.null_vec[1]), sqrt(0.5), 1e-3, 0, "combination entry of P");
  CHECK_TRUE(r.null_vec[0] * r.null_vec[1] < 0, "opposite signs (a product)");
  /* their product is what the data determine */
  CHECK_NEAR(r.x[0] * r.x[1], TRUTH[0] * 0.194, 0, 1e-6, "C_f P");
  printf("product: %s\n", r.identifiability);
}

static void test_check(const lhModel* m, lhFitRow* rows) {
  make_rows(m, 0, rows);
  char err[LH_ERRLEN];
  lhFitProblem p = coef_problem(rows);
  snprintf(p.par[1].key, sizeof(p.par[1].key), "fluid.nothing");
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "fluid.nothing"),
             "unknown key: %s", err);
  p = coef_problem(rows);
  p.par[0].hi = p.par[0].lo;
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "fluid.cf"),
             "empty range: %s", err);
  p = coef_problem(rows);
  snprintf(p.par[2].key, sizeof(p.par[2].key), "fluid.cf");
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "twice"),
             "twice: %s", err);
  lhFitRow bad[NROW];
  memcpy(bad, rows, sizeof(bad));
  bad[3].sigma[LH_FIT_SPEED] = 0.01;
  p = coef_problem(bad);
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "sigma"),
             "sigmas all or none: %s", err);
  memcpy(bad, rows, sizeof(bad));
  bad[4].value[LH_FIT_RADIUS] = 1.0;
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "row 5"),
             "radius of a straight gait: %s", err);
  memcpy(bad, rows, sizeof(bad));
  bad[6].value[LH_FIT_SPEED] = INFINITY;
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "row 7"),
             "infinite value: %s", err);
  memcpy(bad, rows, sizeof(bad));
  bad[0].duration = 1.0; /* 0.6 Hz: no full period */
  CHECK_TRUE(lh_fit_check(m, &p, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "row 1"),
             "no full period: %s", err);
  CHECK_TRUE(lh_fit_quantity_find("speed_mps") == LH_FIT_SPEED &&
                 lh_fit_quantity_find("thrust_caudal_n") < 0,
             "quantity names");
}

int main(void) {
  lhModel* m = NULL;
  lhFitRow* rows = malloc(sizeof(lhFitRow) * NROW);
  tm_amphibot3(&m);
  if (!lh_fit_available()) {
    char err[LH_ERRLEN];
    lhFitResult r;
    lhFitProblem p = lh_fit_problem_default();
    CHECK_TRUE(lh_fit(m, &p, NULL, NULL, &r, NULL, err, sizeof(err)) == LH_ERR_ARG &&
                   strstr(err, "without cminpack"),
               "%s", err);
  } else {
    test_check(m, rows);
    test_noise_free(m, rows);
    test_noisy(m, rows);
    test_product(m, rows);
  }
  free(rows);
  lh_model_free(m);
  return check_summary("fit");
}
