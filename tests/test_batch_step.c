/* SPDX-License-Identifier: MIT */
/* Robots stepped in lockstep (lhBatchSim) against each robot alone with lh_step, bit for bit:
 * the state, the clock, the status and the message of every robot, for law and CPG gaits (on the
 * lanes), set points, torques and the ideal servo (lh_step), gaits changed between calls, robots
 * that diverge (frozen, the others unchanged), resets of some, on 1 and 3 threads and with the
 * lanes off; and the refusals. */
#include "check.h"
#include "lighthill/experiments.h"
#include "lighthill/lighthill.h"
#include "model_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N = 11 };

static lhGait gait(double freq, double amp_deg, double waves, double turn) {
  lhGait g = lh_gait_default();
  g.freq = freq;
  g.amp = amp_deg * M_PI / 180;
  g.waves = waves;
  g.turn = turn;
  return g;
}

/* robot i's gait, mode and inputs at call c (the same for the batch and the reference) */
static void setup(const lhModel* m, int i, int c, lhGait* g, int* mode, double* ctrl) {
  *g = gait(0.5 + 0.1 * i + 0.05 * c, 15 + 2 * i, 0.5 + 0.1 * (i % 4), 0.05 * (i % 3) - 0.05);
  g->cpg = i % 3 == 1;
  if (i == 4) g->ramp = 0.3;
  *mode = i == 7   ? LH_CTRL_SETPOINT
          : i == 8 ? LH_CTRL_TORQUE
          : i == 9 ? LH_CTRL_IDEAL
                   : LH_CTRL_GAIT;
  for (int k = 0; k < m->nmotor; k++)
    ctrl[k] = *mode == LH_CTRL_TORQUE ? 0.05 * sin(0.7 * k + c) : 0.2 * cos(0.3 * k + c);
}

typedef struct {
  double q[N][256], t[N];
  int st[N];
  char msg[N][LH_ERRLEN];
} Snap;

/* ncalls calls of k steps of the batch (threads, lanes) and of N lone robots; robot 5 gets a
 * NaN joint rate before call 2 when poison, robot 3 a rate of 1e6 rad/s, robot 8 a huge torque. */
static void run(const lhModel* m, int threads, int lanes, int poison, Snap* out, Snap* ref) {
  char err[LH_ERRLEN];
  lhBatchSim* B = NULL;
  int st = lh_batchsim_new(m, N, NULL, threads, &B, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "lh_batchsim_new: %s", err);
  if (st) return;
  CHECK_TRUE(lh_batchsim_configure(B, threads, lanes, err, sizeof(err)) == LH_OK, "%s", err);
  lhBatchSimArrays a = lh_batchsim_arrays(B);
  const int nq = a.nq, M = a.nmotor, rdot = 6 + m->njnt;
  lhData* d[N];
  for (int i = 0; i < N; i++) d[i] = lh_data_new(m);
  const double dt = 5e-4;
  for (int c = 0; c < 4; c++) {
    for (int i = 0; i < N; i++) {
      lhGait g;
      int mode;
      double ctrl[64];
      setup(m, i, c, &g, &mode, ctrl);
      if (c == 0) { /* both from rest with the gait (the ideal servo: on its set points) */
        unsigned char mask[N] = {0};
        mask[i] = 1;
        lh_batchsim_reset(B, mask, &g, err, sizeof(err));
        lh_data_reset(m, d[i], &g);
      }
      a.gait[i] = g, d[i]->gait = g;
      a.mode[i] = mode, d[i]->ctrl_mode = mode;
      for (int k = 0; k < M; k++) {
        a.ctrl[i * M + k] = mode == LH_CTRL_SETPOINT ? ctrl[k] : 0;
        a.tau[i * M + k] = mode == LH_CTRL_TORQUE ? ctrl[k] : 0;
        d[i]->ctrl[k + 1] = ctrl[k];
      }
    }
    if (poison && c == 2) {
      a.q[5 * nq + rdot + 1] = NAN, d[5]->q[rdot + 1] = NAN;
      a.q[3 * nq + rdot + 2] = 1e6, d[3]->q[rdot + 2] = 1e6; /* beyond the bound of a rate */
      for (int k = 0; k < M; k++) a.tau[8 * M + k] = d[8]->ctrl[k + 1] = 1e9;
    }
    const long k = 150 + 37 * c;
    st = lh_batchsim_step(B, dt, k, NULL, err, sizeof(err));
    CHECK_TRUE(st == LH_OK, "lh_batchsim_step: %s", err);
    for (int i = 0; i < N; i++) {
      if (ref->st[i]) continue; /* frozen */
      for (long s = 0; s < k; s++) {
        int r = lh_step(m, d[i], dt);
        if (r) {
          ref->st[i] = r;
          snprintf(ref->msg[i], LH_ERRLEN, "%s", d[i]->msg);
          break;
        }
      }
    }
  }
  for (int i = 0; i < N; i++) {
    memcpy(out->q[i], a.q + i * nq, nq * sizeof(double));
    memcpy(ref->q[i], d[i]->q, nq * sizeof(double));
    out->t[i] = a.time[i], ref->t[i] = d[i]->time;
    out->st[i] = a.status[i];
    snprintf(out->msg[i], LH_ERRLEN, "%s", lh_batchsim_message(B, i));
    lh_data_free(d[i]);
  }
  lh_batchsim_free(B);
}

