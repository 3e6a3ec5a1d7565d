/* SPDX-License-Identifier: MIT */
/* Currents (docs/conventions.md, Currents): Galilean invariance of a swim in a constant uniform
 * current (AmphiBot III forced through the 3-D path; the eel with pitch joints and buoyancy); a
 * neutrally buoyant rigid body carried by a current that changes in time (Froude-Krylov and added
 * mass); the model key, the setter and the callback's rules. */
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

static lhModel *m, *m2;
static lhData *d, *d2;

#define NSAMP 400

typedef struct Track {
  int n;
  double t[NSAMP], p[NSAMP][3], q[NSAMP][4], v[NSAMP][3];
} Track;

static int on_sample(void* user, const lhModel* mm, const lhData* dd, const lhObs* o) {
  (void)o;
  Track* tr = user;
  if (tr->n >= NSAMP) return 0;
  const int i = tr->n++;
  tr->t[i] = dd->time;
  lh_head_pose(mm, dd, tr->p[i], tr->q[i], NULL);
  double R[9];
  lh_quat_to_rot(dd->q + 3, R); /* the head's earth velocity R_0 V_0 */
  const double* V = dd->q + LH_Q3_TWIST;
  for (int k = 0; k < 3; k++)
    tr->v[i][k] = R[3 * k] * V[0] + R[3 * k + 1] * V[1] + R[3 * k + 2] * V[2];
  return 0;
}

static Track tr1, tr2;
static lhPeriodStat lastp; /* the last period of a run (on_period) */

static void on_period(void* user, const lhPeriodStat* s) {
  (void)user;
  lastp = *s;
}

/* a constant current through the callback */
static void const_fn(double t, const double x[3], double u[3], double dudt[3], void* user) {
  (void)t, (void)x;
  const double* c = user;
  for (int k = 0; k < 3; k++) u[k] = c[k], dudt[k] = 0;
}

