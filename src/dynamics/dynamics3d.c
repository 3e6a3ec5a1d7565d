/* SPDX-License-Identifier: MIT */
/* The 3-D path (docs/3d.md): the recursion of section 4 in full 6x6 form with joint axes a_j
 * (A_j = (0, a_j)), the 3-D fluid forces of elliptic sections (caudal (15), resistive (16); the
 * reactive (11) terms are folded into body_Mtot3), gravity and buoyancy, and the head pose as a
 * position and a unit quaternion. Planar models never come here unless forced (lhModel.force3d). */
#include "internal.h"
#include "dynamics/trig.h"
#include "dynamics/spatial.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void lh_quat_to_rot(const double qt[4], double R[9]) {
  /* the rotation of q / |q| (exactly orthogonal for any non-zero q: RK4 stages are not unit) */
  const double w = qt[0], x = qt[1], y = qt[2], z = qt[3];
  const double s = 2 / (w * w + x * x + y * y + z * z);
  R[0] = 1 - s * (y * y + z * z), R[1] = s * (x * y - w * z), R[2] = s * (x * z + w * y);
  R[3] = s * (x * y + w * z), R[4] = 1 - s * (x * x + z * z), R[5] = s * (y * z - w * x);
  R[6] = s * (x * z - w * y), R[7] = s * (y * z + w * x), R[8] = 1 - s * (x * x + y * y);
}

/* R = exp(r hat(a)) (Rodrigues), row-major, frame j-1 from frame j. */
static void joint_rot(double R[9], const double a[3], double c, double s) {
  const double v = 1 - c;
  R[0] = c + v * a[0] * a[0], R[1] = v * a[0] * a[1] - s * a[2], R[2] = v * a[0] * a[2] + s * a[1];
  R[3] = v * a[1] * a[0] + s * a[2], R[4] = c + v * a[1] * a[1], R[5] = v * a[1] * a[2] - s * a[0];
  R[6] = v * a[2] * a[0] - s * a[1], R[7] = v * a[2] * a[1] + s * a[0], R[8] = c + v * a[2] * a[2];
}

static void mat3_mul(double out[9], const double A[9], const double B[9]) {
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++)
      out[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
}

static void mat3_vec(double out[3], const double A[9], const double x[3]) {
  for (int r = 0; r < 3; r++) out[r] = A[3 * r] * x[0] + A[3 * r + 1] * x[1] + A[3 * r + 2] * x[2];
}

static void mat3_tvec(double out[3], const double A[9], const double x[3]) {
  for (int r = 0; r < 3; r++) out[r] = A[r] * x[0] + A[3 + r] * x[1] + A[6 + r] * x[2];
}

/* eq. (3): Ad_{j g_{j-1}} eta: V' = R^T (V + Omega x P), W' = R^T W, P = (d, 0, 0). */
static void ad_apply(double out[6], const double R[9], double d, const double e[6]) {
  const double v[3] = {e[0], e[1] + e[5] * d, e[2] - e[4] * d};
  mat3_tvec(out, R, v);
  mat3_tvec(out + 3, R, e + 3);
}

/* Ad^T F: f' = R f, c' = R c + P x R f. */
static void adT_apply(double out[6], const double R[9], double d, const double F[6]) {
  double f[3], c[3];
  mat3_vec(f, R, F);
  mat3_vec(c, R, F + 3);
  out[0] = f[0], out[1] = f[1], out[2] = f[2];
  out[3] = c[0], out[4] = c[1] - d * f[2], out[5] = c[2] + d * f[1];
}

/* T = Ad^T K Ad for a symmetric K = [A B; B^T D] and Ad = [Q, X; 0, Q] (eq. (3) as a 6x6),
 * Q = R^T, X = -Q hat(P), P = (d, 0, 0), by 3x3 blocks: with A' = Q^T A Q, B' = Q^T B Q,
 * D' = Q^T D Q and X^T = hat(P) Q^T,
 *   T = [A', B' - A' hat(P); (.)^T, D' + hat(P) (B' - A' hat(P)) - B'^T hat(P)],
 * Ad's zero block skipped, the products with hat(P) done as the row and column shuffles they are,
 * and T symmetric by construction (its lower triangle mirrored). */