static void compare(const Snap* a, const Snap* b, int nq, const char* what) {
  for (int i = 0; i < N; i++) {
    CHECK_TRUE(!memcmp(a->q[i], b->q[i], nq * sizeof(double)) && !memcmp(&a->t[i], &b->t[i], 8),
               "%s: robot %d: x %.17g t %.17g vs x %.17g t %.17g", what, i, a->q[i][0], a->t[i],
               b->q[i][0], b->t[i]);
    CHECK_TRUE(a->st[i] == b->st[i] && !strcmp(a->msg[i], b->msg[i]),
               "%s: robot %d: status %d '%s' vs %d '%s'", what, i, a->st[i], a->msg[i], b->st[i],
               b->msg[i]);
  }
}

static void test_model(const lhModel* m, const char* name) {
  static Snap s1, r1, s3, r3, s0, r0, sp, rp, spn, rpn;
  char what[160];
  const int nq = lh_state_size(m);
  memset(&r1, 0, sizeof(r1)), memset(&r3, 0, sizeof(r3)), memset(&r0, 0, sizeof(r0));
  memset(&rp, 0, sizeof(rp)), memset(&rpn, 0, sizeof(rpn));
  run(m, 1, 1, 0, &s1, &r1);
  snprintf(what, sizeof(what), "%s: 1 thread, lanes, against lh_step", name);
  compare(&s1, &r1, nq, what);
  run(m, 3, 1, 0, &s3, &r3);
  snprintf(what, sizeof(what), "%s: 3 threads against 1", name);
  compare(&s3, &s1, nq, what);
  run(m, 2, 0, 0, &s0, &r0);
  snprintf(what, sizeof(what), "%s: no lanes against lanes", name);
  compare(&s0, &s1, nq, what);
  for (int i = 0; i < N; i++) CHECK_TRUE(s1.st[i] == LH_OK, "%s: robot %d ran", name, i);
  /* a NaN in robot 5 (on the lanes), a huge torque on robot 8: frozen, the others unchanged */
  run(m, 3, 1, 1, &sp, &rp);
  snprintf(what, sizeof(what), "%s: poisoned, against lh_step", name);
  compare(&sp, &rp, nq, what);
  run(m, 1, 0, 1, &spn, &rpn);
  snprintf(what, sizeof(what), "%s: poisoned, no lanes", name);
  compare(&spn, &sp, nq, what);
  CHECK_TRUE(sp.st[5] == LH_ERR_SINGULAR && strstr(sp.msg[5], "at t = "),
             "%s: robot 5 (NaN) frozen: %d '%s'", name, sp.st[5], sp.msg[5]);
  CHECK_TRUE(sp.st[3] == LH_ERR_DIVERGED && strstr(sp.msg[3], "diverged at t = "),
             "%s: robot 3 (a rate of 1e6 rad/s) diverged: %d '%s'", name, sp.st[3], sp.msg[3]);
  CHECK_TRUE(sp.st[8] == LH_ERR_DIVERGED, "%s: robot 8 diverged: %d '%s'", name, sp.st[8],
             sp.msg[8]);
  for (int i = 0; i < N; i++)
    if (i != 3 && i != 5 && i != 8)
      CHECK_TRUE(!memcmp(sp.q[i], s1.q[i], nq * sizeof(double)) && sp.st[i] == LH_OK,
                 "%s: robot %d is as without the poison", name, i);
}

