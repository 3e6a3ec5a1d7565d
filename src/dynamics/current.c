/* SPDX-License-Identifier: MIT */
/* Currents on the 3-D path (docs/conventions.md, Currents): every fluid force of the body relative
 * to the local water. With u the water's velocity (earth frame) and R_j = rot3[j] (earth from body
 * j), the water moves at c_j = R_j^T u in frame j and the relative twist is eta_r,j = eta_j -
 * (c_j, 0). The resistive (16) and caudal (15) forces take eta_r,j; the reactive terms (11) take
 * the Kirchhoff form of the relative motion (Fossen's M_A nu_r_dot + C_A(nu_r) nu_r), whose
 * inertia M_a eta_dot stays in the recursion (body_Mtot3 = M_RB + M_a) so that only the bias
 * changes:
 *   beta_j = kirchhoff(M_RB,j, eta_j) + kirchhoff(M_a,j, eta_r,j) - M_a,j (cdot_j, 0),
 *   cdot_j = R_j^T du/dt - Omega_j x c_j (the body-frame rate of c_j);
 * and a current that changes in time adds the Froude-Krylov force of the displaced water,
 * rho V_j R_j^T du/dt at the centre of buoyancy (with gravity). */
#include "internal.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int lh_model_has_current(const lhModel* m) {
  return m->current[0] != 0 || m->current[1] != 0 || m->current[2] != 0;
}

int lh_current_active(const lhModel* m, const lhData* d) {
  return d->work->cur_fn != NULL || lh_model_has_current(m);
}

void lh_current3d(const lhModel* m, lhData* d, double t, const double p0[3]) {
  lhWork* w = d->work;
  const int n = m->njnt, call = w->cur_fn != NULL && p0 != NULL;
  double x[3] = {0, 0, 0}; /* O_j, earth frame (1) */
  if (p0) x[0] = p0[0], x[1] = p0[1], x[2] = p0[2];
  for (int j = 0; j <= n; j++) {
    const double* R = d->rot3[j];
    if (j > 0)
      for (int k = 0; k < 3; k++) x[k] += m->jnt_offset[j] * d->rot3[j - 1][3 * k];
    double u[3] = {m->current[0], m->current[1], m->current[2]}, a[3] = {0, 0, 0};
    if (call) { /* at the body's mid-point O_j + l_j/2 s_j */
      const double h = 0.5 * m->body_length[j];
      const double xm[3] = {x[0] + h * R[0], x[1] + h * R[3], x[2] + h * R[6]};
      w->cur_fn(t, xm, u, a, w->cur_user);
    }
    double* er = w->cur_eta[j];
    const double* e = d->eta[j];
    double c[3]; /* c_j = R_j^T u; R_j^T du/dt */
    for (int k = 0; k < 3; k++) {
      c[k] = R[k] * u[0] + R[3 + k] * u[1] + R[6 + k] * u[2];
      w->cur_a[j][k] = R[k] * a[0] + R[3 + k] * a[1] + R[6 + k] * a[2];
      er[k] = e[k] - c[k];
      er[3 + k] = e[3 + k];
    }
    if (!m->body_segment[j]) continue; /* a shaft: no fluid, its bias is the rigid one */
    /* cdot_j = R_j^T du/dt - Omega_j x c_j */
    double oc[3], cd[6] = {0, 0, 0, 0, 0, 0}, b1[6], b2[6], mc[6];
    lhu_cross(oc, e + 3, c);
    for (int k = 0; k < 3; k++) cd[k] = w->cur_a[j][k] - oc[k];
    lhu_kirchhoff(b1, m->body_M3[j], e);
    lhu_kirchhoff(b2, m->body_Mreact3[j], er);
    lhu_mat6_vec(mc, m->body_Mreact3[j], cd);
    for (int k = 0; k < 6; k++) d->beta[j][k] = b1[k] + b2[k] - mc[k];
  }
}

