/* SPDX-License-Identifier: MIT */
/* Robots stepped from a controller (lhBatchSim, lighthill/experiments.h; docs/api.md, Batch
 * stepping): n robots of one model, each with its lhData, stepped in lockstep. The state, clock
 * and inputs live in contiguous arrays (row i robot i) that a binding reads and writes in place;
 * a step copies a robot's row into its lhData, advances it and copies it back. Robots in
 * LH_CTRL_GAIT of a model the lanes run (lh_batch_supported) go LH_BATCH_WIDTH at a time through
 * lh_batch_step_lanes (src/parallel/batch.c), law and CPG robots apart; the others through
 * lh_step. The lanes perform each robot's operations of lh_step in the same order (tests/
 * test_batch_step.c), and no robot's numbers meet another's, so the bits do not depend on the
 * threads, the grouping or the other robots. */
#include "internal.h"
#include "lighthill/experiments.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define W LH_BATCH_WIDTH

struct lhBatchSim {
  lhModel* m; /* the batch's copy */
  int n, nq, nmotor, njnt;
  int nth, lanes, lanes_ok; /* workers; lanes wanted; the model runs on them */
  double *q, *time, *ctrl, *tau;
  int *mode, *status;
  lhGait* gait;
  lhGait* checked;         /* the gait each robot's last check passed */
  double* checked_dt;      /* and its dt (NaN: none yet) */
  lhData** d;              /* [n] each robot's */
  lhBatch** bw;            /* [nth] the workers' lanes */
  int *order, *item, *len; /* [n] robots by item; each item's first entry in order, its count */
  int nitem;
};

static void fail(char* err, size_t errlen, const char* fmt, const char* a, int i) {
  if (err && errlen) snprintf(err, errlen, fmt, a, i);
}

void lh_batchsim_free(lhBatchSim* B) {
  if (!B) return;
  if (B->d)
    for (int i = 0; i < B->n; i++) lh_data_free(B->d[i]);
  if (B->bw)
    for (int t = 0; t < B->nth; t++) lh_batch_free(B->bw[t]);
  free(B->d);
  free(B->bw);
  free(B->q);
  free(B->time);
  free(B->ctrl);
  free(B->tau);
  free(B->mode);
  free(B->status);
  free(B->gait);
  free(B->checked);
  free(B->checked_dt);
  free(B->order);
  free(B->item);
  free(B->len);
  lh_model_free(B->m);
  free(B);
}

static lhRunOpts lanes_opts(void) {
  lhRunOpts o = lh_run_opts_default(); /* RK4, PD servo, no callbacks */
  o.integrator = LH_INT_RK4;
  o.servo = LH_SERVO_PD;
  return o;
}

int lh_batchsim_configure(lhBatchSim* B, int threads, int lanes, char* err, size_t errlen) {
  if (!B || threads < 0 || threads > 4096 || (lanes != 0 && lanes != 1)) {
    fail(err, errlen, "batch: need threads in 0..4096 and lanes 0 or 1%s", "", 0);
    return LH_ERR_ARG;
  }
  int nth = 1;
#ifdef _OPENMP
  nth = threads > 0 ? threads : omp_get_max_threads();
#endif
  if (nth < 1) nth = 1;
  lhBatch** bw = calloc((size_t)nth, sizeof(lhBatch*));
  int ok = bw != NULL;
  for (int t = 0; ok && t < nth; t++)
    ok = (bw[t] = lh_batch_new()) && !lh_batch_reserve(bw[t], B->m);
  if (!ok) {
    if (bw)
      for (int t = 0; t < nth; t++) lh_batch_free(bw[t]);
    free(bw);
    fail(err, errlen, "batch: out of memory for %s%d workers", "", nth);
    return LH_ERR_NOMEM;
  }
  if (B->bw)
    for (int t = 0; t < B->nth; t++) lh_batch_free(B->bw[t]);
  free(B->bw);
  B->bw = bw;
  B->nth = nth;
  B->lanes = lanes;
  return LH_OK;
}

