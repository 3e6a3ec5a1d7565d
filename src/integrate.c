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
  d->k0_valid = 0;
  /* note 7: start each left/right pair in anti-phase, on the travelling wave's phases
   * phi^l_i = -2 pi i k / M, so that the CPG's steady output is (21) itself */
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

/* A state is taken as blown up when it is not finite or leaves these bounds. */
static int bad_entry(const lhModel* m, const double* q, int nq) {
  const int n = m->njnt;
  for (int k = 0; k < nq; k++) {
    double v = q[k], lim;
    if (!isfinite(v)) return k;
    if (k < 3)
      lim = 1e9; /* position, m; yaw, rad */
    else if (k < 6)
      lim = 1e3; /* head twist, m/s, rad/s */
    else if (k < 6 + n)
      lim = 1e3; /* joint angle, rad */
    else if (k < 6 + 2 * n)
      lim = 1e5; /* joint rate, rad/s */
    else
      lim = 1e9;
    if (fabs(v) > lim) return k;
  }
  return -1;
}

int lh_step(const lhModel* m, lhData* d, double dt) {
  const int nq = d->nq;
  const double t = d->time;
  /* the first stage is the observation lh_observe may have made at this very (t, q) */
  int s0 = d->k0_valid && d->k0_t == t && !memcmp(d->k0_q, d->q, nq * sizeof(double));
  d->k0_valid = 0;
  for (int s = s0; s < 4; s++) {
    const double* qs = d->q;
    if (s > 0) {
      for (int k = 0; k < nq; k++) d->qtmp[k] = d->q[k] + rk4_c[s] * dt * d->k[s - 1][k];
      qs = d->qtmp;
    }
    int st = lh_forward(m, d, t + rk4_c[s] * dt, qs, d->k[s]);
    if (st) {
      snprintf(d->msg, sizeof(d->msg), "singular articulated inertia at t = %.6g s", t);
      return st;
    }
  }
  for (int k = 0; k < nq; k++)
    d->qtmp[k] = d->q[k] + dt * (rk4_b[0] * d->k[0][k] + rk4_b[1] * d->k[1][k] +
                                 rk4_b[2] * d->k[2][k] + rk4_b[3] * d->k[3][k]);
  int bad = bad_entry(m, d->qtmp, nq);
  if (bad >= 0) {
    char w[128];
    where(m, bad, w, sizeof(w));
    snprintf(d->msg, sizeof(d->msg),
             "diverged at t = %.6g s in %s (value %g); try a smaller dt (%g s now)", t + dt, w,
             d->qtmp[bad], dt);
    return LH_ERR_DIVERGED;
  }
  memcpy(d->q, d->qtmp, nq * sizeof(double));
  d->time = t + dt;
  return LH_OK;
}
