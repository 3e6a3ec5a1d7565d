/* SPDX-License-Identifier: MIT */
/* Ground contact on the 3-D path (docs/conventions.md, Ground contact). The ground is the plane
 * through (0, 0, z) with the upward unit normal g = (-sin S cos D, -sin S sin D, cos S) (rising at
 * the slope S towards the horizontal direction D). Each segment touches it at its Gauss points
 * X_i = x_i l_j along s_j, each at the lowest point of its elliptic section (semi-axes a_n along
 * n_j, a_b along b_j): the point of the ellipse farthest along -g, at the offset
 *   o = -(a_n^2 (n.g) n + a_b^2 (b.g) b) / h,  h = sqrt((a_n n.g)^2 + (a_b b.g)^2).
 * A point at the penetration pen = -g.(p - (0, 0, z)) > 0 carries the normal force
 *   f_n = w_i l_j max(0, K pen + C pen_rate)
 * (K, C per metre of body; w_i the quadrature weight on [0, 1]), never pulling, and the friction
 * of Hu, Nirody, Scott & Shelley (2009), regularised below v_slip: with v the velocity of the
 * material point tangent to the ground, u = v / max(|v|, v_slip), t the unit projection of s_j on
 * the ground plane and u_s = u.t,
 *   f_t = -f_n (mu_s u_s t + mu_t (u - u_s t)),  mu_s = mu_forward (u_s < 0: head-first, -s) or
 *   mu_backward (u_s >= 0).
 * Every force is applied at the contact point, as a wrench about O_j in frame j added to the
 * external wrench of gravity and buoyancy (beta*_j = beta_j - F_ext,j). */
#include "internal.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define DEG (M_PI / 180)

lhGround lh_ground_default(void) {
  lhGround g;
  memset(&g, 0, sizeof(g));
  g.mu_forward = g.mu_backward = g.mu_transverse = LH_GROUND_MU;
  g.stiffness = LH_GROUND_STIFFNESS;
  g.damping = LH_GROUND_DAMPING;
  g.v_slip = LH_GROUND_VSLIP;
  return g;
}

/* the upward unit normal of the ground plane, earth frame */
static void ground_normal(const lhGround* gr, double g[3]) {
  const double ss = sin(gr->slope), cs = cos(gr->slope);
  g[0] = -ss * cos(gr->slope_dir);
  g[1] = -ss * sin(gr->slope_dir);
  g[2] = cs;
}

