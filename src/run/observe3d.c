/* SPDX-License-Identifier: MIT */
/* Observables and services of the 3-D path (docs/3d.md): energies, impulse, powers and the
 * thrust split (horizontal components and the vertical ones apart), the head pose, lh_accel3d. */
#include "internal.h"
#include "lighthill/experiments.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static double dot6(const double* a, const double* b) {
  double s = 0;
  for (int k = 0; k < 6; k++) s += a[k] * b[k];
  return s;
}

static void rot_vec(double out[3], const double R[9], const double x[3]) {
  for (int r = 0; r < 3; r++) out[r] = R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2];
}

/* Z-Y-X angles of a rotation (earth from body): yaw about z, then pitch about y, then roll. */
static void zyx(const double R[9], double ypr[3]) {
  ypr[0] = atan2(R[3], R[0]);
  double sp = -R[6];
  ypr[1] = asin(sp > 1 ? 1 : sp < -1 ? -1 : sp);
  ypr[2] = atan2(R[7], R[8]);
}

int lh_model_is_3d(const lhModel* m) {
  return m && m->dim3 ? 1 : 0;
}

void lh_head_pose(const lhModel* m, const lhData* d, double pos[3], double quat[4], double ypr[3]) {
  double p[3], qt[4];
  if (m->dim3) {
    const double* q = d->q;
    double nrm = sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]);
    p[0] = q[0], p[1] = q[1], p[2] = q[2];
    for (int k = 0; k < 4; k++) qt[k] = nrm > 0 ? q[3 + k] / nrm : (k == 0);
  } else {
    p[0] = d->q[0], p[1] = d->q[1], p[2] = 0;
    qt[0] = cos(0.5 * d->q[2]), qt[1] = qt[2] = 0, qt[3] = sin(0.5 * d->q[2]);
  }
  if (pos) memcpy(pos, p, sizeof(p));
  if (quat) memcpy(quat, qt, sizeof(qt));
  if (ypr) {
    if (m->dim3) {
      double R[9];
      lh_quat_to_rot(qt, R);
      zyx(R, ypr);
    } else {
      ypr[0] = d->q[2], ypr[1] = ypr[2] = 0;
    }
  }
}

/* the earth-frame impulse of body j: (R p, R sigma + O_j x R p) */
static void body_impulse(const lhModel* m, const lhData* d, int j, double P[6]) {
  double p[6], Rp[3], Rs[3], t[3];
  lhu_mat6_vec(p, m->body_Mtot3[j], d->eta[j]);
  rot_vec(Rp, d->rot3[j], p);
  rot_vec(Rs, d->rot3[j], p + 3);
  lhu_cross(t, d->pos3[j], Rp);
  for (int k = 0; k < 3; k++) P[k] = Rp[k], P[3 + k] = Rs[k] + t[k];
}

void lh_impulse6(const lhModel* m, const lhData* d, double P[6]) {
  memset(P, 0, 6 * sizeof(double));
  if (!m->dim3) { /* planar: the in-plane impulse of lh_observe's products */
    for (int j = 0; j <= m->njnt; j++) {
      double p[6];
      lhu_mat6_vec(p, m->body_Mtot[j], d->eta[j]);
      const double a = d->pose[j][2], c = cos(a), s = sin(a);
      const double Px = c * p[0] - s * p[1], Py = s * p[0] + c * p[1];
      P[0] += Px, P[1] += Py;
      P[5] += p[5] + d->pose[j][0] * Py - d->pose[j][1] * Px;
    }
    return;
  }
  for (int j = 0; j <= m->njnt; j++) {
    double Pj[6];
    body_impulse(m, d, j, Pj);
    for (int k = 0; k < 6; k++) P[k] += Pj[k];
  }
}

