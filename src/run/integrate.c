/* SPDX-License-Identifier: MIT */
/* The pipeline and the integrators: controller -> kinematics -> hydrodynamics -> recursion,
 * then classical RK4 (a Butcher tableau as data) with a fixed step, or the embedded
 * Dormand-Prince 5(4) pair (its tableau as data) with a PI step-size controller and dense output
 * (docs/integrators.md). */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/lanes_scalar.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int lh_data_reset(const lhModel* m, lhData* d, const lhGait* g) {
  if (!m || !d || !m->finalized) return LH_ERR_ARG;
  if (!lh_fits(m, d)) {
    snprintf(d->msg, sizeof(d->msg),
             "lh_data_reset: the data was made for a smaller model (%d bodies, %d motors; this "
             "one has %d and %d): lh_data_new(m)",
             d->nbody_cap, d->nmotor_cap, m->nbody, m->nmotor);
    return LH_ERR_ARG;
  }
  const lhGait* gg = g ? g : &m->gait;
  int st = lh_gait_check(gg, d->msg, sizeof(d->msg));
  if (st) return st;
  lh_data_clear(d); /* every output too: entries a model never writes stay 0 */
  d->nq = lh_state_size(m);
  d->gait = *gg;
  d->ctrl_mode = LH_CTRL_GAIT;
  /* docs/conventions.md, CPG (23): start each left/right pair in anti-phase, on the travelling
   * wave's phases phi^l_i = -2 pi i k / M, so that the CPG's steady output is (21) itself */
  const int M = m->nmotor;
  if (m->dim3) d->q[3] = 1; /* 3-D: the head's unit quaternion, (1, 0, 0, 0) */
  /* docs/conventions.md, Currents: at rest relative to the water */
  if (m->dim3) lh_current_start(m, d);
  double* phi = d->q + lh_q_cpg(m) + (m->dim3 ? LH_Q3_SHIFT : 0);
  if (gg->cpg_axes) { /* a chain per axis law: phi^l = -k psi_L, k = 1..M_L (docs/3d.md) */
    int* nb = d->work->cpg_nb;
    double lag[3], D[3][2];
    lh_cpg_axes(m, gg, nb, lag, D);
    for (int i = 0; i < M; i++) {
      int k = 1;
      for (int h = nb[3 * i + 1]; h >= 0; h = nb[3 * h + 1]) k++;
      phi[2 * i] = -k * lag[nb[3 * i]];
      phi[2 * i + 1] = phi[2 * i] + M_PI;
    }
    return LH_OK;
  }
  for (int i = 1; i <= M; i++) {
    phi[2 * (i - 1)] = -2 * M_PI * i * gg->waves / M;
    phi[2 * (i - 1) + 1] = phi[2 * (i - 1)] + M_PI;
  }
  return LH_OK;
}

/* lh_forward; with cpg_zeros = 0 and the law's set points, the CPG block of qdot (zero) is not
 * written (lh_step_k0 leaves that block of the state alone). */
/* cpg_zeros: fill the CPG block of qdot with the law's zeros (lh_step_k0 leaves that block alone);
 * inner: an RK4 stage whose outputs the next stage overwrites (lh_recursion_inner) */
