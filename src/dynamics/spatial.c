/* SPDX-License-Identifier: MIT */
/* Spatial algebra (paper section 3.2, eqs. (2)-(7)); see spatial.h. */
#include "dynamics/spatial.h"

#include <math.h>
#include <string.h>

void lhu_hat(double out[9], const double v[3]) {
  out[0] = 0;
  out[1] = -v[2];
  out[2] = v[1];
  out[3] = v[2];
  out[4] = 0;
  out[5] = -v[0];
  out[6] = -v[1];
  out[7] = v[0];
  out[8] = 0;
}

void lhu_mat6_mul(double out[36], const double A[36], const double B[36]) {
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      double s = 0;
      for (int k = 0; k < 6; k++) s += A[6 * i + k] * B[6 * k + j];
      out[6 * i + j] = s;
    }
}

void lhu_mat6_tmul(double out[36], const double A[36], const double B[36]) {
  for (int i = 0; i < 6; i++)
    for (int j = 0; j < 6; j++) {
      double s = 0;
      for (int k = 0; k < 6; k++) s += A[6 * k + i] * B[6 * k + j];
      out[6 * i + j] = s;
    }
}

void lhu_mat6_vec(double out[6], const double A[36], const double x[6]) {
  for (int i = 0; i < 6; i++) {
    double s = 0;
    for (int k = 0; k < 6; k++) s += A[6 * i + k] * x[k];
    out[i] = s;
  }
}

void lhu_mat6_tvec(double out[6], const double A[36], const double x[6]) {
  for (int i = 0; i < 6; i++) {
    double s = 0;
    for (int k = 0; k < 6; k++) s += A[6 * k + i] * x[k];
    out[i] = s;
  }
}

void lhu_inertia(double out[36], double mass, const double ms[3], const double I[9]) {
  double h[9];
  lhu_hat(h, ms);
  memset(out, 0, 36 * sizeof(double));
  for (int i = 0; i < 3; i++) {
    out[6 * i + i] = mass;
    for (int k = 0; k < 3; k++) {
      out[6 * i + 3 + k] = -h[3 * i + k];
      out[6 * (3 + i) + k] = h[3 * i + k];
      out[6 * (3 + i) + 3 + k] = I[3 * i + k];
    }
  }
}

void lhu_ad_joint(double out[36], double c, double s, double d) {
  /* [E, E hat(P)^T; 0, E] with E = R^T = [c s 0; -s c 0; 0 0 1] and P = (d, 0, 0) */
  memset(out, 0, 36 * sizeof(double));
  out[0] = c, out[1] = s, out[5] = s * d;
  out[6] = -s, out[7] = c, out[11] = c * d;
  out[14] = 1, out[16] = -d;
  out[21] = c, out[22] = s;
  out[27] = -s, out[28] = c;
  out[35] = 1;
}

void lhu_ad_apply(double out[6], double c, double s, double d, const double eta[6]) {
  /* V + Omega x P, with P = (d, 0, 0): (V_x, V_y + W_z d, V_z - W_y d) */
  double vx = eta[0], vy = eta[1] + eta[5] * d, vz = eta[2] - eta[4] * d;
  out[0] = c * vx + s * vy;
  out[1] = -s * vx + c * vy;
  out[2] = vz;
  double wx = eta[3], wy = eta[4], wz = eta[5];
  out[3] = c * wx + s * wy;
  out[4] = -s * wx + c * wy;
  out[5] = wz;
}

void lhu_adT_apply(double out[6], double c, double s, double d, const double F[6]) {
  double fx = c * F[0] - s * F[1], fy = s * F[0] + c * F[1], fz = F[2];
  double cx = c * F[3] - s * F[4], cy = s * F[3] + c * F[4], cz = F[5];
  /* P x f with P = (d,0,0): (0, -d f_z, d f_y) */
  out[0] = fx;
  out[1] = fy;
  out[2] = fz;
  out[3] = cx;
  out[4] = cy - d * fz;
  out[5] = cz + d * fy;
}

void lhu_adT_K_ad(double out[36], const double K[36], double c, double s, double d) {
  double Ad[36], KA[36];
  lhu_ad_joint(Ad, c, s, d);
  lhu_mat6_mul(KA, K, Ad);
  lhu_mat6_tmul(out, Ad, KA);
}

void lhu_kirchhoff(double out[6], const double M[36], const double eta[6]) {
  static const int all[6] = {0, 1, 2, 3, 4, 5};
  lhu_kirchhoff_act(out, M, eta, all, 6);
}

int lhu_solve3(double x[3], const double A[9], const double b[3]) {
  /* Cramer's rule on a 3x3 system: exact enough for the well-conditioned head block. */
  double y[3];
  double det = lhu_cramer3(y, A, b);
  if (!(fabs(det) > 0) || !isfinite(det)) return -1;
  x[0] = y[0], x[1] = y[1], x[2] = y[2];
  return 0;
}
