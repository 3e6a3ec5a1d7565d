/* SPDX-License-Identifier: MIT */
/* The tests' reference for the planar kernel (src/dynamics/planar_kernel.h): the floating-base
 * recursive Newton-Euler forward dynamics of the paper's section 4 with the corrections of
 * docs/conventions.md (the start of the backward recursion, H_j^{-1} in the forward recursion,
 * the head acceleration (20)), written independently of the kernel: the general 6x6 spatial
 * algebra (src/dynamics/spatial.h) on an index set of active twist coordinates, here all six, so
 * that none of the planar kernel's reductions (K_j A = 0, the 2x2 block of K_j, the regrouped
 * operation order, M_01 = M_05 = 0) is used. The fluid forces are the library's (lh_hydro). Once
 * the library's general path (it served no model: lh_model_finalize sends every planar model to
 * the planar kernel), kept here only as what the tests compare the kernel against
 * (test_physics.c, test_crba.c, test_mujoco.c). ref_accel and ref_accel_hybrid take lh_accel's
 * and lh_accel_hybrid's arguments. */
#ifndef LH_REF_GENERAL_H
#define LH_REF_GENERAL_H
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The joint axis is A_j = (0,0,0, 0,0,1) in frame j, so A^T x = x[5] and M A = column 5. */
static void ref_kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
                           const double eta0[6], const int* act, int na) {
  const int n = m->njnt;
  memcpy(d->eta[0], eta0, 6 * sizeof(double));
  memset(d->zeta[0], 0, 6 * sizeof(double));
  d->cs[0][0] = 1;
  d->cs[0][1] = 0;
  lhu_kirchhoff_act(d->beta[0], m->body_Mtot[0], d->eta[0], act, na);
  for (int j = 1; j <= n; j++) {
    double c, s, rd = rdot[j - 1];
    lh_sincos(r[j - 1], &s, &c);
    d->cs[j][0] = c;
    d->cs[j][1] = s;
    /* eq. (2): eta_j = Ad_{j g_{j-1}} eta_{j-1} + rdot_j A_j */
    double* eta = d->eta[j];
    lhu_ad_apply(eta, c, s, m->jnt_offset[j], d->eta[j - 1]);
    /* eq. (5): zeta_j = ((Ad eta_{j-1}).V x rdot_j a_j, (Ad eta_{j-1}).Omega x rdot_j a_j) */
    double* z = d->zeta[j];
    z[0] = eta[1] * rd;
    z[1] = -eta[0] * rd;
    z[2] = 0;
    z[3] = eta[4] * rd;
    z[4] = -eta[3] * rd;
    z[5] = 0;
    eta[5] += rd;
    /* eqs. (7) and (12) in Kirchhoff form (docs/conventions.md, Kirchhoff bias (12)), body and
     * added fluid together */
    lhu_kirchhoff_act(d->beta[j], m->body_Mtot[j], eta, act, na);
  }
}

/* docs/conventions.md, Start of the backward recursion: M*_n = M_n + M_react,n, beta*_n = beta_n +
 * beta_ext,n, and every beta*_j starts as beta_j + beta_ext,j with beta_ext = -(fluid force not in
 * the inertia) = -(F_caudal + F_res) (eqs. (16)-(17) and the signs of docs/conventions.md) */
static void ref_recursion_start(const lhModel* m, lhData* d) {
  const int n = m->njnt;
  for (int j = n; j >= 0; j--) {
    double* bs = d->beta_star[j];
    for (int k = 0; k < 6; k++) bs[k] = d->beta[j][k] - d->F_res_ax[j][k] - d->F_res_lat[j][k];
    if (j == n)
      for (int k = 0; k < 6; k++) bs[k] -= d->F_caudal[k];
  }
  memcpy(d->Mstar[n], m->body_Mtot[n], sizeof(d->Mstar[n]));
}

