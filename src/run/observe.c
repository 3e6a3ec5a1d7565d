/* SPDX-License-Identifier: MIT */
/* Observables: energies, impulse, powers and the thrust split of Fig. 10, at the current state. */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/spatial.h"
#include "dynamics/lanes_scalar.h"

#include <math.h>
#include <string.h>

void lh_poses(const lhModel* m, const double* q, const double (*cs)[2], double pose[][3],
              double rot[][2]) {
  const double* r = q + LH_Q_R;
  /* (1): yaw_j = yaw_{j-1} + r_j, O_j = O_{j-1} + d_j s_{j-1}; (cos, sin) of yaw_j composed from
   * those of yaw_{j-1} and r_j */
  pose[0][0] = q[0];
  pose[0][1] = q[1];
  pose[0][2] = q[2];
  lh_sincos(q[2], &rot[0][1], &rot[0][0]);
  for (int j = 1; j <= m->njnt; j++) {
    const double ca = rot[j - 1][0], sa = rot[j - 1][1];
    /* (cos, sin) of r_j: those the kinematics computed at this q, or computed here */
    double cr, sr;
    if (cs)
      cr = cs[j][0], sr = cs[j][1];
    else
      lh_sincos(r[j - 1], &sr, &cr);
    pose[j][0] = pose[j - 1][0] + m->jnt_offset[j] * ca;
    pose[j][1] = pose[j - 1][1] + m->jnt_offset[j] * sa;
    pose[j][2] = pose[j - 1][2] + r[j - 1];
    rot[j][0] = ca * cr - sa * sr;
    rot[j][1] = sa * cr + ca * sr;
  }
}

int lh_observe(const lhModel* m, lhData* d, lhObs* o) {
  if (!m || !d || !o) return LH_ERR_ARG;
  if (!lh_fits(m, d)) return lh_forward(m, d, d->time, d->q, NULL); /* its refusal, d->msg */
  return lh_observe_qdot(m, d, o, d->work->obs_qdot, 1);
}

int lh_observe_qdot(const lhModel* m, lhData* d, lhObs* o, double* qdot, int full) {
  int st = lh_forward(m, d, d->time, d->q, qdot);
  if (st) return st;
  if (m->dim3)
    lh_observe3d_outputs(m, d, d->q, o, full);
  else
    lh_observe_outputs(m, d, d->q, o, full);
  return LH_OK;
}

LH_CLONES void lh_observe_outputs(const lhModel* m, lhData* d, const double* q, lhObs* o,
                                  int full) {
  const int n = m->njnt;
  memset(o, 0, sizeof(*o));
  o->immersed_fraction = 1; /* no surface on the planar path */
  const double* r = q + LH_Q_R;
  const double* rdot = q + lh_q_rdot(m);
  double(*rot)[2] = d->work->obs_rot;
  lh_poses(m, q, q == d->q ? (const double(*)[2])d->cs : NULL, d->pose, rot);

  /* the arrays through restrict locals (disjoint, as when they were lhData's and the model's own
   * members) and the sums in locals, each from +0 as o's memset left them, in the same order */
  const double(*restrict eta_)[6] = (const double(*)[6])d->eta;
  const double(*restrict ed_)[6] = (const double(*)[6])d->eta_dot;
  const double(*restrict Fax)[6] = (const double(*)[6])d->F_res_ax;
  const double(*restrict Flat)[6] = (const double(*)[6])d->F_res_lat;
  const double(*restrict pose)[3] = (const double(*)[3])d->pose;
  const double(*restrict Mreact)[36] = (const double(*)[36])m->body_Mreact;
  const int* restrict seg = m->body_segment;
  const double(*restrict rot_)[2] = (const double(*)[2])rot;
  double p_drag = 0, kinetic = 0, imp0 = 0, imp1 = 0, imp2 = 0;
  double tr0 = 0, tr1 = 0, tl0 = 0, tl1 = 0, ta0 = 0, ta1 = 0;
  for (int j = 0; j <= n; j++) {
    const double* eta = eta_[j];
    const double c = rot_[j][0], s = rot_[j][1];
    if (seg[j]) /* power of the resistive forces on segment j (the run metrics read it) */
      p_drag += lk_drag_power(Fax[j][0], Flat[j][1], Flat[j][5], eta[0], eta[1], eta[5]);
    if (full) { /* energy and impulse: not what the run metrics need */
      double p[6];
      lhu_mat6_vec(p, m->body_Mtot[j], eta); /* (p, sigma) = (M_j + M_react,j) eta_j */
      kinetic += 0.5 * lh_dot6(eta, p);
      double Px = c * p[0] - s * p[1], Py = s * p[0] + c * p[1];
      imp0 += Px;
      imp1 += Py;
      imp2 += p[5] + pose[j][0] * Py - pose[j][1] * Px;
    }
    if (seg[j]) {
      /* reactive body force on segment j: -(M_react eta_dot + beta_react) (10, 12) */
      double fx, fy;
      if (m->nact == 3) {
        const double* ed = ed_[j];
        lk_reactive(Mreact[j], eta[0], eta[1], eta[5], ed[0], ed[1], ed[5], &fx, &fy);
      } else {
        double Fr[6], b[6];
        lhu_mat6_vec(Fr, Mreact[j], ed_[j]);
        lhu_kirchhoff(b, Mreact[j], eta);
        fx = -(Fr[0] + b[0]);
        fy = -(Fr[1] + b[1]);
      }
      lk_thrust_add(c, s, fx, fy, &tr0, &tr1);
      lk_thrust_add(c, s, Flat[j][0], Flat[j][1], &tl0, &tl1);
      lk_thrust_add(c, s, Fax[j][0], Fax[j][1], &ta0, &ta1);
    }
  }
  o->p_drag = p_drag;
  o->kinetic = kinetic;
  o->impulse[0] = imp0, o->impulse[1] = imp1, o->impulse[2] = imp2;
  o->thrust[LH_THRUST_REACTIVE][0] = tr0, o->thrust[LH_THRUST_REACTIVE][1] = tr1;
  o->thrust[LH_THRUST_LATERAL][0] = tl0, o->thrust[LH_THRUST_LATERAL][1] = tl1;
  o->thrust[LH_THRUST_AXIAL][0] = ta0, o->thrust[LH_THRUST_AXIAL][1] = ta1;
  {
    const double c = rot[n][0], s = rot[n][1];
    const double *F = d->F_caudal, *e = d->eta[n];
    o->p_caudal = lk_power(F[0], F[1], F[5], e[0], e[1], e[5]);
    lk_thrust(c, s, F[0], F[1], &o->thrust[LH_THRUST_CAUDAL][0], &o->thrust[LH_THRUST_CAUDAL][1]);
  }
  lh_observe_joints(m, d, r, rdot, o);
}
