/* SPDX-License-Identifier: MIT */
/* Controller (paper section 5.2): the gait law (21) and the CPG (23) as corrected in
 * docs/conventions.md, the PD law (22) on the motors and the springs Gamma_j = -K_e r_j (- D_e
 * rdot_j). */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/control.h"
#include "dynamics/lanes_scalar.h"

#include <math.h>
#include <string.h>

/* Smooth start (docs/conventions.md, Fluid density and the smooth start): lh_ramp_factor. */
static double ramp(const lhGait* g, double t) {
  return lh_ramp_factor(g->ramp, t);
}

/* The ideal servo's smooth start (docs/conventions.md, Ideal servo): the quintic smoothstep
 * s(x) = x^3 (10 - 15 x + 6 x^2), x = t / T_r, whose first and second derivatives vanish at both
 * ends, so that the set points are twice differentiable; s[0..2] = s, ds/dt, d2s/dt2. */
static void ramp_c2(const lhGait* g, double t, double s[3]) {
  if (g->ramp <= 0 || t >= g->ramp) {
    s[0] = 1, s[1] = s[2] = 0;
    return;
  }
  if (t <= 0) {
    s[0] = s[1] = s[2] = 0;
    return;
  }
  const double T = g->ramp, x = t / T;
  s[0] = x * x * x * (10 - 15 * x + 6 * x * x);
  s[1] = 30 * x * x * (1 - x) * (1 - x) / T;
  s[2] = 60 * x * (1 - x) * (1 - 2 * x) / (T * T);
}

void lh_law_phases(int M, double waves, double cs[][2]) {
  for (int i = 1; i <= M; i++) lh_sincos(2 * M_PI * (i * waves / M), &cs[i][1], &cs[i][0]);
}

static void cpg_derivatives_axes(const lhModel* m, lhData* d, const lhGait* g, const double* q,
                                 double* cpg_dot);

/* eq. (23): the CPG's derivatives at the state q into cpg_dot (6 M entries), oscillator by
 * oscillator (src/dynamics/planar_lanes.h's formulas, shared with the batch). */
static void cpg_derivatives(const lhModel* m, lhData* d, const lhGait* g, const double* q,
                            double* cpg_dot) {
  if (g->cpg_axes) {
    cpg_derivatives_axes(m, d, g, q, cpg_dot);
    return;
  }
  const int M = m->nmotor;
  const double* phi = q + lh_q_cpg(m);
  const double* th = phi + 2 * M;
  const double* thd = th + 2 * M;
  const double lag = lh_cpg_lag(M, g->waves), mlag = -lag;
  const double Dl = lk_cpg_target(g->amp, g->turn, 0), Dr = lk_cpg_target(g->amp, g->turn, 1);
  for (int o = 0; o < 2 * M; o++) {
    const int i = o / 2, side = o % 2, p = 2 * i + (1 - side);
    double dphi =
        lk_cpg_phase_rate(g->freq, g->cpg_w, th[p], lh_sin(lk_cpg_arg(phi[p], phi[o], M_PI)));
    if (i > 0) /* towards the head */
      dphi = lk_cpg_couple(dphi, g->cpg_w, th[o - 2], lh_sin(lk_cpg_arg(phi[o - 2], phi[o], lag)));
    if (i < M - 1) /* towards the tail */
      dphi = lk_cpg_couple(dphi, g->cpg_w, th[o + 2], lh_sin(lk_cpg_arg(phi[o + 2], phi[o], mlag)));
    cpg_dot[o] = dphi;
    cpg_dot[2 * M + o] = thd[o];
    cpg_dot[4 * M + o] = lk_cpg_amp_accel(g->cpg_a, side ? Dr : Dl, th[o], thd[o]);
  }
}

void lh_cpg_axes(const lhModel* m, const lhGait* g, int* nb, double lag[3], double D[3][2]) {
  int last[3] = {-1, -1, -1}, count[3] = {0, 0, 0};
  for (int j = 1; j <= m->njnt; j++) { /* motors i = jnt_motor[j] head to tail */
    if (!m->jnt_motor[j]) continue;
    const int o = m->jnt_motor[j] - 1, L = lh_axis_law(m->jnt_a[j]);
    nb[3 * o] = L, nb[3 * o + 1] = last[L], nb[3 * o + 2] = -1;
    if (last[L] >= 0) nb[3 * last[L] + 2] = o;
    last[L] = o;
    count[L]++;
  }
  lag[0] = lh_cpg_lag(count[0], g->waves); /* the yaw motors numbered among themselves */
  lag[1] = g->cpg_pitch_lag, lag[2] = g->cpg_roll_lag;
  for (int side = 0; side < 2; side++) {
    D[0][side] = lk_cpg_target(g->amp, g->turn, side);
    const double sg = side ? -1.0 : 1.0; /* D^l,r = (A +- offset) / 2 */
    D[1][side] = (g->cpg_pitch_amp + sg * g->cpg_pitch_offset) / 2;
    D[2][side] = (g->cpg_roll_amp + sg * g->cpg_roll_offset) / 2;
  }
}