static void adT_K_ad(double T[36], const double K[36], const double R[9], double d) {
  double AQ[3][3], BQ[3][3], DQ[3][3]; /* M Q = M R^T */
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      const double q0 = R[3 * c], q1 = R[3 * c + 1], q2 = R[3 * c + 2];
      const double *ka = K + 6 * r, *kd = K + 6 * (r + 3) + 3;
      AQ[r][c] = ka[0] * q0 + ka[1] * q1 + ka[2] * q2;
      BQ[r][c] = ka[3] * q0 + ka[4] * q1 + ka[5] * q2;
      DQ[r][c] = kd[0] * q0 + kd[1] * q1 + kd[2] * q2;
    }
  double Ap[3][3], Bp[3][3], Dp[3][3]; /* Q^T M Q = R (M Q); A', D' symmetric */
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      const double* q = R + 3 * r;
      Bp[r][c] = q[0] * BQ[0][c] + q[1] * BQ[1][c] + q[2] * BQ[2][c];
      if (c < r) continue;
      Ap[r][c] = Ap[c][r] = q[0] * AQ[0][c] + q[1] * AQ[1][c] + q[2] * AQ[2][c];
      Dp[r][c] = Dp[c][r] = q[0] * DQ[0][c] + q[1] * DQ[1][c] + q[2] * DQ[2][c];
    }
  /* T12 = B' - A' hat(P): M hat(P) = (0, d M_2, -d M_1) by columns */
  double T12[3][3];
  for (int r = 0; r < 3; r++) {
    T12[r][0] = Bp[r][0];
    T12[r][1] = Bp[r][1] - d * Ap[r][2];
    T12[r][2] = Bp[r][2] + d * Ap[r][1];
  }
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      T[6 * r + c] = Ap[r][c];
      T[6 * r + c + 3] = T[6 * (c + 3) + r] = T12[r][c];
    }
  /* T22 = D' + hat(P) T12 - B'^T hat(P): hat(P) M = (0; -d M_2; d M_1) by rows */
  for (int r = 0; r < 3; r++)
    for (int c = r; c < 3; c++) {
      const double pt = r == 0 ? 0 : r == 1 ? -d * T12[2][c] : d * T12[1][c];
      const double bp = c == 0 ? 0 : c == 1 ? d * Bp[2][r] : -d * Bp[1][r];
      T[6 * (r + 3) + c + 3] = T[6 * (c + 3) + r + 3] = (Dp[r][c] + pt) - bp;
    }
}

/* Solve the 6x6 system A x = b by Gaussian elimination with partial pivoting. 0 or -1. */
static int solve6(double x[6], const double Ain[36], const double bin[6]) {
  double A[36], b[6];
  memcpy(A, Ain, sizeof(A));
  memcpy(b, bin, sizeof(b));
  for (int k = 0; k < 6; k++) {
    int p = k;
    for (int i = k + 1; i < 6; i++)
      if (fabs(A[6 * i + k]) > fabs(A[6 * p + k])) p = i;
    if (!(fabs(A[6 * p + k]) > 0) || !isfinite(A[6 * p + k])) return -1;
    if (p != k) {
      for (int c = 0; c < 6; c++) {
        double t = A[6 * k + c];
        A[6 * k + c] = A[6 * p + c];
        A[6 * p + c] = t;
      }
      double t = b[k];
      b[k] = b[p];
      b[p] = t;
    }
    for (int i = k + 1; i < 6; i++) {
      double f = A[6 * i + k] / A[6 * k + k];
      for (int c = k; c < 6; c++) A[6 * i + c] -= f * A[6 * k + c];
      b[i] -= f * b[k];
    }
  }
  for (int k = 5; k >= 0; k--) {
    double v = b[k];
    for (int c = k + 1; c < 6; c++) v -= A[6 * k + c] * x[c];
    x[k] = v / A[6 * k + k];
  }
  return 0;
}

/* The joint rotations of one evaluation (frame j-1 from frame j), on the caller's stack. */
typedef struct Work3 {
  double (*R)[9];
  double (*Fg)[6]; /* gravity and buoyancy on body j, frame j */
  /* M_j + M_react,j (body_Mtot3; with a free surface, the immersed) */
  const double (*Mt)[36];
} Work3;