void lh_current_fk3d(const lhModel* m, const lhData* d, double (*Fg)[6]) {
  for (int j = 0; j <= m->njnt; j++) {
    if (!m->body_segment[j]) continue;
    const double* a = d->work->cur_a[j];
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) continue;
    /* the displaced water: V_j and the centre of buoyancy b_j (the neutral volume m_j / rho at the
     * centre of mass without a buoyancy given) */
    const int by = m->body_buoy[j];
    const double V = by ? m->body_volume[j] : m->body_mass[j] / m->rho_f;
    const double b[3] = {by                    ? m->body_cob[j][0]
                         : m->body_mass[j] > 0 ? m->body_ms[j] / m->body_mass[j]
                                               : 0,
                         by ? m->body_cob[j][1] : 0, by ? m->body_cob[j][2] : 0};
    const double f[3] = {m->rho_f * V * a[0], m->rho_f * V * a[1], m->rho_f * V * a[2]};
    double c[3];
    lhu_cross(c, b, f);
    for (int k = 0; k < 3; k++) Fg[j][k] += f[k], Fg[j][3 + k] += c[k];
  }
}

void lh_current_water(const lhData* d, double t, const double* q, double h, double u[3],
                      double a[3]) {
  double R[9];
  lh_quat_to_rot(q + 3, R);
  const double xm[3] = {q[0] + h * R[0], q[1] + h * R[3], q[2] + h * R[6]};
  d->work->cur_fn(t, xm, u, a, d->work->cur_user);
}

void lh_current_head(const lhModel* m, const lhData* d, double t, const double* q, double c[3],
                     double cdot[3]) {
  double R[9];
  lh_quat_to_rot(q + 3, R);
  double u[3] = {m->current[0], m->current[1], m->current[2]}, a[3] = {0, 0, 0};
  if (d->work->cur_fn) { /* at the head's mid-point, as lh_current3d */
    const double h = 0.5 * m->body_length[0];
    const double xm[3] = {q[0] + h * R[0], q[1] + h * R[3], q[2] + h * R[6]};
    d->work->cur_fn(t, xm, u, a, d->work->cur_user);
  }
  for (int k = 0; k < 3; k++) c[k] = R[k] * u[0] + R[3 + k] * u[1] + R[6 + k] * u[2];
  if (!cdot) return;
  double oc[3];
  lhu_cross(oc, q + LH_Q3_TWIST + 3, c);
  for (int k = 0; k < 3; k++) cdot[k] = R[k] * a[0] + R[3 + k] * a[1] + R[6 + k] * a[2] - oc[k];
}

void lh_metrics_water_init(lhMetrics* mt, const lhModel* m, const lhData* d) {
  mt->water = d->work->cur_fn ? 2 : 1;
  for (int k = 0; k < 3; k++) mt->wu[k] = m->current[k];
  mt->wl = 0.5 * m->body_length[0];
  memset(mt->wnow, 0, sizeof(mt->wnow));
  memset(mt->wk, 0, sizeof(mt->wk));
  memset(mt->wk_prev, 0, sizeof(mt->wk_prev));
  if (mt->water == 2) { /* u at the head's mid-point at the start */
    double c[3];
    lh_current_water(d, d->time, d->q, mt->wl, mt->uprev, c);
  }
  const double t0 = d->time;
  for (int k = 0; k < 3; k++) mt->wnow[k] = mt->water == 1 ? mt->wu[k] * t0 : 0;
  memcpy(mt->wprev, mt->wnow, sizeof(mt->wnow));
  memcpy(mt->wk, mt->wnow, sizeof(mt->wnow));
}

void lh_metrics_water(lhMetrics* mt, const lhData* d) {
  const double t = d->time;
  memcpy(mt->wprev, mt->wnow, sizeof(mt->wnow));
  if (mt->water == 1) { /* u t: exact at every sample */
    for (int k = 0; k < 3; k++) mt->wnow[k] = mt->wu[k] * t;
    return;
  }
  double u[3], a[3];
  lh_current_water(d, t, d->q, mt->wl, u, a);
  for (int k = 0; k < 3; k++) {
    mt->wnow[k] += 0.5 * (mt->uprev[k] + u[k]) * (t - mt->tprev);
    mt->uprev[k] = u[k];
  }
}