void lh_ground3d(const lhModel* m, lhData* d, const double p0[3], double (*Fg)[6]) {
  const lhGround* gr = &m->ground;
  double ge[3];
  ground_normal(gr, ge);
  double x[3] = {0, 0, 0}; /* O_j, earth frame (1) */
  if (p0) x[0] = p0[0], x[1] = p0[1], x[2] = p0[2];
  double fn_sum = 0, ff_sum = 0;
  for (int j = 0; j <= m->njnt; j++) {
    const double* R = d->rot3[j];
    if (j > 0)
      for (int k = 0; k < 3; k++) x[k] += m->jnt_offset[j] * d->rot3[j - 1][3 * k];
    if (!m->body_segment[j]) continue; /* a shaft has no length: no contact */
    /* g in frame j, R_j^T g; the height of O_j above the plane */
    const double g[3] = {R[0] * ge[0] + R[3] * ge[1] + R[6] * ge[2],
                         R[1] * ge[0] + R[4] * ge[1] + R[7] * ge[2],
                         R[2] * ge[0] + R[5] * ge[1] + R[8] * ge[2]};
    const double h0 = ge[0] * x[0] + ge[1] * x[1] + ge[2] * (x[2] - gr->z);
    const double ab = 0.5 * m->body_height[j];
    const double an = m->body_width[j] > 0 ? 0.5 * m->body_width[j] : ab;
    const double hn = an * g[1], hb = ab * g[2], hh = sqrt(hn * hn + hb * hb);
    /* the section's lowest point (n, b components in frame j) */
    const double on = hh > 0 ? -an * hn / hh : 0, ob = hh > 0 ? -ab * hb / hh : 0;
    /* t: s_j projected on the ground plane, unit (s_j along g: no axial direction, all
     * transverse) */
    double t[3] = {1 - g[0] * g[0], -g[0] * g[1], -g[0] * g[2]};
    const double tn = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (tn > 1e-12)
      for (int k = 0; k < 3; k++) t[k] /= tn;
    else
      t[0] = t[1] = t[2] = 0;
    const double l = m->body_length[j];
    const double* e = d->eta[j];
    for (int i = 0; i < m->ngauss; i++) {
      const double r[3] = {m->gauss_x[i] * l, on, ob}; /* the contact point in frame j */
      const double pen = -(h0 + g[0] * r[0] + g[1] * r[1] + g[2] * r[2]);
      if (!(pen > 0)) continue;
      double v[3]; /* the material point's velocity, V_j + Omega_j x r, frame j */
      lhu_cross(v, e + 3, r);
      for (int k = 0; k < 3; k++) v[k] += e[k];
      const double vg = v[0] * g[0] + v[1] * g[1] + v[2] * g[2];
      const double wl = m->gauss_w[i] * l;
      double fn = wl * (gr->stiffness * pen - gr->damping * vg); /* pen_rate = -v.g */
      if (!(fn > 0)) continue;                                   /* never pulling */
      double vt[3];
      for (int k = 0; k < 3; k++) vt[k] = v[k] - vg * g[k];
      const double vm = sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
      const double sc = 1 / (vm > gr->v_slip ? vm : gr->v_slip);
      const double us = sc * (vt[0] * t[0] + vt[1] * t[1] + vt[2] * t[2]);
      const double mus = us < 0 ? gr->mu_forward : gr->mu_backward;
      double f[3], c[3], ft2 = 0;
      for (int k = 0; k < 3; k++) {
        const double ut = sc * vt[k] - us * t[k]; /* the transverse part of u */
        const double fk = -fn * (mus * us * t[k] + gr->mu_transverse * ut);
        ft2 += fk * fk;
        f[k] = fn * g[k] + fk;
      }
      lhu_cross(c, r, f);
      for (int k = 0; k < 3; k++) Fg[j][k] += f[k], Fg[j][3 + k] += c[k];
      fn_sum += fn;
      ff_sum += sqrt(ft2);
    }
  }
  d->work->gnd_normal = fn_sum;
  d->work->gnd_friction = ff_sum;
}

double lh_ground_dt(const lhModel* m, int* body) {
  double best = INFINITY;
  int jb = 0;
  if (body) *body = 0;
  if (!m->ground.on) return best;
  const lhGround* gr = &m->ground;
  const double mu = fmax(gr->mu_forward, fmax(gr->mu_backward, gr->mu_transverse));
  for (int j = 0; j <= m->njnt; j++) {
    if (!m->body_segment[j] || !(m->body_length[j] > 0) || !(m->body_mass[j] > 0)) continue;
    const double rho = m->body_mass[j] / m->body_length[j]; /* kg/m */
    /* the normal mode of a metre of body on the ground, rho s^2 + C s + K = 0 (as lh_stable_dt's
     * joints), and the relaxation of the regularised friction of a resting body,
     * lambda_f = mu g / v_slip */
    const double k = gr->stiffness, c = gr->damping, disc = c * c - 4 * rho * k;
    double lam = disc >= 0 ? (c + sqrt(disc)) / (2 * rho) : sqrt(k / rho);
    const double lf = mu * m->gravity / gr->v_slip;
    if (lf > lam) lam = lf;
    if (1 / lam < best) best = 1 / lam, jb = j;
  }
  if (body) *body = jb;
  return best;
}

int lh_ground_dt_check(const lhModel* m, double dt, char* buf, size_t len) {
  int j;
  const double hs = lh_ground_dt(m, &j);
  if (!(dt > hs)) return LH_OK;
  const lhGround* gr = &m->ground;
  snprintf(buf, len,
           "dt: %g s does not resolve the ground contact of body %d (%g kg/m on K = %g N/m^2, "
           "C = %g N s/m^2, v_slip = %g m/s: |lambda| = %.4g 1/s; RK4 needs dt |lambda| <= 1): "
           "use dt <= %.3g s, or a softer environment.ground_stiffness or larger "
           "environment.ground_v_slip",
           dt, j, m->body_mass[j] / m->body_length[j], gr->stiffness, gr->damping, gr->v_slip,
           1 / hs, hs);
  return LH_ERR_ARG;
}