int lh_batchsim_new(const lhModel* m, int n, const lhGait* g, int threads, lhBatchSim** out,
                    char* err, size_t errlen) {
  if (out) *out = NULL;
  if (!out || !m || !m->finalized || n < 1) {
    fail(err, errlen, "batch: need a finalized model, n >= 1 robots%s (n = %d)", "", n);
    return LH_ERR_ARG;
  }
  const lhGait g0 = g ? *g : lh_model_gait(m);
  char buf[LH_ERRLEN];
  if (lh_gait_check(&g0, buf, sizeof(buf)) || lh_gait_model_check(m, &g0, buf, sizeof(buf))) {
    fail(err, errlen, "batch: %s%.0d", buf, 0);
    return LH_ERR_MODEL;
  }
  lhBatchSim* B = calloc(1, sizeof(*B));
  if (!B) {
    fail(err, errlen, "batch: out of memory%s%.0d", "", 0);
    return LH_ERR_NOMEM;
  }
  const size_t N = (size_t)n;
  B->n = n;
  B->m = lh_model_copy(m);
  int ok = B->m != NULL;
  if (ok) {
    B->nq = lh_state_size(m), B->nmotor = m->nmotor, B->njnt = m->njnt;
    const size_t nm = m->nmotor > 0 ? (size_t)m->nmotor : 1;
    B->q = calloc(N * (size_t)B->nq, sizeof(double));
    B->time = calloc(N, sizeof(double));
    B->ctrl = calloc(N * nm, sizeof(double));
    B->tau = calloc(N * nm, sizeof(double));
    B->mode = calloc(N, sizeof(int));
    B->status = calloc(N, sizeof(int));
    B->gait = calloc(N, sizeof(lhGait));
    B->checked = calloc(N, sizeof(lhGait));
    B->checked_dt = calloc(N, sizeof(double));
    B->d = calloc(N, sizeof(lhData*));
    B->order = calloc(N, sizeof(int));
    B->item = calloc(N, sizeof(int));
    B->len = calloc(N, sizeof(int));
    ok = B->q && B->time && B->ctrl && B->tau && B->mode && B->status && B->gait && B->checked &&
         B->checked_dt && B->d && B->order && B->item && B->len;
  }
  for (int i = 0; ok && i < n; i++) ok = (B->d[i] = lh_data_new(B->m)) != NULL;
  if (ok) {
    for (int i = 0; i < n; i++) B->gait[i] = g0;
    lhRunOpts o = lanes_opts();
    B->lanes_ok = lh_batch_supported(B->m, &o);
    if (lh_batchsim_reset(B, NULL, NULL, err, errlen)) ok = 0;
  }
  if (!ok || lh_batchsim_configure(B, threads, 1, err, errlen)) {
    if (!ok) fail(err, errlen, "batch: out of memory for %s%d robots", "", n);
    lh_batchsim_free(B);
    return LH_ERR_NOMEM;
  }
  *out = B;
  return LH_OK;
}

lhBatchSimArrays lh_batchsim_arrays(lhBatchSim* B) {
  lhBatchSimArrays a;
  memset(&a, 0, sizeof(a));
  if (!B) return a;
  a.n = B->n, a.nq = B->nq, a.nmotor = B->nmotor, a.njnt = B->njnt;
  a.q = B->q, a.time = B->time, a.ctrl = B->ctrl, a.tau = B->tau;
  a.mode = B->mode, a.gait = B->gait, a.status = B->status;
  return a;
}

const lhModel* lh_batchsim_model(const lhBatchSim* B) {
  return B ? B->m : NULL;
}

/* Robot i's row into its lhData (what lh_step reads). */
static lhData* sync_in(lhBatchSim* B, int i) {
  lhData* d = B->d[i];
  const int M = B->nmotor;
  d->time = B->time[i];
  memcpy(d->q, B->q + (size_t)i * B->nq, (size_t)B->nq * sizeof(double));
  d->gait = B->gait[i];
  d->ctrl_mode = B->mode[i];
  const double* c = B->mode[i] == LH_CTRL_TORQUE ? B->tau : B->ctrl;
  for (int k = 0; k < M; k++) d->ctrl[k + 1] = c[(size_t)i * M + k];
  return d;
}

static void sync_out(lhBatchSim* B, int i) {
  const lhData* d = B->d[i];
  B->time[i] = d->time;
  memcpy(B->q + (size_t)i * B->nq, d->q, (size_t)B->nq * sizeof(double));
}

lhData* lh_batchsim_robot(lhBatchSim* B, int i) {
  return B && i >= 0 && i < B->n ? sync_in(B, i) : NULL;
}

const char* lh_batchsim_message(const lhBatchSim* B, int i) {
  return B && i >= 0 && i < B->n ? B->d[i]->msg : NULL;
}

int lh_batchsim_reset(lhBatchSim* B, const unsigned char* mask, const lhGait* g, char* err,
                      size_t errlen) {
  if (!B) return LH_ERR_ARG;
  char buf[LH_ERRLEN];
  if (g && (lh_gait_check(g, buf, sizeof(buf)) || lh_gait_model_check(B->m, g, buf, sizeof(buf)))) {
    fail(err, errlen, "reset: %s%.0d", buf, 0);
    return LH_ERR_ARG;
  }
  const int M = B->nmotor;
  for (int i = 0; i < B->n; i++) {
    if (mask && !mask[i]) continue;
    const lhGait gi = g ? *g : B->gait[i];
    lhData* d = B->d[i];
    if (lh_data_reset(B->m, d, &gi)) { /* (a gait of the robot's that the model refuses) */
      fail(err, errlen, "reset: robot %s%d: its gait is refused", "", i);
      return LH_ERR_ARG;
    }
    B->gait[i] = gi;
    sync_out(B, i);
    for (int k = 0; k < M; k++) B->ctrl[(size_t)i * M + k] = B->tau[(size_t)i * M + k] = 0;
    B->status[i] = LH_OK;
    d->msg[0] = 0;
  }
  return LH_OK;
}