void lh_observe3d_outputs(const lhModel* m, lhData* d, const double* q, lhObs* o, int full) {
  const int n = m->njnt;
  const double* r = q + LH_Q3_R;
  const double* rdot = r + n;
  memset(o, 0, sizeof(*o));
  /* in a current the fluid's terms are those of the motion relative to the water (docs/
   * conventions.md, Currents): eta_r,j of the last evaluation */
  const int cur = lh_current_active(m, d), sf = lh_model_has_surface(m);
  /* the environment (docs/conventions.md, Free surface and Ground contact) */
  o->immersed_fraction = sf ? lh_surface_immersed(m, d, d->pos3[0][2]) : 1;
  if (m->ground.on) {
    o->ground_normal = d->work->gnd_normal;
    o->ground_friction = d->work->gnd_friction;
  }
  for (int j = 0; j <= n; j++) {
    const double* R = d->rot3[j];
    double ypr[3];
    zyx(R, ypr);
    d->pose[j][0] = d->pos3[j][0], d->pose[j][1] = d->pos3[j][1], d->pose[j][2] = ypr[0];
    const double* eta = d->eta[j];
    const double* er = cur ? d->work->cur_eta[j] : eta;
    if (full) { /* energy and impulse: not what the run metrics need */
      double p[6], Pj[6];
      lhu_mat6_vec(p, m->body_Mtot3[j], eta);
      if (cur) { /* the bodies' over ground, the added fluid's relative to the water */
        double pr[6];
        lhu_mat6_vec(p, m->body_M3[j], eta);
        lhu_mat6_vec(pr, m->body_Mreact3[j], er);
        o->kinetic += 0.5 * dot6(er, pr);
      }
      o->kinetic += 0.5 * dot6(eta, p);
      if (sf && m->body_segment[j]) { /* the immersed added mass phi_j M_a (Free surface) */
        double pa[6];
        lhu_mat6_vec(pa, m->body_Mreact3[j], er);
        o->kinetic -= (1 - d->work->sf_phi[j]) * 0.5 * dot6(er, pa);
      }
      body_impulse(m, d, j, Pj);
      o->impulse[0] += Pj[0], o->impulse[1] += Pj[1], o->impulse[2] += Pj[5];
    }
    if (m->body_segment[j]) { /* the resistive forces' power (the run metrics read it) */
      double Fres[6];
      for (int k = 0; k < 6; k++) Fres[k] = d->F_res_ax[j][k] + d->F_res_lat[j][k];
      o->p_drag += dot6(Fres, er);
    }
    if (m->body_segment[j]) {
      /* earth-frame horizontal components of the reactive body force -(M_react eta_dot +
       * beta_react) and of the resistive forces */
      double Fr[6], b[6], f[3], e[3];
      if (cur) { /* -(M_react (eta_dot - cdot) + beta_react(eta_r)) */
        double oc[3], c[3], a[6] = {0, 0, 0, 0, 0, 0};
        for (int k = 0; k < 3; k++) c[k] = eta[k] - er[k];
        lhu_cross(oc, eta + 3, c);
        for (int k = 0; k < 6; k++)
          a[k] = d->eta_dot[j][k] - (k < 3 ? d->work->cur_a[j][k] - oc[k] : 0);
        lhu_mat6_vec(Fr, m->body_Mreact3[j], a);
      } else {
        lhu_mat6_vec(Fr, m->body_Mreact3[j], d->eta_dot[j]);
      }
      lhu_kirchhoff(b, m->body_Mreact3[j], er);
      for (int k = 0; k < 3; k++) f[k] = -(Fr[k] + b[k]);
      if (sf) /* of the immersed added mass (docs/conventions.md, Free surface) */
        for (int k = 0; k < 3; k++) f[k] *= d->work->sf_phi[j];
      rot_vec(e, R, f);
      o->thrust[LH_THRUST_REACTIVE][0] += e[0], o->thrust[LH_THRUST_REACTIVE][1] += e[1];
      o->thrust_z[LH_THRUST_REACTIVE] += e[2];
      rot_vec(e, R, d->F_res_lat[j]);
      o->thrust[LH_THRUST_LATERAL][0] += e[0], o->thrust[LH_THRUST_LATERAL][1] += e[1];
      o->thrust_z[LH_THRUST_LATERAL] += e[2];
      rot_vec(e, R, d->F_res_ax[j]);
      o->thrust[LH_THRUST_AXIAL][0] += e[0], o->thrust[LH_THRUST_AXIAL][1] += e[1];
      o->thrust_z[LH_THRUST_AXIAL] += e[2];
    }
  }
  {
    double e[3];
    o->p_caudal = dot6(d->F_caudal, cur ? d->work->cur_eta[n] : d->eta[n]);
    rot_vec(e, d->rot3[n], d->F_caudal);
    o->thrust[LH_THRUST_CAUDAL][0] = e[0], o->thrust[LH_THRUST_CAUDAL][1] = e[1];
    o->thrust_z[LH_THRUST_CAUDAL] = e[2];
  }
  lh_observe_joints(m, d, r, rdot, o);
}