/* the swim of m in still water and of m in the current u: head pose displaced by u t */
static void galilean(const char* what, const lhModel* still, double duration, double dt) {
  static const double u[3] = {0.12, -0.07, 0.03};
  char err[LH_ERRLEN];
  tm_copy(&m2, still);
  CHECK_TRUE(lh_model_set_current(m2, u, err, sizeof(err)) == LH_OK, "set current: %s", err);
  CHECK_TRUE(lh_model_is_3d(m2), "%s: a current runs the 3-D path", what);
  lhRunOpts o = lh_run_opts_default();
  o.duration = duration;
  o.dt = dt;
  o.on_sample = on_sample;
  o.every = 50;
  memset(&tr1, 0, sizeof(tr1));
  memset(&tr2, 0, sizeof(tr2));
  o.user = &tr1;
  lhResult r1, r2;
  CHECK_TRUE(lh_run(still, d, NULL, &o, &r1) == LH_OK, "%s still: %s", what, d->msg);
  o.user = &tr2;
  CHECK_TRUE(lh_run(m2, d2, NULL, &o, &r2) == LH_OK, "%s current: %s", what, d2->msg);
  CHECK_TRUE(tr1.n == tr2.n && tr1.n > 10, "%s: samples %d %d", what, tr1.n, tr2.n);
  double ep = 0, eq = 0, travel = 0;
  for (int i = 0; i < tr1.n; i++) {
    for (int k = 0; k < 3; k++) {
      ep = fmax(ep, fabs(tr2.p[i][k] - u[k] * tr2.t[i] - tr1.p[i][k]));
      travel = fmax(travel, fabs(tr1.p[i][k]));
    }
    for (int k = 0; k < 4; k++) eq = fmax(eq, fabs(tr2.q[i][k] - tr1.q[i][k]));
  }
  printf("%s, %g s in the current (%.2f, %.2f, %.2f) m/s: head position %.3g m (swim of %.3g m), "
         "quaternion %.3g from the still swim displaced by u t\n",
         what, duration, u[0], u[1], u[2], ep, travel, eq);
  CHECK_TRUE(travel > 0.05, "%s: the robot swims (%g m)", what, travel);
  CHECK_TRUE(ep < 1e-9, "%s: head position %.3g m from the displaced still swim", what, ep);
  CHECK_TRUE(eq < 1e-12, "%s: head quaternion %.3g from the still swim", what, eq);
  /* what the fluid does is the same: the thrust split along the swimming direction (the 3-D
   * speed differs, not the forces), the powers, the kinetic energy of the bodies relative to
   * the water being the still swim's */
  lhExpResult x1, x2;
  o.on_sample = NULL;
  CHECK_TRUE(lh_run_experiment(still, d, NULL, &o, NULL, NULL, &x1) == LH_OK, "%s exp", what);
  CHECK_TRUE(lh_run_experiment(m2, d2, NULL, &o, NULL, NULL, &x2) == LH_OK, "%s exp", what);
  const lhPeriodStat *a = &x1.last, *b = &x2.last;
  /* the speed through the water is the still swim's speed; over ground it is not */
  CHECK_NEAR(b->speed_water, a->speed, 0, 1e-12, "speed through the water");
  CHECK_TRUE(a->speed_water == a->speed, "still water: speed_water = speed");
  CHECK_TRUE(fabs(b->speed - a->speed) > 1e-3, "the speed over ground differs");
  /* the same current through a callback: the same run, the water's displacement integrated */
  lhExpResult x3;
  lh_data_set_current_fn(d2, const_fn, (void*)u);
  CHECK_TRUE(lh_run_experiment(m2, d2, NULL, &o, NULL, NULL, &x3) == LH_OK, "%s cb", what);
  lh_data_set_current_fn(d2, NULL, NULL);
  CHECK_NEAR(x3.last.speed_water, a->speed, 0, 1e-12, "speed through the water (callback)");
  CHECK_NEAR(x3.res.x, x2.res.x, 1e-12, 0, "callback = model current: x");
  const double pw = fabs(a->power_motor_positive);
  CHECK_NEAR(b->power_motor, a->power_motor, 1e-9 * pw, 0, "motor power");
  CHECK_NEAR(b->power_drag, a->power_drag, 1e-9 * pw, 0, "drag power (relative to the water)");
  CHECK_NEAR(b->power_caudal, a->power_caudal, 1e-9 * pw, 0, "caudal power");
  CHECK_TRUE(a->power_drag < 0 && b->power_drag < 0, "drag dissipates");
  lhObs o1, o2; /* the final states' forces (earth frame) and energies */
  CHECK_TRUE(lh_observe(still, d, &o1) == LH_OK && lh_observe(m2, d2, &o2) == LH_OK, "observe");
  double ef = 0, fs = 0;
  for (int c = 0; c < 4; c++) {
    for (int k = 0; k < 2; k++) ef = fmax(ef, fabs(o2.thrust[c][k] - o1.thrust[c][k]));
    ef = fmax(ef, fabs(o2.thrust_z[c] - o1.thrust_z[c]));
    fs = fmax(fs, fmax(fabs(o1.thrust[c][0]), fabs(o1.thrust[c][1])));
  }
  CHECK_TRUE(ef < 1e-9 * fs && fs > 0, "%s: fluid forces %.3g N apart (scale %.3g N)", what, ef,
             fs);
  CHECK_NEAR(o2.p_drag, o1.p_drag, 1e-9 * pw, 0, "drag power at the end");
  CHECK_NEAR(o2.p_caudal, o1.p_caudal, 1e-9 * pw, 0, "caudal power at the end");
  printf("  powers: motor %.6g / %.6g W, drag %.6g / %.6g W, caudal %.6g / %.6g W\n",
         a->power_motor, b->power_motor, a->power_drag, b->power_drag, a->power_caudal,
         b->power_caudal);
}

static void test_galilean(const char* dir) {
  tm_amphibot3(&m);
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_force3d(m, 1, err, sizeof(err)) == LH_OK, "force3d: %s", err);
  CHECK_TRUE(m->hydro == LH_HYDRO_ALL, "all fluid terms on");
  galilean("AmphiBot III (3-D path)", m, 4, 5e-4);
  char path[1024];
  snprintf(path, sizeof(path), "%s/models/eel3d.json", dir);
  CHECK_TRUE(tm_load_file(&m, path, err, sizeof(err)) == LH_OK, "%s: %s", path, err);
  CHECK_TRUE(m->hydro == LH_HYDRO_ALL, "eel: all fluid terms on");
  galilean("eel3d (pitch joints, buoyancy)", m, 4, 5e-4);
}

/* u(t) = u0 sin(w t) e, a uniform current that changes in time */
typedef struct Wave {
  double u0, w, e[3];
  long calls;
} Wave;

static void wave_fn(double t, const double x[3], double u[3], double dudt[3], void* user) {
  (void)x;
  Wave* wv = user;
  wv->calls++;
  const double s = wv->u0 * sin(wv->w * t), c = wv->u0 * wv->w * cos(wv->w * t);
  for (int k = 0; k < 3; k++) u[k] = s * wv->e[k], dudt[k] = c * wv->e[k];
}

/* A chain of 4 stiff motor modules of neutrally buoyant elliptic segments (centre of buoyancy at
 * the centre of mass), pitch and yaw joints held at 0 by a zero gait amplitude. */
