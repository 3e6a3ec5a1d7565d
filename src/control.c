/* Controller (paper section 5.2): the gait law (21) and the CPG (23) as corrected in
 * docs/conventions.md, the PD law (22) on the motors and the springs Gamma_j = -K_e r_j (- D_e
 * rdot_j). */
#include "internal.h"
#include "trig.h"

#include <math.h>

/* Smooth start (docs/conventions.md, Fluid density and the smooth start): (1 - cos(pi t / T_r)) / 2
 * for t < T_r, else 1. */
static double ramp(const lhGait* g, double t) {
  if (g->ramp <= 0 || t >= g->ramp) return 1.0;
  if (t <= 0) return 0.0;
  return 0.5 * (1 - lh_cos(M_PI * t / g->ramp));
}

/* eq. (23): the CPG's derivatives at the state q into cpg_dot (6 M entries). */
static void cpg_derivatives(const lhModel* m, const lhGait* g, const double* q, double* cpg_dot) {
  const int M = m->nmotor;
  const double* phi = q + lh_q_cpg(m);
  const double* th = phi + 2 * M;
  const double* thd = th + 2 * M;
  /* D^l = A (1 + alpha)/2, D^r = A (1 - alpha)/2 so that r_d = x^l - x^r converges to
   * A (cos phi + alpha), the sign of (21) (docs/conventions.md, CPG (23)) */
  const double Dl = g->amp * (1 + g->turn) / 2, Dr = g->amp * (1 - g->turn) / 2;
  const double lag = M > 0 ? 2 * M_PI * g->waves / M : 0;
  for (int o = 0; o < 2 * M; o++) {
    int i = o / 2, side = o % 2;
    /* eq. (23): phi_dot = 2 pi nu + sum_j theta_j w sin(phi_j - phi_i - psi_ij) */
    double dphi = 2 * M_PI * g->freq;
    int p = 2 * i + (1 - side); /* the pair's other oscillator, psi = pi */
    dphi += th[p] * g->cpg_w * lh_sin(phi[p] - phi[o] - M_PI);
    if (i > 0) { /* towards the head: psi = +2 pi k / M */
      int u = o - 2;
      dphi += th[u] * g->cpg_w * lh_sin(phi[u] - phi[o] - lag);
    }
    if (i < M - 1) { /* towards the tail: psi = -2 pi k / M */
      int v = o + 2;
      dphi += th[v] * g->cpg_w * lh_sin(phi[v] - phi[o] + lag);
    }
    double D = side ? Dr : Dl;
    cpg_dot[o] = dphi;
    cpg_dot[2 * M + o] = thd[o];
    cpg_dot[4 * M + o] = g->cpg_a * (g->cpg_a / 4 * (D - th[o]) - thd[o]);
  }
}

/* CPG layout per motor i (0-based): oscillators 2i (left) and 2i+1 (right);
 * state [phi (2M) | theta (2M) | theta_dot (2M)] with M motors. */
void lh_control(const lhModel* m, lhData* d, double t, const double* q, double* cpg_dot) {
  const lhGait* g = &d->gait;
  const int n = m->njnt, M = m->nmotor;
  const double* r = q + LH_Q_R;
  const double* rdot = q + lh_q_rdot(m);
  const double s = ramp(g, t);
  if (d->ctrl_mode != LH_CTRL_GAIT) {
    /* set points (or torques) from the caller, held over the step; CPG states still advance */
    for (int i = 1; i <= M; i++) d->rd[i] = d->ctrl_mode == LH_CTRL_SETPOINT ? d->ctrl[i] : 0;
    if (g->cpg && cpg_dot) cpg_derivatives(m, g, q, cpg_dot);
  } else if (!g->cpg && m->dim3) {
    lh_setpoints3d(m, g, t, s, d->rd); /* (21) on the yaw motors, the pitch and roll laws */
  } else if (!g->cpg) {
    /* docs/conventions.md, Gait law (21): r_d,i(t) = A (cos(2 pi (nu t - i k / M)) + alpha), i
     * = 1..M */
    for (int i = 1; i <= M; i++)
      d->rd[i] = s * g->amp * (lh_cos(2 * M_PI * (g->freq * t - i * g->waves / M)) + g->turn);
  } else {
    const double* phi = q + lh_q_cpg(m);
    const double* th = phi + 2 * M;
    if (cpg_dot) cpg_derivatives(m, g, q, cpg_dot);
    for (int i = 1; i <= M; i++) {
      int l = 2 * (i - 1), rr = l + 1;
      double xl = th[l] * (1 + lh_cos(phi[l])), xr = th[rr] * (1 + lh_cos(phi[rr]));
      d->rd[i] = s * (xl - xr);
    }
  }
  /* eq. (22) on the motors, the passive law on the springs */
  for (int j = 1; j <= n; j++) {
    if (m->jnt_kind[j] == LH_JOINT_MOTOR && d->ctrl_mode == LH_CTRL_TORQUE)
      d->tau[j] = d->ctrl[m->jnt_motor[j]];
    else if (m->jnt_kind[j] == LH_JOINT_MOTOR)
      d->tau[j] = m->jnt_kp[j] * (d->rd[m->jnt_motor[j]] - r[j - 1]) - m->jnt_kd[j] * rdot[j - 1];
    else
      d->tau[j] = -m->jnt_ke[j] * r[j - 1] - m->jnt_de[j] * rdot[j - 1];
  }
}