/* lh_accel3d (tau_out NULL: every torque given, tau is read only) and lh_accel3d_hybrid. */
static int accel3d(const lhModel* m, lhData* d, const char* fn, const double* r, const double* rdot,
                   const double* eta0, const double quat0[4], const int* imposed, const double* tau,
                   double* tau_out, double* rddot, double eta0_dot[6]) {
  if (!d) return LH_ERR_ARG; /* (no message buffer: docs/api.md, Errors) */
  d->msg[0] = 0;
  if (!m || !r || !rdot || !eta0 || !tau || !eta0_dot || !rddot || !m->finalized || !lh_fits(m, d))
    return lh_accel_arg_fault(d, fn, m, r, rdot, eta0, tau, eta0_dot, rddot);
  double qt[4] = {1, 0, 0, 0}, R0[9];
  if (quat0) { /* scaled by its largest entry: any finite non-zero q, 1e-300 or 1e308, is one */
    double big = 0;
    for (int k = 0; k < 4; k++) big = fmax(big, fabs(quat0[k]));
    if (!(big > 0) || !isfinite(big)) {
      snprintf(d->msg, sizeof(d->msg), "quat0: (%g, %g, %g, %g) is %s, not an orientation",
               quat0[0], quat0[1], quat0[2], quat0[3], big > 0 ? "not finite" : "zero");
      return LH_ERR_ARG;
    }
    /* (as given where its squared norm neither underflows nor overflows) */
    const double sc = big > 1e-100 && big < 1e100 ? 1 : big;
    for (int k = 0; k < 4; k++) qt[k] = quat0[k] / sc;
  }
  lh_quat_to_rot(qt, R0);
  int st;
  if (imposed) { /* docs/conventions.md, Imposed motions */
    int* imp = d->work->acc_imp;
    imp[0] = 0;
    for (int j = 1; j <= m->njnt; j++) {
      imp[j] = imposed[j - 1] ? 1 : 0;
      if (imp[j])
        d->rddot[j] = rddot[j - 1];
      else
        d->tau[j] = tau[j - 1];
    }
    st = lh_dynamics3d_hybrid(m, d, r, rdot, eta0, R0, imp);
  } else {
    for (int j = 1; j <= m->njnt; j++) d->tau[j] = tau[j - 1];
    st = lh_dynamics3d(m, d, r, rdot, eta0, R0);
  }
  if (st) return lh_accel_singular(d, st);
  memcpy(eta0_dot, d->eta_dot[0], 6 * sizeof(double));
  for (int j = 1; j <= m->njnt; j++) rddot[j - 1] = d->rddot[j];
  if (tau_out)
    for (int j = 1; j <= m->njnt; j++) tau_out[j - 1] = d->tau[j];
  return LH_OK;
}

int lh_accel3d(const lhModel* m, lhData* d, const double* r, const double* rdot, const double* eta0,
               const double quat0[4], const double* tau, double eta0_dot[6], double* rddot) {
  return accel3d(m, d, "lh_accel3d", r, rdot, eta0, quat0, NULL, tau, NULL, rddot, eta0_dot);
}

int lh_accel3d_hybrid(const lhModel* m, lhData* d, const double* r, const double* rdot,
                      const double* eta0, const double quat0[4], const int* imposed, double* tau,
                      double* rddot, double eta0_dot[6]) {
  return accel3d(m, d, "lh_accel3d_hybrid", r, rdot, eta0, quat0, imposed, tau, tau, rddot,
                 eta0_dot);
}

int lh_midline3d(const lhModel* m, const lhData* d, double* x, double* y, double* z, double* arc) {
  if (!m->dim3) {
    int np = lh_midline(m, d, x, y, arc);
    if (z)
      for (int p = 0; p < np; p++) z[p] = 0;
    return np;
  }
  double(*pos)[3] = d->work->mid_pos, (*rot)[9] = d->work->mid_rot; /* d's scratch */
  lh_poses3d(m, d->q, pos, rot);
  int np = 0, last = -1;
  double s = 0; /* distance of O_j from the nose along the straight body */
  for (int j = 0; j <= m->njnt; j++) {
    if (j > 0) s += m->jnt_offset[j];
    if (!m->body_segment[j]) continue;
    x[np] = pos[j][0], y[np] = pos[j][1];
    if (z) z[np] = pos[j][2];
    if (arc) arc[np] = s;
    np++;
    last = j;
  }
  if (last >= 0) { /* the tail tip O_n + l_n s_n */
    const double l = m->body_length[last];
    x[np] = pos[last][0] + l * rot[last][0];
    y[np] = pos[last][1] + l * rot[last][3];
    if (z) z[np] = pos[last][2] + l * rot[last][6];
    if (arc) {
      double sl = 0;
      for (int j = 1; j <= last; j++) sl += m->jnt_offset[j];
      arc[np] = sl + l;
    }
    np++;
  }
  return np;
}