/* eq. (23) with a chain per axis law (lhGait.cpg_axes): oscillator o of motor i is coupled to its
 * pair (psi = pi) and to the same side of the neighbours of its law, towards the head with
 * psi = +psi_L and towards the tail with -psi_L; its amplitude set point that of its law. */
static void cpg_derivatives_axes(const lhModel* m, lhData* d, const lhGait* g, const double* q,
                                 double* cpg_dot) {
  const int M = m->nmotor;
  int* nb = d->work->cpg_nb;
  double lag[3], D[3][2];
  lh_cpg_axes(m, g, nb, lag, D);
  const double* phi = q + lh_q_cpg(m);
  const double* th = phi + 2 * M;
  const double* thd = th + 2 * M;
  for (int o = 0; o < 2 * M; o++) {
    const int i = o / 2, side = o % 2, p = 2 * i + (1 - side), L = nb[3 * i];
    const int head = nb[3 * i + 1], tail = nb[3 * i + 2];
    double dphi =
        lk_cpg_phase_rate(g->freq, g->cpg_w, th[p], lh_sin(lk_cpg_arg(phi[p], phi[o], M_PI)));
    if (head >= 0) {
      const int h = 2 * head + side;
      dphi = lk_cpg_couple(dphi, g->cpg_w, th[h], lh_sin(lk_cpg_arg(phi[h], phi[o], lag[L])));
    }
    if (tail >= 0) {
      const int t = 2 * tail + side;
      dphi = lk_cpg_couple(dphi, g->cpg_w, th[t], lh_sin(lk_cpg_arg(phi[t], phi[o], -lag[L])));
    }
    cpg_dot[o] = dphi;
    cpg_dot[2 * M + o] = thd[o];
    cpg_dot[4 * M + o] = lk_cpg_amp_accel(g->cpg_a, D[L][side], th[o], thd[o]);
  }
}

/* The ideal servo's set points and their first two derivatives (docs/conventions.md, Ideal
 * servo): the law (21) differentiated in closed form, or the CPG's output x^l - x^r,
 * x = theta (1 + cos phi), differentiated along the CPG's own equations (23); both times the C^2
 * start s(t). */
static void ideal_setpoints(const lhModel* m, lhData* d, const lhGait* g, double t, const double* q,
                            double* cpg_dot) {
  const int M = m->nmotor;
  double s[3];
  ramp_c2(g, t, s);
  if (!g->cpg && m->dim3) { /* (21) on the yaw motors, the pitch and roll laws (docs/3d.md) */
    lh_setpoints3d_c2(m, g, t, s, d->rd, d->rd_dot, d->rd_ddot);
    return;
  }
  if (!g->cpg) {
    const double w = 2 * M_PI * g->freq;
    for (int i = 1; i <= M; i++) {
      double sn, cn;
      lh_sincos(2 * M_PI * (g->freq * t - i * g->waves / M), &sn, &cn);
      const double X = g->amp * (cn + g->turn), Xd = -g->amp * w * sn, Xdd = -g->amp * w * w * cn;
      d->rd[i] = s[0] * X;
      d->rd_dot[i] = s[1] * X + s[0] * Xd;
      d->rd_ddot[i] = s[2] * X + 2 * s[1] * Xd + s[0] * Xdd;
    }
    return;
  }
  double* qd = cpg_dot ? cpg_dot : d->work->cpg_buf;
  cpg_derivatives(m, d, g, q, qd);
  const double* phi = q + lh_q_cpg(m);
  const double* th = phi + 2 * M;
  const double* thd = th + 2 * M;
  const double* phid = qd;         /* phi_dot */
  const double* thdd = qd + 4 * M; /* theta_ddot */
  double lag = M > 0 ? 2 * M_PI * g->waves / M : 0;
  double lags[3], D[3][2];
  const int* ax = d->work->cpg_nb; /* the per-axis chains (cpg_derivatives filled them) */
  if (g->cpg_axes) lh_cpg_axes(m, g, d->work->cpg_nb, lags, D);
  double X[2], Xd[2], Xdd[2];
  for (int i = 1; i <= M; i++) {
    for (int side = 0; side < 2; side++) {
      const int o = 2 * (i - 1) + side;
      /* phi_ddot: d/dt of (23)'s couplings theta_p w sin(phi_p - phi_o - psi) */
      double phidd = 0;
      int nb[3] = {2 * (i - 1) + (1 - side), i > 1 ? o - 2 : -1, i < M ? o + 2 : -1};
      if (g->cpg_axes) {
        const int* a = ax + 3 * (i - 1);
        nb[1] = a[1] >= 0 ? 2 * a[1] + side : -1;
        nb[2] = a[2] >= 0 ? 2 * a[2] + side : -1;
        lag = lags[a[0]];
      }
      const double psi[3] = {M_PI, lag, -lag};
      for (int k = 0; k < 3; k++) {
        const int p = nb[k];
        if (p < 0) continue;
        double sn, cn;
        lh_sincos(phi[p] - phi[o] - psi[k], &sn, &cn);
        phidd += g->cpg_w * (thd[p] * sn + th[p] * cn * (phid[p] - phid[o]));
      }
      double sp, cp;
      lh_sincos(phi[o], &sp, &cp);
      X[side] = th[o] * (1 + cp);
      Xd[side] = thd[o] * (1 + cp) - th[o] * sp * phid[o];
      Xdd[side] = thdd[o] * (1 + cp) - 2 * thd[o] * sp * phid[o] -
                  th[o] * (cp * phid[o] * phid[o] + sp * phidd);
    }
    const double x = X[0] - X[1], xd = Xd[0] - Xd[1], xdd = Xdd[0] - Xdd[1];
    d->rd[i] = s[0] * x;
    d->rd_dot[i] = s[1] * x + s[0] * xd;
    d->rd_ddot[i] = s[2] * x + 2 * s[1] * xd + s[0] * xdd;
  }
}

