/* The pipeline and the integrator: controller -> kinematics -> hydrodynamics -> recursion,
 * then classical RK4 (a Butcher tableau as data) with a fixed step. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int lh_data_reset(const lhModel* m, lhData* d, const lhGait* g) {
  if (!m || !d || !m->finalized) return LH_ERR_ARG;
  const lhGait* gg = g ? g : &m->gait;
  int st = lh_gait_check(gg, d->msg, sizeof(d->msg));
  if (st) return st;
  d->time = 0;
  d->nq = lh_state_size(m);
  memset(d->q, 0, sizeof(d->q));
  d->gait = *gg;
  d->msg[0] = 0;
  d->ctrl_mode = LH_CTRL_GAIT;
  memset(d->ctrl, 0, sizeof(d->ctrl));
  /* docs/conventions.md, CPG (23): start each left/right pair in anti-phase, on the travelling
   * wave's phases phi^l_i = -2 pi i k / M, so that the CPG's steady output is (21) itself */
  const int M = m->nmotor;
  double* phi = d->q + lh_q_cpg(m);
  for (int i = 1; i <= M; i++) {
    phi[2 * (i - 1)] = -2 * M_PI * i * gg->waves / M;
    phi[2 * (i - 1) + 1] = phi[2 * (i - 1)] + M_PI;
  }
  return LH_OK;
}

int lh_forward(const lhModel* m, lhData* d, double t, const double* q, double* qdot) {
  const int n = m->njnt, M = m->nmotor;
  const double* eta0_in = q + 3;
  double eta0[6] = {eta0_in[0], eta0_in[1], 0, 0, 0, eta0_in[2]};
  lh_control(m, d, t, q, d->gait.cpg ? qdot + lh_q_cpg(m) : NULL);
  if (!d->gait.cpg)
    for (int k = 0; k < 6 * M; k++) qdot[lh_q_cpg(m) + k] = 0;
  lh_kinematics(m, d, q + LH_Q_R, q + lh_q_rdot(m), eta0);
  lh_hydro(m, d);
  int st = lh_recursion(m, d);
  if (st) return st;
  /* head pose: d/dt (x, y) = R(yaw) (V_x, V_y), d/dt yaw = Omega_z (exact planar rotation) */
  double c = cos(q[2]), s = sin(q[2]);
  qdot[0] = c * eta0[0] - s * eta0[1];
  qdot[1] = s * eta0[0] + c * eta0[1];
  qdot[2] = eta0[5];
  qdot[3] = d->eta_dot[0][0];
  qdot[4] = d->eta_dot[0][1];
  qdot[5] = d->eta_dot[0][5];
  for (int j = 1; j <= n; j++) {
    qdot[LH_Q_R + j - 1] = q[lh_q_rdot(m) + j - 1];
    qdot[lh_q_rdot(m) + j - 1] = d->rddot[j];
  }
  return LH_OK;
}

/* Classical RK4: c = (0, 1/2, 1/2, 1), a_{i,i-1} = c_i, b = (1, 2, 2, 1)/6. */
static const double rk4_c[4] = {0, 0.5, 0.5, 1};
static const double rk4_b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};

/* Name the first offending entry of a state vector. */
static void where(const lhModel* m, int k, char* buf, size_t len) {
  const int n = m->njnt;
  static const char* head[6] = {"x", "y", "yaw", "V_x", "V_y", "Omega_z"};
  if (k < 6)
    snprintf(buf, len, "head (body 0) %s", head[k]);
  else if (k < 6 + n)
    snprintf(buf, len, "joint %d angle r_%d (between bodies %d and %d)", k - 5, k - 5, k - 6,
             k - 5);
  else if (k < 6 + 2 * n)
    snprintf(buf, len, "joint %d rate rdot_%d (between bodies %d and %d)", k - 5 - n, k - 5 - n,
             k - 6 - n, k - 5 - n);
  else
    snprintf(buf, len, "CPG oscillator %d", (k - 6 - 2 * n) % (2 * m->nmotor));
}

/* The bound of entry k of the state beyond which it is taken as blown up. */
static double bound(const lhModel* m, int k) {
  const int n = m->njnt;
  if (k < 3) return 1e9;         /* position, m; yaw, rad */
  if (k < 6) return 1e3;         /* head twist, m/s, rad/s */
  if (k < 6 + n) return 1e3;     /* joint angle, rad */
  if (k < 6 + 2 * n) return 1e5; /* joint rate, rad/s */
  return 1e9;                    /* CPG */
}

/* -1 when the state is finite and within bounds; else the entry that is furthest beyond its
 * bound (non-finite counts as infinitely far), looking at the joints first (rates, then angles,
 * then the head and the CPG), so that a joint that blows up and drags the head with it is the
 * one named. */
static int bad_entry(const lhModel* m, const double* q, int nq) {
  const int n = m->njnt;
  int worst = -1;
  double wr = 1;
  for (int pass = 0; pass < 4; pass++) {
    int lo = pass == 0 ? 6 + n : pass == 1 ? 6 : pass == 2 ? 0 : 6 + 2 * n;
    int hi = pass == 0 ? 6 + 2 * n : pass == 1 ? 6 + n : pass == 2 ? 6 : nq;
    for (int k = lo; k < hi; k++) {
      double ratio = isfinite(q[k]) ? fabs(q[k]) / bound(m, k) : INFINITY;
      if (ratio > wr) wr = ratio, worst = k;
    }
  }
  return worst;
}

int lh_state_check(const lhModel* m, const double* q, int nq, double t, double dt, char* msg,
                   size_t len) {
  int bad = bad_entry(m, q, nq);
  if (bad < 0) return LH_OK;
  char w[128];
  where(m, bad, w, sizeof(w));
  snprintf(msg, len, "diverged at t = %.6g s in %s (value %g); try a smaller dt (%g s now)", t, w,
           q[bad], dt);
  return LH_ERR_DIVERGED;
}

int lh_step_k0(const lhModel* m, lhData* d, double dt, const double* k0) {
  const int nq = d->nq;
  const double t = d->time;
  double k[4][LH_MAXSTATE], qtmp[LH_MAXSTATE]; /* on the stack: no allocation, no state */
  if (k0) memcpy(k[0], k0, nq * sizeof(double));
  for (int s = k0 ? 1 : 0; s < 4; s++) {
    const double* qs = d->q;
    if (s > 0) {
      for (int i = 0; i < nq; i++) qtmp[i] = d->q[i] + rk4_c[s] * dt * k[s - 1][i];
      qs = qtmp;
    }
    int st = lh_forward(m, d, t + rk4_c[s] * dt, qs, k[s]);
    if (st) {
      snprintf(d->msg, sizeof(d->msg),
               "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)", t,
               s + 1, dt);
      return st;
    }
  }
  for (int i = 0; i < nq; i++)
    qtmp[i] = d->q[i] + dt * (rk4_b[0] * k[0][i] + rk4_b[1] * k[1][i] + rk4_b[2] * k[2][i] +
                              rk4_b[3] * k[3][i]);
  if (lh_state_check(m, qtmp, nq, t + dt, dt, d->msg, sizeof(d->msg))) return LH_ERR_DIVERGED;
  memcpy(d->q, qtmp, nq * sizeof(double));
  d->time = t + dt;
  return LH_OK;
}

int lh_step(const lhModel* m, lhData* d, double dt) {
  return lh_step_k0(m, d, dt, NULL);
}