/* Section 4.1 in 3-D: eta_j (2), zeta_j (5), the Kirchhoff biases (7, 12) and the earth poses. */
static void kinematics3d(const lhModel* m, lhData* d, Work3* w, const double* r, const double* rdot,
                         const double eta0[6], const double R0[9]) {
  const int n = m->njnt;
  memcpy(d->eta[0], eta0, 6 * sizeof(double));
  memset(d->zeta[0], 0, 6 * sizeof(double));
  memcpy(d->rot3[0], R0, 9 * sizeof(double));
  lhu_kirchhoff(d->beta[0], m->body_Mtot3[0], d->eta[0]);
  for (int j = 1; j <= n; j++) {
    double c, s, rd = rdot[j - 1];
    const double* a = m->jnt_a[j];
    lh_sincos(r[j - 1], &s, &c);
    d->cs[j][0] = c;
    d->cs[j][1] = s;
    joint_rot(w->R[j], a, c, s);
    /* eq. (2): eta_j = Ad eta_{j-1} + rdot_j A_j; eq. (5): zeta_j = (V' x rdot_j a_j, W' x
     * rdot_j a_j) with (V', W') = Ad eta_{j-1} */
    double e[6], ra[3] = {rd * a[0], rd * a[1], rd * a[2]};
    ad_apply(e, w->R[j], m->jnt_offset[j], d->eta[j - 1]);
    lhu_cross(d->zeta[j], e, ra);
    lhu_cross(d->zeta[j] + 3, e + 3, ra);
    for (int k = 0; k < 3; k++) e[3 + k] += ra[k];
    memcpy(d->eta[j], e, sizeof(e));
    lhu_kirchhoff(d->beta[j], m->body_Mtot3[j], e);
    /* (1): earth orientation and position of frame j */
    mat3_mul(d->rot3[j], d->rot3[j - 1], w->R[j]);
  }
}

/* The fluid forces of section 3.3 in 3-D (docs/3d.md): resistive (16) across n and b, caudal
 * (15) with M_bar = mu_n n n^T + mu_b b b^T. Of the fluid on the body, frame j, at O_j; eta: the
 * twists relative to the water (d->eta in still water; docs/conventions.md, Currents). */
static void hydro3d(const lhModel* m, lhData* d, const double (*eta)[6]) {
  const int n = m->njnt;
  memset(d->F_res_ax, 0, sizeof(d->F_res_ax[0]) * (n + 1));
  memset(d->F_res_lat, 0, sizeof(d->F_res_lat[0]) * (n + 1));
  memset(d->F_caudal, 0, sizeof(d->F_caudal));
  if (m->hydro & LH_HYDRO_RESISTIVE) {
    /* V(X) = V + Omega x X s: V_X = V_x, V_n = V_y + Omega_z X, V_b = V_z - Omega_y X; the moment
     * of a force f at X s is X s x f = X (0, -f_b, f_n) */
    for (int j = 0; j <= n; j++) {
      if (!m->body_segment[j]) continue;
      const double* e = eta[j];
      const double l = m->body_length[j], C1 = m->seg_C1[j], C2 = m->seg_C2[j], C2b = m->seg_C2b[j];
      d->F_res_ax[j][0] = lk_drag_axial(C1, l, e[0]);
      double fn = 0, cz = 0, fb = 0, cy = 0;
      if (m->quadrature == LH_QUAD_EXACT) {
        double I0, I1;
        lh_absq_moments(e[1], e[5], l, &I0, &I1);
        fn = -0.5 * C2 * I0;
        cz = -0.5 * C2 * I1;
        lh_absq_moments(e[2], -e[4], l, &I0, &I1);
        fb = -0.5 * C2b * I0;
        cy = 0.5 * C2b * I1;
      } else {
        /* the planar Gauss sums (src/dynamics/planar_lanes.h) in each plane: V_n = V_y + Omega_z X
         * and V_b = V_z + (-Omega_y) X, whose moment X (-f_b) is the sum's with neg */
        lk_drag_lateral(e[1], e[5], l, C2, m->gauss_x, m->gauss_w, m->ngauss, 0, &fn, &cz);
        lk_drag_lateral(e[2], -e[4], l, C2b, m->gauss_x, m->gauss_w, m->ngauss, 1, &fb, &cy);
      }
      d->F_res_lat[j][1] = fn;
      d->F_res_lat[j][2] = fb;
      d->F_res_lat[j][4] = cy;
      d->F_res_lat[j][5] = cz;
    }
  }
  if ((m->hydro & LH_HYDRO_CAUDAL) && m->body_segment[n]) {
    /* eq. (15), corrected sign: V at the trailing edge, V_X = V.s, w = V - V_X s; f = V_X M_bar w
     * - 1/2 (w^T M_bar w) s, moment l_n s x f */
    const double* e = eta[n];
    const double l = m->body_length[n], mun = m->seg_ma[n], mub = m->seg_mb[n];
    const double VX = e[0], wn = e[1] + e[5] * l, wb = e[2] - e[4] * l;
    d->F_caudal[0] = -0.5 * (mun * wn * wn + mub * wb * wb);
    d->F_caudal[1] = mun * VX * wn;
    d->F_caudal[2] = mub * VX * wb;
    d->F_caudal[4] = -l * d->F_caudal[2];
    d->F_caudal[5] = l * d->F_caudal[1];
  }
}

/* Gravity and buoyancy on each body (docs/3d.md): the net weight along e = R_j^T (0, 0, -1) and
 * its moment (g (m c - rho V b)) x e. */