/* CPG layout per motor i (0-based): oscillators 2i (left) and 2i+1 (right);
 * state [phi (2M) | theta (2M) | theta_dot (2M)] with M motors. */
LH_CLONES void lh_control(const lhModel* m, lhData* d, double t, const double* q, double* cpg_dot) {
  const lhGait* g = &d->gait;
  const int n = m->njnt, M = m->nmotor;
  const double* r = q + LH_Q_R;
  const double* rdot = q + lh_q_rdot(m);
  const double s = ramp(g, t);
  if (d->ctrl_mode == LH_CTRL_IDEAL) {
    ideal_setpoints(m, d, g, t, q, cpg_dot);
  } else if (d->ctrl_mode != LH_CTRL_GAIT) {
    /* set points (or torques) from the caller, held over the step; CPG states still advance */
    for (int i = 1; i <= M; i++) d->rd[i] = d->ctrl_mode == LH_CTRL_SETPOINT ? d->ctrl[i] : 0;
    if (g->cpg && cpg_dot) cpg_derivatives(m, d, g, q, cpg_dot);
  } else if (!g->cpg && m->dim3) {
    lh_setpoints3d(m, g, t, s, d->rd); /* (21) on the yaw motors, the pitch and roll laws */
  } else if (!g->cpg) {
    /* docs/conventions.md, Gait law (21): r_d,i(t) = A (cos(2 pi (nu t - i k / M)) + alpha), i
     * = 1..M, with cos(theta - phi_i) = cos theta cos phi_i + sin theta sin phi_i, theta =
     * 2 pi nu t and the phases phi_i = 2 pi i k / M kept from one call to the next */
    if (d->law_m != M || memcmp(&d->law_waves, &g->waves, sizeof(double))) {
      lh_law_phases(M, g->waves, d->law_cs);
      d->law_waves = g->waves;
      d->law_m = M;
    }
    double s0, c0;
    lh_sincos(2 * M_PI * (g->freq * t), &s0, &c0);
    /* (the gait's values and the arrays in locals: d->rd may be anywhere for the compiler) */
    const double amp = g->amp, turn = g->turn;
    const double(*restrict cs)[2] = (const double(*)[2])d->law_cs;
    double* restrict rd = d->rd;
    for (int i = 1; i <= M; i++) rd[i] = lk_law(s, amp, c0, s0, cs[i][0], cs[i][1], turn);
  } else {
    const double* phi = q + lh_q_cpg(m);
    const double* th = phi + 2 * M;
    if (cpg_dot) cpg_derivatives(m, d, g, q, cpg_dot);
    for (int i = 1; i <= M; i++) {
      const int l = 2 * (i - 1), rr = l + 1;
      d->rd[i] = lk_cpg_out(s, th[l], lh_cos(phi[l]), th[rr], lh_cos(phi[rr]));
    }
  }
  /* eq. (22) on the motors (cut by the servo's limits with m->saturate), the passive law on the
   * springs */
  int nsat = 0;
  const int mode = d->ctrl_mode;
  /* (the arrays in restrict locals: disjoint, as when they were the model's and lhData's own
   * members; the servo's test made once) */
  const int* restrict kind = m->jnt_kind, * restrict motor = m->jnt_motor;
  const double* restrict kp = m->jnt_kp, * restrict kd = m->jnt_kd;
  const double* restrict ke = m->jnt_ke, * restrict de = m->jnt_de;
  const double* restrict rj = r, * restrict rdj = rdot, * restrict rdp = d->rd;
  double* restrict tau = d->tau;
  const int sat = m->saturate && m->torque_limit > 0;
  for (int j = 1; j <= n; j++) {
    if (kind[j] == LH_JOINT_MOTOR && mode == LH_CTRL_IDEAL)
      tau[j] = 0; /* solved for by the recursion (lh_forward) */
    else if (kind[j] == LH_JOINT_MOTOR && mode == LH_CTRL_TORQUE)
      tau[j] = d->ctrl[motor[j]];
    else if (kind[j] == LH_JOINT_MOTOR) {
      const double pd = lk_pd(kp[j], kd[j], rdp[motor[j]], rj[j - 1], rdj[j - 1]);
      tau[j] = sat ? lh_servo_torque(m, pd, rdj[j - 1], &nsat) : pd;
    } else
      tau[j] = lk_spring(ke[j], de[j], rj[j - 1], rdj[j - 1]);
  }
  d->saturated = nsat;
}
