/* SPDX-License-Identifier: MIT */
/* Tests of the section-5 measurements: the circle fit of the turning radius (lh_circle_fit), the
 * midline (lh_midline) and the per-period statistics of lh_run_experiment.
 *
 * Circle fit tolerance. Points p_i = c + R (cos t_i, sin t_i) + noise, noise N(0, sigma^2) in
 * x and y with sigma = 1e-3 R. Near the truth the geometric residuals d_i = |p_i - c| - R are
 * linear in the parameters (a, b, R) with Jacobian rows J_i = -(cos t_i, sin t_i, 1), so the
 * least-squares estimate has covariance sigma^2 (J^T J)^-1 (the Gauss-Markov result). The test
 * computes that standard deviation for R and for the centre from the sampled angles and asks
 * for an error within 5 of them (a 5-sigma miss has probability ~6e-7; the noise is seeded, so
 * the outcome is fixed anyway). This scales correctly with the arc: a short arc leaves R badly
 * determined (sigma_R grows roughly like 1/arc^2), a full circle pins it to ~ sigma sqrt(2/n).
 * Noise-free points must give R to 1e-9 relative. */
#include "check.h"
#include "lighthill/experiments.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---- a seeded normal generator (xorshift64* + Box-Muller) ------------------------------- */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand(void) {
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return ((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}
static double nrand(void) {
  double u1 = urand(), u2 = urand();
  if (u1 < 1e-300) u1 = 1e-300;
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* Standard deviations of (a, b, R) for unit noise: sqrt(diag((J^T J)^-1)). */
static void fit_sigmas(const double* th, int n, double sd[3]) {
  double A[3][3] = {{0}};
  for (int i = 0; i < n; i++) {
    double j[3] = {cos(th[i]), sin(th[i]), 1};
    for (int p = 0; p < 3; p++)
      for (int q = 0; q < 3; q++) A[p][q] += j[p] * j[q];
  }
  /* inverse by cofactors */
  double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
               A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
               A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  sd[0] = sqrt((A[1][1] * A[2][2] - A[1][2] * A[2][1]) / det);
  sd[1] = sqrt((A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det);
  sd[2] = sqrt((A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det);
}

static void test_circle_fit(void) {
  static const double radii[] = {0.25, 1.0, 3.7, 40.0};
  static const double centres[][2] = {{0, 0}, {2.5, -1.5}, {-120.0, 35.0}};
  static const double arcs[] = {2 * M_PI, M_PI, M_PI / 2, M_PI / 3};
  enum { N = 240 };
  double x[N], y[N], th[N];
  int ncase = 0;
  double worst = 0; /* largest |error| / sigma seen */
  for (size_t ir = 0; ir < sizeof(radii) / sizeof(radii[0]); ir++)
    for (size_t ic = 0; ic < sizeof(centres) / sizeof(centres[0]); ic++)
      for (size_t ia = 0; ia < sizeof(arcs) / sizeof(arcs[0]); ia++) {
        const double R = radii[ir], cx = centres[ic][0], cy = centres[ic][1], arc = arcs[ia];
        const double t0 = 0.3 + 0.7 * (double)ia; /* start angles vary */
        for (int noisy = 0; noisy <= 1; noisy++) {
          const double sigma = noisy ? 1e-3 * R : 0;
          for (int i = 0; i < N; i++) {
            th[i] = t0 + arc * i / (N - 1);
            x[i] = cx + R * cos(th[i]) + sigma * nrand();
            y[i] = cy + R * sin(th[i]) + sigma * nrand();
          }
          double xc, yc, Rf;
          int st = lh_circle_fit(x, y, N, &xc, &yc, &Rf);
          CHECK_TRUE(st == LH_OK, "R %g arc %g: status %d", R, arc, st);
          if (!noisy) {
            CHECK_NEAR(Rf, R, 0, 1e-9, "noise-free radius");
            CHECK_NEAR(xc, cx, 1e-9 * R, 0, "noise-free centre x");
            CHECK_NEAR(yc, cy, 1e-9 * R, 0, "noise-free centre y");
          } else {
            double sd[3];
            fit_sigmas(th, N, sd);
            double eR = fabs(Rf - R) / (sigma * sd[2]);
            double ex = fabs(xc - cx) / (sigma * sd[0]);
            double ey = fabs(yc - cy) / (sigma * sd[1]);
            CHECK_TRUE(eR < 5,
                       "R = %g, centre (%g, %g), arc %.3f rad: R fit %.12g, error %.2f "
                       "sigma (sigma_R = %.3g m)",
                       R, cx, cy, arc, Rf, eR, sigma * sd[2]);
            CHECK_TRUE(ex < 5 && ey < 5, "R = %g, arc %.3f: centre error (%.2f, %.2f) sigma", R,
                       arc, ex, ey);
            if (eR > worst) worst = eR;
            ncase++;
          }
        }
      }
  printf("circle fit: %d noisy cases, worst radius error %.2f sigma\n", ncase, worst);

  /* collinear points: no circle */
  for (int i = 0; i < N; i++) x[i] = 1 + 0.5 * i, y[i] = -2 + 0.25 * i;
  double xc = 0, yc = 0, Rf = 0;
  int st = lh_circle_fit(x, y, N, &xc, &yc, &Rf);
  CHECK_TRUE(st != LH_OK && isinf(Rf) && Rf > 0, "collinear: status %d, R %g", st, Rf);
  /* too few points */
  CHECK_TRUE(lh_circle_fit(x, y, 2, &xc, &yc, &Rf) == LH_ERR_ARG, "two points accepted");
  /* three points on a known circle: exact */
  double x3[3] = {1, 0, -1}, y3[3] = {0, 1, 0};
  st = lh_circle_fit(x3, y3, 3, &xc, &yc, &Rf);
  CHECK_TRUE(st == LH_OK, "three points: status %d", st);
  CHECK_NEAR(Rf, 1, 1e-12, 0, "three points radius");
}

/* ---- the midline ----------------------------------------------------------------------- */

static void test_midline(void) {
  lhModel* m = NULL;
  lhData* d = tm_data_big();
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  lh_data_reset(m, d, &g);
  lhObs o;
  lh_observe(m, d, &o);
  double x[(TM_MAXBODY + 1)], y[(TM_MAXBODY + 1)], arc[(TM_MAXBODY + 1)];
  int np = lh_midline(m, d, x, y, arc);
  CHECK_TRUE(np == m->nmod + 2, "AmphiBot III midline has %d vertices, want 8 segments + tip", np);
  /* at rest: straight along +x from the nose at the origin */
  for (int p = 0; p < np; p++) {
    CHECK_NEAR(x[p], arc[p], 1e-15, 0, "straight midline x = arc");
    CHECK_NEAR(y[p], 0, 1e-15, 0, "straight midline y");
  }
  CHECK_NEAR(arc[np - 1], m->total_length, 1e-15, 0, "tail tip at the body length");
  CHECK_NEAR(arc[1], 0.097, 1e-15, 0, "first joint 9.7 cm from the nose");
  CHECK_NEAR(m->total_length, 0.879, 1e-12, 0, "L_r (paper: 88.0 cm)");
  /* swimming: the vertices stay a rigid chain (segment lengths kept) */
  for (int i = 0; i < 1500; i++) lh_step(m, d, 5e-4);
  /* the midline reads the state only: right after lh_step it is the one after lh_observe */
  double xs[(TM_MAXBODY + 1)], ys[(TM_MAXBODY + 1)];
  lh_midline(m, d, xs, ys, NULL);
  lh_observe(m, d, &o);
  np = lh_midline(m, d, x, y, arc);
  CHECK_TRUE(!memcmp(xs, x, (size_t)np * sizeof(double)) &&
                 !memcmp(ys, y, (size_t)np * sizeof(double)),
             "midline after lh_step == after lh_observe");
  CHECK_TRUE(x[0] == d->q[0] && y[0] == d->q[1], "the first vertex is the head of the state");
  double bend = 0;
  for (int p = 1; p < np; p++) {
    double len = hypot(x[p] - x[p - 1], y[p] - y[p - 1]);
    CHECK_NEAR(len, arc[p] - arc[p - 1], 1e-12, 0, "vertex spacing = segment length");
    if (p >= 2) {
      double a1 = atan2(y[p - 1] - y[p - 2], x[p - 1] - x[p - 2]);
      double a2 = atan2(y[p] - y[p - 1], x[p] - x[p - 1]);
      bend += fabs(remainder(a2 - a1, 2 * M_PI));
    }
  }
  CHECK_TRUE(bend > 0.1, "the midline is bent while swimming (total bend %g rad)", bend);
  /* the tip is O_n + l_n s_n */
  CHECK_NEAR(x[np - 1], d->pose[m->njnt][0] + 0.2 * cos(d->pose[m->njnt][2]), 1e-15, 0, "tip x");
  CHECK_NEAR(y[np - 1], d->pose[m->njnt][1] + 0.2 * sin(d->pose[m->njnt][2]), 1e-15, 0, "tip y");
  lh_model_free(m);
  lh_data_free(d);
}

/* ---- lh_run_experiment ------------------------------------------------------------------ */

typedef struct {
  int nper;
  lhPeriodStat s[64];
} perLog;
static void log_period(void* user, const lhPeriodStat* s) {
  perLog* l = (perLog*)user;
  if (l->nper < 64) l->s[l->nper] = *s;
  l->nper++;
}

/* An independent head-frame mean: steps whose time lies in (t0, t1]. */
typedef struct {
  double t0, t1, sum[2], dt;
  long calls, every_calls;
  int every;
} vLog;
static int log_v(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)m, (void)o;
  vLog* v = (vLog*)user;
  if (v->calls++ > 0 && d->time > v->t0 + 1e-12 && d->time <= v->t1 + 1e-12) {
    v->sum[0] += d->q[3] * v->dt;
    v->sum[1] += d->q[4] * v->dt;
  }
  return 0;
}
static int count_calls(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  (void)m, (void)d, (void)o;
  ((vLog*)user)->every_calls++;
  return 0;
}

static void test_run_experiment(void) {
  lhModel* m = NULL;
  lhData* d = tm_data_big();
  tm_amphibot3(&m);
  lhGait g = lh_gait_default(); /* 1 Hz: period boundaries fall on steps */
  g.amp = 30 * M_PI / 180;
  g.waves = 0.75;
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 6;
  lhResult plain;
  int st = lh_run(m, d, &g, &ro, &plain);
  CHECK_TRUE(st == LH_OK, "plain run: %s", d->msg);
  perLog pl;
  memset(&pl, 0, sizeof(pl));
  lhExpResult r;
  st = lh_run_experiment(m, d, &g, &ro, log_period, &pl, &r);
  CHECK_TRUE(st == LH_OK, "experiment run: %s", d->msg);
  CHECK_TRUE(!memcmp(&plain, &r.res, sizeof(plain)), "lh_run_experiment changed lh_run's result");
  CHECK_TRUE(pl.nper == plain.periods && r.last.k == plain.periods - 1,
             "%d periods reported, %d run", pl.nper, plain.periods);
  CHECK_TRUE(r.last.speed == plain.speed, "last period speed %.17g != lhResult.speed %.17g",
             r.last.speed, plain.speed);
  CHECK_TRUE(r.last.max_motor_torque == plain.max_motor_torque, "peak torque differs");
  CHECK_TRUE(r.last.dir[0] == plain.dir[0] && r.last.dir[1] == plain.dir[1], "direction differs");
  CHECK_TRUE(r.torque_limited == (plain.max_motor_torque > m->torque_limit), "torque_limited");
  /* the head-frame mean over the last period, computed independently */
  vLog v;
  memset(&v, 0, sizeof(v));
  v.t0 = 5, v.t1 = 6, v.dt = ro.dt;
  lhRunOpts ro2 = ro;
  ro2.on_sample = log_v;
  ro2.user = &v;
  lh_run(m, d, &g, &ro2, &plain);
  double vh = hypot(v.sum[0], v.sum[1]) / 1.0;
  CHECK_NEAR(r.last.speed_head, vh, 0, 1e-12, "head-frame mean speed");
  /* both metrics measure the same swimming: within ~30% of each other (docs/conventions.md,
   * Cruising speed) */
  CHECK_TRUE(fabs(r.last.speed_head / r.last.speed - 1) < 0.3, "head %.4f vs earth %.4f m/s",
             r.last.speed_head, r.last.speed);
  /* the periods' speeds settle: the last two differ by < 2% (steady swimming after ~3T) */
  CHECK_TRUE(fabs(pl.s[5].speed - pl.s[4].speed) < 0.02 * pl.s[5].speed, "not steady: %g %g",
             pl.s[4].speed, pl.s[5].speed);
  /* the caller's own callback still gets lh_run's samples (t = 0, every 7th step, the last) */
  vLog c;
  memset(&c, 0, sizeof(c));
  ro2.on_sample = count_calls;
  ro2.user = &c;
  ro2.every = 7;
  ro2.duration = 0.1; /* 200 steps */
  lh_run(m, d, &g, &ro2, &plain);
  long want = c.every_calls;
  c.every_calls = 0;
  lh_run_experiment(m, d, &g, &ro2, NULL, NULL, &r);
  CHECK_TRUE(c.every_calls == want && want == 1 + 200 / 7 + 1, "callback calls %ld, lh_run %ld",
             c.every_calls, want);
  /* a run shorter than a period: no statistics */
  ro.duration = 0.5;
  lh_run_experiment(m, d, &g, &ro, NULL, NULL, &r);
  CHECK_TRUE(r.last.k == -1 && isnan(r.last.speed) && isnan(r.res.speed), "short run");
  lh_model_free(m);
  lh_data_free(d);
}

/* lh_sweep: every cell is bitwise lh_run_experiment of its gait, for 1 and 2 threads; a gait the
 * step check refuses is "invalid", a short run "short"; the callback sees every cell once and can
 * stop the sweep. */
typedef struct {
  int seen[8], calls, stop_after;
} sweepSeen;

static int sweep_cb(void* user, long i, const lhExpResult* r, const lhData* d) {
  sweepSeen* s = (sweepSeen*)user;
  (void)r, (void)d;
  s->seen[i]++;
  s->calls++;
  return s->stop_after > 0 && s->calls >= s->stop_after;
}

static void sweep_period_cb(void* user, const lhPeriodStat* st) {
  (void)user, (void)st;
}

static void test_sweep(void) {
  lhModel* m = NULL;
  lhData* d = tm_data_big();
  tm_amphibot3(&m);
  lhGait g[6];
  for (int i = 0; i < 6; i++) {
    g[i] = lh_gait_default();
    g[i].freq = 0.6 + 0.2 * (i % 3);
    g[i].turn = i >= 3 ? 0.2 : 0;
  }
  g[5].freq = 1000; /* refused: 2 steps a period */
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 2;
  lhExpResult r1[6], r2[6], ref;
  char err[LH_ERRLEN];
  sweepSeen seen;
  memset(&seen, 0, sizeof(seen));
  CHECK_TRUE(lh_sweep(m, g, 6, &ro, 1, r1, sweep_cb, &seen, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(lh_sweep(m, g, 6, &ro, 2, r2, NULL, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  for (int i = 0; i < 6; i++) {
    memset(&ref, 0, sizeof(ref));
    lh_run_experiment(m, d, &g[i], &ro, NULL, NULL, &ref);
    CHECK_TRUE(!memcmp(&r1[i].res, &ref.res, sizeof(ref.res)) &&
                   !memcmp(&r2[i].res, &ref.res, sizeof(ref.res)) &&
                   r1[i].torque_limited == ref.torque_limited && r1[i].warnings == ref.warnings &&
                   r2[i].warnings == ref.warnings,
               "sweep cell %d == lh_run_experiment (1 and 2 threads)", i);
    CHECK_TRUE(seen.seen[i] == 1, "callback saw cell %d once (%d)", i, seen.seen[i]);
  }
  CHECK_TRUE(!strcmp(lh_sweep_status(&r1[0]), "ok"), "status ok: %s", lh_sweep_status(&r1[0]));
  CHECK_TRUE(!strcmp(lh_sweep_status(&r1[5]), "invalid") && isnan(r1[5].res.speed),
             "a refused gait is invalid: %s", lh_sweep_status(&r1[5]));
  ro.duration = 0.5;
  CHECK_TRUE(lh_sweep(m, g, 1, &ro, 1, r1, NULL, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(!strcmp(lh_sweep_status(&r1[0]), "short"), "half a period is short");
  memset(&seen, 0, sizeof(seen));
  seen.stop_after = 2;
  CHECK_TRUE(lh_sweep(m, g, 5, &ro, 1, NULL, sweep_cb, &seen, err, sizeof(err)) == LH_ERR_STOPPED &&
                 seen.calls == 2,
             "the callback stops the sweep (%d calls)", seen.calls);
  ro.on_sample = NULL;
  ro.on_period = sweep_period_cb;
  CHECK_TRUE(lh_sweep(m, g, 1, &ro, 1, r1, NULL, NULL, err, sizeof(err)) == LH_ERR_ARG,
             "per-run callbacks refused");
  lh_model_free(m);
  lh_data_free(d);
}

/* ---- lh_record: frames at a frame rate, the nearest samples of the same run ------------------ */

/* Every sample of a run: its time, midline and thrust. */
typedef struct {
  long n, cap;
  int np;
  double* t;
  double* x;
  double* y;
  double* th;
} allLog;

static int log_all(void* user, const lhModel* m, const lhData* d, const lhObs* o) {
  allLog* a = (allLog*)user;
  if (a->n < a->cap) {
    double x[(TM_MAXBODY + 1)], y[(TM_MAXBODY + 1)];
    const int np = lh_midline(m, d, x, y, NULL);
    a->np = np;
    a->t[a->n] = d->time;
    for (int p = 0; p < np; p++) {
      a->x[a->n * (TM_MAXBODY + 1) + p] = x[p];
      a->y[a->n * (TM_MAXBODY + 1) + p] = y[p];
    }
    for (int c = 0; c < 4; c++) {
      a->th[8 * a->n + 2 * c] = o->thrust[c][0];
      a->th[8 * a->n + 2 * c + 1] = o->thrust[c][1];
    }
    a->n++;
  }
  return 0;
}

/* Record gait g under ro at `interval` and compare with every sample of the same run: frame k is
 * the sample nearest k interval (RK4; the first at or after k interval - dt/2), bitwise. */
static void check_record(const lhModel* m, lhData* d, const lhGait* g, const lhRunOpts* ro,
                         double interval, const char* what) {
  const long nsamp = (long)(ro->duration / ro->dt) + 2;
  allLog a = {0,
              nsamp,
              0,
              malloc(nsamp * sizeof(double)),
              malloc(nsamp * (TM_MAXBODY + 1) * sizeof(double)),
              malloc(nsamp * (TM_MAXBODY + 1) * sizeof(double)),
              malloc(nsamp * 8 * sizeof(double))};
  lhRunOpts ra = *ro;
  ra.on_sample = log_all;
  ra.user = &a;
  ra.every = 1;
  perLog pl;
  memset(&pl, 0, sizeof(pl));
  lhExpResult ref, r;
  int st = lh_run_experiment(m, d, g, &ra, log_period, &pl, &ref);
  CHECK_TRUE(st == LH_OK, "%s: reference run: %s", what, d->msg);
  const long cap = lh_record_frames(ro->duration, interval);
  lhPeriodStat per[16];
  lhRecording rec = {interval,
                     cap,
                     malloc(cap * sizeof(double)),
                     malloc(cap * (TM_MAXBODY + 1) * sizeof(double)),
                     malloc(cap * (TM_MAXBODY + 1) * sizeof(double)),
                     malloc(cap * 8 * sizeof(double)),
                     16,
                     per,
                     0,
                     0,
                     0,
                     NULL,
                     TM_MAXBODY + 1};
  st = lh_record(m, d, g, ro, &rec, &r);
  CHECK_TRUE(st == LH_OK, "%s: lh_record: %s", what, d->msg);
  CHECK_TRUE(rec.n == cap && cap == (long)floor(ro->duration / interval + 1e-9) + 1,
             "%s: %ld frames recorded, %ld expected", what, rec.n, cap);
  CHECK_TRUE(rec.np == a.np && a.np > 2, "%s: %d vertices, want %d", what, rec.np, a.np);
  /* the same run: the result (but for the observations counted) and the periods */
  CHECK_TRUE(r.res.speed == ref.res.speed && r.res.x == ref.res.x && r.res.y == ref.res.y &&
                 r.res.periods == ref.res.periods && r.last.speed == ref.last.speed,
             "%s: lh_record changed the run", what);
  CHECK_TRUE(rec.nperiods == pl.nper, "%s: %ld periods recorded, %d completed", what, rec.nperiods,
             pl.nper);
  int same_periods = 1;
  for (long k = 0; k < rec.nperiods && k < 16; k++)
    same_periods &= !memcmp(&per[k], &pl.s[k], sizeof(lhPeriodStat));
  CHECK_TRUE(same_periods, "%s: the recorded periods differ from the run's", what);
  /* each frame: the nearest sample, bitwise */
  long bad = 0, i = 0;
  double worst_dt = 0;
  for (long k = 0; k < rec.n; k++) {
    const double tk = (double)k * interval;
    while (i + 1 < a.n && fabs(a.t[i + 1] - tk) < fabs(a.t[i] - tk)) i++;
    if (fabs(a.t[i] - tk) > worst_dt) worst_dt = fabs(a.t[i] - tk);
    int same = rec.t[k] == a.t[i];
    for (int p = 0; p < rec.np; p++)
      same &= rec.x[k * (TM_MAXBODY + 1) + p] == a.x[i * (TM_MAXBODY + 1) + p] &&
              rec.y[k * (TM_MAXBODY + 1) + p] == a.y[i * (TM_MAXBODY + 1) + p];
    for (int c = 0; c < 8; c++) same &= rec.thrust[8 * k + c] == a.th[8 * i + c];
    bad += !same;
  }
  CHECK_TRUE(bad == 0, "%s: %ld of %ld frames are not the nearest sample", what, bad, rec.n);
  CHECK_TRUE(worst_dt <= 0.5 * ro->dt * (1 + 1e-9), "%s: a frame %.3g s from its time", what,
             worst_dt);
  /* the body moved between the first and the last frame (the animation shows something) */
  const long L = (rec.n - 1) * (TM_MAXBODY + 1);
  CHECK_TRUE(hypot(rec.x[L] - rec.x[0], rec.y[L] - rec.y[0]) > 0.1, "%s: the head did not move",
             what);
  /* a smaller capacity keeps the first frames, the same */
  lhRecording small = rec;
  small.cap = 3;
  small.pcap = 0;
  small.periods = NULL;
  double t3[3] = {rec.t[0], rec.t[1], rec.t[2]};
  st = lh_record(m, d, g, ro, &small, &r);
  CHECK_TRUE(st == LH_OK && small.n == 3 && small.nperiods == pl.nper &&
                 !memcmp(t3, small.t, 3 * sizeof(double)),
             "%s: a 3-frame recording: %ld frames, %ld periods", what, small.n, small.nperiods);
  free(a.t), free(a.x), free(a.y), free(a.th);
  free(rec.t), free(rec.x), free(rec.y), free(rec.thrust);
}

static void test_record(void) {
  lhModel* m = NULL;
  lhData* d = tm_data_big();
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 3;
  check_record(m, d, &g, &ro, 1.0 / 30, "RK4, 30 frames/s");
  check_record(m, d, &g, &ro, 0.1, "RK4, 10 frames/s");
  g.turn = 0.3;
  ro.dt = 1e-3;
  check_record(m, d, &g, &ro, 1.0 / 24, "RK4, turning, dt 1e-3, 24 frames/s");
  ro.integrator = LH_INT_DP54;
  ro.dt = 0.01;
  check_record(m, d, &g, &ro, 0.04, "DP54, 25 frames/s");
  /* refusals: an interval under dt, no arrays */
  double t[4], x[4 * (TM_MAXBODY + 1)], y[4 * (TM_MAXBODY + 1)];
  lhRecording rec = {0.005, 4, t, x, y, NULL, 0, NULL, 0, 0, 0, NULL, TM_MAXBODY + 1};
  lhExpResult r;
  CHECK_TRUE(lh_record(m, d, &g, &ro, &rec, &r) == LH_ERR_ARG && strstr(d->msg, "interval"),
             "an interval under dt refused: %s", d->msg);
  rec.interval = NAN;
  CHECK_TRUE(lh_record(m, d, &g, &ro, &rec, &r) == LH_ERR_ARG, "a NaN interval refused");
  rec.interval = 0.1;
  rec.x = NULL;
  CHECK_TRUE(lh_record(m, d, &g, &ro, &rec, &r) == LH_ERR_ARG, "no x array refused");
  rec.x = x;
  rec.cap = 0;
  CHECK_TRUE(lh_record(m, d, &g, &ro, &rec, &r) == LH_ERR_ARG, "no capacity refused");
  CHECK_TRUE(lh_record_frames(10, 0.04) == 251 && lh_record_frames(1, 1.0 / 3) == 4 &&
                 lh_record_frames(0, 1) == 1 && lh_record_frames(1, 0) == 0 &&
                 lh_record_frames(NAN, 1) == 0 && lh_record_frames(1e308, 1e-308) == 0 &&
                 lh_record_frames(-1, 1) == 0,
             "lh_record_frames");
  lh_model_free(m);
  lh_data_free(d);
}

/* The 3-D fields of the measurements on a planar model (docs/3d.md, Outputs): lh_thrust_cycle3d
 * gives lh_thrust_cycle's thrust bitwise, thrust_z 0 and u3 = (u, 0); lh_lateral's vertical
 * envelope is 0 and dir3 = (dir, 0); a period's vz and pitch are 0, dir3 = (dir, 0). */
static void test_planar_3d_fields(void) {
  static lhModel* m;
  static lhData* d;
  if (!d) d = tm_data_big();
  tm_amphibot3(&m);
  lhGait g = lh_gait_default();
  const double dt = 1e-3;
  const long cap = lh_cycle_samples(&g, dt);
  double *t1 = malloc((size_t)cap * sizeof(double)), *t2 = malloc((size_t)cap * sizeof(double));
  double *f1 = malloc((size_t)cap * 4 * sizeof(double)),
         *f2 = malloc((size_t)cap * 4 * sizeof(double));
  double* fz = malloc((size_t)cap * 4 * sizeof(double));
  long n1 = 0, n2 = 0;
  double u[2], u3[3];
  CHECK_TRUE(lh_thrust_cycle(m, d, &g, dt, 3, cap, t1, f1, &n1, u) == LH_OK, "thrust cycle");
  for (long k = 0; k < 4 * cap; k++) fz[k] = NAN;
  CHECK_TRUE(lh_thrust_cycle3d(m, d, &g, dt, 3, cap, t2, f2, fz, &n2, u3) == LH_OK, "3d");
  CHECK_TRUE(n1 == n2 && n1 > 100, "the same samples (%ld, %ld)", n1, n2);
  CHECK_TRUE(!memcmp(f1, f2, (size_t)n1 * 4 * sizeof(double)) &&
                 !memcmp(t1, t2, (size_t)n1 * sizeof(double)),
             "lh_thrust_cycle3d = lh_thrust_cycle bitwise on a planar model");
  int zero = 1;
  for (long k = 0; k < 4 * n1; k++) zero &= fz[k] == 0;
  CHECK_TRUE(zero, "a planar model has no vertical thrust");
  CHECK_TRUE(u3[0] == u[0] && u3[1] == u[1] && u3[2] == 0, "u3 = (u, 0)");
  lhLateral lat;
  static tmLatBuf latb;
  tm_lateral_init(&lat, &latb);
  CHECK_TRUE(lh_lateral(m, d, &g, dt, 3, &lat) == LH_OK, "lateral");
  double vmax = 0;
  for (int p = 0; p < lat.np; p++) vmax = fmax(vmax, fmax(lat.vert_max[p], lat.vert_half_range[p]));
  CHECK_TRUE(vmax == 0 && lat.head_mean_z == 0 && lat.lat_max[lat.np - 1] > 0.01,
             "no vertical envelope");
  CHECK_TRUE(lat.dir3[0] == lat.dir[0] && lat.dir3[1] == lat.dir[1] && lat.dir3[2] == 0, "dir3");
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  lhExpResult r;
  CHECK_TRUE(lh_run_experiment(m, d, &g, &o, NULL, NULL, &r) == LH_OK, "run");
  CHECK_TRUE(r.last.vz == 0 && r.last.pitch == 0 && r.last.dir3[0] == r.last.dir[0] &&
                 r.last.dir3[1] == r.last.dir[1] && r.last.dir3[2] == 0,
             "a planar period: vz = pitch = 0, dir3 = (dir, 0)");
  free(t1), free(t2), free(f1), free(f2), free(fz);
}

/* The warnings of a run (experiments.h, LH_WARN_*; docs/file-formats.md, Warnings), the batched
 * runs' the same as the scalar ones'. */
static void test_warnings(void) {
  lhModel* m = NULL;
  lhData* d = tm_data_big();
  tm_amphibot3(&m);
  lhRunOpts ro = lh_run_opts_default();
  ro.duration = 4;
  lhGait g[4] = {lh_gait_default(), lh_gait_default(), lh_gait_default(), lh_gait_default()};
  g[1].amp = 0;               /* no wave: no motion, no motor power */
  g[2].amp = 30 * M_PI / 180; /* spinning on the spot */
  g[2].turn = 4;
  const int want[4] = {0, LH_WARN_NO_MOTION | LH_WARN_NO_POWER, LH_WARN_SPINNING, LH_WARN_STARTUP};
  lhExpResult r[4], b[4];
  for (int i = 0; i < 4; i++) {
    lhRunOpts o = ro;
    if (i == 3) o.duration = 2; /* one or two periods: the start */
    lh_run_experiment(m, d, &g[i], &o, NULL, NULL, &r[i]);
    CHECK_TRUE(r[i].res.status == LH_OK && r[i].warnings == want[i], "gait %d: warnings %d, not %d",
               i, r[i].warnings, want[i]);
    CHECK_TRUE(r[i].weight_power == 0, "planar: no weight power (%g)", r[i].weight_power);
  }
  CHECK_TRUE(r[1].last.speed == 0 && isnan(r[1].last.cost_of_transport) &&
                 isnan(r[1].last.energy_per_m) && isnan(r[1].last.efficiency),
             "amp 0: no cost of transport (%g) or efficiency (%g)", r[1].last.cost_of_transport,
             r[1].last.efficiency);
  CHECK_TRUE(isnan(r[1].res.thrust[0]), "amp 0: no thrust along no direction");
  CHECK_TRUE(!strcmp(lh_sweep_status(&r[1]), "ok") &&
                 !strcmp(lh_warning_name(LH_WARN_DRIFT), "drift") && lh_warning_name(3) == NULL,
             "status and names");
  lhBatch* B = lh_batch_new();
  CHECK_TRUE(B && lh_run_batch(m, B, g, 3, &ro, b) == LH_OK, "batch");
  for (int i = 0; B && i < 3; i++)
    CHECK_TRUE(b[i].warnings == r[i].warnings && b[i].weight_power == r[i].weight_power,
               "batch lane %d: warnings %d, scalar %d", i, b[i].warnings, r[i].warnings);
  lh_batch_free(B);
  lh_model_free(m);
  lh_data_free(d);
}

/* The limits every front end shares (lh_run_limits_check, lh_cycle_check, lh_sweep_size_check,
 * lh_accel_output_check): the CLI's values, each edge passing, one step beyond refused with a
 * message that starts with the field; lh_lateral, lh_thrust_cycle and lh_sweep refuse what the
 * checks refuse, before running. */
static void test_front_end_limits(void) {
  static lhModel* m;
  static lhData* d;
  if (!d) d = tm_data_big();
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  lhRunOpts o = lh_run_opts_default();
  CHECK_TRUE(lh_run_limits_check(&o, err, sizeof(err)) == LH_OK, "the default run: %s", err);
  const struct {
    double duration, dt, stop;
    const char* field; /* NULL: passes */
  } runs[] = {{1e6, 1e-3, 0, NULL},
              {1e6 * (1 + 1e-15), 1e-2, 0, "duration:"},
              {0, 5e-4, 0, "duration:"},
              {NAN, 5e-4, 0, "duration:"},
              {1, 0, 0, "dt:"},
              {1, 2, 0, "dt:"},
              {1, 1, 0, NULL},
              {10, 1e-8, 0, NULL},
              {10, 9.99e-9, 0, "duration/dt:"},
              {1, 5e-4, 1e6, NULL},
              {1, 5e-4, -1, "stop_distance:"},
              {1, 5e-4, 1.1e6, "stop_distance:"}};
  for (size_t k = 0; k < sizeof(runs) / sizeof(runs[0]); k++) {
    o.duration = runs[k].duration, o.dt = runs[k].dt, o.stop_distance = runs[k].stop;
    err[0] = 0;
    const int st = lh_run_limits_check(&o, err, sizeof(err));
    if (!runs[k].field)
      CHECK_TRUE(st == LH_OK, "run %zu within the limits: %s", k, err);
    else
      CHECK_TRUE(st == LH_ERR_ARG && !strncmp(err, runs[k].field, strlen(runs[k].field)),
                 "run %zu refused naming %s: %s", k, runs[k].field, err);
  }
  lhGait g = lh_gait_default();
  CHECK_TRUE(lh_cycle_check(m, &g, 5e-4, 3, err, sizeof(err)) == LH_OK, "cycle 3: %s", err);
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-3, LH_MAX_CYCLE, err, sizeof(err)) == LH_OK,
             "cycle 100000 at dt 1e-3: %s", err);
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-3, LH_MAX_CYCLE + 1, err, sizeof(err)) == LH_ERR_ARG &&
                 !strncmp(err, "cycle:", 6),
             "cycle 100001: %s", err);
  CHECK_TRUE(lh_cycle_check(m, &g, 5e-4, -1, err, sizeof(err)) == LH_ERR_ARG, "cycle -1");
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-7, 0, err, sizeof(err)) == LH_OK, "1e7 steps a cycle: %s",
             err);
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-8, 0, err, sizeof(err)) == LH_ERR_ARG &&
                 !strncmp(err, "dt:", 3) && strstr(err, "use dt >= 1e-07 s"),
             "1e8 steps a cycle: %s", err);
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-2, 0, err, sizeof(err)) == LH_ERR_ARG,
             "lh_run_check's refusal (20 steps a period)");
  CHECK_TRUE(lh_cycle_check(m, &g, 1e-5, 20000, err, sizeof(err)) == LH_ERR_ARG &&
                 !strncmp(err, "cycle:", 6) && strstr(err, "steps"),
             "a run of 2e9 steps: %s", err);
  /* the measurements refuse at once what lh_cycle_check refuses (no 1e8-step run, no 2**31 cycles)
   */
  double t[8], th[32];
  long ns = -1;
  double u[2];
  lhLateral lat;
  static tmLatBuf latb;
  tm_lateral_init(&lat, &latb);
  CHECK_TRUE(lh_thrust_cycle(m, d, &g, 1e-8, 0, 8, t, th, &ns, u) == LH_ERR_ARG &&
                 strstr(d->msg, "steps a cycle"),
             "lh_thrust_cycle, dt 1e-8: %s", d->msg);
  CHECK_TRUE(lh_lateral(m, d, &g, 5e-4, 2147483647L, &lat) == LH_ERR_ARG &&
                 strstr(d->msg, "cycle:"),
             "lh_lateral, cycle 2^31 - 1: %s", d->msg);

  CHECK_TRUE(lh_sweep_size_check((double)LH_MAX_SWEEP, err, sizeof(err)) == LH_OK, "1e7 gaits");
  CHECK_TRUE(lh_sweep_size_check(LH_MAX_SWEEP + 1.0, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "10000001 gaits: too many (at most 10000000)"),
             "1e7 + 1 gaits: %s", err);
  CHECK_TRUE(lh_sweep_size_check(1e300, err, sizeof(err)) == LH_ERR_ARG, "1e300 gaits");
  o = lh_run_opts_default();
  CHECK_TRUE(lh_sweep(m, &g, LH_MAX_SWEEP + 1, &o, 1, NULL, NULL, NULL, err, sizeof(err)) ==
                     LH_ERR_ARG &&
                 strstr(err, "too many"),
             "lh_sweep refuses 1e7 + 1 gaits before reading them: %s", err);

  double e0[6] = {0, 0, 0, 0, 0, 0}, rdd[TM_MAXJNT] = {0}, tau[TM_MAXJNT] = {0};
  CHECK_TRUE(lh_accel_output_check(m, e0, rdd, tau, err, sizeof(err)) == LH_OK, "finite");
  rdd[2] = INFINITY;
  CHECK_TRUE(lh_accel_output_check(m, e0, rdd, NULL, err, sizeof(err)) == LH_ERR_DIVERGED &&
                 strstr(err, "the output rddot[2] is not finite"),
             "rddot[2] = inf: %s", err);
  rdd[2] = 0;
  tau[m->njnt - 1] = NAN;
  CHECK_TRUE(lh_accel_output_check(m, e0, rdd, NULL, err, sizeof(err)) == LH_OK,
             "tau NULL: not looked at");
  CHECK_TRUE(lh_accel_output_check(m, e0, rdd, tau, err, sizeof(err)) == LH_ERR_DIVERGED &&
                 strstr(err, "tau[13]"),
             "tau[13] = nan: %s", err);
}

int main(void) {
  test_front_end_limits();
  test_warnings();
  test_circle_fit();
  test_midline();
  test_run_experiment();
  test_sweep();
  test_record();
  test_planar_3d_fields();
  return check_summary("test_experiments");
}