static int ground_fault(lhModelFault* f, const char* field, const char* fmt, double v, double lo,
                        double hi) {
  if (f) {
    memset(f, 0, sizeof(*f));
    f->body = f->joint = f->module = -1;
    snprintf(f->field, sizeof(f->field), "%s", field);
    if (!isfinite(v))
      snprintf(f->rule, sizeof(f->rule), "not a finite number");
    else
      snprintf(f->rule, sizeof(f->rule), fmt, v, lo, hi);
    snprintf(f->msg, sizeof(f->msg), "environment.%s: %.400s", field, f->rule);
  }
  return LH_ERR_MODEL;
}

int lh_ground_rules(const lhModel* m, lhModelFault* f) {
  const lhGround* g = &m->ground;
  if (g->on != 0 && g->on != 1) {
    if (f) {
      memset(f, 0, sizeof(*f));
      f->body = f->joint = f->module = -1;
      snprintf(f->field, sizeof(f->field), "ground.on");
      snprintf(f->rule, sizeof(f->rule), "%d must be 0 or 1", g->on);
      snprintf(f->msg, sizeof(f->msg), "ground.on: %.480s", f->rule);
    }
    return LH_ERR_MODEL;
  }
  if (!g->on) return LH_OK; /* the values are not used */
  static const char* in = "%g is outside [%g, %g]";
  if (!(fabs(g->z) <= LH_GROUND_MAX_Z))
    return ground_fault(f, "ground_z", "%g m is outside [-%g, %g] m", g->z, LH_GROUND_MAX_Z,
                        LH_GROUND_MAX_Z);
  if (!(g->slope >= 0 && g->slope <= LH_GROUND_MAX_SLOPE_DEG * DEG))
    return ground_fault(f, "ground_slope_deg", "%g deg is outside [%g, %g] deg", g->slope / DEG, 0,
                        LH_GROUND_MAX_SLOPE_DEG);
  if (!(fabs(g->slope_dir) <= 360 * DEG))
    return ground_fault(f, "ground_slope_dir_deg", "%g deg is outside [%g, %g] deg",
                        g->slope_dir / DEG, -360, 360);
  const double mu[3] = {g->mu_forward, g->mu_backward, g->mu_transverse};
  static const char* const mn[3] = {"ground_mu_forward", "ground_mu_backward",
                                    "ground_mu_transverse"};
  for (int k = 0; k < 3; k++)
    if (!(mu[k] >= 0 && mu[k] <= LH_GROUND_MAX_MU))
      return ground_fault(f, mn[k], in, mu[k], 0, LH_GROUND_MAX_MU);
  if (!(g->stiffness > 0 && g->stiffness <= LH_GROUND_MAX_STIFFNESS))
    return ground_fault(f, "ground_stiffness", "%g N/m^2 is outside (%g, %g] N/m^2", g->stiffness,
                        0, LH_GROUND_MAX_STIFFNESS);
  if (!(g->damping >= 0 && g->damping <= LH_GROUND_MAX_DAMPING))
    return ground_fault(f, "ground_damping", "%g N s/m^2 is outside [%g, %g] N s/m^2", g->damping,
                        0, LH_GROUND_MAX_DAMPING);
  if (!(g->v_slip >= LH_GROUND_MIN_VSLIP && g->v_slip <= LH_GROUND_MAX_VSLIP))
    return ground_fault(f, "ground_v_slip", "%g m/s is outside [%g, %g] m/s", g->v_slip,
                        LH_GROUND_MIN_VSLIP, LH_GROUND_MAX_VSLIP);
  return LH_OK;
}

int lh_model_set_ground(lhModel* m, const lhGround* g, char* err, size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m) {
    if (err && errlen) snprintf(err, errlen, "lh_model_set_ground: the model is NULL");
    return LH_ERR_ARG;
  }
  const lhGround g0 = m->ground;
  if (g && g->on)
    m->ground = *g;
  else
    memset(&m->ground, 0, sizeof(m->ground)); /* none: lh_model_new's zeros */
  lhModelFault f;
  if (lh_model_validate(m, &f)) {
    m->ground = g0;
    if (err && errlen) snprintf(err, errlen, "%s", f.msg);
    return LH_ERR_MODEL;
  }
  return lh_model_finalize(m, err, errlen); /* validated: cannot fail */
}

void lh_model_get_ground(const lhModel* m, lhGround* g) {
  if (!g) return;
  if (m && m->ground.on)
    *g = m->ground;
  else
    *g = lh_ground_default(); /* none: on = 0 and the defaults */
}