void lh_current_start(const lhModel* m, lhData* d) {
  if (m->start_ground || !lh_current_active(m, d)) return;
  /* at rest relative to the water: the head's twist (R_0^T u, 0) with R_0 = 1 (a run starts
   * level), u the water's at the head's mid-point at t = 0; the joints at rest */
  double u[3] = {m->current[0], m->current[1], m->current[2]}, a[3] = {0, 0, 0};
  if (d->work->cur_fn) {
    const double x[3] = {0.5 * m->body_length[0], 0, 0};
    d->work->cur_fn(0, x, u, a, d->work->cur_user);
  }
  for (int k = 0; k < 3; k++) d->q[LH_Q3_TWIST + k] = u[k];
}

int lh_current_rules(const lhModel* m, lhModelFault* f) {
  for (int k = 0; k < 3; k++) {
    const double v = m->current[k];
    if (isfinite(v) && fabs(v) <= LH_MAX_CURRENT) continue;
    if (f) {
      memset(f, 0, sizeof(*f));
      f->body = f->joint = f->module = -1;
      snprintf(f->field, sizeof(f->field), "current");
      if (!isfinite(v))
        snprintf(f->rule, sizeof(f->rule), "component %d (%c): not a finite number", k, "xyz"[k]);
      else
        snprintf(f->rule, sizeof(f->rule),
                 "component %d (%c): %g m/s exceeds the bound of +-%g m/s", k, "xyz"[k], v,
                 LH_MAX_CURRENT);
      snprintf(f->msg, sizeof(f->msg), "current: %.480s", f->rule);
    }
    return LH_ERR_MODEL;
  }
  if (m->start_ground != 0 && m->start_ground != 1) {
    if (f) {
      memset(f, 0, sizeof(*f));
      f->body = f->joint = f->module = -1;
      snprintf(f->field, sizeof(f->field), "start_ground");
      snprintf(f->rule, sizeof(f->rule), "%d must be 0 or 1", m->start_ground);
      snprintf(f->msg, sizeof(f->msg), "start_ground: %.480s", f->rule);
    }
    return LH_ERR_MODEL;
  }
  return LH_OK;
}

int lh_model_set_current(lhModel* m, const double u[3], char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m || !u) {
    if (err && errlen) snprintf(err, errlen, "lh_model_set_current: the model or u is NULL");
    return LH_ERR_ARG;
  }
  double u0[3];
  memcpy(u0, m->current, sizeof(u0));
  memcpy(m->current, u, sizeof(u0));
  lhModelFault f;
  if (lh_model_validate(m, &f)) {
    memcpy(m->current, u0, sizeof(u0));
    if (err && errlen) snprintf(err, errlen, "%s", f.msg);
    return LH_ERR_MODEL;
  }
  return lh_model_finalize(m, err, errlen); /* validated: cannot fail */
}

void lh_model_get_current(const lhModel* m, double u[3]) {
  if (!u) return;
  for (int k = 0; k < 3; k++) u[k] = m ? m->current[k] : 0;
}

int lh_model_set_start_ground(lhModel* m, int ground, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m || (ground != 0 && ground != 1)) {
    if (err && errlen)
      snprintf(err, errlen, "lh_model_set_start_ground: %s",
               m ? "ground must be 0 or 1" : "m is NULL");
    return LH_ERR_ARG;
  }
  m->start_ground = ground;
  return lh_model_finalize(m, err, errlen);
}

int lh_data_set_current_fn(lhData* d, lhCurrentFn fn, void* user) {
  if (!d || !d->work) return LH_ERR_ARG;
  d->work->cur_fn = fn;
  d->work->cur_user = fn ? user : NULL;
  return LH_OK;
}