static void gravity3d(const lhModel* m, const lhData* d, Work3* w) {
  for (int j = 0; j <= m->njnt; j++) {
    const double* R = d->rot3[j];
    const double e[3] = {-R[6], -R[7], -R[8]}; /* R^T (0, 0, -1): minus the third row */
    const double gf = m->grav_f[j];
    w->Fg[j][0] = gf * e[0], w->Fg[j][1] = gf * e[1], w->Fg[j][2] = gf * e[2];
    lhu_cross(w->Fg[j] + 3, m->grav_m[j], e);
  }
}

/* Sections 4.2-4.3 in full 6x6 form with A_j = (0, a_j). imp (NULL: none) flags the joints
 * whose acceleration d->rddot[j] is imposed (docs/conventions.md, Imposed motions): K_j = M*_j,
 * alpha_j = M*_j (zeta_j + rddot_j A_j) + beta*_j, and the torque Gamma_j = A^T (M*_j eta_dot_j
 * + beta*_j) into d->tau[j]. */
static inline __attribute__((always_inline)) int recursion3d(const lhModel* m, lhData* d,
                                                             const Work3* w, const int* imp) {
  const int n = m->njnt;
  /* (the arrays in restrict locals: disjoint, as when they were lhData's and the model's own
   * members, so that a store to M*_j or beta*_j reloads nothing) */
  double(*restrict Mstar)[36] = d->Mstar, (*restrict bstar)[6] = d->beta_star;
  double(*restrict etad)[6] = d->eta_dot;
  double* restrict Hs = d->H, * restrict rddot = d->rddot;
  double* restrict tau = d->tau; /* (written where a joint's motion is imposed) */
  const double(*restrict beta)[6] = (const double(*)[6])d->beta;
  const double(*restrict Fax)[6] = (const double(*)[6])d->F_res_ax;
  const double(*restrict Flat)[6] = (const double(*)[6])d->F_res_lat;
  const double(*restrict zeta)[6] = (const double(*)[6])d->zeta;
  const double(*restrict Fg)[6] = (const double(*)[6])w->Fg;
  const double(*restrict Rj)[9] = (const double(*)[9])w->R;
  const double(*restrict Mt)[36] = w->Mt; /* body_Mtot3, or the immersed inertias */
  const double(*restrict ax)[3] = (const double(*)[3])m->jnt_a;
  const double* restrict off = m->jnt_offset;
  /* start of the backward recursion (docs/conventions.md): beta*_j = beta_j - F_ext,j */
  for (int j = n; j >= 0; j--)
    for (int k = 0; k < 6; k++)
      bstar[j][k] = beta[j][k] - Fax[j][k] - Flat[j][k] - Fg[j][k] - (j == n ? d->F_caudal[k] : 0);
  memcpy(Mstar[n], Mt[n], sizeof(Mstar[n]));
  for (int j = n; j >= 1; j--) {
    const double* Ms = Mstar[j];
    const double* bs = bstar[j];
    const double* a = ax[j];
    double MA[6], K[36], alpha[6], T[36];
    for (int k = 0; k < 6; k++)
      MA[k] = Ms[6 * k + 3] * a[0] + Ms[6 * k + 4] * a[1] + Ms[6 * k + 5] * a[2];
    const double H = MA[3] * a[0] + MA[4] * a[1] + MA[5] * a[2]; /* H_j = A^T M*_j A */
    Hs[j] = H;
    if (imp && imp[j]) { /* rigid for the articulated inertia: K_j = M*_j */
      double z[6];
      memcpy(K, Ms, sizeof(K));
      memcpy(z, zeta[j], sizeof(z));
      for (int k = 0; k < 3; k++) z[3 + k] += rddot[j] * a[k];
      lhu_mat6_vec(alpha, K, z);
      for (int k = 0; k < 6; k++) alpha[k] += bs[k];
    } else {
      if (!(H > 0) || !isfinite(H)) return LH_ERR_SINGULAR;
      /* K_j = M* - M* A H^-1 A^T M*; alpha_j = K_j zeta_j + M* A H^-1 (Gamma_j - A^T beta*_j) +
       * beta*_j */
      for (int r = 0; r < 6; r++) /* (symmetric: the upper triangle, mirrored) */
        for (int c = r; c < 6; c++) K[6 * r + c] = K[6 * c + r] = Ms[6 * r + c] - MA[r] * MA[c] / H;
      const double u = (tau[j] - (a[0] * bs[3] + a[1] * bs[4] + a[2] * bs[5])) / H;
      lhu_mat6_vec(alpha, K, zeta[j]);
      for (int k = 0; k < 6; k++) alpha[k] += MA[k] * u + bs[k];
    }
    /* M*_{j-1} = M_{j-1} + M_react,j-1 + Ad^T K_j Ad; beta*_{j-1} += Ad^T alpha_j */
    adT_K_ad(T, K, Rj[j], off[j]);
    double* Mp = Mstar[j - 1];
    for (int k = 0; k < 36; k++) Mp[k] = Mt[j - 1][k] + T[k];
    double t[6];
    adT_apply(t, Rj[j], off[j], alpha);
    for (int k = 0; k < 6; k++) bstar[j - 1][k] += t[k];
  }
  /* eq. (20): eta0_dot = -(M*_0)^-1 beta*_0, all six coordinates */
  {
    double b[6];
    for (int k = 0; k < 6; k++) b[k] = -bstar[0][k];
    if (solve6(etad[0], Mstar[0], b)) return LH_ERR_SINGULAR;
  }
  /* section 4.3: rddot_j = H_j^-1 (Gamma_j - A^T beta*_j - A^T M*_j (Ad eta_dot_{j-1} + zeta_j));
   * eta_dot_j = Ad eta_dot_{j-1} + zeta_j + rddot_j A_j (4) */
  for (int j = 1; j <= n; j++) {
    const double* a = ax[j];
    const double* Ms = Mstar[j];
    const double* bs = bstar[j];
    double acc[6];
    ad_apply(acc, Rj[j], off[j], etad[j - 1]);
    for (int k = 0; k < 6; k++) acc[k] += zeta[j][k];
    double AMa = 0;
    for (int k = 0; k < 6; k++)
      AMa += (Ms[6 * 3 + k] * a[0] + Ms[6 * 4 + k] * a[1] + Ms[6 * 5 + k] * a[2]) * acc[k];
    if (imp && imp[j]) {
      for (int k = 0; k < 3; k++) acc[3 + k] += rddot[j] * a[k];
      double Me = 0; /* Gamma_j = A^T (M*_j eta_dot_j + beta*_j) */
      for (int k = 0; k < 6; k++)
        Me += (Ms[6 * 3 + k] * a[0] + Ms[6 * 4 + k] * a[1] + Ms[6 * 5 + k] * a[2]) * acc[k];
      tau[j] = Me + (a[0] * bs[3] + a[1] * bs[4] + a[2] * bs[5]);
      memcpy(etad[j], acc, sizeof(acc));
      continue;
    }
    const double rdd = (tau[j] - (a[0] * bs[3] + a[1] * bs[4] + a[2] * bs[5]) - AMa) / Hs[j];
    rddot[j] = rdd;
    for (int k = 0; k < 3; k++) acc[3 + k] += rdd * a[k];
    memcpy(etad[j], acc, sizeof(acc));
  }
  return LH_OK;
}