static inline __attribute__((always_inline)) int forward(const lhModel* m, lhData* d, double t,
                                                         const double* q, double* qdot,
                                                         const int cpg_zeros, const int inner) {
  const int n = m->njnt, M = m->nmotor;
  const double* eta0_in = q + 3;
  double eta0[6] = {eta0_in[0], eta0_in[1], 0, 0, 0, eta0_in[2]};
  lh_control(m, d, t, q, d->gait.cpg ? qdot + lh_q_cpg(m) : NULL);
  if (!d->gait.cpg && cpg_zeros)
    for (int k = 0; k < 6 * M; k++) qdot[lh_q_cpg(m) + k] = 0;
  lh_kinematics(m, d, q + LH_Q_R, q + lh_q_rdot(m), eta0);
  lh_hydro(m, d);
  int st;
  if (d->ctrl_mode == LH_CTRL_IDEAL) { /* the motors' accelerations imposed (hybrid dynamics) */
    int* imp = d->work->fwd_imp;
    imp[0] = 0;
    for (int j = 1; j <= n; j++) {
      imp[j] = m->jnt_kind[j] == LH_JOINT_MOTOR;
      if (imp[j]) d->rddot[j] = d->rd_ddot[m->jnt_motor[j]];
    }
    st = lh_recursion_hybrid(m, d, imp);
  } else {
    st = inner ? lh_recursion_inner(m, d) : lh_recursion(m, d);
  }
  if (st) return st;
  /* head pose: d/dt (x, y) = R(yaw) (V_x, V_y), d/dt yaw = Omega_z (exact planar rotation) */
  double c, s;
  lh_sincos(q[2], &s, &c);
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

/* LH_ERR_ARG with d->msg when d was made for a smaller model than m. */
static int data_refused(const lhModel* m, lhData* d, const char* fn) {
  snprintf(d->msg, sizeof(d->msg),
           "%s: the data was made for a smaller model (%d bodies, %d motors; this one has %d and "
           "%d): lh_data_new(m)",
           fn, d->nbody_cap, d->nmotor_cap, m->nbody, m->nmotor);
  return LH_ERR_ARG;
}

int lh_forward(const lhModel* m, lhData* d, double t, const double* q, double* qdot) {
  if (!lh_fits(m, d)) return data_refused(m, d, "lh_forward");
  if (d->ctrl_mode != LH_CTRL_GAIT && lh_ctrl_check(m, d->ctrl_mode, d->msg, sizeof(d->msg)))
    return LH_ERR_ARG;
  if (m->dim3) return lh_forward3d(m, d, t, q, qdot);
  return forward(m, d, t, q, qdot, 1, 0);
}

/* Classical RK4: lh_rk4_c, lh_rk4_b (src/internal.h). */

/* Name the first offending entry of a state vector. */
static void where(const lhModel* m, int k, char* buf, size_t len) {
  const int n = m->njnt;
  static const char* head[6] = {"x", "y", "yaw", "V_x", "V_y", "Omega_z"};
  static const char* head3[13] = {"x",   "y",   "z",   "q_w",     "q_x",     "q_y",    "q_z",
                                  "V_x", "V_y", "V_z", "Omega_x", "Omega_y", "Omega_z"};
  if (m->dim3 && k < LH_Q3_R) {
    snprintf(buf, len, "head (body 0) %s", head3[k]);
    return;
  }
  if (m->dim3) k -= LH_Q3_SHIFT; /* the joint and CPG blocks as in the planar layout */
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
  int edge[6];
  lh_state_blocks(m, k + 1, edge); /* (the last edge, nq, is not compared) */
  int b = 0;
  while (b < 4 && k >= edge[b + 1]) b++;
  return lh_state_bound[b];
}

/* -1 when the state is finite and within bounds; else the entry that is furthest beyond its
 * bound (non-finite counts as infinitely far), looking at the joints first (rates, then angles,
 * then the head and the CPG), so that a joint that blows up and drags the head with it is the
 * one named. */
LH_CLONES static int bad_entry(const lhModel* m, const double* q, int nq) {
  const int n = m->njnt;
  /* the common case first: every entry finite and within its bound (NaN fails <=) */
  int edge[6], ok = 1;
  lh_state_blocks(m, nq, edge);
  for (int b = 0; b < 5; b++)
    for (int k = edge[b]; k < edge[b + 1]; k++) ok &= fabs(q[k]) <= lh_state_bound[b];
  if (ok) return -1;
  int worst = -1;
  double wr = 1;
  const int q0 = edge[2]; /* the first joint angle: 6, or 13 for a 3-D model */
  for (int pass = 0; pass < 4; pass++) {
    int lo = pass == 0 ? q0 + n : pass == 1 ? q0 : pass == 2 ? 0 : q0 + 2 * n;
    int hi = pass == 0 ? q0 + 2 * n : pass == 1 ? q0 + n : pass == 2 ? q0 : nq;
    for (int k = lo; k < hi; k++) {
      double ratio = isfinite(q[k]) ? fabs(q[k]) / bound(m, k) : INFINITY;
      if (ratio > wr) wr = ratio, worst = k;
    }
  }
  return worst;
}

/* 1 when the divergence at t may be the start of gait g: the law (21) without a smooth start
 * jumps its set points from 0 at t = 0 (within the first tenth of a period). */
static int start_jumps(const lhGait* g, double t) {
  return g && !g->cpg && g->ramp == 0 && g->freq > 0 && t <= 0.1 / g->freq &&
         (g->amp != 0 || g->pitch_amp != 0 || g->pitch_offset != 0 || g->roll_amp != 0 ||
          g->roll_offset != 0);
}
#define LH_RAMP_HINT "give the gait a smooth start (--ramp, gait.ramp)"

int lh_state_check(const lhModel* m, const lhGait* g, const double* q, int nq, double t, double dt,
                   char* msg, size_t len) {
  int bad = bad_entry(m, q, nq);
  if (bad < 0) return LH_OK;
  char w[128];
  where(m, bad, w, sizeof(w));
  /* What to change. A step well inside what the stiffest joint needs (lh_stable_dt) is not what
   * failed: the motion is violent, and most often it is the start of a gait without a smooth
   * start, whose set points jump at t = 0, against stiff gains; a smaller dt fails the same way. */
  int j = 0;
  const double hs = lh_stable_dt(m, &j);
  const int inside = isfinite(hs) && j >= 1 && dt <= hs / LH_DT_WELL_INSIDE;
  const int jump = start_jumps(g, t);
  const char* ramp = LH_RAMP_HINT;
  char gains[120] = "";
  if (j >= 1) {
    const int motor = m->jnt_kind[j] == LH_JOINT_MOTOR;
    snprintf(gains, sizeof(gains), "joint %d: %s = %g, %s = %g", j, motor ? "K_p" : "K_e",
             motor ? m->jnt_kp[j] : m->jnt_ke[j], motor ? "K_d" : "D_e",
             motor ? m->jnt_kd[j] : m->jnt_de[j]);
  }
  if (!inside)
    snprintf(msg, len, "diverged at t = %.6g s in %s (value %g); try a smaller dt (%g s now)%s%s",
             t, w, q[bad], dt, jump ? ", or, as the gait's set points jump at t = 0, " : "",
             jump ? ramp : "");
  else if (jump)
    snprintf(msg, len,
             "diverged at t = %.6g s in %s (value %g), with dt = %g s well inside the %.3g s the "
             "stiffest joint needs (%s): the start is violent, not the step too long: the set "
             "points jump at t = 0 (amplitude %g deg, no ramp) against these gains; %s, or lower "
             "the gains or the amplitude",
             t, w, q[bad], dt, hs, gains, g->amp * 180 / M_PI, ramp);
  else
    snprintf(msg, len,
             "diverged at t = %.6g s in %s (value %g), with dt = %g s well inside the %.3g s the "
             "stiffest joint needs (%s): the motion is violent: lower the gains, the amplitude or "
             "the drag, or start more smoothly (a longer ramp: --ramp, gait.ramp); a smaller dt "
             "helps only where a force other than the joints' is stiff",
             t, w, q[bad], dt, hs, gains);
  return LH_ERR_DIVERGED;
}

LH_CLONES int lh_step_k0(const lhModel* m, lhData* d, double dt, const double* k0) {
  if (m->dim3) return lh_step3d(m, d, dt, k0); /* RK4 on the Lie group (docs/3d.md) */
  /* under the law (21) the CPG block of the state has a zero derivative: it is left as it is
   * rather than added 0 (docs/conventions.md, State) */
  const int nq = d->gait.cpg ? d->nq : lh_q_cpg(m);
  const double t = d->time;
  double **k = d->work->rk_k, *qtmp = d->work->rk_tmp; /* d's scratch: no allocation */
  if (k0) memcpy(k[0], k0, nq * sizeof(double));
  for (int s = k0 ? 1 : 0; s < 4; s++) {
    const double* qs = d->q;
    if (s > 0) {
      for (int i = 0; i < nq; i++) qtmp[i] = lk_rk4_stage(d->q[i], lh_rk4_c[s], dt, k[s - 1][i]);
      qs = qtmp;
    }
    /* (lh_step's last stage is a full evaluation: after a step, d's outputs are those of its last
     * stage, docs/api.md; with k0, lh_run evaluates the new state next, so no stage needs them) */
    int st = forward(m, d, t + lh_rk4_c[s] * dt, qs, k[s], 0, s < 3 || k0 != NULL);
    if (st) {
      snprintf(d->msg, sizeof(d->msg),
               "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)", t,
               s + 1, dt);
      return st;
    }
  }
  for (int i = 0; i < nq; i++)
    qtmp[i] = lk_rk4_update(d->q[i], dt, lh_rk4_b, k[0][i], k[1][i], k[2][i], k[3][i]);
  if (lh_state_check(m, &d->gait, qtmp, nq, t + dt, dt, d->msg, sizeof(d->msg)))
    return LH_ERR_DIVERGED;
  memcpy(d->q, qtmp, nq * sizeof(double));
  d->time = t + dt;
  return LH_OK;
}

int lh_step(const lhModel* m, lhData* d, double dt) {
  if (!lh_fits(m, d)) return data_refused(m, d, "lh_step");
  if (d->ctrl_mode != LH_CTRL_GAIT && lh_ctrl_check(m, d->ctrl_mode, d->msg, sizeof(d->msg)))
    return LH_ERR_ARG;
  return lh_step_k0(m, d, dt, NULL);
}

/* ---- Dormand-Prince 5(4) (docs/integrators.md) ------------------------------------------ */

/* The DOPRI5 tableau (Dormand & Prince 1980; Hairer, Norsett & Wanner, Solving ODEs I, II.5):
 * nodes c, stages a (row s holds a_{s,0..s-1}), the 5th-order weights b (= row 6 of a: FSAL, the
 * seventh stage is f at the new state), e = b - b_hat with b_hat the embedded 4th-order weights,
 * and the coefficients d of the continuous extension of order 4 (Hairer's dense output). */
static const double dp_c[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
static const double dp_a[7][6] = {
    {0},
    {1.0 / 5},
    {3.0 / 40, 9.0 / 40},
    {44.0 / 45, -56.0 / 15, 32.0 / 9},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
static const double dp_e[7] = {71.0 / 57600,      0,          -71.0 / 16695, 71.0 / 1920,
                               -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
static const double dp_d[7] = {-12715105075.0 / 11282082432.0,  0,
                               87487479700.0 / 32700410799.0,   -10690763975.0 / 1880347072.0,
                               701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0,
                               69997945.0 / 29380423.0};

/* ---- on the Lie group: the orientation of a 3-D model (docs/3d.md, State and integrator) ---- */

/* u' = dexp^-1_{-u}(Omega) = Omega + 1/2 u x Omega + c(theta) u x (u x Omega), theta = |u|, with
 * c = (1 - (theta/2) cot(theta/2)) / theta^2 = 1/12 + theta^2/720 + theta^4/30240 + ... in full:
 * the rate of the rotation vector u of R = R_0 exp(hat(u)) whose body angular velocity is Omega.
 * (RK4's truncation after 1/12 leaves an O(h^5) local error, too much for a 5th-order step.)
 * Planar (u parallel to Omega): u' = Omega exactly. */
static void dexpinv_full(double out[3], const double u[3], const double W[3]) {
  const double th2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  double c;
  if (th2 < 1e-4) {
    c = 1.0 / 12 + th2 * (1.0 / 720 + th2 / 30240);
  } else {
    const double half = 0.5 * sqrt(th2);
    c = (1 - half * cos(half) / sin(half)) / th2;
  }
  const double a[3] = {u[1] * W[2] - u[2] * W[1], u[2] * W[0] - u[0] * W[2],
                       u[0] * W[1] - u[1] * W[0]};
  const double b[3] = {u[1] * a[2] - u[2] * a[1], u[2] * a[0] - u[0] * a[2],
                       u[0] * a[1] - u[1] * a[0]};
  for (int k = 0; k < 3; k++) out[k] = W[k] + 0.5 * a[k] + c * b[k];
}

/* The quaternion q0 (x) exp(u), renormalised against rounding, into q. */
static void quat_step(double q[4], const double q0[4], const double u[3]) {
  lh_quat_mul_exp(q, q0, u);
  const double nrm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; i++) q[i] /= nrm;
}

void lh_dp54_bind(lhDp54* w, lhData* d) {
  w->y0 = d->work->dp_y0;
  w->y1 = d->work->dp_y1;
  for (int s = 0; s < 7; s++) w->k[s] = d->work->dp_k[s];
}

int lh_dp54_attempt(const lhModel* m, lhData* d, lhDp54* w, double t1, double rtol, double atol) {
  const int nq = w->nq;
  double* ys = d->work->dp_ys;
  const double h = t1 - w->t0;
  w->h = h;
  w->t1 = t1;
  /* 3-D: Munthe-Kaas, the vector entries as they are, the orientation q0 (x) exp(u_s) with
   * u_s = h sum_j a_sj ku_j, ku_j = dexp^-1_{-u_j}(Omega_j) (u_0 = 0: ku_0 = Omega at y0) */
  w->dim3 = m->dim3;
  if (w->dim3)
    for (int c = 0; c < 3; c++) w->ku[0][c] = w->y0[LH_Q3_TWIST + 3 + c];
  for (int s = 1; s < 7; s++) {
    double* y = s == 6 ? w->y1 : ys;
    for (int i = 0; i < nq; i++) {
      double acc = 0;
      for (int j = 0; j < s; j++) acc += dp_a[s][j] * w->k[j][i];
      y[i] = w->y0[i] + h * acc;
    }
    double u[3];
    if (w->dim3) {
      for (int c = 0; c < 3; c++) {
        double acc = 0;
        for (int j = 0; j < s; j++) acc += dp_a[s][j] * w->ku[j][c];
        u[c] = h * acc;
      }
      quat_step(y + 3, w->y0 + 3, u);
      if (s == 6) memcpy(w->u1, u, sizeof(u));
    }
    /* the stages at c = 1 at t1 itself, so that k[6] is f at the sample time t1 exactly */
    const double ts = dp_c[s] == 1 ? t1 : w->t0 + dp_c[s] * h;
    if (lh_forward(m, d, ts, y, w->k[s])) {
      snprintf(d->msg, sizeof(d->msg),
               "singular articulated inertia at t = %.6g s (DP54 stage %d of a step of %g s)",
               w->t0, s + 1, h);
      w->evals += s;
      return LH_ERR_SINGULAR;
    }
    if (w->dim3) dexpinv_full(w->ku[s], u, y + LH_Q3_TWIST + 3);
  }
  w->evals += 6;
  /* error norm: RMS over the state of err_i / (atol + rtol max(|y0_i|, |y1_i|)); 3-D: the
   * quaternion's four entries replaced by the rotation increment's three, each against
   * atol + rtol (rad; the rotation's natural size) */
  double sum = 0, worst = -1;
  w->worst = 0;
  if (w->dim3)
    for (int c = 0; c < 3; c++) {
      double e = 0;
      for (int j = 0; j < 7; j++) e += dp_e[j] * w->ku[j][c];
      const double r = h * e / (atol + rtol), ar = isfinite(r) ? fabs(r) : INFINITY;
      sum += r * r;
      if (ar > worst) worst = ar, w->worst = 4 + c; /* named as q_x, q_y, q_z */
    }
  for (int i = 0; i < nq; i++) {
    if (w->dim3 && i >= 3 && i < 7) continue;
    double e = 0;
    for (int j = 0; j < 7; j++) e += dp_e[j] * w->k[j][i];
    e *= h;
    const double sc = atol + rtol * fmax(fabs(w->y0[i]), fabs(w->y1[i]));
    const double r = e / sc, ar = isfinite(r) ? fabs(r) : INFINITY;
    sum += r * r;
    if (ar > worst) worst = ar, w->worst = i;
  }
  w->err = sqrt(sum / (w->dim3 ? nq - 1 : nq));
  if (!isfinite(w->err)) w->err = INFINITY;
  return LH_OK;
}

void lh_dp54_dense(const lhDp54* w, double theta, double* y) {
  const double h = w->h, t1 = 1 - theta;
  for (int i = 0; i < w->nq; i++) {
    const double y0 = w->y0[i], dy = w->y1[i] - w->y0[i];
    const double bspl = h * w->k[0][i] - dy;
    const double r4 = dy - h * w->k[6][i] - bspl;
    double r5 = 0;
    for (int j = 0; j < 7; j++) r5 += dp_d[j] * w->k[j][i];
    r5 *= h;
    y[i] = y0 + theta * (dy + t1 * (bspl + theta * (r4 + t1 * r5)));
  }
  if (w->dim3) { /* the same continuous extension of u (u(0) = 0, u(1) = u1), then q0 (x) exp(u) */
    double u[3];
    for (int c = 0; c < 3; c++) {
      const double dy = w->u1[c], bspl = h * w->ku[0][c] - dy;
      const double r4 = dy - h * w->ku[6][c] - bspl;
      double r5 = 0;
      for (int j = 0; j < 7; j++) r5 += dp_d[j] * w->ku[j][c];
      r5 *= h;
      u[c] = theta * (dy + t1 * (bspl + theta * (r4 + t1 * r5)));
    }
    quat_step(y + 3, w->y0 + 3, u);
  }
}

/* The PI controller (Gustafsson; Hairer-Wanner II.4): after an accepted step
 * fac = 0.9 err^-alpha err_prev^beta, after a rejected one the I-part 0.9 err^-1/5 alone and no
 * growth until a step is accepted; fac bounded to [LH_DP_FACMIN, LH_DP_FACMAX]. */
#define LH_DP_SAFE 0.9
#define LH_DP_ALPHA (0.7 / 5)
#define LH_DP_BETA (0.4 / 5)
#define LH_DP_FACMIN 0.2
#define LH_DP_FACMAX 5.0

double lh_dp54_initial_h(const lhModel* m, lhData* d, lhDp54* w, double rtol, double atol,
                         double hmax) {
  const int nq = w->nq;
  double d0 = 0, d1 = 0, *ys = d->work->ih_ys, *f1 = d->work->ih_f1;
  memset(ys, 0, sizeof(double) * (size_t)d->nq_cap);
  for (int i = 0; i < nq; i++) {
    const double sc = atol + rtol * fabs(w->y0[i]);
    d0 += (w->y0[i] / sc) * (w->y0[i] / sc);
    d1 += (w->k[0][i] / sc) * (w->k[0][i] / sc);
  }
  d0 = sqrt(d0 / nq), d1 = sqrt(d1 / nq);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (hmax > 0 && h0 > hmax) h0 = hmax;
  for (int i = 0; i < nq; i++) ys[i] = w->y0[i] + h0 * w->k[0][i];
  if (m->dim3) { /* the orientation moved on the group, q0 (x) exp(h0 Omega) */
    double u[3];
    for (int c = 0; c < 3; c++) u[c] = h0 * w->y0[LH_Q3_TWIST + 3 + c];
    quat_step(ys + 3, w->y0 + 3, u);
  }
  w->evals++;
  if (lh_forward(m, d, w->t0 + h0, ys, f1)) return h0;
  double d2 = 0;
  for (int i = 0; i < nq; i++) {
    const double sc = atol + rtol * fabs(w->y0[i]), r = (f1[i] - w->k[0][i]) / sc;
    d2 += r * r;
  }
  d2 = sqrt(d2 / nq) / h0;
  const double dm = fmax(d1, d2);
  double h1 = dm <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / dm, 1.0 / 5);
  double h = fmin(100 * h0, h1);
  if (!isfinite(h)) h = h0;
  if (hmax > 0 && h > hmax) h = hmax;
  return h;
}

int lh_dp54_advance(const lhModel* m, lhData* d, lhDp54* w, double* h, double* err_prev,
                    double rtol, double atol, double t_stop, double grid) {
  int rejected_now = 0;
  for (;;) {
    double hh = *h, t1;
    if (t_stop - w->t0 <= hh) {
      t1 = t_stop, hh = t_stop - w->t0;
    } else if (grid > 0 && hh >= 8 * grid) {
      /* a step of 8 sample intervals or more ends on the nearest sample time (changing it by
       * 6 % at most), where its last stage is that sample's evaluation; after a rejection on the
       * one below, so that the retry is shorter */
      const double u = (w->t0 + hh) / grid;
      t1 = (rejected_now ? floor(u) : floor(u + 0.5)) * grid;
      if (t1 <= w->t0) t1 = w->t0 + hh;
      hh = t1 - w->t0;
    } else {
      t1 = w->t0 + hh;
    }
    if (!(hh >= LH_DP_HMIN)) {
      if (rejected_now) { /* shrunk by rejections: w->err and w->worst are the last attempt's */
        char wh[128];
        where(m, w->worst, wh, sizeof(wh));
        snprintf(d->msg, sizeof(d->msg),
                 "diverged at t = %.6g s: the DP54 step size fell to %.3g s, below the minimum of "
                 "%g s, after rejected steps, the last with an error estimate %.3g times the "
                 "tolerance, largest in %s; the problem is too stiff or singular there (rtol = "
                 "%g, atol = %g)%s",
                 w->t0, hh, LH_DP_HMIN, w->err, wh, rtol, atol,
                 start_jumps(&d->gait, w->t0)
                     ? "; the gait's set points jump at t = 0: " LH_RAMP_HINT
                     : "");
      } else { /* no attempt yet: the step proposed from the start or from the accepted steps */
        snprintf(d->msg, sizeof(d->msg),
                 "diverged at t = %.6g s: the DP54 step size %s is %.3g s, below the minimum of "
                 "%g s, before any attempt; the problem is too stiff there (rtol = %g, atol = "
                 "%g)%s",
                 w->t0,
                 *err_prev > 0 || w->steps > 0 ? "proposed after the last accepted step"
                                               : "at the start",
                 hh, LH_DP_HMIN, rtol, atol,
                 start_jumps(&d->gait, w->t0)
                     ? "; the gait's set points jump at t = 0: " LH_RAMP_HINT
                     : "");
      }
      return LH_ERR_DIVERGED;
    }
    int st = lh_dp54_attempt(m, d, w, t1, rtol, atol);
    if (st) return st;
    if (w->err <= 1) {
      /* accepted: propose the next step */
      const double err = fmax(w->err, 1e-10), ep = fmax(*err_prev, 1e-4);
      double fac = LH_DP_SAFE * pow(err, -LH_DP_ALPHA) * pow(ep, LH_DP_BETA);
      fac = fmin(LH_DP_FACMAX, fmax(LH_DP_FACMIN, fac));
      if (rejected_now) fac = fmin(fac, 1.0);
      const double hnext = hh * fac;
      /* a step shortened to end on t_stop or a sample time, that could have grown, keeps the
       * longer proposal it was shortened from (else the controller would be trapped on the
       * sample grid) */
      *h = hh < *h && fac >= 1 ? fmax(*h, hnext) : hnext;
      *err_prev = w->err;
      w->steps++;
      int bad = bad_entry(m, w->y1, w->nq);
      if (bad >= 0) {
        char wh[128];
        where(m, bad, wh, sizeof(wh));
        snprintf(d->msg, sizeof(d->msg),
                 "diverged at t = %.6g s in %s (value %g); try a smaller rtol (%g now)%s",
                 w->t0 + hh, wh, w->y1[bad], rtol,
                 start_jumps(&d->gait, w->t0 + hh)
                     ? ", or, as the gait's set points jump at t = 0, " LH_RAMP_HINT
                     : "");
        return LH_ERR_DIVERGED;
      }
      return LH_OK;
    }
    w->rejected++;
    rejected_now = 1;
    if (w->rejected > LH_DP_MAXREJECT) {
      char wh[128];
      where(m, w->worst, wh, sizeof(wh));
      snprintf(d->msg, sizeof(d->msg),
               "diverged at t = %.6g s: more than %d rejected DP54 steps (last h = %.3g s, "
               "error %.3g times the tolerance, largest in %s)",
               w->t0, LH_DP_MAXREJECT, hh, w->err, wh);
      return LH_ERR_DIVERGED;
    }
    double fac = isfinite(w->err) ? LH_DP_SAFE * pow(w->err, -1.0 / 5) : LH_DP_FACMIN;
    *h = hh * fmax(LH_DP_FACMIN, fmin(1.0, fac));
  }
}

lhAdaptive lh_adaptive_default(void) {
  lhAdaptive a;
  memset(&a, 0, sizeof(a));
  a.rtol = LH_DP54_RTOL;
  a.atol = LH_DP54_ATOL;
  return a;
}

int lh_tol_check(double rtol, double atol, char* err, size_t errlen) {
  if (!(rtol >= 1e-12 && rtol <= 0.1)) {
    if (err && errlen) snprintf(err, errlen, "rtol: %g must be in [1e-12, 0.1]", rtol);
    return LH_ERR_ARG;
  }
  if (!(atol > 0 && atol <= 1)) {
    if (err && errlen) snprintf(err, errlen, "atol: %g must be in (0, 1]", atol);
    return LH_ERR_ARG;
  }
  return LH_OK;
}

int lh_step_adaptive(const lhModel* m, lhData* d, lhAdaptive* a) {
  if (!m || !d || !a) return LH_ERR_ARG;
  if (!lh_fits(m, d)) return data_refused(m, d, "lh_step_adaptive");
  int st = lh_tol_check(a->rtol, a->atol, d->msg, sizeof(d->msg));
  if (st) return st;
  lhDp54 w; /* on the stack, its arrays in d's scratch: no allocation */
  lh_dp54_bind(&w, d);
  w.nq = d->nq;
  w.t0 = d->time;
  w.evals = w.steps = 0;
  w.rejected = a->rejected;
  w.err = 0;
  w.worst = 0;
  memcpy(w.y0, d->q, (size_t)w.nq * sizeof(double));
  /* the first stage fresh: the caller may have changed the gait or the controls */
  st = lh_forward(m, d, w.t0, w.y0, w.k[0]);
  w.evals = 1;
  if (st) {
    snprintf(d->msg, sizeof(d->msg), "singular articulated inertia at t = %.6g s", w.t0);
    a->rhs_evals += w.evals;
    return st;
  }
  if (!(a->h > 0)) a->h = lh_dp54_initial_h(m, d, &w, a->rtol, a->atol, a->h_max);
  st = lh_dp54_advance(m, d, &w, &a->h, &a->err_prev, a->rtol, a->atol,
                       a->h_max > 0 ? w.t0 + a->h_max : INFINITY, 0);
  a->rhs_evals += w.evals;
  a->rejected = w.rejected;
  if (st) return st;
  a->steps++;
  a->h_last = w.h;
  memcpy(d->q, w.y1, (size_t)w.nq * sizeof(double));
  d->time = w.t1;
  return LH_OK;
}