static void test_refusals(const lhModel* m) {
  char err[LH_ERRLEN] = "";
  lhBatchSim* B = NULL;
  CHECK_TRUE(lh_batchsim_new(m, 0, NULL, 1, &B, err, sizeof(err)) == LH_ERR_ARG && !B,
             "n = 0 refused: %s", err);
  lhGait g = lh_gait_default();
  g.freq = -1;
  CHECK_TRUE(lh_batchsim_new(m, 2, &g, 1, &B, err, sizeof(err)) == LH_ERR_MODEL && !B,
             "a bad gait refused: %s", err);
  CHECK_TRUE(lh_batchsim_new(m, 3, NULL, 1, &B, err, sizeof(err)) == LH_OK, "%s", err);
  lhBatchSimArrays a = lh_batchsim_arrays(B);
  CHECK_TRUE(lh_batchsim_step(B, NAN, 1, NULL, err, sizeof(err)) == LH_ERR_ARG && strstr(err, "dt"),
             "NaN dt refused: %s", err);
  CHECK_TRUE(lh_batchsim_step(B, 5e-4, -1, NULL, err, sizeof(err)) == LH_ERR_ARG, "nsteps < 0");
  a.gait[1].freq = 1000; /* 2 steps a period */
  CHECK_TRUE(lh_batchsim_step(B, 5e-4, 1, NULL, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "robot 1: gait freq"),
             "robot 1's gait refused: %s", err);
  CHECK_TRUE(a.time[0] == 0, "nothing stepped on a refusal");
  a.gait[1] = lh_gait_default();
  a.mode[2] = 17;
  CHECK_TRUE(lh_batchsim_step(B, 5e-4, 1, NULL, err, sizeof(err)) == LH_ERR_ARG &&
                 strstr(err, "robot 2"),
             "robot 2's mode refused: %s", err);
  a.mode[2] = LH_CTRL_GAIT;
  CHECK_TRUE(lh_batchsim_step(B, 5e-4, 3, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(a.time[2] == 3 * 5e-4 || fabs(a.time[2] - 1.5e-3) < 1e-15, "stepped: %g", a.time[2]);
  const unsigned char active[3] = {1, 0, 1}; /* robot 1 left alone */
  const double t1 = a.time[1];
  CHECK_TRUE(lh_batchsim_step(B, 5e-4, 2, active, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(a.time[1] == t1 && a.time[0] > t1, "only the active robots stepped");
  unsigned char mask[3] = {0, 1, 0};
  CHECK_TRUE(lh_batchsim_reset(B, mask, NULL, err, sizeof(err)) == LH_OK, "%s", err);
  CHECK_TRUE(a.time[1] == 0 && a.time[0] > 0, "reset of robot 1 only");
  CHECK_TRUE(lh_batchsim_robot(B, 3) == NULL && lh_batchsim_message(B, -1) == NULL, "range");
  lh_batchsim_free(B);
}

int main(int argc, char** argv) {
  lhModel* m = NULL;
  char err[LH_ERRLEN];
  tm_amphibot3(&m);
  if (!m) return 1;
  test_model(m, "amphibot3");
  test_refusals(m);
  char path[4096];
  snprintf(path, sizeof(path), "%s/models/eel12.json", argc > 1 ? argv[1] : ".");
  int st = tm_load_file(&m, path, err, sizeof(err));
  CHECK_TRUE(st == LH_OK, "%s: %s", path, err);
  if (st == LH_OK) test_model(m, "eel12");
  lh_model_free(m);
  return check_summary("test_batch_step");
}