/* at time t with the head at p0 (NULL: the model's constant current only); imp: the joints whose
 * accelerations d->rddot are imposed (hybrid dynamics), NULL: none */
static int dynamics3d(const lhModel* m, lhData* d, double t, const double p0[3], const double* r,
                      const double* rdot, const double eta0[6], const double R0[9],
                      const int* imp) {
  Work3 w = {d->work->R3, d->work->Fg3, (const double(*)[36])m->body_Mtot3}; /* d's scratch */
  kinematics3d(m, d, &w, r, rdot, eta0, R0);
  const int cur = lh_current_active(m, d); /* docs/conventions.md, Currents */
  if (cur) lh_current3d(m, d, t, p0);
  const double(*eta)[6] = cur ? (const double(*)[6])d->work->cur_eta : (const double(*)[6])d->eta;
  hydro3d(m, d, eta);
  if (lh_model_has_surface(m)) /* docs/conventions.md, Free surface */
    lh_surface3d(m, d, p0, eta, w.Fg), w.Mt = (const double(*)[36])d->work->sf_Mt;
  else
    gravity3d(m, d, &w);
  if (cur) lh_current_fk3d(m, d, w.Fg);
  if (m->ground.on) lh_ground3d(m, d, p0, w.Fg); /* docs/conventions.md, Ground contact */
  return recursion3d(m, d, &w, imp);
}

int lh_dynamics3d_hybrid(const lhModel* m, lhData* d, const double* r, const double* rdot,
                         const double eta0[6], const double R0[9], const int* imp) {
  return dynamics3d(m, d, d->time, NULL, r, rdot, eta0, R0, imp);
}

int lh_dynamics3d(const lhModel* m, lhData* d, const double* r, const double* rdot,
                  const double eta0[6], const double R0[9]) {
  return dynamics3d(m, d, d->time, NULL, r, rdot, eta0, R0, NULL);
}