static void rigid_chain(lhModel** mp) {
  tm_elliptic_chain(mp, 4, 1, LH_HYDRO_ALL);
  lhModel* mm = *mp;
  mm->gait.amp = 0;
  snprintf(mm->name, sizeof(mm->name), "rigid chain");
  char err[LH_ERRLEN];
  int st = lh_model_finalize(mm, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "chain: %s", err);
}

static void test_carried(void) {
  rigid_chain(&m);
  CHECK_TRUE(lh_model_is_3d(m) && m->hydro == LH_HYDRO_ALL, "pitch joints: 3-D, all terms");
  Wave wv = {0.3, 2 * M_PI * 0.45, {0.8, 0.5, -0.3}, 0};
  const double ne = sqrt(0.8 * 0.8 + 0.5 * 0.5 + 0.3 * 0.3);
  for (int k = 0; k < 3; k++) wv.e[k] /= ne;
  CHECK_TRUE(lh_data_set_current_fn(d, wave_fn, &wv) == LH_OK, "set the callback");
  lhRunOpts o = lh_run_opts_default();
  o.duration = 3;
  o.dt = 5e-4;
  o.on_sample = on_sample;
  o.every = 25;
  o.on_period = on_period;
  memset(&tr1, 0, sizeof(tr1));
  o.user = &tr1;
  lhResult r;
  CHECK_TRUE(lh_run(m, d, NULL, &o, &r) == LH_OK, "carried: %s", d->msg);
  /* carried: no motion through the water (the trapezoid rule's O(dt^2) of the callback) */
  printf("  last period: speed over ground %.4g m/s, through the water %.3g m/s\n", lastp.speed,
         lastp.speed_water);
  CHECK_TRUE(lastp.speed > 0.01 && lastp.speed_water < 1e-6, "carried: speed %g, water %g",
             lastp.speed, lastp.speed_water);
  o.on_period = NULL;
  CHECK_TRUE(wv.calls > 0, "the callback was called");
  double ev = 0, ej = 0;
  for (int i = 0; i < tr1.n; i++) {
    double u[3], a[3];
    wave_fn(tr1.t[i], tr1.p[i], u, a, &wv);
    for (int k = 0; k < 3; k++) ev = fmax(ev, fabs(tr1.v[i][k] - u[k]));
  }
  for (int j = 0; j < m->njnt; j++) ej = fmax(ej, fabs(d->q[LH_Q3_R + j]));
  printf("neutral rigid chain in u(t) = %.2g sin(%.3g t) m/s, %g s: head velocity %.3g m/s from "
         "the water's, joints %.3g rad\n",
         wv.u0, wv.w, o.duration, ev, ej);
  CHECK_TRUE(ev < 1e-9, "carried: head velocity %.3g m/s from u(t)", ev);
  CHECK_TRUE(ej < 1e-9, "carried: joints stay at 0 (%.3g rad)", ej);
  /* the head's earth velocity at the end: u(t_end) (not a trivial zero) */
  double u[3], a[3];
  wave_fn(r.t_end, tr1.p[0], u, a, &wv);
  CHECK_TRUE(fabs(u[0]) + fabs(u[1]) + fabs(u[2]) > 0.05, "the current moves at the end");
  lh_data_set_current_fn(d, NULL, NULL);

  /* the same run on the planar kernel is refused (the kernel has no currents) */
  tm_amphibot3(&m2);
  lh_data_set_current_fn(d2, wave_fn, &wv);
  o.on_sample = NULL;
  CHECK_TRUE(lh_run(m2, d2, NULL, &o, &r) == LH_ERR_ARG && strstr(d2->msg, "current callback"),
             "a callback on the planar kernel refused: %s", d2->msg);
  lh_data_set_current_fn(d2, NULL, NULL);
}

/* the start: at rest relative to the water (drifting), or over ground */
static void test_start(void) {
  tm_amphibot3(&m);
  const double u[3] = {0.2, 0.1, -0.05};
  char err[LH_ERRLEN];
  CHECK_TRUE(lh_model_set_current(m, u, err, sizeof(err)) == LH_OK, "set: %s", err);
  CHECK_TRUE(lh_data_reset(m, d, NULL) == LH_OK, "reset");
  for (int k = 0; k < 3; k++)
    CHECK_TRUE(d->q[LH_Q3_TWIST + k] == u[k] && d->q[LH_Q3_TWIST + 3 + k] == 0,
               "starts drifting: twist %d", k);
  CHECK_TRUE(lh_model_set_start_ground(m, 1, err, sizeof(err)) == LH_OK, "ground: %s", err);
  CHECK_TRUE(lh_data_reset(m, d, NULL) == LH_OK, "reset");
  for (int k = 0; k < 6; k++) CHECK_TRUE(d->q[LH_Q3_TWIST + k] == 0, "starts at rest: %d", k);
  CHECK_TRUE(lh_model_set_start_ground(m, 2, err, sizeof(err)) == LH_ERR_ARG, "start 2 refused");
}