static int ref_recursion(const lhModel* m, lhData* d, const int* act, int na, const int* imp) {
  const int n = m->njnt;
  double K[36], alpha[6];
  ref_recursion_start(m, d);
  /* section 4.2, for j = n .. 1 (the 6x6 algebra on the active coordinates, see lh_model_finalize)
   */
  for (int j = n; j >= 1; j--) {
    const double* Ms = d->Mstar[j];
    const double* bs = d->beta_star[j];
    if (imp && imp[j]) {
      /* imposed motion (docs/conventions.md, Imposed motions): the joint is rigid for the
       * articulated inertia, K_j = M*_j, and alpha_j = M*_j (zeta_j + rddot_j A_j) + beta*_j */
      d->H[j] = Ms[35];
      for (int a = 0; a < na; a++)
        for (int b = 0; b < na; b++) K[6 * act[a] + act[b]] = Ms[6 * act[a] + act[b]];
      for (int k = 0; k < 6; k++) alpha[k] = 0;
      for (int a = 0; a < na; a++) {
        int ia = act[a];
        double v = 0;
        for (int b = 0; b < na; b++) {
          int ib = act[b];
          v += Ms[6 * ia + ib] * (d->zeta[j][ib] + (ib == 5 ? d->rddot[j] : 0));
        }
        alpha[ia] = v + bs[ia];
      }
    } else {
      double H = Ms[35]; /* H_j = A^T M*_j A */
      if (!(H > 0) || !isfinite(H)) return LH_ERR_SINGULAR;
      d->H[j] = H;
      /* K_j = M* - M* A H^{-1} A^T M* */
      for (int a = 0; a < na; a++)
        for (int b = 0; b < na; b++) {
          int ia = act[a], ib = act[b];
          K[6 * ia + ib] = Ms[6 * ia + ib] - Ms[6 * ia + 5] * Ms[30 + ib] / H;
        }
      /* alpha_j = K_j zeta_j + M* A H^{-1} (Gamma_j - A^T beta*_j) + beta*_j */
      double u = (d->tau[j] - bs[5]) / H;
      for (int k = 0; k < 6; k++) alpha[k] = 0;
      for (int a = 0; a < na; a++) {
        int ia = act[a];
        double v = 0;
        for (int b = 0; b < na; b++) v += K[6 * ia + act[b]] * d->zeta[j][act[b]];
        alpha[ia] = v + Ms[6 * ia + 5] * u + bs[ia];
      }
    }
    /* M*_{j-1} = M_{j-1} + M_react,j-1 + Ad^T K_j Ad; beta*_{j-1} += Ad^T alpha_j */
    double c = d->cs[j][0], s = d->cs[j][1], dj = m->jnt_offset[j];
    double* Mp = d->Mstar[j - 1];
    memcpy(Mp, m->body_Mtot[j - 1], sizeof(d->Mstar[j - 1]));
    double T[36];
    lhu_adT_K_ad_act(T, K, c, s, dj, act, na);
    for (int a = 0; a < na; a++)
      for (int b = 0; b < na; b++) Mp[6 * act[a] + act[b]] += T[6 * act[a] + act[b]];
    double t[6];
    lhu_adT_apply(t, c, s, dj, alpha);
    for (int k = 0; k < 6; k++) d->beta_star[j - 1][k] += t[k];
  }
  /* eq. (20) on the in-plane head coordinates (V_x, V_y, Omega_z) (docs/conventions.md, Head
   * acceleration (20)): eta0_dot = -(M*_0)^{-1} beta*_0 */
  {
    static const int idx[3] = {0, 1, 5};
    double A[9], b[3], x[3];
    for (int a = 0; a < 3; a++) {
      for (int c = 0; c < 3; c++) A[3 * a + c] = d->Mstar[0][6 * idx[a] + idx[c]];
      b[a] = -d->beta_star[0][idx[a]];
    }
    if (lhu_solve3(x, A, b)) return LH_ERR_SINGULAR;
    memset(d->eta_dot[0], 0, 6 * sizeof(double));
    for (int a = 0; a < 3; a++) d->eta_dot[0][idx[a]] = x[a];
  }
  /* section 4.3 (docs/conventions.md, H_j^{-1} in the forward recursion): rddot_j = H_j^{-1}
   * (Gamma_j - A^T beta*_j - A^T M*_j (Ad eta_dot_{j-1}
   * + zeta_j)); eta_dot_j = Ad eta_dot_{j-1} + zeta_j + rddot_j A_j (4) */
  for (int j = 1; j <= n; j++) {
    double a[6];
    lhu_ad_apply(a, d->cs[j][0], d->cs[j][1], m->jnt_offset[j], d->eta_dot[j - 1]);
    for (int k = 0; k < 6; k++) a[k] += d->zeta[j][k];
    const double* Ms = d->Mstar[j];
    if (imp && imp[j]) { /* the torque the imposed motion takes: A^T (M*_j eta_dot_j + beta*_j) */
      a[5] += d->rddot[j];
      double MAa = 0;
      for (int k = 0; k < na; k++) MAa += Ms[30 + act[k]] * a[act[k]];
      d->tau[j] = MAa + d->beta_star[j][5];
      memcpy(d->eta_dot[j], a, sizeof(a));
      continue;
    }
    double MAa = 0;
    for (int k = 0; k < na; k++) MAa += Ms[30 + act[k]] * a[act[k]];
    double rdd = (d->tau[j] - d->beta_star[j][5] - MAa) / d->H[j];
    d->rddot[j] = rdd;
    a[5] += rdd;
    memcpy(d->eta_dot[j], a, sizeof(a));
  }
  return LH_OK;
}