int lh_forward3d(const lhModel* m, lhData* d, double t, const double* q, double* qdot) {
  const int n = m->njnt, M = m->nmotor;
  const double* qs = q + LH_Q3_SHIFT; /* the planar layout's joint and CPG blocks from here on */
  double* qds = qdot + LH_Q3_SHIFT;
  lh_control(m, d, t, qs, d->gait.cpg ? qds + lh_q_cpg(m) : NULL);
  if (!d->gait.cpg)
    for (int k = 0; k < 6 * M; k++) qds[lh_q_cpg(m) + k] = 0;
  double R0[9];
  lh_quat_to_rot(q + 3, R0);
  const double* eta0 = q + LH_Q3_TWIST;
  int st;
  if (d->ctrl_mode == LH_CTRL_IDEAL) { /* the motors' accelerations imposed (hybrid dynamics) */
    int* imp = d->work->fwd_imp;
    imp[0] = 0;
    for (int j = 1; j <= n; j++) {
      imp[j] = m->jnt_kind[j] == LH_JOINT_MOTOR;
      if (imp[j]) d->rddot[j] = d->rd_ddot[m->jnt_motor[j]];
    }
    st = dynamics3d(m, d, t, q, qs + LH_Q_R, qs + lh_q_rdot(m), eta0, R0, imp);
  } else {
    st = dynamics3d(m, d, t, q, qs + LH_Q_R, qs + lh_q_rdot(m), eta0, R0, NULL);
  }
  if (st) return st;
  /* head pose: d/dt p = R0 V, d/dt q = 1/2 q (0, Omega) (quaternion product) */
  mat3_vec(qdot, R0, eta0);
  const double qw = q[3], qx = q[4], qy = q[5], qz = q[6];
  const double wx = eta0[3], wy = eta0[4], wz = eta0[5];
  qdot[3] = 0.5 * (-qx * wx - qy * wy - qz * wz);
  qdot[4] = 0.5 * (qw * wx + qy * wz - qz * wy);
  qdot[5] = 0.5 * (qw * wy + qz * wx - qx * wz);
  qdot[6] = 0.5 * (qw * wz + qx * wy - qy * wx);
  for (int k = 0; k < 6; k++) qdot[LH_Q3_TWIST + k] = d->eta_dot[0][k];
  for (int j = 1; j <= n; j++) {
    qds[LH_Q_R + j - 1] = qs[lh_q_rdot(m) + j - 1];
    qds[lh_q_rdot(m) + j - 1] = d->rddot[j];
  }
  /* the earth positions of the frames (1) */
  d->pos3[0][0] = q[0], d->pos3[0][1] = q[1], d->pos3[0][2] = q[2];
  for (int j = 1; j <= n; j++) {
    const double* Rp = d->rot3[j - 1];
    const double dj = m->jnt_offset[j];
    for (int k = 0; k < 3; k++) d->pos3[j][k] = d->pos3[j - 1][k] + dj * Rp[3 * k];
  }
  return LH_OK;
}

void lh_setpoints3d(const lhModel* m, const lhGait* g, double t, double s, double* rd) {
  /* (each motor's law and its number k among the Mc motors of that law: lh_model_finalize's) */
  for (int j = 1; j <= m->njnt; j++) { /* motors i = jnt_motor[j] head to tail: i in order */
    const int i = m->jnt_motor[j];
    if (!i) continue;
    const int L = m->jnt_law3[j], k = m->jnt_law3_k[j], Mc = m->law3_count[L];
    if (L == 0) /* (21) on the yaw motors, numbered among themselves */
      rd[i] = s * g->amp * (lh_cos(2 * M_PI * (g->freq * t - k * g->waves / Mc)) + g->turn);
    else {
      const double A = L == 1 ? g->pitch_amp : g->roll_amp;
      const double kw = L == 1 ? g->pitch_waves : g->roll_waves;
      const double ph = L == 1 ? g->pitch_phase : g->roll_phase;
      const double off = L == 1 ? g->pitch_offset : g->roll_offset;
      rd[i] = s * (A * lh_cos(2 * M_PI * (g->freq * t - k * kw / Mc) + ph) + off);
    }
  }
}

