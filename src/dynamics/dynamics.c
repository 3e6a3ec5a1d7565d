/* SPDX-License-Identifier: MIT */
/* Floating-base recursive Newton-Euler forward dynamics (paper section 4), with the corrections
 * of docs/conventions.md: the start of the backward recursion, H_j^{-1} in the forward recursion
 * and the head acceleration (20) on the in-plane coordinates.
 * The joint axis is A_j = (0,0,0, 0,0,1) in frame j, so A^T x = x[5] and M A = column 5. */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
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
static void recursion_start(const lhModel* m, lhData* d) {
  const int n = m->njnt;
  for (int j = n; j >= 0; j--) {
    double* bs = d->beta_star[j];
    for (int k = 0; k < 6; k++) bs[k] = d->beta[j][k] - d->F_res_ax[j][k] - d->F_res_lat[j][k];
    if (j == n)
      for (int k = 0; k < 6; k++) bs[k] -= d->F_caudal[k];
  }
  memcpy(d->Mstar[n], m->body_Mtot[n], sizeof(d->Mstar[n]));
}

static int recursion(const lhModel* m, lhData* d, const int* act, int na, const int* imp) {
  const int n = m->njnt;
  double K[36], alpha[6];
  recursion_start(m, d);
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

/* ---- the planar kernel ----------------------------------------------------------------
 * The same three recursions written out on the in-plane coordinates (V_x, V_y, Omega_z) = 6-D
 * indices (0, 1, 5) (docs/conventions.md, Head acceleration (20)). With A = e_3 in these
 * coordinates, K_j A = 0, so K_j has only its (V_x, V_y) block, and Ad^T K Ad reduces to a rotation
 * of that 2x2 block and a shift by d_j. tests/test_physics.c (test_planar_vs_general) checks this
 * kernel against the general 6x6 path at random states. */
#define P00 0
#define P01 1
#define P05 5
#define P10 6
#define P11 7
#define P15 11
#define P50 30
#define P51 31
#define P55 35

/* Kirchhoff bias (docs/conventions.md, Kirchhoff bias (12)) on the plane: p = M eta, beta = (-W
 * p_y, W p_x, 0, 0, 0, V x p) (the zeros are lh_data_reset's: the planar kernel writes only the
 * in-plane entries of eta_j, zeta_j and beta_j). */
static inline void kirchhoff_planar(double b[6], const double* M, const double* e) {
  /* M_01 = M_05 = 0: the planar kernel's bodies have their first moments on their x axes
   * (lh_model_finalize sends any other model to the general path), so p_x = M_00 V_x */
  double px = M[P00] * e[0];
  double py = M[P11] * e[1] + M[P15] * e[5];
  b[0] = -e[5] * py;
  b[1] = e[5] * px;
  b[5] = e[0] * py - e[1] * px;
}

LH_CLONES static void kinematics_planar(const lhModel* m, lhData* d, const double* r,
                                        const double* rdot, const double eta0[6]) {
  const int n = m->njnt;
  memcpy(d->eta[0], eta0, 6 * sizeof(double));
  memset(d->zeta[0], 0, 6 * sizeof(double));
  d->cs[0][0] = 1;
  d->cs[0][1] = 0;
  kirchhoff_planar(d->beta[0], m->body_Mtot[0], d->eta[0]);
  double *sn = d->work->sn, *cn = d->work->cn; /* every joint's sin and cos in one call */
  lh_sincos_n(r, sn, cn, n);
  double e0 = eta0[0], e1 = eta0[1], e5 = eta0[5]; /* eta_{j-1}, carried in registers */
  for (int j = 1; j <= n; j++) {
    double c = cn[j - 1], s = sn[j - 1], rd = rdot[j - 1], dj = m->jnt_offset[j];
    d->cs[j][0] = c;
    d->cs[j][1] = s;
    /* eq. (2), V_j = E (V_{j-1} + Omega_{j-1} d e_y) grouped as a sum of three products (the
     * chain from eta_{j-1} to eta_j is one product and two sums) */
    const double n0 = (c * e0 + s * e1) + (s * dj) * e5;
    const double n1 = (c * e1 - s * e0) + (c * dj) * e5;
    e0 = n0, e1 = n1, e5 = e5 + rd;
    double* eta = d->eta[j];
    eta[0] = e0, eta[1] = e1, eta[5] = e5;
    /* eq. (5) */
    double* z = d->zeta[j];
    z[0] = e1 * rd;
    z[1] = -e0 * rd;
    kirchhoff_planar(d->beta[j], m->body_Mtot[j], eta);
  }
}

/* The in-plane part of a symmetric 6x6 inertia: (00, 01, 05, 11, 15, 55). */
enum { S00, S01, S05, S11, S15, S55 };

/* Ad^T K Ad of a full symmetric in-plane K (an imposed joint: K_j = M*_j), added to Pp (compact
 * order), with Ad the planar (V_x, V_y, Omega_z) map of frame j-1 to frame j:
 * X = [c s s d; -s c c d; 0 0 1]. */
static void add_adT_K_ad_full(double* Pp, const double* P, double c, double s, double dj) {
  const double K[3][3] = {
      {P[S00], P[S01], P[S05]}, {P[S01], P[S11], P[S15]}, {P[S05], P[S15], P[S55]}};
  const double X[3][3] = {{c, s, s * dj}, {-s, c, c * dj}, {0, 0, 1}};
  double KX[3][3], R[3][3];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      KX[a][b] = K[a][0] * X[0][b] + K[a][1] * X[1][b] + K[a][2] * X[2][b];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      R[a][b] = X[0][a] * KX[0][b] + X[1][a] * KX[1][b] + X[2][a] * KX[2][b];
  Pp[S00] += R[0][0];
  Pp[S01] += 0.5 * (R[0][1] + R[1][0]); /* symmetric to rounding: kept bitwise symmetric */
  Pp[S05] += 0.5 * (R[0][2] + R[2][0]);
  Pp[S11] += R[1][1];
  Pp[S15] += 0.5 * (R[1][2] + R[2][1]);
  Pp[S55] += R[2][2];
}

/* The public copies of M*_j and beta*_j (their in-plane entries), written when they are final. */
static inline __attribute__((always_inline)) void public_copies(lhData* d, int j, const double* P,
                                                                const double* b) {
  double* Mo = d->Mstar[j];
  Mo[P00] = P[S00], Mo[P01] = Mo[P10] = P[S01], Mo[P05] = Mo[P50] = P[S05];
  Mo[P11] = P[S11], Mo[P15] = Mo[P51] = P[S15], Mo[P55] = P[S55];
  d->beta_star[j][0] = b[0];
  d->beta_star[j][1] = b[1];
  d->beta_star[j][5] = b[2];
}

/* hybrid = 0 (a constant at each call: the compiler drops the imposed-motion branches, so the
 * torque-only kernel is the one it was) or 1 with imp the joints whose motion is imposed.
 * pub = 0 (a constant too) skips the public copies that nothing in the pipeline reads (M*_j,
 * beta*_j, H_j, eta_dot_j for j >= 1): RK4's inner stages, whose outputs the next stage
 * overwrites (lh_step_k0). */
static inline __attribute__((always_inline)) int recursion_planar_impl(const lhModel* m, lhData* d,
                                                                       const int* imp,
                                                                       const int hybrid,
                                                                       const int pub) {
  const int n = m->njnt;
  /* M*_j and beta*_j on the plane, kept compact for the forward pass (M* is symmetric bitwise:
   * every update adds the same product to both of a pair) */
  double(*Ps)[6] = d->work->Ps, (*bs)[3] = d->work->bs;
  double(*fw)[4] =
      d->work->fw; /* each torque joint's forward-pass coefficients (t, h0, h1, d h1) */
  /* the start of the backward recursion (docs/conventions.md): M*_n = M_n + M_react,n and
   * beta*_j = beta_j + beta_ext,j, beta_ext = -(F_caudal + F_res) */
  /* (the axial force has only an x entry, the lateral one only y and z: lh_hydro leaves the others
   * at lh_data_reset's +0, and b - (+0) is b, so they are not subtracted; the batch does the same)
   */
  for (int j = n; j >= 0; j--) {
    const double *b = d->beta[j], *fa = d->F_res_ax[j], *fl = d->F_res_lat[j];
    bs[j][0] = b[0] - fa[0];
    bs[j][1] = b[1] - fl[1];
    bs[j][2] = b[5] - fl[5];
  }
  bs[n][0] -= d->F_caudal[0];
  bs[n][1] -= d->F_caudal[1];
  bs[n][2] -= d->F_caudal[5];
  /* M*_j and beta*_j carried in registers from one joint to the next (Ps and bs keep them for an
   * imposed joint's forward pass) */
  const double* Mn = m->body_Mtot[n];
  double p00 = Mn[P00], p01 = Mn[P01], p05 = Mn[P05], p11 = Mn[P11], p15 = Mn[P15], p55 = Mn[P55];
  double b0 = bs[n][0], b1 = bs[n][1], b2 = bs[n][2];
  for (int j = n; j >= 1; j--) {
    const double H = p55;
    const double P[6] = {p00, p01, p05, p11, p15, p55}, bj[3] = {b0, b1, b2};
    if (hybrid) { /* (the forward pass reads them at an imposed joint) */
      for (int k = 0; k < 6; k++) Ps[j][k] = P[k];
      for (int k = 0; k < 3; k++) bs[j][k] = bj[k];
    }
    if (pub) public_copies(d, j, P, bj); /* M*_j and beta*_j are final here */
    const double* M = m->body_Mtot[j - 1];
    const double c = d->cs[j][0], s = d->cs[j][1], dj = m->jnt_offset[j];
    const double* z = d->zeta[j];
    if (hybrid && imp[j]) {
      /* imposed motion (docs/conventions.md, Imposed motions): K_j = M*_j, alpha_j = M*_j (zeta_j
       * + rddot_j A) + beta*_j */
      d->H[j] = H;
      const double rdd = d->rddot[j];
      double ax = p00 * z[0] + p01 * z[1] + p05 * rdd + b0;
      double ay = p01 * z[0] + p11 * z[1] + p15 * rdd + b1;
      double aw = p05 * z[0] + p15 * z[1] + p55 * rdd + b2;
      double Pp[6] = {M[P00], M[P01], M[P05], M[P11], M[P15], M[P55]};
      add_adT_K_ad_full(Pp, P, c, s, dj);
      p00 = Pp[S00], p01 = Pp[S01], p05 = Pp[S05], p11 = Pp[S11], p15 = Pp[S15], p55 = Pp[S55];
      double fx = c * ax - s * ay, fy = s * ax + c * ay;
      b0 = bs[j - 1][0] + fx;
      b1 = bs[j - 1][1] + fy;
      b2 = bs[j - 1][2] + (aw + dj * fy);
      continue;
    }
    if (!(H > 0) || !isfinite(H)) return LH_ERR_SINGULAR;
    if (pub) d->H[j] = H;
    /* The same algebra as K = M* - M* A H^-1 A^T M*, alpha = K zeta + M* A H^-1 (Gamma - A^T
     * beta*) + beta* and Ad^T K Ad, Ad^T alpha, regrouped so that one division 1/H is the only
     * long operation on the chain from M*_j to M*_{j-1} (docs/conventions.md, "The planar kernel's
     * operation order"). With p = (M*_05, M*_15), E = [c s; -s c], g = E^T p and
     * t = (Gamma - beta*_5 - p.zeta) / H:
     *   E^T K E = E^T M*_vv E - g g^T / H,  Ad^T alpha = (E^T (M*_vv zeta + beta*_v) + g t,
     *   Gamma + d (...)_y), since A^T alpha = H t + p.zeta + beta*_5 = Gamma exactly. */
    const double w = 1.0 / H;
    const double g0 = c * p05 - s * p15, g1 = s * p05 + c * p15;
    const double dg1 = dj * g1; /* d g_1 */
    /* E^T M*_vv E from the squares of c and s (no 1/H: it runs beside the division) */
    const double cc = c * c, ss = s * s, sc = s * c, sc2 = sc + sc, cms = cc - ss;
    const double R00 = (cc * p00 - sc2 * p01) + ss * p11;
    const double R11 = (ss * p00 + sc2 * p01) + cc * p11;
    const double R01 = sc * (p00 - p11) + cms * p01;
    /* beta*_{j-1} += Ad^T alpha */
    const double t = ((d->tau[j] - (p05 * z[0] + p15 * z[1])) - b2) * w;
    const double v0 = (p00 * z[0] + p01 * z[1]) + b0;
    const double v1 = (p01 * z[0] + p11 * z[1]) + b1;
    const double Fx = c * v0 - s * v1, Fy = s * v0 + c * v1;
    b0 = bs[j - 1][0] + (Fx + g0 * t);
    b1 = bs[j - 1][1] + (Fy + g1 * t);
    b2 = (bs[j - 1][2] + d->tau[j]) + (dj * Fy + dg1 * t);
    /* (M_01 = M_05 = 0, see kirchhoff_planar) */
    p00 = (M[P00] + R00) - (g0 * g0) * w;
    p01 = R01 - (g0 * g1) * w;
    p11 = (M[P11] + R11) - (g1 * g1) * w;
    p05 = dj * R01 - (dg1 * g0) * w;
    p15 = (M[P15] + dj * R11) - (dg1 * g1) * w;
    p55 = (M[P55] + (dj * dj) * R11) - (dg1 * dg1) * w;
    /* the forward pass's Omega_dot_j = t - (h0 eta_dot_{j-1,x} + h1 eta_dot_{j-1,y}) - d h1
     * eta_dot_{j-1,Omega} and rddot_j = Omega_dot_j - eta_dot_{j-1,Omega} (4.3 with a_j = Ad
     * eta_dot_{j-1} + zeta_j substituted) */
    const double h1 = g1 * w;
    fw[j][0] = t;
    fw[j][1] = g0 * w;
    fw[j][2] = h1;
    fw[j][3] = dj * h1;
  }
  if (pub) {
    const double P0[6] = {p00, p01, p05, p11, p15, p55}, b0j[3] = {b0, b1, b2};
    public_copies(d, 0, P0, b0j);
  }
  /* eq. (20) on (V_x, V_y, Omega_z): lhu_solve3's Cramer solve, inline (M*_0 and beta*_0 from the
   * registers the loop left them in) */
  double e0, e1, e5;
  {
    const double A[9] = {p00, p01, p05, p01, p11, p15, p05, p15, p55};
    const double b[3] = {-b0, -b1, -b2};
    double x[3];
    const double det = lhu_cramer3(x, A, b);
    if (!(fabs(det) > 0) || !isfinite(det)) return LH_ERR_SINGULAR;
    double* e = d->eta_dot[0];
    e[0] = e0 = x[0]; /* (the off-plane zeros are lh_data_reset's) */
    e[1] = e1 = x[1];
    e[5] = e5 = x[2];
  }
  /* section 4.3 (docs/conventions.md, H_j^{-1} in the forward recursion), eta_dot_{j-1} kept in
   * registers (e0, e1, e5) */
  for (int j = 1; j <= n; j++) {
    const double c = d->cs[j][0], s = d->cs[j][1], dj = m->jnt_offset[j];
    /* a_j = Ad eta_dot_{j-1} + zeta_j, grouped as in kinematics_planar */
    double a0 = (c * e0 + s * e1) + ((s * dj) * e5 + d->zeta[j][0]);
    double a1 = (c * e1 - s * e0) + ((c * dj) * e5 + d->zeta[j][1]);
    double e5n;
    if (hybrid && imp[j]) { /* the torque of the imposed motion: A^T (M*_j eta_dot_j + beta*_j) */
      const double* P = Ps[j];
      const double rdd = d->rddot[j];
      d->tau[j] = P[S05] * a0 + P[S15] * a1 + P[S55] * (e5 + rdd) + bs[j][2];
      e5n = e5 + rdd;
    } else { /* Omega_dot_j first (it alone carries the chain to the next joint), then rddot_j */
      e5n = (fw[j][0] - (fw[j][1] * e0 + fw[j][2] * e1)) - fw[j][3] * e5;
      d->rddot[j] = e5n - e5;
    }
    e0 = a0;
    e1 = a1;
    e5 = e5n;
    if (pub) { /* (the off-plane zeros are lh_data_reset's) */
      double* e = d->eta_dot[j];
      e[0] = e0;
      e[1] = e1;
      e[5] = e5;
    }
  }
  return LH_OK;
}

LH_CLONES_SCALAR static int recursion_planar(const lhModel* m, lhData* d) {
  return recursion_planar_impl(m, d, NULL, 0, 1);
}

LH_CLONES_SCALAR static int recursion_planar_inner(const lhModel* m, lhData* d) {
  return recursion_planar_impl(m, d, NULL, 0, 0);
}

static int recursion_planar_hybrid(const lhModel* m, lhData* d, const int* imp) {
  return recursion_planar_impl(m, d, imp, 1, 1);
}

void lh_kinematics(const lhModel* m, lhData* d, const double* r, const double* rdot,
                   const double eta0[6]) {
  if (m->nact == 3)
    kinematics_planar(m, d, r, rdot, eta0);
  else
    kinematics(m, d, r, rdot, eta0, m->act, m->nact);
}

int lh_recursion(const lhModel* m, lhData* d) {
  return lh_recursion_hybrid(m, d, NULL);
}

int lh_recursion_inner(const lhModel* m, lhData* d) {
  if (m->nact == 3) return recursion_planar_inner(m, d);
  return recursion(m, d, m->act, m->nact, NULL);
}

int lh_recursion_hybrid(const lhModel* m, lhData* d, const int* imposed) {
  if (m->nact == 3)
    return imposed ? recursion_planar_hybrid(m, d, imposed) : recursion_planar(m, d);
  return recursion(m, d, m->act, m->nact, imposed);
}

int lh_accel_arg_fault(lhData* d, const char* fn, const lhModel* m, const double* r,
                       const double* rdot, const double* eta0, const double* tau,
                       const double* eta0_dot, const double* rddot) {
  const char* what = !m          ? "the model is NULL"
                     : !r        ? "r is NULL"
                     : !rdot     ? "rdot is NULL"
                     : !eta0     ? "eta0 is NULL"
                     : !tau      ? "tau is NULL"
                     : !eta0_dot ? "eta0_dot is NULL"
                     : !rddot    ? "rddot is NULL"
                     : !m->finalized
                         ? "the model is not finalized (lh_model_finalize)"
                         : "the data was made for a smaller model (lh_data_new(m) sizes it)";
  snprintf(d->msg, sizeof(d->msg), "%s: %s", fn, what);
  return LH_ERR_ARG;
}

int lh_accel_singular(lhData* d, int st) {
  if (st == LH_ERR_SINGULAR)
    snprintf(d->msg, sizeof(d->msg),
             "singular inertia: an articulated inertia to invert (a joint's H_j or the head's "
             "M*_0, docs/conventions.md) is singular or not finite at this state");
  else if (!d->msg[0])
    snprintf(d->msg, sizeof(d->msg), "%s", lh_status_str(st));
  return st;
}

int lh_accel(const lhModel* m, lhData* d, const double* r, const double* rdot, const double* eta0,
             const double* tau, double eta0_dot[6], double* rddot) {
  if (!tau || !rddot) {
    if (d) snprintf(d->msg, sizeof(d->msg), "lh_accel: %s is NULL", !tau ? "tau" : "rddot");
    return LH_ERR_ARG;
  }
  if (!d) return LH_ERR_ARG; /* (no message buffer: docs/api.md, Errors) */
  if (!m || !m->finalized || !lh_fits(m, d))
    return lh_accel_hybrid(m, d, r, rdot, eta0, NULL, (double*)tau, rddot, eta0_dot); /* refused */
  double* t = d->work->acc_tau;
  memcpy(t, tau, (size_t)m->njnt * sizeof(double));
  return lh_accel_hybrid(m, d, r, rdot, eta0, NULL, t, rddot, eta0_dot);
}

int lh_accel_output_check(const lhModel* m, const double eta0_dot[6], const double* rddot,
                          const double* tau, char* err, size_t errlen) {
  if (!m || !eta0_dot || !rddot || m->njnt < 0) return LH_ERR_ARG;
  const int n = m->njnt;
  for (int k = 0; k < 6 + 2 * n; k++) {
    if (k >= 6 + n && !tau) break;
    const double v = k < 6 ? eta0_dot[k] : k < 6 + n ? rddot[k - 6] : tau[k - 6 - n];
    if (isfinite(v)) continue;
    if (err && errlen) {
      if (k < 6)
        snprintf(err, errlen,
                 "the output eta0_dot[%d] is not finite (the state or torques overflow)", k);
      else if (k < 6 + n)
        snprintf(err, errlen, "the output rddot[%d] is not finite (the state or torques overflow)",
                 k - 6);
      else
        snprintf(err, errlen,
                 "the output tau[%d] is not finite (the state or accelerations overflow)",
                 k - 6 - n);
    }
    return LH_ERR_DIVERGED;
  }
  return LH_OK;
}

int lh_accel_hybrid(const lhModel* m, lhData* d, const double* r, const double* rdot,
                    const double* eta0, const int* imposed, double* tau, double* rddot,
                    double eta0_dot[6]) {
  if (!d) return LH_ERR_ARG; /* (no message buffer: docs/api.md, Errors) */
  d->msg[0] = 0;
  if (!m || !r || !rdot || !eta0 || !tau || !eta0_dot || !rddot || !m->finalized || !lh_fits(m, d))
    return lh_accel_arg_fault(d, "lh_accel_hybrid", m, r, rdot, eta0, tau, eta0_dot, rddot);
  if (m->dim3) { /* the 3-D recursion: torques given only (docs/3d.md) */
    for (int j = 0; imposed && j < m->njnt; j++)
      if (imposed[j]) {
        snprintf(d->msg, sizeof(d->msg),
                 "imposed[%d]: imposed joint motions are for planar models only (a 3-D model "
                 "takes every tau; docs/3d.md)",
                 j);
        return LH_ERR_ARG;
      }
    return lh_accel3d(m, d, r, rdot, eta0, NULL, tau, eta0_dot, rddot);
  }
  int* imp = d->work->acc_imp;
  imp[0] = 0;
  for (int j = 1; j <= m->njnt; j++) {
    imp[j] = imposed && imposed[j - 1] ? 1 : 0;
    if (imp[j])
      d->rddot[j] = rddot[j - 1];
    else
      d->tau[j] = tau[j - 1];
  }
  /* d may be any work space: clear what the planar kernel and lh_hydro leave untouched (the
   * off-plane entries) */
  const size_t nb = (size_t)m->nbody;
  memset(d->eta, 0, sizeof(d->eta[0]) * nb);
  memset(d->zeta, 0, sizeof(d->zeta[0]) * nb);
  memset(d->beta, 0, sizeof(d->beta[0]) * nb);
  memset(d->eta_dot, 0, sizeof(d->eta_dot[0]) * nb);
  memset(d->F_res_ax, 0, sizeof(d->F_res_ax[0]) * nb);
  memset(d->F_res_lat, 0, sizeof(d->F_res_lat[0]) * nb);
  memset(d->F_caudal, 0, sizeof(d->F_caudal));
  lh_kinematics(m, d, r, rdot, eta0);
  lh_hydro(m, d);
  int st = lh_recursion_hybrid(m, d, imp);
  if (st) return lh_accel_singular(d, st);
  memcpy(eta0_dot, d->eta_dot[0], 6 * sizeof(double));
  for (int j = 1; j <= m->njnt; j++) {
    rddot[j - 1] = d->rddot[j];
    tau[j - 1] = d->tau[j];
  }
  return LH_OK;
}