/* Robot i ready to step with dt: its mode and (when changed) its gait checked. */
static int check_robot(lhBatchSim* B, int i, double dt, char* err, size_t errlen) {
  char buf[LH_ERRLEN];
  const int mode = B->mode[i];
  if (mode != LH_CTRL_GAIT && lh_ctrl_check(B->m, mode, buf, sizeof(buf))) {
    if (err && errlen) snprintf(err, errlen, "robot %d: %s", i, buf);
    return LH_ERR_ARG;
  }
  if (B->checked_dt[i] == dt && !memcmp(&B->checked[i], &B->gait[i], sizeof(lhGait))) return LH_OK;
  if (lh_run_check(B->m, &B->gait[i], dt, buf, sizeof(buf))) {
    if (err && errlen) snprintf(err, errlen, "robot %d: %s", i, buf);
    return LH_ERR_ARG;
  }
  B->checked[i] = B->gait[i];
  B->checked_dt[i] = dt;
  return LH_OK;
}

/* Robot i on the lanes? */
static int on_lanes(const lhBatchSim* B, int i) {
  return B->lanes && B->lanes_ok && B->mode[i] == LH_CTRL_GAIT;
}

/* The work items of a step: the live lane robots LH_BATCH_WIDTH at a time (law, then CPG), then
 * every other live robot alone. */
static void plan(lhBatchSim* B, const unsigned char* active) {
  int k = 0;
  B->nitem = 0;
  for (int kind = 0; kind < 3; kind++) {
    int in_item = 0;
    for (int i = 0; i < B->n; i++) {
      if (B->status[i] != LH_OK || (active && !active[i])) continue;
      const int lane = on_lanes(B, i);
      const int want = kind < 2 ? lane && (B->gait[i].cpg != 0) == (kind == 1) : !lane;
      if (!want) continue;
      if (kind == 2 || in_item == 0) {
        B->item[B->nitem] = k;
        B->len[B->nitem] = 0;
        B->nitem++;
      }
      B->order[k++] = i;
      B->len[B->nitem - 1]++;
      in_item = kind == 2 ? 0 : (in_item + 1) % W;
    }
  }
}

static void run_item(lhBatchSim* B, int it, int tid, double dt, long nsteps) {
  const int* idx = B->order + B->item[it];
  const int nl = B->len[it];
  if (nl >= 2 && on_lanes(B, idx[0])) { /* (one robot alone: lh_step is cheaper than 4 lanes) */
    lhData* d[W] = {NULL};
    int st[W] = {0};
    for (int w = 0; w < nl; w++) d[w] = sync_in(B, idx[w]);
    lh_batch_step_lanes(B->m, B->bw[tid], d, nl, dt, nsteps, st); /* (sized at configure) */
    for (int w = 0; w < nl; w++) {
      sync_out(B, idx[w]);
      B->status[idx[w]] = st[w];
    }
    return;
  }
  const int i = idx[0];
  lhData* d = sync_in(B, i);
  for (long s = 0; s < nsteps; s++) {
    const int st = lh_step(B->m, d, dt);
    if (st) {
      B->status[i] = st;
      break;
    }
  }
  sync_out(B, i);
}

int lh_batchsim_step(lhBatchSim* B, double dt, long nsteps, const unsigned char* active, char* err,
                     size_t errlen) {
  if (!B) return LH_ERR_ARG;
  if (!(dt > 0) || !isfinite(dt) || nsteps < 0 || (double)nsteps > LH_MAX_STEPS) {
    if (err && errlen)
      snprintf(err, errlen, "step: need dt finite > 0 (%g s) and 0 <= nsteps <= %.0f (%ld)", dt,
               (double)LH_MAX_STEPS, nsteps);
    return LH_ERR_ARG;
  }
  for (int i = 0; i < B->n; i++)
    if (B->status[i] == LH_OK && (!active || active[i]) && check_robot(B, i, dt, err, errlen))
      return LH_ERR_ARG;
  if (nsteps == 0) return LH_OK;
  plan(B, active);
  const int nitem = B->nitem;
  const int nth = B->nth < nitem ? B->nth : nitem;
  if (nth <= 1) {
    for (int it = 0; it < nitem; it++) run_item(B, it, 0, dt, nsteps);
    return LH_OK;
  }
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
  for (int it = 0; it < nitem; it++) run_item(B, it, omp_get_thread_num(), dt, nsteps);
#endif
  return LH_OK;
}

int lh_batchsim_observe(lhBatchSim* B, lhObs* out) {
  if (!B || !out) return LH_ERR_ARG;
  const int n = B->n;
  const int nth = B->nth < n ? B->nth : n;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(nth > 0 ? nth : 1)
#endif
  for (int i = 0; i < n; i++) {
    lhData* d = sync_in(B, i);
    if (lh_observe(B->m, d, &out[i])) {
      double* v = (double*)&out[i];
      memset(&out[i], 0, sizeof(out[i]));
      for (size_t k = 0; k < offsetof(lhObs, saturated) / sizeof(double); k++) v[k] = NAN;
      out[i].saturated = -1;
      double* z = out[i].thrust_z;
      for (int k = 0; k < 4; k++) z[k] = NAN;
      out[i].immersed_fraction = out[i].ground_normal = out[i].ground_friction = NAN;
    }
  }
  (void)nth;
  return LH_OK;
}