void lh_setpoints3d_c2(const lhModel* m, const lhGait* g, double t, const double s[3], double* rd,
                       double* rd_dot, double* rd_ddot) {
  const double w = 2 * M_PI * g->freq;
  for (int j = 1; j <= m->njnt; j++) { /* (each motor's law and number: lh_model_finalize's) */
    const int i = m->jnt_motor[j];
    if (!i) continue;
    const int L = m->jnt_law3[j], k = m->jnt_law3_k[j], Mc = m->law3_count[L];
    /* X(t) = A (cos(theta_k(t) + phase) + c), theta_k = 2 pi (nu t - k K / M_c), and its two
     * derivatives in closed form: (21) on the yaw motors (c = alpha), the pitch and roll laws
     * (c = offset / A; written A cos + offset) */
    double A, kw, ph, off;
    if (L == 0)
      A = g->amp, kw = g->waves, ph = 0, off = g->amp * g->turn;
    else if (L == 1)
      A = g->pitch_amp, kw = g->pitch_waves, ph = g->pitch_phase, off = g->pitch_offset;
    else
      A = g->roll_amp, kw = g->roll_waves, ph = g->roll_phase, off = g->roll_offset;
    double sn, cn;
    lh_sincos(2 * M_PI * (g->freq * t - k * kw / Mc) + ph, &sn, &cn);
    const double X = A * cn + off, Xd = -A * w * sn, Xdd = -A * w * w * cn;
    rd[i] = s[0] * X;
    rd_dot[i] = s[1] * X + s[0] * Xd;
    rd_ddot[i] = s[2] * X + 2 * s[1] * Xd + s[0] * Xdd;
  }
}

/* q_out = q (x) exp(u): the quaternion of the body rotation vector u applied after q. */
static void quat_mul_exp(double out[4], const double q[4], const double u[3]) {
  const double th = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  double e[4] = {cos(0.5 * th), 0, 0, 0};
  const double sc = th > 1e-8 ? sin(0.5 * th) / th : 0.5 - th * th / 48; /* sin(th/2)/th */
  for (int k = 0; k < 3; k++) e[1 + k] = sc * u[k];
  out[0] = q[0] * e[0] - q[1] * e[1] - q[2] * e[2] - q[3] * e[3];
  out[1] = q[0] * e[1] + q[1] * e[0] + q[2] * e[3] - q[3] * e[2];
  out[2] = q[0] * e[2] - q[1] * e[3] + q[2] * e[0] + q[3] * e[1];
  out[3] = q[0] * e[3] + q[1] * e[2] - q[2] * e[1] + q[3] * e[0];
}

/* u' = dexp^-1_{-u}(Omega) = Omega + 1/2 u x Omega + 1/12 u x (u x Omega), to the order RK4 needs:
 * the rate of the rotation vector u of R = R_0 exp(hat(u)) whose body angular velocity is Omega.
 * Planar (u parallel to Omega): u' = Omega exactly. */
static void dexpinv(double out[3], const double u[3], const double W[3]) {
  double a[3], b[3];
  lhu_cross(a, u, W);
  lhu_cross(b, u, a);
  for (int k = 0; k < 3; k++) out[k] = W[k] + 0.5 * a[k] + b[k] / 12;
}