/* lh_accel_hybrid by the reference: every twist coordinate active. */
static __attribute__((unused)) int ref_accel_hybrid(const lhModel* m, lhData* d, const double* r,
                                                    const double* rdot, const double* eta0,
                                                    const int* imposed, double* tau, double* rddot,
                                                    double eta0_dot[6]) {
  static const int act[6] = {0, 1, 2, 3, 4, 5};
  if (!m || !d || !m->finalized || m->dim3 || !lh_fits(m, d)) return LH_ERR_ARG;
  int* imp = malloc(sizeof(int) * (size_t)m->nbody);
  if (!imp) return LH_ERR_NOMEM;
  imp[0] = 0;
  for (int j = 1; j <= m->njnt; j++) {
    imp[j] = imposed && imposed[j - 1] ? 1 : 0;
    if (imp[j])
      d->rddot[j] = rddot[j - 1];
    else
      d->tau[j] = tau[j - 1];
  }
  const size_t nb = (size_t)m->nbody;
  memset(d->eta, 0, sizeof(d->eta[0]) * nb);
  memset(d->zeta, 0, sizeof(d->zeta[0]) * nb);
  memset(d->beta, 0, sizeof(d->beta[0]) * nb);
  memset(d->eta_dot, 0, sizeof(d->eta_dot[0]) * nb);
  memset(d->F_res_ax, 0, sizeof(d->F_res_ax[0]) * nb);
  memset(d->F_res_lat, 0, sizeof(d->F_res_lat[0]) * nb);
  memset(d->F_caudal, 0, sizeof(d->F_caudal));
  ref_kinematics(m, d, r, rdot, eta0, act, 6);
  lh_hydro(m, d);
  int st = ref_recursion(m, d, act, 6, imp);
  free(imp);
  if (st) return st;
  memcpy(eta0_dot, d->eta_dot[0], 6 * sizeof(double));
  for (int j = 1; j <= m->njnt; j++) {
    rddot[j - 1] = d->rddot[j];
    tau[j - 1] = d->tau[j];
  }
  return LH_OK;
}

/* lh_accel by the reference. */
static __attribute__((unused)) int ref_accel(const lhModel* m, lhData* d, const double* r,
                                             const double* rdot, const double* eta0,
                                             const double* tau, double eta0_dot[6], double* rddot) {
  if (!m || m->njnt < 1) return LH_ERR_ARG;
  double* t = malloc(sizeof(double) * (size_t)m->njnt);
  if (!t) return LH_ERR_NOMEM;
  memcpy(t, tau, (size_t)m->njnt * sizeof(double));
  const int st = ref_accel_hybrid(m, d, r, rdot, eta0, NULL, t, rddot, eta0_dot);
  free(t);
  return st;
}

#endif