/* the key, the setter, model show's round trip */
static void test_keys(void) {
  tm_amphibot3(&m);
  char err[LH_ERRLEN];
  char* j0 = lh_model_to_json(m);
  CHECK_TRUE(j0 && !strstr(j0, "environment"), "no current: no environment written");
  const double bad[4][3] = {{0, 100.5, 0}, {-101, 0, 0}, {0, 0, NAN}, {INFINITY, 0, 0}};
  for (int b = 0; b < 4; b++) {
    CHECK_TRUE(lh_model_set_current(m, bad[b], err, sizeof(err)) == LH_ERR_MODEL &&
                   strstr(err, "current"),
               "bad current %d refused: %s", b, err);
    char* j1 = lh_model_to_json(m);
    CHECK_TRUE(j1 && !strcmp(j0, j1) && !lh_model_is_3d(m), "unchanged after a refusal");
    lh_free(j1);
  }
  double g[3];
  lh_model_get_current(m, g);
  CHECK_TRUE(g[0] == 0 && g[1] == 0 && g[2] == 0, "still water");
  /* the file: written only when given, read back the same */
  const double u[3] = {0.25, -0.125, 0.5};
  CHECK_TRUE(lh_model_set_current(m, u, err, sizeof(err)) == LH_OK, "set: %s", err);
  CHECK_TRUE(lh_model_set_start_ground(m, 1, err, sizeof(err)) == LH_OK, "start: %s", err);
  char* j2 = lh_model_to_json(m);
  CHECK_TRUE(j2 && strstr(j2, "\"environment\": {\n    \"current\": [0.25, -0.125, 0.5],\n    "
                              "\"start\": \"ground\"\n  }"),
             "written: %s", j2 ? j2 : "(null)");
  CHECK_TRUE(tm_load_json(&m2, j2, strlen(j2), "round", err, sizeof(err)) == LH_OK, "read: %s",
             err);
  lh_model_get_current(m2, g);
  CHECK_TRUE(g[0] == u[0] && g[1] == u[1] && g[2] == u[2] && m2->start_ground == 1 &&
                 lh_model_is_3d(m2),
             "read back");
  char* j3 = lh_model_to_json(m2);
  CHECK_TRUE(j3 && !strcmp(j2, j3), "round trip");
  /* set_values by component */
  const char* keys[1] = {"environment.current[1]"};
  double val = 0.75, got = 0;
  CHECK_TRUE(lh_model_set_values(m2, 1, keys, &val, m2, err, sizeof(err)) == LH_OK, "set: %s", err);
  CHECK_TRUE(lh_model_get_value(m2, "environment.current[1]", &got, err, sizeof(err)) == LH_OK &&
                 got == 0.75 && m2->current[0] == 0.25,
             "set_values: %g", got);
  val = 150;
  CHECK_TRUE(lh_model_set_values(m2, 1, keys, &val, m2, err, sizeof(err)) == LH_ERR_MODEL &&
                 strstr(err, "environment.current") && strstr(err, "100"),
             "set_values bound: %s", err);
  /* the file's bounds, named by the key */
  const char* files[4] = {"\"current\": [0, 0, 200]", "\"current\": 0.1", "\"current\": [0, 1]",
                          "\"start\": \"air\""};
  for (int f = 0; f < 4; f++) {
    char text[256];
    snprintf(text, sizeof(text),
             "{\"format\": \"lighthill-model\", \"version\": 1, \"modules\": {\"count\": 2, "
             "\"kind\": \"motor\"}, \"segment\": {\"length\": 0.1, \"mass\": 0.2, \"height\": "
             "0.04, \"perimeter\": 0.16}, \"motor\": {\"kp\": 1, \"kd\": 0.01}, "
             "\"environment\": {%s}}",
             files[f]);
    int st = tm_load_json(&m2, text, strlen(text), "bad.json", err, sizeof(err));
    CHECK_TRUE(st != LH_OK && strstr(err, f < 3 ? "environment.current" : "environment.start"),
               "file %d refused naming the key: %s", f, err);
  }
  lh_free(j0);
  lh_free(j2);
  lh_free(j3);
}

int main(int argc, char** argv) {
  d = tm_data_big();
  d2 = tm_data_big();
  test_keys();
  test_start();
  test_carried();
  test_galilean(argc > 1 ? argv[1] : ".");
  lh_model_free(m);
  lh_model_free(m2);
  lh_data_free(d);
  lh_data_free(d2);
  return check_summary("test_current");
}