int lh_step3d(const lhModel* m, lhData* d, double dt, const double* k0) {
  const double *c = lh_rk4_c, *b = lh_rk4_b; /* (src/internal.h) */
  const int nq = d->nq;
  const double t = d->time;
  double **k = d->work->s3_k, ku[4][3], *qs = d->work->s3_qs, u[3] = {0, 0, 0}; /* d's scratch */
  const double* q0 = d->q;
  /* in a current the stages integrate the head's velocity relative to the water, V_r = V - c_0,
   * so that a swim in a constant uniform current is the still swim displaced by u t to rounding
   * (docs/conventions.md, Currents) */
  const int cur = lh_current_active(m, d);
  double c0[3] = {0, 0, 0}, cs[3], cd[3];
  if (cur) lh_current_head(m, d, t, q0, c0, NULL);
  for (int s = 0; s < 4; s++) {
    /* stage state: q0 + c dt k_{s-1} on the vector entries, q0 (x) exp(c dt ku_{s-1}) on the
     * orientation */
    if (s == 0) {
      memcpy(qs, q0, nq * sizeof(double));
    } else {
      for (int i = 0; i < nq; i++) qs[i] = lk_rk4_stage(q0[i], c[s], dt, k[s - 1][i]);
      for (int i = 0; i < 3; i++) u[i] = c[s] * dt * ku[s - 1][i];
      quat_mul_exp(qs + 3, q0 + 3, u);
      if (cur) {
        lh_current_head(m, d, t + c[s] * dt, qs, cs, NULL);
        for (int i = 0; i < 3; i++)
          qs[LH_Q3_TWIST + i] =
              lk_rk4_stage(q0[LH_Q3_TWIST + i] - c0[i], c[s], dt, k[s - 1][LH_Q3_TWIST + i]) +
              cs[i];
      }
    }
    if (s == 0 && k0) {
      memcpy(k[0], k0, nq * sizeof(double));
      if (cur) {
        lh_current_head(m, d, t, qs, cs, cd);
        for (int i = 0; i < 3; i++) k[0][LH_Q3_TWIST + i] -= cd[i];
      }
    } else {
      int st = lh_forward3d(m, d, t + c[s] * dt, qs, k[s]);
      if (st) {
        snprintf(d->msg, sizeof(d->msg),
                 "singular articulated inertia at t = %.6g s (RK4 stage %d of the step of %g s)", t,
                 s + 1, dt);
        return st;
      }
      if (cur) { /* d V_r / dt = d V / dt - cdot_0 */
        lh_current_head(m, d, t + c[s] * dt, qs, cs, cd);
        for (int i = 0; i < 3; i++) k[s][LH_Q3_TWIST + i] -= cd[i];
      }
    }
    dexpinv(ku[s], u, qs + LH_Q3_TWIST + 3);
  }
  double* qn = d->work->s3_qn;
  for (int i = 0; i < nq; i++)
    qn[i] = lk_rk4_update(q0[i], dt, b, k[0][i], k[1][i], k[2][i], k[3][i]);
  for (int i = 0; i < 3; i++)
    u[i] = dt * (b[0] * ku[0][i] + b[1] * ku[1][i] + b[2] * ku[2][i] + b[3] * ku[3][i]);
  quat_mul_exp(qn + 3, q0 + 3, u);
  const double nrm = sqrt(qn[3] * qn[3] + qn[4] * qn[4] + qn[5] * qn[5] + qn[6] * qn[6]);
  for (int i = 3; i < 7; i++) qn[i] /= nrm; /* against the drift of rounding */
  if (cur) {
    lh_current_head(m, d, t + dt, qn, cs, NULL);
    for (int i = 0; i < 3; i++)
      qn[LH_Q3_TWIST + i] =
          lk_rk4_update(q0[LH_Q3_TWIST + i] - c0[i], dt, b, k[0][LH_Q3_TWIST + i],
                        k[1][LH_Q3_TWIST + i], k[2][LH_Q3_TWIST + i], k[3][LH_Q3_TWIST + i]) +
          cs[i];
  }
  if (lh_state_check(m, &d->gait, qn, nq, t + dt, dt, d->msg, sizeof(d->msg)))
    return LH_ERR_DIVERGED;
  memcpy(d->q, qn, nq * sizeof(double));
  d->time = t + dt;
  return LH_OK;
}

void lh_poses3d(const lhModel* m, const double* q, double pos[][3], double rot[][9]) {
  const double* r = q + LH_Q3_R;
  lh_quat_to_rot(q + 3, rot[0]);
  pos[0][0] = q[0], pos[0][1] = q[1], pos[0][2] = q[2];
  for (int j = 1; j <= m->njnt; j++) {
    double c, s, Rj[9];
    lh_sincos(r[j - 1], &s, &c);
    joint_rot(Rj, m->jnt_a[j], c, s);
    mat3_mul(rot[j], rot[j - 1], Rj);
    for (int k = 0; k < 3; k++) pos[j][k] = pos[j - 1][k] + m->jnt_offset[j] * rot[j - 1][3 * k];
  }
}

void lh_rest_inertias(const lhModel* m, double* H) {
  /* the backward recursion of M*_j at rest (r = 0: R_j = 1): H_j = a_j^T M*_j a_j, on the 3-D
   * path's inertias and axes, or the planar kernel's (body_Mtot, every axis z) */
  static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, z[3] = {0, 0, 1};
  const double(*Mt)[36] = (const double(*)[36])(m->dim3 ? m->body_Mtot3 : m->body_Mtot);
  double Ms[36], K[36], T[36];
  memcpy(Ms, Mt[m->njnt], sizeof(Ms));
  for (int j = m->njnt; j >= 1; j--) {
    const double* a = m->dim3 ? m->jnt_a[j] : z;
    double MA[6];
    for (int k = 0; k < 6; k++)
      MA[k] = Ms[6 * k + 3] * a[0] + Ms[6 * k + 4] * a[1] + Ms[6 * k + 5] * a[2];
    H[j] = MA[3] * a[0] + MA[4] * a[1] + MA[5] * a[2];
    for (int r = 0; r < 6; r++)
      for (int c = 0; c < 6; c++)
        K[6 * r + c] = Ms[6 * r + c] - (H[j] > 0 ? MA[r] * MA[c] / H[j] : 0);
    adT_K_ad(T, K, I3, m->jnt_offset[j]);
    for (int k = 0; k < 36; k++) Ms[k] = Mt[j - 1][k] + T[k];
  }
}

void lh_quat_mul_exp(double out[4], const double q[4], const double u[3]) {
  quat_mul_exp(out, q, u);
}
